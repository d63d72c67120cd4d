#!/usr/bin/env python3
"""OpenSim 4.6 muscle force bounds of the right leg at moving postures (for the Rust tests).

The command line of myofmu_tools.opensim.bounds (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.opensim.bounds import main

if __name__ == "__main__":
    raise SystemExit(main())
