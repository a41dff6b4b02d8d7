#include "eval/sweep.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "config/scenario_loader.h"
#include "config/train_config_loader.h"
#include "episode_fixtures.h"

namespace auvtrack {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// The message of the std::invalid_argument or ConfigError that `action` throws ("" for none).
template <class Action>
std::string error_of(Action&& action) {
  try {
    action();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string grid_error(const std::string& spec) {
  return error_of([&] { parse_grid_spec(spec); });
}
std::string random_error(const std::string& spec) {
  return error_of([&] { parse_random_spec(spec); });
}

std::vector<std::string> values_of(const SweepPoint& point) {
  std::vector<std::string> out;
  for (const SweepOverride& o : point.overrides) out.push_back(o.key + "=" + o.value);
  return out;
}

// ---------------------------------------------------------------------------------------------
// parsing

TEST(SweepParse, SplitsAtTopLevelCommasOnly) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_top_level("1e-3, 3e-4", "--grid"), (V{"1e-3", "3e-4"}));
  EXPECT_EQ(split_top_level("[64,64],[256, 256]", "--grid"), (V{"[64,64]", "[256, 256]"}));
  EXPECT_EQ(split_top_level("[[1,2],[3]],4", "--grid"), (V{"[[1,2],[3]]", "4"}));
  EXPECT_EQ(split_top_level(R"("a,b",'c,d')", "--grid"), (V{R"("a,b")", "'c,d'"}));
  // An escaped quote does not end a basic string; a literal string has no escapes.
  EXPECT_EQ(split_top_level(R"("a\",b",'c\',d)", "--grid"), (V{R"("a\",b")", R"('c\')", "d"}));
  EXPECT_EQ(split_top_level("{a = 1, b = 2},3", "--grid"), (V{"{a = 1, b = 2}", "3"}));
  EXPECT_EQ(split_top_level("1,,2", "--grid"), (V{"1", "", "2"}));
}

TEST(SweepParse, SplitRefusesUnbalancedBracketsAndStrings) {
  EXPECT_THAT(error_of([] { split_top_level("[1,2", "--grid x"); }),
              HasSubstr("--grid x: '[1,2' lacks a closing ']'"));
  EXPECT_THAT(error_of([] { split_top_level("1]", "--grid x"); }), HasSubstr("unbalanced ']'"));
  EXPECT_THAT(error_of([] { split_top_level("[1}", "--grid x"); }), HasSubstr("unbalanced '}'"));
  EXPECT_THAT(error_of([] { split_top_level("\"abc", "--grid x"); }),
              HasSubstr("unterminated string"));
}

TEST(SweepParse, GridValuesAreTomlInCanonicalForm) {
  GridAxis axis = parse_grid_spec("actor_lr=1e-3,3e-4");
  EXPECT_EQ(axis.key, "actor_lr");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"0.001", "0.0003"}));
  axis = parse_grid_spec("hidden_sizes=[64,64],[256, 256, 256]");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"[64, 64]", "[256, 256, 256]"}));
  axis = parse_grid_spec(R"(algorithm="masac", 'mappo')");
  EXPECT_EQ(axis.values, (std::vector<std::string>{R"("masac")", R"("mappo")"}));
  axis = parse_grid_spec(" shared_actor = true,false ");
  EXPECT_EQ(axis.key, "shared_actor");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"true", "false"}));
  axis = parse_grid_spec("batch_size=64");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"64"}));
}

TEST(SweepParse, GridErrorsNameTheOptionAndWhatIsWrong) {
  EXPECT_THAT(grid_error("actor_lr"), HasSubstr("--grid 'actor_lr': expected KEY=V1,V2,..."));
  EXPECT_THAT(grid_error("=1,2"), HasSubstr("--grid '=1,2': empty key"));
  EXPECT_THAT(grid_error("actor_lrr=1e-3"),
              HasSubstr("--grid actor_lrr: not a [train] key (did you mean 'actor_lr'?)"));
  // Nothing close: every key is listed.
  const std::string far = grid_error("zzzzzzzzzzzz=1");
  EXPECT_THAT(far, HasSubstr("--grid zzzzzzzzzzzz: not a [train] key"));
  EXPECT_THAT(far, HasSubstr("actor_lr, algorithm"));
  EXPECT_THAT(grid_error("preset=\"paper\""), HasSubstr("not a [train] key"));
  EXPECT_THAT(grid_error("actor_lr="), HasSubstr("--grid actor_lr: no values"));
  EXPECT_THAT(grid_error("actor_lr=  "), HasSubstr("--grid actor_lr: no values"));
  EXPECT_THAT(grid_error("actor_lr=1e-3,,3e-4"), HasSubstr("--grid actor_lr: empty value"));
  EXPECT_THAT(grid_error("actor_lr=1e-3,"), HasSubstr("--grid actor_lr: empty value"));
  EXPECT_THAT(grid_error("actor_lr=abc"), HasSubstr("--grid actor_lr: 'abc' is not a TOML value"));
  EXPECT_THAT(grid_error("algorithm=masac"), HasSubstr("'masac' is not a TOML value"));
  // One value, not a value followed by more TOML.
  EXPECT_THAT(grid_error("actor_lr=1\nw = 2"), HasSubstr("is not a TOML value"));
  EXPECT_THAT(grid_error("actor_lr=1e-3,0.001"),
              HasSubstr("--grid actor_lr: value 0.001 is listed twice"));
  EXPECT_THAT(grid_error("hidden_sizes={a = 1}"), HasSubstr("holds a table"));
  EXPECT_THAT(grid_error("hidden_sizes=[64,64"), HasSubstr("lacks a closing ']'"));
  for (const char* key : {"total_steps", "episodes", "threads"}) {
    EXPECT_THAT(grid_error(std::string(key) + "=1,2"), HasSubstr("cannot be swept")) << key;
  }
}

TEST(SweepParse, KeysAreTheTrainKeysTheExperimentLeavesFree) {
  const std::vector<std::string> keys = sweep_key_names();
  for (const char* key : {"algorithm", "actor_lr", "hidden_sizes", "ppo_lr", "gamma"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  for (const char* key : {"preset", "total_steps", "episodes", "threads"}) {
    EXPECT_EQ(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  // Every one of them is a key the loader reads: setting it to its own default is accepted.
  const toml::table defaults = train_config_to_table(TrainConfig{});
  EXPECT_EQ(keys.size() + 4, defaults.size());
}

TEST(SweepParse, RandomDistributions) {
  RandomAxis a = parse_random_spec("actor_lr=loguniform:1e-4:1e-3");
  EXPECT_EQ(a.key, "actor_lr");
  EXPECT_EQ(a.kind, RandomAxis::Kind::kLogUniform);
  EXPECT_EQ(a.lo, 1e-4);
  EXPECT_EQ(a.hi, 1e-3);
  a = parse_random_spec("gamma=uniform:0.9:0.99");
  EXPECT_EQ(a.kind, RandomAxis::Kind::kUniform);
  EXPECT_EQ(a.lo, 0.9);
  EXPECT_EQ(a.hi, 0.99);
  a = parse_random_spec("target_entropy=uniform:-2:0");  // integers accepted as numbers
  EXPECT_EQ(a.lo, -2.0);
  a = parse_random_spec("batch_size=int:32:256");
  EXPECT_EQ(a.kind, RandomAxis::Kind::kInt);
  EXPECT_EQ(a.int_lo, 32);
  EXPECT_EQ(a.int_hi, 256);
  a = parse_random_spec("hidden_sizes=choice:[64,64],[256,256]");
  EXPECT_EQ(a.kind, RandomAxis::Kind::kChoice);
  EXPECT_EQ(a.choices, (std::vector<std::string>{"[64, 64]", "[256, 256]"}));
  a = parse_random_spec("gamma=uniform:0.9:0.9");  // LO = HI: that value
  EXPECT_EQ(a.lo, a.hi);
}

TEST(SweepParse, RandomErrorsNameTheOptionAndWhatIsWrong) {
  EXPECT_THAT(random_error("actor_lr"), HasSubstr("--random 'actor_lr': expected KEY=uniform"));
  EXPECT_THAT(random_error("=uniform:0:1"), HasSubstr("empty key"));
  EXPECT_THAT(random_error("gama=uniform:0.9:0.99"), HasSubstr("did you mean 'gamma'?"));
  EXPECT_THAT(random_error("gamma=normal:0:1"),
              HasSubstr("--random gamma: unknown distribution 'normal'"));
  EXPECT_THAT(random_error("gamma="), HasSubstr("unknown distribution ''"));
  EXPECT_THAT(random_error("gamma=uniform"), HasSubstr("expected uniform:LO:HI"));
  EXPECT_THAT(random_error("gamma=uniform:0.9"), HasSubstr("expected uniform:LO:HI"));
  EXPECT_THAT(random_error("gamma=uniform:0.1:0.5:0.9"), HasSubstr("expected uniform:LO:HI"));
  EXPECT_THAT(random_error("gamma=uniform:a:0.9"), HasSubstr("LO 'a' is not a finite number"));
  EXPECT_THAT(random_error("gamma=uniform:0.1:inf"), HasSubstr("HI 'inf' is not a finite number"));
  EXPECT_THAT(random_error("gamma=uniform:0.9:0.1"), HasSubstr("--random gamma: LO 0.9 > HI 0.1"));
  EXPECT_THAT(random_error("actor_lr=loguniform:0:1e-3"),
              HasSubstr("--random actor_lr: loguniform needs LO > 0 (got 0)"));
  EXPECT_THAT(random_error("actor_lr=loguniform:-1:1e-3"), HasSubstr("loguniform needs LO > 0"));
  EXPECT_THAT(random_error("batch_size=int:1.5:8"), HasSubstr("LO '1.5' is not an integer"));
  EXPECT_THAT(random_error("batch_size=int:16:8"), HasSubstr("LO 16 > HI 8"));
  EXPECT_THAT(random_error("hidden_sizes=choice"), HasSubstr("expected choice:V1,V2,..."));
  EXPECT_THAT(random_error("hidden_sizes=choice:"), HasSubstr("--random hidden_sizes: no values"));
  EXPECT_THAT(random_error("algorithm=choice:mappo"), HasSubstr("is not a TOML value"));
  EXPECT_THAT(random_error("threads=int:1:2"), HasSubstr("cannot be swept"));
}

// ---------------------------------------------------------------------------------------------
// points

TEST(SweepPoints, IdsAreNumberedInPointOrderAndSort) {
  EXPECT_EQ(sweep_point_id(0, 1), "p00");
  EXPECT_EQ(sweep_point_id(7, 8), "p07");
  EXPECT_EQ(sweep_point_id(99, 100), "p99");
  EXPECT_EQ(sweep_point_id(5, 101), "p005");
  EXPECT_EQ(sweep_point_id(999, 1000), "p999");
}

TEST(SweepPoints, GridIsTheCartesianProductFirstAxisSlowest) {
  const std::vector<SweepPoint> points = grid_points(
      {parse_grid_spec("actor_lr=1e-3,3e-4"), parse_grid_spec("hidden_sizes=[64],[128],[256]")});
  ASSERT_EQ(points.size(), 6u);
  const std::vector<std::vector<std::string>> expected = {
      {"actor_lr=0.001", "hidden_sizes=[64]"},   {"actor_lr=0.001", "hidden_sizes=[128]"},
      {"actor_lr=0.001", "hidden_sizes=[256]"},  {"actor_lr=0.0003", "hidden_sizes=[64]"},
      {"actor_lr=0.0003", "hidden_sizes=[128]"}, {"actor_lr=0.0003", "hidden_sizes=[256]"}};
  for (std::size_t p = 0; p < points.size(); ++p) {
    EXPECT_EQ(points[p].id, sweep_point_id(p, 6));
    EXPECT_EQ(values_of(points[p]), expected[p]) << p;
  }
  // One axis: its values in order.
  const std::vector<SweepPoint> one = grid_points({parse_grid_spec("gamma=0.9,0.95,0.99")});
  ASSERT_EQ(one.size(), 3u);
  EXPECT_EQ(values_of(one[2]), (std::vector<std::string>{"gamma=0.99"}));
}

TEST(SweepPoints, GridRefusesARepeatedKeyAndTooManyPoints) {
  EXPECT_THAT(error_of([] {
                grid_points({parse_grid_spec("gamma=0.9"), parse_grid_spec("gamma=0.99")});
              }),
              HasSubstr("--grid gamma: the key is given twice"));
  const auto values = [](int n) {
    std::vector<int> list(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) list[static_cast<std::size_t>(k)] = k + 1;
    return fmt::format("{}", fmt::join(list, ","));
  };
  // 10 x 10 x 10 = 1000 is the cap; one more value is refused.
  EXPECT_EQ(grid_points({parse_grid_spec("batch_size=" + values(10)),
                         parse_grid_spec("ppo_epochs=" + values(10)),
                         parse_grid_spec("minibatches=" + values(10))})
                .size(),
            kMaxSweepPoints);
  EXPECT_THAT(error_of([&] {
                grid_points({parse_grid_spec("batch_size=" + values(11)),
                             parse_grid_spec("ppo_epochs=" + values(10)),
                             parse_grid_spec("minibatches=" + values(10))});
              }),
              HasSubstr("--grid: 11 x 10 x 10 points, more than the 1000 a sweep runs"));
}

std::vector<RandomAxis> search_axes() {
  return {parse_random_spec("actor_lr=loguniform:1e-4:1e-3"),
          parse_random_spec("gamma=uniform:0.9:0.99"), parse_random_spec("batch_size=int:32:64"),
          parse_random_spec("hidden_sizes=choice:[64,64],[256,256]")};
}

TEST(SweepPoints, RandomSearchIsReproducibleFromItsSeed) {
  const std::vector<SweepPoint> a = random_points(search_axes(), 8, 1);
  const std::vector<SweepPoint> b = random_points(search_axes(), 8, 1);
  const std::vector<SweepPoint> c = random_points(search_axes(), 8, 2);
  ASSERT_EQ(a.size(), 8u);
  std::set<std::vector<std::string>> distinct;
  for (std::size_t p = 0; p < a.size(); ++p) {
    EXPECT_EQ(a[p].id, sweep_point_id(p, 8));
    EXPECT_EQ(values_of(a[p]), values_of(b[p]));
    EXPECT_NE(values_of(a[p]), values_of(c[p])) << p;
    ASSERT_EQ(a[p].overrides.size(), 4u);
    EXPECT_EQ(a[p].overrides[0].key, "actor_lr");  // the axes' order
    EXPECT_EQ(a[p].overrides[3].key, "hidden_sizes");
    distinct.insert(values_of(a[p]));
  }
  EXPECT_EQ(distinct.size(), 8u);
  // More samples extend the list: point k depends on the seed and k only.
  const std::vector<SweepPoint> more = random_points(search_axes(), 11, 1);
  for (std::size_t p = 0; p < a.size(); ++p) EXPECT_EQ(values_of(more[p]), values_of(a[p]));
}

TEST(SweepPoints, EverySampleLiesInItsDistribution) {
  const std::vector<SweepPoint> points = random_points(
      {parse_random_spec("actor_lr=loguniform:1e-4:1e-2"),
       parse_random_spec("gamma=uniform:0.9:0.99"), parse_random_spec("batch_size=int:30:33"),
       parse_random_spec("hidden_sizes=choice:[64],[128],[256]"),
       parse_random_spec("target_entropy=int:-1:-1")},
      1000, 7);
  std::map<std::string, int> ints, choices;
  int below_geometric_mean = 0;
  for (const SweepPoint& p : points) {
    const double lr = std::stod(p.overrides[0].value);
    EXPECT_GE(lr, 1e-4);
    EXPECT_LE(lr, 1e-2);
    below_geometric_mean += lr < 1e-3 ? 1 : 0;
    const double gamma = std::stod(p.overrides[1].value);
    EXPECT_GE(gamma, 0.9);
    EXPECT_LE(gamma, 0.99);
    ++ints[p.overrides[2].value];
    ++choices[p.overrides[3].value];
    EXPECT_EQ(p.overrides[4].value, "-1");
  }
  // Log-uniform: half of the samples below the geometric mean of the bounds (a uniform draw
  // would put 9%) — the stream is fixed by the seed, so this is exact, not a statistical test.
  EXPECT_GT(below_geometric_mean, 400);
  EXPECT_LT(below_geometric_mean, 600);
  // int: both bounds included, nothing outside.
  EXPECT_EQ(ints.size(), 4u);
  for (const char* v : {"30", "31", "32", "33"}) EXPECT_GT(ints[v], 150) << v;
  EXPECT_EQ(choices.size(), 3u);
  for (const char* v : {"[64]", "[128]", "[256]"}) EXPECT_GT(choices[v], 250) << v;
}

TEST(SweepPoints, RandomRefusesARepeatedKeyAndBadSampleCounts) {
  EXPECT_THAT(error_of([] {
                random_points({parse_random_spec("gamma=uniform:0.9:0.99"),
                               parse_random_spec("gamma=uniform:0.9:0.95")},
                              4, 1);
              }),
              HasSubstr("--random gamma: the key is given twice"));
  EXPECT_THAT(error_of([] { random_points(search_axes(), 0, 1); }),
              HasSubstr("--samples: must be in [1, 1000] (got 0)"));
  EXPECT_THAT(error_of([] { random_points(search_axes(), 1001, 1); }),
              HasSubstr("--samples: must be in [1, 1000] (got 1001)"));
}

TEST(SweepPoints, TheRequestChoosesGridOrRandomSearch) {
  SweepRequest r;
  EXPECT_THAT(error_of([&] { sweep_request_points(r); }), HasSubstr("give the points to sweep"));
  r.grid = {"gamma=0.9,0.99"};
  EXPECT_EQ(sweep_request_points(r).size(), 2u);
  r.random = {"actor_lr=loguniform:1e-4:1e-3"};
  EXPECT_THAT(error_of([&] { sweep_request_points(r); }),
              HasSubstr("--grid and --random cannot be combined"));
  r.random.clear();
  r.samples = 4;
  EXPECT_THAT(error_of([&] { sweep_request_points(r); }),
              HasSubstr("--samples applies to --random"));
  r.samples.reset();
  r.search_seed = 3;
  EXPECT_THAT(error_of([&] { sweep_request_points(r); }),
              HasSubstr("--search-seed applies to --random"));
  r = SweepRequest{};
  r.random = {"actor_lr=loguniform:1e-4:1e-3"};
  EXPECT_THAT(error_of([&] { sweep_request_points(r); }), HasSubstr("--random needs --samples"));
  r.samples = 3;
  const std::vector<SweepPoint> default_seed = sweep_request_points(r);
  EXPECT_EQ(values_of(default_seed[2]),
            values_of(random_points({parse_random_spec(r.random[0])}, 3, kDefaultSearchSeed)[2]));
  r.grid = {};
  r.random = {"actor_lr=loguniform:1e-4:1e-3", "actor_lr=uniform:1e-4:1e-3"};
  EXPECT_THAT(error_of([&] { sweep_request_points(r); }), HasSubstr("given twice"));
}

// ---------------------------------------------------------------------------------------------
// point configs

TEST(SweepConfig, APointOverridesTheBaseAndRoundTrips) {
  const TrainConfig base = load_train_config("paper");
  const std::vector<SweepPoint> points =
      random_points({parse_random_spec("actor_lr=loguniform:1e-4:1e-3"),
                     parse_random_spec("algorithm=choice:\"mappo\""),
                     parse_random_spec("hidden_sizes=choice:[32,48]")},
                    5, 11);
  for (const SweepPoint& point : points) {
    const TrainConfig c = sweep_point_config(base, point, "test point");
    EXPECT_EQ(c.preset, "paper");
    EXPECT_EQ(c.algorithm, Algorithm::kMappo);
    EXPECT_EQ(c.hidden_sizes, (std::vector<int>{32, 48}));
    EXPECT_EQ(c.gamma, base.gamma);  // not overridden: the base's
    const double drawn = std::stod(point.overrides[0].value);
    EXPECT_EQ(std::memcmp(&c.actor_lr, &drawn, sizeof drawn), 0) << point.overrides[0].value;
    // The point's config.toml reads back to the same config, bit for bit.
    const std::string text = train_config_to_toml(c);
    const TrainConfig back = parse_train_config(text, "config.toml");
    EXPECT_EQ(train_config_to_toml(back), text);
    EXPECT_EQ(std::memcmp(&back.actor_lr, &c.actor_lr, sizeof c.actor_lr), 0);
    EXPECT_THAT(text, HasSubstr("actor_lr = " + point.overrides[0].value + "\n"));
    EXPECT_THAT(text, HasSubstr("base = \"paper\""));
  }
}

TEST(SweepConfig, TheLoaderValidatesEveryPointAndNamesIt) {
  const TrainConfig base;
  const auto point_error = [&](const std::string& spec) {
    const std::vector<SweepPoint> points = grid_points({parse_grid_spec(spec)});
    return error_of([&] {
      for (const SweepPoint& p : points) {
        sweep_point_config(base, p,
                           "--grid point " + p.id + " (" + sweep_overrides_text(p.overrides) + ")");
      }
    });
  };
  EXPECT_EQ(point_error("actor_lr=0.5,1"), "");
  EXPECT_EQ(point_error("actor_lr=0.5,2"),
            "--grid point p01 (actor_lr = 2): train.actor_lr: must be in (0, 1] (got 2)");
  EXPECT_THAT(point_error("hidden_sizes=3"),
              HasSubstr("--grid point p00 (hidden_sizes = 3): train.hidden_sizes: expected an "
                        "array"));
  EXPECT_THAT(point_error("hidden_sizes=[]"), HasSubstr("must list at least one layer width"));
  EXPECT_THAT(point_error("actor_lr=\"abc\""),
              HasSubstr("train.actor_lr: expected a number, got a string"));
  EXPECT_THAT(point_error("batch_size=1.5"), HasSubstr("train.batch_size: expected an integer"));
  EXPECT_THAT(point_error("algorithm=\"sac\""), HasSubstr("train.algorithm"));
  // Relations between keys: a point of two axes.
  const std::vector<SweepPoint> points =
      grid_points({parse_grid_spec("batch_size=16,512"), parse_grid_spec("buffer_size=256")});
  EXPECT_NO_THROW(sweep_point_config(base, points[0], "p00"));
  EXPECT_THAT(error_of([&] { sweep_point_config(base, points[1], "--grid point p01"); }),
              HasSubstr("--grid point p01: train.buffer_size: must be >= train.batch_size"));
}

TEST(SweepConfig, OverridesAsJsonAndText) {
  const SweepPoint point =
      grid_points({parse_grid_spec("actor_lr=3e-4"), parse_grid_spec("hidden_sizes=[64,64]"),
                   parse_grid_spec("algorithm=\"mappo\""), parse_grid_spec("shared_actor=false"),
                   parse_grid_spec("batch_size=128")})
          .front();
  const nlohmann::json json = sweep_overrides_json(point.overrides);
  EXPECT_EQ(json, nlohmann::json::parse(R"({"actor_lr": 0.0003, "hidden_sizes": [64, 64],
      "algorithm": "mappo", "shared_actor": false, "batch_size": 128})"));
  EXPECT_TRUE(json["batch_size"].is_number_integer());
  EXPECT_EQ(sweep_overrides_text(point.overrides),
            "actor_lr = 0.0003, hidden_sizes = [64, 64], algorithm = \"mappo\", shared_actor = "
            "false, batch_size = 128");
}

// ---------------------------------------------------------------------------------------------
// ranking and report

nlohmann::json summary(const nlohmann::json& mean, double lo, double hi) {
  return {{"mean", mean}, {"ci95", {lo, hi}}};
}

nlohmann::json point(const std::string& id, const std::vector<nlohmann::json>& means) {
  nlohmann::json p = {
      {"id", id}, {"overrides_text", "gamma = 0.9"}, {"tasks", nlohmann::json::array()}};
  for (const nlohmann::json& m : means) {
    p["tasks"].push_back({{"name", "t"}, {"system_success", summary(m, 0.1, 0.9)}});
  }
  return p;
}

TEST(SweepReport, PointsRankByTheMeanOverTasks) {
  const nlohmann::json points = {
      point("p00", {0.5, 0.5}),      // 0.5
      point("p01", {0.9, 0.3}),      // 0.6
      point("p02", {0.2, 1.0}),      // 0.6: tied with p01, after it
      point("p03", {nullptr, 1.0}),  // undefined: last
      point("p04", {0.7, 0.1}),      // 0.4
  };
  EXPECT_EQ(rank_sweep_points(points), (std::vector<std::size_t>{1, 2, 0, 4, 3}));
  EXPECT_TRUE(rank_sweep_points(nlohmann::json::array()).empty());
}

TEST(SweepReport, MarkdownRanksThePointsWithPerTaskIntervals) {
  nlohmann::json sweep = {{"command", "auvtrack sweep --out x"},
                          {"date", "2026-01-01 00:00 UTC"},
                          {"machine", "test"},
                          {"config", "tuned"},
                          {"search", "grid"},
                          {"tasks", {"paper", "hard"}},
                          {"budget", "quick"},
                          {"total_steps", 0},
                          {"seeds", 3},
                          {"eval_episodes", 100},
                          {"eval_seed", 2026},
                          {"best", "p01"},
                          {"ranking", {"p01", "p00"}},
                          {"train_command", "auvtrack train --config x/best.toml"}};
  sweep["points"] = {point("p00", {0.5, 0.25}), point("p01", {0.75, 0.5})};
  sweep["points"][0]["rank"] = 2;
  sweep["points"][0]["mean_system_success"] = 0.375;
  sweep["points"][1]["rank"] = 1;
  sweep["points"][1]["mean_system_success"] = 0.625;
  sweep["points"][1]["overrides_text"] = "gamma = 0.99";
  const std::string md = sweep_report_markdown(sweep);
  EXPECT_THAT(md, HasSubstr("| rank | point | overrides | mean system success | paper | hard |\n"
                            "|---|---|---|---|---|---|\n"
                            "| 1 | p01 | `gamma = 0.99` | 0.625 | 0.750 [0.100, 0.900] | "
                            "0.500 [0.100, 0.900] |\n"
                            "| 2 | p00 | `gamma = 0.9` | 0.375 | 0.500 [0.100, 0.900] | "
                            "0.250 [0.100, 0.900] |\n"));
  EXPECT_THAT(md, HasSubstr("p01 (`gamma = 0.99`): its config is best.toml"));
  EXPECT_THAT(md, HasSubstr("    auvtrack train --config x/best.toml\n"));
  EXPECT_THAT(md, HasSubstr("grid search, 2 points; tasks paper, hard"));
}

// ---------------------------------------------------------------------------------------------
// run_sweep refuses before any work

TEST(SweepRun, RefusesBadRequestsBeforeCreatingTheDirectory) {
  const fs::path dir = fixtures::fresh_temp_dir("auvtrack-sweep-refusals");
  SweepRequest r;
  r.out = (dir / "out").string();
  r.grid = {"actor_lr=0.5,2"};
  EXPECT_THAT(error_of([&] { run_sweep(r, {}); }), HasSubstr("--grid point p01 (actor_lr = 2)"));
  r.grid = {"gamma=0.9"};
  r.tasks = "paper,nope";
  EXPECT_THAT(error_of([&] { run_sweep(r, {}); }), HasSubstr("--tasks: task 'nope'"));
  r.tasks = "paper";
  r.config = "no-such-config";
  EXPECT_THAT(error_of([&] { run_sweep(r, {}); }), HasSubstr("no-such-config"));
  r.config = "tuned";
  // Built without LibTorch (no policy loader): every sweep trains.
  try {
    run_sweep(r, {});
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("without LibTorch"));
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace auvtrack
