#!/bin/bash
# How long `gnprl gym train` takes to a CartPole-v1 champion at a validation target, over several
# seeds (tools/gym-defaults.sh measures the defaults as they are): for each seed,
# trains with the defaults (300 individuals × 3 shared episodes) until the generation's best
# averages STOP_AT over the 100 validation episodes (or GENERATIONS pass), then tests the champion
# on the 100 test seeds (1000000..1000099, unused by training and validation). Prints one line
# per seed and the median wall time and episodes (a run that did not stop counts with its time).
#
# Usage: tools/gym-solve.sh [GNPRL] [SEEDS] [STOP_AT] [GENERATIONS]
#   defaults: target/release/gnprl, 10 seeds (1..10), 490, 2000
set -euo pipefail
gnprl=${1:-target/release/gnprl}; seeds=${2:-10}; stop_at=${3:-490}; generations=${4:-2000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf "seed  seconds  generations  episodes  validated  test mean (100 unseen seeds)\n"
for s in $(seq "$seeds"); do
  start=$(date +%s.%N)
  "$gnprl" gym train --env CartPole-v1 --seed "$s" --stop-at "$stop_at" \
    --generations "$generations" --out "$work/s$s" >/dev/null 2>&1
  end=$(date +%s.%N)
  summary=$work/s$s/summary.json
  gens=$(grep -o '"generations": [0-9]*' "$summary" | grep -o '[0-9]*$')
  episodes=$(grep -o '"episodes": [0-9]*' "$summary" | grep -o '[0-9]*$')
  solved=$(grep -q '"solved_generation": null' "$summary" && echo no || echo yes)
  test=$("$gnprl" gym test --individual "$work/s$s/best.json" --episodes 100 | grep -o 'mean return [-0-9.]*' | grep -o '[-0-9.]*$')
  printf "%4s  %7.1f  %11s  %8s  %9s  %s\n" "$s" "$(echo "$end - $start" | bc)" "$gens" "$episodes" "$solved" "$test"
done | tee "$work/table"
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
echo "median seconds: $(awk '{print $2}' "$work/table" | median), median episodes: $(awk '{print $4}' "$work/table" | median)"
