#include "config/presets.h"

#include <array>

namespace auvtrack {
namespace {

// Table I and Section IV of the paper with the readings of /work/shared/paper/NOTES.md. This text
// doubles as the reference for the file schema: every key is listed with its unit.
constexpr std::string_view kPaper =
    R"toml(# The paper's scenario (Table I, Section IV) with the NOTES §1 time scale.
name = "paper"
description = "Table I / Section IV with NOTES §1 time scale: decisions every 1 s, 2000 s episodes"
terminate_on_collision = false  # NOTES §4: collisions are penalised every step, not terminal

[time]
physics_dt_s = 0.1           # ΔT, physics integration step [s], > 0
substeps_per_decision = 10   # physics steps an action is held (integer, >= 1): decisions every 1 s
max_decisions = 2000         # episode length in decisions (integer, >= 1)

[arena]
half_width_m = 20.0          # the arena is |x|, |y| <= half width [m]: 40 m x 40 m

[current]
coupling = "advection"       # "advection" (ground velocity += current) | "drag" (Eq. 6-7)
background_mps = [0.0, 0.0]  # uniform current added to the vortices [m/s]

[current.drag]               # Eq. 6-7 constants, used only with coupling = "drag"
water_density_kgpm3 = 1025.0 # ρ [kg/m³]
drag_coefficient = 1.0       # C_d [-]
reference_radius_m = 0.05    # A = π·radius² [m]
gain_mps_per_n = 1.0         # σ0 [(m/s)/N]

# Lamb–Oseen vortices (Eq. 3-5), any number. centre_m, core_radius_m and strength_m2ps are
# required; drift_mps (velocity of the centre [m/s]) and viscosity_m2ps (ν [m²/s], core growth
# r² + 4νt) are optional and default to 0.
[[current.vortex]]
centre_m = [15.7, 1.0]       # q_v [m]
core_radius_m = 0.4          # r_v [m], > 0
strength_m2ps = 0.02         # Ω_v, circulation [m²/s], positive = counter-clockwise
drift_mps = [0.0, 0.0]
viscosity_m2ps = 0.0

[[current.vortex]]
centre_m = [-5.9, -5.3]
core_radius_m = 1.0
strength_m2ps = 0.05

[[current.vortex]]
centre_m = [10.0, 5.2]
core_radius_m = 0.4
strength_m2ps = 0.02

[target]
start_m = [0.0, 0.0]                # initial position [m]
speed_mps = 0.01                    # water speed [m/s], >= 0
heading_rad = 2.827433388230814     # 0.9π, initial heading from +x counter-clockwise [rad]
motion = "straight"                 # "straight" | "random-turn" | "evasive"
max_turn_rate_radps = 0.05          # |yaw rate| bound of random-turn and evasive [rad/s], >= 0
turn_interval_s = 50.0              # random-turn: time between new yaw rates [s], > 0
evasive_range_m = 5.0               # evasive: reacts to AUVs closer than this [m], > 0
safety_radius_m = 0.05              # collision radius [m], > 0

[auv]
starts_m = [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]]  # required: one [x, y] per AUV [m]
speed_mps = 0.1                       # constant water speed v [m/s], > 0
yaw_rate_min_radps = -1.0471975511965976  # ω_min = -π/3 [rad/s]
yaw_rate_max_radps = 1.0471975511965976   # ω_max = π/3 [rad/s], >= ω_min
heading_min_rad = 3.141592653589793   # initial heading uniform in [π,
heading_max_rad = 4.71238898038469    #   3π/2] [rad]
safety_radius_m = 0.05                # r [m], > 0

# Circular obstacles, any number.
[[obstacle]]
centre_m = [7.0, 8.0]        # q_b [m], inside the arena
radius_m = 1.85              # r_b [m], > 0

[reward]                     # Eq. 11-15 with the NOTES §2 signs
mode = "team"                # "team" (Eq. 15 for every agent) | "individual"
standoff_radius_m = 2.0      # r0 [m], > 0
follow_a = 6.0               # a of Eq. 12 [1/m²] (NOTES §2: +6, not Table I's -6)
follow_c = -25.0             # c of Eq. 12 [-]
collision_auv = -5.0         # R_a, per step in contact with another AUV [-]
collision_obstacle = -9.0    # R_b, per step in contact with an obstacle [-]
collision_target = -5.0      # per step in contact with the target (NOTES §4) [-]
formation_mu = 0.1           # μ of Eq. 14 [1/m]
formation_distance_m = 0.0   # d0 [m], >= 0; 0 = 2·r0·sin(π/L) (√3·r0 for 3 AUVs)
weight_approach = 1.0        # weights of R1..R4 in the sum [-]
weight_follow = 1.0
weight_collision = 1.0
weight_formation = 1.0

[success]                    # success band of Section IV: d_i in (inner, outer)
band_inner_m = 1.8           # [m], >= 0
band_outer_m = 2.2           # [m], > inner

[observation]
frame = "body"               # "body" (AUV heading frame) | "world"
position_scale_m = 20.0      # relative positions are divided by this [m], > 0
guidance = "off"             # guidance-field feature: "off" | "counter-clockwise" | "clockwise" | "reversing" | "reversing-avoiding"
arena_edge = false           # observe the nearest arena edge (normal + clearance)
)toml";

constexpr std::string_view kPaperLiteral = R"toml(
name = "paper-literal"
description = "Table I / Section IV as printed: decision = physics step = 0.1 s, 2000 steps (infeasible, NOTES §1)"

[time]
substeps_per_decision = 1
)toml";

constexpr std::string_view kStrongCurrents = R"toml(
name = "strong-currents"
description = "paper with Fig. 2's vortices (radii 4, 10, 4 m; strengths 8, 20, 8 m²/s; NOTES §3)"

[[current.vortex]]
centre_m = [15.7, 1.0]
core_radius_m = 4.0
strength_m2ps = 8.0

[[current.vortex]]
centre_m = [-5.9, -5.3]
core_radius_m = 10.0
strength_m2ps = 20.0

[[current.vortex]]
centre_m = [10.0, 5.2]
core_radius_m = 4.0
strength_m2ps = 8.0
)toml";

constexpr std::array kPresets{
    PresetSource{"paper", "", kPaper},
    PresetSource{"paper-literal", "paper", kPaperLiteral},
    PresetSource{"strong-currents", "paper", kStrongCurrents},
};

}  // namespace

std::span<const PresetSource> preset_sources() { return kPresets; }

}  // namespace auvtrack
