"""``report.md``: the study's tables, goals, tuning, protocol and settings as Markdown, from the
runs, the summary rows, the claims and the tuning logs (:func:`markdown`), and ``settings.json``
(:func:`settings_json`).

Invariant: a pure function of its inputs (the versions aside): the same runs and test rows give
the same bytes.
"""

from __future__ import annotations

import json
import math
from typing import Any, Optional

import numpy as np

from . import GNP_RL, METHOD_BY_KEY, METHODS, SIZES, TRACKS, method_module, variant, variant_label
from .common import A12_RESAMPLES, label, versions


def _n(value: Any, digits: int = 1) -> str:
    if value is None or value == "" or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float):
        return f"{value:,.{digits}f}"
    return str(value)


def read_tuning(out: str, size: str, track: str = "episodes") -> dict:
    """``{(env, method): (trial rows, best)}`` of ``track``'s tuning logs (empty if never tuned)."""
    from .tune import best_of, read_log

    found = {}
    for env in SIZES[size].envs:
        for m in METHODS:
            rows = read_log(out, env.env, m.key, track)
            best = best_of(rows) if rows else None
            if best is not None:
                found[(env.env, m.key)] = (rows, best)
    return found


def _summary_table(summary: list, track: str) -> list:
    # Each method's first test mode (GNP-RL: adapting); the others have a table of their own.
    rows = [s for s in summary if s["budget_track"] == track and variant(s["method"])[0] == s["method"]]
    if track == "episodes":
        lines = [
            "| env | method | test | test ≥ solved | validation (≥ solved) | faults | kept (faults) | kept (dynamics) | a training evaluation ≥ solved | episodes to it | seconds to it | seconds per run | × GNP-RL |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for s in rows:
            lines.append(
                f"| {s['env']} | {label(s['method'])} | {_n(s['test_mean'])} ± {_n(s['test_sd'])} | "
                f"{s['test_solved']}/{s['runs']} | {_validation(s)} | "
                f"{_n(s['fault_return'])} | {_n(s['fault_share'], 2)} | {_n(s['dynamics_share'], 2)} | "
                f"{s['reached_solved']}/{s['runs']} | {_n(s['episodes_to_solve'], 0)} | {_n(s['seconds_to_solve'], 2)} | {_n(s['seconds'], 2)} | "
                f"{_n(s['time_ratio'], 2)} |"
            )
        return lines
    lines = [
        "| env | method | test | test ≥ solved | validation (≥ solved) | episodes per run (median) | seconds per run |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in rows:
        lines.append(
            f"| {s['env']} | {label(s['method'])} | {_n(s['test_mean'])} ± {_n(s['test_sd'])} | "
            f"{s['test_solved']}/{s['runs']} | {_validation(s)} | {_n(s['episodes_median'], 0)} | {_n(s['seconds'], 2)} |"
        )
    return lines


def _validation(s: dict) -> str:
    if isinstance(s["validation_mean"], float) and math.isnan(s["validation_mean"]):
        return "–"
    return f"{_n(s['validation_mean'])} ({s['validation_solved']})"


#: The goals the study is measured against (GNP-RL: the best of 2-4 subnodes, *adapting*, the
#: episodes track unless said).
GOALS_TEXT = (
    "GNP-RL is its best subnode count of 2-4 (by champions solved, then mean), *adapting*, the "
    "episodes track unless said. Where a goal is missed, `diagnosis.md` (written by `gnprl gym "
    "diagnose`) gives the cause it found for subnodes > 1: ε-greedy exploration in training, "
    "which the runs of {explore} of the {cells} (environment, GNP-RL or SGNP) cells still use "
    "(ε {eps}); and the validated champions' validation ran on {validation} episodes, what the "
    "tuned settings chose within the budget."
)


def _goals(summary: list, records: list, by_track: dict, plans: dict) -> list:
    cells = {(s["budget_track"], s["env"], s["method"]): s for s in summary}
    gnp = ("gnp-rl-2", "gnp-rl-3", "gnp-rl-4")
    peers = ("sgnp", "fracnetics", "neat", "cma-es")

    def best(track: str, env: str) -> Optional[dict]:
        found = [cells[(track, env, k)] for k in gnp if (track, env, k) in cells]
        return max(found, key=lambda c: (c["test_solved"] or 0, c["test_mean"])) if found else None

    def solved_share(c: Optional[dict]) -> str:
        return "–" if c is None else f"{c['test_solved']}/{c['runs']} ({label(c['method'])}, mean {_n(c['test_mean'])})"

    rows = []
    if "CartPole-v1" in plans:
        c = best("episodes", "CartPole-v1")
        rows.append(("CartPole-v1: GNP-RL 10/10 test ≥ 475", solved_share(c),
                     c is not None and c["test_solved"] == c["runs"] == 10))
        for k in ("gnp-rl-3", "gnp-rl-4"):
            c = cells.get(("episodes", "CartPole-v1", k))
            rows.append((f"CartPole-v1: {label(k)} ≥ 8/10", solved_share(c), c is not None and c["test_solved"] >= 8))
    if "Acrobot-v1" in plans:
        c = best("episodes", "Acrobot-v1")
        rows.append(("Acrobot-v1: GNP-RL mean ≥ −90 and ≥ 8/10 at ≥ −100", solved_share(c),
                     c is not None and c["test_mean"] >= -90 and c["test_solved"] >= 8))
    if "MountainCar-v0" in plans:
        c = best("episodes", "MountainCar-v0")
        rows.append(("MountainCar-v0: GNP-RL ≥ 5/10 at ≥ −110", solved_share(c), c is not None and c["test_solved"] >= 5))
    if "LunarLander-v3" in plans:
        c = best("episodes", "LunarLander-v3")
        cma = cells.get(("episodes", "LunarLander-v3", "cma-es"))
        ok = c is not None and cma is not None and c["test_best"] >= 200 and c["test_mean"] > cma["test_mean"]
        shown = "–" if c is None else (f"best run {_n(c['test_best'])}, mean {_n(c['test_mean'])} "
                                       f"(CMA-ES {_n(cma['test_mean']) if cma else '–'})")
        rows.append(("LunarLander-v3: GNP-RL best run ≥ 200, mean above CMA-ES's", shown, ok))
    passed = held = 0
    for r in records:
        track = r.get("track", "episodes")
        v, solved = r.get("validation"), plans[r["env"]].solved if r["env"] in plans else None
        m = by_track.get(track, {}).get((r["env"], r["method"], r["seed"]))
        if v is None or solved is None or m is None or v < solved:
            continue
        passed += 1
        held += m["test_mean"] >= solved
    rows.append(("Validation agrees with test: ≥ 9 of 10 champions that pass validation pass the test",
                 f"{held} of {passed} (both tracks)", passed > 0 and held >= 0.9 * passed))
    for env in ("CartPole-v1", "Acrobot-v1"):
        if env not in plans:
            continue
        c = best("seconds", env)
        others = [cells[("seconds", env, k)] for k in peers if ("seconds", env, k) in cells]
        ok = c is not None and bool(others) and all(c["test_mean"] > o["test_mean"] for o in others)
        lead = max(others, key=lambda o: o["test_mean"]) if others else None
        shown = "–" if c is None or lead is None else (
            f"{label(c['method'])} {_n(c['test_mean'])}, best other {label(lead['method'])} {_n(lead['test_mean'])}")
        rows.append((f"Equal seconds, {env}: GNP-RL ahead of every other method", shown, ok))
    settings = {}
    for r in records:
        if METHOD_BY_KEY[r["method"]].module == "gnprl_method" and r.get("track", "episodes") == "episodes":
            settings[(r["env"], r["method"])] = r.get("params", {})
    from .gnprl_method import SELECTION

    untuned = SELECTION["gnp"]["learning"]["epsilon"]
    epsilons = sorted({p.get("epsilon", untuned) for p in settings.values() if p.get("epsilon", untuned) > 0})
    sizes = sorted({p["validation_episodes"] for p in settings.values() if p.get("validation_episodes")})
    text = GOALS_TEXT.format(
        explore=sum(1 for p in settings.values() if p.get("epsilon", untuned) > 0), cells=len(settings),
        eps=", ".join(f"{e:g}" for e in epsilons) or "–",
        validation=" or ".join(map(str, sizes)) or "no")
    lines = [text, "", "| goal | measured | met |", "|---|---|---|"]
    lines += [f"| {goal} | {shown} | {'yes' if ok else 'no'} |" for goal, shown, ok in rows]
    return lines


def markdown(size: str, plans: dict, records: list, summary: list, claims: list, chance: dict,
             figure_paths: list, tuned: Optional[dict] = None, measures_by_track: Optional[dict] = None) -> str:
    plan = SIZES[size]
    tuned = tuned or {}
    v = versions()
    settings = {}
    for r in records:
        if r.get("track", "episodes") == "episodes":
            settings.setdefault((r["method"], r["env"]), (r["settings"], r["settings_source"]))
    seconds_runs = sum(1 for r in records if r.get("track", "episodes") == "seconds")
    tested = sum(1 for c in claims if "p" in c)
    lines = [
        "# GNP-RL on standard benchmarks, beside NEAT, fracnetics and CMA-ES, under sensor faults",
        "",
        f"Written by `python -m gnprl.study report --size {size}` from the runs in `runs/` "
        f"({plan.runs} per method and environment); `python -m gnprl.study run --size {size}` trains "
        "them first. Every number but the seconds is regenerated from the committed champions; the "
        "seconds were measured when the runs were trained, one core per run, the methods side by "
        "side in one run of the study.",
        "",
        "Versions: " + ", ".join(f"{k} {val}" for k, val in v.items()) + ".",
        "",
        "## Summary",
        "",
        "Test: each run's champion on unseen seeds through `gymnasium.make(id)`, the mean over runs "
        "of each champion's mean (± the sd across runs). Faults: the mean return with one feature "
        "failed from mid-episode (every feature, zero and frozen). Kept: the share of its advantage "
        "over random actions the champion keeps under those faults (dynamics: under the changed "
        "physics). Test ≥ solved: the champions whose test mean reaches the solved return. "
        "Validation: the champion's own held-out mean where its method chose it on one (GNP-RL "
        "with a validated champion; the peers keep their best training score), and how many "
        "reach the solved return. A "
        "training evaluation ≥ solved: the runs in which a generation's best training return "
        "reached it (one evaluation: see 'What is not equal'), and the median episodes and "
        "seconds to the end of that generation; the median seconds of a whole run, and its ratio "
        "to GNP-RL's (2 subnodes).",
        "",
    ]
    lines += ["### Equal episodes", ""] + _summary_table(summary, "episodes")
    budgets = ", ".join(f"{env} {p.seconds:g} s" for env, p in plans.items())
    lines += [
        "",
        "### Equal seconds",
        "",
        f"The same methods given the same wall-clock seconds per run on this machine ({budgets}; "
        "one core per run, two runs at a time, every method alike) instead of the same episodes, "
        "with the settings tuned at these seconds (section Tuning): "
        "each trains until the first generation that ends after its seconds, and its champion "
        "takes the fault-free test (the claims are the episodes track's). Validation: the "
        "champion's own held-out mean, where its method chose it on one (GNP-RL with a validated "
        "champion), and how many of those reach the solved return.",
        "",
    ]
    if seconds_runs:
        lines += _summary_table(summary, "seconds")
    else:
        lines += [f"No runs on this track yet (`python -m gnprl.study run --size {size}` trains them)."]
    lines += [
        "",
        "## Verdicts",
        "",
        f"One-sided Mann-Whitney U (GNP-RL, {label(GNP_RL)}, greater), Holm over the "
        f"{tested} claims that could be tested (of {len(claims)}), A12 with a 95 % bootstrap interval ({A12_RESAMPLES:,} resamples); "
        "supported at adjusted p ≤ 0.05, contradicted when A12's interval lies below ½. The "
        "samples are the champions' shares kept (one per run; champions no better than chance "
        "have none).",
        "",
        "| env | claim | n | median GNP-RL | median other | A12 [95 %] | p | p (Holm) | verdict |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in claims:
        a12 = (f"{c['a12']:.2f} [{c['a12_low']:.2f}, {c['a12_high']:.2f}]" if "a12" in c else "–")
        lines.append(
            f"| {c['env']} | {c['claim']} | {c['n_gnp_rl']} vs {c['n_other']} | {_n(c['median_gnp_rl'], 2)} | "
            f"{_n(c['median_other'], 2)} | {a12} | {_n(c.get('p'), 4)} | {_n(c.get('p_holm'), 4)} | {c['verdict']} |"
        )
    lines += [
        "",
        "## GNP-RL's test modes",
        "",
        "The GNP-RL champions of the episodes track tested in three modes (`gnprl gym test --mode`): "
        "*adapting* (Sarsa on, ε as trained: what the claims and the tables above use), *adapting "
        "greedy* (Sarsa on, ε = 0) and *frozen greedy* (Sarsa off, ε = 0: a fixed policy). With "
        "ε = 0 in training the first two are the same program.",
        "",
        "| env | method | test, adapting | adapting greedy | frozen greedy | kept (faults): adapting | adapting greedy | frozen greedy |",
        "|---|---|---|---|---|---|---|---|",
    ]
    by_key = {(s["env"], s["method"]): s for s in summary if s["budget_track"] == "episodes"}
    for env in plans:
        for m in METHODS:
            if len(m.modes) < 2 or (env, m.key) not in by_key:
                continue
            cells = [by_key.get((env, variant_label(m.key, mode))) for mode in m.modes]
            tests = " | ".join(
                "–" if c is None else f"{_n(c['test_mean'])} ± {_n(c['test_sd'])} ({c['test_solved']})" for c in cells)
            kept = " | ".join("–" if c is None else _n(c["fault_share"], 2) for c in cells)
            lines.append(f"| {env} | {m.label} | {tests} | {kept} |")
    lines += [
        "",
        "## Every method, every test",
        "",
        "| env | method | runs | test best | test ≥ solved | kept, zero | kept, frozen | kept, cumulative | kept, dynamics | champions with a share |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summary:
        if s["budget_track"] != "episodes":
            continue
        lines.append(
            f"| {s['env']} | {label(s['method'])} | {s['runs']} | {_n(s['test_best'])} | {s['test_solved']} | "
            f"{_n(s['zero_share'], 2)} | {_n(s['freeze_share'], 2)} | {_n(s['cumulative_share'], 2)} | "
            f"{_n(s['dynamics_share'], 2)} | {s['shares_defined']} |"
        )
    lines += ["", "## Goals", ""] + _goals(summary, records, measures_by_track or {}, plans)
    lines += ["", "## Tuning", ""]
    if any(tuned.values()):
        from .tune import SAMPLER_SEED, TUNING_SEED, TUNING_TEST_SEED

        counts = sorted({best["trials"] for t in tuned.values() for _, best in t.values()})
        lines += [
            f"`python -m gnprl.study tune --size {size}`: Optuna's TPE (sampler seed {SAMPLER_SEED}), "
            f"{' or '.join(map(str, counts))} trials per method, environment and budget track, each "
            f"the mean score of one or more runs at that track's budget on their own seeds ({TUNING_SEED} "
            f"on, never a study seed), a run scored by its champion's mean over {plan.tune_episodes} "
            f"episodes on seeds {TUNING_TEST_SEED:,} on (never a test seed). Where a track's table "
            "says so, trial 0 was the method's own settings (those it runs with untuned) and the "
            "others Optuna's. `python -m gnprl.study run` trains each "
            "track's runs with the best trial of that track's tuning (and refuses to mix them with "
            "runs of other settings); the trials are in `tuning/ENV/METHOD.csv` (equal episodes) "
            "and `tuning/seconds/ENV/METHOD.csv` (equal seconds). A seconds-track trial trains for "
            "what its seconds buy on this machine, so that tuning reproduces only here. The best of "
            "a few noisy trials is partly a lucky draw: 'the study's test with it' "
            "(the mean test return of the study's runs with those settings, unseen seeds) says how "
            "much of its score held.",
        ]
        for track in TRACKS:
            if not tuned.get(track):
                lines += ["", f"### Equal {track}", "", "Not tuned: the runs train with each method's own settings."]
                continue
            runs_per = sorted({best.get("runs_per_trial", 1) for _, best in tuned[track].values()})
            first = sum(1 for (env, key), (rows, _) in tuned[track].items()
                        if json.loads(rows[0]["params"]) == method_module(METHOD_BY_KEY[key]).documented(env))
            lines += [
                "",
                f"### Equal {track}",
                "",
                "A trial's score: "
                + " or ".join("one run's" if k == 1 else f"the mean of {k} runs" for k in runs_per)
                + f". Trial 0 was "
                f"the method's own settings in {first} of the {len(tuned[track])} studies.",
                "",
                "| env | method | trials | best score (trial) | median score | the study's test with it | runs trained with it | the best trial's settings |",
                "|---|---|---|---|---|---|---|---|",
            ]
            tested = {(s["env"], s["method"]): s["test_mean"] for s in summary if s["budget_track"] == track}
            for (env, key), (rows, best) in tuned[track].items():
                scores = [float(r["score"]) for r in rows if r["score"] != ""]
                shown = ", ".join(f"{k} = {_setting(val)}" for k, val in sorted(best["params"].items()))
                runs = [r for r in records if (r["env"], r["method"], r.get("track", "episodes")) == (env, key, track)]
                with_it = sum(1 for r in runs if r.get("params", {}) == best["params"])
                failed = sum(1 for r in rows if r["score"] == "")
                trials = f"{best['trials']} ({failed} could not run)" if failed else str(best["trials"])
                lines.append(
                    f"| {env} | {label(key)} | {trials} | {_n(best['score'])} ({best['trial']}) | "
                    f"{_n(float(np.median(scores)))} | {_n(tested.get((env, key)))} | {with_it}/{len(runs)} | {shown} |"
                )
    else:
        lines += [
            "Not tuned: every method runs its own documented settings (below). "
            f"`python -m gnprl.study tune --size {size}` tunes them with Optuna, the same trials "
            "for each, and the runs then train with the best."
        ]
    lines += ["", "## The protocol", ""]
    for env, p in plans.items():
        dyn = ", ".join(d[0] for d in _dynamics(env))
        lines.append(
            f"- **{env}**: {p.budget:,} training episodes per run; test on {p.test_episodes} seeds "
            f"(1,000,000 on); faults and dynamics on the first {p.fault_episodes}; chance (random "
            f"actions) {_n(float(np.mean(chance[env])))}; solved return {_n(p.solved)}; dynamics: {dyn}."
        )
    lines += [
        "- Every method trains on the native copy of the environment where one exists (equal to "
        "Gymnasium's bit for bit; each champion's fault-free returns are checked equal on both), "
        "LunarLander on Gymnasium's own. The peers' training seeds lie below 1,000,000, GNP-RL's "
        "are 64-bit hashes of the run's seed; the test seeds (1,000,000 to 1,000,099) were never "
        "trained on.",
        "- A single fault fails one feature from the middle of that seed's fault-free episode, read "
        "as zero or frozen at its last value. The cumulative protocol fails one more feature (zero) "
        "every 1/(n + 1) of the episode, in the order of the champion's own reliance (its lowest "
        "return under a single zero fault first).",
        "- Share kept = (R − R_random) / (R_clean − R_random) on the same seeds, R_random the "
        "unchanged environment's (also for the changed dynamics: the baseline is the task the "
        "champion was trained for); undefined for a champion whose advantage over chance is under "
        "a tenth of the way to the solved return.",
        "",
        "## What is not equal between the methods",
        "",
        *(_unequal_tuned() if any(tuned.values()) else _unequal_untuned()),
        "- **Champions.** GNP-RL: the last generation's best, or where its tuning chose "
        "`validation_episodes` the generation's best with the highest held-out mean; "
        "fracnetics: the last generation's best; NEAT: the best genome "
        "of all generations; CMA-ES: the distribution mean (`xfavorite`) of its best restart.",
        "- **Observations.** GNP-RL judges against " + _thresholds(records) + " thresholds over "
        "each feature's range "
        "(the space's bounds, or what 100 random-action episodes reach, not counted in the "
        "budget); fracnetics splits its examples' hand-set ranges; NEAT and CMA-ES read raw "
        "values (MountainCar's velocity spans ±0.07).",
        "- **Learning in the test.** GNP-RL keeps learning (Sarsa) and exploring (ε as trained: "
        + _epsilons(records) + ") in its *adapting* test "
        "episodes, as in training; the other methods are fixed policies (GNP-RL's *frozen "
        "greedy* mode is one too).",
        "- **Budget spent.** GNP-RL's budgets are whole generations; NEAT and CMA-ES stop before a "
        "generation that does not fit (CMA-ES restarts with a doubled population when its own "
        "criteria stop it, at most 9 times); `runs.csv` gives each run's episodes.",
        "- **Seconds.** GNP-RL trains in Rust (on LunarLander its environments step in Python); "
        "the peers are Python around their own cores, stepping the native environment through "
        "Python at every step. The ratios measure the tools as a researcher would use them.",
        "",
        "## Settings",
        "",
        "Each method starts from its own defaults, whose source is below, and trains with the "
        "settings its tuning chose (section Tuning); a run's whole settings, defaults included, "
        "are in `settings.json` beside this report.",
        "",
    ]
    sources: dict = {}
    for m in METHODS:
        source = next((settings[(m.key, env)][1] for env in plans if (m.key, env) in settings), None)
        if source is not None:
            sources.setdefault(source, []).append(m.label)
    lines += [f"- **{', '.join(labels)}**: {source}." for source, labels in sources.items()]
    lines += ["", "| environment | method | tuned settings, equal episodes | equal seconds |", "|---|---|---|---|"]
    for env in plans:
        for m in METHODS:
            if (m.key, env) in settings:
                shown = [
                    ", ".join(f"{k} {_setting(v)}" for k, v in sorted(tuned_params(records, m.key, env, t).items()))
                    or "its own defaults"
                    for t in TRACKS
                ]
                lines.append(f"| {env} | {m.label} | {' | '.join(shown)} |")
    lines += ["", "## Figures", ""]
    for path in figure_paths:
        lines.append(f"![{path}]({path})")
        lines.append("")
    return "\n".join(lines) + "\n"


def _gnprl_values(records: list, key: str) -> list:
    """The distinct values of a tuned GNP-RL setting among the runs (its defaults' if none)."""
    return sorted({r["params"][key] for r in records
                   if METHOD_BY_KEY[r["method"]].module == "gnprl_method" and key in r.get("params", {})})


def _epsilons(records: list) -> str:
    values = _gnprl_values(records, "epsilon")
    if not values:
        return "0.1 untuned"
    return f"{_setting(values[0])} to {_setting(values[-1])} as tuned"


def _thresholds(records: list) -> str:
    values = _gnprl_values(records, "thresholds")
    if not values:
        return "1,024"
    return f"{values[0]:,} to {values[-1]:,} (as tuned)"


def _unequal_tuned() -> list:
    """What is not equal in settings and evaluation when every method was tuned."""
    return [
        "- **Settings.** Every method's settings were tuned the same way (section Tuning): the "
        "same number of trials at each track's budget, scored on seeds no study run uses, each "
        "method over its own settings (GNP-RL over more of them than the peers: 8 to 10 against 3 "
        "to 7, so that its trials cover its space more thinly). The source each method's "
        "defaults come from is in section Settings.",
        "- **Episodes per evaluation**, as tuned (section Settings): GNP-RL 1, 3 or 5 (shared by "
        "the generation or new), fracnetics 1 shared (LunarLander: 5 fixed and 1 new), NEAT "
        "`runs_per_net` new per genome, CMA-ES 1, 3 or 5 new per candidate. The fewer and the "
        "more shared, the luckier a generation's best training return: 'a training evaluation "
        "≥ solved' and the episodes and seconds to it favour those methods; 'test ≥ solved' "
        "(100 unseen seeds) does not.",
    ]


def _unequal_untuned() -> list:
    """What is not equal in settings and evaluation when the methods run their own settings."""
    return [
        "- **Settings.** GNP-RL's population (50 × 1 episode) was chosen for this budget in a "
        "pilot on CartPole (seeds 1 and 2, which are also study seeds); the peers run their "
        "examples' settings, sized for other budgets: fracnetics' CartPole and MountainCar "
        "examples evolve 1,000 individuals for 75–100 generations (20 here), its LunarLander "
        "example 50 for 2,000 (about 13 here); NEAT's LunarLander configuration (150 genomes × "
        "5 episodes) is used on every environment. Acrobot has no fracnetics example: it gets "
        "the CartPole recipe sized to Acrobot's spaces.",
        "- **Episodes per evaluation.** GNP-RL 1 (one seed shared by the generation), fracnetics 1 "
        "shared (LunarLander: 5 fixed and 1 new), NEAT 5 new per genome, CMA-ES 3 new per "
        "candidate. A generation's best training return is therefore a luckier draw for GNP-RL "
        "and fracnetics than for NEAT and CMA-ES: 'a training evaluation ≥ solved' and the "
        "episodes and seconds to it favour them; 'test ≥ solved' (100 unseen seeds) does not.",
    ]


def tuned_params(records: list, method: str, env: str, track: str = "episodes") -> dict:
    """The tuned settings ``track``'s runs of ``method`` on ``env`` trained with."""
    return next(
        (r.get("params", {}) for r in records
         if (r["method"], r["env"], r.get("track", "episodes")) == (method, env, track)),
        {},
    )


def settings_json(records: list) -> str:
    """``settings.json``: each (track, environment, method)'s whole settings and their source,
    as that track's runs recorded them (every run of a triple shares them)."""
    table: dict = {}
    for r in records:
        table.setdefault(r.get("track", "episodes"), {}).setdefault(r["env"], {}).setdefault(
            r["method"], {"settings": r["settings"], "source": r["settings_source"]})
    return json.dumps(table, indent=1, sort_keys=True, default=str) + "\n"


def _setting(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _dynamics(env: str) -> list:
    from .envs import DYNAMICS

    return DYNAMICS[env]
