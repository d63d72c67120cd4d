#!/usr/bin/env python3
"""Probe OpenSim 4.6's Thelen2003Muscle at chosen points, for tests/muscle_curves.rs.

Writes muscle_probe_params.csv (the made-up muscles probed) and muscle_probe.csv (OpenSim's
answers) beside this script (or into --out DIR). Needs the PyPI package `opensim` 4.6 and the
package myofmu_tools (its CSV writer), both in the .venv of scripts/setup.sh:
    .venv/bin/python tests/muscle_data/gen_opensim_probe.py

Each muscle sits alone on a slider (muscle-tendon length = slider coordinate). Kinds of row:
  active: calcActiveFiberForceAlongTendon(a, lce, vce)            -> out1 (N)
  rigid:  calcInextensibleTendonActiveFiberForce(s, 1) at (lmt, vmt) -> out1 (N)
  state:  fiber length state lce at lmt, speed 0: passive fiber force, tendon force (N),
          pennation angle (rad), tendon length (m)                 -> out1..out4
  equil:  equilibrateMuscles at activation a, lmt, speed 0: fiber length (m), tendon force (N)
                                                                   -> out1, out2
"""
import argparse
import math
from pathlib import Path

import opensim as osim

from myofmu_tools.tables import write_csv

osim.Logger.removeFileSink()  # no opensim.log in the working directory

HERE = Path(__file__).resolve().parent
COLUMNS = ["kind", "muscle", "a", "lmt", "vmt", "lce", "vce", "out1", "out2", "out3", "out4"]

# name, max_isometric_force, optimal_fiber_length, tendon_slack_length, pennation_angle_at_optimal,
# max_contraction_velocity, FmaxTendonStrain, FmaxMuscleStrain, KshapeActive, KshapePassive, Af, Flen
MUSCLES = [
    ("gaitlike", 1000.0, 0.10, 0.20, 0.30, 10.0, 0.033, 0.6, 0.5, 4.0, 0.3, 1.8),
    ("defaults", 500.0, 0.08, 0.30, 0.0, 10.0, 0.04, 0.6, 0.45, 5.0, 0.25, 1.4),
    ("pennate", 2000.0, 0.05, 0.05, 0.6, 8.0, 0.05, 0.5, 0.4, 3.0, 0.2, 1.6),
]
FIELDS = ["name", "max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
          "pennation_angle_at_optimal", "max_contraction_velocity", "FmaxTendonStrain",
          "FmaxMuscleStrain", "KshapeActive", "KshapePassive", "Af", "Flen"]


def build(p):
    m = osim.Model()
    b = osim.Body("b", 1.0, osim.Vec3(0), osim.Inertia(1))
    m.addBody(b)
    j = osim.SliderJoint("j", m.getGround(), b)
    j.updCoordinate().setRangeMin(-10); j.updCoordinate().setRangeMax(10)
    m.addJoint(j)
    mus = osim.Thelen2003Muscle("mus", p[1], p[2], p[3], p[4])
    mus.setMaxContractionVelocity(p[5])
    mus.set_FmaxTendonStrain(p[6]); mus.set_FmaxMuscleStrain(p[7])
    mus.set_KshapeActive(p[8]); mus.set_KshapePassive(p[9]); mus.set_Af(p[10]); mus.set_Flen(p[11])
    mus.addNewPathPoint("p0", m.getGround(), osim.Vec3(0))
    mus.addNewPathPoint("p1", b, osim.Vec3(0))
    m.addForce(mus)
    s = m.initSystem()
    return m, mus, j.getCoordinate(), s


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(HERE), help="folder of the two files (default %(default)s)")
    out = Path(ap.parse_args(argv).out)
    rows = []
    for p in MUSCLES:
        name, _, ofl, tsl, alpha, vmax = p[0], p[1], p[2], p[3], p[4], p[5]
        m, mus, coord, s = build(p)
        h = ofl * math.sin(alpha)
        def row(kind, a=None, lmt=None, vmt=None, lce=None, vce=None, outs=()):
            outs = list(outs) + [None] * (4 - len(outs))
            rows.append(dict(zip(COLUMNS, [kind, name, a, lmt, vmt, lce, vce] + outs)))
        for a in (0.01, 0.3, 1.0):
            for ln in (0.3, 0.6, 0.9, 1.0, 1.2, 1.5, 1.8):
                for vn in (-1.2, -1.0, -0.6, -0.2, 0.0, 0.1, 0.4, 1.0, 3.0):
                    lce, vce = ln * ofl, vn * vmax * ofl
                    if lce <= h:
                        continue
                    try:
                        f = mus.calcActiveFiberForceAlongTendon(a, lce, vce)
                    except Exception:
                        continue  # calcfvInv did not converge: no reference
                    row("active", a, None, None, lce, vce, [f])
        for ln in (0.2, 0.7, 1.0, 1.3, 1.6):
            for vn in (-0.8, -0.3, 0.0, 0.5, 2.0):
                lmt = tsl + ln * ofl
                vmt = vn * vmax * ofl
                coord.setValue(s, lmt, False); coord.setSpeedValue(s, vmt)
                m.realizeVelocity(s)
                try:
                    f = mus.calcInextensibleTendonActiveFiberForce(s, 1.0)
                except Exception:
                    continue
                row("rigid", 1.0, mus.getLength(s), mus.getLengtheningSpeed(s), None, None, [f])
        for lmt_n in (0.9, 1.05, 1.2):
            lmt = tsl + lmt_n * ofl
            for ln in (0.8, 1.0, 1.1, 1.3, 1.6):
                lce = ln * ofl
                if lce <= h:
                    continue
                coord.setValue(s, lmt, False); coord.setSpeedValue(s, 0.0)
                mus.setActivation(s, 0.5); mus.setFiberLength(s, lce)
                m.realizeDynamics(s)
                row("state", 0.5, mus.getLength(s), 0.0, lce, None,
                    [mus.getPassiveFiberForce(s), mus.getTendonForce(s),
                     mus.getPennationAngle(s), mus.getTendonLength(s)])
        for a in (0.01, 0.2, 0.5, 1.0):
            for x in (-0.2, 0.3, 0.6, 0.9, 1.0, 1.1, 1.3, 1.6):
                lmt = tsl + x * ofl
                coord.setValue(s, lmt, False); coord.setSpeedValue(s, 0.0)
                mus.setActivation(s, a)
                try:
                    m.equilibrateMuscles(s)
                except Exception:
                    continue
                m.realizeDynamics(s)
                row("equil", a, mus.getLength(s), 0.0, None, None, [mus.getFiberLength(s), mus.getTendonForce(s)])
    head = f"Generated by tests/muscle_data/gen_opensim_probe.py with OpenSim {osim.__version__}; do not edit."
    write_csv(out / "muscle_probe_params.csv", [dict(zip(FIELDS, p)) for p in MUSCLES], comment=head)
    write_csv(out / "muscle_probe.csv", rows, comment=head)
    print(len(rows), "rows")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
