"""The benchmark study: does GNP-RL adapt better than the tools a researcher would pick instead?

SGNP and GNP-RL with 2, 3 and 4 subnodes (this library) against fracnetics, NEAT
(neat-python) and CMA-ES on a linear policy (cma), on CartPole-v1, MountainCar-v0, Acrobot-v1
and LunarLander-v3, with the same budget of training episodes per run (and, on a second
track, of wall-clock seconds), every method tuned the same way, then each run's
champion tested on unseen seeds through Gymnasium's own environments, under observation faults
and under changed dynamics. ``python -m gnprl.study run`` trains and tests everything and
writes the report; ``python -m gnprl.study report`` regenerates every table, figure and CSV
from the committed runs (champions, curves, times) without training.

What lives where:

* :data:`METHODS`, :data:`SIZES` — the methods and the size of each environment's study.
* :func:`train_all` — the training runs of both budget tracks, in worker processes, each
  written as soon as it ends (``runs/ENV/METHOD/seed-N.json`` for equal episodes,
  ``runs-seconds/...`` for equal wall-clock seconds: the champion, its training curve,
  episodes, seconds, the settings), so an interrupted study resumes where it stopped.
* :mod:`gnprl.study.tune` — ``python -m gnprl.study tune``: Optuna over each method's own
  settings, the same trials for every method, each budget track tuned at its own budget; its
  ``tuning/tuned.json`` (``tuning/seconds/tuned.json``) gives the settings the episodes
  (seconds) track's runs train with.
* :func:`evaluate_all` — every champion's tests (:mod:`gnprl.study.evaluate`).
* :mod:`gnprl.study.report` — the statistics, tables, figures and ``report.md``.
* one module per method behind the interface of ``INTERFACE.md``: :mod:`.gnprl_method`,
  :mod:`.fracnetics_peer`, :mod:`.neat_peer`, :mod:`.cma_peer`.

Invariants: every number is deterministic for the runs' seeds whatever the number of workers
(each run and each test depends on nothing but its own arguments: every random stream is
seeded by the run or the episode, and a worker process reused by a later job carries nothing
into it); the wall-clock seconds are measured, one core per run (``RAYON_NUM_THREADS=1`` in the
workers), and are committed as inputs, never regenerated. A stored run must match the plan (its
budget, its seed among the plan's runs) or the study refuses it. Files are written atomically.
A worker ends within a second of the study's death (``gnprl._orphans``), never mid-write.
"""

from __future__ import annotations

import importlib
import json
import multiprocessing
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, Callable, Optional

from .. import _orphans
from .envs import training_env


@dataclass(frozen=True)
class Method:
    key: str
    label: str
    module: str
    options: tuple = ()
    #: How its champions are tested: the first mode's rows carry the method's key, each other
    #: mode's ``KEY-MODE`` (GNP-RL: *adapting*, *adapting greedy*, *frozen greedy*; a peer's
    #: champion is a fixed policy).
    modes: tuple = ("fixed",)


#: GNP-RL's test modes (``gnprl gym test --mode``): Sarsa on with ε as trained, Sarsa on with
#: ε 0, Sarsa off with ε 0.
GNP_MODES = ("adapting", "adapting-greedy", "frozen-greedy")


METHODS = (
    Method("sgnp", "SGNP", "gnprl_method", (("subnodes", 1),), ("adapting",)),
    Method("gnp-rl-2", "GNP-RL (2 subnodes)", "gnprl_method", (("subnodes", 2),), GNP_MODES),
    Method("gnp-rl-3", "GNP-RL (3 subnodes)", "gnprl_method", (("subnodes", 3),), GNP_MODES),
    Method("gnp-rl-4", "GNP-RL (4 subnodes)", "gnprl_method", (("subnodes", 4),), GNP_MODES),
    Method("fracnetics", "fracnetics", "fracnetics_peer"),
    Method("neat", "NEAT (neat-python)", "neat_peer"),
    Method("cma-es", "CMA-ES (linear policy)", "cma_peer"),
)
METHOD_BY_KEY = {m.key: m for m in METHODS}
#: The method the claims speak of as "GNP-RL": the library's default number of subnodes, fixed
#: before the study ran.
GNP_RL = "gnp-rl-2"

#: The two budget tracks: equal training episodes, and equal wall-clock seconds on the same
#: machine (one core per run, every method alike).
TRACKS = ("episodes", "seconds")
#: On the seconds track a run may use at most this many times the episodes track's budget (a
#: cap a fast method on a fast environment would otherwise not have).
SECONDS_TRACK_EPISODE_CAP = 100


def variant(label: str) -> tuple:
    """``(method key, test mode)`` of an evaluation row's method label (``gnp-rl-2``,
    ``gnp-rl-2-frozen-greedy``, ``neat``); a ValueError for a label no method has."""
    for m in METHODS:
        if label == m.key:
            return m.key, m.modes[0]
        for mode in m.modes[1:]:
            if label == f"{m.key}-{mode}":
                return m.key, mode
    raise ValueError(f"method: {label!r} is no method's test ({', '.join(METHOD_BY_KEY)})")


def variant_label(key: str, mode: str) -> str:
    return key if mode == METHOD_BY_KEY[key].modes[0] else f"{key}-{mode}"


@dataclass(frozen=True)
class EnvPlan:
    env: str
    #: Training episodes per run, the same for every method.
    budget: int
    #: Gymnasium's solved return (None: no threshold).
    solved: Optional[float]
    test_episodes: int
    #: Seeds per fault and per dynamics condition.
    fault_episodes: int
    #: The seconds track's wall-clock budget per run.
    seconds: float = 10.0

    def __post_init__(self) -> None:
        from .envs import DYNAMICS

        if self.env not in DYNAMICS:
            raise ValueError(f"env: {self.env!r} has no dynamics conditions (gnprl.study.envs.DYNAMICS)")
        if self.budget < 1:
            raise ValueError(f"budget: {self.budget} is not a number of episodes >= 1")
        if not self.seconds > 0:
            raise ValueError(f"seconds: {self.seconds} is not a number of seconds > 0")
        if not 1 <= self.fault_episodes <= self.test_episodes:
            raise ValueError(
                f"fault_episodes: {self.fault_episodes} is not between 1 and test_episodes "
                f"({self.test_episodes}): faults replay the first test seeds"
            )


@dataclass(frozen=True)
class Size:
    runs: int
    envs: tuple
    #: ``python -m gnprl.study tune``: trials per method and environment, and the episodes
    #: (seeds ``TUNING_TEST_SEED`` on) that score a trial's champion.
    tune_trials: int = 12
    tune_episodes: int = 30
    #: Training runs (on their own seeds) whose mean score is a tuning trial's score: more
    #: than one, so that the best trial is less of a lucky draw (docs/guide/study.md).
    tune_runs_per_trial: int = 1


SIZES = {
    # Budgets: what a run of the slowest peer costs on 2 cores, so that the whole study (every
    # method, 10 runs) trains and tests in about an hour. LunarLander's is small because its
    # Box2D step costs about 115 µs in Python and it has no native copy: 4,000 episodes buy
    # NEAT's example 5 generations.
    # Seconds: what the fastest peer (fracnetics) spends on about half the episodes track's
    # budget, 5 s on the classic tasks and 20 s on LunarLander; tuning: 8 trials per method
    # and environment (about 30 minutes on 2 cores).
    "full": Size(
        runs=10,
        envs=(
            EnvPlan("CartPole-v1", 20_000, 475.0, 100, 30, 5.0),
            EnvPlan("MountainCar-v0", 20_000, -110.0, 100, 30, 5.0),
            EnvPlan("Acrobot-v1", 10_000, -100.0, 100, 30, 5.0),
            EnvPlan("LunarLander-v3", 4_000, 200.0, 100, 10, 20.0),
        ),
        tune_trials=8,
        tune_episodes=30,
        # A pilot on the seconds track (CartPole-v1, Acrobot-v1; docs/guide/study.md): with 3
        # runs per trial every method's tuned test mean rose, GNP-RL's most.
        tune_runs_per_trial=3,
    ),
    # What CI runs: every method, environment and test, a few episodes each; 800 episodes
    # buy NEAT's example one generation (150 genomes x 5 episodes).
    "tiny": Size(
        runs=2,
        envs=(
            EnvPlan("CartPole-v1", 800, 475.0, 3, 2, 0.5),
            EnvPlan("MountainCar-v0", 800, -110.0, 3, 2, 0.5),
            EnvPlan("Acrobot-v1", 800, -100.0, 3, 2, 0.5),
            EnvPlan("LunarLander-v3", 800, 200.0, 3, 2, 0.5),
        ),
        tune_trials=2,
        tune_episodes=2,
        tune_runs_per_trial=1,
    ),
}


class StudyError(RuntimeError):
    """A run or a test of the study failed; the message names it."""


#: The pip package each peer's adapter needs.
PEER_PACKAGES = {"fracnetics_peer": "fracnetics", "neat_peer": "neat-python", "cma_peer": "cma"}


def method_module(method: Method):
    try:
        return importlib.import_module(f"{__name__}.{method.module}")
    except ImportError as e:
        package = PEER_PACKAGES.get(method.module)
        if package is None:
            raise
        raise StudyError(
            f"{method.key}: the peer {package} is not installed here ({e}); "
            "pip install -r python/requirements-study.txt"
        ) from e


def runs_dir(out: str, track: str = "episodes") -> str:
    if track not in TRACKS:
        raise ValueError(f"track: {track!r} is not one of {', '.join(TRACKS)}")
    return os.path.join(out, "runs" if track == "episodes" else f"runs-{track}")


def run_path(out: str, env: str, method: str, seed: int, track: str = "episodes") -> str:
    return os.path.join(runs_dir(out, track), env, method, f"seed-{seed}.json")


def tuned_settings(out: str, track: str = "episodes") -> dict:
    """``{(env, method): params}`` from ``track``'s ``tuned.json`` (``python -m gnprl.study
    tune``: ``out/tuning/tuned.json`` for the episodes track, ``out/tuning/seconds/tuned.json``
    for the seconds track); empty without it: every method then runs its own documented
    settings on that track."""
    from .tune import tuned_path

    path = tuned_path(out, track)
    if not os.path.exists(path):
        return {}
    try:
        with open(path, encoding="utf-8") as f:
            table = json.load(f)
    except (OSError, ValueError) as e:
        raise StudyError(f"{path}: not a tuning result ({e})") from e
    return {(env, key): dict(entry["params"]) for env, methods in table.items() for key, entry in methods.items()}


def write_atomic(path: str, text: str) -> None:
    """Writes ``text`` to ``path`` through a temporary file in the same directory."""
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with _orphans.writing():
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path) or ".", prefix=".tmp-")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise


def _train_job(env: EnvPlan, method_key: str, seed: int, out: str, track: str = "episodes",
               params: Optional[dict] = None) -> dict:
    record = train_one(env, method_key, seed, track, params or {})
    write_atomic(run_path(out, env.env, method_key, seed, track), json.dumps(record, separators=(",", ":")) + "\n")
    return {k: record[k] for k in ("env", "method", "seed", "episodes", "seconds", "solved_at")} | {
        "best": record["curve"][-1]["best"] if record["curve"] else None
    }


def train_one(env: EnvPlan, method_key: str, seed: int, track: str = "episodes",
              params: Optional[dict] = None) -> dict:
    """One run's record (what ``runs/ENV/METHOD/seed-N.json`` holds): ``method_key`` on
    ``env`` with ``params`` (its tuned settings; empty: its own) on the budget of ``track``."""
    method = METHOD_BY_KEY[method_key]
    params = dict(params or {})
    budget = env.budget if track == "episodes" else env.budget * SECONDS_TRACK_EPISODE_CAP
    seconds_budget = env.seconds if track == "seconds" else None
    module = method_module(method)
    resets: list = []

    def make_env():
        # Every training episode's reset is timed, so that each point of a peer's curve gets
        # the seconds by which its episodes had been played; counting them also checks the
        # adapter's episode count. Only `reset` is replaced: a step costs what it did.
        made = training_env(env.env)()
        reset = made.reset

        def timed_reset(*args: Any, **kwargs: Any) -> Any:
            resets.append(time.perf_counter())
            return reset(*args, **kwargs)

        made.reset = timed_reset
        return made

    started = time.perf_counter()
    extra = {}
    if params:
        extra["params"] = params
    if seconds_budget is not None:
        extra["seconds"] = seconds_budget
    result = module.train(env.env, make_env, budget, seed, env.solved, **dict(method.options), **extra)
    ended = time.perf_counter()
    seconds = ended - started
    if resets:
        # (GNP-RL on a native environment steps none of these, and times its own generations.)
        if len(resets) != result["episodes"]:
            raise RuntimeError(
                f"{method_key} on {env.env}: {len(resets)} training episodes were played, "
                f"{result['episodes']} counted"
            )
    if method.module != "gnprl_method":
        for point in result["curve"]:
            # The episodes of this point were over when the next one began (or training ended).
            e = point["episodes"]
            point["seconds"] = round((resets[e] if e < len(resets) else ended) - started, 3)
    seconds_to_solve = next(
        (p.get("seconds") for p in result["curve"] if p["episodes"] == result["solved_at"]), None
    )
    if result["episodes"] > budget:
        raise RuntimeError(
            f"{method_key} on {env.env}: {result['episodes']} episodes exceed the budget {budget}"
        )
    record = {
        "env": env.env,
        "method": method_key,
        "seed": seed,
        "budget": env.budget,
        "episodes": result["episodes"],
        "seconds": round(seconds, 3),
        "solved_at": result["solved_at"],
        "seconds_to_solve": seconds_to_solve,
        "settings": result["settings"],
        "settings_source": module.SETTINGS_SOURCE,
        "curve": result["curve"],
        "champion": result["champion"],
    }
    # Written only where they say something, so that the runs trained before the keys existed
    # (the episodes track, each method's own settings) read as they were written.
    if track != "episodes":
        record["track"] = track
        record["seconds_budget"] = seconds_budget
    if params:
        record["params"] = params
    if result.get("validation") is not None:
        record["validation"] = result["validation"]
    return record


def _pool(workers: int) -> ProcessPoolExecutor:
    # One core per run, so that the seconds compare methods; spawn, because forking a process
    # whose Rayon pool already has threads can deadlock.
    os.environ["RAYON_NUM_THREADS"] = "1"
    os.environ["OMP_NUM_THREADS"] = "1"
    # Each worker ends within a second of this process's death (no orphan trains on).
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_orphans.watch_parent,
        initargs=(os.getpid(),),
    )


def _cost(env: str) -> int:
    # Longest jobs first, so that two workers finish together.
    return {"LunarLander-v3": 0, "Acrobot-v1": 1, "MountainCar-v0": 2}.get(env, 3)


def train_all(out: str, size: str = "full", workers: int = 2, methods: Optional[list] = None,
              log: Callable[[str], Any] = print, tracks: tuple = TRACKS,
              envs: Optional[list] = None) -> None:
    """Trains every run of ``size`` on ``tracks`` that ``out`` does not already hold, each with
    the settings tuned on its track (:func:`tuned_settings`; a method without any runs its
    own). Refuses to add runs beside stored ones of the same method, environment and track
    trained with other settings."""
    from .tune import tuned_path

    plan = SIZES[size]
    keys = methods or [m.key for m in METHODS]
    tuned = {track: tuned_settings(out, track) for track in tracks}
    jobs = []
    for track in tracks:
        stored = read_runs(out, size, track)  # refuses stored runs of another plan
        for r in stored:
            want = tuned[track].get((r["env"], r["method"]), {})
            if r.get("params", {}) != want and r["method"] in keys:
                raise StudyError(
                    f"{run_path(out, r['env'], r['method'], r['seed'], track)}: trained with the "
                    f"settings {r.get('params', {})}, and {tuned_path(out, track)} now gives {want}: "
                    "the runs of one method must share their settings; move the old runs away "
                    "(or use another --out) and train them again"
                )
        jobs += [
            (env, key, seed, track)
            for env in sorted(plan.envs, key=lambda e: _cost(e.env))
            if envs is None or env.env in envs
            for key in keys
            for seed in range(1, plan.runs + 1)
            if not os.path.exists(run_path(out, env.env, key, seed, track))
        ]
    if not jobs:
        log("training: every run is done already")
        return
    log(f"training: {len(jobs)} runs on {workers} workers")
    started = time.perf_counter()
    with _pool(workers) as pool:
        futures = {
            pool.submit(_train_job, env, key, seed, out, track, tuned[track].get((env.env, key), {})):
            (env.env, key, seed, track)
            for env, key, seed, track in jobs
        }
        for done, future in enumerate(as_completed(futures), 1):
            env, key, seed, track = futures[future]
            try:
                r = future.result()
            except Exception as e:
                # Name the run, now rather than after the queue; the runs finished so far are on
                # disk and are not trained again.
                pool.shutdown(wait=False, cancel_futures=True)
                raise StudyError(f"{env} {key} seed {seed} ({track} track): {type(e).__name__}: {e}") from e
            solved = "" if r["solved_at"] is None else f", solved at {r['solved_at']:,} episodes"
            log(
                f"[{done}/{len(jobs)}, {time.perf_counter() - started:.0f} s] {env} {key} seed {seed} "
                f"({track}): {r['seconds']:.1f} s, {r['episodes']:,} episodes, last best {r['best']}{solved}"
            )


def read_runs(out: str, size: Optional[str] = None, track: str = "episodes") -> list:
    """Every run record of ``track`` under ``out``, in a fixed order; with ``size``, each
    checked against that plan (its environment, method, seed and budget), a mismatch a
    ``StudyError``."""
    records = []
    root = runs_dir(out, track)
    plan = None if size is None else {e.env: e for e in SIZES[size].envs}
    runs = None if size is None else SIZES[size].runs
    for env in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        if not os.path.isdir(os.path.join(root, env)):
            continue
        for method in sorted(os.listdir(os.path.join(root, env))):
            directory = os.path.join(root, env, method)
            if not os.path.isdir(directory):
                continue
            for name in sorted(os.listdir(directory), key=lambda n: (len(n), n)):
                if not (name.startswith("seed-") and name.endswith(".json")):
                    continue
                path = os.path.join(directory, name)
                try:
                    with open(path, encoding="utf-8") as f:
                        record = json.load(f)
                except (OSError, ValueError) as e:
                    raise StudyError(f"{path}: not a run record ({e})") from e
                where = (record.get("env"), record.get("method"), f"seed-{record.get('seed')}.json")
                if where != (env, method, name):
                    raise StudyError(f"{path}: holds the run {where[0]} {where[1]} {where[2]}, not its path's")
                if method not in METHOD_BY_KEY:
                    raise StudyError(f"{path}: {method!r} is not a method of the study ({', '.join(METHOD_BY_KEY)})")
                if record.get("track", "episodes") != track:
                    raise StudyError(f"{path}: a run of the {record.get('track')} track under the {track} track's runs")
                if plan is not None:
                    if env not in plan:
                        raise StudyError(f"{path}: {env} is not an environment of the {size} study")
                    same = record.get("budget") == plan[env].budget and (
                        track == "episodes" or record.get("seconds_budget") == plan[env].seconds
                    )
                    if not same or not 1 <= record["seed"] <= runs:
                        raise StudyError(
                            f"{path}: a run of another plan (budget {record.get('budget')}, seconds "
                            f"{record.get('seconds_budget')}, seed {record['seed']}); the {size} study "
                            f"has {plan[env].budget} episodes, {plan[env].seconds} s on the seconds "
                            f"track and seeds 1 to {runs}: use another --out"
                        )
                records.append(record)
    return records


def _chance_job(env: str, seeds: list) -> list:
    from .evaluate import random_returns

    return random_returns(env, seeds)


def _evaluate_job(env: EnvPlan, method_key: str, seed: int, out: str, mode: str, chance: list,
                  track: str = "episodes") -> list:
    from .evaluate import evaluate

    with open(run_path(out, env.env, method_key, seed, track), encoding="utf-8") as f:
        record = json.load(f)
    module = method_module(METHOD_BY_KEY[method_key])
    if METHOD_BY_KEY[method_key].module == "gnprl_method":
        make = lambda: module.player(record["champion"], env.env, mode=mode)  # noqa: E731
    else:
        make = lambda: module.player(record["champion"], env.env)  # noqa: E731
    rows = evaluate(
        make,
        env.env,
        test_episodes=env.test_episodes,
        fault_episodes=env.fault_episodes,
        solved=env.solved,
        chance=chance,
        # The seconds track asks only how well each method learns the task in that time; the
        # claims about faults are the episodes track's.
        faults=track == "episodes",
    )
    label = variant_label(method_key, mode)
    return [{"track": track, "env": env.env, "method": label, "seed": seed} | row for row in rows]


def evaluate_all(out: str, size: str = "full", workers: int = 2, records: Optional[list] = None,
                 log: Callable[[str], Any] = print) -> tuple:
    """Every champion's test rows (both tracks) and each environment's chance returns, in a
    fixed order (``records``: the runs of every track, if the caller has read them already)."""
    from .evaluate import TEST_SEED

    plan = SIZES[size]
    if records is None:
        records = read_all_runs(out, size)
    envs = {e.env: e for e in plan.envs}
    started = time.perf_counter()
    with _pool(workers) as pool:
        chance_futures = {
            e.env: pool.submit(_chance_job, e.env, [TEST_SEED + i for i in range(e.fault_episodes)])
            for e in plan.envs
        }
        chance = {env: f.result() for env, f in chance_futures.items()}
        jobs = []
        order = {t: i for i, t in enumerate(TRACKS)}
        for r in sorted(records, key=lambda r: (order[r.get("track", "episodes")], _cost(r["env"]), r["env"],
                                                r["method"], r["seed"])):
            if r["env"] not in envs:
                continue
            for mode in METHOD_BY_KEY[r["method"]].modes:
                jobs.append((envs[r["env"]], r["method"], r["seed"], mode, r.get("track", "episodes")))
        futures = [pool.submit(_evaluate_job, e, k, s, out, m, chance[e.env], t) for e, k, s, m, t in jobs]
        results = []
        for i, future in enumerate(futures, 1):
            try:
                results.append(future.result())
            except Exception as e:
                pool.shutdown(wait=False, cancel_futures=True)
                env, key, seed, mode, track = jobs[i - 1]
                raise StudyError(
                    f"testing {env.env} {key} seed {seed} ({track} track, mode {mode}): {type(e).__name__}: {e}"
                ) from e
            if i % 10 == 0 or i == len(futures):
                log(f"testing: {i}/{len(futures)} champions, {time.perf_counter() - started:.0f} s")
    rows = [row for block in results for row in block]
    return rows, chance


def read_all_runs(out: str, size: Optional[str] = None) -> list:
    """The runs of every track, the episodes track's first."""
    return [r for track in TRACKS for r in read_runs(out, size, track)]
