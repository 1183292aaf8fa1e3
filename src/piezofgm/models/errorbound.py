"""Weight ``e(s)`` bounding the modes dropped by modal truncation.

The paper (Eqs. 30-31, 46) covers the truncation error of the
actuator-to-output channels with a second-order high-pass weight

.. math:: e(s) = k \\frac{s^2}{s^2 + 2\\zeta_e\\omega_e s + \\omega_e^2}, \\qquad
          |G_{full}(j\\omega) - G_{red}(j\\omega)| \\le |e(j\\omega)| ,

(paper: ``k = 1e-8`` m/V, ``omega_e = 115`` rad/s, ``zeta_e = 1``). Here the
weight is *fitted*: for given ``(omega_e, zeta_e)`` the smallest admissible
gain has the closed form

.. math:: k(\\omega_e, \\zeta_e) = \\text{margin} \\cdot \\max_{\\omega\\in\\Omega}
          \\frac{|E(j\\omega)|}{h(\\omega)}, \\qquad
          h(\\omega) = \\frac{\\omega^2}{|\\omega_e^2 - \\omega^2 + 2j\\zeta_e\\omega_e\\omega|},

on the grid ``Omega``, and ``(omega_e, zeta_e)`` minimise the integrated log
overbound ``int log(|e| / |E|) d log(omega)`` (equivalently the log-area of
``|e|``, the error being fixed), by a coarse search on a log grid followed by
Nelder-Mead. The constraint ``|e| >= margin |E|`` then holds on every grid
point by construction and is re-verified on a denser grid.

Note on low frequencies: a high-pass weight vanishes like ``omega^2`` at low
frequency while the truncation error tends to the static residual of the
dropped modes, ``sum_j c_j b_j / omega_j^2`` (nonzero). No weight of this form
bounds the error down to ``omega = 0``; the bound is fitted and claimed on
the grid ``[omega_lo, omega_hi]`` only, and the reduction stage reports the
static residual next to the fit. The static correction (modal-acceleration
method, :func:`static_correction`) adds that residual to the reduced model as
a feedthrough ``D``; the remaining error
``sum_j c_j b_j (1/(w_j^2 - w^2 + 2 i z_j w_j w) - 1/w_j^2)`` vanishes at
``omega = 0``, like ``2 z_j omega / w_j^3`` (the damping term; like ``omega^2``
only without damping), so a high-pass weight (``~ omega^2``) bounds it on the
grid down to ``grid_low`` times the first frequency, which the reduction stage
verifies, though not down to ``omega = 0`` itself.

On the beam plants the truncation error of the actuator channels is nearly
flat (the static residual, then resonant peaks of decreasing height): the
tightest member of the family then puts ``omega_e`` at (or near) the low end
of the search range, i.e. an almost constant weight ``k`` above ``omega_e``
with the ``omega^2`` roll-off covering the residual at the lowest grid
frequencies. ``ErrorBoundFit.info['at_omega_bound']`` flags this case.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from piezofgm.models.statespace import INPUTS, OUTPUTS

__all__ = [
    "ErrorBoundFit",
    "weight_state_space",
    "weight_matrices",
    "weight_magnitude",
    "min_gain",
    "fit_error_bound",
    "bound_ratio",
    "fit_grid",
    "truncation_error",
    "paper_bound_from",
    "KINDS",
    "static_residual",
    "static_correction",
    "static_correction_data",
    "paper_channel_scale",
    "bound_holds",
]

#: The truncation bounds of ``reduction.error_bound.kind``: ``fitted`` (the tightest
#: weight of the paper's form above the error of the plain truncation), ``paper``
#: (the paper's Eq. 46, scaled per channel by :func:`paper_channel_scale`) and
#: ``static_corrected`` (the reduced model carries the dropped modes' static
#: residual, :func:`static_correction`; the weight is fitted to what remains).
KINDS = ("fitted", "paper", "static_corrected")


@dataclass(frozen=True)
class ErrorBoundFit:
    """A fitted weight ``e(s) = k s^2 / (s^2 + 2 zeta w s + w^2)``.

    Attributes
    ----------
    gain : float
        ``k``, high-frequency gain (unit of the channel per volt).
    omega : float
        ``omega_e`` (rad/s).
    zeta : float
        ``zeta_e``.
    margin : float
        Required ``|e| / |E|`` on the grid.
    min_ratio : float
        ``min |e| / |E|`` over the fit grid (>= margin up to round-off).
    log_overbound : float
        Mean over ``log10 omega`` of ``log10(|e| / |E|)`` on the grid (decades).
    info : dict
        Search details.
    """

    gain: float
    omega: float
    zeta: float
    margin: float
    min_ratio: float
    log_overbound: float
    info: dict = field(default_factory=dict)

    def state_space(self) -> control.StateSpace:
        """The weight as a :class:`control.StateSpace` (see :func:`weight_state_space`)."""
        return weight_state_space(self.gain, self.omega, self.zeta)

    def matrices(self) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """The weight's matrices ``(A, B, C, D)`` (see :func:`weight_matrices`)."""
        return weight_matrices(self.gain, self.omega, self.zeta)

    def magnitude(self, w: ArrayLike) -> NDArray[np.float64]:
        """``|e(j w)|`` on ``w`` (rad/s)."""
        return weight_magnitude(self.gain, self.omega, self.zeta, w)


def _check_shape_params(gain: float, omega: float, zeta: float) -> None:
    if not (np.isfinite(gain) and gain >= 0):
        raise ValueError(f"gain must be >= 0, got {gain}")
    if not (np.isfinite(omega) and omega > 0):
        raise ValueError(f"omega must be > 0, got {omega}")
    if not (np.isfinite(zeta) and zeta > 0):
        raise ValueError(f"zeta must be > 0, got {zeta}")


def weight_state_space(gain: float, omega: float, zeta: float) -> control.StateSpace:
    """State-space realisation of ``e(s) = k s^2 / (s^2 + 2 zeta w s + w^2)``.

    Uses ``s^2/den = 1 - (2 zeta w s + w^2)/den``: companion form with
    ``A = [[0, 1], [-w^2, -2 zeta w]]``, ``B = [0, 1]^T``,
    ``C = -k [w^2, 2 zeta w]``, ``D = k``.

    Parameters
    ----------
    gain, omega, zeta : float
        ``k >= 0``, ``omega_e > 0``, ``zeta_e > 0``.

    Returns
    -------
    control.StateSpace
        SISO, input ``'V'``, output ``'e'``.
    """
    import control

    return control.ss(*weight_matrices(gain, omega, zeta), inputs=["V"], outputs=["e"], states=["e_1", "e_2"],
                      name="e")


def weight_matrices(gain: float, omega: float, zeta: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices of :func:`weight_state_space`, without python-control.

    Parameters
    ----------
    gain, omega, zeta : float
        ``k >= 0``, ``omega_e > 0``, ``zeta_e > 0``.

    Returns
    -------
    A, B, C, D : ndarray
        The companion form of :func:`weight_state_space`.

    Examples
    --------
    >>> [M.tolist() for M in weight_matrices(2.0, 3.0, 0.5)]
    [[[0.0, 1.0], [-9.0, -3.0]], [[0.0], [1.0]], [[-18.0, -6.0]], [[2.0]]]
    """
    _check_shape_params(gain, omega, zeta)
    A = np.array([[0.0, 1.0], [-omega**2, -2.0 * zeta * omega]])
    B = np.array([[0.0], [1.0]])
    C = -gain * np.array([[omega**2, 2.0 * zeta * omega]])
    D = np.array([[gain]])
    return A, B, C, D


def _shape(w: NDArray, omega: float, zeta: float) -> NDArray:
    return w**2 / np.abs(omega**2 - w**2 + 2j * zeta * omega * w)


def weight_magnitude(gain: float, omega: float, zeta: float, w: ArrayLike) -> NDArray[np.float64]:
    """``|e(j w)|`` of the weight, in closed form.

    Parameters
    ----------
    gain, omega, zeta : float
        Weight parameters.
    w : array_like
        Frequencies (rad/s).

    Returns
    -------
    ndarray
        Magnitudes.
    """
    _check_shape_params(gain, omega, zeta)
    return gain * _shape(np.asarray(w, float), omega, zeta)


def _check_grid(w: ArrayLike, err: ArrayLike) -> tuple[NDArray, NDArray]:
    w = np.asarray(w, float)
    err = np.abs(np.asarray(err))
    if w.ndim != 1 or w.size < 2 or np.any(w <= 0) or np.any(np.diff(w) <= 0):
        raise ValueError("w must be a 1-D increasing grid of positive frequencies")
    if err.shape != w.shape:
        raise ValueError(f"error magnitude has shape {err.shape}, grid {w.shape}")
    if not np.all(np.isfinite(err)):
        raise ValueError("error magnitude must be finite")
    if not np.any(err > 0):
        raise ValueError("the truncation error is zero on the whole grid")
    return w, err


def min_gain(w: ArrayLike, err: ArrayLike, omega: float, zeta: float,
             margin: float = 1.0) -> float:
    """Smallest ``k`` with ``k h(w) >= margin |err|`` on the grid (closed form).

    Parameters
    ----------
    w : array_like, shape (N,)
        Grid (rad/s).
    err : array_like, shape (N,)
        Truncation error (complex or magnitude).
    omega, zeta : float
        Shape of the weight.
    margin : float
        Required ratio (>= 1).

    Returns
    -------
    float
        ``margin * max(|err| / h)``.
    """
    w, err = _check_grid(w, err)
    return float(margin * np.max(err / _shape(w, omega, zeta)))


def bound_ratio(gain: float, omega: float, zeta: float, w: ArrayLike,
                err: ArrayLike) -> NDArray[np.float64]:
    """``|e(j w)| / |err(j w)|`` (``inf`` where the error is zero)."""
    e = weight_magnitude(gain, omega, zeta, w)
    a = np.abs(np.asarray(err))
    with np.errstate(divide="ignore"):
        return np.where(a > 0, e / np.where(a > 0, a, 1.0), np.inf)


def fit_error_bound(
    w: ArrayLike,
    err: ArrayLike,
    *,
    margin: float = 1.0,
    omega_range: tuple[float, float] | None = None,
    zeta_range: tuple[float, float] = (0.05, 20.0),
    coarse: tuple[int, int] = (61, 41),
) -> ErrorBoundFit:
    """Tightest weight of the paper's form above ``margin * |err|`` on a grid.

    Parameters
    ----------
    w : array_like, shape (N,)
        Increasing positive frequencies (rad/s), e.g. log-spaced.
    err : array_like, shape (N,)
        Truncation error ``G_full - G_red`` of one channel (complex or
        magnitude).
    margin : float
        Required ``|e| / |err|`` on every grid point, >= 1.
    omega_range : (float, float), optional
        Search range of ``omega_e`` (default: the grid's range).
    zeta_range : (float, float)
        Search range of ``zeta_e``.
    coarse : (int, int)
        Points of the initial log grid in ``omega_e`` and ``zeta_e``.

    Returns
    -------
    ErrorBoundFit
        ``min_ratio >= margin`` on the grid by construction.

    Raises
    ------
    ValueError
        On a bad grid, margin or ranges.
    """
    w, err = _check_grid(w, err)
    if not (np.isfinite(margin) and margin >= 1.0):
        raise ValueError(f"margin must be >= 1, got {margin}")
    lo, hi = omega_range if omega_range is not None else (w[0], w[-1])
    if not (0 < lo < hi):
        raise ValueError(f"omega_range must be 0 < lo < hi, got {omega_range}")
    zlo, zhi = zeta_range
    if not (0 < zlo < zhi):
        raise ValueError(f"zeta_range must be 0 < lo < hi, got {zeta_range}")
    lw = np.log10(w)
    pos = err > 0
    lerr = np.log10(np.where(pos, err, 1.0))

    def objective(p):
        lo_w, lo_z = p
        om, ze = 10.0**lo_w, 10.0**lo_z
        h = _shape(w, om, ze)
        k = margin * np.max(err / h)
        return float(np.trapezoid(np.log10(k * h), lw))

    # coarse search
    gw = np.linspace(np.log10(lo), np.log10(hi), coarse[0])
    gz = np.linspace(np.log10(zlo), np.log10(zhi), coarse[1])
    best = (np.inf, None)
    for a in gw:
        for b in gz:
            v = objective((a, b))
            if v < best[0]:
                best = (v, (a, b))
    bounds = [(np.log10(lo), np.log10(hi)), (np.log10(zlo), np.log10(zhi))]

    def clipped(p):
        q = np.clip(p, [b[0] for b in bounds], [b[1] for b in bounds])
        return objective(q) + 1e3 * float(np.sum((p - q) ** 2))

    res = optimize.minimize(clipped, np.array(best[1]), method="Nelder-Mead",
                            options={"xatol": 1e-6, "fatol": 1e-10, "maxiter": 2000})
    p = np.clip(res.x, [b[0] for b in bounds], [b[1] for b in bounds])
    if objective(p) > best[0]:
        p = np.array(best[1])
    om, ze = float(10.0 ** p[0]), float(10.0 ** p[1])
    k = min_gain(w, err, om, ze, margin)
    ratio = bound_ratio(k, om, ze, w, err)
    span = lw[-1] - lw[0]
    over = np.log10(weight_magnitude(k, om, ze, w)[pos]) - lerr[pos]
    mean_over = float(np.trapezoid(over, lw[pos]) / (lw[pos][-1] - lw[pos][0])) if pos.sum() > 1 \
        else float(over.mean())
    info = {
        "coarse_best": [float(10.0 ** best[1][0]), float(10.0 ** best[1][1])],
        "optimizer_success": bool(res.success),
        "optimizer_iterations": int(res.nit),
        "at_omega_bound": bool(np.isclose(p[0], bounds[0][0]) or np.isclose(p[0], bounds[0][1])),
        "at_zeta_bound": bool(np.isclose(p[1], bounds[1][0]) or np.isclose(p[1], bounds[1][1])),
        "binding_frequency": float(w[int(np.argmin(ratio))]),
        "grid_decades": float(span),
    }
    return ErrorBoundFit(gain=k, omega=om, zeta=ze, margin=float(margin),
                         min_ratio=float(np.min(ratio)), log_overbound=mean_over, info=info)


def fit_grid(omega_modes: ArrayLike, points: int, low_factor: float = 0.01,
             high_factor: float = 3.0) -> NDArray[np.float64]:
    """Log grid for the fit, covering every mode of the full model.

    Parameters
    ----------
    omega_modes : array_like
        Natural frequencies of the full-order model (rad/s).
    points : int
        Number of log-spaced frequencies (>= 10).
    low_factor : float
        The grid starts at ``low_factor * min(omega_modes)`` (0 < factor < 1).
    high_factor : float
        The grid ends at ``high_factor * max(omega_modes)`` (factor > 1).

    Returns
    -------
    ndarray, shape (points,)
        Increasing frequencies (rad/s).
    """
    om = np.asarray(omega_modes, float)
    if om.size == 0 or np.any(om <= 0):
        raise ValueError("omega_modes must be positive frequencies")
    if int(points) < 10:
        raise ValueError(f"points must be >= 10, got {points}")
    if not 0 < low_factor < 1:
        raise ValueError(f"low_factor must be in (0, 1), got {low_factor}")
    if not high_factor > 1:
        raise ValueError(f"high_factor must be > 1, got {high_factor}")
    return np.logspace(np.log10(low_factor * om.min()), np.log10(high_factor * om.max()),
                       int(points))


def truncation_error(
    G_full: control.StateSpace, G_red: control.StateSpace, w: ArrayLike,
    *, input: str = "V", outputs: tuple[str, ...] = ("y", "v_s"),
) -> dict[str, NDArray[np.complex128]]:
    """Frequency response of ``G_full - G_red`` from ``input`` to each output.

    Parameters
    ----------
    G_full, G_red : control.StateSpace or tuple
        Models, or their matrices ``(A, B, C, D)`` (inputs ``[V, f]``, outputs
        ``[y, v_s]``, as :func:`piezofgm.models.statespace.modal_model`).
        Full-order and reduced models with named signals.
    w : array_like
        Frequencies (rad/s).
    input : str
        Input name (default the actuator ``'V'``).
    outputs : tuple of str
        Output names.

    Returns
    -------
    dict
        Output name -> complex array, shape ``(len(w),)``.
    """
    from piezofgm.models.simulation import frequency_samples

    w = np.asarray(w, float)
    out = {}
    Ff = frequency_samples(G_full, w)
    Fr = frequency_samples(G_red, w)
    (ins_f, outs_f), (ins_r, outs_r) = _signals(G_full), _signals(G_red)
    jf, jr = ins_f.index(input), ins_r.index(input)
    for o in outputs:
        i_f, i_r = outs_f.index(o), outs_r.index(o)
        out[o] = Ff[i_f, jf] - Fr[i_r, jr]
    return out


def paper_bound_from(ratio: ArrayLike, w: ArrayLike) -> float:
    """Lowest grid frequency above which ``ratio >= 1`` everywhere (``nan`` if never)."""
    ratio = np.asarray(ratio, float)
    w = np.asarray(w, float)
    bad = np.nonzero(ratio < 1.0)[0]
    if bad.size == 0:
        return float(w[0])
    if bad[-1] == w.size - 1:
        return float("nan")
    return float(w[bad[-1] + 1])


def static_residual(modal, modes: int) -> NDArray[np.float64]:
    """Static (DC) gain of the modes dropped by keeping the first ``modes``.

    ``R[o, i] = sum_{j > modes} c_{o,j} b_{i,j} / omega_j^2`` for the outputs
    ``(y, v_s)`` and the inputs ``(V, f)``: the value at ``s = 0`` of the
    dropped modes' transfer functions ``c b / (s^2 + 2 zeta w s + w^2)``.

    Parameters
    ----------
    modal : piezofgm.beam.modal.ModalData
        Modal data of one case.
    modes : int
        Modes kept (``0 <= modes <= modal.n_modes``).

    Returns
    -------
    ndarray, shape (2, 2)
        Rows ``y, v_s``; columns ``V, f`` (m/V, m/N; V/V, V/N).

    Examples
    --------
    Two modes, the second dropped: the residual is ``c_2 b_2 / w_2^2``.

    >>> from piezofgm.beam.modal import ModalData
    >>> m = ModalData(omega=[1.0, 4.0], zeta=[0.01, 0.01], b_actuator=[1.0, 2.0],
    ...               b_force=[1.0, -1.0], c_output=[1.0, 0.5], c_sensor=[0.0, 3.0])
    >>> static_residual(m, 1).tolist()
    [[0.0625, -0.03125], [0.375, -0.1875]]
    """
    modes = int(modes)
    w2 = np.asarray(modal.omega, float)[modes:] ** 2
    out = np.zeros((2, 2))
    for o, c in enumerate((modal.c_output, modal.c_sensor)):
        for i, b in enumerate((modal.b_actuator, modal.b_force)):
            out[o, i] = float(np.sum(np.asarray(c, float)[modes:] * np.asarray(b, float)[modes:] / w2))
    return out


def _signals(sys) -> tuple[list[str], list[str]]:
    """Input and output names of a model; those of the beam models for a matrix tuple."""
    if isinstance(sys, tuple):
        return list(INPUTS), list(OUTPUTS)
    return list(sys.input_labels), list(sys.output_labels)


def static_correction(sys: control.StateSpace, residual: ArrayLike, *,
                      inputs: tuple[str, ...] = ("V", "f"),
                      outputs: tuple[str, ...] = ("y", "v_s")) -> control.StateSpace:
    """``sys`` with the static residual added to its feedthrough (modal-acceleration method).

    Parameters
    ----------
    sys : control.StateSpace
        A model with named signals (e.g. the reduced modal model, or an
        uncertain model ``M`` whose other channels are left as they are).
    residual : array_like, shape (len(outputs), len(inputs))
        :func:`static_residual`.
    inputs, outputs : tuple of str
        The signals of ``residual``'s columns and rows.

    Returns
    -------
    control.StateSpace
        Same states and signals; ``D[outputs, inputs] += residual``. At
        ``s = 0`` it equals the model with the dropped modes.
    """
    import control

    ins, outs = list(sys.input_labels), list(sys.output_labels)
    D = static_correction_data(sys.D, residual, ins, outs, inputs=inputs, outputs=outputs)
    return control.ss(sys.A, sys.B, sys.C, D, inputs=ins, outputs=outs,
                      states=list(sys.state_labels), name=sys.name)


def static_correction_data(D: ArrayLike, residual: ArrayLike, model_inputs, model_outputs, *,
                           inputs: tuple[str, ...] = ("V", "f"),
                           outputs: tuple[str, ...] = ("y", "v_s")) -> NDArray[np.float64]:
    """The feedthrough of :func:`static_correction`, from the model's ``D`` and signal names.

    Parameters
    ----------
    D : array_like
        Feedthrough of the model.
    residual : array_like
        As in :func:`static_correction`.
    model_inputs, model_outputs : sequence of str
        The model's input and output names.
    inputs, outputs : tuple of str
        As in :func:`static_correction`.

    Returns
    -------
    ndarray
        ``D`` with ``D[outputs, inputs] += residual`` (a copy).

    Examples
    --------
    >>> static_correction_data([[0.0, 0.0], [0.0, 0.0]], [[1.0, 2.0], [3.0, 4.0]], ["V", "f"], ["y", "v_s"]).tolist()
    [[1.0, 2.0], [3.0, 4.0]]
    """
    R = np.asarray(residual, float)
    if R.shape != (len(outputs), len(inputs)) or not np.all(np.isfinite(R)):
        raise ValueError(f"residual must be a finite {len(outputs)} x {len(inputs)} array, got shape {R.shape}")
    ins, outs = list(model_inputs), list(model_outputs)
    D = np.array(D, dtype=float)
    for o, name_o in enumerate(outputs):
        for i, name_i in enumerate(inputs):
            D[outs.index(name_o), ins.index(name_i)] += R[o, i]
    return D


def paper_channel_scale(residual: ArrayLike) -> NDArray[np.float64]:
    """Per-channel factor of the paper's e(s) (Eq. 46, stated in m/V for the channel V -> y).

    The paper gives one weight for the actuator-to-deflection channel. The
    sensor channel V -> v_s gets the same weight times the ratio of the two
    channels' static residuals (the DC gains of the dropped modes, from
    :func:`static_residual`): ``[1, |R_vs,V| / |R_y,V|]``. The factor comes
    from the model's dropped modes, the part of the plant that e(s) stands
    for, at the one frequency where their gains are free of resonance.

    Parameters
    ----------
    residual : array_like, shape (2, 2)
        :func:`static_residual` (rows ``y, v_s``; column 0 the actuator input).

    Returns
    -------
    ndarray, shape (2,)
        Factors for ``y`` (1) and ``v_s`` (V/m).

    Examples
    --------
    >>> paper_channel_scale([[2e-11, 0.0], [-3e-3, 0.0]]).tolist()
    [1.0, 150000000.0]
    """
    R = np.asarray(residual, float)
    if not R[0, 0] != 0:
        raise ValueError("the dropped modes have no static gain in V -> y: the paper's e(s) "
                         "cannot be scaled to the sensor channel")
    return np.array([1.0, abs(R[1, 0]) / abs(R[0, 0])])


def bound_holds(ratio: ArrayLike, w: ArrayLike, above: float = 0.0) -> tuple[bool, float]:
    """Whether ``ratio = |e| / |error| >= 1`` at every grid frequency ``>= above``.

    Parameters
    ----------
    ratio, w : array_like
        Bound ratios on the grid ``w`` (rad/s), e.g. :func:`bound_ratio`.
    above : float
        Lowest frequency considered (0: the whole grid).

    Returns
    -------
    holds : bool
    min_ratio : float
        Smallest ratio on the considered frequencies (``nan`` if none).

    Examples
    --------
    >>> bound_holds([0.5, 2.0, 3.0], [1.0, 10.0, 100.0])
    (False, 0.5)
    >>> bound_holds([0.5, 2.0, 3.0], [1.0, 10.0, 100.0], above=5.0)
    (True, 2.0)
    """
    ratio, w = np.asarray(ratio, float), np.asarray(w, float)
    sel = w >= above
    if not sel.any():
        return False, float("nan")
    low = float(ratio[sel].min())
    return bool(low >= 1.0), low
