#!/usr/bin/env python3
"""Benchmark: step cost against the number of muscles (synthetic variants of gait2392; not a test).

The command line of myofmu_tools.bench.size_scaling (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.bench.size_scaling import main

if __name__ == "__main__":
    raise SystemExit(main())
