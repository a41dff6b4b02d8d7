"""Tests of the auvtrack Python package (plain unittest: `python3 -m unittest`).

ctest runs them with PYTHONPATH=<build>/python and AUVTRACK_BIN=<build>/auvtrack; the checks
against the command-line tool are skipped when AUVTRACK_BIN is not set, the load_policy checks
when auvtrack was built without torch.
"""

from __future__ import annotations

import csv
import gc
import json
import math
import os
import pickle
import subprocess
import tempfile
import unittest
from collections import defaultdict
from pathlib import Path

import numpy as np

import auvtrack

AUVTRACK_BIN = os.environ.get("AUVTRACK_BIN")
SHORT = {"time__max_decisions": 40}  # short episodes for the API checks


def read_trajectory(path):
    """{step: {vehicle: (x, y, heading)}} from a trajectory CSV of the CLI."""
    out = defaultdict(dict)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            out[int(row["step"])][row["vehicle"]] = (
                float(row["x"]),
                float(row["y"]),
                float(row["heading"]),
            )
    return dict(out)


def run_cli(*args, cwd=None):
    result = subprocess.run(
        [AUVTRACK_BIN, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600
    )
    if result.returncode != 0:
        raise AssertionError(f"auvtrack {' '.join(map(str, args))} failed:\n{result.stderr}")
    return result.stdout


def sample_actions(env, agents):
    return {a: env.action_space(a).sample() for a in agents}


class ScenarioOverrideTest(unittest.TestCase):
    def test_overrides_set_keys(self):
        env = auvtrack.parallel_env("paper", time__max_decisions=300, reward__mode="individual")
        d = env.scenario.to_dict()
        self.assertEqual(env.scenario.max_decisions, 300)
        self.assertEqual(d["time"]["max_decisions"], 300)
        self.assertEqual(d["reward"]["mode"], "individual")
        self.assertEqual(d["auv"]["starts_m"], [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]])

    def test_table_dict_and_array_index(self):
        s = auvtrack.load_scenario("paper", reward={"mode": "individual"}, obstacle__0__radius_m=1)
        d = s.to_dict()
        self.assertEqual(d["reward"]["mode"], "individual")
        self.assertEqual(d["reward"]["follow_a"], 6.0)  # the rest of [reward] is kept
        self.assertEqual(d["obstacle"][0]["radius_m"], 1.0)
        two = auvtrack.load_scenario("paper", auv__starts_m=np.array([[16.0, 16.0], [16.0, 14.0]]))
        self.assertEqual(two.num_auvs, 2)
        self.assertEqual(auvtrack.parallel_env(two).possible_agents, ["auv0", "auv1"])
        self.assertEqual(auvtrack.load_scenario("paper", obstacle=[]).to_dict()["obstacle"], [])

    def test_unknown_override_is_a_key_error_naming_it(self):
        keys = ("time__max_decision", "nosuch", "time__max_decisions__x", "obstacle__5__radius_m")
        for key in keys:
            with self.subTest(key=key), self.assertRaises(KeyError) as ctx:
                auvtrack.parallel_env("paper", **{key: 1})
            self.assertIn(key, str(ctx.exception))
        with self.assertRaises(KeyError) as ctx:
            auvtrack.load_scenario("paper", reward={"mod": "team"})
        self.assertIn("reward__mod", str(ctx.exception))

    def test_invalid_value_is_a_value_error_with_the_loader_message(self):
        with self.assertRaises(ValueError) as ctx:
            auvtrack.parallel_env("paper", time__max_decisions=0)
        self.assertIsInstance(ctx.exception, auvtrack.ConfigError)
        self.assertIn("time.max_decisions: must be in [1, 100000000] (got 0)", str(ctx.exception))
        with self.assertRaises(ValueError) as ctx:
            auvtrack.parallel_env("paper", reward__mode="selfish")
        self.assertIn("reward.mode", str(ctx.exception))
        with self.assertRaises(ValueError) as ctx:
            auvtrack.parallel_env("paper", time__max_decisions=1.5)
        self.assertIn("expected an integer", str(ctx.exception))
        with self.assertRaises(ValueError):
            auvtrack.parallel_env("paper", auv__speed_mps=-1.0)
        with self.assertRaises(ValueError):
            auvtrack.parallel_env("paper", time__max_decisions=object())
        with self.assertRaises(ValueError) as ctx:
            auvtrack.parallel_env("no-such-preset")
        self.assertIn("no-such-preset", str(ctx.exception))

    def test_scenario_file_and_pickle(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "two.toml"
            path.write_text('name = "two"\n[auv]\nstarts_m = [[5.0, 5.0], [5.0, 4.0]]\n')
            env = auvtrack.parallel_env(path, time__max_decisions=7)
            self.assertEqual(env.scenario.name, "two")
            self.assertEqual(env.possible_agents, ["auv0", "auv1"])
            bad = Path(tmp) / "bad.toml"
            bad.write_text("[auv]\nstarts_m = [[1.0, 1.0]]\nspeed_mps = -1.0\n")
            with self.assertRaises(ValueError) as ctx:
                auvtrack.parallel_env(str(bad))
            self.assertIn("auv.speed_mps", str(ctx.exception))
        s = auvtrack.load_scenario("strong-currents", time__max_decisions=9)
        t = pickle.loads(pickle.dumps(s))
        self.assertEqual(t.to_toml(), s.to_toml())
        self.assertEqual(auvtrack.parse_scenario(s.to_toml()).to_toml(), s.to_toml())
        names = [name for name, _ in auvtrack.scenario_presets()]
        self.assertEqual(names[0], "paper")


class ParallelApiTest(unittest.TestCase):
    """Checks modelled on PettingZoo's parallel_api_test."""

    def test_metadata_and_agents(self):
        env = auvtrack.parallel_env("paper", **SHORT)
        self.assertEqual(env.metadata["name"], "auvtrack_v0")
        self.assertEqual(env.metadata["render_modes"], ["rgb_array"])
        self.assertIsNone(env.render_mode)
        self.assertEqual(env.possible_agents, ["auv0", "auv1", "auv2"])
        self.assertEqual(env.agents, [])
        self.assertEqual(env.max_num_agents, 3)
        self.assertIs(env.unwrapped, env)

    def test_spaces_are_cached(self):
        env = auvtrack.parallel_env("paper")
        for agent in env.possible_agents:
            self.assertIs(env.observation_space(agent), env.observation_space(agent))
            self.assertIs(env.action_space(agent), env.action_space(agent))
            self.assertIs(env.observation_space(agent), env.observation_spaces[agent])
            space = env.action_space(agent)
            self.assertEqual(space.shape, (1,))
            self.assertEqual(space.dtype, np.float32)
            self.assertAlmostEqual(float(space.low[0]), -math.pi / 3, places=6)
            self.assertAlmostEqual(float(space.high[0]), math.pi / 3, places=6)
            self.assertEqual(env.observation_space(agent).dtype, np.float32)
        self.assertEqual(env.observation_space("auv0").shape, (env._env.observation_size,))

    def test_observation_labels_describe_the_observation(self):
        env = auvtrack.parallel_env("paper")
        obs, _ = env.reset(seed=0)
        self.assertEqual(len(env.observation_labels), obs["auv0"].shape[0])

    def test_rollout_conformance(self):
        env = auvtrack.parallel_env("paper", **SHORT)
        obs, infos = env.reset(seed=11)
        self.assertEqual(set(obs), set(env.agents))
        self.assertEqual(set(infos), set(env.agents))
        for agent in env.agents:
            self.assertEqual(obs[agent].dtype, np.float32)
            self.assertEqual(obs[agent].shape, env.observation_space(agent).shape)
            self.assertTrue(env.observation_space(agent).contains(obs[agent]), agent)
        for space in env.action_spaces.values():
            space.seed(5)
        state = env.state()
        self.assertEqual(state.dtype, np.float32)
        self.assertTrue(env.state_space.contains(state))
        steps = 0
        while env.agents:
            live = list(env.agents)
            obs, rewards, terminations, truncations, infos = env.step(sample_actions(env, live))
            steps += 1
            for d in (obs, rewards, terminations, truncations, infos):
                self.assertEqual(set(d), set(live))
            for agent in live:
                self.assertTrue(env.observation_space(agent).contains(obs[agent]))
                self.assertIsInstance(rewards[agent], float)
                self.assertIsInstance(terminations[agent], bool)
                self.assertIsInstance(truncations[agent], bool)
                info = infos[agent]
                self.assertGreaterEqual(info["distance_to_target"], 0.0)
                self.assertEqual(
                    set(info["reward_terms"]), {"approach", "follow", "collision", "formation"}
                )
                self.assertEqual(info["decision_step"], steps)
            self.assertEqual(env.state().shape, env.state_space.shape)
            self.assertTrue(env.state_space.contains(env.state()))
            if not env.agents:
                self.assertTrue(all(truncations.values()) or all(terminations.values()))
                for i, agent in enumerate(live):
                    metrics = infos[agent]["episode"]
                    for key in ("per_auv_success", "system_success", "collisions", "horizon"):
                        self.assertIn(key, metrics)
                    self.assertEqual(len(metrics["per_auv_success"]), 3)
                    self.assertEqual(infos[agent]["success"], metrics["per_auv_success"][i])
            self.assertLessEqual(steps, 40)
        self.assertEqual(steps, 40)  # sampled headings stay in the arena for 40 s
        self.assertEqual(env.agents, [])
        self.assertEqual(env.num_agents, 0)
        with self.assertRaises(RuntimeError):
            env.step({a: [0.0] for a in env.possible_agents})
        obs, _ = env.reset()  # a new episode after the end
        self.assertEqual(env.agents, env.possible_agents)

    def test_team_reward_and_individual_mode(self):
        env = auvtrack.parallel_env("paper", **SHORT)
        env.reset(seed=1)
        _, rewards, _, _, infos = env.step({a: [0.1] for a in env.agents})
        self.assertEqual(len(set(rewards.values())), 1)  # Eq. 15: one team reward
        terms = infos["auv0"]["reward_terms"]
        self.assertAlmostEqual(rewards["auv0"], sum(terms.values()), places=9)
        self.assertAlmostEqual(
            terms["approach"], -sum(i["distance_to_target"] for i in infos.values()), places=9
        )
        env = auvtrack.parallel_env("paper", reward__mode="individual", **SHORT)
        env.reset(seed=1)
        _, rewards, _, _, _ = env.step({a: [0.1] for a in env.agents})
        self.assertEqual(len(set(rewards.values())), 3)

    def test_termination_on_leaving_the_arena(self):
        env = auvtrack.parallel_env("paper", arena__half_width_m=16.5)
        env.reset(seed=0)
        steps = 0
        while env.agents:
            _, _, terminations, truncations, infos = env.step({a: [0.0] for a in env.agents})
            steps += 1
        self.assertTrue(all(terminations.values()))
        self.assertFalse(any(truncations.values()))
        self.assertTrue(infos["auv0"]["episode"]["left_arena"])
        self.assertLess(steps, 2000)

    def test_render(self):
        env = auvtrack.parallel_env("paper", render_mode="rgb_array", render_size=200, **SHORT)
        env.reset(seed=2)
        for _ in range(5):
            env.step({a: [0.5] for a in env.agents})
        frame = env.render()
        self.assertEqual(frame.shape, (200, 200, 3))
        self.assertEqual(frame.dtype, np.uint8)
        self.assertGreater(len(np.unique(frame.reshape(-1, 3), axis=0)), 5)
        # The target starts at the centre of the arena and is drawn red there.
        centre = frame[97:104, 96:104].reshape(-1, 3).astype(int)
        self.assertTrue(np.any((centre[:, 0] > 150) & (centre[:, 1] < 100)))
        plain = auvtrack.parallel_env("paper")
        plain.reset(seed=2)
        self.assertEqual(plain.render().shape, (512, 512, 3))
        env.close()
        with self.assertRaises(ValueError):
            auvtrack.parallel_env("paper", render_mode="human")


class SeedTest(unittest.TestCase):
    """PettingZoo's seed_test: the same seed gives the same rollout; another seed differs."""

    def rollout(self, seed, steps=25):
        env = auvtrack.parallel_env("paper", **SHORT)
        obs, _ = env.reset(seed=seed)
        for agent in env.possible_agents:
            env.action_space(agent).seed(seed)
        trace = [np.stack([obs[a] for a in env.possible_agents])]
        for _ in range(steps):
            obs, rewards, _, _, _ = env.step(sample_actions(env, env.agents))
            trace.append(np.stack([obs[a] for a in env.possible_agents]))
            trace.append(np.array([rewards[a] for a in env.possible_agents], dtype=np.float32))
        return trace

    def test_same_seed_same_rollout(self):
        a, b = self.rollout(42), self.rollout(42)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)

    def test_different_seeds_differ(self):
        a, b = self.rollout(42), self.rollout(43)
        self.assertFalse(np.array_equal(a[0], b[0]))  # initial headings are drawn from the seed

    def test_unseeded_resets_follow_the_last_seed(self):
        env = auvtrack.parallel_env("paper", **SHORT)
        env.reset(seed=7)
        first = env.reset()[0]["auv0"].copy()
        env.reset(seed=7)
        again = env.reset()[0]["auv0"]
        np.testing.assert_array_equal(first, again)
        with self.assertRaises(ValueError):
            env.reset(seed=-1)
        with self.assertRaises(TypeError):
            env.reset(seed=1.5)
        with self.assertRaises(ValueError):
            env.reset(seed=1, options={"x": 1})


class ErrorTest(unittest.TestCase):
    def setUp(self):
        self.env = auvtrack.parallel_env("paper", **SHORT)

    def test_step_before_reset(self):
        with self.assertRaises(RuntimeError):
            self.env.step({a: [0.0] for a in self.env.possible_agents})

    def test_bad_actions(self):
        env = self.env
        env.reset(seed=0)
        good = {a: [0.0] for a in env.agents}
        cases = [
            (ValueError, {**good, "auv1": [0.0, 0.1]}, "shape"),
            (ValueError, {**good, "auv1": np.zeros((1, 1))}, "shape"),
            (ValueError, {**good, "auv2": [float("nan")]}, "not finite"),
            (ValueError, {**good, "auv0": np.array([np.inf], dtype=np.float32)}, "not finite"),
            (ValueError, {**good, "auv0": "fast"}, "auv0"),
            (KeyError, {"auv0": [0.0], "auv1": [0.0]}, "auv2"),
            (KeyError, {**good, "auv9": [0.0]}, "auv9"),
        ]
        for error, actions, needle in cases:
            with self.subTest(needle=needle), self.assertRaises(error) as ctx:
                env.step(actions)
            self.assertIn(needle, str(ctx.exception))
        with self.assertRaises(TypeError):
            env.step([0.0, 0.0, 0.0])
        # Nothing was stepped by the failed calls; scalars and out-of-range values are fine
        # (the simulator clips to [ω_min, ω_max]).
        _, _, _, _, infos = env.step({"auv0": 0.0, "auv1": np.float32(5.0), "auv2": [-5.0]})
        self.assertEqual(infos["auv0"]["decision_step"], 1)

    def test_cxx_errors_are_python_errors(self):
        core = auvtrack._auvtrack.TrackingEnv(auvtrack.load_scenario("paper"))
        with self.assertRaises(ValueError):
            core.step(np.zeros(2))
        with self.assertRaises(ValueError):
            core.step(np.array([0.0, np.nan, 0.0]))
        one = auvtrack.load_scenario("paper", time__max_decisions=1)
        short = auvtrack._auvtrack.TrackingEnv(one)
        short.step(np.zeros(3))
        with self.assertRaises(RuntimeError):  # std::logic_error: the episode is over
            short.step(np.zeros(3))


@unittest.skipUnless(AUVTRACK_BIN, "AUVTRACK_BIN (the auvtrack executable) is not set")
class CliEqualityTest(unittest.TestCase):
    """parallel_env reproduces `auvtrack simulate` step for step."""

    def test_straight_policy_trajectory(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = run_cli(
                "simulate", "--scenario", "paper", "--policy", "straight", "--seed", 3,
                "--out", Path(tmp) / "traj.csv",
            )
            summary = json.loads(out)
            trajectory = read_trajectory(Path(tmp) / "traj.csv")
        env = auvtrack.parallel_env("paper")
        env.reset(seed=3)
        names = env.possible_agents
        team_return, step = 0.0, 0

        def check(step):
            rows = trajectory[step]
            expected = np.array([rows[a][:2] for a in names])
            np.testing.assert_array_equal(env.positions(), expected, err_msg=f"step {step}")
            np.testing.assert_array_equal(env.headings(), [rows[a][2] for a in names])
            np.testing.assert_array_equal(env.target_position(), rows["target"][:2])

        check(0)
        while env.agents:
            _, rewards, _, _, infos = env.step({a: np.zeros(1, dtype=np.float32) for a in names})
            step += 1
            team_return += rewards["auv0"]
            check(step)
        self.assertEqual(step, max(trajectory))
        self.assertEqual(team_return, summary["return_agent0"])
        metrics = infos["auv0"]["episode"]
        for key in ("per_auv_success", "system_success", "collisions", "first_contact_step"):
            self.assertEqual(metrics[key], summary[key], key)

    def test_joint_action_env_matches(self):
        out = run_cli("simulate", "--scenario", "paper", "--policy", "straight", "--seed", 3)
        summary = json.loads(out)
        env = auvtrack.JointActionEnv("paper")
        obs, info = env.reset(seed=3)
        self.assertEqual(obs.shape, env.observation_space.shape)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
            total += reward
            done = terminated or truncated
        self.assertEqual(total, summary["return_agent0"])
        self.assertEqual(info["episode"]["per_auv_success"], summary["per_auv_success"])


class BuiltinPolicyTest(unittest.TestCase):
    """The built-in controllers and planners drive a ParallelEnv as the CLI runs them."""

    def test_names_and_errors(self):
        names = auvtrack.builtin_policy_names()
        for name in ("straight", "lgvf", "lgvf-current", "mpc", "mpc-oracle"):
            self.assertIn(name, names)
        with self.assertRaisesRegex(ValueError, "unknown policy 'nope'.*mpc-oracle"):
            auvtrack.builtin_policy("nope")
        policy = auvtrack.builtin_policy("lgvf", "paper", **SHORT)
        env = auvtrack.parallel_env("paper", **SHORT)
        with self.assertRaises(RuntimeError):
            env.builtin_actions(policy)  # before reset
        env.reset(seed=1)
        with self.assertRaises(TypeError):
            env.builtin_actions(lambda obs: obs)

    @unittest.skipUnless(AUVTRACK_BIN, "AUVTRACK_BIN (the auvtrack executable) is not set")
    def test_planner_matches_simulate(self):
        with tempfile.TemporaryDirectory() as tmp:
            scenario = Path(tmp) / "small.toml"
            scenario.write_text(
                'base = "strong-currents"\n[time]\nmax_decisions = 30\n'
                "[mpc]\nsamples = 8\nhorizon_decisions = 10\n"
            )
            for name in ("mpc", "mpc-oracle"):
                out = run_cli(
                    "simulate", "--scenario", scenario, "--policy", name, "--seed", 4,
                    "--out", Path(tmp) / f"{name}.csv",
                )
                summary = json.loads(out)
                trajectory = read_trajectory(Path(tmp) / f"{name}.csv")
                policy = auvtrack.builtin_policy(name, str(scenario))
                env = auvtrack.parallel_env(str(scenario))
                env.reset(seed=4)
                step = 0
                while env.agents:
                    _, _, _, _, infos = env.step(env.builtin_actions(policy))
                    step += 1
                    rows = trajectory[step]
                    expected = np.array([rows[a][:2] for a in env.possible_agents])
                    np.testing.assert_array_equal(env.positions(), expected, err_msg=name)
                self.assertEqual(step, 30)
                self.assertEqual(infos["auv0"]["episode"]["system_success"],
                                 summary["system_success"])
                self.assertEqual(policy.diagnostics["decisions"], 30)


class DistributionTest(unittest.TestCase):
    """A scenario distribution draws each episode's instance from the episode seed."""

    def test_reset_draws_the_instance_of_the_seed_and_split(self):
        env = auvtrack.parallel_env("paper-random")
        env.reset(seed=5, options={"split": "test"})
        first = env.instance.to_toml()
        _, infos = env.reset(seed=5)  # the split holds
        self.assertEqual(env.instance.to_toml(), first)
        self.assertEqual(infos["auv0"]["split"], "test")
        env.reset(seed=6)
        self.assertNotEqual(env.instance.to_toml(), first)
        env.reset(seed=5, options={"split": "train"})
        self.assertNotEqual(env.instance.to_toml(), first)
        self.assertIn("uniform", env.scenario.to_toml())  # the distribution stays one
        self.assertNotIn("uniform", env.instance.to_toml())

    def test_the_instance_is_the_one_the_cli_writes(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "instance.toml"
            run_cli("instance", "--scenario", "paper-random", "--seed", 9, "--out", path)
            text = path.read_text()
        env = auvtrack.parallel_env("paper-random")
        env.reset(seed=9, options={"split": "test"})
        body = "".join(line + "\n" for line in text.splitlines() if not line.startswith("#"))
        self.assertEqual(env.instance.to_toml(), body)

    def test_bad_options_are_errors(self):
        env = auvtrack.parallel_env("paper-random")
        with self.assertRaisesRegex(ValueError, "'train' or 'test'"):
            env.reset(seed=1, options={"split": "validation"})
        with self.assertRaisesRegex(ValueError, "only the option 'split'"):
            env.reset(seed=1, options={"splits": "test"})


class JointActionEnvTest(unittest.TestCase):
    def test_spaces_and_step(self):
        env = auvtrack.JointActionEnv("paper", **SHORT)
        per_agent = env.parallel_env.observation_space("auv0").shape[0]
        self.assertEqual(env.observation_space.shape, (3 * per_agent,))
        self.assertEqual(env.action_space.shape, (3,))
        obs, info = env.reset(seed=4)
        self.assertEqual(obs.dtype, np.float32)
        self.assertTrue(env.observation_space.contains(obs))
        self.assertEqual(info["episode_seed"], 4)
        parallel = auvtrack.parallel_env("paper", **SHORT)
        pobs, _ = parallel.reset(seed=4)
        np.testing.assert_array_equal(obs, np.concatenate([pobs[a] for a in parallel.agents]))
        env.action_space.seed(0)
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        self.assertIsInstance(reward, float)
        self.assertEqual(reward, float(info["rewards"][0]))
        self.assertFalse(terminated or truncated)
        with self.assertRaises(ValueError):
            env.step(np.zeros(2))
        with self.assertRaises(ValueError):
            env.step(np.array([0.0, np.nan, 0.0]))
        self.assertEqual(env.render().ndim, 3)


class VectorEnvTest(unittest.TestCase):
    def test_shared_memory(self):
        venv = auvtrack.VectorEnv(4, "paper", seed=0, time__max_decisions=5)
        obs = venv.observations
        pointer = obs.__array_interface__["data"][0]
        self.assertEqual(obs.shape, (4, 3, venv.observation_space.shape[0]))
        self.assertEqual(obs.dtype, np.float32)
        self.assertIs(venv.reset(), obs)
        before = obs.copy()
        actions = np.full((4, 3), 0.2, dtype=np.float32)
        result = venv.step(actions)
        self.assertIs(result[0], obs)
        self.assertIs(venv.observations, obs)
        self.assertEqual(venv.observations.__array_interface__["data"][0], pointer)
        self.assertTrue(np.shares_memory(venv.observations, obs))
        self.assertFalse(np.array_equal(before, obs))  # written in place
        for name in ("states", "rewards", "terminations", "truncations", "final_observations"):
            a, b = getattr(venv, name), getattr(venv, name)
            self.assertIs(a, b)
            self.assertTrue(np.shares_memory(a, b), name)
        # The arrays keep the C++ object (their owner) alive; fresh reads from it are views of
        # the same buffers, too.
        self.assertIs(obs.base, venv._impl)
        self.assertTrue(np.shares_memory(venv._impl.observations, obs))
        self.assertEqual(venv.rewards.shape, (4, 3))
        self.assertEqual(venv.terminations.shape, (4,))
        self.assertEqual(venv.states.shape, (4, venv.state_space.shape[0]))

    def test_views_keep_the_env_alive(self):
        obs = auvtrack.VectorEnv(2, "paper").observations
        gc.collect()
        self.assertEqual(obs.shape[0], 2)
        self.assertTrue(np.all(np.isfinite(obs)))

    def test_matches_single_envs_and_auto_resets(self):
        venv = auvtrack.VectorEnv(3, "paper", seed=5, time__max_decisions=6)
        venv.reset()
        seeds = venv.episode_seeds().tolist()
        rng = np.random.default_rng(0)
        actions = [rng.uniform(-1, 1, size=(3, 3)) for _ in range(6)]
        for t, a in enumerate(actions):
            venv.step(a)  # float64 is accepted
            if t < 5:
                self.assertEqual(venv.finished_episodes(), [])
        self.assertTrue(np.all(venv.truncations == 1.0))
        finished = venv.finished_episodes()
        self.assertEqual([k for k, _ in finished], [0, 1, 2])
        finals = venv.final_observations.copy()
        for k in range(3):
            env = auvtrack.parallel_env("paper", time__max_decisions=6)
            obs, _ = env.reset(seed=seeds[k])
            names = env.possible_agents
            for a in actions:
                obs, _, _, truncations, infos = env.step(
                    {agent: a[k, i : i + 1].astype(np.float32) for i, agent in enumerate(names)}
                )
            np.testing.assert_array_equal(np.stack([obs[x] for x in names]), finals[k])
            self.assertEqual(
                finished[k][1]["per_auv_success"], infos["auv0"]["episode"]["per_auv_success"]
            )
        self.assertNotEqual(venv.episode_seeds().tolist(), seeds)  # copies started new episodes
        self.assertFalse(np.array_equal(venv.observations, finals))

    def test_threads_do_not_change_results(self):
        out = []
        for threads in (1, 2):
            venv = auvtrack.VectorEnv(5, "paper", seed=9, num_threads=threads)
            venv.reset()
            for _ in range(3):
                venv.step(np.full((5, 3), 0.3))
            out.append(venv.observations.copy())
        np.testing.assert_array_equal(out[0], out[1])

    def test_errors(self):
        venv = auvtrack.VectorEnv(2, "paper")
        with self.assertRaises(RuntimeError):
            venv.step(np.zeros((2, 3), dtype=np.float32))
        venv.reset()
        for bad, needle in (
            (np.zeros((3, 3), dtype=np.float32), "shape"),
            (np.zeros(6, dtype=np.float32), "shape"),
            (np.zeros((2, 3), dtype=np.int64), "dtype"),
            (np.array([[0.0, 0.0, 0.0], [0.0, np.nan, 0.0]]), "not finite"),
            (np.full((2, 3), 1e300), "not finite"),  # overflows float32
        ):
            with self.subTest(needle=needle), self.assertRaises(ValueError) as ctx:
                venv.step(bad)
            self.assertIn(needle, str(ctx.exception))
        for args in ((0,), (2, "paper", -1)):
            with self.assertRaises(ValueError):
                auvtrack.VectorEnv(*args)
        with self.assertRaises(KeyError):
            auvtrack.VectorEnv(2, "paper", nosuch=1)


class ArgumentCheckTest(unittest.TestCase):
    """Out-of-range and None arguments are Python errors that name the argument."""

    def test_vector_env_bounds(self):
        self.assertEqual(auvtrack.VectorEnv.MAX_NUM_ENVS, 2**20)
        self.assertEqual(auvtrack.VectorEnv.MAX_NUM_THREADS, 256)
        scenario = auvtrack.load_scenario("paper")
        core = auvtrack._auvtrack.VectorEnv
        for make in (
            lambda n, t: auvtrack.VectorEnv(n, scenario, num_threads=t),
            lambda n, t: core(scenario, n, 0, t),
        ):
            for num_envs, num_threads, needle in (
                (2**31, 1, "num_envs must be in [1, 1048576] (got 2147483648)"),
                (2**20 + 1, 1, "num_envs must be in [1, 1048576] (got 1048577)"),
                (0, 1, "num_envs must be in [1, 1048576] (got 0)"),
                (2, 1000, "num_threads must be in [1, 256] (got 1000)"),
                (2, 0, "num_threads must be in [1, 256] (got 0)"),
                (2, -(2**70), "num_threads must be in [1, 256]"),
            ):
                with self.subTest(needle=needle), self.assertRaises(ValueError) as ctx:
                    make(num_envs, num_threads)
                self.assertIn(needle, str(ctx.exception))
            for num_envs, num_threads, needle in ((2.0, 1, "num_envs"), (2, True, "num_threads")):
                with self.subTest(needle=needle), self.assertRaises(TypeError) as ctx:
                    make(num_envs, num_threads)
                self.assertIn(needle, str(ctx.exception))
        self.assertEqual(core(scenario, np.int64(2), 0, 256).num_envs, 2)  # the bound is allowed
        for seed, error in ((-1, ValueError), (2**64, ValueError), (1.5, TypeError)):
            with self.subTest(seed=seed), self.assertRaises(error) as ctx:
                core(scenario, 2, seed, 1)
            self.assertIn("seed", str(ctx.exception))

    def test_none_actions_are_type_errors_naming_the_action(self):
        env = auvtrack.parallel_env("paper", **SHORT)
        env.reset(seed=0)
        good = {a: [0.0] for a in env.agents}
        for actions, needle in (
            ({**good, "auv0": None}, "action of agent 'auv0' is None"),
            ({**good, "auv1": [None]}, "action of agent 'auv1'[0] is None"),
            ({**good, "auv2": np.array([None])}, "action of agent 'auv2'[0] is None"),
        ):
            with self.subTest(needle=needle), self.assertRaises(TypeError) as ctx:
                env.step(actions)
            self.assertIn(needle, str(ctx.exception))
        joint = auvtrack.JointActionEnv("paper", **SHORT)
        joint.reset(seed=0)
        for action, needle in ((None, "action is None"), ([0.0, None, 0.0], "action[1] is None")):
            with self.subTest(needle=needle), self.assertRaises(TypeError) as ctx:
                joint.step(action)
            self.assertIn(needle, str(ctx.exception))
        core = auvtrack._auvtrack.TrackingEnv(auvtrack.load_scenario("paper"))
        for action, needle in (
            (None, "yaw_rates_radps is None"),
            (np.array([0.0, None, 0.0], dtype=object), "yaw_rates_radps[1] is None"),
        ):
            with self.subTest(needle=needle), self.assertRaises(TypeError) as ctx:
                core.step(action)
            self.assertIn(needle, str(ctx.exception))
        venv = auvtrack.VectorEnv(2, "paper", **SHORT)
        venv.reset()
        bad = np.zeros((2, 3), dtype=object)
        bad[1, 2] = None
        for actions, needle in ((None, "actions is None"), (bad, "actions[1, 2] is None")):
            with self.subTest(needle=needle), self.assertRaises(TypeError) as ctx:
                venv.step(actions)
            self.assertIn(needle, str(ctx.exception))
            with self.subTest(needle=needle), self.assertRaises(TypeError) as ctx:
                venv._impl.step(actions)
            self.assertIn(needle, str(ctx.exception))
        # Nothing was stepped by the failed calls.
        _, _, _, _, infos = env.step(good)
        self.assertEqual(infos["auv0"]["decision_step"], 1)


class EvaluationSeedTest(unittest.TestCase):
    def test_evaluation_episode_seed(self):
        a = auvtrack.evaluation_episode_seed(1000, 0)
        self.assertIsInstance(a, int)
        self.assertEqual(a, auvtrack.evaluation_episode_seed(1000, 0))
        self.assertNotEqual(a, auvtrack.evaluation_episode_seed(1000, 1))
        self.assertNotEqual(a, 1000)


TINY_SCENARIO = """
name = "tiny"
[time]
max_decisions = 30
[auv]
starts_m = [[16.0, 16.0], [16.0, 15.0], [16.0, 14.0]]
[[obstacle]]
centre_m = [7.0, 8.0]
radius_m = 1.85
"""

TINY_TRAIN = """
[train]
algorithm = "masac"
hidden_sizes = [16, 16]
episodes = 2
warmup_steps = 20
batch_size = 16
buffer_size = 1000
threads = 1
checkpoint_every = 1
"""


@unittest.skipUnless(auvtrack.has_torch, "auvtrack was built without torch")
@unittest.skipUnless(AUVTRACK_BIN, "AUVTRACK_BIN (the auvtrack executable) is not set")
class LoadPolicyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        root = Path(cls.tmp.name)
        (root / "tiny.toml").write_text(TINY_SCENARIO)
        (root / "train.toml").write_text(TINY_TRAIN)
        cls.run_dir = root / "run"
        run_cli(
            "train", "--algo", "masac", "--scenario", root / "tiny.toml", "--config",
            root / "train.toml", "--seed", 1, "--out", cls.run_dir, "--plain-progress",
        )
        cls.eval_json = json.loads(
            run_cli("eval", "--run", cls.run_dir, "--episodes", 1, "--trajectory", root / "t.csv")
        )
        cls.trajectory = read_trajectory(root / "t.csv")
        cls.scenario_path = root / "tiny.toml"

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_reproduces_eval_trajectory(self):
        policy = auvtrack.load_policy(self.run_dir)
        self.assertEqual(policy.num_agents, 3)
        self.assertEqual(policy.algorithm, "masac")
        # The run's scenario is the file's, with the observations the tuned config adds.
        expected = auvtrack.load_scenario(self.scenario_path).to_toml()
        self.assertIn('guidance = "off"', expected)
        self.assertIn("arena_edge = false", expected)
        expected = expected.replace('guidance = "off"', 'guidance = "reversing-avoiding"')
        expected = expected.replace("arena_edge = false", "arena_edge = true")
        self.assertEqual(policy.scenario.to_toml(), expected)
        env = auvtrack.parallel_env(policy.scenario)
        seed = auvtrack.evaluation_episode_seed(self.eval_json["seed"], 0)
        obs, _ = env.reset(seed=seed)
        names = env.possible_agents
        step = 0
        while env.agents:
            yaw = policy(np.stack([obs[a] for a in names]))
            self.assertEqual(yaw.shape, (3,))
            self.assertEqual(yaw.dtype, np.float32)
            obs, _, _, _, infos = env.step({a: yaw[i : i + 1] for i, a in enumerate(names)})
            step += 1
            rows = self.trajectory[step]
            np.testing.assert_array_equal(
                env.positions(), np.array([rows[a][:2] for a in names]), err_msg=f"step {step}"
            )
        self.assertEqual(step, max(self.trajectory))
        mean = self.eval_json["per_auv_success"]["mean"]
        np.testing.assert_allclose(infos["auv0"]["episode"]["per_auv_success"], mean)

    def test_batches_and_dicts(self):
        policy = auvtrack.load_policy(self.run_dir)
        venv = auvtrack.VectorEnv(4, policy.scenario, seed=3)
        obs = venv.reset()
        batch = policy(obs)
        self.assertEqual(batch.shape, (4, 3))
        self.assertEqual(batch.dtype, np.float32)
        for k in range(4):
            # A batch of 4 and a batch of 1 take different GEMM paths: equal up to rounding.
            np.testing.assert_allclose(batch[k], policy(obs[k]), rtol=1e-5, atol=1e-6)
        low, high = venv.action_space.low[0], venv.action_space.high[0]
        self.assertTrue(np.all((batch >= low) & (batch <= high)))
        venv.step(batch)
        env = auvtrack.parallel_env(policy.scenario)
        o, _ = env.reset(seed=0)
        actions = policy(o)
        self.assertEqual(set(actions), set(env.agents))
        env.step(actions)
        self.assertEqual(policy(np.zeros((0, 3, policy.observation_size))).shape, (0, 3))
        with self.assertRaises(ValueError):
            policy(np.zeros((3, policy.observation_size + 1)))
        with self.assertRaises(ValueError):
            policy(np.zeros(policy.observation_size))

    def test_non_finite_observations_are_refused_by_index(self):
        policy = auvtrack.load_policy(self.run_dir)
        size = policy.observation_size
        single = np.zeros((3, size), dtype=np.float32)
        single[1, 4] = np.nan
        with self.assertRaises(ValueError) as ctx:
            policy(single)
        self.assertIn(
            "observation [1, 4] (agent 1, element 4) is not finite (nan)", str(ctx.exception)
        )
        batch = np.zeros((5, 3, size), dtype=np.float32)
        batch[2, 0, 7] = np.inf
        with self.assertRaises(ValueError) as ctx:
            policy(batch)
        self.assertIn("observation [2, 0, 7] (batch 2, agent 0, element 7) is not finite (inf)",
                      str(ctx.exception))
        observations = {f"auv{i}": np.zeros(size, dtype=np.float32) for i in range(3)}
        observations["auv2"][0] = np.nan
        with self.assertRaises(ValueError) as ctx:
            policy(observations)
        self.assertIn("observation [2, 0]", str(ctx.exception))

    def test_bad_run_dir(self):
        with tempfile.TemporaryDirectory() as tmp:
            for path in (Path(tmp) / "missing", Path(tmp)):
                with self.subTest(path=path), self.assertRaises((ValueError, RuntimeError)) as ctx:
                    auvtrack.load_policy(path)
                self.assertIn(str(path), str(ctx.exception))


COMMANDED = {"auv__surge": "commanded", "auv__surge_min_mps": 0.02, "auv__surge_max_mps": 0.3}


class CommandedSurgeTest(unittest.TestCase):
    """auv.surge = "commanded": every env takes [yaw rate, surge speed] per agent."""

    def test_envs_take_two_numbers_per_agent(self):
        env = auvtrack.parallel_env("paper", **SHORT, **COMMANDED)
        space = env.action_space("auv0")
        self.assertEqual(space.shape, (2,))
        np.testing.assert_allclose(space.low, [-math.pi / 3, 0.02], rtol=1e-6)
        np.testing.assert_allclose(space.high, [math.pi / 3, 0.3], rtol=1e-6)
        env.reset(seed=2)
        env.step({a: np.array([0.0, 0.3]) for a in env.agents})
        with self.assertRaises(ValueError) as ctx:
            env.step({a: np.array([0.0]) for a in env.agents})
        self.assertIn("surge speed", str(ctx.exception))
        with self.assertRaises(ValueError):
            env.step({a: np.array([0.0, np.nan]) for a in env.agents})
        # The built-in controllers ask for speed_mps.
        policy = auvtrack.builtin_policy("lgvf", env.scenario)
        actions = env.builtin_actions(policy)
        self.assertEqual(actions["auv0"].shape, (2,))
        self.assertEqual(actions["auv0"][1], 0.1)
        env.step(actions)

        joint = auvtrack.JointActionEnv("paper", **SHORT, **COMMANDED)
        self.assertEqual(joint.action_space.shape, (6,))
        joint.reset(seed=1)
        joint.step(np.array([0.0, 0.2] * 3))
        with self.assertRaises(ValueError):
            joint.step(np.zeros(3))

        venv = auvtrack.VectorEnv(2, "paper", seed=0, time__max_decisions=5, **COMMANDED)
        self.assertEqual(venv.action_space.shape, (2,))
        venv.reset()
        venv.step(np.tile(np.array([0.1, 0.25], dtype=np.float32), (2, 3, 1)))
        with self.assertRaises(ValueError) as ctx:
            venv.step(np.zeros((2, 3), dtype=np.float32))
        self.assertIn("(2, 3, 2)", str(ctx.exception))

    def test_commanding_the_held_speed_is_the_held_episode(self):
        held = auvtrack.parallel_env("paper", **SHORT)
        commanded = auvtrack.parallel_env("paper", **SHORT, **COMMANDED)
        a, _ = held.reset(seed=5)
        b, _ = commanded.reset(seed=5)
        for step in range(20):
            yaw = 0.3 * math.sin(0.1 * step)
            a, ra, *_ = held.step({x: np.array([yaw]) for x in held.agents})
            b, rb, *_ = commanded.step({x: np.array([yaw, 0.1]) for x in commanded.agents})
            for x in held.agents:
                np.testing.assert_array_equal(a[x], b[x])
                self.assertEqual(ra[x], rb[x])

    @unittest.skipUnless(auvtrack.has_torch, "auvtrack was built without torch")
    @unittest.skipUnless(AUVTRACK_BIN, "AUVTRACK_BIN (the auvtrack executable) is not set")
    def test_a_trained_policy_commands_surge(self):
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp)
            (root / "tiny.toml").write_text(
                TINY_SCENARIO.replace(
                    "[auv]\n", '[auv]\nsurge = "commanded"\nsurge_min_mps = 0.02\n'
                    "surge_max_mps = 0.3\n"
                )
            )
            (root / "train.toml").write_text(TINY_TRAIN)
            run_cli(
                "train", "--algo", "masac", "--scenario", root / "tiny.toml", "--config",
                root / "train.toml", "--seed", 1, "--out", root / "run", "--plain-progress",
            )
            policy = auvtrack.load_policy(root / "run")
            self.assertEqual(policy.action_size, 2)
            venv = auvtrack.VectorEnv(2, policy.scenario, seed=3)
            batch = policy(venv.reset())
            self.assertEqual(batch.shape, (2, 3, 2))
            self.assertTrue(np.all((batch[..., 1] >= 0.02) & (batch[..., 1] <= 0.3)))
            venv.step(batch)
            env = auvtrack.parallel_env(policy.scenario)
            obs, _ = env.reset(seed=0)
            actions = policy(obs)
            self.assertEqual(actions["auv0"].shape, (2,))
            env.step(actions)


@unittest.skipIf(auvtrack.has_torch, "auvtrack was built with torch")
class NoTorchTest(unittest.TestCase):
    def test_load_policy_raises(self):
        with self.assertRaises(RuntimeError) as ctx:
            auvtrack.load_policy("anything")
        self.assertIn("torch", str(ctx.exception))


class SpacesTest(unittest.TestCase):
    def test_box(self):
        box = auvtrack.Box(-1.0, 2.0, shape=(3,), dtype=np.float32)
        box.seed(3)
        a = box.sample()
        box.seed(3)
        np.testing.assert_array_equal(a, box.sample())
        self.assertTrue(box.contains(a))
        self.assertIn(a, box)
        self.assertFalse(box.contains(np.array([0.0, 0.0, 3.0], dtype=np.float32)))
        self.assertFalse(box.contains(np.zeros(2, dtype=np.float32)))
        self.assertFalse(box.contains(np.array([0.0, np.nan, 0.0], dtype=np.float32)))
        unbounded = auvtrack.Box(-np.inf, np.inf, shape=(4,), dtype=np.float32)
        self.assertTrue(np.all(np.isfinite(unbounded.sample())))


if __name__ == "__main__":
    unittest.main()
