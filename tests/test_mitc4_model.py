"""The MITC4 shell model beside the DKT one: the dof layout, loads (pressure, edge,
point), the lumped mass and the damping's gradient form, supports by boundary name,
and the evaluation of a state (deflection, refined plots, nodal resultants)."""
import numpy as np
import pytest
from skfem import MeshQuad

from skwrinkle.elements import ElementQuadMITC4
from skwrinkle.materials import Elastic
from skwrinkle.shell import MITC4Model, shell_model

NU = 0.3
MATERIAL = Elastic(1.0e4, NU, 0.05)


def distorted_quads(seed=0, amount=0.06, refine=2):
    m = MeshQuad().refined(refine)
    p = m.p.copy()
    inner = m.interior_nodes()
    p[:, inner] += amount * np.random.default_rng(seed).uniform(-1, 1, (2, inner.size))
    return MeshQuad(p, m.t).with_defaults()


MODEL = shell_model(distorted_quads(), MATERIAL, shell="mitc4")


def linear_field(model, a=0.3, b=-0.7, c=0.2):
    """x with w = a + b x + c y (theta = grad w) and u = 2a, v = -a everywhere."""
    p = model.mesh.p
    x = model.zeros()
    d = model.dofs
    x[d.w], x[d.w_x], x[d.w_y] = a + b * p[0] + c * p[1], b, c
    x[d.u], x[d.v] = 2 * a, -a
    return x, lambda q: a + b * q[0] + c * q[1]


def test_dof_layout_is_the_dkt_layout_and_scikit_fem_s():
    d, basis, m = MODEL.dofs, MODEL.basis, MODEL.mesh
    assert isinstance(MODEL, MITC4Model) and MODEL.family == "mitc4" and MODEL.in_plane == "Q1"
    assert isinstance(basis.elem.elems[1], ElementQuadMITC4)
    np.testing.assert_array_equal(d.vertex_dofs, 5 * np.arange(m.nvertices) + np.arange(5)[:, None])
    assert MODEL.ndofs == basis.N == 5 * m.nvertices and d.u_mid.size == 0
    names = basis.dofs.element_dofs
    assert names.shape == (20, m.nelements)


@pytest.mark.parametrize("kind", ["lumped", "consistent"])
def test_pressure_load_does_the_right_work(kind):
    x, _ = linear_field(MODEL)
    f = MODEL.pressure(2.0, kind=kind)
    np.testing.assert_allclose(f @ x, 2.0 * (0.3 - 0.35 + 0.1), rtol=1e-13)
    np.testing.assert_allclose(f[MODEL.dofs.w].sum(), 2.0, rtol=1e-13)
    assert np.all(f[MODEL.dofs.membrane] == 0) and np.all(f[MODEL.dofs.w_x] == 0)
    np.testing.assert_allclose(MODEL.pressure(lambda xq: xq[0], kind=kind)[MODEL.dofs.w].sum(),
                               0.5, rtol=1e-13)


def test_edge_load_totals_and_work():
    x, _ = linear_field(MODEL)
    f = MODEL.edge_load("right", (1.5, -0.5, lambda xq: xq[1]))
    d = MODEL.dofs
    np.testing.assert_allclose(f[d.u].sum(), 1.5, rtol=1e-13)
    np.testing.assert_allclose(f[d.v].sum(), -0.5, rtol=1e-13)
    # int_0^1 y (a + b + c y) dy on the edge x = 1
    np.testing.assert_allclose(f @ x - 1.5 * 0.6 + 0.5 * -0.3, (0.3 - 0.7) / 2 + 0.2 / 3, rtol=1e-13)
    assert np.all(f[d.w_x] == 0) and np.all(f[d.w_y] == 0)


def test_point_load_acts_through_the_bilinear_deflection():
    vertex = 7
    f = MODEL.point_load(MODEL.mesh.p[:, vertex], [0.0, 0.0, 2.0])
    assert f[MODEL.dofs.w[vertex]] == pytest.approx(2.0) and np.count_nonzero(np.abs(f) > 1e-12) == 1
    x, w = linear_field(MODEL)
    pts = np.array([[0.31, 0.77], [0.42, 0.13]])
    f = MODEL.point_load(pts, [[1.0, 0.0], [0.0, 2.0], [3.0, -1.0]])
    np.testing.assert_allclose(f @ x, 2 * 0.3 * 1.0 - 0.3 * 2.0 + 3.0 * w(pts[:, 0]) - w(pts[:, 1]),
                               rtol=1e-12)
    np.testing.assert_allclose(MODEL.deflection_at(x, pts, total=False), w(pts), rtol=1e-12)


def test_lumped_mass_and_gradient_form():
    mass, d = MODEL.lumped_mass(), MODEL.dofs
    for dofs in (d.u, d.v, d.w):
        np.testing.assert_allclose(mass[dofs].sum(), MATERIAL.t, rtol=1e-13)
    assert np.all(mass[d.w_x] == 0) and np.all(mass[d.u] > 0)
    G = MODEL.deflection_gradient()
    x, _ = linear_field(MODEL, a=0.0)
    x[d.u] = x[d.v] = 0.0
    # theta = (b, c) constant: x^T G x = t int |theta|^2 dA
    np.testing.assert_allclose(x @ G @ x, MATERIAL.t * (0.7**2 + 0.2**2), rtol=1e-12)
    assert abs(G - G.T).max() < 1e-15


def test_supports_by_boundary_name():
    d, m = MODEL.dofs, MODEL.mesh
    left = np.unique(m.facets[:, m.boundaries["left"]])
    fixed, values = MODEL.constraints({"left": "clamped"})
    assert set(fixed) == set(np.concatenate([d.w[left], d.w_x[left], d.w_y[left]]))
    fixed, _ = MODEL.constraints({"left": "simply_supported"})
    assert set(fixed) == set(np.concatenate([d.w[left], d.w_y[left]]))     # theta_s = 0: hard
    fixed, values = MODEL.constraints({"left": {"u": 0.1, "w": lambda p: p[1]}, "top": "free"})
    np.testing.assert_allclose(values[np.isin(fixed, d.u)], 0.1)
    np.testing.assert_allclose(values[np.isin(fixed, d.w)], m.p[1, left])


def test_evaluation_of_a_state():
    x, w = linear_field(MODEL)
    mesh, values = MODEL.deflection_refined(x, nrefs=2, total=False)
    assert mesh.nelements == 2 * 16 * MODEL.mesh.nelements
    np.testing.assert_allclose(values, w(mesh.p), atol=1e-14)
    # a uniform curvature: the nodal moments are the uniform moments
    p = MODEL.mesh.p
    y = MODEL.zeros()
    y[MODEL.dofs.w], y[MODEL.dofs.w_x] = 0.5 * p[0]**2, p[0]
    M = MODEL.nodal_moments(y)
    Db = MATERIAL.bending_stiffness
    np.testing.assert_allclose(M[0], Db, rtol=1e-12)
    np.testing.assert_allclose(M[1], NU * Db, rtol=1e-12)
    np.testing.assert_allclose(M[2], 0.0, atol=1e-12 * Db)
    assert np.abs(MODEL.nodal_shear_forces(y)).max() < 1e-10 * Db
    N = MODEL.nodal_membrane_forces(linear_field(MODEL)[0])
    assert N.shape == (3, MODEL.mesh.nvertices)


def test_imperfection_changes_nothing_but_w0():
    w0 = 1e-3 * np.random.default_rng(0).standard_normal((3, MODEL.mesh.nvertices))
    other = MODEL.with_imperfection(w0)
    assert isinstance(other, MITC4Model) and other.shear == MODEL.shear
    np.testing.assert_array_equal(other.w0, w0)
    assert other.kernel is MODEL.kernel
    np.testing.assert_allclose(other.total_deflection(other.zeros()), w0)
