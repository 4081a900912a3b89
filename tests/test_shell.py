"""The von Kármán shell: forms against the kernel, the tangent against finite
differences, loads, boundary conditions, VERIFICATION.md §3 (linear buckling) and §4
(Levy's large-deflection plate), and bad input."""
import numpy as np
import pytest
from skfem import MeshTri

from skwrinkle.materials import Elastic
from skwrinkle.problems.plate import SHEARED_SIDE, sheared_sheet
from skwrinkle.shell import (SupportError, bending_energy_form, check_supports,
                             geometric_stiffness_form, linear_buckling, membrane_energy_form,
                             rigid_body_modes, shell_basis, shell_model, shell_residual,
                             shell_tangent, tie, uniform_stress)
from skwrinkle.solvers import System, load_stepping, newton

NU = 0.3
MATERIAL = Elastic(1.0e4, NU, 0.05)


def distorted_mesh(seed=0, amount=0.02, refine=2):
    m = MeshTri.init_sqsymmetric().refined(refine)
    rng = np.random.default_rng(seed)
    p = m.p.copy()
    inner = m.interior_nodes()
    p[:, inner] += amount * rng.uniform(-1, 1, (2, inner.size))
    return MeshTri(p, m.t).with_defaults()


def random_state(model, seed=1, scale=0.01):
    """A random state x and imperfection w0 (nonzero slopes) of the model."""
    rng = np.random.default_rng(seed)
    w0 = 0.05 * rng.standard_normal((3, model.mesh.nvertices))
    return model.with_imperfection(w0), scale * rng.standard_normal(model.ndofs)


# ------------------------------------------------------------------ kernel and forms

@pytest.mark.parametrize("in_plane", ["P1", "P2"])
def test_kernel_agrees_with_the_readable_forms(in_plane):
    model, x = random_state(shell_model(distorted_mesh(), MATERIAL, in_plane))
    f, K = model.internal(x)
    q = model.fields(x)
    kw = q.form_arguments(MATERIAL)
    basis = shell_basis(model.mesh, in_plane, model.intorder)
    f_form = shell_residual.assemble(basis, **kw)
    K_form = shell_tangent.assemble(basis, **kw)
    assert np.abs(f - f_form).max() < 1e-14 * np.abs(f).max()
    assert abs(K - K_form).max() < 1e-14 * abs(K).max()
    Kg, Kg_form = model.geometric_stiffness(q.N), geometric_stiffness_form.assemble(basis, **kw)
    assert abs(Kg - Kg_form).max() < 1e-14 * abs(Kg).max()
    np.testing.assert_allclose(membrane_energy_form.assemble(basis, **kw),
                               model.membrane_energy(x), rtol=1e-13)
    np.testing.assert_allclose(bending_energy_form.assemble(basis, **kw),
                               model.bending_energy(x), rtol=1e-13)


@pytest.mark.parametrize("in_plane", ["P1", "P2"])
def test_tangent_against_central_differences(in_plane):
    """K dx = (f(x + h dx) - f(x - h dx)) / 2h + O(h^2), at a random state with w0 != 0."""
    model, x = random_state(shell_model(distorted_mesh(), MATERIAL, in_plane), seed=2)
    f, K = model.internal(x)
    dx = np.random.default_rng(3).standard_normal(model.ndofs)
    errors = []
    for h in (1e-5, 1e-6):
        fd = (model.internal(x + h * dx)[0] - model.internal(x - h * dx)[0]) / (2 * h)
        errors.append(np.linalg.norm(fd - K @ dx) / np.linalg.norm(K @ dx))
    print(f"{in_plane}: FD tangent error {errors[0]:.2e} (h = 1e-5), {errors[1]:.2e} (h = 1e-6)")
    assert errors[1] < 1e-8
    assert 50 < errors[0] / errors[1] < 200       # O(h^2): the tangent is consistent


def test_kernel_does_not_depend_on_its_chunk_size(monkeypatch):
    """The test meshes fit in one chunk; split them into chunks of 7 elements."""
    import skwrinkle.shell.kernel as kernel
    model, x = random_state(shell_model(distorted_mesh(), MATERIAL, "P2"), seed=6)
    f, K = model.internal(x)
    monkeypatch.setattr(kernel, "CHUNK", 7)
    assert model.nelements > 7 * 4
    f7, K7 = shell_model(model.mesh, MATERIAL, "P2", w0=model.w0).internal(x)
    assert np.abs(f7 - f).max() <= 1e-14 * np.abs(f).max()
    assert abs(K7 - K).max() <= 1e-14 * abs(K).max()


def test_internal_force_is_the_gradient_of_the_strain_energy():
    model, x = random_state(shell_model(distorted_mesh(), MATERIAL, "P1"), seed=4)
    f, _ = model.internal(x)
    dx = np.random.default_rng(5).standard_normal(model.ndofs)
    h = 1e-6
    dPi = (model.strain_energy(x + h * dx) - model.strain_energy(x - h * dx)) / (2 * h)
    assert abs(dPi - f @ dx) < 1e-7 * abs(f @ dx)


def test_imperfect_initial_shape_is_stress_free():
    model, _ = random_state(shell_model(distorted_mesh(), MATERIAL, "P2"), seed=6)
    f, _ = model.internal(model.zeros())
    assert np.abs(f).max() == 0.0
    assert model.energies(model.zeros()) == {"membrane": 0.0, "bending": 0.0, "strain": 0.0}
    np.testing.assert_allclose(model.total_deflection(model.zeros()), model.w0)


def test_another_imperfection_shares_the_bending_stiffness():
    """K_b does not depend on w0: a model with another imperfection reuses the one
    already assembled, and it equals a fresh assembly."""
    flat = shell_model(distorted_mesh(), MATERIAL, "P1")
    K_b = flat.bending_stiffness
    bumpy, _ = random_state(flat, seed=7)
    assert bumpy.bending_stiffness is K_b
    fresh, _ = random_state(shell_model(distorted_mesh(), MATERIAL, "P1"), seed=7)
    assert abs(fresh.bending_stiffness - K_b).max() == 0.0


def test_membrane_strain_of_a_quadratic_deflection_is_exact():
    """With beta for grad w: E_m = 1/2 grad w (x) grad w exactly when w is quadratic."""
    model = shell_model(distorted_mesh(), MATERIAL, "P1")
    a, b, c = 0.3, -0.2, 0.5
    p = model.mesh.p
    x = model.zeros()
    x[model.dofs.w] = a * p[0]**2 + b * p[0] * p[1] + c * p[1]**2
    x[model.dofs.w_x], x[model.dofs.w_y] = 2 * a * p[0] + b * p[1], b * p[0] + 2 * c * p[1]
    X, Y = model.quadrature_points()
    wx, wy = 2 * a * X + b * Y, b * X + 2 * c * Y
    strain = model.fields(x).strain
    np.testing.assert_allclose(strain, [0.5 * wx**2, 0.5 * wy**2, wx * wy], atol=1e-14)
    np.testing.assert_allclose(model.fields(x).kappa,
                               np.broadcast_to(np.array([2 * a, 2 * c, 2 * b])[:, None, None],
                                               strain.shape), atol=1e-12)


def test_rigid_body_modes_have_no_stiffness():
    model = shell_model(distorted_mesh(), MATERIAL, "P2")
    K = model.material_stiffness()
    R, Rb = rigid_body_modes(model)
    scale = abs(K).max()
    assert np.abs(K @ np.hstack([R, Rb])).max() < 1e-11 * scale
    assert np.linalg.matrix_rank(np.hstack([R, Rb])) == 6


# ------------------------------------------------------------------ dof layout

@pytest.mark.parametrize("in_plane", ["P1", "P2"])
def test_dof_layout_matches_scikit_fem(in_plane):
    model = shell_model(distorted_mesh(), MATERIAL, in_plane)
    d, basis, m = model.dofs, model.basis, model.mesh
    k = np.arange(m.nvertices)
    np.testing.assert_array_equal(d.vertex_dofs, 5 * k + np.arange(5)[:, None])
    names = basis.elem.dofnames
    np.testing.assert_array_equal(d.w, basis.nodal_dofs[names.index("w^2")])
    np.testing.assert_array_equal(d.w_y, basis.nodal_dofs[names.index("w_y^2")])
    if in_plane == "P2":
        np.testing.assert_array_equal(d.u_mid, basis.facet_dofs[0])
        np.testing.assert_array_equal(d.v_mid, 5 * m.nvertices + 2 * np.arange(m.nfacets) + 1)
    else:
        assert d.u_mid.size == 0
    assert d.ndofs == basis.N == model.ndofs
    assert np.array_equal(np.sort(np.concatenate([d.membrane, d.bending])), np.arange(d.ndofs))
    x = np.arange(model.ndofs, dtype=float)
    np.testing.assert_array_equal(d.bending_values(x), x[d.vertex_dofs[2:]])


# ------------------------------------------------------------------ loads

def linear_field(model, a=0.3, b=-0.7, c=0.2):
    """A dof vector of w = a + b x + c y (exact in every load's interpolation), u = v = 0."""
    p = model.mesh.p
    x = model.zeros()
    x[model.dofs.w] = a + b * p[0] + c * p[1]
    x[model.dofs.w_x], x[model.dofs.w_y] = b, c
    return x, lambda pts: a + b * pts[0] + c * pts[1]


@pytest.mark.parametrize("kind", ["lumped", "consistent"])
def test_pressure_load_does_the_right_work(kind):
    model = shell_model(distorted_mesh(), MATERIAL, "P1")
    x, w = linear_field(model)
    f = model.pressure(2.0, kind=kind)
    # int q w dA for w linear on the unit square: q (a + b/2 + c/2)
    np.testing.assert_allclose(f @ x, 2.0 * (0.3 - 0.35 + 0.1), rtol=1e-13)
    np.testing.assert_allclose(f[model.dofs.w].sum(), 2.0, rtol=1e-13)
    assert np.all(f[model.dofs.membrane] == 0.0)
    varying = model.pressure(lambda xq: xq[0], kind=kind)
    np.testing.assert_allclose(varying[model.dofs.w].sum(), 0.5, rtol=1e-13)


def test_consistent_pressure_is_exact_for_a_quadratic_deflection():
    model = shell_model(distorted_mesh(), MATERIAL, "P1")
    p = model.mesh.p
    x = model.zeros()
    x[model.dofs.w] = p[0]**2
    x[model.dofs.w_x] = 2 * p[0]
    np.testing.assert_allclose(model.pressure(3.0, kind="consistent") @ x, 1.0, rtol=1e-12)


@pytest.mark.parametrize("in_plane", ["P1", "P2"])
def test_edge_load_totals_and_work(in_plane):
    model = shell_model(distorted_mesh(), MATERIAL, in_plane)
    x, w = linear_field(model)
    f = model.edge_load("right", (1.5, -0.5, lambda xq: xq[1]))       # right edge: x = 1
    d = model.dofs
    np.testing.assert_allclose(f[np.concatenate([d.u, d.u_mid])].sum(), 1.5, rtol=1e-13)
    np.testing.assert_allclose(f[np.concatenate([d.v, d.v_mid])].sum(), -0.5, rtol=1e-13)
    # int_0^1 y (a + b + c y) dy
    np.testing.assert_allclose(f @ x, (0.3 - 0.7) / 2 + 0.2 / 3, rtol=1e-13)
    right = np.unique(model.mesh.facets[:, model.mesh.boundaries["right"]])
    assert np.count_nonzero(f[d.u]) == right.size


def test_point_load_acts_through_the_deflection():
    model = shell_model(distorted_mesh(), MATERIAL, "P2")
    vertex = 7
    f = model.point_load(model.mesh.p[:, vertex], [0.0, 0.0, 2.0])
    assert f[model.dofs.w[vertex]] == pytest.approx(2.0) and np.count_nonzero(f) == 1
    x, w = linear_field(model)
    pts = np.array([[0.31, 0.77], [0.42, 0.13]])
    f = model.point_load(pts, [[1.0, 0.0], [0.0, 2.0], [3.0, -1.0]])
    np.testing.assert_allclose(f @ x, 3.0 * w(pts[:, 0]) - w(pts[:, 1]), rtol=1e-13)
    d = model.dofs
    np.testing.assert_allclose(f[np.concatenate([d.u, d.u_mid])].sum(), 1.0, rtol=1e-13)
    np.testing.assert_allclose(f[np.concatenate([d.v, d.v_mid])].sum(), 2.0, rtol=1e-13)


def test_lumped_mass_carries_the_mass_on_the_translations():
    for in_plane in ("P1", "P2"):
        model = shell_model(distorted_mesh(), MATERIAL, in_plane)
        mass, d = model.lumped_mass(), model.dofs
        t = MATERIAL.t
        for dofs in (np.concatenate([d.u, d.u_mid]), np.concatenate([d.v, d.v_mid]), d.w):
            np.testing.assert_allclose(mass[dofs].sum(), t, rtol=1e-13)
        assert np.all(mass[d.w_x] == 0) and np.all(mass[np.concatenate([d.u, d.u_mid])] > 0)


def test_deflection_gradient_is_t_times_the_dirichlet_form_of_the_deflection():
    """x^T G x = t int |grad w|^2 dA, exact for a quadratic w (its DKT field and
    gradient are exact); zero on the in-plane dofs; symmetric."""
    model = shell_model(distorted_mesh(), MATERIAL, "P2")
    a, b, c = 0.3, -0.2, 0.5
    p, d = model.mesh.p, model.dofs
    x = model.zeros()
    x[d.w] = a * p[0]**2 + b * p[0] * p[1] + c * p[1]**2
    x[d.w_x], x[d.w_y] = 2 * a * p[0] + b * p[1], b * p[0] + 2 * c * p[1]
    X, Y = model.quadrature_points()
    exact = MATERIAL.t * float(np.sum(((2 * a * X + b * Y)**2 + (b * X + 2 * c * Y)**2) * model.dx))
    G = model.deflection_gradient()
    assert float(x @ (G @ x)) == pytest.approx(exact, rel=1e-12)
    membrane = np.concatenate([d.u, d.v, d.u_mid, d.v_mid])
    assert abs(G[membrane]).max() == 0 and abs(G - G.T).max() <= 1e-14 * abs(G).max()


# ------------------------------------------------------------------ boundary conditions

def test_supports_by_boundary_name():
    model = shell_model(distorted_mesh(), MATERIAL, "P2")
    m, d = model.mesh, model.dofs
    left = np.unique(m.facets[:, m.boundaries["left"]])
    bottom = np.unique(m.facets[:, m.boundaries["bottom"]])
    fixed, values = model.constraints({"left": "clamped", "right": "free"})
    assert set(fixed) == set(np.concatenate([d.w[left], d.w_x[left], d.w_y[left]]))
    fixed, values = model.constraints({"bottom": "simply_supported"})
    assert set(fixed) == set(np.concatenate([d.w[bottom], d.w_x[bottom]]))
    fixed, _ = model.constraints({"bottom": "simply_supported", "left": "simply_supported"})
    assert d.w_x[0] in fixed and d.w_y[0] in fixed            # the corner (0, 0)
    fixed, values = model.constraints({"left": {"support": "simply_supported",
                                                "u": lambda p: 0.1 * p[1], "v": 0.2}})
    lookup = dict(zip(fixed, values))
    np.testing.assert_allclose([lookup[k] for k in d.u[left]], 0.1 * m.p[1, left])
    mids = d.u_mid[m.boundaries["left"]]
    np.testing.assert_allclose([lookup[k] for k in mids],
                               0.1 * m.p[1, m.facets[:, m.boundaries["left"]]].mean(axis=0))
    assert all(lookup[k] == 0.2 for k in d.v[left]) and d.w_y[left[0]] in lookup


def test_conflicting_and_unknown_conditions_are_reported():
    model = shell_model(distorted_mesh(), MATERIAL, "P1")
    with pytest.raises(ValueError, match=r"boundary 'edge' is not known.*'bottom'"):
        model.constraints({"edge": "clamped"})
    with pytest.raises(ValueError, match=r"boundary 'rim' is not known"):
        model.edge_load("rim", (0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match=r"support 'hinged' on boundary 'left' is not known"):
        model.constraints({"left": "hinged"})
    with pytest.raises(ValueError, match=r"condition key 'theta' on boundary 'left'"):
        model.constraints({"left": {"theta": 0.0}})
    with pytest.raises(ValueError, match="another condition set"):
        model.constraints({"left": {"u": 0.0}, "bottom": {"u": 1.0}})
    with pytest.raises(ValueError, match=r"no mesh vertex at the point \(0.5, 0.51\)"):
        model.constraints({(0.5, 0.51): {"u": 0.0}})
    with pytest.raises(ValueError, match="simply_supported needs an edge"):
        model.constraints({(0.0, 0.0): "simply_supported"})
    with pytest.raises(ValueError, match="kind = 'exact'"):
        model.pressure(1.0, kind="exact")
    with pytest.raises(ValueError, match="in_plane = 'P3'"):
        shell_model(model.mesh, MATERIAL, "P3")
    with pytest.raises(ValueError, match=r"w0 must be per-vertex values \(3, 81\)"):
        model.with_imperfection(np.zeros(5))
    with pytest.raises(ValueError, match=r"stress must have shape \(3,"):
        model.geometric_stiffness(np.zeros((3, 4)))


def test_simply_supported_slanted_edge_is_refused():
    c, s = np.cos(0.5), np.sin(0.5)
    m = MeshTri.init_symmetric().refined(2)
    m = MeshTri(np.array([[c, -s], [s, c]]) @ m.p, m.t).with_boundaries(
        {"slanted": lambda x: np.isclose(c * x[0] + s * x[1], 0.0)})
    model = shell_model(m, MATERIAL, "P1")
    with pytest.raises(ValueError, match=r"simply_supported on boundary 'slanted' needs edges parallel"):
        model.constraints({"slanted": "simply_supported"})
    fixed, _ = model.constraints({"slanted": {"w": 0.0}})
    np.testing.assert_array_equal(fixed, model.dofs.w[np.unique(m.facets[:, m.boundaries["slanted"]])])


def test_missing_supports_name_the_free_rigid_body_motions():
    model = shell_model(distorted_mesh(), MATERIAL, "P1")
    fixed, _ = model.constraints({"left": {"w": 0.0}})
    with pytest.raises(SupportError, match=r"1 rigid-body motion.*out-of-plane.*w = x"):
        check_supports(model, fixed, part="bending")
    with pytest.raises(SupportError, match=r"in-plane.*translation in x.*translation in y.*rotation"):
        check_supports(model, fixed, part="all")
    with pytest.raises(SupportError, match="rigid-body motion"):
        linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=2, part="bending")
    fixed, _ = model.constraints({"left": "simply_supported", "right": "simply_supported"})
    check_supports(model, fixed, part="bending")
    with pytest.raises(ValueError, match="part = 'plate'"):
        check_supports(model, fixed, part="plate")


# ------------------------------------------------------------------ buckling, §3

SIDES = {name: "simply_supported" for name in ("left", "right", "top", "bottom")}


def buckling_coefficients(refine, aspect=1.0, k=2):
    """k = N_cr b^2/(pi^2 D) of the SS plate a x b (a = aspect b, b = 1) under N_x."""
    mesh = MeshTri.init_symmetric().refined(refine).scaled((aspect, 1.0)).with_defaults()
    model = shell_model(mesh, MATERIAL, "P1")
    fixed, _ = model.constraints(SIDES)
    modes = linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=k, part="bending")
    return modes.load_factors / (np.pi**2 * MATERIAL.bending_stiffness), modes


def test_square_plate_buckling_converges_from_above():
    ks = [buckling_coefficients(r)[0] for r in (2, 3, 4)]
    k1 = np.array([k[0] for k in ks])
    ratio = ks[-1][1] / ks[-1][0]
    print(f"SS square: k = {k1} (ref 4), lambda2/lambda1 = {ratio:.5f} (ref 1.5625)")
    assert np.all(np.diff(k1) < 0) and np.all(k1 > 4.0)
    assert k1[-1] - 4.0 < 0.006
    errors = k1 - 4.0
    assert 3.5 < errors[0] / errors[1] < 4.5 and 3.5 < errors[1] / errors[2] < 4.5   # O(h^2)
    assert abs(ratio / 1.5625 - 1) < 3e-3


def test_square_plate_second_mode_has_two_half_waves():
    _, modes = buckling_coefficients(3)
    model = modes.model
    pts = np.array([[0.25, 0.5, 0.75], [0.5, 0.5, 0.5]])
    w1 = model.deflection_at(modes.modes[:, 0], pts, total=False)
    w2 = model.deflection_at(modes.modes[:, 1], pts, total=False)
    assert abs(w1[1]) > 0.9 and np.sign(w1[0]) == np.sign(w1[2])      # one half-wave
    assert abs(w2[1]) < 1e-6 and np.sign(w2[0]) == -np.sign(w2[2])    # two half-waves


@pytest.mark.parametrize("aspect, reference", [(0.5, 6.25), (np.sqrt(2.0), 4.5)])
def test_rectangular_plate_buckling(aspect, reference):
    k = buckling_coefficients(4, aspect=aspect)[0][0]
    print(f"a/b = {aspect:.4f}: k = {k:.5f} (ref {reference})")
    assert abs(k / reference - 1) < 3e-3


def test_buckling_from_a_converged_load_step():
    """Compress the SS square by an end shortening (Newton, flat), then buckle with the
    stress and the tangent of that state: the same k as with the uniform stress."""
    mesh = MeshTri.init_symmetric().refined(4).with_defaults()
    model = shell_model(mesh, MATERIAL, "P1")
    shortening = 1e-5
    conditions = {"left": {"support": "simply_supported", "u": 0.0},
                  "right": {"support": "simply_supported", "u": -shortening},
                  "top": "simply_supported", "bottom": "simply_supported",
                  (0.0, 0.0): {"v": 0.0}}
    fixed, prescribed = model.constraints(conditions)
    system = System(model.ndofs, model.internal, model.zeros(), fixed, prescribed)
    result = newton(system, model.zeros(), 1.0)
    assert result.converged
    N = model.membrane_stress(result.x)
    np.testing.assert_allclose(N[0], -MATERIAL.E * MATERIAL.t * shortening, rtol=1e-4)
    modes = linear_buckling(model, N, fixed, k=1, state=result.x, part="all")
    k_state = modes.load_factors[0] * abs(N[0].mean()) / (np.pi**2 * MATERIAL.bending_stiffness)
    k_uniform = buckling_coefficients(4, k=1)[0][0]
    print(f"k from the load step {k_state:.5f}, from a uniform stress {k_uniform:.5f}")
    assert abs(k_state / k_uniform - 1) < 1e-3
    assert np.abs(modes.modes[model.dofs.membrane]).max() < 1e-6


def test_a_stress_without_compression_does_not_buckle():
    mesh = MeshTri.init_symmetric().refined(2).with_defaults()
    model = shell_model(mesh, MATERIAL, "P1")
    fixed, _ = model.constraints(SIDES)
    with pytest.raises(ValueError, match="does not buckle"):
        linear_buckling(model, uniform_stress(model, Nxx=1.0, Nyy=1.0), fixed, k=1, part="bending")


def shear_buckling(model, fixed, sign):
    """k = N_cr a^2/(pi^2 D) of the square sheet under a uniform shear N_xy = 1."""
    side = np.ptp(model.mesh.p[0])
    modes = linear_buckling(model, uniform_stress(model, Nxy=1.0), fixed, k=2, part="bending",
                            sign=sign)
    return modes.load_factors * side**2 / (np.pi**2 * model.material.bending_stiffness)


def test_shear_buckles_at_different_loads_each_way_on_a_one_diagonal_mesh():
    """The sheared sheet (16 x 16 squares, one diagonal each, w = 0 on the edges):
    reversing the shear changes the buckling load by 0.8 %, so sign='both' reports
    the smaller, negative one first; on a union-jack mesh both signs agree."""
    model, free, _ = sheared_sheet(5 * 17**2)
    fixed = np.setdiff1d(np.arange(model.ndofs), free)
    positive = shear_buckling(model, fixed, "positive")
    negative = shear_buckling(model, fixed, "negative")
    both = shear_buckling(model, fixed, "both")
    print(f"one diagonal: k = {positive} (positive), {negative} (negative), {both} (both)")
    assert np.all(positive > 0) and np.all(negative < 0)
    assert abs(-negative[0] / positive[0] - 1) > 5e-3
    np.testing.assert_allclose(both, [negative[0], positive[0]], rtol=1e-9)
    default = linear_buckling(model, uniform_stress(model, Nxy=1.0), fixed, k=2, part="bending")
    np.testing.assert_allclose(default.load_factors, positive * np.pi**2
                               * model.material.bending_stiffness / SHEARED_SIDE**2, rtol=1e-9)
    mesh = MeshTri.init_sqsymmetric().refined(3).scaled((SHEARED_SIDE,) * 2).with_defaults()
    symmetric = shell_model(mesh, model.material)
    fixed, _ = symmetric.constraints({name: {"w": 0.0} for name in SIDES})
    k = shear_buckling(symmetric, fixed, "both")
    print(f"union jack: k = {k}")
    assert k[0] * k[1] < 0 and abs(abs(k[0]) / abs(k[1]) - 1) < 1e-8


def test_a_stress_that_only_pulls_does_not_buckle():
    """Uniaxial tension leaves the geometric stiffness a null space (slopes across the
    pull): the eigen solver returned its rounding noise as load factors of 1e14, or
    iterated without converging. It is refused before the solver; reversed, it buckles."""
    mesh = MeshTri.init_sqsymmetric().refined(1).with_defaults()
    model = shell_model(mesh, MATERIAL, "P1")
    fixed, _ = model.constraints(SIDES)
    for _ in range(3):        # ARPACK starts from a random vector: the noise varied
        with pytest.raises(ValueError, match="no positive load factor: there is no compression"):
            linear_buckling(model, uniform_stress(model, Nxx=1.0), fixed, k=4, part="bending")
    with pytest.raises(ValueError, match="no negative load factor: there is no tension"):
        linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=1, part="bending",
                        sign="negative")
    modes = linear_buckling(model, uniform_stress(model, Nxx=1.0), fixed, k=1, part="bending",
                            sign="negative")
    reversed_ = linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=1,
                                part="bending")
    assert modes.load_factors[0] == pytest.approx(-reversed_.load_factors[0], rel=1e-9)


def test_an_eigen_solver_that_does_not_converge_is_reported(monkeypatch):
    import scipy.sparse.linalg as spla

    def no_convergence(*args, **kwargs):
        raise spla.ArpackNoConvergence("ARPACK error -1: No convergence", [], [])

    model = shell_model(MeshTri.init_sqsymmetric().refined(1).with_defaults(), MATERIAL, "P1")
    fixed, _ = model.constraints(SIDES)
    monkeypatch.setattr(spla, "eigsh", no_convergence)
    with pytest.raises(ValueError, match=r"the positive load factors did not converge .*k = 2"):
        linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=2, part="bending")


# ------------------------------------------------------------------ large deflection, §4

def levy_plate(Q, refine=16, in_plane="P1"):
    """Levy's SS square (a = 100, h = 1), quarter model: edges held straight (u tied along
    x = 0, v along y = 0) and free to move in-plane, no shear traction. Returns w0/h and
    the normal displacement of the edge x = 0 (equal along it)."""
    a, h, E = 100.0, 1.0, 1.0e5
    material = Elastic(E, NU, h)
    x = np.linspace(0, a / 2, refine + 1)
    mesh = MeshTri.init_tensor(x, x).with_defaults()
    model = shell_model(mesh, material, in_plane)
    fixed, prescribed = model.constraints({"left": "simply_supported", "bottom": "simply_supported",
                                           "right": {"u": 0.0, "w_x": 0.0},
                                           "top": {"v": 0.0, "w_y": 0.0}})
    d, bnd = model.dofs, mesh.boundaries
    left, bottom = (np.unique(mesh.facets[:, bnd[name]]) for name in ("left", "bottom"))
    tied = tie(model, [np.concatenate([d.u[left], d.u_mid[bnd["left"]] if d.u_mid.size else []]),
                       np.concatenate([d.v[bottom], d.v_mid[bnd["bottom"]] if d.v_mid.size else []])])
    q = Q * E * h**4 / a**4
    system = System(tied.ndofs, tied.internal, tied.reduce(model.pressure(q)),
                    tied.index(fixed), prescribed)
    path = load_stepping(system, increment=1.0 if Q < 20 else 0.25)
    xs = tied.full(path.x)
    return model.deflection_at(xs, [[a / 2], [a / 2]])[0] / h, xs[d.u[left]]


def test_levy_large_deflection_plate():
    linear = SS_W_LINEAR = 0.00406235 * 12 * (1 - NU**2)        # w/h per unit Q
    w1, _ = levy_plate(1.0)
    w12, edge = levy_plate(12.3)
    w100, _ = levy_plate(100.0)
    print(f"Levy: Q = 1: w/h = {w1:.5f} (linear {linear:.5f}, {100 * (w1 / linear - 1):+.3f} %); "
          f"Q = 12.3: {w12:.4f} (ref 0.500); Q = 100: {w100:.4f} (ref 1.878)")
    assert abs(w1 / SS_W_LINEAR - 1) < 3e-3
    assert abs(w12 / 0.500 - 1) < 3e-3
    assert abs(w100 / 1.878 - 1) < 3e-3
    assert np.ptp(edge) < 1e-12 * np.abs(edge).max() and edge.min() > 0   # straight, pulled in


def test_levy_plate_with_p2_in_plane_elements():
    w100, _ = levy_plate(100.0, refine=8, in_plane="P2")
    print(f"Levy P2 (8 x 8 quarter): Q = 100: w/h = {w100:.4f}")
    assert abs(w100 / 1.878 - 1) < 6e-3


def test_tied_dofs_must_be_prescribed_through_their_master():
    model = shell_model(distorted_mesh(), MATERIAL, "P1")
    tied = tie(model, [model.dofs.u[[3, 5, 9]]])
    assert tied.ndofs == model.ndofs - 2
    np.testing.assert_array_equal(tied.index([model.dofs.u[3]]), [model.dofs.u[3]])
    with pytest.raises(ValueError, match="tied to others"):
        tied.index([model.dofs.u[5]])
