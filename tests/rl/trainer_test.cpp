#include "rl/trainer.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "config/scenario_loader.h"
#include "eval/evaluate.h"
#include "rl/learned_policy.h"
#include "rl/masac.h"
#include "rl/run_files.h"
#include "run_fixtures.h"

namespace auvtrack::rl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace auvtrack::rl::test;

TEST(TrainerTest, WritesTheRunFiles) {
  const fs::path dir = fresh_dir("files");
  const TrainSummary s = train_new_run(tiny_run(), dir, quiet());
  EXPECT_EQ(s.episodes, 4);
  EXPECT_EQ(s.env_steps, 4 * 25);
  EXPECT_GT(s.updates, 0);
  for (const char* f : {kConfigFile, kMetricsFile, kCheckpointFile, kPolicyFile}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::ifstream in(dir / kMetricsFile);
  std::string header;
  std::getline(in, header);
  EXPECT_THAT(header, HasSubstr("episode,env_steps,updates,return,r_approach"));
  EXPECT_THAT(header, HasSubstr("success_auv1,system_success"));
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 4);
  const RunConfig back = read_run_config(dir);
  EXPECT_EQ(back.seed, 5u);
  EXPECT_EQ(back.train.hidden_sizes, (std::vector<int>{16, 16}));
  EXPECT_THROW(train_new_run(tiny_run(), dir, quiet()), std::runtime_error);  // occupied
}

TEST(TrainerTest, SameSeedSameMetricsWithOneOrTwoThreads) {
  const fs::path a = fresh_dir("det_a"), b = fresh_dir("det_b"), c = fresh_dir("det_c");
  train_new_run(tiny_run(), a, quiet());
  train_new_run(tiny_run(), b, quiet());
  RunConfig two = tiny_run();
  two.train.threads = 2;
  train_new_run(two, c, quiet());
  EXPECT_EQ(metrics_without_timing(a), metrics_without_timing(b));
  EXPECT_EQ(metrics_without_timing(a), metrics_without_timing(c));
  RunConfig other = tiny_run();
  other.seed = 6;
  const fs::path d = fresh_dir("det_d");
  train_new_run(other, d, quiet());
  EXPECT_NE(metrics_without_timing(a), metrics_without_timing(d));
}

TEST(TrainerTest, ResumeContinuesExactly) {
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMaddpg}) {
    const fs::path straight = fresh_dir("straight"), split = fresh_dir("split");
    train_new_run(tiny_run(algorithm), straight, quiet());
    train_new_run(tiny_run(algorithm), split, TrainOptions{std::nullopt, 2, true});
    const TrainSummary s = resume_run(split, TrainOptions{std::nullopt, 4, true});
    EXPECT_EQ(s.episodes, 4);
    EXPECT_EQ(metrics_without_timing(straight), metrics_without_timing(split))
        << algorithm_name(algorithm);
  }
}

// The start-phase curriculum: after the warm-up, episodes begin with decisions the learner does
// not count (metrics.csv's env_steps advance by less than the episode's length); an episode
// that ends within its start is followed by one without; same seed, same run; resume exact.
RunConfig curriculum_run(Algorithm algorithm) {
  RunConfig run = tiny_run(algorithm);
  run.train.episodes = 8;
  run.train.warmup_steps = 25;
  run.train.fast_forward_max_decisions = 30;  // more than an episode: some end within it
  return run;
}

TEST(TrainerTest, CurriculumPlaysEpisodeStartsWithoutLearningFromThem) {
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMappo}) {
    const fs::path dir = fresh_dir(std::string("curriculum_") + algorithm_name(algorithm));
    const TrainSummary s = train_new_run(curriculum_run(algorithm), dir, quiet());
    EXPECT_EQ(s.episodes, 8);
    const auto rows = csv_rows(dir / kMetricsFile);
    ASSERT_EQ(rows.size(), 9u);  // header + 8 episodes
    std::vector<std::int64_t> learned;
    std::int64_t previous = 0;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      const std::int64_t steps = std::stoll(rows[r][1]);
      learned.push_back(steps - previous);
      previous = steps;
    }
    EXPECT_EQ(learned[0], 25) << "the first episode is in the warm-up: all of it is learned";
    EXPECT_EQ(s.env_steps, previous);
    EXPECT_LT(s.env_steps, 8 * 25) << "no episode start was played";
    for (std::size_t e = 0; e + 1 < learned.size(); ++e) {
      if (learned[e] == 0) {
        EXPECT_EQ(learned[e + 1], 25) << "episode " << e + 2;
      }
    }
  }
}

TEST(TrainerTest, CurriculumIsDeterministicAndResumesExactly) {
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMappo}) {
    const fs::path a = fresh_dir("cur_a"), b = fresh_dir("cur_b"), split = fresh_dir("cur_split");
    train_new_run(curriculum_run(algorithm), a, quiet());
    train_new_run(curriculum_run(algorithm), b, quiet());
    EXPECT_EQ(metrics_without_timing(a), metrics_without_timing(b)) << algorithm_name(algorithm);
    for (int stop : {3, 5}) {
      fs::remove_all(split);
      train_new_run(curriculum_run(algorithm), split, TrainOptions{std::nullopt, stop, true});
      resume_run(split, TrainOptions{std::nullopt, 8, true});
      EXPECT_EQ(metrics_without_timing(a), metrics_without_timing(split))
          << algorithm_name(algorithm) << ", resumed after episode " << stop;
    }
  }
}

// A stop request (SIGINT/SIGTERM) lands in the middle of an episode: with one env copy the run
// plays that episode to its end and checkpoints there, so the resumed run is the uninterrupted
// one. Where the request lands depends on thread timing; the result must not.
TEST(TrainerTest, StopRequestFinishesTheEpisodeAndResumesExactly) {
  for (Algorithm algorithm : {Algorithm::kMasac, Algorithm::kMappo}) {
    RunConfig run = tiny_run(algorithm);
    run.train.episodes = 60;            // the stop request may come late on a loaded machine
    run.train.checkpoint_every = 1000;  // only the stop's checkpoint lies between the two halves
    const fs::path straight = fresh_dir("stop_straight"), stopped = fresh_dir("stop_split");
    train_new_run(run, straight, quiet());
    std::atomic<bool> done{false};
    std::thread stopper([&] {
      // Once two episodes are logged, the third is being played.
      while (!done.load() && csv_rows(stopped / kMetricsFile).size() < 3) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      request_stop();
    });
    const TrainSummary s = train_new_run(run, stopped, quiet());
    done.store(true);
    stopper.join();
    ASSERT_TRUE(s.interrupted) << algorithm_name(algorithm) << ": the run ended before the stop";
    EXPECT_EQ(s.stop_reason, StopReason::kSignal);
    EXPECT_GE(s.episodes, 2);
    EXPECT_EQ(s.env_steps, 25 * s.episodes) << "the checkpoint is not on an episode boundary";
    EXPECT_EQ(csv_rows(stopped / kMetricsFile).size(), 1u + s.episodes);
    const TrainSummary resumed = resume_run(stopped, quiet());
    EXPECT_FALSE(resumed.interrupted);
    EXPECT_EQ(resumed.episodes, 60);
    EXPECT_EQ(metrics_without_timing(straight), metrics_without_timing(stopped))
        << algorithm_name(algorithm) << ", stopped after episode " << s.episodes;
  }
}

TEST(TrainerTest, TotalStepsStopsEarly) {
  const fs::path dir = fresh_dir("steps");
  const TrainSummary s = train_new_run(tiny_run(), dir, TrainOptions{40, std::nullopt, true});
  EXPECT_EQ(s.env_steps, 40);
  EXPECT_EQ(s.episodes, 1);
  EXPECT_EQ(read_run_config(dir).train.total_steps, 40);
}

TEST(TrainerTest, PolicyFileReproducesTheTrainedActor) {
  const fs::path dir = fresh_dir("policy");
  train_new_run(tiny_run(), dir, quiet());
  const auto policy = expect_reproducible_policy(dir);
  // The run's scenario: tiny_run()'s plus the guidance observation the tuned config adds.
  EXPECT_EQ(policy->run().scenario.observation.guidance, GuidanceObservation::kReversingAvoiding);
  std::vector<double> a(2);
  // An env without those observation elements is refused, not fed to the actor misaligned.
  TrackingEnv plain(tiny_run().scenario);
  plain.reset(3);
  try {
    policy->act(plain, a);
    ADD_FAILURE() << "acted on an env with another observation size";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("observations"));
  }
  EXPECT_THROW(evaluate_policy(tiny_run().scenario, *policy, 1, 9), std::invalid_argument);
}

TEST(TrainerTest, CheckpointRoundTripGivesIdenticalActions) {
  const RunConfig run = tiny_run();
  torch::manual_seed(3);
  Masac agent(run.train, 2, 17, 1, 11);
  ReplayBuffer replay(100, 2, 17, 1, 1);
  std::vector<float> obs(2 * 17, 0.1f), act(2, 0.5f), rew(1, -1.0f), term(1, 0.0f);
  for (int k = 0; k < 20; ++k)
    replay.add(1, obs.data(), act.data(), rew.data(), obs.data(), term.data());
  Rng rng(1);
  for (int k = 0; k < 3; ++k) agent.update(replay.sample(8, rng));
  const fs::path file = fresh_dir("roundtrip.pt");
  {
    torch::serialize::OutputArchive archive;
    agent.save(archive);
    archive.save_to(file.string());
  }
  torch::manual_seed(99);
  Masac restored(run.train, 2, 17, 1, 12);
  torch::serialize::InputArchive in;
  in.load_from(file.string());
  restored.load(in);
  const torch::Tensor o = torch::randn({5, 2, 17});
  EXPECT_TRUE(
      torch::equal(agent.act(o, Acting::kDeterministic), restored.act(o, Acting::kDeterministic)));
  EXPECT_TRUE(torch::equal(agent.act(o, Acting::kExplore),
                           restored.act(o, Acting::kExplore)));  // same noise stream
  // Identical optimiser and noise state: the next update matches too.
  Rng rng_a(4), rng_b(4);
  const auto u1 = agent.update(replay.sample(8, rng_a));
  const auto u2 = restored.update(replay.sample(8, rng_b));
  EXPECT_EQ(u1.at("critic_loss"), u2.at("critic_loss"));
  EXPECT_TRUE(
      torch::equal(agent.act(o, Acting::kDeterministic), restored.act(o, Acting::kDeterministic)));
}

TEST(TrainerTest, RefusesBadCheckpoints) {
  const fs::path dir = fresh_dir("bad");
  train_new_run(tiny_run(), dir, quiet());
  const fs::path ckpt = dir / kCheckpointFile;
  const auto size = fs::file_size(ckpt);
  std::string bytes(size, '\0');
  {
    std::ifstream in(ckpt, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(size));
  }
  auto expect_refused = [&](const std::string& needle) {
    try {
      resume_run(dir, TrainOptions{std::nullopt, 6, true});
      ADD_FAILURE() << "accepted a bad checkpoint (" << needle << ")";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(needle));
    }
  };
  // Truncated.
  { std::ofstream(ckpt, std::ios::binary | std::ios::trunc).write(bytes.data(), size / 2); }
  expect_refused("corrupt or truncated");
  // Garbage.
  { std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << "not a checkpoint at all"; }
  expect_refused("corrupt or truncated");
  // Missing.
  fs::remove(ckpt);
  expect_refused("does not exist");
  { std::ofstream(ckpt, std::ios::binary | std::ios::trunc).write(bytes.data(), size); }

  // Another scenario in config.toml.
  RunConfig changed = tiny_run();
  changed.scenario.obstacles[0].radius_m = 1.5;
  const std::string original_config = run_config_to_toml(read_run_config(dir));
  { std::ofstream(dir / kConfigFile) << run_config_to_toml(changed); }
  expect_refused("another scenario");
  // Another network shape.
  changed = parse_run_config(original_config, "original run file");
  changed.train.hidden_sizes = {32, 16};
  { std::ofstream(dir / kConfigFile) << run_config_to_toml(changed); }
  expect_refused("another shape");
  changed = parse_run_config(original_config, "original run file");
  ASSERT_TRUE(changed.train.shared_actor);
  changed.train.actor_agent_index = !changed.train.actor_agent_index;
  { std::ofstream(dir / kConfigFile) << run_config_to_toml(changed); }
  expect_refused(fmt::format("agent index {}; expected", !changed.train.actor_agent_index));
  changed = parse_run_config(original_config, "original run file");
  const CriticView trained_view = changed.train.critic_view;
  changed.train.critic_view =
      trained_view == CriticView::kJoint ? CriticView::kAgentCentred : CriticView::kJoint;
  { std::ofstream(dir / kConfigFile) << run_config_to_toml(changed); }
  expect_refused(fmt::format("holds a critic with the {} view; the run's config.toml says {}",
                             critic_view_name(trained_view),
                             critic_view_name(changed.train.critic_view)));
  // Restored, it resumes.
  { std::ofstream(dir / kConfigFile) << original_config; }
  EXPECT_EQ(resume_run(dir, TrainOptions{std::nullopt, 6, true}).episodes, 6);
  EXPECT_THROW(resume_run(fresh_dir("nowhere"), quiet()), std::runtime_error);
  EXPECT_THROW(LearnedPolicy::load(fresh_dir("nowhere2")), std::runtime_error);
}

// Files written before the actor_agent_index and critic_view keys existed had the index and
// the joint critic: read without the keys, they mean that.
TEST(TrainerTest, HeaderWithoutTheNewerKeysMeansTheirOldDefaults) {
  const Scenario scenario = tiny_run().scenario;
  const auto write_old_header = [&](const fs::path& file) {
    torch::serialize::OutputArchive out;
    out.write("header/format_version", c10::IValue(kCheckpointFormatVersion));
    out.write("header/kind", c10::IValue(std::string("training")));
    out.write("header/algorithm", c10::IValue(std::string("masac")));
    out.write("header/scenario_toml", c10::IValue(scenario_to_toml(scenario)));
    out.write("header/num_agents", c10::IValue(std::int64_t{2}));
    out.write("header/observation_size", c10::IValue(std::int64_t{24}));
    out.write("header/hidden_sizes", c10::IValue(std::vector<std::int64_t>{16, 16}));
    out.write("header/shared_actor", c10::IValue(true));
    save_archive_atomically(out, file);
  };
  const fs::path dir = fresh_dir("old_header");
  fs::create_directories(dir);
  const fs::path file = dir / "old.pt";
  write_old_header(file);
  CheckpointHeader expected{"training", "masac", scenario_to_toml(scenario), 2, 24, 1,
                            {16, 16},   true};
  const auto check = [&](const CheckpointHeader& h) {
    torch::serialize::InputArchive in;
    load_archive(in, file);
    check_header(in, h, file);
  };
  EXPECT_NO_THROW(check(expected));
  CheckpointHeader no_index = expected;
  no_index.actor_agent_index = false;
  EXPECT_THROW(check(no_index), std::runtime_error);
  CheckpointHeader centred = expected;
  centred.critic_view = "agent-centred";
  EXPECT_THROW(check(centred), std::runtime_error);
}

// A checkpoint written before a scenario key existed stores its scenario without that key:
// read with the key's default it is the same scenario, so it is accepted; any other
// difference is still refused.
TEST(TrainerTest, HeaderScenarioIsComparedAsAScenarioNotAsText) {
  const Scenario scenario = tiny_run().scenario;
  CheckpointHeader expected{"policy", "masac", scenario_to_toml(scenario), 2, 24, 1,
                            {16, 16}, true};
  const auto round_trip = [&](const std::string& stored_toml) {
    CheckpointHeader stored = expected;
    stored.scenario_toml = stored_toml;
    torch::serialize::OutputArchive out;
    write_header(out, stored);
    const fs::path dir = fresh_dir("header");
    fs::create_directories(dir);
    const fs::path file = dir / "h.pt";
    save_archive_atomically(out, file);
    torch::serialize::InputArchive in;
    load_archive(in, file);
    check_header(in, expected, file);
  };
  std::string older = expected.scenario_toml;
  const std::string key = "arena_edge = false\n";
  const auto at = older.find(key);
  ASSERT_NE(at, std::string::npos);
  older.erase(at, key.size());
  EXPECT_NO_THROW(round_trip(older));
  Scenario other = scenario;
  other.observation.arena_edge = true;
  EXPECT_THROW(round_trip(scenario_to_toml(other)), std::runtime_error);
  EXPECT_THROW(round_trip("not = [toml"), std::runtime_error);
}

}  // namespace
}  // namespace auvtrack::rl
