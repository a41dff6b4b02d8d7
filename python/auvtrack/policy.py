"""Trained policies from run directories, evaluated by the C++ (LibTorch) actor."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np

from . import _auvtrack


class Policy:
    """A trained run's deterministic policy (the actor's mean action), as `auvtrack eval` runs it.

    ``policy(obs)`` with obs [L, obs] → yaw rates [L]; [N, L, obs] → [N, L] (float32, rad/s);
    a policy trained with commanded surge (``action_size`` 2) adds a last axis of 2: [yaw
    rate, surge speed (m/s)]. ``policy(obs_dict)`` with parallel_env's observation dict →
    {agent: array([yaw])} (or array([yaw, surge])), ready for ``env.step``. A non-finite observation raises ValueError naming its index ([agent,
    element] or [batch, agent, element]).
    """

    def __init__(self, impl, run_dir):
        self._impl = impl
        self.run_dir = run_dir
        self.num_agents = impl.num_agents
        self.observation_size = impl.observation_size
        self.action_size = impl.action_size
        self.possible_agents = [f"auv{i}" for i in range(self.num_agents)]

    @property
    def scenario(self):
        """The run's scenario: parallel_env(policy.scenario) is the env it was trained on."""
        return self._impl.scenario

    @property
    def algorithm(self) -> str:
        return self._impl.algorithm

    @property
    def seed(self) -> int:
        return self._impl.seed

    def __call__(self, observations):
        if isinstance(observations, Mapping):
            missing = [a for a in self.possible_agents if a not in observations]
            if missing:
                raise KeyError(f"observations lack agents {missing} (the policy controls all of "
                               f"{self.possible_agents})")
            stacked = np.stack([np.asarray(observations[a]) for a in self.possible_agents])
            actions = self._impl.act(np.ascontiguousarray(stacked, dtype=np.float32))
            if self.action_size == 1:
                return {a: actions[i : i + 1] for i, a in enumerate(self.possible_agents)}
            return {a: actions[i] for i, a in enumerate(self.possible_agents)}
        try:
            obs = np.ascontiguousarray(observations, dtype=np.float32)
        except (TypeError, ValueError) as e:
            raise ValueError(f"observations must be a float array, got {observations!r}") from e
        return self._impl.act(obs)

    def __repr__(self) -> str:
        return f"<auvtrack.Policy {self.algorithm} from {self.run_dir!r}>"


def load_policy(run_dir) -> Policy:
    """The trained policy of a run directory (its config.toml and policy.pt). Raises
    RuntimeError when auvtrack was built without torch, ValueError/RuntimeError with the
    loader's message for a bad directory."""
    path = os.fspath(run_dir)
    return Policy(_auvtrack.load_policy(path), path)
