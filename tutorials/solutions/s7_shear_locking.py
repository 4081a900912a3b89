"""Model solution of assignment 7: shear locking of the bilinear plate quadrilateral.

    python tutorials/solutions/s7_shear_locking.py [answer.json]

writes the answer (default ``answer_7.json`` in the current folder) and checks it.
"""
import json
import sys
from pathlib import Path

import numpy as np
from skfem import Basis, BilinearForm, ElementQuad1, LinearForm, MeshQuad, condense, solve
from skfem.helpers import ddot, dot, grad, trace

from skwrinkle.elements import ElementQuadMindlin, ElementQuadMITC4
from skwrinkle.materials import Elastic
from skwrinkle.shell.forms import sym
from skwrinkle.shell.mitc4_forms import shear

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402

E, NU = check.LOCKING_PLATE["E"], check.LOCKING_PLATE["nu"]


@BilinearForm
def plate(dz, z, w):
    # D_b [(1 - nu) kappa : kappa' + nu tr kappa tr kappa'] + kappa_s G t gamma . gamma'
    kd, kz = sym(grad(dz)), sym(grad(z))
    return (w.Db * ((1 - NU) * ddot(kd, kz) + NU * trace(kd) * trace(kz))
            + w.kGt * dot(shear(dz), shear(z)))


@LinearForm
def unit_pressure(v, w):
    return 1.0 * v


def centre_deflection(cells: int, a_over_t: float, element) -> float:
    """w D/(q a^4) at the centre of the hard simply supported unit square."""
    x = np.linspace(0.0, 1.0, cells + 1)
    mesh = MeshQuad.init_tensor(x, x).with_defaults()
    material = Elastic(E, NU, 1.0 / a_over_t)
    Db = material.bending_stiffness
    kGt = 5.0 / 6.0 * E / (2 * (1 + NU)) * material.t
    basis = Basis(mesh, element, intorder=3)
    f = basis.zeros()
    f[basis.nodal_dofs[0]] = unit_pressure.assemble(Basis(mesh, ElementQuad1(), intorder=3))
    fixed = np.concatenate([basis.get_dofs(["left", "right"]).all(["w", "w_y"]),
                            basis.get_dofs(["top", "bottom"]).all(["w", "w_x"])])
    sol = solve(*condense(plate.assemble(basis, Db=Db, kGt=kGt), f, D=fixed))
    centre = np.argmin(np.linalg.norm(mesh.p - 0.5, axis=0))
    return float(sol[basis.nodal_dofs[0][centre]] * Db)


def answer(small: bool = False) -> dict:
    cells = 8
    ratios = [10.0, 1e2, 1e3, 1e4] if small else [10.0, 1e2, 1e3, 1e4, 1e5]
    full = [centre_deflection(cells, r, ElementQuadMindlin()) for r in ratios]
    mitc = [centre_deflection(cells, r, ElementQuadMITC4()) for r in ratios]
    thin = [k for k, r in enumerate(ratios) if r >= 1e3]
    exponent = float(np.polyfit(np.log([ratios[k] for k in thin]),
                                np.log([full[k] for k in thin]), 1)[0])
    return {"cells": cells, "a_over_t": ratios, "w_full": full, "w_mitc4": mitc,
            "locking_exponent": exponent,
            # 2 components at each of the 4 Gauss points; 4 tying values, each on an edge
            # shared by two elements
            "constraints_per_element_full": 8, "constraints_per_element_mitc4": 2}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_7.json")
    path.write_text(json.dumps(answer(), indent=1))
    report = check.check(7, path)
    print(report)
    sys.exit(0 if report.passed else 1)
