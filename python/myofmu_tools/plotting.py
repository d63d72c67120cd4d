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


def save(fig, path, dpi: int = 110, say: bool = True):
    """Lay out, write (making the folder) and close a figure; print where it went."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    path = Path(path)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    if say:
        print("wrote", path)
    return path
