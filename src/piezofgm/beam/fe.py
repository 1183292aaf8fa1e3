"""Beam finite elements: Reddy third-order (TSDT), first-order (FSDT) and Euler-Bernoulli (EBT).

All three theories are special cases of one displacement field (paper Eq. 2),

.. math:: u(x, z, t) = u_0 + z\\,\\phi - c_1 z^3 (\\phi + w_0'), \\qquad w = w_0 ,

* **TSDT**: ``c1 = 4/(3 h^2)`` (``h`` the host thickness, as in the paper),
  ``phi`` independent; the shear strain ``gamma_xz = (1 - 3 c1 z^2)(phi + w0')``
  vanishes at ``z = +-h/2``; no shear correction factor. The same field
  extends through bonded layers (the thin piezo layers beyond ``+-h/2``).
* **FSDT** (Timoshenko): ``c1 = 0``, ``phi`` independent, shear stiffness
  ``k_s * int G dA``.
* **EBT**: ``c1 = 0`` and ``phi = -w0'`` (no shear strain); optionally
  without rotary inertia.

Element. Two nodes; TSDT and FSDT carry ``{u0, w0, dw0/dx, phi}`` per node
(``u0`` and ``phi`` linear, ``w0`` cubic Hermite); EBT carries
``{u0, w0, dw0/dx}``. The strains are

.. math:: \\varepsilon_{xx} = e_0 + z\\,k_1 + z^3 k_3, \\quad
          e_0 = u_0',\\ k_1 = \\phi',\\ k_3 = -c_1(\\phi' + w_0''),

and the element stiffness is

.. math:: K_e = \\int_0^{l_e} \\Big( [e_0, k_1, k_3]\\, \\mathbf{D}\\, [e_0, k_1, k_3]^T
          + A_s (\\phi + w_0')^2 \\Big) dx, \\quad
          \\mathbf{D} = \\begin{bmatrix} A & B & E \\\\ B & D & F \\\\ E & F & H \\end{bmatrix},

with ``A_s = As0 - 6 c1 As2 + 9 c1^2 As4`` (TSDT) or ``k_s As0`` (FSDT). The
consistent mass matrix comes from the kinetic energy of the full field,
``u = u0 + z phi + z^3 psi`` with ``psi = -c1 (phi + w0')``:

.. math:: M_e = \\int_0^{l_e} \\Big( [u_0, \\phi, \\psi]\\, \\mathbf{I}\\, [u_0, \\phi, \\psi]^T
          + I_0 w_0^2 \\Big) dx, \\quad
          \\mathbf{I} = \\begin{bmatrix} I_0 & I_1 & I_3 \\\\ I_1 & I_2 & I_4 \\\\ I_3 & I_4 & I_6 \\end{bmatrix}.

EBT without rotary inertia keeps only ``I0 (u0^2 + w0^2)``. The integrands
along x are polynomials of degree <= 6 (the cubic ``w0`` squared), so the
4-point Gauss-Legendre rule (exact to degree 7) integrates every term
exactly.

Boundary conditions are a support at each end (:data:`BOUNDARY_ENDS`),
and each support holds the DOFs of :func:`support_dof_names`: ``clamped``
holds the end so that the whole displacement field vanishes there (see
:func:`clamped_dof_names`: all four DOFs for TSDT, ``u0, w0, phi`` for FSDT,
``u0, w0, dw0/dx`` for EBT), ``pinned`` holds ``u0`` and ``w0`` (rotations
free), ``roller`` holds ``w0`` only, ``free`` holds nothing. So
``clamped-free`` is the cantilever clamped at x = 0, ``clamped-clamped`` is
clamped at both ends, ``simply-supported`` is pinned at x = 0 and on a roller
at x = L (``w0 = 0`` at both ends, ``u0 = 0`` at x = 0 only) and
``free-free`` holds nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from piezofgm.beam.materials import SectionProperties

THEORIES = ("tsdt", "fsdt", "ebt")
#: The support at each end ``(x = 0, x = L)`` of every boundary condition.
BOUNDARY_ENDS = {
    "clamped-free": ("clamped", "free"),
    "clamped-clamped": ("clamped", "clamped"),
    "simply-supported": ("pinned", "roller"),
    "free-free": ("free", "free"),
}
BOUNDARIES = tuple(BOUNDARY_ENDS)
#: The kinds of support of :data:`BOUNDARY_ENDS` (see :func:`support_dof_names`).
SUPPORTS = ("clamped", "pinned", "roller", "free")
FIELDS = ("u0", "du0", "w", "dw", "d2w", "phi", "dphi")

#: Gauss-Legendre points on [0, 1] (4 points: exact to degree 7).
_GP, _GW = np.polynomial.legendre.leggauss(4)
GAUSS_POINTS = 0.5 * (_GP + 1.0)
GAUSS_WEIGHTS = 0.5 * _GW


def _check_theory(theory: str) -> None:
    if theory not in THEORIES:
        raise ValueError(f"theory must be one of {THEORIES}, got {theory!r}")


def _entry(table: dict, theory: str, what: str):
    """``table[theory]``; a theory of :data:`THEORIES` without an entry is an error naming ``what``."""
    _check_theory(theory)
    if theory not in table:
        raise ValueError(f"{what} has no entry for theory {theory!r} (the extension guide, 'A beam theory', "
                         "lists every table a theory needs)")
    return table[theory]


#: Nodal DOFs of each theory, in their order within a node (EBT: ``phi = -dw0/dx``, no DOF).
THEORY_DOFS = {"tsdt": ("u0", "w0", "dw0", "phi"), "fsdt": ("u0", "w0", "dw0", "phi"),
               "ebt": ("u0", "w0", "dw0")}
#: DOFs a clamped end holds, per theory (see :func:`clamped_dof_names`).
CLAMPED_DOFS = {"tsdt": ("u0", "w0", "dw0", "phi"), "fsdt": ("u0", "w0", "phi"), "ebt": ("u0", "w0", "dw0")}
#: Whether the theory has the third-order term ``c1 = 4/(3 h^2)`` (else ``c1 = 0``).
THIRD_ORDER = {"tsdt": True, "fsdt": False, "ebt": False}
#: The transverse shear stiffness of each theory: ``third_order`` (``As0 - 6 c1 As2 + 9 c1^2 As4``),
#: ``corrected`` (``k_s As0``) or None (no shear strain).
SHEAR_MODEL = {"tsdt": "third_order", "fsdt": "corrected", "ebt": None}


def dof_names(theory: str) -> tuple[str, ...]:
    """Names of the nodal DOFs of ``theory`` in their order within a node (:data:`THEORY_DOFS`)."""
    return _entry(THEORY_DOFS, theory, "THEORY_DOFS")


def clamped_dof_names(theory: str) -> tuple[str, ...]:
    """DOFs a clamped end holds: those making ``u(z)`` and ``w`` vanish for every z.

    TSDT: ``u = u0 + z phi - c1 z^3 (phi + w0')`` vanishes for all z only if
    ``u0 = phi = w0' = 0`` (with ``w0 = 0``): all four DOFs. FSDT:
    ``u = u0 + z phi``; ``w0'`` is not part of the displacement field and stays
    free (the shear strain at a Timoshenko clamp is not zero). EBT:
    ``u0, w0, w0'``.
    """
    return _entry(CLAMPED_DOFS, theory, "CLAMPED_DOFS")


def support_dof_names(support: str, theory: str) -> tuple[str, ...]:
    """Nodal DOFs a support holds at its end.

    Parameters
    ----------
    support : str
        One of :data:`SUPPORTS`: ``clamped`` (:func:`clamped_dof_names`),
        ``pinned`` (``u0, w0``), ``roller`` (``w0``) or ``free`` (none).
    theory : str
        Beam theory (the DOFs of a clamp depend on it).

    Returns
    -------
    tuple of str
        Names of :func:`dof_names` held at that node.

    Examples
    --------
    >>> support_dof_names("pinned", "tsdt"), support_dof_names("clamped", "ebt")
    (('u0', 'w0'), ('u0', 'w0', 'dw0'))
    """
    if support not in SUPPORTS:
        raise ValueError(f"support must be one of {SUPPORTS}, got {support!r}")
    if support == "clamped":
        return clamped_dof_names(theory)
    _check_theory(theory)
    return {"pinned": ("u0", "w0"), "roller": ("w0",), "free": ()}[support]


def field_rows(xi, le: float, theory: str) -> dict[str, NDArray[np.float64]]:
    """Interpolation rows of the kinematic fields at points of an element.

    Parameters
    ----------
    xi : float or array_like, shape (p,)
        Local coordinate(s) in ``[0, 1]`` (``x = x_e + xi * le``).
    le : float
        Element length, m.
    theory : {"tsdt", "fsdt", "ebt"}
        Beam theory; EBT sets ``phi = -dw0/dx``.

    Returns
    -------
    dict
        For each name of :data:`FIELDS` (``u0, du0, w, dw, d2w, phi, dphi``)
        the row vector over the element DOFs (length 8, or 6 for EBT; shape
        (p, 8) or (p, 6) for an array ``xi``) whose dot product with the
        element DOF vector gives the field value.
    """
    _check_theory(theory)
    scalar = np.ndim(xi) == 0
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    one = np.ones_like(xi)
    nd = len(dof_names(theory))
    ne = 2 * nd
    iu = [0, nd]
    iw = [1, 2, nd + 1, nd + 2]
    lin = np.stack([1.0 - xi, xi], axis=-1)
    dlin = np.stack([-one, one], axis=-1) / le
    herm = np.stack([1 - 3 * xi**2 + 2 * xi**3, le * (xi - 2 * xi**2 + xi**3),
                     3 * xi**2 - 2 * xi**3, le * (-(xi**2) + xi**3)], axis=-1)
    dherm = np.stack([-6 * xi + 6 * xi**2, le * (1 - 4 * xi + 3 * xi**2),
                      6 * xi - 6 * xi**2, le * (-2 * xi + 3 * xi**2)], axis=-1) / le
    d2herm = np.stack([-6 + 12 * xi, le * (-4 + 6 * xi), 6 - 12 * xi,
                       le * (-2 + 6 * xi)], axis=-1) / le**2
    rows = {name: np.zeros((xi.size, ne)) for name in FIELDS}
    rows["u0"][:, iu] = lin
    rows["du0"][:, iu] = dlin
    rows["w"][:, iw] = herm
    rows["dw"][:, iw] = dherm
    rows["d2w"][:, iw] = d2herm
    if "phi" not in dof_names(theory):  # EBT: the rotation is the slope
        rows["phi"] = -rows["dw"]
        rows["dphi"] = -rows["d2w"]
    else:
        ip = [3, nd + 3]
        rows["phi"][:, ip] = lin
        rows["dphi"][:, ip] = dlin
    if scalar:
        return {k: v[0] for k, v in rows.items()}
    return rows


def element_strain_resultant(le: float, theory: str, c1: float, c0: float, c_1: float,
                             c_3: float) -> NDArray[np.float64]:
    """Element vector ``g_e`` with ``g_e . q_e = int_0^le (c0 e0 + c_1 k1 + c_3 k3) dx``.

    Parameters
    ----------
    le : float
        Element length, m.
    theory : str
        Beam theory.
    c1 : float
        Third-order coefficient (``k3 = -c1 (phi' + w0'')``).
    c0, c_1, c_3 : float
        Weights of ``e0``, ``k1`` and ``k3`` (a layer's thickness moments).

    Returns
    -------
    ndarray, shape (2 nd,)
        Over the element DOFs (both nodes, node by node). The integrand is
        a derivative, so only the end values of ``u0``, ``phi`` and
        ``dw0/dx`` carry weight; the Gauss rule is exact.

    Examples
    --------
    >>> element_strain_resultant(2.0, "ebt", 0.0, 1.0, 0.0, 0.0)  # int u0' dx = u0(le) - u0(0)
    array([-1.,  0.,  0.,  1.,  0.,  0.])
    """
    r = field_rows(GAUSS_POINTS, le, theory)
    k3 = -c1 * (r["dphi"] + r["d2w"])
    return le * GAUSS_WEIGHTS @ (c0 * r["du0"] + c_1 * r["dphi"] + c_3 * k3)


def theory_c1(theory: str, thickness: float) -> float:
    """Third-order coefficient: ``4/(3 h^2)`` for TSDT, 0 otherwise (:data:`THIRD_ORDER`)."""
    return 4.0 / (3.0 * thickness**2) if _entry(THIRD_ORDER, theory, "THIRD_ORDER") else 0.0


def shear_stiffness(section: SectionProperties, theory: str, c1: float,
                    shear_correction: float = 5.0 / 6.0) -> float:
    """Transverse shear stiffness ``A_s`` of the theory (0 for EBT), N."""
    model = _entry(SHEAR_MODEL, theory, "SHEAR_MODEL")
    if model == "third_order":
        return section.As0 - 6.0 * c1 * section.As2 + 9.0 * c1**2 * section.As4
    if model == "corrected":
        return shear_correction * section.As0
    return 0.0


def element_matrices(
    section: SectionProperties,
    le: float,
    theory: str = "tsdt",
    *,
    c1: float = 0.0,
    shear_correction: float = 5.0 / 6.0,
    rotary_inertia: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and consistent mass matrices of one beam element.

    Parameters
    ----------
    section : SectionProperties
        Resultants of the whole cross-section (host plus any layers).
    le : float
        Element length, m (> 0).
    theory : {"tsdt", "fsdt", "ebt"}
        Beam theory.
    c1 : float, optional
        Third-order coefficient (TSDT; ignored by FSDT and EBT, which use 0).
    shear_correction : float, optional
        Shear correction factor (FSDT only).
    rotary_inertia : bool, optional
        EBT only: keep the ``I1``, ``I2`` inertia of the section rotation.

    Returns
    -------
    K, M : ndarray, shape (ne, ne)
        Symmetric element matrices, ``ne = 8`` (TSDT, FSDT) or 6 (EBT), DOF
        order ``[node 1 DOFs, node 2 DOFs]`` as in :func:`dof_names`.
    """
    _check_theory(theory)
    if not le > 0:
        raise ValueError(f"element length must be > 0, got {le!r}")
    c1 = float(c1) if _entry(THIRD_ORDER, theory, "THIRD_ORDER") else 0.0
    s = section
    dmat = np.array([[s.A, s.B, s.E], [s.B, s.D, s.F], [s.E, s.F, s.H]])
    a_s = shear_stiffness(s, theory, c1, shear_correction)
    if theory == "ebt" and not rotary_inertia:
        imat = np.diag([s.I0, 0.0, 0.0])
    else:
        imat = np.array([[s.I0, s.I1, s.I3], [s.I1, s.I2, s.I4], [s.I3, s.I4, s.I6]])
    ne = 2 * len(dof_names(theory))
    K = np.zeros((ne, ne))
    M = np.zeros((ne, ne))
    for xi, wg in zip(GAUSS_POINTS, GAUSS_WEIGHTS):
        r = field_rows(xi, le, theory)
        strain = np.vstack([r["du0"], r["dphi"], -c1 * (r["dphi"] + r["d2w"])])
        K += wg * le * (strain.T @ dmat @ strain)
        if SHEAR_MODEL[theory] is not None:
            g = r["phi"] + r["dw"]
            K += wg * le * a_s * np.outer(g, g)
        disp = np.vstack([r["u0"], r["phi"], -c1 * (r["phi"] + r["dw"])])
        M += wg * le * (disp.T @ imat @ disp + s.I0 * np.outer(r["w"], r["w"]))
    return 0.5 * (K + K.T), 0.5 * (M + M.T)


@dataclass(frozen=True)
class BeamModel:
    """Assembled finite-element model of a uniform beam (all DOFs, no BCs applied).

    Attributes
    ----------
    theory : str
        ``"tsdt"``, ``"fsdt"`` or ``"ebt"``.
    length : float
        Beam length, m.
    elements : int
        Number of equal elements.
    c1 : float
        Third-order coefficient used (0 unless TSDT).
    stiffness, mass : scipy.sparse.csr_array, shape (ndof, ndof)
        Global stiffness and consistent mass matrices, sparse (banded: a DOF
        couples only with the DOFs of its two elements).
    nodes : ndarray, shape (elements + 1,)
        Node coordinates, m.
    K, M : ndarray, shape (ndof, ndof)
        The same matrices dense (built on first use; for small models).
    """

    theory: str
    length: float
    elements: int
    c1: float
    stiffness: scipy.sparse.csr_array = field(repr=False)
    mass: scipy.sparse.csr_array = field(repr=False)
    nodes: NDArray[np.float64] = field(repr=False)

    @cached_property
    def K(self) -> NDArray[np.float64]:
        """Global stiffness matrix, dense."""
        return self.stiffness.toarray()

    @cached_property
    def M(self) -> NDArray[np.float64]:
        """Global consistent mass matrix, dense."""
        return self.mass.toarray()

    @property
    def dofs_per_node(self) -> int:
        """Number of DOFs of a node."""
        return len(dof_names(self.theory))

    @property
    def ndof(self) -> int:
        """Total number of DOFs."""
        return self.dofs_per_node * (self.elements + 1)

    @property
    def element_length(self) -> float:
        """Length of each element, m."""
        return self.length / self.elements

    def dof(self, node: int, name: str) -> int:
        """Global index of DOF ``name`` (one of :func:`dof_names`) of ``node``."""
        names = dof_names(self.theory)
        if name not in names:
            raise ValueError(f"{self.theory} nodes have DOFs {names}, not {name!r}")
        if not -self.elements - 1 <= node <= self.elements:
            raise ValueError(f"node {node} out of range 0..{self.elements}")
        return (node % (self.elements + 1)) * self.dofs_per_node + names.index(name)

    def element_dofs(self, e: int) -> NDArray[np.intp]:
        """Global DOF indices of element ``e`` (0-based)."""
        nd = self.dofs_per_node
        return np.arange(e * nd, e * nd + 2 * nd)

    def locate(self, x: float) -> tuple[int, float]:
        """Element index and local coordinate ``xi`` of the point ``x``."""
        if not -1e-12 * self.length <= x <= self.length * (1 + 1e-12):
            raise ValueError(f"x = {x!r} lies outside the beam [0, {self.length}]")
        le = self.element_length
        e = min(int(np.floor(x / le)), self.elements - 1)
        e = max(e, 0)
        return e, float(np.clip((x - e * le) / le, 0.0, 1.0))

    def field_row(self, x: float, name: str = "w") -> NDArray[np.float64]:
        """Global row vector giving field ``name`` (see :data:`FIELDS`) at ``x``.

        The same row is the consistent load vector of a unit point load
        conjugate to that field (e.g. ``"w"``: transverse point force).
        """
        if name not in FIELDS:
            raise ValueError(f"field must be one of {FIELDS}, got {name!r}")
        e, xi = self.locate(float(x))
        row = np.zeros(self.ndof)
        row[self.element_dofs(e)] = field_rows(xi, self.element_length, self.theory)[name]
        return row

    def sample(self, q: NDArray, x: Sequence[float], name: str = "w") -> NDArray[np.float64]:
        """Field ``name`` of the DOF vector(s) ``q`` (shape (ndof,) or (ndof, m)) at points ``x``."""
        if name not in FIELDS:
            raise ValueError(f"field must be one of {FIELDS}, got {name!r}")
        x = np.atleast_1d(np.asarray(x, dtype=float))
        q = np.asarray(q)
        located = [self.locate(float(xi)) for xi in x]
        elems = np.array([e for e, _ in located], dtype=np.intp)
        xis = np.array([xi for _, xi in located])
        out = np.zeros((x.size,) + q.shape[1:])
        for e in np.unique(elems):
            sel = elems == e
            rows = field_rows(xis[sel], self.element_length, self.theory)[name]
            out[sel] = rows @ q[self.element_dofs(e)]
        return out

    def strain_resultant_vector(self, c0: float, c_1: float, c_3: float) -> NDArray[np.float64]:
        """Global vector ``g`` with ``g . q = int_0^L (c0 e0 + c_1 k1 + c_3 k3) dx``.

        Used for the piezoelectric layers: with ``c_k`` the thickness moments of
        ``e31 b / t_p`` over a layer, ``g . q`` is the layer's charge-equivalent
        strain integral (see :mod:`piezofgm.piezo`). The integrands are at most
        linear in x, so the element Gauss rule is exact.
        """
        # equal elements: one element vector
        ge = element_strain_resultant(self.element_length, self.theory, self.c1, c0, c_1, c_3)
        g = np.zeros(self.ndof)
        for e in range(self.elements):
            g[self.element_dofs(e)] += ge
        return g

    def constrained_dofs(self, boundary: str) -> NDArray[np.intp]:
        """Global indices of the DOFs held by ``boundary`` (see module docstring)."""
        if boundary not in BOUNDARIES:
            raise ValueError(f"boundary must be one of {BOUNDARIES}, got {boundary!r}")
        held = [self.dof(node, nm)
                for node, support in zip((0, self.elements), BOUNDARY_ENDS[boundary])
                for nm in support_dof_names(support, self.theory)]
        return np.array(sorted(held), dtype=np.intp)

    def free_dofs(self, boundary: str) -> NDArray[np.intp]:
        """Global indices of the DOFs left free by ``boundary``."""
        held = set(self.constrained_dofs(boundary).tolist())
        return np.array([i for i in range(self.ndof) if i not in held], dtype=np.intp)

    def dof_mask(self, name: str) -> NDArray[np.bool_]:
        """Boolean mask over all DOFs selecting the nodal DOFs called ``name``."""
        names = dof_names(self.theory)
        if name not in names:
            raise ValueError(f"{self.theory} nodes have DOFs {names}, not {name!r}")
        mask = np.zeros(self.ndof, dtype=bool)
        mask[names.index(name)::self.dofs_per_node] = True
        return mask


def assemble(
    section: SectionProperties,
    length: float,
    elements: int,
    theory: str = "tsdt",
    *,
    c1: float | None = None,
    thickness: float | None = None,
    shear_correction: float = 5.0 / 6.0,
    rotary_inertia: bool = True,
) -> BeamModel:
    """Assemble the global stiffness and mass matrices of a uniform beam.

    Parameters
    ----------
    section : SectionProperties
        Resultants of the cross-section (host plus layers).
    length : float
        Beam length, m (> 0).
    elements : int
        Number of equal elements (>= 1).
    theory : {"tsdt", "fsdt", "ebt"}
        Beam theory.
    c1 : float, optional
        Third-order coefficient; default ``4/(3 h^2)`` from ``thickness`` (TSDT).
    thickness : float, optional
        Host thickness ``h``, m; needed for TSDT when ``c1`` is not given.
    shear_correction : float, optional
        FSDT shear correction factor (default 5/6).
    rotary_inertia : bool, optional
        EBT only: keep the rotary inertia.

    Returns
    -------
    BeamModel
    """
    _check_theory(theory)
    if isinstance(elements, bool) or int(elements) != elements or elements < 1:
        raise ValueError(f"elements must be an integer >= 1, got {elements!r}")
    elements = int(elements)
    if not length > 0:
        raise ValueError(f"length must be > 0, got {length!r}")
    if _entry(THIRD_ORDER, theory, "THIRD_ORDER"):
        if c1 is None:
            if thickness is None or not thickness > 0:
                raise ValueError("TSDT needs c1 or a host thickness > 0")
            c1 = theory_c1(theory, thickness)
    else:
        c1 = 0.0
    le = length / elements
    kse, mse = element_matrices(section, le, theory, c1=c1, shear_correction=shear_correction,
                                rotary_inertia=rotary_inertia)
    nd = len(dof_names(theory))
    K, M = (_assemble_equal(me, nd, elements) for me in (kse, mse))
    nodes = np.linspace(0.0, length, elements + 1)
    return BeamModel(theory=theory, length=float(length), elements=elements, c1=float(c1),
                     stiffness=K, mass=M, nodes=nodes)


def _assemble_equal(me: NDArray, nd: int, elements: int) -> scipy.sparse.csr_array:
    """Sparse sum of the element matrix ``me`` over ``elements`` equal elements.

    Element ``e`` holds the global DOFs ``e nd .. e nd + 2 nd - 1``; an entry
    shared by two adjacent elements is the sum of their two contributions.
    """
    import scipy.sparse  # here, so that the data types of this module import without scipy

    ne = me.shape[0]
    ndof = nd * (elements + 1)
    first = nd * np.arange(elements)[:, None, None]
    local = np.arange(ne)
    rows = np.broadcast_to(first + local[:, None], (elements, ne, ne)).ravel()
    cols = np.broadcast_to(first + local[None, :], (elements, ne, ne)).ravel()
    vals = np.broadcast_to(me, (elements, ne, ne)).ravel()
    return scipy.sparse.csr_array(scipy.sparse.coo_array((vals, (rows, cols)), shape=(ndof, ndof)))


def transverse_mass_matrix(model: BeamModel, I0: float) -> NDArray[np.float64]:
    """Mass matrix of the transverse motion alone, ``int I0 w0^2 dx``.

    For a mass-normalised mode ``q``, ``q @ Mw @ q`` is the share of its
    kinetic energy carried by the transverse velocity (the rest is in-plane:
    axial translation and section rotation/warping).
    """
    le = model.element_length
    nd = model.dofs_per_node
    me = np.zeros((2 * nd, 2 * nd))
    for xi, wg in zip(GAUSS_POINTS, GAUSS_WEIGHTS):
        r = field_rows(xi, le, model.theory)["w"]
        me += wg * le * I0 * np.outer(r, r)
    return _assemble_equal(me, model.dofs_per_node, model.elements).toarray()
