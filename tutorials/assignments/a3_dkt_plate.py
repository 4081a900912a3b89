# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 3 — Convergence rate of the DKT plate
#
# *Read first: Tutorial 2, sections 3–5.*
#
# The simply supported unit square plate ($a = 1$ mm) under a uniform pressure $q$ has
# the series-solution centre deflection $w D_b/(q a^4) = 0.00406235$
# ($D_b = Et^3/12(1-\nu^2)$; clamped: 0.00126532).
#
# ## Task
#
# 1. Solve the plate with the DKT element on a sequence of at least three meshes
#    (`MeshTri.init_symmetric().refined(r)`), the finest with $h \le 1/16$.
# 2. Report the normalised centre deflection on each and fit the convergence rate $p$ in
#    $|e| \approx C h^p$ (least squares of $\log|e|$ against $\log h$).
# 3. Explain the rate: what does the DKT element reproduce exactly (the patch test of
#    Tutorial 2), and what does that imply for the error of a displacement?
# 4. (Extra) Repeat for the clamped plate. Which converges from above, which from below?
#
# Answer keys: `support` ('simply supported' or 'clamped'), `mesh_size` (list, coarse
# to fine, `mesh.param()`), `w_centre_normalised` (list), `rate`. Check:
#
#     python tutorials/assignments/check.py 3 answer_3.json
#
# ## Hints
#
# * Tutorial 2's `plate(refine, support)` is most of the work: the bending form in one
#   line, the lumped pressure on the w dofs, `get_dofs(...).all(["w", "w_y"])` for a
#   simply supported edge along y.
# * `skwrinkle.elements.deflection_at(mesh, x[basis.nodal_dofs], points)` evaluates $w$
#   inside the elements.

# %%
import json

import numpy as np
from skfem import Basis, MeshTri

from skwrinkle.elements import ElementTriDKT, deflection_at

answer = {"support": "simply supported"}
# TODO: mesh_size, w_centre_normalised, rate
raise NotImplementedError("assignment 3: compute the answer, then remove this line")

with open("answer_3.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
import check  # noqa: E402  (check.py, next to this file)

print(check.check(3, answer))

# %% [markdown]
# ## Look at your answer
#
# Your normalised centre deflection as the mesh is refined.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
ax.semilogx(answer["mesh_size"], answer["w_centre_normalised"], "o-")
ax.set_xlabel("mesh size $h$")
ax.set_ylabel("normalised centre deflection")
ax.set_title(answer["support"])
fig.savefig("answer_3.png", dpi=100, bbox_inches="tight")
plt.show()
