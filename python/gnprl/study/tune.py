"""``python -m gnprl.study tune``: every method's own settings tuned with Optuna, the same way.

For each environment and method of the study: an Optuna study (TPE, sampler seed
:data:`SAMPLER_SEED`, :data:`Size.tune_trials` trials, the first third drawn at random) over
the method's ``space(trial, env_id)`` (its own settings: GNP-RL's population, episodes per
evaluation, seeds, ε, α, γ, thresholds, mutation rate and selection; NEAT's population,
speciation and mutation; CMA-ES' σ0, population and episodes; fracnetics' population and
operators). Each budget track is tuned on its own: a trial is one training run at the
study's budget of that track (its episodes, or its seconds) on the tuning seed
``TUNING_SEED + trial``, never a study seed, and its score is the champion's mean
return over ``tune_episodes`` episodes on seeds ``TUNING_TEST_SEED + i``, through Gymnasium's
own environment: disjoint from the seeds of training (below 1,000,000), of the study's test
(1,000,000 on), of validation (2,000,000 on) and of confirmation (3,000,000 on). Nothing is
tuned on a test seed. With ``--runs-per-trial K`` (default: the size's
:data:`Size.tune_runs_per_trial`, 3 at full size) a trial's score is the mean of K such runs
on seeds ``TUNING_SEED + trial + 1000 j``, so that the best trial is less of a lucky draw (the
winner's curse the report's tuning tables show). Trial 0 of every study is the method's own
settings, those it runs with untuned (each module's ``documented(env_id)``, enqueued in
Optuna): the tuning can only keep them or find a trial that scored better, for every method
alike.

What it writes, under ``OUT/tuning/`` for the episodes track and ``OUT/tuning/seconds/`` for
the seconds track: ``ENV/METHOD.csv``, one row per trial (its seed, score, seconds, settings,
and the error of a trial that could not run), written when the method's study ends;
``tuned.json``, the best trial's settings of every (environment, method) done so far, which
:func:`gnprl.study.train_all` trains that track's runs with. An interrupted tuning starts again
at the first (track, environment, method) without a log; a finished one is never run again.

Invariant: on the episodes track every number is deterministic for the plan (TPE is seeded and
its trials run one after another; each trial's run depends only on its settings and seed),
whatever the number of workers; the seconds are measured and are not. On the seconds track a
trial trains for as many generations as its seconds buy on the machine, so its score, and
therefore which settings win, reproduce only on the same machine under the same load.
"""

from __future__ import annotations

import csv
import io
import json
import os
import time
from typing import Any, Callable, Optional

from . import (
    METHOD_BY_KEY,
    METHODS,
    SIZES,
    TRACKS,
    StudyError,
    _cost,
    _pool,
    method_module,
    train_one,
    write_atomic,
)

SAMPLER_SEED = 2026
#: Trial ``t``'s training seed; the study's seeds are 1 to its runs.
TUNING_SEED = 1001
#: The first seed of the episodes that score a trial's champion.
TUNING_TEST_SEED = 5_000_000
CSV_FIELDS = ["trial", "seed", "score", "seconds", "params", "error"]


def tuning_dir(out: str, track: str = "episodes") -> str:
    """``OUT/tuning`` for the episodes track, ``OUT/tuning/seconds`` for the seconds track."""
    if track not in TRACKS:
        raise ValueError(f"track: {track!r} is not one of {', '.join(TRACKS)}")
    root = os.path.join(out, "tuning")
    return root if track == "episodes" else os.path.join(root, track)


def log_path(out: str, env: str, method: str, track: str = "episodes") -> str:
    return os.path.join(tuning_dir(out, track), env, f"{method}.csv")


def score(record: dict, env_id: str, episodes: int) -> float:
    """The mean return of a run's champion over the tuning episodes (adapting, for GNP-RL)."""
    from .envs import test_env

    module = method_module(METHOD_BY_KEY[record["method"]])
    player = module.player(record["champion"], env_id)
    env = test_env(env_id)
    try:
        returns = [player.play(env, TUNING_TEST_SEED + i) for i in range(episodes)]
    finally:
        env.close()
    return float(sum(returns) / len(returns))


#: Seed ``j`` of a trial scored on several runs: ``TUNING_SEED + trial + TRIAL_SEED_STRIDE * j``
#: (``j = 0`` is the one-run trial's seed).
TRIAL_SEED_STRIDE = 1000


def trial_seeds(trial: int, runs: int) -> list:
    """The training seeds of trial ``trial`` scored on ``runs`` runs."""
    return [TUNING_SEED + trial + TRIAL_SEED_STRIDE * j for j in range(runs)]


def _tune_job(size: str, env_id: str, method_key: str, out: str, track: str = "episodes",
              runs_per_trial: int = 1) -> Optional[dict]:
    """One (environment, method)'s Optuna study on ``track``'s budget, each trial the mean
    score of ``runs_per_trial`` runs on their own seeds; writes its log and returns its best
    trial."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    plan = SIZES[size]
    env = next(e for e in plan.envs if e.env == env_id)
    module = method_module(METHOD_BY_KEY[method_key])
    sampler = optuna.samplers.TPESampler(seed=SAMPLER_SEED, n_startup_trials=max(1, plan.tune_trials // 3))
    study = optuna.create_study(direction="maximize", sampler=sampler)
    # Trial 0: the method's own settings (module docs), a starting point every method gets.
    study.enqueue_trial(module.documented(env_id))
    rows = []

    def objective(trial: Any) -> float:
        params = module.space(trial, env_id)
        seeds = trial_seeds(trial.number, runs_per_trial)
        started = time.perf_counter()
        records, error = [], ""
        try:
            records = [train_one(env, method_key, seed, track, params) for seed in seeds]
        except (ValueError, RuntimeError) as e:
            # Settings whose first generation does not fit in the budget (ValueError "budget:
            # ..."), or that the method's own library cannot run (neat-python 2.0.0 raises
            # "Internal error adjusting spawn counts" for some populations and species sizes):
            # a trial that counts (every method gets the same number), scores nothing, and
            # keeps its error in the log.
            if isinstance(e, ValueError) and not str(e).startswith("budget:"):
                raise
            error = f"{type(e).__name__}: {e}"
        value = "" if not records else (
            sum(score(r, env_id, plan.tune_episodes) for r in records) / len(records))
        # One run: its seed; several: their seeds joined by "+".
        seed = seeds[0] if runs_per_trial == 1 else "+".join(map(str, seeds))
        rows.append({"trial": trial.number, "seed": seed, "score": value,
                     "seconds": round(time.perf_counter() - started, 3),
                     "params": json.dumps(params, sort_keys=True), "error": error})
        if error:
            raise optuna.TrialPruned(error)
        return value

    study.optimize(objective, n_trials=plan.tune_trials)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})
    write_atomic(log_path(out, env_id, method_key, track), buf.getvalue())
    return best_of(rows)


def best_of(rows: list) -> Optional[dict]:
    """The best trial of a log (the first of equal scores, as Optuna's ``best_trial``); None
    when no trial's settings fit the budget."""
    scored = [r for r in rows if r["score"] not in ("", None)]
    if not scored:
        return None
    best = max(scored, key=lambda r: (float(r["score"]), -int(r["trial"])))
    # A several-run trial's seed field is its seeds joined by "+".
    runs = len(str(best["seed"]).split("+"))
    return {"params": json.loads(best["params"]), "score": float(best["score"]),
            "trial": int(best["trial"]), "trials": len(rows), "runs_per_trial": runs}


def read_log(out: str, env: str, method: str, track: str = "episodes") -> Optional[list]:
    path = log_path(out, env, method, track)
    if not os.path.exists(path):
        return None
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def write_tuned(out: str, size: str, track: str = "episodes") -> dict:
    """``track``'s ``tuned.json`` from its logs: the best trial of every (environment, method)
    tuned."""
    table: dict = {}
    for env in SIZES[size].envs:
        for m in METHODS:
            rows = read_log(out, env.env, m.key, track)
            best = best_of(rows) if rows else None
            if best is not None:
                table.setdefault(env.env, {})[m.key] = best
    write_atomic(tuned_path(out, track), json.dumps(table, indent=1, sort_keys=True) + "\n")
    return table


def tuned_path(out: str, track: str = "episodes") -> str:
    return os.path.join(tuning_dir(out, track), "tuned.json")


def tune_all(out: str, size: str = "full", workers: int = 2, methods: Optional[list] = None,
             envs: Optional[list] = None, log: Callable[[str], Any] = print,
             tracks: tuple = TRACKS, runs_per_trial: Optional[int] = None) -> dict:
    """Tunes every (track, environment, method) of ``size`` without a log under
    ``out/tuning``, each trial scored on ``runs_per_trial`` runs (None: the size's); returns
    ``{track: tuned.json's table}``."""
    if runs_per_trial is None:
        runs_per_trial = SIZES[size].tune_runs_per_trial
    if isinstance(runs_per_trial, bool) or not isinstance(runs_per_trial, int) or runs_per_trial < 1:
        raise ValueError(f"runs_per_trial: {runs_per_trial!r} is not a number of runs >= 1")
    plan = SIZES[size]
    keys = methods or [m.key for m in METHODS]
    chosen = [e for e in plan.envs if envs is None or e.env in envs]
    jobs = [
        (track, e.env, key)
        for track in tracks
        for e in sorted(chosen, key=lambda e: _cost(e.env))
        for key in keys
        if read_log(out, e.env, key, track) is None
    ]
    if not jobs:
        log("tuning: every method is tuned already")
        return {t: write_tuned(out, size, t) for t in tracks}
    log(f"tuning: {len(jobs)} (track, environment, method) studies of {plan.tune_trials} trials on {workers} workers")
    started = time.perf_counter()
    from concurrent.futures import as_completed

    with _pool(workers) as pool:
        futures = {pool.submit(_tune_job, size, env, key, out, track, runs_per_trial): (track, env, key)
                   for track, env, key in jobs}
        for done, future in enumerate(as_completed(futures), 1):
            track, env, key = futures[future]
            try:
                best = future.result()
            except Exception as e:
                pool.shutdown(wait=False, cancel_futures=True)
                raise StudyError(f"tuning {env} {key} ({track} track): {type(e).__name__}: {e}") from e
            write_tuned(out, size, track)
            found = "no trial fitted the budget" if best is None else (
                f"best score {best['score']:.2f} (trial {best['trial']}) with {best['params']}")
            log(f"[{done}/{len(jobs)}, {time.perf_counter() - started:.0f} s] {env} {key} ({track}): {found}")
    return {t: write_tuned(out, size, t) for t in tracks}
