#!/bin/bash
# Compares two gnprl binaries on a drifting machine: both run at the same time, one thread each,
# pinned to different cores, swapping cores every round, on the same resumed late checkpoint.
#
# Usage: tools/ab-pinned.sh CHECKPOINT_DIR M GENERATIONS ROUNDS BINARY_A BINARY_B
#   CHECKPOINT_DIR  the output of `gnprl train -m M --seed 3 --generations 500 --out DIR`
# Prints per round the mean seconds per generation (timing.csv rows >= 500) of each binary, then
# the mean over rounds of B's time divided by A's (below 1: B is faster).
set -euo pipefail
checkpoint=$1; m=$2; generations=$3; rounds=$4; a=$5; b=$6
end=$((500 + generations))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { # binary core tag
  local dir=$work/$3
  rm -rf "$dir"; cp -r "$checkpoint" "$dir"
  sed -i "s/generations = 500/generations = $end/" "$dir/checkpoint.json"
  RAYON_NUM_THREADS=1 taskset -c "$2" "$1" train -m "$m" --seed 3 --generations "$end" \
    --out "$dir" --resume > /dev/null 2>&1
  awk -F, 'NR > 1 && $1 >= 500 { n++; s += $2 } END { printf "%.4f", s / n }' \
    < "$dir/timing.csv" > "$dir.result"
}
ratios=""
for round in $(seq "$rounds"); do
  if [ $((round % 2)) = 1 ]; then core_a=0; core_b=1; else core_a=1; core_b=0; fi
  run "$a" "$core_a" A & run "$b" "$core_b" B & wait
  ta=$(cat "$work/A.result"); tb=$(cat "$work/B.result")
  echo "round $round: A@cpu$core_a $ta s/gen  B@cpu$core_b $tb s/gen"
  ratios="$ratios $tb/$ta"
done
echo "$ratios" | tr ' ' '\n' | awk -F/ 'NF == 2 { r += $1 / $2; n++ } END { printf "B/A mean over %d rounds: %.3f\n", n, r / n }'
