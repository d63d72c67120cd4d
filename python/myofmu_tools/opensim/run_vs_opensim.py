"""``myofmu run`` against OpenSim's own tools on the shared subject01 trial, timed in one script.

    .venv/bin/myofmu-run-vs-opensim [--repeat 3]

OpenSim (the ``opensim`` package, in process): InverseDynamicsTool over the 1500 rows, then
StaticOptimization and JointReaction (AnalyzeTool, the shared setups: every 10th row, both
legs' 92 muscles). myofmu: the whole ``myofmu run`` command, as a user starts it (the .osim
imported on the fly, every row: inverse dynamics, static optimisation, reactions, capacity,
fatigue, five files written), the best of ``--repeat`` runs; and the rows/s its summary
line reports. Prints the figures and the ratios.
"""
from __future__ import annotations

import argparse
import re
import tempfile
import time
from pathlib import Path

from myofmu_tools.opensim.run import (myofmu_run, opensim_analyses, opensim_inverse_dynamics,
                                      trial_args)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="myofmu-bench-") as d:
        d = Path(d)
        walls, per_row = [], []
        for k in range(a.repeat):
            t = time.perf_counter()
            r = myofmu_run(trial_args(d / f"m{k}", extra=["--reserve_torque", "0.01"]))
            walls.append(time.perf_counter() - t)
            m = re.search(r"\(([\d.]+) µs a row\)", r.stderr)
            per_row.append(float(m.group(1)) if m else float("nan"))
        _, t_id = opensim_inverse_dynamics(d / "osim")
        t_an = opensim_analyses(d / "osim")
    wall = min(walls)
    print("subject01 walking trial, 1500 rows at 1 kHz (OpenSim's analyses: every 10th row, 151)")
    print(f"  OpenSim InverseDynamicsTool           {t_id:8.2f} s   {1e3 * t_id / 1500:7.2f} ms/row")
    print(f"  OpenSim StaticOptimization            {t_an['so']:8.2f} s   {1e3 * t_an['so'] / 151:7.2f} ms/row")
    print(f"  OpenSim JointReaction                 {t_an['jr']:8.2f} s   {1e3 * t_an['jr'] / 151:7.2f} ms/row")
    total = t_id + t_an["so"] + t_an["jr"]
    print(f"  OpenSim, the three                    {total:8.2f} s")
    print(f"  myofmu run, whole command (best of {a.repeat}) {wall:8.2f} s   "
          f"{1e3 * wall / 1500:7.3f} ms/row, all 1500 rows")
    print(f"  myofmu run, stepping only (its summary) {min(per_row):6.0f} µs/row")
    print(f"  ratio, OpenSim's three tools / myofmu run's command: {total / wall:.0f}")
    print(f"  ratio per row, OpenSim SO / myofmu step: {1e6 * t_an['so'] / 151 / min(per_row):.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
