# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 6 — Global/local against conventional
#
# *Read first: Tutorial 4; paper §IV.A.*
#
# The paper justifies the global/local procedure by comparing it with a
# *conventional* shell analysis of the whole membrane at the same mesh density: the
# maximum wrinkle heights differed by 3.34 %, at a fraction of the unknowns.
#
# ## Task
#
# On the membrane of this assignment (`check.comparison_problem()`: the classroom
# membrane on a 24-cells-a-side global mesh) with a `check.COMPARISON_SIZE` = 25 mm
# corner patch, LBC1, seed 0, at density 1 (and 2 if you can wait a few minutes):
#
# 1. Solve the global/local model and the conventional model (`conventional_model`,
#    `solve_conventional` with the local model's AA' line).
# 2. Report for each: the number of unknowns, max |w| along AA' [µm] and the wall time.
# 3. Compute the height difference relative to the conventional result,
#    $100\,|h_{GL} - h_{C}|/h_C$, and the ratio of unknowns.
# 4. Plot both profiles along AA'. Where do they agree, where not, and why? (Look at the
#    whole conventional deflection: what happens along the free edges, and what does the
#    local model know about that?) Is the sign of a wrinkle pattern meaningful?
# 5. Would you trust the global/local result here? What would you change?
#
# Answer keys: `comparisons`, a list with one object per density: `density`,
# `local` and `conventional` (each `dofs`, `max_abs_w_AA_um`, `seconds`),
# `height_difference_percent`, `dof_ratio`. Check:
#
#     python tutorials/assignments/check.py 6 answer_6.json
#
# ## Hints
#
# * `local_model(g, LocalOptions(density=k, size=check.COMPARISON_SIZE))`;
#   `model.parts.ndofs` are its unknowns; `result.metrics().max_height` is max |w| on
#   AA' [mm].
# * The conventional model of a 100 mm membrane at density 1 takes about half a minute.

# %%
import json
import check  # check.py, next to this file: a notebook opened here or the script finds it
from skwrinkle.globallocal import (LocalOptions, conventional_model, local_model,
                                   solve_conventional, solve_local)
from skwrinkle.problems.corner import solve_global

global_result = solve_global(check.comparison_problem())
answer = {"comparisons": []}
# TODO: one comparison per density
raise NotImplementedError("assignment 6: compute the answer, then remove this line")

with open("answer_6.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
print(check.check(6, answer))

# %% [markdown]
# ## Look at your answer
#
# The wrinkle height on AA' of both models against their numbers of unknowns.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
for model, marker in (("local", "o-"), ("conventional", "s-")):
    rows = answer["comparisons"]
    ax.semilogx([r[model]["dofs"] for r in rows], [r[model]["max_abs_w_AA_um"] for r in rows],
                marker, label=model)
ax.set_xlabel("unknowns")
ax.set_ylabel(r"max |w| on AA' [$\mu$m]")
ax.legend()
fig.savefig("answer_6.png", dpi=100, bbox_inches="tight")
plt.show()
