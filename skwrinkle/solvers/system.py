r"""A discretised nonlinear static problem, and the damping matrices stabilised solves use.

A :class:`System` asks for x with

.. math::  r(x, \lambda) = f_{int}(x) - \lambda f_{ext} = 0 \ \text{on the free dofs},
           \qquad x_D = \lambda\, \bar x_D \ \text{on the fixed dofs},

at a load factor :math:`\lambda`. A damping D (viscous forces of stabilised steps,
the metric of a trust region) is given either as one value per dof, a lumped diagonal
such as the unit-density mass :math:`M^*`, or as a sparse symmetric matrix such as
:math:`M^* + \ell^2 G`; :func:`free_damping` turns either into a matrix on the free dofs.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp

from .linear import canonical, frozen, same_pattern


@dataclass
class System:
    r"""A nonlinear static problem f_int(x) = lam * external with x[fixed] = lam * prescribed.

    ``internal(x)`` returns (f_int, K_T). ``prescribed`` holds the values of the fixed
    dofs at lam = 1 (zeros if omitted). Optional, for stabilised runs and energy reports:
    ``mass``, the lumped unit-density mass :math:`M^*_{ii}` per dof (zero on rotations
    and other non-translational unknowns; see :func:`skwrinkle.assembly.lumped_mass`),
    and ``energy(x)``, the strain energy (without it the strain energy is the
    trapezoidal work of the internal forces along the path). ``gradient``: a symmetric
    positive semi-definite matrix G (e.g. :math:`t\int\nabla w\cdot\nabla\hat w\,dA` of
    the deflections, :meth:`skwrinkle.shell.ShellModel.deflection_gradient`) for a
    damping :math:`M^* + \ell^2 G` that weighs short waves more
    (``Stabilisation.gradient_length`` :math:`\ell`). ``symmetric``: the tangent is
    symmetric by construction (every skwrinkle model's is); a
    :class:`~skwrinkle.solvers.linear.LinearSolver` then checks its values once per
    sparsity pattern instead of at every factorisation, and refuses one that is not."""

    ndofs: int
    internal: Callable[[np.ndarray], tuple[np.ndarray, sp.spmatrix]]
    external: np.ndarray
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    prescribed: np.ndarray | None = None
    mass: np.ndarray | None = None
    energy: Callable[[np.ndarray], float] | None = None
    gradient: sp.spmatrix | None = None
    symmetric: bool = False
    _free_block: "FreeBlock | None" = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        self.external = np.asarray(self.external, dtype=float)
        fixed = np.asarray(self.fixed, dtype=np.int64).ravel()
        if self.external.shape != (self.ndofs,):
            raise ValueError(f"external must have shape ({self.ndofs},), got {self.external.shape}")
        prescribed = (np.zeros(fixed.size) if self.prescribed is None
                      else np.asarray(self.prescribed, dtype=float).ravel())
        if prescribed.shape != fixed.shape:
            raise ValueError("prescribed must give one value per fixed dof "
                             f"({fixed.size}), got shape {prescribed.shape}")
        self.fixed, first = np.unique(fixed, return_index=True)   # sorted, with their values
        self.prescribed = prescribed[first]
        if self.fixed.size < fixed.size:
            repeated = np.searchsorted(self.fixed, fixed)
            if np.any(prescribed != self.prescribed[repeated]):
                raise ValueError("a fixed dof is listed twice with different prescribed values")
        if self.fixed.size and (self.fixed[0] < 0 or self.fixed[-1] >= self.ndofs):
            raise ValueError(f"fixed dofs must lie in [0, {self.ndofs})")
        if self.mass is not None:
            self.mass = np.asarray(self.mass, dtype=float)
            if self.mass.shape != (self.ndofs,):
                raise ValueError(f"mass must be the lumped diagonal, shape ({self.ndofs},), "
                                 f"got {self.mass.shape}")
            if not np.all(np.isfinite(self.mass)) or np.any(self.mass < 0):
                raise ValueError("mass must be finite and >= 0 at every dof")
        if self.gradient is not None:
            self.gradient = sp.csr_matrix(self.gradient, dtype=float)
            if self.gradient.shape != (self.ndofs, self.ndofs):
                raise ValueError(f"gradient must be a ({self.ndofs}, {self.ndofs}) matrix, "
                                 f"got {self.gradient.shape}")
            if abs(self.gradient - self.gradient.T).max() > 1e-12 * abs(self.gradient).max():
                raise ValueError("gradient must be symmetric")
        if not isinstance(self.symmetric, (bool, np.bool_)):
            raise ValueError(f"symmetric must be True or False, got {self.symmetric!r}")
        if self.energy is not None and not callable(self.energy):
            raise TypeError(f"energy must be a function energy(x) -> float, got "
                            f"{type(self.energy).__name__}")
        self.free = np.setdiff1d(np.arange(self.ndofs), self.fixed)

    def free_matrix(self, K) -> sp.csr_matrix:
        """K on the free dofs, ``K[free][:, free]``, by an index into K's data found once
        per sparsity pattern (:class:`FreeBlock`)."""
        K = canonical(K)
        block = self._free_block
        if block is None or not block.matches(K):
            block = self._free_block = FreeBlock(K, self.free)
        return block.of(K)

    def reactions(self, x: np.ndarray, lam: float = 1.0, internal_force=None) -> np.ndarray:
        """Support reactions f_int - lam f_ext at the fixed dofs (``internal_force``:
        f_int(x) when known, e.g. ``LoadPath.internal_force``)."""
        f = self.internal(x)[0] if internal_force is None else internal_force
        return (f - lam * self.external)[self.fixed]

    def residual_norm(self, x: np.ndarray, lam: float = 1.0) -> float:
        """Norm of the out-of-balance force f_int - lam f_ext on the free dofs."""
        f, _ = self.internal(x)
        return float(np.linalg.norm((f - lam * self.external)[self.free]))


class FreeBlock:
    """The rows and columns ``free`` of CSR matrices of one sparsity pattern (sorted
    indices): the positions of the kept entries in the data array and the block's own
    indptr and indices, found once; each later block is one gather of the data."""

    def __init__(self, K: sp.csr_matrix, free: np.ndarray):
        n = K.shape[0]
        self.shape, self.indptr, self.indices = K.shape, frozen(K.indptr), frozen(K.indices)
        number = np.full(n, -1, dtype=np.int64)
        number[free] = np.arange(free.size)
        rows = np.repeat(np.arange(n), np.diff(K.indptr))
        keep = (number[rows] >= 0) & (number[K.indices] >= 0)
        self.positions = np.flatnonzero(keep)
        index_type = np.int32 if free.size < 2**31 and self.positions.size < 2**31 else np.int64
        block_indptr = np.zeros(free.size + 1, dtype=index_type)
        np.cumsum(np.bincount(number[rows[keep]], minlength=free.size), out=block_indptr[1:])
        self.block_indices = frozen(number[K.indices[keep]].astype(index_type))
        self.block_indptr = frozen(block_indptr)

    def matches(self, K: sp.csr_matrix) -> bool:
        return K.shape == self.shape and same_pattern(K, self.indptr, self.indices)

    def of(self, K: sp.csr_matrix) -> sp.csr_matrix:
        n = self.block_indptr.size - 1
        block = sp.csr_matrix((K.data[self.positions], self.block_indices, self.block_indptr),
                              shape=(n, n))
        block.has_canonical_format = True        # a block of a canonical matrix
        return block


def plus_on_pattern(A: sp.csr_matrix, D: sp.csr_matrix, positions=None, overwrite=False):
    """A + D (both CSR with sorted indices and no duplicates) where D's entries lie in
    A's sparsity pattern (the damping in a tangent):
    A's data (a copy, or A's own with ``overwrite``) with D's added at their positions,
    which are returned for the next call on the same patterns (pass them back; None:
    find them). Where D has an entry outside A's pattern, the sparse sum, and positions
    None."""
    if positions is None or not (same_pattern(A, *positions[0]) and same_pattern(D, *positions[1])):
        n = A.shape[1]
        a_rows = np.repeat(np.arange(A.shape[0], dtype=np.int64), np.diff(A.indptr))
        d_rows = np.repeat(np.arange(D.shape[0], dtype=np.int64), np.diff(D.indptr))
        a_keys = a_rows * n + A.indices
        d_keys = d_rows * n + D.indices
        where = np.minimum(np.searchsorted(a_keys, d_keys), a_keys.size - 1)
        if a_keys.size == 0 or not np.array_equal(a_keys[where], d_keys):
            return (A + D).tocsr(), None
        positions = ((A.indptr, A.indices), (D.indptr, D.indices), where)
    data = A.data if overwrite else A.data.copy()
    data[positions[2]] += D.data            # canonical D: its keys, so its positions, differ
    total = sp.csr_matrix((data, A.indices, A.indptr), shape=A.shape)
    total.has_canonical_format = True
    return total, positions


def free_damping(damping, system: System, name: str = "damping") -> sp.csr_matrix:
    """A damping on the dofs of ``system`` (one value per dof, or a sparse matrix) as a
    CSR matrix on its free dofs; ``name`` is the argument named in the error."""
    n, free = system.ndofs, system.free
    sparse = sp.issparse(damping)
    D = sp.csr_matrix(damping, dtype=float) if sparse else np.asarray(damping, dtype=float)
    if D.shape != ((n, n) if sparse else (n,)):
        raise ValueError(f"{name} must be a vector of {n} values or a ({n}, {n}) matrix, "
                         f"got shape {D.shape}")
    # a vector is sliced before it becomes a matrix: no (n, n) matrix to slice per call
    D = D[free][:, free] if sparse else sp.diags(D[free]).tocsr()
    D.sum_duplicates()
    return D

def quadratic_form(D, v) -> float:
    """:math:`v^T D v` for a damping D given as a diagonal (a vector) or a sparse matrix."""
    return float(v @ (D @ v)) if sp.issparse(D) else float(D @ v**2)
