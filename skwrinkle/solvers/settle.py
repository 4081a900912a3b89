r"""The final load: settle, push, release.

When the loading of a stabilised run reaches the target, the state may still lag
behind an instability (the damping holds unstable modes back: a damped step grows a
mode of :math:`K\phi = \mu D\phi`, :math:`\mu < 0`, only by
:math:`(c/\Delta\tau)/(c/\Delta\tau + \mu)`). Three stages, functions of the
:class:`~skwrinkle.solvers.run.Run`, take it to a stable static equilibrium:

1. :func:`settle`: damped steps in pseudo time at the final load until the undamped
   tangent is positive definite and the viscous force small; a state at rest on an
   unstable equilibrium may be kicked off it (``Stabilisation.saddle_kick``);
2. :func:`push_along_unstable_modes` (``Stabilisation.negative_curvature_modes``):
   before a settle step, the state moved along its most unstable modes to the least
   potential energy :math:`\Pi = E(x) - \lambda f_{ext}\cdot x` on each line;
3. :func:`release`: c taken to 0 in steps, then plain Newton (or trust-region Newton)
   to the static equilibrium.
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse.linalg as spla

from .linear import LinearSolver, as_linear_solver
from .newton import NewtonResult, force_scale
from .run import energies_after
from .stability import free_hessian
from .system import free_damping, quadratic_form
from .trust_region import definite_shift, lower_along, lowest_modes


def settle(run):
    r"""At the final load, go on in pseudo time with the damping until the state
    leaves any unstable equilibrium it lags behind and comes near a static one: while
    the undamped tangent has negative pivots and the state still moves, or the
    undamped residual is over ``settle_tolerance`` of the force scale, take stabilised
    steps (doubling :math:`\Delta\tau`, but not past half the last step that failed,
    a bound raised 1.5x per success; quartered when the damped tangent turns
    indefinite or Newton fails); a state that no longer moves gets the saddle kick,
    if one is set. Each accepted step is checkpointed; a run resumed here goes on
    with the step length it had (the bound from failed steps starts afresh).
    Skipped when the solver reports no inertia."""
    state, stab = run.state, run.stabilisation
    lam, c = state.lam, state.damping
    dtau = state.settle_dtau if state.settle_dtau > 0 else state.last_dtau
    rng = np.random.default_rng(stab.saddle_kick_seed)
    ceiling = np.inf                # half the last step that failed, raised 1.5x per success
    for _ in range(stab.max_settle_steps):
        negative, residual = _undamped(run, lam)
        if negative is None or (negative == 0 and residual <= stab.settle_tolerance):
            return
        if stab.saddle_kick > 0 and negative and residual <= 10 * run.settings["rtol"]:
            _kick(run, rng, lam, c)           # at rest on an unstable equilibrium
        if stab.negative_curvature_modes > 0 and negative:
            push_along_unstable_modes(run, lam, c, dtau)
        res, energies, seconds = run.attempt(lam, c, dtau, min_iter=1)
        why = f"undamped: {negative} negative pivots, residual {residual:.1e} of the force scale"
        if not res.converged or res.negative_pivots:
            run.record(lam, 0.0, res, c, seconds, False,
                       f"settle: dtau {dtau:.3e} too long ({why})")
            ceiling = 0.5 * dtau
            dtau *= 0.25
            if dtau < run.settings["min_increment"]:
                return
            continue
        motion = quadratic_form(run.damping, res.x - state.x)
        size = quadratic_form(run.damping, res.x)
        note = f"settle: dtau {dtau:.3e} ({why})"
        if energies[2] > stab.energy_tolerance * energies[0]:
            note += "; ratio over tolerance"
        run.record(lam, 0.0, res, c, seconds, True, note, energies)
        run.accept(res, lam, c, energies)
        if motion <= 1e-26 * size and stab.saddle_kick == 0:
            return                          # nothing grows: an exact equilibrium
        dtau, ceiling = min(2.0 * dtau, max(ceiling, dtau)), 1.5 * ceiling
        state.settle_dtau = dtau
        run.save()


def _kick(run, rng, lam, c):
    """Push the state off the unstable equilibrium it rests on: a random motion of
    the free dofs that carry mass, of M*-norm ``saddle_kick`` times the state's."""
    state, system, mass = run.state, run.system, run.mass
    z = np.zeros(system.ndofs)
    moving = system.free[mass[system.free] > 0]
    z[moving] = rng.standard_normal(moving.size)
    size = float(mass @ state.x**2)
    z *= run.stabilisation.saddle_kick * np.sqrt((size if size > 0 else 1.0) / (mass @ z**2))
    _move_to(run, state.x + z, lam, c, 0.0, "settle: kicked off an unstable equilibrium "
             f"(saddle_kick {run.stabilisation.saddle_kick:g})")


def _move_to(run, x, lam, c, seconds, note):
    """Put the state at x (a kick or a push, not a Newton solve): one accepted row
    and one entry of the path's history, with the energies at x."""
    f = np.asarray(run.system.internal(x)[0], dtype=float)
    energies = energies_after(run.system, run.state, x, f, lam, None)
    moved = NewtonResult(x, True, [], internal_force=f)
    run.record(lam, 0.0, moved, c, seconds, True, note, energies, iterations=0)
    run.accept(moved, lam, c, energies)


def push_along_unstable_modes(run, lam, c, dtau):
    r"""Lower the potential :math:`\Pi = E(x) - \lambda f_{ext}\cdot x` along the
    most unstable modes of the undamped tangent: the k lowest :math:`\mu` of
    :math:`K\phi = \mu D\phi` (shift-invert ARPACK on the positive definite
    :math:`K + sD`, s = c/Δτ doubled until definite, k = ``negative_curvature_modes``),
    and for each with :math:`\mu < 0` in turn the step :math:`x \pm \alpha\phi` of
    least :math:`\Pi` (the sign whose first step lowers :math:`\Pi` more;
    :math:`\alpha` from :math:`10^{-3}\|x\|_D`, divided by 8 until a side lowers
    :math:`\Pi`, then doubled while it falls). One table row says what was done."""
    state, system, stab = run.state, run.system, run.stabilisation
    t0 = time.perf_counter()
    free = system.free
    K = free_hessian(system, state.x)
    D = free_damping(run.damping, system)
    solver = as_linear_solver(run.solver, functions="replace")
    shift, A, factors, _ = definite_shift(K, D, solver, c / dtau, 2.0, 30)
    if shift is None:
        return _no_push(run, lam, c, t0, f"K + sD stayed indefinite up to s = "
                                         f"{c / dtau * 2.0**29:.3g}")
    try:
        mu, modes = lowest_modes(A, D, factors, shift, stab.negative_curvature_modes)
    except (np.linalg.LinAlgError, spla.ArpackNoConvergence, spla.ArpackError,
            ValueError) as err:                  # D singular (dense) or ARPACK failed
        return _no_push(run, lam, c, t0, f"the modes were not found ({err})")
    external = lam * system.external[free]

    def potential(x):
        return float(system.energy(x)) - float(external @ x[free])
    x = state.x.copy()
    energy = potential(x)
    size = np.sqrt(max(quadratic_form(D, x[free]), 0.0)) or 1.0
    pushed = []
    for j in np.argsort(mu):
        if mu[j] >= 0:
            break
        phi = np.zeros(system.ndofs)
        phi[free] = modes[:, j]
        x_new, lowered = lower_along(potential, x, phi, 1e-3 * size, energy)
        if lowered < energy:
            x, energy = x_new, lowered
            pushed.append(float(mu[j]))
    if not pushed:
        return _no_push(run, lam, c, t0, f"no push along the {int(np.count_nonzero(mu < 0))} "
                                         "unstable modes found lowered the potential energy")
    _move_to(run, x, lam, c, time.perf_counter() - t0,
             f"settle: pushed along {len(pushed)} unstable modes (mu {min(pushed):.3g} "
             f".. {max(pushed):.3g}), potential energy lowered to {energy:.6g}")


def _no_push(run, lam, c, t0, why):
    """A table row (not a state of the path) saying why nothing was pushed."""
    run.record(lam, 0.0, NewtonResult(run.state.x, True, []), c, time.perf_counter() - t0,
               False, f"settle: {why}", iterations=0)


def _undamped(run, lam) -> tuple[int | None, float]:
    """Negative pivots of the undamped tangent on the free dofs (None if unknown) and
    the undamped residual relative to the force scale (load and reactions)."""
    system = run.system
    f, K = system.internal(run.state.x)
    r = np.asarray(f, dtype=float) - lam * system.external
    scale = force_scale(system, r, lam)
    norm = float(np.linalg.norm(r[system.free]))
    residual = norm / scale if scale > 0 else (0.0 if norm == 0 else np.inf)
    if not isinstance(run.solver, LinearSolver):
        return None, residual
    try:
        return (run.solver.factorise(system.free_matrix(K), system.symmetric or None)
                .negative_pivots, residual)
    except np.linalg.LinAlgError:
        return None, residual


def release(run):
    r"""Release the damping at the final load: :math:`c\,r^k` for k = 1..release_steps,
    then plain Newton (c = 0). If Newton fails there (a soft mode still creeping), the
    release goes on gradually from the last damped state: c halved and
    :math:`\Delta\tau` doubled per step, plain Newton tried after each, up to
    ``max_settle_steps`` steps. A state that still cannot be released raises
    :class:`~skwrinkle.solvers.newton.NonConvergenceError` carrying the last (damped) converged state."""
    state, stab = run.state, run.stabilisation
    lam, dtau, c0 = state.lam, state.last_dtau, state.damping
    c = c0
    for k in range(1, stab.release_steps + 1):
        res, energies, seconds = run.attempt(lam, c0 * stab.release_factor**k, dtau)
        run.record(lam, 0.0, res, c0 * stab.release_factor**k, seconds, res.converged,
                   "release", energies)
        if not res.converged:
            break
        c = c0 * stab.release_factor**k
        run.accept(res, lam, c, energies)
    if _static(run, lam, dtau, "static"):
        return
    if run.can_minimise() and _static(run, lam, dtau, "static", shift=c / dtau):
        return
    for _ in range(stab.max_settle_steps):
        c, dtau = 0.5 * c, 2.0 * dtau
        res, energies, seconds = run.attempt(lam, c, dtau)
        run.record(lam, 0.0, res, c, seconds, res.converged, "gradual release", energies)
        if not res.converged:
            break
        run.accept(res, lam, c, energies)
        if _static(run, lam, dtau, "static"):
            return
    run.fail(f"could not release the damping at load factor {lam:.6g}: plain Newton from "
             "the stabilised state failed even after a gradual release; there may be no "
             "static equilibrium near it (the error carries the damped state)")


def _static(run, lam, dtau, note, shift=None) -> bool:
    """Plain Newton from the state (with a ``shift``: trust_region_newton from it);
    accept it (c = 0) if it converges."""
    res, energies, seconds = run.attempt(lam, 0.0, dtau, shift=shift)
    run.record(lam, 0.0, res, 0.0, seconds, res.converged, note, energies)
    if res.converged:
        run.accept(res, lam, 0.0, energies)
        run.state.damping = 0.0
    return res.converged

