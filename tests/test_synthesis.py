"""Tests of the LMI H-infinity synthesis (nominal and robust).

Expected values come from closed forms (normalised coprime-factor robust
stabilisation, a robust-performance problem solved by hand) and from methods
independent of the LMI synthesis (two-Riccati gamma bisection, elimination
LMIs and, for doubly singular plants, the exact Nevanlinna-Pick infimum in
tests/plantgen.py).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import control
import numpy as np
import pytest
import scipy.linalg as sla

sys.path.insert(0, str(Path(__file__).resolve().parent))

from plantgen import (  # noqa: E402
    elimination_optimum,
    modal_plant,
    pick_infimum,
    reference_optimum,
    riccati_optimum,
)

from piezofgm.models.hinfnorm import hinf_norm  # noqa: E402
from piezofgm.models.uncertainty import UncertaintyBlock, UncertaintyStructure  # noqa: E402
from piezofgm.synthesis import (  # noqa: E402
    SynthesisError,
    VerifiedController,
    hinfsyn_lmi,
    robust_hinfsyn_lmi,
)
from piezofgm.synthesis.verification import (  # noqa: E402
    RobustMeasure,
    uncertainty_samples,
    verify_controller,
)

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")


def ncf_plant(A, B, C):
    """Generalized plant of the normalised coprime-factor robust stabilisation problem:
    inputs [w1, w2, u], outputs [z1 = y, z2 = u, y], y = G (u + w2) + w1, so that
    T_zw = [I; K] (I - G K)^-1 [I, G] for u = K y."""
    A, B, C = (np.atleast_2d(np.asarray(M, float)) for M in (A, B, C))
    n, m = B.shape
    p = C.shape[0]
    Bp = np.hstack([np.zeros((n, p)), B, B])
    Cp = np.vstack([C, np.zeros((m, n)), C])
    Dp = np.zeros((2 * p + m, p + 2 * m))
    Dp[:p, :p] = np.eye(p)
    Dp[p : p + m, p + m :] = np.eye(m)
    Dp[p + m :, :p] = np.eye(p)
    return control.ss(A, Bp, Cp, Dp)


def ncf_gamma_opt(A, B, C):
    """gamma_opt = sqrt(1 + rho(X Z)) with X, Z the stabilising solutions of the
    control and filter Riccati equations of G (McFarlane & Glover 1990; Skogestad &
    Postlethwaite, Multivariable Feedback Control, 2nd ed. 2005, Sec. 9.4.1)."""
    A, B, C = (np.atleast_2d(np.asarray(M, float)) for M in (A, B, C))
    X = sla.solve_continuous_are(A, B, C.T @ C, np.eye(B.shape[1]))
    Z = sla.solve_continuous_are(A.T, C.T, B @ B.T, np.eye(C.shape[0]))
    return math.sqrt(1.0 + max(abs(np.linalg.eigvals(X @ Z))))


# --------------------------------------------------------------------------------------
# published regression cases
# --------------------------------------------------------------------------------------


def test_ncf_unstable_first_order_closed_form():
    # G = 1/(s - 1): X = Z = 1 + sqrt(2), gamma_opt = sqrt(1 + (1 + sqrt 2)^2) = sqrt(4 + 2 sqrt 2)
    gamma_opt = math.sqrt(4 + 2 * math.sqrt(2))
    assert ncf_gamma_opt(1.0, 1.0, 1.0) == pytest.approx(gamma_opt, rel=1e-12)
    P = ncf_plant(1.0, 1.0, 1.0)
    K, CL, gamma, info = hinfsyn_lmi(P, 1, 1)
    # no controller can beat the optimum; ours is within 2 %
    assert gamma_opt * (1 - 1e-4) <= gamma <= 1.02 * gamma_opt
    assert info["lmi_optimum"] == pytest.approx(gamma_opt, rel=1e-3)
    # same conventions as control.hinfsyn: CL is P.lft(K) (positive feedback u = K y)
    ref = P.lft(K)
    w = np.logspace(-2, 2, 7)
    np.testing.assert_allclose(CL(1j * w), ref(1j * w), rtol=1e-8, atol=1e-10)
    assert hinf_norm(ref)[0] == pytest.approx(gamma, rel=1e-6)


def test_ncf_lightly_damped_mode():
    # G = 1 / (s^2 + 0.02 s + 1)
    A = np.array([[0.0, 1.0], [-1.0, -0.02]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[1.0, 0.0]])
    gamma_opt = ncf_gamma_opt(A, B, C)
    K, CL, gamma, info = hinfsyn_lmi(ncf_plant(A, B, C), 1, 1)
    assert gamma_opt * (1 - 1e-4) <= gamma <= 1.02 * gamma_opt


def test_d22_feedthrough():
    # A feedthrough u -> y does not change the optimal level (it is removed by the
    # change of controller K = K0 (I + D22 K0)^-1).
    P = ncf_plant(1.0, 1.0, 1.0)
    D = np.asarray(P.D).copy()
    D[-1, -1] = 0.5
    P22 = control.ss(P.A, P.B, P.C, D)
    K, CL, gamma, info = hinfsyn_lmi(P22, 1, 1)
    gamma_opt = math.sqrt(4 + 2 * math.sqrt(2))
    assert gamma_opt * (1 - 1e-4) <= gamma <= 1.02 * gamma_opt
    w = np.logspace(-2, 2, 5)
    np.testing.assert_allclose(CL(1j * w), P22.lft(K)(1j * w), rtol=1e-8, atol=1e-10)


# --------------------------------------------------------------------------------------
# generated lightly damped modal plants (a subset; the full set is in benchmarks/)
# --------------------------------------------------------------------------------------

SEEDS = [0, 1, 2, 3, 4, 5, 6, 11]


@pytest.fixture(scope="module")
def results():
    out = {}
    for seed in SEEDS:
        case = modal_plant(seed)
        ref, how = reference_optimum(case)
        try:
            out[seed] = (case, ref, how, hinfsyn_lmi(case.P, case.nmeas, case.ncon))
        except SynthesisError as exc:
            out[seed] = (case, ref, how, exc)
    return out


def test_generated_plants_cover_kinds(results):
    kinds = {results[s][0].kind for s in SEEDS}
    assert kinds == {"regular", "d12_zero", "d21_zero", "singular"}
    scales = [np.abs(np.asarray(results[s][0].P.B)).max() for s in SEEDS]
    assert min(scales) < 1e-3 and max(scales) > 1.0


@pytest.mark.parametrize("seed", SEEDS)
def test_generated_plant(results, seed):
    case, ref, how, res = results[seed]
    if isinstance(res, SynthesisError):
        pytest.fail(f"no verified controller for generated plant {seed} ({case.kind}): {res}")
    K, CL, gamma, info = res
    ver = info["verification"]
    # verified independently here
    assert np.max(np.linalg.eigvals(np.asarray(CL.A)).real) < 0
    assert hinf_norm(CL)[0] == pytest.approx(gamma, rel=1e-5)
    assert gamma <= 1.02 * info["level"]
    assert ver["stable"] and ver["passed"]
    # Within 2 % of the independent optimum (acceptance criterion of the synthesis);
    # for doubly singular plants that is the exact infimum, which no controller attains.
    assert gamma <= 1.02 * ref
    # a controller cannot beat the optimum (the one-sided singular references are
    # upper bounds or LMI infima accurate to ~1e-2)
    assert gamma >= ref * (1 - {"riccati": 1e-4, "nevanlinna_pick": 1e-6}.get(how, 2e-2))
    if case.kind == "regular":
        assert info["method"] == "lmi"
    # every route returns through the one verification: the verified controller
    vc = info["verified"]
    assert isinstance(vc, VerifiedController)
    assert vc.K is K and vc.closed_loop is CL and vc.achieved == gamma
    assert vc.level == info["level"] and vc.info is ver
    assert vc.spectral_abscissa == ver["spectral_abscissa"] < 0


def test_success_rate(results):
    ok = [s for s in SEEDS if not isinstance(results[s][3], SynthesisError)]
    assert len(ok) >= len(SEEDS) - 1


def test_riccati_and_elimination_references_agree():
    case = modal_plant(4)
    assert case.kind == "regular"
    r1 = riccati_optimum(case.P, 1, 1)
    r2 = elimination_optimum(case.P, 1, 1)
    assert r1 == pytest.approx(r2, rel=1e-3)


def test_pick_infimum_agrees_with_regularised_riccati():
    # the closed-form infimum of a doubly singular plant against a state-space method:
    # the two-Riccati optimum of the regularised problem is an upper bound that tends
    # to it as the regularisation goes to zero
    case = modal_plant(7)
    assert case.kind == "singular"
    exact = pick_infimum(case)
    bounds = [riccati_optimum(case.P, 1, 1, regularise=e) for e in (1e-2, 1e-3)]
    assert exact > 0
    assert exact * (1 - 1e-6) <= bounds[1] <= bounds[0]
    assert bounds[1] <= 1.002 * exact


def test_pick_infimum_single_zero_closed_form():
    # with one real right-half-plane zero z the interpolant of least norm is the
    # constant G_yf(z)
    case = modal_plant(19)
    A, B, C = (np.asarray(M, float) for M in (case.P.A, case.P.B, case.P.C))
    zeros = [control.zeros(control.ss(A, B[:, [j]], C[[i]], 0)) for i, j in ((0, 1), (1, 0))]
    rhp = np.concatenate([z[z.real > 0] for z in zeros])
    assert rhp.size == 1 and abs(rhp[0].imag) < 1e-9 * abs(rhp[0])
    z = rhp[0].real
    g_yf = (C[:1] @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B[:, :1]))[0, 0]
    assert pick_infimum(case) == pytest.approx(abs(g_yf), rel=1e-8)


def test_singular_refinement_reaches_the_infimum():
    # the LMI alone stalls several per cent above the infimum of a doubly singular
    # plant (its interior-point solution is too ill-conditioned near it); the
    # regularised-Riccati refinement gets within 2 %, and every controller is verified
    case = modal_plant(19)
    exact = pick_infimum(case)
    _, CL0, g0, info0 = hinfsyn_lmi(case.P, 1, 1, singular_refinement=False)
    _, CL1, g1, info1 = hinfsyn_lmi(case.P, 1, 1)
    assert info0["method"] == "lmi" and "refinement" not in info0
    assert info1["method"] in ("lmi+riccati_refinement", "riccati_refinement")
    assert g0 > 1.02 * exact
    assert exact <= g1 <= 1.02 * exact
    assert hinf_norm(CL1)[0] == pytest.approx(g1, rel=1e-5)
    assert g1 <= (1 + 0.02) * info1["level"]
    assert info1["regularization"] in [r["eps"] for r in info1["refinement"]]
    for info, CL, g in ((info0, CL0, g0), (info1, CL1, g1)):
        vc = info["verified"]
        assert vc.closed_loop is CL and vc.achieved == g and vc.level == info["level"]


def test_riccati_only_route_returns_through_the_verification(monkeypatch):
    # with the LMI route failing, the Riccati refinement alone gives the controller,
    # verified like the others; no controller beats the exact infimum
    import piezofgm.synthesis.nominal as nominal

    def fail(*args, **kwargs):
        raise SynthesisError("LMI route switched off")

    monkeypatch.setattr(nominal, "_lmi_route", fail)
    case = modal_plant(7)
    assert case.kind == "singular"
    exact = pick_infimum(case)
    K, CL, g, info = hinfsyn_lmi(case.P, 1, 1)
    assert info["method"] == "riccati_refinement"
    assert info["lmi_failure"] == "LMI route switched off"
    vc = info["verified"]
    assert vc.K is K and vc.closed_loop is CL and vc.achieved == g
    assert hinf_norm(CL)[0] == pytest.approx(g, rel=1e-5)
    assert exact * (1 - 1e-6) <= g <= 1.02 * info["level"]
    assert np.max(np.linalg.eigvals(np.asarray(CL.A)).real) < 0


def test_regularised_lmi_option_is_verified_on_the_original_plant():
    # the LMI solved for the plant with r u and r w_r appended: its controller is
    # verified on P, and no controller beats the exact infimum
    case = modal_plant(11)
    exact = pick_infimum(case)
    _, CL, g, info = hinfsyn_lmi(case.P, 1, 1, regularize=1e-3, singular_refinement=False)
    assert info["method"] == "lmi"
    assert exact <= g <= 1.02 * info["level"]
    assert hinf_norm(CL)[0] == pytest.approx(g, rel=1e-5)


def test_input_output_scaling_invariance():
    # scaling u and y changes the controller, not the optimal level
    case = modal_plant(4)
    P = case.P
    A, B, C, D = (np.asarray(M).copy() for M in (P.A, P.B, P.C, P.D))
    B[:, -1] *= 1e-6
    D[:, -1] *= 1e-6
    C[-1] *= 1e6
    D[-1] *= 1e6
    _, _, g1, _ = hinfsyn_lmi(P, 1, 1)
    _, _, g2, _ = hinfsyn_lmi(control.ss(A, B, C, D), 1, 1)
    assert g2 == pytest.approx(g1, rel=0.02)


def test_info_contents():
    K, CL, gamma, info = hinfsyn_lmi(ncf_plant(1.0, 1.0, 1.0), 1, 1)
    for key in ("lmi_optimum", "level", "backoff", "solver_status", "backoff_status", "conditioning",
                "times", "verification", "attempts"):
        assert key in info
    assert info["level"] == pytest.approx(info["backoff"] * info["lmi_optimum"])
    for key in ("scaling", "cond_I_minus_XY", "cond_N", "cond_M"):
        assert np.isfinite(info["conditioning"][key])
    assert info["verification"]["achieved_norm"] == gamma


# --------------------------------------------------------------------------------------
# argument checking and failures
# --------------------------------------------------------------------------------------


def test_argument_errors():
    P = ncf_plant(1.0, 1.0, 1.0)
    with pytest.raises(TypeError, match="P must be a control.StateSpace"):
        hinfsyn_lmi(control.tf([1], [1, 1]), 1, 1)
    with pytest.raises(ValueError, match="nmeas = 3 must be smaller"):
        hinfsyn_lmi(P, 3, 1)
    with pytest.raises(ValueError, match="ncon = 3 must be smaller"):
        hinfsyn_lmi(P, 1, 3)
    with pytest.raises(ValueError, match="nmeas must be >= 1"):
        hinfsyn_lmi(P, 0, 1)
    with pytest.raises(TypeError, match="ncon must be an integer"):
        hinfsyn_lmi(P, 1, 1.0)
    with pytest.raises(ValueError, match="backoff must be > 1"):
        hinfsyn_lmi(P, 1, 1, backoff=1.0)
    with pytest.raises(ValueError, match="tol must be > 0"):
        hinfsyn_lmi(P, 1, 1, tol=-0.1)
    with pytest.raises(TypeError, match="unexpected keyword"):
        hinfsyn_lmi(P, 1, 1, bakoff=1.1)
    with pytest.raises(ValueError, match="continuous-time"):
        hinfsyn_lmi(control.ss(P.A, P.B, P.C, P.D, 0.1), 1, 1)
    with pytest.raises(TypeError, match="singular_refinement must be a bool"):
        hinfsyn_lmi(P, 1, 1, singular_refinement="yes")


def test_unstabilisable_raises():
    # unstable mode not reachable from u
    A = np.diag([1.0, -1.0])
    B = np.array([[1.0, 0.0], [0.0, 1.0]])
    C = np.array([[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(SynthesisError, match="not stabilizable"):
        hinfsyn_lmi(control.ss(A, B, C, np.zeros((2, 2))), 1, 1)


def test_uncertainty_block_validation():
    with pytest.raises(ValueError, match="kind"):
        UncertaintyBlock("imaginary", 1)
    with pytest.raises(ValueError, match="size"):
        UncertaintyBlock("real", 0)
    P = ncf_plant(1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="at least one performance input"):
        robust_hinfsyn_lmi(P, 1, 1, [UncertaintyBlock("real", 2)])
    with pytest.raises(ValueError, match="multiplier"):
        robust_hinfsyn_lmi(P, 1, 1, [UncertaintyBlock("real", 1)], multiplier="full")
    with pytest.raises(TypeError, match=r"blocks\[0\]"):
        robust_hinfsyn_lmi(P, 1, 1, [("real", 1)])


# --------------------------------------------------------------------------------------
# robust synthesis
# --------------------------------------------------------------------------------------


def hand_plant(c):
    """x' = -x + w_d + f (+ 0 u), z_d = c x, y = x, v = x.

    The control has no effect, so the closed loop is known: with w_d = delta z_d,
    y / f = 1 / (s + 1 - c delta), robustly stable iff c < 1, worst ||f -> y|| = 1 / (1 - c)
    (delta = 1, or a unit complex delta at w = 0). The S-procedure bound is exact here:
    T is rank one, and min over beta of ||diag(sqrt(beta), alpha^-1/2) T diag(beta^-1/2,
    alpha^-1/2)|| = c + 1/alpha at beta = 1/c, which is < 1 iff alpha > 1 / (1 - c).
    """
    return control.ss([[-1.0]], [[1.0, 1.0, 0.0]], [[c], [1.0], [1.0]], np.zeros((3, 3)))


@pytest.mark.parametrize("kind", ["real", "complex"])
def test_robust_hand_case(kind):
    c = 0.6
    K, CL, alpha, info = robust_hinfsyn_lmi(hand_plant(c), 1, 1, [UncertaintyBlock(kind, 1)])
    assert alpha == pytest.approx(1 / (1 - c), rel=1e-3)
    assert info["beta"][0] == pytest.approx(1 / c, rel=0.1)
    ver = info["verification"]
    assert ver["robustly_stable"] and ver["vertices_checked"] >= 2 and ver["samples_checked"] == 200
    assert ver["worst_spectral_abscissa"] == pytest.approx(-(1 - c), rel=1e-6)


def test_robust_accepts_an_uncertainty_structure():
    # the structure type and the sequence of blocks give the same design; the closed
    # form alpha = 1 / (1 - c) of the hand case
    c = 0.6
    structure = UncertaintyStructure((UncertaintyBlock("real", 1, name="delta"),))
    K, CL, alpha, info = robust_hinfsyn_lmi(hand_plant(c), 1, 1, structure)
    _, _, alpha_seq, _ = robust_hinfsyn_lmi(hand_plant(c), 1, 1, [UncertaintyBlock("real", 1)])
    assert alpha == pytest.approx(1 / (1 - c), rel=1e-3)
    assert alpha == alpha_seq
    vc = info["verified"]
    assert isinstance(vc, VerifiedController)
    assert vc.K is K and vc.closed_loop is CL and vc.achieved == alpha
    assert vc.info["robustly_stable"] and vc.level == info["level"]


def test_robust_not_robustly_stabilisable():
    with pytest.raises(SynthesisError, match="infeasible"):
        robust_hinfsyn_lmi(hand_plant(1.5), 1, 1, [UncertaintyBlock("real", 1)])


def modal_uncertain_plant(scale_unc=1.0):
    """Two modes with 5 % stiffness uncertainty per mode (real scalar blocks), effort and
    noise terms."""
    w = np.array([30.0, 190.0])
    z = np.array([0.01, 0.02])
    r = 0.05 * scale_unc
    bu, bf = np.array([1e-2, -2e-2]), np.array([1.0, 0.7])
    cy, cv = np.array([1e-3, 5e-4]), np.array([30.0, 60.0])
    A = np.zeros((4, 4))
    BD, CD = np.zeros((4, 2)), np.zeros((2, 4))
    Bf, Bu, Cy, Cv = np.zeros((4, 1)), np.zeros((4, 1)), np.zeros((1, 4)), np.zeros((1, 4))
    for i in range(2):
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[0, 1], [-w[i] ** 2, -2 * z[i] * w[i]]]
        BD[2 * i + 1, i] = 1.0
        CD[i, 2 * i] = -(w[i] ** 2) * r
        Bf[2 * i + 1, 0], Bu[2 * i + 1, 0] = bf[i], bu[i]
        Cy[0, 2 * i], Cv[0, 2 * i] = cy[i], cv[i]
    B = np.hstack([BD, Bf, np.zeros((4, 1)), Bu])
    C = np.vstack([CD, Cy, np.zeros((1, 4)), Cv])
    D = np.zeros((5, 5))
    D[3, 4] = 1e-6
    D[4, 3] = 1e-2
    return control.ss(A, B, C, D)


def test_robust_zero_uncertainty_reduces_to_nominal():
    P0 = modal_uncertain_plant(scale_unc=0.0)
    Pn = control.ss(P0.A, np.asarray(P0.B)[:, 2:], np.asarray(P0.C)[2:], np.asarray(P0.D)[2:, 2:])
    _, _, gamma, _ = hinfsyn_lmi(Pn, 1, 1)
    _, _, alpha, info = robust_hinfsyn_lmi(P0, 1, 1, [UncertaintyBlock("real", 1)] * 2)
    assert alpha == pytest.approx(gamma, rel=0.02)


def test_robust_modal_plant():
    P = modal_uncertain_plant()
    blocks = [UncertaintyBlock("real", 1), UncertaintyBlock("real", 1)]
    K, CL, a_s, info_s = robust_hinfsyn_lmi(P, 1, 1, blocks)
    _, _, a_b, info_b = robust_hinfsyn_lmi(P, 1, 1, blocks, multiplier="per_block")
    Pn = control.ss(P.A, np.asarray(P.B)[:, 2:], np.asarray(P.C)[2:], np.asarray(P.D)[2:, 2:])
    _, _, gamma, _ = hinfsyn_lmi(Pn, 1, 1)
    # robust performance costs something; one multiplier per block is less conservative
    assert a_s >= gamma * (1 - 1e-3)
    assert a_b <= a_s * 1.02
    assert len(set(info_s["beta"])) == 1
    # the certificate holds on an independent set of perturbed plants: close delta on
    # the plant itself (not on the LFT closed loop) and check the norm f -> y
    rng = np.random.default_rng(1)
    A, B, C, D = (np.asarray(M) for M in (P.A, P.B, P.C, P.D))
    for d in [np.array([1.0, -1.0]), np.array([-1.0, 1.0]), rng.uniform(-1, 1, 2)]:
        Ad = A + B[:, :2] @ np.diag(d) @ C[:2]
        Pd = control.ss(Ad, B[:, 2:], C[2:], D[2:, 2:])
        CLd = Pd.lft(K)
        assert np.max(np.linalg.eigvals(np.asarray(CLd.A)).real) < 0
        assert hinf_norm(CLd)[0] <= a_s * (1 + 1e-6)


def test_dk_multiplier_step_certifies_the_fixed_loop():
    # the multiplier step of the D-K iteration: for a fixed closed loop, the per-block
    # multipliers and alpha of the analysis LMI must satisfy the scaled small-gain
    # condition, checked in the frequency domain (Hamiltonian bisection)
    from piezofgm.synthesis.multipliers import best_multipliers
    from piezofgm.synthesis.verification import _scaled_norm

    P = modal_uncertain_plant()
    blocks = [UncertaintyBlock("real", 1), UncertaintyBlock("real", 1)]
    _, CL, _, _ = robust_hinfsyn_lmi(P, 1, 1, blocks)
    cl = tuple(np.asarray(M, float) for M in (CL.A, CL.B, CL.C, CL.D))
    beta, alpha = best_multipliers(cl, [1, 1], 1e-9, "CLARABEL", {})
    assert np.all(beta > 0)
    nominal = hinf_norm(control.ss(cl[0], cl[1][:, 2:], cl[2][2:], cl[3][2:, 2:]))[0]
    assert alpha >= nominal * (1 - 1e-6)
    assert _scaled_norm(CL, 2, beta, alpha * (1 + 1e-4)) <= 1.0 + 1e-6


def test_per_block_level_is_never_above_the_scalar_optimum():
    # the per-block search starts its D-K iteration from the scalar optimum and never
    # raises the level: its LMI optimum is at most the scalar search's (the scalar
    # multiplier is one point of the per-block set), and a search that returns has
    # a controller verified at its own level
    P = modal_uncertain_plant()
    blocks = [UncertaintyBlock("real", 1), UncertaintyBlock("real", 1)]
    _, _, a_s, info_s = robust_hinfsyn_lmi(P, 1, 1, blocks, multiplier="scalar")
    _, _, a_b, info_b = robust_hinfsyn_lmi(P, 1, 1, blocks, multiplier="per_block")
    assert info_b["search_attempts"][0]["start"] == "scalar" and info_b["search_attempt"] == 0
    assert info_b["lmi_optimum"] <= info_s["lmi_optimum"] * (1 + 1e-6)
    assert info_b["verification"]["robustly_stable"] and info_s["verification"]["robustly_stable"]


def test_robust_per_block_certificate_on_perturbed_plants():
    # the per-block (D-K) controller's bound holds on plants with delta closed on the
    # plant itself, at the vertices and at random interior points
    P = modal_uncertain_plant()
    blocks = [UncertaintyBlock("real", 1), UncertaintyBlock("real", 1)]
    K, _, a_b, info = robust_hinfsyn_lmi(P, 1, 1, blocks, multiplier="per_block")
    assert info["verification"]["robustly_stable"]
    rng = np.random.default_rng(2)
    A, B, C, D = (np.asarray(M) for M in (P.A, P.B, P.C, P.D))
    for d in [np.array([1.0, 1.0]), np.array([-1.0, -1.0]), rng.uniform(-1, 1, 2)]:
        Ad = A + B[:, :2] @ np.diag(d) @ C[:2]
        CLd = control.ss(Ad, B[:, 2:], C[2:], D[2:, 2:]).lft(K)
        assert np.max(np.linalg.eigvals(np.asarray(CLd.A)).real) < 0
        assert hinf_norm(CLd)[0] <= a_b * (1 + 1e-6)


def test_synthesis_modules_import_in_order():
    # checks < scaling < verification < dgkf < obstruction < lmis < multipliers <
    # nominal, robust: the one verification path knows nothing of the LMIs (no
    # cycles in the package)
    import ast

    order = ["checks", "scaling", "verification", "dgkf", "obstruction", "lmis", "multipliers", "nominal", "robust"]
    pkg = Path(__file__).resolve().parents[1] / "src" / "piezofgm" / "synthesis"
    for k, name in enumerate(order):
        tree = ast.parse((pkg / f"{name}.py").read_text())
        imported = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("piezofgm.synthesis"):
                mod = node.module.split(".")[2:] or [a.name for a in node.names]
                imported.update(mod[:1] if node.module != "piezofgm.synthesis" else mod)
        later = imported & set(order[k:])
        assert not later, f"synthesis.{name} imports {sorted(later)} (at or after it in {order})"


class _FlakyProblem:
    """Stands in for a cvxpy problem: the first ``fail`` solves raise the solver's error."""

    def __init__(self, fail):
        self.fail, self.calls, self.status = fail, [], None

    def solve(self, solver=None, **options):
        import cvxpy as cp

        self.calls.append((solver, options))
        if len(self.calls) <= self.fail:
            raise cp.error.SolverError("Solver 'CLARABEL' failed.")
        self.status = "optimal"


@pytest.mark.parametrize(
    "solver, options, fail, status, calls",
    [
        ("CLARABEL", {}, 0, "optimal", 1),  # a solve that succeeds is not repeated
        ("CLARABEL", {"verbose": False}, 1, "optimal", 2),  # one failure: the retry's status
        ("CLARABEL", {}, 2, "solver_error", 2),  # two failures: reported, never raised
        ("SCS", {}, 1, "solver_error", 1),  # only Clarabel is retried
        # a caller's own setting is raised tenfold for the retry
        ("CLARABEL", {"static_regularization_constant": 1e-9}, 1, "optimal", 2),
    ],
)
def test_solve_problem_retries_a_clarabel_failure_once(solver, options, fail, status, calls):
    from piezofgm.synthesis.lmis import solve_problem

    prob = _FlakyProblem(fail)
    stats = {"retries": 0}
    assert solve_problem(prob, solver, options, stats).startswith(status)
    assert len(prob.calls) == calls and stats["retries"] == calls - 1
    assert prob.calls[0] == (solver, options)
    # every solve is counted once, by its final status
    assert stats["status"] == {status: 1}
    if calls == 2:
        reg = 10 * options.get("static_regularization_constant", 1e-8)
        assert prob.calls[1] == (solver, {**options, "static_regularization_constant": pytest.approx(reg)})
