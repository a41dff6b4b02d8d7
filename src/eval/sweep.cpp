#include "eval/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <stdexcept>

#include "config/scenario_loader.h"
#include "config/toml_reader.h"
#include "config/train_config_loader.h"
#include "core/atomic_file.h"
#include "core/directory_lock.h"
#include "core/rng.h"
#include "eval/markdown_format.h"
#include "eval/suite.h"
#include "report/figures.h"
#include "report/gnuplot.h"
#include "report/html_report.h"

namespace auvtrack {

namespace fs = std::filesystem;

namespace {

// The [train] keys an experiment sets for every run (run_train_config): a sweep cannot vary them.
constexpr std::string_view kExperimentKeys[] = {"episodes", "total_steps", "threads"};

std::string trimmed(const std::string& text) {
  const std::size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const std::size_t end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

// `text` as one TOML value, or nothing when it is not one.
std::optional<toml::table> parse_value_document(const std::string& text) {
  toml::table document;
  try {
    document = toml::parse("v = " + text + "\n");
  } catch (const toml::parse_error&) {
    return std::nullopt;
  }
  if (document.size() != 1 || !document.contains("v")) return std::nullopt;
  return document;
}

bool holds_table(const toml::node& node) {
  if (node.is_table()) return true;
  if (const toml::array* array = node.as_array()) {
    return std::any_of(array->begin(), array->end(),
                       [](const toml::node& element) { return holds_table(element); });
  }
  return false;
}

// The canonical text of the TOML value `text` (config_detail::format_value), or
// std::invalid_argument naming the option.
std::string canonical_value(const std::string& text, const std::string& option) {
  const std::optional<toml::table> document = parse_value_document(text);
  if (!document) {
    throw std::invalid_argument(fmt::format(
        "{}: '{}' is not a TOML value (a number such as 3e-4, a string in double quotes such as "
        "\"masac\", true or false, or an array such as [64, 64])",
        option, text));
  }
  if (holds_table(*document->get("v"))) {
    throw std::invalid_argument(fmt::format(
        "{}: '{}' holds a table; [train] keys take numbers, strings, booleans and arrays", option,
        text));
  }
  return config_detail::format_value(*document->get("v"));
}

// A copy of the value node of canonical text `text` (copies carry no source position, so the
// loader's messages name the point instead of a place in a text the user never saw).
std::unique_ptr<toml::node> value_node(const std::string& text) {
  const std::optional<toml::table> document = parse_value_document(text);
  if (!document) throw std::logic_error("sweep value '" + text + "' is not TOML");
  const toml::node& node = *document->get("v");
  std::unique_ptr<toml::node> copy;
  node.visit([&](const auto& n) { copy = std::make_unique<std::decay_t<decltype(n)>>(n); });
  return copy;
}

nlohmann::json toml_to_json(const toml::node& node) {
  if (const auto* v = node.as_boolean()) return v->get();
  if (const auto* v = node.as_integer()) return v->get();
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_string()) return v->get();
  if (const auto* array = node.as_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const toml::node& element : *array) out.push_back(toml_to_json(element));
    return out;
  }
  return config_detail::format_value(node);  // dates and the like: as TOML text
}

// The key of "KEY=..." checked against sweep_key_names(); `option` is "--grid" or "--random".
std::pair<std::string, std::string> split_spec(const std::string& spec, const std::string& option,
                                               const std::string& form) {
  const std::size_t equals = spec.find('=');
  if (equals == std::string::npos) {
    throw std::invalid_argument(
        fmt::format("{} '{}': expected {} (no '=' in it)", option, spec, form));
  }
  const std::string key = trimmed(spec.substr(0, equals));
  if (key.empty()) {
    throw std::invalid_argument(
        fmt::format("{} '{}': empty key before '=' (expected {})", option, spec, form));
  }
  if (std::find(std::begin(kExperimentKeys), std::end(kExperimentKeys), key) !=
      std::end(kExperimentKeys)) {
    throw std::invalid_argument(fmt::format(
        "{} {}: the experiment sets {} for every run (the run length comes from --budget or "
        "--total-steps, each run has one thread); it cannot be swept",
        option, key, key));
  }
  const std::vector<std::string> keys = sweep_key_names();
  if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
    const std::string_view suggestion = config_detail::closest_match(key, keys);
    throw std::invalid_argument(
        suggestion.empty()
            ? fmt::format("{} {}: not a [train] key; the keys (docs/reference/train-keys.md): {}",
                          option, key, fmt::join(keys, ", "))
            : fmt::format("{} {}: not a [train] key (did you mean '{}'?)", option, key,
                          suggestion));
  }
  return {key, spec.substr(equals + 1)};
}

// The values of a comma list, canonical, each at most once, at least one.
std::vector<std::string> parse_value_list(const std::string& list, const std::string& option) {
  if (trimmed(list).empty()) throw std::invalid_argument(option + ": no values");
  std::vector<std::string> values;
  for (const std::string& piece : split_top_level(list, option)) {
    if (piece.empty()) throw std::invalid_argument(option + ": empty value in the list");
    std::string value = canonical_value(piece, option);
    if (std::find(values.begin(), values.end(), value) != values.end()) {
      throw std::invalid_argument(fmt::format("{}: value {} is listed twice", option, value));
    }
    values.push_back(std::move(value));
  }
  return values;
}

// A number of a distribution: finite, integer or float.
double parse_number(const std::string& text, const std::string& option, const char* what) {
  const std::optional<toml::table> document = parse_value_document(trimmed(text));
  const toml::node* node = document ? document->get("v") : nullptr;
  if (node && node->is_number()) {
    const double value = node->is_integer() ? static_cast<double>(node->as_integer()->get())
                                            : node->as_floating_point()->get();
    if (std::isfinite(value)) return value;
  }
  throw std::invalid_argument(
      fmt::format("{}: {} '{}' is not a finite number", option, what, trimmed(text)));
}

std::int64_t parse_integer(const std::string& text, const std::string& option, const char* what) {
  const std::optional<toml::table> document = parse_value_document(trimmed(text));
  const toml::node* node = document ? document->get("v") : nullptr;
  if (node && node->is_integer()) return node->as_integer()->get();
  throw std::invalid_argument(
      fmt::format("{}: {} '{}' is not an integer", option, what, trimmed(text)));
}

void check_distinct_keys(const std::vector<std::string>& keys, const std::string& option) {
  std::set<std::string> seen;
  for (const std::string& key : keys) {
    if (!seen.insert(key).second) {
      throw std::invalid_argument(fmt::format("{} {}: the key is given twice", option, key));
    }
  }
}

// Uniform in [0, n) without modulo bias (n >= 1; n = 0 means 2^64).
std::uint64_t uniform_below(Rng& rng, std::uint64_t n) {
  if (n == 0) return rng.next_u64();
  const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n: the draws below it are rejected
  while (true) {
    const std::uint64_t r = rng.next_u64();
    if (r >= threshold) return r % n;
  }
}

std::string draw(const RandomAxis& axis, Rng& rng) {
  switch (axis.kind) {
    case RandomAxis::Kind::kUniform:
      return config_detail::format_double(
          std::clamp(rng.uniform(axis.lo, axis.hi), axis.lo, axis.hi));
    case RandomAxis::Kind::kLogUniform:
      return config_detail::format_double(std::clamp(
          std::exp(rng.uniform(std::log(axis.lo), std::log(axis.hi))), axis.lo, axis.hi));
    case RandomAxis::Kind::kInt: {
      const std::uint64_t span =
          static_cast<std::uint64_t>(axis.int_hi) - static_cast<std::uint64_t>(axis.int_lo) + 1;
      const std::uint64_t offset = uniform_below(rng, span);
      return std::to_string(
          static_cast<std::int64_t>(static_cast<std::uint64_t>(axis.int_lo) + offset));
    }
    case RandomAxis::Kind::kChoice:
      return axis.choices[uniform_below(rng, axis.choices.size())];
  }
  throw std::logic_error("unknown distribution");
}

}  // namespace

std::vector<std::string> sweep_key_names() {
  std::vector<std::string> keys;
  for (auto&& [key, node] : train_config_to_table(TrainConfig{})) {
    const std::string name(key.str());
    if (name == "preset") continue;  // the loader's, chosen by a file's `base`
    if (std::find(std::begin(kExperimentKeys), std::end(kExperimentKeys), name) !=
        std::end(kExperimentKeys)) {
      continue;
    }
    keys.push_back(name);
  }
  return keys;
}

std::vector<std::string> split_top_level(const std::string& text, const std::string& option) {
  std::vector<std::string> pieces;
  std::string current;
  std::vector<char> open;  // the closing brackets awaited
  char quote = 0;          // inside a string: its quote character
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      current += c;
      if (quote == '"' && c == '\\' && i + 1 < text.size()) {
        current += text[++i];  // an escape: the next character does not end the string
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      open.push_back(c == '[' ? ']' : '}');
    } else if (c == ']' || c == '}') {
      if (open.empty() || open.back() != c) {
        throw std::invalid_argument(
            fmt::format("{}: unbalanced '{}' in '{}'", option, std::string(1, c), text));
      }
      open.pop_back();
    } else if (c == ',' && open.empty()) {
      pieces.push_back(trimmed(current));
      current.clear();
      continue;
    }
    current += c;
  }
  if (quote != 0) {
    throw std::invalid_argument(fmt::format("{}: unterminated string in '{}'", option, text));
  }
  if (!open.empty()) {
    throw std::invalid_argument(
        fmt::format("{}: '{}' lacks a closing '{}'", option, text, std::string(1, open.back())));
  }
  pieces.push_back(trimmed(current));
  return pieces;
}

GridAxis parse_grid_spec(const std::string& spec) {
  const auto [key, list] = split_spec(spec, "--grid", "KEY=V1,V2,...");
  return {key, parse_value_list(list, "--grid " + key)};
}

RandomAxis parse_random_spec(const std::string& spec) {
  constexpr const char* kForm =
      "KEY=uniform:LO:HI, KEY=loguniform:LO:HI, KEY=int:LO:HI or KEY=choice:V1,V2,...";
  const auto [key, dist] = split_spec(spec, "--random", kForm);
  const std::string option = "--random " + key;
  RandomAxis axis;
  axis.key = key;
  const std::size_t colon = dist.find(':');
  const std::string kind = trimmed(dist.substr(0, colon));
  const std::string rest = colon == std::string::npos ? "" : dist.substr(colon + 1);
  if (kind == "choice") {
    if (colon == std::string::npos) {
      throw std::invalid_argument(option + ": expected choice:V1,V2,...");
    }
    axis.kind = RandomAxis::Kind::kChoice;
    axis.choices = parse_value_list(rest, option);
    return axis;
  }
  if (kind != "uniform" && kind != "loguniform" && kind != "int") {
    throw std::invalid_argument(fmt::format(
        "{}: unknown distribution '{}' (expected uniform:LO:HI, loguniform:LO:HI, int:LO:HI or "
        "choice:V1,V2,...)",
        option, kind));
  }
  const std::size_t second = rest.find(':');
  if (colon == std::string::npos || second == std::string::npos ||
      rest.find(':', second + 1) != std::string::npos) {
    throw std::invalid_argument(fmt::format("{}: expected {}:LO:HI, got '{}'", option, kind, dist));
  }
  const std::string lo_text = rest.substr(0, second);
  const std::string hi_text = rest.substr(second + 1);
  if (kind == "int") {
    axis.kind = RandomAxis::Kind::kInt;
    axis.int_lo = parse_integer(lo_text, option, "LO");
    axis.int_hi = parse_integer(hi_text, option, "HI");
    if (axis.int_lo > axis.int_hi) {
      throw std::invalid_argument(
          fmt::format("{}: LO {} > HI {}", option, axis.int_lo, axis.int_hi));
    }
    return axis;
  }
  axis.kind = kind == "uniform" ? RandomAxis::Kind::kUniform : RandomAxis::Kind::kLogUniform;
  axis.lo = parse_number(lo_text, option, "LO");
  axis.hi = parse_number(hi_text, option, "HI");
  if (axis.lo > axis.hi) {
    throw std::invalid_argument(
        fmt::format("{}: LO {} > HI {}", option, trimmed(lo_text), trimmed(hi_text)));
  }
  if (axis.kind == RandomAxis::Kind::kLogUniform && axis.lo <= 0.0) {
    throw std::invalid_argument(
        fmt::format("{}: loguniform needs LO > 0 (got {})", option, trimmed(lo_text)));
  }
  return axis;
}

std::string sweep_point_id(std::size_t index, std::size_t count) {
  std::size_t digits = 2;
  for (std::size_t n = 100; n < count; n *= 10) ++digits;
  return fmt::format("p{:0{}}", index, digits);
}

std::vector<SweepPoint> grid_points(const std::vector<GridAxis>& axes) {
  if (axes.empty()) throw std::invalid_argument("--grid: no axes");
  std::vector<std::string> keys;
  for (const GridAxis& axis : axes) keys.push_back(axis.key);
  check_distinct_keys(keys, "--grid");
  std::size_t count = 1;
  for (const GridAxis& axis : axes) {
    if (axis.values.empty()) throw std::invalid_argument("--grid " + axis.key + ": no values");
    count *= axis.values.size();  // each factor <= what one argument holds: no overflow first
    if (count > kMaxSweepPoints) {
      std::vector<std::string> sizes;
      for (const GridAxis& a : axes) sizes.push_back(std::to_string(a.values.size()));
      throw std::invalid_argument(fmt::format("--grid: {} points, more than the {} a sweep runs",
                                              fmt::join(sizes, " x "), kMaxSweepPoints));
    }
  }
  std::vector<SweepPoint> points(count);
  for (std::size_t p = 0; p < count; ++p) {
    points[p].id = sweep_point_id(p, count);
    // Mixed radix, the last axis the fastest digit.
    std::size_t rest = p;
    std::vector<SweepOverride> reversed;
    for (std::size_t a = axes.size(); a-- > 0;) {
      const std::size_t n = axes[a].values.size();
      reversed.push_back({axes[a].key, axes[a].values[rest % n]});
      rest /= n;
    }
    points[p].overrides.assign(reversed.rbegin(), reversed.rend());
  }
  return points;
}

std::vector<SweepPoint> random_points(const std::vector<RandomAxis>& axes, int samples,
                                      std::uint64_t search_seed) {
  if (axes.empty()) throw std::invalid_argument("--random: no distributions");
  std::vector<std::string> keys;
  for (const RandomAxis& axis : axes) keys.push_back(axis.key);
  check_distinct_keys(keys, "--random");
  if (samples < 1 || static_cast<std::size_t>(samples) > kMaxSweepPoints) {
    throw std::invalid_argument(
        fmt::format("--samples: must be in [1, {}] (got {})", kMaxSweepPoints, samples));
  }
  const std::size_t count = static_cast<std::size_t>(samples);
  std::vector<SweepPoint> points(count);
  for (std::size_t p = 0; p < count; ++p) {
    points[p].id = sweep_point_id(p, count);
    Rng rng(derive_seed(search_seed, p));
    for (const RandomAxis& axis : axes) points[p].overrides.push_back({axis.key, draw(axis, rng)});
  }
  return points;
}

TrainConfig sweep_point_config(const TrainConfig& base, const SweepPoint& point,
                               const std::string& source_name) {
  toml::table overrides;
  for (const SweepOverride& o : point.overrides) {
    std::unique_ptr<toml::node> node = value_node(o.value);
    node->visit([&](auto& n) { overrides.insert_or_assign(o.key, std::move(n)); });
  }
  return train_config_from_table(overrides, source_name, base);
}

nlohmann::json sweep_overrides_json(const std::vector<SweepOverride>& overrides) {
  nlohmann::json out = nlohmann::json::object();
  for (const SweepOverride& o : overrides) out[o.key] = toml_to_json(*value_node(o.value));
  return out;
}

std::string sweep_overrides_text(const std::vector<SweepOverride>& overrides) {
  std::vector<std::string> parts;
  for (const SweepOverride& o : overrides) parts.push_back(o.key + " = " + o.value);
  return fmt::format("{}", fmt::join(parts, ", "));
}

std::vector<SweepPoint> sweep_request_points(const SweepRequest& r) {
  if (!r.grid.empty() && !r.random.empty()) {
    throw std::invalid_argument(
        "--grid and --random cannot be combined: a sweep is a grid or a random search");
  }
  if (r.random.empty()) {
    if (r.samples) throw std::invalid_argument("--samples applies to --random (random search)");
    if (r.search_seed) {
      throw std::invalid_argument("--search-seed applies to --random (random search)");
    }
  }
  if (!r.grid.empty()) {
    std::vector<GridAxis> axes;
    for (const std::string& spec : r.grid) axes.push_back(parse_grid_spec(spec));
    return grid_points(axes);
  }
  if (r.random.empty()) {
    throw std::invalid_argument(
        "give the points to sweep: --grid KEY=V1,V2,... or --random KEY=DIST with --samples K");
  }
  std::vector<RandomAxis> axes;
  for (const std::string& spec : r.random) axes.push_back(parse_random_spec(spec));
  if (!r.samples) throw std::invalid_argument("--random needs --samples K (the points to draw)");
  return random_points(axes, *r.samples, r.search_seed.value_or(kDefaultSearchSeed));
}

std::string sweep_command_line(const SweepRequest& r) {
  // Shell-quoted as the user would type the specs.
  const auto quoted = [](const std::string& text) {
    std::string out = "'";
    for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
  };
  std::string command = "auvtrack sweep --config " + r.config;
  for (const std::string& spec : r.grid) command += " --grid " + quoted(spec);
  for (const std::string& spec : r.random) command += " --random " + quoted(spec);
  if (r.samples) command += fmt::format(" --samples {}", *r.samples);
  if (!r.random.empty()) {
    command += fmt::format(" --search-seed {}", r.search_seed.value_or(kDefaultSearchSeed));
  }
  command += fmt::format(" --tasks {} --seeds {} --budget {} --eval-episodes {} --eval-seed {}",
                         r.tasks, r.seeds, r.budget, r.eval_episodes, r.eval_seed);
  if (r.total_steps > 0) command += fmt::format(" --total-steps {}", r.total_steps);
  command += fmt::format(" --jobs {} --out {}", r.jobs, r.out);
  return command;
}

namespace {

double point_mean(const nlohmann::json& point) {
  const nlohmann::json& tasks = point.at("tasks");
  if (tasks.empty()) return std::nan("");
  double sum = 0.0;
  for (const nlohmann::json& task : tasks) {
    const nlohmann::json& mean = task.at("system_success").at("mean");
    if (!mean.is_number()) return std::nan("");
    sum += mean.get<double>();
  }
  return sum / static_cast<double>(tasks.size());
}

std::string ranking_table(const nlohmann::json& sweep) {
  const std::vector<std::string> tasks = sweep.at("tasks").get<std::vector<std::string>>();
  std::string md = "| rank | point | overrides | mean system success |";
  for (const std::string& task : tasks) md += fmt::format(" {} |", task);
  md += "\n|---|---|---|---|";
  for (std::size_t k = 0; k < tasks.size(); ++k) md += "---|";
  md += "\n";
  const nlohmann::json& points = sweep.at("points");
  for (const nlohmann::json& id : sweep.at("ranking")) {
    const auto point = std::find_if(points.begin(), points.end(),
                                    [&](const nlohmann::json& p) { return p.at("id") == id; });
    if (point == points.end()) continue;
    md += fmt::format("| {} | {} | `{}` | {} |", point->at("rank").get<int>(),
                      point->at("id").get<std::string>(),
                      point->at("overrides_text").get<std::string>(),
                      fixed_or_dash(point->at("mean_system_success"), 3));
    for (const nlohmann::json& task : point->at("tasks")) {
      md += fmt::format(" {} |", with_ci(task.at("system_success"), 3));
    }
    md += "\n";
  }
  return md;
}

}  // namespace

std::vector<std::size_t> rank_sweep_points(const nlohmann::json& points) {
  std::vector<std::size_t> order(points.size());
  std::vector<double> means(points.size());
  for (std::size_t p = 0; p < points.size(); ++p) {
    order[p] = p;
    means[p] = point_mean(points[p]);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool fa = std::isfinite(means[a]);
    const bool fb = std::isfinite(means[b]);
    if (fa != fb) return fa;
    return fa && means[a] > means[b];
  });
  return order;
}

std::string sweep_report_markdown(const nlohmann::json& sweep) {
  const std::int64_t total_steps = sweep.at("total_steps").get<std::int64_t>();
  std::string md = fmt::format(
      "# auvtrack sweep\n\n{}- base config `{}`, {} "
      "search, {} points; tasks {}; budget {}{}, seeds 1..{} per point and task, {} evaluation "
      "episodes per run (evaluation seed {}, disjoint from training)\n\n"
      "Points ranked by the mean over tasks of the system success; per task: mean over seeds × "
      "episodes [95% bootstrap CI over both levels]. Success rates as "
      "docs/model.md#success-metrics defines them; each point's config is "
      "points/<point>/config.toml, its report per task points/<point>/tasks/<task>/report.md.\n\n",
      report_context_markdown(sweep), sweep.at("config").get<std::string>(),
      sweep.at("search").get<std::string>(), sweep.at("points").size(),
      fmt::join(sweep.at("tasks").get<std::vector<std::string>>(), ", "),
      sweep.at("budget").get<std::string>(),
      total_steps > 0 ? fmt::format(" ({} env decisions per run)", total_steps) : "",
      sweep.at("seeds").get<int>(), sweep.at("eval_episodes").get<int>(),
      sweep.at("eval_seed").get<std::uint64_t>());
  md += "## Ranking\n\n" + ranking_table(sweep);
  const nlohmann::json& points = sweep.at("points");
  const auto best = std::find_if(points.begin(), points.end(), [&](const nlohmann::json& p) {
    return p.at("id") == sweep.at("best");
  });
  if (best != points.end()) {
    md += fmt::format(
        "\n## Best point\n\n{} (`{}`): its config is best.toml. Train with it:\n\n    {}\n\n"
        "best.toml keeps the base config's run length (`episodes`, `total_steps`); the sweep's "
        "runs trained for the budget above.\n",
        best->at("id").get<std::string>(), best->at("overrides_text").get<std::string>(),
        sweep.at("train_command").get<std::string>());
  }
  return md;
}

SweepOutcome run_sweep(const SweepRequest& request, const ExperimentHooks& hooks) {
  // Everything that can be refused is refused before any training.
  if (request.out.empty()) throw std::invalid_argument("--out: the sweep directory is required");
  const std::vector<SweepPoint> points = sweep_request_points(request);
  const std::vector<SuiteTask> tasks = parse_task_list(request.tasks);
  const std::string config_argument = resolved_scenario_argument(request.config);
  const TrainConfig base = load_train_config(request.config);
  const std::string search = request.grid.empty() ? "random" : "grid";
  std::vector<TrainConfig> configs;
  for (const SweepPoint& point : points) {
    configs.push_back(sweep_point_config(base, point,
                                         fmt::format("--{} point {} ({})", search, point.id,
                                                     sweep_overrides_text(point.overrides))));
  }
  const std::vector<Scenario> scenarios = load_task_scenarios(tasks);
  if (!hooks.load_learned_policy) {
    throw std::runtime_error(
        "this auvtrack was built without LibTorch: a sweep trains every point; install "
        "libtorch-dev (scripts/install-deps.sh) and rebuild");
  }
  if (request.figures) report::find_gnuplot();
  SuiteRequest shared;  // the experiment options a suite task plan reads
  shared.seeds = request.seeds;
  shared.budget = request.budget;
  shared.eval_episodes = request.eval_episodes;
  shared.eval_seed = request.eval_seed;
  shared.total_steps = request.total_steps;
  const fs::path out = fs::absolute(request.out).lexically_normal();
  // plans[p * tasks + t]; TrainingJob points into it, so it is not resized after this.
  std::vector<ExperimentPlan> plans;
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (const SuiteTask& task : tasks) {
      ExperimentPlan plan = suite_task_plan(shared, task, {algorithm_name(configs[p].algorithm)});
      plan.config = (out / "points" / points[p].id / "config.toml").string();
      plans.push_back(std::move(plan));
    }
  }

  nlohmann::json wanted = {{"config", config_argument},
                           {"base_config", train_config_to_toml(base)},
                           {"search", search},
                           {"points", nlohmann::json::array()},
                           {"tasks", nlohmann::json::array()},
                           {"seeds", request.seeds},
                           {"budget", request.budget},
                           {"eval_episodes", request.eval_episodes},
                           {"eval_seed", request.eval_seed},
                           {"total_steps", request.total_steps}};
  for (const SweepPoint& point : points) {
    wanted["points"].push_back(
        {{"id", point.id}, {"overrides", sweep_overrides_json(point.overrides)}});
  }
  for (const SuiteTask& task : tasks) wanted["tasks"].push_back(task.scenario);
  check_or_write_plan_json(out, "sweep-plan.json", wanted, "sweep");
  const DirectoryLock lock(out, "`auvtrack sweep`");

  ExperimentBatch batch;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const fs::path point_dir = out / "points" / points[p].id;
    fs::create_directories(point_dir);
    write_file_atomically(point_dir / "config.toml", train_config_to_toml(configs[p]));
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      batch.add(point_dir / "tasks" / tasks[t].name, plans[p * tasks.size() + t], scenarios[t],
                configs[p], points[p].id + "/" + tasks[t].name + "/");
    }
  }
  const std::vector<fs::path>& dirs = batch.dirs;
  const std::vector<std::vector<ExperimentRun>>& runs = batch.runs;

  const TrainingOptions training =
      experiment_training_options(request.jobs, request.plain_progress, hooks, true);
  if (!train_jobs(batch.jobs, batch.learning_runs, training)) return {};

  const ReportContext context = report_context_now(sweep_command_line(request));
  nlohmann::json sweep = {{"out", out.string()},
                          {"config", config_argument},
                          {"search", search},
                          {"tasks", nlohmann::json::array()},
                          {"seeds", request.seeds},
                          {"budget", request.budget},
                          {"eval_episodes", request.eval_episodes},
                          {"eval_seed", request.eval_seed},
                          {"total_steps", request.total_steps},
                          {"statistics",
                           "per point and task: mean over seeds x episodes with a 95% two-level "
                           "bootstrap CI (2000 resamples, each redrawing the training seeds, then "
                           "the episodes within each drawn seed)"},
                          {"ranking_method",
                           "points ordered by the mean over tasks of the system success mean, "
                           "highest first; ties in point order"},
                          {"points", nlohmann::json::array()}};
  put_report_context(sweep, context);
  if (!request.random.empty()) {
    sweep["samples"] = *request.samples;
    sweep["search_seed"] = request.search_seed.value_or(kDefaultSearchSeed);
  }
  for (const SuiteTask& task : tasks) sweep["tasks"].push_back(task.name);
  // One evaluation per task over every point's runs (they share the scenario and the
  // evaluation episodes), so that its threads stay busy when a point has few runs.
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    std::vector<ExperimentRun> task_runs;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const std::vector<ExperimentRun>& these = runs[p * tasks.size() + t];
      task_runs.insert(task_runs.end(), these.begin(), these.end());
    }
    evaluate_runs(task_runs, scenarios[t], plans[t],
                  {request.plain_progress, hooks.load_learned_policy, hooks.load_best_policy});
  }
  for (std::size_t p = 0; p < points.size(); ++p) {
    nlohmann::json point = {{"id", points[p].id},
                            {"overrides", sweep_overrides_json(points[p].overrides)},
                            {"overrides_text", sweep_overrides_text(points[p].overrides)},
                            {"algorithm", algorithm_name(configs[p].algorithm)},
                            {"config", "points/" + points[p].id + "/config.toml"},
                            {"tasks", nlohmann::json::array()}};
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      const std::size_t e = p * tasks.size() + t;
      const nlohmann::json report =
          experiment_report_json(plans[e], dirs[e], runs[e], scenarios[t], context);
      write_file_atomically(dirs[e] / "report.json", report.dump(2) + "\n");
      write_file_atomically(dirs[e] / "report.md", experiment_report_markdown(report, plans[e]));
      const nlohmann::json& statistics = report.at("algorithms").at(0);
      point["tasks"].push_back({{"name", tasks[t].name},
                                {"system_success", statistics.at("system_success")},
                                {"mean_per_auv_success", statistics.at("mean_per_auv_success")},
                                {"collisions_per_episode", statistics.at("collisions_per_episode")},
                                {"report", fs::relative(dirs[e] / "report.json", out).string()}});
    }
    point["mean_system_success"] = std::isfinite(point_mean(point))
                                       ? nlohmann::json(point_mean(point))
                                       : nlohmann::json(nullptr);
    sweep["points"].push_back(std::move(point));
  }
  const std::vector<std::size_t> order = rank_sweep_points(sweep["points"]);
  sweep["ranking"] = nlohmann::json::array();
  for (std::size_t r = 0; r < order.size(); ++r) {
    sweep["points"][order[r]]["rank"] = static_cast<int>(r + 1);
    sweep["ranking"].push_back(sweep["points"][order[r]]["id"]);
  }
  const std::size_t best = order.front();
  sweep["best"] = points[best].id;
  sweep["train_command"] =
      fmt::format("auvtrack train --config {} --scenario {} --seed 1 --out runs/best",
                  (out / "best.toml").string(), tasks.front().scenario);
  write_file_atomically(
      out / "best.toml",
      fmt::format("# The best point of the sweep {}: {} ({}), mean system success {} over {}.\n"
                  "# Train with it: {}\n",
                  out.string(), points[best].id, sweep_overrides_text(points[best].overrides),
                  fixed_or_dash(sweep["points"][best]["mean_system_success"], 3),
                  fmt::join(sweep["tasks"].get<std::vector<std::string>>(), ", "),
                  sweep["train_command"].get<std::string>()) +
          train_config_to_toml(configs[best]));
  write_file_atomically(out / "sweep.json", sweep.dump(2) + "\n");
  std::string md = sweep_report_markdown(sweep);
  if (request.figures) {
    fs::create_directories(out / "figures");
    report::draw_sweep_success(out / "sweep.json", out / "figures" / "sweep_success.png");
    md += fmt::format(
        "\n## Figure\n\n![System success of the best {} points per task, with 95% "
        "CIs](figures/sweep_success.png)\n",
        std::min(points.size(), report::kSweepFigurePoints));
  }
  write_file_atomically(out / "sweep.md", md);
  report::write_html_report(out);
  return {true, ranking_table(sweep)};
}

}  // namespace auvtrack
