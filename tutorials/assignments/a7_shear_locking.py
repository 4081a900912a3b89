# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 7 — Shear locking
#
# *Read first: Tutorial 7.*
#
# A Reissner–Mindlin plate element must give the right deflection of a thin plate, not
# only of a thick one. The hard simply supported unit square ($a = 1$ mm, E = 1e4 MPa,
# $\nu = 0.3$; $w = 0$ and the rotation along the edge held) under a uniform pressure
# $q$ has the centre deflection
# $w D/(q a^4) = 0.00406235 + 0.073671\,(t/a)^2/(5(1-\nu))$ (Kirchhoff plus the shear).
#
# ## Task
#
# 1. On one n × n mesh of bilinear quadrilaterals (n even, at least 8), solve the plate
#    with the fully integrated element (`ElementQuadMindlin`) and with MITC4
#    (`ElementQuadMITC4`), 2 × 2 Gauss points, for at least four thicknesses
#    $a/t$ from 10 up to at least $10^4$. Report the normalised centre deflections.
# 2. Fit the exponent $p$ of $w_{full} \propto (a/t)^{p}$ over your plates with
#    $a/t \ge 1000$ (least squares of $\log w$ against $\log(a/t)$).
# 3. How many shear constraints per element does each element impose in the thin limit
#    (on a large mesh, where there is about one node per element)? Compare with the
#    number of unknowns per element and explain the locking and its cure.
# 4. (Extra) Repeat on a distorted mesh. Does MITC4 still not lock? Is it still as
#    accurate?
#
# Answer keys: `cells` (n), `a_over_t` (list, increasing), `w_full` and `w_mitc4`
# (lists of $w D/(q a^4)$), `locking_exponent`, `constraints_per_element_full`,
# `constraints_per_element_mitc4`. Check:
#
#     python tutorials/assignments/check.py 7 answer_7.json
#
# ## Hints
#
# * Tutorial 7's `plate` form and `simply_supported_square` are most of the work:
#   `Basis(mesh, ElementQuadMITC4(), intorder=3)`, the shear strain `shear(z)`, the
#   bending from `grad(z)`, the pressure on the w dofs through `ElementQuad1`.
# * The shear stiffness is $\kappa_s G t$ with $\kappa_s = 5/6$, $G = E/(2(1+\nu))$;
#   the bending stiffness $D = Et^3/(12(1-\nu^2))$.

# %%
import json

import numpy as np
from skfem import Basis, ElementQuad1, MeshQuad

from skwrinkle.elements import ElementQuadMindlin, ElementQuadMITC4

answer = {"cells": 8}
# TODO: a_over_t, w_full, w_mitc4, locking_exponent, constraints_per_element_full,
# constraints_per_element_mitc4
raise NotImplementedError("assignment 7: compute the answer, then remove this line")

with open("answer_7.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
import check  # noqa: E402  (check.py, next to this file)

print(check.check(7, answer))

# %% [markdown]
# ## Look at your answer
#
# Both elements' centre deflections against the slenderness: the one that locks falls away.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
ax.loglog(answer["a_over_t"], answer["w_full"], "s-", label="full integration")
ax.loglog(answer["a_over_t"], answer["w_mitc4"], "o-", label="MITC4")
ax.set_xlabel("a / t")
ax.set_ylabel(r"$w D / (q a^4)$")
ax.legend()
fig.savefig("answer_7.png", dpi=100, bbox_inches="tight")
plt.show()
