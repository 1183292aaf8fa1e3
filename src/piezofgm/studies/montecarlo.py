"""Stage ``montecarlo``: modal- and material-level Monte Carlo of the closed loops of one case.

The same samples close every controller (the open loop, the nominal and
robust H-infinity controllers, the LQR/LQG designs). The modal level draws the
reduced modes' parameters in the designed box
(:func:`piezofgm.robustness.montecarlo.modal_level`); the material level
re-runs the finite elements per sample of the material parameters
(:func:`piezofgm.robustness.montecarlo.material_models`).

What the stage computes is what its readers use: the stability of every
sample and controller (batched eigenvalues; the stable fractions and their
Clopper-Pearson intervals for the tables, the per-sample verdicts for the
margins check), where the material samples fall relative to the design box,
and the min/max envelopes of the tip deflection over time only for the
controllers Fig. 8 draws (:data:`piezofgm.io.names.MonteCarlo.ENVELOPE_CONTROLLERS`).
"""

from __future__ import annotations

import logging
from typing import Any, Callable, Mapping

import numpy as np
import xarray as xr

from piezofgm.beam.modal import ModalData, ModalResult
from piezofgm.io import artifacts
from piezofgm.io.names import MonteCarlo as MC
from piezofgm.robustness import montecarlo as mc

__all__ = ["monte_carlo"]

_LOG = logging.getLogger("piezofgm.stage")
_v = artifacts.variable


def _progress(log: logging.Logger, case: str, label: str) -> Callable[[int, int], None]:
    """A progress callback logging each quarter (restarting for each batch)."""
    state = {"quarter": 0}

    def cb(done, total):
        quarter = 4 * done // total
        if quarter > state["quarter"]:
            state["quarter"] = quarter
            log.info("%s: %s %d/%d", case, label, done, total)
        if done >= total:
            state["quarter"] = 0
    return cb


def _level_variables(level: str, res: Mapping[str, mc.EvaluationResult], nt: int, conf: float,
                     log: logging.Logger, case: str) -> dict:
    """The variables ``<level>_*`` of one level."""
    names = tuple(res)
    sd = "sample" if level == "modal" else "sample_material"
    data = {MC.level(level, MC.STABLE): MC.level(level, MC.STABLE).variable(
        ("controller", sd), np.stack([res[c].stable.astype(np.int8) for c in names])),
        f"{level}_spectral_abscissa": _v(("controller", sd), np.stack([res[c].abscissa for c in names]), "1/s",
                                         f"{level} level: largest real part of the closed-loop poles")}
    env = np.full((len(names), 2, nt), np.nan)
    for i, c in enumerate(names):
        if res[c].envelope is not None:
            env[i] = res[c].envelope[0]
    data[MC.level(level, MC.ENVELOPE_Y)] = MC.level(level, MC.ENVELOPE_Y).variable(
        ("controller", "statistic", "time"), env)
    frac, lo, hi = [], [], []
    for c in names:
        k = int(res[c].stable.sum())
        total = res[c].stable.size
        a, b = mc.clopper_pearson(k, total, conf)
        frac.append(k / total)
        lo.append(a)
        hi.append(b)
        log.info("%s: %s level, %s: stable %d/%d = %.4f (Clopper-Pearson %.0f%%: [%.4f, %.4f])", case,
                 level, c, k, total, k / total, 100 * conf, a, b)
    for var, vals in ((MC.STABLE_FRACTION, frac), (MC.STABLE_CI_LOW, lo), (MC.STABLE_CI_HIGH, hi)):
        data[MC.level(level, var)] = MC.level(level, var).variable(("controller",), vals)
    return data


def _material_variables(mats: ModalData, base: ModalData, factors: Mapping, modes: int,
                        unc: Mapping, log: logging.Logger, case: str) -> tuple[dict, dict]:
    """The material samples' factors and where their reduced modes fall relative to the design box."""
    names = list(factors)
    data = {
        "modes_material": _v((), mats.n_modes, "1", "modes kept in the material-level models"),
        "material_factor": _v(("parameter", "sample_material"), np.stack([factors[k] for k in names]), "1",
                              "multiplicative factor of the material parameter"),
    }
    rel_w = mats.omega[:, :modes] / base.omega[:modes] - 1.0
    rel_z = mats.zeta[:, :modes] / base.zeta[:modes] - 1.0
    data[MC.MATERIAL_REL_OMEGA] = MC.MATERIAL_REL_OMEGA.variable(("sample_material", "uncertain_mode"), rel_w)
    data[MC.MATERIAL_REL_ZETA] = MC.MATERIAL_REL_ZETA.variable(("sample_material", "uncertain_mode"), rel_z)
    in_box = (np.abs(rel_w) <= float(unc["frequency"])).all(1) & (np.abs(rel_z) <= float(unc["damping"])).all(1)
    data[MC.MATERIAL_IN_BOX] = MC.MATERIAL_IN_BOX.variable(("sample_material",), in_box.astype(np.int8))
    Sm = in_box.size
    log.info("%s: material samples inside the %.3g/%.3g modal box: %d/%d; |d omega/omega| up to %.4f",
             case, unc["frequency"], unc["damping"], int(in_box.sum()), Sm, np.abs(rel_w).max())
    coords = {
        "parameter": ("parameter", np.array(names, dtype=str),
                      {"units": "1", "long_name": "sampled material parameter"}),
        "sample_material": ("sample_material", np.arange(Sm),
                            {"units": "1", "long_name": "material-level sample"}),
    }
    return data, coords


def _material_level(params: Mapping, n: float, base: ModalData, controllers: Mapping, ev: Mapping,
                    seq: np.random.SeedSequence, log: logging.Logger, case: str):
    """Material-level samples, closed with every controller designed on the nominal model."""
    mcp = params["montecarlo"]
    rng_m = np.random.default_rng(seq)
    spreads = {k: v for k, v in mcp["material"].items() if k != "distribution"}
    factors = mc.sample_material_factors(rng_m, int(mcp["material_samples"]), spreads,
                                         mcp["material"]["distribution"])
    mats = mc.material_models(params["physics"], n, factors, n_modes=base.n_modes,
                              damping=mcp["material_damping"], progress=_progress(log, case, "material FE solves"))
    if mats.n_modes < base.n_modes:
        log.info("%s: some material samples have fewer flexural modes; the batch keeps the first %d of %d",
                 case, mats.n_modes, base.n_modes)
    results = {}
    for name, K in controllers.items():
        A, B, C = mc.close_loops(mats, K)
        t = ev["t"] if name in MC.ENVELOPE_CONTROLLERS["material"] else None
        results[name] = mc.evaluate_closed_loops(A, B, C[:, :1], t, impulse=ev["impulse"])
    return factors, mats, results


def monte_carlo(modal: ModalResult, controllers: Mapping[str, Any], params: Mapping[str, Any],
                *, log: logging.Logger | None = None) -> xr.Dataset:
    """Modal- and material-level Monte Carlo of the closed loops of one case.

    Parameters
    ----------
    modal : ModalResult
        Modal data of the case (the nominal full-order model).
    controllers : mapping
        ``name -> controller`` in the order of the artifact's ``controller``
        coordinate: ``None`` (open loop), the matrices ``(A, B, C, D)`` of an
        output feedback ``V = K v_s`` (or its :class:`control.StateSpace`) or a 1-D gain (state feedback
        ``V = -K x_r``), see :func:`piezofgm.robustness.montecarlo.close_loops`.
    params : mapping
        ``montecarlo`` (section ``montecarlo`` without ``margin``: ``samples``,
        ``seed``, ``confidence``, ``material_samples``, ``material``,
        ``material_damping``), ``simulation`` (``t_end``, ``dt``: the time grid
        of the envelopes; other keys are ignored), ``reduction`` (``modes``,
        ``uncertainty`` with ``frequency``, ``damping``), ``impulse`` (N s),
        and ``physics`` (the sections of a finite-element solve, for the
        material level).
    log : logging.Logger, optional
        Where progress and results are reported (default: ``piezofgm.stage``).

    Returns
    -------
    xarray.Dataset
        The modal perturbations drawn, and per level (``modal``, and
        ``material`` if ``material_samples > 0``) and controller: stability and
        spectral abscissa per sample, stable fractions with Clopper-Pearson
        intervals, and the min/max envelopes of the tip-deflection impulse
        response (NaN for the controllers not in
        :data:`piezofgm.io.names.MonteCarlo.ENVELOPE_CONTROLLERS`); at the
        material level also the sampled factors and the reduced modes'
        parameters relative to the design box (names:
        :class:`piezofgm.io.names.MonteCarlo`).

    Examples
    --------
    >>> import piezofgm
    >>> from piezofgm.studies.montecarlo import monte_carlo
    >>> modal = piezofgm.modal_analysis({"beam": {"elements": 8}}, 2.0)
    >>> params = {"montecarlo": {"samples": 8, "seed": 1, "confidence": 0.95, "material_samples": 0},
    ...           "simulation": {"t_end": 2.0, "dt": 0.05},
    ...           "reduction": {"modes": 2, "uncertainty": {"frequency": 0.01, "damping": 0.01}},
    ...           "impulse": 1.0}
    >>> ds = monte_carlo(modal, {"open_loop": None}, params)
    >>> float(ds["modal_stable_fraction"].sel(controller="open_loop"))   # a damped beam
    1.0
    """
    log = _LOG if log is None else log
    n = float(modal.n)
    case = f"stage montecarlo, n = {n:g}"
    sim, red, mcp = params["simulation"], params["reduction"], params["montecarlo"]
    base = modal.data()
    modes, unc, S = int(red["modes"]), red["uncertainty"], int(mcp["samples"])
    dt = float(sim["dt"])
    t = np.arange(int(round(float(sim["t_end"]) / dt)) + 1) * dt
    ev = dict(t=t, impulse=float(params["impulse"]))
    conf = float(mcp["confidence"])
    seq_modal, seq_material = np.random.SeedSequence(int(mcp["seed"])).spawn(2)
    # modal level: the reduced modes in the design box, truncated modes as the FE gives them
    d_omega, d_zeta, res_modal = mc.modal_level(
        base, controllers, modes=modes, rel_frequency=float(unc["frequency"]),
        rel_damping=float(unc["damping"]), samples=S, rng=np.random.default_rng(seq_modal),
        envelopes=MC.ENVELOPE_CONTROLLERS["modal"], **ev, progress=_progress(log, case, "modal level"))
    data = {
        "modal_d_omega": _v(("sample", "uncertain_mode"), d_omega, "1",
                            "normalised frequency perturbation d (omega = omega0 (1 + r_omega d))"),
        "modal_d_zeta": _v(("sample", "uncertain_mode"), d_zeta, "1",
                           "normalised damping perturbation d (zeta = zeta0 (1 + r_zeta d))"),
        MC.MODAL_BOX_SIZE: MC.MODAL_BOX_SIZE.variable(
            ("sample",), np.maximum(np.abs(d_omega).max(1), np.abs(d_zeta).max(1))),
        MC.R_OMEGA: MC.R_OMEGA.variable((), float(unc["frequency"])),
        MC.R_ZETA: MC.R_ZETA.variable((), float(unc["damping"])),
        MC.N: MC.N.variable((), n),
        "modes_full": _v((), base.n_modes, "1", "modes of the full-order model (modal level)"),
        "confidence": _v((), conf, "1", "two-sided level of the Clopper-Pearson intervals"),
    }
    data.update(_level_variables("modal", res_modal, t.size, conf, log, case))
    levels = ["modal"]
    coords = {
        MC.CONTROLLER: MC.CONTROLLER.coord(np.array(tuple(controllers), dtype=str)),
        MC.STATISTIC: MC.STATISTIC.coord(np.array(["min", "max"], dtype=str)),
        MC.TIME: MC.TIME.coord(t),
        "sample": ("sample", np.arange(S), {"units": "1", "long_name": "modal-level sample"}),
        "uncertain_mode": ("uncertain_mode", np.arange(1, modes + 1),
                           {"units": "1", "long_name": "uncertain (reduced) mode number"}),
    }
    if int(mcp["material_samples"]) > 0:
        factors, mats, res_mat = _material_level(params, n, base, controllers, ev, seq_material, log, case)
        data.update(_level_variables("material", res_mat, t.size, conf, log, case))
        mat_data, mat_coords = _material_variables(mats, base, factors, modes, unc, log, case)
        data.update(mat_data)
        coords.update(mat_coords)
        levels.append("material")
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["levels"] = ",".join(levels)
    return ds
