"""Configurations that cannot mean anything are refused, before any job and in the synthesis.

A point force or an output at a support that holds the deflection has a zero
modal gain on every mode; full-length piezo layers on a beam whose supports
hold every DOF they act on (clamped-clamped: ``u0``, ``phi`` and ``dw0/dx`` at
both ends) have zero actuator and sensor gains on every mode. The expected
held ends are those of the supports (a clamp, a pin and a roller hold ``w``;
a free end does not), and each rule is checked against the gains the modal
analysis computes on the 8-element mesh, an independent path (eigenvectors of
the assembled model rather than the rule's one-element layer vectors).
"""

from __future__ import annotations

import numpy as np
import pytest

import piezofgm
from piezofgm.config import ConfigError, resolve_config, schema
from piezofgm.studies import synthesis as synthesis_study
from piezofgm.studies.checks import check_pipeline_config, held_positions, layers_move_no_mode, pipeline_problems
from piezofgm.studies.synthesis import synthesize, zero_channels
from piezofgm.synthesis import SynthesisError

BOUNDARIES = schema()["properties"]["beam"]["properties"]["boundary"]["enum"]
THEORIES = schema()["properties"]["beam"]["properties"]["theory"]["enum"]
PARAMS = {"modes": 2, "effort_weight": 1e-5, "noise_weight": 1e-3, "backoff": 1.005, "tolerance": 0.02}


def test_held_ends_of_each_boundary_are_its_supports():
    # By hand: the cantilever is clamped at x = 0 only; the clamped-clamped beam at both ends;
    # the simply-supported beam is pinned at x = 0 and on a roller at x = L.
    assert held_positions("clamped-free") == {0.0: "clamped"}
    assert held_positions("clamped-clamped") == {0.0: "clamped", 1.0: "clamped"}
    assert held_positions("simply-supported") == {0.0: "pinned", 1.0: "roller"}
    assert set(BOUNDARIES) == {"clamped-free", "clamped-clamped", "simply-supported"}


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_the_modal_shapes_vanish_exactly_at_the_held_ends_and_not_elsewhere(boundary):
    res = piezofgm.modal_analysis({"beam": {"boundary": boundary}}, 2.0, n_modes=4)
    ends = {0.0: res.mode_shapes[:, 0], 1.0: res.mode_shapes[:, -1]}
    for x, w in ends.items():
        if x in held_positions(boundary):
            assert np.all(w == 0.0), (x, w)
        else:
            assert np.all(np.abs(w) > 0.1 * np.abs(res.mode_shapes).max(axis=1)), (x, w)


@pytest.mark.parametrize("boundary", BOUNDARIES)
@pytest.mark.parametrize("where", ["disturbance_position", "output_position"])
@pytest.mark.parametrize("x", [0.0, 0.37, 1.0])
def test_a_load_or_output_is_refused_exactly_where_its_modal_gain_is_zero(boundary, where, x):
    other = "output_position" if where == "disturbance_position" else "disturbance_position"
    loads = {where: x, other: 0.37}
    cfg = resolve_config({"beam": {"boundary": boundary}, "loads": loads})
    res = piezofgm.modal_analysis(cfg, 2.0)
    gain = res.b_force if where == "disturbance_position" else res.c_output
    refused = [m for p, m in pipeline_problems(cfg) if p == f"loads.{where}"]
    assert bool(refused) == (not gain.any()), (refused, gain)
    if refused:
        assert f"beam.boundary = {boundary}" in refused[0]


@pytest.mark.parametrize("theory", THEORIES)
@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_layers_that_reach_no_mode_are_refused_as_the_modal_gains_say(boundary, theory):
    loads = {"disturbance_position": 0.37, "output_position": 0.37}
    cfg = resolve_config({"beam": {"boundary": boundary, "theory": theory}, "loads": loads})
    res = piezofgm.modal_analysis(cfg, 2.0)
    # The scale of each gain: the cantilever's first mode (paper case: 6.7e-6 and 52).
    ref = piezofgm.modal_analysis({"beam": {"theory": theory}}, 2.0, n_modes=1)
    zero = (np.abs(res.b_actuator).max() < 1e-9 * abs(ref.b_actuator[0])
            and np.abs(res.c_sensor).max() < 1e-9 * abs(ref.c_sensor[0]))
    assert zero == (boundary == "clamped-clamped")
    assert layers_move_no_mode(cfg) == zero
    problems = dict(pipeline_problems(cfg))
    if zero:
        assert problems["beam.boundary"].startswith("= clamped-clamped holds every DOF the full-length piezo")
        assert "use clamped-free or simply-supported" in problems["beam.boundary"]
    else:
        assert problems == {}


def test_a_clamped_clamped_beam_lists_every_reason_at_once():
    with pytest.raises(ConfigError) as err:
        check_pipeline_config(resolve_config({"beam": {"boundary": "clamped-clamped"}}))
    paths = [p.split(" ")[0] for p in err.value.problems]
    assert paths == ["loads.disturbance_position", "loads.output_position", "beam.boundary"]


def test_the_rule_also_applies_to_a_scenario():
    cfg = {**resolve_config(), "scenario_grids": {},
           "scenarios": {"cc": {"beam": {"boundary": "clamped-clamped"}}}}
    with pytest.raises(ConfigError, match=r"^scenario 'cc': loads\.disturbance_position = 1 is the end x = L"):
        check_pipeline_config(cfg)


def test_the_synthesis_refuses_a_zero_performance_channel_naming_stage_and_case():
    # Library use skips the cross-key rules: the synthesis itself refuses (no gamma 0 result).
    modal = piezofgm.modal_analysis({"beam": {"boundary": "clamped-clamped"}}, 2.0)
    with pytest.raises(ValueError, match=r"^stage synthesis, kind nominal, n = 2: the reduced model's "
                                         r"performance channel f -> y .* and control channel V -> v_s .* "
                                         r"are identically zero"):
        synthesize("nominal", modal, None, PARAMS)
    modal = piezofgm.modal_analysis({"loads": {"output_position": 0.0}}, 3.0)
    with pytest.raises(ValueError, match=r"n = 3: the reduced model's performance channel f -> y "
                                         r"\(disturbance at x = 20 m, output at x = 0 m\) is identically zero"):
        synthesize("nominal", modal, None, PARAMS)


def test_the_synthesis_refuses_a_zero_control_channel():
    # EBT clamped-clamped: the layer vectors cancel only to rounding (gains ~1e-20 instead of 1e-5).
    cfg = {"beam": {"boundary": "clamped-clamped", "theory": "ebt"},
           "loads": {"disturbance_position": 0.37, "output_position": 0.37}}
    modal = piezofgm.modal_analysis(cfg, 2.0)
    assert zero_channels(modal, 2) and zero_channels(modal, 2)[0].startswith("control channel V -> v_s")
    with pytest.raises(ValueError, match=r"control channel V -> v_s .* is identically zero"):
        synthesize("nominal", modal, None, PARAMS)


def test_a_simply_supported_beam_with_interior_loads_builds_a_controller():
    cfg = {"beam": {"boundary": "simply-supported"},
           "loads": {"disturbance_position": 0.37, "output_position": 0.37}}
    assert pipeline_problems(resolve_config(cfg)) == []
    modal = piezofgm.modal_analysis(cfg, 2.0)
    assert zero_channels(modal, 2) == []
    ds = synthesize("nominal", modal, None, PARAMS)
    assert float(ds["gamma"]) > 0 and bool(ds["stable_reduced"])


def test_a_reported_gamma_of_zero_is_a_failed_synthesis(monkeypatch):
    modal = piezofgm.modal_analysis({}, 2.0)
    real = synthesis_study._design

    def zero_gamma(*args, **kwargs):
        d = real(*args, **kwargs)
        d.gamma = 0.0
        return d

    monkeypatch.setattr(synthesis_study, "_design", zero_gamma)
    with pytest.raises(SynthesisError, match=r"n = 2: the synthesis reported gamma = 0\.0, not a positive"):
        synthesize("nominal", modal, None, PARAMS)
