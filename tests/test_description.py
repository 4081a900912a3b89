"""Membrane problems by description: the paper's square as a description solves to the
same numbers as solve_global; patch tests of edge tractions, prescribed displacements,
point loads and the statically determinate supports of a free-floating membrane."""
import numpy as np
import pytest
from skfem import MeshQuad, MeshTri

from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.problems.corner_description import corner_description, wrinkled_area_by_corner
from skwrinkle.problems.description import (EdgeDisplacement, EdgeTraction, FreeFloating,
                                            MembraneProblem, PointLoad, Support, rigid_rotation)
from skwrinkle.problems.description_model import (described_model, edge_traction_load,
                                                  solve_description)

E, NU, T = 1000.0, 0.3, 0.1


def rectangle(nx=8, ny=4, quad=False):
    base = MeshQuad if quad else MeshTri
    return base.init_tensor(np.linspace(0, 2, nx + 1), np.linspace(0, 1, ny + 1)).with_defaults()


@pytest.mark.parametrize("element", ["quad", "tri"])
def test_corner_description_solves_as_solve_global(element):
    """Same mesh, pins, cables, loads and supports: the same state to round-off."""
    problem = CornerMembrane.small_wrinkling(element=element)
    reference = solve_global(problem)
    described = solve_description(corner_description(problem))
    scale = np.abs(reference.x).max()
    assert np.abs(described.x - reference.x).max() < 1e-12 * scale
    assert described.path.newton_iterations == reference.path.newton_iterations
    assert np.array_equal(described.membrane.state, reference.membrane.state)
    assert set(described.reactions) == set(reference.reactions)
    for name, value in described.reactions.items():
        assert abs(value - reference.reactions[name]) < 1e-9 * problem.T2
    assert wrinkled_area_by_corner(described, problem.side) == pytest.approx(
        reference.wrinkled_area_by_corner(), rel=1e-10)
    tensions = described.cable_tensions()
    for c in (1, 2, 3, 4):
        assert tensions[f"cut{c}"] == pytest.approx(problem.load(c), rel=1e-6)
    assert described.summary()["counts"] == reference.summary()["counts"]


def test_a_description_refines_with_its_mesh():
    """The description on its mesh subdivided twice (names and points carry over) is
    the corner square at density 2 (GM2 is GM1 subdivided)."""
    from dataclasses import replace

    from skwrinkle.meshes import subdivided
    problem = CornerMembrane.small_wrinkling()
    coarse = corner_description(problem)
    fine = replace(coarse, mesh=subdivided(coarse.mesh, 2))
    reference = solve_global(CornerMembrane.small_wrinkling(density=2))
    described = solve_description(fine)
    assert described.membrane.mesh.nelements == reference.membrane.mesh.nelements
    assert np.abs(described.x - reference.x).max() < 1e-12 * np.abs(reference.x).max()


@pytest.mark.parametrize("quad", [False, True])
def test_biaxial_edge_tractions_give_the_uniform_stress(quad):
    """Dead normal tractions N1 on the right, N2 on the top, rollers on the other two
    edges: first Piola-Kirchhoff stress P = F S equals the traction everywhere."""
    N1, N2 = 0.2, 0.1
    problem = MembraneProblem(rectangle(quad=quad), E=E, nu=NU, thickness=T,
                              loads=(EdgeTraction("right", normal=N1),
                                     EdgeTraction("top", normal=N2)),
                              supports=(Support("left", "u"), Support("bottom", "v")))
    r = solve_description(problem)
    m = r.membrane
    ux = 1 + m.basis.interpolate(r.x[:m.basis.N]).grad[0, 0]
    vy = 1 + m.basis.interpolate(r.x[:m.basis.N]).grad[1, 1]
    assert np.allclose(m.stress[0] * ux * T, N1, rtol=1e-8)
    assert np.allclose(m.stress[1] * vy * T, N2, rtol=1e-8)
    assert np.allclose(m.stress[2], 0.0, atol=1e-8 * N1 / T)
    # a reaction is the force of the support on the membrane: against the load
    assert r.reactions["left_u"] == pytest.approx(-N1 * 1.0, rel=1e-8)     # height 1
    assert r.reactions["bottom_v"] == pytest.approx(-N2 * 2.0, rel=1e-8)   # width 2


def test_prescribed_edge_displacement_and_its_reaction():
    """u = d on the right edge, rollers on the left, one point held in v: uniaxial
    Green strain E_xx = d/L + (d/L)^2/2 with S_xx = E E_xx; the edge reaction is P_xx t H."""
    d, L, H = 0.004, 2.0, 1.0
    problem = MembraneProblem(rectangle(), E=E, nu=NU, thickness=T,
                              loads=(EdgeDisplacement("right", u=d),),
                              supports=(Support("left", "u"), Support("origin", "v")),
                              points={"origin": (0.0, 0.0)})
    r = solve_description(problem)
    strain = d / L + 0.5 * (d / L)**2
    assert np.allclose(r.membrane.strain[0], strain, rtol=1e-8)
    assert r.reactions["right_u"] == pytest.approx(E * strain * (1 + d / L) * T * H, rel=1e-8)
    assert r.reactions["left_u"] == pytest.approx(-r.reactions["right_u"], rel=1e-8)
    assert abs(r.reactions["origin_v"]) < 1e-10


def test_free_floating_membrane_under_balanced_point_loads():
    """Opposite point forces at the mid-sides of a mesh symmetric about y = 1 (so the
    loaded nodes stay on that line and the dead forces stay collinear): the statically
    determinate supports carry nothing (to solver accuracy) and are reported by name."""
    mesh = MeshQuad.init_tensor(np.linspace(0, 2, 9), np.linspace(0, 2, 9)).with_defaults()
    F = 0.05
    points = {"west": (0.0, 1.0), "east": (2.0, 1.0), "centre": (1.0, 1.0), "north": (1.0, 1.75)}
    problem = MembraneProblem(mesh, E=E, nu=NU, thickness=T, points=points,
                              loads=(PointLoad("west", (-F, 0.0)), PointLoad("east", (F, 0.0))),
                              supports=(FreeFloating("centre", "north"),))
    r = solve_description(problem)
    assert sorted(r.reactions) == ["centre_u", "centre_v", "north_across"]
    assert max(abs(v) for v in r.reactions.values()) < 1e-9 * F
    u = r.membrane.displacement
    east, west = [int(np.argmin(np.linalg.norm(mesh.p.T - xy, axis=1))) for xy in
                  (points["east"], points["west"])]
    assert u[0, east] > 0 > u[0, west]
    assert u[0, east] == pytest.approx(-u[0, west], rel=1e-8)            # symmetry


def test_edge_traction_in_normal_and_tangential_components():
    """On the right edge n = (1, 0) and t = z x n = (0, 1); on the top n = (0, 1), t = (-1, 0)."""
    model = described_model(MembraneProblem(rectangle(), E=E, nu=NU, thickness=T,
                                            loads=(EdgeTraction("right", normal=1.0),),
                                            supports=(Support("left"),)))
    basis = model.membrane.basis
    for edge, components in (("right", (2.0, 3.0)), ("top", (-3.0, 2.0))):
        by_frame = edge_traction_load(basis, EdgeTraction(edge, normal=2.0, tangential=3.0))
        by_xy = edge_traction_load(basis, EdgeTraction(edge, traction=components))
        assert np.allclose(by_frame, by_xy, atol=1e-14)
        assert by_xy[basis.nodal_dofs[0]].sum() == pytest.approx(components[0] * (
            1.0 if edge == "right" else 2.0))


def test_rigid_rotation_of_the_whole_boundary_strains_nothing():
    """Every edge turned rigidly by 0.3 rad about the centre: the interior follows, the
    Green strain vanishes (the rotation is exact, not linearised)."""
    mesh = rectangle(6, 3)
    u, v = rigid_rotation(0.3, (1.0, 0.5))
    edges = tuple(EdgeDisplacement(e, u=u, v=v) for e in ("left", "right", "top", "bottom"))
    r = solve_description(MembraneProblem(mesh, E=E, nu=NU, thickness=T, loads=edges))
    assert np.allclose(r.membrane.displacement, [u(mesh.p), v(mesh.p)], atol=1e-10)
    assert np.abs(r.membrane.strain).max() < 1e-10
