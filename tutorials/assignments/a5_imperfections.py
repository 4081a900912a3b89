# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 5 — How much do the wrinkles depend on the imperfection?
#
# *Read first: Tutorial 4, sections 6–8.*
#
# The local shell is seeded with random heights of amplitude $a$ (paper: $10^{-4}t$) to
# leave the flat equilibrium. A fair question from any engineer: *is the answer then
# just as random?*
#
# ## Task
#
# On the classroom membrane (`check.classroom_problem()`, automatic region, LBC1,
# density 1 — or 2 if you have a minute per run):
#
# 1. Solve the local model for at least three amplitudes over at least two decades,
#    e.g. $a/t = 10^{-4}, 10^{-3}, 10^{-2}$, with seed 0.
# 2. Solve it for at least three seeds (0, 1, 2, …) at one amplitude (the largest solves
#    fastest: why might that be?).
# 3. For each run report the amplitude (as a fraction of t), the seed, the largest and
#    smallest deflection $w_{max}$, $w_{min}$ over the region [µm] and max |w|.
# 4. Does the height depend on the amplitude (`height_depends_on_amplitude`)? On the
#    seed? Does the *sign* of the pattern? Explain with the picture of a bifurcation: what
#    would you see below the critical load, where $w$ is the imperfection amplified by
#    $1/(1 - \lambda/\lambda_{cr})$?
# 5. (Extra) Plot w along AA' for two seeds. Which features are robust?
#
# Answer keys: `thickness` [mm], `density`, `runs` (a list of objects with `amplitude`,
# `seed`, `max_abs_w_um`, `w_min_um`, `w_max_um`), `height_depends_on_amplitude`
# (true/false). Check:
#
#     python tutorials/assignments/check.py 5 answer_5.json
#
# ## Hints
#
# * Solve the global analysis once and reuse it:
#   `local_model(g, LocalOptions(density=1, imperfection=a, seed=s))`, `solve_local`.
# * `result.w` is the total deflection $w_0 + w$ at the nodes [mm]; `result.summary()`
#   has `w_range_um`.

# %%
import json
import check  # check.py, next to this file: a notebook opened here or the script finds it
from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.problems.corner import solve_global

problem = check.classroom_problem()
global_result = solve_global(problem)
answer = {"thickness": problem.thickness, "density": 1, "runs": []}
# TODO: the runs and height_depends_on_amplitude
raise NotImplementedError("assignment 5: compute the answer, then remove this line")

with open("answer_5.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
print(check.check(5, answer))

# %% [markdown]
# ## Look at your answer
#
# The wrinkle height of each run against its imperfection amplitude.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
for seed in sorted({run["seed"] for run in answer["runs"]}):
    runs = [run for run in answer["runs"] if run["seed"] == seed]
    ax.semilogx([r["amplitude"] for r in runs], [r["max_abs_w_um"] for r in runs], "o",
                label=f"seed {seed}")
ax.set_xlabel("imperfection amplitude / t")
ax.set_ylabel(r"max |w| [$\mu$m]")
ax.legend()
fig.savefig("answer_5.png", dpi=100, bbox_inches="tight")
plt.show()
