"""GNP-RL on Gymnasium's environments: :func:`evolve` a program, use it as a policy
(:class:`GymProgram`), :func:`load` it back.

The five classic-control environments (``gnprl.GYM_ENVIRONMENTS``: CartPole-v1, MountainCar-v0,
Acrobot-v1, Pendulum-v1, MountainCarContinuous-v0) are simulated natively in Rust, equal to
Gymnasium's own bit for bit, so a whole training run happens in Rust with the GIL released.
A trained program then plays in a plain Gymnasium loop::

    import gymnasium as gym
    import gnprl

    program = gnprl.evolve("CartPole-v1", subnodes=2, seed=1)
    env = gym.make("CartPole-v1")
    obs, info = env.reset(seed=1_000_000)
    program.reset(seed=1_000_000)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(program.act(obs))
        program.reward(reward, terminated, truncated)  # Sarsa, as in training
        total += reward
        done = terminated or truncated
"""

from __future__ import annotations

import functools
import json
import math
import os
import reprlib
import tempfile
import time
import tomllib
from typing import Any, Callable, Optional, Union

import gymnasium as gym
import numpy as np

from . import _gnprl, _orphans

PathLike = Union[str, "os.PathLike[str]"]

#: The natively simulated environments and the mean return Gymnasium counts as solved.
GYM_ENVIRONMENTS: dict[str, Optional[float]] = dict(_gnprl.gym_environments())


class GymProgram:
    """A trained GNP-RL program for a Gymnasium environment, as a policy with its node pointer.

    ``act(obs)`` runs the program's nodes for one step (judgments read the observation,
    processings set the action) and returns the action: an ``int`` for a ``Discrete`` action
    space, a float32 array for a ``Box``. ``reward(r, terminated, truncated)`` hands the step's
    reward back, and Sarsa updates the Q values as in training (``learning=False`` freezes
    them, ``mode`` names the test modes; a step whose reward is not given is not learned from). ``reset(seed)`` starts a new
    episode: the node pointer at the start, the exploration stream of ``seed`` (the one
    ``gnprl gym test`` uses for an episode of that seed); the Q values keep what was learned.
    """

    def __init__(self, policy: "_gnprl.GymPolicy", env: Any = None) -> None:
        self._policy = policy
        self._flatten = None
        self._unflatten = None
        if env is not None:
            self.bind(env)

    def bind(self, env: Any) -> "GymProgram":
        """Speaks ``env``'s spaces: observations flattened as in training, actions shifted by a
        ``Discrete``/``MultiDiscrete`` space's ``start`` and shaped as its ``Box``. ``evolve``
        binds its programs to the environment they were trained on; ``gnprl.load(path, env=env)``
        does it for a loaded one (a native environment's spaces need nothing)."""
        name = getattr(getattr(env, "spec", None), "id", None) or type(env).__name__
        _, self._flatten = _observation_spec(env.observation_space, name)
        _, self._unflatten = _action_spec(env.action_space, name)
        return self

    @property
    def env(self) -> str:
        """The environment id the program was trained on."""
        return self._policy.env

    @property
    def feature_names(self) -> list[str]:
        return self._policy.feature_names

    @property
    def learning(self) -> bool:
        """Whether Sarsa updates the Q values when rewards are given."""
        return self._policy.learning

    @learning.setter
    def learning(self, enabled: bool) -> None:
        self._policy.learning = bool(enabled)

    @property
    def mode(self) -> str:
        """The test mode: ``"adapting"`` (Sarsa on, ε as trained: the default, and the paper's
        tests), ``"adapting-greedy"`` (Sarsa on, ε = 0), ``"frozen-greedy"`` (Sarsa off, ε = 0:
        a fixed policy) or ``"frozen"`` (Sarsa off, ε as trained)."""
        return self._policy.mode

    @mode.setter
    def mode(self, mode: str) -> None:
        self._policy.mode = mode

    @property
    def step(self) -> int:
        """The step of the episode the next ``act`` runs."""
        return self._policy.step

    def reset(self, seed: int = 0) -> None:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: {seed!r} is not an integer >= 0")
        self._policy.reset(int(seed))

    def act(self, observation: Any) -> Any:
        """The action for ``observation``: an ``int`` (Discrete), an int64 array
        (MultiDiscrete) or a float32 array (Box)."""
        if self._flatten is not None:
            obs = self._flatten(observation)
        else:
            obs = np.asarray(observation, dtype=np.float64).reshape(-1).tolist()
        action = self._policy.act(obs)
        if self._unflatten is not None:
            return self._unflatten(action)
        kind = self._policy.action_kind
        if kind == "multi_discrete":
            return np.asarray(action, dtype=np.int64)
        if kind == "box":
            return np.asarray(action, dtype=np.float32)
        return action

    def reward(self, reward: float, terminated: bool = False, truncated: bool = False) -> None:
        self._policy.reward(float(reward), bool(terminated), bool(truncated))

    def save(self, dir: PathLike) -> None:
        """Saves the program (with the Q values learned so far) as a run directory,
        ``dir/best.json`` and ``dir/config.toml``, which :func:`load` and ``gnprl gym test``
        read."""
        self._policy.save(os.fspath(dir))

    def to_json(self) -> str:
        """The program's JSON document (``best.json``'s form)."""
        return self._policy.to_json()

    @property
    def config(self) -> str:
        """The training run's configuration (``config.toml``'s text)."""
        return self._policy.config_toml()

    def __repr__(self) -> str:
        doc = json.loads(self.to_json())
        return (
            f"GymProgram(env={self.env!r}, {doc['judgment_nodes']} judgment and "
            f"{doc['processing_nodes']} processing nodes x {doc['subnodes']} subnodes)"
        )


def load(path: PathLike, env: Any = None, mode: str = "adapting") -> GymProgram:
    """The program of a gym run: its directory, or its ``best.json`` (``config.toml`` beside);
    with ``env``, bound to its spaces (:meth:`GymProgram.bind`); playing in test ``mode``
    (:attr:`GymProgram.mode`)."""
    path = os.fspath(path)
    if os.path.isdir(path):
        path = os.path.join(path, "best.json")
    program = GymProgram(_gnprl.GymPolicy.load(path), env)
    program.mode = mode
    return program


def _count(value: Any, name: str) -> Optional[int]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: {value!r} is not a whole number >= 1")
    return int(value)


def evolve(
    env: Union[str, Callable[[], Any]],
    subnodes: Union[int, str] = 2,
    *,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    episodes: Optional[int] = None,
    seed: int = 1,
    stop_at: Union[str, float, None] = "solved",
    progress: Optional[Callable[[dict], Any]] = None,
    checkpoint_dir: Optional[PathLike] = None,
    resume: bool = False,
    config: Optional[dict] = None,
    slots: int = 8,
    vectorization: str = "sync",
    seconds: Optional[float] = None,
) -> GymProgram:
    """Evolves a GNP-RL program for ``env`` and returns the last generation's best.

    Args:
        env: a native environment's id (``GYM_ENVIRONMENTS``): trained in Rust, as
            ``gnprl gym train --env ID`` (the same files, the same numbers). Any other
            Gymnasium id, or a function returning an environment (a user's own): the programs
            run in Rust, the environment in Python, ``slots`` copies of it stepped side by
            side (a flat ``Box`` or ``Discrete`` observation; a ``Discrete``,
            ``MultiDiscrete`` or ``Box`` action). A native id made by a function (with its
            own spaces) gets the native layout and gives the native run's program bit for bit.
        subnodes: subnodes per node, 1 (standard GNP) to 64, or ``"adaptive"`` (docs/ADAPTIVE.md:
            more subnodes become selectable when the rewards drop, whatever their sign).
        population, generations, episodes: individuals per generation (the paper's shares of
            elite, crossover and mutation offspring), generations at most, episodes per
            evaluation (the generation shares their seeds); defaults 300, 1000, 3.
        seed: the run's seed; the same seed gives the same program, bit for bit.
        stop_at: stop once a generation's best averages this return over 100 validation
            episodes; ``"solved"`` (the default) is the environment's solved return, ``None``
            trains every generation.
        progress: called after every generation with a dict (``generation``, ``generations``,
            ``best``, ``mean``, ``validation``); an exception in it stops the run.
        checkpoint_dir: where the run's files go (``config.toml``, ``generations.csv``,
            ``checkpoint.json``, ``best.json``, ``summary.json``); a temporary directory,
            removed afterwards, if None. ``resume=True`` continues the run there.
        config: further configuration keys as nested dicts, e.g.
            ``{"gnp": {"learning": {"epsilon": 0.05}}, "task": {"action_grid": 11}}``.
        slots: environment copies stepped side by side for an environment run in Python.
        vectorization: ``"sync"``, the copies stepped one after another in this process, or
            ``"async"``, a ``gymnasium.vector.AsyncVectorEnv`` stepping them in one process each
            (for an environment whose own step is slow); the same program either way.
        seconds: a wall-clock budget: the first generation to end after this many seconds is
            the run's last (``gnprl gym train --max-seconds``); how many generations that buys
            depends on the machine. None (the default): no limit.
    """
    native = isinstance(env, str) and env in GYM_ENVIRONMENTS
    if isinstance(env, str):
        if not native and env not in gym.registry:
            raise ValueError(
                f"env: {env!r} is neither a native environment ({', '.join(sorted(GYM_ENVIRONMENTS))}) "
                "nor a Gymnasium id (gymnasium.registry)"
            )
    elif not callable(env):
        raise TypeError(
            f"env: {env!r} is not an environment id or a function returning an environment "
            "(evolve steps several copies of it: pass e.g. lambda: MyEnv())"
        )
    if isinstance(subnodes, bool) or not isinstance(subnodes, (int, np.integer, str)):
        raise ValueError(f"subnodes: {subnodes!r} is not a number of subnodes")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: {seed!r} is not an integer >= 0")
    if stop_at == "solved":
        target = GYM_ENVIRONMENTS[env] if native else "solved"
    elif stop_at is None:
        target = None
    elif isinstance(stop_at, (int, float, np.integer, np.floating)) and not isinstance(stop_at, bool):
        target = float(stop_at)
    else:
        raise ValueError(f"stop_at: {stop_at!r} is not a return, 'solved' or None")
    if config is not None and not isinstance(config, dict):
        raise TypeError(f"config: {config!r} is not a dict of configuration sections")
    keys = None if config is None else _toml(config)
    if vectorization not in ("sync", "async"):
        raise ValueError(f"vectorization: {vectorization!r} is not 'sync' or 'async'")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: {progress!r} is not callable")
    if seconds is not None and (
        isinstance(seconds, bool)
        or not isinstance(seconds, (int, float, np.integer, np.floating))
        or not math.isfinite(seconds)
        or seconds <= 0
    ):
        raise ValueError(f"seconds: {seconds!r} is not a number of seconds > 0")

    if not native:
        factory = (lambda: gym.make(env)) if isinstance(env, str) else env
        return _evolve_external(
            factory,
            subnodes=str(subnodes),
            population=_count(population, "population"),
            generations=_count(generations, "generations"),
            episodes=_count(episodes, "episodes"),
            seed=int(seed),
            stop_at=target,
            progress=progress,
            checkpoint_dir=None if checkpoint_dir is None else os.fspath(checkpoint_dir),
            resume=bool(resume),
            keys=keys,
            slots=_count(slots, "slots"),
            vectorization=vectorization,
            seconds=None if seconds is None else float(seconds),
        )

    def train(out: str) -> GymProgram:
        _gnprl.gym_train(
            out,
            env,
            str(subnodes),
            _count(population, "population"),
            _count(generations, "generations"),
            _count(episodes, "episodes"),
            int(seed),
            target,
            keys,
            bool(resume),
            progress,
            None if seconds is None else float(seconds),
        )
        return load(out)

    if checkpoint_dir is not None:
        return train(os.fspath(checkpoint_dir))
    with tempfile.TemporaryDirectory(prefix="gnprl-evolve-") as out:
        return train(out)


def _toml(table: dict, prefix: str = "") -> str:
    """Nested dicts of numbers, strings and booleans as TOML text."""
    lines, tables = [], []
    for key, value in table.items():
        if not isinstance(key, str):
            raise ValueError(f"config: key {key!r} is not a string")
        if isinstance(value, dict):
            tables.append((key, value))
        elif isinstance(value, (bool, int, float, str, np.integer, np.floating)):
            lines.append(f"{key} = {json.dumps(value.item() if hasattr(value, 'item') else value)}")
        else:
            raise ValueError(f"config: {prefix}{key} = {value!r} is not a number, string or boolean")
    out = "\n".join(lines) + "\n"
    for key, value in tables:
        name = f"{prefix}{key}"
        inner = _toml(value, name + ".")
        out += f"[{name}]\n{inner}"
    return out


# ----- environments that run in Python -----

_UNBOUNDED = 1e30


def _observation_spec(space: Any, name: str):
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


def _action_spec(space: Any, name: str):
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
    in each feature the space leaves unbounded."""
    unbounded = ~(np.isfinite(low) & np.isfinite(high) & (np.abs(low) < _UNBOUNDED) & (np.abs(high) < _UNBOUNDED))
    measured = unbounded.copy()
    if not unbounded.any():
        return low, high, measured.tolist()
    env = make_env()
    env.action_space.seed(0)
    lo = np.full(low.shape, np.inf)
    hi = np.full(low.shape, -np.inf)

    def seen(obs):
        x = np.asarray(obs, dtype=np.float64).reshape(-1)
        ok = np.isfinite(x)
        lo[ok] = np.minimum(lo[ok], x[ok])
        hi[ok] = np.maximum(hi[ok], x[ok])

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
    for k in np.flatnonzero(unbounded):
        if lo[k] <= hi[k]:
            low[k], high[k] = lo[k], hi[k]
        else:
            low[k], high[k] = 0.0, 1.0
    return low, high, measured.tolist()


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


def _evolve_external(
    make_env, *, subnodes, population, generations, episodes, seed, stop_at, progress,
    checkpoint_dir, resume, keys, slots, vectorization, seconds=None,
) -> GymProgram:
    deadline = None if seconds is None else time.perf_counter() + seconds
    first = make_env()
    spec = getattr(first, "spec", None)
    name = spec.id if spec is not None and spec.id else type(first.unwrapped).__name__
    max_steps = int(spec.max_episode_steps) if spec is not None and spec.max_episode_steps else 1000
    solved = spec.reward_threshold if spec is not None else None
    target = solved if stop_at == "solved" else stop_at
    observation, flatten = _observation_spec(first.observation_space, name)
    action_spec, unflatten = _action_spec(first.action_space, name)
    config_toml = _gnprl.gym_external_config(
        name, subnodes, max_steps, solved, population, generations, episodes, seed, target, keys
    )
    settings = tomllib.loads(config_toml)
    thresholds, action_grid, rollouts = (
        _setting(settings, f"task.{key}") for key in ("thresholds", "action_grid", "range_rollouts")
    )
    native = False
    if name in GYM_ENVIRONMENTS:
        reference = gym.make(name)
        native = (
            first.observation_space == reference.observation_space
            and first.action_space == reference.action_space
        )
        reference.close()
    saved = None if checkpoint_dir is None else os.path.join(checkpoint_dir, "layout.json")
    if resume and saved is not None and os.path.isfile(saved):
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
        layout = _gnprl.gym_external_layout(name, observation, action_spec, thresholds, action_grid)
    if checkpoint_dir is not None and not resume and os.path.isfile(os.path.join(checkpoint_dir, "config.toml")):
        raise ValueError(
            f"checkpoint_dir: {checkpoint_dir} already holds a run (config.toml); pass resume=True "
            "to continue it, or choose another directory"
        )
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
    evolution = _gnprl.GymEvolution(config_toml, layout, count, checkpoint_dir if resume else None)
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
    program = GymProgram(evolution.best_policy())
    program._flatten, program._unflatten = flatten, unflatten
    return program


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
