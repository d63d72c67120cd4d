#!/usr/bin/env python3
"""Sweeps over subjects and pedal designs on Dask (one task per run, rows to Parquet).

The command line of myofmu_tools.experiments.sweep (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.experiments.sweep import main

if __name__ == "__main__":
    raise SystemExit(main())
