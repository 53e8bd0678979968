#!/usr/bin/env bash
# The speed table (cosim's bench_suite): this working tree's FMUs against a baseline's, each
# workload interleaved pass by pass, the best of N passes, with the ratios.
#
#   scripts/bench.sh [--baseline REV] [-n PASSES]
#
# REV (default HEAD: the committed code against the working tree's changes) is exported with
# `git archive` into target/bench-baseline/<commit>/ and its FMUs built there natively, with a
# target folder of their own (the first run for a commit builds everything once; later runs
# reuse it). Figures, not tests: run it on a quiet machine.
set -euo pipefail
cd "$(dirname "$0")/.."
rev=HEAD
passes=3
while [ $# -gt 0 ]; do
    case "$1" in
        --baseline) rev="${2:?--baseline needs a revision}"; shift 2 ;;
        -n) passes="${2:?-n needs a count}"; shift 2 ;;
        *) echo "usage: scripts/bench.sh [--baseline REV] [-n PASSES]" >&2; exit 2 ;;
    esac
done
commit="$(git rev-parse --verify "$rev^{commit}")"
base="$PWD/target/bench-baseline/$commit"
if [ ! -f "$base/dist/StewartPlatform.fmu" ]; then
    echo "== the baseline's FMUs ($rev = $commit)"
    rm -rf "$base"
    mkdir -p "$base"
    git archive "$commit" | tar -x -C "$base"
    (cd "$base" && CARGO_TARGET_DIR="$base/target" scripts/build-fmus.sh --native >/dev/null)
fi
echo "== this build's FMUs"
scripts/build-fmus.sh --native >/dev/null
cargo run --quiet --release -p cosim --bin bench_suite -- --baseline "$base/dist" -n "$passes"
