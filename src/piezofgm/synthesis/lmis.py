"""The bounded-real-lemma synthesis LMI, its scaled problem data and the
controller reconstruction.

Internal module of :mod:`piezofgm.synthesis`. :class:`Core` holds the scaled
plant shared by the nominal and the robust synthesis; :class:`LMIProblem` the
cvxpy problems in the variables of the linearising change of variables
(Gahinet & Apkarian 1994; Scherer, Gahinet & Chilali 1997);
:func:`reconstruct` rebuilds the controller from ``N M^T = I - X Y``; and
:func:`backoff_candidates` yields the well-conditioned LMI solutions at a level
above the optimum, from which :func:`backoff_and_verify` rebuilds the controllers
and verifies them (the back-off of the nominal and the robust route).
"""

from __future__ import annotations

import math
import time
from typing import Any, Iterator, Sequence

import numpy as np

from piezofgm.synthesis import dgkf
from piezofgm.synthesis.checks import CLARABEL_RETRY, SOLVED, SynthesisError, plant_data
from piezofgm.synthesis.scaling import balance_controller, compute_scaling, pow2
from piezofgm.synthesis.verification import verify_controller

__all__ = ["LYAPUNOV_BOUND", "Core", "LMIProblem", "backoff_and_verify", "backoff_candidates", "count_status",
           "reconstruct", "record_backoff", "solve_problem", "strictly_feasible"]

#: Bound on the Lyapunov variables of the level minimisation and of the
#: feasibility fallback, ``X, Y <= LYAPUNOV_BOUND * I`` (units of the scaled
#: plant, whose entries are of order one). Without it the minimisation of a
#: nearly singular problem (a small effort weight, a lightly damped mode under
#: frequency uncertainty) drives ``X`` and ``Y`` towards infinity, where the
#: interior-point iterations lose accuracy (condition numbers of 1e8 and
#: "inaccurate" optima). With it the feasible set is compact and the optimum is
#: attained; the level found is that of a storage function of bounded size, an
#: upper bound of the infimum, from which the back-off starts.
LYAPUNOV_BOUND = 1e4


def count_status(stats: dict[str, Any] | None, status: str) -> None:
    """Count one solve's status in ``stats["status"]`` (solver failures as ``'solver_error'``)."""
    if stats is None:
        return
    key = "solver_error" if status.startswith("solver_error") else status
    counts = stats.setdefault("status", {})
    counts[key] = counts.get(key, 0) + 1


def strictly_feasible(prob, eps: float) -> bool:
    """Whether the values of a solved problem satisfy every constraint, the strict
    LMIs (``>> eps I``, ``<< -eps I``) with a margin left (violation below ``eps``).

    The check an ``optimal_inaccurate`` solution must pass before its level is used:
    an LMI that holds strictly at the values certifies the level whatever the
    solver's accuracy.
    """
    try:
        for c in prob.constraints:
            r = c.residual
            if r is None:
                return False
            if not np.all(np.isfinite(r)) or float(np.max(r)) >= eps:
                return False
    except (ValueError, TypeError, np.linalg.LinAlgError):
        return False
    return True


def solve_problem(prob, solver: str, solver_options: dict[str, Any], stats: dict[str, int] | None = None) -> str:
    """Solve a cvxpy problem and return its status, ``'solver_error: ...'`` if the solver failed.

    Never raises. A Clarabel failure is retried once with
    :data:`~piezofgm.synthesis.checks.CLARABEL_RETRY` (an option the caller
    set is raised tenfold instead); the status is the retry's.

    Parameters
    ----------
    prob : cvxpy.Problem
    solver : str
        cvxpy solver name.
    solver_options : dict
        Keyword arguments of :meth:`cvxpy.Problem.solve`.
    stats : dict, optional
        Counts the retries in ``stats["retries"]`` and the final statuses in
        ``stats["status"]`` (:func:`count_status`).

    Returns
    -------
    str
        ``prob.status`` (e.g. ``'optimal'``, ``'infeasible'``), or ``'solver_error: <message>'``.
    """
    import cvxpy as cp

    def attempt(options):
        try:
            prob.solve(solver=solver, **options)
            return prob.status
        except cp.error.SolverError as exc:
            return f"solver_error: {exc}"
        except Exception as exc:  # pragma: no cover - unexpected failure inside the solver
            return f"solver_error: {type(exc).__name__}: {exc}"

    status = attempt(solver_options)
    # the retry's settings; a setting the caller chose already is raised tenfold instead
    retry = {k: (10.0 * float(solver_options[k]) if k in solver_options else v) for k, v in CLARABEL_RETRY.items()}
    if status.startswith("solver_error") and str(solver).upper() == "CLARABEL":
        status = attempt({**solver_options, **retry})
        if stats is not None:
            stats["retries"] = stats.get("retries", 0) + 1
    count_status(stats, status)
    return status


class LMIProblem:
    """Scaled bounded-real-lemma synthesis LMI in the variables of the linearising
    change of variables.

    Closed-loop inputs w (first ``nu_w`` uncertainty channels with weight
    ``beta``, then the performance inputs with weight ``g``) and outputs z (first
    ``nu_z`` uncertainty channels with weight ``1/beta``, then the performance
    outputs with weight ``g``)::

        [ He(P Acl)   P Bcl   Ccl^T ]
        [ Bcl^T P    -R       Dcl^T ]  <  0,   R = diag(beta, g I),  S = diag(1/beta, g I)
        [ Ccl         Dcl    -S     ]

    certifies V' + z^T S^-1 z - w^T R w < 0.

    Problems: ``prob_min`` (minimise the level ``g`` with ``X, Y <=``
    :data:`LYAPUNOV_BOUND` ``I``), and at the fixed level ``p_level``:
    ``prob_rho`` (smallest common bound ``r`` on ``X`` and ``Y``), ``prob_back``
    (best-conditioned coupling ``t`` with ``X, Y <= p_rho I``) and ``prob_feas``
    (any strictly feasible point with ``X, Y <=`` :data:`LYAPUNOV_BOUND` ``I``).
    """

    def __init__(self, A, B1, B2, C1, C2, D11, D12, D21, n_unc: int, eps: float):
        import cvxpy as cp

        self.cp = cp
        self.stats: dict[str, Any] = {"retries": 0, "status": {}}  # retries and statuses (solve_problem)
        self.eps = float(eps)
        n = A.shape[0]
        nw, nz = B1.shape[1], C1.shape[0]
        nu, ny = B2.shape[1], C2.shape[0]
        self.dims = (n, nw, nz, nu, ny, n_unc)
        self.data = (A, B1, B2, C1, C2, D11, D12, D21)
        X = cp.Variable((n, n), symmetric=True)
        Y = cp.Variable((n, n), symmetric=True)
        Ah = cp.Variable((n, n))
        Bh = cp.Variable((n, ny))
        Ch = cp.Variable((nu, n))
        Dh = cp.Variable((nu, ny))
        g = cp.Variable(nonneg=True)
        self.vars = dict(X=X, Y=Y, Ah=Ah, Bh=Bh, Ch=Ch, Dh=Dh, g=g)
        self.p_beta = cp.Parameter(n_unc, nonneg=True, value=np.ones(n_unc)) if n_unc else None
        self.p_ibeta = cp.Parameter(n_unc, nonneg=True, value=np.ones(n_unc)) if n_unc else None
        self.p_level = cp.Parameter(nonneg=True, value=1.0)
        self.p_rho = cp.Parameter(nonneg=True, value=1.0)
        t = cp.Variable()
        self.t = t
        eye_n = np.eye(n)
        size = 2 * n + nw + nz
        coup = cp.bmat([[X, eye_n], [eye_n, Y]])
        coup = 0.5 * (coup + coup.T)
        bound = [X << LYAPUNOV_BOUND * eye_n, Y << LYAPUNOV_BOUND * eye_n]
        self.prob_min = cp.Problem(
            cp.Minimize(g),
            [self._brl(g) << -eps * np.eye(size), coup >> eps * np.eye(2 * n), *bound],
        )
        r = cp.Variable(nonneg=True)
        self.r = r
        lmi_level = self._brl(self.p_level) << -eps * np.eye(size)
        # back-off step 1: smallest common bound on X and Y at the level
        self.prob_rho = cp.Problem(
            cp.Minimize(r), [lmi_level, coup >> eps * np.eye(2 * n), X << r * eye_n, Y << r * eye_n]
        )
        # back-off step 2: best-conditioned coupling with X, Y <= rho I
        self.prob_back = cp.Problem(
            cp.Maximize(t),
            [lmi_level, coup >> t * np.eye(2 * n), X << self.p_rho * eye_n, Y << self.p_rho * eye_n],
        )
        # fallback: any strictly feasible point at the level
        self.prob_feas = cp.Problem(cp.Minimize(0), [lmi_level, coup >> eps * np.eye(2 * n), *bound])

    def _brl(self, gexpr):
        """The (symmetrised) bounded-real-lemma matrix at the level ``gexpr``."""
        cp = self.cp
        A, B1, B2, C1, C2, D11, D12, D21 = self.data
        n, nw, nz, _, _, n_unc = self.dims
        X, Y, Ah, Bh, Ch, Dh = (self.vars[k] for k in ("X", "Y", "Ah", "Bh", "Ch", "Dh"))
        M11 = A @ Y + Y @ A.T + B2 @ Ch + (B2 @ Ch).T
        M21 = Ah + (A + B2 @ Dh @ C2).T
        M22 = X @ A + A.T @ X + Bh @ C2 + (Bh @ C2).T
        M31 = (B1 + B2 @ Dh @ D21).T
        M32 = (X @ B1 + Bh @ D21).T
        M41 = C1 @ Y + D12 @ Ch
        M42 = C1 + D12 @ Dh @ C2
        M43 = D11 + D12 @ Dh @ D21
        if n_unc:
            R = cp.diag(cp.hstack([self.p_beta, gexpr * np.ones(nw - n_unc)]))
            S = cp.diag(cp.hstack([self.p_ibeta, gexpr * np.ones(nz - n_unc)]))
        else:
            R = gexpr * np.eye(nw)
            S = gexpr * np.eye(nz)
        M = cp.bmat(
            [
                [M11, M21.T, M31.T, M41.T],
                [M21, M22, M32.T, M42.T],
                [M31, M32, -R, M43.T],
                [M41, M42, M43, -S],
            ]
        )
        return 0.5 * (M + M.T)

    def set_beta(self, beta_per_channel) -> None:
        """Set the multipliers of the uncertainty channels (scaled units)."""
        if self.p_beta is not None:
            self.p_beta.value = np.asarray(beta_per_channel, float)
            self.p_ibeta.value = 1.0 / np.asarray(beta_per_channel, float)

    def solve(self, prob, solver: str, solver_options: dict[str, Any]) -> tuple[str, float]:
        """Solve one of the problems (:func:`solve_problem`); returns ``(status, seconds)`` (never raises)."""
        t0 = time.perf_counter()
        status = solve_problem(prob, solver, solver_options, self.stats)
        return status, time.perf_counter() - t0

    def solved(self, status: str, var: str = "X", prob=None) -> bool:
        """True if ``status`` is usable and the variable ``var`` has a value.

        An ``optimal_inaccurate`` solution is usable only if ``prob`` is given and
        its values satisfy every constraint strictly (:func:`strictly_feasible`).
        """
        if status not in SOLVED or self.vars[var].value is None:
            return False
        if status == "optimal":
            return True
        ok = prob is not None and strictly_feasible(prob, self.eps)
        self.stats.setdefault("inaccurate", {"checked": 0, "rejected": 0})["checked" if ok else "rejected"] += 1
        return ok

    def values(self) -> dict[str, np.ndarray | None]:
        """Current values of the LMI variables (copies)."""
        return {k: (None if x.value is None else np.array(x.value, dtype=float)) for k, x in self.vars.items()}


def reconstruct(data, v) -> tuple[tuple[np.ndarray, ...], dict[str, float]]:
    """Controller (Ak, Bk, Ck, Dk) of the scaled plant from the LMI variables
    (Scherer, Gahinet & Chilali 1997; Eq. 45 of Xu, Li & Guo 2018), and the
    condition numbers of the factorisation."""
    A, B1, B2, C1, C2, D11, D12, D21 = data
    X, Y, Ah, Bh, Ch, Dh = (v[k] for k in ("X", "Y", "Ah", "Bh", "Ch", "Dh"))
    X = 0.5 * (X + X.T)
    Y = 0.5 * (Y + Y.T)
    E = np.eye(A.shape[0]) - X @ Y
    U, s, Vt = np.linalg.svd(E)
    if s.min() <= 0 or not np.all(np.isfinite(s)):
        raise SynthesisError("I - X Y is singular; the controller cannot be reconstructed")
    cond_E = float(s.max() / s.min())
    N = U * np.sqrt(s)[None, :]  # N M^T = I - X Y
    M = Vt.T * np.sqrt(s)[None, :]
    Dk = Dh
    Ck = np.linalg.solve(M, (Ch - Dk @ C2 @ Y).T).T
    Bk = np.linalg.solve(N, Bh - X @ B2 @ Dk)
    rhs = Ah - N @ Bk @ C2 @ Y - X @ B2 @ Ck @ M.T - X @ (A + B2 @ Dk @ C2) @ Y
    Ak = np.linalg.solve(M, np.linalg.solve(N, rhs).T).T
    cond_N = float(np.linalg.cond(N))
    cond_M = float(np.linalg.cond(M))
    return (Ak, Bk, Ck, Dk), {"cond_I_minus_XY": cond_E, "cond_N": cond_N, "cond_M": cond_M,
                              "cond_X": float(np.linalg.cond(X)), "cond_Y": float(np.linalg.cond(Y))}


def _remove_d22(Ak, Bk, Ck, Dk, D22):
    """Controller for the plant with feedthrough D22 from the one designed with D22 = 0:
    K = K0 (I + D22 K0)^-1."""
    if not np.any(D22):
        return Ak, Bk, Ck, Dk, 1.0
    E = np.eye(Dk.shape[0]) + Dk @ D22
    cond = float(np.linalg.cond(E))
    if not np.isfinite(cond) or cond > 1e12:
        raise SynthesisError(
            "the loop with the feedthrough D22 of P is ill-posed (I + Dk D22 is singular)"
        )
    Ei = np.linalg.inv(E)
    Ak2 = Ak - Bk @ D22 @ Ei @ Ck
    Bk2 = Bk - Bk @ D22 @ Ei @ Dk
    Ck2 = Ei @ Ck
    Dk2 = Ei @ Dk
    return Ak2, Bk2, Ck2, Dk2, cond


def _check_stabilizable(A, B2, C2) -> None:
    """PBH test of stabilizability of (A, B2) and detectability of (C2, A)."""
    ev = np.linalg.eigvals(A)
    n = A.shape[0]
    scale = max(np.linalg.norm(A, 2), 1.0)
    for lam in ev[ev.real >= -1e-12 * scale]:
        M1 = np.hstack([A - lam * np.eye(n), B2])
        M2 = np.vstack([A - lam * np.eye(n), C2])
        for M, what in ((M1, "(A, B2) is not stabilizable"), (M2, "(C2, A) is not detectable")):
            s = np.linalg.svd(M, compute_uv=False)
            if s[-1] <= 1e-10 * s[0]:
                raise SynthesisError(f"{what}: mode {lam:.4g} cannot be stabilised by output feedback")


def _slowest_decay(A) -> float:
    ev = np.linalg.eigvals(A)
    scale = max(np.max(np.abs(ev)), 1e-300)
    decay = -ev.real[ev.real < -1e-12 * scale]
    return float(decay.min()) if decay.size else float(scale)


def _channel_groups(blocks_sizes: Sequence[int], nw: int, nz: int, ncon: int, nmeas: int):
    """Scaling groups: one per uncertainty block (input scale coupled to the
    output scale), one for the performance channels, one per control and
    measurement. Returns ``(in_groups, out_groups, coupled)``."""
    n_unc = int(sum(blocks_sizes))
    in_groups, out_groups, coupled = [], [], []
    start = 0
    for k, s in enumerate(blocks_sizes):
        in_groups.append(np.arange(start, start + s))
        out_groups.append(np.arange(start, start + s))
        coupled.append((k, k))
        start += s
    in_groups.append(np.arange(n_unc, nw))
    out_groups.append(np.arange(n_unc, nz))
    for j in range(ncon):
        in_groups.append(np.array([nw + j]))
    for i in range(nmeas):
        out_groups.append(np.array([nz + i]))
    return in_groups, out_groups, coupled


class Core:
    """Scaled problem data shared by nominal and robust synthesis.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant (checked by :func:`~piezofgm.synthesis.checks.plant_data`).
    nmeas, ncon : int
        Measurements and controls (last outputs / inputs of ``P``).
    blocks_sizes : sequence of int
        Channels of each group of uncertainty channels scaled together (first
        inputs / outputs of ``P``); empty for a nominal problem.
    eps : float
        Strictness margin of the LMIs (scaled units).
    regularize : float, optional
        Regularisation weight of the LMI plant (:func:`piezofgm.synthesis.dgkf.regularize`).
    """

    def __init__(self, P, nmeas, ncon, blocks_sizes: Sequence[int], eps: float, regularize: float = 0.0):
        t0 = time.perf_counter()
        A, B, C, D, nmeas, ncon = plant_data(P, nmeas, ncon)
        self.P = P
        self.nmeas, self.ncon = nmeas, ncon
        nw = B.shape[1] - ncon
        nz = C.shape[0] - nmeas
        self.orig = (A, B, C, D)
        self.nw, self.nz = nw, nz
        n_unc = int(sum(blocks_sizes))
        if n_unc >= nw or n_unc >= nz:
            raise ValueError(
                f"blocks use {n_unc} channels but P has only {nw} exogenous inputs and {nz} "
                "exogenous outputs; at least one performance input and output must remain"
            )
        self.n_unc = n_unc
        in_groups, out_groups, coupled = _channel_groups(blocks_sizes, nw, nz, ncon, nmeas)
        B2, C2 = B[:, nw:], C[nz:, :]
        _check_stabilizable(A, B2, C2)
        D22 = D[nz:, nw:]
        D0 = D.copy()
        D0[nz:, nw:] = 0.0
        self.D22 = D22
        self.scaling = compute_scaling(A, B, C, D0, in_groups, out_groups, coupled)
        self.t_scaling = time.perf_counter() - t0
        self.eps = eps
        self.regularize = float(regularize)
        self.perf_in = np.arange(n_unc, nw)
        self.perf_out = np.arange(n_unc, nz)
        self.t_build = 0.0
        self._build()
        self.slow = _slowest_decay(A)

    def _build(self) -> None:
        t0 = time.perf_counter()
        A, B, C, D = self.orig
        nw, nz = self.nw, self.nz
        D0 = D.copy()
        D0[nz:, nw:] = 0.0
        As, Bs, Cs, Ds = self.scaling.apply(A, B, C, D0)
        self.scaled = (As, Bs[:, :nw], Bs[:, nw:], Cs[:nz], Cs[nz:], Ds[:nz, :nw], Ds[:nz, nw:], Ds[nz:, :nw])
        self.perf_factor = float(self.scaling.ti[self.perf_in[0]] * self.scaling.to[self.perf_out[0]])
        beta = None if self.n_unc == 0 or not hasattr(self, "lmi") else self.lmi.p_beta.value
        data = self.scaled
        if self.regularize > 0:
            # outputs r u and inputs r w_r into y: the closed loop of P is a sub-block
            # of the regularised one, so a level certified there holds on P
            data = dgkf.regularize(data, self.regularize, True, True)
        stats = self.lmi.stats if hasattr(self, "lmi") else None
        self.lmi = LMIProblem(*data, n_unc=self.n_unc, eps=self.eps)
        if stats is not None:  # the counts go on across a rebuild
            self.lmi.stats = stats
        if beta is not None:
            self.lmi.set_beta(beta)
        self.t_build += time.perf_counter() - t0

    def rescale_performance(self, g_scaled: float, window: float = 10.0) -> bool:
        """Rescale the performance channels so that the level found, ``g_scaled``, becomes
        of order one (rebuilds the LMI problem). Returns True if rescaled."""
        if not (np.isfinite(g_scaled) and g_scaled > 0) or 1.0 / window <= g_scaled <= window:
            return False
        f = float(pow2(1.0 / math.sqrt(g_scaled)))
        self.scaling.ti[self.perf_in] *= f
        self.scaling.to[self.perf_out] *= f
        self._build()
        return True

    def controller(self, v) -> tuple[tuple[np.ndarray, ...], dict[str, float]]:
        """Controller in original units from LMI values of the scaled problem."""
        (Ak, Bk, Ck, Dk), cond = reconstruct(self.scaled, v)
        (Ak, Bk, Ck, Dk), cond_d22 = self.unscale_controller(Ak, Bk, Ck, Dk)
        cond["cond_I_plus_Dk_D22"] = cond_d22
        return (Ak, Bk, Ck, Dk), cond

    def unscale_controller(self, Ak, Bk, Ck, Dk) -> tuple[tuple[np.ndarray, ...], float]:
        """Controller of the scaled plant (with ``D22 = 0``) in original units, with
        the feedthrough ``D22`` of ``P`` put back; returns it and the condition number
        of ``I + Dk D22``."""
        sc = self.scaling
        nw, nz = self.nw, self.nz
        su = sc.ti[nw:]
        sy = sc.to[nz:]
        Ak = Ak * sc.w0
        Bk = Bk * sc.w0 * sy[None, :]
        Ck = su[:, None] * Ck
        Dk = su[:, None] * Dk * sy[None, :]
        Ak, Bk, Ck, Dk, cond_d22 = _remove_d22(Ak, Bk, Ck, Dk, self.D22)
        Ak, Bk, Ck = balance_controller(Ak, Bk, Ck)
        return (Ak, Bk, Ck, Dk), cond_d22


def backoff_candidates(core: Core, level_scaled: float, rho_factor: float, solver: str,
                       solver_options: dict[str, Any], rec: dict[str, Any]) -> Iterator[tuple[str, str, dict]]:
    """Yield LMI solutions at a fixed level, best-conditioned first.

    1. minimise rho with X, Y <= rho I; 2. maximise t with [[X, I], [I, Y]] >= t I and
    X, Y <= rho_factor * rho_min I; 3. (fallback) any strictly feasible point.
    Yields ``(step, status, values)``; ``rec["solves"]`` records every solve.
    """
    lmi = core.lmi
    lmi.p_level.value = float(level_scaled)
    rec["solves"] = []
    status, dt = lmi.solve(lmi.prob_rho, solver, solver_options)
    rec["solves"].append({"step": "min_rho", "status": status, "time": dt})
    # an inaccurate solution of the back-off LMIs is only a candidate: its controller
    # is rebuilt and verified independently before anything of it is used
    if status in SOLVED and lmi.r.value is not None:
        rho_min = float(lmi.r.value)
        lmi.p_rho.value = max(rho_factor * rho_min, 1e-12)
        status, dt = lmi.solve(lmi.prob_back, solver, solver_options)
        rec["solves"].append({"step": "max_t", "status": status, "time": dt, "rho": float(lmi.p_rho.value)})
        if status in SOLVED and lmi.vars["X"].value is not None:
            yield "max_t", status, lmi.values()
    status, dt = lmi.solve(lmi.prob_feas, solver, solver_options)
    rec["solves"].append({"step": "feasible", "status": status, "time": dt})
    if status in SOLVED and lmi.vars["X"].value is not None:
        yield "feasible", status, lmi.values()


def _rebuild_and_verify(core: Core, P, v, level: float, tol: float, margin: float, measure,
                        rec: dict[str, Any]):
    """Controller from one LMI solution, verified on ``P`` (``None`` on failure, with
    ``rec["failure"]``)."""
    t0 = time.perf_counter()
    try:
        K_data, cond = core.controller(v)
    except (SynthesisError, np.linalg.LinAlgError) as exc:
        rec["failure"] = f"controller reconstruction failed at level {level:.6g}: {exc}"
        return None
    rec["time_reconstruct"] = time.perf_counter() - t0
    rec["conditioning"] = cond
    return verify_controller(P, K_data, core.nmeas, core.ncon, level, tol=tol, margin=margin,
                             measure=measure, rec=rec)


def backoff_and_verify(core: Core, P, g_opt: float, backoffs: Sequence[float], rho_factor: float,
                       solver: str, solver_options: dict[str, Any], *, tol: float, margin: float,
                       measure, attempts: list[dict[str, Any]]):
    """The back-off of the LMI routes: at each level ``backoff * g_opt`` (scaled
    units) in turn, rebuild the controller from each candidate of
    :func:`backoff_candidates` and verify it (:func:`~piezofgm.synthesis.verification.verify_controller`
    with ``measure``) until one passes.

    Returns
    -------
    verified : VerifiedController or None
    rec : dict or None
        The record of the attempt that passed (``backoff``, ``level``, ``step``,
        ``status``, ``conditioning``, times).
    failure : str or None
        Why the last attempt failed (when ``verified`` is None).

    ``attempts`` receives one record per candidate tried (and per level whose
    back-off LMIs were not solved).
    """
    failure = None
    for bk in backoffs:
        level_s = bk * g_opt
        level = level_s / core.perf_factor
        t0 = time.perf_counter()
        rec: dict[str, Any] = {"backoff": bk, "level": level}
        got = False
        for step, bstatus, v in backoff_candidates(core, level_s, rho_factor, solver, solver_options, rec):
            got = True
            rec = {**rec, "step": step, "status": bstatus, "time_backoff": time.perf_counter() - t0}
            attempts.append(rec)
            verified = _rebuild_and_verify(core, P, v, level, tol, margin, measure, rec)
            if verified is not None:
                return verified, rec, None
            failure = rec["failure"]
            rec = {"backoff": bk, "level": level, "solves": rec["solves"]}
            t0 = time.perf_counter()
        if not got:
            failure = f"back-off LMIs at level {level:.6g} not solved (status {rec['solves'][-1]['status']!r})"
            attempts.append({**rec, "failure": failure})
    return None, None, failure


def record_backoff(info: dict[str, Any], rec: dict[str, Any]) -> None:
    """Copy the attempt that passed into the ``info`` of a synthesis function."""
    info.update(level=rec["level"], backoff=rec["backoff"], backoff_step=rec["step"],
                backoff_status=rec["status"], verification=rec["verification"])
    info["conditioning"].update(rec["conditioning"])
    info["times"]["backoff"] = rec["time_backoff"]
    info["times"]["reconstruct"] = rec["time_reconstruct"]
    info["times"]["verify"] = rec["time_verify"]
