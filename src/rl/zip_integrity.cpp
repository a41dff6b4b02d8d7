#include "rl/zip_integrity.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <vector>

namespace auvtrack::rl {

namespace {

constexpr std::array<std::uint32_t, 256> kCrcTable = [] {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}();

// Zip record signatures and fixed sizes (APPNOTE.TXT 4.3).
constexpr std::uint32_t kLocalHeaderSignature = 0x04034b50;
constexpr std::uint32_t kCentralHeaderSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::size_t kLocalHeaderSize = 30;
constexpr std::size_t kCentralHeaderSize = 46;
constexpr std::size_t kEndSize = 22;
constexpr std::size_t kZip64LocatorSize = 20;
constexpr std::size_t kZip64EndSize = 56;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::uint16_t kStored = 0;
constexpr std::uint16_t kDeflated = 8;
constexpr std::uint64_t kMaxEntries = 1u << 20;  // far above any archive auvtrack writes

std::runtime_error broken(const std::string& what) { return std::runtime_error(what); }

std::uint64_t little_endian(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

class Reader {
 public:
  Reader(const ByteReader& read, std::uint64_t size) : read_(read), size_(size) {}
  std::uint64_t size() const { return size_; }
  std::vector<std::uint8_t> bytes(std::uint64_t offset, std::uint64_t count,
                                  const char* what) const {
    if (offset > size_ || count > size_ - offset) {
      throw broken(fmt::format("truncated: the {} at byte {} runs past the end ({} bytes)", what,
                               offset, size_));
    }
    std::vector<std::uint8_t> out(count);
    if (count > 0 && !read_(offset, count, out.data())) {
      throw broken(fmt::format("cannot read the {} at byte {}", what, offset));
    }
    return out;
  }

 private:
  const ByteReader& read_;
  std::uint64_t size_;
};

struct Entry {
  std::string name;
  std::uint32_t crc = 0;
  std::uint64_t compressed_size = 0, size = 0, local_offset = 0;
  std::uint16_t method = 0;
};

// The zip64 extra field replaces each 32-bit field that holds 0xFFFFFFFF, in this order.
void apply_zip64_extra(const std::uint8_t* extra, std::size_t length, Entry& e, bool size_max,
                       bool compressed_max, bool offset_max) {
  std::size_t at = 0;
  while (at + 4 <= length) {
    const auto id = static_cast<std::uint16_t>(little_endian(extra + at, 2));
    const auto field = static_cast<std::size_t>(little_endian(extra + at + 2, 2));
    if (at + 4 + field > length) throw broken("an extra field runs past its entry");
    if (id == kZip64ExtraId) {
      std::size_t p = at + 4;
      const auto take = [&](std::uint64_t& value) {
        if (p + 8 > at + 4 + field) throw broken("the zip64 extra field is too short");
        value = little_endian(extra + p, 8);
        p += 8;
      };
      if (size_max) take(e.size);
      if (compressed_max) take(e.compressed_size);
      if (offset_max) take(e.local_offset);
      return;
    }
    at += 4 + field;
  }
  if (size_max || compressed_max || offset_max) throw broken("a zip64 entry has no zip64 field");
}

struct Directory {
  std::uint64_t offset = 0, size = 0, entries = 0, end_record = 0;
};

Directory find_directory(const Reader& r) {
  if (r.size() < kEndSize) throw broken("truncated: too short for a zip archive");
  // The end record sits at the end, after a comment of up to 65535 bytes.
  const std::uint64_t tail = std::min<std::uint64_t>(r.size(), kEndSize + 0xFFFF);
  const std::vector<std::uint8_t> buf = r.bytes(r.size() - tail, tail, "end of the archive");
  std::uint64_t end = r.size();  // not found
  for (std::uint64_t k = tail - kEndSize + 1; k-- > 0;) {
    if (little_endian(&buf[k], 4) == kEndSignature &&
        k + kEndSize + little_endian(&buf[k + 20], 2) == tail) {
      end = r.size() - tail + k;
      break;
    }
  }
  if (end == r.size()) throw broken("truncated or not a zip archive: no zip end record");
  const std::uint8_t* e = &buf[end - (r.size() - tail)];
  Directory d;
  d.end_record = end;
  d.entries = little_endian(e + 10, 2);
  d.size = little_endian(e + 12, 4);
  d.offset = little_endian(e + 16, 4);
  if (little_endian(e + 4, 2) != 0 || little_endian(e + 6, 2) != 0 ||
      little_endian(e + 8, 2) != d.entries) {
    throw broken("a multi-part zip archive");
  }
  if (d.entries == 0xFFFF || d.size == 0xFFFFFFFF || d.offset == 0xFFFFFFFF) {
    if (end < kZip64LocatorSize) throw broken("the zip64 locator is missing");
    const auto loc = r.bytes(end - kZip64LocatorSize, kZip64LocatorSize, "zip64 locator");
    if (little_endian(loc.data(), 4) != kZip64LocatorSignature) {
      throw broken("the zip64 locator is missing");
    }
    const std::uint64_t at = little_endian(loc.data() + 8, 8);
    const auto z = r.bytes(at, kZip64EndSize, "zip64 end record");
    if (little_endian(z.data(), 4) != kZip64EndSignature) {
      throw broken("the zip64 end record is missing");
    }
    d.entries = little_endian(z.data() + 32, 8);
    d.size = little_endian(z.data() + 40, 8);
    d.offset = little_endian(z.data() + 48, 8);
    d.end_record = at;
  }
  if (d.offset > d.end_record || d.size > d.end_record - d.offset) {
    throw broken("the central directory lies outside the archive");
  }
  if (d.entries > kMaxEntries) throw broken(fmt::format("{} entries are too many", d.entries));
  return d;
}

std::vector<Entry> read_entries(const Reader& r, const Directory& d) {
  const std::vector<std::uint8_t> dir = r.bytes(d.offset, d.size, "central directory");
  std::vector<Entry> entries;
  std::size_t at = 0;
  for (std::uint64_t k = 0; k < d.entries; ++k) {
    if (at + kCentralHeaderSize > dir.size() ||
        little_endian(&dir[at], 4) != kCentralHeaderSignature) {
      throw broken(fmt::format("central directory entry {} of {} is damaged", k + 1, d.entries));
    }
    const std::uint8_t* h = &dir[at];
    Entry e;
    e.method = static_cast<std::uint16_t>(little_endian(h + 10, 2));
    e.crc = static_cast<std::uint32_t>(little_endian(h + 16, 4));
    e.compressed_size = little_endian(h + 20, 4);
    e.size = little_endian(h + 24, 4);
    const auto name_length = static_cast<std::size_t>(little_endian(h + 28, 2));
    const auto extra_length = static_cast<std::size_t>(little_endian(h + 30, 2));
    const auto comment_length = static_cast<std::size_t>(little_endian(h + 32, 2));
    e.local_offset = little_endian(h + 42, 4);
    if (at + kCentralHeaderSize + name_length + extra_length + comment_length > dir.size()) {
      throw broken(fmt::format("central directory entry {} of {} is damaged", k + 1, d.entries));
    }
    e.name.assign(reinterpret_cast<const char*>(h + kCentralHeaderSize), name_length);
    apply_zip64_extra(h + kCentralHeaderSize + name_length, extra_length, e, e.size == 0xFFFFFFFF,
                      e.compressed_size == 0xFFFFFFFF, e.local_offset == 0xFFFFFFFF);
    entries.push_back(std::move(e));
    at += kCentralHeaderSize + name_length + extra_length + comment_length;
  }
  if (at != dir.size()) throw broken("the central directory has bytes after its last entry");
  return entries;
}

void verify_entry(const Reader& r, const Directory& d, const Entry& e) {
  const auto where = [&](const char* what) {
    return broken(fmt::format("entry '{}' {}", e.name, what));
  };
  if (e.method != kStored && e.method != kDeflated) throw where("has an unknown compression");
  if (e.method == kStored && e.compressed_size != e.size) throw where("has inconsistent sizes");
  const auto local = r.bytes(e.local_offset, kLocalHeaderSize, "local header");
  if (little_endian(local.data(), 4) != kLocalHeaderSignature) throw where("has no local header");
  const auto name_length = little_endian(local.data() + 26, 2);
  const auto extra_length = little_endian(local.data() + 28, 2);
  const auto name = r.bytes(e.local_offset + kLocalHeaderSize, name_length, "local header");
  if (std::string(name.begin(), name.end()) != e.name) {
    throw where("has another name in its local header");
  }
  const std::uint64_t data = e.local_offset + kLocalHeaderSize + name_length + extra_length;
  if (data > d.offset || e.compressed_size > d.offset - data) {
    throw where("has data that overlaps the central directory or runs past the end");
  }
  // Deflated entries (LibTorch compresses some TorchScript source files, never tensors or the
  // pickled values) would need an inflater to check; their bounds are checked above.
  if (e.method == kDeflated) return;
  std::uint32_t crc = 0;
  constexpr std::uint64_t kChunk = 1 << 20;
  for (std::uint64_t done = 0; done < e.size; done += kChunk) {
    const auto chunk = r.bytes(data + done, std::min(kChunk, e.size - done), "entry data");
    crc = crc32_update(crc, chunk);
  }
  if (crc != e.crc) throw where("fails its CRC-32 check: the file is damaged");
}

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, std::span<const std::uint8_t> bytes) {
  crc = ~crc;
  for (std::uint8_t b : bytes) crc = kCrcTable[(crc ^ b) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

void verify_zip_archive(const ByteReader& read, std::uint64_t total_size) {
  const Reader r(read, total_size);
  const Directory d = find_directory(r);
  const std::vector<Entry> entries = read_entries(r, d);
  if (entries.empty()) throw broken("the zip archive has no entries");
  // Entries may not share bytes: each byte is then checked once.
  std::vector<const Entry*> by_offset;
  for (const Entry& e : entries) by_offset.push_back(&e);
  std::sort(by_offset.begin(), by_offset.end(),
            [](const Entry* a, const Entry* b) { return a->local_offset < b->local_offset; });
  for (std::size_t k = 0; k + 1 < by_offset.size(); ++k) {
    const Entry& e = *by_offset[k];
    if (e.compressed_size > by_offset[k + 1]->local_offset - e.local_offset) {
      throw broken(fmt::format("entry '{}' overlaps entry '{}'", e.name, by_offset[k + 1]->name));
    }
  }
  for (const Entry& e : entries) verify_entry(r, d, e);
}

void verify_zip_archive(std::span<const std::uint8_t> bytes) {
  verify_zip_archive(
      [&](std::uint64_t offset, std::size_t size, std::uint8_t* out) {
        if (offset > bytes.size() || size > bytes.size() - offset) return false;
        std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(offset), size, out);
        return true;
      },
      bytes.size());
}

}  // namespace auvtrack::rl
