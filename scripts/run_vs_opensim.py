#!/usr/bin/env python3
"""`myofmu run` against OpenSim's InverseDynamicsTool, StaticOptimization and JointReaction on
the shared trial, timed in the same script.

The command line of myofmu_tools.opensim.run_vs_opensim (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.opensim.run_vs_opensim import main

if __name__ == "__main__":
    raise SystemExit(main())
