r"""The sheared rectangular membrane (the set-up of Wong & Pellegrino, "Wrinkled membranes"
I-III, J. Mech. Mater. Struct. 1(1), 2006), as a description.

A long panel ``length`` x ``height`` is clamped along its two long edges: the bottom held,
the top moved by a small normal pre-stretch ``prestretch`` (v) and the in-plane shear
displacement ``shear`` (u), both ramped with the load factor; the short edges are free.
Far from them the deformation is homogeneous,

.. math::  F = \begin{bmatrix} 1 & \delta/H \\ 0 & 1 + v/H \end{bmatrix}, \qquad
           E = \tfrac12 (F^TF - I),

and the panel is wrinkled, a tension field along the major principal strain (about 45
degrees) with :math:`\sigma_1 = E\varepsilon_1`, :math:`\sigma_2 = 0` as P -> 0
(:meth:`ShearedRectangle.middle_state`); by the free edges the tension fans out from the
corners. :func:`wrinkle_estimates` gives the wavelength, count and amplitude of the
wrinkles across the middle from that state, in the manner of Wong & Pellegrino's Part II
(a half sine along each wrinkle, the transverse stress at the buckling stress of a strip
one half-wave wide, the wrinkles taking up the excess transverse strain): an estimate
derived here from those assumptions, not the formula of their paper, which could not be
read; it is what a local shell of the middle is to be compared with.

The defaults: shear 3 mm as in Part III's simulations (read on
shellbuckling.com's summary of Part III); the 380 x 128 mm panel of 25 um Kapton
(E = 3530 MPa, nu = 0.3) as recorded in the project's notes, **not checked against the
paper**; the pre-stretch 0.05 mm is chosen here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import MeshQuad

from ..materials import Wrinkling, check_number, principal, wrinkle_state
from .description import EdgeDisplacement, MembraneProblem, Support

__all__ = ["ShearedRectangle", "MiddleState", "WrinkleEstimate", "wrinkle_estimates",
           "strip_half_wavelength",
           "tension_direction_degrees"]


@dataclass(frozen=True)
class MiddleState:
    """The homogeneous state far from the free edges: Green strain (Voigt, engineering
    shear), its principal values, the tension direction [deg from x] and the
    tension-field stress sigma_1 = E eps_1 [MPa]; ``stress`` is the wrinkling law's 2nd
    Piola-Kirchhoff stress at that strain (its penalty P included)."""

    strain: np.ndarray
    eps1: float
    eps2: float
    angle: float
    sigma1: float
    stress: np.ndarray


@dataclass(frozen=True)
class WrinkleEstimate:
    """Wrinkles across the middle (mm): ``half_wavelength`` lambda, ``wavelength``
    2 lambda (across the wrinkles), ``count`` along the panel's length, ``amplitude``."""

    half_wavelength: float
    wavelength: float
    count: float
    amplitude: float
    wrinkle_length: float


@dataclass(frozen=True)
class ShearedRectangle:
    """The sheared panel (mm, N, MPa) on a grid of ``cells_x`` x ``cells_y`` quadrilaterals."""

    length: float = 380.0
    height: float = 128.0
    thickness: float = 0.025
    E: float = 3530.0
    nu: float = 0.3
    penalty: float = 1e-3
    shear: float = 3.0
    prestretch: float = 0.05
    cells_x: int = 60
    cells_y: int = 20

    def __post_init__(self):
        for name in ("length", "height", "thickness", "E", "nu", "penalty", "shear", "prestretch"):
            check_number(name, getattr(self, name))
        for name in ("length", "height", "shear"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} = {getattr(self, name)!r} is not allowed: > 0 mm")
        if not self.prestretch >= 0:
            raise ValueError(f"prestretch = {self.prestretch!r} is not allowed: >= 0 mm")
        for name in ("cells_x", "cells_y"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 2:
                raise ValueError(f"{name} = {value!r} is not allowed: an integer >= 2")

    @property
    def material(self) -> Wrinkling:
        return Wrinkling(self.E, self.nu, self.thickness, self.penalty)

    def mesh(self):
        """The grid with boundaries ``bottom``, ``top`` (clamped), ``left``, ``right`` (free)."""
        return MeshQuad.init_tensor(np.linspace(0, self.length, self.cells_x + 1),
                                    np.linspace(0, self.height, self.cells_y + 1)).with_defaults()

    def description(self) -> MembraneProblem:
        return MembraneProblem(
            self.mesh(), E=self.E, nu=self.nu, thickness=self.thickness, penalty=self.penalty,
            loads=(EdgeDisplacement("top", u=self.shear, v=self.prestretch),),
            supports=(Support("bottom"),), name="sheared rectangle (Wong & Pellegrino 2006)")

    def middle_state(self) -> MiddleState:
        g, s = self.shear / self.height, self.prestretch / self.height
        strain = np.array([0.0, 0.5 * (g**2 + (1 + s)**2 - 1), g])
        e1, e2, angle = principal(strain[0], strain[1], 0.5 * strain[2])
        stress = wrinkle_state(self.material, strain.reshape(3, 1)).stress[:, 0]
        return MiddleState(strain, float(e1), float(e2), float(np.degrees(angle)),
                           float(self.E * e1), stress)


def strip_half_wavelength(E: float, nu: float, thickness: float, ell: float,
                          sigma1: float) -> float:
    r"""The strip model's wrinkle half-wavelength :math:`\lambda` [mm] for wrinkles
    :math:`\ell` long under the tension :math:`\sigma_1` [MPa]:
    :math:`[\pi^2 E t^2 \ell^2 / (12(1-\nu^2)\sigma_1)]^{1/4}` (see
    :func:`wrinkle_estimates`)."""
    return (np.pi**2 * E * thickness**2 * ell**2 / (12 * (1 - nu**2) * sigma1))**0.25


def wrinkle_estimates(panel: ShearedRectangle) -> WrinkleEstimate:
    r"""Wavelength, count and amplitude of the wrinkles across the middle of ``panel``.

    Along a wrinkle (direction 1, length :math:`\ell = H/\sin\theta` between the clamps)
    w is a half sine, across it a sine of half-wavelength :math:`\lambda`:
    :math:`\kappa_1 = -\pi^2 A/\ell^2`, :math:`\kappa_2 = -\pi^2 A/\lambda^2`. Out-of-plane
    equilibrium :math:`\sigma_1\kappa_1 + \sigma_2\kappa_2 = 0` with :math:`\sigma_2` the
    buckling stress of a strip :math:`\lambda` wide,
    :math:`-\pi^2 E t^2/(12(1-\nu^2)\lambda^2)`, gives

    .. math::  \lambda = \left[\frac{\pi^2 E t^2 \ell^2}{12(1-\nu^2)\sigma_1}\right]^{1/4},

    and the wrinkles take up the transverse strain beyond the Poisson contraction,
    :math:`\pi^2A^2/(4\lambda^2) = -(\varepsilon_2 + \nu\varepsilon_1)`:

    .. math::  A = \frac{2\lambda}{\pi}\sqrt{-(\varepsilon_2 + \nu\varepsilon_1)} .

    The count along the length L is :math:`L\sin\theta/(2\lambda)`."""
    if not isinstance(panel, ShearedRectangle):
        raise TypeError(f"panel must be a ShearedRectangle, got {type(panel).__name__}")
    state = panel.middle_state()
    theta = np.radians(state.angle)
    ell = panel.height / abs(np.sin(theta))
    lam = strip_half_wavelength(panel.E, panel.nu, panel.thickness, ell, state.sigma1)
    excess = -(state.eps2 + panel.nu * state.eps1)
    if not excess > 0:
        raise ValueError("the middle of the panel does not wrinkle (its transverse strain "
                         "is within the Poisson contraction): raise shear or lower prestretch")
    return WrinkleEstimate(float(lam), float(2 * lam),
                           float(panel.length * abs(np.sin(theta)) / (2 * lam)),
                           float(2 * lam / np.pi * np.sqrt(excess)), float(ell))


def tension_direction_degrees(result) -> np.ndarray:
    """Angle [deg, in (-90, 90]] of the tension direction from x at every quadrature point."""
    d = result.membrane.direction
    return (np.degrees(np.arctan2(d[1], d[0])) + 90.0) % 180.0 - 90.0
