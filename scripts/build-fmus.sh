#!/usr/bin/env bash
# Builds the FMU libraries in release and packages dist/HydraulicServo.fmu,
# dist/JointSpaceController.fmu, dist/StewartPlatform.fmu and dist/StewartController.fmu.
set -euo pipefail
cd "$(dirname "$0")/.."
for crate in hydraulic-servo joint-space-controller stewart-platform stewart-controller; do
    cargo rustc --quiet --release -p "$crate" --crate-type cdylib --features export
done
cargo run --quiet --release -p servo-fmus --bin package-fmus -- --out dist
