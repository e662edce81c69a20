"""``test`` and ``train``: the command line's ``gnprl test`` and ``gnprl train`` as functions
returning plain Python data."""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _gnprl

PathLike = Union[str, "os.PathLike[str]"]


def _path(value: Any, name: str) -> str:
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name}: {value!r} is not a path")
    return os.fspath(value)


def test(
    path: PathLike,
    scenario: str = "sim1",
    *,
    faults: Optional[str] = None,
    length: Optional[int] = None,
    learning: bool = True,
    config: Optional[PathLike] = None,
    arena: Optional[str] = None,
    seed: int = 1,
    fault_order: str = "paper",
    rewards: bool = False,
) -> Any:
    """Tests a trained program as ``gnprl test --individual PATH --scenario SCENARIO`` does.

    Returns the rows ``gnprl test`` writes to ``rows.json``: a list of dicts with ``label``,
    ``faulty`` (number of faulty sensors) and ``mean_reward`` — the same numbers to the last
    digit. The configuration is resolved as on the command line: ``config``, else
    ``config.toml`` beside the program, else the defaults; then ``arena``. Sarsa learns during
    the test unless ``learning=False``; ``seed`` is the test's seed (the command line's default 1).

    Args:
        scenario: ``"sim1"`` (Simulation I, Table 3) or ``"sim2"`` (Simulation II, Table 4).
        faults: a custom schedule instead (``"1000:2,2000:5"``), over ``length`` steps (default
            1000 after the last failure).
        fault_order: the order in which ``sim1`` and ``sim2`` fail their five sensors, as
            ``gnprl test --fault-order``: ``"paper"`` (2, 5, 6, 4, 7), ``"mirror"`` (3, 0, 7, 1, 6),
            ``"matched"`` (paper or mirror by the wall side the program follows without faults)
            or ``"usage"`` (the five sensors its judgments read most); a custom schedule has its own.
        rewards: also return each episode's per-step rewards: ``(rows, episodes)`` with
            ``episodes`` a list of ``(k, rewards)``, ``k`` being Simulation II's number of
            faulty sensors (0 for the others) and ``rewards`` a float64 array.
    """
    if not isinstance(scenario, str):
        raise TypeError(f"scenario: {scenario!r} is not 'sim1' or 'sim2'")
    if faults is not None and not isinstance(faults, str):
        raise TypeError(f"faults: {faults!r} is not a schedule string such as '1000:2,2000:5'")
    if length is not None and (isinstance(length, bool) or not isinstance(length, (int, np.integer)) or length < 0):
        raise ValueError(f"length: {length!r} is not a whole number of steps")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"seed: {seed!r} is not a whole number in 0..2**64")
    if not isinstance(fault_order, str):
        raise TypeError(f"fault_order: {fault_order!r} is not 'paper', 'mirror', 'matched' or 'usage'")
    if arena is not None and not isinstance(arena, (str, os.PathLike)):
        raise TypeError(f"arena: {arena!r} is not an arena name or path")
    rows, episodes = _gnprl.test(
        _path(path, "path"),
        scenario,
        faults,
        None if length is None else int(length),
        bool(learning),
        None if config is None else _path(config, "config"),
        None if arena is None else os.fspath(arena),
        int(seed),
        fault_order,
    )
    return (rows, episodes) if rewards else rows


def train(
    config: Union[None, dict[str, Any], PathLike] = None,
    *,
    out: PathLike,
    preset: Optional[str] = None,
    resume: bool = False,
    progress: Optional[Callable[[dict[str, Any]], Any]] = None,
) -> dict[str, Any]:
    """One training run into the directory ``out``, as ``gnprl train`` (the same files:
    ``config.toml``, ``generations.csv``, ``best.json``, ``summary.json``, checkpoints).

    Args:
        config: the run's configuration over the ``preset``'s (or the paper's defaults): a
            TOML file's path, or a dict of sections (``{"evolution": {"generations": 5}}``)
            and/or dotted keys (``{"learning.epsilon": 0.05}``), with ``subnodes`` (a number
            or ``"adaptive"``) and ``population`` (keeping the paper's split) as on the command
            line.
        preset: ``"tiny"``, ``"quick"`` or ``"paper"``: the base configuration.
        resume: continue the run in ``out`` from its checkpoint.
        progress: called after every generation with a dict (``generation``, ``generations``,
            ``best``, ``mean``).

    Training releases the GIL (other Python threads run; rayon uses every core). Ctrl-C stops
    after the current generation with a checkpoint and raises ``KeyboardInterrupt``.

    Returns ``summary.json``'s dict (``seed``, ``subnodes``, ``generations``, ``population``,
    ``arena``, ``final_best``, ``final_mean``, ``best_ever``) with ``history``, the rows of
    ``generations.csv`` (dicts of ``generation``, ``best``, ``mean``, ``median``, ``worst``),
    and ``out``.
    """
    if preset is not None and not isinstance(preset, str):
        raise TypeError(f"preset: {preset!r} is not 'tiny', 'quick' or 'paper'")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress: {progress!r} is not callable")
    config_file = keys_json = None
    if isinstance(config, dict):
        try:
            keys_json = json.dumps(config)
        except (TypeError, ValueError) as e:
            raise ValueError(f"config: {e}") from None
    elif config is not None:
        config_file = _path(config, "config")
    out_path = _path(out, "out")
    result = json.loads(
        _gnprl.train(out_path, preset, config_file, keys_json, bool(resume), progress)
    )
    summary = result["summary"]
    summary["history"] = result["history"]
    summary["out"] = out_path
    return summary
