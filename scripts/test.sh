#!/usr/bin/env bash
# Run every test: all Rust tests, then the Python tests (pytest, tests/python) on the built FMU.
# Needs scripts/setup.sh to have run (the .venv). Exits non-zero if anything fails,
# and also if pytest collected no test at all.
#
#   scripts/test.sh                 everything
#   scripts/test.sh -k geometry     extra arguments go to pytest
set -uo pipefail
cd "$(dirname "$0")/.."

if [ ! -x .venv/bin/python ]; then
    echo "error: no .venv; run scripts/setup.sh first" >&2
    exit 2
fi
# The Python commands are the package's entry points (pyproject.toml); a .venv made before
# them has the package but not the commands.
if [ ! -x .venv/bin/myofmu-clutch-loop ]; then
    echo "error: .venv has no myofmu-* commands; run scripts/setup.sh again (pip install -e .)" >&2
    exit 2
fi

printf "\n== cargo test --release --workspace\n"
# Tests that cannot run for want of data or tools (../shared, OpenSim, a legacy model) append
# a line here (test-support/src/common.rs `skipped`); the count is printed after the run.
SKIPS=target/tmp/skipped-tests.log
mkdir -p target/tmp && rm -f "$SKIPS"
cargo test --release --workspace || { echo "error: cargo test failed" >&2; exit 1; }
if [ -s "$SKIPS" ]; then
    printf '\n== %d Rust checks SKIPPED (they passed without checking):\n' "$(wc -l < "$SKIPS")"
    sed 's/^/   /' "$SKIPS"
else
    printf '\n== no Rust check skipped\n'
fi

# The fuzz targets ran above with their fixed seed; once more with the day's seed, so that
# every day's CI explores other inputs (a finding prints the seed to repeat it with).
SEED=${MYOFMU_FUZZ_SEED:-$(date -u +%Y%m%d)}
printf '\n== fuzz (tests/fuzz), seed %s\n' "$SEED"
MYOFMU_FUZZ_SEED=$SEED cargo test --release --test fuzz -- --nocapture > target/tmp/fuzz.log 2>&1
rc=$?
grep -E '^fuzz |finding' target/tmp/fuzz.log
if [ $rc -ne 0 ]; then
    echo "error: fuzzing with MYOFMU_FUZZ_SEED=$SEED found something (target/tmp/fuzz.log)" >&2
    exit 1
fi

printf '\n== cargo build --release (the FMU for the Python tests)\n'
cargo build --release || { echo "error: cargo build failed" >&2; exit 1; }

# The FMU of the subject01 model, for the inverse-dynamics test against OpenSim's trial results
# (tests/python/conftest.py builds it the same way if it is missing). Its own target dir keeps
# the default FMU target/fmu/myofmu.fmu as it is.
SHARED=${MYOFMU_SHARED:-../shared}
if [ -d "$SHARED/reference/opensim" ] && [ -f data/subject01_r.json ] && [ -z "${MYOFMU_SUBJECT_FMU:-}" ]; then
    printf '\n== cargo build --release of the subject01 FMU (target/subject01)\n'
    MYOFMU_MODEL=data/subject01_r.json CARGO_TARGET_DIR=target/subject01 cargo build --release \
        || { echo "error: building the subject01 FMU failed" >&2; exit 1; }
fi

# The left-leg FMU (data/gait2392_l.json) of the main job and its tests, in target/left.
if [ -z "${MYOFMU_LEFT_FMU:-}" ]; then
    printf '\n== cargo build --release of the left-leg FMU (target/left)\n'
    MYOFMU_MODEL=data/gait2392_l.json CARGO_TARGET_DIR=target/left cargo build --release \
        || { echo "error: building the left-leg FMU failed" >&2; exit 1; }
fi

printf '\n== pytest tests/python\n'
.venv/bin/python -m pytest tests/python -ra "$@"
rc=$?
if [ $rc -eq 5 ]; then
    echo "error: pytest collected no tests" >&2
    exit 1
fi
exit $rc
