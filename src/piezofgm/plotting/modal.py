"""Figures 1-4: beam configuration, frequencies against n, mode shapes, uncontrolled responses.

Every function takes arrays (never file paths) and returns a
:class:`matplotlib.figure.Figure`; call :func:`piezofgm.plotting.apply_style`
first.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle
from numpy.typing import ArrayLike

from piezofgm.beam.fe import BOUNDARY_ENDS

__all__ = ["SUPPORT_DRAWINGS", "plot_beam_configuration", "plot_frequency_sweep", "plot_mode_shapes",
           "plot_uncontrolled_responses"]


def _clamp(ax, x: float, side: int, L: float, ztop: float) -> None:
    """A hatched wall at the end ``x`` (``side`` +1: the beam lies at larger x)."""
    dx = 0.02 * L
    ax.add_patch(Rectangle((x - (dx if side > 0 else 0), -1.6 * ztop), dx, 3.2 * ztop,
                           facecolor="none", edgecolor="k", hatch="////", lw=0.8))


def _pin(ax, x: float, side: int, L: float, ztop: float, roller: bool = False) -> None:
    """A triangle under the end ``x``: filled (pinned) or open on a line (roller)."""
    s, span = 0.025 * L, 2 * ztop
    ax.add_patch(Polygon([[x, -ztop], [x - s / 2, -ztop - 0.9 * span],
                          [x + s / 2, -ztop - 0.9 * span]], closed=True,
                         facecolor="white" if roller else "0.5", edgecolor="k"))
    if roller:
        ax.plot([x - s / 2, x + s / 2], [-ztop - 1.05 * span] * 2, "k-", lw=1.0)


def _roller(ax, x: float, side: int, L: float, ztop: float) -> None:
    _pin(ax, x, side, L, ztop, roller=True)


def _free(ax, x: float, side: int, L: float, ztop: float) -> None:
    """A free end: nothing to draw."""


#: How Fig. 1 draws each kind of support of :data:`piezofgm.beam.fe.SUPPORTS`:
#: ``f(ax, x, side, L, ztop)`` (a new kind needs an entry here).
SUPPORT_DRAWINGS = {"clamped": _clamp, "pinned": _pin, "roller": _roller, "free": _free}


def plot_beam_configuration(length: float, width: float, thickness: float,
                            piezo_thickness: float, boundary: str, disturbance_x: float,
                            output_x: float) -> Figure:
    """Figure 1: side view and cross-section of the beam, drawn to the given dimensions.

    The side view uses an exaggerated vertical scale (stated in the axis
    label) since the beam is slender; the cross-section is to scale.

    Parameters
    ----------
    length, width, thickness : float
        Beam length, width and host thickness, m.
    piezo_thickness : float
        Thickness of each piezo layer, m (0: no layers drawn).
    boundary : str
        A boundary condition of :data:`piezofgm.beam.fe.BOUNDARY_ENDS`; each
        end's support is drawn by :data:`SUPPORT_DRAWINGS`.
    disturbance_x, output_x : float
        Positions of the disturbance force and of the output, m.
    """
    fig, (ax, axc) = plt.subplots(1, 2, figsize=(10.0, 3.6),
                                  gridspec_kw={"width_ratios": [4.0, 1.0]})
    h, tp, L = thickness, piezo_thickness, length
    vscale = max(1.0, 0.12 * L / (h + 2 * tp))  # exaggeration of the vertical axis
    def rect(a, z1, z2, x0, x1, **kw):
        a.add_patch(Rectangle((x0, z1 * vscale_a(a)), x1 - x0, (z2 - z1) * vscale_a(a), **kw))
    def vscale_a(a):
        return vscale if a is ax else 1.0
    rect(ax, -h / 2, h / 2, 0, L, facecolor="0.75", edgecolor="k", lw=0.8, label="FGM host")
    if tp > 0:
        rect(ax, h / 2, h / 2 + tp, 0, L, facecolor="tab:red", edgecolor="k", lw=0.6,
             label="piezo actuator (top)")
        rect(ax, -h / 2 - tp, -h / 2, 0, L, facecolor="tab:blue", edgecolor="k", lw=0.6,
             label="piezo sensor (bottom)")
    ztop = (h / 2 + tp) * vscale
    span = 2 * ztop
    # supports: one drawing per kind of support of each end (beam.fe.BOUNDARY_ENDS)
    if boundary not in BOUNDARY_ENDS:
        raise ValueError(f"boundary must be one of {tuple(BOUNDARY_ENDS)}, got {boundary!r}")
    for x, side, support in zip((0.0, L), (1, -1), BOUNDARY_ENDS[boundary]):
        SUPPORT_DRAWINGS[support](ax, x, side, L, ztop)
    ax.annotate("f(t)", xy=(disturbance_x, ztop), xytext=(disturbance_x, ztop + 1.6 * span),
                arrowprops={"arrowstyle": "->", "lw": 1.5}, ha="center")
    ax.plot([output_x], [0.0], "k*", ms=10, label=f"output y at x = {output_x:g} m")
    ax.set_xlim(-0.06 * L, 1.06 * L)
    ax.set_ylim(-ztop - 2.4 * span, ztop + 2.6 * span)
    ax.set_xlabel("x (m)")
    ax.set_ylabel(f"z (m, x{vscale:.0f})" if vscale > 1 else "z (m)")
    ax.set_title(f"Side view: L = {L:g} m, h = {h:g} m, t_p = {tp:g} m ({boundary})")
    ax.legend(loc="lower center", ncol=4, fontsize=8, frameon=False)
    ax.grid(False)
    # cross-section to scale
    b = width
    rect(axc, -h / 2, h / 2, -b / 2, b / 2, facecolor="0.75", edgecolor="k", lw=0.8)
    if tp > 0:
        rect(axc, h / 2, h / 2 + tp, -b / 2, b / 2, facecolor="tab:red", edgecolor="k", lw=0.6)
        rect(axc, -h / 2 - tp, -h / 2, -b / 2, b / 2, facecolor="tab:blue", edgecolor="k", lw=0.6)
    m = 0.15 * max(b, h + 2 * tp)
    axc.set_xlim(-b / 2 - m, b / 2 + m)
    axc.set_ylim(-h / 2 - tp - m, h / 2 + tp + m)
    axc.set_aspect("equal")
    axc.set_xlabel("y (m)")
    axc.set_ylabel("z (m)")
    axc.set_title(f"Section: b = {b:g} m")
    axc.grid(False)
    fig.tight_layout()
    return fig


def plot_frequency_sweep(n: ArrayLike, f_with: ArrayLike, f_without: ArrayLike,
                         n_table: Sequence[float] | None = None) -> Figure:
    """Figure 2: frequencies of modes 1-3 against n, with and without piezo layers.

    Parameters
    ----------
    n : array_like, shape (N,)
        Volume-fraction indices (``n = 0`` is drawn at the left edge of the log axis).
    f_with, f_without : array_like, shape (modes, N)
        Frequencies, Hz.
    n_table : sequence of float, optional
        n values to mark (e.g. the columns of Table 1).
    """
    n = np.asarray(n, dtype=float)
    fw, fo = np.atleast_2d(f_with), np.atleast_2d(f_without)
    k = fw.shape[0]
    fig, axes = plt.subplots(1, k, figsize=(4.0 * k, 3.8), squeeze=False)
    pos = n > 0
    for i, ax in enumerate(axes[0]):
        ax.semilogx(n[pos], fo[i, pos], "k-", label="without piezo")
        ax.semilogx(n[pos], fw[i, pos], "r--", label="with piezo")
        if np.any(~pos):
            x0 = n[pos].min()
            ax.plot([x0], fo[i, ~pos][:1], "ko", mfc="none", label="n = 0 (no piezo)")
            ax.plot([x0], fw[i, ~pos][:1], "r^", mfc="none", label="n = 0 (with piezo)")
        if n_table is not None:
            for nt in n_table:
                if nt > 0:
                    ax.axvline(nt, color="0.6", lw=0.6, ls=":")
        ax.set_xlabel("volume-fraction index n")
        ax.set_ylabel(f"f{i + 1} (Hz)")
        ax.set_title(f"({chr(97 + i)}) mode {i + 1}")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_mode_shapes(x: ArrayLike, with_piezo: ArrayLike, without_piezo: ArrayLike,
                     n: float) -> Figure:
    """Figure 3: first mode shapes, with and without piezo layers, each normalised to a unit peak.

    Parameters
    ----------
    x : array_like, shape (nx,)
        Axial positions, m.
    with_piezo, without_piezo : array_like, shape (modes, nx)
        Mass-normalised transverse mode shapes.
    n : float
        Volume-fraction index (for the title).
    """
    x = np.asarray(x, dtype=float)
    a, b = np.atleast_2d(with_piezo), np.atleast_2d(without_piezo)
    k = a.shape[0]
    fig, axes = plt.subplots(1, k, figsize=(4.5 * k, 3.6), squeeze=False)
    for i, ax in enumerate(axes[0]):
        sa = a[i] / a[i][np.argmax(np.abs(a[i]))]
        sb = b[i] / b[i][np.argmax(np.abs(b[i]))]
        ax.plot(x, sb, "k-", label="without piezo")
        ax.plot(x, sa, "r--", label="with piezo")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("normalised deflection")
        ax.set_title(f"({chr(97 + i)}) mode {i + 1}, n = {n:g}")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_uncontrolled_responses(t: ArrayLike, envelopes: Mapping[str, ArrayLike],
                                w: ArrayLike, magnitudes_db: Mapping[str, ArrayLike],
                                impulse: float) -> Figure:
    """Figure 4: (a) envelopes of the tip impulse response, (b) |frequency response|.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Times, s.
    envelopes : mapping label -> array (nt,)
        Envelope of the tip deflection (m) after an impulse ``impulse`` (N s),
        drawn as +- envelope.
    w : array_like, shape (nw,)
        Circular frequencies, rad/s.
    magnitudes_db : mapping label -> array (nw,)
        ``20 log10 |y/f|`` with y/f in m/N.
    impulse : float
        Impulse of the disturbance, N s (for the title).
    """
    fig, (a, b) = plt.subplots(1, 2, figsize=(11.0, 4.0))
    for k, (label, env) in enumerate(envelopes.items()):
        env = np.asarray(env)
        (line,) = a.plot(t, env, label=label, lw=1.2, zorder=10 - k)
        a.plot(t, -env, color=line.get_color(), lw=1.2, zorder=10 - k)
    a.set_xlabel("time (s)")
    a.set_ylabel("tip deflection (m)")
    a.set_title(f"(a) envelopes of the impulse response ({impulse:g} N s at the disturbance point)")
    a.legend(fontsize=8)
    for label, mag in magnitudes_db.items():
        b.semilogx(w, mag, label=label, lw=1.0)
    b.set_xlabel("frequency (rad/s)")
    b.set_ylabel("magnitude (dB re 1 m/N)")
    b.set_title("(b) frequency response, force to tip deflection")
    b.legend(fontsize=8)
    fig.tight_layout()
    return fig
