#!/usr/bin/env python3
"""Plot hip maximal-moment polygons (Komura et al. 1999, Figures 8-11) from a CSV.

The command line of myofmu_tools.plots.capacity_polygon (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.plots.capacity_polygon import main

if __name__ == "__main__":
    raise SystemExit(main())
