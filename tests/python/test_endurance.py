"""Endurance times of sustained isometric holds against the literature (issue 30, point 2).

A reduced form of myofmu-endurance (myofmu_tools.experiments.endurance: capacity_mode 0, exertion 1
at the intensity f; ET = the first time the fatigued maximal torque falls below f times the
fresh one): knee extension at 20, 40, 60 and 80 %, ankle plantarflexion at 30 and 50 %, hip
flexion at 50 %, fatigue_model 2, plus the checks that make the comparisons able to fail.
About 6 s.

The literature numbers are typed here from the papers' tables, not taken from the module
(which must hold the same ones, first test):
- Frey-Law & Avin (2010), Ergonomics 53:109-129, Table 2, power models ET = b0 f^b1 (s);
- Frey-Law, Looft & Heitsman (2012), J Biomech 45:1803-1808, Table 1, the three-compartment
  (3CC) F and R fitted to those curves, with L_D = L_R = 10 /s (Xia & Frey-Law 2008). The
  paper draws its predicted ETs (its figures) and does not tabulate them: they are computed
  here from its F, R with the model's closed form, typed below (``published_3cc_et``).

Tolerances:
- the main agonist's capacity against the 3CC with the same F, R: 0.5 % (the same model,
  integrated otherwise: measured 1e-5);
- the joint's fatigued maximum against the same: 5 %. The joint's maximum is not capacity
  times T0: passive forces and the antagonists' minimum forces do not tire, so the crossing
  moves, most where capacity falls slowly (knee 10 %: -4.4 %, 20 %: -1.6 %; ankle +0.3 %);
- against the power models at 20-70 %: 29 %, the smaller end of the spread of the empirical
  ET that Frey-Law et al. (2012, Discussion) give for the 2010 meta-analysis (95 % prediction
  interval 29-47 % from the mean curve). The published 3CC fit itself departs from these curves
  by up to 24 % there (ankle 50 %: 178.9 s against 144.7 s). At 80-90 % a 3CC with a constant
  F ends well before the power curve, for Frey-Law's parameters as for ours (knee 80 %: 17.0 s
  against 29.5 s), so there only that ours is short like theirs is tested.
The hip has no curve of its own in either paper: its flexors have the "general" F, R, and
rectus femoris the knee's, so its joint ET lies between the two 3CC predictions, and it is
compared with the pooled power model.
"""
import math

import numpy as np
import pytest
from fmpy import read_model_description

from myofmu_tools.experiments import endurance as en
# Frey-Law & Avin (2010), Table 2: (b0, b1), ET = b0 f^b1 s, f a fraction of MVC.
FREY_LAW_AVIN_2010 = {"knee": (19.38, -1.88), "ankle": (34.71, -2.06), "pooled": (21.92, -1.98)}
# Frey-Law, Looft & Heitsman (2012), Table 1: (F, R) in 1/s.
FREY_LAW_2012 = {"knee": (0.01500, 0.00149), "ankle": (0.00589, 0.00058),
                 "general": (0.00970, 0.00091)}
L = 10.0
# which curve and which rates each joint is held to
CURVE = {"knee": ("knee", "knee"), "ankle": ("ankle", "ankle"), "hip": ("pooled", "general")}

TOL_AGONIST = 0.005
TOL_JOINT = 0.05
TOL_POWER = 0.29

CASES = [("knee", 0.2), ("knee", 0.4), ("knee", 0.6), ("knee", 0.8), ("ankle", 0.3),
         ("ankle", 0.5)]
KNEE_EXTENSORS = ("vas_lat_r", "vas_med_r", "vas_int_r", "rect_fem_r")


def power_model(joint, f):
    b0, b1 = FREY_LAW_AVIN_2010[CURVE[joint][0]]
    return b0 * f ** b1


def published_3cc_et(joint_or_rates, f):
    """ET of Xia & Frey-Law's 3CC held at target load f from rest, failure when MA + MR < f
    (Frey-Law et al. 2012). While MR lasts the controller holds MA at f L/(L + F), so
    dMF/dt = F_e f - R MF with F_e = F L/(L + F): MF reaches 1 - f at
    -ln(1 - R (1 - f)/(F_e f))/R, after the controller's start-up 1/L."""
    F, R = FREY_LAW_2012[CURVE[joint_or_rates][1]] if joint_or_rates in CURVE \
        else FREY_LAW_2012[joint_or_rates]
    fe = F * L / (L + F)
    return -math.log(1 - R * (1 - f) / (fe * f)) / R + 1 / L


def rel(a, b):
    return a / b - 1.0


@pytest.fixture(scope="module")
def fmu(fmu_path):
    with en.Extracted(fmu_path) as ex:
        yield ex.dir


@pytest.fixture(scope="module")
def holds(fmu):
    return {(j, f): en.hold(fmu, j, f, model=2) for j, f in CASES + [("hip", 0.5)]}


def test_the_study_and_the_fmu_use_the_cited_numbers(fmu_path):
    assert en.POWER_MODELS == FREY_LAW_AVIN_2010
    assert en.FREY_LAW_2012 == FREY_LAW_2012
    assert en.GAIN == L and en.PI_SPREAD == TOL_POWER
    assert {j: (en.JOINTS[j].power, en.JOINTS[j].rates) for j in CURVE} == CURVE
    # the FMU's default rates of the muscles held are the published ones
    start = {v.name: float(v.start) for v in read_model_description(str(fmu_path)).modelVariables
             if v.name.endswith((".fatigue_rate", ".recovery_rate"))}
    for muscles, rates in ((KNEE_EXTENSORS, "knee"), (("soleus_r", "med_gas_r"), "ankle"),
                           (("iliacus_r", "psoas_r"), "general")):
        for m in muscles:
            assert (start[f"muscle.{m}.fatigue_rate"], start[f"muscle.{m}.recovery_rate"]) \
                == FREY_LAW_2012[rates], m


def test_the_reference_integration_agrees_with_the_closed_form():
    # The study's own RK4 integration of the 3CC (its figure's dashed line and its table's
    # 3CC column), all rates and loads at once; converged (a quarter of the step).
    f = np.tile([0.2, 0.5, 0.9], len(FREY_LAW_2012))
    F, R = (np.repeat([v[k] for v in FREY_LAW_2012.values()], 3) for k in (0, 1))
    et = en.three_compartment_et(F, R, f)
    closed = [published_3cc_et(rates, x) for rates in FREY_LAW_2012 for x in (0.2, 0.5, 0.9)]
    assert np.allclose(et, closed, rtol=0, atol=5e-3)
    assert np.allclose(en.three_compartment_et(F[:2], R[:2], [0.5, 0.9], h=0.025), et[1:3],
                       rtol=0, atol=1e-3)


@pytest.mark.parametrize("joint, f", CASES)
def test_fatigue_model_2_against_the_published_three_compartment(holds, joint, f):
    h = holds[(joint, f)]
    ref = published_3cc_et(joint, f)
    assert abs(rel(h.et_agonist, ref)) < TOL_AGONIST, (h.et_agonist, ref)
    assert abs(rel(h.et, ref)) < TOL_JOINT, (h.et, ref)


@pytest.mark.parametrize("joint, f", CASES)
def test_fatigue_model_2_against_the_power_models(holds, joint, f):
    h, power = holds[(joint, f)], power_model(joint, f)
    if f <= 0.7:
        assert abs(rel(h.et, power)) < TOL_POWER, (h.et, power)
    else:
        # short of the power curve, as the published fit is
        assert h.et < (1 - TOL_POWER) * power and published_3cc_et(joint, f) < power


def test_the_hip_lies_between_its_muscles_rates(holds):
    h = holds[("hip", 0.5)]
    assert abs(rel(h.et_agonist, published_3cc_et("general", 0.5))) < TOL_AGONIST   # iliacus
    assert published_3cc_et("knee", 0.5) < h.et < published_3cc_et("general", 0.5)
    assert abs(rel(h.et, power_model("hip", 0.5))) < TOL_POWER


def test_the_endurance_time_does_not_depend_on_the_step(fmu, holds):
    h = en.hold(fmu, "knee", 0.6, model=2, coarse=5.0, fine=0.1)
    ref = holds[("knee", 0.6)]
    assert abs(h.et - ref.et) < 0.05 and abs(h.et_agonist - ref.et_agonist) < 0.05


def test_the_checks_can_fail(fmu):
    ref = published_3cc_et("knee", 0.4)
    # Fatigue off: no endurance limit at all.
    off = en.hold(fmu, "knee", 0.6, model=0, limit=600.0)
    assert math.isinf(off.et) and math.isinf(off.et_agonist)
    # Half the knee extensors' fatigue rate: the agonist outlasts the published 3CC by far
    # more than the 0.5 % allowed, and the joint by more than 5 %.
    F, R = FREY_LAW_2012["knee"]
    slow = {f"muscle.{m}.fatigue_rate": F / 2 for m in KNEE_EXTENSORS}
    h = en.hold(fmu, "knee", 0.4, model=2, parameters=slow)
    assert rel(h.et_agonist, ref) > 0.5 and rel(h.et, ref) > TOL_JOINT
    # The ankle's rates on the knee extensors: the knee then holds 2.5 times as long as the
    # knee's power curve says, far outside the 29 % (the tolerance tells the joints apart).
    Fa, Ra = FREY_LAW_2012["ankle"]
    ankle = {f"muscle.{m}.{k}": v for m in KNEE_EXTENSORS
             for k, v in (("fatigue_rate", Fa), ("recovery_rate", Ra))}
    h = en.hold(fmu, "knee", 0.4, model=2, parameters=ankle)
    assert rel(h.et, power_model("knee", 0.4)) > 1.0


def test_the_giat_model_tires_only_above_its_threshold(fmu):
    # fatigue_model 1 (Komura's Giat pH): a drive of f, at or below fatigue_threshold 0.5,
    # never tires; above it the leg gives out sooner than the 3CC says, at every joint alike.
    below = en.hold(fmu, "knee", 0.5, model=1, limit=600.0)
    above = en.hold(fmu, "knee", 0.6, model=1)
    assert math.isinf(below.et)
    assert 0 < above.et < published_3cc_et("knee", 0.6)
