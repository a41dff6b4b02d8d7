"""A Gymnasium-style single-agent view of the team (for Stable-Baselines3 and the like)."""

from __future__ import annotations

import numpy as np

from .parallel import ParallelEnv, check_not_none
from .spaces import Box

try:  # pragma: no cover - depends on the environment
    import gymnasium

    _EnvBase = gymnasium.Env
except ImportError:
    gymnasium = None
    _EnvBase = object


class JointActionEnv(_EnvBase):
    """One agent that controls every AUV: observation = the agents' observations concatenated
    ([L * obs] float32, agent 0 first), action = the L yaw rates [rad/s], reward = the team
    reward (agent 0's; with reward.mode = "individual" that is AUV 0's own reward).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario="paper", render_mode=None, **overrides):
        self._env = ParallelEnv(scenario, render_mode=render_mode, **overrides)
        self.render_mode = render_mode
        agents = self._env.possible_agents
        self._agents = agents
        spaces = [self._env.observation_space(a) for a in agents]
        low = np.concatenate([s.low for s in spaces]).astype(np.float32)
        high = np.concatenate([s.high for s in spaces]).astype(np.float32)
        self.observation_space = Box(low, high, dtype=np.float32)
        a0 = self._env.action_space(agents[0])
        self._action_size = a0.shape[0]  # 1, or 2 with commanded surge (yaw rate, surge speed)
        self.action_space = Box(
            np.tile(a0.low, len(agents)), np.tile(a0.high, len(agents)), dtype=np.float32
        )

    @property
    def parallel_env(self) -> ParallelEnv:
        """The underlying multi-agent env."""
        return self._env

    @property
    def scenario(self):
        return self._env.scenario

    def _flat(self, observations) -> np.ndarray:
        flat = np.concatenate([observations[a] for a in self._agents])
        return flat.astype(np.float32, copy=False)

    def reset(self, *, seed=None, options=None):
        if _EnvBase is not object:
            super().reset(seed=seed)  # seeds gymnasium's self.np_random
        observations, infos = self._env.reset(seed=seed, options=options)
        info = {
            "distance_to_target": np.array([infos[a]["distance_to_target"] for a in self._agents]),
            "episode_seed": self._env.episode_seed,
        }
        return self._flat(observations), info

    def step(self, action):
        check_not_none("action", action)
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"action must be {len(self._agents)} yaw rates, got {action!r}") from e
        k = self._action_size
        if a.shape != (k * len(self._agents),):
            per_auv = "one yaw rate per AUV, rad/s" if k == 1 else "[yaw rate, surge speed] per AUV"
            raise ValueError(
                f"action must have shape ({k * len(self._agents)},) ({per_auv}), "
                f"got shape {a.shape}"
            )
        observations, rewards, terminations, truncations, infos = self._env.step(
            {agent: a[k * i : k * (i + 1)] for i, agent in enumerate(self._agents)}
        )
        first = self._agents[0]
        info = {
            "rewards": np.array([rewards[x] for x in self._agents]),
            "distance_to_target": np.array([infos[x]["distance_to_target"] for x in self._agents]),
            "reward_terms": infos[first]["reward_terms"],
        }
        if "episode" in infos[first]:
            info["episode"] = infos[first]["episode"]
        return (
            self._flat(observations),
            rewards[first],
            terminations[first],
            truncations[first],
            info,
        )

    def render(self):
        return self._env.render()

    def close(self):
        self._env.close()

    def __repr__(self) -> str:
        return f"<auvtrack.JointActionEnv {self._env.scenario.name!r}: {len(self._agents)} AUVs>"
