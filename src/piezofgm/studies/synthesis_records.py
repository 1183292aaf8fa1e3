"""The records of the synthesis stage: whether a design holds a controller.

With ``control.on_infeasible: record`` a design that finds no verified
controller writes a record (``feasible`` = 0 and the reason) instead of a
controller. The workflow asks :func:`is_feasible` of every record while it
plans the jobs downstream, so this module loads neither python-control nor,
for a record read from its file, xarray.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Mapping

from piezofgm.io.names import Synthesis

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["KINDS", "OUTCOME_TEXT", "infeasible_record", "is_feasible"]

#: The designs of the stage.
KINDS = ("nominal", "robust")


#: How the claims and the map read the undecided outcomes of a synthesis record.
OUTCOME_TEXT = {
    "solver_failure": "solver failure (no proof either way)",
    "not_verified": "no controller passed the verification (no proof either way)",
    "not_found": "no controller found by the multiplier search, and no proof that none exists",
}


def infeasible_record(kind: str, n: float, reason: str, *, outcome: str = "not_found",
                      certificate: Mapping[str, Any] | None = None,
                      solve_counts: Mapping[str, int] | None = None) -> xr.Dataset:
    """The artifact of a design without a controller (``control.on_infeasible: record``).

    Parameters
    ----------
    kind : {'nominal', 'robust'}
        The design.
    n : float
        Volume-fraction index of the case.
    reason : str
        The :class:`~piezofgm.synthesis.SynthesisError` message.
    outcome : str, optional
        :data:`piezofgm.synthesis.checks.OUTCOMES`: ``infeasible`` (proven: no
        controller exists for the formulation; needs ``certificate``),
        ``solver_failure``, ``not_verified`` or ``not_found`` (undecided).
    certificate : mapping, optional
        The checked proof of an ``infeasible`` outcome.
    solve_counts : mapping, optional
        The design's solves by final status.

    Returns
    -------
    xarray.Dataset
        ``feasible`` = 0 and the ``reason``; attributes ``outcome``,
        ``certificate`` and ``solve_counts`` (JSON objects).

    Examples
    --------
    >>> ds = infeasible_record("robust", 2.0, "the solver failed", outcome="solver_failure")
    >>> int(ds["feasible"]), ds.attrs["outcome"], is_feasible(ds)
    (0, 'solver_failure', False)
    """
    import json

    import numpy as np
    import xarray as xr

    from piezofgm.synthesis.checks import OUTCOMES

    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if outcome not in OUTCOMES:
        raise ValueError(f"outcome must be one of {OUTCOMES}, got {outcome!r}")
    if outcome == "infeasible" and not certificate:
        raise ValueError("an 'infeasible' record needs the certificate of its proof")
    ds = xr.Dataset({Synthesis.FEASIBLE: Synthesis.FEASIBLE.variable((), np.int8(0)),
                     Synthesis.REASON: Synthesis.REASON.variable((), str(reason)),
                     Synthesis.N: Synthesis.N.variable((), float(n))})
    ds.attrs.update({Synthesis.KIND_ATTR: kind, "outcome": outcome,
                     "certificate": json.dumps(dict(certificate or {}), sort_keys=True),
                     "solve_counts": json.dumps(dict(solve_counts or {}), sort_keys=True)})
    return ds


def is_feasible(record: xr.Dataset | str | os.PathLike) -> bool:
    """Whether a synthesis artifact holds a verified controller (see :func:`infeasible_record`).

    Parameters
    ----------
    record : xarray.Dataset, str or path-like
        The artifact, or the path of its NetCDF file (then only its
        ``feasible`` variable is read, with netCDF4: the workflow asks this
        of every record each time it plans a run).

    Returns
    -------
    bool
        True unless the artifact has ``feasible`` = 0.

    Examples
    --------
    >>> import xarray as xr
    >>> is_feasible(infeasible_record("nominal", 2.0, "no controller")), is_feasible(xr.Dataset())
    (False, True)
    """
    if isinstance(record, (str, os.PathLike)):
        import netCDF4

        with netCDF4.Dataset(os.fspath(record)) as nc:
            if Synthesis.FEASIBLE not in nc.variables:
                return True
            value = nc.variables[Synthesis.FEASIBLE][...]
    else:
        if Synthesis.FEASIBLE not in record:
            return True
        value = record[Synthesis.FEASIBLE].values
    return bool(int(value) == 1)
