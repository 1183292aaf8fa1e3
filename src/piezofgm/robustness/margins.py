"""Robust stability margins for the real modal uncertainty of a closed loop.

The closed loop of the uncertain beam with a controller is an upper LFT
``F_u(M(s), Delta)``; ``M`` has the uncertainty channels first. For the
structure of real repeated scalars (``delta_k I``, ``|delta_k| <= 1``) and,
optionally, full complex blocks, the loop is stable for every
``Delta`` with ``max_k |delta_k| < k_m`` (the *robust stability margin*) and

.. math:: k_m = 1 / \\sup_\\omega \\mu_\\Delta(M_{11}(j\\omega)) .

An upper bound of the structured singular value gives a *guaranteed* margin
(a lower bound of ``k_m``); a destabilising perturbation gives an upper bound.

Upper bound
-----------
The D-G scaling bound of :mod:`piezofgm.robustness.mu` (every certificate
verified by an independent eigenvalue computation) on a frequency grid gives
a candidate level; :func:`piezofgm.robustness.axis.certify_level` proves a
level at *every* frequency of ``[0, inf]`` (raising the candidate where the
grid missed a peak): finitely many scalings, each valid on intervals found
exactly from the imaginary eigenvalues of a Hamiltonian matrix, cover the
whole axis. The guaranteed margin is ``1 / level``; it holds between the
grid points too.

Lower bound of the margin's upper end
-------------------------------------
:func:`destabilizing_search` closes the LFT with ``k d`` for many directions
``d`` (the vertices of the box, points on its edges, random points on its
surface), scans ``k`` upward from zero, bisects the first crossings and
polishes the best direction locally: a perturbation of size ``k`` exists
that destabilises, so ``k_m <= k``. The scan does not start at the
guarantee, so a destabilising scale below it (a contradiction) can be found.

Models are given as :class:`control.StateSpace` or as their matrices
``(A, B, C, D)``; the ``*_data`` functions return matrices (what the margins
stage passes), the others a :class:`control.StateSpace`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezofgm.models import simulation
from piezofgm.models.interconnect import lower_lft_data, upper_lft_state_matrices
from piezofgm.models.statespace import feedback_plant_data, model_matrices
from piezofgm.models.uncertainty import UncertaintyStructure
from piezofgm.robustness.axis import certify_level, pole_residue_form
from piezofgm.robustness.mu import mu_peak_bound, regularize, structure_of

__all__ = [
    "uncertain_closed_loop",
    "uncertain_closed_loop_data",
    "MarginResult",
    "robust_stability_margin",
    "destabilizing_search",
    "real_blocks_model",
    "real_blocks_data",
]


def uncertain_closed_loop(
    M: control.StateSpace,
    n_delta: int,
    K: control.StateSpace | None = None,
    *,
    extra: control.StateSpace | None = None,
    state_feedback: ArrayLike | None = None,
) -> control.StateSpace:
    """Closed loop seen by ``Delta``: the uncertain beam with a controller.

    Parameters
    ----------
    M : control.StateSpace
        Uncertain reduced model (:class:`piezofgm.lft.UncertainModel` ``.M``):
        inputs ``[w_delta (n_delta), 'V', 'f']``, outputs
        ``[z_delta (n_delta), 'y', 'v_s']``.
    n_delta : int
        Number of uncertainty channels.
    K : control.StateSpace, optional
        SISO output-feedback controller ``V = K v_s`` (positive feedback).
    extra : control.StateSpace, optional
        Modes outside the uncertain model (the truncated modes of the
        full-order model), inputs ``['V', 'f']``, outputs ``['y', 'v_s']``,
        added in parallel.
    state_feedback : array_like, optional
        Instead of ``K``: gain of ``V = -k x`` on the states of ``M``.

    Returns
    -------
    control.StateSpace
        Inputs ``[w_delta, 'f']``, outputs ``[z_delta, 'y', 'V']``: the loop
        closed by :func:`piezofgm.models.interconnect.lower_lft_data` on the
        plant of :func:`piezofgm.models.statespace.feedback_plant_data`.
    """
    import control

    return control.ss(*uncertain_closed_loop_data(M, n_delta, K, extra=extra, state_feedback=state_feedback))


def uncertain_closed_loop_data(
    M, n_delta: int, K=None, *, extra=None, state_feedback: ArrayLike | None = None,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices of :func:`uncertain_closed_loop`, without python-control.

    Parameters
    ----------
    M, K, extra : (A, B, C, D) or control.StateSpace
        As in :func:`uncertain_closed_loop` (matrices, or models).
    n_delta : int
        Number of uncertainty channels.
    state_feedback : array_like, optional
        Instead of ``K``: gain of ``V = -k x`` on the states of ``M``.

    Returns
    -------
    A, B, C, D : ndarray
        Inputs ``[w_delta, f]``, outputs ``[z_delta, y, V]``.

    Examples
    --------
    One undamped mode ``s^2 + 1`` (no uncertainty channel) with the static
    gain ``V = -v_s``, ``b_a = c_s = 1``, gets the stiffness 2:

    >>> import numpy as np
    >>> M = (np.array([[0.0, 1.0], [-1.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 1.0]]),
    ...      np.array([[1.0, 0.0], [1.0, 0.0]]), np.zeros((2, 2)))
    >>> uncertain_closed_loop_data(M, 0, ([], [], [], [[-1.0]]))[0].tolist()
    [[0.0, 1.0], [-2.0, 0.0]]
    """
    q = int(n_delta)
    A, B, C, D = model_matrices(M, "M")
    if B.shape[1] != q + 2 or C.shape[0] != q + 2:
        raise ValueError(f"M must have n_delta + 2 = {q + 2} inputs and outputs")
    if np.any(D[q:, q:] != 0) or np.any(D[:q, q:] != 0) or np.any(D[q:, :q] != 0):
        raise ValueError("M must have no feedthrough outside the uncertainty channels")
    if extra is not None:
        Ae, Be, Ce, _ = model_matrices(extra, "extra")
        nx, ne = A.shape[0], Ae.shape[0]
        A = np.block([[A, np.zeros((nx, ne))], [np.zeros((ne, nx)), Ae]])
        B = np.vstack([B, np.hstack([np.zeros((ne, q)), Be])])
        C = np.hstack([C, np.vstack([np.zeros((q, ne)), Ce])])
    nx = A.shape[0]
    if state_feedback is not None:
        kk = np.asarray(state_feedback, float).reshape(-1)
        k = np.zeros((1, nx))
        k[0, : kk.size] = kk
        P = feedback_plant_data(A, B, C, D, n_delta=q, measurement="states")
        K_data = (np.zeros((0, 0)), np.zeros((0, nx)), np.zeros((1, 0)), -k)
        return lower_lft_data(*P, *K_data, nx, 1)
    K_data = None if K is None else model_matrices(K, "K")
    if K_data is None or K_data[3].shape != (1, 1):
        raise ValueError("K must be a SISO controller (or give state_feedback)")
    P = feedback_plant_data(A, B, C, D, n_delta=q)
    return lower_lft_data(*P, *K_data, 1, 1)


@dataclass
class MarginResult:
    """Robust stability margin of a closed loop.

    Attributes
    ----------
    w : ndarray
        Frequency grid (rad/s), refined around the peak.
    mu_upper : ndarray
        Certified upper bound of ``mu`` at each grid frequency.
    mu_peak : float
        The level proven at every frequency (:func:`piezofgm.robustness.axis.certify_level`;
        at least ``max mu_upper``).
    w_peak : float
        Frequency of the grid's peak, or where the proof last had to raise the level.
    guaranteed_margin : float
        ``1 / mu_peak``: the loop is stable for every ``max |delta| <= margin``.
    destabilizing_scale : float
        Smallest ``max |delta|`` found that destabilises (inf if none).
    destabilizing_delta : ndarray
        That perturbation (normalised deltas per block).
    info : dict
    """

    w: NDArray[np.float64]
    mu_upper: NDArray[np.float64]
    mu_peak: float
    w_peak: float
    guaranteed_margin: float
    destabilizing_scale: float = np.inf
    destabilizing_delta: NDArray[np.float64] | None = None
    info: dict = field(default_factory=dict)


def _closed_state_matrices(A: NDArray, B1: NDArray, C1: NDArray, D11: NDArray,
                           structure: UncertaintyStructure, deltas: NDArray,
                           d11_norm: float | None = None) -> NDArray:
    """State matrices of ``F_u`` for a batch of per-block real deltas ``(S, nblocks)``.

    (:func:`~piezofgm.models.interconnect.upper_lft_state_matrices`; ``d11_norm``:
    ``|D11|_2`` if known).
    """
    return upper_lft_state_matrices(A, B1, C1, D11, structure.channel_values(np.atleast_2d(deltas)), d11_norm)


def _coupling_blocks(A: NDArray, B1: NDArray, C1: NDArray) -> list[NDArray[np.intp]]:
    """Diagonal blocks (:func:`~piezofgm.models.simulation.diagonal_blocks`) shared by every ``A + B1 X C1``."""
    pattern = (A != 0) | ((np.abs(B1) @ np.abs(C1)) != 0)
    return simulation.diagonal_blocks(pattern[None].astype(float))


def _fast_loop(A: NDArray, B1: NDArray, C1: NDArray, keep_rtol: float = 1e-12) -> tuple[NDArray, NDArray, NDArray]:
    """A real modal realisation of the channels' model without its negligible poles (for scanning only).

    ``T^-1 A T`` is block diagonal (``T``: the real and imaginary parts of
    the eigenvectors), and the blocks of the poles whose term
    ``|C1 v| |w B1| / |Re lambda|`` is at most ``keep_rtol`` of the largest
    are cut out (a modal truncation; a pair is kept whole). A perturbation
    found unstable on this model is checked on the full loop before it is
    reported.
    """
    lam, V = np.linalg.eig(A)
    W = np.linalg.solve(V, np.eye(A.shape[0]))
    size = np.linalg.norm(C1 @ V, axis=0) * np.linalg.norm(W @ B1, axis=1) / np.abs(lam.real)
    keep = size > keep_rtol * size.max(initial=0.0)
    cols, kept, seen = [], [], np.zeros(lam.size, bool)
    for i in range(lam.size):
        if seen[i]:
            continue
        if abs(lam[i].imag) > 1e-12 * abs(lam[i]):
            j = int(np.argmin(np.abs(lam - lam[i].conj()) + np.where(np.arange(lam.size) == i, np.inf, 0.0)))
            seen[[i, j]] = True
            kept += [keep[i] or keep[j]] * 2
            cols += [V[:, i].real, V[:, i].imag]
        else:
            seen[i] = True
            kept.append(keep[i])
            cols.append(V[:, i].real)
    T = np.column_stack(cols)
    k = np.array(kept)
    Am = np.linalg.solve(T, A @ T)
    return Am[np.ix_(k, k)], np.linalg.solve(T, B1)[k], (C1 @ T)[:, k]


def _search_directions(nb: int, real: NDArray, samples: int, rng: np.random.Generator, max_vertices: int,
                       extra: NDArray | None) -> tuple[NDArray, NDArray]:
    """Directions on the unit box's surface: the structured ones and random ones.

    Structured: the vertices, points on the edges (one coordinate free, at
    -1/2, 0, 1/2) and the given ``extra``; random: ``samples`` uniform points
    of the surface.
    """
    def norm(d):
        d = np.atleast_2d(np.asarray(d, dtype=float)) * real[None, :]
        d = d[np.abs(d).max(axis=1) > 0]
        return np.unique(np.round(d / np.abs(d).max(axis=1, keepdims=True), 12), axis=0)

    dirs = [np.zeros((0, nb))]
    if 2**nb <= max_vertices:
        vert = np.array(np.meshgrid(*[[-1.0, 1.0]] * nb, indexing="ij")).reshape(nb, -1).T
        dirs.append(vert)
        for i in range(nb):
            for t in (-0.5, 0.0, 0.5):
                e = vert[vert[:, i] > 0].copy()
                e[:, i] = t
                dirs.append(e)
    if extra is not None and np.size(extra):
        dirs.append(np.atleast_2d(np.asarray(extra, dtype=float)))
    d = rng.uniform(-1.0, 1.0, size=(int(samples), nb))
    face = rng.integers(0, nb, size=int(samples))
    rows = np.arange(int(samples))
    d[rows, face] = np.where(d[rows, face] >= 0, 1.0, -1.0)
    return norm(np.vstack(dirs)), norm(d) if samples else np.zeros((0, nb))


def _bisect(unstable, a: NDArray, b: NDArray, dd: NDArray, iterations: int) -> tuple[NDArray, NDArray]:
    """Bisection of ``[a, b]`` (stable at ``a``, unstable at ``b``) for each direction, batched."""
    a, b = a.copy(), b.copy()
    for _ in range(int(iterations)):
        mid = 0.5 * (a + b)
        u = unstable(mid, dd)
        b = np.where(u, mid, b)
        a = np.where(u, a, mid)
    return a, b


def _polish(unstable, d: NDArray, b: float, floor: float, iterations: int) -> tuple[NDArray, float]:
    """Pattern search on the direction: move one coordinate at a time while the first crossing drops.

    A move is kept if the loop is unstable at the current best scale in the
    new direction; its crossing is then bisected in ``[floor, b]``.
    """
    nb = d.size
    for h in (0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001):
        for _ in range(8):
            moves = np.repeat(d[None], 2 * nb, axis=0)
            moves[np.arange(2 * nb), np.tile(np.arange(nb), 2)] += np.repeat([h, -h], nb)
            moves = np.clip(moves, -1.0, 1.0)
            moves = moves[np.abs(moves).max(axis=1) > 0]
            moves /= np.abs(moves).max(axis=1, keepdims=True)
            moves = moves[np.abs(moves - d[None]).max(axis=1) > 0]
            if moves.shape[0] == 0:
                break
            u = unstable(np.full(moves.shape[0], b), moves)
            if not u.any():
                break
            mv = moves[u]
            _, hi = _bisect(unstable, np.full(mv.shape[0], floor), np.full(mv.shape[0], b), mv, iterations)
            j = int(np.argmin(hi))
            if hi[j] >= b * (1.0 - 1e-9):
                break
            d, b = mv[j], float(hi[j])
    return d, b


def destabilizing_search(
    sys,
    blocks: Sequence,
    *,
    k_max: float,
    samples: int = 200,
    rng: np.random.Generator | None = None,
    scan_points: int = 40,
    iterations: int = 40,
    max_vertices: int = 4096,
    refine_best: int = 8,
    directions: ArrayLike | None = None,
    floor: float = 0.0,
) -> tuple[float, NDArray[np.float64] | None]:
    """Smallest destabilising real perturbation found by ray scans from zero, bisection and a local polish.

    Each direction ``d`` (the vertices of the unit box, points on its edges,
    ``directions`` and random points of its surface) is scanned upward from
    zero, ``k d`` for ``k`` on a log grid from ``k_max / 1000`` to ``k_max``;
    the first unstable scan point of a direction brackets its first crossing
    with the last stable one, and the ``refine_best`` earliest are bisected.
    The best is then polished by a pattern search on the direction. The scans
    use a real modal realisation without the poles the uncertainty channels
    do not see (:func:`_fast_loop`); the perturbation returned is checked
    unstable on the full loop.

    Parameters
    ----------
    sys : (A, B, C, D) or control.StateSpace
        Closed loop with the uncertainty channels first (as
        :func:`uncertain_closed_loop_data`); only ``A`` and the channel blocks of
        ``B``, ``C``, ``D`` are used.
    blocks : UncertaintyStructure or sequence
        The structure (complex blocks are held at zero).
    k_max : float
        Largest scale examined (e.g. where a modal parameter would change sign).
    samples : int, optional
        Random directions on the surface of the unit box.
    rng : numpy.random.Generator, optional
        Generator of the random directions (default seeded 0).
    scan_points, iterations : int, optional
        Points of the scan and bisection steps.
    max_vertices : int, optional
        Vertices and edges are tried if there are at most this many vertices.
    refine_best : int, optional
        Directions bisected (those unstable earliest in the scan).
    directions : array_like, optional
        Further directions, shape ``(nd, nblocks)``.
    floor : float, optional
        A scale known to be stable in every direction (e.g. a proven margin):
        the lower end of the polish's bisections. The scans do not use it.

    Returns
    -------
    scale : float
        Smallest destabilising ``max |delta|`` found (inf if none up to ``k_max``).
    delta : ndarray or None
        The destabilising per-block deltas.
    """
    bl = structure_of(blocks)
    q = bl.n_channels
    rng = np.random.default_rng(0) if rng is None else rng
    A, B, C, D = model_matrices(sys)
    B1, C1, D11 = B[:, :q], C[:q], D[:q, :q]
    real = np.array([b.kind == "real" for b in bl])
    structured, rand = _search_directions(len(bl), real, samples, rng, max_vertices, directions)
    dirs = np.vstack([structured, rand])
    start = np.concatenate([np.zeros(structured.shape[0]), np.full(rand.shape[0], float(floor))])
    Af, Bf, Cf = _fast_loop(A, B1, C1, keep_rtol=1e-6)

    d11_norm = float(np.linalg.norm(D11, 2)) if q else 0.0

    def unstable_on(Am, Bm, Cm):
        blocks = _coupling_blocks(Am, Bm, Cm)

        def unstable(scales: NDArray, dd: NDArray) -> NDArray:
            if dd.shape[0] == 0:
                return np.zeros(0, dtype=bool)
            Acl = _closed_state_matrices(Am, Bm, Cm, D11, bl, dd * np.asarray(scales)[:, None], d11_norm)
            return simulation.spectral_abscissa_batch(Acl, blocks) >= 0
        return unstable

    fast, full = unstable_on(Af, Bf, Cf), unstable_on(A, B1, C1)
    ks = float(k_max) * np.geomspace(1e-3, 1.0, int(scan_points))
    if 0 < floor < k_max:
        ks = np.unique(np.concatenate([ks, [floor], floor * (1.0 + np.geomspace(1e-3, 0.3, 12))]))
        ks = ks[ks <= k_max]
    first = np.full(dirs.shape[0], np.inf)
    lo = np.zeros(dirs.shape[0])
    for k in ks:  # upward, each direction until its first unstable point
        todo = ~np.isfinite(first) & (start <= k)
        # the directions bisected are the refine_best earliest: once that many are unstable,
        # the directions unstable later in the scan cannot be among them
        if np.count_nonzero(np.isfinite(first)) >= int(refine_best) or not todo.any():
            break
        u = np.zeros(dirs.shape[0], dtype=bool)
        u[todo] = fast(np.full(todo.sum(), k), dirs[todo])
        first[u] = k
        lo[todo & ~u] = k
    hit = np.flatnonzero(np.isfinite(first))
    if hit.size == 0:
        return np.inf, None
    idx = hit[np.argsort(first[hit], kind="stable")[: int(refine_best)]]
    _, b = _bisect(fast, lo[idx], first[idx], dirs[idx], iterations)
    j = int(np.argmin(b))
    d, scale = _polish(fast, dirs[idx[j]], float(b[j]), min(float(floor), float(b[j])), 25)
    return _on_full_loop(full, d, scale, ks, float(k_max), iterations)


def _on_full_loop(full, d: NDArray, scale: float, ks: NDArray, k_max: float,
                  iterations: int) -> tuple[float, NDArray[np.float64] | None]:
    """The crossing near ``scale`` along ``d`` bisected on the full loop (what is reported).

    The fast model leaves out poles the channels hardly see, so its crossing is
    within a small fraction of the full loop's: a bracket of +-1e-5 is tried
    first; failing that, the full loop is scanned along ``d``.
    """
    br = scale * np.array([1.0 - 1e-5, 1.0 + 1e-5])
    u = full(br, np.repeat(d[None], 2, axis=0))
    if u[1] and not u[0]:
        _, b = _bisect(full, br[:1], br[1:], d[None], iterations)
        return float(b[0]), d * float(b[0])
    grid = np.concatenate([[0.0], ks[ks < br[0]]]) if u[0] else np.concatenate([ks[ks > br[1]], [k_max]])
    uu = full(grid, np.repeat(d[None], grid.size, axis=0)) if grid.size else np.zeros(0, bool)
    if u[0] and not uu.any():  # unstable below the bracket and nowhere on the scan: from the last stable point
        lo, hi = (grid[-1] if grid.size else 0.0), br[0]
    elif uu.any():
        i = int(np.argmax(uu))
        lo, hi = (grid[i - 1] if i else (0.0 if u[0] else br[1])), grid[i]
    else:
        return np.inf, None
    _, b = _bisect(full, np.array([lo]), np.array([hi]), d[None], iterations)
    return float(b[0]), d * float(b[0])


def _regularisation_maps(bl: UncertaintyStructure, epsilon: float) -> tuple[NDArray, NDArray]:
    """``T_out``, ``T_in`` with ``regularize(M, bl, epsilon)[0] = T_out M T_in`` (constant maps)."""
    q = bl.n_channels
    offs = bl.offsets
    ridx = np.array([c for i, b in enumerate(bl) if b.kind == "real" for c in range(offs[i], offs[i + 1])], dtype=int)
    E = np.zeros((q, ridx.size))
    E[ridx, np.arange(ridx.size)] = 1.0
    return np.vstack([np.eye(q), float(epsilon) * np.eye(q)[ridx]]), np.hstack([np.eye(q), E])


def robust_stability_margin(
    sys,
    blocks: Sequence,
    w: ArrayLike,
    *,
    epsilon: float = 0.0,
    refine_points: int = 21,
    refine_passes: int = 2,
    rtol: float = 2e-3,
    add_pole_frequencies: bool = True,
    search_k_max: float | None = None,
    search_samples: int = 200,
    rng: np.random.Generator | None = None,
) -> MarginResult:
    """Guaranteed robust stability margin (mu upper bound proven on the whole axis) and a destabilising bound.

    The D-G bound is first computed on the frequency grid (refined around
    its peak); that peak is then proven, or raised until it is, at *every*
    frequency by :func:`piezofgm.robustness.axis.certify_level` (finitely
    many scalings whose good sets, found exactly from Hamiltonian
    eigenvalues, cover ``[0, inf]``). ``guaranteed_margin = 1 / level``: no
    perturbation with ``max |delta| <= margin`` makes ``I - M(j omega) Delta``
    singular at any frequency, so none destabilises the loop (it is stable at
    ``Delta = 0`` and its poles move continuously).

    Parameters
    ----------
    sys : (A, B, C, D) or control.StateSpace
        Closed loop with the uncertainty channels first (inputs ``w_delta``
        then others, outputs ``z_delta`` then others), asymptotically stable
        at ``Delta = 0``.
    blocks : UncertaintyStructure or sequence
        Structure of ``Delta`` (see :func:`piezofgm.robustness.mu.mu_upper_bound`).
    w : array_like
        Base frequency grid (rad/s); 0 is always added (real poles cross there).
    epsilon : float, optional
        Complex regularisation of the real blocks (:func:`regularize`): the
        bound then covers ``(delta + epsilon delta_c)``, a superset of the
        real box. Default 0: the plain real bound (the proof on the whole
        axis does not need the regularisation's continuity).
    refine_points, refine_passes : int, optional
        Local grids around the current peak.
    rtol : float, optional
        Relative accuracy of the peak on the grid; the proof raises the level
        by steps of ``rtol / 20``.
    add_pole_frequencies : bool, optional
        Add the imaginary parts of the nominal poles inside the grid range.
    search_k_max : float, optional
        Run :func:`destabilizing_search` up to this scale (None: skip).
    search_samples : int, optional
        Random directions of the search.
    rng : numpy.random.Generator, optional
        Generator of the search.

    Returns
    -------
    MarginResult
        ``info`` holds the grid size, the LMIs and level raises of the proof,
        the crossing frequency of the destabilising perturbation and
        ``gap`` (destabilising scale / guaranteed margin).
    """
    bl = structure_of(blocks)
    q = bl.n_channels
    A, B, C, D = model_matrices(sys)
    if A.size and np.linalg.eigvals(A).real.max() >= 0:
        raise ValueError("nominal closed loop is not stable: no robust stability margin")
    w = np.unique(np.abs(np.asarray(w, dtype=float).reshape(-1)))
    grid = [w, [0.0]]
    if add_pole_frequencies and A.size:
        wp = np.abs(np.linalg.eigvals(A).imag)
        grid.append(wp[(wp >= w.min()) & (wp <= w.max())])
    wg = np.unique(np.concatenate(grid))
    B1, C1, D11 = B[:, :q], C[:q], D[:q, :q]
    form = pole_residue_form(A, B1, C1, D11, check_w=wg)
    if epsilon > 0:
        form = form.mapped(*_regularisation_maps(bl, epsilon))
    ba = regularize(np.zeros((q, q)), bl, epsilon)[1]
    sub = (A, B1, C1, D11)

    found: list = []  # the grid's scalings: the first candidates of the proof

    def bound_on(freqs, level=0.0):
        Mw = np.moveaxis(simulation.frequency_samples(sub, freqs), -1, 0)
        return mu_peak_bound(regularize(Mw, bl, epsilon)[0], ba, rtol=rtol, level=level, collect=found)

    def add(wg, levels, freqs, peak):
        """The bound on the new frequencies ``freqs`` (each shown below ``peak`` or raising it)."""
        wl = np.setdiff1d(np.asarray(freqs, dtype=float), wg)
        if wl.size == 0:
            return wg, levels, peak
        pl, _, lv = bound_on(wl, peak)
        wg, levels = np.concatenate([wg, wl]), np.concatenate([levels, lv])
        srt = np.argsort(wg)
        return wg[srt], levels[srt], max(peak, pl)

    peak, _, levels = bound_on(wg)
    for _ in range(int(refine_passes) if refine_points else 0):
        k = int(np.argmax(levels))
        a, b = wg[max(k - 1, 0)], wg[min(k + 1, wg.size - 1)]
        wl = np.setdiff1d(np.linspace(a, b, int(refine_points) + 2)[1:-1], wg)
        if wl.size == 0:
            break
        wg, levels, peak = add(wg, levels, wl, peak)
    k = int(np.argmax(levels))
    grid_peak = float(levels[k])
    cert = certify_level(form, ba, grid_peak, rtol=rtol, scalings=found)
    w_peak = float(wg[k]) if not np.isfinite(cert.w_binding) else float(cert.w_binding)
    if np.isfinite(cert.w_binding):
        wg, levels, _ = add(wg, levels, [cert.w_binding], peak)
    margin = float(1.0 / cert.level) if cert.level > 0 else np.inf
    scale, delta, w_cross = np.inf, None, np.nan
    if search_k_max is not None:
        scale, delta = destabilizing_search(sys, bl, k_max=search_k_max, samples=search_samples, rng=rng,
                                            floor=min(margin, float(search_k_max)))
        if delta is not None:
            Ac = _closed_state_matrices(A, B1, C1, D11, bl, delta[None, :])[0]
            lam = np.linalg.eigvals(Ac)
            w_cross = float(abs(lam[np.argmax(lam.real)].imag))
    return MarginResult(
        w=wg,
        mu_upper=levels,
        mu_peak=float(cert.level),
        w_peak=w_peak,
        guaranteed_margin=margin,
        info={"rtol": rtol, "grid_points": int(wg.size), "epsilon": float(epsilon), "crossing_frequency": w_cross,
              "grid_peak": grid_peak, "proof_lmis": cert.lmis, "proof_raises": cert.raises,
              "proof_scalings": len(cert.scalings), "gap": scale / margin if margin > 0 else np.inf},
        destabilizing_scale=scale,
        destabilizing_delta=delta,
    )


def real_blocks_model(unc) -> tuple[control.StateSpace, UncertaintyStructure]:
    """The uncertain model restricted to its real (modal-parameter) blocks.

    Deleting the channels of the complex (truncation-weight) blocks is closing
    them with ``chi = 0``: the model seen by the real modal uncertainty alone.

    Parameters
    ----------
    unc : piezofgm.models.lft.UncertainModel
        Uncertain model (inputs ``[w_delta..., 'V', 'f']``).

    Returns
    -------
    M : control.StateSpace
        Inputs ``[w_real..., 'V', 'f']``, outputs ``[z_real..., 'y', 'v_s']``.
    structure : UncertaintyStructure
        The real blocks, with their names (``structure.n_channels`` real channels).
    """
    import control

    Mr, real = real_blocks_data(unc.M, unc.structure)
    return control.ss(*Mr), real


def real_blocks_data(M, structure: UncertaintyStructure) -> tuple[tuple[NDArray, ...], UncertaintyStructure]:
    """The matrices of :func:`real_blocks_model`, from the uncertain model's matrices and structure.

    Parameters
    ----------
    M : (A, B, C, D) or control.StateSpace
        Uncertain model (inputs ``[w_delta..., V, f]``; e.g.
        :func:`piezofgm.models.statespace.matrices_from_dataset`).
    structure : UncertaintyStructure
        Its blocks (:func:`piezofgm.models.lft.structure_from_dataset`).

    Returns
    -------
    M : (A, B, C, D)
        Inputs ``[w_real..., V, f]``, outputs ``[z_real..., y, v_s]``.
    structure : UncertaintyStructure
        The real blocks.

    Examples
    --------
    >>> import numpy as np
    >>> from piezofgm.models.uncertainty import UncertaintyStructure
    >>> st = UncertaintyStructure.from_arrays(["real", "complex"], [1, 1], ["omega_1", "trunc_y"])
    >>> M = (-np.eye(1), np.arange(4.0)[None], np.arange(4.0)[:, None], np.zeros((4, 4)))
    >>> (A, B, C, D), real = real_blocks_data(M, st)
    >>> B.tolist(), real.names
    ([[0.0, 2.0, 3.0]], ('omega_1',))
    """
    real, keep = structure.select("real")
    nd = structure.n_channels
    ins = list(keep) + [nd, nd + 1]
    A, B, C, D = model_matrices(M, "M")
    return (A, B[:, ins], C[ins, :], D[np.ix_(ins, ins)]), real
