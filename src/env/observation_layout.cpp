#include "env/observation_layout.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "env/guidance_field.h"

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

// What every segment writer shares during one write().
struct SegmentWriter {
  const ObservationInputs& in;
  double inv_scale;  // 1 / position_scale_m
  double inv_speed;  // 1 / AUV speed
  double r0;         // standoff radius
  bool body;         // frame = body
  const float* all;  // the observations written so far, [num_agents × stride]
  int stride;
  int other_auvs_offset;

  // World vectors into the AUV's heading frame (rotation by −φ_i) when frame = body.
  Vec2 frame(int agent, Vec2 v) const {
    const Vec2 h = in.headings[agent];
    return body ? rotate(v, h.x, -h.y) : v;
  }
  const VehicleState& auv(int agent) const { return in.world.auvs[agent]; }
  Vec2 to_target(int agent) const {
    return frame(agent, in.world.target.position_m - auv(agent).position_m);
  }
};

namespace {

float* put(float* o, Vec2 v) {
  *o++ = static_cast<float>(v.x);
  *o++ = static_cast<float>(v.y);
  return o;
}

void write_target_rel(const SegmentWriter& w, int i, int, float* o) {
  put(o, w.inv_scale * w.to_target(i));
}

void write_target_bearing(const SegmentWriter& w, int i, int, float* o) {
  const double d = w.in.distances_to_target[i];
  put(o, d > 1e-9 ? (1.0 / d) * w.to_target(i) : Vec2{1.0, 0.0});
}

void write_standoff_error(const SegmentWriter& w, int i, int, float* o) {
  *o = tanh_as_float((w.in.distances_to_target[i] - w.r0) / w.r0);
}

void write_target_vel(const SegmentWriter& w, int i, int, float* o) {
  put(o, w.inv_speed * w.frame(i, w.in.world.target.ground_velocity_mps));
}

void write_heading(const SegmentWriter& w, int i, int, float* o) { put(o, w.in.headings[i]); }

void write_own_vel(const SegmentWriter& w, int i, int, float* o) {
  put(o, w.inv_speed * w.frame(i, w.auv(i).ground_velocity_mps));
}

void write_current(const SegmentWriter& w, int i, int, float* o) {
  put(o, w.inv_speed * w.frame(i, w.auv(i).current_mps));
}

void write_guidance(const SegmentWriter& w, int i, int, float* o) {
  const Scenario& s = w.in.scenario;
  const Vec2 q = w.auv(i).position_m;
  const double direction = w.in.guidance_direction;
  Vec2 d = lyapunov_guidance_field(q - w.in.world.target.position_m, w.r0, direction);
  if (w.in.guidance_avoids) {
    bend_around_obstacles_and_edges(SurfaceAvoidance{}, s.obstacles, s.auv.safety_radius_m,
                                    s.arena_half_width_m, q, direction, d);
    repel_from_auvs(w.in.world.auvs, i, 2.0 * s.auv.safety_radius_m, kAuvRepulsionDistanceM,
                    kAuvRepulsionGain, d);
  }
  put(o, w.frame(i, d));
}

// The nearest edge of the square |x|, |y| <= H: the larger coordinate's.
bool nearest_edge_is_x(Vec2 q) { return std::abs(q.x) >= std::abs(q.y); }

void write_edge_normal(const SegmentWriter& w, int i, int, float* o) {
  const Vec2 q = w.auv(i).position_m;
  const Vec2 normal =
      nearest_edge_is_x(q) ? Vec2{q.x < 0.0 ? -1.0 : 1.0, 0.0} : Vec2{0.0, q.y < 0.0 ? -1.0 : 1.0};
  put(o, w.frame(i, normal));
}

void write_edge_clearance(const SegmentWriter& w, int i, int, float* o) {
  const Vec2 q = w.auv(i).position_m;
  const double clearance =
      w.in.scenario.arena_half_width_m - (nearest_edge_is_x(q) ? std::abs(q.x) : std::abs(q.y));
  *o = tanh_as_float(clearance / w.r0);
}

void write_other_auv(const SegmentWriter& w, int i, int k, float* o) {
  const int n = static_cast<int>(w.in.world.auvs.size());
  const int j = (i + k) % n;
  const Vec2 rel = w.auv(j).position_m - w.auv(i).position_m;
  o = put(o, w.inv_scale * w.frame(i, rel));
  // Clearance squashed on the standoff scale: resolves the 0.1 m contact distance that
  // position_scale alone would flatten to 0.005. It is symmetric (|q_j − q_i| is computed
  // from the negated difference, the same number), so for j < i it is copied from AUV j's
  // block, written before, where i is the (i − j)-th next AUV.
  if (j < i) {
    *o = w.all[j * w.stride + w.other_auvs_offset + 3 * (i - j - 1) + 2];
  } else {
    *o = tanh_as_float((norm(rel) - 2.0 * w.in.scenario.auv.safety_radius_m) / w.r0);
  }
}

void write_obstacle(const SegmentWriter& w, int i, int b, float* o) {
  const Obstacle& obstacle = w.in.scenario.obstacles[b];
  const Vec2 rel = obstacle.centre_m - w.auv(i).position_m;
  o = put(o, w.inv_scale * w.frame(i, rel));
  *o = tanh_as_float((norm(rel) - obstacle.radius_m - w.in.scenario.auv.safety_radius_m) / w.r0);
}

using P = SegmentPresence;
using R = SegmentRepeat;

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
     write_target_rel},
    {"target_bearing",
     P::kAlways,
     R::kOnce,
     2,
     {"target_bearing_x", "target_bearing_y"},
     "unit vector",
     "bearing of the target, (p_T − q_i)/d_i ((1, 0) at d_i = 0)",
     write_target_bearing},
    {"standoff_error",
     P::kAlways,
     R::kOnce,
     1,
     {"standoff_error"},
     "tanh((d_i − r0)/r0)",
     "distance to the standoff circle",
     write_standoff_error},
    {"target_vel",
     P::kAlways,
     R::kOnce,
     2,
     {"target_vel_x", "target_vel_y"},
     "1/v",
     "target ground velocity",
     write_target_vel},
    {"heading",
     P::kAlways,
     R::kOnce,
     2,
     {"heading_cos", "heading_sin"},
     "unit vector",
     "(cos φ_i, sin φ_i), always in world axes",
     write_heading},
    {"own_vel",
     P::kAlways,
     R::kOnce,
     2,
     {"own_vel_x", "own_vel_y"},
     "1/v",
     "the AUV's ground velocity over the last physics step (own motion + drift)",
     write_own_vel},
    {"current",
     P::kAlways,
     R::kOnce,
     2,
     {"current_x", "current_y"},
     "1/v",
     "ocean current at the last physics step's midpoint (Eq. 3–4)",
     write_current},
    {"guidance",
     P::kGuidance,
     R::kOnce,
     2,
     {"guidance_x", "guidance_y"},
     "unit vector",
     "Lyapunov guidance field f(q_i − p_T) of radius r0 and the team's orbit direction "
     "(bent around obstacles, edges and AUVs with \"reversing-avoiding\")",
     write_guidance},
    {"edge_normal",
     P::kArenaEdge,
     R::kOnce,
     2,
     {"edge_normal_x", "edge_normal_y"},
     "unit vector",
     "outward normal of the nearest arena edge (of the larger of |x|, |y|)",
     write_edge_normal},
    {"edge_clearance",
     P::kArenaEdge,
     R::kOnce,
     1,
     {"edge_clearance"},
     "tanh(clearance/r0)",
     "distance from q_i to that edge (negative outside)",
     write_edge_clearance},
    {"other_auv",
     P::kAlways,
     R::kPerOtherAuv,
     3,
     {"auv+{}_rel_x", "auv+{}_rel_y", "auv+{}_clearance"},
     "1/s; tanh((d_ij − 2r)/r0)",
     "position of the k-th next AUV j = (i + k) mod L relative to the AUV, q_j − q_i, and the "
     "clearance between their safety circles",
     write_other_auv},
    {"obstacle",
     P::kAlways,
     R::kPerObstacle,
     3,
     {"obstacle{}_rel_x", "obstacle{}_rel_y", "obstacle{}_clearance"},
     "1/s; tanh((|q_b − q_i| − r_b − r)/r0)",
     "centre of obstacle b relative to the AUV, q_b − q_i, and the clearance between the AUV's "
     "safety circle and the obstacle",
     write_obstacle},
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
  }
  switch (segment.repeat) {
    case SegmentRepeat::kOnce:
      return 1;
    case SegmentRepeat::kPerOtherAuv:
      return scenario.num_auvs() - 1;
    case SegmentRepeat::kPerObstacle:
      return static_cast<int>(scenario.obstacles.size());
  }
  return 0;
}

ObservationLayout::ObservationLayout(const Scenario& scenario) : num_agents_(scenario.num_auvs()) {
  for (const ObservationSegment& segment : kSegments) {
    const int count = segment_count(segment, scenario);
    if (count <= 0) continue;
    placements_.push_back({&segment, size_, count});
    if (segment.repeat == SegmentRepeat::kPerOtherAuv) other_auvs_offset_ = size_;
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

void ObservationLayout::write(const ObservationInputs& in, float* out) const {
  const Scenario& s = in.scenario;
  const SegmentWriter writer{in,
                             1.0 / s.observation.position_scale_m,
                             1.0 / s.auv.speed_mps,
                             s.reward.standoff_radius_m,
                             s.observation.frame == ObservationFrame::kBody,
                             out,
                             size_,
                             other_auvs_offset_};
  // Agent by agent: the other-AUV clearances of agent i are copied from the agents before it.
  for (int i = 0; i < num_agents_; ++i) {
    float* o = out + static_cast<std::ptrdiff_t>(i) * size_;
    for (const Placement& p : placements_) {
      const int first = first_index(*p.segment);
      for (int r = 0; r < p.count; ++r) {
        p.segment->write(writer, i, first + r, o + p.offset + r * p.segment->width);
      }
    }
  }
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
      return "B (b = 0 … B − 1)";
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
      "AUV safety radius, r_b an obstacle's radius, L AUVs, B obstacles. docs/model.md §6 "
      "explains the features.\n\n";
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
  int always = 0, guidance = 0, edge = 0;
  for (const ObservationSegment& segment : kSegments) {
    if (segment.repeat != SegmentRepeat::kOnce) continue;
    (segment.presence == SegmentPresence::kAlways     ? always
     : segment.presence == SegmentPresence::kGuidance ? guidance
                                                      : edge) += segment.width;
  }
  int per_auv = 0, per_obstacle = 0;
  for (const ObservationSegment& segment : kSegments) {
    if (segment.repeat == SegmentRepeat::kPerOtherAuv) per_auv += segment.width;
    if (segment.repeat == SegmentRepeat::kPerObstacle) per_obstacle += segment.width;
  }
  md += fmt::format("\nSize: {} + {}·[guidance] + {}·[arena_edge] + {}(L − 1) + {}·B.\n\n", always,
                    guidance, edge, per_auv, per_obstacle);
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
