"""Two-way global/local coupling on the small corner membrane of tests/test_globallocal.py:
the transfer as a linear map u_L = T u_G, the mixed model, the iterative coupling."""
import numpy as np
import pytest

from skwrinkle.globallocal import (boundary_displacements, local_boundary,
                                   region_from_wrinkles)
from skwrinkle.globallocal.boundary import transfer_matrix
from skwrinkle.problems.corner import CornerMembrane, solve_global

SMALL = CornerMembrane.small_wrinkling()
PATCH = 50.0


@pytest.fixture(scope="module")
def global_small():
    return solve_global(SMALL, max_iter=30)


# -------------------------------------------------- (1) the transfer as a matrix

@pytest.mark.parametrize("method", ["spline", "fe"])
@pytest.mark.parametrize("density", [1, 3])
def test_the_transfer_matrix_is_the_transfer(global_small, method, density):
    """T @ u_G equals boundary_displacements to round-off, for the global solution and
    for random nodal data (the map is linear); T reproduces constant and linear fields
    (so T^T keeps the resultant and the moment of Gamma forces)."""
    region = region_from_wrinkles(global_small, 3, size=PATCH)
    boundary = local_boundary(region, global_small.membrane.element_class, density)
    T = transfer_matrix(boundary, method)
    assert T.shape == (boundary.chain.size, region.base.nvertices)
    rng = np.random.default_rng(1)
    for u in (global_small.membrane.displacement, rng.standard_normal((2, T.shape[1]))):
        reference = boundary_displacements(boundary, u, method)
        assert np.abs(T @ u.T - reference.T).max() <= 1e-14 * np.abs(reference).max()
    p = region.base.p
    chain_points = boundary.mesh.p[:, boundary.chain]
    for field, expected in ((np.ones(p.shape[1]), np.ones(boundary.chain.size)),
                            (p[0], chain_points[0]), (p[1], chain_points[1])):
        assert np.allclose(T @ field, expected, rtol=0, atol=1e-12 * p.max())
    with pytest.raises(ValueError, match="method = 'cubic' is not known"):
        transfer_matrix(boundary, "cubic")
