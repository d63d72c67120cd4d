#!/usr/bin/env python3
"""OpenSim 4.6 accelerations of the right leg at random states (for the Rust tests).

The command line of myofmu_tools.opensim_forward (`--help`).
"""
from myofmu_tools.opensim_forward import main

if __name__ == "__main__":
    raise SystemExit(main())
