"""OpenSim 4.6 computations for the tests that re-run OpenSim (optional package ``opensim``).

* ``OsimLeg.geometry(q)``: muscle-tendon length and moment arms of the right-leg muscles.
* ``OsimLeg.inverse_dynamics(table, rows)``: InverseDynamicsSolver with the foot load applied
  to calcn_r as a PrescribedForce (force, point and torque in ground), muscles not applying
  force: what OpenSim's InverseDynamicsTool does.
* ``right_leg_muscles(model)``: the muscles of the right leg (gait2392: 43), as myofmu has them.

opensim is imported where it is used, so this module imports without it.
"""
from __future__ import annotations

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
# Trunk muscles of gait2392 whose names end in _r too.
TRUNK = ("ercspn", "intobl", "extobl")


def sample_arguments(argv: list[str] | None, doc: str):
    """`MODEL N SEED OUT` of a helper that writes N random states drawn with SEED to OUT,
    as (model, n, seed, out); an exit code instead where there is nothing to run: 0 after
    printing `doc` for --help, 2 after printing it on stderr for other arguments."""
    import sys

    argv = sys.argv[1:] if argv is None else argv
    if argv in (["-h"], ["--help"]):
        print(doc)
        return 0
    if len(argv) != 4:
        print(doc, file=sys.stderr)
        return 2
    return argv[0], int(argv[1]), int(argv[2]), argv[3]


def right_leg_muscles(model) -> list:
    """The right-leg muscles of an OpenSim model: names ending in ``_r``, trunk muscles left out."""
    muscles = model.getMuscles()
    return [muscles.get(i) for i in range(muscles.getSize())
            if muscles.get(i).getName().endswith("_r")
            and not muscles.get(i).getName().startswith(TRUNK)]


class OsimLeg:
    def __init__(self, model_file, table: dict | None = None):
        import opensim as osim

        self.osim = osim
        model = osim.Model(str(model_file))
        muscles = model.getMuscles()
        for i in range(muscles.getSize()):
            muscles.get(i).set_appliesForce(False)
        if table is not None:
            # the foot load, linear in time between the table's rows (exact at the rows)
            f = osim.PrescribedForce("foot_load", model.getBodySet().get("calcn_r"))
            f.setPointIsInGlobalFrame(True)
            f.setForceIsInGlobalFrame(True)
            t = table["time"]

            f.setForceFunctions(*[_plf(osim, t, table[f"foot.force.{a}"]) for a in "xyz"])
            f.setPointFunctions(*[_plf(osim, t, table[f"foot.point.{a}"]) for a in "xyz"])
            f.setTorqueFunctions(*[_plf(osim, t, table[f"foot.torque.{a}"]) for a in "xyz"])
            model.addForce(f)
        self.model = model
        self.state = model.initSystem()
        self.coords = model.getCoordinateSet()
        self.muscles = right_leg_muscles(model)
        self.solver = osim.InverseDynamicsSolver(model)
        # index of each coordinate's speed in the state's U (the order of udot and of tau)
        self.uindex = {}
        n = self.state.getNU()
        for i in range(self.coords.getSize()):
            c = self.coords.get(i)
            for j in range(self.coords.getSize()):
                self.coords.get(j).setSpeedValue(self.state, 0.0)
            c.setSpeedValue(self.state, 1.0)
            u = self.state.getU()
            hits = [k for k in range(n) if u.get(k) == 1.0]
            assert len(hits) == 1
            self.uindex[c.getName()] = hits[0]

    def set_q(self, q: dict, qd: dict | None = None):
        for i in range(self.coords.getSize()):
            c = self.coords.get(i)
            c.setValue(self.state, float(q.get(c.getName(), 0.0)), False)
            c.setSpeedValue(self.state, float((qd or {}).get(c.getName(), 0.0)))
        self.model.realizeVelocity(self.state)

    def geometry(self, q: dict) -> dict:
        """{muscle: {"length": L, coord: moment arm}} for the right-leg muscles."""
        self.set_q(q)
        out = {}
        for m in self.muscles:
            path = m.getGeometryPath()
            r = {"length": path.getLength(self.state)}
            for c in cm.LEG:
                r[c] = path.computeMomentArm(self.state, self.coords.get(c))
            out[m.getName()] = r
        return out

    def inverse_dynamics(self, table: dict, rows) -> dict:
        """{coord: array of generalized forces} of the right leg at the given table rows."""
        osim = self.osim
        res = {c: [] for c in cm.LEG}
        n = self.state.getNU()
        for i in rows:
            self.state.setTime(float(table["time"][i]))
            self.set_q({c: table[f"q.{c}"][i] for c in cm.COORDS},
                       {c: table[f"qd.{c}"][i] for c in cm.COORDS})
            udot = osim.Vector(n, 0.0)
            for c in cm.COORDS:
                udot.set(self.uindex[c], float(table[f"qdd.{c}"][i]))
            tau = self.solver.solve(self.state, udot)
            for c in cm.LEG:
                res[c].append(tau.get(self.uindex[c]))
        return {c: np.asarray(v) for c, v in res.items()}


def _plf(osim, t, y):
    f = osim.PiecewiseLinearFunction()
    for ti, yi in zip(t, y):
        f.addPoint(float(ti), float(yi))
    return f
