"""H-infinity norm of a stable continuous-time state-space system.

The norm is computed by the two-step (level-set) algorithm of Bruinsma and
Steinbuch, which alternates between a lower bound evaluated on a set of test
frequencies and the imaginary-axis eigenvalues of a Hamiltonian matrix: the
Hamiltonian ``H(g)`` has an eigenvalue ``j w`` if and only if ``g`` is a
singular value of ``G(j w)``. The algorithm is independent of any LMI or
Riccati-based synthesis and is used to verify synthesised controllers.

References
----------
N. A. Bruinsma and M. Steinbuch, "A fast algorithm to compute the
H-infinity-norm of a transfer function matrix", Systems & Control Letters 14
(1990) 287-293.
S. Boyd, V. Balakrishnan and P. Kabamba, "A bisection method for computing
the H-infinity norm of a transfer matrix and related problems", Mathematics
of Control, Signals and Systems 2 (1989) 207-219.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

__all__ = ["hinf_norm", "hinf_norm_data", "sigma_max_at", "state_space_data"]

#: Relative distance from the imaginary axis below which a Hamiltonian
#: eigenvalue is a candidate crossing (see :func:`hinf_norm`, Notes).
AXIS_TOL = 1e-3


def state_space_data(sys, name: str = "sys") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(A, B, C, D)`` of a continuous-time ``control.StateSpace`` as float arrays.

    Parameters
    ----------
    sys : control.StateSpace or tuple
        System (transfer functions are not accepted: convert them first), or
        its matrices ``(A, B, C, D)`` (checked the same way; python-control is
        then not imported).
    name : str
        Name of the argument, used in error messages.

    Raises
    ------
    TypeError
        If ``sys`` is not a state-space system.
    ValueError
        If ``sys`` is discrete-time or has non-finite or complex entries.

    Examples
    --------
    >>> [M.shape for M in state_space_data(([[-1.0]], [[1.0, 0.0]], [[1.0]], [[0.0, 0.0]]))]
    [(1, 1), (1, 2), (1, 1), (1, 2)]
    """
    if isinstance(sys, tuple) and len(sys) == 4:
        return _checked_matrices(sys, name)
    import control

    if not isinstance(sys, control.StateSpace):
        raise TypeError(f"{name} must be a control.StateSpace, got {type(sys).__name__}")
    dt = getattr(sys, "dt", 0)
    if dt not in (0, None) and dt is not False:
        raise ValueError(f"{name} must be continuous-time (dt = 0), got dt = {dt!r}")
    return _checked_matrices((sys.A, sys.B, sys.C, sys.D), name)


def _checked_matrices(matrices, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` as finite real float arrays of consistent shapes."""
    mats = []
    for label, mat in zip("ABCD", matrices):
        arr = np.asarray(mat)
        if np.iscomplexobj(arr):
            if np.any(arr.imag != 0):
                raise ValueError(f"{name}.{label} has complex entries")
            arr = arr.real
        arr = np.array(arr, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}.{label} has non-finite entries")
        mats.append(arr)
    A, B, C, D = mats
    n = A.shape[0]
    return (A.reshape(n, n), B.reshape(n, D.shape[1]), C.reshape(D.shape[0], n), D)


def sigma_max_at(A, B, C, D, omega) -> np.ndarray:
    """Largest singular value of ``C (j w I - A)^-1 B + D`` at each frequency ``w``.

    ``omega = inf`` gives the largest singular value of ``D``.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    n = A.shape[0]
    out = np.empty(omega.shape)
    eye = np.eye(n)
    for k, w in enumerate(omega):
        if not np.isfinite(w) or n == 0:
            G = D
        else:
            G = C @ np.linalg.solve(1j * w * eye - A, B) + D
        out[k] = np.linalg.norm(G, 2) if G.size else 0.0
    return out


def _balance(A, B, C):
    """Diagonal similarity that balances ``A`` (powers of two, no permutation)."""
    if A.shape[0] == 0:
        return A, B, C
    _, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
    t = scale
    return (A * t[None, :]) / t[:, None], B / t[:, None], C * t[None, :]


def _gramian_balance(A, B, C):
    """Internally balanced realization (equal, diagonal Gramians), if it exists.

    The Hamiltonian of a plant whose inputs and outputs differ by many orders
    of magnitude (metres per volt next to volts per volt) has a norm of 1e7 or
    more in an arbitrary realization, and its eigenvalues lose the accuracy the
    level-set test needs. In balanced coordinates ``B`` and ``C`` carry the same
    weight. Falls back to the diagonal balancing of ``A`` when the Gramians are
    numerically singular (uncontrollable or unobservable states).
    """
    A, B, C = _balance(A, B, C)
    try:
        Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
        Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
        factors = []
        for W in (Wc, Wo):
            e, V = np.linalg.eigh(0.5 * (W + W.T))
            if not np.all(np.isfinite(e)) or e.max() <= 0 or e.min() < 1e-12 * e.max():
                return A, B, C
            factors.append(V * np.sqrt(e))
        Lc, Lo = factors
        U, hsv, Vt = np.linalg.svd(Lo.T @ Lc)
        if hsv.min() <= 1e-12 * hsv.max():
            return A, B, C
        T = (Lc @ Vt.T) / np.sqrt(hsv)
        Ti = (U / np.sqrt(hsv)).T @ Lo.T
    except (np.linalg.LinAlgError, ValueError):
        return A, B, C
    return Ti @ A @ T, Ti @ B, C @ T


def _refine(A, B, C, D, poles, freqs):
    """Best local maximum of sigma_max near each frequency in ``freqs``.

    Each search spans five half-power bandwidths (``|Re p|`` of the pole whose
    damped frequency is nearest) on either side, the width of a resonance peak.
    """
    best, wbest = -np.inf, float(freqs[0])
    for wc in np.unique(np.asarray(freqs, dtype=float)):
        if not np.isfinite(wc):
            continue
        bw = 5.0 * np.abs(poles.real[np.argmin(np.abs(np.abs(poles.imag) - wc))])
        val, wv = _local_max(A, B, C, D, wc, max(wc - bw, 0.0), wc + bw)
        if val > best:
            best, wbest = val, wv
    return best, wbest


def _local_max(A, B, C, D, w0, lo, hi):
    """Maximise sigma_max(G(jw)) on [lo, hi] (bounded scalar search from w0)."""
    from scipy.optimize import minimize_scalar

    if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
        return float(sigma_max_at(A, B, C, D, [w0])[0]), w0
    res = minimize_scalar(
        lambda w: -sigma_max_at(A, B, C, D, [w])[0],
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-10 * max(hi, 1.0)},
    )
    v0 = float(sigma_max_at(A, B, C, D, [w0])[0])
    return (float(-res.fun), float(res.x)) if -res.fun > v0 else (v0, w0)


def _imag_axis_frequencies(A, B, C, D, g, rel_tol):
    """Nonnegative frequencies at which ``g`` is a singular value of G(j w)."""
    n = A.shape[0]
    m = B.shape[1]
    p = C.shape[0]
    R = D.T @ D - g * g * np.eye(m)
    S = D @ D.T - g * g * np.eye(p)
    Ri = np.linalg.inv(R)
    Si = np.linalg.inv(S)
    H = np.block(
        [
            [A - B @ Ri @ D.T @ C, -g * B @ Ri @ B.T],
            [g * C.T @ Si @ C, -A.T + C.T @ D @ Ri @ B.T],
        ]
    )
    ev = np.linalg.eigvals(H)
    scale = max(np.linalg.norm(H, 1), 1e-300)
    on_axis = np.abs(ev.real) <= rel_tol * np.maximum(np.abs(ev), 1e-3 * scale)
    w = np.abs(ev[on_axis].imag)
    return np.unique(np.round(np.sort(w), 14)) if n else np.empty(0)


def hinf_norm(sys, rtol: float = 1e-6, *, max_iter: int = 100) -> tuple[float, float]:
    """H-infinity norm of a stable continuous-time system (Bruinsma-Steinbuch).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time, asymptotically stable system.
    rtol : float, optional
        Relative accuracy of the norm (the returned value is a lower bound
        within a factor ``1 + 2 rtol`` of the true norm).
    max_iter : int, optional
        Maximum number of level-set iterations.

    Returns
    -------
    norm : float
        ``sup_w sigma_max(G(j w))``.
    omega_peak : float
        A frequency (rad/s) where the supremum is attained (``inf`` if the
        supremum is the feedthrough ``sigma_max(D)``, 0 for a static gain).

    Raises
    ------
    ValueError
        If the system is not asymptotically stable (its H-infinity norm as a
        stable operator is then undefined; this function does not return
        ``inf``), or if ``rtol`` is not in (0, 0.1].

    See Also
    --------
    hinf_norm_data : the same on the matrices ``(A, B, C, D)``.

    Examples
    --------
    A lightly damped oscillator ``1 / (s^2 + 2 zeta s + 1)`` peaks at
    ``1 / (2 zeta sqrt(1 - zeta^2))`` at ``omega = sqrt(1 - 2 zeta^2)``:

    >>> import control
    >>> zeta = 0.05
    >>> norm, w = hinf_norm(control.ss(control.tf([1.0], [1.0, 2 * zeta, 1.0])))
    >>> round(norm, 4), round(1 / (2 * zeta * (1 - zeta**2) ** 0.5), 4)
    (10.0125, 10.0125)
    >>> round(w, 4), round((1 - 2 * zeta**2) ** 0.5, 4)
    (0.9975, 0.9975)

    Notes
    -----
    The system is first balanced by a diagonal state similarity and
    normalised by a lower bound of the norm, so that systems with badly scaled
    inputs and outputs (e.g. metres per volt of order 1e-8) are handled.
    Eigenvalues of the Hamiltonian within a relative distance ``1e-3`` of the
    imaginary axis are treated as imaginary. The tolerance is deliberately
    loose: near a sharp resonance the two crossing eigenvalues nearly collide
    and round-off pushes them off the axis by far more than machine precision
    (relative real parts of 1e-5 to 1e-4 are seen on lightly damped plants),
    and a missed crossing would return a lower bound below the norm. Spurious
    candidates only cost an extra evaluation, because every candidate
    frequency and interval midpoint is checked on the frequency response.
    """
    return hinf_norm_data(*state_space_data(sys, "sys"), rtol, max_iter=max_iter)


def hinf_norm_data(A, B, C, D, rtol: float = 1e-6, *, max_iter: int = 100) -> tuple[float, float]:
    """H-infinity norm of the stable continuous-time model ``(A, B, C, D)``: :func:`hinf_norm` on matrices.

    Parameters
    ----------
    A, B, C, D : array_like
        State-space matrices (real, finite), shapes ``(n, n)``, ``(n, m)``,
        ``(p, n)``, ``(p, m)``.
    rtol, max_iter
        As in :func:`hinf_norm`.

    Returns
    -------
    norm, omega_peak : float
        As in :func:`hinf_norm`.

    Raises
    ------
    ValueError
        As :func:`hinf_norm`, or for non-finite or complex matrices.

    Examples
    --------
    The first-order lag ``2 / (s + 1)`` peaks at zero frequency:

    >>> norm, w = hinf_norm_data([[-1.0]], [[1.0]], [[2.0]], [[0.0]])
    >>> round(norm, 6), w
    (2.0, 0.0)
    """
    if not (isinstance(rtol, (int, float)) and 0 < rtol <= 0.1):
        raise ValueError(f"rtol must be a number in (0, 0.1], got {rtol!r}")
    A, B, C, D = _checked_matrices((A, B, C, D), "sys")
    n = A.shape[0]
    if B.shape[1] == 0 or C.shape[0] == 0:
        return 0.0, 0.0
    if n:
        ev = np.linalg.eigvals(A)
        if np.max(ev.real) >= 0:
            raise ValueError(
                "sys is not asymptotically stable (spectral abscissa "
                f"{np.max(ev.real):.3e} >= 0); its H-infinity norm is unbounded"
            )
    else:
        return float(np.linalg.norm(D, 2)), 0.0
    A, B, C = _gramian_balance(A, B, C)
    # Initial lower bound: D, zero frequency and the natural frequencies of the poles.
    cand = [0.0, np.inf]
    cand += list(np.abs(ev))
    cand += list(np.abs(ev.imag[ev.imag > 0]))
    cand = np.array(cand)
    vals = sigma_max_at(A, B, C, D, cand)
    k = int(np.argmax(vals))
    lb, w_peak = float(vals[k]), float(cand[k])
    if lb == 0.0:
        return 0.0, 0.0
    # Normalise so that the norm is of order one.
    s = 1.0 / lb
    Cs, Ds = C * s, D * s
    lbs = 1.0
    for _ in range(max_iter):
        g = (1.0 + 2.0 * rtol) * lbs
        w = _imag_axis_frequencies(A, B, Cs, Ds, g, AXIS_TOL)
        if w.size == 0:
            # No crossing above the bound: accept it only if the resonance
            # nearest the best frequency has no higher point either (a sharp
            # peak can be missed when round-off lifts its crossings off the axis).
            val, wv = _refine(A, B, Cs, Ds, ev, [w_peak])
            if val <= lbs * (1.0 + 0.5 * rtol):
                break
            lbs, w_peak = val, wv
            continue
        if w.size == 1:
            mids = np.array([w[0]])
        else:
            mids = 0.5 * (w[:-1] + w[1:])
            mids = np.concatenate([mids, w])
        v = sigma_max_at(A, B, Cs, Ds, mids)
        j = int(np.argmax(v))
        if v[j] <= lbs * (1.0 + 0.5 * rtol):
            # No candidate improves the bound: either the crossings are
            # artefacts of a tangency, or round-off has displaced them. Search
            # the neighbourhood of the best frequency and of each crossing
            # before accepting the bound.
            best, wbest = _refine(A, B, Cs, Ds, ev, np.concatenate([w, [w_peak]]))
            if best <= lbs * (1.0 + 0.5 * rtol):
                break
            lbs, w_peak = best, wbest
            continue
        lbs, w_peak = float(v[j]), float(mids[j])
    return lbs * lb, w_peak
