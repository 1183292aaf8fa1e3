"""The cones of the D-G scaling LMIs of :mod:`piezofgm.robustness.mu` as Clarabel takes them.

Real-coefficient bases of the admissible scalings, the real embedding of a
Hermitian matrix, Clarabel's vectorised semidefinite triangle, the cone of a
block-sized Hermitian constraint (a linear inequality, a second-order cone or
a semidefinite cone) and the merging of adjacent nonnegative cones.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from piezofgm.models.uncertainty import UncertaintyStructure


def _hermitian_basis(blocks: UncertaintyStructure) -> tuple[list[NDArray], list[NDArray], list[tuple[int, NDArray]], list[tuple[int, NDArray]]]:
    """Real-coefficient bases of the admissible D and G scalings.

    Returns the full-size basis matrices of D and G and, for each, its block
    index and the local (block-sized) matrix.
    """
    n = sum(b.size for b in blocks)
    Dbasis, Gbasis, Dloc, Gloc = [], [], [], []
    o = 0
    for ib, b in enumerate(blocks):
        r = b.size
        if b.kind == "complex":
            local = [np.eye(r, dtype=complex)]
        else:
            local = []
            for i in range(r):
                E = np.zeros((r, r), dtype=complex)
                E[i, i] = 1.0
                local.append(E)
                for j in range(i + 1, r):
                    E = np.zeros((r, r), dtype=complex)
                    E[i, j] = E[j, i] = 1.0
                    local.append(E)
                    E = np.zeros((r, r), dtype=complex)
                    E[i, j] = 1j
                    E[j, i] = -1j
                    local.append(E)
        for E in local:
            F = np.zeros((n, n), dtype=complex)
            F[o : o + r, o : o + r] = E
            Dbasis.append(F)
            Dloc.append((ib, E))
            if b.kind == "real":
                Gbasis.append(F.copy())
                Gloc.append((ib, E))
        o += r
    return Dbasis, Gbasis, Dloc, Gloc


def _real_embed(H: NDArray) -> NDArray:
    """Real symmetric embedding [[Re, -Im], [Im, Re]] of a Hermitian matrix."""
    return np.block([[H.real, -H.imag], [H.imag, H.real]])


def _svec_index(n: int) -> tuple[NDArray, NDArray, NDArray]:
    """Rows, columns and weights of Clarabel's vectorised PSD triangle of an ``n x n`` matrix.

    The upper triangle column by column, off-diagonal entries scaled by
    ``sqrt(2)`` (so that the inner product of two vectors is the trace inner
    product of the matrices).
    """
    jj, ii = np.triu_indices(n)[::-1]
    order = np.lexsort((ii, jj))
    ii, jj = ii[order], jj[order]
    return ii, jj, np.where(ii == jj, 1.0, np.sqrt(2.0))


def _block_cone(r: int):
    """The cone of ``H >= 0`` for a Hermitian ``r x r`` matrix, and the map from ``H`` to its rows.

    ``r = 1``: the real number ``H`` itself (nonnegative cone); ``r = 2``:
    ``(H_00 + H_11, H_00 - H_11, 2 Re H_01, 2 Im H_01)`` in the second-order
    cone (``H >= 0`` iff its trace bounds the norm of the rest, i.e. both
    eigenvalues are >= 0); larger: the vectorised real embedding in the
    semidefinite triangle cone.
    """
    if r == 1:
        return "nonneg", lambda H: np.array([np.real(H[0, 0])])
    if r == 2:
        return "soc", lambda H: np.real(np.array([H[0, 0] + H[1, 1], H[0, 0] - H[1, 1],
                                                  2.0 * H[0, 1].real, 2.0 * H[0, 1].imag]))
    ii, jj, wt = _svec_index(2 * r)
    return "psd", lambda H: _real_embed(np.asarray(H, dtype=complex))[ii, jj] * wt


def _merged_cones(cones: list[tuple[str, int]]) -> list[tuple[str, int]]:
    """Adjacent nonnegative cones joined into one (Clarabel's cones in order)."""
    out: list[tuple[str, int]] = []
    for kind, dim in cones:
        if out and kind == "nonneg" and out[-1][0] == "nonneg":
            out[-1] = ("nonneg", out[-1][1] + dim)
        else:
            out.append((kind, dim))
    return out
