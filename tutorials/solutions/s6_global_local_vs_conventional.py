"""Model solution of assignment 6: global/local against the conventional shell analysis.

    python tutorials/solutions/s6_global_local_vs_conventional.py [answer.json]

writes the answer (default ``answer_6.json`` in the current folder), a figure of the
profiles next to it, and checks the answer.
"""
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from skwrinkle.globallocal import (LocalOptions, conventional_model, local_model, solve_conventional,
                                   solve_local)
from skwrinkle.problems.corner import solve_global

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402


def compare(global_result, density: int) -> tuple[dict, object, object]:
    """Local (LBC1, the assignment's patch) and conventional analyses at one density."""
    with warnings.catch_warnings():            # stability warnings are reported, not raised
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        local = local_model(global_result, LocalOptions(density=density, size=check.COMPARISON_SIZE))
        local_result = solve_local(local)
        t1 = time.perf_counter()
        conventional = conventional_model(global_result.problem, density)
        conventional_result = solve_conventional(conventional, local.boundary.region.aa_line())
        t2 = time.perf_counter()
    h_local = local_result.metrics().max_height * 1e3
    h_conv = conventional_result.metrics().max_height * 1e3
    entry = {"density": density,
             "local": {"dofs": int(local.parts.ndofs), "max_abs_w_AA_um": h_local,
                       "seconds": t1 - t0},
             "conventional": {"dofs": int(conventional.parts.ndofs), "max_abs_w_AA_um": h_conv,
                              "seconds": t2 - t1},
             "height_difference_percent": 100 * abs(h_local - h_conv) / h_conv,
             "dof_ratio": conventional.parts.ndofs / local.parts.ndofs}
    return entry, local_result, conventional_result


def answer(small: bool = False, figure: Path | None = None) -> dict:
    g = solve_global(check.comparison_problem())
    densities = (1,) if small else (1, 2)
    comparisons, profiles = [], []
    for density in densities:
        entry, local_result, conventional_result = compare(g, density)
        comparisons.append(entry)
        profiles.append((density, local_result, conventional_result))
    if figure is not None:
        import matplotlib.pyplot as plt

        from skwrinkle import plotting
        fig, axes = plt.subplots(len(profiles), 1, figsize=(8, 3.5 * len(profiles)), squeeze=False,
                                 constrained_layout=True)
        for ax, (density, lr, cr) in zip(axes[:, 0], profiles):
            plotting.profile(lr.line.s, lr.w_line, ax, label=f"global/local, density {density}")
            plotting.profile(cr.line.s, cr.w_line, ax, label=f"conventional, density {density}")
        plotting.save_figure(fig, figure)
    return {"problem": check.COMPARISON, "size_mm": check.COMPARISON_SIZE,
            "comparisons": comparisons}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_6.json")
    path.write_text(json.dumps(answer(figure=path.with_suffix(".png")), indent=1, default=float))
    report = check.check(6, path)
    print(report)
    sys.exit(0 if report.passed else 1)
