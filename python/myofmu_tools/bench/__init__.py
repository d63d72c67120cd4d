"""Benchmarks (not tests): fmpy_step (one FMU step's calls through fmpy, beside OpenSim's
inverse dynamics), speed_table and size_scaling (examples/abi_table through the C ABI: every
criterion x tendon x capacity_mode cell, and one cell against the number of muscles)."""
