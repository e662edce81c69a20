"""What the study's report modules share: the statistics' constants, the methods' labels, the
features' names and the versions of the libraries a study ran with.

Invariant: no module of the report is imported here (each of them imports this one).
"""

from __future__ import annotations

import platform
from importlib import metadata

from .. import _gnprl
from . import METHOD_BY_KEY, variant

ALPHA = 0.05
A12_RESAMPLES = 10_000
#: The opponents of GNP-RL in the claims.
OPPONENTS = ("sgnp", "fracnetics", "neat", "cma-es")
MEASURES = (("faults", "fault_share"), ("dynamics", "dynamics_share"))
PEERS = ("gnprl", "gymnasium", "numpy", "fracnetics", "neat-python", "cma", "box2d", "matplotlib", "optuna")
MODE_WORDS = {"adapting": "adapting", "adapting-greedy": "adapting greedy", "frozen-greedy": "frozen greedy"}

LUNAR_FEATURES = [
    "x", "y", "x velocity", "y velocity", "angle", "angular velocity", "left leg contact",
    "right leg contact",
]


def feature_names(env: str) -> list:
    if env == "LunarLander-v3":
        return LUNAR_FEATURES
    return list(_gnprl.gym_layout(env)[0])


def label(method: str) -> str:
    key, mode = variant(method)
    if key == method:
        return METHOD_BY_KEY[key].label
    return f"{METHOD_BY_KEY[key].label}, {MODE_WORDS.get(mode, mode)}"


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in PEERS:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out
