"""GNP-RL on Gymnasium's environments from Python: the native environments against Gymnasium's
own, gnprl.evolve, a GymProgram in a plain Gymnasium loop (against the native test, faults
included), the ObservationFaults wrapper, and bad input (an environment stepped in Python:
test_gym_outside.py)."""

from __future__ import annotations

import json
import math
import re

import gymnasium as gym
import numpy as np
import pytest

import gnprl
from gnprl import _gnprl
from gnprl.wrappers import ObservationFaults, simulation_one, simulation_two

IDS = sorted(gnprl.GYM_ENVIRONMENTS)


def random_actions(space: gym.Space, n: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    if isinstance(space, gym.spaces.Discrete):
        return [int(a) for a in rng.integers(0, space.n, n)]
    low, high = space.low.astype(np.float64), space.high.astype(np.float64)
    return [list(low + (high - low) * rng.random(low.shape)) for _ in range(n)]


@pytest.mark.parametrize("env_id", IDS)
def test_native_environments_equal_gymnasium_s_over_many_seeds_and_random_actions(env_id):
    env = gym.make(env_id)
    steps_compared = 0
    for seed in list(range(40)) + [2**31 - 1, 2**32 + 5, 2**63 + 11]:
        actions = random_actions(env.action_space, env.spec.max_episode_steps, seed)
        first, native = _gnprl.gym_rollout(env_id, seed, actions)
        obs, _ = env.reset(seed=seed)
        assert np.array_equal(np.asarray(first, dtype=np.float32), obs), (env_id, seed)
        for t, (n_obs, n_reward, n_term, n_trunc) in enumerate(native):
            action = actions[t]
            if not isinstance(env.action_space, gym.spaces.Discrete):
                action = np.asarray(action, dtype=np.float32)
            obs, reward, terminated, truncated, _ = env.step(action)
            assert np.array_equal(np.asarray(n_obs, dtype=np.float32), obs), (env_id, seed, t)
            assert n_reward == float(reward), (env_id, seed, t)
            assert (n_term, n_trunc) == (terminated, truncated), (env_id, seed, t)
            steps_compared += 1
        assert native[-1][2] or native[-1][3], "the episode ran to its end"
    assert steps_compared >= 43


def test_the_registry_s_solved_returns_are_gymnasium_s():
    # gnprl_envs::SPECS: each native id's solved return as gymnasium.spec(id) registers it (its
    # episode limit is the native environment's truncation, which the test above compares with
    # Gymnasium's step by step).
    assert sorted(gnprl.GYM_ENVIRONMENTS) == sorted(
        i for i in gym.registry if i in gnprl.GYM_ENVIRONMENTS)
    for env_id, solved in gnprl.GYM_ENVIRONMENTS.items():
        assert solved == gym.spec(env_id).reward_threshold, env_id


@pytest.fixture(scope="module")
def cartpole(tmp_path_factory):
    """A small CartPole-v1 run: its directory and program."""
    out = tmp_path_factory.mktemp("cartpole")
    seen = []
    program = gnprl.evolve(
        "CartPole-v1",
        subnodes=2,
        population=60,
        generations=8,
        episodes=1,
        seed=3,
        stop_at=None,
        progress=seen.append,
        checkpoint_dir=out,
    )
    assert [p["generation"] for p in seen] == list(range(8))
    # No target, but the champion is still chosen on the validation episodes (the default for
    # Gymnasium tasks), so every generation reports its best's validation mean.
    assert all(isinstance(p["validation"], float) for p in seen)
    return out, program


def play_in_gymnasium(run_dir, seed, schedule="none", mode="zero", learning=True, test_mode=None):
    """The run's program in a plain Gymnasium loop over Gymnasium's own environment."""
    program = gnprl.load(run_dir)
    program.learning = learning
    if test_mode is not None:
        program.mode = test_mode
    env = gym.make(program.env)
    if schedule != "none":
        env = ObservationFaults(env, schedule, mode=mode)
    obs, _ = env.reset(seed=seed)
    program.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(program.act(obs))
        program.reward(reward, terminated, truncated)
        total += reward
        done = terminated or truncated
    return total


def test_a_program_in_a_gymnasium_loop_plays_the_native_test_s_episodes(cartpole):
    out, _ = cartpole
    seeds = [1_000_000 + i for i in range(8)]
    for schedule, mode, learning in [
        ("none", "zero", True),
        ("none", "zero", False),
        ("3:2,6:3", "zero", True),
        ("4:0+2", "freeze", True),
        # One noise model: the wrapper draws the native task's stream.
        ("0:1,5:2", "noise", True),
        ("2:0+1+3", "noise", False),
    ]:
        native = _gnprl.gym_play(str(out / "best.json"), seeds, schedule, mode, learning)
        python = [play_in_gymnasium(out, s, schedule, mode, learning) for s in seeds]
        assert python == native, (schedule, mode, learning)
    # The test modes by name: a loaded program in each plays the native test's episodes.
    for test_mode, learning, greedy in [
        ("adapting", True, False),
        ("adapting-greedy", True, True),
        ("frozen-greedy", False, True),
        ("frozen", False, False),
    ]:
        native = _gnprl.gym_play(str(out / "best.json"), seeds, "none", "zero", learning, greedy)
        python = [play_in_gymnasium(out, s, test_mode=test_mode) for s in seeds]
        assert python == native, test_mode
        assert gnprl.load(out, mode=test_mode).mode == test_mode
    with pytest.raises(ValueError, match="mode.*greedy"):
        gnprl.load(out, mode="greedy")


def test_evolve_is_reproducible_and_writes_the_command_line_s_files(cartpole, tmp_path):
    out, program = cartpole
    for name in ("config.toml", "generations.csv", "best.json", "summary.json", "checkpoint.json"):
        assert (out / name).is_file(), name
    again = gnprl.evolve(
        "CartPole-v1", 2, population=60, generations=8, episodes=1, seed=3, stop_at=None
    )
    assert again.to_json() == program.to_json()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["env"] == "CartPole-v1" and summary["generations"] == 8
    # 60 individuals × 1 episode and the 5 fittest re-scored on 10 more, 8 generations.
    assert summary["episodes"] == 8 * (60 + 5 * 10)
    assert repr(program).startswith("GymProgram(env='CartPole-v1', 8 judgment")
    program.save(tmp_path / "saved")
    loaded = gnprl.load(tmp_path / "saved" / "best.json")
    assert isinstance(loaded, gnprl.GymProgram)
    assert loaded.to_json() == program.to_json()
    assert loaded.feature_names[2] == "pole angle"


def test_a_wall_clock_budget_ends_a_run_as_finished_natively_and_in_python(tmp_path):
    # 1 ms: the first generation already ends after it, natively and on the Python path.
    for name, env in (("native", "CartPole-v1"), ("python", lambda: gym.make("CartPole-v1"))):
        out = tmp_path / name
        gnprl.evolve(env, 2, population=20, generations=30, episodes=1, stop_at=None,
                     checkpoint_dir=out, seconds=0.001)
        rows = (out / "generations.csv").read_text().splitlines()
        assert len(rows) == 2, (name, rows)
        assert (out / "best.json").is_file(), name
    for bad in (0, -1.0, math.inf, "soon", True):
        with pytest.raises(ValueError, match="seconds"):
            gnprl.evolve("CartPole-v1", 2, generations=1, seconds=bad)


class _TwoFeatures(gym.Env):
    """An environment of the user's own: two unnamed features, episodes of one step."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float64)
    action_space = gym.spaces.Discrete(2)

    def __init__(self, bad_step=None):
        self.bad_step, self.t = bad_step, 0

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(2), {}

    def step(self, action):
        self.t += 1
        obs = np.zeros(2)
        if self.bad_step is not None and self.t >= self.bad_step:
            obs[0] = np.nan
        return obs, 1.0, self.t >= 3, False, {}


def test_a_bad_observation_is_named_once():
    # One prefix, and an unnamed feature named once: not "observation: observation:
    # observation[0] (observation[0])".
    program = gnprl.evolve(lambda: _TwoFeatures(), 2, population=10, generations=1, episodes=1, stop_at=None)
    program.reset(0)
    with pytest.raises(ValueError) as e:
        program.act(np.array([np.nan, 0.0]))
    assert str(e.value) == "observation: observation[0] is NaN at step 0"
    with pytest.raises(ValueError) as e:
        program.act(np.array([0.0]))
    assert str(e.value).startswith("observation: 1 values, but ") and "observation: observation" not in str(e.value)
    # The same on the Python-stepped evolution, which names the environment too.
    with pytest.raises(ValueError) as e:
        gnprl.evolve(lambda: _TwoFeatures(bad_step=1), 2, population=10, generations=1, episodes=1, stop_at=None)
    message = str(e.value)
    assert re.fullmatch(
        r"env _TwoFeatures: observation\[0\] is NaN, after 1 step of the episode with seed \d+ \(slot 0\)", message
    ), message


class _CountsFromOne(_TwoFeatures):
    """Raises in its own 3rd step, saying so the way environments count: from 1."""

    def step(self, action):
        if self.t + 1 == 3:
            raise OSError("sensor lost at step 3")
        self.t += 1
        return np.zeros(2), 1.0, False, False, {}


def test_a_failing_step_is_one_event_with_one_step_number():
    # Not "step 2 of the episode ... raised OSError: sensor lost at step 3": the count of steps
    # taken, which no environment's own numbering contradicts.
    with pytest.raises(RuntimeError) as e:
        gnprl.evolve(lambda: _CountsFromOne(), 2, population=10, generations=1, episodes=1, stop_at=None)
    message = str(e.value)
    assert re.search(r"step\([01]\) raised after 2 steps of the episode with seed", message), message
    assert "OSError: sensor lost at step 3" in message and "step 2 of" not in message, message


def test_a_box_action_is_a_float32_array_of_the_grid_s_values(tmp_path):
    program = gnprl.evolve(
        "Pendulum-v1", 1, population=20, generations=2, episodes=1, seed=1, checkpoint_dir=tmp_path
    )
    env = gym.make("Pendulum-v1")
    obs, _ = env.reset(seed=5)
    program.reset(5)
    action = program.act(obs)
    assert isinstance(action, np.ndarray) and action.dtype == np.float32 and action.shape == (1,)
    grid = np.linspace(-2.0, 2.0, 21)
    assert np.isclose(grid, float(action[0])).any(), action
    assert env.action_space.contains(action)


def test_the_wrapper_fails_features_as_the_schedule_says():
    env = ObservationFaults(gym.make("CartPole-v1"), "2:1,4:0+3", mode="zero")
    obs, _ = env.reset(seed=1)
    raw = gym.make("CartPole-v1")
    raw_obs, _ = raw.reset(seed=1)
    assert np.array_equal(obs, raw_obs)
    for step in range(1, 7):
        obs, *_ = env.step(1)
        raw_obs, *_ = raw.step(1)
        failed = env.failed_at(step)
        for k in range(4):
            assert obs[k] == (0.0 if k in failed else raw_obs[k]), (step, k)
    assert env.failed_at(6) == {0, 1, 3}

    frozen = ObservationFaults(gym.make("CartPole-v1"), "3:2", mode="freeze")
    obs, _ = frozen.reset(seed=2)
    history = [obs]
    for _ in range(6):
        obs, *_ = frozen.step(0)
        history.append(obs)
    assert all(h[2] == history[2][2] for h in history[3:])
    assert history[3][0] != history[2][0]

    noisy = ObservationFaults(gym.make("CartPole-v1"), "0:1", mode="noise")
    lo, hi = noisy.ranges[1]
    values = []
    obs, _ = noisy.reset(seed=3)
    for _ in range(5):
        values.append(obs[1])
        obs, *_ = noisy.step(0)
    assert len(set(values)) == 5 and all(lo <= v <= hi for v in values)

    assert simulation_one([2, 0, 3], 500) == "125:2,250:0,375:3"
    assert simulation_two([2, 0, 3], 2, 500) == "250:2+0"
    assert simulation_two([2, 0, 3], 0, 500) == "none"


def test_bad_input_is_a_clear_error_naming_it(cartpole):
    with pytest.raises(ValueError, match="env: 'NoSuch-v0' is neither a native environment"):
        gnprl.evolve("NoSuch-v0")
    with pytest.raises(ValueError, match="subnodes"):
        gnprl.evolve("CartPole-v1", subnodes="many", generations=1, population=10)
    with pytest.raises(ValueError, match="population: 0"):
        gnprl.evolve("CartPole-v1", population=0)
    with pytest.raises(ValueError, match="stop_at"):
        gnprl.evolve("CartPole-v1", stop_at="soon")
    with pytest.raises(ValueError, match=r"config: .*epsilon"):
        gnprl.evolve("CartPole-v1", population=10, generations=1, config={"gnp": {"learning": {"epsilon": 2.0}}})
    with pytest.raises(ValueError, match=r"config: .*tresholds"):
        gnprl.evolve("CartPole-v1", population=10, generations=1, config={"task": {"tresholds": 3}})
    with pytest.raises(ValueError, match=r'schedule: .*"100:7"'):
        ObservationFaults(gym.make("CartPole-v1"), "100:7")
    with pytest.raises(ValueError, match="mode: 'melt'"):
        ObservationFaults(gym.make("CartPole-v1"), "1:0", mode="melt")
    with pytest.raises(ValueError, match="not a one-dimensional Box"):
        ObservationFaults(gym.make("Blackjack-v1"), "1:0")
    _, program = cartpole
    with pytest.raises(ValueError, match="observation: 3 values, but CartPole-v1 has 4 features"):
        program.act([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"observation\[1\] \(cart velocity\) is NaN"):
        program.act([0.0, math.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="reward"):
        program.reward(math.inf)

    def stop(p):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        gnprl.evolve("CartPole-v1", population=10, generations=5, progress=stop)


# ----- environments that run in Python -----


class Picker(gym.Env):
    """Spaces with offsets: a Discrete(5, start=3) observation, a MultiDiscrete([3, 2],
    start=[1, -1]) action; the reward is 1 when the action's first value matches the state."""

    metadata: dict = {}

    def __init__(self):
        self.observation_space = gym.spaces.Discrete(5, start=3)
        self.action_space = gym.spaces.MultiDiscrete([3, 2], start=[1, -1])

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.state, self.t = int(self.np_random.integers(3, 8)), 0
        return self.state, {}

    def step(self, action):
        assert self.action_space.contains(action), action
        self.t += 1
        reward = float(int(action[0]) == 1 + self.state % 3)
        self.state = int(self.np_random.integers(3, 8))
        return self.state, reward, False, self.t >= 20, {}


def test_a_program_speaks_its_environment_s_spaces(tmp_path):
    program = gnprl.evolve(Picker, 2, population=20, generations=2, episodes=1, seed=1,
                           stop_at=None, checkpoint_dir=tmp_path / "run")
    env = Picker()
    obs, _ = env.reset(seed=4)
    program.reset(4)
    for _ in range(5):
        action = program.act(obs)
        assert action.dtype == np.int64 and env.action_space.contains(action), action
        obs, reward, terminated, truncated, _ = env.step(action)
        program.reward(reward, terminated, truncated)
    bare = gnprl.load(tmp_path / "run")
    raw = bare.act(3)
    assert raw.dtype == np.int64 and raw.shape == (2,) and 0 <= raw[0] < 3 and 0 <= raw[1] < 2
    bound = gnprl.load(tmp_path / "run", env=Picker())
    assert Picker().action_space.contains(bound.act(3))


def test_dynamics_changes_the_physics_the_classic_environments_derive():
    from gnprl.wrappers import Dynamics

    longer = Dynamics(gym.make("CartPole-v1"), pole_length=2.0)
    base = longer.unwrapped
    assert (base.length, base.polemass_length, base.total_mass) == (1.0, 0.1, 1.1)
    assert longer.scales == {"length": 2.0} and longer.original == {"length": 0.5}

    def pushing_right(env):
        env.reset(seed=3)
        steps = 0
        while True:
            _, _, terminated, truncated, _ = env.step(1)
            steps += 1
            if terminated or truncated:
                return steps

    # A longer pole falls more slowly: pushed one way, it lasts longer.
    assert pushing_right(longer) > pushing_right(gym.make("CartPole-v1"))
    weak = Dynamics(gym.make("MountainCar-v0"), force=0.8)
    assert weak.unwrapped.force == pytest.approx(0.0008)
    heavy = Dynamics(gym.make("Pendulum-v1"), mass=1.5, attributes={"max_speed": 0.5})
    assert (heavy.unwrapped.m, heavy.unwrapped.max_speed) == (1.5, 4.0)
    acrobot = Dynamics(gym.make("Acrobot-v1"), link_length_1=1.5)
    assert acrobot.unwrapped.LINK_LENGTH_1 == 1.5 and gym.make("Acrobot-v1").unwrapped.LINK_LENGTH_1 == 1.0
    with pytest.raises(ValueError, match="pole_lenght: not a parameter of CartPoleEnv .*pole_length"):
        Dynamics(gym.make("CartPole-v1"), pole_lenght=2.0)
    with pytest.raises(ValueError, match="length: factor -1 is not a finite number > 0"):
        Dynamics(gym.make("CartPole-v1"), pole_length=-1)
    with pytest.raises(ValueError, match="CartPoleEnv has no numeric attribute 'friction'"):
        Dynamics(gym.make("CartPole-v1"), attributes={"friction": 2.0})


class _Declares(_TwoFeatures):
    """An environment of the user's own whose spaces are whatever the test declares."""

    def __init__(self, observation_space=None, action_space=None):
        super().__init__()
        if observation_space is not None:
            self.observation_space = observation_space
        if action_space is not None:
            self.action_space = action_space

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample() * 0, {}

    def step(self, action):
        assert self.action_space.contains(action), action
        self.t += 1
        return self.observation_space.sample() * 0, 1.0, self.t >= 3, False, {}


def test_a_huge_discrete_space_trains_in_bounded_memory_or_is_refused_by_name(tmp_path):
    # Discrete(10**9): an action is a number, not a table (this once aborted the interpreter
    # allocating 24 GB); the run's files stay small.
    program = gnprl.evolve(
        lambda: _Declares(action_space=gym.spaces.Discrete(10**9)), 2, population=10, generations=1,
        episodes=1, stop_at=None, checkpoint_dir=tmp_path / "big",
    )
    program.reset(0)
    assert 0 <= program.act(np.zeros(2)) < 10**9
    assert max(f.stat().st_size for f in (tmp_path / "big").iterdir()) < 100_000
    # Past the limit, a ValueError naming the space, its size and the limit, before anything
    # is made from it.
    for space, role, text in [
        (gym.spaces.Discrete(2**63 - 1), "action", "Discrete(9223372036854775807) has 9223372036854775807 values"),
        (gym.spaces.MultiDiscrete([2] * 2000), "action", "MultiDiscrete of 2000 entries has 2000 dimensions"),
        (gym.spaces.Box(0.0, 1.0, (3000,)), "action", "Box of 3000 values has 3000 dimensions"),
    ]:
        with pytest.raises(ValueError) as e:
            gnprl.evolve(lambda: _Declares(action_space=space), 2, population=10, generations=1, stop_at=None)
        assert f"the {role} space {text}; gnprl takes at most" in str(e.value), str(e.value)
    with pytest.raises(ValueError) as e:
        gnprl.evolve(lambda: _Declares(observation_space=gym.spaces.Discrete(2**40)), 2, generations=1)
    assert "the observation space Discrete(1099511627776) has 1099511627776 values; gnprl takes at most 2147483647" in str(e.value)


#: A detector quick enough to fire within Pendulum-v1's 200-step episodes.
_QUICK_DETECTOR = {"adaptive": {"warmup": 20, "fast_window": 5, "slow_window": 40, "recover_hold": 10}}


def test_an_adaptive_program_acts_from_python_as_it_plays_natively(tmp_path):
    # MountainCar-v0 pays -1 a step and Pendulum-v1 a varying cost: rewards below 0, which the
    # detector watches as it watches positive ones. A loaded adaptive program steps in a plain
    # Gymnasium loop exactly as gnprl gym test plays it, faults or none.
    seeds = [1_000_000 + i for i in range(4)]
    for env, config in [("MountainCar-v0", None), ("Pendulum-v1", {"gnp": _QUICK_DETECTOR})]:
        out = tmp_path / env
        gnprl.evolve(env, "adaptive", population=20, generations=2, episodes=1, seed=1, stop_at=None,
                     checkpoint_dir=out, config=config)
        assert 'subnodes = "adaptive"' in (out / "config.toml").read_text()
        for schedule in ["none", "40:0+1"]:
            native = _gnprl.gym_play(str(out / "best.json"), seeds, schedule, "zero", True)
            python = [play_in_gymnasium(out, s, schedule) for s in seeds]
            assert python == native, (env, schedule)
