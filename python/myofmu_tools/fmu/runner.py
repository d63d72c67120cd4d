"""Drive the myofmu FMU from Python with fmpy's FMU2Slave: a small co-simulation master.

Used by the pedal jobs and loops, the experiments, the benchmark (bench.fmpy_step) and the pytest tests.

    from myofmu_tools.fmu.runner import LegFMU, run_table
    with LegFMU("target/fmu/myofmu.fmu") as leg:
        out = leg.run(inputs)          # inputs: {"time": array, "q.knee_angle_r": array, ...}

Step semantics: for each row i the master sets the inputs of time t_i, calls
fmi2DoStep(t_i, t_{i+1} - t_i) and reads the outputs. myofmu is algebraic (inverse dynamics and
muscle geometry of the inputs it holds), so the outputs read after that step belong to row i.
"""
from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from myofmu_tools.pedal.clutch_motion import COORDS
from myofmu_tools.paths import DEFAULT_FMU
from myofmu_tools.tables import read_csv_table, read_sto


class LegFMU:
    """One instance of the FMU, initialised and ready for doStep."""

    def __init__(self, path=DEFAULT_FMU, instance: str = "leg", derivatives: int = 0,
                 start_time: float = 0.0, initial_inputs: dict | None = None,
                 integers: dict | None = None, parameters: dict | None = None,
                 strings: dict | None = None, quiet: bool = False):
        """``path``: the .fmu, or the folder it was extracted into (used in place).
        ``integers``: Integer parameters (e.g. ``{"tendon": 1, "fatigue_model": 1}``),
        ``parameters``: Real parameters, ``strings``: String parameters (``{"model":
        "/path/subject.json"}`` runs another subject's model data), all set before
        fmi2ExitInitializationMode. ``quiet``: the FMU's messages are counted in
        ``self.messages`` ({status: count}) instead of printed."""
        self.path = str(path)
        self.md = read_model_description(self.path)
        # An FMU already extracted (a folder) is used in place and left as it is.
        self.owns_unzip = not Path(self.path).is_dir()
        self.unzip = extract(self.path) if self.owns_unzip else self.path
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        # Real outputs (feasible, a Boolean, is read with getBoolean).
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=instance)
        self.messages: dict[int, int] = {}
        self.fmu.instantiate(callbacks=self._quiet_callbacks() if quiet else None)
        self.fmu.setupExperiment(startTime=start_time)
        self.fmu.enterInitializationMode()
        if "derivatives" in self.vr:
            self.fmu.setInteger([self.vr["derivatives"]], [int(derivatives)])
        if integers:
            names = list(integers)
            self.fmu.setInteger(self.refs(names), [int(integers[n]) for n in names])
        if parameters:
            self.set(parameters)
        if strings:
            names = list(strings)
            self.fmu.setString(self.refs(names), [str(strings[n]) for n in names])
        if initial_inputs:
            self.set(initial_inputs)
        self.fmu.exitInitializationMode()
        self.time = start_time

    def _quiet_callbacks(self):
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

        def count(env, name, status, category, message):
            self.messages[status] = self.messages.get(status, 0) + 1

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(count)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._callbacks = cb   # ctypes keeps no reference of its own
        return cb

    # --- plumbing ----------------------------------------------------------------------
    def refs(self, names) -> list[int]:
        missing = [n for n in names if n not in self.vr]
        if missing:
            raise KeyError(f"not variables of {self.path}: {missing[:8]}{' ...' if len(missing) > 8 else ''}")
        return [self.vr[n] for n in names]

    def set(self, values: dict):
        names = list(values)
        self.fmu.setReal(self.refs(names), [float(values[n]) for n in names])

    def get(self, names) -> list[float]:
        return self.fmu.getReal(self.refs(names))

    def get_string(self, names) -> list[str]:
        return [v.decode() if isinstance(v, bytes) else v for v in self.fmu.getString(self.refs(names))]

    def get_bool(self, names) -> list[bool]:
        return [bool(v) for v in self.fmu.getBoolean(self.refs(names))]

    def step(self, t: float, dt: float):
        status = self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
        self.time = t + dt
        return status

    def close(self):
        if self.fmu is not None:
            try:
                self.fmu.terminate()
            finally:
                self.fmu.freeInstance()
                self.fmu = None
                if self.owns_unzip:
                    shutil.rmtree(self.unzip, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- a whole table -----------------------------------------------------------------
    def run(self, table: dict, outputs=None, dt_last: float | None = None) -> dict:
        """Step through ``table`` (``time`` plus input columns named as the FMU's inputs).

        Returns ``{"time": ..., name: array}`` for ``outputs`` (default: every output).
        Input columns the FMU does not have raise KeyError; FMU inputs absent from the table
        keep their start values.
        """
        time = np.asarray(table["time"], float)
        names = [k for k in table if k != "time"]
        in_refs = self.refs(names)
        cols = np.column_stack([np.asarray(table[k], float) for k in names])
        outputs = list(self.outputs if outputs is None else outputs)
        out_refs = self.refs(outputs)
        res = np.zeros((len(time), len(outputs)))
        if dt_last is None:
            dt_last = float(time[1] - time[0]) if len(time) > 1 else 1e-3
        for i, t in enumerate(time):
            dt = float(time[i + 1] - t) if i + 1 < len(time) else dt_last
            self.fmu.setReal(in_refs, cols[i].tolist())
            self.step(float(t), dt)
            res[i] = self.fmu.getReal(out_refs)
        out = {"time": time}
        for j, n in enumerate(outputs):
            out[n] = res[:, j]
        return out


def run_table(path, table: dict, derivatives: int = 0, outputs=None, integers: dict | None = None,
              parameters: dict | None = None) -> dict:
    """Instantiate the FMU at ``table['time'][0]`` (``integers`` and ``parameters`` as for
    :class:`LegFMU`), run the table, free the instance."""
    first = {k: table[k][0] for k in table if k != "time"}
    with LegFMU(path, derivatives=derivatives, start_time=float(table["time"][0]),
                initial_inputs=first, integers=integers, parameters=parameters) as leg:
        return leg.run(table, outputs)


def trial_inputs(csv_path, rebuild_empty_foot_load: bool = True) -> dict:
    """The OpenSim trial inputs (subject01_walk1_inputs.csv) renamed to the FMU's input names.

    The shared file's foot_* columns carry the right-foot load as OpenSim applies it. An
    earlier copy had them all zero (its generator evaluated an ExternalForce that was never
    connected to a model). When the columns are all zero and ``rebuild_empty_foot_load``, the
    load is rebuilt from the ground-reaction file beside it (see ``trial_foot_load``): exactly
    what OpenSim applied (checked against OpenSim 4.6 to 1e-13 and, through OpenSim's own inverse
    dynamics, against subject01_walk1_inverse_dynamics.sto to 5e-9 N m).
    """
    raw = read_csv_table(csv_path)
    t = {"time": raw["time"]}
    for c in COORDS:
        t[f"q.{c}"] = raw[c]
        t[f"qd.{c}"] = raw[f"{c}_u"]
        t[f"qdd.{c}"] = raw[f"{c}_udot"]
    for k in ("force", "point", "torque"):
        for a in "xyz":
            t[f"foot.{k}.{a}"] = raw[f"foot_{k}_{a}"]
    empty = all(not np.any(t[f"foot.{k}.{a}"]) for k in ("force", "point", "torque") for a in "xyz")
    if empty and rebuild_empty_foot_load:
        t.update(trial_foot_load(Path(csv_path).parent, t["time"]))
    return t


def natural_cubic_spline(x, y, xe):
    """Interpolating natural cubic spline of (x, y) at xe (what OpenSim's GCVSpline of degree 3
    with zero error variance, used by ExternalForce for its data, reduces to)."""
    x = np.asarray(x, float); y = np.asarray(y, float); xe = np.asarray(xe, float)
    n = len(x)
    h = np.diff(x)
    sub = np.zeros(n); diag = np.ones(n); sup = np.zeros(n); rhs = np.zeros(n)
    sub[1:-1] = h[:-1]
    diag[1:-1] = 2 * (h[:-1] + h[1:])
    sup[1:-1] = h[1:]
    rhs[1:-1] = 6 * ((y[2:] - y[1:-1]) / h[1:] - (y[1:-1] - y[:-2]) / h[:-1])
    cp = np.zeros(n); dp = np.zeros(n)
    cp[0] = sup[0] / diag[0]; dp[0] = rhs[0] / diag[0]
    for i in range(1, n):
        m = diag[i] - sub[i] * cp[i - 1]
        cp[i] = sup[i] / m
        dp[i] = (rhs[i] - sub[i] * dp[i - 1]) / m
    M = np.zeros(n); M[-1] = dp[-1]
    for i in range(n - 2, -1, -1):
        M[i] = dp[i] - cp[i] * M[i + 1]
    k = np.clip(np.searchsorted(x, xe) - 1, 0, n - 2)
    a = x[k + 1] - xe; b = xe - x[k]; hk = h[k]
    return (M[k] * a ** 3 / (6 * hk) + M[k + 1] * b ** 3 / (6 * hk)
            + (y[k] / hk - M[k] * hk / 6) * a + (y[k + 1] / hk - M[k + 1] * hk / 6) * b)


def trial_foot_load(trial_dir, times) -> dict:
    """The right-foot load that OpenSim applies in the trial, at ``times``, as FMU inputs.

    Reads foot_floor_loads.xml (the ExternalForce on calcn_r: its force, point and torque
    column prefixes, all in ground) and the data file it names (subject01_walk1_grf.mot), and
    interpolates each column with a natural cubic spline as OpenSim's ExternalForce does.
    """
    trial_dir = Path(trial_dir)
    root = ET.parse(trial_dir / "foot_floor_loads.xml").getroot()
    ef = next(e for e in root.iter("ExternalForce") if e.findtext("applied_to_body") == "calcn_r")
    assert ef.findtext("force_expressed_in_body") == "ground"
    assert ef.findtext("point_expressed_in_body") == "ground"
    data_file = root.findtext(".//datafile") or "subject01_walk1_grf.mot"
    grf = read_sto(trial_dir / data_file)
    ids = {"force": ef.findtext("force_identifier"), "point": ef.findtext("point_identifier"),
           "torque": ef.findtext("torque_identifier")}
    out = {}
    for k, prefix in ids.items():
        for a in "xyz":
            out[f"foot.{k}.{a}"] = natural_cubic_spline(grf["time"], grf[f"{prefix.strip()}{a}"], times)
    return out
