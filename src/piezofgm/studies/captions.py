"""The values a figure's or table's caption quotes, read from the artifacts it was drawn from.

A caption must describe the data it sits under, not the configuration of the
run that builds the report: the figure and table jobs call
:func:`caption_values` on the artifacts they read and render their caption
template (``workflow/report/<item>.rst``) with the result. Each value comes
from an artifact's own provenance (the stage parameters it was built with,
:func:`stage_params`) or from its data; findings appear only as values
computed from the data (e.g. the band-peak change of a mode, in dB).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from piezofgm.io.names import ClosedLoop as CL
from piezofgm.io.names import Lqr as LQ
from piezofgm.io.names import Reduction as RD

__all__ = ["stage_params", "caption_values", "CAPTIONED"]


def stage_params(ds: xr.Dataset) -> dict[str, Any]:
    """The stage parameters an artifact was built with (its ``config`` attribute).

    Examples
    --------
    >>> stage_params(xr.Dataset(attrs={"config": '{"impulse": 2.0}'}))
    {'impulse': 2.0}
    >>> stage_params(xr.Dataset())
    {}
    """
    return json.loads(ds.attrs.get("config", "{}"))


def _g(x) -> str:
    return f"{float(x):.4g}"


def _db(x) -> float:
    return float(20.0 * np.log10(float(x)))


def _mode_changes(ds: xr.Dataset, model: str, controller: str, modes) -> str:
    """``mode k: +x.xx dB`` for the given FE modes (band peak closed / open loop)."""
    r = ds[CL.BAND_PEAK_RATIO].sel(model=model, controller=controller)
    return ", ".join(f"mode {int(k)}: {_db(r.sel(mode=k)):+.2f} dB" for k in modes)


def _closedloop_common(ds: xr.Dataset) -> dict[str, Any]:
    p = stage_params(ds)
    return {"n": _g(ds[CL.N]), "modes": int(ds[CL.REDUCTION_MODES]), "impulse": _g(ds[CL.IMPULSE]),
            "t_end": p.get("t_end", ""), "dt": p.get("dt", ""), "settling_band": _g(ds[CL.SETTLING_BAND])
            if CL.SETTLING_BAND in ds else p.get("settling_band", "")}


def _response_figure(model: str, controller: str) -> Callable[[Mapping], dict]:
    def values(inputs):
        ds = inputs["closedloop"][0]
        v = _closedloop_common(ds)
        m, all_modes = v["modes"], [int(k) for k in ds[CL.MODE].values]
        v["kept_changes"] = _mode_changes(ds, model, controller, all_modes[:m])
        higher = all_modes[m:]
        if higher:
            r = ds[CL.BAND_PEAK_RATIO].sel(model=model, controller=controller, mode=higher)
            k = int(r[CL.MODE].values[int(np.argmax(r.values))])
            v["largest_higher"] = f"mode {k}: {_db(r.max()):+.2f} dB"
        else:
            v["largest_higher"] = "none (no higher mode)"
        v["abscissa"] = f"{float(ds[CL.SPECTRAL_ABSCISSA].sel(model=model, controller=controller)):.3g}"
        v["peak_V"] = _g(ds[CL.PEAK_V].sel(model=model, controller=controller))
        return v
    return values


def _fig05(inputs):
    ds = inputs["thickness"][0]
    m = int(ds[CL.REDUCTION_MODES])
    rows = []
    for h in ds["thickness"].values:
        r = ds[CL.BAND_PEAK_RATIO].sel(thickness=h, controller="nominal")
        changes = ", ".join(f"mode {k}: {_db(r.sel(mode=k)):+.2f} dB" for k in range(1, m + 1))
        pv = float(ds[CL.PEAK_V].sel(thickness=h, controller="nominal"))
        rows.append(f"{1e3 * float(h):g} mm: {changes}, peak voltage {pv:.4g} V")
    return {"n": _g(ds[CL.N]), "modes": m, "impulse": _g(ds[CL.IMPULSE]),
            "thicknesses": ", ".join(f"{1e3 * float(h):g}" for h in ds["thickness"].values),
            "per_thickness": "; ".join(rows)}


def _fig07(inputs):
    ds = inputs["reduction"][0]
    p = stage_params(ds)
    eb = p.get("error_bound", {})
    ratio = {str(c): _g(ds[RD.E_MIN_RATIO_VERIFICATION].sel(channel=c)) for c in ds[RD.CHANNEL].values}
    return {"n": _g(ds[RD.N]) if RD.N in ds else "", "modes": int(ds[RD.REDUCTION_MODES]),
            "kind": eb.get("kind", "fitted"), "margin": eb.get("margin", ""),
            "min_ratio": "; ".join(f"V -> {c}: {r}" for c, r in ratio.items()),
            "paper_min_ratio": _g(ds[RD.PAPER_E_MIN_RATIO])}


def _many_closedloop(inputs):
    cls = inputs["closedloop"]
    ns = [float(ds[CL.N]) for ds in cls]
    pv = [float(ds[CL.PEAK_V].sel(model="full", controller="robust")) for ds in cls]
    ts = [float(ds[CL.SETTLING_TIME].sel(model="full", controller="robust")) for ds in cls]
    return {"n_values": ", ".join(f"{n:g}" for n in ns), "impulse": _g(cls[0][CL.IMPULSE]),
            "peak_V": "; ".join(f"n = {n:g}: {v:.4g} V" for n, v in zip(ns, pv)),
            "settling": "; ".join(f"n = {n:g}: {t:.4g} s" for n, t in zip(ns, ts)),
            "modes": int(cls[0][CL.REDUCTION_MODES])}


def _fig08(inputs):
    v = _many_closedloop(inputs)
    mc = inputs.get("montecarlo", [])
    p = stage_params(mc[0]).get("montecarlo", {}) if mc else {}
    v["samples"] = p.get("samples", "")
    v["seed"] = p.get("seed", "")
    v["uncertainty"] = stage_params(mc[0]).get("reduction", {}).get("uncertainty", "") if mc else ""
    return v


def _lqr_values(inputs):
    ds = inputs["lqr"][0]
    p = stage_params(ds)
    labels = [str(w) for w in ds[LQ.WEIGHT].values]
    R = "; ".join(f"{lb} = {float(ds[LQ.R].sel(weight=lb)):.4g} 1/V^2"
                  + ("" if int(ds[LQ.MATCHED].sel(weight=lb)) else " (not matched)") for lb in labels)
    ts = "; ".join(f"{c}: {float(ds[LQ.SETTLING_TIME].sel(controller_all=c)):.4g} s"
                   for c in ds[LQ.CONTROLLER_ALL].values)
    pv = "; ".join(f"{c}: {float(ds[LQ.PEAK_V].sel(controller_all=c)):.4g} V" for c in ds[LQ.CONTROLLER_ALL].values)
    lp = p.get("lqr", {})
    return {"n": _g(ds[LQ.N]), "R": R, "selection": lp.get("selection", ""), "Q": lp.get("Q", ""),
            "q_scale": lp.get("q_scale", ""), "settling": ts, "peak_V": pv,
            "settling_band": p.get("simulation", {}).get("settling_band", ""), "impulse": p.get("impulse", ""),
            "common_settling_time": lp.get("common_settling_time", "(not used)"),
            "open_loop_settling": _g(ds[LQ.OPEN_LOOP_SETTLING_TIME]) if LQ.OPEN_LOOP_SETTLING_TIME in ds else ""}


def _tables(inputs):
    mc, lq, cl = inputs.get("montecarlo", []), inputs.get("lqr", []), inputs.get("closedloop", [])
    mcp = stage_params(mc[0]).get("montecarlo", {}) if mc else {}
    R = " | ".join(f"n = {float(ds[LQ.N]):g}: " + ", ".join(f"{str(w)} = {float(ds[LQ.R].sel(weight=w)):.4g}"
                                                            for w in ds[LQ.WEIGHT].values) for ds in lq)
    return {"n_values": ", ".join(f"{float(ds[CL.N]):g}" for ds in cl), "R": R,
            "samples": mcp.get("samples", ""), "material_samples": mcp.get("material_samples", ""),
            "seed": mcp.get("seed", ""), "impulse": _g(cl[0][CL.IMPULSE]) if cl else ""}


def _modal_values(inputs):
    """Beam, piezo and damping of the modal (or sweep) artifacts, and their n."""
    ds = inputs.get("modal", [])
    p = stage_params(ds[0]) if ds else {}
    beam, damping = p.get("beam", {}), p.get("damping", {})
    ns = [float(d["n"]) for d in ds if "n" in d and d["n"].ndim == 0]
    v = {"n_values": ", ".join(f"{n:g}" for n in ns), "elements": beam.get("elements", ""),
         "modulus": beam.get("modulus", ""), "theory": beam.get("theory", ""),
         "damping": ", ".join(f"{k} {val}" for k, val in damping.items()),
         "shape_points": p.get("modal", {}).get("shape_points", "")}
    sweep = [float(n) for n in p.get("n_values", [])]
    if sweep:
        positive = [n for n in sweep if n > 0]
        v.update(sweep_points=len(sweep), sweep_min=f"{min(positive):g}" if positive else "",
                 sweep_max=f"{max(sweep):g}")
    return v


def _assumptions(inputs):
    """The map's table and figure: inputs ``assumptions`` and ``ranking``, one Table each."""
    from piezofgm.studies.assumptions import assumption_caption_values

    return assumption_caption_values(inputs["assumptions"][0], inputs["ranking"][0])


def _figure_best(inputs):
    """The best scenario of the ranking (input ``ranking``, its rows), for Figs. 5, 6, 9 drawn for it."""
    from piezofgm.studies.assumptions import best_values

    return best_values(inputs["ranking"][0])


def _stability(inputs):
    """Inputs ``stability`` (datasets), ``scenarios`` (their names), ``overrides`` and ``no_controller``
    (one mapping each: scenario -> overrides, scenario -> effort weight of those without a controller)."""
    from piezofgm.studies.stability import stability_caption_values

    return stability_caption_values(dict(zip(inputs["scenarios"], inputs["stability"], strict=True)),
                                    inputs["overrides"][0], inputs.get("no_controller", [{}])[0])


CAPTIONED: dict[str, Callable[[Mapping[str, Sequence[xr.Dataset]]], dict[str, Any]]] = {
    "fig05": _fig05,
    "fig06": _response_figure("full", "nominal"),
    "fig09": _response_figure("full", "robust"),
    "fig07": _fig07,
    "fig08": _fig08,
    "fig10": _many_closedloop,
    "fig11": _lqr_values,
    "fig12": _lqr_values,
    "fig01": lambda inputs: {},
    "fig02": _modal_values,
    "fig03": _modal_values,
    "fig04": _modal_values,
    "table1": _modal_values,
    "control_comparison": _tables,
    "claims": _tables,
    "assumptions": _assumptions,
    "assumptions_map": _assumptions,
    "figure_best": _figure_best,
    "stability_boundary": _stability,
}
"""Caption-value functions of the figures and tables, by report item."""


def caption_values(item: str, inputs: Mapping[str, Sequence[xr.Dataset]]) -> dict[str, Any]:
    """The values the caption of a report item quotes, from the artifacts it was drawn from.

    Parameters
    ----------
    item : str
        A key of :data:`CAPTIONED` (``"fig01"`` ... ``"fig12"``, ``"table1"``,
        ``"control_comparison"``, ``"claims"``).
    inputs : mapping
        The item's input artifacts by kind (``modal`` (or the sweep),
        ``thickness``, ``closedloop``, ``reduction``, ``montecarlo``, ``lqr``),
        each a sequence of datasets.

    Returns
    -------
    dict
        Template values (strings and numbers).

    Examples
    --------
    >>> ds = xr.Dataset({"n": 2.0, "R": ("weight", [2.16e-10]), "matched": ("weight", [1]),
    ...                  "settling_time": ("controller_all", [10.0, 9.5]), "peak_V": ("controller_all", [90.0, 80.0])},
    ...                 coords={"weight": ["R_settling"], "controller_all": ["robust", "lqr_R_settling"]},
    ...                 attrs={"config": '{"lqr": {"selection": "matched", "Q": "modal_energy"}}'})
    >>> caption_values("fig11", {"lqr": [ds]})["R"]
    'R_settling = 2.16e-10 1/V^2'
    """
    if item not in CAPTIONED:
        raise ValueError(f"item must be one of {sorted(CAPTIONED)}, got {item!r}")
    return CAPTIONED[item](inputs)
