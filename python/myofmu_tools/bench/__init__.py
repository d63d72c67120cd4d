"""Benchmarks (not tests). fmpy_step: one FMU step's calls through fmpy, timed from Python,
beside OpenSim's inverse dynamics (myofmu-bench-fmpy). abi: the FMU through the C ABI with
examples/abi_table, no Python in the loop: every criterion x tendon x capacity_mode cell
beside OpenSim's StaticOptimization (myofmu-speed-table), one cell against the number of
muscles (myofmu-size-scaling)."""
