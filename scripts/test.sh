#!/usr/bin/env bash
# Every test of the project: first the code's layout and lints (rustfmt, clippy with the
# workspace's lints as errors, ruff's lint and format rules of python/pyproject.toml), then it
# builds and packages the FMUs for every platform (linux64 with a glibc 2.17 baseline, win64,
# aarch64-linux), runs the Rust tests (units, whole-FMU tests through the C API, the foreign
# binaries under Debian 11's glibc, Wine and qemu) and the fmpy harness (validate_fmu,
# simulate_fmu, the independent scipy plant model, the package installed into a clean
# environment) in the project's own virtual environment.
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
cargo build --quiet --release -p cosim
echo "== the master for every platform (glibc 2.17, Windows, aarch64)"
scripts/build-masters.sh "${strict[@]}"
t2="$(stamp)"
echo "build: FMUs $((t1 - t0)) s, masters $((t2 - t1)) s"

echo "== Rust tests"
cargo test --release --workspace

echo "== fmpy harness"
.venv/bin/python -m pytest -c python/pytest.ini python/tests
