"""Komura et al. (1999), "Simulating exhaustive motion": a kick at full effort, repeated until
the leg tires (paper 000, section 10, eq. 46-54, Figure 22, Table 5).

    .venv/bin/myofmu-kick [--fmu target/fmu/myofmu.fmu] [--kicks 150] [--rest 0]
                                     [--out out]

The protocol is the paper's:

- **Two postures, one ratio.** The ratio vector n of the accelerations is the difference of
  two postures (eq. 46). The paper shows them only as pictures (Figure 21); its Table 5 fixes
  their direction: the four final postures lie on one line in (hip flexion, knee flexion),
  knee flexion = 35.05 - 0.327 hip flexion (residuals under 0.05 deg), as they must, since
  the speed starts at 0 and is always accelerated along n. Here the leg starts on that line
  at hip extension 15 deg, knee flexion 40 deg (START) and n points to hip flexion 95 deg,
  knee flexion 4 deg (END): dknee/dhip = 36/110 = 0.327. At that start the ankle is where
  Table 5 puts its zero of height (below).
- **Integration until t_f** (eq. 47-54, explicit, 5 ms steps): from START at rest, the
  acceleration of each state is the largest one along n (``qdd_ratio.max`` with
  ``task.qdd_ratio.*`` = n; the other leg coordinates are held by the same LP, ratio 0),
  until "the norm of the velocity vector is small enough, i.e. when the kicking leg reaches
  the maximal height": the first step at which the speed along n is no longer positive.
- **Kicks back to back** ("the kicking motion was repeated"): the next kick starts from
  START at rest the moment the last one reached t_f, the muscles as they are. ``rest``
  seconds of rest (no drive, the muscles recover) between kicks only when asked for.
- **Fatigue**: Giat's pH model with Table 4 (``fatigue_model`` 1), the muscles driven by
  each step's maximal-acceleration optimum (``exertion`` 2).

Where the LP has no optimum. Near the top of the early, strong kicks (hip flexed about 90 deg,
knee nearly straight, still fast, already braking) no muscle forces give an acceleration
along n, nor along any direction in the hip-knee plane. It is not the ratio of hip to knee:
with those two rows alone the LP has an optimum (a braking one). The stretched hip
extensors and hamstrings have a passive force, a lower bound of their force in the LP (at
hip 88 deg, knee straight: at least 115 N m of hip extension with every flexor at full
activation), and with it adduction and rotation moments; braking hip and knee in the ratio
n while holding hip adduction and rotation at zero acceleration is then impossible
(dropping either of those two rows restores an optimum). The paper's method asks for the
largest acceleration along the given ratio and does not say what it did where there is
none. We continue with **the feasible direction nearest to n**: n plus the smallest
component x along one held coordinate (``NEAREST``, either sign; the angle to n is atan|x|)
for which the LP has an optimum, and its largest acceleration. At the state where the former
script stopped kick 1 this is the same direction as the L1-nearest point of a full LP over
all seven coordinates (max T - W |e|_1, qdd = T n + e): e = 0.916 rad/s2 of hip adduction at
T = -78.6 rad/s2, 0.67 deg from n. All seven leg coordinates are integrated (the held ones
drift a little) and the FMU's fatigue is driven by that LP's optimum. Each kick records how
many steps used it and the largest angle. ``fallback="stop"`` ends the kick there instead
(the former behaviour: t_f and height are then lower bounds).

Ankle height. Table 5's heights fit the planar geometry of its own hip and knee angles with
this model's leg (thigh 0.396 m, shank 0.430 m, gait2392's moving knee centre) only with a
zero 0.622-0.633 m below the hip (kicks 1, 50, 100; kick 150's 0.1185 m is 6 cm off the
geometry of its own angles): not the standing ankle (0.826 m below the hip). It is the ankle
at the first frame: here START puts the ankle 0.634 m below the hip. ``ankle_height`` is
measured from there; ``ankle_above_standing`` is kept beside it.

Writes OUT/kick.csv (per kick: t_f, hip and knee at t_f, the ankle heights, fallback steps)
and OUT/kick.png (kicks 1, 50, 100, 150 as stick figures, as the paper's Figure 22, and the
ankle height and t_f over the kicks, with Table 5's).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.paths import DEFAULT_FMU, ROOT
from myofmu_tools.tables import write_csv

LEG = ("hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r", "ankle_angle_r",
       "subtalar_angle_r", "mtp_angle_r")
KICK = ("hip_flexion_r", "knee_angle_r")
# The held coordinates along which the nearest feasible direction is searched.
NEAREST = ("hip_adduction_r", "hip_rotation_r", "ankle_angle_r", "subtalar_angle_r",
           "mtp_angle_r")
# On Table 5's line (knee flexion = 35.05 - 0.327 hip flexion), see the module docstring.
START = {"hip_flexion_r": math.radians(-15.0), "knee_angle_r": math.radians(-40.0)}
END = {"hip_flexion_r": math.radians(95.0), "knee_angle_r": math.radians(-4.0)}
# The pair the script used before (README of issue 16): knee straight at hip 90 deg.
README_POSTURES = ({"hip_flexion_r": math.radians(-20.0), "knee_angle_r": math.radians(-50.0)},
                   {"hip_flexion_r": math.radians(90.0), "knee_angle_r": 0.0})
PELVIS_TY = 0.95     # m: the generic model's standing pelvis height
DT = 0.005           # s
MAX_TIME = 2.0       # s: a kick that has not reached its highest by then is cut there
PAPER_KICKS = (1, 50, 100, 150)
# Paper 000, Table 5 (its first row, "0" repetitions, is kick 1): t_f (s), hip flexion and
# knee flexion at t_f (deg), ankle height (m).
TABLE5 = {1: (0.44, 95.13, 3.96, 0.6731), 50: (0.45, 78.90, 9.20, 0.3989),
          100: (0.50, 61.05, 15.08, 0.1296), 150: (0.55, 55.11, 17.04, 0.1185)}


@dataclass
class Kick:
    number: int
    tf: float
    theta: dict                     # coordinate -> angle at t_f (rad)
    ankle_height: float             # m above the ankle at the first frame (Table 5's zero)
    ankle_above_standing: float     # m above the ankle standing
    speed_at_tf: float = 0.0        # |qd| at t_f (rad/s)
    qd: list = field(default_factory=list)     # speeds at t_f (or where it stopped), LEG order
    nearest_steps: int = 0          # steps that used the nearest feasible direction
    nearest_angle: float = 0.0      # the largest angle between it and n (deg)
    iliacus: float = 1.0            # remaining capacity of iliacus_r as the kick starts
    path: list = field(default_factory=list)   # theta (all leg coordinates) at every step
    stopped: str = ""               # why it ended before its highest, if it did


def _ankle(q: dict) -> float:
    return float(cm.forward_kinematics({"pelvis_ty": PELVIS_TY, **q})["ankle"][1])


def ankle_heights(q: dict, start: dict = START) -> tuple[float, float]:
    """Ankle height above its height at ``start`` (Table 5's zero) and above standing."""
    a = _ankle(q)
    return a - _ankle(start), a - _ankle({})


class KickRunner:
    """One FMU instance that kicks again and again, tiring."""

    def __init__(self, fmu=DEFAULT_FMU, fatigue_model: int = 1, start: dict | None = None,
                 end: dict | None = None, fallback: str = "nearest", fatigue_clock: float = 1.0,
                 integers: dict | None = None, parameters: dict | None = None,
                 dt: float = DT, c4_shift: float = 0.0):
        """``fallback``: "nearest" (the feasible direction nearest to n) or "stop" where the
        LP has no optimum. ``fatigue_clock``: each 5 ms step advances the fatigue state by
        ``fatigue_clock`` x 5 ms (the FMU is told so through the communication step; the
        motion is the master's): Giat's curves run that much faster, c3 x k and c4 / k (a
        sensitivity knob, 1 = Table 4). ``integers``, ``parameters``: more FMU settings.
        ``dt``: the time step of eq. 50-54 (the paper does not give its own).
        ``c4_shift``: emulates Giat's c4 lowered by that many seconds (a sensitivity knob; the
        FMU takes Table 4). With c4' = c4 - D, pH'_F(t) = pH_F(t + D) and eq. 44 normalises
        by pH'_F(0) = pH_F(D), so f_N'(t) = f_N(t + D) / f_N(D): before kick 1 the muscles the
        kick's first LP drives are fatigued for D s (one step) and their strength is scaled
        by 1 / f_N(D) (found by a first instance). Exact for those muscles; others that pass
        the threshold only later in a kick start from Table 4's rest."""
        self.dt = float(dt)
        self.shift = float(c4_shift)
        if self.shift > 0.0:
            probe = KickRunner(fmu, fatigue_model, start, end, fallback, fatigue_clock,
                               integers, parameters, dt)
            try:
                fatigue = probe._prefatigue(self.shift)
            finally:
                probe.close()
            parameters = {**(parameters or {}),
                          **{f"muscle.{m}.strength_scale": 1.0 / f for m, f in fatigue.items()
                             if f < 1.0}}
        self.start = dict(START if start is None else start)
        self.end = dict(END if end is None else end)
        self.fallback = fallback
        self.clock = float(fatigue_clock)
        q0 = self._q(self.start)
        self.leg = LegFMU(fmu, instance="kick", quiet=True,
                          integers={"fatigue_model": fatigue_model, "exertion": 2,
                                    **(integers or {})},
                          parameters=parameters,
                          initial_inputs={"q.pelvis_ty": PELVIS_TY,
                                          **{f"q.{c}": v for c, v in zip(LEG, q0)},
                                          # Only the acceleration LP: the hip-axis and foot
                                          # LPs (with this step's accelerations carried, at
                                          # the muscles' limit) are not asked for.
                                          **{f"task.hip_axis.{a}": 0.0 for a in "xyz"},
                                          **{f"task.foot_direction.{a}": 0.0 for a in "xyz"}})
        n = self._q(self.end) - q0
        self.n = n / np.linalg.norm(n)
        self.q_in = self.leg.refs([f"q.{c}" for c in LEG] + [f"qd.{c}" for c in LEG]
                                  + [f"qdd.{c}" for c in LEG])
        self.ratio = self.leg.refs([f"task.qdd_ratio.{c}" for c in LEG])
        self.out = self.leg.refs(["qdd_ratio.max"])
        # This LP's own flag (capacity.feasible also says so for any other capacity LP).
        self.failed = self.leg.refs(["capacity.failed.qdd_ratio"])
        self.prime = self.leg.refs(["muscle.iliacus_r.fatigue"])
        self.t = 0.0
        self.fmu_time = 0.0
        if self.shift > 0.0:
            self._prefatigue(self.shift)

    def _prefatigue(self, duration: float) -> dict:
        """``duration`` s of fatigue at the first frame at rest, driven by its LP along n; the
        remaining capacity of each muscle after it (its name -> f_N)."""
        q0 = self._q(self.start)
        z = [0.0] * len(LEG)
        self.leg.fmu.setReal(self.q_in, list(q0) + z + z)
        self.leg.fmu.setReal(self.ratio, list(self.n))
        self.leg.fmu.doStep(currentCommunicationPoint=self.fmu_time,
                            communicationStepSize=duration)
        self.fmu_time += duration
        self.leg.fmu.setReal(self.q_in, list(q0) + z + z)   # outputs of the new state
        names = [v[len("muscle."):-len(".fatigue")] for v in self.leg.vr
                 if v.startswith("muscle.") and v.endswith(".fatigue")]
        return dict(zip(names, self.leg.get([f"muscle.{m}.fatigue" for m in names])))

    @staticmethod
    def _q(d: dict) -> np.ndarray:
        return np.array([d.get(c, 0.0) for c in LEG])

    def _step(self, q, qd, qdd) -> None:
        self.leg.fmu.setReal(self.q_in, list(q) + list(qd) + list(qdd))
        h = self.dt * self.clock
        self.leg.fmu.doStep(currentCommunicationPoint=self.fmu_time, communicationStepSize=h)
        self.fmu_time += h
        self.t += self.dt

    def _max_along(self, d) -> float | None:
        """Largest acceleration along d (normalised by the FMU) at the state set, or None."""
        self.leg.fmu.setReal(self.ratio, list(d))
        a = self.leg.fmu.getReal(self.out)[0]
        return None if self.leg.fmu.getBoolean(self.failed)[0] else a

    def _nearest(self) -> tuple[np.ndarray, float, float] | None:
        """The feasible direction nearest to n: n + x e_j with the smallest |x| over the held
        coordinates j (either sign); its unit direction, largest acceleration and angle (deg).
        |x| is bracketed on a grid 0.01, 0.03, ... 300 and bisected to 1e-4 relative."""
        best = None
        grid = 0.01 * 3.0 ** np.arange(11)
        for c in NEAREST:
            e = np.zeros(len(LEG))
            e[LEG.index(c)] = 1.0
            for s in (1.0, -1.0):
                lo, hi = 0.0, None
                for x in grid:
                    if best is not None and x >= 3.0 * best[0]:
                        break
                    if self._max_along(self.n + s * x * e) is not None:
                        hi = x
                        break
                    lo = x
                if hi is None:
                    continue
                while hi - lo > 1e-4 * hi:
                    mid = 0.5 * (lo + hi)
                    if self._max_along(self.n + s * mid * e) is None:
                        lo = mid
                    else:
                        hi = mid
                if best is None or hi < best[0]:
                    best = (hi, self.n + s * hi * e)
        if best is None:
            return None
        d = best[1] / np.linalg.norm(best[1])
        a = self._max_along(best[1])
        return d, a, math.degrees(math.atan(best[0]))

    def kick(self, number: int, rest: float = 0.0) -> Kick:
        q = self._q(self.start)
        qd = np.zeros(len(LEG))
        qdd = np.zeros(len(LEG))
        path = [q.copy()]
        stopped = ""
        n_near, worst = 0, 0.0
        t0 = self.t
        dt = self.dt
        for k in range(int(round(MAX_TIME / dt))):
            # The state of this instant, then its maximal acceleration along n (eq. 49, 52).
            self.leg.fmu.setReal(self.q_in, list(q) + list(qd) + list(qdd))
            if k == 0:
                iliacus = self.leg.fmu.getReal(self.prime)[0]
            a = self._max_along(self.n)
            if a is not None:
                qdd = a * self.n
            elif self.fallback == "nearest" and (near := self._nearest()) is not None:
                d, a, ang = near
                self.leg.fmu.setReal(self.ratio, list(d))   # the FMU's drive: this optimum
                qdd = a * d
                n_near += 1
                worst = max(worst, ang)
            else:
                stopped = (f"no maximal acceleration along n at t = {k * dt:.3f} s "
                           f"(hip {math.degrees(q[0]):.1f} deg, knee {math.degrees(q[3]):.1f} "
                           "deg): the LP has no optimum"
                           + (", nor along any nearest direction" if self.fallback == "nearest"
                              else ""))
                break
            self._step(q, qd, qdd)
            if k > 0 and float(qd @ self.n) <= 0.0:
                break
            # eq. 53-54: the new speed from this acceleration, the new angle from this speed.
            q, qd = q + qd * dt, qd + qdd * dt
            path.append(q.copy())
        else:
            stopped = f"still rising after {MAX_TIME} s"
        tf = self.t - t0 - dt
        theta = dict(zip(LEG, q))
        h0, hs = ankle_heights(theta, self.start)
        kick = Kick(number, tf, theta, h0, hs, float(np.linalg.norm(qd)), list(qd), n_near,
                    worst, iliacus, path, stopped)
        if rest > 0.0:
            # Back at the first posture, at rest: no drive, the muscles recover.
            self.leg.fmu.setReal(self.ratio, [0.0] * len(LEG))
            q0 = self._q(self.start)
            for _ in range(max(1, int(round(rest / dt)))):
                self._step(q0, np.zeros(len(LEG)), np.zeros(len(LEG)))
        return kick

    def close(self):
        self.leg.close()


def run(fmu=DEFAULT_FMU, kicks: int = 150, keep=PAPER_KICKS, progress=None, rest: float = 0.0,
        **runner) -> list[Kick]:
    """``kicks`` kicks back to back (``rest`` s between them); ``runner``: KickRunner's
    options (start, end, fallback, fatigue_clock, integers, parameters)."""
    r = KickRunner(fmu, **runner)
    out = []
    try:
        for i in range(1, kicks + 1):
            k = r.kick(i, rest)
            if i not in keep:
                k.path = []
            out.append(k)
            if progress is not None and i % 25 == 0:
                progress(i, kicks)
    finally:
        r.close()
    return out


def time_to_height(k: Kick, height: float) -> float | None:
    """When kick ``k`` (its ``path`` kept) first reaches ``height`` above its start (s, linear
    between its steps), or None if it tops below."""
    hs = [ankle_heights(dict(zip(LEG, th)), dict(zip(LEG, k.path[0])))[0] for th in k.path]
    for i in range(1, len(hs)):
        if hs[i] >= height:
            return (i - 1 + (height - hs[i - 1]) / (hs[i] - hs[i - 1])) * DT
    return None


def lost(kicks: list[Kick], i: int) -> float:
    """Fraction of kick 1's ankle height (Table 5's zero) lost by kick ``i``."""
    at = {k.number: k for k in kicks}
    return 1.0 - at[i].ankle_height / at[1].ankle_height


def paper_lost(i: int) -> float:
    return 1.0 - TABLE5[i][3] / TABLE5[1][3]


def table(kicks: list[Kick]) -> dict:
    return {"kick": [k.number for k in kicks], "tf": [k.tf for k in kicks],
            "hip_flexion_deg": [math.degrees(k.theta["hip_flexion_r"]) for k in kicks],
            "knee_flexion_deg": [-math.degrees(k.theta["knee_angle_r"]) for k in kicks],
            "ankle_height": [k.ankle_height for k in kicks],
            "ankle_above_standing": [k.ankle_above_standing for k in kicks],
            "speed_at_tf": [k.speed_at_tf for k in kicks],
            "nearest_steps": [k.nearest_steps for k in kicks],
            "nearest_angle_deg": [k.nearest_angle for k in kicks],
            "iliacus_capacity": [k.iliacus for k in kicks],
            "stopped": [k.stopped for k in kicks]}


def comparison(kicks: list[Kick]) -> list[dict]:
    """Table 5 beside ours at kicks 1, 50, 100, 150 (those run)."""
    at = {k.number: k for k in kicks}
    rows = []
    for i in PAPER_KICKS:
        if i not in at:
            continue
        k = at[i]
        p = TABLE5[i]
        row = {"kick": i, "tf": k.tf, "tf_paper": p[0],
               "hip_deg": math.degrees(k.theta["hip_flexion_r"]), "hip_paper": p[1],
               "knee_flex_deg": -math.degrees(k.theta["knee_angle_r"]), "knee_paper": p[2],
               "ankle_height": k.ankle_height, "ankle_paper": p[3]}
        if i > 1:
            row["lost"] = lost(kicks, i)
            row["lost_paper"] = paper_lost(i)
            row["lost_ratio"] = row["lost"] / row["lost_paper"]
        rows.append(row)
    return rows


# Each: a name, run()'s options. The first is the paper's protocol with Table 4.
VARIANTS = (
    ("paper's protocol, Table 4", {}),
    ("where no optimum: stop the kick", {"fallback": "stop"}),
    ("0.5 s rest between kicks", {"rest": 0.5}),
    ("former postures (hip -20/knee 50 to 90/0)",
     {"start": README_POSTURES[0], "end": README_POSTURES[1]}),
    ("time step 2.5 ms", {"dt": 0.0025}),
    ("fatigue_threshold 0.25", {"parameters": {"fatigue_threshold": 0.25}}),
    ("fatigue_threshold 0.75", {"parameters": {"fatigue_threshold": 0.75}}),
    ("hip flexors, knee extensors 20 % weaker",
     {"parameters": {"strength_scale.hip_flexors": 0.8, "strength_scale.knee_extensors": 0.8}}),
    ("Giat clock x1.5 (c3 x1.5, c4 / 1.5)", {"fatigue_clock": 1.5}),
    ("Giat clock x2 (c3 x2, c4 / 2)", {"fatigue_clock": 2.0}),
    ("Giat c4 20 s (emulated)", {"c4_shift": 10.0}),
    ("Giat c4 10 s (emulated)", {"c4_shift": 20.0}),
)


def sensitivity(fmu=DEFAULT_FMU, kicks: int = 150, variants=VARIANTS, progress=None) -> list[dict]:
    """Each variant's kick-1 t_f and height, and the height lost by kicks 50, 100, 150
    (Table 5's zero each time: the variant's own first frame)."""
    rows = []
    for name, opts in variants:
        ks = run(fmu, kicks, keep=(), **opts)
        at = {k.number: k for k in ks}
        row = {"variant": name, "tf_1": at[1].tf, "height_1": at[1].ankle_height,
               "hip_1": math.degrees(at[1].theta["hip_flexion_r"])}
        for i in PAPER_KICKS[1:]:
            if i in at:
                row[f"lost_{i}"] = lost(ks, i)
                row[f"tf_{i}"] = at[i].tf
        row["stopped_kicks"] = sum(bool(k.stopped) for k in ks)
        rows.append(row)
        if progress is not None:
            progress(name, row)
    return rows


def plot(kicks: list[Kick], path: Path) -> None:
    from myofmu_tools.plotting import pyplot, save

    plt = pyplot()
    shown = [k for k in kicks if k.path]
    fig, ax = plt.subplots(1, len(shown) + 1, figsize=(4 * (len(shown) + 1), 4.5))
    for a, k in zip(ax, shown):
        for j, q in enumerate(k.path[::4] + [k.path[-1]]):
            fk = cm.forward_kinematics({"pelvis_ty": PELVIS_TY, **dict(zip(LEG, q))})
            pts = np.array([fk["hip"], fk["knee"], fk["ankle"], fk["contact"]])
            last = j == len(k.path[::4])
            a.plot(pts[:, 0], pts[:, 1], "-", color="k" if last else "0.7", lw=2 if last else 0.8)
        a.axhline(_ankle(START), color="tab:blue", lw=0.6, ls=":")
        a.set_aspect("equal")
        a.set_xlim(-0.5, 1.0)
        a.set_ylim(0.0, 1.3)
        p = TABLE5.get(k.number)
        a.set_title(f"kick {k.number}: t_f {k.tf:.3f} s, ankle +{k.ankle_height:.2f} m"
                    + (f"\n(paper: {p[0]:.2f} s, +{p[3]:.2f} m)" if p else "")
                    + ("\n(ended: the LP has no optimum)" if k.stopped else ""), fontsize=10)
        a.set_xlabel("forward (m)")
    ax[0].set_ylabel("up (m); dotted: the zero of height")
    a = ax[-1]
    n = [k.number for k in kicks]
    a.plot(n, [k.ankle_height for k in kicks], "k", label="ankle height at t_f (m)")
    a.plot(list(TABLE5), [v[3] for v in TABLE5.values()], "ko", mfc="none",
           label="Table 5 (paper)")
    a.set_xlabel("kick")
    a.set_ylim(bottom=0.0)
    a2 = a.twinx()
    a2.plot(n, [k.tf for k in kicks], "tab:red", label="t_f (s)")
    a2.plot(list(TABLE5), [v[0] for v in TABLE5.values()], "o", color="tab:red", mfc="none")
    a2.set_ylabel("t_f (s)", color="tab:red")
    a.legend(loc="lower left", fontsize=8)
    a.set_title("back to back: the kick rises less and takes longer")
    save(fig, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--kicks", type=int, default=150)
    ap.add_argument("--rest", type=float, default=0.0,
                    help="seconds of rest between kicks (default 0: back to back, as the paper)")
    ap.add_argument("--fallback", choices=("nearest", "stop"), default="nearest",
                    help="where the LP has no optimum: the nearest feasible direction, or stop")
    ap.add_argument("--out", default=str(ROOT / "out"))
    ap.add_argument("--sensitivity", action="store_true",
                    help="also run VARIANTS (about a minute each) into OUT/kick_sensitivity.csv")
    a = ap.parse_args(argv)
    out = Path(a.out)
    if a.sensitivity:
        def show(name, r):
            print(f"{name:45s} t_f(1) {r['tf_1']:.3f} s  height(1) {r['height_1']:.3f} m  lost "
                  + "  ".join(f"{i}: {100 * r[f'lost_{i}']:3.0f} %" for i in PAPER_KICKS[1:]
                              if f"lost_{i}" in r), flush=True)
        rows = sensitivity(a.fmu, a.kicks, progress=show)
        write_csv(out / "kick_sensitivity.csv", rows)
        print("Table 5:" + " " * 38 + f"t_f(1) {TABLE5[1][0]:.3f} s  height(1) "
              f"{TABLE5[1][3]:.3f} m  lost "
              + "  ".join(f"{i}: {100 * paper_lost(i):3.0f} %" for i in PAPER_KICKS[1:]))
    kicks = run(a.fmu, a.kicks, rest=a.rest, fallback=a.fallback,
                progress=lambda i, n: print(f"  {i}/{n} kicks", file=sys.stderr))
    write_csv(out / "kick.csv", table(kicks))
    plot(kicks, out / "kick.png")
    print("kick   t_f (s)   hip flexion   knee flexion   ankle height (m)   lost   "
          "| Table 5: t_f, hip, knee, height, lost")
    for row in comparison(kicks):
        k = next(k for k in kicks if k.number == row["kick"])
        lo = f"{100 * row['lost']:4.0f} %" if "lost" in row else "     "
        lp = f", {100 * row['lost_paper']:.0f} %" if "lost" in row else ""
        print(f"{row['kick']:4d}   {row['tf']:7.3f}   {row['hip_deg']:9.2f}   "
              f"{row['knee_flex_deg']:12.2f}   {row['ankle_height']:16.3f}   {lo}  | "
              f"{row['tf_paper']:.2f}, {row['hip_paper']:.2f}, {row['knee_paper']:.2f}, "
              f"{row['ankle_paper']:.4f}{lp}"
              + (f"   ({k.stopped})" if k.stopped else "")
              + (f"   (nearest direction: {k.nearest_steps} steps, up to "
                 f"{k.nearest_angle:.1f} deg from n)" if k.nearest_steps else ""))
    print(f"wrote {out / 'kick.csv'} and {out / 'kick.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
