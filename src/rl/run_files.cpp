#include "rl/run_files.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <sstream>
#include <stdexcept>

#include "config/scenario_loader.h"

namespace auvtrack::rl {

RunConfig read_run_config(const std::filesystem::path& run_dir) {
  if (!std::filesystem::is_directory(run_dir)) {
    throw std::runtime_error(fmt::format("run directory '{}' does not exist", run_dir.string()));
  }
  const std::filesystem::path config = run_dir / kConfigFile;
  if (!std::filesystem::is_regular_file(config)) {
    throw std::runtime_error(
        fmt::format("'{}' has no {}: not a training run directory", run_dir.string(), kConfigFile));
  }
  return load_run_config(config.string());
}

CheckpointHeader training_header(const RunConfig& run, const TrackingEnv& env) {
  CheckpointHeader h = policy_header(run, env);
  h.kind = "training";
  h.critic_view = critic_view_name(run.train.critic_view);
  h.run_toml = checkpoint_dependencies(run);
  return h;
}

std::string checkpoint_dependencies(const RunConfig& run) {
  toml::table table = toml::parse(run_config_to_toml(run));
  if (toml::table* train = table["train"].as_table()) {
    for (const std::string_view key : kKeysResumeMayChange) train->erase(key);
  }
  std::ostringstream out;
  out << table;
  return out.str();
}

CheckpointHeader policy_header(const RunConfig& run, const TrackingEnv& env) {
  CheckpointHeader h;
  h.kind = "policy";
  h.algorithm = algorithm_name(run.train.algorithm);
  h.scenario_toml = scenario_to_toml(run.scenario);
  h.num_agents = env.num_agents();
  h.observation_size = env.observation_size();
  h.action_size = env.action_size();
  h.hidden_sizes.assign(run.train.hidden_sizes.begin(), run.train.hidden_sizes.end());
  h.shared_actor = run.train.shared_actor;
  h.actor_agent_index = run.train.actor_agent_index;
  return h;
}

RunProgress read_run_progress(const std::filesystem::path& run_dir) {
  const std::filesystem::path path = run_dir / kCheckpointFile;
  torch::serialize::InputArchive archive;
  load_archive(archive, path);
  read_header(archive, path);
  const auto read = [&](const char* key) {
    torch::Tensor t;
    if (!archive.try_read(key, t) || t.numel() != 1) {
      throw std::runtime_error(fmt::format("checkpoint '{}' has no '{}': not a training checkpoint",
                                           path.string(), key));
    }
    return t.item<std::int64_t>();
  };
  return {read("trainer/env_steps"), static_cast<int>(read("trainer/episodes")),
          read("trainer/updates")};
}

void save_env_seeds(torch::serialize::OutputArchive& archive, const VectorEnv& venv) {
  const VectorEnv::SeedState seeds = venv.seed_state();
  std::vector<std::int64_t> flat;
  for (const auto& s : seeds.streams) flat.insert(flat.end(), s.begin(), s.end());
  archive.write("trainer/seed_streams", torch::tensor(flat));
  archive.write("trainer/episode_seeds",
                torch::tensor(std::vector<std::int64_t>(seeds.episode_seeds.begin(),
                                                        seeds.episode_seeds.end())));
}

void restore_env_seeds(torch::serialize::InputArchive& archive, VectorEnv& venv) {
  torch::Tensor streams, episode_seeds;
  archive.read("trainer/seed_streams", streams);
  archive.read("trainer/episode_seeds", episode_seeds);
  if (streams.numel() != 4 * venv.num_envs() || episode_seeds.numel() != venv.num_envs()) {
    throw std::runtime_error("the env seed state is for another num_envs");
  }
  VectorEnv::SeedState seeds;
  for (int k = 0; k < venv.num_envs(); ++k) {
    std::array<std::uint64_t, 4> s{};
    for (int j = 0; j < 4; ++j) {
      s[j] = static_cast<std::uint64_t>(streams[4 * k + j].item<std::int64_t>());
    }
    seeds.streams.push_back(s);
    seeds.episode_seeds.push_back(
        static_cast<std::uint64_t>(episode_seeds[k].item<std::int64_t>()));
  }
  venv.restore(seeds);
}

}  // namespace auvtrack::rl
