"""Fast vectorised assembly of element arrays into sparse matrices and vectors.

scikit-fem's ``BilinearForm`` calls the form once per pair of local basis functions.
For the hot Newton loops skwrinkle builds the element matrices ``Ke (nelems, nloc,
nloc)`` itself with numpy and scatters them with a precomputed pattern: the CSR
structure and the position of every element entry in it are found once per mesh, so
each later assembly is a single ``np.bincount``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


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
        indptr = np.searchsorted(unique // self.ndofs, np.arange(self.ndofs + 1))
        indices = (unique % self.ndofs).astype(np.int32 if self.ndofs < 2**31 else np.int64)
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
        return sp.csr_matrix((data, indices, indptr), shape=(self.ndofs, self.ndofs))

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
            matrices.append(_padded(sp.csr_matrix(Kp), self.ndofs))
        # the largest part (the 2-D field) is added once, to the sum of the small ones
        matrices.sort(key=lambda K: K.nnz)
        K = matrices.pop()
        if matrices:
            small = [M.tocoo() for M in matrices]
            K = K + sp.csr_matrix((np.concatenate([M.data for M in small]),
                                   (np.concatenate([M.row for M in small]),
                                    np.concatenate([M.col for M in small]))), shape=K.shape)
        return f, K

    def strain_energy(self, x: np.ndarray) -> float:
        """Sum of the parts' strain energies (for ``System.energy``)."""
        return float(sum(part.strain_energy(x[:part.ndofs]) for part in self.parts))


def _padded(K: sp.csr_matrix, n: int) -> sp.csr_matrix:
    """K (m, m) as the leading block of an (n, n) matrix, without copying its data."""
    m = K.shape[0]
    if m == n:
        return K
    indptr = np.concatenate([K.indptr, np.full(n - m, K.indptr[-1], dtype=K.indptr.dtype)])
    return sp.csr_matrix((K.data, K.indices, indptr), shape=(n, n))
