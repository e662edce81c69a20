"""The library from Python: programs, `gnprl test`'s rows to the last digit, training."""

from __future__ import annotations

import json
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest
from conftest import DATA, RUN02, cli_binary

import gnprl


@pytest.mark.parametrize("scenario", ["sim1", "sim2"])
def test_test_gives_the_rows_the_command_line_writes(scenario):
    """rows.json as `gnprl test --individual run02/best.json --scenario S --out D` wrote it
    (committed in tests/data/), equal as floats, i.e. to the last digit."""
    expected = json.loads((DATA / f"run02-{scenario}-rows.json").read_text())
    assert gnprl.test(RUN02 / "best.json", scenario) == expected


def test_a_custom_schedule_gives_the_command_lines_rows():
    expected = json.loads((DATA / "run02-custom-rows.json").read_text())
    assert gnprl.test(str(RUN02 / "best.json"), faults="300:2+5,700:6") == expected


@pytest.mark.skipif(cli_binary() is None, reason="no gnprl binary built (cargo build)")
@pytest.mark.parametrize(
    "flags, kwargs",
    [
        (["--scenario", "sim1"], {"scenario": "sim1"}),
        (["--scenario", "sim2", "--seed", "7", "--no-learning"], {"scenario": "sim2", "seed": 7, "learning": False}),
        (["--faults", "200:3", "--length", "500", "--arena", "square"], {"faults": "200:3", "length": 500, "arena": "square"}),
        (["--scenario", "sim1", "--fault-order", "mirror"], {"scenario": "sim1", "fault_order": "mirror"}),
        (["--scenario", "sim2", "--fault-order", "matched"], {"scenario": "sim2", "fault_order": "matched"}),
        (["--scenario", "sim1", "--fault-order", "usage"], {"scenario": "sim1", "fault_order": "usage"}),
    ],
)
def test_test_equals_the_command_line_run_now(tmp_path, flags, kwargs):
    """The binary of this checkout, run now, against gnprl.test with the same options."""
    best = RUN02 / "best.json"
    subprocess.run(
        [str(cli_binary()), "test", "--individual", str(best), *flags, "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    expected = json.loads((tmp_path / "rows.json").read_text())
    assert gnprl.test(best, **kwargs) == expected
    # And the per-step rewards are rewards.csv's.
    _, episodes = gnprl.test(best, rewards=True, **kwargs)
    lines = (tmp_path / "rewards.csv").read_text().splitlines()[1:]
    csv = [float(line.split(",")[3]) for line in lines]
    assert np.concatenate([r for _, r in episodes]).tolist() == csv


def test_the_configuration_beside_the_program_is_used(tmp_path):
    """Without config.toml beside it, the defaults (here the same values but another seed,
    which a test does not use): the rows are the same; with a config that changes the
    simulator, they differ."""
    shutil.copy(RUN02 / "best.json", tmp_path / "best.json")
    assert gnprl.test(tmp_path / "best.json") == gnprl.test(RUN02 / "best.json")
    (tmp_path / "config.toml").write_text("[sim]\nsensor_noise = false\n")
    assert gnprl.test(tmp_path / "best.json") != gnprl.test(RUN02 / "best.json")


def test_load_gives_the_programs_parameters_and_graph():
    program = gnprl.load(RUN02 / "best.json")
    document = json.loads((RUN02 / "best.json").read_text())
    assert program.to_dict() == document
    assert (program.judgment_nodes, program.processing_nodes, program.subnodes) == (8, 6, 3)
    assert program.q.shape == (14, 3) and program.q[0, 1] == document["nodes"][0]["subnodes"][1]["q"]
    assert program.functions.shape == program.params.shape == (14, 3)
    assert program.next.shape == (14, 3, 2)
    # Judgments read sensors 0..7 with thresholds 0..1023; processings set a wheel to -10..10.
    assert ((program.functions[:8] >= 0) & (program.functions[:8] < 8)).all()
    assert ((program.params[8:] >= -10) & (program.params[8:] <= 10)).all()
    assert (program.next[8:, :, 1] == -1).all()
    edges = program.edges()
    assert edges[0] == (0, 0, 0, document["start"])
    assert len(edges) == 1 + 8 * 3 * 2 + 6 * 3
    assert all(1 <= to <= 14 and to != frm for frm, _, _, to in edges[1:])
    assert program.describe(1, 1).startswith("J5: sensor 5 >= 664")
    assert "wheel speed" in program.describe(9, 0)
    assert program.test("sim1") == gnprl.test(RUN02 / "best.json", "sim1")


def test_train_runs_and_returns_its_summary(tmp_path):
    seen = []
    out = tmp_path / "run"
    result = gnprl.train({"subnodes": 2, "run.seed": 3}, out=out, preset="tiny", progress=seen.append)
    summary = json.loads((out / "summary.json").read_text())
    assert {k: result[k] for k in summary} == summary
    assert result["subnodes"] == 2 and result["generations"] == 3 and result["seed"] == 3
    lines = (out / "generations.csv").read_text().splitlines()[1:]
    assert [h["best"] for h in result["history"]] == [float(line.split(",")[1]) for line in lines]
    assert [p["generation"] for p in seen] == [0, 1, 2]
    assert seen[-1]["best"] == result["final_best"]
    # The trained program loads and tests.
    assert len(gnprl.test(out / "best.json", "sim2")) == 6
    # A finished run is refused without resume, returned with it.
    with pytest.raises(ValueError, match="^out"):
        gnprl.train({"subnodes": 2, "run.seed": 3}, out=out, preset="tiny")
    again = gnprl.train({"subnodes": 2, "run.seed": 3}, out=out, preset="tiny", resume=True)
    assert again == result
    # The same run from a TOML file gives the same numbers.
    other = gnprl.train(out / "config.toml", out=tmp_path / "from-file")
    assert other["history"] == result["history"]


def test_train_releases_the_gil(tmp_path):
    """Another Python thread runs while training: it ticks all through the run, not only
    around it (a run that held the GIL would let no tick in between its start and end)."""
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            stop.wait(0.001)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        started = time.perf_counter()
        # About 0.3 s here: long enough that even a much faster machine spends many ticks in it.
        gnprl.train({"evolution.generations": 100, "population": 100}, out=tmp_path / "r", preset="tiny")
        ended = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    # The middle half of the run, so that ticks just before the call or just after it do not count.
    quarter = (ended - started) / 4
    inside = [t for t in ticks if started + quarter < t < ended - quarter]
    assert len(inside) >= 5, (len(inside), ended - started)


def test_an_exception_in_progress_stops_training_with_a_checkpoint(tmp_path):
    def boom(p):
        if p["generation"] == 1:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        gnprl.train({"evolution.generations": 5}, out=tmp_path / "r", preset="tiny", progress=boom)
    assert (tmp_path / "r" / "checkpoint.json").is_file()
    resumed = gnprl.train({"evolution.generations": 5}, out=tmp_path / "r", preset="tiny", resume=True)
    fresh = gnprl.train({"evolution.generations": 5}, out=tmp_path / "fresh", preset="tiny")
    assert resumed["history"] == fresh["history"]


@pytest.mark.parametrize(
    "call, argument",
    [
        (lambda t: gnprl.test(t / "missing.json"), "path"),
        (lambda t: gnprl.test(RUN02 / "config.toml"), "path"),
        (lambda t: gnprl.test(RUN02 / "best.json", "sim3"), "scenario"),
        (lambda t: gnprl.test(RUN02 / "best.json", faults="x"), "faults"),
        (lambda t: gnprl.test(RUN02 / "best.json", faults="900:2", length=500), "faults"),
        (lambda t: gnprl.test(RUN02 / "best.json", length=500), "length"),
        (lambda t: gnprl.test(RUN02 / "best.json", arena="nowhere"), "arena"),
        (lambda t: gnprl.test(RUN02 / "best.json", config=t / "none.toml"), "config"),
        (lambda t: gnprl.test(RUN02 / "best.json", seed=-1), "seed"),
        (lambda t: gnprl.test(RUN02 / "best.json", fault_order="left"), "fault_order"),
        (lambda t: gnprl.test(RUN02 / "best.json", fault_order=2), "fault_order"),
        (lambda t: gnprl.test(3), "path"),
        (lambda t: gnprl.load(t / "missing.json"), "path"),
        (lambda t: gnprl.load(None), "path"),
        (lambda t: gnprl.train({"learning.gama": 0.3}, out=t / "a"), "config"),
        (lambda t: gnprl.train({"learning": {"gamma": 1.5}}, out=t / "a"), "config"),
        (lambda t: gnprl.train({"subnodes": "many"}, out=t / "a"), "config"),
        (lambda t: gnprl.train({"evolution.generations": None}, out=t / "a"), "config"),
        (lambda t: gnprl.train({"task.arena": "nowhere"}, out=t / "a"), "config"),
        (lambda t: gnprl.train(t / "none.toml", out=t / "a"), "config"),
        (lambda t: gnprl.train(None, out=t / "a", preset="huge"), "preset"),
        (lambda t: gnprl.train(None, out=None), "out"),
        (lambda t: gnprl.train(None, out=t / "a", progress=3), "progress"),
        (lambda t: gnprl.parse_faults("paper", 0), "max_steps"),
    ],
)
def test_bad_arguments_raise_an_exception_naming_the_argument(tmp_path, call, argument):
    with pytest.raises((ValueError, TypeError)) as e:
        call(tmp_path)
    assert str(e.value).startswith(argument), str(e.value)


def test_ctrl_c_during_training_stops_after_the_generation_with_a_checkpoint(tmp_path):
    """SIGINT while the GIL is released: the next generation's check raises KeyboardInterrupt,
    and the run's checkpoint is on disk."""
    import os
    import signal

    # Python's own Ctrl-C handler, whatever the test was started with: a shell starts background
    # jobs with SIGINT ignored, and then Python installs none.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gnprl.train(
                {"evolution.generations": 100_000, "population": 60},
                out=tmp_path / "r",
                preset="tiny",
            )
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    checkpoint = json.loads((tmp_path / "r" / "checkpoint.json").read_text())
    assert 0 < checkpoint["generation"] < 100_000
