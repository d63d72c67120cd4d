"""Figures drawn from files that other parts write: capacity_polygon and fatigue (the Rust
tests' CSVs), criteria_reactions (examples/criteria_reactions), run (a ``myofmu run``'s .sto
files beside OpenSim's results)."""
