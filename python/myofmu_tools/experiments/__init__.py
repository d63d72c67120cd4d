"""The papers' experiments and the studies on them, each a command (``myofmu-<name>``):
kick (Komura 1999's exhaustive kick), endurance (isometric holds against the literature),
capacity (Komura's polygons and the fatigue hold from the FMU), pedal_direction (the
pedal-force study's two criteria), pedalling (paper 003; kautz1991 makes its force
profiles), sweep (populations and pedal designs, Dask)."""
