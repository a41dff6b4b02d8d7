#include "rl/checkpoint.h"

#include <fmt/format.h>
#include <unistd.h>

#include <stdexcept>
#include <system_error>

#include "config/scenario_loader.h"

namespace auvtrack::rl {

namespace {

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

}  // namespace

void write_header(torch::serialize::OutputArchive& archive, const CheckpointHeader& h) {
  archive.write("header/format_version", c10::IValue(kCheckpointFormatVersion));
  archive.write("header/kind", c10::IValue(h.kind));
  archive.write("header/algorithm", c10::IValue(h.algorithm));
  archive.write("header/scenario_toml", c10::IValue(h.scenario_toml));
  archive.write("header/num_agents", c10::IValue(h.num_agents));
  archive.write("header/observation_size", c10::IValue(h.observation_size));
  archive.write("header/hidden_sizes", c10::IValue(h.hidden_sizes));
  archive.write("header/shared_actor", c10::IValue(h.shared_actor));
  archive.write("header/actor_agent_index", c10::IValue(h.actor_agent_index));
  archive.write("header/critic_view", c10::IValue(h.critic_view));
}

namespace {
c10::IValue read_value(torch::serialize::InputArchive& archive, const std::string& key,
                       const std::filesystem::path& path) {
  c10::IValue value;
  if (!archive.try_read(key, value)) {
    throw std::runtime_error(
        fmt::format("checkpoint '{}' has no '{}': not an auvtrack checkpoint", path.string(), key));
  }
  return value;
}

// A key added after format version 1 was fixed: files without it hold its old meaning.
c10::IValue read_value_or(torch::serialize::InputArchive& archive, const std::string& key,
                          c10::IValue fallback) {
  c10::IValue value;
  return archive.try_read(key, value) ? value : fallback;
}
}  // namespace

void check_header(torch::serialize::InputArchive& archive, const CheckpointHeader& expected,
                  const std::filesystem::path& path) {
  const std::string where = path.string();
  const auto version = read_value(archive, "header/format_version", path);
  if (!version.isInt() || version.toInt() != kCheckpointFormatVersion) {
    throw std::runtime_error(
        fmt::format("checkpoint '{}' has an unsupported format version", where));
  }
  const std::string kind = read_value(archive, "header/kind", path).toStringRef();
  if (kind != expected.kind) {
    throw std::runtime_error(
        fmt::format("checkpoint '{}' is a {} checkpoint, expected {}", where, kind, expected.kind));
  }
  const std::string algorithm = read_value(archive, "header/algorithm", path).toStringRef();
  if (algorithm != expected.algorithm) {
    throw std::runtime_error(fmt::format("checkpoint '{}' was trained with {}, not {}", where,
                                         algorithm, expected.algorithm));
  }
  if (!same_scenario(read_value(archive, "header/scenario_toml", path).toStringRef(),
                     expected.scenario_toml)) {
    throw std::runtime_error(fmt::format(
        "checkpoint '{}' was written for another scenario than the run's config.toml", where));
  }
  const auto agents = read_value(archive, "header/num_agents", path).toInt();
  const auto obs = read_value(archive, "header/observation_size", path).toInt();
  const auto hidden = read_value(archive, "header/hidden_sizes", path).toIntVector();
  const bool shared = read_value(archive, "header/shared_actor", path).toBool();
  const bool agent_index =
      read_value_or(archive, "header/actor_agent_index", c10::IValue(true)).toBool();
  if (agents != expected.num_agents || obs != expected.observation_size ||
      hidden != expected.hidden_sizes || shared != expected.shared_actor ||
      (shared && agent_index != expected.actor_agent_index)) {
    throw std::runtime_error(fmt::format(
        "checkpoint '{}' holds networks of another shape: {} agents, {} observations, hidden [{}], "
        "shared actor {}, agent index {}; expected {} agents, {} observations, hidden [{}], shared "
        "actor {}, agent index {}",
        where, agents, obs, fmt::join(hidden, ", "), shared, agent_index, expected.num_agents,
        expected.observation_size, fmt::join(expected.hidden_sizes, ", "), expected.shared_actor,
        expected.actor_agent_index));
  }
  if (expected.kind == "training") {
    const std::string critic_view =
        read_value_or(archive, "header/critic_view", c10::IValue(std::string("joint")))
            .toStringRef();
    if (critic_view != expected.critic_view) {
      throw std::runtime_error(
          fmt::format("checkpoint '{}' holds a critic with the {} view; the run's config.toml "
                      "says {}",
                      where, critic_view, expected.critic_view));
    }
  }
}

void save_archive_atomically(torch::serialize::OutputArchive& archive,
                             const std::filesystem::path& path) {
  const std::filesystem::path temp = path.string() + fmt::format(".tmp-{}", ::getpid());
  try {
    archive.save_to(temp.string());
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw std::runtime_error(
        fmt::format("cannot write checkpoint '{}': {}", path.string(), e.what()));
  }
  std::error_code error;
  std::filesystem::rename(temp, path, error);
  if (error) {
    std::filesystem::remove(temp, error);
    throw std::runtime_error(fmt::format("cannot write checkpoint '{}'", path.string()));
  }
}

void load_archive(torch::serialize::InputArchive& archive, const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(fmt::format("checkpoint '{}' does not exist", path.string()));
  }
  try {
    archive.load_from(path.string());
  } catch (const std::exception& e) {
    std::string reason = e.what();
    if (const auto nl = reason.find('\n'); nl != std::string::npos) reason.resize(nl);
    throw std::runtime_error(
        fmt::format("checkpoint '{}' is corrupt or truncated: {}", path.string(), reason));
  }
}

}  // namespace auvtrack::rl
