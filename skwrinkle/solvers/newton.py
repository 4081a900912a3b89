r"""Newton's method at a fixed load factor, with Crisfield's line search and the
convergence test that :mod:`~skwrinkle.solvers.trust_region` shares.

Each update solves :math:`K_T\,\Delta x = -r` on the free dofs of a
:class:`~skwrinkle.solvers.system.System`; with a viscosity :math:`v = (c/\Delta\tau)M^*`
(a stabilised step from the state :math:`x_n`) the residual and tangent are

.. math::  r(x) = f_{int}(x) - \lambda f_{ext} + v\odot(x - x_n),
           \qquad K = K_T + \mathrm{diag}(v).

Converged when :math:`\|r\|` is below ``rtol`` times the force scale (the applied load
and the support reactions), or stalled below ``floor_rtol`` of it (the limit of the
arithmetic): :func:`convergence`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._compat import renamed_keyword
from .linear import LinearSolver, as_linear_solver
from .system import System, free_damping, plus_on_pattern

#: iterations without the residual halving after which Newton accepts its floor
STALL_ITERATIONS = 3


class NonConvergenceError(RuntimeError):
    """Newton or the load stepping could not go on. ``x`` and ``load_factor`` hold the
    last converged state, ``table`` the increments done so far."""

    def __init__(self, message, x, load_factor, table):
        super().__init__(message)
        self.x, self.load_factor, self.table = x, load_factor, table


@dataclass(frozen=True)
class NewtonResult:
    """What :func:`newton` or :func:`~skwrinkle.solvers.trust_region.trust_region_newton`
    found: the state x, whether it converged (``reason`` says why not, or notes a
    floor), and the residual norm before each update."""

    x: np.ndarray
    converged: bool
    residuals: list       # residual norm (free dofs) before each update
    reason: str = ""
    internal_force: np.ndarray | None = None    # f_int(x) of the converged x
    tangent: object = None                      # K(x) of the converged x (newton's)
    negative_pivots: int | None = None          # of the last tangent factorised
    stalled: int = 0                            # final iterations spent at the floor
    line_searches: int = 0                      # updates the line search shortened
    factorisations: int = 0                     # of trust_region_newton (several per update)

    @property
    def iterations(self) -> int:
        return len(self.residuals) - 1 if self.converged else len(self.residuals)


def force_scale(system: System, r: np.ndarray, lam: float) -> float:
    """The forces a residual r = f_int - lam f_ext is measured against: the applied
    load and the support reactions."""
    return max(abs(lam) * np.linalg.norm(system.external), np.linalg.norm(r[system.fixed]))


def convergence(system: System, f: np.ndarray, r: np.ndarray, lam: float, residuals: list, *,
                rtol: float, atol: float, floor_rtol: float, min_iter: int = 0
                ) -> tuple[float, bool, bool]:
    """The convergence test on the last of ``residuals`` (the norms so far; r the
    residual, f the internal forces): (scale, met, stalled). ``scale`` is the
    :func:`force_scale` (or the internal forces when the residual is zero); ``met``:
    the norm is at most ``rtol`` times it or ``atol``, after more than ``min_iter``
    updates; ``stalled``: not met, but below ``floor_rtol`` times the scale and not
    halved in the last :data:`STALL_ITERATIONS` iterations."""
    norm = residuals[-1]
    scale = max(force_scale(system, r, lam), np.linalg.norm(f[system.free]) if norm == 0 else 0.0)
    met = norm <= max(rtol * scale, atol) and len(residuals) > min_iter
    stalled = (not met and len(residuals) > STALL_ITERATIONS and norm <= floor_rtol * scale
               and min(residuals[-STALL_ITERATIONS:]) > 0.5 * residuals[-STALL_ITERATIONS - 1])
    return scale, met, stalled


def floor_note(norm: float, scale: float, rtol: float) -> str:
    """The ``reason`` of a result accepted at its floor."""
    return (f"converged where the residual stopped falling ({norm / scale:.1e} of the force "
            f"scale, rtol {rtol:g})")


def newton(system: System, x: np.ndarray, lam: float = 1.0, *, rtol: float = 1e-8,
           atol: float = 1e-12, max_iter: int = 25, solver=None,
           viscosity: np.ndarray | None = None,
           reference: np.ndarray | None = None, floor_rtol: float = 1e-6,
           min_iter: int = 0, line_search: bool = False, rate_check: int = 0,
           known=None, solve=None) -> NewtonResult:
    r"""Newton's method at a fixed load factor: :math:`K_T \Delta x = -r` on the free
    dofs until the residual meets the tolerance. Does not raise: the result says
    whether it converged.

    Parameters
    ----------
    system : System
        The problem.
    x : ndarray
        The start; its fixed dofs are set to ``lam`` times the prescribed values.
    lam : float
        The load factor.
    rtol, atol : float
        Converged when :math:`\|r\| \le` ``rtol`` times the force scale (applied loads
        and reactions) or below ``atol``.
    max_iter : int
        Updates at most.
    solver : LinearSolver, str, callable or None
        A :class:`~skwrinkle.solvers.linear.LinearSolver`, a solver name, a function
        ``solve(A, b)``, or None (``LinearSolver("auto")``).
    viscosity : ndarray or sparse matrix, optional
        :math:`v = (c/\Delta\tau) M^*` (one value per dof, or a sparse symmetric matrix
        V): the viscous force :math:`v\odot(x - x_n)` (or :math:`V(x - x_n)`) joins the
        residual and :math:`\mathrm{diag}(v)` (or V) the tangent.
    reference : ndarray, optional
        The state :math:`x_n` of the last increment (needed with ``viscosity``).
    floor_rtol : float
        The floor: on large, stiff models the residual can stop falling just above
        ``rtol`` times a small load (the limit of the arithmetic of assembly or solve).
        When it has not halved in three iterations and is below ``floor_rtol`` times the
        force scale, the state is accepted and ``reason`` says so.
    min_iter : int
        Updates made even when the residual already meets the tolerance (a damped step
        from a state at rest on an unstable equilibrium must still be taken).
    line_search : bool
        Where the full update overshoots the minimum of the energy along it,
        :math:`|s(1)| > 0.8\,|s(0)|` with :math:`s(\alpha) = \Delta x\cdot r(x +
        \alpha\Delta x)`, take the step :math:`\alpha` at which s vanishes instead
        (Crisfield's line search, :func:`_line_search`). Near the solution the full
        step is always taken.
    rate_check : int
        k > 0: from iteration k on, give up when the rate of the last three iterations,
        :math:`\rho = (r_i / r_{i-3})^{1/3}`, predicts that the residual cannot reach the
        floor (or the tolerance) within ``max_iter`` iterations: :math:`r_i\,\rho^{\,
        n_{left}} > \max(` ``floor_rtol``, ``rtol`` :math:`)` times the force scale
        (ABAQUS's logarithmic rate check after :math:`I_R = 8` iterations). A wandering
        Newton then costs k iterations instead of ``max_iter``; quadratic convergence
        only lowers :math:`\rho`. 0: off.
    known : tuple, optional
        ``(x_k, f, K)`` with ``(f, K) = system.internal(x_k)`` (e.g. the converged state
        of the last increment, ``NewtonResult.tangent``): used instead of evaluating
        them again when the start, its fixed dofs set, is exactly ``x_k``.
    solve
        The old name of ``solver``.

    Returns
    -------
    NewtonResult
        The last state, whether it converged and why not, the residual norms, and the
        inertia of the last tangent when the solver reports it.
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="newton")
    if not floor_rtol >= 0:
        raise ValueError(f"floor_rtol must be a number >= 0, got {floor_rtol}")
    if not (isinstance(rate_check, (int, np.integer)) and rate_check >= 0):
        raise ValueError(f"rate_check must be an integer >= 0 (0: off), got {rate_check!r}")
    solver = as_linear_solver(solver)
    x = np.array(x, dtype=float)
    x[system.fixed] = lam * system.prescribed
    free = system.free
    if viscosity is not None:
        if reference is None:
            raise ValueError("viscosity needs the reference state x_n (reference=...)")
        damped = free_damping(viscosity, system, "viscosity")
        reference_free = np.asarray(reference, dtype=float)[free]
    residuals, searches, damped_positions = [], 0, None

    def evaluate(x, internal=None):
        f, K = system.internal(x) if internal is None else internal
        r = f - lam * system.external
        r_free = r[free] if viscosity is None else r[free] + damped @ (x[free] - reference_free)
        return f, K, r, r_free

    same = known is not None and np.array_equal(known[0], x)
    try:
        current = evaluate(x, known[1:] if same else None)
    except FloatingPointError as err:
        return NewtonResult(x, False, residuals, str(err))
    for _ in range(max_iter + 1):
        f, K, r, r_free = current
        norm = float(np.linalg.norm(r_free))
        residuals.append(norm)
        if not np.isfinite(norm):
            return NewtonResult(x, False, residuals, "residual is not finite")
        scale, met, stalled = convergence(system, f, r, lam, residuals, rtol=rtol, atol=atol,
                                          floor_rtol=floor_rtol, min_iter=min_iter)
        if met or stalled:
            negative = getattr(solver, "inertia", None) if len(residuals) > 1 else None
            reason = floor_note(norm, scale, rtol) if stalled else ""
            return NewtonResult(x, True, residuals, reason, internal_force=f, tangent=K,
                                negative_pivots=negative,
                                stalled=STALL_ITERATIONS if stalled else 0,
                                line_searches=searches)
        if len(residuals) > max_iter:
            break
        if len(residuals) > 3 and norm > 1e3 * residuals[0] and norm > scale:
            return NewtonResult(x, False, residuals, "diverging")
        if rate_check and len(residuals) > max(rate_check, 3):
            rate = (norm / residuals[-4]) ** (1.0 / 3.0)
            left = max_iter + 1 - len(residuals)
            if norm * min(rate, 1.0) ** left > max(max(floor_rtol, rtol) * scale, atol):
                return NewtonResult(x, False, residuals,
                                    f"slow convergence: rate {rate:.2f} per iteration over the "
                                    f"last 3 cannot reach the tolerance within {max_iter} "
                                    "iterations",
                                    line_searches=searches)
        A = system.free_matrix(K)
        if viscosity is not None:
            A, damped_positions = plus_on_pattern(A, damped, damped_positions, overwrite=True)
        try:
            dx = (solver.solve(A, -r_free, symmetric=True)
                  if system.symmetric and isinstance(solver, LinearSolver) else solver(A, -r_free))
        except np.linalg.LinAlgError as err:
            return NewtonResult(x, False, residuals, f"singular tangent ({err})")
        if not np.all(np.isfinite(dx)):
            return NewtonResult(x, False, residuals, "singular tangent")
        trial = x.copy()
        trial[free] += dx
        try:
            after = evaluate(trial)
        except FloatingPointError as err:
            if not line_search:
                return NewtonResult(trial, False, residuals, str(err))
            after = None
        if line_search:
            alpha, after = _line_search(evaluate, x, free, dx, float(dx @ r_free), after)
            if after is None:
                return NewtonResult(x, False, residuals, "no finite residual along the update",
                                    line_searches=searches)
            if alpha < 1.0:
                searches += 1
                trial = x.copy()
                trial[free] += alpha * dx
        x, current = trial, after
    return NewtonResult(x, False, residuals, f"no convergence in {max_iter} iterations",
                        line_searches=searches)


def _line_search(evaluate, x, free, dx, s0, full, *, ratio: float = 0.8, trials: int = 5,
                 smallest: float = 0.05):
    r"""Crisfield's line search along a Newton update :math:`\Delta x` from x:
    :math:`s(\alpha) = \Delta x\cdot r(x + \alpha\Delta x)`, the derivative of the
    energy along the update (:math:`s(0) < 0` when the tangent is positive definite).
    The full step is kept when :math:`|s(1)| \le` ``ratio`` :math:`|s(0)|`, or when
    :math:`s(0) \ge 0` or :math:`s(1) < 0` (no minimum before the full step);
    otherwise the root of s is bracketed between the last step with :math:`s < 0` and
    the last with :math:`s > 0` (or no finite residual) and found by the Illinois
    variant of regula falsi, at most ``trials`` times, no shorter than ``smallest``.
    ``full``: the evaluation at :math:`\alpha = 1` (None if it failed). Returns
    :math:`\alpha` and the evaluation there (the one of least :math:`|s|` tried)."""
    def slope(evaluation):
        value = np.nan if evaluation is None else float(dx @ evaluation[3])
        return value if np.isfinite(value) else np.nan

    s1 = slope(full)
    if s0 >= 0 or s1 < 0 or abs(s1) <= ratio * abs(s0):
        return 1.0, full
    lo, s_lo, hi, s_hi = 0.0, s0, 1.0, s1
    best, best_slope, side = (1.0, full), abs(s1) if np.isfinite(s1) else np.inf, 0
    for _ in range(trials):
        alpha = (lo + (hi - lo) * s_lo / (s_lo - s_hi) if np.isfinite(s_hi)
                 else 0.5 * (lo + hi))                 # hi gave no finite residual: bisect
        alpha = float(np.clip(alpha, max(smallest, lo + 0.01 * (hi - lo)), hi - 0.01 * (hi - lo)))
        trial = x.copy()
        trial[free] += alpha * dx
        try:
            evaluation = evaluate(trial)
        except FloatingPointError:
            evaluation = None
        s = slope(evaluation)
        if np.isfinite(s) and (abs(s) < best_slope or not np.isfinite(best_slope)):
            best, best_slope = (alpha, evaluation), abs(s)
        if np.isfinite(s) and abs(s) <= ratio * abs(s0):
            break
        if np.isfinite(s) and s < 0:
            lo, s_lo = alpha, s
            s_hi = 0.5 * s_hi if side == -1 and np.isfinite(s_hi) else s_hi   # Illinois
            side = -1
        else:
            hi, s_hi = alpha, s
            s_lo = 0.5 * s_lo if side == 1 else s_lo
            side = 1
        if alpha <= smallest:
            break
    return best
