"""One FMU for every subject (issue 14, point 1): the default FMU (generic gait2392) with its
String parameter ``model`` set to data/subject01_r.json gives, along the subject01 walking
trial, every Real output bit for bit as the FMU built from that file (``subject_fmu``), and
they differ from the built-in model's; ``model_hash`` names the data each instance runs.
"""
from pathlib import Path

import numpy as np

from myofmu_tools.fmu.runner import LegFMU, trial_inputs
from conftest import reference

ROOT = Path(__file__).resolve().parents[2]
SUBJECT = ROOT / "data" / "subject01_r.json"


def fnv1a64(text: str) -> str:
    h = 0xCBF29CE484222325
    for b in text.encode():
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def test_a_loaded_subject_is_the_subject_built_in(fmu_path, subject_fmu):
    trial = trial_inputs(reference("trial", "subject01_walk1_inputs.csv"))
    rows = slice(0, 300)
    table = {n: np.asarray(v)[rows] for n, v in trial.items()}
    first = {n: table[n][0] for n in table if n != "time"}
    runs = {}
    for name, path, strings in [("loaded", fmu_path, {"model": str(SUBJECT)}),
                                ("built", subject_fmu, None),
                                ("generic", fmu_path, None)]:
        with LegFMU(path, instance=name, start_time=float(table["time"][0]),
                    initial_inputs=first, strings=strings) as leg:
            runs[name] = leg.run(table)
            runs[name]["model_hash"] = leg.get_string(["model_hash"])[0]
    names = [n for n in runs["built"] if n not in ("time", "model_hash")]
    assert len(names) > 700
    for n in names:
        assert np.array_equal(runs["loaded"][n], runs["built"][n]), n
    assert runs["loaded"]["model_hash"] == runs["built"]["model_hash"] == fnv1a64(SUBJECT.read_text())
    assert runs["generic"]["model_hash"] != runs["loaded"]["model_hash"]
    # The generic model is another body: its torques differ by newton metres.
    diff = max(float(np.max(np.abs(runs["generic"][n] - runs["loaded"][n])))
               for n in names if n.startswith("tau."))
    assert diff > 1.0, diff
