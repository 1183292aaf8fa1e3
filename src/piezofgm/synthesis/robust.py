"""Robust H-infinity synthesis against structured uncertainty: :func:`robust_hinfsyn_lmi`.

Robust performance against the uncertainty closed on the first channels of the
plant, by the S-procedure (scaled small gain) with one scalar multiplier (Xu,
Li & Guo 2018, Eqs. 39-45) or one multiplier per uncertainty block. For fixed
multipliers the problem is the bounded-real-lemma LMI of
:mod:`piezofgm.synthesis.lmis` with weighted channels; the multipliers are
searched outside it (:class:`MultiplierSearch`: a coarse grid and a golden
section for one multiplier, a D-K iteration for one per block). The controller
is rebuilt at a level backed off from the optimum and verified
(:func:`piezofgm.synthesis.verification.verify_controller` with a
:class:`~piezofgm.synthesis.verification.RobustMeasure`: the achieved level by
the scaled small-gain condition, robust stability on uncertainty samples).
"""

from __future__ import annotations

import math
import time
from typing import Any, Mapping, Sequence

import control
import numpy as np

from piezofgm.models.interconnect import lower_lft_data
from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure
from piezofgm.synthesis.checks import (
    SOLVED,
    SynthesisError,
    check_common,
    check_float,
    check_int,
    solver_options as _solver_options,
)
from piezofgm.synthesis.lmis import Core, backoff_and_verify, reconstruct, record_backoff, solve_problem
from piezofgm.synthesis.verification import RobustMeasure, uncertainty_samples

__all__ = ["MultiplierSearch", "robust_hinfsyn_lmi", "search_plan"]


def robust_hinfsyn_lmi(
    P: control.StateSpace,
    nmeas: int,
    ncon: int,
    blocks: UncertaintyStructure | Sequence[UncertaintyBlock],
    *,
    multiplier: str = "scalar",
    beta: float | Sequence[float] | None = None,
    beta_range: float = 1e3,
    beta_grid: int = 7,
    beta_tol: float = 0.05,
    dk_iterations: int = 4,
    dk_rtol: float = 0.01,
    backoff: float = 1.005,
    retry_backoffs: Sequence[float] = (1.01, 1.02, 1.05, 1.1),
    tol: float = 0.02,
    stability_margin: float = 1e-3,
    eps: float = 1e-8,
    rho_factor: float = 3.0,
    n_vertices_max: int = 1024,
    n_samples: int = 200,
    seed: int = 0,
    solver: str = "CLARABEL",
    solver_options: dict[str, Any] | None = None,
    fallback: bool = True,
) -> tuple[control.StateSpace, control.StateSpace, float, dict[str, Any]]:
    """Robust H-infinity controller against structured uncertainty (S-procedure).

    The plant's first ``sum(b.size for b in blocks)`` inputs and outputs are the
    uncertainty channels ``w_delta = Delta z_delta`` in the order of ``blocks``,
    then come the performance channels ``f -> y``, and the last ``ncon`` inputs /
    ``nmeas`` outputs are control and measurement. The controller minimises
    ``alpha`` such that, for multipliers ``beta_b > 0``::

        V' + sum_b beta_b (|z_b|^2 - |w_b|^2) + |y|^2 / alpha - alpha |f|^2 < 0,

    which implies robust stability and ``||f -> y||_inf < alpha`` for every
    admissible ``Delta`` (Xu, Li & Guo 2018, Eqs. 39-45; scaled small gain). For
    fixed multipliers the problem is an LMI (bounded-real lemma with the weights
    ``diag(beta I, alpha I)`` on the inputs and ``diag(beta^-1 I, alpha I)`` on the
    outputs); the multipliers are searched outside the LMI.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant ``[w_delta; f; u] -> [z_delta; y; v]``.
    nmeas, ncon : int
        Number of measurements and controls (last outputs / inputs of ``P``).
    blocks : UncertaintyStructure or sequence of UncertaintyBlock
        Uncertainty structure (may be empty: then this is a nominal design).
    multiplier : {'scalar', 'per_block'}, optional
        One multiplier for all blocks (the paper's beta, default) or one per block
        (D-K iteration, less conservative).
    beta : float or sequence of float, optional
        Fixed multiplier(s) in the units of ``P`` (skip the search).
    beta_range : float, optional
        The coarse grid of the scalar search spans ``[1/beta_range, beta_range]``
        around the internal scaling (default 1e3); it is extended (up to three
        steps) when the best point is at its edge.
    beta_grid : int, optional
        Number of coarse log-spaced grid points (default 7).
    beta_tol : float, optional
        Tolerance of the golden-section refinement on ``log10(beta)`` (default 0.05).
    dk_iterations : int, optional
        Maximum number of D-K iterations of the per-block search (default 4). It
        starts from the internal scale, at which the prescaling has balanced every
        block (from the best point of the coarse scalar grid if that point is
        infeasible); each iteration computes, for the controller of the current
        multipliers, the per-block multipliers that minimise the certified level of
        that closed loop (an analysis LMI in the Lyapunov matrix, the multipliers and
        alpha), then re-synthesises with them; the level never increases.
    dk_rtol : float, optional
        The D-K iteration stops when an iteration improves alpha by less than this
        fraction (default 0.01).
    backoff, retry_backoffs, tol, stability_margin, eps, rho_factor, solver, solver_options
        As in :func:`hinfsyn_lmi`; the verification uses the achieved ``alpha``
        (scaled small-gain condition evaluated with :func:`hinf_norm`).
    n_vertices_max : int, optional
        All ``2^k`` vertices of the uncertainty box are checked if ``2^k <=
        n_vertices_max`` (default 1024), otherwise that many random vertices.
        Complex blocks contribute the vertices ``+-I``.
    n_samples : int, optional
        Random interior samples (real parameters uniform in [-1, 1], complex
        scalars on the unit circle, full complex blocks of unit norm) (default 200).
    seed : int, optional
        Seed of the sampling.
    fallback : bool, optional
        If the configured search gives no certified controller, try the
        further searches of :func:`search_plan` before raising (default
        True; ignored when ``beta`` is fixed). The first search that gives a
        verified controller is returned, so a design that succeeds at once is
        the same with or without fallback.

    Returns
    -------
    K : control.StateSpace
        Controller (``u = K v``, as :func:`hinfsyn_lmi`).
    CL : control.StateSpace
        Closed loop ``P.lft(K)`` from ``[w_delta; f]`` to ``[z_delta; y]``.
    alpha : float
        Achieved robust performance level: the smallest ``alpha`` for which the
        scaled closed loop ``diag(sqrt(beta), alpha^-1/2) CL diag(beta^-1/2,
        alpha^-1/2)`` has H-infinity norm <= 1 (computed by :func:`hinf_norm`).
    info : dict
        As for :func:`hinfsyn_lmi`, plus ``beta`` (multipliers per block, units of
        ``P``), ``beta_search`` (evaluations), ``dk_iterations`` (per-block search:
        one record per D-K iteration), ``nominal_performance`` (``||f -> y||``
        with ``Delta = 0``), and in ``verification``: ``vertices_checked``,
        ``samples_checked``, ``worst_spectral_abscissa``, ``robustly_stable``;
        ``verified`` is the returned controller as a
        :class:`~piezofgm.synthesis.VerifiedController` (``achieved`` = ``alpha``);
        ``search_attempt`` (0-based index in :func:`search_plan` of the search
        that gave the controller; ``multiplier`` and ``solver_retries`` are that
        search's) and ``search_attempts`` (each search tried, with its error).

    Raises
    ------
    TypeError, ValueError
        For invalid arguments (the message names the argument).
    SynthesisError
        If no search of the plan gives a verified controller (the LMI is
        infeasible for every multiplier tried, the controller fails the
        verification, or a checked uncertainty sample is unstable); the
        message lists every search tried and why it failed.

    Examples
    --------
    ``x' = -x + w_d + f`` with ``w_d = delta z_d``, ``z_d = 0.6 x``, ``y = x``
    (the control has no effect): ``y / f = 1 / (s + 1 - 0.6 delta)``, whose
    worst norm over ``|delta| <= 1`` is ``1 / (1 - 0.6) = 2.5``, which the
    S-procedure certifies exactly here:

    >>> import control, numpy as np
    >>> from piezofgm.models.uncertainty import UncertaintyBlock
    >>> from piezofgm.synthesis import robust_hinfsyn_lmi
    >>> P = control.ss([[-1.0]], [[1.0, 1.0, 0.0]], [[0.6], [1.0], [1.0]], np.zeros((3, 3)))
    >>> K, CL, alpha, info = robust_hinfsyn_lmi(P, 1, 1, [UncertaintyBlock("real", 1)])
    >>> round(alpha, 2), info["verification"]["robustly_stable"]
    (2.5, True)
    """
    structure = _structure(blocks)
    if multiplier not in ("scalar", "per_block"):
        raise ValueError(f"multiplier must be 'scalar' or 'per_block', got {multiplier!r}")
    backoff, retry, tol, stability_margin, eps = check_common(
        backoff, retry_backoffs, tol, stability_margin, eps
    )
    common = dict(
        beta=beta, backoff=backoff, retry=retry, tol=tol, stability_margin=stability_margin, eps=eps,
        rho_factor=check_float(rho_factor, "rho_factor", low=1.0, low_open=False),
        beta_tol=check_float(beta_tol, "beta_tol", low=0.0),
        dk_iterations=check_int(dk_iterations, "dk_iterations", low=1),
        dk_rtol=check_float(dk_rtol, "dk_rtol", low=0.0, low_open=False, high=1.0),
        n_vertices_max=check_int(n_vertices_max, "n_vertices_max", low=1),
        n_samples=check_int(n_samples, "n_samples", low=0), seed=check_int(seed, "seed", low=0),
        solver=solver, solver_options=_solver_options(solver, solver_options),
    )
    plan = search_plan(multiplier, check_float(beta_range, "beta_range", low=1.0),
                       check_int(beta_grid, "beta_grid", low=2), fallback=bool(fallback) and beta is None)
    t_start = time.perf_counter()
    tried: list[dict[str, Any]] = []
    # the searches of the plan with the same prescaling share the LMI levels they
    # solved before any rescaling: a fresh Core is the same for each of them
    memos: dict[tuple, tuple[dict, dict]] = {}
    for k, step in enumerate(plan):
        try:
            K, CL, alpha, info = _solve_once(P, nmeas, ncon, structure, **step, **common, memos=memos)
        except SynthesisError as exc:
            tried.append({**step, "error": str(exc)})
            continue
        info.update(search_attempt=k, search_attempts=tried + [{**step, "error": ""}])
        info["times"]["total"] = time.perf_counter() - t_start
        return K, CL, alpha, info
    raise SynthesisError("robust_hinfsyn_lmi: no certified controller after "
                         f"{len(tried)} multiplier searches: " + "; ".join(
                             f"[{i + 1}] {_describe(t)}: {t['error']}" for i, t in enumerate(tried)))


def search_plan(multiplier: str, beta_range: float, beta_grid: int, *,
                fallback: bool = True) -> list[dict[str, Any]]:
    """The multiplier searches :func:`robust_hinfsyn_lmi` tries, in order.

    The configured search first; with ``fallback``, if it gives no certified
    controller: one multiplier per block with the D-K iteration started from
    the best point of a coarse scalar grid over the squared range (per_block
    only), then one scalar multiplier on the configured grid (per_block
    only), then one scalar multiplier on a wider and finer grid (range
    squared, one point per half decade at least).

    Parameters
    ----------
    multiplier : {'scalar', 'per_block'}
        The configured multiplier.
    beta_range : float
        The configured range (``[1/beta_range, beta_range]`` x internal scale).
    beta_grid : int
        The configured number of grid points.
    fallback : bool, default True
        Append the fallbacks.

    Returns
    -------
    list of dict
        Keyword arguments ``multiplier``, ``beta_range``, ``beta_grid``,
        ``start`` (``scale``: D-K from the internal scale; ``grid``: from the
        coarse grid's best point) of each search.

    Examples
    --------
    >>> [(p["multiplier"], p["beta_range"], p["beta_grid"], p["start"]) for p in search_plan("per_block", 1e3, 5)]
    [('per_block', 1000.0, 5, 'scale'), ('per_block', 1000000.0, 25, 'grid'), ('scalar', 1000.0, 5, 'scale'), ('scalar', 1000000.0, 25, 'scale')]
    >>> len(search_plan("scalar", 1e3, 5)), len(search_plan("scalar", 1e3, 5, fallback=False))
    (2, 1)
    """
    wide = float(beta_range) ** 2
    wide_grid = max(int(beta_grid), int(math.ceil(4 * math.log10(wide))) + 1)
    plan = [dict(multiplier=multiplier, beta_range=float(beta_range), beta_grid=int(beta_grid), start="scale")]
    if not fallback:
        return plan
    if multiplier == "per_block":
        plan += [dict(multiplier="per_block", beta_range=wide, beta_grid=wide_grid, start="grid"),
                 dict(multiplier="scalar", beta_range=float(beta_range), beta_grid=int(beta_grid), start="scale")]
    plan.append(dict(multiplier="scalar", beta_range=wide, beta_grid=wide_grid, start="scale"))
    return plan


def _describe(step: Mapping[str, Any]) -> str:
    start = ", D-K from the grid's best point" if step["multiplier"] == "per_block" and step["start"] == "grid" else ""
    return (f"{step['multiplier']} multiplier, beta in [1/{step['beta_range']:.3g}, {step['beta_range']:.3g}] "
            f"x internal scale on {step['beta_grid']} grid points{start}")


def _solve_once(P, nmeas, ncon, structure: UncertaintyStructure, *, multiplier: str, beta_range: float,
                beta_grid: int, start: str, beta, backoff, retry, tol, stability_margin, eps, rho_factor,
                beta_tol, dk_iterations, dk_rtol, n_vertices_max, n_samples, seed, solver, solver_options,
                memos: dict[tuple, tuple[dict, dict]] | None = None):
    """One multiplier search of :func:`robust_hinfsyn_lmi`, then the back-off and verification.

    ``memos`` maps a prescaling (its scale groups) to the levels and LMI values
    solved with a Core of that prescaling before any rescaling of its
    performance channels; a search of the same prescaling reuses them."""
    search_opts = dict(beta_range=beta_range, beta_tol=beta_tol, beta_grid=beta_grid,
                       dk_iterations=dk_iterations, dk_rtol=dk_rtol, start=start)
    t_start = time.perf_counter()
    sizes = list(structure.sizes)
    # With one multiplier for all blocks, the internal prescaling must be common to all
    # uncertainty channels so that the scalar multiplier stays scalar in the units of P;
    # per-block multipliers use one prescaling per block (better conditioned).
    scale_groups = sizes if multiplier == "per_block" else ([sum(sizes)] if sizes else [])
    core = Core(P, nmeas, ncon, scale_groups, eps)
    memo = None if memos is None else memos.setdefault(tuple(scale_groups), ({}, {}))
    search = MultiplierSearch(core, sizes, solver, solver_options, memo=memo)
    info: dict[str, Any] = {"times": {"scaling": core.t_scaling, "build": core.t_build}}
    t0 = time.perf_counter()
    log_b, a_opt = search.run(beta, multiplier, **search_opts)
    info["times"]["beta_search"] = time.perf_counter() - t0
    info["times"]["build"] = core.t_build
    if not np.isfinite(a_opt):
        raise SynthesisError("robust_hinfsyn_lmi: the robust LMI is infeasible for the given multiplier(s)")
    bs = 10.0 ** log_b
    core.lmi.set_beta(search.channel_beta(bs))
    beta_user = bs * search.conv
    info.update(
        beta=beta_user.tolist(),
        multiplier=multiplier,
        beta_search=search.evals,
        dk_iterations=search.dk_records,
        lmi_optimum=a_opt / core.perf_factor,
        conditioning={"scaling": core.scaling.condition()},
    )
    vertices, randoms = uncertainty_samples(structure, n_vertices_max, n_samples, np.random.default_rng(seed))
    measure = RobustMeasure(core.n_unc, search.channel_beta(beta_user), vertices, randoms)
    attempts: list[dict[str, Any]] = []
    verified, rec, failure = backoff_and_verify(
        core, P, a_opt, (backoff,) + retry, rho_factor, solver, solver_options,
        tol=tol, margin=stability_margin * core.slow, measure=measure, attempts=attempts)
    if verified is None:
        raise SynthesisError(
            f"robust_hinfsyn_lmi: no verified controller after back-offs {sorted({a['backoff'] for a in attempts})}; "
            f"last failure: {failure} (LMI optimum {info['lmi_optimum']:.6g}, beta {info['beta']})"
        )
    record_backoff(info, rec)
    info.update(attempts=attempts, nominal_performance=rec["verification"]["nominal_performance"],
                solver_retries=core.lmi.stats["retries"])
    info["times"]["total"] = time.perf_counter() - t_start
    return verified.result(info)


def _structure(blocks) -> UncertaintyStructure:
    """The uncertainty structure from a structure, one block or a sequence of blocks."""
    if isinstance(blocks, UncertaintyStructure):
        return blocks
    if isinstance(blocks, UncertaintyBlock):
        blocks = [blocks]
    blocks = list(blocks)
    for i, b in enumerate(blocks):
        if not isinstance(b, UncertaintyBlock):
            raise TypeError(f"blocks[{i}] must be an UncertaintyBlock, got {type(b).__name__}")
    return UncertaintyStructure(tuple(blocks))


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
        ok = lmi.solved(status, "g")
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

        ``start``: ``scale`` starts the per-block D-K iteration from the internal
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
        if dk and np.isfinite(a0) and start == "scale":
            # per-block multipliers: D-K iteration from the internal scale
            return self.dk_iteration(np.zeros(nb), a0, dk_iterations, dk_rtol)
        return self.grid_search(grid, dk, beta_tol, dk_iterations, dk_rtol)

    def _grid_values(self, grid: list[float]) -> tuple[list[float], int]:
        """Levels on the coarse grid of one scalar multiplier, the grid extended (up
        to three steps, in place) while the best point is at its edge."""
        nb = self.nb
        vals = [self.evaluate(np.full(nb, x)) for x in grid]
        k = int(np.argmin(vals))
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

    def dk_iteration(self, log_b, a_opt: float, max_iter: int, rtol: float) -> tuple[np.ndarray, float]:
        """Per-block multipliers by D-K iteration from ``log_b`` (scaled units, level ``a_opt``).

        K step: the synthesis LMI at fixed multipliers (:meth:`evaluate`); D step:
        :func:`_best_multipliers` for the closed loop with the controller of the
        K step. Returns the best ``(log_b, a_opt)`` (never worse than the start).
        """
        core = self.core
        v = self.solution(log_b)
        for it in range(max_iter):
            rec: dict[str, Any] = {"iteration": it + 1}
            self.dk_records.append(rec)
            if v is None:  # a level shared from another search, whose LMI does not solve again here
                rec["stop"] = "LMI solution at the start not available"
                break
            try:
                cl = _scaled_closed_loop(core.lmi.data, v)
            except (SynthesisError, np.linalg.LinAlgError) as exc:
                rec["stop"] = f"controller reconstruction failed: {exc}"
                break
            res = _best_multipliers(cl, self.sizes, core.eps, self.solver, self.solver_options, core.lmi.stats)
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
            log_b, a_opt, v = lb_new, a_new, self.solution(lb_new)
            if gain < rtol:
                rec["stop"] = f"improvement {gain:.2e} below dk_rtol"
                break
        return log_b, a_opt


def _scaled_closed_loop(data, v):
    """Closed loop of the scaled design plant with the (scaled) controller rebuilt
    from the LMI values ``v`` (``D22 = 0`` in the scaled data), by
    :func:`piezofgm.models.interconnect.lower_lft_data`."""
    A, B1, B2, C1, C2, D11, D12, D21 = data
    (Ak, Bk, Ck, Dk), _ = reconstruct(data, v)
    B = np.hstack([B1, B2])
    C = np.vstack([C1, C2])
    D = np.block([[D11, D12], [D21, np.zeros((C2.shape[0], B2.shape[1]))]])
    return lower_lft_data(A, B, C, D, Ak, Bk, Ck, Dk, C2.shape[0], B2.shape[1])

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


def _best_multipliers(cl, sizes, eps, solver, solver_options, stats=None):
    """Multiplier step of a D-K iteration: for a fixed closed loop, the per-block
    multipliers that minimise the certified level (an LMI in ``(P, beta, alpha)``).

    ``V' + sum_b beta_b (|z_b|^2 - |w_b|^2) + |y|^2 / alpha - alpha |f|^2 < 0`` is,
    with ``V = x^T P x`` and a Schur complement on the performance outputs, linear
    in ``P``, ``beta`` and ``alpha``. Returns ``(beta_per_block, alpha)`` in the
    units of ``cl`` (``None`` if the LMI could not be solved).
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
    prob = cp.Problem(cp.Minimize(a), [M << -eps * np.eye(n + nw + nz - nu_), Pm >> eps * np.eye(n),
                                       bvar >= eps])
    if solve_problem(prob, solver, solver_options, stats) not in SOLVED or bvar.value is None:
        return None
    return np.asarray(bvar.value, float), float(a.value)
