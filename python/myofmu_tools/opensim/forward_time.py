"""Wall time of OpenSim 4.6's forward simulation of the right leg, for benches/forward.rs.

The case of the bench: the pelvis, the left leg and the lumbar joint locked at their default
values (the pelvis's are those of data/subject01_r.json, imported from it), the muscles other than
the right leg's 43 removed (they would add states), the right leg's coordinates at mid-range
and at rest, every right-leg muscle's excitation from a PrescribedController: 0.01 (relaxed),
or the bench's excitations on its 1 ms grid as PiecewiseConstantFunctions (a master's
zero-order hold). Activations start at the first excitations and the fibers at equilibrium
(`equilibrateMuscles`); then a Manager with RungeKuttaMerson at accuracy 1e-9 integrates to
SECONDS in one call, timed (the setup is not). Compliant tendons: OpenSim 4.6 refuses a rigid
Thelen2003Muscle.

    PYTHONPATH=python python -m myofmu_tools.opensim.forward_time MODEL.osim SECONDS [EXCITATIONS.csv]

EXCITATIONS.csv: a `time` column (the grid's step starts) and one column per right-leg muscle.
Prints one JSON line: simulated seconds, wall seconds, the real-time factor (simulated over
wall seconds).
"""
from __future__ import annotations

import json
import sys
import time

from myofmu_tools.pedal.clutch_motion import LEG
from myofmu_tools.opensim.tools import right_leg_muscles


def build(osim, model_file: str, excitations: dict | None):
    model = osim.Model(model_file)
    keep = {m.getName() for m in right_leg_muscles(model)}
    forces = model.updForceSet()
    for i in reversed(range(forces.getSize())):
        if osim.Muscle.safeDownCast(forces.get(i)) is not None and forces.get(i).getName() not in keep:
            forces.remove(i)
    controller = osim.PrescribedController()
    controller.setName("excitations")
    muscles = right_leg_muscles(model)
    for mu in muscles:
        controller.addActuator(mu)
        if excitations is None:
            f = osim.Constant(0.01)
        else:
            f = osim.PiecewiseConstantFunction()
            for t, u in zip(excitations["time"], excitations[mu.getName()]):
                f.addPoint(float(t), float(u))
        controller.prescribeControlForActuator(mu.getName(), f)
    model.addController(controller)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    for i in range(coords.getSize()):
        co = coords.get(i)
        if co.getName() in LEG:
            co.setValue(state, 0.5 * (co.getRangeMin() + co.getRangeMax()), False)
        else:
            co.setLocked(state, True)
        co.setSpeedValue(state, 0.0)
    for mu in muscles:
        u0 = 0.01 if excitations is None else float(excitations[mu.getName()][0])
        mu.setActivation(state, u0)
    model.realizePosition(state)
    model.equilibrateMuscles(state)
    return model, state


def read_excitations(path: str) -> dict:
    import csv

    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    if len(argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    import opensim as osim

    osim.Logger.setLevelString("error")
    seconds = float(argv[1])
    excitations = read_excitations(argv[2]) if len(argv) == 3 else None
    model, state = build(osim, argv[0], excitations)
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(1e-9)
    state.setTime(0.0)
    manager.initialize(state)
    start = time.perf_counter()
    manager.integrate(seconds)
    wall = time.perf_counter() - start
    print(json.dumps({"simulated": seconds, "wall": wall, "real_time_factor": seconds / wall}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
