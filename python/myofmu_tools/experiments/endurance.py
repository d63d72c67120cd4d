"""Endurance times of sustained isometric holds against the literature (issue 30, point 2).

    .venv/bin/myofmu-endurance [--fmu target/fmu/myofmu.fmu] [--out target/figures]

Knee extension, ankle plantarflexion and hip flexion held at 10, 20, ..., 90 % of the fresh
maximal joint torque T0, with ``fatigue_model`` 2 (three-compartment) and 1 (Giat pH).

The protocol (a dynamometer test): the leg is held still at the posture of ``JOINTS``, with
``capacity_mode`` 0 (the other coordinates free, so the maximum is every muscle at the force
bound its moment arm points to) and ``exertion`` 1 with ``task.exertion.<coord>`` = ±f: each
muscle of the maximal-torque optimum is driven at f times its optimal activation, so every
agonist works at f of its own fresh maximum (the three-compartment target load TL = f), the
others at f times their minimum activation, which counts as rest. That is what a subject
holding f of MVC does in the model the literature fitted: one target load for the joint.
The endurance time is the first time the fatigued maximum (``tau_max`` or ``tau_min`` in
the task's sense) falls below the demand f·T0; the hold is stepped in ``coarse`` steps and
the last one is gone over again in ``fine`` steps from the FMU state before it (the drive
is constant, so the step only samples the output; the crossing is interpolated linearly).

References (``POWER_MODELS``, ``FREY_LAW_2012``): the power models ET = b0·f^b1 of Frey-Law
and Avin (2010), and an independent integration of the three-compartment model (Xia and
Frey-Law 2008) with the joint-specific F and R of Frey-Law, Looft and Heitsman (2012), the
ET that paper predicts: ``three_compartment_et``. The hip has no fit of its own in either
paper: it is compared with the pooled power model and the "general" F and R.

Writes OUT/endurance.csv (one row per joint, model and intensity) and OUT/endurance.png.
"""
from __future__ import annotations

import argparse
import math
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.paths import DEFAULT_FMU, ROOT
from myofmu_tools.tables import write_csv

# Frey-Law & Avin (2010), Ergonomics 53:109-129, Table 2 (power models fitted to 369
# endurance times of 194 studies): ET = b0 f^b1 (s; f fraction of MVC). Not read from the
# paper here: two independent transcriptions of Table 2 agree on every b0 and b1 (MyoSuite's
# fatigue validation, MyoHub/myosuite docs/source/fatigue_validation.rst, and a second public
# one quoting the table's caption); see docs/fatigue.md, "Endurance times against the
# literature".
POWER_MODELS = {"knee": (19.38, -1.88), "ankle": (34.71, -2.06), "pooled": (21.92, -1.98)}
# Frey-Law, Looft & Heitsman (2012), J Biomech 45:1803-1808, Table 1: F, R (1/s), fitted to
# the power models above at 10-90 %. The FMU's default group rates (interface/src/groups.rs)
# are these values.
FREY_LAW_2012 = {"knee": (0.01500, 0.00149), "ankle": (0.00589, 0.00058),
                 "general": (0.00970, 0.00091)}
# The spread of the empirical ET that Frey-Law et al. (2012, Discussion) give for the 2010
# meta-analysis: the 95 % prediction interval lies 29-47 % from the mean curve. The smaller
# end is the tolerance of the comparison with the power models (tests/python/test_endurance.py)
# and the band drawn around them.
PI_SPREAD = 0.29
GAIN = 10.0        # L_D = L_R (1/s), Xia & Frey-Law (2008)
INTENSITIES = tuple(round(0.1 * k, 1) for k in range(1, 10))
MODELS = (2, 1)
LIMIT = 7200.0     # s: a hold that has not ended by then has no endurance limit here


@dataclass(frozen=True)
class Joint:
    coord: str
    sense: int          # +1: tau_max (positive sense of the coordinate), -1: tau_min
    posture: dict       # coordinate -> degrees
    rates: str          # key of FREY_LAW_2012
    power: str          # key of POWER_MODELS
    agonist: str        # a main agonist, whose capacity is reported beside the joint's

    @property
    def output(self) -> str:
        return f"tau_{'max' if self.sense > 0 else 'min'}.{self.coord}"


# gait2392: knee_angle_r is negative in flexion, so extension is its positive sense (the
# vasti have positive moment arms); ankle_angle_r is positive in dorsiflexion, so
# plantarflexion is the negative sense (soleus' moment arm is negative).
JOINTS = {
    # seated on a dynamometer: hip flexed 90, knee flexed 75 degrees
    "knee": Joint("knee_angle_r", +1, {"hip_flexion_r": 90.0, "knee_angle_r": -75.0},
                  "knee", "knee", "vas_lat_r"),
    # ankle neutral, knee straight
    "ankle": Joint("ankle_angle_r", -1, {}, "ankle", "ankle", "soleus_r"),
    # hip at mid flexion (45 degrees), knee flexed 90 degrees
    "hip": Joint("hip_flexion_r", +1, {"hip_flexion_r": 45.0, "knee_angle_r": -90.0},
                 "general", "pooled", "iliacus_r"),
}


def power_model_et(joint: str, f) -> np.ndarray:
    b0, b1 = POWER_MODELS[JOINTS[joint].power]
    return b0 * np.asarray(f, float) ** b1


# --- the independent reference: the three-compartment ODE, integrated here ----------------
def three_compartment_et(F, R, tl, h: float = 0.1, t_max: float = LIMIT) -> np.ndarray:
    """Endurance times of sustained target loads ``tl`` (array) from rest: Xia & Frey-Law
    (2008) with gains L_D = L_R = GAIN, a sustained task (no rest, so no rest multiplier),
    ET the first time the residual capacity MA + MR = 1 - MF falls below TL (Frey-Law et al.
    2012). ``F``, ``R``: scalars or arrays like ``tl``. Classical RK4 on a grid of ``h``,
    all loads at once; the crossing is interpolated linearly. inf where there is none by
    ``t_max``."""
    tl = np.asarray(tl, float)
    F = np.broadcast_to(np.asarray(F, float), tl.shape)
    R = np.broadcast_to(np.asarray(R, float), tl.shape)

    def rates(ma, mf):
        mr = 1.0 - ma - mf
        c = np.where(ma < tl, GAIN * np.minimum(tl - ma, mr), GAIN * (tl - ma))
        return c - F * ma, F * ma - R * mf

    ma = np.zeros_like(tl)
    mf = np.zeros_like(tl)
    et = np.full(tl.shape, np.inf)
    t = 0.0
    gap = 1.0 - tl                    # capacity minus load
    while t < t_max and np.isinf(et).any():
        a1, f1 = rates(ma, mf)
        a2, f2 = rates(ma + 0.5 * h * a1, mf + 0.5 * h * f1)
        a3, f3 = rates(ma + 0.5 * h * a2, mf + 0.5 * h * f2)
        a4, f4 = rates(ma + h * a3, mf + h * f3)
        ma = ma + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        mf = mf + h / 6 * (f1 + 2 * f2 + 2 * f3 + f4)
        t += h
        new = 1.0 - mf - tl
        hit = np.isinf(et) & (new < 0)
        et[hit] = t - h + h * gap[hit] / (gap[hit] - new[hit])
        gap = new
    return et


def three_compartment_closed_form(F, R, tl) -> np.ndarray:
    """ET from the quasi-steady solution (MA held at TL L/(L+F) while MR lasts):
    -ln(1 - R (1 - TL) / (F_e TL)) / R, F_e = F L/(L + F); the ODE is later by the
    controller's start-up, about 1/L. A cross-check of ``three_compartment_et``."""
    tl = np.asarray(tl, float)
    fe = F * GAIN / (GAIN + F)
    x = R * (1 - tl) / (fe * tl)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(x < 1, -np.log1p(-x) / R, np.inf)


def reference_et(joints, f) -> dict:
    """{joint: the 3CC reference ET at the intensities ``f``}, all in one integration."""
    f = np.asarray(f, float)
    F, R = (np.concatenate([np.full(f.shape, FREY_LAW_2012[JOINTS[j].rates][k]) for j in joints])
            for k in (0, 1))
    et = three_compartment_et(F, R, np.tile(f, len(joints)))
    return {j: et[k * f.size:(k + 1) * f.size] for k, j in enumerate(joints)}


# --- the FMU ------------------------------------------------------------------------------
@dataclass
class Hold:
    joint: str
    model: int
    f: float
    t0: float                 # fresh maximal torque in the task's sense (N m)
    et: float                 # s: tau below f t0 (inf: not by the limit)
    et_agonist: float         # s: the agonist's capacity (muscle.<m>.fatigue) below f
    torque_end: float         # maximal torque at the end of the hold (N m)


class Extracted:
    """The FMU extracted once, for many instances (LegFMU uses a folder in place)."""

    def __init__(self, fmu):
        from fmpy import extract
        self.fmu = Path(fmu)
        self.dir = extract(str(fmu), tempfile.mkdtemp(prefix="endurance_")) \
            if not self.fmu.is_dir() else str(fmu)

    def close(self):
        if self.dir != str(self.fmu):
            shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _crossing(t_a, y_a, t_b, y_b, level):
    """Where the line through (t_a, y_a), (t_b, y_b) meets ``level`` (y_a >= level > y_b)."""
    return t_a + (t_b - t_a) * (y_a - level) / (y_a - y_b)


def hold(fmu, joint: str, f: float, model: int = 2, coarse: float = 20.0, fine: float = 0.5,
         limit: float = LIMIT, parameters: dict | None = None) -> Hold:
    """Hold ``joint`` at intensity ``f`` until the fatigued maximum falls below f T0 and the
    agonist's capacity below f (or ``limit``). A coarse step in which either crosses is
    gone over again in fine steps from the FMU state before it. ``parameters``: Real FMU
    parameters (e.g. a muscle's ``fatigue_rate``)."""
    j = JOINTS[joint]
    q = {f"q.{c}": math.radians(d) for c, d in j.posture.items()}
    effort = {f"task.exertion.{j.coord}": j.sense * f}
    names = [j.output, f"muscle.{j.agonist}.fatigue"]
    with LegFMU(fmu, instance=f"{joint}{model}", quiet=True,
                integers={"fatigue_model": model, "exertion": 1, "capacity_mode": 0},
                parameters=parameters, initial_inputs={**q, **effort}) as leg:

        def advance(t, h):
            leg.step(t, h)
            leg.set(effort)                     # evaluate at the new time
            tau, cap = leg.get(names)
            return np.array([j.sense * tau, cap])

        x = np.array([j.sense * leg.get(names)[0], 1.0])
        t0 = x[0]
        levels = np.array([f * t0, f])          # the hold ends below both
        et = [math.inf, math.inf]
        t = 0.0
        while t < limit and math.isinf(max(et)):
            state = leg.fmu.getFMUstate()
            y = advance(t, coarse)
            pending = [math.isinf(e) and y[k] < levels[k] for k, e in enumerate(et)]
            if any(pending):
                leg.fmu.setFMUstate(state)
                n = int(round(coarse / fine))
                for i in range(n):
                    ta = t + i * coarse / n
                    y = advance(ta, coarse / n)
                    for k in range(2):
                        if math.isinf(et[k]) and y[k] < levels[k] <= x[k]:
                            et[k] = _crossing(ta, x[k], ta + coarse / n, y[k], levels[k])
                    x = y
            leg.fmu.freeFMUstate(state)
            t, x = t + coarse, y
        return Hold(joint, model, f, float(t0), float(et[0]), float(et[1]), float(x[0]))


def study(fmu=DEFAULT_FMU, joints=tuple(JOINTS), intensities=INTENSITIES, models=MODELS,
          coarse: float = 20.0, fine: float = 0.5, say=print) -> list[dict]:
    """Every hold, with the references beside it: a list of rows."""
    rows = []
    with Extracted(fmu) as ex:
        refs = reference_et(joints, intensities)
        for joint in joints:
            ref = refs[joint]
            power = power_model_et(joint, intensities)
            for model in models:
                for k, f in enumerate(intensities):
                    t = time.perf_counter()
                    h = hold(ex.dir, joint, f, model, coarse, fine)
                    say(f"{joint:>5} model {model} {f:4.0%}: ET {h.et:8.1f} s "
                        f"(3CC reference {ref[k]:7.1f} s, power model {power[k]:7.1f} s) "
                        f"[{time.perf_counter() - t:.1f} s]")
                    rows.append(dict(joint=joint, fatigue_model=model, intensity=f,
                                     t0=h.t0, et=h.et, et_agonist=h.et_agonist,
                                     agonist=JOINTS[joint].agonist, torque_end=h.torque_end,
                                     et_3cc_reference=float(ref[k]),
                                     et_power_model=float(power[k]),
                                     power_model=JOINTS[joint].power,
                                     rates=JOINTS[joint].rates))
    return rows


def table(rows) -> str:
    """Markdown, one table per joint: ET (s) per intensity, ours under both models beside the
    power model and the three-compartment prediction, and ours against each."""
    def fmt(x):
        return "none" if math.isinf(x) else f"{x:.1f}"

    def pct(a, b):
        return "" if math.isinf(a) or math.isinf(b) else f"{100 * (a / b - 1):+.0f} %"

    out = []
    for joint in dict.fromkeys(r["joint"] for r in rows):
        j = JOINTS[joint]
        by = {(r["fatigue_model"], r["intensity"]): r for r in rows if r["joint"] == joint}
        fs = sorted({f for _, f in by})
        out += [f"**{joint}** (power model: {j.power}; three-compartment F, R: {j.rates})", "",
                "| intensity | ours, model 2 | ours, model 1 | power model (Frey-Law & Avin 2010) "
                "| 3CC (Frey-Law et al. 2012 F, R) | model 2 vs power | model 2 vs 3CC |",
                "|---|---|---|---|---|---|---|"]
        for f in fs:
            r2, r1 = by.get((2, f)), by.get((1, f))
            ref = (r2 or r1)
            e2 = r2["et"] if r2 else math.nan
            e1 = r1["et"] if r1 else math.nan
            out.append(f"| {f:.0%} | {fmt(e2)} | {fmt(e1)} | {fmt(ref['et_power_model'])} "
                       f"| {fmt(ref['et_3cc_reference'])} | {pct(e2, ref['et_power_model'])} "
                       f"| {pct(e2, ref['et_3cc_reference'])} |")
        out.append("")
    return "\n".join(out)


def plot(rows, path):
    from myofmu_tools.plotting import pyplot, save
    plt = pyplot()
    joints = list(dict.fromkeys(r["joint"] for r in rows))
    fig, axes = plt.subplots(1, len(joints), figsize=(4.6 * len(joints), 4.4), squeeze=False)
    fine = np.linspace(0.1, 0.9, 41)
    refs = reference_et(joints, fine)
    for ax, joint in zip(axes[0], joints):
        j = JOINTS[joint]
        power = power_model_et(joint, fine)
        ax.fill_between(100 * fine, power * (1 - PI_SPREAD), power * (1 + PI_SPREAD),
                        color="0.85", lw=0,
                        label=f"power model ±{PI_SPREAD:.0%} (tolerance, tested at 20-70 %)")
        ax.plot(100 * fine, power, "k-", label=f"power model, {j.power} (Frey-Law & Avin 2010)")
        ax.plot(100 * fine, refs[joint], "k--",
                label=f"3CC, {j.rates} F, R (Frey-Law et al. 2012)")
        for model, style in ((2, "o"), (1, "s")):
            rs = [r for r in rows if r["joint"] == joint and r["fatigue_model"] == model
                  and math.isfinite(r["et"])]
            if rs:
                ax.plot([100 * r["intensity"] for r in rs], [r["et"] for r in rs], style,
                        mfc="none", label=f"FMU, fatigue_model {model}")
        none = [r["intensity"] for r in rows if r["joint"] == joint and r["fatigue_model"] == 1
                and math.isinf(r["et"])]
        if none:
            ax.text(0.03, 0.03, f"fatigue_model 1: no end at {100 * min(none):.0f}-"
                    f"{100 * max(none):.0f} %\n(drive not above fatigue_threshold 0.5)",
                    transform=ax.transAxes, fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks([10, 20, 30, 50, 70, 90])
        ax.set_xticklabels(["10", "20", "30", "50", "70", "90"])
        ax.set_xlabel("intensity (% of the fresh maximal torque)")
        ax.set_ylabel("endurance time (s)")
        what = {"knee": "knee extension", "ankle": "ankle plantarflexion",
                "hip": "hip flexion"}.get(joint, joint)
        ax.set_title(what)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper right")
    return save(fig, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--out", default=str(ROOT / "target" / "figures"))
    ap.add_argument("--joints", nargs="+", default=list(JOINTS), choices=list(JOINTS))
    ap.add_argument("--coarse", type=float, default=20.0, help="hold step (s), default 20")
    ap.add_argument("--fine", type=float, default=0.5,
                    help="step over the last coarse step (s), default 0.5")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    rows = study(args.fmu, tuple(args.joints), coarse=args.coarse, fine=args.fine)
    out = Path(args.out)
    print("wrote", write_csv(out / "endurance.csv", rows))
    print(table(rows))
    try:
        plot(rows, out / "endurance.png")
    except ImportError:
        print("matplotlib missing: no plot", file=sys.stderr)
    print(f"{time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
