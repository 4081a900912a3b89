"""Global/local cases of the corner-loaded membrane, their cached results, and the
paper's studies built from them: mesh convergence, thickness, boundary conditions and
load level.

A :class:`Case` is one global/local analysis. Its result (the summary and the
deflections along AA' and over the local mesh) is saved once under a key made from
every parameter (:class:`~skwrinkle.studies.cache.Cache`), so a figure re-plots without
re-solving (:mod:`~skwrinkle.studies.run` solves them).
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..globallocal import LocalOptions
from ..meshes import LOCAL_DENSITIES
from ..problems.corner import CornerMembrane
from ..solvers import Stabilisation
from .cache import Cache

DEFAULT_CACHE = Path(os.environ.get("SKWRINKLE_CACHE", Path.home() / ".cache" / "skwrinkle"))


@dataclass(frozen=True)
class Case:
    """One global/local analysis: the problem (with its global mesh), the local options,
    the linear solver, a label for plots and the stabilisation of the local solve
    (None: the default :class:`~skwrinkle.solvers.Stabilisation`)."""

    problem: CornerMembrane = field(default_factory=CornerMembrane)
    options: LocalOptions = field(default_factory=LocalOptions)
    solver: str = "auto"
    label: str = ""
    stabilisation: Stabilisation | None = None

    def key(self) -> str:
        """A hash of every parameter that changes the result (not the label or solver);
        a stabilisation given adds ``-stabilisation-<its key>``, so the cases without one
        keep the keys they had before the field existed."""
        data = {"problem": asdict(self.problem), "options": asdict(self.options),
                "version": __version__}
        key = hashlib.sha1(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]
        if self.stabilisation is None:
            return key
        return f"{key}-stabilisation-{self.stabilisation.key()}"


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


def cache_name(case: Case) -> str:
    """The name of ``case`` in a :class:`Cache`: ``case-<key>``."""
    return f"case-{case.key()}"


def cache_file(case: Case, cache: Path | str = DEFAULT_CACHE) -> Path:
    """The file of ``case`` in the folder ``cache``: ``case-<key>.npz``."""
    return Cache(cache).path(cache_name(case))


def load_cached(case: Case, cache: Path | str = DEFAULT_CACHE) -> CaseResult | None:
    """The result of ``case`` from the folder ``cache``, or None if it is not there."""
    store = Cache(cache)
    name = cache_name(case)
    if name not in store:
        return None
    summary, a = store.load(name)
    return CaseResult(case, summary, a["s"], a["w_line"], a["points"], a["triangles"], a["w"],
                      cached=True)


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
