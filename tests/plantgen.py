"""Generator of lightly damped modal generalized plants and reference H-infinity optima.

Shared by the synthesis tests and benchmarks/bench_synthesis.py. The reference
optima are computed by methods independent of :func:`piezofgm.synthesis.hinfsyn_lmi`:

* regular problems (D12 full column rank, D21 full row rank, D11 = 0): bisection on
  gamma with the two-Riccati conditions of Doyle, Glover, Khargonekar & Francis (1989)
  in the general (non-normalised) form of Zhou, Doyle & Glover, *Robust and Optimal
  Control* (1996), Sec. 17: X = Ric(H_inf) >= 0, Y = Ric(J_inf) >= 0, rho(X Y) < gamma^2;
* any problem (in particular singular ones): minimisation of gamma over the
  elimination (projection-lemma) LMIs in X and Y only (Gahinet & Apkarian 1994,
  Thm. 4.3), which involve no controller variables;
* doubly singular single-channel problems (the 'singular' kind, the paper's case):
  the exact infimum in closed form by Nevanlinna-Pick interpolation
  (:func:`pick_infimum`), with no state-space optimisation at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

KINDS = ("regular", "d12_zero", "d21_zero", "singular")


@dataclass
class PlantCase:
    """One generated plant."""

    P: control.StateSpace
    nmeas: int
    ncon: int
    kind: str
    n_modes: int
    seed: int
    omega: np.ndarray
    zeta: np.ndarray


def modal_plant(seed: int, kind: str | None = None, n_modes: int | None = None) -> PlantCase:
    """Random lightly damped modal plant (2-6 modes, damping 0.001-0.05).

    Inputs ``[f, (n), V]`` (disturbance force, sensor noise if present, actuator voltage),
    outputs ``[y, (r V), v_s]`` (deflection, control-effort penalty if present, sensor).
    Actuator, disturbance, deflection and sensor scales are drawn log-uniformly in
    1e-8..1e2. ``kind``: 'regular' (effort and noise terms), 'd12_zero' (no effort term),
    'd21_zero' (no noise term), 'singular' (neither, as in the paper's Eq. 39).
    """
    rng = np.random.default_rng(seed)
    if kind is None:
        kind = KINDS[seed % len(KINDS)]
    if n_modes is None:
        n_modes = int(rng.integers(2, 7))
    w1 = 10 ** rng.uniform(0.5, 3.0)
    spread = 10 ** rng.uniform(0.7, 2.0)
    omega = np.sort(w1 * spread ** np.concatenate([[0.0], rng.uniform(0.05, 1.0, n_modes - 1)]))
    omega[1:] = np.maximum(omega[1:], omega[:-1] * 1.05)
    zeta = 10 ** rng.uniform(-3, np.log10(0.05), n_modes)
    s_u, s_f, s_y, s_v = 10 ** rng.uniform(-8, 2, 4)
    for _ in range(100):
        b_u = s_u * rng.normal(size=n_modes)
        b_f = s_f * rng.normal(size=n_modes)
        c_y = s_y * np.abs(rng.normal(size=n_modes))
        c_v = s_v * rng.normal(size=n_modes)
        # Without effort and noise terms the infimum is zero when G_yu and G_vf are
        # minimum phase (perfect model matching with unbounded gain); keep only plants
        # with a right-half-plane zero, for which it is positive (Nevanlinna-Pick).
        if kind != "singular" or _has_rhp_zero(omega, zeta, b_u, c_y) or _has_rhp_zero(omega, zeta, b_f, c_v):
            break
    n = 2 * n_modes
    A = np.zeros((n, n))
    for i, (w, z) in enumerate(zip(omega, zeta)):
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0.0, 1.0], [-w * w, -2.0 * z * w]]
    Bu = np.zeros((n, 1))
    Bf = np.zeros((n, 1))
    Bu[1::2, 0] = b_u
    Bf[1::2, 0] = b_f
    Cy = np.zeros((1, n))
    Cv = np.zeros((1, n))
    Cy[0, 0::2] = c_y
    Cv[0, 0::2] = c_v
    effort = kind in ("regular", "d21_zero")
    noise = kind in ("regular", "d12_zero")
    # static gains give the natural size of the penalty terms
    g_yu = abs(np.sum(c_y * b_u / omega**2))
    g_vf = abs(np.sum(c_v * b_f / omega**2))
    r_u = 10 ** rng.uniform(-2, 0) * g_yu
    r_n = 10 ** rng.uniform(-2, 0) * g_vf
    Bw = [Bf] + ([np.zeros((n, 1))] if noise else [])
    B = np.hstack(Bw + [Bu])
    C = np.vstack([Cy] + ([np.zeros((1, n))] if effort else []) + [Cv])
    D = np.zeros((C.shape[0], B.shape[1]))
    if effort:
        D[1, -1] = r_u
    if noise:
        D[-1, 1] = r_n
    P = control.ss(A, B, C, D)
    return PlantCase(P, 1, 1, kind, n_modes, seed, omega, zeta)


def _has_rhp_zero(omega, zeta, b, c):
    """True if sum_i c_i b_i / (s^2 + 2 zeta_i w_i s + w_i^2) has a zero with Re > 0."""
    num = np.zeros(1)
    for i in range(len(omega)):
        term = np.array([c[i] * b[i]])
        for j in range(len(omega)):
            if j != i:
                term = np.polymul(term, [1.0, 2 * zeta[j] * omega[j], omega[j] ** 2])
        num = np.polyadd(num, term)
    num = np.trim_zeros(num / np.max(np.abs(num)), "f")
    z = np.roots(num) if num.size > 1 else np.empty(0)
    return bool(np.any(z.real > 1e-9 * np.max(omega)))


# --------------------------------------------------------------------------------------
# reference optima
# --------------------------------------------------------------------------------------


def _partition(P, nmeas, ncon):
    A = np.asarray(P.A, float)
    B = np.asarray(P.B, float)
    C = np.asarray(P.C, float)
    D = np.asarray(P.D, float)
    nw = B.shape[1] - ncon
    nz = C.shape[0] - nmeas
    return (A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:], D[nz:, :nw], D[nz:, nw:])


def _simple_scaling(P, nmeas, ncon):
    """Frequency scaling, state balancing of A, unit columns of B2 / rows of C2 and a
    uniform scaling of w and z. Returns the scaled blocks and the factor by which the
    closed-loop norm is multiplied."""
    A, B1, B2, C1, C2, D11, D12, D21, D22 = _partition(P, nmeas, ncon)
    ev = np.abs(np.linalg.eigvals(A))
    w0 = float(np.sqrt(ev.min() * ev.max()))
    A = A / w0
    B1 = B1 / w0
    B2 = B2 / w0
    _, (t, _) = sla.matrix_balance(A, permute=False, separate=True)
    A = A * t[None, :] / t[:, None]
    B1, B2 = B1 / t[:, None], B2 / t[:, None]
    C1, C2 = C1 * t[None, :], C2 * t[None, :]
    su = 1.0 / np.sqrt(np.sum(B2**2, 0) + np.sum(D12**2, 0))
    sy = 1.0 / np.sqrt(np.sum(C2**2, 1) + np.sum(D21**2, 1))
    B2, D12 = B2 * su, D12 * su
    C2, D21 = C2 * sy[:, None], D21 * sy[:, None]
    sw = 1.0 / np.linalg.norm(np.vstack([B1, D21]), 2)
    sz = 1.0 / np.linalg.norm(np.hstack([C1, D12]), 2)
    B1, D21, D11 = B1 * sw, D21 * sw, D11 * sw
    C1, D12, D11 = C1 * sz, D12 * sz, D11 * sz
    return (A, B1, B2, C1, C2, D11, D12, D21), sw * sz


def _ric(H):
    """Stabilising solution of the Riccati equation with Hamiltonian H, or None."""
    n = H.shape[0] // 2
    ev = np.linalg.eigvals(H)
    scale = max(np.abs(ev).max(), 1e-300)
    if np.min(np.abs(ev.real)) < 1e-9 * scale:
        return None
    T, Z, sdim = sla.schur(H, sort="lhp")
    if sdim != n:
        return None
    X1, X2 = Z[:n, :n], Z[n:, :n]
    if np.linalg.cond(X1) > 1e12:
        return None
    X = np.linalg.solve(X1.T, X2.T).T
    return 0.5 * (X + X.T)


def _dgkf_feasible(data, gamma):
    A, B1, B2, C1, C2, D11, D12, D21 = data
    nw, nz = B1.shape[1], C1.shape[0]
    nu, ny = B2.shape[1], C2.shape[0]
    B = np.hstack([B1, B2])
    D1 = np.hstack([D11, D12])
    R = D1.T @ D1 - np.diag(np.r_[gamma**2 * np.ones(nw), np.zeros(nu)])
    Ri = np.linalg.inv(R)
    H = np.block(
        [
            [A - B @ Ri @ D1.T @ C1, -B @ Ri @ B.T],
            [-C1.T @ (np.eye(nz) - D1 @ Ri @ D1.T) @ C1, -(A - B @ Ri @ D1.T @ C1).T],
        ]
    )
    X = _ric(H)
    if X is None or np.min(np.linalg.eigvalsh(X)) < -1e-9 * max(1.0, np.abs(X).max()):
        return False
    C = np.vstack([C1, C2])
    Dc = np.vstack([D11, D21])
    Rt = Dc @ Dc.T - np.diag(np.r_[gamma**2 * np.ones(nz), np.zeros(ny)])
    Rti = np.linalg.inv(Rt)
    J = np.block(
        [
            [(A - B1 @ Dc.T @ Rti @ C).T, -C.T @ Rti @ C],
            [-B1 @ (np.eye(nw) - Dc.T @ Rti @ Dc) @ B1.T, -(A - B1 @ Dc.T @ Rti @ C)],
        ]
    )
    Y = _ric(J)
    if Y is None or np.min(np.linalg.eigvalsh(Y)) < -1e-9 * max(1.0, np.abs(Y).max()):
        return False
    return bool(np.max(np.abs(np.linalg.eigvals(X @ Y))) < gamma**2)


def _regularise(data, eps):
    """Append z_eps = eps u to the outputs and w_eps (eps w_eps into y) to the inputs: the
    optimum of the regularised problem is an upper bound of the singular optimum and
    converges to it as eps -> 0."""
    A, B1, B2, C1, C2, D11, D12, D21 = data
    n, nw, nz, nu, ny = A.shape[0], B1.shape[1], C1.shape[0], B2.shape[1], C2.shape[0]
    B1r = np.hstack([B1, np.zeros((n, ny))])
    C1r = np.vstack([C1, np.zeros((nu, n))])
    D11r = np.zeros((nz + nu, nw + ny))
    D11r[:nz, :nw] = D11
    D12r = np.vstack([D12, eps * np.eye(nu)])
    D21r = np.hstack([D21, eps * np.eye(ny)])
    return A, B1r, B2, C1r, C2, D11r, D12r, D21r


def riccati_optimum(P, nmeas, ncon, rtol=1e-5, regularise=None):
    """Optimal H-infinity level of a regular problem with D11 = 0 by gamma bisection on
    the two-Riccati (DGKF) conditions. With ``regularise = eps`` the problem is first
    regularised (see :func:`_regularise`), which gives an upper bound of the optimum of a
    singular problem, tight as eps -> 0."""
    data, factor = _simple_scaling(P, nmeas, ncon)
    if regularise is not None:
        data = _regularise(data, regularise)
    A, B1, B2, C1, C2, D11, D12, D21 = data
    if np.any(D11):
        raise ValueError("riccati_optimum needs D11 = 0")
    if np.linalg.matrix_rank(D12) < D12.shape[1] or np.linalg.matrix_rank(D21) < D21.shape[0]:
        raise ValueError("riccati_optimum needs a regular problem")
    hi = 1.0
    while not _dgkf_feasible(data, hi):
        hi *= 2.0
        if hi > 1e12:
            raise RuntimeError("no feasible gamma found")
    lo = hi / 2.0
    while _dgkf_feasible(data, lo):
        lo /= 2.0
        if lo < 1e-12:
            return 0.0
    while hi / lo - 1.0 > rtol:
        mid = np.sqrt(lo * hi)
        if _dgkf_feasible(data, mid):
            hi = mid
        else:
            lo = mid
    return hi / factor


def _null(M):
    """Orthonormal basis of the null space of M (columns)."""
    if M.shape[0] == 0:
        return np.eye(M.shape[1])
    u, s, vt = np.linalg.svd(M)
    rank = int(np.sum(s > 1e-12 * max(s.max(initial=0.0), 1e-300)))
    return vt[rank:].T


def elimination_optimum(P, nmeas, ncon):
    """Infimum of the achievable H-infinity level by minimising gamma subject to the
    elimination LMIs in (X, Y) only (Gahinet & Apkarian 1994)."""
    import cvxpy as cp

    data, factor = _simple_scaling(P, nmeas, ncon)
    A, B1, B2, C1, C2, D11, D12, D21 = data
    n, nw, nz = A.shape[0], B1.shape[1], C1.shape[0]
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, n), symmetric=True)
    g = cp.Variable()
    NX = sla.block_diag(_null(np.hstack([C2, D21])), np.eye(nz))
    NY = sla.block_diag(_null(np.hstack([B2.T, D12.T])), np.eye(nw))
    MX = cp.bmat(
        [
            [A.T @ X + X @ A, X @ B1, C1.T],
            [B1.T @ X, -g * np.eye(nw), D11.T],
            [C1, D11, -g * np.eye(nz)],
        ]
    )
    MY = cp.bmat(
        [
            [A @ Y + Y @ A.T, Y @ C1.T, B1],
            [C1 @ Y, -g * np.eye(nz), D11],
            [B1.T, D11.T, -g * np.eye(nw)],
        ]
    )
    # MX is indexed [x, w, z]; NX acts on [x, w] (null space of [C2, D21]) and z.
    LX = NX.T @ MX @ NX
    LY = NY.T @ MY @ NY
    cons = [
        0.5 * (LX + LX.T) << 0,
        0.5 * (LY + LY.T) << 0,
        cp.bmat([[X, np.eye(n)], [np.eye(n), Y]]) >> 0,
    ]
    prob = cp.Problem(cp.Minimize(g), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise RuntimeError(f"elimination LMI not solved: {prob.status}")
    return float(g.value) / factor


def regularised_riccati_optimum(P, nmeas, ncon, eps_list=(1e-2, 1e-3, 1e-4)):
    """Upper bound of the optimum of a singular problem: the smallest two-Riccati optimum
    over regularisations eps (scaled units); None if all fail."""
    vals = []
    for eps in eps_list:
        try:
            vals.append(riccati_optimum(P, nmeas, ncon, regularise=eps))
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            pass
    return min(vals) if vals else None


def _transmission_zeros(A, b, c):
    """Finite zeros of the SISO system (A, b, c, 0): finite generalized eigenvalues of
    the Rosenbrock pencil, computed on a frequency-scaled, normalised realisation."""
    n = A.shape[0]
    ev = np.abs(np.linalg.eigvals(A))
    w0 = float(np.sqrt(ev.min() * ev.max()))
    M = np.block([[A / w0, b / np.linalg.norm(b)], [c / np.linalg.norm(c), np.zeros((1, 1))]])
    N = sla.block_diag(np.eye(n), np.zeros((1, 1)))
    z = sla.eigvals(M, N)
    z = z[np.isfinite(z) & (np.abs(z) < 1e8)]
    return z * w0


def pick_infimum(case: PlantCase) -> float:
    """Exact H-infinity infimum of a doubly singular single-channel plant ('singular' kind).

    The plant is stable, so every stabilising controller is u = Q (y - G_vu u) with
    Q in RH-infinity (Youla) and the closed loop is F = G_yf + G_yu G_vf Q. As Q ranges
    over RH-infinity, F ranges over a dense subset of the H-infinity functions that
    interpolate F(z_i) = G_yf(z_i) at the right-half-plane zeros z_i of G_yu G_vf (the
    zeros at infinity only make the infimum unattainable). By Nevanlinna-Pick the
    smallest norm of such an F is the smallest gamma with a positive semi-definite Pick
    matrix [(gamma^2 - w_i conj(w_j)) / (z_i + conj(z_j))], i.e.
    gamma^2 = lambda_max(P0^-1/2 W P0 W^H P0^-1/2) with P0 = [1 / (z_i + conj(z_j))],
    W = diag(G_yf(z_i)) (e.g. Doyle, Francis & Tannenbaum, *Feedback Control Theory*,
    1992, Ch. 9). Needs distinct zeros (a repeated zero would add a derivative
    condition).
    """
    if case.kind != "singular":
        raise ValueError("pick_infimum is for the doubly singular kind")
    A, B, C, D = (np.asarray(M, float) for M in (case.P.A, case.P.B, case.P.C, case.P.D))
    if np.max(np.linalg.eigvals(A).real) >= 0:
        raise ValueError("pick_infimum needs a stable plant")
    Bf, Bu = B[:, :1], B[:, 1:]
    Cy, Cv = C[:1], C[1:]
    z = np.concatenate([_transmission_zeros(A, Bu, Cy), _transmission_zeros(A, Bf, Cv)])
    z = z[z.real > 1e-9 * np.max(np.abs(np.linalg.eigvals(A)))]
    if z.size == 0:
        return 0.0
    gaps = np.abs(z[:, None] - z[None, :])[~np.eye(z.size, dtype=bool)]
    if gaps.size and np.min(gaps) < 1e-6 * np.max(np.abs(z)):
        raise ValueError("repeated right-half-plane zero: derivative interpolation needed")
    n = A.shape[0]
    w = np.array([(Cy @ np.linalg.solve(zi * np.eye(n) - A, Bf))[0, 0] for zi in z])
    P0 = 1.0 / (z[:, None] + z.conj()[None, :])
    Li = np.linalg.inv(np.linalg.cholesky(P0))
    M = Li @ np.diag(w) @ P0 @ np.diag(w.conj()) @ Li.conj().T
    return float(np.sqrt(np.max(np.linalg.eigvalsh(0.5 * (M + M.conj().T)))))


def reference_optimum(case: PlantCase) -> tuple[float, str]:
    """Independent optimum: Riccati bisection for regular plants; the exact
    Nevanlinna-Pick infimum for doubly singular plants; for the one-sided singular
    kinds the smaller of the elimination-LMI infimum and the regularised-Riccati upper
    bound (the elimination LMI in X, Y alone is poorly conditioned at a singular
    infimum and can overestimate it)."""
    if case.kind == "regular":
        return riccati_optimum(case.P, case.nmeas, case.ncon), "riccati"
    if case.kind == "singular":
        return pick_infimum(case), "nevanlinna_pick"
    cands = []
    try:
        cands.append((elimination_optimum(case.P, case.nmeas, case.ncon), "elimination_lmi"))
    except RuntimeError:
        pass
    up = regularised_riccati_optimum(case.P, case.nmeas, case.ncon)
    if up is not None:
        cands.append((up, "regularised_riccati"))
    if not cands:
        raise RuntimeError("no reference optimum")
    return min(cands)
