"""Proofs that no robust controller exists for the S-procedure formulation.

Internal module of :mod:`piezofgm.synthesis`. The robust synthesis
(:func:`~piezofgm.synthesis.robust_hinfsyn_lmi`) certifies robust performance
with multipliers ``D = diag(d_b I)`` (one per uncertainty block, or one for
all): its LMI implies that the scaled closed loop from the uncertainty inputs
``w_delta`` to the outputs ``z_delta`` satisfies::

    || D^(1/2) T_zw(jw) D^(-1/2) || < 1   at every frequency w,

and ``T_zw = P11 + P12 Q P21`` with ``Q = K (I - P22 K)^-1`` at each frequency,
whatever the controller ``K``. A frequency at which no ``D`` and no complex
``Q`` meet this bound therefore proves that the LMI has no solution for any
controller, any multipliers and any performance level: the robust design is
*infeasible*, for this formulation.

At one frequency, with ``W_R`` an orthonormal basis of ``ker P21`` and ``W_L``
one of ``ker P12^H``, a ``Q`` with the bound exists for a given ``D`` only if
(elimination lemma)::

    (a)  W_R^H (P11^H D P11 - D) W_R < 0,
    (b)  W_L^H (P11 D^-1 P11^H - D^-1) W_L < 0.

Each is linear in the block multipliers (``d_b`` in (a), ``1/d_b`` in (b)).
Either one infeasible over all ``d_b > 0`` proves the obstruction. Its dual
certificate is a Hermitian ``Z >= 0`` with ``trace Z = 1`` and
``trace(Z F_b) >= 0`` for every block ``b`` (``F_b`` the coefficient of the
multiplier ``b``): then ``sum_b d_b F_b < 0`` is impossible for every
``d >= 0``. The certificate is checked in floating point after the solve, so a
proof never rests on the solver's accuracy. With one multiplier for all
blocks, (a) and (b) reduce to Parrott's bounds ``||P11 W_R|| < 1`` and
``||W_L^H P11|| < 1``, which need no solver.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from piezofgm.synthesis.checks import solver_options as _solver_options

__all__ = ["Obstruction", "frequency_response_blocks", "multiplier_obstruction", "obstruction_grid"]


@dataclass(frozen=True)
class Obstruction:
    """A checked proof that the S-procedure LMI has no solution.

    Attributes
    ----------
    omega : float
        Frequency of the proof (rad/s).
    side : str
        ``'a'`` (through ``ker P21``) or ``'b'`` (through ``ker P12^H``).
    multiplier : str
        ``'scalar'`` or ``'per_block'``: the formulation it covers.
    value : float
        Scalar: Parrott's lower bound on ``||T_zw(j omega)||`` over every
        controller (``>= 1`` proves the obstruction). Per block: the smallest
        ``trace(Z F_b)`` of the checked dual certificate (``>= 0`` proves it).
    bound : float
        Parrott's lower bound at ``omega`` (both formulations), for the record.
    """

    omega: float
    side: str
    multiplier: str
    value: float
    bound: float

    def describe(self) -> str:
        """One sentence stating the proof."""
        if self.multiplier == "scalar":
            return (f"no controller meets the scalar-multiplier S-procedure condition ||T_zw|| < 1: at "
                    f"{self.omega:.6g} rad/s every controller gives ||T_zw(jw)|| >= {self.value:.4g} "
                    f"(Parrott's bound, side {self.side})")
        return (f"no controller and no per-block multipliers meet the S-procedure condition "
                f"||D^1/2 T_zw D^-1/2|| < 1: at {self.omega:.6g} rad/s a dual certificate (side "
                f"{self.side}, min_b trace(Z F_b) = {self.value:.3g} >= 0) excludes every D > 0 "
                f"(Parrott's bound there {self.bound:.4g})")

    def as_dict(self) -> dict[str, Any]:
        """The fields as a dict of scalars (for a synthesis record)."""
        return {"omega": self.omega, "side": self.side, "multiplier": self.multiplier,
                "value": self.value, "bound": self.bound}


def frequency_response_blocks(A, B, C, D, n_unc: int, nmeas: int, ncon: int, omega: float):
    """``(P11, P12, P21)`` of the uncertainty channels at ``j omega``.

    ``P11``: ``w_delta -> z_delta``; ``P12``: control ``-> z_delta``;
    ``P21``: ``w_delta ->`` measurement.
    """
    n = A.shape[0]
    G = C @ np.linalg.solve(1j * float(omega) * np.eye(n) - A, B) + D
    nu_all, ny_all = B.shape[1], C.shape[0]
    u = slice(nu_all - ncon, nu_all)
    y = slice(ny_all - nmeas, ny_all)
    d = slice(0, n_unc)
    return G[d, d], G[d, u], G[y, d]


def _null_basis(M: np.ndarray, rtol: float = 1e-10) -> np.ndarray:
    """Orthonormal basis (columns) of the null space of ``M``."""
    _, s, Vh = np.linalg.svd(M)
    tol = rtol * (s[0] if s.size else 0.0)
    rank = int(np.sum(s > tol))
    return Vh[rank:].conj().T


def _parrott(P11, P12, P21) -> tuple[float, str]:
    """Parrott's lower bound on ``min_Q ||P11 + P12 Q P21||`` and its side."""
    WR = _null_basis(P21)
    WL = _null_basis(P12.conj().T)
    a = float(np.linalg.norm(P11 @ WR, 2)) if WR.size else 0.0
    b = float(np.linalg.norm(WL.conj().T @ P11, 2)) if WL.size else 0.0
    return (a, "a") if a >= b else (b, "b")


def _selectors(sizes: Sequence[int]) -> list[np.ndarray]:
    out, start = [], 0
    total = int(sum(sizes))
    for s in sizes:
        e = np.zeros(total)
        e[start:start + s] = 1.0
        out.append(e)
        start += s
    return out


def _coefficients(P11, P12, P21, sizes: Sequence[int]) -> dict[str, list[np.ndarray]]:
    """The Hermitian coefficient matrices ``F_b`` of conditions (a) and (b)."""
    WR = _null_basis(P21)
    WL = _null_basis(P12.conj().T)
    sel = _selectors(sizes)
    out: dict[str, list[np.ndarray]] = {}
    if WR.size:
        out["a"] = [WR.conj().T @ (P11.conj().T @ (e[:, None] * P11) - np.diag(e)) @ WR for e in sel]
    if WL.size:
        out["b"] = [WL.conj().T @ (P11 @ (e[:, None] * P11.conj().T) - np.diag(e)) @ WL for e in sel]
    return out


def _real_form(F: np.ndarray) -> np.ndarray:
    """The real symmetric ``[[Re, -Im], [Im, Re]]`` of a Hermitian matrix."""
    F = 0.5 * (F + F.conj().T)
    return np.block([[F.real, -F.imag], [F.imag, F.real]])


def _dual_certificate(Fs: list[np.ndarray], solver: str, options: dict[str, Any]) -> float:
    """Checked ``min_b trace(Z F_b)`` of the best dual certificate (``-inf`` if none)."""
    import cvxpy as cp

    Rs = [_real_form(F) for F in Fs]
    m = Rs[0].shape[0]
    scale = max(float(np.max(np.abs(R))) for R in Rs) or 1.0
    Z = cp.Variable((m, m), symmetric=True)
    t = cp.Variable()
    prob = cp.Problem(cp.Maximize(t), [Z >> 0, cp.trace(Z) == 1]
                      + [cp.trace(Z @ (R / scale)) >= t for R in Rs])
    try:
        prob.solve(solver=solver, **options)
    except cp.error.SolverError:
        return -np.inf
    if Z.value is None:
        return -np.inf
    # the certificate is checked in floating point: Z projected onto the PSD cone, unit trace
    w, V = np.linalg.eigh(0.5 * (Z.value + Z.value.T))
    w = np.clip(w, 0.0, None)
    if w.sum() <= 0:
        return -np.inf
    Zc = (V * (w / w.sum())) @ V.T
    return float(min(np.sum(Zc * R) for R in Rs))


def obstruction_grid(A, n_points: int = 400) -> np.ndarray:
    """Frequencies to search for an obstruction: a log grid over the plant's poles
    (a decade beyond each end), with the lightly damped pole frequencies and
    points at +-(damping) around each."""
    ev = np.linalg.eigvals(A)
    mag = np.abs(ev)
    mag = mag[mag > 0]
    lo, hi = (mag.min() / 10, mag.max() * 10) if mag.size else (1e-2, 1e2)
    extra = []
    for lam in ev[ev.imag > 0]:
        w, zw = lam.imag, max(-lam.real, 1e-12)
        extra += [w + k * zw for k in (-3, -2, -1, -0.5, 0, 0.5, 1, 2, 3)]
    grid = np.geomspace(lo, hi, n_points)
    return np.unique(np.concatenate([grid, [x for x in extra if x > 0]]))


def multiplier_obstruction(A, B, C, D, sizes: Sequence[int], nmeas: int, ncon: int, multiplier: str, *,
                           omegas: np.ndarray | None = None, solver: str = "CLARABEL",
                           solver_options: dict[str, Any] | None = None,
                           margin: float = 1e-6, max_certificates: int = 12) -> Obstruction | None:
    """A checked proof that the robust S-procedure LMI has no solution, or ``None``.

    Parameters
    ----------
    A, B, C, D : ndarray
        Generalized plant ``[w_delta; f; u] -> [z_delta; y; v]`` (the layout of
        :func:`~piezofgm.synthesis.robust_hinfsyn_lmi`).
    sizes : sequence of int
        Channels of each uncertainty block (first inputs / outputs).
    nmeas, ncon : int
        Measurements and controls (last outputs / inputs).
    multiplier : {'scalar', 'per_block'}
        The formulation: one multiplier for all blocks, or one per block.
    omegas : ndarray, optional
        Frequencies to try (default :func:`obstruction_grid`).
    solver, solver_options
        The solver of the per-block dual certificates.
    margin : float
        A scalar proof needs Parrott's bound ``>= 1 + margin``; a per-block one a
        checked ``min_b trace(Z F_b) >= margin`` (relative to the largest entry).
    max_certificates : int
        Per block: dual certificates are sought at this many frequencies, those
        of the largest Parrott bounds (a certificate needs that bound ``>= 1``,
        since ``D = I`` is one of the multipliers).

    Returns
    -------
    Obstruction or None
        The proof with the largest value over ``omegas``; ``None`` if none is found
        (which proves nothing).

    Examples
    --------
    ``z = 2 x``, ``x' = -x + w + u``, measurement ``v = x``: the control acts
    where the uncertainty does, so a controller can shrink ``z/w``; with the
    measurement blind to ``x`` (``v = f`` only) nothing can, and
    ``|z/w| = 2 / |jw + 1| >= 1`` below ``sqrt(3)`` rad/s:

    >>> import numpy as np
    >>> A = np.array([[-1.0]]); B = np.array([[1.0, 0.0, 1.0]])
    >>> C = np.array([[2.0], [1.0], [0.0]]); D = np.array([[0, 0, 0], [0, 0, 0], [0, 1.0, 0]])
    >>> ob = multiplier_obstruction(A, B, C, D, [1], 1, 1, "scalar", omegas=np.array([0.1, 1.0]))
    >>> round(ob.value, 3), ob.omega
    (1.99, 0.1)
    """
    A, B, C, D = (np.asarray(M, float) for M in (A, B, C, D))
    if multiplier not in ("scalar", "per_block"):
        raise ValueError(f"multiplier must be 'scalar' or 'per_block', got {multiplier!r}")
    sizes = [int(s) for s in sizes]
    n_unc = int(sum(sizes))
    if n_unc == 0:
        return None
    omegas = obstruction_grid(A) if omegas is None else np.asarray(omegas, float)
    opts = _solver_options(solver, solver_options)
    best: Obstruction | None = None
    bounds = []
    for w in omegas:
        P11, P12, P21 = frequency_response_blocks(A, B, C, D, n_unc, nmeas, ncon, w)
        bound, side = _parrott(P11, P12, P21)
        bounds.append((bound, w, side))
        if bound >= 1.0 + margin and (best is None or bound > best.value):
            best = Obstruction(float(w), side, "scalar", bound, bound)
    if multiplier == "scalar" or len(sizes) == 1:
        if best is not None and multiplier == "per_block":
            return Obstruction(best.omega, best.side, "per_block", best.value, best.bound)
        return best
    best = None
    candidates = [b for b in sorted(bounds, key=lambda b: -b[0]) if b[0] >= 1.0 + margin]
    for bound, w, _ in candidates[:max_certificates]:
        coeffs = _coefficients(*frequency_response_blocks(A, B, C, D, n_unc, nmeas, ncon, w), sizes)
        for side, Fs in coeffs.items():
            val = _dual_certificate(Fs, solver, opts)
            if val >= margin and (best is None or val > best.value):
                best = Obstruction(float(w), side, "per_block", val, bound)
    return best
