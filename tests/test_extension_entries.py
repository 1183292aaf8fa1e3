"""Every value a schema enum offers has its entry in each code path that dispatches on it.

The extension guide (docs/extending.md) lists, for a boundary condition, a beam
theory and a damping model, the tables and functions a new value needs. This
file makes the list checkable: a value added to the schema without one of its
entries fails the test named after that enum here, with the table's name,
instead of a run crashing (a KeyError in the planning of the workflow) or
silently doing something else (Fig. 1 without supports, a theory treated as
another one).
"""

from __future__ import annotations

import numpy as np
import pytest

import piezofgm
from piezofgm.beam import fe
from piezofgm.beam.case import damping_of
from piezofgm.beam.materials import Constituent, fgm_section
from piezofgm.config import DAMPING_KEYS, DAMPING_RAYLEIGH, resolve_config, schema
from piezofgm.plotting.modal import SUPPORT_DRAWINGS, plot_beam_configuration
from piezofgm.studies import checks
from piezofgm.studies.checks import HELD_TRANSVERSE, flexural_mode_count, held_positions, pipeline_problems


def _enum(*path: str) -> list:
    node = schema()
    for key in path:
        node = node["properties"][key]
    return node["enum"]


BOUNDARIES = _enum("beam", "boundary")
THEORIES = _enum("beam", "theory")
DAMPING_METHODS = _enum("damping", "method")
MATERIAL_DAMPING = _enum("montecarlo", "material_damping")
DISTRIBUTIONS = _enum("montecarlo", "material", "distribution")

SECTION = fgm_section(Constituent(151e9, 3000.0, 0.3), Constituent(70e9, 2707.0, 0.3), 2.0, 0.4, 0.8,
                      "plane_stress")


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_every_boundary_has_its_entries(boundary):
    # beam.fe: its supports, and each support's held DOFs for every theory
    assert boundary in fe.BOUNDARY_ENDS, "beam.fe.BOUNDARY_ENDS"
    assert boundary in fe.BOUNDARIES
    for support in fe.BOUNDARY_ENDS[boundary]:
        assert support in fe.SUPPORTS, f"beam.fe.SUPPORTS ({support})"
        for theory in THEORIES:
            assert set(fe.support_dof_names(support, theory)) <= set(fe.dof_names(theory))
        # studies.checks and plotting.modal: one entry per kind of support
        assert support in HELD_TRANSVERSE, f"studies.checks.HELD_TRANSVERSE ({support})"
        assert support in SUPPORT_DRAWINGS, f"plotting.modal.SUPPORT_DRAWINGS ({support})"
    # the dispatching code runs: mode counts, the held ends, the checks, the FE model, Fig. 1
    assert flexural_mode_count(8, boundary) > 0
    held_positions(boundary)
    pipeline_problems(resolve_config({"beam": {"boundary": boundary},
                                      "loads": {"disturbance_position": 0.5, "output_position": 0.5}}))
    model = fe.assemble(SECTION, 20.0, 4, "tsdt", thickness=0.4)
    assert model.free_dofs(boundary).size < model.ndof  # an offered boundary holds something
    fig = plot_beam_configuration(20.0, 0.8, 0.4, 0.01, boundary, 10.0, 10.0)
    assert boundary in fig.axes[0].get_title()


@pytest.mark.parametrize("support", fe.SUPPORTS)
def test_every_kind_of_support_has_its_entries(support):
    for theory in THEORIES:
        fe.support_dof_names(support, theory)
    assert support in HELD_TRANSVERSE, "studies.checks.HELD_TRANSVERSE"
    assert support in checks._SUPPORT_WORDS, "studies.checks._SUPPORT_WORDS"
    assert support in SUPPORT_DRAWINGS, "plotting.modal.SUPPORT_DRAWINGS"
    # the count of held transverse unknowns is that of w0 and dw0 among the held DOFs of a
    # theory that carries both (EBT: the slope is a DOF; a clamp holds w0 and dw0/dx)
    held = set(fe.support_dof_names(support, "ebt"))
    assert HELD_TRANSVERSE[support] == len(held & {"w0", "dw0"})


@pytest.mark.parametrize("theory", THEORIES)
def test_every_theory_has_its_entries(theory):
    assert theory in fe.THEORIES, "beam.fe.THEORIES"
    for table in ("THEORY_DOFS", "CLAMPED_DOFS", "THIRD_ORDER", "SHEAR_MODEL"):
        assert theory in getattr(fe, table), f"beam.fe.{table}"
    rows = fe.field_rows(0.5, 1.0, theory)
    assert set(rows) == set(fe.FIELDS)
    K, M = fe.element_matrices(SECTION, 2.5, theory, c1=fe.theory_c1(theory, 0.4))
    assert np.allclose(K, K.T) and np.allclose(M, M.T)
    res = piezofgm.modal_analysis({"beam": {"theory": theory}}, 2.0, n_modes=2)
    assert np.all(res.frequencies_hz > 0)


@pytest.mark.parametrize("method", DAMPING_METHODS)
def test_every_damping_method_has_its_entries(method):
    assert method in DAMPING_KEYS, "config.DAMPING_KEYS"
    assert method in DAMPING_RAYLEIGH, "config.DAMPING_RAYLEIGH"
    keys = schema()["properties"]["damping"]["properties"]
    assert set(DAMPING_KEYS[method]) <= set(keys) - {"method"}
    cfg = resolve_config({"damping": {"method": method, "a": 1e-3, "b": 1e-3}})
    assert set(damping_of(cfg["damping"])) == {"method", *DAMPING_KEYS[method]}
    res = piezofgm.modal_analysis(cfg, 2.0, n_modes=3)
    assert np.all((res.zeta > 0) & (res.zeta < 1))
    assert np.isfinite(res.rayleigh_a) == DAMPING_RAYLEIGH[method]
    ds = res.to_dataset()
    assert ds["damping_ratio"].attrs["damping_method"] == method


@pytest.mark.parametrize("material_damping", MATERIAL_DAMPING)
@pytest.mark.parametrize("method", DAMPING_METHODS)
def test_every_damping_method_has_a_material_monte_carlo(method, material_damping):
    from piezofgm.robustness.montecarlo import material_models, sample_material_factors

    cfg = resolve_config({"damping": {"method": method, "a": 1e-3, "b": 1e-3}})
    spreads = {k: v for k, v in cfg["montecarlo"]["material"].items() if k != "distribution"}
    factors = sample_material_factors(np.random.default_rng(1), 2, spreads)
    batch = material_models(cfg, 2.0, factors, n_modes=2, damping=material_damping)
    assert np.all((batch.zeta > 0) & (batch.zeta < 1))


@pytest.mark.parametrize("distribution", DISTRIBUTIONS)
def test_every_material_distribution_has_a_sampler(distribution):
    from piezofgm.robustness.montecarlo import sample_material_factors

    spreads = {k: v for k, v in resolve_config()["montecarlo"]["material"].items() if k != "distribution"}
    factors = sample_material_factors(np.random.default_rng(2), 50, spreads, distribution)
    assert all(np.all(np.asarray(v) > 0) for v in factors.values())


# The axial modulus of each convention, by hand (nu = 0.3): a new convention needs its row here
# and its branch in beam.materials (which otherwise falls back to E).
MODULUS_BY_HAND = {"plane_stress": 70e9 / (1 - 0.3**2), "uniaxial": 70e9}


@pytest.mark.parametrize("modulus", _enum("beam", "modulus"))
def test_every_modulus_convention_has_its_entries(modulus):
    from piezofgm.beam.materials import MODULUS_CONVENTIONS

    assert modulus in MODULUS_CONVENTIONS, "beam.materials.MODULUS_CONVENTIONS"
    assert modulus in MODULUS_BY_HAND, "MODULUS_BY_HAND of this test"
    assert Constituent(70e9, 2707.0, 0.3).axial_modulus(modulus) == pytest.approx(MODULUS_BY_HAND[modulus])
    res = piezofgm.modal_analysis({"beam": {"modulus": modulus}}, 2.0, n_modes=1)
    assert res.frequencies_hz[0] > 0
