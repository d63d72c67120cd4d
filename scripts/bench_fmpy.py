#!/usr/bin/env python3
"""Benchmark: the cost of one FMU step through fmpy on the subject01 trial (not a test).

The command line of myofmu_tools.bench.fmpy_step (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.bench.fmpy_step import main

if __name__ == "__main__":
    raise SystemExit(main())
