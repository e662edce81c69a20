"""A champion's tests: the fault-free test, observation faults, the cumulative protocol and
unseen dynamics, as rows of numbers (what ``evaluation.csv`` holds).

The protocol, for a champion of environment ``E`` (see ``docs/results/gym/report.md``):

* **test** — ``test_episodes`` episodes on seeds ``TEST_SEED + i`` through Gymnasium's own
  ``gymnasium.make(E)``; the episode lengths ``L`` are kept.
* **single faults** — the first ``fault_episodes`` of those seeds again, each feature ``k`` in
  turn failing from the middle of that seed's fault-free episode (step ``L // 2``), read as
  zero and, separately, frozen at its last value (:class:`gnprl.wrappers.ObservationFaults`).
* **cumulative** — one more feature failing (zero) every ``L // (n + 1)`` steps, the features
  ordered by the champion's reliance on them: the lowest return under a single zero fault
  first (ties by index). The order is each champion's own, so every method is faulted where it
  hurts it most.
* **dynamics** — ``fault_episodes`` seeds with each changed physical parameter of
  :data:`~gnprl.study.envs.DYNAMICS`, through Gymnasium's environment.

Faults run on the native copy where one exists: it is Gymnasium's environment bit for bit, and
:func:`evaluate` checks that on every fault seed (the native fault-free return must equal
Gymnasium's, or it raises).

The **share kept** of a condition is ``(R − R_random) / (R_clean − R_random)`` on the same
seeds, ``R_random`` the return of uniformly random actions (the action space seeded with the
episode's seed): the part of its advantage over chance that the champion keeps. It is left
undefined (NaN) for a champion whose advantage ``R_clean − R_random`` is under
:data:`MIN_ADVANTAGE` of the way from chance to the solved return: such a champion has nothing
to keep, and its ratio would be noise over a near-zero denominator.

Invariant: everything here is deterministic for the champion and the seeds.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Optional

import gymnasium as gym
import numpy as np

from ..gym import GYM_ENVIRONMENTS
from ..wrappers import ObservationFaults
from .envs import DYNAMICS, training_env, test_env

#: The test seeds: those of ``gnprl gym test`` (``gnprl_gym::TEST_SEEDS``), never used in training.
TEST_SEED = 1_000_000
#: The least advantage over chance, as a share of the way to the solved return, for which a
#: share kept is defined.
MIN_ADVANTAGE = 0.1
MODES = ("zero", "freeze")


class _Counted(gym.Wrapper):
    """Counts the steps of the current episode."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.steps = 0

    def reset(self, **kwargs: Any) -> Any:
        self.steps = 0
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> Any:
        self.steps += 1
        return self.env.step(action)


def random_returns(env_id: str, seeds: list) -> list:
    """The returns of uniformly random actions on ``seeds`` (Gymnasium's environment)."""
    env = test_env(env_id)
    out = []
    for seed in seeds:
        env.reset(seed=seed)
        env.action_space.seed(seed)
        total = 0.0
        while True:
            _, r, terminated, truncated, _ = env.step(env.action_space.sample())
            total += float(r)
            if terminated or truncated:
                break
        out.append(total)
    env.close()
    return out


def _schedule(steps: list, features: list) -> str:
    """A fault schedule in the command line's syntax: ``features[i]`` fails from ``steps[i]``."""
    by_step: dict = {}
    for step, k in zip(steps, features):
        by_step.setdefault(step, []).append(k)
    return ",".join(f"{s}:{'+'.join(str(k) for k in ks)}" for s, ks in sorted(by_step.items()))


def share(faulted: float, clean: float, chance: float, solved: Optional[float]) -> float:
    """The share kept (module documentation), NaN where it is undefined."""
    advantage = clean - chance
    scale = abs(solved - chance) if solved is not None else abs(chance)
    if not advantage > MIN_ADVANTAGE * max(scale, 1e-9):
        return math.nan
    return (faulted - chance) / advantage


def evaluate(
    make_player: Callable[[], Any],
    env_id: str,
    *,
    test_episodes: int,
    fault_episodes: int,
    solved: Optional[float],
    chance: list,
    faults: bool = True,
) -> list:
    """The rows of one champion: ``dict(condition, feature, mode, n, mean, sd, share)``.

    ``chance`` holds the random policy's returns on the first ``fault_episodes`` test seeds;
    ``faults=False`` gives the fault-free test's row alone.
    """
    player = make_player()
    seeds = [TEST_SEED + i for i in range(test_episodes)]
    gym_env = _Counted(test_env(env_id))
    clean, lengths = [], []
    for seed in seeds:
        clean.append(player.play(gym_env, seed))
        lengths.append(gym_env.steps)
    gym_env.close()
    fault_seeds = seeds[:fault_episodes]
    clean_f = clean[:fault_episodes]
    r_clean = float(np.mean(clean_f))
    r_chance = float(np.mean(chance[:fault_episodes]))
    rows = [_row("test", None, None, clean, None)]
    if not faults:
        return rows

    # One environment for every fault episode: each starts with a seeded reset, which sets
    # all of its state, so a fresh copy per episode would only pay the construction again.
    fault_env = training_env(env_id)()
    checked = fault_seeds if env_id in GYM_ENVIRONMENTS else []
    for i, seed in enumerate(checked):
        again = player.play(fault_env, seed)
        if again != clean_f[i]:
            raise RuntimeError(
                f"{env_id}: seed {seed} returns {again} on the environment the faults run on "
                f"and {clean_f[i]} on Gymnasium's own; the native copy is not Gymnasium's"
            )
    n_features = fault_env.observation_space.shape[0]

    def faulted(schedules: list, mode: str) -> list:
        return [
            player.play(ObservationFaults(fault_env, schedule, mode), seed)
            for seed, schedule in zip(fault_seeds, schedules)
        ]

    zero_means = []
    for k in range(n_features):
        for mode in MODES:
            schedules = [_schedule([length // 2], [k]) for length in lengths[:fault_episodes]]
            returns = faulted(schedules, mode)
            rows.append(_row("fault", k, mode, returns, share(np.mean(returns), r_clean, r_chance, solved)))
            if mode == "zero":
                zero_means.append(float(np.mean(returns)))
    order = sorted(range(n_features), key=lambda k: (zero_means[k], k))
    schedules = [
        _schedule([(i + 1) * length // (n_features + 1) for i in range(n_features)], order)
        for length in lengths[:fault_episodes]
    ]
    returns = faulted(schedules, "zero")
    rows.append(_row("cumulative", "+".join(map(str, order)), "zero", returns,
                     share(np.mean(returns), r_clean, r_chance, solved)))

    for dynamics in DYNAMICS[env_id]:
        env = test_env(env_id, dynamics)
        returns = [player.play(env, seed) for seed in fault_seeds]
        env.close()
        rows.append(_row("dynamics", dynamics[0], None, returns,
                         share(np.mean(returns), r_clean, r_chance, solved)))
    return rows


def _row(condition: str, feature: Any, mode: Optional[str], returns: list, share_kept: Optional[float]) -> dict:
    values = np.asarray(returns, dtype=float)
    return {
        "condition": condition,
        "feature": "" if feature is None else feature,
        "mode": mode or "",
        "n": len(values),
        "mean": float(values.mean()),
        "sd": float(values.std(ddof=1)) if len(values) > 1 else 0.0,
        # Undefined (NaN) is empty, as evaluation.csv writes it.
        "share": "" if share_kept is None or math.isnan(share_kept) else float(share_kept),
    }
