"""The local model on any membrane description: the paper's square through its description
gives today's local model and heights; on a taut panel the local shell reproduces the
global membrane's homogeneous field exactly, through an inland region (a closed Gamma),
a region on a loaded edge (its traction by name) and one on a prescribed edge."""
import numpy as np
import pytest
from skfem import MeshQuad

from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.globallocal.region import region_from_polygon, region_from_wrinkles
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.problems.corner_description import corner_description
from skwrinkle.problems.description import (EdgeDisplacement, EdgeTraction, MembraneProblem,
                                            Support)
from skwrinkle.problems.description_model import solve_description

SMALL = CornerMembrane.small_wrinkling()
PATCH = 50.0


@pytest.fixture(scope="module")
def corner_pair():
    return solve_global(SMALL, max_iter=30), solve_description(corner_description(SMALL))


def test_the_corner_through_its_description_is_the_same_local_model(corner_pair):
    square, described = corner_pair
    options = LocalOptions(density=1, size=PATCH)
    today = local_model(square, options)
    region = region_from_wrinkles(described, 3, size=PATCH)
    assert np.array_equal(region.elements, today.boundary.region.elements)
    model = local_model(described, options, region=region)
    a, b = today.system, model.system
    assert model.parts.ndofs == today.parts.ndofs
    assert np.array_equal(a.fixed, b.fixed)
    assert np.allclose(b.prescribed, a.prescribed, rtol=0, atol=1e-12 * np.abs(a.prescribed).max())
    assert np.allclose(b.external, a.external, rtol=0, atol=1e-12 * np.abs(a.external).max())
    assert [c.number for c in model.parts.lines] == [3]
    first, second = solve_local(today), solve_local(model)
    heights = first.summary()["max_wrinkle_height_um"], second.summary()["max_wrinkle_height_um"]
    assert heights[0] > 2 * SMALL.thickness * 1e3                    # it buckled (um)
    assert heights[1] == pytest.approx(heights[0], rel=1e-8)
    assert np.allclose(second.w_line, first.w_line, rtol=0, atol=1e-8 * np.abs(first.w_line).max())


# ------------------------------------------------ a taut panel: the local shell is exact

LENGTH, HEIGHT, T = 100.0, 50.0, 0.05
N_X, N_Y = 0.5, 0.3                    # N/mm: biaxial, taut everywhere


def panel(loads, supports):
    mesh = MeshQuad.init_tensor(np.linspace(0, LENGTH, 11), np.linspace(0, HEIGHT, 6))
    return MembraneProblem(mesh.with_defaults(), E=3500.0, nu=0.3, thickness=T,
                           loads=loads, supports=supports, name="taut panel")


@pytest.fixture(scope="module")
def pulled():
    problem = panel((EdgeTraction("right", normal=N_X), EdgeTraction("top", normal=N_Y)),
                    (Support("left", ("u",)), Support("bottom", ("v",))))
    return solve_description(problem)


def global_at(result, points):
    """The global membrane displacement (homogeneous: linear in x) at ``points``."""
    return result.membrane.displacement_at(points)


@pytest.mark.parametrize("polygon, section, closed", [
    ([[25, 15], [75, 15], [75, 35], [25, 35]], ((30, 25), (70, 25)), True),   # inland
    ([[55, -1], [101, -1], [101, 30], [55, 30]], ((60, 5), (95, 25)), False),  # loaded edge
])
def test_a_taut_region_reproduces_the_global_field(pulled, polygon, section, closed):
    membrane = pulled.membrane
    strain = membrane.strain[:, 0, 0]
    assert np.allclose(membrane.strain, strain[:, None, None], atol=1e-12)   # homogeneous
    assert strain[0] > 0 and strain[1] > 0 and (membrane.element_class == 0).all()
    region = region_from_polygon(membrane.mesh, polygon)
    model = local_model(pulled, LocalOptions(density=2, section=section), region=region)
    assert model.boundary.parts[0][2] is closed
    assert model.parts.lines == ()                                  # no pin: Gamma only
    if not closed:
        assert "right" in model.shell.mesh.boundaries
        assert np.abs(model.system.external).sum() == pytest.approx(N_X * 30.0, rel=1e-12)
    result = solve_local(model)
    mesh = model.shell.mesh
    d = model.shell.dofs
    uv = np.array([result.x[d.u], result.x[d.v]])
    expected = global_at(pulled, mesh.p)
    scale = np.abs(expected).max()
    assert np.abs(uv - expected).max() < 1e-7 * scale
    assert np.abs(result.w).max() < 1e-3 * T                         # it stays flat


def test_a_prescribed_edge_holds_its_values_and_w(pulled):
    problem = panel((EdgeDisplacement("top", u=0.02, v=0.05),), (Support("bottom"),))
    result = solve_description(problem)
    region = region_from_polygon(result.membrane.mesh, [[35, 20], [65, 20], [65, 51], [35, 51]])
    model = local_model(result, LocalOptions(density=1, section=((40, 30), (60, 30))),
                        region=region)
    mesh, d, system = model.shell.mesh, model.shell.dofs, model.system
    top = np.unique(mesh.facets[:, mesh.boundaries["top"]])
    value = dict(zip(system.fixed.tolist(), system.prescribed.tolist()))
    assert all(value[k] == 0.02 for k in d.u[top]) and all(value[k] == 0.05 for k in d.v[top])
    assert all(value[k] == 0.0 for k in d.w[top])
    gamma = model.boundary.chain
    assert set(d.u[gamma]) <= set(value) and "bottom" not in mesh.boundaries


def test_a_section_outside_the_region_is_refused(pulled):
    region = region_from_polygon(pulled.membrane.mesh, [[55, -1], [101, -1], [101, 30], [55, 30]])
    with pytest.raises(ValueError, match="section = .* leaves the local region"):
        local_model(pulled, LocalOptions(density=1, section=((30, 25), (70, 25))), region=region)
