"""Running the leg FMU from Python through fmpy: ``runner`` (LegFMU, run_table, the shared
trial's input table) and ``fix_trial_inputs`` (that table with the foot load OpenSim applied)."""
