"""The robustness study functions, without Snakemake: Monte Carlo and stability margins.

Expected values come from closed forms (the impulse response of the perturbed
modal model, the Clopper-Pearson bound of an all-stable sample, the exact
stability margin of a damped open loop), never from the functions' own output.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import piezofgm
from piezofgm.models.lft import modal_lft_from_result, uncertain_model_to_dataset
from piezofgm.studies.margins import stability_margins
from piezofgm.studies.margins_check import check_samples
from piezofgm.studies.montecarlo import monte_carlo

sys.path.insert(0, str(Path(__file__).resolve().parent))

from modal_closed_form import impulse_response, poles  # noqa: E402

MODES = 2
R_BOX = 0.01
SAMPLES = 8
CONF = 0.95


@pytest.fixture(scope="module")
def modal():
    return piezofgm.modal_analysis({"beam": {"elements": 4}}, 2.0)


def _mc_params(material_samples=0):
    return {"montecarlo": {"samples": SAMPLES, "seed": 7, "confidence": CONF, "material_samples": material_samples,
                           "material": {"distribution": "normal", "E_top": 0.05, "E_bottom": 0.05, "rho_top": 0.05,
                                        "rho_bottom": 0.05, "n": 0.05, "piezo_E": 0.05, "piezo_rho": 0.05,
                                        "piezo_e31": 0.05},
                           "material_damping": "coefficients"},
            "simulation": {"t_end": 3.0, "dt": 0.01, "w_min": 0.1, "w_max": 1000.0, "settling_band": 0.02},
            "reduction": {"modes": MODES, "uncertainty": {"frequency": R_BOX, "damping": R_BOX}},
            "impulse": 2.0,
            "physics": {"beam": {"elements": 4}}}


@pytest.fixture(scope="module")
def open_loop_mc(modal):
    # "robust" is a zero state-feedback gain here: the open loop under the name whose envelope is simulated
    return monte_carlo(modal, {"open_loop": None, "zero_gain": np.zeros(2 * MODES),
                               "robust": np.zeros(2 * MODES)}, _mc_params())


def test_modal_samples_lie_in_the_box_and_the_damped_open_loop_is_always_stable(open_loop_mc):
    ds = open_loop_mc
    d = np.stack([ds["modal_d_omega"].values, ds["modal_d_zeta"].values])
    assert d.shape == (2, SAMPLES, MODES) and np.all(np.abs(d) <= 1)
    np.testing.assert_array_equal(ds["modal_box_size"].values, np.abs(d).max(axis=(0, 2)))
    assert list(ds["modal_stable_fraction"].values) == [1.0, 1.0, 1.0]
    # Clopper-Pearson with every sample stable: [(alpha/2)^(1/S), 1]
    np.testing.assert_allclose(ds["modal_stable_ci_low"].values, ((1 - CONF) / 2) ** (1 / SAMPLES), rtol=1e-9)
    np.testing.assert_array_equal(ds["modal_stable_ci_high"].values, 1.0)
    assert ds.attrs["levels"] == "modal" and "material_in_box" not in ds


def test_sampled_envelopes_and_poles_are_the_closed_forms_of_the_perturbed_models(modal, open_loop_mc):
    ds = open_loop_mc
    t = ds["time"].values
    w0, z0 = np.asarray(modal.omega), np.asarray(modal.zeta)
    bf, cy = np.asarray(modal.b_force), np.asarray(modal.c_output)
    ys = []
    for s in range(SAMPLES):
        w, z = w0.copy(), z0.copy()
        w[:MODES] *= 1 + R_BOX * ds["modal_d_omega"].values[s]
        z[:MODES] *= 1 + R_BOX * ds["modal_d_zeta"].values[s]
        ys.append(impulse_response(w, z, bf, cy, t, magnitude=2.0))
        for c in ("open_loop", "zero_gain", "robust"):
            absc = float(ds["modal_spectral_abscissa"].sel(controller=c)[s])
            assert absc == pytest.approx(poles(w, z).real.max(), rel=1e-6)
    ys = np.array(ys)
    scale = np.abs(ys).max()
    for c in ("open_loop", "robust"):  # the controllers Fig. 8 draws
        env = ds["modal_envelope_y"].sel(controller=c)
        np.testing.assert_allclose(env.sel(statistic="min"), ys.min(axis=0), rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(env.sel(statistic="max"), ys.max(axis=0), rtol=0, atol=1e-9 * scale)
    assert np.all(np.isnan(ds["modal_envelope_y"].sel(controller="zero_gain")))  # nobody reads it
    assert list(ds["statistic"].values) == ["min", "max"]


def test_same_seed_same_samples_and_every_controller_sees_them(modal, open_loop_mc):
    again = monte_carlo(modal, {"zero_gain": np.zeros(2 * MODES)}, _mc_params())
    np.testing.assert_array_equal(again["modal_d_omega"].values, open_loop_mc["modal_d_omega"].values)
    np.testing.assert_array_equal(again["modal_spectral_abscissa"].sel(controller="zero_gain").values,
                                  open_loop_mc["modal_spectral_abscissa"].sel(controller="zero_gain").values)


def test_an_unstable_sample_is_counted_and_left_out_of_the_envelope(modal):
    # positive rate feedback on mode 1, V = -k eta_1_dot with k b_1 < 0 sized so that the samples straddle
    # the boundary: mode 1 goes unstable where 2 zeta_1 omega_1 (1 + r d_z)(1 + r d_w) < k b_1
    w1, z1, b1 = float(modal.omega[0]), float(modal.zeta[0]), float(modal.b_actuator[0])
    k = np.zeros(2 * MODES)
    k[1] = -2 * z1 * w1 / b1
    ds = monte_carlo(modal, {"robust": k}, _mc_params())
    d_w, d_z = ds["modal_d_omega"].values[:, 0], ds["modal_d_zeta"].values[:, 0]
    expected = (1 + R_BOX * d_w) * (1 + R_BOX * d_z) > 1  # net damping 2 zeta w - k b of mode 1 positive
    assert 0 < expected.sum() < SAMPLES
    np.testing.assert_array_equal(ds["modal_stable"].sel(controller="robust").values, expected.astype(np.int8))
    assert float(ds["modal_stable_fraction"].sel(controller="robust")) == expected.mean()
    assert np.all(np.isfinite(ds["modal_envelope_y"].sel(controller="robust")))


@pytest.mark.slow
def test_material_level_flags_samples_outside_the_box(modal):
    ds = monte_carlo(modal, {"open_loop": None, "robust": np.zeros(2 * MODES)}, _mc_params(material_samples=3))
    rel_w, rel_z = ds["material_rel_omega"].values, ds["material_rel_zeta"].values
    inside = (np.abs(rel_w) <= R_BOX).all(1) & (np.abs(rel_z) <= R_BOX).all(1)
    np.testing.assert_array_equal(ds["material_in_box"].values, inside.astype(np.int8))
    assert ds["material_factor"].shape == (8, 3)
    assert ds.attrs["levels"] == "modal,material"
    env = ds["material_envelope_y"]
    assert np.all(np.isfinite(env.sel(controller="robust"))) and np.all(np.isnan(env.sel(controller="open_loop")))
    _fig08_reads_only_simulated_envelopes(ds)


def _fig08_reads_only_simulated_envelopes(ds):
    """Fig. 8 drawn from the stage's artifact finds a simulated (finite) envelope for every band it draws."""
    from piezofgm.io.names import ClosedLoop as CL
    from piezofgm.studies import figures_robustness as fr

    t = ds["time"].values
    ctrl = ["open_loop", "robust"]
    cl = xr.Dataset({CL.SETTLING_TIME: (("model", "controller"), np.ones((1, 2))),
                     CL.Y_IMPULSE: (("model", "controller", "time"), np.zeros((1, 2, t.size)))},
                    coords={"model": ["full"], "controller": ctrl, "time": t})
    drawn = {}
    real = fr.plot_envelopes
    try:
        fr.plot_envelopes = lambda t_, panels, **kw: drawn.update(panels) or real(t_, panels, **kw)
        fr.envelopes_figure([cl], [ds], n=[2.0])
    finally:
        fr.plot_envelopes = real
    bands = [cur for panel in drawn.values() for cur in panel.values()]
    assert len(bands) == 3 and all(np.all(np.isfinite(b["min"])) and np.all(np.isfinite(b["max"])) for b in bands)


# ---- margins ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def reduction(modal):
    ds = uncertain_model_to_dataset(modal_lft_from_result(modal, MODES, R_BOX, R_BOX))
    ds["M_A"].attrs.update(r_omega=R_BOX, r_zeta=R_BOX)
    return ds


def _mc_artifact(stable, box):
    return xr.Dataset({"modal_box_size": ("sample", box), "modal_stable": (("controller", "sample"), stable)},
                      coords={"controller": ["open_loop"]})


MARGIN_PARAMS = {"margin": {"grid_points": 15, "epsilon": 0.0, "search_samples": 10}, "seed": 1, "modes": MODES,
                 "w_min": 0.1, "w_max": 1000.0}


def test_open_loop_margin_is_certified_and_below_the_exact_one(modal, reduction):
    # the open loop with omega_i (1 + r d), zeta_i (1 + r d) is stable until a parameter reaches
    # zero at |d| = 1 / r: the exact margin; the certified one lies between 1 and it
    ds = stability_margins(modal, reduction, {"open_loop": np.zeros(2 * MODES)}, MARGIN_PARAMS)
    margin = float(ds["guaranteed_margin"].sel(controller="open_loop"))
    assert 1.0 < margin <= (1 / R_BOX) * (1 + 1e-6)
    assert float(ds["search_limit"]) == pytest.approx(0.99 / R_BOX)
    assert float(ds["destabilizing_scale"].sel(controller="open_loop")) >= margin
    assert float(check_samples(ds, _mc_artifact([[1, 1]], [0.3, 0.9]))["montecarlo_upper_bound"]
                 .sel(controller="open_loop")) == np.inf
    assert ds["block"].size == 2 * MODES  # a frequency and a damping block per uncertain mode


def test_an_unstable_sample_inside_the_certified_box_is_an_error(modal, reduction):
    ds = stability_margins(modal, reduction, {"open_loop": np.zeros(2 * MODES)}, MARGIN_PARAMS)
    assert float(ds["guaranteed_margin"].sel(controller="open_loop")) > 0.5
    with pytest.raises(RuntimeError, match=r"stage margins_check, n = 2, controller open_loop: 1 Monte Carlo"):
        check_samples(ds, _mc_artifact([[1, 0]], [0.3, 0.5]))


def test_a_destabilising_scale_below_the_guarantee_stops_the_stage(modal, reduction, monkeypatch):
    """The stage's consistency check fires when the search finds a destabilising perturbation below
    the guaranteed margin: fed such a result, it stops naming n, the controller and both numbers."""
    from piezofgm.robustness import margins as mg_lib

    real = mg_lib.robust_stability_margin

    def contradicted(*args, **kwargs):
        res = real(*args, **kwargs)
        res.guaranteed_margin, res.destabilizing_scale = 12.5, 11.25
        return res

    monkeypatch.setattr(mg_lib, "robust_stability_margin", contradicted)
    with pytest.raises(RuntimeError, match=r"stage margins, n = 2, controller open_loop: a perturbation of size "
                                           r"11\.25 destabilises the loop, below the guaranteed margin 12\.5"):
        stability_margins(modal, reduction, {"open_loop": np.zeros(2 * MODES)}, MARGIN_PARAMS)


def test_a_bound_not_proven_stops_the_stage_naming_the_loop(modal, reduction, monkeypatch):
    """A numerical failure of the whole-axis proof (no cover of the frequency axis) is an error that
    names the stage, n and the controller, not a margin written without its proof."""
    from piezofgm.robustness import margins as mg_lib

    def unproven(*args, **kwargs):
        raise RuntimeError("no cover of the frequency axis at level 0.0117 after 200 rounds (200 LMIs)")

    monkeypatch.setattr(mg_lib, "robust_stability_margin", unproven)
    with pytest.raises(RuntimeError, match=r"^stage margins, n = 2, open_loop: no cover of the "
                                           r"frequency axis at level 0\.0117"):
        stability_margins(modal, reduction, {"open_loop": np.zeros(2 * MODES)}, MARGIN_PARAMS)


def test_the_margins_artifact_counts_the_lmis_and_holds_the_gap(modal, reduction):
    ds = stability_margins(modal, reduction, {"open_loop": np.zeros(2 * MODES)}, MARGIN_PARAMS)
    gap = float(ds["margin_gap"].sel(controller="open_loop"))
    assert gap == pytest.approx(float(ds["destabilizing_scale"].sel(controller="open_loop"))
                                / float(ds["guaranteed_margin"].sel(controller="open_loop")))
    assert gap >= 1.0
    counts = ds["dg_lmi_solves"].sel(controller="open_loop")
    assert list(ds["lmi_status"].values) == ["Solved", "AlmostSolved", "other"]
    assert int(counts.sum()) > 0


def test_a_static_residual_in_the_uncertain_model_is_not_counted_twice(modal, reduction):
    # reduction.error_bound.kind = static_corrected puts the truncated modes' static residual in
    # M's [V, f] -> [y, v_s] feedthrough; the margins close the loop on the kept modes of M plus
    # the truncated modes themselves, so the residual must not change them
    D = reduction["M_D"].values.copy()
    D[-2:, -2:] = [[2e-11, 5e-11], [3e-6, 8e-6]]  # of the order of the paper case's residuals
    corrected = reduction.copy()
    corrected["M_D"] = (reduction["M_D"].dims, D, reduction["M_D"].attrs)
    K = {"open_loop": np.zeros(2 * MODES)}
    plain = stability_margins(modal, reduction, K, MARGIN_PARAMS)
    with_residual = stability_margins(modal, corrected, K, MARGIN_PARAMS)
    np.testing.assert_allclose(with_residual["guaranteed_margin"], plain["guaranteed_margin"], rtol=1e-9)
