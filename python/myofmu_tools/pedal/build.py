"""Build the pedal FMUs with PythonFMU: the kinematic spring pedal (ClutchPedal.fmu, the slave
myofmu_tools.pedal.spring_slave), the pedal with its own dynamics (DynamicPedal.fmu, the slave
myofmu_tools.pedal.dynamic_slave) and the pedal that pushes back on a moving foot
(ContactPedal.fmu, myofmu_tools.pedal.contact_slave); the last two can get and set their FMU
state.

    .venv/bin/myofmu-build-pedal [DEST_DIR]      (default: target/pedal_fmu)

The FMU runs its Python code in the Python of the process that loads it (fmpy, libcosimpy),
which must have numpy. Importable as ``build_pedal_fmu(dest) -> Path`` and
``build_dynamic_pedal_fmu(dest) -> Path``, ``build_contact_pedal_fmu(dest) -> Path``.
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from myofmu_tools.paths import ROOT

HERE = Path(__file__).resolve().parent
PACKAGE = HERE.parent
# What the slave module needs of the package, packed into the FMU's resources (paths in the
# package; the two __init__.py import nothing).
PACKED = ("__init__.py", "pedal/__init__.py", "pedal/clutch_motion.py", "pedal/dynamics.py",
          "pedal/contact.py", "pedal/slave_variables.py")


def _build(slave: str, model: str, dest, **options) -> Path:
    """Build ``model``.fmu from the slave module ``slave`` into the folder ``dest``.

    PythonFMU imports the slave module by its file name from the file's folder (and puts that
    folder on sys.path), so the slave is copied into a temporary folder as ``model``.py, with
    the package files it imports in myofmu_tools/ beside it.
    """
    from pythonfmu.builder import FmuBuilder

    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="pedal-fmu-") as tmp:
        src = Path(tmp) / f"{model}.py"
        shutil.copy(HERE / slave, src)
        pkg = Path(tmp) / "myofmu_tools"
        for name in PACKED:
            (pkg / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(PACKAGE / name, pkg / name)
        fmu = FmuBuilder.build_FMU(src, dest=dest, project_files=[pkg], **options)
    return Path(fmu)


def build_pedal_fmu(dest) -> Path:
    """Build ClutchPedal.fmu (the kinematic spring pedal) into ``dest``; return its path."""
    return _build("spring_slave.py", "ClutchPedal", dest)


def build_dynamic_pedal_fmu(dest) -> Path:
    """Build DynamicPedal.fmu (mass, progressive spring, damping, stops) into ``dest``."""
    return _build("dynamic_slave.py", "DynamicPedal", dest, canGetAndSetFMUstate=True)


def build_contact_pedal_fmu(dest) -> Path:
    """Build ContactPedal.fmu (the pad pushing back on a moving foot: the forward mode's
    partner, myofmu_tools.pedal.contact_slave) into ``dest``."""
    return _build("contact_slave.py", "ContactPedal", dest, canGetAndSetFMUstate=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dest", nargs="?", default=str(ROOT / "target" / "pedal_fmu"),
                    help="folder of the FMU (default %(default)s)")
    a = ap.parse_args(argv)
    print(build_pedal_fmu(a.dest))
    print(build_dynamic_pedal_fmu(a.dest))
    print(build_contact_pedal_fmu(a.dest))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
