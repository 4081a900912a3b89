"""Write examples/trapezoid.msh, the mesh trapezoid.geo makes in Gmsh, without Gmsh: the
trapezoid A(0, 0), B(400, 0), C(320, 240), D(0, 300) mm as a structured grid of
quadrilaterals (transfinite in Gmsh), 20 cells along the foot and 12 up the luff, with
the physical curves foot (AB), leech (BC), head (CD, less the pin), pin (the middle fifth
of CD), luff (DA), the physical point peak (C) and the physical surface panel.

    python examples/make_trapezoid_msh.py [CELLS_ALONG CELLS_UP]
"""
import sys
from pathlib import Path

import numpy as np
from skfem import MeshQuad1

from skwrinkle.meshes.gmsh import write_gmsh

CORNERS = np.array([[0.0, 0.0], [400.0, 0.0], [320.0, 240.0], [0.0, 300.0]])   # A, B, C, D


def trapezoid(along: int = 20, up: int = 12) -> MeshQuad1:
    """The grid on the unit square mapped bilinearly onto ABCD; names tagged on the square
    (xi along AB and DC, eta along AD and BC); ``along`` a multiple of 10 so the pin is
    an even number of facets with a node at its middle."""
    if along % 10:
        raise ValueError(f"along = {along} must be a multiple of 10")
    square = MeshQuad1.init_tensor(np.linspace(0, 1, along + 1), np.linspace(0, 1, up + 1))
    tol = 1e-9
    square = square.with_boundaries({
        "foot": lambda x: x[1] < tol,
        "leech": lambda x: x[0] > 1 - tol,
        "luff": lambda x: x[0] < tol,
        "pin": lambda x: (x[1] > 1 - tol) & (np.abs(x[0] - 0.5) < 0.1),
        "head": lambda x: (x[1] > 1 - tol) & (np.abs(x[0] - 0.5) > 0.1),
    })
    xi, eta = square.p
    A, B, C, D = CORNERS
    p = (np.outer(A, (1 - xi) * (1 - eta)) + np.outer(B, xi * (1 - eta))
         + np.outer(C, xi * eta) + np.outer(D, (1 - xi) * eta))
    return MeshQuad1(p, square.t, _boundaries=square.boundaries)


if __name__ == "__main__":
    sizes = [int(a) for a in sys.argv[1:3]] or [20, 12]
    path = write_gmsh(trapezoid(*sizes), Path(__file__).parent / "trapezoid.msh",
                      points={"peak": tuple(CORNERS[2])}, surface="panel")
    print(f"wrote {path}")
