"""Stage ``reduction``: full and reduced models, the uncertain LFT model, the truncation weight e(s)."""

from __future__ import annotations

import logging
from collections.abc import Mapping

import numpy as np
import xarray as xr

from piezofgm.beam.modal import ModalResult
from piezofgm.io.names import Reduction as R
from piezofgm.models.errorbound import (
    KINDS,
    ErrorBoundFit,
    bound_holds,
    bound_ratio,
    fit_error_bound,
    fit_grid,
    paper_bound_from,
    paper_channel_scale,
    static_correction_data,
    static_residual,
    truncation_error,
    weight_magnitude,
)
from piezofgm.models.lft import (
    append_truncation_weights_data,
    balance_blocks_data,
    modal_lft_data,
    selected_modes,
    uncertain_matrices_to_dataset,
)
from piezofgm.models.simulation import frequency_samples
from piezofgm.models.statespace import INPUTS, OUTPUTS, matrices_to_dataset, modal_model, state_labels

__all__ = ["reduce", "PAPER_SCALING_RULE"]

#: How the paper's one e(s) (Eq. 46, m/V, channel V -> y) is applied to both truncation channels.
PAPER_SCALING_RULE = (
    "e_y(s) = Eq. (46) (reduction.error_bound.paper, m/V); e_vs(s) = e_y(s) x |R_vs| / |R_y|, "
    "R = the static (DC) gain of the dropped modes from V in each channel (static_residual): "
    "the ratio of what the weight stands for in the two channels, at the one frequency where "
    "the dropped modes' gains are free of resonance")

_LOG = logging.getLogger("piezofgm.stage")
CHANNELS = R.CHANNELS


def _fit_weights(G_full, G_red, modal: ModalResult, modes: int, eb: Mapping, case: str, scale=None):
    """e(s) per channel on the fit grid, checked on an independent, denser grid.

    Fitted (kinds ``fitted``, ``static_corrected``): a fit that does not bound
    the error is an error. The paper's weight (``scale`` given, kind ``paper``)
    is taken as it is; where it fails is recorded, not refused.
    """
    w = fit_grid(modal.omega, eb["grid_points"], eb["grid_low"], eb["grid_high"])
    # independent verification grid: 4x denser, plus the truncated modal frequencies
    w_ver = np.union1d(fit_grid(modal.omega, 4 * eb["grid_points"], eb["grid_low"], eb["grid_high"]),
                       modal.omega[modes:])
    err = truncation_error(G_full, G_red, w)
    err_ver = truncation_error(G_full, G_red, w_ver)
    fits = {}
    for k, ch in enumerate(CHANNELS):
        if scale is None:
            fit = fit_error_bound(w, err[ch], margin=eb["margin"])
        else:
            fit = _paper_weight(eb["paper"], float(scale[k]), w, err[ch])
        ratio_ver = bound_ratio(fit.gain, fit.omega, fit.zeta, w_ver, err_ver[ch])
        if scale is None and (fit.min_ratio < eb["margin"] * (1 - 1e-9) or ratio_ver.min() < 1.0):
            raise RuntimeError(f"{case}: e(s) fit for channel V->{ch} does not bound the truncation "
                               f"error (min ratio {fit.min_ratio:.4g} on the fit grid, "
                               f"{ratio_ver.min():.4g} on the verification grid)")
        fits[ch] = (fit, ratio_ver)
        _LOG.info("%s: e_%s(s) = %.4g s^2/(s^2 + 2*%.4g*%.4g s + %.4g^2); min ratio %.4f (fit grid), "
                  "%.4f (verification grid); mean log overbound %.3f decades",
                  case, ch, fit.gain, fit.zeta, fit.omega, fit.omega, fit.min_ratio,
                  ratio_ver.min(), fit.log_overbound)
    return w, w_ver, err, fits


def _paper_weight(pp: Mapping, scale: float, w, err) -> ErrorBoundFit:
    """The paper's Eq. (46) times ``scale``, described like a fit on the grid ``w``."""
    gain = float(pp["gain"]) * scale
    ratio = bound_ratio(gain, pp["omega"], pp["zeta"], w, err)
    lw = np.log10(w)
    over = np.log10(weight_magnitude(gain, pp["omega"], pp["zeta"], w)) - np.log10(np.abs(err))
    return ErrorBoundFit(gain=gain, omega=float(pp["omega"]), zeta=float(pp["zeta"]), margin=float("nan"),
                         min_ratio=float(ratio.min()),
                         log_overbound=float(np.trapezoid(over, lw) / (lw[-1] - lw[0])),
                         info={"binding_frequency": float(w[int(np.argmin(ratio))])})


def _paper_scale(residual, kind: str, case: str):
    """:func:`paper_channel_scale` (NaN when undefined, an error if ``kind`` is ``paper``)."""
    if residual[0, 0] != 0:
        return paper_channel_scale(residual)
    if kind == "paper":
        raise ValueError(f"{case}: the dropped modes have no static gain in V -> y, so the paper's e(s) "
                         "cannot be scaled to the sensor channel (reduction.error_bound.kind = paper)")
    return np.full(2, np.nan)


def _above_band(fits, w_ver, edge: float) -> dict[str, tuple[bool, float, bool]]:
    """Per channel: (holds above the band edge, min ratio there, holds everywhere) on the verification grid."""
    out = {}
    for ch in CHANNELS:
        ratio_ver = fits[ch][1]
        above, low = bound_holds(ratio_ver, w_ver, edge)
        out[ch] = (above, low, bound_holds(ratio_ver, w_ver)[0])
    return out


def reduce(modal: ModalResult | xr.Dataset, *, modes: int, uncertainty: Mapping,
           error_bound: Mapping) -> xr.Dataset:
    """Full and reduced models of one beam, its uncertain LFT model and the truncation weight.

    Parameters
    ----------
    modal : ModalResult or xarray.Dataset
        The modal data (or the modal stage's dataset).
    modes : int
        Modes kept in the reduced (design) model, below the number of FE modes.
    uncertainty : mapping
        Config ``reduction.uncertainty``: ``frequency``, ``damping`` (relative
        ranges) and ``form`` of the uncertain model.
    error_bound : mapping
        Config ``reduction.error_bound``: ``kind`` (``fitted``, ``paper``,
        ``static_corrected``; :data:`piezofgm.models.errorbound.KINDS`),
        ``grid_points``, ``grid_low``, ``grid_high``, ``margin`` (unused by
        ``paper``), ``above_band_factor`` and the paper's weight ``paper``
        (``gain``, ``omega``, ``zeta``; scaled per channel by
        :data:`PAPER_SCALING_RULE`).

    Returns
    -------
    xarray.Dataset
        Magnitudes of the full/reduced models and their difference, the
        e(s) of ``kind`` per channel with its bound ratios and whether it
        holds everywhere on the verification grid and above the kept band
        (``bound_holds``, ``bound_holds_above_band``, ``bound_band_edge``),
        the paper's e(s), the static feedthrough of the reduced model (zero
        unless ``static_corrected``), the state spaces ``G_full``, ``G_red``
        and the uncertain model ``M`` (:class:`piezofgm.io.names.Reduction`);
        the global attribute ``error_bound_kind``.

    Raises
    ------
    ValueError
        If ``modes`` is not below the number of FE modes, or ``kind`` is unknown.
    RuntimeError
        If a fitted e(s) (kinds ``fitted``, ``static_corrected``) does not bound
        the truncation error on the verification grid.

    Examples
    --------
    >>> from piezofgm.studies.modal import modal_database
    >>> ds = reduce(modal_database({"beam": {"elements": 6}}, 1.0), modes=2,
    ...             uncertainty={"frequency": 0.01, "damping": 0.01, "form": "exact"},
    ...             error_bound={"kind": "static_corrected", "grid_points": 200, "grid_low": 0.01,
    ...                          "grid_high": 3.0, "margin": 1.2, "above_band_factor": 1.0,
    ...                          "paper": {"gain": 0.02, "omega": 400.0, "zeta": 0.7}})
    >>> bool((ds.e_min_ratio_verification >= 1.0).all()), ds.bound_holds.values.tolist()
    (True, [1, 1])
    """
    if isinstance(modal, xr.Dataset):
        modal = ModalResult.from_dataset(modal)
    n = float(modal.n)
    case = f"stage reduction, n = {n:g}"
    modes = int(modes)
    if modes >= modal.n_modes:
        raise ValueError(f"{case}: reduction.modes = {modes} must be below the "
                         f"{modal.n_modes} flexural modes of the FE model")
    kind = error_bound["kind"]
    if kind not in KINDS:
        raise ValueError(f"{case}: reduction.error_bound.kind must be one of {KINDS}, got {kind!r}")
    # the models as matrices (inputs [V, f], outputs [y, v_s]): no python-control in the stage
    G_full = modal_model(modal)
    residual = static_residual(modal, modes)
    feedthrough = residual if kind == "static_corrected" else np.zeros_like(residual)
    G_red = modal_model(modal, modes)
    if kind == "static_corrected":
        G_red = (*G_red[:3], static_correction_data(G_red[3], feedthrough, INPUTS, OUTPUTS))
    eb, pp = error_bound, error_bound["paper"]
    scale = _paper_scale(residual, kind, case)
    w, w_ver, err, fits = _fit_weights(G_full, G_red, modal, modes, eb, case,
                                       scale if kind == "paper" else None)
    edge = float(eb["above_band_factor"]) * float(modal.omega[modes - 1])
    holds = _above_band(fits, w_ver, edge)
    for ch in CHANNELS:
        _LOG.info("%s: e_%s (%s) bounds the error everywhere on the verification grid: %s; above %.4g rad/s: "
                  "%s (min ratio %.4g)", case, ch, kind, holds[ch][2], edge, holds[ch][0], holds[ch][1])
    paper_ratio = bound_ratio(pp["gain"], pp["omega"], pp["zeta"], w, err["y"])
    paper_from = paper_bound_from(paper_ratio, w)
    _LOG.info("%s: paper e(s) min ratio %.4g on the grid; bounds the V->y error above %.4g rad/s",
              case, paper_ratio.min(), paper_from)
    coefficients, numbers = selected_modes(modal, modes)
    M, ins, outs, states, structure, _ = modal_lft_data(*coefficients, uncertainty["frequency"],
                                                        uncertainty["damping"], form=uncertainty["form"],
                                                        mode_numbers=numbers)
    if kind == "static_corrected":
        M = (*M[:3], static_correction_data(M[3], feedthrough, ins, outs))
    # balanced block normalisation (same uncertainty set; needed by the scalar multiplier)
    weights = {ch: fits[ch][0].matrices() for ch in CHANNELS}
    M, ins, outs, states, structure = append_truncation_weights_data(M, ins, outs, states, structure, weights)
    M, scaling = balance_blocks_data(M, ins, outs, structure, w)
    _LOG.info("%s: block scalings %s", case, dict(zip(structure.names, scaling)))
    ds = _dataset(modal, modes, G_full, G_red, w, err, fits, eb, paper_ratio, paper_from)
    models = [matrices_to_dataset(*G, name, inputs=INPUTS, outputs=OUTPUTS, states=state_labels(modal, sel))
              for G, name, sel in ((G_full, R.FULL_MODEL, None), (G_red, R.REDUCED_MODEL, modes))]
    ds = xr.merge([ds, _bound_dataset(kind, residual, feedthrough, scale, holds, edge), *models,
                   uncertain_matrices_to_dataset(M, ins, outs, states, structure, uncertainty["form"],
                                                 R.UNCERTAIN_MODEL)], combine_attrs="override")
    ds[f"{R.UNCERTAIN_MODEL}_A"].attrs.update({R.R_OMEGA_ATTR: uncertainty["frequency"],
                                               R.R_ZETA_ATTR: uncertainty["damping"]})
    ds.attrs[R.ERROR_BOUND_KIND_ATTR] = kind
    ds.attrs[R.PAPER_SCALE_ATTR] = PAPER_SCALING_RULE
    return ds


def _bound_dataset(kind, residual, feedthrough, scale, holds, edge) -> xr.Dataset:
    """What the bound of ``kind`` is and where it holds, per channel."""
    ch = (R.CHANNEL.name,)
    data = {
        R.STATIC_FEEDTHROUGH: R.STATIC_FEEDTHROUGH.variable((R.CHANNEL.name, R.INPUT.name), feedthrough),
        R.PAPER_SCALE: R.PAPER_SCALE.variable(ch, scale),
        R.BOUND_HOLDS: R.BOUND_HOLDS.variable(ch, np.array([holds[c][2] for c in CHANNELS], dtype=np.int8)),
        R.BOUND_HOLDS_ABOVE_BAND: R.BOUND_HOLDS_ABOVE_BAND.variable(
            ch, np.array([holds[c][0] for c in CHANNELS], dtype=np.int8)),
        R.BOUND_MIN_RATIO_ABOVE_BAND: R.BOUND_MIN_RATIO_ABOVE_BAND.variable(ch, [holds[c][1] for c in CHANNELS]),
        R.BOUND_BAND_EDGE: R.BOUND_BAND_EDGE.variable((), edge),
    }
    coords = {R.CHANNEL.name: R.CHANNEL.coord(np.array(CHANNELS, dtype=str)),
              R.INPUT.name: R.INPUT.coord(np.array(INPUTS, dtype=str))}
    ds = xr.Dataset({str(k): v for k, v in data.items()}, coords=coords)
    ds[str(R.STATIC_FEEDTHROUGH)].attrs[R.ERROR_BOUND_KIND_ATTR] = kind
    return ds


def _dataset(modal, modes, G_full, G_red, w, err, fits, eb, paper_ratio, paper_from) -> xr.Dataset:
    pp = eb["paper"]
    F_full = frequency_samples(G_full, w)
    F_red = frequency_samples(G_red, w)
    # static residual of the dropped modes (the high-pass weight vanishes at 0)
    res = static_residual(modal, modes)
    static = {"y": float(res[0, 0]), "v_s": float(res[1, 0])}
    fit = {c: fits[c][0] for c in CHANNELS}
    ch = ("channel",)
    data = {
        R.G_FULL_MAG: R.G_FULL_MAG.variable(("channel", "omega"), np.abs(F_full[:, 0, :])),
        R.G_RED_MAG: R.G_RED_MAG.variable(("channel", "omega"), np.abs(F_red[:, 0, :])),
        R.G_FULL_YF_MAG: R.G_FULL_YF_MAG.variable(("omega",), np.abs(F_full[0, 1, :])),
        R.G_RED_YF_MAG: R.G_RED_YF_MAG.variable(("omega",), np.abs(F_red[0, 1, :])),
        R.ERROR_MAG: R.ERROR_MAG.variable(("channel", "omega"), np.vstack([np.abs(err[c]) for c in CHANNELS])),
        R.E_MAG: R.E_MAG.variable(("channel", "omega"), np.vstack([fit[c].magnitude(w) for c in CHANNELS])),
        R.E_RATIO: R.E_RATIO.variable(("channel", "omega"), np.vstack(
            [bound_ratio(fit[c].gain, fit[c].omega, fit[c].zeta, w, err[c]) for c in CHANNELS])),
        R.E_GAIN: R.E_GAIN.variable(ch, [fit[c].gain for c in CHANNELS]),
        R.E_OMEGA: R.E_OMEGA.variable(ch, [fit[c].omega for c in CHANNELS]),
        R.E_ZETA: R.E_ZETA.variable(ch, [fit[c].zeta for c in CHANNELS]),
        R.E_MIN_RATIO: R.E_MIN_RATIO.variable(ch, [fit[c].min_ratio for c in CHANNELS]),
        R.E_MIN_RATIO_VERIFICATION: R.E_MIN_RATIO_VERIFICATION.variable(ch, [fits[c][1].min() for c in CHANNELS]),
        R.E_LOG_OVERBOUND: R.E_LOG_OVERBOUND.variable(ch, [fit[c].log_overbound for c in CHANNELS]),
        R.E_BINDING_FREQUENCY: R.E_BINDING_FREQUENCY.variable(
            ch, [fit[c].info["binding_frequency"] for c in CHANNELS]),
        R.STATIC_RESIDUAL: R.STATIC_RESIDUAL.variable(ch, [static[c] for c in CHANNELS]),
        R.MARGIN: R.MARGIN.variable((), eb["margin"] if eb["kind"] != "paper" else np.nan),  # paper: no fit
        R.PAPER_E_MAG: R.PAPER_E_MAG.variable(("omega",), weight_magnitude(pp["gain"], pp["omega"], pp["zeta"], w)),
        R.PAPER_E_RATIO: R.PAPER_E_RATIO.variable(("omega",), paper_ratio),
        R.PAPER_E_MIN_RATIO: R.PAPER_E_MIN_RATIO.variable((), paper_ratio.min()),
        R.PAPER_E_BOUNDS_FROM: R.PAPER_E_BOUNDS_FROM.variable((), paper_from),
        R.OMEGA_MODES: R.OMEGA_MODES.variable(("mode",), modal.omega),
        R.REDUCTION_MODES: R.REDUCTION_MODES.variable((), modes),
        R.N: R.N.variable((), float(modal.n)),
    }
    coords = {
        R.OMEGA.name: R.OMEGA.coord(w),
        R.CHANNEL.name: R.CHANNEL.coord(np.array(CHANNELS, dtype=str)),
        R.MODE.name: R.MODE.coord(np.arange(1, modal.n_modes + 1)),
    }
    return xr.Dataset({str(k): v for k, v in data.items()}, coords=coords)
