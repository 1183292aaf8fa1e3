"""Figures of the assumption study: the map of claims against scenarios, and the stability boundary.

Each function takes arrays and returns a :class:`matplotlib.figure.Figure`.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from numpy.typing import ArrayLike

__all__ = ["MAP_COLOURS", "plot_assumption_map", "plot_stability_boundary"]

#: Colours of the map's cells: does not hold, holds, not evaluated.
MAP_COLOURS = {"does not hold": "#d95f02", "holds": "#1b9e77", "not evaluated": "#d9d9d9"}


def plot_assumption_map(status: ArrayLike, claims: Sequence[str], scenarios: Sequence[str], *,
                        title: str = "", highlight: str | None = None) -> Figure:
    """The map: claims (rows) against scenarios (columns), holds / does not / not evaluated.

    Parameters
    ----------
    status : array_like, shape (n_claims, n_scenarios)
        1 (holds), 0 (does not hold) or NaN (not evaluated).
    claims : sequence of str
        Row labels (short claim names with their paper section).
    scenarios : sequence of str
        Column labels.
    title : str, optional
        Figure title.
    highlight : str, optional
        A scenario whose column label is set in bold (the best scenario).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_assumption_map([[1, 0], [np.nan, 1]], ["a (6.2)", "b (6.3)"], ["paper", "s"], highlight="s")
    >>> [t.get_text() for t in fig.axes[0].get_xticklabels()]
    ['paper', 's']
    """
    S = np.asarray(status, dtype=float)
    if S.shape != (len(claims), len(scenarios)):
        raise ValueError(f"status must have shape ({len(claims)}, {len(scenarios)}), got {S.shape}")
    codes = np.where(np.isnan(S), 2, S).astype(int)
    fig, ax = plt.subplots(figsize=(2.5 + 0.35 * len(scenarios) + 0.055 * max(map(len, claims), default=10),
                                    1.6 + 0.24 * len(claims)))
    ax.imshow(codes, cmap=ListedColormap(list(MAP_COLOURS.values())), vmin=-0.5, vmax=2.5, aspect="auto",
              interpolation="nearest")
    ax.set_xticks(range(len(scenarios)), scenarios, rotation=60, ha="right", fontsize=7)
    ax.set_yticks(range(len(claims)), claims, fontsize=7)
    for lab in ax.get_xticklabels():
        if lab.get_text() == highlight:
            lab.set_fontweight("bold")
    ax.set_xticks(np.arange(-0.5, len(scenarios)), minor=True)
    ax.set_yticks(np.arange(-0.5, len(claims)), minor=True)
    ax.grid(False)
    ax.grid(which="minor", color="white", linewidth=1.0)
    ax.tick_params(which="minor", length=0)
    ax.legend(handles=[Patch(color=c, label=k) for k, c in MAP_COLOURS.items()], loc="lower left",
              bbox_to_anchor=(0.0, 1.0), ncol=3, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def plot_stability_boundary(lines: Mapping[str, Mapping[str, tuple[ArrayLike, ArrayLike]]], *,
                            low: float, high: float, title: str = "",
                            no_controller: Mapping[str, Sequence[float]] | None = None) -> Figure:
    """The critical damping ratio of the higher modes against the effort weight, one panel per controller.

    Parameters
    ----------
    lines : mapping
        ``controller -> {line label -> (effort weights, critical ratios)}``;
        a ratio 0 (stable down to ``low``) is drawn at ``low`` with a
        downward triangle, NaN (unstable up to ``high``) at ``high`` with an
        upward one.
    low, high : float
        The bracket of the bisection.
    title : str, optional
        Figure title.
    no_controller : mapping, optional
        ``line label -> effort weights`` of the scenarios without a certified
        controller, drawn in every panel as crosses above the bracket.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = plot_stability_boundary({"robust": {"Rayleigh": ([1e-8, 1e-7], [0.002, 0.0])}}, low=1e-6, high=1.0)
    >>> [ax.get_title() for ax in fig.axes]
    ['robust']
    """
    ctrls = list(lines) or ["nominal", "robust"]
    no_controller = dict(no_controller or {})
    fig, axes = plt.subplots(1, max(len(ctrls), 1), figsize=(3.2 * max(len(ctrls), 1) + 1.0, 4.0),
                             sharey=True, squeeze=False)
    labels = sorted({lab for c in ctrls for lab in lines.get(c, {})} | set(no_controller))
    colours = {lab: plt.get_cmap("tab10")(i % 10) for i, lab in enumerate(labels)}
    for ax, c in zip(axes[0], ctrls):
        for lab, w in no_controller.items():
            ax.plot(w, [high * 1.5] * len(w), "x", color=colours[lab], markersize=9, linestyle="none",
                    label=f"{lab}: no certified controller")
        for lab, (w, z) in lines.get(c, {}).items():
            w, z = np.asarray(w, float), np.asarray(z, float)
            order = np.argsort(w)
            w, z = w[order], z[order]
            shown = np.where(np.isnan(z), high, np.where(z == 0, low, z))
            ax.plot(w, shown, "-o", color=colours[lab], label=lab, markersize=4)
            for sel, marker in ((z == 0, "v"), (np.isnan(z), "^")):
                ax.plot(w[sel], shown[sel], marker, color=colours[lab], markersize=9, linestyle="none")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(low / 2, high * 3)
        ax.set_title(c)
        ax.set_xlabel("control.effort_weight (m/V)")
    axes[0][0].set_ylabel("critical damping ratio of modes above the design model")
    handles, labs = axes[0][0].get_legend_handles_labels()
    for ax in axes[0][1:]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labs:
                handles.append(h)
                labs.append(lab)
    fig.legend(handles, labs, loc="lower center", ncol=min(len(labs), 3), fontsize=7, frameon=False,
               bbox_to_anchor=(0.5, -0.02))
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0.08 + 0.03 * (len(labs) // 3), 1, 1))
    return fig
