"""auvtrack: cooperative multi-AUV target tracking (Python bindings of the C++ simulator).

    import auvtrack
    env = auvtrack.parallel_env("paper", time__max_decisions=300)   # PettingZoo parallel API
    obs, infos = env.reset(seed=3)
    obs, rewards, terminations, truncations, infos = env.step({a: [0.0] for a in env.agents})

Also: JointActionEnv (Gymnasium single-agent view), VectorEnv (batched, zero-copy numpy
views of the C++ buffers), load_policy (trained runs), load_scenario, evaluation_episode_seed.
See python/README.md.
"""

from __future__ import annotations

from . import _auvtrack
from ._auvtrack import ConfigError, Scenario, evaluation_episode_seed
from .joint import JointActionEnv
from .parallel import ParallelEnv, parallel_env
from .policy import Policy, load_policy
from .spaces import HAVE_GYMNASIUM, Box
from .vector import VectorEnv

__version__ = _auvtrack.__version__
has_torch: bool = _auvtrack.has_torch


def load_scenario(scenario="paper", **overrides) -> Scenario:
    """A preset name or TOML path (or Scenario) with overrides such as time__max_decisions=300.

    Unknown keys raise KeyError; invalid values raise ConfigError (a ValueError) with the
    scenario loader's message."""
    return _auvtrack.make_scenario(scenario, overrides)


def parse_scenario(toml_text: str, source_name: str = "<string>") -> Scenario:
    """A scenario from TOML text (the file schema of docs/scenario.md)."""
    return _auvtrack.parse_scenario(toml_text, source_name)


def builtin_policy(name: str, scenario="paper", **overrides):
    """A built-in controller or planner by name (builtin_policy_names()), for `scenario` (a
    Scenario, preset name or TOML path, with overrides as load_scenario): drive a ParallelEnv
    with env.step(env.builtin_actions(policy)). ValueError names the choices for an unknown
    name."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, **overrides)
    elif overrides:
        raise TypeError("overrides apply to a scenario name or path, not to a Scenario")
    return _auvtrack.make_builtin_policy(name, scenario)


def builtin_policy_names():
    """The built-in policies' names (`auvtrack registry`)."""
    return list(_auvtrack.builtin_policy_names())


def scenario_presets():
    """The built-in scenarios as [(name, description)], default first."""
    return _auvtrack.scenario_presets()


__all__ = [
    "Box",
    "ConfigError",
    "HAVE_GYMNASIUM",
    "JointActionEnv",
    "ParallelEnv",
    "Policy",
    "Scenario",
    "VectorEnv",
    "builtin_policy",
    "builtin_policy_names",
    "evaluation_episode_seed",
    "has_torch",
    "load_policy",
    "load_scenario",
    "parallel_env",
    "parse_scenario",
    "scenario_presets",
]
