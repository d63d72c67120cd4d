#!/usr/bin/env bash
# Set up everything myofmu needs besides Rust, on Debian: system packages, the Python venv .venv.
# Safe to run again: it only installs what is missing.
#
#   scripts/setup.sh              apt packages + .venv (requirements.txt, the package myofmu_tools
#                                 editable, and opensim if it installs)
#   MYOFMU_OPENSIM=0 scripts/setup.sh     skip the optional opensim==4.6 package
#   PYTHON=/path/to/python3.11 scripts/setup.sh   choose the interpreter of the venv
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

say() { printf '\n== %s\n' "$*"; }

# --- system packages ---------------------------------------------------------------------
# libclang-dev: bindgen (fmi-sys crate) needs libclang. binutils: nm, for the export test.
# pkg-config, build-essential: the C toolchain that cargo's build scripts use.
# coinor-libipopt-dev: IPOPT, the NLP solver of `myofmu optimize` (nlp/, found by pkg-config).
APT_PKGS=(libclang-dev binutils build-essential pkg-config coinor-libipopt-dev)
PY=${PYTHON:-}
if [ -z "$PY" ]; then
    if command -v python3.11 >/dev/null 2>&1; then PY=python3.11; else PY=python3; fi
fi
# A Debian system python needs python3-venv for `python -m venv` (ensurepip).
if ! "$PY" -c 'import ensurepip, venv' >/dev/null 2>&1; then
    APT_PKGS+=(python3-venv)
fi
missing=()
for p in "${APT_PKGS[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    say "apt-get install ${missing[*]}"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
    say "system packages present: ${APT_PKGS[*]}"
fi

# --- Python venv -------------------------------------------------------------------------
ver=$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
if [ "$ver" != "3.11" ]; then
    echo "warning: $PY is Python $ver; myofmu's Python side is tested with 3.11 (set PYTHON=...)" >&2
fi
if [ ! -x .venv/bin/python ]; then
    say "creating .venv with $PY ($ver)"
    "$PY" -m venv .venv
fi
VPY="$ROOT/.venv/bin/python"
say "pip install -r requirements.txt"
"$VPY" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$VPY" -m pip install --quiet --disable-pip-version-check -r requirements.txt
# The project's own Python package (python/myofmu_tools, pyproject.toml), editable: the tests
# import it from this checkout, and its commands are installed as .venv/bin/myofmu-*.
say "pip install -e . (myofmu_tools)"
"$VPY" -m pip install --quiet --disable-pip-version-check -e .
if [ "${MYOFMU_OPENSIM:-1}" != "0" ]; then
    say "pip install -r requirements-opensim.txt (optional)"
    if ! "$VPY" -m pip install --quiet --disable-pip-version-check -r requirements-opensim.txt; then
        echo "warning: opensim==4.6 did not install; the tests that re-run OpenSim will skip" >&2
    fi
fi
"$VPY" - <<'EOF'
import importlib
for m in ("numpy", "matplotlib", "pytest", "fmpy", "libcosimpy", "fmu_manipulation_toolbox", "pythonfmu", "myofmu_tools", "opensim"):
    try:
        mod = importlib.import_module(m)
        print(f"  {m:26s} {getattr(mod, '__version__', 'ok')}")
    except Exception as e:  # opensim is optional
        print(f"  {m:26s} not available ({type(e).__name__})")
EOF
say "setup done: Python venv at $ROOT/.venv"
