"""Figures of the reproduction.

One module per group of figures: :mod:`.modal` (Figs. 1-4), :mod:`.control`
(Figs. 5-9), :mod:`.robustness` (Figs. 8, 10-12), :mod:`.assumptions` (the
assumption map and the stability boundary). Each function takes arrays
(never file paths) and returns a :class:`matplotlib.figure.Figure`; the
workflow scripts save it.

Importing the package leaves matplotlib's backend alone (an interactive
session keeps its own); the workflow runs its figure jobs with
``MPLBACKEND=Agg``.
"""

from __future__ import annotations

import matplotlib.pyplot as plt


def apply_style(style: str = "default") -> None:
    """Set the matplotlib style used by every figure.

    Parameters
    ----------
    style : str
        A matplotlib style name (``"default"``, ``"classic"``, ``"ggplot"``, ...).
    """
    plt.style.use(style)
    plt.rcParams.update(
        {
            "figure.figsize": (7.0, 4.5),
            "axes.grid": True,
            "grid.alpha": 0.3,
            "savefig.bbox": "tight",
            "font.size": 10,
        }
    )
