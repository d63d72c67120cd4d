"""OpenSim 4.6 inverse dynamics of one leg whose model couples coordinates (Rajagopal 2016's
patella), for the importer's tests: OpenSim's InverseDynamicsSolver (what its
InverseDynamicsTool runs: the residual forces ignoring constraints) with every force off.

For each sample: the pelvis coordinates and the leg's (SIDE "r" or "l") drawn in their ranges
(a third in deep flexion: knee beyond 90 degrees, hip beyond 60), speeds in [-2, 2] rad/s times
SPEED (0: at rest) and accelerations in [-2, 2] rad/s^2 (pelvis translations m/s, m/s^2), locked coordinates unlocked; every
dependent coordinate of a CoordinateCouplerConstraint set to its function of the independent
one with the speed and acceleration the chain rule gives (the constraint's own value, rate and
acceleration, by central differences of step 1e-4 on the function's value: the test's
tolerance covers their 1e-8 error), then ``InverseDynamicsSolver.solve``.

    PYTHONPATH=python python -m myofmu_tools.opensim.coupled_inverse_dynamics MODEL.osim SIDE N SEED SPEED OUT.csv

Columns: sample, q_<c>, qd_<c>, qdd_<c> of the pelvis and leg coordinates (the dependent ones
included), tau_<c> (N m or N) of each.
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.opensim.body_poses import couplers, leg_coordinates
from myofmu_tools.tables import write_csv


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 6:
        print(__doc__, file=sys.stderr)
        return 2
    model_file, side, n, seed, out = argv[0], argv[1], int(argv[2]), int(argv[3]), argv[5]
    speed = float(argv[4])
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    for f in model.getForceSet():
        f.set_appliesForce(False)
    for c in leg_coordinates(model, side):
        c.setDefaultLocked(False)
    state = model.initSystem()
    cs = model.getCoordinateSet()
    coords = leg_coordinates(model, side)
    coupled = {d: (i, s, f) for d, i, s, f in couplers(osim, model)}

    def uindex(name: str) -> int:
        s2 = osim.State(state)
        for i in range(cs.getSize()):
            cs.get(i).setSpeedValue(s2, 0.0)
        cs.get(name).setSpeedValue(s2, 1.0)
        u = s2.getU()
        return [k for k in range(u.size()) if u.get(k) == 1.0][0]

    index = {c.getName(): uindex(c.getName()) for c in coords}
    solver = osim.InverseDynamicsSolver(model)
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        q, qd, qdd = {}, {}, {}
        for c in coords:
            name = c.getName()
            if name in coupled:
                continue
            lo, hi = c.getRangeMin(), c.getRangeMax()
            if k % 3 == 1 and name.startswith("knee_angle"):
                lo = max(lo, np.pi / 2)
            if k % 3 == 1 and name.startswith("hip_flexion"):
                lo = max(lo, np.pi / 3)
            q[name] = float(rng.uniform(lo, hi))
            qd[name] = float(rng.uniform(-2, 2)) * speed
            qdd[name] = float(rng.uniform(-2, 2))
        for d, (i, s, f) in coupled.items():
            if i not in q:
                continue
            g = lambda x: s * f.calcValue(osim.Vector(1, x))
            h = 1e-4
            g0, gp, gm = g(q[i]), g(q[i] + h), g(q[i] - h)
            d1, d2 = (gp - gm) / (2 * h), (gp - 2 * g0 + gm) / (h * h)
            q[d], qd[d], qdd[d] = g0, d1 * qd[i], d2 * qd[i] ** 2 + d1 * qdd[i]
        for i in range(cs.getSize()):
            c = cs.get(i)
            c.setValue(state, q.get(c.getName(), 0.0), False)
            c.setSpeedValue(state, qd.get(c.getName(), 0.0))
        model.realizeVelocity(state)
        udot = osim.Vector(state.getNU(), 0.0)
        for name, v in qdd.items():
            udot.set(index[name], v)
        tau = solver.solve(state, udot)
        rows.append({
            "sample": k,
            **{f"q_{c}": v for c, v in q.items()},
            **{f"qd_{c}": v for c, v in qd.items()},
            **{f"qdd_{c}": v for c, v in qdd.items()},
            **{f"tau_{c}": tau.get(index[c]) for c in q},
        })
    write_csv(out, rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
