"""The scatter and the coupling of parts: against dense sums."""
import numpy as np
import pytest
import scipy.sparse as sp

from skwrinkle.assembly import Coupled, Scatter


class _Quadratic:
    """A part with energy x^T A x / 2 on the first ``ndofs`` unknowns."""

    def __init__(self, A):
        self.A = sp.csr_matrix(A)
        self.ndofs = self.A.shape[0]

    def internal(self, x):
        return self.A @ x, self.A


def test_coupled_sums_parts_of_different_sizes():
    rng = np.random.default_rng(0)
    blocks = [rng.standard_normal((n, n)) * (rng.random((n, n)) < 0.4) for n in (9, 12, 12)]
    coupled = Coupled(12, tuple(_Quadratic(B) for B in blocks))
    x = rng.standard_normal(12)
    f, K = coupled.internal(x)
    dense = sum(np.pad(B, (0, 12 - B.shape[0])) for B in blocks)
    np.testing.assert_allclose(K.toarray(), dense, rtol=0, atol=1e-15)
    np.testing.assert_allclose(f, dense @ x, rtol=1e-14)


def test_scatter_adds_a_matrix_of_its_own_pattern_only():
    dofs = np.array([[0, 1], [1, 2], [2, 3]])           # (nloc, nelems): two elements
    scatter = Scatter(dofs, 4)
    rng = np.random.default_rng(1)
    Ke1, Ke2 = rng.standard_normal((2, 2, 3, 3))
    K = scatter.matrix(Ke2, plus=scatter.matrix(Ke1))
    np.testing.assert_allclose(K.toarray(), (scatter.matrix(Ke1) + scatter.matrix(Ke2)).toarray())
    with pytest.raises(ValueError, match="same pattern"):
        scatter.matrix(Ke1, plus=sp.identity(4, format="csr"))
