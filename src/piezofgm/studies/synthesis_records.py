"""The records of the synthesis stage: whether a design holds a controller.

With ``control.on_infeasible: record`` a design that finds no verified
controller writes a record (``feasible`` = 0 and the reason) instead of a
controller. The workflow asks :func:`is_feasible` of every record while it
plans the jobs downstream, so this module needs only xarray and numpy (no
python-control).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from piezofgm.io.names import Synthesis

__all__ = ["KINDS", "infeasible_record", "is_feasible"]

#: The designs of the stage.
KINDS = ("nominal", "robust")


def infeasible_record(kind: str, n: float, reason: str) -> xr.Dataset:
    """The artifact of a design without a controller (``control.on_infeasible: record``).

    Parameters
    ----------
    kind : {'nominal', 'robust'}
        The design.
    n : float
        Volume-fraction index of the case.
    reason : str
        The :class:`~piezofgm.synthesis.SynthesisError` message.

    Returns
    -------
    xarray.Dataset
        ``feasible`` = 0 and the ``reason``; attribute ``outcome = "infeasible"``.

    Examples
    --------
    >>> ds = infeasible_record("robust", 2.0, "the robust LMI is infeasible")
    >>> int(ds["feasible"]), ds.attrs["outcome"], is_feasible(ds)
    (0, 'infeasible', False)
    """
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    ds = xr.Dataset({Synthesis.FEASIBLE: Synthesis.FEASIBLE.variable((), np.int8(0)),
                     Synthesis.REASON: Synthesis.REASON.variable((), str(reason)),
                     Synthesis.N: Synthesis.N.variable((), float(n))})
    ds.attrs.update({Synthesis.KIND_ATTR: kind, "outcome": "infeasible"})
    return ds


def is_feasible(ds: xr.Dataset) -> bool:
    """Whether a synthesis artifact holds a verified controller (see :func:`infeasible_record`)."""
    return Synthesis.FEASIBLE not in ds or bool(int(ds[Synthesis.FEASIBLE]) == 1)
