#!/usr/bin/env python3
"""Self instruction counts per function (inlined code counted where it was inlined), from one or
two callgrind profiles; with two, the change from the first to the second, largest first.

Usage:
    tools/callgrind-self.py cg.out [cg2.out] [ROWS]

Unlike `callgrind_annotate`, which splits a function's cost by the source file of its inlined
code, this sums by the compiled function, so that a change in what the inliner does shows up as
one function losing what another gains.
"""
import collections
import re
import sys


def self_costs(path):
    names = {}
    function = None
    after_calls = False
    cost_column = 1
    costs = collections.Counter()
    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith("positions:"):
            cost_column = len(line.split()) - 1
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
            after_calls = True
            continue
        if not line or line[0] not in "0123456789+-*":
            continue
        if after_calls:
            after_calls = False
            continue
        fields = line.split()
        if function is not None and len(fields) > cost_column:
            costs[function] += int(fields[cost_column])
    return costs


def main():
    args = [a for a in sys.argv[1:] if not a.isdigit()]
    rows = next((int(a) for a in sys.argv[1:] if a.isdigit()), 15)
    if not 1 <= len(args) <= 2:
        sys.exit(__doc__)
    first = self_costs(args[0])
    if len(args) == 1:
        total = sum(first.values())
        print(f"{total:>15,}  total")
        for name, cost in first.most_common(rows):
            print(f"{cost:>15,}  {100 * cost / total:5.1f} %  {name[:100]}")
        return
    second = self_costs(args[1])
    before, after = sum(first.values()), sum(second.values())
    print(f"{before:>15,} {after:>15,} {after - before:>+15,}  total")
    changed = sorted(set(first) | set(second), key=lambda n: -abs(second[n] - first[n]))
    for name in changed[:rows]:
        a, b = first[name], second[name]
        print(f"{a:>15,} {b:>15,} {b - a:>+15,}  {name[:90]}")


if __name__ == "__main__":
    main()
