# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 8 — Two-way global/local coupling
#
# *Read first: Tutorial 4, §10; Assignment 6.*
#
# The paper's global/local analysis is one-way: the membrane drives the shell on
# $\Gamma$ and hears nothing back. The non-intrusive iteration of Gendre et al. (2009)
# feeds the shell's forces on $\Gamma$ back to the membrane as a correction load until
# the two agree; its fixed point is the *mixed model* (shell inside the region,
# membrane outside, one system).
#
# ## Task
#
# On the membrane of Assignment 6 (`check.comparison_problem()`, the
# `check.COMPARISON_SIZE` = 25 mm corner patch, LBC1, seed 0) at density
# `check.TWO_WAY_DENSITY`:
#
# 1. Solve the one-way global/local model, then the two-way iteration from it to a
#    tolerance of at most 1e-6 of the force on $\Gamma$.
# 2. Report the number of iterations, the mismatch after each, and the ratio per
#    iteration fitted to them (the exponential of the slope of log(mismatch) against
#    the iteration number).
# 3. Report how far $\Gamma$ moved from the one-way transfer (the largest change of
#    $u$ or $v$ at a $\Gamma$ node, in µm) and max |w| along AA' one-way and two-way.
# 4. Put the converged membrane and shell into the mixed model's unknowns and report
#    its out-of-balance force over its load: is the iteration's fixed point the mixed
#    model?
# 5. Plot the mismatch on a log scale. Is the convergence linear? What sets the ratio?
#    Why does a first relaxation of 1 overshoot here (think of the stiffness of the
#    membrane's wrinkled elements inside the region against the shell's)?
# 6. Solve the mixed model from scratch (`solve_mixed`) too, if you can wait a minute:
#    it agrees with the iteration on $\Gamma$. Does it agree in wrinkle height? If
#    not, which of the two is "right", and what does that say about a post-buckled
#    shell and about comparing heights to a few per cent?
#
# Answer keys: `density`, `tolerance`, `iterations`, `mismatch_history` (a list),
# `ratio_per_iteration`, `gamma_shift_um`, `mixed_residual`,
# `one_way_max_abs_w_AA_um`, `two_way_max_abs_w_AA_um`. Check:
#
#     python tutorials/assignments/check.py 8 answer_8.json
#
# ## Hints
#
# * `iterative_coupling(g, ShellLocal(model, solved=one_way), CouplingOptions(tolerance=...))`
#   reuses your one-way solution; `result.history` holds a `CouplingStep` per iteration.
# * `model.gamma_displacement` is the one-way $u, v$ on $\Gamma$, `result.gamma_displacement`
#   the two-way one (mm, shape (2, n)).
# * `mixed_model(g, options, model).state_of(g.model, result.global_x, result.local_x)` is
#   the mixed model's state; `system.residual_norm(y)` its out-of-balance force.
# * The whole assignment runs in well under a minute.

# %%
import json
import check  # check.py, next to this file: a notebook opened here or the script finds it
from skwrinkle.globallocal import (CouplingOptions, LocalOptions, ShellLocal,  # noqa: F401
                                   iterative_coupling, local_model, mixed_model, solve_local)
from skwrinkle.problems.corner import solve_global

global_result = solve_global(check.comparison_problem())
answer = {}
# TODO: the one-way and two-way analyses, the mixed model's residual
raise NotImplementedError("assignment 8: compute the answer, then remove this line")

with open("answer_8.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
print(check.check(8, answer))

# %% [markdown]
# ## Look at your answer
#
# The mismatch of the iteration, one point per global and local solve.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
ax.semilogy(range(len(answer["mismatch_history"])), answer["mismatch_history"], "o-")
ax.axhline(answer["tolerance"], color="k", ls="--", label="tolerance")
ax.set_xlabel("iteration")
ax.set_ylabel("mismatch / force scale")
ax.legend()
fig.savefig("answer_8.png", dpi=100, bbox_inches="tight")
plt.show()
