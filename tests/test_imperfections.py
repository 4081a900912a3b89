"""Imperfection seeding: reproducible, of the asked size, consistent with the DKT unknowns."""
import numpy as np
import pytest
from skfem import MeshTri

from skwrinkle.imperfections import (eigenmode_imperfection, faceted_slopes, interior_vertices,
                                     random_imperfection)
from skwrinkle.materials import Elastic
from skwrinkle.shell import linear_buckling, shell_model, uniform_stress

MESH = MeshTri.init_symmetric().refined(3).with_defaults()


@pytest.mark.parametrize("distribution", ["uniform", "gaussian"])
def test_random_imperfection_is_seeded_sized_and_interior(distribution):
    a = 1e-6
    w0 = random_imperfection(MESH, a, np.random.default_rng(7), distribution)
    again = random_imperfection(MESH, a, np.random.default_rng(7), distribution)
    other = random_imperfection(MESH, a, np.random.default_rng(8), distribution)
    assert np.array_equal(w0, again) and not np.array_equal(w0, other)
    assert np.all(w0[0, MESH.boundary_nodes()] == 0)
    inner = w0[0, interior_vertices(MESH)]
    if distribution == "uniform":
        assert np.abs(inner).max() <= a and np.abs(inner).max() > 0.9 * a
    else:
        assert np.std(inner) == pytest.approx(a, rel=0.2)


def test_faceted_slopes_are_exact_for_a_plane():
    x, y = MESH.p
    slopes = faceted_slopes(MESH, 0.3 * x - 0.7 * y + 2.0)
    assert np.allclose(slopes[0], 0.3) and np.allclose(slopes[1], -0.7)


def test_eigenmode_imperfection_scales_the_buckling_mode():
    model = shell_model(MESH, Elastic(1000.0, 0.3, 0.01))
    fixed, _ = model.constraints({name: "simply_supported" for name in ("left", "right", "top", "bottom")})
    modes = linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=2, part="bending")
    w0 = eigenmode_imperfection(modes, 2e-3)
    assert np.abs(w0[0]).max() == pytest.approx(2e-3)
    assert np.allclose(w0, 2e-3 * modes.deflection(0) / np.abs(modes.deflection(0)[0]).max())
    mixed = eigenmode_imperfection(modes, 1e-3, weights=[1.0, 0.5])
    assert np.abs(mixed[0]).max() == pytest.approx(1e-3)


def test_bad_input():
    with pytest.raises(TypeError, match="Generator"):
        random_imperfection(MESH, 1e-6, 42)
    with pytest.raises(ValueError, match="distribution"):
        random_imperfection(MESH, 1e-6, np.random.default_rng(0), "cauchy")
    with pytest.raises(ValueError, match="amplitude"):
        random_imperfection(MESH, -1.0, np.random.default_rng(0))
