r"""The local shell carried from one set of :math:`\Gamma` displacements to another at
full load, by the stabilised load stepping (DESIGN.md §4.5b; the re-solve of the
two-way iteration, :mod:`~skwrinkle.globallocal.coupling`).

A post-buckled shell has soft modes: Newton at the new :math:`\Gamma` values from the
old state can wander or fall to another branch when the change is large. Here the
change is the pseudo time. With :math:`x_0` the converged state and :math:`z = x - x_0`,

.. math::  r(z) = f_{int}(x_0 + z) - f_{ext} = 0 \ \text{on the free dofs}, \qquad
           z_\Gamma = \lambda\,(\bar u_\Gamma - u_\Gamma(x_0)),

the full load held as a dead load while :math:`\lambda` goes from 0 to 1, so that
:func:`~skwrinkle.solvers.load_stepping` with a
:class:`~skwrinkle.solvers.Stabilisation` ramps :math:`\Gamma` with cut-backs, damps
the unstable modes on the way, settles and releases to a static equilibrium. The
energy of the ramp is the potential :math:`\Pi(z) = E(x_0 + z) - f_{ext}\cdot z`
(the pushes along unstable modes lower it).
"""
from __future__ import annotations

import numpy as np

from ..solvers import NewtonResult, NonConvergenceError, Stabilisation, System, load_stepping
from .local import LocalModel, with_gamma_displacements

__all__ = ["gamma_ramp", "continue_to"]


def gamma_ramp(model: LocalModel, x0: np.ndarray, uv: np.ndarray) -> System:
    r"""The System in :math:`z = x - x_0` whose load factor ramps the u, v on
    :math:`\Gamma` from those of ``x0`` to ``uv`` (2, n) at the model's full load
    (module docstring); its other supports keep their values."""
    system = with_gamma_displacements(model, uv).system
    x0 = np.asarray(x0, dtype=float)
    f_ext = system.external

    def internal(z):
        f, K = system.internal(x0 + z)
        return f - f_ext, K

    def potential(z):
        return float(system.energy(x0 + z)) - float(f_ext @ z)

    return System(system.ndofs, internal, np.zeros(system.ndofs), system.fixed,
                  system.prescribed - x0[system.fixed], mass=system.mass,
                  energy=None if system.energy is None else potential,
                  gradient=system.gradient, symmetric=system.symmetric)


def continue_to(model: LocalModel, x0: np.ndarray, uv: np.ndarray, *, increment: float = 1.0,
                rtol: float = 1e-8, max_iter: int = 25, stabilisation: Stabilisation | None = None,
                solver=None, progress=None):
    r"""The local model carried from the converged state ``x0`` to u, v = ``uv`` on
    :math:`\Gamma` by the stabilised load stepping of :func:`gamma_ramp`.

    Parameters
    ----------
    model : LocalModel
        The local shell.
    x0 : ndarray
        A converged state of it (at full load).
    uv : ndarray
        The new u, v at the Gamma chain's nodes, (2, n).
    increment : float
        The first part of the change tried (the load stepping's first increment; it
        grows after easy steps, is cut back after failed ones).
    rtol, max_iter, solver, progress
        Newton's tolerance and iterations per step, the linear solver, the table.
    stabilisation : Stabilisation, optional
        Default ``Stabilisation()``; without its ``damping_factor`` c is chosen on the
        ramp's first increment.

    Returns
    -------
    NewtonResult, LoadPath or None
        A converged result at the new Gamma values (``negative_pivots``: those of its
        last tangent; the settle before the release ends with none) or a failed one at
        ``x0`` naming why; the ramp's path (its table and Newton updates; None if it
        failed).
    """
    ramp = gamma_ramp(model, x0, uv)
    try:
        path = load_stepping(ramp, np.zeros(ramp.ndofs), increment=increment,
                             max_increment=1.0, rtol=rtol, max_iter=max_iter,
                             stabilisation=Stabilisation() if stabilisation is None
                             else stabilisation, solver=solver, progress=progress,
                             check_stability=False)
    except NonConvergenceError as err:
        return NewtonResult(np.asarray(x0, dtype=float).copy(), False, [],
                            f"the stabilised continuation failed: {err}"), None
    x = np.asarray(x0, dtype=float) + path.x
    x[ramp.fixed] = with_gamma_displacements(model, uv).system.prescribed
    f, _ = model.system.internal(x)
    negative = [row for row in path.table if row.accepted][-1].negative_pivots
    return NewtonResult(x, True, [path.residual], internal_force=np.asarray(f, dtype=float),
                        negative_pivots=negative), path
