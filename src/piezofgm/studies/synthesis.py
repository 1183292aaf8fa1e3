"""Stage ``synthesis``: a verified H-infinity controller for one case.

``nominal``: LMI H-infinity design on the reduced model (no uncertainty).
``robust``: robust design on the uncertain reduced model (modal-parameter LFT
plus the truncation weights e(s)).

Besides the checks the synthesis routines make on their design plant, the
controller is accepted only if it passes checks on models the design never
saw: it must stabilise the reduced model; a robust controller must also
stabilise the full-order model, at every vertex of the kept modes' parameter
box too, and its scaled small-gain norm must certify the robust-performance
level. A failed check raises :class:`~piezofgm.synthesis.SynthesisError`
naming the stage and the case.

Before any design, a reduced model whose performance channel (force f ->
deflection y) or control channel (actuator V -> sensor v_s) is identically
zero on the kept modes is refused with a ValueError naming the stage and the
case (:func:`zero_channels`): an H-infinity level of such a plant (gamma 0,
or a controller that cannot act) means nothing, and it is not a finding to
record either. A reported gamma that is not a positive finite number is a
failed synthesis.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np
import xarray as xr

from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import Reduction, Synthesis
from piezofgm.models.hinfnorm import hinf_norm_data
from piezofgm.models.lft import UncertainModel, structure_from_dataset
from piezofgm.models.statespace import (
    closed_loop_data,
    matrices_from_dataset,
    matrices_to_dataset,
    modal_model,
    model_matrices,
    plant_data,
    spectral_abscissa,
)
from piezofgm.models.uncertainty import UncertaintyStructure
from piezofgm.studies.synthesis_records import KINDS, infeasible_record, is_feasible
from piezofgm.synthesis import SynthesisError, hinfsyn_lmi_data, robust_hinfsyn_lmi_data
from piezofgm.synthesis.verification import full_model_vertex_abscissa, scaled_small_gain_norm

__all__ = ["KINDS", "LOOP_GAIN_FLOOR", "ZERO_GAIN", "synthesize", "infeasible_record", "is_feasible", "zero_channels"]


_LOG = logging.getLogger("piezofgm.stage")


@dataclass
class _Design:
    """A synthesised controller (its matrices) with what the synthesis routine reported."""

    K: tuple
    CL: tuple
    gamma: float
    info: dict
    beta: float = float("nan")
    beta_block: np.ndarray | None = None
    checks: dict = field(default_factory=dict)


def _scalars(d: Mapping, prefix: str = "") -> dict[str, float]:
    """Flatten the numeric/bool scalars of a nested info dict (without run times)."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if artifacts.is_run_time_key(k):  # run times go to the benchmark file
            continue
        if isinstance(v, dict):
            out.update(_scalars(v, key + "."))
        elif isinstance(v, (bool, np.bool_)):
            out[key] = int(bool(v))
        elif isinstance(v, (int, float, np.integer, np.floating)) and np.isfinite(float(v)):
            out[key] = float(v)
    return out


#: The force or output gain of a mode counts as zero at or below this fraction of the mode's
#: largest deflection (see :func:`zero_channels`).
ZERO_GAIN = 1e-9
#: The control channel counts as zero if no kept mode gives more than this static sensor voltage
#: per actuator volt, ``|b_actuator c_sensor| / omega^2`` (V/V; the paper case's first mode at n = 2: 9e-6).
LOOP_GAIN_FLOOR = 1e-12


def zero_channels(modal: ModalResult, modes: int) -> list[str]:
    """The channels of the reduced model that are identically zero on its kept modes.

    Both tests are dimensionless. The force and output gains of a mode are
    its deflection at the load and at the output point (mass-normalised
    shapes), compared with the mode's largest deflection along the beam
    (:data:`ZERO_GAIN`); the control channel of a mode is its static
    sensor voltage per actuator volt, ``|b_actuator c_sensor| / omega^2``,
    compared with :data:`LOOP_GAIN_FLOOR`. (The cross-key rules of
    :mod:`piezofgm.studies.checks` refuse the configurations that give
    these, before any job: a load or output at a held end, layers on a beam
    that holds every DOF they act on.)

    Parameters
    ----------
    modal : ModalResult
        Modal data of the full-order model.
    modes : int
        Kept modes of the reduced model (the first ``modes``).

    Returns
    -------
    list of str
        A description of each zero channel: the performance channel (no
        kept mode has both a force and an output gain) and the control
        channel (no kept mode links actuator and sensor); empty if both
        carry signal.

    Examples
    --------
    >>> import piezofgm
    >>> modal = piezofgm.modal_analysis({"loads": {"output_position": 0.0}}, 2.0)
    >>> zero_channels(modal, 2)
    ['performance channel f -> y (disturbance at x = 20 m, output at x = 0 m)']
    """
    k = int(modes)
    scale = np.abs(modal.mode_shapes[:k]).max(axis=1)
    moved = (np.abs(modal.b_force[:k]) > ZERO_GAIN * scale) & (np.abs(modal.c_output[:k]) > ZERO_GAIN * scale)
    out = []
    if not moved.any():
        out.append(f"performance channel f -> y (disturbance at x = {modal.info['disturbance_x_m']:g} m, "
                   f"output at x = {modal.info['output_x_m']:g} m)")
    loop = np.abs(modal.b_actuator[:k] * modal.c_sensor[:k]) / modal.omega[:k] ** 2
    if not (loop > LOOP_GAIN_FLOOR).any():
        out.append(f"control channel V -> v_s (static gain of the {k} kept modes at most "
                   f"{loop.max():.3g} V/V)")
    return out


@dataclass
class _Uncertain:
    """The uncertain reduced model as the synthesis reads it: matrices, signal names, blocks."""

    M: tuple
    inputs: list
    outputs: list
    structure: UncertaintyStructure

    @property
    def n_delta(self) -> int:
        return self.structure.n_channels


def _uncertain(uncertain: UncertainModel | xr.Dataset) -> _Uncertain:
    """The matrices, signal names and blocks of an :class:`UncertainModel` or of the reduction artifact."""
    if isinstance(uncertain, xr.Dataset):
        name = Reduction.UNCERTAIN_MODEL
        return _Uncertain(matrices_from_dataset(uncertain, name),
                          [str(s) for s in uncertain[f"{name}_input"].values],
                          [str(s) for s in uncertain[f"{name}_output"].values],
                          structure_from_dataset(uncertain, name))
    M = uncertain.M
    return _Uncertain(model_matrices(M, "M"), list(M.input_labels), list(M.output_labels), uncertain.structure)


def _design(kind: str, G_red: tuple, unc: _Uncertain | None, params: Mapping) -> _Design:
    """Run the synthesis routine of ``kind`` on the reduced model (its matrices)."""
    rho, nu = float(params["effort_weight"]), float(params["noise_weight"])
    opts = dict(backoff=float(params["backoff"]), tol=float(params["tolerance"]))
    if kind == "nominal":
        P = plant_data(*G_red, 0, rho, nu, name="nominal_plant")
        return _Design(*hinfsyn_lmi_data(*P, 1, 1, **opts))
    rp = params["robust"]
    P = plant_data(*unc.M, unc.n_delta, rho, nu, inputs=unc.inputs, outputs=unc.outputs, name="robust_plant")
    K, CL, gamma, info = robust_hinfsyn_lmi_data(
        *P, 1, 1, unc.structure, multiplier=rp["multiplier"], beta_grid=int(rp["beta_points"]),
        n_samples=int(rp["samples"]), **opts)
    b = np.atleast_1d(np.asarray(info.get("beta", np.nan), dtype=float))
    beta = float(b[0]) if b.size == 1 or np.allclose(b, b[0]) else float("nan")
    return _Design(K, CL, gamma, info, beta, b)


def _accept(kind: str, d: _Design, modal: ModalResult, unc: _Uncertain | None, params: Mapping,
            case: str, log: logging.Logger) -> None:
    """Independent checks of the controller on the beam models; fills ``d.checks``."""
    modes = int(params["modes"])
    c = d.checks
    c["absc_red"] = spectral_abscissa(closed_loop_data(modal_model(modal, modes), d.K))
    c["absc_full"] = spectral_abscissa(closed_loop_data(modal_model(modal), d.K))
    c["absc_cl"] = spectral_abscissa(d.CL)
    if kind == "nominal":
        c["norm"], c["w_peak"] = hinf_norm_data(*d.CL)
        c["scaled"] = float("nan")
    else:
        # nominal performance (Delta = 0): the f, n -> y, z_V part of CL, and the
        # scaled small-gain norm diag(sqrt(beta), alpha^-1/2) CL diag(beta^-1/2, alpha^-1/2)
        nd = unc.n_delta
        A, B, C, D = d.CL
        c["norm"], c["w_peak"] = hinf_norm_data(A, B[:, nd:], C[nd:], D[nd:, nd:])
        c["scaled"] = scaled = scaled_small_gain_norm(d.CL, unc.structure.sizes, d.beta_block, d.gamma)
        log.info("%s: nominal performance %.6g, scaled small-gain norm %.6g (<= 1 + tol required)",
                 case, c["norm"], scaled)
        if not scaled <= 1.0 + float(params["tolerance"]):
            raise SynthesisError(f"{case}: scaled small-gain norm {scaled:.6g} exceeds 1 + tolerance")
    log.info("%s: gamma %.6g (recomputed %.6g at %.4g rad/s), level %.6g, beta %s; spectral abscissa "
             "design loop %.4g, reduced model %.4g, full model %.4g", case, d.gamma, c["norm"], c["w_peak"],
             float(d.info.get("level", np.nan)), d.beta, c["absc_cl"], c["absc_red"], c["absc_full"])
    if not c["absc_red"] < 0:
        raise SynthesisError(f"{case}: the controller does not stabilise the reduced model "
                             f"(spectral abscissa {c['absc_red']:.4g})")
    if kind == "robust":
        if not c["absc_full"] < 0:
            raise SynthesisError(f"{case}: the robust controller does not stabilise the full-order "
                                 f"model (spectral abscissa {c['absc_full']:.4g})")
        unc_p = params["uncertainty"]
        worst = full_model_vertex_abscissa(modal, modes, unc_p["frequency"], unc_p["damping"], d.K)
        c["vertex"] = worst
        log.info("%s: worst spectral abscissa of the full model over the %d vertices of the kept "
                 "modes' parameter box: %.4g", case, 2 ** (2 * modes), worst)
        if not worst < 0:
            raise SynthesisError(f"{case}: the robust controller loses stability of the full model at a "
                                 f"vertex of the parameter box (spectral abscissa {worst:.4g})")


def _dataset(kind: str, d: _Design, n: float, unc: _Uncertain | None, params: Mapping) -> xr.Dataset:
    """The controller artifact: the controller, its figures of merit and the checks."""
    c = d.checks

    def v(data, units, long_name):
        return artifacts.variable((), data, units, long_name)

    perf_units = "m/N"
    data = {
        "gamma": v(d.gamma, perf_units, "achieved H-infinity norm [f, n] -> [y, z_V] (verified; robust: "
                   "the robust-performance bound alpha over all admissible uncertainties)"),
        "gamma_recomputed": v(c["norm"], "m/N",
                              "H-infinity norm w -> z recomputed in this stage (robust: with Delta = 0)"),
        "scaled_norm": v(c["scaled"], "1", "robust: H-infinity norm of the beta/alpha-scaled closed loop "
                         "(<= 1 certifies robust performance alpha); nan for nominal"),
        "omega_peak": v(c["w_peak"], "rad/s", "frequency of the closed-loop norm"),
        "level": v(float(d.info.get("level", np.nan)), perf_units, "H-infinity level synthesised"),
        "lmi_optimum": v(float(d.info.get("lmi_optimum", np.nan)), perf_units, "LMI optimum"),
        "beta": v(d.beta, "1", "S-procedure multiplier (robust design; nan for nominal)"),
        "stable": v(np.int8(c["absc_cl"] < 0), "1", "closed loop of the design plant stable (1/0)"),
        "stable_reduced": v(np.int8(c["absc_red"] < 0), "1", "controller stabilises the reduced model (1/0)"),
        "stable_full": v(np.int8(c["absc_full"] < 0), "1", "controller stabilises the full-order model (1/0)"),
        "spectral_abscissa": v(c["absc_cl"], "1/s", "spectral abscissa of the design closed loop"),
        "spectral_abscissa_reduced": v(c["absc_red"], "1/s", "spectral abscissa with the reduced model"),
        "spectral_abscissa_full": v(c["absc_full"], "1/s", "spectral abscissa with the full-order model"),
        "effort_weight": v(float(params["effort_weight"]), "m/V", "weight of the actuator voltage in z"),
        "noise_weight": v(float(params["noise_weight"]), "V", "sensor-noise weight"),
        "n": v(n, "1", "volume-fraction index"),
    }
    if "vertex" in c:
        data["full_vertex_spectral_abscissa"] = v(c["vertex"], "1/s", "full vertex spectral abscissa")
    ds = xr.Dataset(data)
    if kind == "robust":
        ds["beta_block"] = (("block",), np.broadcast_to(d.beta_block, (len(unc.structure.sizes),)).copy(),
                            {"units": "1", "long_name": "S-procedure multiplier of each uncertainty block"})
        ds = ds.assign_coords(block=("block", np.array(unc.structure.names, dtype=str),
                                     {"units": "1", "long_name": "uncertainty block"}))
    # the controller reads the measurement and drives the control (the plant's last output and input)
    ds = xr.merge([ds, matrices_to_dataset(*d.K, "K", inputs=["v_meas"], outputs=["V"])], combine_attrs="override")
    ds.attrs["synthesis_info"] = json.dumps(_scalars(d.info), sort_keys=True)
    ds.attrs["kind"] = kind
    ds.attrs["synthesis_method"] = str(d.info.get("method", "lmi"))
    return ds


def synthesize(kind: str, modal: ModalResult, uncertain: UncertainModel | xr.Dataset | None, params: Mapping[str, Any],
               *, log: logging.Logger | None = None) -> xr.Dataset:
    """Design, verify and describe the H-infinity controller of one case.

    Parameters
    ----------
    kind : {'nominal', 'robust'}
        The design: nominal (reduced model) or robust (uncertain reduced model).
    modal : ModalResult
        Modal data of the case (the full-order model).
    uncertain : UncertainModel, xarray.Dataset or None
        The uncertain reduced model with its truncation weights: the
        ``reduction`` stage's artifact (its model ``M``, read as matrices) or
        the model itself; required for ``robust``, unused for ``nominal``.
    params : mapping
        ``modes`` (reduced modes), ``effort_weight``, ``noise_weight``,
        ``backoff``, ``tolerance`` (section ``control``); for ``robust`` also
        ``robust`` (``multiplier``, ``beta_points``, ``samples``) and
        ``uncertainty`` (``frequency``, ``damping``: the relative ranges of
        the parameter box).
    log : logging.Logger, optional
        Where the checks are reported (default: the ``piezofgm.stage`` logger).

    Returns
    -------
    xarray.Dataset
        The controller as ``K_A, K_B, K_C, K_D``
        (:func:`~piezofgm.models.statespace.matrices_to_dataset`), the
        achieved level ``gamma`` and its recomputation, the spectral
        abscissas on the design, reduced and full models, and (robust) the
        multipliers ``beta_block`` and the worst vertex abscissa; every
        variable has units and a long name.

    Raises
    ------
    ValueError
        If ``kind`` is unknown, ``robust`` has no uncertain model, or a
        channel of the reduced model is identically zero
        (:func:`zero_channels`; the message names the stage and the case).
    SynthesisError
        If the synthesis fails or the controller fails a check; the message
        names the stage, the kind and ``n``, and ``outcome`` says what was
        found (:data:`piezofgm.synthesis.checks.OUTCOMES`: ``infeasible`` with
        its ``certificate`` only when no controller exists).

    Examples
    --------
    >>> import piezofgm
    >>> from piezofgm.studies.synthesis import synthesize
    >>> modal = piezofgm.modal_analysis({"beam": {"elements": 10}}, 2.0)
    >>> params = {"modes": 2, "effort_weight": 1e-5, "noise_weight": 1e-3,
    ...           "backoff": 1.005, "tolerance": 0.02}
    >>> ds = synthesize("nominal", modal, None, params)
    >>> bool(ds["stable_reduced"]), bool(ds["gamma"] >= ds["gamma_recomputed"] * (1 - 1e-3))
    (True, True)
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if kind == "robust" and uncertain is None:
        raise ValueError("kind 'robust' needs the uncertain reduced model (argument uncertain)")
    log = _LOG if log is None else log
    case = f"stage synthesis, kind {kind}, n = {modal.n:g}"
    unc = _uncertain(uncertain) if kind == "robust" else None
    zero = zero_channels(modal, int(params["modes"]))
    if zero:
        raise ValueError(f"{case}: the reduced model's {' and '.join(zero)} "
                         f"{'are' if len(zero) > 1 else 'is'} identically zero: "
                         "no H-infinity level of this plant means anything; check loads.*_position, "
                         "beam.boundary and piezo (piezofgm check-config)")
    try:
        d = _design(kind, modal_model(modal, int(params["modes"])), unc, params)
    except SynthesisError as exc:
        raise SynthesisError(f"{case}: {exc}", outcome=exc.outcome, certificate=exc.certificate,
                             solve_counts=exc.solve_counts) from exc
    if not (np.isfinite(d.gamma) and d.gamma > 0):
        raise SynthesisError(f"{case}: the synthesis reported gamma = {d.gamma!r}, not a positive finite "
                             "level", outcome="not_verified", solve_counts=d.info.get("solve_counts", {}))
    try:
        _accept(kind, d, modal, unc, params, case, log)
    except SynthesisError as exc:  # a controller that fails a check on the beam models
        raise SynthesisError(str(exc), outcome="not_verified",
                             solve_counts=d.info.get("solve_counts", {})) from exc
    ds = _dataset(kind, d, float(modal.n), unc, params).assign(
        {Synthesis.FEASIBLE: Synthesis.FEASIBLE.variable((), np.int8(1)),
         Synthesis.REASON: Synthesis.REASON.variable((), "")})
    ds.attrs[Synthesis.KIND_ATTR] = kind
    return ds
