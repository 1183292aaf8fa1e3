"""Batched time and frequency responses of linear time-invariant models.

Time responses are exact on a uniform grid: with ``Phi = expm(A dt)`` the
state of a free response is ``x_k = Phi^k x_0``, so no integration error is
made whatever the stiffness of the model (high, heavily damped modes of the
full finite-element model included). The propagation is organised in blocks,
``x_{qL + j} = Phi^j x_{qL}``: the powers ``C Phi^j`` (``j < L``) and the block
states ``x_{qL}`` are built with stacked matrix products over all samples at
once, both by doubling (``[R; R Phi^(2^k)]``, matrix-matrix products), and the
output follows from one batched product. No Python loop runs over samples,
and the loops over powers are ``O(log nt)`` long.

Frequency responses are batched over samples and frequencies through the
eigendecomposition of ``A`` (diagonal resolvent), with a direct solve as
fallback for samples whose eigenvector matrix is ill-conditioned.

Names
-----
The functions return bare arrays of samples on the given grid, and their
names say so (``*_samples``): python-control's ``impulse_response``,
``initial_response`` and ``frequency_response`` return response objects
(``TimeResponseData``, ``FrequencyResponseData``), and a function of the same
name returning an array would read as theirs. ``impulse_samples(sys, t)`` is
``control.impulse_response(sys, t).outputs`` computed exactly on a uniform
grid; ``frequency_samples(sys, w)`` is ``control.frequency_response(sys, w).complex``.

Conventions
-----------
An impulse of magnitude ``m`` in input ``j`` at ``t = 0`` sets
``x(0+) = B[:, j] m``; the response of the feedthrough ``D`` at ``t = 0`` is a
Dirac and is not represented in the sampled output.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezofgm.models.statespace import model_matrices

__all__ = [
    "time_step",
    "eig_batch",
    "propagator_batch",
    "initial_samples_batch",
    "impulse_samples_batch",
    "impulse_samples",
    "initial_samples",
    "frequency_samples",
    "frequency_samples_batch",
    "diagonal_blocks",
    "spectral_abscissa_batch",
    "hinf_norm_grid_batch",
    "cut_divergent",
]


def time_step(t: ArrayLike, *, rtol: float = 1e-9) -> float:
    """Step of a uniform time grid starting at zero.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Time grid; ``t[0]`` must be 0 and the steps equal to within ``rtol``.
    rtol : float, optional
        Relative tolerance on the equality of the steps.

    Returns
    -------
    float
        The step ``dt > 0``.

    Raises
    ------
    ValueError
        If ``t`` is not 1-D, has fewer than two points, does not start at 0
        or is not uniform and increasing.
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D grid with at least two points, got shape {t.shape}")
    if t[0] != 0.0:
        raise ValueError(f"t must start at 0, got t[0] = {t[0]}")
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (t.size - 1)
    if dt <= 0 or not np.allclose(steps, dt, rtol=rtol, atol=0.0):
        raise ValueError("t must be uniform and increasing (equal steps)")
    return float(dt)


def _as_stack(a: ArrayLike, name: str, ndim: int) -> NDArray[np.float64]:
    a = np.asarray(a, dtype=float)
    if a.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimensions (samples first), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


def eig_batch(
    A: ArrayLike,
) -> tuple[NDArray[np.complex128], NDArray[np.complex128], NDArray[np.complex128], NDArray[np.float64]]:
    """Eigendecomposition of a stack of matrices, with the conditioning of each.

    Parameters
    ----------
    A : array_like, shape (S, n, n)

    Returns
    -------
    lam : ndarray, complex, shape (S, n)
        Eigenvalues.
    V : ndarray, complex, shape (S, n, n)
        Right eigenvectors (columns).
    Vinv : ndarray, complex, shape (S, n, n)
        Inverse of ``V`` (NaN for samples where ``V`` is singular).
    cond : ndarray, shape (S,)
        Frobenius-norm condition number ``||V||_F ||V^-1||_F`` (an upper bound
        of the 2-norm one; inf if ``V`` is singular).
    """
    A = _as_stack(A, "A", 3)
    lam, V = np.linalg.eig(A)
    Vinv = np.full(V.shape, np.nan, dtype=complex)
    cond = np.full(A.shape[0], np.inf)
    try:
        Vinv[:] = np.linalg.inv(V)
        ok = np.ones(A.shape[0], dtype=bool)
    except np.linalg.LinAlgError:
        ok = np.zeros(A.shape[0], dtype=bool)
        for s_ in range(A.shape[0]):  # rare: locate the singular samples
            try:
                Vinv[s_] = np.linalg.inv(V[s_])
                ok[s_] = True
            except np.linalg.LinAlgError:
                pass
    with np.errstate(all="ignore"):
        c = np.linalg.norm(V, axis=(1, 2)) * np.linalg.norm(Vinv, axis=(1, 2))
    cond[ok] = np.where(np.isfinite(c[ok]), c[ok], np.inf)
    return lam, V, Vinv, cond


def propagator_batch(
    A: ArrayLike,
    dt: float,
    *,
    eig: tuple | None = None,
    cond_max: float = 1e6,
) -> NDArray[np.float64]:
    """Exact one-step transition matrices ``expm(A dt)`` of a stack of models.

    Well-conditioned samples use the eigendecomposition,
    ``V diag(exp(lam dt)) V^-1`` (cost independent of the stiffness of ``A``);
    the others (eigenvector condition number above ``cond_max``, e.g. nearly
    defective matrices) the scaling-and-squaring Pade algorithm.

    Parameters
    ----------
    A : array_like, shape (S, n, n)
        State matrices.
    dt : float
        Time step, > 0.
    eig : tuple, optional
        ``(lam, V, Vinv, cond)`` from :func:`eig_batch` if already computed.
    cond_max : float, optional
        Largest eigenvector condition number for the diagonal form (its
        relative error is about ``cond * 1e-16``).

    Returns
    -------
    ndarray, shape (S, n, n)
    """
    A = _as_stack(A, "A", 3)
    if A.shape[1] != A.shape[2]:
        raise ValueError(f"A must be square in its last two dimensions, got shape {A.shape}")
    if not dt > 0:
        raise ValueError(f"dt must be > 0, got {dt}")
    lam, V, Vinv, cond = eig_batch(A) if eig is None else eig
    good = cond <= cond_max
    Phi = np.empty(A.shape)
    if good.any():
        E = np.exp(lam[good] * dt)  # (g, n)
        Vg = V[good]
        # V E V^-1 = (V^-T (V E)^T)^T: a batched solve (complex stacked matmul is slow)
        X = np.linalg.solve(np.swapaxes(Vg, 1, 2), np.swapaxes(Vg * E[:, None, :], 1, 2))
        Phi[good] = np.swapaxes(X, 1, 2).real
    if (~good).any():
        import scipy.linalg  # here: only nearly defective matrices need the Pade algorithm

        Phi[~good] = scipy.linalg.expm(A[~good] * dt)
    return Phi


def _block_length(nt: int, p: int, n: int) -> int:
    """Power-of-two block length balancing the two recursions and the product."""
    # cost ~ L p n^2 (rows C Phi^j) + (nt / L) n^2 (block states), plus log2 squarings: L ~ sqrt(nt / p)
    target = np.sqrt(nt / max(p, 1))
    return int(2 ** max(0, int(np.round(np.log2(max(target, 1.0))))))


def initial_samples_batch(
    A: ArrayLike,
    x0: ArrayLike,
    C: ArrayLike,
    t: ArrayLike,
    *,
    propagator: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Free responses ``y(t_k) = C expm(A t_k) x0`` of a stack of models.

    Parameters
    ----------
    A : array_like, shape (S, n, n)
        State matrices.
    x0 : array_like, shape (S, n)
        Initial states.
    C : array_like, shape (S, p, n)
        Output matrices.
    t : array_like, shape (nt,)
        Uniform time grid starting at 0 (see :func:`time_step`).
    propagator : array_like, shape (S, n, n), optional
        ``expm(A dt)`` if already computed (e.g. by :func:`propagator_batch`).

    Returns
    -------
    ndarray, shape (S, p, nt)
        Outputs on the grid, exact up to rounding.
    """
    A = _as_stack(A, "A", 3)
    x0 = _as_stack(x0, "x0", 2)
    C = _as_stack(C, "C", 3)
    S, n, _ = A.shape
    if x0.shape != (S, n):
        raise ValueError(f"x0 must have shape {(S, n)}, got {x0.shape}")
    if C.shape[0] != S or C.shape[2] != n:
        raise ValueError(f"C must have shape ({S}, p, {n}), got {C.shape}")
    dt = time_step(t)
    nt = np.asarray(t).size
    p = C.shape[1]
    if propagator is None:
        Phi = propagator_batch(A, dt)
    else:
        Phi = _as_stack(propagator, "propagator", 3)
        if Phi.shape != A.shape:
            raise ValueError(f"propagator must have shape {A.shape}, got {Phi.shape}")

    L = _block_length(nt, p, n)
    nblocks = -(-nt // L)
    # rows C Phi^j, j = 0..L-1, by doubling, [R; R Phi^(2^k)]: row j p + i is (C Phi^j)[i];
    # the squarings leave Phi^L (L is a power of two)
    R, PhiL = C, Phi
    for _ in range(int(np.log2(L))):
        R = np.concatenate([R, R @ PhiL], axis=1)
        PhiL = PhiL @ PhiL
    # block states x_{qL}, q = 0..nblocks-1, by doubling, [X, Phi^(2^k L) X]: column q
    X, Q = x0[:, :, None], PhiL
    while X.shape[2] < nblocks:
        X = np.concatenate([X, Q @ X[:, :, : nblocks - X.shape[2]]], axis=2)
        if X.shape[2] < nblocks:
            Q = Q @ Q
    # y[s, i, qL + j] = sum_k X[s, k, q] R[s, j p + i, k]: one batched product, then time order (q, j)
    Y = np.matmul(np.swapaxes(X, 1, 2), np.swapaxes(R, 1, 2))  # (S, nblocks, L p)
    Y = np.moveaxis(Y.reshape(S, nblocks, L, p), 3, 1)
    return Y.reshape(S, p, nblocks * L)[:, :, :nt]


def impulse_samples_batch(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    t: ArrayLike,
    *,
    magnitude: float = 1.0,
    propagator: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Impulse responses of a stack of single-input models.

    Parameters
    ----------
    A : array_like, shape (S, n, n)
        State matrices.
    B : array_like, shape (S, n)
        Input columns of the impulsive input.
    C : array_like, shape (S, p, n)
        Output matrices.
    t : array_like, shape (nt,)
        Uniform time grid starting at 0.
    magnitude : float, optional
        Impulse (input units times seconds), default 1.
    propagator : array_like, shape (S, n, n), optional
        ``expm(A dt)`` if already computed.

    Returns
    -------
    ndarray, shape (S, p, nt)
        ``C expm(A t_k) B magnitude``; the Dirac of a feedthrough is omitted.
    """
    B = _as_stack(B, "B", 2)
    return initial_samples_batch(A, B * float(magnitude), C, t, propagator=propagator)


def impulse_samples(
    sys: control.StateSpace, t: ArrayLike, *, input: int = 0, magnitude: float = 1.0
) -> NDArray[np.float64]:
    """Impulse response of a continuous-time state-space model.

    Parameters
    ----------
    sys : control.StateSpace or (A, B, C, D)
        Continuous-time model, or its matrices.
    t : array_like, shape (nt,)
        Uniform time grid starting at 0.
    input : int, optional
        Index of the impulsive input (default 0).
    magnitude : float, optional
        Impulse (input units times seconds), default 1.

    Returns
    -------
    ndarray, shape (n_outputs, nt)
        Exact samples of ``C expm(A t) B[:, input] magnitude`` (the Dirac of
        the feedthrough at ``t = 0`` is not represented).
    """
    A, B, C, _ = model_matrices(sys)
    if not 0 <= int(input) < B.shape[1]:
        raise ValueError(f"input must be in [0, {B.shape[1]}), got {input}")
    if A.shape[0] == 0:
        return np.zeros((C.shape[0], np.asarray(t).size))
    return impulse_samples_batch(A[None], B[None, :, int(input)], C[None], t, magnitude=magnitude)[0]


def initial_samples(sys: control.StateSpace, t: ArrayLike, x0: ArrayLike) -> NDArray[np.float64]:
    """Free response ``C expm(A t) x0`` of a continuous-time model.

    Parameters
    ----------
    sys : control.StateSpace or (A, B, C, D)
        Continuous-time model, or its matrices.
    t : array_like, shape (nt,)
        Uniform time grid starting at 0.
    x0 : array_like, shape (n_states,)
        Initial state.

    Returns
    -------
    ndarray, shape (n_outputs, nt)
    """
    A, _, C, _ = model_matrices(sys)
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if x0.size != A.shape[0]:
        raise ValueError(f"x0 must have {A.shape[0]} entries, got {x0.size}")
    return initial_samples_batch(A[None], x0[None], C[None], t)[0]


def _resolvent_eig(A, B, C, D, w, cond_max):
    """Batched C (jwI - A)^-1 B + D; returns (G, bad) with bad samples flagged."""
    lam, V, Vinv, cond = eig_batch(A)
    bad = ~np.isfinite(cond) | (cond > cond_max)
    G = np.zeros((A.shape[0], C.shape[1], B.shape[2], w.size), dtype=complex)
    good = np.flatnonzero(~bad)
    if good.size:
        CV = np.einsum("gpi,gij->gpj", C[good], V[good])  # (g, p, n)
        ViB = np.einsum("gij,gjm->gim", Vinv[good], B[good])  # (g, n, m)
        R = 1.0 / (1j * w[None, None, :] - lam[good][:, :, None])  # (g, n, nw)
        # G[g, p, m, k] = sum_i CV[g,p,i] ViB[g,i,m] R[g,i,k]
        G[good] = np.einsum("gpi,gim,gik->gpmk", CV, ViB, R, optimize=True) + D[good][..., None]
    return G, bad


def _resolvent_solve(A, B, C, D, w):
    S, n, _ = A.shape
    G = np.empty((S, C.shape[1], B.shape[2], w.size), dtype=complex)
    eye = np.eye(n)
    for k, wk in enumerate(w):  # loop over frequencies only; batched over samples
        X = np.linalg.solve(1j * wk * eye - A, B.astype(complex))
        G[..., k] = C @ X + D
    return G


def frequency_samples_batch(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    D: ArrayLike,
    w: ArrayLike,
    *,
    cond_max: float = 1e8,
) -> NDArray[np.complex128]:
    """Frequency responses ``C (j w I - A)^-1 B + D`` of a stack of models.

    Parameters
    ----------
    A, B, C, D : array_like, shapes (S, n, n), (S, n, m), (S, p, n), (S, p, m)
        State-space matrices, samples first.
    w : array_like, shape (nw,)
        Angular frequencies (rad/s).
    cond_max : float, optional
        Samples whose eigenvector matrix has a condition number above this are
        computed by a direct solve per frequency instead of the diagonal form.

    Returns
    -------
    ndarray, complex, shape (S, p, m, nw)
    """
    A = _as_stack(A, "A", 3)
    B = _as_stack(B, "B", 3)
    C = _as_stack(C, "C", 3)
    D = _as_stack(D, "D", 3)
    w = np.asarray(w, dtype=float).reshape(-1)
    S, n, _ = A.shape
    if B.shape[:2] != (S, n) or C.shape[0] != S or C.shape[2] != n:
        raise ValueError("A, B, C have inconsistent shapes")
    if D.shape != (S, C.shape[1], B.shape[2]):
        raise ValueError(f"D must have shape {(S, C.shape[1], B.shape[2])}, got {D.shape}")
    G, bad = _resolvent_eig(A, B, C, D, w, cond_max)
    if bad.any():
        idx = np.flatnonzero(bad)
        G[idx] = _resolvent_solve(A[idx], B[idx], C[idx], D[idx], w)
    return G


def frequency_samples(sys: control.StateSpace, w: ArrayLike) -> NDArray[np.complex128]:
    """Frequency response of a continuous-time state-space model.

    Parameters
    ----------
    sys : control.StateSpace or (A, B, C, D)
        Continuous-time model, or its matrices.
    w : array_like, shape (nw,)
        Angular frequencies (rad/s).

    Returns
    -------
    ndarray, complex, shape (n_outputs, n_inputs, nw)
        ``C (j w I - A)^-1 B + D``.
    """
    mats = model_matrices(sys)
    w = np.asarray(w, dtype=float).reshape(-1)
    D = mats[3]
    if mats[0].shape[0] == 0:
        return np.repeat(D[..., None].astype(complex), w.size, axis=-1)
    return frequency_samples_batch(*(M[None] for M in mats), w)[0]


def diagonal_blocks(A: ArrayLike) -> list[NDArray[np.intp]]:
    """State sets of the irreducible diagonal blocks shared by a stack of matrices.

    The states of the strongly connected components of the graph with an
    edge ``i -> j`` where ``A[s, i, j] != 0`` for some ``s``: with the
    components in a topological order of that graph, every matrix of the
    stack is block triangular with these diagonal blocks, so its eigenvalues
    are theirs. Decoupled modes
    give one block each; a state feedback that sees the first modes only
    leaves the other modes in blocks of their own.

    Parameters
    ----------
    A : array_like, shape (S, n, n)

    Returns
    -------
    list of ndarray of int
        The states of each block (a partition of ``0..n-1``), ordered by
        their first state.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[[-1.0, 5.0, 0.0], [0.0, -2.0, 0.0], [0.0, 1.0, -3.0]]])
    >>> [b.tolist() for b in diagonal_blocks(A)]
    [[0], [1], [2]]
    """
    import scipy.sparse.csgraph

    A = _as_stack(A, "A", 3)
    pattern = np.any(A != 0.0, axis=0)
    count, labels = scipy.sparse.csgraph.connected_components(pattern, directed=True, connection="strong")
    return sorted((np.flatnonzero(labels == k) for k in range(count)), key=lambda b: int(b[0]))


def spectral_abscissa_batch(A: ArrayLike, blocks: list[NDArray[np.intp]] | None = None) -> NDArray[np.float64]:
    """Largest real part of the eigenvalues of each matrix of a stack.

    The eigenvalues are those of the irreducible diagonal blocks
    (:func:`diagonal_blocks`), one batched :func:`numpy.linalg.eigvals` per
    block size: a stack without such structure is one block (the whole
    matrix); decoupled modes cost a batch of 2 x 2 problems.

    Parameters
    ----------
    A : array_like, shape (S, n, n)
    blocks : list of ndarray of int, optional
        The blocks of :func:`diagonal_blocks` of a stack whose nonzero pattern
        contains that of ``A`` (e.g. of a pattern computed once for many
        calls); default: those of ``A``.

    Returns
    -------
    ndarray, shape (S,)
        ``max Re eig(A[s])``; a model is asymptotically stable iff it is < 0.

    Examples
    --------
    >>> import numpy as np
    >>> A = np.array([[[-1.0, 5.0], [0.0, 2.0]], [[-1.0, 0.0], [0.0, -3.0]]])
    >>> spectral_abscissa_batch(A).tolist()
    [2.0, -1.0]
    """
    A = _as_stack(A, "A", 3)
    S, n = A.shape[0], A.shape[-1]
    out = np.full(S, -np.inf)
    if blocks is None:
        blocks = diagonal_blocks(A) if n > 2 else [np.arange(n)]
    if len(blocks) == 1:
        return np.linalg.eigvals(A).real.max(axis=-1) if n else out
    for size in sorted({b.size for b in blocks}):
        idx = np.stack([b for b in blocks if b.size == size])  # (nb, size)
        sub = A[:, idx[:, :, None], idx[:, None, :]].reshape(-1, size, size)
        out = np.maximum(out, np.linalg.eigvals(sub).real.reshape(S, -1).max(axis=1))
    return out


def hinf_norm_grid_batch(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    D: ArrayLike,
    w: ArrayLike,
    *,
    refine: int = 3,
    refine_points: int = 15,
    candidates: int = 3,
    eig: tuple | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Frequency-grid estimate (a lower bound) of the H-infinity norm, batched.

    The largest singular value is evaluated on the grid ``w`` augmented, per
    sample, with the imaginary parts of its poles (where lightly damped peaks
    sit), then refined ``refine`` times on local grids around the
    ``candidates`` largest local maxima of each sample (close resonances of a
    closed loop give several peaks of similar height). The result is a lower bound of the exact norm and converges to it
    as the grid is refined; it is meant for Monte Carlo statistics, and the
    exact (Hamiltonian) norm is the reference for individual models.

    Parameters
    ----------
    A, B, C, D : array_like, shapes (S, n, n), (S, n, m), (S, p, n), (S, p, m)
        Stable models (the norm of an unstable model is reported as inf).
    w : array_like, shape (nw,)
        Base grid of angular frequencies (rad/s), positive.
    refine : int, optional
        Number of local refinement passes.
    refine_points : int, optional
        Points of each local grid.
    candidates : int, optional
        Local maxima refined per sample.
    eig : tuple, optional
        ``(lam, V, Vinv, cond)`` from :func:`eig_batch` if already computed.

    Returns
    -------
    norm : ndarray, shape (S,)
        Estimated ``max_w sigma_max(G(j w))`` (inf for unstable samples).
    w_peak : ndarray, shape (S,)
        Frequency of the estimated peak (rad/s).
    """
    A = _as_stack(A, "A", 3)
    B = _as_stack(B, "B", 3)
    C = _as_stack(C, "C", 3)
    D = _as_stack(D, "D", 3)
    w = np.unique(np.abs(np.asarray(w, dtype=float).reshape(-1)))
    S = A.shape[0]
    lam_, V, Vinv, _ = eig_batch(A) if eig is None else eig
    unstable = lam_.real.max(axis=-1) >= 0
    # per-sample augmentation with the pole frequencies (same count for all samples)
    wp = np.sort(np.abs(lam_.imag), axis=-1)  # (S, n)

    def sigma_max(G):  # G (S, p, m, k) -> (S, k)
        p, m = G.shape[1], G.shape[2]
        if p == 1 or m == 1:
            return np.sqrt(np.sum(np.abs(G) ** 2, axis=(1, 2)))
        return np.linalg.svd(np.moveaxis(G, -1, 1), compute_uv=False)[..., 0]

    CV = np.einsum("spi,sij->spj", C, V)
    ViB = np.einsum("sij,sjm->sim", Vinv, B)

    p_out, m_in = C.shape[1], B.shape[2]
    # residues: res[s, (p, m), i] = CV[s, p, i] ViB[s, i, m]
    res = (CV[:, :, None, :] * np.swapaxes(ViB, 1, 2)[:, None, :, :]).reshape(S, p_out * m_in, -1)

    def eval_grid(Wg):  # Wg (S, k) per-sample grids
        R = 1.0 / (1j * Wg[:, None, :] - lam_[:, :, None])
        G = np.einsum("sqi,sik->sqk", res, R).reshape(S, p_out, m_in, -1) + D[..., None]
        return sigma_max(G)

    base = np.broadcast_to(w, (S, w.size))
    Wg = np.sort(np.concatenate([base, wp], axis=1), axis=1)
    vals = eval_grid(Wg)
    rows = np.arange(S)
    nk = Wg.shape[1]
    # candidate peaks: the largest local maxima of each sample's grid values
    padded = np.concatenate([np.full((S, 1), -np.inf), vals, np.full((S, 1), -np.inf)], axis=1)
    is_max = (padded[:, 1:-1] >= padded[:, :-2]) & (padded[:, 1:-1] >= padded[:, 2:])
    score = np.where(is_max, vals, -np.inf)
    cand = np.argsort(-score, axis=1)[:, : int(candidates)]
    best = vals.max(axis=1)
    wbest = Wg[rows, np.argmax(vals, axis=1)]
    frac = np.linspace(0.0, 1.0, int(refine_points))
    for c in range(cand.shape[1]):
        kc = cand[:, c]
        lo = Wg[rows, np.clip(kc - 1, 0, nk - 1)]
        hi = Wg[rows, np.clip(kc + 1, 0, nk - 1)]
        for _ in range(int(refine)):
            Wl = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
            vl = eval_grid(Wl)
            kl = np.argmax(vl, axis=1)
            better = vl[rows, kl] > best
            best = np.where(better, vl[rows, kl], best)
            wbest = np.where(better, Wl[rows, kl], wbest)
            step = (hi - lo) / (int(refine_points) - 1)
            centre = Wl[rows, kl]
            lo, hi = np.maximum(centre - step, 0.0), centre + step
    # also the limit w -> infinity (feedthrough)
    dinf = sigma_max(D[..., None])[:, 0]
    best = np.maximum(best, dinf)
    best = np.where(unstable, np.inf, best)
    return best, wbest


def cut_divergent(
    t: ArrayLike,
    y: ArrayLike,
    v: ArrayLike,
    reference_peak: float,
    factor: float = 10.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Cut the time response of an unstable loop where it diverges.

    The response is set to NaN from the first sample where ``|y|`` exceeds
    ``factor * reference_peak`` or ``y`` or ``v`` is not finite; before that
    sample it is unchanged.

    Parameters
    ----------
    t : array_like, shape (nt,)
        Time grid (s).
    y, v : array_like, shape (nt,)
        Output and second signal (e.g. the control voltage) of the same run.
    reference_peak : float
        Peak of a reference response (e.g. ``max |y|`` of the open loop), > 0.
    factor : float, optional
        Divergence threshold relative to ``reference_peak`` (default 10).

    Returns
    -------
    y_cut, v_cut : ndarray
        Copies of ``y`` and ``v``, NaN from the divergence on.
    t_cut : float
        Time of the first cut sample, NaN if nothing was cut.
    """
    t = np.asarray(t, dtype=float)
    y = np.array(y, dtype=float)
    v = np.array(v, dtype=float)
    if t.ndim != 1 or y.shape != t.shape or v.shape != t.shape:
        raise ValueError(f"t, y and v must be 1-D of one length, got shapes {t.shape}, {y.shape}, {v.shape}")
    if not (np.isfinite(reference_peak) and reference_peak > 0):
        raise ValueError(f"reference_peak must be positive and finite, got {reference_peak}")
    if not (np.isfinite(factor) and factor > 0):
        raise ValueError(f"factor must be positive and finite, got {factor}")
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(y) | ~np.isfinite(v) | (np.abs(y) > factor * reference_peak)
    if not bad.any():
        return y, v, float("nan")
    k0 = int(np.argmax(bad))
    y[k0:] = np.nan
    v[k0:] = np.nan
    return y, v, float(t[k0])
