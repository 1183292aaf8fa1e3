"""Stage ``closedloop``: impulse and frequency responses, open and closed loop.

Models: reduced (design model) and full order; controllers: none (open loop),
nominal, robust. A closed loop that is unstable (spillover of the nominal
controller on the full model, say) is a result: it is stored with its flag,
and its time response is cut (NaN) from the first sample where |y| exceeds
:data:`DIVERGENCE_FACTOR` x the open-loop peak of the same model. A design
whose synthesis record holds no controller (``control.on_infeasible:
record``) has NaN responses and ``designed`` = 0, so that the claims of the
other design are still evaluated.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from piezofgm.beam.modal import ModalResult
from piezofgm.io.names import ClosedLoop as CL
from piezofgm.io.names import Synthesis
from piezofgm.models.metrics import peak, settling_time
from piezofgm.models.simulation import cut_divergent, frequency_samples, impulse_samples
from piezofgm.models.statespace import (
    INPUTS,
    closed_loop_data,
    matrices_from_dataset,
    modal_model,
    model_matrices,
    spectral_abscissa,
)
from piezofgm.studies.synthesis_records import is_feasible

__all__ = ["closed_loop_responses", "band_edges", "DIVERGENCE_FACTOR"]

_LOG = logging.getLogger("piezofgm.stage")
MODELS = CL.MODELS
CONTROLLERS = CL.CONTROLLERS
DIVERGENCE_FACTOR = 10.0
"""An unstable response is cut where |y| exceeds this factor x the open-loop peak."""


def band_edges(omega_modes: ArrayLike, w_lo: float, w_hi: float) -> NDArray[np.float64]:
    """Edges of one band per mode: geometric means of neighbouring modal frequencies.

    Examples
    --------
    >>> band_edges([1.0, 4.0, 16.0], 0.5, 32.0).tolist()
    [0.5, 2.0, 8.0, 32.0]
    """
    om = np.asarray(omega_modes, float)
    mids = np.sqrt(om[:-1] * om[1:])
    return np.concatenate([[w_lo], mids, [w_hi]])


def _grids(modal: ModalResult, t_end, dt, w_min, w_max, w_points):
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    t = t[t <= t_end * (1 + 1e-12)]
    w = np.logspace(np.log10(w_min), np.log10(w_max), int(w_points))
    w_ext = np.union1d(np.logspace(np.log10(w_min), np.log10(3.0 * modal.omega.max()),
                                   max(int(w_points), 4000)), modal.omega)
    return t, w, w_ext


def _controller(K, kind: str, case: str) -> tuple | None:
    """The matrices (A, B, C, D) of a design's controller, or None if its synthesis record holds none."""
    if K is None:
        return None
    if isinstance(K, xr.Dataset):
        if not is_feasible(K):
            _LOG.warning("%s: the %s design has no controller (synthesis outcome %s): its responses are NaN",
                         case, kind, K.attrs.get("outcome", "not_found"))
            return None
        return matrices_from_dataset(K, Synthesis.CONTROLLER)
    return model_matrices(K, kind)


def _responses(G: Mapping, K: Mapping, modal: ModalResult, t, w, w_ext, impulse: float, case: str) -> dict:
    nm, nc, nt, nw, nmode = len(MODELS), len(CONTROLLERS), t.size, w.size, modal.n_modes
    out = {"y": np.full((nm, nc, nt), np.nan), "V": np.zeros((nm, nc, nt)), "T": np.zeros((nm, nc, nw)),
           "Tv": np.zeros((nm, nc, nw)), "band": np.zeros((nm, nc, nmode)),
           "at_modes": np.zeros((nm, nc, nmode)), "absc": np.zeros((nm, nc)), "div_t": np.full((nm, nc), np.nan)}
    y, V, absc = out["y"], out["V"], out["absc"]
    edges = band_edges(modal.omega, w_ext[0], w_ext[-1])
    for a, mname in enumerate(MODELS):
        Gm = G[mname]
        i_f = INPUTS.index("f")
        for b, cname in enumerate(CONTROLLERS):
            if cname != "open_loop" and K[cname] is None:  # no controller: no responses
                for key in ("V", "T", "Tv", "band", "at_modes", "absc"):
                    out[key][a, b] = np.nan
                continue
            if cname == "open_loop":
                sys = Gm
                with np.errstate(all="ignore"):
                    r = impulse_samples(sys, t, input=i_f, magnitude=impulse)
                y[a, b], V[a, b] = r[0], 0.0
                F = frequency_samples(sys, w)[0, i_f]
                Fe = frequency_samples(sys, w_ext)[0, i_f]
                out["Tv"][a, b] = 0.0
            else:
                sys = closed_loop_data(Gm, K[cname])
                with np.errstate(all="ignore"):
                    r = impulse_samples(sys, t, input=0, magnitude=impulse)
                y[a, b], V[a, b] = r[0], r[1]
                Fall = frequency_samples(sys, w)
                F = Fall[0, 0]
                out["Tv"][a, b] = np.abs(Fall[1, 0])
                Fe = frequency_samples(sys, w_ext)[0, 0]
            absc[a, b] = spectral_abscissa(sys)
            out["T"][a, b] = np.abs(F)
            mag = np.abs(Fe)
            for k in range(nmode):
                sel = (w_ext >= edges[k]) & (w_ext <= edges[k + 1])
                out["band"][a, b, k] = mag[sel].max()
            out["at_modes"][a, b] = np.abs(Fe[np.searchsorted(w_ext, modal.omega)])
        ol_peak = np.nanmax(np.abs(y[a, 0]))
        for b in range(1, nc):
            if absc[a, b] >= 0:
                y[a, b], V[a, b], out["div_t"][a, b] = cut_divergent(t, y[a, b], V[a, b], ol_peak,
                                                                     DIVERGENCE_FACTOR)
                _LOG.warning("%s: %s controller on the %s model is UNSTABLE (spectral abscissa %.4g); "
                             "response cut at t = %s s", case, CONTROLLERS[b], mname, absc[a, b],
                             out["div_t"][a, b])
    return out


def closed_loop_responses(
    modal: ModalResult | xr.Dataset,
    controllers: Mapping[str, tuple | xr.Dataset],
    *,
    modes: int,
    t_end: float,
    dt: float,
    w_min: float,
    w_max: float,
    w_points: int,
    settling_band: float,
    impulse: float,
) -> xr.Dataset:
    """Open- and closed-loop responses of the reduced and full models to an impulse of the tip force.

    Parameters
    ----------
    modal : ModalResult or xarray.Dataset
        The modal data (or the modal stage's dataset).
    controllers : mapping of str to (A, B, C, D), control.StateSpace, xarray.Dataset or None
        ``"nominal"`` and ``"robust"``: controllers from the sensor voltage
        to the actuator voltage (:func:`piezofgm.models.statespace.closed_loop_data`),
        as matrices or models, or the synthesis stage's datasets holding them.
        None, or a synthesis record without a controller
        (:func:`~piezofgm.studies.synthesis_records.is_feasible` False), stands
        for a design that has none: its responses are NaN.
    modes : int
        Modes of the reduced (design) model.
    t_end, dt : float
        Time horizon and step (s) of the impulse responses.
    w_min, w_max : float
        Frequency range (rad/s) of the stored frequency responses.
    w_points : int
        Log-spaced frequencies in that range.
    settling_band : float
        Relative settling band of the settling time.
    impulse : float
        Impulse of the tip force (N s).

    Returns
    -------
    xarray.Dataset
        Responses, band peaks, stability, peaks and settling times on
        (model, controller, ...) (:class:`piezofgm.io.names.ClosedLoop`);
        ``designed`` on (controller) is 0 for a design without a controller
        (its values NaN, ``stable`` 0).

    Examples
    --------
    >>> from piezofgm.studies.modal import modal_database
    >>> K0 = ([], [], [], [[0.0]])      # the matrices (A, B, C, D) of the static gain 0
    >>> ds = closed_loop_responses(modal_database({"beam": {"elements": 4}}, 1.0),
    ...                            {"nominal": K0, "robust": K0}, modes=2, t_end=0.1, dt=1e-3,
    ...                            w_min=1.0, w_max=1e3, w_points=50, settling_band=0.02, impulse=1.0)
    >>> float(abs(ds.y_impulse.sel(controller="nominal") - ds.y_impulse.sel(controller="open_loop")).max())
    0.0
    >>> ds = closed_loop_responses(modal_database({"beam": {"elements": 4}}, 1.0),
    ...                            {"nominal": K0, "robust": None}, modes=2, t_end=0.1, dt=1e-3,
    ...                            w_min=1.0, w_max=1e3, w_points=50, settling_band=0.02, impulse=1.0)
    >>> ds.designed.values.tolist(), bool(ds.spectral_abscissa.sel(controller="robust").isnull().all())
    ([1, 1, 0], True)
    """
    if isinstance(modal, xr.Dataset):
        modal = ModalResult.from_dataset(modal)
    missing = [c for c in CONTROLLERS[1:] if c not in controllers]
    if missing:
        raise ValueError(f"controllers: missing {missing} (need {list(CONTROLLERS[1:])})")
    n = float(modal.n)
    case = f"stage closedloop, n = {n:g}"
    controllers = {c: _controller(K, c, case) for c, K in controllers.items()}
    designed = np.array([1] + [int(controllers[c] is not None) for c in CONTROLLERS[1:]], dtype=np.int8)
    modes = int(modes)
    G = {"reduced": modal_model(modal, modes), "full": modal_model(modal)}
    t, w, w_ext = _grids(modal, t_end, dt, w_min, w_max, w_points)
    r = _responses(G, controllers, modal, t, w, w_ext, float(impulse), case)
    stable = (r["absc"] < 0).astype(np.int8)
    yf = np.where(np.isfinite(r["y"]), r["y"], 0.0)
    pk_y = peak(yf)
    pk_V = peak(np.where(np.isfinite(r["V"]), r["V"], 0.0))
    ts = settling_time(t, yf, band=settling_band)
    ts = np.where(stable == 1, ts, np.inf)
    absent = designed == 0
    pk_y[:, absent], pk_V[:, absent], ts[:, absent] = np.nan, np.nan, np.nan  # y, V: NaN already
    ratio_band = r["band"] / r["band"][:, :1, :]
    for a, mname in enumerate(MODELS):
        for b in np.flatnonzero(designed[1:] == 1) + 1:
            _LOG.info("%s: %s on %s model: stable %d, peak |y| %.4g m, peak |V| %.4g V, settling %.4g s, "
                      "max band-peak ratio CL/OL %.3f dB", case, CONTROLLERS[b], mname, stable[a, b],
                      pk_y[a, b], pk_V[a, b], ts[a, b], 20 * np.log10(ratio_band[a, b].max()))
    mc, mcm = ("model", "controller"), ("model", "controller", "mode")
    data = {
        CL.Y_IMPULSE: CL.Y_IMPULSE.variable(("model", "controller", "time"), r["y"]),
        CL.V_IMPULSE: CL.V_IMPULSE.variable(("model", "controller", "time"), r["V"]),
        CL.T_FY_MAG: CL.T_FY_MAG.variable(("model", "controller", "omega"), r["T"]),
        CL.T_FV_MAG: CL.T_FV_MAG.variable(("model", "controller", "omega"), r["Tv"]),
        CL.BAND_PEAK: CL.BAND_PEAK.variable(mcm, r["band"]),
        CL.BAND_PEAK_RATIO: CL.BAND_PEAK_RATIO.variable(mcm, ratio_band),
        CL.T_FY_AT_MODES: CL.T_FY_AT_MODES.variable(mcm, r["at_modes"]),
        CL.SPECTRAL_ABSCISSA: CL.SPECTRAL_ABSCISSA.variable(mc, r["absc"]),
        CL.STABLE: CL.STABLE.variable(mc, stable),
        CL.DESIGNED: CL.DESIGNED.variable(("controller",), designed),
        CL.DIVERGENCE_TIME: CL.DIVERGENCE_TIME.variable(mc, r["div_t"]),
        CL.PEAK_Y: CL.PEAK_Y.variable(mc, pk_y),
        CL.PEAK_V: CL.PEAK_V.variable(mc, pk_V),
        CL.SETTLING_TIME: CL.SETTLING_TIME.variable(mc, ts),
        CL.OMEGA_MODES: CL.OMEGA_MODES.variable(("mode",), modal.omega),
        CL.IMPULSE: CL.IMPULSE.variable((), float(impulse)),
        CL.SETTLING_BAND: CL.SETTLING_BAND.variable((), settling_band),
        CL.REDUCTION_MODES: CL.REDUCTION_MODES.variable((), modes),
        CL.N: CL.N.variable((), n),
    }
    coords = {
        CL.MODEL.name: CL.MODEL.coord(np.array(MODELS, dtype=str)),
        CL.CONTROLLER.name: CL.CONTROLLER.coord(np.array(CONTROLLERS, dtype=str)),
        CL.TIME.name: CL.TIME.coord(t),
        CL.OMEGA.name: CL.OMEGA.coord(w),
        CL.MODE.name: CL.MODE.coord(np.arange(1, modal.n_modes + 1)),
    }
    return xr.Dataset({str(k): v for k, v in data.items()}, coords=coords)
