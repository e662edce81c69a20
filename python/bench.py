"""Steps per second of the gnprl environments from Python, on one core.

    python python/bench.py [--quick] [--json FILE]

Measures, each as the best and the median of several rounds (the machine is shared, so the best
round is the closest to the cost of the code):

* ``KheperaWallEnv.step`` called directly, with a fixed array of actions (the binding's cost:
  one call into Rust, a new observation array and info dict per step);
* the same environment through ``gymnasium.make`` (Gymnasium's checking wrappers on top);
* ``KheperaWallVectorEnv.step`` with 16 to 1024 robots per call (steps counted per robot);
* Gymnasium's own CartPole-v1 (``gymnasium.make``) stepped with fixed random actions, and a
  GNP-RL program's ``GymProgram.act`` and ``reward`` over recorded CartPole observations: the
  Python path's cost per step beside the environment's own;
* ``gnprl.evolve`` training on Gymnasium's CartPole-v1 stepped in Python (made by a function,
  8 copies, the paper's selection so that every step is a training step): environment steps
  per second of the whole run, Rust's trainer asking Python's copies for every step.

The actions are runs of random wheel speeds drawn once, mostly forward, so that the robot reaches
walls and the simulator casts rays as it does in training (docs/PERFORMANCE.md has the
simulator's own numbers, from ``gnprl bench``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

# Run as a script, this file's directory (python/) comes first on sys.path, and its gnprl/ — the
# package's source, without the compiled extension — would hide the installed package.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != _HERE]

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import gnprl  # noqa: E402


def actions(steps: int, seed: int = 0) -> np.ndarray:
    """Runs of 5 to 40 steps of random (left, right) speeds in -3..10, as an int64 array."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < steps:
        pair = rng.integers(-3, 11, size=2)
        out.extend([pair] * int(rng.integers(5, 40)))
    return np.array(out[:steps], dtype=np.int64)


def single(env, plan: np.ndarray) -> float:
    """Steps per second of `env.step` over `plan` (reset at truncation, not timed apart)."""
    env.reset(seed=1)
    step, reset = env.step, env.reset
    rows = list(plan)
    start = time.perf_counter()
    for a in rows:
        if step(a)[3]:
            reset()
    return len(rows) / (time.perf_counter() - start)


def vector(num_envs: int, steps: int) -> float:
    """Robot steps per second of a vector environment of `num_envs` robots."""
    env = gnprl.KheperaWallVectorEnv(num_envs=num_envs)
    env.reset(seed=1)
    plans = np.stack([actions(steps, seed=i) for i in range(num_envs)], axis=1)
    start = time.perf_counter()
    for a in plans:
        env.step(a)
    return steps * num_envs / (time.perf_counter() - start)


def cartpole(steps: int) -> float:
    """Steps per second of Gymnasium's CartPole-v1 with random actions (resets included)."""
    env = gym.make("CartPole-v1")
    plan = [int(a) for a in np.random.default_rng(0).integers(0, 2, steps)]
    env.reset(seed=1)
    step, reset = env.step, env.reset
    start = time.perf_counter()
    for a in plan:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
    return steps / (time.perf_counter() - start)


def program_calls(program, observations: list) -> float:
    """``GymProgram.act`` and ``reward`` calls per second over recorded observations."""
    program.reset(1)
    act, give = program.act, program.reward
    start = time.perf_counter()
    for obs in observations:
        act(obs)
        give(1.0, False, False)
    return len(observations) / (time.perf_counter() - start)


def observations(steps: int) -> list:
    """CartPole-v1's observations under random actions, as float32 arrays."""
    env = gym.make("CartPole-v1")
    obs, _ = env.reset(seed=2)
    out = []
    for a in np.random.default_rng(1).integers(0, 2, steps):
        out.append(obs)
        obs, _, terminated, truncated, _ = env.step(int(a))
        if terminated or truncated:
            obs, _ = env.reset()
    return out


def evolve_stepped(generations: int) -> float:
    """Environment steps per second of ``gnprl.evolve`` on CartPole-v1 stepped in Python."""
    selection = {"gnp": {"episode": {"rescore_top": 0, "rescore_episodes": 0}},
                 "run": {"champion": "last-best", "confirmation_episodes": 0}}
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        gnprl.evolve(lambda: gym.make("CartPole-v1"), 2, population=100, generations=generations,
                     episodes=1, seed=1, stop_at=None, checkpoint_dir=out, config=selection, slots=8)
        seconds = time.perf_counter() - start
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            steps = json.load(f)["steps"]
    return steps / seconds


def rounds(measure, count: int) -> dict:
    values = [measure() for _ in range(count)]
    return {"best": max(values), "median": statistics.median(values), "rounds": count}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer, shorter rounds (seconds)")
    parser.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    args = parser.parse_args(argv)
    count, steps = (3, 50_000) if args.quick else (7, 300_000)
    plan = actions(steps)
    results = {
        "KheperaWallEnv.step": rounds(lambda: single(gnprl.KheperaWallEnv(max_steps=1000), plan), count),
        "gymnasium.make(...).step": rounds(
            lambda: single(gym.make(gnprl.ENV_ID, max_steps=1000), plan), count
        ),
    }
    for n in (16, 64, 256, 1024):
        results[f"KheperaWallVectorEnv({n}).step"] = rounds(
            lambda n=n: vector(n, max(200, steps // n)), count
        )
    # A small trained program: its cost per step is its nodes', whatever it learned.
    program = gnprl.evolve("CartPole-v1", 2, population=50, generations=10, episodes=1, seed=1, stop_at=None)
    recorded = observations(steps)
    results["CartPole-v1 step (Gymnasium)"] = rounds(lambda: cartpole(steps), count)
    results["GymProgram.act + reward"] = rounds(lambda: program_calls(program, recorded), count)
    results["gnprl.evolve, CartPole-v1 in Python"] = rounds(
        lambda: evolve_stepped(10 if args.quick else 30), count
    )
    gym_alone = 1 / results["CartPole-v1 step (Gymnasium)"]["best"]
    overhead = 1 / results["GymProgram.act + reward"]["best"]
    width = max(map(len, results))
    print(f"gnprl {gnprl.__version__}: steps per second, one core ({count} rounds)")
    for name, r in results.items():
        print(f"{name:<{width}}  best {r['best']:>12,.0f}  median {r['median']:>12,.0f}")
    print(
        f"GymProgram.act + reward: {overhead * 1e6:.2f} µs per step, against {gym_alone * 1e6:.2f} µs "
        f"for Gymnasium's own CartPole-v1 step: +{overhead / gym_alone:.0%} (best rounds)"
    )
    stepped = 1 / results["gnprl.evolve, CartPole-v1 in Python"]["best"]
    print(
        f"gnprl.evolve on CartPole-v1 stepped in Python: {stepped * 1e6:.2f} µs per environment "
        f"step, Gymnasium's own step included (best round)"
    )
    results["gym_program_overhead_seconds_per_step"] = overhead
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    return results


if __name__ == "__main__":
    main()
