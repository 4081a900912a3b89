# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 2 — The discrete Kirchhoff triangle (DKT) plate
#
# A membrane 10 µm thick on a 500 mm span is a plate with $a/h = 5\cdot 10^4$. Its
# wrinkles are bending waves, so the local model needs a plate element that stays
# accurate in that thin limit. The discrete Kirchhoff triangle has no transverse shear
# at all (the Kirchhoff constraint is imposed at discrete points), so it cannot lock.
#
# This tutorial shows how to
#
# 1. build the DKT rotation field from quadratic shape functions and the discrete
#    Kirchhoff constraints on the edges,
# 2. use it as an ordinary scikit-fem element (`Basis`, forms, boundary dofs by name),
# 3. solve the simply supported and clamped square plates and compare with the closed
#    forms, fitting the convergence rate,
# 4. compute the buckling load and modes of a compressed plate.
#
# Units are mm, N and MPa throughout.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from skfem import Basis, BilinearForm, ElementTriP1, LinearForm, MeshTri, condense, solve
from skfem.helpers import ddot, sym_grad, trace

from skwrinkle.elements import (EDGES, ElementTriDKT, deflection_at, deflection_refined,
                                dkt_nodal_map, quadratic_shape_functions)
from skwrinkle.materials import Elastic
from skwrinkle.shell import linear_buckling, shell_model, uniform_stress
from skwrinkle.solvers import System, newton

# "small" (the tests' size), "classroom" (the default) or "paper" (this tutorial has no paper
# problem: 'paper' is the classroom size)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
SMALL = SIZE == "small"
# the figures are saved here, relative to the working folder (shown inline in a notebook)
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. A quadratic rotation field on the 6-node triangle
#
# The DKT element does not interpolate the deflection $w$ itself. It interpolates the
# *rotation field* $\beta \approx \nabla w$, one quadratic polynomial per component, on
# the 6-node triangle (3 vertices, 3 edge midpoints). With the barycentric coordinates
# $\lambda_a$ the shape functions are
#
# $$ N_a = \lambda_a(2\lambda_a - 1) \ \text{(vertices)}, \qquad
#    N_k = 4\lambda_i\lambda_j \ \text{(midpoint of edge } i j), \qquad
#    \beta(\xi) = \sum_{a=1}^{6} N_a(\xi)\, c_a .$$

# %%
centroid = np.array([[1 / 3], [1 / 3]])
N, dN = quadratic_shape_functions(centroid)
print("N at the centroid:", np.round(N[:, 0], 4), " sum =", N.sum())
print("edges (vertex pairs) of the midpoints:", EDGES)

# %% [markdown]
# ## 2. The discrete Kirchhoff constraints
#
# The unknowns are the deflection and its two slopes at each vertex, $(w, w_x, w_y)$:
# nine per triangle. At a vertex the nodal vector is simply $c_a = \nabla w_a$. At the
# midpoint of edge $i \to j$ (unit tangent $s$, unit normal $n$, length $l$) two
# Kirchhoff conditions fix it:
#
# * the tangential slope is that of the cubic Hermite interpolant of $w$ along the edge,
#   $$ s\cdot c_k = \frac{3}{2l}(w_j - w_i) - \tfrac14\, s\cdot(\nabla w_i + \nabla w_j), $$
# * the normal slope varies linearly, $ n\cdot c_k = \tfrac12\, n\cdot(\nabla w_i + \nabla w_j)$.
#
# `dkt_nodal_map` returns, per triangle, the 6 × 2 × 9 matrix $T$ with $c = T d$.
# Check the tangential condition on one edge against a cubic along it:

# %%
vertices = np.array([[0.0, 2.0, 0.5], [0.0, 0.3, 1.5]])[:, None, :]   # (2, 1 element, 3)
T = dkt_nodal_map(vertices)[0]                                          # (6 nodes, 2, 9 dofs)

cubic = lambda x, y: x**3 - 2 * x * y + y**2                            # any cubic w
grad_cubic = lambda x, y: np.array([3 * x**2 - 2 * y, -2 * x + 2 * y])
d = np.concatenate([[cubic(*v), *grad_cubic(*v)] for v in vertices[:, 0].T])
c = T @ d                                                               # nodal rotations (6, 2)

i, j = EDGES[0]
xi, xj = vertices[:, 0, i], vertices[:, 0, j]
s = (xj - xi) / np.linalg.norm(xj - xi)
print("tangential slope at the midpoint:", c[3] @ s, " exact:", grad_cubic(*(xi + xj) / 2) @ s)

# %% [markdown]
# The Hermite cubic reproduces a cubic along the edge exactly, so the two numbers agree.
# Inside the triangle the field is quadratic: it reproduces $\nabla w$ exactly for any
# quadratic $w$ (the patch test), which is what makes the element converge.
#
# ## 3. The element in scikit-fem
#
# `ElementTriDKT` is a scikit-fem `Element`: its *value* is $\beta$ and its *grad* is
# $\nabla\beta$, so the curvature is `sym_grad(beta)`. The vertex dofs are named
# `'w'`, `'w_x'`, `'w_y'`. The patch test on a distorted mesh:

# %%
rng = np.random.default_rng(0)
mesh = MeshTri.init_sqsymmetric().refined(2)
inner = mesh.interior_nodes()
p = mesh.p.copy()
p[:, inner] += 0.03 * rng.uniform(-1, 1, (2, inner.size))
mesh = MeshTri(p, mesh.t)
basis = Basis(mesh, ElementTriDKT(), intorder=4)

w_quad = lambda x: 0.5 * x[0]**2 - 0.3 * x[0] * x[1] + 0.2 * x[1]**2
grad_quad = lambda x: np.array([x[0] - 0.3 * x[1], -0.3 * x[0] + 0.4 * x[1]])
x_dofs = basis.zeros()
x_dofs[basis.nodal_dofs[0]] = w_quad(mesh.p)
x_dofs[basis.nodal_dofs[1]], x_dofs[basis.nodal_dofs[2]] = grad_quad(mesh.p)
beta = basis.interpolate(x_dofs)
print("patch test, max |beta - grad w| =", np.abs(beta - grad_quad(basis.global_coordinates())).max())

# %% [markdown]
# ## 4. Bending of a simply supported square plate
#
# With the curvature $\kappa = \operatorname{sym}\nabla\beta$ and the bending stiffness
# $D_b = E t^3/(12(1-\nu^2))$, the bending energy is
# $\tfrac12\int M:\kappa\,dA$ with $M = D_b((1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\,I)$.
# Its bilinear form is one line; the pressure $q$ is lumped onto the w dofs (the usual
# DKT load: $\int q\,\lambda_a\,dA$ at vertex $a$).

# %%
material = Elastic(E=3500.0, nu=0.3, t=0.01)
Db, nu = material.bending_stiffness, material.nu


@BilinearForm
def bending(beta, gamma, w):
    # a(\beta, \gamma) = \int D_b\,[(1-\nu)\,\kappa(\beta):\kappa(\gamma) + \nu\,\mathrm{tr}\,\kappa(\beta)\,\mathrm{tr}\,\kappa(\gamma)]\,dA
    kb, kg = sym_grad(beta), sym_grad(gamma)
    return Db * ((1 - nu) * ddot(kb, kg) + nu * trace(kb) * trace(kg))


@LinearForm
def pressure(v, w):
    # \int q\, v\,dA with q = 1 MPa, on the P1 hat functions
    return 1.0 * v


def plate(refine, support):
    """Centre deflection w D_b/(q a^4) of the unit square plate (a = 1 mm)."""
    m = MeshTri.init_symmetric().refined(refine).with_defaults()
    b = Basis(m, ElementTriDKT(), intorder=2)
    K = bending.assemble(b)
    f = b.zeros()
    f[b.nodal_dofs[0]] = pressure.assemble(Basis(m, ElementTriP1(), intorder=2))
    if support == "simply supported":      # w = 0 and the slope along the edge = 0
        fixed = np.concatenate([b.get_dofs(["left", "right"]).all(["w", "w_y"]),
                                b.get_dofs(["top", "bottom"]).all(["w", "w_x"])])
    else:                                   # clamped: w = w_x = w_y = 0
        fixed = b.get_dofs(["left", "right", "top", "bottom"]).all()
    x = solve(*condense(K, f, D=fixed))
    centre = deflection_at(m, x[b.nodal_dofs], np.array([[0.5], [0.5]]))[0]
    return m, x, centre * Db


reference = {"simply supported": 0.00406235, "clamped": 0.00126532}   # VERIFICATION.md §2
m, x, w_centre = plate(3, "simply supported")
print(f"w D/(q a^4) = {w_centre:.6f}, reference {reference['simply supported']}")

# %% [markdown]
# The deflection inside the triangles comes from the reduced cubic Hermite
# ("Zienkiewicz") interpolant of the same vertex values, which contains all quadratics
# and is continuous across edges: `deflection_refined` evaluates it on subdivided
# triangles for plotting.

# %%
sub, w_sub = deflection_refined(m, x[Basis(m, ElementTriDKT()).nodal_dofs], nrefs=2)
fig, ax = plt.subplots(figsize=(4.5, 4))
tpc = ax.tripcolor(sub.p[0], sub.p[1], sub.t.T, w_sub * Db, shading="gouraud", cmap="viridis")
fig.colorbar(tpc, ax=ax, label=r"$w\,D_b/(q a^4)$")
ax.set_aspect("equal")
ax.set_title("simply supported plate, uniform pressure")
fig.savefig(OUT / "02_plate_deflection.png", dpi=120, bbox_inches="tight")

# %% [markdown]
# ## 5. Convergence against the closed form
#
# Refining the mesh, the centre deflection error decreases as $O(h^2)$; the slope of
# $\log|e|$ against $\log h$ is fitted with `np.polyfit`.

# %%
refinements = (1, 2, 3) if SMALL else (1, 2, 3, 4, 5)
fig, ax = plt.subplots(figsize=(5, 4))
for support, marker in (("simply supported", "o"), ("clamped", "s")):
    hs, errors = [], []
    for r in refinements:
        m, _, w_centre = plate(r, support)
        hs.append(m.param())
        errors.append(abs(w_centre / reference[support] - 1))
    rate = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    print(f"{support}: relative errors {np.array(errors)}, fitted rate {rate:.2f}")
    ax.loglog(hs, errors, marker + "-", label=f"{support} (slope {rate:.2f})")
ax.loglog(hs, 0.5 * errors[-1] * (np.array(hs) / hs[-1])**2, "k--", label=r"$h^2$")
ax.set_xlabel("mesh size h")
ax.set_ylabel("relative error of the centre deflection")
ax.legend()
fig.savefig(OUT / "02_convergence.png", dpi=120, bbox_inches="tight")

# %% [markdown]
# ## 6. No locking in the thin limit
#
# The same plate through the full shell model (`skwrinkle.shell`: P1 in-plane
# displacements plus DKT, the von Kármán membrane strain) and Newton's method, with
# immovable edges and a tiny load $Q = q a^4/(E h^4) = 10^{-3}$, so that the answer is
# the linear one. From $a/h = 10^2$ to the membrane-like $10^5$ the normalised
# deflection does not change: no shear locking, and the coupled tangent stays
# solvable although its membrane part is $(a/h)^2$ times stiffer than its bending part.

# %%
sides_immovable = {name: {"support": "simply_supported", "u": 0.0, "v": 0.0}
                   for name in ("left", "right", "top", "bottom")}
thin_mesh = MeshTri.init_symmetric().refined(3).with_defaults()
for ratio in (1e2, 1e3, 1e4, 1e5):
    thin = Elastic(3500.0, 0.3, 1.0 / ratio)
    model = shell_model(thin_mesh, thin)
    fixed, prescribed = model.constraints(sides_immovable)
    q = 1e-3 * thin.E * thin.t**4                            # a = 1 mm
    system = System(model.ndofs, model.internal, model.pressure(q), fixed, prescribed)
    result = newton(system, model.zeros(), 1.0, rtol=1e-10, atol=0.0)
    wc = model.deflection_at(result.x, [[0.5], [0.5]])[0] * thin.bending_stiffness / q
    print(f"a/h = {ratio:8.0f}: w D/(q a^4) = {wc:.7f} after {result.iterations} Newton iterations")

# %% [markdown]
# ## 7. Buckling of a compressed plate
#
# A membrane force $N$ adds the geometric (initial-stress) stiffness
# $\int N : (\delta\beta\otimes\Delta\beta)\,dA$ (with $\beta$ for $\nabla w$). The
# buckling load factors solve $(K + \lambda K_\sigma)\phi = 0$. For uniaxial
# compression $N = -N_x\, e_x\otimes e_x$ of a simply supported square, the exact
# critical load is $N_{cr} = 4\pi^2 D_b/b^2$ and the second mode (two half-waves) sits
# at $\lambda_2/\lambda_1 = 6.25/4 = 1.5625$. `linear_buckling` solves it with ARPACK
# (shift-invert about $\lambda = 0$) on the bending dofs.

# %%
refine = 3 if SMALL else 5
model = shell_model(MeshTri.init_symmetric().refined(refine).with_defaults(), material)
fixed, _ = model.constraints({name: "simply_supported" for name in ("left", "right", "top", "bottom")})
modes = linear_buckling(model, uniform_stress(model, Nxx=-1.0), fixed, k=3, part="bending")
k_factors = modes.load_factors / (np.pi**2 * material.bending_stiffness)
print("buckling coefficients k =", np.round(k_factors, 4), " (exact 4, 6.25, 11.11)")
print(f"lambda2/lambda1 = {k_factors[1] / k_factors[0]:.4f} (exact 1.5625)")

fig, axes = plt.subplots(1, 2, figsize=(9, 4))
for j, ax in enumerate(axes):
    sub, w_mode = deflection_refined(model.mesh, modes.deflection(j), nrefs=2)
    top = np.abs(w_mode).max()
    ax.tripcolor(sub.p[0], sub.p[1], sub.t.T, w_mode, shading="gouraud", cmap="RdBu_r",
                 vmin=-top, vmax=top)
    ax.set_aspect("equal")
    ax.set_title(f"mode {j + 1}: k = {k_factors[j]:.4f}")
fig.savefig(OUT / "02_buckling_modes.png", dpi=120, bbox_inches="tight")

# %% [markdown]
# DKT converges to the buckling load *from above* on this union-jack mesh (an
# overestimate, like a conforming element), while scikit-fem's nonconforming Morley
# element converges from below — `tests/test_dkt.py` brackets $k = 4$ with the two.
# On other mesh patterns DKT can approach from slightly below: it is not conforming,
# so no bound is guaranteed.
#
# **Next:** the same element carries the von Kármán shell of `skwrinkle.shell`
# (membrane strain $\operatorname{sym}\nabla u + \tfrac12\nabla u^T\nabla u +
# \tfrac12(\beta\otimes\beta - \beta_0\otimes\beta_0)$), which resolves the wrinkles of
# the local model.
