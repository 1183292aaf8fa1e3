"""Stage ``thickness``: the nominal controller of Fig. 5 designed for several piezo-layer thicknesses.

The paper's Sec. 6.2 reads Fig. 5 as a comparison of piezo-layer
thicknesses ("the thickness of piezoelectric layer has obvious effects on
the dynamic characteristics and response of structure and has no dominant
effects on the control performance"). For each thickness the case is solved
again (modal analysis at the reference n with ``piezo.thickness`` replaced),
a nominal H-infinity controller is designed on its reduced model and
verified (:func:`piezofgm.studies.synthesis.synthesize`), and the open- and
closed-loop responses of the reduced model are computed
(:func:`piezofgm.studies.closedloop.closed_loop_responses`).
"""

from __future__ import annotations

import copy
import logging
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from piezofgm.beam.modal import modal_analysis
from piezofgm.io.names import ClosedLoop as CL
from piezofgm.io.names import Synthesis
from piezofgm.models.statespace import matrices_from_dataset
from piezofgm.studies.closedloop import closed_loop_responses
from piezofgm.studies.synthesis import synthesize

__all__ = ["THICKNESS_VARIABLES", "thickness_comparison"]

#: Variables of the closedloop artifact kept per thickness (reduced model, open loop and nominal).
THICKNESS_VARIABLES = (CL.Y_IMPULSE, CL.V_IMPULSE, CL.T_FY_MAG, CL.BAND_PEAK_RATIO, CL.PEAK_V,
                       CL.SETTLING_TIME, CL.SPECTRAL_ABSCISSA, CL.STABLE)

_LOG = logging.getLogger("piezofgm.stage")


def thickness_comparison(physics: Mapping[str, Any], thicknesses: Sequence[float], n: float,
                         synthesis: Mapping[str, Any], responses: Mapping[str, Any], *,
                         log: logging.Logger | None = None) -> xr.Dataset:
    """Reduced-model responses, open loop and nominal controller, for several piezo thicknesses.

    Parameters
    ----------
    physics : mapping
        Config sections ``beam``, ``piezo``, ``damping``, ``loads``, ``modal``
        of the case (missing keys take the defaults).
    thicknesses : sequence of float
        Piezo-layer thicknesses (m), each replacing ``piezo.thickness``.
    n : float
        Volume-fraction index.
    synthesis : mapping
        Nominal design options: ``modes``, ``effort_weight``, ``noise_weight``,
        ``backoff``, ``tolerance``.
    responses : mapping
        ``t_end``, ``dt``, ``w_min``, ``w_max``, ``w_points``, ``settling_band``, ``impulse``.
    log : logging.Logger, optional
        Where the designs are reported.

    Returns
    -------
    xarray.Dataset
        :data:`THICKNESS_VARIABLES` of the reduced model, for the open loop and
        the nominal controller, with a leading dimension ``thickness`` (m),
        plus the natural frequencies ``omega_modes`` per thickness.

    Raises
    ------
    piezofgm.synthesis.SynthesisError
        If a design fails (the message names the stage, n and the thickness).

    Examples
    --------
    >>> phys = {"beam": {"elements": 4}}
    >>> syn = {"modes": 2, "effort_weight": 1e-5, "noise_weight": 1e-3, "backoff": 1.005, "tolerance": 0.02}
    >>> resp = {"t_end": 1.0, "dt": 0.01, "w_min": 1.0, "w_max": 1e3, "w_points": 50, "settling_band": 0.02,
    ...         "impulse": 1.0}
    >>> ds = thickness_comparison(phys, [0.005, 0.02], 2.0, syn, resp)
    >>> [float(t) for t in ds["thickness"].values], bool((ds["stable"] == 1).all())
    ([0.005, 0.02], True)
    """
    log = _LOG if log is None else log
    parts = []
    for t in thicknesses:
        cfg = copy.deepcopy(dict(physics))
        cfg["piezo"] = {**cfg.get("piezo", {}), "thickness": float(t)}
        case = f"stage thickness, n = {float(n):g}, piezo.thickness = {float(t):g} m"
        modal = modal_analysis(cfg, float(n))
        try:
            K = matrices_from_dataset(synthesize("nominal", modal, None, synthesis, log=log), Synthesis.CONTROLLER)
        except Exception as exc:
            raise type(exc)(f"{case}: {exc}") from exc
        cl = closed_loop_responses(modal, {"nominal": K, "robust": K}, modes=int(synthesis["modes"]), **responses)
        part = cl[[str(v) for v in THICKNESS_VARIABLES] + [str(CL.OMEGA_MODES)]]
        part = part.sel(model="reduced", controller=["open_loop", "nominal"]).drop_vars("model")
        log.info("%s: nominal controller on the reduced model: peak |V| %.4g V, band-peak change %s dB", case,
                 float(part[CL.PEAK_V].sel(controller="nominal")),
                 ", ".join(f"{20 * np.log10(r):+.2f}" for r in
                           part[CL.BAND_PEAK_RATIO].sel(controller="nominal").values[:int(synthesis["modes"])]))
        parts.append(part.expand_dims(thickness=[float(t)]))
    ds = xr.concat(parts, dim="thickness", data_vars="all", coords="minimal", compat="override",
                   combine_attrs="override")
    ds["thickness"].attrs.update(units="m", long_name="piezo-layer thickness (actuator and sensor)")
    for k in (CL.IMPULSE, CL.REDUCTION_MODES, CL.N, CL.SETTLING_BAND):
        ds[str(k)] = cl[str(k)]
    return ds
