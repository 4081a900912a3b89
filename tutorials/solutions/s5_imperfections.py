"""Model solution of assignment 5: imperfection sensitivity of the local wrinkles.

    python tutorials/solutions/s5_imperfections.py [answer.json]

writes the answer (default ``answer_5.json`` in the current folder) and checks it.
"""
import json
import sys
import warnings
from pathlib import Path

from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.problems.corner import solve_global

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402


def runs_to_make(small: bool):
    """(amplitude as a fraction of t, seed): decades of amplitude at seed 0, then other
    seeds at the largest amplitude (the quickest to solve: the larger the imperfection,
    the smoother the loss of stability) and, in full, at the paper's 1e-4 too."""
    amplitudes = (1e-4, 1e-3, 1e-2) if small else (1e-5, 1e-4, 1e-3, 1e-2)
    seeds = (1, 2) if small else (1, 2, 3, 4)
    runs = [(a, 0) for a in amplitudes] + [(amplitudes[-1], s) for s in seeds]
    return runs if small else runs + [(1e-4, s) for s in seeds]


def answer(small: bool = False, global_result=None) -> dict:
    problem = check.classroom_problem()
    g = solve_global(problem) if global_result is None else global_result
    density = 1 if small else 2
    runs = []
    for amplitude, seed in runs_to_make(small):
        model = local_model(g, LocalOptions(density=density, imperfection=amplitude, seed=seed))
        with warnings.catch_warnings():        # the stability check may warn; it is reported
            warnings.simplefilter("ignore")
            result = solve_local(model)
        w_min, w_max = result.summary()["w_range_um"]
        runs.append({"amplitude": amplitude, "seed": seed, "max_abs_w_um": max(-w_min, w_max),
                     "w_min_um": w_min, "w_max_um": w_max, "stable": result.path.stable})
    heights = [r["max_abs_w_um"] for r in runs]
    return {"thickness": problem.thickness, "density": density, "runs": runs,
            "height_depends_on_amplitude": max(heights) > 1.1 * min(heights)}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_5.json")
    path.write_text(json.dumps(answer(), indent=1))
    report = check.check(5, path)
    print(report)
    sys.exit(0 if report.passed else 1)
