"""``myofmu run``'s files read back by OpenSim's own Storage class, and its low-pass filter
against OpenSim's InverseDynamicsTool run now on the same files."""
import numpy as np
import pytest

from myofmu_tools.opensim.run import SUBJECT_OSIM, myofmu_run, opensim_inverse_dynamics, trial_args
from myofmu_tools.tables import read_sto

from conftest import reference

FILES = ["inverse_dynamics", "StaticOptimization_force", "StaticOptimization_activation",
         "JointReaction_ReactionLoads", "myofmu"]
LEG = ["hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r",
       "subtalar_angle_r", "mtp_angle_r"]


@pytest.fixture(scope="module")
def osim():
    return pytest.importorskip("opensim", reason="opensim==4.6 (requirements-opensim.txt) is not installed")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    reference("trial", "foot_floor_loads.xml")
    out = tmp_path_factory.mktemp("run")
    myofmu_run(trial_args(out, extra=["--reserve_torque", "0.01"]))
    return out


def test_every_file_opens_in_opensim(osim, run_dir):
    for f in FILES:
        path = run_dir / f"subject01_walk1_{f}.sto"
        mine = read_sto(path)
        st = osim.Storage(str(path))
        cl = st.getColumnLabels()
        labels = [cl.get(i) for i in range(cl.getSize())]
        assert labels == list(mine), f
        assert st.getSize() == len(mine["time"]) == 1500, f
        assert not st.isInDegrees()
        # Every column as OpenSim reads it, equal to the numbers written.
        for j, name in enumerate(labels[1:]):
            col = osim.ArrayDouble()
            st.getDataColumn(name, col)
            got = np.array([col.get(i) for i in range(col.getSize())])
            assert np.array_equal(got, mine[name]), (f, name)
        t = osim.ArrayDouble()
        st.getTimeColumn(t)
        assert t.get(0) == 0.5 and abs(t.get(1499) - 1.999) < 1e-12


@pytest.mark.parametrize("cutoff,time_range", [(6.0, (0.6, 1.9)), (15.0, (0.5, 1.999))])
def test_lowpass_coordinates_give_opensims_inverse_dynamics(osim, tmp_path, cutoff, time_range):
    reference("trial", "foot_floor_loads.xml")
    ref, t_osim = opensim_inverse_dynamics(tmp_path, lowpass=cutoff, time_range=time_range)
    res = myofmu_run(trial_args(tmp_path, name="mine", extra=[
        "--lowpass", cutoff, "--from", time_range[0], "--to", time_range[1]]))
    mine, theirs = read_sto(tmp_path / "mine_inverse_dynamics.sto"), read_sto(ref)
    assert np.allclose(mine["time"], theirs["time"], atol=1e-8, rtol=0), \
        (len(mine["time"]), len(theirs["time"]))
    unfiltered = read_sto(reference("results", "subject01_walk1_inverse_dynamics.sto"))
    for c in LEG:
        k = f"{c}_moment"
        rms = float(np.sqrt(np.mean((mine[k] - theirs[k]) ** 2)))
        print(f"{k:24} RMS {rms:.2e} N m (peak {np.abs(theirs[k]).max():.1f})")
        assert rms < 1e-3, k
    # The filter changes the result: not the unfiltered moments passed off as filtered.
    rows = np.searchsorted(unfiltered["time"], mine["time"] - 1e-9)
    knee = mine["knee_angle_r_moment"] - unfiltered["knee_angle_r_moment"][rows]
    assert np.sqrt(np.mean(knee ** 2)) > 0.1
    print(f"OpenSim InverseDynamicsTool {t_osim:.2f} s; myofmu run: {res.stderr.strip()}")


def _quirk(lines, name):
    """The trial's kinematics with one of the quirks OpenSim users meet, as text."""
    lines = list(lines)
    labels = 6  # the index of the column-label line
    if name == "counts":  # a running trial of OpenSim's examples says datarows 901 over 601
        lines[2], lines[3] = "datarows 2250", "nColumns=25"
    elif name == "spaces":
        lines[labels:] = [l.replace("\t", "   ") for l in lines[labels:]]
    elif name == "blank_lines":
        lines.insert(labels + 300, "")
        lines += ["", ""]
    elif name == "crlf":
        return "\r\n".join(lines) + "\r\n"
    elif name == "time_repeats":  # refused by TimeSeriesTable; Storage drops the row silently
        lines[labels + 101] = lines[labels + 100]
    elif name == "short_row":  # refused by TimeSeriesTable
        lines[labels + 50] = "\t".join(lines[labels + 50].split("\t")[:-1])
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("quirk,accepted", [
    ("counts", True), ("spaces", True), ("blank_lines", True), ("crlf", True),
    ("time_repeats", False), ("short_row", False)])
def test_file_quirks_are_taken_as_opensim_takes_them(osim, tmp_path, quirk, accepted):
    kin = reference("trial", "subject01_walk1_Kinematics.sto")
    text = _quirk(kin.read_text().splitlines(), quirk)
    path = tmp_path / f"{quirk}.sto"
    path.write_bytes(text.encode())
    if accepted:
        # One of OpenSim's two readers takes every row: TimeSeriesTable wants tabs and stops
        # at a blank line; Storage, the ID and SO tools' reader, takes those but reads a
        # wrong nColumns as the row length (1440 rows of 25 numbers here).
        def rows(read):
            try:
                return read(str(path))
            except Exception:
                return 0
        got = (rows(lambda p: osim.TimeSeriesTable(p).getNumRows()),
               rows(lambda p: osim.Storage(p).getSize()))
        assert max(got) == 1500, (quirk, got)
    else:
        with pytest.raises(Exception):
            osim.TimeSeriesTable(str(path))
    r = myofmu_run([SUBJECT_OSIM, path, "-o", tmp_path / "out", "--name", "q", "--no-progress"],
                   check=False)
    if accepted:
        assert r.returncode == 0, r.stderr
        assert ("myofmu run: warning:" in r.stderr) == (quirk == "counts"), r.stderr
        if quirk == "counts":
            assert f"{quirk}.sto" in r.stderr and "1500" in r.stderr
    else:
        assert r.returncode == 2, r.stderr
        assert f"{quirk}.sto" in r.stderr and "line " in r.stderr, r.stderr
