"""The clutch pedal and the masters that run the leg FMU on it.

  clutch_motion   the bundled motion: the gait2392 leg's kinematics and the pedal's geometry
  dynamics        the pedal with its own dynamics (pure Python)
  spring_slave    ClutchPedal.fmu: a kinematic spring pedal (prescribed travel)
  dynamic_slave   DynamicPedal.fmu: the pedal moved by the foot's force (dynamics)
  slave_variables the two slaves' variable registration
  build           builds both pedal FMUs with PythonFMU
  loop            the closed loop with fmpy (Gauss-Seidel, rollback) and the driver's demand
  cosim           the libcosim master of both pairs (spring pedal open loop, dynamic closed loop)
  clutch_pedal    one press, open loop: the prescribed spring pedal, right leg, fmpy
  clutch_loop     the main job: the left leg and DynamicPedal in the loop, many presses

Imports nothing: this file is packed into the pedal FMUs (build.PACKED).
"""
