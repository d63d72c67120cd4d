#!/usr/bin/env python3
"""Main job: run myofmu on the bundled clutch-pedal motion and write a CSV and a plot.

The command line of myofmu_tools.pedal.clutch_pedal (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.pedal.clutch_pedal import main

if __name__ == "__main__":
    raise SystemExit(main())
