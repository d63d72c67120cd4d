"""matplotlib for files: pyplot with the non-interactive Agg backend."""
from __future__ import annotations


def pyplot():
    """``matplotlib.pyplot`` drawing into files (Agg backend, no display needed).

    Raises ImportError when matplotlib is not installed.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
