// MAPPO, read top to bottom: the value normaliser, then the agent: acting, GAE over a full
// rollout, one PPO update over the rollout batch, its checkpoint state. The training run
// (training_run.h) collects the rollouts.
#include "rl/mappo.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <stdexcept>

namespace auvtrack::rl {

// ---------------------------------------------------------------------------------------------
// Value normalisation

ValueNormalizer::ValueNormalizer(int heads)
    : mean_(torch::zeros({heads}, torch::kDouble)), m2_(torch::zeros({heads}, torch::kDouble)) {}

void ValueNormalizer::update(const torch::Tensor& targets) {
  const torch::Tensor x = targets.to(torch::kDouble).reshape({-1, mean_.size(0)});
  const double n = static_cast<double>(x.size(0));
  if (n == 0.0) return;
  // Chan et al.'s parallel update of (count, mean, M2).
  const torch::Tensor batch_mean = x.mean(0);
  const torch::Tensor batch_m2 = (x - batch_mean).pow(2).sum(0);
  const double total = count_ + n;
  const torch::Tensor delta = batch_mean - mean_;
  mean_ = mean_ + delta * (n / total);
  m2_ = m2_ + batch_m2 + delta.pow(2) * (count_ * n / total);
  count_ = total;
}

torch::Tensor ValueNormalizer::std_() const {
  if (count_ == 0.0) return torch::ones_like(mean_);
  return (m2_ / count_).clamp_min(kMinVariance).sqrt();
}

torch::Tensor ValueNormalizer::normalize(const torch::Tensor& x) const {
  return ((x.to(torch::kDouble) - mean_) / std_()).to(x.scalar_type());
}

torch::Tensor ValueNormalizer::denormalize(const torch::Tensor& x) const {
  return (x.to(torch::kDouble) * std_() + mean_).to(x.scalar_type());
}

void ValueNormalizer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("value_norm/count", torch::tensor(count_, torch::kDouble));
  archive.write("value_norm/mean", mean_);
  archive.write("value_norm/m2", m2_);
}

void ValueNormalizer::load(torch::serialize::InputArchive& archive) {
  torch::Tensor count, mean, m2;
  archive.read("value_norm/count", count);
  archive.read("value_norm/mean", mean);
  archive.read("value_norm/m2", m2);
  if (mean.sizes() != mean_.sizes() || m2.sizes() != m2_.sizes()) {
    throw std::runtime_error("value_norm has the wrong number of heads");
  }
  count_ = count.item<double>();
  mean_ = mean.to(torch::kDouble).clone();
  m2_ = m2.to(torch::kDouble).clone();
}

// ---------------------------------------------------------------------------------------------
// The agent

Mappo::Mappo(const TrainConfig& config, int num_agents, int observation_size, int state_size,
             int reward_heads, std::uint64_t seed, int action_size)
    : config_(config),
      num_agents_(num_agents),
      reward_heads_(reward_heads),
      generator_(at::detail::createCPUGenerator(seed)),
      actor_(make_actor(config, num_agents, observation_size, ActorHead::kSquashedGaussian,
                        action_size)),
      critic_(state_size, config.hidden_sizes, reward_heads),
      value_norm_(reward_heads) {
  std::vector<torch::Tensor> parameters = actor_->parameters();
  for (const auto& p : critic_->parameters()) parameters.push_back(p);
  optimizer_ = std::make_unique<torch::optim::Adam>(
      parameters, torch::optim::AdamOptions(config.ppo_lr).eps(1e-5));
}

Mappo::Decision Mappo::act(const torch::Tensor& observations, const torch::Tensor& states) {
  torch::NoGradGuard no_grad;
  auto [mean, log_std] = actor_->heads(observations);
  const torch::Tensor noise = torch::randn(mean.sizes(), generator_);
  const torch::Tensor z = mean + log_std.exp() * noise;
  return {z, torch::tanh(z), squashed_gaussian_log_prob(z, mean, log_std),
          critic_->forward(states)};
}

torch::Tensor Mappo::value(const torch::Tensor& states) {
  torch::NoGradGuard no_grad;
  return value_norm_.denormalize(critic_->forward(states));
}

torch::Tensor Mappo::denormalize(const torch::Tensor& raw_values) const {
  return value_norm_.denormalize(raw_values);
}

torch::Tensor Mappo::log_prob(const torch::Tensor& observations, const torch::Tensor& pre_squash) {
  auto [mean, log_std] = actor_->heads(observations);
  return squashed_gaussian_log_prob(pre_squash, mean, log_std);
}

UpdateStats Mappo::update(const RolloutBuffer& rollout, const torch::Tensor& last_values,
                          const StepObserver& after_step) {
  const GaeResult gae =
      compute_gae(rollout.rewards(), denormalize(rollout.raw_values()), rollout.dones(),
                  rollout.bootstrap_values(), last_values, config_.gamma, config_.gae_lambda);
  // [T, N, ...] rows → one batch of B = T·N samples.
  const auto samples = [](const torch::Tensor& rows) { return rows.flatten(0, 1); };
  return update(
      PpoBatch{samples(rollout.observations()), samples(rollout.states()),
               samples(rollout.pre_squash()), samples(rollout.log_probs()),
               samples(rollout.raw_values()), samples(gae.advantages), samples(gae.returns)},
      after_step);
}

UpdateStats Mappo::update(PpoBatch batch, const StepObserver& after_step) {
  const std::int64_t samples = batch.observations.size(0);
  value_norm_.update(batch.returns);
  const torch::Tensor targets = value_norm_.normalize(batch.returns);
  const torch::Tensor advantages =
      (batch.advantages - batch.advantages.mean()) /
      ((batch.advantages - batch.advantages.mean()).pow(2).mean().sqrt() + 1e-8);
  const double half_log_two_pi_e = 0.5 * std::log(2.0 * M_PI * M_E);
  const double clip = config_.clip_ratio;
  const std::int64_t parts = config_.minibatches;

  UpdateStats sums;
  double ratio_error_first = 0.0;
  int steps = 0;
  for (int epoch = 0; epoch < config_.ppo_epochs; ++epoch) {
    const torch::Tensor order = torch::randperm(samples, generator_, torch::kLong);
    for (std::int64_t part = 0; part < parts; ++part) {
      const std::int64_t begin = part * samples / parts, end = (part + 1) * samples / parts;
      const torch::Tensor index = order.slice(0, begin, end);
      const auto b = end - begin;

      // Clipped surrogate on each agent's ratio.
      auto [mean, log_std] = actor_->heads(batch.observations.index_select(0, index));
      const torch::Tensor log_prob =
          squashed_gaussian_log_prob(batch.pre_squash.index_select(0, index), mean, log_std);
      const torch::Tensor log_ratio = log_prob - batch.log_probs.index_select(0, index);
      const torch::Tensor ratio = log_ratio.exp();  // [b, L]
      torch::Tensor advantage = advantages.index_select(0, index);
      if (reward_heads_ == 1) advantage = advantage.expand({b, num_agents_});
      const torch::Tensor surrogate =
          torch::min(ratio * advantage, ratio.clamp(1.0 - clip, 1.0 + clip) * advantage);
      const torch::Tensor policy_loss = -surrogate.mean();
      const torch::Tensor entropy = (log_std + half_log_two_pi_e).sum(-1).mean();

      // Value regression on normalised targets, optionally clipped around the old prediction.
      const torch::Tensor v = critic_->forward(batch.states.index_select(0, index));
      const torch::Tensor target = targets.index_select(0, index);
      torch::Tensor value_loss;
      if (config_.value_clip > 0.0) {
        const torch::Tensor v_old = batch.raw_values.index_select(0, index);
        const torch::Tensor v_clipped =
            v_old + (v - v_old).clamp(-config_.value_clip, config_.value_clip);
        value_loss = 0.5 * torch::max((v - target).pow(2), (v_clipped - target).pow(2)).mean();
      } else {
        value_loss = 0.5 * (v - target).pow(2).mean();
      }

      const torch::Tensor loss =
          policy_loss - config_.entropy_coef * entropy + config_.value_coef * value_loss;
      optimizer_->zero_grad();
      loss.backward();
      clip_gradients(actor_->parameters(), config_.grad_clip_norm);
      clip_gradients(critic_->parameters(), config_.grad_clip_norm);
      optimizer_->step();

      torch::NoGradGuard no_grad;
      if (epoch == 0 && part == 0) ratio_error_first = (ratio - 1.0).abs().max().item<double>();
      const UpdateStats stats = {
          {"actor_loss", policy_loss.item<double>()},
          {"critic_loss", value_loss.item<double>()},
          {"entropy", entropy.item<double>()},
          {"approx_kl", ((ratio - 1.0) - log_ratio).mean().item<double>()},
          {"clip_fraction", ((ratio - 1.0).abs() > clip).to(torch::kFloat).mean().item<double>()},
      };
      if (after_step) after_step(stats);
      for (const auto& [name, value] : stats) sums[name] += value;
      ++steps;
    }
  }
  for (auto& [name, value] : sums) value /= steps;
  sums["ratio_error_first"] = ratio_error_first;
  return sums;
}

void Mappo::save(torch::serialize::OutputArchive& archive) {
  save_module(archive, "actor", *actor_);
  save_module(archive, "critic", *critic_);
  value_norm_.save(archive);
  save_optimizer(archive, "optimizer", *optimizer_);
  archive.write("generator", generator_.get_state());
}

void Mappo::load(torch::serialize::InputArchive& archive) {
  load_module(archive, "actor", *actor_);
  load_module(archive, "critic", *critic_);
  value_norm_.load(archive);
  load_optimizer(archive, "optimizer", *optimizer_);
  torch::Tensor state;
  archive.read("generator", state);
  generator_.set_state(state);
}

}  // namespace auvtrack::rl
