#!/usr/bin/env bash
# Every test of the project: builds and packages both FMUs, runs the Rust tests (units,
# whole-FMU tests through the C API) and the fmpy harness (validate_fmu, simulate_fmu,
# the independent scipy plant model) in the project's own virtual environment.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"

echo "== build and package the FMUs"
scripts/build-fmus.sh
cargo build --quiet --release -p cosim

echo "== Rust tests"
cargo test --release --workspace

echo "== Python environment"
bash scripts/venv.sh

echo "== fmpy harness"
.venv/bin/python -m pytest -c python/pytest.ini python/tests
