"""Nominal H-infinity output-feedback synthesis by LMIs: :func:`hinfsyn_lmi`.

The conventions are those of :func:`control.hinfsyn` (the last ``nmeas``
outputs and ``ncon`` inputs of the generalized plant are the measurement and
the control; ``u = K y``, so that ``P.lft(K)`` is the closed loop).

The route: minimise the level of the bounded-real-lemma LMI on the scaled plant
(:mod:`piezofgm.synthesis.lmis`; a bisection on the feasibility LMI if the
minimisation fails), back off from the optimum, rebuild the controller and
verify it (:func:`piezofgm.synthesis.verification.verify_controller`).
Singular problems are, in addition, refined by a regularised two-Riccati
continuation (:mod:`piezofgm.synthesis.dgkf`) whose controllers go through the
same verification; the best verified controller of either route is returned.

References
----------
P. Gahinet and P. Apkarian, "A linear matrix inequality approach to
H-infinity control", Int. J. Robust Nonlinear Control 4 (1994) 421-448.
C. Scherer, P. Gahinet and M. Chilali, "Multiobjective output-feedback control
via LMI optimization", IEEE Trans. Automatic Control 42 (1997) 896-911.
"""

from __future__ import annotations

import math
import time
from typing import Any, Sequence

import numpy as np

from piezofgm.models.hinfnorm import hinf_norm_data
from piezofgm.synthesis import dgkf
from piezofgm.synthesis.checks import (
    SynthesisError,
    check_bool,
    check_common,
    check_float,
    check_int,
    solver_options as _solver_options,
)
from piezofgm.synthesis.lmis import Core, backoff_and_verify, record_backoff
from piezofgm.synthesis.verification import NormMeasure, VerifiedController, verify_controller

__all__ = ["hinfsyn_lmi", "hinfsyn_lmi_data"]

#: regularisation weights (normalised units) of the Riccati refinement of singular problems
_REFINEMENT_EPS = tuple(10.0 ** (-k / 2.0) for k in range(4, 17))


def hinfsyn_lmi(
    P: control.StateSpace,
    nmeas: int,
    ncon: int,
    *,
    backoff: float = 1.005,
    retry_backoffs: Sequence[float] = (1.01, 1.02, 1.05, 1.1),
    tol: float = 0.02,
    stability_margin: float = 1e-3,
    eps: float = 1e-8,
    rho_factor: float = 3.0,
    refine_steps: int = 6,
    regularize: float = 0.0,
    singular_refinement: bool = True,
    solver: str = "CLARABEL",
    solver_options: dict[str, Any] | None = None,
) -> tuple[control.StateSpace, control.StateSpace, float, dict[str, Any]]:
    """H-infinity optimal output-feedback controller by LMIs, verified a posteriori.

    Parameters
    ----------
    P : control.StateSpace
        Continuous-time generalized plant. Inputs ``[w; u]``, outputs ``[z; y]``;
        the last ``ncon`` inputs are the control ``u`` and the last ``nmeas``
        outputs the measurement ``y``. ``D12 = 0``, ``D21 = 0`` (singular
        problems) and ``D22 != 0`` are allowed. (Its matrices: :func:`hinfsyn_lmi_data`.)
    nmeas : int
        Number of measurements (last outputs of ``P``).
    ncon : int
        Number of control inputs (last inputs of ``P``).
    backoff : float, optional
        The controller is computed at the level ``backoff * gamma_lmi`` above the
        LMI optimum ``gamma_lmi`` (default 1.005), where the conditioning of the
        coupling ``[[X, I], [I, Y]]`` is maximised.
    retry_backoffs : sequence of float, optional
        Larger back-off factors tried in turn if the verification fails
        (default ``(1.01, 1.02, 1.05, 1.1)``).
    tol : float, optional
        Verification tolerance: the achieved closed-loop norm must be at most
        ``(1 + tol) * level`` (default 0.02).
    stability_margin : float, optional
        The closed-loop spectral abscissa must be below ``-stability_margin *
        d_min``, where ``d_min`` is the decay rate of the slowest stable plant
        mode (default 1e-3).
    eps : float, optional
        Strictness margin of the LMIs in scaled units (default 1e-8).
    rho_factor : float, optional
        Back-off step: the smallest ``rho_min`` with ``X, Y <= rho_min I`` at the
        level is computed, then ``t`` is maximised in ``[[X, I], [I, Y]] >= t I``
        with ``X, Y <= rho_factor * rho_min I`` (default 3). If that fails, any
        strictly feasible point at the level is used.
    refine_steps : int, optional
        If the minimisation of the level ends with a status other than
        ``'optimal'``, the optimum is refined by this many bisection steps on
        ``[gamma_lmi / 1.1, gamma_lmi]`` with the feasibility LMI (default 6; 0
        disables).
    regularize : float, optional
        If positive, the LMI is solved for the plant augmented with the outputs
        ``r u`` and the inputs ``r w_r`` entering ``y`` (scaled units), which bounds
        the controller gain of singular problems; the achieved norm on ``P`` is
        still verified (default 0: no regularisation).
    singular_refinement : bool, optional
        For singular problems (``D12`` or ``D21`` rank deficient in scaled
        units), also run a regularised two-Riccati continuation
        (:mod:`piezofgm.synthesis.dgkf`): the infimum of such problems is approached only by
        controllers of unbounded gain, and the LMI becomes too ill-conditioned
        for the interior-point solver several per cent above it. The central
        controllers of the regularised problems for ``eps`` = 1e-2 ... 1e-8
        (normalised units) are verified on ``P`` exactly like the LMI
        controller, and the best verified controller of either route is
        returned (default True). Without effect on regular problems.
    solver : str, optional
        cvxpy solver name (default ``'CLARABEL'``).
    solver_options : dict, optional
        Keyword arguments passed to ``cvxpy.Problem.solve`` (Clarabel runs with
        ``max_threads=1`` unless given).

    Returns
    -------
    K : control.StateSpace
        Controller, ``u = K y`` (positive feedback, as :func:`control.hinfsyn`).
    CL : control.StateSpace
        Closed loop ``P.lft(K)`` from ``w`` to ``z``.
    gamma : float
        Achieved closed-loop H-infinity norm, computed on ``CL`` by
        :func:`piezofgm.models.hinfnorm.hinf_norm` (not the LMI value).
    info : dict
        ``lmi_optimum`` (LMI optimum in the units of ``P``), ``level`` (level
        synthesised), ``backoff`` (factor used), ``solver_status`` and
        ``backoff_status``, ``solver_retries`` (solver failures retried with
        :data:`piezofgm.synthesis.checks.CLARABEL_RETRY`), ``conditioning`` (scaling, ``I - X Y``, ``N``, ``M``,
        ``X``, ``Y``, ``I + Dk D22``), ``times`` (seconds per step),
        ``verification`` (``stable``, ``spectral_abscissa``,
        ``stability_margin``, ``achieved_norm``, ``omega_peak``, ``ratio``,
        ``passed``) and ``attempts`` (one record per back-off tried).
        ``method`` is ``'lmi'``, ``'lmi+riccati_refinement'`` (the refinement
        improved on the LMI controller) or ``'riccati_refinement'`` (the LMI
        route failed, ``lmi_failure`` says why); with a refinement ``level`` is
        ``backoff`` times the regularised optimum ``riccati_optimum`` at the
        weight ``regularization``, ``conditioning`` is that of the Riccati
        controller (``lmi_conditioning`` keeps the LMI's), and ``refinement``
        lists one record per weight tried. ``verified`` is the returned
        controller as a :class:`~piezofgm.synthesis.VerifiedController`
        (``K``, ``closed_loop``, ``level``, ``achieved`` = ``gamma``).

    Raises
    ------
    TypeError, ValueError
        For invalid arguments (the message names the argument).
    SynthesisError
        If the LMI is infeasible, the solver fails, or no back-off gives a
        controller that passes the verification.

    Notes
    -----
    The plant is scaled before solving (frequency scaling, diagonal state
    balancing, free scaling of ``u`` and ``y``, uniform scaling of ``w`` and
    ``z`` undone on the norm). The LMI is the bounded-real lemma after the
    change of variables of Gahinet & Apkarian / Scherer et al.; the controller
    is rebuilt from ``N M^T = I - X Y`` (SVD). The level minimisation bounds
    the Lyapunov variables (:data:`~piezofgm.synthesis.lmis.LYAPUNOV_BOUND`).
    A level from a solve flagged ``optimal_inaccurate`` is used only if its LMI
    holds strictly at the returned values; a back-off solution so flagged only
    through the verified controller. ``info["solve_counts"]`` counts the solves
    by final status.

    On 25 generated doubly singular beam-like plants the LMI route alone ends
    0.5-17 % above the exact (Nevanlinna-Pick) infimum, with the refinement
    within 1.4 % of it (``benchmarks/bench_synthesis.py``).

    Examples
    --------
    Normalised coprime-factor robust stabilisation of ``G = 1/(s - 1)``, whose
    optimum is ``sqrt(4 + 2 sqrt 2) = 2.613...`` (McFarlane & Glover):

    >>> import control, numpy as np
    >>> from piezofgm.synthesis import hinfsyn_lmi
    >>> P = control.ss([[1.0]], [[0.0, 1.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    >>> K, CL, gamma, info = hinfsyn_lmi(P, 1, 1)
    >>> bool(2.613 < gamma < 1.02 * 2.6131), info["verification"]["passed"]
    (True, True)
    """
    backoff, retry, tol, stability_margin, eps = check_common(
        backoff, retry_backoffs, tol, stability_margin, eps
    )
    rho_factor = check_float(rho_factor, "rho_factor", low=1.0, low_open=False)
    refine_steps = check_int(refine_steps, "refine_steps", low=0)
    regularize = check_float(regularize, "regularize", low=0.0, low_open=False, high=1.0)
    check_bool(singular_refinement, "singular_refinement")
    solver_options = _solver_options(solver, solver_options)
    t_start = time.perf_counter()
    core = Core(P, nmeas, ncon, [], eps, regularize)
    info: dict[str, Any] = {"times": {"scaling": core.t_scaling, "build": core.t_build}, "method": "lmi"}
    margin = stability_margin * core.slow
    best, lmi_failure = None, None
    try:
        best = _lmi_route(core, P, info, (backoff,) + retry, tol, margin, rho_factor, refine_steps, solver,
                          solver_options)
    except SynthesisError as exc:
        lmi_failure = str(exc)
    sides = _singular_sides(core.scaled)
    if singular_refinement and any(sides):
        best = _refine_singular(core, P, info, best, sides, backoff, retry, tol, margin)
    counts = dict(core.lmi.stats["status"])
    rejected = core.lmi.stats.get("inaccurate", {}).get("rejected", 0)
    if rejected:
        counts["inaccurate_rejected"] = rejected
    if best is None:
        failed = counts.get("solver_error", 0) + rejected
        raise SynthesisError(lmi_failure or "hinfsyn_lmi: no verified controller",
                             outcome="solver_failure" if failed else "not_verified", solve_counts=counts)
    if lmi_failure is not None:
        info["lmi_failure"] = lmi_failure
    info["solver_retries"] = core.lmi.stats["retries"]
    info["solve_counts"] = counts
    info["times"]["total"] = time.perf_counter() - t_start
    return best.result(info)


def hinfsyn_lmi_data(A, B, C, D, nmeas: int, ncon: int, **options: Any
                     ) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], float, dict[str, Any]]:
    """:func:`hinfsyn_lmi` on the matrices of the plant, without python-control.

    The same computation (the same LMIs, levels and verification); the
    controller and the closed loop are returned as matrices.

    Parameters
    ----------
    A, B, C, D : array_like
        The generalized plant ``P`` of :func:`hinfsyn_lmi`.
    nmeas, ncon : int
        Number of measurements (last outputs) and controls (last inputs).
    **options
        The keyword options of :func:`hinfsyn_lmi`.

    Returns
    -------
    K : (A_K, B_K, C_K, D_K)
        Controller ``u = K y`` (positive feedback).
    CL : (A, B, C, D)
        Closed loop ``F_l(P, K)`` from ``w`` to ``z``.
    gamma : float
        As in :func:`hinfsyn_lmi`.
    info : dict
        As in :func:`hinfsyn_lmi` (``info["verified"]`` holds matrices).

    Raises
    ------
    SynthesisError, ValueError
        As :func:`hinfsyn_lmi`.

    Examples
    --------
    The problem of :func:`hinfsyn_lmi`'s example:

    >>> import numpy as np
    >>> K, CL, gamma, info = hinfsyn_lmi_data([[1.0]], [[0.0, 1.0, 1.0]], [[1.0], [0.0], [1.0]],
    ...                                       [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]], 1, 1)
    >>> bool(2.613 < gamma < 1.02 * 2.6131), [M.shape for M in K]
    (True, [(1, 1), (1, 1), (1, 1), (1, 1)])
    """
    return hinfsyn_lmi((A, B, C, D), nmeas, ncon, **options)


def _minimise_level(core: Core, info: dict[str, Any], refine_steps: int, solver: str,
                    solver_options: dict[str, Any]) -> float:
    """Smallest level of the LMI (scaled units): minimisation, bisection fallback,
    rescaling of the performance channels, bisection refinement of an inaccurate
    optimum. Fills ``info``; raises SynthesisError."""
    lmi = core.lmi
    status, dt = lmi.solve(lmi.prob_min, solver, solver_options)
    info["times"]["solve_min"] = dt
    info["solver_status"] = status
    if not lmi.solved(status, "g", prob=lmi.prob_min):
        # fall back to a bisection on the level with the (better conditioned)
        # feasibility problem
        t0 = time.perf_counter()
        g_bis, n_solves = _bisect_level(core, solver, solver_options)
        info["times"]["bisection"] = time.perf_counter() - t0
        info["bisection_solves"] = n_solves
        if g_bis is None:
            raise SynthesisError(
                f"hinfsyn_lmi: the H-infinity LMI could not be solved (solver status {status!r}; "
                f"the bisection fallback found no feasible level either)"
            )
        info["solver_status"] = f"{status} -> bisection"
        lmi.vars["g"].value = g_bis
    g_opt = float(lmi.vars["g"].value)
    if core.rescale_performance(g_opt):
        lmi = core.lmi
        status, dt = lmi.solve(lmi.prob_min, solver, solver_options)
        info["times"]["solve_min"] += dt
        info["solver_status"] = status
        info["rescaled"] = True
        if not lmi.solved(status, "g", prob=lmi.prob_min):
            raise SynthesisError(
                f"hinfsyn_lmi: the rescaled H-infinity LMI could not be solved (solver status {status!r})"
            )
        g_opt = float(lmi.vars["g"].value)
    info["times"]["build"] = core.t_build
    if info["solver_status"] != "optimal" and refine_steps:
        # An inaccurate minimisation (typical of singular problems, whose infimum is
        # approached with unbounded X, Y) overestimates the optimum: refine it by
        # bisection with the feasibility LMI (the controller is verified in any case).
        t0 = time.perf_counter()
        hi = _feasible_bisection(lmi, g_opt / 1.1, g_opt, refine_steps, solver, solver_options)
        info["times"]["refine"] = time.perf_counter() - t0
        info["refined_from"] = g_opt / core.perf_factor
        g_opt = hi
    return g_opt


def _feasible_bisection(lmi, lo: float, hi: float, steps: int, solver: str, solver_options: dict) -> float:
    """``steps`` geometric bisection steps on ``[lo, hi]`` with the feasibility LMI;
    returns the feasible end."""
    for _ in range(steps):
        mid = math.sqrt(lo * hi)
        lmi.p_level.value = mid
        st, _ = lmi.solve(lmi.prob_feas, solver, solver_options)
        if lmi.solved(st, prob=lmi.prob_feas):
            hi = mid
        else:
            lo = mid
    return hi


def _bisect_level(core: Core, solver: str, solver_options: dict, rtol: float = 1e-3,
                  max_solves: int = 40) -> tuple[float | None, int]:
    """Smallest feasible level (scaled units) by bisection on the feasibility LMI."""
    lmi = core.lmi
    n_solves = 0

    def feasible(level):
        nonlocal n_solves
        n_solves += 1
        lmi.p_level.value = float(level)
        status, _ = lmi.solve(lmi.prob_feas, solver, solver_options)
        return lmi.solved(status, prob=lmi.prob_feas)

    hi = 1.0
    A, B, C, D = core.scaled[0], core.scaled[1], core.scaled[3], core.scaled[5]
    if np.max(np.linalg.eigvals(A).real) < 0:
        hi = 1.1 * max(hinf_norm_data(A, B, C, D)[0], 1e-12)
    while not feasible(hi):
        hi *= 10.0
        if n_solves > 8:
            return None, n_solves
    lo = hi / 1e6
    while hi / lo - 1.0 > rtol and n_solves < max_solves:
        mid = math.sqrt(lo * hi)
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    return hi, n_solves


def _lmi_route(core: Core, P, info: dict[str, Any], backoffs: tuple[float, ...], tol: float, margin: float,
               rho_factor: float, refine_steps: int, solver: str, solver_options: dict) -> VerifiedController:
    """The LMI route of :func:`hinfsyn_lmi`: minimise the level, back off, rebuild and
    verify. Fills ``info``; raises SynthesisError."""
    g_opt = _minimise_level(core, info, refine_steps, solver, solver_options)
    info["lmi_optimum"] = g_opt / core.perf_factor
    info["conditioning"] = {"scaling": core.scaling.condition()}
    attempts: list[dict[str, Any]] = []
    info["attempts"] = attempts
    verified, rec, failure = backoff_and_verify(core, P, g_opt, backoffs, rho_factor, solver, solver_options,
                                                tol=tol, margin=margin, measure=NormMeasure(), attempts=attempts)
    if verified is None:
        raise SynthesisError(
            f"hinfsyn_lmi: no verified controller after back-offs {[a['backoff'] for a in attempts]}; "
            f"last failure: {failure} (LMI optimum {info['lmi_optimum']:.6g}, solver status "
            f"{info['solver_status']!r})"
        )
    record_backoff(info, rec)
    return verified


def _singular_sides(data, rel: float = 1e-3) -> tuple[bool, bool]:
    """(control side, measurement side) singular: ``D12`` not of full column rank or
    ``D21`` not of full row rank, up to ``rel`` times the size of ``[C1, D12]`` and
    ``[B1; D21]`` in scaled units."""
    A, B1, B2, C1, C2, D11, D12, D21 = data

    def weak(M, need, ref):
        s = np.linalg.svd(M, compute_uv=False) if M.size else np.zeros(0)
        return bool(s.size < need or s[need - 1] <= rel * max(ref, 1e-300))

    ref12 = float(np.linalg.norm(np.hstack([C1, D12]), 2))
    ref21 = float(np.linalg.norm(np.vstack([B1, D21]), 2))
    return weak(D12, D12.shape[1], ref12), weak(D21, D21.shape[0], ref21)


def _refine_singular(core: Core, P, info: dict[str, Any], best: VerifiedController | None,
                     sides: tuple[bool, bool], backoff: float, retry: tuple[float, ...], tol: float,
                     margin: float) -> VerifiedController | None:
    """Run the Riccati refinement; if it beats ``best`` (the LMI route's controller),
    record it in ``info`` and return it."""
    t0 = time.perf_counter()
    lmi_ok = best is not None
    start_level = info.get("level", math.nan) * core.perf_factor if lmi_ok else math.nan
    ric = _singular_refinement(core, P, sides, start_level, backoff, retry, tol, margin)
    info["times"]["refinement"] = time.perf_counter() - t0
    info["refinement"] = ric["records"]
    if ric.get("skipped"):
        info["refinement_skipped"] = ric["skipped"]
    if ric["best"] is None or (best is not None and not ric["best"][0].achieved < best.achieved):
        return best
    verified, rec = ric["best"]
    info.update(
        method="lmi+riccati_refinement" if lmi_ok else "riccati_refinement",
        level=rec["level"],
        backoff=rec["backoff"],
        backoff_step="riccati_central",
        backoff_status="n/a",
        verification=rec["verification"],
        regularization=rec["eps"],
        riccati_optimum=rec["gamma_opt"],
    )
    if "conditioning" in info:
        info["lmi_conditioning"] = info["conditioning"]
    info["conditioning"] = {"scaling": core.scaling.condition(), **rec["conditioning"]}
    return verified


def _riccati_conditioning(at: dgkf.RiccatiSolution, cond_d22: float) -> dict[str, float]:
    return {"cond_I_plus_Dk_D22": cond_d22, "cond_X": float(np.linalg.cond(at.X)),
            "cond_Y": float(np.linalg.cond(at.Y)),
            "cond_I_minus_YX_over_gamma2": float(np.linalg.cond(
                np.eye(at.X.shape[0]) - at.Y @ at.X / at.gamma**2))}


def _verify_central(core: Core, P, d, sol: dgkf.RiccatiSolution, scales, backoffs, to_orig: float,
                    tol: float, margin: float, rec: dict[str, Any]):
    """The central controllers of one regularised problem at the back-off levels,
    verified on ``P`` until one passes; returns ``(VerifiedController, record)`` or None."""
    su, sy = scales
    for bk in backoffs:
        level_n = bk * sol.gamma
        at = dgkf.riccati_solutions(d, level_n)
        if at is None:
            continue
        level = level_n * to_orig
        rec.pop("verification", None)
        try:
            Ak, Bk, Ck, Dk = dgkf.central_controller(d, at)
            Bk, Ck, Dk = Bk * sy[None, :], su[:, None] * Ck, su[:, None] * Dk * sy[None, :]
            K_data, cond_d22 = core.unscale_controller(Ak, Bk, Ck, Dk)
        except (np.linalg.LinAlgError, SynthesisError) as exc:
            rec["failure"] = f"controller at level {level:.6g}: {exc}"
            continue
        verified = verify_controller(P, K_data, core.nmeas, core.ncon, level, tol=tol, margin=margin, rec=rec)
        rec.update(backoff=bk, level=level, passed=verified is not None,
                   achieved=rec["verification"]["achieved_norm"] if "verification" in rec else math.nan)
        if verified is not None:
            return verified, {**rec, "conditioning": _riccati_conditioning(at, cond_d22)}
    return None


def _singular_refinement(core: Core, P, sides: tuple[bool, bool], start_level: float, backoff: float,
                         retry: tuple[float, ...], tol: float, margin: float) -> dict[str, Any]:
    """Regularised two-Riccati continuation for singular problems.

    The scaled plant is balanced and normalised (:func:`piezofgm.synthesis.dgkf.normalize`);
    for ``eps`` = 1e-2, 10^-2.5, ... the regular problem
    :func:`piezofgm.synthesis.dgkf.regularize` is solved by a level bisection on the DGKF
    conditions; its central controller at ``backoff * gamma(eps)`` (then at the
    retry factors) is mapped back to the units of ``P`` and verified on ``P`` like
    the LMI controller. The continuation stops after two weights in a row that do
    not lower ``gamma(eps)`` by 0.1 % (rounding errors take over as ``eps -> 0``).
    Returns the best verified controller (with its record) and one record per ``eps``.
    """
    data, su, sy, nf = dgkf.normalize(dgkf.balance(core.scaled))
    out: dict[str, Any] = {"best": None, "records": []}
    if np.any(data[5]):
        out["skipped"] = "D11 != 0 (the DGKF formulas used need D11 = 0)"
        return out
    to_orig = 1.0 / (nf * core.perf_factor)
    hi = start_level * nf if np.isfinite(start_level) and start_level > 0 else 1.0
    best_gamma = math.inf
    misses = 0
    for eps_r in _REFINEMENT_EPS:
        d = dgkf.regularize(data, eps_r, *sides)
        rec: dict[str, Any] = {"eps": eps_r}
        out["records"].append(rec)
        try:
            sol = dgkf.optimal_level(d, hi)
        except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - defensive
            sol, rec["failure"] = None, f"Riccati bisection failed: {exc}"
        if sol is None:
            rec.setdefault("failure", "no level with solvable Riccati equations")
            misses += 1
            if misses >= 2:
                break
            continue
        rec["gamma_opt"] = sol.gamma * to_orig
        cand = _verify_central(core, P, d, sol, (su, sy), (backoff,) + retry, to_orig, tol, margin, rec)
        if cand is not None and (out["best"] is None or cand[0].achieved < out["best"][0].achieved):
            out["best"] = cand
        if rec.get("passed") and sol.gamma < (1.0 - 1e-3) * best_gamma:
            best_gamma = sol.gamma
            hi = sol.gamma
            misses = 0
        else:
            misses += 1
            if misses >= 2:
                break
    return out
