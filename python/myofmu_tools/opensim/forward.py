"""OpenSim 4.6 accelerations of the right leg at random states, for the forward-dynamics test.

For each sample: every force of the model off (muscles included), a CoordinateActuator on each
right-leg coordinate with its actuation overridden by a random generalized force, a
PrescribedForce on calcn_r (force at a point and a torque, all in ground), and the six pelvis
coordinates prescribed by quadratics in time whose value, speed and acceleration at t = 0 are
the sample's (our model's base: the pelvis moves as given). The right leg's coordinates get a
random value inside their range and a random speed; the left leg and the lumbar joint stay at
0 (with the pelvis prescribed they do not act on the right leg). Then `realizeAcceleration`,
and each right-leg coordinate's `getAccelerationValue`.

    PYTHONPATH=python python -m myofmu_tools.opensim.forward MODEL.osim N SEED OUT.csv

Columns: sample; per pelvis and right-leg coordinate c: q_c, u_c, and udot_c (the pelvis's
prescribed, the leg's OpenSim's answer); tau_c per leg coordinate; force_x..z, point_x..z,
torque_x..z.
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.pedal.clutch_motion import LEG, PELVIS
from myofmu_tools.opensim.tools import sample_arguments
from myofmu_tools.tables import write_csv


def sample(rng, coords) -> dict:
    """A random state of the kind tests/model/model_forward_dynamics.rs draws."""
    row = {}
    for c in PELVIS:
        co = coords.get(c)
        rot = co.getMotionType() == 1  # Rotational
        row[f"q_{c}"] = co.getDefaultValue() + float(rng.uniform(-0.3, 0.3))
        row[f"u_{c}"] = float(rng.uniform(-5, 5) if rot else rng.uniform(-1, 1))
        row[f"udot_{c}"] = float(rng.uniform(-10, 10))
    for c in LEG:
        co = coords.get(c)
        row[f"q_{c}"] = float(rng.uniform(co.getRangeMin(), co.getRangeMax()))
        row[f"u_{c}"] = float(rng.uniform(-5, 5))
        row[f"tau_{c}"] = float(rng.uniform(-100, 100))
    for k, (name, s) in enumerate((("force", 300.0), ("point", 0.2), ("torque", 5.0))):
        for x in "xyz":
            row[f"{name}_{x}"] = float(rng.uniform(-s, s)) + (500.0 if name == "force" and x == "y" else 0.0)
    return row


def accelerations(osim, model_file: str, row: dict) -> dict:
    model = osim.Model(model_file)
    fs = model.getForceSet()
    for i in range(fs.getSize()):
        fs.get(i).set_appliesForce(False)
    coords = model.getCoordinateSet()
    actuators = []
    for c in LEG:
        a = osim.CoordinateActuator(c)
        a.setName(f"tau_{c}")
        a.setOptimalForce(1.0)
        model.addForce(a)
        actuators.append(a)
    foot = osim.PrescribedForce("foot_load", model.getBodySet().get("calcn_r"))
    foot.setForceIsInGlobalFrame(True)
    foot.setPointIsInGlobalFrame(True)
    foot.setForceFunctions(*(osim.Constant(row[f"force_{x}"]) for x in "xyz"))
    foot.setPointFunctions(*(osim.Constant(row[f"point_{x}"]) for x in "xyz"))
    foot.setTorqueFunctions(*(osim.Constant(row[f"torque_{x}"]) for x in "xyz"))
    model.addForce(foot)
    for c in PELVIS:
        q, u, a = row[f"q_{c}"], row[f"u_{c}"], row[f"udot_{c}"]
        co = coords.get(c)
        co.setPrescribedFunction(osim.PolynomialFunction(osim.Vector([0.5 * a, u, q])))
        co.setDefaultIsPrescribed(True)
    state = model.initSystem()
    state.setTime(0.0)
    for i in range(coords.getSize()):
        co = coords.get(i)
        co.setValue(state, row.get(f"q_{co.getName()}", 0.0), False)
        co.setSpeedValue(state, row.get(f"u_{co.getName()}", 0.0))
    model.realizeVelocity(state)
    for c, a in zip(LEG, actuators):
        a.overrideActuation(state, True)
        a.setOverrideActuation(state, row[f"tau_{c}"])
    model.realizeAcceleration(state)
    return {f"udot_{c}": coords.get(c).getAccelerationValue(state) for c in LEG}


def main(argv: list[str] | None = None) -> int:
    args = sample_arguments(argv, __doc__)
    if isinstance(args, int):
        return args
    model_file, n, seed, out = args
    import opensim as osim

    osim.Logger.setLevelString("error")
    base = osim.Model(model_file)  # kept: its coordinate set lives in it
    coords = base.getCoordinateSet()
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        row = {"sample": k, **sample(rng, coords)}
        row.update(accelerations(osim, model_file, row))
        rows.append(row)
    write_csv(out, rows)
    print(f"{n} samples written to {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
