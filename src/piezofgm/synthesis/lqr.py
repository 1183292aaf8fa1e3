"""LQR and LQG controllers on the reduced modal model (paper Eqs. 47-49).

The paper's comparison controller is the state feedback ``V = -K x_r`` on the
reduced modal state ``x_r = [eta_1, eta_1_dot, ..., eta_r, eta_r_dot]``,
with ``K = R^-1 B^T P`` and ``P`` the stabilising solution of the Riccati
equation ``A^T P + P A - P B R^-1 B^T P + Q = 0`` of the cost
``J = int (x^T Q x + R V^2) dt``.

That controller needs the modal state, which no sensor measures. The fair
comparison with an output-feedback H-infinity controller is the LQG
controller: the same gain on the state estimate of a Kalman observer driven
by the sensor voltage,

.. math:: \\dot{\\hat x} = A\\hat x + B V + L (v_s - C\\hat x), \\qquad
          V = -K \\hat x ,

with ``L = S C^T / v`` from the filter Riccati equation for a tip force of
intensity ``w`` and a sensor noise of intensity ``v``. As an output-feedback
controller it is a :class:`control.StateSpace` with the sign convention of
:func:`piezofgm.statespace.closed_loop` (``V = K_lqg v_s``); the ``*_matrices``
functions give its matrices ``(A, B, C, D)`` without python-control (what
the pipeline's stages pass).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Q_KINDS",
    "state_weight",
    "lqr_gain",
    "kalman_gain",
    "lqg_controller",
    "lqg_matrices",
    "select_weight",
    "modal_lqr",
    "modal_lqg",
    "modal_lqg_matrices",
    "controllers_from_dataset",
    "controller_matrices_from_dataset",
]

#: Signal names of the LQG controller: it reads the sensor voltage and drives the actuator.
LQG_INPUTS, LQG_OUTPUTS = ("v_s",), ("V",)

Q_KINDS = ("modal_energy", "identity")


def state_weight(omega: ArrayLike, kind: str = "modal_energy", scale: float = 1.0) -> NDArray[np.float64]:
    """State weight ``Q`` of the modal LQR.

    Parameters
    ----------
    omega : array_like, shape (r,)
        Natural frequencies of the reduced modes (rad/s).
    kind : {'modal_energy', 'identity'}
        ``modal_energy``: ``diag(omega_i^2, 1)`` per mode, i.e. ``x^T Q x`` is
        twice the mechanical energy of the mass-normalised modes;
        ``identity``: the identity.
    scale : float, optional
        Positive factor.

    Returns
    -------
    ndarray, shape (2 r, 2 r)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or np.any(w <= 0):
        raise ValueError("omega must be a 1-D array of positive frequencies")
    if kind not in Q_KINDS:
        raise ValueError(f"lqr.Q must be one of {Q_KINDS}, got {kind!r}")
    if not scale > 0:
        raise ValueError(f"lqr.q_scale must be > 0, got {scale}")
    if kind == "identity":
        d = np.ones(2 * w.size)
    else:
        d = np.ravel(np.column_stack([w**2, np.ones_like(w)]))
    return float(scale) * np.diag(d)


def _check_square(A: NDArray, name: str) -> int:
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"{name} must be square, got shape {A.shape}")
    return A.shape[0]


def lqr_gain(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """Continuous-time LQR gain ``K = R^-1 B^T P`` (Eq. 49).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    Q : array_like, shape (n, n)
        Symmetric positive semidefinite.
    R : float or array_like, shape (m, m)
        Symmetric positive definite.

    Returns
    -------
    K : ndarray, shape (m, n)
        Gain of ``u = -K x``.
    P : ndarray, shape (n, n)
        Stabilising solution of the Riccati equation.
    poles : ndarray, shape (n,)
        Eigenvalues of ``A - B K``.

    Raises
    ------
    ValueError
        For inconsistent shapes, an indefinite weight or a closed loop that
        is not stable.
    """
    A = np.asarray(A, dtype=float)
    n = _check_square(A, "A")
    B = np.asarray(B, dtype=float).reshape(n, -1)
    m = B.shape[1]
    Q = np.asarray(Q, dtype=float)
    R = np.atleast_2d(np.asarray(R, dtype=float))
    if Q.shape != (n, n) or R.shape != (m, m):
        raise ValueError(f"Q must be {(n, n)} and R {(m, m)}, got {Q.shape}, {R.shape}")
    if not np.allclose(Q, Q.T) or np.linalg.eigvalsh(Q).min() < -1e-12 * max(1.0, np.abs(Q).max()):
        raise ValueError("Q must be symmetric positive semidefinite")
    if not np.allclose(R, R.T) or np.linalg.eigvalsh(R).min() <= 0:
        raise ValueError("R must be symmetric positive definite")
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    P = 0.5 * (P + P.T)
    K = np.linalg.solve(R, B.T @ P)
    poles = np.linalg.eigvals(A - B @ K)
    if not np.all(poles.real < 0):
        raise ValueError("LQR closed loop is not stable (is (A, B) stabilisable?)")
    return K, P, poles


def kalman_gain(
    A: ArrayLike, G: ArrayLike, C: ArrayLike, process_noise: float, sensor_noise: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.complex128]]:
    """Stationary Kalman observer gain ``L = S C^T / v``.

    Parameters
    ----------
    A : array_like, shape (n, n)
    G : array_like, shape (n,) or (n, 1)
        Input column of the process noise (the tip force).
    C : array_like, shape (n,) or (1, n)
        Measurement row (the sensor voltage).
    process_noise : float
        Intensity ``w`` of the process noise (N^2 s), > 0.
    sensor_noise : float
        Intensity ``v`` of the sensor noise (V^2 s), > 0.

    Returns
    -------
    L : ndarray, shape (n, 1)
    S : ndarray, shape (n, n)
        Error covariance (filter Riccati solution).
    poles : ndarray, shape (n,)
        Eigenvalues of ``A - L C`` (all in the open left half plane).
    """
    A = np.asarray(A, dtype=float)
    n = _check_square(A, "A")
    G = np.asarray(G, dtype=float).reshape(n, 1)
    C = np.asarray(C, dtype=float).reshape(1, n)
    if not (process_noise > 0 and sensor_noise > 0):
        raise ValueError(
            f"lqr.observer.process_noise and sensor_noise must be > 0, got {process_noise}, {sensor_noise}"
        )
    W = float(process_noise) * (G @ G.T)
    S = scipy.linalg.solve_continuous_are(A.T, C.T, W, np.array([[float(sensor_noise)]]))
    S = 0.5 * (S + S.T)
    L = S @ C.T / float(sensor_noise)
    poles = np.linalg.eigvals(A - L @ C)
    if not np.all(poles.real < 0):
        raise ValueError("Kalman observer is not stable (is (A, C) detectable?)")
    return L, S, poles


def lqg_controller(A: ArrayLike, B: ArrayLike, C: ArrayLike, K: ArrayLike, L: ArrayLike) -> control.StateSpace:
    """Observer-based controller ``V = -K x_hat`` from the sensor voltage.

    The :class:`control.StateSpace` of :func:`lqg_matrices`.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Reduced model.
    B : array_like, shape (n,) or (n, 1)
        Actuator column.
    C : array_like, shape (n,) or (1, n)
        Sensor row.
    K : array_like, shape (1, n)
        State-feedback gain.
    L : array_like, shape (n, 1)
        Observer gain.

    Returns
    -------
    control.StateSpace
        SISO controller, input ``'v_s'``, output ``'V'``, in the positive
        feedback convention ``V = K_lqg v_s`` of
        :func:`piezofgm.statespace.closed_loop`.
    """
    import control

    return control.ss(*lqg_matrices(A, B, C, K, L), inputs=list(LQG_INPUTS), outputs=list(LQG_OUTPUTS),
                      name="lqg")


def lqg_matrices(A: ArrayLike, B: ArrayLike, C: ArrayLike, K: ArrayLike,
                 L: ArrayLike) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices ``(A_K, B_K, C_K, D_K)`` of :func:`lqg_controller`: ``(A - B K - L C, L, -K, 0)``.

    Parameters
    ----------
    A, B, C, K, L : array_like
        As in :func:`lqg_controller`.

    Returns
    -------
    A_K, B_K, C_K, D_K : ndarray
        The controller ``V = K_lqg v_s`` (positive feedback).

    Examples
    --------
    >>> Ak, Bk, Ck, Dk = lqg_matrices([[0.0]], [1.0], [1.0], [[2.0]], [[3.0]])
    >>> Ak.tolist(), Bk.tolist(), Ck.tolist(), Dk.tolist()
    ([[-5.0]], [[3.0]], [[-2.0]], [[0.0]])
    """
    A = np.asarray(A, dtype=float)
    n = _check_square(A, "A")
    B = np.asarray(B, dtype=float).reshape(n, 1)
    C = np.asarray(C, dtype=float).reshape(1, n)
    K = np.asarray(K, dtype=float).reshape(1, n)
    L = np.asarray(L, dtype=float).reshape(n, 1)
    Ak = A - B @ K - L @ C
    return Ak, L, -K, np.zeros((1, 1))


def select_weight(
    metric: Callable[[float], float],
    target: float,
    *,
    bounds: tuple[float, float] = (1e-16, 1e4),
    points: int = 41,
    iterations: int = 40,
) -> tuple[float, float]:
    """Input weight ``R`` at which a response metric reaches a target.

    The metric is scanned on a log grid of ``R`` over ``bounds``; at the first
    sign change of ``metric(R) - target`` the crossing is refined by bisection
    in ``log R``.

    Parameters
    ----------
    metric : callable
        ``R -> value`` (e.g. the settling time or the peak voltage of the
        closed loop with the LQR of weight ``R``).
    target : float
        Value to reach.
    bounds : (float, float), optional
        Search interval of ``R`` (> 0).
    points : int, optional
        Points of the initial log scan.
    iterations : int, optional
        Bisection steps.

    Returns
    -------
    R : float
        The weight found.
    value : float
        ``metric(R)``.

    Raises
    ------
    ValueError
        If the target is not bracketed on the interval.
    """
    lo, hi = float(bounds[0]), float(bounds[1])
    if not 0 < lo < hi:
        raise ValueError(f"bounds must satisfy 0 < low < high, got {bounds}")
    grid = np.logspace(np.log10(lo), np.log10(hi), int(points))
    vals = np.array([metric(float(r)) for r in grid])
    diff = vals - float(target)
    finite = np.isfinite(diff)
    sign = np.sign(np.where(finite, diff, np.nan))
    cross = np.flatnonzero(finite[:-1] & finite[1:] & (sign[:-1] * sign[1:] <= 0))
    if cross.size == 0:
        raise ValueError(
            f"target {target:g} not reached for R in [{lo:g}, {hi:g}] "
            f"(metric from {np.nanmin(vals):g} to {np.nanmax(vals):g})"
        )
    k = int(cross[0])
    a, b = np.log10(grid[k]), np.log10(grid[k + 1])
    fa = diff[k]
    for _ in range(int(iterations)):
        mid = 0.5 * (a + b)
        fm = metric(10.0**mid) - target
        if not np.isfinite(fm):
            b = mid
            continue
        if np.sign(fm) == np.sign(fa) and fm != 0:
            a, fa = mid, fm
        else:
            b = mid
    R = 10.0 ** (0.5 * (a + b))
    return float(R), float(metric(R))


def modal_lqr(
    omega: ArrayLike,
    zeta: ArrayLike,
    b_actuator: ArrayLike,
    R: float,
    *,
    Q: str = "modal_energy",
    q_scale: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.complex128]]:
    """LQR gain on the reduced modal state (paper Eqs. 47-49).

    Parameters
    ----------
    omega, zeta, b_actuator : array_like, shape (r,)
        Reduced modes: frequencies (rad/s), damping ratios, modal input per volt.
    R : float
        Input weight (1/V^2), > 0.
    Q : {'modal_energy', 'identity'}
        State weight (:func:`state_weight`).
    q_scale : float
        Factor of ``Q``.

    Returns
    -------
    K : ndarray, shape (2 r,)
        Gain of ``V = -K x_r``, ``x_r = [eta_1, eta_1_dot, ...]``.
    poles : ndarray
        Closed-loop poles on the reduced model.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    z = np.atleast_1d(np.asarray(zeta, dtype=float))
    b = np.atleast_1d(np.asarray(b_actuator, dtype=float))
    r = w.size
    A = np.zeros((2 * r, 2 * r))
    B = np.zeros((2 * r, 1))
    for i in range(r):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -w[i] ** 2
        A[2 * i + 1, 2 * i + 1] = -2.0 * z[i] * w[i]
        B[2 * i + 1, 0] = b[i]
    if not R > 0:
        raise ValueError(f"lqr.R must be > 0, got {R}")
    K, _, poles = lqr_gain(A, B, state_weight(w, Q, q_scale), float(R))
    return K[0], poles


def modal_lqg(
    omega: ArrayLike,
    zeta: ArrayLike,
    b_actuator: ArrayLike,
    b_force: ArrayLike,
    c_sensor: ArrayLike,
    K: ArrayLike,
    *,
    process_noise: float,
    sensor_noise: float,
) -> tuple[control.StateSpace, NDArray[np.complex128]]:
    """LQG controller (Kalman observer of the reduced modes from the sensor voltage).

    The :class:`control.StateSpace` of :func:`modal_lqg_matrices`.

    Parameters
    ----------
    omega, zeta, b_actuator, b_force, c_sensor : array_like, shape (r,)
        Reduced modal data.
    K : array_like, shape (2 r,)
        State-feedback gain (:func:`modal_lqr`).
    process_noise, sensor_noise : float
        Intensities of the tip force (N^2 s) and of the sensor noise (V^2 s).

    Returns
    -------
    controller : control.StateSpace
        ``V = K_lqg v_s`` (positive-feedback convention).
    observer_poles : ndarray
        Eigenvalues of ``A - L C`` (stable).
    """
    import control

    mats, poles = modal_lqg_matrices(omega, zeta, b_actuator, b_force, c_sensor, K, process_noise=process_noise,
                                     sensor_noise=sensor_noise)
    return control.ss(*mats, inputs=list(LQG_INPUTS), outputs=list(LQG_OUTPUTS), name="lqg"), poles


def modal_lqg_matrices(
    omega: ArrayLike,
    zeta: ArrayLike,
    b_actuator: ArrayLike,
    b_force: ArrayLike,
    c_sensor: ArrayLike,
    K: ArrayLike,
    *,
    process_noise: float,
    sensor_noise: float,
) -> tuple[tuple[NDArray, NDArray, NDArray, NDArray], NDArray[np.complex128]]:
    """The matrices of :func:`modal_lqg`'s controller, without python-control.

    Parameters
    ----------
    omega, zeta, b_actuator, b_force, c_sensor, K, process_noise, sensor_noise
        As in :func:`modal_lqg`.

    Returns
    -------
    controller : (A_K, B_K, C_K, D_K)
        ``V = K_lqg v_s`` (positive-feedback convention, :func:`lqg_matrices`).
    observer_poles : ndarray
        Eigenvalues of ``A - L C`` (stable).

    Examples
    --------
    >>> K, _ = modal_lqr([2.0], [0.05], [1.0], 1.0)
    >>> (Ak, Bk, Ck, Dk), poles = modal_lqg_matrices([2.0], [0.05], [1.0], [1.0], [1.0], K,
    ...                                              process_noise=1.0, sensor_noise=1.0)
    >>> Ak.shape, bool(poles.real.max() < 0)
    ((2, 2), True)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    z = np.atleast_1d(np.asarray(zeta, dtype=float))
    r = w.size
    A = np.zeros((2 * r, 2 * r))
    Bv = np.zeros(2 * r)
    Bf = np.zeros(2 * r)
    Cs = np.zeros(2 * r)
    for i in range(r):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -w[i] ** 2
        A[2 * i + 1, 2 * i + 1] = -2.0 * z[i] * w[i]
        Bv[2 * i + 1] = np.atleast_1d(b_actuator)[i]
        Bf[2 * i + 1] = np.atleast_1d(b_force)[i]
        Cs[2 * i] = np.atleast_1d(c_sensor)[i]
    L, _, poles = kalman_gain(A, Bf, Cs, process_noise, sensor_noise)
    return lqg_matrices(A, Bv, Cs, np.asarray(K, dtype=float)[None, :], L), poles


def controllers_from_dataset(ds) -> dict[str, NDArray[np.float64] | control.StateSpace]:
    """The LQR and LQG controllers stored in an LQR comparison dataset.

    Parameters
    ----------
    ds : xarray.Dataset
        Dataset with coordinates ``weight`` (labels) and ``controller``
        (``lqr_<label>``, ``lqg_<label>``), the gains ``gain`` (``weight``,
        ``reduced_state``) and one state space ``Klqg_<label>`` per weight
        (:func:`piezofgm.statespace.statespace_to_dataset`).

    Returns
    -------
    dict
        ``lqr_<label>``: gain of ``V = -K x_r`` (ndarray, shape (2 r,));
        ``lqg_<label>``: :class:`control.StateSpace` in the positive-feedback
        convention; in the order of the ``controller`` coordinate.

    Raises
    ------
    KeyError
        If a controller of the coordinate is missing from the dataset.

    See Also
    --------
    controller_matrices_from_dataset : the same with the LQG controllers as matrices.
    """
    from piezofgm.models.statespace import statespace_from_dataset

    return {c: statespace_from_dataset(ds, f"K{c}") if c.startswith("lqg_") else K
            for c, K in controller_matrices_from_dataset(ds).items()}


def controller_matrices_from_dataset(ds) -> dict[str, NDArray[np.float64] | tuple[NDArray, ...]]:
    """The LQR and LQG controllers of an LQR comparison dataset, as arrays (without python-control).

    Parameters
    ----------
    ds : xarray.Dataset
        As in :func:`controllers_from_dataset`.

    Returns
    -------
    dict
        ``lqr_<label>``: gain of ``V = -K x_r`` (ndarray, shape (2 r,));
        ``lqg_<label>``: the matrices ``(A, B, C, D)`` of ``V = K_lqg v_s``;
        in the order of the ``controller`` coordinate.

    Raises
    ------
    KeyError
        If a controller of the coordinate is missing from the dataset.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from piezofgm.models.statespace import matrices_to_dataset
    >>> ds = xr.Dataset({"gain": (("weight", "reduced_state"), [[1.0, 2.0]])},
    ...                 coords={"weight": ["R1"], "controller": ["lqr_R1", "lqg_R1"]})
    >>> ds = ds.merge(matrices_to_dataset(-np.eye(2), np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)),
    ...                                   "Klqg_R1", inputs=["v_s"], outputs=["V"]))
    >>> {c: np.shape(K) if c.startswith("lqr") else K[0].shape for c, K in controller_matrices_from_dataset(ds).items()}
    {'lqr_R1': (2,), 'lqg_R1': (2, 2)}
    """
    from piezofgm.models.statespace import matrices_from_dataset

    out: dict[str, NDArray[np.float64] | tuple[NDArray, ...]] = {}
    for lb in ds["weight"].values:
        lb = str(lb)
        out[f"lqr_{lb}"] = np.asarray(ds["gain"].sel(weight=lb).values, dtype=float)
        out[f"lqg_{lb}"] = matrices_from_dataset(ds, f"Klqg_{lb}")
    return {str(c): out[str(c)] for c in ds["controller"].values}
