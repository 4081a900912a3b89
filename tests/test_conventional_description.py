"""The conventional model of any membrane description (issue 19, item 1): the paper's
square through its description is CMk (the same system to round-off, the same solved
deflection); on a taut panel the whole-membrane shell reproduces the global membrane."""
import numpy as np
import pytest
from skfem import MeshTri

from skwrinkle.globallocal import conventional_model, solve_conventional
from skwrinkle.postprocess import Line
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.problems.corner_description import corner_description
from skwrinkle.problems.description import EdgeTraction, FreeFloating, MembraneProblem, Support
from skwrinkle.problems.description_model import solve_description

SMALL = CornerMembrane.small_wrinkling()


@pytest.mark.parametrize("shell", ["dkt", "mitc4"])
def test_the_corner_through_its_description_is_cmk(shell):
    cmk = conventional_model(SMALL, 2, shell=shell)
    described = conventional_model(corner_description(SMALL), 2, shell=shell)
    a, b = cmk.system, described.system
    assert np.array_equal(cmk.parts.shell.mesh.p, described.parts.shell.mesh.p)
    assert np.array_equal(cmk.parts.shell.mesh.t, described.parts.shell.mesh.t)
    assert np.array_equal(a.fixed, b.fixed) and np.array_equal(a.prescribed, b.prescribed)
    assert abs(cmk.T - described.T).max() == 0
    assert np.abs(a.external - b.external).max() <= 1e-12 * np.abs(a.external).max()
    x = cmk.parts.initial_state() + 1e-4 * np.random.default_rng(1).standard_normal(a.ndofs)
    (fa, Ka), (fb, Kb) = a.internal(x), b.internal(x)
    assert np.abs(fa - fb).max() <= 1e-12 * np.abs(fa).max()
    assert abs(Ka - Kb).max() <= 1e-12 * abs(Ka).max()
    assert np.array_equal(a.mass, b.mass)


def test_the_corner_through_its_description_solves_as_cm1():
    line = Line((75.0, 100.0), (100.0, 75.0))
    first = solve_conventional(conventional_model(SMALL, 1), line)
    second = solve_conventional(conventional_model(corner_description(SMALL), 1), line)
    assert np.abs(first.w).max() > 2 * SMALL.thickness                  # it buckled
    assert np.allclose(second.w_line, first.w_line, rtol=0,
                       atol=1e-8 * np.abs(first.w_line).max())


def taut_panel(supports, loads):
    mesh = MeshTri.init_tensor(np.linspace(0, 100, 9), np.linspace(0, 50, 5)).with_defaults()
    points = {"a": (0.0, 0.0), "b": (100.0, 0.0)}
    return MembraneProblem(mesh, thickness=0.05, loads=loads, supports=supports, points=points)


def test_a_taut_panel_as_a_shell_is_the_global_membrane():
    problem = taut_panel((Support("left", ("u",)), Support("bottom", ("v",))),
                         (EdgeTraction("right", normal=0.5), EdgeTraction("top", normal=0.3,
                                                                          tangential=0.05)))
    membrane = solve_description(problem).membrane           # P1 on the same triangles
    model = conventional_model(problem, 1)
    result = solve_conventional(model, Line((10.0, 25.0), (90.0, 25.0)))
    d = model.parts.shell.dofs
    uv = np.array([result.x[d.u], result.x[d.v]])
    expected = membrane.displacement_at(model.parts.shell.mesh.p)
    assert np.abs(expected).max() > 1e-3
    assert np.abs(uv - expected).max() < 1e-6 * np.abs(expected).max()
    assert np.abs(result.w).max() < 1e-3 * problem.thickness


def test_a_free_floating_panel_needs_something_to_hold_w():
    problem = taut_panel((FreeFloating("a", "b"),),
                         tuple(EdgeTraction(e, normal=0.2) for e in ("left", "right", "top",
                                                                     "bottom")))
    with pytest.raises(ValueError, match="nothing holds the shell out of plane"):
        conventional_model(problem, 1)
