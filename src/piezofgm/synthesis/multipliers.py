"""The multiplier (D) step of the D-K iteration of the robust synthesis.

Internal module of :mod:`piezofgm.synthesis`: for the closed loop of a fixed
controller, the per-block S-procedure multipliers that certify the smallest
robust-performance level (an analysis LMI), used by
:class:`~piezofgm.synthesis.robust.MultiplierSearch`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from piezofgm.models.interconnect import lower_lft_data
from piezofgm.synthesis.checks import SOLVED
from piezofgm.synthesis.lmis import LYAPUNOV_BOUND, reconstruct, solve_problem, strictly_feasible

__all__ = ["DSTEP_REGULARIZATION", "MULTIPLIER_RANGE", "best_multipliers", "scaled_closed_loop"]

#: The multipliers of the D step of the D-K iteration stay within
#: ``[1/MULTIPLIER_RANGE, MULTIPLIER_RANGE]`` of the internal scale (at which the
#: prescaling balances every block). Unbounded, a block that barely matters
#: takes a multiplier of 1e-8 beside ones of order one, and the next K step
#: inherits that spread in its LMI.
MULTIPLIER_RANGE = 1e4

#: Weight of the term ``mean(b + 1/b)`` the D step adds to the level it
#: minimises (scaled units, in which the level at the internal scale is of order
#: one): it picks one multiplier from a flat set of near-optimal ones.
DSTEP_REGULARIZATION = 1e-3


def scaled_closed_loop(data, v) -> tuple[np.ndarray, ...]:
    """Closed loop of the scaled design plant with the (scaled) controller rebuilt
    from the LMI values ``v`` (``D22 = 0`` in the scaled data), by
    :func:`piezofgm.models.interconnect.lower_lft_data`."""
    A, B1, B2, C1, C2, D11, D12, D21 = data
    (Ak, Bk, Ck, Dk), _ = reconstruct(data, v)
    B = np.hstack([B1, B2])
    C = np.vstack([C1, C2])
    D = np.block([[D11, D12], [D21, np.zeros((C2.shape[0], B2.shape[1]))]])
    return lower_lft_data(A, B, C, D, Ak, Bk, Ck, Dk, C2.shape[0], B2.shape[1])


def best_multipliers(cl, sizes, eps: float, solver: str, solver_options: dict[str, Any],
                     stats: dict[str, Any] | None = None) -> tuple[np.ndarray, float] | None:
    """Multiplier step of a D-K iteration: for a fixed closed loop, the per-block
    multipliers that minimise the certified level (an LMI in ``(P, beta, alpha)``).

    ``V' + sum_b beta_b (|z_b|^2 - |w_b|^2) + |y|^2 / alpha - alpha |f|^2 < 0`` is,
    with ``V = x^T P x`` and a Schur complement on the performance outputs, linear
    in ``P``, ``beta`` and ``alpha``. Returns ``(beta_per_block, alpha)`` in the
    units of ``cl`` (``None`` if the LMI could not be solved; ``alpha`` is nan
    when the solution is inaccurate and fails the residual check, the
    multipliers then only a proposal). The multipliers are bounded by
    :data:`MULTIPLIER_RANGE` and the objective carries the small term of
    :data:`DSTEP_REGULARIZATION`, so ``alpha`` is a certified level of ``cl``,
    not necessarily the smallest.
    """
    import cvxpy as cp

    A, B, C, D = cl
    n = A.shape[0]
    nu_ = int(sum(sizes))
    nw, nz = B.shape[1], C.shape[0]
    Pm = cp.Variable((n, n), symmetric=True)
    bvar = cp.Variable(len(sizes), nonneg=True)
    a = cp.Variable(nonneg=True)
    sel = np.zeros((nu_, len(sizes)))
    start = 0
    for k, sz in enumerate(sizes):
        sel[start:start + sz, k] = 1.0
        start += sz
    bch = sel @ bvar
    Bt = cp.diag(bch)
    Cu, Du = C[:nu_], D[:nu_]
    Cp, Dp = C[nu_:], D[nu_:]
    Rd = cp.hstack([bch, a * np.ones(nw - nu_)])
    M11 = Pm @ A + A.T @ Pm + Cu.T @ Bt @ Cu
    M12 = Pm @ B + Cu.T @ Bt @ Du
    M22 = -cp.diag(Rd) + Du.T @ Bt @ Du
    M = cp.bmat([[M11, M12, Cp.T], [M12.T, M22, Dp.T], [Cp, Dp, -a * np.eye(nz - nu_)]])
    M = 0.5 * (M + M.T)
    # the multipliers stay within MULTIPLIER_RANGE of the internal scale (a block
    # whose multiplier would vanish is weighted at the floor instead), the
    # Lyapunov matrix within the synthesis bound: a compact, well-scaled problem
    lo, hi = 1.0 / MULTIPLIER_RANGE, MULTIPLIER_RANGE
    # the level is flat in the multipliers of blocks that barely matter: a small
    # convex term (minimal at the internal scale) makes the proposal unique, so that
    # it does not depend on where the solver stops on that flat set
    spread = DSTEP_REGULARIZATION * cp.sum(bvar + cp.inv_pos(bvar)) / len(sizes)
    prob = cp.Problem(cp.Minimize(a + spread),
                      [M << -eps * np.eye(n + nw + nz - nu_), Pm >> eps * np.eye(n),
                       Pm << LYAPUNOV_BOUND * np.eye(n), bvar >= lo, bvar <= hi])
    status = solve_problem(prob, solver, solver_options, stats)
    if bvar.value is None or status not in SOLVED:
        return None
    # the multipliers are a proposal that the K step evaluates (and checks) again;
    # the analysis level is kept only from a solution that satisfies its LMI strictly
    exact = status == "optimal" or strictly_feasible(prob, eps)
    return np.asarray(bvar.value, float), float(a.value) if exact else math.nan
