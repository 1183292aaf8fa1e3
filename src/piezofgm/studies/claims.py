"""Stage ``control_claims``: the claims of the control stages (paper Secs. 6.2-6.3) and their verdicts.

Thresholds are fixed in advance (not from the results), each with its reason:

- "suppresses" a mode: the band peak of ``|T_fy|`` at the mode drops by at
  least 3 dB (:data:`SUPPRESS_DB`): the half-power convention of a bandwidth.
- "excites" a mode (spillover) and its negation "amplifies no mode" share one
  threshold, a rise of the band peak by more than 1 dB (:data:`CHANGE_DB`,
  12 % in amplitude): small against the 3 dB of "suppresses", large against
  the grid error of a band peak at 1 % damping on the default frequency grid
  (about 0.2 dB). "Excites" also holds if the loop is unstable.
- a peak field above ``piezo.max_field`` (V/um) flags a design that the
  actuator layer could not carry at the configured impulse.

A design without a controller (``designed`` = 0 in the closedloop artifact:
its synthesis record holds none) states none of its claims here; the claims
of the other design and the truncation bounds are evaluated as usual, and
the tables and the assumption map say why the missing ones are not evaluated.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import xarray as xr

from piezofgm.io.names import ClosedLoop as CL
from piezofgm.io.names import Reduction as RD
from piezofgm.studies.tables import Table, field_V_per_um

__all__ = ["SUPPRESS_DB", "CHANGE_DB", "CONTROL_CLAIMS_COLUMNS", "control_claims"]

#: Largest band-peak change (dB) of a mode that the controller "suppresses" (half power).
SUPPRESS_DB = -3.0
#: Rise (dB) of a band peak above which a mode is "excited"; "amplifies no mode" is its negation.
CHANGE_DB = 1.0

CONTROL_CLAIMS_COLUMNS = ("claim", "paper_section", "metric", "value", "threshold", "holds")


def _db(x) -> float:
    return float(20.0 * np.log10(x))


def _designed(ds: xr.Dataset, ctrl: str) -> bool:
    """Whether the closed loop holds a controller ``ctrl`` (artifacts without ``designed``: always)."""
    return CL.DESIGNED not in ds or bool(int(ds[CL.DESIGNED].sel(controller=ctrl)))


def _voltage_claims(add, ds: xr.Dataset, thickness: float, max_field: float) -> None:
    """Peak voltages of the nominal and robust controllers, in physical terms."""
    impulse = float(ds[CL.IMPULSE])
    for ctrl in [c for c in ("nominal", "robust") if _designed(ds, c)]:
        pv = float(ds[CL.PEAK_V].sel(model="full", controller=ctrl))
        field = field_V_per_um(pv, thickness)
        what = f"{ctrl} controller on the full model"
        add(f"peak actuator voltage, {what}", "6.3, Fig. 10",
            f"peak |V| after an impulse of {impulse:g} N s (V)", pv, "(reported)", None)
        add(f"peak actuator voltage per unit impulse, {what}", "6.3, Fig. 10",
            "peak |V| / impulse (V per N s)", pv / impulse, "(reported)", None)
        add(f"peak actuator field within piezo.max_field, {what}", "6.3, Fig. 10",
            f"peak |V| / piezo.thickness ({thickness:g} m) after {impulse:g} N s (V/um)", field,
            f"<= {max_field:g} (piezo.max_field)", field <= max_field)
        add(f"impulse at which the peak field reaches piezo.max_field, {what}", "6.3, Fig. 10",
            f"impulse x {max_field:g} V/um / peak field (N s; linear loop)",
            impulse * max_field / field if field > 0 else np.inf, "(reported)", None)


def _bound_claims(add, dr: xr.Dataset) -> None:
    """Does e(s) bound the truncation error everywhere, and above the kept band? Per channel."""
    kind = dr.attrs.get(RD.ERROR_BOUND_KIND_ATTR, "fitted")
    edge = float(dr[RD.BOUND_BAND_EDGE]) if RD.BOUND_BAND_EDGE in dr else np.nan
    for c in RD.CHANNELS:
        val = float(dr[RD.E_MIN_RATIO_VERIFICATION].sel(channel=c))
        holds = bool(dr[RD.BOUND_HOLDS].sel(channel=c)) if RD.BOUND_HOLDS in dr else val >= 1
        add(f"e(s) of the uncertain model ({kind}) bounds the truncation error V -> {c} at every frequency",
            "6.3, Eq. (46), Fig. 7", "min |e| / |G_full - G_red| on the verification grid", val, ">= 1", holds)
        if RD.BOUND_HOLDS_ABOVE_BAND in dr:
            add(f"e(s) of the uncertain model ({kind}) bounds the truncation error V -> {c} above the kept band",
                "6.3, Eq. (46), Fig. 7",
                f"min |e| / |G_full - G_red| on the verification grid at w >= {edge:.4g} rad/s",
                float(dr[RD.BOUND_MIN_RATIO_ABOVE_BAND].sel(channel=c)), ">= 1",
                bool(dr[RD.BOUND_HOLDS_ABOVE_BAND].sel(channel=c)))
    val = float(dr[RD.PAPER_E_MIN_RATIO])
    add("the paper's e(s) bounds our truncation error V -> y at every frequency", "6.3, Eq. (46)",
        "min over the fit grid of |e_paper| / |G_full - G_red|", val, ">= 1", val >= 1)
    if RD.PAPER_E_BOUNDS_FROM in dr and np.isfinite(edge):
        val = float(dr[RD.PAPER_E_BOUNDS_FROM])
        add("the paper's e(s) bounds our truncation error V -> y above the kept band", "6.3, Eq. (46)",
            "lowest frequency above which |e_paper| >= |G_full - G_red| on the grid (rad/s; nan: nowhere)", val,
            f"<= {edge:.4g} (kept-band edge)", bool(np.isfinite(val) and val <= edge))


def _case_claims(ds: xr.Dataset, dr: xr.Dataset, thickness: float, max_field: float) -> list[dict]:
    """The claims of one case: closed-loop artifact ``ds``, reduction artifact ``dr``."""
    rows: list[dict] = []
    n = float(ds[CL.N])
    m = int(ds[CL.REDUCTION_MODES])
    r = ds[CL.BAND_PEAK_RATIO]
    absc = ds[CL.SPECTRAL_ABSCISSA]

    def add(claim, section, metric, value, threshold, holds):
        rows.append({"claim": f"{claim} (n = {n:g})", "paper_section": section, "metric": metric,
                     "value": float(value), "threshold": threshold,
                     "holds": None if holds is None else bool(holds)})

    if _designed(ds, "nominal"):
        _nominal_claims(add, r, absc, m)
    if _designed(ds, "robust"):
        _robust_claims(add, r, absc, m)
    _bound_claims(add, dr)
    _voltage_claims(add, ds, thickness, max_field)
    return rows


def _nominal_claims(add, r: xr.DataArray, absc: xr.DataArray, m: int) -> None:
    """Suppression on the reduced model, spillover and destabilisation on the full model (Figs. 5-6)."""
    for k in range(1, m + 1):
        val = _db(r.sel(model="reduced", controller="nominal", mode=k))
        add(f"nominal controller suppresses mode {k} on the reduced model", "6.2, Fig. 5",
            f"band-peak |T_fy| closed/open loop at mode {k}, reduced model (dB)", val,
            f"<= {SUPPRESS_DB:g}", val <= SUPPRESS_DB)
    absc_nf = float(absc.sel(model="full", controller="nominal"))
    val = _db(r.sel(model="full", controller="nominal").values[m:].max())
    add("nominal controller excites higher modes of the full model (spillover)", "6.2, Fig. 6",
        f"max band-peak |T_fy| closed/open loop over modes > {m}, full model (dB)", val,
        f"> {CHANGE_DB:g} or unstable", (val > CHANGE_DB) or absc_nf >= 0)
    add("nominal controller destabilises the full model", "6.2, Fig. 6",
        "spectral abscissa, nominal controller on the full model (1/s)", absc_nf, ">= 0", absc_nf >= 0)


def _robust_claims(add, r: xr.DataArray, absc: xr.DataArray, m: int) -> None:
    """Stability, no amplification and suppression of the robust controller on the full model (Figs. 8-9)."""
    absc_rf = float(absc.sel(model="full", controller="robust"))
    add("robust controller stabilises the full model", "6.3, Figs. 8-9",
        "spectral abscissa, robust controller on the full model (1/s)", absc_rf, "< 0", absc_rf < 0)
    val = _db(r.sel(model="full", controller="robust").values.max())
    add("robust controller amplifies no FE mode above the open loop", "6.3, Fig. 9",
        "max over all FE modes of band-peak |T_fy| closed/open loop, full model (dB)", val,
        f"<= {CHANGE_DB:g}", val <= CHANGE_DB)
    for k in range(1, m + 1):
        val = _db(r.sel(model="full", controller="robust", mode=k))
        add(f"robust controller suppresses mode {k} on the full model", "6.3, Fig. 9",
            f"band-peak |T_fy| closed/open loop at mode {k}, full model (dB)", val,
            f"<= {SUPPRESS_DB:g}", val <= SUPPRESS_DB)


def control_claims(closedloop: Sequence[xr.Dataset], reduction: Sequence[xr.Dataset], *,
                   thickness: float, max_field: float) -> Table:
    """The control stages' claims of every case, with their verdicts.

    Parameters
    ----------
    closedloop, reduction : sequence of xarray.Dataset
        The closedloop and reduction artifacts, one of each per case (same order).
    thickness : float
        Thickness of the actuator layer (m, ``piezo.thickness``).
    max_field : float
        Largest field the layer may carry (V/um, ``piezo.max_field``).

    Returns
    -------
    Table
        Columns :data:`CONTROL_CLAIMS_COLUMNS`: per case, mode suppression
        by the nominal controller on the reduced model, spillover and
        stability on the full model, suppression and no amplification by the
        robust controller, the truncation bounds e(s), and the peak voltages
        (reported, ``holds`` None) also per unit impulse, as a field over
        ``thickness`` (flagged above ``max_field``) and as the impulse at which
        the field reaches ``max_field``. The claims of a controller that a
        closed loop does not hold (``designed`` 0) are left out.

    Examples
    --------
    >>> m, c = ["reduced", "full"], ["open_loop", "nominal", "robust"]
    >>> ratio = np.ones((2, 3, 3)); ratio[:, 1:, :2] = 0.5; ratio[1, 1, 2] = 2.0  # nominal spillover at mode 3
    >>> cl = xr.Dataset({"n": 2.0, "reduction_modes": 2, "impulse": 1.0,
    ...                  "band_peak_ratio": (("model", "controller", "mode"), ratio),
    ...                  "spectral_abscissa": (("model", "controller"), -np.ones((2, 3))),
    ...                  "peak_V": (("model", "controller"), np.ones((2, 3)))},
    ...                 coords={"model": m, "controller": c, "mode": [1, 2, 3]})
    >>> red = xr.Dataset({"e_min_ratio_verification": ("channel", [1.2, 1.5]), "paper_e_min_ratio": 0.1},
    ...                  coords={"channel": ["y", "v_s"]})
    >>> rows = control_claims([cl], [red], thickness=0.01, max_field=30.0).rows
    >>> [(round(r["value"], 2), r["holds"]) for r in rows[:3]]   # 20 log10(0.5) = -6.02 dB
    [(-6.02, True), (-6.02, True), (6.02, True)]
    """
    rows: list[dict] = []
    for ds, dr in zip(closedloop, reduction, strict=True):
        rows += _case_claims(ds, dr, float(thickness), float(max_field))
    return Table(rows, CONTROL_CLAIMS_COLUMNS, "Claims of the control stages")
