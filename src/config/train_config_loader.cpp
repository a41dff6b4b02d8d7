#include "config/train_config_loader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <system_error>

#include "config/field_list.h"
#include "config/scenario_loader.h"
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

constexpr std::array<EnumName<Algorithm>, std::size(kLearners)> kAlgorithms = [] {
  std::array<EnumName<Algorithm>, std::size(kLearners)> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = {kLearners[i].name, kLearners[i].algorithm};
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

constexpr std::array<EnumName<UpdateKernels>, 2> kUpdateKernels{{
    {"fused", UpdateKernels::kFused},
    {"libtorch", UpdateKernels::kLibTorch},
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

// Table I as printed, and SAC's usual values where the paper gives none. It lists every key the
// recipe had when Table I was transcribed, so that it does not move when the tuned defaults do
// (the resolved preset is pinned line by line in tests/config/config_keys_test.cpp); a key added
// later takes TrainConfig's default here unless Table I says otherwise. The keys' meanings and
// ranges are in docs/reference/train-keys.md.
constexpr std::string_view kPaper =
    R"toml(# Table I of the paper as printed; what the paper does not give takes SAC's usual values
# (docs/model.md, SAC defaults: 2 x 256 hidden units, automatically tuned α, one actor per AUV).
[train]
algorithm = "masac"
hidden_sizes = [256, 256]
shared_actor = false
actor_agent_index = true
critic_view = "joint"
episodes = 500                  # N, Table I
total_steps = 0
num_envs = 1
threads = 2
gamma = 0.99                    # β, Table I
reward_scale = 1.0
collision_penalty_multiplier = 1.0
standoff_penalty_per_m = 0.0
separation_penalty = 0.0
separation_distance_m = 0.5
band_bonus = 0.0
termination_penalty = 0.0
reward_decomposition = "scenario"
guidance_observation = "scenario"
arena_observation = "scenario"
bootstrap_on_arena_exit = false # SAC's usual: the end of an episode is terminal
grad_clip_norm = 0.0
checkpoint_every = 10

tau = 0.005                     # τ, Table I
actor_lr = 3e-4                 # L, Table I
critic_lr = 3e-4                # L, Table I
buffer_size = 1000000           # S1, Table I
batch_size = 256                # S2, Table I
warmup_steps = 5000
updates_per_step = 1.0

auto_alpha = true
alpha = 0.2
alpha_lr = 3e-4
target_entropy = -1.0

noise_start = 0.3
noise_end = 0.05
noise_decay_steps = 100000

rollout_steps = 2048
ppo_epochs = 10
minibatches = 8
gae_lambda = 0.95
clip_ratio = 0.2
value_clip = 0.2
entropy_coef = 0.0
value_coef = 0.5
ppo_lr = 3e-4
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

// ---------------------------------------------------------------------------------------------
// The [train] schema: every key once (TrainConfig's member initialisers are the defaults). The
// limits keep each value where its maths is defined and float32 (the learners' tensors) holds
// it and what is computed from it; counts stay far from integer overflow.

using config_detail::above_up_to;
using config_detail::closed;
using config_detail::enum_member;
using config_detail::open;
using Field = config_detail::Field<TrainConfig>;
using T = TrainConfig;

// Largest replay buffer and MAPPO rollout (rows): what fits the memory of one machine.
constexpr double kMaxSamples = 1e8;
// Bound of the 64-bit step counts: exact in a double, so progress fractions stay exact.
constexpr double kMaxSteps = 1e15;

const std::array kTrainFields{
    Field{"algorithm", enum_member<&T::algorithm, kAlgorithms>(), "", {}, "the learner"},
    Field{"hidden_sizes", &T::hidden_sizes, "units", closed(1, 4096),
          "hidden layer widths of actors and critics", false, "must list at least one layer width"},
    Field{"shared_actor",
          &T::shared_actor,
          "",
          {},
          "one actor for all AUVs (false: one actor per AUV)"},
    Field{"actor_agent_index",
          &T::actor_agent_index,
          "",
          {},
          "with shared_actor: the actor also reads a one-hot agent index"},
    Field{"critic_view",
          enum_member<&T::critic_view, kCriticViews>(),
          "",
          {},
          "what a centralised critic reads: every agent in fixed order (joint) or one critic "
          "shared by the agents, input ordered from each (agent-centred)"},
    Field{"episodes", &T::episodes, "episodes", closed(1, 1e9),
          "stop after this many finished episodes (N of Table I)"},
    Field{"total_steps", &T::total_steps, "decisions", closed(0, kMaxSteps),
          "also stop after this many env decisions (0 = no limit)"},
    Field{"num_envs", &T::num_envs, "envs", closed(1, 4096), "vectorized env copies"},
    Field{"threads", &T::threads, "threads", closed(1, 2),
          "learner threads (results do not depend on it)"},
    Field{"gamma", &T::gamma, "-", open(0, 1), "discount factor (β of Algorithm 1)"},
    Field{"reward_scale", &T::reward_scale, "-", above_up_to(0, 1e3),
          "rewards are multiplied by this before learning"},
    Field{"collision_penalty_multiplier", &T::collision_penalty_multiplier, "-", closed(1, 1e3),
          "the collision term R3 counts this many times in the learning reward"},
    Field{"standoff_penalty_per_m", &T::standoff_penalty_per_m, "1/m", closed(0, 1e3),
          "learning reward −= k·|d_i − r0| per AUV and decision (0 = off)"},
    Field{"separation_penalty", &T::separation_penalty, "-", closed(0, 1e3),
          "learning reward −= k·(1 − d/D) per AUV while its nearest AUV is closer than D "
          "(0 = off)"},
    Field{"separation_distance_m", &T::separation_distance_m, "m", above_up_to(0, 1e3),
          "D of the separation penalty"},
    Field{"band_bonus", &T::band_bonus, "-", closed(0, 1e3),
          "learning reward += b per AUV and decision inside the success band (0 = off)"},
    Field{"termination_penalty", &T::termination_penalty, "-", closed(0, 1e6),
          "learning reward −= P per AUV when the episode ends by termination (0 = off)"},
    Field{"reward_decomposition",
          enum_member<&T::reward_decomposition, kDecompositions>(),
          "",
          {},
          "what the learner optimises: the scenario's reward or each agent's share of Eq. 15"},
    Field{"guidance_observation",
          enum_member<&T::guidance_observation, kGuidanceChoices>(),
          "",
          {},
          "observation.guidance for this run (scenario = keep the scenario's)"},
    Field{"arena_observation",
          enum_member<&T::arena_observation, kArenaChoices>(),
          "",
          {},
          "observation.arena_edge for this run (scenario = keep the scenario's)"},
    Field{"bootstrap_on_arena_exit",
          &T::bootstrap_on_arena_exit,
          "",
          {},
          "leaving the arena ends the episode but the learner still bootstraps from the last "
          "state"},
    Field{"fast_forward_max_decisions", &T::fast_forward_max_decisions, "decisions", closed(0, 1e9),
          "start-phase curriculum: each training episode after the warm-up first plays 0..N "
          "decisions (uniform per episode) with the deterministic current actor, not learned "
          "from (0 = off; needs num_envs = 1)"},
    Field{"grad_clip_norm", &T::grad_clip_norm, "-", closed(0, 1e6),
          "max global gradient norm per network (0 = off)"},
    Field{"checkpoint_every", &T::checkpoint_every, "episodes", closed(1, 1e9),
          "episodes between checkpoints"},
    Field{"eval_every", &T::eval_every, "decisions", closed(0, kMaxSteps),
          "evaluate the deterministic policy every this many env decisions (evaluations.csv, "
          "best_policy.pt; 0 = off)"},
    Field{"eval_episodes", &T::eval_episodes, "episodes", closed(1, 1e6),
          "episodes per evaluation during training"},
    Field{"eval_seed", &T::eval_seed, "-", closed(0, kMaxSteps),
          "seed of the evaluation episodes during training (their own seed domain)"},
    Field{"stop_at_success", &T::stop_at_success, "-", closed(0, 1),
          "end the run once an evaluation's mean per-AUV success reaches this (0 = off; needs "
          "eval_every)"},

    Field{"tau", &T::tau, "-", above_up_to(0, 1), "Polyak rate of the target networks (τ)"},
    Field{"actor_lr", &T::actor_lr, "-", above_up_to(0, 1), "actor learning rate (Adam)"},
    Field{"critic_lr", &T::critic_lr, "-", above_up_to(0, 1), "critic learning rate (Adam)"},
    Field{"buffer_size", &T::buffer_size, "decisions", closed(1, kMaxSamples),
          "replay buffer capacity (S1 of Table I), >= batch_size"},
    Field{"batch_size", &T::batch_size, "decisions", closed(1, kMaxSamples),
          "minibatch size of an off-policy update (S2 of Table I)"},
    Field{"warmup_steps", &T::warmup_steps, "decisions", closed(0, 1e9),
          "env decisions with uniform random actions first"},
    Field{"updates_per_step", &T::updates_per_step, "-", above_up_to(0, 64),
          "gradient updates per env decision (update-to-data ratio)"},

    Field{"auto_alpha", &T::auto_alpha, "", {}, "MASAC: tune α toward the target entropy"},
    Field{"alpha", &T::alpha, "-", above_up_to(0, 100), "MASAC: initial (auto) or fixed α"},
    Field{"alpha_lr", &T::alpha_lr, "-", above_up_to(0, 1), "MASAC: learning rate of log α"},
    Field{"target_entropy", &T::target_entropy, "nats", closed(-1e3, 1e3),
          "MASAC: target entropy per agent and action element (−1: −|A_i| in all, SAC's "
          "heuristic)"},
    Field{"update_kernels",
          enum_member<&T::update_kernels, kUpdateKernels>(),
          "",
          {},
          "MASAC, MATD3, MADDPG: gradients by hand-written passes on OpenBLAS (fused) or by "
          "LibTorch autograd (libtorch); the same update to float rounding. The fused passes "
          "take one action per agent: with commanded surge the LibTorch update runs"},

    Field{"noise_start", &T::noise_start, "-", closed(0, 100),
          "MADDPG, MATD3: Gaussian exploration σ at the start (1 = half the yaw-rate range), "
          ">= noise_end"},
    Field{"noise_end", &T::noise_end, "-", closed(0, 100),
          "MADDPG, MATD3: σ after noise_decay_steps (linear decay)"},
    Field{"noise_decay_steps", &T::noise_decay_steps, "decisions", closed(1, kMaxSteps),
          "MADDPG, MATD3: decisions over which σ decays"},

    Field{"policy_noise", &T::policy_noise, "-", closed(0, 100),
          "MATD3: σ of the target-policy smoothing noise (1 = half the yaw-rate range)"},
    Field{"noise_clip", &T::noise_clip, "-", closed(0, 100),
          "MATD3: the smoothing noise is clipped to ±noise_clip (same units)"},
    Field{"policy_delay", &T::policy_delay, "updates", closed(1, 1e6),
          "MATD3: critic updates per actor and target update"},

    Field{"rollout_steps", &T::rollout_steps, "decisions", closed(1, 1e6),
          "MAPPO: decisions per env copy between updates"},
    Field{"ppo_epochs", &T::ppo_epochs, "epochs", closed(1, 1e4),
          "MAPPO: passes over each rollout"},
    Field{"minibatches", &T::minibatches, "-", closed(1, kMaxSamples),
          "MAPPO: minibatches per epoch, <= rollout_steps * num_envs"},
    Field{"gae_lambda", &T::gae_lambda, "-", closed(0, 1), "MAPPO: λ of GAE"},
    Field{"clip_ratio", &T::clip_ratio, "-", above_up_to(0, 10), "MAPPO: policy clip ε"},
    Field{"value_clip", &T::value_clip, "-", closed(0, 1e3),
          "MAPPO: value clip range (0 = no value clipping)"},
    Field{"entropy_coef", &T::entropy_coef, "-", closed(0, 100), "MAPPO: entropy bonus weight"},
    Field{"value_coef", &T::value_coef, "-", above_up_to(0, 1e3), "MAPPO: value loss weight"},
    Field{"ppo_lr", &T::ppo_lr, "-", above_up_to(0, 1), "MAPPO: learning rate (Adam)"},
};

const config_detail::Schema<TrainConfig> kTrainSchema{kTrainFields};

void read_train_fields(TableReader& t, TrainConfig& c) {
  config_detail::read_schema(t, kTrainSchema, c);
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

// The per-field checks, then the relations between keys.
void check_train(const TrainConfig& c, const Checker& check) {
  if (std::find(kPresetNames.begin(), kPresetNames.end(), c.preset) == kPresetNames.end()) {
    check.fail("train.preset", fmt::format("unknown preset \"{}\" (allowed: {})", c.preset,
                                           quoted_list(kPresetNames)));
  }
  config_detail::check_schema(check, "train", kTrainSchema, c);

  if (c.buffer_size < c.batch_size) {
    check.fail_at(
        {"train.buffer_size", "train.batch_size"}, "train.buffer_size",
        fmt::format("must be >= train.batch_size (got {} < {})", c.buffer_size, c.batch_size));
  }
  if (c.noise_end > c.noise_start) {
    check.fail_at(
        {"train.noise_end", "train.noise_start"}, "train.noise_end",
        fmt::format("must be <= train.noise_start (got {} > {})", c.noise_end, c.noise_start));
  }
  if (c.fast_forward_max_decisions > 0 && c.num_envs != 1) {
    check.fail_at({"train.fast_forward_max_decisions", "train.num_envs"},
                  "train.fast_forward_max_decisions",
                  fmt::format("needs train.num_envs = 1: the episodes of several env copies do "
                              "not start together (got num_envs {})",
                              c.num_envs));
  }
  if (c.stop_at_success > 0.0 && c.eval_every == 0) {
    check.fail_at({"train.stop_at_success", "train.eval_every"}, "train.stop_at_success",
                  fmt::format("needs evaluations: set train.eval_every > 0 (got stop_at_success "
                              "{} with eval_every 0)",
                              c.stop_at_success));
  }
  const std::int64_t samples = std::int64_t{c.rollout_steps} * c.num_envs;
  if (static_cast<double>(samples) > kMaxSamples) {
    check.fail_at({"train.rollout_steps", "train.num_envs"}, "train.rollout_steps",
                  fmt::format("must be <= {} / train.num_envs = {} (got {})", kMaxSamples,
                              std::floor(kMaxSamples / c.num_envs), c.rollout_steps));
  }
  if (c.minibatches > samples) {
    check.fail_at({"train.minibatches", "train.rollout_steps", "train.num_envs"},
                  "train.minibatches",
                  fmt::format("must be <= train.rollout_steps * train.num_envs = {} (got {})",
                              samples, c.minibatches));
  }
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
  const toml::table* scenario_table = root["scenario"].as_table();
  const bool distribution = scenario_table && config_detail::table_is_distribution(*scenario_table);
  if (distribution) {
    reader.accept("scenario");
    run.scenario = config_detail::read_distribution(*scenario_table,
                                                    fmt::format("{} [scenario]", source_name), {});
  } else {
    reader.table("scenario",
                 [&](TableReader& t) { run.scenario = config_detail::read_scenario_table(t); });
  }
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
  if (!distribution) config_detail::check_scenario(run.scenario, Checker(&sources, "scenario."));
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
  for (const LearnerSpec& entry : kLearners) {
    if (entry.name == name) return entry.algorithm;
  }
  return std::nullopt;
}

std::vector<std::string> learner_algorithm_names() {
  std::vector<std::string> names;
  for (const LearnerSpec& entry : kLearners) names.emplace_back(entry.name);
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

namespace {

// The [train] keys with a flag of `auvtrack train` (and of --resume): the run-length and
// evaluation keys a user sets per run.
constexpr std::string_view kTrainFlagKeys[] = {"episodes",      "total_steps", "eval_every",
                                               "eval_episodes", "eval_seed",   "stop_at_success"};

}  // namespace

const std::vector<TrainFlag>& train_flags() {
  static const std::vector<TrainFlag> flags = [] {
    const std::vector<config_detail::KeyInfo> keys = config_detail::train_keys(TrainConfig{});
    std::vector<TrainFlag> out;
    for (std::string_view key : kTrainFlagKeys) {
      const auto info = std::find_if(keys.begin(), keys.end(),
                                     [&](const config_detail::KeyInfo& k) { return k.key == key; });
      if (info == keys.end() || !info->is_number || info->is_vector || info->is_list) {
        throw std::logic_error(fmt::format("train flag '{}' is not a numeric train key", key));
      }
      TrainFlag flag;
      flag.key = key;
      flag.flag = "--" + flag.key;
      std::replace(flag.flag.begin(), flag.flag.end(), '_', '-');
      std::string meaning = info->meaning;
      if (!meaning.empty()) meaning[0] = static_cast<char>(std::toupper(meaning[0]));
      flag.help = fmt::format("{} [{}{}; {}]", meaning,
                              info->unit.empty() || info->unit == "-" ? "" : info->unit + ", ",
                              info->range, info->path);
      flag.integer = info->integer;
      flag.min = info->bounds.min;
      flag.max = info->bounds.max;
      out.push_back(std::move(flag));
    }
    return out;
  }();
  return flags;
}

TrainConfig apply_train_overrides(const TrainConfig& base, const TrainOverrides& overrides) {
  if (overrides.empty()) return base;
  toml::table table;
  for (const auto& [key, text] : overrides) {
    // A named copy: a lambda capturing a structured binding is C++20, which clang 14 lacks.
    const std::string_view wanted = key;
    const auto flag = std::find_if(train_flags().begin(), train_flags().end(),
                                   [&](const TrainFlag& f) { return f.key == wanted; });
    if (flag == train_flags().end()) {
      throw ConfigError(fmt::format("command line: train.{}: not a flag's key", key));
    }
    const char* begin = text.c_str();
    char* end = nullptr;
    errno = 0;
    if (flag->integer) {
      const long long value = std::strtoll(begin, &end, 10);
      if (text.empty() || end != begin + text.size() || errno == ERANGE) {
        throw ConfigError(fmt::format("{}: must be an integer (got '{}')", flag->flag, text));
      }
      table.insert_or_assign(key, static_cast<std::int64_t>(value));
    } else {
      const double value = std::strtod(begin, &end);
      if (text.empty() || end != begin + text.size()) {
        throw ConfigError(fmt::format("{}: must be a number (got '{}')", flag->flag, text));
      }
      table.insert_or_assign(key, value);
    }
  }
  return train_config_from_table(table, "command line", base);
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
  toml::table table = config_detail::write_schema(kTrainSchema, c);
  table.insert_or_assign("preset", c.preset);
  return table;
}

std::string train_config_to_toml(const TrainConfig& config) {
  toml::table train = train_config_to_table(config);
  train.erase("preset");
  return config_detail::format_toml(toml::table{
      {"base", config.preset},
      {"train", std::move(train)},
  });
}

namespace config_detail {

std::vector<KeyInfo> train_keys(const TrainConfig& values) {
  std::vector<KeyInfo> keys;
  describe_schema(keys, "train", false, kTrainSchema, values);
  return keys;
}

std::string_view train_preset_toml(std::string_view name) {
  for (const TrainPresetSource& preset : kPresets) {
    if (preset.name == name) return preset.toml;
  }
  return {};
}

}  // namespace config_detail

std::string train_keys_markdown() {
  const std::vector<config_detail::KeyInfo> tuned = config_detail::train_keys(TrainConfig{});
  const std::vector<config_detail::KeyInfo> paper =
      config_detail::train_keys(preset_config("paper"));
  const std::array<config_detail::DefaultColumn, 2> columns{{
      {"tuned default", tuned},
      {"paper", paper},
  }};
  return R"md(<!-- Generated by auvtrack::train_keys_markdown() from the field list of
     src/config/train_config_loader.cpp: do not edit. Regenerate with
     AUVTRACK_UPDATE_DOCS=docs/reference build/auvtrack_tests --gtest_filter='ConfigKeyDocs.*' -->
# Training keys

The keys of a train file's `[train]` table (`--config FILE`) and of a run directory's
`config.toml`, whose `[train]` table also holds `preset`. Every key is optional: a train file
starts from the preset named by its top-level `base` (`tuned` when absent, or `paper`) and each
key it sets replaces the preset's value. Integers are accepted for floats, not the reverse.
A value outside its allowed range, nan or inf is refused with
`file:line:column: train.key: must be in (0, 1] (got 1e+300)`.

`tuned default` is `TrainConfig`'s default, i.e. the `tuned` preset; `paper` is the `paper`
preset (Table I as printed, SAC's usual values for what the paper does not give). Units:
`-` is dimensionless; counts name what they count.
)md" + config_detail::keys_markdown(columns, "");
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
