"""Parameter studies of the global/local analysis: mesh convergence, thickness, boundary
conditions and load level, run over a ``concurrent.futures`` executor and cached on disk.

A :class:`Case` is one global/local analysis of the corner-loaded membrane. Its result
(the summary and the deflections along AA' and over the local mesh) is saved once under
a key made from every parameter, so a figure re-plots without re-solving. Cases run on
any ``concurrent.futures.Executor``: local processes by default, or a Dask distributed
client's ``client.get_executor()`` unchanged.
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import os
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from . import __version__
from .globallocal import LocalOptions
from .io import atomic_write
from .meshes import LOCAL_DENSITIES
from .problems.corner import CornerMembrane

DEFAULT_CACHE = Path(os.environ.get("SKWRINKLE_CACHE", Path.home() / ".cache" / "skwrinkle"))


@dataclass(frozen=True)
class Case:
    """One global/local analysis: the problem (with its global mesh), the local options,
    the linear solver and a label for plots."""

    problem: CornerMembrane = field(default_factory=CornerMembrane)
    options: LocalOptions = field(default_factory=LocalOptions)
    solver: str = "auto"
    label: str = ""

    def key(self) -> str:
        """A hash of every parameter that changes the result (not the label or solver)."""
        data = {"problem": asdict(self.problem), "options": asdict(self.options),
                "version": __version__}
        return hashlib.sha1(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class CaseResult:
    """What a study keeps of a case."""

    case: Case
    summary: dict
    s: np.ndarray            # arc length along AA' [mm]
    w_line: np.ndarray       # w0 + w along AA' [mm]
    points: np.ndarray       # local mesh vertices (2, n)
    triangles: np.ndarray    # local mesh triangles (3, m)
    w: np.ndarray            # nodal w0 + w over the local mesh [mm]
    cached: bool = False

    @property
    def max_height_um(self) -> float:
        return self.summary["max_wrinkle_height_um"]


def _cache_file(case: Case, cache: Path) -> Path:
    return Path(cache) / f"case-{case.key()}.npz"


def _load(case: Case, path: Path) -> CaseResult:
    with np.load(path, allow_pickle=False) as z:
        return CaseResult(case, json.loads(str(z["summary"])), z["s"], z["w_line"], z["points"],
                          z["triangles"], z["w"], cached=True)


def run_case(case: Case, cache: Path | str = DEFAULT_CACHE) -> CaseResult:
    """Solve ``case`` (global, then local) unless its result is in ``cache``."""
    from .globallocal import GlobalLocalResult, local_model, solve_local
    from .problems.corner import solve_global
    path = _cache_file(case, Path(cache))
    if path.exists():
        return _load(case, path)
    global_result = solve_global(case.problem, max_iter=30)
    model = local_model(global_result, case.options)
    result = solve_local(model, solve=case.solver)
    summary = GlobalLocalResult(global_result, model, result).summary()
    mesh = result.shell.mesh
    with atomic_write(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, summary=json.dumps(summary, default=float), s=result.line.s,
                            w_line=result.w_line, points=mesh.p, triangles=mesh.t, w=result.w)
    return CaseResult(case, summary, result.line.s, result.w_line, mesh.p, mesh.t, result.w)


def run_study(cases, cache: Path | str = DEFAULT_CACHE, executor: cf.Executor | None = None,
              progress=print) -> list:
    """Run every case (cached ones are read back at once) on ``executor`` (default: a
    pool of local processes, one per core); results in the order of ``cases``."""
    cases = list(cases)
    results: list = [None] * len(cases)
    todo = []
    for i, case in enumerate(cases):
        path = _cache_file(case, Path(cache))
        if path.exists():
            results[i] = _load(case, path)
            if progress:
                progress(f"[{i + 1}/{len(cases)}] {case.label or case.key()}: cached")
        else:
            todo.append(i)
    if todo:
        own = executor is None
        executor = executor or cf.ProcessPoolExecutor(max_workers=min(len(todo), os.cpu_count() or 1))
        try:
            futures = {executor.submit(run_case, cases[i], cache): i for i in todo}
            for future in cf.as_completed(futures):
                i = futures[future]
                results[i] = future.result()
                if progress:
                    h = results[i].max_height_um
                    progress(f"[{i + 1}/{len(cases)}] {cases[i].label or cases[i].key()}: "
                             f"max wrinkle height {h:.3f} µm")
        finally:
            if own:
                executor.shutdown()
    return results


# ------------------------------------------------------------------ the paper's studies

def mesh_convergence(problem: CornerMembrane | None = None, meshes=range(1, 10),
                     options: LocalOptions | None = None) -> list:
    """GM1 x LMi for i in ``meshes`` (paper Fig. 6; densities 1, 2, 3, 4, 5, 6, 8, 10, 12)."""
    problem = problem or CornerMembrane()
    options = options or LocalOptions()
    return [Case(problem, replace(options, density=LOCAL_DENSITIES[i - 1]), label=f"LM{i}")
            for i in meshes]


def boundary_condition_study(problem: CornerMembrane | None = None, density: int = 5,
                             lbcs=("LBC1", "LBC2", "LBC3"), options=None) -> list:
    """The same local model under LBC1, LBC2 and LBC3 (paper Figs. 9-12)."""
    problem = problem or CornerMembrane()
    options = replace(options or LocalOptions(), density=density)
    return [Case(problem, replace(options, lbc=lbc), label=lbc) for lbc in lbcs]


def thickness_study(thicknesses=(0.01, 0.002), density: int = 5, options=None) -> list:
    """10 um and 2 um membranes, the loads scaled with the thickness (paper Fig. 7)."""
    options = replace(options or LocalOptions(), density=density)
    return [Case(CornerMembrane(thickness=t, T1=22.5 * t / 0.01, T2=30.0 * t / 0.01), options,
                 label=f"t = {t * 1e3:g} µm") for t in thicknesses]


def load_level_study(loads, problem: CornerMembrane | None = None, density: int = 5,
                     options=None) -> list:
    """The same membrane under several (T1, T2) pairs (paper Figs. 13-14)."""
    problem = problem or CornerMembrane()
    options = replace(options or LocalOptions(), density=density)
    return [Case(replace(problem, T1=T1, T2=T2), options, label=f"T1 = {T1:g} N, T2 = {T2:g} N")
            for T1, T2 in loads]


def plot_profiles(results, ax=None, unit=1e-3):
    """w along AA' of several results on one axes (convergence and LBC figures)."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for r in results:
        ax.plot(r.s, r.w_line / unit, label=r.case.label, lw=1)
    ax.set_xlabel("s along AA' [mm]")
    ax.set_ylabel("w [µm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    return ax


def plot_convergence(results, ax=None):
    """Maximum wrinkle height against the local mesh density."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    density = [r.case.options.density for r in results]
    ax.plot(density, [r.max_height_um for r in results], "o-", label="over the region")
    ax.plot(density, [r.summary["local"]["max_wrinkle_height_AA_um"] for r in results], "s--",
            label="along AA'")
    ax.set_xlabel("local mesh density (subdivisions of the global elements)")
    ax.set_ylabel("max wrinkle height [µm]")
    ax.grid(alpha=0.3)
    ax.legend()
    return ax
