// The classical baseline "lgvf": Lyapunov guidance vector field standoff tracking
// (Frew, Lawrence & Morris, "Coordinated standoff tracking of moving targets using Lyapunov
// guidance vector fields", JGCD 31(2), 2008), for the fixed-speed AUVs of this project, with
// radius-modulated phase spreading, obstacle, AUV–AUV and arena-edge avoidance.
//
// Per AUV i and decision (the policy reads the true world state, positions being "broadcast"
// as the paper assumes):
//  1. (x, y) = q_i − p_T, r = |(x, y)|; the unit-speed field around the modulated radius r_i
//       f = −1/(r(r² + r_i²))·[x(r² − r_i²) + 2 s r r_i y,  y(r² − r_i²) − 2 s r r_i x]
//     (s = +1 counter-clockwise, −1 clockwise orbit). |f| = 1 everywhere; on r = r_i it is
//     the unit tangent; far away it points at the target.
//  2. Commanded ground velocity g = v_T + α·f (v_T the target's ground velocity): the
//     AUV's velocity relative to the target is α·f. α ≥ 0 solves |g − c| = v (c = the
//     current drift at the AUV, v = auv.speed_mps): α² + 2α(b·f) + |b|² − v² = 0 with
//     b = v_T − c; the larger non-negative root is taken. When none exists (the target plus
//     the current outrun the AUV) the AUV simply swims along f: w = v·f (outrun() flags it).
//  3. Avoidance, on the ground direction d = g/|g|: within obstacle_influence_m of an
//     obstacle's surface, and while d points toward the obstacle, d is blended with the
//     tangent of the circle around the obstacle centre (the side facing d), the weight rising
//     linearly to 1 at obstacle_margin_m; below the margin an outward push is added. Land of
//     a gridded current counts as one such surface (the nearest land disks blended,
//     kAvoidedLandDisks in env/guidance_field.h). The
//     arena edges (leaving ends the episode) are treated the same way with wall_influence_m
//     and wall_margin_m. AUVs closer than auv_repulsion_distance_m push each other apart.
//     The ground speed σ along the new d again solves |σ·d − c| = v (fallback w = v·d).
//  4. ψ = atan2(w), w = g − c the AUV's own (water) velocity;
//       ω = clamp(k_ψ·wrap(ψ − φ_i) + ω_ff, ω_min, ω_max).
//     With k_ψ = 1/decision_dt_s the AUV turns exactly onto ψ within one decision whenever
//     |ψ − φ| ≤ ω_max·decision_dt_s (π/3 rad for the paper), without overshoot. ω_ff is the
//     field's own rotation over the coming decision (ψ at the relative position predicted one
//     decision ahead, by a midpoint step of α·f, minus ψ now, over decision_dt_s): the AUV
//     then ends each decision on the heading the field wants there, instead of one decision
//     late (which settles the orbit ≈ 0.1 m outside r_i in the paper). A heading error
//     within kUturnWindowRad of ±π is a U-turn (2·v/ω_max wide): it turns toward r_i's side.
//
// Even spread (the speed is fixed, so the angular rate ≈ v/r_i is steered through the
// radius, as in distributed circular formation control): θ_i = atan2(y, x); with the L AUVs
// sorted by phase along the orbit direction, gap_ahead (to the next AUV in the direction of
// motion) and gap_behind (to the previous one), both ≥ 0 and all gaps adding up to 2π, give
//       r_i = clamp(r0 − k_r·(gap_ahead − gap_behind)/2, r_lo, r_hi),
// r_lo = max(r0 − Δ, band_inner + m), r_hi = min(r0 + Δ, band_outer − m) (m = band margin;
// [r0, r0] if that interval excludes r0). An AUV lagging behind (a larger gap ahead than
// behind) takes a smaller radius, orbits faster and catches up; one crowding the AUV ahead
// takes a larger radius and falls back (this is the stable sign: the opposite one would
// close the small gaps). L = 1: r_i = r0; at equal gaps every r_i = r0. Outside the band
// the interval widens by k_w per metre beyond band_outer (never below r0/2), so that the
// spread begins on the approach, where it costs nothing (success counts from first contact).
//
// Arena edge: when an AUV near the circle (within 1 m of r0) is within
// wall_reverse_distance_m of an edge and orbits toward it, the whole team reverses s (the
// order around the circle is kept), unless the reversed direction is blocked the same way.
// While the target is that close to an edge, r_i = r0 + s·δ (two lanes, δ ≈ the turning
// radius v/ω_max) replaces the spread modulation, so that each reversal U-turn carries an
// AUV from one lane onto the other instead of out of the band.
//
// "lgvf-current" (LgvfGains::current_aware) is the same controller with two changes to how it
// uses the current; the heading solve of steps 2–3 (the wind triangle: the heading whose own
// velocity plus the current lies along the wanted direction, with positive speed) is common.
//  a. The current c is the one predicted at the middle of the coming decision: at the
//     position q + (Δt/2)·g (g from a first solve with the current now) and time t + Δt/2,
//     instead of at (q, t). In a drifting or sheared field this is the midpoint estimate of
//     the current the AUV actually meets while it holds the command.
//  b. Where the wind triangle has no solution (steps 2 and 3: the current, or the current
//     minus the target's velocity, is too strong across or against the wanted direction d),
//     the heading is best effort (water_velocity_toward): the one whose resulting velocity
//     makes the smallest angle with d, and where no heading gives any speed along d, w = v·d
//     (the least ground lost). lgvf instead swims straight along d (w = v·d) in every such
//     case, which lets a cross-current stronger than the AUV sweep it sideways at full
//     strength, and whose heading jumps by up to 90° where |c⊥| crosses v; the smallest-angle
//     heading is continuous there (at |c⊥| = v both are w = −c⊥) and at the switch to w = v·d.
// With zero current, a and b change nothing: lgvf-current's command is lgvf's.
//
// Everything is deterministic (no random numbers): reset() only clears the state (orbit
// direction, diagnostics); the seed is unused.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "control/policy.h"
#include "env/guidance_field.h"

namespace auvtrack {

struct LgvfGains {
  // s: +1 counter-clockwise orbit, −1 clockwise [-]. Must be ±1.
  double orbit_direction = 1.0;
  // k_ψ [1/s]: yaw rate per radian of heading error; ≤ 0 selects 1/decision_dt_s (deadbeat
  // within one decision: 1 /s for the paper's 1 s decisions).
  double heading_gain_per_s = 0.0;
  // Turn-rate feed-forward [-]: this fraction of the field's own rotation over the coming
  // decision (ψ at the position predicted one decision ahead minus ψ now, per second) is
  // added to ω. 1 removes the lag of a pure heading loop on a turning path (without it the
  // orbit settles ≈ 0.1 m outside r_i in the paper); 0 disables it.
  double heading_feedforward = 1.0;
  // k_r [m/rad]: radius change per radian of (gap_ahead − gap_behind)/2.
  double spread_gain_m_per_rad = 0.5;
  // Δ [m]: largest radius modulation |r_i − r0|.
  double radius_modulation_m = 0.15;
  // k_w [m/m], in [0, 1): outside the success band the clamp interval of r_i widens by k_w
  // per metre of distance beyond band_outer (never below r0/2), so that the AUVs start to
  // spread while approaching; k_w < 1 keeps r_i below the AUV's distance.
  double approach_widening = 0.5;
  // m [m]: r_i is also kept this far inside the success band (band_inner, band_outer).
  double band_margin_m = 0.04;
  // d_influence [m]: obstacle avoidance starts when the clearance (distance to the obstacle
  // surface minus the AUV's safety radius) drops below this.
  double obstacle_influence_m = kObstacleInfluenceM;  // 1.5 m
  // d_margin [m]: clearance at which the tangential avoidance has weight 1.
  double obstacle_margin_m = kObstacleMarginM;  // 0.4 m
  // Outward push [-] added to the tangent below d_margin, per metre of clearance lacking,
  // relative to d_margin (1 = a push as large as the tangent at zero clearance).
  double obstacle_push = kSurfacePush;  // 1
  // d_rep [m]: AUVs closer than this repel each other (0.4 m = 4 safety radii of 0.05 m;
  // contact is at 2 safety radii).
  double auv_repulsion_distance_m = kAuvRepulsionDistanceM;  // 0.4 m
  // k_rep [-]: weight of the repulsion relative to the unit guidance direction when the
  // AUVs touch (falls linearly to 0 at d_rep).
  double auv_repulsion_gain = kAuvRepulsionGain;  // 2
  // Arena walls (leaving the arena ends the episode): avoidance like an obstacle's, with the
  // clearance = distance of the AUV's centre to the arena edge.
  double wall_influence_m = kEdgeInfluenceM;  // [m] avoidance starts below this (0.5)
  double wall_margin_m = kEdgeMarginM;        // [m] tangential weight 1, outward push below (0.15)
  // [m]: when an AUV this close to the edge orbits toward it, the whole team reverses its
  // orbit direction (so the formation keeps its order), unless that would send another AUV
  // this close to an edge toward it (orbit_direction_at_edge, env/guidance_field.h). 0
  // disables the reversal.
  double wall_reverse_distance_m = kDefaultReverseDistanceM;  // 0.8 m
  // δ [m]: while the target is within r0 + 1 m + wall_reverse_distance_m of an edge (the
  // team may have to reverse), the spread modulation is replaced by two lanes:
  // r_i = r0 + s·δ (outer lane counter-clockwise, inner lane clockwise), so that the
  // U-turn of a reversal (2·v/ω_max wide) carries each AUV from its lane onto the other.
  // ≤ 0 selects the turning radius v/max(|ω_min|, |ω_max|) (0.095 m in the paper). Clamped
  // to the modulation interval.
  double wall_lane_offset_m = 0.0;
  // "lgvf-current": predict the current over the decision and steer best effort where the
  // wind triangle has no solution (a and b above). false is the plain "lgvf".
  bool current_aware = false;
};

namespace lgvf {

// Unit-speed Lyapunov guidance field f at the target-relative position `relative_m` for
// an orbit of radius `radius_m` (> 0) and direction s = ±1: lyapunov_guidance_field
// (env/guidance_field.h).
Vec2 guidance_field(Vec2 relative_m, double radius_m, double direction);

// The largest α ≥ 0 with |base + α·dir| = speed (dir a unit vector), or nullopt when no
// real non-negative root exists.
std::optional<double> speed_along(Vec2 base, Vec2 dir, double speed);

// The wind triangle: the own velocity w (|w| = speed) with w + drift = σ·dir, σ ≥ 0 (dir a
// unit vector; drift the current, or the current minus the target's velocity in the target's
// frame), i.e. w = −drift + speed_along(−drift, dir, speed)·dir; nullopt without a solution.
std::optional<Vec2> exact_water_velocity(Vec2 drift, Vec2 dir, double speed);

// Best effort where exact_water_velocity has no solution (used by "lgvf-current"): with
// e = drift = e∥·dir + e⊥·n (e⊥ ≥ 0), if speed + e∥ > 0 the w whose w + e makes the smallest
// angle with dir: w + e on the tangent from the origin to the circle |w| = speed around e,
// at the angle atan2(e⊥, e∥) − asin(speed/|e|) from dir toward n, of length √(|e|² − speed²),
// w ⊥ (w + e); otherwise (no heading gives any speed along dir) w = speed·dir. Where an exact
// solution exists it returns that.
Vec2 water_velocity_toward(Vec2 drift, Vec2 dir, double speed);

// wrap to (−π, π].
double wrap_angle(double a);

}  // namespace lgvf

// What lgvf steers by, apart from the env: the policy reads them from the env; a planner runs
// the law on its own model of the world (control/mpc.h).
struct GuidanceInputs {
  const Scenario* scenario = nullptr;    // the AUVs' limits, the obstacles, the arena
  const WorldState* world = nullptr;     // the AUVs (positions, headings) and the time
  Vec2 target_m{};                       // the target as the team knows it [m]
  Vec2 target_velocity_mps{};            // its ground velocity [m/s]
  const GriddedCurrent* land = nullptr;  // land to avoid; null: none
  // The drift [m/s] that AUV `auv` meets at q and time t.
  std::function<Vec2(int auv, Vec2 q, double time_s)> drift;
};

class LgvfPolicy final : public Policy {
 public:
  explicit LgvfPolicy(const Scenario& scenario, LgvfGains gains = {});

  void reset(const TrackingEnv& env, std::uint64_t seed) override;
  void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) override;
  // act() on explicit inputs (act(env) is this with the env's world, target estimate and
  // current field). The state (orbit direction, diagnostics) advances as act()'s does.
  void act_on(const GuidanceInputs& in, std::span<double> yaw_rates_radps);

  const LgvfGains& gains() const { return gains_; }
  // k_ψ actually used [1/s].
  double heading_gain_per_s() const { return heading_gain_; }
  // Interval the modulated radius is clamped to [m].
  double radius_low_m() const { return radius_low_; }
  double radius_high_m() const { return radius_high_; }

  // Diagnostics of the last act(), one entry per AUV.
  const std::vector<double>& radii_m() const { return radii_; }
  const std::vector<Vec2>& water_velocities_mps() const { return water_velocity_; }
  const std::vector<double>& desired_headings_rad() const { return desired_heading_; }
  // The current the command compensated, per AUV [m/s]: at (q, t) for lgvf, predicted at the
  // decision's midpoint for lgvf-current.
  const std::vector<Vec2>& currents_mps() const { return current_; }
  // Whether the α (or σ) quadratic had no non-negative root (the fallback was used).
  const std::vector<unsigned char>& outrun() const { return outrun_; }
  // Orbit direction in use (±1) and how often the team reversed it at the arena edge.
  double orbit_direction() const { return direction_; }
  int reversals() const { return reversals_; }

 private:
  // Heading errors within this of ±π are U-turns, turned toward the side of r_i [rad].
  static constexpr double kUturnWindowRad = 0.5;

  // The scenario's scalars the law uses (r0, the band, the decision period, the speed and yaw
  // limits), read at construction and again from each episode's instance at reset().
  void read_scenario(const Scenario& scenario);
  // `target_m` is the env's target estimate (TrackingEnv::target_estimate()).
  void compute_radii(const WorldState& w, Vec2 target_m, bool lanes);
  void resize(int num_auvs);
  bool target_near_wall(Vec2 target_m, double half_width) const;

  LgvfGains gains_;
  double standoff_ = 0.0;
  double band_outer_ = 0.0;
  double heading_gain_ = 0.0;
  double radius_low_ = 0.0;
  double radius_high_ = 0.0;
  double lane_offset_ = 0.0;
  double direction_ = 1.0;
  int reversals_ = 0;
  std::vector<double> radii_;
  std::vector<Vec2> water_velocity_;
  std::vector<Vec2> current_;
  std::vector<double> desired_heading_;
  std::vector<unsigned char> outrun_;
  std::vector<double> phase_;  // scratch
  std::vector<int> order_;     // scratch
};

}  // namespace auvtrack
