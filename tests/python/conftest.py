"""Shared fixtures of the Python tests of myofmu.

FMUs:
  ``fmu_path``      the default FMU (generic gait2392), ``target/fmu/myofmu.fmu`` from
                    ``cargo build --release`` (scripts/test.sh builds it first), or $MYOFMU_FMU.
                    Missing FMU = failure, not skip: every test here is about that FMU.
  ``subject_fmu``   the FMU of the subject01 model, built once per session with
                    ``MYOFMU_MODEL=data/subject01_r.json`` into ``CARGO_TARGET_DIR=target/subject01``
                    (so the default FMU is not clobbered), or $MYOFMU_SUBJECT_FMU.
  ``left_fmu``      the left-leg FMU (``data/gait2392_l.json``) of the main job, built with
                    ``CARGO_TARGET_DIR=target/left`` (scripts/test.sh builds it first), or
                    $MYOFMU_LEFT_FMU.
  ``pedal_fmu``     the PythonFMU spring pedal (myofmu_tools.pedal.spring_slave), built into a temp folder;
  ``dynamic_pedal_fmu`` the pedal with its own dynamics (myofmu_tools.pedal.dynamic_slave).
  ``contact_pedal_fmu`` the pedal that pushes back on a moving foot (myofmu_tools.pedal.contact_slave).
Both Rust FMUs are copied into the session's temp folder first, so a later build does not
change an FMU under a running test.

Reference data: ``../shared/reference/opensim`` beside the project (or $MYOFMU_SHARED/reference/
opensim). Tests that need it skip with a message saying so when it is absent.

The code under test is the package myofmu_tools of this checkout (python/myofmu_tools),
installed editable into the venv by scripts/setup.sh (`pip install -e .`); the session does
not start when the venv has it from another checkout.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import myofmu_tools
from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal.build import (build_contact_pedal_fmu, build_dynamic_pedal_fmu,
                                     build_pedal_fmu)
from myofmu_tools.paths import DEFAULT_FMU, LEFT_FMU, LEFT_MODEL, LEFT_TARGET, REFERENCE

ROOT = Path(__file__).resolve().parents[2]
SUBJECT_MODEL = "data/subject01_r.json"
SUBJECT_TARGET = ROOT / "target" / "subject01"


def pytest_configure(config):
    installed = Path(myofmu_tools.__file__).resolve().parent
    if installed != ROOT / "python" / "myofmu_tools":
        raise pytest.UsageError(f"myofmu_tools is installed from {installed}, not from this "
                                f"checkout ({ROOT}): run `pip install -e {ROOT}` in the venv")


def command(name: str) -> str:
    """The console entry point ``name`` (pyproject.toml [project.scripts]) of the venv that runs
    the tests, as setup.sh installs it; fail saying so when it is not installed."""
    exe = Path(sys.executable).parent / name
    if not exe.is_file():
        pytest.fail(f"{exe} is missing: the venv's install of myofmu_tools predates its entry "
                    f"point; run scripts/setup.sh (pip install -e .)", pytrace=False)
    return str(exe)


def reference(*parts) -> Path:
    """A file under ../shared/reference/opensim, or skip the test saying it is missing."""
    p = REFERENCE.joinpath(*parts)
    if not p.exists():
        pytest.skip(f"reference data absent: {p} (../shared is not beside the project; "
                    f"set MYOFMU_SHARED to the folder that holds reference/)")
    return p


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory) -> Path:
    src = Path(os.environ.get("MYOFMU_FMU", DEFAULT_FMU))
    if not src.is_file():
        pytest.fail(f"no FMU at {src}: build it with `cargo build --release` "
                    f"(scripts/test.sh does) or point MYOFMU_FMU at one", pytrace=False)
    dst = tmp_path_factory.mktemp("fmu") / "myofmu.fmu"
    shutil.copy(src, dst)
    return dst


@pytest.fixture(scope="session")
def subject_fmu(tmp_path_factory, fmu_path) -> Path:
    """The subject01 FMU. Depends on fmu_path so the default FMU is copied before this build."""
    reference("trial", "subject01_walk1_inputs.csv")
    dst = tmp_path_factory.mktemp("subject01") / "myofmu.fmu"
    if os.environ.get("MYOFMU_SUBJECT_FMU"):
        shutil.copy(os.environ["MYOFMU_SUBJECT_FMU"], dst)
        return dst
    if not (ROOT / SUBJECT_MODEL).is_file():
        pytest.fail(f"{SUBJECT_MODEL} is missing: the subject01 model data of the project", pytrace=False)
    default_mtime = DEFAULT_FMU.stat().st_mtime_ns if DEFAULT_FMU.exists() else None
    env = dict(os.environ, MYOFMU_MODEL=SUBJECT_MODEL, CARGO_TARGET_DIR=str(SUBJECT_TARGET))
    r = subprocess.run(["cargo", "build", "--release"], cwd=ROOT, env=env,
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.fail(f"building the subject01 FMU failed:\n{r.stderr[-4000:]}", pytrace=False)
    built = SUBJECT_TARGET / "fmu" / "myofmu.fmu"
    if not built.is_file():
        found = sorted(SUBJECT_TARGET.rglob("*.fmu"))
        if len(found) == 1:
            built = found[0]
        elif DEFAULT_FMU.exists() and DEFAULT_FMU.stat().st_mtime_ns != default_mtime:
            # the packaging wrote into target/fmu regardless of CARGO_TARGET_DIR: take that
            # one and put the default FMU back
            shutil.copy(DEFAULT_FMU, dst)
            shutil.copy(fmu_path, DEFAULT_FMU)
            return dst
        else:
            pytest.fail(f"the subject01 build made no FMU under {SUBJECT_TARGET} "
                        f"(found {found})", pytrace=False)
    shutil.copy(built, dst)
    return dst


@pytest.fixture(scope="session")
def left_fmu(tmp_path_factory, fmu_path) -> Path:
    """The left-leg FMU. Depends on fmu_path so the default FMU is copied before this build."""
    dst = tmp_path_factory.mktemp("left") / "myofmu.fmu"
    if os.environ.get("MYOFMU_LEFT_FMU"):
        shutil.copy(os.environ["MYOFMU_LEFT_FMU"], dst)
        return dst
    env = dict(os.environ, MYOFMU_MODEL=LEFT_MODEL, CARGO_TARGET_DIR=str(LEFT_TARGET))
    r = subprocess.run(["cargo", "build", "--release"], cwd=ROOT, env=env,
                       capture_output=True, text=True)
    if r.returncode != 0 or not LEFT_FMU.is_file():
        pytest.fail(f"building the left-leg FMU failed:\n{r.stderr[-4000:]}", pytrace=False)
    shutil.copy(LEFT_FMU, dst)
    return dst


@pytest.fixture(scope="session")
def pedal_fmu(tmp_path_factory) -> Path:
    return build_pedal_fmu(tmp_path_factory.mktemp("pedal"))


@pytest.fixture(scope="session")
def dynamic_pedal_fmu(tmp_path_factory) -> Path:
    return build_dynamic_pedal_fmu(tmp_path_factory.mktemp("dynamic_pedal"))


@pytest.fixture(scope="session")
def contact_pedal_fmu(tmp_path_factory) -> Path:
    return build_contact_pedal_fmu(tmp_path_factory.mktemp("contact_pedal"))


@pytest.fixture(scope="session")
def clutch_motion_full():
    """The default clutch-pedal motion at 1 kHz (every key of clutch_motion.generate)."""
    return cm.generate(cm.ClutchSetup(), dt=0.001)


@pytest.fixture(scope="session")
def clutch_motion_table(clutch_motion_full):
    """The same motion as an FMU input table (time + the 48 inputs)."""
    table = {"time": clutch_motion_full["time"]}
    table.update({n: clutch_motion_full[n] for n in cm.input_names()})
    return table
