r"""What every global analysis builds and returns, whichever membrane it solves: the
pinned membrane on one dof vector (:class:`GlobalModel`), its load stepping
(:func:`membrane_load_path`) and the converged state (:class:`GlobalResult`).

The builders are :func:`skwrinkle.problems.description_model.described_model` (any
description) and :func:`skwrinkle.problems.corner.global_model` (the paper's square); the
rest of the procedure (region, boundary, local, coupling) reads only what is here.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..assembly import Coupled
from ..globallocal.pinned import line_counts, slightly_taut
from ..materials import SMALL_STRAIN_LIMIT, WRINKLED, LargeStrainWarning
from ..membrane import MembraneModel, MembraneResult
from ..solvers import LoadPath, NonConvergenceError, System, load_stepping

__all__ = ["GlobalModel", "GlobalResult", "membrane_load_path", "warn_large_strain",
           "MAX_ITER", "LARGE_STRAIN_AREA"]

#: Newton iterations per increment of a global analysis (20 fails on thick membranes of
#: the paper's square, t = 100 mm, where 30 converges)
MAX_ITER = 30
#: the fraction of the membrane strained beyond the small-strain limit above which a
#: global analysis warns (local peaks at the pins' ends do not count)
LARGE_STRAIN_AREA = 0.01


@dataclass(frozen=True)
class GlobalModel:
    """The global model: the membrane with its pins and cables (``lines``, one
    :class:`~skwrinkle.globallocal.pinned.PinnedLine` per pin of ``problem``) on one dof
    vector, its loads and supports. ``system`` is expressed in the rotated frame of the
    skew supports (see :mod:`skwrinkle.supports`); ``T`` maps it back, x = T y."""

    problem: object
    membrane: MembraneModel
    lines: tuple
    coupled: Coupled
    system: System
    T: object
    supports: dict           # name -> dof (in the rotated frame)

    @property
    def ndofs(self) -> int:
        return self.coupled.ndofs

    def counts(self) -> dict:
        mesh = self.membrane.basis.mesh
        return {"membrane_elements": int(mesh.nelements), "nodes": int(mesh.nvertices),
                **line_counts(self.lines), "dofs": int(self.ndofs)}


def membrane_load_path(model: GlobalModel, causes, progress=None, solver=None, **stepping):
    """The load stepping of a global membrane model from its slightly taut state: the full
    load first (the wrinkling law keeps no history, so the equilibrium does not depend on
    the path), cut back only when Newton fails. Returns the load path and its final state
    in x-y axes; a :class:`~skwrinkle.solvers.NonConvergenceError` carries the last
    converged state in x-y axes and the text ``causes()``."""
    y0 = model.T.T @ slightly_taut(model.ndofs, model.lines)
    options = {"increment": 1.0, "rtol": 1e-8, "max_iter": MAX_ITER, **stepping}
    try:
        path = load_stepping(model.system, y0, progress=progress, solver=solver, **options)
    except NonConvergenceError as error:
        raise NonConvergenceError(f"{error}; {causes()}", model.T @ error.x, error.load_factor,
                                  error.table) from error
    return path, model.T @ path.x


@dataclass(frozen=True)
class GlobalResult:
    """The converged global analysis: the state ``x`` in x-y axes (membrane, pin
    rotations, cable tips), the membrane's stresses, strains and wrinkle states, the
    load path, the support reactions [N] by name and the wall time per stage."""

    model: GlobalModel
    x: np.ndarray
    membrane: MembraneResult
    path: LoadPath
    reactions: dict
    seconds: dict

    @property
    def problem(self):
        return self.model.problem

    def wrinkled_area(self) -> float:
        """Area [mm^2] of the wrinkled quadrature points."""
        m = self.membrane
        return float(m.basis.dx[m.state == WRINKLED].sum())

    def wrinkled_area_by_subdomain(self) -> dict:
        """Wrinkled area [mm^2] in each named subdomain of the mesh (e.g. Gmsh's physical
        surfaces)."""
        m = self.membrane
        wrinkled = np.where(m.state == WRINKLED, m.basis.dx, 0.0).sum(axis=1)
        return {name: float(wrinkled[np.asarray(elements)].sum())
                for name, elements in (m.mesh.subdomains or {}).items()}

    def cable_tensions(self) -> dict:
        """Cable tension [N] of each pin, keyed by the boundary its pin runs along."""
        pins = self.problem.pins
        return {pins[c.number - 1].boundary: float(c.cable.tension(self.x)[0])
                for c in self.model.lines}

    def newton_summary(self) -> dict:
        """The load stepping's increments (tried and converged) and Newton iterations."""
        return {"increments": len(self.path.table),
                "converged_increments": int(self.path.load_factors.size),
                "iterations": self.path.newton_iterations}

    def summary(self) -> dict:
        """Numbers of the run for ``summary.json``."""
        return {"parameters": self.problem.as_dict(), "counts": self.model.counts(),
                "reactions_N": self.reactions,
                "max_abs_reaction_N": float(max((abs(r) for r in self.reactions.values()),
                                                default=0.0)),
                "wrinkled_area_mm2": self.wrinkled_area(),
                "wrinkled_area_by_subdomain_mm2": self.wrinkled_area_by_subdomain(),
                "area_by_element_class_mm2": self.membrane.area_by_class(),
                "cable_tension_N": self.cable_tensions(),
                "newton": self.newton_summary(),
                "wall_time_s": self.seconds}


def warn_large_strain(result: GlobalResult, loads: str = "", stacklevel: int = 3) -> None:
    """A :class:`~skwrinkle.materials.LargeStrainWarning` if the global solution strains
    more than :data:`LARGE_STRAIN_AREA` of the membrane beyond
    :data:`~skwrinkle.materials.SMALL_STRAIN_LIMIT`; ``loads`` names the problem's loads
    in the message, ``stacklevel`` points the warning at the caller of the analysis."""
    membrane = result.membrane
    fraction = membrane.area_strained_beyond(SMALL_STRAIN_LIMIT)
    if fraction > LARGE_STRAIN_AREA:
        strain, (x, y) = membrane.largest_strain()
        warnings.warn(f"the global solution strains {100 * fraction:.3g} % of the membrane "
                      f"beyond {SMALL_STRAIN_LIMIT:g}, by up to {strain:.3g} (at x = {x:.4g}, "
                      f"y = {y:.4g} mm): the material law is small-strain, these numbers are "
                      f"outside its range ({loads + ': ' if loads else ''}loads too large?)",
                      LargeStrainWarning, stacklevel=stacklevel)
