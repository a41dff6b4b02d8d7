// One MASAC update's gradients by hand, read top to bottom: the shard's critic step (target
// with ã' ~ π(·|s'), both critics regressed on it), then its actor step (ã ~ π(·|s) through
// min(Q1, Q2) and the entropy term), then the sum over shards. Every derivative is the one
// autograd takes of the LibTorch update in masac.cpp and networks.cpp.
#include "rl/masac_fused.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace auvtrack::rl {

namespace {

// log 2π / 2, and log 2 of log(1 − tanh²z) = 2(log 2 − z − softplus(−2z)).
const double kHalfLogTwoPi = 0.5 * std::log(2.0 * M_PI);
const double kLogTwo = std::log(2.0);

double softplus(double x) { return std::max(x, 0.0) + std::log1p(std::exp(-std::abs(x))); }

const float* float_data(const torch::Tensor& tensor, const char* what) {
  if (tensor.scalar_type() != torch::kFloat32 || !tensor.is_contiguous()) {
    throw std::invalid_argument(std::string("fused MASAC update: ") + what +
                                " must be a contiguous float tensor");
  }
  return tensor.data_ptr<float>();
}

}  // namespace

// The buffers of one shard: its rows' inputs, activations, samples and gradient shares.
struct FusedMasacGradients::Shard {
  int first_sample = 0;  // first batch row of the shard
  int samples = 0;       // batch rows in the shard (sb)
  // Actor: one input matrix and pass per network (shared: rows (b, i); per agent: rows b).
  std::vector<std::vector<float>> actor_input;
  std::vector<DenseMlpPass> actor_pass;
  std::vector<float> d_actor_output;  // [actor rows, 2] per network, reused
  // Squashed-Gaussian sample per (b, i): the mean, the raw and clamped log-std, ε, tanh z.
  std::vector<float> mean, raw_log_std, log_std, noise, action, log_prob;
  // Critics: the input rows, two passes (Q1, Q2; the targets reuse them), values [sb, heads].
  std::vector<float> critic_input;
  std::array<DenseMlpPass, 2> critic_pass;
  std::vector<float> q1, q2, target, d_q1, d_q2, d_output1, d_output2;
  std::vector<float> d_critic_input;  // [critic rows, L] action columns
  std::vector<float> d_action, d_log_prob;
  // Gradient shares, laid out as the packed buffers.
  std::vector<float> actor_gradient, critic_gradient;
  // Sums for the stats and α (double: the shares are added across shards).
  double squared_error1 = 0, squared_error2 = 0, q1_sum = 0, actor_loss_sum = 0, log_prob_sum = 0;
  std::vector<double> agent_log_prob_sum;
};

FusedMasacGradients::FusedMasacGradients(const TrainConfig& config, int num_agents,
                                         int observation_size, int reward_heads,
                                         const Networks& networks)
    : num_agents_(num_agents),
      observation_size_(observation_size),
      reward_heads_(reward_heads),
      gamma_(config.gamma),
      target_entropy_(config.target_entropy),
      critic_layout_{num_agents, observation_size, reward_heads, networks.q1.view()},
      actor_layout_{num_agents, observation_size, networks.actor.shared(),
                    networks.actor.reads_agent_index()},
      critic_rows_per_sample_(critic_layout_.rows_per_sample()),
      critic_input_size_(critic_layout_.input_size()) {
  if (networks.actor.action_size() != 1) {
    throw std::invalid_argument("the fused MASAC update needs one action per agent");
  }
  if (reward_heads != 1 && reward_heads != num_agents) {
    throw std::invalid_argument("the fused MASAC update needs 1 or num_agents reward heads");
  }
  for (const Mlp& network : networks.actor.networks()) {
    actor_networks_.push_back(DenseMlp::of(*network, networks.actor_params));
  }
  q1_ = DenseMlp::of(*networks.q1.network(), networks.critic_params);
  q2_ = DenseMlp::of(*networks.q2.network(), networks.critic_params);
  q1_target_ = DenseMlp::of(*networks.q1_target.network(), networks.critic_target_params);
  q2_target_ = DenseMlp::of(*networks.q2_target.network(), networks.critic_target_params);
  if (q1_.input_size() != critic_input_size_) {
    throw std::invalid_argument("fused MASAC update: critic input size mismatch");
  }
  actor_values_ = networks.actor_params.values().data_ptr<float>();
  critic_values_ = networks.critic_params.values().data_ptr<float>();
  critic_target_values_ = networks.critic_target_params.values().data_ptr<float>();
  actor_gradient_ = networks.actor_params.values().grad().data_ptr<float>();
  critic_gradient_ = networks.critic_params.values().grad().data_ptr<float>();
  actor_size_ = networks.actor_params.size();
  critic_size_ = networks.critic_params.size();

  shards_.resize(kShards);
  size_shards(config.batch_size);
}

FusedMasacGradients::~FusedMasacGradients() = default;

void FusedMasacGradients::size_shards(int batch_size) {
  batch_size_ = batch_size;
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
    shard.d_actor_output.resize(static_cast<std::size_t>(actor_rows) * 2);
    for (auto* v : {&shard.mean, &shard.raw_log_std, &shard.log_std, &shard.noise, &shard.action,
                    &shard.log_prob, &shard.d_action, &shard.d_log_prob}) {
      v->resize(sb * agents);
    }
    const int critic_rows = shard.samples * critic_rows_per_sample_;
    shard.critic_input.resize(static_cast<std::size_t>(critic_rows) *
                              static_cast<std::size_t>(critic_input_size_));
    q1_.reserve(shard.critic_pass[0], critic_rows);
    q2_.reserve(shard.critic_pass[1], critic_rows);
    const auto heads = static_cast<std::size_t>(reward_heads_);
    for (auto* v : {&shard.q1, &shard.q2, &shard.target, &shard.d_q1, &shard.d_q2}) {
      v->resize(sb * heads);
    }
    shard.d_output1.resize(static_cast<std::size_t>(critic_rows) *
                           static_cast<std::size_t>(q1_.output_size()));
    shard.d_output2.resize(shard.d_output1.size());
    shard.d_critic_input.resize(static_cast<std::size_t>(critic_rows) * agents);
    shard.actor_gradient.resize(static_cast<std::size_t>(actor_size_));
    shard.critic_gradient.resize(static_cast<std::size_t>(critic_size_));
    shard.agent_log_prob_sum.resize(agents);
  }
}

FusedMasacGradients::Result FusedMasacGradients::compute(const ReplayBatch& batch,
                                                         const float* next_noise,
                                                         const float* noise, const float* alpha,
                                                         ThreadPool* pool) {
  const auto batch_size = batch.observations.size(0);
  if (batch_size < 1 || batch_size > std::numeric_limits<int>::max() / (4 * num_agents_)) {
    throw std::invalid_argument("fused MASAC update: batch size out of range");
  }
  // Another batch size (the config's is the usual one) sizes the shards anew.
  if (batch_size != batch_size_) size_shards(static_cast<int>(batch_size));
  if (pool != nullptr && pool->num_threads() >= 2) {
    pool->parallel_for(kShards, [&](int begin, int end) {
      for (int s = begin; s < end; ++s) {
        run_shard(shards_[s], batch, next_noise, noise, alpha, batch_size_);
      }
    });
  } else {
    for (Shard& shard : shards_) run_shard(shard, batch, next_noise, noise, alpha, batch_size_);
  }

  // The shares, added in shard order.
  add_shard_shares(critic_gradient_, critic_size_, shards_, &Shard::critic_gradient);
  add_shard_shares(actor_gradient_, actor_size_, shards_, &Shard::actor_gradient);
  Result result;
  double error1 = 0, error2 = 0, q1_sum = 0, actor_loss = 0, log_prob = 0;
  std::vector<double> agent_log_prob(static_cast<std::size_t>(num_agents_), 0.0);
  for (const Shard& shard : shards_) {
    error1 += shard.squared_error1;
    error2 += shard.squared_error2;
    q1_sum += shard.q1_sum;
    actor_loss += shard.actor_loss_sum;
    log_prob += shard.log_prob_sum;
    for (int i = 0; i < num_agents_; ++i) agent_log_prob[i] += shard.agent_log_prob_sum[i];
  }
  const double values = static_cast<double>(batch_size_) * reward_heads_;
  result.critic_loss = error1 / values + error2 / values;
  result.q_mean = q1_sum / values;
  result.actor_loss = actor_loss / batch_size_;
  result.entropy = -log_prob / (static_cast<double>(batch_size_) * num_agents_);
  for (int i = 0; i < num_agents_; ++i) {
    result.log_alpha_gradient.push_back(
        static_cast<float>(-(agent_log_prob[i] / batch_size_ + target_entropy_)));
  }
  return result;
}

void FusedMasacGradients::run_shard(Shard& shard, const ReplayBatch& batch, const float* next_noise,
                                    const float* noise, const float* alpha, int batch_size) {
  const int sb = shard.samples;
  const int agents = num_agents_;
  const int heads = reward_heads_;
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
  const int critic_rows = sb * critic_rows_per_sample_;
  shard.squared_error1 = shard.squared_error2 = shard.q1_sum = 0;
  shard.actor_loss_sum = shard.log_prob_sum = 0;
  std::fill(shard.agent_log_prob_sum.begin(), shard.agent_log_prob_sum.end(), 0.0);
  if (sb == 0) {
    std::fill(shard.actor_gradient.begin(), shard.actor_gradient.end(), 0.0F);
    std::fill(shard.critic_gradient.begin(), shard.critic_gradient.end(), 0.0F);
    return;
  }

  // ---- Critic step (line 10–11) ----
  // y = r + β(1 − d)(min_j Q_t,j(s', ã') − α log π(ã'|s')), ã' ~ π(·|s').
  sample_actions(shard, next_observations, next_noise + agent_offset);
  critic_layout_.fill_input(sb, next_observations, shard.action.data(), shard.critic_input.data());
  q1_target_.forward(critic_target_values_, shard.critic_input.data(), critic_rows,
                     shard.critic_pass[0]);
  q2_target_.forward(critic_target_values_, shard.critic_input.data(), critic_rows,
                     shard.critic_pass[1]);
  critic_layout_.values(sb, shard.critic_pass[0].output.data(), shard.q1.data());
  critic_layout_.values(sb, shard.critic_pass[1].output.data(), shard.q2.data());
  for (int b = 0; b < sb; ++b) {
    float team_entropy = 0.0F;  // a team head pays every agent's entropy term
    for (int i = 0; i < agents; ++i) team_entropy += shard.log_prob[b * agents + i] * alpha[i];
    const float continuing = 1.0F - terminals[b];
    for (int h = 0; h < heads; ++h) {
      const int k = b * heads + h;
      const float q_next = std::min(shard.q1[k], shard.q2[k]);
      const float entropy = heads == 1 ? team_entropy : shard.log_prob[b * agents + h] * alpha[h];
      shard.target[k] = rewards[k] + static_cast<float>(gamma_) * continuing * (q_next - entropy);
    }
  }
  // Both critics regress on the target: loss = MSE(Q1, y) + MSE(Q2, y).
  critic_layout_.fill_input(sb, observations, actions, shard.critic_input.data());
  q1_.forward(critic_values_, shard.critic_input.data(), critic_rows, shard.critic_pass[0]);
  q2_.forward(critic_values_, shard.critic_input.data(), critic_rows, shard.critic_pass[1]);
  critic_layout_.values(sb, shard.critic_pass[0].output.data(), shard.q1.data());
  critic_layout_.values(sb, shard.critic_pass[1].output.data(), shard.q2.data());
  const double mse_scale = 2.0 / (static_cast<double>(batch_size) * heads);
  for (int k = 0; k < sb * heads; ++k) {
    const double e1 = static_cast<double>(shard.q1[k]) - shard.target[k];
    const double e2 = static_cast<double>(shard.q2[k]) - shard.target[k];
    shard.squared_error1 += e1 * e1;
    shard.squared_error2 += e2 * e2;
    shard.q1_sum += shard.q1[k];
    shard.d_q1[k] = static_cast<float>(mse_scale * e1);
    shard.d_q2[k] = static_cast<float>(mse_scale * e2);
  }
  critic_layout_.output_gradient(sb, shard.d_q1.data(), shard.d_output1.data());
  critic_layout_.output_gradient(sb, shard.d_q2.data(), shard.d_output2.data());
  q1_.backward(critic_values_, shard.d_output1.data(), shard.critic_pass[0],
               shard.critic_gradient.data());
  q2_.backward(critic_values_, shard.d_output2.data(), shard.critic_pass[1],
               shard.critic_gradient.data());

  // ---- Actor step (line 12) ----
  // loss = mean_b Σ_i (α_i log π_i(ã|s) − Q_i) (one team head: Σ_i α_i log π_i − Q) with every
  // agent's action resampled, through the critics before their step.
  sample_actions(shard, observations, noise + agent_offset);
  critic_layout_.fill_input(sb, observations, shard.action.data(), shard.critic_input.data());
  q1_.forward(critic_values_, shard.critic_input.data(), critic_rows, shard.critic_pass[0]);
  q2_.forward(critic_values_, shard.critic_input.data(), critic_rows, shard.critic_pass[1]);
  critic_layout_.values(sb, shard.critic_pass[0].output.data(), shard.q1.data());
  critic_layout_.values(sb, shard.critic_pass[1].output.data(), shard.q2.data());
  const float d_q = -1.0F / static_cast<float>(batch_size);
  for (int k = 0; k < sb * heads; ++k) {
    const float q1 = shard.q1[k], q2 = shard.q2[k];
    shard.actor_loss_sum -= std::min(q1, q2);
    // ∂min(a, b): to the smaller one, half to each on a tie (as torch::min).
    shard.d_q1[k] = q1 < q2 ? d_q : (q1 == q2 ? 0.5F * d_q : 0.0F);
    shard.d_q2[k] = q2 < q1 ? d_q : (q1 == q2 ? 0.5F * d_q : 0.0F);
  }
  for (int b = 0; b < sb; ++b) {
    for (int i = 0; i < agents; ++i) {
      const int k = b * agents + i;
      shard.actor_loss_sum += static_cast<double>(alpha[i]) * shard.log_prob[k];
      shard.log_prob_sum += shard.log_prob[k];
      shard.agent_log_prob_sum[i] += shard.log_prob[k];
      shard.d_log_prob[k] = alpha[i] / static_cast<float>(batch_size);
    }
  }
  // ∂loss/∂ã_j: each critic's input gradient at the action columns, summed over the rows
  // (agent-centred: rotations) that hold agent j's action.
  std::fill(shard.d_action.begin(), shard.d_action.end(), 0.0F);
  const int action_column = agents * observation_size_;
  const std::array<const DenseMlp*, 2> critics{&q1_, &q2_};
  const std::array<std::vector<float>*, 2> d_qs{&shard.d_q1, &shard.d_q2};
  const std::array<std::vector<float>*, 2> d_outputs{&shard.d_output1, &shard.d_output2};
  for (int c = 0; c < 2; ++c) {
    critic_layout_.output_gradient(sb, d_qs[c]->data(), d_outputs[c]->data());
    critics[c]->backward(critic_values_, d_outputs[c]->data(), shard.critic_pass[c], nullptr,
                         shard.d_critic_input.data(), action_column, agents);
    critic_layout_.add_action_gradient(sb, shard.d_critic_input.data(), shard.d_action.data());
  }
  actor_backward(shard, shard.d_action.data(), shard.d_log_prob.data());
}

void FusedMasacGradients::sample_actions(Shard& shard, const float* observations,
                                         const float* noise) {
  const int sb = shard.samples;
  const int agents = num_agents_;
  for (std::size_t g = 0; g < actor_networks_.size(); ++g) {
    const DenseMlp& network = actor_networks_[g];
    float* input = shard.actor_input[g].data();
    const int rows = actor_layout_.rows(sb);
    actor_layout_.fill_input(static_cast<int>(g), sb, observations, network.input_size(), input);
    network.forward(actor_values_, input, rows, shard.actor_pass[g]);
    const float* out = shard.actor_pass[g].output.data();  // [rows, 2]: mean, log-std
    for (int r = 0; r < rows; ++r) {
      const int k = actor_layout_.agent_entry(static_cast<int>(g), r);
      shard.mean[k] = out[2 * r];
      shard.raw_log_std[k] = out[2 * r + 1];
    }
  }
  // tanh(z), z = μ + σ·ε, and log π(tanh z) = log N(z; μ, σ) − log(1 − tanh²z) (networks.cpp).
  for (int k = 0; k < sb * agents; ++k) {
    const float log_std =
        std::clamp(shard.raw_log_std[k], static_cast<float>(MultiAgentActorImpl::kLogStdMin),
                   static_cast<float>(MultiAgentActorImpl::kLogStdMax));
    const float sigma = std::exp(log_std);
    const float z = shard.mean[k] + sigma * noise[k];
    shard.log_std[k] = log_std;
    shard.noise[k] = noise[k];
    shard.action[k] = std::tanh(z);
    const double standardised = (static_cast<double>(z) - shard.mean[k]) / sigma;
    const double gaussian = -0.5 * standardised * standardised - log_std - kHalfLogTwoPi;
    const double log_det = 2.0 * (kLogTwo - z - softplus(-2.0 * z));
    shard.log_prob[k] = static_cast<float>(gaussian - log_det);
  }
}

void FusedMasacGradients::actor_backward(Shard& shard, const float* d_action,
                                         const float* d_log_prob) {
  const int sb = shard.samples;
  for (std::size_t g = 0; g < actor_networks_.size(); ++g) {
    const int rows = actor_layout_.rows(sb);
    for (int r = 0; r < rows; ++r) {
      const int k = actor_layout_.agent_entry(static_cast<int>(g), r);
      const double a = shard.action[k];
      const double sigma = std::exp(static_cast<double>(shard.log_std[k]));
      // With ε fixed, z = μ + σε, a = tanh z and log π = −ε²/2 − s − log√2π
      // − 2(log 2 − z − softplus(−2z)), whose z-derivative is 2·tanh z; so
      // ∂/∂μ = ∂a·(1 − a²) + ∂log π·2a and ∂/∂s = σε·∂/∂μ − ∂log π.
      const double d_mean = d_action[k] * (1.0 - a * a) + d_log_prob[k] * 2.0 * a;
      const double d_log_std = sigma * shard.noise[k] * d_mean - d_log_prob[k];
      const float raw = shard.raw_log_std[k];
      const bool inside = raw >= static_cast<float>(MultiAgentActorImpl::kLogStdMin) &&
                          raw <= static_cast<float>(MultiAgentActorImpl::kLogStdMax);
      shard.d_actor_output[2 * r] = static_cast<float>(d_mean);
      shard.d_actor_output[2 * r + 1] = inside ? static_cast<float>(d_log_std) : 0.0F;
    }
    actor_networks_[g].backward(actor_values_, shard.d_actor_output.data(), shard.actor_pass[g],
                                shard.actor_gradient.data());
  }
}

}  // namespace auvtrack::rl
