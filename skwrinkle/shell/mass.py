r"""The shell's terms of the stabilisation's damping :math:`M^* + \ell^2 G`
(``Stabilisation.gradient_length`` :math:`\ell`): the lumped unit-density mass
:math:`M^*` (:func:`lumped_mass`) and the gradient form G of the deflection
(:func:`deflection_gradient`).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .buckling import uniform_stress


def lumped_mass(model, thickness: float | None = None) -> np.ndarray:
    r"""Lumped unit-density mass per dof (``System.mass``): :math:`t\,|e|/3` of each
    triangle on the u, v, w dofs of its vertices (P1), for P2 in-plane the HRZ
    diagonal (vertex share 3/57, midpoint share 16/57 of :math:`t|e|`, from
    :math:`\int\phi_i^2`); zero on the slopes w_x, w_y."""
    t = model.material.t if thickness is None else float(thickness)
    g = model.kernel
    area = np.abs(g.scalar_basis.dx.sum(axis=1)) * t
    ns = g.nscalar
    mass = np.zeros(model.ndofs)
    shares = [1.0 / 3.0] * 3 if ns == 3 else [3.0 / 57.0] * 3 + [16.0 / 57.0] * 3
    for s_, share in enumerate(shares):
        for c in range(2):
            np.add.at(mass, g.element_dofs[2 * s_ + c], share * area)
    np.add.at(mass, g.element_dofs[2 * ns], area / 3.0)
    np.add.at(mass, g.element_dofs[2 * ns + 3], area / 3.0)
    np.add.at(mass, g.element_dofs[2 * ns + 6], area / 3.0)
    return mass


def deflection_gradient(model, thickness: float | None = None) -> sp.csr_matrix:
    r"""The gradient form :math:`G = t\int\nabla w\cdot\nabla\hat w\,dA` of the
    deflection (the DKT field, so slopes count as well as vertex heights: a wave
    with w = 0 at the vertices is still damped) on the bending dofs, zero on the
    in-plane ones. It is t times the geometric stiffness of the unit isotropic
    membrane force, restricted to the bending dofs."""
    t = model.material.t if thickness is None else float(thickness)
    G = (t * model.geometric_stiffness(uniform_stress(model, 1.0, 1.0))).tocoo()
    bending = np.zeros(model.ndofs, dtype=bool)
    bending[model.dofs.bending] = True
    keep = bending[G.row] & bending[G.col]
    return sp.csr_matrix((G.data[keep], (G.row[keep], G.col[keep])), shape=(model.ndofs,) * 2)
