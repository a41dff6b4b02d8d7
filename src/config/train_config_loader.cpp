#include "config/train_config_loader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <span>
#include <system_error>

#include "config/toml_reader.h"

namespace auvtrack {

namespace {

using config_detail::Checker;
using config_detail::EnumName;
using config_detail::name_of;
using config_detail::parse_toml;
using config_detail::quoted_list;
using config_detail::SourceMap;
using config_detail::TableReader;

constexpr std::array<EnumName<Algorithm>, std::size(kAlgorithmNames)> kAlgorithms = [] {
  std::array<EnumName<Algorithm>, std::size(kAlgorithmNames)> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = {kAlgorithmNames[i].name, kAlgorithmNames[i].value};
  }
  return out;
}();

constexpr std::array<EnumName<RewardDecomposition>, 2> kDecompositions{{
    {"scenario", RewardDecomposition::kScenario},
    {"per-agent", RewardDecomposition::kPerAgent},
}};

constexpr std::array<EnumName<ArenaObservationChoice>, 3> kArenaChoices{{
    {"scenario", ArenaObservationChoice::kScenario},
    {"off", ArenaObservationChoice::kOff},
    {"on", ArenaObservationChoice::kOn},
}};

constexpr std::array<EnumName<CriticView>, 2> kCriticViews{{
    {"joint", CriticView::kJoint},
    {"agent-centred", CriticView::kAgentCentred},
}};

constexpr std::array<EnumName<GuidanceObservationChoice>, 6> kGuidanceChoices{{
    {"scenario", GuidanceObservationChoice::kScenario},
    {"off", GuidanceObservationChoice::kOff},
    {"counter-clockwise", GuidanceObservationChoice::kCounterClockwise},
    {"clockwise", GuidanceObservationChoice::kClockwise},
    {"reversing", GuidanceObservationChoice::kReversing},
    {"reversing-avoiding", GuidanceObservationChoice::kReversingAvoiding},
}};

// ---------------------------------------------------------------------------------------------
// Presets (TOML text, read by the same code as user files)

// TrainConfig's defaults are the tuned configuration: nothing to override, so that the struct and
// the preset cannot disagree.
constexpr std::string_view kTuned =
    R"toml(# The project's tuned hyperparameters: TrainConfig's defaults (config/train_config.h).
[train]
)toml";

// Every key, so that this preset does not move when the tuned defaults do. This text doubles as
// the reference for the [train] schema.
constexpr std::string_view kPaper =
    R"toml(# Table I of the paper as printed; what the paper does not give takes SAC's usual values
# (NOTES §7: 2 x 256 hidden units, automatically tuned α).
[train]
algorithm = "masac"             # "masac" | "maddpg" | "mappo"
hidden_sizes = [256, 256]       # hidden layer widths of actors and critics, each in [1, 4096]
shared_actor = false            # one actor per AUV (NOTES §7), not one shared by all
actor_agent_index = true        # with shared_actor: it also reads a one-hot agent index (per-agent actors never do)
critic_view = "joint"           # "joint" (agents in fixed order) | "agent-centred" (one critic shared by the agents, input ordered from each)
episodes = 500                  # N, Table I: stop after this many finished episodes, >= 1
total_steps = 0                 # also stop after this many env decisions (0 = no limit), >= 0
num_envs = 1                    # vectorized env copies, in [1, 4096]
threads = 2                     # learner threads, 1 or 2 (results do not depend on it)
gamma = 0.99                    # β, Table I: discount factor, in (0, 1)
reward_scale = 1.0              # rewards are multiplied by this before learning, > 0
collision_penalty_multiplier = 1.0 # R3 counts this many times in the learning reward, >= 1
standoff_penalty_per_m = 0.0    # learning reward −= k·|d_i − r0| per AUV [1/m], >= 0 (0 = off)
separation_penalty = 0.0        # learning reward −= k·(1 − d/D) when the nearest AUV is closer than D, >= 0
separation_distance_m = 0.5     # D [m], > 0
band_bonus = 0.0                # learning reward += b per AUV while d_i is in the success band, >= 0
termination_penalty = 0.0       # learning reward -= P per AUV when the episode ends by termination, >= 0
reward_decomposition = "scenario"  # "scenario" (Eq. 15 team reward) | "per-agent" (shares)
guidance_observation = "scenario"  # observation.guidance for this run: "scenario" (keep) | "off" | "counter-clockwise" | "clockwise" | "reversing" | "reversing-avoiding"
arena_observation = "scenario"  # observation.arena_edge for this run: "scenario" (keep) | "off" | "on"
bootstrap_on_arena_exit = false # SAC's usual: the end of an episode is terminal
grad_clip_norm = 0.0            # max global gradient norm per network (0 = off), >= 0
checkpoint_every = 10           # episodes between checkpoints, >= 1

# Off-policy (MASAC, MADDPG).
tau = 0.005                     # τ, Table I: Polyak rate of the target networks, in (0, 1]
actor_lr = 3e-4                 # L, Table I, > 0
critic_lr = 3e-4                # L, Table I, > 0
buffer_size = 1000000           # S1, Table I, >= batch_size
batch_size = 256                # S2, Table I, >= 1
warmup_steps = 5000             # env decisions with uniform random actions first, >= 0
updates_per_step = 1.0          # gradient updates per env decision, in (0, 64]

# MASAC entropy.
auto_alpha = true               # tune α toward the target entropy
alpha = 0.2                     # initial (auto) or fixed α, > 0
alpha_lr = 3e-4                 # > 0
target_entropy = -1.0           # per agent: -|A_i| = -1 for the yaw rate

# MADDPG exploration: Gaussian noise σ decays linearly from start to end over decay steps.
noise_start = 0.3               # >= noise_end
noise_end = 0.05                # >= 0
noise_decay_steps = 100000      # >= 1

# MAPPO.
rollout_steps = 2048            # decisions per env copy between updates, >= 1
ppo_epochs = 10                 # >= 1
minibatches = 8                 # in [1, rollout_steps * num_envs]
gae_lambda = 0.95               # in [0, 1]
clip_ratio = 0.2                # > 0
value_clip = 0.2                # 0 = no value clipping, >= 0
entropy_coef = 0.0              # >= 0
value_coef = 0.5                # > 0
ppo_lr = 3e-4                   # > 0
)toml";

struct TrainPresetSource {
  std::string_view name;
  std::string_view description;
  std::string_view toml;  // may name an earlier preset as its `base`
};

// Default first; a preset's base comes before it.
constexpr std::array kPresets{
    TrainPresetSource{"tuned", "the project's tuned hyperparameters (TrainConfig's defaults)",
                      kTuned},
    TrainPresetSource{"paper",
                      "Table I as printed (γ 0.99, τ 0.005, lr 3e-4, buffer 1e6, batch 256, 500 "
                      "episodes); SAC's usual values for the rest, one actor per AUV",
                      kPaper},
};

constexpr std::array<std::string_view, kPresets.size()> kPresetNames = [] {
  std::array<std::string_view, kPresets.size()> names{};
  for (std::size_t i = 0; i < kPresets.size(); ++i) names[i] = kPresets[i].name;
  return names;
}();

std::string preset_source_name(std::string_view name) {
  return fmt::format("train preset '{}'", name);
}

// ---------------------------------------------------------------------------------------------
// Reading

// The [train] schema, in one place (train_config_to_table below writes the same keys).
void read_train_fields(TableReader& t, TrainConfig& c) {
  t.read("algorithm", c.algorithm, kAlgorithms);
  t.read("hidden_sizes", c.hidden_sizes);
  t.read("shared_actor", c.shared_actor);
  t.read("actor_agent_index", c.actor_agent_index);
  t.read("critic_view", c.critic_view, kCriticViews);
  t.read("episodes", c.episodes);
  t.read("total_steps", c.total_steps);
  t.read("num_envs", c.num_envs);
  t.read("threads", c.threads);
  t.read("gamma", c.gamma);
  t.read("reward_scale", c.reward_scale);
  t.read("collision_penalty_multiplier", c.collision_penalty_multiplier);
  t.read("standoff_penalty_per_m", c.standoff_penalty_per_m);
  t.read("separation_penalty", c.separation_penalty);
  t.read("separation_distance_m", c.separation_distance_m);
  t.read("band_bonus", c.band_bonus);
  t.read("termination_penalty", c.termination_penalty);
  t.read("reward_decomposition", c.reward_decomposition, kDecompositions);
  t.read("guidance_observation", c.guidance_observation, kGuidanceChoices);
  t.read("arena_observation", c.arena_observation, kArenaChoices);
  t.read("bootstrap_on_arena_exit", c.bootstrap_on_arena_exit);
  t.read("grad_clip_norm", c.grad_clip_norm);
  t.read("checkpoint_every", c.checkpoint_every);

  t.read("tau", c.tau);
  t.read("actor_lr", c.actor_lr);
  t.read("critic_lr", c.critic_lr);
  t.read("buffer_size", c.buffer_size);
  t.read("batch_size", c.batch_size);
  t.read("warmup_steps", c.warmup_steps);
  t.read("updates_per_step", c.updates_per_step);

  t.read("auto_alpha", c.auto_alpha);
  t.read("alpha", c.alpha);
  t.read("alpha_lr", c.alpha_lr);
  t.read("target_entropy", c.target_entropy);

  t.read("noise_start", c.noise_start);
  t.read("noise_end", c.noise_end);
  t.read("noise_decay_steps", c.noise_decay_steps);

  t.read("rollout_steps", c.rollout_steps);
  t.read("ppo_epochs", c.ppo_epochs);
  t.read("minibatches", c.minibatches);
  t.read("gae_lambda", c.gae_lambda);
  t.read("clip_ratio", c.clip_ratio);
  t.read("value_clip", c.value_clip);
  t.read("entropy_coef", c.entropy_coef);
  t.read("value_coef", c.value_coef);
  t.read("ppo_lr", c.ppo_lr);
}

// `preset` is the loader's, not the user's: a train file chooses it with the top-level `base`.
void reject_preset_key(const TableReader& t) {
  if (t.contains("preset")) {
    std::string choices;
    for (const std::string_view name : kPresetNames) {
      choices += fmt::format("{}\"{}\"", choices.empty() ? "" : " | ", name);
    }
    t.fail_at_key("preset", fmt::format("is set by the loader, not by the file (choose the preset "
                                        "to start from with a top-level base = {})",
                                        choices));
  }
}

// ---------------------------------------------------------------------------------------------
// Validation

void check_train(const TrainConfig& c, const Checker& check) {
  if (std::find(kPresetNames.begin(), kPresetNames.end(), c.preset) == kPresetNames.end()) {
    check.fail("train.preset", fmt::format("unknown preset \"{}\" (allowed: {})", c.preset,
                                           quoted_list(kPresetNames)));
  }
  if (name_of(kAlgorithms, c.algorithm) == "invalid") {
    check.fail("train.algorithm", fmt::format("invalid value {}", static_cast<int>(c.algorithm)));
  }
  if (c.hidden_sizes.empty())
    check.fail("train.hidden_sizes", "must list at least one layer width");
  for (std::size_t i = 0; i < c.hidden_sizes.size(); ++i) {
    check.in_range(fmt::format("train.hidden_sizes[{}]", i), c.hidden_sizes[i], 1, 4096);
  }
  check.at_least("train.episodes", c.episodes, 1);
  check.at_least("train.total_steps", c.total_steps, 0);
  check.in_range("train.num_envs", c.num_envs, 1, 4096);
  if (c.threads != 1 && c.threads != 2) {
    check.fail("train.threads", fmt::format("must be 1 or 2 (got {})", c.threads));
  }
  check.finite("train.gamma", c.gamma);
  if (!(c.gamma > 0.0 && c.gamma < 1.0)) {
    check.fail("train.gamma", fmt::format("must be in (0, 1) (got {})", c.gamma));
  }
  check.positive("train.reward_scale", c.reward_scale);
  check.finite("train.collision_penalty_multiplier", c.collision_penalty_multiplier);
  if (c.collision_penalty_multiplier < 1.0) {
    check.fail("train.collision_penalty_multiplier",
               fmt::format("must be >= 1 (got {})", c.collision_penalty_multiplier));
  }
  check.non_negative("train.standoff_penalty_per_m", c.standoff_penalty_per_m);
  check.non_negative("train.separation_penalty", c.separation_penalty);
  check.positive("train.separation_distance_m", c.separation_distance_m);
  check.non_negative("train.band_bonus", c.band_bonus);
  check.non_negative("train.termination_penalty", c.termination_penalty);
  check.non_negative("train.grad_clip_norm", c.grad_clip_norm);
  check.at_least("train.checkpoint_every", c.checkpoint_every, 1);

  check.finite("train.tau", c.tau);
  if (!(c.tau > 0.0 && c.tau <= 1.0)) {
    check.fail("train.tau", fmt::format("must be in (0, 1] (got {})", c.tau));
  }
  check.positive("train.actor_lr", c.actor_lr);
  check.positive("train.critic_lr", c.critic_lr);
  check.at_least("train.batch_size", c.batch_size, 1);
  if (c.buffer_size < c.batch_size) {
    check.fail("train.buffer_size", fmt::format("must be >= train.batch_size (got {} < {})",
                                                c.buffer_size, c.batch_size));
  }
  check.at_least("train.warmup_steps", c.warmup_steps, 0);
  check.positive("train.updates_per_step", c.updates_per_step);
  if (c.updates_per_step > 64.0) {
    check.fail("train.updates_per_step", fmt::format("must be <= 64 (got {})", c.updates_per_step));
  }

  check.positive("train.alpha", c.alpha);
  check.positive("train.alpha_lr", c.alpha_lr);
  check.finite("train.target_entropy", c.target_entropy);

  check.non_negative("train.noise_end", c.noise_end);
  check.not_above("train.noise_end", c.noise_end, "train.noise_start", c.noise_start);
  check.at_least("train.noise_decay_steps", c.noise_decay_steps, 1);

  check.at_least("train.rollout_steps", c.rollout_steps, 1);
  check.at_least("train.ppo_epochs", c.ppo_epochs, 1);
  check.at_least("train.minibatches", c.minibatches, 1);
  const std::int64_t samples = std::int64_t{c.rollout_steps} * c.num_envs;
  if (c.minibatches > samples) {
    check.fail("train.minibatches",
               fmt::format("must be <= train.rollout_steps * train.num_envs = {} (got {})", samples,
                           c.minibatches));
  }
  check.finite("train.gae_lambda", c.gae_lambda);
  if (!(c.gae_lambda >= 0.0 && c.gae_lambda <= 1.0)) {
    check.fail("train.gae_lambda", fmt::format("must be in [0, 1] (got {})", c.gae_lambda));
  }
  check.positive("train.clip_ratio", c.clip_ratio);
  check.non_negative("train.value_clip", c.value_clip);
  check.non_negative("train.entropy_coef", c.entropy_coef);
  check.positive("train.value_coef", c.value_coef);
  check.positive("train.ppo_lr", c.ppo_lr);
}

// ---------------------------------------------------------------------------------------------
// Train files and presets

// A train file: top-level `base` (one of `bases`; absent = `default_base`) and [train].
TrainConfig read_train_document(const toml::table& root, std::string_view source_name,
                                const TrainConfig& default_base,
                                std::span<const TrainConfig> bases) {
  SourceMap sources(source_name);
  TableReader reader(root, "", root.source().begin, sources);
  std::vector<std::string_view> base_names;
  for (const TrainConfig& base : bases) base_names.push_back(base.preset);
  std::string base_name;
  reader.read_one_of("base", base_name, base_names);
  TrainConfig config = default_base;
  if (!base_name.empty()) {
    config = *std::find_if(bases.begin(), bases.end(),
                           [&](const TrainConfig& base) { return base.preset == base_name; });
  }
  reader.table("train", [&](TableReader& t) {
    reject_preset_key(t);
    read_train_fields(t, config);
  });
  // The likeliest slip: [train] keys written at the top level.
  const toml::table known_keys = train_config_to_table(TrainConfig{});
  for (auto&& [key, node] : root) {
    if (key.str() == "base" || key.str() == "train") continue;
    if (key.str() == "preset") reader.fail_unknown_key(key.str(), "base");
    if (known_keys.contains(key.str())) {
      reader.fail_unknown_key(key.str(), fmt::format("train.{}", key.str()));
    }
  }
  reader.reject_unknown_keys();
  check_train(config, Checker(&sources));
  return config;
}

// Built in order, each preset able to start from an earlier one.
const std::vector<TrainConfig>& preset_configs() {
  static const std::vector<TrainConfig> presets = [] {
    std::vector<TrainConfig> out;
    for (const TrainPresetSource& preset : kPresets) {
      const std::string source_name = preset_source_name(preset.name);
      TrainConfig start;
      start.preset = preset.name;
      TrainConfig config =
          read_train_document(parse_toml(preset.toml, source_name), source_name, start, out);
      config.preset = preset.name;
      out.push_back(std::move(config));
    }
    return out;
  }();
  return presets;
}

const TrainConfig& preset_config(std::string_view name) {
  const std::vector<TrainConfig>& presets = preset_configs();
  return *std::find_if(presets.begin(), presets.end(),
                       [&](const TrainConfig& preset) { return preset.preset == name; });
}

// ---------------------------------------------------------------------------------------------
// Run files

RunConfig read_run_document(const toml::table& root, std::string_view source_name) {
  SourceMap sources(source_name);
  TableReader reader(root, "", root.source().begin, sources);
  RunConfig run;
  reader.require("seed");
  std::int64_t seed = 0;
  reader.read("seed", seed);
  reader.require("scenario", "table");
  reader.table("scenario",
               [&](TableReader& t) { run.scenario = config_detail::read_scenario_table(t); });
  reader.require("train", "table");
  reader.table("train", [&](TableReader& t) {
    std::string preset(kDefaultTrainPresetName);
    t.read_one_of("preset", preset, kPresetNames);
    run.train = preset_config(preset);
    read_train_fields(t, run.train);
  });
  reader.reject_unknown_keys();

  const Checker check(&sources);
  check.at_least("seed", seed, 0);
  run.seed = static_cast<std::uint64_t>(seed);
  config_detail::check_scenario(run.scenario, Checker(&sources, "scenario."));
  check_train(run.train, check);
  return run;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API

const char* algorithm_name(Algorithm algorithm) {
  return name_of(kAlgorithms, algorithm).data();  // the table's names are literals
}

std::optional<Algorithm> algorithm_from_name(std::string_view name) {
  for (const AlgorithmName& entry : kAlgorithmNames) {
    if (entry.name == name) return entry.value;
  }
  return std::nullopt;
}

std::vector<std::string> learner_algorithm_names() {
  std::vector<std::string> names;
  for (const AlgorithmName& entry : kAlgorithmNames) names.emplace_back(entry.name);
  return names;
}

const char* critic_view_name(CriticView view) {
  return name_of(kCriticViews, view).data();  // the table's names are literals
}

TrainConfig parse_train_config(std::string_view toml_text, std::string_view source_name) {
  return read_train_document(parse_toml(toml_text, source_name), source_name,
                             preset_config(kDefaultTrainPresetName), preset_configs());
}

TrainConfig train_config_from_table(const toml::table& train_table, std::string_view source_name,
                                    TrainConfig base) {
  SourceMap sources(source_name);
  sources.add("train", train_table.source());
  TableReader reader(train_table, "train", train_table.source().begin, sources);
  reject_preset_key(reader);
  read_train_fields(reader, base);
  reader.reject_unknown_keys();
  check_train(base, Checker(&sources));
  return base;
}

TrainConfig load_train_config(const std::string& preset_name_or_path) {
  for (const TrainConfig& preset : preset_configs()) {
    if (preset.preset == preset_name_or_path) return preset;
  }
  if (!config_detail::looks_like_path(preset_name_or_path)) {
    throw config_detail::unknown_preset_error("train config", preset_name_or_path, kPresetNames);
  }
  return parse_train_config(config_detail::read_text_file(preset_name_or_path, "train config"),
                            preset_name_or_path);
}

void validate_train_config(const TrainConfig& config) { check_train(config, Checker(nullptr)); }

toml::table train_config_to_table(const TrainConfig& c) {
  toml::array hidden_sizes;
  for (const int width : c.hidden_sizes) hidden_sizes.push_back(width);
  return toml::table{
      {"preset", c.preset},
      {"algorithm", name_of(kAlgorithms, c.algorithm)},
      {"hidden_sizes", std::move(hidden_sizes)},
      {"shared_actor", c.shared_actor},
      {"actor_agent_index", c.actor_agent_index},
      {"critic_view", name_of(kCriticViews, c.critic_view)},
      {"episodes", c.episodes},
      {"total_steps", c.total_steps},
      {"num_envs", c.num_envs},
      {"threads", c.threads},
      {"gamma", c.gamma},
      {"reward_scale", c.reward_scale},
      {"collision_penalty_multiplier", c.collision_penalty_multiplier},
      {"standoff_penalty_per_m", c.standoff_penalty_per_m},
      {"separation_penalty", c.separation_penalty},
      {"separation_distance_m", c.separation_distance_m},
      {"band_bonus", c.band_bonus},
      {"termination_penalty", c.termination_penalty},
      {"reward_decomposition", name_of(kDecompositions, c.reward_decomposition)},
      {"guidance_observation", name_of(kGuidanceChoices, c.guidance_observation)},
      {"arena_observation", name_of(kArenaChoices, c.arena_observation)},
      {"bootstrap_on_arena_exit", c.bootstrap_on_arena_exit},
      {"grad_clip_norm", c.grad_clip_norm},
      {"checkpoint_every", c.checkpoint_every},
      {"tau", c.tau},
      {"actor_lr", c.actor_lr},
      {"critic_lr", c.critic_lr},
      {"buffer_size", c.buffer_size},
      {"batch_size", c.batch_size},
      {"warmup_steps", c.warmup_steps},
      {"updates_per_step", c.updates_per_step},
      {"auto_alpha", c.auto_alpha},
      {"alpha", c.alpha},
      {"alpha_lr", c.alpha_lr},
      {"target_entropy", c.target_entropy},
      {"noise_start", c.noise_start},
      {"noise_end", c.noise_end},
      {"noise_decay_steps", c.noise_decay_steps},
      {"rollout_steps", c.rollout_steps},
      {"ppo_epochs", c.ppo_epochs},
      {"minibatches", c.minibatches},
      {"gae_lambda", c.gae_lambda},
      {"clip_ratio", c.clip_ratio},
      {"value_clip", c.value_clip},
      {"entropy_coef", c.entropy_coef},
      {"value_coef", c.value_coef},
      {"ppo_lr", c.ppo_lr},
  };
}

std::string train_config_to_toml(const TrainConfig& config) {
  toml::table train = train_config_to_table(config);
  train.erase("preset");
  return config_detail::format_toml(toml::table{
      {"base", config.preset},
      {"train", std::move(train)},
  });
}

const std::vector<TrainPresetInfo>& train_config_presets() {
  static const std::vector<TrainPresetInfo> infos = [] {
    std::vector<TrainPresetInfo> out;
    for (const TrainPresetSource& preset : kPresets) {
      out.push_back({std::string(preset.name), std::string(preset.description)});
    }
    return out;
  }();
  return infos;
}

void validate_run_seed(std::uint64_t seed) {
  if (seed > kMaxRunSeed) {
    throw ConfigError(
        fmt::format("seed: must be < 2^63 = {} to be written as a TOML integer (got {})",
                    kMaxRunSeed + 1, seed));
  }
}

void apply_learner_observation(const TrainConfig& train, Scenario& scenario) {
  if (train.arena_observation != ArenaObservationChoice::kScenario) {
    scenario.observation.arena_edge = train.arena_observation == ArenaObservationChoice::kOn;
  }
  switch (train.guidance_observation) {
    case GuidanceObservationChoice::kScenario:
      return;
    case GuidanceObservationChoice::kOff:
      scenario.observation.guidance = GuidanceObservation::kOff;
      return;
    case GuidanceObservationChoice::kCounterClockwise:
      scenario.observation.guidance = GuidanceObservation::kCounterClockwise;
      return;
    case GuidanceObservationChoice::kClockwise:
      scenario.observation.guidance = GuidanceObservation::kClockwise;
      return;
    case GuidanceObservationChoice::kReversing:
      scenario.observation.guidance = GuidanceObservation::kReversing;
      return;
    case GuidanceObservationChoice::kReversingAvoiding:
      scenario.observation.guidance = GuidanceObservation::kReversingAvoiding;
      return;
  }
}

std::string run_config_to_toml(const RunConfig& run) {
  validate_run_seed(run.seed);
  return config_detail::format_toml(toml::table{
      {"seed", static_cast<std::int64_t>(run.seed)},
      {"scenario", scenario_to_table(run.scenario)},
      {"train", train_config_to_table(run.train)},
  });
}

RunConfig parse_run_config(std::string_view toml_text, std::string_view source_name) {
  return read_run_document(parse_toml(toml_text, source_name), source_name);
}

RunConfig load_run_config(const std::string& path) {
  std::error_code ignored;
  const std::string file = std::filesystem::is_directory(path, ignored)
                               ? (std::filesystem::path(path) / kRunConfigFileName).string()
                               : path;
  return parse_run_config(config_detail::read_text_file(file, "run config"), file);
}

}  // namespace auvtrack
