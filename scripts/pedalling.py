#!/usr/bin/env python3
"""Pedalling with and without muscle physiology (paper 003), on a pedal-force profile you give.

The command line of myofmu_tools.experiments.pedalling (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.experiments.pedalling import main

if __name__ == "__main__":
    raise SystemExit(main())
