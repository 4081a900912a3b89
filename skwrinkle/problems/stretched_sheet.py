r"""Wrinkling with bending: the stretched clamped sheet (VERIFICATION.md §6.1), with the
Cerda-Mahadevan scaling of its wrinkle wavelength.

**Set-up.** The sheet of Healey, Li & Cheng (J. Nonlinear Sci. 2013) as in the G+Smo
benchmark ``benchmark_Wrinkling`` (Verhelst et al., CAD 2021, Fig. 12), scaled to linear
elasticity: L x W = 280 x 140 mm (L/W = 2), W/t = 1000 (t = 0.14 mm), Young's modulus
:math:`E = 6(C_{10} + C_{01})` = 1.3158 MPa (the small-strain modulus of their
Mooney-Rivlin law) and :math:`\nu` = 0.49 (nearly incompressible; 1/2 itself is outside
the plane-stress law's range). The ends x = 0, L are clamped (w = w_x = w_y = 0, v = 0)
and pulled apart, u = :math:`\mp\gamma L/2`, to the nominal strain :math:`\gamma` = 0.08;
the long edges y = ±W/2 are free. The clamps stop the Poisson contraction, which puts
the middle of the sheet in transverse compression: it wrinkles along x.

Half model x in [0, L/2] with the mirror plane x = L/2 (u = 0, w_x = 0); the full
width, so that the wrinkles may be even or odd about the centre line. Uniform mesh of
right triangles, ``elements_per_wavelength`` elements per Cerda-Mahadevan wavelength.

**Reference.** Cerda & Mahadevan (PRL 90, 2003), a scaling for wrinkles well inside the
window where they exist (linear buckling puts the onset here at about
:math:`\gamma` = 0.017-0.019):

.. math::  \lambda = \frac{(2\pi L t)^{1/2}}{[3(1-\nu^2)\gamma]^{1/4}} .

The wavelength is measured across the width at mid-length, x = L/2: the profile w(y)
is split into lobes (:func:`skwrinkle.postprocess.wrinkle_metrics`), and the wavelength
is twice the mean distance between neighbouring lobe peaks.

The sheet has many stable wrinkle patterns at one stretch, and the quasi-static run
keeps, by and large, the number of lobes it formed at the onset: far above the onset
(thin sheets) it lags behind the scaling.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import MeshTri

from ..imperfections import random_imperfection
from ..materials import Elastic
from ..postprocess import WrinkleMetrics, wrinkle_metrics
from ..shell import ShellModel, shell_model
from ..solvers import LinearSolver, LoadPath, Stabilisation, System, load_stepping

LENGTH, WIDTH = 280.0, 140.0
YOUNG = 6 * (6.21485502e-2 + 15.8114570e-2)       # MPa, from C10, C01 in Pa x 1e-6
NU = 0.49
SLENDERNESS = 1000.0                               # W/t
STRAIN = 0.08                                      # nominal strain gamma
IMPERFECTION = 1e-4                                # random heights, fraction of t
SEED = 1


def cerda_mahadevan_wavelength(length, thickness, strain, nu):
    r""":math:`\lambda = (2\pi L t)^{1/2} / [3(1-\nu^2)\gamma]^{1/4}`."""
    return np.sqrt(2 * np.pi * length * thickness) / (3 * (1 - nu**2) * strain) ** 0.25


@dataclass
class Sheet:
    """The half sheet, ready to solve, and how to measure its wrinkles."""

    model: ShellModel
    system: System
    length: float
    width: float
    thickness: float
    strain: float

    @property
    def wavelength_reference(self) -> float:
        return cerda_mahadevan_wavelength(self.length, self.thickness, self.strain,
                                          self.model.material.nu)

    def mid_length_profile(self, x, points: int = 1601):
        """y and w(y) (from w0) across the width at mid-length x = L/2."""
        y = np.linspace(-self.width / 2, self.width / 2, points)
        xy = np.vstack([np.full_like(y, self.length / 2), y])
        return y, self.model.deflection_at(x, xy, total=False)

    def metrics(self, x) -> WrinkleMetrics:
        return wrinkle_metrics(*self.mid_length_profile(x))


def stretched_sheet(slenderness=SLENDERNESS, strain=STRAIN, *, length=LENGTH, width=WIDTH,
                    young=YOUNG, nu=NU, elements_per_wavelength=7.0, imperfection=IMPERFECTION,
                    seed=SEED) -> Sheet:
    """The half sheet of the module docstring with a random imperfection of
    ``imperfection`` t (uniform heights on the interior vertices, seeded)."""
    thickness = width / slenderness
    h = cerda_mahadevan_wavelength(length, thickness, strain, nu) / elements_per_wavelength
    nx, ny = int(np.ceil(length / 2 / h)), int(np.ceil(width / h))
    mesh = MeshTri.init_tensor(np.linspace(0.0, length / 2, nx + 1),
                               np.linspace(-width / 2, width / 2, ny + 1)).with_defaults()
    w0 = random_imperfection(mesh, imperfection * thickness, np.random.default_rng(seed))
    model = shell_model(mesh, Elastic(young, nu, thickness), w0=w0)
    fixed, prescribed = model.constraints({
        "left": {"support": "clamped", "u": -strain * length / 2, "v": 0.0},
        "right": {"u": 0.0, "w_x": 0.0}})                        # the mirror plane x = L/2
    system = System(model.ndofs, model.internal, model.zeros(), fixed, prescribed,
                    mass=model.lumped_mass(), energy=model.strain_energy)
    return Sheet(model, system, length, width, thickness, strain)


def stabilised_path(sheet: Sheet, solver="scipy", **options) -> LoadPath:
    """The stabilised run (ABAQUS-like defaults) from the flat, stress-free sheet, in
    increments of at most 5 % of the stretch: new lobes appear during the stretch
    (secondary instabilities), and longer increments make Newton fail there, after
    which raised damping can hold the state too far from equilibrium to be released."""
    options = {"increment": 0.05, "max_increment": 0.05, **options}
    return load_stepping(sheet.system, stabilisation=Stabilisation(), solver=LinearSolver(solver),
                         **options)
