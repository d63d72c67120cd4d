#!/usr/bin/env python3
"""The direction of the foot force on the clutch pedal by two criteria, over the pedal travel.

The command line of myofmu_tools.experiments.pedal_direction (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.experiments.pedal_direction import main

if __name__ == "__main__":
    raise SystemExit(main())
