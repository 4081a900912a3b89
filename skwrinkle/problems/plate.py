r"""Square DKT plates with known answers: the verification plate under end shortening
(Koiter's post-buckling), and the sheared sheet the shell and solver benchmarks time.

**The simply supported plate under end shortening.** Square a x a, thickness t, E,
:math:`\nu`; all edges simply supported (w = 0 and the slope along the edge = 0) and
held straight: the loaded edges x = 0, a have a uniform prescribed u (end shortening
:math:`\Delta`), the unloaded edges y = 0, a have a uniform v (y = 0 held, y = a tied
and unloaded: free to move in-plane with zero resultant); no shear traction anywhere.
Before buckling the stress is uniaxial and uniform, :math:`\sigma = E\varepsilon` with
:math:`\varepsilon = \Delta/a`, and the plate buckles at

.. math::  \sigma_{cr} = \frac{4\pi^2 D}{a^2 t}, \qquad \varepsilon_{cr} = \sigma_{cr}/E .

*Reference: Koiter's initial post-buckling = Marguerre's one-term solution.* The
buckling mode :math:`w = W\sin(\pi x/a)\sin(\pi y/a)` is exact, and the stress
function it drives, :math:`F = \tfrac{EW^2}{32}(\cos 2\pi x/a + \cos 2\pi y/a) -
\tfrac12\bar\sigma y^2`, meets every boundary condition above (zero shear, straight
edges, zero resultant on the unloaded ones), so the one-term Galerkin solution is
Koiter's second-order field, exact as :math:`\varepsilon \to \varepsilon_{cr}`:

.. math::  \frac{\bar\sigma}{\sigma_{cr}} = 1 + \frac12\Big(\frac{\varepsilon}
           {\varepsilon_{cr}} - 1\Big), \qquad
           \Big(\frac{W}{t}\Big)^2 = \frac{4}{3(1-\nu^2)}\Big(\frac{\varepsilon}
           {\varepsilon_{cr}} - 1\Big)

(post-buckling stiffness half the pre-buckling one). Far past buckling the higher
modes matter and the one-term values are only close (``tests/test_postbuckling.py``).

**The sheared sheet.** A 500 x 500 mm sheet (t = 10 um, E = 3500 MPa) sheared by its
top edge (u, v prescribed, w = 0 on the boundary), with a seeded random imperfection
of 1e-4 t: a local-model-like problem at the wrinkling onset, of any size.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import MeshQuad, MeshTri

from ..imperfections import random_imperfection
from ..materials import Elastic
from ..shell import ShellModel, Tied, shell_model, tie
from ..solvers import LinearSolver, LoadPath, Stabilisation, System, load_stepping

SIDE, THICKNESS, YOUNG, NU = 100.0, 1.0, 7.0e4, 0.3
MESH_REFINEMENTS = 3                  # union-jack square refined 3 times: 16 x 16 squares
FINAL_STRAIN_OVER_CRITICAL = 2.5      # the end shortening at load factor 1
IMPERFECTION = 1e-4                   # random heights, fraction of t (the paper's 0.01 %)
SEED = 1
STEPPING = dict(increment=0.1)
MATERIAL = Elastic(YOUNG, NU, THICKNESS)
SIGMA_CR = 4 * np.pi**2 * MATERIAL.bending_stiffness / (SIDE**2 * THICKNESS)
EPS_CR = SIGMA_CR / YOUNG


def marguerre_stress(strain_ratio):
    r""":math:`\bar\sigma/\sigma_{cr}` of the one-term solution at :math:`\varepsilon/\varepsilon_{cr}`."""
    return 1.0 + 0.5 * (strain_ratio - 1.0)


def marguerre_deflection_squared(strain_ratio):
    """(W/t)^2 of the one-term solution."""
    return 4.0 / (3.0 * (1.0 - NU**2)) * (strain_ratio - 1.0)


@dataclass
class Plate:
    """The plate under end shortening, ready to solve."""

    model: ShellModel        # with its imperfection w0
    tied: Tied               # the unloaded edge y = a held straight
    system: System           # on the tied dofs; load factor 1 = the final end shortening
    fixed: np.ndarray        # fixed dofs of the untied model (for linear buckling)

    def full(self, y):
        return self.tied.full(y)

    def centre_deflection(self, y) -> float:
        """W: the deflection (from w0) at the centre of the plate [mm]."""
        return float(self.model.deflection_at(self.full(y), [[SIDE / 2], [SIDE / 2]],
                                              total=False)[0])

    def mean_stress(self, y) -> float:
        r""":math:`\bar\sigma` = the force on the loaded edge x = a over its area a t [MPa]."""
        mesh = self.model.mesh
        edge = np.unique(mesh.facets[:, mesh.boundaries["right"]])
        f, _ = self.model.internal(self.full(y))
        return float(-f[self.model.dofs.u[edge]].sum() / (SIDE * THICKNESS))


def plate_mesh(refinements=MESH_REFINEMENTS) -> MeshTri:
    """Union-jack square refined ``refinements`` times: 2^(refinements + 1) squares a side."""
    return MeshTri.init_sqsymmetric().refined(refinements).scaled((SIDE, SIDE)).with_defaults()


def square_plate(w0=None, refinements=MESH_REFINEMENTS) -> Plate:
    """The plate of the module docstring with the initial deflection w0 (per-vertex
    (3, nvertices) values; None: perfectly flat)."""
    return plate_on(plate_mesh(refinements), w0=w0)


def plate_on(mesh, shell: str = "dkt", w0=None) -> Plate:
    """The plate of the module docstring on ``mesh`` (a SIDE x SIDE square with the
    boundaries left, right, bottom, top) with the shell family ``shell``."""
    model = shell_model(mesh, MATERIAL, w0=w0, shell=shell)
    shortening = FINAL_STRAIN_OVER_CRITICAL * EPS_CR * SIDE
    fixed, prescribed = model.constraints({
        "left": {"support": "simply_supported", "u": 0.0},
        "right": {"support": "simply_supported", "u": -shortening},
        "bottom": {"support": "simply_supported", "v": 0.0},
        "top": "simply_supported"})
    top = np.unique(mesh.facets[:, mesh.boundaries["top"]])
    tied = tie(model, [model.dofs.v[top]])
    system = System(tied.ndofs, tied.internal, np.zeros(tied.ndofs), tied.index(fixed), prescribed,
                    mass=tied.reduce(model.lumped_mass()),
                    energy=lambda y: model.strain_energy(tied.full(y)))
    return Plate(model, tied, system, fixed)


def random_plate(amplitude=IMPERFECTION, seed=SEED, refinements=MESH_REFINEMENTS) -> Plate:
    """The plate with random heights of ``amplitude`` t on the interior vertices."""
    w0 = random_imperfection(plate_mesh(refinements), amplitude * THICKNESS,
                             np.random.default_rng(seed))
    return square_plate(w0, refinements)


def stabilised_path(plate: Plate, solver="scipy", **options) -> LoadPath:
    """The stabilised run with the ABAQUS-like defaults (eta = 2e-4, tolerance 0.05) and
    load increments of 0.1 (``STEPPING``); ``options`` go to ``load_stepping``."""
    return load_stepping(plate.system, stabilisation=Stabilisation(), solver=LinearSolver(solver),
                         **STEPPING, **options)


# ---------------------------------------------------------------------------- sheared sheet

SHEARED_SIDE = 500.0


def sheared_cells_for(target: int, in_plane: str) -> int:
    """Cells per side of the n x n x 2 triangle mesh of the sheared sheet with about
    ``target`` unknowns."""
    # P1: 5 (n + 1)^2; P2: 5 (n + 1)^2 + 2 (3 n^2 + 2 n)
    per_cell = 5.0 if in_plane == "P1" else 11.0
    return max(4, int(round(np.sqrt(target / per_cell))))


def sheared_sheet(target: int, in_plane: str = "P1", shell: str = "dkt"):
    """The sheared sheet with about ``target`` unknowns: (model, free dofs, x with the
    boundary values at load factor 0.01, the wrinkling onset). ``shell="mitc4"``: on
    n x n quadrilaterals with the same nodes and imperfection (``in_plane`` is then Q1)."""
    n = sheared_cells_for(target, in_plane if shell == "dkt" else "P1")
    grid = np.linspace(0.0, SHEARED_SIDE, n + 1)
    mesh = (MeshTri if shell == "dkt" else MeshQuad).init_tensor(grid, grid).with_defaults()
    material = Elastic(3500.0, 0.3, 0.01)
    rng = np.random.default_rng(2006)
    w0 = np.zeros((3, mesh.nvertices))
    w0[0, mesh.interior_nodes()] = 1e-4 * material.t * rng.uniform(-1, 1, mesh.interior_nodes().size)
    model = (shell_model(mesh, material, in_plane, w0=w0) if shell == "dkt"
             else shell_model(mesh, material, w0=w0, shell=shell))
    fixed, values = model.constraints({"bottom": {"u": 0.0, "v": 0.0, "w": 0.0},
                                       "top": {"u": 1.0, "v": 0.2, "w": 0.0},
                                       "left": {"w": 0.0}, "right": {"w": 0.0}})
    free = np.setdiff1d(np.arange(model.ndofs), fixed)
    x = model.zeros()
    x[fixed] = 0.01 * values
    return model, free, x
