"""OpenSim 4.6's rigid-tendon Millard2012EquilibriumMuscle forces at random postures and
speeds, for the rigid-tendon bound tests (tests/model/model_millard.rs).

Every Millard2012EquilibriumMuscle of MODEL.osim is given a rigid tendon
(``ignore_tendon_compliance`` true) before ``initSystem``. For each sample: every coordinate
of the model that is free and not coupled drawn inside its range (10 % margin) with a speed in
[-MAX_SPEED, MAX_SPEED] (rad/s or m/s), ``realizeVelocity``; then for each activation of 0
(clamped by OpenSim to ``minimum_activation``), 0.5 and 1: ``setActivation`` on every
muscle, ``realizeDynamics`` and each muscle's ``getTendonForce``, with its ``getLength``,
``getLengtheningSpeed`` and ``getFiberLength``.

    PYTHONPATH=python python -m myofmu_tools.opensim.millard_rigid MODEL.osim N SEED MAX_SPEED OUT.csv

Columns: sample, muscle, activation, length (m), speed (m/s), fiber_length (m), force (N).
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.opensim.body_poses import free_coordinates, random_state
from myofmu_tools.tables import write_csv


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    model_file, n, seed, max_speed, out = argv[0], int(argv[1]), int(argv[2]), float(argv[3]), argv[4]
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    muscles = []
    for k in range(model.getMuscles().getSize()):
        m = osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(k))
        if m is not None:
            m.set_ignore_tendon_compliance(True)
            muscles.append(m)
    state = model.initSystem()
    free = free_coordinates(osim, model)
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(n):
        random_state(model, state, free, rng, max_speed)
        for a in (0.0, 0.5, 1.0):
            for m in muscles:
                m.setActivation(state, a)
            model.realizeDynamics(state)
            for m in muscles:
                rows.append({"sample": s, "muscle": m.getName(), "activation": a,
                             "length": m.getLength(state), "speed": m.getLengtheningSpeed(state),
                             "fiber_length": m.getFiberLength(state),
                             "force": m.getTendonForce(state)})
    write_csv(out, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
