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
import sys

from callgrind_profile import cost_lines


def self_costs(path):
    costs = collections.Counter()
    for cost in cost_lines(path):
        if not cost.is_call:
            costs[cost.function] += cost.instructions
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
