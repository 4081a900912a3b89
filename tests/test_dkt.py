"""The DKT element and the linear plate: patch tests, the element in scikit-fem's
machinery, the reconstructed deflection, and VERIFICATION.md §2 (Kirchhoff plates,
fitted convergence rates, no locking) with a cross-check against ElementTriMorley."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla
from skfem import (Basis, BilinearForm, ElementTriMorley, ElementTriP1, ElementTriP2,
                   ElementVector, FacetBasis, Functional, LinearForm, MeshTri)
from skfem.helpers import dd, ddot, dot, grad, trace

from skwrinkle.elements import (ElementTriDKT, deflection_at, deflection_basis,
                                deflection_refined, find_elements, vertex_dofs)
from skwrinkle.materials import Elastic
from skwrinkle.shell import shell_model
from skwrinkle.solvers import System, newton

NU = 0.3
# VERIFICATION.md §2 (moments in the sagging convention M = -D (w_xx + nu w_yy))
SS_W, SS_M, SS_POINT = 0.00406235, 0.047886, 0.0116008
CL_W, CL_M_CENTRE, CL_M_EDGE = 0.00126532, 0.022905, -0.05133


def distorted_mesh(seed=0, amount=0.03, refine=2):
    m = MeshTri.init_sqsymmetric().refined(refine)
    rng = np.random.default_rng(seed)
    p = m.p.copy()
    inner = m.interior_nodes()
    p[:, inner] += amount * rng.uniform(-1, 1, (2, inner.size))
    return MeshTri(p, m.t).with_defaults()


def quadratic(seed=1):
    """A random quadratic w and its gradient and Hessian."""
    a, b, c, d, e, f = np.random.default_rng(seed).standard_normal(6)
    w = lambda x: a * x[0]**2 + b * x[0] * x[1] + c * x[1]**2 + d * x[0] + e * x[1] + f
    gw = lambda x: np.array([2 * a * x[0] + b * x[1] + d, b * x[0] + 2 * c * x[1] + e])
    return w, gw, np.array([[2 * a, b], [b, 2 * c]])


def dkt_dofs(basis, w, gw, rows=(0, 1, 2)):
    """Dof vector of the vertex values (w, w_x, w_y) on ``basis`` (rows of nodal_dofs)."""
    x = np.zeros(basis.N)
    p = basis.mesh.p
    x[basis.nodal_dofs[rows[0]]] = w(p)
    x[basis.nodal_dofs[rows[1]]], x[basis.nodal_dofs[rows[2]]] = gw(p)
    return x


# ------------------------------------------------------------------ the element

def test_patch_test_quadratic_deflection_is_exact_on_a_distorted_mesh():
    m = distorted_mesh()
    basis = Basis(m, ElementTriDKT(), intorder=4)
    w, gw, H = quadratic()
    beta = basis.interpolate(dkt_dofs(basis, w, gw))
    xq = basis.global_coordinates()
    scale = 1.0 / m.param()**2          # round-off grows like 1/h^2 in the gradient
    np.testing.assert_allclose(np.asarray(beta), gw(xq), atol=1e-13)
    np.testing.assert_allclose(beta.grad, H[:, :, None, None] * np.ones_like(beta.grad),
                               atol=1e-14 * scale)


def test_dofnames_and_layout():
    m = distorted_mesh()
    basis = Basis(m, ElementTriDKT(), intorder=2)
    assert ElementTriDKT.dofnames == ["w", "w_x", "w_y"]
    assert basis.N == 3 * m.nvertices
    np.testing.assert_array_equal(basis.nodal_dofs, np.arange(3 * m.nvertices).reshape(-1, 3).T)
    np.testing.assert_array_equal(basis.get_dofs("left").nodal["w_x"],
                                  3 * np.unique(m.facets[:, m.boundaries["left"]]) + 1)


@pytest.mark.parametrize("in_plane", [ElementTriP1, ElementTriP2])
def test_composite_element_keeps_the_components_apart(in_plane):
    m = distorted_mesh()
    basis = Basis(m, ElementVector(in_plane()) * ElementTriDKT(), intorder=4)
    w, gw, H = quadratic()
    x = np.zeros(basis.N)
    row = {name: k for k, name in enumerate(basis.elem.dofnames[:5])}
    assert list(row) == ["u^1^1", "u^2^1", "w^2", "w_x^2", "w_y^2"]
    x[basis.nodal_dofs[row["w^2"]]] = w(m.p)
    x[basis.nodal_dofs[row["w_x^2"]]], x[basis.nodal_dofs[row["w_y^2"]]] = gw(m.p)
    u, beta = basis.interpolate(x)
    assert np.abs(np.asarray(u)).max() == 0.0
    np.testing.assert_allclose(np.asarray(beta), gw(basis.global_coordinates()), atol=1e-13)
    # a linear form per component: int u.v (zero) and int beta.z (= int |grad w|^2 for z = beta)
    total = Functional(lambda w_: dot(w_["b"], w_["b"])).assemble(basis, b=beta)
    exact = Functional(lambda w_: dot(gw(w_.x), gw(w_.x))).assemble(basis)
    np.testing.assert_allclose(total, exact, rtol=1e-13)


def test_facet_basis_integrates_the_boundary_flux():
    """int_dOmega beta.n ds = int_Omega lap w dA for a quadratic w."""
    m = distorted_mesh()
    element = ElementTriDKT()
    fb = FacetBasis(m, element, intorder=4)
    w, gw, H = quadratic()
    x = dkt_dofs(Basis(m, element, intorder=2), w, gw)
    flux = Functional(lambda w_: dot(w_["b"], w_.n)).assemble(fb, b=fb.interpolate(x))
    np.testing.assert_allclose(flux, np.trace(H) * 1.0, rtol=1e-12)


def test_probes_return_the_rotation_field():
    m = distorted_mesh()
    basis = Basis(m, ElementTriDKT(), intorder=2)
    w, gw, _ = quadratic()
    x = dkt_dofs(basis, w, gw)
    pts = np.random.default_rng(2).uniform(0.02, 0.98, (2, 40))
    values = basis.probes(pts) @ x
    np.testing.assert_allclose(values.reshape(2, -1), gw(pts), atol=1e-13)
    np.testing.assert_allclose(basis.interpolator(x)(pts), gw(pts), atol=1e-13)


def test_one_element_instance_serves_several_meshes():
    """Unlike ElementGlobal (notes §7), ElementTriDKT keeps no per-mesh cache."""
    element = ElementTriDKT()
    w, gw, _ = quadratic()
    for mesh in (distorted_mesh(0), distorted_mesh(0).scaled((2.0, 0.5)), distorted_mesh(3)):
        basis = Basis(mesh, element, intorder=2)
        beta = basis.interpolate(dkt_dofs(basis, w, gw))
        np.testing.assert_allclose(np.asarray(beta), gw(basis.global_coordinates()), atol=1e-12)


def test_rotation_field_converges_to_the_gradient_at_second_order():
    """beta replaces grad w in the membrane strain: its L2 error for a smooth w is O(h^2)."""
    w = lambda x: np.sin(2 * x[0] + 1) * np.cos(3 * x[1])
    gw = lambda x: np.array([2 * np.cos(2 * x[0] + 1) * np.cos(3 * x[1]),
                             -3 * np.sin(2 * x[0] + 1) * np.sin(3 * x[1])])
    hs, errors = [], []
    for r in (2, 3, 4, 5):
        m = MeshTri.init_sqsymmetric().refined(r)
        basis = Basis(m, ElementTriDKT(), intorder=4)
        beta = np.asarray(basis.interpolate(dkt_dofs(basis, w, gw)))
        diff = beta - gw(basis.global_coordinates())
        errors.append(np.sqrt(np.sum(np.sum(diff**2, axis=0) * basis.dx)))
        hs.append(m.param())
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert 1.9 < rate < 2.2, rate


def test_reconstructed_deflection_reproduces_quadratics_and_vertex_values():
    m = distorted_mesh()
    w, gw, _ = quadratic()
    dofs = np.vstack([w(m.p), gw(m.p)])
    pts = np.random.default_rng(3).uniform(0, 1, (2, 60))
    np.testing.assert_allclose(deflection_at(m, dofs, pts), w(pts), atol=1e-13)
    # a general field: exact at the vertices
    rough = np.random.default_rng(4).standard_normal((3, m.nvertices))
    np.testing.assert_allclose(deflection_at(m, rough, m.p), rough[0], atol=1e-13)
    sub, values = deflection_refined(m, dofs, nrefs=2)
    assert sub.nelements == 16 * m.nelements
    np.testing.assert_allclose(values, w(sub.p), atol=1e-13)


def test_reconstructed_deflection_is_continuous_across_edges():
    m = distorted_mesh()
    rough = np.random.default_rng(5).standard_normal((3, m.nvertices))
    interior = np.nonzero(m.f2t[1] >= 0)[0]
    s = np.random.default_rng(6).uniform(0.1, 0.9, interior.size)
    a, b = m.p[:, m.facets[0, interior]], m.p[:, m.facets[1, interior]]
    pts = a + s * (b - a)
    values = []
    for side in (0, 1):
        cells = m.f2t[side, interior]
        x0 = m.p[:, m.t[0, cells]]
        J = np.stack([m.p[:, m.t[1, cells]] - x0, m.p[:, m.t[2, cells]] - x0], axis=1)
        X = np.linalg.solve(J.transpose(2, 0, 1), (pts - x0).T[:, :, None])[:, :, 0].T
        psi = deflection_basis(m, X[:, :, None], elements=cells)[:, :, 0]
        values.append(np.einsum("ip,ip->p", psi, vertex_dofs(m, rough)[:, cells]))
    np.testing.assert_allclose(values[0], values[1], atol=1e-12)


def test_find_elements_is_tolerant_on_the_boundary_and_rejects_outside_points():
    m = distorted_mesh()
    on_edge = np.array([[0.3, 1.0 + 1e-15, 0.0], [0.0 - 1e-15, 0.4, 0.7]])
    cells, X = find_elements(m, on_edge)
    assert cells.shape == (3,) and np.all(X > -1e-10)
    with pytest.raises(ValueError, match="outside the mesh"):
        find_elements(m, np.array([[1.2], [0.5]]))
    with pytest.raises(ValueError, match=r"shape \(2, npoints\)"):
        find_elements(m, np.zeros((3, 4)))


# ------------------------------------------------------------------ linear plates, §2

def quarter_plate(refine, a=1.0):
    """[0, a/2]^2 of a plate of side a: symmetry edges 'right' (x = a/2) and 'top'."""
    return MeshTri.init_sqsymmetric().refined(refine).scaled((a / 2, a / 2)).with_defaults()


def plate_solution(refine, support, load="pressure", a=1.0, t=0.01, kind="lumped"):
    """Linear plate on a quarter model (symmetry: w_x = 0 at x = a/2, w_y = 0 at y = a/2).
    Returns the model, the solution and D; the in-plane dofs are held (decoupled)."""
    mesh = quarter_plate(refine, a)
    material = Elastic(1.0e4, NU, t)
    model = shell_model(mesh, material, "P1")
    fixed, values = model.constraints({"left": support, "bottom": support,
                                       "right": {"w_x": 0.0}, "top": {"w_y": 0.0}})
    fixed = np.union1d(fixed, model.dofs.membrane)
    if load == "pressure":
        f = model.pressure(1.0, kind=kind)
    else:
        f = model.point_load([a / 2, a / 2], [0.0, 0.0, 0.25])          # quarter of P = 1
    K = model.material_stiffness()
    free = np.setdiff1d(np.arange(model.ndofs), fixed)
    x = np.zeros(model.ndofs)
    x[free] = spla.spsolve(K[free][:, free].tocsc(), f[free])
    return model, x, material.bending_stiffness


def vertex_at(mesh, point):
    return int(np.argmin(np.hypot(mesh.p[0] - point[0], mesh.p[1] - point[1])))


def test_simply_supported_square_under_pressure():
    model, x, D = plate_solution(4, "simply_supported")
    w = model.deflection_at(x, [[0.5], [0.5]])[0] * D
    M = -model.nodal_moments(x)[:, vertex_at(model.mesh, (0.5, 0.5))]
    print(f"SS: w D/(q a^4) = {w:.7f} (ref {SS_W}), M = {M[0]:.6f} (ref {SS_M})")
    assert abs(w / SS_W - 1) < 1.5e-4
    assert abs(M[0] / SS_M - 1) < 2e-3 and abs(M[1] / SS_M - 1) < 2e-3
    assert abs(M[2]) < 1e-3 * SS_M


def test_simply_supported_square_under_central_point_load():
    model, x, D = plate_solution(4, "simply_supported", load="point")
    w = model.deflection_at(x, [[0.5], [0.5]])[0] * D
    print(f"SS point load: w D/(P a^2) = {w:.7f} (ref {SS_POINT})")
    assert abs(w / SS_POINT - 1) < 1e-3


def test_clamped_square_under_pressure():
    model, x, D = plate_solution(4, "clamped")
    w = model.deflection_at(x, [[0.5], [0.5]])[0] * D
    M = -model.nodal_moments(x)
    m_centre = M[0, vertex_at(model.mesh, (0.5, 0.5))]
    m_edge = M[0, vertex_at(model.mesh, (0.0, 0.5))]
    print(f"clamped: w = {w:.7f} (ref {CL_W}), M centre = {m_centre:.6f} (ref {CL_M_CENTRE}), "
          f"M mid-edge = {m_edge:.6f} (ref {CL_M_EDGE})")
    assert abs(w / CL_W - 1) < 2e-3
    assert abs(m_centre / CL_M_CENTRE - 1) < 1e-2
    assert abs(m_edge / CL_M_EDGE - 1) < 2e-2


@pytest.mark.parametrize("support, reference", [("simply_supported", SS_W), ("clamped", CL_W)])
def test_deflection_converges_at_second_order(support, reference):
    hs, errors = [], []
    for refine in (1, 2, 3, 4):
        model, x, D = plate_solution(refine, support)
        errors.append(abs(model.deflection_at(x, [[0.5], [0.5]])[0] * D / reference - 1))
        hs.append(model.mesh.param())
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    print(f"{support}: errors {np.array(errors)}, fitted rate {rate:.3f}")
    assert np.all(np.diff(errors) < 0)
    assert 1.85 < rate < 2.2, rate


def test_consistent_pressure_converges_to_the_same_value():
    errors = []
    for refine in (2, 3, 4):
        model, x, D = plate_solution(refine, "simply_supported", kind="consistent")
        errors.append(model.deflection_at(x, [[0.5], [0.5]])[0] * D / SS_W - 1)
    assert np.all(np.diff(np.abs(errors)) < 0) and abs(errors[-1]) < 1e-3


def test_no_locking_from_thick_to_membrane_thin():
    """Normalised deflection w D/(q a^4) through the nonlinear Newton path (a tiny load,
    Q = q a^4/(E h^4) = 1e-3) for a/h = 1e2 .. 1e5: the same to 1e-6."""
    a, E = 100.0, 3500.0
    mesh = quarter_plate(3, a)
    values = []
    for ratio in (1e2, 1e3, 1e4, 1e5):
        t = a / ratio
        material = Elastic(E, NU, t)
        model = shell_model(mesh, material, "P1")
        fixed, prescribed = model.constraints(
            {"left": {"support": "simply_supported", "u": 0.0, "v": 0.0},
             "bottom": {"support": "simply_supported", "u": 0.0, "v": 0.0},
             "right": {"u": 0.0, "w_x": 0.0}, "top": {"v": 0.0, "w_y": 0.0}})
        q = 1e-3 * E * t**4 / a**4
        system = System(model.ndofs, model.internal, model.pressure(q), fixed, prescribed)
        result = newton(system, model.zeros(), 1.0, rtol=1e-10, atol=0.0)
        assert result.converged
        w = model.deflection_at(result.x, [[a / 2], [a / 2]])[0]
        values.append(w * material.bending_stiffness / (q * a**4))
    values = np.array(values)
    print(f"w D/(q a^4) for a/h = 1e2..1e5: {values}")
    assert np.ptp(values) < 1e-6 * values.mean()
    assert abs(values[0] / SS_W - 1) < 5e-3


# ------------------------------------------------------------------ Morley cross-check

def morley_plate(mesh, D, nu):
    """Kirchhoff plate with scikit-fem's Morley element (a fresh instance per mesh)."""
    basis = Basis(mesh, ElementTriMorley(), intorder=2)

    @BilinearForm
    def bending(u, v, w):
        return D * ((1 - nu) * ddot(dd(u), dd(v)) + nu * trace(dd(u)) * trace(dd(v)))

    @BilinearForm
    def compression(u, v, w):
        return grad(u)[0] * grad(v)[0]

    @LinearForm
    def load(v, w):
        return v

    return basis, bending.assemble(basis), compression.assemble(basis), load.assemble(basis)


def test_cross_check_against_morley():
    """Simply supported square, full plate on the same mesh: centre deflection (both
    near the reference) and buckling under uniaxial N_x (Morley converges from below,
    DKT from above: they bracket k = 4)."""
    mesh = MeshTri.init_symmetric().refined(5).with_defaults()
    material = Elastic(1.0e4, NU, 0.01)
    D = material.bending_stiffness
    basis, Kb, Kg, f = morley_plate(mesh, D, NU)
    boundary = basis.get_dofs(mesh.boundary_facets()).nodal["u"]
    free = np.setdiff1d(np.arange(basis.N), boundary)
    w = np.zeros(basis.N)
    w[free] = spla.spsolve(Kb[free][:, free].tocsc(), f[free])
    centre = np.argmin(np.hypot(mesh.p[0] - 0.5, mesh.p[1] - 0.5))
    w_morley = w[basis.nodal_dofs[0, centre]] * D
    mu = spla.eigsh(Kg[free][:, free], k=1, M=Kb[free][:, free], which="LA")[0]
    k_morley = 1.0 / mu[0] / (np.pi**2 * D)

    from skwrinkle.shell import linear_buckling, uniform_stress
    model = shell_model(mesh, material, "P1")
    sides = {name: "simply_supported" for name in ("left", "right", "top", "bottom")}
    fixed, _ = model.constraints(sides)
    fixed = np.union1d(fixed, model.dofs.membrane)
    K = model.material_stiffness()
    free_dkt = np.setdiff1d(np.arange(model.ndofs), fixed)
    x = np.zeros(model.ndofs)
    x[free_dkt] = spla.spsolve(K[free_dkt][:, free_dkt].tocsc(), model.pressure(1.0)[free_dkt])
    w_dkt = model.deflection_at(x, [[0.5], [0.5]])[0] * D
    k_dkt = linear_buckling(model, uniform_stress(model, Nxx=-1.0), model.constraints(sides)[0],
                            k=1, part="bending").load_factors[0] / (np.pi**2 * D)
    print(f"w D/(q a^4): Morley {w_morley:.7f}, DKT {w_dkt:.7f}, ref {SS_W}; "
          f"k: Morley {k_morley:.5f}, DKT {k_dkt:.5f}")
    assert abs(w_morley / SS_W - 1) < 5e-3 and abs(w_dkt / SS_W - 1) < 5e-3
    assert abs(w_dkt / w_morley - 1) < 5e-3
    assert k_morley < 4.0 < k_dkt
    assert k_dkt - 4.0 < 0.005 and 4.0 - k_morley < 0.01
