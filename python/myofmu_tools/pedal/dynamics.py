"""A clutch pedal with its own dynamics: the mechanism the leg pushes in the closed loop.

The pad moves along the clutch's straight travel line (``ClutchSetup.direction``, 15 deg
below the horizontal) and the foot rolls on it as in :mod:`myofmu_tools.pedal.clutch_motion`; the
travel ``s`` obeys

    m s'' = F·d − F_spring(s) − c s' + F_stop(s, s')

with the force of the foot on the pad ``F`` (ground, held over a communication step as a
zero-order hold), the pad's effective mass ``m``, a progressive return spring with preload
``F_spring = preload + k s + k3 s^3`` (a clutch's diaphragm spring and hydraulics stiffen
toward the floor), viscous damping ``c`` and two travel stops (rest at 0, floor at ``travel``):
stiff spring-dampers that only push. Integrated by classical Runge-Kutta in substeps of at
most ``substep``; the same integration carries the work of the foot, the damping losses and the
stops' losses, so the balance

    work of the foot = kinetic + spring + stop spring energy + damping + stop losses

is the integrator's own (its error is RK4's). Pure Python (math only): the FMU slave
(:mod:`myofmu_tools.pedal.dynamic_slave`) and the tests use the same code.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class PedalParameters:
    mass: float = 1.5            # kg, the pad's effective mass along its travel
    preload: float = 30.0        # N, the spring's push at rest
    stiffness: float = 600.0     # N/m, linear part
    stiffness3: float = 2.0e4    # N/m^3, progressive part (67.5 N more at 150 mm)
    damping: float = 15.0        # N s/m
    travel: float = 0.150        # m, the floor stop
    # Both stops: rubber buffers, stiff enough to hold the pad within a millimetre, damped
    # near critically (2 sqrt(k m) = 346 N s/m) so the pad does not bounce off them.
    stop_stiffness: float = 2.0e4   # N/m
    stop_damping: float = 300.0     # N s/m (only while in contact)
    substep: float = 2.5e-4      # s, largest RK4 substep

    def spring_force(self, s: float) -> float:
        return self.preload + self.stiffness * s + self.stiffness3 * s ** 3

    def spring_energy(self, s: float) -> float:
        """Work stored in the spring from s = 0 (its potential; negative below the rest stop)."""
        return self.preload * s + 0.5 * self.stiffness * s * s + 0.25 * self.stiffness3 * s ** 4

    def stop_penetration(self, s: float) -> float:
        """Signed penetration: negative into the rest stop, positive into the floor, else 0."""
        if s < 0.0:
            return s
        if s > self.travel:
            return s - self.travel
        return 0.0

    def stop_spring_energy(self, s: float) -> float:
        p = self.stop_penetration(s)
        return 0.5 * self.stop_stiffness * p * p

    def stop_force(self, s: float, v: float) -> float:
        """Force of the stops on the pad along the travel (pushing only)."""
        p = self.stop_penetration(s)
        if p == 0.0:
            return 0.0
        f = -self.stop_stiffness * p - self.stop_damping * v
        # A stop pushes the pad out, never pulls it in.
        return max(f, 0.0) if p < 0.0 else min(f, 0.0)


class PedalState:
    """Travel, speed and the energy ledger (J): work of the foot, viscous and stop losses."""

    __slots__ = ("s", "v", "work", "damped", "stop_loss")

    def __init__(self, s=0.0, v=0.0, work=0.0, damped=0.0, stop_loss=0.0):
        self.s, self.v, self.work, self.damped, self.stop_loss = s, v, work, damped, stop_loss

    def as_list(self) -> list[float]:
        return [self.s, self.v, self.work, self.damped, self.stop_loss]

    @classmethod
    def from_list(cls, x) -> "PedalState":
        return cls(*map(float, x))


class Pedal:
    """The pedal's dynamics and its energy ledger."""

    def __init__(self, params: PedalParameters | None = None):
        self.p = params or PedalParameters()

    def rest(self) -> PedalState:
        """At rest against the rest stop under its preload alone."""
        s = -self.p.preload / self.p.stop_stiffness
        return PedalState(s=s)

    def _rates(self, s, v, push):
        p = self.p
        stop = p.stop_force(s, v)
        a = (push - p.spring_force(s) - p.damping * v + stop) / p.mass
        # The stop's dissipated power: its damping part while the pad is in contact.
        pen = p.stop_penetration(s)
        stop_elastic = -p.stop_stiffness * pen if pen != 0.0 else 0.0
        stop_loss = -(stop - stop_elastic) * v
        return v, a, push * v, p.damping * v * v, stop_loss

    def acceleration(self, x: PedalState, push: float) -> float:
        return self._rates(x.s, x.v, push)[1]

    def advance(self, x: PedalState, push: float, h: float) -> PedalState:
        """The state after ``h`` under the foot's push ``push`` (N along the travel) held."""
        n = max(1, math.ceil(h / self.p.substep - 1e-9))
        dt = h / n
        y = x.as_list()
        for _ in range(n):
            k1 = self._rates(y[0], y[1], push)
            y2 = [y[i] + 0.5 * dt * k1[i] for i in range(5)]
            k2 = self._rates(y2[0], y2[1], push)
            y3 = [y[i] + 0.5 * dt * k2[i] for i in range(5)]
            k3 = self._rates(y3[0], y3[1], push)
            y4 = [y[i] + dt * k3[i] for i in range(5)]
            k4 = self._rates(y4[0], y4[1], push)
            y = [y[i] + dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(5)]
        return PedalState.from_list(y)

    def stored(self, x: PedalState) -> float:
        """Kinetic, spring and stop-spring energy (J), from the rest position's."""
        p = self.p
        return (0.5 * p.mass * x.v * x.v + p.spring_energy(x.s) + p.stop_spring_energy(x.s))

    def balance(self, start: PedalState, end: PedalState) -> dict:
        """The energy ledger between two states: the foot's work and where it went (J)."""
        stored = self.stored(end) - self.stored(start)
        damped = end.damped - start.damped
        stops = end.stop_loss - start.stop_loss
        work = end.work - start.work
        return {"work": work, "stored": stored, "damped": damped, "stops": stops,
                "error": work - (stored + damped + stops)}
