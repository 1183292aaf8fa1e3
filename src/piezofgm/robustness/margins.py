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
The D-G scaling bound of :mod:`piezofgm.robustness.mu`, every certificate
verified by an independent eigenvalue computation.

Lower bound of the margin's upper end
-------------------------------------
:func:`destabilizing_search` closes the LFT with ``k d`` for many directions
``d`` (all vertices of the box and random points on its surface) and finds
by bisection the smallest ``k`` that makes the loop unstable: a perturbation
of size ``k`` exists that destabilises, so ``k_m <= k``.

Both bounds are evaluated on a frequency grid (refined around the peak, with
the nominal pole frequencies and the frequency where the destabilising
perturbation found crosses the imaginary axis); the guarantee holds on the
grid, as with MATLAB's ``robstab`` on a frequency grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezofgm.models import simulation
from piezofgm.models.interconnect import lower_lft_data, upper_lft_data
from piezofgm.models.statespace import feedback_plant_data
from piezofgm.models.uncertainty import UncertaintyStructure
from piezofgm.robustness.mu import mu_peak_bound, regularize, structure_of

__all__ = [
    "uncertain_closed_loop",
    "MarginResult",
    "robust_stability_margin",
    "destabilizing_search",
    "real_blocks_model",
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
    q = int(n_delta)
    A, B, C, D = (np.asarray(X, float) for X in (M.A, M.B, M.C, M.D))
    if M.ninputs != q + 2 or M.noutputs != q + 2:
        raise ValueError(f"M must have n_delta + 2 = {q + 2} inputs and outputs")
    if np.any(D[q:, q:] != 0) or np.any(D[:q, q:] != 0) or np.any(D[q:, :q] != 0):
        raise ValueError("M must have no feedthrough outside the uncertainty channels")
    if extra is not None:
        Ae, Be, Ce = (np.asarray(X, float) for X in (extra.A, extra.B, extra.C))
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
        return control.ss(*lower_lft_data(*P, *K_data, nx, 1))
    if K is None or K.ninputs != 1 or K.noutputs != 1:
        raise ValueError("K must be a SISO control.StateSpace (or give state_feedback)")
    P = feedback_plant_data(A, B, C, D, n_delta=q)
    K_data = tuple(np.asarray(X, float) for X in (K.A, K.B, K.C, K.D))
    return control.ss(*lower_lft_data(*P, *K_data, 1, 1))


@dataclass
class MarginResult:
    """Robust stability margin of a closed loop.

    Attributes
    ----------
    w : ndarray
        Frequency grid (rad/s), refined around the peak.
    mu_upper : ndarray
        Certified upper bound of ``mu`` at each frequency.
    mu_peak : float
        ``max mu_upper``.
    w_peak : float
        Frequency of the peak.
    guaranteed_margin : float
        ``1 / mu_peak``: the loop is stable for every ``max |delta| < margin``.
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
                           structure: UncertaintyStructure, deltas: NDArray) -> NDArray:
    """State matrices of ``F_u`` for a batch of per-block real deltas ``(S, nblocks)``."""
    vals = structure.channel_values(np.atleast_2d(deltas))
    Dl = vals[:, :, None] * np.eye(vals.shape[1])[None]
    return upper_lft_data(A, B1, C1, D11, Dl, vals.shape[1])[0]


def destabilizing_search(
    sys: control.StateSpace,
    blocks: Sequence,
    *,
    k_max: float,
    samples: int = 2000,
    rng: np.random.Generator | None = None,
    scan_points: int = 24,
    iterations: int = 30,
    max_vertices: int = 4096,
    refine_best: int = 16,
    k_min: float | None = None,
) -> tuple[float, NDArray[np.float64] | None]:
    """Smallest destabilising real perturbation found by a directional search.

    Parameters
    ----------
    sys : control.StateSpace
        Closed loop with the uncertainty channels first (as
        :func:`uncertain_closed_loop`); only ``A`` and the channel blocks of
        ``B``, ``C``, ``D`` are used.
    blocks : UncertaintyStructure or sequence
        The structure (complex blocks are held at zero).
    k_max : float
        Largest scale examined (e.g. where a modal parameter would change sign).
    samples : int, optional
        Random directions on the surface of the unit box (besides the vertices).
    rng : numpy.random.Generator, optional
        Generator of the random directions (default seeded 0).
    scan_points, iterations : int, optional
        Points of the log-spaced scan in ``k`` (from ``k_min``, default
        ``k_max / 1000``, to ``k_max``) and bisection steps.
    max_vertices : int, optional
        All ``2^nblocks`` vertices are tried if there are at most this many.
    refine_best : int, optional
        The bisection refines the directions that destabilise earliest in
        the scan (this many).
    k_min : float, optional
        Start of the scan (e.g. the guaranteed margin: nothing smaller can
        destabilise).

    Returns
    -------
    scale : float
        Smallest destabilising ``max |delta|`` (inf if none up to ``k_max``).
    delta : ndarray or None
        The destabilising per-block deltas.
    """
    bl = structure_of(blocks)
    nb = len(bl)
    q = bl.n_channels
    rng = np.random.default_rng(0) if rng is None else rng
    A = np.asarray(sys.A, float)
    B1 = np.asarray(sys.B, float)[:, :q]
    C1 = np.asarray(sys.C, float)[:q]
    D11 = np.asarray(sys.D, float)[:q, :q]
    real = np.array([b.kind == "real" for b in bl])
    dirs = []
    if 2**nb <= max_vertices:
        grid = np.array(np.meshgrid(*[[-1.0, 1.0]] * nb, indexing="ij")).reshape(nb, -1).T
        dirs.append(grid)
    d = rng.uniform(-1.0, 1.0, size=(int(samples), nb))
    face = rng.integers(0, nb, size=int(samples))
    d[np.arange(int(samples)), face] = np.sign(d[np.arange(int(samples)), face]) + (d[np.arange(int(samples)), face] == 0)
    dirs.append(d)
    dirs = np.vstack(dirs) * real[None, :]
    dirs = dirs[np.abs(dirs).max(axis=1) > 0]

    def unstable(scales: NDArray, dd: NDArray) -> NDArray:
        # eigenvalues of the irreducible diagonal blocks: a state feedback on the reduced modes
        # leaves the truncated modes in blocks of their own, and only the reduced block is solved
        Acl = _closed_state_matrices(A, B1, C1, D11, bl, dd * scales[:, None])
        return simulation.spectral_abscissa_batch(Acl) >= 0

    k_lo = float(k_max) * 1e-3 if k_min is None else max(float(k_min), 1e-12)
    ks = np.geomspace(k_lo, float(k_max), int(scan_points))
    first = np.full(dirs.shape[0], np.inf)
    lo = np.zeros(dirs.shape[0])
    for k in ks:  # scan (batched over the directions not yet destabilised)
        todo = ~np.isfinite(first)
        # the refined directions are the earliest destabilised: once there are refine_best of
        # them, directions destabilised later in the scan cannot be among them
        if not todo.any() or np.count_nonzero(~todo) >= int(refine_best):
            break
        u = np.zeros(dirs.shape[0], dtype=bool)
        u[todo] = unstable(np.full(todo.sum(), k), dirs[todo])
        first[u] = k
        lo[todo & ~u] = k
    hit = np.isfinite(first)
    if not hit.any():
        return np.inf, None
    # refine the most promising directions only
    idx = np.flatnonzero(hit)
    idx = idx[np.argsort(first[idx], kind="stable")[: int(refine_best)]]
    a, b = lo[idx], first[idx]
    dd = dirs[idx]
    live = np.ones(a.size, dtype=bool)
    for _ in range(int(iterations)):
        # a direction stable up to a scale another destabilises at cannot be the smallest
        live &= a < b.min()
        i = np.flatnonzero(live)
        mid = 0.5 * (a[i] + b[i])
        u = unstable(mid, dd[i])
        b[i] = np.where(u, mid, b[i])
        a[i] = np.where(u, a[i], mid)
    j = int(np.argmin(b))
    return float(b[j]), dd[j] * b[j]


def robust_stability_margin(
    sys: control.StateSpace,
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
    """Guaranteed robust stability margin (mu upper bound) and a destabilising bound.

    Parameters
    ----------
    sys : control.StateSpace
        Closed loop with the uncertainty channels first (inputs ``w_delta``
        then others, outputs ``z_delta`` then others), asymptotically stable
        at ``Delta = 0``.
    blocks : UncertaintyStructure or sequence
        Structure of ``Delta`` (see :func:`piezofgm.robustness.mu.mu_upper_bound`).
    w : array_like
        Base frequency grid (rad/s); 0 is always added (real poles cross there).
    epsilon : float, optional
        Complex regularisation of the real blocks (:func:`regularize`): the
        bound then covers ``(delta + epsilon delta_c)``, a superset of the real
        box, and is continuous in frequency. Default 0: the plain real bound;
        real mu is discontinuous where ``M`` is nearly real, and the frequency
        at which the destabilising search puts a pole on the imaginary axis
        (where mu peaks) is added to the grid instead. A positive epsilon
        needs complex-block scalings of order ``1/epsilon^2`` and can make the
        bound very conservative for lightly damped loops.
    refine_points, refine_passes : int, optional
        Local grids around the current peak.
    rtol : float, optional
        Relative accuracy of the peak.
    add_pole_frequencies : bool, optional
        Add the imaginary parts of the nominal poles inside the grid range.
    search_k_max : float, optional
        Run :func:`destabilizing_search` up to this scale (None: skip). The
        frequency at which the perturbation found puts a pole on the
        imaginary axis, and a +-3 % band around it, join the grid.
    search_samples : int, optional
        Random directions of the search.
    rng : numpy.random.Generator, optional
        Generator of the search.

    Returns
    -------
    MarginResult
    """
    bl = structure_of(blocks)
    q = bl.n_channels
    A = np.asarray(sys.A, float)
    if A.size and np.linalg.eigvals(A).real.max() >= 0:
        raise ValueError("nominal closed loop is not stable: no robust stability margin")
    w = np.unique(np.abs(np.asarray(w, dtype=float).reshape(-1)))
    grid = [w, [0.0]]
    if add_pole_frequencies and A.size:
        wp = np.abs(np.linalg.eigvals(A).imag)
        grid.append(wp[(wp >= w.min()) & (wp <= w.max())])
    wg = np.unique(np.concatenate(grid))
    sub = control.ss(sys.A, np.asarray(sys.B)[:, :q], np.asarray(sys.C)[:q], np.asarray(sys.D)[:q, :q])

    def bound_on(freqs, level=0.0):
        Mw = np.moveaxis(simulation.frequency_samples(sub, freqs), -1, 0)
        Ma, ba = regularize(Mw, bl, epsilon)
        return mu_peak_bound(Ma, ba, rtol=rtol, level=level)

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
    scale, delta, w_cross = np.inf, None, np.nan
    if search_k_max is not None:
        # the destabilising search starts at the margin certified so far: on the grid no smaller
        # perturbation destabilises, and one that does all the same (the grid missed a peak; the
        # crossing frequency below then raises it) is unstable at the first scan point and is
        # bisected from 0. The frequency where its perturbation puts a pole on the imaginary
        # axis is where real mu peaks (it is discontinuous there), so that frequency and a
        # +-3 % band join the grid. 12 scan points over [k_lo, k_max] (a ray can be unstable
        # on a short interval only, which a coarse scan steps over).
        k_lo = min(1.0 / peak if peak > 0 else np.inf, float(search_k_max))
        scale, delta = destabilizing_search(sys, bl, k_max=search_k_max, samples=search_samples, rng=rng,
                                            k_min=k_lo, scan_points=12)
        if delta is not None:
            B1 = np.asarray(sys.B, float)[:, :q]
            C1 = np.asarray(sys.C, float)[:q]
            D11 = np.asarray(sys.D, float)[:q, :q]
            Ac = _closed_state_matrices(A, B1, C1, D11, bl, delta[None, :])[0]
            lam = np.linalg.eigvals(Ac)
            w_cross = float(abs(lam[np.argmax(lam.real)].imag))
            band = np.concatenate([w_cross * (1.0 + np.linspace(-0.03, 0.03, 15)), [w_cross]])
            wg, levels, peak = add(wg, levels, band, peak)
    for _ in range(int(refine_passes) if refine_points else 0):
        k = int(np.argmax(levels))
        a, b = wg[max(k - 1, 0)], wg[min(k + 1, wg.size - 1)]
        wl = np.setdiff1d(np.linspace(a, b, int(refine_points) + 2)[1:-1], wg)
        if wl.size == 0:
            break
        wg, levels, peak = add(wg, levels, wl, peak)
    k = int(np.argmax(levels))
    res = MarginResult(
        w=wg,
        mu_upper=levels,
        mu_peak=float(levels[k]),
        w_peak=float(wg[k]),
        guaranteed_margin=float(1.0 / levels[k]) if levels[k] > 0 else np.inf,
        info={"rtol": rtol, "grid_points": int(wg.size), "epsilon": float(epsilon),
              "crossing_frequency": w_cross},
        destabilizing_scale=scale,
        destabilizing_delta=delta,
    )
    return res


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
    real, keep = unc.structure.select("real")
    ins = list(keep) + [unc.n_delta, unc.n_delta + 1]
    M = unc.M
    Mr = control.ss(M.A, np.asarray(M.B)[:, ins], np.asarray(M.C)[ins, :], np.asarray(M.D)[np.ix_(ins, ins)])
    return Mr, real
