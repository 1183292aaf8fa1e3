"""Stage ``margins``: structured-singular-value robust stability margins of one case.

For the real modal uncertainty of the reduced modes (the truncation blocks of
the design model set to zero: the truncated modes are kept exactly, as the
FE gives them), each controller's closed loop with the full-order model gets
a guaranteed margin (1 / max mu upper bound) and a destabilising
perturbation. The margins do not read the Monte Carlo:
:func:`piezofgm.studies.margins_check.check_samples` (stage ``margins_check``)
checks its samples against the guarantee.
"""

from __future__ import annotations

import logging
from typing import Any, Mapping

import numpy as np
import xarray as xr

from piezofgm.beam.modal import ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import Margins as MG
from piezofgm.io.names import Reduction
from piezofgm.models.lft import structure_from_dataset
from piezofgm.models.statespace import matrices_from_dataset, modal_model
from piezofgm.robustness import margins as mg
from piezofgm.robustness import mu

__all__ = ["stability_margins", "check_consistent", "LMI_STATUSES"]

#: The solver statuses counted in the artifact (anything else counts as ``other``).
LMI_STATUSES = ("Solved", "AlmostSolved", "other")

_LOG = logging.getLogger("piezofgm.stage")
_v = artifacts.variable


def _margin_of(cl, blocks, w: np.ndarray, mp: Mapping, seed: int, k_max: float, absc: float,
               log: logging.Logger, label: str) -> dict:
    """Guaranteed margin and destabilising perturbation of one closed loop."""
    if absc >= 0:
        log.info("%s: the nominal closed loop with the full model is unstable (abscissa %.4g): margin 0",
                 label, absc)
        return dict(margin=0.0, mu_peak=np.inf, w_peak=np.nan, destab=0.0, dvec=np.zeros(len(blocks)),
                    w=w, mu=np.full(w.size, np.inf), gap=np.nan, lmis=np.zeros(len(LMI_STATUSES), int))
    mu.solver_statuses(reset=True)
    try:
        res = mg.robust_stability_margin(cl, blocks, w, epsilon=float(mp["epsilon"]), search_k_max=k_max,
                                         search_samples=int(mp["search_samples"]),
                                         rng=np.random.default_rng(seed))
    except RuntimeError as exc:  # a bound not proven: a numerical failure of this loop, named
        raise RuntimeError(f"{label}: {exc}") from exc
    st = mu.solver_statuses(reset=True)
    lmis = [st.get(k, 0) for k in LMI_STATUSES[:-1]]
    lmis.append(sum(st.values()) - sum(lmis))
    dvec = res.destabilizing_delta if res.destabilizing_delta is not None else np.full(len(blocks), np.nan)
    return dict(margin=res.guaranteed_margin, mu_peak=res.mu_peak, w_peak=res.w_peak,
                destab=res.destabilizing_scale, dvec=dvec, w=res.w, mu=res.mu_upper, gap=res.info["gap"],
                lmis=np.array(lmis, dtype=int))


def check_consistent(case: str, controller: str, margin: float, destab: float) -> None:
    """Stop if a destabilising perturbation is smaller than the guaranteed margin (a contradiction).

    Parameters
    ----------
    case : str
        The stage and n, for the message.
    controller : str
    margin, destab : float
        The guaranteed margin and the smallest destabilising scale found.

    Raises
    ------
    RuntimeError
        If ``destab < margin`` (beyond a relative 1e-6 for the bisections' rounding).

    Examples
    --------
    >>> check_consistent("stage margins, n = 5", "robust", 2.0, 2.5)
    >>> check_consistent("stage margins, n = 5", "robust", 2.0, 1.5)
    Traceback (most recent call last):
    ...
    RuntimeError: stage margins, n = 5, controller robust: a perturbation of size 1.5 destabilises the loop, below the guaranteed margin 2: the guarantee is contradicted
    """
    if np.isfinite(destab) and destab < margin * (1 - 1e-6):
        raise RuntimeError(f"{case}, controller {controller}: a perturbation of size {destab:.8g} destabilises the "
                           f"loop, below the guaranteed margin {margin:.8g}: the guarantee is contradicted")


def _without_residual(M: tuple, q: int) -> tuple:
    """``M`` (matrices) with no feedthrough from ``[V, f]`` to ``[y, v_s]`` (its uncertainty channels unchanged)."""
    A, B, C, D = M
    D = np.array(D, dtype=float)
    D[q:, q:] = 0.0
    return A, B, C, D


def stability_margins(modal: ModalResult, reduction: xr.Dataset, controllers: Mapping[str, Any],
                      params: Mapping[str, Any],
                      *, log: logging.Logger | None = None) -> xr.Dataset:
    """Guaranteed robust stability margins of the closed loops of one case, checked by sampling.

    Parameters
    ----------
    modal : ModalResult
        Modal data of the case (the full-order model).
    reduction : xarray.Dataset
        The reduction stage's artifact: the uncertain model ``M`` (its real
        modal blocks are used) with the box ranges in the attributes of ``M_A``.
    controllers : mapping
        ``name -> controller``: the matrices ``(A, B, C, D)`` of an output
        feedback (or its :class:`control.StateSpace`) or an ndarray gain
        (state feedback ``V = -K x_r``).
    params : mapping
        ``margin`` (section ``montecarlo.margin``: ``grid_points``,
        ``epsilon``, ``search_samples``), ``seed``, ``modes``, ``w_min``,
        ``w_max`` (rad/s).
    log : logging.Logger, optional
        Where the margins are reported (default: ``piezofgm.stage``).

    Returns
    -------
    xarray.Dataset
        Per controller: ``guaranteed_margin`` (1 / a mu upper bound proven at
        every frequency), ``mu_peak``, ``w_peak``, ``destabilizing_scale``,
        ``margin_gap`` (their ratio), ``destabilizing_delta``, the D-G LMIs
        solved by solver status (``dg_lmi_solves``) and the mu upper bound
        over its frequency grid.

    Raises
    ------
    RuntimeError
        If a destabilising perturbation is smaller than the guaranteed margin
        (:func:`check_consistent`).

    Examples
    --------
    >>> import numpy as np, xarray as xr, piezofgm
    >>> from piezofgm.models.lft import modal_lft_from_result, uncertain_model_to_dataset
    >>> from piezofgm.studies.margins import stability_margins
    >>> modal = piezofgm.modal_analysis({"beam": {"elements": 8}}, 2.0)
    >>> red = uncertain_model_to_dataset(modal_lft_from_result(modal, 2, 0.01, 0.01))
    >>> red["M_A"].attrs.update(r_omega=0.01, r_zeta=0.01)
    >>> params = {"margin": {"grid_points": 15, "epsilon": 0.0, "search_samples": 10}, "seed": 1,
    ...           "modes": 2, "w_min": 0.1, "w_max": 1000.0}
    >>> ds = stability_margins(modal, red, {"open_loop": np.zeros(4)}, params)
    >>> bool(ds["guaranteed_margin"].sel(controller="open_loop") > 1)   # a damped beam, 1 % box
    True
    """
    log = _LOG if log is None else log
    n = float(modal.n)
    case = f"stage margins, n = {n:g}"
    mp, modes = params["margin"], int(params["modes"])
    M = matrices_from_dataset(reduction, Reduction.UNCERTAIN_MODEL)
    attrs = reduction[f"{Reduction.UNCERTAIN_MODEL}_A"].attrs
    r_omega = float(attrs.get(Reduction.R_OMEGA_ATTR, np.nan))
    r_zeta = float(attrs.get(Reduction.R_ZETA_ATTR, np.nan))
    Mr, blocks = mg.real_blocks_data(M, structure_from_dataset(reduction, Reduction.UNCERTAIN_MODEL))
    # The loop is the kept modes of M plus the truncated modes (``extra``) exactly: a static
    # residual of the truncated modes in M's feedthrough (reduction.error_bound.kind =
    # static_corrected) is part of ``extra`` already, and is dropped here.
    Mr = _without_residual(Mr, blocks.n_channels)
    q, block_names = blocks.n_channels, blocks.names
    extra = modal_model(modal, list(range(modes, modal.n_modes))) if modal.n_modes > modes else None
    w = np.geomspace(float(params["w_min"]), float(params["w_max"]), int(mp["grid_points"]))
    k_max = 0.99 / max(r_omega, r_zeta)
    data, coords, rows = {}, {}, []
    for c, K in controllers.items():
        if isinstance(K, np.ndarray):
            cl = mg.uncertain_closed_loop_data(Mr, q, extra=extra, state_feedback=K)
        else:
            cl = mg.uncertain_closed_loop_data(Mr, q, K, extra=extra)
        absc = float(np.linalg.eigvals(cl[0]).real.max())
        r = _margin_of(cl, blocks, w, mp, int(params["seed"]), k_max, absc, log, f"{case}, {c}")
        r.update(absc=absc)
        if absc < 0:
            log.info("%s, %s: mu upper bound %.6g proven at every frequency (binding at %.4g rad/s) -> "
                     "guaranteed margin %.6g; smallest destabilising perturbation found %.6g (ratio %.6f; search "
                     "up to %.3g); D-G LMIs %s", case, c, r["mu_peak"], r["w_peak"], r["margin"], r["destab"],
                     r["gap"], k_max, dict(zip(LMI_STATUSES, r["lmis"].tolist())))
        check_consistent(case, c, r["margin"], r["destab"])
        data[f"{c}_mu_upper"] = _v((f"{c}_frequency",), r["mu"], "1",
                                   f"certified upper bound of mu (regularised, epsilon = {mp['epsilon']}) "
                                   f"of the closed loop with the {c} controller")
        coords[f"{c}_frequency"] = (f"{c}_frequency", r["w"], {"units": "rad/s",
                                                               "long_name": f"frequency grid of the {c} bound"})
        rows.append(r)
    data.update(_summary(rows, k_max, n))
    coords[MG.CONTROLLER] = MG.CONTROLLER.coord(np.array(tuple(controllers), dtype=str))
    coords[MG.BLOCK] = MG.BLOCK.coord(np.array(block_names, dtype=str))
    coords[MG.LMI_STATUS] = MG.LMI_STATUS.coord(np.array(LMI_STATUSES, dtype=str))
    return xr.Dataset(data, coords=coords)


def _summary(rows: list[dict], k_max: float, n: float) -> dict:
    """The per-controller variables of the margins artifact."""
    def col(key):
        return [r[key] for r in rows]
    return {
        MG.GUARANTEED_MARGIN: MG.GUARANTEED_MARGIN.variable(("controller",), col("margin")),
        "mu_peak": _v(("controller",), col("mu_peak"), "1", "peak of the mu upper bound over frequency"),
        "w_peak": _v(("controller",), col("w_peak"), "rad/s", "frequency of the mu peak"),
        MG.DESTABILIZING_SCALE: MG.DESTABILIZING_SCALE.variable(("controller",), col("destab")),
        MG.MARGIN_GAP: MG.MARGIN_GAP.variable(("controller",), col("gap")),
        "destabilizing_delta": _v(("controller", "block"), np.vstack(col("dvec")), "1",
                                  "normalised deltas of that perturbation"),
        MG.LMI_SOLVES: MG.LMI_SOLVES.variable(("controller", MG.LMI_STATUS), np.vstack(col("lmis"))),
        "nominal_spectral_abscissa": _v(("controller",), col("absc"), "1/s",
                                        "spectral abscissa of the full-order closed loop at d = 0"),
        "search_limit": _v((), k_max, "1", "largest perturbation size searched (a modal parameter stays > 0)"),
        MG.N: MG.N.variable((), n),
    }
