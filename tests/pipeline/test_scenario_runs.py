"""Scenarios in the workflow: the same rules under results/scenarios/<name>/, exact reruns per scenario,
bad scenarios refused before any job, and a scenario equal to the paper case giving its artifacts.

The tiny configuration (tiny_config.yaml) has two scenarios: ``uniform_low``
(uniform modal damping, its own e(s) grid) and ``same`` (overrides that equal
the paper case's values).
"""

from __future__ import annotations

import csv

import pytest
import xarray as xr
from conftest import (
    copy_run,
    edit_config,
    make_workflow,
    planned_job_list,
    read_config,
    run_snakemake,
    tree_state,
    write_config,
)

pytestmark = pytest.mark.pipeline

LOW = "results/scenarios/uniform_low"
SAME = "results/scenarios/same"
# The rules of the assumption map that read every scenario (workflow/rules/assumptions.smk, findings.smk):
# an edit of one scenario reruns them too, and nothing else outside that scenario.
MAP_RULES = {"assumptions", "stability_boundary", "figure_fig05_best", "figure_fig06_best",
             "figure_fig09_best", "findings"}

# What a scenario's jobs read (the stages of the rerun table of docs/reruns.md, per scope):
# a damping edit changes the modal database and everything after it;
_FROM_MODAL = {"modal", "reduction", "synthesis", "closedloop", "lqr", "montecarlo", "margins",
               "margins_check", "control_claims", "scenario_tables", "stability"}
# an effort-weight edit changes the H-infinity designs and what reads them (not modal, not reduction).
_FROM_SYNTHESIS = _FROM_MODAL - {"modal", "reduction"}


@pytest.mark.parametrize("edit, expected", [
    (lambda s: s["damping"].__setitem__("ratio", 0.003), _FROM_MODAL),
    (lambda s: s["control"].__setitem__("effort_weight", 3.0e-8), _FROM_SYNTHESIS),
])
def test_editing_one_scenario_reruns_its_affected_jobs_and_the_map_only(tiny_run, rules_of_tiny_run, tmp_path,
                                                                       edit, expected):
    expected = expected & rules_of_tiny_run  # stability: the map's per-scope stage, if present
    wd = copy_run(tiny_run, tmp_path / "wf")
    edit_config(wd, lambda c: edit(c["scenarios"]["uniform_low"]))
    jobs = planned_job_list(wd)
    scoped = {j["rule"] for j in jobs if j["wildcards"].get("scope") == LOW}
    assert scoped == expected, f"missing {sorted(expected - scoped)}, unexpected {sorted(scoped - expected)}"
    others = [j for j in jobs if j["wildcards"].get("scope") != LOW]
    assert {j["rule"] for j in others} <= MAP_RULES, others


def test_the_target_paper_plans_the_paper_case_alone(tmp_path):
    wd = make_workflow(tmp_path / "wf")
    everything = planned_job_list(wd)
    paper = planned_job_list(wd, "paper")
    in_scenario = [j for j in everything if j["wildcards"].get("scope", "").startswith("results/scenarios/")]
    assert {j["wildcards"]["scope"] for j in in_scenario} == {LOW, SAME}    # the default target builds them
    assert not [j for j in paper if "scenarios" in j["wildcards"].get("scope", "")]
    assert not {j["rule"] for j in paper} & (MAP_RULES | {"scenario_tables", "stability"})
    assert {"table1", "tables", "figure_fig01", "figure_fig12", "paper"} <= {j["rule"] for j in paper}


def test_an_unchanged_scenario_section_rewritten_plans_nothing(tiny_run, tmp_path):
    wd = copy_run(tiny_run, tmp_path / "wf")
    cfg = read_config(wd)
    # the same overrides, their keys in another order (the order of the scenarios is the map's row order)
    cfg["scenarios"] = {name: {k: over[k] for k in reversed(list(over))} for name, over in cfg["scenarios"].items()}
    write_config(wd, cfg)
    assert planned_job_list(wd) == []


def _bad_unknown_key(c):
    c["scenarios"]["uniform_low"]["damping"]["ratoi"] = 0.003


def _bad_empty_grid(c):
    c["scenario_grids"] = {"sweep_w": {}}


def _bad_collision(c):
    c["scenario_grids"] = {"same": {"control.effort_weight": [1.0e-7]}}  # a point named "same"


@pytest.mark.parametrize("edit, words", [
    (_bad_unknown_key, ["scenario 'uniform_low'", "damping.ratoi"]),
    (_bad_empty_grid, ["scenario_grids.sweep_w", "empty grid"]),
    (_bad_collision, ["'same'", "two scenarios of one name"]),
])
def test_a_bad_scenario_is_refused_before_any_job(tiny_run, tmp_path, edit, words):
    wd = copy_run(tiny_run, tmp_path / "wf")
    before = tree_state(wd / "results")
    edit_config(wd, edit)
    for args in (["-n"], ["--cores", "1"]):
        proc = run_snakemake(wd, *args, check=False)
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0, out
        assert "Invalid configuration" in out, out
        for word in words:
            assert word in out, (word, out)
    assert tree_state(wd / "results") == before, "a refused configuration changed results/"


def test_a_duplicate_scenario_name_in_the_file_is_refused(tiny_run, tmp_path):
    wd = copy_run(tiny_run, tmp_path / "wf")
    before = tree_state(wd / "results")
    path = wd / "config" / "config.yaml"
    text = path.read_text()
    assert "\nscenarios:\n" in text
    path.write_text(text.replace("\nscenarios:\n", "\nscenarios:\n  same:\n    control: {effort_weight: 3.0e-8}\n", 1))
    proc = run_snakemake(wd, "-n", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "same" in out and "duplicate" in out.lower(), out
    assert tree_state(wd / "results") == before


def _csv_rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_a_scenario_equal_to_the_defaults_gives_the_paper_case_artifacts(tiny_run):
    # tiny_config.yaml's "same" overrides keys with the paper case's own values
    cfg = read_config(tiny_run)
    over = cfg["scenarios"]["same"]
    assert over and all(cfg[sec][k] == v for sec, keys in over.items() for k, v in keys.items())
    ours = sorted(p.relative_to(tiny_run / SAME) for p in (tiny_run / SAME).rglob("*.nc"))
    stages = {p.parts[0] for p in ours}
    assert {"modal", "reduction", "synthesis", "closedloop", "lqr", "montecarlo", "margins"} <= stages
    for rel in ours:
        a = xr.load_dataset(tiny_run / SAME / rel)
        b = xr.load_dataset(tiny_run / "results" / rel)
        assert a.equals(b), f"{rel}: the scenario's data differ from the paper case's"
    for rel in ("tables/claims.csv", "tables/control_comparison.csv", "claims/control_claims.csv"):
        assert _csv_rows(tiny_run / SAME / rel) == _csv_rows(tiny_run / "results" / rel), rel


def test_a_scenario_with_other_damping_gives_other_artifacts(tiny_run):
    # the property above is not vacuous: a scenario that changes a key changes the data
    a = xr.load_dataset(tiny_run / LOW / "modal" / "modal_n2.nc")
    b = xr.load_dataset(tiny_run / "results" / "modal" / "modal_n2.nc")
    assert not a.equals(b)


def _no_robust_controller(c):
    # 30 % frequency uncertainty with the paper's scalar multiplier: Parrott's bound
    # on the uncertainty channels exceeds one, so the design is proven infeasible
    same = c["scenarios"]["same"]
    same.setdefault("reduction", {})["uncertainty"] = {"frequency": 0.3}
    same.setdefault("control", {})["robust"] = {"multiplier": "scalar"}


def test_an_edit_that_leaves_a_design_without_controller_takes_effect_in_one_run(tiny_run, tmp_path):
    # The tables and the stability boundary depend on the synthesis artifacts, so that
    # Snakemake plans them again when the synthesis checkpoint rewrites one: one run
    # after the edit gives the tables of a scope without controllers, and one run after
    # the edit is undone gives those of the controllers again.
    wd = copy_run(tiny_run, tmp_path / "wf")
    old = edit_config(wd, _no_robust_controller)
    run_snakemake(wd, "--cores", "2")
    record = xr.load_dataset(wd / SAME / "synthesis" / "robust_n2.nc")
    assert int(record["feasible"]) == 0 and record.attrs["outcome"] == "infeasible", record.attrs
    claims = {r["claim"]: r for r in _csv_rows(wd / SAME / "tables" / "claims.csv")}
    cert = claims["robust controller certified (LMI search), n = 2"]
    assert cert["holds"] == "False" and cert["metric"].startswith("no controller exists (proof)"), cert
    rows = [r for r in _csv_rows(wd / "results" / "tables" / "assumptions.csv") if r["scenario"] == "same"]
    stab = [r for r in rows if r["claim"].startswith("robust controller stabilises the full model")]
    assert stab and all(r["holds"] == "" and "robust synthesis infeasible" in r["metric"] for r in stab), stab
    # The nominal design keeps its controller (the edit reaches only the robust design): its closed loop is
    # built without the robust one, and its claims (Figs. 5-6) are those of the unedited run, in the
    # scenario's claims table and in the map.
    loop = xr.load_dataset(wd / SAME / "closedloop" / "closedloop_n2.nc")
    assert loop["designed"].sel(controller=["nominal", "robust"]).values.tolist() == [1, 0]
    unedited = {r["claim"]: r for r in _csv_rows(tiny_run / SAME / "tables" / "claims.csv")}
    nominal = [c for c in claims if c.startswith("nominal controller") and "certified" not in c]
    assert {"nominal controller destabilises the full model (n = 2)",
            "nominal controller excites higher modes of the full model (spillover) (n = 2)"} <= set(nominal)
    assert all(claims[c] == unedited[c] and claims[c]["holds"] in ("True", "False") for c in nominal), nominal
    unedited_map = {r["claim"]: r for r in _csv_rows(tiny_run / "results" / "tables" / "assumptions.csv")
                    if r["scenario"] == "same"}
    assert all({**r, "overrides": ""} == {**unedited_map[r["claim"]], "overrides": ""}
               for r in rows if r["claim"] in nominal), nominal
    assert planned_job_list(wd) == []
    write_config(wd, old)
    run_snakemake(wd, "--cores", "2")
    assert _csv_rows(wd / SAME / "tables" / "claims.csv") == _csv_rows(tiny_run / SAME / "tables" / "claims.csv")
    assert _csv_rows(wd / "results" / "tables" / "assumptions.csv") == _csv_rows(
        tiny_run / "results" / "tables" / "assumptions.csv")
