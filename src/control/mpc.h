// The receding-horizon planners "mpc" and "mpc-oracle" (docs/control.md): sampling-based model
// predictive control of the whole team's yaw rates, with the task's own success terms as cost.
//
// At every decision the planner searches the team's yaw-rate sequence u[k][i] (k < H decisions,
// i < L AUVs) that minimises, on its planning model of the world from the present state,
//   S(u) = Σ_k γ^k·c(x_k) + T·γ^H·b(x_H)  (b: the band, distance and spacing terms of c)
// where x_k is the state after decision k and c sums, per AUV: weight_outside_band when d_i is
// outside the success band, weight_distance·Huber((d_i − r0)/w) (w = half the band's width),
// weight_contact per decision in contact with anything (a collision ends an AUV's success for
// the rest of the episode), weight_clearance·((m − c)/m)² per surface (AUV, target, obstacle,
// land, arena edge) closer than the margin m; and for the team weight_spacing·Σ((g −
// 2π/L)/(2π/L))²/L over the phase gaps g around the target. A plan that leaves the arena costs
// weight_arena_exit plus every remaining decision outside the band. All weights are the [mpc]
// table's (config/scenario.h, MpcConfig).
//
// The search (MPPI with the elite kept, Williams et al. 2017's information-theoretic MPC): the
// candidates are the previous decision's best plan shifted by one decision (warm start) and,
// with guidance_candidates, the lgvf and lgvf-current plans (each law run in closed loop on
// the planning model over the horizon, control/lgvf.h). The mean μ starts at the cheapest
// candidate; each of `iterations` rounds samples K sequences u = clip(μ + σ·ε), ε ~ N(0, 1)
// per AUV and decision, and moves μ to their average with weights exp(−(S − S_min)/(λ·(S_mean −
// S_min))); μ itself is a candidate after every round. The plan executed is the cheapest
// sequence seen (candidates, samples, means): the first decision of it is commanded, and the
// search never returns a plan its model rates worse than lgvf's or lgvf-current's.
//
// What each planner knows:
//  - "mpc" (PlannerKnowledge::kMeasured): what a real team has. Its own kinematics (the
//    unicycle at speed v, the arc of each held yaw rate in closed form); the current measured
//    at each AUV's position now, held over the horizon, or with current_forecast = "gradient"
//    plus the team's current gradient fitted (least squares) to the measurements of the last
//    current_history_decisions decisions; the target estimate of the [sensing] mode with a
//    constant-velocity forecast, its position uncertainty widening the target's clearance; the
//    chart (obstacles with their motion, land of a gridded current, the arena). Contacts are
//    checked at the end of each planned decision.
//  - "mpc-oracle" (PlannerKnowledge::kOracle): the truth. Its planning model is the world
//    itself: step_world() on a copy of the true state, so the whole current field in space and
//    time, the target's true motion (its random turns and evasion included) and every contact
//    of every physics step are exact. It estimates what is achievable on a task.
//
// Deterministic for a seed: the samples come from the planner's own stream of reset()'s seed,
// drawn before a round's rollouts; with [mpc] threads ≥ 2 the rollouts of a round run on
// that many threads (each with its own scratch) and are compared in sample order afterwards,
// so the plan does not depend on the number of threads.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "control/lgvf.h"
#include "control/policy.h"
#include "core/thread_pool.h"

namespace auvtrack {

enum class PlannerKnowledge {
  kMeasured,  // "mpc"
  kOracle,    // "mpc-oracle"
};

// Where each executed plan came from, counted over the decisions since reset().
struct PlannerStats {
  long long decisions = 0;
  long long chose_warm_start = 0;
  long long chose_lgvf = 0;
  long long chose_lgvf_current = 0;
  long long chose_sample = 0;  // a sampled sequence
  long long chose_mean = 0;    // a round's weighted mean
  long long rollouts = 0;      // plans evaluated on the model
  // Fraction of decisions whose plan was a guidance law's [0, 1].
  double guidance_fraction() const {
    return decisions > 0 ? static_cast<double>(chose_lgvf + chose_lgvf_current) / decisions : 0.0;
  }
};

class MpcPolicy final : public Policy {
 public:
  MpcPolicy(const Scenario& scenario, PlannerKnowledge knowledge);

  void reset(const TrackingEnv& env, std::uint64_t seed) override;
  void act(const TrackingEnv& env, std::span<double> yaw_rates_radps) override;
  std::vector<std::pair<std::string, double>> diagnostics() const override;

  PlannerKnowledge knowledge() const { return knowledge_; }
  const MpcConfig& config() const { return config_; }
  int horizon() const { return config_.horizon_decisions; }

  // The cost S of a plan (horizon × L yaw rates, decision-major: u[k·L + i]) on the planning
  // model from the env's present state (mpc measures the current once per decision, whichever
  // of these calls comes first). Throws std::invalid_argument on a wrong size.
  double plan_cost(const TrackingEnv& env, std::span<const double> plan);
  // The lgvf (current_aware = false) or lgvf-current plan from the env's present state on the
  // planning model, as act() makes it (horizon × L).
  std::vector<double> guidance_plan(const TrackingEnv& env, bool current_aware);

  // The last act()'s chosen plan, its cost and the guidance candidates' costs (+inf when
  // guidance_candidates is off).
  std::span<const double> chosen_plan() const { return best_; }
  double chosen_cost() const { return best_cost_; }
  double lgvf_cost() const { return lgvf_cost_; }
  double lgvf_current_cost() const { return lgvf_current_cost_; }
  const PlannerStats& stats() const { return stats_; }
  // mpc's forecast of the drift AUV `auv` meets at q, from the last measurements [m/s].
  Vec2 forecast_drift(int auv, Vec2 q) const { return forecast_.drift(auv, q); }

 private:
  enum class Source { kWarmStart, kLgvf, kLgvfCurrent, kSample, kMean };

  // The measured current of "mpc": each AUV's drift now and the team's fitted gradient.
  struct CurrentForecast {
    std::vector<Vec2> drift_mps;                       // per AUV, at its position now
    std::vector<Vec2> origin_m;                        // where it was measured
    double gradient[2][2] = {{0.0, 0.0}, {0.0, 0.0}};  // ∂drift/∂q [1/s]
    double max_extrapolation_mps = 0.0;                // |gradient term| bound
    Vec2 drift(int auv, Vec2 q) const;
  };
  struct Measurement {
    Vec2 position_m;
    Vec2 drift_mps;
  };

  void measure(const TrackingEnv& env);
  void fit_gradient();
  // Before planning from the env's present state: the team size, mpc's measurement (once per
  // decision) and root_.
  void prepare(const TrackingEnv& env);
  // The planning model's state now (root_) from the env.
  void load_root(const TrackingEnv& env);
  // Advances `state` one decision with the team's yaw rates on the planning model.
  void model_step(WorldState& state, std::span<const double> yaw_rates) const;
  // What one rollout writes: each planner thread has its own.
  struct RolloutScratch {
    WorldState sim;
    std::vector<double> action;
    std::vector<double> phase;
    std::vector<int> land_nodes;
    std::vector<unsigned char> contact;
  };
  // Cost of one plan from root_; `record` (may be null) gets the plan lgvf makes when
  // `guidance` is given (then `plan` is ignored). Without `guidance` it reads only the
  // planner's state fixed for the decision, so rollouts on separate scratch run in parallel.
  double rollout(RolloutScratch& scratch, std::span<const double> plan, LgvfPolicy* guidance,
                 std::vector<double>* record);
  double decision_cost(RolloutScratch& scratch, const WorldState& state, bool contact_known,
                       double* band_terms) const;
  // Costs of the K plans in samples_ into costs_, on config_.threads threads.
  void rollout_samples(int samples);
  // One decision of a guidance law at `state` on the planning model's knowledge.
  void run_law(LgvfPolicy& law, const WorldState& state, std::span<double> out);
  void consider(std::span<const double> plan, double cost, Source source);

  PlannerKnowledge knowledge_;
  MpcConfig config_;
  Scenario scenario_;                  // the instance of the episode (set at reset)
  const WorldModel* truth_ = nullptr;  // the env's model, valid during act()
  // mpc-oracle's planning model: the env's, integrated with oracle_substeps physics steps per
  // decision (null: the env's itself).
  std::unique_ptr<WorldModel> planning_world_;
  int num_auvs_ = 0;
  Rng rng_;
  LgvfPolicy lgvf_;
  LgvfPolicy lgvf_current_;
  CurrentForecast forecast_;
  std::deque<std::vector<Measurement>> history_;  // per decision, newest last
  double target_sigma_m_ = 0.0;                   // position uncertainty of the estimate [m]
  WorldState root_;
  std::vector<RolloutScratch> scratch_;  // one per planner thread; [0] for the serial rollouts
  std::unique_ptr<ThreadPool> pool_;     // config_.threads ≥ 2
  std::vector<double> warm_;
  std::vector<double> best_;
  double best_cost_ = 0.0;
  Source best_source_ = Source::kWarmStart;
  double lgvf_cost_ = 0.0;
  double lgvf_current_cost_ = 0.0;
  bool measured_ = false;
  double measured_time_s_ = 0.0;  // of the last measurement
  // scratch
  std::vector<double> mean_;
  std::vector<double> samples_;  // K plans
  std::vector<double> costs_;
  std::vector<double> plan_record_;
  std::vector<double> action_;
  CurrentField::Snapshot snapshot_now_;
  CurrentField::Snapshot snapshot_mid_;
  PlannerStats stats_;
};

}  // namespace auvtrack
