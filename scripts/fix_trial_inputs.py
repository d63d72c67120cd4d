#!/usr/bin/env python3
"""Write a copy of the shared trial inputs with the right-foot load filled in.

The command line of myofmu_tools.fmu.fix_trial_inputs (`--help`); the package is installed by scripts/setup.sh.
"""
from myofmu_tools.fmu.fix_trial_inputs import main

if __name__ == "__main__":
    raise SystemExit(main())
