"""A fracnetics champion as plain JSON and back: the complete ``Network.__getstate__`` (every
node field fracnetics pickles), checked field by field when it is read, so that
:func:`network_from_json` rebuilds the very network through ``__setstate__`` (no pickle bytes)
and a damaged file is an error naming the field.
"""

from __future__ import annotations

from typing import Any

import fracnetics as fn


# Network.__getstate__ is (jn, jnf, pn, pnf, fractalJudgment, innerNodes, startNode, fitness,
# decisions, caseScores, objectives); Node.__getstate__ the 13 fields below. JSON keeps every one
# of them, so __setstate__ gets back exactly the tuple pickle would have carried.
_NODE_FIELDS = ("id", "type", "f", "edges", "boundaries", "productionRuleParameter", "k_d",
                "used", "gamma", "alpha", "edgeExperience", "everUsed", "unusedSince")


def _node_to_json(node: Any) -> dict:
    state = node.__getstate__()
    if len(state) != len(_NODE_FIELDS):
        raise RuntimeError(f"fracnetics Node state has {len(state)} fields, expected "
                           f"{len(_NODE_FIELDS)}: another fracnetics version?")
    out = dict(zip(_NODE_FIELDS, state))
    out["id"], out["f"], out["unusedSince"] = int(out["id"]), int(out["f"]), int(out["unusedSince"])
    out["type"] = str(out["type"])
    out["edges"] = [int(e) for e in out["edges"]]
    out["boundaries"] = [float(b) for b in out["boundaries"]]
    out["productionRuleParameter"] = [float(p) for p in out["productionRuleParameter"]]
    out["k_d"] = [int(v) for v in out["k_d"]]
    out["used"], out["everUsed"] = bool(out["used"]), bool(out["everUsed"])
    out["gamma"], out["alpha"] = float(out["gamma"]), float(out["alpha"])
    out["edgeExperience"] = [[float(x) for x in e.__getstate__()[:4]] + [int(e.__getstate__()[4])]
                             for e in out["edgeExperience"]]
    return out


def network_to_json(net: Any) -> dict:
    (jn, jnf, pn, pnf, fractal, inner, start, fitness, decisions, case_scores,
     objectives) = net.__getstate__()
    return {
        "jn": int(jn), "jnf": int(jnf), "pn": int(pn), "pnf": int(pnf),
        "fractalJudgment": bool(fractal),
        "innerNodes": [_node_to_json(n) for n in inner],
        "startNode": _node_to_json(start),
        "fitness": float(fitness),
        "decisions": [int(d) for d in decisions],
        "caseScores": [float(s) for s in case_scores],
        "objectives": [float(o) for o in objectives],
    }


def field(obj: Any, key: str, kind: Any, where: str) -> Any:
    if not isinstance(obj, dict) or key not in obj:
        raise ValueError(f"{where}.{key}: missing")
    value = obj[key]
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise ValueError(f"{where}.{key}: must be an integer, not {value!r}")
    if kind is float and (isinstance(value, bool) or not isinstance(value, (int, float))):
        raise ValueError(f"{where}.{key}: must be a number, not {value!r}")
    if kind in (list, str, bool, dict) and not isinstance(value, kind):
        raise ValueError(f"{where}.{key}: must be a {kind.__name__}, not {value!r}")
    return value


def _numbers(values: list, kind: type, where: str) -> None:
    """Every element an int (``kind`` int) or a number (``kind`` float), bools excluded."""
    allowed = (int,) if kind is int else (int, float)
    for i, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, allowed):
            raise ValueError(f"{where}[{i}]: must be {'an integer' if kind is int else 'a number'},"
                             f" not {v!r}")


def _node_from_json(data: Any, where: str) -> Any:
    for key in _NODE_FIELDS:
        field(data, key, {"id": int, "type": str, "f": int, "edges": list, "boundaries": list,
                           "productionRuleParameter": list, "k_d": list, "used": bool,
                           "gamma": float, "alpha": float, "edgeExperience": list,
                           "everUsed": bool, "unusedSince": int}[key], where)
    _numbers(data["edges"], int, f"{where}.edges")
    _numbers(data["boundaries"], float, f"{where}.boundaries")
    _numbers(data["productionRuleParameter"], float, f"{where}.productionRuleParameter")
    _numbers(data["k_d"], int, f"{where}.k_d")
    if len(data["k_d"]) != 2:
        raise ValueError(f"{where}.k_d: must be two integers, not {data['k_d']!r}")
    experience = []
    for i, e in enumerate(data["edgeExperience"]):
        if not isinstance(e, list) or len(e) != 5:
            raise ValueError(f"{where}.edgeExperience[{i}]: must be a list of 5 numbers, not {e!r}")
        _numbers(e[:4], float, f"{where}.edgeExperience[{i}]")
        _numbers(e[4:], int, f"{where}.edgeExperience[{i}][4:]")
        exp = fn.EdgeExperience()
        exp.__setstate__((float(e[0]), float(e[1]), float(e[2]), float(e[3]), int(e[4])))
        experience.append(exp)
    node = fn.Node.__new__(fn.Node)
    node.__setstate__((data["id"], data["type"], data["f"], [int(e) for e in data["edges"]],
                       [float(b) for b in data["boundaries"]],
                       [float(p) for p in data["productionRuleParameter"]],
                       (int(data["k_d"][0]), int(data["k_d"][1])), data["used"],
                       float(data["gamma"]), float(data["alpha"]), experience,
                       data["everUsed"], data["unusedSince"]))
    return node


def _check_graph(net: dict, where: str) -> None:
    """Edges and functions in range: a bad index would be undefined behaviour in C++."""
    nodes = net["innerNodes"]
    n = len(nodes)
    if n == 0:
        raise ValueError(f"{where}.innerNodes: must not be empty")
    start = net["startNode"]["edges"]
    if len(start) != 1 or not 0 <= start[0] < n:
        raise ValueError(f"{where}.startNode.edges: must be one node index < {n}, not {start!r}")
    for i, node in enumerate(nodes):
        w = f"{where}.innerNodes[{i}]"
        if node["id"] != i:
            raise ValueError(f"{w}.id: must be {i}, not {node['id']!r}")
        edges = node["edges"]
        if not edges or any(isinstance(e, bool) or not isinstance(e, int) or not 0 <= e < n
                            for e in edges):
            raise ValueError(f"{w}.edges: must be node indices < {n}, not {edges!r}")
        if node["type"] == "P":
            if len(edges) != 1 or not 0 <= node["f"] < net["pnf"]:
                raise ValueError(f"{w}: a processing node needs one edge and f < pnf="
                                 f"{net['pnf']}, not edges={edges!r}, f={node['f']!r}")
        elif node["type"] in ("J", "JE"):
            if not 0 <= node["f"] < net["jnf"]:
                raise ValueError(f"{w}.f: must be < jnf={net['jnf']}, not {node['f']!r}")
            if len(node["boundaries"]) != len(edges) + 1:
                raise ValueError(f"{w}.boundaries: a judgment node with {len(edges)} edges needs "
                                 f"{len(edges) + 1} boundaries, not {len(node['boundaries'])}")
        else:
            raise ValueError(f"{w}.type: must be 'P', 'J' or 'JE', not {node['type']!r}")


def network_from_json(data: Any, where: str = "champion.network") -> Any:
    for key, kind in (("jn", int), ("jnf", int), ("pn", int), ("pnf", int),
                      ("fractalJudgment", bool), ("innerNodes", list), ("startNode", dict),
                      ("fitness", float), ("decisions", list), ("caseScores", list),
                      ("objectives", list)):
        field(data, key, kind, where)
    _numbers(data["decisions"], int, f"{where}.decisions")
    _numbers(data["caseScores"], float, f"{where}.caseScores")
    _numbers(data["objectives"], float, f"{where}.objectives")
    inner = [_node_from_json(n, f"{where}.innerNodes[{i}]")
             for i, n in enumerate(data["innerNodes"])]
    start = _node_from_json(data["startNode"], f"{where}.startNode")
    # After the field checks above, so that the graph check can trust the types.
    _check_graph(data, where)
    net = fn.Network.__new__(fn.Network)
    net.__setstate__((data["jn"], data["jnf"], data["pn"], data["pnf"], data["fractalJudgment"],
                      inner, start, float(data["fitness"]), [int(d) for d in data["decisions"]],
                      [float(s) for s in data["caseScores"]],
                      [float(o) for o in data["objectives"]]))
    return net
