"""``myofmu run`` beside OpenSim's own tools on the same files: the functions the tests compare
with, and the command that times the two (``main``).

    myofmu_run([model, coordinates, "--loads", xml, "-o", out])     the command line
    opensim_inverse_dynamics(out, lowpass=6.0, time_range=(0.6, 1.9)) OpenSim's InverseDynamicsTool
    opensim_analyses(out)                                             its StaticOptimization + JointReaction
    opensim_tools(out, model_text, time_range)                        all three on another model text

    .venv/bin/myofmu-run-vs-opensim [--repeat 3]

The command: OpenSim (the ``opensim`` package, in process): InverseDynamicsTool over the 1500
rows, then StaticOptimization and JointReaction (AnalyzeTool, the shared setups: every 10th
row, both legs' 92 muscles). myofmu: the whole ``myofmu run`` command, as a user starts it (the
.osim imported on the fly, every row: inverse dynamics, static optimisation, reactions,
capacity, fatigue, five files written), the best of ``--repeat`` runs; and the rows/s its
summary line reports. Prints the figures and the ratios.

The OpenSim side needs the ``opensim`` package (requirements-opensim.txt) and ../shared's
trial; each tool runs in a scratch copy of the trial folder, as reference/tools/opensim_ref.py.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

from myofmu_tools.paths import REFERENCE, ROOT

TRIAL = REFERENCE / "trial"
SUBJECT_OSIM = REFERENCE / "models" / "subject01_simbody_adjusted.osim"
KINEMATICS = TRIAL / "subject01_walk1_Kinematics.sto"
LOADS = TRIAL / "foot_floor_loads.xml"
EXE = ROOT / "target" / "release" / "myofmu"


def myofmu_run(args, exe: Path | None = None, check: bool = True) -> subprocess.CompletedProcess:
    """``myofmu run ARGS`` (the release binary of this checkout)."""
    exe = Path(exe or EXE)
    if not exe.is_file():
        raise FileNotFoundError(f"{exe}: build it with `cargo build --release`")
    return subprocess.run([str(exe), "run", *map(str, args)], capture_output=True, text=True,
                          check=check)


def trial_args(out: Path, name: str = "subject01_walk1", extra=()) -> list:
    """The shared trial through ``myofmu run``: the scaled .osim, its kinematics and loads."""
    return [SUBJECT_OSIM, KINEMATICS, "--loads", LOADS, "--name", name, "-o", out, *extra]


def _scratch(model_text: str | None = None) -> Path:
    """A copy of the trial folder with the subject's model (or ``model_text`` under its name)."""
    d = Path(tempfile.mkdtemp(prefix="myofmu-osim-"))
    for f in TRIAL.iterdir():
        shutil.copy(f, d)
    if model_text is None:
        shutil.copy(SUBJECT_OSIM, d / SUBJECT_OSIM.name)
    else:
        (d / SUBJECT_OSIM.name).write_text(model_text)
    return d


def lock_coordinates(model_text: str, names) -> str:
    """The .osim text with each named Coordinate's ``<locked>`` set to true."""
    for name in names:
        i = model_text.index(f'<Coordinate name="{name}">')
        j = model_text.index("</Coordinate>", i)
        block = model_text[i:j]
        if "<locked>" in block:
            block = block.replace("<locked>false</locked>", "<locked>true</locked>")
        else:
            block += "<locked>true</locked>"
        model_text = model_text[:i] + block + model_text[j:]
    return model_text


def opensim_tools(out: Path, model_text: str, time_range) -> dict:
    """OpenSim's InverseDynamicsTool (every row), then StaticOptimization and JointReaction
    (the shared setups, every 10th row; the reactions of both legs) on the trial with the model ``model_text`` over
    ``time_range``: their result files, copied to ``out``, by the keys id, so_force,
    so_activation, jr."""
    import opensim as osim
    d = _scratch(model_text)
    # The reactions of both legs' joints (the shared setup has the right leg's).
    jr = d / "setup_JR_rleg.xml"
    text = jr.read_text()
    for old, new in (("<joint_names> hip_r knee_r ankle_r</joint_names>",
                      "<joint_names> hip_r knee_r ankle_r hip_l knee_l ankle_l</joint_names>"),
                     ("<apply_on_bodies> child child child</apply_on_bodies>",
                      "<apply_on_bodies> child</apply_on_bodies>"),
                     ("<express_in_frame> ground ground ground</express_in_frame>",
                      "<express_in_frame> ground</express_in_frame>")):
        assert old in text, old
        text = text.replace(old, new)
    jr.write_text(text)
    cwd = os.getcwd()
    try:
        os.chdir(d)
        _id_tool(time_range, -1.0, "inverse_dynamics.sto").run()
        for setup in ("setup_static_optimization.xml", "setup_JR_rleg.xml"):
            tool = osim.AnalyzeTool(setup)
            tool.setInitialTime(time_range[0])
            tool.setFinalTime(time_range[1])
            tool.run()
    finally:
        os.chdir(cwd)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    found = {"id": d / "ResultsID" / "inverse_dynamics.sto"}
    for key, sub, suffix in (("so_force", "ResultsStaticOptimization", "_force.sto"),
                             ("so_activation", "ResultsStaticOptimization", "_activation.sto"),
                             ("jr", "ResultsJR", "_ReactionLoads.sto")):
        found[key] = next((d / sub).glob(f"*{suffix}"))
    result = {}
    for key, f in found.items():
        result[key] = out / f"opensim_{key}.sto"
        shutil.copy(f, result[key])
    shutil.rmtree(d, ignore_errors=True)
    return result


def _id_tool(time_range, lowpass: float, name: str):
    """OpenSim's InverseDynamicsTool on the trial in the working directory (a scratch copy),
    muscles excluded as its setup: results to ResultsID/``name``."""
    import opensim as osim
    idt = osim.InverseDynamicsTool()
    idt.setModelFileName(SUBJECT_OSIM.name)
    idt.setCoordinatesFileName(KINEMATICS.name)
    idt.setExternalLoadsFileName(LOADS.name)
    idt.setStartTime(time_range[0])
    idt.setEndTime(time_range[1])
    idt.setLowpassCutoffFrequency(lowpass)
    idt.setResultsDir("ResultsID")
    idt.setOutputGenForceFileName(name)
    ex = osim.ArrayStr()
    ex.append("Muscles")
    idt.setExcludedForces(ex)
    return idt


def opensim_inverse_dynamics(out: Path, lowpass: float = -1.0, time_range=(0.5, 1.999),
                             name: str = "opensim_inverse_dynamics.sto") -> tuple[Path, float]:
    """OpenSim's InverseDynamicsTool on the trial (muscles excluded, as its setup): the
    result file in ``out`` and the seconds the tool ran."""
    d = _scratch()
    cwd = os.getcwd()
    try:
        os.chdir(d)
        idt = _id_tool(time_range, lowpass, name)
        t = time.perf_counter()
        idt.run()
        dt = time.perf_counter() - t
    finally:
        os.chdir(cwd)
    Path(out).mkdir(parents=True, exist_ok=True)
    dst = Path(out) / name
    shutil.copy(d / "ResultsID" / name, dst)
    shutil.rmtree(d, ignore_errors=True)
    return dst, dt


def opensim_analyses(out: Path) -> dict:
    """OpenSim's StaticOptimization then JointReaction on the trial (the shared setups, every
    10th row): seconds of each, result files copied to ``out``."""
    import opensim as osim
    d = _scratch()
    cwd = os.getcwd()
    times = {}
    try:
        os.chdir(d)
        for key, setup in (("so", "setup_static_optimization.xml"), ("jr", "setup_JR_rleg.xml")):
            tool = osim.AnalyzeTool(setup)
            t = time.perf_counter()
            tool.run()
            times[key] = time.perf_counter() - t
    finally:
        os.chdir(cwd)
    Path(out).mkdir(parents=True, exist_ok=True)
    for sub in ("ResultsStaticOptimization", "ResultsJR"):
        for f in (d / sub).glob("*.sto"):
            shutil.copy(f, Path(out) / f.name)
    shutil.rmtree(d, ignore_errors=True)
    return times


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="myofmu run against OpenSim's own tools on the shared subject01 trial, timed.")
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="myofmu-bench-") as d:
        d = Path(d)
        walls, per_row = [], []
        for k in range(a.repeat):
            t = time.perf_counter()
            r = myofmu_run(trial_args(d / f"m{k}", extra=["--reserve_torque", "0.01"]))
            walls.append(time.perf_counter() - t)
            m = re.search(r"\(([\d.]+) µs a row\)", r.stderr)
            per_row.append(float(m.group(1)) if m else float("nan"))
        _, t_id = opensim_inverse_dynamics(d / "osim")
        t_an = opensim_analyses(d / "osim")
    wall = min(walls)
    print("subject01 walking trial, 1500 rows at 1 kHz (OpenSim's analyses: every 10th row, 151)")
    print(f"  OpenSim InverseDynamicsTool           {t_id:8.2f} s   {1e3 * t_id / 1500:7.2f} ms/row")
    print(f"  OpenSim StaticOptimization            {t_an['so']:8.2f} s   {1e3 * t_an['so'] / 151:7.2f} ms/row")
    print(f"  OpenSim JointReaction                 {t_an['jr']:8.2f} s   {1e3 * t_an['jr'] / 151:7.2f} ms/row")
    total = t_id + t_an["so"] + t_an["jr"]
    print(f"  OpenSim, the three                    {total:8.2f} s")
    print(f"  myofmu run, whole command (best of {a.repeat}) {wall:8.2f} s   "
          f"{1e3 * wall / 1500:7.3f} ms/row, all 1500 rows")
    print(f"  myofmu run, stepping only (its summary) {min(per_row):6.0f} µs/row")
    print(f"  ratio, OpenSim's three tools / myofmu run's command: {total / wall:.0f}")
    print(f"  ratio per row, OpenSim SO / myofmu step: {1e6 * t_an['so'] / 151 / min(per_row):.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
