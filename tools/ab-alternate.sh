#!/bin/bash
# Times gnprl binaries on a machine whose speed swings: runs them in turn, one thread pinned to
# core 0, each resuming the same late checkpoint for a few generations, and prints per binary the
# median and the minimum over rounds of the mean seconds per generation (the median resists a
# slow spell better than the mean; the minimum shows how far one run can stray).
#
# Usage: tools/ab-alternate.sh CHECKPOINT_DIR M GENERATIONS ROUNDS BINARY...
#   CHECKPOINT_DIR  the output of `gnprl train -m M --seed 3 --generations 500 --out DIR`
set -euo pipefail
checkpoint=$1; m=$2; generations=$3; rounds=$4; shift 4
end=$((500 + generations))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for round in $(seq "$rounds"); do
  for i in $(seq $#); do
    binary=${!i}
    dir=$work/run
    rm -rf "$dir"; cp -r "$checkpoint" "$dir"
    sed -i "s/generations = 500/generations = $end/" "$dir/checkpoint.json"
    RAYON_NUM_THREADS=1 taskset -c 0 "$binary" train -m "$m" --seed 3 --generations "$end" \
      --out "$dir" --resume > /dev/null 2>&1
    awk -F, 'NR > 1 && $1 >= 500 { n++; s += $2 } END { printf "%.4f\n", s / n }' \
      < "$dir/timing.csv" >> "$work/times.$i"
  done
done
for i in $(seq $#); do
  sort -n "$work/times.$i" | awk -v name="${!i}" '{ t[NR] = $1 }
    END { printf "%s: median %.4f s/gen, min %.4f, %d rounds\n", name, t[int((NR + 1) / 2)], t[1], NR }'
done
