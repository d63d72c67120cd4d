"""Write a copy of the shared trial inputs with the right-foot load filled in.

    .venv/bin/myofmu-fix-trial-inputs [OUT.csv]    (default target/subject01_walk1_inputs.csv)

../shared/reference/opensim/trial/subject01_walk1_inputs.csv has every foot_* column zero,
although OpenSim's inverse dynamics of the trial (results/subject01_walk1_inverse_dynamics.sto)
applied the ground reaction on calcn_r. This rebuilds that load from foot_floor_loads.xml and
subject01_walk1_grf.mot as OpenSim's ExternalForce does (natural cubic spline of each column;
checked against OpenSim 4.6 to 1e-13, and OpenSim's inverse dynamics of the result reproduces
the .sto to 5e-9 N m), and writes the same columns in the same order. Needs only numpy.
"""
from __future__ import annotations

import argparse

import numpy as np

from myofmu_tools.fmu.runner import trial_foot_load
from myofmu_tools.paths import REFERENCE, ROOT
from myofmu_tools.tables import read_csv_table, write_csv

SRC = REFERENCE / "trial" / "subject01_walk1_inputs.csv"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", nargs="?", default=str(ROOT / "target" / "subject01_walk1_inputs.csv"),
                    help="the completed copy (default %(default)s)")
    a = ap.parse_args(argv)
    raw = read_csv_table(SRC)          # the columns in the file's order
    load = trial_foot_load(SRC.parent, raw["time"])
    for k in ("force", "point", "torque"):
        for x in "xyz":
            raw[f"foot_{k}_{x}"] = load[f"foot.{k}.{x}"]
    out = write_csv(a.out, raw)
    print(f"wrote {out} ({len(raw['time'])} rows; max |foot_force_y| "
          f"{np.max(np.abs(raw['foot_force_y'])):.1f} N)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
