"""A clutch pedal the foot rests on and pushes, for a leg that moves (the FMU's forward mode).

How it differs from :mod:`myofmu_tools.pedal.dynamics` (the pad DynamicPedal moves): there the
leg is kinematic, the foot stays on the pad by construction and the leg hands the pedal its
force. Here the leg moves under its muscles (``dynamics = 1``) and gives the pedal the foot's
position and velocity; the pedal answers with the force on the foot. The pad is the same
mechanism (:class:`~myofmu_tools.pedal.dynamics.Pedal`: mass, progressive return spring with
preload, damping, rest and floor stops), moving along the clutch's travel direction ``d``
(``ClutchSetup.direction``, 15 deg below the horizontal); what is new is the contact that
holds the foot on it:

* **normal** (along ``d``): the foot's penetration into the pad face ``delta = (p - P(s)).d``
  (``P(s) = P0 + s d`` the pad point, ``P0`` its rest point) pushes with
  ``N = max(0, k_n delta + c_n delta')``: unilateral, a stiff damped spring (a shoe sole);
* **tangential** (the pad's face: its sagittal tangent ``t1 = z x d`` and the lateral ``z``):
  a stiff spring-damper ``T = -K (u - a) - C u'`` from the anchor ``a``, the pad point where
  the foot touched (``u`` the foot's coordinates on the face): static friction. Its elastic
  part is capped by Coulomb's ``mu N``: beyond it the anchor slides with the foot (a return
  mapping after every substep: the anchor moves just enough that ``|K (u - a)| = mu N``; the
  elastic energy this removes is the friction loss), and the whole tangential force by
  ``mu N``. The lateral stiffness is a parameter of its own (0: a pad that lets the foot slide
  sideways freely, as an inverse-mode run that gave the foot no lateral force assumed).

Why the cap is acceptable for the leg's integrator: the master holds the pedal's force over a
communication step (a zero-order hold), so the leg's error-controlled integrator never sees
the kinks of ``max`` or of the cap inside a step; only the pedal's own substeps do, and RK4 on
a Lipschitz right-hand side converges through them (first order at the kink).

Over a communication step the foot moves as the inputs say at its start: ``p(t) = p_k + v_k
(t - t_k)`` (the leg's state outputs: position and velocity of its foot point). The pad's
state ``(s, s', a)`` and its energy ledger are integrated by classical RK4 in substeps of at
most ``substep``; the ledger

    work of the foot on the pedal = pad kinetic + return spring + stop springs
                                    + contact springs (normal, tangential)
                                    + damping (return, stops, contact) + friction

closes to RK4's error over the pedal's own (extrapolated) foot path. Pure Python (math
only): the FMU slave (:mod:`myofmu_tools.pedal.contact_slave`) and the tests share it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from myofmu_tools.pedal.dynamics import Pedal, PedalParameters


@dataclass
class ContactParameters:
    # Where the pad face is at rest (s = 0) and how it moves: the clutch setup's pedal point
    # (ClutchSetup.pedal_rest, pedal_z) and travel direction (pedal_angle_deg).
    x: float = 0.70
    y: float = 0.05
    z: float = 0.1004
    angle_deg: float = -15.0
    # The contact: a shoe sole on a rubber pad.
    normal_stiffness: float = 1.0e5     # N/m: 1 mm under 100 N
    normal_damping: float = 400.0       # N s/m
    tangent_stiffness: float = 1.0e5    # N/m, along the face in the sagittal plane
    lateral_stiffness: float = 1.0e5    # N/m, along the face sideways (0: free)
    tangent_damping: float = 400.0      # N s/m (both tangents; 0 lateral where free)
    friction: float = 0.8               # Coulomb mu, rubber sole on a rubber pad
    substep: float = 1.0e-4             # s, largest RK4 substep
    pedal: PedalParameters = field(default_factory=PedalParameters)

    @property
    def direction(self) -> tuple[float, float, float]:
        a = math.radians(self.angle_deg)
        return (math.cos(a), math.sin(a), 0.0)

    @property
    def tangents(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        d = self.direction
        return (-d[1], d[0], 0.0), (0.0, 0.0, 1.0)


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


# The state: travel s, speed v, the anchor (a1, a2) on the pad face, whether the foot is on
# the pad, and the ledger: work of the foot, return-spring damping, stop losses, contact
# damping (normal and tangential), friction (the anchor's slides).
STATE = ("s", "v", "a1", "a2", "touching", "work", "damped", "stops", "contact_damped",
         "friction")


class PadContact:
    """The pad, the contact that holds the foot on it, and their energy ledger."""

    def __init__(self, params: ContactParameters | None = None):
        self.p = params or ContactParameters()
        self.pad = Pedal(self.p.pedal)
        self.d = self.p.direction
        self.t1, self.t2 = self.p.tangents
        self.origin = (self.p.x, self.p.y, self.p.z)

    # --- geometry ---------------------------------------------------------------------
    def face(self, s: float) -> tuple[float, float, float]:
        """The pad point at travel s (ground)."""
        return tuple(self.origin[i] + s * self.d[i] for i in range(3))

    def local(self, s: float, pos):
        """The foot's penetration and its coordinates on the face at travel s."""
        r = [pos[i] - self.origin[i] - s * self.d[i] for i in range(3)]
        return _dot(r, self.d), _dot(r, self.t1), _dot(r, self.t2)

    # --- forces -----------------------------------------------------------------------
    def forces(self, x: dict, pos, vel):
        """The contact at state ``x`` and the foot at ``pos``, ``vel``: the normal push N (on
        the pad along d), the tangential force on the foot (T1, T2), the penetration, the
        foot's face coordinates, their rates and the elastic tangential force (E1, E2)."""
        p = self.p
        delta, u1, u2 = self.local(x["s"], pos)
        ddelta = _dot(vel, self.d) - x["v"]
        du1, du2 = _dot(vel, self.t1), _dot(vel, self.t2)
        n = 0.0
        t1 = t2 = e1 = e2 = 0.0
        if delta > 0.0:
            n = max(0.0, p.normal_stiffness * delta + p.normal_damping * ddelta)
        if n > 0.0 and x["touching"]:
            e1 = -p.tangent_stiffness * (u1 - x["a1"])
            e2 = -p.lateral_stiffness * (u2 - x["a2"])
            lateral_damping = p.tangent_damping if p.lateral_stiffness > 0.0 else 0.0
            t1 = e1 - p.tangent_damping * du1
            t2 = e2 - lateral_damping * du2
            cap = p.friction * n
            mag = math.hypot(t1, t2)
            if mag > cap:
                t1, t2 = t1 * cap / mag, t2 * cap / mag
        return dict(n=n, t1=t1, t2=t2, delta=delta, u1=u1, u2=u2, ddelta=ddelta, du1=du1,
                    du2=du2, e1=e1, e2=e2)

    def force_on_foot(self, x: dict, pos, vel) -> tuple[list[float], dict]:
        """The force of the pad on the foot (ground, N) and the contact's terms."""
        c = self.forces(x, pos, vel)
        f = [-c["n"] * self.d[i] + c["t1"] * self.t1[i] + c["t2"] * self.t2[i]
             for i in range(3)]
        return f, c

    # --- state --------------------------------------------------------------------------
    def start(self, pos) -> dict:
        """The pad at rest with the foot at ``pos`` (at rest) on it: the travel where the
        foot's push, the stops and the return spring balance (the foot anchored where it is).
        A foot short of the pad face leaves the pad on its rest stop, untouched."""
        pp = self.pad.p
        x = dict.fromkeys(STATE, 0.0)
        delta0, u1, u2 = self.local(0.0, pos)
        x["a1"], x["a2"] = u1, u2

        def residual(s):
            delta = delta0 - s
            n = max(0.0, self.p.normal_stiffness * delta)
            return n - pp.spring_force(s) + pp.stop_force(s, 0.0)

        lo, hi = -1.0, pp.travel + 1.0   # residual(lo) > 0 > residual(hi)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if residual(mid) > 0.0:
                lo = mid
            else:
                hi = mid
        x["s"] = 0.5 * (lo + hi)
        x["touching"] = 1.0 if delta0 - x["s"] > 0.0 else 0.0
        return x

    def stored(self, x: dict, pos) -> float:
        """Pad kinetic, return and stop springs, contact springs (J; the return spring from
        s = 0)."""
        p = self.p
        delta, u1, u2 = self.local(x["s"], pos)
        e = self.pad.stored(_PadView(x))
        if delta > 0.0:
            e += 0.5 * p.normal_stiffness * delta * delta
        if x["touching"]:
            e += 0.5 * (p.tangent_stiffness * (u1 - x["a1"]) ** 2
                        + p.lateral_stiffness * (u2 - x["a2"]) ** 2)
        return e

    def dissipated(self, x: dict) -> float:
        return x["damped"] + x["stops"] + x["contact_damped"] + x["friction"]

    def _rates(self, x: dict, pos, vel):
        """d/dt of (s, v, work, damped, stops, contact_damped) with the anchor held."""
        pp = self.pad.p
        c = self.forces(x, pos, vel)
        s, v = x["s"], x["v"]
        stop = pp.stop_force(s, v)
        acc = (c["n"] - pp.spring_force(s) - pp.damping * v + stop) / pp.mass
        pen = pp.stop_penetration(s)
        stop_elastic = -pp.stop_stiffness * pen if pen != 0.0 else 0.0
        # The foot's power into the pedal: the pad's force on it is F, the foot moves at vel.
        f = [-c["n"] * self.d[i] + c["t1"] * self.t1[i] + c["t2"] * self.t2[i]
             for i in range(3)]
        work = -_dot(f, vel)
        kn = self.p.normal_stiffness
        # Contact dissipation: what the forces take beyond their springs' rates (the normal
        # clamp included: a face leaving faster than its spring relaxes loses that energy).
        normal = (c["n"] - (kn * c["delta"] if c["delta"] > 0.0 else 0.0)) * c["ddelta"]
        tangential = -((c["t1"] - c["e1"]) * c["du1"] + (c["t2"] - c["e2"]) * c["du2"])
        return (v, acc, work, pp.damping * v * v, -(stop - stop_elastic) * v,
                normal + tangential)

    def _slide(self, x: dict, pos, vel) -> None:
        """The anchor after a substep: on the foot when it is off the pad; moved back to the
        friction cone when the elastic force exceeds mu N (its energy drop is friction)."""
        p = self.p
        c = self.forces(dict(x, touching=1.0), pos, vel)
        if c["n"] <= 0.0:
            if x["touching"]:   # what the tangential spring still held is lost with the grip
                x["friction"] += self._tangential_energy(x, c)
            x["touching"] = 0.0
            x["a1"], x["a2"] = c["u1"], c["u2"]
            return
        if not x["touching"]:
            x["touching"] = 1.0
            x["a1"], x["a2"] = c["u1"], c["u2"]
            return
        e1, e2 = c["e1"], c["e2"]
        mag = math.hypot(e1, e2)
        cap = p.friction * c["n"]
        if mag > cap:
            k = cap / mag
            before = self._tangential_energy(x, c)
            # the anchor moves so that the elastic force is scaled to the cap
            if p.tangent_stiffness > 0.0:
                x["a1"] = c["u1"] + k * (x["a1"] - c["u1"])
            if p.lateral_stiffness > 0.0:
                x["a2"] = c["u2"] + k * (x["a2"] - c["u2"])
            x["friction"] += before - self._tangential_energy(x, c)
        if p.lateral_stiffness <= 0.0:
            x["a2"] = c["u2"]

    def _tangential_energy(self, x, c) -> float:
        p = self.p
        return 0.5 * (p.tangent_stiffness * (c["u1"] - x["a1"]) ** 2
                      + p.lateral_stiffness * (c["u2"] - x["a2"]) ** 2)

    def advance(self, x: dict, pos, vel, h: float) -> dict:
        """The state after ``h`` with the foot at ``pos + vel t`` (its velocity held)."""
        n = max(1, math.ceil(h / self.p.substep - 1e-9))
        dt = h / n
        y = dict(x)
        keys = ("s", "v", "work", "damped", "stops", "contact_damped")
        p0 = list(pos)
        for k in range(n):
            t0 = k * dt

            def at(tau, yy):
                q = [p0[i] + vel[i] * tau for i in range(3)]
                return self._rates(yy, q, vel)

            def shifted(base, rates, f):
                z = dict(base)
                for i, key in enumerate(keys):
                    z[key] = base[key] + f * rates[i]
                return z

            k1 = at(t0, y)
            k2 = at(t0 + 0.5 * dt, shifted(y, k1, 0.5 * dt))
            k3 = at(t0 + 0.5 * dt, shifted(y, k2, 0.5 * dt))
            k4 = at(t0 + dt, shifted(y, k3, dt))
            for i, key in enumerate(keys):
                y[key] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
            self._slide(y, [p0[i] + vel[i] * (t0 + dt) for i in range(3)], vel)
        return y


class _PadView:
    """The attributes Pedal.stored reads (s, v) of a contact state."""

    def __init__(self, x: dict):
        self.s, self.v = x["s"], x["v"]
