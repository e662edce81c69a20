"""GNP-RL for an environment that runs in Python (any Gymnasium id that is not native, or a
user's own environment): Rust trains (the trainer of ``gnprl gym train``, with its selection,
checkpoints and stop) and steps the programs; :func:`evolve_external` hands it a pool of the
environment's copies, ``slots`` of them stepped side by side (:class:`_Copies`, or a
``gymnasium.vector.AsyncVectorEnv`` of them: :class:`_Vector`), which Rust resets and steps.
:func:`gnprl.evolve` calls it.

Invariant: whatever an environment does (raises, returns NaN, a reward that is not a number,
an observation of the wrong shape), the run ends with a ``ValueError`` naming the environment,
the episode's seed, the step and the copy, and every copy and worker process is closed.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import reprlib
import tempfile
import time
import tomllib
from typing import Any

import gymnasium as gym
import numpy as np

from . import _gnprl, _orphans


def observation_spec(space: Any, name: str):
    """The observation as the task judges it: ``("box", names, low, high, measured)`` (the
    measured flags filled later) or ``("discrete", n)``, and a function flattening an
    observation into a list of floats."""
    # Every size is checked before anything is made from the space (_gnprl.gym_check_space).
    if isinstance(space, gym.spaces.Box):
        _gnprl.gym_check_space(name, False, "box", int(np.prod(space.shape, dtype=np.uint64)))
        low = space.low.astype(np.float64).reshape(-1)
        high = space.high.astype(np.float64).reshape(-1)
        names = [f"observation[{i}]" for i in range(low.size)]
        return ["box", names, low, high], lambda obs: np.asarray(obs, dtype=np.float64).reshape(-1).tolist()
    if isinstance(space, gym.spaces.Discrete):
        _gnprl.gym_check_space(name, False, "discrete", int(space.n))
        start = int(space.start)
        return ["discrete", int(space.n)], lambda obs: [float(int(obs) - start)]
    raise ValueError(
        f"env: {name}: the observation space {type(space).__name__} ({space}) is not supported; "
        "gnprl judges a flat Box or a Discrete observation (flatten a Dict or Tuple with "
        "gymnasium.wrappers.FlattenObservation)"
    )


def action_spec(space: Any, name: str):
    """The action as processings set it, and a function from gnprl's action to the space's."""
    if isinstance(space, gym.spaces.Discrete):
        _gnprl.gym_check_space(name, True, "discrete", int(space.n))
        start = int(space.start)
        return ("discrete", int(space.n)), lambda a: int(a) + start
    if isinstance(space, gym.spaces.MultiDiscrete) and space.nvec.ndim == 1:
        nvec = space.nvec
        smallest, largest = (int(nvec.min()), int(nvec.max())) if nvec.size else (0, 0)
        _gnprl.gym_check_space(name, True, "multi_discrete", int(nvec.size), smallest, largest)
        start = np.asarray(space.start, dtype=np.int64)
        return ("multi_discrete", [int(n) for n in space.nvec]), lambda a: np.asarray(a, dtype=np.int64) + start
    if isinstance(space, gym.spaces.Box):
        _gnprl.gym_check_space(name, True, "box", int(np.prod(space.shape, dtype=np.uint64)))
        shape, dtype = space.shape, space.dtype
        low = space.low.astype(np.float64).reshape(-1)
        high = space.high.astype(np.float64).reshape(-1)
        return ("box", low.tolist(), high.tolist()), lambda a: np.asarray(a, dtype=dtype).reshape(shape)
    raise ValueError(
        f"env: {name}: the action space {type(space).__name__} ({space}) is not supported; "
        "gnprl sets a Discrete, a one-dimensional MultiDiscrete or a Box action"
    )


def _measure(make_env, low, high, rollouts: int, max_steps: int, name: str):
    """The smallest and largest value random-action episodes (reset seeds 0..rollouts-1) reach
    in each feature the space leaves unbounded: the native task's rule and measurement
    (``gnprl_gym::RangeMeter``), Python only stepping the environment."""
    measured = _gnprl.gym_unbounded(low.tolist(), high.tolist())
    if not any(measured):
        return low, high, measured
    env = make_env()
    env.action_space.seed(0)
    meter = _gnprl.GymRangeMeter(low.shape[0])

    def seen(obs):
        meter.see(np.asarray(obs, dtype=np.float64).reshape(-1).tolist())

    for episode in range(rollouts):
        obs, _ = env.reset(seed=episode)
        seen(obs)
        for t in range(max_steps):
            obs, _, terminated, truncated, _ = _step(env, env.action_space.sample(), name, 0, episode, t)
            seen(obs)
            if terminated or truncated:
                break
    env.close()
    low, high = low.copy(), high.copy()
    for k, (lo, hi) in enumerate(meter.ranges()):
        if measured[k]:
            low[k], high[k] = lo, hi
    return low, high, measured


def _step(env, action, name: str, slot: int, seed: int, t: int):
    try:
        return env.step(action)
    except Exception as e:  # the environment's own error, named
        # One number for the event: the steps the episode had taken when this one raised (an
        # environment that counts from 1 calls it step t + 1; "step t" beside it read as two).
        raise RuntimeError(
            f"env {name}: step({reprlib.repr(action)}) raised after {_steps(t)} of the episode with "
            f"seed {seed} (slot {slot}): {type(e).__name__}: {e}; the checkpoint is intact"
        ) from e


def _steps(n: int) -> str:
    return "1 step" if n == 1 else f"{n} steps"


def _bad_value(name: str, problem: str, seed: int, steps: int, slot: int) -> ValueError:
    """A value of the environment that no episode can go on from, named as the Rust side names
    one (gnprl_gym's Error::Misbehaved): the environment, the value, the episode's seed and the
    steps it had taken."""
    return ValueError(
        f"env {name}: {problem}, after {_steps(steps)} of the episode with seed {seed} (slot {slot})"
    )


def _reward_of(reward: Any, name: str, seed: int, steps: int, slot: int) -> float:
    """The reward of an episode's ``steps``-th step as a finite float, or the error naming it."""
    try:
        value = float(reward)
    except (TypeError, ValueError):
        raise _bad_value(name, f"the reward is {reprlib.repr(reward)}, not a number", seed, steps, slot) from None
    if not math.isfinite(value):
        raise _bad_value(name, f"the reward is {value}", seed, steps, slot)
    return value


def _observe(flatten, obs: Any, name: str, seed: int, steps: int, slot: int) -> list:
    """The observation as a list of floats, or the error naming it (one not of the space)."""
    try:
        return flatten(obs)
    except (TypeError, ValueError) as e:
        raise _bad_value(
            name, f"the observation {reprlib.repr(obs)} is not one of its space ({e})", seed, steps, slot
        ) from None


def _reset(env, seed: int, name: str, slot: int):
    try:
        return env.reset(seed=seed)
    except Exception as e:  # the environment's own error, named
        raise RuntimeError(
            f"env {name}: reset() raised for the episode with seed {seed} (slot {slot}): "
            f"{type(e).__name__}: {e}; the checkpoint is intact"
        ) from e


def evolve_external(
    make_env, *, subnodes, population, generations, episodes, seed, stop_at, progress,
    checkpoint_dir, resume, keys, slots, vectorization, seconds=None,
):
    """Evolves GNP-RL for the environments ``make_env`` makes: Rust runs the whole training
    (``gnprl gym train``'s trainer: its budget, validation, confirmation, champion, checkpoints
    and stop), and this module only steps the environment's copies when asked. Returns the
    champion's policy and the functions between the environment's observations and actions and
    the program's: ``(policy, flatten, unflatten)``."""
    # A budget of seconds counts from here, the making and measuring of the copies included, as
    # a native run's counts its environment's layout.
    started = time.perf_counter()
    first = make_env()
    with contextlib.ExitStack() as stack:
        # Every copy is closed and every worker ended however the run ends, a bad setting too.
        stack.callback(first.close)
        spec = getattr(first, "spec", None)
        name = spec.id if spec is not None and spec.id else type(first.unwrapped).__name__
        max_steps = int(spec.max_episode_steps) if spec is not None and spec.max_episode_steps else 1000
        solved = spec.reward_threshold if spec is not None else None
        target = solved if stop_at == "solved" else stop_at
        observation, flatten = observation_spec(first.observation_space, name)
        action, unflatten = action_spec(first.action_space, name)
        config_toml = _gnprl.gym_external_config(
            name, subnodes, max_steps, solved, population, generations, episodes, seed, target, keys
        )
        settings = tomllib.loads(config_toml)
        thresholds, action_grid, rollouts = (
            _setting(settings, f"task.{key}") for key in ("thresholds", "action_grid", "range_rollouts")
        )
        if checkpoint_dir is None:
            out = stack.enter_context(tempfile.TemporaryDirectory(prefix="gnprl-evolve-"))
            resume = False
        else:
            out = checkpoint_dir
        # The one rule of every trainer, in Rust: a directory holding a run is resumed only when
        # asked and only with its own configuration (ValueError otherwise).
        resuming = _gnprl.gym_claim(out, config_toml, bool(resume))
        saved = os.path.join(out, "layout.json")
        if resuming and os.path.isfile(saved):
            # The run's own layout: a resumed run's functions mean what they meant.
            with open(saved, encoding="utf-8") as f:
                layout = f.read()
        elif _native_spaces(first, name):
            layout = _gnprl.gym_native_layout(name, config_toml)
        else:
            if observation[0] == "box":
                low, high, measured = _measure(make_env, observation[2], observation[3], rollouts, max_steps, name)
                observation = ("box", observation[1], low.tolist(), high.tolist(), measured)
            else:
                observation = tuple(observation)
            layout = _gnprl.gym_external_layout(name, observation, action, thresholds, action_grid)
        count = min(slots, _setting(settings, "gnp.evolution.population"))
        if vectorization == "async":
            # One process per copy (gymnasium.vector.AsyncVectorEnv), for environments whose own
            # step is the cost; resets are ours, with the seeds the trainer gives.
            venv = gym.vector.AsyncVectorEnv(
                [functools.partial(_watched, make_env, os.getpid())] * count,
                autoreset_mode=gym.vector.AutoresetMode.DISABLED,
            )
            # Worker processes end with the run, whatever ended it.
            stack.callback(venv.close)
            pool = _Vector(venv, flatten, unflatten, name)
        else:
            envs = [first]
            for _ in range(count - 1):
                envs.append(make_env())
                stack.callback(envs[-1].close)
            pool = _Copies(envs, flatten, unflatten, name)
        left = None if seconds is None else max(seconds - (time.perf_counter() - started), 1e-9)
        _gnprl.gym_train_external(out, config_toml, layout, pool, bool(resume), progress, left)
        policy = _gnprl.GymPolicy.load(os.path.join(out, "best.json"))
    return policy, flatten, unflatten


def _native_spaces(env, name: str) -> bool:
    """Whether ``env`` is a native environment's id with that environment's own spaces (then it
    gets the native layout, and the native run's program bit for bit)."""
    if name not in dict(_gnprl.gym_environments()):
        return False
    reference = gym.make(name)
    try:
        return env.observation_space == reference.observation_space and env.action_space == reference.action_space
    finally:
        reference.close()


def _watched(make_env, parent: int):
    """In an async copy's worker process: the environment, and a watch that ends the process
    soon after ``parent`` dies, even in the middle of a long step (gnprl._orphans)."""
    _orphans.watch_parent(parent)
    return make_env()


class _Copies:
    """The trainer's pool (``gnprl_gym::EnvPool``): ``len(envs)`` copies stepped one after
    another in this process. ``reset`` and ``step`` take one entry per copy (``None``: leave
    that copy alone) and give one back; every value an environment gives is checked here first,
    so that an error names the copy, the episode's seed and its steps."""

    def __init__(self, envs, flatten, unflatten, name: str) -> None:
        self.envs, self.flatten, self.unflatten, self.name = envs, flatten, unflatten, name
        self.slots = len(envs)
        self.seeds = [0] * self.slots
        self.steps = [0] * self.slots

    def reset(self, seeds: list) -> list:
        out: list = [None] * self.slots
        for s, seed in enumerate(seeds):
            if seed is not None:
                obs, _ = _reset(self.envs[s], seed, self.name, s)
                self.seeds[s], self.steps[s] = seed, 0
                out[s] = _observe(self.flatten, obs, self.name, seed, 0, s)
        return out

    def step(self, actions: list) -> list:
        out: list = [None] * self.slots
        for s, action in enumerate(actions):
            if action is None:
                continue
            seed = self.seeds[s]
            obs, reward, terminated, truncated, _ = _step(
                self.envs[s], self.unflatten(action), self.name, s, seed, self.steps[s]
            )
            self.steps[s] += 1
            t = self.steps[s]
            reward = _reward_of(reward, self.name, seed, t, s)
            out[s] = (_observe(self.flatten, obs, self.name, seed, t, s), reward, bool(terminated), bool(truncated))
        return out


class _Vector:
    """The trainer's pool over a ``gymnasium.vector.AsyncVectorEnv`` (autoreset disabled):
    every copy steps at once. A copy the trainer leaves alone steps with a sampled action, and
    is reset with seed 0 once its episode ends, its results unused."""

    def __init__(self, venv, flatten, unflatten, name: str) -> None:
        self.venv, self.flatten, self.unflatten, self.name = venv, flatten, unflatten, name
        self.slots = venv.num_envs
        self.seeds = [0] * self.slots
        self.steps = [0] * self.slots
        self.obs: list = [None] * self.slots
        self.ended = [True] * self.slots  # never reset yet
        self.idle = venv.single_action_space
        self.idle.seed(0)

    def _reset(self, wanted: list) -> None:
        """Resets the copies whose entry of ``wanted`` is a seed."""
        mask = [seed is not None for seed in wanted]
        if not any(mask):
            return
        seeds = [0 if seed is None else seed for seed in wanted]
        try:
            obs, _ = self.venv.reset(seed=seeds, options={"reset_mask": np.array(mask, dtype=np.bool_)})
        except Exception as e:
            where = ", ".join(
                f"slot {s} for the episode with seed {seeds[s]}" for s in range(self.slots) if mask[s]
            )
            raise RuntimeError(
                f"env {self.name}: a reset in a worker process raised {type(e).__name__}: {e} ({where}); "
                "the checkpoint is intact"
            ) from e
        for s in range(self.slots):
            if mask[s]:
                self.obs[s], self.ended[s] = obs[s], False
                self.seeds[s], self.steps[s] = seeds[s], 0

    def reset(self, seeds: list) -> list:
        # The copies never reset, or ended and left alone, start again too (their results unused).
        wanted = [
            seed if seed is not None else (0 if self.ended[s] else None) for s, seed in enumerate(seeds)
        ]
        self._reset(wanted)
        return [
            None if seed is None else _observe(self.flatten, self.obs[s], self.name, seed, 0, s)
            for s, seed in enumerate(seeds)
        ]

    def step(self, actions: list) -> list:
        # A copy left alone whose episode ended is kept alive for the others.
        self._reset([0 if action is None and self.ended[s] else None for s, action in enumerate(actions)])
        stacked = np.stack([
            np.asarray(self.unflatten(a) if a is not None else self.idle.sample()) for a in actions
        ])
        try:
            obs, rewards, terminated, truncated, _ = self.venv.step(stacked)
        except Exception as e:
            where = ", ".join(
                f"slot {s} after {_steps(self.steps[s])} of the episode with seed {self.seeds[s]}"
                for s in range(self.slots) if actions[s] is not None
            )
            raise RuntimeError(
                f"env {self.name}: a step in a worker process raised {type(e).__name__}: {e} ({where}); "
                "the checkpoint is intact"
            ) from e
        out: list = [None] * self.slots
        for s in range(self.slots):
            self.obs[s] = obs[s]
            self.ended[s] = bool(terminated[s]) or bool(truncated[s])
            self.steps[s] += 1
            if actions[s] is None:
                continue
            seed, t = self.seeds[s], self.steps[s]
            reward = _reward_of(rewards[s], self.name, seed, t, s)
            out[s] = (_observe(self.flatten, obs[s], self.name, seed, t, s), reward,
                      bool(terminated[s]), bool(truncated[s]))
        return out


def _setting(config: dict, key: str):
    """The value at the dotted ``key`` (``"gnp.evolution.population"``) of a parsed run
    configuration (``tomllib``)."""
    value = config
    for part in key.split("."):
        value = value[part]
    return value
