"""The stability boundary in the damping of the higher modes (piezofgm.studies.stability).

Expected values come from the Routh-Hurwitz criterion of a two-mode plant
under a static output feedback, whose characteristic polynomial is expanded
by hand here (not from the library's eigenvalues).
"""

import control
import numpy as np
import pytest
from numpy.polynomial import polynomial as P

from piezofgm.beam.modal import ModalData, ModalResult
from piezofgm.studies.stability import (RATIO_HIGH, RATIO_LOW, closed_loop_stable, critical_ratio,
                                        stability_boundary)

# Two modes, mode 1 kept (damping ZETA1), mode 2 the "higher" mode; sensor and
# actuator not collocated (b = (1, 1), c = (1, -1)), V = k v_s (positive feedback):
# eta'' + D eta' + (diag(w^2) - k b c^T) eta = 0.
W = np.array([1.0, 2.0])
ZETA1 = 0.05
B = np.array([1.0, 1.0])
C = np.array([1.0, -1.0])


def _modal(zeta2=0.01):
    return ModalResult(omega=W, zeta=[ZETA1, zeta2], b_actuator=B, b_force=[0.0, 0.0], c_output=[1.0, 0.0],
                       c_sensor=C, n=2.0, piezo=True)


def _hurwitz(k):
    """Routh-Hurwitz conditions of the quartic as polynomials in d2 = 2 zeta2 w2 (coefficients low first)."""
    Ks = np.diag(W**2) - k * np.outer(B, C)
    d1 = 2 * ZETA1 * W[0]
    a3 = np.array([d1, 1.0])
    a2 = np.array([Ks[0, 0] + Ks[1, 1], d1])
    a1 = np.array([d1 * Ks[1, 1], Ks[0, 0]])
    a0 = np.array([Ks[0, 0] * Ks[1, 1] - Ks[0, 1] * Ks[1, 0]])
    delta3 = P.polysub(P.polysub(P.polymul(P.polymul(a3, a2), a1), P.polymul(a1, a1)),
                       P.polymul(P.polymul(a3, a3), a0))
    delta2 = P.polysub(P.polymul(a3, a2), a1)
    return (a3, a2, a1, a0), delta2, delta3


def _routh_stable(k, zeta2):
    d2 = 2 * zeta2 * W[1]
    coeffs, delta2, delta3 = _hurwitz(k)
    return all(P.polyval(d2, c) > 0 for c in (*coeffs, delta2, delta3))


def _routh_critical(k):
    """Largest positive root of the Hurwitz determinant in zeta2 (the stability boundary)."""
    _, _, delta3 = _hurwitz(k)
    roots = [r.real / (2 * W[1]) for r in P.polyroots(delta3) if abs(r.imag) < 1e-12 and r.real > 0]
    return max(roots)


def _routh_lowest_boundary(k):
    """The smallest positive real root of the Hurwitz determinant in zeta2."""
    _, _, delta3 = _hurwitz(k)
    return min(r.real / (2 * W[1]) for r in P.polyroots(delta3) if abs(r.imag) < 1e-12 and r.real > 0)


@pytest.mark.parametrize("k", [0.2, 0.3, 0.5, 0.7])
def test_critical_ratio_matches_routh_hurwitz(k):
    zc = _routh_critical(k)
    assert RATIO_LOW < zc < RATIO_HIGH
    assert not _routh_stable(k, 0.9 * zc) and _routh_stable(k, 1.1 * zc)
    K = control.ss([], [], [], [[k]])
    ds = stability_boundary(_modal(), K, K, modes=1, effort_weight=1e-8)
    got = float(ds.critical_damping_ratio.sel(controller="robust"))
    assert got == pytest.approx(zc, rel=2e-3)
    assert int(ds.stable_at_low.sel(controller="robust")) == 0
    assert int(ds.stable_at_high.sel(controller="robust")) == 1
    assert int(ds.monotone.sel(controller="robust")) == 1
    assert float(ds.bracket_low.sel(controller="robust")) <= zc <= float(ds.bracket_high.sel(controller="robust"))


@pytest.mark.parametrize("zeta2", [1e-4, 1e-2, 0.2, 0.9])
def test_closed_loop_stable_agrees_with_routh(zeta2):
    for k in (0.3, 0.5, 0.8, 1.2):
        K = control.ss([], [], [], [[k]])
        assert closed_loop_stable(_modal(), K, zeta2, 1) == _routh_stable(k, zeta2)


def test_unstable_again_at_high_damping():
    # k = 0.8: Routh-Hurwitz gives a stable interval of zeta2 that ends below 1 (unstable again up to 6.4)
    k = 0.8
    z1, z2 = _routh_lowest_boundary(k), _routh_critical(k)
    assert z2 > RATIO_HIGH and _routh_stable(k, 10 * z1) and not _routh_stable(k, RATIO_HIGH)
    K = control.ss([], [], [], [[k]])
    ds = stability_boundary(_modal(), K, K, modes=1, effort_weight=1e-8)
    assert np.isnan(float(ds.critical_damping_ratio.sel(controller="robust")))
    assert int(ds.stable_at_high.sel(controller="robust")) == 0 and int(ds.monotone.sel(controller="robust")) == 0


def test_kept_modes_keep_their_damping():
    # with mode 1 undamped and kept, no ratio of mode 2 stabilises the open loop: unstable at the top
    d = ModalResult(omega=W, zeta=[0.0, 0.01], b_actuator=B, b_force=[0.0, 0.0], c_output=[1.0, 0.0],
                    c_sensor=C, n=2.0, piezo=True)
    K0 = control.ss([], [], [], [[0.0]])
    ds = stability_boundary(d, K0, K0, modes=1, effort_weight=1e-8)
    assert np.isnan(float(ds.critical_damping_ratio.sel(controller="nominal")))
    assert int(ds.stable_at_high.sel(controller="nominal")) == 0
    # a damped open loop is stable down to 0+: boundary 0
    ds = stability_boundary(_modal(), K0, K0, modes=1, effort_weight=1e-8)
    assert float(ds.critical_damping_ratio.sel(controller="nominal")) == 0.0
    assert int(ds.stable_at_low.sel(controller="nominal")) == 1


def test_critical_ratio_bisection_and_edges():
    r = critical_ratio(lambda z: z > 0.0123, rtol=1e-6)
    assert r["critical"] == pytest.approx(0.0123, rel=1e-6) and r["bracket_low"] <= 0.0123 <= r["bracket_high"]
    assert critical_ratio(lambda z: True)["critical"] == 0.0
    assert np.isnan(critical_ratio(lambda z: False)["critical"])
    # stable on an interval inside the bracket, then unstable again: not monotone, NaN
    r = critical_ratio(lambda z: 1e-3 < z < 0.5)
    assert np.isnan(r["critical"]) and not r["monotone"]
    # stable at low ratios, unstable between, stable above: the upper boundary, flagged
    r = critical_ratio(lambda z: z < 1e-4 or z > 0.05)
    assert r["critical"] == pytest.approx(0.05, rel=2e-3) and not r["monotone"] and r["stable_low"]
    with pytest.raises(ValueError):
        critical_ratio(lambda z: True, low=0.0)


def test_no_higher_mode_is_refused():
    K0 = control.ss([], [], [], [[0.0]])
    with pytest.raises(ValueError, match="stage stability, n = 2: reduction.modes = 2"):
        stability_boundary(_modal(), K0, K0, modes=2, effort_weight=1e-8)
