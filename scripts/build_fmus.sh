#!/usr/bin/env bash
# Build the FMU library and package fmu/EhaController.fmu and fmu/EhaPlant.fmu.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --lib --bins
./target/release/fmu_package check modelDescription
./target/release/fmu_package package target/release/libeha_fmu.so fmu
