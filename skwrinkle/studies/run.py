"""Solving global/local cases: :func:`run_case` (one case, with two fallbacks for a
stabilised solve that fails) and :func:`run_study` (many, over a ``concurrent.futures``
executor: local processes by default, :class:`InlineExecutor` for one at a time in this
process, or a Dask distributed client's ``client.get_executor()`` unchanged).
"""
from __future__ import annotations

import concurrent.futures as cf
import os
import time
import warnings
from collections.abc import Iterable
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..io import library_commit
from ..solvers import Stabilisation
from .cache import Cache, cache_folder, code_hash
from .cases import DEFAULT_CACHE, Case, CaseResult, cache_name, load_cached

#: damping factor c [N s/mm, in load-factor time] given when the automatic choice fails,
#: at t = 10 µm (scaled with the thickness): the automatic choice for GM1 x LM5 at 10 µm
FALLBACK_DAMPING = 4.185e-6


def _failed_at_the_start(err: Exception) -> bool:
    """Whether the load stepping failed before any load was carried: the first undamped
    increment did not converge, or the damping factor could not be chosen from it."""
    if isinstance(err, ValueError):
        return "cannot choose the damping factor" in str(err)
    return err.load_factor == 0


def _path_so_far(err):
    """The load path of the accepted increments before ``err`` (a NonConvergenceError)."""
    from ..solvers import LoadPath

    accepted = [row for row in err.table if row.accepted]
    history = {name: np.array([getattr(row, name) for row in accepted])
               for name in ("strain_energy", "external_work", "stabilisation_energy", "damping")}
    return LoadPath(err.x, np.array([row.load_factor for row in accepted]), err.table, [],
                    **history)


def _kept_stabilised(model, err, seconds: float):
    """The last stabilised state at the full load, as a ShellResult, and what describes
    it (the damping kept, its energy ratio, the undamped residual)."""
    from ..globallocal import ShellResult

    shell, line, system = model.parts.shell, model.boundary.region.aa_line(), model.system
    path = _path_so_far(err)
    result = ShellResult(model.parts, err.x, path, line,
                         shell.deflection_at(err.x[:shell.ndofs], line.points), seconds)
    return result, {"damping": float(path.damping[-1]),
                    "energy_ratio": float(path.stabilisation_energy[-1] / path.strain_energy[-1]),
                    "undamped_residual_N": system.residual_norm(err.x),
                    "load_norm_N": float(np.linalg.norm(system.external)), "reason": str(err)}


def _one_way(case: Case, global_result, model, stepping, resume, fallbacks: bool, t2: float):
    """The one-way local solve of ``case``, with the fallbacks of :func:`run_case`:
    (result, summary, fallback)."""
    from ..globallocal import GlobalLocalResult, solve_local
    from ..solvers import NonConvergenceError

    fallback = None
    try:
        try:
            result = solve_local(model, stabilisation=case.stabilisation, resume=resume,
                                 **stepping)
        except (ValueError, NonConvergenceError) as err:
            if not (fallbacks and _failed_at_the_start(err)):
                raise
            c = FALLBACK_DAMPING * case.problem.thickness / 0.01
            fallback = {"damping_factor": c, "reason": str(err),
                        "seconds_lost": time.perf_counter() - t2}
            warnings.warn(f"{case.label or case.key()}: {err}; solving again with c = {c:.3e} "
                          "given", RuntimeWarning, stacklevel=3)
            again = replace(case.stabilisation or Stabilisation(), damping_factor=c)
            result = solve_local(model, stabilisation=again, **stepping)
        summary = GlobalLocalResult(global_result, model, result).summary()
        summary["local"]["static_equilibrium"] = True
    except NonConvergenceError as err:
        if not fallbacks or err.load_factor < 1 - 1e-9:
            raise
        result, stabilised = _kept_stabilised(model, err, time.perf_counter() - t2)
        summary = GlobalLocalResult(global_result, model, result).summary()
        summary["local"].update(static_equilibrium=False, stabilised=stabilised)
        warnings.warn(f"{case.label or case.key()}: damping not released ({err}); kept the "
                      f"stabilised state, c = {stabilised['damping']:.3e}, undamped residual "
                      f"{stabilised['undamped_residual_N']:.2e} N", RuntimeWarning, stacklevel=3)
    return result, summary, fallback


def _solve(case: Case, solver, progress, checkpoint, resume, fallbacks: bool):
    """The summary and arrays of ``case``, solved (see :func:`run_case`)."""
    from ..globallocal import local_model
    from ..problems.corner import solve_global
    from ..solvers import read_checkpoint

    # read now: the resumed run writes its own checkpoints over the same file
    seconds_before = None if resume is None else read_checkpoint(resume)[0]["seconds"]
    t0 = time.perf_counter()
    global_result = solve_global(case.problem, max_iter=30)
    t1 = time.perf_counter()
    model = local_model(global_result, case.options)
    t2 = time.perf_counter()
    stepping = dict(solver=solver, progress=progress, checkpoint=checkpoint)
    if case.options.coupling == "one-way":
        result, summary, fallback = _one_way(case, global_result, model, stepping, resume,
                                             fallbacks, t2)
    else:                                           # two-way: no fallbacks
        from ..globallocal.coupling import two_way
        pair = two_way(global_result, case.options, model=model,
                       stabilisation=case.stabilisation, resume=resume, **stepping)
        result, summary, fallback = pair.result, pair.summary(), None
        summary["local"]["static_equilibrium"] = True
    local = summary["local"]
    local["damping_fallback"] = fallback
    if resume is not None:
        local["resumed_from"] = {"checkpoint": str(resume), "seconds_before": seconds_before}
    local["stabilisation_given"] = (None if case.stabilisation is None
                                    else case.stabilisation.changed())
    summary["library"] = library_commit()
    summary["code_hash"] = code_hash()
    t3 = time.perf_counter()
    summary["timings_s"] = {"global": t1 - t0, "local_build": t2 - t1, "local_solve": t3 - t2}
    mesh = result.shell.mesh
    return summary, {"s": result.line.s, "w_line": result.w_line, "points": mesh.p,
                     "triangles": mesh.t, "w": result.w}


def run_case(case: Case, cache: Path | str = DEFAULT_CACHE, *, solver=None, progress=None,
             checkpoint=None, resume=None, fallbacks: bool = True) -> CaseResult:
    """Solve ``case`` (global, then local) unless its result is in ``cache``.

    Two fallbacks keep a study going where the stabilised solve of the local model fails
    (both recorded in the summary, under ``local.damping_fallback``,
    ``local.static_equilibrium`` and ``local.stabilised``; see figures/README.md,
    *Caches and fallbacks*):

    - the load stepping fails before carrying any load (the first, undamped increment
      does not converge, or the damping factor c cannot be chosen from it): the solve is
      redone with c given, :data:`FALLBACK_DAMPING` scaled by t / 10 µm, the other
      settings of ``case.stabilisation`` kept;
    - the load reached factor 1 but the damping cannot be released to a static
      equilibrium: the last stabilised state at the full load is kept (as ABAQUS
      ``*STATIC, STABILIZE`` reports it), with the damping c kept, the undamped residual
      and the stabilisation energy ratio.

    Parameters
    ----------
    case : Case
        The analysis; its key and the code hash name its cache file (:func:`cache_name`).
    cache : path
        Folder of the cached results.
    solver : LinearSolver, str or None
        The linear solver of the local solve (None: ``case.solver``); pass a
        :class:`~skwrinkle.solvers.LinearSolver` to read its statistics afterwards.
    progress : callable, optional
        Called with each row of the load-stepping table
        (:func:`~skwrinkle.solvers.print_progress` prints it).
    checkpoint : path, optional
        A file the load stepping writes its state to as it goes.
    resume : path, optional
        A checkpoint of this case's load stepping (same settings) to go on from; the
        summary records it and the seconds its earlier session(s) spent.
    fallbacks : bool
        Whether the two fallbacks above are tried (False: the failure is raised).

    Returns
    -------
    CaseResult
        The summary and the deflections; ``cached`` tells whether it was read back.
    """
    cached = load_cached(case, cache)
    if cached is not None:
        return cached
    cache = cache_folder(cache, writing=True)
    summary, arrays = _solve(case, case.solver if solver is None else solver, progress,
                             checkpoint, resume, fallbacks)
    Cache(cache).save(cache_name(case), summary, arrays)
    return CaseResult(case, summary, arrays["s"], arrays["w_line"], arrays["points"],
                      arrays["triangles"], arrays["w"])


class InlineExecutor(cf.Executor):
    """A ``concurrent.futures`` executor that runs each call at once in this process:
    the cases of a study one at a time, a load-stepping table printed as it goes."""

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as err:
            future.set_exception(err)
        return future


class CaseFailure(NamedTuple):
    """A case of a study that gave no result: why (``message``, and the ``exception``
    raised), and whether it was ``lost``: its worker process died, in the study's pool
    and again alone in a fresh one, instead of the case raising an error."""

    case: Case
    message: str
    exception: BaseException
    lost: bool = False


class StudyResults(list):
    """The results of a study, a list in the order of its cases (None for a case not
    cached with ``cached_only``, or failed), and ``failures``: {index: CaseFailure} of
    the cases that gave none."""

    def __init__(self, results=(), failures=None):
        super().__init__(results)
        self.failures = dict(failures or {})


class StudyError(RuntimeError):
    """Cases of a study failed. Every other case was solved and cached all the same;
    ``results`` (a :class:`StudyResults`) holds them, and ``failures`` what failed."""

    def __init__(self, results: StudyResults):
        self.results, self.failures = results, results.failures
        reasons = "; ".join(f"{_name(f.case)}: {f.message}" for f in self.failures.values())
        super().__init__(f"{len(self.failures)} of {len(results)} cases failed: {reasons}")


def fresh_process_pool() -> cf.Executor:
    """The pool a case lost to a dead worker process is solved again in: one process,
    for this case alone (a case that kills its worker again takes no other with it, and
    a worker killed for lack of memory has it all)."""
    return cf.ProcessPoolExecutor(max_workers=1)


def _name(case: Case) -> str:
    return case.label or case.key()


def _solved_note(result: CaseResult) -> str:
    local = result.summary["local"]
    kept = "" if local.get("static_equilibrium", True) else " (stabilised state kept)"
    return (f"solved, {local['counts']['dofs']} dofs, {local['newton']['iterations']} Newton "
            f"iterations, {local['wall_time_s']:.0f} s, max wrinkle height "
            f"{result.max_height_um:.3f} µm{kept}")


def _checked_cases(cases) -> list:
    """``cases`` as a list of Case, refused before anything runs when it is not one."""
    if isinstance(cases, Case) or not isinstance(cases, Iterable):
        raise TypeError(f"cases = {cases!r} is not allowed: an iterable of Case (one case: "
                        "[case])")
    cases = list(cases)
    for i, case in enumerate(cases):
        if not isinstance(case, Case):
            raise TypeError(f"cases[{i}] = {case!r} is not allowed: a Case")
    return cases


def _check_study_arguments(executor, progress, stepping_progress):
    if executor is not None and not isinstance(executor, cf.Executor):
        raise TypeError(f"executor = {executor!r} is not allowed: a concurrent.futures.Executor "
                        "instance (e.g. InlineExecutor(), a ProcessPoolExecutor, a Dask "
                        "client.get_executor()) or None (local processes)")
    for name, value in (("progress", progress), ("stepping_progress", stepping_progress)):
        if value is not None and not callable(value):
            raise TypeError(f"{name} = {value!r} is not allowed: a function or None")


def _on_executor(executor, indices, submit, finish):
    """Submit the cases ``indices`` to ``executor`` and ``finish`` each as it is done
    (a pool found broken at the submission gives a future holding that error)."""
    running = {}
    for i in indices:
        try:
            future = submit(executor, i)
        except cf.BrokenExecutor as err:
            future = cf.Future()
            future.set_exception(err)
        if future.done():
            finish(i, future)
        else:
            running[future] = i
    for future in cf.as_completed(running):
        finish(running[future], future)


def solve_all(executor, cases, todo, submit, results: StudyResults, note, solved) -> None:
    """Solve the cases ``todo`` (indices into ``cases``) on ``executor`` into ``results``:
    ``submit(pool, i)`` starts case i, ``solved(i)`` follows each that finished. A case
    whose worker process died is solved once more, alone, in a fresh process and is a
    failure (lost) if that dies too; any other error is a failure (``results.failures``).
    ``note(i, text)`` reports what happened to case i."""
    lost = []

    def finish(i, future, again=False):
        try:
            results[i] = future.result()
        except BrokenProcessPool as err:
            if not again:
                lost.append(i)
                note(i, "lost: its worker process died; it is solved again alone")
                return
            results.failures[i] = CaseFailure(cases[i], "lost: its worker process died, "
                                              "twice (killed, or out of memory?)", err, True)
            note(i, f"LOST: {results.failures[i].message}")
        except Exception as err:
            results.failures[i] = CaseFailure(cases[i], f"{type(err).__name__}: {err}", err)
            note(i, f"FAILED: {results.failures[i].message}")
        else:
            solved(i)

    _on_executor(executor, todo, submit, finish)
    for i in lost:
        with fresh_process_pool() as pool:
            _on_executor(pool, [i], submit, lambda i, future: finish(i, future, again=True))
    results.failures = dict(sorted(results.failures.items()))


def run_study(cases, cache: Path | str = DEFAULT_CACHE, executor: cf.Executor | None = None,
              progress=print, *, stepping_progress=None, fallbacks: bool = True,
              cached_only: bool = False, skip_failed: bool = False) -> StudyResults:
    """Run every case (cached ones are read back at once) on ``executor``.

    A case that fails does not stop the others: every case is run, each result solved
    is cached as it comes, and the failures are reported at the end (a
    :class:`StudyError`, or with ``skip_failed`` the ``failures`` of the results). A
    case lost because a worker process died (``BrokenProcessPool``: killed, out of
    memory; the other cases in that pool are lost with it) is solved again once, alone
    in a fresh process (:func:`fresh_process_pool`), and reported lost if it dies again.

    Parameters
    ----------
    cases : iterable of Case
        The analyses.
    cache : path
        Folder of the cached results (see :func:`run_case`).
    executor : concurrent.futures.Executor, optional
        Where the cases not cached are solved: default, a pool of local processes, one
        per core (at most one per case); :class:`InlineExecutor` for one at a time in
        this process; a Dask client's ``client.get_executor()``.
    progress : callable or None
        Called with a line of text as each case is read back, submitted, solved, fails
        or is lost.
    stepping_progress : callable, optional
        The ``progress`` of :func:`run_case`: each row of the load-stepping table.
    fallbacks : bool
        Passed on to :func:`run_case`.
    cached_only : bool
        Solve nothing: the cases not in the cache give None.
    skip_failed : bool
        Failed cases give None (each in ``failures``) instead of a StudyError.

    Returns
    -------
    StudyResults
        A list of CaseResult or None in the order of ``cases``; its ``failures`` maps
        the index of each case that failed to a :class:`CaseFailure`.

    Raises
    ------
    StudyError
        Some cases failed (not with ``skip_failed``): it lists them, and its ``results``
        hold every other one.
    """
    cases = _checked_cases(cases)
    _check_study_arguments(executor, progress, stepping_progress)
    folder = cache_folder(cache)
    results = StudyResults([None] * len(cases))

    def note(i, text):
        if progress:
            progress(f"[{i + 1}/{len(cases)}] {_name(cases[i])}: {text}")

    def submit(pool, i):
        note(i, "solving")
        return pool.submit(run_case, cases[i], folder, progress=stepping_progress,
                           fallbacks=fallbacks)

    todo = []
    for i, case in enumerate(cases):
        results[i] = load_cached(case, folder)
        if results[i] is not None:
            note(i, "cached")
        elif cached_only:
            note(i, "not in the cache, skipped")
        else:
            todo.append(i)
    if not todo:
        return results
    cache_folder(folder, writing=True)
    own = executor is None
    executor = executor or cf.ProcessPoolExecutor(max_workers=min(len(todo), os.cpu_count() or 1))
    try:
        solve_all(executor, cases, todo, submit, results, note,
                  lambda i: note(i, _solved_note(results[i])))
    finally:
        if own:
            executor.shutdown()
    if results.failures and not skip_failed:
        first = next(iter(results.failures.values())).exception
        raise StudyError(results) from first
    return results


def stabilisation_for(items, thickness_um: float, label: str | None = None):
    """The Stabilisation that command-line items give one case, or None for the default.

    ``items`` are ``NAME=VALUE`` strings (:meth:`Stabilisation.from_strings`) for every
    case, ``2um:NAME=VALUE`` for the cases of one thickness [um] (10um or 2um), and
    ``10um/LM9:NAME=VALUE`` for one local mesh (the case's ``label``) of one thickness."""
    if isinstance(items, str) or not isinstance(items, Iterable):
        raise TypeError(f"items = {items!r} is not allowed: a list of NAME=VALUE strings "
                        "(one item: [item])")
    mine = []
    for item in items:
        where, sep, option = item.partition(":")
        thickness, _, mesh = where.partition("/")
        if not sep:
            mine.append(item)
        elif thickness not in ("10um", "2um") or (mesh and not mesh.startswith("LM")):
            raise ValueError(f"--stabilisation {item!r}: the prefix must be 10um:, 2um: or "
                             "one with a local mesh, e.g. 10um/LM9:")
        elif float(thickness[:-2]) == thickness_um and mesh in ("", label):
            mine.append(option)
    return Stabilisation.from_strings(mine) if mine else None
