#!/usr/bin/env python3
"""Co-simulate myofmu with a spring clutch pedal FMU in libcosim (libcosimpy).

The command line of myofmu_tools.pedal.cosim (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.pedal.cosim import main

if __name__ == "__main__":
    raise SystemExit(main())
