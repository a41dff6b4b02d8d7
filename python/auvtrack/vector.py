"""Batched copies of the environment as numpy arrays over the C++ buffers (no copies)."""

from __future__ import annotations

import numbers

import numpy as np

from . import _auvtrack
from .parallel import (
    action_bounds,
    check_not_none,
    check_seed,
    float32_bounds,
    observation_bounds,
)
from .spaces import Box


class VectorEnv:
    """`num_envs` copies of the env stepped together in C++ (optionally on `num_threads`
    threads; results do not depend on the thread count). Copies reset themselves when their
    episode ends. num_envs must be in [1, MAX_NUM_ENVS] (2**20) and num_threads in
    [1, MAX_NUM_THREADS] (256); other values raise ValueError, non-integers TypeError.

    The array attributes are numpy views of buffers the C++ object owns, the same array
    objects for the env's lifetime, overwritten in place by every reset()/step() (copy what
    you want to keep):

    ``observations`` [N, L, obs], ``states`` [N, state], ``rewards`` [N, L],
    ``terminations`` [N], ``truncations`` [N] (float32, 1.0 when copy k's episode ended that
    way in the last step), ``final_observations`` [N, L, obs] / ``final_states`` [N, state]
    (the last observation of an episode that just ended; ``observations`` then already holds
    the next episode's first one) and ``reward_terms`` [N, 4] (R1..R4 team sums).
    """

    #: Bounds of the constructor's arguments: num_envs in [1, MAX_NUM_ENVS], num_threads in
    #: [1, MAX_NUM_THREADS] (more threads than copies run as many threads as copies).
    MAX_NUM_ENVS: int = _auvtrack.VectorEnv.MAX_NUM_ENVS
    MAX_NUM_THREADS: int = _auvtrack.VectorEnv.MAX_NUM_THREADS

    def __init__(self, num_envs, scenario="paper", seed=0, num_threads=1, **overrides):
        for name, value, most in (
            ("num_envs", num_envs, self.MAX_NUM_ENVS),
            ("num_threads", num_threads, self.MAX_NUM_THREADS),
        ):
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
                raise TypeError(f"{name} must be an int in [1, {most}] (got {value!r})")
            if not 1 <= value <= most:
                raise ValueError(f"{name} must be in [1, {most}] (got {value})")
        seed = check_seed(seed)
        self._scenario = _auvtrack.make_scenario(scenario, overrides)
        self._impl = _auvtrack.VectorEnv(self._scenario, int(num_envs), seed, int(num_threads))
        impl = self._impl
        self.num_envs = impl.num_envs
        self.num_agents = impl.num_agents
        self.possible_agents = [f"auv{i}" for i in range(self.num_agents)]
        # Created once: every read returns the same array objects.
        self._observations = impl.observations
        self._final_observations = impl.final_observations
        self._states = impl.states
        self._final_states = impl.final_states
        self._rewards = impl.rewards
        self._reward_terms = impl.reward_terms
        self._terminations = impl.terminations
        self._truncations = impl.truncations
        probe = _auvtrack.TrackingEnv(self._scenario)
        low, high = observation_bounds(probe.observation_labels(), probe.observation_size)
        self.observation_space = Box(low, high, dtype=np.float32)
        self.action_space = Box(*action_bounds(probe), dtype=np.float32)  # one agent's
        self.state_space = Box(*float32_bounds(-np.inf, np.inf, probe.state_size), dtype=np.float32)
        self._reset_done = False

    observations = property(lambda self: self._observations)
    final_observations = property(lambda self: self._final_observations)
    states = property(lambda self: self._states)
    final_states = property(lambda self: self._final_states)
    rewards = property(lambda self: self._rewards)
    reward_terms = property(lambda self: self._reward_terms)
    terminations = property(lambda self: self._terminations)
    truncations = property(lambda self: self._truncations)

    @property
    def scenario(self):
        return self._scenario

    def reset(self) -> np.ndarray:
        """New episodes in every copy; returns ``observations``."""
        self._impl.reset()
        self._reset_done = True
        return self._observations

    def step(self, actions):
        """actions: [num_envs, agents] yaw rates (float32 or float64, finite), or with commanded
        surge [num_envs, agents, 2] rows of [yaw rate, surge speed]. Returns the shared arrays
        (observations, rewards, terminations, truncations)."""
        if not self._reset_done:
            raise RuntimeError("VectorEnv.step() before reset(): call reset() first")
        check_not_none("actions", actions)
        a = np.asarray(actions)
        if a.dtype not in (np.float32, np.float64):
            raise ValueError(
                f"actions must be a float32 or float64 array of shape ({self.num_envs}, "
                f"{self.num_agents}), got dtype {a.dtype}"
            )
        self._impl.step(a)
        return self._observations, self._rewards, self._terminations, self._truncations

    def finished_episodes(self):
        """[(k, metrics dict)] for the copies whose episode ended in the last step."""
        return self._impl.finished_episodes()

    def episode_seeds(self) -> np.ndarray:
        """[N] uint64: the seed of the episode each copy is running."""
        return self._impl.episode_seeds()

    def close(self) -> None:
        pass

    def __repr__(self) -> str:
        return (
            f"<auvtrack.VectorEnv {self._scenario.name!r}: {self.num_envs} envs x "
            f"{self.num_agents} AUVs>"
        )
