r"""Load stepping: the load factor stepped from 0 to 1 with Newton at each step.

For load factors :math:`\lambda` from 0 to the target, :func:`load_stepping` solves the
:class:`~skwrinkle.solvers.system.System` at each step by
:func:`~skwrinkle.solvers.newton.newton`. Increments grow after easy steps and are cut
back after failed ones; a run that cannot go on raises
:class:`~skwrinkle.solvers.newton.NonConvergenceError` carrying the last converged
state. With a :class:`~skwrinkle.solvers.stabilisation.Stabilisation` the increments
are damped steps in the pseudo time :math:`\tau = \lambda` (see that module), and at
the final load the run settles and releases the damping
(:mod:`~skwrinkle.solvers.settle`). This module holds the loading stage,
:func:`load_increments`, and the entry point that runs the stages.
"""
from __future__ import annotations

import json
import os
from typing import Callable

import numpy as np

from .._compat import renamed_keyword
from .linear import as_linear_solver
from .loadpath import Increment, LoadPath
from .run import Run
from .settle import release, settle
from .stabilisation import EXTRAPOLATION_POWERS, Stabilisation
from .stability import stability
from .system import System, quadratic_form


def load_stepping(system: System, x0: np.ndarray | None = None, *, increment: float = 0.25,
                  min_increment: float = 1e-4, max_increment: float = 1.0,
                  target: float = 1.0, rtol: float = 1e-8, max_iter: int = 20,
                  easy_iterations: int = 5, predictor: bool = True, solver=None,
                  keep_states: bool = False,
                  progress: Callable[[Increment], None] | None = None,
                  stabilisation: Stabilisation | None = None,
                  check_stability: bool | None = None, stability_count: int = 6,
                  stability_tolerance: float = 1e-12, stability_eigenvalues: bool = True,
                  checkpoint: str | os.PathLike | None = None, checkpoint_every: int = 10,
                  resume: str | os.PathLike | None = None,
                  metadata: dict | None = None, solve=None) -> LoadPath:
    r"""Step the load factor from 0 to ``target`` with Newton at each step.

    The increment grows by 1.5 after a step that needed at most ``easy_iterations``
    iterations (not counting those spent at Newton's floor, see
    :func:`~skwrinkle.solvers.newton.newton`) and is quartered after a failure; below
    ``min_increment`` the run stops with
    :class:`~skwrinkle.solvers.newton.NonConvergenceError` carrying the last converged
    state.

    Parameters
    ----------
    system : System
        The problem.
    x0 : ndarray, optional
        The state at load factor 0 (None: zeros).
    increment, min_increment, max_increment : float
        The first, the least and the largest load increment, > 0.
    target : float
        The final load factor.
    rtol, max_iter : float, int
        Newton's relative tolerance and iterations per step.
    easy_iterations : int
        Steps that need at most this many iterations let the increment grow.
    predictor : bool
        Start each increment that follows an accepted one from the tangent predictor
        (:meth:`~skwrinkle.solvers.run.Run.predicted_start`: a solve with that
        increment's last factorisation) instead of the state with only its prescribed
        values moved; not after every ``checkpoint_every``-th accepted increment, where a
        resumed run starts, so that resuming stays bit for bit. False: the old start,
        which a run resumed from a checkpoint written before this setting keeps.
    solver : LinearSolver, str, callable or None
        A :class:`~skwrinkle.solvers.linear.LinearSolver`, a solver name or a function
        ``solve(A, b)``; None: ``LinearSolver("auto")``. Only a LinearSolver reports
        the inertia that the stabilised stepping uses to follow instabilities.
    keep_states : bool
        Keep every converged state in ``LoadPath.states``.
    progress : callable, optional
        Called with each :class:`~skwrinkle.solvers.loadpath.Increment` (a row of the
        table) as it is made, e.g. :func:`~skwrinkle.solvers.loadpath.print_progress`.
    stabilisation : Stabilisation, optional
        Adds the viscous forces :math:`(c/\Delta\lambda) M^*(x - x_n)` (needs
        ``system.mass``), lets the state settle at the final load, then releases them
        to a static equilibrium.
    check_stability : bool, optional
        Check the final state with :func:`~skwrinkle.solvers.stability.stability`
        (``stability_count`` eigenvalues, ``stability_tolerance``) and warn with
        :class:`~skwrinkle.solvers.stability.UnstableEquilibriumWarning` if it is
        unstable; default: when stabilised.
    stability_count, stability_tolerance : int, float
        See ``check_stability``.
    stability_eigenvalues : bool
        Also the lowest eigenvalues of a large tangent (ARPACK); False: the verdict of a
        large problem from the inertia of two factorisations alone, several times
        cheaper (:func:`~skwrinkle.solvers.stability.stability` with
        ``eigenvalues=False``; ``LoadPath.stability.eigenvalues`` is then empty).
    checkpoint : path, optional
        A .npz file written atomically every ``checkpoint_every`` accepted increments,
        when the loading reaches the target (before settling), at the end, and before a
        NonConvergenceError, with the state and metadata (format, version, load factor,
        c, the table, timings, ``metadata``; see
        :func:`~skwrinkle.solvers.checkpoint.read_checkpoint`).
    checkpoint_every : int
        See ``checkpoint``.
    resume : path, optional
        A checkpoint to go on from; with the same settings the result is bit-for-bit
        that of an uninterrupted run (``x0`` must then be None). A checkpoint written
        with other settings (those above, the stabilisation), other ``metadata`` or for
        another system (unknowns, supports, loads) is refused with
        :class:`~skwrinkle.solvers.checkpoint.CheckpointError` naming what differs; a
        different linear solver only warns.
    metadata : dict, optional
        JSON-serialisable, stored in the checkpoints and the result. On resume, every
        entry given must equal the checkpoint's (entries it does not give are not
        compared): describe the model here (e.g. its boundary conditions and seed) so
        that a checkpoint of another model is refused.
    solve
        The old name of ``solver``.

    Returns
    -------
    LoadPath
        The final state, the converged states' load factors and energies, the table of
        every attempt, the stability check and the solver's statistics.
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="load_stepping")
    for name, value in (("increment", increment), ("min_increment", min_increment),
                        ("max_increment", max_increment), ("rtol", rtol)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a number > 0, got {value}")
    for name, value in (("max_iter", max_iter), ("checkpoint_every", checkpoint_every),
                        ("stability_count", stability_count)):
        if not (isinstance(value, (int, np.integer)) and value >= 1):
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    if not isinstance(predictor, (bool, np.bool_)):
        raise ValueError(f"predictor must be True or False, got {predictor!r}")
    if not stability_tolerance >= 0:
        raise ValueError(f"stability_tolerance must be >= 0, got {stability_tolerance}")
    if not isinstance(stability_eigenvalues, (bool, np.bool_)):
        raise ValueError(f"stability_eigenvalues must be True or False, got "
                         f"{stability_eigenvalues!r}")
    if stabilisation is not None and not isinstance(stabilisation, Stabilisation):
        raise TypeError(f"stabilisation must be a Stabilisation or None, "
                        f"got {type(stabilisation).__name__}")
    if stabilisation is not None and (system.mass is None
                                      or not np.any(system.mass[system.free] > 0)):
        raise ValueError("stabilisation needs system.mass, the lumped unit-density mass, "
                         "> 0 on some free dofs (see skwrinkle.assembly.lumped_mass)")
    if (stabilisation is not None and stabilisation.negative_curvature_modes > 0
            and system.energy is None):
        raise ValueError("Stabilisation.negative_curvature_modes > 0 needs system.energy (the "
                         "push along unstable modes minimises the potential energy)")
    if (stabilisation is not None and stabilisation.trust_region == "always"
            and system.energy is None):
        raise ValueError('Stabilisation.trust_region = "always" needs system.energy (the '
                         "trust region minimises the potential energy)")
    if stabilisation is not None and stabilisation.gradient_length > 0 and system.gradient is None:
        raise ValueError("Stabilisation.gradient_length > 0 needs system.gradient (e.g. "
                         "ShellModel.deflection_gradient())")
    metadata = dict(metadata or {})
    try:
        json.dumps(metadata)
    except (TypeError, ValueError) as err:
        raise TypeError(f"metadata must be JSON-serialisable: {err}") from err
    if resume is not None and x0 is not None:
        raise ValueError("give x0 or resume, not both: a resumed run starts from its checkpoint")
    if check_stability is None:
        check_stability = stabilisation is not None
    run = Run(system, as_linear_solver(solver), stabilisation, progress, keep_states, checkpoint,
              metadata, dict(increment=increment, min_increment=min_increment,
                             max_increment=max_increment, target=target, rtol=rtol,
                             max_iter=int(max_iter), easy_iterations=easy_iterations,
                             predictor=bool(predictor)))
    run.start(x0, resume)
    load_increments(run, target, checkpoint_every)
    if run.state.stage == "loading":
        if stabilisation is not None and run.state.damping > 0:
            run.save()                       # a resumed run goes straight on to the settle
            settle(run)
            release(run)
        if check_stability:
            run.state.stability = stability(system, run.state.x, count=stability_count,
                                            tolerance=stability_tolerance, solver=run.solver,
                                            eigenvalues=stability_eigenvalues)
        run.state.stage = "done"
        run.save()
    return run.result()


def load_increments(run, target: float, checkpoint_every: int) -> None:
    r"""Increments up to the target load factor. With stabilisation, an increment
    whose damped tangent :math:`K + (c/\Delta\tau)M^*` has negative pivots is cut
    back: for a mode of eigenvalue :math:`-\mu` the implicit step amplifies by
    :math:`1/(1 - \Delta\tau\mu/c)`, which only grows when that tangent stays
    positive definite; a longer step would converge onto the unstable branch. The
    first, undamped increment is cut back the same way (c is calibrated on it); if
    no shorter one converges, c comes from the converged one past the instability and
    the increment is redone damped."""
    state, stab, s = run.state, run.stabilisation, run.settings
    reductions = increases = 0
    fallback = None                   # a converged attempt redone with a lower c
    past_instability = None           # the converged first increment that was too long
    while state.stage == "loading" and state.lam < target * (1 - 1e-12):
        dlam = min(state.dlam, target - state.lam)
        lam = state.lam + dlam
        c = state.damping if stab is not None else 0.0
        res, energies, seconds = run.attempt(lam, c, dlam)
        note = ""
        # the first, undamped increment must stay below the first instability too:
        # the damping factor is calibrated on it
        first = stab is not None and not state.damping_chosen
        accepted_lag = c > 0 and dlam <= stab.accept_indefinite_below
        too_long = (res.converged and (c > 0 or first) and bool(res.negative_pivots)
                    and 0.25 * dlam >= s["min_increment"] and not accepted_lag)
        if first and too_long and past_instability is None:
            past_instability = (res, energies, dlam)
        if first and not res.converged and past_instability is not None:
            # no stable first increment converges (a thin sheet whose free edges buckle
            # at any load): c from the converged one, not its state
            first_res, first_energies, first_dlam = past_instability
            state.damping = _initial_damping(stab, run.damping, state, first_res.x,
                                             first_energies, first_dlam)
            state.damping_chosen, state.dlam, past_instability = True, first_dlam, None
            run.record(lam, dlam, res, c, seconds, False,
                       f"failed; c chosen: {state.damping:.3e} from the first increment "
                       "past the instability, redone damped")
            continue
        if not res.converged or too_long:
            if fallback is not None:
                run.record(lam, dlam, res, c, seconds, False,
                           "damped tangent indefinite with lower c" if too_long
                           else "failed with lower c")
                res, energies, c = fallback
                state.damping, note = c, "ratio over tolerance"
                run.record(lam, dlam, res, c, 0.0, True, note + " (earlier attempt)",
                           energies, iterations=0)
            elif (not too_long and stab is not None and stab.adaptive and c > 0
                  and increases < stab.max_damping_increases):
                state.damping, increases = 10 * c, increases + 1
                run.record(lam, dlam, res, c, seconds, False, "c increased")
                continue
            else:
                run.record(lam, dlam, res, c, seconds, False,
                           ("cut back: damped tangent indefinite" if c > 0 else
                            "cut back: first increment past an instability")
                           if too_long else f"cut back: Newton {res.reason}")
                state.dlam, reductions, increases, fallback = 0.25 * dlam, 0, 0, None
                if state.dlam < s["min_increment"] and run.can_minimise():
                    state.trust_region, state.damping, state.dlam = True, 0.0, dlam
                    state.damping_chosen = True
                    continue
                if state.dlam < s["min_increment"]:
                    run.fail(f"load stepping stopped at load factor {state.lam:.6g}: "
                             f"Newton failed ({res.reason}) even with an increment below "
                             f"min_increment = {s['min_increment']:g}")
                continue
        else:
            if stab is not None and not state.damping_chosen:
                state.damping = _initial_damping(stab, run.damping, state, res.x, energies,
                                                 dlam)
                state.damping_chosen, note = True, f"c chosen: {state.damping:.3e}"
            elif stab is not None and stab.adaptive and c > 0:
                over, factor = _over_tolerance(stab, state, energies)
                if over and reductions < stab.max_damping_reductions:
                    fallback = (res, energies, c)
                    state.damping, reductions = factor * c, reductions + 1
                    run.record(lam, dlam, res, c, seconds, False, "c reduced", energies)
                    continue
                if over:
                    note = "ratio over tolerance"
            if c > 0 and res.negative_pivots:
                note = (note + "; " if note else "") + (
                    "damped tangent indefinite, accepted" if accepted_lag
                    else "lags the instability")
            run.record(lam, dlam, res, c, seconds, True, note, energies)
        run.accept(res, lam, c, energies)
        state.last_dtau, state.accepted = dlam, state.accepted + 1
        state.dlam = (min(1.5 * dlam, s["max_increment"])
                      if res.iterations - res.stalled <= s["easy_iterations"] else dlam)
        reductions = increases = 0
        fallback = None
        if state.accepted % checkpoint_every == 0:
            run.save()
            run.predictor = None                    # as a run resumed from here starts


def _initial_damping(stabilisation, damping, state, x, energies, dtau) -> float:
    """c from the first (undamped) increment: its dissipation would be the fraction
    eta of its energy, the larger of its strain-energy gain and its external work (a
    prestressed part relaxing in the first increment can make the gain negative), or
    else the strain energy at its end; extrapolated over the step, that energy is
    divided by dtau**p (``energy_extrapolation``)."""
    dx = x - state.x
    motion = quadratic_form(damping, dx)
    energy = max(energies[0] - state.strain_energy, energies[1] - state.external_work)
    if not energy > 0:
        energy = energies[0]
    if not (motion > 0 and energy > 0):
        raise ValueError(
            "cannot choose the damping factor from the first increment: it has "
            f"energy {energy:.3g} and mass-weighted motion {motion:.3g} (both must be "
            "> 0); give Stabilisation(damping_factor=...)")
    p = EXTRAPOLATION_POWERS[stabilisation.energy_extrapolation]
    return stabilisation.dissipated_energy_fraction * energy * dtau**(1 - p) / motion


def _over_tolerance(stabilisation, state, energies) -> tuple[bool, float]:
    """Whether the last increment pushed E_s/E over the tolerance, and the factor on c
    that would bring the total to half the tolerance (clipped to [0.01, 0.5])."""
    strain, _, stab = energies
    tol = stabilisation.energy_tolerance
    d_strain, d_stab = strain - state.strain_energy, stab - state.stabilisation_energy
    ratio = stab / strain if strain > 0 else np.inf
    over = ratio > tol and d_stab > 0 and (d_strain <= 0 or d_stab > tol * d_strain)
    factor = 0.1
    if over and strain > 0:
        factor = (0.5 * tol * strain - state.stabilisation_energy) / d_stab
    return over, float(np.clip(factor, 0.01, 0.5))
