"""The time-optimal kick (issue 33, point 4, at a size that runs in tens of seconds): `myofmu
optimize kick` on 10 nodes against the greedy kick of paper 000 (the FMU's maximal
acceleration along a fixed ratio, `myofmu_tools.experiments.kick`) from the same start to the
same target, the ankle 0.6 m above its start; one solve with the activation switch blended
at b = 50 (the command's first stage; the second, b = 500, triples the iterations on so
coarse a grid). The optimal trajectory's end is checked with the
Python side's own kinematics (`clutch_motion.forward_kinematics`), not with the command's
word. The grids' refinement and the re-simulation are the example's (docs/optimal_control.md).
"""
import math
import subprocess

import numpy as np
import pytest

from myofmu_tools.experiments import kick as kk
from myofmu_tools.paths import ROOT

HEIGHT = 0.6


def _storage(path):
    lines = path.read_text().splitlines()
    end = lines.index("endheader")
    labels = lines[end + 1].split("\t")
    rows = np.array([[float(v) for v in ln.split()] for ln in lines[end + 2:] if ln.strip()])
    return {name: rows[:, i] for i, name in enumerate(labels)}


@pytest.fixture(scope="module")
def optimal(tmp_path_factory):
    out = tmp_path_factory.mktemp("kick")
    r = subprocess.run([str(ROOT / "target" / "release" / "myofmu"), "optimize", "kick",
                        "--nodes", "10", "--smoothing", "50", "-o", str(out)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout, _storage(out / "kick_states.sto"), _storage(out / "kick_controls.sto")


def _greedy_time_to(height):
    k = kk.KickRunner().kick(1)
    hs = [kk.ankle_heights(dict(zip(kk.LEG, th)))[0] for th in k.path]
    for i in range(1, len(hs)):
        if hs[i] >= height:
            return (i - 1 + (height - hs[i - 1]) / (hs[i] - hs[i - 1])) * kk.DT
    pytest.fail(f"the greedy kick tops at {max(hs):.3f} m, below {height} m")


def test_optimal_kick_beats_the_greedy_one(optimal):
    line, states, controls = optimal
    tf = float(line.split("t_f = ")[1].split()[0])
    assert "SolveSucceeded" in line or "SolvedToAcceptableLevel" in line, line
    greedy = _greedy_time_to(HEIGHT)
    assert tf <= greedy, (tf, greedy)
    # Faster, but not absurdly: the same leg and muscles (paper 002 found its optimum a few
    # per cent to tens of per cent faster than the measured and earlier computed kicks).
    assert tf > 0.7 * greedy, (tf, greedy)
    assert abs(states["time"][-1] - tf) < 1e-3


def test_the_files_end_at_the_target_and_start_at_rest(optimal):
    _, states, controls = optimal
    q_end = {c: states[f"q.{c}"][-1] for c in kk.LEG}
    assert abs(kk.ankle_heights(q_end)[0] - HEIGHT) < 1e-6, kk.ankle_heights(q_end)
    assert abs(states["q.hip_flexion_r"][0] - kk.START["hip_flexion_r"]) < 1e-12
    assert abs(states["q.knee_angle_r"][0] - kk.START["knee_angle_r"]) < 1e-12
    assert all(abs(states[f"qd.{c}"][0]) < 1e-12 for c in kk.LEG)
    for c in ("hip_adduction_r", "hip_rotation_r", "ankle_angle_r"):
        assert np.all(states[f"q.{c}"] == 0.0), c
    u = np.array([v for k, v in controls.items() if k.startswith("excitation.")])
    assert u.shape[0] == 43 and np.all(u >= 0.01 - 1e-9) and np.all(u <= 1.0 + 1e-9)
    # A kick: the hip flexors are driven hard early on.
    assert controls["excitation.iliacus_r"][1:4].max() > 0.9
    assert math.isfinite(states["q.hip_flexion_r"][-1])
