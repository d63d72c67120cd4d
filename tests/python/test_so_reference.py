"""Muscle forces and joint reactions through the FMU against OpenSim 4.6 on the subject01
walking trial (issue 4 acceptance): FMU built for data/subject01_r.json, criterion 5, p = 2,
rigid tendon, driven by an FMU2Slave loop at the 150 frames of OpenSim's StaticOptimization
inside the inputs' time range.

* per right-leg muscle: RMS force error <= max(2% of max_isometric_force, 5 N), RMS
  activation error <= 0.02;
* hip_r, knee_r, ankle_r reaction forces (on the child, in ground): RMS error <= 2% of the
  joint's peak resultant.

OpenSim's setup has no reserve actuators on the leg (only pelvis residuals), so weak reserves
(reserve_torque = 0.01 N m) stand in for that.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from myofmu_tools.fmu.runner import LegFMU, trial_inputs
from myofmu_tools.tables import read_sto
from conftest import reference

ROOT = Path(__file__).resolve().parents[2]
JOINTS = [("hip_r", "femur_r"), ("knee_r", "tibia_r"), ("ankle_r", "talus_r")]


@pytest.fixture(scope="module")
def so_run(subject_fmu):
    trial = trial_inputs(reference("trial", "subject01_walk1_inputs.csv"))
    forces = read_sto(reference("results", "subject01_StaticOptimization_force.sto"))
    acts = read_sto(reference("results", "subject01_StaticOptimization_activation.sto"))
    jr = read_sto(reference("results", "subject01_rleg_JointReaction_ReactionLoads.sto"))
    model = json.loads((ROOT / "data" / "subject01_r.json").read_text())
    muscles = {m["name"]: m["params"]["max_isometric_force"] for m in model["muscles"]}
    rows = [int(round((t - 0.5) * 1000)) for t in forces["time"]]
    keep = [(k, r) for k, r in enumerate(rows) if r < len(trial["time"])]
    table = {n: np.asarray(trial[n])[[r for _, r in keep]] for n in trial}
    outputs = [f"muscle.{m}.{q}" for m in muscles for q in ("force", "activation")]
    outputs += [f"reaction.{j}.force.{a}" for j, _ in JOINTS for a in "xyz"]
    first = {n: table[n][0] for n in table if n != "time"}
    with LegFMU(subject_fmu, instance="so", start_time=float(table["time"][0]),
                initial_inputs={**first, "reserve_torque": 0.01}) as leg:
        out = leg.run(table, outputs)
    idx = [k for k, _ in keep]
    ref = {n: np.asarray(forces[n])[idx] for n in muscles}
    ref_a = {n: np.asarray(acts[n])[idx] for n in muscles}
    ref_jr = {n: np.asarray(jr[n])[idx] for n in jr}
    return out, ref, ref_a, ref_jr, muscles


def test_muscle_forces_and_activations_match_opensim(so_run):
    out, ref, ref_a, _, muscles = so_run
    assert len(out["time"]) >= 150
    worst = []
    for m, f0 in muscles.items():
        ef = float(np.sqrt(np.mean((out[f"muscle.{m}.force"] - ref[m]) ** 2)))
        ea = float(np.sqrt(np.mean((out[f"muscle.{m}.activation"] - ref_a[m]) ** 2)))
        tol = max(0.02 * f0, 5.0)
        worst.append((ef / tol, m, ef, ea))
        assert ef <= tol and ea <= 0.02, f"{m}: force RMS {ef:.3f} N (tol {tol:.1f}), activation RMS {ea:.4f}"
    w = max(worst)
    print(f"worst muscle {w[1]}: force RMS {w[2]:.3f} N, activation RMS {w[3]:.5f}")


@pytest.mark.parametrize("joint,body", JOINTS)
def test_joint_reactions_match_opensim(so_run, joint, body):
    out, _, _, jr, _ = so_run
    mine = np.column_stack([out[f"reaction.{joint}.force.{a}"] for a in "xyz"])
    theirs = np.column_stack([jr[f"{joint}_on_{body}_in_ground_f{a}"] for a in "xyz"])
    rms = float(np.sqrt(np.mean(np.sum((mine - theirs) ** 2, axis=1))))
    peak = float(np.max(np.linalg.norm(theirs, axis=1)))
    print(f"{joint}: reaction force RMS error {rms:.2f} N = {100 * rms / peak:.3f}% of peak {peak:.0f} N")
    assert rms <= 0.02 * peak
