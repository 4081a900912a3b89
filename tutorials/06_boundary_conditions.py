# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 6 — The local boundary conditions LBC1, LBC2, LBC3
#
# The global membrane hands the local shell only in-plane displacements. What to do
# with the out-of-plane deflection $w$ on the local boundary $\Gamma$ is a modelling
# choice, and the paper (§IV.C, Figs. 8–12) tries three:
#
# | | $u, v$ on $\Gamma$ | $w$ on $\Gamma$ | rotations |
# |---|---|---|---|
# | **LBC1** | from the global solution (spline) | $0$ on $\Gamma_T$, free on $\Gamma_W$ | free |
# | **LBC2** | from the global solution | $0$ only on a short $\Gamma_1$ near the middle of $\Gamma$ | free |
# | **LBC3** | from the global solution | $0$ on all of $\Gamma$ | free |
#
# LBC2 constrains less than LBC1 (with $w = 0$ at the cable tip, just enough to hold the
# region against rigid out-of-plane motion), LBC3 more. The paper found the wrinkles "almost indistinguishable" and
# concluded that prescribing $w$ on $\Gamma$ does not matter much — *as long as the
# local region includes the wrinkled region, so that $\Gamma$ is reasonably away from
# it*.
#
# This tutorial shows how to
#
# 1. see exactly which nodes each LBC holds,
# 2. run the three cases as a study with `skwrinkle.studies` (cached on disk),
# 3. compare the contours and the profiles along AA',
# 4. measure the differences, and test the paper's condition: how large is $w$ on
#    $\Gamma$ when it is left free?
#
# Units are mm, N and MPa; deflections in µm.

# %%
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import plotting
from skwrinkle.boundaries import LBCS, local_boundary, region_from_wrinkles, w_supports
from skwrinkle.globallocal import LocalOptions
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.studies import boundary_condition_study, plot_profiles, run_study

# "small" (the tests' size), "classroom" (the default) or "paper" (the paper's membrane;
# the small and classroom sizes are the same 100 mm classroom membrane)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
PAPER = SIZE == "paper"
# the figures are saved here, relative to the working folder (shown inline in a notebook)
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)
CACHE = OUT / "cache"

# %% [markdown]
# ## 1. The problem and what each LBC fixes
#
# The classroom membrane of Tutorial 4 on LM2 at the classroom size (with a 1 % imperfection
# for speed, as in Tutorial 5), the paper's 10 µm membrane on LM3 with its 0.01 %
# imperfection at the paper size. The global solution and the local region are the same for
# the three cases; the cheap part — region, $\Gamma_T$/$\Gamma_W$ split and the
# constrained nodes — is computed here to draw them.

# %%
if not PAPER:
    problem = CornerMembrane.small(thickness=0.005, T1=2.25, T2=3.0, cut_edge=3.2,
                                   cable_length=9.9)
    density = 2
else:
    problem = CornerMembrane()
    density = 3
options = LocalOptions(density=density, imperfection=1e-4 if PAPER else 1e-2, seed=0)

global_result = solve_global(problem)
region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
boundary = local_boundary(region, global_result.membrane.element_class, density)
w_fixed = {lbc: w_supports(boundary, lbc) for lbc in LBCS}
for name, kind, s0, s1 in boundary.segments:
    print(f"{name:12s} {kind:9s} s = {s0:6.2f} .. {s1:6.2f} mm")
print({lbc: f"w = 0 at {nodes.size} of {boundary.chain.size} nodes of Gamma"
       for lbc, nodes in w_fixed.items()})

# %%
mesh = boundary.mesh
fig, axes = plt.subplots(1, 3, figsize=(15, 5), constrained_layout=True)
for ax, lbc in zip(axes, LBCS):
    ax.triplot(mesh.p[0], mesh.p[1], mesh.t.T, color="0.85", lw=0.3)
    for kind, colour in (("taut", "#1f4e9e"), ("wrinkled", "#b2182b")):
        facets = mesh.facets[:, mesh.boundaries[kind]]
        for a, b in facets.T:
            ax.plot(*mesh.p[:, [a, b]], color=colour, lw=2.5)
    ax.plot(*mesh.p[:, w_fixed[lbc]], "ks", mfc="none", ms=6, label="w = 0")
    ax.set_aspect("equal")
    ax.set_title(f"{lbc}: w = 0 at {w_fixed[lbc].size} nodes (blue $\\Gamma_T$, red $\\Gamma_W$)",
                 fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
plotting.save_figure(fig, OUT / "06_lbc_constraints.png")
plt.show()

# %% [markdown]
# ## 2. The three local analyses
#
# `boundary_condition_study` makes one case per LBC with everything else equal (same
# global mesh, region, density, imperfection and seed); `run_study` solves those not yet
# in the cache on a pool of processes.

# %%
cases = boundary_condition_study(problem, density=density, options=options)
results = run_study(cases, cache=CACHE)
by_lbc = {r.case.options.lbc: r for r in results}

# %% [markdown]
# ## 3. Contours (paper Figs. 9–10) and profiles along AA' (Fig. 11)
#
# One colour scale for the three, so that equal colours mean equal $w$.

# %%
top = max(np.abs(r.w).max() for r in results) * 1e3
fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
for ax, r in zip(axes, results):
    image = ax.tripcolor(r.points[0], r.points[1], r.triangles[:3].T, r.w * 1e3,
                         shading="gouraud", cmap="RdBu_r", vmin=-top, vmax=top)
    ax.set_aspect("equal")
    ax.set_title(f"{r.case.label}: max |w| = {r.max_height_um:.2f} µm")
fig.colorbar(image, ax=axes.tolist(), label="w [µm]", shrink=0.85)
plotting.save_figure(fig, OUT / "06_contours.png")
plt.show()

# %% [markdown]
# Along AA', whole and zoomed on its second quarter as in the paper's Fig. 11 (away
# from the end A on the free edge).

# %%
length = results[0].s[-1]
fig, axes = plt.subplots(1, 2, figsize=(13, 4.2), constrained_layout=True)
plot_profiles(results, axes[0])
axes[0].set_title("w along AA'")
plot_profiles(results, axes[1])
second_quarter = (results[0].s >= 0.25 * length) & (results[0].s <= 0.5 * length)
band = max(np.abs(r.w_line[second_quarter]).max() for r in results) * 1e3
axes[1].set_xlim(0.25 * length, 0.5 * length)
axes[1].set_ylim(-1.2 * band, 1.2 * band)
axes[1].set_title("second quarter of AA'")
plotting.save_figure(fig, OUT / "06_profiles.png")
plt.show()

# %% [markdown]
# ## 4. How different are they?
#
# For each LBC the wrinkle height over the region and over the middle 60 % of AA', and
# the relative difference of its profile from LBC1's,
# $\min_\pm\|w - (\pm w_{LBC1})\|_2 / \|w_{LBC1}\|_2$ (a mirrored pattern is as good as
# the original), on all of AA' and on its second quarter.

# %%
middle = np.abs(results[0].s - 0.5 * length) <= 0.3 * length


def profile_difference(w, reference, where):
    return min(np.linalg.norm(w[where] - sign * reference[where]) for sign in (1, -1)) \
        / np.linalg.norm(reference[where])


reference = by_lbc["LBC1"].w_line
print("LBC   max|w| [µm]  middle of AA' [µm]  diff. on AA'  diff. on 2nd quarter")
for lbc, r in by_lbc.items():
    print(f"{lbc}  {r.max_height_um:11.2f}  {np.abs(r.w_line[middle]).max() * 1e3:18.2f}"
          f"  {profile_difference(r.w_line, reference, slice(None)):12.2f}"
          f"  {profile_difference(r.w_line, reference, second_quarter):20.2f}")

# %% [markdown]
# ## 5. The paper's condition: is Γ away from the wrinkles?
#
# The argument behind the paper's conclusion: if the wrinkles die out before they reach
# $\Gamma$, then $w \approx 0$ there anyway, and fixing it (LBC3) or not (LBC2) changes
# nothing. So look at LBC1, where $w$ is free on $\Gamma_W$, and ask how large $w$ is on
# $\Gamma$ compared with its maximum:

# %%
gamma = boundary.chain
free_on_gamma = np.setdiff1d(gamma, w_fixed["LBC1"])
lbc1 = by_lbc["LBC1"]
assert np.allclose(lbc1.points, mesh.p)
ratio = np.abs(lbc1.w[free_on_gamma]).max() / np.abs(lbc1.w).max()
print(f"LBC1: max |w| on Gamma_W / max |w| = {ratio:.2f}")
print(f"Gamma_W is {sum(s1 - s0 for _, k, s0, s1 in boundary.segments if k == 'wrinkled'):.1f} "
      f"of {boundary.length:.1f} mm of Gamma")

# %% [markdown]
# For the paper's membrane the local region reaches far beyond the wrinkled corner and
# $\Gamma_W$ is only the short pieces next to the free edges. For the classroom
# membrane the region is small (its margin is one or two wrinkle wavelengths), two
# thirds of $\Gamma$ are $\Gamma_W$, and the deflection of the free edges runs right
# into the ends A and A' of AA', which lie *on* $\Gamma$. There $w$ on $\Gamma$ is as
# large as anywhere. LBC1 and LBC2, which both leave $\Gamma_W$ free, agree within a few
# per cent along AA' (about 10 % on its second quarter); LBC3 pins exactly the points
# where they deflect most and gives a different answer. (On LM3, where the fan of
# Tutorial 4 reaches $\Gamma_W$, even LBC1 and LBC2 differ by about 20 % along AA':
# set `density = 3` and see.) That is not a contradiction of the paper but its precondition at work:
# **choose the region so that $w$ on $\Gamma$ is small; then the LBC does not matter**.
# Assignment 4 asks you to check this when you choose a region.
#
# ## 6. Checks
#
# Each LBC holds $w = 0$ exactly where it says (the imperfection is zero on the boundary,
# so the total deflection there is $w$ itself).

# %%
for lbc, r in by_lbc.items():
    assert np.allclose(r.points, mesh.p)
    print(f"{lbc}: max |w| at its w = 0 nodes: {np.abs(r.w[w_fixed[lbc]]).max():.1e} mm")
    assert np.all(r.w[w_fixed[lbc]] == 0.0)
assert np.abs(by_lbc["LBC2"].w[free_on_gamma]).max() > 0      # LBC2 leaves Gamma_W free too
assert 0 <= ratio <= 1
