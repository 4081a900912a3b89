"""The wrinkling membrane: VERIFICATION.md §1.2-1.4, tangents, Newton convergence, errors."""
import numpy as np
import pytest
from skfem import MeshQuad, MeshTri

from skwrinkle.materials import TAUT, WRINKLED, Elastic, Wrinkling, wrinkle_state
from skwrinkle.membrane import (ELEMENT_PARTLY_WRINKLED, ELEMENT_SLACK, ELEMENT_TAUT,
                                ELEMENT_WRINKLED, boundary_dofs, edge_load, element_classes,
                                green_strain, membrane_fields, membrane_model,
                                membrane_residual, membrane_tangent)
from skwrinkle.problems.annulus import LameAnnulus, wrinkled_radius
from skwrinkle.solvers import System, load_stepping, newton

E, NU, T = 3500.0, 0.3, 0.01
MATERIAL = Wrinkling(E, NU, T, P=1e-3)


def distorted_patch(element, size=1.0, seed=0):
    """A unit patch whose interior nodes are moved randomly (boundary nodes kept)."""
    m = (MeshQuad() if element == "Q1" else MeshTri()).refined(2)
    rng = np.random.default_rng(seed)
    p = m.p.copy()
    interior = m.interior_nodes()
    p[:, interior] += rng.uniform(-0.08, 0.08, size=(2, interior.size))
    return type(m)(p * size, m.t).with_defaults()


def homogeneous_dofs(basis, F):
    """The dof vector of u = (F - I) X."""
    U = (np.asarray(F) - np.eye(2)) @ basis.doflocs
    x = np.zeros(basis.N)
    x[basis.nodal_dofs[0]], x[basis.nodal_dofs[1]] = U[0, basis.nodal_dofs[0]], U[1, basis.nodal_dofs[1]]
    if basis.facet_dofs.size:
        x[basis.facet_dofs[0]], x[basis.facet_dofs[1]] = U[0, basis.facet_dofs[0]], U[1, basis.facet_dofs[1]]
    return x


def solve_with_boundary_from(model, F):
    """Solve with every boundary dof prescribed from u = (F - I) X; start from zero.
    Exactness is checked at round-off, so Newton runs to a residual of 1e-12 of the force
    scale: the default 1e-8 bounds the residual, and a wrinkled state, soft across its
    wrinkles, can meet it with stresses off by more than 1e-8."""
    b = model.basis
    D = b.get_dofs().all()
    exact = homogeneous_dofs(b, F)
    system = System(model.ndofs, model.internal, np.zeros(model.ndofs), D, exact[D])
    return load_stepping(system, increment=0.5, rtol=1e-12), exact


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_displacement_at_points_interpolates_the_fe_field(element):
    """Exact for a field the element holds (P1 and Q1: linear, P2: quadratic), at
    points inside elements, on edges and at nodes; equal to the nodal values there."""
    model = membrane_model(distorted_patch(element), MATERIAL, element)
    b = model.basis
    field = ((lambda X: np.array([1 + 2 * X[0] - X[1]**2, 3 * X[0] * X[1]]))
             if element == "P2" else (lambda X: np.array([1 + 2 * X[0] - X[1], 3 * X[1]])))
    x = np.zeros(b.N)
    for c, dofs in enumerate(b.split_indices()):
        x[dofs] = field(b.doflocs[:, dofs])[c]
    result = model.result(x)
    points = np.array([[0.31, 0.52, 0.5, 0.0, 1.0], [0.77, 0.13, 0.0, 0.5, 1.0]])
    np.testing.assert_allclose(result.displacement_at(points), field(points), atol=1e-13)
    np.testing.assert_allclose(result.displacement_at(b.mesh.p), result.displacement,
                               atol=1e-13)


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
@pytest.mark.parametrize("F, state", [
    ([[1.02, 0.0], [0.0, 1.01]], TAUT),                 # biaxial tension
    ([[1.02, 0.0], [0.0, 0.99]], WRINKLED),             # uniaxial beyond Poisson
])
def test_patch_test_homogeneous_deformation(element, F, state):
    """Distorted patches reproduce a homogeneous (finite) deformation exactly: nodal
    displacements, and S(E) at every quadrature point."""
    model = membrane_model(distorted_patch(element), MATERIAL, element)
    path, exact = solve_with_boundary_from(model, F)
    assert np.abs(path.x - exact).max() < 1e-10
    res = model.result(path.x)
    _, E_exact = green_strain((np.asarray(F, float) - np.eye(2)).reshape(2, 2, 1))
    S_exact = wrinkle_state(MATERIAL, E_exact).stress
    assert np.all(res.state == state)
    assert np.abs(res.stress - S_exact[:, :, None]).max() < 1e-8 * np.abs(S_exact).max()


@pytest.mark.parametrize("angle", [30.0, 90.0, 180.0])
def test_objectivity_under_large_rigid_rotation(angle):
    """A prestressed patch rotated rigidly keeps its stress, state and (reference) tension
    direction, and the residual stays zero."""
    F0 = np.array([[1.02, 0.004], [0.0, 0.995]])
    c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
    R = np.array([[c, -s], [s, c]])
    model = membrane_model(distorted_patch("P1", seed=3), MATERIAL, "P1")
    b = model.basis
    x0, x1 = homogeneous_dofs(b, F0), homogeneous_dofs(b, R @ F0)
    r0, r1 = model.result(x0), model.result(x1)
    assert np.array_equal(r0.state, r1.state)
    assert np.abs(r1.stress - r0.stress).max() < 1e-9 * np.abs(r0.stress).max()
    assert np.abs(np.abs(np.sum(r0.direction * r1.direction, axis=0)) - 1).max() < 1e-9
    f, _ = model.internal(x1)
    interior = b.complement_dofs(b.get_dofs())
    assert np.abs(f[interior]).max() < 1e-10 * np.abs(f).max()


def test_simple_shear_patch_against_closed_form():
    """Homogeneous simple shear (u = g y, v = e y) on a distorted patch: wrinkled with
    N_xy -> E t eps1 g/(4R) (small-strain closed form) as P -> 0, pre-stretch below the
    threshold stays taut."""
    e, g = 2e-4, 2e-3
    material = Wrinkling(E, NU, T, P=1e-6)
    model = membrane_model(distorted_patch("Q1", seed=1), material, "Q1")
    path, _ = solve_with_boundary_from(model, [[1.0, g], [0.0, 1.0 + e]])
    res = model.result(path.x)
    R = 0.5 * np.hypot(e, g)
    eps1 = 0.5 * e + R
    assert np.all(res.state == WRINKLED)
    Nxy = T * res.stress[2]
    assert np.abs(Nxy / (E * T * eps1 * g / (4 * R)) - 1).max() < 5 * g
    g_small = 0.5 * 2 * e * np.sqrt(NU) / (1 - NU)
    path, _ = solve_with_boundary_from(model, [[1.0, g_small], [0.0, 1.0 + e]])
    assert np.all(model.result(path.x).state == TAUT)


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_kernel_equals_scikit_fem_forms_and_finite_differences(element):
    """The vectorised kernel reproduces the readable forms, and its tangent is the
    derivative of its residual (random state with taut, wrinkled and slack points)."""
    m = (MeshQuad() if element == "Q1" else MeshTri()).refined(3).scaled((100.0, 20.0))
    model = membrane_model(m, MATERIAL, element)
    b = model.basis
    rng = np.random.default_rng(4)
    x = rng.normal(scale=0.05, size=b.N)
    q = membrane_fields(b, MATERIAL, x)
    assert {0, 1, 2} <= set(np.unique(q["response"].state))
    f, K = model.internal(x)
    fields = {k: v for k, v in q.items() if k != "response"}
    assert np.abs(f - membrane_residual.assemble(b, **fields)).max() < 1e-12 * np.abs(f).max()
    assert abs(K - membrane_tangent.assemble(b, **fields)).max() < 1e-12 * abs(K).max()
    dx = rng.normal(scale=1e-7, size=b.N)
    (fp, _), (fm, _) = model.internal(x + dx), model.internal(x - dx)
    assert np.linalg.norm(0.5 * (fp - fm) - K @ dx) < 1e-5 * np.linalg.norm(K @ dx)


def stretched_square(element="P1", material=MATERIAL, tension=(0.5, 0.2)):
    """A distorted square, symmetric supports, edge tensions on the right and top."""
    m = distorted_patch(element, size=100.0, seed=5)
    model = membrane_model(m, material, element)
    b = model.basis
    f = edge_load(b, "right", [tension[0], 0.0]) + edge_load(b, "top", [0.0, tension[1]])
    fixed = np.concatenate([boundary_dofs(b, "left", ("u",)), boundary_dofs(b, "bottom", ("v",))])
    return model, System(model.ndofs, model.internal, f, fixed)


@pytest.mark.parametrize("material", [Elastic(E, NU, T), MATERIAL])
def test_newton_converges_quadratically(material):
    """Large strain (about 10 %) in one step: the residual falls quadratically."""
    model, system = stretched_square(material=material, tension=(3.0, 1.5))
    res = newton(system, np.zeros(model.ndofs), 1.0, rtol=1e-13, max_iter=30)
    assert res.converged
    r = np.array(res.residuals)
    r = r[r > 1e3 * r[-1]]
    orders = np.log(r[2:] / r[1:-1]) / np.log(r[1:-1] / r[:-2])
    assert orders[-1] > 1.8
    assert np.all(model.result(res.x).state == TAUT)


def test_edge_tension_patch_gives_the_exact_uniform_stress():
    """Dead edge tensions on a distorted square: S equals the stress whose first
    Piola-Kirchhoff traction balances them, uniform to round-off."""
    model, system = stretched_square(tension=(0.5, 0.2))
    path = load_stepping(system, increment=1.0, rtol=1e-12)
    res = model.result(path.x)
    F_mean = np.eye(2) + np.mean(model.basis.interpolate(path.x).grad, axis=(2, 3))
    S = np.array([[res.stress[0], res.stress[2]], [res.stress[2], res.stress[1]]])
    P_first = np.einsum("ij,jkeq->ikeq", F_mean, S)
    assert np.abs(P_first[0, 0] * T - 0.5).max() < 1e-9
    assert np.abs(P_first[1, 1] * T - 0.2).max() < 1e-9
    assert np.abs(P_first[0, 1] * T).max() < 1e-9


@pytest.mark.parametrize("T_in", [3.0, 4.0, 4.5])
@pytest.mark.parametrize("element", ["P1", "Q1"])
def test_lame_annulus_wrinkled_radius(T_in, element):
    """The wrinkled radius of the state map matches the tension-field L within the
    mesh size, for three load ratios above onset, and the stress there is r N_rr = T_in R_in."""
    problem = LameAnnulus(T_in=T_in, T_out=1.0, element=element, radial_divisions=40)
    res, _ = problem.solve(increment=1.0)
    L = problem.wrinkled_radius_exact
    assert abs(wrinkled_radius(res, problem.R_in) - L) < problem.mesh_size
    x = np.asarray(res.basis.global_coordinates())
    r = np.hypot(x[0], x[1])
    er = x / r
    N_rr = problem.material.t * (res.stress[0] * er[0]**2 + res.stress[1] * er[1]**2
                                 + 2 * res.stress[2] * er[0] * er[1])
    dx = res.basis.dx
    ring = np.floor((r - problem.R_in) / problem.mesh_size).astype(int)  # radial bands
    wrinkled_ring = np.bincount(ring.ravel(), (res.state != WRINKLED).ravel()) == 0
    r_N_rr = np.bincount(ring.ravel(), (r * N_rr * dx).ravel()) / np.bincount(ring.ravel(), dx.ravel())
    assert wrinkled_ring.sum() >= 5
    assert np.abs(r_N_rr[wrinkled_ring] / (T_in * problem.R_in) - 1).max() < 0.01


def test_lame_annulus_below_onset_is_taut():
    problem = LameAnnulus(T_in=1.5, T_out=1.0, radial_divisions=10)
    assert problem.T_in / problem.T_out < problem.onset_ratio
    res, _ = problem.solve(increment=1.0)
    assert np.all(res.state == TAUT)
    assert wrinkled_radius(res, problem.R_in) == problem.R_in


def test_residual_compression_at_wrinkled_points_scales_with_P():
    sigma2 = []
    for P in (1e-2, 1e-3):
        problem = LameAnnulus(T_in=4.0, material=Wrinkling(1000.0, 0.3, 1.0, P), radial_divisions=12)
        res, _ = problem.solve(increment=1.0)
        s1, s2 = res.principal_stress
        sigma2.append(np.abs(s2[res.state == WRINKLED]).max() / s1.max())
    assert sigma2[0] < 2e-2 and sigma2[1] < 2e-3
    assert sigma2[0] / sigma2[1] == pytest.approx(10.0, rel=0.3)


def test_element_classes():
    state = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [0, 1, 1], [1, 2, 2]])
    assert list(element_classes(state)) == [ELEMENT_TAUT, ELEMENT_WRINKLED, ELEMENT_SLACK,
                                            ELEMENT_PARTLY_WRINKLED, ELEMENT_PARTLY_WRINKLED]


def test_bad_input_is_named():
    m = MeshTri().with_defaults()
    with pytest.raises(ValueError, match="element = 'P3'"):
        membrane_model(m, MATERIAL, "P3")
    with pytest.raises(ValueError, match="quadrilateral"):
        membrane_model(m, MATERIAL, "Q1")
    with pytest.raises(TypeError, match="material"):
        membrane_model(m, {"E": 1.0}, "P1")
    model = membrane_model(m, MATERIAL, "P1")
    with pytest.raises(ValueError, match="boundary 'rim'"):
        edge_load(model.basis, "rim", [1.0, 0.0])
    with pytest.raises(ValueError, match="components"):
        boundary_dofs(model.basis, "left", ("w",))
