# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 2 — The wrinkled radius of the Lamé annulus
#
# *Read first: Tutorial 1, sections 4–5.*
#
# An annulus $R_{in} < r < R_{out}$ pulled by radial edge tensions $T_{in}$ (at the hole)
# and $T_{out}$ wrinkles around the hole once
# $T_{in}/T_{out} > 2R_{out}^2/(R_{out}^2 + R_{in}^2)$. Tension-field theory gives the
# wrinkled zone $R_{in} < r < L$ with
#
# $$ L = \frac{R_{out}^2}{T_{in}R_{in}}\Big[T_{out} - \sqrt{T_{out}^2 - T_{in}^2R_{in}^2/R_{out}^2}\Big]. $$
#
# ## Task
#
# 1. Derive the onset ratio from the elastic (Lamé) hoop stress at the hole.
# 2. For $R_{in} = 1$, $R_{out} = 5$, $T_{in} = 4$, $T_{out} = 1$ compute $L$.
# 3. Solve the wrinkling membrane on at least three meshes, refining the mesh size $h$ by
#    at least a factor 4 in total, and measure $L$ from the state map on each.
# 4. Plot the error $|L_h - L|$ against $h$. Is it below $h$? Does it fall steadily? Why
#    can a radius read off a map of element states not converge faster than the map
#    can resolve?
#
# Answer keys: `R_in`, `R_out`, `T_in`, `T_out`, `onset_ratio`, `L_exact`, `mesh_size`
# (list, coarse to fine), `L_measured` (list). Check:
#
#     python tutorials/assignments/check.py 2 answer_2.json
#
# ## Hints
#
# * `skwrinkle.problems.annulus.LameAnnulus(..., radial_divisions=n)` builds the quarter
#   annulus, `.solve(increment=1.0)` solves it, `.mesh_size` is $h$.
# * `wrinkled_radius(result, R_in)` turns the wrinkled area $A_w$ of the quarter annulus
#   into $L = \sqrt{R_{in}^2 + 4A_w/\pi}$. You may also measure $L$ your own way (the
#   outermost wrinkled quadrature point, say) — compare the two.

# %%
import json

from skwrinkle.problems.annulus import LameAnnulus, wrinkled_radius

answer = {"R_in": 1.0, "R_out": 5.0, "T_in": 4.0, "T_out": 1.0}
# TODO: onset_ratio, L_exact, and mesh_size / L_measured for a sequence of meshes
raise NotImplementedError("assignment 2: compute the answer, then remove this line")

with open("answer_2.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
import check  # noqa: E402  (check.py, next to this file)

print(check.check(2, answer))

# %% [markdown]
# ## Look at your answer
#
# Your wrinkled radius against the mesh size, and the exact radius.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
ax.plot(answer["mesh_size"], answer["L_measured"], "o-", label="measured $L$")
ax.axhline(answer["L_exact"], color="k", ls="--", label="exact $L$")
ax.set_xlabel("mesh size $h$")
ax.set_ylabel("wrinkled radius")
ax.legend()
fig.savefig("answer_2.png", dpi=100, bbox_inches="tight")
plt.show()
