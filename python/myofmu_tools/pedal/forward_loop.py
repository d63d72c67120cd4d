"""The leg moves and the pedal pushes back: myofmu's forward mode and ContactPedal.fmu in an
fmpy loop (issue 32, point 5), a settling leg and a re-simulated press; CSV and figures.

    .venv/bin/myofmu-pedal-forward [--out out/pedal_forward] [--scenario settle press]

How it differs from pedal.loop (DynamicPedal, the clutch loop): there the leg is inverse
(motion_input = 1, foot_load = 1): the pedal gives the foot its place, the leg chooses the
force by static optimisation. Here the leg is forward (``dynamics = 1``): the muscles'
excitations, gravity and the pedal's force move it; the leg gives the pedal its foot point's
position and velocity (``foot.position.*``, ``foot.velocity.*``), the pedal
(:mod:`myofmu_tools.pedal.contact_slave`) answers with the force on the foot (``foot.force.*``
at ``foot.point.*``). Every communication step: the leg's foot outputs (its state at t_k) go
to the pedal, the pedal's force at t_k (its pad state and the foot there: direct feedthrough,
no algebraic loop since the leg's foot outputs are states) goes to the leg, then both step
t_k -> t_k + h, the force held over the step.

Scenarios (the clutch setup of :mod:`myofmu_tools.pedal.clutch_motion` with the pelvis tilted
forward, SETUP: the forward mode has no seat, and the seated press's hip flexion is more than
the muscles can hold the thigh at; the pad at the rest point of the pedal path; subtalar and
mtp locked, LOCKED, in both modes; docs/forward_dynamics.md, "Two-way coupling with a pedal"):

settle  the right leg in the press's start posture, its foot on the pad, every excitation at
        a low tone (0.02), gravity: the relaxed leg sinks onto the spring pedal and comes to
        rest. Compliant tendons (``tendon = 1``): the relaxed leg is held by its passive
        fibers and tendons, the compliant model as OpenSim has it. A gripping pad (mu = 2)
        and OpenSim's coordinate-limit force (SETTLE_PEDAL, SETTLE_LEG).
press   the kinematic press (the inverse mode on the Python IK's joint angles,
        ``motion_input = 0``, no seat: the forward mode has none), with the foot load the
        pad exerts along that travel, gives activations a(t) (criterion 6, the static
        optimisation within activation dynamics); Thelen's first-order activation dynamics
        inverted over each step gives the excitations u(t) that reach them (clamped to
        [0.01, 1]); the forward mode re-simulates the press with them from the same start,
        the pedal pushing back. Joint angles and pedal travel are compared with the
        kinematic ones: open loop, nothing steers the leg back onto the kinematic path.

Writes into OUT: pedal_forward_<scenario>.csv (time, leg q/qd, foot, pedal, energy) and
pedal_forward_<scenario>.png.
"""
from __future__ import annotations

import argparse
import json
import math
import time as wall
from pathlib import Path

import numpy as np

from myofmu_tools.fmu.runner import LegFMU
from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal.contact import ContactParameters
from myofmu_tools.paths import DEFAULT_FMU, ROOT

FOOT_OUT = [f"foot.{k}.{a}" for k in ("position", "velocity") for a in "xyz"]
LOAD = [f"foot.{k}.{a}" for k in ("force", "point", "torque") for a in "xyz"]
PEDAL_RECORD = ["pedal.travel", "pedal.speed", "pedal.spring_force", "contact.normal_force",
                "contact.tangent_force", "contact.penetration", "contact.touching",
                "energy.work", "energy.stored", "energy.damped", "energy.stops",
                "energy.contact_damped", "energy.friction"]
LEG_Q = [f"leg.q.{c}" for c in cm.LEG]
LEG_QD = [f"leg.qd.{c}" for c in cm.LEG]
LEG_QDD = [f"leg.qdd.{c}" for c in cm.LEG]
TONE = 0.02
# The clutch setup with the pelvis tilted forward (0.3 rad, the seat's is -0.2 rad posterior):
# without a seat the hip flexors must hold the thigh up, and at the seated press's 116 deg of
# hip flexion they cannot (the static optimisation needs 55 N m of hip-flexion reserve with
# compliant tendons, 23 N m rigid, before the press starts); at 87 deg (71 deg at the end of
# the press) the muscles carry it all (reserves below 0.1 N m). The pedal is the same.
SETUP = cm.ClutchSetup(pelvis_tilt=0.3)
MODEL_JSON = ROOT / "data" / "gait2392_r.json"
# Locked in both modes, as OpenSim's gait2392 example models lock them (the press's IK keeps
# them at 0): the toes (a few grams of inertia about mtp, crossed by four muscles) and the
# subtalar roll are the leg's least determined coordinates, and open loop they are the first
# to run away (the toes by 14 deg within 50 ms of the press, the foot rolling over its
# subtalar axis by 0.75 s, when free).
LOCKED = ("subtalar_angle_r", "mtp_angle_r")


def locked_model(dest, locked=LOCKED, source=MODEL_JSON) -> Path:
    """gait2392_r's model data with ``locked`` coordinates locked at their default (0), written
    to the folder ``dest``: the FMU's ``model`` String parameter."""
    data = json.loads(Path(source).read_text())
    for c in data["coordinates"]:
        if c["name"] in locked:
            c["locked"] = True
    path = Path(dest) / "gait2392_r_locked.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))
    return path


def start_posture(setup: cm.ClutchSetup = SETUP) -> dict:
    """The press's start (t = 0): every coordinate's q, qd, qdd input (the IK's, at rest)."""
    st = cm.state_at(setup, 0.0)
    out = {f"q.{c}": st["q"][c] for c in cm.COORDS}
    out.update({f"qd.{c}": 0.0 for c in cm.COORDS})
    out.update({f"qdd.{c}": 0.0 for c in cm.COORDS})
    return out


def muscle_names(leg: LegFMU) -> list[str]:
    return [n[len("excitation."):] for n in leg.inputs if n.startswith("excitation.")]


def run_forward(leg_fmu, pedal_fmu, excitation, stop_time: float, dt: float = 0.001,
                tendon: int = 1, start: dict | None = None, pedal_parameters: dict | None = None,
                leg_parameters: dict | None = None, record_muscles: bool = False,
                rollback: tuple[float, float] | None = None,
                setup: cm.ClutchSetup = SETUP, model: str | None = None) -> dict:
    """Run the leg (forward mode) and the pedal in the loop; return the recorded rows.

    ``excitation(k, t) -> array`` of the muscles' excitations over step k (t = t_k), or a
    number for all of them. ``start``: the leg's q/qd inputs (default the press's start).
    Row k holds t_k and both FMUs' outputs at t_k (the leg's state there, the pedal's force
    on it), the last row the end of the last step. ``rollback = (t_a, t_b)``: both FMU states
    taken at t_a, the span run again from them at t_b; ``first`` and ``replay`` hold its rows.
    """
    n = int(round(stop_time / dt))
    start = dict(start_posture(setup) if start is None else start)
    reals = dict(cm.CONTACT_PARAMETERS)
    reals.update(leg_parameters or {})
    leg = LegFMU(leg_fmu, instance="leg", integers={"dynamics": 1, "tendon": tendon},
                 parameters=reals, initial_inputs=start,
                 strings={"model": str(model)} if model else None)
    pedal = None
    try:
        muscles = muscle_names(leg)
        if callable(excitation):
            u0 = np.asarray(excitation(0, 0.0), float)
        else:
            u0 = np.full(len(muscles), float(excitation))
        exc_refs = leg.refs([f"excitation.{m}" for m in muscles])
        leg.fmu.setReal(exc_refs, u0.tolist())
        foot0 = dict(zip(FOOT_OUT, leg.get(FOOT_OUT)))
        pedal = LegFMU(pedal_fmu, instance="pedal", parameters=pedal_parameters,
                       initial_inputs=foot0)
        foot_out, foot_in = leg.refs(FOOT_OUT), pedal.refs(FOOT_OUT)
        load_out, load_in = pedal.refs(LOAD), leg.refs(LOAD)
        leg_rec = LEG_Q + LEG_QD + LEG_QDD + FOOT_OUT
        if record_muscles:
            leg_rec += [f"muscle.{m}.activation" for m in muscles]
            leg_rec += [f"muscle.{m}.force" for m in muscles]
        lrefs, prefs = leg.refs(leg_rec), pedal.refs(PEDAL_RECORD)
        rows = np.zeros((n + 1, 1 + len(leg_rec) + len(LOAD) + len(PEDAL_RECORD)))

        def exchange(k: int) -> None:
            foot = leg.fmu.getReal(foot_out)
            pedal.fmu.setReal(foot_in, foot)
            load = pedal.fmu.getReal(load_out)
            leg.fmu.setReal(load_in, load)
            rows[k] = [k * dt] + list(leg.fmu.getReal(lrefs)) + list(load) + list(
                pedal.fmu.getReal(prefs))

        def step(k: int) -> None:
            t = k * dt
            exchange(k)
            u = excitation(k, t) if callable(excitation) else u0
            leg.fmu.setReal(exc_refs, np.asarray(u, float).tolist())
            leg.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
            pedal.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)

        out: dict = {}
        if rollback is None:
            for k in range(n):
                step(k)
        else:
            ka, kb = (int(round(x / dt)) for x in rollback)
            for k in range(ka):
                step(k)
            states = (leg.fmu.getFMUstate(), pedal.fmu.getFMUstate())
            for k in range(ka, kb):
                step(k)
            out["first"] = rows[ka:kb].copy()
            leg.fmu.setFMUstate(states[0])
            pedal.fmu.setFMUstate(states[1])
            for k in range(ka, kb):
                step(k)
            out["replay"] = rows[ka:kb].copy()
            for k in range(kb, n):
                step(k)
            leg.fmu.freeFMUstate(states[0])
            pedal.fmu.freeFMUstate(states[1])
        exchange(n)
        names = ["time"] + leg_rec + LOAD + PEDAL_RECORD
        for j, name in enumerate(names):
            out[name] = rows[:, j]
        out["columns"] = names
        out["muscles"] = muscles
        return out
    finally:
        leg.close()
        if pedal is not None:
            pedal.close()


# --- energy ------------------------------------------------------------------------------
def foot_work(rec: dict) -> float:
    """The work of the foot on the pedal summed by the master: minus the pad's force on the
    foot at t_k (held over the step, as the leg takes it) times the foot point's
    displacement over the step (J)."""
    f = np.column_stack([rec[f"foot.force.{a}"] for a in "xyz"])
    p = np.column_stack([rec[f"foot.position.{a}"] for a in "xyz"])
    return float(-np.sum(f[:-1] * np.diff(p, axis=0)))


def energy_balance(rec: dict) -> dict:
    """The master's foot work against the pedal's ledger (stored + dissipated) (J)."""
    work = foot_work(rec)
    last = {k: float(rec[f"energy.{k}"][-1] - rec[f"energy.{k}"][0])
            for k in ("work", "stored", "damped", "stops", "contact_damped", "friction")}
    sink = last["stored"] + last["damped"] + last["stops"] + last["contact_damped"] + last[
        "friction"]
    scale = max(abs(work), abs(sink), 1e-12)
    return dict(last, master_work=work, sink=sink, relative_error=abs(work - sink) / scale,
                pedal_relative_error=abs(last["work"] - sink) / scale)


# --- the settle ----------------------------------------------------------------------------
# The relaxed leg has no seat under its thigh: the foot on the pad holds what the hip does not,
# mostly along the pad's face (the pad's normal is 15 deg below the horizontal), so friction
# carries more than the normal push at rest (1.4 times it, measured): at mu = 0.8 the foot
# slides down the pad and drops off it within 0.3 s. A gripping pad (a ribbed rubber pad
# and a sole that sticks): mu = 2. And the knee straightens to its range's end: OpenSim's
# CoordinateLimitForce at 20 N m/deg (the FMU's limit_force, off by default) holds it there.
SETTLE_PEDAL = {"friction": 2.0}
SETTLE_LEG = {"limit_force.stiffness": 20.0 * 180.0 / math.pi}


def settle(leg_fmu, pedal_fmu, stop_time: float = 2.0, dt: float = 0.001, tone: float = TONE,
           tendon: int = 1, pedal_parameters: dict | None = None,
           leg_parameters: dict | None = None, **kw) -> dict:
    """The relaxed leg on the pedal: every excitation ``tone``, from the press's start, the
    gripping pad and the limit force of SETTLE_PEDAL, SETTLE_LEG (``pedal_parameters``,
    ``leg_parameters`` add to or override them)."""
    pp = dict(SETTLE_PEDAL, **(pedal_parameters or {}))
    lp = dict(SETTLE_LEG, **(leg_parameters or {}))
    return run_forward(leg_fmu, pedal_fmu, tone, stop_time, dt, tendon=tendon,
                       pedal_parameters=pp, leg_parameters=lp, **kw)


def foot_speed(rec: dict) -> np.ndarray:
    return np.sqrt(sum(rec[f"foot.velocity.{a}"] ** 2 for a in "xyz"))


def settling_time(rec: dict, speed: float = 1e-3) -> float:
    """The last time the foot moved faster than ``speed`` (m/s) or a joint faster than 10x
    that (rad/s)."""
    qd = np.max(np.abs(np.column_stack([rec[k] for k in LEG_QD])), axis=1)
    moving = (foot_speed(rec) > speed) | (qd > 10 * speed)
    idx = np.nonzero(moving)[0]
    return float(rec["time"][idx[-1] + 1]) if len(idx) and idx[-1] + 1 < len(rec["time"]) else (
        0.0 if not len(idx) else math.inf)


# --- the press -----------------------------------------------------------------------------
def pad_force_along(setup: cm.ClutchSetup, pad, s, sd, sdd) -> np.ndarray:
    """The force the pad exerts on a foot that moves it along ``s(t)`` (N, ground, rows):
    its mass, return spring, damping and stops (the contact's compression left out, the foot
    on the face)."""
    p = pad
    push = [p.mass * a + p.spring_force(x) + p.damping * v - p.stop_force(x, v)
            for x, v, a in zip(s, sd, sdd)]
    return -np.outer(push, setup.direction)


def kinematic_press(leg_fmu, setup: cm.ClutchSetup = SETUP, dt: float = 0.001,
                    stop_time: float | None = None, tendon: int = 1, criterion: int = 6,
                    pad=None, model: str | None = None) -> dict:
    """The inverse mode on the Python IK's press (motion_input = 0, no seat): the motion,
    the FMU's activations and forces, and the foot load (the pad's force along the travel)."""
    from myofmu_tools.pedal.dynamics import PedalParameters

    pad = pad or PedalParameters()
    motion = cm.generate(setup, dt=dt)
    if stop_time is not None:
        keep = motion["time"] <= stop_time + 1e-12
        motion = {k: v[keep] for k, v in motion.items()}
    t = motion["time"]
    s = motion["pedal.travel"]
    sd = motion["pedal.speed"]
    sdd = np.array([setup.travel_at(float(x))[2] for x in t])
    force = pad_force_along(setup, pad, s, sd, sdd)
    table = {"time": t}
    table.update({n: motion[n] for n in cm.input_names()})
    for j, a in enumerate("xyz"):
        table[f"foot.force.{a}"] = force[:, j]
    reals = dict(cm.CONTACT_PARAMETERS)
    with LegFMU(leg_fmu, instance="inverse", initial_inputs={k: v[0] for k, v in table.items()
                                                             if k != "time"},
                integers={"tendon": tendon, "criterion": criterion},
                parameters=reals, strings={"model": str(model)} if model else None) as leg:
        muscles = muscle_names(leg)
        outputs = ([f"muscle.{m}.activation" for m in muscles]
                   + [f"muscle.{m}.force" for m in muscles]
                   + [f"reserve.{c}" for c in cm.LEG] + FOOT_OUT + LEG_Q)
        res = leg.run(table, outputs)
    res["muscles"] = muscles
    res["pedal.travel"] = s
    res["motion"] = motion
    res["table"] = table
    return res


def time_constants(muscles, model_json=MODEL_JSON) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each muscle's activation and deactivation time constants and minimum activation (the
    model's Thelen2003Muscle parameters)."""
    data = json.loads(Path(model_json).read_text())
    by = {m["name"]: m["params"] for m in data["muscles"]}
    ta = np.array([by[m]["activation_time_constant"] for m in muscles])
    td = np.array([by[m]["deactivation_time_constant"] for m in muscles])
    amin = np.array([by[m]["minimum_activation"] for m in muscles])
    return ta, td, amin


def activation_rate(a, u, ta, td, amin):
    """Thelen's first-order activation dynamics (OpenSim 4.6, src/muscle/curves.rs)."""
    a = np.clip(a, amin, 1.0)
    tau = np.where(u > a, ta * (0.5 + 1.5 * a), td / (0.5 + 1.5 * a))
    return (u - a) / tau


def _advance_activation(a, u, h, ta, td, amin, substeps: int = 8):
    dt = h / substeps
    for _ in range(substeps):
        k1 = activation_rate(a, u, ta, td, amin)
        k2 = activation_rate(a + 0.5 * dt * k1, u, ta, td, amin)
        k3 = activation_rate(a + 0.5 * dt * k2, u, ta, td, amin)
        k4 = activation_rate(a + dt * k3, u, ta, td, amin)
        a = a + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return a


def excitations_for(act: np.ndarray, dt: float, ta, td, amin, lo: float = 0.01,
                    hi: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The excitations, held over each step, that carry the activations ``act`` (rows: the
    grid) from each grid point to the next under Thelen's activation dynamics: per step and
    muscle the u in [lo, hi] whose activation after ``dt`` is the next one (bisection on the
    integrated dynamics, monotone in u), so clamped where none in [lo, hi] reaches it.
    Returns u (one row fewer than ``act``) and the unclamped first-order estimate
    ``a + tau da/dt`` (for reporting how far outside [lo, hi] the activations ask)."""
    n = act.shape[0] - 1
    u = np.zeros((n, act.shape[1]))
    est = np.zeros_like(u)
    for k in range(n):
        a0, a1 = act[k], act[k + 1]
        rate = (a1 - a0) / dt
        am = 0.5 * (a0 + a1)
        tau = np.where(rate > 0, ta * (0.5 + 1.5 * am), td / (0.5 + 1.5 * am))
        est[k] = am + tau * rate
        lo_u, hi_u = np.full_like(a0, lo), np.full_like(a0, hi)
        for _ in range(40):
            mid = 0.5 * (lo_u + hi_u)
            up = _advance_activation(a0, mid, dt, ta, td, amin) < a1
            lo_u = np.where(up, mid, lo_u)
            hi_u = np.where(up, hi_u, mid)
        u[k] = 0.5 * (lo_u + hi_u)
    return u, est


def press(leg_fmu, pedal_fmu, dt: float = 0.001, stop_time: float = 1.0, tendon: int = 1,
          criterion: int = 6, pedal_parameters: dict | None = None,
          setup: cm.ClutchSetup = SETUP, model: str | None = None, **kw) -> dict:
    """The kinematic press, its activations turned into excitations, re-simulated forward
    with the pedal pushing back; the differences."""
    from myofmu_tools.pedal.dynamics import PedalParameters

    pp = PedalParameters(**{k: v for k, v in (pedal_parameters or {}).items()
                            if k in PedalParameters.__dataclass_fields__})
    kin = kinematic_press(leg_fmu, setup, dt, stop_time, tendon, criterion, pad=pp, model=model)
    muscles = kin["muscles"]
    act = np.column_stack([kin[f"muscle.{m}.activation"] for m in muscles])
    ta, td, amin = time_constants(muscles)
    u, est = excitations_for(act, dt, ta, td, amin)
    # The FMU starts the activations at the first step's excitations (issue 32, point 2), and
    # an activation at its excitation stays there: the first step holds the activation the
    # second grid point asks, so the forward run is off by |a_1 - a_0| at t = 0 only.
    u[0] = np.clip(act[1], 0.01, 1.0)
    params = press_pedal_parameters(setup, pedal_parameters)
    fwd = run_forward(leg_fmu, pedal_fmu, lambda k, t: u[min(k, len(u) - 1)],
                      stop_time, dt, tendon=tendon, pedal_parameters=params,
                      record_muscles=True, setup=setup, model=model, **kw)
    fwd["kinematic"] = kin
    fwd["excitation"] = u
    fwd["excitation_estimate"] = est
    fwd["comparison"] = compare(fwd, kin)
    return fwd


def press_pedal_parameters(setup: cm.ClutchSetup, extra: dict | None = None) -> dict:
    """The pad for the press: its face set back by the preload's compression of the contact,
    so that the IK's start (the foot on the pedal path's rest point) presses the pad with its
    preload at s = 0, the kinematic press's start; the foot free sideways
    (lateral_stiffness 0): the inverse run gave the foot no lateral force, and the planar IK
    lets the foot point drift 15 mm sideways over the travel."""
    c = ContactParameters()
    from myofmu_tools.pedal.dynamics import PedalParameters

    pre = PedalParameters().preload if not extra or "preload" not in extra else extra["preload"]
    k = c.normal_stiffness if not extra or "normal_stiffness" not in extra else extra[
        "normal_stiffness"]
    back = pre / k
    d = setup.direction
    out = {"pad.x": setup.pedal_rest[0] - back * d[0], "pad.y": setup.pedal_rest[1] - back * d[1],
           "pad.z": setup.pedal_z, "lateral_stiffness": 0.0}
    out.update(extra or {})
    return out


def compare(fwd: dict, kin: dict) -> dict:
    """Largest differences between the forward run and the kinematic press over the run."""
    n = min(len(fwd["time"]), len(kin["time"]))
    out = {}
    for c in cm.LEG:
        out[c] = float(np.max(np.abs(fwd[f"leg.q.{c}"][:n] - kin[f"leg.q.{c}"][:n])))
    d = cm.ClutchSetup().direction
    p = np.column_stack([fwd[f"foot.position.{a}"][:n] for a in "xyz"])
    pk = np.column_stack([kin[f"foot.position.{a}"][:n] for a in "xyz"])
    out["foot_position"] = float(np.max(np.linalg.norm(p - pk, axis=1)))
    out["foot_travel"] = float(np.max(np.abs((p - p[0]) @ d - (pk - pk[0]) @ d)))
    out["pedal_travel"] = float(np.max(np.abs(fwd["pedal.travel"][:n] - kin["pedal.travel"][:n])))
    out["end_pedal_travel"] = float(fwd["pedal.travel"][n - 1] - kin["pedal.travel"][n - 1])
    out["worst_joint"] = max(cm.IK_COORDS, key=lambda c: out[c])
    return out


# --- output ------------------------------------------------------------------------------
def write(rec: dict, path: Path) -> Path:
    from myofmu_tools.tables import write_csv

    cols = {k: rec[k] for k in rec["columns"]}
    kin = rec.get("kinematic")
    if kin is not None:
        n = len(rec["time"])
        for c in cm.IK_COORDS:
            cols[f"kinematic.q.{c}"] = kin[f"leg.q.{c}"][:n]
        cols["kinematic.pedal.travel"] = kin["pedal.travel"][:n]
    return write_csv(path, cols)


def plot(rec: dict, path: Path, title: str) -> Path:
    from myofmu_tools.plotting import pyplot, save

    plt = pyplot()
    t = rec["time"]
    kin = rec.get("kinematic")
    fig, ax = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    a = ax[0, 0]
    for c in cm.IK_COORDS + ["hip_adduction_r", "hip_rotation_r"]:
        line, = a.plot(t, np.degrees(rec[f"leg.q.{c}"]), label=c)
        if kin is not None and c in cm.IK_COORDS:
            a.plot(kin["time"], np.degrees(kin[f"leg.q.{c}"]), "--", color=line.get_color(),
                   lw=1)
    a.set_ylabel("joint angle (deg)")
    a.set_title("joint angles" + (" (dashed: the kinematic press)" if kin is not None else ""))
    a.legend(fontsize=8)
    a = ax[0, 1]
    a.plot(t, 1e3 * rec["pedal.travel"], label="pad travel (forward)")
    if kin is not None:
        a.plot(kin["time"], 1e3 * kin["pedal.travel"], "k--", lw=1, label="kinematic press")
    a.set_ylabel("travel (mm)")
    a.set_title("pedal travel")
    a.legend(fontsize=8)
    a = ax[1, 0]
    a.plot(t, rec["contact.normal_force"], label="normal (pad on foot)")
    a.plot(t, rec["contact.tangent_force"], label="tangential (friction)")
    a.plot(t, rec["pedal.spring_force"], label="return spring")
    a.set_ylabel("force (N)")
    a.set_xlabel("time (s)")
    a.set_title("contact and spring forces")
    a.legend(fontsize=8)
    a = ax[1, 1]
    if kin is None:
        a.semilogy(t, np.maximum(foot_speed(rec), 1e-9), label="foot speed (m/s)")
        qd = np.max(np.abs(np.column_stack([rec[k] for k in LEG_QD])), axis=1)
        a.semilogy(t, np.maximum(qd, 1e-9), label="largest joint speed (rad/s)")
        a.set_title("speeds: coming to rest")
    else:
        n = min(len(t), len(kin["time"]))
        for c in cm.IK_COORDS + ["hip_adduction_r", "hip_rotation_r"]:
            a.plot(t[:n], np.degrees(rec[f"leg.q.{c}"][:n] - kin[f"leg.q.{c}"][:n]), label=c)
        a.set_ylabel("forward - kinematic (deg)")
        a.set_title("joint angle differences (open loop)")
        a.axhline(0, color="0.7", lw=0.5)
    a.set_xlabel("time (s)")
    a.legend(fontsize=8)
    fig.suptitle(title)
    return save(fig, path, say=False) or path


def settle_summary(rec: dict) -> str:
    e = energy_balance(rec)
    end = {c: math.degrees(rec[f"leg.q.{c}"][-1]) for c in cm.IK_COORDS}
    start = {c: math.degrees(rec[f"leg.q.{c}"][0]) for c in cm.IK_COORDS}
    lines = [
        f"settle: {rec['time'][-1]:.2f} s, settling time (foot < 1 mm/s, joints < 0.01 rad/s) "
        f"{settling_time(rec):.3f} s",
        f"  end: pad travel {1e3 * rec['pedal.travel'][-1]:.2f} mm, normal force "
        f"{rec['contact.normal_force'][-1]:.1f} N, tangential {rec['contact.tangent_force'][-1]:.1f} N, "
        f"spring {rec['pedal.spring_force'][-1]:.1f} N, foot speed {foot_speed(rec)[-1]:.2e} m/s",
        "  joints: " + ", ".join(f"{c} {start[c]:.1f} -> {end[c]:.1f} deg" for c in end),
        f"  energy: foot work {e['master_work']:.4f} J (pedal's own {e['work']:.4f} J), stored "
        f"{e['stored']:.4f} J, dissipated {e['sink'] - e['stored']:.4f} J; mismatch "
        f"{100 * e['relative_error']:.3f} %",
    ]
    return "\n".join(lines)


def press_summary(rec: dict) -> str:
    c = rec["comparison"]
    est = rec["excitation_estimate"]
    lines = [
        f"press: {rec['time'][-1]:.2f} s; excitations asked by the activations "
        f"{est.min():.3f} .. {est.max():.3f} (clamped to [0.01, 1])",
        "  largest |forward - kinematic|: " + ", ".join(
            f"{k} {math.degrees(c[k]):.3f} deg" for k in cm.IK_COORDS + ["hip_adduction_r",
                                                                         "hip_rotation_r"]),
        f"  pedal travel {1e3 * c['pedal_travel']:.2f} mm (at the end {1e3 * c['end_pedal_travel']:+.2f}"
        f" mm), foot point {1e3 * c['foot_position']:.2f} mm, foot travel {1e3 * c['foot_travel']:.2f} mm",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0].replace("\n", " "))
    ap.add_argument("--fmu", default=str(DEFAULT_FMU), help="the leg FMU (default %(default)s)")
    ap.add_argument("--pedal", help="ContactPedal.fmu (default: built into OUT)")
    ap.add_argument("--out", default=str(ROOT / "out" / "pedal_forward"),
                    help="folder for the CSV files and figures (default out/pedal_forward)")
    ap.add_argument("--scenario", nargs="+", choices=("settle", "press"),
                    default=["settle", "press"])
    ap.add_argument("--dt", type=float, default=0.001)
    ap.add_argument("--settle-time", type=float, default=2.0)
    ap.add_argument("--press-time", type=float, default=1.0)
    ap.add_argument("--tendon", type=int, choices=(0, 1), default=1)
    ap.add_argument("--criterion", type=int, default=6)
    a = ap.parse_args(argv)
    out = Path(a.out)
    pedal = a.pedal
    if pedal is None:
        from myofmu_tools.pedal.build import build_contact_pedal_fmu
        pedal = build_contact_pedal_fmu(out)
    model = str(locked_model(out))
    if "settle" in a.scenario:
        t0 = wall.perf_counter()
        rec = settle(a.fmu, pedal, a.settle_time, a.dt, tendon=a.tendon, model=model)
        print(settle_summary(rec) + f"\n  ({wall.perf_counter() - t0:.1f} s wall)")
        print("wrote", write(rec, out / "pedal_forward_settle.csv"))
        print("wrote", plot(rec, out / "pedal_forward_settle.png",
                            "relaxed leg settling on the clutch pedal (forward mode, two-way)"))
    if "press" in a.scenario:
        t0 = wall.perf_counter()
        rec = press(a.fmu, pedal, a.dt, a.press_time, a.tendon, a.criterion, model=model)
        print(press_summary(rec) + f"\n  ({wall.perf_counter() - t0:.1f} s wall)")
        print("wrote", write(rec, out / "pedal_forward_press.csv"))
        print("wrote", plot(rec, out / "pedal_forward_press.png",
                            "the kinematic press re-simulated from its activations (forward mode)"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
