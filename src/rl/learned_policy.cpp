#include "rl/learned_policy.h"

#include <fmt/format.h>

#include "config/scenario_loader.h"
#include "rl/agent.h"
#include "rl/checkpoint.h"
#include "rl/run_files.h"

namespace auvtrack::rl {

LearnedPolicy::LearnedPolicy(RunConfig run, MultiAgentActor actor, int num_agents,
                             int observation_size)
    : run_(std::move(run)),
      actor_(std::move(actor)),
      num_agents_(num_agents),
      observation_size_(observation_size),
      observation_scratch_(static_cast<std::size_t>(num_agents) * observation_size) {}

std::unique_ptr<LearnedPolicy> LearnedPolicy::load(const std::filesystem::path& run_dir,
                                                   const std::string& policy_file) {
  RunConfig run = read_run_config(run_dir);
  const TrackingEnv probe(run.scenario);
  MultiAgentActor actor = make_actor(run.train, probe.num_agents(), probe.observation_size(),
                                     actor_head_of(run.train.algorithm));
  const std::filesystem::path path = run_dir / policy_file;
  torch::serialize::InputArchive archive;
  load_archive(archive, path);
  check_header(archive, policy_header(run, probe), path);
  try {
    load_module(archive, "actor", *actor);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("checkpoint '{}': {}", path.string(), e.what()));
  }
  actor->eval();
  return std::unique_ptr<LearnedPolicy>(
      new LearnedPolicy(std::move(run), actor, probe.num_agents(), probe.observation_size()));
}

std::unique_ptr<LearnedPolicy> LearnedPolicy::of_actor(RunConfig run, MultiAgentActor actor) {
  const TrackingEnv probe(run.scenario);
  return std::unique_ptr<LearnedPolicy>(
      new LearnedPolicy(std::move(run), actor, probe.num_agents(), probe.observation_size()));
}

void LearnedPolicy::act_batch(const float* observations, int n, float* yaw_rates_radps) {
  torch::NoGradGuard no_grad;
  const torch::Tensor obs = torch::from_blob(const_cast<float*>(observations),
                                             {n, num_agents_, observation_size_}, torch::kFloat);
  const torch::Tensor u = actor_->mean_action(obs).contiguous();
  const float* a = u.data_ptr<float>();
  const double lo = run_.scenario.auv.yaw_rate_min_radps, hi = run_.scenario.auv.yaw_rate_max_radps;
  for (std::int64_t k = 0; k < static_cast<std::int64_t>(n) * num_agents_; ++k) {
    yaw_rates_radps[k] = static_cast<float>(denormalise_action(a[k], lo, hi));
  }
}

void LearnedPolicy::reset(const TrackingEnv& env, std::uint64_t) { check_env(env); }

void LearnedPolicy::check_env(const TrackingEnv& env) const {
  if (env.num_agents() != num_agents_ || env.observation_size() != observation_size_) {
    throw std::invalid_argument(
        fmt::format("a policy trained on scenario '{}' takes {} agents x {} observations, the env "
                    "gives {} x {} "
                    "(evaluate it on the run's own scenario, which holds its observation settings)",
                    run_.scenario.name, num_agents_, observation_size_, env.num_agents(),
                    env.observation_size()));
  }
}

void LearnedPolicy::act(const TrackingEnv& env, std::span<double> yaw_rates_radps) {
  check_env(env);
  env.write_observations(observation_scratch_.data());
  std::vector<float> out(num_agents_);
  act_batch(observation_scratch_.data(), 1, out.data());
  for (int i = 0; i < num_agents_; ++i) yaw_rates_radps[i] = out[i];
}

}  // namespace auvtrack::rl
