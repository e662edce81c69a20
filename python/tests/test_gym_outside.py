"""gnprl.evolve on an environment stepped in Python (a user's own, or a native one made by a
function): Rust's trainer over Python's copies gives the native run's program and files, the
same selection and validation; an environment that fails or misbehaves is named, and the run
goes on from its checkpoint."""

from __future__ import annotations

import json
import math
import re

import gymnasium as gym
import numpy as np
import pytest

import gnprl
from gnprl import _gnprl
from test_gym import _QUICK_DETECTOR, _TwoFeatures, play_in_gymnasium


class Reach(gym.Env):
    """A user's own environment: a point on a line pushed by a Box action towards 0; its
    position is unbounded (the task measures its range), an episode lasts at most 50 steps.
    ``fail_at``: step() raises at that step (in episodes whose seed is at least ``fail_from``:
    not in the random rollouts that measure the position's range, seeds 0..99); ``nan_at``: the
    observation is NaN from then."""

    metadata: dict = {}

    def __init__(self, fail_at=None, nan_at=None, fail_from=0):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (2,), np.float64)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.fail_at, self.nan_at, self.fail_from = fail_at, nan_at, fail_from
        self.seed = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.seed = seed if seed is not None else self.seed
        self.x = float(self.np_random.uniform(-3, 3))
        self.t = 0
        return self._obs(), {}

    def _obs(self):
        value = math.nan if self.nan_at is not None and self.t >= self.nan_at else self.x
        return np.array([value, 1.0], dtype=np.float64)

    def step(self, action):
        if self.fail_at is not None and self.t == self.fail_at and self.seed >= self.fail_from:
            raise OSError("the robot's cable came loose")
        self.x += float(action[0])
        self.t += 1
        reward = -abs(self.x)
        return self._obs(), reward, abs(self.x) < 0.05, self.t >= 50, {}


def test_evolve_on_an_environment_in_python_is_the_native_run_for_a_native_environment():
    kwargs = dict(population=24, generations=3, episodes=2, seed=5, stop_at=None)
    # One trainer (Rust's) for both: the Python-stepped run re-scores the elite, validates each
    # generation's best and keeps the validated champion exactly as the native run does.
    native = gnprl.evolve("CartPole-v1", 2, **kwargs)
    python = gnprl.evolve(lambda: gym.make("CartPole-v1"), 2, slots=5, **kwargs)
    assert python.to_json() == native.to_json()
    assert "external = true" in python.config
    # A gymnasium.vector.AsyncVectorEnv, one process per copy: the same program.
    parallel = gnprl.evolve(lambda: gym.make("CartPole-v1"), 2, slots=3, vectorization="async", **kwargs)
    assert parallel.to_json() == native.to_json()


def test_evolve_on_a_user_s_own_environment(tmp_path):
    seen = []
    program = gnprl.evolve(
        Reach, 2, population=30, generations=4, episodes=1, seed=2, stop_at=None,
        progress=seen.append, checkpoint_dir=tmp_path / "run",
    )
    assert [p["generation"] for p in seen] == [0, 1, 2, 3]
    layout = json.loads((tmp_path / "run" / "layout.json").read_text())
    x = layout["features"][0]
    assert x["source"] == "rollouts" and x["low"] < -1 and x["high"] > 1, x
    assert layout["actions"]["grid"]["grid"][0][0] == -1.0
    trained = program.to_json()
    env = Reach()
    obs, _ = env.reset(seed=9)
    program.reset(9)
    action = program.act(obs)
    assert action.shape == (1,) and action.dtype == np.float32 and env.action_space.contains(action)
    # Playing learns (Sarsa, from the rewards it is given): the program moved on.
    for _ in range(5):
        obs, reward, terminated, truncated, _ = env.step(action)
        program.reward(reward, terminated, truncated)
        action = program.act(obs)
    assert program.to_json() != trained
    again = gnprl.evolve(Reach, 2, population=30, generations=4, episodes=1, seed=2, stop_at=None)
    assert again.to_json() == trained
    loaded = gnprl.load(tmp_path / "run")
    assert loaded.to_json() == trained

    # Stopped after 2 generations and resumed, the run is the one that was never stopped.
    part = tmp_path / "part"
    gnprl.evolve(Reach, 2, population=30, generations=2, episodes=1, seed=2, stop_at=None,
                 checkpoint_dir=part, config={"run": {"checkpoint_every": 1}})
    config = (part / "config.toml").read_text().replace("generations = 2", "generations = 4")
    (part / "config.toml").write_text(config)
    checkpoint = json.loads((part / "checkpoint.json").read_text())
    checkpoint["config"] = config
    (part / "checkpoint.json").write_text(json.dumps(checkpoint))
    resumed = gnprl.evolve(Reach, 2, population=30, generations=4, episodes=1, seed=2, stop_at=None,
                           checkpoint_dir=part, resume=True, config={"run": {"checkpoint_every": 1}})
    straight = gnprl.evolve(Reach, 2, population=30, generations=4, episodes=1, seed=2, stop_at=None,
                            config={"run": {"checkpoint_every": 1}})
    assert resumed.to_json() == straight.to_json()


def _stopped_after_two_generations(make_env, run):
    """A four-generation run of ``make_env`` in ``run`` stopped (KeyboardInterrupt from its
    progress callback) after its second generation, a checkpoint each generation; the run's
    arguments, for resuming it."""
    args = dict(population=10, generations=4, episodes=1, seed=1, stop_at=None, checkpoint_dir=run,
                config={"run": {"checkpoint_every": 1}})

    def stop_after_two(p):
        if p["generation"] == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        gnprl.evolve(make_env, 2, progress=stop_after_two, **args)
    return args


def test_an_environment_that_fails_is_an_error_naming_it_and_the_checkpoint_stays(tmp_path):
    run = tmp_path / "run"
    args = _stopped_after_two_generations(Reach, run)
    assert json.loads((run / "checkpoint.json").read_text())["generation"] == 2
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    with pytest.raises(RuntimeError, match=r"env Reach: step\(array\(\[-?[0-9.]+\], dtype=float32\)\) raised after 3 steps of the episode with seed \d+ \(slot \d+\): OSError: the robot's cable came loose"):
        gnprl.evolve(lambda: Reach(fail_at=3), 2, resume=True, **args)
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before
    with pytest.raises(ValueError, match="already holds a run"):
        gnprl.evolve(Reach, 2, **args)
    # The one rule of every trainer (Rust's): another configuration is refused, resume or not,
    # and the run's files stay as they were.
    with pytest.raises(ValueError, match="another configuration"):
        gnprl.evolve(Reach, 2, resume=True, **{**args, "seed": 2})
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before
    with pytest.raises(ValueError, match=r"env Reach: observation\[0\] is NaN, after 2 steps of the episode with seed \d+"):
        gnprl.evolve(lambda: Reach(nan_at=2), 2, population=10, generations=1, episodes=1, seed=1, stop_at=None)
    with pytest.raises(ValueError, match=r"env: Blackjack-v1: the observation space Tuple"):
        gnprl.evolve("Blackjack-v1", population=10, generations=1)
    with pytest.raises(TypeError, match="function returning an environment"):
        gnprl.evolve(Reach(), population=10, generations=1)
    with pytest.raises(ValueError, match="vectorization: 'threads'"):
        gnprl.evolve(Reach, population=10, generations=1, vectorization="threads")
    with pytest.raises(RuntimeError, match=r"env Reach: a step in a worker process raised .*cable came loose .*slot \d+ after 3 steps"):
        gnprl.evolve(lambda: Reach(fail_at=3, fail_from=1000), 2, population=10, generations=1, episodes=1,
                     seed=1, stop_at=None, slots=2, vectorization="async")


def test_validation_and_reward_scale_in_python_are_the_native_ones(tmp_path):
    # Episodes cut at 120 steps (below CartPole's 500), rewards scaled for Sarsa, a target never
    # reached: every generation is validated, on the native environment for the native id and
    # on Python's copies for the same environment made by a function; the same files.
    kwargs = dict(population=20, generations=3, episodes=1, seed=2, stop_at=1e9,
                  config={"gnp": {"episode": {"steps": 120}}, "task": {"reward_scale": 0.01}})
    native = gnprl.evolve("CartPole-v1", 2, checkpoint_dir=tmp_path / "native", **kwargs)
    python = gnprl.evolve(lambda: gym.make("CartPole-v1"), 2, checkpoint_dir=tmp_path / "python", **kwargs)
    assert python.to_json() == native.to_json()

    def validation(run):
        rows = (run / "generations.csv").read_text().splitlines()[1:]
        return [float(r.split(",")[5]) for r in rows]

    assert validation(tmp_path / "python") == validation(tmp_path / "native")
    for name in ["generations.csv", "best.json", "summary.json", "layout.json"]:
        assert (tmp_path / "python" / name).read_text() == (tmp_path / "native" / name).read_text(), name
    assert all(0 < v <= 120 for v in validation(tmp_path / "native"))
    # The scaled reward reaches the loaded program's Sarsa too: a plain loop is gnprl gym test.
    seeds = [1_000_000, 1_000_001, 1_000_002]
    loop = [play_in_gymnasium(tmp_path / "native", s) for s in seeds]
    assert loop == _gnprl.gym_play(str(tmp_path / "native" / "best.json"), seeds)


def test_an_adaptive_run_on_an_environment_in_python_is_the_native_run():
    kwargs = dict(population=16, generations=2, episodes=1, seed=3, stop_at=None)
    native = gnprl.evolve("Pendulum-v1", "adaptive",
                          config={"gnp": _QUICK_DETECTOR}, **kwargs)
    python = gnprl.evolve(lambda: gym.make("Pendulum-v1"), "adaptive", slots=3,
                          config={"gnp": _QUICK_DETECTOR}, **kwargs)
    assert python.to_json() == native.to_json()


class _Misbehaving(_TwoFeatures):
    """Goes wrong in the way ``mode`` says at its 2nd step (or at every reset); behaves with
    ``mode`` None."""

    def __init__(self, mode=None):
        super().__init__()
        self.mode = mode

    def reset(self, seed=None, options=None):
        if self.mode == "reset raises":
            raise OSError("no more episodes")
        return super().reset(seed=seed)

    def step(self, action):
        assert self.action_space.contains(action), f"{action} is not in {self.action_space}"
        obs, reward, terminated, truncated, info = super().step(action)
        if self.t == 2:
            if self.mode == "NaN reward":
                reward = math.nan
            elif self.mode == "no reward":
                reward = None
            elif self.mode == "infinite observation":
                obs[0] = math.inf
            elif self.mode == "wrong shape":
                obs = np.zeros(3)
        return obs, reward, terminated, truncated, info


class _Shifted(gym.ActionWrapper):
    """A user's wrapper that moves every action outside the space its environment takes."""

    def action(self, action):
        return action + 5


@pytest.mark.parametrize("mode, error, message", [
    ("NaN reward", ValueError, r"the reward is nan, after 2 steps of"),
    ("no reward", ValueError, r"the reward is None, not a number, after 2 steps of"),
    ("infinite observation", ValueError, r"observation\[0\] is inf, after 2 steps of"),
    ("wrong shape", ValueError, r"an observation of 3 values, for 2 features, after 2 steps of"),
    ("reset raises", RuntimeError, r"reset\(\) raised for"),
    ("wrapper", RuntimeError, r"step\([01]\) raised after 0 steps of"),
])
def test_a_misbehaving_environment_is_named_and_the_run_resumes_from_its_checkpoint(tmp_path, mode, error, message):
    run = tmp_path / "run"
    args = _stopped_after_two_generations(_Misbehaving, run)
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    bad = (lambda: _Shifted(_Misbehaving())) if mode == "wrapper" else (lambda: _Misbehaving(mode))
    with pytest.raises(error) as e:
        gnprl.evolve(bad, 2, resume=True, **args)
    # The environment, the value, the step and the episode's seed; the files as they were.
    text = str(e.value)
    assert text.startswith("env _Misbehaving: "), text
    assert re.search(message, text) and re.search(r"episode with seed \d+ \(slot \d+\)", text), text
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before
    # A later resume with an environment that behaves goes on from the last checkpoint.
    resumed = gnprl.evolve(_Misbehaving, 2, resume=True, **args)
    straight = gnprl.evolve(_Misbehaving, 2, **{**args, "checkpoint_dir": tmp_path / "straight"})
    assert resumed.to_json() == straight.to_json()
