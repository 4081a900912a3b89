"""Global/local cases of the corner-loaded membrane, their cached results, and the
paper's studies built from them: mesh convergence, thickness, boundary conditions and
load level.

A :class:`Case` is one global/local analysis. Its result (the summary and the
deflections along AA' and over the local mesh) is saved once under a name made from
every parameter and the code that computes it (:func:`cache_name`,
:class:`~skwrinkle.studies.cache.Cache`), so a figure re-plots without re-solving
(:mod:`~skwrinkle.studies.run` solves them) until the numerics change.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..globallocal import LocalOptions
from ..meshes import LOCAL_DENSITIES
from ..problems.corner import CornerMembrane
from ..solvers import LINEAR_SOLVER_NAMES, LinearSolver, Stabilisation
from .cache import DEFAULT_CACHE, Cache, cache_folder, with_code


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

    def __post_init__(self):
        """Refuse parts of the wrong type here, not in a worker after the global solve."""
        for name, kind in (("problem", CornerMembrane), ("options", LocalOptions)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"Case {name} = {getattr(self, name)!r} is not allowed: "
                                f"a {kind.__name__}")
        if not (self.stabilisation is None or isinstance(self.stabilisation, Stabilisation)):
            raise TypeError(f"Case stabilisation = {self.stabilisation!r} is not allowed: "
                            "a Stabilisation or None (the default)")
        if isinstance(self.solver, str) and self.solver not in LINEAR_SOLVER_NAMES or \
                not isinstance(self.solver, (str, LinearSolver)):
            raise ValueError(f"Case solver = {self.solver!r} is not known: a LinearSolver or "
                             f"one of {LINEAR_SOLVER_NAMES}")

    def key(self) -> str:
        """A hash of every parameter that changes the result (not the label or solver);
        a stabilisation given adds ``-stabilisation-<its key>``, so the cases without one
        keep the keys they had before the field existed. The code that computes the
        result is the other part of its cache name (:func:`cache_name`)."""
        data = {"problem": asdict(self.problem), "options": self.options.as_record(),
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
    """The name of ``case`` in a :class:`Cache`: ``case-<key>-code-<code hash>``, its
    :meth:`Case.key` and the :func:`~skwrinkle.studies.cache.code_hash` of this code."""
    if not isinstance(case, Case):
        raise TypeError(f"case = {case!r} is not allowed: a Case")
    return with_code(f"case-{case.key()}")


def cache_file(case: Case, cache: Path | str = DEFAULT_CACHE) -> Path:
    """The file of ``case`` in the folder ``cache``: ``<cache_name(case)>.npz``."""
    return Cache(cache_folder(cache)).path(cache_name(case))


def load_cached(case: Case, cache: Path | str = DEFAULT_CACHE) -> CaseResult | None:
    """The result of ``case`` from the folder ``cache``, or None if it is not there (or
    its file cannot be read: see :meth:`Cache.read`)."""
    found = Cache(cache_folder(cache)).read(cache_name(case))
    if found is None:
        return None
    summary, a = found
    return CaseResult(case, summary, a["s"], a["w_line"], a["points"], a["triangles"], a["w"],
                      cached=True)


# ------------------------------------------------------------------ the paper's studies

def mesh_convergence(problem: CornerMembrane | None = None, meshes=range(1, 10),
                     options: LocalOptions | None = None) -> list:
    """GM1 x LMi for i in ``meshes`` (paper Fig. 6; densities 1, 2, 3, 4, 5, 6, 8, 10, 12)."""
    meshes = list(meshes)
    known = range(1, len(LOCAL_DENSITIES) + 1)
    if not all(isinstance(i, (int, np.integer)) and not isinstance(i, bool) and i in known
               for i in meshes):
        raise ValueError(f"meshes = {meshes!r} is not allowed: local meshes LM1 to "
                         f"LM{len(LOCAL_DENSITIES)}, given as integers 1 to {len(LOCAL_DENSITIES)}")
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
    loads = list(loads)
    if not all(np.ndim(pair) == 1 and np.size(pair) == 2 for pair in loads):
        raise ValueError(f"loads = {loads!r} is not allowed: (T1, T2) pairs in N")
    problem = problem or CornerMembrane()
    options = replace(options or LocalOptions(), density=density)
    return [Case(replace(problem, T1=T1, T2=T2), options, label=f"T1 = {T1:g} N, T2 = {T2:g} N")
            for T1, T2 in loads]


def coupling_study(problem: CornerMembrane | None = None, density: int = 5, options=None,
                   couplings=("one-way", "mixed", "iterative")) -> list:
    """The same local model coupled one-way (the paper), as the mixed model and by the
    two-way iteration (DESIGN.md §4.5b)."""
    problem = problem or CornerMembrane()
    options = replace(options or LocalOptions(), density=density)
    return [Case(problem, replace(options, coupling=c), label=c) for c in couplings]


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
