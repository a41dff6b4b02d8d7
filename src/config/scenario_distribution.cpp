#include "config/scenario_distribution.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <variant>

#include "config/field_list.h"
#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "core/rng.h"

namespace auvtrack {

namespace {
constexpr std::array<std::string_view, 4> kDistributionKinds{"uniform", "normal", "choice", "int"};
}  // namespace

namespace config_detail {

// A table written as a distribution: its keys are among uniform, normal, choice, int and clip,
// with at least one of the first four (parse_dist then asks for exactly one).
bool is_distribution_value(const toml::node& node) {
  const toml::table* t = node.as_table();
  if (!t || t->empty()) return false;
  int kinds = 0;
  for (const auto& [key, value] : *t) {
    (void)value;
    const std::string_view k = key.str();
    if (std::find(kDistributionKinds.begin(), kDistributionKinds.end(), k) !=
        kDistributionKinds.end()) {
      ++kinds;
    } else if (k != "clip") {
      return false;
    }
  }
  return kinds >= 1;
}

}  // namespace config_detail

// ---------------------------------------------------------------------------------------------
// Distributions of one value

namespace {

using config_detail::Bounds;
using config_detail::KeyInfo;
using config_detail::SourceMap;

// One distribution: of a scenario key (a leaf) or of a randomizer's parameter.
struct Dist {
  enum class Kind { kConstant, kUniform, kNormal, kChoice, kInt };
  Kind kind = Kind::kConstant;
  double a = 0.0;  // constant value; uniform/int lo; normal mean
  double b = 0.0;  // uniform/int hi; normal standard deviation
  double clip_lo = 0.0, clip_hi = 0.0;
  toml::array choices;  // kChoice: the values (any TOML values)

  bool is_constant() const { return kind == Kind::kConstant; }
  // The smallest and largest values a numeric distribution can give.
  std::pair<double, double> support() const {
    switch (kind) {
      case Kind::kConstant:
        return {a, a};
      case Kind::kUniform:
      case Kind::kInt:
        return {a, b};
      case Kind::kNormal:
        return {clip_lo, clip_hi};
      case Kind::kChoice: {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const toml::node& c : choices) {
          const double v = c.value<double>().value_or(std::nan(""));
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
        return {lo, hi};
      }
    }
    return {a, a};
  }
  double draw_number(Rng& rng) const {
    switch (kind) {
      case Kind::kConstant:
        return a;
      case Kind::kUniform:
        return rng.uniform(a, b);
      case Kind::kNormal:
        return std::clamp(a + b * rng.normal(), clip_lo, clip_hi);
      case Kind::kInt:
        return static_cast<double>(draw_integer(rng));
      case Kind::kChoice:
        return choices[choice_index(rng)].value<double>().value_or(0.0);
    }
    return a;
  }
  std::int64_t draw_integer(Rng& rng) const {
    if (kind == Kind::kInt) {
      const auto lo = static_cast<std::int64_t>(a), hi = static_cast<std::int64_t>(b);
      const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
      return lo + static_cast<std::int64_t>(rng.next_u64() % span);
    }
    return static_cast<std::int64_t>(std::llround(draw_number(rng)));
  }
  std::size_t choice_index(Rng& rng) const {
    return static_cast<std::size_t>(rng.next_u64() % choices.size());
  }
  std::string text() const {
    switch (kind) {
      case Kind::kConstant:
        return fmt::format("{:.4g}", a);
      case Kind::kUniform:
        return fmt::format("uniform [{:.4g}, {:.4g}]", a, b);
      case Kind::kNormal:
        return fmt::format("normal ({:.4g}, {:.4g}) clipped to [{:.4g}, {:.4g}]", a, b, clip_lo,
                           clip_hi);
      case Kind::kInt:
        return fmt::format("int [{}, {}]", static_cast<std::int64_t>(a),
                           static_cast<std::int64_t>(b));
      case Kind::kChoice: {
        std::string out = "choice of";
        for (const toml::node& c : choices) out += " " + config_detail::format_value(c);
        return out;
      }
    }
    return {};
  }
};

class DistError {
 public:
  DistError(const SourceMap& sources, std::string path)
      : sources_(sources), path_(std::move(path)) {}
  [[noreturn]] void fail(const toml::node& node, std::string_view message) const {
    throw ConfigError(fmt::format("{}{}: {}", sources_.at(node.source().begin), path_, message));
  }
  const std::string& path() const { return path_; }

 private:
  const SourceMap& sources_;
  std::string path_;
};

double finite_number(const DistError& err, const toml::node& node, std::string_view what) {
  const std::optional<double> v = node.is_number() ? node.value<double>() : std::nullopt;
  if (!v) {
    err.fail(node, fmt::format("{} must be a number, got {}", what, config_detail::describe(node)));
  }
  if (!std::isfinite(*v)) err.fail(node, fmt::format("{} must be finite (got {})", what, *v));
  return *v;
}

std::pair<double, double> number_pair(const DistError& err, const toml::node& node,
                                      std::string_view what) {
  const toml::array* array = node.as_array();
  if (!array || array->size() != 2) {
    err.fail(node, fmt::format("{} must be an array of 2 numbers [lo, hi]", what));
  }
  return {finite_number(err, (*array)[0], what), finite_number(err, (*array)[1], what)};
}

// A distribution written as a table, or a plain number (a constant).
Dist parse_dist(const DistError& err, const toml::node& node) {
  Dist d;
  if (!node.is_table()) {
    d.a = finite_number(err, node, "the value");
    return d;
  }
  if (!config_detail::is_distribution_value(node)) {
    err.fail(node,
             "expected a number or a distribution table ({ uniform = [lo, hi] }, { normal "
             "= [mean, sigma], clip = [lo, hi] }, { choice = [...] }, { int = [lo, hi] })");
  }
  const toml::table& t = *node.as_table();
  int kinds = 0;
  for (std::string_view kind : kDistributionKinds) kinds += t.contains(kind) ? 1 : 0;
  if (kinds != 1) err.fail(node, "a distribution has exactly one of uniform, normal, choice, int");
  if (t.contains("clip") && !t.contains("normal")) {
    err.fail(*t.get("clip"), "clip applies to normal only (the other distributions are bounded)");
  }
  if (const toml::node* u = t.get("uniform")) {
    d.kind = Dist::Kind::kUniform;
    std::tie(d.a, d.b) = number_pair(err, *u, "uniform");
    if (!(d.a <= d.b)) err.fail(*u, fmt::format("uniform = [{}, {}] needs lo <= hi", d.a, d.b));
  } else if (const toml::node* n = t.get("normal")) {
    d.kind = Dist::Kind::kNormal;
    std::tie(d.a, d.b) = number_pair(err, *n, "normal");
    if (!(d.b >= 0.0)) err.fail(*n, fmt::format("normal's sigma must be >= 0 (got {})", d.b));
    const toml::node* clip = t.get("clip");
    if (!clip) {
      err.fail(node,
               "normal needs clip = [lo, hi] (every key has a bounded range; the clip keeps "
               "the draws inside it)");
    }
    std::tie(d.clip_lo, d.clip_hi) = number_pair(err, *clip, "clip");
    if (!(d.clip_lo <= d.clip_hi)) {
      err.fail(*clip, fmt::format("clip = [{}, {}] needs lo <= hi", d.clip_lo, d.clip_hi));
    }
  } else if (const toml::node* i = t.get("int")) {
    d.kind = Dist::Kind::kInt;
    const toml::array* array = i->as_array();
    if (!array || array->size() != 2 || !(*array)[0].is_integer() || !(*array)[1].is_integer()) {
      err.fail(*i, "int must be an array of 2 integers [lo, hi]");
    }
    const std::int64_t lo = *(*array)[0].value<std::int64_t>();
    const std::int64_t hi = *(*array)[1].value<std::int64_t>();
    if (lo > hi) err.fail(*i, fmt::format("int = [{}, {}] needs lo <= hi", lo, hi));
    if (hi - lo > (std::int64_t{1} << 40)) err.fail(*i, "int range is too wide (at most 2^40)");
    d.a = static_cast<double>(lo);
    d.b = static_cast<double>(hi);
  } else {
    const toml::node* c = t.get("choice");
    const toml::array* array = c->as_array();
    if (!array || array->empty()) err.fail(*c, "choice must be a non-empty array of values");
    if (array->size() > 4096) err.fail(*c, "choice has more than 4096 values");
    d.kind = Dist::Kind::kChoice;
    d.choices = *array;
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Leaves: the scenario values written as distributions

// One step from a table into its child: a key of a table or an index of an array.
using Step = std::variant<std::string, std::size_t>;

struct Leaf {
  std::vector<Step> steps;  // from the root table to the value
  std::string path;         // "target.heading_rad", "auv.starts_m[1][0]", "obstacle[0].radius_m"
  std::string key_path;     // the schema's key: "auv.starts_m", "obstacle[].radius_m"
  bool component = false;   // an element of an array value (a vector or list)
  Dist dist;
};

void find_leaves(const toml::node& node, const std::string& path, const std::string& key_path,
                 bool component, std::vector<Step>& steps, const SourceMap& sources,
                 std::vector<Leaf>& out) {
  if (config_detail::is_distribution_value(node)) {
    Leaf leaf;
    leaf.steps = steps;
    leaf.path = path;
    leaf.key_path = key_path;
    leaf.component = component;
    leaf.dist = parse_dist(DistError(sources, path), node);
    out.push_back(std::move(leaf));
    return;
  }
  if (const toml::table* t = node.as_table()) {
    for (const auto& [key, value] : *t) {
      const std::string k(key.str());
      if (path.empty() && k == "random") continue;  // the randomizers, read on their own
      steps.emplace_back(k);
      find_leaves(value, config_detail::join_path(path, k), config_detail::join_path(key_path, k),
                  false, steps, sources, out);
      steps.pop_back();
    }
    return;
  }
  if (const toml::array* a = node.as_array()) {
    const bool of_tables = !a->empty() && std::all_of(a->begin(), a->end(), [](const auto& e) {
      return e.is_table() && !config_detail::is_distribution_value(e);
    });
    for (std::size_t i = 0; i < a->size(); ++i) {
      steps.emplace_back(i);
      find_leaves((*a)[i], fmt::format("{}[{}]", path, i), of_tables ? key_path + "[]" : key_path,
                  !of_tables, steps, sources, out);
      steps.pop_back();
    }
  }
}

// The node at `steps` of `root` (which has it: the leaves were found in a copy of it).
toml::node* node_at(toml::table& root, const std::vector<Step>& steps, std::size_t count) {
  toml::node* node = &root;
  for (std::size_t i = 0; i < count; ++i) {
    if (const auto* key = std::get_if<std::string>(&steps[i])) {
      node = node->as_table()->get(*key);
    } else {
      node = node->as_array()->get(std::get<std::size_t>(steps[i]));
    }
  }
  return node;
}

void put_value(toml::table& root, const Leaf& leaf, const toml::node& value) {
  toml::node* parent = node_at(root, leaf.steps, leaf.steps.size() - 1);
  const Step& last = leaf.steps.back();
  value.visit([&](const auto& v) {
    if (const auto* key = std::get_if<std::string>(&last)) {
      parent->as_table()->insert_or_assign(*key, v);
    } else {
      toml::array& array = *parent->as_array();
      array.replace(array.begin() + static_cast<std::ptrdiff_t>(std::get<std::size_t>(last)), v);
    }
  });
}

// The leaf's lowest value (its first choice): for reading the keys' types once.
void put_lower(toml::table& root, const Leaf& leaf) {
  if (leaf.dist.kind == Dist::Kind::kChoice) {
    put_value(root, leaf, leaf.dist.choices[0]);
  } else if (leaf.dist.kind == Dist::Kind::kInt) {
    put_value(root, leaf, toml::value<std::int64_t>(static_cast<std::int64_t>(leaf.dist.a)));
  } else {
    put_value(root, leaf, toml::value<double>(leaf.dist.support().first));
  }
}

void put_drawn(toml::table& root, const Leaf& leaf, Rng& rng) {
  const Dist& d = leaf.dist;
  switch (d.kind) {
    case Dist::Kind::kInt:
      put_value(root, leaf, toml::value<std::int64_t>(d.draw_integer(rng)));
      return;
    case Dist::Kind::kChoice:
      put_value(root, leaf, d.choices[d.choice_index(rng)]);
      return;
    default:
      put_value(root, leaf, toml::value<double>(d.draw_number(rng)));
      return;
  }
}

// ---------------------------------------------------------------------------------------------
// The randomizers of [random]

enum class Rotation { kNone, kAny, kQuarterTurns };

struct TargetRandomizer {
  double start_within_m = 0.0;  // start uniform in this disk around target.start_m
};

struct StartRandomizer {
  Dist distance_m, bearing_rad, cluster_radius_m;
  double min_spacing_m = 0.0;
  std::optional<Dist> heading_spread_rad;
};

struct VortexRandomizer {
  Dist count;
  std::array<Dist, 2> centre_m;
  Dist core_radius_m;
  std::optional<Dist> peak_speed_mps, strength_m2ps;
  enum class Sense { kRandom, kCounterClockwise, kClockwise } sense = Sense::kRandom;
  std::array<Dist, 2> drift_mps;
  Dist viscosity_m2ps;
};

struct ObstacleRandomizer {
  Dist count;
  std::array<Dist, 2> centre_m;
  Dist radius_m;
  // With this probability an obstacle stands in the way: its centre on the segment from the AUVs'
  // mean start to the target's start (at a uniform fraction of it in [0.25, 0.75]), moved
  // sideways by up to in_the_way_offset_m, instead of at centre_m.
  double in_the_way_probability = 0.0;
  double in_the_way_offset_m = 1.0;
  double clear_of_starts_m = 0.5;
  double clear_of_target_path_m = 0.0;
  double clear_of_each_other_m = 0.0;
};

struct RandomSpec {
  Rotation rotation = Rotation::kNone;
  bool reflection = false;
  int max_attempts = 200;
  double target_path_margin_m = -1.0;  // < 0: not checked
  bool current_weaker_than_auv = false;
  std::optional<TargetRandomizer> target;
  std::optional<StartRandomizer> auv_starts;
  std::optional<VortexRandomizer> vortices;
  std::optional<ObstacleRandomizer> obstacles;
};

// Reads the keys of one [random.*] table, each once, and rejects the others.
class RandomTable {
 public:
  RandomTable(const toml::table& table, std::string path, const SourceMap& sources)
      : table_(table), path_(std::move(path)), sources_(sources) {}

  const toml::node* find(std::string_view key) {
    known_.push_back(key);
    return table_.get(key);
  }
  DistError err(std::string_view key) const {
    return DistError(sources_, config_detail::join_path(path_, key));
  }
  // A distribution whose support lies in `bounds`; `fallback` when the key is absent (nullopt:
  // required).
  Dist dist(std::string_view key, Bounds bounds, std::optional<double> fallback) {
    const toml::node* node = find(key);
    if (!node) {
      if (!fallback) missing(key);
      Dist d;
      d.a = *fallback;
      return d;
    }
    Dist d = parse_dist(err(key), *node);
    check_support(key, *node, d, bounds);
    return d;
  }
  // A required count: an integer or { int = [lo, hi] } within [0, max].
  Dist count(std::string_view key, double max) {
    Dist d = dist(key, config_detail::closed(0, max), std::nullopt);
    const toml::node& node = *table_.get(key);
    if ((d.kind != Dist::Kind::kInt && d.kind != Dist::Kind::kConstant) ||
        (d.kind == Dist::Kind::kConstant && !node.is_integer())) {
      err(key).fail(node, "must be an integer or { int = [lo, hi] }");
    }
    return d;
  }
  std::optional<Dist> optional_dist(std::string_view key, Bounds bounds) {
    if (!table_.contains(key)) {
      known_.push_back(key);
      return std::nullopt;
    }
    return dist(key, bounds, 0.0);
  }
  std::array<Dist, 2> vector(std::string_view key, Bounds bounds,
                             std::optional<std::array<double, 2>> fallback) {
    const toml::node* node = find(key);
    if (!node) {
      if (!fallback) missing(key);
      std::array<Dist, 2> out;
      out[0].a = (*fallback)[0];
      out[1].a = (*fallback)[1];
      return out;
    }
    const toml::array* array = node->as_array();
    if (!array || array->size() != 2) {
      err(key).fail(*node, "must be [x, y]: two numbers or distributions");
    }
    std::array<Dist, 2> out;
    for (std::size_t i = 0; i < 2; ++i) {
      const DistError e(sources_, fmt::format("{}[{}]", config_detail::join_path(path_, key), i));
      out[i] = parse_dist(e, (*array)[i]);
      check_support(key, (*array)[i], out[i], bounds);
    }
    return out;
  }
  double number(std::string_view key, Bounds bounds, double fallback) {
    const toml::node* node = find(key);
    if (!node) return fallback;
    const double v = finite_number(err(key), *node, "the value");
    if (!bounds.contains(v)) {
      err(key).fail(*node, fmt::format("must be in {} (got {})", bounds.text(false), v));
    }
    return v;
  }
  bool boolean(std::string_view key, bool fallback) {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (!node->is_boolean()) {
      err(key).fail(*node,
                    fmt::format("expected a boolean, got {}", config_detail::describe(*node)));
    }
    return *node->value<bool>();
  }
  std::string one_of(std::string_view key, std::span<const std::string_view> names,
                     std::string_view fallback) {
    const toml::node* node = find(key);
    if (!node) return std::string(fallback);
    const std::optional<std::string> v = node->value<std::string>();
    if (!v || std::find(names.begin(), names.end(), *v) == names.end()) {
      err(key).fail(*node, fmt::format("must be one of {}", config_detail::quoted_list(names)));
    }
    return *v;
  }
  const toml::table* sub_table(std::string_view key) {
    const toml::node* node = find(key);
    if (!node) return nullptr;
    if (!node->is_table()) {
      err(key).fail(*node, fmt::format("expected a table, got {}", config_detail::describe(*node)));
    }
    return node->as_table();
  }
  void reject_unknown() const {
    for (const auto& [key, value] : table_) {
      if (std::find(known_.begin(), known_.end(), key.str()) == known_.end()) {
        const std::string_view suggestion = config_detail::closest_match(key.str(), known_);
        throw ConfigError(fmt::format(
            "{}unknown key '{}'{}", sources_.at(value.source().begin),
            config_detail::join_path(path_, key.str()),
            suggestion.empty() ? "" : fmt::format(" (did you mean '{}'?)", suggestion)));
      }
    }
  }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void missing(std::string_view key) const {
    throw ConfigError(fmt::format("{}{}: required key is missing",
                                  sources_.at(table_.source().begin),
                                  config_detail::join_path(path_, key)));
  }
  void check_support(std::string_view key, const toml::node& node, const Dist& d,
                     Bounds bounds) const {
    if (d.kind == Dist::Kind::kChoice) {
      for (const toml::node& c : d.choices) {
        if (!c.is_number()) err(key).fail(node, "choice values must be numbers here");
      }
    }
    const auto [lo, hi] = d.support();
    if (!bounds.contains(lo) || !bounds.contains(hi)) {
      err(key).fail(node,
                    fmt::format("{} leaves the allowed range {}", d.text(), bounds.text(false)));
    }
  }
  const toml::table& table_;
  std::string path_;
  const SourceMap& sources_;
  std::vector<std::string_view> known_;
};

constexpr double kMaxLength = 1e6;
constexpr Bounds kAnyPosition = config_detail::closed(-kMaxLength, kMaxLength);
constexpr Bounds kPositiveLength = config_detail::above_up_to(0, kMaxLength);
constexpr Bounds kNonNegativeLength = config_detail::closed(0, kMaxLength);
constexpr Bounds kAngle = config_detail::closed(-1e3, 1e3);

RandomSpec read_random(const toml::table& table, const SourceMap& sources) {
  RandomSpec spec;
  RandomTable r(table, "random", sources);
  constexpr std::array<std::string_view, 3> kRotations{"none", "any", "quarter-turns"};
  const std::string rotation = r.one_of("rotation", kRotations, "none");
  spec.rotation = rotation == "any"             ? Rotation::kAny
                  : rotation == "quarter-turns" ? Rotation::kQuarterTurns
                                                : Rotation::kNone;
  spec.reflection = r.boolean("reflection", false);
  const double attempts = r.number("max_attempts", config_detail::closed(1, 100000), 200);
  if (attempts != std::floor(attempts)) {
    r.err("max_attempts").fail(*table.get("max_attempts"), "must be a whole number");
  }
  spec.max_attempts = static_cast<int>(attempts);
  spec.target_path_margin_m =
      r.number("target_path_margin_m", config_detail::closed(-1, kMaxLength), -1);
  spec.current_weaker_than_auv = r.boolean("current_weaker_than_auv", false);
  if (const toml::table* t = r.sub_table("target")) {
    RandomTable rt(*t, "random.target", sources);
    TargetRandomizer target;
    target.start_within_m = rt.number("start_within_m", kNonNegativeLength, 0.0);
    rt.reject_unknown();
    spec.target = target;
  }
  if (const toml::table* t = r.sub_table("auv_starts")) {
    RandomTable rs(*t, "random.auv_starts", sources);
    StartRandomizer starts;
    starts.distance_m = rs.dist("distance_m", kNonNegativeLength, std::nullopt);
    starts.bearing_rad = rs.dist("bearing_rad", kAngle, std::nullopt);
    starts.cluster_radius_m = rs.dist("cluster_radius_m", kNonNegativeLength, 0.0);
    starts.min_spacing_m = rs.number("min_spacing_m", kNonNegativeLength, 0.0);
    starts.heading_spread_rad =
        rs.optional_dist("heading_spread_rad", config_detail::closed(0, 2 * kPi));
    rs.reject_unknown();
    spec.auv_starts = starts;
  }
  if (const toml::table* t = r.sub_table("vortices")) {
    RandomTable rv(*t, "random.vortices", sources);
    VortexRandomizer v;
    v.count = rv.count("count", 64);
    v.centre_m = rv.vector("centre_m", kAnyPosition, std::nullopt);
    v.core_radius_m = rv.dist("core_radius_m", kPositiveLength, std::nullopt);
    v.peak_speed_mps = rv.optional_dist("peak_speed_mps", config_detail::closed(0, 100));
    v.strength_m2ps = rv.optional_dist("strength_m2ps", config_detail::closed(0, 1e4));
    if (v.peak_speed_mps.has_value() == v.strength_m2ps.has_value()) {
      rv.err("peak_speed_mps")
          .fail(*t,
                "give exactly one of peak_speed_mps and strength_m2ps (a magnitude; `sense` "
                "gives the sign)");
    }
    constexpr std::array<std::string_view, 3> kSenses{"random", "counter-clockwise", "clockwise"};
    const std::string sense = rv.one_of("sense", kSenses, "random");
    v.sense = sense == "counter-clockwise" ? VortexRandomizer::Sense::kCounterClockwise
              : sense == "clockwise"       ? VortexRandomizer::Sense::kClockwise
                                           : VortexRandomizer::Sense::kRandom;
    v.drift_mps = rv.vector("drift_mps", config_detail::closed(-100, 100), std::array{0.0, 0.0});
    v.viscosity_m2ps = rv.dist("viscosity_m2ps", config_detail::closed(0, 1e3), 0.0);
    rv.reject_unknown();
    spec.vortices = v;
  }
  if (const toml::table* t = r.sub_table("obstacles")) {
    RandomTable ro(*t, "random.obstacles", sources);
    ObstacleRandomizer o;
    o.count = ro.count("count", 256);
    o.centre_m = ro.vector("centre_m", kAnyPosition, std::nullopt);
    o.radius_m = ro.dist("radius_m", kPositiveLength, std::nullopt);
    o.clear_of_starts_m = ro.number("clear_of_starts_m", kNonNegativeLength, 0.5);
    o.clear_of_target_path_m = ro.number("clear_of_target_path_m", kNonNegativeLength, 0.0);
    o.clear_of_each_other_m = ro.number("clear_of_each_other_m", kNonNegativeLength, 0.0);
    o.in_the_way_probability =
        ro.number("in_the_way_probability", config_detail::closed(0, 1), 0.0);
    o.in_the_way_offset_m = ro.number("in_the_way_offset_m", kNonNegativeLength, 1.0);
    ro.reject_unknown();
    spec.obstacles = o;
  }
  r.reject_unknown();
  return spec;
}

// The peak speed of a Lamb–Oseen vortex is Ω/(2π r_v) times the maximum of (1 − e^{−x²})/x,
// reached at x = r/r_v ≈ 1.1209 (docs/distributions.md).
constexpr double kLambOseenPeakFactor = 0.6381726863389514;

}  // namespace

// ---------------------------------------------------------------------------------------------
// The distribution

class ScenarioDistribution {
 public:
  std::string source_name;
  std::filesystem::path base_directory;
  toml::table spec;    // the resolved file table, distributions and [random] as written
  toml::table values;  // spec without [random]: what each draw fills in and reads
  std::vector<Leaf> leaves;
  RandomSpec random;
  bool has_random = false;
};

namespace {

// Why a randomizer refused a draw, or nothing when it succeeded. Returned, not thrown: about
// half of all draws of a typical distribution are refused, and unwinding cost a sixth of a draw.
using Rejection = std::optional<std::string>;

// Distance from p to the segment ab.
double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double length2 = dot(ab, ab);
  const double t = length2 > 0 ? std::clamp(dot(p - a, ab) / length2, 0.0, 1.0) : 0.0;
  return norm(p - (a + t * ab));
}

Vec2 target_path_end(const Scenario& s) {
  const double length = s.target.speed_mps * s.decision_dt_s() * s.time.max_decisions;
  return s.target.start_m +
         length * Vec2{std::cos(s.target.heading_rad), std::sin(s.target.heading_rad)};
}

Vec2 point_in_disk(Rng& rng, double radius) {
  const double r = radius * std::sqrt(rng.uniform());
  const double a = rng.uniform(-kPi, kPi);
  return {r * std::cos(a), r * std::sin(a)};
}

constexpr int kPlacementTries = 100;

Rejection place_starts(const StartRandomizer& spec, Rng& rng, Scenario& s) {
  // The cluster's centre, redrawn (cheaply, here) until its disk lies inside the arena.
  double distance = 0.0, bearing = 0.0, radius = 0.0;
  Vec2 centre{};
  bool inside = false;
  for (int t = 0; t < kPlacementTries && !inside; ++t) {
    distance = spec.distance_m.draw_number(rng);
    bearing = spec.bearing_rad.draw_number(rng);
    radius = spec.cluster_radius_m.draw_number(rng);
    centre = s.target.start_m + distance * Vec2{std::cos(bearing), std::sin(bearing)};
    const double limit = s.arena_half_width_m - radius - s.auv.safety_radius_m;
    inside = std::abs(centre.x) <= limit && std::abs(centre.y) <= limit;
  }
  if (!inside) {
    return fmt::format("random.auv_starts: no cluster centre inside the arena in {} tries",
                       kPlacementTries);
  }
  std::vector<Vec2>& starts = s.auv.starts_m;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    bool placed = false;
    for (int t = 0; t < kPlacementTries && !placed; ++t) {
      const Vec2 p = centre + point_in_disk(rng, radius);
      placed = std::all_of(starts.begin(), starts.begin() + static_cast<std::ptrdiff_t>(i),
                           [&](Vec2 q) { return norm(p - q) >= spec.min_spacing_m; });
      if (placed) starts[i] = p;
    }
    if (!placed) {
      return fmt::format(
          "random.auv_starts: no start {} found {} m from the others in {} tries (cluster "
          "radius {:.3g} m)",
          i, spec.min_spacing_m, kPlacementTries, radius);
    }
  }
  if (spec.heading_spread_rad) {
    const double spread = spec.heading_spread_rad->draw_number(rng);
    const double towards = bearing + kPi;  // from the cluster to the target
    s.auv.heading_min_rad = towards - 0.5 * spread;
    s.auv.heading_max_rad = towards + 0.5 * spread;
  }
  return std::nullopt;
}

void place_vortices(const VortexRandomizer& spec, Rng& rng, Scenario& s) {
  const std::int64_t count = spec.count.draw_integer(rng);
  s.current.vortices.clear();
  for (std::int64_t k = 0; k < count; ++k) {
    Vortex v;
    v.centre_m = {spec.centre_m[0].draw_number(rng), spec.centre_m[1].draw_number(rng)};
    v.core_radius_m = spec.core_radius_m.draw_number(rng);
    const double magnitude = spec.peak_speed_mps ? spec.peak_speed_mps->draw_number(rng) * 2.0 *
                                                       kPi * v.core_radius_m / kLambOseenPeakFactor
                                                 : spec.strength_m2ps->draw_number(rng);
    double sign = 1.0;
    if (spec.sense == VortexRandomizer::Sense::kClockwise) sign = -1.0;
    if (spec.sense == VortexRandomizer::Sense::kRandom) sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
    v.strength_m2ps = sign * magnitude;
    v.drift_mps = {spec.drift_mps[0].draw_number(rng), spec.drift_mps[1].draw_number(rng)};
    v.viscosity_m2ps = spec.viscosity_m2ps.draw_number(rng);
    s.current.vortices.push_back(v);
  }
}

Rejection place_obstacles(const ObstacleRandomizer& spec, Rng& rng, Scenario& s) {
  const std::int64_t count = spec.count.draw_integer(rng);
  s.obstacles.clear();
  const Vec2 path_start = s.target.start_m, path_end = target_path_end(s);
  for (std::int64_t k = 0; k < count; ++k) {
    bool placed = false;
    Obstacle o;
    Vec2 mean_start{};
    for (const Vec2 p : s.auv.starts_m) mean_start = mean_start + p;
    mean_start = (1.0 / static_cast<double>(s.auv.starts_m.size())) * mean_start;
    const Vec2 approach = s.target.start_m - mean_start;
    const double approach_length = norm(approach);
    const Vec2 side = approach_length > 0 ? Vec2{-approach.y, approach.x} * (1.0 / approach_length)
                                          : Vec2{0.0, 1.0};
    const bool in_the_way = rng.uniform() < spec.in_the_way_probability;
    for (int t = 0; t < kPlacementTries && !placed; ++t) {
      o.centre_m = {spec.centre_m[0].draw_number(rng), spec.centre_m[1].draw_number(rng)};
      o.radius_m = spec.radius_m.draw_number(rng);
      if (in_the_way) {
        o.centre_m = mean_start + rng.uniform(0.25, 0.75) * approach +
                     rng.uniform(-spec.in_the_way_offset_m, spec.in_the_way_offset_m) * side;
      }
      const double reach = o.radius_m + spec.clear_of_starts_m;
      placed = norm(o.centre_m - s.target.start_m) >= reach + s.target.safety_radius_m &&
               distance_to_segment(o.centre_m, path_start, path_end) >=
                   o.radius_m + spec.clear_of_target_path_m &&
               std::all_of(
                   s.auv.starts_m.begin(), s.auv.starts_m.end(),
                   [&](Vec2 q) { return norm(o.centre_m - q) >= reach + s.auv.safety_radius_m; }) &&
               std::all_of(s.obstacles.begin(), s.obstacles.end(), [&](const Obstacle& other) {
                 return norm(o.centre_m - other.centre_m) >=
                        o.radius_m + other.radius_m + spec.clear_of_each_other_m;
               });
    }
    if (!placed) {
      return fmt::format(
          "random.obstacles: no place for obstacle {} clear of the starts, the target's path "
          "and the other obstacles in {} tries",
          k, kPlacementTries);
    }
    s.obstacles.push_back(o);
  }
  return std::nullopt;
}

// x → −x when `reflect`, then a rotation by `angle` about the origin.
struct RigidTransform {
  bool reflect = false;
  double angle = 0.0;
  Vec2 point(Vec2 p) const {
    if (reflect) p.x = -p.x;
    const double c = std::cos(angle), sn = std::sin(angle);
    return {c * p.x - sn * p.y, sn * p.x + c * p.y};
  }
  double heading(double h) const { return (reflect ? kPi - h : h) + angle; }
};

void transform_scenario(const RigidTransform& t, Scenario& s) {
  s.target.start_m = t.point(s.target.start_m);
  s.target.heading_rad = t.heading(s.target.heading_rad);
  for (Vec2& p : s.auv.starts_m) p = t.point(p);
  const double h_lo = t.heading(s.auv.heading_min_rad), h_hi = t.heading(s.auv.heading_max_rad);
  s.auv.heading_min_rad = std::min(h_lo, h_hi);
  s.auv.heading_max_rad = std::max(h_lo, h_hi);
  if (t.reflect) {
    const double lo = s.auv.yaw_rate_min_radps, hi = s.auv.yaw_rate_max_radps;
    s.auv.yaw_rate_min_radps = -hi;
    s.auv.yaw_rate_max_radps = -lo;
  }
  s.current.background_mps = t.point(s.current.background_mps);
  for (Vortex& v : s.current.vortices) {
    v.centre_m = t.point(v.centre_m);
    v.drift_mps = t.point(v.drift_mps);
    if (t.reflect) v.strength_m2ps = -v.strength_m2ps;
  }
  for (Obstacle& o : s.obstacles) {
    o.centre_m = t.point(o.centre_m);
    o.velocity_mps = t.point(o.velocity_mps);
  }
  s.sensing.prior_mean_m = t.point(s.sensing.prior_mean_m);
}

// The randomizers of [random] on `s` (the distribution values already drawn), with the
// streams of `seed`; returns why when infeasible (the checks throw ConfigError).
Rejection randomize(const ScenarioDistribution& d, std::uint64_t seed, Scenario& s) {
  const RandomSpec& r = d.random;
  if (r.target) {
    Rng rng(derive_seed(seed, 1));
    s.target.start_m = s.target.start_m + point_in_disk(rng, r.target->start_within_m);
  }
  if (r.auv_starts) {
    Rng rng(derive_seed(seed, 2));
    if (Rejection why = place_starts(*r.auv_starts, rng, s)) return why;
  }
  if (r.vortices) {
    Rng rng(derive_seed(seed, 3));
    place_vortices(*r.vortices, rng, s);
  }
  if (r.obstacles) {
    Rng rng(derive_seed(seed, 4));
    if (Rejection why = place_obstacles(*r.obstacles, rng, s)) return why;
  }
  if (r.rotation != Rotation::kNone || r.reflection) {
    Rng rng(derive_seed(seed, 5));
    RigidTransform t;
    t.reflect = r.reflection && rng.uniform() < 0.5;
    if (r.rotation == Rotation::kAny) t.angle = rng.uniform(-kPi, kPi);
    if (r.rotation == Rotation::kQuarterTurns) {
      t.angle = 0.5 * kPi * static_cast<double>(rng.next_u64() % 4);
    }
    transform_scenario(t, s);
  }
  if (r.target_path_margin_m >= 0.0 && s.target.motion == TargetMotion::kStraight) {
    const double limit = s.arena_half_width_m - r.target_path_margin_m;
    const Vec2 end = target_path_end(s);
    for (const Vec2 p : {s.target.start_m, end}) {
      if (std::abs(p.x) > limit || std::abs(p.y) > limit) {
        return fmt::format(
            "random.target_path_margin_m: the target's straight path ends at [{:.3g}, {:.3g}], "
            "less than {} m inside the arena",
            end.x, end.y, r.target_path_margin_m);
      }
    }
  }
  config_detail::finish_scenario(s, d.base_directory, config_detail::Checker(nullptr));
  return std::nullopt;
}

// The randomizers are tried this often on one draw of the distribution values before the values
// themselves are redrawn (reading the values is the expensive part of a draw).
constexpr int kRandomizerTries = 8;

// One attempt: the distribution values drawn and read, then the randomizers tried up to
// kRandomizerTries times into `out`; returns why when none is feasible (or throws ConfigError
// from the checks).
Rejection draw_once(const ScenarioDistribution& d, std::uint64_t attempt_seed, Scenario& out) {
  toml::table table = d.values;  // the keys were checked when the distribution was read
  Rng leaves(derive_seed(attempt_seed, 0));
  for (const Leaf& leaf : d.leaves) put_drawn(table, leaf, leaves);
  SourceMap sources(d.source_name);
  config_detail::TableReader root(table, "", {}, sources);
  const Scenario values = config_detail::read_scenario_table(root);
  const int tries = d.has_random ? kRandomizerTries : 1;
  for (int k = 0;; ++k) {
    out = values;
    try {
      Rejection why =
          randomize(d, derive_seed(attempt_seed, 16 + static_cast<std::uint64_t>(k)), out);
      if (!why || k + 1 == tries) return why;
    } catch (const ConfigError&) {
      if (k + 1 == tries) throw;
    }
  }
}

}  // namespace

std::string_view split_name(InstanceSplit split) {
  return split == InstanceSplit::kTrain ? "train" : "test";
}

InstanceSplit parse_split(std::string_view name) {
  if (name == "train") return InstanceSplit::kTrain;
  if (name == "test") return InstanceSplit::kTest;
  throw std::invalid_argument(
      fmt::format("unknown split '{}': expected \"test\" or \"train\"", name));
}

std::uint64_t instance_seed(InstanceSplit split, std::uint64_t episode_seed) {
  std::uint64_t x = episode_seed ^ 0x5A17C0DE5EEDULL;
  const std::uint64_t mixed = Rng::splitmix64(x);
  return (mixed << 1) | (split == InstanceSplit::kTest ? 1U : 0U);
}

namespace {

// The instance as the distribution writes it (its own observation and name).
InstanceDraw draw_from(const ScenarioDistribution& d, InstanceSplit split,
                       std::uint64_t episode_seed, InstanceCheck check) {
  const std::uint64_t seed = instance_seed(split, episode_seed);
  std::string last_reason;
  for (int attempt = 0; attempt < d.random.max_attempts; ++attempt) {
    try {
      Scenario s;
      if (Rejection why = draw_once(d, derive_seed(seed, static_cast<std::uint64_t>(attempt)), s)) {
        last_reason = std::move(*why);
        continue;
      }
      if (d.random.current_weaker_than_auv && check != nullptr) {
        std::string why = check(s);
        if (!why.empty()) {
          last_reason = std::move(why);
          continue;
        }
      }
      return {std::move(s), attempt + 1};
    } catch (const ConfigError& error) {
      last_reason = error.what();
    }
  }
  throw ConfigError(fmt::format(
      "{}: no feasible instance in {} draws (random.max_attempts) for the {} instance of episode "
      "seed {}; the last draw was refused: {}",
      d.source_name, d.random.max_attempts, split_name(split), episode_seed, last_reason));
}

}  // namespace

InstanceDraw draw_instance(const Scenario& scenario, InstanceSplit split,
                           std::uint64_t episode_seed, InstanceCheck check) {
  if (!scenario.distribution) return {scenario, 1};
  if (needs_instance_check(scenario) && check == nullptr) {
    throw std::logic_error(
        "draw_instance: random.current_weaker_than_auv needs the physics check "
        "(sim/instance_feasibility.h); without it the draw would differ from the env's");
  }
  InstanceDraw draw = draw_from(*scenario.distribution, split, episode_seed, check);
  // The observation and name are the caller's (a learner's observation settings, a transfer
  // evaluation's, apply to every instance).
  draw.scenario.observation = scenario.observation;
  draw.scenario.name = scenario.name;
  return draw;
}

bool needs_instance_check(const Scenario& scenario) {
  return scenario.distribution && scenario.distribution->random.current_weaker_than_auv;
}

std::string distribution_summary(const Scenario& scenario) {
  if (!scenario.distribution) return {};
  const ScenarioDistribution& d = *scenario.distribution;
  std::string out;
  for (const Leaf& leaf : d.leaves) out += fmt::format("{}: {}\n", leaf.path, leaf.dist.text());
  const RandomSpec& r = d.random;
  if (r.target) out += fmt::format("random.target: start within {} m\n", r.target->start_within_m);
  if (r.auv_starts) {
    out +=
        fmt::format("random.auv_starts: distance {}, bearing {}, cluster radius {}, spacing {} m\n",
                    r.auv_starts->distance_m.text(), r.auv_starts->bearing_rad.text(),
                    r.auv_starts->cluster_radius_m.text(), r.auv_starts->min_spacing_m);
  }
  if (r.vortices) {
    out += fmt::format(
        "random.vortices: count {}, core radius {}, {} {}\n", r.vortices->count.text(),
        r.vortices->core_radius_m.text(), r.vortices->peak_speed_mps ? "peak speed" : "strength",
        (r.vortices->peak_speed_mps ? *r.vortices->peak_speed_mps : *r.vortices->strength_m2ps)
            .text());
  }
  if (r.obstacles) {
    out += fmt::format("random.obstacles: count {}, radius {}\n", r.obstacles->count.text(),
                       r.obstacles->radius_m.text());
  }
  if (r.current_weaker_than_auv) {
    out +=
        "random.current_weaker_than_auv: the drift weaker than the AUVs somewhere along the "
        "target's path\n";
  }
  if (r.rotation != Rotation::kNone || r.reflection) {
    out += fmt::format("random: rotation {}, reflection {}\n",
                       r.rotation == Rotation::kAny            ? "any"
                       : r.rotation == Rotation::kQuarterTurns ? "quarter-turns"
                                                               : "none",
                       r.reflection);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Reading a distribution (called by the scenario loader)

namespace config_detail {

bool table_is_distribution(const toml::table& table) {
  if (table.contains("random")) return true;
  bool found = false;
  const auto visit = [&](const auto& self, const toml::node& node) -> void {
    if (found) return;
    if (config_detail::is_distribution_value(node)) {
      found = true;
      return;
    }
    if (const toml::table* t = node.as_table()) {
      for (const auto& [key, value] : *t) self(self, value);
    } else if (const toml::array* a = node.as_array()) {
      for (const toml::node& e : *a) self(self, e);
    }
  };
  visit(visit, table);
  return found;
}

Scenario read_distribution(const toml::table& table, std::string_view source_name,
                           const std::filesystem::path& base_directory) {
  auto d = std::make_shared<ScenarioDistribution>();
  d->source_name = source_name;
  d->base_directory = base_directory;
  d->spec = table;
  SourceMap sources(source_name);
  std::vector<Step> steps;
  find_leaves(table, "", "", false, steps, sources, d->leaves);

  // Each leaf against its key: a numeric key's range holds the whole support, other keys take
  // only a choice of their values; observation and name keys are not random.
  const std::vector<KeyInfo> keys = scenario_keys(Scenario{});
  for (const Leaf& leaf : d->leaves) {
    const toml::node& node =
        *node_at(const_cast<toml::table&>(table), leaf.steps, leaf.steps.size());
    const DistError err(sources, leaf.path);
    const auto info = std::find_if(keys.begin(), keys.end(),
                                   [&](const KeyInfo& k) { return k.path == leaf.key_path; });
    if (info == keys.end()) {
      err.fail(node,
               "is not a scenario key that takes a distribution (docs/reference/"
               "scenario-keys.md lists the keys)");
    }
    const bool current_source =
        info->table == "current" && (info->key == "source" || info->key == "file");
    if (info->table == "observation" || leaf.key_path == "name" || leaf.key_path == "description" ||
        current_source) {
      err.fail(node,
               "cannot be random (the observation layout, the name and the current's "
               "source are one per scenario)");
    }
    if (info->is_vector && !leaf.component) {
      err.fail(node,
               "give one distribution per component: [{ uniform = [...] }, { uniform = "
               "[...] }]");
    }
    if (info->is_number) {
      if (info->integer && leaf.dist.kind != Dist::Kind::kInt &&
          leaf.dist.kind != Dist::Kind::kChoice) {
        err.fail(node, fmt::format("is an integer key: use {{ int = [lo, hi] }} or {{ choice = "
                                   "[...] }} (got {})",
                                   leaf.dist.text()));
      }
      if (leaf.dist.kind == Dist::Kind::kChoice) {
        for (const toml::node& c : leaf.dist.choices) {
          if (!c.is_number() || (info->integer && !c.is_integer())) {
            err.fail(node, fmt::format("choice values must be {} (got {})",
                                       info->integer ? "integers" : "numbers", describe(c)));
          }
        }
      }
      const auto [lo, hi] = leaf.dist.support();
      if (!info->bounds.contains(lo) || !info->bounds.contains(hi)) {
        err.fail(node, fmt::format("{} leaves the key's allowed range {}", leaf.dist.text(),
                                   info->range));
      }
    } else {
      if (leaf.dist.kind != Dist::Kind::kChoice) {
        err.fail(node, fmt::format("is not numeric: only {{ choice = [...] }} of its values "
                                   "applies (got {})",
                                   leaf.dist.text()));
      }
      // Each value read as the key would read it (types and enum names).
      for (std::size_t k = 0; k < leaf.dist.choices.size(); ++k) {
        toml::table trial = table;
        trial.erase("random");
        put_value(trial, leaf, leaf.dist.choices[k]);
        for (const Leaf& other : d->leaves) {
          if (&other != &leaf) put_lower(trial, other);
        }
        SourceMap trial_sources(source_name);
        TableReader root(trial, "", {}, trial_sources);
        try {
          (void)read_scenario_table(root);
        } catch (const ConfigError& e) {
          err.fail(node, fmt::format("choice value {} ({}): {}", k,
                                     format_value(leaf.dist.choices[k]), e.what()));
        }
      }
    }
  }

  if (const toml::node* random = table.get("random")) {
    if (!random->is_table()) {
      throw ConfigError(fmt::format("{}random: expected a table, got {}",
                                    sources.at(random->source().begin), describe(*random)));
    }
    d->random = read_random(*random->as_table(), sources);
    d->has_random = true;
  }

  // The rules that hold for every instance.
  // The file's keys and types, read once with every distribution at its lower end, so that a
  // misspelt key is reported as such (not as an infeasible draw).
  {
    toml::table trial = table;
    trial.erase("random");
    for (const Leaf& leaf : d->leaves) put_lower(trial, leaf);
    SourceMap trial_sources(source_name);
    TableReader root(trial, "", trial.source().begin, trial_sources);
    const Scenario resolved = read_scenario_table(root);
    root.reject_unknown_keys();
    // The distribution as written from now on: every key (as a fixed scenario writes them), the
    // distributions in their places and [random].
    toml::table full = scenario_to_table(resolved);
    for (const Leaf& leaf : d->leaves) {
      put_value(full, leaf,
                *node_at(const_cast<toml::table&>(table), leaf.steps, leaf.steps.size()));
    }
    if (const toml::node* random = table.get("random")) full.insert_or_assign("random", *random);
    d->spec = std::move(full);
    d->values = d->spec;
    d->values.erase("random");
  }
  // One instance (the nominal); when none is feasible this is the error. The physics rules
  // (random.current_weaker_than_auv) are not applied to it: config cannot evaluate a current,
  // and the nominal serves only as the distribution's representative (its layout, its keys).
  Scenario nominal = draw_from(*d, InstanceSplit::kTrain, 0, nullptr).scenario;
  const bool obstacles_vary = d->random.obstacles && !d->random.obstacles->count.is_constant();
  if (obstacles_vary && nominal.observation.nearest_obstacles == 0) {
    throw ConfigError(fmt::format(
        "{}: observation.nearest_obstacles: must be >= 1 when the number of obstacles varies "
        "(random.obstacles.count is {}): the observation would change size between instances",
        source_name, d->random.obstacles->count.text()));
  }
  const bool transforms = d->random.rotation != Rotation::kNone || d->random.reflection;
  if (transforms && (nominal.current.model != CurrentModel::kLambOseen ||
                     nominal.current.source != CurrentSource::kAnalytic)) {
    throw ConfigError(fmt::format(
        "{}: random.rotation/reflection: apply only to the Lamb–Oseen current without a "
        "gridded file (the double gyre and a NetCDF grid are fixed to their axes)",
        source_name));
  }
  if (nominal.current.source == CurrentSource::kNetcdf) {
    // The file as the loader resolved it, so that the written distribution reads back anywhere.
    for (toml::table* t : {&d->spec, &d->values}) {
      toml::table* current = (*t)["current"].as_table();
      current->insert_or_assign("file", nominal.current.file);
      current->insert_or_assign("file_checksum", nominal.current.file_checksum);
    }
  }
  nominal.distribution = d;
  return nominal;
}

const toml::table& distribution_table(const ScenarioDistribution& distribution) {
  return distribution.spec;
}

}  // namespace config_detail

}  // namespace auvtrack
