// Learners with commanded surge (auv.surge = "commanded"): every learner trains, checkpoints and
// resumes with two numbers per agent's action, its saved policy commands surge speeds within the
// bounds, a yaw-only policy holds the speed on a commanded-surge scenario, a surge-commanding
// policy is refused by a held-surge one, and the fused update kernels give way to LibTorch's.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "../error_message.h"
#include "control/policy.h"
#include "control/rollout.h"
#include "rl/checkpoint.h"
#include "rl/trainer.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

using namespace auvtrack::rl::test;  // NOLINT(google-build-using-namespace)
using testing_support::error_of;

RunConfig commanded_run(Algorithm algorithm) {
  RunConfig run = tiny_run(algorithm);
  run.scenario.auv.surge = SurgeControl::kCommanded;
  run.scenario.auv.surge_min_mps = 0.02;
  run.scenario.auv.surge_max_mps = 0.3;
  return run;
}

class CommandedSurgeLearner : public ::testing::TestWithParam<Algorithm> {};

TEST_P(CommandedSurgeLearner, TrainsResumesAndCommandsSurgeWithinItsBounds) {
  const fs::path dir = fresh_dir(std::string(algorithm_name(GetParam())));
  RunConfig run = commanded_run(GetParam());
  run.train.episodes = 2;
  train_new_run(run, dir, quiet());
  // The checkpoint and the policy say two actions per agent; a resume goes on from them.
  EXPECT_EQ(read_checkpoint_header(dir / kCheckpointFile).action_size, 2);
  EXPECT_EQ(read_checkpoint_header(dir / kPolicyFile).action_size, 2);
  resume_run(dir, TrainOptions(std::nullopt, 4, true));

  auto policy = LearnedPolicy::load(dir);
  ASSERT_EQ(policy->action_size(), 2);
  TrackingEnv env(policy->run().scenario);
  env.reset(3);
  PolicyActions actions;
  const std::span<const double> a = actions(*policy, env);
  ASSERT_EQ(a.size(), 4u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GE(a[2 * i], env.action_low(0));
    EXPECT_LE(a[2 * i], env.action_high(0));
    EXPECT_GE(a[2 * i + 1], 0.02);
    EXPECT_LE(a[2 * i + 1], 0.3);
  }
  // The batch interface gives the same numbers, [n, L, 2].
  std::vector<float> observations(static_cast<std::size_t>(env.num_agents()) *
                                  env.observation_size());
  env.write_observations(observations.data());
  std::vector<float> batch(4);
  policy->act_batch(observations.data(), 1, batch.data());
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(batch[k], static_cast<float>(a[k]));
  // Same seed, same evaluation.
  auto again = LearnedPolicy::load(dir);
  EXPECT_EQ(evaluate_policy(env.scenario(), *policy, 2, 9).returns,
            evaluate_policy(env.scenario(), *again, 2, 9).returns);

  // A scenario that holds the surge cannot take the policy's speeds.
  Scenario held = policy->run().scenario;
  held.auv.surge = SurgeControl::kHeld;
  const std::string refused = error_of([&] { evaluate_policy(held, *policy, 1, 9); });
  EXPECT_NE(refused.find("commands the surge speed"), std::string::npos) << refused;
}

INSTANTIATE_TEST_SUITE_P(EveryLearner, CommandedSurgeLearner,
                         ::testing::Values(Algorithm::kMasac, Algorithm::kMatd3, Algorithm::kMaddpg,
                                           Algorithm::kMappo),
                         [](const auto& info) { return std::string(algorithm_name(info.param)); });

TEST(CommandedSurge, AYawOnlyPolicyHoldsTheSpeed) {
  const fs::path dir = fresh_dir("held");
  RunConfig run = tiny_run(Algorithm::kMasac);
  run.train.episodes = 2;
  train_new_run(run, dir, quiet());
  auto policy = LearnedPolicy::load(dir);
  EXPECT_EQ(policy->action_size(), 1);
  Scenario s = policy->run().scenario;  // with the run's learner-side observation elements
  s.auv.surge = SurgeControl::kCommanded;
  TrackingEnv env(s);
  env.reset(2);
  PolicyActions actions;
  const std::span<const double> a = actions(*policy, env);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[1], s.auv.speed_mps);
  EXPECT_EQ(a[3], s.auv.speed_mps);
  EXPECT_EQ(evaluate_policy(s, *policy, 1, 9).episodes.size(), 1u);
}

TEST(CommandedSurge, FusedKernelsGiveWayToLibTorchWithTwoActions) {
  // With two actions per agent `update_kernels = "fused"` runs the LibTorch update: the same run
  // bit for bit as asking for it.
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMatd3, Algorithm::kMaddpg}) {
    RunConfig fused = commanded_run(algorithm);
    fused.train.episodes = 2;
    fused.train.update_kernels = UpdateKernels::kFused;
    RunConfig libtorch = fused;
    libtorch.train.update_kernels = UpdateKernels::kLibTorch;
    const std::string name(algorithm_name(algorithm));
    const fs::path a = fresh_dir(name + "-fused"), b = fresh_dir(name + "-libtorch");
    train_new_run(fused, a, quiet());
    train_new_run(libtorch, b, quiet());
    EXPECT_EQ(metrics_without_timing(a), metrics_without_timing(b)) << name;
  }
}

}  // namespace
}  // namespace auvtrack::rl
