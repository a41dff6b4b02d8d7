#include "control/mpc.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/world.h"

namespace auvtrack {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Regularisation of the gradient fit [m²]: the fit of a team spread over less than this is
// pulled toward a zero gradient.
constexpr double kGradientRidgeM2 = 0.01;

double huber(double e) {
  const double a = std::abs(e);
  return a <= 1.0 ? 0.5 * e * e : a - 0.5;
}

double square(double x) { return x * x; }

LgvfGains lgvf_gains(bool current_aware) { return LgvfGains{.current_aware = current_aware}; }

}  // namespace

Vec2 MpcPolicy::CurrentForecast::drift(int auv, Vec2 q) const {
  const Vec2 dq = q - origin_m[static_cast<std::size_t>(auv)];
  Vec2 extra{gradient[0][0] * dq.x + gradient[0][1] * dq.y,
             gradient[1][0] * dq.x + gradient[1][1] * dq.y};
  const double size = norm(extra);
  if (size > max_extrapolation_mps) extra = (max_extrapolation_mps / size) * extra;
  return drift_mps[static_cast<std::size_t>(auv)] + extra;
}

MpcPolicy::MpcPolicy(const Scenario& scenario, PlannerKnowledge knowledge)
    : knowledge_(knowledge),
      config_(scenario.mpc),
      scenario_(scenario),
      lgvf_(scenario, lgvf_gains(false)),
      lgvf_current_(scenario, lgvf_gains(true)) {
  // With auv.model = "fossen-3dof", mpc still plans with the kinematic arcs (its rollouts
  // cost one closed form per AUV and decision): the vehicle's dynamics are a model error it
  // meets, as the robustness matrix measures; mpc-oracle steps the true dynamics.
}

void MpcPolicy::reset(const TrackingEnv& env, std::uint64_t seed) {
  scenario_ = env.scenario();
  config_ = scenario_.mpc;  // the episode's instance (a distribution may draw [mpc] values)
  num_auvs_ = env.num_agents();
  rng_.reseed(derive_seed(seed, 0x6d70632d706c616eULL));  // apart from the world's streams
  lgvf_.reset(env, seed);
  lgvf_current_.reset(env, seed);
  const std::size_t n = static_cast<std::size_t>(config_.horizon_decisions * num_auvs_);
  warm_.assign(n, 0.0);
  best_.assign(n, 0.0);
  history_.clear();
  const int threads = config_.threads;
  scratch_.resize(static_cast<std::size_t>(threads));
  for (RolloutScratch& scratch : scratch_) {
    scratch.land_nodes.resize(GriddedCurrent::kMaxNearestLandNodes);
  }
  if (threads >= 2 && (!pool_ || pool_->num_threads() != threads)) {
    pool_ = std::make_unique<ThreadPool>(threads);
  } else if (threads < 2) {
    pool_.reset();
  }
  measured_ = false;
  planning_world_.reset();
  const int substeps = config_.oracle_substeps;
  if (knowledge_ == PlannerKnowledge::kOracle && substeps > 0 &&
      substeps != scenario_.time.substeps_per_decision) {
    // The same world (current field, target motion, contacts) on a coarser clock.
    planning_world_ = std::make_unique<WorldModel>(env.model());
    planning_world_->scenario.time.physics_dt_s = scenario_.decision_dt_s() / substeps;
    planning_world_->scenario.time.substeps_per_decision = substeps;
  }
  forecast_ = {};
}

std::vector<std::pair<std::string, double>> MpcPolicy::diagnostics() const {
  const double decisions = static_cast<double>(std::max<long long>(stats_.decisions, 1));
  return {
      {"decisions", static_cast<double>(stats_.decisions)},
      {"guidance_chosen_fraction", stats_.guidance_fraction()},
      {"lgvf_chosen_fraction", static_cast<double>(stats_.chose_lgvf) / decisions},
      {"lgvf_current_chosen_fraction", static_cast<double>(stats_.chose_lgvf_current) / decisions},
      {"warm_start_chosen_fraction", static_cast<double>(stats_.chose_warm_start) / decisions},
      {"sample_chosen_fraction", static_cast<double>(stats_.chose_sample) / decisions},
      {"mean_chosen_fraction", static_cast<double>(stats_.chose_mean) / decisions},
      {"rollouts_per_decision", static_cast<double>(stats_.rollouts) / decisions},
  };
}

// ---------------------------------------------------------------------------------------------
// what the planner knows

void MpcPolicy::measure(const TrackingEnv& env) {
  const WorldState& w = env.sensed_world();
  // Once per decision: plan_cost() and guidance_plan() between decisions see act()'s forecast.
  if (measured_ && w.time_s == measured_time_s_) return;
  measured_time_s_ = w.time_s;
  const CurrentField& field = env.model().current;
  const CurrentField::Snapshot snapshot = field.at(w.time_s);
  const int n = num_auvs_;
  forecast_.drift_mps.resize(n);
  forecast_.origin_m.resize(n);
  std::vector<Measurement> now(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    // What the AUV's own current sensor gives: the drift at its position now.
    const Vec2 q = w.auvs[i].position_m;
    const Vec2 c = field.drift(snapshot.velocity(q));
    forecast_.drift_mps[i] = c;
    forecast_.origin_m[i] = q;
    now[i] = {q, c};
  }
  history_.push_back(std::move(now));
  while (static_cast<int>(history_.size()) > config_.current_history_decisions) {
    history_.pop_front();
  }
  if (config_.current_forecast == MpcCurrentForecast::kGradient) fit_gradient();
  measured_ = true;
}

// Least squares of drift − mean = G·(q − mean) over the recent measurements, ridge-regularised.
void MpcPolicy::fit_gradient() {
  Vec2 mean_q{}, mean_c{};
  double count = 0.0, largest = 0.0;
  for (const auto& decision : history_) {
    for (const Measurement& m : decision) {
      mean_q = mean_q + m.position_m;
      mean_c = mean_c + m.drift_mps;
      largest = std::max(largest, norm(m.drift_mps));
      count += 1.0;
    }
  }
  mean_q = (1.0 / count) * mean_q;
  mean_c = (1.0 / count) * mean_c;
  double qq[2][2] = {{kGradientRidgeM2 * count, 0.0}, {0.0, kGradientRidgeM2 * count}};
  double cq[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  for (const auto& decision : history_) {
    for (const Measurement& m : decision) {
      const double dq[2] = {m.position_m.x - mean_q.x, m.position_m.y - mean_q.y};
      const double dc[2] = {m.drift_mps.x - mean_c.x, m.drift_mps.y - mean_c.y};
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          qq[a][b] += dq[a] * dq[b];
          cq[a][b] += dc[a] * dq[b];
        }
      }
    }
  }
  const double det = qq[0][0] * qq[1][1] - qq[0][1] * qq[1][0];
  const double inv[2][2] = {{qq[1][1] / det, -qq[0][1] / det}, {-qq[1][0] / det, qq[0][0] / det}};
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      forecast_.gradient[a][b] = cq[a][0] * inv[0][b] + cq[a][1] * inv[1][b];
    }
  }
  // A linear fit extrapolated far from the team can exceed any current it saw: bounded by the
  // largest measured drift.
  forecast_.max_extrapolation_mps = largest;
}

void MpcPolicy::prepare(const TrackingEnv& env) {
  if (num_auvs_ != env.num_agents()) reset(env, 0);
  if (knowledge_ == PlannerKnowledge::kMeasured) measure(env);
  load_root(env);
}

void MpcPolicy::load_root(const TrackingEnv& env) {
  truth_ = &env.model();
  // mpc reads its own sensors (a heading bias included); the oracle knows the truth.
  root_ = knowledge_ == PlannerKnowledge::kOracle ? env.world() : env.sensed_world();
  // A vehicle's arc state holds the world's physics step: restarted on another clock.
  if (planning_world_) root_.arcs_started = false;
  if (knowledge_ == PlannerKnowledge::kMeasured) {
    // The target as the team believes it, moving on at its estimated velocity.
    const TargetEstimate& estimate = env.target_estimate();
    root_.target.position_m = estimate.position_m;
    root_.target.ground_velocity_mps = estimate.velocity_mps;
    target_sigma_m_ = estimate.position_ellipse().major_sigma_m;
  } else {
    target_sigma_m_ = 0.0;
  }
}

// ---------------------------------------------------------------------------------------------
// the planning model

void MpcPolicy::model_step(WorldState& state, std::span<const double> yaw_rates) const {
  if (knowledge_ == PlannerKnowledge::kOracle) {
    step_world(planning_world_ ? *planning_world_ : *truth_, state, yaw_rates);
    return;
  }
  const Scenario& sc = scenario_;
  const double dt = sc.decision_dt_s();
  const double v = sc.auv.speed_mps;
  for (int i = 0; i < num_auvs_; ++i) {
    VehicleState& auv = state.auvs[i];
    const double phi = auv.heading_rad;
    const double omega = yaw_rates[static_cast<std::size_t>(i)];
    // The arc of the held yaw rate, in closed form.
    Vec2 own;
    if (std::abs(omega) * dt > 1e-9) {
      const double phi1 = phi + omega * dt;
      own = {(v / omega) * (std::sin(phi1) - std::sin(phi)),
             (v / omega) * (std::cos(phi) - std::cos(phi1))};
    } else {
      own = {v * dt * std::cos(phi), v * dt * std::sin(phi)};
    }
    Vec2 c = forecast_.drift(i, auv.position_m);
    if (config_.current_forecast == MpcCurrentForecast::kGradient) {
      c = forecast_.drift(i, auv.position_m + 0.5 * (own + dt * c));  // at the midpoint
    }
    const Vec2 step = own + dt * c;
    auv.position_m = auv.position_m + step;
    auv.heading_rad = wrap_angle(phi + omega * dt);
    auv.ground_velocity_mps = (1.0 / dt) * step;
    auv.current_mps = c;
  }
  state.target.position_m = state.target.position_m + dt * state.target.ground_velocity_mps;
  state.time_s += dt;
  ++state.decision_step;
  bool left = outside_arena(sc, state.target.position_m);
  for (const VehicleState& auv : state.auvs) left = left || outside_arena(sc, auv.position_m);
  state.left_arena = left;
}

double MpcPolicy::decision_cost(RolloutScratch& scratch, const WorldState& state,
                                bool contact_known, double* band_terms) const {
  const Scenario& sc = scenario_;
  const MpcConfig& k = config_;
  const int n = num_auvs_;
  const double r0 = sc.reward.standoff_radius_m;
  const double inner = sc.success.band_inner_m;
  const double outer = sc.success.band_outer_m;
  const double half_band = 0.5 * (outer - inner);
  const double r = sc.auv.safety_radius_m;
  const double margin = k.clearance_margin_m;
  const double h = sc.arena_half_width_m;
  const Vec2 target = state.target.position_m;
  const GriddedCurrent* land = truth_ ? truth_->current.grid() : nullptr;

  double cost = 0.0;
  double band = 0.0;
  std::vector<unsigned char>& contact = scratch.contact;
  std::vector<int>& land_nodes = scratch.land_nodes;
  std::vector<double>& phase = scratch.phase;
  contact.assign(static_cast<std::size_t>(n), 0);
  const auto clearance = [&](double c) {
    if (c < margin) cost += k.weight_clearance * square((margin - c) / margin);
  };
  for (int i = 0; i < n; ++i) {
    const Vec2 q = state.auvs[i].position_m;
    const double d = norm(q - target);
    const bool in_band = d > inner && d < outer;
    band +=
        (in_band ? 0.0 : k.weight_outside_band) + k.weight_distance * huber((d - r0) / half_band);
    const double target_reach = r + sc.target.safety_radius_m;
    clearance(d - target_reach - target_sigma_m_);
    bool touching = contact_known ? state.contacts[i].any() : d < target_reach;
    for (int j = i + 1; j < n; ++j) {
      const double c = norm(q - state.auvs[j].position_m) - 2.0 * r;
      clearance(c);
      if (!contact_known && c < 0.0) contact[j] = 1, touching = true;
    }
    for (const Obstacle& o : sc.obstacles) {
      const double c = norm(q - o.centre_at(state.time_s)) - o.radius_m - r;
      clearance(c);
      if (!contact_known && c < 0.0) touching = true;
    }
    if (land != nullptr && !land->land_nodes().empty()) {
      const double reach = land->land_radius_m() + r + margin;
      const int found = land->nearest_land_nodes(q, reach, land_nodes);
      for (int m = 0; m < found; ++m) {
        const double c = norm(q - land->land_nodes()[land_nodes[m]]) - land->land_radius_m() - r;
        clearance(c);
        if (!contact_known && c < 0.0) touching = true;
      }
    }
    clearance(h - std::max(std::abs(q.x), std::abs(q.y)));
    if (touching || contact[i]) cost += k.weight_contact;
  }
  if (n >= 2 && k.weight_spacing > 0.0) {
    phase.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Vec2 rel = state.auvs[i].position_m - target;
      phase[i] = std::atan2(rel.y, rel.x);
    }
    std::sort(phase.begin(), phase.end());
    const double even = 2.0 * kPi / n;
    double spread = 0.0;
    for (int i = 0; i < n; ++i) {
      const double gap = i + 1 < n ? phase[i + 1] - phase[i] : phase[0] + 2.0 * kPi - phase[i];
      spread += square((gap - even) / even);
    }
    band += k.weight_spacing * spread / n;
  }
  *band_terms = band;
  return cost + band;
}

// ---------------------------------------------------------------------------------------------
// plans

double MpcPolicy::rollout(RolloutScratch& scratch, std::span<const double> plan,
                          LgvfPolicy* guidance, std::vector<double>* record) {
  const int horizon = config_.horizon_decisions;
  const int n = num_auvs_;
  const bool oracle = knowledge_ == PlannerKnowledge::kOracle;
  WorldState& sim = scratch.sim;
  std::vector<double>& action = scratch.action;
  sim = root_;
  action.resize(static_cast<std::size_t>(n));
  if (record) record->clear();
  double total = 0.0;
  double weight = 1.0;
  for (int step = 0; step < horizon; ++step) {
    if (guidance) {
      run_law(*guidance, sim, action);
      if (record) record->insert(record->end(), action.begin(), action.end());
    } else {
      std::copy_n(plan.begin() + static_cast<std::ptrdiff_t>(step) * n, n, action.begin());
    }
    model_step(sim, action);
    weight *= config_.discount;
    double band = 0.0;
    total += weight * decision_cost(scratch, sim, oracle, &band);
    if (sim.left_arena) {
      total += config_.weight_arena_exit +
               config_.weight_outside_band * n * static_cast<double>(horizon - 1 - step);
      if (record) record->resize(static_cast<std::size_t>(horizon * n), 0.0);
      break;
    }
    if (step + 1 == horizon) total += config_.terminal_weight * weight * band;
  }
  return total;
}

void MpcPolicy::rollout_samples(int samples) {
  const std::size_t size = static_cast<std::size_t>(config_.horizon_decisions * num_auvs_);
  const auto run = [&](RolloutScratch& scratch, int begin, int end) {
    for (int s = begin; s < end; ++s) {
      const std::span<const double> u(samples_.data() + size * static_cast<std::size_t>(s), size);
      costs_[s] = rollout(scratch, u, nullptr, nullptr);
    }
  };
  if (pool_) {
    // One chunk per thread (the pool splits [0, threads) into single indices).
    const int threads = pool_->num_threads();
    pool_->parallel_for(threads, [&](int first, int last) {
      for (int t = first; t < last; ++t) {
        run(scratch_[static_cast<std::size_t>(t)], samples * t / threads,
            samples * (t + 1) / threads);
      }
    });
  } else {
    run(scratch_[0], 0, samples);
  }
  stats_.rollouts += samples;
}

void MpcPolicy::consider(std::span<const double> plan, double cost, Source source) {
  if (cost < best_cost_) {
    best_cost_ = cost;
    best_.assign(plan.begin(), plan.end());
    best_source_ = source;
  }
}

double MpcPolicy::plan_cost(const TrackingEnv& env, std::span<const double> plan) {
  const std::size_t size = static_cast<std::size_t>(config_.horizon_decisions * env.num_agents());
  if (plan.size() != size) {
    throw std::invalid_argument(
        fmt::format("mpc: a plan has horizon × AUVs = {} yaw rates (got {})", size, plan.size()));
  }
  prepare(env);
  ++stats_.rollouts;
  return rollout(scratch_[0], plan, nullptr, nullptr);
}

std::vector<double> MpcPolicy::guidance_plan(const TrackingEnv& env, bool current_aware) {
  prepare(env);
  LgvfPolicy law = current_aware ? lgvf_current_ : lgvf_;
  std::vector<double> plan;
  ++stats_.rollouts;
  rollout(scratch_[0], {}, &law, &plan);
  return plan;
}

void MpcPolicy::act(const TrackingEnv& env, std::span<double> yaw_rates_radps) {
  prepare(env);
  const int n = num_auvs_;
  const int horizon = config_.horizon_decisions;
  const std::size_t size = static_cast<std::size_t>(horizon * n);
  const double lo = scenario_.auv.yaw_rate_min_radps;
  const double hi = scenario_.auv.yaw_rate_max_radps;

  // Candidates: the warm start and the guidance laws' plans.
  RolloutScratch& serial = scratch_[0];
  best_cost_ = kInfinity;
  consider(warm_, rollout(serial, warm_, nullptr, nullptr), Source::kWarmStart);
  ++stats_.rollouts;
  lgvf_cost_ = lgvf_current_cost_ = kInfinity;
  if (config_.guidance_candidates) {
    LgvfPolicy law = lgvf_;
    lgvf_cost_ = rollout(serial, {}, &law, &plan_record_);
    consider(plan_record_, lgvf_cost_, Source::kLgvf);
    LgvfPolicy aware = lgvf_current_;
    lgvf_current_cost_ = rollout(serial, {}, &aware, &plan_record_);
    stats_.rollouts += 2;
    consider(plan_record_, lgvf_current_cost_, Source::kLgvfCurrent);
  }

  // Sampling rounds around the mean.
  mean_ = best_;
  const int samples = config_.samples;
  samples_.resize(size * static_cast<std::size_t>(samples));
  costs_.resize(static_cast<std::size_t>(samples));
  for (int round = 0; round < config_.iterations; ++round) {
    // The noise is drawn in sample order before any rollout, so the samples do not depend on
    // how the rollouts are shared among threads.
    for (int s = 0; s < samples; ++s) {
      double* u = samples_.data() + size * static_cast<std::size_t>(s);
      for (std::size_t j = 0; j < size; ++j) {
        u[j] = std::clamp(mean_[j] + config_.noise_radps * rng_.normal(), lo, hi);
      }
    }
    rollout_samples(samples);
    for (int s = 0; s < samples; ++s) {
      consider({samples_.data() + size * static_cast<std::size_t>(s), size}, costs_[s],
               Source::kSample);
    }
    const double least = *std::min_element(costs_.begin(), costs_.end());
    double average = 0.0;
    for (double c : costs_) average += c / samples;
    const double scale = config_.temperature * (average - least);
    std::fill(mean_.begin(), mean_.end(), 0.0);
    double total = 0.0;
    for (int s = 0; s < samples; ++s) {
      const double w = scale > 0.0 ? std::exp(-(costs_[s] - least) / scale) : 1.0;
      total += w;
      const double* u = samples_.data() + size * static_cast<std::size_t>(s);
      for (std::size_t j = 0; j < size; ++j) mean_[j] += w * u[j];
    }
    for (double& m : mean_) m /= total;
    consider(mean_, rollout(serial, mean_, nullptr, nullptr), Source::kMean);
    ++stats_.rollouts;
  }

  std::copy_n(best_.begin(), n, yaw_rates_radps.begin());
  ++stats_.decisions;
  switch (best_source_) {
    case Source::kWarmStart:
      ++stats_.chose_warm_start;
      break;
    case Source::kLgvf:
      ++stats_.chose_lgvf;
      break;
    case Source::kLgvfCurrent:
      ++stats_.chose_lgvf_current;
      break;
    case Source::kSample:
      ++stats_.chose_sample;
      break;
    case Source::kMean:
      ++stats_.chose_mean;
      break;
  }
  // The next warm start: this plan one decision on, its last decision repeated.
  std::copy(best_.begin() + n, best_.end(), warm_.begin());
  std::copy(best_.end() - n, best_.end(), warm_.end() - n);
  // The guidance laws' own state (orbit direction) follows the real decisions.
  if (config_.guidance_candidates) {
    action_.resize(static_cast<std::size_t>(n));
    run_law(lgvf_, root_, action_);
    run_law(lgvf_current_, root_, action_);
  }
}

void MpcPolicy::run_law(LgvfPolicy& law, const WorldState& state, std::span<double> out) {
  GuidanceInputs in;
  in.scenario = &scenario_;
  in.world = &state;
  in.target_m = state.target.position_m;
  in.target_velocity_mps = state.target.ground_velocity_mps;
  in.land = truth_->current.grid();
  if (knowledge_ == PlannerKnowledge::kOracle) {
    // The true field at the decision's start and midpoint, as the law's own act() reads it.
    const CurrentField& field = truth_->current;
    const double now = state.time_s;
    field.update(snapshot_now_, now);
    if (law.gains().current_aware) {
      field.update(snapshot_mid_, now + 0.5 * scenario_.decision_dt_s());
    }
    // By value: the lambda outlives this block (act_on below calls it).
    in.drift = [this, now](int, Vec2 q, double t) {
      return truth_->current.drift(t == now ? snapshot_now_.velocity(q)
                                            : snapshot_mid_.velocity(q));
    };
  } else {
    in.drift = [this](int auv, Vec2 q, double) { return forecast_.drift(auv, q); };
  }
  law.act_on(in, out);
}

}  // namespace auvtrack
