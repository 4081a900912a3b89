r"""The shell's physics as readable scikit-fem forms: moderate rotations (von Kármán
type) on a flat reference, with DKT bending.

**Unknowns**: the in-plane displacement :math:`u = (u, v)` (P1 or P2 Lagrange) and the
out-of-plane displacement :math:`w` with its slopes :math:`(w_x, w_y)` at the vertices
(:class:`~skwrinkle.elements.ElementTriDKT`), combined in :func:`shell_element`. The dof
vector holds displacements *from the stress-free initial shape*: the total deflection is
:math:`w_0 + w`, with the imperfection :math:`w_0` given as DKT vertex values.

**Kinematics.** With :math:`\beta` the DKT rotation field of the total deflection
(:math:`\beta \approx \nabla(w_0 + w)`) used for the slope in the membrane strain, and
:math:`\beta_0` that of :math:`w_0`,

.. math::
    E_m = \operatorname{sym}\nabla u + \tfrac12 \nabla u^T\nabla u
          + \tfrac12(\beta\otimes\beta - \beta_0\otimes\beta_0), \qquad
    \kappa = \operatorname{sym}\nabla\beta - \operatorname{sym}\nabla\beta_0,

.. math::
    N = t\,\mathbb C : E_m, \qquad M = D_b\big((1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\, I\big),
    \qquad D_b = \frac{E t^3}{12(1-\nu^2)},

.. math::  \Pi = \tfrac12\int_\Omega N : E_m\,dA + \tfrac12\int_\Omega M : \kappa\,dA - W_{ext}.

Using :math:`\beta` instead of the gradient of a reconstructed deflection keeps the
membrane strain inside the element's own field (no second interpolation of w); it
is exact for quadratic deflections and converges with the DKT field
(``tests/test_shell.py`` checks both, and Levy's large-deflection plate).

The forms below take the quadrature-point fields of
:meth:`~skwrinkle.shell.ShellModel.fields` (``ShellFields.form_arguments``) on
:func:`shell_basis`; the vectorised kernel (:mod:`skwrinkle.shell.kernel`) computes
the same residual and tangent, and the tests check that they agree to round-off.
"""
from __future__ import annotations

import numpy as np
from skfem import (Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector,
                   Functional, LinearForm, MeshTri1)
from skfem.helpers import ddot, dot, eye, grad, mul, prod, sym_grad, trace, transpose

from ..elements import ElementTriDKT

IN_PLANE = {"P1": ElementTriP1, "P2": ElementTriP2}
#: default quadrature order: exact for the bending stiffness and the geometric
#: stiffness of a constant stress (quartic in beta); set explicitly, because a
#: composite element would otherwise get 2 * (sum of degrees)
DEFAULT_INTORDER = 4


def check_in_plane(in_plane) -> None:
    """Raise a ValueError unless ``in_plane`` names an in-plane element ('P1', 'P2')."""
    if in_plane not in IN_PLANE:
        raise ValueError(f"in_plane = {in_plane!r} is not allowed: choose one of {sorted(IN_PLANE)}")


def check_mesh(mesh) -> None:
    """Raise a TypeError unless ``mesh`` is a scikit-fem ``MeshTri1``."""
    if not isinstance(mesh, MeshTri1):
        raise TypeError(f"mesh must be a skfem MeshTri1 (straight triangles), got {type(mesh).__name__}")


def as_field(value, points, shape: tuple, name: str, where: str) -> np.ndarray:
    """``value`` (a number, an array, or a callable ``f(x)`` of the coordinates
    ``points``) as finite floats broadcast to ``shape``; otherwise one clear error
    naming ``name`` and, in ``where``, what the shape stands for."""
    if callable(value):
        value = value(points)
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, an array or a callable f(x) of the "
                        f"coordinates, got {type(value).__name__} {value!r}") from None
    try:
        array = np.broadcast_to(array, shape)
    except ValueError:
        raise ValueError(f"{name} has shape {array.shape}, which does not fit {shape} "
                         f"({where}): give a number or values of that shape") from None
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or inf")
    return array


def as_columns(values, rows: int, name: str, meaning: str) -> np.ndarray:
    """``values`` as finite floats of shape (rows, n), from a single ``rows``-vector or a
    (rows, n) array; else one clear error naming ``name`` (a plural: "points")."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be numbers {meaning}, got {type(values).__name__}") from None
    if array.shape == (rows,):
        array = array.reshape(rows, 1)
    if array.ndim != 2 or array.shape[0] != rows:
        raise ValueError(f"{name} must have shape ({rows},) or ({rows}, n): {meaning} in "
                         f"the rows, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contain NaN or inf")
    return array


def shell_element(in_plane: str = "P1"):
    """The composite element (u, v) x DKT: ``ElementVector(P1 or P2) * ElementTriDKT()``."""
    check_in_plane(in_plane)
    return ElementVector(IN_PLANE[in_plane]()) * ElementTriDKT()


def shell_basis(mesh, in_plane: str = "P1", intorder: int = DEFAULT_INTORDER) -> Basis:
    """scikit-fem basis of the shell (for the readable forms, probes, plots)."""
    check_mesh(mesh)
    return Basis(mesh, shell_element(in_plane), intorder=intorder)


# ------------------------------------------------------------------ material in tensor form

def isotropic(strain, stiffness: float, nu: float):
    r""":math:`k\,((1-\nu)\,\varepsilon + \nu\,\mathrm{tr}\,\varepsilon\, I)` for a tensor
    strain (2, 2, ...): N with :math:`k = Et/(1-\nu^2)`, M with :math:`k = D_b`."""
    return stiffness * ((1.0 - nu) * strain + nu * eye(trace(strain), 2))


def sym(A):
    r""":math:`\tfrac12(A + A^T)`."""
    return 0.5 * (A + transpose(A))


def voigt(A) -> np.ndarray:
    """Symmetric tensor (2, 2, ...) to Voigt (xx, yy, 2 xy) (engineering shear)."""
    return np.array([A[0, 0], A[1, 1], A[0, 1] + A[1, 0]])


# ------------------------------------------------------------------ readable forms
# Arguments: (u, v) in-plane, beta the DKT field; w carries the quadrature-point
# fields of ShellModel.fields (F, beta, N, M as tensors) and the constants Et, Db, nu.

@LinearForm
def shell_residual(v, z, w):
    r"""Internal virtual work :math:`\int N : \delta E_m + M : \delta\kappa \, dA`."""
    # \delta E_m = \mathrm{sym}(F^T \nabla\delta u) + \mathrm{sym}(\beta \otimes \delta\beta)
    dE = sym(mul(transpose(w.F), grad(v))) + sym(prod(w.beta, z))
    # \delta\kappa = \mathrm{sym}\nabla\delta\beta
    dk = sym_grad(z)
    return ddot(w.N, dE) + ddot(w.M, dk)


@BilinearForm
def shell_tangent(du, dbeta, v, z, w):
    r"""Material, bending and geometric (initial-stress) parts of the tangent."""
    dE_trial = sym(mul(transpose(w.F), grad(du))) + sym(prod(w.beta, dbeta))
    dE_test = sym(mul(transpose(w.F), grad(v))) + sym(prod(w.beta, z))
    # \int \delta E_m : t\mathbb{C} : \Delta E_m
    membrane = ddot(isotropic(dE_trial, w.Et, w.nu), dE_test)
    # \int \delta\kappa : D_b \mathbb{C}_b : \Delta\kappa
    bending = ddot(isotropic(sym_grad(dbeta), w.Db, w.nu), sym_grad(z))
    # \int N : (\nabla\delta u^T \nabla\Delta u + \delta\beta \otimes \Delta\beta)
    geometric = ddot(w.N, mul(transpose(grad(v)), grad(du))) + dot(z, mul(w.N, dbeta))
    return membrane + bending + geometric


@BilinearForm
def geometric_stiffness_form(du, dbeta, v, z, w):
    r"""Geometric stiffness of a membrane stress N (tensor):
    :math:`\int N : (\nabla\delta u^T \nabla\Delta u + \delta\beta \otimes \Delta\beta)\,dA`."""
    return ddot(w.N, mul(transpose(grad(v)), grad(du))) + dot(z, mul(w.N, dbeta))


@Functional
def membrane_energy_form(w):
    r""":math:`\tfrac12\int N : E_m\,dA`."""
    return 0.5 * ddot(w.N, w.E_m)


@Functional
def bending_energy_form(w):
    r""":math:`\tfrac12\int M : \kappa\,dA`."""
    return 0.5 * ddot(w.M, w.kappa)
