"""Monte Carlo robustness analysis of the beam under feedback control.

Two levels of uncertainty are sampled:

* **modal level** -- the modal parameters of the *reduced* modes are drawn in
  the box the robust controller was designed for,
  ``omega_i = omega_i0 (1 + r_omega d_1i)``,
  ``zeta_i = zeta_i0 (1 + r_zeta d_2i)`` with ``d`` uniform in ``[-1, 1]``;
  the truncated modes are kept as the finite-element model gives them;
* **material level** -- the constituent properties (E and rho of the two
  surfaces, the power-law index, the piezo-layer properties) are drawn with
  relative spreads, and the finite-element model is solved again per sample
  (:func:`material_models`).

Every sample's full-order modal model is closed with a fixed controller (an
output feedback ``V = K v_s``, its matrices or a :class:`control.StateSpace`, or a state
feedback ``V = -K x_r`` on the first modal states) in one batched
:func:`piezofgm.models.interconnect.lower_lft_data`, and evaluated in one
batched pass (:func:`evaluate_closed_loops`): stability from the eigenvalues
of the stacked closed-loop matrices and, for the loops whose responses are
shown, the min/max envelopes over the stable samples of the impulse response
(exact on the time grid, :mod:`piezofgm.models.simulation`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from piezofgm.beam.modal import ModalData
from piezofgm.models import simulation
from piezofgm.models.interconnect import lower_lft_data
from piezofgm.models.statespace import feedback_plant_data, modal_matrices, model_matrices
from piezofgm.models.uncertainty import UncertaintyStructure

__all__ = [
    "MATERIAL_PARAMETERS",
    "sample_modal_deltas",
    "block_deltas",
    "perturb_modes",
    "sample_material_factors",
    "material_overrides",
    "closed_loop_batch",
    "state_feedback_closed_loop_batch",
    "impulse_envelope",
    "evaluate_closed_loops",
    "EvaluationResult",
    "clopper_pearson",
    "close_loops",
    "modal_level",
    "material_models",
]

#: Material parameters of the material-level Monte Carlo and their config paths.
MATERIAL_PARAMETERS: dict[str, tuple[str, ...]] = {
    "E_top": ("beam", "top", "E"),
    "E_bottom": ("beam", "bottom", "E"),
    "rho_top": ("beam", "top", "rho"),
    "rho_bottom": ("beam", "bottom", "rho"),
    "n": (),
    "piezo_E": ("piezo", "E"),
    "piezo_rho": ("piezo", "rho"),
    "piezo_e31": ("piezo", "e31"),
}

def sample_modal_deltas(
    rng: np.random.Generator, samples: int, modes: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Normalised modal uncertainties, uniform in ``[-1, 1]``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    samples : int
        Number of samples ``S`` (> 0).
    modes : int
        Number of uncertain (reduced) modes ``r`` (> 0).

    Returns
    -------
    d_omega, d_zeta : ndarray, shape (S, r)
        Normalised perturbations of the frequencies and damping ratios.
    """
    if int(samples) < 1 or int(modes) < 1:
        raise ValueError(f"samples and modes must be >= 1, got {samples}, {modes}")
    d = rng.uniform(-1.0, 1.0, size=(2, int(samples), int(modes)))
    return d[0], d[1]


def block_deltas(structure: UncertaintyStructure, d_omega: ArrayLike, d_zeta: ArrayLike) -> NDArray[np.float64]:
    """The modal samples as per-block values of an uncertainty structure.

    The sample ``(d_omega, d_zeta)`` of :func:`perturb_modes` is the point of
    the LFT's box (:func:`piezofgm.models.lft.modal_lft`) whose block
    ``omega_k`` has the value ``d_omega[:, k - 1]`` and block ``zeta_k`` the
    value ``d_zeta[:, k - 1]``; complex (truncation) blocks are zero.

    Parameters
    ----------
    structure : UncertaintyStructure
        Structure of the uncertain model (block names ``omega_k``, ``zeta_k``).
    d_omega, d_zeta : array_like, shape (S, r)
        Normalised perturbations of modes ``1..r``.

    Returns
    -------
    ndarray, shape (S, len(structure))
        One value per block, for :func:`piezofgm.models.lft.close_lft` or
        :meth:`UncertaintyStructure.channel_values`.

    Raises
    ------
    ValueError
        If a real block is not a modal-parameter block of a sampled mode.
    """
    d = {"omega": np.atleast_2d(np.asarray(d_omega, dtype=float)),
         "zeta": np.atleast_2d(np.asarray(d_zeta, dtype=float))}
    if d["omega"].shape != d["zeta"].shape:
        raise ValueError(f"d_omega and d_zeta shapes differ: {d['omega'].shape}, {d['zeta'].shape}")
    S, r = d["omega"].shape
    out = np.zeros((S, len(structure)))
    for j, blk in enumerate(structure):
        if blk.kind != "real":
            continue
        param, _, k = blk.name.partition("_")
        if param not in d or not k.isdigit() or not 1 <= int(k) <= r:
            raise ValueError(f"block {blk.name!r} is not the omega_k or zeta_k block of a sampled "
                             f"mode (k in 1..{r})")
        out[:, j] = d[param][:, int(k) - 1]
    return out


def perturb_modes(
    base: ModalData,
    d_omega: ArrayLike,
    d_zeta: ArrayLike,
    rel_frequency: float,
    rel_damping: float,
) -> ModalData:
    """Perturb the first ``r`` modes: ``omega (1 + r_w d_w)``, ``zeta (1 + r_z d_z)``.

    Parameters
    ----------
    base : ModalData
        Nominal full-order modal data of one case, shape ``(m,)``.
    d_omega, d_zeta : array_like, shape (S, r)
        Normalised perturbations (``r <= m``); the remaining modes are unchanged.
    rel_frequency, rel_damping : float
        Relative ranges of the frequencies and damping ratios (>= 0, < 1).

    Returns
    -------
    ModalData
        Batch of ``S`` perturbed models.
    """
    d_omega = np.atleast_2d(np.asarray(d_omega, dtype=float))
    d_zeta = np.atleast_2d(np.asarray(d_zeta, dtype=float))
    if d_omega.shape != d_zeta.shape:
        raise ValueError(f"d_omega and d_zeta shapes differ: {d_omega.shape}, {d_zeta.shape}")
    S, r = d_omega.shape
    if r > base.n_modes:
        raise ValueError(f"{r} uncertain modes but the model has {base.n_modes}")
    if not (0 <= rel_frequency < 1 and 0 <= rel_damping < 1):
        raise ValueError(f"relative ranges must be in [0, 1), got {rel_frequency}, {rel_damping}")
    out = base.tile(S).coefficients()
    omega = np.array(out["omega"], dtype=float)
    zeta = np.array(out["zeta"], dtype=float)
    omega[:, :r] *= 1.0 + rel_frequency * d_omega
    zeta[:, :r] *= 1.0 + rel_damping * d_zeta
    return ModalData(**{**out, "omega": omega, "zeta": zeta})


def sample_material_factors(
    rng: np.random.Generator,
    samples: int,
    spreads: Mapping[str, float],
    distribution: str = "normal",
) -> dict[str, NDArray[np.float64]]:
    """Multiplicative factors of the material parameters.

    Parameters
    ----------
    rng : numpy.random.Generator
        Seeded generator.
    samples : int
        Number of samples (> 0).
    spreads : mapping
        Relative spread per parameter of :data:`MATERIAL_PARAMETERS`
        (1 sigma for ``normal``, half-width for ``uniform``), ``>= 0`` and
        below 1/3 (normal) or 1 (uniform) so that no property can change sign.
    distribution : {'normal', 'uniform'}
        Distribution of the relative deviations. Normal deviations are
        truncated at 3 sigma.

    Returns
    -------
    dict
        ``name -> factors`` of shape ``(samples,)``, in the order of
        :data:`MATERIAL_PARAMETERS` (the draw order, for reproducibility).
    """
    if int(samples) < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    unknown = set(spreads) - set(MATERIAL_PARAMETERS)
    if unknown:
        raise ValueError(f"montecarlo.material has unknown parameters {sorted(unknown)}; "
                         f"known: {list(MATERIAL_PARAMETERS)}")
    if distribution not in ("normal", "uniform"):
        raise ValueError(f"montecarlo.material.distribution must be 'normal' or 'uniform', got {distribution!r}")
    out = {}
    for name in MATERIAL_PARAMETERS:
        s = float(spreads.get(name, 0.0))
        limit = 1.0 / 3.0 if distribution == "normal" else 1.0
        if not 0.0 <= s < limit:
            raise ValueError(f"montecarlo.material.{name}: spread must be in [0, {limit:.3g}) "
                             f"for a {distribution} distribution, got {s}")
        if distribution == "normal":
            import scipy.stats  # here: the stages that only close loops do not load it
            u = scipy.stats.truncnorm.rvs(-3.0, 3.0, size=int(samples), random_state=rng)
        else:
            u = rng.uniform(-1.0, 1.0, size=int(samples))
        out[name] = 1.0 + s * u
    return out


def material_overrides(config: Mapping, n: float, factors: Mapping[str, float]) -> tuple[dict, float]:
    """Configuration and index ``n`` of one material sample.

    Parameters
    ----------
    config : mapping
        Nominal configuration (with the keys of :data:`MATERIAL_PARAMETERS`).
    n : float
        Nominal power-law index.
    factors : mapping
        One factor per parameter (missing: 1).

    Returns
    -------
    config : dict
        A copy of ``config`` with the properties scaled (the sections holding
        them are copied, the others shared: do not modify them).
    n : float
        The scaled index.
    """
    cfg = dict(config)
    n_out = float(n)
    for name, path in MATERIAL_PARAMETERS.items():
        f = float(factors.get(name, 1.0))
        if not path:
            n_out = float(n) * f
            continue
        node = cfg
        for key in path[:-1]:  # copies of the sections on the path; the others are shared with config
            node[key] = dict(node[key])
            node = node[key]
        node[path[-1]] = float(node[path[-1]]) * f
    return cfg, n_out


def _plant_batch(modal: ModalData) -> tuple[NDArray, ...]:
    """Batched beam models ``(S, ...)`` of the modal data (a single case is a batch of one)."""
    if not isinstance(modal, ModalData):
        raise TypeError(f"modal must be a ModalData, got {type(modal).__name__}")
    mats = modal_matrices(*modal.coefficients().values())
    return tuple(X[None] if modal.batch_size is None else X for X in mats)


def closed_loop_batch(
    modal: ModalData, K
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Closed loops of a batch of modal models with one output-feedback controller.

    ``V = K v_s`` (positive feedback, as :func:`piezofgm.models.statespace.closed_loop`);
    the disturbance is the tip force ``f``. The loops are closed in one batched
    :func:`piezofgm.models.interconnect.lower_lft_data`.

    Parameters
    ----------
    modal : ModalData
        One model or a batch of ``S`` models.
    K : (A, B, C, D) or control.StateSpace
        SISO continuous-time controller (its matrices, or the model).

    Returns
    -------
    A : ndarray, shape (S, N + nk, N + nk)
    B : ndarray, shape (S, N + nk)
        Column of the tip force.
    C : ndarray, shape (S, 2, N + nk)
        Rows: tip deflection ``y`` (m) and actuator voltage ``V`` (V).
    """
    K = model_matrices(K, "K")
    if K[3].shape != (1, 1):
        raise ValueError(f"K must be SISO, got {K[3].shape[0]}x{K[3].shape[1]}")
    P = feedback_plant_data(*_plant_batch(modal))
    Acl, Bcl, Ccl, _ = lower_lft_data(*P, *K, 1, 1)
    return Acl, Bcl[..., 0], Ccl


def state_feedback_closed_loop_batch(
    modal: ModalData, gain: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Closed loops with the state feedback ``V = -K x_r`` on the first modal states.

    The plant measures ``[K, 0] x`` and the static controller ``V = -1``
    times it is closed by :func:`piezofgm.models.interconnect.lower_lft_data`.

    Parameters
    ----------
    modal : ModalData
        One model or a batch (``m`` modes).
    gain : array_like, shape (2 r,)
        Gain on ``[eta_1, eta_1_dot, ..., eta_r, eta_r_dot]``, ``r <= m``.

    Returns
    -------
    A, B, C
        As :func:`closed_loop_batch` (no controller states).
    """
    mats = _plant_batch(modal)
    N = mats[0].shape[-1]
    k = np.asarray(gain, dtype=float).reshape(-1)
    if k.size > N or k.size % 2:
        raise ValueError(f"gain must have an even length <= {N}, got {k.size}")
    kf = np.zeros((1, N))
    kf[0, : k.size] = k
    # the measurement is the one state combination k x (not the N states): a 1 x 1 loop V = -(k x)
    A, B, C, D = feedback_plant_data(*mats)
    C = np.concatenate([C[..., :-1, :], np.broadcast_to(kf, C.shape[:-2] + (1, N))], axis=-2)
    D = np.concatenate([D[..., :-1, :], np.zeros(D.shape[:-2] + (1, D.shape[-1]))], axis=-2)
    Acl, Bcl, Ccl, _ = lower_lft_data(A, B, C, D, np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                                      -np.ones((1, 1)), 1, 1)
    return Acl, Bcl[..., 0], Ccl


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Clopper-Pearson) confidence interval of a binomial proportion.

    Parameters
    ----------
    k : int
        Successes (0 <= k <= n).
    n : int
        Trials (> 0).
    confidence : float, optional
        Two-sided confidence level (default 0.95).

    Returns
    -------
    (low, high) : tuple of float
        Bounds of the interval; ``low = 0`` if ``k = 0``, ``high = 1`` if ``k = n``.
    """
    k, n = int(k), int(n)
    if n < 1 or not 0 <= k <= n or not 0 < confidence < 1:
        raise ValueError(f"need 0 <= k <= n, n >= 1 and 0 < confidence < 1, got k={k}, n={n}, "
                         f"confidence={confidence}")
    import scipy.stats  # here: the stages that only close loops do not load it
    a = 1.0 - confidence
    low = 0.0 if k == 0 else float(scipy.stats.beta.ppf(a / 2, k, n - k + 1))
    high = 1.0 if k == n else float(scipy.stats.beta.ppf(1 - a / 2, k + 1, n - k))
    return low, high


@dataclass
class EvaluationResult:
    """Stability and impulse-response envelopes of a batch of closed loops.

    Attributes
    ----------
    stable : ndarray of bool, shape (S,)
        Spectral abscissa ``< -stability_tol``.
    abscissa : ndarray, shape (S,)
        Spectral abscissa of each closed loop (1/s), from the eigenvalues of ``A``.
    envelope : ndarray, shape (p, 2, nt), or None
        Min (``[:, 0]``) and max (``[:, 1]``) over the stable samples, at each
        time, of the impulse response of each output; NaN if no sample is
        stable; None if no response was simulated.
    """

    stable: NDArray[np.bool_]
    abscissa: NDArray[np.float64]
    envelope: NDArray[np.float64] | None = None

    @property
    def stable_fraction(self) -> float:
        """Fraction of stable samples."""
        return float(np.mean(self.stable))


def impulse_envelope(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    t: ArrayLike,
    *,
    impulse: float = 1.0,
    chunk: int = 50,
) -> NDArray[np.float64]:
    """Min and max over samples, at each time, of the impulse responses of a stack of models.

    The responses are exact on the grid (:func:`piezofgm.models.simulation.impulse_samples_batch`,
    ``x_k = expm(A dt)^k B impulse``), computed ``chunk`` samples at a time;
    only the running min and max are kept. The one-step propagator is
    :func:`scipy.linalg.expm` (scaling and squaring, batched in compiled
    code): on the paper case's closed loops it is five times cheaper than the
    eigendecomposition of :func:`piezofgm.models.simulation.propagator_batch`
    and does not depend on the eigenvector conditioning (up to 2e5 there).
    Decoupled blocks that are the same in every sample (the open loop's
    truncated modes at the modal level) are simulated once.

    Parameters
    ----------
    A, B, C : array_like, shapes (S, n, n), (S, n), (S, p, n)
        Stable models (the caller selects them), impulsive input column ``B``.
    t : array_like, shape (nt,)
        Uniform time grid from 0.
    impulse : float, optional
        Impulse (input units times seconds).
    chunk : int, optional
        Samples per batch (memory: ``chunk * p * nt`` doubles).

    Returns
    -------
    ndarray, shape (p, 2, nt)
        ``[:, 0]`` the min and ``[:, 1]`` the max over the samples; NaN if ``S = 0``.

    Examples
    --------
    Two undamped unit oscillators with input gains 1 and 2: ``y = b sin t``.

    >>> import numpy as np
    >>> A = np.tile([[0.0, 1.0], [-1.0, 0.0]], (2, 1, 1))
    >>> B = np.array([[0.0, 1.0], [0.0, 2.0]]); C = np.tile([[1.0, 0.0]], (2, 1, 1))
    >>> t = np.linspace(0.0, np.pi, 3)
    >>> np.round(impulse_envelope(A - 1e-12 * np.eye(2), B, C, t)[0], 6) + 0.0
    array([[0., 1., 0.],
           [0., 2., 0.]])
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    t = np.asarray(t, dtype=float)
    dt = simulation.time_step(t)
    S = A.shape[0]
    env = np.full((C.shape[1], 2, t.size), np.nan)
    states, y_common = np.arange(A.shape[-1]), 0.0
    common = _common_states(A, B, C) if S > 1 else states[:0]
    if common.size:  # decoupled blocks the same in every sample (the open loop's truncated modes): once
        y_common = _impulse_chunk(A[:1], B[:1], C[:1], common, t, dt, impulse)[0]
        states = np.setdiff1d(states, common)
    for lo in range(0, S, max(1, int(chunk))):
        sl = slice(lo, min(S, lo + max(1, int(chunk))))
        Y = _impulse_chunk(A[sl], B[sl], C[sl], states, t, dt, impulse) + y_common
        lo_y, hi_y = Y.min(axis=0), Y.max(axis=0)
        env[:, 0] = lo_y if lo == 0 else np.minimum(env[:, 0], lo_y)
        env[:, 1] = hi_y if lo == 0 else np.maximum(env[:, 1], hi_y)
    return env


def _impulse_chunk(A: NDArray, B: NDArray, C: NDArray, states: NDArray[np.intp], t: NDArray, dt: float,
                   impulse: float) -> NDArray:
    """Impulse responses ``(S, p, nt)`` of a stack restricted to ``states`` (``expm`` as the propagator)."""
    A, B, C = A[:, states[:, None], states], B[:, states], C[:, :, states]
    if states.size == 0:
        return np.zeros((A.shape[0], C.shape[1], t.size))
    return simulation.impulse_samples_batch(A, B, C, t, magnitude=impulse, propagator=scipy.linalg.expm(A * dt))


def _common_states(A: NDArray, B: NDArray, C: NDArray) -> NDArray[np.intp]:
    """States of the decoupled blocks that are the same in every sample (none unless the stack is block diagonal).

    Blocks of :func:`piezofgm.models.simulation.diagonal_blocks`; one entry coupling two of them voids all.
    """
    blocks = simulation.diagonal_blocks(A)
    owner = np.zeros(A.shape[-1], dtype=np.intp)
    for k, b in enumerate(blocks):
        owner[b] = k
    if np.any(np.any(A != 0.0, axis=0) & (owner[:, None] != owner[None, :])):
        return np.zeros(0, dtype=np.intp)
    same = [b for b in blocks if np.all(A[:, b[:, None], b] == A[:1, b[:, None], b]) and np.all(B[:, b] == B[:1, b])
            and np.all(C[:, :, b] == C[:1, :, b])]
    return np.sort(np.concatenate(same)) if same else np.zeros(0, dtype=np.intp)


def evaluate_closed_loops(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    t: ArrayLike | None = None,
    *,
    impulse: float = 1.0,
    stability_tol: float = 0.0,
    chunk: int = 50,
    progress: Callable[[int, int], None] | None = None,
) -> EvaluationResult:
    """Stability of a batch of closed loops and, if ``t`` is given, the envelopes of their impulse responses.

    Stability comes from the eigenvalues of the stacked ``A``
    (:func:`piezofgm.models.simulation.spectral_abscissa_batch`: batched
    :func:`numpy.linalg.eigvals` of its irreducible diagonal blocks, the whole
    matrix for an output-feedback loop); the envelopes
    (:func:`impulse_envelope`) from the stable samples only.

    Parameters
    ----------
    A, B, C : array_like
        Closed loops as returned by :func:`closed_loop_batch`, shapes
        ``(S, n, n)``, ``(S, n)`` and ``(S, p, n)`` (the outputs whose
        envelopes are wanted, e.g. ``C[:, :1]`` for the tip deflection).
    t : array_like, shape (nt,), optional
        Uniform time grid from 0; if omitted, stability only.
    impulse : float, optional
        Impulse of the tip force (N s).
    stability_tol : float, optional
        A closed loop is stable if its spectral abscissa is ``< -stability_tol``.
    chunk : int, optional
        Samples per batch of the envelopes (:func:`impulse_envelope`).
    progress : callable, optional
        Called as ``progress(total, total)`` when done.

    Returns
    -------
    EvaluationResult

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[[-1.0]], [[0.5]]]); B = np.ones((2, 1)); C = np.ones((2, 1, 1))
    >>> res = evaluate_closed_loops(A, B, C, np.linspace(0.0, 1.0, 3))
    >>> res.stable.tolist(), np.round(res.envelope[0, 1], 4).tolist()
    ([True, False], [1.0, 0.6065, 0.3679])
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    C = np.asarray(C, dtype=float)
    S = A.shape[0] if A.ndim == 3 else -1
    if A.ndim != 3 or B.shape != A.shape[:2] or C.ndim != 3 or C.shape[0] != S or C.shape[2] != A.shape[1]:
        raise ValueError(f"A, B, C must have shapes (S, n, n), (S, n), (S, p, n), got {A.shape}, {B.shape}, "
                         f"{C.shape}")
    absc = simulation.spectral_abscissa_batch(A)
    stable = absc < -stability_tol
    env = None
    if t is not None:
        idx = np.flatnonzero(stable)
        env = impulse_envelope(A[idx], B[idx], C[idx], t, impulse=impulse, chunk=chunk)
    if progress is not None:
        progress(S, S)
    return EvaluationResult(stable=stable, abscissa=absc, envelope=env)


def close_loops(modal: ModalData, controller) -> tuple[NDArray, NDArray, NDArray]:
    """Closed loops of a batch with an output-feedback controller, a state-feedback gain, or none.

    Parameters
    ----------
    modal : ModalData
        Batch of models.
    controller : tuple, control.StateSpace, array_like or None
        Matrices ``(A, B, C, D)`` or a :class:`control.StateSpace`: output feedback ``V = K v_s``;
        a 1-D gain (array or list): state feedback ``V = -k x_r``; ``None``: open loop (``V = 0``).

    Returns
    -------
    A, B, C
        As :func:`closed_loop_batch`.
    """
    if controller is None:
        return state_feedback_closed_loop_batch(modal, np.zeros(2))
    if isinstance(controller, tuple) or hasattr(controller, "A"):
        return closed_loop_batch(modal, controller)
    return state_feedback_closed_loop_batch(modal, controller)


def modal_level(
    base: ModalData,
    controllers: Mapping[str, object],
    *,
    modes: int,
    rel_frequency: float,
    rel_damping: float,
    samples: int,
    rng: np.random.Generator,
    envelopes: Sequence[str] = (),
    t: ArrayLike | None = None,
    **evaluate_kw,
) -> tuple[NDArray[np.float64], NDArray[np.float64], dict[str, EvaluationResult]]:
    """Modal-level Monte Carlo: the reduced modes perturbed in the design box.

    Parameters
    ----------
    base : ModalData
        Nominal full-order model ``(m,)``.
    controllers : mapping
        ``name -> controller`` (see :func:`close_loops`); the same samples
        are used for every controller.
    modes : int
        Number of uncertain (reduced) modes.
    rel_frequency, rel_damping : float
        Relative ranges of the box.
    samples : int
        Number of samples.
    rng : numpy.random.Generator
        Seeded generator.
    envelopes : sequence of str, optional
        Controllers whose tip-deflection envelopes are simulated on ``t``
        (the others: stability only).
    t : array_like, optional
        Time grid of the envelopes (required if ``envelopes`` is not empty).
    **evaluate_kw
        Passed to :func:`evaluate_closed_loops` (``impulse``, ``progress``, ...).

    Returns
    -------
    d_omega, d_zeta : ndarray, shape (samples, modes)
        The normalised perturbations drawn.
    results : dict
        ``name -> EvaluationResult``.
    """
    d_omega, d_zeta = sample_modal_deltas(rng, samples, modes)
    pert = perturb_modes(base, d_omega, d_zeta, rel_frequency, rel_damping)
    results = {}
    for name, K in controllers.items():
        A, B, C = close_loops(pert, K)
        results[name] = evaluate_closed_loops(A, B, C[:, :1], t if name in envelopes else None, **evaluate_kw)
    return d_omega, d_zeta, results


def material_models(
    config: Mapping,
    n: float,
    factors: Mapping[str, NDArray],
    *,
    n_modes: int,
    damping: str = "coefficients",
    nominal=None,
    progress: Callable[[int, int], None] | None = None,
) -> ModalData:
    """Full-order modal models of material samples (one finite-element solve each).

    Parameters
    ----------
    config : mapping
        Nominal configuration (sections ``beam``, ``piezo``, ``damping``, ``loads``).
    n : float
        Nominal power-law index.
    factors : mapping
        Output of :func:`sample_material_factors`.
    n_modes : int
        Modes kept (those of the nominal full-order model). The split of the
        FE modes into flexural and axial ones can change with the material,
        so a sample may have fewer flexural modes: the batch then keeps the
        smallest number over the samples (the highest modes are dropped).
    damping : {'coefficients', 'ratios'}
        ``coefficients``: the nominal Rayleigh coefficients ``a, b`` are kept,
        so ``C = a K + b M`` follows the sampled stiffness and mass;
        ``ratios``: ``a, b`` are re-derived per sample from the target ratios
        of ``damping``. Under ``damping.method: uniform`` both keep
        ``damping.ratio`` on every mode of every sample (there is no ``a, b``).
    nominal : ModalResult, optional
        Nominal modal result (for its Rayleigh coefficients); computed if omitted.
    progress : callable, optional
        ``progress(done, total)``.

    Returns
    -------
    ModalData
        Batch of the sampled models.
    """
    import copy

    from piezofgm.beam.modal import modal_analysis

    if damping not in ("coefficients", "ratios"):
        raise ValueError(f"montecarlo.material_damping must be 'coefficients' or 'ratios', got {damping!r}")
    from piezofgm.config import DAMPING_RAYLEIGH, resolve_config

    # validated once; the samples only change material values, which the beam case checks
    cfg0 = copy.deepcopy(resolve_config(dict(config)))
    # the samples' mode shapes are dropped (ModalData keeps the modal coefficients only): sampled at the
    # two ends, they cost a third of a solve instead of two thirds; they enter only the sign chosen for a
    # mode whose output coefficient vanishes, which flips all its coefficients and no transfer function
    cfg0["modal"] = {**cfg0["modal"], "shape_points": 2}
    if damping == "coefficients" and DAMPING_RAYLEIGH[cfg0["damping"]["method"]]:
        nom = nominal if nominal is not None else modal_analysis(cfg0, n)
        cfg0["damping"] = {**dict(cfg0.get("damping", {})), "method": "coefficients",
                           "a": float(nom.rayleigh_a), "b": float(nom.rayleigh_b)}
    S = int(np.size(next(iter(factors.values()))))
    items = []
    for s in range(S):
        cfg_s, n_s = material_overrides(cfg0, n, {k: float(v[s]) for k, v in factors.items()})
        res = modal_analysis(cfg_s, n_s, validate=False)
        items.append(res.truncate(min(n_modes, res.n_modes)).data())
        if progress is not None and ((s + 1) % max(1, S // 10) == 0 or s + 1 == S):
            progress(s + 1, S)
    return ModalData.stack(items)
