"""Stage ``lqr``: LQR (reduced modal state) and LQG (Kalman observer) designs for one case.

Each weight ``R`` gives a state feedback ``V = -K x_r`` on the reduced modal
state (paper Eqs. 47-49) applied to the full-order model as the paper does,
and the same gain on a Kalman estimate from the sensor voltage (LQG). With
``selection: matched`` the two weights are chosen on the case's full-order
model: ``R_settling`` gives the LQR the settling time of the robust
controller, ``R_voltage`` its peak voltage, and ``R_common`` the settling
time ``lqr.common_settling_time``, one target for every n, so that designs
of different n are compared at equal performance (:func:`match_weights`). The stage
designs the controllers and evaluates their nominal impulse responses on the
full-order model; their Monte Carlo robustness and stability margins are the
montecarlo and margins stages', with the same samples and grids as the
H-infinity controllers.
"""

from __future__ import annotations

import logging
from typing import Any, Callable, Mapping

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from piezofgm.beam.modal import ModalData, ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import Lqr
from piezofgm.models import metrics, simulation
from piezofgm.models.statespace import matrices_to_dataset
from piezofgm.robustness import montecarlo as mc
from piezofgm.synthesis import lqr as lq

__all__ = ["R_BOUNDS", "R_POINTS", "R_LOG_TOL", "match_weights", "open_loop_settling_limit", "compare_lqr",
           "impulse_design", "matched_impulse", "recorded_impulse"]

#: Interval of the log-spaced scan of the matched weights (1/V^2).
R_BOUNDS = (1e-20, 1e6)
#: Points of that scan (one per decade).
R_POINTS = 27
#: Accuracy in log10 R of the bisection of the crossing.
R_LOG_TOL = 1e-3

_LOG = logging.getLogger("piezofgm.stage")
_v = artifacts.variable


def match_weights(metric: Callable[[float], tuple[float, float]], targets: Mapping[str, tuple[int, float]],
                  *, bounds: tuple[float, float] = R_BOUNDS, points: int = R_POINTS,
                  log_tol: float = R_LOG_TOL, log: logging.Logger | None = None,
                  case: str = "lqr") -> tuple[dict[str, float], dict[str, int]]:
    """Weights ``R`` at which the LQR metrics reach their targets, with a fallback.

    Each target is matched by :func:`piezofgm.synthesis.lqr.select_weight`
    (a log scan of ``points`` over ``bounds``, then bisection to ``log_tol``
    in ``log10 R``). If a target is not bracketed, the scan point whose
    metric is closest to it is used instead and the weight is marked as not
    matched.

    Parameters
    ----------
    metric : callable
        ``R -> (metric_0, metric_1, ...)`` (e.g. settling time, peak voltage).
    targets : mapping
        ``label -> (index, target)``: the entry ``index`` of ``metric(R)``
        should equal ``target``.
    bounds : (float, float), optional
        Scan interval of ``R``.
    points : int, optional
        Points of the log scan.
    log_tol : float, optional
        Accuracy of the crossing in ``log10 R``.
    log : logging.Logger, optional
        Where the results and fallbacks are reported.
    case : str, optional
        Case label of the log messages.

    Returns
    -------
    weights : dict
        ``label -> R``.
    matched : dict
        ``label -> 1`` if the target was bracketed and matched, ``0`` if the
        closest scan point was used.

    Examples
    --------
    >>> w, ok = match_weights(lambda R: (np.log10(R),), {"R_a": (0, -3.0), "R_b": (0, 9.0)},
    ...                       bounds=(1e-6, 1e6), points=13)
    >>> round(float(np.log10(w["R_a"])), 2), ok["R_a"], w["R_b"], ok["R_b"]
    (-3.0, 1, 1000000.0, 0)
    """
    log = _LOG if log is None else log
    span = np.log10(bounds[1]) - np.log10(bounds[0])
    iterations = int(np.ceil(np.log2(span / (points - 1) / log_tol)))
    weights, matched = {}, {}
    for label, (idx, target) in targets.items():
        def fn(R, idx=idx):
            return metric(R)[idx]
        try:
            R, val = lq.select_weight(fn, target, bounds=bounds, points=points, iterations=iterations)
            matched[label] = 1
        except ValueError as exc:
            grid = np.logspace(np.log10(bounds[0]), np.log10(bounds[1]), points)
            vals = np.array([fn(r) for r in grid])
            R = float(grid[np.nanargmin(np.abs(vals - target))])
            val = fn(R)
            matched[label] = 0
            log.warning("%s: %s not matched (%s); closest R on the scan used", case, label, exc)
        weights[label] = R
        log.info("%s: %s = %.4g 1/V^2 (target %.4g, achieved %.4g)", case, label, R, target, val)
    return weights, matched


def open_loop_settling_limit(data: ModalData, *, band: float, dt: float, t_min: float = 0.0) -> float:
    """Settling time of the uncontrolled model's impulse response of ``y``, from its modal poles.

    The LQR gain tends to zero as ``R`` grows without bound (the open loop is
    stable), so this is the limit of the LQR settling time as ``R -> inf``.
    Each mode contributes ``c_i b_i (e^{p1 t} - e^{p2 t}) / (p1 - p2)`` to the
    impulse response (``p1, p2`` the roots of ``s^2 + 2 zeta_i w_i s + w_i^2``:
    under- and overdamped modes alike). The response is evaluated on a grid
    of step ``dt`` up to a horizon past which the sum of the modes' envelopes
    stays inside the band, so that no later exit is missed; the settling time
    is the last exit of ``band`` times the peak (:func:`piezofgm.models.metrics.settling_time`).

    Parameters
    ----------
    data : ModalData
        Modal coefficients of the model (one case).
    band : float
        Relative settling band.
    dt : float
        Time step of the grid (s).
    t_min : float, optional
        Shortest horizon (s).

    Returns
    -------
    float
        Settling time (s).

    Examples
    --------
    >>> d = ModalData([2.0], [0.05], [0.0], [1.0], [1.0], [0.0])   # one mode: envelope e^{-0.1 t}
    >>> ts = open_loop_settling_limit(d, band=0.02, dt=0.001)
    >>> bool(abs(ts - np.log(1 / 0.02) / 0.1) < np.pi / 2)     # within a half period of the envelope's time
    True
    """
    w, z = np.asarray(data.omega, float), np.asarray(data.zeta, float)
    gain = np.asarray(data.c_output, float) * np.asarray(data.b_force, float)
    keep = gain != 0
    w, z, gain = w[keep], z[keep], gain[keep]
    root = np.sqrt((z**2 - 1).astype(complex))
    p1, p2 = w * (-z + root), w * (-z - root)
    split = np.abs(p1 - p2) > 1e-9 * w
    coef = np.where(split, gain / np.where(split, p1 - p2, 1.0), gain)  # critical damping: gain t e^{pt}

    def response(t):
        e1, e2 = np.exp(np.outer(t, p1)), np.exp(np.outer(t, p2))
        return np.real(np.where(split, coef * (e1 - e2), coef * t[:, None] * e1)).sum(axis=1)

    def envelope(t):
        return float(np.sum(np.abs(coef) * np.where(split, 2.0, t) * np.exp(p1.real * t)))

    horizon = max(float(t_min), 2 * np.pi / float(np.min(w)))  # at least a period of the slowest mode
    peak = np.abs(response(np.arange(int(horizon / dt) + 1) * dt)).max()
    while envelope(horizon) > band * peak:
        horizon *= 1.5
    t = np.arange(int(np.ceil(horizon / dt)) + 1) * dt
    return float(metrics.settling_time(t, response(t), band))


class _FullModel:
    """Impulse responses of the full-order model closed with a controller."""

    def __init__(self, modal: ModalResult, t: NDArray, impulse: float, band: float):
        self.base = modal.data()
        self.t, self.impulse, self.band = t, impulse, band
        self.cache: dict[float, tuple[float, float]] = {}

    def response(self, controller) -> NDArray | None:
        """``[y, V]`` after the impulse, or ``None`` if the closed loop is unstable."""
        A, B, C = mc.close_loops(self.base, controller)
        if simulation.spectral_abscissa_batch(A)[0] >= 0:
            return None
        return simulation.impulse_samples_batch(A, B, C, self.t, magnitude=self.impulse)[0]

    def settling_and_peak_V(self, y: NDArray | None) -> tuple[float, float]:
        if y is None:
            return (np.inf, np.inf)
        return float(metrics.settling_time(self.t, y[0], self.band)), float(metrics.peak(y[1]))


def _gain(red: ModalData, R: float, lp: Mapping) -> NDArray:
    """LQR gain of weight ``R`` on the reduced modes ``red``."""
    K, _ = lq.modal_lqr(red.omega, red.zeta, red.b_actuator, R, Q=lp["Q"], q_scale=float(lp["q_scale"]))
    return K


def _designs(red: ModalData, weights: Mapping[str, float], lp: Mapping,
             case: str) -> dict[str, NDArray | tuple]:
    """LQR gain and LQG controller (its matrices) of each weight."""
    controllers: dict[str, NDArray | tuple] = {}
    for label, R in weights.items():
        K = _gain(red, R, lp)
        Kq, obs_poles = lq.modal_lqg_matrices(red.omega, red.zeta, red.b_actuator, red.b_force, red.c_sensor, K,
                                     process_noise=float(lp["observer"]["process_noise"]),
                                     sensor_noise=float(lp["observer"]["sensor_noise"]))
        if not np.all(obs_poles.real < 0):
            raise RuntimeError(f"{case}: Kalman observer for {label} is not stable")
        controllers[f"lqr_{label}"] = K
        controllers[f"lqg_{label}"] = Kq
    return controllers


def _dataset(full: _FullModel, y_rob: NDArray, targets: tuple[float, float, float, float], weights: Mapping[str, float],
             matched: Mapping[str, int], controllers: Mapping, modes: int, n: float,
             log: logging.Logger, case: str) -> xr.Dataset:
    """The comparison artifact: weights, gains, nominal responses and their metrics."""
    t, band = full.t, full.band
    names = list(controllers)
    resp_y = np.full((len(names) + 1, t.size), np.nan)
    resp_V = np.full((len(names) + 1, t.size), np.nan)
    resp_y[0], resp_V[0] = y_rob
    stable_full = [1]
    for i, c in enumerate(names):
        y = full.response(controllers[c])
        stable_full.append(int(y is not None))
        if y is None:
            log.warning("%s: %s does not stabilise the full-order model", case, c)
            continue
        resp_y[i + 1], resp_V[i + 1] = y
        log.info("%s: %s: settling %.4g s, peak |y| %.4g m, peak |V| %.4g V", case, c,
                 metrics.settling_time(t, y[0], band), metrics.peak(y[0]), metrics.peak(y[1]))
    labels = list(weights)
    gains = np.vstack([controllers[f"lqr_{lb}"] for lb in labels])
    data = {
        "R": _v(("weight",), [weights[lb] for lb in labels], "1/V^2", "LQR input weight"),
        "matched": _v(("weight",), [matched[lb] for lb in labels], "1",
                      "weight found by matching the robust controller (1) or given (0)"),
        "gain": _v(("weight", "reduced_state"), gains, "V per state unit",
                   "LQR gain K of V = -K x_r on [eta_1, eta_1_dot, ...]"),
        "response_y": _v(("controller_all", "time"), resp_y, "m",
                         "tip deflection impulse response on the full-order model"),
        "response_V": _v(("controller_all", "time"), resp_V, "V",
                         "actuator voltage impulse response on the full-order model"),
        "stable_full": _v(("controller_all",), stable_full, "1", "stable on the full-order model (1/0)"),
        "settling_time": _v(("controller_all",), [metrics.settling_time(t, y, band) if np.all(np.isfinite(y))
                                                   else np.nan for y in resp_y], "s",
                            "settling time of the tip deflection (last exit of the band)"),
        "peak_y": _v(("controller_all",), [metrics.peak(y) for y in resp_y], "m", "peak |y|"),
        "rms_y": _v(("controller_all",), [metrics.rms(t, y) for y in resp_y], "m", "RMS of y over the horizon"),
        "peak_V": _v(("controller_all",), [metrics.peak(y) for y in resp_V], "V", "peak |V|"),
        "rms_V": _v(("controller_all",), [metrics.rms(t, y) for y in resp_V], "V", "RMS of V over the horizon"),
        "robust_settling_time": _v((), targets[0], "s",
                                   "settling time of the robust controller (target of R_settling)"),
        "robust_peak_V": _v((), targets[1], "V", "peak voltage of the robust controller (target of R_voltage)"),
        "common_settling_time": _v((), targets[2], "s",
                                   "settling time shared by every n (target of R_common; nan: not matched)"),
        "open_loop_settling_time": _v((), targets[3], "s",
                                      "settling time of the uncontrolled full model from its modal poles "
                                      "(limit of the LQR settling time as R -> inf)"),
        "n": _v((), n, "1", "volume-fraction index"),
    }
    coords = {
        "weight": ("weight", np.array(labels, dtype=str), {"units": "1", "long_name": "LQR weight label"}),
        "controller": ("controller", np.array(names, dtype=str), {"units": "1", "long_name": "LQR / LQG design"}),
        "controller_all": ("controller_all", np.array(["robust"] + names, dtype=str),
                           {"units": "1", "long_name": "controller (robust H-infinity first)"}),
        "time": ("time", t, {"units": "s", "long_name": "time after the impulse"}),
        "reduced_state": ("reduced_state", np.arange(2 * modes), {"units": "1", "long_name": "reduced modal state"}),
    }
    ds = xr.Dataset(data, coords=coords)
    for lb in labels:
        ds = xr.merge([ds, matrices_to_dataset(*controllers[f"lqg_{lb}"], f"Klqg_{lb}", inputs=lq.LQG_INPUTS,
                                               outputs=lq.LQG_OUTPUTS)], combine_attrs="override")
    return ds


def impulse_design(weights: Mapping[str, float], controller: str) -> str:
    """The LQR design whose peak voltage ``loads.impulse_match`` sets.

    Parameters
    ----------
    weights : mapping
        ``label -> R`` of the case's designs, in their order.
    controller : str
        ``smaller_R``: the smaller weight of the pair of Figs. 11-12 (the
        first two labels other than ``R_common``: ``R_settling`` and
        ``R_voltage`` when matched, the first two of ``lqr.R`` when given);
        otherwise a weight label.

    Returns
    -------
    str
        ``lqr_<label>``.

    Examples
    --------
    >>> impulse_design({"R_settling": 2e-5, "R_voltage": 1e-3, "R_common": 1e-9}, "smaller_R")
    'lqr_R_settling'
    >>> impulse_design({"R_settling": 2e-5, "R_voltage": 1e-3}, "R_voltage")
    'lqr_R_voltage'
    """
    if controller == "smaller_R":
        pair = [lb for lb in weights if lb != "R_common"][:2]
        return f"lqr_{min(pair, key=lambda lb: weights[lb])}"
    if controller not in weights:
        raise ValueError(f"loads.impulse_match.controller {controller!r} is not one of the designs "
                         f"{', '.join(weights)}")
    return f"lqr_{controller}"


def matched_impulse(modal: ModalResult, controller, peak_voltage: float, *, t: NDArray,
                    case: str = "lqr") -> float:
    """The impulse of the tip force at which a controller's peak voltage on the full-order model is ``peak_voltage``.

    The closed loop is linear, so the voltage scales with the impulse: the
    result is ``peak_voltage`` over the peak ``|V|`` of the response to a
    unit impulse (on the time grid ``t``).

    Parameters
    ----------
    modal : ModalResult
        The case (full-order model).
    controller : ndarray, tuple or control.StateSpace
        An LQR gain on the reduced modal state or a dynamic controller (its
        matrices ``(A, B, C, D)`` or the model), as
        :func:`piezofgm.robustness.montecarlo.close_loops` takes.
    peak_voltage : float
        Target peak ``|V|`` (V).
    t : ndarray
        Time grid of the response (s).
    case : str, optional
        Case label of the error message.

    Returns
    -------
    float
        The impulse (N s).

    Raises
    ------
    RuntimeError
        If the closed loop is unstable or the voltage stays zero.

    Examples
    --------
    >>> import piezofgm
    >>> modal = piezofgm.modal_analysis({"beam": {"elements": 8}}, 2.0)
    >>> red = modal.truncate(2).data()
    >>> K, _ = lq.modal_lqr(red.omega, red.zeta, red.b_actuator, 1e-4)   # V = -K x_r
    >>> t = np.arange(0, 20.0, 0.01)
    >>> x = matched_impulse(modal, K, 344.0, t=t)
    >>> peak = float(np.abs(_FullModel(modal, t, x, 0.02).response(K)[1]).max())
    >>> round(peak, 6)
    344.0
    """
    y = _FullModel(modal, t, 1.0, 0.02).response(controller)
    if y is None:
        raise RuntimeError(f"{case}: loads.impulse_match: the design does not stabilise the full-order model")
    unit_peak = float(metrics.peak(y[1]))
    if not unit_peak > 0:
        raise RuntimeError(f"{case}: loads.impulse_match: the design's voltage is zero")
    return float(peak_voltage) / unit_peak


def recorded_impulse(ds: xr.Dataset) -> float:
    """The impulse (N s) of an lqr artifact's responses: ``loads.impulse`` or the one ``loads.impulse_match`` set.

    Examples
    --------
    >>> recorded_impulse(xr.Dataset({"impulse": 2.5}))
    2.5
    """
    return float(ds[Lqr.IMPULSE])


def compare_lqr(modal: ModalResult, robust: tuple | NDArray, params: Mapping[str, Any],
                *, log: logging.Logger | None = None) -> xr.Dataset:
    """LQR and LQG designs of one case and their nominal responses on the full-order model.

    Parameters
    ----------
    modal : ModalResult
        Modal data of the case (the full-order model).
    robust : tuple, control.StateSpace or ndarray
        The robust H-infinity controller of the case (``v_s -> V``,
        positive feedback: its matrices ``(A, B, C, D)`` or the model; or a
        state-feedback gain, as
        :func:`piezofgm.robustness.montecarlo.close_loops` takes): its
        settling time and peak voltage are the targets of the matched
        weights, and its response is the first row of the responses.
    params : mapping
        ``lqr`` (section ``lqr``: ``selection``, ``Q``, ``q_scale``,
        ``observer``, ``common_settling_time`` for ``selection: matched``
        and ``R`` for ``selection: given``), ``simulation``
        (``t_end``, ``dt``, ``settling_band``), ``modes`` (reduced modes),
        ``impulse`` (N s) and optionally ``impulse_match`` (``loads.impulse_match``:
        ``None``, or ``peak_voltage`` and ``controller``, when the impulse is
        :func:`matched_impulse` of the design :func:`impulse_design` names
        and ``impulse`` is not used).
    log : logging.Logger, optional
        Where the designs are reported (default: the ``piezofgm.stage`` logger).

    Returns
    -------
    xarray.Dataset
        Weights ``R`` and whether they were matched (dimension ``weight``),
        LQR ``gain``, the LQG controllers ``Klqg_<label>_*``, and the
        responses ``response_y``, ``response_V`` with their metrics over
        ``controller_all`` (``robust`` first, then ``lqr_<label>``,
        ``lqg_<label>``), the ``impulse`` of the responses and the design
        ``impulse_matched_to`` (empty without ``impulse_match``).

    Raises
    ------
    RuntimeError
        If the robust controller does not stabilise the full-order model or
        a Kalman observer is unstable (the message names the stage and ``n``).

    Examples
    --------
    >>> import piezofgm
    >>> from piezofgm.studies.lqr import compare_lqr
    >>> modal = piezofgm.modal_analysis({"beam": {"elements": 8}}, 2.0)
    >>> K = ([[-1.0]], [[1.0]], [[0.0]], [[0.0]])   # (A, B, C, D) of V = 0: the open loop
    >>> params = {"lqr": {"selection": "given", "R": [1e-4], "Q": "modal_energy", "q_scale": 1.0,
    ...                   "observer": {"process_noise": 1.0, "sensor_noise": 1e-6}},
    ...           "simulation": {"t_end": 5.0, "dt": 0.05, "settling_band": 0.02},
    ...           "modes": 2, "impulse": 1.0}
    >>> ds = compare_lqr(modal, K, params)
    >>> [str(c) for c in ds["controller_all"].values]
    ['robust', 'lqr_R1', 'lqg_R1']
    """
    log = _LOG if log is None else log
    case = f"stage lqr, n = {modal.n:g}"
    sim, lp = params["simulation"], params["lqr"]
    modes = int(params["modes"])
    dt = float(sim["dt"])
    t = np.arange(int(round(float(sim["t_end"]) / dt)) + 1) * dt
    match = params.get("impulse_match")
    # with impulse_match the weights are found at a unit impulse: settling times and voltage
    # ratios do not depend on it (linear loop), the responses are then simulated at the match
    full = _FullModel(modal, t, 1.0 if match else float(params["impulse"]), float(sim["settling_band"]))
    red = modal.truncate(modes).data()
    y_rob = full.response(robust)
    if y_rob is None:
        raise RuntimeError(f"{case}: the robust controller does not stabilise the full-order model")
    ts_rob, pv_rob = full.settling_and_peak_V(y_rob)
    ts_open = open_loop_settling_limit(full.base, band=full.band, dt=dt, t_min=float(sim["t_end"]))
    log.info("%s: open-loop settling time of the full model (LQR limit as R -> inf): %.4g s", case, ts_open)
    log.info("%s: robust controller on the full model: settling %.4g s, peak voltage %.4g V", case, ts_rob, pv_rob)
    if lp["selection"] == "matched":
        def lqr_metrics(R):  # one full-order simulation per weight, shared by both matched metrics
            R = float(R)
            if R not in full.cache:
                full.cache[R] = full.settling_and_peak_V(full.response(_gain(red, R, lp)))
            return full.cache[R]

        ts_common = float(lp["common_settling_time"])
        weights, matched = match_weights(lqr_metrics, {"R_settling": (0, ts_rob), "R_voltage": (1, pv_rob),
                                                       "R_common": (0, ts_common)}, log=log, case=case)
        log.info("%s: %d full-order simulations for the weight search", case, len(full.cache))
    else:
        weights = {f"R{i + 1}": float(R) for i, R in enumerate(lp["R"])}
        matched = {label: 0 for label in weights}
        ts_common = np.nan
    controllers = _designs(red, weights, lp, case)
    matched_to = ""
    if match:
        matched_to = impulse_design(weights, match["controller"])
        impulse = matched_impulse(modal, controllers[matched_to], float(match["peak_voltage"]), t=t, case=case)
        log.info("%s: impulse %.6g N s gives %s a peak voltage of %g V (loads.impulse_match)", case, impulse,
                 matched_to, float(match["peak_voltage"]))
        full = _FullModel(modal, t, impulse, full.band)
        y_rob = full.response(robust)
        ts_rob, pv_rob = full.settling_and_peak_V(y_rob)
    ds = _dataset(full, y_rob, (ts_rob, pv_rob, ts_common, ts_open), weights, matched, controllers, modes,
                  float(modal.n), log, case)
    return ds.assign({Lqr.IMPULSE: Lqr.IMPULSE.variable((), full.impulse),
                      Lqr.IMPULSE_MATCHED_TO: Lqr.IMPULSE_MATCHED_TO.variable((), matched_to)})

