r"""Stability of an equilibrium: the lowest eigenvalues of the tangent on the free dofs,
and the least damping that keeps a damped step stable.

An equilibrium x is stable when the Hessian of the energy there, the symmetric part
:math:`\tfrac12(K + K^T)` of the tangent, is positive definite: its lowest eigenvalue
is positive. Plain Newton on a nearly perfect structure may converge to an unstable
branch (a flat plate past buckling); :func:`stability` detects it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._compat import renamed_keyword
from .linear import DENSE_EIGENVALUE_LIMIT, as_linear_solver
from .system import System

#: the bisection of :func:`least_stable_damping` counts negative eigenvalues densely up
#: to this size when the factorisation does not give the inertia
DENSE_INERTIA_LIMIT = 4000


@dataclass(frozen=True)
class Stability:
    r"""Stability of an equilibrium from the tangent :math:`K` on the free dofs:
    stable when its lowest eigenvalue exceeds ``tolerance`` times ``scale`` (the median
    of :math:`|K_{ii}|`, so that a stiff pin in the model does not make the soft
    membrane's small positive eigenvalues look like zeros) and no eigenvalue is negative.

    ``eigenvalues`` (ascending): the lowest ones (dense method), or those nearest to
    zero (shift-invert), which are the lowest when the state is stable and the
    critical ones otherwise. ``negative_eigenvalues``: how many eigenvalues lie below
    :math:`-` ``tolerance`` ``scale`` (exact by the dense method, the inertia of a
    symmetric factorisation otherwise; None if unknown)."""

    eigenvalues: np.ndarray
    negative_eigenvalues: int | None
    stable: bool
    scale: float
    tolerance: float
    method: str

    def __str__(self):
        count = "?" if self.negative_eigenvalues is None else self.negative_eigenvalues
        verdict = "stable" if self.stable else "UNSTABLE"
        if len(self.eigenvalues) == 0:
            return (f"{verdict}: {count} tangent eigenvalues negative, "
                    f"{'none' if self.stable else 'some'} below {self.tolerance * self.scale:.3g}"
                    f" ({self.method})")
        low = ", ".join(f"{v:.4g}" for v in self.eigenvalues[:3])
        return f"{verdict}: tangent eigenvalues [{low}, ...], {count} negative ({self.method})"


class UnstableEquilibriumWarning(UserWarning):
    """The final state of a run is an equilibrium, but not a stable one."""


def stability(system: System, x: np.ndarray, *, count: int = 6, tolerance: float = 1e-12,
              solver=None, eigenvalues: bool = True, solve=None) -> Stability:
    r"""The lowest eigenvalues of the tangent at ``x`` on the free dofs (its symmetric
    part :math:`\tfrac12(K + K^T)`, the Hessian of the energy).

    Small problems (at most :data:`~skwrinkle.solvers.linear.DENSE_EIGENVALUE_LIMIT`
    free dofs): all eigenvalues, the lowest ``count`` reported. Large ones: the
    ``count`` eigenvalues nearest to the shift :math:`\sigma = -` ``tolerance``
    :math:`\mathrm{median}|K_{ii}|` by ARPACK in shift-invert mode, with
    :math:`K - \sigma I` factorised once, whose negative pivots count the eigenvalues
    below :math:`\sigma` even when they are far from it. With ``eigenvalues=False`` a
    large problem gets the verdict from the inertia alone: the negative pivots of
    :math:`K - \sigma I` and, if there are none, of :math:`K + \sigma I` (none: every
    eigenvalue exceeds the threshold), and no eigenvalues (ARPACK is not run).

    Parameters
    ----------
    system : System
        The problem.
    x : ndarray
        The state to check (an equilibrium).
    count : int
        Eigenvalues reported, >= 1.
    tolerance : float
        Stable when the lowest eigenvalue exceeds ``tolerance`` times the median
        :math:`|K_{ii}|` and none is below minus that.
    solver : LinearSolver, str or None
        The solver of the shift-invert factorisation (large problems only): a
        :class:`~skwrinkle.solvers.linear.LinearSolver` or a name; None, or a plain
        function, ``LinearSolver("auto")``.
    eigenvalues : bool
        False: for a large problem, the verdict by inertia only (see above), when the
        solver reports it; ``Stability.eigenvalues`` is then empty.
    solve
        The old name of ``solver``.

    Returns
    -------
    Stability
        The eigenvalues, the count of negative ones, and whether x is stable.
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="stability")
    if not (isinstance(count, (int, np.integer)) and count >= 1):
        raise ValueError(f"count must be an integer >= 1, got {count!r}")
    if not tolerance >= 0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance}")
    if not isinstance(eigenvalues, (bool, np.bool_)):
        raise ValueError(f"eigenvalues must be True or False, got {eigenvalues!r}")
    K = free_hessian(system, x)
    n = K.shape[0]
    if n == 0:
        raise ValueError("stability needs at least one free dof")
    diagonal = np.abs(K.diagonal())
    scale = float(np.median(diagonal[diagonal > 0])) if np.any(diagonal > 0) else 0.0
    threshold = tolerance * scale
    if n <= DENSE_EIGENVALUE_LIMIT:
        all_eigenvalues = np.linalg.eigvalsh(K.toarray())
        eigenvalues = all_eigenvalues[:count]
        negative, method = int(np.count_nonzero(all_eigenvalues < -threshold)), "dense"
    else:
        solver = as_linear_solver(solver, functions="replace")
        sigma = -threshold if threshold > 0 else -1e-12 * scale
        identity = sp.identity(n, format="csr")
        shifted = solver.factorise(K - sigma * identity)
        negative, method = shifted.negative_pivots, f"shift-invert ({solver.name})"
        if not eigenvalues and negative is not None:
            # no eigenvalue below sigma; then none in [sigma, -sigma) either: stable
            if negative == 0:
                near_zero = solver.factorise(K + sigma * identity).negative_pivots
                if near_zero is not None:
                    return Stability(np.zeros(0), 0, near_zero == 0, scale, tolerance,
                                     f"inertia ({solver.name})")
            else:
                return Stability(np.zeros(0), negative, False, scale, tolerance,
                                 f"inertia ({solver.name})")
            shifted = solver.factorise(K - sigma * identity)
        inverse = spla.LinearOperator((n, n), matvec=shifted.solve, dtype=float)
        start = np.random.default_rng(0).standard_normal(n)
        eigenvalues = np.sort(spla.eigsh(K, k=min(count, n - 1), sigma=sigma, which="LM",
                                         OPinv=inverse, v0=start, return_eigenvectors=False))
    stable = bool(eigenvalues[0] > threshold and (negative is None or negative == 0))
    return Stability(np.asarray(eigenvalues), negative, stable, scale, tolerance, method)


def free_hessian(system: System, x) -> sp.csr_matrix:
    """The symmetric part of the tangent at x on the free dofs."""
    _, K = system.internal(np.asarray(x, dtype=float))
    K = system.free_matrix(K)
    return ((K + K.T) * 0.5).tocsr()


def least_stable_damping(K, D, free=None, *, solver=None, upper: float = 1e9,
                         rtol: float = 0.01, solve=None) -> float:
    r"""The least :math:`s \ge 0` with :math:`K + sD` positive definite on the ``free``
    dofs (all if None): the smallest :math:`c/\Delta\tau` at which a damped step with
    the damping matrix D stays stable at the state of K, i.e. the fastest growth rate of
    its unstable modes. Bisection on the inertia of symmetric factorisations (``solver``:
    a :class:`~skwrinkle.solvers.linear.LinearSolver` or a name, default scipy; ``solve``
    its old name), to ``rtol``; ``inf`` if even ``upper`` leaves a negative pivot (a
    mode D does not damp)."""
    solver = renamed_keyword(solver, solve, new="solver", old="solve",
                             where="least_stable_damping")
    solver = as_linear_solver(solver, "scipy", functions="refuse")
    K, D = sp.csr_matrix(K), sp.csr_matrix(D)
    if free is not None:
        K, D = K[free][:, free], D[free][:, free]

    def definite(s):
        A = (K + s * D).tocsc()
        try:
            negative = solver.factorise(A).negative_pivots
        except np.linalg.LinAlgError:                      # exactly singular: not definite
            return False
        if negative is None and A.shape[0] <= DENSE_INERTIA_LIMIT:    # pivoted: count
            negative = int(np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0))
        if negative is None:
            raise ValueError(f"the inertia of a {A.shape[0]}-dof matrix is not known to solver "
                             f"{solver.name!r}: use solver='pardiso' (LDL^T) or a smaller problem")
        return negative == 0
    if definite(0.0):
        return 0.0
    if not definite(upper):
        return np.inf
    lo, hi = 0.0, upper
    while lo == 0.0 or hi / lo > 1 + rtol:
        mid = 1e-3 * hi if lo == 0.0 else np.sqrt(lo * hi)
        lo, hi = (lo, mid) if definite(mid) else (mid, hi)
    return hi
