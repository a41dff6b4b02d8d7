// Hyperparameters of the learning algorithms, read from the [train] table of a TOML file
// (docs/reference/train-keys.md lists the keys with their ranges). Defaults are the tuned
// configuration; the `paper` preset is Table I as printed. Like Scenario, validated once, then
// read-only.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config/learners.h"

namespace auvtrack {

// What the learner optimises (the env's reported rewards never change).
enum class RewardDecomposition {
  kScenario,  // the scenario's reward as given: one team head, or per-agent in individual mode
  kPerAgent,  // each agent's share of Eq. 15 (TrackingEnv::reward_shares), one critic head each
};

// Learner-side choice of the guidance observation (ObservationConfig::guidance): keep the
// scenario's, or set it for this run (the run's config.toml then records the scenario with
// it, so evaluation and resuming see the same observation).
enum class GuidanceObservationChoice {
  kScenario,           // as the scenario says
  kOff,                // not observed
  kCounterClockwise,   // counter-clockwise orbit field
  kClockwise,          // clockwise orbit field
  kReversing,          // counter-clockwise, reversed at the arena edge (GuidanceObservation)
  kReversingAvoiding,  // the same, bent around obstacles, edges and near AUVs
};

// Learner-side choice of the arena-edge observation (ObservationConfig::arena_edge).
enum class ArenaObservationChoice {
  kScenario,  // as the scenario says
  kOff,
  kOn,
};

// What a centralised critic (MASAC, MADDPG) reads.
enum class CriticView {
  kJoint,         // one input: every agent's observation, then every action, in agent order;
                  // one output head per reward head
  kAgentCentred,  // one network shared by the agents, evaluated once per agent i on the joint
                  // input ordered from i (i, i+1, … mod L, the order the observation lists the
                  // other AUVs in); its output is Q_i (a team head: the mean over the agents)
};

// How MASAC, MATD3 and MADDPG compute an update's gradients (MAPPO always uses LibTorch).
enum class UpdateKernels {
  kFused,     // hand-written forward and backward passes on OpenBLAS (rl/masac_fused.h,
              // rl/deterministic_fused.h)
  kLibTorch,  // LibTorch modules and autograd (the reference the fused passes are tested on)
};

struct TrainConfig {
  std::string preset = "tuned";  // the preset this config started from (informational)
  Algorithm algorithm = Algorithm::kMasac;
  std::vector<int> hidden_sizes = {64, 64};  // per hidden layer, actors and critics
  bool shared_actor = true;                  // one actor for all agents (+ one-hot agent index)
  // With shared_actor: the shared actor also reads a one-hot agent index. false = one policy
  // for all agents, told apart only by their observations (per-agent actors never read one).
  // false with the agent-centred critic is the tuned choice: every agent's experience then
  // trains the same actor and critic (docs/training.md).
  bool actor_agent_index = false;
  CriticView critic_view = CriticView::kAgentCentred;
  int episodes = 500;            // stop after this many finished episodes (N of Table I)
  std::int64_t total_steps = 0;  // also stop after this many env decisions (0 = no limit)
  int num_envs = 1;              // vectorized env copies (the paper: 1)
  int threads = 2;               // learner threads (1 or 2; results do not depend on it)
  double gamma = 0.95;           // β of Algorithm 1 (Table I: 0.99; see docs/training.md)
  double reward_scale = 0.1;     // rewards are multiplied by this before learning
  // Learner-side shaping: the collision term R3 counts this many times in the learning
  // reward (1 = the scenario's reward as is). The success metric fails an AUV for the rest
  // of the episode after one contact, which Eq. 13's −5 per step barely reflects. The env's
  // reported rewards and returns are never changed. Team rewards only. 20 rather than 5: with
  // 5, one of two training seeds kept colliding (docs/training.md).
  double collision_penalty_multiplier = 20.0;
  // Learner-side shaping: −k·|d_i − r0| per AUV and decision [1/m]. The paper's reward peaks
  // just outside r0 (R2 is −1 at r0 and 0 beyond it, R1's slope is only −1/m), so policies
  // settle 0.1–0.4 m outside the circle and often leave the ±0.2 m success band. k = 5 keeps
  // them in the band, but crowds the AUVs onto one circle where they touch; k = 1 with the
  // separation term is the tuned choice (measurements in docs/training.md). 0 = off.
  double standoff_penalty_per_m = 1.0;
  // Learner-side shaping: −k·(1 − d/D) per AUV and decision while its nearest other AUV is
  // closer than D (0 beyond). Eq. 14's formation term barely changes near contact and Eq. 13
  // only acts on contact, so without it AUVs crowd on the circle and touch, and one contact
  // fails that AUV for the rest of the episode. k = 0: off (measured in docs/training.md).
  double separation_penalty = 10.0;
  double separation_distance_m = 1.0;  // D [m]
  // Learner-side shaping: +b per AUV and decision while d_i is inside the success band
  // (success.band_inner_m, band_outer_m), the quantity the success metric counts (docs/model.md,
  // metrics).
  // Eq. 11–12 alone have their best value at r0 + 0 and a cliff of 1 just inside r0, so a
  // policy that hedges against the cliff drifts outward and out of the band. 0 = off.
  double band_bonus = 2.0;
  // Learner-side shaping: −P per AUV in the decision whose episode ends by termination
  // (leaving the arena, or a collision where the scenario makes it terminal). Leaving the
  // arena fails every AUV for the rest of the episode; with bootstrap_on_arena_exit the
  // learner would otherwise not see it at all (measured: without it no policy learned to
  // turn back at the edge, docs/training.md). 0 = off.
  double termination_penalty = 100.0;
  RewardDecomposition reward_decomposition = RewardDecomposition::kPerAgent;
  // The guidance field as an observation (tuned: reversing at the arena edge and avoiding
  // obstacles, edges and close AUVs, docs/training.md).
  GuidanceObservationChoice guidance_observation = GuidanceObservationChoice::kReversingAvoiding;
  // The nearest arena edge as an observation (tuned: on; with it the policies learn to turn
  // back at the edge within the quick budget, docs/training.md).
  ArenaObservationChoice arena_observation = ArenaObservationChoice::kOn;
  // Arena exit ends the episode (docs/model.md, arena exit); true = still bootstrap from the last
  // state when learning, so that leaving cannot look like an escape from negative rewards.
  bool bootstrap_on_arena_exit = true;
  // Start-phase curriculum: each training episode after the warm-up begins with a number of
  // decisions drawn uniformly from 0..N (per episode, from the run's seed) that the current
  // deterministic actor plays and the learner neither stores nor counts, so that the later
  // phases of an episode (the target reaching the arena edge, where the AUVs must turn back on
  // the inner arc) make up more of what it learns from. 0 = off; needs num_envs = 1.
  std::int64_t fast_forward_max_decisions = 0;
  double grad_clip_norm = 0.0;  // max global gradient norm per network (0 = off)
  int checkpoint_every = 10;    // episodes between checkpoints

  // Evaluation during training, like Stable-Baselines3's EvalCallback: every eval_every env
  // decisions the current deterministic policy plays eval_episodes episodes of its own env
  // (episode k seeded by evaluation_episode_seed(eval_seed, k), the same episodes every time;
  // the training's random streams are untouched, so training goes exactly as without). Rows go
  // to evaluations.csv, the policy with the best mean per-AUV success to best_policy.pt.
  std::int64_t eval_every = 0;    // env decisions between evaluations (0 = off)
  int eval_episodes = 10;         // episodes per evaluation
  std::int64_t eval_seed = 1000;  // seed of the evaluation episodes
  // Ends the run (normally: checkpoint, policy.pt) once an evaluation's mean per-AUV success
  // reaches this. 0 = off; needs eval_every.
  double stop_at_success = 0.0;

  // Off-policy (MASAC, MADDPG, MATD3).
  double tau = 0.005;  // Polyak rate of the target networks
  double actor_lr = 1e-3;
  double critic_lr = 1e-3;
  std::int64_t buffer_size = 1000000;
  int batch_size = 256;
  int warmup_steps = 5000;        // env decisions with uniform random actions first
  double updates_per_step = 1.0;  // gradient updates per env decision (update-to-data ratio)

  // MASAC entropy.
  bool auto_alpha = true;  // tune α toward target entropy
  double alpha = 0.2;      // initial (auto) or fixed α
  double alpha_lr = 3e-4;
  double target_entropy = -1.0;  // per agent and action element: −|A_i| in all
  // The same update either way (to float rounding); fused is several times faster at the
  // tuned sizes (docs/performance.md).
  UpdateKernels update_kernels = UpdateKernels::kFused;

  // MADDPG and MATD3 exploration: Gaussian noise σ (in normalised action units, 1 = half the
  // yaw-rate range) decays linearly from start to end over decay steps.
  double noise_start = 0.3;
  double noise_end = 0.05;
  std::int64_t noise_decay_steps = 100000;

  // MATD3 (TD3's three changes to DDPG, Fujimoto et al. 2018, "Addressing Function
  // Approximation Error in Actor-Critic Methods"): twin critics with the min in the target,
  // target-policy smoothing, delayed actor and target updates.
  double policy_noise = 0.2;  // σ of the target-policy smoothing noise (normalised action units)
  double noise_clip = 0.5;    // the smoothing noise is clipped to ±noise_clip (same units)
  int policy_delay = 2;       // critic updates per actor (and target) update

  // MAPPO.
  int rollout_steps = 2048;  // decisions per env copy between updates
  int ppo_epochs = 10;
  int minibatches = 8;
  double gae_lambda = 0.95;
  double clip_ratio = 0.2;
  double value_clip = 0.2;  // 0 = no value clipping
  double entropy_coef = 0.0;
  double value_coef = 0.5;
  double ppo_lr = 3e-4;
};

const char* algorithm_name(Algorithm algorithm);  // "invalid" for a value outside the enum
// The algorithm named `name` ("masac", ...), or nothing.
std::optional<Algorithm> algorithm_from_name(std::string_view name);
// Every learner's name, in kLearners order.
std::vector<std::string> learner_algorithm_names();
const char* critic_view_name(CriticView view);  // as the [train] table spells it

}  // namespace auvtrack
