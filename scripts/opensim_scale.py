#!/usr/bin/env python3
"""OpenSim 4.6 scaling with manual factors and what the scaled model gives (for the Rust tests).

The command line of myofmu_tools.opensim.scale (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.opensim.scale import main

if __name__ == "__main__":
    raise SystemExit(main())
