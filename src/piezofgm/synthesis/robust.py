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

import numpy as np

from piezofgm.models.statespace import model_matrices
from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure
from piezofgm.synthesis.checks import (
    SynthesisError,
    check_common,
    check_float,
    check_int,
    solver_options as _solver_options,
)
from piezofgm.synthesis.lmis import Core, backoff_and_verify, backoff_candidates, record_backoff
from piezofgm.synthesis.multipliers import DK_BACKOFF, MultiplierSearch
from piezofgm.synthesis.obstruction import multiplier_obstruction
from piezofgm.synthesis.verification import RobustMeasure, uncertainty_samples

__all__ = ["DK_BACKOFF", "MultiplierSearch", "robust_hinfsyn_lmi", "robust_hinfsyn_lmi_data", "search_plan"]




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
    certify_infeasibility: bool = True,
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
        Generalized plant ``[w_delta; f; u] -> [z_delta; y; v]`` (its
        matrices: :func:`robust_hinfsyn_lmi_data`).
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
        starts from the optimum of one scalar multiplier (the fallbacks of
        :func:`search_plan`: from the internal scale, at which the per-block
        prescaling has balanced every block, or from the best point of a coarse
        scalar grid); each iteration computes, for the controller of the current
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
    certify_infeasibility : bool, optional
        Before any search, look for a proof that no controller and no
        multipliers of the formulation satisfy the S-procedure condition
        (:func:`~piezofgm.synthesis.obstruction.multiplier_obstruction`); with
        one, raise at once with outcome ``infeasible`` and the certificate. With
        per-block multipliers, a proof for the scalar multiplier drops the
        scalar searches from the plan (default True; ignored when ``beta`` is
        fixed).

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
        that gave the controller; ``multiplier`` is that search's),
        ``search_attempts`` (each search tried, with its error and outcome),
        ``solve_counts`` (every LMI solve of the design by final status, with
        ``inaccurate_rejected``: inaccurate solutions that failed the residual
        check), ``solver_retries`` (of all searches) and, where a proof dropped
        the scalar searches, ``scalar_obstruction``.

    Raises
    ------
    TypeError, ValueError
        For invalid arguments (the message names the argument).
    SynthesisError
        If no search of the plan gives a verified controller; the message
        lists every search tried and why it failed. Its ``outcome``
        (:data:`~piezofgm.synthesis.checks.OUTCOMES`) is ``infeasible`` only
        with a checked proof (``certificate``) that no controller exists for
        the formulation; otherwise ``not_verified`` (controllers rebuilt, none
        verified), ``solver_failure`` (solves failed or were rejected as
        inaccurate) or ``not_found`` (every LMI infeasible at the multipliers
        searched, without a proof for all), with ``solve_counts``.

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
    A, B, C, D = model_matrices(P, "P")
    totals: dict[str, Any] = {"status": {}, "retries": 0}
    sizes = list(structure.sizes)
    # a proof that the configured formulation has no solution ends the design at
    # once; with per-block multipliers, a proof for the scalar one (a special case)
    # drops the scalar searches of the plan
    prove = bool(certify_infeasibility) and beta is None
    proof = multiplier_obstruction(A, B, C, D, sizes, nmeas, ncon, multiplier, solver=solver,
                                   solver_options=common["solver_options"]) if prove else None
    if proof is not None:
        raise SynthesisError(f"robust_hinfsyn_lmi: infeasible: {proof.describe()}", outcome="infeasible",
                             certificate=proof.as_dict(), solve_counts={})
    scalar_proof = None
    if prove and multiplier == "per_block" and len(plan) > 1:
        scalar_proof = multiplier_obstruction(A, B, C, D, sizes, nmeas, ncon, "scalar")
        if scalar_proof is not None:
            # a D-K iteration from the scalar optimum has no start either
            plan = [step for step in plan if step["multiplier"] != "scalar" and step["start"] != "scalar"]
    tried: list[dict[str, Any]] = []
    # the searches of the plan with the same prescaling share the LMI levels they
    # solved before any rescaling: a fresh Core is the same for each of them
    memos: dict[tuple, tuple[dict, dict]] = {}
    for k, step in enumerate(plan):
        try:
            K, CL, alpha, info = _solve_once(P, nmeas, ncon, structure, **step, **common, memos=memos,
                                             totals=totals)
        except SynthesisError as exc:
            tried.append({**step, "error": str(exc), "outcome": exc.outcome})
            continue
        info.update(search_attempt=k, search_attempts=tried + [{**step, "error": "", "outcome": "verified"}],
                    solve_counts=dict(totals["status"]), solver_retries=totals["retries"])
        if scalar_proof is not None:
            info["scalar_obstruction"] = scalar_proof.as_dict()
        info["times"]["total"] = time.perf_counter() - t_start
        return K, CL, alpha, info
    outcomes = {t["outcome"] for t in tried}
    outcome = next(o for o in ("not_verified", "solver_failure", "not_found") if o in outcomes or o == "not_found")
    skipped = (f"; the scalar-multiplier searches were skipped: {scalar_proof.describe()}"
               if scalar_proof is not None else "")
    raise SynthesisError(
        f"robust_hinfsyn_lmi: no certified controller after {len(tried)} multiplier searches "
        f"(outcome {outcome}): "
        + "; ".join(f"[{i + 1}] {_describe(t)}: {t['error']}" for i, t in enumerate(tried)) + skipped,
        outcome=outcome, solve_counts=dict(totals["status"]))


def robust_hinfsyn_lmi_data(A, B, C, D, nmeas: int, ncon: int,
                            blocks: UncertaintyStructure | Sequence[UncertaintyBlock], **options: Any
                            ) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], float, dict[str, Any]]:
    """:func:`robust_hinfsyn_lmi` on the matrices of the plant, without python-control.

    The same computation; the controller and the closed loop are returned as matrices.

    Parameters
    ----------
    A, B, C, D : array_like
        The generalized plant ``P`` of :func:`robust_hinfsyn_lmi`.
    nmeas, ncon, blocks, **options
        As in :func:`robust_hinfsyn_lmi`.

    Returns
    -------
    K : (A_K, B_K, C_K, D_K)
        Controller ``u = K y`` (positive feedback).
    CL : (A, B, C, D)
        Closed loop ``F_l(P, K)``.
    alpha : float
        As in :func:`robust_hinfsyn_lmi`.
    info : dict
        As in :func:`robust_hinfsyn_lmi` (``info["verified"]`` holds matrices).

    Raises
    ------
    SynthesisError, ValueError
        As :func:`robust_hinfsyn_lmi`.

    Examples
    --------

    >>> import numpy as np
    >>> from piezofgm.models.uncertainty import UncertaintyBlock
    >>> K, CL, alpha, info = robust_hinfsyn_lmi_data([[-1.0]], [[1.0, 1.0, 0.0]], [[0.6], [1.0], [1.0]],
    ...                                              np.zeros((3, 3)), 1, 1, [UncertaintyBlock("real", 1)])
    >>> round(alpha, 2), type(K).__name__
    (2.5, 'tuple')
    """
    return robust_hinfsyn_lmi((A, B, C, D), nmeas, ncon, blocks, **options)


def _search_outcome(stats: Mapping[str, Any]) -> str:
    """``solver_failure`` if a solve of the search failed or was rejected as
    inaccurate, else ``not_found``."""
    failed = stats.get("status", {}).get("solver_error", 0) + stats.get("inaccurate", {}).get("rejected", 0)
    return "solver_failure" if failed else "not_found"


def search_plan(multiplier: str, beta_range: float, beta_grid: int, *,
                fallback: bool = True) -> list[dict[str, Any]]:
    """The multiplier searches :func:`robust_hinfsyn_lmi` tries, in order.

    The configured search first: for ``per_block``, the D-K iteration started
    from the optimum of one scalar multiplier (its coarse grid, then the golden
    section), in the scalar search's prescaling. With ``fallback``, if it gives
    no certified controller: for ``per_block``, the D-K iteration from the
    internal scale of the per-block prescaling, then from the best point of a
    coarse scalar grid over the squared range, then one scalar multiplier on
    the configured grid; for both, one scalar multiplier on a wider and finer
    grid (range squared, one point per half decade at least).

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
        ``start`` (``scalar``: D-K from the scalar optimum; ``scale``: from the
        internal scale; ``grid``: from the coarse grid's best point) of each search.

    Examples
    --------
    >>> [(p["multiplier"], p["beta_range"], p["beta_grid"], p["start"]) for p in search_plan("per_block", 1e3, 5)]
    [('per_block', 1000.0, 5, 'scalar'), ('per_block', 1000.0, 5, 'scale'), ('per_block', 1000000.0, 25, 'grid'), ('scalar', 1000.0, 5, 'scale'), ('scalar', 1000000.0, 25, 'scale')]
    >>> len(search_plan("scalar", 1e3, 5)), len(search_plan("scalar", 1e3, 5, fallback=False))
    (2, 1)
    """
    wide = float(beta_range) ** 2
    wide_grid = max(int(beta_grid), int(math.ceil(4 * math.log10(wide))) + 1)
    first = "scalar" if multiplier == "per_block" else "scale"
    plan = [dict(multiplier=multiplier, beta_range=float(beta_range), beta_grid=int(beta_grid), start=first)]
    if not fallback:
        return plan
    if multiplier == "per_block":
        plan += [dict(multiplier="per_block", beta_range=float(beta_range), beta_grid=int(beta_grid), start="scale"),
                 dict(multiplier="per_block", beta_range=wide, beta_grid=wide_grid, start="grid"),
                 dict(multiplier="scalar", beta_range=float(beta_range), beta_grid=int(beta_grid), start="scale")]
    plan.append(dict(multiplier="scalar", beta_range=wide, beta_grid=wide_grid, start="scale"))
    return plan


def _describe(step: Mapping[str, Any]) -> str:
    start = {"grid": ", D-K from the grid's best point", "scalar": ", D-K from the scalar optimum"}.get(
        step["start"], "") if step["multiplier"] == "per_block" else ""
    return (f"{step['multiplier']} multiplier, beta in [1/{step['beta_range']:.3g}, {step['beta_range']:.3g}] "
            f"x internal scale on {step['beta_grid']} grid points{start}")


def _solve_once(P, nmeas, ncon, structure: UncertaintyStructure, *, multiplier: str, beta_range: float,
                beta_grid: int, start: str, beta, backoff, retry, tol, stability_margin, eps, rho_factor,
                beta_tol, dk_iterations, dk_rtol, n_vertices_max, n_samples, seed, solver, solver_options,
                memos: dict[tuple, tuple[dict, dict]] | None = None, totals: dict[str, Any] | None = None):
    """One multiplier search of :func:`robust_hinfsyn_lmi`, then the back-off and verification.

    ``memos`` maps a prescaling (its scale groups) to the levels and LMI values
    solved with a Core of that prescaling before any rescaling of its
    performance channels; a search of the same prescaling reuses them.
    ``totals`` receives the search's solves by status and its retries (also when
    it fails). A failure raises :class:`SynthesisError` with the search's outcome."""
    search_opts = dict(beta_range=beta_range, beta_tol=beta_tol, beta_grid=beta_grid,
                       dk_iterations=dk_iterations, dk_rtol=dk_rtol, start=start)
    t_start = time.perf_counter()
    sizes = list(structure.sizes)
    # With one multiplier for all blocks, the internal prescaling must be common to all
    # uncertainty channels so that the scalar multiplier stays scalar in the units of P;
    # per-block multipliers use one prescaling per block (better conditioned).
    # A D-K iteration started from the scalar optimum (start 'scalar') searches in the
    # scalar search's prescaling.
    common = multiplier == "scalar" or start == "scalar"
    scale_groups = ([sum(sizes)] if sizes else []) if common else sizes
    core = Core(P, nmeas, ncon, scale_groups, eps)
    memo = None if memos is None else memos.setdefault(tuple(scale_groups), ({}, {}))
    try:
        return _search_and_verify(core, P, structure, sizes, beta, multiplier, search_opts, backoff, retry,
                                  tol, stability_margin, rho_factor, n_vertices_max, n_samples, seed, solver,
                                  solver_options, memo, t_start)
    finally:
        if totals is not None:
            stats = core.lmi.stats
            for key, count in stats["status"].items():
                totals["status"][key] = totals["status"].get(key, 0) + count
            rejected = stats.get("inaccurate", {}).get("rejected", 0)
            if rejected:
                totals["status"]["inaccurate_rejected"] = totals["status"].get("inaccurate_rejected", 0) + rejected
            totals["retries"] += stats["retries"]


def _search_and_verify(core: Core, P, structure, sizes, beta, multiplier, search_opts, backoff, retry, tol,
                       stability_margin, rho_factor, n_vertices_max, n_samples, seed, solver, solver_options,
                       memo, t_start):
    """The body of :func:`_solve_once` on its Core."""
    search = MultiplierSearch(core, sizes, solver, solver_options, memo=memo)
    info: dict[str, Any] = {"times": {"scaling": core.t_scaling, "build": core.t_build}}
    t0 = time.perf_counter()
    try:
        log_b, a_opt = search.run(beta, multiplier, **search_opts)
    except SynthesisError as exc:
        raise SynthesisError(str(exc), outcome=_search_outcome(core.lmi.stats)) from exc
    info["times"]["beta_search"] = time.perf_counter() - t0
    info["times"]["build"] = core.t_build
    if not np.isfinite(a_opt):
        raise SynthesisError("robust_hinfsyn_lmi: the robust LMI is infeasible for the given multiplier(s)",
                             outcome=_search_outcome(core.lmi.stats))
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
        rebuilt = any("verification" in a or "conditioning" in a for a in attempts)
        raise SynthesisError(
            f"robust_hinfsyn_lmi: no verified controller after back-offs {sorted({a['backoff'] for a in attempts})}; "
            f"last failure: {failure} (LMI optimum {info['lmi_optimum']:.6g}, beta {info['beta']})",
            outcome="not_verified" if rebuilt else "solver_failure")
    record_backoff(info, rec)
    info.update(attempts=attempts, nominal_performance=rec["verification"]["nominal_performance"])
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
