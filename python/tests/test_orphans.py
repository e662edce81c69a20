"""No orphans: when the parent of the study's workers or of ``gnprl.evolve``'s async copies is
killed, no child process goes on (each ends within seconds) and every file left parses."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

#: A study whose two runs would each train for many minutes (5,000,000 episodes of GNP-RL on
#: CartPole-v1, in Rust with the GIL released: the hardest case for a watch written in Python).
STUDY = """
import sys
from gnprl.study import EnvPlan, SIZES, Size, train_all

SIZES["orphans"] = Size(runs=2, envs=(EnvPlan("CartPole-v1", 5_000_000, 475.0, 3, 2, 0.5),))
train_all(sys.argv[1], "orphans", workers=2, methods=["gnp-rl-2"], tracks=("episodes",),
          log=lambda message: print(message, flush=True))
"""

#: gnprl.evolve stepping its copies in worker processes (gymnasium.vector.AsyncVectorEnv), whose
#: 5th step takes a minute: a worker that only noticed its parent's death once back from its
#: step would outlive it by that long.
EVOLVE = """
import multiprocessing, sys, time
import gymnasium as gym
import gnprl

class Slow(gym.Wrapper):
    steps = 0

    def step(self, action):
        Slow.steps += 1
        # In a worker process only (the parent steps a copy of its own too).
        if Slow.steps == 5 and multiprocessing.parent_process() is not None:
            print("a long step", flush=True)
            time.sleep(60)
        return self.env.step(action)

gnprl.evolve(lambda: Slow(gym.make("CartPole-v1")), 2, population=40, generations=10_000, episodes=1,
             stop_at=None, slots=2, vectorization="async", checkpoint_dir=sys.argv[1],
             progress=lambda p: print("generation", p["generation"], flush=True))
"""


def _children(pid: int) -> list:
    """The pids of the living processes whose parent is ``pid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        # pid (comm) state ppid ...: comm may hold spaces, so split after its closing paren.
        state, ppid = stat.rsplit(")", 1)[1].split()[:2]
        if int(ppid) == pid and state != "Z":
            out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _kill_parent_and_watch_children(script: str, out: Path, ready: str, children: int) -> list:
    """Starts ``script``, waits for a line starting with ``ready`` and ``children`` child
    processes, kills the parent with SIGKILL and returns the children still alive 10 s later."""
    parent = subprocess.Popen([sys.executable, "-c", script, str(out)], stdout=subprocess.PIPE,
                              text=True, start_new_session=True)
    try:
        for line in parent.stdout:
            if line.startswith(ready):
                break
        deadline = time.monotonic() + 60
        workers = _children(parent.pid)
        while len(workers) < children and time.monotonic() < deadline:
            time.sleep(0.1)
            workers = _children(parent.pid)
        assert len(workers) >= children, f"only {workers} of {children} workers started"
        # Into their work: training in Rust, stepping their environments.
        time.sleep(2)
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        return [w for w in workers if _alive(w)]
    finally:
        # Whatever the outcome, nothing of the test outlives it.
        try:
            os.killpg(parent.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _assert_every_file_parses(out: Path) -> None:
    for path in out.rglob("*"):
        if path.is_file() and not path.name.startswith("."):
            if path.suffix == ".json":
                json.loads(path.read_text())
            elif path.suffix in (".csv", ".toml"):
                assert path.read_text().endswith("\n"), path


def test_the_study_s_workers_end_with_their_parent(tmp_path):
    pytest.importorskip("optuna")  # the study's requirements (python/requirements-study.txt)
    started = time.time()
    survivors = _kill_parent_and_watch_children(STUDY, tmp_path / "study", "training:", 2)
    assert survivors == [], f"workers {survivors} went on after their parent died"
    _assert_every_file_parses(tmp_path / "study")
    # The workers' temporary run directories went with them.
    left = [p for p in Path(tempfile.gettempdir()).glob("gnprl-study-*") if p.stat().st_mtime >= started]
    assert left == [], left


def test_evolve_s_async_copies_end_with_their_parent(tmp_path):
    survivors = _kill_parent_and_watch_children(EVOLVE, tmp_path / "run", "a long step", 2)
    assert survivors == [], f"environment workers {survivors} went on after their parent died"
    _assert_every_file_parses(tmp_path / "run")
