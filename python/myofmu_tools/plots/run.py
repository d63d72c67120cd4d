"""The figure of a ``myofmu run``: drawn from its .sto files alone, beside OpenSim's results on
the same trial when ../shared has them.

    .venv/bin/myofmu-plot-run RUN_DIR [--name subject01_walk1] [-o docs/img/run_subject01.png]

Panels: inverse dynamics (hip, knee, ankle flexion), static optimisation forces of the main
muscles, joint reaction forces (magnitude) and the knee's capacity (tau_max, tau_min) around
the moment it gives.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from myofmu_tools.paths import REFERENCE, ROOT
from myofmu_tools.plotting import pyplot, save
from myofmu_tools.tables import read_sto

MUSCLES = ["soleus_r", "med_gas_r", "vas_int_r", "rect_fem_r", "glut_med1_r", "semimem_r"]
JOINTS = [("hip_r", "femur_r"), ("knee_r", "tibia_r"), ("ankle_r", "talus_r")]


def _opensim(name: str):
    p = REFERENCE / "results" / name
    return read_sto(p) if p.is_file() else None


def plot(run_dir: Path, name: str, out: Path) -> Path:
    plt = pyplot()
    f = lambda k: read_sto(Path(run_dir) / f"{name}_{k}.sto")   # noqa: E731
    id_, force, jr, own = f("inverse_dynamics"), f("StaticOptimization_force"), \
        f("JointReaction_ReactionLoads"), f("myofmu")
    id_ref = _opensim("subject01_walk1_inverse_dynamics.sto")
    so_ref = _opensim("subject01_StaticOptimization_force.sto")
    jr_ref = _opensim("subject01_rleg_JointReaction_ReactionLoads.sto")
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    t = id_["time"]
    a = ax[0, 0]
    for c, col in zip(["hip_flexion_r", "knee_angle_r", "ankle_angle_r"], ["C0", "C1", "C2"]):
        a.plot(t, id_[f"{c}_moment"], col, lw=1.5, label=f"{c} (myofmu)")
        if id_ref is not None:
            a.plot(id_ref["time"][::25], id_ref[f"{c}_moment"][::25], col + "o", ms=3,
                   label="OpenSim InverseDynamicsTool" if c == "hip_flexion_r" else None)
    a.set(title="Inverse dynamics", xlabel="time (s)", ylabel="N m")
    a.legend(fontsize=7)
    a = ax[0, 1]
    for k, m in enumerate(MUSCLES):
        col = f"C{k}"
        a.plot(force["time"], force[m], col, lw=1.3, label=m)
        if so_ref is not None:
            a.plot(so_ref["time"][::3], so_ref[m][::3], col + "o", ms=3)
    a.set(title="Static optimisation (criterion 5), dots: OpenSim StaticOptimization",
          xlabel="time (s)", ylabel="muscle force (N)")
    a.legend(fontsize=7)
    a = ax[1, 0]
    for k, (j, b) in enumerate(JOINTS):
        col = f"C{k}"
        mag = lambda s: np.sqrt(sum(s[f"{j}_on_{b}_in_ground_f{x}"] ** 2 for x in "xyz"))  # noqa: E731
        a.plot(jr["time"], mag(jr), col, lw=1.3, label=f"{j} on {b}")
        if jr_ref is not None:
            a.plot(jr_ref["time"][::3], mag(jr_ref)[::3], col + "o", ms=3)
    a.set(title="Joint reaction force, magnitude; dots: OpenSim JointReaction",
          xlabel="time (s)", ylabel="N")
    a.legend(fontsize=7)
    a = ax[1, 1]
    a.fill_between(own["time"], own["tau_min.knee_angle_r"], own["tau_max.knee_angle_r"],
                   color="C1", alpha=0.25, label="what the muscles can give (tau_min … tau_max)")
    a.plot(t, id_["knee_angle_r_moment"], "C1", lw=1.5, label="the moment the motion needs")
    a.set(title="Knee: capacity around the demand (myofmu_*.sto)", xlabel="time (s)",
          ylabel="N m")
    a.legend(fontsize=7)
    return save(fig, out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--name", default="subject01_walk1")
    p.add_argument("-o", "--out", type=Path, default=ROOT / "docs" / "img" / "run_subject01.png")
    a = p.parse_args(argv)
    plot(a.run_dir, a.name, a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
