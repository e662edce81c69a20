#!/usr/bin/env python3
"""Writes crates/envs/tests/fixtures/reference.json: Gymnasium's own numbers for gnprl-envs' tests.

What it records, for CartPole-v1, MountainCar-v0, Acrobot-v1, Pendulum-v1 and
MountainCarContinuous-v0, each made with `gymnasium.make(id)` (so with the wrappers `make` adds:
PassiveEnvChecker, OrderEnforcing, TimeLimit):

* `resets`: `reset(seed=s)` for 100 small seeds and a few large ones (above 2**32, 2**63, 2**64 - 1):
  the float32 observation and `env.unwrapped.state` widened to float64.
* `episodes`: one environment per id stepped through a fixed list of episodes in order. Each
  episode starts with `reset(seed=s)`, or with `reset()` (no seed, "seed": null), which draws
  from the generator the previous episodes left. It runs until `terminated or truncated`, then
  `extra` more steps (Gymnasium lets a caller step on; gnprl-envs mirrors what happens then).
  Actions come from `random.Random(k)` (k written out) or from a simple fixed policy of the
  observation ("pump", "balance", ...) chosen to reach termination, truncation, the clipping
  branches and the left wall; every action taken is written out, so a replay needs no policy.
  Per step: the observation (float32), `env.unwrapped.state` (widened to float64), the reward
  (as a Python float), `terminated`, `truncated`.
* `cartpole_semi_implicit`: CartPole episodes with `kinematics_integrator` switched from "euler".
* `crafted`: one step each from states set by hand (`env.unwrapped.state = ...`), for the
  branches that play rarely reaches.
* `seeding`: numpy's SeedSequence words, PCG64's state after seeding, its first raw outputs,
  `default_rng(s).random(5)` and the uniform draws the environments make.
* `trig_f32`: numpy's float32 `np.sin`/`np.cos` (Acrobot's reset observation takes the cosine and
  sine of a float32 state, which numpy computes with its own SIMD polynomial on CPUs with FMA3).

Floats are written as hex bit patterns (8 digits for float32, 16 for float64, the digits of one
episode's field concatenated), so that the Rust tests compare bit for bit.

How to run, from the repository's root. The committed fixture came from gymnasium 1.4.0 and
numpy 2.4.6 on CPython 3.11, glibc 2.36, x86-64 with AVX2 and FMA3 (its "versions" and
"numpy_cpu" fields say so; numpy's float32 trigonometry differs on an x86-64 CPU without
AVX2/FMA3, and another C library's `sin`/`cos`/`pow` may differ in the last bit). The output is
deterministic: the same versions give the same file.

    python3 -m venv /tmp/envs-venv
    /tmp/envs-venv/bin/pip install numpy==2.4.6 gymnasium==1.4.0
    /tmp/envs-venv/bin/python crates/envs/tools/reference.py > crates/envs/tests/fixtures/reference.json

It prints a coverage summary (branches reached per id) to stderr.
"""

import json
import platform
import random
import struct
import sys

import gymnasium
import numpy as np

CARTPOLE, MOUNTAIN_CAR, ACROBOT, PENDULUM, CONTINUOUS = (
    "CartPole-v1",
    "MountainCar-v0",
    "Acrobot-v1",
    "Pendulum-v1",
    "MountainCarContinuous-v0",
)
IDS = [CARTPOLE, MOUNTAIN_CAR, ACROBOT, PENDULUM, CONTINUOUS]
LARGE_SEEDS = [2**31 - 1, 2**32 - 1, 2**32, 2**32 + 5, 123456789012345, 2**63, 2**64 - 1]
RESET_SEEDS = list(range(100)) + LARGE_SEEDS


def f32_hex(x):
    return "%08x" % int(np.float32(x).view(np.uint32))


def f64_hex(x):
    return "%016x" % struct.unpack("<Q", struct.pack("<d", float(x)))[0]


def state_of(env):
    return [float(v) for v in env.unwrapped.state]


# Policies: functions (obs, step, rng) -> action. Continuous ones return a Python float that is
# then rounded to float32 (the action space's dtype) before Gymnasium sees it.
def special_or_uniform(rng, bound):
    """Mostly uniform over 1.5x the action range; sometimes a boundary or an edge case."""
    if rng.random() < 0.15:
        return rng.choice(
            [0.0, -0.0, bound, -bound, 1.0, -1.0, 2 * bound, -2 * bound, 1e-30, 100.0, 1e30]
        )
    return rng.uniform(-1.5 * bound, 1.5 * bound)


POLICIES = {
    CARTPOLE: {
        "random": lambda o, n, r: r.randrange(2),
        "balance": lambda o, n, r: 1 if o[2] + 0.5 * o[3] + 0.05 * o[0] + 0.1 * o[1] > 0 else 0,
        "balance_noisy": lambda o, n, r: r.randrange(2)
        if r.random() < 0.25
        else (1 if o[2] + 0.5 * o[3] + 0.05 * o[0] + 0.1 * o[1] > 0 else 0),
        "wobbly": lambda o, n, r: r.randrange(2)
        if r.random() < 0.6
        else (1 if o[2] + 0.5 * o[3] + 0.05 * o[0] + 0.1 * o[1] > 0 else 0),
    },
    MOUNTAIN_CAR: {
        "random": lambda o, n, r: r.randrange(3),
        "pump": lambda o, n, r: 2 if o[1] >= 0 else 0,
        "left_wall": lambda o, n, r: 1 if o[1] >= 0 else 0,
        "left_then_pump": lambda o, n, r: 0 if n < 30 else (2 if o[1] >= 0 else 0),
    },
    ACROBOT: {
        "random": lambda o, n, r: r.randrange(3),
        "pump": lambda o, n, r: 2 if o[5] >= 0 else 0,
        "pump_noisy": lambda o, n, r: r.randrange(3) if r.random() < 0.2 else (2 if o[5] >= 0 else 0),
    },
    PENDULUM: {
        "random": lambda o, n, r: special_or_uniform(r, 2.0),
        "spin": lambda o, n, r: 2.0 if o[2] >= 0 else -2.0,
        "spin_over": lambda o, n, r: (3.0 if o[2] >= 0 else -2.5) + r.uniform(-0.2, 0.2),
    },
    CONTINUOUS: {
        "random": lambda o, n, r: special_or_uniform(r, 1.0),
        "pump": lambda o, n, r: 1.0 if o[1] >= 0 else -1.0,
        "pump_partial": lambda o, n, r: (0.8 if o[1] >= 0 else -1.2) + r.uniform(-0.3, 0.3),
        "left_wall": lambda o, n, r: 0.3 if o[1] >= 0 else -1.0,
        "left_wall_hard": lambda o, n, r: -1.0 if n < 60 else (0.2 if o[1] >= 0 else -1.0),
    },
}

# The episodes per id, in order: (seed or None, policy, extra steps after the end). Long random
# episodes (Acrobot's 500 steps, MountainCarContinuous' 999) are few, and CartPole's balancing
# policies few, to keep the fixture below 2 MB.
SEEDED_EPISODES = {CARTPOLE: 20, MOUNTAIN_CAR: 16, ACROBOT: 16, PENDULUM: 12, CONTINUOUS: 20}
LONG_EXTRA = {MOUNTAIN_CAR: 1, ACROBOT: 4, CONTINUOUS: 3}  # an episode stepped on long after its end


def plan(env_id):
    policies = list(POLICIES[env_id])
    episodes = []
    for k in range(SEEDED_EPISODES[env_id]):
        if env_id in (ACROBOT, CONTINUOUS) and k >= 2:
            policy = policies[1 + k % (len(policies) - 1)]  # the terminating policies
        elif env_id == CARTPOLE and k >= 3:
            policy = "random" if k % 2 == 0 else "wobbly"
        else:
            policy = policies[k % len(policies)]
        extra = 30 if (env_id == CARTPOLE and k < 4) else 3
        if LONG_EXTRA.get(env_id) == k:
            extra = 150 if env_id != ACROBOT else 400
        episodes.append((k, policy, extra))
        if k < 3:
            episodes.append((None, policies[(k + 1) % len(policies)], 2))
    episodes.append((2**63, "random", 2))
    return episodes


def coverage_events(env_id, state, action, terminated, truncated):
    events = []
    if terminated:
        events.append("terminated")
    if truncated:
        events.append("truncated")
    if env_id == MOUNTAIN_CAR:
        if state[0] == -1.2:
            events.append("left wall")
        if abs(state[1]) == 0.07:
            events.append("speed limit")
    if env_id == CONTINUOUS:
        if np.float32(state[0]) == np.float32(-1.2):
            events.append("left wall")
        if np.float32(abs(state[1])) == np.float32(0.07):
            events.append("speed limit")
        if abs(action) > 1.0:
            events.append("force clipped")
        if abs(action) == 1.0:
            events.append("force at bound")
    if env_id == PENDULUM:
        if abs(state[1]) == 8.0:
            events.append("speed limit")
        if abs(action) > 2.0:
            events.append("torque clipped")
    if env_id == ACROBOT:
        if abs(state[2]) == 4 * np.pi or abs(state[3]) == 9 * np.pi:
            events.append("speed limit")
    return events


def record_episodes(env_id, episodes=None, integrator=None, random_base=0):
    env = gymnasium.make(env_id)
    if integrator is not None:
        env.unwrapped.kinematics_integrator = integrator
    continuous = env_id in (PENDULUM, CONTINUOUS)
    out, coverage = [], {}
    for index, (seed, policy_name, extra) in enumerate(episodes or plan(env_id)):
        rng_seed = random_base + 1000 * IDS.index(env_id) + index
        rng = random.Random(rng_seed)
        policy = POLICIES[env_id][policy_name]
        obs, _ = env.reset(seed=seed) if seed is not None else env.reset()
        ep = {
            "seed": seed,
            "policy": policy_name,
            "random_seed": rng_seed,
            "extra": extra,
            "reset_obs": "".join(f32_hex(v) for v in obs),
            "reset_state": "".join(f64_hex(v) for v in state_of(env)),
        }
        actions, obs_hex, state_hex, rewards, term, trunc = [], [], [], [], [], []
        reward_types = set()
        n, after_end = 0, None
        while after_end is None or after_end < extra:
            a = policy(obs, n, rng)
            if continuous:
                a32 = np.float32(a)
                actions.append(f32_hex(a32))
                obs, reward, terminated, truncated, _ = env.step(np.array([a32], dtype=np.float32))
                a_value = float(a32)
            else:
                actions.append(str(a))
                obs, reward, terminated, truncated, _ = env.step(a)
                a_value = a
            reward_types.add(type(reward).__module__ + "." + type(reward).__name__)
            state = state_of(env)
            obs_hex.append("".join(f32_hex(v) for v in obs))
            state_hex.append("".join(f64_hex(v) for v in state))
            rewards.append(f64_hex(reward))
            term.append("1" if terminated else "0")
            trunc.append("1" if truncated else "0")
            phase = "after end" if after_end is not None else "episode"
            for e in coverage_events(env_id, state, a_value, terminated, truncated):
                coverage[phase + ": " + e] = coverage.get(phase + ": " + e, 0) + 1
            n += 1
            if after_end is not None:
                after_end += 1
            elif terminated or truncated:
                after_end = 0
        ep.update(
            {
                "steps": n,
                "actions": "".join(actions),
                "obs": "".join(obs_hex),
                "state": "".join(state_hex),
                "reward": "".join(rewards),
                "terminated": "".join(term),
                "truncated": "".join(trunc),
                "reward_types": sorted(reward_types),
            }
        )
        out.append(ep)
    env.close()
    return out, coverage


# States set by hand (`env.unwrapped.state = np.array(state, dtype=np.float64)` after a reset),
# then one step each: the branches random play rarely reaches (walls, speed limits, thresholds
# met exactly, angles far outside [-pi, pi]).
PI = float(np.pi)
CRAFTED = {
    CARTPOLE: [
        ([2.39, 1.0, 0.0, 0.0], 1),
        ([-2.39, -1.0, 0.0, 0.0], 0),
        ([0.0, 0.0, 0.2094, 0.1], 1),
        ([0.0, 0.0, -0.2094, -0.1], 0),
        ([0.0, 0.0, 12 * 2 * PI / 360, 0.0], 1),
        ([2.4, 0.0, 0.0, 0.0], 0),
        ([1e3, -5e2, 3.0, 40.0], 1),
        ([0.0, 0.0, 1e6, 0.0], 0),
    ],
    MOUNTAIN_CAR: [
        ([-1.19, -0.02], 0),
        ([-1.2, 0.0], 0),
        ([-0.5, 0.069], 2),
        ([-0.5, -0.069], 0),
        ([0.49, 0.011], 2),
        ([0.59, 0.03], 2),
        ([0.5, -0.0001], 2),
        ([0.5, 0.0], 1),
    ],
    ACROBOT: [
        ([3.1, -3.1, 12.5, 28.2], 2),
        ([-3.1, 3.1, -12.5, -28.2], 0),
        ([10.0, -10.0, 0.0, 0.0], 1),
        ([PI, -PI, 0.0, 0.0], 1),
        ([0.0, 0.0, 0.0, 0.0], 1),
        ([3.0, 0.0, 0.0, 0.0], 1),
        ([100.0, 50.0, 12.566370614359172, -28.274333882308138], 2),
    ],
    PENDULUM: [
        ([100.0, 7.9], 2.0),
        ([-100.0, -7.9], -2.0),
        ([PI, 0.0], 0.0),
        ([-PI, 0.0], 0.0),
        ([3 * PI, 1.0], 3.0),
        ([0.0, 0.0], 0.0),
        ([1e10, 0.0], 0.5),
        ([-0.0, -0.0], -0.0),
    ],
    CONTINUOUS: [
        ([-1.19, -0.02], -1.0),
        ([-1.2, 0.0], -0.5),
        ([-0.5, 0.0695], 1.0),
        ([-0.5, -0.0695], -1.0),
        ([0.44, 0.011], 1.0),
        ([0.59, 0.05], 1.0),
        ([0.45, 0.0], 0.0),
        ([0.44, 0.011], 2.0),
        ([-0.5, 0.0695], 0.999),
    ],
}


def record_crafted(env_id):
    env = gymnasium.make(env_id)
    continuous = env_id in (PENDULUM, CONTINUOUS)
    out = []
    for state, action in CRAFTED[env_id]:
        env.reset(seed=0)
        env.unwrapped.state = np.array(state, dtype=np.float64)
        if continuous:
            a32 = np.float32(action)
            obs, reward, terminated, truncated, _ = env.step(np.array([a32], dtype=np.float32))
            action_text = f32_hex(a32)
        else:
            obs, reward, terminated, truncated, _ = env.step(action)
            action_text = str(action)
        out.append(
            {
                "from": "".join(f64_hex(v) for v in state),
                "action": action_text,
                "obs": "".join(f32_hex(v) for v in obs),
                "state": "".join(f64_hex(v) for v in state_of(env)),
                "reward": f64_hex(reward),
                "terminated": bool(terminated),
            }
        )
    env.close()
    return out


def record_resets(env_id):
    env = gymnasium.make(env_id)
    obs_hex, state_hex = [], []
    for seed in RESET_SEEDS:
        obs, _ = env.reset(seed=seed)
        obs_hex.append("".join(f32_hex(v) for v in obs))
        state_hex.append("".join(f64_hex(v) for v in state_of(env)))
    env.close()
    return {"seeds": RESET_SEEDS, "obs": obs_hex, "state": state_hex}


def record_seeding():
    out = []
    for seed in [0, 1, 2, 42, 12345, 2**32 - 1, 2**32, 2**32 + 5, 2**63, 2**64 - 1]:
        seq = np.random.SeedSequence(seed)
        bitgen = np.random.PCG64(np.random.SeedSequence(seed))
        st = bitgen.state["state"]
        raw = np.random.PCG64(np.random.SeedSequence(seed)).random_raw(5)
        rng = np.random.default_rng(seed)
        doubles = rng.random(5)
        cartpole = np.random.default_rng(seed).uniform(low=-0.05, high=0.05, size=(4,))
        scalar = np.random.default_rng(seed).uniform(low=-0.6, high=-0.4)
        high = np.array([np.pi, 1.0])
        arrays = np.random.default_rng(seed).uniform(low=-high, high=high)
        out.append(
            {
                "seed": seed,
                "words": [int(w) for w in np.random.bit_generator._coerce_to_uint32_array(seed)],
                "pool": [int(w) for w in seq.pool],
                "generate_state_8": [int(w) for w in seq.generate_state(8)],
                "pcg_state": "%032x" % st["state"],
                "pcg_inc": "%032x" % st["inc"],
                "raw": ["%016x" % int(v) for v in raw],
                "random": "".join(f64_hex(v) for v in doubles),
                "uniform_4": "".join(f64_hex(v) for v in cartpole),
                "uniform_scalar": f64_hex(scalar),
                "uniform_arrays": "".join(f64_hex(v) for v in arrays),
            }
        )
    # A seed wider than 64 bits and a word list, through SeedSequence's general path.
    for entropy in [2**100 + 7, [1, 2, 3, 4, 5, 6]]:
        seq = np.random.SeedSequence(entropy)
        out.append(
            {
                "entropy_words": [int(w) for w in np.random.bit_generator._coerce_to_uint32_array(entropy)],
                "generate_state_8": [int(w) for w in seq.generate_state(8)],
                "raw": ["%016x" % int(v) for v in np.random.PCG64(seq).random_raw(3)],
            }
        )
    return out


def record_trig_f32():
    rng = random.Random(7)
    xs = [rng.uniform(-0.1, 0.1) for _ in range(1000)]
    xs += [rng.uniform(-10.0, 10.0) for _ in range(1000)]
    xs += [rng.uniform(-2e5, 2e5) for _ in range(100)]  # past Cody-Waite's range: libm's sinf/cosf
    xs += [0.0, -0.0, 0.1, -0.1, 71476.0625, 71476.07, 117435.992, 117436.0, float("inf"), float("nan")]
    x = np.array(xs, dtype=np.float32)
    # One call per value, as Acrobot's `cos(s[0])` on a float32 scalar, and once over the array.
    sin_scalar = [np.sin(v) for v in x]
    cos_scalar = [np.cos(v) for v in x]
    assert all(
        np.float32(a).view(np.uint32) == np.float32(b).view(np.uint32)
        for a, b in zip(sin_scalar, np.sin(x))
    ), "numpy's float32 sin differs between a scalar and an array"
    return {
        "x": "".join(f32_hex(v) for v in x),
        "sin": "".join(f32_hex(v) for v in sin_scalar),
        "cos": "".join(f32_hex(v) for v in cos_scalar),
    }


def main():
    from numpy._core._multiarray_umath import __cpu_features__

    fixture = {
        "generated_by": "crates/envs/tools/reference.py",
        "versions": {
            "gymnasium": gymnasium.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "libc": " ".join(platform.libc_ver()),
            "machine": platform.machine(),
        },
        "numpy_cpu": sorted(k for k, v in __cpu_features__.items() if v and k in ("AVX2", "FMA3", "AVX512F")),
        "seeding": record_seeding(),
        "trig_f32": record_trig_f32(),
        "resets": {},
        "episodes": {},
        "crafted": {},
        "cartpole_semi_implicit": None,
        "coverage": {},
    }
    for env_id in IDS:
        fixture["resets"][env_id] = record_resets(env_id)
        episodes, coverage = record_episodes(env_id)
        fixture["episodes"][env_id] = episodes
        fixture["crafted"][env_id] = record_crafted(env_id)
        fixture["coverage"][env_id] = dict(sorted(coverage.items()))
        steps = sum(e["steps"] for e in episodes)
        print(f"{env_id}: {len(episodes)} episodes, {steps} steps, {coverage}", file=sys.stderr)
    # CartPole with `env.unwrapped.kinematics_integrator` set to anything but "euler".
    semi_plan = [(0, "random", 3), (1, "balance", 3), (2, "wobbly", 3), (None, "random", 3)]
    fixture["cartpole_semi_implicit"], coverage = record_episodes(
        CARTPOLE, semi_plan, integrator="semi-implicit euler", random_base=100_000
    )
    print(f"CartPole-v1 semi-implicit: {coverage}", file=sys.stderr)
    json.dump(fixture, sys.stdout, indent=1, sort_keys=False)
    sys.stdout.write("\n")


if __name__ == "__main__":
    import warnings

    # CartPole warns when stepped after termination; the episodes do that on purpose.
    warnings.simplefilter("ignore")
    gymnasium.logger.min_level = 40
    main()
