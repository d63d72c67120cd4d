"""Where the project's files are: the checkout, the default FMU, ../shared reference data.

The package is installed editable, so this file sits in ``<checkout>/python/myofmu_tools``.
"""
from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_FMU = ROOT / "target" / "fmu" / "myofmu.fmu"
# The left-leg FMU (data/gait2392_l.json) in a target directory of its own: the main job's.
LEFT_MODEL = "data/gait2392_l.json"
LEFT_TARGET = ROOT / "target" / "left"
LEFT_FMU = LEFT_TARGET / "fmu" / "myofmu.fmu"
# ../shared beside the project, or $MYOFMU_SHARED
SHARED = Path(os.environ.get("MYOFMU_SHARED", ROOT.parent / "shared"))
REFERENCE = SHARED / "reference" / "opensim"
