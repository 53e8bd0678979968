#!/usr/bin/env bash
# The main job: builds both FMUs, runs the paper's Fig. 8 closed-loop scenario with the Rust
# co-simulation master and writes results/fig8.csv and results/fig8.png.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build-fmus.sh
bash scripts/venv.sh
mkdir -p results
cargo run --quiet --release -p cosim -- run scenarios/fig8.toml --out results/fig8.csv
.venv/bin/python python/plot_fig8.py results/fig8.csv results/fig8.png
echo "results: results/fig8.csv, results/fig8.png"
