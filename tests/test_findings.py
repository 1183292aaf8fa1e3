"""tables/findings.md (piezofgm.studies.findings) from a hand-made assumption map, claims table, Table 1 and
controller comparison: every expected line below is written from the rows built here, not from the code."""

import json

import pytest

from piezofgm.io.artifacts import write_markdown

from piezofgm.studies.findings import findings_markdown, not_evaluated_reason

STAB = "robust controller stabilises the full model"
MODE2 = "robust controller suppresses mode 2 on the full model"
SETTLE = "settling time of the robust controller (n = 2)"
LQR_LARGE = "settling time of LQR with the larger R (n = 2)"
REACH = "the paper's 65 s LQR settling time is within reach of LQR as R grows (n = 2)"
REPORTED = "peak actuator voltage, robust controller on the full model (n = 2)"
CERT = "robust controller certified (LMI search), n = 2"

ABSENT = "not evaluated: this scenario's claims table has no such claim"
NO_CASE = "not evaluated: this scenario has no case n = 5"
STUCK = ("not evaluated: robust synthesis without a controller: solver failure (no proof either way): stage "
         "synthesis, kind robust, n = 2: robust_hinfsyn_lmi: no certified controller")
PROOF = "not evaluated: robust synthesis infeasible: no controller exists (proof): Parrott's bound 1.38 at 39.3 rad/s"

OVERRIDES = {"paper": {}, "low": {"control.n_values": [2.0], "damping.ratio": 0.005},
             "stuck": {"control.n_values": [2.0], "damping.ratio": 0.001},
             "proof": {"control.n_values": [2.0], "damping.ratio": 0.002}}
SECTION = {STAB: "6.3, Figs. 8-9", MODE2: "6.3, Fig. 9", SETTLE: "6.4 (Fig. 11)", LQR_LARGE: "6.4 (Fig. 11)",
           REACH: "6.4 (Fig. 11)", REPORTED: "6.3, Fig. 10", CERT: "5, 6"}
METRIC = {SETTLE: "settling time (s)", LQR_LARGE: "settling time (s)",
          REACH: "open-loop settling time of the full model (s)", MODE2: "band-peak change at mode 2 (dB)"}
THRESHOLD = {SETTLE: "within 25% of the paper", LQR_LARGE: "within 25% of the paper", REACH: ">= 65 s",
             REPORTED: "(reported)"}


def _cell(scenario, claim, holds, value="", metric=None):
    base = claim.split(" (n = ")[0] if claim.startswith((STAB, MODE2)) else claim
    return {"scenario": scenario, "overrides": json.dumps(OVERRIDES.get(scenario, {}), sort_keys=True),
            "claim": claim, "paper_section": SECTION[base], "metric": metric or METRIC.get(base, "m"),
            "value": value, "threshold": THRESHOLD.get(base, "< 0"), "holds": holds}


def _undecided(scenario, why):
    claims = [f"{STAB} (n = 2)", f"{STAB} (n = 5)", f"{MODE2} (n = 2)", SETTLE, LQR_LARGE, REACH, REPORTED]
    return [_cell(scenario, c, "", metric=why) for c in claims]


MAP = [
    _cell("paper", f"{STAB} (n = 2)", "True", "-0.1"),
    _cell("paper", f"{STAB} (n = 5)", "False", "0.2"),
    _cell("paper", f"{MODE2} (n = 2)", "False", "-0.78"),
    _cell("paper", SETTLE, "True", "12.5"),
    _cell("paper", LQR_LARGE, "False", "26.75", metric="settling time (s) [in this scenario: ours: lqr_R_voltage]"),
    _cell("paper", REACH, "False", "61.81"),
    _cell("paper", REPORTED, "", "796.8"),
    _cell("paper", CERT, "", metric=ABSENT),
    _cell("low", f"{STAB} (n = 2)", "True", "-0.2"),
    _cell("low", f"{STAB} (n = 5)", "", metric=NO_CASE),
    _cell("low", f"{MODE2} (n = 2)", "True", "-4.1"),
    _cell("low", SETTLE, "True", "10.9"),
    _cell("low", LQR_LARGE, "False", "19.63"),
    _cell("low", REACH, "True", "121.81"),
    _cell("low", REPORTED, "", "700"),
    _cell("low", CERT, "", metric=ABSENT),
    *_undecided("stuck", STUCK),
    _cell("stuck", CERT, "", metric="not evaluated: this scenario's claims table gives no verdict; "
                                    "not evaluated: solver failure (no proof either way): the solver failed"),
    *_undecided("proof", PROOF),
    _cell("proof", CERT, "False", metric="no controller exists (proof): Parrott's bound 1.38 at 39.3 rad/s"),
]
CLAIMS = [  # the paper case's claims.csv: the paper's numbers, and the LQR comparison
    {"claim": SETTLE, "metric": "settling time (s)", "value": "12.5", "paper_value": "10", "holds": "True"},
    {"claim": "settling time of LQR with the larger R (n = 2); ours: lqr_R_voltage (R = 1.35e-09)",
     "metric": "settling time (s)", "value": "26.75", "paper_value": "65", "holds": "False"},
    {"claim": REACH, "metric": "open-loop settling time", "value": "61.81", "paper_value": "65", "holds": "False"},
    {"claim": "same performance with less voltage than LQR (reduced modal state) at equal settling time (n = 2)",
     "metric": "peak |V| robust / lqr_R_settling (R = 2.4e-10)", "value": "0.30214", "paper_value": "",
     "holds": "True"},
]
TABLE1 = [
    {"n": "0", "mode": "1", "piezo": "False", "deviation_pct": "0.0028", "flag": ""},
    {"n": "50", "mode": "1", "piezo": "True", "deviation_pct": "-0.1918", "flag": ""},
    {"n": "0", "mode": "2", "piezo": "False", "deviation_pct": "-1.4138", "flag": "paper inconsistent: f2/f1"},
]
COMPARISON = [
    {"n": "2", "controller": "nominal", "stable_full": "0", "settling_time_s": "99", "peak_V_V": "5000"},
    {"n": "2", "controller": "robust", "stable_full": "1", "settling_time_s": "12.86", "peak_V_V": "796.8",
     "guaranteed_margin": "55.55", "mc_modal_stable": "1", "mc_material_stable": "1"},
    {"n": "5", "controller": "robust", "stable_full": "1", "settling_time_s": "11.14", "peak_V_V": "616.6",
     "guaranteed_margin": "83.56", "mc_modal_stable": "1", "mc_material_stable": "0.95"},
]


@pytest.fixture(scope="module")
def lines():
    return findings_markdown(MAP, CLAIMS, TABLE1, COMPARISON).splitlines()


def _block(lines, heading):
    start = lines.index(heading)
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("#")), len(lines))
    return lines[start + 1:end]


def test_the_best_reading_and_the_paper_case_rank(lines):
    # scored: the paper findings with a verdict in paper and low (stuck and proof have no controller):
    # stabilises (n = 2), mode 2, the robust settling time, the LQR's with the larger R; low holds 3, paper 2
    best = _block(lines, "## The best reading")
    assert best[1].startswith("`low`: 3 of 4 scored paper findings hold (overrides `{\"control.n_values\"")
    assert best[3].startswith("Criterion: most of the 4 paper findings with a verdict in every scenario")
    # ranks: low, paper, then the two without a controller (0 each, 2 overrides each): proof before stuck
    assert "The paper case: 2 of 4 (rank 2 of 4)." in best


def test_readings_by_verdict_with_the_reasons_kept_apart(lines):
    block = _block(lines, "### robust controller stabilises the full model (Sec. 6.3, Figs. 8-9)")
    assert block[1:6] == [
        "- holds: `paper` (n = 2), `low` (n = 2)",
        "- does not hold: `paper` (n = 5)",
        # neither low nor the readings without a controller compute n = 5: left out of that case
        "- not evaluated, no controller, proven infeasible (robust synthesis infeasible: no controller exists "
        "(proof)): `proof` (n = 2)",
        "- not evaluated, no controller, undecided (robust synthesis without a controller: solver failure (no "
        "proof either way)): `stuck` (n = 2)",
        "- scored in the ranking: at n = 2",
    ]
    settle = _block(lines, "### settling time of LQR with the larger R (Sec. 6.4 (Fig. 11))")
    assert "- does not hold: `paper` (n = 2), `low` (n = 2)" in settle and "- the paper's number: 65" in settle
    # reported values and our own checks (not findings of the paper) get no block
    assert not [x for x in lines if x.startswith(("### peak actuator voltage", "### the paper's 65 s"))]


def test_paper_numbers_no_reading_reproduces_with_the_computed_reason(lines):
    block = _block(lines, "## Paper numbers no reading reproduces")
    assert block[1:3] == [
        "- **settling time of LQR with the larger R (n = 2)** (Sec. 6.4 (Fig. 11)): paper 65; ours: `paper` 26.75, "
        "`low` 19.63 (settling time (s); threshold within 25% of the paper).",
        "  - the paper's 65 s LQR settling time is within reach of LQR as R grows (n = 2) (open-loop settling time "
        "of the full model (s); threshold >= 65 s): holds in `low` (121.81); does not hold in `paper` (61.81).",
    ]
    assert not [x for x in block if x.startswith("- **settling time of the robust")]   # 10 s: held in paper, low


def test_what_the_paper_case_shows(lines):
    block = _block(lines, "## What the paper case shows")
    assert "- Table 1: worst deviation 0.1918 % (n = 50, mode 1, with piezo layers) outside the cells flagged as " \
           "inconsistent in the paper (1 of 3 cells; `table1.md` gives each reason)." in block
    assert "- Robust controller (`control_comparison.csv`, n = 2, 5): stable on the full model at 2 of 2 n; " \
           "settling time 11.14 to 12.86 s; peak voltage 616.6 to 796.8 V; guaranteed stability margin 55.55 to " \
           "83.56 x the designed box; Monte Carlo stable fraction over the modal box 1; under the material scatter " \
           "0.95 to 1." in block
    assert "- same performance with less voltage than LQR (reduced modal state) at equal settling time (n = 2): " \
           "peak |V| robust / lqr_R_settling (R = 2.4e-10) = 0.3021 (holds)." in block
    assert "No reading changes `control.robust.multiplier` from the paper case's `per_block`." in lines


def test_the_paper_method_against_the_dk_search():
    over = {"paper": {}, "eq46": {"reduction.error_bound.kind": "paper"},
            "scalar_fitted": {"control.robust.multiplier": "scalar"},
            "scalar_eq46": {"control.robust.multiplier": "scalar", "reduction.error_bound.kind": "paper"}}
    cells = {"paper": ("True", "False"), "scalar_fitted": ("True", "True"), "eq46": ("True", "True"),
             "scalar_eq46": ("", "")}
    rows = []
    for s, (stab, mode2) in cells.items():
        why = PROOF if s == "scalar_eq46" else "m"
        rows += [{"scenario": s, "overrides": json.dumps(over[s]), "claim": claim, "paper_section": "6.3",
                  "metric": why, "value": "", "threshold": "< 0", "holds": h}
                 for claim, h in ((f"{STAB} (n = 2)", stab), (f"{MODE2} (n = 2)", mode2))]
    rows.append({"scenario": "scalar_eq46", "overrides": json.dumps(over["scalar_eq46"]), "claim": CERT,
                 "paper_section": "5, 6", "metric": "no controller exists (proof): Parrott", "value": "0",
                 "threshold": "1", "holds": "False"})
    lines = findings_markdown(rows, [], [], [], multiplier="per_block", error_bound="fitted").splitlines()
    block = _block(lines, "## The paper's method against the D-K search")
    dk, paper = "the D-K search (one multiplier per block)", "the paper's method (one scalar multiplier)"
    infeasible = "not evaluated, no controller, proven infeasible (robust synthesis infeasible: no controller " \
                 "exists (proof))"
    assert block[1:] == [
        f"- truncation bound `fitted`: `paper` ({dk}) against `scalar_fitted` ({paper}): 1 of 2 findings have the "
        "same verdict; they differ in:",
        f"  - {MODE2} (n = 2): does not hold with {dk}; holds with {paper}",
        f"- truncation bound `paper`: `eq46` ({dk}) against `scalar_eq46` ({paper}): 0 of 2 findings have the same "
        "verdict; they differ in:",
        f"  - {STAB} (n = 2): holds with {dk}; {infeasible} with {paper}",
        f"  - {MODE2} (n = 2): holds with {dk}; {infeasible} with {paper}",
    ]
    # each finding's own block says which search makes it hold, pair by pair
    stab = _block(lines, f"### {STAB} (Sec. 6.3)")
    assert [x for x in stab if x.startswith("- the multiplier search")] == [
        f"- the multiplier search (bound `paper`, n = 2): holds with {dk} only (`eq46`: holds; `scalar_eq46`: "
        f"{infeasible})",
    ]   # under the fitted bound both hold: no line
    mode2 = _block(lines, f"### {MODE2} (Sec. 6.3)")
    assert [x for x in mode2 if x.startswith("- the multiplier search")] == [
        f"- the multiplier search (bound `fitted`, n = 2): holds with {paper} only (`paper`: does not hold; "
        "`scalar_fitted`: holds)",
        f"- the multiplier search (bound `paper`, n = 2): holds with {dk} only (`eq46`: holds; `scalar_eq46`: "
        f"{infeasible})",
    ]


def test_reasons_of_cells_without_a_verdict():
    assert not_evaluated_reason(NO_CASE) == "this scenario has no case n = 5"
    assert not_evaluated_reason("not evaluated: robust synthesis without a controller: no controller passed the "
                                "verification (no proof either way): stage ...") == (
        "no controller, undecided (robust synthesis without a controller: no controller passed the verification "
        "(no proof either way))")


def test_an_empty_map_is_refused():
    with pytest.raises(ValueError, match="no reading"):
        findings_markdown([], [], [], [])


def test_the_markdown_file_names_its_provenance_and_has_a_sidecar(tmp_path):
    path = tmp_path / "findings.md"
    params = {"multiplier": "scalar", "config_paths": {"multiplier": "control.robust.multiplier"}}
    write_markdown("# Findings of this run\n", path, config=params, title="Findings of this run", source="findings")
    side = json.loads((tmp_path / "findings.md.provenance.json").read_text())
    # the archive's record: the key the param comes from, in the shape of the configuration
    assert json.loads(side["config_used"]) == {"control": {"robust": {"multiplier": "scalar"}}}
    first, blank, heading = path.read_text().splitlines()
    assert first.startswith("<!-- Findings of this run; source: findings; config digest ")
    assert side["config_digest"] in first and blank == "" and heading == "# Findings of this run"
