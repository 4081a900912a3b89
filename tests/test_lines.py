"""Pins and cables: VERIFICATION.md §5, tangents, rigid motion, coupling, chains, errors."""
import numpy as np
import pytest
import scipy.sparse as sp
from skfem import Basis, ElementTriP1, MeshQuad, MeshTri

from skwrinkle.assembly import Coupled
from skwrinkle.lines import (CABLE_LENGTH, KEVLAR_CABLE, STEEL_PIN, Beam2D, Beam3D,
                             CircularSection, Rod, boundary_chain, cable_points, extra_dofs,
                             membrane_line_nodes, midpoint_node, tip_load)
from skwrinkle.materials import Elastic
from skwrinkle.membrane import membrane_basis, membrane_model
from skwrinkle.solvers import System, load_stepping, newton

# the paper's steel pin, r = 0.75 mm, E = 200 GPa, nu = 0.3, from the textbook formulas
R_PIN, E_STEEL, NU_STEEL = 0.75, 200e3, 0.3
EA = E_STEEL * np.pi * R_PIN**2
EI = E_STEEL * np.pi * R_PIN**4 / 4
GJ = E_STEEL / (2 * (1 + NU_STEEL)) * np.pi * R_PIN**4 / 2
EA_CABLE = 70.3e3 * np.pi * 0.5**2
PIN_LENGTH = 14.0


def line(n, length=PIN_LENGTH, angle=0.0, origin=(0.0, 0.0)):
    """n nodes on a straight line from ``origin`` at ``angle`` (radians)."""
    s = np.array([np.cos(angle), np.sin(angle)])
    return np.asarray(origin, float)[:, None] + s[:, None] * np.linspace(0, length, n)


def slots(n, names):
    """A plain dof layout: one named row of n consecutive dof indices per name."""
    return {name: np.arange(k * n, (k + 1) * n) for k, name in enumerate(names)}


def solve(ndofs, internal, external, fixed, prescribed=None, stepping=False, x0=None):
    """Newton (or load stepping) to a residual of 1e-9 of the load: above the round-off
    floor of a pin (EA/h ~ 1e5 N/mm times the solve's error), and, with quadratic
    convergence from zero, the iterate is then already at round-off. Load stepping
    starts its increments from the tangent predictor, near enough that a residual just
    under 1e-9 ends them: it runs to 1e-12, or to its floor (``floor_rtol``)."""
    system = System(ndofs, internal, external, fixed, prescribed)
    if stepping:
        return load_stepping(system, x0, increment=0.25, rtol=1e-12, max_iter=30).x, system
    res = newton(system, np.zeros(ndofs) if x0 is None else x0, rtol=1e-9)
    assert res.converged, res.reason
    return res.x, system


def tangent_error(part, x, h=1e-6):
    """Largest difference between K and central differences of f_int, relative to |K|."""
    _, K = part.internal(x)
    K = K.toarray()
    Kfd = np.empty_like(K)
    for j in range(x.size):
        e = np.zeros_like(x)
        e[j] = h
        Kfd[:, j] = (part.internal(x + e)[0] - part.internal(x - e)[0]) / (2 * h)
    return np.abs(K - Kfd).max() / np.abs(K).max()


def beam_on_membrane_edge(element, nseg, length=PIN_LENGTH):
    """A Beam2D along the bottom edge of a one-element-high membrane strip, with every
    membrane dof off the edge to be fixed (the beam alone carries the load)."""
    mesh_type = MeshQuad if element == "Q1" else MeshTri
    mesh = mesh_type.init_tensor(np.linspace(0, length, nseg + 1), np.array([0.0, 1.0]))
    mesh = mesh.with_defaults()
    basis = membrane_basis(mesh, element)
    nodes = membrane_line_nodes(basis, boundary_chain(mesh, "bottom"))
    n = nodes.u.size
    theta = extra_dofs(basis.N, n)
    beam = Beam2D(basis.N + n, nodes.points, nodes.u, nodes.v, theta, STEEL_PIN)
    off_edge = np.setdiff1d(np.arange(basis.N), np.concatenate([nodes.u, nodes.v]))
    return beam, nodes, theta, off_edge


# ---------------------------------------------------------------------------- beam, 2-D

@pytest.mark.parametrize("element, nseg", [("P1", 8), ("Q1", 6), ("P2", 4)])
def test_simply_supported_beam_on_membrane_nodes_uniform_load(element, nseg):
    """Simply supported under a uniform in-plane load q. With the consistent load vector
    (qh/2 and +-qh^2/12 per element) the cubic Hermite beam is exact at the nodes:
    midspan 5qL^4/(384EI) to round-off (the corotational terms are O((v/L)^2) ~ 1e-11
    at this load). With the forces alone (the lumped load of a membrane edge traction:
    no moments, which cancel between neighbours except the end ones qh^2/12), the
    nodal answer is the exact one minus the effect of those two end couples,
    M L^2/(8EI) at midspan: a discretisation error 0.8 (h/L)^2, reproduced exactly."""
    q = 1e-3
    L = PIN_LENGTH
    beam, nodes, theta, off_edge = beam_on_membrane_edge(element, nseg)
    n = nodes.u.size
    h = np.diff(nodes.points[0])
    fixed = np.concatenate([off_edge, [nodes.u[0], nodes.v[0], nodes.v[-1]]])
    forces = np.zeros(beam.ndofs)
    np.add.at(forces, nodes.v[:-1], q * h / 2)
    np.add.at(forces, nodes.v[1:], q * h / 2)
    consistent = forces.copy()
    np.add.at(consistent, theta[:-1], q * h**2 / 12)
    np.add.at(consistent, theta[1:], -q * h**2 / 12)
    mid = n // 2
    assert nodes.points[0, mid] == pytest.approx(L / 2)

    exact = 5 * q * L**4 / (384 * EI)
    x, _ = solve(beam.ndofs, beam.internal, consistent, fixed)
    assert x[nodes.v[mid]] == pytest.approx(exact, rel=1e-9)
    X = nodes.points[0]
    exact_curve = q / (24 * EI) * X * (L**3 - 2 * L * X**2 + X**3)
    assert np.abs(x[nodes.v] - exact_curve).max() < 1e-9 * exact
    assert x[theta[0]] == pytest.approx(q * L**3 / (24 * EI), rel=1e-9)

    x, _ = solve(beam.ndofs, beam.internal, forces, fixed)
    end_couples = (q * h[0]**2 / 12) * L**2 / (8 * EI)
    assert x[nodes.v[mid]] == pytest.approx(exact - end_couples, rel=1e-9)
    assert abs(x[nodes.v[mid]] / exact - 1) == pytest.approx(0.8 * (h[0] / L)**2, rel=1e-6)


@pytest.mark.parametrize("angle", [0.0, 0.4, -2.0])
def test_cantilever_tip_load(angle):
    """Clamped at the root, a transverse tip force P: tip deflection PL^3/(3EI) and tip
    rotation PL^2/(2EI), exact at the nodes, on a beam at any orientation. The tip also
    draws in by the foreshortening of the (inextensible) chords, sum (dv)^2/(2h), a
    second-order effect a linear beam would miss (about 0.6 v_tip^2/L), less the stretch
    of each chord by the dead load's component along it, N = P dv/h."""
    n, P, L = 5, 1e-2, PIN_LENGTH
    d = slots(n, ("u", "v", "theta"))
    beam = Beam2D(3 * n, line(n, angle=angle), d["u"], d["v"], d["theta"], STEEL_PIN)
    normal = np.array([-np.sin(angle), np.cos(angle)])
    tip = np.array([d["u"][-1], d["v"][-1]])
    x, _ = solve(beam.ndofs, beam.internal, tip_load(beam.ndofs, tip, P * normal),
                 [d["u"][0], d["v"][0], d["theta"][0]])
    assert x[tip] @ normal == pytest.approx(P * L**3 / (3 * EI), rel=1e-9)
    assert x[d["theta"][-1]] == pytest.approx(P * L**2 / (2 * EI), rel=1e-9)
    h = L / (n - 1)
    dv = np.diff(np.stack([x[d["u"]], x[d["v"]]]).T @ normal)
    chord = h * (1 + P * dv / h / EA)
    draw_in = np.sum(np.sqrt(chord**2 - dv**2) - h)
    assert x[tip] @ np.array([np.cos(angle), np.sin(angle)]) == pytest.approx(draw_in, rel=1e-6)
    assert draw_in == pytest.approx(-0.6 * (P * L**3 / (3 * EI))**2 / L, rel=0.02)


def test_end_moment_bends_the_cantilever_into_a_circle():
    """A cantilever under a dead end moment M bends through M L / EI = 90 degrees. Under
    pure bending every corotational element keeps its length and turns by phi = M h/EI,
    so the nodes lie on a circle of radius R' = h/(2 sin(phi/2)) instead of the
    elastica's R = EI/M: the tip is exactly R'/R times the elastica's tip
    (R sin(L/R), R(1 - cos(L/R))), an error phi^2/24 = 4e-4 with 16 elements."""
    n, L = 17, PIN_LENGTH
    d = slots(n, ("u", "v", "theta"))
    beam = Beam2D(3 * n, line(n), d["u"], d["v"], d["theta"], STEEL_PIN)
    M = EI * (np.pi / 2) / L
    f = np.zeros(beam.ndofs)
    f[d["theta"][-1]] = M
    x, _ = solve(beam.ndofs, beam.internal, f, [d["u"][0], d["v"][0], d["theta"][0]], stepping=True)
    R, h = EI / M, L / (n - 1)
    phi = M * h / EI
    scale = h / (2 * np.sin(phi / 2)) / R
    elastica_tip = np.array([R * np.sin(L / R), R * (1 - np.cos(L / R))])
    tip = np.array([L + x[d["u"][-1]], x[d["v"][-1]]])
    assert np.abs(tip - scale * elastica_tip).max() < 1e-9 * L
    assert np.linalg.norm(tip - elastica_tip) / np.linalg.norm(elastica_tip) == pytest.approx(
        phi**2 / 24, rel=1e-2)
    assert x[d["theta"][-1]] == pytest.approx(np.pi / 2, rel=1e-10)
    assert np.abs(beam.axial_force(x)).max() < 1e-9 * M / h


def test_tangent_at_rest_is_the_linear_beam():
    """At x = 0 the corotational tangent is the textbook linear Euler-Bernoulli matrix."""
    L = 3.0
    beam = Beam2D(6, line(2, L), np.array([0, 3]), np.array([1, 4]), np.array([2, 5]), STEEL_PIN)
    a, b = EA / L, EI / L**3
    expected = np.array([
        [a, 0, 0, -a, 0, 0],
        [0, 12 * b, 6 * L * b, 0, -12 * b, 6 * L * b],
        [0, 6 * L * b, 4 * L**2 * b, 0, -6 * L * b, 2 * L**2 * b],
        [-a, 0, 0, a, 0, 0],
        [0, -12 * b, -6 * L * b, 0, 12 * b, -6 * L * b],
        [0, 6 * L * b, 2 * L**2 * b, 0, -6 * L * b, 4 * L**2 * b]])
    f, K = beam.internal(np.zeros(6))
    assert np.abs(f).max() == 0.0
    assert np.abs(K.toarray() - expected).max() < 1e-12 * a


@pytest.mark.parametrize("require_straight", [True, False])
def test_beam2d_tangent_by_finite_differences(require_straight):
    n = 5
    pts = line(n, angle=0.3)
    if not require_straight:
        pts[:, 1] += np.array([0.0, 1.5])  # a polyline
    d = slots(n, ("u", "v", "theta"))
    beam = Beam2D(3 * n, pts, d["u"], d["v"], d["theta"], STEEL_PIN,
                  require_straight=require_straight)
    x = np.random.default_rng(1).normal(scale=0.3, size=beam.ndofs)
    assert tangent_error(beam, x) < 1e-7


@pytest.mark.parametrize("angle", [0.0, 0.8, 2.9, -2.5])
def test_beam2d_rigid_motion_gives_no_force(angle):
    """Translation plus a finite rotation (theta may be given beyond +-pi: the local
    rotations are wrapped) costs nothing; a linear beam would not pass this."""
    n = 6
    pts = line(n, angle=0.5, origin=(2.0, -1.0))
    d = slots(n, ("u", "v", "theta"))
    beam = Beam2D(3 * n, pts, d["u"], d["v"], d["theta"], STEEL_PIN)
    c, s = np.cos(angle), np.sin(angle)
    U = np.array([[c, -s], [s, c]]) @ pts - pts + np.array([[5.0], [-3.0]])
    x = np.zeros(beam.ndofs)
    x[d["u"]], x[d["v"]] = U
    x[d["theta"]] = angle + 2 * np.pi
    f, _ = beam.internal(x)
    assert np.abs(f).max() < 1e-12 * EA
    x[d["theta"][2]] += 1e-6  # and it does resist a deformation
    assert np.abs(beam.internal(x)[0]).max() > EI / PIN_LENGTH * 1e-6


# ---------------------------------------------------------------------------- beam, 3-D

SHELL = ("u", "v", "w", "w_x", "w_y", "theta")


def beam3d(n, angle, **kwargs):
    d = slots(n, SHELL)
    beam = Beam3D(6 * n, line(n, angle=angle), *(d[k] for k in SHELL), STEEL_PIN, **kwargs)
    return beam, d


def clamp(d, node=0):
    return [d[k][node] for k in SHELL]


@pytest.mark.parametrize("angle", [0.0, 0.6])
def test_beam3d_out_of_plane_cantilever(angle):
    """Tip force P along z: w = PL^3/(3EI), slope along the beam s.grad w = PL^2/(2EI),
    no twist (n.grad w = 0), and in plane only the draw-in of the inextensible chords
    (the chord includes w). Unlike the in-plane corotational part, the out-of-plane
    shear of this moderate-rotation beam stays along z, so the chords carry no axial
    force."""
    n, P, L = 5, 1e-2, PIN_LENGTH
    beam, d = beam3d(n, angle)
    s, nrm = np.array([np.cos(angle), np.sin(angle)]), np.array([-np.sin(angle), np.cos(angle)])
    x, _ = solve(beam.ndofs, beam.internal, tip_load(beam.ndofs, [d["w"][-1]], [P]), clamp(d))
    grad_w = x[[d["w_x"][-1], d["w_y"][-1]]]
    wtip = P * L**3 / (3 * EI)
    assert x[d["w"][-1]] == pytest.approx(wtip, rel=1e-9)
    assert grad_w @ s == pytest.approx(P * L**2 / (2 * EI), rel=1e-9)
    assert abs(grad_w @ nrm) < 1e-12 * wtip / L
    in_plane = np.stack([x[d["u"]], x[d["v"]]])
    h = L / (n - 1)
    dw = np.diff(x[d["w"]])
    assert s @ in_plane[:, -1] == pytest.approx(np.sum(np.sqrt(h**2 - dw**2) - h), rel=1e-6)
    assert np.abs(beam.axial_force(x)).max() < 1e-12 * P
    assert np.abs(nrm @ in_plane).max() < 1e-6 * np.abs(s @ in_plane).max()


@pytest.mark.parametrize("angle", [0.0, 1.1])
def test_beam3d_torsion(angle):
    """A torque T about the beam axis at the tip, the generalised force T n on
    (w_x, w_y): the twist n.grad w grows linearly to TL/(GJ), with no bending."""
    n, T, L = 5, 1e-2, PIN_LENGTH
    beam, d = beam3d(n, angle)
    nrm = np.array([-np.sin(angle), np.cos(angle)])
    x, _ = solve(beam.ndofs, beam.internal,
                 tip_load(beam.ndofs, [d["w_x"][-1], d["w_y"][-1]], T * nrm), clamp(d))
    grad_w = np.stack([x[d["w_x"]], x[d["w_y"]]])
    twist = nrm @ grad_w
    assert twist[-1] == pytest.approx(T * L / GJ, rel=1e-10)
    assert np.abs(twist - T / GJ * np.linspace(0, L, n)).max() < 1e-10 * T * L / GJ
    assert np.abs(x[d["w"]]).max() < 1e-10 * T * L / GJ * L
    assert beam.torque(x) == pytest.approx(np.full(n - 1, T), rel=1e-10)


def test_beam3d_in_plane_part_is_beam2d():
    """With w and its slopes at rest the 3-D beam's in-plane rows are those of Beam2D."""
    n = 4
    rng = np.random.default_rng(4)
    beam, d = beam3d(n, 0.7)
    flat = Beam2D(3 * n, line(n, angle=0.7), np.arange(n), np.arange(n, 2 * n),
                  np.arange(2 * n, 3 * n), STEEL_PIN)
    x2 = rng.normal(scale=0.2, size=3 * n)
    x3 = np.zeros(beam.ndofs)
    plane = np.concatenate([d["u"], d["v"], d["theta"]])
    x3[plane] = x2
    f2, K2 = flat.internal(x2)
    f3, K3 = beam.internal(x3)
    assert np.abs(f3[plane] - f2).max() < 1e-12 * np.abs(f2).max()
    assert np.abs(K3.toarray()[np.ix_(plane, plane)] - K2.toarray()).max() < 1e-12 * EA


def test_beam3d_tangent_by_finite_differences():
    beam, _ = beam3d(5, 0.9)
    x = np.random.default_rng(2).normal(scale=0.3, size=beam.ndofs)
    assert tangent_error(beam, x) < 1e-7


@pytest.mark.parametrize("axis_angle, tilt", [(0.3, 0.5), (2.0, -1.2), (0.9, 0.8)])
def test_beam3d_rigid_rotation_about_an_in_plane_axis(axis_angle, tilt):
    """Rotating the pin and its (flat) shell neighbourhood rigidly by a finite angle about
    any in-plane axis, with theta_z following the projected chord, costs nothing."""
    n, beam_angle = 5, 0.9
    beam, d = beam3d(n, beam_angle)
    a = np.array([np.cos(axis_angle), np.sin(axis_angle), 0.0])
    A = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    R = np.eye(3) + np.sin(tilt) * A + (1 - np.cos(tilt)) * A @ A
    X = np.vstack([line(n, angle=beam_angle), np.zeros(n)])
    U = R @ X - X + np.array([[1.0], [2.0], [-0.5]])
    x = np.zeros(beam.ndofs)
    x[d["u"]], x[d["v"]], x[d["w"]] = U
    x[d["w_x"]], x[d["w_y"]] = R[2, 0], R[2, 1]          # w(X) = (R X)_z
    chord = R[:2] @ (X[:, -1] - X[:, 0])
    x[d["theta"]] = np.arctan2(chord[1], chord[0]) - beam_angle
    f, _ = beam.internal(x)
    assert np.abs(f).max() < 1e-12 * EA
    assert np.abs(beam.axial_force(x)).max() < 1e-12 * EA


# ---------------------------------------------------------------------------- rods

def rod_along_x(k, L=CABLE_LENGTH, **kwargs):
    """One rod from (0, 0) to (L, 0) with dofs (u1, v1[, w1], u2, v2[, w2]) = 0, 1, ..."""
    dofs = np.arange(2 * k).reshape(2, k).T
    return Rod(2 * k, cable_points((0.0, 0.0), (1.0, 0.0), L), dofs, KEVLAR_CABLE, **kwargs)


def test_rod_end_displacement_linear_limit():
    """A small axial force F: u = FL/(EA), up to the Green-strain correction -3/2 F/EA."""
    rod, L, EAc = rod_along_x(2), 49.5, EA_CABLE
    F = 1e-6 * EAc
    x, _ = solve(4, rod.internal, tip_load(4, [2], [F]), [0, 1, 3])
    ratio = x[2] / (F * L / EAc)
    assert abs(ratio - 1) < 2 * F / EAc
    assert ratio - 1 == pytest.approx(-1.5 * F / EAc, rel=1e-4)


@pytest.mark.parametrize("stretch", [1.5, 0.6])
def test_rod_exact_large_stretch(stretch):
    """Green strain rod at a large stretch lambda (tension and compression): the end
    force is F = EA lambda (lambda^2 - 1)/2 exactly (the 2nd Piola-Kirchhoff force EA E_G
    pushed forward by lambda)."""
    rod, L, EAc = rod_along_x(2), 49.5, EA_CABLE
    F = EAc * stretch * (stretch**2 - 1) / 2
    x, _ = solve(4, rod.internal, tip_load(4, [2], [F]), [0, 1, 3], stepping=stretch > 1)
    assert x[2] == pytest.approx((stretch - 1) * L, rel=1e-10)
    assert rod.tension(x)[0] == pytest.approx(F, rel=1e-10)


def test_tension_only_rod_goes_slack():
    """A tension-only rod pushed together keeps only slack_stiffness of its EA: a small
    compressive force F gives u = -FL/(slack EA) (linear limit); pulled, it is the
    full rod."""
    slack, L, EAc = 1e-4, 49.5, EA_CABLE
    rod = rod_along_x(2, tension_only=True, slack_stiffness=slack)
    F = 1e-9 * EAc
    x, _ = solve(4, rod.internal, tip_load(4, [2], [-F]), [0, 1, 3])
    assert x[2] == pytest.approx(-F * L / (slack * EAc), rel=1e-4)
    x, _ = solve(4, rod.internal, tip_load(4, [2], [F]), [0, 1, 3])
    assert x[2] == pytest.approx(F * L / EAc, rel=1e-8)


def test_pretensioned_rod_transverse_stiffness():
    """3-D rod stretched to lambda: the tangent's w-w entry is N/L0 = T/l (N the 2nd
    Piola-Kirchhoff force, T = N lambda the true tension, l = lambda L0), and a small
    transverse tip force Fz deflects the tip by Fz l / T."""
    rod, L, EAc = rod_along_x(3), 49.5, EA_CABLE
    lam = 1.01
    N = EAc * (lam**2 - 1) / 2
    x = np.zeros(6)
    x[3] = (lam - 1) * L
    _, K = rod.internal(x)
    assert K[5, 5] == pytest.approx(N / L, rel=1e-12)
    assert K[4, 4] == pytest.approx(N / L, rel=1e-12)
    T = rod.tension(x)[0]
    Fz = 1e-6 * T
    fixed = [0, 1, 2, 3, 4]
    xs, _ = solve(6, rod.internal, tip_load(6, [5], [Fz]), fixed, x[fixed], x0=x)
    assert xs[5] == pytest.approx(Fz * lam * L / T, rel=1e-9)


@pytest.mark.parametrize("k, state", [(2, "taut"), (3, "taut"), (3, "slack")])
def test_rod_tangent_by_finite_differences(k, state):
    """Both branches of the tension-only switch, away from the kink at E_G = 0."""
    pts = np.array([[0.0, 10.0, 25.0], [0.0, 3.0, 1.0]])
    dofs = np.arange(3 * k).reshape(3, k).T
    rod = Rod(3 * k, pts, dofs, KEVLAR_CABLE, tension_only=True)
    rng = np.random.default_rng(3)
    x = rng.normal(scale=0.5, size=3 * k)
    scale = 1.4 if state == "taut" else 0.6
    x[dofs[0]] = (scale - 1) * pts[0] + rng.normal(scale=0.2, size=3)
    x[dofs[1]] = (scale - 1) * pts[1] + rng.normal(scale=0.2, size=3)
    strain = rod.green_strain(x)
    assert np.all(strain > 0.05) if state == "taut" else np.all(strain < -0.05)
    assert tangent_error(rod, x) < 1e-7


@pytest.mark.parametrize("k", [2, 3])
def test_rod_rigid_motion_gives_no_force(k):
    pts = np.array([[1.0, 12.0, 30.0], [2.0, 5.0, 4.0]])
    dofs = np.arange(3 * k).reshape(3, k).T
    rod = Rod(3 * k, pts, dofs, KEVLAR_CABLE)
    X = np.vstack([pts, np.zeros(3)])[:k]
    if k == 2:
        c, s = np.cos(2.2), np.sin(2.2)
        R = np.array([[c, -s], [s, c]])
    else:
        a = np.array([0.6, 0.0, 0.8])
        A = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        R = np.eye(3) + np.sin(1.3) * A + (1 - np.cos(1.3)) * A @ A
    U = R @ X - X + 3.0
    x = np.zeros(rod.ndofs)
    for c in range(k):
        x[dofs[c]] = U[c]
    f, _ = rod.internal(x)
    assert np.abs(f).max() < 1e-12 * EA_CABLE


# ---------------------------------------------------------------------------- coupling

def pinned_strip(mesh_type, section=STEEL_PIN, nx=10, ny=8, width=20.0, F=1.0):
    """A membrane strip [0, width] x [0, 14] clamped on the left, a pin along its right
    edge, a cable from the pin's midpoint along +x with the load F at its tip."""
    mesh = mesh_type.init_tensor(np.linspace(0, width, nx + 1),
                                 np.linspace(0, PIN_LENGTH, ny + 1)).with_defaults()
    element = "Q1" if mesh_type is MeshQuad else "P1"
    membrane = membrane_model(mesh, Elastic(E=3500.0, nu=0.3, t=0.01), element)
    basis = membrane.basis
    nodes = membrane_line_nodes(basis, boundary_chain(mesh, "right"))
    n = nodes.u.size
    theta = extra_dofs(basis.N, n)
    tip = extra_dofs(basis.N + n, 2)
    ndofs = basis.N + n + 2
    mid = midpoint_node(nodes.points)
    parts = [membrane,
             Rod(ndofs, cable_points(nodes.points[:, mid], (1.0, 0.0)),
                 np.array([[nodes.u[mid], tip[0]], [nodes.v[mid], tip[1]]]), KEVLAR_CABLE,
                 tension_only=True)]
    if section is not None:
        parts.append(Beam2D(ndofs, nodes.points, nodes.u, nodes.v, theta, section))
    else:  # no pin: keep the unused rotations out of the system
        parts.append(_Spring(ndofs, theta))
    left_u, left_v = basis.nodal_dofs[:, mesh.nodes_satisfying(lambda p: p[0] == 0.0)]
    load = tip_load(ndofs, tip, (F, 0.0))
    return Coupled(ndofs, tuple(parts)), nodes, tip, (left_u, left_v), load


class _Spring:
    """Unit springs on some dofs (to keep unused unknowns out of a test system)."""

    def __init__(self, ndofs, dofs):
        self.ndofs, self.dofs = ndofs, dofs

    def internal(self, x):
        K = sp.csr_matrix((np.ones(self.dofs.size), (self.dofs, self.dofs)),
                          shape=(self.ndofs, self.ndofs))
        return K @ x, K


@pytest.mark.parametrize("mesh_type", [MeshTri, MeshQuad])
def test_membrane_strip_with_pin_and_cable(mesh_type):
    """A stiff pin spreads the cable load: the loaded edge moves nearly uniformly (its
    non-uniformity is the pin's bending, so it scales like 1/EI), while without the pin
    the load concentrates. Equilibrium: the left-edge reactions balance the tip load in
    force and in moment (about the origin, in the deformed configuration). The tip's
    transverse dof is held in the first solve (no stiffness at zero tension) and
    released in a second one, where it moves by its small reaction over the cable's
    transverse stiffness T/l."""
    F = 1.0
    coupled, nodes, tip, (left_u, left_v), load = pinned_strip(mesh_type, F=F)
    left = np.concatenate([left_u, left_v])
    x, system = solve(coupled.ndofs, coupled.internal, load, np.append(left, tip[1]), stepping=True)
    tip_reaction = system.reactions(x)[system.fixed == tip[1]][0]
    assert abs(tip_reaction) < 1e-3 * F
    released = newton(System(coupled.ndofs, coupled.internal, load, left), x, rtol=1e-10)
    assert released.converged
    cable = coupled.parts[1]
    tension, length = cable.tension(x)[0], CABLE_LENGTH * (1 + cable.green_strain(x)[0])
    tip_stiffness = tension / length
    assert released.x[tip[1]] - x[tip[1]] == pytest.approx(-tip_reaction / tip_stiffness,
                                                           rel=0.05, abs=1e-9)
    membrane_dofs = np.arange(coupled.parts[0].ndofs)
    assert np.abs(released.x - x)[membrane_dofs].max() < 1e-3 * np.abs(x[nodes.u]).max()

    x = released.x
    f_int, _ = coupled.internal(x)
    assert f_int[left_u].sum() == pytest.approx(-F, rel=1e-9)
    assert abs(f_int[left_v].sum()) < 1e-9 * F
    X = coupled.parts[0].basis.doflocs
    moment_reactions = np.sum((X[0, left_u] + x[left_u]) * f_int[left_v]
                              - (X[1, left_v] + x[left_v]) * f_int[left_u])
    tip_y = nodes.points[1, midpoint_node(nodes.points)] + x[tip[1]]
    assert abs(moment_reactions - tip_y * F) < 1e-8 * F * PIN_LENGTH

    def edge_solution(section):
        c, nd, tp, (lu, lv), ld = pinned_strip(mesh_type, section, F=F)
        xs, _ = solve(c.ndofs, c.internal, ld, np.concatenate([lu, lv, [tp[1]]]), stepping=True)
        return nd.points[1], xs[nd.u]

    def spread(y, u):
        return np.ptp(u) / u.mean()

    def bending(y, u):  # the edge's deviation from a straight line (rigid pin motion)
        return np.ptp(u - np.polyval(np.polyfit(y, u, 1), y)) / u.mean()

    steel = (nodes.points[1], x[nodes.u])
    stiffer = edge_solution(CircularSection(STEEL_PIN.radius, 10 * STEEL_PIN.E, STEEL_PIN.nu))
    assert spread(*steel) < 0.02
    assert spread(*edge_solution(None)) > 20 * spread(*steel)
    assert bending(*steel) / bending(*stiffer) == pytest.approx(10.0, rel=0.03)


def test_pin_and_cable_in_3d_on_named_slots():
    """The local-model wiring without a shell: a 3-D pin on nodes with (u, v, w, w_x, w_y)
    slots, simply supported at its ends, and a 3-D cable from its midpoint loaded at the
    tip by (F, 0, Fz). The cable lines up with the tip force (exact equilibrium of its
    free tip), its tension is |F| with the exact Green-strain stretch, the pin's
    midspan deflections are F L^3/(48EI) in plane and Fz L^3/(48EI) out of plane
    (exact at the nodes), and the reactions balance the load."""
    n, L, F, Fz = 9, PIN_LENGTH, 2.0, 0.1
    per_node = 5
    nodal = {name: np.arange(n) * per_node + k
             for k, name in enumerate(("u", "v", "w", "w_x", "w_y"))}
    theta = extra_dofs(per_node * n, n)
    tip = extra_dofs(per_node * n + n, 3)
    ndofs = per_node * n + n + 3
    pts = line(n, L, angle=np.pi / 2, origin=(0.0, -L / 2))
    mid = midpoint_node(pts)
    pin = Beam3D(ndofs, pts, nodal["u"], nodal["v"], nodal["w"], nodal["w_x"], nodal["w_y"],
                 theta, STEEL_PIN)
    cable = Rod(ndofs, cable_points(pts[:, mid], (1.0, 0.0)),
                np.array([[nodal[c][mid], t] for c, t in zip(("u", "v", "w"), tip)]), KEVLAR_CABLE)
    coupled = Coupled(ndofs, (pin, cable))
    fixed = [nodal["u"][0], nodal["v"][0], nodal["w"][0], nodal["w_x"][0],
             nodal["u"][-1], nodal["w"][-1]]
    load = tip_load(ndofs, tip, (F, 0.0, Fz))
    # the tip's v has no stiffness at zero tension: start from a slightly taut cable
    x0 = np.zeros(ndofs)
    x0[tip[0]] = 1e-3
    x, system = solve(ndofs, coupled.internal, load, fixed, x0=x0)

    T = np.hypot(F, Fz)
    lam = np.roots([EA_CABLE / 2, 0.0, -EA_CABLE / 2, -T])
    lam = lam[np.abs(lam.imag) < 1e-12].real.max()
    assert cable.tension(x)[0] == pytest.approx(T, rel=1e-10)
    chord = np.array([49.5 + x[tip[0]] - x[nodal["u"][mid]], x[tip[1]] - x[nodal["v"][mid]],
                      x[tip[2]] - x[nodal["w"][mid]]])
    assert np.linalg.norm(chord) == pytest.approx(lam * 49.5, rel=1e-10)
    assert chord[2] / chord[0] == pytest.approx(Fz / F, rel=1e-10)
    assert abs(chord[1]) < 1e-12 * L
    assert x[nodal["u"][mid]] == pytest.approx(F * L**3 / (48 * EI), rel=1e-6)
    assert x[nodal["w"][mid]] == pytest.approx(Fz * L**3 / (48 * EI), rel=1e-6)
    f_int, _ = coupled.internal(x)
    applied = np.array([F, 0.0, Fz])
    for c, name in enumerate(("u", "v", "w")):
        assert f_int[[d for d in fixed if d in nodal[name]]].sum() == pytest.approx(
            -applied[c], abs=1e-10 * F)


# ---------------------------------------------------------------------------- chains

@pytest.mark.parametrize("mesh_type", [MeshTri, MeshQuad])
def test_boundary_chain_is_sorted_along_the_edge(mesh_type):
    mesh = mesh_type.init_tensor(np.linspace(0, 3, 7), np.linspace(0, 2, 5)).with_defaults()
    for name, axis in (("bottom", 0), ("right", 1)):
        chain = boundary_chain(mesh, name)
        assert chain.vertices.size == (7 if axis == 0 else 5)
        assert np.all(np.diff(chain.points[axis]) > 0)
        ends = mesh.facets[:, chain.facets]
        assert np.all(np.sort(ends, axis=0) == np.sort(np.stack([chain.vertices[:-1],
                                                                  chain.vertices[1:]]), axis=0))
    reverse = boundary_chain(mesh, "bottom", start=(3.0, 0.0))
    assert np.array_equal(reverse.vertices, boundary_chain(mesh, "bottom").vertices[::-1])


def test_chain_of_a_boundary_with_corners():
    """A chain may turn corners (left + top): sorted along it, not along an axis."""
    mesh = MeshTri.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 1, 4))
    mesh = mesh.with_boundaries({"corner": lambda p: (p[0] < 1e-12) | (p[1] > 1 - 1e-12)})
    chain = boundary_chain(mesh, "corner", start=(0.0, 0.0))
    steps = np.linalg.norm(np.diff(chain.points, axis=1), axis=0)
    assert chain.vertices.size == 7 and np.allclose(steps, 1 / 3)
    assert np.allclose(chain.points[:, [0, 3, 6]], [[0, 0, 1], [0, 1, 1]])


def test_p2_line_nodes_interleave_facet_midpoints():
    mesh = MeshTri.init_tensor(np.linspace(0, 2, 5), np.linspace(0, 1, 3)).with_defaults()
    basis = membrane_basis(mesh, "P2")
    nodes = membrane_line_nodes(basis, boundary_chain(mesh, "top"))
    assert nodes.u.size == 9
    assert np.allclose(nodes.points, [np.linspace(0, 2, 9), np.ones(9)])
    assert np.allclose(basis.doflocs[:, nodes.v], nodes.points)
    assert np.all(nodes.v == nodes.u + 1)   # (u, v) pairs of the vector basis


def test_paper_sections():
    assert (STEEL_PIN.EA, STEEL_PIN.EI, STEEL_PIN.GJ) == pytest.approx((EA, EI, GJ), rel=1e-15)
    assert KEVLAR_CABLE.EA == pytest.approx(EA_CABLE, rel=1e-15)


def test_extra_dofs_and_tip_load():
    assert np.array_equal(extra_dofs(10, 3), [10, 11, 12])
    f = tip_load(6, [4, 5], [2.0, -1.0])
    assert np.array_equal(f, [0, 0, 0, 0, 2.0, -1.0])


# ---------------------------------------------------------------------------- bad input

def test_bad_sections():
    for kwargs, name in (({"radius": 0.0, "E": 1.0}, "radius"),
                         ({"radius": -1.0, "E": 1.0}, "radius"),
                         ({"radius": 1.0, "E": 0.0}, "E"),
                         ({"radius": 1.0, "E": 1.0, "nu": 0.7}, "nu")):
        with pytest.raises(ValueError, match=name):
            CircularSection(**kwargs)
    with pytest.raises(ValueError, match="nu"):
        Beam3D(6 * 2, line(2), *slots(2, SHELL).values(), KEVLAR_CABLE)
    with pytest.raises(ValueError, match="length"):
        cable_points((0, 0), (1, 0), 0.0)
    with pytest.raises(ValueError, match="direction"):
        cable_points((0, 0), (0, 0), 1.0)
    with pytest.raises(ValueError, match="count"):
        extra_dofs(3, 0)


def test_bad_chains_and_dofs():
    d = slots(3, ("u", "v", "theta"))
    with pytest.raises(ValueError, match="at least 2"):
        Beam2D(9, line(1), d["u"][:1], d["v"][:1], d["theta"][:1], STEEL_PIN)
    bent = line(3)
    bent[1, 1] = 0.5
    with pytest.raises(ValueError, match="straight"):
        Beam2D(9, bent, d["u"], d["v"], d["theta"], STEEL_PIN)
    with pytest.raises(ValueError, match="straight"):
        Beam2D(9, line(3)[:, [0, 2, 1]], d["u"], d["v"], d["theta"], STEEL_PIN)
    with pytest.raises(ValueError, match="zero length"):
        Beam2D(9, line(3)[:, [0, 0, 2]], d["u"], d["v"], d["theta"], STEEL_PIN,
               require_straight=False)
    with pytest.raises(ValueError, match="theta"):
        Beam2D(9, line(3), d["u"], d["v"], d["theta"][:2], STEEL_PIN)
    with pytest.raises(ValueError, match="ndofs"):
        Beam2D(0, line(3), d["u"], d["v"], d["theta"], STEEL_PIN)
    with pytest.raises(ValueError, match="v must lie in"):
        Beam2D(5, line(3), d["u"], d["v"], d["theta"], STEEL_PIN)
    with pytest.raises(ValueError, match="dofs"):
        Rod(4, line(2), np.array([[0, 1, 2], [1, 2, 3]]), KEVLAR_CABLE)
    with pytest.raises(ValueError, match="slack_stiffness"):
        Rod(4, line(2), np.array([[0, 2], [1, 3]]), KEVLAR_CABLE, slack_stiffness=0.0)
    with pytest.raises(ValueError, match="x must have shape"):
        Rod(4, line(2), np.array([[0, 2], [1, 3]]), KEVLAR_CABLE).internal(np.zeros(3))
    with pytest.raises(ValueError, match="midpoint"):
        midpoint_node(line(4))
    with pytest.raises(ValueError, match="force"):
        tip_load(4, [2, 3], [1.0])


def test_bad_boundaries_and_bases():
    mesh = MeshTri.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 1, 4)).with_defaults()
    with pytest.raises(ValueError, match="name = 'nope'.*known"):
        boundary_chain(mesh, "nope")
    looped = mesh.with_boundaries({"all": lambda p: np.ones(p.shape[1], bool)})
    with pytest.raises(ValueError, match="closed or in several pieces"):
        boundary_chain(looped, "all")
    two = mesh.with_boundaries({"sides": lambda p: (p[0] < 1e-12) | (p[0] > 1 - 1e-12)})
    with pytest.raises(ValueError, match="several pieces"):
        boundary_chain(two, "sides")
    bottom = mesh.boundaries["bottom"]
    vertex = mesh.facets[1, bottom[0]]
    spoke = [k for k in range(mesh.facets.shape[1])
             if vertex in mesh.facets[:, k] and k not in bottom][0]
    branched = mesh.with_boundaries({"T": np.concatenate([bottom, [spoke]])})
    with pytest.raises(ValueError, match="branches"):
        boundary_chain(branched, "T")
    with pytest.raises(ValueError, match="vector Lagrange"):
        membrane_line_nodes(Basis(mesh, ElementTriP1()), boundary_chain(mesh, "bottom"))


@pytest.mark.parametrize("make", ["beam2d", "beam3d", "rod"])
def test_energy_is_the_potential_of_the_internal_force(make):
    """d(energy)/dx = f_int along a random direction (central differences)."""
    rng = np.random.default_rng(11)
    pts = np.array([[0.0, 3.0, 6.0, 9.0], [0.0, 1.0, 2.0, 3.0]])
    n = pts.shape[1]
    if make == "rod":
        ndofs = 3 * n
        part = Rod(ndofs, pts, np.arange(3 * n).reshape(3, n), KEVLAR_CABLE)
    elif make == "beam2d":
        ndofs = 3 * n
        part = Beam2D(ndofs, pts, np.arange(n), np.arange(n, 2 * n), np.arange(2 * n, 3 * n), STEEL_PIN)
    else:
        ndofs = 6 * n
        idx = np.arange(6 * n).reshape(6, n)
        part = Beam3D(ndofs, pts, *idx, STEEL_PIN)
    x = rng.normal(scale=1e-2, size=ndofs)
    direction = rng.normal(size=ndofs)
    h = 1e-6
    slope = (part.strain_energy(x + h * direction) - part.strain_energy(x - h * direction)) / (2 * h)
    f, _ = part.internal(x)
    assert slope == pytest.approx(f @ direction, rel=1e-6)
