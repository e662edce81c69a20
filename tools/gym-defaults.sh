#!/bin/bash
# What `gnprl gym train --env ENV` gives with its defaults, over seeds 1..SEEDS: for each seed,
# trains (any further arguments are passed to `gnprl gym train`), then tests the champion
# (best.json) in adapting mode on the 100 test seeds (1000000..1000099, unused by training,
# validation and confirmation). Prints one line per seed (wall seconds, generations, training
# episodes, whether the run stopped on a confirmed validation, the champion's held-out mean,
# its test mean) and how many test means reach TARGET.
#
# Usage: tools/gym-defaults.sh ENV SEEDS TARGET [GNPRL] [-- TRAIN ARGS...]
#   e.g. tools/gym-defaults.sh CartPole-v1 10 475
#        tools/gym-defaults.sh Acrobot-v1 10 -100 target/release/gnprl -- --epsilon 0
set -euo pipefail
env=$1; seeds=$2; target=$3; shift 3
gnprl=target/release/gnprl
if [ $# -gt 0 ] && [ "$1" != "--" ]; then gnprl=$1; shift; fi
[ $# -gt 0 ] && [ "$1" = "--" ] && shift
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf "seed  seconds  generations  episodes  stopped  held-out  test mean (100 unseen seeds)\n"
for s in $(seq "$seeds"); do
  start=$(date +%s.%N)
  "$gnprl" gym train --env "$env" --seed "$s" --out "$work/s$s" "$@" >/dev/null 2>&1
  end=$(date +%s.%N)
  summary=$work/s$s/summary.json
  gens=$(grep -o '"generations": [0-9]*' "$summary" | grep -o '[0-9]*$')
  episodes=$(grep -o '"episodes": [0-9]*' "$summary" | grep -o '[0-9]*$')
  stopped=$(grep -q '"solved_generation": null' "$summary" && echo no || echo yes)
  held=$(grep -o '"champion_held_out": [-0-9.e]*' "$summary" | grep -o '[-0-9.e]*$' || echo -)
  test=$("$gnprl" gym test --individual "$work/s$s/best.json" --episodes 100 | grep -o 'mean return [-0-9.]*' | head -1 | grep -o '[-0-9.]*$')
  printf "%4s  %7.1f  %11s  %8s  %7s  %8.2f  %s\n" "$s" "$(echo "$end - $start" | bc)" "$gens" "$episodes" "$stopped" "$held" "$test"
done | tee "$work/table"
held=$(awk -v t="$target" '$7 >= t' "$work/table" | wc -l)
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
echo "test mean >= $target: $held of $seeds; median seconds $(awk '{print $2}' "$work/table" | median), max $(awk '{print $2}' "$work/table" | sort -g | tail -1)"
