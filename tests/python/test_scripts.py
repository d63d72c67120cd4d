"""The user-facing commands (console entry points) run end to end: the open-loop clutch press,
the fmpy benchmark, the trial-inputs fix."""
import csv
import subprocess

import numpy as np
import pytest

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import trial_inputs
from myofmu_tools.tables import read_csv_table
from conftest import command, reference


def test_main_job_writes_csv_and_plot(fmu_path, tmp_path):
    r = subprocess.run([command("myofmu-clutch-pedal"), "--fmu", str(fmu_path),
                        "--out", str(tmp_path), "--dt", "0.005"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    csv_path, png = tmp_path / "clutch_pedal.csv", tmp_path / "clutch_pedal.png"
    assert f"wrote {csv_path}" in r.stdout and f"wrote {png}" in r.stdout
    with open(csv_path) as f:
        header = next(csv.reader(f))
    assert header[0] == "time"
    assert {f"tau.{c}" for c in cm.LEG} <= set(header)
    assert any(h.startswith("muscle.") and h.endswith(".length") for h in header)
    table = read_csv_table(csv_path)
    assert len(table["time"]) == 201 and table["time"][-1] == pytest.approx(1.0)
    assert all(np.all(np.isfinite(v)) for v in table.values())
    inputs = read_csv_table(tmp_path / "clutch_pedal_inputs.csv")
    # The seat and the pedal in (motion_input = 1), not joint angles.
    assert {"q.pelvis_tilt", "contact.position.x", "contact.pitch_acceleration", "foot.force.x"} <= set(inputs)
    assert not any(k.startswith("q.knee") for k in inputs)
    # A thigh on the cushion: the seat pushes from the first step, the muscles can produce the
    # motion from the start (reserves below reserve_tolerance = 1 N m), the hip flexors rest.
    assert np.all(table["seat.normal_force"] > 100.0)
    reserves = np.column_stack([table[k] for k in table if k.startswith("reserve.")])
    assert np.max(np.abs(reserves)) < 1.0
    assert np.max(table["muscle.iliacus_r.force"]) < 20.0
    assert np.max(table["contact.position_error"]) <= 1e-9
    assert "the muscles can produce the motion" in r.stdout
    assert png.stat().st_size > 20_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_benchmark_runs(fmu_path):
    r = subprocess.run([command("myofmu-bench-fmpy"), "--fmu", str(fmu_path),
                        "--repeat", "1", "--no-opensim"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "doStep  median" in r.stdout and "total   median" in r.stdout


def test_fix_trial_inputs(tmp_path):
    src = reference("trial", "subject01_walk1_inputs.csv")
    out = tmp_path / "inputs.csv"
    r = subprocess.run([command("myofmu-fix-trial-inputs"), str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    with open(src) as a, open(out) as b:
        assert a.readline() == b.readline()          # same columns, same order
    fixed = trial_inputs(out, rebuild_empty_foot_load=False)
    rebuilt = trial_inputs(src)
    for k in rebuilt:
        assert np.allclose(fixed[k], rebuilt[k], rtol=0, atol=1e-12), k
    assert np.max(np.abs(fixed["foot.force.y"])) > 500      # the stance phase is loaded
