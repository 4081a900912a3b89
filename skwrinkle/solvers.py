r"""Nonlinear static solution: Newton's method with load stepping, viscous stabilisation
of unstable problems, a stability check, checkpoints, and the one place that picks the
sparse linear solver.

A discretised problem is a :class:`System`: find x with

.. math::  r(x, \lambda) = f_{int}(x) - \lambda f_{ext} = 0 \ \text{on the free dofs},
           \qquad x_D = \lambda\, \bar x_D \ \text{on the fixed dofs},

for load factors :math:`\lambda` stepped from 0 to 1 (:func:`load_stepping`). Increments
grow after easy steps and are cut back after failed ones; a run that cannot go on
raises :class:`NonConvergenceError` carrying the last converged state.

**Stabilisation** (:class:`Stabilisation`, in the manner of ABAQUS ``*STATIC, STABILIZE``):
the load factor doubles as a pseudo time :math:`\tau = \lambda`, and viscous forces with a
lumped unit-density mass :math:`M^*` (``System.mass``, see :func:`lumped_mass`) are added,

.. math::  r(x) = f_{int}(x) - \lambda_{n+1} f_{ext} + \frac{c}{\Delta\tau} M^*(x - x_n),
           \qquad K = K_T + \frac{c}{\Delta\tau} M^* ,

so an unstable state creeps (instead of jumping) towards a stable one; at the final
load the state settles in pseudo time, then :math:`c \to 0` is released to a true
static equilibrium whose stability is checked by the lowest eigenvalues of the tangent
(:func:`stability`).

**Linear solver** (:class:`LinearSolver`): PARDISO (``pip install 'skwrinkle[fast]'``)
when installed, scipy's SuperLU otherwise; symmetric factorisations for symmetric
matrices (with the count of negative pivots, the inertia), and PARDISO's symbolic
analysis reused while the sparsity pattern stays the same.
"""
from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import json
import os
import time
import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import __version__

LINEAR_SOLVER_NAMES = ("auto", "pardiso", "scipy")
CHECKPOINT_FORMAT = 1
#: up to this many unknowns eigenvalues are counted densely (stability, inertia)
DENSE_EIGENVALUE_LIMIT = 600
#: the bisection of :func:`least_stable_damping` counts negative eigenvalues densely up
#: to this size when the factorisation does not give the inertia (4000: 47 s here with
#: the machine busy)
DENSE_INERTIA_LIMIT = 4000

# ============================================================================ linear solvers


def available_linear_solvers() -> list[str]:
    """Names of the sparse direct solvers usable here, fastest first."""
    names = ["scipy"]
    if importlib.util.find_spec("pypardiso") is not None:
        names.insert(0, "pardiso")
    return names


@dataclass(frozen=True)
class SolverStats:
    """What a :class:`LinearSolver` did: counts and wall-clock seconds of the symbolic
    analyses (ordering), numerical factorisations and solves. SuperLU orders and
    factorises in one call: its analyses are counted, their time is in
    ``factor_seconds``."""

    analyses: int = 0
    factorizations: int = 0
    symmetric_factorizations: int = 0
    solves: int = 0
    analysis_seconds: float = 0.0
    factor_seconds: float = 0.0
    solve_seconds: float = 0.0


class Factorization:
    """A factorised matrix: ``solve(b)`` for any number of right-hand sides.

    ``negative_pivots`` is the number of negative pivots of a symmetric factorisation,
    which by Sylvester's law of inertia equals the number of negative eigenvalues of the
    matrix; None when not known (unsymmetric LU, or SuperLU had to pivot off the
    diagonal of a matrix too large to count its eigenvalues densely)."""

    def __init__(self, solver: "LinearSolver", n: int, symmetric: bool, solve, inertia):
        self._solver, self.n, self.symmetric = solver, n, symmetric
        self._solve, self._inertia, self._negative = solve, inertia, None

    def solve(self, b: np.ndarray) -> np.ndarray:
        b = np.asarray(b, dtype=float)
        if b.shape[0] != self.n:
            raise ValueError(f"b must have {self.n} rows, got shape {b.shape}")
        t0 = time.perf_counter()
        x = self._solve(b)
        self._solver._count(solves=1, solve_seconds=time.perf_counter() - t0)
        return x

    @property
    def negative_pivots(self) -> int | None:
        if self._negative is None and self._inertia is not None:
            self._negative = self._inertia()
            self._inertia = None
        return None if self._negative is None or self._negative < 0 else self._negative


class LinearSolver:
    r"""The sparse direct solver of skwrinkle: ``solve(A, b)`` (also callable as
    ``solver(A, b)``), or ``factorize(A)`` to solve several right-hand sides.

    ``name``: 'auto' (PARDISO when installed, else scipy), 'pardiso' or 'scipy'.
    ``symmetric``: 'auto' detects :math:`\max|A - A^T| \le` ``symmetry_tolerance``
    :math:`\max|A|` for each matrix, True trusts the caller, False always uses LU.

    - scipy: SuperLU; symmetric matrices use its symmetric mode (minimum degree on
      :math:`A + A^T`, diagonal pivots preferred), about 3.5x faster and half the fill
      of the default LU on shell tangents.
    - pardiso: unsymmetric LU (mtype 11), or for symmetric matrices the upper triangle
      with Bunch-Kaufman :math:`LDL^T` (mtype -2, indefinite allowed) or Cholesky
      (mtype 2, ``positive_definite=True``, which fails on indefinite matrices). The
      symbolic analysis (phase 11) is redone only when the sparsity pattern changes
      (``reuse_analysis``); Newton's tangents keep their pattern.

    ``inertia`` is the number of negative pivots (negative eigenvalues) of the last
    factorised matrix when the factorisation was symmetric, else None. ``stats`` counts
    analyses, factorisations, solves and their seconds. Every instance has its own
    state; none is shared.
    """

    def __init__(self, name: str = "auto", *, symmetric: bool | str = "auto",
                 positive_definite: bool = False, reuse_analysis: bool = True,
                 symmetry_tolerance: float = 1e-10):
        if name not in LINEAR_SOLVER_NAMES:
            raise ValueError(f"linear solver {name!r} is not known: choose one of "
                             f"{LINEAR_SOLVER_NAMES}")
        if symmetric not in ("auto", True, False):
            raise ValueError(f"symmetric must be 'auto', True or False, got {symmetric!r}")
        if not symmetry_tolerance >= 0:
            raise ValueError(f"symmetry_tolerance must be >= 0, got {symmetry_tolerance}")
        installed = available_linear_solvers()
        if name == "pardiso" and "pardiso" not in installed:
            raise ValueError("linear solver 'pardiso' is not installed here "
                             f"(pip install 'skwrinkle[fast]'); available: {installed}")
        backend = None
        if name in ("auto", "pardiso") and "pardiso" in installed:
            try:
                backend = _PardisoBackend(positive_definite, reuse_analysis)
            except (ImportError, OSError) as err:     # pypardiso present but MKL not found
                if name == "pardiso":
                    raise ValueError(f"linear solver 'pardiso' cannot start: {err}") from err
        self._backend = backend or _ScipyBackend()
        self.name = self._backend.name
        self.symmetric = symmetric
        self.positive_definite = positive_definite
        self.reuse_analysis = reuse_analysis
        self.symmetry_tolerance = symmetry_tolerance
        self._stats = SolverStats()
        self._last: Factorization | None = None

    def __repr__(self):
        return (f"LinearSolver({self.name!r}, symmetric={self.symmetric!r}, "
                f"positive_definite={self.positive_definite}, "
                f"reuse_analysis={self.reuse_analysis})")

    def is_symmetric(self, A: sp.spmatrix) -> bool:
        """Whether A is treated as symmetric (see ``symmetric``)."""
        if self.symmetric != "auto":
            return bool(self.symmetric)
        if A.nnz == 0:
            return True
        A = sp.csr_matrix(A)
        if not A.has_canonical_format:              # never change the caller's matrix
            A = A.copy()
            A.sum_duplicates()
        At = A.T.tocsr()                            # canonical: sorted, no duplicates
        tolerance = self.symmetry_tolerance * _max_abs(A.data)
        if np.array_equal(At.indptr, A.indptr) and np.array_equal(At.indices, A.indices):
            return _max_abs(A.data, At.data) <= tolerance
        return bool(abs(A - At).max() <= tolerance)

    def factorize(self, A) -> Factorization:
        """Factorise the square sparse matrix A (any scipy format)."""
        A = sp.csr_matrix(A, dtype=float)
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"A must be square, got shape {A.shape}")
        A.sum_duplicates()
        A.sort_indices()
        symmetric = self.is_symmetric(A)
        self._last = None                                 # free the previous factors first
        self._last = self._backend.factorize(self, _with_full_diagonal(A), symmetric)
        return self._last

    def solve(self, A, b: np.ndarray) -> np.ndarray:
        """x with A x = b."""
        return self.factorize(A).solve(b)

    __call__ = solve

    @property
    def inertia(self) -> int | None:
        """Negative pivots of the last factorisation (None if unknown)."""
        return None if self._last is None else self._last.negative_pivots

    @property
    def stats(self) -> SolverStats:
        return self._stats

    def _count(self, **increments):
        s = self._stats
        self._stats = dataclasses.replace(
            s, **{k: getattr(s, k) + v for k, v in increments.items()})


def linear_solver(name: str = "auto", **options) -> LinearSolver:
    """A :class:`LinearSolver`, callable as ``solve(A, b)``: 'pardiso' (Intel MKL, the
    ``fast`` extra), 'scipy' (SuperLU) or 'auto' (the fastest installed)."""
    return LinearSolver(name, **options)


def _max_abs(a: np.ndarray, b: np.ndarray | None = None, block: int = 1 << 16) -> float:
    """max |a - b| (or max |a|) block by block: temporaries of 1e7 entries cost more in
    page faults than in arithmetic."""
    return max((float(np.abs(a[i:i + block] - (0.0 if b is None else b[i:i + block])).max())
                for i in range(0, a.size, block)), default=0.0)


def _upper_triangle(A: sp.csr_matrix) -> sp.csr_matrix:
    """The upper triangle of a CSR matrix with sorted indices (what PARDISO's symmetric
    modes read), by a mask on its arrays (scipy's ``triu`` goes through COO)."""
    n = A.shape[0]
    rows = np.repeat(np.arange(n), np.diff(A.indptr))
    keep = A.indices >= rows
    indptr = np.zeros(n + 1, dtype=A.indptr.dtype)
    np.cumsum(np.bincount(rows[keep], minlength=n), out=indptr[1:])
    return sp.csr_matrix((A.data[keep], A.indices[keep], indptr), shape=A.shape)


def _with_full_diagonal(A: sp.csr_matrix) -> sp.csr_matrix:
    """A with every diagonal entry stored (explicit zeros where missing): PARDISO's
    symmetric modes require them, and an empty row must not reach it."""
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    has = np.zeros(A.shape[0], dtype=bool)
    has[rows[A.indices == rows]] = True
    if has.all():
        return A
    missing = np.flatnonzero(~has)
    coo = A.tocoo()
    B = sp.csr_matrix((np.r_[coo.data, np.zeros(missing.size)],
                       (np.r_[coo.row, missing], np.r_[coo.col, missing])), shape=A.shape)
    B.sort_indices()
    return B


class _ScipyBackend:
    name = "scipy"

    def factorize(self, owner: LinearSolver, A: sp.csr_matrix, symmetric: bool):
        t0 = time.perf_counter()
        try:
            if symmetric:
                lu = spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.001,
                               options={"SymmetricMode": True})
            else:
                lu = spla.splu(A.tocsc())
        except RuntimeError as err:                         # "Factor is exactly singular"
            raise np.linalg.LinAlgError(f"scipy SuperLU: {err}") from err
        owner._count(analyses=1, factorizations=1, symmetric_factorizations=int(symmetric),
                     factor_seconds=time.perf_counter() - t0)

        def negative_pivots():
            # P A P^T = L U with the same P on both sides: U = D L^T, inertia(A) = inertia(D)
            if np.array_equal(lu.perm_r, lu.perm_c):
                return int(np.count_nonzero(lu.U.diagonal() < 0))
            if A.shape[0] <= DENSE_EIGENVALUE_LIMIT:     # pivoted off the diagonal: count
                return int(np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0))
            return -1

        return Factorization(owner, A.shape[0], symmetric, lu.solve,
                             negative_pivots if symmetric else None)


class _PardisoBackend:
    """pypardiso's PyPardisoSolver driven phase by phase: 11 analysis, 22 numerical
    factorisation, 33 solve (iparm(23): number of negative pivots of LDL^T)."""

    name = "pardiso"

    def __init__(self, positive_definite: bool, reuse_analysis: bool):
        import pypardiso
        self._pypardiso = pypardiso
        self.positive_definite, self.reuse_analysis = positive_definite, reuse_analysis
        self._handles = {}          # mtype -> (PyPardisoSolver, pattern or None)
        self.generation = 0
        self._handle(11)                                       # fail early if MKL is missing

    def _handle(self, mtype):
        if mtype not in self._handles:
            handle = self._pypardiso.PyPardisoSolver(mtype=mtype)
            # pypardiso searches the whole environment for mkl_rt (~0.5 s) unless told
            # where it is, through its documented variable: tell the next solvers
            os.environ.setdefault("PYPARDISO_MKL_RT", handle.libmkl._name)
            self._handles[mtype] = (handle, None)
        return self._handles[mtype]

    def __del__(self):
        for handle, pattern in getattr(self, "_handles", {}).values():
            if pattern is not None:
                try:
                    handle.set_phase(-1)
                    handle._call_pardiso(sp.csr_matrix((0, 0)), np.zeros(0))
                except Exception:                               # interpreter shutdown
                    pass

    def _call(self, handle, phase, M, b):
        handle.set_phase(phase)
        try:
            return handle._call_pardiso(M, b)
        except self._pypardiso.pardiso_wrapper.PyPardisoError as err:
            hint = (" (error -4 with positive_definite=True: the matrix is not positive "
                    "definite)" if err.value == -4 and handle.mtype == 2 else "")
            raise np.linalg.LinAlgError(f"PARDISO mtype {handle.mtype} phase {phase}: "
                                        f"error {err.value}{hint}") from err

    def factorize(self, owner: LinearSolver, A: sp.csr_matrix, symmetric: bool):
        mtype = (2 if self.positive_definite else -2) if symmetric else 11
        M = _upper_triangle(A) if symmetric else A
        handle, pattern = self._handle(mtype)
        dummy = np.zeros((A.shape[0], 1), order="F")
        same = (pattern is not None and self.reuse_analysis
                and np.array_equal(pattern[0], M.indptr) and np.array_equal(pattern[1], M.indices))
        t0 = time.perf_counter()
        if not same:
            self._call(handle, 11, M, dummy)
            self._handles[mtype] = (handle, (M.indptr.copy(), M.indices.copy()))
        t1 = time.perf_counter()
        self._call(handle, 22, M, dummy)
        t2 = time.perf_counter()
        owner._count(analyses=int(not same), factorizations=1,
                     symmetric_factorizations=int(symmetric),
                     analysis_seconds=t1 - t0, factor_seconds=t2 - t1)
        negative = int(handle.get_iparm(23)) if symmetric else None
        self.generation += 1
        generation = self.generation

        def solve(b):
            if generation != self.generation:
                raise RuntimeError("this PARDISO factorisation was replaced by a later "
                                   "factorize(); factorise the matrix again")
            x = self._call(handle, 33, M, np.asfortranarray(b.reshape(b.shape[0], -1)))
            return x.reshape(b.shape)

        return Factorization(owner, A.shape[0], symmetric, solve,
                             (lambda: negative) if symmetric else None)


def _as_solver(solve) -> Callable:
    """None -> a new LinearSolver('auto'); a name -> LinearSolver(name); else as given."""
    if solve is None:
        return LinearSolver()
    if isinstance(solve, str):
        return LinearSolver(solve)
    if not callable(solve):
        raise TypeError(f"solve must be a LinearSolver, a solver name {LINEAR_SOLVER_NAMES} "
                        f"or a function solve(A, b), got {type(solve).__name__}")
    return solve


# ============================================================================ problems

@dataclass
class System:
    r"""A nonlinear static problem f_int(x) = lam * external with x[fixed] = lam * prescribed.

    ``internal(x)`` returns (f_int, K_T). ``prescribed`` holds the values of the fixed
    dofs at lam = 1 (zeros if omitted). Optional, for stabilised runs and energy reports:
    ``mass``, the lumped unit-density mass :math:`M^*_{ii}` per dof (zero on rotations
    and other non-translational unknowns; see :func:`lumped_mass`), and ``energy(x)``,
    the strain energy (without it the strain energy is the trapezoidal work of the
    internal forces along the path). ``gradient``: a symmetric positive semi-definite
    matrix G (e.g. :math:`t\int\nabla w\cdot\nabla\hat w\,dA` of the deflections,
    :meth:`skwrinkle.shell.ShellModel.deflection_gradient`) for a damping
    :math:`M^* + \ell^2 G` that weighs short waves more
    (``Stabilisation.gradient_length`` :math:`\ell`)."""

    ndofs: int
    internal: Callable[[np.ndarray], tuple[np.ndarray, sp.spmatrix]]
    external: np.ndarray
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    prescribed: np.ndarray | None = None
    mass: np.ndarray | None = None
    energy: Callable[[np.ndarray], float] | None = None
    gradient: sp.spmatrix | None = None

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
        if self.energy is not None and not callable(self.energy):
            raise TypeError(f"energy must be a function energy(x) -> float, got "
                            f"{type(self.energy).__name__}")
        self.free = np.setdiff1d(np.arange(self.ndofs), self.fixed)

    def reactions(self, x: np.ndarray, lam: float = 1.0) -> np.ndarray:
        """Support reactions f_int - lam f_ext at the fixed dofs."""
        f, _ = self.internal(x)
        return (f - lam * self.external)[self.fixed]

    def residual_norm(self, x: np.ndarray, lam: float = 1.0) -> float:
        """Norm of the out-of-balance force f_int - lam f_ext on the free dofs."""
        f, _ = self.internal(x)
        return float(np.linalg.norm((f - lam * self.external)[self.free]))


def lumped_mass(basis, translations=None, *, thickness: float = 1.0,
                ndofs: int | None = None) -> np.ndarray:
    r"""Lumped unit-density mass :math:`M^*_{ii}` (density 1, times ``thickness``) for
    the translational dofs, for :attr:`System.mass`.

    Row-sum lumping fails for quadratic elements (vertex masses vanish), so the
    diagonal is lumped element by element after Hinton, Rock and Zienkiewicz (HRZ):

    .. math::  M^*_{ii} = \sum_e t\,|e|\, \frac{\int_e \phi_i^2}{\sum_{j \in e,\,
               \mathrm{comp}(j)=\mathrm{comp}(i)} \int_e \phi_j^2},

    which for P1 and Q1 is the usual share of the element area per vertex.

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
        mass[:basis.N] = _hrz(basis) * thickness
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
        mass[dofs] += _hrz(scalar[dofs.size]) * thickness
    return mass


def _hrz(basis) -> np.ndarray:
    """HRZ-lumped mass (density 1, thickness 1) of a Lagrange basis, per dof."""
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


# ============================================================================ Newton

class NonConvergenceError(RuntimeError):
    """Newton or the load stepping could not go on. ``x`` and ``load_factor`` hold the
    last converged state, ``table`` the increments done so far."""

    def __init__(self, message, x, load_factor, table):
        super().__init__(message)
        self.x, self.load_factor, self.table = x, load_factor, table


@dataclass(frozen=True)
class NewtonResult:
    x: np.ndarray
    converged: bool
    residuals: list       # residual norm (free dofs) before each update
    reason: str = ""
    internal_force: np.ndarray | None = None    # f_int(x) of the converged x
    negative_pivots: int | None = None          # of the last tangent factorised
    stalled: int = 0                            # final iterations spent at the floor
    line_searches: int = 0                      # updates the line search shortened
    factorisations: int = 0                     # of trust_region_newton (several per update)

    @property
    def iterations(self) -> int:
        return len(self.residuals) - 1 if self.converged else len(self.residuals)


#: iterations without the residual halving after which Newton accepts its floor
_STALL = 3


def _floor_note(norm: float, scale: float, rtol: float) -> str:
    return (f"converged where the residual stopped falling ({norm / scale:.1e} of the force "
            f"scale, rtol {rtol:g})")


def _force_scale(system: System, r: np.ndarray, lam: float) -> float:
    """The forces a residual r = f_int - lam f_ext is measured against: the applied
    load and the support reactions."""
    return max(abs(lam) * np.linalg.norm(system.external), np.linalg.norm(r[system.fixed]))


def newton(system: System, x: np.ndarray, lam: float = 1.0, *, rtol: float = 1e-8,
           atol: float = 1e-12, max_iter: int = 25, solve=None,
           viscosity: np.ndarray | None = None,
           reference: np.ndarray | None = None, floor_rtol: float = 1e-6,
           min_iter: int = 0, line_search: bool = False, rate_check: int = 0) -> NewtonResult:
    r"""Newton's method at a fixed load factor: :math:`K_T \Delta x = -r` on the free dofs,
    converged when :math:`\|r\| \le` ``rtol`` times the force scale (applied loads and
    reactions) or below ``atol``. Does not raise: the result says whether it converged.

    Floor: on large, stiff models (a steel pin beside a 2 um shell, ~5e5 unknowns) the
    residual was seen to stop falling just above ``rtol`` times a small load (the limit
    of the arithmetic, of assembly or solve). When it has not halved in three
    iterations and is below ``floor_rtol`` times the force scale, the state is accepted
    and ``reason`` says so.

    With ``viscosity`` :math:`v = (c/\Delta\tau) M^*` (one value per dof, or a sparse
    symmetric matrix V) and the state ``reference`` :math:`x_n` of the last increment,
    the viscous force :math:`v\odot(x - x_n)` (or :math:`V(x - x_n)`) joins the residual
    and :math:`\mathrm{diag}(v)` (or V) the tangent.
    ``solve``: a :class:`LinearSolver`, a solver name or a function ``solve(A, b)``.
    ``min_iter``: updates made even when the residual already meets the tolerance (a
    damped step from a state at rest on an unstable equilibrium must still be taken).

    ``line_search``: where the full update overshoots the minimum of the energy along
    it, :math:`|s(1)| > 0.8\,|s(0)|` with :math:`s(\alpha) = \Delta x\cdot
    r(x + \alpha\Delta x)`, take the step :math:`\alpha` at which s vanishes instead
    (Crisfield's line search, :func:`_line_search`). Near the solution the full step is
    always taken.

    ``rate_check`` k > 0: from iteration k on, give up when the rate of the last three
    iterations, :math:`\rho = (r_i / r_{i-3})^{1/3}`, predicts that the residual
    cannot reach the floor (or the tolerance) within ``max_iter`` iterations:
    :math:`r_i\,\rho^{\,n_{left}} > \max(` ``floor_rtol``, ``rtol`` :math:`)` times the
    force scale (ABAQUS's logarithmic rate check after :math:`I_R = 8` iterations).
    A wandering Newton then costs k iterations instead of ``max_iter``; quadratic
    convergence only lowers :math:`\rho`."""
    if not floor_rtol >= 0:
        raise ValueError(f"floor_rtol must be a number >= 0, got {floor_rtol}")
    if not (isinstance(rate_check, (int, np.integer)) and rate_check >= 0):
        raise ValueError(f"rate_check must be an integer >= 0 (0: off), got {rate_check!r}")
    solve = _as_solver(solve)
    x = np.array(x, dtype=float)
    x[system.fixed] = lam * system.prescribed
    free = system.free
    if viscosity is not None:
        if reference is None:
            raise ValueError("viscosity needs the reference state x_n (reference=...)")
        damped = (sp.csr_matrix(viscosity)[free][:, free] if sp.issparse(viscosity)
                  else sp.diags(np.asarray(viscosity, dtype=float)[free]).tocsr())
        reference_free = np.asarray(reference, dtype=float)[free]
    residuals, searches = [], 0

    def evaluate(x):
        f, K = system.internal(x)
        r = f - lam * system.external
        r_free = r[free] if viscosity is None else r[free] + damped @ (x[free] - reference_free)
        return f, K, r, r_free

    try:
        current = evaluate(x)
    except FloatingPointError as err:
        return NewtonResult(x, False, residuals, str(err))
    for _ in range(max_iter + 1):
        f, K, r, r_free = current
        norm = float(np.linalg.norm(r_free))
        scale = max(_force_scale(system, r, lam), np.linalg.norm(f[free]) if norm == 0 else 0.0)
        residuals.append(norm)
        if not np.isfinite(norm):
            return NewtonResult(x, False, residuals, "residual is not finite")
        met = norm <= max(rtol * scale, atol) and len(residuals) > min_iter
        stagnated = (not met and len(residuals) > _STALL and norm <= floor_rtol * scale
                     and min(residuals[-_STALL:]) > 0.5 * residuals[-_STALL - 1])
        if met or stagnated:
            negative = getattr(solve, "inertia", None) if len(residuals) > 1 else None
            reason = _floor_note(norm, scale, rtol) if stagnated else ""
            return NewtonResult(x, True, residuals, reason, internal_force=f,
                                negative_pivots=negative, stalled=_STALL if stagnated else 0,
                                line_searches=searches)
        if len(residuals) > max_iter:
            break
        if len(residuals) > 3 and norm > 1e3 * residuals[0] and norm > scale:
            return NewtonResult(x, False, residuals, "diverging")
        if rate_check and len(residuals) > max(rate_check, 3):
            rate = (norm / residuals[-4]) ** (1.0 / 3.0)
            left = max_iter + 1 - len(residuals)
            if norm * min(rate, 1.0) ** left > max(max(floor_rtol, rtol) * scale, atol):
                return NewtonResult(x, False, residuals,
                                    f"slow convergence: rate {rate:.2f} per iteration over the "
                                    f"last 3 cannot reach the tolerance within {max_iter} "
                                    "iterations",
                                    line_searches=searches)
        K = sp.csr_matrix(K)
        A = K[free][:, free]
        if viscosity is not None:
            A = A + damped
        try:
            dx = solve(A, -r_free)
        except np.linalg.LinAlgError as err:
            return NewtonResult(x, False, residuals, f"singular tangent ({err})")
        if not np.all(np.isfinite(dx)):
            return NewtonResult(x, False, residuals, "singular tangent")
        trial = x.copy()
        trial[free] += dx
        try:
            after = evaluate(trial)
        except FloatingPointError as err:
            if not line_search:
                return NewtonResult(trial, False, residuals, str(err))
            after = None
        if line_search:
            alpha, after = _line_search(evaluate, x, free, dx, float(dx @ r_free), after)
            if after is None:
                return NewtonResult(x, False, residuals, "no finite residual along the update",
                                    line_searches=searches)
            if alpha < 1.0:
                searches += 1
                trial = x.copy()
                trial[free] += alpha * dx
        x, current = trial, after
    return NewtonResult(x, False, residuals, f"no convergence in {max_iter} iterations",
                        line_searches=searches)


def _line_search(evaluate, x, free, dx, s0, full, *, ratio: float = 0.8, trials: int = 5,
                 smallest: float = 0.05):
    r"""Crisfield's line search along a Newton update :math:`\Delta x` from x:
    :math:`s(\alpha) = \Delta x\cdot r(x + \alpha\Delta x)`, the derivative of the
    energy along the update (:math:`s(0) < 0` when the tangent is positive definite).
    The full step is kept when :math:`|s(1)| \le` ``ratio`` :math:`|s(0)|`, or when
    :math:`s(0) \ge 0` or :math:`s(1) < 0` (no minimum before the full step);
    otherwise the root of s is bracketed between the last step with :math:`s < 0` and
    the last with :math:`s > 0` (or no finite residual) and found by the Illinois
    variant of regula falsi, at most ``trials`` times, no shorter than ``smallest``.
    ``full``: the evaluation at :math:`\alpha = 1` (None if it failed). Returns
    :math:`\alpha` and the evaluation there (the one of least :math:`|s|` tried)."""
    def slope(evaluation):
        value = np.nan if evaluation is None else float(dx @ evaluation[3])
        return value if np.isfinite(value) else np.nan

    s1 = slope(full)
    if s0 >= 0 or s1 < 0 or abs(s1) <= ratio * abs(s0):
        return 1.0, full
    lo, s_lo, hi, s_hi = 0.0, s0, 1.0, s1
    best, best_slope, side = (1.0, full), abs(s1) if np.isfinite(s1) else np.inf, 0
    for _ in range(trials):
        alpha = (lo + (hi - lo) * s_lo / (s_lo - s_hi) if np.isfinite(s_hi)
                 else 0.5 * (lo + hi))                 # hi gave no finite residual: bisect
        alpha = float(np.clip(alpha, max(smallest, lo + 0.01 * (hi - lo)), hi - 0.01 * (hi - lo)))
        trial = x.copy()
        trial[free] += alpha * dx
        try:
            evaluation = evaluate(trial)
        except FloatingPointError:
            evaluation = None
        s = slope(evaluation)
        if np.isfinite(s) and (abs(s) < best_slope or not np.isfinite(best_slope)):
            best, best_slope = (alpha, evaluation), abs(s)
        if np.isfinite(s) and abs(s) <= ratio * abs(s0):
            break
        if np.isfinite(s) and s < 0:
            lo, s_lo = alpha, s
            s_hi = 0.5 * s_hi if side == -1 and np.isfinite(s_hi) else s_hi   # Illinois
            side = -1
        else:
            hi, s_hi = alpha, s
            s_lo = 0.5 * s_lo if side == 1 else s_lo
            side = 1
        if alpha <= smallest:
            break
    return best


def trust_region_newton(system: System, x: np.ndarray, lam: float = 1.0, *, damping,
                        shift: float = 0.0, rtol: float = 1e-8, atol: float = 1e-12,
                        max_iter: int = 3000, solve=None, floor_rtol: float = 1e-6,
                        progress: Callable[[int, float, float, float], None] | None = None
                        ) -> NewtonResult:
    r"""A stable static equilibrium at a fixed load factor: a local minimum of the
    potential :math:`\Pi(x) = E(x) - \lambda f\cdot x` (``system.energy`` E), found
    from any state, also from an unstable one, by Newton's method with a shift.

    - Update: :math:`(K_T + \sigma D)\,\Delta x = -r` on the free dofs, with
      ``damping`` D (the lumped mass as a vector, or a matrix such as
      :math:`M^* + \ell^2 G`): a damped step of pseudo time :math:`c/\sigma`. Dofs D
      does not weigh (rotations) get their tangent's diagonal, scaled to D's
      (Marquardt's scaling), so that a large shift shortens every component.
    - Shift :math:`\sigma \ge 0` (a trust region): raised tenfold while
      :math:`K_T + \sigma D` has negative pivots, fourfold while the update lowers
      :math:`\Pi` by less than a hundredth of the quadratic model's
      :math:`-r\cdot\Delta x - \tfrac12\Delta x^T K_T\Delta x` (:math:`\rho` < 0.01);
      quartered after an update with :math:`\rho > 0.75`, and 0 once negligible
      (1e-12 of the diagonals' ratio): near a stable minimum the iteration is plain
      Newton, quadratically convergent. Where :math:`\Pi` cannot tell two states
      apart (round-off), the residual decides, and Newton's own step is tried first.
    - After a shifted update with :math:`\rho > 0.75` the step is doubled along the
      same direction while :math:`\Pi` falls (energies only, no factorisation): on
      the nearly slack corner of Fig. 14 (LM1, 0.06 N) the first increment took 491
      updates instead of 733, the next ones 17 and 13 instead of 142 and 71.
    - Converged when the residual meets ``rtol`` times the force scale (or ``atol``),
      or stalls below ``floor_rtol`` (as :func:`newton`), and the undamped tangent is
      positive definite. A state that meets the tolerance on a saddle moves along its
      most unstable mode, :math:`K\phi = \mu D\phi` with the least :math:`\mu < 0`,
      to the lowest :math:`\Pi` on that line, and the iteration goes on.

    Needs ``system.energy`` and a solver that reports the inertia (a
    :class:`LinearSolver` or a solver name). ``shift``: the first :math:`\sigma`
    (e.g. :math:`c/\Delta\tau` of the damped step the state comes from).
    ``progress(update, sigma, residual, potential)``, if given, is called after every
    update (the residual relative to the force scale). Does not raise for
    non-convergence: the result says why."""
    if system.energy is None:
        raise ValueError("trust_region_newton needs system.energy (it minimises the potential)")
    if not (np.isfinite(shift) and shift >= 0):
        raise ValueError(f"shift must be a number >= 0, got {shift}")
    if not (isinstance(max_iter, (int, np.integer)) and max_iter >= 1):
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    if solve is not None and not isinstance(solve, (str, LinearSolver)):
        raise ValueError("trust_region_newton needs the inertia of its matrices: give solve "
                         "as a LinearSolver or a solver name, not a function")
    solver = solve if isinstance(solve, LinearSolver) else LinearSolver(solve or "auto")
    free = system.free
    D = (sp.csr_matrix(damping, dtype=float) if sp.issparse(damping)
         else sp.diags(np.asarray(damping, dtype=float)).tocsr())
    if D.shape != (system.ndofs, system.ndofs):
        raise ValueError(f"damping must be a vector of {system.ndofs} values or a "
                         f"({system.ndofs}, {system.ndofs}) matrix, got shape {D.shape}")
    D = D[free][:, free]
    external = lam * system.external
    x = np.array(x, dtype=float)
    x[system.fixed] = lam * system.prescribed

    def potential_of(x):
        return float(system.energy(x)) - float(external[free] @ x[free])

    def evaluate(x):
        f, K = system.internal(x)
        r = f - external
        potential = potential_of(x)
        if not (np.isfinite(potential) and np.all(np.isfinite(r[free]))):
            raise FloatingPointError("the potential or the residual is not finite")
        return f, sp.csr_matrix(K)[free][:, free], r, potential

    def factorize(A):
        try:
            factors = solver.factorize(A)
        except np.linalg.LinAlgError:
            return None, -1
        negative = factors.negative_pivots
        if negative is None:
            raise ValueError(f"trust_region_newton needs the inertia of K + sigma D: the solver "
                             f"{solver.name!r} does not report it for this matrix "
                             "(use the 'pardiso' solver)")
        return factors, negative

    try:
        f, K, r, potential = evaluate(x)
    except FloatingPointError as err:
        return NewtonResult(x, False, [], str(err))
    d_K, d_D = np.abs(K.diagonal()), D.diagonal()
    weighted = d_D > 0
    ratio = float(np.median(d_D[weighted] / np.maximum(d_K[weighted], 1e-300))
                  if weighted.any() else 1.0)
    if not weighted.all():                     # massless dofs (rotations): Marquardt's weight
        d_K = np.where(d_K > 0, d_K, d_K.mean() or 1.0)
        D = (D + sp.diags(np.where(weighted, 0.0, ratio * d_K))).tocsr()
    negligible = 1e-12 / ratio
    sigma, residuals, factorisations = float(shift), [], 0
    for _ in range(max_iter + 1):
        norm = float(np.linalg.norm(r[free]))
        scale = max(_force_scale(system, r, lam), np.linalg.norm(f[free]) if norm == 0 else 0.0)
        residuals.append(norm)
        met = norm <= max(rtol * scale, atol)
        stagnated = (not met and len(residuals) > _STALL and norm <= floor_rtol * scale
                     and min(residuals[-_STALL:]) > 0.5 * residuals[-_STALL - 1])
        if met or stagnated:
            _, negative = factorize(K)
            factorisations += 1
            if negative == 0:
                reason = _floor_note(norm, scale, rtol) if stagnated else ""
                return NewtonResult(x, True, residuals, reason, internal_force=f,
                                    negative_pivots=0, stalled=_STALL if stagnated else 0,
                                    factorisations=factorisations)
            escaped, factorisations = _leave_saddle(K, D, x, free, potential_of, solver,
                                                    max(sigma, negligible), factorisations)
            if escaped is None:
                return NewtonResult(x, False, residuals, "an equilibrium, but not a stable one: "
                                    f"{negative} negative pivots, and no descent along its "
                                    "most unstable mode", factorisations=factorisations)
            x = escaped
            f, K, r, potential = evaluate(x)
            continue
        if len(residuals) > max_iter:
            break
        plain_tried = False
        for _ in range(200):                     # shifts tried for this update
            factors, negative = factorize(K + sigma * D if sigma > 0 else K)
            factorisations += 1
            if negative != 0:                    # indefinite (or singular): shift more
                sigma = max(10 * sigma, negligible)
                continue
            dx = -factors.solve(r[free])
            predicted = -float(r[free] @ dx) - 0.5 * float(dx @ (K @ dx))
            trial = x.copy()
            trial[free] += dx
            try:
                after = evaluate(trial)
            except FloatingPointError:
                sigma = max(4 * sigma, negligible)
                continue
            lowered = potential - after[3]
            rho = lowered / predicted if predicted > 0 else -np.inf
            roundoff = abs(lowered) <= 1e-12 * max(abs(potential), 1e-300)
            if rho >= 0.01 or (roundoff and np.linalg.norm(after[2][free]) < norm):
                break
            if roundoff and sigma > 0 and not plain_tried:    # Pi cannot tell: try Newton's
                sigma, plain_tried = 0.0, True
                continue
            sigma = max(4 * sigma, negligible)
        else:
            if norm <= floor_rtol * scale and factorize(K)[1] == 0:
                return NewtonResult(x, True, residuals, _floor_note(norm, scale, rtol),
                                    internal_force=f, negative_pivots=0,
                                    stalled=_STALL, factorisations=factorisations + 1)
            return NewtonResult(x, False, residuals, f"no shift up to {sigma:.1e} gave an update "
                                f"that lowers the potential (residual {norm / scale:.1e} of the "
                                "force scale)", factorisations=factorisations)
        if rho > 0.75 and sigma > 0:          # the shift held the step back: go on along it
            scale_up, best = 1.0, after[3]
            for _ in range(10):
                longer = x.copy()
                longer[free] += 2 * scale_up * dx
                value = potential_of(longer)
                if not value < best:
                    break
                scale_up, best, trial = 2 * scale_up, value, longer
            if scale_up > 1:
                try:
                    after = evaluate(trial)
                except FloatingPointError:
                    pass
        x, (f, K, r, potential) = trial, after
        if progress is not None:
            progress(len(residuals), sigma, float(np.linalg.norm(r[free])) / scale, potential)
        if rho > 0.75 or roundoff:
            sigma = 0.25 * sigma if sigma > 4 * negligible else 0.0
        elif rho < 0.25:
            sigma *= 4
    return NewtonResult(x, False, residuals, f"no convergence in {max_iter} updates",
                        factorisations=factorisations)


def _definite_shift(K, D, solver, shift: float, grow: float, tries: int):
    r"""The first :math:`s = shift\cdot grow^j`, j < ``tries``, with :math:`K + sD`
    positive definite: (s, K + sD, its factors, factorisations made); s is None if
    none is (or the solver cannot tell)."""
    for j in range(tries):
        A = (K + shift * D).tocsr()
        try:
            factors = solver.factorize(A)
        except np.linalg.LinAlgError:
            factors = None
        if factors is not None and factors.negative_pivots == 0:
            return shift, A, factors, j + 1
        shift *= grow
    return None, None, None, tries


def _leave_saddle(K, D, x, free, potential, solver, shift, factorisations):
    """From an unstable equilibrium x, the state of least potential along its most
    unstable mode (None if neither side lowers it), and the factorisations counted."""
    shift, A, factors, made = _definite_shift(K, D, solver, shift, 10.0, 60)
    factorisations += made
    if shift is None:
        return None, factorisations
    try:
        mu, modes = _lowest_modes(A, D, factors, shift, 1)
    except (np.linalg.LinAlgError, spla.ArpackNoConvergence, spla.ArpackError, ValueError):
        return None, factorisations
    phi = np.zeros(x.size)
    phi[free] = modes[:, 0]
    energy = potential(x)
    size = np.sqrt(max(float(x[free] @ (D @ x[free])), 0.0)) or 1.0
    moved, lowered = _lower_along(potential, x, phi, 1e-3 * size, energy)
    return (moved if mu[0] < 0 and lowered < energy else None), factorisations


def _lowest_modes(A, D, factors, shift: float, k: int):
    r"""The k lowest :math:`\mu` of :math:`K\phi = \mu D\phi` and their modes, from
    the positive definite :math:`A = K + sD` (s = ``shift``) and its ``factors``:
    all of them densely for small A, else shift-invert ARPACK."""
    n = A.shape[0]
    if n <= DENSE_EIGENVALUE_LIMIT:
        values, modes = scipy.linalg.eigh(A.toarray(), D.toarray())
    else:
        inverse = spla.LinearOperator((n, n), matvec=factors.solve, dtype=float)
        values, modes = spla.eigsh(A, k=min(k, n - 2), M=D, sigma=0.0, which="LM",
                                   OPinv=inverse, tol=1e-6,
                                   v0=np.random.default_rng(0).standard_normal(n))
    order = np.argsort(values)[:k]
    return values[order] - shift, modes[:, order]


def _lower_along(potential, x, phi, alpha, energy):
    r"""The step :math:`x \pm \alpha\phi` of least potential: the side whose first step
    lowers it more (near an equilibrium the slope says nothing), :math:`\alpha` divided
    by 8 until a side lowers it, then doubled while it falls. Returns the new state and
    its potential (x and ``energy`` if neither side lowers it)."""
    for _ in range(8):
        best, direction = min((potential(x + sign * alpha * phi), sign) for sign in (1.0, -1.0))
        if best < energy:
            break
        alpha *= 0.125
    else:
        return x, energy
    for _ in range(40):
        trial = potential(x + direction * 2 * alpha * phi)
        if not trial < best:
            break
        best, alpha = trial, 2 * alpha
    return x + direction * alpha * phi, best


# ============================================================================ stability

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
        low = ", ".join(f"{v:.4g}" for v in self.eigenvalues[:3])
        count = "?" if self.negative_eigenvalues is None else self.negative_eigenvalues
        return (f"{'stable' if self.stable else 'UNSTABLE'}: tangent eigenvalues "
                f"[{low}, ...], {count} negative ({self.method})")


class UnstableEquilibriumWarning(UserWarning):
    """The final state of a run is an equilibrium, but not a stable one."""


def stability(system: System, x: np.ndarray, *, count: int = 6, tolerance: float = 1e-12,
              solve=None) -> Stability:
    r"""The lowest eigenvalues of the tangent at ``x`` on the free dofs (its symmetric
    part :math:`\tfrac12(K + K^T)`, the Hessian of the energy).

    Small problems (at most :data:`DENSE_EIGENVALUE_LIMIT` free dofs): all eigenvalues,
    the lowest ``count`` reported. Large ones: the ``count`` eigenvalues nearest to the
    shift :math:`\sigma = -` ``tolerance`` :math:`\mathrm{median}|K_{ii}|` by ARPACK in
    shift-invert mode, with :math:`K - \sigma I` factorised once by ``solve`` (a
    :class:`LinearSolver`), whose negative pivots count the eigenvalues below
    :math:`\sigma` even when they are far from it."""
    if not (isinstance(count, (int, np.integer)) and count >= 1):
        raise ValueError(f"count must be an integer >= 1, got {count!r}")
    if not tolerance >= 0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance}")
    K = _free_hessian(system, x)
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
        solver = solve if isinstance(solve, LinearSolver) else LinearSolver(
            solve if isinstance(solve, str) else "auto")
        sigma = -threshold if threshold > 0 else -1e-12 * scale
        shifted = solver.factorize(K - sigma * sp.identity(n, format="csr"))
        inverse = spla.LinearOperator((n, n), matvec=shifted.solve, dtype=float)
        start = np.random.default_rng(0).standard_normal(n)
        eigenvalues = np.sort(spla.eigsh(K, k=min(count, n - 1), sigma=sigma, which="LM",
                                         OPinv=inverse, v0=start, return_eigenvectors=False))
        negative, method = shifted.negative_pivots, f"shift-invert ({solver.name})"
    stable = bool(eigenvalues[0] > threshold and (negative is None or negative == 0))
    return Stability(np.asarray(eigenvalues), negative, stable, scale, tolerance, method)


def _free_hessian(system: System, x) -> sp.csr_matrix:
    """The symmetric part of the tangent at x on the free dofs."""
    _, K = system.internal(np.asarray(x, dtype=float))
    K = sp.csr_matrix(K)[system.free][:, system.free]
    return ((K + K.T) * 0.5).tocsr()


def least_stable_damping(K, D, free=None, *, solve=None, upper: float = 1e9,
                         rtol: float = 0.01) -> float:
    r"""The least :math:`s \ge 0` with :math:`K + sD` positive definite on the ``free``
    dofs (all if None): the smallest :math:`c/\Delta\tau` at which a damped step with
    the damping matrix D stays stable at the state of K, i.e. the fastest growth rate of
    its unstable modes. Bisection on the inertia of symmetric factorisations (``solve``:
    a :class:`LinearSolver`, default scipy), to ``rtol``; ``inf`` if even ``upper``
    leaves a negative pivot (a mode D does not damp)."""
    solver = solve if isinstance(solve, LinearSolver) else LinearSolver(solve or "scipy")
    K, D = sp.csr_matrix(K), sp.csr_matrix(D)
    if free is not None:
        K, D = K[free][:, free], D[free][:, free]

    def definite(s):
        A = (K + s * D).tocsc()
        try:
            negative = solver.factorize(A).negative_pivots
        except np.linalg.LinAlgError:                      # exactly singular: not definite
            return False
        if negative is None and A.shape[0] <= DENSE_INERTIA_LIMIT:    # pivoted: count
            negative = int(np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0))
        if negative is None:
            raise ValueError(f"the inertia of a {A.shape[0]}-dof matrix is not known to solver "
                             f"{solver.name!r}: use solve='pardiso' (LDL^T) or a smaller problem")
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


# ============================================================================ load stepping

#: energy_extrapolation -> the power p of the first increment's pseudo time in c
_EXTRAPOLATION = {"none": 0, "linear": 1, "quadratic": 2}
#: Stabilisation.trust_region: where trust_region_newton takes over
TRUST_REGION_USES = ("off", "fallback", "always")


@dataclass(frozen=True)
class Stabilisation:
    r"""Viscous stabilisation in the manner of ABAQUS ``*STATIC, STABILIZE``.

    - Damping factor :math:`c`: ``damping_factor`` if given (applied from the first
      increment), else chosen after a first undamped increment so that, with that
      increment's motion, the dissipated energy is ``dissipated_energy_fraction``
      :math:`\eta` of its strain energy:
      :math:`c = \eta\,\Delta E_1\,\Delta\tau_1 / (\Delta x_1^T M^* \Delta x_1)`.
      For a linear first response that c is proportional to :math:`\Delta\tau_1` (a
      cut-back first increment gives a smaller c). ``energy_extrapolation`` "linear"
      or "quadratic" compares the dissipation instead with the strain energy
      extrapolated over the whole step, :math:`\Delta E_1/\Delta\tau_1^p` with p = 1 or 2
      (ABAQUS extrapolates; its manual does not say how), which multiplies c by
      :math:`1/\Delta\tau_1^p`; "linear" makes c independent of :math:`\Delta\tau_1`.
    - Stabilisation energy :math:`E_s = \sum (c/\Delta\tau)\,\Delta x^T M^* \Delta x`.
    - ``gradient_length`` :math:`\ell > 0` damps with :math:`M^* + \ell^2 G` instead of
      :math:`M^*` (``System.gradient`` G, a gradient form of the deflections). A
      compressed sheet's unstable modes grow at :math:`(Nk^2 - Dk^4)/(ct)` under
      :math:`M^*`, fastest at the shortest wave the mesh holds when the sheet is thin
      (and waves of the DKT slopes, which carry no mass, are not damped at all), so the
      stable pseudo-time step shrinks with the mesh size; with the gradient term the
      rate is :math:`(Nk^2 - Dk^4)/(ct(1 + \ell^2k^2)) < N/(ct\ell^2)` whatever the
      mesh (see :func:`least_stable_damping`).
      ``adaptive``: when :math:`E_s / E` exceeds ``energy_tolerance`` (ABAQUS ALLSDTOL)
      because of the last increment, the increment is redone with a smaller c (at most
      ``max_damping_reductions`` times; then it is accepted and flagged). When Newton
      fails, c is first raised tenfold (at most ``max_damping_increases`` times), then
      the increment is cut back. A raised c stays for the rest of the run and holds
      back every later instability (the modes grow at :math:`\mu/c`): on CM5 at 10 µm,
      c raised a hundredfold left its corner wrinkles 0.01 µm high at the full load
      instead of about 50 µm. ``max_damping_increases=0`` cuts back at once instead.
      A snap-through dissipates the energy it releases whatever c is: there the ratio
      can exceed the tolerance, and the table says so.
    - ``line_search``: Newton with Crisfield's line search (see :func:`newton`) in every
      step of the run. On LM5 at 2 µm it did not prevent Newton's failures.
    - ``newton_rate_check`` k > 0: every Newton solve of the run gives up from its k-th
      iteration on when its rate of convergence cannot reach the tolerance within
      ``max_iter`` (:func:`newton`'s ``rate_check``; 0: off, ABAQUS uses 8).
    - Instabilities: an increment whose damped tangent :math:`K + (c/\Delta\tau)M^*` has
      negative pivots is cut back (it would converge onto the unstable branch), unless
      it is no longer than ``accept_indefinite_below``; then it is accepted and flagged
      (0, the default: always cut back, down to ``min_increment``; ``math.inf``: never,
      as ABAQUS does). Where instabilities follow one another without end (a thin sheet
      wrinkling ever finer) the strict rule holds the increments at the growth time
      :math:`c/\mu` of the fastest mode; accepted lags are left to the settle stage and
      the stability check of the final state.
    - Settle: at the final load, stabilised steps in pseudo time (at most
      ``max_settle_steps``) while the undamped tangent has negative pivots and the
      state still moves, so a state that lags behind an instability reaches the
      stable branch. An unstable equilibrium (a perfect structure, or a state that
      accepted increments carried onto an unstable branch) does not move: it is left
      to the stability check, or, with ``saddle_kick`` :math:`\kappa > 0`, pushed off
      by a seeded random :math:`\delta x` with
      :math:`\|\delta x\|_{M^*} = \kappa\|x\|_{M^*}` (``saddle_kick_seed``) and
      settled again. Settling also goes on while the undamped residual (the viscous
      force) exceeds ``settle_tolerance`` of the force scale, so that the release
      starts near the equilibrium it releases to.
    - ``negative_curvature_modes`` k > 0: before each settle step whose undamped
      tangent is indefinite, the state is pushed along up to k of its most unstable
      modes, :math:`K\phi = \mu D\phi`, :math:`\mu < 0` (D the damping matrix),
      each by the step that lowers the potential energy most
      (:meth:`_Run.push_along_unstable_modes`). A damped step grows a mode only by
      :math:`(c/\Delta\tau)/(c/\Delta\tau + \mu)` and Newton limits
      :math:`c/\Delta\tau` from below, so slow modes otherwise take many steps (seen on
      CM5 at 10 µm: 208 → 47 negative pivots in five settle steps of 1–4 min, the
      corner wrinkles 22 µm high of about 50). Needs ``System.energy``.
    - Release: then ``release_steps`` steps with :math:`c \cdot`
      ``release_factor``:math:`^k`, and plain Newton to a true static equilibrium; if
      that fails, a gradual release (c halved, :math:`\Delta\tau` doubled per step,
      Newton tried after each).
    - ``trust_region``: "fallback" (the default): where the damped path fails for
      good, go on to stable static equilibria by :func:`trust_region_newton` (each
      update a damped step whose pseudo time is chosen by the drop of the potential
      energy): when a loading increment fails below ``min_increment``, the rest of the
      loading is static increments solved that way; when plain Newton cannot release
      the damping, before the gradual release. Runs that do not fail are unchanged.
      "always": every increment that way from the start, no viscous forces at all
      (the damping settings are not used); "off": neither. A nearly slack sheet (the
      corner of the paper's membrane at a tenth of its load) folds at loads far below
      those the damped increments can follow.
    """

    dissipated_energy_fraction: float = 2e-4
    energy_tolerance: float = 0.05
    damping_factor: float | None = None
    adaptive: bool = True
    max_damping_reductions: int = 5
    max_damping_increases: int = 2
    max_settle_steps: int = 100
    release_steps: int = 3
    release_factor: float = 0.1
    accept_indefinite_below: float = 0.0
    saddle_kick: float = 0.0
    saddle_kick_seed: int = 0
    settle_tolerance: float = 1e-3
    energy_extrapolation: str = "none"
    gradient_length: float = 0.0
    line_search: bool = False
    negative_curvature_modes: int = 0
    newton_rate_check: int = 0
    trust_region: str = "fallback"

    def __post_init__(self):
        for name in ("dissipated_energy_fraction", "energy_tolerance", "settle_tolerance"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a number > 0, got {value}")
        if not self.accept_indefinite_below >= 0:       # also refuses nan
            raise ValueError(f"accept_indefinite_below must be a load increment >= 0 "
                             f"(math.inf accepts all), got {self.accept_indefinite_below}")
        if self.energy_extrapolation not in _EXTRAPOLATION:
            raise ValueError(f"energy_extrapolation must be one of {list(_EXTRAPOLATION)}, "
                             f"got {self.energy_extrapolation!r}")
        if not (np.isfinite(self.gradient_length) and self.gradient_length >= 0):
            raise ValueError(f"gradient_length must be a length >= 0 (mm), got "
                             f"{self.gradient_length}")
        if not (np.isfinite(self.saddle_kick) and 0 <= self.saddle_kick < 1):
            raise ValueError(f"saddle_kick must lie in [0, 1) (0: no kick), got {self.saddle_kick}")
        if self.damping_factor is not None and not (np.isfinite(self.damping_factor)
                                                    and self.damping_factor > 0):
            raise ValueError(f"damping_factor must be None (automatic) or > 0, "
                             f"got {self.damping_factor}")
        for name in ("max_damping_reductions", "max_damping_increases", "max_settle_steps",
                     "release_steps", "negative_curvature_modes", "newton_rate_check"):
            value = getattr(self, name)
            if not (isinstance(value, (int, np.integer)) and value >= 0):
                raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        if self.trust_region not in TRUST_REGION_USES:
            raise ValueError(f"trust_region must be one of {TRUST_REGION_USES}, got "
                             f"{self.trust_region!r}")
        for name in ("adaptive", "line_search"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not 0 < self.release_factor < 1:
            raise ValueError(f"release_factor must lie in (0, 1), got {self.release_factor}")

    def changed(self) -> dict:
        """The settings that differ from the defaults (``Stabilisation(**changed())``
        rebuilds this one)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != f.default}

    def key(self) -> str:
        """A short hash of :meth:`changed`, for the names of cached results (a setting
        added later, at its default, leaves the keys alone)."""
        return hashlib.sha1(json.dumps(self.changed(), sort_keys=True).encode()).hexdigest()[:8]

    @classmethod
    def from_strings(cls, items) -> "Stabilisation":
        """From NAME=VALUE strings (command lines): numbers (inf allowed), integers,
        true/false, names; e.g. ``["gradient_length=2", "energy_extrapolation=linear"]``."""
        kinds = {f.name: str(f.type) for f in dataclasses.fields(cls)}
        options = {}
        for item in items:
            name, sep, text = str(item).partition("=")
            if not sep or name not in kinds:
                raise ValueError(f"stabilisation option {item!r}: give NAME=VALUE with NAME "
                                 f"one of {sorted(kinds)}")
            kind = kinds[name]
            if kind == "str":
                options[name] = text
            elif kind == "bool":
                if text.lower() not in ("true", "false"):
                    raise ValueError(f"{name} must be true or false, got {text!r}")
                options[name] = text.lower() == "true"
            elif kind == "int":
                options[name] = int(text)
            else:
                options[name] = None if text.lower() == "none" else float(text)
        return cls(**options)


@dataclass(frozen=True)
class Increment:
    """One row of the load-stepping table: one Newton attempt. ``accepted`` rows are
    the converged states of the path; energies are the totals after the row."""

    step: int
    load_factor: float
    increment: float
    iterations: int
    residual: float
    converged: bool
    seconds: float
    damping: float = 0.0
    strain_energy: float = float("nan")
    external_work: float = float("nan")
    stabilisation_energy: float = float("nan")
    negative_pivots: int | None = None
    accepted: bool | None = None
    note: str = ""

    @property
    def energy_ratio(self) -> float:
        """Stabilisation energy over strain energy."""
        if not self.strain_energy > 0:
            return float("nan")
        return self.stabilisation_energy / self.strain_energy

    def __str__(self):
        neg = "" if self.negative_pivots is None else str(self.negative_pivots)
        note = self.note or ("" if self.converged else "cut back")
        return (f"{self.step:5d} {self.load_factor:11.5f} {self.increment:10.3e} "
                f"{self.iterations:5d} {self.residual:11.3e} {self.damping:10.3e} "
                f"{self.strain_energy:11.4e} {self.stabilisation_energy:11.4e} "
                f"{self.energy_ratio:9.2e} {neg:>4} {self.seconds:8.2f}  {note}").rstrip()


TABLE_HEADER = (" step load factor  increment iters    residual    damping c"
                "    E_strain      E_stab     ratio  neg     time  note")


def _empty():
    return np.zeros(0)


@dataclass(frozen=True)
class Path:
    """The converged states of a load-stepping run.

    ``load_factors``, ``strain_energy``, ``external_work``, ``stabilisation_energy``
    and ``damping`` have one entry per accepted row of ``table`` (settle and release
    steps included, at the final load factor). ``stability`` is the check of the final
    state (None if not asked for); ``solver_stats`` those of the linear solver."""

    x: np.ndarray                       # final state
    load_factors: np.ndarray            # converged load factors
    table: list                         # every attempted increment (Increment)
    states: list                        # converged dof vectors (if kept)
    strain_energy: np.ndarray = field(default_factory=_empty)
    external_work: np.ndarray = field(default_factory=_empty)
    stabilisation_energy: np.ndarray = field(default_factory=_empty)
    damping: np.ndarray = field(default_factory=_empty)
    stability: Stability | None = None
    solver_stats: SolverStats | None = None
    seconds: float = 0.0
    metadata: dict = field(default_factory=dict)

    @property
    def newton_iterations(self) -> int:
        return int(sum(row.iterations for row in self.table))

    @property
    def energy_ratio(self) -> np.ndarray:
        """Stabilisation over strain energy after each accepted row."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.strain_energy > 0, self.stabilisation_energy / self.strain_energy,
                            np.nan)

    @property
    def stable(self) -> bool | None:
        return None if self.stability is None else self.stability.stable

    @property
    def residual(self) -> float:
        """Residual norm of the final state (last accepted row)."""
        return [row for row in self.table if row.accepted is not False][-1].residual

    def format_table(self) -> str:
        lines = [TABLE_HEADER] + [str(row) for row in self.table]
        if self.stability is not None:
            lines.append(f"final state: {self.stability}")
        return "\n".join(lines)


def print_progress(row: Increment) -> None:
    """A progress callback that prints the table as it grows."""
    if row.step == 1:
        print(TABLE_HEADER)
    print(row, flush=True)


@dataclass
class _State:
    """Everything a run needs to go on: what a checkpoint stores."""

    x: np.ndarray
    f: np.ndarray                       # f_int(x)
    lam: float
    dlam: float                         # next increment
    step: int = 0
    damping: float = 0.0                # current c
    settle_dtau: float = 0.0            # the next settle step's pseudo time (0: not settling)
    trust_region: bool = False          # loading goes on by trust_region_newton (static)
    damping_chosen: bool = False        # c set (given, or from the first increment)
    strain_energy: float = 0.0
    external_work: float = 0.0
    stabilisation_energy: float = 0.0
    last_dtau: float = 0.0
    accepted: int = 0                   # accepted loading increments
    stage: str = "loading"              # loading -> done
    seconds: float = 0.0
    rows: list = field(default_factory=list)
    history: dict = field(default_factory=lambda: {k: [] for k in _HISTORY})
    states: list = field(default_factory=list)
    stability: Stability | None = None


_HISTORY = ("load_factors", "strain_energy", "external_work", "stabilisation_energy", "damping")
_SCALARS = ("lam", "dlam", "step", "damping", "damping_chosen", "strain_energy", "external_work",
            "stabilisation_energy", "last_dtau", "accepted", "stage", "seconds",
            "settle_dtau", "trust_region")


def _external_forces(system: System, f: np.ndarray, lam: float) -> np.ndarray:
    """Forces the surroundings exert: loads on the free dofs, f_int at the supports."""
    p = lam * system.external
    p[system.fixed] = f[system.fixed]
    return p


def _energies(system, state: _State, x, f, lam, viscosity) -> tuple[float, float, float]:
    r"""Totals after a step from the state: strain energy (``system.energy`` or
    :math:`E_n + \tfrac12(f_n + f)\cdot\Delta x`), external work :math:`W_n +
    \tfrac12(p_n + p)\cdot\Delta x` and stabilisation energy :math:`E_{s,n} +
    \Delta x^T V\,\Delta x` (V the viscous matrix, or diag(v))."""
    dx = x - state.x
    if system.energy is not None:
        strain = float(system.energy(x))
    else:
        strain = state.strain_energy + 0.5 * float((state.f + f) @ dx)
    p0, p1 = _external_forces(system, state.f, state.lam), _external_forces(system, f, lam)
    work = state.external_work + 0.5 * float((p0 + p1) @ dx)
    stab = state.stabilisation_energy + (0.0 if viscosity is None else _quadratic(viscosity, dx))
    return strain, work, stab


def _quadratic(D, v) -> float:
    """:math:`v^T D v` for a diagonal (a vector) or a sparse matrix D."""
    return float(v @ (D @ v)) if sp.issparse(D) else float(D @ v**2)


def load_stepping(system: System, x0: np.ndarray | None = None, *, increment: float = 0.25,
                  min_increment: float = 1e-4, max_increment: float = 1.0,
                  target: float = 1.0, rtol: float = 1e-8, max_iter: int = 20,
                  easy_iterations: int = 5, solve=None, keep_states: bool = False,
                  progress: Callable[[Increment], None] | None = None,
                  stabilisation: Stabilisation | None = None,
                  check_stability: bool | None = None, stability_count: int = 6,
                  stability_tolerance: float = 1e-12,
                  checkpoint: str | os.PathLike | None = None, checkpoint_every: int = 10,
                  resume: str | os.PathLike | None = None,
                  metadata: dict | None = None) -> Path:
    r"""Step the load factor from 0 to ``target`` with Newton at each step.

    The increment grows by 1.5 after a step that needed at most ``easy_iterations``
    iterations (not counting those spent at Newton's floor, see :func:`newton`) and is
    quartered after a failure; below ``min_increment`` the run stops with
    :class:`NonConvergenceError` carrying the last converged state.

    ``stabilisation`` (a :class:`Stabilisation`; needs ``system.mass``) adds the
    viscous forces :math:`(c/\Delta\lambda) M^*(x - x_n)`, lets the state settle at the
    final load, then releases them to a static equilibrium. ``check_stability``
    (default: when stabilised) checks the final state with :func:`stability`
    (``stability_count`` eigenvalues, ``stability_tolerance``) and warns with
    :class:`UnstableEquilibriumWarning` if it is unstable; the result keeps the check.

    ``checkpoint``: a .npz file written atomically every ``checkpoint_every`` accepted
    increments, when the loading reaches the target (before settling), at the end, and
    before a :class:`NonConvergenceError`, with the state and metadata (format, version,
    load factor, c, the table, timings, ``metadata``; see :func:`read_checkpoint`).
    ``resume``: such a file to go on from; with the same settings the result is
    bit-for-bit that of an uninterrupted run (``x0`` must then be None). ``solve``: a
    :class:`LinearSolver`, a solver name or a function ``solve(A, b)``; only a
    :class:`LinearSolver` reports the inertia that the stabilised stepping uses to follow
    instabilities."""
    for name, value in (("increment", increment), ("min_increment", min_increment),
                        ("max_increment", max_increment), ("rtol", rtol)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a number > 0, got {value}")
    for name, value in (("max_iter", max_iter), ("checkpoint_every", checkpoint_every),
                        ("stability_count", stability_count)):
        if not (isinstance(value, (int, np.integer)) and value >= 1):
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    if not stability_tolerance >= 0:
        raise ValueError(f"stability_tolerance must be >= 0, got {stability_tolerance}")
    if stabilisation is not None and not isinstance(stabilisation, Stabilisation):
        raise TypeError(f"stabilisation must be a Stabilisation or None, "
                        f"got {type(stabilisation).__name__}")
    if stabilisation is not None and (system.mass is None
                                      or not np.any(system.mass[system.free] > 0)):
        raise ValueError("stabilisation needs system.mass, the lumped unit-density mass, "
                         "> 0 on some free dofs (see skwrinkle.solvers.lumped_mass)")
    if (stabilisation is not None and stabilisation.negative_curvature_modes > 0
            and system.energy is None):
        raise ValueError("Stabilisation.negative_curvature_modes > 0 needs system.energy (the "
                         "push along unstable modes minimises the potential energy)")
    if (stabilisation is not None and stabilisation.trust_region == "always"
            and system.energy is None):
        raise ValueError('Stabilisation.trust_region = "always" needs system.energy (the '
                         "trust region minimises the potential energy)")
    if stabilisation is not None and stabilisation.gradient_length > 0 and system.gradient is None:
        raise ValueError("Stabilisation.gradient_length > 0 needs system.gradient (e.g. "
                         "ShellModel.deflection_gradient())")
    metadata = dict(metadata or {})
    try:
        json.dumps(metadata)
    except (TypeError, ValueError) as err:
        raise TypeError(f"metadata must be JSON-serialisable: {err}") from err
    if resume is not None and x0 is not None:
        raise ValueError("give x0 or resume, not both: a resumed run starts from its checkpoint")
    if check_stability is None:
        check_stability = stabilisation is not None
    run = _Run(system, _as_solver(solve), stabilisation, progress, keep_states, checkpoint,
               metadata, dict(increment=increment, min_increment=min_increment,
                              max_increment=max_increment, target=target, rtol=rtol,
                              max_iter=int(max_iter), easy_iterations=easy_iterations))
    run.start(x0, resume)
    run.load(target, checkpoint_every)
    if run.state.stage == "loading":
        if stabilisation is not None and run.state.damping > 0:
            run.save()                       # a resumed run goes straight on to the settle
            run.settle()
            run.release()
        if check_stability:
            run.state.stability = stability(system, run.state.x, count=stability_count,
                                            tolerance=stability_tolerance, solve=run.solve)
        run.state.stage = "done"
        run.save()
    return run.result()


class _Run:
    """One load-stepping run: the settings, the solver and the :class:`_State`."""

    def __init__(self, system, solve, stabilisation, progress, keep_states, checkpoint,
                 metadata, settings):
        self.system, self.solve, self.stabilisation = system, solve, stabilisation
        self.progress, self.keep_states = progress, keep_states
        self.checkpoint, self.metadata = checkpoint, metadata
        self.settings = settings
        self.mass = system.mass
        length = 0.0 if stabilisation is None else stabilisation.gradient_length
        self.damping = (system.mass if length == 0 else
                        (sp.diags(system.mass) + length**2 * system.gradient).tocsr())

    # ----------------------------------------------------------------- bookkeeping
    def start(self, x0, resume):
        system = self.system
        if resume is not None:
            self.state = _load_checkpoint(resume, system)
        else:
            x = np.zeros(system.ndofs) if x0 is None else np.array(x0, dtype=float)
            if x.shape != (system.ndofs,):
                raise ValueError(f"x0 must have shape ({system.ndofs},), got {x.shape}")
            f, _ = system.internal(x)
            s = self.settings
            self.state = _State(x, np.asarray(f, dtype=float), 0.0,
                                min(s["increment"], s["max_increment"]))
            if system.energy is not None:
                self.state.strain_energy = float(system.energy(x))
            if self.stabilisation is not None and self.stabilisation.damping_factor is not None:
                self.state.damping = self.stabilisation.damping_factor
                self.state.damping_chosen = True
            if self.stabilisation is not None and self.stabilisation.trust_region == "always":
                self.state.trust_region, self.state.damping_chosen = True, True
                self.state.damping = 0.0
        self.started = time.perf_counter() - self.state.seconds

    def save(self):
        if self.checkpoint is not None:
            self.state.seconds = time.perf_counter() - self.started
            settings = dict(self.settings, solver=getattr(self.solve, "name", "custom"),
                            stabilisation=None if self.stabilisation is None
                            else dataclasses.asdict(self.stabilisation))
            _save_checkpoint(self.checkpoint, self.state, self.system, settings,
                             self.metadata, self.solve)

    def record(self, lam, dlam, res, c, seconds, accepted, note, energies=(np.nan,) * 3,
               iterations=None):
        state = self.state
        state.step += 1
        iterations = len(res.residuals) - 1 if iterations is None else iterations
        if res.converged and res.reason:
            note = f"{note}; {res.reason}" if note else res.reason
        if res.line_searches:
            searched = f"{res.line_searches} line searches"
            note = f"{note}; {searched}" if note else searched
        if res.factorisations:
            region = f"trust region, {res.factorisations} factorisations"
            note = f"{note}; {region}" if note else region
        row = Increment(state.step, lam, dlam, iterations,
                        res.residuals[-1] if res.residuals else np.nan, res.converged,
                        seconds, c, *energies, res.negative_pivots, accepted, note)
        state.rows.append(row)
        if self.progress:
            self.progress(row)

    def accept(self, res, lam, c, energies):
        state = self.state
        state.strain_energy, state.external_work, state.stabilisation_energy = energies
        state.x, state.f, state.lam = res.x, np.asarray(res.internal_force, dtype=float), lam
        for key, value in zip(_HISTORY, (lam, *energies, c)):
            state.history[key].append(value)
        if self.keep_states:
            state.states.append(res.x.copy())

    def fail(self, message):
        self.save()
        raise NonConvergenceError(message, self.state.x, self.state.lam, self.state.rows)

    def attempt(self, lam, c, dtau, min_iter=0, shift=None):
        """Newton from the state to load factor lam with damping c over pseudo time dtau
        (at least ``min_iter`` updates); trust_region_newton (undamped, from the first
        shift ``shift``) when the loading goes on that way or a shift is given."""
        viscosity = None if c == 0 else (c / dtau) * self.damping
        options = self.stabilisation
        t0 = time.perf_counter()
        if self.state.trust_region or shift is not None:
            res = trust_region_newton(self.system, self.state.x, lam, damping=self.damping,
                                      shift=shift or 0.0, rtol=self.settings["rtol"],
                                      solve=self.solve, progress=self._trust_region_progress(lam))
        else:
            res = newton(self.system, self.state.x, lam, rtol=self.settings["rtol"],
                         max_iter=self.settings["max_iter"], solve=self.solve,
                         viscosity=viscosity, reference=self.state.x, min_iter=min_iter,
                         line_search=options is not None and options.line_search,
                         rate_check=0 if options is None else options.newton_rate_check)
        energies = (_energies(self.system, self.state, res.x, res.internal_force, lam, viscosity)
                    if res.converged else (np.nan,) * 3)
        return res, energies, time.perf_counter() - t0

    def result(self) -> Path:
        state = self.state
        if state.stability is not None and not state.stability.stable:
            warnings.warn(f"the final state at load factor {state.lam:.6g} is not a stable "
                          f"equilibrium: {state.stability}", UnstableEquilibriumWarning,
                          stacklevel=3)
        return Path(state.x, np.array(state.history["load_factors"]), state.rows, state.states,
                    *(np.array(state.history[k]) for k in _HISTORY[1:]), state.stability,
                    getattr(self.solve, "stats", None), time.perf_counter() - self.started,
                    self.metadata)

    # ----------------------------------------------------------------- stages
    def load(self, target, checkpoint_every):
        r"""Increments up to the target load factor. With stabilisation, an increment
        whose damped tangent :math:`K + (c/\Delta\tau)M^*` has negative pivots is cut
        back: for a mode of eigenvalue :math:`-\mu` the implicit step amplifies by
        :math:`1/(1 - \Delta\tau\mu/c)`, which only grows when that tangent stays
        positive definite; a longer step would converge onto the unstable branch. The
        first, undamped increment is cut back the same way (c is calibrated on it); if
        no shorter one converges, c comes from the converged one past the instability and
        the increment is redone damped."""
        state, stab, s = self.state, self.stabilisation, self.settings
        reductions = increases = 0
        fallback = None                   # a converged attempt redone with a lower c
        past_instability = None           # the converged first increment that was too long
        while state.stage == "loading" and state.lam < target * (1 - 1e-12):
            dlam = min(state.dlam, target - state.lam)
            lam = state.lam + dlam
            c = state.damping if stab is not None else 0.0
            res, energies, seconds = self.attempt(lam, c, dlam)
            note = ""
            # the first, undamped increment must stay below the first instability too:
            # the damping factor is calibrated on it
            first = stab is not None and not state.damping_chosen
            accepted_lag = c > 0 and dlam <= stab.accept_indefinite_below
            too_long = (res.converged and (c > 0 or first) and bool(res.negative_pivots)
                        and 0.25 * dlam >= s["min_increment"] and not accepted_lag)
            if first and too_long and past_instability is None:
                past_instability = (res, energies, dlam)
            if first and not res.converged and past_instability is not None:
                # no stable first increment converges (at 2 um every load is past the
                # free edges' buckling): c from the converged one, not its state
                first_res, first_energies, first_dlam = past_instability
                state.damping = _initial_damping(stab, self.damping, state, first_res.x,
                                                 first_energies, first_dlam)
                state.damping_chosen, state.dlam, past_instability = True, first_dlam, None
                self.record(lam, dlam, res, c, seconds, False,
                            f"failed; c chosen: {state.damping:.3e} from the first increment "
                            "past the instability, redone damped")
                continue
            if not res.converged or too_long:
                if fallback is not None:
                    self.record(lam, dlam, res, c, seconds, False,
                                "damped tangent indefinite with lower c" if too_long
                                else "failed with lower c")
                    res, energies, c = fallback
                    state.damping, note = c, "ratio over tolerance"
                    self.record(lam, dlam, res, c, 0.0, True, note + " (earlier attempt)",
                                energies, iterations=0)
                elif (not too_long and stab is not None and stab.adaptive and c > 0
                      and increases < stab.max_damping_increases):
                    state.damping, increases = 10 * c, increases + 1
                    self.record(lam, dlam, res, c, seconds, False, "c increased")
                    continue
                else:
                    self.record(lam, dlam, res, c, seconds, False,
                                ("cut back: damped tangent indefinite" if c > 0 else
                                 "cut back: first increment past an instability")
                                if too_long else f"cut back: Newton {res.reason}")
                    state.dlam, reductions, increases, fallback = 0.25 * dlam, 0, 0, None
                    if state.dlam < s["min_increment"] and self._can_minimise():
                        state.trust_region, state.damping, state.dlam = True, 0.0, dlam
                        state.damping_chosen = True
                        continue
                    if state.dlam < s["min_increment"]:
                        self.fail(f"load stepping stopped at load factor {state.lam:.6g}: "
                                  f"Newton failed ({res.reason}) even with an increment below "
                                  f"min_increment = {s['min_increment']:g}")
                    continue
            else:
                if stab is not None and not state.damping_chosen:
                    state.damping = _initial_damping(stab, self.damping, state, res.x, energies,
                                                     dlam)
                    state.damping_chosen, note = True, f"c chosen: {state.damping:.3e}"
                elif stab is not None and stab.adaptive and c > 0:
                    over, factor = _over_tolerance(stab, state, energies)
                    if over and reductions < stab.max_damping_reductions:
                        fallback = (res, energies, c)
                        state.damping, reductions = factor * c, reductions + 1
                        self.record(lam, dlam, res, c, seconds, False, "c reduced", energies)
                        continue
                    if over:
                        note = "ratio over tolerance"
                if c > 0 and res.negative_pivots:
                    note = (note + "; " if note else "") + (
                        "damped tangent indefinite, accepted" if accepted_lag
                        else "lags the instability")
                self.record(lam, dlam, res, c, seconds, True, note, energies)
            self.accept(res, lam, c, energies)
            state.last_dtau, state.accepted = dlam, state.accepted + 1
            state.dlam = (min(1.5 * dlam, s["max_increment"])
                          if res.iterations - res.stalled <= s["easy_iterations"] else dlam)
            reductions = increases = 0
            fallback = None
            if state.accepted % checkpoint_every == 0:
                self.save()

    def settle(self):
        r"""At the final load, go on in pseudo time with the damping until the state
        leaves any unstable equilibrium it lags behind and comes near a static one: while
        the undamped tangent has negative pivots and the state still moves, or the
        undamped residual is over ``settle_tolerance`` of the force scale, take stabilised
        steps (doubling :math:`\Delta\tau`, but not past half the last step that failed,
        a bound raised 1.5x per success; quartered when the damped tangent turns
        indefinite or Newton fails); a state that no longer moves gets the saddle kick,
        if one is set. Each accepted step is checkpointed; a run resumed here goes on
        with the step length it had (the bound from failed steps starts afresh).
        Skipped when the solver reports no inertia."""
        state, stab = self.state, self.stabilisation
        lam, c = state.lam, state.damping
        dtau = state.settle_dtau if state.settle_dtau > 0 else state.last_dtau
        rng = np.random.default_rng(stab.saddle_kick_seed)
        ceiling = np.inf                # half the last step that failed, raised 1.5x per success
        for _ in range(stab.max_settle_steps):
            negative, residual = self._undamped(lam)
            if negative is None or (negative == 0 and residual <= stab.settle_tolerance):
                return
            if stab.saddle_kick > 0 and negative and residual <= 10 * self.settings["rtol"]:
                self._kick(rng, lam, c)           # at rest on an unstable equilibrium
            if stab.negative_curvature_modes > 0 and negative:
                self.push_along_unstable_modes(lam, c, dtau)
            res, energies, seconds = self.attempt(lam, c, dtau, min_iter=1)
            why = f"undamped: {negative} negative pivots, residual {residual:.1e} of the force scale"
            if not res.converged or res.negative_pivots:
                self.record(lam, 0.0, res, c, seconds, False,
                            f"settle: dtau {dtau:.3e} too long ({why})")
                ceiling = 0.5 * dtau
                dtau *= 0.25
                if dtau < self.settings["min_increment"]:
                    return
                continue
            motion = _quadratic(self.damping, res.x - state.x)
            size = _quadratic(self.damping, res.x)
            note = f"settle: dtau {dtau:.3e} ({why})"
            if energies[2] > stab.energy_tolerance * energies[0]:
                note += "; ratio over tolerance"
            self.record(lam, 0.0, res, c, seconds, True, note, energies)
            self.accept(res, lam, c, energies)
            if motion <= 1e-26 * size and stab.saddle_kick == 0:
                return                          # nothing grows: an exact equilibrium
            dtau, ceiling = min(2.0 * dtau, max(ceiling, dtau)), 1.5 * ceiling
            state.settle_dtau = dtau
            self.save()

    def _kick(self, rng, lam, c):
        """Push the state off the unstable equilibrium it rests on: a random motion of
        the free dofs that carry mass, of M*-norm ``saddle_kick`` times the state's."""
        state, system, mass = self.state, self.system, self.mass
        z = np.zeros(system.ndofs)
        moving = system.free[mass[system.free] > 0]
        z[moving] = rng.standard_normal(moving.size)
        size = float(mass @ state.x**2)
        z *= self.stabilisation.saddle_kick * np.sqrt((size if size > 0 else 1.0) / (mass @ z**2))
        self._move_to(state.x + z, lam, c, 0.0, "settle: kicked off an unstable equilibrium "
                      f"(saddle_kick {self.stabilisation.saddle_kick:g})")

    def _move_to(self, x, lam, c, seconds, note):
        """Put the state at x (a kick or a push, not a Newton solve): one accepted row
        and one entry of the path's history, with the energies at x."""
        f = np.asarray(self.system.internal(x)[0], dtype=float)
        energies = _energies(self.system, self.state, x, f, lam, None)
        moved = NewtonResult(x, True, [], internal_force=f)
        self.record(lam, 0.0, moved, c, seconds, True, note, energies, iterations=0)
        self.accept(moved, lam, c, energies)

    def push_along_unstable_modes(self, lam, c, dtau):
        r"""Lower the potential :math:`\Pi = E(x) - \lambda f_{ext}\cdot x` along the
        most unstable modes of the undamped tangent: the k lowest :math:`\mu` of
        :math:`K\phi = \mu D\phi` (shift-invert ARPACK on the positive definite
        :math:`K + sD`, s = c/Δτ doubled until definite, k = ``negative_curvature_modes``),
        and for each with :math:`\mu < 0` in turn the step :math:`x \pm \alpha\phi` of
        least :math:`\Pi` (the sign whose first step lowers :math:`\Pi` more;
        :math:`\alpha` from :math:`10^{-3}\|x\|_D`, divided by 8 until a side lowers
        :math:`\Pi`, then doubled while it falls). One table row says what was done."""
        state, system, stab = self.state, self.system, self.stabilisation
        t0 = time.perf_counter()
        free = system.free
        K = _free_hessian(system, state.x)
        D = (sp.csr_matrix(self.damping) if sp.issparse(self.damping)
             else sp.diags(np.asarray(self.damping, dtype=float))).tocsr()[free][:, free]
        solver = self.solve if isinstance(self.solve, LinearSolver) else LinearSolver("auto")
        shift, A, factors, _ = _definite_shift(K, D, solver, c / dtau, 2.0, 30)
        if shift is None:
            return self._no_push(lam, c, t0, f"K + sD stayed indefinite up to s = "
                                             f"{c / dtau * 2.0**29:.3g}")
        try:
            mu, modes = _lowest_modes(A, D, factors, shift, stab.negative_curvature_modes)
        except (np.linalg.LinAlgError, spla.ArpackNoConvergence, spla.ArpackError,
                ValueError) as err:                  # D singular (dense) or ARPACK failed
            return self._no_push(lam, c, t0, f"the modes were not found ({err})")
        external = lam * system.external[free]

        def potential(x):
            return float(system.energy(x)) - float(external @ x[free])
        x = state.x.copy()
        energy = potential(x)
        size = np.sqrt(max(_quadratic(D, x[free]), 0.0)) or 1.0
        pushed = []
        for j in np.argsort(mu):
            if mu[j] >= 0:
                break
            phi = np.zeros(system.ndofs)
            phi[free] = modes[:, j]
            x_new, lowered = _lower_along(potential, x, phi, 1e-3 * size, energy)
            if lowered < energy:
                x, energy = x_new, lowered
                pushed.append(float(mu[j]))
        if not pushed:
            return self._no_push(lam, c, t0, f"no push along the {int(np.count_nonzero(mu < 0))} "
                                             "unstable modes found lowered the potential energy")
        self._move_to(x, lam, c, time.perf_counter() - t0,
                      f"settle: pushed along {len(pushed)} unstable modes (mu {min(pushed):.3g} "
                      f".. {max(pushed):.3g}), potential energy lowered to {energy:.6g}")

    def _no_push(self, lam, c, t0, why):
        """A table row (not a state of the path) saying why nothing was pushed."""
        self.record(lam, 0.0, NewtonResult(self.state.x, True, []), c, time.perf_counter() - t0,
                    False, f"settle: {why}", iterations=0)

    def _undamped(self, lam) -> tuple[int | None, float]:
        """Negative pivots of the undamped tangent on the free dofs (None if unknown) and
        the undamped residual relative to the force scale (load and reactions)."""
        system = self.system
        f, K = system.internal(self.state.x)
        r = np.asarray(f, dtype=float) - lam * system.external
        scale = _force_scale(system, r, lam)
        norm = float(np.linalg.norm(r[system.free]))
        residual = norm / scale if scale > 0 else (0.0 if norm == 0 else np.inf)
        if not isinstance(self.solve, LinearSolver):
            return None, residual
        free = system.free
        try:
            return self.solve.factorize(sp.csr_matrix(K)[free][:, free]).negative_pivots, residual
        except np.linalg.LinAlgError:
            return None, residual

    def release(self):
        r"""Release the damping at the final load: :math:`c\,r^k` for k = 1..release_steps,
        then plain Newton (c = 0). If Newton fails there (a soft mode still creeping), the
        release goes on gradually from the last damped state: c halved and
        :math:`\Delta\tau` doubled per step, plain Newton tried after each, up to
        ``max_settle_steps`` steps. A state that still cannot be released raises
        :class:`NonConvergenceError` carrying the last (damped) converged state."""
        state, stab = self.state, self.stabilisation
        lam, dtau, c0 = state.lam, state.last_dtau, state.damping
        c = c0
        for k in range(1, stab.release_steps + 1):
            res, energies, seconds = self.attempt(lam, c0 * stab.release_factor**k, dtau)
            self.record(lam, 0.0, res, c0 * stab.release_factor**k, seconds, res.converged,
                        "release", energies)
            if not res.converged:
                break
            c = c0 * stab.release_factor**k
            self.accept(res, lam, c, energies)
        if self._static(lam, dtau, "static"):
            return
        if self._can_minimise() and self._static(lam, dtau, "static", shift=c / dtau):
            return
        for _ in range(stab.max_settle_steps):
            c, dtau = 0.5 * c, 2.0 * dtau
            res, energies, seconds = self.attempt(lam, c, dtau)
            self.record(lam, 0.0, res, c, seconds, res.converged, "gradual release", energies)
            if not res.converged:
                break
            self.accept(res, lam, c, energies)
            if self._static(lam, dtau, "static"):
                return
        self.fail(f"could not release the damping at load factor {lam:.6g}: plain Newton from "
                  "the stabilised state failed even after a gradual release; there may be no "
                  "static equilibrium near it (the error carries the damped state)")

    def _trust_region_progress(self, lam, every: int = 50):
        """With a progress table, a line every ``every`` updates of a long trust-region
        solve (one table row covers the whole solve)."""
        if self.progress is None:
            return None
        t0 = time.perf_counter()

        def report(update, sigma, residual, potential):
            if update % every == 0:
                print(f"      trust region at load factor {lam:.5g}: update {update}, shift "
                      f"{sigma:.2e}, residual {residual:.1e} of the force scale, potential "
                      f"{potential:.8e}, {time.perf_counter() - t0:.0f} s", flush=True)
        return report

    def _can_minimise(self) -> bool:
        """Whether the trust-region fallback may run: asked for, with the energy and a
        solver that reports the inertia."""
        stab = self.stabilisation
        return (stab is not None and stab.trust_region != "off" and self.system.energy is not None
                and isinstance(self.solve, LinearSolver) and not self.state.trust_region)

    def _static(self, lam, dtau, note, shift=None) -> bool:
        """Plain Newton from the state (with a ``shift``: trust_region_newton from it);
        accept it (c = 0) if it converges."""
        res, energies, seconds = self.attempt(lam, 0.0, dtau, shift=shift)
        self.record(lam, 0.0, res, 0.0, seconds, res.converged, note, energies)
        if res.converged:
            self.accept(res, lam, 0.0, energies)
            self.state.damping = 0.0
        return res.converged


def _initial_damping(stabilisation, damping, state, x, energies, dtau) -> float:
    """c from the first (undamped) increment: its dissipation would be the fraction
    eta of its energy, the larger of its strain-energy gain and its external work (a
    prestressed part relaxing in the first increment can make the gain negative), or
    else the strain energy at its end; extrapolated over the step, that energy is
    divided by dtau**p (``energy_extrapolation``)."""
    dx = x - state.x
    motion = _quadratic(damping, dx)
    energy = max(energies[0] - state.strain_energy, energies[1] - state.external_work)
    if not energy > 0:
        energy = energies[0]
    if not (motion > 0 and energy > 0):
        raise ValueError(
            "cannot choose the damping factor from the first increment: it has "
            f"energy {energy:.3g} and mass-weighted motion {motion:.3g} (both must be "
            "> 0); give Stabilisation(damping_factor=...)")
    p = _EXTRAPOLATION[stabilisation.energy_extrapolation]
    return stabilisation.dissipated_energy_fraction * energy * dtau**(1 - p) / motion


def _over_tolerance(stabilisation, state, energies) -> tuple[bool, float]:
    """Whether the last increment pushed E_s/E over the tolerance, and the factor on c
    that would bring the total to half the tolerance (clipped to [0.01, 0.5])."""
    strain, _, stab = energies
    tol = stabilisation.energy_tolerance
    d_strain, d_stab = strain - state.strain_energy, stab - state.stabilisation_energy
    ratio = stab / strain if strain > 0 else np.inf
    over = ratio > tol and d_stab > 0 and (d_strain <= 0 or d_stab > tol * d_strain)
    factor = 0.1
    if over and strain > 0:
        factor = (0.5 * tol * strain - state.stabilisation_energy) / d_stab
    return over, float(np.clip(factor, 0.01, 0.5))


# ============================================================================ checkpoints

def _save_checkpoint(path, state: _State, system, settings, metadata, solve) -> None:
    from .io import atomic_write, provenance

    meta = {name: getattr(state, name) for name in _SCALARS}
    meta.update(format=CHECKPOINT_FORMAT, skwrinkle=__version__, provenance=provenance(),
                ndofs=system.ndofs, settings=settings, metadata=metadata,
                table=[dataclasses.asdict(row) for row in state.rows],
                solver_stats=(dataclasses.asdict(solve.stats) if hasattr(solve, "stats")
                              else None),
                stability=None if state.stability is None else {
                    k: v for k, v in dataclasses.asdict(state.stability).items()
                    if k != "eigenvalues"})
    arrays = {"x": state.x, "f": state.f,
              "states": np.array(state.states).reshape(len(state.states), system.ndofs)}
    arrays.update({f"history_{k}": np.array(v, dtype=float) for k, v in state.history.items()})
    if state.stability is not None:
        arrays["stability_eigenvalues"] = state.stability.eigenvalues
    with atomic_write(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)


def read_checkpoint(path) -> tuple[dict, dict]:
    """The metadata (dict) and arrays (dict) of a checkpoint written by
    :func:`load_stepping`."""
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        arrays = {k: data[k] for k in data.files if k != "meta"}
    if meta.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path} is not a skwrinkle checkpoint of format {CHECKPOINT_FORMAT}")
    return meta, arrays


def _load_checkpoint(path, system) -> _State:
    meta, arrays = read_checkpoint(path)
    if meta["ndofs"] != system.ndofs:
        raise ValueError(f"checkpoint {path} has {meta['ndofs']} dofs, the system "
                         f"{system.ndofs}")
    state = _State(arrays["x"], arrays["f"], 0.0, 0.0)
    for name in _SCALARS:                 # checkpoints older than a field: its default
        setattr(state, name, meta.get(name, 0.0))
    state.rows = [Increment(**row) for row in meta["table"]]
    state.history = {k: list(arrays[f"history_{k}"]) for k in _HISTORY}
    state.states = list(arrays["states"])
    if meta["stability"] is not None:
        state.stability = Stability(arrays["stability_eigenvalues"], **meta["stability"])
    return state
