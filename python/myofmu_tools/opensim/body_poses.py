"""OpenSim 4.6 body poses in ground of one leg at random postures, for the importer's tests.

For each sample: the pelvis coordinates and every coordinate of leg SIDE ("r" or "l") drawn
uniformly in their ranges (locked ones unlocked first, so their joints are exercised), one
third of the samples in deep flexion (knee beyond 90 degrees, hip beyond 60, where the ranges
reach it); every coordinate a CoordinateCouplerConstraint makes dependent set to its function
of the independent one (``scale_factor * f(q)``, as opensim-core enforces it), then
``realizePosition`` and ``getTransformInGround`` of each body of the leg (the importer's
chain: the pelvis, then the bodies ending _SIDE joined to it). Sample 0 is the
default pose.

    PYTHONPATH=python python -m myofmu_tools.opensim.body_poses MODEL.osim SIDE N SEED OUT.csv

Columns: sample, q_<c> of the leg's coordinates (the dependent ones included), body, px py pz
(m), r00 .. r22 (the rotation, row-major).
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.tables import write_csv


def leg_joints(model, side: str) -> list:
    """The joint from ground to the pelvis, then every joint whose parent is already in the
    leg and whose child body ends _SIDE (the importer's chain: the arms hang off the torso)."""
    joints = [model.getJointSet().get(i) for i in range(model.getJointSet().getSize())]
    base = lambda f: f.findBaseFrame().getName()
    chain = [j for j in joints if base(j.getChildFrame()) == "pelvis"]
    grew = True
    while grew:
        grew = False
        have = {base(j.getChildFrame()) for j in chain}
        for j in joints:
            child = base(j.getChildFrame())
            if base(j.getParentFrame()) in have and child not in have and child.endswith("_" + side):
                chain.append(j)
                grew = True
    return chain


def leg_coordinates(model, side: str) -> list:
    return [j.get_coordinates(k) for j in leg_joints(model, side) for k in range(j.numCoordinates())]


def couplers(osim, model) -> list:
    """(dependent, independent, scale, function) of every CoordinateCouplerConstraint."""
    out = []
    cs = model.getConstraintSet()
    for i in range(cs.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(cs.get(i))
        if c is not None:
            names = c.getIndependentCoordinateNames()
            scale = osim.PropertyHelper.getValueDouble(c.getPropertyByName("scale_factor"))
            out.append((c.getDependentCoordinateName(), names.get(0), scale, c.getFunction()))
    return out


def free_coordinates(osim, model) -> list:
    """Every coordinate of ``model`` that is neither locked by default nor made dependent by a
    CoordinateCouplerConstraint: those a sample sets."""
    dependent = {d for d, _, _, _ in couplers(osim, model)}
    coords = model.getCoordinateSet()
    return [coords.get(i) for i in range(coords.getSize())
            if not coords.get(i).getDefaultLocked() and coords.get(i).getName() not in dependent]


def random_state(model, state, free: list, rng, max_speed: float) -> None:
    """Each free coordinate uniform inside its range less a tenth at each end, its speed
    uniform in +-``max_speed``; the constraints assembled, realized to velocity."""
    for c in free:
        lo, hi = c.getRangeMin(), c.getRangeMax()
        mg = 0.1 * (hi - lo)
        c.setValue(state, float(rng.uniform(lo + mg, hi - mg)), False)
        c.setSpeedValue(state, float(rng.uniform(-max_speed, max_speed)))
    model.assemble(state)
    model.realizeVelocity(state)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    model_file, side, n, seed, out = argv[0], argv[1], int(argv[2]), int(argv[3]), argv[4]
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    for c in leg_coordinates(model, side):
        c.setDefaultLocked(False)
    state = model.initSystem()
    coords = [c for c in leg_coordinates(model, side)]
    coupled = {d: (i, s, f) for d, i, s, f in couplers(osim, model)}
    bodies = [j.getChildFrame().findBaseFrame() for j in leg_joints(model, side)]
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        q = {}
        for c in coords:
            name = c.getName()
            if name in coupled:
                continue
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if k % 3 == 1 and name.startswith("knee_angle"):
                lo = max(lo, np.pi / 2)
            if k % 3 == 1 and name.startswith("hip_flexion"):
                lo = max(lo, np.pi / 3)
            q[name] = c.getDefaultValue() if k == 0 else float(rng.uniform(lo, hi))
        for d, (i, s, f) in coupled.items():
            if i in q:
                q[d] = s * f.calcValue(osim.Vector(1, q[i]))
        for c in coords:
            if c.getName() in q:
                c.setValue(state, q[c.getName()], False)
        model.realizePosition(state)
        for b in bodies:
            t = b.getTransformInGround(state)
            p, r = t.p(), t.R()
            rows.append({
                "sample": k,
                **{f"q_{c}": v for c, v in q.items()},
                "body": b.getName(),
                **{f"p{a}": p.get(i) for i, a in enumerate("xyz")},
                **{f"r{i}{j}": r.get(i, j) for i in range(3) for j in range(3)},
            })
    write_csv(out, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
