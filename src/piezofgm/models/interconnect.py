"""Closing a loop or a linear fractional transformation (LFT): the one routine.

Every closed loop of the project is a *lower* LFT ``F_l(P, K)``: the plant
``P`` has inputs ``[w, u]`` and outputs ``[z, y]`` (the control ``u`` is its
last ``ncon`` inputs, the measurement ``y`` its last ``nmeas`` outputs) and
the controller closes ``u = K y`` (positive feedback, the convention of
:meth:`control.StateSpace.lft` and :func:`control.hinfsyn`):

.. math:: F_l(P, K) = P_{11} + P_{12} K (I - P_{22} K)^{-1} P_{21} .

An *upper* LFT ``F_u(M, Delta)`` closes ``w_delta = Delta z_delta`` on the
*first* ``n_delta`` channels of ``M``; it is the lower LFT of ``M`` with those
channels moved last, so it goes through the same algebra.

:func:`lower_lft_data` is the state-space algebra, on matrices; it broadcasts
over leading batch dimensions (a stack of plants, of controllers, or both), which
the Monte Carlo and the margin search use. :func:`lower_lft` and
:func:`upper_lft` wrap it for :class:`control.StateSpace` models and keep the
signal names of the channels that remain open (python-control is imported by
these wrappers only: the array functions load numpy alone).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "IllPosedLoopError",
    "lower_lft_data",
    "lower_lft",
    "upper_lft_data",
    "upper_lft_state_matrices",
    "upper_lft",
]

#: Condition number of ``I - D_K D_22`` above which a loop is ill-posed.
ILL_POSED_COND = 1e12


class IllPosedLoopError(ValueError):
    """The interconnection is not well posed: ``I - D_K D_22`` is (nearly) singular."""


def _as_stack(name: str, X: ArrayLike) -> NDArray:
    X = np.asarray(X)
    if X.ndim < 2:
        raise ValueError(f"{name} must be a matrix or a stack of matrices, got shape {X.shape}")
    if not np.issubdtype(X.dtype, np.number) or np.issubdtype(X.dtype, np.bool_):
        raise ValueError(f"{name} must be numeric, got dtype {X.dtype}")
    if not np.iscomplexobj(X):
        X = X.astype(float)
    return X


def _check_square(name: str, X: NDArray) -> int:
    if X.shape[-1] != X.shape[-2]:
        raise ValueError(f"{name} must be square, got shape {X.shape[-2:]}")
    return X.shape[-1]


def _check_dims(names: str, X: NDArray, rows: int, cols: int) -> None:
    if X.shape[-2:] != (rows, cols):
        raise ValueError(f"{names} must have shape (..., {rows}, {cols}), got {X.shape}")


def _check_well_posed(E: NDArray, DkD22: NDArray, batch: tuple) -> None:
    """Raise if ``E = I - D_K D_22`` is singular: condition number above
    :data:`ILL_POSED_COND`, or smallest singular value below
    ``max(1, ||D_K D_22||) / ILL_POSED_COND`` (a scalar loop has condition number 1)."""
    sv = np.linalg.svd(E, compute_uv=False)
    scale = np.maximum(1.0, np.linalg.norm(DkD22, 2, axis=(-2, -1)))
    with np.errstate(divide="ignore", invalid="ignore"):
        bad = ~((sv[..., 0] <= ILL_POSED_COND * sv[..., -1]) & (sv[..., -1] * ILL_POSED_COND >= scale))
    if np.any(bad):
        where = "" if not batch else f" (samples {np.argwhere(bad)[:5].tolist()})"
        raise IllPosedLoopError(f"the closed loop is not well-posed: I - Dk D22 is singular{where}")


def lower_lft_data(
    A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike,
    Ak: ArrayLike, Bk: ArrayLike, Ck: ArrayLike, Dk: ArrayLike,
    nmeas: int, ncon: int,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """State-space matrices of the lower LFT ``F_l(P, K)`` (``u = K y``).

    Parameters
    ----------
    A, B, C, D : array_like, shapes (..., n, n), (..., n, nw + ncon), (..., nz + nmeas, n), (..., nz + nmeas, nw + ncon)
        Plant ``P``; the last ``ncon`` inputs are the controls ``u``, the last
        ``nmeas`` outputs the measurements ``y``.
    Ak, Bk, Ck, Dk : array_like, shapes (..., nk, nk), (..., nk, nmeas), (..., ncon, nk), (..., ncon, nmeas)
        Controller ``K`` (``nk = 0`` for a static gain ``u = Dk y``).
    nmeas, ncon : int
        Number of measurements and controls.

    Returns
    -------
    Acl, Bcl, Ccl, Dcl : ndarray
        Closed loop from ``w`` to ``z`` with states ``[x, x_K]``; the leading
        (batch) dimensions are those of the plant and the controller broadcast.

    Raises
    ------
    IllPosedLoopError
        If ``I - D_K D_22`` is singular: condition number above
        :data:`ILL_POSED_COND`, or smallest singular value below
        ``max(1, ||D_K D_22||) / ILL_POSED_COND`` (for any sample of a batch).
    ValueError
        On inconsistent shapes.
    """
    A, B, C, D = (_as_stack(nm, X) for nm, X in zip("ABCD", (A, B, C, D)))
    Ak, Bk, Ck, Dk = (_as_stack(nm, X) for nm, X in zip(("Ak", "Bk", "Ck", "Dk"), (Ak, Bk, Ck, Dk)))
    nmeas, ncon = int(nmeas), int(ncon)
    n = _check_square("A", A)
    nk = _check_square("Ak", Ak)
    if not (0 <= ncon <= B.shape[-1] and 0 <= nmeas <= C.shape[-2]):
        raise ValueError(f"nmeas={nmeas}, ncon={ncon} do not fit a plant with "
                         f"{C.shape[-2]} outputs and {B.shape[-1]} inputs")
    nw, nz = B.shape[-1] - ncon, C.shape[-2] - nmeas
    _check_dims("B", B, n, nw + ncon)
    _check_dims("C", C, nz + nmeas, n)
    _check_dims("D", D, nz + nmeas, nw + ncon)
    _check_dims("Bk", Bk, nk, nmeas)
    _check_dims("Ck", Ck, ncon, nk)
    _check_dims("Dk", Dk, ncon, nmeas)
    mats = (A, B, C, D, Ak, Bk, Ck, Dk)
    batch = np.broadcast_shapes(*(X.shape[:-2] for X in mats))
    A, B, C, D, Ak, Bk, Ck, Dk = (np.broadcast_to(X, batch + X.shape[-2:]) for X in mats)
    B1, B2 = B[..., :, :nw], B[..., :, nw:]
    C1, C2 = C[..., :nz, :], C[..., nz:, :]
    D11, D12 = D[..., :nz, :nw], D[..., :nz, nw:]
    D21, D22 = D[..., nz:, :nw], D[..., nz:, nw:]
    DkD22 = Dk @ D22
    E = np.eye(ncon) - DkD22
    if ncon and np.any(DkD22):
        _check_well_posed(E, DkD22, batch)
    # u = M (C2 x + D21 w) + Ek xk with M = E^-1 Dk, Ek = E^-1 Ck. Products are
    # associated as (X M) Y: callers that iterate on the loop (the D-K
    # iteration of the robust synthesis) see the same last bits for D22 = 0 as
    # the textbook formulas A + B2 Dk C2, B1 + B2 Dk D21, ...
    M = np.linalg.solve(E, Dk)
    Ek = np.linalg.solve(E, Ck)
    B2M, D12M, BkD22 = B2 @ M, D12 @ M, Bk @ D22
    Acl = np.concatenate([
        np.concatenate([A + B2M @ C2, B2 @ Ek], axis=-1),
        np.concatenate([Bk @ C2 + (BkD22 @ M) @ C2, Ak + BkD22 @ Ek], axis=-1),
    ], axis=-2)
    Bcl = np.concatenate([B1 + B2M @ D21, Bk @ D21 + (BkD22 @ M) @ D21], axis=-2)
    Ccl = np.concatenate([C1 + D12M @ C2, D12 @ Ek], axis=-1)
    Dcl = D11 + D12M @ D21
    return Acl, Bcl, Ccl, Dcl


def _matrices(sys: control.StateSpace) -> tuple[NDArray, ...]:
    return tuple(np.asarray(X) for X in (sys.A, sys.B, sys.C, sys.D))


def _static(Delta: ArrayLike, q: int) -> control.StateSpace:
    import control

    Dl = np.asarray(Delta)
    if Dl.shape != (q, q):
        raise ValueError(f"Delta must have shape ({q}, {q}), got {Dl.shape}")
    if np.iscomplexobj(Dl):
        raise ValueError("a complex Delta has no state-space model: use upper_lft_data")
    return control.ss(np.zeros((0, 0)), np.zeros((0, q)), np.zeros((q, 0)), Dl.astype(float))


def lower_lft(
    P: control.StateSpace, K: control.StateSpace, nmeas: int, ncon: int, *, name: str | None = None
) -> control.StateSpace:
    """The closed loop ``F_l(P, K)`` (``u = K y``, positive feedback) as a state-space model.

    Equal to ``P.lft(K, nu=ncon, ny=nmeas)`` of python-control, by explicit
    formulas (:func:`lower_lft_data`) that also accept badly scaled loops.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, controls ``u`` its last ``ncon`` inputs, measurements
        ``y`` its last ``nmeas`` outputs.
    K : control.StateSpace
        Controller with ``nmeas`` inputs and ``ncon`` outputs (same time base as ``P``).
    nmeas, ncon : int
        Number of measurements and controls.
    name : str, optional
        Name of the result.

    Returns
    -------
    control.StateSpace
        Inputs and outputs ``w``, ``z`` with the labels they have in ``P``;
        states those of ``P`` then ``xK_1, ..., xK_nk``.

    Raises
    ------
    IllPosedLoopError
        If ``I - D_K D_22`` is singular.
    ValueError
        If ``K`` does not have ``nmeas`` inputs and ``ncon`` outputs, or the time
        bases differ.
    """
    import control

    if K.ninputs != nmeas or K.noutputs != ncon:
        raise ValueError(f"K must have nmeas={nmeas} inputs and ncon={ncon} outputs, "
                         f"got {K.ninputs} and {K.noutputs}")
    try:
        dt = control.common_timebase(P.dt, K.dt)
    except ValueError:
        raise ValueError(f"P and K have different time bases ({P.dt}, {K.dt})") from None
    Acl, Bcl, Ccl, Dcl = lower_lft_data(*_matrices(P), *_matrices(K), nmeas, ncon)
    nw, nz = P.ninputs - ncon, P.noutputs - nmeas
    kw = {"name": name} if name is not None else {}
    states = list(P.state_labels) + [f"xK_{j + 1}" for j in range(K.nstates)]
    if len(set(states)) != len(states):
        states = None
    if states:
        kw["states"] = states
    return control.ss(Acl, Bcl, Ccl, Dcl, dt,
                      inputs=list(P.input_labels[:nw]), outputs=list(P.output_labels[:nz]), **kw)


def _uncertainty_last(B: NDArray, C: NDArray, D: NDArray, n_delta: int):
    """Move the first ``n_delta`` inputs and outputs last (``F_u`` -> ``F_l``)."""
    pin = np.r_[n_delta: B.shape[-1], 0:n_delta]
    pout = np.r_[n_delta: C.shape[-2], 0:n_delta]
    return B[..., :, pin], C[..., pout, :], D[..., pout, :][..., :, pin]


def upper_lft_data(
    A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, Delta: ArrayLike, n_delta: int,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """State-space matrices of ``F_u(M, Delta)`` for a constant ``Delta``.

    Parameters
    ----------
    A, B, C, D : array_like
        Model ``M`` (shapes as in :func:`lower_lft_data`, optional batch
        dimensions); the first ``n_delta`` inputs/outputs are ``w_delta``/``z_delta``.
    Delta : array_like, real or complex, shape (..., n_delta, n_delta)
        The uncertainty (or a stack of them), ``w_delta = Delta z_delta``.
    n_delta : int
        Number of uncertainty channels.

    Returns
    -------
    Ac, Bc, Cc, Dc : ndarray
        The model from the remaining inputs to the remaining outputs (complex if
        ``Delta`` is); batch dimensions broadcast.

    Raises
    ------
    IllPosedLoopError
        If ``I - Delta D_11`` is singular.
    """
    q = int(n_delta)
    A, B, C, D = (_as_stack(nm, X) for nm, X in zip("ABCD", (A, B, C, D)))
    Dl = _as_stack("Delta", Delta)
    if Dl.shape[-2:] != (q, q):
        raise ValueError(f"Delta must have shape (..., {q}, {q}), got {Dl.shape}")
    if not (0 <= q <= min(B.shape[-1], C.shape[-2])):
        raise ValueError(f"n_delta={q} exceeds the channels of M")
    Bp, Cp, Dp = _uncertainty_last(B, C, D, q)
    lead = Dl.shape[:-2]
    return lower_lft_data(A, Bp, Cp, Dp, np.zeros(lead + (0, 0)), np.zeros(lead + (0, q)),
                          np.zeros(lead + (q, 0)), Dl, q, q)


def upper_lft_state_matrices(A: NDArray, B1: NDArray, C1: NDArray, D11: NDArray, deltas: NDArray,
                             d11_norm: float | None = None) -> NDArray:
    """State matrices ``A + B1 (I - Delta D11)^-1 Delta C1`` of ``F_u(M, Delta)`` for a batch of
    diagonal ``Delta = diag(deltas[s])``: the state matrix of :func:`upper_lft_data`, without its
    general-purpose bookkeeping (a destabilising search evaluates thousands).

    Parameters
    ----------
    A, B1, C1, D11 : ndarray
        ``M``'s state matrix and its uncertainty channels (``B1``: ``(n, q)``, ``C1``: ``(q, n)``).
    deltas : ndarray, shape (S, q)
        The diagonal of each ``Delta``.
    d11_norm : float, optional
        ``||D11||_2`` if known.

    Returns
    -------
    ndarray, shape (S, n, n)

    Raises
    ------
    IllPosedLoopError
        If ``I - Delta D11`` is singular for a sample. With ``max|delta| ||D11|| <= 0.99``
        the singular values of ``I - Delta D11`` lie in ``[0.01, 1.99]`` and the loop is
        well-posed; only the other samples are checked.

    Examples
    --------
    >>> import numpy as np
    >>> upper_lft_state_matrices(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]),
    ...                          np.array([[0.5]]), np.array([[1.0], [-1.0]]))[:, 0, 0].round(4).tolist()
    [1.0, -1.6667]
    """
    vals = np.atleast_2d(np.asarray(deltas, dtype=float))
    q = vals.shape[1]
    Dl = vals[:, :, None] * np.eye(q)[None]
    DkD22 = vals[:, :, None] * D11[None]  # Delta D11 (Delta diagonal)
    E = np.eye(q) - DkD22
    nrm = np.linalg.norm(D11, 2) if d11_norm is None else float(d11_norm)
    doubt = np.flatnonzero(np.abs(vals).max(axis=1, initial=0.0) * nrm > 0.99) if q else []
    if len(doubt) and np.any(DkD22[doubt]):
        _check_well_posed(E[doubt], DkD22[doubt], (len(doubt),))
    return A + (B1 @ np.linalg.solve(E, Dl)) @ C1


def upper_lft(
    M: control.StateSpace, Delta: ArrayLike | control.StateSpace, n_delta: int,
    *, name: str | None = None,
) -> control.StateSpace:
    """The upper LFT ``F_u(M, Delta)``: ``w_delta = Delta z_delta`` on the first channels.

    Parameters
    ----------
    M : control.StateSpace
        Model whose first ``n_delta`` inputs/outputs are ``w_delta``/``z_delta``.
    Delta : array_like or control.StateSpace
        Constant real ``(n_delta, n_delta)`` matrix (a complex one:
        :func:`upper_lft_data`), or a dynamic
        uncertainty with ``n_delta`` inputs and outputs.
    n_delta : int
        Number of uncertainty channels.
    name : str, optional
        Name of the result.

    Returns
    -------
    control.StateSpace
        The remaining inputs and outputs of ``M``, with their labels; states of
        ``M`` (then ``xK_j`` of a dynamic ``Delta``).

    Raises
    ------
    IllPosedLoopError
        If ``I - Delta D_11`` is singular.
    """
    import control

    q = int(n_delta)
    A, B, C, D = _matrices(M)
    Bp, Cp, Dp = _uncertainty_last(B, C, D, q)
    if isinstance(Delta, control.StateSpace):
        Dsys = Delta
    else:
        Dsys = _static(Delta, q)
    Mp = control.ss(A, Bp, Cp, Dp, M.dt,
                    inputs=list(M.input_labels[q:]) + list(M.input_labels[:q]),
                    outputs=list(M.output_labels[q:]) + list(M.output_labels[:q]),
                    states=list(M.state_labels))
    return lower_lft(Mp, Dsys, q, q, name=name)
