r"""Trust-region Newton: a stable static equilibrium at a fixed load factor, found from
any state, also from an unstable one, as a local minimum of the potential

.. math::  \Pi(x) = E(x) - \lambda f_{ext}\cdot x .

Each update is a damped step :math:`(K_T + \sigma D)\,\Delta x = -r` whose shift
:math:`\sigma` (a pseudo time :math:`c/\sigma`) follows the drop of :math:`\Pi`; a state
that meets the tolerance on a saddle leaves it along its most unstable mode
:math:`K\phi = \mu D\phi`, :math:`\mu < 0`. The helpers that find definite shifts,
those modes and the descent along them are shared with the settle stage's push
(:mod:`skwrinkle.solvers.settle`).
"""
from __future__ import annotations

from typing import Callable

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .._compat import renamed_keyword
from .linear import DENSE_EIGENVALUE_LIMIT, as_linear_solver
from .newton import STALL_ITERATIONS, NewtonResult, convergence, floor_note
from .system import System, free_damping, quadratic_form


def trust_region_newton(system: System, x: np.ndarray, lam: float = 1.0, *, damping,
                        shift: float = 0.0, rtol: float = 1e-8, atol: float = 1e-12,
                        max_iter: int = 3000, solver=None, floor_rtol: float = 1e-6,
                        progress: Callable[[int, float, float, float], None] | None = None,
                        solve=None) -> NewtonResult:
    r"""A stable static equilibrium at a fixed load factor: a local minimum of the
    potential :math:`\Pi(x) = E(x) - \lambda f\cdot x` (``system.energy`` E), found
    from any state, also from an unstable one, by Newton's method with a shift.

    - Update: :math:`(K_T + \sigma D)\,\Delta x = -r` on the free dofs: a damped step
      of pseudo time :math:`c/\sigma`. Dofs D does not weigh (rotations) get their
      tangent's diagonal, scaled to D's (Marquardt's scaling), so that a large shift
      shortens every component.
    - Shift :math:`\sigma \ge 0` (a trust region): raised tenfold while
      :math:`K_T + \sigma D` has negative pivots, fourfold while the update lowers
      :math:`\Pi` by less than a hundredth of the quadratic model's
      :math:`-r\cdot\Delta x - \tfrac12\Delta x^T K_T\Delta x` (:math:`\rho` < 0.01);
      quartered after an update with :math:`\rho > 0.75`, and 0 once negligible
      (1e-12 of the diagonals' ratio): near a stable minimum the iteration is plain
      Newton, quadratically convergent. Where :math:`\Pi` cannot tell two states
      apart (round-off), the residual decides, and Newton's own step is tried first.
    - After a shifted update with :math:`\rho > 0.75` the step is doubled along the
      same direction while :math:`\Pi` falls (energies only, no factorisation): far
      fewer updates where the shift holds the steps back.
    - Converged when the residual meets ``rtol`` times the force scale (or ``atol``),
      or stalls below ``floor_rtol`` (the test of :func:`~skwrinkle.solvers.newton.newton`),
      and the undamped tangent is positive definite. A state that meets the tolerance
      on a saddle moves along its most unstable mode, :math:`K\phi = \mu D\phi` with
      the least :math:`\mu < 0`, to the lowest :math:`\Pi` on that line, and the
      iteration goes on.

    Parameters
    ----------
    system : System
        The problem; needs ``system.energy``.
    x : ndarray
        The start; its fixed dofs are set to ``lam`` times the prescribed values.
    lam : float
        The load factor.
    damping : ndarray or sparse matrix
        D: the lumped mass as a vector, or a matrix such as :math:`M^* + \ell^2 G`.
    shift : float
        The first :math:`\sigma` (e.g. :math:`c/\Delta\tau` of the damped step the
        state comes from).
    rtol, atol, floor_rtol : float
        The tolerances of :func:`~skwrinkle.solvers.newton.newton`.
    max_iter : int
        Updates at most.
    solver : LinearSolver, str or None
        A :class:`~skwrinkle.solvers.linear.LinearSolver` or a solver name (it must
        report the inertia; a plain function is refused); None: ``LinearSolver("auto")``.
    progress : callable, optional
        ``progress(update, sigma, residual, potential)``, called after every update
        (the residual relative to the force scale).
    solve
        The old name of ``solver``.

    Returns
    -------
    NewtonResult
        Does not raise for non-convergence: the result says why; ``factorisations``
        counts the matrices factorised (several per update).
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve",
                             where="trust_region_newton")
    if system.energy is None:
        raise ValueError("trust_region_newton needs system.energy (it minimises the potential)")
    if not (np.isfinite(shift) and shift >= 0):
        raise ValueError(f"shift must be a number >= 0, got {shift}")
    if not (isinstance(max_iter, (int, np.integer)) and max_iter >= 1):
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    solver = as_linear_solver(solver, functions="refuse")
    free = system.free
    D = free_damping(damping, system)
    external = lam * system.external
    x = np.array(x, dtype=float)
    x[system.fixed] = lam * system.prescribed

    def potential_of(x):
        return float(system.energy(x)) - float(external[free] @ x[free])

    def evaluate(x):
        f, K = system.internal(x)
        r = f - external
        potential = potential_of(x)
        if not (np.isfinite(potential) and np.all(np.isfinite(r[free]))):
            raise FloatingPointError("the potential or the residual is not finite")
        return f, sp.csr_matrix(K)[free][:, free], r, potential

    def factorise(A):
        try:
            factors = solver.factorise(A, system.symmetric or None)
        except np.linalg.LinAlgError:
            return None, -1
        negative = factors.negative_pivots
        if negative is None:
            raise ValueError(f"trust_region_newton needs the inertia of K + sigma D: the solver "
                             f"{solver.name!r} does not report it for this matrix "
                             "(use the 'pardiso' solver)")
        return factors, negative

    try:
        f, K, r, potential = evaluate(x)
    except FloatingPointError as err:
        return NewtonResult(x, False, [], str(err))
    d_K, d_D = np.abs(K.diagonal()), D.diagonal()
    weighted = d_D > 0
    ratio = float(np.median(d_D[weighted] / np.maximum(d_K[weighted], 1e-300))
                  if weighted.any() else 1.0)
    if not weighted.all():                     # massless dofs (rotations): Marquardt's weight
        d_K = np.where(d_K > 0, d_K, d_K.mean() or 1.0)
        D = (D + sp.diags(np.where(weighted, 0.0, ratio * d_K))).tocsr()
    negligible = 1e-12 / ratio
    sigma, residuals, factorisations = float(shift), [], 0
    for _ in range(max_iter + 1):
        norm = float(np.linalg.norm(r[free]))
        residuals.append(norm)
        scale, met, stalled = convergence(system, f, r, lam, residuals, rtol=rtol, atol=atol,
                                          floor_rtol=floor_rtol)
        if met or stalled:
            _, negative = factorise(K)
            factorisations += 1
            if negative == 0:
                reason = floor_note(norm, scale, rtol) if stalled else ""
                return NewtonResult(x, True, residuals, reason, internal_force=f,
                                    negative_pivots=0,
                                    stalled=STALL_ITERATIONS if stalled else 0,
                                    factorisations=factorisations)
            escaped, factorisations = _leave_saddle(K, D, x, free, potential_of, solver,
                                                    max(sigma, negligible), factorisations)
            if escaped is None:
                return NewtonResult(x, False, residuals, "an equilibrium, but not a stable one: "
                                    f"{negative} negative pivots, and no descent along its "
                                    "most unstable mode", factorisations=factorisations)
            x = escaped
            f, K, r, potential = evaluate(x)
            continue
        if len(residuals) > max_iter:
            break
        plain_tried = False
        for _ in range(200):                     # shifts tried for this update
            factors, negative = factorise(K + sigma * D if sigma > 0 else K)
            factorisations += 1
            if negative != 0:                    # indefinite (or singular): shift more
                sigma = max(10 * sigma, negligible)
                continue
            dx = -factors.solve(r[free])
            predicted = -float(r[free] @ dx) - 0.5 * float(dx @ (K @ dx))
            trial = x.copy()
            trial[free] += dx
            try:
                after = evaluate(trial)
            except FloatingPointError:
                sigma = max(4 * sigma, negligible)
                continue
            lowered = potential - after[3]
            rho = lowered / predicted if predicted > 0 else -np.inf
            roundoff = abs(lowered) <= 1e-12 * max(abs(potential), 1e-300)
            if rho >= 0.01 or (roundoff and np.linalg.norm(after[2][free]) < norm):
                break
            if roundoff and sigma > 0 and not plain_tried:    # Pi cannot tell: try Newton's
                sigma, plain_tried = 0.0, True
                continue
            sigma = max(4 * sigma, negligible)
        else:
            if norm <= floor_rtol * scale and factorise(K)[1] == 0:
                return NewtonResult(x, True, residuals, floor_note(norm, scale, rtol),
                                    internal_force=f, negative_pivots=0,
                                    stalled=STALL_ITERATIONS, factorisations=factorisations + 1)
            return NewtonResult(x, False, residuals, f"no shift up to {sigma:.1e} gave an update "
                                f"that lowers the potential (residual {norm / scale:.1e} of the "
                                "force scale)", factorisations=factorisations)
        if rho > 0.75 and sigma > 0:          # the shift held the step back: go on along it
            scale_up, best = 1.0, after[3]
            for _ in range(10):
                longer = x.copy()
                longer[free] += 2 * scale_up * dx
                value = potential_of(longer)
                if not value < best:
                    break
                scale_up, best, trial = 2 * scale_up, value, longer
            if scale_up > 1:
                try:
                    after = evaluate(trial)
                except FloatingPointError:
                    pass
        x, (f, K, r, potential) = trial, after
        if progress is not None:
            progress(len(residuals), sigma, float(np.linalg.norm(r[free])) / scale, potential)
        if rho > 0.75 or roundoff:
            sigma = 0.25 * sigma if sigma > 4 * negligible else 0.0
        elif rho < 0.25:
            sigma *= 4
    return NewtonResult(x, False, residuals, f"no convergence in {max_iter} updates",
                        factorisations=factorisations)


def definite_shift(K, D, solver, shift: float, grow: float, tries: int):
    r"""The first :math:`s = shift\cdot grow^j`, j < ``tries``, with :math:`K + sD`
    positive definite: (s, K + sD, its factors, factorisations made); s is None if
    none is (or the solver cannot tell)."""
    for j in range(tries):
        A = (K + shift * D).tocsr()
        try:
            factors = solver.factorise(A)
        except np.linalg.LinAlgError:
            factors = None
        if factors is not None and factors.negative_pivots == 0:
            return shift, A, factors, j + 1
        shift *= grow
    return None, None, None, tries


def _leave_saddle(K, D, x, free, potential, solver, shift, factorisations):
    """From an unstable equilibrium x, the state of least potential along its most
    unstable mode (None if neither side lowers it), and the factorisations counted."""
    shift, A, factors, made = definite_shift(K, D, solver, shift, 10.0, 60)
    factorisations += made
    if shift is None:
        return None, factorisations
    try:
        mu, modes = lowest_modes(A, D, factors, shift, 1)
    except (np.linalg.LinAlgError, spla.ArpackNoConvergence, spla.ArpackError, ValueError):
        return None, factorisations
    phi = np.zeros(x.size)
    phi[free] = modes[:, 0]
    energy = potential(x)
    size = np.sqrt(max(quadratic_form(D, x[free]), 0.0)) or 1.0
    moved, lowered = lower_along(potential, x, phi, 1e-3 * size, energy)
    return (moved if mu[0] < 0 and lowered < energy else None), factorisations


def lowest_modes(A, D, factors, shift: float, k: int):
    r"""The k lowest :math:`\mu` of :math:`K\phi = \mu D\phi` and their modes, from
    the positive definite :math:`A = K + sD` (s = ``shift``) and its ``factors``:
    all of them densely for small A, else shift-invert ARPACK."""
    n = A.shape[0]
    if n <= DENSE_EIGENVALUE_LIMIT:
        values, modes = scipy.linalg.eigh(A.toarray(), D.toarray())
    else:
        inverse = spla.LinearOperator((n, n), matvec=factors.solve, dtype=float)
        values, modes = spla.eigsh(A, k=min(k, n - 2), M=D, sigma=0.0, which="LM",
                                   OPinv=inverse, tol=1e-6,
                                   v0=np.random.default_rng(0).standard_normal(n))
    order = np.argsort(values)[:k]
    return values[order] - shift, modes[:, order]


def lower_along(potential, x, phi, alpha, energy):
    r"""The step :math:`x \pm \alpha\phi` of least potential: the side whose first step
    lowers it more (near an equilibrium the slope says nothing), :math:`\alpha` divided
    by 8 until a side lowers it, then doubled while it falls. Returns the new state and
    its potential (x and ``energy`` if neither side lowers it)."""
    for _ in range(8):
        best, direction = min((potential(x + sign * alpha * phi), sign) for sign in (1.0, -1.0))
        if best < energy:
            break
        alpha *= 0.125
    else:
        return x, energy
    for _ in range(40):
        trial = potential(x + direction * 2 * alpha * phi)
        if not trial < best:
            break
        best, alpha = trial, 2 * alpha
    return x + direction * alpha * phi, best
