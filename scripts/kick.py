#!/usr/bin/env python3
"""Komura et al. (1999): a kick at full effort repeated 150 times, tiring (Table 5, Figure 22).

The command line of myofmu_tools.experiments.kick (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.experiments.kick import main

if __name__ == "__main__":
    raise SystemExit(main())
