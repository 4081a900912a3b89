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
from numbers import Real
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse.linalg as spla

from .boundary_conditions import SupportError, Supports, check_supports
from .kernel import as_voigt_stress

if TYPE_CHECKING:
    from .model import ShellModel


def uniform_stress(model: ShellModel, Nxx: float = 0.0, Nyy: float = 0.0,
                   Nxy: float = 0.0) -> np.ndarray:
    """A uniform membrane force state (Voigt, at the quadrature points) [N/mm]."""
    for name, value in (("Nxx", Nxx), ("Nyy", Nyy), ("Nxy", Nxy)):
        if (isinstance(value, (bool, np.bool_)) or not isinstance(value, Real)
                or not np.isfinite(value)):
            raise ValueError(f"{name} must be a finite number [N/mm], got {value!r}")
    return np.array([Nxx, Nyy, Nxy])[:, None, None] * np.ones((3,) + model.dx.shape)


#: which load factors :func:`linear_buckling` returns
SIGNS = ("positive", "negative", "both")


@dataclass(frozen=True, eq=False)
class BucklingModes:
    """Lowest buckling load factors lambda (the stress times lambda is critical) and the
    mode shapes as full dof vectors (zeros on fixed dofs), normalised to max |w| = 1.
    Negative factors (``sign='negative'`` or ``'both'``) buckle the reversed stress."""

    load_factors: np.ndarray      # (k,)
    modes: np.ndarray             # (ndofs, k)
    model: ShellModel

    def deflection(self, j: int) -> np.ndarray:
        """Per-vertex (w, w_x, w_y) of mode j, (3, nvertices)."""
        return self.model.dofs.bending_values(self.modes[:, j])


def linear_buckling(model: ShellModel, stress, fixed, k: int = 4, state=None,
                    part: str = "all", sign: str = "positive") -> BucklingModes:
    r"""Lowest k buckling modes of :math:`(K + \lambda K_\sigma(N))\,\phi = 0`.

    Solved by ARPACK (``eigsh``) on :math:`-K_\sigma\phi = \mu K\phi` with K factorised
    once, i.e. shift-invert about :math:`\lambda = 0`: the largest
    :math:`\mu = 1/\lambda` are the lowest positive load factors, the most negative
    :math:`\mu` the negative factors of smallest magnitude.

    Parameters
    ----------
    model : ShellModel
        The shell.
    stress : ndarray
        The membrane force N at the quadrature points, Voigt (3, nelems, nqp) or tensor
        (2, 2, nelems, nqp), e.g. :func:`uniform_stress` or ``model.membrane_stress(x)``.
    fixed : array of int or Supports
        The supported dofs (zero in the modes), or the :class:`Supports` of
        ``model.supports(...)`` (slopes in a rotated frame at slanted or curved simply
        supported edges); checked by :func:`check_supports`.
    k : int
        The number of modes.
    state : ndarray, optional
        The dof vector at which K is the material stiffness (default the flat,
        unloaded shell).
    part : {'all', 'bending', 'membrane'}
        The dofs kept: ``'bending'`` keeps only w, w_x, w_y (exact for a flat state,
        where in- and out-of-plane decouple).
    sign : {'positive', 'negative', 'both'}
        Which load factors: the k lowest positive ones (the stress as given, the
        default), the k negative ones of smallest magnitude (the stress reversed), or
        the k of smallest magnitude of either sign. Shear buckles at the same load
        both ways only on a mesh as symmetric as the plate (a mesh of one diagonal
        direction is not): ask for ``'both'`` where the sign of a load is not known.

    Returns
    -------
    BucklingModes
        The load factors in increasing magnitude (with their signs) and their modes,
        normalised to max |w| = 1.

    Raises
    ------
    SupportError
        If the supports leave a rigid-body motion or a mechanism free.
    ValueError
        If the stress does not buckle the shell with a load factor of the sign asked.
    """
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, Real) or int(k) != k or k < 1:
        raise ValueError(f"k must be a positive integer, got {k!r}")
    if sign not in SIGNS:
        raise ValueError(f"sign = {sign!r} is not allowed: choose one of {SIGNS}")
    check_supports(model, fixed, part=part)
    frame = fixed.frame(model.ndofs) if isinstance(fixed, Supports) else None
    fixed = fixed.fixed if isinstance(fixed, Supports) else np.asarray(fixed, dtype=np.int64)
    N = as_voigt_stress(stress, model.dx.shape)
    if not np.all(np.isfinite(N)):
        raise ValueError("stress contains NaN or inf")
    _check_some_compression(N, sign)
    x = model.zeros() if state is None else np.asarray(state, dtype=float)
    K = model.material_stiffness(x)
    G = -model.geometric_stiffness(N)
    if frame is not None:
        K, G = (frame.T @ A @ frame for A in (K, G))
    keep = {"all": np.arange(model.ndofs), "bending": model.dofs.bending,
            "membrane": model.dofs.membrane}[part]
    active = np.setdiff1d(keep, fixed)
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
    which = {"positive": "LA", "negative": "SA", "both": "LM"}[sign]
    try:
        mu, phi = spla.eigsh(Ga, k=int(k), M=Ka, Minv=Kinv, which=which)
    except spla.ArpackNoConvergence as err:
        raise ValueError(f"the {sign} load factors did not converge ({err}): the stress state "
                         "likely does not buckle the shell with that sign (no compression in "
                         f"it), or k = {k} asks for more modes than it has") from None
    # the largest |mu| (the smallest |lambda|) first
    order = np.argsort({"positive": -mu, "negative": mu, "both": -np.abs(mu)}[sign])
    mu, phi = mu[order], phi[:, order]
    kept = _buckling_factors(mu, sign)
    modes = np.zeros((model.ndofs, int(kept.sum())))
    modes[active] = phi[:, kept]
    if frame is not None:
        modes = frame @ modes
    wmax = np.abs(modes[model.dofs.w]).max(axis=0)
    modes /= np.where(wmax > 0, wmax, 1.0)
    return BucklingModes(1.0 / mu[kept], modes, model)


def _check_some_compression(N, sign) -> None:
    """Refuse, before the eigen solver, a stress that cannot buckle the shell with the
    sign asked: one whose principal forces are >= 0 at every point has a positive
    semi-definite K_sigma, so no positive load factor (and the other way round); the
    solver would only iterate on a null space of rounding noise."""
    mean, radius = 0.5 * (N[0] + N[1]), np.hypot(0.5 * (N[0] - N[1]), N[2])
    tolerance = 1e-12 * np.abs(N).max()
    compression = bool(np.any(mean - radius < -tolerance))
    tension = bool(np.any(mean + radius > tolerance))
    if sign == "positive" and not compression:
        raise ValueError("the stress state does not buckle the shell (no positive load factor: "
                         "there is no compression in it; sign='negative' reverses it)")
    if sign == "negative" and not tension:
        raise ValueError("the stress state does not buckle the shell (no negative load factor: "
                         "there is no tension in it to reverse)")
    if sign == "both" and not (compression or tension):
        raise ValueError("the stress state does not buckle the shell (no load factor of "
                         "either sign: the stress is zero)")


def _buckling_factors(mu, sign) -> np.ndarray:
    """Which of the eigenvalues mu = 1/lambda are load factors of the sign asked
    (rounding noise about zero is none); a clear error if there is none."""
    scale = np.abs(mu).max()
    kept = {"positive": mu > 1e-12 * scale, "negative": mu < -1e-12 * scale,
            "both": np.abs(mu) > 1e-12 * scale}[sign]
    if not kept.any():
        raise ValueError(f"the stress state does not buckle the shell (no {sign} load factor "
                         "above the rounding noise of the eigen solver)")
    return kept
