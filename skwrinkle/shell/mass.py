r"""The shell's terms of the stabilisation's damping :math:`M^* + \ell^2 G`
(``Stabilisation.gradient_length`` :math:`\ell`): the lumped unit-density mass
:math:`M^*` (:func:`lumped_mass`) and the gradient form G of the deflection
(:func:`deflection_gradient`).
"""
from __future__ import annotations

from numbers import Real

import numpy as np
import scipy.sparse as sp

from .. import assembly
from .buckling import uniform_stress


def lumped_mass(model, thickness: float | None = None) -> np.ndarray:
    r"""Lumped unit-density mass per dof (``System.mass``): the HRZ diagonal of
    :func:`skwrinkle.assembly.lumped_mass` on u, v (P1 or P2) and w (at the vertices,
    :math:`t\,|e|/3` of each triangle); zero on the slopes w_x, w_y."""
    t = _thickness(model, thickness)
    d = model.dofs
    translations = [np.r_[d.u, d.u_mid], np.r_[d.v, d.v_mid], d.w]
    return assembly.lumped_mass(model.basis, translations, thickness=t, ndofs=model.ndofs)


def deflection_gradient(model, thickness: float | None = None) -> sp.csr_matrix:
    r"""The gradient form :math:`G = t\int\nabla w\cdot\nabla\hat w\,dA` of the
    deflection (the DKT field, so slopes count as well as vertex heights: a wave
    with w = 0 at the vertices is still damped) on the bending dofs, zero on the
    in-plane ones. It is t times the geometric stiffness of the unit isotropic
    membrane force, restricted to the bending dofs."""
    t = _thickness(model, thickness)
    G = (t * model.geometric_stiffness(uniform_stress(model, 1.0, 1.0))).tocoo()
    bending = np.zeros(model.ndofs, dtype=bool)
    bending[model.dofs.bending] = True
    keep = bending[G.row] & bending[G.col]
    return sp.csr_matrix((G.data[keep], (G.row[keep], G.col[keep])), shape=(model.ndofs,) * 2)


def _thickness(model, thickness) -> float:
    """The material's thickness (None) or a given positive one, else a clear error."""
    if thickness is None:
        return model.material.t
    if isinstance(thickness, (bool, np.bool_)) or not isinstance(thickness, Real):
        raise TypeError(f"thickness must be a number [mm] (or None for the material's), "
                        f"got {type(thickness).__name__} {thickness!r}")
    if not (np.isfinite(thickness) and thickness > 0):
        raise ValueError(f"thickness must be > 0 [mm], got {thickness!r}")
    return float(thickness)
