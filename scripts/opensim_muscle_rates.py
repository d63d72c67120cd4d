#!/usr/bin/env python3
"""OpenSim 4.6 muscle state derivatives of the right leg at random states (for the Rust tests).

The command line of myofmu_tools.opensim_muscle_rates (`--help`).
"""
from myofmu_tools.opensim_muscle_rates import main

if __name__ == "__main__":
    raise SystemExit(main())
