"""Reads the cost lines of a callgrind profile, for the tools beside it.

`cost_lines(path)` yields one `CostLine` per cost line of the file, in order: the function the
line belongs to (its compiled name; inlined code counts where it was inlined), the line's fields
as written, the index of the first event (Ir) among them, and whether the line is the inclusive
cost of a call rather than the function's own cost.
"""
import re
from typing import Iterator, NamedTuple


class CostLine(NamedTuple):
    function: str
    fields: list
    first_cost: int
    is_call: bool

    @property
    def instructions(self) -> int:
        return int(self.fields[self.first_cost])


def cost_lines(path) -> Iterator[CostLine]:
    names = {}
    function = ""
    after_calls = False
    # One position column (the line) unless the header names more ("instr line").
    first_cost = 1
    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith("positions:"):
            first_cost = len(line.split()) - 1
            continue
        named = re.match(r"(c?fn)=\((\d+)\)(?: (.*))?", line)
        if named:
            kind, number, name = named.groups()
            if name:
                names[number] = name
            if kind == "fn":
                function = names.get(number, "")
            continue
        if line.startswith("calls="):
            # The next cost line is the call's inclusive cost, not this function's own.
            after_calls = True
            continue
        if not line or line[0] not in "0123456789+-*":
            continue
        fields = line.split()
        if len(fields) > first_cost:
            yield CostLine(function, fields, first_cost, after_calls)
        after_calls = False
