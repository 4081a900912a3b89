# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # Assignment 4 — Choose a local region and its boundary conditions
#
# *Read first: Tutorial 4 (sections 1–5) and Tutorial 6.*
#
# You are given the global analysis of the classroom membrane
# (`check.classroom_problem()`: 100 mm square, $t = 5$ µm, $T_1 = 2.25$ N,
# $T_2 = 3$ N; a global mesh of 36 elements a side, so the global element size is
# $h = 100/36 \approx 2.778$ mm). Before a local shell analysis can start, someone has
# to decide *where* and *with what boundary conditions*. That someone is you.
#
# ## Task
#
# 1. Run the global analysis and draw its wrinkle map. Which corner has the largest
#    wrinkled area? (`corner`, 1–4 counter-clockwise from (0, 0).) The load is
#    symmetric, so corners 1 and 3 wrinkle alike, as do corners 2 and 4: when the
#    largest area is at 1 and 3, **either corner 1 or corner 3 is a right answer** (the
#    checker accepts every corner whose wrinkled area is the largest, to 0.1 %), and
#    the steps below are about the corner you chose.
# 2. How far do the fully *wrinkled* elements of that corner reach from the corner,
#    measured along x or y (the largest $|x - x_c|$ or $|y - y_c|$ of their vertices)?
#    (`wrinkled_extent_mm`.)
# 3. Choose the side of a square corner patch that holds them with a margin of **at
#    least two global elements** ($2h$), laid along the global mesh lines (`size_mm`:
#    the side the patch really has). Why a margin, and why along mesh lines?
# 4. Split its interior boundary $\Gamma$ into $\Gamma_T$ and $\Gamma_W$ and report their
#    lengths (`gamma_taut_mm`, `gamma_wrinkled_mm`). Draw the picture of paper Fig. 1b.
# 5. Which LBC do you use, and where does it set $w = 0$ (`lbc`, and `w_fixed_on`:
#    'taut', 'gamma1' or 'all')?
# 6. Test your choice: solve the local model once (LBC1, density 1 or 2) and report
#    max |w| on $\Gamma_W$ divided by max |w| in the region
#    (`max_w_on_gamma_ratio`, optional for the checker). What does the paper's
#    conclusion about LBCs need from this number? Would a bigger patch help?
# 7. `justification`: a few sentences for your instructor.
#
# Check:
#
#     python tutorials/assignments/check.py 4 answer_4.json
#
# ## Hints
#
# * `solve_global(problem)`, `.wrinkled_area_by_corner()`, `.membrane.element_class`
#   (`skwrinkle.membrane.ELEMENT_WRINKLED`), `skwrinkle.problems.corner.quadrant_of`.
# * `skwrinkle.boundaries.corner_patch(mesh, corner, size)` lays a patch along the
#   mesh lines (its `.size` is the real side); `region_from_wrinkles(g, corner,
#   margin=...)` does steps 2–3 for you — do them by hand first, then compare.
# * `local_boundary(region, element_class, density).segments` lists
#   `(name, kind, s_start, s_end)`; `plotting.local_boundaries` draws them.

# %%
import json
import check  # check.py, next to this file: a notebook opened here or the script finds it
from skwrinkle.problems.corner import solve_global

global_result = solve_global(check.classroom_problem())
answer = {}
# TODO: corner, wrinkled_extent_mm, size_mm, gamma_taut_mm, gamma_wrinkled_mm, lbc,
#       w_fixed_on, max_w_on_gamma_ratio (optional), justification
raise NotImplementedError("assignment 4: compute the answer, then remove this line")

with open("answer_4.json", "w") as f:
    json.dump(answer, f, indent=1)

# %% [markdown]
# ## Check
#
# The checker of the command above, from here: it prints PASS, or what is wrong and why.

# %%
print(check.check(4, answer))

# %% [markdown]
# ## Look at your answer
#
# The lengths of your region's boundary: taut and wrinkled parts of $\Gamma$.

# %%
import matplotlib.pyplot as plt  # noqa: E402

fig, ax = plt.subplots(figsize=(5, 3.2))
ax.bar([r"$\Gamma_T$", r"$\Gamma_W$"], [answer["gamma_taut_mm"], answer["gamma_wrinkled_mm"]])
ax.set_ylabel("length [mm]")
ax.set_title(f"corner {answer['corner']}, region {answer['size_mm']:.1f} mm")
fig.savefig("answer_4.png", dpi=100, bbox_inches="tight")
plt.show()
