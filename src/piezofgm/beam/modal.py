"""Modal analysis of the piezoelectric FGM beam (paper Sec. 3.3-3.4, Eqs. 18-22).

:func:`modal_analysis` builds the finite-element model from a configuration
mapping (keys of ``config/config.yaml``), solves the generalized eigenproblem
``K phi = w^2 M phi`` on the free DOFs, mass-normalises the modes
(``phi^T M phi = 1``), separates flexural from axial modes and computes the
modal influence coefficients of the modal equations

.. math:: \\ddot\\eta_i + 2 \\zeta_i \\omega_i \\dot\\eta_i + \\omega_i^2 \\eta_i
          = b_{a,i} V + b_{f,i} f, \\qquad
          y = \\sum_i c_{y,i} \\eta_i, \\qquad v_s = \\sum_i c_{s,i} \\eta_i ,

with ``V`` the actuator voltage, ``f`` the transverse disturbance force at
``loads.disturbance_position * L``, ``y`` the deflection at
``loads.output_position * L`` and ``v_s`` the open-circuit sensor voltage.
The sign of each mode is fixed so that ``c_y,i >= 0`` (for a mode with a
node at the output point, so that its largest deflection is positive).

Damping (``damping.method``) is either Rayleigh, ``C = a K + b M`` (Eq. 18),
so that ``zeta_i = a w_i / 2 + b / (2 w_i)`` -- with ``modal_ratios`` ``a`` and
``b`` give the target ratios at the two flexural modes ``damping.modes`` of the
analysed beam, with ``coefficients`` they are given -- or ``uniform``: one modal
damping ratio ``damping.ratio`` on every flexural mode (a damping matrix
diagonal in the modal coordinates; the Rayleigh ``a, b`` are then undefined and
stored as NaN).

Mode classification: a mode is axial when more than half of its kinetic
energy is carried by the mid-plane axial velocity (the ``u0``-``u0`` block of
``M``); every other mode belongs to the flexural family (bending, including
the high-frequency thickness-shear branch of TSDT and FSDT).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from piezofgm.beam import fe
from piezofgm.beam.case import BeamCase, beam_case, rayleigh_from_ratios, rayleigh_ratios
from piezofgm.config import DAMPING_KEYS, DAMPING_RAYLEIGH
from piezofgm.beam.eigen import eigen_method, lowest_modes
from piezofgm.beam.piezo import (actuator_load_vector, sensor_output_vector, sensor_stiffening,
                                 sensor_stiffening_factor)

_UNITS = {
    "frequency_hz": ("Hz", "natural frequency of the flexural mode"),
    "omega": ("rad s-1", "circular natural frequency of the flexural mode"),
    "damping_ratio": ("1", "modal damping ratio"),
    "mode_shape": ("kg-1/2", "transverse deflection of the mass-normalised mode"),
    "b_actuator": ("kg-1/2 N V-1", "modal input per actuator volt"),
    "b_force": ("kg-1/2", "modal input per newton of disturbance force"),
    "c_output": ("kg-1/2", "performance deflection per unit modal coordinate"),
    "c_sensor": ("V kg-1/2 m-1", "sensor voltage per unit modal coordinate"),
    "axial_frequency_hz": ("Hz", "natural frequency of the axial mode"),
    "rayleigh_a": ("s", "stiffness-proportional Rayleigh coefficient a (C = a K + b M)"),
    "rayleigh_b": ("s-1", "mass-proportional Rayleigh coefficient b (C = a K + b M)"),
    "n": ("1", "volume-fraction index of the power law"),
    "piezo": ("1", "piezoelectric layers included (1) or not (0)"),
}


#: The modal coefficients of :class:`ModalData`, in order.
MODAL_FIELDS = ("omega", "zeta", "b_actuator", "b_force", "c_output", "c_sensor")


@dataclass(frozen=True)
class ModalData:
    """Modal coefficients of one beam ``(m,)`` or of a batch of samples ``(S, m)``.

    The coefficients of the modal equations (module docstring), flexural modes
    ascending. One type for a single case (:class:`ModalResult` is one) and for
    the Monte Carlo batches.

    Attributes
    ----------
    omega : ndarray, shape (m,) or (S, m)
        Natural frequencies (rad/s), > 0.
    zeta : ndarray
        Damping ratios, >= 0.
    b_actuator, b_force : ndarray
        Modal input per actuator volt and per newton of disturbance force.
    c_output, c_sensor : ndarray
        Performance deflection (m) and sensor voltage (V) per unit modal coordinate.

    Examples
    --------
    >>> d = ModalData([2.0, 5.0], [0.01, 0.02], [1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0])
    >>> d.n_modes, d.batch_size
    (2, None)
    >>> b = ModalData.stack([d, d.truncate(1)])
    >>> b.batch_size, b.n_modes, float(b.sample(1).omega[0])
    (2, 1, 2.0)
    """

    omega: NDArray[np.float64]
    zeta: NDArray[np.float64]
    b_actuator: NDArray[np.float64]
    b_force: NDArray[np.float64]
    c_output: NDArray[np.float64]
    c_sensor: NDArray[np.float64]

    def __post_init__(self) -> None:
        for f in MODAL_FIELDS:
            a = np.asarray(getattr(self, f), dtype=float)
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{f} must be finite")
            object.__setattr__(self, f, a)
        shapes = {getattr(self, f).shape for f in MODAL_FIELDS}
        if len(shapes) != 1:
            raise ValueError("modal coefficients must share one shape, got "
                             + ", ".join(f"{f} {getattr(self, f).shape}" for f in MODAL_FIELDS))
        shape = shapes.pop()
        if len(shape) not in (1, 2) or shape[-1] == 0:
            raise ValueError(f"modal coefficients must have shape (m,) or (S, m), got {shape}")
        if np.any(self.omega <= 0):
            raise ValueError("omega must be > 0")
        if np.any(self.zeta < 0):
            raise ValueError("zeta must be >= 0")

    @property
    def n_modes(self) -> int:
        """Number of modes ``m``."""
        return int(self.omega.shape[-1])

    @property
    def batch_size(self) -> int | None:
        """Number of samples ``S`` of a batch; ``None`` for a single case."""
        return int(self.omega.shape[0]) if self.omega.ndim == 2 else None

    def coefficients(self) -> dict[str, NDArray[np.float64]]:
        """The six coefficient arrays by name (the fields of :data:`MODAL_FIELDS`)."""
        return {f: getattr(self, f) for f in MODAL_FIELDS}

    def data(self) -> "ModalData":
        """The coefficients alone, as a plain :class:`ModalData`."""
        return ModalData(**self.coefficients())

    def _require_batch(self, what: str) -> int:
        if self.batch_size is None:
            raise ValueError(f"{what} needs a batch of samples (shape (S, m)), this is a single case")
        return self.batch_size

    def sample(self, i: int) -> "ModalData":
        """Sample ``i`` of a batch, as a single case."""
        S = self._require_batch("sample")
        if not -S <= int(i) < S:
            raise IndexError(f"sample {i} out of range for a batch of {S}")
        return ModalData(**{f: a[int(i)] for f, a in self.coefficients().items()})

    def __getitem__(self, index) -> "ModalData":
        """Samples of a batch: an int gives a single case, a slice or an index array a batch."""
        self._require_batch("indexing")
        if isinstance(index, (int, np.integer)):
            return self.sample(index)
        return ModalData(**{f: np.atleast_2d(a[index]) for f, a in self.coefficients().items()})

    def truncate(self, modes: int) -> "ModalData":
        """The first ``modes`` modes (of every sample)."""
        if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or not 1 <= modes <= self.n_modes:
            raise ValueError(f"modes must be an integer in 1..{self.n_modes}, got {modes!r}")
        return ModalData(**{f: a[..., : int(modes)] for f, a in self.coefficients().items()})

    def tile(self, samples: int) -> "ModalData":
        """A batch of ``samples`` copies of a single case (a batch of that size is returned as is)."""
        if self.batch_size is not None:
            if self.batch_size != samples:
                raise ValueError(f"batch has {self.batch_size} samples, not {samples}")
            return self.data()
        return ModalData(**{f: np.tile(a, (int(samples), 1)) for f, a in self.coefficients().items()})

    @classmethod
    def stack(cls, items, modes: int | None = None) -> "ModalData":
        """Batch of single cases, truncated to the first ``modes`` (default: the fewest) modes."""
        items = list(items)
        if not items:
            raise ValueError("stack needs at least one modal case")
        for i, it in enumerate(items):
            if not isinstance(it, ModalData) or it.batch_size is not None:
                raise ValueError(f"items[{i}] must be a single-case ModalData")
        m = min(it.n_modes for it in items) if modes is None else int(modes)
        return cls(**{f: np.stack([getattr(it, f)[:m] for it in items]) for f in MODAL_FIELDS})


@dataclass(frozen=True)
class ModalResult(ModalData):
    """Result of :func:`modal_analysis`: the :class:`ModalData` of the beam and the FE extras.

    Attributes
    ----------
    omega, zeta, b_actuator, b_force, c_output, c_sensor : ndarray, shape (m,)
        The modal coefficients (:class:`ModalData`); ``zeta`` are the modal
        damping ratios of ``damping_method``; ``c_output >= 0``.
    n : float
        Volume-fraction index.
    piezo : bool
        Whether the piezoelectric layers are included.
    frequencies_hz : ndarray, shape (m,)
        Natural frequencies, Hz.
    rayleigh_a, rayleigh_b : float
        Rayleigh coefficients (s, 1/s) of ``C = a K + b M``; NaN under
        ``uniform`` damping (no Rayleigh matrix).
    damping_method : str
        The ``damping.method`` that produced ``zeta``: ``modal_ratios``,
        ``coefficients`` (Rayleigh) or ``uniform``.
    x : ndarray, shape (nx,)
        Sample points of the mode shapes, m.
    mode_shapes : ndarray, shape (m, nx)
        Transverse deflection of the mass-normalised modes.
    axial_frequencies_hz : ndarray
        Natural frequencies of the axial modes, Hz: all of them (dense
        solve) or those among the lowest modes computed (sparse solve).
    info : dict
        Case description and diagnostics (theory, boundary, elements,
        energy shares, section constants, ``eigen_solver``: ``"dense"`` or
        ``"sparse"``, see :mod:`piezofgm.beam.eigen`).
    """

    n: float
    piezo: bool
    frequencies_hz: NDArray[np.float64] | None = None
    rayleigh_a: float = 0.0
    rayleigh_b: float = 0.0
    damping_method: str = "modal_ratios"
    x: NDArray[np.float64] | None = None
    mode_shapes: NDArray[np.float64] | None = None
    axial_frequencies_hz: NDArray[np.float64] | None = None
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.damping_method not in DAMPING_KEYS:
            raise ValueError(f"damping_method must be one of {sorted(DAMPING_KEYS)}, got {self.damping_method!r}")
        if self.batch_size is not None:
            raise ValueError("a ModalResult holds a single case: omega must have shape (m,)")
        m = self.n_modes
        fhz = self.omega / (2 * np.pi) if self.frequencies_hz is None else np.asarray(self.frequencies_hz, float)
        x = np.zeros(0) if self.x is None else np.asarray(self.x, float)
        shapes = np.zeros((m, x.size)) if self.mode_shapes is None else np.asarray(self.mode_shapes, float)
        axial = np.zeros(0) if self.axial_frequencies_hz is None else np.asarray(self.axial_frequencies_hz, float)
        if fhz.shape != (m,) or shapes.shape != (m, x.size):
            raise ValueError(f"frequencies_hz must have shape ({m},) and mode_shapes ({m}, {x.size}), "
                             f"got {fhz.shape} and {shapes.shape}")
        for name, val in (("frequencies_hz", fhz), ("x", x), ("mode_shapes", shapes),
                          ("axial_frequencies_hz", axial)):
            object.__setattr__(self, name, val)

    def truncate(self, modes: int) -> "ModalResult":
        """The first ``modes`` flexural modes (coefficients, frequencies and mode shapes)."""
        data = ModalData.truncate(self, modes)
        kw = {f.name: getattr(self, f.name) for f in fields(self)}
        kw.update(data.coefficients())
        kw["frequencies_hz"] = self.frequencies_hz[:modes]
        kw["mode_shapes"] = self.mode_shapes[:modes]
        return ModalResult(**kw)

    def to_dataset(self):
        """The result as an :class:`xarray.Dataset` (units and long names on every variable)."""
        import xarray as xr

        m = self.n_modes
        def var(name, dims, data):
            u, ln = _UNITS[name]
            return xr.Variable(dims, np.asarray(data), {"units": u, "long_name": ln})
        method = self.damping_method
        ds = xr.Dataset(
            {
                "frequency_hz": var("frequency_hz", ("mode",), self.frequencies_hz),
                "omega": var("omega", ("mode",), self.omega),
                "damping_ratio": xr.Variable(("mode",), self.zeta, {
                    "units": "1", "damping_method": method, "long_name": (
                        f"modal damping ratio (damping.method = {method}: "
                        + ("Rayleigh, a w / 2 + b / (2 w))" if DAMPING_RAYLEIGH[method]
                           else "one ratio on every mode)"))}),
                "mode_shape": var("mode_shape", ("mode", "x"), self.mode_shapes),
                "b_actuator": var("b_actuator", ("mode",), self.b_actuator),
                "b_force": var("b_force", ("mode",), self.b_force),
                "c_output": var("c_output", ("mode",), self.c_output),
                "c_sensor": var("c_sensor", ("mode",), self.c_sensor),
                "axial_frequency_hz": var("axial_frequency_hz", ("axial_mode",),
                                          self.axial_frequencies_hz),
                **_rayleigh_variables(self.rayleigh_a, self.rayleigh_b, method),
                "n": var("n", (), float(self.n)),
                "piezo": var("piezo", (), np.int8(bool(self.piezo))),
            },
            coords={
                "mode": ("mode", np.arange(1, m + 1),
                         {"units": "1", "long_name": "flexural mode number"}),
                "x": ("x", self.x, {"units": "m", "long_name": "axial coordinate"}),
                "axial_mode": ("axial_mode", np.arange(1, self.axial_frequencies_hz.size + 1),
                               {"units": "1", "long_name": "axial mode number"}),
            },
            attrs={"modal_info": json.dumps(self.info, sort_keys=True, default=float),
                   "damping_method": method},
        )
        return ds

    @classmethod
    def from_dataset(cls, ds) -> "ModalResult":
        """Rebuild from :meth:`to_dataset` output (extra variables are ignored)."""
        info = json.loads(ds.attrs.get("modal_info", "{}"))
        return cls(
            n=float(ds["n"].values), piezo=bool(int(ds["piezo"].values)),
            frequencies_hz=ds["frequency_hz"].values.astype(float),
            omega=ds["omega"].values.astype(float),
            zeta=ds["damping_ratio"].values.astype(float),
            rayleigh_a=float(ds["rayleigh_a"].values), rayleigh_b=float(ds["rayleigh_b"].values),
            damping_method=str(ds.attrs.get("damping_method", "modal_ratios")),
            x=ds["x"].values.astype(float), mode_shapes=ds["mode_shape"].values.astype(float),
            b_actuator=ds["b_actuator"].values.astype(float),
            b_force=ds["b_force"].values.astype(float),
            c_output=ds["c_output"].values.astype(float),
            c_sensor=ds["c_sensor"].values.astype(float),
            axial_frequencies_hz=ds["axial_frequency_hz"].values.astype(float),
            info=info,
        )


def solve_modes(K: NDArray, M: NDArray) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Generalized symmetric eigenproblem ``K v = w^2 M v`` with ``v^T M v = I``.

    Returns
    -------
    omega2 : ndarray, shape (k,)
        Eigenvalues ``w^2``, ascending.
    vectors : ndarray, shape (k, k)
        Mass-normalised eigenvectors as columns.

    Raises
    ------
    ValueError
        If ``M`` is not positive definite or ``K`` has a markedly negative eigenvalue.
    """
    import scipy.linalg  # here: the modal data type and responses import without scipy

    try:
        w2, v = scipy.linalg.eigh(K, M)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"generalized eigenproblem failed: {exc}") from exc
    scale = max(abs(w2).max(), 1.0)
    if w2.min() < -1e-9 * scale:
        raise ValueError(f"stiffness matrix is not positive semi-definite (w^2 = {w2.min():.3g})")
    return np.clip(w2, 0.0, None), v


def _free_modes(model, case: BeamCase, free: NDArray, with_piezo: bool, n_modes: int | None):
    """Modes on the free DOFs and the axial share of their kinetic energy.

    Sparse (the lowest modes, enough to hold ``n_modes`` flexural ones and
    the ``damping.modes``) where :func:`piezofgm.beam.eigen.eigen_method`
    says so, else (or if too many of the lowest modes are axial) dense.
    Returns ``(w2, vectors, axial share, method)``; the share is that of the
    ``u0``-``u0`` block of ``M``.
    """
    umask = model.dof_mask("u0")[free]
    need = None
    if n_modes is not None:
        need = int(n_modes)
        if case.damping["method"] == "modal_ratios":
            need = max(need, *case.damping["modes"])
    k = None if need is None else 2 * need + 4
    stiffen = with_piezo and case.piezo.sensor_stiffening
    if eigen_method(free.size, k, free.size < model.ndof) == "sparse":
        Kf, Mf = model.stiffness[free][:, free], model.mass[free][:, free]
        Muu = Mf[umask][:, umask]
        u = sensor_stiffening_factor(model, case.piezo, case.thickness, case.width)[free] \
            if stiffen else None
        while 4 * k <= free.size:  # more modes until enough of them are flexural
            w2, vec = lowest_modes(Kf, Mf, k, rank_one=u)
            share = np.einsum("ik,ik->k", vec[umask], Muu @ vec[umask])
            if np.count_nonzero(share <= 0.5) >= need:
                return w2, vec, share, "sparse"
            k *= 2
    K = model.K.copy()
    if stiffen:
        K = K + sensor_stiffening(model, case.piezo, case.thickness, case.width)
    Kf, Mf = K[np.ix_(free, free)], model.M[np.ix_(free, free)]
    w2, vec = solve_modes(Kf, Mf)
    share = np.einsum("ik,ij,jk->k", vec[umask], Mf[np.ix_(umask, umask)], vec[umask])
    return w2, vec, share, "dense"


def _influence_coefficients(model, case: BeamCase, phi: NDArray, with_piezo: bool):
    """Mode shapes and modal influence coefficients; fixes the sign of each mode in ``phi``.

    The sign makes ``c_y >= 0`` (the largest deflection positive for a mode with
    a node at the output point). Returns ``x``, the shapes ``(m, nx)`` and
    ``(b_actuator, b_force, c_output, c_sensor)``.
    """
    L = case.length
    m = phi.shape[1]
    g_force = model.field_row(case.disturbance_position * L, "w")
    r_out = model.field_row(case.output_position * L, "w")
    x = np.linspace(0.0, L, case.shape_points)
    shapes = model.sample(phi, x, "w").T  # (m, nx)
    c_out = r_out @ phi
    sign = np.sign(c_out)
    tiny = np.abs(c_out) <= 1e-9 * np.abs(shapes).max(axis=1)
    peak = shapes[np.arange(m), np.argmax(np.abs(shapes), axis=1)]
    sign = np.where(tiny | (sign == 0), np.sign(peak), sign)
    sign[sign == 0] = 1.0
    phi *= sign
    shapes *= sign[:, None]
    c_out = r_out @ phi
    b_force = g_force @ phi
    if with_piezo:
        b_act = actuator_load_vector(model, case.piezo, case.thickness, case.width) @ phi
        c_sen = sensor_output_vector(model, case.piezo, case.thickness, case.width) @ phi
    else:
        b_act = np.zeros(m)
        c_sen = np.zeros(m)
    return x, shapes, (b_act, b_force, c_out, c_sen)


def _rayleigh_variables(a: float, b: float, method: str) -> dict:
    """The ``rayleigh_a``, ``rayleigh_b`` variables; their long names say when they are undefined."""
    import xarray as xr

    out = {}
    for name, val in (("rayleigh_a", a), ("rayleigh_b", b)):
        u, ln = _UNITS[name]
        if not DAMPING_RAYLEIGH[method]:
            ln = f"{ln}: not defined (NaN) under damping.method = {method}, one modal ratio on every mode"
        out[name] = xr.Variable((), np.asarray(val), {"units": u, "long_name": ln, "damping_method": method})
    return out


def _modal_damping(case: BeamCase, all_flex: NDArray, omega: NDArray,
                   label: str) -> tuple[NDArray, float, float]:
    """Damping ratios of the modes ``omega`` and the Rayleigh ``a, b`` (NaN under uniform)."""
    method = case.damping["method"]
    if DAMPING_RAYLEIGH[method]:
        a, b = _rayleigh_coefficients(case, all_flex, label)
        return rayleigh_ratios(omega, a, b), a, b
    if method == "uniform":
        return np.full(omega.shape, case.damping["ratio"]), float("nan"), float("nan")
    raise ValueError(f"{label}: no modal damping ratios for damping.method = {method!r}")


def _rayleigh_coefficients(case: BeamCase, all_flex: NDArray, label: str) -> tuple[float, float]:
    """Rayleigh ``a, b``: given, or from the target ratios at two flexural modes."""
    if case.damping["method"] != "modal_ratios":
        return case.damping["a"], case.damping["b"]
    modes = case.damping["modes"]
    if max(modes) > all_flex.size:
        raise ValueError(f"{label}: damping.modes {modes} exceeds the {all_flex.size} "
                         "flexural modes")
    try:
        return rayleigh_from_ratios((all_flex[modes[0] - 1], all_flex[modes[1] - 1]),
                                    case.damping["ratios"])
    except ValueError as exc:
        raise ValueError(f"{label}: damping: {exc}") from exc


def modal_analysis(config: Mapping | BeamCase, n: float, *, piezo: bool | None = None,
                   n_modes: int | None = None, validate: bool = True) -> ModalResult:
    """Modal analysis of the FGM beam with (or without) piezoelectric layers.

    Parameters
    ----------
    config : mapping or BeamCase
        Configuration with the keys of ``config/config.yaml`` (sections
        ``beam``, ``piezo``, ``damping``, ``loads``, ``modal``; missing keys
        take the defaults, the paper case), or the typed case
        :class:`~piezofgm.beam.case.BeamCase` built from one.
    n : float
        Volume-fraction index, ``>= 0``.
    piezo : bool, optional
        Include the piezoelectric layers; default ``piezo.enabled``.
    n_modes : int, optional
        Keep the first ``n_modes`` flexural modes (default: all). On a large
        model only the lowest modes are then computed (sparse shift-invert,
        :func:`piezofgm.beam.eigen.eigen_method` gives the rule).
    validate : bool, default True
        Complete and validate a mapping ``config`` against the package schema
        (:func:`piezofgm.config.resolve_config`). A caller that solves many
        variants of one configuration (e.g. material samples) validates it
        once and passes ``False``: the mapping must then be complete and
        valid; only the invariants of the material and piezo types are
        checked again.

    Returns
    -------
    ModalResult

    Raises
    ------
    piezofgm.config.ConfigError
        For an invalid configuration (naming the key), before any work.
    ValueError
        For an invalid ``n`` or ``n_modes``, or a failed eigen solution (the
        message names the case).

    Examples
    --------
    The paper's beam without piezo layers (Table 1 gives 0.9691, 6.1674 and
    17.7106 Hz for n = 5):

    >>> import piezofgm
    >>> res = piezofgm.modal_analysis({"piezo": {"enabled": False}}, n=5.0, n_modes=3)
    >>> res.piezo, [round(float(f), 3) for f in res.frequencies_hz]
    (False, [0.969, 6.167, 17.711])
    """
    case = beam_case(config, validate=validate)
    if isinstance(n, bool) or not isinstance(n, (int, float, np.floating, np.integer)) \
            or not np.isfinite(n) or n < 0:
        raise ValueError(f"n must be a finite number >= 0, got {n!r}")
    n = float(n)
    with_piezo = case.piezo_enabled if piezo is None else bool(piezo)
    if n_modes is not None and (isinstance(n_modes, bool) or int(n_modes) != n_modes or n_modes < 1):
        raise ValueError(f"n_modes must be an integer >= 1, got {n_modes!r}")
    label = f"modal analysis (n={n:g}, piezo={with_piezo}, {case.theory}, {case.boundary})"

    model, section = case.model(n, with_piezo)
    free = model.free_dofs(case.boundary)
    try:
        w2, vec, axial_share, method = _free_modes(model, case, free, with_piezo, n_modes)
    except ValueError as exc:
        raise ValueError(f"{label}: {exc}") from exc
    is_axial = axial_share > 0.5
    flex = np.flatnonzero(~is_axial)
    if flex.size == 0:
        raise ValueError(f"{label}: no flexural mode found")
    if n_modes is not None:
        if n_modes > flex.size:
            raise ValueError(f"{label}: n_modes={n_modes} exceeds the {flex.size} flexural modes "
                             f"of {case.elements} elements")
        flex = flex[: int(n_modes)]
    omega = np.sqrt(w2[flex])
    if omega[0] <= 0:
        raise ValueError(f"{label}: zero-frequency flexural mode (mechanism); check beam.boundary")
    axial_hz = np.sqrt(w2[is_axial]) / (2 * np.pi)

    # full-length DOF vectors of the flexural modes
    phi = np.zeros((model.ndof, flex.size))
    phi[free] = vec[:, flex]
    L = case.length
    x, shapes, (b_act, b_force, c_out, c_sen) = _influence_coefficients(model, case, phi, with_piezo)
    zeta, a, b = _modal_damping(case, np.sqrt(w2[~is_axial]), omega, label)

    info = {
        "theory": case.theory, "boundary": case.boundary, "modulus": case.modulus,
        "elements": case.elements, "ndof_free": int(free.size), "eigen_solver": method,
        "c1": model.c1, "sensor_stiffening": bool(with_piezo and case.piezo.sensor_stiffening),
        "axial_energy_share": [float(s) for s in axial_share[flex]],
        "neutral_axis_m": section.neutral_axis,
        "bending_stiffness_Nm2": section.bending_stiffness,
        "mass_per_length_kg_m": section.I0,
        "disturbance_x_m": case.disturbance_position * L, "output_x_m": case.output_position * L,
    }
    return ModalResult(n=n, piezo=with_piezo, frequencies_hz=omega / (2 * np.pi), omega=omega,
                       zeta=zeta, rayleigh_a=float(a), rayleigh_b=float(b),
                       damping_method=case.damping["method"], x=x,
                       mode_shapes=shapes, b_actuator=b_act, b_force=b_force, c_output=c_out,
                       c_sensor=c_sen, axial_frequencies_hz=axial_hz, info=info)


def _modal_gains(result: ModalResult, input: str, output: str,
                 modes: int | None) -> tuple[NDArray, NDArray, NDArray]:
    ins = {"force": result.b_force, "actuator": result.b_actuator}
    outs = {"deflection": result.c_output, "sensor": result.c_sensor}
    if input not in ins:
        raise ValueError(f"input must be one of {sorted(ins)}, got {input!r}")
    if output not in outs:
        raise ValueError(f"output must be one of {sorted(outs)}, got {output!r}")
    m = result.n_modes if modes is None else int(modes)
    if not 1 <= m <= result.n_modes:
        raise ValueError(f"modes must be in 1..{result.n_modes}, got {modes!r}")
    return outs[output][:m] * ins[input][:m], result.omega[:m], result.zeta[:m]


def modal_impulse_response(result: ModalResult, t: NDArray, *, magnitude: float = 1.0,
                           input: str = "force", output: str = "deflection",
                           modes: int | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Impulse response of the uncontrolled beam by modal superposition, with its envelope.

    Each mode contributes ``g_i h_i(t)`` with ``g_i = c_i b_i`` and the closed-form
    impulse response of ``eta'' + 2 zeta w eta' + w^2 eta``:

    * underdamped (``zeta < 1``): ``h = exp(-zeta w t) sin(w_d t) / w_d``,
      ``w_d = w sqrt(1 - zeta^2)``;
    * critically damped: ``h = t exp(-w t)``;
    * overdamped (stiffness-proportional damping makes the highest FE modes
      so): ``h = (exp(-(zeta w - beta) t) - exp(-(zeta w + beta) t)) / (2 beta)``,
      ``beta = w sqrt(zeta^2 - 1)``.

    The response is ``y = Im z`` with
    ``z(t) = magnitude * [sum_under (g_i / w_di) exp((-zeta_i w_i + i w_di) t)
    + i sum_other g_i h_i(t)]``, and ``|z(t)|`` is its envelope (exact for a
    single oscillating mode, an upper bound of ``|y|`` always).

    Parameters
    ----------
    result : ModalResult
        Modal model.
    t : ndarray, shape (nt,)
        Times, s (>= 0).
    magnitude : float, optional
        Impulse of the input (N s for the force, V s for the actuator).
    input : {"force", "actuator"}
        Input channel.
    output : {"deflection", "sensor"}
        Output channel.
    modes : int, optional
        First ``modes`` flexural modes (default all).

    Returns
    -------
    y, envelope : ndarray, shape (nt,)
        Response and its envelope (m or V).
    """
    g, w, z = _modal_gains(result, input, output, modes)
    t = np.asarray(t, dtype=float)
    if np.any(t < 0):
        raise ValueError("t must be >= 0")
    under = z < 1 - 1e-12
    crit = np.abs(z - 1) <= 1e-12
    over = z > 1 + 1e-12
    wd = w[under] * np.sqrt(1 - z[under] ** 2)
    zc = np.exp(np.outer(t, -z[under] * w[under] + 1j * wd)) @ (g[under] / wd)
    other = np.zeros_like(t)
    if np.any(crit):
        other += (t[:, None] * np.exp(-np.outer(t, w[crit]))) @ g[crit]
    if np.any(over):
        beta = w[over] * np.sqrt(z[over] ** 2 - 1)
        sw = z[over] * w[over]
        h = (np.exp(-np.outer(t, sw - beta)) - np.exp(-np.outer(t, sw + beta))) / (2 * beta)
        other += h @ g[over]
    zc = magnitude * (zc + 1j * other)
    return zc.imag, np.abs(zc)


def modal_frequency_response(result: ModalResult, w: NDArray, *, input: str = "force",
                             output: str = "deflection",
                             modes: int | None = None) -> NDArray[np.complex128]:
    """Frequency response ``sum_i g_i / (w_i^2 - w^2 + 2 i zeta_i w_i w)`` of the uncontrolled beam.

    Parameters
    ----------
    result : ModalResult
        Modal model.
    w : ndarray, shape (nw,)
        Circular frequencies, rad/s.
    input, output, modes
        As in :func:`modal_impulse_response`.

    Returns
    -------
    ndarray, complex, shape (nw,)
        m/N (force to deflection), or the units of the chosen channels.
    """
    g, wn, z = _modal_gains(result, input, output, modes)
    w = np.asarray(w, dtype=float)[:, None]
    return np.sum(g / (wn**2 - w**2 + 2j * z * wn * w), axis=1)


def peak_envelope(t: NDArray, y: NDArray) -> NDArray[np.float64]:
    """Decaying envelope of an oscillating response: the non-increasing peak hull of ``|y|``.

    At each local maximum ``t_k`` of ``|y|`` the envelope is
    ``max_{s >= t_k} |y(s)|``; between maxima it is linear in t, raised where
    needed to the running maximum ``max_{s >= t} |y(s)|``. The result is
    non-increasing and bounds ``|y|`` everywhere.

    Parameters
    ----------
    t : ndarray, shape (nt,)
        Increasing times.
    y : ndarray, shape (nt,)
        Response.

    Returns
    -------
    ndarray, shape (nt,)
    """
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(y, dtype=float))
    if a.shape != t.shape:
        raise ValueError(f"t and y must have the same shape, got {t.shape} and {a.shape}")
    hold = np.maximum.accumulate(a[::-1])[::-1]
    if a.size < 3:
        return hold
    k = np.flatnonzero((a[1:-1] >= a[:-2]) & (a[1:-1] >= a[2:])) + 1
    k = np.unique(np.concatenate([[int(np.argmax(a))], k, [a.size - 1]]))
    return np.maximum(np.interp(t, t[k], hold[k]), hold)
