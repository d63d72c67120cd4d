"""The clutch pedal with its own dynamics as a PythonFMU co-simulation slave (the closed loop).

How it differs from pedal.spring_slave (ClutchPedal): that pedal's travel is prescribed and it
hands the leg its spring force; this one takes the leg's foot force and moves under it (its
dynamics, pedal.dynamics), so the two FMUs close the loop (pedal.loop, pedal.cosim).

myofmu_tools.pedal.build builds it (``build_dynamic_pedal_fmu``): this file becomes the FMU's
slave module DynamicPedal.py, with the package files of build.PACKED (myofmu_tools/__init__.py,
pedal/{__init__,clutch_motion,dynamics,slave_variables}.py) packed beside it. The dynamics are :mod:`myofmu_tools.pedal.dynamics`.

  input    foot.applied_force.{x,y,z}   the force of the foot on the pad (ground, N): the leg's
                                        output under foot_load = 1 or 2
  outputs  contact.position.{x,y,z}, contact.velocity.*, contact.acceleration.*,
           contact.pitch, contact.pitch_rate, contact.pitch_acceleration
                                        the pad's contact point on the foot and the foot's pitch
                                        rolling on it (the leg's motion_input = 1 inputs), in
                                        the plane z = pedal_z (parameter; negative for a left
                                        foot)
           pad.normal.{x,y,z}           the direction the foot presses (the travel direction)
           pedal.travel, pedal.speed, pedal.acceleration, pedal.spring_force, pedal.push
           energy.work, energy.stored, energy.damped, energy.stops   (J, from the start)

The pad's acceleration is that of the pedal's state under the last foot force it received.
FMU states (fmi2Get/SetFMUstate) hold the travel, speed, ledger and last force, so a master can
roll the pedal back with the leg.
"""
import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal.slave_variables import register_inputs, register_outputs
from myofmu_tools.pedal.dynamics import Pedal, PedalParameters, PedalState

PARAMETERS = ("mass", "preload", "stiffness", "stiffness3", "damping", "travel",
              "stop_stiffness", "stop_damping")
# The pedal's plane (z of the pad's contact point): under the right foot by default, its mirror
# image (negative) under the left.
PEDAL_Z = cm.ClutchSetup().pedal_z


class DynamicPedal(Fmi2Slave):
    author = "myofmu"
    description = "Clutch pedal with mass, progressive return spring, damping and travel stops"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = PedalParameters()
        self.params = {k: getattr(defaults, k) for k in PARAMETERS}
        self.params["pedal_z"] = PEDAL_Z
        for name in PARAMETERS + ("pedal_z",):
            self.register_variable(Real(
                name, start=self.params[name], causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                getter=lambda n=name: self.params[n],
                setter=lambda v, n=name: self.params.__setitem__(n, v)))
        self.values = {}
        self.outputs = list(cm.contact_at(cm.ClutchSetup(), 0.0))
        self.outputs += [f"pad.normal.{a}" for a in "xyz"]
        self.outputs += ["pedal.travel", "pedal.speed", "pedal.acceleration",
                         "pedal.spring_force", "pedal.push", "energy.work", "energy.stored",
                         "energy.damped", "energy.stops"]
        register_outputs(self, self.outputs, self.values)
        self.inputs = [f"foot.applied_force.{a}" for a in "xyz"]
        register_inputs(self, self.inputs, self.values)
        # The pad at rest from the start, so a master that reads the outputs before
        # fmi2ExitInitializationMode (libcosim does) gets a place the foot can reach.
        self._configure()

    def _configure(self):
        self.pedal = Pedal(PedalParameters(**{k: self.params[k] for k in PARAMETERS}))
        self.setup = cm.ClutchSetup(travel=self.params["travel"], pedal_z=self.params["pedal_z"])
        rest = self.pedal.rest()
        self.state = rest.as_list()
        self.start_stored = self.pedal.stored(rest)
        self._publish()

    def _push(self) -> float:
        d = self.setup.direction
        return sum(self.values[f"foot.applied_force.{a}"] * float(d[j])
                   for j, a in enumerate("xyz"))

    def _publish(self):
        x = PedalState.from_list(self.state)
        push = self._push()
        acc = self.pedal.acceleration(x, push)
        p, pd, pdd = self.setup.target(x.s, x.v, acc)
        v = self.values
        for k, w in (("position", p), ("velocity", pd), ("acceleration", pdd)):
            v[f"contact.{k}.x"] = float(w[0])
            v[f"contact.{k}.y"] = float(w[1])
            v[f"contact.{k}.z"] = self.setup.pedal_z if k == "position" else 0.0
        v["contact.pitch"] = float(p[2])
        v["contact.pitch_rate"] = float(pd[2])
        v["contact.pitch_acceleration"] = float(pdd[2])
        for j, a in enumerate("xyz"):
            v[f"pad.normal.{a}"] = float(self.setup.direction[j])
        v["pedal.travel"] = x.s
        v["pedal.speed"] = x.v
        v["pedal.acceleration"] = acc
        v["pedal.spring_force"] = self.pedal.p.spring_force(x.s)
        v["pedal.push"] = push
        v["energy.work"] = x.work
        v["energy.stored"] = self.pedal.stored(x) - self.start_stored
        v["energy.damped"] = x.damped
        v["energy.stops"] = x.stop_loss

    def exit_initialization_mode(self):
        self._configure()

    def do_step(self, current_time, step_size):
        x = PedalState.from_list(self.state)
        self.state = self.pedal.advance(x, self._push(), step_size).as_list()
        self._publish()
        return all(map(math.isfinite, self.state))

    # FMU states: the variables (PythonFMU's default) and the pedal's own state.
    def _get_fmu_state(self):
        st = super()._get_fmu_state()
        st["state"] = list(self.state)
        st["start_stored"] = self.start_stored
        st["values"] = dict(self.values)
        return st

    def _set_fmu_state(self, st):
        self.state = list(st["state"])
        self.start_stored = st["start_stored"]
        self.values = dict(st["values"])
