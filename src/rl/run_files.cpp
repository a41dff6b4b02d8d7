#include "rl/run_files.h"

#include <fmt/format.h>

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
  return h;
}

CheckpointHeader policy_header(const RunConfig& run, const TrackingEnv& env) {
  CheckpointHeader h;
  h.kind = "policy";
  h.algorithm = algorithm_name(run.train.algorithm);
  h.scenario_toml = scenario_to_toml(run.scenario);
  h.num_agents = env.num_agents();
  h.observation_size = env.observation_size();
  h.hidden_sizes.assign(run.train.hidden_sizes.begin(), run.train.hidden_sizes.end());
  h.shared_actor = run.train.shared_actor;
  return h;
}

}  // namespace auvtrack::rl
