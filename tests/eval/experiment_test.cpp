#include "eval/experiment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "episode_fixtures.h"

namespace auvtrack {
namespace {

using fixtures::episode;
using fixtures::two_episodes;

std::filesystem::path temp_file(const std::string& name, const std::string& contents) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << contents;
  return path;
}

TEST(EpisodeCsv, RoundTripIsExact) {
  EvaluationResult r = two_episodes(0.1);
  r.returns[0] = 1.0 / 3.0;
  r.episodes[0].estimation_rmse_m = 0.1 + 0.2;
  std::ostringstream out;
  write_episode_csv(out, r);
  const auto path = temp_file("auvtrack_episode_csv_roundtrip.csv", out.str());
  const EvaluationResult back = read_episode_csv(path, 2, 2);
  ASSERT_EQ(back.episodes.size(), 2u);
  EXPECT_EQ(back.returns, r.returns);
  for (std::size_t e = 0; e < 2; ++e) {
    EXPECT_EQ(back.episodes[e].per_auv_success, r.episodes[e].per_auv_success);
    EXPECT_EQ(back.episodes[e].first_contact_step, r.episodes[e].first_contact_step);
    EXPECT_EQ(back.episodes[e].collisions, r.episodes[e].collisions);
    EXPECT_EQ(back.episodes[e].system_success, r.episodes[e].system_success);
  }
  EXPECT_EQ(back.episodes[0].formation_error_m, 0.125);
  EXPECT_TRUE(std::isnan(back.episodes[1].formation_error_m));
  EXPECT_EQ(back.episodes[0].estimation_rmse_m, 0.1 + 0.2);
  EXPECT_EQ(back.episodes[1].estimation_rmse_m, 0.0);
}

// An eval.csv written before the estimation_rmse column existed reads with an RMSE of 0.
TEST(EpisodeCsv, ReadsFilesWithoutTheEstimationColumn) {
  std::ostringstream out;
  write_episode_csv(out, two_episodes(0.1));
  std::string text = out.str();
  const std::size_t header_end = text.find('\n');
  std::string legacy;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    // The estimation column is the sixth field of every line.
    std::size_t at = 0;
    for (int comma = 0; comma < 5; ++comma) at = line.find(',', at) + 1;
    legacy += line.substr(0, at) + line.substr(line.find(',', at) + 1) + "\n";
  }
  ASSERT_NE(header_end, std::string::npos);
  ASSERT_EQ(legacy.find("estimation_rmse"), std::string::npos);
  const EvaluationResult back =
      read_episode_csv(temp_file("auvtrack_episode_csv_legacy.csv", legacy), 2, 2);
  ASSERT_EQ(back.episodes.size(), 2u);
  EXPECT_EQ(back.episodes[0].estimation_rmse_m, 0.0);
  EXPECT_EQ(back.episodes[0].formation_error_m, 0.125);
  EXPECT_EQ(back.episodes[1].per_auv_success, two_episodes(0.1).episodes[1].per_auv_success);
}

TEST(EpisodeCsv, RejectsDamagedFiles) {
  std::ostringstream out;
  write_episode_csv(out, two_episodes(0.0));
  const std::string good = out.str();
  const auto expect_error = [](const std::filesystem::path& p, int episodes, int auvs,
                               const std::string& needle) {
    try {
      read_episode_csv(p, episodes, auvs);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("/nonexistent/eval.csv", 2, 2, "cannot be read");
  const auto p = temp_file("auvtrack_episode_csv_bad.csv", good);
  expect_error(p, 3, 2, "holds 2 episodes, expected 3");
  expect_error(p, 2, 3, ":1: expected the header");
  std::string truncated = good.substr(0, good.size() - 5);
  expect_error(temp_file("auvtrack_episode_csv_trunc.csv", truncated), 2, 2, ":3: expected 15");
  std::string word = good;
  word.replace(word.find("-10.5"), 5, "abc");
  expect_error(temp_file("auvtrack_episode_csv_word.csv", word), 2, 2, "not a number: 'abc'");
}

TEST(AlgorithmReport, MeansPerSeedIqmAndNeverContact) {
  AlgorithmEvaluation a{"masac", {{1, two_episodes(0.0)}, {2, two_episodes(0.2)}}};
  const nlohmann::json j = algorithm_report_json(a, 200, 1);
  EXPECT_EQ(j["name"], "masac");
  EXPECT_EQ(j["seeds"], nlohmann::json::array({1, 2}));
  EXPECT_EQ(j["episodes_per_seed"], 2);
  // AUV 0: seed 1 episodes 0.5, 1.0 → 0.75; seed 2 episodes 0.7, 1.0 → 0.85.
  EXPECT_DOUBLE_EQ(j["per_auv_success"][0]["per_seed"][0].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(j["per_auv_success"][0]["per_seed"][1].get<double>(), 0.85);
  EXPECT_DOUBLE_EQ(j["per_auv_success"][0]["mean"].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["per_auv_success"][0]["iqm"].get<double>(), 0.8);
  EXPECT_LE(j["per_auv_success"][0]["ci95"][0].get<double>(), 0.8);
  EXPECT_GE(j["per_auv_success"][0]["ci95"][1].get<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["system_success"]["mean"].get<double>(), 0.875);
  // AUV 1 never made contact in episode 0 of either seed: its first contact averages 40.
  EXPECT_EQ(j["never_contact_episodes"], nlohmann::json::array({0, 2}));
  EXPECT_DOUBLE_EQ(j["first_contact_step"][1]["mean"].get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(j["first_contact_step"][0]["mean"].get<double>(), 20.0);
  // Formation error is undefined in episode 1: only episode 0's 0.125 counts.
  EXPECT_DOUBLE_EQ(j["formation_error_m"]["mean"].get<double>(), 0.125);
  EXPECT_DOUBLE_EQ(j["collisions_per_episode"]["mean"].get<double>(), 1.5);

  const std::string table = results_markdown_table(nlohmann::json::array({j}));
  EXPECT_NE(table.find("| masac | 2 | 0.800 ["), std::string::npos) << table;
  EXPECT_NE(table.find("AUV 2 success"), std::string::npos);
  EXPECT_NE(table.find("Interquartile mean"), std::string::npos);
}

EvaluationResult constant_success(int episodes, double success) {
  EvaluationResult r;
  for (int e = 0; e < episodes; ++e) {
    r.episodes.push_back(episode({success}, success, {5}, {0}, 0.1));
    r.returns.push_back(-1.0);
  }
  return r;
}

TEST(AlgorithmReport, TheIntervalShowsTheSpreadOverSeeds) {
  // Two seeds, each the same in all 40 episodes: one succeeds, one fails. Resampling episodes
  // within each seed would give a zero-width interval; redrawing the seeds does not.
  const nlohmann::json j = algorithm_report_json(
      {"x", {{1, constant_success(40, 1.0)}, {2, constant_success(40, 0.0)}}}, 2000, 3);
  const nlohmann::json& s = j["system_success"];
  EXPECT_DOUBLE_EQ(s["mean"].get<double>(), 0.5);
  EXPECT_LT(s["ci95"][0].get<double>(), 0.4);
  EXPECT_GT(s["ci95"][1].get<double>(), 0.6);
  // Identical seeds: no spread to show.
  const nlohmann::json same = algorithm_report_json(
      {"y", {{1, constant_success(40, 0.7)}, {2, constant_success(40, 0.7)}}}, 2000, 3);
  EXPECT_NEAR(same["system_success"]["ci95"][0].get<double>(), 0.7, 1e-12);
  EXPECT_NEAR(same["system_success"]["ci95"][1].get<double>(), 0.7, 1e-12);
}

TEST(AlgorithmReport, OneSeedResamplesItsEpisodes) {
  EvaluationResult r = constant_success(40, 0.0);
  for (int e = 0; e < 20; ++e) r.episodes[e].system_success = 1.0;
  const nlohmann::json j = algorithm_report_json({"lgvf", {{0, r}}}, 2000, 3);
  EXPECT_DOUBLE_EQ(j["system_success"]["mean"].get<double>(), 0.5);
  EXPECT_LT(j["system_success"]["ci95"][0].get<double>(), 0.45);
  EXPECT_GT(j["system_success"]["ci95"][1].get<double>(), 0.55);
}

TEST(AlgorithmReport, RefusesEmptyOrUnequalEvaluations) {
  EXPECT_THROW(algorithm_report_json({"x", {}}), std::invalid_argument);
  EvaluationResult shorter = two_episodes(0.0);
  shorter.episodes.pop_back();
  shorter.returns.pop_back();
  EXPECT_THROW(algorithm_report_json({"x", {{1, two_episodes(0.0)}, {2, shorter}}}),
               std::invalid_argument);
  EXPECT_THROW(results_markdown_table(nlohmann::json::array()), std::invalid_argument);
}

}  // namespace
}  // namespace auvtrack
