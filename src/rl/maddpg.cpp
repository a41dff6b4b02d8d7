// MADDPG, top to bottom: networks, noisy acting, and one update = critic regression on
// y = r + γ(1 − d)·Q_t(s', μ_t(s')), actor ascent on Q(s, μ(s)), Polyak on both targets.
#include "rl/maddpg.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>

namespace auvtrack::rl {

Maddpg::Maddpg(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
               std::uint64_t seed, int action_size)
    : config_(config),
      num_agents_(num_agents),
      reward_heads_(reward_heads),
      generator_(at::detail::createCPUGenerator(seed)),
      noise_std_(config.noise_start),
      actor_(
          make_actor(config, num_agents, observation_size, ActorHead::kDeterministic, action_size)),
      actor_target_(
          make_actor(config, num_agents, observation_size, ActorHead::kDeterministic, action_size)),
      critic_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      critic_target_(make_critic(config, num_agents, observation_size, reward_heads, action_size)) {
  // One packed buffer per network (networks.h): optimiser and Polyak steps are one op each.
  using Modules = std::vector<torch::nn::Module*>;
  using enum PackedParameters::Gradients;
  actor_params_ = std::make_unique<PackedParameters>(Modules{actor_.get()}, kTrainable);
  actor_target_params_ = std::make_unique<PackedParameters>(Modules{actor_target_.get()}, kFrozen);
  critic_params_ = std::make_unique<PackedParameters>(Modules{critic_.get()}, kTrainable);
  critic_target_params_ =
      std::make_unique<PackedParameters>(Modules{critic_target_.get()}, kFrozen);
  hard_update(*actor_target_params_, *actor_params_);
  hard_update(*critic_target_params_, *critic_params_);
  actor_optimizer_ = make_adam(*actor_params_, config.actor_lr);
  critic_optimizer_ = make_adam(*critic_params_, config.critic_lr);
  make_fused_update(observation_size);
}

void Maddpg::make_fused_update(int observation_size) {
  // The fused passes are written for one action per agent; with more (commanded surge) the
  // LibTorch update runs, the same update to float rounding.
  if (config_.update_kernels != UpdateKernels::kFused || actor_->action_size() != 1) return;
  fused_ = std::make_unique<FusedDeterministicGradients>(
      config_, num_agents_, observation_size, reward_heads_,
      FusedDeterministicGradients::Networks{*actor_,
                                            *actor_target_,
                                            {critic_.get()},
                                            {critic_target_.get()},
                                            *actor_params_,
                                            *actor_target_params_,
                                            *critic_params_,
                                            *critic_target_params_},
      FusedDeterministicGradients::Smoothing{});
  if (config_.threads >= 2) {
    pool_ = std::make_unique<ThreadPool>(2);
    pool_->parallel_for(2, [](int, int) { at::init_num_threads(); });
  }
}

void Maddpg::on_env_steps(std::int64_t total_env_steps) {
  const double progress =
      std::min(1.0, static_cast<double>(total_env_steps) / config_.noise_decay_steps);
  noise_std_ = config_.noise_start + (config_.noise_end - config_.noise_start) * progress;
}

torch::Tensor Maddpg::act(const torch::Tensor& observations, Acting mode) {
  torch::NoGradGuard no_grad;
  torch::Tensor a = actor_->mean_action(observations);
  if (mode == Acting::kDeterministic) return a;
  return (a + noise_std_ * torch::randn(a.sizes(), generator_)).clamp(-1.0, 1.0);
}

UpdateStats Maddpg::update(const ReplayBatch& batch) {
  UpdateStats stats;
  if (fused_) {
    const auto r = fused_->critic_gradient(batch, nullptr, pool_.get());
    stats = {{"critic_loss", r.critic_loss}, {"q_mean", r.q_mean}};
  } else {
    stats = critic_gradient(batch, torch::Tensor());
  }
  clip_gradients({critic_params_->values()}, config_.grad_clip_norm);
  critic_optimizer_->step();

  // Every agent's action comes from its current actor; the (stepped) critic's gradient flows
  // to each.
  stats["actor_loss"] = fused_ ? fused_->actor_gradient(batch, pool_.get()) : actor_gradient(batch);
  clip_gradients({actor_params_->values()}, config_.grad_clip_norm);
  actor_optimizer_->step();

  polyak_update(*critic_target_params_, *critic_params_, config_.tau);
  polyak_update(*actor_target_params_, *actor_params_, config_.tau);
  return stats;
}

UpdateStats Maddpg::critic_gradient(const ReplayBatch& batch, const torch::Tensor&) {
  torch::Tensor target;
  {
    // y = r + γ(1 − d)·Q_t(s', μ_t(s')).
    torch::NoGradGuard no_grad;
    const torch::Tensor next_action = actor_target_->mean_action(batch.next_observations);
    target = batch.rewards + config_.gamma * (1.0 - batch.terminals) *
                                 critic_target_->forward(batch.next_observations, next_action);
  }
  const torch::Tensor q = critic_->forward(batch.observations, batch.actions);
  const torch::Tensor critic_loss = torch::mse_loss(q, target);
  critic_params_->zero_grad();
  critic_loss.backward();
  return {{"critic_loss", critic_loss.item<double>()}, {"q_mean", q.mean().item<double>()}};
}

double Maddpg::actor_gradient(const ReplayBatch& batch) {
  const torch::Tensor actor_loss =
      -critic_->forward(batch.observations, actor_->mean_action(batch.observations)).mean();
  actor_params_->zero_grad();
  actor_loss.backward();
  return actor_loss.item<double>();
}

DeterministicAgentState Maddpg::state() const {
  return deterministic_agent_state(*actor_params_, *actor_target_params_, *critic_params_,
                                   *critic_target_params_);
}

void Maddpg::save(torch::serialize::OutputArchive& archive) {
  save_module(archive, "actor", *actor_);
  save_module(archive, "actor_target", *actor_target_);
  save_module(archive, "critic", *critic_);
  save_module(archive, "critic_target", *critic_target_);
  save_optimizer(archive, "actor_optimizer", *actor_optimizer_);
  save_optimizer(archive, "critic_optimizer", *critic_optimizer_);
  archive.write("generator", generator_.get_state());
  archive.write("noise_std", torch::tensor(noise_std_, torch::kDouble));
}

void Maddpg::load(torch::serialize::InputArchive& archive) {
  load_module(archive, "actor", *actor_);
  load_module(archive, "actor_target", *actor_target_);
  load_module(archive, "critic", *critic_);
  load_module(archive, "critic_target", *critic_target_);
  load_optimizer(archive, "actor_optimizer", *actor_optimizer_);
  load_optimizer(archive, "critic_optimizer", *critic_optimizer_);
  torch::Tensor state, noise;
  archive.read("generator", state);
  generator_.set_state(state);
  archive.read("noise_std", noise);
  noise_std_ = noise.item<double>();
}

}  // namespace auvtrack::rl
