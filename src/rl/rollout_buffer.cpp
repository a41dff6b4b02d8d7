#include "rl/rollout_buffer.h"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>
#include <vector>

namespace auvtrack::rl {

GaeResult compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                      const torch::Tensor& dones, const torch::Tensor& bootstrap_values,
                      const torch::Tensor& last_values, double gamma, double lambda) {
  if (rewards.dim() != 3 || values.sizes() != rewards.sizes() ||
      bootstrap_values.sizes() != rewards.sizes() || dones.dim() != 2 ||
      dones.size(0) != rewards.size(0) || dones.size(1) != rewards.size(1) ||
      last_values.dim() != 2 || last_values.size(0) != rewards.size(1) ||
      last_values.size(1) != rewards.size(2)) {
    throw std::invalid_argument("compute_gae: inconsistent shapes");
  }
  const std::int64_t steps = rewards.size(0), envs = rewards.size(1), heads = rewards.size(2);
  auto as_double = [](const torch::Tensor& t) { return t.to(torch::kDouble).contiguous(); };
  const torch::Tensor r = as_double(rewards), v = as_double(values), d = as_double(dones),
                      b = as_double(bootstrap_values), last = as_double(last_values);
  torch::Tensor advantages = torch::zeros(rewards.sizes(), torch::kDouble);
  const double* rp = r.data_ptr<double>();
  const double* vp = v.data_ptr<double>();
  const double* dp = d.data_ptr<double>();
  const double* bp = b.data_ptr<double>();
  const double* lp = last.data_ptr<double>();
  double* ap = advantages.data_ptr<double>();
  const std::int64_t width = envs * heads;
  std::vector<double> next_advantage(width, 0.0);
  for (std::int64_t t = steps - 1; t >= 0; --t) {
    for (std::int64_t k = 0; k < envs; ++k) {
      const bool done = dp[t * envs + k] > 0.5;
      for (std::int64_t h = 0; h < heads; ++h) {
        const std::int64_t j = k * heads + h, row = t * width + j;
        const double next_value = done ? bp[row] : (t + 1 < steps ? vp[row + width] : lp[j]);
        const double delta = rp[row] + gamma * next_value - vp[row];
        const double a = delta + (done ? 0.0 : gamma * lambda * next_advantage[j]);
        ap[row] = a;
        next_advantage[j] = a;
      }
    }
  }
  const torch::Tensor out = advantages.to(torch::kFloat);
  return {out, (advantages + v).to(torch::kFloat)};
}

RolloutBuffer::RolloutBuffer(int steps, int num_envs, int num_agents, int observation_size,
                             int state_size, int heads, int action_size)
    : steps_(steps) {
  if (steps < 1 || num_envs < 1) throw std::invalid_argument("RolloutBuffer: empty shape");
  // Every row is written (add_decision, set_outcome) before it is read.
  observations_ = torch::empty({steps, num_envs, num_agents, observation_size});
  states_ = torch::empty({steps, num_envs, state_size});
  pre_squash_ = torch::empty({steps, num_envs, num_agents, action_size});
  log_probs_ = torch::empty({steps, num_envs, num_agents});
  raw_values_ = torch::empty({steps, num_envs, heads});
  rewards_ = torch::empty({steps, num_envs, heads});
  dones_ = torch::empty({steps, num_envs});
  bootstrap_values_ = torch::empty({steps, num_envs, heads});
}

namespace {
void copy_row(const torch::Tensor& dst, int t, const float* src) {
  const std::int64_t width = dst.numel() / dst.size(0);
  std::memcpy(dst.data_ptr<float>() + t * width, src, sizeof(float) * width);
}
void copy_row(const torch::Tensor& dst, int t, const torch::Tensor& src) {
  const torch::Tensor s = src.to(torch::kFloat).contiguous();
  if (s.numel() != dst.numel() / dst.size(0)) {
    throw std::invalid_argument("RolloutBuffer: a row has the wrong size");
  }
  copy_row(dst, t, s.data_ptr<float>());
}
}  // namespace

void RolloutBuffer::add_decision(const float* observations, const float* states,
                                 const torch::Tensor& pre_squash, const torch::Tensor& log_probs,
                                 const torch::Tensor& raw_values) {
  if (full()) throw std::logic_error("RolloutBuffer::add_decision: the rollout is full");
  copy_row(observations_, size_, observations);
  copy_row(states_, size_, states);
  copy_row(pre_squash_, size_, pre_squash);
  copy_row(log_probs_, size_, log_probs);
  copy_row(raw_values_, size_, raw_values);
  rewards_[size_].zero_();
  dones_[size_].zero_();
  bootstrap_values_[size_].zero_();
  ++size_;
}

void RolloutBuffer::set_outcome(const float* rewards, const float* dones,
                                const torch::Tensor& bootstrap_values) {
  if (size_ == 0) throw std::logic_error("RolloutBuffer::set_outcome: no decision stored");
  copy_row(rewards_, size_ - 1, rewards);
  copy_row(dones_, size_ - 1, dones);
  copy_row(bootstrap_values_, size_ - 1, bootstrap_values);
}

void RolloutBuffer::cut(int k, const torch::Tensor& value) {
  if (size_ == 0) return;
  dones_[size_ - 1][k] = 1.0f;
  bootstrap_values_[size_ - 1][k].copy_(value.reshape({-1}));
}

void RolloutBuffer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("rollout/size", torch::tensor(static_cast<std::int64_t>(size_)));
  archive.write("rollout/capacity", torch::tensor(static_cast<std::int64_t>(steps_)));
  archive.write("rollout/observations", observations().clone());
  archive.write("rollout/states", states().clone());
  archive.write("rollout/pre_squash", pre_squash().clone());
  archive.write("rollout/log_probs", log_probs().clone());
  archive.write("rollout/raw_values", raw_values().clone());
  archive.write("rollout/rewards", rewards().clone());
  archive.write("rollout/dones", dones().clone());
  archive.write("rollout/bootstrap_values", bootstrap_values().clone());
}

void RolloutBuffer::load(torch::serialize::InputArchive& archive) {
  torch::Tensor size, capacity;
  archive.read("rollout/size", size);
  archive.read("rollout/capacity", capacity);
  if (capacity.item<std::int64_t>() != steps_) {
    throw std::runtime_error(fmt::format("the rollout holds {} steps but the config's has {}",
                                         capacity.item<std::int64_t>(), steps_));
  }
  const std::int64_t n = size.item<std::int64_t>();
  if (n < 0 || n > steps_) throw std::runtime_error("the rollout size is out of range");
  auto read_into = [&](const char* key, torch::Tensor& dst) {
    torch::Tensor t;
    archive.read(key, t);
    if (t.dim() != dst.dim() || t.size(0) != n || t.sizes().slice(1) != dst.sizes().slice(1)) {
      throw std::runtime_error(fmt::format("rollout tensor '{}' has the wrong shape", key));
    }
    dst.narrow(0, 0, n).copy_(t);
  };
  read_into("rollout/observations", observations_);
  read_into("rollout/states", states_);
  read_into("rollout/pre_squash", pre_squash_);
  read_into("rollout/log_probs", log_probs_);
  read_into("rollout/raw_values", raw_values_);
  read_into("rollout/rewards", rewards_);
  read_into("rollout/dones", dones_);
  read_into("rollout/bootstrap_values", bootstrap_values_);
  size_ = static_cast<int>(n);
}

}  // namespace auvtrack::rl
