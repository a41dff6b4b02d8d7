#include "config/scenario_loader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "config/presets.h"
#include "config/toml_reader.h"

namespace auvtrack {

double Scenario::formation_distance() const {
  if (reward.formation_distance_m > 0.0) return reward.formation_distance_m;
  const int count = num_auvs();
  if (count <= 1) return 0.0;
  return 2.0 * reward.standoff_radius_m * std::sin(kPi / count);
}

namespace {

using config_detail::Checker;
using config_detail::EnumName;
using config_detail::merge_into;
using config_detail::name_of;
using config_detail::parse_toml;
using config_detail::SourceMap;
using config_detail::TableReader;

constexpr std::array<EnumName<CurrentCoupling>, 2> kCouplings{{
    {"advection", CurrentCoupling::kAdvection},
    {"drag", CurrentCoupling::kDrag},
}};
constexpr std::array<EnumName<TargetMotion>, 3> kTargetMotions{{
    {"straight", TargetMotion::kStraight},
    {"random-turn", TargetMotion::kRandomTurn},
    {"evasive", TargetMotion::kEvasive},
}};
constexpr std::array<EnumName<RewardMode>, 2> kRewardModes{{
    {"team", RewardMode::kTeam},
    {"individual", RewardMode::kIndividual},
}};
constexpr std::array<EnumName<ObservationFrame>, 2> kObservationFrames{{
    {"body", ObservationFrame::kBody},
    {"world", ObservationFrame::kWorld},
}};
constexpr std::array<EnumName<GuidanceObservation>, 5> kGuidanceObservations{{
    {"off", GuidanceObservation::kOff},
    {"counter-clockwise", GuidanceObservation::kCounterClockwise},
    {"clockwise", GuidanceObservation::kClockwise},
    {"reversing", GuidanceObservation::kReversing},
    {"reversing-avoiding", GuidanceObservation::kReversingAvoiding},
}};

// A vehicle must start inside the arena and clear of every obstacle (NOTES §4 contact rule).
void check_start(const Scenario& s, const Checker& check, std::string_view key, Vec2 position,
                 double safety_radius) {
  const double half_width = s.arena_half_width_m;
  if (std::abs(position.x) > half_width || std::abs(position.y) > half_width) {
    check.fail(key,
               fmt::format("[{}, {}] is outside the arena (|x|, |y| <= arena.half_width_m = {})",
                           position.x, position.y, half_width));
  }
  for (std::size_t j = 0; j < s.obstacles.size(); ++j) {
    const Obstacle& obstacle = s.obstacles[j];
    const double distance = norm(position - obstacle.centre_m);
    if (distance < obstacle.radius_m + safety_radius) {
      check.fail(
          key, fmt::format("[{}, {}] is inside obstacle[{}]: {:.4g} m from its centre, less "
                           "than its radius plus the safety radius ({:.4g} m)",
                           position.x, position.y, j, distance, obstacle.radius_m + safety_radius));
    }
  }
}

toml::array array_of(Vec2 v) { return toml::array{v.x, v.y}; }

// ---------------------------------------------------------------------------------------------
// Presets

std::string preset_source_name(std::string_view name) { return fmt::format("preset '{}'", name); }

toml::table preset_table(const PresetSource& preset) {
  toml::table table = parse_toml(preset.toml, preset_source_name(preset.name));
  if (preset.base.empty()) return table;
  const auto sources = preset_sources();
  const auto base = std::find_if(sources.begin(), sources.end(),
                                 [&](const PresetSource& p) { return p.name == preset.base; });
  if (base == sources.end()) {
    throw ConfigError(
        fmt::format("preset '{}': unknown base preset '{}'", preset.name, preset.base));
  }
  toml::table merged = preset_table(*base);
  merge_into(merged, table);
  return merged;
}

const std::vector<Scenario>& preset_scenarios() {
  static const std::vector<Scenario> presets = [] {
    std::vector<Scenario> out;
    for (const PresetSource& preset : preset_sources()) {
      out.push_back(scenario_from_table(preset_table(preset), preset_source_name(preset.name)));
    }
    return out;
  }();
  return presets;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The schema (config_detail: also read by the run file loader, train_config_loader.cpp)

namespace config_detail {

// The file schema, in one place (scenario_to_table below writes the same keys).
Scenario read_scenario_table(TableReader& root) {
  Scenario s;
  root.read("name", s.name);
  root.read("description", s.description);
  root.read("terminate_on_collision", s.terminate_on_collision);
  root.table("time", [&](TableReader& t) {
    t.read("physics_dt_s", s.time.physics_dt_s);
    t.read("substeps_per_decision", s.time.substeps_per_decision);
    t.read("max_decisions", s.time.max_decisions);
  });
  root.table("arena", [&](TableReader& t) { t.read("half_width_m", s.arena_half_width_m); });
  root.table("current", [&](TableReader& t) {
    t.read("coupling", s.current.coupling, kCouplings);
    t.read("background_mps", s.current.background_mps);
    t.table("drag", [&](TableReader& d) {
      DragCouplingConfig& drag = s.current.drag;
      d.read("water_density_kgpm3", drag.water_density_kgpm3);
      d.read("drag_coefficient", drag.drag_coefficient);
      d.read("reference_radius_m", drag.reference_radius_m);
      d.read("gain_mps_per_n", drag.gain_mps_per_n);
    });
    t.table_array("vortex", [&](TableReader& v) {
      Vortex& vortex = s.current.vortices.emplace_back();
      v.require("centre_m");
      v.require("core_radius_m");
      v.require("strength_m2ps");
      v.read("centre_m", vortex.centre_m);
      v.read("core_radius_m", vortex.core_radius_m);
      v.read("strength_m2ps", vortex.strength_m2ps);
      v.read("drift_mps", vortex.drift_mps);
      v.read("viscosity_m2ps", vortex.viscosity_m2ps);
    });
  });
  root.table("target", [&](TableReader& t) {
    TargetConfig& target = s.target;
    t.read("start_m", target.start_m);
    t.read("speed_mps", target.speed_mps);
    t.read("heading_rad", target.heading_rad);
    t.read("motion", target.motion, kTargetMotions);
    t.read("max_turn_rate_radps", target.max_turn_rate_radps);
    t.read("turn_interval_s", target.turn_interval_s);
    t.read("evasive_range_m", target.evasive_range_m);
    t.read("safety_radius_m", target.safety_radius_m);
  });
  root.table("auv", [&](TableReader& t) {
    AuvConfig& auv = s.auv;
    t.require("starts_m");
    t.read("starts_m", auv.starts_m);
    t.read("speed_mps", auv.speed_mps);
    t.read("yaw_rate_min_radps", auv.yaw_rate_min_radps);
    t.read("yaw_rate_max_radps", auv.yaw_rate_max_radps);
    t.read("heading_min_rad", auv.heading_min_rad);
    t.read("heading_max_rad", auv.heading_max_rad);
    t.read("safety_radius_m", auv.safety_radius_m);
  });
  root.table_array("obstacle", [&](TableReader& o) {
    Obstacle& obstacle = s.obstacles.emplace_back();
    o.require("centre_m");
    o.require("radius_m");
    o.read("centre_m", obstacle.centre_m);
    o.read("radius_m", obstacle.radius_m);
  });
  root.table("reward", [&](TableReader& t) {
    RewardConfig& reward = s.reward;
    t.read("mode", reward.mode, kRewardModes);
    t.read("standoff_radius_m", reward.standoff_radius_m);
    t.read("follow_a", reward.follow_a);
    t.read("follow_c", reward.follow_c);
    t.read("collision_auv", reward.collision_auv);
    t.read("collision_obstacle", reward.collision_obstacle);
    t.read("collision_target", reward.collision_target);
    t.read("formation_mu", reward.formation_mu);
    t.read("formation_distance_m", reward.formation_distance_m);
    t.read("weight_approach", reward.weight_approach);
    t.read("weight_follow", reward.weight_follow);
    t.read("weight_collision", reward.weight_collision);
    t.read("weight_formation", reward.weight_formation);
  });
  root.table("success", [&](TableReader& t) {
    t.read("band_inner_m", s.success.band_inner_m);
    t.read("band_outer_m", s.success.band_outer_m);
  });
  root.table("observation", [&](TableReader& t) {
    t.read("frame", s.observation.frame, kObservationFrames);
    t.read("position_scale_m", s.observation.position_scale_m);
    t.read("guidance", s.observation.guidance, kGuidanceObservations);
    t.read("arena_edge", s.observation.arena_edge);
  });
  return s;
}

void check_scenario(const Scenario& s, const Checker& check) {
  check.positive("time.physics_dt_s", s.time.physics_dt_s);
  check.at_least("time.substeps_per_decision", s.time.substeps_per_decision, 1);
  check.at_least("time.max_decisions", s.time.max_decisions, 1);
  check.positive("arena.half_width_m", s.arena_half_width_m);

  const CurrentConfig& current = s.current;
  check.finite("current.background_mps", current.background_mps);
  check.positive("current.drag.water_density_kgpm3", current.drag.water_density_kgpm3);
  check.positive("current.drag.drag_coefficient", current.drag.drag_coefficient);
  check.positive("current.drag.reference_radius_m", current.drag.reference_radius_m);
  check.positive("current.drag.gain_mps_per_n", current.drag.gain_mps_per_n);
  for (std::size_t i = 0; i < current.vortices.size(); ++i) {
    const Vortex& vortex = current.vortices[i];
    const std::string key = fmt::format("current.vortex[{}]", i);
    check.finite(key + ".centre_m", vortex.centre_m);
    check.positive(key + ".core_radius_m", vortex.core_radius_m);
    check.finite(key + ".strength_m2ps", vortex.strength_m2ps);
    check.finite(key + ".drift_mps", vortex.drift_mps);
    check.non_negative(key + ".viscosity_m2ps", vortex.viscosity_m2ps);
  }

  const TargetConfig& target = s.target;
  check.finite("target.start_m", target.start_m);
  check.non_negative("target.speed_mps", target.speed_mps);
  check.finite("target.heading_rad", target.heading_rad);
  check.non_negative("target.max_turn_rate_radps", target.max_turn_rate_radps);
  check.positive("target.turn_interval_s", target.turn_interval_s);
  check.positive("target.evasive_range_m", target.evasive_range_m);
  check.positive("target.safety_radius_m", target.safety_radius_m);

  const AuvConfig& auv = s.auv;
  if (auv.starts_m.empty()) check.fail("auv.starts_m", "must list at least one [x, y] position");
  for (std::size_t i = 0; i < auv.starts_m.size(); ++i) {
    check.finite(fmt::format("auv.starts_m[{}]", i), auv.starts_m[i]);
  }
  check.positive("auv.speed_mps", auv.speed_mps);
  check.not_above("auv.yaw_rate_min_radps", auv.yaw_rate_min_radps, "auv.yaw_rate_max_radps",
                  auv.yaw_rate_max_radps);
  check.not_above("auv.heading_min_rad", auv.heading_min_rad, "auv.heading_max_rad",
                  auv.heading_max_rad);
  check.positive("auv.safety_radius_m", auv.safety_radius_m);

  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const std::string key = fmt::format("obstacle[{}]", i);
    check.finite(key + ".centre_m", s.obstacles[i].centre_m);
    check.positive(key + ".radius_m", s.obstacles[i].radius_m);
  }

  const RewardConfig& reward = s.reward;
  check.positive("reward.standoff_radius_m", reward.standoff_radius_m);
  check.finite("reward.follow_a", reward.follow_a);
  check.finite("reward.follow_c", reward.follow_c);
  check.finite("reward.collision_auv", reward.collision_auv);
  check.finite("reward.collision_obstacle", reward.collision_obstacle);
  check.finite("reward.collision_target", reward.collision_target);
  check.finite("reward.formation_mu", reward.formation_mu);
  check.non_negative("reward.formation_distance_m", reward.formation_distance_m);
  check.finite("reward.weight_approach", reward.weight_approach);
  check.finite("reward.weight_follow", reward.weight_follow);
  check.finite("reward.weight_collision", reward.weight_collision);
  check.finite("reward.weight_formation", reward.weight_formation);

  check.non_negative("success.band_inner_m", s.success.band_inner_m);
  check.finite("success.band_outer_m", s.success.band_outer_m);
  if (!(s.success.band_inner_m < s.success.band_outer_m)) {
    check.fail("success.band_inner_m", fmt::format("must be < success.band_outer_m (got {} >= {})",
                                                   s.success.band_inner_m, s.success.band_outer_m));
  }
  check.positive("observation.position_scale_m", s.observation.position_scale_m);

  // Geometry of the start, now that every number is known to be sane.
  const double half_width = s.arena_half_width_m;
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const Vec2 centre = s.obstacles[i].centre_m;
    if (std::abs(centre.x) > half_width || std::abs(centre.y) > half_width) {
      check.fail(fmt::format("obstacle[{}].centre_m", i),
                 fmt::format("[{}, {}] is outside the arena (|x|, |y| <= arena.half_width_m = {})",
                             centre.x, centre.y, half_width));
    }
  }
  check_start(s, check, "target.start_m", target.start_m, target.safety_radius_m);
  for (std::size_t i = 0; i < auv.starts_m.size(); ++i) {
    const std::string key = fmt::format("auv.starts_m[{}]", i);
    check_start(s, check, key, auv.starts_m[i], auv.safety_radius_m);
    for (std::size_t j = 0; j < i; ++j) {
      const double distance = norm(auv.starts_m[i] - auv.starts_m[j]);
      if (distance < 2.0 * auv.safety_radius_m) {
        check.fail(key, fmt::format("[{}, {}] is {:.4g} m from auv.starts_m[{}], less than twice "
                                    "auv.safety_radius_m ({:.4g} m)",
                                    auv.starts_m[i].x, auv.starts_m[i].y, distance, j,
                                    2.0 * auv.safety_radius_m));
      }
    }
  }
}

}  // namespace config_detail

// ---------------------------------------------------------------------------------------------
// Public API

Scenario parse_scenario(std::string_view toml_text, std::string_view source_name) {
  return scenario_from_table(parse_toml(toml_text, source_name), source_name);
}

Scenario scenario_from_table(const toml::table& table, std::string_view source_name) {
  SourceMap sources(source_name);
  TableReader root(table, "", table.source().begin, sources);
  Scenario scenario = config_detail::read_scenario_table(root);
  root.reject_unknown_keys();
  config_detail::check_scenario(scenario, Checker(&sources));
  return scenario;
}

void validate_scenario(const Scenario& scenario) {
  config_detail::check_scenario(scenario, Checker(nullptr));
}

Scenario load_scenario(const std::string& preset_name_or_path) {
  for (const Scenario& preset : preset_scenarios()) {
    if (preset.name == preset_name_or_path) return preset;
  }
  if (!config_detail::looks_like_path(preset_name_or_path)) {
    std::vector<std::string_view> names;
    for (const PresetInfo& preset : scenario_presets()) names.push_back(preset.name);
    throw config_detail::unknown_preset_error("scenario", preset_name_or_path, names);
  }
  return parse_scenario(config_detail::read_text_file(preset_name_or_path, "scenario"),
                        preset_name_or_path);
}

const std::vector<PresetInfo>& scenario_presets() {
  static const std::vector<PresetInfo> infos = [] {
    std::vector<PresetInfo> out;
    for (const Scenario& preset : preset_scenarios()) {
      out.push_back({preset.name, preset.description});
    }
    return out;
  }();
  return infos;
}

toml::table scenario_to_table(const Scenario& s) {
  toml::array vortices;
  for (const Vortex& v : s.current.vortices) {
    vortices.push_back(toml::table{
        {"centre_m", array_of(v.centre_m)},
        {"core_radius_m", v.core_radius_m},
        {"strength_m2ps", v.strength_m2ps},
        {"drift_mps", array_of(v.drift_mps)},
        {"viscosity_m2ps", v.viscosity_m2ps},
    });
  }
  toml::array starts;
  for (const Vec2 start : s.auv.starts_m) starts.push_back(array_of(start));
  toml::array obstacles;
  for (const Obstacle& o : s.obstacles) {
    obstacles.push_back(toml::table{{"centre_m", array_of(o.centre_m)}, {"radius_m", o.radius_m}});
  }
  const DragCouplingConfig& drag = s.current.drag;
  const TargetConfig& target = s.target;
  const AuvConfig& auv = s.auv;
  const RewardConfig& reward = s.reward;
  return toml::table{
      {"name", s.name},
      {"description", s.description},
      {"terminate_on_collision", s.terminate_on_collision},
      {"time", toml::table{{"physics_dt_s", s.time.physics_dt_s},
                           {"substeps_per_decision", s.time.substeps_per_decision},
                           {"max_decisions", s.time.max_decisions}}},
      {"arena", toml::table{{"half_width_m", s.arena_half_width_m}}},
      {"current", toml::table{{"coupling", name_of(kCouplings, s.current.coupling)},
                              {"background_mps", array_of(s.current.background_mps)},
                              {"drag",
                               toml::table{
                                   {"water_density_kgpm3", drag.water_density_kgpm3},
                                   {"drag_coefficient", drag.drag_coefficient},
                                   {"reference_radius_m", drag.reference_radius_m},
                                   {"gain_mps_per_n", drag.gain_mps_per_n},
                               }},
                              {"vortex", std::move(vortices)}}},
      {"target", toml::table{{"start_m", array_of(target.start_m)},
                             {"speed_mps", target.speed_mps},
                             {"heading_rad", target.heading_rad},
                             {"motion", name_of(kTargetMotions, target.motion)},
                             {"max_turn_rate_radps", target.max_turn_rate_radps},
                             {"turn_interval_s", target.turn_interval_s},
                             {"evasive_range_m", target.evasive_range_m},
                             {"safety_radius_m", target.safety_radius_m}}},
      {"auv", toml::table{{"starts_m", std::move(starts)},
                          {"speed_mps", auv.speed_mps},
                          {"yaw_rate_min_radps", auv.yaw_rate_min_radps},
                          {"yaw_rate_max_radps", auv.yaw_rate_max_radps},
                          {"heading_min_rad", auv.heading_min_rad},
                          {"heading_max_rad", auv.heading_max_rad},
                          {"safety_radius_m", auv.safety_radius_m}}},
      {"obstacle", std::move(obstacles)},
      {"reward", toml::table{{"mode", name_of(kRewardModes, reward.mode)},
                             {"standoff_radius_m", reward.standoff_radius_m},
                             {"follow_a", reward.follow_a},
                             {"follow_c", reward.follow_c},
                             {"collision_auv", reward.collision_auv},
                             {"collision_obstacle", reward.collision_obstacle},
                             {"collision_target", reward.collision_target},
                             {"formation_mu", reward.formation_mu},
                             {"formation_distance_m", reward.formation_distance_m},
                             {"weight_approach", reward.weight_approach},
                             {"weight_follow", reward.weight_follow},
                             {"weight_collision", reward.weight_collision},
                             {"weight_formation", reward.weight_formation}}},
      {"success", toml::table{{"band_inner_m", s.success.band_inner_m},
                              {"band_outer_m", s.success.band_outer_m}}},
      {"observation",
       toml::table{{"frame", name_of(kObservationFrames, s.observation.frame)},
                   {"position_scale_m", s.observation.position_scale_m},
                   {"guidance", name_of(kGuidanceObservations, s.observation.guidance)},
                   {"arena_edge", s.observation.arena_edge}}},
  };
}

std::string scenario_to_toml(const Scenario& scenario) {
  return config_detail::format_toml(scenario_to_table(scenario));
}

}  // namespace auvtrack
