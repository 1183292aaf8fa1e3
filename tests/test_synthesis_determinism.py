"""The same design whatever the solver's numerical settings.

The robust design of the paper case at n = 2 is made twice: with Clarabel's
default settings and with perturbed ones (ten times the static
regularisation of the KKT system, a different equilibration). A
well-conditioned synthesis gives the same search attempt, the same
robust-performance level alpha within 0.5 % and the same verdict of every
claim about the robust controller. A design that depends on where a badly
scaled solve happened to stop fails here.

The Eq. (46)-bound design (``reduction.error_bound.kind: paper``) does not
meet this yet. Its D-K iteration, started from the scalar optimum, ends 0.27 %
apart under the perturbed settings (5 % when it started from the internal
scale), and the back-off then rebuilds its controllers from nearly singular
``I - X Y`` (condition numbers 1e8-1e12): under the perturbed settings the
best-conditioned candidate fails the verification and the next one passes,
so alpha ends 0.9 % apart. It is not among the cases until the back-off is
conditioned as well.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from piezofgm.beam.modal import ModalResult
from piezofgm.config import resolve_config
from piezofgm.models.lft import uncertain_model_from_dataset
from piezofgm.models.statespace import robust_plant
from piezofgm.studies.claims import control_claims
from piezofgm.studies.closedloop import closed_loop_responses
from piezofgm.studies.modal import modal_database
from piezofgm.studies.reduction import reduce
from piezofgm.studies.synthesis import synthesize
from piezofgm.synthesis import robust_hinfsyn_lmi

PERTURBED = {"static_regularization_constant": 1e-7, "equilibrate_max_iter": 20}

CASES = {"paper_n2": {}}


@functools.lru_cache(maxsize=None)
def _case(name):
    cfg = resolve_config(CASES[name])
    md = modal_database(cfg, 2.0)
    red = reduce(md, modes=2, uncertainty=cfg["reduction"]["uncertainty"],
                 error_bound=cfg["reduction"]["error_bound"])
    c = cfg["control"]
    nominal = synthesize("nominal", ModalResult.from_dataset(md), None,
                         {"modes": 2, **{k: c[k] for k in ("effort_weight", "noise_weight", "backoff", "tolerance")}})
    return cfg, md, red, nominal


def _design(name, solver_options):
    cfg, md, red, _ = _case(name)
    c = cfg["control"]
    unc = uncertain_model_from_dataset(red, "M")
    P = robust_plant(unc.M, unc.n_delta, c["effort_weight"], c["noise_weight"])
    return robust_hinfsyn_lmi(P, 1, 1, unc.structure, multiplier=c["robust"]["multiplier"],
                              beta_grid=int(c["robust"]["beta_points"]), n_samples=int(c["robust"]["samples"]),
                              backoff=float(c["backoff"]), tol=float(c["tolerance"]), solver_options=solver_options)


def _robust_verdicts(name, K):
    cfg, md, red, nominal = _case(name)
    s = cfg["simulation"]
    cl = closed_loop_responses(md, {"nominal": nominal, "robust": K}, modes=2, t_end=s["t_end"], dt=s["dt"],
                               w_min=s["w_min"], w_max=s["w_max"], w_points=s["w_points"],
                               settling_band=s["settling_band"], impulse=1.0)
    rows = control_claims([cl], [red], thickness=cfg["piezo"]["thickness"],
                          max_field=cfg["piezo"]["max_field"]).rows
    return {r["claim"]: r["holds"] for r in rows if "robust" in r["claim"]}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_perturbed_solver_settings_give_the_same_design(name):
    K0, _, alpha0, info0 = _design(name, None)
    K1, _, alpha1, info1 = _design(name, PERTURBED)
    assert info1["search_attempt"] == info0["search_attempt"]
    assert alpha1 == pytest.approx(alpha0, rel=5e-3)
    v0, v1 = _robust_verdicts(name, K0), _robust_verdicts(name, K1)
    assert v0 and v0 == v1
    # the levels found on the way are solutions, not stops of an inaccurate solve
    for info in (info0, info1):
        assert info["solve_counts"].get("solver_error", 0) == 0
        assert np.isfinite(info["lmi_optimum"])
