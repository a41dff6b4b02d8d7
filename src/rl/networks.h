// Networks shared by the learning algorithms: MLPs, squashed-Gaussian and deterministic
// actors (one network per agent, or one shared network that also sees the agent's index),
// and centralised critics on the joint observation and joint action.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "config/train_config.h"

namespace auvtrack::rl {

// Linear layers with ReLU between them; no activation after the last one.
class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int input_size, const std::vector<int>& hidden_sizes, int output_size);
  torch::Tensor forward(torch::Tensor x);
  const std::vector<torch::nn::Linear>& layers() const { return layers_; }

 private:
  std::vector<torch::nn::Linear> layers_;
};
TORCH_MODULE(Mlp);

// Log-density of tanh(z), z ~ N(mean, exp(log_std)²), at the pre-squash sample z, summed over
// the last dimension. Uses log(1 − tanh(z)²) = 2·(log 2 − z − softplus(−2z)) for stability.
torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& z, const torch::Tensor& mean,
                                         const torch::Tensor& log_std);

// What an actor outputs: squashed-Gaussian heads, mean and log-std (MASAC, MAPPO), or a
// deterministic action (MADDPG).
enum class ActorHead { kSquashedGaussian, kDeterministic };
// The head each algorithm's actor has (policy.pt holds that actor).
ActorHead actor_head_of(Algorithm algorithm);

struct ActorShape {
  int num_agents = 1;
  int observation_size = 1;
  int action_size = 1;
  std::vector<int> hidden_sizes;
  ActorHead head = ActorHead::kSquashedGaussian;
  // One network for all agents, with a one-hot agent index appended to its input when
  // agent_index (without it the agents are told apart by their observations alone).
  bool shared = false;
  bool agent_index = true;
};

// The per-agent policies of L agents. Observations are [B, L, obs]; outputs [B, L, ...].
class MultiAgentActorImpl : public torch::nn::Module {
 public:
  explicit MultiAgentActorImpl(const ActorShape& shape);

  // Raw network heads: mean (and log-std if stochastic), each [B, L, action].
  std::pair<torch::Tensor, torch::Tensor> heads(const torch::Tensor& observations);

  struct Sample {
    torch::Tensor action;    // tanh-squashed, in (−1, 1), [B, L, A]
    torch::Tensor log_prob;  // [B, L]
  };
  // Reparameterised sample with the given standard-normal noise [B, L, A] (SAC).
  Sample sample(const torch::Tensor& observations, const torch::Tensor& noise);
  // tanh(mean): the deterministic action used for evaluation (and MADDPG's action).
  torch::Tensor mean_action(const torch::Tensor& observations);

  int num_agents() const { return num_agents_; }
  int action_size() const { return action_size_; }
  bool shared() const { return shared_; }
  bool reads_agent_index() const { return agent_index_; }
  bool stochastic() const { return stochastic_; }
  // The networks: one if shared, else one per agent in agent order.
  const std::vector<Mlp>& networks() const { return networks_; }

  static constexpr double kLogStdMin = -5.0;
  static constexpr double kLogStdMax = 2.0;

 private:
  int num_agents_;
  int observation_size_;
  int action_size_;
  bool shared_;
  bool stochastic_;
  bool agent_index_;
  torch::Tensor agent_one_hot_;  // [L, L] buffer
  std::vector<Mlp> networks_;    // 1 if shared, else L
};
TORCH_MODULE(MultiAgentActor);

// A centralised critic Q(joint observation, joint action) with `num_heads` outputs
// (1 for a team reward, L for per-agent rewards). CriticView::kJoint: one MLP on the joint
// input in agent order, one output per head. kAgentCentred: one single-output MLP shared by the
// agents, evaluated for each agent i on the joint input rotated to start at i (agents i, i+1, …
// mod L), so every agent's experience trains the same function; with L heads Q_i is agent i's
// evaluation, with one head the mean of the agents' evaluations.
class CentralCriticImpl : public torch::nn::Module {
 public:
  CentralCriticImpl(int num_agents, int observation_size, int action_size,
                    const std::vector<int>& hidden_sizes, int num_heads,
                    CriticView view = CriticView::kJoint);
  // observations [B, L, obs], actions [B, L, A] → [B, heads]
  torch::Tensor forward(const torch::Tensor& observations, const torch::Tensor& actions);
  // forward() in two steps, so that critics of one shape evaluating the same batch (the twin
  // critics, their targets) arrange the input once: joint_input() gives [B, in] (joint) or
  // [B, L, in] (agent-centred), evaluate() the values of such an input.
  torch::Tensor joint_input(const torch::Tensor& observations, const torch::Tensor& actions) const;
  torch::Tensor evaluate(const torch::Tensor& joint_input);

  CriticView view() const { return view_; }
  int num_heads() const { return num_heads_; }
  const Mlp& network() const { return network_; }

 private:
  int num_agents_;
  int num_heads_;
  CriticView view_;
  torch::Tensor rotations_;  // [L·L] agent indices (i + k) mod L, row i = agent i's order
  Mlp network_;
};
TORCH_MODULE(CentralCritic);

// The networks of a training config, for agents with one action each (the yaw rate).
// action_size: numbers per agent's action (1 = the yaw rate; 2 with commanded surge).
MultiAgentActor make_actor(const TrainConfig& config, int num_agents, int observation_size,
                           ActorHead head, int action_size = 1);
CentralCritic make_critic(const TrainConfig& config, int num_agents, int observation_size,
                          int reward_heads, int action_size = 1);

// The parameters of some modules packed into one contiguous float buffer, and (when
// trainable) their gradients into another: the modules' parameters become views of values(),
// their gradients views of values().grad(). An optimiser step, a Polyak average or a copy is
// then one tensor operation instead of one per parameter; at width 64 the per-operation cost,
// not the arithmetic, bounds an update (bench/rl_update_bench.cpp). Every operation on the
// packed buffers is elementwise, so the result is the one of the per-parameter loops.
// Keep the modules alive as long as this (it holds no reference to them).
class PackedParameters {
 public:
  // Whether the packed parameters learn: kFrozen for targets and mirrors, which take no
  // gradients (the parameters stop requiring grad).
  enum class Gradients { kTrainable, kFrozen };
  // Packs the parameters of `modules` in order (Module::parameters() of each).
  PackedParameters(const std::vector<torch::nn::Module*>& modules, Gradients gradients);

  // The packed values, a leaf tensor; when kTrainable it requires grad and its grad() is the
  // packed gradient: give it (alone) to the optimiser.
  const torch::Tensor& values() const { return values_; }
  // Zeroes the packed gradient in place. Use this, never Optimizer::zero_grad(), which would
  // detach the gradient buffer from the modules' parameters.
  void zero_grad();
  std::int64_t size() const { return values_.numel(); }

 private:
  torch::Tensor values_;
};

// Adam over the packed values alone (the optimiser of a trainable PackedParameters).
std::unique_ptr<torch::optim::Adam> make_adam(const PackedParameters& parameters,
                                              double learning_rate);

// target ← (1 − τ)·target + τ·source (Algorithm 1, line 13); both packed from modules of the
// same shapes, in the same order.
void polyak_update(const PackedParameters& target, const PackedParameters& source, double tau);
// target ← source.
void hard_update(const PackedParameters& target, const PackedParameters& source);

// target ← (1 − τ)·target + τ·source, parameter by parameter (Algorithm 1, line 13).
void polyak_update(torch::nn::Module& target, const torch::nn::Module& source, double tau);
// target ← source, parameter by parameter.
void hard_update(torch::nn::Module& target, const torch::nn::Module& source);

// Total number of scalar parameters.
std::int64_t parameter_count(const torch::nn::Module& module);

}  // namespace auvtrack::rl
