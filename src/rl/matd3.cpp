// MATD3, top to bottom: networks, noisy acting, and one update = twin-critic regression on
// y = r + γ(1 − d)·min_j Q_t,j(s', ã'), ã' the smoothed target action; every policy_delay-th
// update also an actor ascent on Q1(s, μ(s)) and Polyak on all targets.
#include "rl/matd3.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>

namespace auvtrack::rl {

torch::Tensor smoothed_target_action(const torch::Tensor& target_action,
                                     const torch::Tensor& standard_noise, double policy_noise,
                                     double noise_clip) {
  const torch::Tensor noise = (policy_noise * standard_noise).clamp(-noise_clip, noise_clip);
  return (target_action + noise).clamp(-1.0, 1.0);
}

Matd3::Matd3(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
             std::uint64_t seed, int action_size)
    : config_(config),
      generator_(at::detail::createCPUGenerator(seed)),
      noise_std_(config.noise_start),
      actor_(
          make_actor(config, num_agents, observation_size, ActorHead::kDeterministic, action_size)),
      actor_target_(
          make_actor(config, num_agents, observation_size, ActorHead::kDeterministic, action_size)),
      q1_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q2_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q1_target_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q2_target_(make_critic(config, num_agents, observation_size, reward_heads, action_size)) {
  using Modules = std::vector<torch::nn::Module*>;
  using enum PackedParameters::Gradients;
  actor_params_ = std::make_unique<PackedParameters>(Modules{actor_.get()}, kTrainable);
  actor_target_params_ = std::make_unique<PackedParameters>(Modules{actor_target_.get()}, kFrozen);
  critic_params_ = std::make_unique<PackedParameters>(Modules{q1_.get(), q2_.get()}, kTrainable);
  critic_target_params_ =
      std::make_unique<PackedParameters>(Modules{q1_target_.get(), q2_target_.get()}, kFrozen);
  hard_update(*actor_target_params_, *actor_params_);
  hard_update(*critic_target_params_, *critic_params_);
  actor_optimizer_ = make_adam(*actor_params_, config.actor_lr);
  critic_optimizer_ = make_adam(*critic_params_, config.critic_lr);
  make_fused_update(num_agents, observation_size, reward_heads);
}

void Matd3::make_fused_update(int num_agents, int observation_size, int reward_heads) {
  // The fused passes are written for one action per agent; with more (commanded surge) the
  // LibTorch update runs, the same update to float rounding.
  if (config_.update_kernels != UpdateKernels::kFused || actor_->action_size() != 1) return;
  fused_ = std::make_unique<FusedDeterministicGradients>(
      config_, num_agents, observation_size, reward_heads,
      FusedDeterministicGradients::Networks{*actor_,
                                            *actor_target_,
                                            {q1_.get(), q2_.get()},
                                            {q1_target_.get(), q2_target_.get()},
                                            *actor_params_,
                                            *actor_target_params_,
                                            *critic_params_,
                                            *critic_target_params_},
      FusedDeterministicGradients::Smoothing{true, config_.policy_noise, config_.noise_clip});
  if (config_.threads >= 2) {
    pool_ = std::make_unique<ThreadPool>(2);
    pool_->parallel_for(2, [](int, int) { at::init_num_threads(); });
  }
}

void Matd3::on_env_steps(std::int64_t total_env_steps) {
  const double progress =
      std::min(1.0, static_cast<double>(total_env_steps) / config_.noise_decay_steps);
  noise_std_ = config_.noise_start + (config_.noise_end - config_.noise_start) * progress;
}

torch::Tensor Matd3::act(const torch::Tensor& observations, Acting mode) {
  torch::NoGradGuard no_grad;
  torch::Tensor a = actor_->mean_action(observations);
  if (mode == Acting::kDeterministic) return a;
  return (a + noise_std_ * torch::randn(a.sizes(), generator_)).clamp(-1.0, 1.0);
}

torch::Tensor Matd3::critic_target(const ReplayBatch& batch, const torch::Tensor& next_noise) {
  torch::NoGradGuard no_grad;
  const torch::Tensor next_action =
      smoothed_target_action(actor_target_->mean_action(batch.next_observations), next_noise,
                             config_.policy_noise, config_.noise_clip);
  const torch::Tensor next_input = q1_target_->joint_input(batch.next_observations, next_action);
  const torch::Tensor q_next =
      torch::min(q1_target_->evaluate(next_input), q2_target_->evaluate(next_input));
  return batch.rewards + config_.gamma * (1.0 - batch.terminals) * q_next;
}

UpdateStats Matd3::update(const ReplayBatch& batch) {
  const torch::Tensor& next_obs = batch.next_observations;
  const torch::Tensor next_noise =
      torch::randn({next_obs.size(0), next_obs.size(1), actor_->action_size()}, generator_);
  UpdateStats stats;
  if (fused_) {
    const auto r = fused_->critic_gradient(batch, next_noise.data_ptr<float>(), pool_.get());
    stats = {{"critic_loss", r.critic_loss}, {"q_mean", r.q_mean}};
  } else {
    stats = critic_gradient(batch, next_noise);
  }
  clip_gradients({critic_params_->values()}, config_.grad_clip_norm);
  critic_optimizer_->step();
  ++critic_updates_;
  if (critic_updates_ % config_.policy_delay != 0) return stats;

  // Delayed: the actor ascends Q1 (TD3 uses the first critic), then every target moves.
  stats["actor_loss"] = fused_ ? fused_->actor_gradient(batch, pool_.get()) : actor_gradient(batch);
  clip_gradients({actor_params_->values()}, config_.grad_clip_norm);
  actor_optimizer_->step();
  polyak_update(*critic_target_params_, *critic_params_, config_.tau);
  polyak_update(*actor_target_params_, *actor_params_, config_.tau);
  return stats;
}

UpdateStats Matd3::critic_gradient(const ReplayBatch& batch, const torch::Tensor& next_noise) {
  const torch::Tensor target = critic_target(batch, next_noise);
  // Both critics regress on the same target.
  const torch::Tensor input = q1_->joint_input(batch.observations, batch.actions);
  const torch::Tensor q1 = q1_->evaluate(input);
  const torch::Tensor critic_loss =
      torch::mse_loss(q1, target) + torch::mse_loss(q2_->evaluate(input), target);
  critic_params_->zero_grad();
  critic_loss.backward();
  return {{"critic_loss", critic_loss.item<double>()}, {"q_mean", q1.mean().item<double>()}};
}

double Matd3::actor_gradient(const ReplayBatch& batch) {
  const torch::Tensor actor_loss =
      -q1_->forward(batch.observations, actor_->mean_action(batch.observations)).mean();
  actor_params_->zero_grad();
  actor_loss.backward();
  return actor_loss.item<double>();
}

DeterministicAgentState Matd3::state() const {
  return deterministic_agent_state(*actor_params_, *actor_target_params_, *critic_params_,
                                   *critic_target_params_);
}

void Matd3::save(torch::serialize::OutputArchive& archive) {
  save_module(archive, "actor", *actor_);
  save_module(archive, "actor_target", *actor_target_);
  save_module(archive, "q1", *q1_);
  save_module(archive, "q2", *q2_);
  save_module(archive, "q1_target", *q1_target_);
  save_module(archive, "q2_target", *q2_target_);
  save_optimizer(archive, "actor_optimizer", *actor_optimizer_);
  save_optimizer(archive, "critic_optimizer", *critic_optimizer_);
  archive.write("generator", generator_.get_state());
  archive.write("noise_std", torch::tensor(noise_std_, torch::kDouble));
  archive.write("critic_updates", torch::tensor(critic_updates_));
}

void Matd3::load(torch::serialize::InputArchive& archive) {
  load_module(archive, "actor", *actor_);
  load_module(archive, "actor_target", *actor_target_);
  load_module(archive, "q1", *q1_);
  load_module(archive, "q2", *q2_);
  load_module(archive, "q1_target", *q1_target_);
  load_module(archive, "q2_target", *q2_target_);
  load_optimizer(archive, "actor_optimizer", *actor_optimizer_);
  load_optimizer(archive, "critic_optimizer", *critic_optimizer_);
  torch::Tensor state, noise, updates;
  archive.read("generator", state);
  generator_.set_state(state);
  archive.read("noise_std", noise);
  noise_std_ = noise.item<double>();
  archive.read("critic_updates", updates);
  critic_updates_ = updates.item<std::int64_t>();
}

}  // namespace auvtrack::rl
