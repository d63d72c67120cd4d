"""OpenSim 4.6's scaling of a model with manual factors, and what the scaled model gives, for
the test of `myofmu scale` (tests/model/model_scale.rs).

    .venv/bin/myofmu-opensim-scale MODEL.osim FACTORS MASS OUTDIR N SEED [TRIAL_CSV]

FACTORS: ``pelvis=SX,SY,SZ;femur=...`` (segments pelvis, femur, tibia, talus, calcn, toes; a
segment left out keeps 1; both legs' bodies take their segment's factors, the torso 1).
MASS: the whole body's mass (kg). The model is scaled as OpenSim's ScaleTool scales it with
manual factors and "preserve mass distribution": its ModelScaler (scaling order
"manualScale") run by ``processModel`` with MASS. Writes into OUTDIR:

* ``scaled.osim``: the scaled model;
* ``geometry.csv``: length and moment arms of the right-leg muscles at the default pose and N
  random postures inside the coordinate ranges (seed SEED): sample, the seven coordinates,
  muscle, length, ma_<coordinate>;
* ``id.csv`` (with TRIAL_CSV, the subject01 walking inputs): OpenSim's inverse dynamics of the
  right leg (InverseDynamicsSolver, the foot load on calcn_r) at every 5th row: time,
  <coordinate>_moment.

The Rust test runs it as ``python -m myofmu_tools.opensim.scale`` with the OpenSim Python
(MYOFMU_OPENSIM_PYTHON or .venv) and PYTHONPATH=python.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from myofmu_tools.pedal import clutch_motion as cm
from myofmu_tools.tables import write_csv

SEGMENTS = ("pelvis", "femur", "tibia", "talus", "calcn", "toes")


def parse_factors(text: str) -> dict:
    out = {s: (1.0, 1.0, 1.0) for s in SEGMENTS}
    for part in filter(None, text.split(";")):
        seg, vals = part.split("=")
        v = [float(x) for x in vals.split(",")]
        out[seg.strip()] = tuple(v * 3 if len(v) == 1 else v)
    return out


def scale(model_file: str, factors: dict, mass: float, out: Path):
    """ScaleTool's model scaling step: its ModelScaler with the scaling order "manualScale",
    a Scale per body and preserve mass distribution, run by ``processModel`` with the subject's
    mass (what ``ScaleTool::run`` does before placing markers, which this leaves out)."""
    import opensim as osim

    model = osim.Model(model_file)
    model.initSystem()
    scaler = osim.ModelScaler()
    scaler.setApply(True)
    order = osim.ArrayStr()
    order.append("manualScale")
    scaler.setScalingOrder(order)
    for b in model.getBodySet():
        name = b.getName()
        seg = name[:-2] if name.endswith(("_r", "_l")) else name
        sc = osim.Scale()
        sc.setSegmentName(name)
        sc.setScaleFactors(osim.Vec3(*factors.get(seg, (1.0, 1.0, 1.0))))
        sc.setApply(True)
        scaler.getScaleSet().cloneAndAppend(sc)
    scaler.setPreserveMassDist(True)
    if not scaler.processModel(model, "", mass):
        raise RuntimeError("OpenSim's ModelScaler::processModel failed")
    model.printToXML(str(out))


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    if len(argv) not in (6, 7):
        print(__doc__, file=sys.stderr)
        return 2
    import opensim as osim

    from myofmu_tools.opensim.tools import OsimLeg

    osim.Logger.setLevelString("error")
    model_file, factors, mass, outdir = argv[0], parse_factors(argv[1]), float(argv[2]), Path(argv[3])
    n, seed = int(argv[4]), int(argv[5])
    outdir.mkdir(parents=True, exist_ok=True)
    scaled = outdir / "scaled.osim"
    scale(model_file, factors, mass, scaled)

    table = None
    if len(argv) == 7:
        from myofmu_tools.fmu.runner import trial_inputs

        table = trial_inputs(argv[6])
    leg = OsimLeg(scaled, table)
    rng = np.random.default_rng(seed)
    postures = [{c: 0.0 for c in cm.LEG}]
    for _ in range(n):
        q = {}
        for c in cm.LEG:
            co = leg.coords.get(c)
            lo, hi = co.getRangeMin(), co.getRangeMax()
            q[c] = float(rng.uniform(lo, hi))
        postures.append(q)
    rows = []
    for k, q in enumerate(postures):
        for m, g in leg.geometry(q).items():
            rows.append({"sample": k, **q, "muscle": m, "length": g["length"],
                         **{f"ma_{c}": g[c] for c in cm.LEG}})
    write_csv(outdir / "geometry.csv", rows)
    if table is not None:
        idx = list(range(0, len(table["time"]), 5))
        tau = leg.inverse_dynamics(table, idx)
        write_csv(outdir / "id.csv", {"time": np.asarray(table["time"])[idx],
                                      **{f"{c}_moment": tau[c] for c in cm.LEG}})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
