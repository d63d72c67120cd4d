"""write_csv, the one CSV writer of the Python side: exact doubles, columns or rows."""
import csv

import numpy as np
import pytest

from myofmu_tools.tables import read_csv_table, write_csv


def test_write_csv_round_trips_doubles_exactly(tmp_path):
    """The main job's files (inputs and outputs) read back bit for bit, so a replay of
    clutch_pedal_inputs.csv by another tool gives clutch_pedal.csv exactly."""
    rng = np.random.default_rng(7)
    table = {"time": np.arange(200) * 1e-3 + 0.1, "a": rng.normal(size=200) * 1e3,
             "b": rng.uniform(-1, 1, size=200) * 1e-7,
             "c": np.array([0.0, -0.0, 1e300, 5e-324, np.nextafter(1.0, 2.0)] * 40)}
    path = tmp_path / "t.csv"
    assert write_csv(path, table) == path
    back = np.genfromtxt(path, delimiter=",", names=True)
    for k, v in table.items():
        assert np.array_equal(back[k], v), k
    back = read_csv_table(path)
    assert list(back) == list(table)
    for k, v in table.items():
        assert np.array_equal(back[k], v), k


def test_write_csv_rows_of_mixed_cells(tmp_path):
    """Rows of dicts (experiments.capacity, opensim.bounds): ints, strings (quoted where CSV needs it),
    floats as repr writes them, None as an empty cell, a comment line first."""
    rows = [dict(posture=0, label="1: neutral, seated", x=0.1, y=np.float64(2.5), z=None),
            dict(posture=np.int64(3), label="4", x=1.0, y=-1e-9, z=7.0)]
    path = write_csv(tmp_path / "sub" / "r.csv", rows, comment="made by a test")
    text = path.read_text()
    assert text.splitlines() == ["# made by a test", "posture,label,x,y,z",
                                 '0,"1: neutral, seated",0.1,2.5,', "3,4,1.0,-1e-09,7.0"]
    assert "\r" not in text
    with open(path, newline="") as f:
        next(f)
        back = list(csv.DictReader(f))
    assert back[0]["label"] == "1: neutral, seated" and float(back[1]["y"]) == -1e-9


def test_write_csv_refuses_ragged_columns(tmp_path):
    with pytest.raises(ValueError):
        write_csv(tmp_path / "x.csv", {"a": [1.0, 2.0], "b": [1.0]})
