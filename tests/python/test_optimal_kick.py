"""The time-optimal kick (issue 33, points 4 and 5, at a size that runs in tens of seconds):
`myofmu optimize kick` on 10 nodes against the greedy kick of paper 000 (the FMU's maximal
acceleration along a fixed ratio, `myofmu_tools.experiments.kick`) from the same start to the
same target, the ankle 0.6 m above its start; one solve with the activation switch blended
at b = 50 (the command's first stage; the second, b = 500, triples the iterations on so
coarse a grid). Three kicks back to back with Giat's fatigue on a clock 20 times the
published one (`--repeat 3 --fatigue-clock 20`; the first is the fresh kick above), against
three greedy kicks on the same clock. The optimal trajectory's end is checked with the
Python side's own kinematics (`clutch_motion.forward_kinematics`), not with the command's
word. The grids' refinement and the re-simulation are the example's (docs/optimal_control.md).
"""
import math
import subprocess

import numpy as np
import pytest

from myofmu_tools.experiments import kick as kk
from myofmu_tools.paths import ROOT
from myofmu_tools.plots import optimal_kick as ok

HEIGHT = 0.6
KICKS, CLOCK = 3, 20.0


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
                        "--nodes", "10", "--smoothing", "50", "--repeat", str(KICKS),
                        "--fatigue-clock", str(CLOCK), "-o", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("t_f = ")][0]
    return (line, _storage(out / "kick_states.sto"), _storage(out / "kick_controls.sto"),
            ok.read_series(out / "kick_repeat.csv"))


def _greedy_time_to(height):
    t = kk.time_to_height(kk.KickRunner().kick(1), height)
    assert t is not None, f"the greedy kick tops below {height} m"
    return t


def test_optimal_kick_beats_the_greedy_one(optimal):
    line, states, controls, _ = optimal
    tf = float(line.split("t_f = ")[1].split()[0])
    assert "SolveSucceeded" in line or "SolvedToAcceptableLevel" in line, line
    greedy = _greedy_time_to(HEIGHT)
    assert tf <= greedy, (tf, greedy)
    # Faster, but not absurdly: the same leg and muscles (paper 002 found its optimum a few
    # per cent to tens of per cent faster than the measured and earlier computed kicks).
    assert tf > 0.7 * greedy, (tf, greedy)
    assert abs(states["time"][-1] - tf) < 1e-3


def test_the_files_end_at_the_target_and_start_at_rest(optimal):
    _, states, controls, _ = optimal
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


def test_repeated_kicks_tire_and_stay_ahead_of_the_greedy_ones(optimal):
    line, _, _, series = optimal
    assert [r["kick"] for r in series] == list(range(1, KICKS + 1))
    assert all(r["status"] in ("SolveSucceeded", "SolvedToAcceptableLevel") for r in series)
    # Kick 1 is the fresh kick the files hold.
    assert abs(series[0]["t_f"] - float(line.split("t_f = ")[1].split()[0])) < 1e-4
    assert series[0]["scale_iliacus_r"] == 1.0
    tf = [r["t_f"] for r in series]
    iliacus = [r["scale_iliacus_r"] for r in series]
    assert all(b > a for a, b in zip(tf, tf[1:])), tf
    assert all(b < a for a, b in zip(iliacus, iliacus[1:])), iliacus
    assert all(abs(r["ankle_height"] - HEIGHT) < 1e-6 for r in series)
    # The greedy kicks on the same clock: each optimal kick is at least as fast to the target
    # as the greedy kick of the same number, and the greedy leg, which tires more per kick
    # (all out along its ratio, and longer), is the first to fall short of it.
    greedy = ok.greedy_series(KICKS, CLOCK, HEIGHT)
    assert greedy[0]["to_height"] is not None
    for r, g in zip(series, greedy):
        if g["to_height"] is not None:
            assert r["t_f"] <= g["to_height"], (r, g)
    assert greedy[-1]["to_height"] is None or greedy[-1]["iliacus"] < iliacus[-1], greedy
