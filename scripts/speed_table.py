#!/usr/bin/env python3
"""Benchmark: every criterion x tendon x capacity_mode cell through the C ABI, with OpenSim's
StaticOptimization timed in the same run (not a test).

The command line of myofmu_tools.bench.speed_table (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.bench.speed_table import main

if __name__ == "__main__":
    raise SystemExit(main())
