#include "io/classic_layout.h"

#include <fmt/format.h>

#include <array>
#include <string>
#include <vector>

#include "io/netcdf_error.h"

namespace auvtrack {

namespace {

constexpr std::uint32_t kDimensionTag = 0x0A;
constexpr std::uint32_t kVariableTag = 0x0B;
constexpr std::uint32_t kAttributeTag = 0x0C;
constexpr std::uint64_t kStreaming = 0xFFFFFFFFu;

// Bytes per value of an external type, 0 for an unknown type.
std::uint64_t type_size(std::uint32_t type) {
  switch (type) {
    case 1:  // byte
    case 2:  // char
    case 7:  // ubyte
      return 1;
    case 3:  // short
    case 8:  // ushort
      return 2;
    case 4:  // int
    case 5:  // float
    case 9:  // uint
      return 4;
    case 6:   // double
    case 10:  // int64
    case 11:  // uint64
      return 8;
    default:
      return 0;
  }
}

std::uint64_t padded(std::uint64_t n) { return (n + 3) / 4 * 4; }

class HeaderWalker {
 public:
  HeaderWalker(const ByteReader& read, std::uint64_t size, std::string_view what)
      : read_(read), size_(size), what_(what) {}

  [[noreturn]] void fail(std::string_view message) const {
    throw NetcdfError(fmt::format("{}: {}", what_, message));
  }

  std::uint64_t left() const { return size_ - at_; }

  std::uint64_t unsigned_bytes(std::size_t n, std::string_view field) {
    std::array<unsigned char, 8> bytes{};
    if (n > left() || !read_(at_, n, bytes.data())) {
      fail(fmt::format("the header ends inside {} at byte {} (the file has {} bytes)", field, at_,
                       size_));
    }
    at_ += n;
    std::uint64_t value = 0;
    for (std::size_t k = 0; k < n; ++k) value = (value << 8) | bytes[k];
    return value;
  }
  std::uint32_t u32(std::string_view field) {
    return static_cast<std::uint32_t>(unsigned_bytes(4, field));
  }
  // A count or size: 4 bytes, 8 in CDF-5.
  std::uint64_t count(std::string_view field) { return unsigned_bytes(cdf5_ ? 8 : 4, field); }
  // Skips `n` bytes that must lie inside the file.
  void skip(std::uint64_t n, std::string_view field) {
    if (n > left()) {
      fail(fmt::format("{} declares {} bytes at byte {}, more than the {} left in the file", field,
                       n, at_, left()));
    }
    at_ += n;
  }
  std::string name(std::string_view field) {
    const std::uint64_t length = count(field);
    if (length > left()) {
      fail(
          fmt::format("{} declares a name of {} bytes at byte {}, more than the {} left in the "
                      "file",
                      field, length, at_, left()));
    }
    std::string text(length, '\0');
    if (length > 0 && !read_(at_, length, reinterpret_cast<unsigned char*>(text.data()))) {
      fail(fmt::format("cannot read {} at byte {}", field, at_));
    }
    skip(padded(length), field);
    return text;
  }
  // A list's tag and element count; `min_bytes` is the least an element takes.
  std::uint64_t list(std::uint32_t tag, std::string_view field, std::uint64_t min_bytes) {
    const std::uint32_t found = u32(field);
    const std::uint64_t n = count(field);
    if (found == 0 && n == 0) return 0;
    if (found != tag) fail(fmt::format("{} has tag {} (expected {} or absent)", field, found, tag));
    if (n > left() / min_bytes) {
      fail(
          fmt::format("{} declares {} entries at byte {}, more than the {} bytes left in the file "
                      "can hold",
                      field, n, at_, left()));
    }
    return n;
  }
  void attributes(std::string_view owner) {
    const std::uint64_t n =
        list(kAttributeTag, fmt::format("the attribute list of {}", owner), cdf5_ ? 24 : 12);
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::string field = fmt::format("attribute {} of {}", k, owner);
      const std::string attribute = name(field);
      const std::string named = fmt::format("attribute '{}' of {}", attribute, owner);
      const std::uint32_t type = u32(named);
      const std::uint64_t values = count(named);
      const std::uint64_t bytes = type_size(type);
      if (bytes == 0) fail(fmt::format("{} has the unknown type {}", named, type));
      if (values > left() / bytes) {
        fail(
            fmt::format("{} declares {} values of {} bytes, more than the {} bytes left in the "
                        "file",
                        named, values, bytes, left()));
      }
      skip(padded(values * bytes), named);
    }
  }

  void walk() {
    std::array<unsigned char, 4> magic{};
    if (size_ < 4 || !read_(0, 4, magic.data())) fail("not a classic NetCDF file");
    const int version = magic[3];
    cdf5_ = version == 5;
    const bool offset64 = version != 1;
    at_ = 4;
    const std::uint64_t records = count("the record count");
    const std::uint64_t dims = list(kDimensionTag, "the dimension list", cdf5_ ? 16 : 8);
    std::vector<std::uint64_t> lengths;
    lengths.reserve(dims);
    int record_dim = -1;
    for (std::uint64_t k = 0; k < dims; ++k) {
      const std::string dim = name(fmt::format("dimension {}", k));
      lengths.push_back(count(fmt::format("dimension '{}'", dim)));
      if (lengths.back() == 0) record_dim = static_cast<int>(k);
    }
    attributes("the file");
    const std::uint64_t vars = list(kVariableTag, "the variable list", cdf5_ ? 48 : 24);
    struct Data {
      std::string name;
      bool record = false;
      std::uint64_t begin = 0;
      std::uint64_t bytes = 0;  // of the whole variable, or of one record
    };
    std::vector<Data> data;
    for (std::uint64_t k = 0; k < vars; ++k) {
      Data d;
      d.name = name(fmt::format("variable {}", k));
      const std::string named = fmt::format("variable '{}'", d.name);
      const std::uint64_t rank = count(named);
      if (rank > left() / (cdf5_ ? 8 : 4))
        fail(fmt::format("{} declares {} dimensions", named, rank));
      std::uint64_t values = 1;
      bool overflow = false;
      for (std::uint64_t r = 0; r < rank; ++r) {
        const std::uint64_t id = count(named);
        if (id >= lengths.size()) {
          fail(fmt::format("{} has dimension id {}, but the file has {} dimensions", named, id,
                           lengths.size()));
        }
        if (static_cast<int>(id) == record_dim) {
          if (r != 0) fail(fmt::format("{} has the record dimension not first", named));
          d.record = true;
          continue;
        }
        overflow |= __builtin_mul_overflow(values, lengths[id], &values);
      }
      attributes(named);
      const std::uint32_t type = u32(named);
      const std::uint64_t bytes = type_size(type);
      if (bytes == 0) fail(fmt::format("{} has the unknown type {}", named, type));
      count(named);  // vsize: redundant, recomputed here
      d.begin = unsigned_bytes(offset64 ? 8 : 4, named);
      overflow |= __builtin_mul_overflow(values, bytes, &d.bytes);
      if (overflow || d.bytes > size_) {
        fail(fmt::format("{} declares more data than the file's {} bytes (truncated?)", named,
                         size_));
      }
      data.push_back(std::move(d));
    }
    // One record holds every record variable's slice, each padded to 4 bytes (none when there
    // is a single record variable).
    std::uint64_t record_bytes = 0;
    int record_vars = 0;
    for (const Data& d : data) record_vars += d.record ? 1 : 0;
    for (const Data& d : data) {
      if (d.record) record_bytes += record_vars == 1 ? d.bytes : padded(d.bytes);
    }
    for (const Data& d : data) {
      std::uint64_t end = 0;
      bool overflow = false;
      if (!d.record) {
        overflow = __builtin_add_overflow(d.begin, d.bytes, &end);
      } else if (records == kStreaming || records == 0 || d.bytes == 0) {
        continue;  // the library counts the records from the file's size
      } else {
        std::uint64_t before = 0;
        overflow = __builtin_mul_overflow(records - 1, record_bytes, &before) ||
                   __builtin_add_overflow(d.begin, before, &end) ||
                   __builtin_add_overflow(end, d.bytes, &end);
      }
      if (overflow || end > size_) {
        fail(fmt::format(
            "variable '{}': its data end at byte {} but the file has {} bytes (truncated?)", d.name,
            overflow ? std::string("beyond 2^64") : std::to_string(end), size_));
      }
    }
  }

 private:
  const ByteReader& read_;
  std::uint64_t size_;
  std::string_view what_;
  std::uint64_t at_ = 0;
  bool cdf5_ = false;
};

}  // namespace

bool is_classic_netcdf(std::string_view first) {
  return first.size() >= 4 && first[0] == 'C' && first[1] == 'D' && first[2] == 'F' &&
         (first[3] == 1 || first[3] == 2 || first[3] == 5);
}

void check_classic_layout(const ByteReader& read, std::uint64_t file_size, std::string_view what) {
  HeaderWalker(read, file_size, what).walk();
}

}  // namespace auvtrack
