"""The benchmark study (gnprl.study): its statistics, its fault protocol's pieces, the native
environment it trains on, and the whole study at its tiny size, whose report must come out the
same whatever the number of workers and when regenerated from the runs alone.

The peers (python/requirements-study.txt) are needed; CI installs them.
"""

import csv
import filecmp
import math
import os
import shutil

import gymnasium as gym
import numpy as np
import pytest

from gnprl import _gnprl
from gnprl.study import METHODS, SECONDS_TRACK_EPISODE_CAP, SIZES, TRACKS, read_all_runs, read_runs
from gnprl.study.envs import NativeEnv
from gnprl.study.evaluate import _schedule, share
from gnprl.study.report import decide, main
from gnprl.wrappers import ObservationFaults

from conftest import ROOT


def test_statistics_match_their_definitions():
    x, y = [5.0, 6.0, 7.0, 8.0], [1.0, 2.0, 3.0, 4.0]
    assert _gnprl.a12(x, y) == 1.0
    assert _gnprl.a12(y, x) == 0.0
    assert _gnprl.a12([1.0, 2.0], [1.0, 2.0]) == 0.5
    # Exact one-sided p of complete separation with 4 and 4: 1 / C(8, 4).
    assert _gnprl.mann_whitney_greater(x, y) == pytest.approx(1 / 70)
    assert _gnprl.mann_whitney_greater(y, x) > 0.9
    assert _gnprl.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert _gnprl.a12_interval(x, y, 1000, 0.95, 1) == (1.0, 1.0)
    low, high = _gnprl.a12_interval([1.0, 3.0, 5.0, 7.0], [2.0, 4.0, 6.0, 8.0], 2000, 0.95, 3)
    assert low <= _gnprl.a12([1.0, 3.0, 5.0, 7.0], [2.0, 4.0, 6.0, 8.0]) <= high
    with pytest.raises(ValueError, match="x, y"):
        _gnprl.a12([], [1.0])
    with pytest.raises(ValueError, match="x, y"):
        _gnprl.mann_whitney_greater([math.nan], [1.0])


def test_share_kept_is_the_advantage_over_chance_kept():
    # CartPole: chance 20, clean 420, faulted 220: half the advantage is kept.
    assert share(220.0, 420.0, 20.0, 475.0) == pytest.approx(0.5)
    assert share(20.0, 420.0, 20.0, 475.0) == 0.0
    assert share(-180.0, -110.0, -200.0, -110.0) == pytest.approx(20 / 90)
    # An advantage under a tenth of the way to the solved return: nothing to keep.
    assert math.isnan(share(-199.0, -195.0, -200.0, -110.0))
    assert math.isnan(share(10.0, 5.0, 20.0, 475.0))


def test_fault_schedules_group_features_failing_at_one_step():
    assert _schedule([50], [2]) == "50:2"
    assert _schedule([10, 20, 20, 30], [3, 0, 1, 2]) == "10:3,20:0+1,30:2"
    env = ObservationFaults(gym.make("CartPole-v1"), _schedule([0, 0, 0, 0], [2, 0, 1, 3]))
    obs, _ = env.reset(seed=1)
    assert np.all(obs == 0)


def test_native_env_steps_as_gymnasium():
    for env_id in ("CartPole-v1", "Acrobot-v1", "MountainCar-v0"):
        native, reference = NativeEnv(env_id), gym.make(env_id)
        assert native.observation_space == reference.observation_space
        for seed in (0, 7, 123_456):
            a, _ = native.reset(seed=seed)
            b, _ = reference.reset(seed=seed)
            assert a.dtype == b.dtype and np.array_equal(a, b)
            rng = np.random.default_rng(seed)
            while True:
                action = int(rng.integers(reference.action_space.n))
                sa, sb = native.step(action), reference.step(action)
                assert np.array_equal(sa[0], sb[0]) and sa[1:4] == sb[1:4]
                if sa[2] or sa[3]:
                    break
    with pytest.raises(ValueError, match="seed"):
        NativeEnv("CartPole-v1").reset()
    with pytest.raises(ValueError, match="seed: -1"):
        NativeEnv("CartPole-v1").reset(seed=-1)
    with pytest.raises(ValueError, match="env_id"):
        NativeEnv("LunarLander-v3")
    env = NativeEnv("CartPole-v1")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        env.step(2)


def _measures(ours, theirs):
    out = {}
    for seed, v in enumerate(ours, 1):
        out[("E", "gnp-rl-2", seed)] = {"fault_share": v, "dynamics_share": v}
    for method in ("sgnp", "fracnetics", "neat", "cma-es"):
        for seed, v in enumerate(theirs, 1):
            out[("E", method, seed)] = {"fault_share": v, "dynamics_share": v}
    return out


def test_claims_are_decided_by_the_study_statistics():
    separated = decide(_measures([0.9, 0.8, 0.95, 0.85, 0.9], [0.1, 0.2, 0.15, 0.3, 0.25]), ["E"])
    assert len(separated) == 8
    assert all(c["verdict"] == "supported" for c in separated)
    assert all(c["a12"] == 1.0 for c in separated)
    reversed_ = decide(_measures([0.1, 0.2, 0.15, 0.3, 0.25], [0.9, 0.8, 0.95, 0.85, 0.9]), ["E"])
    assert all(c["verdict"] == "contradicted" for c in reversed_)
    few = decide(_measures([0.9, math.nan, math.nan], [0.1, 0.2, 0.3]), ["E"])
    assert all(c["verdict"].startswith("undecided") for c in few)


def test_tiny_study_is_complete_and_regenerable(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    # Tuning first: every method gets the same trials, logged, and the runs train with the best.
    assert main(["tune", "--out", str(first), "--size", "tiny", "--workers", "2"]) == 0
    plan = SIZES["tiny"]
    from gnprl.study import tuned_settings
    from gnprl.study.tune import log_path, read_log

    # Each budget track is tuned at its own budget, in a log of its own.
    for track in TRACKS:
        for env in plan.envs:
            for m in METHODS:
                rows = read_log(str(first), env.env, m.key, track)
                assert rows is not None and len(rows) == plan.tune_trials, (track, env.env, m.key)
                # Tuning seeds and scoring seeds are never the study's.
                assert all(int(r["seed"]) > plan.runs for r in rows)
                assert os.path.exists(log_path(str(first), env.env, m.key, track))
    assert log_path(str(first), "CartPole-v1", "sgnp", "seconds") != log_path(str(first), "CartPole-v1", "sgnp")
    tuned = {track: tuned_settings(str(first), track) for track in TRACKS}
    assert all(tuned.values()), "no (environment, method) found settings that fit the tiny budget"

    assert main(["run", "--out", str(first), "--size", "tiny", "--workers", "2"]) == 0
    records = read_all_runs(str(first))
    assert len(records) == len(TRACKS) * len(METHODS) * len(plan.envs) * plan.runs
    budgets = {e.env: e.budget for e in plan.envs}
    for r in records:
        track = r.get("track", "episodes")
        assert r.get("params", {}) == tuned[track].get((r["env"], r["method"]), {}), (track, r["env"], r["method"])
        if r.get("track", "episodes") == "episodes":
            assert 0 < r["episodes"] <= budgets[r["env"]], r["method"]
        else:
            assert r["track"] == "seconds" and r["seconds_budget"] == 0.5
            # A run ends at the first generation that ends after its seconds, or earlier at the
            # episode cap, when one more generation would not fit under it.
            cap = budgets[r["env"]] * SECONDS_TRACK_EPISODE_CAP
            curve = r["curve"]
            generation = curve[-1]["episodes"] - (curve[-2]["episodes"] if len(curve) > 1 else 0)
            assert 0 < r["episodes"] <= cap, (r["env"], r["method"])
            assert r["seconds"] >= 0.5 or r["episodes"] + generation > cap, (
                r["env"], r["method"], r["seconds"], r["episodes"], cap
            )
        assert r["curve"] and r["curve"][-1]["episodes"] == r["episodes"], r["method"]
        assert r["seconds"] > 0
    report = (first / "report.md").read_text()
    for m in METHODS:
        assert m.label in report
    for env in budgets:
        assert (first / "figures" / f"curves-{env}.png").stat().st_size > 10_000
        assert (first / "figures" / f"faults-{env}.png").stat().st_size > 10_000
    # Every champion of the episodes track was tested: the test, 2 modes per feature, the
    # cumulative protocol and 2 dynamics, in each of its method's test modes (GNP-RL: adapting,
    # adapting greedy, frozen greedy); every champion of the seconds track on the test alone.
    lines = (first / "evaluation.csv").read_text().splitlines()[1:]
    features = {"CartPole-v1": 4, "MountainCar-v0": 2, "Acrobot-v1": 6, "LunarLander-v3": 8}
    tested = sum(len(m.modes) for m in METHODS) * plan.runs
    assert len(lines) == tested * sum(1 + 2 * n + 1 + 2 for n in features.values()) + tested * len(features)
    summary = list(csv.DictReader(open(first / "summary.csv")))
    for column in ("budget_track", "validation_mean", "validation_solved", "mode"):
        assert column in summary[0], column
    assert {r["budget_track"] for r in summary} == set(TRACKS)
    assert {r["mode"] for r in summary if r["method"].startswith("gnp-rl-2")} == {
        "adapting", "adapting-greedy", "frozen-greedy"}
    assert "## Tuning" in report and "### Equal seconds" in report and "frozen greedy" in report

    # The runs alone regenerate the same report, on one worker instead of two.
    os.makedirs(second)
    for inputs in ("runs", "runs-seconds", "tuning"):
        shutil.copytree(first / inputs, second / inputs)
    assert main(["report", "--out", str(second), "--size", "tiny", "--workers", "1"]) == 0
    names = ["report.md", "evaluation.csv", "runs.csv", "curves.csv", "summary.csv", "claims.csv",
             "chance.csv"] + [os.path.join("figures", n) for n in os.listdir(first / "figures")]
    _, mismatch, errors = filecmp.cmpfiles(first, second, names, shallow=False)
    assert not mismatch and not errors, (mismatch, errors)


def test_a_trial_scored_on_several_runs_is_their_mean(tmp_path):
    # --runs-per-trial: each trial trains that many runs on its own seeds and scores their mean,
    # so that the best trial is less of a lucky draw.
    import json

    from gnprl.study import train_one
    from gnprl.study.tune import read_log, score, trial_seeds, tune_all

    plan = SIZES["tiny"]
    tune_all(str(tmp_path), "tiny", 1, methods=["sgnp"], envs=["CartPole-v1"], tracks=("episodes",),
             runs_per_trial=2, log=lambda _: None)
    rows = read_log(str(tmp_path), "CartPole-v1", "sgnp")
    assert len(rows) == plan.tune_trials
    env = next(e for e in plan.envs if e.env == "CartPole-v1")
    for row in rows:
        seeds = trial_seeds(int(row["trial"]), 2)
        assert row["seed"] == "+".join(map(str, seeds)) and seeds[0] == trial_seeds(int(row["trial"]), 1)[0]
        assert all(s > plan.runs for s in seeds), "never a study seed"
        params = json.loads(row["params"])
        scores = [score(train_one(env, "sgnp", s, "episodes", params), "CartPole-v1", plan.tune_episodes)
                  for s in seeds]
        assert float(row["score"]) == pytest.approx(sum(scores) / 2)
    with pytest.raises(ValueError, match="runs_per_trial"):
        tune_all(str(tmp_path / "other"), "tiny", 1, runs_per_trial=0)
    # Trial 0 is the method's own settings, and tuned.json says how many runs scored a trial.
    from gnprl.study import gnprl_method
    from gnprl.study.tune import tuned_path

    assert json.loads(rows[0]["params"]) == gnprl_method.documented("CartPole-v1")
    tuned = json.load(open(tuned_path(str(tmp_path))))
    assert tuned["CartPole-v1"]["sgnp"]["runs_per_trial"] == 2


@pytest.mark.parametrize("env_id", [e.env for e in SIZES["full"].envs])
def test_trial_0_of_the_tuning_is_what_each_method_runs_untuned(env_id):
    # Every method's documented settings are a point of its search space (Optuna takes them as
    # trial 0), and laid over the method they change nothing: trial 0 is the untuned method.
    import optuna

    from gnprl.study import cma_peer, fracnetics_peer, gnprl_method, neat_peer

    for module in (gnprl_method, cma_peer, neat_peer, fracnetics_peer):
        documented = module.documented(env_id)
        study = optuna.create_study()
        study.enqueue_trial(documented)
        assert module.space(study.ask(), env_id) == documented, module.__name__
    neat_text = neat_peer._CONFIG
    assert neat_peer._with_params(neat_text, neat_peer.documented(env_id)) == neat_text
    assert neat_peer.documented(env_id)["runs_per_net"] == neat_peer.RUNS_PER_NET
    recipe = fracnetics_peer._EXAMPLES.get(env_id, fracnetics_peer._EXAMPLES[fracnetics_peer._DEFAULT_EXAMPLE])
    assert fracnetics_peer._with_params(dict(recipe), fracnetics_peer.documented(env_id))["ops"] == [
        (name, dict(kwargs)) for name, kwargs in recipe["ops"]]
    assert cma_peer.documented(env_id) == {"sigma0": cma_peer.SIGMA0, "popsize_factor": 1,
                                            "episodes": cma_peer.EPISODES}


@pytest.mark.parametrize("method", ["gnp-rl-2", "cma-es"])
def test_a_run_on_trial_0_s_settings_is_the_untuned_run(method):
    from gnprl.study import METHOD_BY_KEY, method_module, train_one

    env = next(e for e in SIZES["tiny"].envs if e.env == "CartPole-v1")
    documented = method_module(METHOD_BY_KEY[method]).documented(env.env)
    untuned, tuned = (train_one(env, method, 3, "episodes", p) for p in ({}, documented))
    assert tuned["champion"] == untuned["champion"]
    assert [p["best"] for p in tuned["curve"]] == [p["best"] for p in untuned["curve"]]


def test_study_command_line_refuses_bad_input(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["run", "--methods", "sgnp,nope", "--size", "tiny"])
    assert exit_.value.code == 2
    assert "--methods: unknown nope" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "--size", "huge"])
    with pytest.raises(SystemExit) as exit_:
        main(["tune", "--runs-per-trial", "0", "--size", "tiny"])
    assert exit_.value.code == 2
    assert "--runs-per-trial: 0" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "--envs", "Pong-v5", "--size", "tiny"])
    with pytest.raises(SystemExit):
        main(["report", "--workers", "0"])


def test_every_unseen_dynamics_changes_the_physics():
    # A condition that changed nothing (an attribute only rendering reads) would test the
    # unchanged environment under another name.
    from gnprl.study.envs import DYNAMICS, test_env

    for env_id, conditions in DYNAMICS.items():
        def trajectory(env):
            obs, _ = env.reset(seed=3)
            rng = np.random.default_rng(0)
            seen = [obs]
            for _ in range(60):
                obs, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
                seen.append(obs)
                if terminated or truncated:
                    break
            return np.concatenate(seen)

        plain = trajectory(test_env(env_id))
        for condition in conditions:
            changed = trajectory(test_env(env_id, condition))
            assert plain.shape != changed.shape or not np.array_equal(plain, changed), (env_id, condition[0])


COMMITTED = ROOT / "docs" / "results" / "gym"


def test_committed_study_tables_are_what_the_code_writes(tmp_path):
    # Every CSV, figure and report.md of docs/results/gym, written again from its runs and its
    # champions' test rows (re-testing every champion takes 10 minutes: docs/guide/study.md, "Beside NEAT,
    # fracnetics and CMA-ES"; the next test re-tests a sample).
    from gnprl.study.report import read_evaluation, write_outputs

    assert len(read_runs(str(COMMITTED), "full")) == len(METHODS) * len(SIZES["full"].envs) * SIZES["full"].runs
    records = read_all_runs(str(COMMITTED), "full")
    rows, chance = read_evaluation(str(COMMITTED))
    # The tuning logs are inputs too (the report's Tuning section).
    if (COMMITTED / "tuning").is_dir():
        shutil.copytree(COMMITTED / "tuning", tmp_path / "tuning")
    write_outputs(str(tmp_path), "full", records, rows, chance)
    # diagnosis.csv and diagnosis.md are gnprl gym diagnose's (the Rust tests check them).
    names = [
        n for n in os.listdir(COMMITTED)
        if n.endswith((".csv", ".md")) and not n.startswith("diagnosis.")
    ]
    names += [os.path.join("figures", n) for n in os.listdir(COMMITTED / "figures")]
    names.append("settings.json")
    assert "report.md" in names and len(names) > 10
    _, mismatch, errors = filecmp.cmpfiles(COMMITTED, tmp_path, names, shallow=False)
    assert not mismatch and not errors, (mismatch, errors)


def test_committed_champions_test_as_committed():
    # One champion of every method (and GNP-RL's in its other test modes) on two environments,
    # tested again: the rows committed in evaluation.csv, exactly.
    from gnprl.study import _evaluate_job, variant_label
    from gnprl.study.report import read_evaluation

    rows, chance = read_evaluation(str(COMMITTED))
    plans = {e.env: e for e in SIZES["full"].envs}
    for env in ("CartPole-v1", "MountainCar-v0"):
        for method in METHODS:
            for mode in method.modes if method.key == "gnp-rl-2" else method.modes[:1]:
                label = variant_label(method.key, mode)
                seed = 3
                committed = [r for r in rows if (r["track"], r["env"], r["method"], r["seed"]) == ("episodes", env, label, seed)]
                assert committed, (env, label)
                fresh = _evaluate_job(plans[env], method.key, seed, str(COMMITTED), mode, chance[env])
                assert len(fresh) == len(committed)
                for a, b in zip(fresh, committed):
                    assert {k: a[k] for k in b} == b, (env, label, a["condition"], a["feature"])
