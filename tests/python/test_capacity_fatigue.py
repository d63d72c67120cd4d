"""Capacity and fatigue through fmpy: the figure script runs, the Table 1 pattern of Komura et
al. (1999) holds on the FMU's outputs, and holding maximal hip flexion tires the hip."""
import csv
import subprocess

import numpy as np

from myofmu_tools.fmu.runner import LegFMU
from conftest import command


def run(*args):
    r = subprocess.run([command("myofmu-capacity"), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_polygon_script_and_table1_pattern(fmu_path, tmp_path):
    out = run("polygon", "--fmu", fmu_path, "--out", tmp_path)
    assert (tmp_path / "capacity_polygon_fmu.png").stat().st_size > 20_000
    rows = list(csv.DictReader(open(tmp_path / "capacity_polygon_fmu.csv")))
    assert len(rows) == 4 * 3 * 72
    assert all(np.isfinite(float(r["max_torque"])) for r in rows)
    table = {}
    for line in out.splitlines():
        name, _, rest = line.partition(":")
        if "|" in rest:
            table[name.strip()] = [float(v) for v in rest.split("|")[0].split()]
    ext, flex = table["extension"], table["flexion"]
    assert ext[0] > flex[0]                        # neutral: extension exceeds flexion
    assert ext[1] > ext[0] and flex[1] < 0.8 * flex[0]   # hip 45, knee straight: hamstrings
    assert flex[2] > 1.2 * flex[1]                 # knee at 90: flexion recovers


def test_same_polygon_as_fresh_instances(fmu_path):
    # The lazily evaluated outputs after set (no step) equal a fresh instance per axis.
    with LegFMU(fmu_path, instance="a", integers={"tendon": 1}) as a:
        a.set({"task.hip_axis.x": 0.0, "task.hip_axis.y": 1.0, "task.hip_axis.z": 0.0})
        swept = a.get(["hip_axis.max_torque"])[0]
    with LegFMU(fmu_path, instance="b", integers={"tendon": 1},
                initial_inputs={"task.hip_axis.x": 0.0, "task.hip_axis.y": 1.0, "task.hip_axis.z": 0.0}) as b:
        fresh = b.get(["hip_axis.max_torque"])[0]
    assert swept == fresh


def test_fatigue_hold_script(fmu_path, tmp_path):
    out = run("fatigue", "--fmu", fmu_path, "--out", tmp_path, "--step", 0.5)
    assert "t = 60 s" in out
    rows = list(csv.DictReader(open(tmp_path / "fatigue_hold_fmu.csv")))
    tau = np.array([float(r["tau_max_hip_flexion"]) for r in rows])
    assert len(tau) == 121
    assert np.all(np.diff(tau) <= 1e-9) and tau[-1] < 0.5 * tau[0]
    assert (tmp_path / "fatigue_hold_fmu.png").stat().st_size > 20_000
