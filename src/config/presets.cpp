#include "config/presets.h"

#include <array>

namespace auvtrack {
namespace {

// Table I and Section IV of the paper with the readings of docs/model.md. Every key is set, so
// that the preset does not follow a change of the structs' defaults; the keys' units, ranges and
// meanings are in docs/reference/scenario-keys.md.
constexpr std::string_view kPaper =
    R"toml(# The paper's scenario (Table I, Section IV) with the time scale of docs/model.md.
name = "paper"
description = "Table I / Section IV with the time-scale reading of docs/model.md: decisions every 1 s, 2000 s episodes"
terminate_on_collision = false  # collisions are penalised every step, not terminal

[time]
physics_dt_s = 0.1           # ΔT
substeps_per_decision = 10   # decisions every 1 s
max_decisions = 2000

[arena]
half_width_m = 20.0          # 40 m x 40 m

[current]
coupling = "advection"
background_mps = [0.0, 0.0]

[current.drag]               # Eq. 6-7 constants (docs/model.md: the paper gives none)
water_density_kgpm3 = 1025.0
drag_coefficient = 1.0
reference_radius_m = 0.05
gain_mps_per_n = 1.0

# Lamb–Oseen vortices of Table I (Eq. 3-5).
[[current.vortex]]
centre_m = [15.7, 1.0]
core_radius_m = 0.4
strength_m2ps = 0.02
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
start_m = [0.0, 0.0]
speed_mps = 0.01
heading_rad = 2.827433388230814     # 0.9π
motion = "straight"
max_turn_rate_radps = 0.05
turn_interval_s = 50.0
evasive_range_m = 5.0
safety_radius_m = 0.05

[auv]
starts_m = [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]]
speed_mps = 0.1
yaw_rate_min_radps = -1.0471975511965976  # -π/3
yaw_rate_max_radps = 1.0471975511965976   # π/3
heading_min_rad = 3.141592653589793       # π
heading_max_rad = 4.71238898038469        # 3π/2
safety_radius_m = 0.05

[[obstacle]]
centre_m = [7.0, 8.0]
radius_m = 1.85

[reward]                     # Eq. 11-15 with the signs of docs/model.md (rewards)
mode = "team"
standoff_radius_m = 2.0
follow_a = 6.0               # +6, not Table I's -6 (docs/model.md, rewards)
follow_c = -25.0
collision_auv = -5.0
collision_obstacle = -9.0
collision_target = -5.0
formation_mu = 0.1
formation_distance_m = 0.0   # 2·r0·sin(π/L) = √3·r0 for 3 AUVs
weight_approach = 1.0
weight_follow = 1.0
weight_collision = 1.0
weight_formation = 1.0

[success]                    # the success band of Section IV (docs/model.md, metrics)
band_inner_m = 1.8
band_outer_m = 2.2

[observation]
frame = "body"
position_scale_m = 20.0
guidance = "off"
arena_edge = false
)toml";

constexpr std::string_view kPaperLiteral = R"toml(
name = "paper-literal"
description = "Table I / Section IV as printed: decision = physics step = 0.1 s, 2000 steps (infeasible: docs/model.md#time-scale)"

[time]
substeps_per_decision = 1
)toml";

constexpr std::string_view kStrongCurrents = R"toml(
name = "strong-currents"
description = "paper with Fig. 2's vortices (radii 4, 10, 4 m; strengths 8, 20, 8 m²/s; docs/model.md#current-strength)"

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
