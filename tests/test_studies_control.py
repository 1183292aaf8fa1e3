"""The control study functions, without Snakemake: synthesis (with its acceptance checks) and LQR.

Expected values come from closed forms of the modal model (transfer functions
and impulse responses written from the modal coefficients), python-control's
``lqr`` and the sign of the eigenvalues, never from the functions' own output.
"""

from __future__ import annotations

import sys
from pathlib import Path

import control
import numpy as np
import pytest

import piezofgm
from piezofgm.studies import lqr as study_lqr
from piezofgm.studies import synthesis as study_synthesis
from piezofgm.studies.lqr import compare_lqr, match_weights
from piezofgm.studies.synthesis import synthesize
from piezofgm.synthesis import SynthesisError

sys.path.insert(0, str(Path(__file__).resolve().parent))

from modal_closed_form import impulse_response  # noqa: E402

MODES = 2
SYNTH = {"modes": MODES, "effort_weight": 1e-7, "noise_weight": 1e-3, "backoff": 1.02, "tolerance": 0.02}


@pytest.fixture(scope="module")
def modal():
    return piezofgm.modal_analysis({"beam": {"elements": 4}}, 2.0)


def _coefficients(modal, m=None):
    sl = slice(None) if m is None else slice(0, m)
    return (np.asarray(modal.omega)[sl], np.asarray(modal.zeta)[sl], np.asarray(modal.b_actuator)[sl],
            np.asarray(modal.b_force)[sl], np.asarray(modal.c_output)[sl], np.asarray(modal.c_sensor)[sl])


def _modal_tf(modal, s, m=None):
    """G(s) of the modal model from its coefficients: {(out, in): value}."""
    w, z, ba, bf, cy, cs = _coefficients(modal, m)
    den = s**2 + 2 * z * w * s + w**2
    return {("y", "V"): np.sum(cy * ba / den), ("y", "f"): np.sum(cy * bf / den),
            ("v", "V"): np.sum(cs * ba / den), ("v", "f"): np.sum(cs * bf / den)}


def _ss_eval(A, B, C, D, s):
    A = np.atleast_2d(A)
    if A.size == 0:
        return np.asarray(D, dtype=complex)
    return C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, B) + D


def _modal_A(modal, m=None, k=0.0):
    """Modal state matrix [eta_i, eta_i'] with the static feedback V = k v_s."""
    w, z, ba, _, _, cs = _coefficients(modal, m)
    r = w.size
    A = np.zeros((2 * r, 2 * r))
    for i in range(r):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -w[i] ** 2
        A[2 * i + 1, 2 * i + 1] = -2 * z[i] * w[i]
    b = np.zeros(2 * r)
    c = np.zeros(2 * r)
    b[1::2], c[0::2] = ba, cs
    return A + k * np.outer(b, c)


# ---- synthesis ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def nominal(modal):
    return synthesize("nominal", modal, None, SYNTH)


def test_nominal_controller_norm_matches_a_frequency_sweep_of_the_closed_loop(modal, nominal):
    ds = nominal
    K = [ds[f"K_{x}"].values for x in "ABCD"]
    rho, nu = SYNTH["effort_weight"], SYNTH["noise_weight"]
    w = np.union1d(np.geomspace(0.5, 2e3, 4000), [float(ds["omega_peak"])])
    peak = 0.0
    for wk in w:
        s = 1j * wk
        G = _modal_tf(modal, s, MODES)
        k = _ss_eval(*K, s)[0, 0]
        # V = k (v_s + nu n): closed loop [f, n] -> [y, rho V]
        S = 1.0 / (1.0 - k * G[("v", "V")])
        V_f, V_n = S * k * G[("v", "f")], S * k * nu
        T = np.array([[G[("y", "f")] + G[("y", "V")] * V_f, G[("y", "V")] * V_n], [rho * V_f, rho * V_n]])
        peak = max(peak, np.linalg.svd(T, compute_uv=False)[0])
    recomputed = float(ds["gamma_recomputed"])
    assert peak <= recomputed * (1 + 1e-5)
    assert peak >= recomputed * (1 - 1e-3)
    assert float(ds["gamma"]) >= recomputed * (1 - 1e-6)
    assert float(ds["gamma"]) <= float(ds["level"]) * (1 + SYNTH["tolerance"])


def test_nominal_controller_is_accepted_only_if_it_stabilises_the_reduced_model(modal, nominal):
    K = control.ss(*[nominal[f"K_{x}"].values for x in "ABCD"])
    red = _modal_A(modal, MODES)
    # the reduced loop from the modal coefficients, closed by hand (positive feedback V = K v_s)
    w, z, ba, bf, cy, cs = _coefficients(modal, MODES)
    Bv = np.zeros((2 * MODES, 1))
    Cs = np.zeros((1, 2 * MODES))
    Bv[1::2, 0], Cs[0, 0::2] = ba, cs
    Acl = np.block([[red + Bv @ np.asarray(K.D) @ Cs, Bv @ np.asarray(K.C)],
                    [np.asarray(K.B) @ Cs, np.asarray(K.A)]])
    assert np.linalg.eigvals(Acl).real.max() < 0
    assert int(nominal["stable_reduced"]) == 1
    assert float(nominal["spectral_abscissa_reduced"]) == pytest.approx(np.linalg.eigvals(Acl).real.max(),
                                                                       rel=1e-6)
    assert nominal.attrs["kind"] == "nominal"
    for name, var in nominal.data_vars.items():
        assert {"units", "long_name"} <= set(var.attrs), name


def test_a_controller_that_destabilises_the_reduced_model_is_refused(modal, monkeypatch):
    # a static positive feedback that turns the first modal stiffness negative
    w, _, ba, _, _, cs = _coefficients(modal, MODES)
    k = 10 * w[0] ** 2 / (ba[0] * cs[0])
    assert np.linalg.eigvals(_modal_A(modal, MODES, k)).real.max() > 0
    K = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[k]]))
    design_loop = (np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]))  # a faulty claim

    def faulty(A, B, C, D, nmeas, ncon, **kw):  # the stage passes the plant's matrices
        return K, design_loop, 1.0, {"level": 1.0}

    monkeypatch.setattr(study_synthesis, "hinfsyn_lmi_data", faulty)
    with pytest.raises(SynthesisError, match=r"stage synthesis, kind nominal, n = 2: .*reduced model"):
        synthesize("nominal", modal, None, SYNTH)


def test_synthesis_failures_name_the_stage_and_case(modal, monkeypatch):
    def failing(A, B, C, D, nmeas, ncon, **kw):
        raise SynthesisError("LMI infeasible")

    monkeypatch.setattr(study_synthesis, "hinfsyn_lmi_data", failing)
    with pytest.raises(SynthesisError, match=r"^stage synthesis, kind nominal, n = 2: LMI infeasible"):
        synthesize("nominal", modal, None, SYNTH)


def test_synthesis_argument_errors(modal):
    with pytest.raises(ValueError, match="kind"):
        synthesize("optimal", modal, None, SYNTH)
    with pytest.raises(ValueError, match="uncertain"):
        synthesize("robust", modal, None, SYNTH)


@pytest.mark.slow
def test_robust_controller_stabilises_the_full_model_inside_the_box(modal):
    from piezofgm.models.lft import uncertain_model_from_dataset
    from piezofgm.studies.reduction import reduce

    cfg = piezofgm.default_config()["reduction"]
    red = reduce(modal, modes=MODES, uncertainty=cfg["uncertainty"], error_bound=cfg["error_bound"])
    params = {**SYNTH, "robust": {"multiplier": "per_block", "beta_points": 5, "samples": 20},
              "uncertainty": cfg["uncertainty"]}
    ds = synthesize("robust", modal, uncertain_model_from_dataset(red, "M"), params)
    assert float(ds["scaled_norm"]) <= 1 + SYNTH["tolerance"]
    assert float(ds["full_vertex_spectral_abscissa"]) < 0
    K = control.ss(*[ds[f"K_{x}"].values for x in "ABCD"])
    rng = np.random.default_rng(0)
    r_w, r_z = cfg["uncertainty"]["frequency"], cfg["uncertainty"]["damping"]
    w0, z0, ba, bf, cy, cs = _coefficients(modal)
    m = w0.size
    for _ in range(5):  # full-order models with the kept modes anywhere in the box
        d = rng.uniform(-1, 1, (2, MODES))
        w, z = w0.copy(), z0.copy()
        w[:MODES] *= 1 + r_w * d[0]
        z[:MODES] *= 1 + r_z * d[1]
        A = np.zeros((2 * m, 2 * m))
        A[0::2, 1::2] = np.eye(m)
        A[1::2, 0::2] = -np.diag(w**2)
        A[1::2, 1::2] = -np.diag(2 * z * w)
        Bv = np.zeros((2 * m, 1))
        Cs = np.zeros((1, 2 * m))
        Bv[1::2, 0], Cs[0, 0::2] = ba, cs
        G = control.ss(A, Bv, Cs, 0)
        assert np.linalg.eigvals(np.asarray(control.feedback(G, K, sign=+1).A)).real.max() < 0


# ---- LQR ----------------------------------------------------------------------------------------

def test_match_weights_finds_a_bracketed_target_and_falls_back_otherwise():
    def metric(R):  # closed form: log10 R and its negative
        return (np.log10(R), -np.log10(R))

    weights, matched = match_weights(metric, {"a": (0, -2.5), "b": (1, 4.25), "c": (0, 40.0)},
                                     bounds=(1e-10, 1e10), points=21, log_tol=1e-4)
    assert matched == {"a": 1, "b": 1, "c": 0}
    assert np.log10(weights["a"]) == pytest.approx(-2.5, abs=1e-4)
    assert np.log10(weights["b"]) == pytest.approx(-4.25, abs=1e-4)
    assert weights["c"] == pytest.approx(1e10)  # closest scan point to an unreachable 40


def _given(R):
    return {"lqr": {"selection": "given", "R": R, "Q": "modal_energy", "q_scale": 2.0,
                    "observer": {"process_noise": 1.0, "sensor_noise": 1e-6}},
            "simulation": {"t_end": 4.0, "dt": 0.01, "settling_band": 0.02}, "modes": MODES, "impulse": 0.5}


@pytest.fixture(scope="module")
def lqr_given(modal):
    zero = control.ss([[-1.0]], [[1.0]], [[0.0]], [[0.0]])  # V = 0: the open loop as "robust" controller
    return compare_lqr(modal, zero, _given([1e-4, 1e-1]))


def test_lqr_gains_match_python_control(modal, lqr_given):
    w, z, ba, *_ = _coefficients(modal, MODES)
    A = _modal_A(modal, MODES)
    B = np.zeros((2 * MODES, 1))
    B[1::2, 0] = ba
    Q = 2.0 * np.diag(np.ravel(np.column_stack([w**2, np.ones(MODES)])))
    for label, R in (("R1", 1e-4), ("R2", 1e-1)):
        K, _, _ = control.lqr(A, B, Q, R)
        np.testing.assert_allclose(lqr_given["gain"].sel(weight=label).values, np.ravel(K), rtol=1e-6)
    assert list(lqr_given["matched"].values) == [0, 0]
    assert [str(c) for c in lqr_given["controller_all"].values] == [
        "robust", "lqr_R1", "lqg_R1", "lqr_R2", "lqg_R2"]


def test_first_response_is_the_closed_form_impulse_response_of_the_full_model(modal, lqr_given):
    t = lqr_given["time"].values
    assert t[-1] == pytest.approx(4.0) and t.size == 401
    w, z, _, bf, cy, _ = _coefficients(modal)
    y = impulse_response(w, z, bf, cy, t, magnitude=0.5)
    np.testing.assert_allclose(lqr_given["response_y"].sel(controller_all="robust").values, y,
                               rtol=1e-6, atol=1e-9 * np.abs(y).max())
    assert np.all(lqr_given["response_V"].sel(controller_all="robust").values == 0)
    assert float(lqr_given["peak_y"].sel(controller_all="robust")) == pytest.approx(np.abs(y).max(), rel=1e-6)


def test_lqr_reduces_the_response_energy_more_for_the_cheaper_input(lqr_given):
    rms = lqr_given["rms_y"]
    assert float(rms.sel(controller_all="lqr_R1")) < float(rms.sel(controller_all="lqr_R2"))
    assert float(rms.sel(controller_all="lqr_R2")) < float(rms.sel(controller_all="robust"))


def test_lqr_refuses_a_robust_controller_that_destabilises_the_full_model(modal):
    w, _, ba, _, _, cs = _coefficients(modal)
    k = 10 * w[0] ** 2 / (ba[0] * cs[0])
    assert np.linalg.eigvals(_modal_A(modal, None, k)).real.max() > 0
    bad = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[k]])
    with pytest.raises(RuntimeError, match=r"stage lqr, n = 2: the robust controller does not stabilise"):
        compare_lqr(modal, bad, _given([1e-4]))


def test_matched_weights_recover_the_weight_of_an_lqr_target(modal):
    # the controller to match is itself the LQR of weight R0: both searches must find R0 back
    # (the peak voltage is monotone in R: to the bisection accuracy; the settling time to a step)
    R0 = 1e-10
    params = _given([1.0])
    params["lqr"]["selection"] = "matched"
    params["simulation"]["t_end"] = 20.0
    params["lqr"]["common_settling_time"] = 15.0  # one target for every n, given
    w, z, ba, *_ = _coefficients(modal, MODES)
    B = np.zeros((2 * MODES, 1))
    B[1::2, 0] = ba
    Q = 2.0 * np.diag(np.ravel(np.column_stack([w**2, np.ones(MODES)])))
    K0, _, _ = control.lqr(_modal_A(modal, MODES), B, Q, R0)
    ds = compare_lqr(modal, np.ravel(K0), params)
    assert list(ds["weight"].values) == ["R_settling", "R_voltage", "R_common"]
    assert list(ds["matched"].values) == [1, 1, 1]
    # the common target is the given 15 s, not the robust controller's settling time
    assert float(ds["common_settling_time"]) == 15.0
    ts_common = float(ds["settling_time"].sel(controller_all="lqr_R_common"))
    # the last exit of the band moves in small steps as R changes: a few time steps
    assert abs(ts_common - 15.0) <= 10 * 0.01
    assert abs(np.log10(float(ds["R"].sel(weight="R_voltage")) / R0)) <= study_lqr.R_LOG_TOL
    lqr_pv = float(ds["peak_V"].sel(controller_all="lqr_R_voltage"))
    assert lqr_pv == pytest.approx(float(ds["robust_peak_V"]), rel=1e-2)
    lqr_ts = float(ds["settling_time"].sel(controller_all="lqr_R_settling"))
    assert abs(lqr_ts - float(ds["robust_settling_time"])) <= 2 * 0.01


def test_open_loop_settling_limit_is_the_envelope_time_of_the_slowest_mode(modal, lqr_given):
    # late in the response only mode 1 is left: |y| ~ a1 e^{-s1 t} with a1 = |c1 b1| / wd1, so
    # the last exit of band * peak is ln(a1 / (band * peak)) / s1, to within a half period
    w, z, _, bf, cy, _ = _coefficients(modal)
    band = 0.02
    t = np.arange(0.0, 10.0, 1e-3)
    peak = np.abs(impulse_response(w, z, bf, cy, t)).max()   # the peak comes within the first period
    s1, wd1 = z[0] * w[0], w[0] * np.sqrt(1 - z[0] ** 2)
    expected = np.log(abs(cy[0] * bf[0]) / wd1 / (band * peak)) / s1
    ts = study_lqr.open_loop_settling_limit(modal.data(), band=band, dt=0.01)
    assert expected > 30.0                     # far beyond the 4 s horizon of the stage run below
    assert abs(ts - expected) <= np.pi / wd1
    # the stage stores the same limit, whatever its simulation horizon
    assert float(lqr_given["open_loop_settling_time"]) == pytest.approx(ts, abs=0.011)


def test_thickness_comparison_solves_each_thickness_again():
    from piezofgm.studies.thickness import thickness_comparison

    resp = {"t_end": 2.0, "dt": 0.01, "w_min": 1e-3, "w_max": 1e3, "w_points": 60, "settling_band": 0.02,
            "impulse": 1.0}
    ds = thickness_comparison({"beam": {"elements": 4}}, [0.005, 0.02], 2.0, SYNTH, resp)
    assert list(ds["thickness"].values) == [0.005, 0.02]
    for h in (0.005, 0.02):
        modal = piezofgm.modal_analysis({"beam": {"elements": 4}, "piezo": {"thickness": h}}, 2.0)
        w, _, _, bf, cy, _ = _coefficients(modal, MODES)
        # static compliance of the reduced model: sum c_i b_i / w_i^2 (closed form of the modal model)
        static = abs(np.sum(cy * bf / w**2))
        T0 = float(ds["T_fy_mag"].sel(thickness=h, controller="open_loop").values[0])
        assert T0 == pytest.approx(static, rel=1e-4)
        np.testing.assert_allclose(ds["omega_modes"].sel(thickness=h).values, modal.omega, rtol=1e-12)
        assert int(ds["stable"].sel(thickness=h, controller="nominal")) == 1


@pytest.mark.parametrize("feasible", [None, 0, 1])
def test_a_record_reads_the_same_from_its_file_as_from_its_dataset(tmp_path, feasible):
    # the workflow asks is_feasible of the file (netCDF4, one variable), the
    # stages of the dataset (xarray): both must give the record's own value
    import xarray as xr

    from piezofgm.io import artifacts
    from piezofgm.studies.synthesis_records import infeasible_record, is_feasible

    ds = infeasible_record("robust", 2.0, "the robust LMI is infeasible")
    if feasible is None:
        ds = ds.drop_vars("feasible")
    else:
        ds["feasible"] = ds["feasible"].copy(data=np.int8(feasible))
    path = tmp_path / "robust_n2.nc"
    artifacts.write_netcdf(ds, path, config={}, title="record", source="synthesis")
    expected = feasible != 0
    assert is_feasible(xr.load_dataset(path)) is expected
    assert is_feasible(path) is expected and is_feasible(str(path)) is expected


def test_closed_loop_of_a_design_without_controller_has_no_responses(modal):
    # the robust synthesis wrote a record without a controller: its entries are NaN and designed = 0,
    # while the nominal design's closed loop is the one computed with any robust controller at all
    from piezofgm.studies.closedloop import closed_loop_responses
    from piezofgm.studies.synthesis_records import infeasible_record

    K = control.ss([], [], [], [[-1e3]])  # static output feedback V = -1000 v_s
    kw = dict(modes=MODES, t_end=0.5, dt=1e-3, w_min=1.0, w_max=1e4, w_points=60, settling_band=0.02,
              impulse=1.0)
    record = infeasible_record("robust", 2.0, "Solver 'CLARABEL' failed", outcome="solver_failure")
    both = closed_loop_responses(modal, {"nominal": K, "robust": K}, **kw)
    alone = closed_loop_responses(modal, {"nominal": K, "robust": record}, **kw)
    assert both["designed"].values.tolist() == [1, 1, 1]
    assert alone["designed"].values.tolist() == [1, 1, 0]
    for var in ("spectral_abscissa", "band_peak_ratio", "peak_V", "peak_y", "settling_time", "y_impulse"):
        assert alone[var].sel(controller="robust").isnull().all(), var
        assert alone[var].sel(controller="nominal").equals(both[var].sel(controller="nominal")), var
    assert alone["stable"].sel(controller="robust").values.tolist() == [0, 0]
