"""Proofs that no robust controller exists, and the outcomes of a synthesis without one.

Expected values are closed forms: with a measurement blind to the
uncertainty inputs and a control that does not reach its outputs, the loop
``w_delta -> z_delta`` is the plant's own ``P11`` whatever the controller, so
Parrott's bound is ``||P11(jw)||``; with per-block multipliers the scaled
norm ``||D^1/2 M D^-1/2||`` of a constant ``M`` is never below its spectral
radius, and reaches it for an off-diagonal ``2 x 2`` ``M`` (``D = diag(1,
|m12 / m21|)`` gives ``sqrt(|m12 m21|)``).
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from piezofgm.models.uncertainty import UncertaintyBlock
from piezofgm.synthesis import SynthesisError, robust_hinfsyn_lmi
from piezofgm.synthesis.checks import OUTCOMES
from piezofgm.synthesis.obstruction import frequency_response_blocks, multiplier_obstruction


def static_uncertainty_plant(m11):
    """``z = M w`` beside ``x' = -x + f + u``, ``y = x``, ``z_V = 0.1 u``, ``v = x + 0.1 n``.

    Inputs ``[w1, w2, f, n, u]``, outputs ``[z1, z2, y, z_V, v]``: the
    uncertainty loop is ``M`` for every controller.
    """
    M = np.asarray(m11, float)
    A = np.array([[-1.0]])
    B = np.array([[0.0, 0.0, 1.0, 0.0, 1.0]])
    C = np.array([[0.0], [0.0], [1.0], [0.0], [1.0]])
    D = np.zeros((5, 5))
    D[:2, :2] = M
    D[3, 4] = 0.1
    D[4, 3] = 0.1
    return control.ss(A, B, C, D)


def blind_plant(c):
    """``x' = -x + w + f``, ``z = c x``, ``y = x``, measurement ``v = f``: ``z / w = c / (s + 1)``."""
    return control.ss([[-1.0]], [[1.0, 1.0, 0.0]], [[c], [1.0], [0.0]],
                      [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def arrays(P):
    return tuple(np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))


REAL2 = [UncertaintyBlock("real", 1), UncertaintyBlock("real", 1)]


@pytest.mark.parametrize("w", [0.01, 0.5, 3.0])
def test_scalar_bound_of_a_blind_loop_is_its_open_loop_gain(w):
    ob = multiplier_obstruction(*arrays(blind_plant(2.0)), [1], 1, 1, "scalar", omegas=np.array([w]))
    expected = 2.0 / abs(1j * w + 1)
    if expected < 1:
        assert ob is None
    else:
        assert ob.value == pytest.approx(expected, rel=1e-12) and ob.omega == w


def test_a_control_that_acts_on_the_uncertainty_leaves_no_proof():
    # z = 2 x, x' = -x + w + u, v = x: high gain makes |z/w| as small as one likes
    P = control.ss([[-1.0]], [[1.0, 1.0, 1.0]], [[2.0], [1.0], [1.0]], np.zeros((3, 3)))
    assert multiplier_obstruction(*arrays(P), [1], 1, 1, "scalar") is None


def test_frequency_response_blocks_are_the_plants():
    P = blind_plant(2.0)
    P11, P12, P21 = frequency_response_blocks(*arrays(P), 1, 1, 1, 2.0)
    G = control.evalfr(P, 2j)
    assert P11[0, 0] == pytest.approx(G[0, 0]) and P12[0, 0] == pytest.approx(G[0, 2])
    assert P21[0, 0] == pytest.approx(G[2, 0])


def test_per_block_multipliers_remove_an_obstruction_of_the_scalar_one():
    # ||M|| = 4, spectral radius sqrt(4 * 0.1) = 0.63: only per-block scalings pass
    P = static_uncertainty_plant([[0.0, 4.0], [0.1, 0.0]])
    ob = multiplier_obstruction(*arrays(P), [1, 1], 1, 1, "scalar")
    assert ob is not None and ob.value == pytest.approx(4.0, rel=1e-9)
    assert multiplier_obstruction(*arrays(P), [1, 1], 1, 1, "per_block") is None
    with pytest.raises(SynthesisError) as exc:
        robust_hinfsyn_lmi(P, 1, 1, REAL2, multiplier="scalar")
    assert exc.value.outcome == "infeasible" and exc.value.certificate["value"] == pytest.approx(4.0)
    K, CL, alpha, info = robust_hinfsyn_lmi(P, 1, 1, REAL2, multiplier="per_block")
    assert info["verification"]["robustly_stable"]
    # the scalar fallbacks were proven useless, so not tried
    assert info["scalar_obstruction"]["value"] == pytest.approx(4.0)
    assert all(t["multiplier"] == "per_block" for t in info["search_attempts"])


def test_a_spectral_radius_above_one_is_proven_infeasible_for_per_block_multipliers():
    # rho(M) = sqrt(4 * 0.5) = 1.41 > 1: no D > 0 scales M below one
    P = static_uncertainty_plant([[0.0, 4.0], [0.5, 0.0]])
    ob = multiplier_obstruction(*arrays(P), [1, 1], 1, 1, "per_block")
    assert ob is not None and ob.multiplier == "per_block" and ob.value > 0
    with pytest.raises(SynthesisError) as exc:
        robust_hinfsyn_lmi(P, 1, 1, REAL2, multiplier="per_block")
    assert exc.value.outcome == "infeasible"
    assert exc.value.certificate["multiplier"] == "per_block"
    assert "no controller and no per-block multipliers" in str(exc.value)


def test_the_proof_can_be_switched_off_and_the_searches_then_decide_nothing():
    with pytest.raises(SynthesisError) as exc:
        robust_hinfsyn_lmi(blind_plant(1.5), 1, 1, [UncertaintyBlock("real", 1)], certify_infeasibility=False)
    assert exc.value.outcome in OUTCOMES and exc.value.outcome != "infeasible"
    with pytest.raises(SynthesisError) as exc:
        robust_hinfsyn_lmi(blind_plant(1.5), 1, 1, [UncertaintyBlock("real", 1)])
    # sup_w 1.5 / |jw + 1| = 1.5 at w -> 0; the grid's lowest frequency is a tenth of the pole
    assert exc.value.outcome == "infeasible"
    assert exc.value.certificate["value"] == pytest.approx(1.5 / abs(0.1j + 1), rel=1e-9)


def test_synthesis_error_outcomes_are_checked():
    assert SynthesisError("x").outcome == "solver_failure"
    with pytest.raises(ValueError, match="outcome"):
        SynthesisError("x", outcome="maybe")
    with pytest.raises(ValueError, match="certificate"):
        SynthesisError("x", outcome="infeasible")
