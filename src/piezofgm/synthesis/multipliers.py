"""The search of the S-procedure multipliers of the robust synthesis.

Internal module of :mod:`piezofgm.synthesis`: :class:`MultiplierSearch` (a
coarse grid and a golden section for one multiplier, a D-K iteration for one
per block) used by :func:`~piezofgm.synthesis.robust.robust_hinfsyn_lmi`, and
the D step of the D-K iteration, :func:`best_multipliers`: for the closed loop
of a fixed controller, the per-block multipliers that certify the smallest
robust-performance level (an analysis LMI).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from piezofgm.models.interconnect import lower_lft_data
from piezofgm.synthesis.checks import SOLVED, SynthesisError
from piezofgm.synthesis.lmis import (LYAPUNOV_BOUND, Core, backoff_candidates, reconstruct, solve_problem,
                                     strictly_feasible)

__all__ = ["DK_BACKOFF", "DSTEP_REGULARIZATION", "MULTIPLIER_RANGE", "MultiplierSearch", "best_multipliers",
           "scaled_closed_loop"]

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

#: The D step of the D-K iteration analyses the controller of a solution at this
#: factor above the K step's optimal level (a strictly interior point).
DK_BACKOFF = 1.05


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


class MultiplierSearch:
    """The search of the S-procedure multipliers of :func:`robust_hinfsyn_lmi`.

    Each evaluation solves the level-minimisation LMI of ``core`` at fixed
    multipliers, given as ``log10`` of the per-block multipliers in scaled units;
    levels and LMI solutions are memoised (a new memo is started when the
    performance channels are rescaled, which changes the LMI).

    Attributes
    ----------
    conv : ndarray
        Factor from scaled to user units of each block's multiplier.
    evals : list of dict
        One record per LMI solve (``beta`` in user units, ``alpha``, ``status``, ``time``).
    dk_records : list of dict
        One record per D-K iteration.

    ``memo`` (levels, LMI values) may be shared by searches whose cores are
    built alike: it is used until the performance channels are rescaled, then
    the search goes on with a memo of its own.
    """

    def __init__(self, core: Core, sizes: Sequence[int], solver: str, solver_options: dict[str, Any],
                 memo: tuple[dict, dict] | None = None):
        self.core = core
        self.sizes = list(sizes)
        self.nb = len(self.sizes)
        self.solver, self.solver_options = solver, solver_options
        sc = core.scaling
        n_unc = core.n_unc
        perf_ratio = sc.ti[n_unc] / sc.to[n_unc]
        # beta_user = beta_scaled * to_b^2 * ti_perf / to_perf
        self.conv = np.array([sc.to[int(np.sum(self.sizes[:b]))] ** 2 * perf_ratio for b in range(self.nb)])
        self.evals: list[dict[str, Any]] = []
        self.dk_records: list[dict[str, Any]] = []
        self._levels: dict[tuple, float]
        self._solutions: dict[tuple, dict[str, Any]]
        self._levels, self._solutions = memo if memo is not None else ({}, {})

    def channel_beta(self, bs) -> np.ndarray:
        """Per-block multipliers repeated over the channels of each block."""
        return np.repeat(np.asarray(bs, float), self.sizes) if self.nb else np.zeros(0)

    @staticmethod
    def _key(log_bs) -> tuple:
        return tuple(np.round(np.asarray(log_bs, float), 10))

    def evaluate(self, log_bs, force: bool = False) -> float:
        """Optimal level (scaled units; ``inf`` if not solved) at the multipliers ``log_bs``."""
        key = self._key(log_bs)
        if key in self._levels and not force:
            return self._levels[key]
        bs = 10.0 ** np.asarray(log_bs, float)
        lmi = self.core.lmi
        lmi.set_beta(self.channel_beta(bs))
        status, dt = lmi.solve(lmi.prob_min, self.solver, self.solver_options)
        ok = lmi.solved(status, "g", prob=lmi.prob_min)
        val = float(lmi.vars["g"].value) if ok else math.inf
        self._levels[key] = val
        if ok:
            self._solutions[key] = lmi.values()
        self.evals.append({"beta": (bs * self.conv).tolist(), "alpha": val / self.core.perf_factor,
                           "status": status, "time": dt})
        return val

    def solution(self, log_bs) -> dict[str, Any] | None:
        """LMI values at the multipliers ``log_bs`` (solved again only if not stored)."""
        key = self._key(log_bs)
        if key not in self._solutions:
            self.evaluate(log_bs, force=True)
        return self._solutions.get(key)

    def rescale(self, level_scaled: float) -> bool:
        """Rescale the performance channels if ``level_scaled`` is far from one
        (:meth:`Core.rescale_performance`), then goes on with a memo of its own. True if rescaled."""
        if not self.core.rescale_performance(level_scaled):
            return False
        self._levels, self._solutions = {}, {}  # a shared memo stays as it was
        return True

    def run(self, beta, multiplier: str, *, beta_range: float, beta_grid: int, beta_tol: float,
            dk_iterations: int, dk_rtol: float, start: str = "scale") -> tuple[np.ndarray, float]:
        """Multipliers (``log10``, scaled units) and the optimal level at them.

        ``start``: ``scalar`` starts the per-block D-K iteration from the optimum
        of one scalar multiplier (:meth:`grid_search`), ``scale`` from the internal
        scale when it is feasible there, ``grid`` always from the best point of
        the coarse scalar grid."""
        nb = self.nb
        if nb == 0 or beta is not None:
            if nb == 0:
                log_b = np.zeros(0)
            else:
                bu = np.broadcast_to(np.asarray(beta, float), (nb,)).copy()
                if np.any(~np.isfinite(bu)) or np.any(bu <= 0):
                    raise ValueError(f"beta must be positive and finite, got {beta!r}")
                log_b = np.log10(bu / self.conv)
            a_opt = self.evaluate(log_b)
            if self.rescale(a_opt):
                a_opt = self.evaluate(log_b)
            return log_b, a_opt
        L = math.log10(beta_range)
        grid = list(np.linspace(-L, L, beta_grid))
        # the internal scale first (the prescaling balances every block): bring the
        # performance level to order one before any search, so that nothing is solved twice
        self.rescale(self.evaluate(np.zeros(nb)))
        a0 = self.evaluate(np.zeros(nb))
        dk = multiplier == "per_block" and nb > 1
        if dk and start == "scalar":
            # per-block multipliers: D-K iteration from the optimum of one scalar multiplier
            log_b, a_s = self.grid_search(grid, False, beta_tol, dk_iterations, dk_rtol)
            return self.dk_iteration(log_b, a_s, dk_iterations, dk_rtol)
        if dk and np.isfinite(a0) and start == "scale":
            # per-block multipliers: D-K iteration from the internal scale
            return self.dk_iteration(np.zeros(nb), a0, dk_iterations, dk_rtol)
        return self.grid_search(grid, dk, beta_tol, dk_iterations, dk_rtol)

    def _grid_values(self, grid: list[float]) -> tuple[list[float], int]:
        """Levels on the coarse grid of one scalar multiplier, the grid extended (up
        to three steps, in place) while the best point is at its edge."""
        nb = self.nb
        vals = [math.inf] * len(grid)
        done: set[int] = set()

        def at(j: int) -> float:
            if j not in done:
                done.add(j)
                vals[j] = self.evaluate(np.full(nb, grid[j]))
            return vals[j]

        # from the point nearest the internal scale, downhill to a local minimum of the
        # grid: the far ends of the range, where the LMI is worst conditioned, are
        # solved only if the levels lead there (or if no point near the centre is feasible)
        k = int(np.argmin(np.abs(np.asarray(grid))))
        for j in (k - 1, k, k + 1):
            if 0 <= j < len(grid):
                at(j)
        if not any(np.isfinite(vals[j]) for j in done):
            for j in range(len(grid)):
                at(j)
        while True:
            k = int(np.argmin(vals))
            fresh = [j for j in (k - 1, k + 1) if 0 <= j < len(grid) and j not in done]
            if not fresh:
                break
            for j in fresh:
                at(j)
        step = grid[1] - grid[0]
        for _ in range(3):  # optimum at the edge of the grid: extend it
            if not np.isfinite(vals[k]) or 0 < k < len(grid) - 1:
                break
            if k == 0:
                grid.insert(0, grid[0] - step)
                vals.insert(0, self.evaluate(np.full(nb, grid[0])))
            else:
                grid.append(grid[-1] + step)
                vals.append(self.evaluate(np.full(nb, grid[-1])))
            k = int(np.argmin(vals))
        return vals, k

    def grid_search(self, grid: list[float], dk: bool, beta_tol: float, dk_iterations: int,
                    dk_rtol: float) -> tuple[np.ndarray, float]:
        """Coarse log grid of one scalar multiplier (extended at its edges), then golden
        section (scalar) or D-K iteration (per block) from its best point."""
        nb = self.nb
        vals, k = self._grid_values(grid)
        step = grid[1] - grid[0]
        if not np.isfinite(vals[k]):
            raise SynthesisError(
                "robust_hinfsyn_lmi: the robust LMI is infeasible for every multiplier of the grid "
                f"(beta in [{10**grid[0]:.1e}, {10**grid[-1]:.1e}] x internal scale); the uncertainty may be too large "
                "to be robustly stabilised"
            )
        if self.rescale(vals[k]):
            # performance channels rescaled so that alpha is of order one: re-evaluate
            for j in range(max(k - 1, 0), min(k + 2, len(grid))):
                vals[j] = self.evaluate(np.full(nb, grid[j]))
            k = int(np.argmin(vals))
            if not np.isfinite(vals[k]):
                raise SynthesisError("robust_hinfsyn_lmi: the rescaled robust LMI could not be solved")
        if dk:
            # the D-K iteration starts from the best point of the coarse scalar grid
            return self.dk_iteration(np.full(nb, grid[k]), vals[k], dk_iterations, dk_rtol)
        x, a_opt = _golden(lambda x: self.evaluate(np.full(nb, x)), grid[k] - step, grid[k] + step, beta_tol)
        return np.full(nb, x), a_opt

    def _interior_solution(self, log_b, a_opt: float) -> dict[str, Any] | None:
        """LMI values at the multipliers ``log_b`` at the level ``DK_BACKOFF * a_opt``,
        best-conditioned (:func:`~piezofgm.synthesis.lmis.backoff_candidates`); the
        optimum's own values if those LMIs are not solved.

        The D step analyses the closed loop of this solution's controller: at the
        optimum itself ``I - X Y`` is nearly singular, the controller's realisation
        degenerate and the analysis LMI too thin to solve reliably.
        """
        self.core.lmi.set_beta(self.channel_beta(10.0 ** np.asarray(log_b, float)))
        rec: dict[str, Any] = {}
        for _, _, v in backoff_candidates(self.core, DK_BACKOFF * a_opt, 3.0, self.solver, self.solver_options,
                                          rec):
            return v
        return self.solution(log_b)

    def dk_iteration(self, log_b, a_opt: float, max_iter: int, rtol: float) -> tuple[np.ndarray, float]:
        """Per-block multipliers by D-K iteration from ``log_b`` (scaled units, level ``a_opt``).

        K step: the synthesis LMI at fixed multipliers (:meth:`evaluate`); D step:
        :func:`_best_multipliers` for the closed loop with the controller of the
        K step. Returns the best ``(log_b, a_opt)`` (never worse than the start).
        """
        core = self.core
        v = self._interior_solution(log_b, a_opt)
        for it in range(max_iter):
            rec: dict[str, Any] = {"iteration": it + 1}
            self.dk_records.append(rec)
            if v is None:  # a level shared from another search, whose LMI does not solve again here
                rec["stop"] = "LMI solution at the start not available"
                break
            try:
                cl = scaled_closed_loop(core.lmi.data, v)
            except (SynthesisError, np.linalg.LinAlgError) as exc:
                rec["stop"] = f"controller reconstruction failed: {exc}"
                break
            res = best_multipliers(cl, self.sizes, core.eps, self.solver, self.solver_options, core.lmi.stats)
            if res is None:
                rec["stop"] = "multiplier LMI not solved"
                break
            b_new, a_an = res
            if not np.all(b_new > 0):
                rec["stop"] = "multiplier LMI returned a zero multiplier"
                break
            lb_new = np.log10(b_new)
            a_new = self.evaluate(lb_new)
            rec.update(alpha_analysis=a_an / core.perf_factor, alpha=a_new / core.perf_factor)
            if not a_new < a_opt:
                rec["stop"] = "no improvement"
                break
            gain = 1.0 - a_new / a_opt
            log_b, a_opt, v = lb_new, a_new, self._interior_solution(lb_new, a_new)
            if gain < rtol:
                rec["stop"] = f"improvement {gain:.2e} below dk_rtol"
                break
        return log_b, a_opt


def _golden(f, a, b, tol, max_iter=40):
    """Golden-section minimisation of f on [a, b] (f may return inf)."""
    invphi = (math.sqrt(5.0) - 1.0) / 2.0
    c = b - invphi * (b - a)
    d = a + invphi * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(max_iter):
        if b - a <= tol:
            break
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - invphi * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + invphi * (b - a)
            fd = f(d)
    return (c, fc) if fc <= fd else (d, fd)
