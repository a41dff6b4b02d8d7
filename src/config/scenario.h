// The scenario: everything that defines one tracking task, validated once and then
// treated as immutable (the MuJoCo mjModel of this project). Every field has its
// default here and its unit in the comment; docs/reference/scenario-keys.md lists the TOML keys
// with their ranges (generated from the field lists of scenario_loader.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/vec2.h"

namespace auvtrack {

// A scenario read as a distribution of instances (config/scenario_distribution.h).
class ScenarioDistribution;

// How the current moves a vehicle (docs/model.md, coupling).
enum class CurrentCoupling {
  kAdvection,  // ground velocity = own velocity + current (default)
  kDrag,       // ground velocity = own velocity + Δu, Δu = σ0·½ρAC_d‖u‖²·û (Eq. 6–8)
};

// A Lamb–Oseen vortex (Eq. 3–5), optionally drifting and diffusing beyond the paper.
struct Vortex {
  Vec2 centre_m{};              // q_v at t = 0 [m]
  double core_radius_m = 1.0;   // r_v at t = 0 [m]
  double strength_m2ps = 0.0;   // Ω_v, circulation [m²/s], positive = counter-clockwise
  Vec2 drift_mps{};             // velocity of the centre [m/s]; q_v(t) = q_v + drift·t
  double viscosity_m2ps = 0.0;  // ν; r_v(t)² = r_v² + 4νt with Ω conserved
};

// Constants of the Eq. 6–7 quadratic-drag coupling (used only when coupling = kDrag).
struct DragCouplingConfig {
  double water_density_kgpm3 = 1025.0;  // ρ [kg/m³]
  double drag_coefficient = 1.0;        // C_d [-]
  double reference_radius_m = 0.05;     // A = π·radius² [m]
  double gain_mps_per_n = 1.0;          // σ0 [(m/s)/N]
};

// The analytic flow beside the vortices (docs/currents.md).
enum class CurrentModel {
  kLambOseen,   // the vortices alone (the paper's)
  kDoubleGyre,  // plus the double gyre of Shadden, Lekien & Marsden (2005), sim/double_gyre.h
};

// The double gyre stretched onto the arena (sim/double_gyre.h, docs/currents.md#double-gyre).
struct DoubleGyreConfig {
  double amplitude_mps = 0.05;            // A: peak speed of the steady gyres (ε = 0) [m/s]
  double epsilon = 0.25;                  // ε: amplitude of the dividing line's oscillation [-]
  double angular_frequency_radps = 0.01;  // ω [rad/s]
};

// Where a gridded current comes from.
enum class CurrentSource {
  kAnalytic,  // none: the analytic model alone (default)
  kNetcdf,    // a NetCDF file, added to the analytic model (docs/currents.md)
};

struct CurrentConfig {
  CurrentCoupling coupling = CurrentCoupling::kAdvection;
  double scale = 1.0;     // the whole field (analytic and gridded) is multiplied by this [-]
  Vec2 background_mps{};  // uniform current added to the vortices [m/s]
  std::vector<Vortex> vortices;
  DragCouplingConfig drag;
  CurrentModel model = CurrentModel::kLambOseen;
  DoubleGyreConfig double_gyre;  // used when model = kDoubleGyre
  CurrentSource source = CurrentSource::kAnalytic;
  // source = kNetcdf (docs/currents.md): the file (made absolute by the loader, relative paths
  // against the scenario file's folder), the velocity variables ("" = found by standard name or
  // common name), the tangent-plane origin of lon/lat axes, the depth level and the file time of
  // the episode's t = 0 ("" = the file's first time).
  std::string file;
  std::string u_variable;
  std::string v_variable;
  Vec2 origin_lon_lat_deg{};  // [deg]
  int depth_index = 0;
  std::string start_time;
  // The content of `file` this scenario was made with, "crc32:<8 hex digits>" ("" = not yet
  // known: the loader fills it in when it reads the file, and refuses a file whose checksum
  // differs from a given one, so that a run folder never meets another file under the same
  // path).
  std::string file_checksum;
  // The most memory one load of `file` may take [MiB] (io/netcdf_current_reader.h).
  int max_memory_mib = 1024;  // kDefaultGridMemoryMib
};

enum class TargetMotion {
  kStraight,    // constant heading (the paper's)
  kRandomTurn,  // every turn_interval_s draws a yaw rate uniform in ±max_turn_rate
  kEvasive,     // turns at max_turn_rate away from the nearest AUV inside evasive_range
};

struct TargetConfig {
  Vec2 start_m{};                  // initial position [m]
  double speed_mps = 0.01;         // constant water speed [m/s]
  double heading_rad = 0.9 * kPi;  // initial heading [rad], from +x counter-clockwise
  TargetMotion motion = TargetMotion::kStraight;
  double max_turn_rate_radps = 0.05;  // |yaw rate| bound for random-turn and evasive [rad/s]
  double turn_interval_s = 50.0;      // random-turn: time between new yaw rates [s]
  double evasive_range_m = 5.0;       // evasive: reacts to AUVs closer than this [m]
  double safety_radius_m = 0.05;      // collision radius [m]
};

// How an AUV moves by its own means through the water: the vehicle models of sim/ (one file
// each, stepped by the world through the interface of sim/vehicle_model.h).
enum class VehicleModel {
  kKinematic,   // the paper's unicycle: constant water speed, the yaw rate obeyed at once
  kFossen3Dof,  // surge–sway–yaw rigid body with added mass, damping and thrusters (sim/fossen)
};

// What sets an AUV's surge speed through the water (docs/model.md#commanded-surge).
enum class SurgeControl {
  kHeld,       // held at auv.speed_mps: each agent's action is its yaw rate (the paper's)
  kCommanded,  // commanded: each agent's action is (yaw rate, surge speed in [surge_min,
               // surge_max])
};

// The published vehicles whose numbers [auv.dynamics] starts from (docs/model.md#vehicle-dynamics).
enum class VehiclePreset {
  kBlueRov2,  // Blue Robotics BlueROV2 (Heavy configuration): von Benzon et al. (2022), Table A1
};

// [auv.dynamics]: the fossen-3dof model (sim/fossen_vehicle.h, docs/model.md#vehicle-dynamics).
// The defaults are the BlueROV2's as identified by von Benzon et al. (2022). Damping and added-mass
// coefficients are given as positive magnitudes (X_u̇ = −added_mass_surge_kg, X_u =
// −damping_surge_linear, ...). The four horizontal thrusters sit at (±thruster_x, ±thruster_y),
// each at thruster_angle to the surge axis (the BlueROV2's vectored layout). The inner loop (the
// vehicle's autopilot) tracks the commanded yaw rate and the surge speed auv.speed_mps through the
// water with first-order reference responses of the given time constants, by feedback linearisation
// of the model.
struct DynamicsConfig {
  VehiclePreset vehicle = VehiclePreset::kBlueRov2;
  double mass_kg = 13.5;                   // m [kg]
  double inertia_z_kgm2 = 0.37;            // I_z [kg·m²]
  double added_mass_surge_kg = 6.36;       // −X_u̇ [kg]
  double added_mass_sway_kg = 7.12;        // −Y_v̇ [kg]
  double added_inertia_yaw_kgm2 = 0.222;   // −N_ṙ [kg·m²]
  double damping_surge_linear = 13.7;      // −X_u [N·s/m]
  double damping_sway_linear = 0.0;        // −Y_v [N·s/m]
  double damping_yaw_linear = 0.0;         // −N_r [N·m·s/rad]
  double damping_surge_quadratic = 141.0;  // −X_u|u| [N·s²/m²]
  double damping_sway_quadratic = 217.0;   // −Y_v|v| [N·s²/m²]
  double damping_yaw_quadratic = 1.5;      // −N_r|r| [N·m·s²/rad²]
  double thruster_x_m = 0.156;             // |x| of the horizontal thrusters [m]
  double thruster_y_m = 0.111;             // |y| of the horizontal thrusters [m]
  double thruster_angle_rad = kPi / 4.0;   // angle of each thruster's axis to the surge axis
  double thrust_forward_max_n = 30.4;      // per thruster, forward [N]
  double thrust_reverse_max_n = 30.4;      // per thruster, reverse [N]
  double thruster_time_constant_s = 0.1;   // first-order lag of each thruster's force [s]
  double yaw_rate_time_constant_s = 0.5;   // inner loop: yaw-rate reference response [s]
  double surge_time_constant_s = 1.0;      // inner loop: surge-speed reference response [s]
  bool hold_sway = true;                   // the inner loop also holds sway at 0 (DVL feedback)
  double sway_time_constant_s = 1.0;       // its reference response [s]
  double autopilot_period_s = 0.1;         // the inner loop's sampling period [s]
  int integration_steps = 2;               // Runge–Kutta steps per autopilot period [-]
  int failed_thruster_auv = 0;             // 1-based AUV whose thruster gives no force; 0 none
  int failed_thruster = 1;                 // which of its four (1–4) [-]
};

struct AuvConfig {
  VehicleModel model = VehicleModel::kKinematic;
  std::vector<Vec2> starts_m;              // one initial position per AUV [m]; L = size
  double speed_mps = 0.1;                  // constant water speed v [m/s]
  double yaw_rate_min_radps = -kPi / 3.0;  // ω_min [rad/s]
  double yaw_rate_max_radps = kPi / 3.0;   // ω_max [rad/s]
  double heading_min_rad = kPi;            // initial heading drawn uniform in
  double heading_max_rad = 1.5 * kPi;      //   [heading_min, heading_max] [rad]
  double safety_radius_m = 0.05;           // r [m]
  // What each AUV's heading sensor reads is the true heading plus this: everything a policy
  // perceives of its own heading (observations, guidance inputs) carries it [rad].
  double heading_bias_rad = 0.0;
  // Held surge: every AUV moves through the water at speed_mps. Commanded: each agent's action
  // is (ω, u_c), u_c ∈ [surge_min_mps, surge_max_mps] the surge speed through the water the
  // vehicle is asked for (the kinematic model obeys it at once, fossen-3dof's inner loop tracks
  // it); speed_mps is then the speed of the start and the one the built-in controllers command.
  SurgeControl surge = SurgeControl::kHeld;
  double surge_min_mps = 0.0;  // [m/s], <= speed_mps
  double surge_max_mps = 0.2;  // [m/s], >= speed_mps
  DynamicsConfig dynamics;     // model = kFossen3Dof

  // Numbers per agent in an action: 1 (ω) with held surge, 2 (ω, u_c) with commanded surge.
  int action_size() const { return surge == SurgeControl::kCommanded ? 2 : 1; }
  // Bounds of action element `dim` (0 = ω [rad/s], 1 = u_c [m/s]).
  double action_low(int dim) const { return dim == 0 ? yaw_rate_min_radps : surge_min_mps; }
  double action_high(int dim) const { return dim == 0 ? yaw_rate_max_radps : surge_max_mps; }
  // The fastest the AUV is asked to move through the water [m/s].
  double max_commanded_speed_mps() const {
    return surge == SurgeControl::kCommanded ? std::max(std::abs(speed_mps), surge_max_mps)
                                             : std::abs(speed_mps);
  }
};

// A circular obstacle, fixed by default; a moving one keeps its velocity (it is not pushed by
// the current or by contacts).
struct Obstacle {
  Vec2 centre_m{};        // q_b at t = 0 [m]
  double radius_m = 1.0;  // r_b [m]
  Vec2 velocity_mps{};    // of the centre [m/s]; q_b(t) = q_b + velocity·t
  // q_b(t) [m]; exactly centre_m for a fixed obstacle (x + 0·t is x).
  Vec2 centre_at(double time_s) const { return centre_m + time_s * velocity_mps; }
};

enum class RewardMode {
  kTeam,        // every agent gets R(t) of Eq. 15 (the paper's)
  kIndividual,  // agent i gets −d_i + R2_i + R3_i + ½Σ_j R4_ij: its share, Σ shares = Eq. 15
};

// Eq. 11–15 with the readings of docs/model.md (rewards).
struct RewardConfig {
  RewardMode mode = RewardMode::kTeam;
  double standoff_radius_m = 2.0;     // r0 [m]
  double follow_a = 6.0;              // a of Eq. 12 [1/m²]: +6, not Table I's −6 (docs/model.md)
  double follow_c = -25.0;            // c of Eq. 12 [-]
  double collision_auv = -5.0;        // R_a of Eq. 13, per step in contact [-]
  double collision_obstacle = -9.0;   // R_b of Eq. 13 [-]
  double collision_target = -5.0;     // AUV–target contact [-] (docs/model.md, vehicles)
  double formation_mu = 0.1;          // μ of Eq. 14 [1/m]
  double formation_distance_m = 0.0;  // d0 [m]; 0 = 2·r0·sin(π/L) (√3·r0 for L = 3)
  // Weights of R1..R4 in the sum (1 = the paper's Eq. 15).
  double weight_approach = 1.0;
  double weight_follow = 1.0;
  double weight_collision = 1.0;
  double weight_formation = 1.0;
};

// Success metric of Section IV (docs/model.md, metrics): d_i in the open band (inner, outer).
struct SuccessConfig {
  double band_inner_m = 1.8;
  double band_outer_m = 2.2;
};

struct TimeConfig {
  double physics_dt_s = 0.1;       // ΔT [s]
  int substeps_per_decision = 10;  // physics steps an action is held (docs/model.md, time scale)
  int max_decisions = 2000;        // episode length in decisions (truncation)
};

enum class ObservationFrame {
  kBody,   // relative vectors rotated into the AUV's heading frame (default)
  kWorld,  // relative vectors in world axes
};

// An optional guidance feature in each AUV's own observation block: the unit direction of
// the Lyapunov guidance vector field around the target (radius r0, env/guidance_field.h) at
// the AUV, in the observation frame. On the standoff circle it is the orbit tangent; far
// away it points at the target. It tells a policy which heading the geometry asks for.
enum class GuidanceObservation {
  kOff,               // not observed (the paper's observation, docs/model.md)
  kCounterClockwise,  // field of a counter-clockwise orbit
  kClockwise,         // field of a clockwise orbit
  // Starts counter-clockwise; the team's direction flips whenever the orbit heads into the
  // arena edge (orbit_direction_at_edge, env/guidance_field.h, with kDefaultReverseDistanceM
  // = 0.8 m: the lgvf controller's rule), checked after every decision.
  kReversing,
  // "reversing", bent around the obstacles and the arena edges and pushed away from AUVs
  // closer than 0.4 m (bend_around_obstacles_and_edges, repel_from_auvs with their defaults,
  // env/guidance_field.h: the lgvf controller's avoidance, without its current compensation
  // or spacing).
  kReversingAvoiding,
};

struct ObservationConfig {
  ObservationFrame frame = ObservationFrame::kBody;
  double position_scale_m = 20.0;  // relative positions are divided by this [m]
  GuidanceObservation guidance = GuidanceObservation::kOff;  // 2 extra elements when on
  // The nearest arena edge (leaving ends the episode, docs/model.md): its outward unit normal in
  // the observation frame and the AUV's clearance to it, 3 extra elements when on.
  bool arena_edge = false;
  // How many obstacles each AUV observes: 0 = every obstacle of the scenario in its order (the
  // paper's; the size then depends on the number of obstacles), K >= 1 = the K nearest by
  // clearance, nearest first, a missing one written as absent (so that one policy runs on any
  // number of obstacles).
  int nearest_obstacles = 0;
};

// ---------------------------------------------------------------------------------------------
// Sensing (docs/model.md#sensing): how the AUVs know where the target is.

enum class SensingMode {
  kPerfect,       // every AUV observes the target's exact state (the paper's)
  kRangeBearing,  // sonar range and bearing, noisy, shared by the team, fused by an estimator
  kRangeOnly,     // sonar range only (an acoustic ranging modem)
};

enum class TargetEstimatorKind {
  kEkf,       // constant-velocity (iterated) extended Kalman filter
  kParticle,  // regularised particle filter with systematic resampling
};

// Each AUV measures the target every measurement period; the team shares the measurements, which
// reach the estimator sharing_delay_s later. The estimator's constant-velocity model has white
// acceleration noise of spectral density q per axis. Nothing here is used in kPerfect mode.
struct SensingConfig {
  SensingMode mode = SensingMode::kPerfect;
  double range_sigma_m = 0.1;          // σ_r, range noise standard deviation [m]
  double bearing_sigma_rad = 0.02;     // σ_b, bearing noise standard deviation [rad]
  double max_range_m = 15.0;           // no detection beyond this range [m]
  double detection_probability = 1.0;  // P_D of each measurement within range [-]
  double measurement_period_s = 1.0;   // a multiple of the decision interval [s]
  double sharing_delay_s = 0.0;        // a multiple of the decision interval [s]
  TargetEstimatorKind estimator = TargetEstimatorKind::kEkf;
  double process_noise_m2ps3 = 1e-6;       // q [m²/s³]
  int particles = 2000;                    // particle filter size [-]
  Vec2 prior_mean_m{};                     // mean of the Gaussian prior of the position [m]
  double prior_position_sigma_m = 10.0;    // its standard deviation per axis [m]
  double prior_velocity_sigma_mps = 0.05;  // prior of the velocity: N(0, σ²) per axis [m/s]
};

// The receding-horizon planners "mpc" and "mpc-oracle" (control/mpc.h, docs/control.md): the
// sampled search, the horizon and the weights of the cost. Not part of the task: the
// environment, the learners and the other policies ignore this table.
enum class MpcCurrentForecast {
  kConstant,  // each AUV's current measured now, held over the horizon
  kGradient,  // that, plus the team's fitted current gradient (recent measurements)
};

struct MpcConfig {
  int horizon_decisions = 40;       // decisions planned ahead [-]
  int samples = 40;                 // sampled yaw-rate sequences per iteration [-]
  int iterations = 2;               // sampling rounds per decision, each around the last mean [-]
  int threads = 1;                  // planner threads for the rollouts (the plan is the same) [-]
  double noise_radps = 0.35;        // σ of the sampled yaw-rate perturbations [rad/s]
  double temperature = 0.5;         // λ of the weights, relative to the costs' spread [-]
  double discount = 0.97;           // γ per decision of the horizon [-]
  bool guidance_candidates = true;  // the lgvf and lgvf-current plans are candidates
  int oracle_substeps = 2;  // mpc-oracle's physics steps per planned decision; 0 = the scenario's
  MpcCurrentForecast current_forecast = MpcCurrentForecast::kGradient;  // mpc only
  int current_history_decisions = 5;  // decisions of measurements the gradient fit uses [-]
  double weight_outside_band = 1.0;   // per AUV and decision outside the success band [-]
  double weight_distance = 0.1;      // × Huber((d_i − r0)/half band width) per AUV, decision [-]
  double weight_spacing = 1.0;       // × Σ ((gap − 2π/L)/(2π/L))²/L per decision [-]
  double weight_contact = 200.0;     // per AUV and decision in contact with anything [-]
  double weight_clearance = 5.0;     // × ((margin − clearance)/margin)² per close surface [-]
  double clearance_margin_m = 0.15;  // clearance below which weight_clearance applies [m]
  double weight_arena_exit = 5000.0;  // once, when the plan leaves the arena [-]
  double terminal_weight = 5.0;  // the last decision's band and spacing terms count 1 + this [-]
};

struct Scenario {
  std::string name = "custom";
  std::string description;
  TimeConfig time;
  double arena_half_width_m = 20.0;  // arena is the square |x|, |y| ≤ half width [m]
  CurrentConfig current;
  TargetConfig target;
  AuvConfig auv;
  std::vector<Obstacle> obstacles;
  RewardConfig reward;
  SuccessConfig success;
  bool terminate_on_collision = false;  // collisions are penalised, not terminal (docs/model.md)
  ObservationConfig observation;
  SensingConfig sensing;
  MpcConfig mpc;
  // Non-null when the scenario is a distribution of instances (config/scenario_distribution.h):
  // the fields above then hold its nominal instance, and each episode draws its own.
  std::shared_ptr<const ScenarioDistribution> distribution;

  int num_auvs() const { return static_cast<int>(auv.starts_m.size()); }
  double decision_dt_s() const { return time.physics_dt_s * time.substeps_per_decision; }
  // d0 actually used: the configured one, or 2·r0·sin(π/L).
  double formation_distance() const;
};

}  // namespace auvtrack
