#include "rl/networks.h"

#include <cmath>
#include <stdexcept>

namespace auvtrack::rl {

MlpImpl::MlpImpl(int input_size, const std::vector<int>& hidden_sizes, int output_size) {
  int in = input_size;
  std::vector<int> sizes = hidden_sizes;
  sizes.push_back(output_size);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    layers_.push_back(
        register_module("linear" + std::to_string(k), torch::nn::Linear(in, sizes[k])));
    in = sizes[k];
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t k = 0; k < layers_.size(); ++k) {
    x = layers_[k]->forward(x);
    if (k + 1 < layers_.size()) x = torch::relu(x);
  }
  return x;
}

torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& z, const torch::Tensor& mean,
                                         const torch::Tensor& log_std) {
  const double half_log_two_pi = 0.5 * std::log(2.0 * M_PI);
  const torch::Tensor gaussian =
      -0.5 * ((z - mean) / log_std.exp()).pow(2) - log_std - half_log_two_pi;
  const torch::Tensor log_det = 2.0 * (std::log(2.0) - z - torch::softplus(-2.0 * z));
  return (gaussian - log_det).sum(-1);
}

ActorHead actor_head_of(Algorithm algorithm) {
  return learner_spec(algorithm).deterministic_actor ? ActorHead::kDeterministic
                                                     : ActorHead::kSquashedGaussian;
}

MultiAgentActorImpl::MultiAgentActorImpl(const ActorShape& shape)
    : num_agents_(shape.num_agents),
      observation_size_(shape.observation_size),
      action_size_(shape.action_size),
      shared_(shape.shared),
      stochastic_(shape.head == ActorHead::kSquashedGaussian),
      agent_index_(shape.shared && shape.agent_index) {
  const int outputs = stochastic_ ? 2 * action_size_ : action_size_;
  agent_one_hot_ = register_buffer("agent_one_hot", torch::eye(num_agents_));
  if (shared_) {
    const int inputs = observation_size_ + (agent_index_ ? num_agents_ : 0);
    networks_.push_back(register_module("shared", Mlp(inputs, shape.hidden_sizes, outputs)));
  } else {
    for (int i = 0; i < num_agents_; ++i) {
      networks_.push_back(register_module("agent" + std::to_string(i),
                                          Mlp(observation_size_, shape.hidden_sizes, outputs)));
    }
  }
}

std::pair<torch::Tensor, torch::Tensor> MultiAgentActorImpl::heads(
    const torch::Tensor& observations) {
  torch::Tensor out;
  if (shared_ && !agent_index_) {
    out = networks_[0]->forward(observations);
  } else if (shared_) {
    const auto batch = observations.size(0);
    const torch::Tensor index =
        agent_one_hot_.unsqueeze(0).expand({batch, num_agents_, num_agents_});
    out = networks_[0]->forward(torch::cat({observations, index}, -1));
  } else {
    std::vector<torch::Tensor> per_agent;
    per_agent.reserve(num_agents_);
    for (int i = 0; i < num_agents_; ++i) {
      per_agent.push_back(networks_[i]->forward(observations.select(1, i)));
    }
    out = torch::stack(per_agent, 1);
  }
  if (!stochastic_) return {out, torch::Tensor()};
  torch::Tensor mean = out.narrow(-1, 0, action_size_);
  torch::Tensor log_std = out.narrow(-1, action_size_, action_size_).clamp(kLogStdMin, kLogStdMax);
  return {mean, log_std};
}

MultiAgentActorImpl::Sample MultiAgentActorImpl::sample(const torch::Tensor& observations,
                                                        const torch::Tensor& noise) {
  auto [mean, log_std] = heads(observations);
  const torch::Tensor z = mean + log_std.exp() * noise;
  return {torch::tanh(z), squashed_gaussian_log_prob(z, mean, log_std)};
}

torch::Tensor MultiAgentActorImpl::mean_action(const torch::Tensor& observations) {
  return torch::tanh(heads(observations).first);
}

CentralCriticImpl::CentralCriticImpl(int num_agents, int observation_size, int action_size,
                                     const std::vector<int>& hidden_sizes, int num_heads,
                                     CriticView view)
    : num_agents_(num_agents),
      num_heads_(num_heads),
      view_(view),
      network_(register_module("network",
                               Mlp(num_agents * (observation_size + action_size), hidden_sizes,
                                   view == CriticView::kJoint ? num_heads : 1))) {
  if (view == CriticView::kAgentCentred && num_heads != 1 && num_heads != num_agents) {
    throw std::invalid_argument("an agent-centred critic has 1 or num_agents heads");
  }
  std::vector<std::int64_t> order;
  for (int i = 0; i < num_agents; ++i) {
    for (int k = 0; k < num_agents; ++k) order.push_back((i + k) % num_agents);
  }
  rotations_ = torch::tensor(order, torch::kLong);
}

torch::Tensor CentralCriticImpl::forward(const torch::Tensor& observations,
                                         const torch::Tensor& actions) {
  return evaluate(joint_input(observations, actions));
}

torch::Tensor CentralCriticImpl::joint_input(const torch::Tensor& observations,
                                             const torch::Tensor& actions) const {
  const auto batch = observations.size(0);
  if (view_ == CriticView::kJoint) {
    return torch::cat({observations.reshape({batch, -1}), actions.reshape({batch, -1})}, -1);
  }
  // Row i of [B, L, ·] holds the joint input seen from agent i.
  return torch::cat({observations.index_select(1, rotations_).reshape({batch, num_agents_, -1}),
                     actions.index_select(1, rotations_).reshape({batch, num_agents_, -1})},
                    -1);
}

torch::Tensor CentralCriticImpl::evaluate(const torch::Tensor& joint_input) {
  if (view_ == CriticView::kJoint) return network_->forward(joint_input);
  const torch::Tensor q = network_->forward(joint_input).squeeze(-1);  // [B, L]
  return num_heads_ == 1 ? q.mean(-1, true) : q;
}

MultiAgentActor make_actor(const TrainConfig& config, int num_agents, int observation_size,
                           ActorHead head, int action_size) {
  return MultiAgentActor(ActorShape{.num_agents = num_agents,
                                    .observation_size = observation_size,
                                    .action_size = action_size,
                                    .hidden_sizes = config.hidden_sizes,
                                    .head = head,
                                    .shared = config.shared_actor,
                                    .agent_index = config.actor_agent_index});
}

CentralCritic make_critic(const TrainConfig& config, int num_agents, int observation_size,
                          int reward_heads, int action_size) {
  return CentralCritic(num_agents, observation_size, action_size, config.hidden_sizes, reward_heads,
                       config.critic_view);
}

void polyak_update(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const auto target_params = target.parameters();
  const auto source_params = source.parameters();
  for (std::size_t k = 0; k < target_params.size(); ++k) {
    target_params[k].mul_(1.0 - tau).add_(source_params[k], tau);
  }
}

void hard_update(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  const auto target_params = target.parameters();
  const auto source_params = source.parameters();
  for (std::size_t k = 0; k < target_params.size(); ++k) target_params[k].copy_(source_params[k]);
}

PackedParameters::PackedParameters(const std::vector<torch::nn::Module*>& modules,
                                   Gradients gradient_mode) {
  const bool trainable = gradient_mode == Gradients::kTrainable;
  std::vector<torch::Tensor> parameters;
  for (torch::nn::Module* m : modules) {
    for (torch::Tensor& p : m->parameters()) parameters.push_back(p);
  }
  std::int64_t total = 0;
  for (const torch::Tensor& p : parameters) total += p.numel();
  torch::NoGradGuard no_grad;
  values_ = torch::empty({total}, torch::kFloat32);
  const torch::Tensor gradients =
      trainable ? torch::zeros({total}, torch::kFloat32) : torch::Tensor();
  std::int64_t offset = 0;
  for (torch::Tensor& p : parameters) {
    const std::int64_t n = p.numel();
    torch::Tensor slot = values_.narrow(0, offset, n).view(p.sizes());
    slot.copy_(p);
    p.set_data(slot);  // the parameter now aliases its slot (same autograd identity)
    p.set_requires_grad(trainable);
    // AccumulateGrad adds into a defined gradient in place, so gradients land in the slots.
    if (trainable) p.mutable_grad() = gradients.narrow(0, offset, n).view(p.sizes());
    offset += n;
  }
  if (trainable) {
    values_.set_requires_grad(true);
    values_.mutable_grad() = gradients;
  }
}

void PackedParameters::zero_grad() { values_.mutable_grad().zero_(); }

std::unique_ptr<torch::optim::Adam> make_adam(const PackedParameters& parameters,
                                              double learning_rate) {
  return std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{parameters.values()},
                                              torch::optim::AdamOptions(learning_rate));
}

void polyak_update(const PackedParameters& target, const PackedParameters& source, double tau) {
  torch::NoGradGuard no_grad;
  target.values().mul_(1.0 - tau).add_(source.values(), tau);
}

void hard_update(const PackedParameters& target, const PackedParameters& source) {
  torch::NoGradGuard no_grad;
  target.values().copy_(source.values());
}

std::int64_t parameter_count(const torch::nn::Module& module) {
  std::int64_t n = 0;
  for (const auto& p : module.parameters()) n += p.numel();
  return n;
}

}  // namespace auvtrack::rl
