"""The fast paths against the reference ones (issue 22): the compiled shell kernel against
the numpy kernel, the per-pattern indices of the linear solver and of Newton's free block
against scipy's own operations, the stability verdict by inertia against eigenvalues, and
the fixed-pattern assembly against scikit-fem's."""
import numpy as np
import pytest
import scipy.sparse as sp
from skfem import Basis, BilinearForm, ElementTriP1, MeshTri, asm
from skfem.helpers import dot, grad

from skwrinkle.assembly import Scatter
from skwrinkle.materials import Elastic
from skwrinkle import fused
from skwrinkle.shell import shell_model
from skwrinkle.solvers import LinearSolver, System, stability
from skwrinkle.assembly import Coupled
from skwrinkle.solvers import linear
from skwrinkle.solvers.linear import _Pattern, canonical, frozen, same_pattern
from skwrinkle.solvers.system import plus_on_pattern


def _random_symmetric(n, density, rng, shift=0.0):
    A = sp.random(n, n, density=density, random_state=np.random.RandomState(rng.integers(1 << 30)))
    A = (A + A.T + sp.diags(rng.uniform(1.0, 2.0, n) + shift)).tocsr()
    A.sort_indices()
    return A


# ---------------------------------------------------------------------------- the kernel

@pytest.mark.parametrize("in_plane", ["P1", "P2"])
def test_compiled_kernel_equals_the_numpy_kernel(in_plane, monkeypatch):
    """Where numba is installed (the fast and test extras) the compiled loop runs by
    default and gives the numpy kernel's element arrays to round-off, for the stress of
    the state, no stress and a given stress; without numba the numpy kernel runs."""
    model = shell_model(MeshTri.init_sqsymmetric().refined(2), Elastic(3500.0, 0.3, 0.01),
                        in_plane=in_plane)
    rng = np.random.default_rng(0)
    x = 1e-2 * rng.standard_normal(model.ndofs)
    given = rng.standard_normal((3,) + model.dx.shape)
    kernel = model.kernel

    def arrays(on, stress, force, stiffness):
        monkeypatch.setenv("SKWRINKLE_FUSED", "1" if on else "0")
        return kernel.element_arrays(model.material, model._beta0, x, force, stiffness, stress)

    monkeypatch.delenv("SKWRINKLE_FUSED", raising=False)
    try:
        import numba  # noqa: F401
        has_numba = True
    except ImportError:
        has_numba = False
    assert fused.available() == has_numba
    if not has_numba:
        f, K = model.internal(x)                   # the numpy kernel, the default here
        assert np.all(np.isfinite(K.data)) and f.shape == (model.ndofs,)
        return
    for stress, force, stiffness in ((None, True, True), (False, False, True),
                                     (given, False, False), (None, True, False)):
        (f1, K1), (f0, K0) = arrays(True, stress, force, stiffness), arrays(False, stress,
                                                                            force, stiffness)
        assert np.abs(K1 - K0).max() <= 1e-13 * np.abs(K0).max()
        assert np.array_equal(K1, K1.transpose(0, 2, 1))          # mirrored: exactly symmetric
        if force:
            assert np.abs(f1 - f0).max() <= 1e-13 * np.abs(f0).max()
        else:
            assert f1 is None and f0 is None


@pytest.mark.parametrize("element", ["quad", "tri"])
def test_compiled_membrane_kernel_equals_the_numpy_kernel(element, monkeypatch):
    """The wrinkling membrane's compiled kernel (numba installed) gives the numpy
    kernel's force and tangent to round-off at a state with taut, wrinkled and slack
    points; without numba the numpy kernel runs."""
    from skwrinkle.membrane import membrane_fields, membrane_model
    from skwrinkle.problems.corner import CornerMembrane
    problem = CornerMembrane.small(element=element)
    model = membrane_model(problem.mesh(), problem.material, "Q1" if element == "quad" else "P1")
    x = 1e-2 * np.random.default_rng(5).standard_normal(model.ndofs)
    q = membrane_fields(model.basis, model.material, x)
    assert len(np.unique(q["response"].state)) == 3               # taut, wrinkled, slack

    def kernel(on):
        monkeypatch.setenv("SKWRINKLE_FUSED", "1" if on else "0")
        return model.kernel(q)
    f0, K0 = kernel(False)
    monkeypatch.delenv("SKWRINKLE_FUSED")
    if not fused.available():
        f, K = model.kernel(q)
        assert np.array_equal(f, f0) and np.array_equal(K.data, K0.data)
        return
    f1, K1 = kernel(True)
    assert np.abs(f1 - f0).max() <= 1e-13 * np.abs(f0).max()
    assert np.array_equal(K1.indices, K0.indices)
    assert np.abs(K1.data - K0.data).max() <= 1e-13 * np.abs(K0.data).max()


# ---------------------------------------------------------------------------- linear solver

def test_pattern_indices_equal_scipy():
    """The upper triangle, the transpose permutation and the full-diagonal flag of a
    pattern, found once, equal scipy's triu, transpose and diagonal."""
    rng = np.random.default_rng(1)
    A = _random_symmetric(300, 0.02, rng)
    pattern = _Pattern(A.indptr, A.indices, A.shape[0])
    assert pattern.full_diagonal and pattern.transpose is not None
    upper = pattern.upper_triangle(A)
    assert (upper != sp.triu(A).tocsr()).nnz == 0 and upper.has_sorted_indices
    assert np.array_equal(A.data[pattern.transpose], A.T.tocsr().data)
    B = A.tolil()
    B[3, 3], B[0, 7] = 0.0, 1.0                       # a structurally unsymmetric pattern
    B = B.tocsr()
    B.eliminate_zeros()
    other = _Pattern(B.indptr, B.indices, B.shape[0])
    assert not other.full_diagonal and other.transpose is None


@pytest.mark.parametrize("asymmetry, symmetric", [(0.0, True), (1e-13, True), (1e-6, False)])
def test_symmetry_check_by_the_transpose_permutation(asymmetry, symmetric):
    """symmetric='auto' detects symmetry within the tolerance on a fixed pattern, as the
    check by A - A^T does, and the solution is right either way."""
    rng = np.random.default_rng(2)
    A = _random_symmetric(200, 0.03, rng)
    A.data = A.data * (1 + asymmetry * rng.standard_normal(A.nnz))
    solver = LinearSolver("scipy")
    assert solver.is_symmetric(A) == symmetric
    assert (abs(A - A.T).max() <= 1e-10 * abs(A).max()) == symmetric
    b = rng.standard_normal(200)
    x = solver.solve(A, b)
    assert np.linalg.norm(A @ x - b) <= 1e-9 * np.linalg.norm(b)
    assert solver.stats.symmetric_factorisations == int(symmetric)


def test_a_missing_diagonal_entry_is_stored_and_the_pattern_kept_apart():
    """A pattern without a diagonal entry gets one (an explicit zero) before it is
    factorised, and a later matrix of another pattern is not mistaken for it."""
    A = sp.csr_matrix(np.array([[0.0, 1.0], [1.0, 0.0]]))
    solver = LinearSolver("scipy")
    assert np.allclose(solver.solve(A, np.array([1.0, 2.0])), [2.0, 1.0])
    B = sp.csr_matrix(np.array([[2.0, 0.0], [0.0, 4.0]]))
    assert np.allclose(solver.solve(B, np.array([1.0, 2.0])), [0.5, 0.5])
    assert solver.factorise(B).negative_pivots == 0
    assert solver.factorise(A).negative_pivots == 1


def test_free_block_and_sums_on_a_fixed_pattern_equal_scipy():
    """System.free_matrix equals K[free][:, free] for every matrix of a pattern (and
    after the pattern changes); plus_on_pattern equals A + D, keeps its positions for
    every matrix of the pattern, and falls back to the sparse sum where D leaves A's
    pattern."""
    rng = np.random.default_rng(3)
    n = 120
    K = _random_symmetric(n, 0.05, rng)
    system = System(n, lambda x: (x, K), np.zeros(n), fixed=[0, 5, 17, 119])
    free = system.free
    for scale in (1.0, -3.0):
        K2 = K.copy()
        K2.data *= scale
        block = system.free_matrix(K2)
        assert (block != K2[free][:, free]).nnz == 0 and block.has_canonical_format
    other = _random_symmetric(n, 0.05, rng)
    assert (system.free_matrix(other) != other[free][:, free]).nnz == 0
    A = system.free_matrix(K)
    D = sp.diags(rng.uniform(1, 2, A.shape[0])).tocsr()
    total, positions = plus_on_pattern(A, D)
    assert positions is not None and (total != A + D).nnz == 0
    again, same = plus_on_pattern(A, D, positions)
    assert same is positions and (again != A + D).nnz == 0
    B = system.free_matrix(-2.0 * K)              # a new matrix of the pattern: no search
    later, kept = plus_on_pattern(B, D, positions)
    assert kept is positions and (later != B + D).nnz == 0
    assert np.array_equal(A.data, system.free_matrix(K).data)          # A itself unchanged
    outside = sp.csr_matrix(([1.0], ([0], [A.shape[0] - 1])), shape=A.shape)
    if A[0, A.shape[0] - 1] == 0:
        summed, none = plus_on_pattern(A, outside)
        assert none is None and (summed != A + outside).nnz == 0


def test_the_canonical_flags_tell_the_truth_and_frozen_patterns_are_known_by_memory(monkeypatch):
    """Scatter, Coupled, the free block and plus_on_pattern mark their matrices canonical
    only where scipy's own check says so; a view of a frozen index array is the same
    pattern without reading it, a writeable copy is compared by value; overwrite adds
    the damping to A's own data."""
    rng = np.random.default_rng(11)
    basis = Basis(MeshTri.init_sqsymmetric().refined(2), ElementTriP1())
    scatter = Scatter(basis.element_dofs, basis.N)
    R = rng.standard_normal((basis.nelems, 3, 3))
    K = scatter.matrix(R @ R.transpose(0, 2, 1) + np.eye(3))             # positive definite

    class Part:
        ndofs = basis.N

        def internal(self, x):
            return np.zeros(self.ndofs), K

    class Small:
        ndofs = basis.N + 1

        def internal(self, x):
            return np.zeros(self.ndofs), sp.csr_matrix(
                ([2.0, 0.1, 0.1], ([basis.N, 0, 3], [basis.N, 3, 0])), shape=(self.ndofs,) * 2)
    _, total = Coupled(basis.N + 1, (Part(), Small())).internal(np.zeros(basis.N + 1))
    system = System(basis.N + 1, lambda x: (x, total), np.zeros(basis.N + 1), fixed=[0, 7])
    block = system.free_matrix(total)
    D = sp.diags(rng.uniform(1, 2, block.shape[0])).tocsr()
    damped, positions = plus_on_pattern(block, D)
    for M in (K, total, block, damped):
        fresh = sp.csr_matrix((M.data, M.indices, M.indptr), shape=M.shape)
        assert M.has_canonical_format and fresh.has_canonical_format   # scipy's own check
    assert frozen(K.indices) is K.indices                              # read-only already
    copy = frozen(np.arange(5))
    assert not copy.flags.writeable
    writeable = block.indices.copy()
    assert not frozen(writeable).flags.writeable and frozen(writeable) is not writeable
    later = system.free_matrix(3.0 * total)
    calls = []
    original = np.array_equal
    monkeypatch.setattr(np, "array_equal", lambda a, b: calls.append(1) or original(a, b))
    assert same_pattern(later, block.indptr, block.indices) and not calls   # by memory
    assert same_pattern(later, block.indptr.copy(), writeable) and calls    # by value
    monkeypatch.undo()
    data = later.data
    summed, kept = plus_on_pattern(later, D, positions, overwrite=True)
    assert kept is positions and np.shares_memory(summed.data, data)
    assert np.allclose(summed.toarray(), 3.0 * block.toarray() + D.toarray())
    solver, checked = LinearSolver("scipy"), []
    monkeypatch.setattr(linear, "canonical", lambda A: checked.append(1) or canonical(A))
    first = solver.factorise(damped, symmetric=True).solve(np.ones(damped.shape[0]))
    again = solver.factorise(summed, symmetric=True).solve(np.ones(damped.shape[0]))
    assert len(checked) == 1                  # the second matrix is on the first's memory
    assert np.allclose(damped @ first, 1.0) and np.allclose(summed @ again, 1.0)


def test_a_declared_symmetric_matrix_is_checked_once_per_pattern(monkeypatch):
    """factorise(A, symmetric=True) (System.symmetric) checks the values of the first
    matrix of each sparsity pattern only and solves as the checked path does; a declared
    matrix that is not symmetric is refused."""
    rng = np.random.default_rng(5)
    A = _random_symmetric(200, 0.05, rng) + 20 * sp.eye(200)
    A = sp.csr_matrix(A)
    b = rng.standard_normal(200)
    checked = LinearSolver("scipy").solve(A, b)                       # the checked path
    solver = LinearSolver("scipy")
    checks = []
    original = LinearSolver._symmetric_values
    monkeypatch.setattr(LinearSolver, "_symmetric_values",
                        lambda self, M, pattern: checks.append(1) or original(self, M, pattern))
    x = solver.factorise(A, symmetric=True).solve(b)
    again = solver.factorise(2.0 * A, symmetric=True).solve(b)        # the same pattern
    assert len(checks) == 1
    assert np.allclose(again, 0.5 * x) and np.allclose(A @ x, b)
    assert np.array_equal(x, checked)
    other = sp.csr_matrix(A + sp.diags(np.ones(199), 1) + sp.diags(np.ones(199), -1))
    solver.factorise(other, symmetric=True)                           # a new pattern
    assert len(checks) == 2
    lopsided = A.copy()
    off = np.flatnonzero(lopsided.indices[:lopsided.indptr[1]] != 0)[0]
    lopsided.data[off] += 1.0                        # A[0, j], j > 0, and not A[j, 0]
    with pytest.raises(ValueError, match=r"a matrix declared symmetric \(System.symmetric\) "
                       r"is not"):
        LinearSolver("scipy").factorise(lopsided, symmetric=True)


def test_the_models_declare_their_tangents_symmetric():
    from skwrinkle.globallocal import LocalOptions, local_model
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    square = solve_global(CornerMembrane.small_wrinkling(), max_iter=30)
    model = local_model(square, LocalOptions(density=1))
    assert square.model.system.symmetric and model.system.symmetric
    for system in (square.model.system, model.system):
        x = model.parts.initial_state() if system is model.system else square.x
        K = system.free_matrix(system.internal(x)[1])
        assert abs(K - K.T).max() <= 1e-12 * abs(K).max()


# ---------------------------------------------------------------------------- inertia

@pytest.mark.parametrize("shift", [-0.01, 0.0, 0.01])
def test_stability_verdict_by_inertia_equals_the_eigenvalues(shift):
    """A chain of 800 springs with eigenvalues 2 - 2 cos(k pi/(n+1)) + shift: the verdict
    and the count of negative eigenvalues by the inertia of two factorisations equal
    those of the eigenvalues (and of ARPACK's)."""
    n = 800
    K = sp.diags([-np.ones(n - 1), np.full(n, 2.0 + shift), -np.ones(n - 1)], [-1, 0, 1],
                 format="csr")
    system = System(n, lambda x: (K @ x, K), np.zeros(n))
    exact = 2 - 2 * np.cos(np.arange(1, n + 1) * np.pi / (n + 1)) + shift
    fast = stability(system, np.zeros(n), eigenvalues=False, solver="scipy")
    full = stability(system, np.zeros(n), solver="scipy")
    threshold = fast.tolerance * fast.scale
    assert fast.method.startswith("inertia") and fast.eigenvalues.size == 0
    assert fast.stable == full.stable == bool(exact.min() > threshold)
    assert fast.negative_eigenvalues == np.count_nonzero(exact < -threshold)
    assert str(fast).startswith("stable" if fast.stable else "UNSTABLE")


def test_negative_pivots_count_the_negative_eigenvalues():
    """The negative pivots of SuperLU's symmetric factorisation equal the number of
    negative eigenvalues of an indefinite matrix."""
    rng = np.random.default_rng(4)
    A = _random_symmetric(400, 0.01, rng, shift=-2.5)
    negative = np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0)
    assert 0 < negative < 400
    assert LinearSolver("scipy").factorise(A).negative_pivots == negative


def test_superlu_orders_a_symmetric_pattern_once():
    """SuperLU orders the first matrix of a symmetric pattern (one analysis) and
    factorises the later ones on it in that order: solutions equal to those of a fresh
    factorisation to round-off, for one and several right-hand sides, and the negative
    pivots still counting the negative eigenvalues."""
    rng = np.random.default_rng(5)
    first = _random_symmetric(400, 0.01, rng, shift=6.0)
    solver = LinearSolver("scipy", symmetric=True)
    assert solver.factorise(first).negative_pivots == 0
    for shift in (0.0, -8.5):
        A = first.copy()
        A.data = A.data * rng.uniform(0.9, 1.1, A.nnz)
        A = canonical(((A + A.T) / 2 + sp.diags(np.full(400, shift))).tocsr())
        assert same_pattern(A, first.indptr, first.indices)
        ordered, fresh = solver.factorise(A), LinearSolver("scipy", symmetric=True).factorise(A)
        b = rng.normal(size=(400, 3))
        for rhs in (b, b[:, 0]):
            x, expected = ordered.solve(rhs), fresh.solve(rhs)
            assert x.shape == rhs.shape
            assert np.abs(x - expected).max() < 1e-10 * np.abs(expected).max()
        negative = np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0)
        assert ordered.negative_pivots == fresh.negative_pivots == negative
    assert 0 < negative < 400
    assert (solver.stats.analyses, solver.stats.factorisations) == (1, 3)


# ---------------------------------------------------------------------------- assembly

def test_fixed_pattern_assembly_equals_scikit_fem():
    """Scatter.matrix of the element matrices of the Laplacian equals scikit-fem's asm,
    and adding a matrix of the same pattern adds the data arrays."""
    basis = Basis(MeshTri.init_sqsymmetric().refined(3), ElementTriP1())

    @BilinearForm
    def laplace(u, v, _):
        return dot(grad(u), grad(v))
    reference = asm(laplace, basis).tocsr()
    G = np.array([basis.basis[i][0].grad for i in range(basis.Nbfun)])   # (3, 2, nel, nqp)
    Ke = np.einsum("ijeq,kjeq,eq->eik", G, G, basis.dx)
    scatter = Scatter(basis.element_dofs, basis.N)
    K = scatter.matrix(Ke)
    assert abs(K - reference).max() <= 1e-12 * abs(reference).max()
    twice = scatter.matrix(Ke, plus=K)
    assert np.array_equal(twice.indices, K.indices) and np.allclose(twice.data, 2 * K.data)
