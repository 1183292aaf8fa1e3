"""Tests of the Hamiltonian (Bruinsma-Steinbuch) H-infinity norm."""

from __future__ import annotations

import control
import numpy as np
import pytest

from piezofgm.hinfnorm import hinf_norm, sigma_max_at


def _random_stable(seed, n=6, m=2, p=3):
    rng = np.random.default_rng(seed)
    sys = control.rss(n, p, m, strictly_proper=bool(seed % 2))
    scale_in = 10 ** rng.uniform(-8, 2, m)
    scale_out = 10 ** rng.uniform(-8, 2, p)
    A = np.asarray(sys.A)
    # make sure the system is strictly stable
    shift = max(0.0, np.max(np.linalg.eigvals(A).real)) + 0.05
    return control.ss(A - shift * np.eye(n), np.asarray(sys.B) * scale_in, scale_out[:, None] * np.asarray(sys.C),
                      scale_out[:, None] * np.asarray(sys.D) * scale_in)


def test_first_order_closed_form():
    # ||k / (s + a)||_inf = k / a, attained at w = 0
    norm, w = hinf_norm(control.ss([[-3.0]], [[1.0]], [[6.0]], [[0.0]]))
    assert norm == pytest.approx(2.0, rel=1e-6)
    assert w == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("zeta, wn, k", [(1e-3, 1e3, 1e-8), (0.05, 10.0, 1e2), (0.3, 1.0, 1.0)])
def test_second_order_resonance_closed_form(zeta, wn, k):
    # |k / (s^2 + 2 zeta wn s + wn^2)| peaks at w = wn sqrt(1 - 2 zeta^2) with
    # value k / (2 zeta sqrt(1 - zeta^2) wn^2) (zeta < 1/sqrt(2))
    sys = control.ss(control.tf([k], [1.0, 2 * zeta * wn, wn**2]))
    norm, w = hinf_norm(sys)
    assert norm == pytest.approx(k / (2 * zeta * np.sqrt(1 - zeta**2) * wn**2), rel=1e-6)
    assert w == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=1e-3)


@pytest.mark.parametrize("seed", range(6))
def test_against_dense_sweep(seed):
    sys = _random_stable(seed)
    A, B, C, D = (np.asarray(M) for M in (sys.A, sys.B, sys.C, sys.D))
    norm, wpk = hinf_norm(sys, rtol=1e-7)
    ev = np.abs(np.linalg.eigvals(A))
    w = np.concatenate([np.logspace(np.log10(ev.min()) - 3, np.log10(ev.max()) + 3, 1500), [0.0]])
    sweep = sigma_max_at(A, B, C, D, w)
    # no frequency exceeds the norm ...
    assert sweep.max() <= norm * (1 + 1e-6)
    # ... and the norm is attained (refined sweep around the reported peak)
    if np.isfinite(wpk):
        wl = np.linspace(wpk * 0.99, wpk * 1.01 + 1e-9, 501)
        assert sigma_max_at(A, B, C, D, wl).max() >= norm * (1 - 1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_against_control_norm(seed):
    pytest.importorskip("slycot")
    sys = _random_stable(seed + 10)
    assert hinf_norm(sys)[0] == pytest.approx(control.norm(sys, "inf"), rel=1e-5)


def test_static_gain_and_feedthrough_peak():
    D = np.array([[1.0, 2.0], [0.0, 1.0]])
    norm, _ = hinf_norm(control.ss([[-1.0]], [[1e-9, 0.0]], [[1e-9], [0.0]], D))
    assert norm == pytest.approx(np.linalg.norm(D, 2), rel=1e-6)


def test_unstable_raises():
    with pytest.raises(ValueError, match="not asymptotically stable"):
        hinf_norm(control.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]]))
    with pytest.raises(ValueError, match="not asymptotically stable"):
        hinf_norm(control.ss([[0.0, 1.0], [-1.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]]))


def test_argument_errors():
    with pytest.raises(TypeError, match="sys must be a control.StateSpace"):
        hinf_norm(control.tf([1], [1, 1]))
    with pytest.raises(ValueError, match="continuous-time"):
        hinf_norm(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1))
    with pytest.raises(ValueError, match="rtol"):
        hinf_norm(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), rtol=0.0)
