r"""Linear buckling of the shell under a membrane force state.

The lowest load factors :math:`\lambda` and modes :math:`\phi` of

.. math::  (K + \lambda K_\sigma(N))\,\phi = 0,

with K the material stiffness and :math:`K_\sigma(N)` the geometric (initial-stress)
stiffness of the membrane force N. The modes serve as eigenmode imperfections
(:func:`~skwrinkle.imperfections.eigenmode_imperfection`) and check the plate's
classical buckling loads (``tests/test_shell.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse.linalg as spla

from .boundary_conditions import SupportError, check_supports

if TYPE_CHECKING:
    from .model import ShellModel


def uniform_stress(model: ShellModel, Nxx: float = 0.0, Nyy: float = 0.0,
                   Nxy: float = 0.0) -> np.ndarray:
    """A uniform membrane force state (Voigt, at the quadrature points) [N/mm]."""
    return np.array([Nxx, Nyy, Nxy])[:, None, None] * np.ones((3,) + model.dx.shape)


@dataclass(frozen=True, eq=False)
class BucklingModes:
    """Lowest buckling load factors lambda (the stress times lambda is critical) and the
    mode shapes as full dof vectors (zeros on fixed dofs), normalised to max |w| = 1."""

    load_factors: np.ndarray      # (k,)
    modes: np.ndarray             # (ndofs, k)
    model: ShellModel

    def deflection(self, j: int) -> np.ndarray:
        """Per-vertex (w, w_x, w_y) of mode j, (3, nvertices)."""
        return self.model.dofs.bending_values(self.modes[:, j])


def linear_buckling(model: ShellModel, stress, fixed, k: int = 4, state=None,
                    part: str = "all") -> BucklingModes:
    r"""Lowest k buckling modes of :math:`(K + \lambda K_\sigma(N))\,\phi = 0`.

    Solved by ARPACK (``eigsh``) on :math:`-K_\sigma\phi = \mu K\phi` with K factorised
    once, i.e. shift-invert about :math:`\lambda = 0`: the largest
    :math:`\mu = 1/\lambda` are the lowest positive load factors.

    Parameters
    ----------
    model : ShellModel
        The shell.
    stress : ndarray
        The membrane force N at the quadrature points, Voigt (3, nelems, nqp) or tensor
        (2, 2, nelems, nqp), e.g. :func:`uniform_stress` or ``model.membrane_stress(x)``.
    fixed : array of int
        The supported dofs (zero in the modes); checked by :func:`check_supports`.
    k : int
        The number of modes.
    state : ndarray, optional
        The dof vector at which K is the material stiffness (default the flat,
        unloaded shell).
    part : {'all', 'bending', 'membrane'}
        The dofs kept: ``'bending'`` keeps only w, w_x, w_y (exact for a flat state,
        where in- and out-of-plane decouple).

    Returns
    -------
    BucklingModes
        The positive load factors in increasing order and their modes, normalised to
        max |w| = 1.

    Raises
    ------
    SupportError
        If the supports leave a rigid-body motion or a mechanism free.
    ValueError
        If the stress does not buckle the shell (no positive load factor).
    """
    if int(k) != k or k < 1:
        raise ValueError(f"k must be a positive integer, got {k!r}")
    check_supports(model, fixed, part=part)
    x = model.zeros() if state is None else np.asarray(state, dtype=float)
    K = model.material_stiffness(x)
    G = -model.geometric_stiffness(stress)
    keep = {"all": np.arange(model.ndofs), "bending": model.dofs.bending,
            "membrane": model.dofs.membrane}[part]
    active = np.setdiff1d(keep, np.asarray(fixed, dtype=np.int64))
    if k >= active.size:
        raise ValueError(f"k = {k} must be smaller than the number of free dofs ({active.size})")
    Ka = K[active][:, active].tocsc()
    Ga = G[active][:, active].tocsc()
    try:
        lu = spla.splu(Ka)
    except RuntimeError as err:
        raise SupportError(f"the stiffness on the free dofs is singular ({err}) although the "
                           "supports hold every rigid-body motion: a mechanism (e.g. an "
                           "unsupported slope dof or a zero-stiffness material)") from err
    Kinv = spla.LinearOperator(Ka.shape, matvec=lu.solve, dtype=float)
    mu, phi = spla.eigsh(Ga, k=int(k), M=Ka, Minv=Kinv, which="LA")
    order = np.argsort(-mu)
    mu, phi = mu[order], phi[:, order]
    if not np.any(mu > 0):
        raise ValueError("the stress state does not buckle the shell (no positive load "
                         "factor): is there any compression in it?")
    positive = mu > 1e-12 * np.abs(mu).max()
    modes = np.zeros((model.ndofs, int(positive.sum())))
    modes[active] = phi[:, positive]
    wmax = np.abs(modes[model.dofs.w]).max(axis=0)
    modes /= np.where(wmax > 0, wmax, 1.0)
    return BucklingModes(1.0 / mu[positive], modes, model)
