#!/usr/bin/env bash
# The main job: build MpsCrack.fmu and run the paper's scene through it, with
# and without the crack. Writes out/paper/ (waveform and spectrum plots,
# harmonic levels, probe records). Extra arguments go to `fmu paper`
# (e.g. --set mesh.spacing=0.25e-3).
set -euo pipefail
cd "$(dirname "$0")/../.."
source fmu/scripts/setup.sh

# The tool once (profile `tool`: no fat LTO), then the binary itself: the
# FMU's library is the only thing built with fat LTO (by `fmu build`).
cargo build --profile tool -p fmu
"$FMU_TOOL" build
"$FMU_TOOL" paper --out out/paper "$@"
