"""Verification of synthesised controllers: the one path every synthesis route
returns through, and checks on models the design never saw.

:func:`verify_controller` builds the result of every synthesis route (the
nominal LMI, the Riccati refinement of singular problems, the robust LMI): it
closes the loop on the design plant, requires a stable closed loop and a
measured level (an H-infinity norm computed by
:func:`piezofgm.models.hinfnorm.hinf_norm`, independent of the LMI) within the
tolerance of the certified one, and returns a :class:`VerifiedController`. The
measure is :class:`NormMeasure` for a nominal design and
:class:`RobustMeasure` (achieved robust-performance level by the scaled small
gain condition, and robust stability on uncertainty samples) for a robust one.

The other checks go further, on models the design never saw: the full-order
modal model with the kept modes' parameters at every vertex of the
uncertainty box (:func:`full_model_vertex_abscissa`), and the robust-performance
certificate recomputed from the closed loop (:func:`scaled_small_gain_norm`).

Models are :class:`control.StateSpace` objects or their matrices
``(A, B, C, D)``: a design plant given as matrices (the array forms
:func:`~piezofgm.synthesis.nominal.hinfsyn_lmi_data` and
:func:`~piezofgm.synthesis.robust.robust_hinfsyn_lmi_data`, what the
synthesis stage calls) gives a controller and a closed loop as matrices, and
python-control is not imported.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, Sequence

import numpy as np
from numpy.typing import ArrayLike

from piezofgm.models.hinfnorm import hinf_norm
from piezofgm.models.interconnect import ILL_POSED_COND, IllPosedLoopError, lower_lft, lower_lft_data, upper_lft_data
from piezofgm.models.lft import perturbed_model
from piezofgm.models.statespace import closed_loop_data, model_matrices, spectral_abscissa
from piezofgm.models.uncertainty import UncertaintyStructure
from piezofgm.synthesis.checks import SynthesisError

__all__ = [
    "NormMeasure",
    "RobustMeasure",
    "VerifiedController",
    "achieved_alpha",
    "controller_state_space",
    "design_closed_loop",
    "full_model_vertex_abscissa",
    "scaled_small_gain_norm",
    "uncertainty_samples",
    "verify_controller",
]


@dataclass(frozen=True)
class VerifiedController:
    """A controller that passed the a-posteriori verification on its design plant.

    Attributes
    ----------
    K : control.StateSpace or tuple
        Controller, ``u = K y`` (positive feedback, as :func:`control.hinfsyn`);
        its matrices ``(A, B, C, D)`` if the plant was given as matrices.
    closed_loop : control.StateSpace or tuple
        Closed loop ``F_l(P, K)`` from the exogenous inputs to the exogenous
        outputs (matrices if the plant was).
    level : float
        The certified bound the controller was synthesised for (units of ``P``).
    achieved : float
        The level measured on ``closed_loop`` independently of the synthesis:
        the H-infinity norm (nominal), or the smallest robust-performance level
        ``alpha`` certified by the scaled small-gain condition (robust), both by
        :func:`~piezofgm.models.hinfnorm.hinf_norm`. At most ``(1 + tol) * level``.
    spectral_abscissa : float
        Largest real part of the closed-loop eigenvalues (``< -margin``).
    info : dict
        The verification record (``stable``, ``spectral_abscissa``,
        ``stability_margin``, ``tol``, ``achieved_norm`` or ``achieved_alpha``,
        ``ratio``, ``passed`` and the measure's extra entries).
    """

    K: control.StateSpace
    closed_loop: control.StateSpace
    level: float
    achieved: float
    spectral_abscissa: float
    info: Mapping[str, Any] = field(default_factory=dict)

    def result(self, info: dict[str, Any]) -> tuple[control.StateSpace, control.StateSpace, float, dict]:
        """The ``(K, CL, gamma, info)`` tuple of the synthesis functions, with
        ``info["verified"] = self``."""
        info["verified"] = self
        return self.K, self.closed_loop, float(self.achieved), info


class Measure(Protocol):
    """What a route measures on the closed loop (see :func:`verify_controller`)."""

    label: str  # in messages: "norm", "alpha"
    key: str  # key of the measured value in the verification record

    def measure(self, CL: control.StateSpace, level: float) -> tuple[float, dict[str, Any]]: ...

    def unstable(self) -> dict[str, Any]: ...

    def certify(self, CL: control.StateSpace, ver: dict[str, Any]) -> None: ...


@dataclass(frozen=True)
class NormMeasure:
    """Nominal measure: the closed-loop H-infinity norm (and its peak frequency)."""

    rtol: float = 1e-6
    label: str = "norm"
    key: str = "achieved_norm"

    def measure(self, CL: control.StateSpace, level: float) -> tuple[float, dict[str, Any]]:
        nrm, wpk = hinf_norm(CL, rtol=self.rtol)
        return nrm, {"omega_peak": wpk}

    def unstable(self) -> dict[str, Any]:
        return {"omega_peak": math.nan}

    def certify(self, CL: control.StateSpace, ver: dict[str, Any]) -> None:
        return None


@dataclass(frozen=True)
class RobustMeasure:
    """Robust measure: the achieved robust-performance level ``alpha`` for the
    multipliers ``beta_channels`` (:func:`achieved_alpha`), then robust stability
    with the uncertainty samples closed on the first ``n_unc`` channels.

    A controller that passes the level but is unstable for a sample contradicts
    the LMI certificate: :meth:`certify` raises :class:`SynthesisError`.
    """

    n_unc: int
    beta_channels: np.ndarray
    vertices: Sequence[np.ndarray] = ()
    samples: Sequence[np.ndarray] = ()
    label: str = "alpha"
    key: str = "achieved_alpha"

    def measure(self, CL: control.StateSpace, level: float) -> tuple[float, dict[str, Any]]:
        a_ach, nom = achieved_alpha(CL, self.n_unc, self.beta_channels, level)
        return a_ach, {"nominal_performance": nom}

    def unstable(self) -> dict[str, Any]:
        return {}

    def certify(self, CL: control.StateSpace, ver: dict[str, Any]) -> None:
        if not self.n_unc:
            ver.update(vertices_checked=0, samples_checked=0,
                       worst_spectral_abscissa=ver["spectral_abscissa"], robustly_stable=True)
            return
        w_v, ill_v = _worst_abscissa(CL, self.n_unc, self.vertices)
        w_r, ill_r = _worst_abscissa(CL, self.n_unc, self.samples)
        worst = max(w_v, w_r)
        ver.update(vertices_checked=len(self.vertices), samples_checked=len(self.samples),
                   worst_spectral_abscissa=worst, ill_posed_samples=ill_v + ill_r,
                   robustly_stable=bool(worst < 0))
        if not worst < 0:
            raise SynthesisError(
                "robust_hinfsyn_lmi: the verified controller is not robustly stable on the checked "
                f"uncertainty samples (worst spectral abscissa {worst:.3e}); the LMI certificate "
                "is contradicted, which indicates a numerical failure"
            )


def controller_state_space(Ak, Bk, Ck, Dk, P: control.StateSpace, nmeas: int, ncon: int) -> control.StateSpace:
    """The controller as a ``control.StateSpace`` named ``'K'``, its inputs labelled
    as the measurements of ``P`` and its outputs as the controls."""
    import control

    kw = {}
    try:
        kw["inputs"] = list(P.output_labels[-nmeas:])
        kw["outputs"] = list(P.input_labels[-ncon:])
    except Exception:  # pragma: no cover - labels are optional
        kw = {}
    try:
        return control.ss(Ak, Bk, Ck, Dk, name="K", **kw)
    except Exception:  # pragma: no cover - older python-control without labels
        return control.ss(Ak, Bk, Ck, Dk)


def design_closed_loop(P: control.StateSpace, K: control.StateSpace, nmeas: int, ncon: int) -> control.StateSpace:
    """``F_l(P, K)`` by :func:`piezofgm.models.interconnect.lower_lft` (by
    :func:`~piezofgm.models.interconnect.lower_lft_data` if ``P`` and ``K`` are
    matrix tuples ``(A, B, C, D)``: the result is then one too); an ill-posed
    loop raises :class:`SynthesisError` (same message)."""
    try:
        if isinstance(P, tuple) and isinstance(K, tuple):
            return lower_lft_data(*P, *K, nmeas, ncon)
        return lower_lft(P, K, nmeas, ncon)
    except IllPosedLoopError as exc:
        raise SynthesisError(str(exc)) from exc


def _measure_loop(CL, level: float, tol: float, margin: float, measure: Measure) -> dict[str, Any]:
    """The verification record of a closed loop."""
    sa = spectral_abscissa(CL)
    ver: dict[str, Any] = {"spectral_abscissa": sa, "stability_margin": margin, "stable": bool(sa < -margin),
                           "tol": tol}
    if ver["stable"]:
        value, extra = measure.measure(CL, level)
        ver.update({measure.key: value, **extra, "ratio": value / level})
        ver["passed"] = bool(value <= (1.0 + tol) * level)
    else:
        ver.update({measure.key: math.inf, **measure.unstable(), "ratio": math.inf, "passed": False})
    return ver


def verify_controller(P: control.StateSpace, K_data: Sequence[np.ndarray], nmeas: int, ncon: int,
                      level: float, *, tol: float, margin: float, measure: Measure | None = None,
                      rec: dict[str, Any] | None = None) -> VerifiedController | None:
    """Verify a controller on its design plant: the one path of every synthesis route.

    Parameters
    ----------
    P : control.StateSpace or tuple
        Design plant (controls its last ``ncon`` inputs, measurements its last
        ``nmeas`` outputs), or its matrices ``(A, B, C, D)``: the controller
        and the closed loop of the result are then matrices too.
    K_data : sequence of ndarray
        Controller matrices ``(Ak, Bk, Ck, Dk)`` in the units of ``P``.
    nmeas, ncon : int
        Number of measurements and controls.
    level : float
        The certified level the controller was synthesised for.
    tol : float
        The measured level must be at most ``(1 + tol) * level``.
    margin : float
        The closed-loop spectral abscissa must be below ``-margin``.
    measure : NormMeasure or RobustMeasure, optional
        What is measured (default :class:`NormMeasure`).
    rec : dict, optional
        Record of the attempt: receives ``verification`` (the record) and
        ``time_verify``, or ``failure`` (why the controller was refused).

    Returns
    -------
    VerifiedController or None
        ``None`` if the controller fails (non-finite, ill-posed or unstable loop,
        measured level above the tolerance); ``rec["failure"]`` says why.

    Raises
    ------
    SynthesisError
        If ``measure.certify`` refuses a controller that passed the level (a
        robust controller unstable for an uncertainty sample).
    """
    measure = NormMeasure() if measure is None else measure
    rec = {} if rec is None else rec
    if not all(np.all(np.isfinite(M)) for M in K_data):
        rec["failure"] = f"non-finite controller at level {level:.6g}"
        return None
    if isinstance(P, tuple):
        K = tuple(np.asarray(M, dtype=float) for M in K_data)
    else:
        K = controller_state_space(*K_data, P, nmeas, ncon)
    t0 = time.perf_counter()
    try:
        CL = design_closed_loop(P, K, nmeas, ncon)
        ver = _measure_loop(CL, level, tol, margin, measure)
    except (ValueError, SynthesisError, np.linalg.LinAlgError) as exc:
        rec["failure"] = f"verification failed at level {level:.6g}: {exc}"
        return None
    rec["verification"] = ver
    try:
        if ver["passed"]:
            measure.certify(CL, ver)
    finally:
        rec["time_verify"] = time.perf_counter() - t0
    if ver["passed"]:
        rec.pop("failure", None)
        return VerifiedController(K, CL, float(level), float(ver[measure.key]), ver["spectral_abscissa"], ver)
    if not ver["stable"]:
        rec["failure"] = (
            f"closed loop not stable at level {level:.6g} (spectral abscissa "
            f"{ver['spectral_abscissa']:.3e}, required < {-margin:.3e})"
        )
    else:
        rec["failure"] = (f"achieved {measure.label} {ver[measure.key]:.6g} exceeds (1 + {tol}) x level "
                          f"{level:.6g}")
    return None


# --------------------------------------------------------------------------------------
# robust performance: scaled small gain
# --------------------------------------------------------------------------------------


def _scaled_loop(CL, n_unc: int, beta_ch: np.ndarray, alpha: float) -> tuple[np.ndarray, ...]:
    """The matrices of ``diag(sqrt(beta) I, alpha^-1/2 I) CL diag(beta^-1/2 I, alpha^-1/2 I)``."""
    A, B, C, D = model_matrices(CL, "CL")
    win = np.concatenate([1.0 / np.sqrt(beta_ch), np.full(B.shape[1] - n_unc, 1.0 / math.sqrt(alpha))])
    wout = np.concatenate([np.sqrt(beta_ch), np.full(C.shape[0] - n_unc, 1.0 / math.sqrt(alpha))])
    return A, B * win[None, :], C * wout[:, None], D * win[None, :] * wout[:, None]


def _scaled_norm(CL, n_unc: int, beta_ch, alpha: float, rtol: float = 1e-7) -> float:
    return hinf_norm(_scaled_loop(CL, n_unc, np.asarray(beta_ch, float), alpha), rtol=rtol)[0]


def scaled_small_gain_norm(CL: control.StateSpace, block_sizes: Sequence[int],
                           beta: ArrayLike, alpha: float) -> float:
    """H-infinity norm of the multiplier-scaled robust closed loop.

    With the uncertainty channels first (``sum(block_sizes)`` of them, one
    multiplier ``beta_k`` per block) and the performance channels after, the
    norm of ``diag(sqrt(beta) I, alpha^-1/2 I) CL diag(beta^-1/2 I, alpha^-1/2 I)``
    at most 1 certifies, by the small-gain theorem, that the norm from the
    performance inputs to the performance outputs stays below ``alpha`` for
    every admissible uncertainty (paper Eqs. 39-42).

    Parameters
    ----------
    CL : control.StateSpace or tuple
        Closed loop, uncertainty channels first (or its matrices ``(A, B, C, D)``).
    block_sizes : sequence of int
        Channels of each uncertainty block, in order.
    beta : array_like
        One multiplier per block (a scalar applies to all).
    alpha : float
        Robust-performance level to certify, ``> 0``.

    Returns
    -------
    float
        The scaled norm (computed by :func:`piezofgm.hinfnorm.hinf_norm`).
    """
    sizes = [int(s) for s in block_sizes]
    nd = sum(sizes)
    if not alpha > 0:
        raise ValueError(f"alpha must be > 0, got {alpha}")
    _, B, C, _ = model_matrices(CL, "CL")
    if nd > min(B.shape[1], C.shape[0]):
        raise ValueError(f"block_sizes add up to {nd}, more than the closed loop's channels")
    b = np.broadcast_to(np.atleast_1d(np.asarray(beta, dtype=float)), (len(sizes),))
    if np.any(b <= 0):
        raise ValueError(f"beta must be > 0, got {b}")
    bch = np.repeat(b, sizes) if sizes else np.empty(0)
    return _scaled_norm(CL, nd, bch, float(alpha), rtol=1e-6)


def achieved_alpha(CL: control.StateSpace, n_unc: int, beta_ch: ArrayLike, alpha_hint: float,
                   rtol: float = 1e-5) -> tuple[float, float]:
    """Smallest alpha certified by the scaled small-gain condition for fixed multipliers.

    Parameters
    ----------
    CL : control.StateSpace or tuple
        Closed loop, the ``n_unc`` uncertainty channels first (or its matrices).
    n_unc : int
        Number of uncertainty channels.
    beta_ch : array_like
        Multiplier of each uncertainty channel.
    alpha_hint : float
        Starting point of the bracketing (the level synthesised).
    rtol : float, optional
        Relative accuracy of the crossing.

    Returns
    -------
    alpha : float
        A level with scaled norm ``<= 1`` (certified side of the crossing; ``inf``
        if none was found).
    nominal : float
        ``||f -> y||_inf`` with ``Delta = 0``.
    """
    A, B, C, D = model_matrices(CL, "CL")
    perf = (A, B[:, n_unc:], C[n_unc:], D[n_unc:, n_unc:])
    nominal_perf = hinf_norm(perf, rtol=1e-7)[0]
    lo = max(nominal_perf, 1e-300)
    hi = max(alpha_hint, lo)
    k = 0
    while _scaled_norm(CL, n_unc, beta_ch, hi) > 1.0:
        lo = hi
        hi *= 2.0
        k += 1
        if k > 20:
            return math.inf, nominal_perf
    if _scaled_norm(CL, n_unc, beta_ch, lo) <= 1.0:
        return lo, nominal_perf
    # the scaled norm decreases with alpha: Brent's method on log(alpha) for the
    # crossing of 1, then the certified side of it (scaled norm <= 1)
    from scipy.optimize import brentq

    near = hi / 1.1
    if near > lo and _scaled_norm(CL, n_unc, beta_ch, near) > 1.0:
        lo = near
    root = brentq(lambda la: _scaled_norm(CL, n_unc, beta_ch, math.exp(la)) - 1.0,
                  math.log(lo), math.log(hi), xtol=0.25 * rtol)
    a = math.exp(root) * (1.0 + 0.5 * rtol)
    for _ in range(8):
        if a >= hi:
            break
        if _scaled_norm(CL, n_unc, beta_ch, a) <= 1.0:
            return a, nominal_perf
        a *= 1.0 + rtol
    return hi, nominal_perf  # certified by the bracketing above


# --------------------------------------------------------------------------------------
# robust stability on uncertainty samples
# --------------------------------------------------------------------------------------


def _vertex_signs(structure: UncertaintyStructure, n_vertices_max: int, rng) -> tuple[list, np.ndarray]:
    """Vertex coordinates ``(block, entry or None)`` and the sign patterns to check."""
    params = []
    for b, blk in enumerate(structure):
        if blk.kind == "real" and not blk.repeated:
            params += [(b, j) for j in range(blk.size)]
        else:
            params.append((b, None))
    k = len(params)
    if k and 2**k <= n_vertices_max:
        signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * k, indexing="ij")).reshape(k, -1).T
    elif k:
        signs = rng.choice([-1.0, 1.0], size=(n_vertices_max, k))
    else:
        signs = np.zeros((0, 0))
    return params, signs


def _block_diagonal(structure: UncertaintyStructure, values) -> np.ndarray:
    offs = structure.offsets
    Dm = np.zeros((offs[-1], offs[-1]), dtype=complex)
    for b in range(len(structure)):
        Dm[offs[b]:offs[b + 1], offs[b]:offs[b + 1]] = values[b]
    return Dm


def _random_block(blk, rng) -> np.ndarray:
    if blk.kind == "real":
        if blk.repeated:
            return rng.uniform(-1, 1) * np.eye(blk.size)
        return np.diag(rng.uniform(-1, 1, blk.size))
    if blk.size == 1:
        return np.exp(1j * rng.uniform(0, 2 * np.pi)) * np.eye(1)
    G = rng.normal(size=(blk.size, blk.size)) + 1j * rng.normal(size=(blk.size, blk.size))
    return G / np.linalg.norm(G, 2)


def uncertainty_samples(structure: UncertaintyStructure, n_vertices_max: int, n_samples: int,
                        rng: np.random.Generator) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Vertex and random samples of a block-diagonal uncertainty.

    Parameters
    ----------
    structure : UncertaintyStructure
        The blocks of ``Delta``.
    n_vertices_max : int
        All ``2^k`` vertices if ``2^k <= n_vertices_max``, otherwise that many
        random ones (``k``: independent real parameters, one per repeated or
        complex block, whose vertices are ``+-I``).
    n_samples : int
        Random interior samples (real parameters uniform in [-1, 1], complex
        scalars on the unit circle, full complex blocks of unit norm).
    rng : numpy.random.Generator
        Source of the random vertices and samples (vertices drawn first).

    Returns
    -------
    vertices, samples : list of ndarray
        Complex ``(n_channels, n_channels)`` matrices.
    """
    params, signs = _vertex_signs(structure, n_vertices_max, rng)
    vertices = []
    for sv in signs:
        vals: list = [None] * len(structure)
        for (b, j), s in zip(params, sv):
            blk = structure[b]
            if j is None:
                vals[b] = s * np.eye(blk.size)
            else:
                if vals[b] is None:
                    vals[b] = np.zeros((blk.size, blk.size))
                vals[b][j, j] = s
        vertices.append(_block_diagonal(structure, vals))
    samples = [_block_diagonal(structure, [_random_block(blk, rng) for blk in structure])
               for _ in range(n_samples)]
    return vertices, samples


def _worst_abscissa(CL, n_unc: int, deltas: Sequence[np.ndarray]) -> tuple[float, int]:
    """Worst spectral abscissa of the closed loop with each ``Delta`` closed on the first
    channels (all at once, by :func:`~piezofgm.models.interconnect.upper_lft_data`),
    and the number of ill-posed samples (counted as unstable)."""
    if len(deltas) == 0:
        return -math.inf, 0
    A, B, C, D = model_matrices(CL, "CL")
    Dm = np.stack([np.asarray(d, dtype=complex) for d in deltas])
    ill = np.linalg.cond(np.eye(n_unc)[None] - Dm @ D[None, :n_unc, :n_unc]) > ILL_POSED_COND
    Dm[ill] = 0.0  # placeholder, reported as unstable below
    Ad = upper_lft_data(A, B, C, D, Dm, n_unc)[0]
    sa = np.max(np.linalg.eigvals(Ad).real, axis=1)
    sa[ill] = math.inf
    return float(np.max(sa)), int(np.count_nonzero(ill))


# --------------------------------------------------------------------------------------
# checks on the full-order model
# --------------------------------------------------------------------------------------


def full_model_vertex_abscissa(modal, modes: int, r_omega: float, r_zeta: float,
                               K) -> float:
    """Worst spectral abscissa of the full-order model under ``K`` over the box vertices.

    The first ``modes`` modes of ``modal`` have their frequency and damping
    ratio at the ``2^(2 modes)`` vertices of the box
    ``omega_i (1 +- r_omega)``, ``zeta_i (1 +- r_zeta)``; the truncated modes
    stay as the finite elements give them.

    Parameters
    ----------
    modal : piezofgm.modal.ModalResult
        Modal data of the full-order model.
    modes : int
        Number of kept (uncertain) modes, ``>= 1``.
    r_omega, r_zeta : float
        Relative ranges of the kept modes' frequencies and damping ratios.
    K : control.StateSpace or tuple
        Controller ``v_s -> V`` (positive-feedback convention), or its
        matrices ``(A, B, C, D)``.

    Returns
    -------
    float
        The largest spectral abscissa (1/s) over the vertices; negative means
        stable at every vertex.
    """
    if not 1 <= int(modes) <= modal.n_modes:
        raise ValueError(f"modes must be in 1..{modal.n_modes}, got {modes}")
    om = np.asarray(modal.omega, float)
    ze = np.asarray(modal.zeta, float)
    K = model_matrices(K, "K")
    worst = -np.inf
    for signs in itertools.product((-1.0, 1.0), repeat=2 * int(modes)):
        dw = np.zeros(om.size)
        dz = np.zeros(om.size)
        dw[:modes] = signs[:modes]
        dz[:modes] = signs[modes:]
        G = perturbed_model(om, ze, modal.b_actuator, modal.b_force, modal.c_output,
                            modal.c_sensor, r_omega, r_zeta, dw, dz)
        worst = max(worst, spectral_abscissa(closed_loop_data(G, K)))
    return worst
