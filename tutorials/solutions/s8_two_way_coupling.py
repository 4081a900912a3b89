"""Model solution of assignment 8: the two-way global/local coupling.

    python tutorials/solutions/s8_two_way_coupling.py [answer.json]

writes the answer (default ``answer_8.json`` in the current folder), the convergence
plot next to it, and checks the answer.
"""
import json
import sys
import warnings
from pathlib import Path

import numpy as np

from skwrinkle.globallocal import (CouplingOptions, LocalOptions, ShellLocal, iterative_coupling,
                                   local_model, mixed_model, solve_local)
from skwrinkle.problems.corner import solve_global

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402

TOLERANCE = 1e-8


def answer(small: bool = False, figure: Path | None = None) -> dict:
    """One-way and two-way on the comparison problem at density 2 (LM1 is too coarse:
    its shell leaves its branch on the way), the mixed model's residual at the iterate."""
    with warnings.catch_warnings():            # stability warnings are reported, not raised
        warnings.simplefilter("ignore")
        g = solve_global(check.comparison_problem())
        options = LocalOptions(density=check.TWO_WAY_DENSITY, size=check.COMPARISON_SIZE)
        model = local_model(g, options)
        one_way = solve_local(model)
        two_way = iterative_coupling(g, ShellLocal(model, solved=one_way),
                                     CouplingOptions(tolerance=TOLERANCE))
    mismatch = [step.mismatch for step in two_way.history]
    slope = np.polyfit(np.arange(len(mismatch)), np.log(mismatch), 1)[0]
    mixed = mixed_model(g, options, model)
    y = mixed.state_of(g.model, two_way.global_x, two_way.local_x)
    residual = mixed.system.residual_norm(y) / np.linalg.norm(mixed.system.external)
    if figure is not None:
        import matplotlib.pyplot as plt

        from skwrinkle import plotting
        fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
        axes[0].semilogy(np.arange(1, len(mismatch) + 1), mismatch, "o-")
        axes[0].set_xlabel("coupling iteration")
        axes[0].set_ylabel("mismatch on Γ")
        plotting.profile(one_way.line.s, one_way.w_line, axes[1], label="one-way")
        plotting.profile(two_way.local.line.s, two_way.local.w_line, axes[1], label="two-way")
        plotting.save_figure(fig, figure)
    return {"problem": check.COMPARISON, "size_mm": check.COMPARISON_SIZE,
            "density": check.TWO_WAY_DENSITY, "tolerance": TOLERANCE,
            "iterations": two_way.iterations, "mismatch_history": mismatch,
            "ratio_per_iteration": float(np.exp(slope)),
            "gamma_shift_um": float(np.abs(two_way.gamma_displacement
                                           - model.gamma_displacement).max() * 1e3),
            "mixed_residual": float(residual),
            "one_way_max_abs_w_AA_um": one_way.metrics().max_height * 1e3,
            "two_way_max_abs_w_AA_um": two_way.local.metrics().max_height * 1e3}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_8.json")
    path.write_text(json.dumps(answer(figure=path.with_suffix(".png")), indent=1, default=float))
    report = check.check(8, path)
    print(report)
    sys.exit(0 if report.passed else 1)
