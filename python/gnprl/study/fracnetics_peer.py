"""fracnetics peer for the benchmark study: fracnetics 4.0.0 (GNP with variable-size networks)
on Gymnasium environments with a discrete action space, behind INTERFACE.md.

What lives here:

* :data:`SETTINGS_SOURCE` and :data:`_EXAMPLES` — the settings of fracnetics' own Gymnasium
  examples, one recipe per environment (CartPole-v1, MountainCar-v0, LunarLander-v3). An
  environment without an example (Acrobot-v1) gets the CartPole recipe (the library's tutorial)
  with the environment-dependent values derived from its spaces the way the examples derive
  them: one judgment function per observation feature, one processing function per action,
  node boundaries = the observation space's bounds, ``maxSteps`` = the episode limit.
* :func:`train` — the examples' generation loop (``Population.gymnasium`` → tournament
  selection → add/delete nodes → crossover → mutations), in this process.
* :func:`player` — the champion, rebuilt from JSON, acting step by step through
  ``Network.act`` on any Gymnasium env (wrapped ones included).

Invariants:

* Every random choice of the evolution comes from the population's ``std::mt19937_64`` seeded
  with ``seed``; episode seeds from ``numpy.random.default_rng(seed)``, all in
  ``[0, 1_000_000)``. No threads, no processes: same seed, same result, bit for bit.
* Every individual runs one episode per seed of its generation (the examples give all
  individuals the same seeds), so a generation costs ``individuals × seeds`` episodes. A
  generation runs only if it fits in ``budget``; when a full one does not, the last generation
  is shrunk to the individuals whose episodes fit (elites first), and training ends there.
* The champion is the best individual of the last evaluated generation (the examples validate
  the elite of the last generation), serialised right after its evaluation, before any variation
  operator can touch it (``callAddDelNodes`` is not elite-protected in the examples).
* The champion is plain JSON: the complete ``Network.__getstate__`` (every node field fracnetics
  pickles), so ``player`` rebuilds the very network through ``__setstate__`` — no pickle bytes
  (:mod:`.fracnetics_network`).
* ``Player.play`` is the loop of fracnetics' own episode runner (``runEpisode`` in
  ``GymnasiumWrapper.hpp``): ``env.reset(seed=seed)``, ``initPathTraversal``, then
  ``act`` / ``env.step`` until terminated, truncated or ``maxSteps`` steps — so it takes the
  same actions as ``Population.gymnasium`` on a population holding only the champion. The one
  difference: the return is summed in Python floats, where fracnetics accumulates float32
  (identical for integer rewards such as CartPole's, MountainCar's and Acrobot's).
"""

from __future__ import annotations

import math
import time
from importlib.metadata import version as _package_version
from typing import Any, Callable, Optional

import fracnetics as fn
import gymnasium as gym
import numpy as np

from .fracnetics_network import field, network_from_json, network_to_json

_REPO = "https://github.com/FabianKoehnke/fracnetics"
# The GitHub snapshot read for the LunarLander example (not shipped in the 4.0.0 sdist).
_COMMIT = "1d3eee34a6eebef3f713d4606db868396fe1a0ec"

SETTINGS_SOURCE = (
    "fracnetics' own Gymnasium examples. CartPole-v1: examples/example_CartPole.ipynb and "
    "MountainCar-v0: examples/mountainCar.ipynb, both as shipped in the fracnetics 4.0.0 sdist "
    "on PyPI (fracnetics-4.0.0.tar.gz, already in the 4.0.0 API: gymnasium(seeds=[...])), "
    f"same values as {_REPO}/blob/{_COMMIT}/examples/example_CartPole.ipynb and "
    f"{_REPO}/blob/{_COMMIT}/examples/mountainCar.ipynb. LunarLander-v3: "
    f"{_REPO}/blob/{_COMMIT}/examples/lunarlander.ipynb (GitHub main only; its "
    "gymnasiumMultiSeed(..., worstFitness=-500, seeds) call mapped to 4.0.0's "
    "gymnasium(seeds=...), which has no worstFitness). Acrobot-v1 has no example: the CartPole "
    "recipe, with jnf/pnf/boundaries/maxSteps derived from the env's spaces as the examples do."
)

_CARTPOLE_URL = f"{_REPO}/blob/{_COMMIT}/examples/example_CartPole.ipynb"
_MOUNTAINCAR_URL = f"{_REPO}/blob/{_COMMIT}/examples/mountainCar.ipynb"
_LUNARLANDER_URL = f"{_REPO}/blob/{_COMMIT}/examples/lunarlander.ipynb"

# Highest episode seed (exclusive); test seeds start here (INTERFACE.md).
_SEED_END = 1_000_000

# Where every recipe departs from its example, and why (recorded in the returned settings).
_COMMON_DEVIATIONS = [
    "episode seeds from numpy.random.default_rng(seed) in [0, 1_000_000) instead of the "
    "example's seed+g / random.randint(1, 10_000) (INTERFACE.md; keeps runs of different seeds "
    "on different episodes)",
    "Population seed = the run's seed (the example fixes one seed)",
    "as many generations as the budget allows instead of the example's fixed count",
]

# One recipe per example. Keys mirror the fracnetics calls they feed; "ops" are the variation
# operators in the example's order (4.0.0's order check wants crossover before mutations).
# "anchor_seeds"/"fresh_seeds": seeds drawn once for the whole run / anew every generation;
# "first_generation_fresh": whether generation 0 also gets the fresh seeds.
_EXAMPLES: dict[str, dict[str, Any]] = {
    "CartPole-v1": {
        "example": "examples/example_CartPole.ipynb (fracnetics 4.0.0 sdist); " + _CARTPOLE_URL,
        "population": {"ni": 1000, "jn": 1, "jnf": 4, "pn": 2, "pnf": 2,
                       "fractalJudgment": False, "nFeatureValues": [0, 0, 0, 0]},
        # The example's own values: the bounded features from the observation space (angle
        # rounded to 0.418), the unbounded velocities hand-picked as ±5 and ±10.
        "minFeatures": [-4.8, -5.0, -0.418, -10.0],
        "maxFeatures": [4.8, 5.0, 0.418, 10.0],
        "episode": {"dMax": 10, "maxSteps": 500, "maxConsecutiveP": 10},
        # seeds=[seed+g]: one new seed per generation, shared by all individuals.
        "anchor_seeds": 0, "fresh_seeds": 1, "first_generation_fresh": True,
        "selection": {"N": 5, "E": 1},
        "addDel": {"junk": 1.0, "noElite": False},
        "ops": [
            ("crossover", {"probability": 0.05, "type": "uniform"}),
            ("callEdgeMutation", {"probInnerNodes": 0.05, "probStartNode": 0.05}),
        ],
        "example_generations": 75,
        "deviations": [
            "operator order of the 4.0.0 sdist notebook (crossover, then edge mutation); the "
            "GitHub notebook mutates first, which 4.0.0's order check rejects",
        ],
    },
    "MountainCar-v0": {
        "example": "examples/mountainCar.ipynb (fracnetics 4.0.0 sdist); " + _MOUNTAINCAR_URL,
        "population": {"ni": 1000, "jn": 2, "jnf": 2, "pn": 3, "pnf": 3,
                       "fractalJudgment": False, "nFeatureValues": [0, 0]},
        "minFeatures": [-1.2, -0.07],
        "maxFeatures": [0.6, 0.07],
        "episode": {"dMax": 20, "maxSteps": 1000, "maxConsecutiveP": 10},
        "anchor_seeds": 0, "fresh_seeds": 1, "first_generation_fresh": True,
        "selection": {"N": 4, "E": 1},
        "addDel": {"junk": 0.5, "noElite": False},
        "ops": [
            ("crossover", {"probability": 0.1, "type": "uniform"}),
            ("callEdgeMutation", {"probInnerNodes": 0.05, "probStartNode": 0.01}),
            ("callBoundaryMutationUniform", {"probability": 0.05}),
        ],
        "example_generations": 100,
        "deviations": [
            "the example validates with dMax=10 and maxSteps=1500; the champion plays with its "
            "training values (dMax=20, maxSteps=1000 >= the env's 200-step limit)",
        ],
    },
    "LunarLander-v3": {
        "example": "examples/lunarlander.ipynb (GitHub main " + _COMMIT[:7] + "); "
                   + _LUNARLANDER_URL,
        # The two leg contacts are categorical (2 values), as in the example.
        "population": {"ni": 50, "jn": 1, "jnf": 8, "pn": 2, "pnf": 4,
                       "fractalJudgment": False, "nFeatureValues": [0, 0, 0, 0, 0, 0, 2, 2]},
        "minFeatures": [-2.5, -2.5, -10.0, -10.0, -6.2831855, -10.0, 0.0, 0.0],
        "maxFeatures": [2.5, 2.5, 10.0, 10.0, 6.2831855, 10.0, 1.0, 1.0],
        "episode": {"dMax": 50, "maxSteps": 1000, "maxConsecutiveP": 10},
        # The example: 5 fixed seeds, plus 1 new seed every generation after the first.
        "anchor_seeds": 5, "fresh_seeds": 1, "first_generation_fresh": False,
        "selection": {"N": 2, "E": 2},
        "addDel": {"junk": 0.5, "noElite": True},
        "ops": [
            ("crossover", {"probability": 0.2, "type": "randomWidth", "traversalNeighbor": True,
                           "lowerBoundTraversalCounter": 0.99,
                           "upperBoundTraversalCounter": 1.01}),
            ("callEdgeMutation", {"probInnerNodes": 0.1, "probStartNode": 0.1,
                                  "justUsedNodes": True, "k": 3}),
            ("callBoundaryMutationNormal", {"probability": 0.04, "sigma": 0.05,
                                            "justUsedNodes": True}),
            ("callBoundaryMutationUniform", {"probability": 0.04, "justUsedNodes": True}),
        ],
        "example_generations": 2000,
        "deviations": [
            "worstFitness=-500 dropped: 4.0.0's gymnasium() has none; an invalid network (dMax "
            "exceeded) or one past maxConsecutiveP plays fallbackAction 0 instead of ending the "
            "episode with -500",
            "gymnasiumMultiSeed(seeds) -> gymnasium(seeds=...), the same mean over seeds",
            "plotting, landing-rate printing and video rendering of the notebook left out",
        ],
    },
}

# Used for environments without an example of their own.
_DEFAULT_EXAMPLE = "CartPole-v1"

# Defaults of Population.gymnasium()/Network.act(), written out so the player uses the same.
_FALLBACK_ACTION = 0
_HOLD_ACTION = -1

_CHAMPION_FORMAT = "fracnetics-network/1"


def _spaces(env: Any, field: str) -> tuple[np.ndarray, np.ndarray, int]:
    """The 1-D Box bounds and Discrete size of ``env``'s spaces, or a ValueError."""
    obs_space, act_space = env.observation_space, env.action_space
    if not isinstance(obs_space, gym.spaces.Box) or len(obs_space.shape) != 1:
        raise ValueError(f"{field}: fracnetics needs a 1-D Box observation space, "
                         f"not {obs_space!r}")
    if not isinstance(act_space, gym.spaces.Discrete) or int(act_space.start) != 0:
        # Processing nodes emit their function index 0..pnf-1 as the action.
        raise ValueError(f"{field}: fracnetics needs a Discrete(n) action space starting at 0, "
                         f"not {act_space!r}")
    return (np.asarray(obs_space.low, dtype=np.float64),
            np.asarray(obs_space.high, dtype=np.float64), int(act_space.n))


def _max_episode_steps(env_id: str, env: Any) -> int:
    spec = getattr(env, "spec", None)
    steps = getattr(spec, "max_episode_steps", None)
    if steps is None:
        steps = gym.spec(env_id).max_episode_steps
    if steps is None:
        raise ValueError(f"env_id: {env_id!r} has no max_episode_steps to derive maxSteps from")
    return int(steps)


def _recipe(env_id: str, env: Any) -> dict[str, Any]:
    """The example's settings for ``env_id``, checked against (or derived from) ``env``."""
    low, high, n_actions = _spaces(env, "make_env()")
    if env_id in _EXAMPLES:
        recipe = {k: (v.copy() if isinstance(v, (dict, list)) else v)
                  for k, v in _EXAMPLES[env_id].items()}
        recipe["population"] = dict(recipe["population"])
        pop = recipe["population"]
        if low.shape[0] != pop["jnf"] or n_actions != pop["pnf"]:
            raise ValueError(
                f"make_env(): {env_id}'s example expects {pop['jnf']} observation features and "
                f"{pop['pnf']} actions, the environment has {low.shape[0]} and {n_actions}")
        recipe["derived_from"] = env_id
        return recipe
    base = _EXAMPLES[_DEFAULT_EXAMPLE]
    bad = [i for i in range(low.shape[0]) if not (math.isfinite(low[i]) and math.isfinite(high[i]))]
    if bad:
        # Only the CartPole example says what to do with unbounded features, and only for its own.
        raise ValueError(f"env_id: {env_id!r} has unbounded observation features {bad}; no "
                         "fracnetics example gives boundaries for them")
    jnf = int(low.shape[0])
    recipe = {k: (v.copy() if isinstance(v, (dict, list)) else v) for k, v in base.items()}
    recipe["example"] = ("no example for this environment: the CartPole recipe, " + base["example"])
    recipe["population"] = {**base["population"], "jnf": jnf, "pnf": n_actions,
                            "nFeatureValues": [0] * jnf}
    # Like MountainCar's and LunarLander's examples: the observation space's own bounds.
    recipe["minFeatures"] = [float(np.float32(v)) for v in low]
    recipe["maxFeatures"] = [float(np.float32(v)) for v in high]
    # Like CartPole's maxSteps=500: the environment's episode limit.
    recipe["episode"] = {**base["episode"], "maxSteps": _max_episode_steps(env_id, env)}
    recipe["derived_from"] = _DEFAULT_EXAMPLE
    recipe["deviations"] = list(base["deviations"]) + [
        "no fracnetics example for this environment: jnf = observation features, pnf = actions, "
        "boundaries = the observation space's bounds, maxSteps = the episode limit; everything "
        "else as in the CartPole example",
    ]
    return recipe


def _check_train_args(env_id: Any, make_env: Any, budget: Any, seed: Any, solved: Any) -> None:
    if not isinstance(env_id, str) or not env_id:
        raise ValueError(f"env_id: must be a non-empty string, not {env_id!r}")
    if not callable(make_env):
        raise ValueError(f"make_env: must be callable, not {make_env!r}")
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise ValueError(f"budget: must be a positive integer, not {budget!r}")
    # The population seed is a C++ int; numpy's generator wants it non-negative.
    if (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
            or not 0 <= seed <= 2**31 - 1):
        raise ValueError(f"seed: must be an integer in [0, 2**31 - 1], not {seed!r}")
    if solved is not None and (isinstance(solved, bool) or not isinstance(solved, (int, float))
                               or not math.isfinite(solved)):
        raise ValueError(f"solved: must be a finite number or None, not {solved!r}")


# --- training -----------------------------------------------------------------------------------

def _draw_seeds(rng: np.random.Generator, n: int) -> list[int]:
    return [int(s) for s in rng.integers(0, _SEED_END, size=n)]


#: The settings ``python -m gnprl.study tune`` searches (:func:`space`).
PARAMS = ("ni", "crossover_probability", "edge_probInnerNodes", "edge_probStartNode")


def space(trial: Any, env_id: str) -> dict:
    """One trial's settings (Optuna's define-by-run API): the population size and the
    probabilities of its two operators every example uses (crossover, edge mutation)."""
    return {
        "ni": trial.suggest_int("ni", 50, 1000, log=True),
        "crossover_probability": trial.suggest_float("crossover_probability", 0.01, 0.3),
        "edge_probInnerNodes": trial.suggest_float("edge_probInnerNodes", 0.01, 0.2),
        "edge_probStartNode": trial.suggest_float("edge_probStartNode", 0.01, 0.2),
    }


def documented(env_id: str) -> dict:
    """The settings a run has untuned (its example's recipe; an environment without one gets
    the CartPole recipe, as :func:`_recipe` gives it), in :func:`space`'s keys: the tuning's
    trial 0."""
    recipe = _EXAMPLES.get(env_id, _EXAMPLES[_DEFAULT_EXAMPLE])
    ops = dict(recipe["ops"])
    return {
        "ni": recipe["population"]["ni"],
        "crossover_probability": ops["crossover"]["probability"],
        "edge_probInnerNodes": ops["callEdgeMutation"]["probInnerNodes"],
        "edge_probStartNode": ops["callEdgeMutation"]["probStartNode"],
    }


def _with_params(recipe: dict, params: dict) -> dict:
    unknown = sorted(set(params) - set(PARAMS))
    if unknown:
        raise ValueError(f"params: {', '.join(unknown)} not fracnetics settings ({', '.join(PARAMS)})")
    if "ni" in params:
        recipe["population"] = {**recipe["population"], "ni": int(params["ni"])}
    ops = []
    for name, kwargs in recipe["ops"]:
        kwargs = dict(kwargs)
        if name == "crossover" and "crossover_probability" in params:
            kwargs["probability"] = float(params["crossover_probability"])
        if name == "callEdgeMutation":
            for key in ("probInnerNodes", "probStartNode"):
                if f"edge_{key}" in params:
                    kwargs[key] = float(params[f"edge_{key}"])
        ops.append((name, kwargs))
    recipe["ops"] = ops
    return recipe


def train(env_id: str, make_env: Callable[[], Any], budget: int, seed: int,
          solved: Optional[float], params: Optional[dict] = None,
          seconds: Optional[float] = None) -> dict:
    """Evolves a fracnetics population on ``make_env()`` with the example's settings for
    ``env_id`` (``params`` overriding them) until the next generation no longer fits in
    ``budget`` episodes or, with ``seconds``, the first generation that ends after them."""
    _check_train_args(env_id, make_env, budget, seed, solved)
    budget, seed = int(budget), int(seed)
    params = dict(params or {})
    deadline = None if seconds is None else time.perf_counter() + seconds
    env = make_env()
    recipe = _with_params(_recipe(env_id, env), params)
    pop_args, episode = recipe["population"], recipe["episode"]
    per_individual_first = recipe["anchor_seeds"] + (
        recipe["fresh_seeds"] if recipe["first_generation_fresh"] else 0)
    if budget < per_individual_first:
        raise ValueError(f"budget: {budget} is less than one individual's "
                         f"{per_individual_first} episodes of the first generation")

    rng = np.random.default_rng(seed)
    pop = fn.Population(seed=seed, **pop_args)
    min_f, max_f = list(recipe["minFeatures"]), list(recipe["maxFeatures"])
    pop.setAllNodeBoundaries(min_f, max_f)
    anchors = _draw_seeds(rng, recipe["anchor_seeds"])

    episodes, generation = 0, 0
    curve: list[dict] = []
    champion_net: Optional[dict] = None
    solved_at: Optional[int] = None
    shrunk_to: Optional[int] = None
    elites: list[int] = []
    while True:
        fresh = recipe["fresh_seeds"] if (generation > 0 or recipe["first_generation_fresh"]) else 0
        seeds = anchors + _draw_seeds(rng, fresh)
        n = len(pop.individuals)
        fits = (budget - episodes) // len(seeds)
        if fits < 1:
            break
        last = fits < n
        if last:
            # Shrink the last generation to what the budget allows, elites (unchanged since
            # their last evaluation) first, then the others in the population's order.
            order = elites + [i for i in range(n) if i not in elites]
            individuals = pop.individuals
            pop.individuals = [individuals[i] for i in order[:fits]]
            shrunk_to = fits
        pop.gymnasium(env, seeds=seeds, dMax=episode["dMax"], maxSteps=episode["maxSteps"],
                      maxConsecutiveP=episode["maxConsecutiveP"],
                      fallbackAction=_FALLBACK_ACTION, holdAction=_HOLD_ACTION)
        evaluated = len(pop.individuals)
        episodes += evaluated * len(seeds)
        # fitness = mean return over this generation's seeds, float32 in fracnetics.
        returns = [float(ind.fitness) for ind in pop.individuals]
        best_index = int(np.argmax(returns))  # the first maximum, as fracnetics' setElite()
        best = returns[best_index]
        # Serialised now: selection copies it, but add/delete nodes may still change it.
        champion_net = network_to_json(pop.individuals[best_index])
        curve.append({"generation": generation, "episodes": episodes, "best": best,
                      "mean": float(np.mean(returns))})
        if solved is not None and solved_at is None and best >= solved:
            solved_at = episodes
        if last or budget - episodes < len(anchors) + recipe["fresh_seeds"]:
            break
        if deadline is not None and time.perf_counter() >= deadline:
            break
        pop.tournamentSelection(**recipe["selection"])
        elites = [int(i) for i in pop.indicesElite]
        pop.callAddDelNodes(min_f, max_f, recipe["addDel"]["junk"], recipe["addDel"]["noElite"])
        for name, kwargs in recipe["ops"]:
            getattr(pop, name)(**kwargs)
        generation += 1
    close = getattr(env, "close", None)
    if close is not None:
        close()

    assert champion_net is not None  # the first generation always fits (checked above)
    act = {"dMax": episode["dMax"], "maxConsecutiveP": episode["maxConsecutiveP"],
           "fallbackAction": _FALLBACK_ACTION, "holdAction": _HOLD_ACTION,
           "maxSteps": episode["maxSteps"]}
    champion = {"format": _CHAMPION_FORMAT, "env_id": env_id,
                "fracnetics_version": _package_version("fracnetics"),
                "training_return": curve[-1]["best"], "act": act, "network": champion_net}
    settings = {
        "fracnetics_version": _package_version("fracnetics"),
        "example": recipe["example"],
        "derived_from": recipe["derived_from"],
        "Population": {"seed": seed, **pop_args, "useExperience": False},
        "setAllNodeBoundaries": {"minF": min_f, "maxF": max_f},
        "gymnasium": {**episode, "fallbackAction": _FALLBACK_ACTION, "holdAction": _HOLD_ACTION},
        "tournamentSelection": dict(recipe["selection"]),
        "callAddDelNodes": dict(recipe["addDel"]),
        "operators_in_order": [{"call": name, **kwargs} for name, kwargs in recipe["ops"]],
        "seeds": {"anchor_seeds": recipe["anchor_seeds"], "fresh_seeds_per_generation":
                  recipe["fresh_seeds"], "first_generation_fresh": recipe["first_generation_fresh"],
                  "source": "numpy.random.default_rng(seed).integers(0, 1_000_000); all "
                            "individuals of a generation share its seeds, as in the example",
                  "anchors": anchors},
        "episodes_per_individual_and_generation": len(anchors) + recipe["fresh_seeds"],
        "example_generations": recipe["example_generations"],
        "deviations_from_example": _COMMON_DEVIATIONS + list(recipe["deviations"]),
        "generations": len(curve),
        "last_generation_shrunk_to": shrunk_to,
        "champion": "best training fitness of the last evaluated generation (first maximum), "
                    "taken before variation",
    }
    if params:
        settings["tuned"] = dict(sorted(params.items()))
    if seconds is not None:
        settings["seconds"] = seconds
    return {"champion": champion, "curve": curve, "episodes": episodes,
            "solved_at": solved_at, "settings": settings}


# --- playing ------------------------------------------------------------------------------------

class Player:
    """A champion acting through ``Network.act`` (fracnetics' per-step decision API)."""

    def __init__(self, champion: dict, env_id: str) -> None:
        if not isinstance(champion, dict):
            raise ValueError(f"champion: must be a dict, not {type(champion).__name__}")
        fmt = champion.get("format")
        if fmt != _CHAMPION_FORMAT:
            raise ValueError(f"champion.format: must be {_CHAMPION_FORMAT!r}, not {fmt!r}")
        if champion.get("env_id") != env_id:
            raise ValueError(f"env_id: {env_id!r} is not the champion's "
                             f"{champion.get('env_id')!r}")
        act = field(champion, "act", dict, "champion")
        self._dmax = field(act, "dMax", int, "champion.act")
        self._max_p = field(act, "maxConsecutiveP", int, "champion.act")
        self._fallback = field(act, "fallbackAction", int, "champion.act")
        self._hold = field(act, "holdAction", int, "champion.act")
        self._max_steps = field(act, "maxSteps", int, "champion.act")
        for key, value in (("dMax", self._dmax), ("maxSteps", self._max_steps)):
            if value < 1:
                raise ValueError(f"champion.act.{key}: must be positive, not {value!r}")
        self._net = network_from_json(field(champion, "network", dict, "champion"))
        self._jnf = self._net.jnf

    def play(self, env: Any, seed: int) -> float:
        """One episode on ``env`` from ``env.reset(seed=seed)``; the undiscounted return."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise ValueError(f"seed: must be an integer, not {seed!r}")
        net = self._net
        obs, _ = env.reset(seed=int(seed))
        # As runEpisode(newRun=True): back to the start node, counters and invalid flag cleared.
        net.initPathTraversal(0.0, True)
        total, steps = 0.0, 0
        while True:
            action = net.act(self._observation(obs), self._dmax, self._max_p,
                             self._fallback, self._hold)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            steps += 1
            # maxSteps >= every study env's own limit, so this only stops an env without one.
            if terminated or truncated or steps >= self._max_steps:
                return total

    def _observation(self, obs: Any) -> list:
        # float32 -> float64 is exact, and judge() rounds back to float32: same as fracnetics'
        # own readObservation().
        values = np.asarray(obs, dtype=np.float64).reshape(-1)
        if values.shape[0] < self._jnf:
            raise ValueError(f"observation: has {values.shape[0]} values, the champion reads "
                             f"{self._jnf}")
        if np.isnan(values[: self._jnf]).any():
            # A NaN matches no interval in Node::judge() and would index edges[-1] in C++
            # (±inf is fine: it falls into the first or last interval).
            raise ValueError(f"observation: must not be NaN, not {values.tolist()!r}")
        return values.tolist()


def player(champion: dict, env_id: str) -> Player:
    """The champion of :func:`train` as a :class:`Player` for ``env_id``."""
    return Player(champion, env_id)
