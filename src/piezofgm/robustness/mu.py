"""Upper bound of the structured singular value for real and complex blocks.

``mu(M) <= beta`` if there are block-diagonal Hermitian ``D > 0`` and ``G``
commuting with ``Delta`` (for a real repeated block of size ``r``: full
``r x r`` blocks ``D_k > 0`` and ``G_k``; for a complex full block:
``D_k = d_k I`` and ``G_k = 0``) such that (Fan, Tits & Doyle 1991; Young,
Newlin & Doyle 1995)

.. math:: M^H D M + j (G M - M^H G) - \\beta^2 D \\preceq 0 .

For a fixed ``beta`` this is a linear matrix inequality, solved as a cone
program by Clarabel directly (assembled once per structure; only the columns
that depend on ``M`` and ``beta`` change between solves). :func:`mu_upper_bound`
bisects on ``beta`` per frequency; :func:`mu_peak_bound` bounds the peak over
frequency samples by a best-first search that bisects only the frequencies
that can hold the peak. Each certificate ``(D, G)`` returned by the solver is
verified by an independent eigenvalue computation before ``beta`` is
accepted, so the bound does not rest on the solver's tolerances.

The structure is an :class:`~piezofgm.models.uncertainty.UncertaintyStructure`
(or anything :meth:`~piezofgm.models.uncertainty.UncertaintyStructure.coerce`
reads, such as ``(kind, size)`` pairs); real blocks are repeated scalars.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure
from piezofgm.robustness.cones import _block_cone, _hermitian_basis, _merged_cones, _svec_index
from piezofgm.synthesis.checks import CLARABEL_RETRY

__all__ = ["mu_upper_bound", "mu_peak_bound", "certifies", "regularize", "structure_of", "optimal_certificate",
           "solver_statuses"]


def structure_of(blocks: UncertaintyStructure | Sequence) -> UncertaintyStructure:
    """The structure of ``blocks`` for the mu bounds (real blocks must be repeated scalars).

    Parameters
    ----------
    blocks : UncertaintyStructure or sequence
        A structure, :class:`UncertaintyBlock` objects or ``(kind, size)`` pairs.

    Returns
    -------
    UncertaintyStructure

    Raises
    ------
    ValueError
        For a real block of independent parameters (``repeated=False``, size > 1).
    """
    st = UncertaintyStructure.coerce(blocks)
    for b in st:
        if b.kind == "real" and not b.repeated and b.size > 1:
            raise ValueError(f"block {b.name or b} is a diagonal of independent real parameters: "
                             "the margins handle repeated real scalars (split it into size-1 blocks)")
    return st


#: Clarabel settings of the scaling LMIs: the block-diagonal scaling constraints
#: are kept whole (no chordal splitting into many small cones); loose tolerances
#: and no iterative refinement of the KKT solves, because every certificate is
#: verified independently (:meth:`_MuLMI._check`), so the solver's accuracy only
#: decides which scalings are tried, never what is proven (a tolerance of 1e-7
#: left a third of the solves ``AlmostSolved`` and cost twice the time); one
#: thread (the LMIs are small, and pipeline jobs run in parallel).
_CLARABEL_OPTIONS = {
    "verbose": False,
    "chordal_decomposition_enable": False,
    "max_threads": 1,
    "tol_gap_abs": 1e-5,
    "tol_gap_rel": 1e-5,
    "tol_feas": 1e-5,
    "iterative_refinement_enable": False,
}

#: A solution that does not verify, with its largest eigenvalue ``t`` within this
#: fraction of the largest scaling coefficient of 0 (the solver's tolerance), did
#: not decide feasibility: the LMI is solved again in units of ``beta^2``
#: (:meth:`_MuLMI.unit`).
_INCONCLUSIVE = 1e-5
_TIGHT_TOL = 1e-8


class _MuLMI:
    """The D-G bound's LMI as a Clarabel cone program (assembled once, solved many times).

    Variables ``z = [x, t]`` (``x`` the real coefficients of ``D`` and ``G``
    in the bases of :func:`_hermitian_basis`); minimise ``t`` subject to
    ``sum_k x_k F_k(M, beta) <= t I`` (real embedding) and, per block,
    ``I <= D_k <= bound I``, ``-bound I <= G_k <= bound I``. Only the columns
    of the first cone depend on ``(M, beta)``; the rest is built here. A
    block constraint on a ``1 x 1`` scaling is a linear inequality and one on
    a ``2 x 2`` Hermitian scaling a second-order cone (:func:`_block_cone`);
    larger blocks keep a semidefinite cone.
    """

    def __init__(self, blocks: UncertaintyStructure, bound: float):
        import scipy.sparse as sparse

        self.blocks = blocks
        self.n = sum(b.size for b in blocks)
        self.Db, self.Gb, Dloc, Gloc = _hermitian_basis(blocks)
        nd, ng = len(self.Db), len(self.Gb)
        self.nd, self.ng = nd, ng
        self._Dst = np.stack(self.Db)  # the bases as stacks, (nd, n, n) and (ng, n, n)
        self._Gst = np.stack(self.Gb) if ng else np.zeros((0, self.n, self.n), dtype=complex)
        nz = nd + ng + 1
        N = 2 * self.n
        self._sv = _svec_index(N)
        m0 = self._sv[0].size
        rows, bs, cones = [], [], []  # constant cones: a block of A (rows x nz), b and (kind, dim) each

        def cone(cols: dict, H0: NDArray) -> None:
            """The constraint ``H0 + sum_k z_k cols[k] >= 0`` on a block-sized Hermitian matrix."""
            kind, rows_of = _block_cone(H0.shape[0])
            Ab = np.zeros((rows_of(H0).size, nz))
            for k, E in cols.items():
                Ab[:, k] = -rows_of(E)
            rows.append(Ab)
            bs.append(rows_of(H0))
            cones.append((kind, 2 * H0.shape[0] if kind == "psd" else Ab.shape[0]))  # psd: the matrix size

        for ib, b in enumerate(blocks):
            I = np.eye(b.size)
            dk = {k: E for k, (jb, E) in enumerate(Dloc) if jb == ib}
            cone(dk, -I)                                        # D_k - I >= 0
            cone({k: -E for k, E in dk.items()}, bound * I)     # bound I - D_k >= 0
            gk = {nd + k: E for k, (jb, E) in enumerate(Gloc) if jb == ib}
            if gk:
                cone({k: -E for k, E in gk.items()}, bound * I)  # bound I - G_k >= 0
                cone(gk, bound * I)                             # G_k + bound I >= 0
        ii, jj, wt = self._sv
        self._A_fixed = np.vstack(rows)
        self._t_col = (np.eye(N)[ii, jj] * wt)[:, None]  # column of t in the first cone: -(-I)
        self._b = np.concatenate([np.zeros(m0)] + bs)
        self._cones = _merged_cones([("psd", N)] + cones)
        self._q = np.zeros(nz)
        self._q[-1] = 1.0
        self._P = sparse.csc_matrix((nz, nz))
        # A = [top; fixed] as CSC with the top block's structural nonzeros (those of a generic M; e.g.
        # the real embedding's (i, n + i) entries are 0 for every M): a solve only writes their values
        rng = np.random.default_rng(0)
        generic = rng.standard_normal((self.n, self.n)) + 1j * rng.standard_normal((self.n, self.n))
        F = self.coefficient_matrices(generic, 0.5)
        top = np.hstack([F[:, ii, jj].T * wt[:, None], -self._t_col])
        A = sparse.csc_matrix(np.vstack([top, self._A_fixed]))
        A.sort_indices()
        cols = np.repeat(np.arange(nz), np.diff(A.indptr))
        top = A.indices < m0
        self._A_template = A
        self._A_top = np.flatnonzero(top)                  # where the top block sits in A.data
        self._A_top_index = (A.indices[top], cols[top])    # its (row, column) in the top block
        self._A_top_zero = np.ones((m0, nz), dtype=bool)  # entries of the top block left out
        self._A_top_zero[self._A_top_index] = False
        self._sparse = sparse
        self._settings: dict = {}  # Clarabel settings by tolerance (first attempt, retry)
        self._cone_objects = None  # Clarabel's cones, built at the first solve
        self._cache: list[NDArray] = []
        self.statuses: dict[str, int] = {}

    def _solve(self, M: NDArray, beta: float, tol: float | None = None,
               scaled: bool = False) -> tuple[NDArray | None, float]:
        """Coefficients ``x`` minimising the largest eigenvalue ``t`` of the LMI at ``(M, beta)``, and ``t``.

        ``(None, nan)`` on a solver failure, after one retry with
        :data:`~piezofgm.synthesis.checks.CLARABEL_RETRY` (the problem is always
        feasible: ``t`` is free); ``tol`` overrides the tolerances (below 1e-6
        with iterative refinement); ``scaled``: the cone program in units of
        :meth:`unit` (``t`` is returned in the LMI's own).
        """
        import clarabel

        ii, jj, wt = self._sv
        unit = self.unit(beta) if scaled else 1.0
        F = self.coefficient_matrices(M, beta) / unit  # (nd + ng, N, N)
        top = np.hstack([F[:, ii, jj].T * wt[:, None], -self._t_col])  # s = t svec(I) - sum_k x_k svec(F_k)
        if np.any(top[self._A_top_zero]):  # not generic after all
            A = self._sparse.csc_matrix(np.vstack([top, self._A_fixed]))
        else:
            A = self._A_template.copy()
            A.data[self._A_top] = top[self._A_top_index]
        if tol not in self._settings:
            opts = dict(_CLARABEL_OPTIONS)
            if tol is not None:
                opts.update(tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol, iterative_refinement_enable=tol < 1e-6)
            both = []
            for attempt in (opts, {**opts, **CLARABEL_RETRY, "iterative_refinement_enable": True}):
                settings = clarabel.DefaultSettings()
                for k, v in attempt.items():
                    setattr(settings, k, v)
                both.append(settings)
            self._settings[tol] = both
        if self._cone_objects is None:
            make = {"psd": clarabel.PSDTriangleConeT, "soc": clarabel.SecondOrderConeT,
                    "nonneg": clarabel.NonnegativeConeT}
            self._cone_objects = [make[kind](dim) for kind, dim in self._cones]
        for settings in self._settings[tol]:
            sol = clarabel.DefaultSolver(self._P, self._q, A, self._b, self._cone_objects, settings).solve()
            z = np.asarray(sol.x, dtype=float)
            self.statuses[str(sol.status)] = self.statuses.get(str(sol.status), 0) + 1
            if str(sol.status) in ("Solved", "AlmostSolved") and np.all(np.isfinite(z)):
                return z[:-1], float(z[-1]) * unit
        return None, np.nan

    @staticmethod
    def unit(beta: float) -> float:
        """The scale of ``t`` in the second solve of an undecided LMI at ``beta`` (``M`` of norm 1): ``beta^2``.

        Where ``mu`` is far below ``sigma_max`` (real blocks; the ``G`` terms
        cancel most of ``M^H D M``) the eigenvalues that decide feasibility
        are of the order of ``beta^2 D``; in units of 1 they can sit at the
        solver's tolerance. Dividing the LMI by ``beta^2`` (at least 1e-4)
        measures them against ``beta^2 D`` (the same scalings, another
        scaling of the program): in the paper case's margins it decides
        the LMIs at the peak that the first solve leaves open, whereas for
        other matrices (rank one, ``mu / sigma_max`` about 1e-3) it is the
        worse of the two, which is why it is only the second.
        """
        return max(float(beta) ** 2, 1e-4)

    def _inconclusive(self, M: NDArray, beta: float, x: NDArray | None, t: float, unit: float = 1.0) -> bool:
        """A solution that does not verify with ``t`` (in units of ``unit``) within :data:`_INCONCLUSIVE` of 0."""
        return (x is not None and not self._check(M, beta, x)
                and abs(t) <= _INCONCLUSIVE * unit * np.abs(x).max())

    def _decide(self, M: NDArray, beta: float) -> tuple[NDArray | None, float]:
        """The LMI in units of :meth:`unit`; if that fails or is inconclusive, in units of 1 (kept if it
        verifies); if one of the two failed, once more in units of 1 at :data:`_TIGHT_TOL`."""
        x, t = self._solve(M, beta, scaled=True)
        if x is None or self._inconclusive(M, beta, x, t):
            x2, t2 = self._solve(M, beta)
            if x2 is not None and self._check(M, beta, x2):
                return x2, t2
            if x is None or x2 is None:
                x3, t3 = self._solve(M, beta, tol=_TIGHT_TOL)
                if x3 is not None:
                    return x3, t3
            if x is None:
                return x2, t2
        return x, t

    def coefficient_matrices(self, M: NDArray, beta: float) -> NDArray:
        """Real embeddings ``F_k`` of the LMI's coefficients at ``(M, beta)``, shape ``(nd + ng, N, N)``.

        ``M^H E_k M - beta^2 E_k`` for the D basis, ``j (E_k M - M^H E_k)`` for the G basis.
        """
        Mh = M.conj().T
        H = np.concatenate([Mh @ self._Dst @ M - beta**2 * self._Dst, 1j * (self._Gst @ M - Mh @ self._Gst)])
        H = 0.5 * (H + np.conj(np.swapaxes(H, -1, -2)))
        n = self.n
        F = np.empty((H.shape[0], 2 * n, 2 * n))
        F[:, :n, :n] = F[:, n:, n:] = H.real
        F[:, :n, n:] = -H.imag
        F[:, n:, :n] = H.imag
        return F

    def _check(self, M: NDArray, beta: float, x: NDArray) -> bool:
        """Independent check: the Hermitian LMI with scalings ``x`` is negative definite."""
        D, G = self.scalings(x)
        Mh = M.conj().T
        H = Mh @ D @ M + 1j * (G @ M - Mh @ G) - beta**2 * D
        H = 0.5 * (H + H.conj().T)
        return bool(np.linalg.eigvalsh(D).min() > 0 and np.linalg.eigvalsh(H).max() < 0)

    def _balanced(self, M: NDArray) -> NDArray:
        """Diagonal (Osborne-type) D scaling as coefficients ``x`` (G = 0)."""
        q = self.n
        sizes = [b.size for b in self.blocks]
        owner = np.repeat(np.arange(len(sizes)), sizes)
        d = np.ones(q)
        A = np.abs(M)
        for _ in range(20):
            col = np.sqrt(((A * d[None, :]) ** 2).sum(axis=0)) + 1e-300  # |M D| columns
            row = np.sqrt(((A / d[:, None]) ** 2).sum(axis=1)) + 1e-300
            r = np.sqrt(row / col)
            # constant within complex blocks
            for ib, b in enumerate(self.blocks):
                if b.kind == "complex":
                    r[owner == ib] = np.exp(np.mean(np.log(r[owner == ib])))
            d = d * np.sqrt(r)
        dd = d**2  # D entries (D = diag(d^2) in M^H D M)
        x = np.zeros(self.nd + self.ng)
        for k, Eb in enumerate(self.Db):
            diag = np.real(np.diag(Eb))
            nz = np.flatnonzero(diag)
            if nz.size and np.allclose(np.imag(Eb), 0) and np.count_nonzero(Eb) == nz.size:
                x[k] = dd[nz[0]]
        return x

    def scalings(self, x: NDArray, scale: float = 1.0) -> tuple[NDArray, NDArray]:
        """``(D, G)`` of coefficients ``x`` found for ``M / scale`` (the certificate of ``M``)."""
        D = np.tensordot(x[: self.nd], self._Dst, axes=1)
        G = scale * np.tensordot(x[self.nd : self.nd + self.ng], self._Gst, axes=1)
        return D, G

    def certified(self, M: NDArray, beta: float) -> tuple[bool, tuple[NDArray, NDArray] | None]:
        """True only if a scaling certificate at ``beta`` verifies numerically.

        Cheap candidates are tried first (the last certificates found and,
        for a structure of complex blocks only, a balanced diagonal D); then
        the LMI is solved (with real blocks a D-only scaling certifies where
        the complex bound is below ``beta``, which the bisections of real mu
        hardly ask: none of 328 in the paper case's margins at n = 2). The
        certificate ``(D, G)`` returned is the one of ``M`` itself (not of a
        normalised copy), to be checked at other frequencies by
        :func:`certifies`. If the LMI solution does not certify ``beta``, it
        is returned with ``False``: it certifies the level
        :func:`scaled_bounds` gives.
        """
        scale = np.linalg.norm(M, 2)
        if scale == 0:
            return True, None
        for DG in self._cache:
            if certifies(M[None], beta, *DG)[0]:
                return True, DG
        Mn = M / scale
        bn = beta / scale
        if self.ng == 0:  # with real blocks a D-only scaling hardly ever certifies (G does the work)
            xb = self._balanced(Mn)
            if self._check(Mn, bn, xb):
                return True, self.scalings(xb, scale)
        x, t = self._decide(Mn, bn)
        if x is None:
            return False, None
        DG = self.scalings(x, scale)
        if not self._check(Mn, bn, x):
            return False, DG  # not a certificate at beta, but one at some higher level
        self._cache.insert(0, DG)
        del self._cache[4:]
        return True, DG


    def optimal(self, M: NDArray, beta: float) -> tuple[NDArray, NDArray] | None:
        """Scalings of the LMI's optimum at ``(M, beta)`` if they certify ``beta`` (else :meth:`certified`'s).

        The optimum makes the inequality as negative as the scalings allow,
        which is what a certificate meant to hold on an interval needs.
        """
        scale = np.linalg.norm(M, 2)
        if scale == 0:
            return np.eye(self.n, dtype=complex), np.zeros((self.n, self.n), dtype=complex)
        Mn, bn = M / scale, beta / scale
        x, t = self._decide(Mn, bn)
        if x is not None and self._check(Mn, bn, x):
            return self.scalings(x, scale)
        ok, DG = self.certified(M, beta)  # the optimum did not verify: any certificate will do
        return DG if ok else None


#: Assembled LMIs by structure and scaling bound (reused across calls).
_LMI_CACHE: dict = {}


def _lmi_for(blocks: UncertaintyStructure, bound: float) -> _MuLMI:
    """The assembled D-G LMI of ``blocks`` (built once per structure and bound)."""
    key = (tuple((b.kind, b.size) for b in blocks), float(bound))
    if key not in _LMI_CACHE:
        _LMI_CACHE[key] = _MuLMI(blocks, bound)
    lmi = _LMI_CACHE[key]
    lmi._cache = []
    return lmi


def optimal_certificate(M: NDArray, blocks: UncertaintyStructure | Sequence, beta: float, *,
                        scaling_bound: float = 1e4) -> tuple[NDArray, NDArray] | None:
    """Verified scalings ``(D, G)`` of the D-G LMI's optimum at ``(M, beta)`` (any certificate if the
    optimum does not verify), or None if none proves ``mu(M) < beta``.

    Examples
    --------
    >>> import numpy as np
    >>> D, G = optimal_certificate(np.array([[0.5 + 0j]]), [("real", 1)], 0.6)
    >>> bool(certifies(np.array([[[0.5 + 0j]]]), 0.6, D, G)[0])
    True
    >>> optimal_certificate(np.array([[0.5 + 0j]]), [("real", 1)], 0.4) is None
    True
    """
    return _lmi_for(structure_of(blocks), scaling_bound).optimal(np.asarray(M, dtype=complex), float(beta))


def solver_statuses(reset: bool = False) -> dict[str, int]:
    """Clarabel's statuses (name -> count) of the D-G LMIs solved in this process; ``reset``: count anew."""
    out: dict[str, int] = {}
    for lmi in _LMI_CACHE.values():
        for k, v in lmi.statuses.items():
            out[k] = out.get(k, 0) + v
        if reset:
            lmi.statuses = {}
    return out


def scaled_bounds(Ms: NDArray, D: NDArray, G: NDArray) -> NDArray[np.float64]:
    """The level the scalings ``(D, G)`` certify at each ``M_k`` (an upper bound of ``mu(M_k)``).

    The smallest ``beta`` with ``M^H D M + j (G M - M^H G) - beta^2 D <= 0``:
    the square root of the largest eigenvalue of the pencil
    ``(M^H D M + j (G M - M^H G), D)``. Used to order frequencies and to
    bracket bisections; a level is accepted only after :func:`certifies`.

    Parameters
    ----------
    Ms : ndarray, complex, shape (nw, q, q)
    D, G : ndarray, complex, shape (q, q)

    Returns
    -------
    ndarray, shape (nw,)
        ``inf`` where ``D`` is not positive definite.

    Examples
    --------
    >>> import numpy as np
    >>> scaled_bounds(np.array([[[0.5 + 0j]]]), np.eye(1), np.zeros((1, 1))).round(6).tolist()
    [0.5]
    """
    Ms = np.asarray(Ms, dtype=complex)
    try:
        L = np.linalg.cholesky(0.5 * (D + D.conj().T))
    except np.linalg.LinAlgError:
        return np.full(Ms.shape[0], np.inf)
    Li = np.linalg.inv(L)
    Mh = np.conj(np.swapaxes(Ms, -1, -2))
    A = Li @ (Mh @ D @ Ms + 1j * (G @ Ms - Mh @ G)) @ Li.conj().T
    A = 0.5 * (A + np.conj(np.swapaxes(A, -1, -2)))
    return np.sqrt(np.maximum(np.linalg.eigvalsh(A).max(axis=-1), 0.0))


def certifies(Ms: NDArray, beta: float | NDArray, D: NDArray, G: NDArray) -> NDArray[np.bool_]:
    """Whether the scalings ``(D, G)`` prove ``mu(M_k) < beta`` for each ``M_k``.

    The test of the D-G bound, by eigenvalues: ``D > 0`` and
    ``M^H D M + j (G M - M^H G) - beta^2 D < 0``. A certificate found at one
    frequency often holds at its neighbours, which then need no LMI.

    Parameters
    ----------
    Ms : ndarray, complex, shape (nw, q, q)
    beta : float or ndarray, shape (nw,)
        The level (one, or one per frequency).
    D, G : ndarray, complex, shape (q, q)
        Hermitian scalings commuting with the structure.

    Returns
    -------
    ndarray of bool, shape (nw,)

    Examples
    --------
    >>> import numpy as np
    >>> M = np.array([[[0.5 + 0j]]])
    >>> certifies(M, 0.6, np.eye(1), np.zeros((1, 1))).tolist(), certifies(M, 0.4, np.eye(1), np.zeros((1, 1))).tolist()
    ([True], [False])
    """
    Ms = np.asarray(Ms, dtype=complex)
    ev = np.linalg.eigvalsh(0.5 * (D + D.conj().T))
    if ev.min() <= 0:
        return np.zeros(Ms.shape[0], dtype=bool)
    Mh = np.conj(np.swapaxes(Ms, -1, -2))
    b2 = np.asarray(beta, dtype=float) ** 2
    H = Mh @ D @ Ms + 1j * (G @ Ms - Mh @ G) - np.reshape(b2, (-1, 1, 1)) * D
    H = 0.5 * (H + np.conj(np.swapaxes(H, -1, -2)))
    # strictly negative beyond rounding (relative to the scale of the terms)
    tol = 1e-10 * b2 * ev.max()  # |D|_2 of the positive definite D
    return np.linalg.eigvalsh(H).max(axis=-1) < -tol


def mu_upper_bound(
    M: ArrayLike,
    blocks: Sequence,
    *,
    rtol: float = 1e-3,
    scaling_bound: float = 1e4,
) -> NDArray[np.float64]:
    """D-G scaling upper bound of the structured singular value.

    Parameters
    ----------
    M : array_like, complex, shape (n, n) or (nw, n, n)
        Matrix (or frequency samples of the matrix) seen by ``Delta``.
    blocks : UncertaintyStructure or sequence
        The structure (or :class:`UncertaintyBlock` objects, ``(kind, size)``
        pairs); sizes sum to ``n``.
    rtol : float, optional
        Relative accuracy of the bisection on ``beta``.
    scaling_bound : float, optional
        Bound on the scaling coefficients (keeps the LMI bounded; any feasible
        point certifies, so a bound can only make the result conservative).

    Returns
    -------
    ndarray, shape () or (nw,)
        Certified upper bounds of ``mu(M)`` (each verified by an eigenvalue
        check of the scaled matrix inequality).
    """
    M = np.asarray(M, dtype=complex)
    single = M.ndim == 2
    Ms = M[None] if single else M
    if Ms.ndim != 3 or Ms.shape[1] != Ms.shape[2]:
        raise ValueError(f"M must have shape (n, n) or (nw, n, n), got {M.shape}")
    bl = structure_of(blocks)
    if sum(b.size for b in bl) != Ms.shape[1]:
        raise ValueError(f"block sizes sum to {sum(b.size for b in bl)}, M is {Ms.shape[1]}x{Ms.shape[1]}")
    lmi = _lmi_for(bl, scaling_bound)
    out = np.empty(Ms.shape[0])
    for k, Mk in enumerate(Ms):
        smax = np.linalg.norm(Mk, 2)
        if smax == 0.0:
            out[k] = 0.0
            continue
        hi = smax * (1.0 + 1e-9) + 1e-300  # D = I, G = 0 certifies any beta > sigma_max
        lo = 0.0
        # quick check of a much smaller level first (real mu is often ~0)
        ok, _ = lmi.certified(Mk, 1e-6 * smax)
        if ok:
            out[k] = 1e-6 * smax
            continue
        lo = 1e-6 * smax
        while hi - lo > rtol * hi:
            mid = 0.5 * (lo + hi)
            ok, _ = lmi.certified(Mk, mid)
            if ok:
                hi = mid
            else:
                lo = mid
        out[k] = hi
    return out[0] if single else out



def regularize(M: NDArray, blocks: UncertaintyStructure | Sequence, epsilon: float) -> tuple[NDArray, UncertaintyStructure]:
    """Add a complex part ``epsilon`` to every real block (continuity of mu).

    The real block ``delta I`` becomes ``(delta + epsilon delta_c) I`` with
    ``|delta_c| <= 1`` complex, i.e. the perturbation set grows, so that a bound
    of the regularised problem bounds the real one. Real mu is discontinuous
    in frequency where ``M`` is nearly real; the regularised mu is continuous
    and can be gridded safely.

    Parameters
    ----------
    M : ndarray, complex, shape (..., q, q)
    blocks : sequence
        Structure (real blocks are regularised, complex ones kept).
    epsilon : float
        Relative size of the complex part (>= 0; 0 returns the input).

    Returns
    -------
    M_aug : ndarray, shape (..., q + q_r, q + q_r)
    blocks_aug : UncertaintyStructure
        The original blocks followed by one complex block per real block.
    """
    bl = structure_of(blocks)
    if epsilon < 0:
        raise ValueError(f"epsilon must be >= 0, got {epsilon}")
    if epsilon == 0:
        return np.asarray(M), bl
    M = np.asarray(M, dtype=complex)
    q = M.shape[-1]
    offs = bl.offsets
    ridx = np.concatenate([np.arange(offs[i], offs[i + 1]) for i, b in enumerate(bl) if b.kind == "real"]
                          or [np.zeros(0, dtype=int)])
    # w = w_r + w_c (real part on the original channels, complex part on copies):
    # z = M (w + E w_c), z_c = epsilon z[ridx]
    E = np.zeros((q, ridx.size))
    E[ridx, np.arange(ridx.size)] = 1.0
    top = np.concatenate([M, M @ E], axis=-1)
    bot = epsilon * top[..., ridx, :]
    M_aug = np.concatenate([top, bot], axis=-2)
    extra = [UncertaintyBlock("complex", b.size, repeated=False) for b in bl if b.kind == "real"]
    return M_aug, bl + extra


def _share(Ms: NDArray, DG: tuple[NDArray, NDArray], ub: NDArray) -> None:
    """Lower ``ub`` (in place) to the level the certificate ``DG`` proves at each frequency.

    The level is the pencil value of :func:`scaled_bounds` (raised by 1e-6 for
    rounding); it is taken only where :func:`certifies` confirms it.
    """
    b = scaled_bounds(Ms, *DG) * (1.0 + 1e-6)
    better = np.flatnonzero(b < ub)
    if better.size:
        ok = certifies(Ms[better], b[better], *DG)
        ub[better[ok]] = b[better[ok]]


def mu_peak_bound(
    Ms: ArrayLike, blocks: Sequence, *, rtol: float = 1e-3, scaling_bound: float = 1e4,
    level: float = 0.0, collect: list | None = None,
) -> tuple[float, int, NDArray[np.float64]]:
    """Certified upper bound of ``max_k mu(M_k)`` over frequency samples.

    A best-first search over the frequencies. Each frequency keeps a
    certified upper bound ``ub_k`` (the level a verified scaling certificate
    proves there; ``sigma_max`` to start) and a lower bound ``lb_k`` of its
    D-G bound (a level at which the LMI had no solution). Each step works on
    the frequency of the largest ``ub_k``: if it is not known to lie above
    the best lower bound ``LB`` found so far, one LMI at ``(1 + rtol) LB``
    decides whether it does; otherwise the frequency leads, and the LMI
    bisects its bracket ``[lb_k, ub_k]``. Every certificate found is
    shared: it lowers ``ub`` wherever it proves a lower level (by
    eigenvalues, :func:`certifies`). The search stops when no ``ub_k``
    exceeds ``(1 + rtol) LB`` (or ``level``): the peak is then the D-G
    bound's peak on the samples to ``rtol``, and only the frequencies that
    could hold the peak were bisected.

    Parameters
    ----------
    Ms : array_like, complex, shape (nw, q, q)
    blocks : sequence
        Structure (see :func:`mu_upper_bound`).
    rtol : float, optional
        Relative accuracy of the peak.
    scaling_bound : float, optional
        Bound on the scaling coefficients.
    level : float, optional
        A level already certified elsewhere (e.g. the peak of a coarser grid):
        frequencies below it need only be shown below it.
    collect : list, optional
        The scalings ``(D, G)`` the LMIs return are appended to it.

    Returns
    -------
    peak : float
        Certified bound of ``max_k mu(M_k)`` (at least ``level``).
    k_peak : int
        Index of the frequency that sets it (-1 if none exceeds ``level``).
    levels : ndarray, shape (nw,)
        A certified upper bound of ``mu(M_k)`` at each frequency (tight to
        ``rtol`` where it is the peak; elsewhere at most ``max(peak, level)``).

    Examples
    --------
    >>> import numpy as np
    >>> Ms = np.array([[[0.5 + 0j]], [[-0.8 + 0j]], [[0.3 + 0.4j]]])
    >>> peak, k, levels = mu_peak_bound(Ms, [("real", 1)])
    >>> bool(0.8 <= peak <= 0.8 * 1.001), k
    (True, 1)
    """
    Ms = np.asarray(Ms, dtype=complex)
    bl = structure_of(blocks)
    lmi = _lmi_for(bl, scaling_bound)
    smax = np.linalg.norm(Ms, 2, axis=(1, 2))
    ub = smax * (1.0 + 1e-9)  # D = I, G = 0 certifies any beta > sigma_max
    lb = np.zeros_like(ub)
    level = float(level)
    LB, greedy = 0.0, -1  # best lower bound; frequency whose last step tightened a lot
    for _ in range(64 * ub.size + 64):
        target = max(level, (1.0 + rtol) * LB)
        k = int(np.argmax(ub))
        if ub[k] <= target:
            break
        lo = max(lb[k], LB, level)  # below this the frequency cannot raise the peak
        if lo == 0.0:
            beta = 1e-6 * smax[k]  # real mu is often ~0
        elif level > 0 and lb[k] < level:
            beta = level  # one LMI: is this frequency below the level certified elsewhere?
        else:
            mid = 0.5 * (lo + ub[k])
            beta = max(ub[k] * (1.0 - 0.999 * rtol), mid) if greedy == k else mid
            beta = max(beta, target)
        ok, DG = lmi.certified(Ms[k], beta)
        old = ub[k]
        if ok:
            ub[k] = min(ub[k], beta)
        else:
            lb[k] = max(lb[k], beta)
            LB = max(LB, lb[k])
        if DG is not None:
            _share(Ms, DG, ub)
            if collect is not None:
                collect.append(DG)
        greedy = k if ok and ub[k] < min(old, beta) * (1.0 - 5.0 * rtol) else -1
    peak = float(max(ub.max(), level))
    k_peak = int(np.argmax(ub)) if ub.max() > level else -1
    return peak, k_peak, ub
