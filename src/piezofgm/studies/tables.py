"""Stage ``tables``: the control comparison table and the complete claims table.

Thresholds of the verdicts are fixed here in advance, not from the results:

- "suppresses the response": stable on the full-order model and RMS tip
  deflection at most half the open loop's (-6 dB, :data:`SUPPRESS_RMS`);
- a paper number is "reproduced" if ours is within 25 % of it (:data:`REPRO_TOL`);
- "same performance with less voltage": at the LQR weight giving the robust
  controller's settling time, the robust controller's peak voltage is lower;
- "1 % modal uncertainty is a fair stand-in for the material scatter": at least
  95 % of the material samples have their reduced-mode parameters inside the
  designed box (:data:`BOX_SHARE`);
- "smaller n needs a larger initial control voltage": the peak voltage is
  strictly decreasing in n, per design (robust controller) and at matched
  performance (the LQR of weight ``R_common``, which gives every n the same
  settling time ``lqr.common_settling_time``; untestable if a weight was not matched);
- a design "exceeds the field limit" if its peak voltage over
  ``piezo.thickness`` is above ``piezo.max_field`` at the configured impulse.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
import xarray as xr

from piezofgm.io.names import ClosedLoop as CL
from piezofgm.io.names import Lqr as LQ
from piezofgm.io.names import Margins as MG
from piezofgm.io.names import MonteCarlo as MC
from piezofgm.models import metrics

__all__ = ["PAPER", "REPRO_TOL", "SUPPRESS_RMS", "BOX_SHARE", "COMPARISON_COLUMNS", "CLAIMS_COLUMNS",
           "Table", "field_V_per_um", "control_comparison", "claims_table", "tables"]

#: The paper's numbers compared with ours (Sec. 6.4, Figs. 11-12).
PAPER = {"robust_settling": 10.0, "lqr_small_settling": 8.44, "lqr_large_settling": 65.0, "lqr_small_peak_V": 344.0}
#: Relative difference within which a paper number counts as reproduced.
REPRO_TOL = 0.25
#: Largest RMS ratio closed / open loop of a controller that "suppresses the response".
SUPPRESS_RMS = 0.5
#: Smallest share of material samples inside the modal box for a "fair stand-in".
BOX_SHARE = 0.95

COMPARISON_COLUMNS = ("n", "controller", "stable_full", "settling_time_s", "peak_y_m", "rms_y_m", "peak_V_V",
                      "rms_V_V", "peak_V_per_impulse_V_per_Ns", "peak_field_V_per_um", "impulse_at_max_field_Ns",
                      "mc_modal_stable", "mc_modal_ci", "mc_material_stable", "mc_material_ci",
                      "guaranteed_margin", "destabilizing_scale", "margin_gap")
CLAIMS_COLUMNS = ("claim", "paper_section", "metric", "value", "paper_value", "threshold", "holds")
_FRAGMENT_COLUMNS = ("claim", "paper_section", "metric", "value", "threshold", "holds")


@dataclass(frozen=True)
class Table:
    """Rows of a table with its columns and title.

    Attributes
    ----------
    rows : list of dict
        One mapping ``column -> value`` per row.
    columns : tuple of str
        Column order.
    title : str
        What the table shows.
    """

    rows: list[dict[str, Any]]
    columns: tuple[str, ...]
    title: str


def field_V_per_um(voltage, thickness: float):
    """Electric field (V/um) of a voltage (V) across a layer of ``thickness`` (m).

    Examples
    --------
    >>> field_V_per_um(2000.0, 0.01)   # 2000 V over 10 mm
    0.2
    """
    return voltage / (thickness * 1e6)


def _f(x) -> float:
    return float(np.asarray(x))


def _response_columns(t, y, V, stable: int, band: float) -> dict[str, float]:
    ok = stable and np.all(np.isfinite(y))
    return {
        "settling_time_s": _f(metrics.settling_time(t, y, band)) if ok else np.nan,
        "peak_y_m": _f(metrics.peak(y)) if ok else np.nan,
        "rms_y_m": _f(metrics.rms(t, y)) if ok else np.nan,
        "peak_V_V": _f(metrics.peak(V)) if ok else np.nan,
        "rms_V_V": _f(metrics.rms(t, V)) if ok else np.nan,
    }


def _voltage_columns(peak_V: float, impulse: float, thickness: float, max_field: float) -> dict[str, float]:
    """A peak voltage per unit impulse, as a field, and the impulse at which the field limit is reached."""
    field = field_V_per_um(peak_V, thickness)
    return {"peak_V_per_impulse_V_per_Ns": peak_V / impulse, "peak_field_V_per_um": field,
            "impulse_at_max_field_Ns": impulse * max_field / field if field > 0 else np.inf}


def _montecarlo_columns(mc: xr.Dataset, c: str) -> dict[str, Any]:
    row = {}
    for lev in MC.LEVELS:
        key = MC.level(lev, MC.STABLE_FRACTION)
        lo, hi = MC.level(lev, MC.STABLE_CI_LOW), MC.level(lev, MC.STABLE_CI_HIGH)
        row[f"mc_{lev}_stable"] = _f(mc[key].sel(controller=c)) if key in mc else np.nan
        row[f"mc_{lev}_ci"] = (f"[{_f(mc[lo].sel(controller=c)):.4f}, {_f(mc[hi].sel(controller=c)):.4f}]"
                               if key in mc else "")
    return row


def _margin_columns(mg: xr.Dataset, c: str) -> dict[str, float]:
    if c not in mg[MG.CONTROLLER].values:
        return {"guaranteed_margin": np.nan, "destabilizing_scale": np.nan, "margin_gap": np.nan}
    return {"guaranteed_margin": _f(mg[MG.GUARANTEED_MARGIN].sel(controller=c)),
            "destabilizing_scale": _f(mg[MG.DESTABILIZING_SCALE].sel(controller=c)),
            "margin_gap": _f(mg[MG.MARGIN_GAP].sel(controller=c)) if MG.MARGIN_GAP in mg else np.nan}


def control_comparison(closedloop: Sequence[xr.Dataset], montecarlo: Sequence[xr.Dataset],
                       margins: Sequence[xr.Dataset], lqr: Sequence[xr.Dataset], *,
                       settling_band: float, thickness: float, max_field: float) -> Table:
    """Every controller of every case compared on the full-order model.

    Parameters
    ----------
    closedloop, montecarlo, margins, lqr : sequence of xarray.Dataset
        The artifacts of these stages, one per case (same order); the case's
        ``n`` is the closedloop artifact's.
    settling_band : float
        Relative band of the settling time (``simulation.settling_band``).
    thickness : float
        Actuator layer thickness (m, ``piezo.thickness``).
    max_field : float
        Field limit of the layer (V/um, ``piezo.max_field``).

    Returns
    -------
    Table
        Per case: a row of the open loop, the nominal and robust controllers
        (responses from the closedloop artifact) and of each LQR/LQG design
        (labelled with its weight), with the peak voltage per unit impulse
        (the closedloop artifact's impulse), as a field and as the impulse at
        which the field reaches ``max_field``, the Monte Carlo stable
        fractions and the guaranteed margins; columns :data:`COMPARISON_COLUMNS`.

    Examples
    --------
    >>> import xarray as xr
    >>> t = np.linspace(0.0, 10.0, 101)
    >>> y = np.exp(-t)[None, None, :] * np.ones((1, 3, 1))
    >>> cl = xr.Dataset({"n": 2.0, "impulse": 1.0, "y_impulse": (("model", "controller", "time"), y),
    ...                  "V_impulse": (("model", "controller", "time"), 0 * y),
    ...                  "stable": (("model", "controller"), [[1, 1, 1]])},
    ...                 coords={"model": ["full"], "controller": ["open_loop", "nominal", "robust"], "time": t})
    >>> lq = xr.Dataset(coords={"controller": [], "time": t})
    >>> mg = xr.Dataset(coords={"controller": []})
    >>> table = control_comparison([cl], [xr.Dataset()], [mg], [lq], settling_band=0.02, thickness=0.01,
    ...                            max_field=30.0)
    >>> [r["controller"] for r in table.rows], round(table.rows[0]["settling_time_s"], 1)  # e^-t < 0.02: t > 3.9
    (['open_loop', 'nominal', 'robust'], 3.9)
    """
    band = float(settling_band)
    rows = []
    for cl, mc, mg, lq in zip(closedloop, montecarlo, margins, lqr, strict=True):
        n = _f(cl[CL.N])
        t = cl[CL.TIME].values
        impulse = _f(cl[CL.IMPULSE])

        def volts(r, impulse=impulse):
            r.update(_voltage_columns(r["peak_V_V"], impulse, float(thickness), float(max_field)))
            return r
        for c in CL.CONTROLLERS:
            y = cl[CL.Y_IMPULSE].sel(model="full", controller=c).values
            V = cl[CL.V_IMPULSE].sel(model="full", controller=c).values
            stable = int(cl[CL.STABLE].sel(model="full", controller=c))
            rows.append(volts({"n": n, "controller": c, "stable_full": stable,
                               **_response_columns(t, y, V, stable, band), **_montecarlo_columns(mc, c),
                               **_margin_columns(mg, c)}))
        tl = lq[LQ.TIME].values
        for c in lq[LQ.CONTROLLER].values:
            c = str(c)
            y = lq[LQ.RESPONSE_Y].sel(controller_all=c).values
            V = lq[LQ.RESPONSE_V].sel(controller_all=c).values
            stable = int(lq[LQ.STABLE_FULL].sel(controller_all=c))
            label = c.split("_", 1)[1]
            rows.append(volts({"n": n, "controller": f"{c} (R = {_f(lq[LQ.R].sel(weight=label)):.4g})",
                               "stable_full": stable, **_response_columns(tl, y, V, stable, band),
                               **_margin_columns(mg, c), **_montecarlo_columns(mc, c)}))
    title = ("Controllers compared on the full-order model (impulse of the tip force; Monte Carlo stable fractions "
             "with 95 % Clopper-Pearson intervals; guaranteed margin 1/max mu in units of the designed box)")
    return Table(rows, COMPARISON_COLUMNS, title)


class _Claims:
    """Accumulates claim rows."""

    def __init__(self, fragment: Sequence[Mapping[str, Any]]):
        self.rows = [{k: r.get(k, "") for k in _FRAGMENT_COLUMNS} for r in fragment]

    def add(self, claim, section, metric, value, threshold, holds, paper=""):
        self.rows.append({"claim": claim, "paper_section": section, "metric": metric, "value": value,
                          "threshold": threshold, "holds": holds if holds == "" else bool(holds),
                          "paper_value": paper})


def _per_case_claims(out: _Claims, per_n: Mapping[float, Mapping[str, dict]]) -> None:
    for n, info in per_n.items():
        ol, rb = info["open_loop"], info["robust"]
        ratio = rb["rms_y_m"] / ol["rms_y_m"] if ol["rms_y_m"] > 0 else np.nan
        out.add(f"robust controller suppresses the full-model response (n = {n:g})", "6.3, concl. 3",
                "RMS y robust / open loop (full model)", ratio, f"stable and <= {SUPPRESS_RMS}",
                bool(rb["stable_full"]) and ratio <= SUPPRESS_RMS)
        out.add(f"robust controller stable over the designed modal box (n = {n:g})", "6.3",
                "modal-level Monte Carlo stable fraction; guaranteed margin", f"{rb['mc_modal_stable']:.4f}; "
                f"{rb['guaranteed_margin']:.4g}", "1 and margin >= 1",
                rb["mc_modal_stable"] == 1.0 and rb["guaranteed_margin"] >= 1.0)


def _decreasing(values: Sequence[float]) -> bool | str:
    """Strictly decreasing (``""``: untestable with fewer than two values)."""
    return all(a > b for a, b in zip(values[:-1], values[1:])) if len(values) > 1 else ""


def _voltage_trend_claims(out: _Claims, per_n: Mapping[float, Mapping[str, dict]],
                          lqr: Mapping[float, xr.Dataset]) -> None:
    """Smaller n needs a larger voltage: per design, and at one settling time for every n."""
    ns = sorted(per_n)
    pv = [per_n[n]["robust"]["peak_V_V"] for n in ns]
    ts = [per_n[n]["robust"]["settling_time_s"] for n in ns]
    out.add("smaller n needs a larger initial control voltage (robust controller, per design)", "6.3 (Fig. 10)",
            "peak |V| for n = " + ", ".join(f"{n:g}" for n in ns) + " (settling times "
            + "; ".join(f"{t:.4g}" for t in ts) + " s)", "; ".join(f"{v:.4g}" for v in pv),
            "strictly decreasing in n", _decreasing(pv))
    common = [lqr[n] for n in ns if n in lqr and "R_common" in lqr[n][LQ.WEIGHT].values]
    if not ns or len(common) != len(ns):
        return
    matched = all(int(ds[LQ.MATCHED].sel(weight="R_common")) == 1 for ds in common)
    target = _f(common[0][LQ.COMMON_SETTLING_TIME])
    pv = [per_n[n]["lqr_R_common"]["peak_V_V"] for n in ns]
    ts = [per_n[n]["lqr_R_common"]["settling_time_s"] for n in ns]
    # the settling time moves in steps with R (last exit of the band): the achieved values are stated
    out.add(f"smaller n needs a larger initial control voltage (LQR at one settling time, {target:g} s)",
            "6.3 (Fig. 10)", "peak |V| of lqr_R_common for n = " + ", ".join(f"{n:g}" for n in ns)
            + " (achieved settling times " + "; ".join(f"{t:.4g}" for t in ts) + " s)"
            + ("" if matched else " (a weight not matched: untestable)"), "; ".join(f"{v:.4g}" for v in pv),
            "strictly decreasing in n, every weight matched", _decreasing(pv) if matched else "")


def _field_claims(out: _Claims, per_n: Mapping[float, Mapping[str, dict]], max_field: float) -> None:
    """Per case: does every design keep the actuator field within ``piezo.max_field``?"""
    for n, info in per_n.items():
        fields = {c: r["peak_field_V_per_um"] for c, r in info.items()
                  if c != "open_loop" and np.isfinite(r["peak_field_V_per_um"])}
        if not fields:
            continue
        worst = max(fields, key=fields.get)
        over = [c for c, f in fields.items() if f > max_field]
        out.add(f"every design keeps the actuator field within piezo.max_field (n = {n:g})"
                + (f"; exceeded by {', '.join(over)}" if over else ""), "6.3-6.4 (Figs. 10, 12)",
                f"largest peak field over the designs ({worst}) at the configured impulse (V/um)",
                fields[worst], f"<= {max_field:g} (piezo.max_field)", not over)


def _reproduced(value: float, paper: float) -> bool:
    return abs(value / paper - 1) <= REPRO_TOL


def _reference_claims(out: _Claims, ref: Mapping[str, dict], nr: float, lq: xr.Dataset | None) -> None:
    lqr_rows = {k: v for k, v in ref.items() if k.startswith("lqr_")}
    lqg_rows = {k: v for k, v in ref.items() if k.startswith("lqg_")}
    ts_rob = ref["robust"]["settling_time_s"]
    within = f"within {REPRO_TOL:.0%} of the paper"
    out.add(f"settling time of the robust controller (n = {nr:g})", "6.4 (Fig. 11)", "settling time (s)", ts_rob,
            within, _reproduced(ts_rob, PAPER["robust_settling"]), PAPER["robust_settling"])
    if not lqr_rows:
        return
    if lq is not None and LQ.OPEN_LOOP_SETTLING_TIME in lq:
        ts_open = _f(lq[LQ.OPEN_LOOP_SETTLING_TIME])
        out.add(f"LQR settling time tends to the open-loop settling time as R -> inf (n = {nr:g})", "6.4 (Fig. 11)",
                "settling time of the uncontrolled full model, from its modal poles (s)", ts_open,
                "(reported: the limit LQR approaches as R grows)", "")
        paper = PAPER["lqr_large_settling"]
        out.add(f"the paper's {paper:g} s LQR settling time is within reach of LQR as R grows (n = {nr:g})",
                "6.4 (Fig. 11)", "open-loop settling time of the full model (s)", ts_open,
                f">= {paper:g} s (else no R gives {paper:g} s with this damping and band)", ts_open >= paper, paper)
    lqr_rows = {k: v for k, v in lqr_rows.items() if "R_common" not in k}
    by_R = sorted(lqr_rows.items(), key=lambda kv: float(kv[1]["controller"].split("R = ")[1].rstrip(")")))
    small, large = by_R[0][1], by_R[-1][1]
    out.add(f"settling time of LQR with the smaller R (n = {nr:g}); ours: {small['controller']}", "6.4 (Fig. 11)",
            "settling time (s)", small["settling_time_s"], within,
            _reproduced(small["settling_time_s"], PAPER["lqr_small_settling"]), PAPER["lqr_small_settling"])
    out.add(f"settling time of LQR with the larger R (n = {nr:g}); ours: {large['controller']}", "6.4 (Fig. 11)",
            "settling time (s)", large["settling_time_s"], within,
            _reproduced(large["settling_time_s"], PAPER["lqr_large_settling"]), PAPER["lqr_large_settling"])
    out.add(f"peak voltage of LQR with the smaller R (n = {nr:g})", "6.4 (Fig. 12)", "peak |V| (V)",
            small["peak_V_V"], within, _reproduced(small["peak_V_V"], PAPER["lqr_small_peak_V"]),
            PAPER["lqr_small_peak_V"])
    for fam, rws in (("LQR (reduced modal state)", lqr_rows), ("LQG (observer)", lqg_rows)):
        rws = {c: r for c, r in rws.items() if "R_common" not in c}
        for c, r in rws.items():
            if "R_settling" in c:
                out.add(f"same performance with less voltage than {fam} at equal settling time (n = {nr:g})",
                        "6.4, concl. 4", "peak |V| robust / " + r["controller"],
                        ref["robust"]["peak_V_V"] / r["peak_V_V"], "< 1 (settling times equal by the choice of R)",
                        ref["robust"]["peak_V_V"] < r["peak_V_V"])
            if "R_voltage" in c:
                ts_lqr = r["settling_time_s"]
                # an LQR response that does not settle within the horizon has no
                # ratio to report: say so instead of printing robust / inf = 0
                ratio = ts_rob / ts_lqr if np.isfinite(ts_lqr) else f"{fam} not settled within the horizon"
                out.add(f"better performance than {fam} at equal peak voltage (n = {nr:g})", "6.4",
                        "settling time robust / " + r["controller"], ratio,
                        "< 1 (peak voltages equal by the choice of R)", bool(ts_rob < ts_lqr))


def _material_claims(out: _Claims, per_n: Mapping[float, Mapping[str, dict]],
                     montecarlo: Mapping[float, xr.Dataset]) -> None:
    for n, info in per_n.items():
        mc = montecarlo[n]
        if MC.MATERIAL_IN_BOX not in mc:
            continue
        share = float(mc[MC.MATERIAL_IN_BOX].mean())
        relw = float(np.abs(mc[MC.MATERIAL_REL_OMEGA]).max())
        rb = info["robust"]
        out.add(f"1 % modal uncertainty is a fair stand-in for the material scatter (n = {n:g})", "6.3 / concl.",
                "share of material samples inside the modal box; max |d omega / omega|; robust stable fraction "
                "(material level)", f"{share:.3f}; {relw:.4f}; {rb['mc_material_stable']:.4f}",
                f">= {BOX_SHARE} inside the box", share >= BOX_SHARE)
        out.add(f"robust controller (designed for the modal box) stable under the material scatter (n = {n:g})",
                "6.3 / concl.", "material-level Monte Carlo stable fraction [Clopper-Pearson]",
                f"{rb['mc_material_stable']:.4f} {rb['mc_material_ci']}", "1", rb["mc_material_stable"] == 1.0)


def claims_table(fragment: Sequence[Mapping[str, Any]], comparison: Table, montecarlo: Sequence[xr.Dataset],
                 *, n_reference: float, lqr: Sequence[xr.Dataset] = (), max_field: float = np.inf) -> Table:
    """The claims of the paper and their verdicts.

    Parameters
    ----------
    fragment : sequence of mapping
        The rows of the control stages' claims (:func:`piezofgm.studies.claims.control_claims`,
        or read back from its CSV); they come first.
    comparison : Table
        :func:`control_comparison` of the cases.
    montecarlo : sequence of xarray.Dataset
        The montecarlo artifacts of the same cases (their ``n`` identifies them).
    n_reference : float
        The case of the paper's LQR comparison (``control.n_reference``).
    lqr : sequence of xarray.Dataset, optional
        The lqr artifacts of the cases (their ``n`` identifies them): the
        matched voltage trend (weight ``R_common``) and the open-loop
        settling limit of the LQR.
    max_field : float, optional
        Field limit (V/um, ``piezo.max_field``) of the field claims.

    Returns
    -------
    Table
        Columns :data:`CLAIMS_COLUMNS`; ``holds`` is a bool, or ``""`` when
        the claim cannot be tested on these cases.

    Raises
    ------
    KeyError
        If ``n_reference`` or the ``n`` of a case has no row or no Monte Carlo artifact.

    Examples
    --------
    >>> row = {"stable_full": 1, "settling_time_s": 10.0, "peak_V_V": 5.0, "rms_y_m": 1.0,
    ...        "mc_modal_stable": 1.0, "guaranteed_margin": 2.0}
    >>> comparison = Table([{"n": 2.0, "controller": "open_loop", **row, "rms_y_m": 4.0},
    ...                     {"n": 2.0, "controller": "robust", **row}], (), "")
    >>> t = claims_table([], comparison, [xr.Dataset({"n": 2.0})], n_reference=2.0)
    >>> [(r["value"], r["holds"]) for r in t.rows[:1]]   # RMS ratio 1/4 <= 0.5
    [(0.25, True)]
    """
    per_n: dict[float, dict[str, dict]] = {}
    for r in comparison.rows:
        per_n.setdefault(float(r["n"]), {})[str(r["controller"]).split(" (R = ")[0]] = r
    by_n = {_f(mc[MC.N]): mc for mc in montecarlo}
    lqr_by_n = {_f(ds[LQ.N]): ds for ds in lqr}
    out = _Claims(fragment)
    _per_case_claims(out, per_n)
    _voltage_trend_claims(out, per_n, lqr_by_n)
    if any("peak_field_V_per_um" in r for info in per_n.values() for r in info.values()):
        _field_claims(out, per_n, float(max_field))
    nr = float(n_reference)
    _reference_claims(out, per_n[nr], nr, lqr_by_n.get(nr))
    _material_claims(out, per_n, by_n)
    return Table(out.rows, CLAIMS_COLUMNS, "Claims of the paper and their verdicts in this reproduction")


def tables(closedloop: Sequence[xr.Dataset], montecarlo: Sequence[xr.Dataset], margins: Sequence[xr.Dataset],
           lqr: Sequence[xr.Dataset], fragment: Sequence[Mapping[str, Any]],
           params: Mapping[str, Any]) -> tuple[Table, Table]:
    """The control comparison and the claims tables of the control cases.

    Parameters
    ----------
    closedloop, montecarlo, margins, lqr : sequence of xarray.Dataset
        The artifacts of the cases (one of each per case, same order).
    fragment : sequence of mapping
        The control stages' claims (:func:`piezofgm.studies.claims.control_claims`).
    params : mapping
        ``n_reference`` (section ``control``), ``settling_band`` (section
        ``simulation``), ``thickness`` and ``max_field`` (section ``piezo``);
        other keys are ignored.

    Returns
    -------
    comparison, claims : Table
        :func:`control_comparison` and :func:`claims_table`.

    Examples
    --------
    >>> tables([], [], [], [], [], {"n_reference": 2.0, "settling_band": 0.02, "thickness": 0.01, "max_field": 30.0})
    Traceback (most recent call last):
    ...
    KeyError: 2.0
    """
    comparison = control_comparison(closedloop, montecarlo, margins, lqr,
                                    settling_band=float(params["settling_band"]),
                                    thickness=float(params["thickness"]), max_field=float(params["max_field"]))
    return comparison, claims_table(fragment, comparison, montecarlo, n_reference=params["n_reference"], lqr=lqr,
                                    max_field=float(params["max_field"]))
