"""Model solution of assignment 1: the wrinkling law at a point.

    python tutorials/solutions/s1_wrinkling_law.py [answer.json]

writes the answer (default ``answer_1.json`` in the current folder) and runs the checker on it.
"""
import json
import sys
from pathlib import Path

import numpy as np

from skwrinkle.materials import STATE_NAMES, Wrinkling, wrinkle_state

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402

E, NU, T = 3500.0, 0.3, 0.01
PENALTIES = (1e-1, 1e-2, 1e-3, 1e-4, 1e-5)


def answer(small: bool = False) -> dict:
    eps, g = 1e-3, 2e-3
    over_contracted = np.array([[eps], [-eps], [0.0]])     # stretch with extra lateral contraction
    pure_shear = np.array([[0.0], [0.0], [g]])
    states, sigma1, sigma2, shear = [], [], [], []
    for P in PENALTIES:
        material = Wrinkling(E, NU, T, P)
        r = wrinkle_state(material, over_contracted)
        states.append(STATE_NAMES[r.state[0]])
        sigma1.append(float(r.stress[0, 0] / (E * eps)))
        sigma2.append(float(r.stress[1, 0] / (E * eps)))
        s = wrinkle_state(material, pure_shear)
        shear.append(float(T * s.stress[2, 0] / (E * T * g / 4)))      # N_xy / (E t g / 4)
    small_P = np.array(PENALTIES[-3:])
    slope = float(np.polyfit(small_P, np.array(shear[-3:]) - 1.0, 1)[0])
    limit = float(np.polyval(np.polyfit(small_P, sigma1[-3:], 1), 0.0))   # extrapolate P -> 0
    taut = Wrinkling(E, NU, T, 1e-3)
    taut_shear = float(taut.G * g / (E * g / 4))
    return {"E": E, "nu": NU, "P": list(PENALTIES), "uniaxial_state": states,
            "uniaxial_sigma1_ratio": sigma1, "uniaxial_sigma2_ratio": sigma2,
            "shear_ratio": shear, "shear_slope": slope, "uniaxial_limit": limit,
            "taut_shear_ratio": taut_shear}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_1.json")
    path.write_text(json.dumps(answer(), indent=1))
    report = check.check(1, path)
    print(report)
    sys.exit(0 if report.passed else 1)
