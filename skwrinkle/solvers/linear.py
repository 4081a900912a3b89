r"""The sparse direct linear solver: the one place that picks it.

:class:`LinearSolver` runs PARDISO (``pip install 'skwrinkle[fast]'``) when installed,
scipy's SuperLU otherwise; symmetric factorisations for symmetric matrices, with the
count of negative pivots (by Sylvester's law of inertia, the number of negative
eigenvalues: a free stability check at each Newton step), and PARDISO's symbolic
analysis reused while the sparsity pattern stays the same. :func:`as_linear_solver`
turns what a caller passes as ``solver`` (a LinearSolver, a name, None) into one.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import os
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

LINEAR_SOLVER_NAMES = ("auto", "pardiso", "scipy")
#: up to this many unknowns eigenvalues are counted densely (stability, inertia)
DENSE_EIGENVALUE_LIMIT = 600
#: what :func:`as_linear_solver` does with a plain function solve(A, b)
FUNCTION_USES = ("keep", "replace", "refuse")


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
    factorisations: int = 0
    symmetric_factorisations: int = 0
    solves: int = 0
    analysis_seconds: float = 0.0
    factor_seconds: float = 0.0
    solve_seconds: float = 0.0

    @property
    def factorizations(self) -> int:
        """Old name of :attr:`factorisations`."""
        return self.factorisations

    @property
    def symmetric_factorizations(self) -> int:
        """Old name of :attr:`symmetric_factorisations`."""
        return self.symmetric_factorisations


class Factorisation:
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


#: old spelling
Factorization = Factorisation


class LinearSolver:
    r"""The sparse direct solver of skwrinkle: ``solve(A, b)`` (also callable as
    ``solver(A, b)``), or ``factorise(A)`` to solve several right-hand sides.

    Parameters
    ----------
    name : {'auto', 'pardiso', 'scipy'}
        'auto': PARDISO when installed, else scipy.
    symmetric : {'auto', True, False}
        'auto' detects :math:`\max|A - A^T| \le` ``symmetry_tolerance``
        :math:`\max|A|` for each matrix, True trusts the caller, False always uses LU.
    positive_definite : bool
        PARDISO only: Cholesky (mtype 2) for symmetric matrices, which fails on
        indefinite ones, instead of Bunch-Kaufman :math:`LDL^T` (mtype -2).
    reuse_analysis : bool
        PARDISO only: redo the symbolic analysis (phase 11) only when the sparsity
        pattern changes; Newton's tangents keep their pattern.
    symmetry_tolerance : float
        Relative tolerance of the symmetry test, >= 0.

    Notes
    -----
    - scipy: SuperLU; symmetric matrices use its symmetric mode (minimum degree on
      :math:`A + A^T`, diagonal pivots preferred), faster and with less fill than the
      default LU on shell tangents (``benchmarks/solvers.py``).
    - pardiso: unsymmetric LU (mtype 11), or for symmetric matrices the upper triangle
      with :math:`LDL^T` (mtype -2, indefinite allowed) or Cholesky (mtype 2).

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
        self._last: Factorisation | None = None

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

    def factorise(self, A) -> Factorisation:
        """Factorise the square sparse matrix A (any scipy format)."""
        A = sp.csr_matrix(A, dtype=float)
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"A must be square, got shape {A.shape}")
        A.sum_duplicates()
        A.sort_indices()
        symmetric = self.is_symmetric(A)
        self._last = None                                 # free the previous factors first
        self._last = self._backend.factorise(self, _with_full_diagonal(A), symmetric)
        return self._last

    #: old spelling
    factorize = factorise

    def solve(self, A, b: np.ndarray) -> np.ndarray:
        """x with A x = b."""
        return self.factorise(A).solve(b)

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


def as_linear_solver(solver, default: str = "auto", *, functions: str = "keep"):
    """What a ``solver`` argument names: a :class:`LinearSolver` as given, a solver
    name (``LINEAR_SOLVER_NAMES``) a new LinearSolver of that name, None a new
    ``LinearSolver(default)``.

    A plain function ``solve(A, b)`` is kept (``functions="keep"``: enough for Newton),
    replaced by ``LinearSolver(default)`` ("replace") or refused ("refuse") where the
    caller needs factorisations and their inertia, which a function cannot give."""
    if functions not in FUNCTION_USES:
        raise ValueError(f"functions must be one of {FUNCTION_USES}, got {functions!r}")
    if isinstance(solver, LinearSolver):
        return solver
    if solver is None:
        return LinearSolver(default)
    if isinstance(solver, str):
        return LinearSolver(solver)
    if not callable(solver):
        raise TypeError(f"solver must be a LinearSolver, a solver name {LINEAR_SOLVER_NAMES} "
                        f"or a function solve(A, b), got {type(solver).__name__}")
    if functions == "refuse":
        raise ValueError("this solver needs the inertia of its matrices: give solver as a "
                         "LinearSolver or a solver name, not a function")
    return solver if functions == "keep" else LinearSolver(default)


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

    def factorise(self, owner: LinearSolver, A: sp.csr_matrix, symmetric: bool):
        t0 = time.perf_counter()
        try:
            if symmetric:
                lu = spla.splu(A.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.001,
                               options={"SymmetricMode": True})
            else:
                lu = spla.splu(A.tocsc())
        except RuntimeError as err:                         # "Factor is exactly singular"
            raise np.linalg.LinAlgError(f"scipy SuperLU: {err}") from err
        owner._count(analyses=1, factorisations=1, symmetric_factorisations=int(symmetric),
                     factor_seconds=time.perf_counter() - t0)

        def negative_pivots():
            # P A P^T = L U with the same P on both sides: U = D L^T, inertia(A) = inertia(D)
            if np.array_equal(lu.perm_r, lu.perm_c):
                return int(np.count_nonzero(lu.U.diagonal() < 0))
            if A.shape[0] <= DENSE_EIGENVALUE_LIMIT:     # pivoted off the diagonal: count
                return int(np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0))
            return -1

        return Factorisation(owner, A.shape[0], symmetric, lu.solve,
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
            # pypardiso searches the whole environment for mkl_rt (slow) unless told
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

    def factorise(self, owner: LinearSolver, A: sp.csr_matrix, symmetric: bool):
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
        owner._count(analyses=int(not same), factorisations=1,
                     symmetric_factorisations=int(symmetric),
                     analysis_seconds=t1 - t0, factor_seconds=t2 - t1)
        negative = int(handle.get_iparm(23)) if symmetric else None
        self.generation += 1
        generation = self.generation

        def solve(b):
            if generation != self.generation:
                raise RuntimeError("this PARDISO factorisation was replaced by a later "
                                   "factorise(); factorise the matrix again")
            x = self._call(handle, 33, M, np.asfortranarray(b.reshape(b.shape[0], -1)))
            return x.reshape(b.shape)

        return Factorisation(owner, A.shape[0], symmetric, solve,
                             (lambda: negative) if symmetric else None)
