// The compiled half of the Python package: `auvtrack._auvtrack`. Thin bindings over the C++
// library; the Python-facing API (PettingZoo / Gymnasium wrappers, spaces, rendering) lives in
// python/auvtrack/*.py on top of it.
//
// Errors: ConfigError → auvtrack.ConfigError (a ValueError), std::invalid_argument → ValueError,
// other std::logic_error / std::runtime_error → RuntimeError (pybind11's default translation);
// an unknown scenario override → KeyError.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "config/scenario.h"
#include "config/scenario_distribution.h"
#include "config/scenario_loader.h"
#include "control/policy.h"
#include "env/tracking_env.h"
#include "env/vector_env.h"
#include "eval/evaluate.h"
#include "eval/metrics_json.h"

#if AUVTRACK_HAVE_TORCH
#include "rl/learned_policy.h"
#include "rl/torch_threads.h"
#endif

#ifndef AUVTRACK_VERSION
#define AUVTRACK_VERSION "unknown"
#endif

namespace py = pybind11;

namespace auvtrack::python {

namespace {

// ---------------------------------------------------------------------------------------------
// Conversions

py::object json_to_py(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const nlohmann::json& item : j) out.append(json_to_py(item));
      return out;
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (auto it = j.begin(); it != j.end(); ++it)
        out[py::str(it.key())] = json_to_py(it.value());
      return out;
    }
    default:
      return py::none();
  }
}

// The episode metrics in the JSON form of `auvtrack simulate` (NaN and "never" become None).
py::dict metrics_to_py(const EpisodeMetrics& metrics) {
  return json_to_py(episode_metrics_json(metrics)).cast<py::dict>();
}

py::object toml_to_py(const toml::node& node) {
  if (const toml::table* table = node.as_table()) {
    py::dict out;
    for (auto&& [key, value] : *table) out[py::str(std::string(key.str()))] = toml_to_py(value);
    return out;
  }
  if (const toml::array* array = node.as_array()) {
    py::list out;
    for (const toml::node& item : *array) out.append(toml_to_py(item));
    return out;
  }
  if (const auto* s = node.as_string()) return py::str(s->get());
  if (const auto* i = node.as_integer()) return py::int_(i->get());
  if (const auto* d = node.as_floating_point()) return py::float_(d->get());
  if (const auto* b = node.as_boolean()) return py::bool_(b->get());
  return py::none();
}

// A Python value as a TOML node, for scenario overrides. The loader does the type checks
// against the schema; this only refuses values TOML cannot hold.
std::unique_ptr<toml::node> py_to_toml(const py::handle& value, const std::string& key) {
  const py::module_ numpy = py::module_::import("numpy");
  if (py::isinstance<py::bool_>(value) || py::isinstance(value, numpy.attr("bool_"))) {
    return std::make_unique<toml::value<bool>>(value.cast<bool>());
  }
  if (py::isinstance(value, numpy.attr("ndarray"))) {
    return py_to_toml(value.attr("tolist")(), key);
  }
  if (PyFloat_Check(value.ptr()) || py::isinstance(value, numpy.attr("floating"))) {
    return std::make_unique<toml::value<double>>(value.cast<double>());
  }
  if (PyLong_Check(value.ptr()) || py::isinstance(value, numpy.attr("integer"))) {
    try {
      return std::make_unique<toml::value<std::int64_t>>(value.cast<std::int64_t>());
    } catch (const py::cast_error&) {
      throw py::value_error(fmt::format("scenario override {}: integer {} does not fit in 64 bits",
                                        key, py::str(value).cast<std::string>()));
    }
  }
  if (py::isinstance<py::str>(value)) {
    return std::make_unique<toml::value<std::string>>(value.cast<std::string>());
  }
  if (py::isinstance<py::dict>(value)) {
    auto table = std::make_unique<toml::table>();
    for (auto&& [k, v] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) {
        throw py::value_error(fmt::format("scenario override {}: table keys must be strings", key));
      }
      const std::string name = k.cast<std::string>();
      table->insert_or_assign(name, std::move(*py_to_toml(v, key + "." + name)));
    }
    return table;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    auto array = std::make_unique<toml::array>();
    std::size_t i = 0;
    for (const py::handle item : value) {
      array->push_back(std::move(*py_to_toml(item, fmt::format("{}[{}]", key, i++))));
    }
    return array;
  }
  throw py::value_error(
      fmt::format("scenario override {}: cannot express a value of type '{}' in "
                  "TOML (use bool, int, float, str, list or dict)",
                  key, py::str(value.get_type().attr("__name__")).cast<std::string>()));
}

std::string join(const std::vector<std::string>& parts, std::string_view sep) {
  std::string out;
  for (const std::string& part : parts) {
    if (!out.empty()) out += sep;
    out += part;
  }
  return out;
}

std::vector<std::string> split_override_key(const std::string& key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t cut = key.find("__", start);
    parts.push_back(key.substr(start, cut == std::string::npos ? std::string::npos : cut - start));
    if (cut == std::string::npos) break;
    start = cut + 2;
  }
  return parts;
}

[[noreturn]] void unknown_override(const std::string& key, const std::string& where,
                                   const std::string& part, const toml::node* container) {
  std::string message = fmt::format("unknown scenario override '{}': ", key);
  if (const toml::table* table = container ? container->as_table() : nullptr) {
    std::vector<std::string> names;
    for (auto&& [name, node] : *table) names.push_back(std::string(name.str()));
    message += fmt::format("no key '{}' in {} (keys there: {})", part,
                           where.empty() ? "the top level" : "[" + where + "]", join(names, ", "));
  } else if (const toml::array* array = container ? container->as_array() : nullptr) {
    message +=
        fmt::format("{} has {} elements; '{}' is not an index of it", where, array->size(), part);
  } else {
    message += fmt::format("{} is a value, not a table", where);
  }
  message += " (write TOML key paths with '__' for '.', e.g. time__max_decisions=300)";
  throw py::key_error(message);
}

// Sets `key` (TOML path in double-underscore form; array elements by index, e.g.
// obstacle__0__radius_m) in `table`. Every key of the schema is present in
// scenario_to_table's output, so a missing one is unknown.
void set_override(toml::table& root, const std::string& key, const py::handle& value) {
  const std::vector<std::string> parts = split_override_key(key);
  toml::node* container = &root;
  std::string where;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::string& part = parts[p];
    const bool last = p + 1 == parts.size();
    const std::string path =
        where.empty()
            ? part
            : (container->is_array() ? fmt::format("{}[{}]", where, part) : where + "." + part);
    toml::node* child = nullptr;
    if (toml::table* table = container->as_table()) {
      child = table->get(part);
    } else if (toml::array* array = container->as_array()) {
      const bool digits =
          !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
      if (digits && part.size() < 10 && std::stoul(part) < array->size())
        child = array->get(std::stoul(part));
    }
    if (!child) unknown_override(key, where, part, container);
    if (last && child->is_table() && py::isinstance<py::dict>(value)) {
      // A dict for a table sets the keys it names and keeps the others.
      for (auto&& [k, v] : value.cast<py::dict>()) {
        if (!py::isinstance<py::str>(k))
          throw py::key_error("scenario override keys must be strings");
        set_override(root, key + "__" + k.cast<std::string>(), v);
      }
      return;
    }
    if (last) {
      std::unique_ptr<toml::node> node = py_to_toml(value, path);
      if (toml::table* table = container->as_table()) {
        table->insert_or_assign(part, std::move(*node));
      } else {
        toml::array* array = container->as_array();
        const std::size_t index = std::stoul(part);
        array->replace(array->cbegin() + static_cast<std::ptrdiff_t>(index), std::move(*node));
      }
      return;
    }
    if (!child->is_table() && !child->is_array()) unknown_override(key, path, parts[p + 1], child);
    container = child;
    where = path;
  }
}

Scenario base_scenario(const py::handle& base, std::string& source_name) {
  if (py::isinstance<Scenario>(base)) {
    const Scenario& s = base.cast<const Scenario&>();
    source_name = fmt::format("scenario '{}'", s.name);
    return s;
  }
  const py::module_ os = py::module_::import("os");
  py::object text = py::reinterpret_borrow<py::object>(base);
  if (!py::isinstance<py::str>(base)) {
    try {
      text = os.attr("fspath")(base);
    } catch (const py::error_already_set&) {
      throw py::type_error(
          "scenario must be a preset name, a TOML file path or an auvtrack.Scenario");
    }
  }
  const std::string name = py::str(text).cast<std::string>();
  source_name = fmt::format("scenario '{}'", name);
  return load_scenario(name);
}

// load_scenario plus overrides: to a TOML table, set the keys, read it back through the one
// loader (so the checks and their messages are the loader's).
Scenario make_scenario(const py::handle& base, const py::dict& overrides) {
  std::string source_name;
  Scenario scenario = base_scenario(base, source_name);
  if (overrides.empty()) return scenario;
  toml::table table = scenario_to_table(scenario);
  for (auto&& [k, v] : overrides) {
    if (!py::isinstance<py::str>(k)) throw py::key_error("scenario override keys must be strings");
    set_override(table, k.cast<std::string>(), v);
  }
  return scenario_from_table(table, source_name + " with overrides");
}

template <class T>
py::array_t<T> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(shape);
}

// An integer argument in [lo, hi]: TypeError when it is not an int (bool included), ValueError
// naming the argument and the range when it is out of it (before any narrowing, so 2**31 is
// reported as itself rather than as a pybind11 overload mismatch).
long long int_argument(const py::handle& value, const char* where, const char* name, long long lo,
                       long long hi) {
  const bool is_int =
      !PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr()) && !PyFloat_Check(value.ptr());
  if (!is_int) {
    throw py::type_error(fmt::format("{}: {} must be an int in [{}, {}] (got {})", where, name, lo,
                                     hi, py::repr(value).cast<std::string>()));
  }
  const py::int_ number = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
  if (!number) throw py::error_already_set();
  const bool in_range = number >= py::int_(lo) && number <= py::int_(hi);
  if (!in_range) {
    throw py::value_error(fmt::format("{}: {} must be in [{}, {}] (got {})", where, name, lo, hi,
                                      py::repr(number).cast<std::string>()));
  }
  return number.cast<long long>();
}

std::uint64_t seed_argument(const py::handle& value, const char* where) {
  const bool is_int =
      !PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr()) && !PyFloat_Check(value.ptr());
  if (!is_int) {
    throw py::type_error(fmt::format("{}: seed must be an int in [0, 2**64) (got {})", where,
                                     py::repr(value).cast<std::string>()));
  }
  const py::int_ number = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
  if (!number) throw py::error_already_set();
  if (!(number >= py::int_(0) && number <= py::int_(std::numeric_limits<std::uint64_t>::max()))) {
    throw py::value_error(fmt::format("{}: seed must be in [0, 2**64) (got {})", where,
                                      py::repr(number).cast<std::string>()));
  }
  return number.cast<std::uint64_t>();
}

// Actions that numpy would silently turn into NaN: None, or an object array holding one.
// TypeError naming the argument (and the element).
void refuse_none_actions(const py::handle& actions, const char* where, const char* name) {
  if (actions.is_none()) {
    throw py::type_error(
        fmt::format("{}: {} is None; expected an array of yaw rates [rad/s] (float32 or float64)",
                    where, name));
  }
  if (!py::isinstance<py::array>(actions)) return;
  const py::array array = py::reinterpret_borrow<py::array>(actions);
  if (array.dtype().kind() != 'O') return;
  const py::list items = array.attr("ravel")().attr("tolist")();
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (!items[k].is_none()) continue;
    std::string index;
    std::size_t rest = k;
    std::vector<std::size_t> digits(static_cast<std::size_t>(array.ndim()));
    for (py::ssize_t d = array.ndim() - 1; d >= 0; --d) {
      digits[d] = rest % static_cast<std::size_t>(array.shape(d));
      rest /= static_cast<std::size_t>(array.shape(d));
    }
    for (std::size_t d = 0; d < digits.size(); ++d)
      index += (d ? ", " : "") + std::to_string(digits[d]);
    throw py::type_error(
        fmt::format("{}: {}[{}] is None; expected a yaw rate [rad/s]", where, name, index));
  }
}

// ---------------------------------------------------------------------------------------------
// TrackingEnv helpers

py::array_t<float> observations_of(const TrackingEnv& env) {
  auto out = new_array<float>({env.num_agents(), env.observation_size()});
  env.write_observations(out.mutable_data());
  return out;
}

py::array_t<float> state_of(const TrackingEnv& env) {
  auto out = new_array<float>({env.state_size()});
  env.write_state(out.mutable_data());
  return out;
}

py::array_t<double> copy_of(std::span<const double> values) {
  auto out = new_array<double>({static_cast<py::ssize_t>(values.size())});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::dict reward_terms_of(const RewardTerms& t) {
  py::dict out;
  out["approach"] = t.approach;
  out["follow"] = t.follow;
  out["collision"] = t.collision;
  out["formation"] = t.formation;
  return out;
}

void step_env(TrackingEnv& env, const py::object& actions_in) {
  refuse_none_actions(actions_in, "TrackingEnv.step", "yaw_rates_radps");
  const auto actions =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(actions_in);
  if (!actions) throw py::error_already_set();
  // (L,) yaw rates, or (L, 2) [yaw rate, surge speed] rows with commanded surge.
  const bool surge = env.action_size() == 2;
  if (surge ? (actions.ndim() != 2 || actions.shape(0) != env.num_agents() || actions.shape(1) != 2)
            : (actions.ndim() != 1 || actions.shape(0) != env.num_agents())) {
    std::string shape;
    for (py::ssize_t d = 0; d < actions.ndim(); ++d) {
      shape += (d ? ", " : "") + std::to_string(actions.shape(d));
    }
    throw std::invalid_argument(
        surge ? fmt::format("TrackingEnv.step: expected actions of shape ({}, 2) ([yaw rate, "
                            "surge speed] per agent: auv.surge = \"commanded\"), got ({}{})",
                            env.num_agents(), shape, actions.ndim() == 1 ? "," : "")
              : fmt::format("TrackingEnv.step: expected actions of shape ({},), "
                            "got ({}{})",
                            env.num_agents(), shape, actions.ndim() == 1 ? "," : ""));
  }
  env.step(std::span<const double>(actions.data(), static_cast<std::size_t>(actions.size())));
}

// ---------------------------------------------------------------------------------------------
// VectorEnv: the C++ vectorized env with buffers it owns; numpy views share that memory.

class PyVectorEnv {
 public:
  PyVectorEnv(const Scenario& scenario, const py::object& num_envs, const py::object& seed,
              const py::object& num_threads)
      : env_(scenario,
             static_cast<int>(
                 int_argument(num_envs, "VectorEnv", "num_envs", 1, VectorEnv::kMaxEnvs)),
             seed_argument(seed, "VectorEnv"),
             static_cast<int>(
                 int_argument(num_threads, "VectorEnv", "num_threads", 1, VectorEnv::kMaxThreads))),
        buffers_(env_.allocate_buffers()) {
    env_.bind(buffers_.view());
    actions_.assign(
        static_cast<std::size_t>(env_.num_envs()) * env_.num_agents() * env_.action_size(), 0.0f);
  }

  const VectorEnv& env() const { return env_; }
  OwnedVectorEnvBuffers& buffers() { return buffers_; }

  // The GIL is released before the lock is taken (and so given back after it is dropped):
  // a second Python thread waiting on the lock never holds the GIL the first one needs.
  void reset() {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    env_.reset();
    reset_done_ = true;
  }

  void step(const py::object& actions_object) {
    refuse_none_actions(actions_object, "VectorEnv.step", "actions");
    if (!py::isinstance<py::array>(actions_object)) {
      throw py::type_error(
          fmt::format("VectorEnv.step: actions must be a numpy array of yaw rates [rad/s], got {}",
                      py::str(actions_object.get_type().attr("__name__")).cast<std::string>()));
    }
    const py::array actions_in = py::reinterpret_borrow<py::array>(actions_object);
    const int n = env_.num_envs(), agents = env_.num_agents(), per_agent = env_.action_size();
    // (num_envs, agents) yaw rates, or (num_envs, agents, 2) with commanded surge.
    const bool surge = per_agent == 2;
    if (actions_in.ndim() != (surge ? 3 : 2) || actions_in.shape(0) != n ||
        actions_in.shape(1) != agents || (surge && actions_in.shape(2) != 2)) {
      std::string shape;
      for (py::ssize_t d = 0; d < actions_in.ndim(); ++d) {
        shape += (d ? ", " : "") + std::to_string(actions_in.shape(d));
      }
      throw std::invalid_argument(
          surge ? fmt::format("VectorEnv.step: expected actions of shape ({}, {}, 2) (num_envs, "
                              "agents, [yaw rate, surge speed]), got ({}{})",
                              n, agents, shape, actions_in.ndim() == 1 ? "," : "")
                : fmt::format("VectorEnv.step: expected actions of shape ({}, {}) (num_envs, "
                              "agents), got ({}{})",
                              n, agents, shape, actions_in.ndim() == 1 ? "," : ""));
    }
    const char kind = actions_in.dtype().kind();
    if (kind != 'f') {
      throw std::invalid_argument(fmt::format(
          "VectorEnv.step: actions must be float32 or float64 yaw rates [rad/s], got dtype {}",
          py::str(actions_in.dtype()).cast<std::string>()));
    }
    if (actions_in.itemsize() > static_cast<py::ssize_t>(sizeof(float))) {
      // Check wide floats before the cast to float32, where 1e300 would become inf.
      const auto wide =
          py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(actions_in);
      if (!wide) throw py::error_already_set();
      for (py::ssize_t j = 0; j < wide.size(); ++j) {
        const double value = wide.data()[j];
        if (!std::isfinite(value) || std::abs(value) > std::numeric_limits<float>::max()) {
          const py::ssize_t k = j / per_agent / agents, i = (j / per_agent) % agents;
          throw std::invalid_argument(fmt::format(
              "VectorEnv.step: action [{}, {}] (env {}, agent {}) is not finite in float32 ({})", k,
              i, k, i, value));
        }
      }
    }
    const auto actions =
        py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(actions_in);
    if (!actions) throw py::error_already_set();
    const float* a = actions.data();
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < agents * per_agent; ++i) {
        const float value = a[static_cast<std::ptrdiff_t>(k) * agents * per_agent + i];
        if (!std::isfinite(value)) {
          throw std::invalid_argument(
              fmt::format("VectorEnv.step: action [{}, {}] (env {}, agent {}) is not finite ({})",
                          k, i / per_agent, k, i / per_agent, value));
        }
      }
    }
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!reset_done_) throw std::logic_error("VectorEnv.step: call reset() first");
    std::copy(a, a + actions_.size(), actions_.begin());
    env_.step(actions_.data());
  }

  py::list finished_episodes() const {
    py::list out;
    for (int k = 0; k < env_.num_envs(); ++k) {
      if (const auto& m = env_.finished_episode(k))
        out.append(py::make_tuple(k, metrics_to_py(*m)));
    }
    return out;
  }

  py::array_t<std::uint64_t> episode_seeds() const {
    auto out = new_array<std::uint64_t>({env_.num_envs()});
    for (int k = 0; k < env_.num_envs(); ++k) out.mutable_data()[k] = env_.episode_seed(k);
    return out;
  }

 private:
  VectorEnv env_;
  OwnedVectorEnvBuffers buffers_;
  std::vector<float> actions_;
  std::mutex mutex_;
  bool reset_done_ = false;
};

// A numpy array over memory `owner` holds; the array keeps `owner` alive through its base.
py::array_t<float> view(const py::object& owner, std::vector<float>& data,
                        std::vector<py::ssize_t> shape) {
  return py::array_t<float>(shape, data.data(), owner);
}

#if AUVTRACK_HAVE_TORCH
std::unique_ptr<rl::LearnedPolicy> load_learned_policy(const std::string& run_dir) {
  static std::once_flag configured;
  std::call_once(configured, [] { rl::configure_single_threaded_math(); });
  py::gil_scoped_release release;
  return rl::LearnedPolicy::load(run_dir);
}

py::array_t<float> act_batch(rl::LearnedPolicy& policy, const py::array& observations_in) {
  const auto obs =
      py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(observations_in);
  if (!obs) throw py::error_already_set();
  const int agents = policy.num_agents(), size = policy.observation_size();
  const bool single = obs.ndim() == 2;
  if (!(obs.ndim() == 2 || obs.ndim() == 3) || obs.shape(obs.ndim() - 2) != agents ||
      obs.shape(obs.ndim() - 1) != size) {
    std::string shape;
    for (py::ssize_t d = 0; d < obs.ndim(); ++d)
      shape += (d ? ", " : "") + std::to_string(obs.shape(d));
    throw std::invalid_argument(fmt::format(
        "policy: expected observations of shape ({0}, {1}) or (n, {0}, {1}), got ({2}{3})", agents,
        size, shape, obs.ndim() == 1 ? "," : ""));
  }
  const py::ssize_t n = single ? 1 : obs.shape(0);
  if (n > INT32_MAX) throw std::invalid_argument("policy: too many observations in one batch");
  // A non-finite observation would give non-finite yaw rates: refuse it, naming the element.
  const float* values = obs.data();
  for (py::ssize_t j = 0; j < obs.size(); ++j) {
    if (std::isfinite(values[j])) continue;
    const py::ssize_t element = j % size, agent = (j / size) % agents, batch = j / size / agents;
    throw std::invalid_argument(
        single
            ? fmt::format("policy: observation [{}, {}] (agent {}, element {}) is not finite ({})",
                          agent, element, agent, element, values[j])
            : fmt::format("policy: observation [{}, {}, {}] (batch {}, agent {}, element {}) is "
                          "not finite ({})",
                          batch, agent, element, batch, agent, element, values[j]));
  }
  const int per_agent = policy.action_size();
  std::vector<py::ssize_t> out_shape;
  if (!single) out_shape.push_back(n);
  out_shape.push_back(agents);
  if (per_agent == 2) out_shape.push_back(2);
  auto out = new_array<float>(out_shape);
  if (n == 0) return out;
  const float* in = obs.data();
  float* yaw = out.mutable_data();
  {
    py::gil_scoped_release release;
    policy.act_batch(in, static_cast<int>(n), yaw);
  }
  return out;
}
#endif

}  // namespace

}  // namespace auvtrack::python

using namespace auvtrack;          // NOLINT(google-build-using-namespace)
using namespace auvtrack::python;  // NOLINT(google-build-using-namespace)

PYBIND11_MODULE(_auvtrack, m) {
  m.doc() = "Compiled core of the auvtrack Python package (use `import auvtrack`).";
  m.attr("__version__") = AUVTRACK_VERSION;
#if AUVTRACK_HAVE_TORCH
  m.attr("has_torch") = true;
#else
  m.attr("has_torch") = false;
#endif

  // auvtrack.ConfigError (a ValueError). The type object is deliberately never released: a
  // static py::object would be destroyed after the interpreter at exit.
  static PyObject* config_error = PyErr_NewExceptionWithDoc(
      "auvtrack.ConfigError", "An invalid scenario or run configuration (the loader's message).",
      PyExc_ValueError, nullptr);
  if (!config_error) throw py::error_already_set();
  m.attr("ConfigError") = py::handle(config_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      PyErr_SetString(config_error, e.what());
    }
  });

  m.def(
      "scenario_presets",
      [] {
        py::list out;
        for (const PresetInfo& p : scenario_presets())
          out.append(py::make_tuple(p.name, p.description));
        return out;
      },
      "The built-in scenarios as (name, description), default first.");

  m.def(
      "evaluation_episode_seed", &evaluation_episode_seed, py::arg("seed"), py::arg("episode"),
      "The episode seed `auvtrack eval --seed SEED` uses for episode number `episode` (0-based).");

  py::class_<Scenario>(m, "Scenario", "A validated, immutable scenario (see docs/scenario.md).")
      .def_property_readonly("name", [](const Scenario& s) { return s.name; })
      .def_property_readonly("description", [](const Scenario& s) { return s.description; })
      .def_property_readonly("num_auvs", &Scenario::num_auvs)
      .def_property_readonly("decision_dt_s", &Scenario::decision_dt_s)
      .def_property_readonly("max_decisions",
                             [](const Scenario& s) { return s.time.max_decisions; })
      .def(
          "to_toml", [](const Scenario& s) { return scenario_to_toml(s); },
          "The full resolved scenario as TOML text (reads back to the same scenario).")
      .def(
          "to_dict", [](const Scenario& s) { return toml_to_py(scenario_to_table(s)); },
          "The full resolved scenario as nested dicts in the TOML file schema.")
      .def("__repr__",
           [](const Scenario& s) {
             return fmt::format("<auvtrack.Scenario '{}': {} AUVs, {} decisions of {} s>", s.name,
                                s.num_auvs(), s.time.max_decisions, s.decision_dt_s());
           })
      .def(py::pickle(
          [](const Scenario& s) { return scenario_to_toml(s); },
          [](const std::string& text) { return parse_scenario(text, "pickled scenario"); }));

  m.def("make_scenario", &make_scenario, py::arg("scenario"), py::arg("overrides") = py::dict(),
        "A preset name, TOML path or Scenario, with overrides {'time__max_decisions': 300, ...}.");
  m.def(
      "parse_scenario",
      [](const std::string& text, const std::string& source) {
        return parse_scenario(text, source);
      },
      py::arg("toml_text"), py::arg("source_name") = "<string>");

  py::class_<TrackingEnv>(m, "TrackingEnv", "One tracking episode at a time (C++ TrackingEnv).")
      .def(py::init<Scenario>(), py::arg("scenario"))
      .def_property_readonly("num_agents", &TrackingEnv::num_agents)
      .def_property_readonly("observation_size", &TrackingEnv::observation_size)
      .def_property_readonly("state_size", &TrackingEnv::state_size)
      .def_property_readonly("action_size", &TrackingEnv::action_size,
                             "Numbers per agent's action: 1 (yaw rate) or 2 (yaw rate, surge "
                             "speed) with auv.surge = \"commanded\".")
      .def_property_readonly(
          "action_low", [](const TrackingEnv& e) { return e.action_low(0); }, "ω_min [rad/s].")
      .def_property_readonly(
          "action_high", [](const TrackingEnv& e) { return e.action_high(0); }, "ω_max [rad/s].")
      .def_property_readonly(
          "surge_low", [](const TrackingEnv& e) { return e.scenario().auv.surge_min_mps; },
          "The slowest commanded surge speed [m/s] (commanded surge).")
      .def_property_readonly(
          "surge_high", [](const TrackingEnv& e) { return e.scenario().auv.surge_max_mps; },
          "The fastest commanded surge speed [m/s] (commanded surge).")
      .def_property_readonly("scenario", [](const TrackingEnv& e) { return e.scenario(); })
      .def("observation_labels", &TrackingEnv::observation_labels)
      .def(
          "reset",
          [](TrackingEnv& e, std::uint64_t seed, const std::string& split) {
            e.set_split(parse_split(split));
            e.reset(seed);
          },
          py::arg("seed"), py::arg("split") = "train",
          "Starts episode `seed`; a distribution draws its instance from `split` ('train' or "
          "'test', docs/distributions.md).")
      .def_property_readonly("instance_attempts", &TrackingEnv::instance_attempts)
      .def_property_readonly(
          "is_distribution",
          [](const TrackingEnv& e) { return is_distribution(e.source_scenario()); })
      .def("step", &step_env, py::arg("yaw_rates_radps"),
           "One decision: actions [L] yaw rates [rad/s], clipped to [action_low, action_high]; "
           "with commanded surge [L, 2] rows of [yaw rate, surge speed [m/s]], the speeds "
           "clipped to [surge_low, surge_high].")
      .def("observations", &observations_of, "[L, observation_size] float32 (a new array).")
      .def("state", &state_of, "[state_size] float32 (a new array).")
      .def("rewards", [](const TrackingEnv& e) { return copy_of(e.rewards()); })
      .def("reward_terms", [](const TrackingEnv& e) { return reward_terms_of(e.reward_terms()); })
      .def("distances_to_target",
           [](const TrackingEnv& e) { return copy_of(e.distances_to_target()); })
      .def_property_readonly("terminated", &TrackingEnv::terminated)
      .def_property_readonly("truncated", &TrackingEnv::truncated)
      .def_property_readonly("done", &TrackingEnv::done)
      .def("metrics", [](const TrackingEnv& e) { return metrics_to_py(e.metrics()); })
      .def_property_readonly("time_s", [](const TrackingEnv& e) { return e.world().time_s; })
      .def_property_readonly("decision_step",
                             [](const TrackingEnv& e) { return e.world().decision_step; })
      .def(
          "positions",
          [](const TrackingEnv& e) {
            const auto& auvs = e.world().auvs;
            auto out = new_array<double>({static_cast<py::ssize_t>(auvs.size()), 2});
            double* p = out.mutable_data();
            for (const VehicleState& v : auvs) {
              *p++ = v.position_m.x;
              *p++ = v.position_m.y;
            }
            return out;
          },
          "AUV positions [L, 2] in metres (world frame).")
      .def(
          "headings",
          [](const TrackingEnv& e) {
            const auto& auvs = e.world().auvs;
            auto out = new_array<double>({static_cast<py::ssize_t>(auvs.size())});
            for (std::size_t i = 0; i < auvs.size(); ++i)
              out.mutable_data()[i] = auvs[i].heading_rad;
            return out;
          },
          "AUV headings [L] in radians.")
      .def("target_position",
           [](const TrackingEnv& e) {
             auto out = new_array<double>({2});
             out.mutable_data()[0] = e.world().target.position_m.x;
             out.mutable_data()[1] = e.world().target.position_m.y;
             return out;
           })
      .def_property_readonly("target_heading",
                             [](const TrackingEnv& e) { return e.world().target.heading_rad; })
      .def(
          "contacts",
          [](const TrackingEnv& e) {
            const auto& contacts = e.world().contacts;
            auto out =
                py::array_t<bool>({static_cast<py::ssize_t>(contacts.size()), py::ssize_t{3}});
            bool* c = out.mutable_data();
            for (const AuvContacts& a : contacts) {
              *c++ = a.with_auv;
              *c++ = a.with_obstacle;
              *c++ = a.with_target;
            }
            return out;
          },
          "[L, 3] bool: contact with another AUV, an obstacle, the target in the last decision.")
      .def_property_readonly("left_arena",
                             [](const TrackingEnv& e) { return e.world().left_arena; });

  py::class_<PyVectorEnv>(m, "VectorEnv",
                          "N tracking envs stepped in one call (auto-reset); the array attributes "
                          "are views of buffers this object owns.")
      .def(py::init<const Scenario&, const py::object&, const py::object&, const py::object&>(),
           py::arg("scenario"), py::arg("num_envs"), py::arg("seed"),
           py::arg("num_threads") = py::int_(1))
      .def_property_readonly_static("MAX_NUM_ENVS",
                                    [](const py::object&) { return VectorEnv::kMaxEnvs; })
      .def_property_readonly_static("MAX_NUM_THREADS",
                                    [](const py::object&) { return VectorEnv::kMaxThreads; })
      .def_property_readonly("num_envs", [](const PyVectorEnv& v) { return v.env().num_envs(); })
      .def_property_readonly("num_agents",
                             [](const PyVectorEnv& v) { return v.env().num_agents(); })
      .def_property_readonly("observation_size",
                             [](const PyVectorEnv& v) { return v.env().observation_size(); })
      .def_property_readonly("state_size",
                             [](const PyVectorEnv& v) { return v.env().state_size(); })
      .def_property_readonly("action_size",
                             [](const PyVectorEnv& v) { return v.env().action_size(); })
      .def_property_readonly(
          "observations",
          [](const py::object& self) {
            PyVectorEnv& v = self.cast<PyVectorEnv&>();
            return view(self, v.buffers().observations,
                        {v.env().num_envs(), v.env().num_agents(), v.env().observation_size()});
          })
      .def_property_readonly(
          "final_observations",
          [](const py::object& self) {
            PyVectorEnv& v = self.cast<PyVectorEnv&>();
            return view(self, v.buffers().final_observations,
                        {v.env().num_envs(), v.env().num_agents(), v.env().observation_size()});
          })
      .def_property_readonly(
          "states",
          [](const py::object& self) {
            PyVectorEnv& v = self.cast<PyVectorEnv&>();
            return view(self, v.buffers().states, {v.env().num_envs(), v.env().state_size()});
          })
      .def_property_readonly(
          "final_states",
          [](const py::object& self) {
            PyVectorEnv& v = self.cast<PyVectorEnv&>();
            return view(self, v.buffers().final_states, {v.env().num_envs(), v.env().state_size()});
          })
      .def_property_readonly(
          "rewards",
          [](const py::object& self) {
            PyVectorEnv& v = self.cast<PyVectorEnv&>();
            return view(self, v.buffers().rewards, {v.env().num_envs(), v.env().num_agents()});
          })
      .def_property_readonly(
          "reward_terms",
          [](const py::object& self) {
            PyVectorEnv& v = self.cast<PyVectorEnv&>();
            return view(self, v.buffers().reward_terms, {v.env().num_envs(), kNumRewardTerms});
          })
      .def_property_readonly("terminations",
                             [](const py::object& self) {
                               PyVectorEnv& v = self.cast<PyVectorEnv&>();
                               return view(self, v.buffers().terminations, {v.env().num_envs()});
                             })
      .def_property_readonly("truncations",
                             [](const py::object& self) {
                               PyVectorEnv& v = self.cast<PyVectorEnv&>();
                               return view(self, v.buffers().truncations, {v.env().num_envs()});
                             })
      .def("reset", &PyVectorEnv::reset)
      .def("step", &PyVectorEnv::step, py::arg("actions"))
      .def("finished_episodes", &PyVectorEnv::finished_episodes)
      .def("episode_seeds", &PyVectorEnv::episode_seeds);

  py::class_<Policy>(m, "BuiltinPolicy",
                     "A built-in controller or planner (auvtrack registry): it reads the env and "
                     "commands every AUV.")
      .def(
          "reset",
          [](Policy& p, const TrackingEnv& env, std::uint64_t seed) { p.reset(env, seed); },
          py::arg("env"), py::arg("seed"), "Call after every env.reset(seed), with that seed.")
      .def(
          "act",
          [](Policy& p, const TrackingEnv& env) {
            PolicyActions actions;
            const std::span<const double> a = actions(p, env);
            py::array_t<double> out =
                env.action_size() == 1
                    ? py::array_t<double>(env.num_agents())
                    : py::array_t<double>(std::vector<py::ssize_t>{env.num_agents(), 2});
            std::copy(a.begin(), a.end(), out.mutable_data());
            return out;
          },
          py::arg("env"),
          "Every AUV's action for the env's present state, as env.step takes it: [L] yaw rates "
          "[rad/s], or [L, 2] with commanded surge.")
      .def_property_readonly(
          "diagnostics",
          [](const Policy& p) {
            py::dict out;
            for (const auto& [name, value] : p.diagnostics()) out[py::str(name)] = value;
            return out;
          },
          "What the policy did since it was made (a planner's choices), by name.");
  m.def("builtin_policy_names", &builtin_policy_names, "The names make_builtin_policy accepts.");
  m.def(
      "make_builtin_policy",
      [](const std::string& name, const Scenario& scenario) {
        return make_builtin_policy(name, scenario);
      },
      py::arg("name"), py::arg("scenario"),
      "The built-in policy `name` for `scenario` (ValueError naming the choices otherwise).");

#if AUVTRACK_HAVE_TORCH
  py::class_<rl::LearnedPolicy>(m, "LearnedPolicy", "A trained run's deterministic policy.")
      .def_property_readonly("num_agents", &rl::LearnedPolicy::num_agents)
      .def_property_readonly("observation_size", &rl::LearnedPolicy::observation_size)
      .def_property_readonly("action_size", &rl::LearnedPolicy::action_size)
      .def_property_readonly("scenario",
                             [](const rl::LearnedPolicy& p) { return p.run().scenario; })
      .def_property_readonly("algorithm",
                             [](const rl::LearnedPolicy& p) {
                               return std::string(algorithm_name(p.run().train.algorithm));
                             })
      .def_property_readonly("seed", [](const rl::LearnedPolicy& p) { return p.run().seed; })
      .def("act", &act_batch, py::arg("observations"),
           "[L, obs] → [L] or [n, L, obs] → [n, L] yaw rates (rad/s, float32); with commanded "
           "surge a trailing axis of 2: [yaw rate, surge speed (m/s)].");
  m.def("load_policy", &load_learned_policy, py::arg("run_dir"));
#else
  m.def(
      "load_policy",
      [](const std::string&) -> py::object {
        throw std::runtime_error(
            "load_policy: this auvtrack was built without torch support "
            "(AUVTRACK_WITH_TORCH=OFF); install libtorch-dev and rebuild with "
            "-DAUVTRACK_WITH_TORCH=ON");
      },
      py::arg("run_dir"));
#endif
}
