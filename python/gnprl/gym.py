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

import json
import math
import os
import tempfile
from typing import Any, Callable, Optional, Union

import gymnasium as gym
import numpy as np

from . import _gnprl
from ._external import action_spec, evolve_external, observation_spec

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
        _, self._flatten = observation_spec(env.observation_space, name)
        _, self._unflatten = action_spec(env.action_space, name)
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
    """Evolves a GNP-RL program for ``env`` and returns the run's champion (its ``best.json``:
    by default the generation best that reached ``stop_at``, else the one with the highest
    held-out mean: ``gnprl gym train``'s rule, whether the environment runs in Rust or in
    Python).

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
        policy, flatten, unflatten = evolve_external(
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
        program = GymProgram(policy)
        program._flatten, program._unflatten = flatten, unflatten
        return program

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
