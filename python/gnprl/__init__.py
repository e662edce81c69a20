"""gnprl — Genetic Network Programming with Reinforcement Learning, from Python.

The Rust workspace's simulator and library behind a Python package:

* :class:`KheperaWallEnv` — a ``gymnasium.Env``: a simulated Khepera robot following walls,
  with sensor faults as an option; registered as ``gnprl/KheperaWall-v0``.
* :class:`KheperaWallVectorEnv` — many robots stepped in one call (``gymnasium.vector``).
* :func:`load` — a trained GNP-RL program: a wall follower's parameters and graph, or a
  Gymnasium program (:class:`GymProgram`) ready to act.
* :func:`evolve` — a GNP-RL program for one of Gymnasium's classic-control environments
  (``GYM_ENVIRONMENTS``, simulated natively), as a :class:`GymProgram`: ``act(obs)``,
  ``reward(r, terminated, truncated)``, ``reset(seed)``, ``save(dir)``.
* :mod:`gnprl.wrappers` — :class:`~gnprl.wrappers.ObservationFaults`, sensor faults for any
  Gymnasium environment in the command line's schedule syntax.
* :func:`test` — ``gnprl test``'s rows (Simulation I and II, custom fault schedules).
* :func:`train` — a training run (the GIL released), returning its summary.

Example::

    import gymnasium as gym
    import gnprl

    env = gym.make("gnprl/KheperaWall-v0", faults="paper", max_steps=6000)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

from __future__ import annotations

import gymnasium as _gym

import os as _os

from . import _gnprl, wrappers
from ._gnprl import BUILTIN_ARENAS, MIRROR, PAPER_FAULT_ORDER, __version__
from .env import KheperaWallEnv
from .gym import GYM_ENVIRONMENTS, GymProgram, evolve
from .library import test, train
from .program import Program
from .program import load as _load_wall
from .vector import KheperaWallVectorEnv


def _is_gym_run(path: str) -> bool:
    directory = path if _os.path.isdir(path) else _os.path.dirname(path)
    config = _os.path.join(directory, "config.toml")
    if not _os.path.isfile(config):
        return False
    with open(config, encoding="utf-8") as f:
        for line in f:
            if line.startswith("["):
                return False
            if line.split("=")[0].strip() == "env":
                return True
    return False


def load(path, env=None, mode="adapting"):
    """A trained program: a Gymnasium run's (its directory, or its ``best.json`` with the
    run's ``config.toml`` beside it) as a :class:`GymProgram` in test mode ``mode``
    (``"adapting"``, ``"adapting-greedy"``, ``"frozen-greedy"`` or ``"frozen"``), bound to
    ``env``'s spaces if given; a wall follower's ``best.json`` as a :class:`Program` (its
    parameters and graph)."""
    if not isinstance(path, (str, _os.PathLike)):
        raise TypeError(f"path: {path!r} is not a path")
    path = _os.fspath(path)
    if _is_gym_run(path):
        from .gym import load as _load_gym

        return _load_gym(path, env, mode)
    if mode != "adapting":
        raise ValueError(f"mode: {path} is a wall follower's program; test modes are for Gymnasium runs")
    if env is not None:
        raise ValueError(f"env: {path} is a wall follower's program, which takes no environment")
    return _load_wall(path)

#: The id ``gymnasium.make`` knows the environment by (after ``import gnprl``).
ENV_ID = "gnprl/KheperaWall-v0"


def parse_faults(faults: str, max_steps: int = 1000) -> str:
    """The schedule ``faults`` gives an environment of ``max_steps`` steps, in the command
    line's syntax: ``parse_faults("paper", 6000) == "1000:2,2000:5,3000:6,4000:4,5000:7"``."""
    return _gnprl.parse_faults(faults, max_steps)


def wall_task_rewards(arena, actions, noise_seed, faults=None, noise=True):
    """The Rust task's own rewards and observations for wheel speeds ``actions`` — what
    ``gnprl::wall::WallTask``, in which programs are trained, gives when its wheels are set to
    each ``(left, right)`` in turn from the noise seed ``noise_seed``. The environment gives the
    same numbers (tests/test_env.py); use it to check a controller outside the environment."""
    return _gnprl.wall_task_rewards(arena, [tuple(map(int, a)) for a in actions], int(noise_seed), faults, bool(noise))


if ENV_ID not in _gym.registry:
    _gym.register(
        id=ENV_ID,
        entry_point="gnprl.env:KheperaWallEnv",
        vector_entry_point="gnprl.vector:KheperaWallVectorEnv",
        # The environment truncates its own episodes (max_steps); no TimeLimit wrapper.
        max_episode_steps=None,
    )

__all__ = [
    "BUILTIN_ARENAS",
    "ENV_ID",
    "GYM_ENVIRONMENTS",
    "GymProgram",
    "KheperaWallEnv",
    "KheperaWallVectorEnv",
    "MIRROR",
    "PAPER_FAULT_ORDER",
    "Program",
    "__version__",
    "evolve",
    "load",
    "parse_faults",
    "test",
    "train",
    "wall_task_rewards",
    "wrappers",
]
