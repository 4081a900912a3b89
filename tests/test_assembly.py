"""The scatter and the coupling of parts: against dense sums; the HRZ lumped mass:
against the area shares."""
import numpy as np
import pytest
import scipy.sparse as sp
from skfem import (Basis, ElementTriMorley, ElementTriP1, ElementTriP2, ElementVector,
                   LinearForm, MeshTri)

from skwrinkle.assembly import Coupled, Scatter, lumped_mass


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


def vertex_areas(mesh):
    return LinearForm(lambda v, w: v).assemble(Basis(mesh, ElementTriP1()))


def test_lumped_mass_of_lagrange_bases_is_the_area_per_component():
    mesh = MeshTri.init_tensor(np.linspace(0, 2, 5), np.linspace(0, 1, 4))
    p1 = Basis(mesh, ElementVector(ElementTriP1()))
    mass = lumped_mass(p1, thickness=0.01)
    for row in p1.nodal_dofs:
        assert np.allclose(mass[row], 0.01 * vertex_areas(mesh))
    p2 = Basis(mesh, ElementVector(ElementTriP2()))
    mass2 = lumped_mass(p2, ndofs=p2.N + 3)
    assert mass2.shape == (p2.N + 3,) and np.all(mass2[:p2.N] > 0) and np.all(mass2[p2.N:] == 0)
    assert np.isclose(mass2[p2.nodal_dofs[0]].sum() + mass2[p2.facet_dofs[0]].sum(), 2.0)


def test_lumped_mass_for_named_translations_of_a_composite_basis():
    mesh = MeshTri.init_tensor(np.linspace(0, 2, 5), np.linspace(0, 1, 4))
    shell = Basis(mesh, ElementVector(ElementTriP1()) * ElementTriMorley())
    u, v, w = shell.nodal_dofs                     # Morley: w at vertices, slopes on facets
    mass = lumped_mass(shell, [u, v, w])
    assert np.allclose(mass[w], vertex_areas(mesh)) and np.allclose(mass[u], mass[w])
    assert np.all(mass[shell.facet_dofs.ravel()] == 0) and np.isclose(mass.sum(), 3 * 2.0)
    with pytest.raises(ValueError, match="translations\\[0\\] has 4 dofs"):
        lumped_mass(shell, [u[:4]])
    with pytest.raises(ValueError, match="thickness"):
        lumped_mass(shell, [u], thickness=-1.0)
