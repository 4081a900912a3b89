r"""The Lamé annulus in tension: the closed-form check of the wrinkling membrane.

An annulus :math:`R_{in} < r < R_{out}` is pulled by radial edge tensions (force per
length) :math:`T_{in}` at the hole and :math:`T_{out}` outside. Linear elasticity gives
:math:`\sigma_{\theta\theta}(R_{in}) \le 0` once
:math:`T_{in}/T_{out} \ge 2R_{out}^2/(R_{out}^2 + R_{in}^2)`; above that, tension-field
theory has a wrinkled zone :math:`R_{in} < r < L` with :math:`\sigma_{\theta\theta} = 0`,
:math:`r N_{rr} = T_{in} R_{in}`, and

.. math::  L = \frac{R_{out}^2}{T_{in} R_{in}}
           \left[T_{out} - \sqrt{T_{out}^2 - T_{in}^2 R_{in}^2 / R_{out}^2}\right].

The problem is statically determinate, so L depends neither on E nor on ν. A quarter
annulus with symmetry conditions is modelled.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import MeshQuad, MeshTri

from .._compat import renamed_keyword
from ..materials import WRINKLED, Wrinkling
from ..membrane import MembraneModel, MembraneResult, boundary_dofs, edge_load, membrane_model
from ..solvers import LoadPath, System, load_stepping

__all__ = ["LameAnnulus", "wrinkled_radius"]


@dataclass(frozen=True)
class LameAnnulus:
    """Quarter annulus under radial edge tensions; sizes in mm, tensions in N/mm."""

    R_in: float = 1.0
    R_out: float = 5.0
    T_in: float = 4.0
    T_out: float = 1.0
    material: Wrinkling = Wrinkling(E=1000.0, nu=0.3, t=1.0, P=1e-3)
    radial_divisions: int = 40
    element: str = "P1"

    def __post_init__(self):
        if not 0 < self.R_in < self.R_out:
            raise ValueError(f"need 0 < R_in < R_out, got R_in = {self.R_in}, R_out = {self.R_out}")
        if not (self.T_in > 0 and self.T_out > 0):
            raise ValueError(f"T_in and T_out must be > 0, got {self.T_in}, {self.T_out}")
        if self.T_in * self.R_in > self.T_out * self.R_out:
            raise ValueError("T_in R_in must not exceed T_out R_out: the wrinkled zone "
                             "would reach the outer edge")
        if self.radial_divisions < 2:
            raise ValueError(f"radial_divisions must be >= 2, got {self.radial_divisions}")

    @property
    def onset_ratio(self) -> float:
        """Tension ratio T_in/T_out at which wrinkling starts at the hole."""
        return 2 * self.R_out**2 / (self.R_out**2 + self.R_in**2)

    @property
    def wrinkled_radius_exact(self) -> float:
        """Tension-field radius L of the wrinkled zone (R_in when taut)."""
        if self.T_in / self.T_out <= self.onset_ratio:
            return self.R_in
        a = self.T_in * self.R_in
        return self.R_out**2 * (self.T_out - np.sqrt(self.T_out**2 - (a / self.R_out)**2)) / a

    @property
    def mesh_size(self) -> float:
        return (self.R_out - self.R_in) / self.radial_divisions

    def mesh(self):
        """Polar-grid quarter annulus with boundaries inner, outer, xsym (x = 0), ysym (y = 0)."""
        n_r = self.radial_divisions
        n_t = max(4, int(np.ceil(0.5 * np.pi * self.R_out / self.mesh_size / 3)))
        base = MeshQuad if self.element == "Q1" else MeshTri
        m = base.init_tensor(np.linspace(self.R_in, self.R_out, n_r + 1),
                             np.linspace(0.0, 0.5 * np.pi, n_t + 1))
        r, th = m.p
        m = base(np.array([r * np.cos(th), r * np.sin(th)]), m.t)
        radius = lambda x: np.hypot(x[0], x[1])  # noqa: E731
        tol, h = 1e-9 * self.R_out, self.mesh_size
        return m.with_boundaries({
            "inner": lambda x: radius(x) < self.R_in + 0.25 * h,
            "outer": lambda x: radius(x) > self.R_out - 0.25 * h,
            "xsym": lambda x: np.abs(x[0]) < tol,
            "ysym": lambda x: np.abs(x[1]) < tol,
        })

    def model(self) -> MembraneModel:
        return membrane_model(self.mesh(), self.material, self.element)

    def system(self, model: MembraneModel) -> System:
        """Dead radial tensions on the edges; symmetry u = 0 on x = 0 and v = 0 on y = 0."""
        b = model.basis

        def radial(T):
            return lambda x: T * x / np.hypot(x[0], x[1])

        f = edge_load(b, "outer", radial(self.T_out)) + edge_load(b, "inner", radial(-self.T_in))
        fixed = np.concatenate([boundary_dofs(b, "xsym", ("u",)), boundary_dofs(b, "ysym", ("v",))])
        return System(model.ndofs, model.internal, f, fixed)

    def solve(self, *, solver=None, solve=None, **stepping) -> tuple[MembraneResult, LoadPath]:
        """Load stepping with the linear ``solver`` (``solve=`` is its old name) and the
        options ``stepping`` of :func:`skwrinkle.solvers.load_stepping`."""
        solver = renamed_keyword(solver, solve, new="solver", old="solve", where="LameAnnulus.solve")
        model = self.model()
        path = load_stepping(self.system(model), solver=solver, **stepping)
        return model.result(path.x), path


def wrinkled_radius(result: MembraneResult, R_in: float) -> float:
    r"""Radius of the wrinkled zone measured from the state map: the wrinkled area
    :math:`A_w` of the quarter annulus gives :math:`L = \sqrt{R_{in}^2 + 4A_w/\pi}`."""
    area = float(result.basis.dx[result.state == WRINKLED].sum())
    return float(np.sqrt(R_in**2 + 4.0 * area / np.pi))
