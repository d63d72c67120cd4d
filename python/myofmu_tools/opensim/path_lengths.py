"""OpenSim 4.6 muscle-tendon lengths of one leg at random postures, for the wrapping tests.

For each sample: the leg's coordinates (SIDE "r" or "l"; the pelvis at the default pose)
drawn in their ranges, locked ones at their default, a third in deep flexion (knee beyond 90
degrees, hip beyond 60); every dependent coordinate of a CoordinateCouplerConstraint set to
its function of the independent one; then each leg muscle's ``getLength``, and the length at
each free leg coordinate moved by +-H (1e-6) for the slope (the moment arm -dL/dq by central
differences: OpenSim's own length, path recomputed at each).

    PYTHONPATH=python python -m myofmu_tools.opensim.path_lengths MODEL.osim SIDE N SEED OUT.csv

Columns: sample, q_<c> of the leg's free coordinates, muscle, length (m), ma_<c> (m).
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.opensim.body_poses import couplers, leg_coordinates, leg_joints
from myofmu_tools.tables import write_csv

H = 1e-6


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    model_file, side, n, seed, out = argv[0], argv[1], int(argv[2]), int(argv[3]), argv[4]
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    state = model.initSystem()
    coupled = {d: (i, s, f) for d, i, s, f in couplers(osim, model)}
    coords = [c for c in leg_coordinates(model, side)[6:]
              if c.getName() not in coupled and not c.getDefaultLocked()]
    leg = {j.getChildFrame().findBaseFrame().getName() for j in leg_joints(model, side)}
    muscles = []
    for m in model.getMuscles():
        pts = m.getGeometryPath().getPathPointSet()
        bodies = {pts.get(k).getParentFrame().findBaseFrame().getName() for k in range(pts.getSize())}
        if bodies <= leg and bodies != {"pelvis"}:
            muscles.append(m)

    def apply(q: dict):
        for c in coords:
            c.setValue(state, q[c.getName()], False)
        for d, (i, s, f) in coupled.items():
            if i in q:
                model.getCoordinateSet().get(d).setValue(state, s * f.calcValue(osim.Vector(1, q[i])), False)
        model.realizePosition(state)

    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        q = {}
        for c in coords:
            name = c.getName()
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if k % 3 == 1 and name.startswith("knee_angle"):
                lo = max(lo, np.pi / 2)
            if k % 3 == 1 and name.startswith("hip_flexion"):
                lo = max(lo, np.pi / 3)
            q[name] = float(rng.uniform(lo, hi))
        apply(q)
        length = {m.getName(): m.getLength(state) for m in muscles}
        ma = {m.getName(): {} for m in muscles}
        for c in coords:
            name = c.getName()
            moved = {}
            for h in (H, -H):
                apply({**q, name: q[name] + h})
                moved[h] = {m.getName(): m.getLength(state) for m in muscles}
            for m in muscles:
                ma[m.getName()][name] = -(moved[H][m.getName()] - moved[-H][m.getName()]) / (2 * H)
        apply(q)
        for m in muscles:
            rows.append({
                "sample": k,
                **{f"q_{c}": v for c, v in q.items()},
                "muscle": m.getName(),
                "length": length[m.getName()],
                **{f"ma_{c}": v for c, v in ma[m.getName()].items()},
            })
    write_csv(out, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
