#!/usr/bin/env python3
"""Per-instruction self cost of one function, from a callgrind profile, on the binary's disassembly.

Usage:
    valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=cg.out BINARY ARGS...
    tools/callgrind-asm.py cg.out BINARY SYMBOL_SUBSTRING [MIN_COUNT]

Prints the function's total self instruction count, then every instruction of the functions whose
name contains SYMBOL_SUBSTRING that ran at least MIN_COUNT times (default 1), in address order,
with its count. Inlined code is counted where it was inlined. Needs objdump (binutils).
"""
import collections
import re
import subprocess
import sys

from callgrind_profile import cost_lines


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    out, binary, symbol = sys.argv[1:4]
    minimum = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    address = 0
    counts = collections.Counter()
    for cost in cost_lines(out):
        position = cost.fields[0]
        if position.startswith("0x"):
            address = int(position, 16)
        elif position.startswith("+"):
            address += int(position[1:])
        elif position.startswith("-"):
            address -= int(position[1:])
        if not cost.is_call and symbol in cost.function:
            counts[address] += cost.instructions
    print(f"self instructions of functions matching {symbol!r}: {sum(counts.values()):,}")
    listing = subprocess.run(
        ["objdump", "-d", "--no-show-raw-insn", "-C", binary],
        capture_output=True, text=True, check=True,
    ).stdout
    for line in listing.splitlines():
        instruction = re.match(r"\s+([0-9a-f]+):\s+(.*)", line)
        if instruction:
            at = int(instruction.group(1), 16)
            if counts.get(at, 0) >= minimum:
                print(f"{counts[at]:>14,}  {at:x}  {instruction.group(2)}")


if __name__ == "__main__":
    main()
