"""The MITC4 shell beyond the linear plate: linear buckling of the simply supported
square (VERIFICATION.md §3: k = 4, lambda2/lambda1 = 1.5625, from a converged mesh
sequence), Levy's large-deflection plate (§4), the Koiter post-buckling plate of
``tests/test_postbuckling.py`` on quadrilaterals, and random and eigenmode
imperfections on a quad mesh.

The slope in the membrane strain is the rotation theta (``mitc4_forms``); these
are the checks of that choice: the geometric stiffness (buckling), the membrane
strain of large deflections (Levy) and the post-buckled branch (Koiter) come out
right with it."""
import numpy as np
import pytest
from skfem import MeshQuad

from skwrinkle.imperfections import eigenmode_imperfection, random_imperfection
from skwrinkle.materials import Elastic
from skwrinkle.problems.plate import (FINAL_STRAIN_OVER_CRITICAL, IMPERFECTION, SEED, SIDE,
                                      SIGMA_CR, STEPPING, THICKNESS, Plate,
                                      marguerre_deflection_squared, marguerre_stress, plate_on)
from skwrinkle.shell import linear_buckling, shell_model, tie, uniform_stress
from skwrinkle.solvers import (LinearSolver, Stabilisation, System, load_stepping, newton,
                               trust_region_newton)

NU = 0.3
SIDES = {name: "simply_supported" for name in ("left", "right", "top", "bottom")}


def quads(n, size=(1.0, 1.0)):
    return MeshQuad.init_tensor(np.linspace(0, size[0], n + 1),
                                np.linspace(0, size[1], n + 1)).with_defaults()


# ------------------------------------------------------------------ buckling, §3

def buckling_coefficients(n, material=Elastic(1.0e4, NU, 0.01)):
    model = shell_model(quads(n), material, shell="mitc4")
    fixed, _ = model.constraints(SIDES)
    modes = linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=2, part="bending")
    return modes.load_factors / (np.pi**2 * material.bending_stiffness), modes


def rm_buckling_coefficient(a_over_h, m=1):
    r"""k of the hard simply supported Mindlin square (b = 1) in the mode (m, 1): the
    Kirchhoff :math:`(m + 1/m)^2` divided by :math:`1 + \pi^2 (m^2 + 1) D/(\kappa G h)`,
    with :math:`D/(\kappa G h) = h^2/(5(1-
u))` (the mode sin sin is exact for both)."""
    return (m + 1.0 / m)**2 / (1.0 + np.pi**2 * (m**2 + 1) / (5.0 * (1.0 - NU) * a_over_h**2))


def test_square_plate_buckling_converges_to_k_4():
    """a/h = 100: k = 4 / (1 + 5.6e-4) = 3.99774 with the shear; approached at O(h^2)."""
    ns = (8, 16, 32)
    ks = np.array([buckling_coefficients(n)[0] for n in ns])
    reference = rm_buckling_coefficient(100.0)
    errors = ks[:, 0] / reference - 1
    rate = -np.polyfit(np.log(ns), np.log(np.abs(errors)), 1)[0]
    extrapolated = ks[-1, 0] + (ks[-1, 0] - ks[-2, 0]) / (2**rate - 1)
    ratio = ks[-1, 1] / ks[-1, 0]
    print(f"MITC4 SS square (a/h = 100): k = {ks[:, 0]} (Mindlin {reference:.5f}, Kirchhoff 4), "
          f"errors {errors}, rate {rate:.2f}, extrapolated {extrapolated:.5f}; lambda2/lambda1 = "
          f"{ratio:.5f} (Kirchhoff 1.5625, Mindlin "
          f"{rm_buckling_coefficient(100.0, 2) / reference:.5f})")
    assert abs(errors[-1]) < 1e-3 and abs(ks[-1, 0] / 4.0 - 1) < 1e-3
    assert 1.8 < rate < 2.2
    assert abs(extrapolated / reference - 1) < 1e-4
    assert abs(ratio / 1.5625 - 1) < 3e-3


def test_second_mode_has_two_half_waves():
    _, modes = buckling_coefficients(16)
    pts = np.array([[0.25, 0.5, 0.75], [0.5, 0.5, 0.5]])
    w1 = modes.model.deflection_at(modes.modes[:, 0], pts, total=False)
    w2 = modes.model.deflection_at(modes.modes[:, 1], pts, total=False)
    assert abs(w1[1]) > 0.9 * np.abs(w1).max() and np.sign(w1[0]) == np.sign(w1[2])
    assert abs(w2[1]) < 1e-6 * np.abs(w2).max() and np.sign(w2[0]) == -np.sign(w2[2])


# ------------------------------------------------------------------ Levy, §4

def levy_plate(Q, n=16):
    """Levy's SS square (a = 100, h = 1) on n x n quads of the quarter, as in
    tests/test_shell.py: w0/h at the centre and u along the straight edge x = 0."""
    a, h, E = 100.0, 1.0, 1.0e5
    mesh = quads(n, (a / 2, a / 2))
    model = shell_model(mesh, Elastic(E, NU, h), shell="mitc4")
    fixed, prescribed = model.constraints({"left": "simply_supported", "bottom": "simply_supported",
                                           "right": {"u": 0.0, "w_x": 0.0},
                                           "top": {"v": 0.0, "w_y": 0.0}})
    d, bnd = model.dofs, mesh.boundaries
    left, bottom = (np.unique(mesh.facets[:, bnd[name]]) for name in ("left", "bottom"))
    tied = tie(model, [d.u[left], d.v[bottom]])
    system = System(tied.ndofs, tied.internal, tied.reduce(model.pressure(Q * E * h**4 / a**4)),
                    tied.index(fixed), prescribed)
    path = load_stepping(system, increment=1.0 if Q < 20 else 0.25)
    xs = tied.full(path.x)
    return model.deflection_at(xs, [[a / 2], [a / 2]])[0] / h, xs[d.u[left]]


def test_levy_large_deflection_plate():
    """a/h = 100 here, so the reference (Kirchhoff) holds to the shear term, ~1e-4."""
    linear = 0.00406235 * 12 * (1 - NU**2)
    w1, _ = levy_plate(1.0)
    w12, edge = levy_plate(12.3)
    w100, _ = levy_plate(100.0)
    print(f"MITC4 Levy: Q = 1: w/h = {w1:.5f} (linear {linear:.5f}, {100 * (w1 / linear - 1):+.3f} %); "
          f"Q = 12.3: {w12:.4f} (ref 0.500, {100 * (w12 / 0.5 - 1):+.2f} %); Q = 100: {w100:.4f} "
          f"(ref 1.878, {100 * (w100 / 1.878 - 1):+.2f} %)")
    assert abs(w1 / linear - 1) < 3e-3
    assert abs(w12 / 0.500 - 1) < 3e-3
    assert abs(w100 / 1.878 - 1) < 3e-3
    assert np.ptp(edge) < 1e-12 * np.abs(edge).max() and edge.min() > 0


# ------------------------------------------------------------------ Koiter's plate

def quad_plate(w0=None, n=16) -> Plate:
    """skwrinkle.problems.plate.square_plate on n x n quadrilaterals (MITC4)."""
    return plate_on(quads(n, (SIDE, SIDE)), "mitc4", w0)


@pytest.fixture(scope="module")
def koiter():
    mesh = quads(16, (SIDE, SIDE))
    plate = quad_plate(random_imperfection(mesh, IMPERFECTION * THICKNESS, np.random.default_rng(SEED)))
    path = load_stepping(plate.system, stabilisation=Stabilisation(), solver=LinearSolver("scipy"),
                         **STEPPING)
    return plate, path


def test_koiter_plate_final_state_and_initial_slopes(koiter):
    """The same bars as the DKT plate (tests/test_postbuckling.py): final state within 2 %
    (stress) and 4 % (W) of the one-term solution, Koiter's slopes within 2 % and 3 %."""
    plate, path = koiter
    W = abs(plate.centre_deflection(path.x)) / THICKNESS
    stress = plate.mean_stress(path.x) / SIGMA_CR
    W_ref = np.sqrt(marguerre_deflection_squared(FINAL_STRAIN_OVER_CRITICAL))
    stress_ref = marguerre_stress(FINAL_STRAIN_OVER_CRITICAL)
    y, s, W2 = path.x, {}, {}
    for ratio in (2.0, 1.5, 1.25, 1.1, 1.05, 1.02):
        result = newton(plate.system, y, ratio / FINAL_STRAIN_OVER_CRITICAL,
                        solver=LinearSolver("scipy"))
        assert result.converged, ratio
        y = result.x
        s[ratio] = plate.mean_stress(y) / SIGMA_CR
        W2[ratio] = (plate.centre_deflection(y) / THICKNESS) ** 2
    stress_slope = (s[1.1] - s[1.02]) / 0.08
    W2_slope = (W2[1.1] - W2[1.02]) / 0.08
    W2_ref = 4.0 / (3.0 * (1.0 - NU**2))
    print(f"MITC4 Koiter plate: sigma/sigma_cr = {stress:.4f} (one term {stress_ref:.4f}, "
          f"{100 * (stress / stress_ref - 1):+.2f} %), W/t = {W:.4f} ({W_ref:.4f}, "
          f"{100 * (W / W_ref - 1):+.2f} %); slopes {stress_slope:.4f} (Koiter 0.5), "
          f"{W2_slope:.4f} (Koiter {W2_ref:.4f})")
    assert abs(stress / stress_ref - 1) < 0.02
    assert abs(W / W_ref - 1) < 0.04
    assert W2[1.02] > 0.5 * marguerre_deflection_squared(1.02)
    assert abs(stress_slope / 0.5 - 1) < 0.02
    assert abs(W2_slope / W2_ref - 1) < 0.03


def test_eigenmode_imperfection_gives_the_same_buckled_plate(koiter):
    plate, path = koiter
    flat = quad_plate()
    modes = linear_buckling(flat.model, uniform_stress(flat.model, Nxx=-1.0), flat.fixed, k=1,
                            part="bending")
    w0 = eigenmode_imperfection(modes, IMPERFECTION * THICKNESS)
    assert w0.shape == (3, flat.model.mesh.nvertices) and np.abs(w0[0]).max() == pytest.approx(1e-4)
    other = quad_plate(w0)
    y = load_stepping(other.system, stabilisation=Stabilisation(), solver=LinearSolver("scipy"),
                      **STEPPING).x
    wa, wb = plate.full(path.x)[plate.model.dofs.w], other.full(y)[other.model.dofs.w]
    s = 1.0 if wa @ wb >= 0 else -1.0
    difference = np.abs(wa - s * wb).max() / np.abs(wa).max()
    print(f"random vs eigenmode imperfection: max |w_a - w_b| / max |w| = {difference:.1e}")
    assert difference < 1e-3


def test_random_imperfection_slopes_on_quads_are_the_facets():
    """On a quad mesh the rotations of the seeded heights are the faceted slopes: a
    planar height field gets its exact gradient everywhere."""
    mesh = quads(6)
    w0 = random_imperfection(mesh, 1e-3, np.random.default_rng(3))
    assert w0.shape == (3, mesh.nvertices) and np.all(w0[0, mesh.boundary_nodes()] == 0)
    from skwrinkle.imperfections import faceted_slopes
    slopes = faceted_slopes(mesh, 0.2 * mesh.p[0] - 0.5 * mesh.p[1])
    np.testing.assert_allclose(slopes, np.array([[0.2], [-0.5]]) * np.ones((1, mesh.nvertices)))


def test_trust_region_newton_finds_the_buckled_plate_without_a_load_path(koiter):
    """From the flat imperfect plate at the full shortening (tangent indefinite), the
    trust region reaches the stabilised stepping's buckled state or its mirror image."""
    plate, stepped = koiter
    system = plate.system
    flat = np.zeros(system.ndofs)
    flat[system.fixed] = system.prescribed
    res = trust_region_newton(system, flat, damping=system.mass, solver=LinearSolver("scipy"))
    assert res.converged and res.negative_pivots == 0
    wa, wb = plate.full(stepped.x)[plate.model.dofs.w], plate.full(res.x)[plate.model.dofs.w]
    difference = min(np.abs(wa - wb).max(), np.abs(wa + wb).max()) / np.abs(wa).max()
    print(f"MITC4 trust region: {len(res.residuals) - 1} updates, {res.factorisations} "
          f"factorisations; max |w_a -+ w_b| / max |w| = {difference:.1e}")
    assert difference < 1e-4
    assert abs(plate.mean_stress(res.x) / plate.mean_stress(stepped.x) - 1) < 1e-6
