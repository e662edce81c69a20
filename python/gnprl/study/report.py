"""The study's command line, statistics, CSVs and figures; ``report.md`` is :mod:`.markdown`'s
(its shared labels and constants :mod:`.common`'s).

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
import math
import os
import sys
from typing import Any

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
from .common import A12_RESAMPLES, ALPHA, MEASURES, OPPONENTS, feature_names, label
from .markdown import markdown, read_tuning, settings_json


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
    tuned = {t: read_tuning(out, size, t) for t in TRACKS}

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
        if name in ("run", "tune"):
            p.add_argument("--tracks", default=",".join(TRACKS),
                           help=f"comma-separated budget tracks to {name.replace('run', 'train')}, each at "
                           "its own budget (default: %(default)s)")
        if name in ("run", "tune"):
            p.add_argument("--envs", default=None,
                           help=f"comma-separated environments to {name.replace('run', 'train')} "
                           "(default: all of the size's)")
        if name == "tune":
            p.add_argument("--runs-per-trial", type=int, default=None,
                           help="training runs (on their own seeds) whose mean score is a trial's score "
                           "(default: the size's: "
                           + ", ".join(f"{k} {v.tune_runs_per_trial}" for k, v in sorted(SIZES.items())) + ")")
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
    if args.command in ("run", "tune"):
        tracks = tuple(t.strip() for t in args.tracks.split(",") if t.strip())
        unknown = [t for t in tracks if t not in TRACKS]
        if unknown or not tracks:
            parser.error(f"--tracks: unknown {', '.join(unknown) or 'none given'} (known: {', '.join(TRACKS)})")
    envs = None
    if args.command == "tune" and args.runs_per_trial is not None and args.runs_per_trial < 1:
        parser.error(f"--runs-per-trial: {args.runs_per_trial} is not a number of runs >= 1")
    if args.command in ("run", "tune") and args.envs:
        envs = [e.strip() for e in args.envs.split(",") if e.strip()]
        known = [e.env for e in SIZES[args.size].envs]
        unknown = [e for e in envs if e not in known]
        if unknown:
            parser.error(f"--envs: unknown {', '.join(unknown)} (the {args.size} study's: {', '.join(known)})")
    log = lambda s: print(s, flush=True)  # noqa: E731
    try:
        if args.command == "tune":
            from .tune import tune_all

            from .tune import tuned_path

            tune_all(args.out, args.size, args.workers, methods, envs, log=log, tracks=tracks,
                     runs_per_trial=args.runs_per_trial)
            for track in tracks:
                print(f"wrote {tuned_path(args.out, track)}", flush=True)
            return 0
        if args.command == "run":
            train_all(args.out, args.size, args.workers, methods, log=log, tracks=tracks, envs=envs)
        write_report(args.out, args.size, args.workers)
    except StudyError as e:
        print(f"python -m gnprl.study: {e}", file=sys.stderr)
        return 1
    print(f"wrote {os.path.join(args.out, 'report.md')}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
