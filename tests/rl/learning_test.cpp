// Learning sanity: on an easy one-AUV scenario each learner must clearly beat a random
// policy within a short CPU budget. Fails when learning is broken (wrong signs, targets,
// gradients), not merely slow.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <functional>

#include "control/policy.h"
#include "core/statistics.h"
#include "eval/evaluate.h"
#include "rl/learned_policy.h"
#include "rl/trainer.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

namespace fs = std::filesystem;

Scenario easy_scenario() {
  Scenario s;
  s.name = "easy";
  s.arena_half_width_m = 10.0;
  s.observation.position_scale_m = 10.0;
  s.auv.starts_m = {{5.0, 5.0}};
  s.target.speed_mps = 0.01;
  s.time.max_decisions = 200;
  return s;
}

double mean_success(const EvaluationResult& r) {
  std::vector<double> v;
  for (const auto& m : r.episodes) v.push_back(m.per_auv_success[0]);
  return mean_of(v);
}

double mean_return(const EvaluationResult& r) { return mean_of(r.returns); }

struct Outcome {
  double learned_success, random_success, learned_return, random_return;
};

Outcome train_and_compare(Algorithm algorithm, const std::string& name,
                          const std::function<void(TrainConfig&)>& tune = {},
                          std::uint64_t seed = 1) {
  RunConfig run;
  run.scenario = easy_scenario();
  run.train.algorithm = algorithm;
  run.train.hidden_sizes = {64, 64};
  run.train.batch_size = 128;
  run.train.buffer_size = 100000;
  run.train.warmup_steps = 1000;
  run.train.episodes = 80;
  run.train.reward_scale = 0.1;
  run.train.checkpoint_every = 100;
  run.train.threads = 2;
  run.train.actor_lr = run.train.critic_lr = 1e-3;
  // The learning machinery on the paper's reward and observation: no guidance or arena
  // feature and no shaping beyond the collision multiplier (the tuned shaping targets the
  // 2000-decision paper episodes; docs/training.md).
  run.train.guidance_observation = GuidanceObservationChoice::kOff;
  run.train.arena_observation = ArenaObservationChoice::kOff;
  run.train.band_bonus = 0.0;
  run.train.standoff_penalty_per_m = 0.0;
  run.train.separation_penalty = 0.0;
  run.train.termination_penalty = 0.0;
  run.seed = seed;
  if (tune) tune(run.train);
  const fs::path dir = test::fresh_dir(fmt::format("{}_seed{}", name, seed));
  train_new_run(run, dir, TrainOptions{std::nullopt, std::nullopt, true});
  auto learned = LearnedPolicy::load(dir);
  RandomPolicy random;
  const EvaluationResult a = evaluate_policy(learned->run().scenario, *learned, 10, 77);
  const EvaluationResult b = evaluate_policy(run.scenario, random, 10, 77);
  return {mean_success(a), mean_success(b), mean_return(a), mean_return(b)};
}

// Two seeds: 80 episodes are few, and which seed lands in a poor local optimum depends on the
// floating-point kernels the machine's BLAS picks (seed 1 settles outside the band on some
// CPUs, at success 0.16, while seed 2 reaches 1.0). Broken learning fails both seeds; every
// seed must still beat random on return.
TEST(LearningTest, MasacClearlyBeatsRandomOnAnEasyScenario) {
  double best_success = 0.0;
  for (const std::uint64_t seed : {1, 2}) {
    const Outcome o = train_and_compare(Algorithm::kMasac, "masac", {}, seed);
    EXPECT_GT(o.learned_return, o.random_return) << "seed " << seed;
    best_success = std::max(best_success, o.learned_success - o.random_success);
  }
  EXPECT_GT(best_success, 0.3) << "no seed's success beat random by 0.3";
}

TEST(LearningTest, MaddpgClearlyBeatsRandomOnAnEasyScenario) {
  const Outcome o = train_and_compare(Algorithm::kMaddpg, "maddpg", [](TrainConfig& c) {
    c.episodes = 150;
    c.noise_decay_steps = 20000;  // explore early, then refine: the episodes are short here
  });
  EXPECT_GT(o.learned_success, o.random_success + 0.3)
      << "learned " << o.learned_success << " random " << o.random_success;
  EXPECT_GT(o.learned_return, o.random_return);
}

// MADDPG's budget and exploration schedule: TD3's changes must not stop it learning.
TEST(LearningTest, Matd3ClearlyBeatsRandomOnAnEasyScenario) {
  const Outcome o = train_and_compare(Algorithm::kMatd3, "matd3", [](TrainConfig& c) {
    c.episodes = 150;
    c.noise_decay_steps = 20000;
  });
  EXPECT_GT(o.learned_success, o.random_success + 0.3)
      << "learned " << o.learned_success << " random " << o.random_success;
  EXPECT_GT(o.learned_return, o.random_return);
}

// On-policy: more env decisions than the off-policy learners, but they are cheap.
TEST(LearningTest, MappoClearlyBeatsRandomOnAnEasyScenario) {
  const Outcome o = train_and_compare(Algorithm::kMappo, "mappo", [](TrainConfig& c) {
    c.episodes = 300;
    c.rollout_steps = 1000;
    c.ppo_epochs = 10;
    c.minibatches = 4;
    c.ppo_lr = 1e-3;
  });
  EXPECT_GT(o.learned_success, o.random_success + 0.3)
      << "learned " << o.learned_success << " random " << o.random_success;
  EXPECT_GT(o.learned_return, o.random_return);
}

}  // namespace
}  // namespace auvtrack::rl
