r"""The MITC4 shell's physics as readable scikit-fem forms: the same moderate-rotation
(von Kármán type) membrane as the DKT shell (:mod:`skwrinkle.shell.forms`), with
Reissner-Mindlin bending and transverse shear on bilinear quadrilaterals.

**Unknowns** per node of a ``MeshQuad1``: the in-plane displacement (u, v) (bilinear,
``ElementQuad1``), the deflection w and the rotation vector :math:`\theta` (bilinear),
named (w, w_x, w_y) because :math:`\theta\approx\nabla w` in the thin limit
(:class:`~skwrinkle.elements.ElementQuadMITC4`); the same dof layout as the DKT shell
(:class:`~skwrinkle.shell.ShellDofs`). As there, the dofs are measured from the
stress-free initial shape :math:`w_0` (per-node values :math:`(w_0, \theta_0)`).

**Kinematics.** The slope in the membrane strain is the rotation :math:`\theta` of the
total deflection (not :math:`\nabla w` of the bilinear w, which is constant along each
direction of an element and one order poorer), exactly as the DKT shell uses its
rotation field :math:`\beta`:

.. math::
    E_m = \operatorname{sym}\nabla u + \tfrac12\nabla u^T\nabla u
          + \tfrac12(\theta\otimes\theta - \theta_0\otimes\theta_0), \qquad
    \kappa = \operatorname{sym}\nabla(\theta - \theta_0), \qquad
    \hat\gamma = \Pi_{\rm MITC}(\nabla w - \theta) - \Pi_{\rm MITC}(\nabla w_0 - \theta_0),

.. math::
    N = t\,\mathbb C : E_m, \quad M = D_b\big((1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\,I\big),
    \quad Q = \kappa_s G t\,\hat\gamma, \quad \kappa_s = \tfrac56,

.. math::  \Pi = \tfrac12\int_\Omega N : E_m + M : \kappa + Q\cdot\hat\gamma\;dA - W_{ext}.

The assumed shear :math:`\Pi_{\rm MITC}` (tying at the edge midpoints) is the value of
the scikit-fem element :class:`~skwrinkle.elements.ElementQuadMITC4`, so the forms
below read it like any field: in the shell's composite element
``ElementVector(ElementQuad1()) * ElementQuadMITC4()`` the second argument's value is
:math:`(\theta, \hat\gamma)` (rows 0-1 and 2-3, :func:`rotation` and :func:`shear`) and
its ``grad`` is :math:`\nabla\theta`. ``shear="full"`` puts the fully integrated
:class:`~skwrinkle.elements.ElementQuadMindlin` in its place (the element that locks).
The membrane and bending energies are the DKT shell's functionals
(``skwrinkle.shell.forms.membrane_energy_form``,
``skwrinkle.shell.forms.bending_energy_form``: they read only the fields); the
shear energy is ``mitc4_shear_energy_form``. The forms take the quadrature-point fields of
:meth:`~skwrinkle.shell.mitc4.MITC4Model.fields` (``MITC4Fields.form_arguments``); the
vectorised kernel (:mod:`skwrinkle.shell.mitc4_kernel`) computes the same residual and
tangent, and ``tests/test_mitc4_forms.py`` checks they agree to round-off.
"""
from __future__ import annotations

from skfem import (Basis, BilinearForm, ElementQuad1, ElementVector, Functional, LinearForm,
                   MeshQuad1)
from skfem.helpers import ddot, dot, grad, mul, prod, transpose

from ..elements import ElementQuadMindlin, ElementQuadMITC4
from .forms import isotropic, sym

__all__ = ["SHEAR", "SHEAR_CORRECTION", "MITC4_INTORDER", "check_quad_mesh", "check_shear",
           "mitc4_element", "mitc4_basis", "rotation", "shear", "mitc4_residual",
           "mitc4_tangent", "mitc4_geometric_stiffness_form", "mitc4_shear_energy_form"]

#: the transverse shear strain: MITC4's assumed strain, or the bilinear one fully
#: integrated (which locks)
SHEAR = {"mitc": ElementQuadMITC4, "full": ElementQuadMindlin}
#: the shear correction factor of a homogeneous plate
SHEAR_CORRECTION = 5.0 / 6.0
#: default quadrature: 2 x 2 Gauss points, exact for the bending and shear stiffness of a
#: parallelogram and for the geometric stiffness of a constant stress
MITC4_INTORDER = 3


def check_quad_mesh(mesh) -> None:
    """Raise a TypeError unless ``mesh`` is a scikit-fem ``MeshQuad1``."""
    if not isinstance(mesh, MeshQuad1):
        raise TypeError(f"mesh must be a skfem MeshQuad1 (bilinear quadrilaterals) for the "
                        f"MITC4 shell, got {type(mesh).__name__} (a triangle mesh takes "
                        "shell='dkt')")


def check_shear(shear_strain) -> None:
    """Raise a ValueError unless ``shear_strain`` names a shear interpolation of :data:`SHEAR`."""
    if shear_strain not in SHEAR:
        raise ValueError(f"shear = {shear_strain!r} is not allowed: choose one of {sorted(SHEAR)}")


def mitc4_element(shear_strain: str = "mitc"):
    """The composite element (u, v) x (w, theta): ``ElementVector(ElementQuad1()) *
    ElementQuadMITC4()`` (or ``ElementQuadMindlin()`` for ``shear_strain='full'``)."""
    check_shear(shear_strain)
    return ElementVector(ElementQuad1()) * SHEAR[shear_strain]()


def mitc4_basis(mesh, shear_strain: str = "mitc", intorder: int = MITC4_INTORDER) -> Basis:
    """scikit-fem basis of the MITC4 shell (for the readable forms, probes, plots)."""
    check_quad_mesh(mesh)
    return Basis(mesh, mitc4_element(shear_strain), intorder=intorder)


def rotation(z):
    r"""The rotation :math:`\theta` of the (w, theta) argument (rows 0-1 of its value)."""
    return z[:2]


def shear(z):
    r"""The transverse shear strain :math:`\hat\gamma` of the (w, theta) argument."""
    return z[2:]


# ------------------------------------------------------------------ readable forms
# Arguments: (u, v) in-plane, z the (w, theta) element; w carries the quadrature-point
# fields of MITC4Model.fields (F, theta, N, M, Q) and the constants Et, Db, kGt, nu.

@LinearForm
def mitc4_residual(v, z, w):
    r"""Internal virtual work :math:`\int N : \delta E_m + M : \delta\kappa
    + Q\cdot\delta\hat\gamma \, dA`."""
    # \delta E_m = \mathrm{sym}(F^T \nabla\delta u) + \mathrm{sym}(\theta \otimes \delta\theta)
    dE = sym(mul(transpose(w.F), grad(v))) + sym(prod(w.theta, rotation(z)))
    # \delta\kappa = \mathrm{sym}\nabla\delta\theta
    dk = sym(grad(z))
    # Q \cdot \delta\hat\gamma
    return ddot(w.N, dE) + ddot(w.M, dk) + dot(w.Q, shear(z))


@BilinearForm
def mitc4_tangent(du, dz, v, z, w):
    r"""Material, bending, shear and geometric (initial-stress) parts of the tangent."""
    dE_trial = sym(mul(transpose(w.F), grad(du))) + sym(prod(w.theta, rotation(dz)))
    dE_test = sym(mul(transpose(w.F), grad(v))) + sym(prod(w.theta, rotation(z)))
    # \int \delta E_m : t\mathbb{C} : \Delta E_m
    membrane = ddot(isotropic(dE_trial, w.Et, w.nu), dE_test)
    # \int \delta\kappa : D_b \mathbb{C}_b : \Delta\kappa
    bending = ddot(isotropic(sym(grad(dz)), w.Db, w.nu), sym(grad(z)))
    # \int \kappa_s G t\, \delta\hat\gamma \cdot \Delta\hat\gamma
    transverse = w.kGt * dot(shear(dz), shear(z))
    # \int N : (\nabla\delta u^T \nabla\Delta u + \delta\theta \otimes \Delta\theta)
    geometric = (ddot(w.N, mul(transpose(grad(v)), grad(du)))
                 + dot(rotation(z), mul(w.N, rotation(dz))))
    return membrane + bending + transverse + geometric


@BilinearForm
def mitc4_geometric_stiffness_form(du, dz, v, z, w):
    r"""Geometric stiffness of a membrane stress N (tensor):
    :math:`\int N : (\nabla\delta u^T \nabla\Delta u + \delta\theta \otimes \Delta\theta)\,dA`."""
    return (ddot(w.N, mul(transpose(grad(v)), grad(du)))
            + dot(rotation(z), mul(w.N, rotation(dz))))


@Functional
def mitc4_shear_energy_form(w):
    r""":math:`\tfrac12\int Q\cdot\hat\gamma\,dA`."""
    return 0.5 * dot(w.Q, w.gamma)
