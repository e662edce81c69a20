#!/usr/bin/env bash
# Builds gnprl with profile-guided optimisation into target/pgo/release/gnprl: an instrumented
# build trains briefly (m = 1, 2, 5 and adaptive, then the tiny preset) to record which branches
# and calls are hot, and the release build is then laid out and inlined by that profile. About
# 4-5 % less time per training generation than `cargo build --release` (docs/PERFORMANCE.md,
# session 6), for the long paper-scale runs.
#
# Same source, same results: the script ends by running the tiny preset and a short training with
# both the plain release binary and the new one, and fails unless every output file but the
# timings is byte-identical.
#
# Needs the llvm-tools component (`rustup component add llvm-tools`) for llvm-profdata, which
# must come from the same LLVM as rustc. Takes two release builds plus two to three minutes.
#
# Usage: tools/pgo-build.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
profdata=$(find "$(rustc --print sysroot)/lib/rustlib" -name llvm-profdata -type f 2>/dev/null |
    head -n 1)
if [ -z "$profdata" ]; then
    echo "pgo-build: llvm-profdata not found in the toolchain; install it with" >&2
    echo "    rustup component add llvm-tools" >&2
    exit 2
fi
work=$root/target/pgo/work
rm -rf "$work"
mkdir -p "$work/profiles"

echo "pgo-build: 1/4 instrumented build (target/pgo/instrumented)" >&2
RUSTFLAGS="-Cprofile-generate=$work/profiles" \
    cargo build --release --quiet --target-dir target/pgo/instrumented
instrumented=target/pgo/instrumented/release/gnprl

echo "pgo-build: 2/4 recording the profile: training (m = 1, 2, 5, adaptive), the tiny preset" >&2
# Programs late in a run spend more of their steps beside walls than early ones do, so the sizes
# that dominate the paper's time train longer: this profile gave fewer instructions per late step
# than one of 100 generations each (docs/PERFORMANCE.md).
for run in "1 100" "adaptive 100" "2 300" "5 300"; do
    set -- $run
    "$instrumented" train -m "$1" --population 100 --generations "$2" --seed 1 \
        --out "$work/train-$1" > /dev/null 2>&1
done
"$instrumented" reproduce --preset tiny --out "$work/tiny" > /dev/null 2>&1
"$profdata" merge -o "$work/gnprl.profdata" "$work/profiles"

echo "pgo-build: 3/4 optimised build (target/pgo/release)" >&2
RUSTFLAGS="-Cprofile-use=$work/gnprl.profdata" cargo build --release --quiet --target-dir target/pgo

echo "pgo-build: 4/4 checking that it computes what the plain release build computes" >&2
cargo build --release --quiet
digest() {
    (cd "$1" && find . -type f ! -name 'timing*' | LC_ALL=C sort | xargs sha256sum | sha256sum)
}
for build in release pgo/release; do
    out=$work/check-${build//\//-}
    bin=$root/target/$build/gnprl
    mkdir -p "$out"
    (cd "$out" && "$bin" reproduce --preset tiny --out tiny > /dev/null 2>&1 &&
        "$bin" train -m 5 --population 60 --generations 5 --out train > /dev/null 2>&1)
done
if [ "$(digest "$work/check-release")" != "$(digest "$work/check-pgo-release")" ]; then
    echo "pgo-build: the PGO binary's outputs differ from the release binary's:" >&2
    diff -r "$work/check-release" "$work/check-pgo-release" >&2 || true
    exit 1
fi
echo "pgo-build: done, outputs identical to the release build's: target/pgo/release/gnprl" >&2
