// Shared by the tests of the fused updates (masac_fused_test.cpp, deterministic_fused_test.cpp):
// the replay data they update on and the gradient comparisons against autograd.
#pragma once

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "rl/replay_buffer.h"

namespace auvtrack::rl::fused_test {

// ‖a − b‖ / ‖b‖ (‖a‖ when b is zero): the relative error of one gradient tensor.
inline double relative_error(const torch::Tensor& a, const torch::Tensor& b) {
  const double norm = b.norm().item<double>();
  const double difference = (a - b).norm().item<double>();
  return norm > 0 ? difference / norm : difference;
}

// 100 random transitions of `agents` agents with `observations` each and `heads` reward heads,
// every 7th terminal, from a fixed seed.
inline ReplayBuffer filled_replay(int agents, int observations, int heads) {
  ReplayBuffer replay(200, agents, observations, 1, heads);
  Rng rng(3);
  for (int k = 0; k < 100; ++k) {
    std::vector<float> obs(static_cast<std::size_t>(agents * observations));
    std::vector<float> next(obs.size()), act(static_cast<std::size_t>(agents));
    std::vector<float> rew(static_cast<std::size_t>(heads)), term(1);
    for (float& x : obs) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& x : next) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& x : act) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    for (float& x : rew) x = static_cast<float>(rng.uniform(-2.0, 1.0));
    term[0] = k % 7 == 0 ? 1.0F : 0.0F;
    replay.add(1, obs.data(), act.data(), rew.data(), next.data(), term.data());
  }
  return replay;
}

// Parameter tensor sizes of an MLP in → hidden → out, in Module::parameters() order.
inline std::vector<std::int64_t> mlp_parameter_sizes(int in, const std::vector<int>& hidden,
                                                     int out) {
  std::vector<std::int64_t> sizes;
  int previous = in;
  std::vector<int> widths = hidden;
  widths.push_back(out);
  for (int width : widths) {
    sizes.push_back(static_cast<std::int64_t>(previous) * width);
    sizes.push_back(width);
    previous = width;
  }
  return sizes;
}

// Every parameter tensor of a packed gradient (`sizes` in order), compared one by one.
inline void expect_tensors_match(const torch::Tensor& fused, const torch::Tensor& reference,
                                 const std::vector<std::int64_t>& sizes, double tolerance,
                                 const std::string& what) {
  ASSERT_EQ(fused.numel(), reference.numel()) << what;
  std::int64_t offset = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    EXPECT_LT(
        relative_error(fused.narrow(0, offset, sizes[k]), reference.narrow(0, offset, sizes[k])),
        tolerance)
        << what << " tensor " << k;
    offset += sizes[k];
  }
  EXPECT_EQ(offset, fused.numel()) << what;
}

}  // namespace auvtrack::rl::fused_test
