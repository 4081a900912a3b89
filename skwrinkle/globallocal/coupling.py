r"""The iterative, non-intrusive two-way coupling (Gendre, Allix, Gosselet & Comte,
Comput. Mech. 44, 2009; DESIGN.md §4.5b).

The global membrane and the local model stay as they are; they meet on :math:`\Gamma`
only. With the transfer :math:`u_L = T u_G` (:func:`~skwrinkle.globallocal.boundary.transfer_matrix`)
each iteration

1. solves the global membrane with a correction load :math:`\lambda` on its
   :math:`\Gamma` nodes (Newton at full load from the previous state),
2. solves the local model from its previous state with u, v on :math:`\Gamma` from
   the new global state, and
3. measures the out-of-balance of the mixed model on :math:`\Gamma`,

.. math::  R = r_C(u_G) - \lambda - T^T r_L ,

:math:`r_L` what holds the local model at its :math:`\Gamma` nodes (its internal less
its external forces there), :math:`r_C` the same of the global model's own parts inside
the region at the same state (a membrane model of the region's elements, built aside,
the global pins the region holds where they reach :math:`\Gamma`, less the part of the
global load the region carries, :func:`~skwrinkle.globallocal.mixed.region_loads`). The
global equilibrium :math:`f_{out} + r_C = f_{out}^{ext} + \lambda` makes R the residual
of the mixed model :math:`f^{ext}_{out} - f_{out} - T^T r_L`, so the fixed point is the
mixed model (:mod:`~skwrinkle.globallocal.mixed`). The update is
:math:`\lambda \leftarrow \lambda + \omega R` with Aitken's relaxation (Küttler & Wall 2008),

.. math::  \omega_{k} = -\omega_{k-1}\,
           \frac{R_{k-1}\cdot(R_k - R_{k-1})}{\|R_k - R_{k-1}\|^2},

and the iteration stops when :math:`\|R\|` is below ``tolerance`` times the force
:math:`\Gamma` carries in the one-way state, :math:`\max(\|r_C\|, \|T^T r_L\|)`.
Iteration 1 is the one-way analysis.
"""
from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from ..solvers import NonConvergenceError, Stabilisation, newton
from .boundary import gamma_global_nodes, transfer_matrix
from .continuation import continue_to
from .local import (LocalModel, ShellResult, check_global_result, solve_local,
                    with_gamma_displacements)
from .named import pins_on
from .mixed import check_vertex_dofs, global_pins, region_loads, region_membrane

__all__ = ["two_way", "CouplingOptions", "CouplingStep", "CouplingResult", "CouplingError", "ShellLocal",
           "MembraneLocal", "iterative_coupling", "print_coupling_progress"]


@dataclass(frozen=True)
class CouplingOptions:
    """Settings of the iteration: the mismatch ``tolerance`` (relative to the force on
    Gamma), at most ``max_iterations`` global/local solves, the first relaxation
    ``relaxation`` (then Aitken's if ``aitken``, in :data:`RELAXATION_RANGE`), the
    Newton tolerance ``rtol`` of the re-solves. A first relaxation well below 1: the
    membrane's wrinkled elements in the region are softer than the shell, so a full
    first correction overshoots, and a shell driven far past its state may not come
    back on the same branch."""

    tolerance: float = 1e-8
    max_iterations: int = 40
    relaxation: float = 0.25
    aitken: bool = True
    rtol: float = 1e-11

    def __post_init__(self):
        for name in ("tolerance", "relaxation", "rtol"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
                    or not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r} is not allowed: a number > 0")
        if isinstance(self.max_iterations, bool) or not isinstance(
                self.max_iterations, (int, np.integer)) or self.max_iterations < 1:
            raise ValueError(f"max_iterations = {self.max_iterations!r} is not allowed: an "
                             "integer >= 1")
        if not isinstance(self.aitken, bool):
            raise ValueError(f"aitken = {self.aitken!r} is not allowed: True or False")


@dataclass(frozen=True)
class CouplingStep:
    """One iteration: the mismatch ‖R‖ over the force scale, the relaxation applied
    after it, how far Gamma moved [um] since the last and since the one-way state, the
    Newton iterations of the two re-solves that led to it, the wall time so far [s]."""

    iteration: int
    mismatch: float
    relaxation: float
    gamma_change_um: float
    gamma_shift_um: float
    global_newton: int
    local_newton: int
    seconds: float


def print_coupling_progress(step: CouplingStep) -> None:
    """A progress line per coupling iteration."""
    print(f"  coupling iteration {step.iteration:3d}: mismatch {step.mismatch:.3e} of the "
          f"Gamma force, omega {step.relaxation:.3g}, Gamma moved {step.gamma_change_um:.3g} um "
          f"({step.gamma_shift_um:.3g} um from one-way), Newton {step.global_newton}+"
          f"{step.local_newton}, {step.seconds:.1f} s", flush=True)


#: the relative fall of the wrinkles, ``max abs(w - w0)``, in one Newton solve of the local shell
#: above which it counts as a jump towards the flat branch (and is cut back)
BRANCH_CHANGE = 0.25


#: Newton updates of one attempt of a local re-solve (a failed one is then cut back)
RESOLVE_ITERATIONS = 30
#: Aitken's relaxation is kept in this range
RELAXATION_RANGE = (0.01, 1.5)


#: how :class:`ShellLocal` re-solves the shell after a Gamma update
CONTINUATIONS = ("stabilised", "newton")


class ShellLocal:
    """The local shell model as the iteration sees it: solved once by the stabilised
    load stepping (the one-way analysis), then carried from its previous state to the
    new u, v on Gamma at full load: by default by the stabilised load stepping of the
    Gamma change (:func:`~skwrinkle.globallocal.continuation.continue_to`, with the
    ``stabilisation`` of ``stepping``), or, ``continuation="newton"``, by Newton with
    the change halved on failure."""

    def __init__(self, model: LocalModel, solver=None, solved: ShellResult | None = None,
                 continuation: str = "stabilised", **stepping):
        if continuation not in CONTINUATIONS:
            raise ValueError(f"continuation = {continuation!r} is not known: choose one of "
                             f"{CONTINUATIONS}")
        self.model, self.solver, self.stepping = model, solver, stepping
        self.continuation = continuation
        self.boundary = model.boundary
        self.first_result: ShellResult | None = solved
        self.step = 1.0                  # the part of a Gamma change that last converged
        self.paths = []                  # the load paths of the stabilised re-solves

    def first(self) -> np.ndarray:
        """The one-way solution: ``solved`` if given, else :func:`solve_local` with
        ``stepping`` (a checkpoint, a resume, a progress table)."""
        if self.first_result is None:
            self.first_result = solve_local(self.model, solver=self.solver, **self.stepping)
        return self.first_result.x

    def resolve(self, uv, x, rtol: float, cutbacks: int = 10):
        """The shell from ``x`` to u, v = ``uv`` on Gamma at full load (class docstring).
        Returns (NewtonResult, Newton updates)."""
        if self.continuation == "newton":
            return self.newton_resolve(uv, x, rtol, cutbacks)
        res, path = continue_to(self.model, x, uv, increment=self.step, rtol=rtol,
                                max_iter=RESOLVE_ITERATIONS, stabilisation=self.stabilisation(),
                                solver=self.solver, progress=self.stepping.get("progress"))
        if path is None:
            return res, 0
        self.paths.append(path)
        first = next((row for row in path.table if row.accepted), None)
        self.step = 1.0 if first is None else min(1.0, 2 * first.increment)
        return res, path.newton_iterations

    def stabilisation(self) -> Stabilisation:
        """The stabilisation of the re-solves: that of ``stepping`` with the damping
        factor c of the one-way loading (its last loading increment), unless it gives
        one. (c chosen on a ramp's own first increment would come from the state's whole
        strain energy when the Gamma change releases energy, orders of magnitude too
        large: the shell then lags far behind and the release costs more than the ramp.)"""
        given = self.stepping.get("stabilisation") or Stabilisation()
        if given.damping_factor is not None or self.first_result is None:
            return given
        loading = [row.damping for row in self.first_result.path.table
                   if row.accepted and row.increment > 0 and row.damping > 0]
        return replace(given, damping_factor=loading[-1]) if loading else given

    def newton_resolve(self, uv, x, rtol: float, cutbacks: int = 10):
        """Newton at full load from ``x`` to u, v = ``uv`` on Gamma. A post-buckled shell
        has soft modes, and Newton's first update along them can carry it to another
        branch, the flat one: a step whose wrinkles (``max abs(w - w0)``) fall by more than
        :data:`BRANCH_CHANGE` counts as failed, and the change of u, v is then applied
        in parts (halved up to ``cutbacks`` times; the next re-solve starts with the part
        that last converged), so that the shell follows its branch or the re-solve
        fails. Returns (NewtonResult, updates)."""
        d, gamma = self.model.shell.dofs, self.boundary.chain
        start = np.array([x[d.u[gamma]], x[d.v[gamma]]])
        done, step, updates, res = 0.0, self.step, 0, None
        while done < 1.0:
            target = min(1.0, done + step)
            system = with_gamma_displacements(self.model, start + target * (uv - start)).system
            res = newton(system, x, 1.0, rtol=rtol, max_iter=RESOLVE_ITERATIONS,
                         solver=self.solver)
            updates += len(res.residuals) - 1
            before, after = np.abs(x[d.w]).max(), np.abs(res.x[d.w]).max()
            if res.converged and after < (1 - BRANCH_CHANGE) * before:
                res = replace(res, converged=False, reason=f"the wrinkles fell from "
                              f"{before:.3g} to {after:.3g} mm in one step: a jump towards "
                              "the flat branch")
            if res.converged:
                x, done = res.x, target
                self.step, step = step, min(2 * step, 1.0)
            elif step < 0.5**cutbacks:
                return res, updates
            else:
                step *= 0.5
        return res, updates

    def reactions(self, x) -> np.ndarray:
        """What holds the shell on Gamma (2, n): its internal less its external forces
        there (an edge load of a description on a Gamma node)."""
        f, _ = self.model.parts.coupled.internal(x)
        f = f - self.model.parts.external
        d, gamma = self.model.shell.dofs, self.boundary.chain
        return np.array([f[d.u[gamma]], f[d.v[gamma]]])

    def result(self, x, seconds: float) -> ShellResult:
        parts, line = self.model.parts, self.model.boundary.region.aa_line()
        w_line = parts.shell.deflection_at(x[:parts.shell.ndofs], line.points)
        return ShellResult(parts, x, replace(self.first_result.path, x=x), line, w_line, seconds)


class MembraneLocal:
    """The global membrane's own elements on the region, with the global model's pins
    (cables, loads) whose edges the region holds and its supports, prescribed
    displacements and loads there, as a local model (density-1 boundary:
    Gamma's chain is the global nodes): driven by the global state it returns exactly
    the global model's Gamma forces, so the iteration must stop at once (a test of the
    coupling)."""

    def __init__(self, global_result, boundary):
        from ..solvers import System
        from .pinned import pins_and_cables
        problem, base = global_result.problem, global_result.membrane.mesh
        gm, region = global_result.model, boundary.region
        self.boundary, self.global_result = boundary, global_result
        membrane = region_membrane(gm.membrane, region.elements)
        held = {number for number, _ in pins_on(boundary.mesh, problem)}
        self.parts = pins_and_cables(membrane, global_pins(global_result, membrane.basis, held),
                                     problem.pin, problem.cable, problem.cable_length)
        u, v = membrane.basis.nodal_dofs
        self.g_nodes = gamma_global_nodes(boundary)[0]
        outside = np.setdiff1d(np.arange(base.nvertices), np.unique(base.t[:, region.elements]))
        self.gamma = np.concatenate([u[self.g_nodes], v[self.g_nodes]])
        fixed = np.concatenate([self.gamma, u[outside], v[outside]])
        n = membrane.ndofs
        external = self.parts.external.copy()
        external[:n] += region_loads(global_result, self)
        T = gm.T.tocoo()
        keep = ~np.isin(gm.system.fixed, np.concatenate([fixed, T.row[T.row != T.col]]))
        self.system = System(self.parts.ndofs, self.parts.coupled.internal, external,
                             np.concatenate([fixed, gm.system.fixed[keep]]),
                             np.concatenate([np.zeros(fixed.size), gm.system.prescribed[keep]]),
                             symmetric=True)
        self.x0 = self.parts.initial_state()
        self.x0[:n] = global_result.x[:n]
        self.x0[n:] = 0.0
        self.x0[self.parts.tip_dofs()] = global_result.x[np.concatenate(
            [gm.lines[c.number - 1].tip for c in self.parts.lines] or [np.zeros(0, int)])]

    def first(self) -> np.ndarray:
        uv = self.global_result.membrane.displacement[:, self.g_nodes]
        return self.resolve(uv, self.x0, 1e-11)[0].x

    def resolve(self, uv, x, rtol: float):
        prescribed = self.system.prescribed.copy()
        prescribed[np.searchsorted(self.system.fixed, self.gamma)] = np.concatenate(uv)
        res = newton(replace(self.system, prescribed=prescribed), x, 1.0, rtol=rtol)
        return res, len(res.residuals) - 1

    def reactions(self, x) -> np.ndarray:
        f, _ = self.parts.coupled.internal(x)
        return (f - self.system.external)[self.gamma].reshape(2, -1)


@dataclass(frozen=True)
class CouplingResult:
    """The converged iteration: the global state (x-y axes) and membrane result, the
    local state and result, the correction load on Gamma's global nodes (2, n) [N],
    the history and the wall time."""

    global_x: np.ndarray
    membrane: object
    local_x: np.ndarray
    local: object
    load: np.ndarray
    gamma_displacement: np.ndarray
    history: tuple
    seconds: float

    @property
    def iterations(self) -> int:
        return len(self.history)

    def summary(self) -> dict:
        last = self.history[-1]
        return {"kind": "iterative", "iterations": self.iterations, "mismatch": last.mismatch,
                "mismatch_history": [s.mismatch for s in self.history],
                "relaxation_history": [s.relaxation for s in self.history],
                "gamma_shift_um": last.gamma_shift_um,
                "correction_load_max_N": float(np.abs(self.load).max()),
                "wall_time_s": self.seconds}


class CouplingError(NonConvergenceError):
    """The iteration did not meet its tolerance: ``state`` is the last iterate (a
    :class:`CouplingResult`), ``x`` its local state, ``table`` the history."""

    def __init__(self, message, state: CouplingResult):
        super().__init__(message, state.local_x, 1.0, list(state.history))
        self.state = state


@dataclass
class _Iterate:
    k: int
    y_global: np.ndarray
    x_local: np.ndarray
    load: np.ndarray
    residual: np.ndarray | None = None
    omega: float = 1.0
    scale: float = 0.0
    uv0: np.ndarray | None = None
    uv: np.ndarray | None = None
    newton: tuple = (0, 0)
    history: list = field(default_factory=list)


def iterative_coupling(global_result, local, options: CouplingOptions = CouplingOptions(), *,
                       transfer: str = "spline", solver=None, progress=None, checkpoint=None,
                       resume=None, metadata=None) -> CouplingResult:
    r"""Iterate the global membrane and the local model to agreement on Gamma.

    Parameters
    ----------
    global_result : GlobalResult
        The one-way global analysis of any membrane
        (:func:`skwrinkle.problems.description_model.solve_description`,
        :func:`skwrinkle.problems.corner.solve_global`).
    local : ShellLocal, MembraneLocal or LocalModel
        The local model as a black box: ``first()``, ``resolve(uv, x, rtol)``,
        ``reactions(x)`` and its ``boundary`` (a LocalModel is wrapped in
        :class:`ShellLocal`).
    options : CouplingOptions
        Tolerance, iterations, relaxation.
    transfer : {'spline', 'fe'}
        The transfer T (the local model's own).
    solver : LinearSolver, str or None
        The linear solver of the global re-solves.
    progress : callable, optional
        Called with each :class:`CouplingStep` (e.g. :func:`print_coupling_progress`).
    checkpoint, resume : path, optional
        An .npz written atomically after every iteration; a run to resume from (the
        same ``metadata``).

    Returns
    -------
    CouplingResult

    Raises
    ------
    CouplingError
        When ``max_iterations`` pass or a re-solve fails; it carries the last iterate.
    """
    check_global_result(global_result, "iterative_coupling")
    check_vertex_dofs(global_result)
    if not isinstance(options, CouplingOptions):
        raise TypeError(f"options must be a CouplingOptions, got {type(options).__name__}")
    if isinstance(local, LocalModel):
        local = ShellLocal(local)
    t0 = time.perf_counter()
    gm, problem = global_result.model, global_result.problem
    boundary = local.boundary
    u_dofs, v_dofs = gm.membrane.basis.nodal_dofs
    g_nodes = gamma_global_nodes(boundary)[0]
    gamma_dofs = np.concatenate([u_dofs[g_nodes], v_dofs[g_nodes]])
    Tg = transfer_matrix(boundary, transfer, gm.membrane.basis.mesh.nvertices)[:, g_nodes]
    inside = region_membrane(gm.membrane, boundary.region.elements)
    n = gm.membrane.ndofs
    metadata = {"coupling": asdict(options), "transfer": transfer, **(metadata or {})}
    carried = region_loads(global_result, local)[gamma_dofs].reshape(2, -1)
    held = {number for number, _ in pins_on(boundary.mesh, problem)}
    reaching = [part for c in gm.lines if c.number in held and np.isin(c.pin.u, gamma_dofs).any()
                for part in (c.pin, c.cable)]       # the region's pins that reach Gamma

    def region_forces(x_global):
        f = inside.internal(x_global[:n])[0][gamma_dofs]
        for part in reaching:
            f = f + part.internal(x_global[:part.ndofs])[0][gamma_dofs]
        return f.reshape(2, -1) - carried

    def gamma_of(x_global):
        return (Tg @ x_global[gamma_dofs].reshape(2, -1).T).T

    if resume is not None:
        it = _load(resume, metadata)
        local.first()                        # the one-way local result (its path)
    else:
        x_local = local.first()
        it = _Iterate(0, global_result.path.x.copy(), x_local, np.zeros((2, g_nodes.size)),
                      omega=options.relaxation)
        if checkpoint is not None:
            _save(checkpoint, it, metadata)
    while True:
        x_global = gm.T @ it.y_global
        uv = gamma_of(x_global)
        r_C, r_L = region_forces(x_global), local.reactions(it.x_local)
        R = r_C - it.load - (Tg.T @ r_L.T).T
        if it.k == 0:
            it.scale = max(np.linalg.norm(r_C), np.linalg.norm(Tg.T @ r_L.T), 1e-300)
            it.uv0 = uv
        mismatch = float(np.linalg.norm(R) / it.scale)
        if it.residual is not None and options.aitken:
            dR = (R - it.residual).ravel()
            if dR @ dR > 0:
                omega = -it.omega * (it.residual.ravel() @ dR) / (dR @ dR)
                it.omega = float(np.clip(omega, *RELAXATION_RANGE))
        change = 0.0 if it.uv is None else float(np.abs(uv - it.uv).max() * 1e3)
        step = CouplingStep(it.k + 1, mismatch, it.omega, change,
                            float(np.abs(uv - it.uv0).max() * 1e3), *it.newton,
                            time.perf_counter() - t0)
        it.history.append(tuple(asdict(step).values()))
        it.uv = uv
        if progress:
            progress(step)
        state = _result(it, gm, local, uv, t0)
        if mismatch <= options.tolerance:
            return state
        if it.k + 1 >= options.max_iterations:
            raise CouplingError(f"the two-way coupling did not converge in {options.max_iterations} "
                                f"iterations: the mismatch on Gamma is {mismatch:.3e} of its "
                                f"force, the tolerance {options.tolerance:g} (give a larger "
                                "max_iterations or a smaller relaxation)", state)
        it.residual = R
        it.load = it.load + it.omega * R
        extra = np.zeros(gm.ndofs)
        extra[gamma_dofs] = it.load.ravel()
        system = replace(gm.system, external=gm.system.external + gm.T.T @ extra)
        res = newton(system, it.y_global, 1.0, rtol=options.rtol, max_iter=30, solver=solver)
        if not res.converged:
            raise CouplingError(f"the global re-solve of coupling iteration {it.k + 2} did not "
                                f"converge ({res.reason}): the correction load is too large "
                                "for a full-load Newton step (give a smaller relaxation)", state)
        it.y_global = res.x
        res_local, local_newton = local.resolve(gamma_of(gm.T @ res.x), it.x_local, options.rtol)
        if not res_local.converged:
            raise CouplingError(f"the local re-solve of coupling iteration {it.k + 2} did not "
                                f"converge ({res_local.reason})", state)
        it.x_local, it.k = res_local.x, it.k + 1
        it.newton = (len(res.residuals) - 1, local_newton)
        if checkpoint is not None:
            _save(checkpoint, it, metadata)


def _result(it: _Iterate, gm, local, uv, t0) -> CouplingResult:
    x_global = gm.T @ it.y_global
    membrane = gm.membrane.result(x_global[:gm.membrane.ndofs])
    seconds = time.perf_counter() - t0
    shell = local.result(it.x_local, seconds) if hasattr(local, "result") else None
    history = tuple(CouplingStep(*row) for row in it.history)
    return CouplingResult(x_global, membrane, it.x_local, shell, it.load.copy(), uv, history,
                          seconds)


def _save(path, it: _Iterate, metadata: dict) -> None:
    from ..io import atomic_write, json_text
    meta = {"format": "skwrinkle-coupling-1", "k": it.k, "omega": it.omega, "scale": it.scale,
            "newton": list(it.newton), "history": it.history, "metadata": metadata}
    arrays = {name: value for name, value in (
        ("y_global", it.y_global), ("x_local", it.x_local), ("load", it.load),
        ("residual", it.residual), ("uv0", it.uv0), ("uv", it.uv)) if value is not None}
    with atomic_write(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, meta=np.array(json_text(meta, indent=None)), **arrays)


def _load(path, metadata: dict) -> _Iterate:
    from ..io import json_text
    from ..solvers import CheckpointError
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in data.files if k != "meta"}
    except (OSError, KeyError, ValueError) as err:
        raise CheckpointError(f"coupling checkpoint {path} cannot be read ({err})") from None
    if meta.get("format") != "skwrinkle-coupling-1":
        raise CheckpointError(f"{path} is not a coupling checkpoint of skwrinkle")
    if json.loads(json_text(metadata, indent=None)) != meta["metadata"]:
        raise CheckpointError(f"cannot resume from coupling checkpoint {path}: it was written "
                              f"with {meta['metadata']}, this run has {metadata}")
    return _Iterate(meta["k"], arrays["y_global"], arrays["x_local"], arrays["load"],
                    arrays.get("residual"), meta["omega"], meta["scale"], arrays.get("uv0"),
                    arrays.get("uv"), tuple(meta["newton"]), [tuple(row) for row in meta["history"]])


def two_way(global_result, options, *, model: LocalModel | None = None, solver=None,
            coupling: CouplingOptions | None = None, progress=None, checkpoint=None,
            resume=None, **stepping):
    """The two-way analysis ``options.coupling`` ('mixed' or 'iterative') of a global
    result, as :func:`~skwrinkle.globallocal.local.global_local` returns it: a
    GlobalLocalResult whose ``result`` is the local shell's part and ``two_way`` the
    :class:`~skwrinkle.globallocal.mixed.MixedResult` or :class:`CouplingResult`.
    ``model``: the local model if built already. ``checkpoint``/``resume``: the mixed
    model's load stepping, or the iteration's one-way local solve, whose iterations go
    to ``<checkpoint>.coupling.npz`` (resumed from ``<resume>.coupling.npz`` if that
    exists); ``progress``: the load-stepping table, and a line per coupling iteration;
    ``stepping``: the other options of the load stepping."""
    from .local import GlobalLocalResult, local_model
    from .mixed import mixed_model, solve_mixed
    check_vertex_dofs(global_result)
    model = local_model(global_result, options) if model is None else model
    if options.coupling == "mixed":
        mixed = solve_mixed(mixed_model(global_result, options, model), solver=solver,
                            progress=progress, checkpoint=checkpoint, resume=resume, **stepping)
        return GlobalLocalResult(global_result, model, mixed.local, mixed)
    if options.coupling != "iterative":
        raise ValueError(f"coupling = {options.coupling!r} is not a two-way coupling: "
                         "choose 'mixed' or 'iterative'")
    local = ShellLocal(model, solver, progress=progress, checkpoint=checkpoint, resume=resume,
                       **stepping)
    iterations = None if checkpoint is None else f"{checkpoint}.coupling.npz"
    again = None if resume is None else f"{resume}.coupling.npz"
    result = iterative_coupling(global_result, local, coupling or CouplingOptions(),
                                transfer=options.transfer, solver=solver,
                                progress=None if progress is None else print_coupling_progress,
                                checkpoint=iterations,
                                resume=again if again and os.path.exists(again) else None,
                                metadata={"local": asdict(options)})
    return GlobalLocalResult(global_result, model, result.local, result)
