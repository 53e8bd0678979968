#!/usr/bin/env bash
# Every test of the project: first the code's layout and lints (rustfmt, clippy with the
# workspace's lints as errors, ruff's lint and format rules of python/pyproject.toml), then it
# builds and packages the FMUs for every platform (linux64 with a glibc 2.17 baseline, win64,
# aarch64-linux), runs the Rust tests (units, whole-FMU tests through the C API, the foreign
# binaries under Debian 11's glibc, Wine and qemu) and the fmpy harness (validate_fmu,
# simulate_fmu, the independent scipy plant model, the package installed into a clean
# environment) in the project's own virtual environment. The fmpy harness, which runs on one
# core, runs beside the cross builds of the masters (its report is printed after the Rust
# tests'); either failing fails the run.
#
# On CI (CI=true) a toolchain that cannot be installed is an error; elsewhere the build
# falls back (linux64 natively, no win64/aarch64-linux) and the platform tests say SKIPPED.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
strict=()
if [ "${CI:-}" = true ]; then
    strict=(--strict)
    export SERVO_FMUS_REQUIRE_PLATFORMS=1
fi
stamp() { date +%s; }
t0="$(stamp)"

echo "== Python environment"
bash scripts/venv.sh

echo "== layout and lints: cargo fmt, cargo clippy, ruff"
cargo fmt --all -- --check
(cd fuzz && cargo fmt -- --check)
cargo clippy --quiet --workspace --all-targets -- -D warnings
.venv/bin/ruff check --no-cache python
.venv/bin/ruff format --no-cache --check python
t_lint="$(stamp)"
echo "lints: $((t_lint - t0)) s"

echo "== build and package the FMUs: all platforms (target/fmu-all), linux64 (dist), native linux64 (target/fmu-native)"
# target/fmu-all: linux64 (glibc 2.17), win64, aarch64-linux, for tests/platforms.rs and
# python/tests/test_platforms.py; dist/: the linux64 archives the whole-FMU tests use;
# target/fmu-native: the same linux64 libraries linked natively, for the bit-identity test.
scripts/build-fmus.sh --all-platforms --out target/fmu-all "${strict[@]}"
scripts/build-fmus.sh "${strict[@]}"
scripts/build-fmus.sh --native --out target/fmu-native >/dev/null
t1="$(stamp)"
echo "== the Rust tests' build (host)"
cargo test --quiet --release --workspace --no-run
t2="$(stamp)"

# The fmpy harness needs the archives and the host build only, and runs on one core: it runs
# beside the cross builds of the masters (which keep both cores busy part of the time only)
# and its report follows the Rust tests'.
py_log="$(mktemp)"
.venv/bin/python -m pytest -c python/pytest.ini python/tests >"$py_log" 2>&1 &
py_pid=$!
trap 'kill "$py_pid" 2>/dev/null || true; rm -f "$py_log"' EXIT

echo "== the master for every platform (glibc 2.17, Windows, aarch64)"
scripts/build-masters.sh "${strict[@]}"
t3="$(stamp)"
echo "build: FMUs $((t1 - t_lint)) s, host tests $((t2 - t1)) s, masters $((t3 - t2)) s (the fmpy harness beside them)"

echo "== Rust tests"
rust=0
cargo test --release --workspace || rust=$?
t4="$(stamp)"

echo "== fmpy harness"
py=0
wait "$py_pid" || py=$?
cat "$py_log"
echo "Rust tests $((t4 - t3)) s; fmpy harness done $(($(stamp) - t2)) s after it started; all $(($(stamp) - t0)) s"
if [ "$rust" != 0 ] || [ "$py" != 0 ]; then
    echo "FAILED: Rust tests exit $rust, fmpy harness exit $py" >&2
    exit 1
fi
