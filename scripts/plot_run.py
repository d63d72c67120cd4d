#!/usr/bin/env python3
"""The figure of a `myofmu run`, from its .sto files (beside OpenSim's results when ../shared
has them).

The command line of myofmu_tools.plots.run (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.plots.run import main

if __name__ == "__main__":
    raise SystemExit(main())
