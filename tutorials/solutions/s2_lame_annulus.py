"""Model solution of assignment 2: the wrinkled radius of the Lamé annulus.

    python tutorials/solutions/s2_lame_annulus.py [answer.json]

writes the answer (default ``answer_2.json`` in the current folder) and checks it.
"""
import json
import sys
from pathlib import Path

from skwrinkle.problems.annulus import LameAnnulus, wrinkled_radius

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402


def answer(small: bool = False) -> dict:
    divisions = (6, 12, 24) if small else (10, 20, 40, 80)
    mesh_size, measured = [], []
    for n in divisions:
        problem = LameAnnulus(R_in=1.0, R_out=5.0, T_in=4.0, T_out=1.0, radial_divisions=n)
        result, _ = problem.solve(increment=1.0)
        mesh_size.append(problem.mesh_size)
        measured.append(wrinkled_radius(result, problem.R_in))
    return {"R_in": problem.R_in, "R_out": problem.R_out, "T_in": problem.T_in,
            "T_out": problem.T_out, "onset_ratio": problem.onset_ratio,
            "L_exact": problem.wrinkled_radius_exact, "mesh_size": mesh_size,
            "L_measured": measured}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_2.json")
    path.write_text(json.dumps(answer(), indent=1))
    report = check.check(2, path)
    print(report)
    sys.exit(0 if report.passed else 1)
