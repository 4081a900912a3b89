# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 4 — The global/local analysis, step by step
#
# A shell model of a whole membrane a few micrometres thick needs hundreds of thousands
# of elements to resolve its wrinkles, yet the wrinkles sit only in a few corners. Woo &
# Jenkins (2006) therefore split the work in two: a **coarse global membrane** model
# with a wrinkling material law finds *where* the membrane wrinkles, and a **refined
# local shell** model of just that region, driven by the global displacements on its
# boundary, finds *what the wrinkles look like*. Their procedure (paper §II):
#
# 1. global analysis with membrane elements,
# 2. choose the region of interest from the predicted wrinkled region and mesh it finely,
# 3. derive the local boundary conditions from the global solution,
# 4. geometrically nonlinear post-buckling analysis of the local shell.
#
# This tutorial shows how to
#
# 1. run the global analysis and read its wrinkle map (paper Fig. 1a),
# 2. choose the local region from the map: the wrinkled extent plus a margin, laid
#    along global mesh lines,
# 3. split the local boundary $\Gamma$ into taut $\Gamma_T$ and wrinkled $\Gamma_W$
#    parts (paper Fig. 1b),
# 4. transfer $u, v$ to the local boundary nodes with a cubic spline, and compare it
#    with the FE trace of the global field,
# 5. impose LBC1 ($u, v$ given on $\Gamma$, $w = 0$ on $\Gamma_T$ only),
# 6. seed the random geometric imperfection,
# 7. solve the stabilised post-buckling problem and read its energy history,
# 8. plot $w$ over the region and along the line AA'.
#
# Units are mm, N and MPa throughout; deflections are plotted in µm.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import plotting
from skwrinkle.boundaries import (boundary_displacements, local_boundary, region_from_wrinkles,
                                  w_supports)
from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.imperfections import plot_imperfection
from skwrinkle.io import element_means
from skwrinkle.membrane import ELEMENT_CLASS_NAMES, ELEMENT_WRINKLED
from skwrinkle.problems.corner import CornerMembrane, quadrant_of, solve_global

# "small" (the tests' size), "classroom" (the default) or "paper" (the paper's membrane;
# the small and classroom sizes are the same 100 mm classroom membrane)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
PAPER = SIZE == "paper"
# the figures are saved here, relative to the working folder (shown inline in a notebook)
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 0. The problem
#
# The paper's membrane is a 500 mm square, $E = 3.5$ GPa, $\nu = 0.3$, $t = 10$ µm, its
# corners cut by 14 mm edges carrying steel pins, loaded through 49.5 mm Kevlar cables by
# $T_2 = 30$ N at corners 1 and 3 and $T_1 = 22.5$ N at corners 2 and 4.
#
# At the classroom size we scale it to a 100 mm square that a laptop solves in
# seconds. The in-plane problem depends on the load only through the stress level and
# the load ratio, so we keep both:
#
# $$ \frac{T_2}{L\,t} = \frac{30}{500 \cdot 0.01} = \frac{3}{100 \cdot 0.005} = 6\ \text{MPa},
#    \qquad \frac{T_2}{T_1} = \frac43 , $$
#
# with the cable scaled with the side and the cut edge nearly so (3.2 mm instead of 2.8,
# the shortest the 36-cells-a-side global mesh allows). The wrinkles depend on the bending
# stiffness too, i.e. on $t/L$: the classroom membrane ($t/L = 5\cdot10^{-5}$) is 2.5
# times "thicker" than the paper's ($2\cdot10^{-5}$), so its wrinkles are longer and
# fewer and a coarse local mesh already sees them start.

# %%
if not PAPER:
    problem = CornerMembrane.small(thickness=0.005, T1=2.25, T2=3.0, cut_edge=3.2,
                                   cable_length=9.9)
    density = 3          # local elements: each global element split 3 x 3 (then into triangles)
else:
    problem = CornerMembrane()   # the paper's problem on GM1
    density = 3          # LM3 (paper Fig. 3b); a few minutes with scipy, density 2 about one
print(f"side {problem.side} mm, t = {problem.thickness * 1e3:g} µm, T1 = {problem.T1} N, "
      f"T2 = {problem.T2} N, stress level T2/(L t) = "
      f"{problem.T2 / (problem.side * problem.thickness):.2f} MPa")

# %% [markdown]
# ## 1. The global analysis and its wrinkle map
#
# The global model is the total-Lagrangian membrane of Tutorial 1 with the penalty
# wrinkling law, plus the pins (corotational beams) and cables (rods). Newton with load
# stepping solves it; three supports remove the rigid-body motion of the free-floating,
# self-equilibrated membrane, so their reactions must vanish.
#
# Each quadrature point is taut ($\sigma_2 > 0$), wrinkled ($\sigma_2 \le 0 <
# \varepsilon_1$) or slack ($\varepsilon_1 \le 0$); an element is *taut*, *wrinkled* or
# *slack* when all its points agree and *partly wrinkled* otherwise.

# %%
global_result = solve_global(problem)
counts = global_result.model.counts()
print("global model:", counts)
print("support reactions [N]:", {k: f"{v:.1e}" for k, v in global_result.reactions.items()})
print("wrinkled area per corner [mm^2]:",
      {k: round(v, 1) for k, v in global_result.wrinkled_area_by_corner().items()})
print("area by element class [mm^2]:",
      {k: round(v, 1) for k, v in global_result.membrane.area_by_class().items()})

# %% [markdown]
# The wrinkle map (paper Fig. 1a) and the minor principal stress: the wrinkling law
# keeps $\sigma_2$ at (almost) zero wherever the membrane would otherwise carry
# compression. The two T2 corners, 1 and 3, wrinkle most.

# %%
fig, axes = plt.subplots(1, 2, figsize=(12, 5.6), constrained_layout=True)
plotting.wrinkle_map(global_result.membrane, axes[0])
plotting.tension_rays(global_result.membrane, axes[0], every=3)
sigma_2 = element_means(global_result.membrane.basis, global_result.membrane.principal_stress[1])
plotting.element_field(global_result.membrane.mesh, sigma_2, axes[1], cmap="magma",
                       label="minor principal stress $\\sigma_2$ [MPa]", clim=(0.0, 1.0))
axes[1].set_title("$\\sigma_2$ (element means, colour scale clipped at 1 MPa)")
plotting.save_figure(fig, OUT / "04_global_wrinkle_map.png")

# %% [markdown]
# ## 2. Choosing the local region
#
# The paper models the wrinkled T2 corner at the upper right, corner 3. The local
# region is the square patch at that corner that holds every *wrinkled* element of its
# quadrant, grown by a margin (default: a tenth of the side) so that the boundary
# $\Gamma$ lies away from the wrinkles. The patch is made of whole global elements, so
# $\Gamma$ runs along global mesh lines and the global nodes sit on it: the boundary
# data need no interpolation *across* elements.
#
# How far is far enough? The membrane has no bending stiffness, so near the free edges
# its u, v on $\Gamma$ differ from a shell's by about a micrometre at the paper's
# scale, and the wrinkle heights feel it. At the paper's size, LM5 on the default
# 173.6 mm patch comes out 12.8 % taller than the conventional shell CM5, on a 208 mm
# patch 6.7 %, on a 243 mm patch 3.7 % (figures/README.md). `LocalOptions(size=...)`
# sets the patch.

# %%
membrane = global_result.membrane
centres = membrane.mesh.p[:, membrane.mesh.t].mean(axis=1)
in_quadrant_3 = quadrant_of(centres, problem.side) == 3
wrinkled_here = (membrane.element_class == ELEMENT_WRINKLED) & in_quadrant_3
corner_xy = np.array([problem.side, problem.side])
vertices = membrane.mesh.p[:, membrane.mesh.t[:, wrinkled_here]].reshape(2, -1)
wrinkled_extent = np.max(np.abs(vertices - corner_xy[:, None]).max(axis=0))
region = region_from_wrinkles(global_result, corner=3)
print(f"{wrinkled_here.sum()} wrinkled elements at corner 3, reaching {wrinkled_extent:.1f} mm "
      f"from the corner; margin {0.1 * problem.side:g} mm")
print(f"local region: a {region.size:.2f} mm patch of {len(region.elements)} global elements")

# %% [markdown]
# ## 3. Splitting Γ into Γ_T and Γ_W
#
# The region is refined `density` times (every global quadrilateral into
# `density` × `density` cells, each into two triangles for the DKT shell). Every facet of
# $\Gamma$ belongs to one global element: if that element is taut the facet is on
# $\Gamma_T$, otherwise (partly wrinkled, wrinkled, slack) on $\Gamma_W$. Runs of equal
# kind become named facet sets `taut_1`, `wrinkled_1`, ... of the local mesh, measured
# by the arc length $s$ along $\Gamma$ from its end on the x-edge.

# %%
boundary = local_boundary(region, membrane.element_class, density)
print(f"Gamma: {boundary.length:.1f} mm, {boundary.chain.size} local nodes, "
      f"{np.count_nonzero(boundary.chain < len(boundary.base_nodes))} of them global nodes")
for name, kind, s0, s1 in boundary.segments:
    print(f"  {name:12s} {kind:9s} s = {s0:7.2f} .. {s1:7.2f} mm")

# %% [markdown]
# The picture of paper Fig. 1b: the global map near the corner, $\Gamma_T$ in blue,
# $\Gamma_W$ in red, and the line AA' across the middle of the region, perpendicular to
# the corner's diagonal, along which the wrinkles are compared.

# %%
aa_line = region.aa_line()
fig, ax = plt.subplots(figsize=(6.5, 6.5), constrained_layout=True)
plotting.local_boundaries(membrane, boundary, ax, line=aa_line)
plotting.save_figure(fig, OUT / "04_local_boundaries.png")

# %% [markdown]
# ## 4. u, v on Γ: the cubic-spline transfer
#
# The local mesh has many more nodes on $\Gamma$ than the global one. Along each
# straight piece of $\Gamma$ (between its corners) the global nodal displacements
# $(s_k, u_k)$ are interpolated by a cubic spline
#
# $$ u(s) = a_k + b_k (s - s_k) + c_k (s - s_k)^2 + d_k (s - s_k)^3, \quad s_k \le s \le s_{k+1}, $$
#
# twice continuously differentiable and exact at the global nodes (the paper's choice).
# The FE alternative is the trace of the global field itself, linear between global
# nodes for Q1 elements: continuous, but with kinks at every global node.

# %%
uv_spline = boundary_displacements(boundary, membrane.displacement, "spline")
uv_fe = boundary_displacements(boundary, membrane.displacement, "fe")
on_global = boundary.chain < len(boundary.base_nodes)
uv_global_nodes = membrane.displacement[:, boundary.base_nodes[boundary.chain[on_global]]]
spline_error_at_nodes = np.abs(uv_spline[:, on_global] - uv_global_nodes).max()
print(f"spline - global value at the global nodes: {spline_error_at_nodes:.1e} mm")
print(f"max |spline - FE trace| between them: {np.abs(uv_spline - uv_fe).max() * 1e3:.3f} µm "
      f"(the displacements are {np.abs(uv_fe).max():.3f} mm)")

# %%
fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, constrained_layout=True)
for k, name in enumerate(("u", "v")):
    axes[k].plot(boundary.s, uv_fe[k], "-", color="0.6", lw=2, label="FE trace (linear)")
    axes[k].plot(boundary.s, uv_spline[k], "-", color="C0", lw=1, label="cubic spline")
    axes[k].plot(boundary.s[on_global], uv_global_nodes[k], "ko", ms=3, label="global nodes")
    axes[k].set_ylabel(f"{name} on $\\Gamma$ [mm]")
for c in range(2):
    axes[2].plot(boundary.s, (uv_spline[c] - uv_fe[c]) * 1e3, label=f"{'uv'[c]}: spline - FE")
for ax in axes:
    for _, kind, s0, _ in boundary.segments[1:]:
        ax.axvline(s0, color="k", lw=0.5, ls=":")
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=8)
axes[2].legend(fontsize=8)
axes[2].set_ylabel("difference [µm]")
axes[2].set_xlabel("s along $\\Gamma$ [mm] (dotted: $\\Gamma_T$ / $\\Gamma_W$ changes)")
plotting.save_figure(fig, OUT / "04_spline_transfer.png")

# %% [markdown]
# ## 5. LBC1: what is fixed on Γ
#
# The membrane has no out-of-plane unknowns to hand over, so the paper argues:
# a taut boundary stays flat, a wrinkled one may wrinkle. **LBC1**:
#
# * $u, v$ from the spline on all of $\Gamma = \Gamma_T \cup \Gamma_W$,
# * $w = 0$ on $\Gamma_T$, $w$ free on $\Gamma_W$,
# * all rotations free (the paper found them unimportant for thin membranes).
#
# The local model also carries the corner's pin (a 3-D beam), its cable (a rod with
# $w = 0$ at the tip) and the tip load $T_2$. Tutorial 6 compares LBC1 with LBC2 and
# LBC3.

# %%
w_fixed = {lbc: w_supports(boundary, lbc) for lbc in ("LBC1", "LBC2", "LBC3")}
print({lbc: f"w = 0 at {nodes.size} of {boundary.chain.size} nodes of Gamma"
       for lbc, nodes in w_fixed.items()})

options = LocalOptions(density=density, lbc="LBC1", imperfection=1e-4 if PAPER else 1e-2, seed=0)
model = local_model(global_result, options, boundary=boundary)
print("local model:", model.parts.counts())

# %%
mesh = boundary.mesh
fig, ax = plt.subplots(figsize=(6.5, 6.5), constrained_layout=True)
ax.triplot(mesh.p[0], mesh.p[1], mesh.t.T, color="0.8", lw=0.4)
ax.plot(*mesh.p[:, boundary.chain], ".", color="C0", ms=4, label="u, v prescribed (spline)")
ax.plot(*mesh.p[:, w_fixed["LBC1"]], "s", mfc="none", color="C3", ms=6,
        label="w = 0 (LBC1: on $\\Gamma_T$)")
pin = mesh.p[:, np.unique(mesh.facets[:, mesh.boundaries["cut3"]])]
ax.plot(*pin, "k-", lw=3, label="steel pin")
ax.set_aspect("equal")
ax.set_xlabel("x [mm]")
ax.set_ylabel("y [mm]")
ax.legend(loc="lower left", fontsize=8)
ax.set_title(f"local mesh: {mesh.nelements} DKT triangles")
plotting.save_figure(fig, OUT / "04_lbc1.png")

# %% [markdown]
# ## 6. The random imperfection
#
# A perfectly flat shell under in-plane load has a flat equilibrium for any load; it
# stays on it unless something breaks the symmetry. Following the paper (after Tessler
# et al.), the stress-free initial shape $w_0$ gets random heights at the interior
# nodes,
#
# $$ w_0(x_i) \sim \mathcal U[-a, a], \qquad a = 10^{-4}\, t \ (0.01\ \%\ \text{of } t), $$
#
# from a seeded `numpy.random.Generator` (the same seed gives the same field), with the
# slopes of the faceted surface through them. At $t = 10$ µm that is one nanometre.
#
# At the classroom size we seed 1 % of $t$ instead (50 nm). Past the bifurcation the wrinkles
# do not depend on the amplitude — Assignment 5 measures that — but a larger seed makes
# the loss of stability less abrupt, and the stabilised solver needs a third of the
# increments.

# %%
w0 = model.shell.w0
amplitude = options.imperfection * problem.thickness
print(f"imperfection: max |w0| = {np.abs(w0[0]).max() * 1e6:.2f} nm (a = {amplitude * 1e6:.2f} nm)")
fig, ax = plt.subplots(figsize=(6.5, 5.5), constrained_layout=True)
plot_imperfection(mesh, w0, ax, unit=1e-6, label="$w_0$ [nm]")
ax.set_title(f"random imperfection, seed {options.seed}")
plotting.save_figure(fig, OUT / "04_imperfection.png")

# %% [markdown]
# ## 7. The stabilised post-buckling solution
#
# The local shell (von Kármán strains, DKT bending) is loaded in increments of the load
# factor $\lambda$: the boundary displacements and the tip load grow together. Where the
# flat state loses stability, plain Newton would jump or stall, so viscous forces are
# added as in ABAQUS `*STATIC, STABILIZE`:
#
# $$ r(x) + \frac{c}{\Delta\tau} M^* (x - x_n) = 0, \qquad
#    c = \eta\,\frac{\Delta E_1 \Delta\tau_1}{\Delta x_1^T M^* \Delta x_1}, \quad \eta = 2\cdot 10^{-4}, $$
#
# with $M^*$ a lumped unit-density mass. The dissipated (stabilisation) energy
# $E_s = \sum (c/\Delta\tau) \Delta x^T M^* \Delta x$ must stay small against the strain
# energy $E$ (here: $E_s/E < 0.05$, else $c$ is reduced). At the final load the
# damping is released, $c \to 0$, to a true static equilibrium, whose stability is
# checked with the lowest eigenvalues of the tangent.

# %%
result = solve_local(model)
path = result.path
print(path.format_table())

# %% [markdown]
# The energy history: the strain energy grows with the load; the stabilisation energy
# must stay a small fraction of it, otherwise the viscous forces, not the shell, would
# be carrying the load.

# %%
steps = np.arange(1, path.load_factors.size + 1)
fig, axes = plt.subplots(1, 2, figsize=(12, 4), constrained_layout=True)
axes[0].semilogy(steps, path.strain_energy, "o-", ms=3, label="strain energy $E$")
positive_stabilisation = np.where(path.stabilisation_energy > 0, path.stabilisation_energy, np.nan)
axes[0].semilogy(steps, positive_stabilisation, "s-", ms=3, label="stabilisation energy $E_s$")
axes[0].set_xlabel("accepted increment")
axes[0].set_ylabel("energy [N mm]")
twin = axes[0].twinx()
twin.plot(steps, path.load_factors, "k:", label="load factor")
twin.set_ylabel("load factor $\\lambda$")
axes[0].legend(loc="lower right")
axes[1].semilogy(steps, path.energy_ratio, "o-", ms=3, label="$E_s/E$")
axes[1].axhline(0.05, color="C3", ls="--", label="tolerance 0.05")
axes[1].set_xlabel("accepted increment")
axes[1].set_ylabel("$E_s / E$")
axes[1].legend()
for ax in axes:
    ax.grid(alpha=0.3)
plotting.save_figure(fig, OUT / "04_energy_history.png")
print(f"largest E_s/E = {np.nanmax(path.energy_ratio):.2e}; final state: {path.stability}")

# %% [markdown]
# Read the stability line by its numbers. The check calls a state unstable when the
# lowest tangent eigenvalue is below $10^{-12}$ times the median diagonal entry
# $|K_{ii}|$ of the tangent on the free dofs (a typical dof's stiffness); a wrinkled
# membrane can be soft enough to be flagged (with an `UnstableEquilibriumWarning`)
# although all its eigenvalues are positive and the count of negative ones is 0.

# %% [markdown]
# ## 8. The wrinkles
#
# The contour of the total deflection $w_0 + w$ over the local region, and $w$ along AA'
# with its lobes (a lobe: a run of one sign whose peak exceeds 10 % of the largest
# $|w|$; the wavelength is twice the mean distance between neighbouring peaks).

# %%
metrics = result.metrics()
fig, axes = plt.subplots(1, 2, figsize=(13, 5), constrained_layout=True,
                         gridspec_kw={"width_ratios": [1, 1.3]})
fig.get_layout_engine().set(wspace=0.08)
plotting.deflection_contour(mesh, result.w, axes[0])
axes[0].plot(*aa_line.points[:, [0, -1]], "k--", lw=1)
axes[0].annotate("A", aa_line.start, textcoords="offset points", xytext=(-12, 2))
axes[0].annotate("A'", aa_line.end, textcoords="offset points", xytext=(3, -12))
axes[0].set_title(f"w over the local region (density {density})")
plotting.profile(result.line.s, result.w_line, axes[1])
peak_w = np.interp(metrics.peaks, result.line.s, result.w_line)
axes[1].plot(metrics.peaks, peak_w * 1e3, "kv", ms=5, label="lobe peaks")
axes[1].legend()
axes[1].set_title(f"w along AA': {metrics.count} lobes, "
                  f"max |w| = {metrics.max_height * 1e3:.2f} µm")
plotting.save_figure(fig, OUT / "04_wrinkles.png")

summary = result.summary()
print({k: summary[k] for k in ("max_wrinkle_height_um", "max_wrinkle_height_AA_um", "wrinkle_count_AA",
                               "wavelength_AA_mm", "w_range_um", "wall_time_s")})

# %% [markdown]
# Two things to notice. The largest deflections sit at the two ends of AA', where
# $\Gamma_W$ meets the free membrane edges: there $w$ is free on both. The corner
# wrinkles fan out from the pin across the middle of AA'. Whether this mesh resolves
# them is the question of Tutorial 5 (at the classroom size: not yet).
#
# ## 9. Checks
#
# The spline reproduces the global nodal displacements, LBC1 holds $w = 0$ on
# $\Gamma_T$, the final state is a static equilibrium, and the deflection is a
# wrinkle, not the imperfection: hundreds of times larger than $a$.

# %%
dofs = model.shell.dofs
w_on_taut = result.x[dofs.w[w_fixed["LBC1"]]]
print(f"|w| on Gamma_T: {np.abs(w_on_taut).max():.1e} mm; residual {path.residual:.1e}; "
      f"max |w| / a = {np.abs(result.w).max() / amplitude:.0f}")
assert max(abs(r) for r in global_result.reactions.values()) < 1e-8
assert spline_error_at_nodes < 1e-10
assert np.abs(w_on_taut).max() == 0.0
assert path.load_factors[-1] == 1.0
assert np.abs(result.w).max() > 100 * amplitude

# %% [markdown]
# ## 10. Two-way: letting the local shell correct the global membrane
#
# The transfer above is **one-way**: the membrane's $u, v$ drive the shell, and nothing
# comes back. But the two models are not the same material on the region: the
# membrane has no bending stiffness and its wrinkling law is a smeared, tension-field
# picture of what the shell resolves as waves. The shell, held on $\Gamma$, pushes and
# pulls there with forces the membrane's own elements inside the region never exert,
# and the membrane outside never feels them. Near the free edges this leaves the
# paper's membrane a micrometre or so off the shell on $\Gamma$, and the wrinkle
# height, which goes with the square root of the shortening $\Gamma$ leaves to the
# wrinkles, feels a micrometre (figures/README.md, *Global/local against
# conventional*).
#
# Two ways to close the gap, both built on the transfer written as a matrix,
# $u_L = T\,u_G$ on $\Gamma$ (so that forces go back as $T^T r$ with the same work):
#
# * the **mixed model**: the shell inside the region, the membrane outside, the
#   shell's $\Gamma$ nodes tied to the membrane's by $T$, one nonlinear system;
# * the **iteration** of Gendre et al. (2009), which leaves both models as they are:
#   solve the membrane with a correction load $\lambda$ on $\Gamma$, drive the shell
#   with the new $u, v$, and correct $\lambda$ by the mismatch of forces on $\Gamma$,
#
# $$ R = r_C(u_G) - \lambda - T^T r_L, \qquad \lambda \leftarrow \lambda + \omega R, $$
#
# $r_L$ the forces that hold the shell on $\Gamma$, $r_C$ those of the membrane's own
# elements inside the region, $\omega$ Aitken's relaxation. $R$ is the out-of-balance
# of the mixed model, so the iteration converges to it. Its first iterate is the
# one-way analysis of the steps above. Each later re-solve carries the shell from its
# last state to the new $u, v$ on $\Gamma$ by the stabilised load stepping of step 7,
# with the change of $\Gamma$ as its pseudo time and the one-way run's damping
# (`skwrinkle.globallocal.continuation`): a post-buckled shell driven by plain Newton
# through a large change can wander off to another, even unstable, equilibrium.

# %%
from skwrinkle.globallocal import (CouplingOptions, ShellLocal, iterative_coupling,  # noqa: E402
                                   mixed_model, print_coupling_progress)
from skwrinkle.solvers import newton  # noqa: E402

TOLERANCE = 1e-8 if PAPER else 1e-6      # of the force on Gamma
two_way = iterative_coupling(global_result, ShellLocal(model, solved=result),
                             CouplingOptions(tolerance=TOLERANCE), transfer=options.transfer,
                             progress=print_coupling_progress)
one_way_height, two_way_height = np.abs(result.w).max(), np.abs(two_way.local.w).max()
gamma_shift = np.abs(two_way.gamma_displacement - model.gamma_displacement).max()
print(f"{two_way.iterations} iterations; Gamma moved {gamma_shift * 1e3:.3f} µm from one-way")
print(f"max |w|: one-way {one_way_height * 1e3:.2f} µm, two-way {two_way_height * 1e3:.2f} µm")

# %% [markdown]
# The mismatch falls by about the same factor every iteration (a straight line on a
# log scale: linear convergence, the ratio set by how differently the shell and the
# membrane's own elements answer a change on $\Gamma$); the wrinkles along AA' move
# from the one-way shape to the two-way one.

# %%
mismatch = np.array([step.mismatch for step in two_way.history])
ratio = np.exp(np.polyfit(np.arange(mismatch.size), np.log(mismatch), 1)[0])
fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
axes[0].semilogy(np.arange(1, mismatch.size + 1), mismatch, "o-")
axes[0].axhline(TOLERANCE, color="k", ls=":", lw=1, label="tolerance")
axes[0].set_xlabel("coupling iteration")
axes[0].set_ylabel("mismatch |R| / force on $\\Gamma$")
axes[0].set_title(f"two-way iteration: about {ratio:.2f} per iteration")
axes[0].legend()
axes[0].grid(alpha=0.3, which="both")
plotting.profile(result.line.s, result.w_line, axes[1], label="one-way")
plotting.profile(two_way.local.line.s, two_way.local.w_line, axes[1], label="two-way", ls="--")
axes[1].set_title("w along AA'")
plotting.save_figure(fig, OUT / "04_two_way.png")

# %% [markdown]
# The fixed point is the mixed model: put the converged membrane (outside the region)
# and shell (inside) into the mixed model's unknowns and its out-of-balance force is
# already at the iteration's tolerance; Newton on the mixed model from there hardly
# moves $\Gamma$. (Solving the mixed model from scratch, `solve_mixed`, takes as long
# as the local model; tests/test_coupling.py does it.)
#
# One caution. A post-buckled shell can rest in more than one stable state for the
# same $\Gamma$ (more or fewer, taller or flatter waves), and which one it reaches
# depends on the path: the iteration walks from the one-way state, the mixed model
# from the flat sheet. On a coarse local mesh the two can agree on $\Gamma$ and still
# differ in height (Assignment 8 asks why); the first relaxation is kept small for the
# same reason, so that the shell is not driven far past its state and onto another
# branch.

# %%
mixed = mixed_model(global_result, options, model)
y = mixed.state_of(global_result.model, two_way.global_x, two_way.local_x)
force_scale = np.linalg.norm(mixed.system.external)
residual = mixed.system.residual_norm(y) / force_scale
polished = newton(mixed.system, y, 1.0, rtol=1e-10)
moved = np.abs(mixed.gamma_displacement(polished.x) - two_way.gamma_displacement).max()
print(f"mixed model at the iterate: residual {residual:.1e} of its load; Newton moves Gamma "
      f"by {moved * 1e3:.1e} µm more")
assert mismatch[-1] <= TOLERANCE and ratio < 1 and polished.converged
assert moved < 1e-3 * gamma_shift
