"""The Python side of myofmu: FMU master loops, the clutch-pedal motion, the spring-pedal FMU,
OpenSim comparisons and plots.

Installed editable into the project's .venv by scripts/setup.sh (``pip install -e .``); the
scripts in scripts/ are thin wrappers around the ``main(argv)`` of the modules here.

Nothing is imported here: the package is also packed into the spring-pedal FMU (only
clutch_motion), and opensim_bounds runs in an OpenSim Python that may have numpy alone.
"""
