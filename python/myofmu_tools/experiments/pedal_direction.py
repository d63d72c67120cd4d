"""The direction of the foot force on the clutch pedal by two criteria, over the pedal travel.

    .venv/bin/myofmu-pedal-direction [--fmu FMU] [--out DIR] [--positions 16]

The pedal-force study (paper 004) predicts the direction a driver pushes a pedal with, for a
given normal force, two ways: minimal joint torques (its Chapter 3: ``foot_load = 2``) and
minimal muscular activity, sum (F/F0)^2 (its Chapter 4, eq. 10: ``foot_load = 1`` with
``criterion = 2``). It reports that the joint-torque criterion explains the direction in the
sagittal (XZ) plane but not the lateral deviation. This study holds the leg still at
``positions`` points along the clutch's travel (``clutch_motion.ClutchSetup``, the foot rolling
on the pad, motion_input = 1), at three normal forces, and records both directions: the angle
from the pad normal in the pelvis' sagittal plane and the lateral deviation (degrees), with the
sum of squared joint torques and the sum of squared relative muscle forces each leaves.

No seat here (``seat.max_force`` 0): the joint torques are then the inverse dynamics' own, and
each criterion's own objective can be checked against the other's choice (the test does).
Writes ``pedal_direction.csv`` and ``pedal_direction.png``.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.paths import DEFAULT_FMU, ROOT

FORCES = (50.0, 150.0, 400.0)
# F0 of the generic model's muscles (the model the default FMU embeds), for sum (F/F0)^2.
MAX_ISOMETRIC = {m["name"]: m["params"]["max_isometric_force"]
                 for m in json.loads((ROOT / "data" / "gait2392_r.json").read_text())["muscles"]}
CRITERIA = {"min_activity": (1, 2), "min_torque": (2, 2)}   # name: (foot_load, criterion)


def contact_inputs(setup: cm.ClutchSetup, s: float) -> dict:
    p, _, _ = setup.target(s, 0.0, 0.0)
    v = {f"contact.{k}.{a}": 0.0 for k in ("velocity", "acceleration") for a in "xyz"}
    v.update({"contact.position.x": float(p[0]), "contact.position.y": float(p[1]),
              "contact.position.z": setup.pedal_z, "contact.pitch": float(p[2]),
              "contact.pitch_rate": 0.0, "contact.pitch_acceleration": 0.0})
    v.update({f"pad.normal.{a}": float(setup.direction[j]) for j, a in enumerate("xyz")})
    return v


def run(fmu=DEFAULT_FMU, positions: int = 16, forces=FORCES) -> dict:
    """Both criteria at every (travel, force): a dict of arrays, one row per case."""
    setup = cm.ClutchSetup()
    travel = np.linspace(0.0, setup.travel, positions)
    rows = {k: [] for k in ("criterion", "travel", "force", "angle_deg", "lateral_deg",
                            "sum_tau2", "sum_rel_force2", "feasible", "fx", "fy", "fz")}
    pelvis = {f"q.{c}": v for c, v in setup.pelvis().items()}
    for name, (foot_load, criterion) in CRITERIA.items():
        first = dict(pelvis, **contact_inputs(setup, 0.0), **{"pad.normal_force": forces[0]})
        with LegFMU(fmu, integers={"motion_input": 1, "foot_load": foot_load,
                                   "criterion": criterion},
                    parameters=dict(cm.CONTACT_PARAMETERS), initial_inputs=first) as leg:
            muscles = [v.name[len("muscle."):-len(".force")] for v in leg.md.modelVariables
                       if v.name.startswith("muscle.") and v.name.endswith(".force")]
            f0 = np.array([MAX_ISOMETRIC[m] for m in muscles], float)
            k = 0
            for n in forces:
                for s in travel:
                    leg.set(dict(contact_inputs(setup, float(s)), **{"pad.normal_force": n}))
                    leg.step(0.01 * k, 0.01)
                    k += 1
                    tau = np.array(leg.get([f"tau.{c}" for c in cm.LEG]))
                    f = np.array(leg.get([f"muscle.{m}.force" for m in muscles]))
                    ff = leg.get([f"foot.applied_force.{a}" for a in "xyz"])
                    ang, lat = leg.get(["foot.applied_force_angle", "foot.applied_force_lateral"])
                    rows["criterion"].append(name)
                    rows["travel"].append(float(s))
                    rows["force"].append(n)
                    rows["angle_deg"].append(math.degrees(ang))
                    rows["lateral_deg"].append(math.degrees(lat))
                    rows["sum_tau2"].append(float(tau @ tau))
                    rows["sum_rel_force2"].append(float(np.sum((f / f0) ** 2)))
                    rows["feasible"].append(leg.get_bool(["feasible"])[0])
                    for a, v in zip(("fx", "fy", "fz"), ff):
                        rows[a].append(v)
    return {k: np.asarray(v) for k, v in rows.items()}


def compare(r: dict) -> dict:
    """Per force: mean and largest |difference| of the two criteria's angle and lateral (deg)."""
    out = {}
    a, t = r["criterion"] == "min_activity", r["criterion"] == "min_torque"
    for n in np.unique(r["force"]):
        ia, it = a & (r["force"] == n), t & (r["force"] == n)
        d_ang = np.abs(r["angle_deg"][ia] - r["angle_deg"][it])
        d_lat = np.abs(r["lateral_deg"][ia] - r["lateral_deg"][it])
        out[float(n)] = {"angle_mean": float(d_ang.mean()), "angle_max": float(d_ang.max()),
                         "lateral_mean": float(d_lat.mean()), "lateral_max": float(d_lat.max())}
    return out


def plot(r: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharex=True)
    styles = {"min_activity": "-", "min_torque": "--"}
    labels = {"min_activity": "min Σ(F/F0)² (foot_load 1, criterion 2)",
              "min_torque": "min Σ τ² (foot_load 2)"}
    colors = dict(zip(np.unique(r["force"]), ("tab:blue", "tab:orange", "tab:green")))
    for name in CRITERIA:
        for n, color in colors.items():
            i = (r["criterion"] == name) & (r["force"] == n)
            kw = dict(ls=styles[name], color=color, label=f"{labels[name]}, {n:.0f} N")
            axes[0].plot(1e3 * r["travel"][i], r["angle_deg"][i], **kw)
            axes[1].plot(1e3 * r["travel"][i], r["lateral_deg"][i], **kw)
    axes[0].set_ylabel("angle from the pad normal, sagittal (deg)")
    axes[1].set_ylabel("lateral deviation (deg)")
    for ax in axes:
        ax.set_xlabel("pedal travel (mm)")
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7, loc="best")
    fig.suptitle("Clutch pedal: direction of the foot force by two criteria (gait2392, seated, no seat force)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--out", default=str(ROOT / "out"))
    ap.add_argument("--positions", type=int, default=16)
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    r = run(a.fmu, a.positions)
    from myofmu_tools.tables import write_csv
    write_csv(out / "pedal_direction.csv", {k: v for k, v in r.items()})
    plot(r, out / "pedal_direction.png")
    for n, c in compare(r).items():
        print(f"{n:5.0f} N: angle differs by {c['angle_mean']:.2f} deg on average "
              f"({c['angle_max']:.2f} max), lateral by {c['lateral_mean']:.2f} deg "
              f"({c['lateral_max']:.2f} max)")
    for name in CRITERIA:
        i = r["criterion"] == name
        print(f"{name:13s}: angle {r['angle_deg'][i].min():7.2f} .. {r['angle_deg'][i].max():7.2f} "
              f"deg, lateral {r['lateral_deg'][i].min():6.2f} .. {r['lateral_deg'][i].max():6.2f} deg")
    print(f"wrote {out / 'pedal_direction.csv'} and {out / 'pedal_direction.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
