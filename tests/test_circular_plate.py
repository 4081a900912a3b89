"""Simple support on slanted and curved (polygonal) boundaries: the circular plate under
uniform pressure, simply supported and clamped, on a mesh sequence with fitted rates;
the rules at corners and where a symmetry line meets the curve; the rotated frame in
Newton and in linear buckling.

References (Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells, §15-16):
centre deflection of a circular plate of radius a under a uniform pressure q,
simply supported w0 = (5 + nu) q a^4 / (64 (1 + nu) D), clamped w0 = q a^4 / (64 D);
buckling under a uniform radial compression N_cr = k D / a^2 with k = lambda^2 of the
first root of lambda J0(lambda) = (1 - nu) J1(lambda) (simply supported) or of
J1(lambda) = 0 (clamped)."""
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import j0, j1
from skfem import MeshTri

from skwrinkle.materials import Elastic
from skwrinkle.shell import linear_buckling, shell_model, uniform_stress
from skwrinkle.shell.simple_support import SMOOTH_TURN, vertex_tangents
from skwrinkle.solvers import newton

NU, RADIUS, Q = 0.3, 1.0, 1.0
MATERIAL = Elastic(1.0e4, NU, 0.01)
D = MATERIAL.bending_stiffness
W0 = {"simply_supported": (5 + NU) * Q * RADIUS**4 / (64 * (1 + NU) * D),
      "clamped": Q * RADIUS**4 / (64 * D)}
K_RADIAL = {"simply_supported": brentq(lambda s: s * j0(s) - (1 - NU) * j1(s), 1.0, 3.0)**2,
            "clamped": brentq(j1, 3.0, 4.5)**2}
RIM = {"rim": lambda x: np.hypot(x[0], x[1]) > 0.9 * RADIUS}


def circle_mesh(refine):
    """scikit-fem's circle: 4 * 2^refine chords (turns of 90 / 2^refine degrees)."""
    return MeshTri.init_circle(refine).scaled((RADIUS, RADIUS)).with_boundaries(RIM)


def centre_deflection(mesh, support, **options):
    """w at the centre of the plate under Q, rim supported by ``support`` (in-plane held
    there: at x = 0 in- and out-of-plane decouple)."""
    model = shell_model(mesh, MATERIAL)
    held = model.supports({"rim": {"support": support, "u": 0.0, "v": 0.0}}, **options)
    x = held.solve(model.material_stiffness(), model.pressure(Q))
    return model.deflection_at(x, [[0.0], [0.0]])[0], held


@pytest.mark.parametrize("support", ["simply_supported", "clamped"])
def test_circular_plate_converges_at_second_order(support):
    hs, errors = [], []
    for refine in (3, 4, 5):
        mesh = circle_mesh(refine)
        w, _ = centre_deflection(mesh, support)
        errors.append(abs(w / W0[support] - 1))
        hs.append(mesh.param())
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    print(f"{support} circular plate: errors {np.array(errors)}, fitted rate {rate:.3f}")
    assert np.all(np.diff(errors) < 0) and errors[-1] < 5e-4
    assert 1.85 < rate < 2.2, rate


def test_simple_support_on_a_curve_holds_only_the_tangential_slope():
    mesh = circle_mesh(3)
    _, held = centre_deflection(mesh, "simply_supported")
    rim = np.unique(mesh.facets[:, mesh.boundaries["rim"]])
    assert held.rotated.size == rim.size - 4          # all but the four on the axes
    normals = np.array([np.cos(held.angles), np.sin(held.angles)])
    radial = mesh.p[:, held.rotated] / RADIUS
    np.testing.assert_allclose(np.abs(np.einsum("ie,ie->e", normals, radial)), 1.0, atol=1e-12)
    model = shell_model(mesh, MATERIAL)
    assert np.isin(model.dofs.w_y[held.rotated], held.fixed).all()       # tangential slot
    assert not np.isin(model.dofs.w_x[held.rotated], held.fixed).any()   # normal slope free


def test_fixed_dofs_alone_refuse_simple_support_on_a_curve():
    """As plain fixed dofs, the chords' slopes would hold both slopes at every vertex:
    the clamped deflection (-25 % of the simply supported one), which is what
    constraints() gave before it refused."""
    model = shell_model(circle_mesh(3), MATERIAL)
    with pytest.raises(ValueError, match=r"simply_supported on boundary 'rim' needs edges "
                                         r"parallel.*model\.supports\(conditions\)"):
        model.constraints({"rim": "simply_supported"})


def test_a_coarse_polygon_is_a_polygon():
    """16 chords turn by 22.5 degrees > SMOOTH_TURN: corners, both slopes held, the
    clamped plate exactly; with a larger smooth_turn the same mesh is a curve."""
    mesh = circle_mesh(2)
    assert 360.0 / 16 > SMOOTH_TURN
    w_polygon, held = centre_deflection(mesh, "simply_supported")
    w_clamped, _ = centre_deflection(mesh, "clamped")
    assert held.rotated.size == 0 and w_polygon == pytest.approx(w_clamped, rel=1e-12)
    w_curve, held = centre_deflection(mesh, "simply_supported", smooth_turn=30.0)
    assert held.rotated.size == 12
    assert abs(w_curve / W0["simply_supported"] - 1) < 0.03


def test_vertex_tangents_are_exact_on_a_circle_with_uneven_chords():
    """The tangent of the parabola through a vertex and its neighbours is the circle's
    tangent for any chord lengths (the tangent-chord angle)."""
    n = 40
    angles = 2 * np.pi * np.r_[0.0, np.cumsum(np.tile([1.0, 2.0], n // 2))[:-1]] / (1.5 * n)
    p = np.c_[[0.0, 0.0], [np.cos(angles), np.sin(angles)]]
    ring = 1 + np.arange(n)
    mesh = MeshTri(p, np.array([np.zeros(n, dtype=int), ring, np.roll(ring, -1)]))
    shape = vertex_tangents(mesh, mesh.boundary_facets())
    assert shape.corners.size == 0 and shape.vertices.size == n
    radial = mesh.p[:, shape.vertices]
    assert np.abs(np.einsum("ie,ie->e", radial, shape.tangents)).max() < 1e-14


def test_rotated_square_gives_the_axis_aligned_plate():
    """A simply supported square turned by 0.5 rad: straight slanted edges (the
    tangential slope in a rotated frame) and 90-degree corners (both slopes held) give
    the deflection of the square with edges along x and y."""
    base = MeshTri.init_symmetric().refined(3)
    c, s = np.cos(0.5), np.sin(0.5)
    turned = MeshTri(np.array([[c, -s], [s, c]]) @ base.p, base.t).with_boundaries(
        {"sides": lambda x: np.ones(x.shape[1], dtype=bool)})
    sides = {name: {"support": "simply_supported", "u": 0.0, "v": 0.0}
             for name in ("left", "right", "top", "bottom")}
    straight = shell_model(base.with_defaults(), MATERIAL)
    x = straight.supports(sides).solve(straight.material_stiffness(), straight.pressure(Q))
    model = shell_model(turned, MATERIAL)
    held = model.supports({"sides": {"support": "simply_supported", "u": 0.0, "v": 0.0}})
    y = held.solve(model.material_stiffness(), model.pressure(Q))
    assert held.rotated.size == turned.boundary_nodes().size - 4
    centre = np.array([[c * 0.5 - s * 0.5], [s * 0.5 + c * 0.5]])
    w_turned = model.deflection_at(y, centre)[0]
    w_straight = straight.deflection_at(x, [[0.5], [0.5]])[0]
    assert w_turned == pytest.approx(w_straight, rel=1e-10)
    np.testing.assert_allclose(y[model.dofs.w], x[straight.dofs.w], atol=1e-10 * abs(w_straight))


def test_symmetry_lines_meeting_the_curve_give_the_full_plate():
    """A quarter plate: the rim ends where the symmetry lines hold w_x (x = 0) or w_y
    (y = 0), the same condition as the curve's tangential slope within SMOOTH_TURN, so
    the exact one is kept and the quarter reproduces the full plate."""
    full = circle_mesh(4)
    w_full, _ = centre_deflection(full, "simply_supported")
    quadrant = full.t[:, np.all(full.p[:, full.t].min(axis=1) >= -1e-12, axis=0)]
    quarter = MeshTri(full.p, quadrant).remove_unused_nodes().with_boundaries({
        "rim": lambda x: (np.hypot(x[0], x[1]) > 0.9 * RADIUS) & (x.min(axis=0) > 1e-9),
        "x0": lambda x: np.isclose(x[0], 0.0), "y0": lambda x: np.isclose(x[1], 0.0)})
    model = shell_model(quarter, MATERIAL)
    held = model.supports({"rim": {"support": "simply_supported", "u": 0.0, "v": 0.0},
                           "x0": {"u": 0.0, "w_x": 0.0}, "y0": {"v": 0.0, "w_y": 0.0}})
    x = held.solve(model.material_stiffness(), model.pressure(Q))
    w_quarter = model.deflection_at(x, [[0.0], [0.0]])[0]
    assert w_quarter == pytest.approx(w_full, rel=1e-10)


def test_rotated_frame_in_newton_gives_the_linear_plate():
    """A tiny pressure through Newton on Supports.system (the frame's x = T y) gives
    the linear deflection."""
    mesh = circle_mesh(3)
    model = shell_model(mesh, MATERIAL)
    held = model.supports({"rim": {"support": "simply_supported", "u": 0.0, "v": 0.0}})
    q = 1e-6 * MATERIAL.E * MATERIAL.t**4 / RADIUS**4
    system = held.system(model.internal, model.pressure(q), energy=model.strain_energy)
    result = newton(system, held.in_frame(model.zeros()), 1.0, rtol=1e-10, atol=0.0)
    assert result.converged
    w = model.deflection_at(held.full(result.x), [[0.0], [0.0]])[0]
    w_linear, _ = centre_deflection(mesh, "simply_supported")
    assert w == pytest.approx(w_linear * q / Q, rel=1e-6)


@pytest.mark.parametrize("support", ["simply_supported", "clamped"])
def test_circular_plate_buckling_under_radial_compression(support):
    mesh = circle_mesh(4)
    model = shell_model(mesh, MATERIAL)
    held = model.supports({"rim": support})
    modes = linear_buckling(model, uniform_stress(model, Nxx=-1.0, Nyy=-1.0), held, k=1,
                            part="bending")
    k = modes.load_factors[0] * RADIUS**2 / D
    print(f"{support}: k = {k:.4f} (ref {K_RADIAL[support]:.4f})")
    assert abs(k / K_RADIAL[support] - 1) < 5e-3
    rim = np.unique(mesh.facets[:, mesh.boundaries["rim"]])
    assert np.abs(modes.modes[model.dofs.w[rim], 0]).max() < 1e-12
    if support == "simply_supported":         # the tangential slope is zero, not both
        t = np.array([-mesh.p[1, rim], mesh.p[0, rim]]) / RADIUS
        wx, wy = modes.modes[model.dofs.w_x[rim], 0], modes.modes[model.dofs.w_y[rim], 0]
        slope, normal = wx * t[0] + wy * t[1], wx * t[1] - wy * t[0]
        assert np.abs(slope).max() < 1e-10 and np.abs(normal).min() > 0.1


def test_an_explicit_slope_across_a_slanted_edge_fixes_the_other():
    """At a vertex of an edge at 45 degrees, w_x = 0.1 and the tangential slope
    w_x + w_y = 0 together fix w_y = -0.1: both slopes are fixed dofs, none rotated."""
    base = MeshTri.init_symmetric().refined(2)
    c = s = np.sqrt(0.5)
    diamond = MeshTri(np.array([[c, -s], [s, c]]) @ base.p, base.t).with_boundaries(
        {"sides": lambda x: np.ones(x.shape[1], dtype=bool)})
    model = shell_model(diamond, MATERIAL)
    vertex = (c * 0.5, s * 0.5)                        # the middle of the turned bottom edge
    held = model.supports({"sides": "simply_supported", vertex: {"w_x": 0.1}})
    k = int(np.argmin(np.hypot(diamond.p[0] - vertex[0], diamond.p[1] - vertex[1])))
    values = dict(zip(held.fixed, held.values))
    assert values[model.dofs.w_x[k]] == 0.1
    assert values[model.dofs.w_y[k]] == pytest.approx(-0.1, rel=1e-12)
    assert k not in held.rotated and held.rotated.size == diamond.boundary_nodes().size - 5
