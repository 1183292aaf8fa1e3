"""Tests of the two-Riccati (DGKF) conditions and central controller.

Expected values: the optimal level from the independent Hamiltonian-based
bisection of tests/plantgen.py and the closed-form optimum of the normalised
coprime-factor problem; the controllers are checked by their closed-loop norm
(Hamiltonian level sets), not by the Riccati solutions.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import control
import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import example, given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))

from plantgen import modal_plant, riccati_optimum  # noqa: E402

from piezofgm.synthesis import dgkf  # noqa: E402
from piezofgm.models.hinfnorm import hinf_norm  # noqa: E402


def random_regular(seed, n=4, nw=2, nz=2):
    """Random regular plant blocks with cross terms D12' C1 != 0 and B1 D21' != 0."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + rng.uniform(-0.5, 0.5)) * np.eye(n)  # may be unstable
    B1 = rng.normal(size=(n, nw))
    B2 = rng.normal(size=(n, 1))
    C1 = rng.normal(size=(nz, n))
    C2 = rng.normal(size=(1, n))
    D11 = np.zeros((nz, nw))
    D12 = rng.normal(size=(nz, 1))
    D21 = rng.normal(size=(1, nw))
    return A, B1, B2, C1, C2, D11, D12, D21


def closed_loop(data, K):
    A, B1, B2, C1, C2, D11, D12, D21 = data
    Ak, Bk, Ck, Dk = K
    assert not np.any(Dk)
    Acl = np.block([[A, B2 @ Ck], [Bk @ C2, Ak]])
    Bcl = np.vstack([B1, Bk @ D21])
    Ccl = np.hstack([C1, D12 @ Ck])
    return control.ss(Acl, Bcl, Ccl, D11)


def as_plant(data):
    A, B1, B2, C1, C2, D11, D12, D21 = data
    B = np.hstack([B1, B2])
    C = np.vstack([C1, C2])
    D = np.block([[D11, D12], [D21, np.zeros((C2.shape[0], B2.shape[1]))]])
    return control.ss(A, B, C, D)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
# seed 1057: an unstable mode nearly uncontrollable and unobservable, optimum near 1e6 (the
# doubling of the initial guess stopped at 2^19 and no level was found)
@example(1057)
def test_central_controller_reaches_its_level(seed):
    data = random_regular(seed)
    sol = dgkf.optimal_level(data, 1.0)
    assert sol is not None
    level = 1.01 * sol.gamma
    at = dgkf.riccati_solutions(data, level)
    assert at is not None
    CL = closed_loop(data, dgkf.central_controller(data, at))
    assert np.max(np.linalg.eigvals(np.asarray(CL.A)).real) < 0
    nrm = hinf_norm(CL)[0]
    assert nrm <= level * (1 + 1e-6)
    # and no controller beats the optimum: the independent Hamiltonian bisection
    ref = riccati_optimum(as_plant(data), 1, 1)
    assert sol.gamma == pytest.approx(ref, rel=2e-4)


@pytest.mark.parametrize("a", [0.0, 1.0, 3.0])
def test_scalar_plant_closed_form(a):
    # x' = a x + w1 + u, z = [x; u], y = x + w2. Both Riccati equations reduce to
    # 2 a X + 1 - (1 - gamma^-2) X^2 = 0, so X = Y = (a + sqrt(a^2 + 1 - gamma^-2)) /
    # (1 - gamma^-2), and gamma_opt solves X(gamma) = gamma (rho(X Y) = gamma^2);
    # for a = 0 that is gamma_opt = sqrt(2).
    from scipy.optimize import brentq

    data = (
        np.array([[a]]),
        np.array([[1.0, 0.0]]),
        np.array([[1.0]]),
        np.array([[1.0], [0.0]]),
        np.array([[1.0]]),
        np.zeros((2, 2)),
        np.array([[0.0], [1.0]]),
        np.array([[0.0, 1.0]]),
    )

    def gap(g):
        q = 1.0 - g**-2
        return (a + math.sqrt(a * a + q)) / q - g

    expected = brentq(gap, 1.0 + 1e-9, 100.0, xtol=1e-14)
    if a == 0.0:
        assert expected == pytest.approx(math.sqrt(2.0), rel=1e-12)
    sol = dgkf.optimal_level(data, 1.0, rtol=1e-9)
    assert sol.gamma == pytest.approx(expected, rel=1e-6)
    CL = closed_loop(data, dgkf.central_controller(data, dgkf.riccati_solutions(data, 1.001 * expected)))
    assert hinf_norm(CL)[0] <= 1.001 * expected


def test_newton_refinement_lowers_the_residual():
    # cheap-control Riccati equation (R = eps^2): the extended-pencil solution alone
    # has a large relative residual; the refined one is accepted
    case = modal_plant(83)
    A = np.asarray(case.P.A, float)
    B = np.asarray(case.P.B, float)[:, 1:]
    C = np.asarray(case.P.C, float)[:1]
    w0 = float(np.sqrt(np.prod(np.abs(np.linalg.eigvals(A))[[0, -1]])))
    A = A / w0
    B = B / np.linalg.norm(B) / w0
    C = C / np.linalg.norm(C)
    R = np.array([[1e-16]])
    S = np.zeros((A.shape[0], 1))
    Q = C.T @ C
    X0 = sla.solve_continuous_are(A, B, Q, R, s=S)
    rel0 = dgkf._residual(A, B, Q, R, S, X0)[2]
    assert rel0 > 1e-6  # the unrefined solution would be rejected
    X = dgkf._care(A, B, Q, R, S)
    assert X is not None
    rel = dgkf._residual(A, B, Q, R, S, X)[2]
    assert rel <= 1e-6


def test_regularisation_keeps_the_closed_loop_as_a_sub_block():
    data = random_regular(3)
    A, B1, B2, C1, C2, D11, D12, D21 = data
    reg = dgkf.regularize(data, 1e-3, True, True)
    assert reg[1].shape[1] == B1.shape[1] + 1 and reg[3].shape[0] == C1.shape[0] + 1
    sol = dgkf.optimal_level(reg, 1.0)
    K = dgkf.central_controller(reg, dgkf.riccati_solutions(reg, 1.02 * sol.gamma))
    full = closed_loop(reg, K)
    sub = closed_loop(data, K)
    w = np.logspace(-2, 2, 9)
    np.testing.assert_allclose(
        full(1j * w)[: C1.shape[0], : B1.shape[1]], sub(1j * w), rtol=1e-9, atol=1e-12
    )
    assert hinf_norm(sub)[0] <= hinf_norm(full)[0] * (1 + 1e-9)


def test_infeasible_level_returns_none():
    data = random_regular(5)
    sol = dgkf.optimal_level(data, 1.0)
    assert dgkf.riccati_solutions(data, 0.9 * sol.gamma) is None


def test_central_controller_refuses_d11():
    data = list(random_regular(5))
    sol = dgkf.optimal_level(tuple(data), 1.0)
    data[5] = np.ones_like(data[5])
    with pytest.raises(ValueError, match="D11 = 0"):
        dgkf.central_controller(tuple(data), sol)
