"""Sweeps on Dask (issue 14, point 3): a small grid of subjects (``myofmu scale`` by stature
and mass, run through the FMU's ``model`` parameter) and pedal distances on a LocalCluster of
2 worker processes gives, row for row, exactly what a direct serial run of each case gives;
and a worker killed mid-sweep (its nanny restarts it, Dask runs its tasks again) loses no row.
"""
import os
import signal
import time

import pandas as pd
import pytest

pytest.importorskip("distributed")

from myofmu_tools.experiments import sweep as sw  # noqa: E402


@pytest.fixture(scope="module")
def serial(fmu_path, tmp_path_factory):
    cases = sw.grid([1.6, 1.8], [60.0, 80.0], [0.62, 0.70], [2], [0]) + [
        sw.Case(stature=1.7, mass=70.0, pedal_x=0.66, criterion=5, fatigue_model=1, presses=2)]
    d = tmp_path_factory.mktemp("subjects")
    rows = []
    for i, c in enumerate(cases):
        p = d / f"s{i}.json"
        p.write_text(sw.subject_model(c.stature, c.mass))
        rows.append(sw.run_case(fmu_path, c, str(p)))
    return cases, rows


def same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(a[k] == b[k] for k in a)


def test_a_sweep_on_two_workers_is_the_serial_runs(serial, fmu_path, tmp_path):
    cases, expected = serial
    out = tmp_path / "sweep.parquet"
    lines = []
    rows = sw.run_sweep(cases, fmu=fmu_path, workers=2, out=out, progress=lines.append)
    assert len(lines) == len(cases)          # progress while it runs
    for c, r, e in zip(cases, rows, expected):
        assert same(r, e), (c, r, e)
    back = pd.read_parquet(out).to_dict("records")
    assert len(back) == len(cases)
    for r, e in zip(back, expected):
        assert same({k: (v.item() if hasattr(v, "item") else v) for k, v in r.items()}, e)
    # The subjects differ: their data, and what the pedal asks of them.
    assert len({r["model_hash"] for r in rows}) == 3
    assert len({r["peak_demand"] for r in rows}) == len(rows)


def test_a_worker_killed_mid_sweep_loses_no_row(serial, fmu_path, tmp_path):
    cases, expected = serial
    cases, expected = cases * 2, expected * 2
    killed = {}

    def kill_one(client, futures):
        while not any(f.done() for f in futures):
            time.sleep(0.02)
        pids = client.run(os.getpid)
        addr, pid = sorted(pids.items())[0]
        killed["done_before"] = sum(f.done() for f in futures)
        killed["on_it"] = len(client.processing().get(addr, ()))
        os.kill(pid, signal.SIGKILL)
        killed["pid"] = pid

    out = tmp_path / "sweep.parquet"
    rows = sw.run_sweep(cases, fmu=fmu_path, workers=2, out=out, progress=None,
                        on_submitted=kill_one)
    # Killed with runs to go, some of them on that worker.
    assert killed and killed["done_before"] < len(cases) and killed["on_it"] > 0, killed
    assert len(rows) == len(cases) and all(r is not None for r in rows)
    for r, e in zip(rows, expected):
        assert same(r, e)
    assert len(pd.read_parquet(out)) == len(cases)
