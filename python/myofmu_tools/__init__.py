"""The Python side of myofmu: FMU master loops, the clutch-pedal motion and pedal FMUs, the
papers' experiments, OpenSim comparisons, benchmarks and plots.

Installed editable into the project's .venv by scripts/setup.sh (``pip install -e .``); its
commands are the console entry points of pyproject.toml (``.venv/bin/myofmu-*``), each the
``main(argv)`` of a module here. Sub-packages by purpose:

  fmu          running the leg FMU from Python (fmpy): LegFMU, run_table, the trial's inputs
  pedal        the clutch pedal: its motion (clutch_motion), the two pedal FMUs (PythonFMU
               slaves) and their builder, the fmpy and libcosim masters, the main job
  experiments  the papers' experiments and studies (kick, endurance, pedalling, sweep, ...)
  opensim      what re-runs OpenSim 4.6 (the optional ``opensim`` package) for comparisons
  bench        benchmarks (not tests): fmpy's call cost, the C ABI table, model size
  plots        figures of files written by the Rust tests, examples and ``myofmu run``

and beside them the helpers all of them use: paths (where the checkout, the FMUs and
../shared are), tables (CSV and .sto files), plotting (matplotlib without a display).

Nothing is imported here nor in the sub-packages' ``__init__``: the package is also packed
into the pedal FMUs (pedal.clutch_motion, pedal.dynamics, pedal.slave_variables), and
opensim.bounds runs in an OpenSim Python that may have numpy alone.
"""
