"""A D-G upper bound of mu proven on the whole frequency axis, not only at samples.

A bound computed at frequency samples says nothing about the frequencies in
between: real mu can peak between two samples (it is discontinuous where the
matrix is nearly real). :func:`certify_level` proves a level ``beta`` for
*every* ``omega`` in ``[0, inf]``, with finitely many scalings and no
frequency sampling in the argument.

The argument
------------
1. *Partial fractions.* ``M(s) = D + sum_i r_i l_i^T / (s - lambda_i)`` from
   the eigendecomposition of ``A`` (:func:`pole_residue_form`). The poles
   whose term is negligible, ``|r_i| |l_i| / |Re lambda_i| <= keep_rtol x``
   the largest, are dropped; since ``|j omega - lambda_i| >= |Re lambda_i|``,
   ``|M(j omega) - M_K(j omega)| <= e`` at every ``omega`` with ``e`` the sum
   of the dropped terms' bounds (plus the largest difference, on the given
   samples, between the partial fractions and a direct solve: an allowance
   for the rounding of the eigendecomposition).
2. *A certificate's good set, exactly.* For Hermitian ``D > 0``, ``G``
   commuting with the structure, the Popov function
   ``Phi(omega) = M_K^H D M_K + j (G M_K - M_K^H G) - beta^2 D + rho I``
   is a rational function of ``omega``; it is singular exactly at the
   ``omega`` where ``j omega`` is an eigenvalue of a Hamiltonian-type matrix
   built from the realisation of ``M_K`` (the KYP construction,
   :func:`crossings`). Between two consecutive such frequencies no
   eigenvalue of ``Phi`` changes sign, so one evaluation decides whether
   ``Phi < 0`` on the whole open interval. Eigenvalues within a generous
   tolerance of the imaginary axis all count as crossings: a spurious one only
   splits an interval more finely.
3. *The remainder.* With ``M = M_K + E``, ``|E| <= e``,
   ``Phi_M - Phi_{M_K} <= (2 |D| m + |D| e + 2 |G|) e I = rho I`` where
   ``m >= sup |M_K|``; so ``Phi < 0`` (with that ``rho``) proves the D-G
   inequality for ``M`` itself (Fan, Tits & Doyle 1991), i.e. ``mu(M(j omega)) < beta``.
4. *Cover.* The good sets of the certificates found (optimal scalings of
   the LMI of :mod:`piezofgm.robustness.mu` at level ``beta``, solved at
   frequencies no certificate covers yet) are united until they cover every
   point of ``[0, inf)``, and one certificate holds at ``omega = inf``
   (``M = D``, which is the loop's well-posedness). Where the LMI has no
   solution at ``beta`` the level is raised to the bound there and the cover
   is made again: the level returned is proven on the whole axis.

For real ``Delta``, ``M(-j omega)`` is the conjugate of ``M(j omega)``, so
``det(I - M Delta) != 0`` on ``omega >= 0`` covers the negative frequencies.
The only assumptions beyond the algebra are floating-point ones: the
eigendecomposition of ``A`` (checked against direct solves, step 1) and the
eigenvalues of the Hamiltonian (step 2's tolerance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezofgm.models.uncertainty import UncertaintyStructure
from piezofgm.robustness.mu import mu_peak_bound, optimal_certificate, structure_of

__all__ = ["PoleResidueForm", "pole_residue_form", "crossings", "certify_level", "AxisCertificate"]


@dataclass(frozen=True)
class PoleResidueForm:
    """``M(s) = D + left diag(1 / (s - poles)) right + E(s)`` with ``sup |E(j omega)| <= remainder``.

    Attributes
    ----------
    poles : ndarray, complex, shape (k,)
    left : ndarray, complex, shape (p, k)
    right : ndarray, complex, shape (k, m)
    D : ndarray, shape (p, m)
    remainder : float
        Bound on ``|M(j omega) - M_K(j omega)|`` (2-norm) at every ``omega``.
    norm_bound : float
        Bound on ``sup_omega |M_K(j omega)|``.
    dropped : int
        Poles left out of the sum.
    """

    poles: NDArray[np.complex128]
    left: NDArray[np.complex128]
    right: NDArray[np.complex128]
    D: NDArray
    remainder: float
    norm_bound: float
    dropped: int

    def samples(self, w: ArrayLike) -> NDArray[np.complex128]:
        """``M_K(j w)`` for each frequency, shape ``(nw, p, m)``."""
        w = np.asarray(w, dtype=float).reshape(-1)
        res = 1.0 / (1j * w[:, None] - self.poles[None, :])  # (nw, k)
        return self.D[None] + np.einsum("pk,wk,km->wpm", self.left, res, self.right)

    def mapped(self, T_out: NDArray, T_in: NDArray) -> "PoleResidueForm":
        """The form of ``T_out M T_in`` (constant maps, e.g. the complex regularisation)."""
        scale = np.linalg.norm(T_out, 2) * np.linalg.norm(T_in, 2)
        return PoleResidueForm(self.poles, T_out @ self.left, self.right @ T_in, T_out @ self.D @ T_in,
                               self.remainder * scale, self.norm_bound * scale, self.dropped)


def pole_residue_form(A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, *,
                      keep_rtol: float = 1e-12, check_w: ArrayLike | None = None) -> PoleResidueForm:
    """Partial fractions of ``C (sI - A)^-1 B + D`` with a bound on what they leave out.

    Parameters
    ----------
    A, B, C, D : array_like
        A stable, diagonalisable realisation (real).
    keep_rtol : float, optional
        Poles whose term is at most this fraction of the largest are dropped
        (their bound joins ``remainder``).
    check_w : array_like, optional
        Frequencies (rad/s) where the full partial fractions are compared with
        a direct solve; the largest difference joins ``remainder``.

    Returns
    -------
    PoleResidueForm

    Raises
    ------
    ValueError
        If ``A`` is not asymptotically stable.

    Examples
    --------
    >>> import numpy as np
    >>> f = pole_residue_form([[-2.0]], [[1.0]], [[3.0]], [[0.5]])
    >>> complex(f.samples([0.0])[0, 0, 0]).real, f.dropped
    (2.0, 0)
    """
    A, B, C, D = (np.asarray(X, dtype=float) for X in (A, B, C, D))
    lam, V = np.linalg.eig(A)
    if lam.size and lam.real.max() >= 0:
        raise ValueError("A is not asymptotically stable")
    left = C @ V
    right = np.linalg.solve(V, B.astype(complex))
    size = np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=1) / np.abs(lam.real)
    keep = size > keep_rtol * max(size.max(initial=0.0), np.linalg.norm(D, 2))
    remainder = float(size[~keep].sum())
    if check_w is not None and lam.size:
        w = np.asarray(check_w, dtype=float).reshape(-1)
        full = PoleResidueForm(lam, left, right, D, 0.0, 0.0, 0).samples(w)
        direct = D[None] + C[None] @ np.linalg.solve(1j * w[:, None, None] * np.eye(A.shape[0]) - A[None],
                                                     np.broadcast_to(B, (w.size,) + B.shape).astype(complex))
        remainder += float(np.linalg.norm(full - direct, 2, axis=(1, 2)).max())
    norm_bound = float(np.linalg.norm(D, 2) + size[keep].sum())
    return PoleResidueForm(lam[keep], left[:, keep], right[keep], D, remainder, norm_bound, int((~keep).sum()))


def _shift(form: PoleResidueForm, D: NDArray, G: NDArray) -> float:
    """``rho``: how much the left-out part can raise the Popov function (step 3)."""
    e = form.remainder
    nD, nG = np.linalg.norm(D, 2), np.linalg.norm(G, 2)
    return float((2.0 * nD * form.norm_bound + nD * e + 2.0 * nG) * e)


def crossings(form: PoleResidueForm, beta: float, D: NDArray, G: NDArray, rho: float,
              *, tol: float = 1e-6) -> NDArray[np.float64] | None:
    """Frequencies ``omega >= 0`` where the Popov function of ``(D, G)`` can be singular.

    ``Phi(omega) = [M_K; I]^H W [M_K; I]`` with ``M_K = (A, B, C, D_M)`` the
    kept partial fractions and the constant multiplier
    ``Pi = [[D, -j G], [j G, -beta^2 D + rho I]]``. With
    ``W = [[C, D_M], [0, I]]^H Pi [[C, D_M], [0, I]] = [[W11, W12], [W12^H, W22]]``
    and ``W22`` nonsingular, ``det Phi(omega) = 0`` iff ``j omega`` is an
    eigenvalue of

    ``[[A - B W22^-1 W12^H, -B W22^-1 B^H], [-W11 + W12 W22^-1 W12^H, -A^H + W12 W22^-1 B^H]]``

    (``A`` has no imaginary eigenvalue). Eigenvalues with
    ``|Re| <= tol (1 + |lambda|) + 1e-12 |H|_1`` count (a superset of the crossings).

    Returns
    -------
    ndarray or None
        Sorted candidate frequencies; None if ``W22`` is singular (the
        certificate is not used).
    """
    A = np.diag(form.poles)
    B, C, Dm = form.right, form.left, form.D.astype(complex)
    S = -1j * G
    W11 = C.conj().T @ D @ C
    W12 = C.conj().T @ (D @ Dm + S)
    W22 = Dm.conj().T @ D @ Dm + Dm.conj().T @ S + S.conj().T @ Dm - beta**2 * D + rho * np.eye(D.shape[0])
    ev22 = np.linalg.eigvalsh(0.5 * (W22 + W22.conj().T))
    if np.abs(ev22).min() <= 1e-13 * np.abs(ev22).max():
        return None
    X1 = np.linalg.solve(W22, W12.conj().T)
    X2 = np.linalg.solve(W22, B.conj().T)
    H = np.block([[A - B @ X1, -B @ X2], [-W11 + W12 @ X1, -A.conj().T + W12 @ X2]])
    lam = np.linalg.eigvals(H)
    slack = tol * (1.0 + np.abs(lam)) + 1e-12 * np.abs(H).sum(axis=0).max()  # and rounding relative to |H|
    near = (np.abs(lam.real) <= slack) & (lam.imag >= -slack)  # omega >= 0 only
    return np.unique(np.maximum(lam[near].imag, 0.0))


@dataclass
class AxisCertificate:
    """A level proven on ``[0, inf]`` and the scalings that prove it.

    Attributes
    ----------
    level : float
        ``mu(M(j omega)) < level`` at every ``omega >= 0`` and at infinity.
    w_binding : float
        Where the level had to be raised last (nan if it was the starting level).
    scalings : list of tuple
        The ``(D, G)`` pairs of the cover.
    lmis : int
        LMIs solved for the cover.
    raises : int
        Times the level was raised.
    """

    level: float
    w_binding: float
    scalings: list
    lmis: int
    raises: int


def _runs(rep: NDArray, bad: NDArray) -> list[tuple[float, float, float]]:
    """Per run of consecutive uncovered pieces: its middle representative and the span to its neighbours."""
    idx = np.flatnonzero(bad)
    if idx.size == 0:
        return []
    groups = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
    last = rep.size - 1
    return [(float(rep[g[g.size // 2]]), float(rep[max(g[0] - 1, 0)]), float(rep[min(g[-1] + 1, last)]))
            for g in groups]


def _popov_many(Ms: NDArray, beta: float, Ds: NDArray, Gs: NDArray) -> NDArray[np.float64]:
    """Largest eigenvalue of ``M^H D M + j (G M - M^H G) - beta^2 D`` per scaling and matrix, ``(nc, nM)``."""
    M, Mh = Ms[None], np.conj(np.swapaxes(Ms, -1, -2))[None]
    D, G = Ds[:, None], Gs[:, None]
    H = Mh @ D @ M + 1j * (G @ M - Mh @ G) - beta**2 * D
    return np.linalg.eigvalsh(0.5 * (H + np.conj(np.swapaxes(H, -1, -2)))).max(axis=-1)


def _popov_pairs(Ms: NDArray, beta: float, Ds: NDArray, Gs: NDArray) -> NDArray[np.float64]:
    """Largest eigenvalue of ``M_k^H D_k M_k + j (G_k M_k - M_k^H G_k) - beta^2 D_k`` for each ``k``."""
    Mh = np.conj(np.swapaxes(Ms, -1, -2))
    H = Mh @ Ds @ Ms + 1j * (Gs @ Ms - Mh @ Gs) - beta**2 * Ds
    return np.linalg.eigvalsh(0.5 * (H + np.conj(np.swapaxes(H, -1, -2)))).max(axis=-1)


def _pieces(points: NDArray) -> NDArray:
    """Representatives of the elementary pieces of ``[0, inf)`` cut at ``points`` (sorted, 0 first).

    Each point is a piece, and so is each open interval between two and the
    interval beyond the last (represented by its midpoint, and by
    ``2 points[-1] + 1``); sorted.
    """
    mids = 0.5 * (points[1:] + points[:-1])
    return np.sort(np.concatenate([points, mids, [2.0 * points[-1] + 1.0]]))


class _Cover:
    """The good sets of the certificates at a level, as the rounds of :func:`certify_level` need them.

    Each round cuts ``[0, inf)`` at the crossings of the usable certificates
    and tests every piece's representative (and infinity) for a certificate
    whose Popov function is negative there. A point's test does not depend
    on the pieces, only on the level: a point found good, or tried in vain
    with the first ``k`` certificates, is kept until the level changes. A
    point is tested first with the certificate good at its nearest point
    before (one batched test), then with the others, the most useful first.
    After a raise, the certificates that covered no point at the lower level
    get no crossings, unless one is good at a point still uncovered (it is
    then used again): a subset of certificates only makes the cover coarser.
    """

    def __init__(self, form: PoleResidueForm, certs: list, beta: float):
        self.form, self.certs, self.beta = form, list(certs), float(beta)
        self.rhos = [_shift(form, *DG) for DG in self.certs]
        self.dnorms = [float(np.linalg.norm(D, 2)) for D, _ in self.certs]
        self.cuts: list[NDArray | None] = []
        self.hits = np.zeros(0, dtype=int)  # points each certificate covered (all levels)
        self.level_hits = np.zeros(0, dtype=int)  # at this level
        self.retired: set[int] = set()
        self.evaluated = 0  # certificates tested at this level
        self.known: dict[float, int] = {}  # point -> certificates tried there in vain (-1: one is good)
        self.tols: list[float] = []
        self.hint_w, self.hint_c = np.zeros(0), np.zeros(0, dtype=int)  # points and a certificate good there

    def tol(self, i: int) -> float:
        """The margin certificate ``i`` needs (rounding, and the shift of the left-out poles)."""
        return 1e-10 * self.beta**2 * self.dnorms[i] + self.rhos[i]

    def add(self, DG: tuple[NDArray, NDArray], M: NDArray) -> bool:
        """Add a certificate found at the matrix ``M``; whether it is good at ``M`` itself."""
        self.certs.append(DG)
        self.rhos.append(_shift(self.form, *DG))
        self.dnorms.append(float(np.linalg.norm(DG[0], 2)))
        return bool(_popov_many(M[None], self.beta, DG[0][None], DG[1][None])[0, 0] < -self.tol(len(self.certs) - 1))

    def raise_to(self, beta: float) -> None:
        """A new level: the crossings and the points' tests are made anew."""
        self.retired |= {i for i in range(self.evaluated) if self.level_hits[i] == 0}
        self.beta, self.cuts, self.known, self.tols = float(beta), [], {}, []
        self.level_hits = np.zeros(0, dtype=int)

    def evaluate(self) -> tuple[NDArray, NDArray]:
        """The pieces' representatives and, for them and infinity (last), whether a certificate is good."""
        form, certs, beta = self.form, self.certs, self.beta
        while True:
            while len(self.cuts) < len(certs):
                i = len(self.cuts)
                self.cuts.append(None if i in self.retired else crossings(form, beta, *certs[i], self.rhos[i]))
            use = np.array([i for i, c in enumerate(self.cuts) if c is not None], dtype=int)
            grow = np.zeros(len(certs) - self.hits.size, dtype=int)
            self.hits = np.concatenate([self.hits, grow])
            self.level_hits = np.concatenate([self.level_hits, np.zeros(len(certs) - self.level_hits.size, int)])
            self.evaluated = len(certs)
            self.tols += [self.tol(i) for i in range(len(self.tols), len(certs))]
            rep = _pieces(np.unique(np.concatenate([[0.0]] + [self.cuts[i] for i in use])))
            points = np.concatenate([rep, [np.inf]])
            tried = np.array([self.known.get(float(w), 0) for w in points])
            good = tried < 0
            todo = np.flatnonzero(~good)
            Ms = np.empty((points.size,) + form.D.shape, dtype=complex)
            fin = todo[todo < rep.size]
            Ms[fin] = form.samples(rep[fin])
            Ms[-1] = form.D
            by = self._test(Ms, points, todo, tried, good, use)
            fresh = by >= 0
            if fresh.any():
                o = np.argsort(np.concatenate([self.hint_w, points[fresh]]), kind="stable")
                self.hint_w = np.concatenate([self.hint_w, points[fresh]])[o]
                self.hint_c = np.concatenate([self.hint_c, by[fresh]])[o]
            for k in todo:
                self.known[float(points[k])] = -1 if good[k] else len(certs)
            if not self._recall(Ms, good):
                return rep, good

    def _test(self, Ms, points, todo, tried, good, use) -> NDArray:
        """Mark ``good`` (in place) where a usable certificate not tried there is good; which one, or -1."""
        certs, beta = self.certs, self.beta
        by = np.full(points.size, -1)
        usable = np.zeros(len(certs), dtype=bool)
        usable[use] = True
        if self.hint_w.size and todo.size:  # first, at once, the certificate good at the nearest point
            hw = self.hint_w
            j = np.clip(np.searchsorted(hw, points[todo]), 1, hw.size) - 1
            right = np.minimum(j + 1, hw.size - 1)
            with np.errstate(invalid="ignore"):  # inf - inf at infinity: its left neighbour
                j = np.where(np.abs(hw[right] - points[todo]) < np.abs(hw[j] - points[todo]), right, j)
            h = self.hint_c[j]
            sel = usable[h] & (tried[todo] <= h)
            pj, ci = todo[sel], h[sel]
            if pj.size:
                ok = _popov_pairs(Ms[pj], beta, np.stack([certs[i][0] for i in ci]),
                                  np.stack([certs[i][1] for i in ci])) < -np.array([self.tols[i] for i in ci])
                good[pj[ok]], by[pj[ok]] = True, ci[ok]
                np.add.at(self.level_hits, ci[ok], 1)
        for i in use[np.argsort(-self.hits[use], kind="stable")]:
            idx = todo[~good[todo] & (tried[todo] <= i)]
            if idx.size:
                ok = _popov_many(Ms[idx], beta, certs[i][0][None], certs[i][1][None])[0] < -self.tols[i]
                good[idx[ok]], by[idx[ok]] = True, i
                self.hits[i] += np.count_nonzero(ok)
                self.level_hits[i] += np.count_nonzero(ok)
        return by

    def _recall(self, Ms: NDArray, good: NDArray) -> bool:
        """Use again the retired certificates good at a point still uncovered (then the tests are redone)."""
        idle = sorted(i for i in self.retired if i < len(self.cuts) and self.cuts[i] is None)
        if not idle or good.all():
            return False
        unc = np.flatnonzero(~good)
        Dr = np.stack([self.certs[i][0] for i in idle])
        Gr = np.stack([self.certs[i][1] for i in idle])
        tr = np.array([self.tol(i) for i in idle])
        back = [i for i, b in zip(idle, (_popov_many(Ms[unc], self.beta, Dr, Gr) < -tr[:, None]).any(axis=1)) if b]
        for i in back:
            self.retired.discard(i)
            self.cuts[i] = crossings(self.form, self.beta, *self.certs[i], self.rhos[i])
        if back:
            self.known, self.tols = {}, []
        return bool(back)


#: Rounds without a failed LMI after which the level is raised by the step.
_STALL = 3


def certify_level(form: PoleResidueForm, blocks: UncertaintyStructure, beta: float, *,
                  rtol: float = 2e-3, scaling_bound: float = 1e4, max_rounds: int = 200,
                  seeds: ArrayLike = (), scalings: list = ()) -> AxisCertificate:
    """Prove ``mu(M(j omega)) < level`` on the whole axis, with ``level >= beta`` as small as found.

    Parameters
    ----------
    form : PoleResidueForm
        ``M`` seen by ``Delta``.
    blocks : UncertaintyStructure or sequence
        The structure.
    beta : float
        Starting level (e.g. the peak of a bound on frequency samples).
    rtol : float, optional
        Where the LMI has no solution at the level, the level is raised to the
        peak of the bound (to the relative step) on a local grid of the
        uncovered interval, by at least the step; and by the step after three
        rounds that do not close the cover, or at once when a new certificate
        has no margin at the frequency where it was found (it covers nothing
        there). The step is ``rtol / 20`` and doubles after each such stall,
        up to ``rtol``.
    scaling_bound : float, optional
        Bound of the LMI's scaling coefficients.
    max_rounds : int, optional
        Rounds of new LMIs (one per run of uncovered pieces).
    seeds : array_like, optional
        Frequencies where optimal scalings are found first (e.g. the peak).
    scalings : list, optional
        Candidate scalings ``(D, G)`` (e.g. those of the LMIs solved on a
        frequency grid), tried before any new LMI.

    Returns
    -------
    AxisCertificate

    Raises
    ------
    RuntimeError
        If no cover is found in ``max_rounds`` rounds (never a silent bound).
    """
    bl = structure_of(blocks)
    q = form.D.shape[0]
    if form.norm_bound == 0 and form.remainder == 0:  # M = 0: mu = 0 everywhere
        return AxisCertificate(0.0, np.nan, [], 0, 0)
    beta = max(float(beta), 1e-12 * (form.norm_bound + form.remainder))
    cover = _Cover(form, [(np.eye(q, dtype=complex), np.zeros((q, q), dtype=complex))]
                   + [(np.asarray(D, dtype=complex), np.asarray(G, dtype=complex)) for D, G in scalings], beta)
    lmis = raises = 0
    w_binding = np.nan
    todo = list(np.asarray(seeds, dtype=float).reshape(-1))
    step, stuck = float(rtol) / 20.0, 0
    for rnd in range(int(max_rounds)):
        rep, good = cover.evaluate()
        covered, inf_ok = good[:-1], bool(good[-1])
        runs = _runs(rep, ~covered)
        need = [(w, w, w) for w in todo] + runs + ([(np.inf,) * 3] if not inf_ok else [])
        todo = []
        if not need:
            return AxisCertificate(beta, w_binding, cover.certs, lmis, raises)
        failed, idle = None, False
        for w, lo, hi in need:
            M = form.D.astype(complex) if np.isinf(w) else form.samples([w])[0]
            DG = optimal_certificate(M, bl, beta, scaling_bound=scaling_bound)
            lmis += 1
            if DG is None:  # no scaling at this level (or the solver failed: the level is raised all the same)
                failed = (w, lo, hi, M)
                break
            # a certificate whose margin at its own frequency is below the shift of the left-out poles
            # covers nothing
            idle |= not cover.add(DG, M)
        stuck = 0 if failed is not None else (_STALL if idle else stuck + 1)
        if failed is not None:
            # the level is below the bound at ``failed``: raise it to the peak of the bound on a local
            # grid over the uncovered run (at least by a step); the next round tries the LMI there again
            w, lo, hi, M = failed
            Ml = M[None] if np.isinf(w) else form.samples(np.unique(np.concatenate([np.linspace(lo, hi, 13), [w]])))
            peak = mu_peak_bound(Ml, bl, rtol=step, scaling_bound=scaling_bound, level=beta)[0]
            beta = max(float(peak), beta * (1.0 + step))
            w_binding, raises = w, raises + 1
            cover.raise_to(beta)
            todo = [w]
        elif stuck >= _STALL:  # the cover closes too slowly at this level (certificates of small margin):
            # raise it by the step, and double the step for the next time (up to rtol), so that a bound
            # that is flat near the level over a wide band is covered in a few rounds
            beta, raises, stuck = beta * (1.0 + step), raises + 1, 0
            cover.raise_to(beta)
            step = min(2.0 * step, float(rtol))
    raise RuntimeError(f"no cover of the frequency axis at level {beta:.6g} after {max_rounds} rounds "
                       f"({lmis} LMIs): the mu bound is not proven between the frequency samples")
