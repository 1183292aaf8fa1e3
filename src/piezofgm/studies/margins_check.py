"""Stage ``margins_check``: the Monte Carlo samples of one case against its guaranteed margins.

A stage of its own, downstream of both ``margins`` and ``montecarlo``, so that
the margins do not depend on the Monte Carlo. It needs only the two artifacts
(xarray and numpy): its job loads no python-control.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from piezofgm.io import artifacts
from piezofgm.io.names import Margins as MG
from piezofgm.io.names import MonteCarlo as MC

__all__ = ["check_samples"]

_v = artifacts.variable


def check_samples(margins: xr.Dataset, montecarlo: xr.Dataset) -> xr.Dataset:
    """The Monte Carlo samples of one case checked against its guaranteed margins.

    No modal-level sample inside the guaranteed box (``max |d| <`` the
    margin) may be unstable: such a sample would contradict the bound.

    Parameters
    ----------
    margins : xarray.Dataset
        The margins stage's artifact (``guaranteed_margin`` per controller, ``n``).
    montecarlo : xarray.Dataset
        The montecarlo stage's artifact: ``modal_box_size`` and ``modal_stable``.

    Returns
    -------
    xarray.Dataset
        Per controller of the margins: ``montecarlo_upper_bound`` (smallest
        ``max |d|`` of an unstable sample, inf if none) and
        ``montecarlo_unstable_inside`` (0).

    Raises
    ------
    RuntimeError
        If an unstable sample lies inside the guaranteed box.

    Examples
    --------
    >>> import xarray as xr
    >>> mg_ds = xr.Dataset({"guaranteed_margin": ("controller", [2.0]), "n": ((), 2.0)},
    ...                    coords={"controller": ["robust"]})
    >>> mc_ds = xr.Dataset({"modal_box_size": ("sample", [0.5, 3.0]),
    ...                     "modal_stable": (("controller", "sample"), [[1, 0]])},
    ...                    coords={"controller": ["robust"]})
    >>> float(check_samples(mg_ds, mc_ds)["montecarlo_upper_bound"].sel(controller="robust"))
    3.0
    """
    case = f"stage margins_check, n = {float(margins[MG.N]):g}"
    box = montecarlo[MC.MODAL_BOX_SIZE].values
    names = [str(c) for c in margins[MG.CONTROLLER].values]
    upper, inside = [], []
    for c in names:
        stable = montecarlo[MC.level("modal", MC.STABLE)].sel(controller=c).values.astype(bool)
        margin = float(margins[MG.GUARANTEED_MARGIN].sel(controller=c))
        unstable = box[~stable]
        upper.append(float(unstable.min()) if unstable.size else np.inf)
        inside.append(int(np.sum(~stable & (box < margin))))
        if inside[-1]:
            raise RuntimeError(f"{case}, controller {c}: {inside[-1]} Monte Carlo samples inside the guaranteed "
                               f"box (max |d| < {margin:.4g}) are unstable: the margin bound is contradicted")
    return xr.Dataset({
        "montecarlo_upper_bound": _v(("controller",), upper, "1",
                                     "smallest max |d| of an unstable Monte Carlo sample (inf: none unstable)"),
        "montecarlo_unstable_inside": _v(("controller",), inside, "1",
                                         "unstable Monte Carlo samples inside the guaranteed box (must be 0)"),
        MG.N: MG.N.variable((), float(margins[MG.N])),
    }, coords={MG.CONTROLLER: MG.CONTROLLER.coord(np.array(names, dtype=str))})
