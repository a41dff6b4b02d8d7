#include "eval/evaluate.h"

#include <gtest/gtest.h>

#include <sstream>

#include "config/scenario_loader.h"
#include "eval/field_table.h"

namespace auvtrack {
namespace {

Scenario short_paper() {
  Scenario s = load_scenario("paper");
  s.time.max_decisions = 40;
  return s;
}

TEST(EvaluatePolicy, ReportsEachEpisodeAndMatchesOneEpisodeCalls) {
  const Scenario s = short_paper();
  std::unique_ptr<Policy> policy = make_builtin_policy("random", s);
  std::vector<int> reported;
  std::ostringstream all_trajectory;
  const EvaluationResult all = evaluate_policy(s, *policy, 3, 17, &all_trajectory, 0,
                                               [&](int done) { reported.push_back(done); });
  EXPECT_EQ(reported, (std::vector<int>{1, 2, 3}));
  // Episode k is the same whichever call runs it: the callback changes nothing.
  for (int e = 0; e < 3; ++e) {
    std::ostringstream trajectory;
    const EvaluationResult one = evaluate_policy(s, *policy, 1, 17, &trajectory, e);
    EXPECT_EQ(one.returns[0], all.returns[static_cast<std::size_t>(e)]);
    EXPECT_EQ(one.episodes[0].per_auv_success,
              all.episodes[static_cast<std::size_t>(e)].per_auv_success);
    if (e == 0) {
      EXPECT_EQ(trajectory.str(), all_trajectory.str());
    }
  }
}

TEST(SimulateEpisode, SumsTheRewardTermsOfItsDecisions) {
  const Scenario s = short_paper();
  std::unique_ptr<Policy> policy = make_builtin_policy("lgvf", s);
  std::ostringstream trajectory;
  const SimulatedEpisode episode = simulate_episode(s, *policy, 3, &trajectory);
  EXPECT_EQ(episode.metrics.num_decisions, 40);
  const RewardTerms& t = episode.reward_term_sums;
  EXPECT_LT(t.approach, 0.0);  // R1 = −Σ d_i is negative away from the target
  EXPECT_NEAR(episode.return_agent0,
              s.reward.weight_approach * t.approach + s.reward.weight_follow * t.follow +
                  s.reward.weight_collision * t.collision + s.reward.weight_formation * t.formation,
              1e-6 * std::abs(episode.return_agent0) + 1e-9);
  // Header-less rows: 41 decisions (0 = after reset) × (target + 3 AUVs).
  std::istringstream rows(trajectory.str());
  int lines = 0;
  for (std::string line; std::getline(rows, line);) ++lines;
  EXPECT_EQ(lines, 41 * 4);
  const nlohmann::json j = simulated_episode_json(episode, s.name, "lgvf", 3);
  EXPECT_EQ(j["policy"], "lgvf");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["reward_terms"]["approach"], t.approach);
  EXPECT_EQ(j["return_agent0"], episode.return_agent0);
}

TEST(FieldTable, WritesGridSquaredRowsWithinItsLimit) {
  const Scenario s = load_scenario("paper");
  std::ostringstream out;
  write_field_csv(out, s, 0.0, 3);
  std::istringstream rows(out.str());
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "x,y,u,v,speed,vorticity");
  int count = 0;
  while (std::getline(rows, line)) ++count;
  EXPECT_EQ(count, 9);
  std::ostringstream refused;
  try {
    write_field_csv(refused, s, 0.0, kMaxFieldGrid + 1);
    ADD_FAILURE() << "a grid past the limit was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[2, 4001]"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(refused.str().empty());
  EXPECT_THROW(write_field_csv(refused, s, -1.0, 3), std::invalid_argument);
}

}  // namespace
}  // namespace auvtrack
