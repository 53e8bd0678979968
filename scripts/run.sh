#!/usr/bin/env bash
# The main job: builds the FMUs, runs the paper's Fig. 8 closed loop (HydraulicServo +
# JointSpaceController) and the Stewart platform showcase (StewartPlatform +
# StewartController: heave and roll sines) with the Rust co-simulation master, and writes
# their results and pictures to results/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build-fmus.sh
bash scripts/venv.sh
mkdir -p results
cargo run --quiet --release -p cosim -- run scenarios/fig8.toml --out results/fig8.csv
.venv/bin/python python/plot_fig8.py results/fig8.csv results/fig8.png
echo "results: results/fig8.csv, results/fig8.png"
cargo run --quiet --release -p cosim -- run scenarios/stewart_showcase.toml --out results/stewart.csv
.venv/bin/python python/plot_stewart.py results/stewart.csv results/stewart.png \
    --drawing results/stewart_platform.png --gif results/stewart.gif --scenario scenarios/stewart_showcase.toml
echo "results: results/stewart.csv, results/stewart.png, results/stewart_platform.png, results/stewart.gif"
