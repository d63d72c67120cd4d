"""OpenSim 4.6 muscle force bounds of the right leg at moving postures, for the compliant-tendon tests.

For each sample: every right-leg coordinate inside its range (10% margin) and a speed in
[-max_speed, max_speed] rad/s (pelvis and the left leg at zero), `realizeVelocity`, then for
activation 1 and 0.01: `setActivation` on every muscle, `equilibrateMuscles`, `getTendonForce`.
That is OpenSim's fiber-tendon equilibrium at the muscle-tendon length and lengthening speed of
the instant (Thelen2003Muscle::initMuscleState shares the speed between tendon and fiber by
their stiffnesses). Sample 0 of each speed set is the neutral posture.

    .venv/bin/myofmu-opensim-bounds MODEL.osim N SEED MAX_SPEED OUT.csv
    PYTHONPATH=python python -m myofmu_tools.opensim.bounds MODEL.osim N SEED MAX_SPEED OUT.csv

The Rust tests (test-support/src/common.rs) run it the second way, with the OpenSim Python
(MYOFMU_OPENSIM_PYTHON or .venv), so that Python needs opensim and numpy, not this package.

Columns: sample, the seven q_<c> and qd_<c>, muscle, length, speed, fmax, fmin,
fiber_max, fiber_min (fiber lengths at the two equilibria), min_fiber (the muscle's minimum
fiber length). Samples where OpenSim throws are left out and counted on stderr.
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.pedal.clutch_motion import LEG
from myofmu_tools.opensim.tools import right_leg_muscles
from myofmu_tools.tables import write_csv


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    model_file, n, seed, max_speed, out = argv[0], int(argv[1]), int(argv[2]), float(argv[3]), argv[4]
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    muscles = model.getMuscles()
    right = [osim.Thelen2003Muscle.safeDownCast(m) for m in right_leg_muscles(model)]
    rng = np.random.default_rng(seed)
    rows, failed = [], 0
    for k in range(n):
        q, qd = {}, {}
        for c in LEG:
            co = coords.get(c)
            lo, hi = co.getRangeMin(), co.getRangeMax()
            m = 0.1 * (hi - lo)
            q[c] = 0.0 if k == 0 else float(rng.uniform(lo + m, hi - m))
            qd[c] = float(rng.uniform(-max_speed, max_speed))
        for i in range(coords.getSize()):
            co = coords.get(i)
            co.setValue(state, q.get(co.getName(), 0.0), False)
            co.setSpeedValue(state, qd.get(co.getName(), 0.0))
        model.assemble(state)
        model.realizeVelocity(state)
        res = {}
        try:
            for a in (1.0, 0.01):
                for i in range(muscles.getSize()):
                    muscles.get(i).setActivation(state, a)
                model.equilibrateMuscles(state)
                model.realizeDynamics(state)
                res[a] = [(mu.getTendonForce(state), mu.getFiberLength(state)) for mu in right]
        except Exception as e:  # MuscleCannotEquilibrate: OpenSim has no answer here
            failed += 1
            print(f"sample {k}: OpenSim could not equilibrate: {str(e).splitlines()[0]}",
                  file=sys.stderr)
            continue
        for j, mu in enumerate(right):
            rows.append({
                "sample": k,
                **{f"q_{c}": q[c] for c in LEG},
                **{f"qd_{c}": qd[c] for c in LEG},
                "muscle": mu.getName(),
                "length": mu.getLength(state),
                "speed": mu.getLengtheningSpeed(state),
                "fmax": res[1.0][j][0],
                "fmin": res[0.01][j][0],
                "fiber_max": res[1.0][j][1],
                "fiber_min": res[0.01][j][1],
                "min_fiber": mu.getMinimumFiberLength(),
            })
    write_csv(out, rows)
    print(f"{n - failed} of {n} samples written to {out} ({failed} without an OpenSim answer)",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
