"""Pedalling with and without muscle physiology (paper 003), on measured pedal forces.

    .venv/bin/myofmu-pedalling [--profile PEDAL_FORCES.csv] [--cadence 90] [--cycles 3] [--out out/pedalling]

A seated cyclist (``Bike``: the pelvis on the saddle, a crank of 0.17 m) turns the crank at a
constant cadence. The FMU follows the pedal through its task-space input (``motion_input`` 1):
the contact point under the ball of the foot on the pedal spindle's circle, and the foot's
pitch. The pedal force is read from ``--profile``, a CSV of the force of the foot on the pedal
over the crank cycle (lines starting with # are comments), in the crank's frame or in the
pedal's:

    crank_angle_deg, effective_N, ineffective_N          or
    crank_angle_deg, pedal_normal_N, pedal_tangential_N
    0, ..., ...        (0 = top dead centre, increasing with the crank's rotation)

``effective_N`` is the component along the crank's motion (tangential; positive drives the
crank), and ``ineffective_N`` the component along the crank arm (radial; positive pushes away
from the crank axle). ``pedal_normal_N`` is along the pedal surface's normal (negative: the
foot presses on the pedal) and ``pedal_tangential_N`` along the surface towards the toe; they
are turned into the crank's frame with the pedal at the foot's pitch (``pedal_to_crank``).
The profile is periodic and interpolated linearly between its rows. The foot load of the FMU
is minus that force, at the contact point.

The default profile is the measured mean of ten elite cyclists at their low workload (Kautz
et al. 1991, ``data/pedal_forces``, written by ``myofmu_tools.experiments.kautz1991``). Paper 003's own
(its Fig. 1) is a figure only.

The run is repeated with criterion 1 (sum F², "without physiological parameters") and
criterion 5 (sum a² with the Thelen force bounds, the physiological variant), the paper's two
methods. It writes ``pedalling.csv`` (per step and criterion: the crank angle, every muscle
force, the hip, knee and ankle reaction forces, the joint torques, reserves, flags) and
``pedalling.png`` (the paper's Figures 3-7: the main muscles, soleus, medial gastrocnemius and
semimembranosus by both criteria, and the reactions), and prints how many force maxima
``med_gas_r`` has per cycle by each criterion (the paper's finding): a maximum counts when
its prominence is at least ``PROMINENCE`` (a fifth) of the cycle's range, and the count is
also given under the other rules of ``PROMINENCES``.
"""
from __future__ import annotations

import argparse
import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.paths import DEFAULT_FMU, ROOT
from myofmu_tools.tables import write_csv

MAIN_MUSCLES = ["soleus_r", "med_gas_r", "lat_gas_r", "tib_ant_r", "vas_int_r", "rect_fem_r",
                "semimem_r", "bifemlh_r", "glut_max2_r", "iliacus_r"]
JOINTS = [("hip_r", "femur_r"), ("knee_r", "tibia_r"), ("ankle_r", "talus_r")]
DEFAULT_PROFILE = ROOT / "data" / "pedal_forces" / "kautz1991_low_workload.csv"
CRITERIA = {1: "criterion 1 (sum F^2)", 5: "criterion 5 (sum a^2, Thelen bounds)"}


@dataclass
class Bike:
    """Saddle, crank and foot of the cyclist (ground: x forward, y up, z right; m, rad).

    The saddle puts the hip joint centre at ``hip_position``. The crank axle is at
    ``crank_axle``, 0.10 m forward of the hip and 0.71 m below it; the pedal moves in the
    hip's sagittal plane. The pelvis tilts forward (``pelvis_tilt`` > 0: anterior), as a
    cyclist's does on a road bike. The foot's pitch (calcn x axis above horizontal), which is
    also the pedal's angle (the sole flat on it), follows ``pitch_deg + ankling_deg
    cos(theta)``: 30 degrees toe down at the top, 10 at the bottom. These are this
    script's choices, not measured data; the pedal's angle turns a pedal-frame profile into
    the crank's frame, and the results depend on it (README)."""
    crank: float = 0.17
    cadence_rpm: float = 90.0
    pelvis_tilt: float = 0.30
    hip_position: tuple = (0.0, 0.28)
    crank_axle: tuple = (0.10, -0.43)
    pitch_deg: float = -20.0
    ankling_deg: float = -10.0

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.cadence_rpm / 60.0

    def setup(self) -> cm.ClutchSetup:
        return cm.ClutchSetup(pelvis_tilt=self.pelvis_tilt, hip_position=self.hip_position)

    def pedal(self, theta: float):
        """Spindle position, velocity, acceleration (x, y) at crank angle theta (0: top)."""
        c = np.array(self.crank_axle, float)
        r, w = self.crank, self.omega
        s, co = math.sin(theta), math.cos(theta)
        return (c + r * np.array([s, co]), r * w * np.array([co, -s]),
                -r * w * w * np.array([s, co]))

    def pitch(self, theta: float):
        """Foot pitch and its first two time derivatives."""
        a, w = math.radians(self.ankling_deg), self.omega
        return (math.radians(self.pitch_deg) + a * math.cos(theta), -a * w * math.sin(theta),
                -a * w * w * math.cos(theta))


@dataclass
class Profile:
    """A pedal-force profile over the crank cycle: the crank angle (rad, sorted in [0, 2 pi))
    and two force components (N) of the foot on the pedal. ``frame`` says which: "crank"
    (effective, ineffective) or "pedal" (the pedal's normal and tangential components, as a
    pedal dynamometer measures them)."""
    angle: np.ndarray
    first: np.ndarray
    second: np.ndarray
    frame: str


FRAMES = {"crank": ("effective_N", "ineffective_N"),
          "pedal": ("pedal_normal_N", "pedal_tangential_N")}


def read_profile(path) -> Profile:
    """The profile CSV at ``path`` (lines starting with # are comments)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    head = rows[0] if rows else {}
    frame = next((k for k, cols in FRAMES.items() if all(c in head for c in cols)), None)
    if "crank_angle_deg" not in head or frame is None:
        raise ValueError(f"{path}: needs the columns crank_angle_deg and either "
                         + " or ".join(", ".join(c) for c in FRAMES.values()))
    a = np.array([float(r["crank_angle_deg"]) for r in rows]) % 360.0
    order = np.argsort(a)
    e, i = (np.array([float(r[c]) for r in rows])[order] for c in FRAMES[frame])
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(i))) or len(a) < 4:
        raise ValueError(f"{path}: at least 4 rows of finite numbers")
    if np.any(np.diff(a[order]) <= 0):
        raise ValueError(f"{path}: a crank angle appears twice (0 and 360 are the same)")
    return Profile(np.radians(a[order]), e, i, frame)


def pedal_to_crank(normal: float, tangential: float, theta: float, phi: float):
    """Effective and ineffective force from the pedal frame's: the pedal at angle ``phi``
    (rad, toe up positive) and the crank at ``theta`` (0 at the top, turning forward). The
    surface's tangent is (cos phi, sin phi) and its normal (-sin phi, cos phi)."""
    eff = tangential * math.cos(theta + phi) - normal * math.sin(theta + phi)
    ineff = tangential * math.sin(theta + phi) + normal * math.cos(theta + phi)
    return eff, ineff


def force_at(profile: Profile, theta: float, bike: "Bike | None" = None) -> tuple[float, float]:
    """Effective and ineffective force at crank angle theta, interpolated linearly. A
    pedal-frame profile is turned into the crank's with the pedal at the foot's pitch (the
    sole flat on the pedal), so it needs the ``bike``."""
    t = theta % (2 * math.pi)
    u, v = (float(np.interp(t, profile.angle, y, period=2 * math.pi))
            for y in (profile.first, profile.second))
    if profile.frame == "crank":
        return u, v
    if bike is None:
        raise ValueError("a pedal-frame profile needs the bike (its pedal angle)")
    return pedal_to_crank(u, v, theta, bike.pitch(theta)[0])


def inputs_at(bike: Bike, profile, theta: float) -> dict:
    """The FMU inputs at crank angle theta: contact target and the foot load."""
    p, pd, pdd = bike.pedal(theta)
    ph, phd, phdd = bike.pitch(theta)
    z = cm.HIP_IN_PELVIS[2]
    v = {"contact.position.x": p[0], "contact.position.y": p[1], "contact.position.z": z,
         "contact.velocity.x": pd[0], "contact.velocity.y": pd[1], "contact.velocity.z": 0.0,
         "contact.acceleration.x": pdd[0], "contact.acceleration.y": pdd[1],
         "contact.acceleration.z": 0.0,
         "contact.pitch": ph, "contact.pitch_rate": phd, "contact.pitch_acceleration": phdd}
    eff, ineff = force_at(profile, theta, bike)
    tangent = np.array([math.cos(theta), -math.sin(theta)])
    radial = np.array([math.sin(theta), math.cos(theta)])
    f = eff * tangent + ineff * radial          # the foot on the pedal
    v.update({"foot.force.x": -f[0], "foot.force.y": -f[1], "foot.force.z": 0.0,
              "foot.point.x": p[0], "foot.point.y": p[1], "foot.point.z": z,
              "foot.torque.x": 0.0, "foot.torque.y": 0.0, "foot.torque.z": 0.0})
    return {k: float(x) for k, x in v.items()}


def run(profile, bike: Bike | None = None, criterion: int = 5, cycles: int = 3,
        steps_per_cycle: int = 360, fmu=DEFAULT_FMU) -> dict:
    """One run of ``cycles`` crank turns: arrays per step (time, crank angle, outputs)."""
    bike = bike or Bike()
    period = 2 * math.pi / bike.omega
    dt = period / steps_per_cycle
    n = cycles * steps_per_cycle
    pelvis = {f"q.{c}": v for c, v in bike.setup().pelvis().items()}
    first = dict(pelvis, **inputs_at(bike, profile, 0.0))
    with LegFMU(fmu, integers={"motion_input": 1, "criterion": criterion},
                parameters=dict(cm.CONTACT_PARAMETERS), initial_inputs=first, quiet=True) as leg:
        muscles = [v.name[len("muscle."):-len(".force")] for v in leg.md.modelVariables
                   if v.name.startswith("muscle.") and v.name.endswith(".force")]
        names = ([f"muscle.{m}.{k}" for m in muscles for k in ("force", "activation", "fmax")]
                 + [f"muscle.{m}.moment_arm.{c}" for m in muscles for c in cm.LEG]
                 + [f"tau.{c}" for c in cm.LEG] + [f"reserve.{c}" for c in cm.LEG]
                 + [f"reaction.{j}.force.{a}" for j, _ in JOINTS for a in "xyz"]
                 + [f"leg.q.{c}" for c in cm.LEG] + ["contact.position_error"])
        out = {k: np.zeros(n) for k in names}
        out["time"] = np.zeros(n)
        out["crank_angle_deg"] = np.zeros(n)
        out["feasible"] = np.zeros(n, bool)
        out["out_of_reach"] = np.zeros(n, bool)
        for k in range(n):
            t = k * dt
            theta = bike.omega * t
            leg.set(inputs_at(bike, profile, theta))
            leg.step(t, dt)
            vals = leg.get(names)
            for name, x in zip(names, vals):
                out[name][k] = x
            out["time"][k] = t
            out["crank_angle_deg"][k] = math.degrees(theta) % 360.0
            out["feasible"][k], out["out_of_reach"][k] = leg.get_bool(
                ["feasible", "contact.out_of_reach"])
        out["muscles"] = muscles
        out["messages"] = dict(leg.messages)
    out["steps_per_cycle"] = steps_per_cycle
    return out


def crank_power(profile: Profile, bike: Bike, samples: int = 3600) -> float:
    """Mean power this leg gives the crank over a cycle (W): effective force × crank × rate."""
    th = np.arange(samples) * (2 * math.pi / samples)
    eff = np.array([force_at(profile, t, bike)[0] for t in th])
    return float(eff.mean() * bike.crank * bike.omega)


def torque_imbalance(r: dict) -> float:
    """Largest |tau − Σ r f − reserve| over steps and leg coordinates (N m)."""
    worst = 0.0
    for c in cm.LEG:
        s = r[f"tau.{c}"] - r[f"reserve.{c}"]
        for m in r["muscles"]:
            s = s - r[f"muscle.{m}.moment_arm.{c}"] * r[f"muscle.{m}.force"]
        worst = max(worst, float(np.abs(s).max()))
    return worst


#: The rule for a force maximum, one for the script, its test and the README: a peak of
#: the periodic cycle whose prominence (how far the force falls on both sides before it
#: rises higher; scipy.signal.peak_prominences) is at least this fraction of the cycle's
#: range (max - min). A fifth keeps the bumps of a muscle that is nearly off out (criterion 1's
#: 46 N bump beside its 265 N peak) and the second maximum the paper is about in.
PROMINENCE = 0.2
#: The rules the count is reported against, to show how much it depends on the choice.
PROMINENCES = (0.05, 0.1, 0.2, 0.3)


def peaks(y: np.ndarray, rel: float = PROMINENCE) -> list[tuple[int, float]]:
    """The maxima of one periodic cycle by the rule above, with prominence ``rel`` of its
    range: each as (index, value), in index order."""
    from scipy.signal import find_peaks
    y = np.asarray(y, dtype=float)
    n = len(y)
    span = float(y.max() - y.min()) if n else 0.0
    if span <= 0:
        return []
    # Three copies end to end: a peak of the middle copy sees the cycle on both sides, so
    # its prominence is that of the circular signal (a plateau's peak is its middle sample).
    found, _ = find_peaks(np.tile(y, 3), prominence=rel * span)
    return sorted((int(i - n), float(y[i - n])) for i in found if n <= i < 2 * n)


def maxima(y: np.ndarray, rel: float = PROMINENCE) -> int:
    """How many maxima ``peaks`` finds."""
    return len(peaks(y, rel))


def maxima_by_rule(y: np.ndarray) -> dict:
    """The count under each rule of PROMINENCES, by its prominence."""
    return {rel: maxima(y, rel) for rel in PROMINENCES}


def describe_peaks(r: dict, muscle: str = "med_gas_r") -> str:
    """The last cycle's maxima of a muscle force: angle and force of each."""
    y, ang = last_cycle(r, f"muscle.{muscle}.force"), last_cycle(r, "crank_angle_deg")
    return ", ".join(f"{ang[i]:.0f} deg {v:.0f} N" for i, v in sorted(peaks(y), key=lambda p: ang[p[0]]))


def last_cycle(r: dict, key: str) -> np.ndarray:
    return r[key][-r["steps_per_cycle"]:]


def plot(runs: dict, path: Path) -> Path:
    from myofmu_tools.plotting import pyplot, save
    plt = pyplot()
    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    for col, (crit, r) in enumerate(sorted(runs.items())):
        a = ax[0, col]
        ang = last_cycle(r, "crank_angle_deg")
        o = np.argsort(ang)
        for m in MAIN_MUSCLES:
            a.plot(ang[o], last_cycle(r, f"muscle.{m}.force")[o], label=m)
        a.set(title=CRITERIA[crit], xlabel="crank angle (deg, 0 = top)", ylabel="muscle force (N)")
        a.legend(fontsize=7)
    for k, m in enumerate(["soleus_r", "med_gas_r", "semimem_r"]):
        a = ax[1, k]
        for crit, r in sorted(runs.items()):
            ang = last_cycle(r, "crank_angle_deg")
            o = np.argsort(ang)
            a.plot(ang[o], last_cycle(r, f"muscle.{m}.force")[o], label=CRITERIA[crit])
        a.set(title=m, xlabel="crank angle (deg)", ylabel="N")
        a.legend(fontsize=7)
    a = ax[0, 2]
    r = runs[5]
    ang = last_cycle(r, "crank_angle_deg")
    o = np.argsort(ang)
    for j, _ in JOINTS:
        mag = np.sqrt(sum(last_cycle(r, f"reaction.{j}.force.{x}") ** 2 for x in "xyz"))
        a.plot(ang[o], mag[o], label=j)
    a.set(title="reaction forces, criterion 5", xlabel="crank angle (deg)", ylabel="N")
    a.legend(fontsize=7)
    return save(fig, path)


def sensitivity(profiles: dict, pitches=(-25.0, -20.0, -15.0, -10.0), cadence: float = 90.0,
                steps_per_cycle: int = 72, fmu=DEFAULT_FMU) -> list[dict]:
    """The finding against the pedal's angle: per profile and mid-cycle pitch, the crank
    power, the steps the muscles cannot carry, the largest reserve, and med_gas_r's maxima
    in the second of two cycles by each criterion."""
    rows = []
    for name, profile in profiles.items():
        for pitch in pitches:
            bike = Bike(cadence_rpm=cadence, pitch_deg=pitch)
            row = {"profile": name, "pitch_deg": pitch, "power_W": crank_power(profile, bike)}
            for c in CRITERIA:
                r = run(profile, bike, c, 2, steps_per_cycle, fmu=fmu)
                row[f"c{c}_infeasible_steps"] = int((~last_cycle(r, "feasible")).sum())
                row[f"c{c}_reserve_Nm"] = max(float(np.abs(last_cycle(r, f"reserve.{q}")).max())
                                             for q in cm.LEG)
                y = last_cycle(r, "muscle.med_gas_r.force")
                row[f"c{c}_med_gas_maxima"] = maxima(y)
                for rel, k in maxima_by_rule(y).items():
                    row[f"c{c}_med_gas_maxima_{rel:g}"] = k
            rows.append(row)
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--profile", type=Path, default=DEFAULT_PROFILE,
                   help="pedal-force profile CSV (see above); default: Kautz et al. 1991, low workload")
    p.add_argument("--cadence", type=float, default=90.0, help="rpm (paper: 60-90)")
    p.add_argument("--pitch", type=float, default=Bike.pitch_deg,
                   help="foot and pedal pitch at mid-cycle, degrees (toe up positive)")
    p.add_argument("--ankling", type=float, default=Bike.ankling_deg,
                   help="pitch change over the cycle, degrees: added at the top, taken off at the bottom")
    p.add_argument("--cycles", type=int, default=3)
    p.add_argument("--fmu", type=Path, default=DEFAULT_FMU)
    p.add_argument("--out", type=Path, default=ROOT / "out" / "pedalling")
    p.add_argument("--sensitivity", action="store_true",
                   help="instead: the finding at four pedal angles, both of Kautz's workloads, "
                        "2 cycles of 72 steps (--profile, --pitch, --ankling, --cycles do not apply)")
    a = p.parse_args(argv)
    if a.sensitivity:
        profiles = {w: read_profile(DEFAULT_PROFILE.with_name(f"kautz1991_{w}_workload.csv"))
                    for w in ("low", "high")}
        rows = sensitivity(profiles, cadence=a.cadence, fmu=a.fmu)
        write_csv(a.out / "pedalling_sensitivity.csv", rows)
        rules = "  ".join(f"{100 * rel:g} %" for rel in PROMINENCES)
        print(f"workload  pitch  power  infeasible steps c1/c5  med_gas_r maxima c1/c5 "
              f"(prominence {100 * PROMINENCE:g} % of the range; under {rules})")
        for r in rows:
            by_rule = "  ".join(f"{r[f'c1_med_gas_maxima_{rel:g}']}/{r[f'c5_med_gas_maxima_{rel:g}']}"
                                for rel in PROMINENCES)
            print(f"{r['profile']:8s} {r['pitch_deg']:6.0f} {r['power_W']:5.0f} W"
                  f"  {r['c1_infeasible_steps']:3d} / {r['c5_infeasible_steps']:<3d}"
                  f"             {r['c1_med_gas_maxima']} / {r['c5_med_gas_maxima']}"
                  f"   ({by_rule})")
        return 0
    profile = read_profile(a.profile)
    bike = Bike(cadence_rpm=a.cadence, pitch_deg=a.pitch, ankling_deg=a.ankling)
    print(f"{a.profile.name} at {bike.cadence_rpm:g} rpm: this leg gives the crank "
          f"{crank_power(profile, bike):.0f} W on average")
    runs = {c: run(profile, bike, c, a.cycles, fmu=a.fmu) for c in CRITERIA}
    a.out.mkdir(parents=True, exist_ok=True)
    table = {}
    for c, r in runs.items():
        for k, v in r.items():
            if isinstance(v, np.ndarray) and (k in ("time", "crank_angle_deg") or not k.startswith("muscle.") or k.endswith(".force")):
                if "moment_arm" in k:
                    continue
                table[f"c{c}.{k}" if k not in ("time", "crank_angle_deg") else k] = v.astype(float)
    write_csv(a.out / "pedalling.csv", table)
    plot(runs, a.out / "pedalling.png")
    r = runs[5]
    print("joint ranges (deg): " + ", ".join(
        f"{q} {np.degrees(r[f'leg.q.{q}'].min()):.0f} to {np.degrees(r[f'leg.q.{q}'].max()):.0f}"
        for q in ("hip_flexion_r", "knee_angle_r", "ankle_angle_r")))
    for c, r in runs.items():
        y = last_cycle(r, "muscle.med_gas_r.force")
        by_rule = ", ".join(f"{k} at {100 * rel:g} %" for rel, k in maxima_by_rule(y).items())
        print(f"{CRITERIA[c]}: med_gas_r maxima per cycle {maxima(y)} "
              f"({describe_peaks(r)}; by prominence: {by_rule}), "
              f"torque imbalance {torque_imbalance(r):.1e} N m, out of reach {int(r['out_of_reach'].sum())} steps, "
              f"infeasible {int((~r['feasible']).sum())} steps")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
