"""Tests of piezofgm.margins on cases whose margin is known by hand."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from piezofgm.beam.modal import ModalData
from piezofgm.models import lft
from piezofgm.models.interconnect import upper_lft_data
from piezofgm.models.statespace import modal_state_space
from piezofgm.models.uncertainty import UncertaintyBlock
from piezofgm.robustness import axis, margins, mu
from piezofgm.robustness import montecarlo as mc

GRID = np.logspace(-1, 1.5, 25)


def blocks_of(unc):
    return unc.structure


def test_damping_uncertainty_margin():
    """Free mode, zeta = zeta0 (1 + r d): stable iff 1 + r d > 0, so k_m = 1 / r.

    mu peaks at w0, where M(j w0) = -r is real and real mu is discontinuous:
    a plain grid misses the peak; the crossing frequency of the destabilising
    search (here w0) puts it on the grid.
    """
    w0, z0, r = 3.0, 0.05, 0.5
    unc = lft.modal_lft([w0], [z0], [0.0], [1.0], [1.0], [0.0], 0.0, r)
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, state_feedback=np.zeros(2))
    res = margins.robust_stability_margin(cl, blocks_of(unc), GRID, epsilon=0.0, search_k_max=1.5 / r)
    exact = 1.0 / r
    assert res.guaranteed_margin <= exact
    assert res.guaranteed_margin >= 0.95 * exact
    assert res.destabilizing_scale == pytest.approx(exact, rel=1e-6)
    assert res.destabilizing_scale >= res.guaranteed_margin


@pytest.mark.parametrize("floor_factor", [0.5, 1.0, 1.7])
def test_search_scans_from_zero_whatever_floor_it_is_given(floor_factor):
    """The structured directions are scanned upward from zero, not from the ``floor`` (a margin
    believed proven): given a floor above the true k_m = 1 / r of the damping-uncertain mode (a
    wrong guarantee), the search still returns k_m, below it, so the stage's check can fire."""
    w0, z0, r = 3.0, 0.05, 0.5
    unc = lft.modal_lft([w0], [z0], [0.0], [1.0], [1.0], [0.0], 0.0, r)
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, state_feedback=np.zeros(2))
    exact = 1.0 / r
    scale, delta = margins.destabilizing_search(cl, blocks_of(unc), k_max=3.0 * exact, samples=20,
                                                floor=floor_factor * exact)
    assert scale == pytest.approx(exact, rel=1e-6)
    assert abs(delta[0]) == pytest.approx(exact, rel=1e-6)


def _interval_unstable_loop():
    """x' = (-1 + 3 d - d^2) x as an LFT in a repeated real scalar d (block of size 2):
    z1 = x, z2 = w1, w = d z, x' = -x + 3 w1 - w2. Unstable exactly for d in
    ((3 - sqrt 5) / 2, (3 + sqrt 5) / 2), stable again above: k_m = (3 - sqrt 5) / 2, lost at s = 0."""
    A = [[-1.0]]
    B = [[3.0, -1.0]]
    C = [[1.0], [0.0]]
    D = [[0.0, 0.0], [1.0, 0.0]]
    return control.ss(A, B, C, D), [UncertaintyBlock("real", 2, repeated=True)]


def test_a_ray_unstable_on_an_interval_only_is_found_from_zero():
    """The old scan started at a mu estimate and stepped over rays unstable on an interval only;
    scanned from zero, the first crossing (closed form) is found, and the guarantee lies below it."""
    sys, blocks = _interval_unstable_loop()
    exact = (3.0 - np.sqrt(5.0)) / 2.0
    # a floor (start of the random directions, lower end of the polish) above the whole interval
    scale, delta = margins.destabilizing_search(sys, blocks, k_max=10.0, samples=10, floor=3.0)
    assert scale == pytest.approx(exact, rel=1e-6) and delta[0] > 0
    res = margins.robust_stability_margin(sys, blocks, GRID, search_k_max=10.0, search_samples=10)
    assert res.guaranteed_margin <= exact
    assert res.destabilizing_scale == pytest.approx(exact, rel=1e-6)
    assert res.info["gap"] == pytest.approx(res.destabilizing_scale / res.guaranteed_margin)


def test_the_guarantee_holds_between_grid_points():
    """The damping-uncertain mode's mu peaks at w0 = 3 (M(j w0) = -r is real; elsewhere real mu of a
    scalar is 0): a grid that misses w0 sees no peak at all. Without the destabilising search (whose
    crossing frequency used to put w0 on the grid) the guarantee must still be below the exact
    k_m = 1 / r, i.e. proven between the grid points, and close to it (the proof raises the level)."""
    w0, z0, r = 3.0, 0.05, 0.5
    unc = lft.modal_lft([w0], [z0], [0.0], [1.0], [1.0], [0.0], 0.0, r)
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, state_feedback=np.zeros(2))
    grid = np.geomspace(0.1, 30.0, 40)
    assert np.min(np.abs(grid - w0)) > 0.05
    res = margins.robust_stability_margin(cl, blocks_of(unc), grid, search_k_max=None, refine_points=0,
                                          add_pole_frequencies=False)
    exact = 1.0 / r
    assert res.info["grid_peak"] < 0.9 * r        # the samples alone would promise more than 1 / r
    assert res.guaranteed_margin <= exact
    assert res.guaranteed_margin >= 0.99 * exact


def test_hamiltonian_crossings_are_where_the_gain_equals_the_level():
    """With D = I, G = 0 the Popov function of a SISO M is |M|^2 - beta^2: its crossings are where
    |M(j w)| = beta, in closed form for M = 1 / (s^2 + 2 z s + 1): (1 - w^2)^2 + 4 z^2 w^2 = 1 / beta^2."""
    z, beta = 0.05, 4.0
    form = axis.pole_residue_form([[0.0, 1.0], [-1.0, -2 * z]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    cuts = axis.crossings(form, beta, np.eye(1, dtype=complex), np.zeros((1, 1), dtype=complex), 0.0)
    # u = w^2: u^2 - (2 - 4 z^2) u + 1 - 1 / beta^2 = 0
    u = np.roots([1.0, -(2 - 4 * z**2), 1.0 - 1.0 / beta**2])
    np.testing.assert_allclose(np.sort(cuts), np.sort(np.sqrt(u.real)), rtol=1e-8)
    cert = axis.certify_level(form, [("complex", 1)], 2.0)  # peak 1 / (2 z sqrt(1 - z^2)) = 10.01
    assert 1.0 / (2 * z * np.sqrt(1 - z**2)) <= cert.level <= 1.0 / (2 * z * np.sqrt(1 - z**2)) * 1.01


def test_frequency_uncertainty_margin_with_feedback():
    """Positive displacement feedback V = k eta: stable iff (w0 (1 + r d))^2 > k.

    k_m = (1 - sqrt(k) / w0) / r, lost through a real pole at s = 0.
    """
    w0, z0, r, k = 3.0, 0.05, 0.2, 4.0
    unc = lft.modal_lft([w0], [z0], [1.0], [1.0], [1.0], [1.0], r, 0.0)
    K = control.ss([], [], [], [[k]])
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, K)
    res = margins.robust_stability_margin(cl, blocks_of(unc), GRID, epsilon=0.0, search_k_max=4.9)
    exact = (1.0 - np.sqrt(k) / w0) / r
    assert res.guaranteed_margin <= exact
    assert res.guaranteed_margin >= 0.95 * exact
    assert res.destabilizing_scale == pytest.approx(exact, rel=1e-6)
    # the destabilising perturbation lowers the frequency (d < 0)
    assert res.destabilizing_delta[0] < 0


def test_scalar_mu_values():
    # real scalar: mu = |m| for real m; complex scalar: mu = |m|
    ub = mu.mu_upper_bound(np.array([[-0.7 + 0j]]), [("real", 1)])
    assert 0.7 <= ub <= 0.7 * 1.002
    ub = mu.mu_upper_bound(np.array([[0.3 + 0.4j]]), [("complex", 1)])
    assert 0.5 <= ub <= 0.5 * 1.002
    # real scalar with a non-real m: no real delta makes 1 - delta m singular, mu = 0
    ub = mu.mu_upper_bound(np.array([[0.3 + 0.4j]]), [("real", 1)])
    assert ub <= 1e-5
    # diagonal structure: mu of diag(a, b) with two real scalars is max(|a|, |b|)
    ub = mu.mu_upper_bound(np.diag([0.2, -0.9]).astype(complex), [("real", 1), ("real", 1)])
    assert 0.9 <= ub <= 0.9 * 1.002


def test_regularisation_is_a_superset():
    rng = np.random.default_rng(0)
    M = rng.standard_normal((3, 3)) + 1j * rng.standard_normal((3, 3))
    bl = [("real", 2), ("real", 1)]
    plain = mu.mu_upper_bound(M, bl)
    Ma, ba = mu.regularize(M, bl, 0.05)
    assert Ma.shape == (6, 6) and [b.kind for b in ba] == ["real", "real", "complex", "complex"]
    assert mu.mu_upper_bound(Ma, ba) >= plain * (1 - 2e-3)
    M0, b0 = mu.regularize(M, bl, 0.0)
    np.testing.assert_array_equal(M0, M)


@given(
    d=st.lists(st.floats(-1, 1), min_size=4, max_size=4),
)
@settings(max_examples=20, deadline=None)
def test_lft_closure_equals_direct_perturbation(d):
    """The closed loop seen by Delta, closed with delta, is the Monte Carlo model."""
    base = ModalData(np.array([6.0, 38.0, 110.0]), np.array([0.01, 0.01, 0.03]),
                     np.array([2e-3, -4e-3, 1e-3]), np.array([0.015, 0.015, 0.014]),
                     np.array([0.015, 0.015, 0.015]), np.array([50.0, 180.0, 300.0]))
    rw, rz = 0.05, 0.2
    unc = lft.modal_lft(base.omega[:2], base.zeta[:2], base.b_actuator[:2], base.b_force[:2],
                        base.c_output[:2], base.c_sensor[:2], rw, rz)
    extra = modal_state_space(base, [2])
    K = control.ss([[0.0, 1.0], [-36.0, -8.0]], [[0.0], [1.0]], [[0.0, -20.0]], [[0.1]])
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, K, extra=extra)
    blocks = blocks_of(unc)  # omega_1 (2), zeta_1 (1), omega_2 (2), zeta_2 (1)
    per_block = np.array([[d[0], d[1], d[2], d[3]]])
    q = unc.n_delta
    Delta = np.diag(blocks.channel_values(per_block)[0])[None]
    A_lft = upper_lft_data(np.asarray(cl.A), np.asarray(cl.B)[:, :q], np.asarray(cl.C)[:q],
                           np.asarray(cl.D)[:q, :q], Delta, q)[0]
    pert = mc.perturb_modes(base, np.array([[d[0], d[2]]]), np.array([[d[1], d[3]]]), rw, rz)
    A_dir, _, _ = mc.closed_loop_batch(pert, K)
    # same eigenvalues (state orders differ: reduced modes, truncated modes, controller in both)
    ev_lft = np.sort_complex(np.linalg.eigvals(A_lft[0]))
    ev_dir = np.sort_complex(np.linalg.eigvals(A_dir[0]))
    np.testing.assert_allclose(ev_lft, ev_dir, rtol=1e-8, atol=1e-10)


def test_input_checks():
    with pytest.raises(ValueError, match="block kind"):
        UncertaintyBlock("mixed", 1)
    with pytest.raises(ValueError, match="repeated real scalars"):
        mu.mu_upper_bound(np.eye(2, dtype=complex), [UncertaintyBlock("real", 2, repeated=False)])
    with pytest.raises(ValueError, match="sum to"):
        mu.mu_upper_bound(np.eye(3, dtype=complex), [("real", 2)])
    unstable = control.ss([[0.1]], [[1.0, 0.0]], [[1.0], [0.0]], np.zeros((2, 2)))
    with pytest.raises(ValueError, match="not stable"):
        margins.robust_stability_margin(unstable, [("real", 1)], GRID)


def test_real_blocks_model_drops_truncation_channels():
    """Deleting the complex truncation channels equals the LFT without them (chi = 0)."""
    from piezofgm.models.errorbound import weight_state_space
    from piezofgm.models.simulation import frequency_samples

    args = ([6.0, 38.0], [0.01, 0.01], [2e-3, -4e-3], [0.015, 0.015], [0.015, 0.015], [50.0, 180.0], 0.01, 0.01)
    plain = lft.modal_lft(*args)
    full = lft.append_truncation_weights(plain, {"y": weight_state_space(1e-6, 100.0, 0.7),
                                                 "v_s": weight_state_space(1e-2, 100.0, 0.7)})
    assert "complex" in full.structure.kinds
    Mr, real = margins.real_blocks_model(full)
    assert real.n_channels == plain.n_delta and real == plain.structure
    assert real.names == plain.structure.names
    w = np.logspace(-1, 3, 30)
    np.testing.assert_allclose(frequency_samples(Mr, w), frequency_samples(plain.M, w), rtol=1e-9, atol=1e-14)


def _rank_one_mu(u, v, kinds):
    """mu of the rank-one ``u v^H`` for scalar blocks (Chen, Fan & Nett 1994; the D-G bound is exact):
    ``min_x sum_real |Re z_i + x Im z_i| + sqrt(1 + x^2) sum_complex |z_i|``, ``z_i = u_i conj(v_i)``,
    minimised at a breakpoint ``x = -Re z_i / Im z_i`` of a real term (or at x = 0)."""
    z = u * np.conj(v)
    real = np.array([k == "real" for k in kinds])

    def f(x):
        return np.abs(z.real[real] + x * z.imag[real]).sum() + np.sqrt(1 + x**2) * np.abs(z[~real]).sum()

    xs = np.concatenate([[0.0], -z.real[real] / z.imag[real]])
    if (~real).any():  # the smooth part can move the minimum off the breakpoints
        from scipy.optimize import minimize_scalar

        xs = np.append(xs, minimize_scalar(f, bounds=(-1e3, 1e3), method="bounded", options={"xatol": 1e-12}).x)
    return min(f(x) for x in xs)


@pytest.mark.parametrize("kinds", [("real", "real", "real"), ("real", "complex", "real")])
def test_lmi_bound_equals_rank_one_closed_form(kinds):
    """On rank-one matrices the D-G bound is mu, known in closed form: the cone program solved
    directly (no modelling layer) finds it, per frequency and as a peak over frequencies."""
    rng = np.random.default_rng(3)
    us = rng.standard_normal((6, 3)) + 1j * rng.standard_normal((6, 3))
    vs = rng.standard_normal((6, 3)) + 1j * rng.standard_normal((6, 3))
    Ms = np.einsum("ki,kj->kij", us, vs.conj())
    exact = np.array([_rank_one_mu(u, v, kinds) for u, v in zip(us, vs)])
    blocks = [(k, 1) for k in kinds]
    per = mu.mu_upper_bound(Ms[:2], blocks, rtol=1e-3)
    assert np.all(per >= exact[:2] * (1 - 1e-9)) and np.all(per <= exact[:2] * (1 + 2e-3))
    peak, k, levels = mu.mu_peak_bound(Ms, blocks, rtol=1e-3)
    assert np.all(levels >= exact * (1 - 1e-9))          # every level is a valid bound
    assert k == int(np.argmax(exact)) and exact.max() <= peak <= exact.max() * (1 + 2e-3)


@pytest.mark.parametrize("eps, signs, rel", [((5e-3, 5e-3), (1, -1), 1e-3), ((3e-2, 1e-2), (2, -1), 1e-3),
                                              ((2e-3, 1e-2, 4e-3), (1, -2, 1), 5e-3)])
def test_lmi_bound_equals_rank_one_closed_form_far_below_sigma_max(eps, signs, rel):
    """Real mu of a rank-one ``u v^H`` whose ``z_i = u_i conj(v_i)`` are nearly imaginary is 2e-3 to 5e-3
    of sigma_max (the G scalings cancel almost all of ``M^H D M``, as at the paper case's peaks): the bound
    is still the closed form's (to 0.5 % with three blocks, the scalings near their bound)."""
    z = np.array(eps) + 1j * np.array(signs, dtype=float)
    u = np.exp(1j * np.linspace(0.3, 2.0, z.size)) * np.arange(1.0, z.size + 1)
    v = np.conj(z / u)
    M = np.outer(u, v.conj())
    kinds = ("real",) * z.size
    exact = _rank_one_mu(u, v, kinds)
    assert exact < 6e-3 * np.linalg.norm(M, 2)
    bound = float(mu.mu_upper_bound(M, [(k, 1) for k in kinds], rtol=1e-4))
    assert bound >= exact * (1 - 1e-9)
    assert bound <= exact * (1 + rel)


def test_peak_bound_matches_the_per_frequency_lmi_bound():
    """The best-first peak over a closed loop's frequency samples is within 1 % of the
    per-frequency D-G LMI bisection on the same samples, and the guaranteed margin stays
    below the destabilising scale."""
    base = ModalData(np.array([6.0, 38.0, 110.0]), np.array([0.01, 0.01, 0.03]),
                     np.array([2e-3, -4e-3, 1e-3]), np.array([0.015, 0.015, 0.014]),
                     np.array([0.015, 0.015, 0.015]), np.array([50.0, 180.0, 300.0]))
    rw, rz = 0.05, 0.2
    unc = lft.modal_lft(base.omega[:2], base.zeta[:2], base.b_actuator[:2], base.b_force[:2],
                        base.c_output[:2], base.c_sensor[:2], rw, rz)
    K = control.ss([[0.0, 1.0], [-36.0, -8.0]], [[0.0], [1.0]], [[0.0, -20.0]], [[0.1]])
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, K, extra=modal_state_space(base, [2]))
    res = margins.robust_stability_margin(cl, blocks_of(unc), np.geomspace(1, 300, 12), search_k_max=0.99 / rz,
                                          refine_points=5, search_samples=40)
    assert res.destabilizing_scale >= res.guaranteed_margin
    from piezofgm.models import simulation

    q = unc.n_delta
    sub = control.ss(cl.A, np.asarray(cl.B)[:, :q], np.asarray(cl.C)[:q], np.asarray(cl.D)[:q, :q])
    w = np.concatenate([np.geomspace(1, 300, 4), res.w_peak * (1 + np.linspace(-0.01, 0.01, 3))])
    Mw = np.moveaxis(simulation.frequency_samples(sub, w), -1, 0)
    dense = mu.mu_upper_bound(Mw, blocks_of(unc), rtol=1e-3)
    peak, k, levels = mu.mu_peak_bound(Mw, blocks_of(unc), rtol=1e-3)
    assert dense.max() * (1 - 1e-2) <= peak <= dense.max() * (1 + 1e-2)
    assert levels[int(np.argmax(dense))] >= dense.max() * (1 - 1e-2)
    assert res.mu_peak >= peak * (1 - 1e-2)   # the margin's grid holds these frequencies' peak


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_cone_program_has_the_optimum_of_the_hermitian_lmi_modelled_independently(seed):
    """The D-G LMI as the cone program of :mod:`piezofgm.robustness.mu` (scalar block constraints as
    inequalities, 2 x 2 ones as second-order cones, larger ones semidefinite) and as Hermitian
    matrix inequalities modelled by cvxpy have the same optimum ``t``."""
    import cvxpy as cp

    from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure

    kinds = [("real", 2), ("real", 1), ("complex", 2), ("real", 3), ("complex", 1)]
    st = UncertaintyStructure(tuple(UncertaintyBlock(k, r, repeated=True) for k, r in kinds))
    n, bound = st.n_channels, 1e3
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
    M /= np.linalg.norm(M, 2)
    beta = rng.uniform(0.3, 0.9)
    x, t_cone = mu._MuLMI(st, bound)._solve(M, beta, tol=1e-9)
    assert x is not None

    t = cp.Variable()
    Dk, Gk, cons = [], [], []
    for kind, r in kinds:
        if kind == "complex":
            d = cp.Variable()
            Dk.append(d * np.eye(r))
            Gk.append(np.zeros((r, r)))
            cons += [d >= 1, d <= bound]
        else:
            D, G = cp.Variable((r, r), hermitian=True), cp.Variable((r, r), hermitian=True)
            Dk.append(D)
            Gk.append(G)
            cons += [D >> np.eye(r), D << bound * np.eye(r), G << bound * np.eye(r), G >> -bound * np.eye(r)]

    def block_diag(parts):
        return cp.bmat([[parts[i] if i == j else np.zeros((kinds[i][1], kinds[j][1])) for j in range(len(kinds))]
                        for i in range(len(kinds))])

    D, G = block_diag(Dk), block_diag(Gk)
    Mh = M.conj().T
    H = Mh @ D @ M + 1j * (G @ M - Mh @ G) - beta**2 * D
    cons.append(0.5 * (H + H.H) << t * np.eye(n))
    prob = cp.Problem(cp.Minimize(t), cons)
    prob.solve(solver="CLARABEL")
    assert prob.status in ("optimal", "optimal_inaccurate")  # the scalings sit on their bounds
    assert t_cone == pytest.approx(float(t.value), rel=1e-5, abs=1e-7)


@pytest.mark.parametrize("failures, solved", [(0, True), (1, True), (2, False)])
def test_a_failed_scaling_lmi_is_solved_again_once_with_more_regularisation(monkeypatch, failures, solved):
    """A Clarabel failure of the D-G LMI is retried once with the synthesis' retry settings: after one
    failure the optimum is that of an undisturbed solve, after two there is no certificate."""
    import clarabel

    from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure
    from piezofgm.synthesis.checks import CLARABEL_RETRY

    st = UncertaintyStructure(tuple(UncertaintyBlock(k, r, repeated=True) for k, r in [("real", 2), ("complex", 1)]))
    rng = np.random.default_rng(7)
    M = rng.standard_normal((3, 3)) + 1j * rng.standard_normal((3, 3))
    M /= np.linalg.norm(M, 2)
    x_ref, t_ref = mu._MuLMI(st, 1e3)._solve(M, 0.6)
    assert x_ref is not None

    real_solver, seen = clarabel.DefaultSolver, []

    class Failed:
        status, x = "NumericalError", [np.nan] * (len(x_ref) + 1)

    class Flaky:
        def __init__(self, P, q, A, b, cones, settings):
            seen.append(settings.static_regularization_constant)
            self.inner = None if len(seen) <= failures else real_solver(P, q, A, b, cones, settings)

        def solve(self):
            return Failed() if self.inner is None else self.inner.solve()

    monkeypatch.setattr(clarabel, "DefaultSolver", Flaky)
    x, t = mu._MuLMI(st, 1e3)._solve(M, 0.6)
    assert len(seen) == min(failures + 1, 2)
    if failures:
        assert seen[1] == CLARABEL_RETRY["static_regularization_constant"] != seen[0]
    if solved:
        assert x is not None and t == pytest.approx(t_ref, rel=1e-6, abs=1e-9)
    else:
        assert x is None and np.isnan(t)


def _paper_loop_n5_lqg_r_voltage():
    """The paper case's n = 5 ``lqg_R_voltage`` loop from its stored modal data and controller."""
    import json
    from pathlib import Path

    d = json.loads((Path(__file__).parent / "paper_loop_n5_lqg_R_voltage.json").read_text())
    fields = ("omega", "zeta", "b_actuator", "b_force", "c_output", "c_sensor")
    modal = ModalData(*(np.array(d[f]) for f in fields))
    K = control.ss(*(np.array(d[f"K_{f}"]) for f in "ABCD"))
    return modal, K, d["kept_modes"], d["r_omega"], d["r_zeta"]


def test_the_paper_loop_whose_grid_guarantee_failed_is_guaranteed_below_its_crossing():
    """n = 5, ``lqg_R_voltage``: a guarantee taken on the frequency grid (29.71100) was above the
    perturbation -29.70964 x [1, 1, 1, 1] (omega_1, zeta_1, omega_2, zeta_2 29.71 % lower), which
    destabilises the loop at 26.5047 rad/s, between grid points. That crossing is found here without
    the LFT, by perturbing omega and zeta of the kept modes in the modal data and bisecting; the
    guarantee must lie below it (and within 0.1 % of it: the loop is lost at that vertex)."""
    modal, K, kept, r_omega, r_zeta = _paper_loop_n5_lqg_r_voltage()
    unc = lft.modal_lft_from_result(modal, kept, r_omega, r_zeta)
    extra = modal_state_space(modal, list(range(kept, modal.n_modes)))
    cl = margins.uncertain_closed_loop(unc.M, unc.n_delta, K, extra=extra)
    res = margins.robust_stability_margin(cl, blocks_of(unc), np.geomspace(0.1, 1000.0, 60))

    Ak, Bk, Ck, Dk = (np.asarray(X, dtype=float) for X in (K.A, K.B, K.C, K.D))

    def abscissa(s):  # the loop V = K v_s with omega_i, zeta_i (1 - s r) on the kept modes
        om, ze = modal.omega.copy(), modal.zeta.copy()
        om[:kept] *= 1.0 - s * r_omega
        ze[:kept] *= 1.0 - s * r_zeta
        G = modal_state_space(ModalData(om, ze, modal.b_actuator, modal.b_force, modal.c_output, modal.c_sensor))
        A, B, C = (np.asarray(X, dtype=float) for X in (G.A, G.B, G.C))
        bv, cs = B[:, :1], C[1:, :]
        Acl = np.block([[A + bv @ Dk @ cs, bv @ Ck], [Bk @ cs, Ak]])
        return np.linalg.eigvals(Acl).real.max()

    ks = np.arange(0.5, 40.0, 0.5)
    first = next(k for k in ks if abscissa(k) >= 0)
    lo, hi = first - 0.5, first
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if abscissa(mid) >= 0 else (mid, hi)
    assert hi == pytest.approx(29.70964, rel=1e-6)
    assert res.guaranteed_margin <= lo
    assert res.guaranteed_margin >= 0.999 * lo


def test_the_search_closes_the_loop_as_the_general_lft_and_keeps_its_well_posedness_check():
    """The destabilising search's closed loops are those of :func:`upper_lft_data` (small and large
    ``max|delta| |D11|``), its spectral abscissae with the blocks of a coarser pattern those of the whole
    matrices, and a singular ``I - Delta D11`` is refused as by the general LFT."""
    from piezofgm.models import simulation
    from piezofgm.models.interconnect import IllPosedLoopError

    rng = np.random.default_rng(5)
    st = mu.structure_of([("real", 2), ("real", 1)])
    n = 5
    A = np.diag([-1.0, -2.0, -3.0, -4.0, -5.0])
    B1, C1 = rng.standard_normal((n, 3)), rng.standard_normal((3, n))
    B1[3:] = 0.0  # states 3 and 4 decoupled from the channels: blocks of their own
    D11 = 0.3 * rng.standard_normal((3, 3))
    deltas = np.array([[0.1, -0.2], [1.0, 2.0], [-3.0, 0.5]])  # the last two beyond max|delta| |D11| = 0.99
    vals = st.channel_values(deltas)
    ref = upper_lft_data(A, B1, C1, D11, vals[:, :, None] * np.eye(3), 3)[0]
    got = margins._closed_state_matrices(A, B1, C1, D11, st, deltas)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)
    blocks = margins._coupling_blocks(A, B1, C1)
    assert sorted(map(len, blocks)) == [1, 1, n - 2]
    np.testing.assert_allclose(simulation.spectral_abscissa_batch(got, blocks),
                               np.linalg.eigvals(got).real.max(axis=1), rtol=1e-12)
    D11s = np.diag([0.5, 0.5, 0.0])
    with pytest.raises(IllPosedLoopError):  # delta = 2 on the first block: I - Delta D11 singular
        margins._closed_state_matrices(A, B1, C1, D11s, st, np.array([[2.0, 0.0]]))
