# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 1 — The wrinkling law at a point
#
# *Read first: Tutorial 1, sections 1–2.*
#
# In the wrinkled state the penalty-parameter law replaces the plane-stress compliance,
# in the principal frame (1 = tension), by
#
# $$ S^*_{11} = \frac1E,\quad S^*_{12} = -\frac{\nu}{E},\quad S^*_{22} = \frac{1}{PE},\quad
#    S^*_{66} = \frac{1}{PG}, \qquad D^* = (S^*)^{-1}. $$
#
# ## Task
#
# With $E = 3500$ MPa, $\nu = 0.3$, $t = 0.01$ mm and the penalty parameters
# $P = 10^{-1}, 10^{-2}, \dots$ (at least three, at least one $\le 10^{-3}$):
#
# 1. For the strain $\varepsilon = (\varepsilon_{xx}, \varepsilon_{yy}, \gamma_{xy}) =
#    (\epsilon, -\epsilon, 0)$, $\epsilon = 10^{-3}$ (a stretch with more lateral
#    contraction than Poisson's), report the state of the point and
#    $\sigma_{xx}/(E\epsilon)$ and $\sigma_{yy}/(E\epsilon)$ for each $P$.
# 2. Derive by hand the limit of $\sigma_{xx}/(E\epsilon)$ as $P \to 0$ and report it.
#    Why is it not $1/(1-\nu^2)$?
# 3. For pure shear $\varepsilon = (0, 0, g)$, $g = 2\cdot 10^{-3}$, report
#    $N_{xy}/(E t g/4)$ for each $P$, and the slope of $N_{xy}/(Etg/4) - 1$ against $P$
#    for small $P$ (fit it). Derive the slope by hand and compare.
# 4. Report the same ratio for a *taut* membrane, $G g/(E g/4)$.
#
# Write the answer as a JSON object with the keys `nu`, `P` (list), `uniaxial_state`
# (list of 'taut' / 'wrinkled' / 'slack'), `uniaxial_sigma1_ratio`,
# `uniaxial_sigma2_ratio`, `shear_ratio` (lists, one entry per P), `shear_slope`,
# `uniaxial_limit`, `taut_shear_ratio`, and check it:
#
#     python tutorials/assignments/check.py 1 answer_1.json
#
# ## Hints
#
# * `skwrinkle.materials.wrinkle_state(Wrinkling(E, nu, t, P), strain)` evaluates the
#   law for strains of shape (3, n); `.stress` is σ in MPa (multiply by t for N_xy),
#   `.state` indexes `STATE_NAMES`. Or implement $D^*$ yourself — better still, both.
# * In the principal frame the wrinkled stiffness is
#   $D^*_{11} = E/(1-P\nu^2)$, $D^*_{12} = P\nu E/(1-P\nu^2)$,
#   $D^*_{22} = PE/(1-P\nu^2)$ (invert the 2 × 2 block of $S^*$).
# * In pure shear the principal strains are $\pm g/2$ at 45°, and
#   $N_{xy} = t(\sigma_1 - \sigma_2)/2$.

# %%
import json

import numpy as np

from skwrinkle.materials import STATE_NAMES, Wrinkling, wrinkle_state

E, NU, T = 3500.0, 0.3, 0.01
PENALTIES = [1e-1, 1e-2, 1e-3, 1e-4]

answer = {"nu": NU, "P": PENALTIES}
# TODO: fill uniaxial_state, uniaxial_sigma1_ratio, uniaxial_sigma2_ratio, shear_ratio,
#       shear_slope, uniaxial_limit and taut_shear_ratio
raise NotImplementedError("assignment 1: compute the answer, then remove this line")

with open("answer_1.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
import check  # noqa: E402  (check.py, next to this file)

print(check.check(1, answer))

# %% [markdown]
# ## Look at your answer
#
# How the stresses of the wrinkled point and the shear stiffness move with $P$.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
ax.semilogx(answer["P"], answer["uniaxial_sigma1_ratio"], "o-", label=r"$\sigma_{xx}/(E\epsilon)$")
ax.semilogx(answer["P"], answer["uniaxial_sigma2_ratio"], "s-", label=r"$\sigma_{yy}/(E\epsilon)$")
ax.semilogx(answer["P"], answer["shear_ratio"], "^-", label=r"$N_{xy}/(Etg/4)$")
ax.set_xlabel("penalty parameter $P$")
ax.legend()
fig.savefig("answer_1.png", dpi=100, bbox_inches="tight")
plt.show()
