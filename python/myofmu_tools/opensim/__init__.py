"""What re-runs OpenSim 4.6 (the optional ``opensim`` package, requirements-opensim.txt) for
the comparisons: tools (OsimLeg: geometry and inverse dynamics in process), bounds and scale
(helper commands of the Rust tests), run (``myofmu run`` beside OpenSim's own tools).

Named after what it wraps; inside, ``import opensim`` is the OpenSim package (absolute
imports), never this sub-package.
"""
