#!/usr/bin/env python3
"""Main job: a seated driver presses a clutch pedal ten times with the left foot, in the loop.

The command line of myofmu_tools.pedal.clutch_loop (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.pedal.clutch_loop import main

if __name__ == "__main__":
    raise SystemExit(main())
