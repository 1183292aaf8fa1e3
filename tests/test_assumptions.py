"""The assumption map and the best scenario (piezofgm.studies.assumptions), on hand-made claims tables."""

import json

import pytest

from piezofgm.studies.assumptions import (ASSUMPTIONS_COLUMNS, assumption_map, assumptions, best_scenario,
                                          claim_key, is_paper_finding)
from piezofgm.studies.tables import Table


def _row(claim, holds, value=1.0, threshold="< 1", metric="m", section="6.3"):
    return {"claim": claim, "paper_section": section, "metric": metric, "value": value, "threshold": threshold,
            "holds": holds}


STAB = "robust controller stabilises the full model"
SPILL = "nominal controller excites higher modes of the full model (spillover)"
FIELD = "every design keeps the actuator field within piezo.max_field"
TREND = "smaller n needs a larger initial control voltage (robust controller, per design)"

PAPER = [
    _row(f"{STAB} (n = 2)", "True"),
    _row(f"{SPILL} (n = 2)", "False"),
    _row(f"{STAB} (n = 5)", "True"),
    _row(TREND, "True", threshold="strictly decreasing in n"),
    _row(f"{FIELD} (n = 2)", "True"),
    _row("e(s) of the uncertain model (fitted) bounds the truncation error V -> y at every frequency (n = 2)",
         "True"),
    _row("settling time of LQR with the smaller R (n = 2); ours: lqr_R_settling (R = 1e-10)", "True"),
    _row("peak actuator voltage, robust controller on the full model (n = 2)", "", threshold="(reported)"),
]
# one n only; another truncation bound, another LQR weight, a design over the field limit
SCEN = [
    _row(f"{STAB} (n = 2)", "True"),
    _row(f"{SPILL} (n = 2)", "True"),
    _row(TREND, "", metric="peak |V| for n = 2", threshold="strictly decreasing in n"),
    _row(f"{FIELD} (n = 2); exceeded by lqr_R_settling", "False"),
    _row("e(s) of the uncertain model (static_corrected) bounds the truncation error V -> y at every frequency "
         "(n = 2)", "False"),
    _row("settling time of LQR with the smaller R (n = 2); ours: lqr_R_settling (R = 3e-11)", "True"),
    _row("peak actuator voltage, robust controller on the full model (n = 2)", "", threshold="(reported)"),
]
OVERRIDES = {"paper": {}, "uniform_0.001": {"damping.method": "uniform", "damping.ratio": 0.001,
                                            "control.n_values": [2.0]}}


def _by(table, scenario, claim):
    (row,) = [r for r in table.rows if r["scenario"] == scenario and r["claim"] == claim]
    return row


def test_every_claim_in_every_scenario_aligned_by_name():
    t = assumption_map({"uniform_0.001": SCEN, "paper": PAPER}, OVERRIDES)
    assert t.columns == ASSUMPTIONS_COLUMNS
    claims = [r["claim"] for r in t.rows if r["scenario"] == "paper"]
    assert claims == [r["claim"] for r in t.rows if r["scenario"] == "uniform_0.001"]
    assert len(claims) == len(PAPER) == len(set(claims))     # the scenario's claims all matched a paper claim
    assert [r["scenario"] for r in t.rows][:1] == ["paper"]    # the paper case first
    assert _by(t, "paper", f"{SPILL} (n = 2)")["holds"] is False
    assert _by(t, "uniform_0.001", f"{SPILL} (n = 2)")["holds"] is True
    row = _by(t, "uniform_0.001", "e(s) of the uncertain model bounds the truncation error V -> y at every "
                                  "frequency (n = 2)")
    assert row["holds"] is False and row["metric"] == "m [in this scenario: static_corrected]"
    row = _by(t, "uniform_0.001", f"{FIELD} (n = 2)")
    assert row["holds"] is False and "exceeded by lqr_R_settling" in row["metric"]
    row = _by(t, "paper", "settling time of LQR with the smaller R (n = 2)")
    assert row["metric"].endswith("[in this scenario: ours: lqr_R_settling (R = 1e-10)]")


def test_not_evaluated_claims_say_why():
    t = assumption_map({"paper": PAPER, "uniform_0.001": SCEN}, OVERRIDES)
    row = _by(t, "uniform_0.001", f"{STAB} (n = 5)")
    assert row["holds"] == "" and row["metric"] == "not evaluated: this scenario has no case n = 5"
    assert row["value"] == "" and row["paper_section"] == "6.3"
    row = _by(t, "uniform_0.001", TREND)
    assert row["holds"] == "" and row["metric"].startswith("not evaluated: a trend over n")
    assert row["metric"].endswith("peak |V| for n = 2")
    row = _by(t, "paper", "peak actuator voltage, robust controller on the full model (n = 2)")
    assert row["holds"] == "" and row["metric"] == "m"      # a reported value: no verdict anywhere, no excuse


def test_overrides_are_json_objects_of_dotted_keys():
    t = assumption_map({"paper": PAPER, "uniform_0.001": SCEN}, OVERRIDES)
    assert {r["overrides"] for r in t.rows if r["scenario"] == "paper"} == {"{}"}
    (ov,) = {r["overrides"] for r in t.rows if r["scenario"] == "uniform_0.001"}
    assert json.loads(ov) == OVERRIDES["uniform_0.001"]


def test_refused_inputs():
    with pytest.raises(ValueError, match="without overrides"):
        assumption_map({"paper": PAPER, "x": SCEN}, {"paper": {}})
    dup = [_row("settling time of LQR with the smaller R (n = 2); ours: a", "True"),
           _row("settling time of LQR with the smaller R (n = 2); ours: b", "True")]
    with pytest.raises(ValueError, match="scenario x: two claims normalise"):
        assumption_map({"x": dup}, {"x": {}})
    with pytest.raises(ValueError, match="holds must be"):
        assumption_map({"x": [_row("a", "yes")]}, {"x": {}})


def test_claim_key_and_findings():
    assert claim_key("smaller n needs a larger initial control voltage (LQR at one settling time, 12.5 s)") == (
        "smaller n needs a larger initial control voltage (LQR at one settling time)", "12.5 s")
    assert claim_key(f"{STAB} (n = 2)") == (f"{STAB} (n = 2)", "")
    assert is_paper_finding(f"{SPILL} (n = 2)") and is_paper_finding(TREND)
    assert not is_paper_finding(f"{FIELD} (n = 2)")
    assert not is_paper_finding("e(s) of the uncertain model bounds the truncation error V -> y (n = 2)")
    assert not is_paper_finding("nominal controller destabilises the full model (n = 2)")


def _map_rows(verdicts, overrides):
    """Map rows from {scenario: {claim: holds}}."""
    return Table([{"scenario": s, "overrides": json.dumps(overrides[s]), "claim": c, "holds": h}
                  for s, v in verdicts.items() for c, h in v.items()], (), "")


def test_best_scenario_counts_findings_with_a_verdict_everywhere():
    a, b, c = f"{STAB} (n = 2)", f"{SPILL} (n = 2)", f"{STAB} (n = 5)"
    verdicts = {
        "paper": {a: True, b: False, c: True, FIELD: True},
        "s1": {a: True, b: True, c: "", FIELD: False},      # c not evaluated: not scored for anyone
        "s2": {a: False, b: True, c: "", FIELD: True},      # FIELD is not a paper finding
    }
    ov = {"paper": {}, "s1": {"x": 1}, "s2": {"x": 2}}
    rank = best_scenario(_map_rows(verdicts, ov))
    assert [(r["scenario"], r["findings_holding"], r["findings_scored"]) for r in rank.rows] == [
        ("s1", 2, 2), ("paper", 1, 2), ("s2", 1, 2)]     # paper before s2: fewer overrides
    assert [r["best"] for r in rank.rows] == [True, False, False]
    assert [r["rank"] for r in rank.rows] == [1, 2, 3]
    assert "best: s1 (2 of 2)" in rank.title


def test_best_scenario_ties():
    a = f"{STAB} (n = 2)"
    ov = {"paper": {}, "zz": {"x": 1}, "aa": {"x": 1}, "bb": {"x": 1, "y": 2}}
    verdicts = {s: {a: True} for s in ov}
    rank = best_scenario(_map_rows(verdicts, ov))
    assert [r["scenario"] for r in rank.rows] == ["paper", "aa", "zz", "bb"]
    verdicts["bb"][a] = "True"       # read from a CSV
    verdicts["paper"][a] = "False"
    rank = best_scenario(_map_rows(verdicts, ov))
    assert [r["scenario"] for r in rank.rows] == ["aa", "zz", "bb", "paper"]


def test_assumptions_title_names_the_best():
    m, rank = assumptions({"paper": PAPER, "uniform_0.001": SCEN}, OVERRIDES)
    # scored: STAB (n = 2), SPILL (n = 2), the LQR settling time (TREND has no verdict in the scenario)
    assert [(r["scenario"], r["findings_holding"], r["findings_scored"]) for r in rank.rows] == [
        ("uniform_0.001", 3, 3), ("paper", 2, 3)]
    assert m.title.endswith("best scenario: uniform_0.001 (3 of 3 paper findings hold)")


CERT = "robust controller certified (LMI search) (n = 2)"
INFEASIBLE = [_row(CERT, "False", metric="robust_hinfsyn_lmi: the robust LMI is infeasible for every multiplier")]


def test_a_scenario_without_controller_is_not_evaluated_and_ranked_last():
    claims = {"paper": PAPER, "uniform_0.001": SCEN, "uniform_0.0005": INFEASIBLE}
    overrides = {**OVERRIDES, "uniform_0.0005": {"damping.method": "uniform", "damping.ratio": 0.0005}}
    m, rank = assumptions(claims, overrides)
    row = _by(m, "uniform_0.0005", f"{STAB} (n = 2)")
    assert row["holds"] == "" and row["metric"].startswith(
        "not evaluated: robust synthesis infeasible (n = 2): robust_hinfsyn_lmi: the robust LMI is infeasible")
    assert _by(m, "uniform_0.0005", CERT)["holds"] is False
    assert _by(m, "paper", CERT)["metric"] == "not evaluated: this scenario's claims table has no such claim"
    # the scored claims are those of the scenarios with controllers (as without the infeasible one)
    assert [(r["scenario"], r["certified"], r["findings_holding"], r["findings_scored"]) for r in rank.rows] == [
        ("uniform_0.001", True, 3, 3), ("paper", True, 2, 3), ("uniform_0.0005", False, 0, 3)]


def test_an_uncertified_scenario_is_never_best_even_with_fewer_overrides():
    a = f"{STAB} (n = 2)"
    ov = {"paper": {}, "s": {"x": 1}}
    verdicts = {"paper": {a: True, CERT: False}, "s": {a: False, CERT: True}}
    rank = best_scenario(_map_rows(verdicts, ov))
    assert [r["scenario"] for r in rank.rows] == ["s", "paper"]


UNDECIDED = [_row(CERT, "", metric="not evaluated: solver failure (no proof either way): Solver 'CLARABEL' failed")]


def test_an_undecided_design_names_its_reason_once():
    # the claims table of a scenario whose robust synthesis failed numerically says "not evaluated: <why>"
    # itself: the map keeps that text instead of prefixing a second "not evaluated: ..."
    claims = {"paper": PAPER, "uniform_0.0005": UNDECIDED}
    overrides = {"paper": {}, "uniform_0.0005": {"damping.method": "uniform", "damping.ratio": 0.0005}}
    m = assumption_map(claims, overrides)
    cert = _by(m, "uniform_0.0005", CERT)
    assert cert["holds"] == ""
    assert cert["metric"] == "not evaluated: solver failure (no proof either way): Solver 'CLARABEL' failed"
    stab = _by(m, "uniform_0.0005", f"{STAB} (n = 2)")
    assert stab["metric"] == ("not evaluated: robust synthesis without a controller (n = 2): "
                              "solver failure (no proof either way): Solver 'CLARABEL' failed")
