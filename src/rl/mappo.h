// Multi-agent PPO (the paper's PPO baseline in its multi-agent form): decentralised
// squashed-Gaussian actors (the same MultiAgentActor as MASAC, so that eval loads policy.pt
// unchanged) and one centralised value function V(global state) with one head for a team
// reward or one per agent (the same rule as the off-policy trainer).
//
// Decisions (docs: this header is the reference):
// - Acting samples z = mean + std·ε (ε from the agent's own generator) and sends a = tanh z to
//   the env. The rollout stores the pre-squash z; the ratio recomputes the exact log-density of
//   the squashed sample, log N(z; mean, std) − log(1 − tanh²z), at the stored z (the tanh
//   correction does not depend on the parameters, so the ratio is the Gaussian ratio, and it is
//   exactly 1 before the first gradient step).
// - Entropy bonus: the entropy of the pre-squash Gaussian, Σ(log std + ½·log 2πe), averaged over
//   agents and samples (the squashed entropy has no closed form).
// - Value targets are normalised by running moments of all returns seen so far, per head
//   (MAPPO's "ValueNorm", Yu et al. 2022): the critic predicts normalised values, GAE uses them
//   denormalised, and value_clip is in normalised units. Without it the default value_clip of
//   0.2 would freeze a critic whose returns are in the hundreds.
// - Advantages are normalised once per rollout batch (mean 0, std 1 over all samples and heads).
// - Loss = −clipped surrogate (mean over samples and agents; agent i uses its own head's
//   advantage when the reward is split, the team advantage otherwise) − entropy_coef·entropy
//   + value_coef·½·max((V − R)², (V_clipped − R)²). One Adam (ppo_lr) over actor and critic;
//   grad_clip_norm clips each network's gradient norm separately. `threads` is unused (one
//   learner thread; results never depend on it).
#pragma once

#include <memory>

#include "config/train_config.h"
#include "rl/agent.h"
#include "rl/networks.h"
#include "rl/rollout_buffer.h"

namespace auvtrack::rl {

// Running mean and variance of the value targets, per head (all samples weigh the same).
class ValueNormalizer {
 public:
  explicit ValueNormalizer(int heads);
  void update(const torch::Tensor& targets);  // [B, H]
  torch::Tensor normalize(const torch::Tensor& x) const;
  torch::Tensor denormalize(const torch::Tensor& x) const;
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

  static constexpr double kMinVariance = 1e-2;

 private:
  torch::Tensor std_() const;
  double count_ = 0.0;
  torch::Tensor mean_, m2_;  // [H] double
};

// One flattened rollout batch for an update; B = T·N samples.
struct PpoBatch {
  torch::Tensor observations;  // [B, L, obs]
  torch::Tensor states;        // [B, S]
  torch::Tensor pre_squash;    // [B, L, 1]
  torch::Tensor log_probs;     // [B, L] at collection
  torch::Tensor raw_values;    // [B, H] critic outputs at collection (normalised units)
  torch::Tensor advantages;    // [B, H] (normalised by update())
  torch::Tensor returns;       // [B, H] in reward units
};

class Mappo final : public OnPolicyAgent {
 public:
  // reward_heads: 1 for a team reward (Eq. 15), L for per-agent rewards.
  Mappo(const TrainConfig& config, int num_agents, int observation_size, int state_size,
        int reward_heads, std::uint64_t seed, int action_size = 1);

  // Samples with the agent's generator; raw_value is in normalised units.
  Decision act(const torch::Tensor& observations, const torch::Tensor& states) override;
  torch::Tensor value(const torch::Tensor& states) override;
  torch::Tensor denormalize(const torch::Tensor& raw_values) const;
  // log π of the stored pre-squash samples under the current actor, [B, L].
  torch::Tensor log_prob(const torch::Tensor& observations, const torch::Tensor& pre_squash);

  // ppo_epochs × minibatches gradient steps on one rollout batch. after_step sees each step's
  // stats (actor_loss, critic_loss, entropy, approx_kl, clip_fraction) right after it, e.g. to
  // stop on a non-finite loss. Returns the means over all steps, plus "ratio_error_first": max
  // |ratio − 1| over the first minibatch of the first epoch (0 up to float rounding).
  UpdateStats update(PpoBatch batch, const StepObserver& after_step);
  // GAE(λ) over the rollout (values denormalised), then update() on it as one batch.
  UpdateStats update(const RolloutBuffer& rollout, const torch::Tensor& last_values,
                     const StepObserver& after_step) override;

  void save(torch::serialize::OutputArchive& archive) override;
  void load(torch::serialize::InputArchive& archive) override;
  MultiAgentActor actor() override { return actor_; }

 private:
  TrainConfig config_;
  int num_agents_;
  int reward_heads_;
  at::Generator generator_;  // policy noise and minibatch permutations
  MultiAgentActor actor_;
  Mlp critic_;
  ValueNormalizer value_norm_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
};

}  // namespace auvtrack::rl
