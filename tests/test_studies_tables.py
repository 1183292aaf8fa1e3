"""The table study functions, without Snakemake: control comparison, claims, control-stage claims.

The inputs are small hand-made artifacts whose verdicts follow from closed
forms (decibels of known ratios, the settling time and RMS of an exponential).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from piezofgm.studies import tables as T
from piezofgm.studies.claims import control_claims
from piezofgm.studies.tables import claims_table, control_comparison, tables

HINF = ["open_loop", "nominal", "robust"]
TAU = {"open_loop": 4.0, "nominal": 2.0, "robust": 1.0}  # decay times of the responses
T_END, DT = 30.0, 0.01


def _closedloop(n, peak_V=(1.0, 5.0, 3.0)):
    t = np.arange(int(T_END / DT) + 1) * DT
    y = np.stack([np.exp(-t / TAU[c]) for c in HINF])[None].repeat(2, 0)
    V = np.stack([0 * t, -0.5 * np.exp(-t), 0.25 * np.exp(-t)])[None].repeat(2, 0)
    return xr.Dataset({"n": n, "impulse": 2.0, "y_impulse": (("model", "controller", "time"), y),
                       "V_impulse": (("model", "controller", "time"), V),
                       "stable": (("model", "controller"), np.ones((2, 3), int)),
                       "peak_V": (("model", "controller"), np.array([peak_V, peak_V]))},
                      coords={"model": ["reduced", "full"], "controller": HINF, "time": t})


def _lqr(n=2.0, common_V=3.0, common_matched=1, open_loop_settling=61.8):
    # R_common: the same settling time (tau 1.5) for every n, peak voltage common_V
    t = np.arange(int(T_END / DT) + 1) * DT
    names = ["lqr_R_settling", "lqg_R_settling", "lqr_R_voltage", "lqg_R_voltage", "lqr_R_common", "lqg_R_common"]
    ys = [np.exp(-t), np.exp(-t / 0.5), np.exp(-t / 2.0), np.exp(-t / 3.0), np.exp(-t / 1.5), np.exp(-t / 1.5)]
    Vs = [2.0 * np.exp(-t), 0.1 * np.exp(-t), 0.25 * np.exp(-t), 0.25 * np.exp(-t), common_V * np.exp(-t),
          common_V * np.exp(-t)]
    y = np.stack([np.exp(-t)] + ys)
    V = np.stack([0.25 * np.exp(-t)] + Vs)
    return xr.Dataset({"n": n, "R": ("weight", [1e-3, 1e-1, 1e-2]), "matched": ("weight", [1, 1, common_matched]),
                       "common_settling_time": 1.5 * np.log(50), "open_loop_settling_time": open_loop_settling,
                       "response_y": (("controller_all", "time"), y),
                       "response_V": (("controller_all", "time"), V),
                       "stable_full": ("controller_all", np.ones(len(names) + 1, int))},
                      coords={"weight": ["R_settling", "R_voltage", "R_common"], "controller": names,
                              "controller_all": ["robust"] + names, "time": t})


def _montecarlo(n, in_box=(1, 1, 1, 1), material_stable=1.0):
    c = HINF + list(_lqr()["controller"].values)
    k = len(c)
    return xr.Dataset({"n": n,
                       "modal_stable_fraction": ("controller", np.ones(k)),
                       "modal_stable_ci_low": ("controller", np.full(k, 0.9)),
                       "modal_stable_ci_high": ("controller", np.ones(k)),
                       "material_stable_fraction": ("controller", np.full(k, material_stable)),
                       "material_stable_ci_low": ("controller", np.full(k, 0.8)),
                       "material_stable_ci_high": ("controller", np.ones(k)),
                       "material_in_box": ("sample_material", np.array(in_box, np.int8)),
                       "material_rel_omega": (("sample_material", "mode"), [[0.001], [-0.003], [0.002], [0.0]])},
                      coords={"controller": c})


def _margins():
    c = ["nominal", "robust"] + list(_lqr()["controller"].values)
    return xr.Dataset({"guaranteed_margin": ("controller", np.r_[np.linspace(0.5, 3.0, 6), 3.5, 4.0]),
                       "destabilizing_scale": ("controller", np.full(len(c), np.inf))}, coords={"controller": c})


@pytest.fixture
def cases():
    return {"closedloop": [_closedloop(2.0), _closedloop(5.0, peak_V=(1.0, 4.0, 2.0))],
            "montecarlo": [_montecarlo(2.0), _montecarlo(5.0, in_box=(1, 0, 0, 1), material_stable=0.75)],
            "margins": [_margins(), _margins()], "lqr": [_lqr(2.0), _lqr(5.0, common_V=2.0)]}


PIEZO = {"thickness": 0.01, "max_field": 30.0}


def test_comparison_rows_have_the_closed_form_metrics(cases):
    table = control_comparison(**cases, settling_band=0.02, **PIEZO)
    assert table.columns == T.COMPARISON_COLUMNS
    assert len(table.rows) == 2 * (3 + 6)
    rows = {(r["n"], r["controller"]): r for r in table.rows}
    for c, tau in TAU.items():
        r = rows[(2.0, c)]
        # e^(-t/tau) leaves the 2 % band at tau ln 50; its RMS over [0, T] is sqrt(tau (1 - e^(-2T/tau)) / (2T))
        assert abs(r["settling_time_s"] - tau * np.log(50)) <= DT
        assert r["rms_y_m"] == pytest.approx(np.sqrt(tau * (1 - np.exp(-2 * T_END / tau)) / (2 * T_END)), rel=1e-4)
        assert r["peak_y_m"] == 1.0
    assert np.isnan(rows[(2.0, "open_loop")]["guaranteed_margin"])  # no margin of the open loop
    assert rows[(2.0, "robust")]["guaranteed_margin"] == pytest.approx(1.0)
    assert rows[(2.0, "robust")]["mc_modal_ci"] == "[0.9000, 1.0000]"
    lqr = rows[(5.0, "lqr_R_voltage (R = 0.1)")]
    assert lqr["peak_V_V"] == 0.25 and abs(lqr["settling_time_s"] - 2 * np.log(50)) <= DT
    # the nominal controller's 0.5 V after the 2 N s impulse: 0.25 V per N s; 0.5 V / 10 mm = 5e-5 V/um,
    # so 30 V/um is reached at 2 N s x 30 / 5e-5 = 1.2e6 N s
    nom = rows[(2.0, "nominal")]
    assert nom["peak_V_per_impulse_V_per_Ns"] == pytest.approx(0.25)
    assert nom["peak_field_V_per_um"] == pytest.approx(5e-5)
    assert nom["impulse_at_max_field_Ns"] == pytest.approx(1.2e6)


def test_claims_verdicts_follow_from_the_inputs(cases):
    fragment = [{"claim": "from the control stages", "paper_section": "6.2", "metric": "m", "value": "1",
                 "threshold": "t", "holds": "True"}]
    comparison = control_comparison(**cases, settling_band=0.02, **PIEZO)
    claims = claims_table(fragment, comparison, cases["montecarlo"], n_reference=2.0, lqr=cases["lqr"],
                          max_field=30.0)
    assert claims.columns == T.CLAIMS_COLUMNS
    assert claims.rows[0]["claim"] == "from the control stages" and claims.rows[0]["holds"] == "True"
    by = {r["claim"]: r for r in claims.rows}
    # RMS ratio robust / open loop: sqrt(tau_r / tau_ol) = 0.5 (both decayed within the horizon)
    sup = by["robust controller suppresses the full-model response (n = 2)"]
    assert sup["value"] == pytest.approx(0.5, rel=1e-4)
    # peak V of the robust controller (0.25 V) for both n: not strictly decreasing
    assert by["smaller n needs a larger initial control voltage (robust controller, per design)"]["holds"] is False
    # at one settling time (R_common): 3 V at n = 2, 2 V at n = 5: the trend holds
    matched = by[f"smaller n needs a larger initial control voltage (LQR at one settling time, "
                 f"{1.5 * np.log(50):g} s)"]
    assert matched["value"] == "3; 2" and matched["holds"] is True
    # the open-loop settling time 61.8 s is the most an LQR reaches as R grows: the paper's 65 s is out of reach
    reach = by["the paper's 65 s LQR settling time is within reach of LQR as R grows (n = 2)"]
    assert reach["value"] == 61.8 and reach["holds"] is False
    assert by["every design keeps the actuator field within piezo.max_field (n = 2)"]["holds"] is True
    ts = by["settling time of the robust controller (n = 2)"]
    assert abs(ts["value"] - np.log(50)) <= DT and ts["holds"] is False  # 3.9 s vs the paper's 10 s
    # equal settling time: robust 0.25 V vs LQR 2 V (holds), LQG 0.1 V (does not)
    assert by["same performance with less voltage than LQR (reduced modal state) at equal settling time (n = 2)"][
        "holds"] is True
    assert by["same performance with less voltage than LQG (observer) at equal settling time (n = 2)"][
        "holds"] is False
    # equal voltage: robust settles in ln 50, the LQR (tau 2) in 2 ln 50: ratio 1/2
    better = by["better performance than LQR (reduced modal state) at equal peak voltage (n = 2)"]
    assert better["value"] == pytest.approx(0.5, abs=2 * DT) and better["holds"] is True
    assert by["1 % modal uncertainty is a fair stand-in for the material scatter (n = 2)"]["holds"] is True
    assert by["1 % modal uncertainty is a fair stand-in for the material scatter (n = 5)"]["holds"] is False
    assert by["robust controller (designed for the modal box) stable under the material scatter (n = 5)"][
        "holds"] is False


def test_tables_needs_the_reference_case(cases):
    comparison, claims = tables(**cases, fragment=[], params={"n_reference": 5.0, "settling_band": 0.02, **PIEZO})
    assert len(comparison.rows) == 18 and any("(n = 5)" in r["claim"] for r in claims.rows)
    with pytest.raises(KeyError):
        tables(**cases, fragment=[], params={"n_reference": 3.0, "settling_band": 0.02, **PIEZO})


def test_claims_flag_the_field_limit_and_an_unmatched_common_weight(cases):
    cases["lqr"][1] = _lqr(5.0, common_V=2.0, common_matched=0, open_loop_settling=70.0)
    comparison = control_comparison(**cases, settling_band=0.02, thickness=5e-8, max_field=30.0)
    # over 0.05 um: LQR/LQG R_common 3 V -> 60 V/um, LQR R_settling 2 V -> 40 V/um (above 30); nominal 0.5 V -> 10
    rows = claims_table([], comparison, cases["montecarlo"], n_reference=5.0, lqr=cases["lqr"], max_field=30.0).rows
    by = {r["claim"].split(";")[0]: r for r in rows}
    field = by["every design keeps the actuator field within piezo.max_field (n = 2)"]
    assert field["value"] == pytest.approx(60.0) and field["holds"] is False
    assert "exceeded by lqr_R_settling, lqr_R_common, lqg_R_common" in [
        r["claim"] for r in rows if r["claim"].startswith("every design")][0]
    matched = [r for c, r in by.items() if c.startswith("smaller n needs a larger initial control voltage (LQR")]
    assert matched[0]["holds"] == ""   # a weight not matched: untestable
    assert by["the paper's 65 s LQR settling time is within reach of LQR as R grows (n = 5)"]["holds"] is True


def _claims_inputs(ratio_nominal_high=2.0, absc_nominal=-1.0):
    ratio = np.ones((2, 3, 4))
    ratio[:, 1:, :2] = 0.5  # both controllers halve the reduced modes' band peaks: -6.02 dB
    ratio[1, 1, 2:] = [ratio_nominal_high, 1.0]
    ratio[1, 2, 3] = 0.999
    absc = -np.ones((2, 3))
    absc[1, 1] = absc_nominal
    cl = xr.Dataset({"n": 3.0, "reduction_modes": 2, "impulse": 1.0,
                     "band_peak_ratio": (("model", "controller", "mode"), ratio),
                     "spectral_abscissa": (("model", "controller"), absc),
                     "peak_V": (("model", "controller"), np.full((2, 3), 7.0))},
                    coords={"model": ["reduced", "full"], "controller": HINF, "mode": [1, 2, 3, 4]})
    # V -> v_s: e(s) fails somewhere (min ratio 0.9) but holds above the kept band (edge 60 rad/s)
    red = xr.Dataset({"e_min_ratio_verification": ("channel", [1.2, 0.9]), "paper_e_min_ratio": 0.5,
                      "bound_holds": ("channel", np.array([1, 0], np.int8)),
                      "bound_holds_above_band": ("channel", np.array([1, 1], np.int8)),
                      "bound_min_ratio_above_band": ("channel", [1.5, 1.1]), "bound_band_edge": 60.0,
                      "paper_e_bounds_from": 10.6},
                     coords={"channel": ["y", "v_s"]}, attrs={"error_bound_kind": "static_corrected"})
    return [cl], [red]


def test_control_claims_decibels_and_verdicts():
    table = control_claims(*_claims_inputs(), thickness=0.01, max_field=30.0)
    by = {r["claim"]: r for r in table.rows}
    assert by["nominal controller suppresses mode 1 on the reduced model (n = 3)"]["value"] == pytest.approx(
        20 * np.log10(0.5))
    spill = by["nominal controller excites higher modes of the full model (spillover) (n = 3)"]
    assert spill["value"] == pytest.approx(20 * np.log10(2.0)) and spill["holds"] is True
    assert by["robust controller amplifies no FE mode above the open loop (n = 3)"]["holds"] is True
    e = "e(s) of the uncertain model (static_corrected) bounds the truncation error"
    assert by[f"{e} V -> y at every frequency (n = 3)"]["holds"] is True
    assert by[f"{e} V -> v_s at every frequency (n = 3)"]["holds"] is False
    # the two questions are answered separately: above the kept band the same bound holds
    above = by[f"{e} V -> v_s above the kept band (n = 3)"]
    assert above["holds"] is True and above["value"] == 1.1 and "w >= 60 rad/s" in above["metric"]
    assert by["the paper's e(s) bounds our truncation error V -> y at every frequency (n = 3)"]["holds"] is False
    paper_above = by["the paper's e(s) bounds our truncation error V -> y above the kept band (n = 3)"]
    assert paper_above["value"] == 10.6 and paper_above["holds"] is True
    assert by["peak actuator voltage, robust controller on the full model (n = 3)"]["holds"] is None
    assert len(table.rows) == 2 + 3 + 1 + 2 + 2 * 2 + 2 + 2 * 4


def test_control_claims_voltages_in_physical_terms():
    # 7 V across a 1 um layer: 7 V/um, above a 5 V/um limit, reached at 5/7 of the 1 N s impulse
    by = {r["claim"]: r for r in control_claims(*_claims_inputs(), thickness=1e-6, max_field=5.0).rows}
    what = "robust controller on the full model (n = 3)"
    assert by[f"peak actuator voltage per unit impulse, {what}"]["value"] == pytest.approx(7.0)
    field = by[f"peak actuator field within piezo.max_field, {what}"]
    assert field["value"] == pytest.approx(7.0) and field["holds"] is False
    assert by[f"impulse at which the peak field reaches piezo.max_field, {what}"]["value"] == pytest.approx(5 / 7)
    # 7 V across the paper's 10 mm: 7e-4 V/um, within 30 V/um
    by = {r["claim"]: r for r in control_claims(*_claims_inputs(), thickness=0.01, max_field=30.0).rows}
    field = by[f"peak actuator field within piezo.max_field, {what}"]
    assert field["value"] == pytest.approx(7e-4) and field["holds"] is True


def test_control_claims_spillover_and_no_amplification_share_one_threshold():
    # a 0.42 dB rise on a higher mode of a stable loop: not spillover, and not an amplification either
    cl, red = _claims_inputs(ratio_nominal_high=1.05)
    cl[0]["band_peak_ratio"].loc[dict(model="full", controller="robust", mode=3)] = 1.05
    by = {r["claim"]: r for r in control_claims(cl, red, thickness=0.01, max_field=30.0).rows}
    assert by["nominal controller excites higher modes of the full model (spillover) (n = 3)"]["holds"] is False
    assert by["robust controller amplifies no FE mode above the open loop (n = 3)"]["holds"] is True
    # 2 dB: both verdicts flip
    cl[0]["band_peak_ratio"].loc[dict(model="full", mode=3)] = 10 ** (2 / 20)
    by = {r["claim"]: r for r in control_claims(cl, red, thickness=0.01, max_field=30.0).rows}
    assert by["nominal controller excites higher modes of the full model (spillover) (n = 3)"]["holds"] is True
    assert by["robust controller amplifies no FE mode above the open loop (n = 3)"]["holds"] is False


def test_control_claims_spillover_by_instability_alone():
    by = {r["claim"]: r for r in control_claims(*_claims_inputs(ratio_nominal_high=1.05, absc_nominal=0.2),
                                                thickness=0.01, max_field=30.0).rows}
    spill = by["nominal controller excites higher modes of the full model (spillover) (n = 3)"]
    assert spill["value"] == pytest.approx(20 * np.log10(1.05)) and spill["holds"] is True  # 0.42 dB, unstable
    assert by["nominal controller destabilises the full model (n = 3)"]["holds"] is True


def _without(controller):
    """The closed loop of :func:`_claims_inputs` as the closedloop stage writes it when ``controller`` has no
    controller: its entries NaN, ``designed`` 0."""
    cls, reds = _claims_inputs()
    cl = cls[0].copy(deep=True)
    for var in ("band_peak_ratio", "spectral_abscissa", "peak_V"):
        cl[var].loc[dict(controller=controller)] = np.nan
    cl["designed"] = ("controller", np.array([c != controller for c in HINF], np.int8))
    return [cl], reds


def test_control_claims_of_a_closed_loop_without_robust_controller():
    rows = control_claims(*_without("robust"), thickness=0.01, max_field=30.0).rows
    by = {r["claim"]: r for r in rows}
    # the nominal claims of Figs. 5-6 keep their verdicts: ratio 0.5 on modes 1-2 (-6.02 dB <= -3 dB),
    # ratio 2 on mode 3 of the full model (+6.02 dB > 1 dB), spectral abscissa -1 (stable)
    for k in (1, 2):
        row = by[f"nominal controller suppresses mode {k} on the reduced model (n = 3)"]
        assert row["value"] == pytest.approx(-6.0206, abs=1e-4) and row["holds"] is True
    spill = by["nominal controller excites higher modes of the full model (spillover) (n = 3)"]
    assert spill["value"] == pytest.approx(6.0206, abs=1e-4) and spill["holds"] is True
    destab = by["nominal controller destabilises the full model (n = 3)"]
    assert destab["value"] == -1.0 and destab["holds"] is False
    # no claim of the robust controller (no NaN verdicts), the truncation bounds and the nominal voltages stay
    assert not [c for c in by if "robust controller" in c]
    assert by["peak actuator voltage, nominal controller on the full model (n = 3)"]["value"] == 7.0
    assert by["the paper's e(s) bounds our truncation error V -> y at every frequency (n = 3)"]["holds"] is False
    assert len(rows) == 4 + 2 * 2 + 2 + 4


def test_control_claims_of_a_closed_loop_without_nominal_controller():
    by = {r["claim"]: r for r in control_claims(*_without("nominal"), thickness=0.01, max_field=30.0).rows}
    assert not [c for c in by if "nominal controller" in c]
    assert by["robust controller stabilises the full model (n = 3)"]["holds"] is True
    assert by["robust controller suppresses mode 2 on the full model (n = 3)"]["holds"] is True


@pytest.mark.parametrize("outcome, reason, robust_text", [
    ("infeasible", "Parrott's bound 1.38 at 39.3 rad/s",
     "not evaluated: robust synthesis infeasible (n = 3): no controller exists (proof): Parrott's bound 1.38 at 39.3 rad/s"),
    ("solver_failure", "Solver 'CLARABEL' failed",
     "not evaluated: robust synthesis without a controller (n = 3): solver failure (no proof either way): "
     "Solver 'CLARABEL' failed"),
    ("not_verified", "unstable at vertex 3",
     "not evaluated: robust synthesis without a controller (n = 3): no controller passed the verification "
     "(no proof either way): unstable at vertex 3"),
])
def test_a_scenario_without_robust_controller_keeps_its_nominal_claims(outcome, reason, robust_text):
    from piezofgm.studies.assumptions import assumption_map
    from piezofgm.studies.scenarios import infeasible_tables
    from piezofgm.studies.synthesis_records import infeasible_record

    certificate = {"value": 1.38} if outcome == "infeasible" else None
    records = [xr.Dataset({"n": 3.0}, attrs={"kind": "nominal"}),  # a controller (no "feasible" = 0)
               infeasible_record("robust", 3.0, reason, outcome=outcome, certificate=certificate)]
    fragment = control_claims(*_without("robust"), thickness=0.01, max_field=30.0).rows
    comparison, claims = infeasible_tables(records, fragment)
    assert comparison.rows == []
    by = {r["claim"]: r for r in claims.rows}
    assert by["nominal controller certified (LMI search), n = 3"]["holds"] is True
    robust = by["robust controller certified (LMI search), n = 3"]
    assert robust["holds"] == (False if outcome == "infeasible" else "")
    spill = "nominal controller excites higher modes of the full model (spillover) (n = 3)"
    destab = "nominal controller destabilises the full model (n = 3)"
    assert by[spill]["holds"] is True and by[destab]["holds"] is False
    # in the map, the nominal claims have their verdicts; the robust ones are not evaluated, and say why
    paper = control_claims(*_claims_inputs(), thickness=0.01, max_field=30.0).rows
    m = assumption_map({"paper": paper, "s": claims.rows}, {"paper": {}, "s": {"damping.ratio": 0.002}})
    row = {r["claim"]: r for r in m.rows if r["scenario"] == "s"}
    assert row[spill]["holds"] is True and row[destab]["holds"] is False
    stab = row["robust controller stabilises the full model (n = 3)"]
    assert stab["holds"] == "" and stab["metric"] == robust_text
