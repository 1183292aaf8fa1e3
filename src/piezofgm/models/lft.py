"""Uncertain modal model as an upper linear fractional transformation (LFT).

The modal parameters of the kept modes are uncertain (paper Eq. 25),

.. math:: \\omega_i = \\bar\\omega_i (1 + r_\\omega \\delta_{1i}), \\qquad
          \\zeta_i = \\bar\\zeta_i (1 + r_\\zeta \\delta_{2i}), \\qquad
          |\\delta| \\le 1 ,

and the model is written as ``G(Delta) = F_u(M, Delta)``: ``M`` has the
uncertainty channels first (``w_delta`` in, ``z_delta`` out, closed by
``w_delta = Delta z_delta``), then the beam's inputs ``['V', 'f']`` and outputs
``['y', 'v_s']``.

Exact form (default)
--------------------
Row two of the modal block is
``eta'' = -W (W eta + 2 Z eta') + ...`` with ``W = omega (1 + r_w d1)`` and
``Z = zeta (1 + r_z d2)``. With ``u = W eta + 2 Z eta'`` this is linear in
each delta once ``d1`` is used twice:

* ``z_a = r_w omega eta``,              ``w_a = d1 z_a``
* ``z_b = 2 r_z zeta eta'``,            ``w_b = d2 z_b``
* ``u = omega eta + 2 zeta eta' + w_a + w_b``
* ``z_c = r_w omega u``,                ``w_c = d1 z_c``
* ``eta'' = -omega u - w_c + b_a V + b_f f``

so that ``eta'' = -W^2 eta - 2 Z W eta'`` *exactly*: per mode a repeated real
block ``d1 I_2`` (channels a, c) and a scalar real block ``d2`` (channel b).
``z_c`` depends on ``w_a``, ``w_b`` but not on ``w_c`` (``D_11`` nilpotent), so
the LFT is well posed for every delta.

First-order form (paper Eqs. 26-27)
-----------------------------------
``A_i(delta) = A_i + E_i diag(d1, d2) F_i`` with ``E_i = [[0, 0], [-1, -1]]``
and ``F_i = [[2 w Dw, 2 z Dw], [0, 2 w Dz]]`` (``Dw = r_w w``,
``Dz = r_z z``): the terms in ``d1^2`` and ``d1 d2`` are dropped, so the model
differs from the perturbed one by ``O(r^2)``. Each delta appears once (two
scalar real blocks per mode).

Truncation weights
------------------
:func:`append_truncation_weights` adds, per actuator-to-output channel, a
weight ``e(s)`` (from :mod:`piezofgm.errorbound`) and a complex scalar block
``chi`` with ``|chi| <= 1``: ``out += chi e(s) V`` (paper Eqs. 30-34, one
block per output so that each channel's bound is used on its own).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from piezofgm.beam.modal import ModalData
from piezofgm.models.interconnect import upper_lft
from piezofgm.models.statespace import (
    INPUTS,
    OUTPUTS,
    _state_names,
    modal_matrices,
    select_modes,
    statespace_from_dataset,
)
from piezofgm.models.storage import structure_from_dataset, uncertain_matrices_to_dataset
from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure

__all__ = [
    "FORMS",
    "UncertainModel",
    "modal_lft",
    "modal_lft_from_result",
    "append_truncation_weights",
    "balance_blocks",
    "close_lft",
    "perturbed_state_space",
    "perturbed_model",
    "uncertain_model_to_dataset",
    "modal_lft_data",
    "selected_modes",
    "append_truncation_weights_data",
    "balance_blocks_data",
    "uncertain_matrices_to_dataset",
    "uncertain_model_from_dataset",
    "structure_from_dataset",
]

FORMS = ("exact", "first_order")


@dataclass(frozen=True)
class UncertainModel:
    """Uncertain beam model ``F_u(M, Delta)`` and its block structure.

    Attributes
    ----------
    M : control.StateSpace
        Inputs ``[w_delta..., 'V', 'f']``, outputs ``[z_delta..., 'y', 'v_s']``.
    structure : UncertaintyStructure
        The blocks of ``Delta`` in channel order: real repeated scalars
        ``delta I`` (``|delta| <= 1``) named e.g. ``'omega_1'``, ``'zeta_1'``,
        and full complex blocks (``||.|| <= 1``) such as ``'trunc_y'``.
    form : str
        ``'exact'`` or ``'first_order'``.
    """

    M: control.StateSpace
    structure: UncertaintyStructure
    form: str = "exact"
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.structure, UncertaintyStructure):
            raise TypeError(f"structure must be an UncertaintyStructure, got {type(self.structure).__name__}")
        nd = self.n_delta
        if self.M.ninputs != nd + 2 or self.M.noutputs != nd + 2:
            raise ValueError("M must have n_delta + 2 inputs and outputs")

    @property
    def n_delta(self) -> int:
        """Number of uncertainty channels (sum of block sizes)."""
        return self.structure.n_channels

    @property
    def nominal(self) -> control.StateSpace:
        """The model with every delta = 0 (inputs ``V, f``; outputs ``y, v_s``)."""
        import control

        nd = self.n_delta
        M = self.M
        return control.ss(M.A, M.B[:, nd:], M.C[nd:, :], M.D[nd:, nd:],
                          inputs=list(INPUTS), outputs=list(OUTPUTS),
                          states=list(M.state_labels), name="nominal")


def _check_modal_inputs(r_omega: float, r_zeta: float, form: str) -> None:
    if form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}, got {form!r}")
    for name, r in (("r_omega", r_omega), ("r_zeta", r_zeta)):
        if not (np.isfinite(r) and 0.0 <= r < 1.0):
            raise ValueError(f"{name} must be in [0, 1), got {r}")


def modal_lft(
    omega: ArrayLike,
    zeta: ArrayLike,
    b_actuator: ArrayLike,
    b_force: ArrayLike,
    c_output: ArrayLike,
    c_sensor: ArrayLike,
    r_omega: float,
    r_zeta: float,
    *,
    form: str = "exact",
    mode_numbers: Sequence[int] | None = None,
) -> UncertainModel:
    """Uncertain modal model as an upper LFT with normalised blocks.

    Parameters
    ----------
    omega, zeta, b_actuator, b_force, c_output, c_sensor : array_like, shape (m,)
        Nominal modal data, as :func:`piezofgm.statespace.modal_matrices`.
    r_omega, r_zeta : float
        Relative ranges: ``omega_i = omega_i (1 + r_omega d1i)``,
        ``zeta_i = zeta_i (1 + r_zeta d2i)``, ``|d| <= 1``; in ``[0, 1)``.
    form : {'exact', 'first_order'}
        Exact LFT (``d1i`` repeated twice) or the paper's first-order Eq. (26).
    mode_numbers : sequence of int, optional
        1-based mode numbers used in the channel names (default 1..m).

    Returns
    -------
    UncertainModel
        Blocks per mode ``i``: ``omega_i`` (real, size 2 exact / 1 first
        order) then ``zeta_i`` (real, size 1).
    """
    import control

    mats, ins, outs, states, structure, info = modal_lft_data(
        omega, zeta, b_actuator, b_force, c_output, c_sensor, r_omega, r_zeta, form=form, mode_numbers=mode_numbers)
    return UncertainModel(control.ss(*mats, inputs=ins, outputs=outs, states=states, name=f"uncertain_{form}"),
                          structure, form, info)


def modal_lft_data(omega: ArrayLike, zeta: ArrayLike, b_actuator: ArrayLike, b_force: ArrayLike,
                   c_output: ArrayLike, c_sensor: ArrayLike, r_omega: float, r_zeta: float, *,
                   form: str = "exact", mode_numbers: Sequence[int] | None = None) -> tuple:
    """:func:`modal_lft` without python-control: the matrices and the names of the uncertain model.

    Parameters
    ----------
    omega, zeta, b_actuator, b_force, c_output, c_sensor, r_omega, r_zeta, form, mode_numbers
        As in :func:`modal_lft`.

    Returns
    -------
    (A, B, C, D) : tuple of ndarray
        The model ``M`` of :func:`modal_lft`.
    inputs, outputs, states : list of str
        Its signal and state names.
    structure : UncertaintyStructure
        Its blocks.
    info : dict
        As the model's ``info``.

    Examples
    --------
    >>> mats, ins, outs, states, structure, info = modal_lft_data([2.0], [0.1], [1.0], [1.0], [1.0], [1.0],
    ...                                                           0.01, 0.01)
    >>> ins, structure.names
    (['w_omega_1a', 'w_omega_1c', 'w_zeta_1', 'V', 'f'], ('omega_1', 'zeta_1'))
    """
    _check_modal_inputs(r_omega, r_zeta, form)
    A0, B0, C0, D0 = modal_matrices(omega, zeta, b_actuator, b_force, c_output, c_sensor)
    w = np.atleast_1d(np.asarray(omega, float))
    z = np.atleast_1d(np.asarray(zeta, float))
    m = w.size
    nums = list(range(1, m + 1)) if mode_numbers is None else [int(k) for k in mode_numbers]
    if len(nums) != m:
        raise ValueError("mode_numbers must have one entry per mode")
    nx = 2 * m
    per = 3 if form == "exact" else 2
    nd = per * m
    A = A0.copy()
    B1 = np.zeros((nx, nd))
    C1 = np.zeros((nd, nx))
    D11 = np.zeros((nd, nd))
    kinds, sizes, names, in_names, out_names = [], [], [], [], []
    for i in range(m):
        r = 2 * i  # eta row; r + 1 the eta_dot row
        o = per * i
        k = nums[i]
        if form == "exact":
            ja, jc, jb = o, o + 1, o + 2   # channels: omega block (a, c), zeta block (b)
            # z_a = r_w w eta ; z_b = 2 r_z z eta_dot ; u = w eta + 2 z eta_dot + w_a + w_b
            C1[ja, r] = r_omega * w[i]
            C1[jb, r + 1] = 2.0 * r_zeta * z[i]
            C1[jc, r] = r_omega * w[i] * w[i]
            C1[jc, r + 1] = r_omega * w[i] * 2.0 * z[i]
            D11[jc, ja] = r_omega * w[i]
            D11[jc, jb] = r_omega * w[i]
            # eta'' = -w u - w_c: A0 already holds -w (w eta + 2 z eta_dot)
            B1[r + 1, ja] = -w[i]
            B1[r + 1, jb] = -w[i]
            B1[r + 1, jc] = -1.0
            kinds += ["real", "real"]
            sizes += [2, 1]
            in_names += [f"w_omega_{k}a", f"w_omega_{k}c", f"w_zeta_{k}"]
            out_names += [f"z_omega_{k}a", f"z_omega_{k}c", f"z_zeta_{k}"]
        else:
            j1, j2 = o, o + 1
            dw, dz = r_omega * w[i], r_zeta * z[i]
            # E_i = [[0, 0], [-1, -1]], F_i = [[2 w Dw, 2 z Dw], [0, 2 w Dz]]
            B1[r + 1, j1] = -1.0
            B1[r + 1, j2] = -1.0
            C1[j1, r] = 2.0 * w[i] * dw
            C1[j1, r + 1] = 2.0 * z[i] * dw
            C1[j2, r + 1] = 2.0 * w[i] * dz
            kinds += ["real", "real"]
            sizes += [1, 1]
            in_names += [f"w_omega_{k}", f"w_zeta_{k}"]
            out_names += [f"z_omega_{k}", f"z_zeta_{k}"]
        names += [f"omega_{k}", f"zeta_{k}"]
    # balance each channel (|B1 column| = |C1 row|): a diagonal scaling that
    # commutes with every block, so Delta keeps its normalisation
    s = np.ones(nd)
    for j in range(nd):
        cn = np.linalg.norm(np.hstack([C1[j], D11[j]]))
        bn = np.linalg.norm(np.hstack([B1[:, j], D11[:, j]]))
        if cn > 0 and bn > 0:
            s[j] = np.sqrt(bn / cn)
    # scale z_j by s_j and w_j by 1/s_j: z' = S z, w' = S w  (w = Delta z => w' = Delta z')
    # requires S to commute with Delta: repeated channels share one delta, and
    # a diagonal S commutes with delta I for any entries.
    S = np.diag(s)
    Sinv = np.diag(1.0 / s)
    C1 = S @ C1
    B1 = B1 @ Sinv
    D11 = S @ D11 @ Sinv
    Bfull = np.hstack([B1, B0])
    Cfull = np.vstack([C1, C0])
    Dfull = np.block([[D11, np.zeros((nd, 2))], [np.zeros((2, nd)), D0]])
    idx = [k - 1 for k in nums]
    info = {"r_omega": float(r_omega), "r_zeta": float(r_zeta), "modes": nums}
    return ((A, Bfull, Cfull, Dfull), in_names + list(INPUTS), out_names + list(OUTPUTS), _state_names(idx),
            UncertaintyStructure.from_arrays(kinds, sizes, names), info)


def modal_lft_from_result(
    modal: ModalData, modes: int | Sequence[int] | None, r_omega: float, r_zeta: float,
    *, form: str = "exact",
) -> UncertainModel:
    """:func:`modal_lft` of selected modes of one modal case.

    Parameters
    ----------
    modal : ModalData
        Modal data of one case (e.g. a ``ModalResult``).
    modes : None, int or sequence of int
        As :func:`piezofgm.statespace.modal_state_space`.
    r_omega, r_zeta : float
        Relative ranges of the frequencies and damping ratios.
    form : {'exact', 'first_order'}
        LFT form.

    Returns
    -------
    UncertainModel
    """
    coefficients, numbers = selected_modes(modal, modes)
    return modal_lft(*coefficients, r_omega, r_zeta, form=form, mode_numbers=numbers)


def selected_modes(modal: ModalData, modes: int | Sequence[int] | None) -> tuple[list[NDArray], list[int]]:
    """The modal coefficients of the selected modes of one case, and their 1-based mode numbers.

    Parameters
    ----------
    modal : ModalData
        Modal data of one case.
    modes : None, int or sequence of int
        As :func:`piezofgm.models.statespace.modal_state_space`.

    Returns
    -------
    coefficients : list of ndarray
        ``omega, zeta, b_actuator, b_force, c_output, c_sensor`` of the selected
        modes (the first arguments of :func:`modal_lft` and :func:`modal_lft_data`).
    mode_numbers : list of int
        Their 1-based mode numbers.

    Examples
    --------
    >>> from piezofgm.beam.modal import ModalData
    >>> coefficients, numbers = selected_modes(ModalData([1.0, 2.0], [0.1, 0.1], [1.0, 1.0], [1.0, 1.0],
    ...                                                  [1.0, 1.0], [1.0, 1.0]), [1])
    >>> coefficients[0].tolist(), numbers
    ([2.0], [2])
    """
    if not isinstance(modal, ModalData) or modal.batch_size is not None:
        raise ValueError("modal must be the ModalData of one case (take one sample of a batch)")
    idx = select_modes(modal.n_modes, modes)
    return [a[idx] for a in modal.coefficients().values()], [int(i) + 1 for i in idx]


def append_truncation_weights(
    unc: UncertainModel, weights: dict[str, control.StateSpace]
) -> UncertainModel:
    """Add truncation-error blocks ``out += chi_out e_out(s) V`` (paper Eqs. 30-34).

    Parameters
    ----------
    unc : UncertainModel
        Uncertain model without truncation blocks.
    weights : dict
        Output name (``'y'`` and/or ``'v_s'``) -> SISO weight ``e(s)``
        (input V, output in the unit of that channel).

    Returns
    -------
    UncertainModel
        With, per weight, a state block for ``e(s)`` and a complex scalar
        block ``trunc_<out>`` appended after the existing blocks.
    """
    import control

    M = unc.M
    mats = (M.A, M.B, M.C, M.D)
    for out, e in weights.items():
        if e.ninputs != 1 or e.noutputs != 1:
            raise ValueError(f"weight for {out!r} must be SISO")
    mats, ins, outs, states, structure = append_truncation_weights_data(
        mats, list(M.input_labels), list(M.output_labels), list(M.state_labels), unc.structure,
        {out: (e.A, e.B, e.C, e.D) for out, e in weights.items()})
    M2 = control.ss(*mats, inputs=ins, outputs=outs, states=states, name=M.name)
    info = dict(unc.info)
    info["truncation_outputs"] = list(weights)
    return UncertainModel(M2, structure, unc.form, info)


def append_truncation_weights_data(M: tuple, inputs: Sequence[str], outputs: Sequence[str],
                                   states: Sequence[str], structure: UncertaintyStructure,
                                   weights: dict[str, tuple]) -> tuple:
    """:func:`append_truncation_weights` on matrices and names, without python-control.

    Parameters
    ----------
    M : (A, B, C, D)
        Uncertain model (as :func:`modal_lft_data` returns it).
    inputs, outputs, states : sequence of str
        Its names.
    structure : UncertaintyStructure
        Its blocks.
    weights : dict
        Output name -> matrices ``(A, B, C, D)`` of the SISO weight ``e(s)``.

    Returns
    -------
    tuple
        ``((A, B, C, D), inputs, outputs, states, structure)`` with the truncation blocks.

    Examples
    --------
    >>> from piezofgm.models.errorbound import weight_matrices
    >>> M, ins, outs, states, st, _ = modal_lft_data([2.0], [0.1], [1.0], [1.0], [1.0], [1.0], 0.01, 0.01)
    >>> _, ins, _, states, st = append_truncation_weights_data(M, ins, outs, states, st,
    ...                                                        {"y": weight_matrices(1.0, 3.0, 0.5)})
    >>> ins[3], states[-1], st.names[-1]
    ('w_trunc_y', 'e_y_2', 'trunc_y')
    """
    A, B, C, D = (np.asarray(X, float) for X in M)
    ins, outs, states = list(inputs), list(outputs), list(states)
    for out, e in weights.items():
        if out not in OUTPUTS:
            raise ValueError(f"truncation weight for unknown output {out!r}")
        Ae, Be, Ce, De = (np.asarray(X, float) for X in e)
        # balance the block: z = e(s) V / sqrt(g), out += sqrt(g) w (the same
        # uncertainty set; both channels carry sqrt of the weight's gain)
        g = abs(float(De[0, 0])) if De.size and De[0, 0] != 0 else float(np.linalg.norm(Ce))
        sg = np.sqrt(g) if g > 0 else 1.0
        Ce, De = Ce / sg, De / sg
        ne = Ae.shape[0]
        nx, nin, nout = A.shape[0], B.shape[1], C.shape[0]
        nd = structure.n_channels
        iV = ins.index("V")
        io = outs.index(out)
        # new input column w_e inserted at position nd, new output row z_e at nd
        A = np.block([[A, np.zeros((nx, ne))], [np.zeros((ne, nx)), Ae]])
        B = np.vstack([B, np.zeros((ne, nin))])
        B[nx:, iV] = Be[:, 0]
        B = np.insert(B, nd, 0.0, axis=1)
        C = np.hstack([C, np.zeros((nout, ne))])
        D = np.insert(D, nd, 0.0, axis=1)
        # the new w_e adds to output `out`
        D[io, nd] = sg
        zrow = np.zeros((1, A.shape[0]))
        zrow[0, nx:] = Ce[0]
        drow = np.zeros((1, D.shape[1]))
        drow[0, iV + 1] = De[0, 0]  # V moved one column right by the insertion
        C = np.insert(C, nd, zrow, axis=0)
        D = np.insert(D, nd, drow, axis=0)
        ins.insert(nd, f"w_trunc_{out}")
        outs.insert(nd, f"z_trunc_{out}")
        states += [f"e_{out}_{j + 1}" for j in range(ne)]
        structure = structure + [UncertaintyBlock("complex", 1, repeated=False, name=f"trunc_{out}")]
    return (A, B, C, D), ins, outs, states, structure


def balance_blocks(unc: UncertainModel, w: ArrayLike) -> UncertainModel:
    """Rescale each block's channels so that its two sides have equal gain.

    For block ``b`` with channels ``z_b = Delta_b^-1 w_b`` the scaling
    ``z_b -> s_b z_b``, ``w_b -> s_b w_b`` leaves the uncertainty set unchanged
    (``s_b`` commutes with the block). ``s_b = sqrt(g_b / h_b)`` equalises
    ``h_b = max_w |V -> z_b|`` (from the actuator) and ``g_b = max_w |w_b -> v_s|``
    (to the sensor; ``w_b -> y`` for a block that does not reach the sensor):
    a plant-based normalisation of the blocks, which a single S-procedure
    multiplier (the paper's ``beta``) needs, since it weighs all blocks alike.

    Parameters
    ----------
    unc : UncertainModel
        Uncertain model.
    w : array_like
        Frequency grid (rad/s) of the gain estimates.

    Returns
    -------
    UncertainModel
        Same blocks and closure ``F_u(M, Delta)``; ``info['block_scaling']``
        holds the ``s_b``.
    """
    import control

    M = unc.M
    mats, scal = balance_blocks_data((M.A, M.B, M.C, M.D), list(M.input_labels), list(M.output_labels),
                                     unc.structure, w)
    M2 = control.ss(*mats, inputs=list(M.input_labels), outputs=list(M.output_labels),
                    states=list(M.state_labels), name=M.name)
    info = dict(unc.info)
    info["block_scaling"] = scal
    return UncertainModel(M2, unc.structure, unc.form, info)


def balance_blocks_data(M: tuple, inputs: Sequence[str], outputs: Sequence[str], structure: UncertaintyStructure,
                        w: ArrayLike) -> tuple[tuple, list[float]]:
    """:func:`balance_blocks` on matrices and names, without python-control.

    Parameters
    ----------
    M : (A, B, C, D)
        Uncertain model.
    inputs, outputs : sequence of str
        Its signal names.
    structure : UncertaintyStructure
        Its blocks.
    w : array_like
        Frequency grid (rad/s) of the gain estimates.

    Returns
    -------
    (A, B, C, D) : tuple of ndarray
        The rescaled model (same names and blocks).
    block_scaling : list of float
        The ``s_b`` of each block.

    Examples
    --------
    >>> M, ins, outs, _, st, _ = modal_lft_data([2.0], [0.1], [1.0], [1.0], [1.0], [1.0], 0.01, 0.01)
    >>> len(balance_blocks_data(M, ins, outs, st, [1.0, 2.0, 3.0])[1])
    2
    """
    from piezofgm.models.simulation import frequency_samples

    nd = structure.n_channels
    M = tuple(np.asarray(X, float) for X in M)
    F = frequency_samples(M, np.asarray(w, float))
    ins, outs = list(inputs), list(outputs)
    iV, iy, isn = ins.index("V"), outs.index("y"), outs.index("v_s")
    edges = np.asarray(structure.offsets)
    s = np.ones(nd)
    scal = []
    for a, e in zip(edges[:-1], edges[1:]):
        h = float(np.abs(F[a:e, iV, :]).max())
        g = float(np.abs(F[isn, a:e, :]).max())
        if g == 0.0:
            g = float(np.abs(F[iy, a:e, :]).max())
        sb = np.sqrt(g / h) if (h > 0 and g > 0) else 1.0
        s[a:e] = sb
        scal.append(float(sb))
    A, B, C, D = (X.copy() for X in M)
    B[:, :nd] /= s[None, :]
    C[:nd] *= s[:, None]
    D[:nd, :] *= s[:, None]
    D[:, :nd] /= s[None, :]
    return (A, B, C, D), scal


def close_lft(unc: UncertainModel, deltas: ArrayLike | Sequence) -> control.StateSpace:
    """Close the upper LFT with given uncertainty values, ``F_u(M, Delta)``.

    Parameters
    ----------
    unc : UncertainModel
        Uncertain model.
    deltas : sequence
        One entry per block: a real scalar in ``[-1, 1]`` for a real block; for
        a complex (truncation) block either a real scalar in ``[-1, 1]`` (a
        static admissible ``chi``) or a SISO :class:`control.StateSpace` (a
        dynamic ``chi``, whose H-infinity norm the caller keeps <= 1).

    Returns
    -------
    control.StateSpace
        Inputs ``['V', 'f']``, outputs ``['y', 'v_s']``.

    Raises
    ------
    ValueError
        On a wrong number of deltas, a real delta outside ``[-1, 1]`` or an
        ill-posed interconnection.
    """
    import control

    deltas = list(deltas) if not np.isscalar(deltas) else [deltas]
    structure = unc.structure
    if len(deltas) != len(structure):
        raise ValueError(f"need {len(structure)} deltas, got {len(deltas)}")
    blocks = []
    for d, blk in zip(deltas, structure):
        if isinstance(d, control.StateSpace):
            if blk.kind != "complex":
                raise ValueError(f"block {blk.name} is real: give a real scalar")
            blocks.append(control.append(*([d] * blk.size)) if blk.size > 1 else d)
        else:
            dv = float(d)
            if not (np.isfinite(dv) and abs(dv) <= 1.0 + 1e-12):
                raise ValueError(f"delta of block {blk.name} must be in [-1, 1], got {d}")
            blocks.append(control.ss([], [], [], dv * np.eye(blk.size)))
    Delta = control.append(*blocks) if len(blocks) > 1 else blocks[0]
    if Delta.nstates == 0:
        Delta = np.asarray(Delta.D, float)
    sys = upper_lft(unc.M, Delta, unc.n_delta)
    kw = {"states": list(unc.M.state_labels)} if isinstance(Delta, np.ndarray) else {}
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(INPUTS), outputs=list(OUTPUTS),
                      name="perturbed", **kw)


def perturbed_state_space(
    omega: ArrayLike, zeta: ArrayLike, b_actuator: ArrayLike, b_force: ArrayLike,
    c_output: ArrayLike, c_sensor: ArrayLike, r_omega: float, r_zeta: float,
    d_omega: ArrayLike, d_zeta: ArrayLike,
) -> control.StateSpace:
    """The directly perturbed modal model (no LFT), for checks.

    ``omega_i (1 + r_omega d_omega_i)``, ``zeta_i (1 + r_zeta d_zeta_i)``.

    Returns
    -------
    control.StateSpace
        Inputs ``['V', 'f']``, outputs ``['y', 'v_s']``.
    """
    import control

    A, B, C, D = perturbed_model(omega, zeta, b_actuator, b_force, c_output, c_sensor, r_omega, r_zeta,
                                 d_omega, d_zeta)
    return control.ss(A, B, C, D, inputs=list(INPUTS), outputs=list(OUTPUTS))


def perturbed_model(
    omega: ArrayLike, zeta: ArrayLike, b_actuator: ArrayLike, b_force: ArrayLike,
    c_output: ArrayLike, c_sensor: ArrayLike, r_omega: float, r_zeta: float,
    d_omega: ArrayLike, d_zeta: ArrayLike,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices of :func:`perturbed_state_space`, without python-control.

    Parameters
    ----------
    omega, zeta, b_actuator, b_force, c_output, c_sensor : array_like
        Modal data (:func:`piezofgm.models.statespace.modal_matrices`).
    r_omega, r_zeta : float
        Relative ranges of the frequencies and damping ratios.
    d_omega, d_zeta : array_like
        Normalised perturbations (``-1 .. 1``) of each mode.

    Returns
    -------
    A, B, C, D : ndarray
        Inputs ``[V, f]``, outputs ``[y, v_s]``.

    Examples
    --------
    A frequency 2 raised by 10 %:

    >>> A, *_ = perturbed_model([2.0], [0.0], [1.0], [1.0], [1.0], [1.0], 0.1, 0.1, [1.0], [0.0])
    >>> round(float(-A[1, 0]), 12)
    4.84
    """
    w = np.asarray(omega, float) * (1.0 + r_omega * np.asarray(d_omega, float))
    z = np.asarray(zeta, float) * (1.0 + r_zeta * np.asarray(d_zeta, float))
    return modal_matrices(w, z, b_actuator, b_force, c_output, c_sensor)


def uncertain_model_to_dataset(unc: UncertainModel, name: str = "M") -> xr.Dataset:
    """Store an :class:`UncertainModel` (matrices plus block structure)."""
    M = unc.M
    return uncertain_matrices_to_dataset((M.A, M.B, M.C, M.D), list(M.input_labels), list(M.output_labels),
                                         list(M.state_labels), unc.structure, unc.form, name)


def uncertain_model_from_dataset(ds: xr.Dataset, name: str = "M") -> UncertainModel:
    """Read back an :class:`UncertainModel` written by :func:`uncertain_model_to_dataset`."""
    M = statespace_from_dataset(ds, name)
    return UncertainModel(M, structure_from_dataset(ds, name), str(ds[f"{name}_A"].attrs.get("lft_form", "exact")))
