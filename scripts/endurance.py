#!/usr/bin/env python3
"""Endurance times of sustained isometric holds (knee, ankle, hip) against Frey-Law & Avin (2010)
and the three-compartment predictions of Frey-Law, Looft & Heitsman (2012).

The command line of myofmu_tools.experiments.endurance (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.experiments.endurance import main

if __name__ == "__main__":
    raise SystemExit(main())
