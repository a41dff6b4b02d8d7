#include "config/train_config_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>
#include <string>

#include "config/field_list.h"
#include "error_cases.h"

namespace auvtrack {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

// The message of the ConfigError that parsing `text` as "cfg.toml" throws, or "" if none.
std::string ParseError(std::string_view text) {
  return test::config_error_of([&] { parse_train_config(text, "cfg.toml"); });
}

std::string RunParseError(std::string_view text) {
  return test::config_error_of([&] { parse_run_config(text, "run.toml"); });
}

std::string ValidateError(const TrainConfig& config) {
  return test::config_error_of([&] { validate_train_config(config); });
}

std::string LoadError(const std::string& name) {
  return test::config_error_of([&] { load_train_config(name); });
}

void ExpectSame(double expected, double actual, const std::string& what) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(expected), std::bit_cast<std::uint64_t>(actual))
      << what << ": expected " << expected << ", got " << actual;
}

// Field by field, doubles bit for bit; and every key of the field list through the writer (whose
// shortest doubles read back to the same bits, so equal text is equal bits).
void ExpectSameTrain(const TrainConfig& e, const TrainConfig& a) {
  EXPECT_EQ(train_config_to_toml(e), train_config_to_toml(a));
  EXPECT_EQ(e.preset, a.preset);
  EXPECT_EQ(e.algorithm, a.algorithm);
  EXPECT_EQ(e.hidden_sizes, a.hidden_sizes);
  EXPECT_EQ(e.shared_actor, a.shared_actor);
  EXPECT_EQ(e.actor_agent_index, a.actor_agent_index);
  EXPECT_EQ(e.critic_view, a.critic_view);
  EXPECT_EQ(e.episodes, a.episodes);
  EXPECT_EQ(e.total_steps, a.total_steps);
  EXPECT_EQ(e.num_envs, a.num_envs);
  EXPECT_EQ(e.threads, a.threads);
  ExpectSame(e.gamma, a.gamma, "gamma");
  ExpectSame(e.reward_scale, a.reward_scale, "reward_scale");
  ExpectSame(e.collision_penalty_multiplier, a.collision_penalty_multiplier,
             "collision_penalty_multiplier");
  ExpectSame(e.standoff_penalty_per_m, a.standoff_penalty_per_m, "standoff_penalty_per_m");
  ExpectSame(e.separation_penalty, a.separation_penalty, "separation_penalty");
  ExpectSame(e.separation_distance_m, a.separation_distance_m, "separation_distance_m");
  ExpectSame(e.band_bonus, a.band_bonus, "band_bonus");
  EXPECT_EQ(e.reward_decomposition, a.reward_decomposition);
  EXPECT_EQ(e.guidance_observation, a.guidance_observation);
  EXPECT_EQ(e.arena_observation, a.arena_observation);
  ExpectSame(e.termination_penalty, a.termination_penalty, "termination_penalty");
  EXPECT_EQ(e.bootstrap_on_arena_exit, a.bootstrap_on_arena_exit);
  EXPECT_EQ(e.fast_forward_max_decisions, a.fast_forward_max_decisions);
  ExpectSame(e.grad_clip_norm, a.grad_clip_norm, "grad_clip_norm");
  EXPECT_EQ(e.checkpoint_every, a.checkpoint_every);

  ExpectSame(e.tau, a.tau, "tau");
  ExpectSame(e.actor_lr, a.actor_lr, "actor_lr");
  ExpectSame(e.critic_lr, a.critic_lr, "critic_lr");
  EXPECT_EQ(e.buffer_size, a.buffer_size);
  EXPECT_EQ(e.batch_size, a.batch_size);
  EXPECT_EQ(e.warmup_steps, a.warmup_steps);
  ExpectSame(e.updates_per_step, a.updates_per_step, "updates_per_step");

  EXPECT_EQ(e.auto_alpha, a.auto_alpha);
  ExpectSame(e.alpha, a.alpha, "alpha");
  ExpectSame(e.alpha_lr, a.alpha_lr, "alpha_lr");
  ExpectSame(e.target_entropy, a.target_entropy, "target_entropy");
  EXPECT_EQ(e.update_kernels, a.update_kernels);

  ExpectSame(e.noise_start, a.noise_start, "noise_start");
  ExpectSame(e.noise_end, a.noise_end, "noise_end");
  EXPECT_EQ(e.noise_decay_steps, a.noise_decay_steps);

  EXPECT_EQ(e.eval_every, a.eval_every);
  EXPECT_EQ(e.eval_episodes, a.eval_episodes);
  EXPECT_EQ(e.eval_seed, a.eval_seed);
  ExpectSame(e.stop_at_success, a.stop_at_success, "stop_at_success");
  ExpectSame(e.policy_noise, a.policy_noise, "policy_noise");
  ExpectSame(e.noise_clip, a.noise_clip, "noise_clip");
  EXPECT_EQ(e.policy_delay, a.policy_delay);

  EXPECT_EQ(e.rollout_steps, a.rollout_steps);
  EXPECT_EQ(e.ppo_epochs, a.ppo_epochs);
  EXPECT_EQ(e.minibatches, a.minibatches);
  ExpectSame(e.gae_lambda, a.gae_lambda, "gae_lambda");
  ExpectSame(e.clip_ratio, a.clip_ratio, "clip_ratio");
  ExpectSame(e.value_clip, a.value_clip, "value_clip");
  ExpectSame(e.entropy_coef, a.entropy_coef, "entropy_coef");
  ExpectSame(e.value_coef, a.value_coef, "value_coef");
  ExpectSame(e.ppo_lr, a.ppo_lr, "ppo_lr");
}

// Every field away from its default (and from the paper's), with doubles that need all 17
// digits, extremes of the ranges and integers beyond 32 bits.
TrainConfig UnusualTrainConfig() {
  TrainConfig c;
  c.preset = "paper";
  c.algorithm = Algorithm::kMappo;
  c.hidden_sizes = {1, 4096, 37};
  c.shared_actor = false;
  c.actor_agent_index = true;
  c.critic_view = CriticView::kJoint;
  c.episodes = 123457;
  c.total_steps = 9000000000123;
  c.num_envs = 4096;
  c.threads = 1;
  c.gamma = 0.1 + 0.2;
  c.reward_scale = 1.0 / 3.0;
  c.collision_penalty_multiplier = 7.5;
  c.standoff_penalty_per_m = 2.5;
  c.separation_penalty = 3.5;
  c.separation_distance_m = 0.75;
  c.band_bonus = 1.25;
  c.termination_penalty = 7.5;
  c.arena_observation = ArenaObservationChoice::kOff;
  c.reward_decomposition = RewardDecomposition::kScenario;
  c.guidance_observation = GuidanceObservationChoice::kClockwise;
  c.bootstrap_on_arena_exit = false;
  c.grad_clip_norm = 1e-300;
  c.checkpoint_every = 3;
  c.tau = 1.0;
  c.actor_lr = 2.0 / 3.0 * 1e-4;
  c.critic_lr = 1.2345678901234567e-5;
  c.buffer_size = 100000000;  // the limit
  c.batch_size = 1000001;
  c.warmup_steps = 0;
  c.updates_per_step = 0.1;
  c.auto_alpha = false;
  c.alpha = std::numeric_limits<double>::denorm_min();
  c.alpha_lr = 0.7;
  c.target_entropy = std::nextafter(-1e3, 0.0);
  c.update_kernels = UpdateKernels::kLibTorch;
  c.noise_start = 0.9;
  c.noise_end = 1e-17;
  c.noise_decay_steps = 1;
  c.eval_every = 9000000000123;
  c.eval_episodes = 1000000;
  c.eval_seed = 1000000000000000;  // the limit
  c.stop_at_success = 0.1 + 0.7;
  c.policy_noise = 1.0 / 7.0;
  c.noise_clip = 100.0;
  c.policy_delay = 1000000;
  c.rollout_steps = 1;
  c.ppo_epochs = 99;
  c.minibatches = 4096;
  c.gae_lambda = std::nextafter(1.0, 0.0);
  c.clip_ratio = 0.123456789012345678;
  c.value_clip = -0.0;
  c.entropy_coef = 1e-3;
  c.value_coef = 123.456;
  c.ppo_lr = 4.9e-5;
  return c;
}

// key -> value text of the "key = value" lines of a train file.
std::map<std::string, std::string> Values(const std::string& text) {
  std::map<std::string, std::string> values;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t equals = line.find(" = ");
    if (equals != std::string::npos) values[line.substr(0, equals)] = line.substr(equals + 3);
  }
  return values;
}

// ---------------------------------------------------------------------------------------------
// Presets

TEST(TrainConfigPresets, ListsThePresetsDefaultFirst) {
  const std::vector<TrainPresetInfo>& presets = train_config_presets();
  ASSERT_EQ(presets.size(), 2u);
  EXPECT_EQ(presets[0].name, "tuned");
  EXPECT_EQ(presets[0].name, kDefaultTrainPresetName);
  EXPECT_EQ(presets[1].name, "paper");
  for (const TrainPresetInfo& preset : presets) {
    EXPECT_FALSE(preset.description.empty()) << preset.name;
    EXPECT_EQ(preset.description.find('\n'), std::string::npos) << preset.name;
    const TrainConfig config = load_train_config(preset.name);
    EXPECT_EQ(config.preset, preset.name);
    EXPECT_EQ(ValidateError(config), "") << preset.name;
  }
}

TEST(TrainConfigPresets, TunedIsTheDefaultConstructedStruct) {
  ExpectSameTrain(TrainConfig{}, load_train_config("tuned"));
  EXPECT_EQ(TrainConfig{}.preset, "tuned");
  EXPECT_EQ(ValidateError(TrainConfig{}), "");
}

// Every field, so that the preset cannot follow a change of the tuned defaults.
TEST(TrainConfigPresets, PaperHasTableOneAndSacsUsualValues) {
  const TrainConfig c = load_train_config("paper");
  EXPECT_EQ(c.preset, "paper");
  EXPECT_EQ(c.algorithm, Algorithm::kMasac);
  // Table I.
  EXPECT_EQ(c.gamma, 0.99);
  EXPECT_EQ(c.tau, 0.005);
  EXPECT_EQ(c.actor_lr, 3e-4);
  EXPECT_EQ(c.critic_lr, 3e-4);
  EXPECT_EQ(c.buffer_size, 1000000);
  EXPECT_EQ(c.batch_size, 256);
  EXPECT_EQ(c.episodes, 500);
  // Not in the paper: SAC's usual values (docs/model.md, SAC defaults).
  EXPECT_EQ(c.hidden_sizes, (std::vector<int>{256, 256}));
  EXPECT_FALSE(c.shared_actor);
  EXPECT_EQ(c.reward_scale, 1.0);
  EXPECT_EQ(c.num_envs, 1);
  EXPECT_EQ(c.updates_per_step, 1.0);
  EXPECT_TRUE(c.auto_alpha);
  EXPECT_EQ(c.alpha_lr, 3e-4);
  EXPECT_EQ(c.ppo_lr, 3e-4);
  EXPECT_EQ(c.warmup_steps, 5000);
  EXPECT_EQ(c.alpha, 0.2);
  EXPECT_EQ(c.target_entropy, -1.0);
  EXPECT_FALSE(c.bootstrap_on_arena_exit);
  EXPECT_EQ(c.grad_clip_norm, 0.0);
  EXPECT_EQ(c.total_steps, 0);
  EXPECT_EQ(c.threads, 2);
  EXPECT_EQ(c.checkpoint_every, 10);
  EXPECT_EQ(c.noise_start, 0.3);
  EXPECT_EQ(c.noise_end, 0.05);
  EXPECT_EQ(c.noise_decay_steps, 100000);
  EXPECT_EQ(c.rollout_steps, 2048);
  EXPECT_EQ(c.ppo_epochs, 10);
  EXPECT_EQ(c.minibatches, 8);
  EXPECT_EQ(c.gae_lambda, 0.95);
  EXPECT_EQ(c.clip_ratio, 0.2);
  EXPECT_EQ(c.value_clip, 0.2);
  EXPECT_EQ(c.entropy_coef, 0.0);
  EXPECT_EQ(c.value_coef, 0.5);
}

TEST(TrainConfigPresets, AlgorithmNames) {
  EXPECT_STREQ(algorithm_name(Algorithm::kMasac), "masac");
  EXPECT_STREQ(algorithm_name(Algorithm::kMaddpg), "maddpg");
  EXPECT_STREQ(algorithm_name(Algorithm::kMatd3), "matd3");
  EXPECT_STREQ(algorithm_name(Algorithm::kMappo), "mappo");
  EXPECT_EQ(algorithm_from_name("matd3"), Algorithm::kMatd3);
  EXPECT_EQ(learner_algorithm_names(),
            (std::vector<std::string>{"masac", "maddpg", "matd3", "mappo"}));
  for (const Algorithm algorithm :
       {Algorithm::kMasac, Algorithm::kMaddpg, Algorithm::kMatd3, Algorithm::kMappo}) {
    const std::string text =
        std::string("[train]\nalgorithm = \"") + algorithm_name(algorithm) + "\"\n";
    EXPECT_EQ(parse_train_config(text, "cfg.toml").algorithm, algorithm);
  }
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(TrainConfigRoundTrip, EveryPresetReadsBackExactly) {
  for (const TrainPresetInfo& preset : train_config_presets()) {
    SCOPED_TRACE(preset.name);
    const TrainConfig original = load_train_config(preset.name);
    ExpectSameTrain(original, parse_train_config(train_config_to_toml(original), "round-trip"));
    toml::table table = train_config_to_table(original);
    table.erase("preset");
    ExpectSameTrain(
        original, train_config_from_table(table, "table", TrainConfig{.preset = original.preset}));
  }
}

TEST(TrainConfigRoundTrip, EveryFieldAndAwkwardDoublesReadBackExactly) {
  const TrainConfig original = UnusualTrainConfig();
  // The curriculum needs one env copy, which the unusual config's 4096 rule out: a second
  // config carries it.
  TrainConfig curriculum = UnusualTrainConfig();
  curriculum.num_envs = 1;
  curriculum.fast_forward_max_decisions = 1000000000;
  curriculum.minibatches = curriculum.rollout_steps;
  for (const TrainConfig& c : {original, curriculum}) {
    ASSERT_EQ(ValidateError(c), "");
    ExpectSameTrain(c, parse_train_config(train_config_to_toml(c), "round-trip"));
  }

  // Every key is written, and each differs from the default in one of the two.
  const std::map<std::string, std::string> unusual = Values(train_config_to_toml(original));
  const std::map<std::string, std::string> second = Values(train_config_to_toml(curriculum));
  const std::map<std::string, std::string> defaults = Values(train_config_to_toml(TrainConfig{}));
  ASSERT_EQ(unusual.size(), defaults.size());
  // `base` and every key of [train].
  EXPECT_EQ(unusual.size(), config_detail::train_keys(TrainConfig{}).size() + 1);
  for (const auto& [key, value] : defaults) {
    ASSERT_TRUE(unusual.contains(key)) << key;
    EXPECT_TRUE(unusual.at(key) != value || second.at(key) != value) << key;
  }
}

TEST(TrainConfigRoundTrip, WritesBaseThenTheTrainTableWithShortDoubles) {
  const std::string text = train_config_to_toml(load_train_config("paper"));
  EXPECT_THAT(text, StartsWith("base = \"paper\"\n\n[train]\n"));
  EXPECT_THAT(text, HasSubstr("\nactor_lr = 0.0003\n"));
  EXPECT_THAT(text, HasSubstr("\nalgorithm = \"masac\"\n"));
  EXPECT_THAT(text, HasSubstr("\nbuffer_size = 1000000\n"));
  EXPECT_THAT(text, HasSubstr("\ngamma = 0.99\n"));
  EXPECT_THAT(text, HasSubstr("\nhidden_sizes = [256, 256]\n"));
  EXPECT_THAT(text, HasSubstr("\nreward_scale = 1.0\n"));
  EXPECT_THAT(text, HasSubstr("\nshared_actor = false\n"));
  EXPECT_THAT(text, Not(HasSubstr("preset")));
}

TEST(TrainConfigRoundTrip, TableHasEveryFieldAndThePreset) {
  const toml::table table = train_config_to_table(UnusualTrainConfig());
  EXPECT_EQ(table.size(), config_detail::train_keys(TrainConfig{}).size() + 1);  // + preset
  EXPECT_EQ(table["preset"].value<std::string>(), "paper");
  EXPECT_EQ(table["algorithm"].value<std::string>(), "mappo");
  EXPECT_EQ(table["total_steps"].value<std::int64_t>(), 9000000000123);
  EXPECT_EQ(table["buffer_size"].value<std::int64_t>(), 100000000);
}

// ---------------------------------------------------------------------------------------------
// Accepted forms

TEST(TrainConfigParse, EmptyFileIsTheTunedPreset) {
  ExpectSameTrain(load_train_config("tuned"), parse_train_config("", "empty.toml"));
  ExpectSameTrain(load_train_config("tuned"), parse_train_config("[train]\n", "empty.toml"));
}

TEST(TrainConfigParse, OmittedKeysKeepTheTunedDefaults) {
  TrainConfig expected;
  expected.episodes = 7;
  expected.algorithm = Algorithm::kMaddpg;
  ExpectSameTrain(expected, parse_train_config(R"([train]
episodes = 7
algorithm = "maddpg"
)",
                                               "cfg.toml"));
}

TEST(TrainConfigParse, BaseChoosesThePresetTheFileOverrides) {
  TrainConfig expected = load_train_config("paper");
  expected.episodes = 100;
  expected.hidden_sizes = {64, 64, 64};
  const TrainConfig c = parse_train_config(R"(base = "paper"
[train]
episodes = 100
hidden_sizes = [64, 64, 64]
)",
                                           "cfg.toml");
  EXPECT_EQ(c.preset, "paper");
  ExpectSameTrain(expected, c);

  TrainConfig tuned;
  tuned.episodes = 100;
  ExpectSameTrain(tuned, parse_train_config("base = \"tuned\"\n[train]\nepisodes = 100\n", "x"));
}

TEST(TrainConfigParse, IntegersAreAcceptedForFloats) {
  const TrainConfig c = parse_train_config(R"([train]
reward_scale = 2
updates_per_step = 64
tau = 1
gae_lambda = 0
)",
                                           "cfg.toml");
  EXPECT_EQ(c.reward_scale, 2.0);
  EXPECT_EQ(c.updates_per_step, 64.0);
  EXPECT_EQ(c.tau, 1.0);
  EXPECT_EQ(c.gae_lambda, 0.0);
}

TEST(TrainConfigParse, RangeLimitsAreAccepted) {
  const TrainConfig c = parse_train_config(R"([train]
hidden_sizes = [1, 4096]
total_steps = 0
num_envs = 4096
threads = 1
grad_clip_norm = 0.0
tau = 1.0
buffer_size = 1
batch_size = 1
warmup_steps = 0
updates_per_step = 64.0
noise_start = 0.0
noise_end = 0.0
noise_decay_steps = 1
rollout_steps = 1
minibatches = 4096
gae_lambda = 1.0
value_clip = 0.0
entropy_coef = 0.0
)",
                                           "cfg.toml");
  EXPECT_EQ(c.minibatches, 4096);
  EXPECT_EQ(c.buffer_size, 1);
}

TEST(TrainConfigParse, TableOfALargerFile) {
  const toml::table document = toml::parse(std::string_view(R"(other = 1
[train]
gamma = 0.5
)"),
                                           std::string_view("big.toml"));
  const TrainConfig base = load_train_config("paper");
  const TrainConfig c = train_config_from_table(*document["train"].as_table(), "big.toml", base);
  EXPECT_EQ(c.preset, "paper");
  EXPECT_EQ(c.gamma, 0.5);
  EXPECT_EQ(c.batch_size, base.batch_size);

  const toml::table bad =
      toml::parse(std::string_view("[train]\ngamma = 1.5\n"), std::string_view("big.toml"));
  EXPECT_THROW(
      {
        try {
          train_config_from_table(*bad["train"].as_table(), "big.toml", base);
        } catch (const ConfigError& error) {
          EXPECT_STREQ(error.what(), "big.toml:2:9: train.gamma: must be in (0, 1) (got 1.5)");
          throw;
        }
      },
      ConfigError);
  const toml::table preset =
      toml::parse(std::string_view("[train]\npreset = \"paper\"\n"), std::string_view("big.toml"));
  EXPECT_THROW(train_config_from_table(*preset["train"].as_table(), "big.toml", base), ConfigError);
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the file, the line (and column) and the key.

using test::ErrorCase;

// Line 1 of each text follows R"( directly.
constexpr ErrorCase kErrorCases[] = {
    // Malformed TOML.
    {"SyntaxError", "[train]\ngamma = = 1\n", "cfg.toml:2:", "", "TOML syntax error"},
    {"DuplicateKey", "[train]\ngamma = 0.9\ngamma = 0.8\n", "cfg.toml:3:", "gamma",
     "TOML syntax error"},
    // Unknown keys and tables.
    {"UnknownKey", "[train]\ngama = 0.9\n", "cfg.toml:2:1:", "unknown key 'train.gama'",
     "did you mean 'train.gamma'?"},
    {"UnknownKeyFarFromAny", "[train]\nlearning_rate_schedule = 1\n",
     "cfg.toml:2:1:", "unknown key 'train.learning_rate_schedule'", ""},
    {"UnknownTable", "[trian]\ngamma = 0.9\n", "cfg.toml:1:", "unknown key 'trian'",
     "did you mean 'train'?"},
    {"UnknownSubTable", "[train.network]\nwidth = 3\n",
     "cfg.toml:1:", "unknown key 'train.network'", ""},
    {"TrainKeyAtTopLevel", "gamma = 0.9\n", "cfg.toml:1:1:", "unknown key 'gamma'",
     "did you mean 'train.gamma'?"},
    {"PresetAtTopLevel", "preset = \"paper\"\n", "cfg.toml:1:1:", "unknown key 'preset'",
     "did you mean 'base'?"},
    {"PresetInTrain", "[train]\npreset = \"paper\"\n", "cfg.toml:2:1:", "train.preset",
     "is set by the loader"},
    {"UnknownBase", "base = \"papr\"\n", "cfg.toml:1:", "base",
     "unknown value \"papr\" (allowed: \"tuned\", \"paper\")"},
    // Wrong types.
    {"NumberForBase", "base = 1\n", "cfg.toml:1:", "base", "expected a string, got an integer"},
    {"ValueForTrainTable", "train = 1\n", "cfg.toml:1:", "train",
     "expected a table, got an integer"},
    {"StringForNumber", "[train]\ngamma = \"high\"\n", "cfg.toml:2:9:", "train.gamma",
     "expected a number, got a string"},
    {"FloatForInteger", "[train]\nepisodes = 10.0\n", "cfg.toml:2:12:", "train.episodes",
     "expected an integer, got a floating-point number"},
    {"FloatForInt64", "[train]\nbuffer_size = 1e6\n", "cfg.toml:2:", "train.buffer_size",
     "expected an integer, got a floating-point number"},
    {"IntegerOutOfRange", "[train]\nepisodes = 3000000000\n", "cfg.toml:2:", "train.episodes",
     "out of range for a 32-bit integer (got 3000000000)"},
    {"NumberForBoolean", "[train]\nshared_actor = 1\n", "cfg.toml:2:", "train.shared_actor",
     "expected a boolean, got an integer"},
    {"NumberForAlgorithm", "[train]\nalgorithm = 1\n", "cfg.toml:2:", "train.algorithm",
     "expected a string, got an integer"},
    {"UnknownAlgorithm", "[train]\nalgorithm = \"sac\"\n", "cfg.toml:2:", "train.algorithm",
     "unknown value \"sac\" (allowed: \"masac\", \"maddpg\", \"matd3\", \"mappo\")"},
    {"NumberForHiddenSizes", "[train]\nhidden_sizes = 256\n", "cfg.toml:2:", "train.hidden_sizes",
     "expected an array of integers, got an integer"},
    {"FloatInHiddenSizes", "[train]\nhidden_sizes = [256, 1.5]\n",
     "cfg.toml:2:", "train.hidden_sizes[1]", "expected an integer, got a floating-point number"},
    {"HugeHiddenSize", "[train]\nhidden_sizes = [5000000000]\n",
     "cfg.toml:2:", "train.hidden_sizes[0]", "out of range for a 32-bit integer"},
    // Non-finite values.
    {"NanGamma", "[train]\ngamma = nan\n", "cfg.toml:2:9:", "train.gamma",
     "must be finite (got nan)"},
    {"InfRewardScale", "[train]\nreward_scale = inf\n", "cfg.toml:2:", "train.reward_scale",
     "must be finite (got inf)"},
    {"InfLearningRate", "[train]\nactor_lr = inf\n", "cfg.toml:2:", "train.actor_lr",
     "must be finite (got inf)"},
    {"NanTargetEntropy", "[train]\ntarget_entropy = nan\n", "cfg.toml:2:", "train.target_entropy",
     "must be finite (got nan)"},
    {"MinusInfTargetEntropy", "[train]\ntarget_entropy = -inf\n",
     "cfg.toml:2:", "train.target_entropy", "must be finite (got -inf)"},
    {"InfNoiseStart", "[train]\nnoise_start = inf\n", "cfg.toml:2:", "train.noise_start",
     "must be finite (got inf)"},
    {"NanGaeLambda", "[train]\ngae_lambda = nan\n", "cfg.toml:2:", "train.gae_lambda",
     "must be finite"},
    {"NanUpdatesPerStep", "[train]\nupdates_per_step = nan\n",
     "cfg.toml:2:", "train.updates_per_step", "must be finite"},
    // Out of range.
    {"HiddenSizesEmpty", "[train]\nhidden_sizes = []\n", "cfg.toml:2:", "train.hidden_sizes",
     "must list at least one layer width"},
    {"HiddenWidthZero", "[train]\nhidden_sizes = [256, 0]\n",
     "cfg.toml:2:22:", "train.hidden_sizes[1]", "must be in [1, 4096] (got 0)"},
    {"HiddenWidthTooLarge", "[train]\nhidden_sizes = [4097]\n",
     "cfg.toml:2:", "train.hidden_sizes[0]", "must be in [1, 4096] (got 4097)"},
    {"EpisodesZero", "[train]\nepisodes = 0\n", "cfg.toml:2:", "train.episodes",
     "must be in [1, 1000000000] (got 0)"},
    {"TotalStepsNegative", "[train]\ntotal_steps = -1\n", "cfg.toml:2:", "train.total_steps",
     "must be in [0, 1000000000000000] (got -1)"},
    {"NumEnvsZero", "[train]\nnum_envs = 0\n", "cfg.toml:2:", "train.num_envs",
     "must be in [1, 4096] (got 0)"},
    {"NumEnvsTooMany", "[train]\nnum_envs = 4097\n", "cfg.toml:2:", "train.num_envs",
     "must be in [1, 4096] (got 4097)"},
    {"ThreadsZero", "[train]\nthreads = 0\n", "cfg.toml:2:", "train.threads",
     "must be 1 or 2 (got 0)"},
    {"ThreadsThree", "[train]\nthreads = 3\n", "cfg.toml:2:", "train.threads",
     "must be 1 or 2 (got 3)"},
    {"GammaZero", "[train]\ngamma = 0.0\n", "cfg.toml:2:", "train.gamma",
     "must be in (0, 1) (got 0)"},
    {"GammaOne", "[train]\ngamma = 1\n", "cfg.toml:2:", "train.gamma", "must be in (0, 1) (got 1)"},
    {"GammaNegative", "[train]\ngamma = -0.5\n", "cfg.toml:2:", "train.gamma",
     "must be in (0, 1) (got -0.5)"},
    {"UnknownCriticView", "[train]\ncritic_view = \"shared\"\n", "cfg.toml:2:", "train.critic_view",
     "(allowed: \"joint\", \"agent-centred\")"},
    {"UnknownDecomposition", "[train]\nreward_decomposition = \"team\"\n",
     "cfg.toml:2:", "train.reward_decomposition", "per-agent"},
    {"UnknownGuidance", "[train]\nguidance_observation = \"on\"\n",
     "cfg.toml:2:", "train.guidance_observation",
     "(allowed: \"scenario\", \"off\", \"counter-clockwise\", \"clockwise\", \"reversing\", "
     "\"reversing-avoiding\")"},
    {"UnknownArenaObservation", "[train]\narena_observation = \"yes\"\n",
     "cfg.toml:2:", "train.arena_observation", "\"scenario\", \"off\", \"on\""},
    {"TerminationPenaltyNegative", "[train]\ntermination_penalty = -2\n",
     "cfg.toml:2:", "train.termination_penalty", "must be in [0, 1000000] (got -2)"},
    {"BandBonusNegative", "[train]\nband_bonus = -1\n", "cfg.toml:2:", "train.band_bonus",
     "must be in [0, 1000] (got -1)"},
    {"SeparationPenaltyNegative", "[train]\nseparation_penalty = -0.5\n",
     "cfg.toml:2:", "train.separation_penalty", "must be in [0, 1000] (got -0.5)"},
    {"SeparationDistanceZero", "[train]\nseparation_distance_m = 0.0\n",
     "cfg.toml:2:", "train.separation_distance_m", "must be in (0, 1000] (got 0)"},
    {"StandoffPenaltyNegative", "[train]\nstandoff_penalty_per_m = -1.0\n",
     "cfg.toml:2:", "train.standoff_penalty_per_m", "must be in [0, 1000] (got -1)"},
    {"CollisionMultiplierBelowOne", "[train]\ncollision_penalty_multiplier = 0.5\n",
     "cfg.toml:2:", "train.collision_penalty_multiplier", "must be in [1, 1000] (got 0.5)"},
    {"RewardScaleZero", "[train]\nreward_scale = 0\n", "cfg.toml:2:", "train.reward_scale",
     "must be in (0, 1000] (got 0)"},
    {"GradClipNegative", "[train]\ngrad_clip_norm = -1.0\n", "cfg.toml:2:", "train.grad_clip_norm",
     "must be in [0, 1000000] (got -1)"},
    {"CheckpointEveryZero", "[train]\ncheckpoint_every = 0\n",
     "cfg.toml:2:", "train.checkpoint_every", "must be in [1, 1000000000] (got 0)"},
    {"TauZero", "[train]\ntau = 0.0\n", "cfg.toml:2:", "train.tau", "must be in (0, 1] (got 0)"},
    {"TauAboveOne", "[train]\ntau = 1.5\n", "cfg.toml:2:", "train.tau",
     "must be in (0, 1] (got 1.5)"},
    {"ActorLrZero", "[train]\nactor_lr = 0.0\n", "cfg.toml:2:", "train.actor_lr",
     "must be in (0, 1] (got 0)"},
    {"CriticLrNegative", "[train]\ncritic_lr = -3e-4\n", "cfg.toml:2:", "train.critic_lr",
     "must be in (0, 1] (got -0.0003)"},
    {"BatchSizeZero", "[train]\nbatch_size = 0\n", "cfg.toml:2:", "train.batch_size",
     "must be in [1, 100000000] (got 0)"},
    {"BufferSmallerThanBatch", "[train]\nbatch_size = 256\nbuffer_size = 255\n",
     "cfg.toml:3:", "train.buffer_size", "must be >= train.batch_size (got 255 < 256)"},
    {"WarmupNegative", "[train]\nwarmup_steps = -1\n", "cfg.toml:2:", "train.warmup_steps",
     "must be in [0, 1000000000] (got -1)"},
    {"UpdatesPerStepZero", "[train]\nupdates_per_step = 0\n",
     "cfg.toml:2:", "train.updates_per_step", "must be in (0, 64] (got 0)"},
    {"UpdatesPerStepAbove64", "[train]\nupdates_per_step = 64.5\n",
     "cfg.toml:2:", "train.updates_per_step", "must be in (0, 64] (got 64.5)"},
    {"AlphaZero", "[train]\nalpha = 0\n", "cfg.toml:2:", "train.alpha",
     "must be in (0, 100] (got 0)"},
    {"AlphaLrNegative", "[train]\nalpha_lr = -1\n", "cfg.toml:2:", "train.alpha_lr",
     "must be in (0, 1] (got -1)"},
    {"NoiseEndNegative", "[train]\nnoise_end = -0.1\n", "cfg.toml:2:", "train.noise_end",
     "must be in [0, 100] (got -0.1)"},
    {"NoiseEndAboveStart", "[train]\nnoise_start = 0.1\nnoise_end = 0.2\n",
     "cfg.toml:3:", "train.noise_end", "must be <= train.noise_start (got 0.2 > 0.1)"},
    {"NoiseDecayZero", "[train]\nnoise_decay_steps = 0\n", "cfg.toml:2:", "train.noise_decay_steps",
     "must be in [1, 1000000000000000] (got 0)"},
    {"RolloutStepsZero", "[train]\nrollout_steps = 0\n", "cfg.toml:2:", "train.rollout_steps",
     "must be in [1, 1000000] (got 0)"},
    {"PpoEpochsZero", "[train]\nppo_epochs = 0\n", "cfg.toml:2:", "train.ppo_epochs",
     "must be in [1, 10000] (got 0)"},
    {"MinibatchesZero", "[train]\nminibatches = 0\n", "cfg.toml:2:", "train.minibatches",
     "must be in [1, 100000000] (got 0)"},
    {"MinibatchesAboveSamples", "[train]\nrollout_steps = 4\nnum_envs = 2\nminibatches = 9\n",
     "cfg.toml:4:", "train.minibatches",
     "must be <= train.rollout_steps * train.num_envs = 8 (got 9)"},
    {"GaeLambdaNegative", "[train]\ngae_lambda = -0.01\n", "cfg.toml:2:", "train.gae_lambda",
     "must be in [0, 1] (got -0.01)"},
    {"GaeLambdaAboveOne", "[train]\ngae_lambda = 1.01\n", "cfg.toml:2:", "train.gae_lambda",
     "must be in [0, 1] (got 1.01)"},
    {"ClipRatioZero", "[train]\nclip_ratio = 0\n", "cfg.toml:2:", "train.clip_ratio",
     "must be in (0, 10] (got 0)"},
    {"ValueClipNegative", "[train]\nvalue_clip = -0.2\n", "cfg.toml:2:", "train.value_clip",
     "must be in [0, 1000] (got -0.2)"},
    {"EntropyCoefNegative", "[train]\nentropy_coef = -0.01\n", "cfg.toml:2:", "train.entropy_coef",
     "must be in [0, 100] (got -0.01)"},
    {"ValueCoefZero", "[train]\nvalue_coef = 0.0\n", "cfg.toml:2:", "train.value_coef",
     "must be in (0, 1000] (got 0)"},
    {"PpoLrZero", "[train]\nppo_lr = 0\n", "cfg.toml:2:", "train.ppo_lr",
     "must be in (0, 1] (got 0)"},
    // Evaluation during training.
    {"EvalEveryNegative", "[train]\neval_every = -1\n", "cfg.toml:2:", "train.eval_every",
     "must be in [0, 1000000000000000] (got -1)"},
    {"EvalEpisodesZero", "[train]\neval_every = 100\neval_episodes = 0\n",
     "cfg.toml:3:", "train.eval_episodes", "must be in [1, 1000000] (got 0)"},
    {"EvalSeedNegative", "[train]\neval_seed = -1\n", "cfg.toml:2:", "train.eval_seed",
     "must be in [0, 1000000000000000] (got -1)"},
    {"StopAtSuccessAboveOne", "[train]\neval_every = 100\nstop_at_success = 1.5\n",
     "cfg.toml:3:", "train.stop_at_success", "must be in [0, 1] (got 1.5)"},
    {"StopAtSuccessNegative", "[train]\neval_every = 100\nstop_at_success = -0.1\n",
     "cfg.toml:3:", "train.stop_at_success", "must be in [0, 1] (got -0.1)"},
    {"StopAtSuccessWithoutEvaluations", "[train]\nstop_at_success = 0.8\n",
     "cfg.toml:2:", "train.stop_at_success", "needs evaluations: set train.eval_every > 0"},
    {"FastForwardNegative", "[train]\nfast_forward_max_decisions = -1\n",
     "cfg.toml:2:", "train.fast_forward_max_decisions", "must be in [0, 1000000000] (got -1)"},
    {"FastForwardWithSeveralEnvs", "[train]\nnum_envs = 4\nfast_forward_max_decisions = 100\n",
     "cfg.toml:3:", "train.fast_forward_max_decisions",
     "needs train.num_envs = 1: the episodes of several env copies do not start together (got "
     "num_envs 4)"},
    // MATD3.
    {"PolicyDelayZero", "[train]\npolicy_delay = 0\n", "cfg.toml:2:", "train.policy_delay",
     "must be in [1, 1000000] (got 0)"},
    {"PolicyNoiseNegative", "[train]\npolicy_noise = -0.2\n", "cfg.toml:2:", "train.policy_noise",
     "must be in [0, 100] (got -0.2)"},
    {"NoiseClipNegative", "[train]\nnoise_clip = -0.5\n", "cfg.toml:2:", "train.noise_clip",
     "must be in [0, 100] (got -0.5)"},
    // The base's values take part in the checks.
    {"BatchAbovePaperBuffer", "base = \"paper\"\n[train]\nbatch_size = 2000000\n",
     "cfg.toml:3:", "train.buffer_size", "must be >= train.batch_size (got 1000000 < 2000000)"},
};

AUVTRACK_ERROR_CASE_TESTS(TrainConfigErrorTest, kErrorCases, ParseError);

TEST(TrainConfigErrors, MessageHasTheDocumentedForm) {
  EXPECT_EQ(ParseError("[train]\ngamma = 1.5\n"),
            "cfg.toml:2:9: train.gamma: must be in (0, 1) (got 1.5)");
  EXPECT_EQ(ParseError("[train]\ngama = 0.9\n"),
            "cfg.toml:2:1: unknown key 'train.gama' (did you mean 'train.gamma'?)");
  EXPECT_EQ(ParseError("[train]\nepisodes = 10.0\n"),
            "cfg.toml:2:12: train.episodes: expected an integer, got a floating-point number");
  EXPECT_EQ(ParseError("[train]\npreset = \"paper\"\n"),
            "cfg.toml:2:1: train.preset: is set by the loader, not by the file (choose the "
            "preset to start from with a top-level base = \"tuned\" | \"paper\")");
}

TEST(TrainConfigErrors, ValidateNamesTheKeyWithoutAPosition) {
  TrainConfig c;
  c.gamma = 1.0;
  EXPECT_EQ(ValidateError(c), "train.gamma: must be in (0, 1) (got 1)");

  c = TrainConfig{};
  c.hidden_sizes = {256, -3};
  EXPECT_EQ(ValidateError(c), "train.hidden_sizes[1]: must be in [1, 4096] (got -3)");

  c = TrainConfig{};
  c.ppo_lr = std::nan("");
  EXPECT_EQ(ValidateError(c), "train.ppo_lr: must be finite (got nan)");

  c = TrainConfig{};
  c.preset = "custom";
  EXPECT_EQ(ValidateError(c),
            "train.preset: unknown preset \"custom\" (allowed: \"tuned\", \"paper\")");

  c = TrainConfig{};
  c.algorithm = static_cast<Algorithm>(7);
  EXPECT_THAT(ValidateError(c), StartsWith("train.algorithm: "));

  c = TrainConfig{};
  c.num_envs = 2;
  c.rollout_steps = 3;
  c.minibatches = 7;
  EXPECT_EQ(ValidateError(c),
            "train.minibatches: must be <= train.rollout_steps * train.num_envs = 6 (got 7)");

  EXPECT_EQ(ValidateError(UnusualTrainConfig()), "");
}

// ---------------------------------------------------------------------------------------------
// Run files

// A scenario away from the presets, with awkward doubles.
Scenario UnusualScenario() {
  Scenario s = load_scenario("strong-currents");
  s.name = "odd \"run\" é";
  s.description = "line one\nline two";
  s.time.physics_dt_s = 0.1 + 0.2;
  s.current.vortices[1].drift_mps = {1e-5, -1.0 / 3.0};
  s.auv.starts_m.push_back({std::nextafter(5.0, 6.0), -10.0});
  s.reward.mode = RewardMode::kIndividual;
  return s;
}

TEST(TrainConfigRunFile, LearnerObservationSetsTheScenarioGuidance) {
  Scenario s;
  s.observation.guidance = GuidanceObservation::kClockwise;
  TrainConfig c;
  c.guidance_observation = GuidanceObservationChoice::kScenario;
  c.arena_observation = ArenaObservationChoice::kScenario;
  apply_learner_observation(c, s);
  EXPECT_EQ(s.observation.guidance, GuidanceObservation::kClockwise);
  c.guidance_observation = GuidanceObservationChoice::kCounterClockwise;
  apply_learner_observation(c, s);
  EXPECT_EQ(s.observation.guidance, GuidanceObservation::kCounterClockwise);
  c.guidance_observation = GuidanceObservationChoice::kOff;
  apply_learner_observation(c, s);
  EXPECT_EQ(s.observation.guidance, GuidanceObservation::kOff);
  c.guidance_observation = GuidanceObservationChoice::kReversing;
  apply_learner_observation(c, s);
  EXPECT_EQ(s.observation.guidance, GuidanceObservation::kReversing);
  c.guidance_observation = GuidanceObservationChoice::kReversingAvoiding;
  apply_learner_observation(c, s);
  EXPECT_EQ(s.observation.guidance, GuidanceObservation::kReversingAvoiding);
  c.guidance_observation = GuidanceObservationChoice::kClockwise;
  apply_learner_observation(c, s);
  EXPECT_EQ(s.observation.guidance, GuidanceObservation::kClockwise);
  EXPECT_FALSE(s.observation.arena_edge);
  c.arena_observation = ArenaObservationChoice::kOn;
  apply_learner_observation(c, s);
  EXPECT_TRUE(s.observation.arena_edge);
  c.arena_observation = ArenaObservationChoice::kScenario;
  apply_learner_observation(c, s);
  EXPECT_TRUE(s.observation.arena_edge);
  c.arena_observation = ArenaObservationChoice::kOff;
  apply_learner_observation(c, s);
  EXPECT_FALSE(s.observation.arena_edge);
}

TEST(TrainConfigRunFile, RoundTripIsExact) {
  for (const std::uint64_t seed : {std::uint64_t{0}, std::uint64_t{12345}, kMaxRunSeed}) {
    SCOPED_TRACE(seed);
    const RunConfig original{UnusualScenario(), UnusualTrainConfig(), seed};
    const std::string text = run_config_to_toml(original);
    const RunConfig copy = parse_run_config(text, "run.toml");
    EXPECT_EQ(copy.seed, seed);
    ExpectSameTrain(original.train, copy.train);
    EXPECT_EQ(scenario_to_toml(original.scenario), scenario_to_toml(copy.scenario));
    ExpectSame(original.scenario.time.physics_dt_s, copy.scenario.time.physics_dt_s, "dt");
    ExpectSame(original.scenario.current.vortices[1].drift_mps.y,
               copy.scenario.current.vortices[1].drift_mps.y, "drift");
    EXPECT_EQ(copy.scenario.num_auvs(), 4);
    EXPECT_EQ(run_config_to_toml(copy), text);
  }
}

TEST(TrainConfigRunFile, PresetsRoundTrip) {
  for (const TrainPresetInfo& preset : train_config_presets()) {
    const RunConfig original{load_scenario("paper"), load_train_config(preset.name), 7};
    const RunConfig copy = parse_run_config(run_config_to_toml(original), "run.toml");
    ExpectSameTrain(original.train, copy.train);
    EXPECT_EQ(copy.train.preset, preset.name);
  }
}

TEST(TrainConfigRunFile, WritesSeedScenarioAndTrain) {
  const std::string text =
      run_config_to_toml({load_scenario("paper"), load_train_config("paper"), 42});
  EXPECT_THAT(text, StartsWith("seed = 42\n\n[scenario]\n"));
  EXPECT_THAT(text, HasSubstr("\n[scenario.time]\nmax_decisions = 2000\n"));
  EXPECT_THAT(text, HasSubstr("\n[[scenario.current.vortex]]\n"));
  EXPECT_THAT(text, HasSubstr("\n[[scenario.obstacle]]\n"));
  EXPECT_THAT(text, HasSubstr("\n[train]\n"));
  EXPECT_THAT(text, HasSubstr("\npreset = \"paper\"\n"));
}

TEST(TrainConfigRunFile, SeedsNeedSixtyThreeBits) {
  EXPECT_NO_THROW(validate_run_seed(0));
  EXPECT_NO_THROW(validate_run_seed(kMaxRunSeed));
  EXPECT_EQ(kMaxRunSeed, (std::uint64_t{1} << 63) - 1);
  try {
    run_config_to_toml({load_scenario("paper"), TrainConfig{}, kMaxRunSeed + 1});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              "seed: must be < 2^63 = 9223372036854775808 to be written as a TOML integer (got "
              "9223372036854775808)");
  }
}

TEST(TrainConfigRunFile, TrainKeysAreReadOnTopOfTheNamedPreset) {
  const RunConfig run = parse_run_config(R"(seed = 3
[scenario.auv]
starts_m = [[16.0, 16.0]]
[train]
preset = "paper"
gamma = 0.9
)",
                                         "run.toml");
  TrainConfig expected = load_train_config("paper");
  expected.gamma = 0.9;
  ExpectSameTrain(expected, run.train);
  EXPECT_EQ(run.seed, 3u);
  EXPECT_EQ(run.scenario.num_auvs(), 1);

  const RunConfig tuned =
      parse_run_config("seed = 3\n[scenario.auv]\nstarts_m = [[1.0, 1.0]]\n[train]\n", "run.toml");
  ExpectSameTrain(TrainConfig{}, tuned.train);
}

constexpr ErrorCase kRunErrorCases[] = {
    {"MissingSeed", "[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\n", "run.toml:1:1:", "seed",
     "required key is missing"},
    {"MissingScenario", "seed = 1\n[train]\n", "run.toml:1:1:", "scenario",
     "required table is missing"},
    {"MissingTrain", "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n",
     "run.toml:1:1:", "train", "required table is missing"},
    {"NegativeSeed", "seed = -1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\n",
     "run.toml:1:8:", "seed", "must be >= 0 (got -1)"},
    {"FloatSeed", "seed = 1.0\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\n",
     "run.toml:1:", "seed", "expected an integer, got a floating-point number"},
    {"SeedBeyond64Bits",
     "seed = 9223372036854775808\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\n",
     "run.toml:1:", "", "TOML syntax error"},
    {"ScenarioNotATable", "seed = 1\nscenario = 2\n[train]\n", "run.toml:2:", "scenario",
     "expected a table, got an integer"},
    {"UnknownRootKey", "seed = 1\nsede = 2\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\n",
     "run.toml:2:1:", "unknown key 'sede'", "did you mean 'seed'?"},
    {"ScenarioValueOutOfRange",
     "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\nspeed_mps = -1\n[train]\n",
     "run.toml:4:13:", "scenario.auv.speed_mps", "must be in (0, 100] (got -1)"},
    {"ScenarioUnknownKey",
     "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\nsped_mps = 1\n[train]\n",
     "run.toml:4:1:", "unknown key 'scenario.auv.sped_mps'",
     "did you mean 'scenario.auv.speed_mps'?"},
    {"ScenarioRequiredKey", "seed = 1\n[scenario.auv]\nspeed_mps = 0.1\n[train]\n",
     "run.toml:2:", "scenario.auv.starts_m", "required key is missing"},
    {"ScenarioGeometry", "seed = 1\n[scenario.auv]\nstarts_m = [[30.0, 0.0]]\n[train]\n",
     "run.toml:3:", "scenario.auv.starts_m[0]", "is outside the arena"},
    {"TrainValueOutOfRange",
     "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\ntau = 2\n",
     "run.toml:5:7:", "train.tau", "must be in (0, 1] (got 2)"},
    {"TrainUnknownKey",
     "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\nbach_size = 2\n",
     "run.toml:5:1:", "unknown key 'train.bach_size'", "did you mean 'train.batch_size'?"},
    {"TrainUnknownPreset",
     "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n[train]\npreset = \"best\"\n",
     "run.toml:5:", "train.preset", "unknown value \"best\" (allowed: \"tuned\", \"paper\")"},
};

class TrainConfigRunErrorTest : public testing::TestWithParam<ErrorCase> {};

TEST_P(TrainConfigRunErrorTest, NamesFileLineAndKey) {
  const ErrorCase& c = GetParam();
  EXPECT_THAT(RunParseError(c.toml),
              AllOf(StartsWith(c.where), HasSubstr(c.key), HasSubstr(c.message)));
}

INSTANTIATE_TEST_SUITE_P(TrainConfig, TrainConfigRunErrorTest, testing::ValuesIn(kRunErrorCases),
                         [](const testing::TestParamInfo<ErrorCase>& info) {
                           return std::string(info.param.name);
                         });

// ---------------------------------------------------------------------------------------------
// Files

class TrainConfigFile : public testing::Test {
 protected:
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A fresh directory for this test.
  const std::filesystem::path& Dir() {
    if (dir_.empty()) {
      dir_ = std::filesystem::path(testing::TempDir()) /
             (std::string("auvtrack_train_") +
              testing::UnitTest::GetInstance()->current_test_info()->name());
      std::filesystem::remove_all(dir_);
      std::filesystem::create_directories(dir_);
    }
    return dir_;
  }

  std::string Write(const std::string& name, std::string_view text) {
    const std::filesystem::path path = Dir() / name;
    std::ofstream(path) << text;
    return path.string();
  }

  std::filesystem::path dir_;
};

TEST_F(TrainConfigFile, LoadsAFile) {
  const std::string path = Write("train.toml", R"(base = "paper"
[train]
episodes = 50
algorithm = "maddpg"
)");
  const TrainConfig c = load_train_config(path);
  EXPECT_EQ(c.preset, "paper");
  EXPECT_EQ(c.episodes, 50);
  EXPECT_EQ(c.algorithm, Algorithm::kMaddpg);
  ExpectSameTrain(c, load_train_config(Write("copy.toml", train_config_to_toml(c))));
}

TEST_F(TrainConfigFile, ErrorsNameThePath) {
  const std::string path = Write("train.toml", "[train]\n\nepisodes = 0\n");
  try {
    load_train_config(path);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              path + ":3:12: train.episodes: must be in [1, 1000000000] (got 0)");
  }
}

TEST_F(TrainConfigFile, LoadsARunFileOrItsDirectory) {
  const RunConfig original{UnusualScenario(), UnusualTrainConfig(), 99};
  const std::string path = Write(std::string(kRunConfigFileName), run_config_to_toml(original));
  for (const std::string& name : {path, Dir().string()}) {
    SCOPED_TRACE(name);
    const RunConfig copy = load_run_config(name);
    EXPECT_EQ(copy.seed, 99u);
    ExpectSameTrain(original.train, copy.train);
    EXPECT_EQ(scenario_to_toml(original.scenario), scenario_to_toml(copy.scenario));
  }
}

TEST_F(TrainConfigFile, RunFileErrorsNameThePath) {
  const std::string path = Write(std::string(kRunConfigFileName),
                                 "seed = 1\n[scenario.auv]\nstarts_m = [[16.0, 16.0]]\n"
                                 "[train]\nthreads = 4\n");
  try {
    load_run_config(Dir().string());
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()), path + ":5:11: train.threads: must be 1 or 2 (got 4)");
  }
}

TEST_F(TrainConfigFile, MissingRunFile) {
  try {
    load_run_config(Dir().string());
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()), "cannot read run config file '" +
                                             (Dir() / "config.toml").string() +
                                             "': No such file or directory");
  }
}

TEST(TrainConfigLoad, MissingFile) {
  EXPECT_EQ(LoadError("/nonexistent/dir/train.toml"),
            "cannot read train config file '/nonexistent/dir/train.toml': No such file or "
            "directory");
  EXPECT_THAT(LoadError("missing.toml"),
              StartsWith("cannot read train config file 'missing.toml': "));
  EXPECT_THAT(LoadError("./tuned"), StartsWith("cannot read train config file './tuned': "));
}

TEST(TrainConfigLoad, DirectoryIsNotAFile) {
  EXPECT_THAT(LoadError(testing::TempDir()), StartsWith("cannot read train config file"));
}

TEST(TrainConfigLoad, UnknownNameListsThePresets) {
  EXPECT_EQ(LoadError("papr"),
            "unknown train config 'papr': neither a preset (\"tuned\", \"paper\") nor an existing "
            "file (did you mean 'paper'?)");
  EXPECT_THAT(LoadError("best"),
              AllOf(HasSubstr("unknown train config 'best'"), Not(HasSubstr("did you mean"))));
}

// The train command's flags come from the keys' field rows: name, range and help.
TEST(TrainFlagsTest, EveryFlagIsItsKeysRowSpelledAsAFlag) {
  std::vector<std::string> keys;
  for (const TrainFlag& f : train_flags()) keys.push_back(f.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"episodes", "total_steps", "eval_every",
                                            "eval_episodes", "eval_seed", "stop_at_success"}));
  const std::vector<config_detail::KeyInfo> info = config_detail::train_keys(TrainConfig{});
  for (const TrainFlag& f : train_flags()) {
    SCOPED_TRACE(f.key);
    std::string flag = "--" + f.key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    EXPECT_EQ(f.flag, flag);
    const auto row = std::find_if(info.begin(), info.end(),
                                  [&](const config_detail::KeyInfo& k) { return k.key == f.key; });
    ASSERT_NE(row, info.end());
    EXPECT_THAT(f.help, HasSubstr(row->range));
    EXPECT_THAT(f.help, HasSubstr("train." + f.key));
    EXPECT_EQ(f.integer, row->integer);
    EXPECT_EQ(f.min, row->bounds.min);
    EXPECT_EQ(f.max, row->bounds.max);
  }
}

TEST(TrainFlagsTest, OverridesAreReadAndCheckedAsTheKeysAre) {
  const TrainConfig base;
  const TrainConfig c = apply_train_overrides(
      base, {{"total_steps", "1234"}, {"eval_every", "100"}, {"stop_at_success", "0.5"}});
  EXPECT_EQ(c.total_steps, 1234);
  EXPECT_EQ(c.eval_every, 100);
  EXPECT_EQ(c.stop_at_success, 0.5);
  EXPECT_EQ(c.episodes, base.episodes);
  const auto error = [&](const TrainOverrides& o) {
    try {
      apply_train_overrides(base, o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(error({{"stop_at_success", "2"}}),
              HasSubstr("train.stop_at_success: must be in [0, 1] (got 2)"));
  EXPECT_THAT(error({{"stop_at_success", "0.5"}}), HasSubstr("train.stop_at_success: needs"));
  EXPECT_THAT(error({{"episodes", "0"}}), HasSubstr("train.episodes: must be in [1,"));
  EXPECT_THAT(error({{"stop_at_success", "half"}}),
              HasSubstr("--stop-at-success: must be a number (got 'half')"));
  EXPECT_THAT(error({{"episodes", "2.5"}}), HasSubstr("--episodes: must be an integer"));
  EXPECT_THAT(error({{"gamma", "0.5"}}), HasSubstr("train.gamma: not a flag's key"));
}

}  // namespace
}  // namespace auvtrack
