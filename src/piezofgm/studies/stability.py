"""Stage ``stability``: the damping of the higher modes below which a controller loses stability.

Each controller of one case (the nominal and robust H-infinity controllers
and every LQG design of the LQR comparison) is closed on the full-order
modal model in which the modes above the design model's (modes
``reduction.modes + 1`` and up, i.e. 3 and up with two kept modes) all have
one damping ratio ``zeta_h``; the kept modes ``1..reduction.modes`` keep the
damping ratios of the modal artifact. The closed loop
(:func:`piezofgm.models.statespace.closed_loop_data`, on the matrices of the
models) is stable when its spectral
abscissa is negative. The critical ratio is where that changes:

1. the closed loop is checked on :data:`SCAN_POINTS` log-spaced ratios of
   the bracket [:data:`RATIO_LOW`, :data:`RATIO_HIGH`]; ``RATIO_LOW`` stands
   for ``zeta_h -> 0+``;
2. stable at every scanned ratio: the critical ratio is 0 (stable down to
   ``0+``); unstable at ``RATIO_HIGH``: it is NaN (no ratio of the bracket
   stabilises the loop);
3. otherwise the largest scanned ratio at which the loop is unstable and the
   next one above it bracket the boundary, which is bisected (geometric
   midpoints) until the bracket is narrower than :data:`RTOL` relative; the
   critical ratio is the bracket's upper end (the smallest ratio found
   stable above every unstable one). ``monotone`` says whether the scan
   found the stable ratios to be one upper interval.

The thresholds are fixed here in advance, not from the results.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

from piezofgm.beam.modal import ModalData, ModalResult
from piezofgm.io.names import Stability as ST
from piezofgm.io.names import Synthesis
from piezofgm.models.statespace import (
    closed_loop_data,
    matrices_from_dataset,
    modal_model,
    model_matrices,
    spectral_abscissa,
)
from piezofgm.synthesis.lqr import controller_matrices_from_dataset

if TYPE_CHECKING:  # the figure's modules load when it is drawn: the stability stage draws nothing
    from matplotlib.figure import Figure

__all__ = ["RATIO_LOW", "RATIO_HIGH", "SCAN_POINTS", "RTOL", "with_higher_damping", "closed_loop_stable",
           "critical_ratio", "stability_boundary", "group_labels", "stability_figure",
           "stability_caption_values"]

#: The lower end of the bracket, standing for a damping ratio -> 0+.
RATIO_LOW = 1e-6
#: The upper end of the bracket (critical damping).
RATIO_HIGH = 1.0
#: Log-spaced ratios checked before the bisection.
SCAN_POINTS = 25
#: Relative width of the final bracket of the bisection.
RTOL = 1e-3


def with_higher_damping(modal: ModalData, ratio: float, kept: int) -> ModalData:
    """The modal data with one damping ratio on every mode above the first ``kept``.

    Examples
    --------
    >>> d = ModalData([1.0, 2.0, 3.0], [0.01, 0.02, 0.03], [1.0] * 3, [1.0] * 3, [1.0] * 3, [1.0] * 3)
    >>> with_higher_damping(d, 0.5, 2).zeta.tolist()
    [0.01, 0.02, 0.5]
    """
    zeta = np.array(modal.zeta, dtype=float)
    zeta[int(kept):] = float(ratio)
    return replace(modal, zeta=zeta)


def closed_loop_stable(modal: ModalData, K, ratio: float, kept: int) -> bool:
    """Whether ``K`` stabilises the full model with ``ratio`` on the modes above ``kept``.

    ``K`` is the controller's matrices ``(A, B, C, D)`` (or a :class:`control.StateSpace`).

    Examples
    --------
    Without control, an undamped mode is not asymptotically stable.

    >>> d = ModalData([1.0], [0.0], [1.0], [1.0], [1.0], [1.0])
    >>> closed_loop_stable(d, ([], [], [], [[0.0]]), 0.0, 0)
    False
    """
    G = modal_model(with_higher_damping(modal, ratio, kept))
    return spectral_abscissa(closed_loop_data(G, model_matrices(K, "K"))) < 0.0


def critical_ratio(stable: Callable[[float], bool], *, low: float = RATIO_LOW, high: float = RATIO_HIGH,
                   points: int = SCAN_POINTS, rtol: float = RTOL) -> dict[str, float | bool]:
    """The ratio below which ``stable(ratio)`` turns False: scan, then bisection (module docstring).

    Parameters
    ----------
    stable : callable
        ``stable(ratio) -> bool``.
    low, high : float
        The bracket (``low`` stands for ``0+``), ``0 < low < high``.
    points : int
        Log-spaced ratios scanned, >= 2.
    rtol : float
        Relative width of the final bracket, > 0.

    Returns
    -------
    dict
        ``critical`` (0: stable down to ``low``; NaN: unstable at ``high``),
        ``bracket_low``, ``bracket_high`` (the final bracket; NaN if none),
        ``stable_low``, ``stable_high`` (at the bracket ends) and
        ``monotone`` (the scanned stable ratios form one upper interval).

    Examples
    --------
    >>> r = critical_ratio(lambda z: z > 0.02)
    >>> abs(r["critical"] / 0.02 - 1) < 1e-3, r["stable_low"], r["monotone"]
    (True, False, True)
    """
    if not 0 < low < high or int(points) < 2 or not rtol > 0:
        raise ValueError(f"need 0 < low < high, points >= 2, rtol > 0; got {low}, {high}, {points}, {rtol}")
    grid = np.geomspace(low, high, int(points))
    ok = np.array([bool(stable(float(z))) for z in grid])
    unstable = np.flatnonzero(~ok)
    out = {"stable_low": bool(ok[0]), "stable_high": bool(ok[-1]),
           "monotone": bool(unstable.size == 0 or not np.any(ok[:unstable[-1]]))}
    if unstable.size == 0:
        return {**out, "critical": 0.0, "bracket_low": np.nan, "bracket_high": np.nan}
    if not ok[-1]:
        return {**out, "critical": np.nan, "bracket_low": np.nan, "bracket_high": np.nan}
    lo, hi = float(grid[unstable[-1]]), float(grid[unstable[-1] + 1])
    while hi / lo - 1 > rtol:
        mid = float(np.sqrt(lo * hi))
        lo, hi = (lo, mid) if stable(mid) else (mid, hi)
    return {**out, "critical": hi, "bracket_low": lo, "bracket_high": hi}


def _controllers(nominal, robust, lqr: xr.Dataset | None) -> dict[str, tuple]:
    out = {c: matrices_from_dataset(K, Synthesis.CONTROLLER) if isinstance(K, xr.Dataset) else model_matrices(K, c)
           for c, K in (("nominal", nominal), ("robust", robust))}
    if lqr is not None:
        out.update({c: K for c, K in controller_matrices_from_dataset(lqr).items() if c.startswith("lqg_")})
    return out


def stability_boundary(modal: ModalResult | xr.Dataset, nominal: tuple | xr.Dataset,
                       robust: tuple | xr.Dataset, lqr: xr.Dataset | None = None, *,
                       modes: int, effort_weight: float) -> xr.Dataset:
    """Per controller, the damping ratio of the higher modes below which the full-model loop is unstable.

    Parameters
    ----------
    modal : ModalResult or xarray.Dataset
        The case's modal data (the full-order model; the modal stage's dataset).
    nominal, robust : xarray.Dataset, (A, B, C, D) or control.StateSpace
        The H-infinity controllers (the synthesis stage's datasets, or the
        controllers' matrices).
    lqr : xarray.Dataset, optional
        The LQR comparison's dataset: its LQG designs (``lqg_<label>``) are checked too.
    modes : int
        Modes of the design model (``reduction.modes``); they keep their damping.
    effort_weight : float
        ``control.effort_weight`` of the designs (stored, for the figure's abscissa).

    Returns
    -------
    xarray.Dataset
        On ``controller``: the critical ratio, its final bracket, stability at
        the bracket's ends and at the modal artifact's own damping, and
        whether the scan was monotone (:class:`piezofgm.io.names.Stability`).

    Raises
    ------
    ValueError
        If ``modes`` is not below the number of modes of the full model
        (there are no higher modes), naming the stage and the case.

    Examples
    --------
    >>> from piezofgm.beam.modal import ModalResult
    >>> d = ModalResult(omega=[1.0, 3.0], zeta=[0.1, 0.01], b_actuator=[1.0, 1.0], b_force=[1.0, 1.0],
    ...                 c_output=[1.0, 1.0], c_sensor=[1.0, 1.0], n=2.0, piezo=True)
    >>> K0 = ([], [], [], [[0.0]])    # no control (the matrices of a zero gain): stable for any ratio > 0
    >>> ds = stability_boundary(d, K0, K0, modes=1, effort_weight=1e-8)
    >>> float(ds.critical_damping_ratio.sel(controller="robust")), int(ds.stable_at_low.sel(controller="robust"))
    (0.0, 1)
    """
    if isinstance(modal, xr.Dataset):
        modal = ModalResult.from_dataset(modal)
    kept = int(modes)
    if not 1 <= kept < modal.n_modes:
        raise ValueError(f"stage stability, n = {float(modal.n):g}: reduction.modes = {kept} leaves no higher "
                         f"mode of the {modal.n_modes}-mode full model")
    Ks = _controllers(nominal, robust, lqr)
    names = list(Ks)
    res = {c: critical_ratio(lambda z, K=K: closed_loop_stable(modal, K, z, kept)) for c, K in Ks.items()}
    G = modal_model(modal)
    design = [int(spectral_abscissa(closed_loop_data(G, Ks[c])) < 0) for c in names]

    def col(key, dtype=float):
        return np.array([res[c][key] for c in names], dtype=dtype)
    data = {
        ST.CRITICAL_RATIO: ST.CRITICAL_RATIO.variable(("controller",), col("critical")),
        ST.BRACKET_LOW: ST.BRACKET_LOW.variable(("controller",), col("bracket_low")),
        ST.BRACKET_HIGH: ST.BRACKET_HIGH.variable(("controller",), col("bracket_high")),
        ST.STABLE_AT_LOW: ST.STABLE_AT_LOW.variable(("controller",), col("stable_low", np.int8)),
        ST.STABLE_AT_HIGH: ST.STABLE_AT_HIGH.variable(("controller",), col("stable_high", np.int8)),
        ST.STABLE_AT_DESIGN: ST.STABLE_AT_DESIGN.variable(("controller",), np.array(design, np.int8)),
        ST.MONOTONE: ST.MONOTONE.variable(("controller",), col("monotone", np.int8)),
        ST.RATIO_LOW: ST.RATIO_LOW.variable((), RATIO_LOW),
        ST.RATIO_HIGH: ST.RATIO_HIGH.variable((), RATIO_HIGH),
        ST.KEPT_MODES: ST.KEPT_MODES.variable((), kept),
        ST.EFFORT_WEIGHT: ST.EFFORT_WEIGHT.variable((), float(effort_weight)),
        ST.N: ST.N.variable((), float(modal.n)),
    }
    return xr.Dataset({str(k): v for k, v in data.items()},
                      coords={ST.CONTROLLER.name: ST.CONTROLLER.coord(np.array(names, dtype=str))})


#: The key along the figure's abscissa; the other keys that vary between scenarios label its lines.
ABSCISSA_KEY = "control.effort_weight"


def group_labels(overrides: Mapping[str, Mapping]) -> dict[str, str]:
    """Per scenario, the line of the stability figure: its overrides of the keys that vary, but the effort weight.

    A key labels the lines if its value (or its absence) differs between the
    scenarios other than the paper case; the scenarios that differ only in
    ``control.effort_weight`` (and the paper case, if they override nothing
    else that varies) share the line ``defaults``.

    Examples
    --------
    >>> ov = {"paper": {}, "a": {"damping.ratio": 0.01, "control.effort_weight": 1e-8, "control.n_values": [2.0]},
    ...       "b": {"damping.ratio": 0.01, "control.effort_weight": 1e-7, "control.n_values": [2.0]},
    ...       "c": {"control.effort_weight": 1e-8, "control.n_values": [2.0]}}
    >>> group_labels(ov)
    {'paper': 'defaults', 'a': 'damping.ratio=0.01', 'b': 'damping.ratio=0.01', 'c': 'defaults'}
    """
    others = [dict(v) for s, v in overrides.items() if s != "paper"]
    keys = sorted({k for v in others for k in v} - {ABSCISSA_KEY})
    missing = object()
    varying = [k for k in keys if len({json.dumps(v.get(k, missing), default=str) for v in others}) > 1]
    return {s: ", ".join(f"{k}={json.dumps(v[k]) if not isinstance(v[k], str) else v[k]}"
                         for k in varying if k in v) or "defaults"
            for s, v in ((s, dict(v)) for s, v in overrides.items())}


def stability_figure(boundaries: Mapping[str, xr.Dataset], overrides: Mapping[str, Mapping], *,
                     style: str = "default", no_controller: Mapping[str, float] | None = None) -> Figure:
    """The critical damping ratio against the effort weight: a panel per controller, a line per scenario group.

    Parameters
    ----------
    boundaries : mapping of str to xarray.Dataset
        Scenario name -> its :func:`stability_boundary` dataset.
    overrides : mapping of str to mapping
        Scenario name -> its dotted overrides (:func:`group_labels` groups them).
    style : str
        Matplotlib style.
    no_controller : mapping of str to float, optional
        Scenario name -> effort weight of the scenarios without a certified
        controller (no stability artifact): crosses above the bracket.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from piezofgm.beam.modal import ModalResult
    >>> d = ModalResult(omega=[1.0, 3.0], zeta=[0.1, 0.01], b_actuator=[1.0, 1.0], b_force=[1.0, 1.0],
    ...                 c_output=[1.0, 1.0], c_sensor=[1.0, 1.0], n=2.0, piezo=True)
    >>> K0 = ([], [], [], [[0.0]])
    >>> ds = stability_boundary(d, K0, K0, modes=1, effort_weight=1e-8)
    >>> fig = stability_figure({"paper": ds}, {"paper": {}, "s": {"x": 1}}, no_controller={"s": 1e-8})
    >>> [ax.get_title() for ax in fig.axes]
    ['nominal', 'robust']
    """
    from piezofgm.plotting import apply_style
    from piezofgm.plotting.assumptions import plot_stability_boundary

    apply_style(style)
    no_controller = dict(no_controller or {})
    labels = group_labels({s: overrides[s] for s in [*boundaries, *no_controller]})
    missing: dict[str, list[float]] = {}
    for s, w in no_controller.items():
        missing.setdefault(labels[s], []).append(float(w))
    lines: dict[str, dict[str, tuple[list, list]]] = {}
    for s, ds in boundaries.items():
        w = float(ds[ST.EFFORT_WEIGHT])
        for c in ds[ST.CONTROLLER].values:
            xs, ys = lines.setdefault(str(c), {}).setdefault(labels[s], ([], []))
            xs.append(w)
            ys.append(float(ds[ST.CRITICAL_RATIO].sel(controller=c)))
    first = next(iter(boundaries.values()), None)
    kept = int(first[ST.KEPT_MODES]) if first is not None else "?"
    n = f"{float(first[ST.N]):g}" if first is not None else "?"
    title = (f"Damping ratio of the modes above the {kept} kept ones below which the loop on the "
             f"full model is unstable, n = {n}\n(down triangle: stable down to {RATIO_LOW:g}; up triangle: "
             f"unstable up to {RATIO_HIGH:g})")
    return plot_stability_boundary(lines, low=RATIO_LOW, high=RATIO_HIGH, title=title, no_controller=missing)


def stability_caption_values(boundaries: Mapping[str, xr.Dataset], overrides: Mapping[str, Mapping],
                             no_controller: Mapping[str, float] | None = None) -> dict:
    """The values the stability figure's caption quotes, from its artifacts.

    Examples
    --------
    >>> ds = xr.Dataset({"critical_damping_ratio": ("controller", [0.0, 0.002]), "kept_modes": 2, "n": 2.0,
    ...                  "effort_weight": 1e-8}, coords={"controller": ["nominal", "robust"]})
    >>> stability_caption_values({"paper": ds}, {"paper": {}})["per_scenario"]
    'paper (defaults, effort weight 1e-08): nominal 0, robust 0.002'
    """
    no_controller = dict(no_controller or {})
    labels = group_labels({s: overrides[s] for s in [*boundaries, *no_controller]})
    first = next(iter(boundaries.values()))
    rows = []
    for s, ds in boundaries.items():
        vals = ", ".join(f"{c} {float(ds[ST.CRITICAL_RATIO].sel(controller=c)):.4g}"
                         for c in ds[ST.CONTROLLER].values)
        rows.append(f"{s} ({labels[s]}, effort weight {float(ds[ST.EFFORT_WEIGHT]):g}): {vals}")
    return {"kept": int(first[ST.KEPT_MODES]), "higher": int(first[ST.KEPT_MODES]) + 1, "n": f"{float(first[ST.N]):g}",
            "low": f"{RATIO_LOW:g}", "high": f"{RATIO_HIGH:g}", "rtol": f"{RTOL:g}", "scan": SCAN_POINTS,
            "groups": "; ".join(dict.fromkeys(labels.values())), "per_scenario": "; ".join(rows),
            "no_controller": ", ".join(f"{s} (effort weight {w:g})" for s, w in no_controller.items()) or "none"}
