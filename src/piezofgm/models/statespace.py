"""Modal state-space models, closed loops and generalized plants.

The modal equations of the beam (paper Eqs. 21-24),

.. math:: \\ddot\\eta_i + 2\\zeta_i\\omega_i\\dot\\eta_i + \\omega_i^2\\eta_i
          = b_{a,i} V + b_{f,i} f, \\qquad
          y = \\sum_i c_{y,i}\\eta_i, \\qquad v_s = \\sum_i c_{s,i}\\eta_i ,

become a :class:`control.StateSpace` with states
``[eta_1, eta_1_dot, ..., eta_m, eta_m_dot]``, inputs ``['V', 'f']``
(actuator volts, disturbance newtons) and outputs ``['y', 'v_s']`` (tip
deflection in metres, sensor volts). The *full-order* model keeps every
flexural mode the finite-element model gives; the *reduced* model the first
``reduction.modes``.

Generalized plants for the H-infinity designs
---------------------------------------------
The paper's criterion (Eq. 39) penalises only the deflection ``y`` and the
measurement carries no noise. The resulting problem is singular in both
directions (``D12 = 0``, ``D21 = 0``): its infimum is approached only by
controllers whose gain grows without bound. Two regularising channels make it
regular, with a physical meaning:

* **control effort** ``z_V = rho * V`` with ``rho = effort_weight`` in m/V:
  one volt of actuator voltage costs as much as ``rho`` metres of tip
  deflection;
* **sensor noise** ``v_meas = v_s + nu * n`` with ``nu = noise_weight`` in
  volts: a unit of the normalised noise input ``n`` weighs as much as one
  newton of tip force, and enters the sensor as ``nu`` volts.

Defaults of the paper case (``control.effort_weight``, ``control.noise_weight``)
and the criterion behind them: ``rho = 1e-7`` m/V is the largest weight of the
decade grid 1e-6, 1e-7, 1e-8 (i.e. the least voltage) with which the nominal
design at ``control.n_reference`` lowers the first-mode peak of ``|T_fy|`` by
at least 6 dB (1e-6 m/V gives 0.1 dB: the actuator authority of the
piezoelectric layer, about 7e-6 modal units per volt, is small, so a useful
damping of the first mode needs large voltages). The cheap-control floor of
the norm, ``rho |b_f1 / b_a1|``, explains the scale. ``nu = 1e-3`` V is
three orders below the sensor voltage per newton at the first resonance; the
achieved norm changes by less than 1 % between 1e-4 and 1e-1 V, so the value
regularises ``D21`` without shaping the design.

The nominal plant (:func:`nominal_plant`) has ``w = [f, n]``, ``u = V``,
``z = [y, z_V]`` and measurement ``v_meas``; the robust plant
(:func:`robust_plant`) prepends the uncertainty channels of the LFT model
(:mod:`piezofgm.lft`) and of the truncation weights ``e(s)``
(:mod:`piezofgm.errorbound`).

Sign convention: as :func:`control.hinfsyn` and ``P.lft(K)``, positive
feedback ``V = K v_meas``.

Matrices and models
-------------------
Every model function has an array form that takes and returns the
matrices ``(A, B, C, D)`` in the signal layout above (:func:`modal_model`,
:func:`closed_loop_data`, :func:`plant_data`, :func:`matrices_to_dataset`,
:func:`matrices_from_dataset`): the pipeline's stages pass these, and only
they, so that a stage job never imports python-control. The functions that
return a :class:`control.StateSpace` (with named signals) wrap them and
import python-control when called.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from piezofgm.beam.modal import ModalData
from piezofgm.models.interconnect import lower_lft, lower_lft_data
from piezofgm.models.storage import (  # noqa: F401  (the models' storage, named here too)
    matrices_from_dataset,
    matrices_to_dataset,
    statespace_from_dataset,
    statespace_to_dataset,
)

__all__ = [
    "INPUTS",
    "OUTPUTS",
    "select_modes",
    "modal_matrices",
    "modal_model",
    "modal_state_space",
    "closed_loop",
    "closed_loop_data",
    "feedback_plant_data",
    "spectral_abscissa",
    "is_stable",
    "nominal_plant",
    "robust_plant",
    "plant_data",
    "statespace_to_dataset",
    "statespace_from_dataset",
    "matrices_to_dataset",
    "matrices_from_dataset",
    "state_labels",
    "model_matrices",
]

#: Input names of the beam models: actuator voltage (V), tip force (N).
INPUTS = ("V", "f")
#: Output names of the beam models: tip deflection (m), sensor voltage (V).
OUTPUTS = ("y", "v_s")



def select_modes(n_modes: int, modes: int | Sequence[int] | None) -> NDArray[np.intp]:
    """0-based indices of the modes a model keeps.

    Parameters
    ----------
    n_modes : int
        Number of modes available.
    modes : None, int or sequence of int
        ``None``: all modes; an int ``m``: the first ``m``; a sequence: those
        0-based indices (unique, in range).

    Returns
    -------
    ndarray of int
        The selected indices.

    Raises
    ------
    ValueError
        If ``modes`` asks for modes that do not exist.
    """
    if modes is None:
        return np.arange(n_modes)
    if isinstance(modes, (int, np.integer)):
        if not 1 <= int(modes) <= n_modes:
            raise ValueError(f"modes must be in 1..{n_modes}, got {modes}")
        return np.arange(int(modes))
    idx = np.asarray(list(modes), dtype=np.intp)
    if idx.ndim != 1 or idx.size == 0:
        raise ValueError("modes must be a non-empty sequence of indices")
    if np.any(idx < 0) or np.any(idx >= n_modes) or np.unique(idx).size != idx.size:
        raise ValueError(f"modes must be unique indices in 0..{n_modes - 1}, got {list(idx)}")
    return idx


def modal_matrices(
    omega: ArrayLike,
    zeta: ArrayLike,
    b_actuator: ArrayLike,
    b_force: ArrayLike,
    c_output: ArrayLike,
    c_sensor: ArrayLike,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """State-space matrices of decoupled second-order modes (paper Eqs. 23-24).

    Parameters
    ----------
    omega : array_like, shape (m,) or (S, m)
        Natural frequencies (rad/s), > 0 (a batch of ``S`` samples gives
        stacks of matrices).
    zeta : array_like, shape as ``omega``
        Damping ratios, >= 0.
    b_actuator, b_force : array_like, shape as ``omega``
        Modal input per actuator volt and per newton of disturbance force.
    c_output, c_sensor : array_like, shape as ``omega``
        Tip deflection (m) and sensor voltage (V) per unit modal coordinate.

    Returns
    -------
    A : ndarray, shape (..., 2m, 2m)
        Block diagonal, ``A_i = [[0, 1], [-omega_i^2, -2 zeta_i omega_i]]``.
    B : ndarray, shape (..., 2m, 2)
        Columns ``V``, ``f``.
    C : ndarray, shape (..., 2, 2m)
        Rows ``y``, ``v_s``.
    D : ndarray, shape (..., 2, 2)
        Zero.
    """
    arrs = [np.atleast_1d(np.asarray(a, dtype=float)) for a in
            (omega, zeta, b_actuator, b_force, c_output, c_sensor)]
    shape = arrs[0].shape
    names = ("omega", "zeta", "b_actuator", "b_force", "c_output", "c_sensor")
    if len(shape) > 2:
        raise ValueError(f"omega must have shape (m,) or (S, m), got {shape}")
    for name, a in zip(names, arrs):
        if a.shape != shape:
            raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite")
    w, z, ba, bf, cy, cs = arrs
    if np.any(w <= 0):
        raise ValueError("omega must be > 0")
    if np.any(z < 0):
        raise ValueError("zeta must be >= 0")
    lead, m = shape[:-1], shape[-1]
    i = np.arange(m)
    A = np.zeros(lead + (2 * m, 2 * m))
    B = np.zeros(lead + (2 * m, 2))
    C = np.zeros(lead + (2, 2 * m))
    A[..., 2 * i, 2 * i + 1] = 1.0
    A[..., 2 * i + 1, 2 * i] = -(w**2)
    A[..., 2 * i + 1, 2 * i + 1] = -2.0 * z * w
    B[..., 2 * i + 1, 0] = ba
    B[..., 2 * i + 1, 1] = bf
    C[..., 0, 2 * i] = cy
    C[..., 1, 2 * i] = cs
    return A, B, C, np.zeros(lead + (2, 2))


def _state_names(idx: Sequence[int]) -> list[str]:
    names = []
    for i in idx:
        names += [f"eta_{i + 1}", f"eta_{i + 1}_dot"]
    return names


def _one_case(modal: ModalData, modes) -> NDArray[np.intp]:
    if not isinstance(modal, ModalData):
        raise TypeError(f"modal must be a ModalData (or ModalResult), got {type(modal).__name__}")
    if modal.batch_size is not None:
        raise ValueError(f"modal is a batch of {modal.batch_size} samples: a state-space model "
                         "holds one case, pass modal.sample(i)")
    return select_modes(modal.n_modes, modes)


def modal_model(modal: ModalData, modes: int | Sequence[int] | None = None) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices of :func:`modal_state_space`, without python-control.

    Parameters
    ----------
    modal : ModalData
        Modal data of one case.
    modes : None, int or sequence of int, optional
        As in :func:`modal_state_space`.

    Returns
    -------
    A, B, C, D : ndarray
        Inputs ``[V, f]`` (:data:`INPUTS`), outputs ``[y, v_s]``
        (:data:`OUTPUTS`), states ``[eta_k, eta_k_dot, ...]`` of the kept modes.

    Examples
    --------
    >>> from piezofgm.beam.modal import ModalData
    >>> A, B, C, D = modal_model(ModalData([2.0], [0.1], [0.5], [1.0], [3.0], [4.0]))
    >>> A.tolist(), B.tolist()
    ([[0.0, 1.0], [-4.0, -0.4]], [[0.0, 0.0], [0.5, 1.0]])
    """
    idx = _one_case(modal, modes)
    return modal_matrices(*(getattr(modal, f)[idx] for f in
                            ("omega", "zeta", "b_actuator", "b_force", "c_output", "c_sensor")))


def state_labels(modal: ModalData, modes: int | Sequence[int] | None = None) -> list[str]:
    """State names of :func:`modal_model` (``eta_k``, ``eta_k_dot``, k the 1-based mode number)."""
    return _state_names(_one_case(modal, modes))


def modal_state_space(modal: ModalData, modes: int | Sequence[int] | None = None) -> control.StateSpace:
    """Modal state-space model of the beam with named signals.

    Parameters
    ----------
    modal : ModalData
        Modal data of one case (a :class:`piezofgm.beam.modal.ModalResult`, or
        one sample ``batch.sample(i)`` of a batch).
    modes : None, int or sequence of int, optional
        ``None`` (default): all modes (the full-order model); ``m``: the first
        ``m`` modes (the reduced model); a sequence: those 0-based indices.

    Returns
    -------
    control.StateSpace
        States ``eta_k, eta_k_dot`` (k the 1-based mode number), inputs
        ``['V', 'f']``, outputs ``['y', 'v_s']``.

    Raises
    ------
    TypeError
        If ``modal`` is not a :class:`ModalData`.
    ValueError
        If ``modal`` is a batch (take one sample) or ``modes`` does not exist.

    Examples
    --------
    One mode with ``omega = 2 rad/s``: the static tip deflection per newton is
    ``c_y b_f / omega^2`` (here ``3 * 1 / 4``).

    >>> from piezofgm.beam.modal import ModalData
    >>> m = ModalData([2.0], [0.1], [0.5], [1.0], [3.0], [4.0])
    >>> G = modal_state_space(m)
    >>> G.input_labels, G.output_labels
    (['V', 'f'], ['y', 'v_s'])
    >>> round(float(G.dcgain()[0, 1]), 12)
    0.75
    """
    import control

    idx = _one_case(modal, modes)
    A, B, C, D = modal_model(modal, modes)
    return control.ss(A, B, C, D, inputs=list(INPUTS), outputs=list(OUTPUTS),
                      states=_state_names(idx), name=f"beam_{idx.size}_modes")


def model_matrices(sys, name: str = "sys") -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices ``(A, B, C, D)`` of a continuous-time model, as float arrays.

    Parameters
    ----------
    sys : control.StateSpace or (A, B, C, D)
        A model, or its matrices (returned as 2-D float arrays, ``A`` of shape
        ``(n, n)`` with ``n = 0`` for a static gain).
    name : str, optional
        Name of the argument in error messages.

    Returns
    -------
    A, B, C, D : ndarray

    Raises
    ------
    TypeError
        If ``sys`` is neither.
    ValueError
        If ``sys`` is a discrete-time model.

    Examples
    --------
    >>> [M.shape for M in model_matrices(([], [], [], [[0.5]]))]
    [(0, 0), (0, 1), (1, 0), (1, 1)]
    """
    if isinstance(sys, (tuple, list)) and len(sys) == 4:
        A, B, C, D = (np.asarray(M, dtype=float) for M in sys)
        D = np.atleast_2d(D)
        n = int(round(np.sqrt(A.size)))
        return A.reshape(n, n), B.reshape(n, D.shape[1]), C.reshape(D.shape[0], n), D
    import control  # a model that is not its matrices: python-control is loaded already

    if not isinstance(sys, control.StateSpace):
        raise TypeError(f"{name} must be a control.StateSpace or its matrices (A, B, C, D), "
                        f"got {type(sys).__name__}")
    if sys.isdtime(strict=True):
        raise ValueError(f"{name} must be a continuous-time model (dt = 0)")
    return tuple(np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))


def _index(labels: Sequence[str], name: str, what: str, sysname: str) -> int:
    labels = list(labels)
    if name not in labels:
        raise ValueError(f"{sysname} has no {what} named {name!r} (has {labels})")
    return labels.index(name)


def feedback_plant_data(
    A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, *, n_delta: int = 0,
    measurement: str = "sensor",
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The beam signals arranged as the generalized plant of a feedback loop.

    From a beam model with inputs ``[w_delta..., V, f]`` and outputs
    ``[z_delta..., y, v_s]`` (``n_delta`` uncertainty channels first, as the
    modal LFT; none for the plain beam), the plant with inputs
    ``[w_delta..., f, V]`` (control last) and outputs
    ``[z_delta..., y, V, meas]`` (the control voltage passed through, the
    measurement last), ready for :func:`piezofgm.models.interconnect.lower_lft_data`
    with ``ncon = 1``.

    Parameters
    ----------
    A, B, C, D : array_like
        Beam model; leading batch dimensions allowed.
    n_delta : int, optional
        Number of uncertainty channels.
    measurement : {'sensor', 'states'}
        ``'sensor'``: the measurement is ``v_s`` (``nmeas = 1``, output
        feedback); ``'states'``: the state vector (``nmeas = n``, state feedback).

    Returns
    -------
    A, B, C, D : ndarray
        The generalized plant.
    """
    if measurement not in ("sensor", "states"):
        raise ValueError(f"measurement must be 'sensor' or 'states', got {measurement!r}")
    A, B, C, D = (np.asarray(X, dtype=float) for X in (A, B, C, D))
    q = int(n_delta)
    if B.shape[-1] != q + 2 or C.shape[-2] != q + 2:
        raise ValueError(f"the beam model must have n_delta + 2 = {q + 2} inputs and outputs, "
                         f"got {B.shape[-1]} and {C.shape[-2]}")
    lead, nx = A.shape[:-2], A.shape[-1]
    cols = list(range(q)) + [q + 1, q]                 # [w_delta, f, V]
    Bp, Dp = B[..., :, cols], D[..., :, cols]
    v_row = np.zeros(lead + (1, q + 2))
    v_row[..., 0, -1] = 1.0
    if measurement == "sensor":
        meas_C, meas_D = C[..., q + 1:, :], Dp[..., q + 1:, :]
    else:
        meas_C = np.broadcast_to(np.eye(nx), lead + (nx, nx))
        meas_D = np.zeros(lead + (nx, q + 2))
    Cp = np.concatenate([C[..., : q + 1, :], np.zeros(lead + (1, nx)), meas_C], axis=-2)
    Dp = np.concatenate([Dp[..., : q + 1, :], v_row, meas_D], axis=-2)
    return A, Bp, Cp, Dp


def closed_loop(G: control.StateSpace, K: control.StateSpace) -> control.StateSpace:
    """Beam model in feedback with an output-feedback controller.

    The controller reads the sensor voltage and drives the actuator,
    ``V = K v_s`` (positive feedback, the convention of ``P.lft(K)``); the
    loop is closed by :func:`piezofgm.models.interconnect.lower_lft` on the
    plant of :func:`feedback_plant_data`.

    Parameters
    ----------
    G : control.StateSpace
        Beam model with inputs ``'V'``, ``'f'`` and outputs ``'y'``, ``'v_s'``
        (as :func:`modal_state_space`); a feedthrough is allowed.
    K : control.StateSpace
        SISO controller (continuous time).

    Returns
    -------
    control.StateSpace
        Inputs ``['f']``, outputs ``['y', 'V']``, states of ``G`` then
        ``xK_1, ...`` of ``K``.

    Raises
    ------
    ValueError
        If ``K`` is not SISO or a signal is missing;
        :class:`~piezofgm.models.interconnect.IllPosedLoopError` if the loop
        is ill-posed (``1 - D_K D_{v_s V}`` singular).
    """
    import control

    if K.ninputs != 1 or K.noutputs != 1:
        raise ValueError(f"K must be SISO, got {K.noutputs}x{K.ninputs}")
    if not (G.isctime() and K.isctime()):
        raise ValueError("G and K must be continuous-time systems")
    ins = [_index(G.input_labels, s, "input", "G") for s in INPUTS]
    outs = [_index(G.output_labels, s, "output", "G") for s in OUTPUTS]
    A, B, C, D = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    P = control.ss(*feedback_plant_data(A, B[:, ins], C[outs, :], D[np.ix_(outs, ins)]),
                   inputs=["f", "V"], outputs=["y", "V", "v_s"], states=list(G.state_labels))
    return lower_lft(P, K, 1, 1, name="closed_loop")


def closed_loop_data(G: Sequence[ArrayLike], K: Sequence[ArrayLike]) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices of :func:`closed_loop`, without python-control.

    Parameters
    ----------
    G : (A, B, C, D)
        Beam model with inputs ``[V, f]`` and outputs ``[y, v_s]`` in that
        order (:func:`modal_model`).
    K : (Ak, Bk, Ck, Dk)
        SISO controller ``V = K v_s`` (positive feedback).

    Returns
    -------
    A, B, C, D : ndarray
        Closed loop from ``f`` to ``[y, V]``, states of ``G`` then of ``K``.

    Raises
    ------
    ValueError
        If ``K`` is not SISO;
        :class:`~piezofgm.models.interconnect.IllPosedLoopError` if the loop
        is ill-posed.

    Examples
    --------
    A static gain ``V = -2 v_s`` on one mode ``s^2 + 4`` with ``b_a = c_s = 1``
    adds a stiffness 2:

    >>> import numpy as np
    >>> G = (np.array([[0.0, 1.0], [-4.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 1.0]]),
    ...      np.array([[1.0, 0.0], [1.0, 0.0]]), np.zeros((2, 2)))
    >>> K = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[-2.0]]))
    >>> closed_loop_data(G, K)[0].tolist()
    [[0.0, 1.0], [-6.0, 0.0]]
    """
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in K)
    if Dk.shape != (1, 1):
        raise ValueError(f"K must be SISO, got {Dk.shape[0]}x{Dk.shape[1]}")
    nk = Ak.shape[0]
    Ak, Bk, Ck = Ak.reshape(nk, nk), Bk.reshape(nk, 1), Ck.reshape(1, nk)
    A, B, C, D = (np.asarray(M, dtype=float) for M in G)
    return lower_lft_data(*feedback_plant_data(A, B, C, D), Ak, Bk, Ck, Dk, 1, 1)


def spectral_abscissa(sys) -> float:
    """Largest real part of the eigenvalues of a model's state matrix (``-inf`` if no states).

    Parameters
    ----------
    sys : control.StateSpace, (A, B, C, D) or array_like
        A model, its matrices, or its state matrix ``A``.

    Returns
    -------
    float

    Examples
    --------
    >>> spectral_abscissa([[-1.0, 3.0], [0.0, -2.0]])
    -1.0
    """
    if hasattr(sys, "A"):
        sys = sys.A
    elif isinstance(sys, tuple):
        sys = sys[0]
    A = np.asarray(sys, dtype=float)
    if A.size == 0:
        return -np.inf
    return float(np.max(np.linalg.eigvals(A).real))


def is_stable(sys, tol: float = 0.0) -> bool:
    """True if every eigenvalue of the state matrix has real part ``< -tol`` (``sys`` as in :func:`spectral_abscissa`)."""
    return spectral_abscissa(sys) < -tol


def nominal_plant(
    G: control.StateSpace, effort_weight: float, noise_weight: float
) -> control.StateSpace:
    """Generalized plant of the nominal H-infinity design.

    ``w = [f, n]``, ``u = V``; ``z = [y, effort_weight * V]``; measurement
    ``v_meas = v_s + noise_weight * n``.

    Parameters
    ----------
    G : control.StateSpace
        Beam model with inputs ``'V'``, ``'f'`` and outputs ``'y'``, ``'v_s'``.
    effort_weight : float
        ``rho`` (m/V), > 0: weight of the actuator voltage in ``z``.
    noise_weight : float
        ``nu`` (V), > 0: sensor-noise gain.

    Returns
    -------
    control.StateSpace
        Inputs ``['f', 'n', 'V']``, outputs ``['y', 'z_V', 'v_meas']``
        (measurement and control last, as :func:`control.hinfsyn` expects:
        ``nmeas = ncon = 1``).
    """
    return robust_plant_from_parts(
        A=np.asarray(G.A, float), B=np.asarray(G.B, float), C=np.asarray(G.C, float),
        D=np.asarray(G.D, float), inputs=list(G.input_labels), outputs=list(G.output_labels),
        n_delta=0, effort_weight=effort_weight, noise_weight=noise_weight,
        states=list(G.state_labels), name="nominal_plant",
    )


def robust_plant(
    M: control.StateSpace, n_delta: int, effort_weight: float, noise_weight: float
) -> control.StateSpace:
    """Generalized plant of the robust design from an uncertain model.

    Parameters
    ----------
    M : control.StateSpace
        Uncertain beam model (the ``M`` of :class:`piezofgm.lft.UncertainModel`):
        its first ``n_delta`` inputs/outputs are the uncertainty channels
        ``w_delta``/``z_delta``, then inputs ``'V'``, ``'f'`` and outputs
        ``'y'``, ``'v_s'``.
    n_delta : int
        Number of uncertainty channels (sum of the block sizes).
    effort_weight, noise_weight : float
        As in :func:`nominal_plant`.

    Returns
    -------
    control.StateSpace
        Inputs ``[w_delta..., 'f', 'n', 'V']``, outputs
        ``[z_delta..., 'y', 'z_V', 'v_meas']`` (the layout of
        ``robust_hinfsyn_lmi``: uncertainty channels first, then performance,
        then measurement/control; ``nmeas = ncon = 1``).
    """
    return robust_plant_from_parts(
        A=np.asarray(M.A, float), B=np.asarray(M.B, float), C=np.asarray(M.C, float),
        D=np.asarray(M.D, float), inputs=list(M.input_labels), outputs=list(M.output_labels),
        n_delta=n_delta, effort_weight=effort_weight, noise_weight=noise_weight,
        states=list(M.state_labels), name="robust_plant",
    )


def robust_plant_from_parts(
    *, A, B, C, D, inputs, outputs, n_delta, effort_weight, noise_weight, states, name
) -> control.StateSpace:
    """Assemble a generalized plant (shared by :func:`nominal_plant`, :func:`robust_plant`)."""
    import control

    mats = plant_data(A, B, C, D, n_delta, effort_weight, noise_weight, inputs=inputs, outputs=outputs,
                      name=name)
    dl = list(range(n_delta))
    return control.ss(*mats,
                      inputs=[inputs[i] for i in dl] + ["f", "n", "V"],
                      outputs=[outputs[i] for i in dl] + ["y", "z_V", "v_meas"],
                      states=states, name=name)


def plant_data(
    A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, n_delta: int, effort_weight: float,
    noise_weight: float, *, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
    name: str = "plant",
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices of :func:`nominal_plant` (``n_delta = 0``) and :func:`robust_plant`, without python-control.

    Parameters
    ----------
    A, B, C, D : array_like
        Beam model (or uncertain model): the first ``n_delta`` inputs and
        outputs are the uncertainty channels, then ``inputs`` and ``outputs``
        name the others.
    n_delta : int
        Number of uncertainty channels.
    effort_weight, noise_weight : float
        As in :func:`nominal_plant`.
    inputs, outputs : sequence of str, optional
        Signal names of the model's inputs and outputs; default: the
        uncertainty channels, then ``[V, f]`` and ``[y, v_s]``.
    name : str, optional
        Name of the plant in error messages.

    Returns
    -------
    A, B, C, D : ndarray
        Inputs ``[w_delta..., f, n, V]``, outputs ``[z_delta..., y, z_V, v_meas]``.

    Examples
    --------
    >>> import numpy as np
    >>> A, B, C, D = plant_data(-np.eye(1), [[1.0, 2.0]], [[3.0], [4.0]], np.zeros((2, 2)), 0, 0.5, 0.1)
    >>> B.tolist(), D.tolist()
    ([[2.0, 0.0, 1.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.5], [0.0, 0.1, 0.0]])
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    if inputs is None:
        inputs = [f"w_delta_{i}" for i in range(n_delta)] + list(INPUTS)
    if outputs is None:
        outputs = [f"z_delta_{i}" for i in range(n_delta)] + list(OUTPUTS)
    if not (np.isfinite(effort_weight) and effort_weight > 0):
        raise ValueError(f"effort_weight must be > 0, got {effort_weight}")
    if not (np.isfinite(noise_weight) and noise_weight > 0):
        raise ValueError(f"noise_weight must be > 0, got {noise_weight}")
    if not 0 <= n_delta <= min(len(inputs), len(outputs)) - 2:
        raise ValueError(f"n_delta must be in 0..{min(len(inputs), len(outputs)) - 2}")
    iV = _index(inputs, "V", "input", name)
    i_f = _index(inputs, "f", "input", name)
    iy = _index(outputs, "y", "output", name)
    isn = _index(outputs, "v_s", "output", name)
    dl = list(range(n_delta))
    nx = A.shape[0]
    # inputs: [w_delta, f, n, V]
    Bp = np.hstack([B[:, dl], B[:, [i_f]], np.zeros((nx, 1)), B[:, [iV]]])
    rows_C = [C[dl, :], C[[iy], :], np.zeros((1, nx)), C[[isn], :]]
    Cp = np.vstack(rows_C)

    def drow(i):
        return np.hstack([D[[i], :][:, dl], D[[i], [i_f]].reshape(1, 1), np.zeros((1, 1)),
                          D[[i], [iV]].reshape(1, 1)])

    Dd = np.hstack([D[np.ix_(dl, dl)], D[dl, :][:, [i_f]], np.zeros((n_delta, 1)),
                    D[dl, :][:, [iV]]]) if n_delta else np.zeros((0, n_delta + 3))
    Dy = drow(iy)
    Dz = np.zeros((1, n_delta + 3))
    Dz[0, -1] = effort_weight
    Ds = drow(isn)
    Ds[0, n_delta + 1] = noise_weight
    Dp = np.vstack([Dd, Dy, Dz, Ds])
    return A, Bp, Cp, Dp
