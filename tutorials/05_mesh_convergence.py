# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 5 — Mesh convergence of the local wrinkles
#
# The global membrane model converges like any elasticity problem: its wrinkle map
# barely changes from GM1 to GM2. The local shell is different. It has to *draw* the
# wrinkles, and a mesh that cannot represent a wave of the wrinkle wavelength does not
# show a coarse version of it — it shows something else, or nothing. The paper
# (§IV.B, Fig. 6) therefore refines the local mesh LM1 … LM9 on the same global
# solution GM1 and watches $w$ along AA' settle.
#
# This tutorial shows how to
#
# 1. set up a mesh-convergence study of the local model with `skwrinkle.studies`
#    (cases run on a process pool and cached on disk),
# 2. plot $w$ along AA' for the sequence of local meshes and the contours side by side,
# 3. plot the maximum wrinkle height against the local density,
# 4. decide what "converged" means for a wrinkle field, with numbers,
# 5. see why a thinner membrane needs a finer mesh.
#
# Units are mm, N and MPa; deflections in µm.

# %%
import os
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import plotting
from skwrinkle.globallocal import LocalOptions
from skwrinkle.meshes import LOCAL_DENSITIES
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.studies import mesh_convergence, plot_convergence, plot_profiles, run_study

# "small" (the tests' size), "classroom" (the default) or "paper" (the paper's membrane;
# the small and classroom sizes are the same 100 mm classroom membrane)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
PAPER = SIZE == "paper"
# the figures are saved here, relative to the working folder (shown inline in a notebook)
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)
CACHE = OUT / "cache"          # solved cases are kept here: a second run only re-plots

# %% [markdown]
# ## 1. The studies
#
# A local mesh LM$i$ splits every global element of the region into $k_i \times k_i$
# cells (then triangles), $k_i$ = 1, 2, 3, 4, 5, 6, 8, 10, 12 for $i$ = 1 … 9, so its
# element size is $h = h_{GM1}/k_i$ (about 7 mm / $k_i$ on the paper's membrane).
# Everything else — the global solution, the region, LBC1, the imperfection and its
# seed — stays the same, so any change in $w$ comes from the mesh alone.
#
# At the classroom size the study is the classroom membrane of Tutorial 4 (100 mm,
# $t = 5$ µm, the paper's stress level) on LM1–LM3; at the paper size the paper's two
# membranes, 10 µm and 2 µm (loads scaled to 4.5 N and 6 N), on LM1–LM5. The paper
# needed LM8–LM9 for the 2 µm membrane: add them to `meshes` if you have the time (and
# PARDISO: with scipy's solver the full study takes hours; the cache keeps what is
# done, so it can be run in pieces).

#
# One deviation at the classroom size: the imperfection amplitude is 1 % of $t$ instead of
# the paper's 0.01 %. Past the bifurcation the wrinkles do not depend on it (Assignment
# 5 measures that), but the larger seed makes the loss of stability less abrupt, and the
# stabilised solver needs about 12 instead of 50 increments on LM3.

# %%
options = LocalOptions(lbc="LBC1", imperfection=1e-4 if PAPER else 1e-2, seed=0)
if not PAPER:
    classroom = CornerMembrane.small(thickness=0.005, T1=2.25, T2=3.0, cut_edge=3.2,
                                     cable_length=9.9)
    studies = {"t = 5 µm (classroom)": mesh_convergence(classroom, (1, 2, 3), options)}
else:
    studies = {"t = 10 µm": mesh_convergence(CornerMembrane(), range(1, 6), options),
               "t = 2 µm": mesh_convergence(CornerMembrane.thin(), range(1, 6), options)}
for name, cases in studies.items():
    print(name, [f"{c.label} (density {c.options.density})" for c in cases])

# %% [markdown]
# `run_study` solves every case that is not yet in the cache folder, on a pool of local
# processes (one per core), and returns the results in the order of the cases. We hand
# it the finest mesh first, so that the longest case starts at once and the others fill
# the second core meanwhile.

# %%
results = {name: run_study(cases[::-1], cache=CACHE)[::-1] for name, cases in studies.items()}

# %% [markdown]
# If a case warns `UnstableEquilibriumWarning` with `0 negative` eigenvalues, read the
# eigenvalues (Tutorial 4, section 7): a soft but positive-definite wrinkled state.

# %% [markdown]
# ## 2. w along AA' for the sequence of meshes
#
# The paper's Fig. 6: the total deflection along AA' for every local mesh.

# %%
fig, axes = plt.subplots(len(results), 1, figsize=(9, 3.8 * len(results)), squeeze=False,
                         constrained_layout=True)
for ax, (name, study) in zip(axes[:, 0], results.items()):
    plot_profiles(study, ax)
    ax.set_title(f"{name}: w along AA'")
plotting.save_figure(fig, OUT / "05_profiles.png")
plt.show()

# %% [markdown]
# The contours show *where* the mesh starts to see the wrinkles: the free-edge
# deflections at the ends of AA' appear on every mesh, the fan of wrinkles from the pin
# only once the elements are small enough.

# %%
for name, study in results.items():
    fig, axes = plt.subplots(1, len(study), figsize=(4.2 * len(study), 4), squeeze=False,
                             constrained_layout=True)
    top = max(np.abs(r.w).max() for r in study) * 1e3
    for ax, r in zip(axes[0], study):
        image = ax.tripcolor(r.points[0], r.points[1], r.triangles[:3].T, r.w * 1e3,
                             shading="gouraud", cmap="RdBu_r", vmin=-top, vmax=top)
        ax.set_aspect("equal")
        ax.set_title(f"{r.case.label}: {r.triangles.shape[1]} triangles", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(image, ax=axes[0].tolist(), label="w [µm]", shrink=0.8)
    tag = "thin" if "2 µm" in name else "thick"
    plotting.save_figure(fig, OUT / f"05_contours_{tag}.png")

# %% [markdown]
# ## 3. Maximum wrinkle height against the density
#
# Three heights, because they answer different questions: the largest $|w|$ over the
# whole region, the largest along AA', and the largest over the *middle* 60 % of AA'
# (away from its ends on the free edges), which measures the corner wrinkles
# themselves. The paper plots the second quarter of AA' for the same reason (Fig. 11).

# %%
def interior_height(result, keep=0.6):
    """max |w| [µm] over the middle ``keep`` fraction of AA'."""
    length = result.s[-1]
    middle = np.abs(result.s - 0.5 * length) <= 0.5 * keep * length
    return float(np.abs(result.w_line[middle]).max() * 1e3)


fig, axes = plt.subplots(1, len(results), figsize=(6.5 * len(results), 4.2), squeeze=False,
                         constrained_layout=True)
for ax, (name, study) in zip(axes[0], results.items()):
    plot_convergence(study, ax)
    h_global = study[0].case.problem.side / study[0].case.problem.cells_per_side
    ax.set_xlabel(f"local mesh density k (element size {h_global:.2f}/k mm)")
    ax.plot([r.case.options.density for r in study], [interior_height(r) for r in study], "^:",
            label="middle 60 % of AA'")
    ax.legend()
    ax.set_title(name)
plotting.save_figure(fig, OUT / "05_max_height.png")
plt.show()

# %% [markdown]
# ## 4. What "converged" means here
#
# A wrinkle field has no single number that converges monotonically like a centre
# deflection. We call the local solution converged when refining once more changes
#
# * the wrinkle height by less than 5 %: $|h_i - h_{i-1}| / h_i < 0.05$ (here the
#   height over the middle of AA'),
# * the number of lobes along AA' not at all,
# * the profile itself little: $\min_\pm \|w_i \mp w_{i-1}\|_2 / \|w_i\|_2 < 0.1$ on AA'
#   (a wrinkle pattern and its mirror image $-w$ are equally good solutions: which one
#   appears depends on the imperfection, so the sign is not compared),
#
# and the elements resolve the waves: at least about 6 elements per wavelength,
# $\lambda / h \ge 6$ (a DKT triangle draws a wave well with 3 per half-wave). Careful:
# the wavelength measured on a coarse mesh is partly the mesh's choice; section 5
# estimates the one the membrane wants.

# %%
for name, study in results.items():
    print(f"\n{name}")
    print(" mesh  density   h [mm]    dofs  time [s]  max|w| [µm]  middle [µm]  lobes  "
          "λ [mm]  λ/h   Δh/h   Δw/w")
    previous = None
    for r in study:
        local = r.summary["local"]
        h = r.case.problem.side / r.case.problem.cells_per_side / r.case.options.density
        height = interior_height(r)
        wavelength = local["wavelength_AA_mm"]
        if previous is None:
            change, profile_change = float("nan"), float("nan")
        else:
            change = abs(height - interior_height(previous)) / height
            profile_change = min(np.linalg.norm(r.w_line - sign * previous.w_line)
                                 for sign in (1, -1)) / np.linalg.norm(r.w_line)
        print(f" {r.case.label:4s} {r.case.options.density:8d} {h:8.3f} "
              f"{local['counts']['dofs']:7d} {local['wall_time_s']:9.1f} "
              f"{r.max_height_um:12.2f} {height:12.2f} "
              f"{local['wrinkle_count_AA']:6d} {wavelength:7.2f} {wavelength / h:5.1f} "
              f"{change:6.2f} {profile_change:6.2f}")
        previous = r

# %% [markdown]
# At the classroom size the study is **not** converged, and it is instructive to see how it
# fails: on LM1 the corner shows no wrinkles (only the free edges deflect), on LM2 a fan
# of long waves appears, on LM3 there are twice as many lobes and the middle of AA'
# doubles in height, while the measured wavelength keeps falling. Each refinement
# reveals shorter waves that the coarser mesh simply could not draw — the opposite of a
# smooth, monotone convergence, and a warning against trusting $\lambda/h$ measured on
# the coarse mesh itself. The paper reports the same for its 2 µm membrane, which
# converged only on LM8–LM9. Our full-size runs (figures/README.md, Fig. 6) show it at
# both thicknesses: at 10 µm the interior height stays within 3 % over LM4–LM6
# (44.4–45.6 µm) and then falls to 40.0 µm on LM9 (−3.6 % from LM8); at 2 µm it peaks
# on LM5 (43.0 µm) and settles on LM8–LM9 (35.9, 35.2 µm) while the lobes go from 21
# to 30. Three meshes within 5 % of each other were not yet the answer.
#
# ## 5. Why thinner membranes need finer meshes
#
# A wrinkle is a bending wave held by tension: the bending stiffness
# $D_b = Et^3/12(1-\nu^2)$ resists short waves, the tension pulling along the wrinkle
# resists long ones. Wong & Pellegrino's model of corner wrinkles (load $T$, wrinkles
# over a length $\ell = R_{wrin} - r_1$ from the corner) balances the two at the middle
# of the fan and finds $n$ wrinkles of wavelength
#
# $$ n = \left[\frac{3\sqrt2\,\pi^2\, T\,\ell\,(1-\nu^2)}{64\, E\, t^3}\right]^{1/4},
#    \qquad \lambda = \frac{\ell}{2}\,\frac{\pi}{2n} . $$
#
# At a fixed stress level $T \propto t$ (the paper scales the loads with the thickness)
# this gives $\lambda \propto \sqrt t$: 2 µm instead of 10 µm makes the wrinkles
# $\sqrt5 \approx 2.2$ times shorter and more numerous (the finer, wider fans of the
# paper's Fig. 7). Keeping the same number of elements per wavelength then needs
# elements 2.2 times smaller — five times as many. The estimate for our runs, with
# $\ell$ taken as the side of the local region:

# %%
for name, study in results.items():
    finest = study[-1]
    problem = finest.case.problem
    length = finest.summary["local_region"]["size_mm"]
    count = (3 * np.sqrt(2) * np.pi**2 * problem.T2 * length * (1 - problem.nu**2)
             / (64 * problem.E * problem.thickness**3))**0.25
    estimate = 0.5 * length * np.pi / (2 * count)
    print(f"{name}: estimate n ~ {count:.0f}, lambda ~ {estimate:.1f} mm; measured on "
          f"{finest.case.label}: {finest.summary['local']['wavelength_AA_mm']:.1f} mm; "
          f"at t/5 (and T/5) the estimate is {estimate / np.sqrt(5):.1f} mm")

# %% [markdown]
# The estimate (derived for equal corner loads) is only a scale — $\ell$ is not sharply
# defined and the measured wavelength is an average over AA' — but it says two things:
# the required mesh grows like $1/\sqrt t$ per direction as the membrane gets thinner,
# and where the estimate is well below the measured wavelength (as for the classroom
# membrane on LM3) the mesh is still choosing the wavelength: refine further.
#
# ## 6. Checks
#
# The cases ran on the intended meshes: the unknowns grow like the square of the
# density, and every profile is finite.

# %%
for name, study in results.items():
    densities = np.array([r.case.options.density for r in study])
    dofs = np.array([r.summary["local"]["counts"]["dofs"] for r in study])
    growth = (dofs / dofs[0]) / (densities / densities[0])**2
    print(name, "dofs / (dofs_1 density^2):", np.round(growth, 2))
    assert list(densities) == [LOCAL_DENSITIES[int(r.case.label[2:]) - 1] for r in study]
    assert np.all((growth > 0.7) & (growth < 1.3))
    assert all(np.isfinite(r.w_line).all() and np.abs(r.w).max() > 0 for r in study)
    assert all(r.summary["local"]["newton"]["final_residual"] < 1e-5 for r in study)
