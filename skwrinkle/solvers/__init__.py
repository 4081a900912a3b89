"""Nonlinear static solution: Newton's method with load stepping, viscous stabilisation
of unstable problems, trust-region Newton, a stability check, checkpoints, and the one
place that picks the sparse linear solver.

The modules, in the order to read them:

- :mod:`~skwrinkle.solvers.system`: the problem, :class:`System`, and its damping;
- :mod:`~skwrinkle.solvers.linear`: the sparse direct solvers, :class:`LinearSolver`;
- :mod:`~skwrinkle.solvers.newton`: :func:`newton` at one load factor, its line search
  and convergence test;
- :mod:`~skwrinkle.solvers.stepping`: :func:`load_stepping` from 0 to the full load;
- :mod:`~skwrinkle.solvers.loadpath`: what a run returns, the :class:`LoadPath` and its
  table of :class:`Increment` rows;
- :mod:`~skwrinkle.solvers.stabilisation`: the viscous stabilisation, its equations and
  settings (:class:`Stabilisation`);
- :mod:`~skwrinkle.solvers.settle`: settle, push and release at the final load;
- :mod:`~skwrinkle.solvers.trust_region`: :func:`trust_region_newton`, to a stable
  equilibrium from any state;
- :mod:`~skwrinkle.solvers.stability`: :func:`stability` of an equilibrium;
- :mod:`~skwrinkle.solvers.run`: the bookkeeping of a run that the stages share;
- :mod:`~skwrinkle.solvers.checkpoint`: the checkpoint file format.

Every name is importable from ``skwrinkle.solvers`` as before the package existed.
"""
from ..assembly import lumped_mass
from .checkpoint import CHECKPOINT_FORMAT, CheckpointError, read_checkpoint
from .linear import (DENSE_EIGENVALUE_LIMIT, LINEAR_SOLVER_NAMES, Factorisation, Factorization,
                     LinearSolver, SolverStats, as_linear_solver, available_linear_solvers,
                     linear_solver)
from .loadpath import TABLE_HEADER, Increment, LoadPath, Path, print_progress
from .newton import NewtonResult, NonConvergenceError, newton
from .stabilisation import TRUST_REGION_USES, Stabilisation
from .stability import (DENSE_INERTIA_LIMIT, Stability, UnstableEquilibriumWarning,
                        least_stable_damping, stability)
from .stepping import load_stepping
from .system import System
from .trust_region import trust_region_newton

__all__ = [
    "CHECKPOINT_FORMAT", "CheckpointError", "DENSE_EIGENVALUE_LIMIT", "DENSE_INERTIA_LIMIT",
    "LINEAR_SOLVER_NAMES",
    "TABLE_HEADER", "TRUST_REGION_USES", "Factorisation", "Factorization", "Increment",
    "LinearSolver", "LoadPath", "NewtonResult", "NonConvergenceError", "Path", "SolverStats",
    "Stabilisation", "Stability", "System", "UnstableEquilibriumWarning", "as_linear_solver",
    "available_linear_solvers", "least_stable_damping", "linear_solver", "load_stepping",
    "lumped_mass", "newton", "print_progress", "read_checkpoint", "stability",
    "trust_region_newton",
]
