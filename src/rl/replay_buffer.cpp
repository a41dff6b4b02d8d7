#include "rl/replay_buffer.h"

#include <fmt/format.h>

#include <cstring>
#include <stdexcept>

namespace auvtrack::rl {

ReplayBuffer::ReplayBuffer(std::int64_t capacity, int num_agents, int observation_size,
                           int action_size, int reward_heads)
    : capacity_(capacity) {
  if (capacity < 1) throw std::invalid_argument("ReplayBuffer: capacity must be >= 1");
  // torch::empty only reserves address space: pages are touched as rows are written.
  observations_ = torch::empty({capacity, num_agents, observation_size});
  next_observations_ = torch::empty({capacity, num_agents, observation_size});
  actions_ = torch::empty({capacity, num_agents, action_size});
  rewards_ = torch::empty({capacity, reward_heads});
  terminals_ = torch::empty({capacity, 1});
}

std::int64_t ReplayBuffer::bytes_per_transition() const {
  std::int64_t floats = 0;
  for (const torch::Tensor* t :
       {&observations_, &next_observations_, &actions_, &rewards_, &terminals_}) {
    floats += t->numel() / capacity_;
  }
  return floats * static_cast<std::int64_t>(sizeof(float));
}

namespace {
void copy_rows(torch::Tensor& dst, std::int64_t row, const float* src, std::int64_t rows) {
  const std::int64_t width = dst.numel() / dst.size(0);
  std::memcpy(dst.data_ptr<float>() + row * width, src, sizeof(float) * width * rows);
}
}  // namespace

void ReplayBuffer::add(int n, const float* observations, const float* actions, const float* rewards,
                       const float* next_observations, const float* terminals) {
  const std::int64_t obs_width = observations_.numel() / capacity_;
  const std::int64_t act_width = actions_.numel() / capacity_;
  const std::int64_t rew_width = rewards_.numel() / capacity_;
  for (int k = 0; k < n; ++k) {
    copy_rows(observations_, position_, observations + k * obs_width, 1);
    copy_rows(next_observations_, position_, next_observations + k * obs_width, 1);
    copy_rows(actions_, position_, actions + k * act_width, 1);
    copy_rows(rewards_, position_, rewards + k * rew_width, 1);
    copy_rows(terminals_, position_, terminals + k, 1);
    position_ = (position_ + 1) % capacity_;
    size_ = std::min(size_ + 1, capacity_);
  }
}

ReplayBatch ReplayBuffer::sample(int batch, Rng& rng) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::sample: the buffer is empty");
  torch::Tensor index = torch::empty({batch}, torch::kLong);
  auto* idx = index.data_ptr<std::int64_t>();
  for (int k = 0; k < batch; ++k) {
    idx[k] = static_cast<std::int64_t>(rng.next_u64() % static_cast<std::uint64_t>(size_));
  }
  return {observations_.index_select(0, index), actions_.index_select(0, index),
          rewards_.index_select(0, index), next_observations_.index_select(0, index),
          terminals_.index_select(0, index)};
}

void ReplayBuffer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("replay/size", torch::tensor(size_));
  archive.write("replay/position", torch::tensor(position_));
  archive.write("replay/capacity", torch::tensor(capacity_));
  archive.write("replay/observations", observations_.narrow(0, 0, size_).clone());
  archive.write("replay/next_observations", next_observations_.narrow(0, 0, size_).clone());
  archive.write("replay/actions", actions_.narrow(0, 0, size_).clone());
  archive.write("replay/rewards", rewards_.narrow(0, 0, size_).clone());
  archive.write("replay/terminals", terminals_.narrow(0, 0, size_).clone());
}

void ReplayBuffer::load(torch::serialize::InputArchive& archive) {
  torch::Tensor size, position, capacity;
  archive.read("replay/size", size);
  archive.read("replay/position", position);
  archive.read("replay/capacity", capacity);
  if (capacity.item<std::int64_t>() != capacity_) {
    throw std::runtime_error(fmt::format("replay buffer capacity {} does not match the config's {}",
                                         capacity.item<std::int64_t>(), capacity_));
  }
  const std::int64_t n = size.item<std::int64_t>();
  auto read_into = [&](const char* key, torch::Tensor& dst) {
    torch::Tensor t;
    archive.read(key, t);
    if (t.dim() != dst.dim() || t.size(0) != n ||
        (dst.dim() > 1 && t.sizes().slice(1) != dst.sizes().slice(1))) {
      throw std::runtime_error(fmt::format("replay tensor '{}' has the wrong shape", key));
    }
    dst.narrow(0, 0, n).copy_(t);
  };
  read_into("replay/observations", observations_);
  read_into("replay/next_observations", next_observations_);
  read_into("replay/actions", actions_);
  read_into("replay/rewards", rewards_);
  read_into("replay/terminals", terminals_);
  size_ = n;
  position_ = position.item<std::int64_t>();
}

}  // namespace auvtrack::rl
