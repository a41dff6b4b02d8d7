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
    "evaluation_episode_seed",
    "has_torch",
    "load_policy",
    "load_scenario",
    "parallel_env",
    "parse_scenario",
    "scenario_presets",
]
