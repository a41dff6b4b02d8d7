// One MADDPG/MATD3 update's gradients by hand, read top to bottom: the shard's critic step
// (target actions from the target actors, smoothed for MATD3; every critic regressed on the
// minimum of the target critics), its actor step (μ(s) through the first critic), then the sum
// over shards. Every derivative is the one autograd takes of the LibTorch updates in
// maddpg.cpp and matd3.cpp.
#include "rl/deterministic_fused.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace auvtrack::rl {

namespace {

const float* float_data(const torch::Tensor& tensor, const char* what) {
  if (tensor.scalar_type() != torch::kFloat32 || !tensor.is_contiguous()) {
    throw std::invalid_argument(std::string("fused MADDPG/MATD3 update: ") + what +
                                " must be a contiguous float tensor");
  }
  return tensor.data_ptr<float>();
}

}  // namespace

DeterministicAgentState deterministic_agent_state(const PackedParameters& actor,
                                                  const PackedParameters& actor_target,
                                                  const PackedParameters& critics,
                                                  const PackedParameters& critic_targets) {
  const auto copy = [](const torch::Tensor& t) { return t.defined() ? t.detach().clone() : t; };
  return {copy(actor.values()),        copy(actor_target.values()),
          copy(critics.values()),      copy(critic_targets.values()),
          copy(actor.values().grad()), copy(critics.values().grad())};
}

// The buffers of one shard: its rows' inputs, activations, actions and gradient shares.
struct FusedDeterministicGradients::Shard {
  int first_sample = 0;
  int samples = 0;
  std::vector<std::vector<float>> actor_input;  // per actor network
  std::vector<DenseMlpPass> actor_pass;
  std::vector<float> d_actor_output;    // [actor rows, 1]
  std::vector<float> action, d_action;  // [sb, L]
  std::vector<float> critic_input;
  std::vector<DenseMlpPass> critic_pass;             // per critic (the targets reuse them)
  std::vector<std::vector<float>> q, d_q, d_output;  // per critic
  std::vector<float> q_next, target;                 // [sb, heads]
  std::vector<float> d_critic_input;                 // [critic rows, L] action columns
  std::vector<float> actor_gradient, critic_gradient;
  std::vector<double> squared_error;  // per critic
  double q1_sum = 0, actor_loss_sum = 0;
};

FusedDeterministicGradients::FusedDeterministicGradients(const TrainConfig& config, int num_agents,
                                                         int observation_size, int reward_heads,
                                                         const Networks& networks,
                                                         Smoothing smoothing)
    : num_agents_(num_agents),
      observation_size_(observation_size),
      reward_heads_(reward_heads),
      gamma_(config.gamma),
      smoothing_(smoothing),
      critic_layout_{num_agents, observation_size, reward_heads,
                     networks.critics.empty() ? CriticView::kJoint : networks.critics[0]->view()},
      actor_layout_{num_agents, observation_size, networks.actor.shared(),
                    networks.actor.reads_agent_index()} {
  if (networks.actor.action_size() != 1 || networks.actor.stochastic()) {
    throw std::invalid_argument(
        "the fused MADDPG/MATD3 update needs deterministic actors with one action per agent");
  }
  if (networks.critics.empty() || networks.critics.size() > 2 ||
      networks.critics.size() != networks.critic_targets.size()) {
    throw std::invalid_argument("the fused MADDPG/MATD3 update needs 1 or 2 critics and targets");
  }
  if (reward_heads != 1 && reward_heads != num_agents) {
    throw std::invalid_argument("the fused MADDPG/MATD3 update needs 1 or num_agents reward heads");
  }
  for (const Mlp& network : networks.actor.networks()) {
    actor_networks_.push_back(DenseMlp::of(*network, networks.actor_params));
  }
  for (const Mlp& network : networks.actor_target.networks()) {
    actor_target_networks_.push_back(DenseMlp::of(*network, networks.actor_target_params));
  }
  for (std::size_t c = 0; c < networks.critics.size(); ++c) {
    critics_.push_back(DenseMlp::of(*networks.critics[c]->network(), networks.critic_params));
    critic_targets_.push_back(
        DenseMlp::of(*networks.critic_targets[c]->network(), networks.critic_target_params));
    if (critics_.back().input_size() != critic_layout_.input_size()) {
      throw std::invalid_argument("fused MADDPG/MATD3 update: critic input size mismatch");
    }
  }
  actor_values_ = networks.actor_params.values().data_ptr<float>();
  actor_target_values_ = networks.actor_target_params.values().data_ptr<float>();
  critic_values_ = networks.critic_params.values().data_ptr<float>();
  critic_target_values_ = networks.critic_target_params.values().data_ptr<float>();
  actor_gradient_ = networks.actor_params.values().grad().data_ptr<float>();
  critic_gradient_ = networks.critic_params.values().grad().data_ptr<float>();
  actor_size_ = networks.actor_params.size();
  critic_size_ = networks.critic_params.size();
  shards_.resize(kShards);
  size_shards(config.batch_size);
}

FusedDeterministicGradients::~FusedDeterministicGradients() = default;

void FusedDeterministicGradients::size_shards(int batch_size) {
  batch_size_ = batch_size;
  const std::size_t critics = critics_.size();
  for (int s = 0; s < kShards; ++s) {
    Shard& shard = shards_[s];
    shard.first_sample = batch_size * s / kShards;
    shard.samples = batch_size * (s + 1) / kShards - shard.first_sample;
    const auto sb = static_cast<std::size_t>(shard.samples);
    const auto agents = static_cast<std::size_t>(num_agents_);
    const int actor_rows = actor_layout_.rows(shard.samples);
    shard.actor_input.resize(actor_networks_.size());
    shard.actor_pass.resize(actor_networks_.size());
    for (std::size_t g = 0; g < actor_networks_.size(); ++g) {
      shard.actor_input[g].resize(static_cast<std::size_t>(actor_rows) *
                                  static_cast<std::size_t>(actor_networks_[g].input_size()));
      actor_networks_[g].reserve(shard.actor_pass[g], actor_rows);
    }
    shard.d_actor_output.resize(static_cast<std::size_t>(actor_rows));
    shard.action.resize(sb * agents);
    shard.d_action.resize(sb * agents);
    const int critic_rows = shard.samples * critic_layout_.rows_per_sample();
    shard.critic_input.resize(static_cast<std::size_t>(critic_rows) *
                              static_cast<std::size_t>(critic_layout_.input_size()));
    shard.critic_pass.resize(critics);
    shard.q.resize(critics);
    shard.d_q.resize(critics);
    shard.d_output.resize(critics);
    const auto heads = static_cast<std::size_t>(reward_heads_);
    for (std::size_t c = 0; c < critics; ++c) {
      critics_[c].reserve(shard.critic_pass[c], critic_rows);
      shard.q[c].resize(sb * heads);
      shard.d_q[c].resize(sb * heads);
      shard.d_output[c].resize(static_cast<std::size_t>(critic_rows) *
                               static_cast<std::size_t>(critics_[c].output_size()));
    }
    shard.q_next.resize(sb * heads);
    shard.target.resize(sb * heads);
    shard.d_critic_input.resize(static_cast<std::size_t>(critic_rows) * agents);
    shard.actor_gradient.resize(static_cast<std::size_t>(actor_size_));
    shard.critic_gradient.resize(static_cast<std::size_t>(critic_size_));
    shard.squared_error.resize(critics);
  }
}

int FusedDeterministicGradients::prepare(const ReplayBatch& batch) {
  const auto batch_size = batch.observations.size(0);
  if (batch_size < 1 || batch_size > std::numeric_limits<int>::max() / (4 * num_agents_)) {
    throw std::invalid_argument("fused MADDPG/MATD3 update: batch size out of range");
  }
  if (batch_size != batch_size_) size_shards(static_cast<int>(batch_size));
  return batch_size_;
}

void FusedDeterministicGradients::run_shards(ThreadPool* pool,
                                             const std::function<void(Shard&)>& work) {
  if (pool != nullptr && pool->num_threads() >= 2) {
    pool->parallel_for(kShards, [&](int begin, int end) {
      for (int s = begin; s < end; ++s) work(shards_[s]);
    });
  } else {
    for (Shard& shard : shards_) work(shard);
  }
}

FusedDeterministicGradients::CriticResult FusedDeterministicGradients::critic_gradient(
    const ReplayBatch& batch, const float* next_noise, ThreadPool* pool) {
  if (smoothing_.enabled != (next_noise != nullptr)) {
    throw std::invalid_argument(
        "fused MATD3 update: smoothing noise given without smoothing, or "
        "smoothing without noise");
  }
  prepare(batch);
  run_shards(pool, [&](Shard& shard) { critic_shard(shard, batch, next_noise); });
  add_shard_shares(critic_gradient_, critic_size_, shards_, &Shard::critic_gradient);
  CriticResult result;
  const double values = static_cast<double>(batch_size_) * reward_heads_;
  for (std::size_t c = 0; c < critics_.size(); ++c) {
    double error = 0;
    for (const Shard& shard : shards_) error += shard.squared_error[c];
    result.critic_loss += error / values;
  }
  double q1_sum = 0;
  for (const Shard& shard : shards_) q1_sum += shard.q1_sum;
  result.q_mean = q1_sum / values;
  return result;
}

double FusedDeterministicGradients::actor_gradient(const ReplayBatch& batch, ThreadPool* pool) {
  prepare(batch);
  run_shards(pool, [&](Shard& shard) { actor_shard(shard, batch); });
  add_shard_shares(actor_gradient_, actor_size_, shards_, &Shard::actor_gradient);
  double loss = 0;
  for (const Shard& shard : shards_) loss += shard.actor_loss_sum;
  return loss / (static_cast<double>(batch_size_) * reward_heads_);
}

void FusedDeterministicGradients::critic_shard(Shard& shard, const ReplayBatch& batch,
                                               const float* next_noise) {
  const int sb = shard.samples;
  const int agents = num_agents_;
  const int heads = reward_heads_;
  std::fill(shard.squared_error.begin(), shard.squared_error.end(), 0.0);
  shard.q1_sum = 0;
  if (sb == 0) {
    std::fill(shard.critic_gradient.begin(), shard.critic_gradient.end(), 0.0F);
    return;
  }
  const std::size_t obs_offset = static_cast<std::size_t>(shard.first_sample) * agents *
                                 static_cast<std::size_t>(observation_size_);
  const std::size_t agent_offset = static_cast<std::size_t>(shard.first_sample) * agents;
  const float* observations = float_data(batch.observations, "observations") + obs_offset;
  const float* next_observations =
      float_data(batch.next_observations, "next_observations") + obs_offset;
  const float* actions = float_data(batch.actions, "actions") + agent_offset;
  const float* rewards =
      float_data(batch.rewards, "rewards") + static_cast<std::size_t>(shard.first_sample) * heads;
  const float* terminals = float_data(batch.terminals, "terminals") + shard.first_sample;
  const int critic_rows = sb * critic_layout_.rows_per_sample();
  const std::size_t critics = critics_.size();

  // y = r + γ(1 − d)·min_c Q_t,c(s', ã'), ã' = μ_t(s') (smoothed for MATD3).
  act(shard, actor_target_networks_, actor_target_values_, next_observations);
  if (smoothing_.enabled) {
    const auto noise_scale = static_cast<float>(smoothing_.policy_noise);
    const auto clip = static_cast<float>(smoothing_.noise_clip);
    for (int k = 0; k < sb * agents; ++k) {
      const float noise = std::clamp(noise_scale * next_noise[agent_offset + k], -clip, clip);
      shard.action[k] = std::clamp(shard.action[k] + noise, -1.0F, 1.0F);
    }
  }
  critic_layout_.fill_input(sb, next_observations, shard.action.data(), shard.critic_input.data());
  for (std::size_t c = 0; c < critics; ++c) {
    critic_targets_[c].forward(critic_target_values_, shard.critic_input.data(), critic_rows,
                               shard.critic_pass[c]);
    critic_layout_.values(sb, shard.critic_pass[c].output.data(), shard.q[c].data());
  }
  for (int b = 0; b < sb; ++b) {
    const float continuing = 1.0F - terminals[b];
    for (int h = 0; h < heads; ++h) {
      const int k = b * heads + h;
      float q_next = shard.q[0][k];
      for (std::size_t c = 1; c < critics; ++c) q_next = std::min(q_next, shard.q[c][k]);
      shard.target[k] = rewards[k] + static_cast<float>(gamma_) * continuing * q_next;
    }
  }
  // Every critic regresses on the target: loss = Σ_c MSE(Q_c, y).
  critic_layout_.fill_input(sb, observations, actions, shard.critic_input.data());
  const double mse_scale = 2.0 / (static_cast<double>(batch_size_) * heads);
  for (std::size_t c = 0; c < critics; ++c) {
    critics_[c].forward(critic_values_, shard.critic_input.data(), critic_rows,
                        shard.critic_pass[c]);
    critic_layout_.values(sb, shard.critic_pass[c].output.data(), shard.q[c].data());
    for (int k = 0; k < sb * heads; ++k) {
      const double e = static_cast<double>(shard.q[c][k]) - shard.target[k];
      shard.squared_error[c] += e * e;
      if (c == 0) shard.q1_sum += shard.q[c][k];
      shard.d_q[c][k] = static_cast<float>(mse_scale * e);
    }
    critic_layout_.output_gradient(sb, shard.d_q[c].data(), shard.d_output[c].data());
    critics_[c].backward(critic_values_, shard.d_output[c].data(), shard.critic_pass[c],
                         shard.critic_gradient.data());
  }
}

void FusedDeterministicGradients::actor_shard(Shard& shard, const ReplayBatch& batch) {
  const int sb = shard.samples;
  const int agents = num_agents_;
  const int heads = reward_heads_;
  shard.actor_loss_sum = 0;
  if (sb == 0) {
    std::fill(shard.actor_gradient.begin(), shard.actor_gradient.end(), 0.0F);
    return;
  }
  const std::size_t obs_offset = static_cast<std::size_t>(shard.first_sample) * agents *
                                 static_cast<std::size_t>(observation_size_);
  const float* observations = float_data(batch.observations, "observations") + obs_offset;
  const int critic_rows = sb * critic_layout_.rows_per_sample();
  // loss = −mean Q_1(s, μ(s)) over the batch and the heads.
  act(shard, actor_networks_, actor_values_, observations);
  critic_layout_.fill_input(sb, observations, shard.action.data(), shard.critic_input.data());
  critics_[0].forward(critic_values_, shard.critic_input.data(), critic_rows, shard.critic_pass[0]);
  critic_layout_.values(sb, shard.critic_pass[0].output.data(), shard.q[0].data());
  const float d_q = -1.0F / static_cast<float>(static_cast<double>(batch_size_) * heads);
  for (int k = 0; k < sb * heads; ++k) {
    shard.actor_loss_sum -= shard.q[0][k];
    shard.d_q[0][k] = d_q;
  }
  critic_layout_.output_gradient(sb, shard.d_q[0].data(), shard.d_output[0].data());
  const int action_column = agents * observation_size_;
  critics_[0].backward(critic_values_, shard.d_output[0].data(), shard.critic_pass[0], nullptr,
                       shard.d_critic_input.data(), action_column, agents);
  std::fill(shard.d_action.begin(), shard.d_action.end(), 0.0F);
  critic_layout_.add_action_gradient(sb, shard.d_critic_input.data(), shard.d_action.data());
  // a = tanh(out): ∂out = ∂a·(1 − a²).
  for (std::size_t g = 0; g < actor_networks_.size(); ++g) {
    const int rows = actor_layout_.rows(sb);
    for (int r = 0; r < rows; ++r) {
      const int k = actor_layout_.agent_entry(static_cast<int>(g), r);
      const float a = shard.action[k];
      shard.d_actor_output[r] = shard.d_action[k] * (1.0F - a * a);
    }
    actor_networks_[g].backward(actor_values_, shard.d_actor_output.data(), shard.actor_pass[g],
                                shard.actor_gradient.data());
  }
}

void FusedDeterministicGradients::act(Shard& shard, const std::vector<DenseMlp>& networks,
                                      const float* values, const float* observations) {
  const int sb = shard.samples;
  for (std::size_t g = 0; g < networks.size(); ++g) {
    const DenseMlp& network = networks[g];
    float* input = shard.actor_input[g].data();
    const int rows = actor_layout_.rows(sb);
    actor_layout_.fill_input(static_cast<int>(g), sb, observations, network.input_size(), input);
    network.forward(values, input, rows, shard.actor_pass[g]);
    const float* out = shard.actor_pass[g].output.data();  // [rows, 1]
    for (int r = 0; r < rows; ++r) {
      shard.action[actor_layout_.agent_entry(static_cast<int>(g), r)] = std::tanh(out[r]);
    }
  }
}

}  // namespace auvtrack::rl
