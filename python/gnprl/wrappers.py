"""Gymnasium wrappers: :class:`ObservationFaults`, sensor faults for any environment with a
``Box`` observation, in the command line's schedule syntax; :class:`Dynamics`, an environment
with changed physics (a longer pole, a weaker engine), to test a program on dynamics it never
trained on.

``ObservationFaults(env, "100:2,200:0+3", mode="zero")``: from step 100 observation feature 2
fails, from step 200 features 0 and 3 too (failures accumulate until the next reset). A failed
feature reads 0 (``"zero"``, the paper's broken sensor), the last value it read before failing
(``"freeze"``, a stuck sensor), or a uniformly random value of its range at every step
(``"noise"``; the range is the space's bounds, for a native environment the range its judgments
span, ``gnprl gym list``, and for an unbounded feature of another environment (-1, 1) unless
``ranges`` says otherwise; the readings come from the native task's own stream for the reset's
seed, at an ``f32``'s precision: the wrapper applies the native task's fault model,
``_gnprl.GymFaults``). Step ``s`` is the observation after ``s``
steps since the reset (the reset's own observation is step 0), as in ``gnprl gym test
--faults``: in every mode a native program sees exactly what it sees there.

:func:`simulation_one` and :func:`simulation_two` are the paper's two protocols as schedules
for any feature order.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import gymnasium as gym
import numpy as np

from . import _gnprl

MODES = ("zero", "freeze", "noise")


def simulation_one(order: Sequence[int], steps: int) -> str:
    """Simulation I's schedule: the episode in ``len(order) + 1`` segments, feature
    ``order[i]`` failing at the start of segment ``i + 1``."""
    segment = max(steps // (len(order) + 1), 1)
    return ",".join(f"{(i + 1) * segment}:{f}" for i, f in enumerate(order)) or "none"


def simulation_two(order: Sequence[int], k: int, steps: int) -> str:
    """Simulation II's schedule for ``k``: the first ``k`` features of ``order`` fail half way."""
    failed = list(order)[:k]
    return f"{steps // 2}:{'+'.join(map(str, failed))}" if failed else "none"


class ObservationFaults(gym.ObservationWrapper):
    """Observation features fail on a schedule (see the module's documentation).

    Args:
        env: an environment with a one-dimensional ``Box`` observation space.
        schedule: ``"STEP:FEATURE[+FEATURE...],..."``, or ``"none"``.
        mode: ``"zero"``, ``"freeze"`` or ``"noise"``.
        ranges: ``[(low, high), ...]`` per feature for ``"noise"``; default the space's bounds,
            or a native environment's ranges.
    """

    def __init__(
        self,
        env: gym.Env,
        schedule: str,
        mode: str = "zero",
        ranges: Optional[Sequence[tuple[float, float]]] = None,
    ) -> None:
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise ValueError(
                f"env: observation space {space} is not a one-dimensional Box; "
                "ObservationFaults fails the features of a flat observation"
            )
        if not isinstance(schedule, str):
            raise TypeError(f"schedule: {schedule!r} is not a schedule string such as '100:2,200:0+3'")
        if mode not in MODES:
            raise ValueError(f"mode: {mode!r} is not one of {', '.join(MODES)}")
        features = space.shape[0]
        self.schedule = [(step, list(fs)) for step, fs in _gnprl.gym_schedule(schedule, features)]
        self.mode = mode
        if ranges is None:
            ranges = _default_ranges(env, space)
        ranges = [(float(lo), float(hi)) for lo, hi in ranges]
        if len(ranges) != features:
            raise ValueError(f"ranges: {len(ranges)} ranges for {features} features")
        self.ranges = ranges
        # The native task's fault model applies the schedule: one model, in Rust.
        self._view = _gnprl.GymFaults(schedule, mode, ranges)
        self._steps = 0
        self._reset_seed: Optional[int] = None
        self._resetting = False

    def failed_at(self, step: int) -> set[int]:
        """The features failed at step ``step``."""
        out: set[int] = set()
        for at, features in self.schedule:
            if at <= step:
                out.update(features)
        return out

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> Any:
        self._steps = 0
        self._reset_seed, self._resetting = seed, True
        try:
            return super().reset(seed=seed, options=options)
        finally:
            self._resetting = False

    def step(self, action: Any) -> Any:
        self._steps += 1
        return super().step(action)

    def observation(self, observation: Any) -> Any:
        raw = np.asarray(observation)
        values = raw.astype(np.float64).reshape(-1).tolist()
        if self._resetting:
            seen = self._view.reset(self._reset_seed, values)
        else:
            seen = self._view.observe(self._steps, values)
        return np.asarray(seen, dtype=raw.dtype).reshape(raw.shape)


def _default_ranges(env: gym.Env, space: gym.spaces.Box) -> list[tuple[float, float]]:
    spec = getattr(env, "spec", None)
    if spec is not None and spec.id in dict(_gnprl.gym_environments()):
        _, ranges, _ = _gnprl.gym_layout(spec.id)
        return ranges
    out = []
    for lo, hi in zip(space.low.astype(np.float64), space.high.astype(np.float64)):
        finite = np.isfinite(lo) and np.isfinite(hi) and abs(lo) < 1e30 and abs(hi) < 1e30
        out.append((float(lo), float(hi)) if finite else (-1.0, 1.0))
    return out


#: The physical parameters :class:`Dynamics` knows by name, per environment class: each name's
#: attribute of ``env.unwrapped``.
PARAMETERS: dict[str, dict[str, str]] = {
    "CartPoleEnv": {
        "pole_length": "length",
        "pole_mass": "masspole",
        "cart_mass": "masscart",
        "force": "force_mag",
        "gravity": "gravity",
    },
    "MountainCarEnv": {"force": "force", "gravity": "gravity"},
    "Continuous_MountainCarEnv": {"power": "power"},
    "AcrobotEnv": {
        # Gymnasium's Acrobot dynamics read the first link's length and both links' centres of
        # mass, masses and moment of inertia; the second link's length only draws it, so it is
        # not a physical parameter here.
        "link_length_1": "LINK_LENGTH_1",
        "link_com_1": "LINK_COM_POS_1",
        "link_com_2": "LINK_COM_POS_2",
        "link_moi": "LINK_MOI",
        "link_mass_1": "LINK_MASS_1",
        "link_mass_2": "LINK_MASS_2",
    },
    "PendulumEnv": {"mass": "m", "length": "l", "gravity": "g"},
}


class Dynamics(gym.Wrapper):
    """``env`` with physical parameters scaled: ``Dynamics(gym.make("CartPole-v1"),
    pole_length=2.0)`` is CartPole with a pole twice as long, ``Dynamics(gym.make(
    "MountainCar-v0"), force=0.8)`` a weaker engine. The names are :data:`PARAMETERS`'s for
    the classic-control environments; ``attributes={"name": factor}`` scales any numeric
    attribute of ``env.unwrapped`` of any environment. Quantities Gymnasium derives once in the
    constructor follow (CartPole's total mass and pole mass × length). The changes hold from
    construction on, for every episode; the spaces are unchanged.

    ``scales`` records the factors by attribute, ``original`` the values before.
    """

    def __init__(self, env: gym.Env, attributes: Optional[dict] = None, **named: float) -> None:
        super().__init__(env)
        base = env.unwrapped
        kind = type(base).__name__
        known = PARAMETERS.get(kind, {})
        scales: dict[str, float] = {}
        for name, factor in named.items():
            if name not in known:
                listed = ", ".join(sorted(known)) or "none: use attributes={...}"
                raise ValueError(f"{name}: not a parameter of {kind} (its parameters: {listed})")
            scales[known[name]] = factor
        for attribute, factor in (attributes or {}).items():
            scales[str(attribute)] = factor
        self.original: dict[str, float] = {}
        for attribute, factor in scales.items():
            if isinstance(factor, bool) or not isinstance(factor, (int, float, np.integer, np.floating)):
                raise ValueError(f"{attribute}: factor {factor!r} is not a number")
            if not np.isfinite(factor) or factor <= 0:
                raise ValueError(f"{attribute}: factor {factor!r} is not a finite number > 0")
            value = getattr(base, attribute, None)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ValueError(f"{attribute}: {kind} has no numeric attribute {attribute!r}")
            self.original[attribute] = float(value)
            setattr(base, attribute, float(value) * float(factor))
        self.scales = {a: float(f) for a, f in scales.items()}
        if kind == "CartPoleEnv":
            # Gymnasium computes these once, in the constructor.
            base.total_mass = base.masspole + base.masscart
            base.polemass_length = base.masspole * base.length
