"""The environments the study trains and tests on.

* :class:`NativeEnv` — a native copy (``gnprl_envs``, through ``gnprl._gnprl.GymNativeEnv``)
  behind Gymnasium's API: ``reset(seed=)`` and ``step`` give exactly what
  ``gymnasium.make(id)`` gives (the Rust tests and ``tests/test_gym.py`` compare them bit for
  bit), at a fraction of the cost. Every method trains on it where one exists, so that the
  training budget buys every method the same dynamics and the wall-clock times compare the
  methods, not Python's environment loop.
* :func:`training_env` — the factory a method trains on: native where a copy exists, else
  ``gymnasium.make``.
* :func:`test_env` — Gymnasium's own environment (the study tests through it, never the native
  copy), optionally with changed dynamics (:data:`DYNAMICS`) and observation faults.

Invariant: a ``NativeEnv`` needs a seed at every reset (training episodes are always seeded);
an unseeded reset is a ``ValueError`` rather than a silent seed.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np

from .. import _gnprl
from ..gym import GYM_ENVIRONMENTS
from ..wrappers import Dynamics


class NativeEnv(gym.Env):
    """A native copy of ``env_id`` with Gymnasium's API (``info`` is always empty)."""

    def __init__(self, env_id: str) -> None:
        if env_id not in GYM_ENVIRONMENTS:
            raise ValueError(
                f"env_id: {env_id!r} has no native copy ({', '.join(sorted(GYM_ENVIRONMENTS))})"
            )
        reference = gym.make(env_id)
        self.observation_space = reference.observation_space
        self.action_space = reference.action_space
        self.spec = reference.spec
        reference.close()
        self._native = _gnprl.GymNativeEnv(env_id)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> Any:
        if seed is None:
            raise ValueError("seed: a native environment's reset needs a seed")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
            raise ValueError(f"seed: {seed!r} is not an integer in [0, 2**64)")
        return self._native.reset(int(seed)), {}

    def step(self, action: Any) -> Any:
        obs, reward, terminated, truncated = self._native.step(action)
        return obs, reward, terminated, truncated, {}


def training_env(env_id: str):
    """A factory of the environment a method trains on."""
    if env_id in GYM_ENVIRONMENTS:
        return lambda: NativeEnv(env_id)
    return lambda: gym.make(env_id)


#: The unseen dynamics each environment is tested under: a name, the Gymnasium ``make``
#: arguments, and the :class:`~gnprl.wrappers.Dynamics` factors.
DYNAMICS: dict[str, list[tuple[str, dict, dict]]] = {
    "CartPole-v1": [
        ("pole length ×1.5", {}, {"pole_length": 1.5}),
        ("pole length ×2", {}, {"pole_length": 2.0}),
    ],
    "MountainCar-v0": [
        ("force ×0.8", {}, {"force": 0.8}),
        ("gravity ×1.2", {}, {"gravity": 1.2}),
    ],
    "Acrobot-v1": [
        ("link 1 mass ×1.5", {}, {"link_mass_1": 1.5}),
        ("link 2 mass ×1.5", {}, {"link_mass_2": 1.5}),
    ],
    "LunarLander-v3": [
        ("gravity −11.5 (from −10)", {"gravity": -11.5}, {}),
        ("wind 10", {"enable_wind": True, "wind_power": 10.0}, {}),
    ],
}


def test_env(env_id: str, dynamics: Optional[tuple[str, dict, dict]] = None) -> gym.Env:
    """Gymnasium's own ``env_id``, with the changed ``dynamics`` (an entry of :data:`DYNAMICS`)."""
    if dynamics is None:
        return gym.make(env_id)
    _, make_kwargs, factors = dynamics
    env = gym.make(env_id, **make_kwargs)
    return Dynamics(env, **factors) if factors else env
