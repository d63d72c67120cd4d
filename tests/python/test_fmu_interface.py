"""The FMU as a file: FMI 2.0 validity (fmpy, fmutool), exported symbols, public variable names."""
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from myofmu_tools.pedal import clutch_motion as cm
MUSCLES = """glut_med1_r glut_med2_r glut_med3_r glut_min1_r glut_min2_r glut_min3_r semimem_r
semiten_r bifemlh_r bifemsh_r sar_r add_long_r add_brev_r add_mag1_r add_mag2_r add_mag3_r tfl_r
pect_r grac_r glut_max1_r glut_max2_r glut_max3_r iliacus_r psoas_r quad_fem_r gem_r peri_r
rect_fem_r vas_med_r vas_int_r vas_lat_r med_gas_r lat_gas_r soleus_r tib_post_r flex_dig_r
flex_hal_r tib_ant_r per_brev_r per_long_r per_tert_r ext_dig_r ext_hal_r""".split()

FMI2_FUNCTIONS = {
    # common to ME and CS (25)
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
    "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString",
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    # co-simulation (9)
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep",
    "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


def test_the_34_fmi2_functions():
    assert len(FMI2_FUNCTIONS) == 34


@pytest.fixture(scope="module")
def md(fmu_path):
    return read_model_description(str(fmu_path))


def test_fmpy_validate_reports_nothing(fmu_path):
    problems = validate_fmu(str(fmu_path))
    assert problems == [], "\n".join(problems)


def test_fmutool_check_passes(fmu_path):
    exe = Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(exe), "-input", str(fmu_path), "-check"], capture_output=True, text=True)
    log = r.stdout + r.stderr
    errors = [l for l in log.splitlines() if l.startswith("ERROR")]
    assert r.returncode == 0 and not errors, log[-6000:]


def test_shared_library_exports_exactly_the_fmi2_functions(fmu_path, tmp_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = z.namelist()
        so = "binaries/linux64/myofmu.so"
        assert so in names, f"{so} not in the FMU: {[n for n in names if n.startswith('binaries/')]}"
        z.extract(so, tmp_path)
    r = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / so)],
                       capture_output=True, text=True, check=True)
    symbols = set()
    for line in r.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[1] != "A":   # 'A': version-definition entries, not symbols
            symbols.add(parts[2].split("@")[0])
    assert symbols == FMI2_FUNCTIONS, (f"missing {sorted(FMI2_FUNCTIONS - symbols)}, "
                                       f"extra {sorted(symbols - FMI2_FUNCTIONS)[:40]}")


def test_co_simulation_fmu_named_myofmu(md):
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == "myofmu"


def test_inputs_are_the_public_interface(md):
    inputs = {v.name: v for v in md.modelVariables if v.causality == "input"}
    motion = set(cm.input_names())
    assert motion <= set(inputs)
    # Besides the motion and foot load: the capacity and exertion task inputs, the foot
    # contact target (motion_input = 1), the pad (foot_load = 1) and the excitations
    # (dynamics = 1), one per muscle.
    rest = set(inputs) - motion
    assert rest and all(n.startswith(("task.", "contact.", "pad.", "excitation.")) for n in rest), sorted(rest)[:8]
    muscles = {v.name.split(".")[1] for v in md.modelVariables if v.name.endswith(".activation")}
    assert {n for n in rest if n.startswith("excitation.")} == {f"excitation.{m}" for m in muscles}
    assert {"task.hip_axis.z", "task.foot_direction.y", "task.exertion.hip_flexion_r",
            "task.torque_ratio.knee_angle_r", "task.qdd_ratio.ankle_angle_r"} <= rest
    assert {f"contact.{k}.{a}" for k in ("position", "velocity", "acceleration") for a in "xyz"} <= rest
    assert {"contact.pitch", "contact.pitch_rate", "contact.pitch_acceleration"} <= rest
    assert {"pad.normal.x", "pad.normal.y", "pad.normal.z", "pad.normal_force", "pad.friction"} <= rest
    assert all(v.type == "Real" for v in inputs.values())


def test_derivatives_parameter(md):
    v = {v.name: v for v in md.modelVariables}.get("derivatives")
    assert v is not None, "no parameter `derivatives`"
    assert v.causality == "parameter" and v.type == "Integer"
    assert int(v.start) in (0, 1)


def test_outputs_are_the_public_interface(md):
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    for c in cm.LEG:
        assert f"tau.{c}" in outputs
    assert not any(n.startswith("tau.pelvis") for n in outputs)
    for m in MUSCLES:
        assert f"muscle.{m}.length" in outputs
        assert f"muscle.{m}.speed" in outputs
    arms = [n for n in outputs if ".moment_arm." in n]
    assert arms, "no muscle.<name>.moment_arm.<coord> outputs"
    for n in arms:
        _, m, _, c = n.split(".")
        assert m in MUSCLES and c in cm.LEG, n
    # every muscle has a moment arm about some coordinate it crosses
    assert {n.split(".")[1] for n in arms} == set(MUSCLES)
    muscles = {n.split(".")[1] for n in outputs if n.startswith("muscle.")}
    assert muscles == set(MUSCLES)


def test_documentation_licences_and_attribution_are_in_the_fmu(fmu_path, md):
    """An engineer who receives only the .fmu can read what every variable means, under which
    licences the software and the model data are, and whom to credit."""
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
        for f in ["index.html", "_main.html", "LICENSE-MIT.txt", "LICENSE-APACHE.txt",
                  "ATTRIBUTION.txt"]:
            assert f"documentation/{f}" in names, sorted(names)
        html = z.read("documentation/index.html").decode()
        mit = z.read("documentation/LICENSE-MIT.txt").decode()
        apache = z.read("documentation/LICENSE-APACHE.txt").decode()
        attribution = z.read("documentation/ATTRIBUTION.txt").decode()
        model = z.read("resources/gait2392_r.json").decode()
    root = Path(__file__).resolve().parents[2]
    assert mit == (root / "LICENSE-MIT").read_text()
    assert apache == (root / "LICENSE-APACHE").read_text()
    assert "Apache License" in apache and "Version 2.0" in apache
    # Every variable is named in the documentation, with its description.
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html, v.name
    assert "criterion" in html and "capacity_mode" in html
    # The model data's licence and credit: in the attribution, the page, the data's own
    # header and the modelDescription.
    for text in (attribution, html, model):
        assert "CC BY 3.0" in text and "Delp" in text, text[:300]
    assert "MIT" in md.license and "Apache-2.0" in md.license and "CC BY 3.0" in md.license
    assert "CC BY 3.0" in md.copyright and md.author


def test_description_names_what_the_fmu_computes(md):
    d = md.description
    for what in ["inverse-dynamics", "moment arms", "muscle forces", "static optimisation",
                 "joint reaction", "maximal joint torques", "foot forces", "fatigue",
                 "right leg", "43 muscles", "3DGaitModel2392_r"]:
        assert what in d, (what, d)


def test_angles_display_in_degrees(md):
    units = {u.name: u for u in md.unitDefinitions}
    for unit, display in [("rad", "deg"), ("rad/s", "deg/s"), ("rad/s2", "deg/s2")]:
        du = {d.name: d for d in units[unit].displayUnits}
        assert display in du, (unit, list(du))
        assert abs(du[display].factor - 180.0 / 3.141592653589793) < 1e-12
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["q.knee_angle_r"].displayUnit == "deg"
    assert by_name["qd.hip_flexion_r"].displayUnit == "deg/s"
    assert by_name["qdd.ankle_angle_r"].displayUnit == "deg/s2"
    assert by_name["tau.knee_angle_r"].displayUnit is None  # N.m stays as it is


def test_version_follows_the_crate(md):
    root = Path(__file__).resolve().parents[2]
    cargo = (root / "Cargo.toml").read_text()
    version = cargo.split("[workspace.package]", 1)[1].split('version = "', 1)[1].split('"', 1)[0]
    assert md.version == version
