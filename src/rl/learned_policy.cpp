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
      action_size_(run_.scenario.auv.action_size()),
      observation_scratch_(static_cast<std::size_t>(num_agents) * observation_size),
      action_scratch_(static_cast<std::size_t>(num_agents) * action_size_) {}

void denormalise_actions(const AuvConfig& auv, const float* normalised, std::size_t count,
                         float* out) {
  const auto per_agent = static_cast<std::size_t>(auv.action_size());
  for (std::size_t k = 0; k < count; ++k) {
    const int dim = static_cast<int>(k % per_agent);
    out[k] = static_cast<float>(
        denormalise_action(normalised[k], auv.action_low(dim), auv.action_high(dim)));
  }
}

std::unique_ptr<LearnedPolicy> LearnedPolicy::load(const std::filesystem::path& run_dir,
                                                   const std::string& policy_file) {
  RunConfig run = read_run_config(run_dir);
  const TrackingEnv probe(run.scenario);
  MultiAgentActor actor = make_actor(run.train, probe.num_agents(), probe.observation_size(),
                                     actor_head_of(run.train.algorithm), probe.action_size());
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

void LearnedPolicy::act_batch(const float* observations, int n, float* actions) {
  torch::NoGradGuard no_grad;
  const torch::Tensor obs = torch::from_blob(const_cast<float*>(observations),
                                             {n, num_agents_, observation_size_}, torch::kFloat);
  const torch::Tensor u = actor_->mean_action(obs).contiguous();
  denormalise_actions(run_.scenario.auv, u.data_ptr<float>(),
                      static_cast<std::size_t>(n) * num_agents_ * action_size_, actions);
}

void LearnedPolicy::reset(const TrackingEnv& env, std::uint64_t) { check_env(env); }

void LearnedPolicy::check_env(const TrackingEnv& env) const {
  if (action_size_ == 2 && env.action_size() == 1) {
    throw std::invalid_argument(fmt::format(
        "a policy trained on scenario '{}' commands the surge speed (auv.surge = \"commanded\"); "
        "the env's scenario '{}' holds it: evaluate it on a scenario with commanded surge",
        run_.scenario.name, env.scenario().name));
  }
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
  act_batch(observation_scratch_.data(), 1, action_scratch_.data());
  for (int i = 0; i < num_agents_; ++i) {
    yaw_rates_radps[i] = action_scratch_[static_cast<std::size_t>(i) * action_size_];
  }
}

void LearnedPolicy::act_surge(const TrackingEnv& env, std::span<double> surge_mps) {
  if (action_size_ == 1) return Policy::act_surge(env, surge_mps);
  for (int i = 0; i < num_agents_; ++i) {
    surge_mps[i] = action_scratch_[static_cast<std::size_t>(i) * 2 + 1];
  }
}

}  // namespace auvtrack::rl
