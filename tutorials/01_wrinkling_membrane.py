# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 1 — The wrinkling membrane
#
# A membrane a few micrometres thick cannot carry compression: the moment a principal
# stress would turn negative it buckles into fine wrinkles. A coarse membrane model does
# not resolve those wrinkles; instead its *material law* is modified so that it carries
# no (or almost no) compression, and each point reports whether it is **taut**,
# **wrinkled** or **slack**.
#
# This tutorial shows how to
#
# 1. evaluate the penalty-parameter wrinkling law at a point and see its limits,
# 2. build the geometrically nonlinear membrane on a scikit-fem mesh,
# 3. solve it with Newton's method and load stepping,
# 4. check the result against a closed form: the wrinkled radius of a Lamé annulus.
#
# Units are mm, N and MPa throughout.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import plotting
from skwrinkle.materials import STATE_NAMES, Wrinkling, plane_stress, wrinkle_state

# "small" (the tests' size), "classroom" (the default) or "paper" (this tutorial has no paper
# problem: 'paper' is the classroom size)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
SMALL = SIZE == "small"
# the figures are saved here, relative to the working folder (shown inline in a notebook)
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. Plane stress and the wrinkling criterion
#
# The membrane is isotropic and linear elastic in plane stress. With Voigt vectors
# $\varepsilon = (\varepsilon_{xx}, \varepsilon_{yy}, \gamma_{xy})$ (engineering shear)
#
# $$ \sigma = D\,\varepsilon, \qquad D = \frac{E}{1-\nu^2}
#    \begin{bmatrix} 1 & \nu & 0 \\ \nu & 1 & 0 \\ 0 & 0 & \tfrac{1-\nu}{2} \end{bmatrix}. $$
#
# The *trial* stress $\sigma^{tr} = D\varepsilon$ has principal values
# $\sigma_1 \ge \sigma_2$; the strain has $\varepsilon_1 \ge \varepsilon_2$. The mixed
# criterion of the paper decides the state:
#
# | state | condition |
# |---|---|
# | taut | $\sigma_2 > 0$ |
# | wrinkled | $\sigma_2 \le 0$ and $\varepsilon_1 > 0$ |
# | slack | $\varepsilon_1 \le 0$ |

# %%
material = Wrinkling(E=3500.0, nu=0.3, t=0.01, P=1e-3)   # Kapton-like, 10 um
print(plane_stress(material.E, material.nu))

strains = np.array([[2e-3, 1e-3, 0.0],      # biaxial stretch
                    [1e-3, -5e-4, 0.0],     # stretch with extra lateral contraction
                    [0.0, 0.0, 2e-3],       # pure shear
                    [-1e-3, -1e-3, 0.0]]).T  # biaxial compression
response = wrinkle_state(material, strains)
for k in range(strains.shape[1]):
    print(f"strain {strains[:, k]} -> {STATE_NAMES[response.state[k]]:9s}"
          f" stress {np.round(response.stress[:, k], 4)} MPa")

# %% [markdown]
# ## 2. The penalty-parameter modified stiffness
#
# At a wrinkled point, in the principal frame (1 = tension direction), the compliance of
# the compressed direction is divided by the penalty parameter $P \ll 1$:
#
# $$ S^*_{11} = \frac1E,\quad S^*_{12} = -\frac{\nu}{E},\quad S^*_{22} = \frac{1}{PE},
#    \quad S^*_{66} = \frac{1}{PG}, \qquad D^* = (S^*)^{-1}. $$
#
# As $P \to 0$ this gives $\sigma_1 = E\varepsilon_1$ and $\sigma_2 \to 0$:
# tension-field theory with free lateral contraction. Slack points get $P D$.
# The stress is rotated back to the global axes with the strain rotation $T$,
# $\sigma = T^T D^* T \varepsilon$.
#
# Pure shear is the classic check: a taut membrane carries $N_{xy} = G t g$, a wrinkled
# one only $E t g / 4$ (a 45° tension field).

# %%
g = 2e-3
for P in (1e-1, 1e-2, 1e-3, 1e-4):
    r = wrinkle_state(Wrinkling(3500.0, 0.3, 0.01, P), np.array([[0.0], [0.0], [g]]))
    print(f"P = {P:7.0e}: N_xy / (E t g / 4) = {0.01 * r.stress[2, 0] / (3500 * 0.01 * g / 4):.5f}")

# %% [markdown]
# ## 3. The geometrically nonlinear membrane
#
# Total Lagrangian kinematics on the flat reference configuration:
#
# $$ F = I + \nabla u, \qquad E = \tfrac12(F^TF - I), $$
#
# with the 2nd Piola–Kirchhoff stress $S(E)$ from the wrinkling law. The internal
# virtual work and its linearisation (material plus geometric stiffness) are
#
# $$ \delta W = \int t\,(FS) : \nabla\delta u \; dA, \qquad
#    \Delta\delta W = \int t\,\delta E : \mathbb D : \Delta E\,dA
#    + \int t\, S : (\nabla \delta u^T \nabla \Delta u)\, dA . $$
#
# In skwrinkle these are two small scikit-fem forms, `membrane_residual` and
# `membrane_tangent`; the material is evaluated **once per Newton iteration** at the
# quadrature points and handed to the forms as arrays.

# %%
import inspect

from skwrinkle.membrane import membrane_residual, membrane_tangent

print(inspect.getsource(membrane_tangent.form))

# %% [markdown]
# ## 4. The Lamé annulus
#
# An annulus $R_{in} < r < R_{out}$ is pulled by radial edge tensions $T_{in}$ (at the
# hole) and $T_{out}$. The elastic hoop stress at the hole becomes compressive once
# $T_{in}/T_{out} \ge 2R_{out}^2/(R_{out}^2 + R_{in}^2)$. Beyond that, tension-field
# theory gives a wrinkled ring $R_{in} < r < L$ with radial tension rays,
# $\sigma_{\theta\theta} = 0$, $r N_{rr} = T_{in}R_{in}$, and
#
# $$ L = \frac{R_{out}^2}{T_{in} R_{in}}\left[T_{out} - \sqrt{T_{out}^2 -
#        T_{in}^2 R_{in}^2/R_{out}^2}\right]. $$
#
# A quarter annulus with symmetry conditions is solved with Newton's method; the
# convergence table shows the quadratic convergence that the consistent tangent of the
# wrinkling law gives.

# %%
from skwrinkle.problems.annulus import LameAnnulus, wrinkled_radius
from skwrinkle.solvers import newton

divisions = 12 if SMALL else 40
problem = LameAnnulus(R_in=1.0, R_out=5.0, T_in=4.0, T_out=1.0, radial_divisions=divisions)
model = problem.model()                      # mesh + basis + material
system = problem.system(model)               # edge tensions and symmetry supports
solution = newton(system, np.zeros(model.ndofs), 1.0, rtol=1e-12)
for k, r in enumerate(solution.residuals):
    print(f"Newton iteration {k}: |r| = {r:.3e}")
result = model.result(solution.x)            # strain, stress, state per quadrature point
print(f"onset ratio {problem.onset_ratio:.4f}, exact L = {problem.wrinkled_radius_exact:.4f}, "
      f"from the state map {wrinkled_radius(result, problem.R_in):.4f} "
      f"(mesh size {problem.mesh_size:.3f})")

# %% [markdown]
# The wrinkle-state map with the tension rays, and the analytic wrinkled radius $L$
# drawn as a dashed circle:

# %%
fig, ax = plt.subplots(figsize=(6, 6), constrained_layout=True)
plotting.wrinkle_map(result, ax)
plotting.tension_rays(result, ax, every=2)
phi = np.linspace(0, np.pi / 2, 100)
L = problem.wrinkled_radius_exact
ax.plot(L * np.cos(phi), L * np.sin(phi), "k--", lw=1.5, label=f"tension-field L = {L:.3f}")
ax.legend(loc="upper right")
plotting.save_figure(fig, OUT / "01_annulus_wrinkle_map.png")
plt.show()

# %% [markdown]
# ## 5. The wrinkled radius against the closed form
#
# Sweeping the load ratio shows the state map following tension-field theory from the
# onset ratio up to the largest admissible ratio $T_{in}R_{in} = T_{out}R_{out}$.

# %%
ratios = np.linspace(2.2, 4.8, 4 if SMALL else 10)
measured, exact = [], []
for tau in ratios:
    p = LameAnnulus(T_in=tau, T_out=1.0, radial_divisions=divisions)
    res, _ = p.solve(increment=1.0)
    measured.append(wrinkled_radius(res, p.R_in))
    exact.append(p.wrinkled_radius_exact)
fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
tau = np.linspace(problem.onset_ratio, 5.0, 200)
ax.plot(tau, [LameAnnulus(T_in=t).wrinkled_radius_exact for t in tau], "k-", label="tension-field theory")
ax.errorbar(ratios, measured, yerr=problem.mesh_size, fmt="o", capsize=3, label="state map (± mesh size)")
ax.set_xlabel("$T_{in}/T_{out}$")
ax.set_ylabel("wrinkled radius $L$")
ax.legend()
plotting.save_figure(fig, OUT / "01_annulus_radius_sweep.png")
error = np.abs(np.array(measured) - np.array(exact)).max()
print(f"largest error in L: {error:.4f} (mesh size {problem.mesh_size:.3f})")
assert error < problem.mesh_size
