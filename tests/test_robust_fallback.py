"""The robust synthesis does not give up early (issue 10, item 3).

``robust_hinfsyn_lmi`` tries the searches of ``search_plan`` in order and
returns the first verified controller; the error lists every search. Hand
case: ``x' = -x + w + f``, ``z = c x``, ``y = x`` (the control has no effect):
the worst norm over ``|delta| <= 1`` is ``1 / (1 - c)`` for ``c < 1``, and no
controller exists for ``c >= 1``. The beam designs at n = 2 with the paper's
Eq. (46) bound and with uniform 0.5 % damping (whose per-block searches from
the internal scale failed, before the D-K iteration started from the scalar
optimum) must come out certified.
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from piezofgm.models.uncertainty import UncertaintyBlock
from piezofgm.synthesis import SynthesisError, robust_hinfsyn_lmi
from piezofgm.synthesis.robust import search_plan


def hand_plant(c):
    return control.ss([[-1.0]], [[1.0, 1.0, 0.0]], [[c], [1.0], [1.0]], np.zeros((3, 3)))


def test_first_search_that_succeeds_is_the_result_unchanged():
    blocks = [UncertaintyBlock("real", 1)]
    K, _, alpha, info = robust_hinfsyn_lmi(hand_plant(0.6), 1, 1, blocks)
    K0, _, alpha0, info0 = robust_hinfsyn_lmi(hand_plant(0.6), 1, 1, blocks, fallback=False)
    assert alpha == pytest.approx(1 / (1 - 0.6), rel=1e-3)
    assert alpha == alpha0 and all(np.array_equal(getattr(K, m), getattr(K0, m)) for m in "ABCD")
    assert info["search_attempt"] == 0 and info["search_attempts"][0]["error"] == ""
    assert info["verified"].achieved == alpha


def test_the_error_lists_every_search_tried():
    # c = 1.5 is proven infeasible before any search (tests/test_obstruction.py); without
    # the proof the plan is searched in full
    with pytest.raises(SynthesisError) as exc:
        robust_hinfsyn_lmi(hand_plant(1.5), 1, 1, [UncertaintyBlock("real", 1)], multiplier="per_block",
                           certify_infeasibility=False)
    msg = str(exc.value)
    assert "after 5 multiplier searches" in msg
    for i, step in enumerate(search_plan("per_block", 1e3, 7)):
        assert f"[{i + 1}] {step['multiplier']} multiplier, beta in [1/{step['beta_range']:.3g}" in msg
    with pytest.raises(SynthesisError, match="after 1 multiplier searches"):
        robust_hinfsyn_lmi(hand_plant(1.5), 1, 1, [UncertaintyBlock("real", 1)], fallback=False,
                           certify_infeasibility=False)


def test_searches_of_one_prescaling_share_their_levels(monkeypatch):
    # One real block: the per-block and the scalar searches prescale alike, so the
    # five searches of the plan share the levels solved before any rescaling.
    # c = 1.5 has no certified controller. Searches 1, 2 and 4 solve the grid
    # [-3, 3] in steps of 1 (log10 of the internal scale, 7 points, all
    # infeasible: the walk from the centre finds nothing feasible near it and
    # solves the whole grid), searches 3 and 5 the grid [-6, 6] in steps of 0.5
    # (25 points, the 7 among them), whose best level lies inside it (at -5.5,
    # with the Lyapunov bound of the LMIs), so that neither extends it before it
    # rescales. Shared: search 2 reuses all 7 points of search 1, search 3 7,
    # search 4 all 7, search 5 all 25 of search 3's: 46 solves fewer, and the
    # same searches with the same outcome.
    import piezofgm.synthesis.robust as robust
    from piezofgm.synthesis.lmis import LMIProblem

    solves = []
    real_solve = LMIProblem.solve

    def counted(self, prob, solver, options):
        solves.append(1)
        return real_solve(self, prob, solver, options)

    monkeypatch.setattr(LMIProblem, "solve", counted)

    def run():
        solves.clear()
        with pytest.raises(SynthesisError, match="after 5 multiplier searches") as exc:
            robust_hinfsyn_lmi(hand_plant(1.5), 1, 1, [UncertaintyBlock("real", 1)], multiplier="per_block",
                               certify_infeasibility=False)
        return str(exc.value), len(solves)

    shared_msg, shared = run()
    real_once = robust._solve_once
    monkeypatch.setattr(robust, "_solve_once", lambda *a, **k: real_once(*a, **{**k, "memos": None}))
    plain_msg, plain = run()
    assert shared_msg == plain_msg
    assert plain - shared == 46


def test_search_plan_widens_and_falls_back():
    plan = search_plan("per_block", 1e3, 5)
    assert [p["multiplier"] for p in plan] == ["per_block", "per_block", "per_block", "scalar", "scalar"]
    # the D-K iteration from the scalar optimum first, then from the internal scale
    assert [p["start"] for p in plan[:3]] == ["scalar", "scale", "grid"]
    assert plan[2]["beta_range"] == plan[4]["beta_range"] == 1e6
    # at least one point per half decade on the wide grid: log10(1e6^2) = 12 decades
    assert plan[4]["beta_grid"] == 25
    assert search_plan("scalar", 10.0, 50)[1]["beta_grid"] == 50
    assert len(search_plan("per_block", 1e3, 5, fallback=False)) == 1


def _robust_design(overrides):
    from piezofgm.beam.modal import ModalResult
    from piezofgm.config import resolve_config
    from piezofgm.models.lft import uncertain_model_from_dataset
    from piezofgm.studies.modal import modal_database
    from piezofgm.studies.reduction import reduce
    from piezofgm.studies.synthesis import synthesize

    cfg = resolve_config(overrides)
    md = modal_database(cfg, 2.0)
    red = reduce(md, modes=2, uncertainty=cfg["reduction"]["uncertainty"],
                 error_bound=cfg["reduction"]["error_bound"])
    c = cfg["control"]
    params = {"modes": 2, "uncertainty": cfg["reduction"]["uncertainty"],
              **{k: c[k] for k in ("effort_weight", "noise_weight", "backoff", "tolerance", "robust")}}
    return red, synthesize("robust", ModalResult.from_dataset(md), uncertain_model_from_dataset(red, "M"), params)


def _assert_certified(ds, tol):
    # the stage's acceptance: verified scaled small-gain norm, stable on the reduced and
    # full models and at every vertex of the kept modes' parameter box
    assert float(ds["scaled_norm"]) <= 1 + tol
    assert int(ds["stable_reduced"]) == 1 and int(ds["stable_full"]) == 1
    assert float(ds["full_vertex_spectral_abscissa"]) < 0
    assert np.isfinite(float(ds["gamma"])) and float(ds["gamma"]) > 0


@pytest.mark.slow
def test_design_with_the_papers_bound_at_n2_is_certified():
    red, ds = _robust_design({"reduction": {"error_bound": {"kind": "paper"}}})
    assert red.attrs["error_bound_kind"] == "paper"
    np.testing.assert_allclose(red["e_gain"].values[0], 1e-8)
    _assert_certified(ds, 0.02)


@pytest.mark.slow
def test_design_under_uniform_half_percent_damping_at_n2_is_certified():
    red, ds = _robust_design({"damping": {"method": "uniform", "ratio": 0.005}})
    _assert_certified(ds, 0.02)
    # by the first search of the plan, the D-K iteration from the scalar optimum: the
    # per-block searches from the internal scale fail here (one ends in a solver
    # failure, the other with no controller passing the verification), and the
    # scalar fallback's level is eight times higher
    info = json.loads(ds.attrs["synthesis_info"])
    assert info["search_attempt"] == 0
