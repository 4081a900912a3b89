r"""The sparse direct linear solver: the one place that picks it.

:class:`LinearSolver` runs PARDISO (``pip install 'skwrinkle[fast]'``) when installed,
scipy's SuperLU otherwise; symmetric factorisations for symmetric matrices, with the
count of negative pivots (by Sylvester's law of inertia, the number of negative
eigenvalues: a free stability check at each Newton step), and PARDISO's symbolic
analysis reused while the sparsity pattern stays the same. :func:`as_linear_solver`
turns what a caller passes as ``solver`` (a LinearSolver, a name, None) into one.
"""
from __future__ import annotations

import ctypes
import dataclasses
import importlib.metadata
import importlib.util
import os
import time
from dataclasses import dataclass
from pathlib import Path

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
    analyses (ordering), numerical factorisations and solves. SuperLU orders a
    symmetric pattern at its first factorisation (and an unsymmetric matrix at each):
    those are its analyses, their time is in ``factor_seconds``."""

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
    def is_current(self) -> bool:
        """Whether this is still its solver's last factorisation (PARDISO keeps one set
        of factors: a later factorise() replaces them)."""
        return self._solver._last is self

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
        self._pattern: _Pattern | None = None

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
        A = canonical(A)
        return self._symmetric_values(A, self._pattern_of(A))

    def _symmetric_values(self, A: sp.csr_matrix, pattern: "_Pattern") -> bool:
        r""":math:`\max|A - A^T| \le` tolerance :math:`\max|A|`; on a structurally
        symmetric pattern by the transpose permutation of the pattern (no transpose is
        formed)."""
        tolerance = self.symmetry_tolerance * _max_abs(A.data)
        if pattern.transpose is not None:
            return _max_abs(A.data, A.data, pattern.transpose) <= tolerance
        return bool(abs(A - A.T.tocsr()).max() <= tolerance)

    def _pattern_of(self, A: sp.csr_matrix) -> "_Pattern":
        """The :class:`_Pattern` of A, computed once while the pattern stays the same."""
        last = self._pattern
        if last is None or not last.matches(A):
            last = self._pattern = _Pattern(A.indptr, A.indices, A.shape[0])
        return last

    def factorise(self, A, symmetric: bool | None = None) -> Factorisation:
        """Factorise the square sparse matrix A (any scipy format). ``symmetric=True``:
        A is symmetric by construction (``System.symmetric``): its values are checked
        on the first matrix of each sparsity pattern only, and a ValueError says so if
        they are not; None: the solver's ``symmetric`` setting."""
        if self._pattern is None or not self._pattern.holds(A):
            A = canonical(A)
        if A.shape[0] != A.shape[1]:
            raise ValueError(f"A must be square, got shape {A.shape}")
        if A.nnz and not self._pattern_of(A).full_diagonal:
            A = _with_full_diagonal(A)
        pattern = self._pattern_of(A) if A.nnz else None
        if symmetric is True:
            if pattern is not None and not pattern.symmetric_checked:
                if not self._symmetric_values(A, pattern):
                    raise ValueError("a matrix declared symmetric (System.symmetric) is not: "
                                     f"max|A - A^T| > {self.symmetry_tolerance:g} max|A|; give "
                                     "System(symmetric=False)")
                pattern.symmetric_checked = True
        elif self.symmetric != "auto":
            symmetric = bool(self.symmetric)
        else:
            symmetric = A.nnz == 0 or self._symmetric_values(A, pattern)
        self._last = None                                 # free the previous factors first
        self._last = self._backend.factorise(self, A, symmetric, pattern)
        return self._last

    #: old spelling
    factorize = factorise

    def solve(self, A, b: np.ndarray, symmetric: bool | None = None) -> np.ndarray:
        """x with A x = b (``symmetric`` as in :meth:`factorise`)."""
        return self.factorise(A, symmetric).solve(b)

    __call__ = solve

    @property
    def last_factorisation(self) -> Factorisation | None:
        """The last :meth:`factorise` (None before the first)."""
        return self._last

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


def canonical(A) -> sp.csr_matrix:
    """A as a float CSR matrix with sorted indices and no duplicates; the caller's
    matrix is never changed, and one already so is not copied (nor checked again when
    it says so: :attr:`~scipy.sparse.csr_matrix.has_canonical_format` is kept)."""
    if not (isinstance(A, sp.csr_matrix) and A.dtype == np.float64):
        A = sp.csr_matrix(A, dtype=float)
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    return A


def _max_abs(a: np.ndarray, b: np.ndarray | None = None, order: np.ndarray | None = None,
             block: int = 1 << 16) -> float:
    """max |a - b[order]| (or max |a - b|, or max |a|) block by block: temporaries of
    1e7 entries cost more in page faults than in arithmetic."""
    def other(i):
        if b is None:
            return 0.0
        return b[i:i + block] if order is None else b[order[i:i + block]]
    return max((float(np.abs(a[i:i + block] - other(i)).max()) for i in range(0, a.size, block)),
               default=0.0)


def frozen(a: np.ndarray) -> np.ndarray:
    """``a`` itself if it cannot change (read-only, and so is every array it views),
    else a read-only copy: an index array that a cached pattern may recognise by its
    memory alone (:func:`same_pattern`)."""
    base = a
    while base is not None and not base.flags.writeable:
        base = base.base
    if base is None:
        return a
    copy = a.copy()
    copy.flags.writeable = False
    return copy


def _same_memory(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether ``a`` views exactly the memory of the read-only ``b`` (start, dtype, shape,
    strides): then they are equal without reading either."""
    return (not b.flags.writeable and a.dtype == b.dtype and a.shape == b.shape
            and a.strides == b.strides
            and a.__array_interface__["data"][0] == b.__array_interface__["data"][0])


def same_pattern(M: sp.csr_matrix, indptr: np.ndarray, indices: np.ndarray) -> bool:
    """Whether the CSR matrix M has the structure (``indptr``, ``indices``): the same
    arrays, views of the same :func:`frozen` ones (scipy views the index arrays of a
    matrix made from them), or equal ones."""
    return (M.indptr.size == indptr.size and M.indices.size == indices.size
            and (M.indices is indices or _same_memory(M.indices, indices)
                 or np.array_equal(M.indices, indices))
            and (M.indptr is indptr or _same_memory(M.indptr, indptr)
                 or np.array_equal(M.indptr, indptr)))


class _Pattern:
    """What a factorisation needs of a sparsity pattern (CSR, sorted indices), found once
    per pattern: whether every diagonal entry is stored, the permutation of the stored
    entries that gives the transpose (None if the pattern is not structurally
    symmetric), and the upper triangle (what PARDISO's symmetric modes read) as the
    positions of its entries with its own indptr and indices."""

    def __init__(self, indptr: np.ndarray, indices: np.ndarray, n: int):
        self.indptr, self.indices, self.n = frozen(indptr), frozen(indices), n
        rows = np.repeat(np.arange(n, dtype=indices.dtype), np.diff(indptr))
        on_diagonal = indices == rows
        self.full_diagonal = bool(np.count_nonzero(on_diagonal) == n)
        upper = indices >= rows
        self.upper = np.flatnonzero(upper)       # positions: a gather, faster than a mask
        self.upper_indptr = np.zeros(n + 1, dtype=indptr.dtype)
        np.cumsum(np.bincount(rows[upper], minlength=n), out=self.upper_indptr[1:])
        self.upper_indices = indices[upper]
        order = np.lexsort((rows, indices))                  # the entries column by column
        symmetric = (np.array_equal(np.bincount(indices, minlength=n), np.diff(indptr))
                     and np.array_equal(rows[order], indices))
        self.transpose = order if symmetric else None
        self.symmetric_checked = False      # the values of a declared-symmetric matrix
        self.superlu_order = None           # _SymmetricOrder, after a first factorisation
        self.id = _Pattern.count = getattr(_Pattern, "count", 0) + 1

    def matches(self, A: sp.csr_matrix) -> bool:
        return A.shape == (self.n, self.n) and same_pattern(A, self.indptr, self.indices)

    def holds(self, A) -> bool:
        """Whether A is a float CSR matrix on this very (canonical) pattern's memory: then
        it needs no canonical check nor comparison."""
        return (sp.issparse(A) and A.format == "csr" and A.dtype == np.float64
                and A.shape == (self.n, self.n) and _same_memory(A.indices, self.indices)
                and _same_memory(A.indptr, self.indptr))

    def upper_triangle(self, A: sp.csr_matrix) -> sp.csr_matrix:
        return sp.csr_matrix((A.data[self.upper], self.upper_indices, self.upper_indptr),
                             shape=A.shape)


def _upper_triangle(A: sp.csr_matrix) -> sp.csr_matrix:
    """The upper triangle of a CSR matrix with sorted indices (what PARDISO's symmetric
    modes read), by a mask on its arrays (scipy's ``triu`` goes through COO)."""
    return _Pattern(A.indptr, A.indices, A.shape[0]).upper_triangle(A)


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


#: SuperLU's supernode relaxation and panel size for symmetric shell tangents: smaller
#: than scipy's defaults (see ``benchmarks/solvers.py``)
SUPERLU_OPTIONS = {"relax": 1, "panel_size": 10}


def _symmetric_lu(A, permc_spec: str):
    """SuperLU in symmetric mode (diagonal pivots preferred) of a symmetric A; the CSR
    arrays of A read as CSC are A^T, which is A: no conversion."""
    if A.format == "csr":
        A = sp.csc_matrix((A.data, A.indices, A.indptr), shape=A.shape)
    return spla.splu(A, permc_spec=permc_spec, diag_pivot_thresh=0.001,
                     options={"SymmetricMode": True}, **SUPERLU_OPTIONS)


class _SymmetricOrder:
    """The minimum-degree order SuperLU finds for the first matrix of a symmetric
    pattern, kept for every matrix on it: each is permuted by a gather of its data and
    factorised in its natural order, which skips the ordering (about a tenth of a
    factorisation of a shell tangent) with the same fill. The first matrix too is
    factorised so (it is factorised twice): a solver started anew on the pattern, as a
    resumed run's is, then repeats every factorisation bit for bit."""

    def __init__(self, pattern: "_Pattern", A: sp.csr_matrix):
        self.p = np.argsort(_symmetric_lu(A, "MMD_AT_PLUS_A").perm_c)      # B = A[p][:, p]
        n, nnz = pattern.n, pattern.indices.size
        numbered = sp.csr_matrix((np.arange(1, nnz + 1, dtype=float), pattern.indices,
                                  pattern.indptr), shape=(n, n))
        B = numbered[self.p][:, self.p]
        B.sort_indices()
        self.gather = B.data.astype(np.int64) - 1
        self.indptr, self.indices = frozen(B.indptr), frozen(B.indices)

    def factorise(self, A: sp.csr_matrix):
        B = sp.csc_matrix((A.data[self.gather], self.indices, self.indptr), shape=A.shape)
        lu = _symmetric_lu(B, "NATURAL")
        p = self.p

        def solve(b):
            x = np.empty_like(b, dtype=float)
            x[p] = lu.solve(np.ascontiguousarray(b[p]))
            return x
        return lu, solve


class _ScipyBackend:
    name = "scipy"

    def factorise(self, owner: LinearSolver, A: sp.csr_matrix, symmetric: bool, pattern=None):
        t0 = time.perf_counter()
        order = getattr(pattern, "superlu_order", None) if symmetric else None
        analysed = order is None
        try:
            if (symmetric and order is None and pattern is not None
                    and pattern.transpose is not None):
                order = pattern.superlu_order = _SymmetricOrder(pattern, A)
            if order is not None:
                lu, solve = order.factorise(A)
            else:                # unsymmetric, or without a structurally symmetric pattern
                lu = _symmetric_lu(A, "MMD_AT_PLUS_A") if symmetric else spla.splu(A.tocsc())
                solve = lu.solve
        except RuntimeError as err:                         # "Factor is exactly singular"
            raise np.linalg.LinAlgError(f"scipy SuperLU: {err}") from err
        owner._count(analyses=int(analysed), factorisations=1,
                     symmetric_factorisations=int(symmetric),
                     factor_seconds=time.perf_counter() - t0)

        def negative_pivots():
            # P A P^T = L U with the same P on both sides: U = D L^T, inertia(A) = inertia(D)
            if np.array_equal(lu.perm_r, lu.perm_c):
                return int(np.count_nonzero(lu.U.diagonal() < 0))
            if A.shape[0] <= DENSE_EIGENVALUE_LIMIT:     # pivoted off the diagonal: count
                return int(np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0))
            return -1

        return Factorisation(owner, A.shape[0], symmetric, solve,
                             negative_pivots if symmetric else None)


#: PARDISO's iparm (zero-based) for symmetric matrices on more than one thread: MKL's
#: defaults for them (nested dissection, pivot perturbation 1e-8, which Cholesky does not
#: use, Bunch-Kaufman pivots, the fill reported) with the two-level factorisation,
#: iparm(24) = 1, which on two threads solves about 3x faster and keeps the count of
#: negative pivots (iparm(24) = 10 does not report it) (``benchmarks/pardiso_threads.py``)
SYMMETRIC_IPARM = {mtype: {1: 2, 9: 8, 17: -1, 20: 1, 23: 1} for mtype in (-2, 2)}


def _tell_pypardiso_where_mkl_is() -> None:
    """Set ``PYPARDISO_MKL_RT`` (pypardiso's documented variable) to the mkl_rt library
    of the installed ``mkl`` distribution, when it is unset and the distribution lists
    it: pypardiso otherwise searches the whole environment for it at import."""
    if "PYPARDISO_MKL_RT" in os.environ:
        return
    try:
        files = importlib.metadata.files("mkl") or []
    except importlib.metadata.PackageNotFoundError:
        return
    for path in files:
        if path.name.startswith("libmkl_rt") or path.name.startswith("mkl_rt"):
            located = Path(path.locate()).resolve()
            if located.is_file():
                os.environ["PYPARDISO_MKL_RT"] = str(located)
                return


def _mkl_threads(handle) -> int:
    """The threads MKL runs PARDISO on (1 when it cannot say)."""
    try:
        threads = handle.libmkl.MKL_Get_Max_Threads
    except AttributeError:
        return 1
    threads.restype = ctypes.c_int
    return int(threads())


class _PardisoBackend:
    """pypardiso's PyPardisoSolver driven phase by phase: 11 analysis, 22 numerical
    factorisation, 33 solve (iparm(23): number of negative pivots of LDL^T). The
    one-based index arrays PARDISO reads are made once per sparsity pattern."""

    name = "pardiso"

    def __init__(self, positive_definite: bool, reuse_analysis: bool):
        _tell_pypardiso_where_mkl_is()
        import pypardiso
        self._pypardiso = pypardiso
        self.positive_definite, self.reuse_analysis = positive_definite, reuse_analysis
        self._handles = {}          # mtype -> (PyPardisoSolver, analysed pattern or None)
        self._indices = (None, None, None)      # (pattern id, symmetric) -> ia, ja (one-based)
        self.generation = 0
        self._handle(11)                                       # fail early if MKL is missing

    def _handle(self, mtype):
        if mtype not in self._handles:
            handle = self._pypardiso.PyPardisoSolver(mtype=mtype)
            # pypardiso searches the whole environment for mkl_rt (slow) unless told
            # where it is, through its documented variable: tell the next solvers
            os.environ.setdefault("PYPARDISO_MKL_RT", handle.libmkl._name)
            if mtype in SYMMETRIC_IPARM and _mkl_threads(handle) > 1:
                handle.iparm[0] = 1                      # iparm given, not MKL's defaults
                for index, value in SYMMETRIC_IPARM[mtype].items():
                    handle.iparm[index] = value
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

    def _one_based(self, key, M):
        if self._indices[0] != key:
            self._indices = (key, (M.indptr + 1).astype(np.int32), (M.indices + 1).astype(np.int32))
        return self._indices[1], self._indices[2]

    def _call(self, handle, phase, M, b, ia, ja):
        """PARDISO's phase on M (its one-based ia, ja given) and the right-hand sides b
        (n, nrhs), Fortran order: what pypardiso's _call_pardiso does, without making
        the index arrays again at every call."""
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        int_p, double_p = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
        handle._mkl_pardiso(
            handle.pt.ctypes.data_as(ctypes.POINTER(handle._pt_type[0])),
            ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
            ctypes.byref(ctypes.c_int32(handle.mtype)), ctypes.byref(ctypes.c_int32(phase)),
            ctypes.byref(ctypes.c_int32(M.shape[0])), M.data.ctypes.data_as(double_p),
            ia.ctypes.data_as(int_p), ja.ctypes.data_as(int_p),
            handle.perm.ctypes.data_as(int_p), ctypes.byref(ctypes.c_int32(b.shape[1])),
            handle.iparm.ctypes.data_as(int_p), ctypes.byref(ctypes.c_int32(handle.msglvl)),
            b.ctypes.data_as(double_p), x.ctypes.data_as(double_p), ctypes.byref(error))
        if error.value != 0:
            hint = (" (error -4 with positive_definite=True: the matrix is not positive "
                    "definite)" if error.value == -4 and handle.mtype == 2 else "")
            raise np.linalg.LinAlgError(f"PARDISO mtype {handle.mtype} phase {phase}: "
                                        f"error {error.value}{hint}")
        return x

    def factorise(self, owner: LinearSolver, A: sp.csr_matrix, symmetric: bool, pattern=None):
        mtype = (2 if self.positive_definite else -2) if symmetric else 11
        pattern = pattern or _Pattern(A.indptr, A.indices, A.shape[0])
        M = pattern.upper_triangle(A) if symmetric else A
        M.data = np.ascontiguousarray(M.data, dtype=float)
        ia, ja = self._one_based((pattern.id, symmetric), M)
        handle, analysed = self._handle(mtype)
        dummy = np.zeros((A.shape[0], 1), order="F")
        same = analysed == pattern.id and self.reuse_analysis
        t0 = time.perf_counter()
        if not same:
            self._call(handle, 11, M, dummy, ia, ja)
            self._handles[mtype] = (handle, pattern.id)
        t1 = time.perf_counter()
        self._call(handle, 22, M, dummy, ia, ja)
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
            rhs = np.asfortranarray(b.reshape(b.shape[0], -1), dtype=float)
            return self._call(handle, 33, M, rhs, ia, ja).reshape(b.shape)

        return Factorisation(owner, A.shape[0], symmetric, solve,
                             (lambda: negative) if symmetric else None)
