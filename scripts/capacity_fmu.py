#!/usr/bin/env python3
"""Capacity and fatigue figures made from the FMU's outputs (fmpy): polygon | fatigue.

The command line of myofmu_tools.experiments.capacity (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.experiments.capacity import main

if __name__ == "__main__":
    raise SystemExit(main())
