"""The study's command line, statistics, tables, figures and ``report.md``.

``python -m gnprl.study run`` trains the runs ``OUT/runs`` does not hold yet, then does what
``report`` does; ``python -m gnprl.study report`` tests every committed champion again and
rewrites ``OUT``'s CSVs, figures and ``report.md`` from the runs alone: what is committed under
``docs/results/gym/`` is what this writes from ``docs/results/gym/runs/``.
:func:`write_outputs` writes everything from the runs and the test rows; ``evaluation.csv``
and ``chance.csv`` keep every digit, so that :func:`read_evaluation` gives back the rows the
tables were computed from (the tests rewrite the committed tables from them in seconds).

The claims — "GNP-RL keeps more of its return under faults than SGNP / fracnetics / NEAT /
CMA-ES", and the same under unseen dynamics — are decided per environment on the champions' shares kept: the
one-sided Mann-Whitney U test (GNP-RL greater), Holm's adjustment over the whole family of
claims, A12 with its 95 % bootstrap interval (``gnprl-stats``, the statistics of the paper's
study, through ``gnprl._gnprl``). A claim is *supported* at an adjusted p ≤ 0.05,
*contradicted* when A12's interval lies wholly below ½, *not supported* otherwise, and
*undecided* when either side has fewer than 3 champions with a defined share.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import platform
import sys
from importlib import metadata
from typing import Any, Optional

import numpy as np

from .. import _gnprl
from . import (
    GNP_RL,
    METHOD_BY_KEY,
    METHODS,
    SIZES,
    TRACKS,
    StudyError,
    evaluate_all,
    read_all_runs,
    train_all,
    variant,
    variant_label,
    write_atomic,
)

ALPHA = 0.05
A12_RESAMPLES = 10_000
#: The opponents of GNP-RL in the claims.
OPPONENTS = ("sgnp", "fracnetics", "neat", "cma-es")
MEASURES = (("faults", "fault_share"), ("dynamics", "dynamics_share"))
PEERS = ("gnprl", "gymnasium", "numpy", "fracnetics", "neat-python", "cma", "box2d", "matplotlib", "optuna")
MODE_WORDS = {"adapting": "adapting", "adapting-greedy": "adapting greedy", "frozen-greedy": "frozen greedy"}

LUNAR_FEATURES = [
    "x", "y", "x velocity", "y velocity", "angle", "angular velocity", "left leg contact",
    "right leg contact",
]


def feature_names(env: str) -> list:
    if env == "LunarLander-v3":
        return LUNAR_FEATURES
    return list(_gnprl.gym_layout(env)[0])


def label(method: str) -> str:
    key, mode = variant(method)
    if key == method:
        return METHOD_BY_KEY[key].label
    return f"{METHOD_BY_KEY[key].label}, {MODE_WORDS.get(mode, mode)}"


def _csv(rows: list, fields: list, exact: bool = False) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n", extrasaction="ignore")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _fmt(row.get(k), exact) for k in fields})
    return buf.getvalue()


def _fmt(value: Any, exact: bool = False) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        # `exact`: every digit, so that the tables computed from the file are the tables
        # computed from the numbers (evaluation.csv, chance.csv).
        return repr(value) if exact else f"{value:.6g}"
    return value


EVALUATION_FIELDS = ["track", "env", "method", "seed", "condition", "feature", "mode", "n", "mean", "sd", "share"]


def read_evaluation(out: str) -> tuple:
    """``evaluation.csv`` and ``chance.csv`` read back as :func:`evaluate_all` returned them."""
    rows = []
    with open(os.path.join(out, "evaluation.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            row["seed"], row["n"] = int(row["seed"]), int(row["n"])
            row.setdefault("track", "episodes")
            row["mean"], row["sd"] = float(row["mean"]), float(row["sd"])
            row["share"] = "" if row["share"] == "" else float(row["share"])
            if row["condition"] == "fault":
                row["feature"] = int(row["feature"])
            rows.append(row)
    chance = {}
    with open(os.path.join(out, "chance.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            chance[row["env"]] = [float(row["mean"])]
    return rows, chance


def _mean(values: list) -> float:
    values = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(values)) if values else math.nan


def champion_measures(rows: list, track: str = "episodes") -> dict:
    """Per (env, method, seed) of ``track``: the test mean and the shares kept the claims compare."""
    out: dict = {}
    for row in rows:
        if row.get("track", "episodes") != track:
            continue
        key = (row["env"], row["method"], row["seed"])
        m = out.setdefault(key, {"faults": [], "zero": [], "freeze": [], "dynamics": [], "fault_returns": []})
        share = row["share"] if row["share"] != "" else None
        if row["condition"] == "test":
            m["test_mean"], m["test_sd"] = row["mean"], row["sd"]
        elif row["condition"] == "fault":
            m["faults"].append(share)
            m[row["mode"]].append(share)
            m["fault_returns"].append(row["mean"])
        elif row["condition"] == "cumulative":
            m["cumulative_share"] = share
            m["cumulative_return"] = row["mean"]
        elif row["condition"] == "dynamics":
            m["dynamics"].append(share)
    for m in out.values():
        m["fault_share"] = _defined_mean(m.pop("faults"))
        m["zero_share"] = _defined_mean(m.pop("zero"))
        m["freeze_share"] = _defined_mean(m.pop("freeze"))
        m["dynamics_share"] = _defined_mean(m.pop("dynamics"))
        m["fault_return"] = _mean(m.pop("fault_returns"))
        if m.get("cumulative_share") is None:
            m["cumulative_share"] = math.nan
    return out


def _median(values: list) -> float:
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else math.nan


def _defined_mean(values: list) -> float:
    # A champion's shares are defined together (one denominator) or not at all.
    if not values or any(v is None or math.isnan(v) for v in values):
        return math.nan
    return float(np.mean(values))


def summarise(records: list, measures: dict, plans: dict, track: str = "episodes") -> list:
    """One row per environment, method and test mode of ``track``'s runs."""
    runs = {}
    for r in records:
        if r.get("track", "episodes") == track:
            runs.setdefault((r["env"], r["method"]), []).append(r)
    rows = []
    for env in [e.env for e in plans.values()]:
        reference = runs.get((env, GNP_RL), [])
        ref_seconds = float(np.median([r["seconds"] for r in reference])) if reference else math.nan
        keys = [variant_label(m.key, mode) for m in METHODS for mode in m.modes]
        for key in keys:
            # Another test mode is a test of the same runs: the training columns are its base's.
            base, mode = variant(key)
            retest = base != key
            rs = runs.get((env, base), [])
            champions = [measures[(env, key, r["seed"])] for r in rs if (env, key, r["seed"]) in measures]
            if not champions:
                continue
            tests = [c["test_mean"] for c in champions]
            solved = plans[env].solved
            reached = [r["solved_at"] for r in rs if r["solved_at"] is not None]
            seconds = float(np.median([r["seconds"] for r in rs]))
            defined = [c for c in champions if not math.isnan(c["fault_share"])]
            validations = [r.get("validation") for r in rs]
            validated = [v for v in validations if v is not None]
            rows.append(
                {
                    "budget_track": track,
                    "env": env,
                    "method": key,
                    "mode": mode,
                    "runs": len(champions),
                    "test_mean": float(np.mean(tests)),
                    "test_sd": float(np.std(tests, ddof=1)) if len(tests) > 1 else 0.0,
                    "test_best": float(np.max(tests)),
                    "test_solved": sum(t >= solved for t in tests) if solved is not None else "",
                    # The champion's own held-out mean where its method chose it on one (GNP-RL
                    # with a validated champion), and how many of those reach the solved return.
                    "validation_mean": _mean(validated) if validated else math.nan,
                    "validation_solved": (
                        sum(v >= solved for v in validated) if validated and solved is not None else ""
                    ),
                    "fault_return": _mean([c["fault_return"] for c in champions]),
                    "fault_share": _mean([c["fault_share"] for c in champions]),
                    "zero_share": _mean([c["zero_share"] for c in champions]),
                    "freeze_share": _mean([c["freeze_share"] for c in champions]),
                    "cumulative_share": _mean([c["cumulative_share"] for c in champions]),
                    "dynamics_share": _mean([c["dynamics_share"] for c in champions]),
                    "shares_defined": len(defined),
                    "reached_solved": "" if retest else len(reached),
                    "episodes_to_solve": math.nan if retest or not reached else float(np.median(reached)),
                    "seconds_to_solve": math.nan if retest else _median([r.get("seconds_to_solve") for r in rs]),
                    "seconds": math.nan if retest else seconds,
                    "episodes_median": math.nan if retest else float(np.median([r["episodes"] for r in rs])),
                    "time_ratio": math.nan if retest or not ref_seconds else seconds / ref_seconds,
                }
            )
    return rows


def decide(measures: dict, envs: list) -> list:
    """The claims' rows: test, effect size, Holm-adjusted p and verdict."""
    claims = []
    for env in envs:
        for measure_name, field in MEASURES:
            ours = _shares(measures, env, GNP_RL, field)
            for opponent in OPPONENTS:
                theirs = _shares(measures, env, opponent, field)
                claim = {
                    "env": env,
                    "claim": f"GNP-RL keeps more under {measure_name} than {label(opponent)}",
                    "measure": field,
                    "n_gnp_rl": len(ours),
                    "n_other": len(theirs),
                    "median_gnp_rl": float(np.median(ours)) if ours else math.nan,
                    "median_other": float(np.median(theirs)) if theirs else math.nan,
                }
                if len(ours) >= 3 and len(theirs) >= 3:
                    claim["p"] = _gnprl.mann_whitney_greater(ours, theirs)
                    claim["a12"] = _gnprl.a12(ours, theirs)
                    low, high = _gnprl.a12_interval(ours, theirs, A12_RESAMPLES, 0.95, 1)
                    claim["a12_low"], claim["a12_high"] = low, high
                claims.append(claim)
    tested = [c for c in claims if "p" in c]
    if tested:
        for c, adjusted in zip(tested, _gnprl.holm([c["p"] for c in tested])):
            c["p_holm"] = adjusted
    for c in claims:
        if "p" not in c:
            c["verdict"] = "undecided (fewer than 3 champions with a defined share)"
        elif c["p_holm"] <= ALPHA:
            c["verdict"] = "supported"
        elif c["a12_high"] < 0.5:
            c["verdict"] = "contradicted"
        else:
            c["verdict"] = "not supported"
    return claims


def _shares(measures: dict, env: str, method: str, field: str) -> list:
    return [
        m[field]
        for (e, k, _), m in sorted(measures.items(), key=lambda kv: kv[0][2])
        if e == env and k == method and not math.isnan(m[field])
    ]


def _grid_curve(curves: list, grid: np.ndarray, field: str) -> np.ndarray:
    """Each run's ``field`` on ``grid`` (the last generation done by each point; NaN before)."""
    out = np.full((len(curves), len(grid)), np.nan)
    for i, curve in enumerate(curves):
        xs = np.array([c["episodes"] for c in curve])
        ys = np.array([c[field] for c in curve])
        idx = np.searchsorted(xs, grid, side="right") - 1
        ok = idx >= 0
        out[i, ok] = ys[idx[ok]]
    return out


def fault_shares(rows: list) -> dict:
    """Single-fault shares by (env, method, seed, feature, mode); None where undefined."""
    return {
        (r["env"], r["method"], r["seed"], r["feature"], r["mode"]): (None if r["share"] == "" else r["share"])
        for r in rows
        if r["condition"] == "fault" and r.get("track", "episodes") == "episodes"
    }


def figures(out: str, records: list, measures: dict, plans: dict, shares: dict) -> list:
    """Writes the figures; returns their paths relative to ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    colors = dict(zip([m.key for m in METHODS], plt.get_cmap("tab10").colors))
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    for env, plan in plans.items():
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
        grid = np.linspace(0, plan.budget, 201)
        for m in METHODS:
            curves = [r["curve"] for r in records if r["env"] == env and r["method"] == m.key and r["curve"]
                      and r.get("track", "episodes") == "episodes"]
            if not curves:
                continue
            for ax, field in zip(axes, ("best", "mean")):
                values = _grid_curve(curves, grid, field)
                keep = ~np.all(np.isnan(values), axis=0)
                if not keep.any():
                    continue
                med = np.nanmedian(values[:, keep], axis=0)
                lo, hi = np.nanpercentile(values[:, keep], [25, 75], axis=0)
                ax.plot(grid[keep], med, color=colors[m.key], label=m.label, lw=1.4)
                ax.fill_between(grid[keep], lo, hi, color=colors[m.key], alpha=0.15, lw=0)
        for ax, field in zip(axes, ("best individual", "population mean")):
            ax.set_title(f"{env}: {field} of each generation")
            ax.set_xlabel("training episodes used")
            if plan.solved is not None:
                ax.axhline(plan.solved, color="grey", ls=":", lw=1)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("training return (median of runs, band: quartiles)")
        _legend_below(fig, axes[0])
        path = os.path.join("figures", f"curves-{env}.png")
        _save(fig, os.path.join(out, path))
        plt.close(fig)
        written.append(path)

        names = feature_names(env)
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharey=True)
        frozen_key = variant_label(GNP_RL, "frozen-greedy")
        shown = [m.key for m in METHODS] + [frozen_key]
        width = 0.8 / len(shown)
        for ax, mode in zip(axes, ("zero", "freeze")):
            for j, key in enumerate(shown):
                means = []
                for k in range(len(names)):
                    values = [
                        shares.get((env, key, seed, k, mode))
                        for (e, method, seed) in measures
                        if e == env and method == key
                    ]
                    means.append(_mean(values))
                xs = np.arange(len(names)) + (j - len(shown) / 2 + 0.5) * width
                color = colors.get(key, "black")
                ax.bar(xs, means, width, color=color, label=label(key),
                       hatch="//" if key == frozen_key else None,
                       edgecolor="white" if key != frozen_key else colors[GNP_RL])
            ax.set_xticks(np.arange(len(names)), names, rotation=30, ha="right", fontsize=8)
            ax.axhline(1.0, color="grey", ls=":", lw=1)
            ax.axhline(0.0, color="black", lw=0.6)
            ax.set_title(f"{env}: one feature failed mid-episode ({mode})")
            ax.grid(alpha=0.3, axis="y")
        axes[0].set_ylabel("share of the advantage over chance kept")
        _legend_below(fig, axes[0])
        path = os.path.join("figures", f"faults-{env}.png")
        _save(fig, os.path.join(out, path))
        plt.close(fig)
        written.append(path)
    return written


def _legend_below(fig: Any, ax: Any) -> None:
    # Below the panels, where it hides no line or bar.
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))


def _save(fig: Any, path: str) -> None:
    tmp = path + ".tmp.png"
    # No software or date metadata: the same inputs give the same bytes.
    fig.savefig(tmp, dpi=110, metadata={"Software": None})
    os.replace(tmp, path)


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in PEERS:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def write_report(out: str, size: str, workers: int) -> None:
    records = read_all_runs(out, size)
    if not records:
        raise StudyError(f"--out: {out}/runs holds no runs of the {size} study; `python -m gnprl.study run` trains them")
    rows, chance = evaluate_all(out, size, workers, records)
    write_outputs(out, size, records, rows, chance)


def write_outputs(out: str, size: str, records: list, rows: list, chance: dict) -> None:
    """Every CSV, figure and ``report.md`` from the runs and the champions' test rows."""
    plans = {e.env: e for e in SIZES[size].envs}
    by_track = {t: champion_measures(rows, t) for t in TRACKS}
    measures = by_track["episodes"]
    summary = [row for t in TRACKS for row in summarise(records, by_track[t], plans, t)]
    claims = decide(measures, list(plans))
    tuned = read_tuning(out, size)

    def track(r: dict) -> dict:
        return {"track": r.get("track", "episodes")}

    write_atomic(os.path.join(out, "runs.csv"), _csv(
        [r | track(r) | {"final_best": r["curve"][-1]["best"] if r["curve"] else None} for r in records],
        ["track", "env", "method", "seed", "budget", "episodes", "seconds", "solved_at", "seconds_to_solve",
         "final_best", "validation"]))
    write_atomic(os.path.join(out, "curves.csv"), _csv(
        [track(r) | {"env": r["env"], "method": r["method"], "seed": r["seed"]} | c for r in records for c in r["curve"]],
        ["track", "env", "method", "seed", "generation", "episodes", "seconds", "best", "mean"]))
    write_atomic(os.path.join(out, "evaluation.csv"), _csv(rows, EVALUATION_FIELDS, exact=True))
    write_atomic(os.path.join(out, "chance.csv"), _csv(
        [{"env": env, "mean": float(np.mean(v))} for env, v in chance.items()], ["env", "mean"], exact=True))
    summary_fields = list(summary[0].keys()) if summary else []
    write_atomic(os.path.join(out, "summary.csv"), _csv(summary, summary_fields))
    write_atomic(os.path.join(out, "claims.csv"), _csv(claims, [
        "env", "claim", "measure", "n_gnp_rl", "n_other", "median_gnp_rl", "median_other",
        "a12", "a12_low", "a12_high", "p", "p_holm", "verdict"]))
    write_atomic(os.path.join(out, "settings.json"), settings_json(records))
    figure_paths = figures(out, records, measures, plans, fault_shares(rows))
    write_atomic(os.path.join(out, "report.md"),
                 markdown(size, plans, records, summary, claims, chance, figure_paths, tuned, by_track))


def _n(value: Any, digits: int = 1) -> str:
    if value is None or value == "" or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float):
        return f"{value:,.{digits}f}"
    return str(value)


def read_tuning(out: str, size: str) -> dict:
    """``{(env, method): (trial rows, best)}`` of ``out/tuning`` (empty if never tuned)."""
    from .tune import best_of, read_log

    found = {}
    for env in SIZES[size].envs:
        for m in METHODS:
            rows = read_log(out, env.env, m.key)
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
    epsilons = sorted({p.get("epsilon", 0.1) for p in settings.values() if p.get("epsilon", 0.1) > 0})
    sizes = sorted({p["validation_episodes"] for p in settings.values() if p.get("validation_episodes")})
    text = GOALS_TEXT.format(
        explore=sum(1 for p in settings.values() if p.get("epsilon", 0.1) > 0), cells=len(settings),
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
        "one core per run, two runs at a time, every method alike) instead of the same episodes: "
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
    if tuned:
        from .tune import SAMPLER_SEED, TUNING_SEED, TUNING_TEST_SEED

        counts = sorted({best["trials"] for _, best in tuned.values()})
        lines += [
            f"`python -m gnprl.study tune --size {size}`: Optuna's TPE (sampler seed {SAMPLER_SEED}), "
            f"{' or '.join(map(str, counts))} trials per method and environment, each one run at "
            f"the study's budget on its own seed ({TUNING_SEED} on, never a study seed), scored by "
            f"its champion's mean over {plan.tune_episodes} episodes on seeds {TUNING_TEST_SEED:,} "
            "on (never a test seed). `python -m gnprl.study run` trains with the best trial's "
            "settings (and refuses to mix them with runs of other settings); the trials are in "
            "`tuning/ENV/METHOD.csv`.",
            "",
            "| env | method | trials | best score (trial) | median score | runs trained with it | the best trial's settings |",
            "|---|---|---|---|---|---|---|",
        ]
        for (env, key), (rows, best) in tuned.items():
            scores = [float(r["score"]) for r in rows if r["score"] != ""]
            shown = ", ".join(f"{k} = {_setting(val)}" for k, val in sorted(best["params"].items()))
            runs = [r for r in records if (r["env"], r["method"]) == (env, key)]
            with_it = sum(1 for r in runs if r.get("params", {}) == best["params"])
            failed = sum(1 for r in rows if r["score"] == "")
            trials = f"{best['trials']} ({failed} could not run)" if failed else str(best["trials"])
            lines.append(
                f"| {env} | {label(key)} | {trials} | {_n(best['score'])} ({best['trial']}) | "
                f"{_n(float(np.median(scores)))} | {with_it}/{len(runs)} | {shown} |"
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
        *(_unequal_tuned() if tuned else _unequal_untuned()),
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
    lines += ["", "| environment | method | tuned settings |", "|---|---|---|"]
    for env in plans:
        for m in METHODS:
            if (m.key, env) in settings:
                params = settings[(m.key, env)][0].get("tuned") or tuned_params(records, m.key, env)
                shown = ", ".join(f"{k} {_setting(v)}" for k, v in sorted(params.items())) or "its own defaults"
                lines.append(f"| {env} | {m.label} | {shown} |")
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
        "same number of trials at the study's budget, scored on seeds no study run uses, each "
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


def tuned_params(records: list, method: str, env: str) -> dict:
    """The tuned settings the episodes track's runs of ``method`` on ``env`` trained with."""
    return next(
        (r.get("params", {}) for r in records
         if (r["method"], r["env"]) == (method, env) and r.get("track", "episodes") == "episodes"),
        {},
    )


def settings_json(records: list) -> str:
    """``settings.json``: each (environment, method)'s whole settings and their source, as the
    episodes track's runs recorded them (every run of a pair shares them)."""
    table: dict = {}
    for r in records:
        if r.get("track", "episodes") == "episodes":
            table.setdefault(r["env"], {}).setdefault(
                r["method"], {"settings": r["settings"], "source": r["settings_source"]})
    return json.dumps(table, indent=1, sort_keys=True, default=str) + "\n"


def _setting(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _dynamics(env: str) -> list:
    from .envs import DYNAMICS

    return DYNAMICS[env]


def main(argv: list) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m gnprl.study",
        description="The benchmark study: GNP-RL beside fracnetics, NEAT and CMA-ES on Gymnasium's "
        "environments, under sensor faults and unseen dynamics.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name, text in (
        ("run", "train the runs OUT/runs does not hold yet (both budget tracks), then test and report"),
        ("report", "test the committed champions again and rewrite the report, CSVs and figures"),
        ("tune", "tune every method's settings with Optuna (OUT/tuning), the same trials for each"),
    ):
        p = sub.add_parser(name, help=text, description=text)
        p.add_argument("--out", default="docs/results/gym", help="the study's directory (default: %(default)s)")
        p.add_argument("--size", default="full", choices=sorted(SIZES), help="the study's size (default: %(default)s)")
        p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                       help="worker processes (default: the cores, %(default)s); no number but the seconds "
                       "(and what the seconds track trains in them) depends on it")
        if name in ("run", "tune"):
            p.add_argument("--methods", default=None,
                           help=f"comma-separated method keys to {name.replace('run', 'train')} (default: all: "
                           + ", ".join(m.key for m in METHODS) + ")")
        if name == "run":
            p.add_argument("--tracks", default=",".join(TRACKS),
                           help="comma-separated budget tracks to train (default: %(default)s)")
        if name == "tune":
            p.add_argument("--envs", default=None,
                           help="comma-separated environments to tune (default: all of the size's)")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers: {args.workers} is not a number of processes >= 1")
    methods = None
    if args.command in ("run", "tune"):
        if args.methods:
            methods = [k.strip() for k in args.methods.split(",") if k.strip()]
            unknown = [k for k in methods if k not in METHOD_BY_KEY]
            if unknown:
                parser.error(f"--methods: unknown {', '.join(unknown)} (known: {', '.join(METHOD_BY_KEY)})")
    tracks = TRACKS
    if args.command == "run":
        tracks = tuple(t.strip() for t in args.tracks.split(",") if t.strip())
        unknown = [t for t in tracks if t not in TRACKS]
        if unknown or not tracks:
            parser.error(f"--tracks: unknown {', '.join(unknown) or 'none given'} (known: {', '.join(TRACKS)})")
    envs = None
    if args.command == "tune" and args.envs:
        envs = [e.strip() for e in args.envs.split(",") if e.strip()]
        known = [e.env for e in SIZES[args.size].envs]
        unknown = [e for e in envs if e not in known]
        if unknown:
            parser.error(f"--envs: unknown {', '.join(unknown)} (the {args.size} study's: {', '.join(known)})")
    log = lambda s: print(s, flush=True)  # noqa: E731
    try:
        if args.command == "tune":
            from .tune import tune_all

            tune_all(args.out, args.size, args.workers, methods, envs, log=log)
            print(f"wrote {os.path.join(args.out, 'tuning', 'tuned.json')}", flush=True)
            return 0
        if args.command == "run":
            train_all(args.out, args.size, args.workers, methods, log=log, tracks=tracks)
        write_report(args.out, args.size, args.workers)
    except StudyError as e:
        print(f"python -m gnprl.study: {e}", file=sys.stderr)
        return 1
    print(f"wrote {os.path.join(args.out, 'report.md')}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
