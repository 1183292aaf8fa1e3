"""Tests of piezofgm.montecarlo (sampling, batched closed loops, evaluation, statistics)."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from piezofgm.beam.modal import ModalData
from piezofgm.robustness import montecarlo as mc
from piezofgm.models.statespace import closed_loop, modal_state_space


def hand_modal(m: int = 4) -> ModalData:
    """A set of m modes (values of the beam's order of magnitude)."""
    k = np.arange(1, m + 1)
    return ModalData(
        omega=6.0 * k**2,
        zeta=0.01 + 0.002 * k,
        b_actuator=1e-3 * (-1.0) ** k,
        b_force=0.015 * np.ones(m),
        c_output=0.015 * np.ones(m),
        c_sensor=50.0 * k,
    )


def controller() -> control.StateSpace:
    # a stable second-order output-feedback controller (rate-feedback-like)
    return control.ss([[0.0, 1.0], [-36.0, -8.0]], [[0.0], [1.0]], [[0.0, -20.0]], [[0.0]])


def test_perturb_modes_only_reduced_and_within_box():
    base = hand_modal(4)
    rng = np.random.default_rng(1)
    dw, dz = mc.sample_modal_deltas(rng, 500, 2)
    assert dw.shape == (500, 2) and np.all(np.abs(dw) <= 1) and np.all(np.abs(dz) <= 1)
    pert = mc.perturb_modes(base, dw, dz, 0.01, 0.02)
    rel_w = pert.omega[:, :2] / base.omega[:2] - 1
    rel_z = pert.zeta[:, :2] / base.zeta[:2] - 1
    assert np.all(np.abs(rel_w) <= 0.01 + 1e-15) and np.all(np.abs(rel_z) <= 0.02 + 1e-15)
    # uniform in the box: the extremes are approached
    assert rel_w.max() > 0.0099 and rel_w.min() < -0.0099
    np.testing.assert_array_equal(pert.omega[:, 2:], np.tile(base.omega[2:], (500, 1)))
    np.testing.assert_array_equal(pert.zeta[:, 2:], np.tile(base.zeta[2:], (500, 1)))
    with pytest.raises(ValueError, match="uncertain modes"):
        mc.perturb_modes(base, np.zeros((2, 5)), np.zeros((2, 5)), 0.01, 0.01)


def test_closed_loop_batch_matches_statespace_closed_loop():
    base = hand_modal(3)
    K = controller()
    A, B, C = mc.closed_loop_batch(base, K)
    ref = closed_loop(modal_state_space(base), K)
    np.testing.assert_allclose(A[0], ref.A, atol=1e-14)
    np.testing.assert_allclose(B[0], np.asarray(ref.B)[:, 0], atol=1e-14)
    np.testing.assert_allclose(C[0], ref.C, atol=1e-14)
    # static controller with feedthrough
    Ks = control.ss([], [], [], [[-3.0]])
    A, B, C = mc.closed_loop_batch(base, Ks)
    ref = closed_loop(modal_state_space(base), Ks)
    np.testing.assert_allclose(A[0], ref.A, atol=1e-12)
    np.testing.assert_allclose(C[0], ref.C, atol=1e-14)


def test_state_feedback_batch():
    base = hand_modal(3)
    k = np.array([1.0, 2.0, 3.0, 4.0])
    A, B, C = mc.state_feedback_closed_loop_batch(base, k)
    G = modal_state_space(base)
    kf = np.concatenate([k, [0.0, 0.0]])
    np.testing.assert_allclose(A[0], np.asarray(G.A) - np.outer(np.asarray(G.B)[:, 0], kf), atol=1e-14)
    np.testing.assert_allclose(C[0, 1], -kf)


def one_mode_batch(w, z, b=0.5, c=2.0):
    """Uncontrolled single modes ``eta'' + 2 z w eta' + w^2 eta = b f``, ``y = c eta``, one per sample."""
    w, z = np.asarray(w, dtype=float), np.asarray(z, dtype=float)
    S = w.size
    return ModalData(w[:, None], z[:, None], np.zeros((S, 1)), np.full((S, 1), b), np.full((S, 1), c),
                     np.zeros((S, 1)))


def one_mode_impulse(w, z, t, magnitude, b=0.5, c=2.0):
    """Closed form: ``y = I b c exp(-z w t) sin(w_d t) / w_d`` (underdamped), one row per mode."""
    w, z = np.asarray(w, dtype=float)[:, None], np.asarray(z, dtype=float)[:, None]
    wd = w * np.sqrt(1 - z**2)
    return magnitude * b * c * np.exp(-z * w * t) * np.sin(wd * t) / wd


def test_envelope_of_one_mode_plants_is_their_closed_form_impulse_response():
    w, z = np.array([2.0, 3.0, 5.0]), np.array([0.05, 0.02, 0.1])
    t = np.arange(4001) * 0.01
    y = one_mode_impulse(w, z, t, 3.0)
    scale = np.abs(y).max()
    for s in range(3):  # one plant: min = max = its response
        A, B, C = mc.state_feedback_closed_loop_batch(one_mode_batch(w[s:s + 1], z[s:s + 1]), np.zeros(2))
        res = mc.evaluate_closed_loops(A, B, C[:, :1], t, impulse=3.0)
        assert res.stable.all() and res.abscissa[0] == pytest.approx(-z[s] * w[s], rel=1e-12)
        np.testing.assert_allclose(res.envelope[0, 0], y[s], rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(res.envelope[0, 1], y[s], rtol=0, atol=1e-10 * scale)
    # the batch in chunks of two: min and max over the three responses at each time
    A, B, C = mc.state_feedback_closed_loop_batch(one_mode_batch(w, z), np.zeros(2))
    res = mc.evaluate_closed_loops(A, B, C, t, impulse=3.0, chunk=2)
    assert res.envelope.shape == (2, 2, t.size)
    np.testing.assert_allclose(res.envelope[0, 0], y.min(axis=0), rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(res.envelope[0, 1], y.max(axis=0), rtol=0, atol=1e-10 * scale)
    np.testing.assert_array_equal(res.envelope[1], 0.0)  # the voltage row: V = 0 in open loop
    assert mc.evaluate_closed_loops(A, B, C[:, :1]).envelope is None  # stability only


def test_envelope_of_multi_mode_plants_with_shared_modes_is_the_sum_of_closed_forms():
    # three decoupled modes; the first varies between the samples, the other two are the same in
    # each: the shared modes are simulated once, and the result must still be each sample's sum
    w1, z1 = np.array([2.0, 2.2, 1.8, 2.1]), np.array([0.05, 0.03, 0.06, 0.04])
    S = w1.size
    w = np.column_stack([w1, np.full(S, 7.0), np.full(S, 11.0)])
    z = np.column_stack([z1, np.full(S, 0.02), np.full(S, 0.01)])
    b, c = np.array([0.5, -0.3, 0.2]), np.array([2.0, 1.5, -0.7])
    modal = ModalData(w, z, np.zeros((S, 3)), np.tile(b, (S, 1)), np.tile(c, (S, 1)), np.zeros((S, 3)))
    A, B, C = mc.state_feedback_closed_loop_batch(modal, np.zeros(2))
    t = np.arange(3001) * 0.01
    y = sum(one_mode_impulse(w[:, k], z[:, k], t, 2.0, b=b[k], c=c[k]) for k in range(3))
    res = mc.evaluate_closed_loops(A, B, C[:, :1], t, impulse=2.0, chunk=3)
    scale = np.abs(y).max()
    np.testing.assert_allclose(res.envelope[0, 0], y.min(axis=0), rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(res.envelope[0, 1], y.max(axis=0), rtol=0, atol=1e-10 * scale)
    # the shared modes are the second and third (states 2-5); the first, which varies, is simulated
    # per sample
    np.testing.assert_array_equal(mc._common_states(A, B, C[:, :1]), [2, 3, 4, 5])
    # coupled blocks (an output feedback through the second mode) are simulated whole: nothing is
    # shared, and the same samples with a tiny coupling give the same envelope to first order
    A2 = A.copy()
    A2[:, 1, 2] = 1e-9
    assert mc._common_states(A2, B, C[:, :1]).size == 0
    res2 = mc.evaluate_closed_loops(A2, B, C[:, :1], t, impulse=2.0, chunk=3)
    np.testing.assert_allclose(res2.envelope[0], res.envelope[0], rtol=0, atol=1e-6 * scale)


def test_unstable_samples_are_flagged_and_excluded():
    w, z = np.array([2.0, 3.0, 2.5]), np.array([0.05, 0.02, 0.04])
    A, B, C = mc.state_feedback_closed_loop_batch(one_mode_batch(w, z), np.zeros(2))
    A[1, 1, 1] = +0.5  # negative damping: sample 1 grows as exp(0.25 t)
    t = np.arange(2001) * 0.01
    res = mc.evaluate_closed_loops(A, B, C[:, :1], t, impulse=1.0)
    assert list(res.stable) == [True, False, True] and res.stable_fraction == pytest.approx(2 / 3)
    y = one_mode_impulse(w[[0, 2]], z[[0, 2]], t, 1.0)
    np.testing.assert_allclose(res.envelope[0, 1], y.max(axis=0), rtol=0, atol=1e-10 * np.abs(y).max())
    none = mc.evaluate_closed_loops(A[1:2], B[1:2], C[1:2, :1], t)
    assert not none.stable.any() and np.all(np.isnan(none.envelope))


def _boundary_samples(S=40):
    """Perturbed 3-mode models whose loops with a scaled controller straddle the stability boundary."""
    rng = np.random.default_rng(3)
    dw, dz = mc.sample_modal_deltas(rng, S, 3)
    return mc.perturb_modes(hand_modal(3), dw, dz, 0.3, 0.9)


def test_batched_stable_fractions_agree_with_python_control_poles():
    batch = _boundary_samples()
    K = controller() * 30.0  # output feedback V = K v_s, positive feedback
    # state feedback V = -k x on the rates of modes 1, 2 (b_1 < 0: negative damping of mode 1); the loop
    # couples modes 1 and 2 and leaves mode 3 alone: a 4 x 4 and a 2 x 2 diagonal block
    gain = np.array([0.0, 100.0, 0.0, 50.0])
    for ctrl in (K, gain):
        A, B, C = mc.close_loops(batch, ctrl)
        res = mc.evaluate_closed_loops(A, B, C[:, :1])
        ref = []
        for s in range(batch.batch_size):
            G = modal_state_space(batch.sample(s))
            if isinstance(ctrl, control.StateSpace):
                loop = control.feedback(G[1, 0], ctrl, sign=+1)  # V -> v_s closed by V = K v_s
            else:
                Gx = control.ss(G.A, G.B[:, :1], np.eye(G.nstates), 0)  # V -> x
                k_full = np.zeros((1, G.nstates))
                k_full[0, :ctrl.size] = ctrl  # the gain acts on the first modes' states
                loop = control.feedback(Gx, k_full, sign=-1)
            ref.append(loop.poles().real.max())
        ref = np.array(ref)
        assert 0 < np.count_nonzero(ref < 0) < ref.size  # the samples straddle the boundary
        np.testing.assert_array_equal(res.stable, ref < 0)
        np.testing.assert_allclose(res.abscissa, ref, rtol=1e-8, atol=1e-10)
        assert res.stable_fraction == np.mean(ref < 0)


@given(seed=st.integers(0, 2**32 - 1))
@settings(max_examples=10, deadline=None)
def test_sampling_is_reproducible(seed):
    a = mc.sample_modal_deltas(np.random.default_rng(seed), 20, 2)
    b = mc.sample_modal_deltas(np.random.default_rng(seed), 20, 2)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    spreads = {"E_top": 0.05, "n": 0.1}
    fa = mc.sample_material_factors(np.random.default_rng(seed), 30, spreads, "normal")
    fb = mc.sample_material_factors(np.random.default_rng(seed), 30, spreads, "normal")
    for k in fa:
        np.testing.assert_array_equal(fa[k], fb[k])


def test_material_factors_and_overrides():
    rng = np.random.default_rng(0)
    f = mc.sample_material_factors(rng, 4000, {"E_top": 0.05, "rho_bottom": 0.1}, "normal")
    assert set(f) == set(mc.MATERIAL_PARAMETERS)
    np.testing.assert_array_equal(f["piezo_e31"], 1.0)  # no spread: nominal
    assert np.std(f["E_top"]) == pytest.approx(0.05 * 0.986, rel=0.05)  # 3-sigma truncated normal
    assert np.all(np.abs(f["E_top"] - 1) <= 0.15 + 1e-12)
    u = mc.sample_material_factors(rng, 4000, {"E_top": 0.05}, "uniform")["E_top"]
    assert u.min() >= 0.95 and u.max() <= 1.05 and u.std() == pytest.approx(0.05 / np.sqrt(3), rel=0.05)
    cfg = {"beam": {"top": {"E": 100.0, "rho": 10.0}, "bottom": {"E": 50.0, "rho": 5.0}},
           "piezo": {"E": 2.0, "rho": 1.0, "e31": 0.04}}
    out, n = mc.material_overrides(cfg, 2.0, {"E_top": 1.1, "n": 0.5, "piezo_e31": 2.0})
    assert out["beam"]["top"]["E"] == pytest.approx(110.0) and n == 1.0
    assert out["piezo"]["e31"] == pytest.approx(0.08) and cfg["beam"]["top"]["E"] == 100.0
    with pytest.raises(ValueError, match="unknown parameters"):
        mc.sample_material_factors(rng, 3, {"E_middle": 0.1})
    with pytest.raises(ValueError, match="montecarlo.material.E_top"):
        mc.sample_material_factors(rng, 3, {"E_top": 0.5}, "normal")


def test_clopper_pearson_closed_forms():
    n = 1000
    lo, hi = mc.clopper_pearson(n, n, 0.95)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / n), rel=1e-12)
    lo, hi = mc.clopper_pearson(0, n, 0.95)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / n), rel=1e-12)
    lo, hi = mc.clopper_pearson(37, 100)
    assert lo < 0.37 < hi
    with pytest.raises(ValueError):
        mc.clopper_pearson(5, 3)


def test_robustness_figures_draw_every_curve():
    from piezofgm.plotting.robustness import plot_comparison, plot_envelopes, plot_voltages_by_n

    t = np.linspace(0.0, 10.0, 101)
    y = np.exp(-t) * np.sin(3 * t)
    fig = plot_envelopes(t, {2.0: {"open loop": {"nominal": y, "min": y - 0.1, "max": y + 0.1}},
                             5.0: {"robust": {"nominal": 0.5 * y}}})
    # the nominal curve and the two edges of the envelope band
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 3 and len(fig.axes[0].collections) == 1
    assert len(fig.axes[1].lines) == 1 and len(fig.axes[1].collections) == 0
    fig = plot_voltages_by_n(t, {2.0: y, 50.0: 0.3 * y}, t_max=5.0)
    assert len(fig.axes[0].lines) == 2 and fig.axes[0].get_xlim()[1] == 5.0
    fig = plot_comparison(t, {"robust": y, "LQG": 0.9 * y}, ylabel="V", dashed=["LQG"])
    assert [ln.get_linestyle() for ln in fig.axes[0].lines] == ["-", "--"]
    with pytest.raises(ValueError):
        plot_envelopes(t, {})


def test_material_models_with_unit_factors_reproduce_the_nominal_solve():
    # the samples skip the schema validation (done once): with unit factors they
    # must equal the fully validated nominal modal analysis
    from piezofgm.beam.modal import modal_analysis

    cfg = {"beam": {"elements": 4}}
    nom = modal_analysis(cfg, 2.0)
    factors = {"E_top": np.ones(2), "rho_bottom": np.ones(2)}
    batch = mc.material_models(cfg, 2.0, factors, n_modes=nom.n_modes, damping="coefficients", nominal=nom)
    for s in range(2):
        np.testing.assert_allclose(batch.omega[s], nom.omega, rtol=1e-10)
        np.testing.assert_allclose(batch.zeta[s], nom.zeta, rtol=1e-8)
        np.testing.assert_allclose(batch.b_actuator[s], nom.b_actuator, rtol=1e-8, atol=1e-14)


def test_material_models_reject_a_bad_config_before_any_solve():
    from piezofgm.config import ConfigError

    with pytest.raises(ConfigError, match="beam.elements"):
        mc.material_models({"beam": {"elements": 0}}, 2.0, {"E_top": np.ones(2)}, n_modes=2)


def test_every_sample_of_a_perturbed_batch_closes_like_its_state_space_model():
    base = hand_modal(3)
    rng = np.random.default_rng(7)
    dw, dz = mc.sample_modal_deltas(rng, 4, 2)
    batch = mc.perturb_modes(base, dw, dz, 0.05, 0.2)
    assert batch.batch_size == 4
    K = controller()
    A, B, C = mc.closed_loop_batch(batch, K)
    w = np.logspace(0, 2, 7)
    for s in range(4):
        ref = closed_loop(modal_state_space(batch.sample(s)), K)
        F = np.stack([np.asarray(C[s] @ np.linalg.solve(1j * x * np.eye(A.shape[1]) - A[s], B[s])) for x in w])
        Fr = np.stack([np.asarray(ref(1j * x))[:, 0] for x in w])
        np.testing.assert_allclose(F, Fr, rtol=1e-9)


def test_block_deltas_close_the_lft_on_the_sampled_model():
    """A modal sample, mapped onto the LFT's blocks and closed on it, is the perturbed model."""
    from piezofgm.models import lft
    from piezofgm.models.errorbound import weight_state_space

    base = hand_modal(3)
    rng = np.random.default_rng(11)
    dw, dz = mc.sample_modal_deltas(rng, 3, 2)
    rw, rz = 0.05, 0.3
    pert = mc.perturb_modes(base, dw, dz, rw, rz)
    unc = lft.modal_lft(*(a[:2] for a in base.coefficients().values()), rw, rz)
    unc = lft.append_truncation_weights(unc, {"y": weight_state_space(1e-3, 20.0, 1.0)})
    bd = mc.block_deltas(unc.structure, dw, dz)
    assert bd.shape == (3, 5) and np.all(bd[:, -1] == 0)
    w = np.logspace(0, 2, 5)
    for s in range(3):
        G = lft.close_lft(unc, bd[s])
        ref = modal_state_space(pert.sample(s), 2)
        for x in w:
            np.testing.assert_allclose(G(1j * x), ref(1j * x), rtol=1e-9)
    with pytest.raises(ValueError, match="omega_3"):
        mc.block_deltas(lft.modal_lft(*base.coefficients().values(), rw, rz).structure, dw, dz)
