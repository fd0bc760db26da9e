#!/usr/bin/env bash
# Build the FMU libraries and package
#   fmu/EhaController.fmu, fmu/EhaPlant.fmu           (FMI 2.0, binaries/linux64)
#   fmu/fmi3/EhaController.fmu, fmu/fmi3/EhaPlant.fmu (FMI 3.0, binaries/x86_64-linux)
# and the closed loop of the FMI 2.0 pair as fmu/EhaLoop.ssp (one parameter
# set per scenario). Each FMU's library exports only its own FMI version's
# functions (cargo features fmi2 / fmi3); target/release/libeha_fmu.so, built
# last, exports both and is what the Rust tests load.
set -euo pipefail
cd "$(dirname "$0")/.."

# One library per FMI version: build it with only that face's exports and
# keep a copy, since every build overwrites target/release/libeha_fmu.so.
build_face() { # VERSION -> target/fmi<VERSION>/libeha_fmu.so
    local v=$1
    cargo build --release --locked --lib --no-default-features --features "fmi$v"
    mkdir -p "target/fmi$v"
    cp target/release/libeha_fmu.so "target/fmi$v/libeha_fmu.so"
}
build_face 2
build_face 3
cargo build --release --locked --lib --bins
./target/release/fmu_package check modelDescription

# FMI 2.0: folder linux64. FMI 3.0: platform tuples.
./target/release/fmu_package package-fmi 2 fmu linux64=target/fmi2/libeha_fmu.so
./target/release/fmu_package package-fmi 3 fmu/fmi3 x86_64-linux=target/fmi3/libeha_fmu.so
./target/release/fmu_package ssp fmu scenarios fmu/EhaLoop.ssp
