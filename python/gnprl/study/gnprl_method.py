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
- ``params`` (``python -m gnprl.study tune``'s settings) override the study's settings key by
  key; without them a run is what the committed runs were. Every episode a run plays counts in
  its budget: its evaluations, re-scorings and validations.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
import time
from typing import Any, Optional

from .. import _gnprl, _orphans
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

#: The study's selection and exploration: the last generation's best, no re-scoring, no
#: validation, ε = 0. ε is the library's default for Gymnasium tasks (docs/MODEL.md,
#: "Gymnasium environments"), which does not depend on the budget; the library's re-scoring
#: and validated champion spend episodes a 20,000-episode budget cannot spare (the CartPole
#: pilot above). ``python -m gnprl.study tune`` searches all of them; these are its trial 0.
SELECTION = {
    "gnp": {"episode": {"rescore_top": 0, "rescore_episodes": 0}, "learning": {"epsilon": 0.0}},
    "run": {"champion": "last-best", "confirmation_episodes": 0},
}

#: The settings ``python -m gnprl.study tune`` searches (:func:`space`), each a key of
#: :func:`train`'s ``params``. Absent keys keep the study's settings above and gnprl's defaults.
PARAMS = (
    "population", "episodes", "shared_seeds", "epsilon", "alpha", "gamma", "thresholds",
    "mutation_rate", "rescore_top", "validation_episodes",
)
RESCORE_EPISODES = 10


def space(trial: Any, env_id: str) -> dict:
    """One trial's settings (Optuna's define-by-run API). The selection keys (re-scoring, a
    validated champion) only where the environment is native: LunarLander-v3's committed
    tuning was made when the Python-stepped path had no selection, and the space stays the one
    that made it (docs/guide/study.md)."""
    params = {
        "population": trial.suggest_int("population", 20, 300, log=True),
        "episodes": trial.suggest_categorical("episodes", [1, 3, 5]),
        "shared_seeds": trial.suggest_categorical("shared_seeds", [True, False]),
        "epsilon": trial.suggest_categorical("epsilon", [0.0, 0.01, 0.05, 0.1]),
        # Around the paper's α = 0.9, γ = 0.3, and the usual RL values (α 0.1, γ 0.99).
        "alpha": trial.suggest_float("alpha", 0.05, 0.95, log=True),
        "gamma": trial.suggest_float("gamma", 0.1, 0.99),
        "thresholds": trial.suggest_categorical("thresholds", [16, 64, 256, 1024]),
        "mutation_rate": trial.suggest_float("mutation_rate", 0.002, 0.05, log=True),
    }
    if env_id in GYM_ENVIRONMENTS:
        params["rescore_top"] = trial.suggest_categorical("rescore_top", [0, 5])
        params["validation_episodes"] = trial.suggest_categorical("validation_episodes", [0, 10, 30])
    return params


#: gnprl's own values of the settings :func:`space` searches that ``SELECTION`` and the
#: study's constants leave to the library (docs/MODEL.md: the paper's Table 2).
LIBRARY_DEFAULTS = {"alpha": 0.9, "gamma": 0.3, "thresholds": 1024, "mutation_rate": 0.01}


def documented(env_id: str) -> dict:
    """The settings a run has untuned (``train`` without ``params``), in :func:`space`'s keys:
    the tuning's trial 0."""
    params = {
        "population": POPULATION,
        "episodes": EPISODES,
        "shared_seeds": True,
        "epsilon": SELECTION["gnp"]["learning"]["epsilon"],
        **LIBRARY_DEFAULTS,
    }
    if env_id in GYM_ENVIRONMENTS:
        params["rescore_top"] = SELECTION["gnp"]["episode"]["rescore_top"]
        params["validation_episodes"] = 0  # the last generation's best: no validation
    return params


def _config(params: dict) -> tuple:
    """The ``evolve`` overlay, population and episodes of ``params`` (module docs)."""
    unknown = sorted(set(params) - set(PARAMS))
    if unknown:
        raise ValueError(f"params: {', '.join(unknown)} not GNP-RL settings ({', '.join(PARAMS)})")
    config = {
        "gnp": {
            "episode": dict(SELECTION["gnp"]["episode"]),
            "learning": dict(SELECTION["gnp"]["learning"]),
            "evolution": {},
        },
        "run": dict(SELECTION["run"]),
        "task": {},
    }
    if "shared_seeds" in params:
        config["gnp"]["episode"]["shared_seeds"] = bool(params["shared_seeds"])
    for key in ("epsilon", "alpha", "gamma"):
        if key in params:
            config["gnp"]["learning"][key] = float(params[key])
    if "mutation_rate" in params:
        config["gnp"]["evolution"]["mutation_rate"] = float(params["mutation_rate"])
    if "thresholds" in params:
        config["task"]["thresholds"] = int(params["thresholds"])
    if params.get("rescore_top"):
        config["gnp"]["episode"]["rescore_top"] = int(params["rescore_top"])
        config["gnp"]["episode"]["rescore_episodes"] = RESCORE_EPISODES
    if params.get("validation_episodes"):
        config["run"]["champion"] = "validated"
        config["run"]["validation_episodes"] = int(params["validation_episodes"])
    config = {k: v for k, v in config.items() if v}
    config["gnp"] = {k: v for k, v in config["gnp"].items() if v}
    return config, int(params.get("population", POPULATION)), int(params.get("episodes", EPISODES))


def train(
    env_id: str,
    make_env: Any,
    budget: int,
    seed: int,
    solved: Optional[float],
    subnodes: int = 2,
    params: Optional[dict] = None,
    seconds: Optional[float] = None,
) -> dict:
    """One run of ``subnodes``-subnode GNP-RL on ``env_id`` with at most ``budget`` episodes
    (validation and re-scoring included) and, if given, ``seconds`` of wall-clock time."""
    params = dict(params or {})
    config, population, episodes = _config(params)
    native = env_id in GYM_ENVIRONMENTS
    rescored = min(int(params.get("rescore_top", 0)), population) * RESCORE_EPISODES
    validated = int(params.get("validation_episodes", 0))
    per_generation = population * episodes + rescored + validated
    generations = budget // per_generation
    if generations < 1:
        raise ValueError(
            f"budget: {budget} episodes buy no generation of {population} x {episodes} episodes"
        )
    with _orphans.temporary_directory("gnprl-study-") as root:
        out = os.path.join(root, "run")
        # The seconds at the end of each generation, for the curve (the progress callback runs
        # after each one).
        started = time.perf_counter()
        stamps = []
        evolve(
            env_id if native else make_env,
            subnodes,
            population=population,
            generations=generations,
            episodes=episodes,
            seed=seed,
            stop_at=None,
            checkpoint_dir=out,
            config=config,
            progress=lambda _: stamps.append(time.perf_counter() - started),
            seconds=seconds,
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
        held_out = None
        summary_path = os.path.join(out, "summary.json")
        if native and os.path.exists(summary_path):
            with open(summary_path, encoding="utf-8") as f:
                summary = json.load(f)
            spent = summary["episodes"] + summary["validation_episodes"]
            if curve and spent != curve[-1]["episodes"]:
                raise RuntimeError(f"{env_id}: the run spent {spent} episodes, its curve counts {curve[-1]['episodes']}")
            held_out = summary.get("champion_held_out")
    solved_at = None
    if solved is not None:
        solved_at = next((c["episodes"] for c in curve if c["best"] >= solved), None)
    settings = {
        "subnodes": subnodes,
        "population": population,
        "episodes_per_evaluation": episodes,
        "generations": generations,
        "shared_seeds": bool(params.get("shared_seeds", True)),
        "stop_at": None,
        "everything_else": "gnprl defaults (config.toml in the champion)",
    }
    if params:
        settings["tuned"] = dict(sorted(params.items()))
    if seconds is not None:
        settings["seconds"] = seconds
    return {
        "champion": champion,
        "curve": curve,
        "episodes": curve[-1]["episodes"] if curve else 0,
        "solved_at": solved_at,
        "settings": settings,
        # The champion's own held-out mean (validation episodes), when it was validated.
        "validation": held_out,
    }


class Player:
    """The champion as a policy, tested in ``mode`` (``gnprl gym test --mode``)."""

    def __init__(self, champion: dict, env_id: str, mode: str = "adapting") -> None:
        missing = [name for name in _FILES if name not in champion]
        if missing:
            raise ValueError(f"champion: no {', '.join(missing)} in a GNP-RL champion")
        # Removed when the player is garbage-collected.
        self._files = tempfile.TemporaryDirectory(prefix="gnprl-champion-")
        self._dir = self._files.name
        _orphans.remove_if_orphaned(self._dir)
        for name in _FILES:
            with open(os.path.join(self._dir, name), "w", encoding="utf-8") as f:
                f.write(champion[name])
        self._best = os.path.join(self._dir, "best.json")
        self.mode = mode
        self.env_id = env_id

    def play(self, env: Any, seed: int) -> float:
        program = GymProgram(_gnprl.GymPolicy.load(self._best), env)
        program.mode = self.mode
        program.reset(seed)
        obs, _ = env.reset(seed=seed)
        total = 0.0
        while True:
            obs, reward, terminated, truncated, _ = env.step(program.act(obs))
            total += float(reward)
            program.reward(reward, terminated, truncated)
            if terminated or truncated:
                return total


def player(champion: dict, env_id: str, mode: str = "adapting") -> Player:
    return Player(champion, env_id, mode)
