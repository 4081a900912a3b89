"""The MITC4 shell: the readable forms against the vectorised kernel, the tangent against
finite differences, energies, the stress-free imperfect shape, rigid-body modes, and the
patch tests (constant membrane strain and constant curvature on distorted quads)."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla
from skfem import MeshQuad

from skwrinkle.elements import ElementQuadMITC4
from skwrinkle.materials import Elastic
from skwrinkle.shell import (bending_energy_form, membrane_energy_form, mitc4_basis,
                             rigid_body_modes, shell_model)
from skwrinkle.shell.mitc4_forms import (mitc4_geometric_stiffness_form, mitc4_residual,
                                         mitc4_shear_energy_form, mitc4_tangent)

NU = 0.3
MATERIAL = Elastic(1.0e4, NU, 0.05)


def distorted_quads(seed=0, amount=0.06, refine=2):
    """The unit square in 4**refine quads, interior nodes moved at random."""
    m = MeshQuad().refined(refine)
    rng = np.random.default_rng(seed)
    p = m.p.copy()
    inner = m.interior_nodes()
    p[:, inner] += amount * rng.uniform(-1, 1, (2, inner.size))
    return MeshQuad(p, m.t).with_defaults()


def random_state(model, seed=1, scale=0.01):
    rng = np.random.default_rng(seed)
    w0 = 0.05 * rng.standard_normal((3, model.mesh.nvertices))
    return model.with_imperfection(w0), scale * rng.standard_normal(model.ndofs)


@pytest.mark.parametrize("shear", ["mitc", "full"])
def test_kernel_agrees_with_the_readable_forms(shear):
    from skwrinkle.shell.mitc4 import mitc4_model
    model, x = random_state(mitc4_model(distorted_quads(), MATERIAL, shear=shear))
    f, K = model.internal(x)
    q = model.fields(x)
    kw = q.form_arguments(MATERIAL)
    basis = mitc4_basis(model.mesh, shear, model.intorder)
    f_form = mitc4_residual.assemble(basis, **kw)
    K_form = mitc4_tangent.assemble(basis, **kw)
    assert np.abs(f - f_form).max() < 1e-13 * np.abs(f).max()
    assert abs(K - K_form).max() < 1e-13 * abs(K).max()
    Kg, Kg_form = model.geometric_stiffness(q.N), mitc4_geometric_stiffness_form.assemble(basis, **kw)
    assert abs(Kg - Kg_form).max() < 1e-13 * abs(Kg).max()
    e = model.energies(x)
    np.testing.assert_allclose(membrane_energy_form.assemble(basis, **kw), e["membrane"], rtol=1e-12)
    np.testing.assert_allclose(bending_energy_form.assemble(basis, **kw), e["bending"], rtol=1e-12)
    np.testing.assert_allclose(mitc4_shear_energy_form.assemble(basis, **kw), e["shear"], rtol=1e-12)
    assert e["shear"] > 0 and e["strain"] == pytest.approx(e["membrane"] + e["bending"] + e["shear"])


def test_tangent_against_central_differences():
    """K dx = (f(x + h dx) - f(x - h dx)) / 2h + O(h^2), at a random state with w0 != 0."""
    model, x = random_state(shell_model(distorted_quads(), MATERIAL, shell="mitc4"), seed=2)
    f, K = model.internal(x)
    dx = np.random.default_rng(3).standard_normal(model.ndofs)
    errors = []
    for h in (1e-5, 1e-6):
        fd = (model.internal(x + h * dx)[0] - model.internal(x - h * dx)[0]) / (2 * h)
        errors.append(np.linalg.norm(fd - K @ dx) / np.linalg.norm(K @ dx))
    print(f"MITC4: FD tangent error {errors[0]:.2e} (h = 1e-5), {errors[1]:.2e} (h = 1e-6)")
    assert errors[1] < 1e-8
    assert 50 < errors[0] / errors[1] < 200


def test_internal_force_is_the_gradient_of_the_strain_energy():
    model, x = random_state(shell_model(distorted_quads(), MATERIAL, shell="mitc4"), seed=4)
    f, _ = model.internal(x)
    dx = np.random.default_rng(5).standard_normal(model.ndofs)
    h = 1e-6
    de = (model.strain_energy(x + h * dx) - model.strain_energy(x - h * dx)) / (2 * h)
    assert abs(de - f @ dx) < 1e-7 * abs(f @ dx)


def test_kernel_does_not_depend_on_its_chunk_size(monkeypatch):
    import skwrinkle.shell.mitc4_kernel as kernel
    model, x = random_state(shell_model(distorted_quads(), MATERIAL, shell="mitc4"))
    f, K = model.internal(x)
    monkeypatch.setattr(kernel, "MITC4_CHUNK", 5)
    f5, K5 = model.internal(x)
    assert np.abs(f - f5).max() < 1e-15 * np.abs(f).max() and abs(K - K5).max() < 1e-15 * abs(K).max()


def test_imperfect_initial_shape_is_stress_free():
    model, _ = random_state(shell_model(distorted_quads(), MATERIAL, shell="mitc4"))
    f, _ = model.internal(model.zeros())
    assert np.abs(f).max() == 0.0 and model.strain_energy(model.zeros()) == 0.0


def test_rigid_body_modes_have_no_stiffness():
    model = shell_model(distorted_quads(), MATERIAL, shell="mitc4")
    K = model.material_stiffness()
    R = np.hstack(rigid_body_modes(model))
    assert np.linalg.matrix_rank(R) == 6
    assert abs(K @ R).max() < 1e-10 * abs(K).max()
    # and no other zero-energy mode: the stiffness has exactly six zero eigenvalues
    vals = np.linalg.eigvalsh(K.toarray())
    assert np.sum(vals < 1e-10 * vals.max()) == 6 and vals[6] > 1e-8 * vals.max()


# ------------------------------------------------------------------ patch tests

def patch_solution(model, exact):
    """Solve the linear problem with every boundary dof held at the exact solution and
    return the largest error at the interior dofs (relative to the exact field)."""
    mesh = model.mesh
    d = model.dofs
    xe = np.zeros(model.ndofs)
    values = exact(mesh.p)
    for name, v in zip(("u", "v", "w", "w_x", "w_y"), values):
        xe[d.of(name)] = v
    boundary = mesh.boundary_nodes()
    fixed = np.concatenate([d.of(n)[boundary] for n in ("u", "v", "w", "w_x", "w_y")])
    free = np.setdiff1d(np.arange(model.ndofs), fixed)
    K = model.material_stiffness()
    x = xe.copy()
    x[free] = spla.spsolve(K[free][:, free].tocsc(), -K[free][:, fixed] @ xe[fixed])
    return np.abs(x - xe).max() / np.abs(xe).max(), x


def test_membrane_patch_test_on_distorted_quads():
    model = shell_model(distorted_quads(refine=2, amount=0.08), MATERIAL, shell="mitc4")
    exact = lambda p: (1e-3 * (2 * p[0] + p[1]), 1e-3 * (p[0] - 3 * p[1]), 0 * p[0], 0 * p[0], 0 * p[0])  # noqa: E731
    error, x = patch_solution(model, exact)
    N = model.membrane_stress(x)
    print(f"membrane patch: dof error {error:.1e}, N spread {np.ptp(N, axis=(1, 2))}")
    assert error < 1e-10
    assert np.ptp(N, axis=(1, 2)).max() < 1e-9 * np.abs(N).max()


@pytest.mark.parametrize("shear", ["mitc", "full"])
def test_bending_patch_test_on_distorted_quads(shear):
    """Constant curvature with theta = grad w and no shear: exact for MITC4, whose tying
    reproduces theta = grad w of a quadratic w on any quad; the fully integrated shear of
    a bilinear w is not zero, so it fails the thin patch (the locking)."""
    from skwrinkle.shell.mitc4 import mitc4_model
    model = mitc4_model(distorted_quads(refine=2, amount=0.08), Elastic(1.0e4, NU, 1e-2), shear=shear)
    a, b, c = 0.3, -0.2, 0.15

    def exact(p):
        x, y = p
        w = 0.5 * (a * x**2 + b * y**2) + c * x * y
        return 0 * x, 0 * x, w, a * x + c * y, b * y + c * x

    error, x = patch_solution(model, exact)
    q = model.fields(x)
    print(f"{shear}: bending patch dof error {error:.1e}")
    if shear == "mitc":
        assert error < 1e-10
        np.testing.assert_allclose(q.kappa[0], a, atol=1e-9)
        np.testing.assert_allclose(q.kappa[1], b, atol=1e-9)
        np.testing.assert_allclose(q.kappa[2], 2 * c, atol=1e-9)
        assert np.abs(q.gamma).max() < 1e-10
    else:
        assert error > 1e-3


def test_assumed_shear_of_a_quadratic_deflection_vanishes_on_any_quad():
    """The element itself: w quadratic, theta = grad w at the nodes; the assumed shear is
    zero at every point of a distorted quad (the bilinear grad w - theta is not)."""
    mesh = distorted_quads(refine=1, amount=0.15)
    basis = mitc4_basis(mesh)
    assert isinstance(basis.elem.elems[1], ElementQuadMITC4)
    x, y = mesh.p
    dofs = np.array([0.7 * x**2 - 0.4 * x * y + 0.2 * y**2, 1.4 * x - 0.4 * y, -0.4 * x + 0.4 * y])
    xv = np.zeros(basis.N)
    model = shell_model(mesh, MATERIAL, shell="mitc4")
    for k, name in enumerate(("w", "w_x", "w_y")):
        xv[model.dofs.of(name)] = dofs[k]
    _, z = basis.interpolate(xv)
    assert np.abs(np.asarray(z)[2:]).max() < 1e-13
    from skwrinkle.shell.mitc4 import mitc4_model
    full = mitc4_model(mesh, MATERIAL, shear="full").fields(xv)
    assert np.abs(full.gamma).max() > 1e-3
