"""OpenSim 4.6's compliant-tendon Millard2012EquilibriumMuscle equilibria at random postures and
speeds, for the compliant-tendon tests (tests/model/model_millard.rs).

Every Millard2012EquilibriumMuscle of MODEL.osim whose tendon is compliant
(``ignore_tendon_compliance`` false) is sampled; the rigid ones are left out. For each sample:
every coordinate of the model that is free and not coupled drawn inside its range (10 % margin)
with a speed in [-MAX_SPEED, MAX_SPEED] (rad/s or m/s), ``realizeVelocity``; then for each
activation of 0 (clamped by OpenSim to ``minimum_activation``), 0.5 and 1: ``setActivation``
and ``computeInitialFiberEquilibrium`` (what ``equilibrateMuscles`` calls) on every muscle,
``realizeDynamics`` and each muscle's ``getTendonForce`` and ``getFiberVelocity``, with its
``getLength``, ``getLengtheningSpeed`` and ``getFiberLength``; then
``computeFiberEquilibrium(state, True)`` (meant to share the path's speed between fiber and
tendon) and its fiber length, ``fiber_length_solve_for_velocity``: in OpenSim 4.6 the same, the
flag reaching ``estimateMuscleFiberState`` as ``staticSolution``. A muscle OpenSim cannot
equilibrate (``MuscleCannotEquilibrate``) is written with ``failed`` 1 and NaN results.

    PYTHONPATH=python python -m myofmu_tools.opensim.millard_compliant MODEL.osim N SEED MAX_SPEED [SLACK_SCALE] OUT.csv

With SLACK_SCALE, every sampled muscle's ``tendon_slack_length`` is first multiplied by it
(above 1: slack tendons and fibers at their minimum length, the equilibrium's edge cases).

Columns: sample, muscle, activation, length (m), speed (m/s), fiber_length (m), force (N),
fiber_velocity (m/s), fiber_length_solve_for_velocity (m), failed (0 or 1).
"""
from __future__ import annotations

import math
import sys

import numpy as np

from myofmu_tools.opensim.body_poses import free_coordinates, random_state
from myofmu_tools.tables import write_csv


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (5, 6):
        print(__doc__, file=sys.stderr)
        return 2
    model_file, n, seed, max_speed, out = argv[0], int(argv[1]), int(argv[2]), float(argv[3]), argv[-1]
    slack_scale = float(argv[4]) if len(argv) == 6 else 1.0
    import opensim as osim

    osim.Logger.setLevelString("off")
    model = osim.Model(model_file)
    muscles = []
    for k in range(model.getMuscles().getSize()):
        m = osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(k))
        if m is not None and not m.get_ignore_tendon_compliance():
            m.setTendonSlackLength(slack_scale * m.getTendonSlackLength())
            muscles.append(m)
    state = model.initSystem()
    free = free_coordinates(osim, model)
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(n):
        random_state(model, state, free, rng, max_speed)
        for a in (0.0, 0.5, 1.0):
            failed = set()
            for m in muscles:
                m.setActivation(state, a)
                try:
                    m.computeInitialFiberEquilibrium(state)
                except Exception:  # MuscleCannotEquilibrate
                    failed.add(m.getName())
            model.realizeDynamics(state)
            got = {}
            for m in muscles:
                bad = m.getName() in failed
                got[m.getName()] = {
                    "sample": s, "muscle": m.getName(), "activation": a,
                    "length": m.getLength(state), "speed": m.getLengtheningSpeed(state),
                    "fiber_length": math.nan if bad else m.getFiberLength(state),
                    "force": math.nan if bad else m.getTendonForce(state),
                    "fiber_velocity": math.nan if bad else m.getFiberVelocity(state),
                    "failed": int(bad)}
            for m in muscles:
                try:
                    m.computeFiberEquilibrium(state, True)
                    lce = m.getFiberLength(state)
                except Exception:
                    lce = math.nan
                got[m.getName()]["fiber_length_solve_for_velocity"] = lce
            rows.extend(got.values())
    write_csv(out, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
