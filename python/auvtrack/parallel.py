"""The PettingZoo-style parallel environment over the C++ TrackingEnv."""

from __future__ import annotations

import numbers
from collections.abc import Mapping

import numpy as np

from . import _auvtrack
from ._render import draw_frame
from .spaces import Box

try:  # pragma: no cover - depends on the environment
    from pettingzoo import ParallelEnv as _ParallelBase
except ImportError:
    _ParallelBase = object

_MAX_SEED = 2**64 - 1
_UNIT_BOUNDED = (
    "standoff_error",
    "heading_cos",
    "heading_sin",
    "target_bearing_x",  # unit vector
    "target_bearing_y",
)


def check_seed(seed, what: str = "seed") -> int:
    """`seed` as an int in [0, 2^64), or a clear error."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"{what} must be an int in [0, 2**64) or None (got {seed!r})")
    seed = int(seed)
    if not 0 <= seed <= _MAX_SEED:
        raise ValueError(f"{what} must be in [0, 2**64) (got {seed})")
    return seed


def observation_bounds(labels, size):
    """Per-element bounds: [-1, 1] for the tanh/cos/sin elements, unbounded otherwise (all
    unbounded should the labels not describe `size` elements)."""
    low = np.full(size, -np.inf, dtype=np.float32)
    high = np.full(size, np.inf, dtype=np.float32)
    if len(labels) != size:
        return low, high
    for j, name in enumerate(labels):
        if name in _UNIT_BOUNDED or name.endswith("_clearance"):
            low[j], high[j] = -1.0, 1.0
    return low, high


def float32_bounds(low, high, size):
    """(low, high) as float32 arrays of `size` (gymnasium warns about float64 bounds)."""
    return np.full(size, low, dtype=np.float32), np.full(size, high, dtype=np.float32)


def action_bounds(env):
    """One agent's action bounds as float32 arrays: [ω_min], or [ω_min, surge_min] with
    commanded surge (and the highs alike)."""
    if env.action_size == 1:
        return float32_bounds(env.action_low, env.action_high, 1)
    return (
        np.array([env.action_low, env.surge_low], dtype=np.float32),
        np.array([env.action_high, env.surge_high], dtype=np.float32),
    )


def check_not_none(name: str, value) -> None:
    """TypeError for None or a sequence/object array holding None: numpy would turn such an
    action into NaN."""
    if value is None:
        raise TypeError(f"{name} is None; expected a yaw rate in rad/s")
    if isinstance(value, np.ndarray) and value.dtype != object:
        return
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            a = np.asarray(value, dtype=object)
        except ValueError:
            return  # ragged: the caller's shape check reports it
        for index in np.ndindex(a.shape):
            if a[index] is None:
                raise TypeError(f"{name}[{', '.join(map(str, index))}] is None; expected a yaw "
                                "rate in rad/s")


def agent_action(agent: str, value, size: int = 1):
    """One agent's action, checked: its yaw rate from a scalar or a shape-(1,) array, or with
    commanded surge (size 2) a shape-(2,) array [yaw rate, surge speed]."""
    check_not_none(f"action of agent '{agent}'", value)
    what = "yaw rate in rad/s" if size == 1 else "[yaw rate in rad/s, surge speed in m/s]"
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(
            f"action of agent '{agent}' must be {'a number' if size == 1 else 'two numbers'} "
            f"({what}), got {value!r}"
        ) from e
    if a.shape not in (((1,), ()) if size == 1 else ((2,),)):
        raise ValueError(
            f"action of agent '{agent}' must have shape ({size},) ({what}), got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        shown = float(a.reshape(())) if size == 1 else a.tolist()
        raise ValueError(f"action of agent '{agent}' is not finite ({shown})")
    return float(a.reshape(())) if size == 1 else a.reshape(2)


class ParallelEnv(_ParallelBase):
    """Cooperative multi-AUV target tracking with the PettingZoo parallel API.

    Agents "auv0", "auv1", ... each choose a yaw rate [rad/s] in [ω_min, ω_max] (out-of-range
    actions are clipped by the simulator). Every agent acts at every decision and the episode
    ends for all of them at once (leaving the arena: termination; max_decisions: truncation),
    after which ``agents`` is empty until ``reset()``.
    """

    metadata = {"render_modes": ["rgb_array"], "name": "auvtrack_v0", "is_parallelizable": True}

    def __init__(self, scenario="paper", render_mode=None, render_size=512, **overrides):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array' (got {render_mode!r})")
        self.render_mode = render_mode
        size = int(render_size)
        if size < 16:
            raise ValueError(f"render_size must be >= 16 pixels (got {render_size})")
        self._render_size = (size, size)
        self._scenario = _auvtrack.make_scenario(scenario, overrides)
        self._scenario_dict = None
        self._env = _auvtrack.TrackingEnv(self._scenario)
        count = self._env.num_agents
        self.possible_agents = [f"auv{i}" for i in range(count)]
        self.agents = []
        self._labels = self._env.observation_labels()
        low, high = observation_bounds(self._labels, self._env.observation_size)
        self.observation_spaces = {
            a: Box(low, high, dtype=np.float32) for a in self.possible_agents
        }
        action_low, action_high = action_bounds(self._env)
        self.action_spaces = {
            a: Box(action_low, action_high, dtype=np.float32) for a in self.possible_agents
        }
        self.state_space = Box(
            *float32_bounds(-np.inf, np.inf, self._env.state_size), dtype=np.float32
        )
        self._seed_stream = np.random.default_rng()
        self._split = "train"
        self._episode_seed = None
        self._trail = []

    # -- PettingZoo API -------------------------------------------------------------------------

    def observation_space(self, agent):
        return self.observation_spaces[agent]

    def action_space(self, agent):
        return self.action_spaces[agent]

    @property
    def num_agents(self) -> int:
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        return len(self.possible_agents)

    @property
    def unwrapped(self):
        return self

    def reset(self, seed=None, options=None):
        """Starts an episode. reset(seed=s) runs episode seed s exactly (as `auvtrack simulate
        --seed s --split train`); reset() without a seed continues a stream seeded by the last
        given seed. A scenario distribution draws the episode's instance from the seed:
        options={"split": "test"} draws held-out test instances (the default is "train"; the
        split holds for later resets until another is given)."""
        if options is not None and not isinstance(options, Mapping):
            raise TypeError(f"options must be a dict or None (got {type(options).__name__})")
        if options:
            unknown = sorted(set(options) - {"split"})
            if unknown:
                raise ValueError(f"reset() takes only the option 'split' (got {unknown})")
            split = options["split"]
            if split not in ("train", "test"):
                raise ValueError(f"options['split'] must be 'train' or 'test' (got {split!r})")
            self._split = split
        if seed is not None:
            episode_seed = check_seed(seed)
            self._seed_stream = np.random.default_rng(episode_seed)
        else:
            episode_seed = int(self._seed_stream.integers(0, 2**63))
        self._env.reset(episode_seed, self._split)
        self._scenario_dict = None
        self._episode_seed = episode_seed
        self.agents = list(self.possible_agents)
        if self.render_mode == "rgb_array":
            self._trail = [self._env.positions()]
        observations = self._observations()
        distances = self._env.distances_to_target()
        infos = {
            a: {
                "distance_to_target": float(distances[i]),
                "episode_seed": episode_seed,
                "split": self._split,
            }
            for i, a in enumerate(self.agents)
        }
        return observations, infos

    def builtin_actions(self, policy):
        """The action dict that `policy` (auvtrack.builtin_policy) commands in the present state.
        The policy is reset at each episode's first decision, with the episode's seed, as
        `auvtrack simulate` resets it: call it at every decision of the episode."""
        if not self.agents:
            raise RuntimeError("builtin_actions() needs a running episode: call reset() first")
        if not isinstance(policy, _auvtrack.BuiltinPolicy):
            raise TypeError(
                f"policy must come from auvtrack.builtin_policy (got {type(policy).__name__})"
            )
        if self._env.decision_step == 0:
            policy.reset(self._env, self._episode_seed)
        commanded = policy.act(self._env)
        # float64, not the action space's float32: step() then commands exactly what
        # `auvtrack simulate` commands.
        return {
            a: np.array(commanded[i], dtype=np.float64).reshape(self._env.action_size)
            for i, a in enumerate(self.possible_agents)
        }

    def step(self, actions):
        if not self.agents:
            raise RuntimeError(
                "step() needs a running episode: call reset() first (the last one has ended)"
                if self._episode_seed is not None
                else "step() before reset(): call reset() first"
            )
        if not isinstance(actions, Mapping):
            raise TypeError(
                f"actions must be a dict {{agent: yaw rate}}, got {type(actions).__name__}"
            )
        unknown = [a for a in actions if a not in self.possible_agents]
        if unknown:
            raise KeyError(f"actions for unknown agents {unknown} (agents: {self.possible_agents})")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise KeyError(f"actions dict lacks the live agents {missing} (every agent must act)")
        size = self._env.action_size
        joint = np.array([agent_action(a, actions[a], size) for a in self.agents], dtype=np.float64)
        self._env.step(joint)
        if self.render_mode == "rgb_array":
            self._trail.append(self._env.positions())

        agents = self.agents
        observations = self._observations()
        reward_values = self._env.rewards()
        rewards = {a: float(reward_values[i]) for i, a in enumerate(agents)}
        terminated, truncated = self._env.terminated, self._env.truncated
        terminations = {a: terminated for a in agents}
        truncations = {a: truncated for a in agents}
        distances = self._env.distances_to_target()
        terms = self._env.reward_terms()
        contacts = self._env.contacts()
        step = self._env.decision_step
        infos = {}
        for i, a in enumerate(agents):
            infos[a] = {
                "distance_to_target": float(distances[i]),
                "reward_terms": dict(terms),
                "contact": {
                    "auv": bool(contacts[i, 0]),
                    "obstacle": bool(contacts[i, 1]),
                    "target": bool(contacts[i, 2]),
                },
                "decision_step": step,
            }
        if terminated or truncated:
            for i, a in enumerate(agents):
                metrics = self._env.metrics()
                infos[a]["episode"] = metrics
                infos[a]["success"] = metrics["per_auv_success"][i]
                infos[a]["episode_seed"] = self._episode_seed
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """Global state [state_size] float32: target position/velocity, AUV poses, time."""
        return self._env.state()

    def render(self) -> np.ndarray:
        """The current frame as an H×W×3 uint8 array (trails when render_mode='rgb_array')."""
        if self._scenario_dict is None:
            # The episode's instance (a distribution draws one per reset).
            self._scenario_dict = self._env.scenario.to_dict()
        trail = self._trail if self.render_mode == "rgb_array" else None
        return draw_frame(
            self._scenario_dict,
            self._env.target_position(),
            self._env.positions(),
            self._env.headings(),
            trails=trail,
            size=self._render_size,
        )

    def close(self) -> None:
        self._trail = []

    # -- extras ---------------------------------------------------------------------------------

    @property
    def scenario(self):
        """The resolved auvtrack.Scenario (overrides applied): a distribution stays one."""
        return self._scenario

    @property
    def instance(self):
        """The current episode's scenario: the drawn instance of a distribution (a fixed
        scenario is its own instance)."""
        return self._env.scenario

    @property
    def observation_labels(self):
        """Names of the per-agent observation elements, in order."""
        return list(self._labels)

    @property
    def episode_seed(self):
        """Seed of the current episode (None before the first reset)."""
        return self._episode_seed

    def positions(self) -> np.ndarray:
        """AUV positions [L, 2] in metres (float64, world frame)."""
        return self._env.positions()

    def headings(self) -> np.ndarray:
        """AUV headings [L] in radians."""
        return self._env.headings()

    def target_position(self) -> np.ndarray:
        return self._env.target_position()

    def _observations(self):
        obs = self._env.observations()  # a fresh [L, obs] float32 array every call
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def __repr__(self) -> str:
        return f"<auvtrack.ParallelEnv {self._scenario.name!r}: {self.possible_agents}>"


def parallel_env(scenario="paper", render_mode=None, **overrides) -> ParallelEnv:
    """The PettingZoo parallel env: a preset name or TOML path (or Scenario), plus scenario
    overrides as double-underscore TOML key paths, e.g. time__max_decisions=300."""
    return ParallelEnv(scenario, render_mode=render_mode, **overrides)
