# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 7 — Shear locking, and why MITC4 does not lock
#
# The DKT plate of Tutorial 2 has no transverse shear: the Kirchhoff constraint
# $\theta = \nabla w$ is built into the element. A *Reissner–Mindlin* plate keeps the
# deflection $w$ and the rotation $\theta$ as separate fields and pays for their
# difference, the transverse shear strain $\gamma = \nabla w - \theta$, with the energy
#
# $$\Pi = \tfrac12\int_\Omega \kappa : D_b\mathbb C_b : \kappa\,dA
#        + \tfrac12\int_\Omega \kappa_s G t\,|\gamma|^2\,dA - \int_\Omega q\,w\,dA,
#   \qquad \kappa = \operatorname{sym}\nabla\theta .$$
#
# The bending stiffness grows like $t^3$, the shear stiffness like $t$: relative to
# bending the shear term is a penalty of weight $\propto (a/t)^2$ on $\gamma$. For the
# wrinkled membranes of this project ($a/t \approx 5\cdot10^4$) the penalty is
# $\sim 10^9$, and a discretisation survives it only if its discrete fields *can* make
# $\gamma$ vanish while still bending. This tutorial
#
# 1. builds the bilinear plate quadrilateral with the shear fully integrated
#    (`ElementQuadMindlin`) and MITC4 (`ElementQuadMITC4`, Bathe & Dvorkin 1985) as
#    scikit-fem elements and solves the simply supported square with both,
# 2. shows the locking: the fully integrated element's deflection falls like $(t/a)^2$,
#    MITC4's does not move from $a/t = 10^2$ to $10^5$,
# 3. explains it by counting constraints and by the assumed shear strain,
# 4. checks that MITC4 still has the shear where it matters (a thick plate).
#
# Units are mm, N and MPa.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from skfem import Basis, BilinearForm, ElementQuad1, LinearForm, MeshQuad, condense, solve
from skfem.helpers import ddot, dot, grad, trace

from skwrinkle.elements import ElementQuadMindlin, ElementQuadMITC4
from skwrinkle.materials import Elastic
from skwrinkle.shell.forms import sym
from skwrinkle.shell.mitc4_forms import SHEAR_CORRECTION, rotation, shear

# "small" (the tests' size), "classroom" (the default) or "paper" (this tutorial has no
# paper problem: 'paper' is the classroom size)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
SMALL = SIZE == "small"
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. Two plate quadrilaterals as scikit-fem elements
#
# Both elements have the nodal dofs $(w, \theta_x, \theta_y)$, all bilinear, named
# `w`, `w_x`, `w_y` (in the thin limit $\theta \to \nabla w$, the slopes of the DKT).
# The value of a basis function stacks the rotation and the shear strain,
# $(\theta_x, \theta_y, \gamma_x, \gamma_y)$; `rotation(z)` and `shear(z)` pick the
# two, and `grad(z)` is $\nabla\theta$. The only difference is $\gamma$:
#
# * `ElementQuadMindlin`: $\gamma = \nabla w - \theta$ at every quadrature point;
# * `ElementQuadMITC4`: the covariant components $\gamma_\xi, \gamma_\eta$ are sampled
#   at the midpoints of the edges (A, C on $\eta = 0, 1$ for $\gamma_\xi$; D, B on
#   $\xi = 0, 1$ for $\gamma_\eta$) and interpolated linearly in between:
#   $\hat\gamma_\xi = (1-\eta)\gamma_\xi^A + \eta\gamma_\xi^C$,
#   $\hat\gamma_\eta = (1-\xi)\gamma_\eta^D + \xi\gamma_\eta^B$.
#
# The plate's energy is one bilinear form for both:

# %%
E, NU = 1.0e4, 0.3


@BilinearForm
def plate(dz, z, w):
    # D_b [(1 - nu) kappa : kappa' + nu tr kappa tr kappa'],  kappa = sym grad theta
    kd, kz = sym(grad(dz)), sym(grad(z))
    bending = w.Db * ((1 - NU) * ddot(kd, kz) + NU * trace(kd) * trace(kz))
    # kappa_s G t gamma . gamma'
    transverse = w.kGt * dot(shear(dz), shear(z))
    return bending + transverse


@LinearForm
def unit_pressure(v, w):
    return 1.0 * v


def simply_supported_square(cells, a_over_t, element, distortion=0.0):
    """Centre deflection w D/(q a^4) of the hard simply supported unit square (w = 0 and
    the tangential rotation = 0 on the edges) under q = 1, on cells x cells quads."""
    x = np.linspace(0.0, 1.0, cells + 1)
    mesh = MeshQuad.init_tensor(x, x)
    if distortion:
        p = mesh.p.copy()
        inner = mesh.interior_nodes()
        p[:, inner] += distortion / cells * np.random.default_rng(0).uniform(-1, 1, (2, inner.size))
        mesh = MeshQuad(p, mesh.t)
    mesh = mesh.with_defaults()
    material = Elastic(E, NU, 1.0 / a_over_t)
    Db = material.bending_stiffness
    kGt = SHEAR_CORRECTION * E / (2 * (1 + NU)) * material.t
    basis = Basis(mesh, element, intorder=3)             # 2 x 2 Gauss points
    K = plate.assemble(basis, Db=Db, kGt=kGt)
    f = basis.zeros()
    f[basis.nodal_dofs[0]] = unit_pressure.assemble(Basis(mesh, ElementQuad1(), intorder=3))
    fixed = np.concatenate([basis.get_dofs(["left", "right"]).all(["w", "w_y"]),
                            basis.get_dofs(["top", "bottom"]).all(["w", "w_x"])])
    sol = solve(*condense(K, f, D=fixed))
    centre = np.argmin(np.linalg.norm(mesh.p - 0.5, axis=0))
    return sol[basis.nodal_dofs[0][centre]] * Db


# the reference (VERIFICATION.md §2.4): Kirchhoff plus the shear deflection, exact for the
# hard simply supported plate
def reference(a_over_t):
    return 0.00406235 + 0.073671 / a_over_t**2 / (5 * (1 - NU))


print(f"a/t = 1000, 8 x 8: full {simply_supported_square(8, 1e3, ElementQuadMindlin()):.3e}, "
      f"MITC4 {simply_supported_square(8, 1e3, ElementQuadMITC4()):.6f}, "
      f"reference {reference(1e3):.6f}")

# %% [markdown]
# ## 2. The locking plot
#
# The same 8 × 8 mesh (regular, and with its interior nodes moved by up to 30 % of the
# element size), plates from thick ($a/t = 10$) to as thin as the membranes
# ($a/t = 10^5$):

# %%
ratios = [1e1, 1e2, 1e3, 1e4, 1e5] if SMALL else list(np.logspace(1, 5, 9))
table = {}
for label, element, distortion in (("full integration", ElementQuadMindlin(), 0.0),
                                   ("MITC4", ElementQuadMITC4(), 0.0),
                                   ("full, distorted", ElementQuadMindlin(), 0.3),
                                   ("MITC4, distorted", ElementQuadMITC4(), 0.3)):
    table[label] = np.array([simply_supported_square(8, r, element, distortion) / reference(r)
                             for r in ratios])

fig, ax = plt.subplots(figsize=(6.5, 4.2), constrained_layout=True)
for (label, values), style in zip(table.items(), ("o-", "s-", "o--", "s--")):
    ax.loglog(ratios, values, style, label=label)
ax.axhline(1.0, color="0.5", lw=0.8)
ax.set_xlabel("a / t")
ax.set_ylabel("w_centre / w_Reissner-Mindlin")
ax.set_title("simply supported square, 8 x 8 bilinear quads")
ax.legend()
fig.savefig(OUT / "07_shear_locking.png", dpi=120, bbox_inches="tight")
plt.show()
for label, values in table.items():
    print(f"{label:18s}", " ".join(f"{v:9.3e}" for v in values))

# %% [markdown]
# The fully integrated element is not "a bit too stiff": its deflection falls like
# $(t/a)^2$, by a factor 100 per decade of $a/t$, on any mesh. MITC4 gives the same
# deflection at every thickness (a little low on this coarse mesh, more so on the
# distorted one; it converges at $O(h^2)$, `tests/test_mitc4_plates.py`).

# %%
full, mitc = table["full integration"], table["MITC4"]
slope = np.polyfit(np.log(ratios[-3:]), np.log(full[-3:]), 1)[0]
print(f"full integration: w ~ (a/t)^{slope:.2f} in the thin limit")
assert -2.1 < slope < -1.9
assert np.ptp(mitc[1:]) < 1e-3 and abs(mitc[-1] - 1) < 0.01

# %% [markdown]
# ## 3. Why: counting the constraints
#
# As $t \to 0$ the penalty forces $\gamma = 0$ wherever the discretisation evaluates it.
# With full integration that is every component at every Gauss point: **8 constraints
# per element** (2 components × 4 points). A large mesh has about one node, hence
# **3 dofs, per element**, so the constraints outnumber the unknowns and the only
# deflection that satisfies all of them is (nearly) none: the mesh locks.
#
# MITC4 evaluates the shear only through its four edge values, and each edge is shared
# by two elements: **2 constraints per element** (4 edges / 2), fewer than the 3 dofs,
# which leaves room for bending. And the constraints it imposes are the right ones: on
# an edge, $g\cdot\nabla w$ of the bilinear $w$ is the difference quotient
# $(w_j - w_i)$ and the tying value is its difference from the edge mean of
# $\theta\cdot g$: for any quadratic $w$ with $\theta = \nabla w$ at the nodes it is
# exactly zero, on any quadrilateral. The fully integrated strain of the same state is
# not:

# %%
x = np.linspace(0.0, 1.0, 5)
mesh = MeshQuad.init_tensor(x, x)
p = mesh.p.copy()
inner = mesh.interior_nodes()
p[:, inner] += 0.05 * np.random.default_rng(1).uniform(-1, 1, (2, inner.size))
mesh = MeshQuad(p, mesh.t)
X, Y = mesh.p
nodal = np.array([0.5 * X**2 + 0.3 * X * Y, X + 0.3 * Y, 0.3 * X])    # w, theta = grad w
for element in (ElementQuadMindlin(), ElementQuadMITC4()):
    basis = Basis(mesh, element, intorder=3)
    dofs = basis.zeros()
    for k, name in enumerate(("w", "w_x", "w_y")):
        dofs[basis.nodal_dofs[k]] = nodal[k]
    field = basis.interpolate(dofs)
    print(f"{type(element).__name__:18s}: max |gamma| of a pure bending state = "
          f"{np.abs(shear(field)).max():.2e} (max |theta| {np.abs(rotation(field)).max():.2f})")

# %% [markdown]
# The bilinear $w$ has only the twist term $xy$ of a quadratic; its gradient cannot
# follow the bilinear $\theta$ of $x^2$ and the pointwise $\gamma$ is of the order of
# $h$. Penalised by $(a/t)^2$, that $O(h)$ error costs more than the bending itself,
# and the solver avoids it by not bending. Sampling at the edge midpoints removes exactly
# that parasitic part.
#
# ## 4. The shear is still there
#
# A cure that simply dropped the shear would lock no more, but it would also miss the
# shear deflection of a thick plate. At $a/t = 10$ the Reissner–Mindlin deflection is
# 5.2 % above Kirchhoff's; MITC4 converges to it:

# %%
cells = (4, 8, 16) if SMALL else (4, 8, 16, 32)
thick = np.array([simply_supported_square(n, 10.0, ElementQuadMITC4()) for n in cells])
errors = thick / reference(10.0) - 1
rate = -np.polyfit(np.log(cells), np.log(np.abs(errors)), 1)[0]
print(f"a/t = 10: w D/(q a^4) = {thick[-1]:.6f} (Reissner-Mindlin {reference(10.0):.6f}, "
      f"Kirchhoff 0.00406235); errors {errors}; rate {rate:.2f}")
assert abs(thick[-1] / 0.00406235 - 1) > 0.04 and 1.8 < rate < 2.2

fig, ax = plt.subplots(figsize=(5, 3.5), constrained_layout=True)
ax.loglog(1.0 / np.array(cells), np.abs(errors), "o-", label="MITC4, a/t = 10")
ax.set_xlabel("h / a")
ax.set_ylabel("|w / w_RM - 1|")
ax.grid(alpha=0.3, which="both")
ax.legend()
fig.savefig(OUT / "07_thick_plate.png", dpi=120, bbox_inches="tight")
plt.show()

# %% [markdown]
# ## Where this is used
#
# `shell_model(mesh, material, shell="mitc4")` builds the whole von Kármán shell on
# these elements (membrane strain with the slope $\theta$, pins and cables through the
# rotations); `LocalOptions(shell="mitc4")` and `skwrinkle local --shell mitc4` run the
# global/local analysis with it, on the paper's own quadrilateral element counts.
# `figures/element_cross_check.py` puts its wrinkles beside the DKT's.
