#include "rl/checkpoint.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "config/scenario_loader.h"
#include "core/atomic_file.h"
#include "rl/zip_integrity.h"

namespace auvtrack::rl {

namespace {

// The first line of a LibTorch message (the rest is a C++ backtrace).
std::string first_line(const std::string& message) { return message.substr(0, message.find('\n')); }

// The same scenario, read by this version's loader: a checkpoint written before a scenario
// key existed stored its text without it, and the key's default is what that version used.
bool same_scenario(const std::string& stored_toml, const std::string& expected_toml) {
  if (stored_toml == expected_toml) return true;
  try {
    return scenario_to_toml(parse_scenario(stored_toml, "checkpoint scenario")) ==
           scenario_to_toml(parse_scenario(expected_toml, "run scenario"));
  } catch (const std::exception&) {
    return false;  // unreadable: not the same
  }
}

std::runtime_error not_auvtrack(const std::string& where, const std::string& key,
                                const char* problem) {
  return std::runtime_error(
      fmt::format("checkpoint '{}' {} '{}': not an auvtrack checkpoint", where, problem, key));
}

// A header value of the expected type; `fallback` (a key added after format version 1 was
// fixed: files without it hold its old meaning) or a refusal when the key is absent.
template <typename Check>
c10::IValue read_value(torch::serialize::InputArchive& archive, const std::string& key,
                       const std::string& where, Check is_type,
                       const c10::IValue* fallback = nullptr) {
  c10::IValue value;
  if (!archive.try_read(key, value)) {
    if (fallback) return *fallback;
    throw not_auvtrack(where, key, "has no");
  }
  if (!is_type(value)) throw not_auvtrack(where, key, "has a mistyped");
  return value;
}

const auto is_string = [](const c10::IValue& v) { return v.isString(); };
const auto is_int = [](const c10::IValue& v) { return v.isInt(); };
const auto is_bool = [](const c10::IValue& v) { return v.isBool(); };
const auto is_int_list = [](const c10::IValue& v) { return v.isIntList(); };

std::runtime_error damaged(const std::string& where, const std::string& reason) {
  return std::runtime_error(
      fmt::format("checkpoint '{}' is corrupt or truncated: {}", where, reason));
}

// Reads all of `size` bytes at `offset`; false at the end of the file or on a read error.
bool read_at(int fd, std::uint64_t offset, std::size_t size, std::uint8_t* out) {
  while (size > 0) {
    const ssize_t got = ::pread(fd, out, size, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    out += got;
    offset += static_cast<std::uint64_t>(got);
    size -= static_cast<std::size_t>(got);
  }
  return true;
}

std::string text_of(const toml::node& node) {
  std::ostringstream out;
  node.visit([&](const auto& value) { out << value; });
  return out.str();
}

// The dotted keys whose values differ between two TOML texts ("seed, train.gamma"), or "the
// keys" when one does not parse.
std::string differing_keys(const std::string& a, const std::string& b) {
  std::vector<std::string> keys;
  std::function<void(const toml::table&, const toml::table&, const std::string&)> walk =
      [&](const toml::table& x, const toml::table& y, const std::string& prefix) {
        std::set<std::string> names;
        for (const auto& [k, v] : x) names.insert(std::string(k.str()));
        for (const auto& [k, v] : y) names.insert(std::string(k.str()));
        for (const std::string& name : names) {
          const toml::node* u = x.get(name);
          const toml::node* w = y.get(name);
          if (u && w && u->is_table() && w->is_table()) {
            walk(*u->as_table(), *w->as_table(), prefix + name + ".");
          } else if (!u || !w || text_of(*u) != text_of(*w)) {
            keys.push_back(prefix + name);
          }
        }
      };
  try {
    walk(toml::parse(a), toml::parse(b), "");
  } catch (const toml::parse_error&) {
    return "the keys";
  }
  return keys.empty() ? std::string("the keys") : fmt::format("{}", fmt::join(keys, ", "));
}

void verify_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error(
        fmt::format("cannot read checkpoint '{}': {}", path.string(), std::strerror(errno)));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const off_t size = ::lseek(fd, 0, SEEK_END);
  if (size < 0) {
    throw std::runtime_error(
        fmt::format("cannot read checkpoint '{}': {}", path.string(), std::strerror(errno)));
  }
  try {
    verify_zip_archive([fd](std::uint64_t offset, std::size_t n,
                            std::uint8_t* out) { return read_at(fd, offset, n, out); },
                       static_cast<std::uint64_t>(size));
  } catch (const std::runtime_error& e) {
    throw damaged(path.string(), e.what());
  }
}

}  // namespace

void write_header(torch::serialize::OutputArchive& archive, const CheckpointHeader& h) {
  archive.write("header/format_version", c10::IValue(kCheckpointFormatVersion));
  archive.write("header/kind", c10::IValue(h.kind));
  archive.write("header/algorithm", c10::IValue(h.algorithm));
  archive.write("header/scenario_toml", c10::IValue(h.scenario_toml));
  archive.write("header/num_agents", c10::IValue(h.num_agents));
  archive.write("header/observation_size", c10::IValue(h.observation_size));
  archive.write("header/action_size", c10::IValue(h.action_size));
  archive.write("header/hidden_sizes", c10::IValue(h.hidden_sizes));
  archive.write("header/shared_actor", c10::IValue(h.shared_actor));
  archive.write("header/actor_agent_index", c10::IValue(h.actor_agent_index));
  archive.write("header/critic_view", c10::IValue(h.critic_view));
  if (!h.run_toml.empty()) archive.write("header/run_toml", c10::IValue(h.run_toml));
}

CheckpointHeader read_header(torch::serialize::InputArchive& archive,
                             const std::filesystem::path& path) {
  const std::string where = path.string();
  try {
    const auto version = read_value(archive, "header/format_version", where, is_int);
    if (version.toInt() != kCheckpointFormatVersion) {
      throw std::runtime_error(
          fmt::format("checkpoint '{}' has an unsupported format version", where));
    }
    CheckpointHeader h;
    h.kind = read_value(archive, "header/kind", where, is_string).toStringRef();
    h.algorithm = read_value(archive, "header/algorithm", where, is_string).toStringRef();
    h.scenario_toml = read_value(archive, "header/scenario_toml", where, is_string).toStringRef();
    h.num_agents = read_value(archive, "header/num_agents", where, is_int).toInt();
    h.observation_size = read_value(archive, "header/observation_size", where, is_int).toInt();
    const c10::IValue one_action(std::int64_t{1});
    h.action_size = read_value(archive, "header/action_size", where, is_int, &one_action).toInt();
    h.hidden_sizes = read_value(archive, "header/hidden_sizes", where, is_int_list).toIntVector();
    h.shared_actor = read_value(archive, "header/shared_actor", where, is_bool).toBool();
    const c10::IValue with_index(true), joint(std::string("joint"));
    h.actor_agent_index =
        read_value(archive, "header/actor_agent_index", where, is_bool, &with_index).toBool();
    h.critic_view =
        read_value(archive, "header/critic_view", where, is_string, &joint).toStringRef();
    const c10::IValue none(std::string{});
    h.run_toml = read_value(archive, "header/run_toml", where, is_string, &none).toStringRef();
    return h;
  } catch (const c10::Error& e) {
    throw damaged(where, first_line(e.what_without_backtrace()));
  }
}

void check_header(torch::serialize::InputArchive& archive, const CheckpointHeader& expected,
                  const std::filesystem::path& path) {
  const std::string where = path.string();
  const CheckpointHeader h = read_header(archive, path);
  if (h.kind != expected.kind) {
    throw std::runtime_error(fmt::format("checkpoint '{}' is a {} checkpoint, expected {}", where,
                                         h.kind, expected.kind));
  }
  if (h.algorithm != expected.algorithm) {
    throw std::runtime_error(fmt::format("checkpoint '{}' was trained with {}, not {}", where,
                                         h.algorithm, expected.algorithm));
  }
  if (!same_scenario(h.scenario_toml, expected.scenario_toml)) {
    throw std::runtime_error(fmt::format(
        "checkpoint '{}' was written for another scenario than the run's config.toml", where));
  }
  if (h.num_agents != expected.num_agents || h.observation_size != expected.observation_size ||
      h.action_size != expected.action_size || h.hidden_sizes != expected.hidden_sizes ||
      h.shared_actor != expected.shared_actor ||
      (h.shared_actor && h.actor_agent_index != expected.actor_agent_index)) {
    throw std::runtime_error(fmt::format(
        "checkpoint '{}' holds networks of another shape: {} agents, {} observations, {} "
        "actions, hidden [{}], shared actor {}, agent index {}; expected {} agents, {} "
        "observations, {} actions, hidden [{}], shared actor {}, agent index {}",
        where, h.num_agents, h.observation_size, h.action_size, fmt::join(h.hidden_sizes, ", "),
        h.shared_actor, h.actor_agent_index, expected.num_agents, expected.observation_size,
        expected.action_size, fmt::join(expected.hidden_sizes, ", "), expected.shared_actor,
        expected.actor_agent_index));
  }
  if (expected.kind == "training" && h.critic_view != expected.critic_view) {
    throw std::runtime_error(
        fmt::format("checkpoint '{}' holds a critic with the {} view; the run's config.toml "
                    "says {}",
                    where, h.critic_view, expected.critic_view));
  }
  if (expected.kind == "training" && !h.run_toml.empty() && h.run_toml != expected.run_toml) {
    throw std::runtime_error(fmt::format(
        "checkpoint '{}' was trained with other values of {} than the run's config.toml now "
        "holds: restore them (only the budget and evaluation keys may change on resume)",
        where, differing_keys(h.run_toml, expected.run_toml)));
  }
}

CheckpointHeader read_checkpoint_header(const std::filesystem::path& path) {
  torch::serialize::InputArchive archive;
  load_archive(archive, path);
  return read_header(archive, path);
}

CheckpointHeader read_checkpoint_header(std::span<const std::uint8_t> bytes,
                                        const std::string& name) {
  try {
    verify_zip_archive(bytes);
  } catch (const std::runtime_error& e) {
    throw damaged(name, e.what());
  }
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  } catch (const std::exception& e) {
    throw damaged(name, first_line(e.what()));
  }
  return read_header(archive, name);
}

namespace {

// Writes what `produce` gives its writer through an AtomicOutputFile (core/atomic_file.h: a
// temporary file beside `path`, flushed to disk and renamed over it; anything but a regular
// file at `path` refused). The writer always reports every byte taken: LibTorch's zip writer
// turns a short write into an exception that its destructor raises again (std::terminate); the
// first error is kept and reported by commit().
void write_durably(
    const std::filesystem::path& path,
    const std::function<void(const std::function<std::size_t(const void*, std::size_t)>&)>&
        produce) {
  try {
    AtomicOutputFile file(path);
    produce([&](const void* data, std::size_t size) -> std::size_t {
      file.write(data, size);
      return size;
    });
    file.commit();
  } catch (const std::exception& e) {
    const std::string what = first_line(e.what());
    throw RunFileError(what.find(path.string()) != std::string::npos
                           ? what
                           : fmt::format("cannot write '{}': {}", path.string(), what));
  }
}

}  // namespace

void save_archive_atomically(torch::serialize::OutputArchive& archive,
                             const std::filesystem::path& path) {
  write_durably(path, [&](const auto& writer) { archive.save_to(writer); });
}

void write_run_file(const std::filesystem::path& path, const std::string& contents) {
  write_durably(path, [&](const auto& writer) { writer(contents.data(), contents.size()); });
}

void load_archive(torch::serialize::InputArchive& archive, const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(fmt::format("checkpoint '{}' does not exist", path.string()));
  }
  verify_file(path);
  try {
    archive.load_from(path.string());
  } catch (const std::exception& e) {
    throw damaged(path.string(), first_line(e.what()));
  }
}

torch::Tensor read_tensor(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::Tensor t;
  archive.read(key, t);
  return t;
}

std::optional<torch::Tensor> try_read_tensor(torch::serialize::InputArchive& archive,
                                             const std::string& key) {
  torch::Tensor t;
  if (!archive.try_read(key, t)) return std::nullopt;
  return t;
}

}  // namespace auvtrack::rl
