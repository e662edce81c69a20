"""CMA-ES peer for the benchmark study: pycma 4.6.0 on a linear policy (INTERFACE.md).

The policy is ``y = W @ obs + b`` on the raw observation (no scaling: CMA-ES adapts its
covariance, which absorbs per-feature scales, and fixed scales would need per-environment
knowledge the other peers are not given); the action is ``start + argmax(y)`` for a Discrete
space (first of equal maxima) or ``clip(y, low, high)`` for a Box. The search vector is
``[W row by row, b]``, x0 = zeros, sigma0 = ``SIGMA0``, every other option cma's default
(popsize ``4 + 3 ln N``), as in the ``CMAEvolutionStrategy`` docstring. cma minimises, so a
candidate's f-value is minus its mean return over ``EPISODES`` episodes.

Invariants:
- cma draws from numpy's global RNG, seeded by its ``seed`` option (seed + 1: cma reads 0 as
  "seed from the clock"); the environment cannot perturb that stream (restored after every
  generation's episodes) and the caller's global numpy state is restored when ``train`` ends.
- Episode seeds come from ``numpy.random.default_rng(seed)``, one fresh seed per episode, in
  the order cma's ``ask`` returns the candidates; one process, no threads.
- A generation runs only if all its episodes fit in ``budget``. When cma's own termination
  criteria (``es.stop()``) end a run early, it restarts with twice the population (IPOP);
  so the budget is spent (but for the part a next generation does not fit in), as by every
  method of the study, unless ``stop_at_solved=True`` sets ftarget = -solved, which ends it.
- The champion is ``es.result.xfavorite`` (the distribution mean, cma's estimate of the
  optimum of a noisy function) of the run whose best candidate is best of all runs.
"""

import math
import time

import cma
import numpy as np

SETTINGS_SOURCE = (
    "pycma 4.6.0 docstrings: cma/evolution_strategy.py CMAEvolutionStrategy (x0, sigma0: "
    "'the optimum is expected to lie within about x0 +- 3*sigma0'; ask/tell loop; result.xbest "
    "and xfavorite) and cma/options_parameters.py (seed, popsize = 4 + 3*math.log(N), ftarget, "
    "verbose, verb_log, signals_filename); https://github.com/CMA-ES/pycma"
)

# Weights of order one for unit-scale features lie within x0 +- 3*sigma0 = +-1.5. For an
# argmax policy from x0 = 0 the choice is immaterial (argmax is invariant to W's scale).
SIGMA0 = 0.5
# Three starting states per candidate, so that a controller rather than one lucky start is
# selected (cma's documentation gives no episode protocol for RL; 3 is gnprl's library default,
# docs/MODEL.md, though the study runs GNP-RL with 1).
EPISODES = 3
# IPOP-CMA-ES, so that the budget is spent rather than left when cma's own criteria stop a run
# (flat fitness, stagnation): the restart loop of the CMAEvolutionStrategy docstring, with
# cma.fmin's rules (popsize doubled, incpopsize = 2; seed + 1; maxrestarts = 9).
RESTARTS = 9


def _spaces(env):
    obs, act = env.observation_space, env.action_space
    if not hasattr(obs, "shape") or obs.shape is None or len(obs.shape) == 0 or not hasattr(obs, "low"):
        raise ValueError(f"observation_space: {obs!r} is not a Box of features")
    n = int(np.prod(obs.shape))
    if hasattr(act, "n") and np.ndim(act.n) == 0:
        return n, {"type": "discrete", "n": int(act.n), "start": int(act.start)}
    if hasattr(act, "low") and hasattr(act, "high"):
        return n, {"type": "box", "shape": list(act.shape), "dtype": str(act.dtype),
                   "low": act.low.ravel().tolist(), "high": act.high.ravel().tolist()}
    raise ValueError(f"action_space: {act!r} is neither Discrete nor Box")


def _outputs(spec):
    return spec["n"] if spec["type"] == "discrete" else len(spec["low"])


class _Policy:
    def __init__(self, weights, bias, spec):
        self.w, self.b, self.spec = np.asarray(weights, dtype=np.float64), np.asarray(bias, dtype=np.float64), spec
        if self.w.ndim != 2 or self.w.shape[0] != _outputs(spec) or self.b.shape != (self.w.shape[0],):
            raise ValueError(f"weights: shape {self.w.shape} with bias {self.b.shape} does not fit the action {spec}")
        if spec["type"] == "box":
            self.low, self.high = np.asarray(spec["low"]), np.asarray(spec["high"])

    def act(self, obs):
        y = self.w @ np.asarray(obs, dtype=np.float64).ravel() + self.b
        if self.spec["type"] == "discrete":
            return self.spec["start"] + int(np.argmax(y))
        return np.clip(y, self.low, self.high).astype(self.spec["dtype"]).reshape(self.spec["shape"])

    def play(self, env, seed):
        obs, _ = env.reset(seed=int(seed))
        total = 0.0
        while True:
            obs, reward, terminated, truncated, _ = env.step(self.act(obs))
            total += float(reward)
            if terminated or truncated:
                return total


def _split(x, n_features, spec):
    x = np.asarray(x, dtype=np.float64)
    m = _outputs(spec)
    return x[: m * n_features].reshape(m, n_features), x[m * n_features:]


def _check(budget, seed, solved):
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise ValueError(f"budget: {budget!r} is not an integer >= 1")
    # cma passes seed + 1 to numpy.random.seed, which takes 32-bit seeds.
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**32 - 1:
        raise ValueError(f"seed: {seed!r} is not an integer in [0, 2**32 - 1)")
    if solved is not None and (isinstance(solved, bool) or not isinstance(solved, (int, float, np.number))
                               or not math.isfinite(solved)):
        raise ValueError(f"solved: {solved!r} is not a finite return or None")


def space(trial, env_id):
    """One trial's settings (Optuna's define-by-run API): σ0, the first population as a
    multiple of cma's default, episodes per candidate. The policy stays linear (an argmax or a
    clipped box over ``W @ obs + b``)."""
    return {
        "sigma0": trial.suggest_float("sigma0", 0.05, 2.0, log=True),
        "popsize_factor": trial.suggest_categorical("popsize_factor", [1, 2, 4]),
        "episodes": trial.suggest_categorical("episodes", [1, 3, 5]),
    }


def documented(env_id):
    """The settings a run has untuned, in :func:`space`'s keys: the tuning's trial 0."""
    return {"sigma0": SIGMA0, "popsize_factor": 1, "episodes": EPISODES}


def train(env_id, make_env, budget, seed, solved, stop_at_solved=False, params=None, seconds=None):
    """IPOP-CMA-ES until the budget (or, ``stop_at_solved``, ftarget = -solved is reached; or,
    with ``seconds``, the first generation to end after that many seconds)."""
    _check(budget, seed, solved)
    params = dict(params or {})
    unknown = sorted(set(params) - {"sigma0", "popsize_factor", "episodes"})
    if unknown:
        raise ValueError(f"params: {', '.join(unknown)} not CMA-ES settings (sigma0, popsize_factor, episodes)")
    sigma0 = float(params.get("sigma0", SIGMA0))
    episodes_per = int(params.get("episodes", EPISODES))
    factor = int(params.get("popsize_factor", 1))
    deadline = None if seconds is None else time.perf_counter() + seconds
    out_of_time = False
    env = make_env()
    n_features, spec = _spaces(env)
    dimension = _outputs(spec) * (n_features + 1)
    options = {"seed": int(seed) + 1, "verbose": -9, "verb_disp": 0, "verb_log": 0,
               "signals_filename": ""}  # no console output, no outcmaes/ files, no signals file
    if solved is not None and stop_at_solved:
        options["ftarget"] = -float(solved)
    first_options = dict(options)
    rng = np.random.default_rng(seed)
    curve, used, solved_at, runs, best = [], 0, None, [], None
    outer = np.random.get_state()
    try:
        # cma's default, 4 + 3 ln N, for the first run (times the tuned factor)
        popsize = None if factor == 1 else factor * (4 + int(3 * math.log(dimension)))
        if popsize is not None:
            options["popsize"] = popsize
            first_options = dict(options)
        for restart in range(1 + RESTARTS):
            if popsize is not None and restart > 0:
                options.update(popsize=popsize, seed=options["seed"] + 1)  # as cma.fmin restarts
            es = cma.CMAEvolutionStrategy(np.zeros(dimension), sigma0, options)
            if es.popsize * episodes_per > budget - used:
                if restart == 0:
                    raise ValueError(f"budget: {budget} is less than one generation ({es.popsize * episodes_per} episodes)")
                break
            while used + es.popsize * episodes_per <= budget and not es.stop():
                if deadline is not None and curve and time.perf_counter() >= deadline:
                    out_of_time = True
                    break
                candidates = es.ask()
                seeds = rng.integers(0, 1_000_000, size=(len(candidates), episodes_per))
                inner = np.random.get_state()
                returns = [sum(_Policy(*_split(x, n_features, spec), spec).play(env, s) for s in row) / episodes_per
                           for x, row in zip(candidates, seeds)]
                np.random.set_state(inner)
                es.tell(candidates, [-r for r in returns])
                used += len(candidates) * episodes_per
                curve.append({"generation": len(curve), "episodes": used,
                              "best": max(returns), "mean": sum(returns) / len(returns)})
                if solved is not None and solved_at is None and max(returns) >= solved:
                    solved_at = used
            stop = ["seconds"] if out_of_time else (sorted(es.stop()) or ["budget"])
            runs.append({"popsize": int(es.popsize), "episodes": used, "stop": stop})
            if best is None or es.result.fbest < best.fbest:
                best = es.result
            if "ftarget" in stop or stop in (["budget"], ["seconds"]):
                break
            popsize = 2 * int(es.popsize)
    finally:
        np.random.set_state(outer)
        env.close()
    # The champion is the distribution mean of the run that found the best candidate: cma's
    # "favorite solution", its estimate of the optimum on a noisy objective, where xbest (the
    # first candidate to reach the best 3-episode score) carries a winner's curse. In a pilot
    # xfavorite tested as well or better every time the two differed.
    weights, bias = _split(best.xfavorite, n_features, spec)
    best_weights, best_bias = _split(best.xbest, n_features, spec)
    champion = {
        "from": "es.result.xfavorite", "weights": weights.tolist(), "bias": bias.tolist(),
        "return_of_xbest": -float(best.fbest), "action": spec, "n_features": n_features,
        # The best-evaluated candidate itself, kept for comparison only.
        "xbest": {"weights": best_weights.tolist(), "bias": best_bias.tolist()},
    }
    settings = {"x0": "zeros", "sigma0": sigma0, "popsize": runs[0]["popsize"], "episodes": episodes_per,
                "restarts": RESTARTS, "incpopsize": 2, "runs": runs,
                "dimension": dimension, "policy": "linear, W @ obs + b", "observations": "raw",
                "cma_options": first_options, "seed": int(seed),
                "budget": int(budget), "solved": None if solved is None else float(solved),
                "stop_at_solved": bool(stop_at_solved), "env_id": env_id, "source": SETTINGS_SOURCE}
    if params:
        settings["tuned"] = dict(sorted(params.items()))
    if seconds is not None:
        settings["seconds"] = seconds
    return {"champion": champion, "curve": curve, "episodes": used, "solved_at": solved_at,
            "settings": settings, "stop": runs[-1]["stop"]}


def player(champion, env_id):
    for field in ("weights", "bias", "action"):
        if not isinstance(champion, dict) or field not in champion:
            raise ValueError(f"champion: {field!r} missing from {type(champion).__name__} champion")
    return _Policy(champion["weights"], champion["bias"], champion["action"])
