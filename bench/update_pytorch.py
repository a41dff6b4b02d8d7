#!/usr/bin/python3
"""The learners' updates of src/rl written in Python with PyTorch, for the speed comparison with
bench/rl_update_bench.cpp (scripts/bench_updates.py runs both and prints the table).

    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 /usr/bin/python3 bench/update_pytorch.py \
        [--algorithms masac,matd3,maddpg,mappo] [--widths 64,256] [--networks joint,tuned] \
        [--seconds 3] [--repetitions 3] [--json]

The same shapes and networks as the C++ benchmark, on one thread: 3 agents, 22 observations,
one action each; MLPs in → width → width → out with ReLU between the layers (networks.cpp); one
actor shared by the agents. Networks "joint": the critic reads the joint observation and action
in agent order and the actor a one-hot agent index; "tuned": the agent-centred critic (one
network evaluated for each agent on the joint input rotated to start at that agent, the mean of
the agents' values as the team value) and an index-free actor (TrainConfig's defaults).

- masac: one update on a replay batch of 256 = twin-critic step, actor step with the critics
  frozen, α step, Polyak on the target critics.
- matd3: one update() call = one critic step (smoothed target actions, twin target critics);
  every policy_delay-th call (2) also the actor step on Q1 and Polyak on all targets.
- maddpg: critic step, actor step, Polyak on both targets.
- mappo: one PPO update over a rollout of the tuned config's shape (--mappo-shape): GAE(λ) over
  the rollout, value normalisation, then epochs × minibatches clipped-surrogate steps (tuned
  networks, one value head per agent). Its rate counts minibatch gradient steps per second;
  samples per second counts rollout samples.

Hyperparameters are TrainConfig's defaults (γ = 0.95, τ = 0.005, learning rates, TD3 noise,
PPO clip ratios); they do not change the work done. What differs from the C++ learners: each
parameter tensor is its own optimiser and Polyak operand (the C++ learners pack each network
role into one buffer), MASAC's actor step differentiates through the freshly updated critics
(frozen for that step) instead of copies one update old, and GAE loops over the rollout's
decisions in Python, on tensors.
"""

import argparse
import copy
import json
import math
import statistics
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

AGENTS, OBS, BATCH = 3, 22, 256
STATE = 4 + 4 * AGENTS + 1  # TrackingEnv's global state for 3 AUVs
REPLAY_ROWS = 4096
LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0

# TrainConfig's defaults (src/config/train_config.h).
GAMMA, TAU, ACTOR_LR, CRITIC_LR = 0.95, 0.005, 1e-3, 1e-3
ALPHA, ALPHA_LR, TARGET_ENTROPY = 0.2, 3e-4, -1.0
POLICY_NOISE, NOISE_CLIP, POLICY_DELAY = 0.2, 0.5, 2
GAE_LAMBDA, CLIP_RATIO, VALUE_CLIP, ENTROPY_COEF, VALUE_COEF, PPO_LR = (
    0.95, 0.2, 0.2, 0.0, 0.5, 3e-4)
# rollout_steps, num_envs, minibatches, ppo_epochs of the tuned config.
TUNED_MAPPO_SHAPE = (2048, 1, 8, 10)

ALGORITHMS = ("masac", "matd3", "maddpg", "mappo")
NETWORKS = ("joint", "tuned")


def mlp(inp, width, out):
    return nn.Sequential(nn.Linear(inp, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU(),
                         nn.Linear(width, out))


def squashed_log_prob(z, mean, log_std):
    """log density of tanh(z), z ~ N(mean, exp(log_std)^2), summed over the last dimension."""
    gaussian = -0.5 * ((z - mean) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
    log_det = 2 * (math.log(2) - z - F.softplus(-2 * z))
    return (gaussian - log_det).sum(-1)


class Actor(nn.Module):
    """One network for all agents; observations [B, L, obs] → outputs [B, L, outputs]."""

    def __init__(self, width, outputs, agent_index):
        super().__init__()
        self.agent_index = agent_index
        self.net = mlp(OBS + (AGENTS if agent_index else 0), width, outputs)
        self.register_buffer("eye", torch.eye(AGENTS))

    def forward(self, obs):
        if self.agent_index:
            index = self.eye.unsqueeze(0).expand(obs.shape[0], AGENTS, AGENTS)
            obs = torch.cat([obs, index], -1)
        return self.net(obs)

    def heads(self, obs):
        out = self(obs)
        return out[..., :1], out[..., 1:].clamp(LOG_STD_MIN, LOG_STD_MAX)

    def sample(self, obs, noise):
        mean, log_std = self.heads(obs)
        z = mean + log_std.exp() * noise
        return torch.tanh(z), squashed_log_prob(z, mean, log_std)

    def mean_action(self, obs):
        return torch.tanh(self(obs))


class Critic(nn.Module):
    """Q(joint observation, joint action) → [B, 1], joint or agent-centred (networks.h)."""

    def __init__(self, width, agent_centred):
        super().__init__()
        self.agent_centred = agent_centred
        self.net = mlp(AGENTS * (OBS + 1), width, 1)
        order = [(i + k) % AGENTS for i in range(AGENTS) for k in range(AGENTS)]
        self.register_buffer("rotations", torch.tensor(order))

    def joint_input(self, obs, act):
        b = obs.shape[0]
        if not self.agent_centred:
            return torch.cat([obs.reshape(b, -1), act.reshape(b, -1)], -1)
        return torch.cat([obs.index_select(1, self.rotations).reshape(b, AGENTS, -1),
                          act.index_select(1, self.rotations).reshape(b, AGENTS, -1)], -1)

    def evaluate(self, joint_input):
        q = self.net(joint_input)
        return q.squeeze(-1).mean(-1, keepdim=True) if self.agent_centred else q

    def forward(self, obs, act):
        return self.evaluate(self.joint_input(obs, act))


def frozen_copy(module):
    target = copy.deepcopy(module)
    for p in target.parameters():
        p.requires_grad_(False)
    return target


def polyak(target, source):
    with torch.no_grad():
        for pt, ps in zip(target.parameters(), source.parameters()):
            pt.mul_(1 - TAU).add_(ps, alpha=TAU)


def set_requires_grad(parameters, flag):
    for p in parameters:
        p.requires_grad_(flag)


class Replay:
    """REPLAY_ROWS random transitions with a team reward; sample() draws BATCH rows."""

    def __init__(self):
        def uniform(*shape):
            return torch.rand(*shape) * 2 - 1

        self.data = [uniform(REPLAY_ROWS, AGENTS, OBS), uniform(REPLAY_ROWS, AGENTS, 1),
                     -torch.rand(REPLAY_ROWS, 1), uniform(REPLAY_ROWS, AGENTS, OBS),
                     torch.zeros(REPLAY_ROWS, 1)]

    def sample(self):
        index = torch.randint(0, REPLAY_ROWS, (BATCH,))
        return [x.index_select(0, index) for x in self.data]


def twin_critics(width, agent_centred):
    q1, q2 = Critic(width, agent_centred), Critic(width, agent_centred)
    params = list(q1.parameters()) + list(q2.parameters())
    return q1, q2, frozen_copy(q1), frozen_copy(q2), params


def masac(width, networks):
    centred = networks == "tuned"
    actor = Actor(width, 2, agent_index=not centred)
    q1, q2, q1t, q2t, critic_params = twin_critics(width, centred)
    log_alpha = torch.full((AGENTS,), math.log(ALPHA), requires_grad=True)
    actor_opt = torch.optim.Adam(actor.parameters(), ACTOR_LR)
    critic_opt = torch.optim.Adam(critic_params, CRITIC_LR)
    alpha_opt = torch.optim.Adam([log_alpha], ALPHA_LR)
    replay = Replay()

    def update():
        o, a, r, o2, d = replay.sample()
        alpha = log_alpha.exp().detach()
        with torch.no_grad():
            a2, lp2 = actor.sample(o2, torch.randn(BATCH, AGENTS, 1))
            x2 = q1t.joint_input(o2, a2)
            soft = torch.min(q1t.evaluate(x2), q2t.evaluate(x2)) - (lp2 * alpha).sum(-1, True)
            y = r + GAMMA * (1 - d) * soft
        x = q1.joint_input(o, a)
        q = q1.evaluate(x)
        critic_loss = F.mse_loss(q, y) + F.mse_loss(q2.evaluate(x), y)
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()

        set_requires_grad(critic_params, False)
        action, lp = actor.sample(o, torch.randn(BATCH, AGENTS, 1))
        q_pi = torch.min(q1(o, action), q2(o, action))
        actor_loss = ((lp * alpha).sum(-1, True) - q_pi).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        set_requires_grad(critic_params, True)

        alpha_loss = -(log_alpha * (lp.detach() + TARGET_ENTROPY)).mean(0).sum()
        alpha_opt.zero_grad()
        alpha_loss.backward()
        alpha_opt.step()
        polyak(q1t, q1)
        polyak(q2t, q2)
        return (critic_loss.item(), q.mean().item(), actor_loss.item(), -lp.mean().item(),
                log_alpha.exp().mean().item())

    return update


def matd3(width, networks):
    centred = networks == "tuned"
    actor = Actor(width, 1, agent_index=not centred)
    actor_target = frozen_copy(actor)
    q1, q2, q1t, q2t, critic_params = twin_critics(width, centred)
    actor_opt = torch.optim.Adam(actor.parameters(), ACTOR_LR)
    critic_opt = torch.optim.Adam(critic_params, CRITIC_LR)
    replay = Replay()
    critic_updates = 0

    def update():
        nonlocal critic_updates
        o, a, r, o2, d = replay.sample()
        with torch.no_grad():
            noise = (POLICY_NOISE * torch.randn(BATCH, AGENTS, 1)).clamp(-NOISE_CLIP, NOISE_CLIP)
            a2 = (actor_target.mean_action(o2) + noise).clamp(-1, 1)
            x2 = q1t.joint_input(o2, a2)
            y = r + GAMMA * (1 - d) * torch.min(q1t.evaluate(x2), q2t.evaluate(x2))
        x = q1.joint_input(o, a)
        q = q1.evaluate(x)
        critic_loss = F.mse_loss(q, y) + F.mse_loss(q2.evaluate(x), y)
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        critic_updates += 1
        stats = [critic_loss.item(), q.mean().item()]
        if critic_updates % POLICY_DELAY != 0:
            return stats

        actor_loss = -q1(o, actor.mean_action(o)).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        polyak(q1t, q1)
        polyak(q2t, q2)
        polyak(actor_target, actor)
        stats.append(actor_loss.item())
        return stats

    return update


def maddpg(width, networks):
    centred = networks == "tuned"
    actor = Actor(width, 1, agent_index=not centred)
    critic = Critic(width, centred)
    actor_target, critic_target = frozen_copy(actor), frozen_copy(critic)
    actor_opt = torch.optim.Adam(actor.parameters(), ACTOR_LR)
    critic_opt = torch.optim.Adam(critic.parameters(), CRITIC_LR)
    replay = Replay()

    def update():
        o, a, r, o2, d = replay.sample()
        with torch.no_grad():
            y = r + GAMMA * (1 - d) * critic_target(o2, actor_target.mean_action(o2))
        q = critic(o, a)
        critic_loss = F.mse_loss(q, y)
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()

        actor_loss = -critic(o, actor.mean_action(o)).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        polyak(critic_target, critic)
        polyak(actor_target, actor)
        return critic_loss.item(), actor_loss.item(), q.mean().item()

    return update


class ValueNorm:
    """Running mean and variance of the value targets per head, in double (mappo.h)."""

    MIN_VARIANCE = 1e-2

    def __init__(self, heads):
        self.count = 0.0
        self.mean = torch.zeros(heads, dtype=torch.double)
        self.m2 = torch.zeros(heads, dtype=torch.double)

    def update(self, targets):
        x = targets.double().reshape(-1, self.mean.shape[0])
        n = float(x.shape[0])
        batch_mean = x.mean(0)
        batch_m2 = ((x - batch_mean) ** 2).sum(0)
        total = self.count + n
        delta = batch_mean - self.mean
        self.mean = self.mean + delta * (n / total)
        self.m2 = self.m2 + batch_m2 + delta ** 2 * (self.count * n / total)
        self.count = total

    def std(self):
        if self.count == 0.0:
            return torch.ones_like(self.mean)
        return (self.m2 / self.count).clamp_min(self.MIN_VARIANCE).sqrt()

    def normalize(self, x):
        return ((x.double() - self.mean) / self.std()).to(x.dtype)

    def denormalize(self, x):
        return (x.double() * self.std() + self.mean).to(x.dtype)


def gae(rewards, values, dones, bootstrap, last_values):
    """GAE(λ) over [T, N, H] rows with episode ends (rollout_buffer.h), accumulated in double."""
    r, v, b = rewards.double(), values.double(), bootstrap.double()
    done = dones.double().unsqueeze(-1)
    advantages = torch.zeros_like(r)
    next_advantage = torch.zeros_like(r[0])
    steps = r.shape[0]
    for t in reversed(range(steps)):
        next_value = v[t + 1] if t + 1 < steps else last_values.double()
        next_value = torch.where(done[t] > 0.5, b[t], next_value)
        delta = r[t] + GAMMA * next_value - v[t]
        next_advantage = delta + GAMMA * GAE_LAMBDA * (1 - done[t]) * next_advantage
        advantages[t] = next_advantage
    return advantages.float(), (advantages + v).float()


def mappo(width, shape):
    steps, envs, minibatches, epochs = shape
    heads = AGENTS  # per-agent rewards (tuned: reward_decomposition = "per-agent")
    actor = Actor(width, 2, agent_index=False)
    critic = mlp(STATE, width, heads)
    optimizer = torch.optim.Adam(list(actor.parameters()) + list(critic.parameters()), PPO_LR,
                                 eps=1e-5)
    value_norm = ValueNorm(heads)

    # A rollout collected by the agent's own policy on random observations and states, random
    # rewards, an episode end every 500 decisions (as the C++ benchmark).
    observations = torch.rand(steps, envs, AGENTS, OBS) * 2 - 1
    states = torch.rand(steps, envs, STATE) * 2 - 1
    with torch.no_grad():
        mean, log_std = actor.heads(observations)
        pre_squash = mean + log_std.exp() * torch.randn(mean.shape)
        log_probs = squashed_log_prob(pre_squash, mean, log_std)
        raw_values = critic(states)
    rewards = -torch.rand(steps, envs, heads)
    dones = torch.zeros(steps, envs)
    dones[499::500] = 1.0
    bootstrap = torch.zeros(steps, envs, heads)
    last_values = torch.zeros(envs, heads)

    def flat(rows):
        return rows.flatten(0, 1)

    obs_b, states_b, pre_b, log_probs_b, raw_b = (
        flat(x) for x in (observations, states, pre_squash, log_probs, raw_values))
    samples = steps * envs
    half_log_two_pi_e = 0.5 * math.log(2 * math.pi * math.e)

    def update():
        advantages, returns = gae(rewards, value_norm.denormalize(raw_values), dones, bootstrap,
                                  last_values)
        advantages, returns = flat(advantages), flat(returns)
        value_norm.update(returns)
        targets = value_norm.normalize(returns)
        centred = advantages - advantages.mean()
        advantages = centred / (centred.pow(2).mean().sqrt() + 1e-8)
        sums = [0.0] * 5
        for epoch in range(epochs):
            order = torch.randperm(samples)
            for part in range(minibatches):
                index = order[part * samples // minibatches:(part + 1) * samples // minibatches]
                mean, log_std = actor.heads(obs_b.index_select(0, index))
                log_prob = squashed_log_prob(pre_b.index_select(0, index), mean, log_std)
                log_ratio = log_prob - log_probs_b.index_select(0, index)
                ratio = log_ratio.exp()
                advantage = advantages.index_select(0, index)
                surrogate = torch.min(ratio * advantage,
                                      ratio.clamp(1 - CLIP_RATIO, 1 + CLIP_RATIO) * advantage)
                policy_loss = -surrogate.mean()
                entropy = (log_std + half_log_two_pi_e).sum(-1).mean()
                v = critic(states_b.index_select(0, index))
                target = targets.index_select(0, index)
                v_old = raw_b.index_select(0, index)
                v_clipped = v_old + (v - v_old).clamp(-VALUE_CLIP, VALUE_CLIP)
                value_loss = 0.5 * torch.max((v - target) ** 2, (v_clipped - target) ** 2).mean()
                loss = policy_loss - ENTROPY_COEF * entropy + VALUE_COEF * value_loss
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
                with torch.no_grad():
                    stats = (policy_loss.item(), value_loss.item(), entropy.item(),
                             ((ratio - 1) - log_ratio).mean().item(),
                             ((ratio - 1).abs() > CLIP_RATIO).float().mean().item())
                sums = [s + x for s, x in zip(sums, stats)]
        return [s / (epochs * minibatches) for s in sums]

    return update


OFF_POLICY = {"masac": masac, "matd3": matd3, "maddpg": maddpg}


def rates(update, seconds, repetitions, warmup):
    """update() calls per second in each of `repetitions` windows of at least `seconds`, and
    the share of each window that the process ran on a CPU (below 1: other work took the core).
    """
    for _ in range(warmup):
        update()
    out, cpu_shares = [], []
    for _ in range(repetitions):
        calls, start, cpu_start = 0, time.perf_counter(), time.process_time()
        while True:
            update()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed >= seconds:
                break
        out.append(calls / elapsed)
        cpu_shares.append((time.process_time() - cpu_start) / elapsed)
    return out, cpu_shares


def parse_list(text, allowed=None, kind=str):
    items = [kind(x) for x in text.split(",") if x]
    if allowed is not None:
        bad = [x for x in items if x not in allowed]
        if bad:
            raise argparse.ArgumentTypeError(f"unknown {bad}, choose from {','.join(allowed)}")
    return items


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algorithms", default=",".join(ALGORITHMS),
                        type=lambda s: parse_list(s, ALGORITHMS))
    parser.add_argument("--widths", default="64,256", type=lambda s: parse_list(s, kind=int))
    parser.add_argument("--networks", default=",".join(NETWORKS),
                        type=lambda s: parse_list(s, NETWORKS),
                        help="off-policy networks to run (MAPPO always runs the tuned ones)")
    parser.add_argument("--seconds", type=float, default=3.0,
                        help="length of one timing window (at least one update)")
    parser.add_argument("--repetitions", type=int, default=3,
                        help="timing windows per configuration; the median is reported")
    parser.add_argument("--mappo-shape", default=",".join(map(str, TUNED_MAPPO_SHAPE)),
                        type=lambda s: parse_list(s, kind=int),
                        help="rollout_steps,num_envs,minibatches,ppo_epochs (default: tuned)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    if len(args.mappo_shape) != 4 or min(args.mappo_shape) < 1:
        parser.error("--mappo-shape needs four positive integers")
    if args.seconds <= 0 or args.repetitions < 1:
        parser.error("--seconds must be positive and --repetitions at least 1")

    torch.set_num_threads(1)
    if not args.json:
        print(f"torch {torch.__version__}, threads {torch.get_num_threads()}", flush=True)
    results = []
    for algorithm in args.algorithms:
        for networks in (("tuned",) if algorithm == "mappo" else args.networks):
            for width in args.widths:
                torch.manual_seed(1)
                row = {"algorithm": algorithm, "networks": networks, "width": width}
                if algorithm == "mappo":
                    steps, envs, minibatches, epochs = args.mappo_shape
                    update = mappo(width, args.mappo_shape)
                    per_update, cpu_shares = rates(update, args.seconds, args.repetitions, 1)
                    row["rates"] = [u * epochs * minibatches for u in per_update]
                    row["samples_per_second"] = statistics.median(per_update) * steps * envs
                    row["mappo_shape"] = args.mappo_shape
                else:
                    update = OFF_POLICY[algorithm](width, networks)
                    row["rates"], cpu_shares = rates(update, args.seconds, args.repetitions, 5)
                row["updates_per_second"] = statistics.median(row["rates"])
                row["cpu_share"] = statistics.median(cpu_shares)
                results.append(row)
                if not args.json:
                    extra = (f", {row['samples_per_second']:.0f} samples/s"
                             if algorithm == "mappo" else "")
                    print(f"{algorithm} {networks} width {width}: "
                          f"{row['updates_per_second']:.1f} updates/s{extra} "
                          f"(CPU share {row['cpu_share']:.2f})", flush=True)
    if args.json:
        json.dump({"torch": torch.__version__, "threads": torch.get_num_threads(),
                   "results": results}, sys.stdout, indent=1)
        print()


if __name__ == "__main__":
    main()
