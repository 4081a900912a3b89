r"""Fast vectorised assembly of element arrays into sparse matrices and vectors, the
coupling of parts on one dof vector, and lumped masses.

scikit-fem's ``BilinearForm`` calls the form once per pair of local basis functions.
For the hot Newton loops skwrinkle builds the element matrices ``Ke (nelems, nloc,
nloc)`` itself with numpy and scatters them with a precomputed pattern: the CSR
structure and the position of every element entry in it are found once per mesh, so
each later assembly is a single ``np.bincount``.

The lumped unit-density mass :math:`M^*` of the stabilised solves
(:attr:`skwrinkle.solvers.System.mass`) is lumped element by element after Hinton,
Rock and Zienkiewicz (HRZ): row sums fail for quadratic elements (vertex masses
vanish), the HRZ diagonal

.. math::  M^*_{ii} = \sum_e t\,|e|\, \frac{\int_e \phi_i^2}{\sum_{j \in e,\,
           \mathrm{comp}(j)=\mathrm{comp}(i)} \int_e \phi_j^2}

does not, and for P1 and Q1 it is the usual share of the element area per vertex.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

__all__ = ["Scatter", "basis_gradients", "Coupled", "lumped_mass", "hrz_lumped_mass"]


@dataclass(frozen=True)
class Scatter:
    """Scatter element arrays to global ones for a fixed element-to-dof map.

    ``element_dofs`` has shape (nloc, nelems) like ``basis.element_dofs``; ``ndofs``
    is the size of the global vector (may exceed the basis' own dofs when extra
    unknowns are appended)."""

    element_dofs: np.ndarray
    ndofs: int
    _pattern: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        dofs = np.asarray(self.element_dofs)
        nloc, nel = dofs.shape
        rows = np.broadcast_to(dofs.T[:, :, None], (nel, nloc, nloc)).ravel()
        cols = np.broadcast_to(dofs.T[:, None, :], (nel, nloc, nloc)).ravel()
        key = rows.astype(np.int64) * self.ndofs + cols
        unique, position = np.unique(key, return_inverse=True)
        index_type = np.int32 if max(self.ndofs, unique.size) < 2**31 else np.int64
        indptr = np.searchsorted(unique // self.ndofs, np.arange(self.ndofs + 1)).astype(index_type)
        indices = (unique % self.ndofs).astype(index_type)
        indptr.flags.writeable = indices.flags.writeable = False
        object.__setattr__(self, "_pattern", (position.ravel(), indptr, indices, unique.size))

    def matrix(self, Ke: np.ndarray, plus: sp.csr_matrix | None = None) -> sp.csr_matrix:
        """Global CSR matrix from element matrices Ke of shape (nelems, nloc, nloc);
        ``plus``: a matrix this scatter made earlier (same pattern), added to it."""
        position, indptr, indices, nnz = self._pattern
        data = np.bincount(position, weights=Ke.ravel(), minlength=nnz)
        if plus is not None:
            if plus.nnz != nnz or not np.array_equal(plus.indptr, indptr):
                raise ValueError("plus must be a matrix made by this scatter (same pattern)")
            data += plus.data
        K = sp.csr_matrix((data, indices, indptr), shape=(self.ndofs, self.ndofs))
        K.has_canonical_format = True            # unique keys, row by row
        return K

    def vector(self, fe: np.ndarray) -> np.ndarray:
        """Global vector from element vectors fe of shape (nelems, nloc)."""
        return np.bincount(np.asarray(self.element_dofs).T.ravel(), weights=fe.ravel(),
                           minlength=self.ndofs)


def basis_gradients(basis) -> np.ndarray:
    """Gradients of the local basis functions of a vector basis at the quadrature
    points: G[i, c, j, e, q] = d(phi_i)_c / dx_j, shape (nloc, ncomp, dim, nelems, nqp)."""
    return np.array([basis.basis[i][0].grad for i in range(basis.Nbfun)])


@dataclass(frozen=True)
class Coupled:
    """Parts that share one global dof vector, e.g. a membrane plus pins and cables.

    Each part has ``ndofs`` and ``internal(x) -> (f_int, K)`` on ``x[:part.ndofs]``: the
    2-D field's dofs come first, the extra unknowns of lines (beam rotations, cable tips)
    are appended after them, so a part that needs them declares the full size."""

    ndofs: int
    parts: tuple

    def internal(self, x: np.ndarray):
        f = np.zeros(self.ndofs)
        matrices = []
        for part in self.parts:
            n = part.ndofs
            fp, Kp = part.internal(x[:n])
            f[:n] += fp
            matrices.append(_padded(Kp if isinstance(Kp, sp.csr_matrix) else sp.csr_matrix(Kp),
                                    self.ndofs))
        # the largest part (the 2-D field) is added once, to the sum of the small ones
        matrices.sort(key=lambda K: K.nnz)
        K = matrices.pop()
        if matrices:
            small = [M.tocoo() for M in matrices]
            S = sp.csr_matrix((np.concatenate([M.data for M in small]),
                               (np.concatenate([M.row for M in small]),
                                np.concatenate([M.col for M in small]))), shape=K.shape)
            canonical = K.has_canonical_format and S.has_canonical_format
            K = K + S
            K.has_canonical_format = canonical   # canonical terms give a canonical sum
        return f, K

    def strain_energy(self, x: np.ndarray) -> float:
        """Sum of the parts' strain energies (for ``System.energy``)."""
        return float(sum(part.strain_energy(x[:part.ndofs]) for part in self.parts))


def _padded(K: sp.csr_matrix, n: int) -> sp.csr_matrix:
    """K (m, m) as the leading block of an (n, n) matrix, without copying its data (and
    canonical if K is)."""
    m = K.shape[0]
    if m == n:
        return K
    indptr = np.concatenate([K.indptr, np.full(n - m, K.indptr[-1], dtype=K.indptr.dtype)])
    padded = sp.csr_matrix((K.data, K.indices, indptr), shape=(n, n))
    padded.has_canonical_format = K.has_canonical_format
    return padded


def lumped_mass(basis, translations=None, *, thickness: float = 1.0,
                ndofs: int | None = None) -> np.ndarray:
    r"""Lumped unit-density mass :math:`M^*_{ii}` (density 1, times ``thickness``) for
    the translational dofs, for :attr:`skwrinkle.solvers.System.mass`: the HRZ
    diagonal of the module docstring.

    ``translations=None``: every dof of ``basis`` is a displacement component whose
    scikit-fem value is the displacement (P1, P2, Q1 Lagrange, scalar or
    ``ElementVector``). Otherwise ``translations`` is a list of global dof-index arrays,
    one per displacement component (e.g. ``[dofs.u, dofs.v, dofs.w]`` of a P1 x DKT
    shell), each ordered like a scalar Lagrange basis on ``basis.mesh``: the vertices
    (P1/Q1), or the vertices then the facets (P2); the other dofs (slopes, rotations)
    get no mass. ``ndofs`` (default ``basis.N``) leaves room for appended unknowns."""
    from skfem import Basis, ElementQuad2, ElementTriP2, MeshTri1

    if not thickness > 0:
        raise ValueError(f"thickness must be > 0, got {thickness}")
    ndofs = basis.N if ndofs is None else int(ndofs)
    if ndofs < basis.N:
        raise ValueError(f"ndofs must be >= basis.N = {basis.N}, got {ndofs}")
    mass = np.zeros(ndofs)
    if translations is None:
        mass[:basis.N] = hrz_lumped_mass(basis) * thickness
        return mass
    mesh = basis.mesh
    quadratic = ElementTriP2 if isinstance(mesh, MeshTri1) else ElementQuad2
    scalar = {}
    for k, dofs in enumerate(translations):
        dofs = np.asarray(dofs, dtype=np.int64)
        if dofs.size not in scalar:
            for element in (type(mesh).elem, quadratic):
                candidate = Basis(mesh, element(), intorder=4)
                scalar[candidate.N] = candidate
            if dofs.size not in scalar:
                raise ValueError(
                    f"translations[{k}] has {dofs.size} dofs: give one per vertex "
                    f"({mesh.nvertices}) or per vertex and facet (P2: "
                    f"{mesh.nvertices + mesh.nfacets})")
        if dofs.size and (dofs.min() < 0 or dofs.max() >= ndofs):
            raise ValueError(f"translations[{k}] holds dofs outside [0, {ndofs})")
        mass[dofs] += hrz_lumped_mass(scalar[dofs.size]) * thickness
    return mass


def hrz_lumped_mass(basis) -> np.ndarray:
    """HRZ-lumped mass (density 1, thickness 1) of a Lagrange basis, per dof of
    ``basis`` (scalar or ``ElementVector``; the components are lumped apart)."""
    values = np.array([np.array(basis.basis[i][0]) for i in range(basis.Nbfun)])
    if values.ndim == 3:                                        # scalar: (nloc, nel, nqp)
        values = values[:, None]
    squared = np.einsum("iceq,iceq,eq->ie", values, values, basis.dx)   # (nloc, nel)
    component = np.abs(values).sum(axis=(2, 3)).argmax(axis=1)   # (nloc,)
    area = basis.dx.sum(axis=1)                                  # (nel,)
    lumped = np.zeros_like(squared)
    for c in np.unique(component):
        rows = component == c
        lumped[rows] = squared[rows] * area / squared[rows].sum(axis=0)
    return np.bincount(basis.element_dofs.ravel(), weights=lumped.ravel(), minlength=basis.N)
