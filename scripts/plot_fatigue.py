#!/usr/bin/env python3
"""Plot the fatigue models' test output (target/fatigue).

The command line of myofmu_tools.plots.fatigue (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.plots.fatigue import main

if __name__ == "__main__":
    raise SystemExit(main())
