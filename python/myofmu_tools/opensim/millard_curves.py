"""OpenSim 4.6's Millard2012EquilibriumMuscle curves of every muscle of a model, for the
curve tests (tests/model/model_millard.rs).

For each Millard2012EquilibriumMuscle of MODEL.osim, after ``initSystem`` (so the muscle has
wired its curves as its ``extendFinalizeFromProperties`` does): its ActiveForceLengthCurve,
ForceVelocityCurve, FiberForceLengthCurve and TendonForceLengthCurve, each at N points evenly
over its domain (``getCurveDomain``) widened by a quarter of its width on each side (the
linear extrapolation), and at the domain's two ends: ``calcValue(x)`` and
``calcDerivative(x, 1)``. The same for the ForceVelocityInverseCurve the muscle builds for
itself (it has no getter): from its ForceVelocityCurve's parameters, the slopes at vmax half
those near it, as ``extendFinalizeFromProperties`` does. Then the muscle's properties the importer reads, one row each
(curve ``property:<name>``, the value in ``value``).

With a fourth argument ``undamped``, every such muscle's ``fiber_damping`` is set to 0 first:
the classic Hill model, whose wiring of the curves differs (the active curve's minimum at
least 0.1, the force-velocity slopes at vmax at least half those near it) where the tendon is
compliant.

    PYTHONPATH=python python -m myofmu_tools.opensim.millard_curves MODEL.osim N [undamped] OUT.csv

Columns: muscle, curve, x, value, derivative.
"""
from __future__ import annotations

import sys

import numpy as np

from myofmu_tools.tables import write_csv

CURVES = ("ActiveForceLengthCurve", "ForceVelocityCurve", "FiberForceLengthCurve",
          "TendonForceLengthCurve")
PROPERTIES = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
              "pennation_angle_at_optimal", "max_contraction_velocity",
              "ignore_tendon_compliance", "fiber_damping")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (3, 4) or (len(argv) == 4 and argv[2] != "undamped"):
        print(__doc__, file=sys.stderr)
        return 2
    model_file, n, out = argv[0], int(argv[1]), argv[-1]
    import opensim as osim

    osim.Logger.setLevelString("error")
    model = osim.Model(model_file)
    if len(argv) == 4:
        for k in range(model.getMuscles().getSize()):
            m = osim.Millard2012EquilibriumMuscle.safeDownCast(model.getMuscles().get(k))
            if m is not None:
                m.set_fiber_damping(0.0)
    model.initSystem()
    rows = []
    muscles = model.getMuscles()
    for k in range(muscles.getSize()):
        m = osim.Millard2012EquilibriumMuscle.safeDownCast(muscles.get(k))
        if m is None:
            continue
        fv = m.getForceVelocityCurve()
        inverse = osim.ForceVelocityInverseCurve(
            fv.getConcentricSlopeNearVmax() * 0.5, fv.getConcentricSlopeNearVmax(),
            fv.getIsometricSlope(), fv.getEccentricSlopeNearVmax() * 0.5,
            fv.getEccentricSlopeNearVmax(), fv.getMaxEccentricVelocityForceMultiplier(),
            fv.getConcentricCurviness(), fv.getEccentricCurviness())
        for curve in CURVES + ("ForceVelocityInverseCurve",):
            c = inverse if curve == "ForceVelocityInverseCurve" else getattr(m, f"get{curve}")()
            d = c.getCurveDomain()
            lo, hi = d.get(0), d.get(1)
            w = hi - lo
            xs = list(np.linspace(lo - 0.25 * w, hi + 0.25 * w, n)) + [lo, hi]
            for x in xs:
                x = float(x)
                rows.append({"muscle": m.getName(), "curve": curve, "x": x,
                             "value": c.calcValue(x), "derivative": c.calcDerivative(x, 1)})
        for p in PROPERTIES:
            v = m.getPropertyByName(p).toString()
            v = {"true": 1.0, "false": 0.0}.get(v, None)
            if v is None:
                v = float(getattr(m, f"get_{p}")())
            rows.append({"muscle": m.getName(), "curve": f"property:{p}", "x": 0.0,
                         "value": v, "derivative": 0.0})
    write_csv(out, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
