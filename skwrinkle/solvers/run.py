r"""One load-stepping run: its settings, solver and
:class:`~skwrinkle.solvers.checkpoint.RunState`, and the bookkeeping every stage shares:
a Newton attempt from the state, a row of the table, an accepted state, a checkpoint,
the :class:`~skwrinkle.solvers.loadpath.LoadPath` at the end.

The stages are functions of a :class:`Run`: the loading in
:mod:`~skwrinkle.solvers.stepping`, the settle, push and release at the final load in
:mod:`~skwrinkle.solvers.settle`. Along the path the energies are totals after each
step from the state :math:`x_n`: the strain energy (``system.energy``, or the
trapezoidal work :math:`E_n + \tfrac12(f_n + f)\cdot\Delta x` of the internal forces),
the external work :math:`W_n + \tfrac12(p_n + p)\cdot\Delta x` and the stabilisation
energy :math:`E_{s,n} + \Delta x^T V\,\Delta x` (V the viscous matrix).
"""
from __future__ import annotations

import dataclasses
import time
import warnings

import numpy as np
import scipy.sparse as sp

from .checkpoint import (HISTORY, CheckpointError, RunState, load_checkpoint, read_checkpoint,
                         save_checkpoint)
from .linear import LinearSolver
from .loadpath import Increment, LoadPath
from .newton import NonConvergenceError, newton
from .stability import UnstableEquilibriumWarning
from .system import System, quadratic_form
from .trust_region import trust_region_newton


class Run:
    """One load-stepping run: the settings, the solver and the :class:`RunState`.

    ``damping`` is the damping of the viscous forces: ``system.mass`` (a vector), or
    :math:`M^* + \\ell^2 G` (a matrix) with ``Stabilisation.gradient_length``."""

    def __init__(self, system, solver, stabilisation, progress, keep_states, checkpoint,
                 metadata, settings):
        self.system, self.solver, self.stabilisation = system, solver, stabilisation
        self.progress, self.keep_states = progress, keep_states
        self.checkpoint, self.metadata = checkpoint, metadata
        self.settings = settings
        self.mass = system.mass
        length = 0.0 if stabilisation is None else stabilisation.gradient_length
        self.damping = (system.mass if length == 0 else
                        (sp.diags(system.mass) + length**2 * system.gradient).tocsr())
        # (x, f, K) at the state, Newton's next start when no prescribed value moves it
        self.known = None
        self.keeps_known = not np.any(system.prescribed)
        # (factorisation, K) of the last accepted increment, for the tangent predictor
        self.predictor = None
        self._factorised = (None, None)      # the last attempt's result, its factorisation

    def start(self, x0, resume):
        """The state at load factor 0 from x0 (None: zeros), or that of the checkpoint
        ``resume``, refused if it was written with other settings, metadata or system."""
        system = self.system
        if resume is not None:
            settings = self.checkpoint_settings()
            if "predictor" not in _recorded_settings(resume):
                self.settings["predictor"] = False    # written before it: the old start
                del settings["predictor"]
            self.state = load_checkpoint(resume, system, settings, self.metadata)
        else:
            x = np.zeros(system.ndofs) if x0 is None else np.array(x0, dtype=float)
            if x.shape != (system.ndofs,):
                raise ValueError(f"x0 must have shape ({system.ndofs},), got {x.shape}")
            f, K = system.internal(x)
            self.known = (x.copy(), f, K) if self.keeps_known else None
            s = self.settings
            self.state = RunState(x, np.asarray(f, dtype=float), 0.0,
                                  min(s["increment"], s["max_increment"]))
            if system.energy is not None:
                self.state.strain_energy = float(system.energy(x))
            if self.stabilisation is not None and self.stabilisation.damping_factor is not None:
                self.state.damping = self.stabilisation.damping_factor
                self.state.damping_chosen = True
            if self.stabilisation is not None and self.stabilisation.trust_region == "always":
                self.state.trust_region, self.state.damping_chosen = True, True
                self.state.damping = 0.0
        self.started = time.perf_counter() - self.state.seconds

    def checkpoint_settings(self) -> dict:
        """The settings a checkpoint records (and a resumed run must repeat): those of
        the stepping, the linear solver's name and the stabilisation."""
        return dict(self.settings, solver=getattr(self.solver, "name", "custom"),
                    stabilisation=None if self.stabilisation is None
                    else dataclasses.asdict(self.stabilisation))

    def save(self):
        """A checkpoint of the state (if the run writes them)."""
        if self.checkpoint is not None:
            self.state.seconds = time.perf_counter() - self.started
            save_checkpoint(self.checkpoint, self.state, self.system,
                            self.checkpoint_settings(), self.metadata, self.solver)

    def record(self, lam, dlam, res, c, seconds, accepted, note, energies=(np.nan,) * 3,
               iterations=None):
        """A row of the table for the attempt ``res``, passed to the progress callback."""
        state = self.state
        state.step += 1
        iterations = len(res.residuals) - 1 if iterations is None else iterations
        if res.converged and res.reason:
            note = f"{note}; {res.reason}" if note else res.reason
        if res.line_searches:
            searched = f"{res.line_searches} line searches"
            note = f"{note}; {searched}" if note else searched
        if res.factorisations:
            region = f"trust region, {res.factorisations} factorisations"
            note = f"{note}; {region}" if note else region
        row = Increment(state.step, lam, dlam, iterations,
                        res.residuals[-1] if res.residuals else np.nan, res.converged,
                        seconds, c, *energies, res.negative_pivots, accepted, note)
        state.rows.append(row)
        if self.progress:
            self.progress(row)

    def accept(self, res, lam, c, energies):
        """Make the converged ``res`` the state: a point of the path."""
        state = self.state
        state.strain_energy, state.external_work, state.stabilisation_energy = energies
        state.x, state.f, state.lam = res.x, np.asarray(res.internal_force, dtype=float), lam
        self.known = ((res.x, res.internal_force, res.tangent)
                      if self.keeps_known and res.tangent is not None else None)
        result, factorisation = self._factorised
        self.predictor = ((factorisation, res.tangent)
                          if self.settings.get("predictor") and result is res
                          and factorisation is not None and res.tangent is not None
                          and not state.trust_region else None)
        for key, value in zip(HISTORY, (lam, *energies, c)):
            state.history[key].append(value)
        if self.keep_states:
            state.states.append(res.x.copy())

    def fail(self, message):
        """Save and raise :class:`NonConvergenceError` with the last converged state."""
        self.save()
        raise NonConvergenceError(message, self.state.x, self.state.lam, self.state.rows)

    def attempt(self, lam, c, dtau, min_iter=0, shift=None):
        """Newton from the state to load factor lam with damping c over pseudo time dtau
        (at least ``min_iter`` updates); trust_region_newton (undamped, from the first
        shift ``shift``) when the loading goes on that way or a shift is given. Returns
        the result, the energies after it (nan if it failed) and its seconds."""
        viscosity = None if c == 0 else (c / dtau) * self.damping
        options = self.stabilisation
        t0 = time.perf_counter()
        factorisations = self._factorisations()
        if self.state.trust_region or shift is not None:
            res = trust_region_newton(self.system, self.state.x, lam, damping=self.damping,
                                      shift=shift or 0.0, rtol=self.settings["rtol"],
                                      solver=self.solver,
                                      progress=self._trust_region_progress(lam))
        else:
            start, predicted = self.predicted_start(lam)
            # its factors may go before Newton factorises
            self.predictor, self._factorised = None, (None, None)
            res = newton(self.system, start, lam, rtol=self.settings["rtol"],
                         max_iter=self.settings["max_iter"], solver=self.solver,
                         viscosity=viscosity, reference=self.state.x,
                         min_iter=max(min_iter, int(predicted)), known=self.known,
                         line_search=options is not None and options.line_search,
                         rate_check=0 if options is None else options.newton_rate_check)
        self._factorised = (res, self.solver.last_factorisation
                            if self._factorisations() > factorisations else None)
        energies = (energies_after(self.system, self.state, res.x, res.internal_force, lam,
                                   viscosity) if res.converged else (np.nan,) * 3)
        return res, energies, time.perf_counter() - t0

    def _factorisations(self) -> int:
        return self.solver.stats.factorisations if isinstance(self.solver, LinearSolver) else 0

    def predicted_start(self, lam) -> tuple[np.ndarray, bool]:
        r"""Newton's start at load factor lam, and whether it was predicted: the state
        moved along its tangent when the last accepted increment's factorisation is
        still at hand, else the state itself. With the prescribed motion
        :math:`\Delta x_D = (\lambda - \lambda_n)\bar x_D` and A that last damped tangent,

        .. math::  A\,\Delta x_f = -\left[f_{int}(x_n) - \lambda f_{ext}
                   + K_T(x_n)\,\Delta x_D\right]_f ,

        the residual linearised at :math:`x_n` (its viscous force vanishes there). A start
        moved only at its fixed dofs strains the row of elements along them alone; the
        predictor spreads that motion over the whole region for the price of a solve,
        not a factorisation."""
        state, system = self.state, self.system
        if self.predictor is None or lam == state.lam or not self.predictor[0].is_current:
            return state.x, False
        factorisation, K = self.predictor
        x = state.x.copy()
        x[system.fixed] = lam * system.prescribed
        r = state.f - lam * system.external + K @ (x - state.x)
        x[system.free] -= factorisation.solve(r[system.free])
        return x, True

    def can_minimise(self) -> bool:
        """Whether the trust-region fallback may run: asked for, with the energy and a
        solver that reports the inertia."""
        stab = self.stabilisation
        return (stab is not None and stab.trust_region != "off" and self.system.energy is not None
                and isinstance(self.solver, LinearSolver) and not self.state.trust_region)

    def result(self) -> LoadPath:
        """The path of the run; warns with :class:`UnstableEquilibriumWarning` if the
        final state was checked and is unstable."""
        state = self.state
        if state.stability is not None and not state.stability.stable:
            warnings.warn(f"the final state at load factor {state.lam:.6g} is not a stable "
                          f"equilibrium: {state.stability}", UnstableEquilibriumWarning,
                          stacklevel=3)
        return LoadPath(state.x, np.array(state.history["load_factors"]), state.rows,
                        state.states, *(np.array(state.history[k]) for k in HISTORY[1:]),
                        state.stability, getattr(self.solver, "stats", None),
                        time.perf_counter() - self.started, self.metadata, state.f)

    def _trust_region_progress(self, lam, every: int = 50):
        """With a progress table, a line every ``every`` updates of a long trust-region
        solve (one table row covers the whole solve)."""
        if self.progress is None:
            return None
        t0 = time.perf_counter()

        def report(update, sigma, residual, potential):
            if update % every == 0:
                print(f"      trust region at load factor {lam:.5g}: update {update}, shift "
                      f"{sigma:.2e}, residual {residual:.1e} of the force scale, potential "
                      f"{potential:.8e}, {time.perf_counter() - t0:.0f} s", flush=True)
        return report


def _recorded_settings(path) -> dict:
    """The load-stepping settings a checkpoint records ({} if it cannot be read:
    :func:`~skwrinkle.solvers.checkpoint.load_checkpoint` then says why)."""
    try:
        return read_checkpoint(path)[0].get("settings", {})
    except CheckpointError:
        return {}


def _external_forces(system: System, f: np.ndarray, lam: float) -> np.ndarray:
    """Forces the surroundings exert: loads on the free dofs, f_int at the supports."""
    p = lam * system.external
    p[system.fixed] = f[system.fixed]
    return p


def energies_after(system: System, state: RunState, x, f, lam, viscosity
                   ) -> tuple[float, float, float]:
    """Strain energy, external work and stabilisation energy after a step from
    ``state`` to x (internal forces f, load factor lam, viscosity v or V, None if
    undamped): the totals of the module docstring."""
    dx = x - state.x
    if system.energy is not None:
        strain = float(system.energy(x))
    else:
        strain = state.strain_energy + 0.5 * float((state.f + f) @ dx)
    p0, p1 = _external_forces(system, state.f, state.lam), _external_forces(system, f, lam)
    work = state.external_work + 0.5 * float((p0 + p1) @ dx)
    stab = state.stabilisation_energy + (0.0 if viscosity is None
                                         else quadratic_form(viscosity, dx))
    return strain, work, stab
