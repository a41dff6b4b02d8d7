// The per-agent observation of TrackingEnv (docs/model.md#observed-quantities), declared once: a
// list of segments, each with its element labels, how often it repeats (once, per other AUV, per
// obstacle), when it is present (always, with the guidance feature, with the arena edge, with
// land), its scale
// and meaning, and the writer that writes it. The observation size, the labels, the writer and the
// reference table docs/reference/observation.md (observation_reference_markdown()) all derive from
// it.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/scenario.h"
#include "core/vec2.h"
#include "env/target_estimator.h"
#include "sim/world.h"

namespace auvtrack {

class GriddedCurrent;  // sim/gridded_current.h

// static_cast<float>(std::tanh(x)), bit for bit, mostly without the library tanh (the
// observation's squashed features; see the .cpp for why it is exact).
float tanh_as_float(double x);

// What the segment writers read: the env after a reset or step. The target's position and
// velocity are the team's estimate (the truth in perfect sensing, docs/model.md#sensing).
struct ObservationInputs {
  const Scenario& scenario;
  const WorldState& world;
  const GriddedCurrent* land;  // the world model's gridded current (null: none)
  const TargetEstimate& target;
  std::span<const double> distances_to_target;  // d_i to the estimated target position
  std::span<const Vec2> headings;               // (cos φ_i, sin φ_i)
  double guidance_direction = 0.0;              // s of the guidance field; 0 = not observed
  bool guidance_avoids = false;                 // GuidanceObservation::kReversingAvoiding
};

enum class SegmentRepeat {
  kOnce,
  kPerOtherAuv,  // k = 1 … L−1: the k-th next AUV, (i + k) mod L
  kPerObstacle,  // b = 0 … B−1: the scenario's obstacles in order
};

enum class SegmentPresence {
  kAlways,
  kGuidance,   // ObservationConfig::guidance is not kOff
  kArenaEdge,  // ObservationConfig::arena_edge
  kSensing,    // SensingConfig::mode is not kPerfect
  kLand,       // the scenario's gridded current has land nodes (GriddedCurrent::land_nodes)
};

// Which writer writes a segment (one per segment; ObservationLayout::write() has a case for
// each).
enum class SegmentWriterKind {
  kTargetRel,
  kTargetBearing,
  kStandoffError,
  kTargetVel,
  kHeading,
  kOwnVel,
  kCurrent,
  kGuidance,
  kEdgeNormal,
  kEdgeClearance,
  kTargetUncertainty,
  kOtherAuv,
  kObstacle,
  kLand,
};

struct ObservationSegment {
  static constexpr int kMaxElements = 4;
  std::string_view name;
  SegmentPresence presence = SegmentPresence::kAlways;
  SegmentRepeat repeat = SegmentRepeat::kOnce;
  int width = 0;  // elements per repeat
  // Element labels; in a repeated segment "{}" stands for the repeat's number (k or b).
  std::array<std::string_view, kMaxElements> labels{};
  std::string_view scale;    // what the value is divided by or squashed with
  std::string_view meaning;  // what it is
  // Writes the `width` elements of one repeat (observation_layout.cpp).
  SegmentWriterKind writer = SegmentWriterKind::kTargetRel;
};

// The segments in observation order.
std::span<const ObservationSegment> observation_segments();

// The segments of one scenario, placed.
class ObservationLayout {
 public:
  explicit ObservationLayout(const Scenario& scenario);

  struct Placement {
    const ObservationSegment* segment;
    int offset;  // of its first element in an agent's observation
    int count;   // repeats (1 for kOnce; L − 1; the number of obstacles)
    int size() const { return count * segment->width; }
  };

  int size() const { return size_; }  // per agent
  std::span<const Placement> placements() const { return placements_; }
  std::vector<std::string> labels() const;
  // Offset of the named segment's first element; -1 when it is absent from this scenario.
  int offset_of(std::string_view name) const;

  // Writes every agent's observation: out is [num_agents × size()].
  void write(const ObservationInputs& inputs, float* out) const;

 private:
  int num_agents_ = 0;
  int size_ = 0;
  std::vector<Placement> placements_;
  // Scratch of write() with nearest_obstacles: (clearance to the centre's disk, index).
  mutable std::vector<std::pair<double, int>> nearest_scratch_;
};

// How many times `segment` appears in `scenario`'s observation (0 when absent).
int segment_count(const ObservationSegment& segment, const Scenario& scenario);

// What differs between the observation layouts of two scenarios, one clause per difference
// ("AUVs: 3 in the run, 5 in 'five-auvs'; segment obstacle: 1 in the run, 4 in ..."), with a hint
// where a key fixes it; empty when the layouts are the same (a policy of one runs on the other).
std::string observation_layout_difference(const Scenario& trained, const Scenario& other);

// docs/reference/observation.md: the segment table and the sizes of the presets.
std::string observation_reference_markdown();

}  // namespace auvtrack
