"""Tests of piezofgm.fe against closed-form beam theory.

Sources of the expected values (each test names its own):
- Euler-Bernoulli cantilever roots beta_i L = 1.875104, 4.694091, 7.854757 of
  cos(bL) cosh(bL) = -1; clamped-clamped 4.730041, 7.853205, 10.995608 of
  cos(bL) cosh(bL) = 1; simply supported beta_i L = i pi (e.g. Blevins,
  Formulas for Natural Frequency and Mode Shape, Table 8-1).
- Timoshenko cantilever: the exact solution of the Timoshenko equations,
  written below from the differential equations and solved with a root
  finder, independently of the finite elements.
- Axial modes of a fixed-free rod: f_k = (2k - 1)/(4 L) sqrt(EA / rho A).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import brentq

from piezofgm.beam import fe
from piezofgm.beam.materials import Constituent, fgm_section, layer_section
from piezofgm.beam.modal import solve_modes
from piezofgm.config import schema

ALU = Constituent(E=70.0e9, rho=2700.0, nu=0.3)
TOP = Constituent(E=151.0e9, rho=3000.0, nu=0.3)
BOTTOM = Constituent(E=70.0e9, rho=2707.0, nu=0.3)
PZT = Constituent(E=2.0e9, rho=1800.0, nu=0.3)

EBT_CANTILEVER = (1.875104, 4.694091, 7.854757)
EBT_CLAMPED = (4.730041, 7.853205, 10.995608)


def frequencies(section, L, elements, theory, h, boundary="clamped-free", **kw):
    """Flexural and axial circular frequencies of an FE model (classification by axial energy)."""
    m = fe.assemble(section, L, elements, theory, thickness=h, **kw)
    f = m.free_dofs(boundary)
    K, M = m.K[np.ix_(f, f)], m.M[np.ix_(f, f)]
    w2, v = solve_modes(K, M)
    um = m.dof_mask("u0")[f]
    share = np.einsum("ik,ij,jk->k", v[um], M[np.ix_(um, um)], v[um])
    w = np.sqrt(w2)
    return w[share <= 0.5], w[share > 0.5]


def homogeneous(h=1.0, b=1.0, modulus="uniaxial"):
    return fgm_section(ALU, ALU, 0.0, h, b, modulus)


def timoshenko_cantilever(E, G, rho, ks, b, h, L, count=3):
    """Exact Timoshenko-beam cantilever frequencies (rad/s), below the cut-off.

    Equations (psi: section rotation, w: deflection):
        EI psi'' + ks G A (w' - psi) + rho I w^2 psi = 0
        ks G A (w'' - psi') + rho A w^2 w = 0
    With k = rho A w^2 / (ks G A), w = C1 cosh(ax) + C2 sinh(ax) + C3 cos(bx) + C4 sin(bx),
    where a^2 and -b^2 are the roots of
        EI ksGA l^4 + (ksGA rho I + EI rho A) w^2 l^2 + rho A w^2 (rho I w^2 - ksGA) = 0,
    and psi' = w'' + k w. Clamped at 0 (w = psi = 0), free at L (psi' = 0, w' - psi = 0).
    The frequencies are the zeros of the 4x4 determinant, bracketed by sign changes.
    """
    A, I = b * h, b * h**3 / 12
    kga, ei = ks * G * A, E * I

    def det(w):
        c4, c2, c0 = ei * kga, (kga * rho * I + ei * rho * A) * w**2, rho * A * w**2 * (rho * I * w**2 - kga)
        disc = np.sqrt(c2**2 - 4 * c4 * c0)
        a = np.sqrt((-c2 + disc) / (2 * c4))
        bb = np.sqrt((c2 + disc) / (2 * c4))
        k = rho * A * w**2 / kga
        ca, sa, cb, sb = np.cosh(a * L), np.sinh(a * L), np.cos(bb * L), np.sin(bb * L)
        mat = np.array([
            [1.0, 0.0, 1.0, 0.0],                                           # w(0)
            [0.0, (a**2 + k) / a, 0.0, -(k - bb**2) / bb],                  # psi(0)
            [(a**2 + k) * ca, (a**2 + k) * sa, (k - bb**2) * cb, (k - bb**2) * sb],  # psi'(L)
            [-k / a * sa, -k / a * ca, -k / bb * sb, k / bb * cb],          # w'(L) - psi(L)
        ])
        # scale each column by its largest entry so the sign test is well conditioned
        return np.linalg.det(mat / np.abs(mat).max(axis=0))

    cutoff = np.sqrt(kga / (rho * I))
    grid = np.linspace(1e-6 * cutoff, 0.999 * cutoff, 20000)
    vals = np.array([det(w) for w in grid])
    roots = []
    for i in np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:])):
        r = brentq(det, grid[i], grid[i + 1], xtol=1e-12 * cutoff)
        if abs(det(r)) < 1e-6:  # a true zero, not a pole-like jump
            roots.append(r)
        if len(roots) == count:
            break
    return np.array(roots)


# ---------------------------------------------------------------- element matrices

@given(
    theory=st.sampled_from(fe.THEORIES),
    n=st.floats(0.0, 100.0),
    le=st.floats(0.05, 10.0),
    piezo=st.booleans(),
)
@settings(max_examples=40, deadline=None)
def test_element_matrices_symmetric_and_semidefinite(theory, n, le, piezo):
    h = 0.4
    s = fgm_section(TOP, BOTTOM, n, h, 0.8)
    if piezo:
        s = s + layer_section(PZT, h / 2, h / 2 + 0.01, 0.8) + layer_section(PZT, -h / 2 - 0.01, -h / 2, 0.8)
    K, M = fe.element_matrices(s, le, theory, c1=fe.theory_c1(theory, h))
    np.testing.assert_array_equal(K, K.T)
    np.testing.assert_array_equal(M, M.T)
    ek, em = np.linalg.eigvalsh(K), np.linalg.eigvalsh(M)
    assert ek.min() >= -1e-9 * ek.max()
    assert em.min() > 0  # consistent mass is positive definite


@pytest.mark.parametrize("theory", fe.THEORIES)
def test_free_free_has_exactly_three_rigid_body_modes(theory):
    # axial translation, transverse translation, rigid rotation: K r = 0 for each,
    # and the null space of K has dimension 3 (no spurious mechanism)
    h, L = 0.4, 20.0
    s = fgm_section(TOP, BOTTOM, 2.0, h, 0.8) + layer_section(PZT, h / 2, h / 2 + 0.01, 0.8)
    m = fe.assemble(s, L, 6, theory, thickness=h)
    ev = np.linalg.eigvalsh(m.K)
    assert np.sum(ev < 1e-10 * ev.max()) == 3
    x = m.nodes
    rigid = []
    r = np.zeros(m.ndof); r[m.dof_mask("u0")] = 1.0; rigid.append(r)
    r = np.zeros(m.ndof); r[m.dof_mask("w0")] = 1.0; rigid.append(r)
    r = np.zeros(m.ndof); r[m.dof_mask("w0")] = x; r[m.dof_mask("dw0")] = 1.0
    if theory != "ebt":
        r[m.dof_mask("phi")] = -1.0
    rigid.append(r)
    for r in rigid:
        assert np.linalg.norm(m.K @ r) <= 1e-10 * np.abs(m.K).max() * np.linalg.norm(r)


def test_boundary_conditions_hold_the_documented_dofs():
    s = homogeneous()
    m = fe.assemble(s, 10.0, 4, "tsdt", thickness=1.0)
    assert m.constrained_dofs("clamped-free").tolist() == [0, 1, 2, 3]
    assert m.constrained_dofs("clamped-clamped").tolist() == [0, 1, 2, 3, 16, 17, 18, 19]
    # pinned-roller: w = 0 at both ends, u0 = 0 at x = 0 only
    assert m.constrained_dofs("simply-supported").tolist() == [m.dof(0, "u0"), m.dof(0, "w0"), m.dof(4, "w0")]
    assert m.constrained_dofs("free-free").size == 0
    # FSDT clamp: u0 = w0 = phi = 0 make u = u0 + z phi vanish; w0' stays free
    mf = fe.assemble(s, 10.0, 4, "fsdt")
    assert mf.constrained_dofs("clamped-free").tolist() == [0, 1, 3]
    me = fe.assemble(s, 10.0, 4, "ebt")
    assert me.constrained_dofs("clamped-free").tolist() == [0, 1, 2]
    with pytest.raises(ValueError, match="boundary must be one of"):
        m.constrained_dofs("pinned")


# ---------------------------------------------------------------- Euler-Bernoulli

def ebt_reference(beta_l, L, h=1.0, b=1.0):
    EI, rhoA = ALU.E * b * h**3 / 12, ALU.rho * b * h
    return np.asarray(beta_l) ** 2 / L**2 * np.sqrt(EI / rhoA)


@pytest.mark.parametrize(
    "boundary, beta_l",
    [
        ("clamped-free", EBT_CANTILEVER),
        ("clamped-clamped", EBT_CLAMPED),
        ("simply-supported", (np.pi, 2 * np.pi, 3 * np.pi)),
    ],
)
def test_ebt_matches_closed_form_without_rotary_inertia(boundary, beta_l):
    # Blevins Table 8-1 (see module docstring); 0.05 % with a fine mesh
    L = 50.0
    w, _ = frequencies(homogeneous(), L, 60, "ebt", 1.0, boundary, rotary_inertia=False)
    np.testing.assert_allclose(w[:3], ebt_reference(beta_l, L), rtol=5e-4)


def test_simply_supported_axial_modes_reported_separately():
    # pinned-roller: u0 held at x = 0 only -> fixed-free rod, f_k = (2k-1)/(4L) sqrt(E/rho)
    L = 10.0
    flex, axial = frequencies(homogeneous(), L, 60, "tsdt", 1.0, "simply-supported")
    rod = (2 * np.arange(1, 3) - 1) * np.pi / (2 * L) * np.sqrt(ALU.E / ALU.rho)
    np.testing.assert_allclose(axial[:2], rod, rtol=1e-3)
    assert not np.any(np.isclose(flex[:, None], rod[None, :], rtol=1e-3))


def test_ebt_rotary_inertia_lowers_frequencies():
    # Rayleigh beam: rotary inertia lowers each frequency, by about
    # (1/2) (beta r)^2 with r^2 = I/A = h^2/12 (first-order Rayleigh correction,
    # exact for simply-supported: w^2 = w_EB^2 / (1 + (i pi r / L)^2))
    L, h = 20.0, 1.0
    w0, _ = frequencies(homogeneous(h), L, 60, "ebt", h, "simply-supported", rotary_inertia=False)
    w1, _ = frequencies(homogeneous(h), L, 60, "ebt", h, "simply-supported", rotary_inertia=True)
    i = np.arange(1, 4)
    expected = 1.0 / np.sqrt(1.0 + (i * np.pi / L) ** 2 * h**2 / 12)
    np.testing.assert_allclose(w1[:3] / w0[:3], expected, rtol=2e-5)


# ---------------------------------------------------------------- Timoshenko / TSDT

@pytest.mark.parametrize("slenderness", [10.0, 5.0])
def test_fsdt_matches_exact_timoshenko_cantilever(slenderness):
    h, b = 1.0, 1.0
    L = slenderness * h
    ks = 5.0 / 6.0
    G = ALU.E / (2 * (1 + ALU.nu))
    exact = timoshenko_cantilever(ALU.E, G, ALU.rho, ks, b, h, L)
    assert exact.size == 3
    w, _ = frequencies(homogeneous(h, b), L, 80, "fsdt", h, shear_correction=ks)
    np.testing.assert_allclose(w[:3], exact, rtol=1e-3)


def test_tsdt_agrees_with_fsdt_for_a_slender_beam():
    # L/h = 50: shear deformation is negligible, the two theories agree within 0.5 %
    h, L = 1.0, 50.0
    wt, _ = frequencies(homogeneous(h), L, 60, "tsdt", h)
    wf, _ = frequencies(homogeneous(h), L, 60, "fsdt", h)
    np.testing.assert_allclose(wt[:3], wf[:3], rtol=5e-3)


def test_tsdt_shows_the_timoshenko_shear_effect_for_a_thick_beam():
    # L/h = 5: the shear effect predicted by the exact Timoshenko solution
    # (ks = 5/6) lowers f_i relative to the Rayleigh beam (EBT with rotary
    # inertia) by several percent, growing with the mode number. TSDT needs no
    # shear factor; its parabolic shear strain is known to give nearly the
    # ks = 5/6 result (Reddy, Mechanics of Laminated Composite Plates and Shells,
    # Ch. 11): each mode's shear reduction agrees with the exact Timoshenko one
    # within 10 % of the reduction, and the frequencies within 1 %.
    h, b, L = 1.0, 1.0, 5.0
    G = ALU.E / (2 * (1 + ALU.nu))
    exact = timoshenko_cantilever(ALU.E, G, ALU.rho, 5.0 / 6.0, b, h, L)
    wr, _ = frequencies(homogeneous(h, b), L, 80, "ebt", h, rotary_inertia=True)
    wt, _ = frequencies(homogeneous(h, b), L, 80, "tsdt", h)
    shear_exact = 1.0 - exact / wr[:3]
    shear_tsdt = 1.0 - wt[:3] / wr[:3]
    assert np.all(shear_exact > 0.02) and np.all(np.diff(shear_exact) > 0)
    np.testing.assert_allclose(shear_tsdt, shear_exact, rtol=0.1)
    np.testing.assert_allclose(wt[:3], exact, rtol=1e-2)


# ---------------------------------------------------------------- FGM and convergence

@pytest.mark.parametrize("n", [0.5, 1.0, 2.0, 5.0, 10.0])
def test_fgm_ebt_frequency_ratios_follow_neutral_axis_stiffness(n):
    # EBT without rotary inertia, L/h = 50. With the axial inertia of u0 neglected
    # the axial force vanishes (free end), u0' = (B/A) w0'' and the beam is a
    # homogeneous EB beam of stiffness D - B^2/A and mass I0: f_i ~ sqrt((D - B^2/A)/I0)
    # exactly. The u0 inertia kept in the FE model perturbs this only by
    # O((w_flex/w_axial)^2 B^2/(A D)) < 1e-4.
    h, b = 0.4, 0.8
    L = 50 * h
    s0 = fgm_section(TOP, BOTTOM, 0.0, h, b)
    sn = fgm_section(TOP, BOTTOM, n, h, b)
    w0, _ = frequencies(s0, L, 40, "ebt", h, rotary_inertia=False)
    wn, _ = frequencies(sn, L, 40, "ebt", h, rotary_inertia=False)
    # section constants by direct quadrature of the power law (independent of materials.py)
    def ratio(n):
        Q = lambda z: ((TOP.E - BOTTOM.E) * (z / h + 0.5) ** n + BOTTOM.E) / (1 - 0.3**2)
        rho = lambda z: (TOP.rho - BOTTOM.rho) * (z / h + 0.5) ** n + BOTTOM.rho
        A, B, D = (quad(lambda z: b * Q(z) * z**k, -h / 2, h / 2, epsrel=1e-10,
                        epsabs=1e-12 * b * TOP.E * h ** (k + 1), limit=200)[0] for k in (0, 1, 2))
        I0 = quad(lambda z: b * rho(z), -h / 2, h / 2, epsrel=1e-10)[0]
        return np.sqrt((D - B**2 / A) / I0)

    expected = ratio(n) / ratio(0.0)
    np.testing.assert_allclose(wn[:3] / w0[:3], expected, rtol=1e-3)


@pytest.mark.parametrize("boundary", schema()["properties"]["beam"]["properties"]["boundary"]["enum"])
@pytest.mark.parametrize("theory", ["tsdt", "ebt"])
def test_mesh_convergence_is_monotone(theory, boundary):
    # conforming elements + consistent mass on nested meshes: Rayleigh-Ritz upper
    # bounds that decrease monotonically with refinement (for any kinematic
    # supports: each boundary the configuration offers); the increments shrink
    h = 0.4
    s = fgm_section(TOP, BOTTOM, 2.0, h, 0.8, "plane_stress")
    s = s + layer_section(PZT, h / 2, h / 2 + 0.01, 0.8) + layer_section(PZT, -h / 2 - 0.01, -h / 2, 0.8)
    # two elements leave a beam held at both ends one free node: too few modes to follow
    meshes = [2, 4, 8, 16, 32, 64] if boundary == "clamped-free" else [4, 8, 16, 32, 64]
    f = np.array([frequencies(s, 20.0, ne, theory, h, boundary)[0][:3] for ne in meshes])
    d = np.diff(f, axis=0)
    assert np.all(d < 0), f
    assert np.all(np.abs(d[1:]) < np.abs(d[:-1])), f


def test_bad_arguments_are_named():
    s = homogeneous()
    with pytest.raises(ValueError, match="elements must be an integer"):
        fe.assemble(s, 1.0, 0, "tsdt", thickness=1.0)
    with pytest.raises(ValueError, match="theory must be one of"):
        fe.assemble(s, 1.0, 2, "zigzag", thickness=1.0)
    with pytest.raises(ValueError, match="TSDT needs c1"):
        fe.assemble(s, 1.0, 2, "tsdt")
    m = fe.assemble(s, 1.0, 2, "ebt")
    with pytest.raises(ValueError, match="outside the beam"):
        m.field_row(1.5)
    with pytest.raises(ValueError, match="not 'phi'"):
        m.dof(0, "phi")
