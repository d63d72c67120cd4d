"""The closed loop: the leg pushes, the pedal moves, the leg follows (issue 13, part 4).

Two FMUs: myofmu (motion_input = 1: it takes the pad's contact point and the foot's pitch;
foot_load = 1: it chooses its foot force for the normal force the driver demands) and the
DynamicPedal FMU (myofmu_tools.pedal.dynamic_slave: pad mass, progressive return spring,
damping, travel stops). The driver's demand N(t), the newtons the foot presses along the pad
normal, is the scenario (:class:`Demand`: press, hold, release, rest, repeated).

    pedal  contact.* (12), pad.normal.* (3)   ->  leg inputs       (where the pad is)
    master N(t)                               ->  leg pad.normal_force
    leg    foot.applied_force.* (3)           ->  pedal inputs     (how hard the foot pushes)

Two masters run the pair:

* :func:`run_fmpy_loop`, a Gauss-Seidel loop over fmpy's FMU2Slave: at each communication point
  the leg answers the pedal's present state and the pedal integrates the step under the leg's
  force (held over the step). It can roll both FMUs back with fmi2Get/SetFMUstate
  (``rollback``) and replay.
* :func:`myofmu_tools.pedal.cosim.run_libcosim_loop`, libcosim's fixed-step (Jacobi) master
  with an override manipulator for N(t): each FMU sees the other's outputs one step late
  (pedal.cosim's one libcosim master, which also runs the spring pedal's open loop).

The checks (tests/python/test_pedal_loop.py): the work the foot does on the pad, summed by the
master from the leg's force and the pad's travel, equals what the pedal stored (spring, stops,
motion) plus what it dissipated, within 1%; the foot stays on the pad within the foot-contact
tolerance; a rollback replays bit for bit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.fmu.runner import LegFMU

# The pedal's outputs the leg takes.
PAD_OUTPUTS = list(cm.contact_at(cm.ClutchSetup(), 0.0)) + [f"pad.normal.{a}" for a in "xyz"]
FORCE = [f"foot.applied_force.{a}" for a in "xyz"]
MAIN_MUSCLES = ("vas_int", "rect_fem", "soleus", "med_gas", "glut_max1", "tib_ant")


def leg_record(side: str = "r") -> list[str]:
    """The leg outputs recorded in the loop, for a leg of this side."""
    return FORCE + [
        "foot.applied_force_angle", "foot.applied_force_lateral", "pad.max_normal_force",
        "pad.demand", "seat.normal_force", "contact.position_error", "contact.pitch_error",
    ] + [f"leg.q.{c[:-1]}{side}" for c in cm.LEG] + [
        f"muscle.{m}_{side}.activation" for m in MAIN_MUSCLES]


LEG_RECORD = leg_record("r")
PEDAL_RECORD = ["pedal.travel", "pedal.speed", "pedal.spring_force", "pedal.push",
                "energy.work", "energy.stored", "energy.damped", "energy.stops"]


@dataclass
class Demand:
    """The driver's normal force on the pad over time: ``presses`` cycles of a press (a
    minimum-jerk rise from ``rest_force`` to ``peak`` in ``press``), a hold, a release (the
    same fall in ``release``) and a rest, starting after ``lead``."""

    peak: float = 200.0        # N: more than the spring at the floor (187.5 N): pressed home
    rest_force: float = 30.0   # N: the foot resting on the pad, as hard as the spring's preload
    lead: float = 0.2          # s
    press: float = 0.6         # s
    hold: float = 2.0          # s
    release: float = 0.6       # s
    rest: float = 3.0          # s
    presses: int = 1

    @property
    def period(self) -> float:
        return self.press + self.hold + self.release + self.rest

    @property
    def end_time(self) -> float:
        return self.lead + self.presses * self.period

    def starts(self) -> list[tuple[float, float]]:
        """Each press: when it starts and how long it is held (s)."""
        return [(self.lead + i * self.period, self.hold) for i in range(self.presses)]

    def steady(self, t0: float, t1: float) -> bool:
        """Whether the demand is constant over [t0, t1] (within one hold or one rest)."""
        return _steady(self.starts(), self.press, self.release, t0, t1)

    def __call__(self, t: float) -> float:
        u = t - self.lead
        if u < 0.0 or u >= self.presses * self.period:
            return self.rest_force
        u = u % self.period
        span = self.peak - self.rest_force
        if u < self.press:
            return self.rest_force + span * cm.min_jerk(u / self.press)[0]
        u -= self.press
        if u < self.hold:
            return self.peak
        u -= self.hold
        if u < self.release:
            return self.peak - span * cm.min_jerk(u / self.release)[0]
        return self.rest_force


def _steady(starts, press: float, release: float, t0: float, t1: float) -> bool:
    """No press or release of ``starts`` (start, hold) overlaps [t0, t1]."""
    return all(t1 <= a or t0 >= a + press + hold + release or a + press <= t0 <= t1 <= a + press + hold
               for a, hold in starts)


@dataclass
class Presses:
    """A demand of presses at given times, each with its own hold: ``events`` (start, hold)
    in seconds, in time order; the same minimum-jerk press and release as :class:`Demand`,
    ``rest_force`` between them, until ``end``."""

    events: tuple
    end: float
    peak: float = 200.0
    rest_force: float = 30.0
    press: float = 0.6
    release: float = 0.6

    @property
    def presses(self) -> int:
        return len(self.events)

    @property
    def end_time(self) -> float:
        return self.end

    def starts(self) -> list[tuple[float, float]]:
        return list(self.events)

    def steady(self, t0: float, t1: float) -> bool:
        return _steady(self.events, self.press, self.release, t0, t1)

    def __call__(self, t: float) -> float:
        span = self.peak - self.rest_force
        for a, hold in self.events:
            u = t - a
            if u < 0.0:
                break
            if u < self.press:
                return self.rest_force + span * cm.min_jerk(u / self.press)[0]
            u -= self.press
            if u < hold:
                return self.peak
            u -= hold
            if u < self.release:
                return self.peak - span * cm.min_jerk(u / self.release)[0]
        return self.rest_force


def communication_points(demand, stop_time: float, dt: float, coarse: float | None = None,
                         settle: float = 0.3) -> np.ndarray:
    """The master's communication points: every ``dt``, and every ``coarse`` (a multiple of
    dt) where the demand is steady from ``settle`` before to ``settle`` after the step (the
    pad at a stop, the leg at rest or holding): the long holds and rests of a drive cost
    steps of ``coarse``, every press and release is stepped at ``dt``."""
    n = int(round(stop_time / dt))
    if coarse is None:
        return np.arange(n) * dt
    k = max(1, int(round(coarse / dt)))
    points, m = [], 0
    while m < n:
        points.append(m * dt)
        t = m * dt
        m += k if m + k <= n and demand.steady(t - settle, t + k * dt + settle) else 1
    return np.array(points)


def leg_start(criterion: int = 2, fatigue_model: int = 0,
              polygon: bool = False) -> tuple[dict, dict]:
    """The leg's Integer and Real start values in the loop: foot contact, the foot's force
    chosen by minimal muscular activity (criterion 2, the pedal-force study's eq. 10), the
    pedal's pad point on the foot, a seat cushion, the pelvis on the seat."""
    integers = {"motion_input": 1, "foot_load": 1, "criterion": criterion,
                "fatigue_model": fatigue_model, "capacity_polygon": int(polygon)}
    reals = dict(cm.CONTACT_PARAMETERS, **{"seat.max_force": cm.SEAT_MAX_FORCE})
    reals.update({f"q.{c}": v for c, v in cm.ClutchSetup().pelvis().items()})
    return integers, reals


def run_fmpy_loop(leg_fmu, pedal_fmu, demand: Demand | None = None, dt: float = 0.002,
                  stop_time: float | None = None, criterion: int = 2, fatigue_model: int = 0,
                  leg_record=LEG_RECORD, pedal_record=PEDAL_RECORD,
                  rollback: tuple[float, float] | None = None, polygon: bool = False,
                  pedal_z: float | None = None, progress=None,
                  coarse: float | None = None) -> dict:
    """Run the pair in a Gauss-Seidel fmpy loop; return recorded arrays per communication point.

    Row k holds the time t_k, the demand, the leg's outputs of t_k and the pedal's state at t_k
    (before its step). ``rollback = (t_a, t_b)``: at t_a both FMU states are taken; at t_b the
    pair is set back to them and runs t_a..t_b again; the rerun's rows are returned under
    ``replay`` (and the first run's rows of that span under ``first``) for comparison.
    ``pedal_z``: the pedal's plane (the DynamicPedal parameter; negative for a left foot).
    ``progress(k, n)`` is called every 500 steps. ``coarse``: steps of that length where the
    demand is steady (:func:`communication_points`; not with ``rollback``).
    """
    demand = demand or Demand()
    stop_time = demand.end_time if stop_time is None else stop_time
    points = communication_points(demand, stop_time, dt, None if rollback else coarse)
    n = len(points)
    pedal = LegFMU(pedal_fmu, instance="pedal",
                   parameters=None if pedal_z is None else {"pedal_z": pedal_z})
    integers, reals = leg_start(criterion, fatigue_model, polygon)
    start = dict(zip(PAD_OUTPUTS, pedal.get(PAD_OUTPUTS)))
    start["pad.normal_force"] = demand(0.0)
    leg = LegFMU(leg_fmu, instance="leg", integers=integers, parameters=reals,
                 initial_inputs=start)
    try:
        pad_in = leg.refs(PAD_OUTPUTS + ["pad.normal_force"])
        pad_out = pedal.refs(PAD_OUTPUTS)
        force_out, force_in = leg.refs(FORCE), pedal.refs(FORCE)
        lrefs, prefs = leg.refs(leg_record), pedal.refs(pedal_record)
        rows = np.zeros((n, 2 + len(leg_record) + len(pedal_record)))

        def step(k: int) -> None:
            t = points[k]
            h = (points[k + 1] if k + 1 < n else stop_time) - t
            pad = pedal.fmu.getReal(pad_out)
            precord = pedal.fmu.getReal(prefs)
            leg.fmu.setReal(pad_in, list(pad) + [demand(t)])
            # fmpy raises on fmi2Error and fmi2Fatal.
            leg.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            force = leg.fmu.getReal(force_out)
            pedal.fmu.setReal(force_in, force)
            pedal.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            rows[k] = [t, demand(t)] + list(leg.fmu.getReal(lrefs)) + list(precord)
            if progress is not None and k % 500 == 0:
                progress(k, n)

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
        names = ["time", "demand"] + [f"leg.{k}" for k in leg_record] + [
            f"pedal.{k}" for k in pedal_record]
        for j, name in enumerate(names):
            out[name] = rows[:, j]
        out["columns"] = names
        return out
    finally:
        leg.close()
        pedal.close()


def foot_work(rec: dict, setup: cm.ClutchSetup | None = None) -> float:
    """The work of the foot on the pad summed by the master: the leg's force at t_k (held over
    the step, as the pedal takes it) along the travel direction, times the pad's travel over
    the step (J)."""
    d = (setup or cm.ClutchSetup()).direction
    push = sum(rec[f"leg.{f}"] * d[j] for j, f in enumerate(FORCE))
    s = rec["pedal.pedal.travel"]
    return float(np.sum(push[:-1] * np.diff(s)))


def energy_balance(rec: dict) -> dict:
    """The master's foot work against the pedal's ledger over the recorded rows (J)."""
    work = foot_work(rec)
    stored = rec["pedal.energy.stored"][-1] - rec["pedal.energy.stored"][0]
    damped = rec["pedal.energy.damped"][-1] - rec["pedal.energy.damped"][0]
    stops = rec["pedal.energy.stops"][-1] - rec["pedal.energy.stops"][0]
    sink = stored + damped + stops
    return {"work": work, "stored": float(stored), "damped": float(damped),
            "stops": float(stops), "relative_error": abs(work - sink) / max(abs(sink), 1e-12)}


def main(argv: list[str] | None = None) -> int:
    """Run the loop once and save the record (``--out run.npz``): the libcosim master runs
    this way in a process of its own in the tests (libcosim's and lxml's copies of libxml2
    can corrupt the heap at the exit of a process that loaded both; seen 1 run in 3)."""
    import argparse
    from myofmu_tools.paths import DEFAULT_FMU

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=str(DEFAULT_FMU))
    ap.add_argument("--pedal", required=True, help="DynamicPedal.fmu (myofmu_tools.pedal.build)")
    ap.add_argument("--master", choices=("fmpy", "libcosim"), default="fmpy")
    ap.add_argument("--dt", type=float, default=0.002)
    ap.add_argument("--presses", type=int, default=1)
    ap.add_argument("--hold", type=float, default=Demand.hold)
    ap.add_argument("--rest", type=float, default=Demand.rest)
    ap.add_argument("--out", help="save the record here (.npz)")
    a = ap.parse_args(argv)
    demand = Demand(presses=a.presses, hold=a.hold, rest=a.rest)
    if a.master == "fmpy":
        run = run_fmpy_loop
    else:
        from myofmu_tools.pedal.cosim import run_libcosim_loop as run
    rec = run(a.fmu, a.pedal, demand, dt=a.dt)
    print(summary(rec))
    if a.out:
        arrays = {k: v for k, v in rec.items() if isinstance(v, np.ndarray)}
        arrays["ok"] = np.asarray(bool(rec.get("ok", True)))
        np.savez(a.out, **arrays)
    return 0 if rec.get("ok", True) else 1


def summary(rec: dict) -> str:
    """A few lines on a run: travel, forces, the energy ledger, the contact error."""
    e = energy_balance(rec)
    lines = [
        f"pedal travel max {1e3 * rec['pedal.pedal.travel'].max():.2f} mm, spring force max "
        f"{rec['pedal.pedal.spring_force'].max():.1f} N",
        f"demand max {rec['demand'].max():.1f} N = {100 * rec['leg.pad.demand'].max():.1f} % of "
        f"the leg's maximum (min {rec['leg.pad.max_normal_force'].min():.0f} N)",
        f"foot work {e['work']:.4f} J: stored {e['stored']:.4f} J, damped {e['damped']:.4f} J, "
        f"stops {e['stops']:.4f} J; mismatch {100 * e['relative_error']:.4f} %",
        f"contact error max {rec['leg.contact.position_error'].max():.2e} m",
    ]
    ok = all(math.isfinite(v) for v in e.values())
    return "\n".join(lines) + ("" if ok else "\nNON-FINITE ENERGY")


if __name__ == "__main__":
    raise SystemExit(main())
