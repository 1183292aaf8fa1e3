"""Two-Riccati (DGKF) H-infinity conditions and central controller.

Used by :func:`piezofgm.synthesis.hinfsyn_lmi` to refine the controller of
singular problems (``D12`` or ``D21`` rank deficient): their infimum is not
attained, it is approached only by controllers of unbounded gain, and the
bounded-real-lemma LMI becomes too ill-conditioned for an interior-point
solver long before the infimum is reached. The regularised problem (outputs
``eps u`` and inputs ``eps w_eps`` into ``y`` appended) is regular, its optimum
``gamma(eps)`` is an upper bound of the singular infimum and tends to it as
``eps -> 0`` (about like ``sqrt(eps)`` for the beam plants), and its two
Riccati equations stay solvable to much smaller ``eps`` than the LMI with the
extended-pencil solver of :func:`scipy.linalg.solve_continuous_are`.

All functions take the blocks ``(A, B1, B2, C1, C2, D11, D12, D21)`` of a
(scaled) generalized plant with ``D22 = 0`` and need ``D11 = 0``, ``D12`` of
full column rank and ``D21`` of full row rank.

References
----------
J. C. Doyle, K. Glover, P. P. Khargonekar and B. A. Francis, "State-space
solutions to standard H2 and H-infinity control problems", IEEE Trans.
Automatic Control 34 (1989) 831-847.
K. Zhou, J. C. Doyle and K. Glover, *Robust and Optimal Control*, Prentice
Hall 1996, Ch. 16-17 (the general, non-normalised formulas).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

__all__ = ["RiccatiSolution", "balance", "normalize", "regularize", "riccati_solutions", "optimal_level", "central_controller"]

Blocks = tuple  # (A, B1, B2, C1, C2, D11, D12, D21)


class RiccatiSolution(NamedTuple):
    """Stabilising solutions ``X``, ``Y`` >= 0 at the level ``gamma`` with
    ``rho(X Y) < gamma^2``."""

    gamma: float
    X: np.ndarray
    Y: np.ndarray


def balance(data: Blocks) -> Blocks:
    """Diagonal similarity (powers of two) balancing ``A`` (LAPACK ``gebal``).

    The controller of a problem is the same map from ``y`` to ``u`` in any state
    coordinates of the plant, so nothing is undone afterwards.
    """
    A, B1, B2, C1, C2, D11, D12, D21 = data
    _, (t, _) = sla.matrix_balance(A, permute=False, separate=True)
    A = A * t[None, :] / t[:, None]
    return A, B1 / t[:, None], B2 / t[:, None], C1 * t[None, :], C2 * t[None, :], D11, D12, D21


def normalize(data: Blocks) -> tuple[Blocks, np.ndarray, np.ndarray, float]:
    """Unit columns of ``[B2; D12]``, unit rows of ``[C2, D21]`` and unit norms of
    ``[B1; D21]`` and ``[C1, D12]``, so that a regularisation weight means the same
    in every problem.

    Returns
    -------
    data : tuple of ndarray
        The normalised blocks.
    su, sy : ndarray
        ``u = su * u_n`` and ``y_n = sy * y``: a controller ``K_n`` of the
        normalised plant is ``diag(su) K_n diag(sy)`` for the given one.
    factor : float
        Closed-loop norms of the normalised plant are ``factor`` times those of
        the given plant.
    """
    A, B1, B2, C1, C2, D11, D12, D21 = data
    su = 1.0 / np.sqrt(np.sum(B2**2, 0) + np.sum(D12**2, 0))
    sy = 1.0 / np.sqrt(np.sum(C2**2, 1) + np.sum(D21**2, 1))
    B2, D12 = B2 * su[None, :], D12 * su[None, :]
    C2, D21 = C2 * sy[:, None], D21 * sy[:, None]
    sw = 1.0 / np.linalg.norm(np.vstack([B1, D21]), 2)
    sz = 1.0 / np.linalg.norm(np.hstack([C1, D12]), 2)
    B1, D21, D11 = B1 * sw, D21 * sw, D11 * sw
    C1, D12, D11 = C1 * sz, D12 * sz, D11 * sz
    return (A, B1, B2, C1, C2, D11, D12, D21), su, sy, float(sw * sz)


def regularize(data: Blocks, eps: float, control_side: bool, measurement_side: bool) -> Blocks:
    """Append ``z_eps = eps u`` (``control_side``) and ``y += eps w_eps``
    (``measurement_side``) to the plant.

    The closed loop of the original plant is a sub-block of the regularised one,
    so a controller reaching a level on the regularised plant reaches it on the
    original plant.

    Parameters
    ----------
    data : tuple of ndarray
        ``(A, B1, B2, C1, C2, D11, D12, D21)``.
    eps : float
        Regularisation weight (> 0).
    control_side, measurement_side : bool
        Which side to regularise.

    Returns
    -------
    tuple of ndarray
        The regularised blocks.
    """
    A, B1, B2, C1, C2, D11, D12, D21 = data
    n, nu, ny = A.shape[0], B2.shape[1], C2.shape[0]
    if control_side:
        C1 = np.vstack([C1, np.zeros((nu, n))])
        D11 = np.vstack([D11, np.zeros((nu, D11.shape[1]))])
        D12 = np.vstack([D12, eps * np.eye(nu)])
    if measurement_side:
        B1 = np.hstack([B1, np.zeros((n, ny))])
        D11 = np.hstack([D11, np.zeros((D11.shape[0], ny))])
        D21 = np.hstack([D21, eps * np.eye(ny)])
    return A, B1, B2, C1, C2, D11, D12, D21


def _psd(X, tol=1e-9):
    X = 0.5 * (X + X.T)
    scale = max(1.0, float(np.max(np.abs(X))))
    return X, bool(np.min(np.linalg.eigvalsh(X)) >= -tol * scale)


def _residual(A, B, Q, R, S, X):
    K = np.linalg.solve(R, B.T @ X + S.T)
    quad = (X @ B + S) @ K
    res = A.T @ X + X @ A - quad + Q
    scale = max(np.linalg.norm(Q, 1), np.linalg.norm(A.T @ X, 1), np.linalg.norm(quad, 1), 1e-300)
    return 0.5 * (res + res.T), K, float(np.linalg.norm(res, 1) / scale)


def _care(A, B, Q, R, S, newton_steps=4, rtol=1e-6):
    """Stabilising solution of A'X + XA - (XB + S) R^-1 (B'X + S') + Q = 0, or None.

    The extended-pencil solution of :func:`scipy.linalg.solve_continuous_are` is
    refined by Newton steps (a Lyapunov equation with the closed-loop matrix each),
    which the cheap-control regularisation needs; the solution is accepted if it
    is stabilising and its relative residual is below ``rtol``.
    """
    try:
        X = sla.solve_continuous_are(A, B, Q, R, s=S)
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not np.all(np.isfinite(X)):
        return None
    X = 0.5 * (X + X.T)
    res, K, rel = _residual(A, B, Q, R, S, X)
    for _ in range(newton_steps):
        if rel <= 1e-3 * rtol:
            break
        Ak = A - B @ K
        try:
            dX = sla.solve_continuous_lyapunov(Ak.T, -res)
        except (np.linalg.LinAlgError, ValueError):
            break
        Xn = X + 0.5 * (dX + dX.T)
        res_n, K_n, rel_n = _residual(A, B, Q, R, S, Xn)
        if not np.isfinite(rel_n) or rel_n >= rel:
            break
        X, res, K, rel = Xn, res_n, K_n, rel_n
    if rel > rtol:
        return None
    if np.max(np.linalg.eigvals(A - B @ K).real) >= 0:
        return None
    return X


def riccati_solutions(data: Blocks, gamma: float) -> RiccatiSolution | None:
    """The DGKF conditions at the level ``gamma``.

    Parameters
    ----------
    data : tuple of ndarray
        ``(A, B1, B2, C1, C2, D11, D12, D21)`` with ``D11 = 0``.
    gamma : float
        Level (> 0).

    Returns
    -------
    RiccatiSolution or None
        ``X``, ``Y`` if both stabilising solutions exist, are positive
        semi-definite and ``rho(X Y) < gamma^2`` (a controller with closed-loop
        norm below ``gamma`` exists), else None.
    """
    A, B1, B2, C1, C2, D11, D12, D21 = data
    nw, nu, nz, ny = B1.shape[1], B2.shape[1], C1.shape[0], C2.shape[0]
    g2 = gamma * gamma
    B = np.hstack([B1, B2])
    D1 = np.hstack([D11, D12])
    R = D1.T @ D1 - np.diag(np.r_[g2 * np.ones(nw), np.zeros(nu)])
    X = _care(A, B, C1.T @ C1, R, C1.T @ D1)
    if X is None:
        return None
    X, ok = _psd(X)
    if not ok:
        return None
    C = np.vstack([C1, C2])
    Dc = np.vstack([D11, D21])
    Rt = Dc @ Dc.T - np.diag(np.r_[g2 * np.ones(nz), np.zeros(ny)])
    Y = _care(A.T, C.T, B1 @ B1.T, Rt, B1 @ Dc.T)
    if Y is None:
        return None
    Y, ok = _psd(Y)
    if not ok:
        return None
    if np.max(np.abs(np.linalg.eigvals(X @ Y))) >= g2:
        return None
    return RiccatiSolution(float(gamma), X, Y)


def optimal_level(data: Blocks, hi: float, rtol: float = 1e-4, max_steps: int = 60,
                  max_doublings: int = 64) -> RiccatiSolution | None:
    """Smallest level with solvable DGKF conditions, by bisection.

    Parameters
    ----------
    data : tuple of ndarray
        Regular problem blocks with ``D11 = 0``.
    hi : float
        Initial guess of a feasible level; it is doubled until feasible (at most
        ``max_doublings`` times).
    rtol : float, optional
        Relative width of the final bracket (default 1e-4).
    max_steps : int, optional
        Maximum number of Riccati pairs solved once a feasible level is known.
    max_doublings : int, optional
        Maximum number of doublings of ``hi`` (default 64: a nearly
        uncontrollable unstable mode can put the optimum six orders of
        magnitude above the guess).

    Returns
    -------
    RiccatiSolution or None
        The solution at the upper end of the final bracket, or None if no
        feasible level was found.
    """
    sol = riccati_solutions(data, hi)
    doublings = 0
    while sol is None:
        if doublings >= max_doublings:
            return None
        hi *= 2.0
        sol = riccati_solutions(data, hi)
        doublings += 1
    steps = 0
    lo = hi / 2.0
    while steps < max_steps:
        low_sol = riccati_solutions(data, lo)
        steps += 1
        if low_sol is None:
            break
        sol, hi, lo = low_sol, lo, lo / 2.0
        if lo < 1e-300:
            return sol
    while hi / lo - 1.0 > rtol and steps < max_steps:
        mid = math.sqrt(lo * hi)
        s = riccati_solutions(data, mid)
        steps += 1
        if s is None:
            lo = mid
        else:
            sol, hi = s, mid
    return sol


def central_controller(data: Blocks, sol: RiccatiSolution) -> tuple[np.ndarray, ...]:
    """Central H-infinity controller at the level of ``sol``.

    With ``R1 = D12' D12``, ``R2 = D21 D21'``, ``F = -R1^-1 (B2' X + D12' C1)``,
    ``L = -(Y C2' + B1 D21') R2^-1`` and ``Z = (I - Y X / gamma^2)^-1``::

        Ak = A + B1 B1' X / gamma^2 + B2 F + Z L (C2 + D21 B1' X / gamma^2)
        Bk = -Z L,   Ck = F,   Dk = 0

    (Zhou, Doyle & Glover 1996, Sec. 17.1, with ``D11 = 0``), for ``u = K y``.

    Returns
    -------
    tuple of ndarray
        ``(Ak, Bk, Ck, Dk)``.
    """
    A, B1, B2, C1, C2, D11, D12, D21 = data
    if np.any(D11):
        raise ValueError("central_controller needs D11 = 0")
    X, Y, g2 = sol.X, sol.Y, sol.gamma**2
    R1 = D12.T @ D12
    R2 = D21 @ D21.T
    F = -np.linalg.solve(R1, B2.T @ X + D12.T @ C1)
    L = -np.linalg.solve(R2, (Y @ C2.T + B1 @ D21.T).T).T
    n = A.shape[0]
    Z = np.linalg.inv(np.eye(n) - Y @ X / g2)
    Ak = A + B1 @ B1.T @ X / g2 + B2 @ F + Z @ L @ (C2 + D21 @ B1.T @ X / g2)
    Bk = -Z @ L
    Ck = F
    Dk = np.zeros((B2.shape[1], C2.shape[0]))
    return Ak, Bk, Ck, Dk
