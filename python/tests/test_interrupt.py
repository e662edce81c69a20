"""Kills: ``gnprl.evolve`` on an environment stepped in Python, killed with SIGKILL or stopped
by Ctrl-C at several moments, then resumed, writes the uninterrupted run's ``best.json`` byte
for byte and never leaves a file cut short."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

#: A run in a process of its own: Acrobot-v1 made by a function (so stepped in Python, its
#: episodes up to 500 steps long: a generation lasts long enough for a signal to land inside
#: the run), every generation printed as it ends.
SCRIPT = """
import signal, sys
import gymnasium as gym
import gnprl

# Ctrl-C as an interactive terminal delivers it: a test run in the background inherits SIGINT
# ignored, and Python then installs no KeyboardInterrupt handler.
signal.signal(signal.SIGINT, signal.default_int_handler)

gnprl.evolve(
    lambda: gym.make("Acrobot-v1"), 2, population=16, generations=12, episodes=1, seed=4,
    stop_at=None, checkpoint_dir=sys.argv[1], resume=sys.argv[2] == "resume",
    # The library's selection (the elite re-scored, a validated champion), on fewer episodes
    # than its defaults so that the test stays short.
    config={"run": {"checkpoint_every": 1, "validation_episodes": 10},
            "gnp": {"episode": {"rescore_top": 2, "rescore_episodes": 3}}},
    progress=lambda p: print(p["generation"], flush=True),
)
"""


def _run(out: Path, resume: bool, stop_at_generation: int | None = None, sig=signal.SIGKILL) -> tuple[int, str]:
    """Runs the script (``resume``: continuing the run in ``out``); with
    ``stop_at_generation``, sends ``sig`` once that many generations are reported. Returns the
    exit code (negative: the signal that ended it) and what the run printed to stderr."""
    child = subprocess.Popen(
        [sys.executable, "-c", SCRIPT, str(out), "resume" if resume else "fresh"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    signalled = False
    for line in child.stdout:
        if stop_at_generation is not None and not signalled and int(line) >= stop_at_generation:
            child.send_signal(sig)
            signalled = True
    child.stdout.close()
    stderr = child.stderr.read()
    code = child.wait()
    assert stop_at_generation is None or signalled, f"the run ended before generation {stop_at_generation}: {stderr}"
    return code, stderr


def _assert_complete(out: Path) -> None:
    """Every result file left parses: JSON whole, CSV and TOML ending with a full line (a
    writer killed mid-write leaves at most a hidden ``*.tmp``, which a resumed run removes)."""
    for path in out.iterdir():
        if path.suffix == ".json":
            json.loads(path.read_text())
        elif path.suffix in (".csv", ".toml"):
            assert path.read_text().endswith("\n"), path


def _straight(tmp_path: Path) -> bytes:
    out = tmp_path / "straight"
    code, stderr = _run(out, resume=False)
    assert code == 0, stderr
    return (out / "best.json").read_bytes()


def test_evolve_in_python_killed_at_three_moments_resumes_to_the_same_best_json(tmp_path):
    expected = _straight(tmp_path)
    out = tmp_path / "killed"
    for i, generation in enumerate([1, 4, 8]):
        code, stderr = _run(out, resume=i > 0, stop_at_generation=generation)
        assert code == -signal.SIGKILL, stderr
        _assert_complete(out)
        assert (out / "checkpoint.json").is_file()
    code, stderr = _run(out, resume=True)
    assert code == 0, stderr
    assert (out / "best.json").read_bytes() == expected
    assert not [p.name for p in out.iterdir() if p.name.endswith(".tmp")]


def test_evolve_in_python_stopped_by_ctrl_c_resumes_to_the_same_best_json(tmp_path):
    expected = _straight(tmp_path)
    out = tmp_path / "stopped"
    for i, generation in enumerate([2, 7]):
        code, stderr = _run(out, resume=i > 0, stop_at_generation=generation, sig=signal.SIGINT)
        # KeyboardInterrupt ends the interpreter as the signal would.
        assert code != 0 and "KeyboardInterrupt" in stderr, (code, stderr)
        _assert_complete(out)
    code, stderr = _run(out, resume=True)
    assert code == 0, stderr
    assert (out / "best.json").read_bytes() == expected
    assert not [p.name for p in out.iterdir() if p.name.endswith(".tmp")]
