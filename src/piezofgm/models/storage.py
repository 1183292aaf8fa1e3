"""Models as dataset variables: the state-space matrices of a model with its signal names and units.

A model named ``K`` is stored as ``K_A``, ``K_B``, ``K_C``, ``K_D`` with the
coordinates ``K_state``, ``K_input``, ``K_output`` (its state and signal
names). :func:`statespace_to_dataset` and :func:`statespace_from_dataset`
store and read a :class:`control.StateSpace`; :func:`matrices_to_dataset`
and :func:`matrices_from_dataset` the same data as matrices, without
python-control (what the pipeline's stages use). The functions are also
named in :mod:`piezofgm.models.statespace`. An uncertain model adds its
block structure (:func:`uncertain_matrices_to_dataset`,
:func:`structure_from_dataset`; also named in :mod:`piezofgm.models.lft`).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from piezofgm.models.uncertainty import UncertaintyStructure

__all__ = ["statespace_to_dataset", "statespace_from_dataset", "matrices_to_dataset", "matrices_from_dataset",
           "uncertain_matrices_to_dataset", "structure_from_dataset"]

_UNITS_IN = {"V": "V", "f": "N", "n": "1"}
_UNITS_OUT = {"y": "m", "v_s": "V", "V": "V", "z_V": "m", "v_meas": "V"}


def statespace_to_dataset(sys: control.StateSpace, name: str) -> xr.Dataset:
    """Store a state-space model as four NetCDF-ready variables.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time model.
    name : str
        Prefix of the variables ``{name}_A``, ``{name}_B``, ``{name}_C``,
        ``{name}_D`` (dims ``{name}_state``, ``{name}_input``,
        ``{name}_output``, and ``{name}_state_col`` for the columns of ``A``;
        the signal names are the coordinates).

    Returns
    -------
    xarray.Dataset
        With ``units`` and ``long_name`` on every variable and coordinate.
    """
    if not sys.isctime():
        raise ValueError("only continuous-time systems are stored")
    return matrices_to_dataset(sys.A, sys.B, sys.C, sys.D, name, inputs=list(sys.input_labels),
                               outputs=list(sys.output_labels), states=list(sys.state_labels))


def matrices_to_dataset(A: ArrayLike, B: ArrayLike, C: ArrayLike, D: ArrayLike, name: str, *,
                        inputs: Sequence[str], outputs: Sequence[str],
                        states: Sequence[str] | None = None) -> xr.Dataset:
    """Store a continuous-time model given by its matrices (the dataset of :func:`statespace_to_dataset`).

    Parameters
    ----------
    A, B, C, D : array_like
        The model's matrices.
    name : str
        Prefix of the variables.
    inputs, outputs : sequence of str
        Signal names.
    states : sequence of str, optional
        State names; default ``x[0], x[1], ...`` (python-control's default).

    Returns
    -------
    xarray.Dataset

    Examples
    --------
    >>> import numpy as np
    >>> ds = matrices_to_dataset(-np.eye(1), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), "K",
    ...                          inputs=["v_s"], outputs=["V"])
    >>> [str(s) for s in ds["K_state"].values], float(matrices_from_dataset(ds, "K")[0][0, 0])
    (['x[0]'], -1.0)
    """
    A = np.asarray(A, float)
    if states is None:
        states = [f"x[{i}]" for i in range(A.shape[0])]
    sd, idim, odim = f"{name}_state", f"{name}_input", f"{name}_output"
    sd2 = f"{name}_state_col"
    ins, outs, sts = list(inputs), list(outputs), list(states)
    coords = {
        sd: (sd, np.array(sts, dtype=str), {"units": "1", "long_name": f"states of {name}"}),
        sd2: (sd2, np.array(sts, dtype=str),
              {"units": "1", "long_name": f"states of {name} (column index of the state matrix)"}),
        idim: (idim, np.array(ins, dtype=str), {"units": "1", "long_name": f"inputs of {name}"}),
        odim: (odim, np.array(outs, dtype=str), {"units": "1", "long_name": f"outputs of {name}"}),
    }
    unit_note = ("signal units: inputs " + ", ".join(f"{s} [{_UNITS_IN.get(s, '?')}]" for s in ins)
                 + "; outputs " + ", ".join(f"{s} [{_UNITS_OUT.get(s, '?')}]" for s in outs))
    ds = xr.Dataset(
        {
            f"{name}_A": ((sd, sd2), A,
                          {"units": "1/s (mixed by state)", "long_name": f"state matrix of {name}"}),
            f"{name}_B": ((sd, idim), np.asarray(B, float),
                          {"units": "mixed (state/s per input)", "long_name": f"input matrix of {name}"}),
            f"{name}_C": ((odim, sd), np.asarray(C, float),
                          {"units": "mixed (output per state)", "long_name": f"output matrix of {name}"}),
            f"{name}_D": ((odim, idim), np.asarray(D, float),
                          {"units": "mixed (output per input)", "long_name": f"feedthrough of {name}",
                           "comment": unit_note}),
        },
        coords=coords,
    )
    return ds


def statespace_from_dataset(ds: xr.Dataset, name: str) -> control.StateSpace:
    """Read back a model written by :func:`statespace_to_dataset`.

    Parameters
    ----------
    ds : xarray.Dataset
        Dataset holding ``{name}_A`` ... ``{name}_D``.
    name : str
        Prefix used when writing.

    Returns
    -------
    control.StateSpace
        With the stored signal names.
    """
    import control

    A, B, C, D = matrices_from_dataset(ds, name)
    nx = A.shape[0]
    kw = dict(inputs=[str(s) for s in ds[f"{name}_input"].values],
              outputs=[str(s) for s in ds[f"{name}_output"].values])
    if nx:
        kw["states"] = [str(s) for s in ds[f"{name}_state"].values]
    return control.ss(A, B, C, D, name=name, **kw)


def matrices_from_dataset(ds: xr.Dataset, name: str) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """The matrices ``(A, B, C, D)`` of a model written by :func:`statespace_to_dataset`.

    Parameters
    ----------
    ds : xarray.Dataset
        Dataset holding ``{name}_A`` ... ``{name}_D``.
    name : str
        Prefix used when writing.

    Returns
    -------
    A, B, C, D : ndarray
        Shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)`` (``n = 0`` for a
        static gain); the signal names are the dataset's coordinates
        ``{name}_input``, ``{name}_output``, ``{name}_state``.

    Raises
    ------
    KeyError
        If a matrix is missing.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> ds = xr.Dataset({"K_A": (("s", "c"), np.zeros((0, 0))), "K_B": (("s", "i"), np.zeros((0, 1))),
    ...                  "K_C": (("o", "s"), np.zeros((1, 0))), "K_D": (("o", "i"), [[2.5]])})
    >>> [M.shape for M in matrices_from_dataset(ds, "K")]
    [(0, 0), (0, 1), (1, 0), (1, 1)]
    """
    missing = [f"{name}_{m}" for m in "ABCD" if f"{name}_{m}" not in ds]
    if missing:
        raise KeyError(f"dataset lacks {missing}")
    A, B, C, D = (np.asarray(ds[f"{name}_{m}"].values, float) for m in "ABCD")
    nx = A.shape[0]
    return A.reshape(nx, nx), B.reshape(nx, D.shape[1]), C.reshape(D.shape[0], nx), D


def uncertain_matrices_to_dataset(M: tuple, inputs: Sequence[str], outputs: Sequence[str], states: Sequence[str],
                                  structure: UncertaintyStructure, form: str, name: str = "M") -> xr.Dataset:
    """The dataset of :func:`uncertain_model_to_dataset` from matrices, names, blocks and LFT form.

    Parameters
    ----------
    M : (A, B, C, D)
        Uncertain model (uncertainty channels first).
    inputs, outputs, states : sequence of str
        Its names.
    structure : UncertaintyStructure
        Its blocks.
    form : str
        LFT form (``'exact'`` or ``'first_order'``).
    name : str, optional
        Prefix of the variables.

    Returns
    -------
    xarray.Dataset
        As :func:`uncertain_model_to_dataset`.

    Examples
    --------
    >>> from piezofgm.models.lft import modal_lft_data
    >>> M, ins, outs, states, st, _ = modal_lft_data([2.0], [0.1], [1.0], [1.0], [1.0], [1.0], 0.01, 0.01)
    >>> structure_from_dataset(uncertain_matrices_to_dataset(M, ins, outs, states, st, "exact")).names
    ('omega_1', 'zeta_1')
    """
    ds = matrices_to_dataset(*M, name, inputs=inputs, outputs=outputs, states=states)
    bd = f"{name}_block"
    st = structure
    ds = ds.assign_coords({bd: (bd, np.array(st.names, dtype=str),
                                {"units": "1", "long_name": f"uncertainty blocks of {name}"})})
    ds[f"{name}_block_kind"] = (bd, np.array(st.kinds, dtype=str),
                                {"units": "1", "long_name": "block kind (real | complex)"})
    ds[f"{name}_block_size"] = (bd, np.array(st.sizes, dtype=np.int64),
                                {"units": "1", "long_name": "channels of the block"})
    ds[f"{name}_A"].attrs["lft_form"] = form
    return ds


def structure_from_dataset(ds: xr.Dataset, name: str = "M") -> UncertaintyStructure:
    """The block structure of an uncertain model written by :func:`uncertain_model_to_dataset`.

    With :func:`matrices_from_dataset` (the matrices of ``M``), the model
    without python-control.

    Examples
    --------
    >>> import piezofgm
    >>> from piezofgm.models.lft import modal_lft_from_result, uncertain_model_to_dataset
    >>> unc = modal_lft_from_result(piezofgm.modal_analysis({"beam": {"elements": 4}}, 1.0), 1, 0.01, 0.01)
    >>> structure_from_dataset(uncertain_model_to_dataset(unc)).names
    ('omega_1', 'zeta_1')
    """
    bd = f"{name}_block"
    return UncertaintyStructure.from_arrays(
        [str(s) for s in ds[f"{name}_block_kind"].values],
        [int(s) for s in ds[f"{name}_block_size"].values],
        [str(s) for s in ds[bd].values],
    )
