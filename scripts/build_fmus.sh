#!/usr/bin/env bash
# Build the FMU library and package fmu/EhaController.fmu and fmu/EhaPlant.fmu,
# and the closed loop of both as fmu/EhaLoop.ssp (one parameter set per scenario).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --lib --bins
./target/release/fmu_package check modelDescription
./target/release/fmu_package package target/release/libeha_fmu.so fmu
./target/release/fmu_package ssp fmu scenarios fmu/EhaLoop.ssp
