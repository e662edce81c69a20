"""NEAT peer for the benchmark study: neat-python 2.0.0 on any Gymnasium env (INTERFACE.md).

The configuration is neat-python's own LunarLander-v3 example (``examples/lunar-lander/``,
tag v2.0.0), only ``num_inputs``/``num_outputs`` sized per environment and the termination
chosen; fitness is the mean return of ``RUNS_PER_NET`` episodes, as in that example. A run
spends its whole budget (``no_fitness_termination = True``), as every method of the study
does; ``stop_at_solved=True`` restores the example's stop (``fitness_threshold = solved``).

Invariants:
- neat draws only from Python's ``random``, seeded by ``neat.Population(config, seed=seed)``;
  the environment cannot perturb that stream (it is restored after every generation's
  episodes) and the caller's own ``random`` state is restored when ``train`` returns.
- Genomes are evaluated in this process, in the population's dict order; episode seeds come
  from ``numpy.random.default_rng(seed)`` in that order, one fresh seed per episode.
- A generation runs only if all its episodes fit in ``budget``.
- ``player`` evaluates the champion JSON with the same arithmetic, in the same order, as
  ``neat.nn.FeedForwardNetwork.create(genome, config)``, so it acts bit for bit like it.
"""

import configparser
import math
import os
import random
import re
import tempfile
import time

import neat
import numpy as np
from neat.activations import ActivationFunctionSet
from neat.aggregations import AggregationFunctionSet
from neat.graphs import feed_forward_layers

SETTINGS_SOURCE = (
    "neat-python v2.0.0 examples/lunar-lander/config-feedforward and evolve-feedforward.py "
    "(runs_per_net = 5, argmax over outputs), seeding per docs/reproducibility.rst "
    "(Population(config, seed=...)); https://github.com/CodeReclaimers/neat-python/tree/v2.0.0"
)

# evolve-feedforward.py of the LunarLander example: fitness = mean over 5 runs per net.
RUNS_PER_NET = 5

# examples/lunar-lander/config-feedforward verbatim but for the four {fields}.
_CONFIG = """\
[NEAT]
fitness_criterion = max
fitness_threshold = {fitness_threshold}
pop_size = 150
reset_on_extinction = 0
no_fitness_termination = {no_fitness_termination}

[DefaultGenome]
num_inputs = {num_inputs}
num_hidden = 0
num_outputs = {num_outputs}
initial_connection = partial_direct 0.5
feed_forward = True
compatibility_disjoint_coefficient = 1.0
compatibility_weight_coefficient = 1.0
conn_add_prob = 0.15
conn_delete_prob = 0.1
node_add_prob = 0.15
node_delete_prob = 0.1
activation_default = clamped
activation_options = clamped
activation_mutate_rate = 0.0
aggregation_default = sum
aggregation_options = sum
aggregation_mutate_rate = 0.0
bias_init_mean = 0.0
bias_init_stdev = 1.0
bias_init_type = gaussian
bias_replace_rate = 0.02
bias_mutate_rate = 0.8
bias_mutate_power = 0.4
bias_max_value = 30.0
bias_min_value = -30.0
response_init_mean = 1.0
response_init_stdev = 0.0
response_init_type = gaussian
response_replace_rate = 0.0
response_mutate_rate = 0.1
response_mutate_power = 0.01
response_max_value = 30.0
response_min_value = -30.0
weight_max_value = 30
weight_min_value = -30
weight_init_mean = 0.0
weight_init_stdev = 1.0
weight_init_type = gaussian
weight_mutate_rate = 0.8
weight_replace_rate = 0.02
weight_mutate_power = 0.4
enabled_default = True
enabled_mutate_rate = 0.01
single_structural_mutation = false
structural_mutation_surer = default
enabled_rate_to_true_add = 0.0
enabled_rate_to_false_add = 0.0

[DefaultSpeciesSet]
compatibility_threshold = 3.0

[DefaultStagnation]
species_fitness_func = mean
max_stagnation = 15
species_elitism = 4

[DefaultReproduction]
elitism = 2
survival_threshold = 0.2
min_species_size = 2
"""


def _spaces(env):
    """The number of input features and the JSON description of the action mapping."""
    obs, act = env.observation_space, env.action_space
    if not hasattr(obs, "shape") or obs.shape is None or len(obs.shape) == 0 or not hasattr(obs, "low"):
        raise ValueError(f"observation_space: {obs!r} is not a Box of features")
    if hasattr(act, "n") and np.ndim(act.n) == 0:
        return int(np.prod(obs.shape)), {"type": "discrete", "n": int(act.n), "start": int(act.start)}
    if hasattr(act, "low") and np.all(np.isfinite(act.low)) and np.all(np.isfinite(act.high)):
        return int(np.prod(obs.shape)), {
            "type": "box", "shape": list(act.shape), "dtype": str(act.dtype),
            "low": act.low.ravel().tolist(), "high": act.high.ravel().tolist(),
        }
    raise ValueError(f"action_space: {act!r} is neither Discrete nor a Box with finite bounds")


def _action(outputs, spec):
    if spec["type"] == "discrete":
        # The example's argmax: the first of equal maxima.
        return spec["start"] + max(range(len(outputs)), key=lambda i: outputs[i])
    # clamped outputs lie in [-1, 1]; mapped linearly so the whole action box is reachable.
    low, high = np.asarray(spec["low"]), np.asarray(spec["high"])
    y = low + (np.asarray(outputs) + 1.0) * 0.5 * (high - low)
    return y.astype(spec["dtype"]).reshape(spec["shape"])


def _episode(env, seed, activate, spec):
    obs, _ = env.reset(seed=int(seed))
    total = 0.0
    while True:
        # Python floats (float64) in, so no float32 arithmetic creeps into the network.
        outputs = activate(np.asarray(obs, dtype=np.float64).ravel().tolist())
        obs, reward, terminated, truncated, _ = env.step(_action(outputs, spec))
        total += float(reward)
        if terminated or truncated:
            return total


def _check(budget, seed, solved):
    if isinstance(budget, bool) or not isinstance(budget, (int, np.integer)) or budget < 1:
        raise ValueError(f"budget: {budget!r} is not an integer >= 1")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: {seed!r} is not an integer >= 0")
    if solved is not None and (isinstance(solved, bool) or not isinstance(solved, (int, float, np.number))
                               or not math.isfinite(solved)):
        raise ValueError(f"solved: {solved!r} is not a finite return or None")


def _config(text):
    with tempfile.TemporaryDirectory() as directory:
        path = os.path.join(directory, "config-feedforward")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        return neat.Config(neat.DefaultGenome, neat.DefaultReproduction,
                           neat.DefaultSpeciesSet, neat.DefaultStagnation, path)


def _serialise(genome, config, spec):
    return {
        "input_keys": list(config.genome_config.input_keys),
        "output_keys": list(config.genome_config.output_keys),
        "nodes": [{"key": int(k), "bias": float(n.bias), "response": float(n.response),
                   "activation": n.activation, "aggregation": n.aggregation}
                  for k, n in genome.nodes.items()],
        # Dict order kept: it is the order FeedForwardNetwork sums a node's inputs in.
        "connections": [{"key": [int(c.key[0]), int(c.key[1])], "weight": float(c.weight),
                         "enabled": bool(c.enabled)} for c in genome.connections.values()],
        "action": spec,
        "fitness": float(genome.fitness),
    }


#: The configuration keys ``python -m gnprl.study tune`` searches (:func:`space`), with
#: ``runs_per_net``; any other key of the configuration file may be given in ``params`` too.
TUNED_KEYS = ("pop_size", "compatibility_threshold", "conn_add_prob", "node_add_prob",
              "weight_mutate_rate", "weight_mutate_power")


def space(trial, env_id):
    """One trial's settings (Optuna's define-by-run API): population, speciation, mutation."""
    return {
        "pop_size": trial.suggest_int("pop_size", 50, 300, log=True),
        "compatibility_threshold": trial.suggest_float("compatibility_threshold", 2.0, 4.0),
        "conn_add_prob": trial.suggest_float("conn_add_prob", 0.05, 0.5),
        "node_add_prob": trial.suggest_float("node_add_prob", 0.05, 0.5),
        "weight_mutate_rate": trial.suggest_float("weight_mutate_rate", 0.4, 0.95),
        "weight_mutate_power": trial.suggest_float("weight_mutate_power", 0.1, 1.0),
        "runs_per_net": trial.suggest_categorical("runs_per_net", [1, 3, 5]),
    }


def documented(env_id):
    """The settings a run has untuned (the example's configuration file and ``RUNS_PER_NET``),
    in :func:`space`'s keys: the tuning's trial 0."""
    values = {}
    for key in TUNED_KEYS:
        match = re.search(rf"^{re.escape(key)} = (.*)$", _CONFIG, re.MULTILINE)
        text = match.group(1).strip()
        values[key] = int(text) if key == "pop_size" else float(text)
    values["runs_per_net"] = RUNS_PER_NET
    return values


def _with_params(text, params):
    """The configuration text with each ``key = value`` of ``params`` replaced."""
    for key, value in params.items():
        if key == "runs_per_net":
            continue
        pattern = re.compile(rf"^{re.escape(key)} = .*$", re.MULTILINE)
        if not pattern.search(text):
            raise ValueError(f"params: {key!r} is not a key of the NEAT configuration")
        text = pattern.sub(f"{key} = {value}", text)
    return text


def train(env_id, make_env, budget, seed, solved, stop_at_solved=False, params=None, seconds=None):
    """NEAT until the budget (or, ``stop_at_solved``, a generation's best >= ``solved``; or,
    with ``seconds``, the first generation to end after that many seconds)."""
    _check(budget, seed, solved)
    params = dict(params or {})
    runs_per_net = int(params.get("runs_per_net", RUNS_PER_NET))
    deadline = None if seconds is None else time.perf_counter() + seconds
    env = make_env()
    n_inputs, spec = _spaces(env)
    n_outputs = spec["n"] if spec["type"] == "discrete" else len(spec["low"])
    stop = solved is not None and stop_at_solved
    text = _with_params(_CONFIG.format(fitness_threshold=float(solved) if stop else "inf",
                                       no_fitness_termination=not stop,
                                       num_inputs=n_inputs, num_outputs=n_outputs), params)
    config = _config(text)
    rng = np.random.default_rng(seed)
    curve, used, solved_at, reason = [], 0, None, "budget"
    outer = random.getstate()
    try:
        population = neat.Population(config, seed=int(seed))

        def evaluate(genomes, _config):
            nonlocal used
            seeds = rng.integers(0, 1_000_000, size=(len(genomes), runs_per_net))
            inner = random.getstate()
            for (_, genome), row in zip(genomes, seeds):
                net = neat.nn.FeedForwardNetwork.create(genome, config)
                genome.fitness = sum(_episode(env, s, net.activate, spec) for s in row) / runs_per_net
            random.setstate(inner)
            used += len(genomes) * runs_per_net
            fitness = [g.fitness for _, g in genomes]
            curve.append({"generation": population.generation, "episodes": used,
                          "best": max(fitness), "mean": sum(fitness) / len(fitness)})

        first = len(population.population) * runs_per_net
        if first > budget:
            raise ValueError(f"budget: {budget} is less than one generation ({first} episodes)")
        while used + len(population.population) * runs_per_net <= budget:
            if deadline is not None and curve and time.perf_counter() >= deadline:
                reason = "seconds"
                break
            try:
                population.run(evaluate, 1)
            except neat.CompleteExtinctionException:
                reason = "extinction"
            if solved is not None and solved_at is None and curve[-1]["best"] >= solved:
                solved_at = used
            if reason == "extinction":
                break
            if stop and curve[-1]["best"] >= solved:
                reason = "solved"
                break
        champion = _serialise(population.best_genome, config, spec)
    finally:
        random.setstate(outer)
        env.close()
    parsed = configparser.ConfigParser()
    parsed.read_string(text)
    settings = {section: dict(parsed[section]) for section in parsed.sections()}
    settings.update(runs_per_net=runs_per_net, seed=int(seed), budget=int(budget),
                    stop_at_solved=bool(stop_at_solved), env_id=env_id,
                    solved=None if solved is None else float(solved),
                    observations="raw", source=SETTINGS_SOURCE)
    if params:
        settings["tuned"] = dict(sorted(params.items()))
    if seconds is not None:
        settings["seconds"] = seconds
    return {"champion": champion, "curve": curve, "episodes": used, "solved_at": solved_at,
            "settings": settings, "stop": reason}


class _Network:
    """``neat.nn.FeedForwardNetwork.create`` rebuilt from the champion JSON."""

    def __init__(self, champion):
        inputs, outputs = champion["input_keys"], champion["output_keys"]
        nodes = {n["key"]: n for n in champion["nodes"]}
        weights = {tuple(c["key"]): c["weight"] for c in champion["connections"]}
        enabled = [tuple(c["key"]) for c in champion["connections"] if c["enabled"]]
        layers, required = feed_forward_layers(inputs, outputs, enabled)
        sources = required.union(inputs)
        activations, aggregations = ActivationFunctionSet(), AggregationFunctionSet()
        self.inputs, self.outputs, self.evals = inputs, outputs, []
        for layer in layers:
            for key in layer:
                links = [(i, weights[(i, o)]) for i, o in enabled if o == key and i in sources]
                node = nodes[key]
                self.evals.append((key, activations.get(node["activation"]),
                                   aggregations.get(node["aggregation"]),
                                   node["bias"], node["response"], links))
        self.values = {key: 0.0 for key in inputs + outputs}

    def activate(self, inputs):
        if len(inputs) != len(self.inputs):
            raise ValueError(f"observation: {len(inputs)} features, the champion takes {len(self.inputs)}")
        for key, value in zip(self.inputs, inputs):
            self.values[key] = value
        for key, act, agg, bias, response, links in self.evals:
            self.values[key] = act(bias + response * agg([self.values[i] * w for i, w in links]))
        return [self.values[key] for key in self.outputs]


class _Player:
    def __init__(self, champion):
        self.champion = champion
        _Network(champion)  # a malformed champion fails here, not in the first episode

    def play(self, env, seed):
        # A fresh network per episode, as training builds one per genome.
        return _episode(env, seed, _Network(self.champion).activate, self.champion["action"])


def player(champion, env_id):
    for field in ("input_keys", "output_keys", "nodes", "connections", "action"):
        if not isinstance(champion, dict) or field not in champion:
            raise ValueError(f"champion: {field!r} missing from {type(champion).__name__} champion")
    return _Player(champion)
