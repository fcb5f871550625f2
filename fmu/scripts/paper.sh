#!/usr/bin/env bash
# The main job: build MpsCrack.fmu and run the paper's scene through it, with
# and without the crack. Writes out/paper/ (waveform and spectrum plots,
# harmonic levels, probe records). Extra arguments go to `fmu paper`
# (e.g. --set mesh.spacing=0.25e-3).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo run --release -p fmu -- build
cargo run --release -p fmu -- paper --out out/paper "$@"
