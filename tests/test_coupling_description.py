"""Two-way coupling on any membrane description (issue 18 on issue 19's descriptions): the
paper's square through its description gives the corner path's mixed model and iterate to
round-off; on a panel with a pin, a clamp, a prescribed edge, an edge traction and point
loads (some inside the region, some outside) the iteration converges to the mixed model."""
from dataclasses import replace

import numpy as np
import pytest
from skfem import MeshQuad

from skwrinkle.globallocal import LocalOptions, global_local, local_boundary, local_model
from skwrinkle.globallocal.coupling import (CouplingOptions, MembraneLocal, iterative_coupling,
                                            two_way)
from skwrinkle.globallocal.mixed import mixed_model, solve_mixed
from skwrinkle.globallocal.region import region_from_polygon, region_from_wrinkles
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.problems.corner_description import corner_description
from skwrinkle.problems.description import (EdgeDisplacement, EdgeTraction, MembraneProblem,
                                            Pin, PointLoad, Support)
from skwrinkle.problems.description_model import solve_description

SMALL = CornerMembrane.small_wrinkling()
OPTIONS = LocalOptions(density=2, size=50.0)


def test_the_corner_through_its_description_is_the_same_two_way_analysis():
    """The same mixed system (unknowns, supports, loads, forces and tangent at a random
    state) and the same converged iterate as the corner path, to round-off."""
    square, described = solve_global(SMALL, max_iter=30), solve_description(corner_description(SMALL))
    corner = local_model(square, OPTIONS)
    model = local_model(described, OPTIONS, region=region_from_wrinkles(described, 3, size=50.0))
    a, b = mixed_model(square, OPTIONS, corner).system, mixed_model(described, OPTIONS, model).system
    assert a.ndofs == b.ndofs and np.array_equal(a.fixed, b.fixed)
    assert np.abs(b.external - a.external).max() < 1e-12 * np.abs(a.external).max()
    y = np.random.default_rng(3).standard_normal(a.ndofs) * 1e-3
    (fa, Ka), (fb, Kb) = a.internal(y), b.internal(y)
    assert np.abs(fb - fa).max() < 1e-12 * np.abs(fa).max()
    assert abs(Kb - Ka).max() < 1e-12 * abs(Ka).max()
    options = CouplingOptions(tolerance=1e-10)
    first, second = iterative_coupling(square, corner, options), iterative_coupling(described, model, options)
    assert second.iterations == first.iterations
    for p, q in ((first.local_x, second.local_x), (first.global_x, second.global_x),
                 (first.gamma_displacement, second.gamma_displacement)):
        assert np.abs(q - p).max() < 1e-10 * np.abs(p).max()


# ------------------------------------------ a panel with every kind of load and support

LENGTH, HEIGHT, T = 100.0, 50.0, 0.05
REGION = [[55, -1], [101, -1], [101, 31], [55, 31]]        # on the bottom and right edges


@pytest.fixture(scope="module")
def panel():
    """Clamped on the left, the right edge pulled 0.05 mm, the bottom edge pulled down,
    a pin along the top with its cable up, a point load inside and one outside the
    region: taut everywhere, so that the mixed model has one solution."""
    mesh = MeshQuad.init_tensor(np.linspace(0, LENGTH, 11), np.linspace(0, HEIGHT, 6))
    problem = MembraneProblem(
        mesh.with_defaults(), E=3500.0, nu=0.3, thickness=T,
        loads=(EdgeDisplacement("right", u=0.05), EdgeTraction("bottom", normal=0.2),
               PointLoad("inside", (0.4, -0.3)), PointLoad("outside", (-0.3, 0.2))),
        supports=(Support("left"),), pins=(Pin("top", 10.0),),
        points={"inside": (80.0, 20.0), "outside": (30.0, 20.0)}, name="pulled panel")
    return solve_description(problem)


def test_the_iteration_converges_to_the_mixed_model_on_a_described_panel(panel):
    """Gamma to 1e-6 relative; the mixed model keeps the prescribed edge and the clamp
    (the shell's u on the right edge is 0.05 mm), its outside carries the pin; the
    two-way Gamma moves from the one-way one (the shell's finer field pushes back)."""
    options = LocalOptions(density=2, section=((60.0, 5.0), (95.0, 25.0)))
    region = region_from_polygon(panel.membrane.mesh, REGION)
    local = local_model(panel, options, region=region)
    mixed = solve_mixed(mixed_model(panel, options, local), rtol=1e-11)
    assert [c.number for c in mixed.model.outside.lines] == [1]
    assert mixed.local.path.stable and np.abs(mixed.local.w).max() < 1e-3 * T      # flat: taut
    mesh, d = local.shell.mesh, local.shell.dofs
    right = np.unique(mesh.facets[:, mesh.boundaries["right"]])
    assert np.allclose(mixed.local.x[d.u[right]], 0.05, rtol=0, atol=1e-14)
    steps = []
    result = iterative_coupling(panel, local, CouplingOptions(tolerance=1e-10),
                                progress=steps.append)
    uv = mixed.gamma_displacement
    gap = np.abs(result.gamma_displacement - uv).max() / np.abs(uv).max()
    one_way = np.abs(local.gamma_displacement - uv).max() / np.abs(uv).max()
    print(f"iterations {result.iterations}, Gamma {gap:.2e} relative to the mixed model "
          f"(one-way {one_way:.2e})")
    assert gap < 1e-6 and one_way > 1e3 * gap
    assert result.iterations == len(steps) < 30


def test_two_way_runs_both_models_on_a_description(panel):
    """coupling = 'mixed' and 'iterative' through two_way (what global_local and the CLI
    call), which agree on how far Gamma moves; global_local takes a description's
    two-way coupling (it refuses the several regions, not the problem)."""
    options = LocalOptions(density=1, section=((60.0, 5.0), (95.0, 25.0)))
    region = region_from_polygon(panel.membrane.mesh, REGION)
    results = {}
    for coupling in ("mixed", "iterative"):
        model = local_model(panel, options, region=region)
        run = two_way(panel, replace(options, coupling=coupling), model=model)
        results[coupling] = run.summary()["coupling"]
    assert results["mixed"]["kind"] == "mixed" and results["iterative"]["kind"] == "iterative"
    assert results["iterative"]["gamma_shift_um"] == pytest.approx(
        results["mixed"]["gamma_shift_um"], rel=1e-4)
    with pytest.raises(ValueError, match="several regions"):
        global_local(panel, LocalOptions(coupling="mixed", region="all"))


def test_the_global_elements_as_local_model_converge_in_one_iteration_on_a_description(panel):
    """MembraneLocal on the described panel (its loads, prescribed edge and clamp in the
    region, the pin outside): the first mismatch is at round-off and the global state
    stays the plain global solution."""
    region = region_from_polygon(panel.membrane.mesh, REGION)
    boundary = local_boundary(region, panel.membrane.element_class, 1)
    result = iterative_coupling(panel, MembraneLocal(panel, boundary), CouplingOptions())
    assert result.iterations == 1 and result.history[0].mismatch < 1e-10
    assert np.array_equal(result.global_x, panel.x)
