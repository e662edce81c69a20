"""GNP-RL for an environment that runs in Python (any Gymnasium id that is not native, or a
user's own environment): Rust evolves the programs and steps them, and :func:`evolve_external`
steps the environments, ``slots`` copies side by side (or a ``gymnasium.vector.AsyncVectorEnv``
of them). :func:`gnprl.evolve` calls it.

Invariant: whatever an environment does (raises, returns NaN, a reward that is not a number,
an observation of the wrong shape), the run ends with a ``ValueError`` naming the environment,
the episode's seed, the step and the copy, and every copy and worker process is closed.
"""

from __future__ import annotations

import functools
import math
import os
import reprlib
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
    """Evolves GNP-RL for the environments ``make_env`` makes (Rust evolves and steps the
    programs; this loop steps the environments); returns the best program's policy and the
    functions between the environment's observations and actions and the program's:
    ``(policy, flatten, unflatten)``."""
    deadline = None if seconds is None else time.perf_counter() + seconds
    first = make_env()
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
    native = False
    if name in dict(_gnprl.gym_environments()):
        reference = gym.make(name)
        native = (
            first.observation_space == reference.observation_space
            and first.action_space == reference.action_space
        )
        reference.close()
    # The one rule of every trainer, in Rust: a directory holding a run is resumed only when
    # asked and only with its own configuration (ValueError otherwise).
    resuming = checkpoint_dir is not None and _gnprl.gym_claim(checkpoint_dir, config_toml, bool(resume))
    saved = None if checkpoint_dir is None else os.path.join(checkpoint_dir, "layout.json")
    if resuming and os.path.isfile(saved):
        # The run's own layout: a resumed run's functions mean what they meant.
        with open(saved, encoding="utf-8") as f:
            layout = f.read()
    elif native:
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
        # step is the cost; resets are ours, with the seeds evaluation needs.
        envs = gym.vector.AsyncVectorEnv(
            [functools.partial(_watched, make_env, os.getpid())] * count,
            autoreset_mode=gym.vector.AutoresetMode.DISABLED,
        )
        evaluate = _evaluate_async
    else:
        envs = [first] + [make_env() for _ in range(count - 1)]
        evaluate = _evaluate
    evolution = _gnprl.GymEvolution(config_toml, layout, count, checkpoint_dir if resuming else None)
    total = _setting(settings, "gnp.evolution.generations")
    episode_steps = _setting(settings, "gnp.episode.steps")
    validation_seeds = [2_000_000 + i for i in range(_setting(settings, "run.validation_episodes"))]
    solved = target is not None and any(
        h["validation"] is not None and h["validation"] >= target for h in evolution.history
    )
    try:
        while evolution.generation < total and not solved:
            evaluate(evolution, envs, flatten, unflatten, name)
            row = evolution.advance()
            validation = None
            if target is not None:
                validation = _validate(
                    evolution, first, flatten, unflatten, name, validation_seeds, episode_steps
                )
                evolution.set_validation(validation)
            done = (
                evolution.generation >= total
                or (validation is not None and validation >= target)
                or (deadline is not None and time.perf_counter() >= deadline)
            )
            if checkpoint_dir is not None:
                evolution.save(checkpoint_dir, done)
            if progress is not None:
                progress({**row, "generations": total, "validation": validation})
            if done:
                break
    finally:
        # Worker processes and copies end with the run, whatever ended it.
        if vectorization == "async":
            envs.close()
        else:
            for e in envs[1:]:
                e.close()
        first.close()
    return evolution.best_policy(), flatten, unflatten


def _watched(make_env, parent: int):
    """In an async copy's worker process: the environment, and a watch that ends the process
    soon after ``parent`` dies, even in the middle of a long step (gnprl._orphans)."""
    _orphans.watch_parent(parent)
    return make_env()


def _evaluate(evolution, envs, flatten, unflatten, name):
    """One generation: every individual's episodes over the environment copies."""
    n = len(envs)
    busy = [False] * n
    obs: list = [None] * n
    seeds = [0] * n
    steps = [0] * n
    while True:
        for s in range(n):
            if not busy[s]:
                seed = evolution.start(s)
                if seed is not None:
                    obs[s], _ = _reset(envs[s], seed, name, s)
                    seeds[s], steps[s], busy[s] = seed, 0, True
        if not any(busy):
            return
        for s in range(n):
            if not busy[s]:
                continue
            action = unflatten(evolution.act(s, _observe(flatten, obs[s], name, seeds[s], steps[s], s)))
            obs[s], reward, terminated, truncated, _ = _step(envs[s], action, name, s, seeds[s], steps[s])
            steps[s] += 1
            reward = _reward_of(reward, name, seeds[s], steps[s], s)
            status, seed = evolution.reward(s, reward, bool(terminated), bool(truncated))
            if status == "next":
                obs[s], _ = _reset(envs[s], seed, name, s)
                seeds[s], steps[s] = seed, 0
            elif status == "finished":
                busy[s] = False


def _evaluate_async(evolution, venv, flatten, unflatten, name):
    """One generation over a ``gymnasium.vector.AsyncVectorEnv`` (autoreset disabled): every
    copy steps at once; a copy whose episode ended is reset with the seed evaluation gives it,
    or (no individual left) kept alive with seed 0 and a sampled action, its results unused."""
    n = venv.num_envs
    busy = [False] * n
    seeds = [0] * n
    steps = [0] * n
    idle = venv.single_action_space
    idle.seed(0)

    def reset(mask: list, wanted: list):
        if not any(mask):
            return None
        try:
            obs, _ = venv.reset(seed=wanted, options={"reset_mask": np.array(mask, dtype=np.bool_)})
        except Exception as e:
            where = ", ".join(f"slot {s} for the episode with seed {wanted[s]}" for s in range(n) if mask[s])
            raise RuntimeError(
                f"env {name}: a reset in a worker process raised {type(e).__name__}: {e} ({where}); "
                "the checkpoint is intact"
            ) from e
        return obs

    mask, wanted = [True] * n, [0] * n
    for s in range(n):
        seed = evolution.start(s)
        if seed is not None:
            busy[s], seeds[s], wanted[s] = True, seed, seed
    obs = reset(mask, wanted)
    while any(busy):
        actions = [
            unflatten(evolution.act(s, _observe(flatten, obs[s], name, seeds[s], steps[s], s)))
            if busy[s] else idle.sample()
            for s in range(n)
        ]
        try:
            obs, rewards, terminated, truncated, _ = venv.step(np.stack([np.asarray(a) for a in actions]))
        except Exception as e:
            where = ", ".join(
                f"slot {s} after {_steps(steps[s])} of the episode with seed {seeds[s]}" for s in range(n) if busy[s]
            )
            raise RuntimeError(
                f"env {name}: a step in a worker process raised {type(e).__name__}: {e} ({where}); "
                "the checkpoint is intact"
            ) from e
        mask, wanted = [False] * n, [0] * n
        for s in range(n):
            ended = bool(terminated[s]) or bool(truncated[s])
            if not busy[s]:
                mask[s] = ended
                continue
            steps[s] += 1
            reward = _reward_of(rewards[s], name, seeds[s], steps[s], s)
            status, seed = evolution.reward(s, reward, bool(terminated[s]), bool(truncated[s]))
            if status == "finished":
                seed = evolution.start(s)
                busy[s] = seed is not None
            if status != "continue" or ended:
                # A new episode, or (no individual left) a copy kept alive for the others.
                mask[s], wanted[s] = True, seed if seed is not None else 0
                seeds[s], steps[s] = wanted[s], 0
        fresh = reset(mask, wanted)
        if fresh is not None:
            obs = np.where(np.array(mask).reshape((n,) + (1,) * (np.ndim(obs) - 1)), fresh, obs)


def _validate(evolution, env, flatten, unflatten, name, seeds, max_steps) -> float:
    """The best program's mean return over the validation seeds, each episode from a fresh copy
    and at most ``max_steps`` long, as ``gnprl_gym::play`` plays them."""
    returns = []
    for seed in seeds:
        policy = evolution.best_policy()
        policy.reset(seed)
        obs, _ = _reset(env, seed, name, 0)
        episode, t, done = 0.0, 0, False
        while not done:
            values = _observe(flatten, obs, name, seed, t, 0)
            try:
                action = unflatten(policy.act(values))
            except ValueError as e:
                # "observation: observation[0] is NaN at step 3": where, and which episode.
                raise ValueError(f"env {name}: {e} of the validation episode with seed {seed}") from None
            obs, reward, terminated, truncated, _ = _step(env, action, name, 0, seed, t)
            t += 1
            reward = _reward_of(reward, name, seed, t, 0)
            policy.reward(reward, bool(terminated), bool(truncated))
            episode += reward
            done = terminated or truncated or t >= max_steps
        returns.append(episode)
    return sum(returns) / max(len(returns), 1)


def _setting(config: dict, key: str):
    """The value at the dotted ``key`` (``"gnp.evolution.population"``) of a parsed run
    configuration (``tomllib``)."""
    value = config
    for part in key.split("."):
        value = value[part]
    return value
