#include "env/observation_layout.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "env/guidance_field.h"
#include "sim/current_field.h"
#include "sim/gridded_current.h"

namespace auvtrack {

float tanh_as_float(double x) {
  // y = 1 − 2/(e^{2|x|} + 1) is within 2^−50 of tanh|x| (exp within 1 ulp, three more
  // roundings), and std::tanh is within a few ulps (≤ 2^−51) of it: std::tanh(x) lies within
  // 2^−49 of ±y. The margin below is 32 times that. Rounding to float is monotonic, so when
  // both ends of y ± margin round to the same float, std::tanh(x) rounds to it too; otherwise
  // (rarely: a float rounding boundary is that close, or |x| is tiny and y has too few
  // significant bits) the library tanh decides.
  constexpr double kMargin = 0x1p-44;
  const double y = 1.0 - 2.0 / (std::exp(2.0 * std::abs(x)) + 1.0);
  const float lo = static_cast<float>(y - kMargin);
  if (lo == static_cast<float>(y + kMargin)) return x < 0.0 ? -lo : lo;
  return static_cast<float>(std::tanh(x));
}

namespace {

using P = SegmentPresence;
using R = SegmentRepeat;
using W = SegmentWriterKind;

// The observation, in order. Symbols: q_i, φ_i the AUV's position and heading, p_T the
// target's position, d_i = |p_T − q_i|, s = position_scale_m, v = the AUV speed, r0 = the
// standoff radius, r = the AUV safety radius.
constexpr ObservationSegment kSegments[] = {
    {"target_rel",
     P::kAlways,
     R::kOnce,
     2,
     {"target_rel_x", "target_rel_y"},
     "1/s",
     "target position relative to the AUV, p_T − q_i",
     W::kTargetRel},
    {"target_bearing",
     P::kAlways,
     R::kOnce,
     2,
     {"target_bearing_x", "target_bearing_y"},
     "unit vector",
     "bearing of the target, (p_T − q_i)/d_i ((1, 0) at d_i = 0)",
     W::kTargetBearing},
    {"standoff_error",
     P::kAlways,
     R::kOnce,
     1,
     {"standoff_error"},
     "tanh((d_i − r0)/r0)",
     "distance to the standoff circle",
     W::kStandoffError},
    {"target_vel",
     P::kAlways,
     R::kOnce,
     2,
     {"target_vel_x", "target_vel_y"},
     "1/v",
     "target ground velocity",
     W::kTargetVel},
    {"heading",
     P::kAlways,
     R::kOnce,
     2,
     {"heading_cos", "heading_sin"},
     "unit vector",
     "(cos φ_i, sin φ_i), always in world axes",
     W::kHeading},
    {"own_vel",
     P::kAlways,
     R::kOnce,
     2,
     {"own_vel_x", "own_vel_y"},
     "1/v",
     "the AUV's ground velocity over the last physics step (own motion + drift)",
     W::kOwnVel},
    {"current",
     P::kAlways,
     R::kOnce,
     2,
     {"current_x", "current_y"},
     "1/v",
     "ocean current at the last physics step's midpoint (Eq. 3–4)",
     W::kCurrent},
    {"guidance",
     P::kGuidance,
     R::kOnce,
     2,
     {"guidance_x", "guidance_y"},
     "unit vector",
     "Lyapunov guidance field f(q_i − p_T) of radius r0 and the team's orbit direction "
     "(bent around obstacles, edges and AUVs with \"reversing-avoiding\")",
     W::kGuidance},
    {"edge_normal",
     P::kArenaEdge,
     R::kOnce,
     2,
     {"edge_normal_x", "edge_normal_y"},
     "unit vector",
     "outward normal of the nearest arena edge (of the larger of |x|, |y|)",
     W::kEdgeNormal},
    {"edge_clearance",
     P::kArenaEdge,
     R::kOnce,
     1,
     {"edge_clearance"},
     "tanh(clearance/r0)",
     "distance from q_i to that edge (negative outside)",
     W::kEdgeClearance},
    {"target_uncertainty",
     P::kSensing,
     R::kOnce,
     4,
     {"target_sigma_major", "target_sigma_minor", "target_axis_cos2", "target_axis_sin2"},
     "1/s; unit vector",
     "uncertainty of the estimated target position (docs/model.md#sensing): the standard "
     "deviations along the principal axes of its covariance (major ≥ minor), and (cos 2θ, sin 2θ) "
     "of the major axis's angle θ",
     W::kTargetUncertainty},
    {"other_auv",
     P::kAlways,
     R::kPerOtherAuv,
     3,
     {"auv+{}_rel_x", "auv+{}_rel_y", "auv+{}_clearance"},
     "1/s; tanh((d_ij − 2r)/r0)",
     "position of the k-th next AUV j = (i + k) mod L relative to the AUV, q_j − q_i, and the "
     "clearance between their safety circles",
     W::kOtherAuv},
    {"obstacle",
     P::kAlways,
     R::kPerObstacle,
     3,
     {"obstacle{}_rel_x", "obstacle{}_rel_y", "obstacle{}_clearance"},
     "1/s; tanh((|q_b − q_i| − r_b − r)/r0)",
     "centre of obstacle b relative to the AUV, q_b − q_i, and the clearance between the AUV's "
     "safety circle and the obstacle",
     W::kObstacle},
    {"land",
     P::kLand,
     R::kOnce,
     3,
     {"land_rel_x", "land_rel_y", "land_clearance"},
     "1/s; tanh((|q_l − q_i| − r_l − r)/r0)",
     "centre of the nearest land disk (a land node q_l of the gridded current, radius r_l = half "
     "the grid's largest spacing) relative to the AUV, q_l − q_i, and the clearance between the "
     "AUV's safety circle and the disk, encoded like an obstacle",
     W::kLand},
};

std::string label_of(const ObservationSegment& segment, int element, int index) {
  const std::string_view label = segment.labels[element];
  if (segment.repeat == SegmentRepeat::kOnce) return std::string(label);
  return fmt::format(fmt::runtime(label), index);
}

int first_index(const ObservationSegment& segment) {
  return segment.repeat == SegmentRepeat::kPerOtherAuv ? 1 : 0;
}

}  // namespace

std::span<const ObservationSegment> observation_segments() { return kSegments; }

// The world model's grid has land near the arena (the same grid TrackingEnv's model holds: the
// file is read once, through io/'s cache).
static bool scenario_has_land(const Scenario& scenario) {
  if (scenario.current.source != CurrentSource::kNetcdf) return false;
  const CurrentField field(scenario);
  return !field.grid()->land_nodes().empty();
}

int segment_count(const ObservationSegment& segment, const Scenario& scenario) {
  switch (segment.presence) {
    case SegmentPresence::kAlways:
      break;
    case SegmentPresence::kGuidance:
      if (scenario.observation.guidance == GuidanceObservation::kOff) return 0;
      break;
    case SegmentPresence::kArenaEdge:
      if (!scenario.observation.arena_edge) return 0;
      break;
    case SegmentPresence::kSensing:
      if (scenario.sensing.mode == SensingMode::kPerfect) return 0;
      break;
    case SegmentPresence::kLand:
      if (!scenario_has_land(scenario)) return 0;
      break;
  }
  switch (segment.repeat) {
    case SegmentRepeat::kOnce:
      return 1;
    case SegmentRepeat::kPerOtherAuv:
      return scenario.num_auvs() - 1;
    case SegmentRepeat::kPerObstacle:
      return scenario.observation.nearest_obstacles > 0
                 ? scenario.observation.nearest_obstacles
                 : static_cast<int>(scenario.obstacles.size());
  }
  return 0;
}

ObservationLayout::ObservationLayout(const Scenario& scenario) : num_agents_(scenario.num_auvs()) {
  for (const ObservationSegment& segment : kSegments) {
    const int count = segment_count(segment, scenario);
    if (count <= 0) continue;
    placements_.push_back({&segment, size_, count});
    size_ += count * segment.width;
  }
}

std::vector<std::string> ObservationLayout::labels() const {
  std::vector<std::string> labels;
  labels.reserve(size_);
  for (const Placement& p : placements_) {
    for (int r = 0; r < p.count; ++r) {
      for (int e = 0; e < p.segment->width; ++e) {
        labels.push_back(label_of(*p.segment, e, first_index(*p.segment) + r));
      }
    }
  }
  return labels;
}

int ObservationLayout::offset_of(std::string_view name) const {
  for (const Placement& p : placements_) {
    if (p.segment->name == name) return p.offset;
  }
  return -1;
}

namespace {

float* put(float* o, Vec2 v) {
  *o++ = static_cast<float>(v.x);
  *o++ = static_cast<float>(v.y);
  return o;
}

// The nearest edge of the square |x|, |y| <= H: the larger coordinate's.
bool nearest_edge_is_x(Vec2 q) { return std::abs(q.x) >= std::abs(q.y); }

}  // namespace

// The writers of the segments, one case each, in one loop over the placed segments so that
// what several of them use (the heading's cosine and sine, the target's relative position) is
// computed once per agent.
void ObservationLayout::write(const ObservationInputs& in, float* out) const {
  const Scenario& s = in.scenario;
  const WorldState& world = in.world;
  const double inv_scale = 1.0 / s.observation.position_scale_m;
  const double inv_speed = 1.0 / s.auv.speed_mps;
  const double r0 = s.reward.standoff_radius_m;
  const double safety = s.auv.safety_radius_m;
  const bool body = s.observation.frame == ObservationFrame::kBody;
  const Vec2 target_position = in.target.position_m;
  const std::ptrdiff_t stride = size_;
  // Agent by agent: the other-AUV clearances of agent i are copied from the agents before it.
  for (int i = 0; i < num_agents_; ++i) {
    const VehicleState& me = world.auvs[i];
    const double c = in.headings[i].x;
    const double sn = in.headings[i].y;
    // World vectors into the AUV's heading frame (rotation by −φ_i) when frame = body.
    auto frame = [&](Vec2 v) { return body ? rotate(v, c, -sn) : v; };
    const double distance = in.distances_to_target[i];
    const Vec2 to_target = frame(target_position - me.position_m);
    float* const agent_out = out + i * stride;
    for (const Placement& p : placements_) {
      float* o = agent_out + p.offset;
      switch (p.segment->writer) {
        case SegmentWriterKind::kTargetRel:
          put(o, inv_scale * to_target);
          break;
        case SegmentWriterKind::kTargetBearing:
          // The steering quantity, order 1 at every range (at the standoff circle the relative
          // position is only r0/s = 0.1).
          put(o, distance > 1e-9 ? (1.0 / distance) * to_target : Vec2{1.0, 0.0});
          break;
        case SegmentWriterKind::kStandoffError:
          *o = tanh_as_float((distance - r0) / r0);
          break;
        case SegmentWriterKind::kTargetVel:
          put(o, inv_speed * frame(in.target.velocity_mps));
          break;
        case SegmentWriterKind::kHeading:
          put(o, {c, sn});
          break;
        case SegmentWriterKind::kOwnVel:
          put(o, inv_speed * frame(me.ground_velocity_mps));
          break;
        case SegmentWriterKind::kCurrent:
          put(o, inv_speed * frame(me.current_mps));
          break;
        case SegmentWriterKind::kGuidance: {
          const double direction = in.guidance_direction;
          Vec2 d = lyapunov_guidance_field(me.position_m - target_position, r0, direction);
          if (in.guidance_avoids) {
            bend_around_obstacles_and_edges(SurfaceAvoidance{}, s.obstacles, world.time_s, in.land,
                                            safety, s.arena_half_width_m, me.position_m, direction,
                                            d);
            repel_from_auvs(world.auvs, i, 2.0 * safety, kAuvRepulsionDistanceM, kAuvRepulsionGain,
                            d);
          }
          put(o, frame(d));
          break;
        }
        case SegmentWriterKind::kEdgeNormal: {
          const Vec2 q = me.position_m;
          put(o, frame(nearest_edge_is_x(q) ? Vec2{q.x < 0.0 ? -1.0 : 1.0, 0.0}
                                            : Vec2{0.0, q.y < 0.0 ? -1.0 : 1.0}));
          break;
        }
        case SegmentWriterKind::kEdgeClearance: {
          const Vec2 q = me.position_m;
          const double clearance =
              s.arena_half_width_m - (nearest_edge_is_x(q) ? std::abs(q.x) : std::abs(q.y));
          *o = tanh_as_float(clearance / r0);
          break;
        }
        case SegmentWriterKind::kTargetUncertainty: {
          const TargetEstimate::Ellipse e = in.target.position_ellipse();
          *o++ = static_cast<float>(inv_scale * e.major_sigma_m);
          *o++ = static_cast<float>(inv_scale * e.minor_sigma_m);
          // An axis, not a direction: its doubled angle is sign-free.
          const Vec2 u = frame(e.major_axis);
          put(o, {u.x * u.x - u.y * u.y, 2.0 * u.x * u.y});
          break;
        }
        case SegmentWriterKind::kOtherAuv:
          for (int k = 1; k <= p.count; ++k) {
            const int j = (i + k) % num_agents_;
            const Vec2 rel = world.auvs[j].position_m - me.position_m;
            o = put(o, inv_scale * frame(rel));
            // Clearance squashed on the standoff scale: resolves the 0.1 m contact distance
            // that position_scale alone would flatten to 0.005. It is symmetric (|q_j − q_i| is
            // computed from the negated difference, the same number), so for j < i it is copied
            // from AUV j's block, where i is the (i − j)-th next AUV.
            *o++ = j < i ? out[j * stride + p.offset + 3 * (i - j - 1) + 2]
                         : tanh_as_float((norm(rel) - 2.0 * safety) / r0);
          }
          break;
        case SegmentWriterKind::kObstacle:
          if (s.observation.nearest_obstacles == 0) {
            for (int b = 0; b < p.count; ++b) {
              const Obstacle& obstacle = s.obstacles[b];
              const Vec2 rel = obstacle.centre_at(world.time_s) - me.position_m;
              o = put(o, inv_scale * frame(rel));
              *o++ = tanh_as_float((norm(rel) - obstacle.radius_m - safety) / r0);
            }
          } else {
            // The K nearest by clearance, nearest first (ties by index); a missing one is
            // written as absent: at the AUV, with the clearance of a far obstacle (1).
            nearest_scratch_.clear();
            for (std::size_t b = 0; b < s.obstacles.size(); ++b) {
              const Obstacle& obstacle = s.obstacles[b];
              const Vec2 rel = obstacle.centre_at(world.time_s) - me.position_m;
              nearest_scratch_.push_back({norm(rel) - obstacle.radius_m, static_cast<int>(b)});
            }
            const std::size_t kept =
                std::min(nearest_scratch_.size(), static_cast<std::size_t>(p.count));
            std::partial_sort(nearest_scratch_.begin(), nearest_scratch_.begin() + kept,
                              nearest_scratch_.end());
            for (std::size_t k = 0; k < static_cast<std::size_t>(p.count); ++k) {
              if (k < kept) {
                const Obstacle& obstacle = s.obstacles[nearest_scratch_[k].second];
                const Vec2 rel = obstacle.centre_at(world.time_s) - me.position_m;
                o = put(o, inv_scale * frame(rel));
                *o++ = tanh_as_float((nearest_scratch_[k].first - safety) / r0);
              } else {
                o = put(o, Vec2{});
                *o++ = 1.0F;
              }
            }
          }
          break;
        case SegmentWriterKind::kLand: {
          // Present only with land, so the search finds a node.
          const GriddedCurrent& grid = *in.land;
          int nearest = 0;
          grid.nearest_land_nodes(me.position_m, std::numeric_limits<double>::infinity(),
                                  {&nearest, 1});
          const Vec2 rel = grid.land_nodes()[nearest] - me.position_m;
          o = put(o, inv_scale * frame(rel));
          *o = tanh_as_float((norm(rel) - grid.land_radius_m() - safety) / r0);
          break;
        }
      }
    }
  }
}

std::string observation_layout_difference(const Scenario& trained, const Scenario& other) {
  std::vector<std::string> clauses;
  if (trained.num_auvs() != other.num_auvs()) {
    clauses.push_back(fmt::format("AUVs: {} in the run, {} in '{}'", trained.num_auvs(),
                                  other.num_auvs(), other.name));
  }
  for (const ObservationSegment& segment : kSegments) {
    const int a = segment_count(segment, trained), b = segment_count(segment, other);
    if (a == b || segment.repeat == SegmentRepeat::kPerOtherAuv) continue;
    std::string hint;
    if (segment.repeat == SegmentRepeat::kPerObstacle) {
      hint = " (observation.nearest_obstacles fixes the count: the run observes " +
             (trained.observation.nearest_obstacles > 0
                  ? fmt::format("the {} nearest", trained.observation.nearest_obstacles)
                  : std::string("every obstacle in order")) +
             ")";
    } else if (segment.presence == SegmentPresence::kSensing) {
      hint = " (the sensing modes differ)";
    } else if (segment.presence == SegmentPresence::kLand) {
      hint = " (one scenario's current grid has land)";
    }
    clauses.push_back(fmt::format("segment {}: {} in the run, {} in '{}'{}", segment.name, a, b,
                                  other.name, hint));
  }
  std::string out;
  for (const std::string& c : clauses) out += (out.empty() ? "" : "; ") + c;
  return out;
}

namespace {

std::string_view presence_text(SegmentPresence presence) {
  switch (presence) {
    case SegmentPresence::kAlways:
      return "always";
    case SegmentPresence::kGuidance:
      return "`guidance` ≠ `\"off\"`";
    case SegmentPresence::kArenaEdge:
      return "`arena_edge = true`";
    case SegmentPresence::kSensing:
      return "`[sensing] mode` ≠ `\"perfect\"`";
    case SegmentPresence::kLand:
      return "the current grid has land";
  }
  return "";
}

std::string_view repeat_text(SegmentRepeat repeat) {
  switch (repeat) {
    case SegmentRepeat::kOnce:
      return "1";
    case SegmentRepeat::kPerOtherAuv:
      return "L − 1 (k = 1 … L − 1)";
    case SegmentRepeat::kPerObstacle:
      return "B (b = 0 … B − 1), or K = `nearest_obstacles` (the K nearest)";
  }
  return "";
}

// `|` inside a table cell.
std::string cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string observation_reference_markdown() {
  std::string md;
  md +=
      "<!-- Generated from the segment list of src/env/observation_layout.cpp; do not edit.\n"
      "     Regenerate: AUVTRACK_REGENERATE_DOCS=1 build/auvtrack_tests "
      "--gtest_filter='ObservationLayoutTest.*' -->\n";
  md += "# Observation reference\n\n";
  md +=
      "Each agent (AUV i) observes one float32 vector, the segments below in this order "
      "(`TrackingEnv::observation_labels()` names every element). With `[observation] frame = "
      "\"body\"` (default) every vector except `heading` is rotated into the AUV's heading frame "
      "(x ahead, y to port); with `\"world\"` they stay in world axes. Symbols: q_i, φ_i the "
      "AUV's position and heading, p_T the target's position, d_i = |p_T − q_i|, d_ij = "
      "|q_j − q_i|, s = `position_scale_m`, v = the AUV speed, r0 = the standoff radius, r = the "
      "AUV safety radius, r_b an obstacle's radius, q_l and r_l a land node of the gridded "
      "current and its disk's radius (docs/currents.md), L AUVs, B obstacles. docs/model.md §6 "
      "explains the features. With `[sensing] mode` ≠ `\"perfect\"`, p_T and the target "
      "velocity are the team's estimate (docs/model.md#sensing), d_i the distance to it.\n\n";
  md += "| # | segment | elements | repeats | present | scale | meaning |\n";
  md += "|---|---|---|---|---|---|---|\n";
  int number = 1;
  for (const ObservationSegment& segment : kSegments) {
    std::string elements;
    for (int e = 0; e < segment.width; ++e) {
      std::string label(segment.labels[e]);
      if (segment.repeat != SegmentRepeat::kOnce) {
        label = fmt::format(fmt::runtime(label),
                            segment.repeat == SegmentRepeat::kPerOtherAuv ? "<k>" : "<b>");
      }
      elements += (e ? ", " : "") + fmt::format("`{}`", label);
    }
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", number++, segment.name, elements,
                      repeat_text(segment.repeat), presence_text(segment.presence),
                      cell(segment.scale), cell(segment.meaning));
  }
  int always = 0, guidance = 0, edge = 0, sensing = 0, land = 0;
  for (const ObservationSegment& segment : kSegments) {
    if (segment.repeat != SegmentRepeat::kOnce) continue;
    switch (segment.presence) {
      case SegmentPresence::kAlways:
        always += segment.width;
        break;
      case SegmentPresence::kGuidance:
        guidance += segment.width;
        break;
      case SegmentPresence::kArenaEdge:
        edge += segment.width;
        break;
      case SegmentPresence::kSensing:
        sensing += segment.width;
        break;
      case SegmentPresence::kLand:
        land += segment.width;
        break;
    }
  }
  int per_auv = 0, per_obstacle = 0;
  for (const ObservationSegment& segment : kSegments) {
    if (segment.repeat == SegmentRepeat::kPerOtherAuv) per_auv += segment.width;
    if (segment.repeat == SegmentRepeat::kPerObstacle) per_obstacle += segment.width;
  }
  md += fmt::format(
      "\nSize: {} + {}·[guidance] + {}·[arena_edge] + {}·[sensing] + {}·[land] + {}(L − 1) + "
      "{}·B.\n\n",
      always, guidance, edge, sensing, land, per_auv, per_obstacle);
  md += "| preset | L | B | size | with guidance | with guidance and arena edge |\n";
  md += "|---|---|---|---|---|---|\n";
  for (const PresetInfo& preset : scenario_presets()) {
    Scenario s = load_scenario(preset.name);
    s.observation.guidance = GuidanceObservation::kOff;
    s.observation.arena_edge = false;
    const int base = ObservationLayout(s).size();
    s.observation.guidance = GuidanceObservation::kCounterClockwise;
    const int with_guidance = ObservationLayout(s).size();
    s.observation.arena_edge = true;
    const int with_both = ObservationLayout(s).size();
    md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", preset.name, s.num_auvs(),
                      s.obstacles.size(), base, with_guidance, with_both);
  }
  Scenario paper = load_scenario(std::string(kDefaultScenarioName));
  paper.observation.guidance = GuidanceObservation::kCounterClockwise;
  paper.observation.arena_edge = true;
  const std::vector<std::string> labels = ObservationLayout(paper).labels();
  md +=
      fmt::format("\nThe elements of `{}` with guidance and arena edge:\n\n", kDefaultScenarioName);
  md += "| index | label |\n|---|---|\n";
  for (std::size_t k = 0; k < labels.size(); ++k) {
    md += fmt::format("| {} | `{}` |\n", k, labels[k]);
  }
  return md;
}

}  // namespace auvtrack
