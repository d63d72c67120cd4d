"""OpenSim 4.6 muscle state derivatives of the right leg at random states, for the muscle tests.

For each sample: the right-leg coordinates at random values inside their range and random
speeds (pelvis, left leg and lumbar at 0), and for every right-leg Thelen2003Muscle a random
activation (some below the minimum), excitation and fiber length (mostly with the tendon taut
up to 4 % strain, some anywhere in 0.4..1.6 optimal lengths, some at or below the minimum
fiber length); `realizeVelocity`, the excitations set as the model's controls, then
`realizeDynamics` and each muscle's `getActivationRate`, `getFiberVelocity` (the fiber-length
state's derivative) and `getTendonForce`. Then `equilibrateMuscles` at the same activations
and speeds, and each muscle's equilibrium fiber length.

    PYTHONPATH=python python -m myofmu_tools.opensim.muscle_rates MODEL.osim N SEED OUT.csv

Columns: sample, muscle, length, speed (muscle-tendon, OpenSim's), activation, excitation,
fiber_length, activation_rate, fiber_velocity, tendon_force, equilibrium_fiber_length (empty
where OpenSim could not equilibrate).
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.pedal.clutch_motion import LEG
from myofmu_tools.opensim.tools import right_leg_muscles, sample_arguments
from myofmu_tools.tables import write_csv


def main(argv: list[str] | None = None) -> int:
    args = sample_arguments(argv, __doc__)
    if isinstance(args, int):
        return args
    model_file, n, seed, out = args
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    state = model.initSystem()
    coords = model.getCoordinateSet()
    right = [osim.Thelen2003Muscle.safeDownCast(m) for m in right_leg_muscles(model)]
    rng = np.random.default_rng(seed)
    rows, failed = [], 0
    for k in range(n):
        for i in range(coords.getSize()):
            co = coords.get(i)
            inside = co.getName() in LEG
            lo, hi = co.getRangeMin(), co.getRangeMax()
            co.setValue(state, float(rng.uniform(lo, hi)) if inside else 0.0, False)
            co.setSpeedValue(state, float(rng.uniform(-3, 3)) if inside else 0.0)
        model.realizePosition(state)
        drawn = []
        for mu in right:
            a = float(rng.uniform(-0.05, 1.0))
            u = float(rng.uniform(0.0, 1.0))
            lmin, lopt = mu.getMinimumFiberLength(), mu.getOptimalFiberLength()
            h = lopt * np.sin(mu.getPennationAngleAtOptimalFiberLength())
            along = mu.getLength(state) - mu.getTendonSlackLength() * (1 + rng.uniform(-0.005, 0.04))
            r = rng.uniform()
            if r < 0.05:  # at or below the minimum fiber length
                lce = lmin * (1 - 0.1 * rng.uniform())
            elif r < 0.2 or along <= 0:  # anywhere, the tendon often slack
                lce = float(rng.uniform(0.4, 1.6)) * lopt
            else:  # the tendon taut, up to 4 % strain
                lce = float(np.hypot(h, along))
            lce = max(lce, 1e-4)
            mu.setActivation(state, a)
            mu.setFiberLength(state, lce)
            drawn.append((a, u, lce))
        model.realizeVelocity(state)
        controls = osim.Vector(model.getNumControls(), 0.0)
        for mu, (_, u, _) in zip(right, drawn):
            mu.setControls(osim.Vector(1, u), controls)
        model.setControls(state, controls)
        model.realizeDynamics(state)
        got = [(mu.getLength(state), mu.getLengtheningSpeed(state), mu.getActivationRate(state),
                mu.getFiberVelocity(state), mu.getTendonForce(state)) for mu in right]
        try:
            model.equilibrateMuscles(state)
            model.realizeVelocity(state)
            eq = [mu.getFiberLength(state) for mu in right]
        except Exception as e:  # MuscleCannotEquilibrate
            failed += 1
            print(f"sample {k}: OpenSim could not equilibrate: {str(e).splitlines()[0]}",
                  file=sys.stderr)
            eq = [None] * len(right)
        for mu, (a, u, lce), (l, v, adot, ldot, ft), e in zip(right, drawn, got, eq):
            rows.append({"sample": k, "muscle": mu.getName(), "length": l, "speed": v,
                         "activation": a, "excitation": u, "fiber_length": lce,
                         "activation_rate": adot, "fiber_velocity": ldot, "tendon_force": ft,
                         "equilibrium_fiber_length": e})
    write_csv(out, rows)
    print(f"{n} samples written to {out} ({failed} without an OpenSim equilibrium)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
