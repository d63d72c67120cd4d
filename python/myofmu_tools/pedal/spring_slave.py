"""A spring clutch pedal with the driver's right foot on it, as a PythonFMU co-simulation slave.

How it differs from pedal.dynamic_slave (DynamicPedal): this pedal is kinematic, its travel a
prescribed function of time (its parameters), and it outputs the spring force for the leg to
take as its foot load; the leg cannot move it (open loop: pedal.cosim.run_cosim). DynamicPedal
has mass, a progressive spring, damping and stops, takes the foot's force as its input and
moves under it (closed loop), and can get and set its FMU state. Both output the same contact
point and pitch, but neither is a case of the other: one FMU module holds one slave class
(PythonFMU builds the FMU from the module), so they are two.

It is the partner FMU of myofmu in the libcosimpy test (tests/python/test_cosim.py) and in
myofmu_tools.pedal.cosim. myofmu_tools.pedal.build builds it with PythonFMU: this file
becomes the FMU's slave module ClutchPedal.py, and the package files of build.PACKED (the
pedal's clutch_motion among them) are packed beside it into the FMU's resources, so the import below works
inside the FMU as it does here.

The pedal is pressed along a minimum-jerk travel profile (``travel`` in ``duration``), held for
``hold`` and released in ``release``. Its spring pushes back on the foot with
F = preload + stiffness * travel, along minus the travel direction. It outputs only what a
pedal model knows: where its pad is (the contact point on the ball of the foot, with velocity
and acceleration, in the pedal's plane), the pad's pitch (the foot rolls on it) with its rate
and acceleration, and the spring force at the pad. The leg FMU (motion_input = 1) works out the
leg posture from them:

  outputs  contact.position.{x,y,z}, contact.velocity.*, contact.acceleration.*,
           contact.pitch, contact.pitch_rate, contact.pitch_acceleration,
           foot.force.{x,y,z}, foot.point.{x,y,z} (the pad), foot.torque.{x,y,z} (zero),
           pedal.travel, pedal.force

Back from the leg it takes the joint torques and speeds of myofmu (inputs ``leg.tau.<c>`` and
``leg.qd.<c>`` for hip flexion, knee and ankle) and integrates the joint work W = sum of the
integrals of tau * qd, next to the work the foot does on the pedal spring: outputs
``work.joints`` and ``work.pedal`` (J).
"""
import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.pedal.slave_variables import register_inputs, register_outputs

WORK_COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]


class ClutchPedal(Fmi2Slave):
    author = "myofmu"
    description = "Spring clutch pedal with the driver's foot on it (drives myofmu)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.values = {}
        self.params = {"preload": 30.0, "stiffness": 600.0, "travel": 0.15, "duration": 1.0,
                       "hold": 0.0, "release": 1.0}
        for name, start in self.params.items():
            self.register_variable(Real(
                name, start=start, causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                getter=lambda n=name: self.params[n],
                setter=lambda v, n=name: self.params.__setitem__(n, v)))
        self.outputs = list(cm.contact_at(cm.ClutchSetup(), 0.0))
        self.outputs += [f"foot.{k}.{a}" for k in ("force", "point", "torque") for a in "xyz"]
        self.outputs += ["pedal.travel", "pedal.force", "work.joints", "work.pedal"]
        register_outputs(self, self.outputs, self.values)
        self.inputs = [f"leg.{p}.{c}" for p in ("tau", "qd") for c in WORK_COORDS]
        register_inputs(self, self.inputs, self.values)

    def _setup(self):
        p = self.params
        return cm.ClutchSetup(travel=p["travel"], duration=p["duration"], hold=p["hold"],
                              release=p["release"], preload=p["preload"], stiffness=p["stiffness"])

    def _evaluate(self, t):
        s, sd, _ = self.setup.travel_at(t)
        v = self.values
        v.update(cm.contact_at(self.setup, t))
        force = self.setup.pedal_force(s)
        for j, a in enumerate("xyz"):
            v[f"foot.force.{a}"] = float(force[j])
            v[f"foot.point.{a}"] = v[f"contact.position.{a}"]
            v[f"foot.torque.{a}"] = 0.0
        v["pedal.travel"] = s
        v["pedal.force"] = self.setup.preload + self.setup.stiffness * s
        return {"s": s, "sd": sd}

    def exit_initialization_mode(self):
        self.setup = self._setup()
        self.time = 0.0
        self.values["work.joints"] = 0.0
        self.values["work.pedal"] = 0.0
        self.state = self._evaluate(0.0)

    def setup_experiment(self, start_time, stop_time, tolerance):
        self.start_time = start_time

    def do_step(self, current_time, step_size):
        st = self.state
        v = self.values
        # the leg's torques and speeds arrived for the state we output at current_time
        power = sum(v[f"leg.tau.{c}"] * v[f"leg.qd.{c}"] for c in WORK_COORDS)
        v["work.joints"] += power * step_size
        v["work.pedal"] += v["pedal.force"] * st["sd"] * step_size
        self.state = self._evaluate(current_time + step_size)
        return math.isfinite(v["work.joints"])
