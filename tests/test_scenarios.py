"""Scenarios (piezofgm.studies.scenarios), their refusals, and the matched impulse of the lqr stage."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import control
import numpy as np
import pytest
import yaml

from piezofgm.config import ConfigError, default_config
from piezofgm.studies.checks import check_pipeline_config
from piezofgm.studies.scenarios import NAME_PATTERN, expand_scenarios, scenario_config, scenario_configs

ROOT = Path(__file__).resolve().parents[1]


def _config(**sections):
    cfg = default_config()
    cfg.update({"scenarios": {}, "scenario_grids": {}, "scenario_defaults": {}})
    cfg.update(copy.deepcopy(sections))
    return cfg


def test_the_default_study_has_the_scenarios_of_issue_11():
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    scenarios = expand_scenarios(cfg)
    assert list(scenarios)[0] == "paper" and scenarios["paper"] == {}
    named = [n for n in scenarios if n != "paper"]
    assert len(named) >= 12
    configs = scenario_configs(cfg)
    assert list(configs) == named
    uniform = {(c["damping"]["ratio"], c["control"]["effort_weight"])
               for c in configs.values() if c["damping"]["method"] == "uniform"}
    assert uniform == {(r, w) for r in (0.001, 0.002, 0.005, 0.01) for w in (1e-8, 3e-8, 1e-7)}
    kinds = {c["reduction"]["error_bound"]["kind"] for c in configs.values()}
    assert kinds == {"fitted", "paper", "static_corrected"}
    matched = [c["loads"]["impulse_match"] for c in configs.values() if c["loads"]["impulse_match"]]
    assert matched == [{"peak_voltage": 344.0, "controller": "smaller_R"}]
    for c in configs.values():  # every scenario at control.n_reference only
        assert c["control"]["n_values"] == [c["control"]["n_reference"]]
    for name in named:
        assert re.fullmatch(NAME_PATTERN, name)


def test_grid_names_say_their_values_and_defaults_go_under_overrides():
    cfg = _config(scenario_defaults={"control": {"n_values": [2.0]}, "montecarlo": {"samples": 50}},
                  scenario_grids={"g": {"damping.method": ["uniform"], "damping.ratio": [0.002, 0.01],
                                        "montecarlo.samples": [10, 20]}})
    sc = expand_scenarios(cfg)
    assert list(sc) == ["paper", "g_damping.ratio=0.002_montecarlo.samples=10",
                        "g_damping.ratio=0.002_montecarlo.samples=20",
                        "g_damping.ratio=0.01_montecarlo.samples=10", "g_damping.ratio=0.01_montecarlo.samples=20"]
    over = sc["g_damping.ratio=0.01_montecarlo.samples=20"]
    assert over == {"control.n_values": [2.0], "montecarlo.samples": 20, "damping.method": "uniform",
                    "damping.ratio": 0.01}
    c = scenario_config(cfg, "g_damping.ratio=0.01_montecarlo.samples=20")
    assert c["damping"]["ratio"] == 0.01 and c["montecarlo"]["samples"] == 20
    assert c["beam"] == default_config()["beam"] and "scenarios" not in c


@pytest.mark.parametrize("sections, words", [
    ({"scenarios": {"s1": {"damping": {"ratoi": 0.1}}}}, ["scenario 's1'", "damping.ratoi"]),
    ({"scenarios": {"s1": {"dampin": {"ratio": 0.1}}}}, ["scenario 's1'", "dampin"]),
    ({"scenarios": {"s1": {"damping": {"ratio": -1.0}}}}, ["scenario 's1'", "damping.ratio"]),
    ({"scenario_grids": {"g": {"damping.ratoi": [0.1, 0.2]}}}, ["scenario 'g_damping.ratoi=0.1'", "ratoi"]),
    ({"scenario_grids": {"g": {}}}, ["scenario_grids.g", "empty grid"]),
    ({"scenario_grids": {"g": {"damping.ratio": []}}}, ["scenario_grids.g.damping.ratio", "non-empty"]),
    ({"scenarios": {"g_damping.ratio=0.1": {}}, "scenario_grids": {"g": {"damping.ratio": [0.1, 0.2]}}},
     ["two scenarios of one name", "g_damping.ratio=0.1"]),
    ({"scenario_grids": {"a": {"damping.ratio": [0.1]}, "b": {}}}, ["scenario_grids.b", "empty grid"]),
    ({"scenarios": {"paper": {}}}, ["paper", "two scenarios of one name"]),
    ({"scenarios": {"a b": {}}}, ["a b"]),
    ({"scenarios": {"s1": {"scenario_defaults": {"control": {"n_values": [2.0]}}}}},
     ["scenario 's1'", "scenario_defaults cannot be set inside"]),
    ({"scenarios": {"s1": {"control": {"n_values": [7.0]}}}}, ["scenario 's1'", "control.n_reference"]),
    ({"scenarios": {"s1": {"loads": {"impulse_match": {"peak_voltage": 344.0}}}}},
     ["scenario 's1'", "loads.impulse_match"]),
    ({"scenarios": {"s1": {"lqr": {"selection": "given"},
                           "loads": {"impulse_match": {"peak_voltage": 344.0, "controller": "R_voltage"}}}}},
     ["scenario 's1'", "loads.impulse_match.controller"]),
])
def test_bad_scenarios_are_refused_naming_the_scenario_and_the_key(sections, words):
    with pytest.raises(ConfigError) as err:
        check_pipeline_config(_config(**sections))
    for word in words:
        assert word in str(err.value), (word, str(err.value))


def test_two_grids_giving_one_name_are_refused():
    cfg = _config(scenario_grids={"g": {"damping.ratio": [0.1]}})
    cfg["scenarios"] = {"g": {}}
    with pytest.raises(ConfigError, match="two scenarios of one name"):
        expand_scenarios(cfg)


def test_a_scenario_need_not_satisfy_the_figure_rules():
    # figures.fig8_n lists n the scenario has no controller for: scenarios draw no figures
    cfg = _config(scenarios={"cheap": {"control": {"n_values": [2.0]}}})
    assert scenario_configs(cfg)["cheap"]["control"]["n_values"] == [2.0]


def test_the_slurm_profile_groups_no_rule_of_a_scope():
    prof = yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())
    scoped = set()
    for f in (ROOT / "workflow" / "rules").glob("*.smk"):
        # one block per rule (or checkpoint): its header line up to the next top-level line
        for name, body in re.findall(r"^(?:rule|checkpoint) (\w+):\n((?:[ \t]+.*\n|\n)*)", f.read_text(), re.M):
            output = re.search(r"^[ \t]+output:\n((?:[ \t]{8,}.*\n)+)", body, re.M)
            if output and "{scope}" in output[1]:
                scoped.add(name)
    assert {"modal", "reduction", "synthesis", "montecarlo"} <= scoped
    assert not scoped & set(prof.get("groups", {})), "a group would merge the jobs of several scenarios"


# -- the matched impulse ---------------------------------------------------------------


def _full_loop_lqr(modal, K, modes):
    """The full-order modal model with V = -K x_r, built here with python-control
    (x = [eta_1, eta_1_dot, eta_2, ...]; outputs y, V)."""
    d = modal.data()
    m = len(d.omega)
    A = np.zeros((2 * m, 2 * m))
    B = np.zeros((2 * m, 2))  # inputs: tip force, voltage
    C = np.zeros((1, 2 * m))
    for i in range(m):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -d.omega[i] ** 2
        A[2 * i + 1, 2 * i + 1] = -2 * d.zeta[i] * d.omega[i]
        B[2 * i + 1] = [d.b_force[i], d.b_actuator[i]]
        C[0, 2 * i] = d.c_output[i]
    Kfull = np.zeros((1, 2 * m))
    Kfull[0, : 2 * modes] = K
    Acl = A - B[:, [1]] @ Kfull
    return control.ss(Acl, B[:, [0]], np.vstack([C, -Kfull]), np.zeros((2, 1)))


def test_matched_impulse_scales_the_unit_response_to_the_target_peak_voltage():
    import piezofgm
    from piezofgm.studies.lqr import matched_impulse
    from piezofgm.synthesis.lqr import modal_lqr

    modal = piezofgm.modal_analysis({"beam": {"elements": 8}}, 2.0)
    red = modal.truncate(2).data()
    K, _ = modal_lqr(red.omega, red.zeta, red.b_actuator, 1e-4)
    t = np.arange(0.0, 20.0, 0.005)
    x = matched_impulse(modal, K, 344.0, t=t)
    # independent: python-control's impulse response of the loop assembled above (unit impulse),
    # scaled by x (linearity), peaks at 344 V
    unit = control.impulse_response(_full_loop_lqr(modal, K, 2), T=t)
    V_unit = np.asarray(unit.outputs)[1]
    assert x * np.abs(V_unit).max() == pytest.approx(344.0, rel=2e-3)
    # and the response at impulse x is x times the unit response (forced_response of an impulse-sized
    # initial velocity is the same thing: the loop is linear)
    sys_x = _full_loop_lqr(modal, K, 2) * x
    V_x = np.asarray(control.impulse_response(sys_x, T=t).outputs)[1]
    np.testing.assert_allclose(V_x, x * V_unit, rtol=1e-9, atol=1e-9 * np.abs(V_x).max())


def test_compare_lqr_records_the_matched_impulse_of_the_smaller_weight():
    import piezofgm
    from piezofgm.studies.lqr import compare_lqr
    from piezofgm.synthesis.lqr import modal_lqr

    modal = piezofgm.modal_analysis({"beam": {"elements": 8}}, 2.0)
    K0 = control.ss([[-1.0]], [[1.0]], [[0.0]], [[0.0]])  # V = 0 as the "robust" controller
    params = {"lqr": {"selection": "given", "R": [1e-3, 1e-5], "Q": "modal_energy", "q_scale": 1.0,
                      "observer": {"process_noise": 1.0, "sensor_noise": 1e-6}},
              "simulation": {"t_end": 20.0, "dt": 0.005, "settling_band": 0.02}, "modes": 2, "impulse": 1.0,
              "impulse_match": {"peak_voltage": 344.0, "controller": "smaller_R"}}
    ds = compare_lqr(modal, K0, params)
    assert str(ds["impulse_matched_to"].values) == "lqr_R2"  # R2 = 1e-5 is the smaller weight
    x = float(ds["impulse"])
    red = modal.truncate(2).data()
    K, _ = modal_lqr(red.omega, red.zeta, red.b_actuator, 1e-5)
    t = np.arange(0.0, 20.0 + 1e-9, 0.005)
    V_unit = np.asarray(control.impulse_response(_full_loop_lqr(modal, K, 2), T=t).outputs)[1]
    assert x == pytest.approx(344.0 / np.abs(V_unit).max(), rel=2e-3)
    assert float(ds["peak_V"].sel(controller_all="lqr_R2")) == pytest.approx(344.0, rel=1e-6)
    # without impulse_match the responses are at loads.impulse, recorded as such
    plain = compare_lqr(modal, K0, {**params, "impulse_match": None, "impulse": 2.0})
    assert float(plain["impulse"]) == 2.0 and str(plain["impulse_matched_to"].values) == ""
    assert float(ds["peak_V"].sel(controller_all="lqr_R1")) == pytest.approx(
        float(plain["peak_V"].sel(controller_all="lqr_R1")) * x / 2.0, rel=1e-6)


# -- study.scenarios: a small run from an overlay ---------------------------------


def _overlay(*texts: str) -> dict:
    """config/config.yaml with overlays merged on it, as Snakemake merges --configfile files."""
    from piezofgm.config import merge_config

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for text in texts:
        cfg = merge_config(cfg, yaml.safe_load(text))
    return check_pipeline_config(cfg)


def test_an_overlay_turns_the_study_off():
    cfg = _overlay("study: {scenarios: none}\n")
    assert list(expand_scenarios(cfg)) == ["paper"]
    assert scenario_configs(cfg) == {}
    # the default is every scenario: 12 + 2 + 2 + 2 grid points and impulse_344V
    assert len(scenario_configs(_overlay("study: {scenarios: all}\n"))) == 19


def test_an_overlay_selects_scenarios_and_whole_grids_in_the_study_order():
    cfg = _overlay("study:\n  scenarios: [impulse_344V, error_bound]\n")
    assert list(scenario_configs(cfg)) == ["impulse_344V", "error_bound_reduction.error_bound.kind=paper",
                                           "error_bound_reduction.error_bound.kind=static_corrected"]
    cfg = _overlay("study:\n  scenarios: [rayleigh_control.effort_weight=3e-08]\n")
    assert list(scenario_configs(cfg)) == ["rayleigh_control.effort_weight=3e-08"]


@pytest.mark.parametrize("text, path, words", [
    ("study: {scenarios: [impulse_344V, unifrom]}\n", "study.scenarios[1]",
     r"names no scenario or grid: 'unifrom'; scenarios: impulse_344V, uniform_damping.*grids: error_bound, "
     r"paper_method, rayleigh, uniform$"),
    ("study: {scenarios: some}\n", "study.scenarios", r"must be all, none or a list of scenario or grid names"),
    ("study: {scenarios: []}\n", "study.scenarios", r"must have at least 1 item"),
    ("study: {scenarios: [1]}\n", "study.scenarios[0]", r"must be a string"),
    ("study: {scenario: none}\n", "study.scenario", r"is not a known key \(did you mean 'scenarios'\?\)"),
])
def test_a_bad_selection_is_refused_naming_the_key(text, path, words):
    with pytest.raises(ConfigError) as err:
        _overlay(text)
    assert err.value.problems[0].startswith(path + " "), err.value.problems[0]
    assert re.search(words, err.value.problems[0]), err.value.problems[0]


def test_a_scenario_cannot_set_the_selection():
    cfg = _config(scenarios={"x": {"study": {"scenarios": "none"}}})
    with pytest.raises(ConfigError, match=r"^scenario 'x': study cannot be set inside a scenario"):
        scenario_configs(cfg)


def test_the_tiny_configuration_works_as_an_overlay():
    # As a --configfile overlay: the paper case's sizes of the file, and its two scenarios
    # alone; their Monte Carlo sizes are config.yaml's scenario_defaults (200, 40), which an
    # overlay merges into rather than replaces.
    cfg = _overlay((ROOT / "tests" / "pipeline" / "tiny_config.yaml").read_text())
    assert cfg["modal"]["n_values"] == [0.0, 2.0] and cfg["montecarlo"]["samples"] == 20
    configs = scenario_configs(cfg)
    assert list(configs) == ["uniform_low", "same"]
    for c in configs.values():
        assert c["control"]["n_values"] == [2.0]
        assert (c["montecarlo"]["samples"], c["montecarlo"]["material_samples"]) == (200, 40)
        assert c["simulation"]["t_end"] == 20.0
    assert configs["uniform_low"]["damping"] == {**cfg["damping"], "method": "uniform", "ratio": 0.01}
