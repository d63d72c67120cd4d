#!/usr/bin/env python3
"""Plot hip, knee and ankle reaction forces under the six recruitment criteria.

The command line of myofmu_tools.plots.criteria_reactions (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.plots.criteria_reactions import main

if __name__ == "__main__":
    raise SystemExit(main())
