"""SGNP and GNP-RL (this library) as methods of the study, behind the adapter interface of
``INTERFACE.md``: ``train(...) -> dict`` and ``player(champion, env_id).play(env, seed)``.

A run is :func:`gnprl.evolve` with ``POPULATION`` individuals evaluated on ``EPISODES`` episode
per generation (the generation shares its episode seeds), for as many generations as the
budget buys, never stopping early (``stop_at=None``): every method spends its whole budget.
The native environments train in Rust; any other id runs its environment in Python
(``evolve``'s external path), the programs in Rust. SGNP is GNP-RL with one subnode per node.

Invariants:
- The champion is the last generation's best individual (``best.json``) with the run's
  ``config.toml`` and ``layout.json``, as text: a JSON-serialisable dict that
  ``gnprl gym test`` could read once written back to a directory.
- ``play`` starts every episode from the champion's stored Q values (a fresh load), as
  ``gnprl gym test`` does: an episode's learning never leaks into the next.
"""

from __future__ import annotations

import csv
import os
import tempfile
import time
from typing import Any, Optional

from .. import _gnprl
from ..gym import GYM_ENVIRONMENTS, GymProgram, evolve

#: Individuals per generation and episodes per evaluation. Chosen in a pilot on CartPole-v1
#: (seeds 1 and 2, a 20,000-episode budget) among 20, 50, 100 and 200 individuals × 1 or 3
#: episodes: 50 × 1 was the only setting that solved CartPole at that budget. The library's
#: default (300 × 3) is sized for unlimited budgets.
POPULATION = 50
EPISODES = 1

SETTINGS_SOURCE = (
    "gnprl's own defaults (README, 'GNP-RL on Gymnasium environments'; docs/MODEL.md) with "
    f"population {POPULATION} and {EPISODES} episode per evaluation from a CartPole pilot"
)

_FILES = ("best.json", "config.toml", "layout.json")

#: The study's selection: the last generation's best, no re-scoring, no validation (it spends
#: its whole budget on training). The library's defaults for Gymnasium tasks re-score the
#: fittest and keep a validated champion (README, "Selection that generalises"); the study keeps
#: the settings its committed runs were trained with until it is rerun with tuned ones.
SELECTION = {
    "gnp": {"episode": {"rescore_top": 0, "rescore_episodes": 0}},
    "run": {"champion": "last-best", "confirmation_episodes": 0},
}


def train(
    env_id: str,
    make_env: Any,
    budget: int,
    seed: int,
    solved: Optional[float],
    subnodes: int = 2,
) -> dict:
    """One run of ``subnodes``-subnode GNP-RL on ``env_id`` with at most ``budget`` episodes."""
    per_generation = POPULATION * EPISODES
    generations = budget // per_generation
    if generations < 1:
        raise ValueError(
            f"budget: {budget} episodes buy no generation of {POPULATION} x {EPISODES} episodes"
        )
    with tempfile.TemporaryDirectory(prefix="gnprl-study-") as root:
        out = os.path.join(root, "run")
        native = env_id in GYM_ENVIRONMENTS
        # The seconds at the end of each generation, for the curve (the progress callback runs
        # after each one).
        started = time.perf_counter()
        stamps = []
        evolve(
            env_id if native else make_env,
            subnodes,
            population=POPULATION,
            generations=generations,
            episodes=EPISODES,
            seed=seed,
            stop_at=None,
            checkpoint_dir=out,
            config=SELECTION,
            progress=lambda _: stamps.append(time.perf_counter() - started),
        )
        curve = []
        with open(os.path.join(out, "generations.csv"), newline="") as f:
            for row in csv.DictReader(f):
                g = int(row["generation"])
                curve.append(
                    {
                        "generation": g,
                        "episodes": (g + 1) * per_generation,
                        "best": float(row["best"]),
                        "mean": float(row["mean"]),
                        "seconds": round(stamps[g], 3) if g < len(stamps) else None,
                    }
                )
        champion = {}
        for name in _FILES:
            with open(os.path.join(out, name), encoding="utf-8") as f:
                champion[name] = f.read()
    solved_at = None
    if solved is not None:
        solved_at = next((c["episodes"] for c in curve if c["best"] >= solved), None)
    return {
        "champion": champion,
        "curve": curve,
        "episodes": curve[-1]["episodes"] if curve else 0,
        "solved_at": solved_at,
        "settings": {
            "subnodes": subnodes,
            "population": POPULATION,
            "episodes_per_evaluation": EPISODES,
            "generations": generations,
            "shared_episode_seeds": True,
            "stop_at": None,
            "everything_else": "gnprl defaults (config.toml in the champion)",
        },
    }


class Player:
    """The champion as a policy; ``learning`` says whether Sarsa runs during its episodes."""

    def __init__(self, champion: dict, env_id: str, learning: bool = True) -> None:
        missing = [name for name in _FILES if name not in champion]
        if missing:
            raise ValueError(f"champion: no {', '.join(missing)} in a GNP-RL champion")
        # Removed when the player is garbage-collected.
        self._files = tempfile.TemporaryDirectory(prefix="gnprl-champion-")
        self._dir = self._files.name
        for name in _FILES:
            with open(os.path.join(self._dir, name), "w", encoding="utf-8") as f:
                f.write(champion[name])
        self._best = os.path.join(self._dir, "best.json")
        self.learning = learning
        self.env_id = env_id

    def play(self, env: Any, seed: int) -> float:
        program = GymProgram(_gnprl.GymPolicy.load(self._best), env)
        program.learning = self.learning
        program.reset(seed)
        obs, _ = env.reset(seed=seed)
        total = 0.0
        while True:
            obs, reward, terminated, truncated, _ = env.step(program.act(obs))
            total += float(reward)
            program.reward(reward, terminated, truncated)
            if terminated or truncated:
                return total


def player(champion: dict, env_id: str, learning: bool = True) -> Player:
    return Player(champion, env_id, learning)
