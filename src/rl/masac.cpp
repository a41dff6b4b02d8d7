// MASAC, read top to bottom: construction (networks and optimisers), acting, and one
// update = critic step (Algorithm 1, lines 10–11) ∥ actor and α step (line 12), then the
// Polyak update of the target critics (line 13).
#include "rl/masac.h"

#include <ATen/CPUGeneratorImpl.h>

namespace auvtrack::rl {

Masac::Masac(const TrainConfig& config, int num_agents, int observation_size, int reward_heads,
             std::uint64_t seed, int action_size)
    : config_(config),
      num_agents_(num_agents),
      reward_heads_(reward_heads),
      action_size_(action_size),
      generator_(at::detail::createCPUGenerator(seed)),
      actor_(make_actor(config, num_agents, observation_size, ActorHead::kSquashedGaussian,
                        action_size)),
      q1_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q2_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q1_target_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q2_target_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      actor_mirror_(make_actor(config, num_agents, observation_size, ActorHead::kSquashedGaussian,
                               action_size)),
      q1_mirror_(make_critic(config, num_agents, observation_size, reward_heads, action_size)),
      q2_mirror_(make_critic(config, num_agents, observation_size, reward_heads, action_size)) {
  // Every network's parameters packed into one buffer per role (networks.h): the optimiser
  // steps, the Polyak update and the mirror refreshes are one tensor operation each.
  using Modules = std::vector<torch::nn::Module*>;
  using enum PackedParameters::Gradients;
  actor_params_ = std::make_unique<PackedParameters>(Modules{actor_.get()}, kTrainable);
  critic_params_ = std::make_unique<PackedParameters>(Modules{q1_.get(), q2_.get()}, kTrainable);
  critic_target_params_ =
      std::make_unique<PackedParameters>(Modules{q1_target_.get(), q2_target_.get()}, kFrozen);
  critic_mirror_params_ =
      std::make_unique<PackedParameters>(Modules{q1_mirror_.get(), q2_mirror_.get()}, kFrozen);
  actor_mirror_params_ = std::make_unique<PackedParameters>(Modules{actor_mirror_.get()}, kFrozen);
  // Line 2 of Algorithm 1: targets start equal to the critics.
  hard_update(*critic_target_params_, *critic_params_);
  refresh_mirrors();
  log_alpha_ = torch::full({num_agents}, std::log(config.alpha)).set_requires_grad(true);

  actor_optimizer_ = make_adam(*actor_params_, config.actor_lr);
  critic_optimizer_ = make_adam(*critic_params_, config.critic_lr);
  alpha_optimizer_ = std::make_unique<torch::optim::Adam>(
      std::vector<torch::Tensor>{log_alpha_}, torch::optim::AdamOptions(config.alpha_lr));
  // The fused passes are written for one action per agent; with more (commanded surge) the
  // LibTorch update runs, the same update to float rounding.
  if (config.update_kernels == UpdateKernels::kFused && action_size == 1) {
    fused_ = std::make_unique<FusedMasacGradients>(
        config, num_agents, observation_size, reward_heads,
        FusedMasacGradients::Networks{*actor_, *q1_, *q2_, *q1_target_, *q2_target_, *actor_params_,
                                      *critic_params_, *critic_target_params_});
  }
  if (config.threads >= 2) {
    pool_ = std::make_unique<ThreadPool>(2);
    // OpenMP's thread count is per thread: give the worker torch's setting (1), or each of
    // its ops would fan out over both cores and fight the other half of the update.
    pool_->parallel_for(2, [](int, int) { at::init_num_threads(); });
  }
}

torch::Tensor Masac::act(const torch::Tensor& observations, Acting mode) {
  torch::NoGradGuard no_grad;
  if (mode == Acting::kDeterministic) return actor_->mean_action(observations);
  const torch::Tensor noise =
      torch::randn({observations.size(0), num_agents_, action_size_}, generator_);
  return actor_->sample(observations, noise).action;
}

UpdateStats Masac::update(const ReplayBatch& batch) {
  const auto b = batch.observations.size(0);
  // All randomness is drawn here, so the two halves below are deterministic functions.
  const torch::Tensor next_noise = torch::randn({b, num_agents_, action_size_}, generator_);
  const torch::Tensor noise = torch::randn({b, num_agents_, action_size_}, generator_);
  const torch::Tensor alpha = log_alpha_.exp().detach();
  if (fused_) return fused_update(batch, next_noise, noise, alpha);

  UpdateStats critic_stats, actor_stats;
  if (pool_) {
    pool_->parallel_for(2, [&](int half, int) {
      if (half == 0) {
        actor_stats = update_actor_and_alpha(batch, noise);
      } else {
        critic_stats = update_critics(batch, next_noise, alpha);
      }
    });
  } else {
    critic_stats = update_critics(batch, next_noise, alpha);
    actor_stats = update_actor_and_alpha(batch, noise);
  }

  // Line 13: φ_t ← (1 − τ)·φ_t + τ·φ, then refresh the mirrors for the next update.
  polyak_update(*critic_target_params_, *critic_params_, config_.tau);
  refresh_mirrors();

  critic_stats.insert(actor_stats.begin(), actor_stats.end());
  return critic_stats;
}

UpdateStats Masac::update_critics(const ReplayBatch& batch, const torch::Tensor& next_noise,
                                  const torch::Tensor& alpha) {
  torch::Tensor target;
  {
    // Line 10: y = r + β(1 − d)(min_j Q_t,j(s', ã') − α log π(ã'|s')), ã' ~ π(·|s').
    torch::NoGradGuard no_grad;
    const auto next = actor_mirror_->sample(batch.next_observations, next_noise);
    const torch::Tensor next_input = q1_target_->joint_input(batch.next_observations, next.action);
    const torch::Tensor q_next =
        torch::min(q1_target_->evaluate(next_input), q2_target_->evaluate(next_input));
    const torch::Tensor entropy_term = next.log_prob * alpha;  // [B, L]
    // A team head pays every agent's entropy term; per-agent heads pay their own.
    const torch::Tensor soft =
        reward_heads_ == 1 ? q_next - entropy_term.sum(-1, true) : q_next - entropy_term;
    target = batch.rewards + config_.gamma * (1.0 - batch.terminals) * soft;
  }
  // Line 11: both critics regress on the same target.
  const torch::Tensor input = q1_->joint_input(batch.observations, batch.actions);
  const torch::Tensor q1 = q1_->evaluate(input);
  const torch::Tensor q2 = q2_->evaluate(input);
  const torch::Tensor loss = torch::mse_loss(q1, target) + torch::mse_loss(q2, target);
  critic_params_->zero_grad();
  loss.backward();
  clip_gradients(critic_optimizer_->param_groups()[0].params(), config_.grad_clip_norm);
  critic_optimizer_->step();
  return {{"critic_loss", loss.item<double>()}, {"q_mean", q1.mean().item<double>()}};
}

UpdateStats Masac::update_actor_and_alpha(const ReplayBatch& batch, const torch::Tensor& noise) {
  // Line 12: maximise min_j Q_j(s, ã) − α log π(ã|s) with every agent's action resampled.
  const auto current = actor_->sample(batch.observations, noise);
  const torch::Tensor q = torch::min(q1_mirror_->forward(batch.observations, current.action),
                                     q2_mirror_->forward(batch.observations, current.action));
  const torch::Tensor alpha = log_alpha_.exp().detach();
  const torch::Tensor entropy_term = current.log_prob * alpha;  // [B, L]
  const torch::Tensor actor_loss = reward_heads_ == 1 ? (entropy_term.sum(-1, true) - q).mean()
                                                      : (entropy_term - q).mean() * num_agents_;
  actor_params_->zero_grad();
  actor_loss.backward();
  clip_gradients(actor_optimizer_->param_groups()[0].params(), config_.grad_clip_norm);
  actor_optimizer_->step();

  UpdateStats stats = {{"actor_loss", actor_loss.item<double>()},
                       {"entropy", -current.log_prob.mean().item<double>()}};
  if (config_.auto_alpha) {
    // α_i ← argmin −α_i·(log π_i + H_target), per agent; H_target = target_entropy per action
    // element.
    const double target_entropy = config_.target_entropy * action_size_;
    const torch::Tensor alpha_loss =
        -(log_alpha_ * (current.log_prob.detach() + target_entropy)).mean(0).sum();
    alpha_optimizer_->zero_grad();
    alpha_loss.backward();
    alpha_optimizer_->step();
  }
  stats["alpha"] = log_alpha_.exp().mean().item<double>();
  return stats;
}

UpdateStats Masac::fused_update(const ReplayBatch& batch, const torch::Tensor& next_noise,
                                const torch::Tensor& noise, const torch::Tensor& alpha) {
  // Lines 10–12 in one pass over the batch: both gradients from the networks as they are, then
  // the steps in the order of the LibTorch update (critics, actor, α) and line 13.
  const torch::Tensor alpha_values = alpha.contiguous();
  const FusedMasacGradients::Result result =
      fused_->compute(batch, next_noise.data_ptr<float>(), noise.data_ptr<float>(),
                      alpha_values.data_ptr<float>(), pool_.get());
  clip_gradients(critic_optimizer_->param_groups()[0].params(), config_.grad_clip_norm);
  critic_optimizer_->step();
  clip_gradients(actor_optimizer_->param_groups()[0].params(), config_.grad_clip_norm);
  actor_optimizer_->step();
  if (config_.auto_alpha) {
    log_alpha_.mutable_grad() = torch::tensor(result.log_alpha_gradient, torch::kFloat32);
    alpha_optimizer_->step();
  }
  polyak_update(*critic_target_params_, *critic_params_, config_.tau);
  // The mirrors are not read by the fused update: nothing to refresh.
  return {{"critic_loss", result.critic_loss},
          {"q_mean", result.q_mean},
          {"actor_loss", result.actor_loss},
          {"entropy", result.entropy},
          {"alpha", log_alpha_.exp().mean().item<double>()}};
}

Masac::State Masac::state() const {
  auto copy = [](const torch::Tensor& t) { return t.defined() ? t.detach().clone() : t; };
  return {copy(actor_params_->values()),
          copy(critic_params_->values()),
          copy(critic_target_params_->values()),
          copy(log_alpha_),
          copy(actor_params_->values().grad()),
          copy(critic_params_->values().grad()),
          copy(log_alpha_.grad())};
}

void Masac::save(torch::serialize::OutputArchive& archive) {
  save_module(archive, "actor", *actor_);
  save_module(archive, "q1", *q1_);
  save_module(archive, "q2", *q2_);
  save_module(archive, "q1_target", *q1_target_);
  save_module(archive, "q2_target", *q2_target_);
  archive.write("log_alpha", log_alpha_.detach());
  save_optimizer(archive, "actor_optimizer", *actor_optimizer_);
  save_optimizer(archive, "critic_optimizer", *critic_optimizer_);
  save_optimizer(archive, "alpha_optimizer", *alpha_optimizer_);
  archive.write("generator", generator_.get_state());
}

void Masac::load(torch::serialize::InputArchive& archive) {
  load_module(archive, "actor", *actor_);
  load_module(archive, "q1", *q1_);
  load_module(archive, "q2", *q2_);
  load_module(archive, "q1_target", *q1_target_);
  load_module(archive, "q2_target", *q2_target_);
  torch::Tensor log_alpha;
  archive.read("log_alpha", log_alpha);
  if (log_alpha.sizes() != log_alpha_.sizes()) {
    throw std::runtime_error("log_alpha has the wrong number of agents");
  }
  {
    torch::NoGradGuard no_grad;
    log_alpha_.copy_(log_alpha);
  }
  load_optimizer(archive, "actor_optimizer", *actor_optimizer_);
  load_optimizer(archive, "critic_optimizer", *critic_optimizer_);
  load_optimizer(archive, "alpha_optimizer", *alpha_optimizer_);
  torch::Tensor state;
  archive.read("generator", state);
  generator_.set_state(state);
  refresh_mirrors();
}

void Masac::refresh_mirrors() {
  hard_update(*critic_mirror_params_, *critic_params_);
  hard_update(*actor_mirror_params_, *actor_params_);
}

}  // namespace auvtrack::rl
