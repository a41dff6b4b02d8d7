#include "config/scenario_loader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "config/field_list.h"
#include "config/presets.h"
#include "config/toml_reader.h"
#include "core/limits.h"
#include "io/netcdf_current_reader.h"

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
constexpr std::array<EnumName<CurrentModel>, 2> kCurrentModels{{
    {"lamb-oseen", CurrentModel::kLambOseen},
    {"double-gyre", CurrentModel::kDoubleGyre},
}};
constexpr std::array<EnumName<CurrentSource>, 2> kCurrentSources{{
    {"analytic", CurrentSource::kAnalytic},
    {"netcdf", CurrentSource::kNetcdf},
}};
constexpr std::array<EnumName<VehicleModel>, 2> kVehicleModels{{
    {"kinematic", VehicleModel::kKinematic},
    {"fossen-3dof", VehicleModel::kFossen3Dof},
}};
constexpr std::array<EnumName<SurgeControl>, 2> kSurgeControls{{
    {"held", SurgeControl::kHeld},
    {"commanded", SurgeControl::kCommanded},
}};
constexpr std::array<EnumName<VehiclePreset>, 1> kVehiclePresets{{
    {"bluerov2", VehiclePreset::kBlueRov2},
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

constexpr std::array<EnumName<SensingMode>, 3> kSensingModes{{
    {"perfect", SensingMode::kPerfect},
    {"range-bearing", SensingMode::kRangeBearing},
    {"range-only", SensingMode::kRangeOnly},
}};
constexpr std::array<EnumName<MpcCurrentForecast>, 2> kMpcCurrentForecasts{{
    {"constant", MpcCurrentForecast::kConstant},
    {"gradient", MpcCurrentForecast::kGradient},
}};
constexpr std::array<EnumName<TargetEstimatorKind>, 2> kTargetEstimators{{
    {"ekf", TargetEstimatorKind::kEkf},
    {"particle", TargetEstimatorKind::kParticle},
}};

// A vehicle must start inside the arena and clear of every obstacle (the contact rule of
// docs/model.md, vehicles).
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

// ---------------------------------------------------------------------------------------------
// Presets

std::string preset_source_name(std::string_view name) { return fmt::format("preset '{}'", name); }

// A chain of `base` keys longer than this is refused (a preset naming itself would not end).
constexpr int kMaxBaseDepth = 8;

// `table` with its top-level `base = "NAME"` resolved: the table is layered on the preset NAME
// (its tables merged key by key, any other value, arrays of tables included, replacing the
// preset's), and `base` itself removed. A table without `base` is returned as it is.
toml::table with_base_resolved(const toml::table& table, std::string_view source_name,
                               int depth = 0) {
  if (!table.contains("base")) return table;
  SourceMap sources(source_name);
  TableReader reader(table, "", table.source().begin, sources);
  std::vector<std::string_view> names;
  for (const PresetSource& preset : preset_sources()) names.push_back(preset.name);
  std::string base_name;
  reader.read_one_of("base", base_name, names);
  if (depth >= kMaxBaseDepth) {
    reader.fail_at_key("base", fmt::format("more than {} presets layered on each other (does a "
                                           "preset name itself?)",
                                           kMaxBaseDepth));
  }
  const auto sources_list = preset_sources();
  const PresetSource& base =
      *std::find_if(sources_list.begin(), sources_list.end(),
                    [&](const PresetSource& p) { return p.name == base_name; });
  const std::string base_source = preset_source_name(base.name);
  toml::table merged =
      with_base_resolved(parse_toml(base.toml, base_source), base_source, depth + 1);
  toml::table overlay = table;
  overlay.erase("base");
  merge_into(merged, overlay);
  return merged;
}

const std::vector<Scenario>& preset_scenarios() {
  static const std::vector<Scenario> presets = [] {
    std::vector<Scenario> out;
    for (const PresetSource& preset : preset_sources()) {
      const std::string source = preset_source_name(preset.name);
      out.push_back(scenario_from_table(parse_toml(preset.toml, source), source));
    }
    return out;
  }();
  return presets;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The schema: every key once, one field list per struct (the structs' member initialisers are the
// defaults). The limits keep each value where the physics is defined and float32 (the learners'
// observations and rewards) holds it and what is computed from it: lengths within 1e6 m, speeds
// within 100 m/s, counts far from integer overflow.

namespace {

using config_detail::above_up_to;
using config_detail::closed;
using config_detail::enum_member;
using config_detail::Field;
using config_detail::open;
using config_detail::Schema;
using config_detail::SubTable;

constexpr double kMaxLengthM = 1e6;
constexpr double kMaxAngleRad = 1e3;
constexpr double kMaxRateRadps = 100.0;
constexpr double kMaxReward = 1e6;      // a reward constant per step
constexpr double kMaxRewardGain = 1e3;  // a factor of a reward term

constexpr config_detail::Bounds kPosition = closed(-kMaxLengthM, kMaxLengthM);
constexpr config_detail::Bounds kLength = above_up_to(0, kMaxLengthM);

const std::array kTimeFields{
    Field<TimeConfig>{"physics_dt_s", &TimeConfig::physics_dt_s, "s", above_up_to(0, 10),
                      "ΔT, the physics integration step"},
    Field<TimeConfig>{"substeps_per_decision", &TimeConfig::substeps_per_decision, "steps",
                      closed(1, 1e4), "physics steps an action is held"},
    Field<TimeConfig>{"max_decisions", &TimeConfig::max_decisions, "decisions", closed(1, 1e8),
                      "episode length in decisions (truncation)"},
};
const Schema<TimeConfig> kTimeSchema{kTimeFields};

const std::array kArenaFields{
    Field<Scenario>{"half_width_m", &Scenario::arena_half_width_m, "m", kLength,
                    "the arena is the square |x|, |y| <= half width"},
};
const Schema<Scenario> kArenaSchema{kArenaFields};

const std::array kDragFields{
    Field<DragCouplingConfig>{"water_density_kgpm3", &DragCouplingConfig::water_density_kgpm3,
                              "kg/m³", above_up_to(0, 1e4), "ρ of Eq. 6"},
    Field<DragCouplingConfig>{"drag_coefficient", &DragCouplingConfig::drag_coefficient, "-",
                              above_up_to(0, 10), "C_d of Eq. 6"},
    Field<DragCouplingConfig>{"reference_radius_m", &DragCouplingConfig::reference_radius_m, "m",
                              above_up_to(0, 10), "A = π·radius² of Eq. 6"},
    Field<DragCouplingConfig>{"gain_mps_per_n", &DragCouplingConfig::gain_mps_per_n, "(m/s)/N",
                              above_up_to(0, 100), "σ0 of Eq. 7"},
};
const Schema<DragCouplingConfig> kDragSchema{kDragFields};

const std::array kVortexFields{
    Field<Vortex>{"centre_m", &Vortex::centre_m, "m", kPosition, "q_v at t = 0 (Eq. 3)", true},
    Field<Vortex>{"core_radius_m", &Vortex::core_radius_m, "m", kLength, "r_v at t = 0 (Eq. 3)",
                  true},
    Field<Vortex>{"strength_m2ps", &Vortex::strength_m2ps, "m²/s", closed(-1e4, 1e4),
                  "Ω_v, circulation, positive = counter-clockwise (Eq. 3)", true},
    Field<Vortex>{"drift_mps", &Vortex::drift_mps, "m/s", closed(-kMaxSpeedMps, kMaxSpeedMps),
                  "velocity of the centre: q_v(t) = q_v + drift·t"},
    Field<Vortex>{"viscosity_m2ps", &Vortex::viscosity_m2ps, "m²/s", closed(0, 1e3),
                  "ν: r_v(t)² = r_v² + 4νt with Ω conserved"},
};
const Schema<Vortex> kVortexSchema{kVortexFields};

const std::array kCurrentFields{
    Field<CurrentConfig>{"coupling",
                         enum_member<&CurrentConfig::coupling, kCouplings>(),
                         "",
                         {},
                         "how the current moves a vehicle: advection, or the quadratic drag of "
                         "Eq. 6–8"},
    Field<CurrentConfig>{"scale", &CurrentConfig::scale, "-", closed(0, 100),
                         "the whole current (vortices, background, double gyre, gridded file) is "
                         "multiplied by this"},
    Field<CurrentConfig>{"background_mps", &CurrentConfig::background_mps, "m/s",
                         closed(-kMaxSpeedMps, kMaxSpeedMps),
                         "uniform current added to the vortices"},
    Field<CurrentConfig>{"model",
                         enum_member<&CurrentConfig::model, kCurrentModels>(),
                         "",
                         {},
                         "the vortices alone, or plus the double gyre of [current.double_gyre] "
                         "(docs/currents.md)"},
    Field<CurrentConfig>{"source",
                         enum_member<&CurrentConfig::source, kCurrentSources>(),
                         "",
                         {},
                         "netcdf: add the gridded current of `file` (docs/currents.md)"},
    Field<CurrentConfig>{"file",
                         &CurrentConfig::file,
                         "",
                         {},
                         "the NetCDF file of source = \"netcdf\" (relative: to the scenario "
                         "file's folder)"},
    Field<CurrentConfig>{"u_variable",
                         &CurrentConfig::u_variable,
                         "",
                         {},
                         "eastward velocity variable; \"\" = standard_name "
                         "eastward_sea_water_velocity, else u, uo or water_u"},
    Field<CurrentConfig>{"v_variable",
                         &CurrentConfig::v_variable,
                         "",
                         {},
                         "northward velocity variable; \"\" = standard_name "
                         "northward_sea_water_velocity, else v, vo or water_v"},
    Field<CurrentConfig>{"origin_lon_lat_deg", &CurrentConfig::origin_lon_lat_deg, "deg",
                         closed(-360, 360),
                         "[lon, lat] at x = y = 0 of lon/lat grids (equirectangular, x east, y "
                         "north); |lat| <= 89"},
    Field<CurrentConfig>{"depth_index", &CurrentConfig::depth_index, "level", closed(0, 1e6),
                         "level of the file's depth axis (0 without one)"},
    Field<CurrentConfig>{"start_time",
                         &CurrentConfig::start_time,
                         "",
                         {},
                         "file time of t = 0, e.g. \"2024-01-01T06:00:00\" (UTC); \"\" = the "
                         "file's first time"},
    Field<CurrentConfig>{"file_checksum",
                         &CurrentConfig::file_checksum,
                         "",
                         {},
                         "\"crc32:<hex>\" of `file`'s content: filled in when it is read, checked "
                         "when given (\"\" = not yet known)"},
    Field<CurrentConfig>{"max_memory_mib", &CurrentConfig::max_memory_mib, "MiB",
                         closed(1, 1 << 20),
                         "the most memory one load of `file` may take; a larger grid is refused "
                         "before it is read"},
};
const std::array kDoubleGyreFields{
    Field<DoubleGyreConfig>{"amplitude_mps", &DoubleGyreConfig::amplitude_mps, "m/s",
                            closed(-kMaxSpeedMps, kMaxSpeedMps),
                            "A: peak speed of the steady gyres (ε = 0)"},
    Field<DoubleGyreConfig>{"epsilon", &DoubleGyreConfig::epsilon, "-", closed(0, 0.5),
                            "ε: how far the dividing line swings"},
    Field<DoubleGyreConfig>{"angular_frequency_radps", &DoubleGyreConfig::angular_frequency_radps,
                            "rad/s", closed(-kMaxRateRadps, kMaxRateRadps), "ω of the oscillation"},
};
const Schema<DoubleGyreConfig> kDoubleGyreSchema{kDoubleGyreFields};
const std::array kCurrentTables{
    config_detail::table_of<&CurrentConfig::drag, kDragSchema>("drag"),
    config_detail::table_of<&CurrentConfig::double_gyre, kDoubleGyreSchema>("double_gyre"),
    config_detail::array_of<&CurrentConfig::vortices, kVortexSchema>("vortex"),
};
const Schema<CurrentConfig> kCurrentSchema{kCurrentFields, kCurrentTables};

const std::array kTargetFields{
    Field<TargetConfig>{"start_m", &TargetConfig::start_m, "m", kPosition, "initial position"},
    Field<TargetConfig>{"speed_mps", &TargetConfig::speed_mps, "m/s", closed(0, kMaxSpeedMps),
                        "constant water speed"},
    Field<TargetConfig>{"heading_rad", &TargetConfig::heading_rad, "rad",
                        closed(-kMaxAngleRad, kMaxAngleRad),
                        "initial heading, from +x counter-clockwise"},
    Field<TargetConfig>{"motion",
                        enum_member<&TargetConfig::motion, kTargetMotions>(),
                        "",
                        {},
                        "constant heading, random turns, or turning away from close AUVs"},
    Field<TargetConfig>{"max_turn_rate_radps", &TargetConfig::max_turn_rate_radps, "rad/s",
                        closed(0, kMaxRateRadps), "|yaw rate| bound of random-turn and evasive"},
    Field<TargetConfig>{"turn_interval_s", &TargetConfig::turn_interval_s, "s", above_up_to(0, 1e6),
                        "random-turn: time between new yaw rates"},
    Field<TargetConfig>{"evasive_range_m", &TargetConfig::evasive_range_m, "m", kLength,
                        "evasive: reacts to AUVs closer than this"},
    Field<TargetConfig>{"safety_radius_m", &TargetConfig::safety_radius_m, "m", above_up_to(0, 1e3),
                        "collision radius"},
};
const Schema<TargetConfig> kTargetSchema{kTargetFields};

constexpr config_detail::Bounds kMassKg = above_up_to(0, 1e6);
constexpr config_detail::Bounds kCoefficient = closed(0, 1e6);
const std::array kDynamicsFields{
    Field<DynamicsConfig>{"vehicle",
                          enum_member<&DynamicsConfig::vehicle, kVehiclePresets>(),
                          "",
                          {},
                          "the published vehicle the defaults below are (docs/model.md, vehicle "
                          "dynamics)"},
    Field<DynamicsConfig>{"mass_kg", &DynamicsConfig::mass_kg, "kg", kMassKg, "m, rigid-body mass"},
    Field<DynamicsConfig>{"inertia_z_kgm2", &DynamicsConfig::inertia_z_kgm2, "kg·m²", kMassKg,
                          "I_z, yaw moment of inertia"},
    Field<DynamicsConfig>{"added_mass_surge_kg", &DynamicsConfig::added_mass_surge_kg, "kg",
                          kCoefficient, "−X_u̇, surge added mass"},
    Field<DynamicsConfig>{"added_mass_sway_kg", &DynamicsConfig::added_mass_sway_kg, "kg",
                          kCoefficient, "−Y_v̇, sway added mass"},
    Field<DynamicsConfig>{"added_inertia_yaw_kgm2", &DynamicsConfig::added_inertia_yaw_kgm2,
                          "kg·m²", kCoefficient, "−N_ṙ, yaw added inertia"},
    Field<DynamicsConfig>{"damping_surge_linear", &DynamicsConfig::damping_surge_linear, "N·s/m",
                          kCoefficient, "−X_u, linear surge damping"},
    Field<DynamicsConfig>{"damping_sway_linear", &DynamicsConfig::damping_sway_linear, "N·s/m",
                          kCoefficient, "−Y_v, linear sway damping"},
    Field<DynamicsConfig>{"damping_yaw_linear", &DynamicsConfig::damping_yaw_linear, "N·m·s/rad",
                          kCoefficient, "−N_r, linear yaw damping"},
    Field<DynamicsConfig>{"damping_surge_quadratic", &DynamicsConfig::damping_surge_quadratic,
                          "N·s²/m²", kCoefficient, "−X_u|u|, quadratic surge damping"},
    Field<DynamicsConfig>{"damping_sway_quadratic", &DynamicsConfig::damping_sway_quadratic,
                          "N·s²/m²", kCoefficient, "−Y_v|v|, quadratic sway damping"},
    Field<DynamicsConfig>{"damping_yaw_quadratic", &DynamicsConfig::damping_yaw_quadratic,
                          "N·m·s²/rad²", kCoefficient, "−N_r|r|, quadratic yaw damping"},
    Field<DynamicsConfig>{"thruster_x_m", &DynamicsConfig::thruster_x_m, "m", closed(0, 100),
                          "|x| of the four horizontal thrusters (body frame, x forward)"},
    Field<DynamicsConfig>{"thruster_y_m", &DynamicsConfig::thruster_y_m, "m", closed(0, 100),
                          "|y| of the four horizontal thrusters"},
    Field<DynamicsConfig>{"thruster_angle_rad", &DynamicsConfig::thruster_angle_rad, "rad",
                          open(0, kPi / 2.0),
                          "angle of each thruster's axis to the surge axis (vectored layout)"},
    Field<DynamicsConfig>{"thrust_forward_max_n", &DynamicsConfig::thrust_forward_max_n, "N",
                          above_up_to(0, 1e6), "largest forward force of one thruster"},
    Field<DynamicsConfig>{"thrust_reverse_max_n", &DynamicsConfig::thrust_reverse_max_n, "N",
                          above_up_to(0, 1e6), "largest reverse force of one thruster"},
    Field<DynamicsConfig>{"thruster_time_constant_s", &DynamicsConfig::thruster_time_constant_s,
                          "s", closed(1e-4, 1e3),
                          "first-order lag of each thruster's force behind its command"},
    Field<DynamicsConfig>{"yaw_rate_time_constant_s", &DynamicsConfig::yaw_rate_time_constant_s,
                          "s", closed(1e-4, 1e3),
                          "inner loop: time constant of the yaw rate's response to a command"},
    Field<DynamicsConfig>{"surge_time_constant_s", &DynamicsConfig::surge_time_constant_s, "s",
                          closed(1e-4, 1e3),
                          "inner loop: time constant of the surge speed's return to "
                          "auv.speed_mps"},
    Field<DynamicsConfig>{"hold_sway",
                          &DynamicsConfig::hold_sway,
                          "",
                          {},
                          "the inner loop also drives the sway speed to 0 (velocity feedback, "
                          "e.g. a DVL); false: sway is free and the hull slips out of turns"},
    Field<DynamicsConfig>{"sway_time_constant_s", &DynamicsConfig::sway_time_constant_s, "s",
                          closed(1e-4, 1e3), "inner loop, hold_sway: time constant of sway"},
    Field<DynamicsConfig>{"autopilot_period_s", &DynamicsConfig::autopilot_period_s, "s",
                          closed(1e-6, 10),
                          "the inner loop computes its thrust commands once per period and holds "
                          "them (a digital autopilot); a physics step is cut into ⌈Δt / this⌉ "
                          "equal periods"},
    Field<DynamicsConfig>{"integration_steps", &DynamicsConfig::integration_steps, "steps",
                          closed(1, 10000),
                          "classical Runge–Kutta steps per autopilot period (the thrusters' lag "
                          "is integrated exactly)"},
    Field<DynamicsConfig>{"failed_thruster_auv", &DynamicsConfig::failed_thruster_auv, "AUV",
                          closed(0, 1e6),
                          "1-based AUV one of whose thrusters gives no force (its autopilot "
                          "does not know); 0 = none"},
    Field<DynamicsConfig>{"failed_thruster", &DynamicsConfig::failed_thruster, "thruster",
                          closed(1, 4),
                          "which thruster fails: 1 front-left, 2 front-right, 3 rear-left, 4 "
                          "rear-right"},
};
const Schema<DynamicsConfig> kDynamicsSchema{kDynamicsFields};

const std::array kAuvFields{
    Field<AuvConfig>{"model",
                     enum_member<&AuvConfig::model, kVehicleModels>(),
                     "",
                     {},
                     "vehicle model: kinematic (constant water speed, yaw rate obeyed at once) "
                     "or fossen-3dof (surge-sway-yaw dynamics with thrusters, [auv.dynamics]; "
                     "docs/model.md)"},
    Field<AuvConfig>{"starts_m", &AuvConfig::starts_m, "m", kPosition,
                     "one initial position per AUV: L = the number of starts", true,
                     "must list at least one [x, y] position"},
    Field<AuvConfig>{"speed_mps", &AuvConfig::speed_mps, "m/s", above_up_to(0, kMaxSpeedMps),
                     "constant water speed v"},
    Field<AuvConfig>{"yaw_rate_min_radps", &AuvConfig::yaw_rate_min_radps, "rad/s",
                     closed(-kMaxRateRadps, kMaxRateRadps), "ω_min, <= yaw_rate_max_radps"},
    Field<AuvConfig>{"yaw_rate_max_radps", &AuvConfig::yaw_rate_max_radps, "rad/s",
                     closed(-kMaxRateRadps, kMaxRateRadps), "ω_max"},
    Field<AuvConfig>{"heading_min_rad", &AuvConfig::heading_min_rad, "rad",
                     closed(-kMaxAngleRad, kMaxAngleRad),
                     "initial headings are uniform in [heading_min_rad, heading_max_rad]"},
    Field<AuvConfig>{"heading_max_rad", &AuvConfig::heading_max_rad, "rad",
                     closed(-kMaxAngleRad, kMaxAngleRad), ">= heading_min_rad"},
    Field<AuvConfig>{"safety_radius_m", &AuvConfig::safety_radius_m, "m", above_up_to(0, 1e3),
                     "r, the collision radius"},
    Field<AuvConfig>{"heading_bias_rad", &AuvConfig::heading_bias_rad, "rad", closed(-kPi, kPi),
                     "heading-sensor bias: every AUV perceives its heading as the true one plus "
                     "this"},
    Field<AuvConfig>{"surge",
                     enum_member<&AuvConfig::surge, kSurgeControls>(),
                     "",
                     {},
                     "held (every AUV at speed_mps; the action is the yaw rate) or commanded "
                     "(the action is [yaw rate, surge speed]; docs/model.md#commanded-surge)"},
    Field<AuvConfig>{"surge_min_mps", &AuvConfig::surge_min_mps, "m/s", closed(0, kMaxSpeedMps),
                     "commanded surge: the slowest surge speed an action asks for, <= speed_mps"},
    Field<AuvConfig>{"surge_max_mps", &AuvConfig::surge_max_mps, "m/s", closed(0, kMaxSpeedMps),
                     "commanded surge: the fastest, >= speed_mps and > surge_min_mps"},
};
const std::array kAuvTables{
    config_detail::table_of<&AuvConfig::dynamics, kDynamicsSchema>("dynamics"),
};
const Schema<AuvConfig> kAuvSchema{kAuvFields, kAuvTables};

const std::array kObstacleFields{
    Field<Obstacle>{"centre_m", &Obstacle::centre_m, "m", kPosition,
                    "q_b at t = 0, inside the arena", true},
    Field<Obstacle>{"radius_m", &Obstacle::radius_m, "m", kLength, "r_b", true},
    Field<Obstacle>{"velocity_mps", &Obstacle::velocity_mps, "m/s",
                    closed(-kMaxSpeedMps, kMaxSpeedMps),
                    "velocity of the centre: q_b(t) = q_b + velocity·t (it may leave the arena)"},
};
const Schema<Obstacle> kObstacleSchema{kObstacleFields};

constexpr config_detail::Bounds kRewardConstant = closed(-kMaxReward, kMaxReward);
constexpr config_detail::Bounds kRewardGain = closed(-kMaxRewardGain, kMaxRewardGain);

const std::array kRewardFields{
    Field<RewardConfig>{"mode",
                        enum_member<&RewardConfig::mode, kRewardModes>(),
                        "",
                        {},
                        "every agent gets Eq. 15 (team), or its own share (individual)"},
    Field<RewardConfig>{"standoff_radius_m", &RewardConfig::standoff_radius_m, "m", kLength,
                        "r0, the radius of the tracking circle"},
    Field<RewardConfig>{"follow_a", &RewardConfig::follow_a, "1/m²", kRewardGain,
                        "a of Eq. 12 (sign: docs/model.md, rewards)"},
    Field<RewardConfig>{"follow_c", &RewardConfig::follow_c, "-", kRewardGain, "c of Eq. 12"},
    Field<RewardConfig>{"collision_auv", &RewardConfig::collision_auv, "-", kRewardConstant,
                        "R_a of Eq. 13, per step in contact with another AUV"},
    Field<RewardConfig>{"collision_obstacle", &RewardConfig::collision_obstacle, "-",
                        kRewardConstant, "R_b of Eq. 13, per step in contact with an obstacle"},
    Field<RewardConfig>{"collision_target", &RewardConfig::collision_target, "-", kRewardConstant,
                        "per step in contact with the target"},
    Field<RewardConfig>{"formation_mu", &RewardConfig::formation_mu, "1/m", kRewardGain,
                        "μ of Eq. 14"},
    Field<RewardConfig>{"formation_distance_m", &RewardConfig::formation_distance_m, "m",
                        closed(0, kMaxLengthM), "d0 of Eq. 14; 0 = 2·r0·sin(π/L)"},
    Field<RewardConfig>{"weight_approach", &RewardConfig::weight_approach, "-", kRewardGain,
                        "weight of R1 in Eq. 15"},
    Field<RewardConfig>{"weight_follow", &RewardConfig::weight_follow, "-", kRewardGain,
                        "weight of R2 in Eq. 15"},
    Field<RewardConfig>{"weight_collision", &RewardConfig::weight_collision, "-", kRewardGain,
                        "weight of R3 in Eq. 15"},
    Field<RewardConfig>{"weight_formation", &RewardConfig::weight_formation, "-", kRewardGain,
                        "weight of R4 in Eq. 15"},
};
const Schema<RewardConfig> kRewardSchema{kRewardFields};

const std::array kSuccessFields{
    Field<SuccessConfig>{"band_inner_m", &SuccessConfig::band_inner_m, "m", closed(0, kMaxLengthM),
                         "success: d_i in the open band (inner, outer)"},
    Field<SuccessConfig>{"band_outer_m", &SuccessConfig::band_outer_m, "m", closed(0, kMaxLengthM),
                         "> band_inner_m"},
};
const Schema<SuccessConfig> kSuccessSchema{kSuccessFields};

const std::array kObservationFields{
    Field<ObservationConfig>{"frame",
                             enum_member<&ObservationConfig::frame, kObservationFrames>(),
                             "",
                             {},
                             "relative vectors in the AUV's heading frame, or world axes"},
    Field<ObservationConfig>{"position_scale_m", &ObservationConfig::position_scale_m, "m",
                             closed(1e-3, kMaxLengthM), "relative positions are divided by this"},
    Field<ObservationConfig>{"guidance",
                             enum_member<&ObservationConfig::guidance, kGuidanceObservations>(),
                             "",
                             {},
                             "the guidance-field direction as 2 extra elements"},
    Field<ObservationConfig>{"arena_edge",
                             &ObservationConfig::arena_edge,
                             "",
                             {},
                             "the nearest arena edge (outward normal, clearance) as 3 extra "
                             "elements"},
    Field<ObservationConfig>{"nearest_obstacles", &ObservationConfig::nearest_obstacles,
                             "obstacles", closed(0, 64),
                             "0 = every obstacle in order; K = the K nearest by clearance, "
                             "nearest first, absent ones marked (any number of obstacles)"},
};
const Schema<ObservationConfig> kObservationSchema{kObservationFields};

const std::array kSensingFields{
    Field<SensingConfig>{"mode",
                         enum_member<&SensingConfig::mode, kSensingModes>(),
                         "",
                         {},
                         "exact target state (perfect), or noisy sonar range and bearing, or "
                         "range only, fused by the estimator"},
    Field<SensingConfig>{"range_sigma_m", &SensingConfig::range_sigma_m, "m", closed(0, 1e3),
                         "σ_r, standard deviation of the range noise"},
    Field<SensingConfig>{"bearing_sigma_rad", &SensingConfig::bearing_sigma_rad, "rad",
                         closed(0, kPi), "σ_b, standard deviation of the bearing noise"},
    Field<SensingConfig>{"max_range_m", &SensingConfig::max_range_m, "m", kLength,
                         "no detection beyond this range"},
    Field<SensingConfig>{"detection_probability", &SensingConfig::detection_probability, "-",
                         closed(0, 1), "probability that a measurement within range is made"},
    Field<SensingConfig>{"measurement_period_s", &SensingConfig::measurement_period_s, "s",
                         above_up_to(0, 1e6),
                         "each AUV measures every period, from t = 0; a multiple of the decision "
                         "interval"},
    Field<SensingConfig>{"sharing_delay_s", &SensingConfig::sharing_delay_s, "s", closed(0, 1e6),
                         "measurements reach the team's estimator this much later; a multiple of "
                         "the decision interval"},
    Field<SensingConfig>{"estimator",
                         enum_member<&SensingConfig::estimator, kTargetEstimators>(),
                         "",
                         {},
                         "constant-velocity EKF, or particle filter"},
    Field<SensingConfig>{"process_noise_m2ps3", &SensingConfig::process_noise_m2ps3, "m²/s³",
                         closed(0, 1e3),
                         "q, spectral density of the white acceleration of the constant-velocity "
                         "target model"},
    Field<SensingConfig>{"particles", &SensingConfig::particles, "particles", closed(10, 1e6),
                         "size of the particle filter"},
    Field<SensingConfig>{"prior_mean_m", &SensingConfig::prior_mean_m, "m", kPosition,
                         "mean of the Gaussian prior of the target position at t = 0"},
    Field<SensingConfig>{"prior_position_sigma_m", &SensingConfig::prior_position_sigma_m, "m",
                         kLength, "standard deviation of that prior, per axis"},
    Field<SensingConfig>{"prior_velocity_sigma_mps", &SensingConfig::prior_velocity_sigma_mps,
                         "m/s", above_up_to(0, kMaxSpeedMps),
                         "standard deviation of the zero-mean prior of the target velocity, per "
                         "axis"},
};
const Schema<SensingConfig> kSensingSchema{kSensingFields};

const std::array kMpcFields{
    Field<MpcConfig>{"horizon_decisions", &MpcConfig::horizon_decisions, "decisions",
                     closed(1, 500), "H, decisions planned ahead at every decision"},
    Field<MpcConfig>{"samples", &MpcConfig::samples, "sequences", closed(1, 100000),
                     "K, yaw-rate sequences sampled per iteration"},
    Field<MpcConfig>{"iterations", &MpcConfig::iterations, "rounds", closed(1, 100),
                     "sampling rounds per decision, each around the previous round's weighted "
                     "mean"},
    Field<MpcConfig>{"threads", &MpcConfig::threads, "threads", closed(1, 64),
                     "threads sharing a round's rollouts; the noise is drawn and the plans "
                     "compared in sample order, so the plan does not depend on it"},
    Field<MpcConfig>{"noise_radps", &MpcConfig::noise_radps, "rad/s", closed(0, 100),
                     "σ, standard deviation of the sampled yaw-rate perturbations (each sample "
                     "clipped to [ω_min, ω_max])"},
    Field<MpcConfig>{"temperature", &MpcConfig::temperature, "-", above_up_to(0, 1e6),
                     "λ of the weights exp(−(S − S_min)/(λ·(S_mean − S_min))) of the samples' "
                     "costs S"},
    Field<MpcConfig>{"discount", &MpcConfig::discount, "-", above_up_to(0, 1),
                     "γ, decision k of the horizon weighs γ^k"},
    Field<MpcConfig>{"guidance_candidates",
                     &MpcConfig::guidance_candidates,
                     "",
                     {},
                     "the lgvf and lgvf-current plans (their closed loop on the planning model) "
                     "are candidates beside the samples"},
    Field<MpcConfig>{"oracle_substeps", &MpcConfig::oracle_substeps, "steps", closed(0, 1000),
                     "mpc-oracle's physics steps per planned decision (its model is the world "
                     "integrated with these); 0 = time.substeps_per_decision, the world's own "
                     "integration"},
    Field<MpcConfig>{"current_forecast",
                     enum_member<&MpcConfig::current_forecast, kMpcCurrentForecasts>(),
                     "",
                     {},
                     "mpc's current over the horizon: each AUV's measurement now held, or that "
                     "plus the team's fitted current gradient (mpc-oracle knows the field)"},
    Field<MpcConfig>{"current_history_decisions", &MpcConfig::current_history_decisions,
                     "decisions", closed(1, 1000),
                     "decisions of the team's current measurements the gradient is fitted to"},
    Field<MpcConfig>{"weight_outside_band", &MpcConfig::weight_outside_band, "-", closed(0, 1e9),
                     "cost per AUV and decision with d_i outside the success band"},
    Field<MpcConfig>{"weight_distance", &MpcConfig::weight_distance, "-", closed(0, 1e9),
                     "× Huber((d_i − r0)/w) per AUV and decision (w = half the band's width; "
                     "quadratic within the band, linear beyond)"},
    Field<MpcConfig>{"weight_spacing", &MpcConfig::weight_spacing, "-", closed(0, 1e9),
                     "× Σ ((gap − 2π/L)/(2π/L))²/L over the L phase gaps around the target, per "
                     "decision"},
    Field<MpcConfig>{"weight_contact", &MpcConfig::weight_contact, "-", closed(0, 1e9),
                     "cost per AUV and decision in contact with an AUV, the target, an obstacle "
                     "or land"},
    Field<MpcConfig>{"weight_clearance", &MpcConfig::weight_clearance, "-", closed(0, 1e9),
                     "× ((m − c)/m)² per AUV, decision and surface (AUV, target, obstacle, "
                     "land, arena edge) at a clearance c below the margin m"},
    Field<MpcConfig>{"clearance_margin_m", &MpcConfig::clearance_margin_m, "m", kLength,
                     "m, the clearance below which weight_clearance applies"},
    Field<MpcConfig>{"weight_arena_exit", &MpcConfig::weight_arena_exit, "-", closed(0, 1e12),
                     "cost of a plan that leaves the arena (the episode would end), plus every "
                     "later decision counted outside the band"},
    Field<MpcConfig>{"terminal_weight", &MpcConfig::terminal_weight, "-", closed(0, 1e6),
                     "the last planned decision's band, distance and spacing terms count 1 + "
                     "this"},
};
const Schema<MpcConfig> kMpcSchema{kMpcFields};

const std::array kScenarioFields{
    Field<Scenario>{"name", &Scenario::name, "", {}, "the scenario's name"},
    Field<Scenario>{"description", &Scenario::description, "", {}, "one line about it"},
    Field<Scenario>{"terminate_on_collision",
                    &Scenario::terminate_on_collision,
                    "",
                    {},
                    "a collision ends the episode (false: penalised every step)"},
};
const std::array kScenarioTables{
    config_detail::table_of<&Scenario::time, kTimeSchema>("time"),
    config_detail::self_table<Scenario, kArenaSchema>("arena"),
    config_detail::table_of<&Scenario::current, kCurrentSchema>("current"),
    config_detail::table_of<&Scenario::target, kTargetSchema>("target"),
    config_detail::table_of<&Scenario::auv, kAuvSchema>("auv"),
    config_detail::array_of<&Scenario::obstacles, kObstacleSchema>("obstacle"),
    config_detail::table_of<&Scenario::reward, kRewardSchema>("reward"),
    config_detail::table_of<&Scenario::success, kSuccessSchema>("success"),
    config_detail::table_of<&Scenario::observation, kObservationSchema>("observation"),
    config_detail::table_of<&Scenario::sensing, kSensingSchema>("sensing"),
    config_detail::table_of<&Scenario::mpc, kMpcSchema>("mpc"),
};
const Schema<Scenario> kScenarioSchema{kScenarioFields, kScenarioTables};

}  // namespace

namespace config_detail {

std::vector<KeyInfo> scenario_keys(const Scenario& values) {
  std::vector<KeyInfo> keys;
  describe_schema(keys, "", false, kScenarioSchema, values);
  return keys;
}

Scenario read_scenario_table(TableReader& root) {
  Scenario s;
  read_schema(root, kScenarioSchema, s);
  return s;
}

// The relations of the [sensing] keys; only a sensing scenario (mode != "perfect") is held to
// them, so that the perfect default never depends on the time keys.
void check_sensing(const Scenario& s, const Checker& check) {
  const SensingConfig& sensing = s.sensing;
  if (sensing.mode == SensingMode::kPerfect) return;
  const double decision = s.decision_dt_s();
  const auto check_multiple = [&](std::string_view key, double value, bool zero_allowed) {
    const double ratio = value / decision;
    const double whole = std::round(ratio);
    if ((whole < 1.0 && !(zero_allowed && value == 0.0)) ||
        std::abs(ratio - whole) > 1e-9 * std::max(1.0, ratio)) {
      check.fail_at({key, "time.physics_dt_s", "time.substeps_per_decision"}, key,
                    fmt::format("must be a{} multiple of the decision interval "
                                "time.physics_dt_s * time.substeps_per_decision = {} s (got {})",
                                zero_allowed ? " whole" : " positive whole", decision, value));
    }
  };
  check_multiple("sensing.measurement_period_s", sensing.measurement_period_s, false);
  check_multiple("sensing.sharing_delay_s", sensing.sharing_delay_s, true);
  if (sensing.estimator == TargetEstimatorKind::kParticle) {
    if (!(sensing.range_sigma_m > 0.0)) {
      check.fail_at({"sensing.range_sigma_m", "sensing.estimator"}, "sensing.range_sigma_m",
                    "must be > 0 with the particle estimator (its likelihood needs noise)");
    }
    if (sensing.mode == SensingMode::kRangeBearing && !(sensing.bearing_sigma_rad > 0.0)) {
      check.fail_at({"sensing.bearing_sigma_rad", "sensing.estimator"}, "sensing.bearing_sigma_rad",
                    "must be > 0 with the particle estimator (its likelihood needs noise)");
    }
  }
}

// The relations of [auv.dynamics] with the rest of the scenario (fossen-3dof only): the current
// acts through the relative velocity, so the drag coupling does not apply; the thrusters must
// hold auv.speed_mps against the damping and reach ω_max and ω_min in steady turning
// (necessary conditions: with the pseudo-inverse allocation a pure surge force X needs
// X/(4 cos α) from every thruster, a pure moment N needs N/(4a), a = x sin α + y cos α).
void check_dynamics(const Scenario& s, const Checker& check) {
  const AuvConfig& auv = s.auv;
  if (auv.model != VehicleModel::kFossen3Dof) return;
  const DynamicsConfig& d = auv.dynamics;
  if (s.current.coupling != CurrentCoupling::kAdvection) {
    check.fail_at({"current.coupling", "auv.model"}, "current.coupling",
                  "must be \"advection\" with auv.model = \"fossen-3dof\" (the current acts on "
                  "the hull through the relative velocity; the drag coupling of Eq. 6-8 is the "
                  "kinematic model's)");
  }
  if (d.failed_thruster_auv > s.num_auvs()) {
    check.fail("auv.dynamics.failed_thruster_auv",
               fmt::format("must be 0 or an AUV number in [1, {}] (got {})", s.num_auvs(),
                           d.failed_thruster_auv));
  }
  const double limit = std::min(d.thrust_forward_max_n, d.thrust_reverse_max_n);
  const double surge_max = 4.0 * std::cos(d.thruster_angle_rad) * limit;
  // The fastest surge speed the autopilot is asked for: speed_mps, or surge_max_mps when commanded.
  const double u = auv.max_commanded_speed_mps();
  const double surge_needed = (d.damping_surge_linear + d.damping_surge_quadratic * u) * u;
  if (surge_needed > surge_max) {
    check.fail_at(
        {"auv.speed_mps", "auv.surge_max_mps", "auv.dynamics.thrust_forward_max_n",
         "auv.dynamics.thrust_reverse_max_n"},
        auv.surge == SurgeControl::kCommanded ? "auv.surge_max_mps" : "auv.speed_mps",
        fmt::format("{:.4g} m/s needs {:.4g} N of surge thrust against the damping, more than the "
                    "thrusters give ({:.4g} N)",
                    u, surge_needed, surge_max));
  }
  const double arm = d.thruster_x_m * std::sin(d.thruster_angle_rad) +
                     d.thruster_y_m * std::cos(d.thruster_angle_rad);
  const double moment_max = 4.0 * arm * limit;
  const double rate = std::max(std::abs(auv.yaw_rate_min_radps), std::abs(auv.yaw_rate_max_radps));
  const double moment_needed = (d.damping_yaw_linear + d.damping_yaw_quadratic * rate) * rate;
  if (moment_needed > moment_max) {
    check.fail_at({"auv.yaw_rate_max_radps", "auv.yaw_rate_min_radps", "auv.dynamics.thruster_x_m",
                   "auv.dynamics.thruster_y_m"},
                  "auv.yaw_rate_max_radps",
                  fmt::format("|ω| = {:.4g} rad/s needs {:.4g} N·m of yaw moment against the "
                              "damping, more than the thrusters give ({:.4g} N·m)",
                              rate, moment_needed, moment_max));
  }
}

// The per-field checks, then the relations between keys and the geometry of the start.
void check_scenario(const Scenario& s, const Checker& check) {
  check_schema(check, "", kScenarioSchema, s);

  const AuvConfig& auv = s.auv;
  if (auv.yaw_rate_min_radps > auv.yaw_rate_max_radps) {
    check.fail_at({"auv.yaw_rate_min_radps", "auv.yaw_rate_max_radps"}, "auv.yaw_rate_min_radps",
                  fmt::format("must be <= auv.yaw_rate_max_radps (got {} > {})",
                              auv.yaw_rate_min_radps, auv.yaw_rate_max_radps));
  }
  if (auv.surge == SurgeControl::kCommanded) {
    if (!(auv.surge_min_mps < auv.surge_max_mps)) {
      check.fail_at({"auv.surge_min_mps", "auv.surge_max_mps"}, "auv.surge_min_mps",
                    fmt::format("must be < auv.surge_max_mps (got {} >= {})", auv.surge_min_mps,
                                auv.surge_max_mps));
    } else if (auv.speed_mps < auv.surge_min_mps || auv.speed_mps > auv.surge_max_mps) {
      check.fail_at({"auv.speed_mps", "auv.surge_min_mps", "auv.surge_max_mps"}, "auv.speed_mps",
                    fmt::format("must lie in [auv.surge_min_mps, auv.surge_max_mps] = [{}, {}] "
                                "with auv.surge = \"commanded\" (got {}): it is the start's "
                                "speed and the one the built-in controllers command",
                                auv.surge_min_mps, auv.surge_max_mps, auv.speed_mps));
    }
  }
  if (auv.heading_min_rad > auv.heading_max_rad) {
    check.fail_at({"auv.heading_min_rad", "auv.heading_max_rad"}, "auv.heading_min_rad",
                  fmt::format("must be <= auv.heading_max_rad (got {} > {})", auv.heading_min_rad,
                              auv.heading_max_rad));
  }
  if (!(s.success.band_inner_m < s.success.band_outer_m)) {
    check.fail_at({"success.band_inner_m", "success.band_outer_m"}, "success.band_inner_m",
                  fmt::format("must be < success.band_outer_m (got {} >= {})",
                              s.success.band_inner_m, s.success.band_outer_m));
  }
  check_sensing(s, check);
  check_dynamics(s, check);
  const TargetConfig& target = s.target;
  if (std::abs(s.current.origin_lon_lat_deg.y) > 89.0) {
    check.fail("current.origin_lon_lat_deg", fmt::format("latitude must be in [-89, 89] (got {})",
                                                         s.current.origin_lon_lat_deg.y));
  }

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

namespace {

double episode_duration_s(const Scenario& s) {
  return s.decision_dt_s() * static_cast<double>(s.time.max_decisions);
}

// source = "netcdf": makes current.file absolute (a relative path is taken from
// `base_directory`, the scenario file's folder, or else the working directory).
void resolve_current_file(Scenario& s, const std::filesystem::path& base_directory,
                          const Checker& check) {
  CurrentConfig& c = s.current;
  if (c.source != CurrentSource::kNetcdf) {
    if (!c.file.empty()) {
      check.fail("current.file",
                 "is set but current.source is \"analytic\" (set source = "
                 "\"netcdf\" to read it)");
    }
    if (!c.file_checksum.empty()) {
      check.fail("current.file_checksum", "is set but current.source is \"analytic\"");
    }
    return;
  }
  if (c.file.empty()) {
    check.fail_at({"current.source"}, "current.file",
                  "must name a NetCDF file when current.source = \"netcdf\"");
  }
  std::filesystem::path path(c.file);
  if (path.is_relative()) {
    path = base_directory.empty() ? std::filesystem::absolute(path) : base_directory / path;
  }
  c.file = path.lexically_normal().string();
}

// The grid of current.file (io/'s cache reads a file once per request) against the rest of the
// scenario: the reader checks coverage of the arena and the episode; here the checksum and the
// starts off land. With `fill_checksum`, an empty current.file_checksum is set to the file's.
std::shared_ptr<const CurrentGrid> checked_grid(Scenario& s, const Checker& check,
                                                bool fill_checksum) {
  const CurrentConfig& c = s.current;
  if (c.source != CurrentSource::kNetcdf) {
    if (!c.file.empty()) {
      check.fail("current.file",
                 "is set but current.source is \"analytic\" (set source = "
                 "\"netcdf\" to read it)");
    }
    return nullptr;
  }
  if (c.file.empty()) {
    check.fail("current.file", "must name a NetCDF file when current.source = \"netcdf\"");
  }
  std::shared_ptr<const CurrentGrid> grid;
  try {
    grid = load_current_grid(current_grid_request(s));
  } catch (const NetcdfError& e) {
    check.fail("current.file", e.what());
  }
  if (c.file_checksum.empty()) {
    if (fill_checksum) s.current.file_checksum = grid->checksum;
  } else if (c.file_checksum != grid->checksum) {
    check.fail("current.file_checksum",
               fmt::format("is {} but '{}' now has {}: the file changed since this scenario was "
                           "written (restore it, or remove the key to accept the new file)",
                           c.file_checksum, c.file, grid->checksum));
  }
  auto off_land = [&](std::string_view key, Vec2 p, double safety_radius) {
    for (const Vec2 node : grid->land_nodes) {
      const double distance = norm(p - node);
      if (distance < grid->land_radius_m + safety_radius) {
        check.fail(key, fmt::format("[{}, {}] is on land: {:.4g} m from the land node [{:.6g}, "
                                    "{:.6g}] of current.file, less than its radius {:.4g} m plus "
                                    "the safety radius",
                                    p.x, p.y, distance, node.x, node.y, grid->land_radius_m));
      }
    }
  };
  off_land("target.start_m", s.target.start_m, s.target.safety_radius_m);
  for (std::size_t i = 0; i < s.auv.starts_m.size(); ++i) {
    off_land(fmt::format("auv.starts_m[{}]", i), s.auv.starts_m[i], s.auv.safety_radius_m);
  }
  return grid;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API

Scenario parse_scenario(std::string_view toml_text, std::string_view source_name,
                        const std::filesystem::path& base_directory) {
  return scenario_from_table(parse_toml(toml_text, source_name), source_name, base_directory);
}

namespace {

// Reads and checks a whole scenario table (its `base` already resolved).
Scenario read_scenario_document(const toml::table& table, std::string_view source_name,
                                const std::filesystem::path& base_directory) {
  if (config_detail::table_is_distribution(table)) {
    return config_detail::read_distribution(table, source_name, base_directory);
  }
  SourceMap sources(source_name);
  TableReader root(table, "", table.source().begin, sources);
  Scenario scenario = config_detail::read_scenario_table(root);
  root.reject_unknown_keys();
  const Checker check(&sources);
  config_detail::check_scenario(scenario, check);
  resolve_current_file(scenario, base_directory, check);
  checked_grid(scenario, check, true);
  return scenario;
}

}  // namespace

void config_detail::finish_scenario(Scenario& scenario, const std::filesystem::path& base_directory,
                                    const Checker& check) {
  check_scenario(scenario, check);
  resolve_current_file(scenario, base_directory, check);
  checked_grid(scenario, check, true);
}

Scenario scenario_from_table(const toml::table& file_table, std::string_view source_name,
                             const std::filesystem::path& base_directory) {
  // Resolved only when there is a `base`: a copied table loses its nodes' source positions.
  if (file_table.contains("base")) {
    return read_scenario_document(with_base_resolved(file_table, source_name), source_name,
                                  base_directory);
  }
  return read_scenario_document(file_table, source_name, base_directory);
}

void validate_scenario(const Scenario& scenario) {
  config_detail::check_scenario(scenario, Checker(nullptr));
  Scenario copy = scenario;
  checked_grid(copy, Checker(nullptr), false);
}

GriddedCurrentRequest current_grid_request(const Scenario& s) {
  const CurrentConfig& c = s.current;
  GriddedCurrentRequest request;
  request.path = c.file;
  request.u_variable = c.u_variable;
  request.v_variable = c.v_variable;
  request.origin_lon_lat_deg = c.origin_lon_lat_deg;
  request.depth_index = c.depth_index;
  request.start_time = c.start_time;
  request.duration_s = episode_duration_s(s);
  request.arena_half_width_m = s.arena_half_width_m;
  request.max_bytes = static_cast<std::size_t>(std::max(c.max_memory_mib, 1)) << 20;
  return request;
}

std::shared_ptr<const CurrentGrid> load_scenario_grid(const Scenario& scenario) {
  if (scenario.current.source != CurrentSource::kNetcdf) return nullptr;
  Scenario copy = scenario;
  return checked_grid(copy, Checker(nullptr), false);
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
                        preset_name_or_path,
                        std::filesystem::absolute(preset_name_or_path).parent_path());
}

std::vector<std::string> vehicle_model_names() {
  std::vector<std::string> names;
  for (const auto& entry : kVehicleModels) names.emplace_back(entry.name);
  return names;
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
  toml::table resolved = config_detail::write_schema(kScenarioSchema, s);
  if (!s.distribution) return resolved;
  // A distribution is written as such, with the scenario's own observation and name (a
  // learner's observation settings, applied after reading, go with it).
  toml::table out = config_detail::distribution_table(*s.distribution);
  out.insert_or_assign("observation", *resolved["observation"].as_table());
  out.insert_or_assign("name", s.name);
  return out;
}

std::string scenario_keys_markdown() {
  const Scenario paper = load_scenario("paper");
  const std::vector<config_detail::KeyInfo> keys = config_detail::scenario_keys(paper);
  const std::array<config_detail::DefaultColumn, 1> columns{{{"paper", keys}}};
  return fmt::format(
             R"md(<!-- Generated by auvtrack::scenario_keys_markdown() from the field lists of
     src/config/scenario_loader.cpp: do not edit. Regenerate with
     AUVTRACK_UPDATE_DOCS=docs/reference build/auvtrack_tests --gtest_filter='ConfigKeyDocs.*' -->
# Scenario keys

The keys of a scenario file (`--scenario FILE`) and of the `[scenario]` table of a run
directory's `config.toml` (docs/scenario.md describes the files and presets). Every key is
optional except `auv.starts_m` and the keys marked required in `[[current.vortex]]` and
`[[obstacle]]`; an omitted key keeps the default of its struct (src/config/scenario.h). Integers
are accepted for floats, not the reverse; `[x, y]` is an array of two numbers, and its allowed
range holds for each of x and y. A value outside its allowed range, nan or inf is refused with
`file:line:column: key: must be in (0, 100] (got 1e+300)`.

`paper` is the value in the `paper` preset. `[[current.vortex]]` and `[[obstacle]]` are arrays
of tables of any length (the `paper` preset has {} and {}); for them the column shows the value an
omitted optional key takes.
)md",
             paper.current.vortices.size(), paper.obstacles.size()) +
         config_detail::keys_markdown(columns, "");
}

std::string scenario_to_toml(const Scenario& scenario) {
  return config_detail::format_toml(scenario_to_table(scenario));
}

}  // namespace auvtrack
