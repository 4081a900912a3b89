"""Model solution of assignment 3: convergence of the DKT plate.

    python tutorials/solutions/s3_dkt_plate.py [answer.json]

writes the answer (default ``answer_3.json`` in the current folder) and checks it.
"""
import json
import sys
from pathlib import Path

import numpy as np
from skfem import Basis, BilinearForm, ElementTriP1, LinearForm, MeshTri, condense, solve
from skfem.helpers import ddot, sym_grad, trace

from skwrinkle.elements import ElementTriDKT, deflection_at
from skwrinkle.materials import Elastic

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402

MATERIAL = Elastic(E=3500.0, nu=0.3, t=0.01)


@BilinearForm
def bending(beta, gamma, w):
    # D_b [(1 - nu) kappa(beta) : kappa(gamma) + nu tr kappa(beta) tr kappa(gamma)]
    Db, nu = MATERIAL.bending_stiffness, MATERIAL.nu
    kb, kg = sym_grad(beta), sym_grad(gamma)
    return Db * ((1 - nu) * ddot(kb, kg) + nu * trace(kb) * trace(kg))


@LinearForm
def unit_pressure(v, w):
    return 1.0 * v


def centre_deflection(refine: int) -> tuple[float, float]:
    """(mesh size, w D_b/(q a^4) at the centre) of the simply supported unit square."""
    mesh = MeshTri.init_symmetric().refined(refine).with_defaults()
    basis = Basis(mesh, ElementTriDKT(), intorder=2)
    K = bending.assemble(basis)
    f = basis.zeros()
    f[basis.nodal_dofs[0]] = unit_pressure.assemble(Basis(mesh, ElementTriP1(), intorder=2))
    fixed = np.concatenate([basis.get_dofs(["left", "right"]).all(["w", "w_y"]),
                            basis.get_dofs(["top", "bottom"]).all(["w", "w_x"])])
    x = solve(*condense(K, f, D=fixed))
    w = deflection_at(mesh, x[basis.nodal_dofs], np.array([[0.5], [0.5]]))[0]
    return float(mesh.param()), float(w * MATERIAL.bending_stiffness)


def answer(small: bool = False) -> dict:
    refinements = (2, 3, 4) if small else (1, 2, 3, 4, 5)
    h, w = zip(*(centre_deflection(r) for r in refinements))
    errors = np.abs(np.array(w) / check.DKT_REFERENCE["simply supported"] - 1)
    rate = float(np.polyfit(np.log(h), np.log(errors), 1)[0])
    return {"support": "simply supported", "mesh_size": list(h), "w_centre_normalised": list(w),
            "rate": rate}


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_3.json")
    path.write_text(json.dumps(answer(), indent=1))
    report = check.check(3, path)
    print(report)
    sys.exit(0 if report.passed else 1)
