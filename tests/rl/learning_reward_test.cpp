#include "rl/learning_reward.h"

#include <gtest/gtest.h>

#include <limits>

#include "config/scenario_loader.h"

namespace auvtrack {
namespace {

// One env copy, three agents, hand-filled buffers.
struct Fixture {
  Scenario scenario = load_scenario("paper");
  OwnedVectorEnvBuffers b;
  Fixture() {
    b.rewards = {-10.0f, -10.0f, -10.0f};
    b.reward_shares = {-3.0f, -3.5f, -3.5f};
    b.collision_terms = {0.0f, -5.0f, 0.0f};
    b.target_distances = {2.0f, 2.5f, 1.5f};
    b.nearest_auv_distances = {1.0f, 0.25f, 0.25f};
    b.reward_terms = {0.0f, 0.0f, -5.0f, 0.0f};
    b.terminations = {0.0f};
  }
};

// A config with every learner-side term off (TrainConfig's tuned defaults shape).
TrainConfig unshaped() {
  TrainConfig t;
  t.collision_penalty_multiplier = 1.0;
  t.standoff_penalty_per_m = 0.0;
  t.separation_penalty = 0.0;
  t.band_bonus = 0.0;
  t.termination_penalty = 0.0;
  return t;
}

TEST(LearningReward, PaperSettingsLeaveTheRewardAsIs) {
  Fixture f;
  TrainConfig t = unshaped();
  t.reward_scale = 1.0;
  float team = 0.0f;
  learning_rewards(t, f.scenario, f.b, 0, 3, 1, &team);
  EXPECT_FLOAT_EQ(team, -10.0f);
  float shares[3];
  learning_rewards(t, f.scenario, f.b, 0, 3, 3, shares);
  EXPECT_FLOAT_EQ(shares[0], -3.0f);
  EXPECT_FLOAT_EQ(shares[1], -3.5f);
  EXPECT_FLOAT_EQ(shares[2], -3.5f);
}

TEST(LearningReward, EachShapingTermPerAgent) {
  Fixture f;
  TrainConfig t = unshaped();
  t.reward_scale = 0.5;
  t.collision_penalty_multiplier = 3.0;  // R3 twice more: agent 1 gets 2·(−5)
  t.standoff_penalty_per_m = 2.0;        // |d − 2|: 0, 0.5, 0.5
  t.separation_penalty = 4.0;            // D = 0.5: crowding 0, 0.5, 0.5
  t.separation_distance_m = 0.5;
  float r[3];
  learning_rewards(t, f.scenario, f.b, 0, 3, 3, r);
  EXPECT_FLOAT_EQ(r[0], 0.5f * (-3.0f));
  EXPECT_FLOAT_EQ(r[1], 0.5f * (-3.5f - 10.0f - 1.0f - 2.0f));
  EXPECT_FLOAT_EQ(r[2], 0.5f * (-3.5f - 1.0f - 2.0f));
  float team = 0.0f;
  learning_rewards(t, f.scenario, f.b, 0, 3, 1, &team);
  EXPECT_FLOAT_EQ(team, 0.5f * (-10.0f - 10.0f - 2.0f - 4.0f));
}

TEST(LearningReward, BandBonusOnlyInsideTheOpenSuccessBand) {
  Fixture f;
  // paper band (1.8, 2.2): 2.0 inside, 2.5 outside, 1.8 on the edge (open: outside).
  f.b.target_distances = {2.0f, 2.5f, 1.8f};
  TrainConfig t = unshaped();
  t.reward_scale = 0.5;
  t.band_bonus = 3.0;
  float r[3];
  learning_rewards(t, f.scenario, f.b, 0, 3, 3, r);
  EXPECT_FLOAT_EQ(r[0], 0.5f * (-3.0f + 3.0f));
  EXPECT_FLOAT_EQ(r[1], 0.5f * -3.5f);
  EXPECT_FLOAT_EQ(r[2], 0.5f * -3.5f);
  float team = 0.0f;
  learning_rewards(t, f.scenario, f.b, 0, 3, 1, &team);
  EXPECT_FLOAT_EQ(team, 0.5f * (-10.0f + 3.0f));
}

TEST(LearningReward, TerminationPenaltyOnlyInTheEndingStep) {
  Fixture f;
  f.b.terminations = {0.0f};
  TrainConfig t = unshaped();
  t.reward_scale = 1.0;
  t.termination_penalty = 4.0;
  float r[3];
  learning_rewards(t, f.scenario, f.b, 0, 3, 3, r);
  EXPECT_FLOAT_EQ(r[0], -3.0f);
  f.b.terminations = {1.0f};
  learning_rewards(t, f.scenario, f.b, 0, 3, 3, r);
  EXPECT_FLOAT_EQ(r[0], -7.0f);
  EXPECT_FLOAT_EQ(r[1], -7.5f);
  EXPECT_FLOAT_EQ(r[2], -7.5f);
  float team = 0.0f;
  learning_rewards(t, f.scenario, f.b, 0, 3, 1, &team);
  EXPECT_FLOAT_EQ(team, -10.0f - 12.0f);
}

TEST(LearningReward, ALoneAuvIsNeverCrowded) {
  Fixture f;
  f.b.nearest_auv_distances[0] = std::numeric_limits<float>::infinity();
  TrainConfig t = unshaped();
  t.reward_scale = 1.0;
  t.separation_penalty = 100.0;
  float r[3];
  learning_rewards(t, f.scenario, f.b, 0, 3, 3, r);
  EXPECT_FLOAT_EQ(r[0], -3.0f);
}

}  // namespace
}  // namespace auvtrack
