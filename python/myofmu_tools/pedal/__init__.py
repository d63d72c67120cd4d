"""The clutch pedal and the masters that run the leg FMU on it.

  clutch_motion   the bundled motion: the gait2392 leg's kinematics and the pedal's geometry
  dynamics        the pedal with its own dynamics (pure Python)
  spring_slave    ClutchPedal.fmu: a kinematic spring pedal (prescribed travel)
  dynamic_slave   DynamicPedal.fmu: the pedal moved by the foot's force (dynamics)
  contact         the pad and the friction contact that hold a moving foot (pure Python)
  contact_slave   ContactPedal.fmu: the pedal pushing back on the forward-mode leg's foot
  slave_variables the slaves' variable registration
  build           builds the pedal FMUs with PythonFMU
  loop            the closed loop with fmpy (Gauss-Seidel, rollback) and the driver's demand
  cosim           the libcosim master of both pairs (spring pedal open loop, dynamic closed loop)
  clutch_pedal    one press, open loop: the prescribed spring pedal, right leg, fmpy
  clutch_loop     the main job: the left leg and DynamicPedal in the loop, many presses
  forward_loop    the forward-mode leg and ContactPedal: a relaxed leg settling, a press
                  re-simulated from the inverse mode's activations

Imports nothing: this file is packed into the pedal FMUs (build.PACKED).
"""
