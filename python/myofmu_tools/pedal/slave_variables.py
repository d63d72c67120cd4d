"""Variables of the PythonFMU slaves (the pedals): Real outputs and inputs kept in a dict.

Packed into the pedal FMUs' resources with the slaves (myofmu_tools.pedal.build).
"""
from pythonfmu import Fmi2Causality, Real


def register_outputs(slave, names, values: dict) -> None:
    """Real outputs ``names`` of ``slave`` whose values live in ``values`` (set to 0)."""
    for name in names:
        values[name] = 0.0
        slave.register_variable(Real(name, causality=Fmi2Causality.output,
                                     getter=lambda n=name: slave.values[n]))


def register_inputs(slave, names, values: dict) -> None:
    """Real inputs ``names`` of ``slave`` (start 0) whose values live in ``values``."""
    for name in names:
        values[name] = 0.0
        slave.register_variable(Real(
            name, start=0.0, causality=Fmi2Causality.input,
            getter=lambda n=name: slave.values[n],
            setter=lambda v, n=name: slave.values.__setitem__(n, v)))
