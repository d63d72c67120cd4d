#!/usr/bin/env bash
# One command for a newcomer: set up, build the FMUs, run the main job (city stop-and-go: the
# left foot on a clutch pedal with its own dynamics for 15 minutes, the two FMUs in a loop).
#
#   scripts/setup_and_run.sh
#
# Writes out/clutch_loop.csv (every recorded value at every step) and out/clutch_loop.png.
# Extra arguments go to .venv/bin/myofmu-clutch-loop (e.g. --presses 3, --scenario ten, --fatigue-model 1, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh

printf '\n== cargo build --release\n'
cargo build --release
FMU=target/fmu/myofmu.fmu
if [ ! -f "$FMU" ]; then
    echo "error: cargo build --release did not produce $FMU" >&2
    exit 1
fi

printf '\n== cargo build --release of the left-leg FMU (target/left)\n'
MYOFMU_MODEL=data/gait2392_l.json CARGO_TARGET_DIR=target/left cargo build --release
LEFT=target/left/fmu/myofmu.fmu
if [ ! -f "$LEFT" ]; then
    echo "error: the left-leg build did not produce $LEFT" >&2
    exit 1
fi

printf '\n== main job: city stop-and-go, the left foot on the clutch, in the loop\n'
exec .venv/bin/myofmu-clutch-loop --fmu "$LEFT" "$@"
