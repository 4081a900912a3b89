# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Tutorial 3 — Post-buckling: leaving the flat state
#
# Wrinkles are a *post-buckling* state. A flat membrane under compression first stays
# flat; past the critical load the flat state is still an equilibrium, but an unstable
# one, and the structure moves to a buckled (wrinkled) equilibrium nearby. A static
# solver has to be helped to make that move, reliably and reproducibly.
#
# This tutorial shows, on the simplest plate that buckles,
#
# 1. why the flat state is a trap: Newton converges to it, and only the eigenvalues of
#    the tangent reveal that it is unstable,
# 2. how a tiny geometric imperfection (random heights, or a buckling mode) breaks the
#    symmetry that holds the plate flat,
# 3. how viscous stabilisation (in the manner of ABAQUS `*STATIC, STABILIZE`) carries
#    the plate from the flat to the buckled branch, with its energy bookkeeping,
# 4. the load–deflection path against Koiter's post-buckling solution.
#
# Units are mm, N and MPa throughout.

# %%
import os
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import scipy.sparse as sp
from skfem import MeshTri

from skwrinkle import plotting
from skwrinkle.imperfections import (eigenmode_imperfection, plot_imperfection,
                                     random_imperfection)
from skwrinkle.materials import Elastic
from skwrinkle.shell import linear_buckling, shell_model, tie, uniform_stress
from skwrinkle.solvers import (TABLE_HEADER, LinearSolver, Stabilisation, System,
                               UnstableEquilibriumWarning, least_stable_damping, load_stepping,
                               newton, stability)

# "small" (the tests' size), "classroom" (the default) or "paper" (this tutorial has no paper
# problem: 'paper' is the classroom size)
SIZE = os.environ.get("SKWRINKLE_TUTORIAL_SIZE", "classroom")
assert SIZE in ("small", "classroom", "paper"), f"unknown size {SIZE!r}"
SMALL = SIZE == "small"
# the figures are saved here, relative to the working folder (shown inline in a notebook)
OUT = Path(os.environ.get("SKWRINKLE_TUTORIAL_OUT", "_output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. A square plate under end shortening
#
# A simply supported square plate, a = 100 mm, t = 1 mm, aluminium-like
# (E = 70 GPa, ν = 0.3). The edges x = 0 and x = a are pushed together by an end
# shortening Δ (a prescribed, uniform u), the edges y = 0 and y = a stay straight but
# are free to move apart (v uniform along each, no resultant). Before buckling the
# stress is uniaxial, $\bar\sigma = E\varepsilon$ with $\varepsilon = \Delta/a$, and the
# plate buckles at (VERIFICATION.md §3)
#
# $$ \sigma_{cr} = \frac{4\pi^2 D}{a^2 t}, \qquad D = \frac{E t^3}{12(1-\nu^2)},
#    \qquad \varepsilon_{cr} = \frac{\sigma_{cr}}{E}, $$
#
# into one half-wave each way, $w = W\sin(\pi x/a)\sin(\pi y/a)$. We drive it to
# $\varepsilon = 2.5\,\varepsilon_{cr}$: load factor 1 is that end shortening.
#
# "Held straight" is a constraint between dofs: `tie` makes all the v of the edge
# y = a one unknown, and the `System` is written on the tied dofs.

# %%
side, t = 100.0, 1.0
material = Elastic(7.0e4, 0.3, t)
sigma_cr = 4 * np.pi**2 * material.bending_stiffness / (side**2 * t)
eps_cr = sigma_cr / material.E
final_ratio = 2.5                                       # eps / eps_cr at load factor 1
print(f"sigma_cr = {sigma_cr:.3f} MPa, eps_cr = {eps_cr:.3e}")

mesh = MeshTri.init_sqsymmetric().refined(2 if SMALL else 3).scaled((side, side)).with_defaults()


def plate_system(w0=None):
    """The model with initial deflection w0 and its System on the tied dofs."""
    model = shell_model(mesh, material, w0=w0)
    fixed, prescribed = model.constraints({
        "left": {"support": "simply_supported", "u": 0.0},
        "right": {"support": "simply_supported", "u": -final_ratio * eps_cr * side},
        "bottom": {"support": "simply_supported", "v": 0.0},
        "top": "simply_supported"})
    top_edge = np.unique(mesh.facets[:, mesh.boundaries["top"]])
    tied = tie(model, [model.dofs.v[top_edge]])
    system = System(tied.ndofs, tied.internal, np.zeros(tied.ndofs), tied.index(fixed),
                    prescribed, mass=tied.reduce(model.lumped_mass()),
                    energy=lambda y: model.strain_energy(tied.full(y)))
    return model, tied, system, fixed


def centre_deflection(model, tied, y):
    return float(model.deflection_at(tied.full(y), [[side / 2], [side / 2]], total=False)[0])


def mean_stress(model, tied, y):
    """Force on the loaded edge x = a over its area [MPa]."""
    edge = np.unique(mesh.facets[:, mesh.boundaries["right"]])
    f, _ = model.internal(tied.full(y))
    return float(-f[model.dofs.u[edge]].sum() / (side * t))


print(f"{mesh.nelements} triangles, {mesh.nvertices} vertices")

# %% [markdown]
# ## 2. The flat state is a trap
#
# On a perfectly flat plate the out-of-plane residual is exactly zero as long as w is:
# Newton's updates never acquire a w component, and it converges happily, at any load,
# to the flat state. Nothing in the residual says that this state is unstable. The
# tangent does: an equilibrium is stable when the tangent $K_T$ (the Hessian of the
# potential energy) is positive definite, and past $\varepsilon_{cr}$ its lowest
# eigenvalue is negative — past the second critical strain of the square,
# $1.5625\,\varepsilon_{cr}$ (the mode with two half-waves), two are.

# %%
flat_model, flat_tied, flat_system, fixed = plate_system()
flat = load_stepping(flat_system, increment=0.25, solver=LinearSolver("scipy"))
w_flat = np.abs(flat_tied.full(flat.x)[flat_model.dofs.w]).max()
print(f"plain Newton, perfect plate: converged to max |w| = {w_flat}, "
      f"sigma = {mean_stress(flat_model, flat_tied, flat.x) / sigma_cr:.3f} sigma_cr")
check = stability(flat_system, flat.x, count=4)
print(check)
print("lowest tangent eigenvalues:", np.round(check.eigenvalues, 4))

# %% [markdown]
# `load_stepping(..., check_stability=True)` runs that check on the final state and
# warns with `UnstableEquilibriumWarning` instead of accepting it silently (the
# stabilised runs below check by default):

# %%
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always", UnstableEquilibriumWarning)
    load_stepping(flat_system, increment=0.25, solver=LinearSolver("scipy"), check_stability=True)
print([str(w.message)[:90] + " ..." for w in caught])

# %% [markdown]
# ## 3. Imperfections
#
# A real plate is never perfectly flat. Its stress-free initial shape $w_0$ (the
# displacements x are measured from it; the total deflection is $w_0 + w$) gives the
# compressive stress a lever: $N : \beta_0 \otimes \delta\beta \neq 0$, so the residual
# has a w component from the start. Two kinds (DESIGN.md §4.6):
#
# * **random**: heights uniform in $[-a, a]$ on the interior vertices, from a seeded
#   `numpy.random.Generator` (the same seed gives the same field, bit for bit), with the
#   slopes of the faceted surface through them; the paper's amplitude is
#   $a = 10^{-4}\,t$;
# * **eigenmode**: a combination of linear buckling modes of $(K + \lambda K_\sigma)
#   \phi = 0$, scaled to $\max|w_0| = a$.

# %%
amplitude = 1e-4 * t
w0_random = random_imperfection(mesh, amplitude, np.random.default_rng(1))
modes = linear_buckling(flat_model, uniform_stress(flat_model, Nxx=-1.0), fixed, k=2,
                        part="bending")
k_buckling = modes.load_factors / (np.pi**2 * material.bending_stiffness / side**2)
print(f"buckling coefficients k = {np.round(k_buckling, 4)} (4 and 6.25 for m = 1, 2)")
w0_mode = eigenmode_imperfection(modes, amplitude)

fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
plot_imperfection(mesh, w0_random, ax=axes[0], unit=1e-6, label=r"$w_0$ [nm]")
axes[0].set_title("random, seed 1, a = 1e-4 t")
plot_imperfection(mesh, w0_mode, ax=axes[1], unit=1e-6, label=r"$w_0$ [nm]")
axes[1].set_title("first buckling mode, max |w0| = 1e-4 t")
plotting.save_figure(fig, OUT / "03_imperfections.png")
plt.show()

# %% [markdown]
# An imperfection alone is not enough. Plain Newton with large load steps jumps past
# the bifurcation and converges to the equilibrium nearest to its starting point, which
# for a tiny imperfection is the almost flat, still unstable one:

# %%
model, tied, system, _ = plate_system(w0_random)
with warnings.catch_warnings():
    warnings.simplefilter("ignore", UnstableEquilibriumWarning)
    trapped = load_stepping(system, increment=0.5, solver=LinearSolver("scipy"),
                            check_stability=True)
print(f"plain Newton, imperfect plate: W = {centre_deflection(model, tied, trapped.x):.2e} mm; "
      f"{trapped.stability}")

# %% [markdown]
# ## 4. Viscous stabilisation
#
# The stabilised solver (`Stabilisation`, DESIGN.md §4.6, notes §2) treats the load
# factor as a pseudo time $\tau = \lambda$ and adds a viscous force with a lumped,
# unit-density mass $M^*$ (`ShellModel.lumped_mass`: $t|e|/3$ of each triangle on the
# u, v, w of its vertices, nothing on the slopes). At each increment from $x_n$:
#
# $$ r(x) = f_{int}(x) - \lambda_{n+1} f_{ext}
#          + \frac{c}{\Delta\tau}\, M^*(x - x_n) = 0, \qquad
#    K = K_T + \frac{c}{\Delta\tau} M^* . $$
#
# Near an instability the damped tangent stays positive definite, and an unstable
# mode of eigenvalue $-\mu$ is amplified by $1/(1 - \Delta\tau\,\mu/c)$ per increment:
# the state *creeps* away from the flat branch instead of sitting on it.
#
# * **Damping factor** c: the first increment is taken undamped, and c is chosen so
#   that, with that increment's motion, the dissipated energy would be the fraction
#   $\eta$ = `dissipated_energy_fraction` = 2e-4 of its strain energy:
#   $c = \eta\,\Delta E_1\,\Delta\tau_1 / (\Delta x_1^T M^* \Delta x_1)$.
# * **Energy check**: the stabilisation energy
#   $E_s = \sum (c/\Delta\tau)\,\Delta x^T M^* \Delta x$ must stay below
#   `energy_tolerance` = 0.05 of the strain energy E (ABAQUS ALLSDTOL); an increment
#   that pushes it over is redone with a smaller c.
# * **Settle, release, check**: at the final load the state may still lag behind the
#   instability, so it settles in pseudo time; then c is released to zero (plain
#   Newton) and the true static equilibrium is checked by the tangent's eigenvalues.

# %%
stabilisation = Stabilisation()            # eta = 2e-4, tolerance 0.05
print(stabilisation)
path = load_stepping(system, stabilisation=stabilisation, increment=0.1,
                     solver=LinearSolver("scipy"), keep_states=True)
print(TABLE_HEADER)
for row in path.table[:6] + path.table[-5:]:
    print(row)
print(f"... {len(path.table)} rows, {path.newton_iterations} Newton iterations")
print("final state:", path.stability)
print(f"E_s / E at the end: {path.energy_ratio[-1]:.4f} (max {np.nanmax(path.energy_ratio):.4f},"
      f" tolerance {stabilisation.energy_tolerance})")
flagged = [row for row in path.table if "ratio over tolerance" in row.note]
print(f"increments flagged 'ratio over tolerance': {len(flagged)}")
for row in flagged:
    print(row)

# %% [markdown]
# Where the plate jumps onto the buckled branch it releases energy, and the damping
# dissipates it whatever c is: the solver then retries with a smaller c, and if that
# retry does not converge it keeps the earlier attempt and *flags* it in the table
# ("ratio over tolerance") rather than hiding it. On the coarse mesh of the small run
# this happens once, at a ratio just over 0.05; on the 16 x 16 mesh of
# `tests/test_postbuckling.py` the ratio stays below 0.045.

# %% [markdown]
# The same run from the eigenmode imperfection reaches the same buckled state (up to
# the side it buckles to), and so does half the random imperfection: the buckled
# state does not depend on the seed, only the path to it does.

# %%
W_random = centre_deflection(model, tied, path.x)
for label, w0 in (("eigenmode", w0_mode), ("half the random", 0.5 * w0_random)):
    m2, t2, s2, _ = plate_system(w0)
    other = load_stepping(s2, stabilisation=Stabilisation(), increment=0.1,
                          solver=LinearSolver("scipy"))
    W = centre_deflection(m2, t2, other.x)
    print(f"{label:>16}: W/t = {W / t:+.6f} (random: {W_random / t:+.6f}), {other.stability}")

# %% [markdown]
# ## 5. The load–deflection path and Koiter's solution
#
# For this plate the buckling mode is exact and the stress function it drives,
# $F = \tfrac{EW^2}{32}(\cos 2\pi x/a + \cos 2\pi y/a) - \tfrac12\bar\sigma y^2$, meets
# all the boundary conditions, so the one-term (Marguerre) solution is Koiter's
# initial post-buckling, exact as $\varepsilon \to \varepsilon_{cr}$:
#
# $$ \frac{\bar\sigma}{\sigma_{cr}} = 1 + \frac12\Big(\frac{\varepsilon}{\varepsilon_{cr}}
#    - 1\Big), \qquad \Big(\frac{W}{t}\Big)^2 = \frac{4}{3(1-\nu^2)}
#    \Big(\frac{\varepsilon}{\varepsilon_{cr}} - 1\Big): $$
#
# the buckled plate keeps half its stiffness. The stabilised increments are *damped*
# states (they lag behind the buckled branch just past $\varepsilon_{cr}$); the true
# equilibria of the buckled branch follow from Newton, stepping the end shortening back
# down from the final, stable state.

# %%
ratios = path.load_factors * final_ratio
W_path = np.array([abs(centre_deflection(model, tied, y)) for y in path.states]) / t
S_path = np.array([mean_stress(model, tied, y) for y in path.states]) / sigma_cr

branch_ratios = np.linspace(final_ratio, 1.02, 12)
y, W_branch, S_branch = path.x, [], []
for ratio in branch_ratios:
    result = newton(system, y, ratio / final_ratio, solver=LinearSolver("scipy"))
    y = result.x
    W_branch.append(abs(centre_deflection(model, tied, y)) / t)
    S_branch.append(mean_stress(model, tied, y) / sigma_cr)

r = np.linspace(0.0, final_ratio, 200)
above = r >= 1
fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
ax = axes[0]
ax.plot(r[above], np.sqrt(4 / (3 * (1 - material.nu**2)) * (r[above] - 1)), "k-",
        label="Koiter / Marguerre")
ax.plot([0, 1], [0, 0], "k-")
ax.plot(ratios, W_path, "o", ms=4, mfc="none", label="stabilised increments")
ax.plot(branch_ratios, W_branch, "s", ms=4, color="C3", label="equilibria (Newton back down)")
ax.set_xlabel(r"$\varepsilon/\varepsilon_{cr}$")
ax.set_ylabel("W / t")
ax.legend()
ax.grid(alpha=0.3)
ax = axes[1]
ax.plot(r, np.where(above, 1 + 0.5 * (r - 1), r), "k-", label="Koiter / Marguerre")
ax.plot(ratios, S_path, "o", ms=4, mfc="none", label="stabilised increments")
ax.plot(branch_ratios, S_branch, "s", ms=4, color="C3", label="equilibria")
ax.set_xlabel(r"$\varepsilon/\varepsilon_{cr}$")
ax.set_ylabel(r"$\bar\sigma/\sigma_{cr}$")
ax.legend()
ax.grid(alpha=0.3)
sub, w_sub = model.deflection_refined(tied.full(path.x), nrefs=1, total=True)
plotting.deflection_contour(sub, w_sub, ax=axes[2], unit=t, label="w / t")
axes[2].set_title(r"buckled plate at $\varepsilon = 2.5\,\varepsilon_{cr}$")
plotting.save_figure(fig, OUT / "03_load_deflection.png")
print(f"final: W/t = {W_branch[0]:.4f} (one term {np.sqrt(4 / (3 * 0.91) * 1.5):.4f}), "
      f"sigma/sigma_cr = {S_branch[0]:.4f} (one term 1.75)")

# %% [markdown]
# ## 6. Energies
#
# Along the path: the strain energy E, the work of the supports on the plate W_ext,
# and the stabilisation energy $E_s$; the balance is $W_{ext} \approx E + E_s$ (the
# trapezoidal work has an $O(\Delta\lambda^2)$ error). $E_s/E$ stays below 0.05.

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
step = np.arange(path.load_factors.size)
axes[0].plot(step, path.strain_energy, label="strain energy E")
axes[0].plot(step, path.external_work, "--", label=r"external work $W_{ext}$")
axes[0].plot(step, path.stabilisation_energy, label=r"stabilisation energy $E_s$")
axes[0].set_xlabel("accepted increment")
axes[0].set_ylabel("energy [N mm]")
axes[0].legend()
axes[0].grid(alpha=0.3)
axes[1].semilogy(step, path.energy_ratio, "o-", ms=3)
axes[1].axhline(stabilisation.energy_tolerance, color="k", ls=":", label="tolerance 0.05")
axes[1].set_xlabel("accepted increment")
axes[1].set_ylabel(r"$E_s / E$")
axes[1].legend()
axes[1].grid(alpha=0.3, which="both")
plotting.save_figure(fig, OUT / "03_energies.png")
plt.show()

# %% [markdown]
# ## 7. Thin sheets: damping the short waves
#
# The damping of §4 acts on the vertex translations only. For a plate 1 mm thick that
# is enough; for a sheet of a few micrometres it is not. A flat sheet under a
# compressive membrane force N has unstable waves of every wavenumber k with
# $N k^2 > D k^4$, growing under the damping at the rate (per unit $c$)
#
# $$ s(k) = \frac{N k^2 - D k^4}{t}, $$
#
# largest at the shortest waves when D is small, down to the mesh, and waves of the
# DKT *slopes* (w = 0 at the vertices) carry no mass at all: no $c/\Delta\tau$ makes
# the damped tangent positive definite. `Stabilisation(gradient_length=l)` damps with
# $M^* + \ell^2 G$, $G = t\int\nabla w\cdot\nabla\hat w\,dA$ of the DKT deflection
# (`ShellModel.deflection_gradient`), so the rate becomes
# $(N k^2 - D k^4)/(t(1 + \ell^2 k^2)) < N/(t\ell^2)$ on any mesh.
#
# Below: a flat sheet 10 µm thick under N = 0.1 N/mm each way; the least $c/\Delta\tau$
# that makes $K + (c/\Delta\tau)D$ positive definite, by bisection on the inertia of
# its factorisation (`least_stable_damping`).

# %%
sheet, N = Elastic(3500.0, 0.3, 0.01), 0.1
for refinements in ((2, 3) if SMALL else (3, 4)):
    mesh_k = MeshTri.init_sqsymmetric().refined(refinements).scaled((side, side)).with_defaults()
    flat = shell_model(mesh_k, sheet)
    K = (flat.material_stiffness() + flat.geometric_stiffness(uniform_stress(flat, -N, -N))).tocsr()
    free = np.setdiff1d(flat.dofs.bending, flat.dofs.w[mesh_k.boundary_nodes()])
    M, G = sp.diags(flat.lumped_mass()).tocsr(), flat.deflection_gradient()
    rates = [least_stable_damping(K, M + ell**2 * G, free) for ell in (0.0, 5.0, 20.0)]
    print(f"{2**(refinements + 1):3d} squares a side: c/dtau needed with M*: {rates[0]:.3g}; "
          f"M* + l^2 G, l = 5 mm: {rates[1]:.4g} (N/(t l^2) = {N / (sheet.t * 25):.4g}); "
          f"l = 20 mm: {rates[2]:.4g} ({N / (sheet.t * 400):.4g})")

# %% [markdown]
# On the corner-loaded membrane at t = 2 µm this is the difference between a local
# model whose increments stay at 1e-4 of the load and one that finishes: GM1 × LM5
# with `gradient_length=2` (mm) and `energy_extrapolation="linear"` (c no longer
# shrinks with a cut-back first increment) gives an interior height 0.7 % from the
# run with the default damping that did finish, in 53 increments
# (`figures/README.md`, *Scale*).

# %% [markdown]
# ## 8. No load path: a stable equilibrium by a trust region
#
# Viscous stabilisation follows the load path. Where that path is too hard to follow
# (a nearly slack sheet folds at a thousandth of its load, with hundreds of unstable
# modes at once), skwrinkle looks for a stable equilibrium directly: a local minimum
# of the potential $\Pi(x) = E(x) - \lambda f\cdot x$. `trust_region_newton` solves
#
# $$ (K_T + \sigma D)\,\Delta x = -r $$
#
# with the damping matrix D (here M*), i.e. a damped step whose pseudo time is
# $c/\sigma$, and chooses $\sigma \ge 0$ by the inertia of the factorisation
# (raised until $K_T + \sigma D$ is positive definite) and by the drop of $\Pi$
# against its quadratic model (the step is kept when $\rho$ > 0.01; $\sigma$ is
# quartered when $\rho$ > 0.75). Near a stable minimum $\sigma$ falls to 0 and
# the iteration is Newton's. A state that meets the tolerance on a saddle is not
# accepted: it moves along its most unstable mode first.
#
# From the flat plate at the full shortening, with no increments at all:

# %%
from skwrinkle.solvers import trust_region_newton  # noqa: E402

flat_start = np.zeros(system.ndofs)
flat_start[system.fixed] = system.prescribed
direct = trust_region_newton(system, flat_start, damping=system.mass, solver=LinearSolver("scipy"))
W_direct = centre_deflection(model, tied, direct.x)
print(f"converged: {direct.converged}, {len(direct.residuals) - 1} updates, "
      f"{direct.factorisations} factorisations; W/t = {W_direct / t:+.6f} "
      f"(the stabilised path: {W_random / t:+.6f})")

# %% [markdown]
# The same buckled plate, possibly on the other side: with no path, nothing chooses
# the side, and the imperfection makes the two sides differ only in the fifth digit.
# `Stabilisation(trust_region="fallback")`, the default, uses it only where the
# damped path fails for good (an increment below `min_increment`, or a damping that
# plain Newton cannot release); `trust_region="always"` loads by static trust-region
# increments from the start. The reduced loads of the paper's Figs. 13–14 are solved
# that way (`figures/README.md`, *Load levels*).

# %% [markdown]
# ## Summary
#
# * Newton converges to whatever equilibrium is nearest; past buckling the flat one is
#   unstable, and only the tangent's eigenvalues tell (`stability`,
#   `check_stability=True`).
# * A seeded imperfection of $10^{-4}\,t$ breaks the symmetry; viscous stabilisation
#   ($c\,M^*(x - x_n)/\Delta\tau$, c from an energy fraction of 2e-4, $E_s/E < 0.05$)
#   lets the state creep onto the buckled branch; releasing c gives a true, stable
#   equilibrium.
# * The result agrees with Koiter's initial post-buckling (half the stiffness) and does
#   not depend on the seed. `tests/test_postbuckling.py` checks all of this.
# * For sheets a few micrometres thick, damp the short waves too
#   (`Stabilisation(gradient_length=...)`): the stable pseudo-time step then no longer
#   shrinks with the mesh.
# * Where no load path can be followed, `trust_region_newton` finds a stable
#   equilibrium directly (the same buckled plate here, without increments).
