"""The clutch pedal that pushes back on a moving foot, as a PythonFMU slave (ContactPedal.fmu).

Why a third slave and not an extension of DynamicPedal: the two close the loop the other way
round. DynamicPedal takes the force the leg chose (inverse mode, foot_load = 1) and gives the
leg a place for its foot (the contact.* targets); this one takes where the foot is and how it
moves (the forward mode's foot.position.*, foot.velocity.* outputs) and gives the force
(foot.force.*, foot.point.*, foot.torque.*: the leg's foot-load inputs). Their inputs, outputs
and contact laws share nothing but the pad (:class:`myofmu_tools.pedal.dynamics.Pedal`, which
both use), and one PythonFMU module holds one slave class.

myofmu_tools.pedal.build builds it (``build_contact_pedal_fmu``), with the package files of
build.PACKED beside it (the contact law is :mod:`myofmu_tools.pedal.contact`).

  inputs   foot.position.{x,y,z}, foot.velocity.{x,y,z}   the leg's foot point (ground)
  outputs  foot.force.{x,y,z}     the pad's force on the foot (ground, N)
           foot.point.{x,y,z}     where it acts: the foot point (fixed in ground over the step)
           foot.torque.{x,y,z}    0
           pedal.travel, pedal.speed, pedal.spring_force
           contact.normal_force, contact.tangent_force, contact.penetration, contact.touching
           energy.work, energy.stored, energy.damped, energy.stops, energy.contact_damped,
           energy.friction      (J, from the start: the foot's work, the pad's, stops' and
                                contact springs' energy, return-spring damping, stop losses,
                                the contact's damping, the anchor's slides. While the
                                tangential force is at the cap, the part of the spring force
                                the cap withholds until the anchor slides is booked in
                                contact_damped, which can then fall a little: the sum closes)

Parameters: the pad's (mass, preload, stiffness, stiffness3, damping, travel, stop_stiffness,
stop_damping: DynamicPedal's), where its face is at rest and how it travels (pad.x, pad.y,
pad.z, pad.angle_deg), and the contact's (normal_stiffness, normal_damping,
tangent_stiffness, lateral_stiffness, tangent_damping, friction).

At fmi2ExitInitializationMode the pad takes the rest the foot inputs give: the travel where
the foot's push, the stops and the return spring balance, the foot anchored where it is
(:meth:`PadContact.start`). The force output depends on the foot inputs directly (the pad's
state at the step's start and where the foot is): a master sets the leg's foot outputs, reads
the force and hands it to the leg for the same step, with no algebraic loop (the leg's foot
outputs are state outputs). FMU states (fmi2Get/SetFMUstate) hold the pad's state and ledger.
"""
import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from myofmu_tools.pedal.contact import STATE, ContactParameters, PadContact
from myofmu_tools.pedal.dynamics import PedalParameters
from myofmu_tools.pedal.slave_variables import register_inputs, register_outputs

PAD = ("mass", "preload", "stiffness", "stiffness3", "damping", "travel", "stop_stiffness",
       "stop_damping")
GEOMETRY = {"pad.x": "x", "pad.y": "y", "pad.z": "z", "pad.angle_deg": "angle_deg"}
CONTACT = ("normal_stiffness", "normal_damping", "tangent_stiffness", "lateral_stiffness",
           "tangent_damping", "friction")
INPUTS = [f"foot.{k}.{a}" for k in ("position", "velocity") for a in "xyz"]
OUTPUTS = ([f"foot.{k}.{a}" for k in ("force", "point", "torque") for a in "xyz"]
           + ["pedal.travel", "pedal.speed", "pedal.spring_force", "contact.normal_force",
              "contact.tangent_force", "contact.penetration", "contact.touching",
              "energy.work", "energy.stored", "energy.damped", "energy.stops",
              "energy.contact_damped", "energy.friction"])


class ContactPedal(Fmi2Slave):
    author = "myofmu"
    description = "Clutch pedal pushing back on a moving foot (pad, return spring, friction contact)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults, pad = ContactParameters(), PedalParameters()
        self.params = {k: getattr(pad, k) for k in PAD}
        self.params.update({k: getattr(defaults, v) for k, v in GEOMETRY.items()})
        self.params.update({k: getattr(defaults, k) for k in CONTACT})
        for name in self.params:
            self.register_variable(Real(
                name, start=self.params[name], causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                getter=lambda n=name: self.params[n],
                setter=lambda v, n=name: self.params.__setitem__(n, v)))
        self.values = {}
        register_outputs(self, OUTPUTS, self.values)
        register_inputs(self, INPUTS, self.values)
        self._configure()

    def _configure(self):
        pad = PedalParameters(**{k: self.params[k] for k in PAD})
        kw = {v: self.params[k] for k, v in GEOMETRY.items()}
        kw.update({k: self.params[k] for k in CONTACT})
        self.model = PadContact(ContactParameters(pedal=pad, **kw))
        self.state = self.model.start(self._foot()[0])
        self.start_stored = self.model.stored(self.state, self._foot()[0])
        self._publish()

    def _foot(self):
        v = self.values
        return ([v[f"foot.position.{a}"] for a in "xyz"],
                [v[f"foot.velocity.{a}"] for a in "xyz"])

    def _publish(self, pos=None):
        foot, vel = self._foot()
        pos = foot if pos is None else pos
        x = self.state
        f, c = self.model.force_on_foot(x, pos, vel)
        v = self.values
        for j, a in enumerate("xyz"):
            v[f"foot.force.{a}"] = f[j]
            v[f"foot.point.{a}"] = pos[j]
            v[f"foot.torque.{a}"] = 0.0
        v["pedal.travel"] = x["s"]
        v["pedal.speed"] = x["v"]
        v["pedal.spring_force"] = self.model.pad.p.spring_force(x["s"])
        v["contact.normal_force"] = c["n"]
        v["contact.tangent_force"] = math.hypot(c["t1"], c["t2"])
        v["contact.penetration"] = c["delta"]
        v["contact.touching"] = x["touching"]
        v["energy.work"] = x["work"]
        v["energy.stored"] = self.model.stored(x, pos) - self.start_stored
        v["energy.damped"] = x["damped"]
        v["energy.stops"] = x["stops"]
        v["energy.contact_damped"] = x["contact_damped"]
        v["energy.friction"] = x["friction"]

    # Outputs depend on the foot inputs: published again on every read after a set.
    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        self._publish()

    def exit_initialization_mode(self):
        self._configure()

    def do_step(self, current_time, step_size):
        pos, vel = self._foot()
        self.state = self.model.advance(self.state, pos, vel, step_size)
        # The foot inputs still hold the step's start: the outputs read before the next set
        # are the new pad state against the foot moved on by its velocity (as the step
        # assumed); setting the foot inputs publishes them again.
        self._publish([pos[i] + vel[i] * step_size for i in range(3)])
        return all(math.isfinite(self.state[k]) for k in STATE)

    # FMU states: the variables (PythonFMU's default) and the pad's own state.
    def _get_fmu_state(self):
        st = super()._get_fmu_state()
        st["state"] = dict(self.state)
        st["start_stored"] = self.start_stored
        st["values"] = dict(self.values)
        return st

    def _set_fmu_state(self, st):
        self.state = dict(st["state"])
        self.start_stored = st["start_stored"]
        self.values = dict(st["values"])
