r"""Step 4 of the procedure: the local shell and its solution (paper §II, §IV; DESIGN.md §4.5-4.6).

:func:`local_model` builds the shell of a region (:mod:`skwrinkle.shell`) of any membrane
(a :class:`~skwrinkle.problems.description.MembraneProblem` or the paper's square) with the
pins, cables and tip loads whose edges lie in it and the supports and loads of the edges
it holds, by name (:mod:`~skwrinkle.globallocal.named`), seeded with a random imperfection
(:mod:`skwrinkle.imperfections`); u, v on :math:`\Gamma` come from the global membrane
(:func:`~skwrinkle.globallocal.boundary.boundary_displacements`), w = 0 where the LBC says
(:func:`~skwrinkle.globallocal.boundary.w_supports`) and at the cable tip.
:func:`solve_local` steps the load with the stabilised solver
(:func:`skwrinkle.solvers.load_stepping`) and measures the wrinkles along AA' and over
the region; :func:`global_local` runs steps 2-4 on a global result.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace

import numpy as np
import scipy.sparse as sp

from .. import meshes
from .._compat import renamed_keyword
from ..imperfections import DISTRIBUTIONS, check_imperfection, check_seed, random_imperfection
from ..lines import shell_line_nodes
from ..materials import Elastic, check_number
from ..postprocess import EDGE_BAND, Line, interior_height, wrinkle_metrics
from ..shell import MESH_ELEMENT, ShellModel, check_shell, shell_model
from ..solvers import LoadPath, Stabilisation, System, load_stepping
from .boundary import LBCS, TRANSFERS, LocalBoundary, boundary_displacements, local_boundary, w_supports
from .named import edge_and_point_loads, held_edges, pins_on
from .pinned import PinAndCable, PinnedField, line_counts, outward_normal, pins_and_cables
from .region import LocalRegion, chosen_regions, wrinkle_section


#: how the local model talks to the global one: the paper's one-way transfer, the mixed
#: model (:mod:`~skwrinkle.globallocal.mixed`) or the two-way iteration
#: (:mod:`~skwrinkle.globallocal.coupling`)
COUPLINGS = ("one-way", "mixed", "iterative")
#: how far from 1 the final load factor of a global result may be for a local model
FULL_LOAD_TOLERANCE = 1e-9


#: LocalOptions fields added after 0.2.0 and the values at which case keys leave them out,
#: so that the cases that do not use them keep the keys they had before the fields existed
LATER_OPTION_DEFAULTS = {"shell": "dkt", "coupling": "one-way", "region": None, "section": None}
_NO_DEFAULT = object()


@dataclass(frozen=True)
class LocalOptions:
    """How the local analysis is set up: the local mesh density (subdivisions of the
    global mesh), the boundary conditions, the imperfection, the region and the
    coupling with the global model (:data:`COUPLINGS`).

    The region: ``region`` picks one of the wrinkled regions of the global map
    (:func:`~skwrinkle.globallocal.region.wrinkled_regions`, largest first, from 0), or
    ``"all"`` / a tuple of them for
    :func:`~skwrinkle.globallocal.every_region.global_local_regions`; None is the
    problem's own default (the corner patch of ``corner`` on the paper's square, grown
    by ``margin`` or of side ``size``; the largest wrinkled region of a description).
    ``section`` ((x0, y0), (x1, y1)) [mm] is the line AA' the wrinkles are measured
    along (default: the region's, :func:`~skwrinkle.globallocal.region.wrinkle_section`)."""

    density: int = 2
    lbc: str = "LBC1"
    transfer: str = "spline"
    imperfection: float = 1e-4          # amplitude as a fraction of t, in (0, 1] (paper: 0.01 %)
    distribution: str = "uniform"
    seed: int = 0
    corner: int = 3
    margin: float | None = None         # mm around the corner's wrinkled elements (side/10)
    size: float | None = None           # patch side [mm], overrides the margin
    shell: str = "dkt"                  # the shell family: 'dkt' (triangles), 'mitc4' (quads)
    coupling: str = "one-way"           # 'one-way' (the paper), 'mixed' or 'iterative'
    region: int | str | tuple | None = None   # a wrinkled region's index, 'all' or a tuple
    section: tuple | None = None        # AA' as ((x0, y0), (x1, y1)) [mm]

    def as_record(self) -> dict:
        """The options as a dict for case keys, without the fields of
        :data:`LATER_OPTION_DEFAULTS` at their defaults. (A checkpoint records every field:
        one written before a field existed is refused on resume, naming the field.)"""
        return {name: value for name, value in asdict(self).items()
                if LATER_OPTION_DEFAULTS.get(name, _NO_DEFAULT) != value}

    def __post_init__(self):
        if isinstance(self.density, bool) or not isinstance(self.density, (int, np.integer)) \
                or self.density < 1:
            raise ValueError(f"density = {self.density!r} is not allowed: a positive integer")
        if self.lbc not in LBCS:
            raise ValueError(f"lbc = {self.lbc!r} is not known: choose one of {LBCS}")
        if self.transfer not in TRANSFERS:
            raise ValueError(f"transfer = {self.transfer!r} is not known: choose one of {TRANSFERS}")
        if self.coupling not in COUPLINGS:
            raise ValueError(f"coupling = {self.coupling!r} is not known: choose one of {COUPLINGS}")
        if self.distribution not in DISTRIBUTIONS:
            raise ValueError(f"distribution = {self.distribution!r} is not known: "
                             f"choose one of {DISTRIBUTIONS}")
        check_imperfection(self.imperfection)
        check_seed(self.seed)
        meshes.check_corner(self.corner)
        check_shell(self.shell)
        if self.margin is not None:
            check_number("margin", self.margin, " (a length in mm)")
            if not (np.isfinite(self.margin) and self.margin >= 0):
                raise ValueError(f"margin = {self.margin!r} is not allowed: a length in mm, >= 0")
        if self.size is not None:
            check_number("size", self.size, " (the patch side in mm)")
            if not (np.isfinite(self.size) and self.size > 0):
                raise ValueError(f"size = {self.size!r} is not allowed: the patch side "
                                 f"{self.size:g} mm is outside the membrane's quadrant (a "
                                 "length in mm, > 0)")
        object.__setattr__(self, "region", _checked_region(self.region))
        object.__setattr__(self, "section", _checked_section(self.section))

    @property
    def regions(self) -> tuple | None:
        """The indices of the wrinkled regions asked for (None for "all" or the default)."""
        if self.region is None or self.region == "all":
            return None
        return self.region if isinstance(self.region, tuple) else (self.region,)


def _is_index(value) -> bool:
    return not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer)) \
        and value >= 0


def _checked_region(region):
    allowed = ("an integer >= 0 (a wrinkled region, largest first), 'all', a list of such "
               "integers, or None (the problem's default region)")
    if region is None or region == "all" or _is_index(region):
        return region if not _is_index(region) else int(region)
    if isinstance(region, (list, tuple)) and region and all(_is_index(r) for r in region):
        if len(set(region)) != len(region):
            raise ValueError(f"region = {list(region)!r} is not allowed: each region once")
        return tuple(int(r) for r in region)
    raise ValueError(f"region = {region!r} is not allowed: {allowed}")


def _checked_section(section):
    if section is None:
        return None
    try:
        ends = np.asarray(section, dtype=float)
    except (TypeError, ValueError):
        ends = None
    if ends is None or ends.shape != (2, 2) or not np.all(np.isfinite(ends)) \
            or np.allclose(ends[0], ends[1]):
        raise ValueError(f"section = {section!r} is not allowed: two different points "
                         "((x0, y0), (x1, y1)) in mm, the line AA' across the region")
    return tuple(tuple(float(c) for c in end) for end in ends)


@dataclass(frozen=True)
class ShellParts(PinnedField):
    """A shell with its pins and cables on one dof vector: the pieces of a local or a
    conventional model."""

    @property
    def shell(self) -> ShellModel:
        return self.field

    def counts(self) -> dict:
        return {"shell_elements": int(self.shell.mesh.nelements),
                "nodes": int(self.shell.mesh.nvertices),
                **line_counts(self.lines), "dofs": int(self.ndofs)}

    def mass(self) -> np.ndarray:
        """Lumped unit-density mass (zero on slopes, pin rotations and cable tips)."""
        m = np.zeros(self.ndofs)
        m[:self.shell.ndofs] = self.shell.lumped_mass()
        return m

    def gradient(self) -> sp.csr_matrix:
        """The shell's deflection gradient form (``System.gradient``), zero on the pins
        and cables."""
        G = self.shell.deflection_gradient().tocoo()
        return sp.csr_matrix((G.data, (G.row, G.col)), shape=(self.ndofs,) * 2)


def shell_with_pins(mesh, material: Elastic, pins, pin, cable, cable_length: float,
                    w0: np.ndarray | None = None, shell: str = "dkt") -> ShellParts:
    """The shell (family ``shell``) on ``mesh`` with a 3-D pin along the named edge of
    each (number, :class:`~skwrinkle.problems.description.Pin`) of ``pins`` and a 3-D
    cable from its midpoint (along the pin's direction, else the edge's outward normal),
    loaded at the tip by the pin's load
    (:func:`~skwrinkle.globallocal.pinned.pins_and_cables`)."""
    shell = shell_model(mesh, material, w0=w0, shell=shell)
    hung = []
    for number, p in pins:
        chain = meshes.boundary_chain(mesh, p.boundary)
        if p.direction is not None:
            direction = np.asarray(p.direction, dtype=float)
        else:
            inside = mesh.p[:, mesh.t[:, mesh.f2t[0, chain.facets[0]]]].mean(axis=1)
            direction = outward_normal(chain.points, inside)
        hung.append(PinAndCable(number, shell_line_nodes(shell.dofs, chain), direction, p.load))
    pinned = pins_and_cables(shell, hung, pin, cable, cable_length)
    return ShellParts(pinned.field, pinned.lines, pinned.coupled, pinned.external)


def imperfect_shell(problem, mesh, numbers, imperfection: float = 1e-4, seed: int = 0,
                    distribution: str = "uniform", shell: str = "dkt") -> ShellParts:
    """The shell of ``problem`` (its E, nu, t, pins and cables) on ``mesh`` with the pin,
    cable and tip load of each of its pins numbered in ``numbers`` (1, 2, ... in the
    order of ``problem.pins``), seeded with a random imperfection of amplitude
    ``imperfection`` t (:func:`random_imperfection`)."""
    check_imperfection(imperfection)
    check_seed(seed)
    material = Elastic(problem.E, problem.nu, problem.thickness)
    w0 = random_imperfection(mesh, imperfection * problem.thickness,
                             np.random.default_rng(seed), distribution)
    pins = problem.pins
    return shell_with_pins(mesh, material, [(c, pins[c - 1]) for c in numbers], problem.pin,
                           problem.cable, problem.cable_length, w0, shell)


def check_global_result(global_result, where: str) -> None:
    """A TypeError unless ``global_result`` is a GlobalResult (not, say, the problem it
    solves), a ValueError unless it is at the full load: the local model carries the
    problem's full tip load on its pin, so its boundary must come from the global state
    under that load, not from one part way (``target=`` of the load stepping)."""
    from ..problems.global_model import GlobalResult
    if not isinstance(global_result, GlobalResult):
        hint = (": solve it first, solve_global(problem)"
                if hasattr(global_result, "material") and hasattr(global_result, "load") else "")
        raise TypeError(f"{where} needs a GlobalResult (the result of a global analysis: "
                        f"solve_description, or solve_global for the paper's square), got "
                        f"{type(global_result).__name__}{hint}")
    factors = global_result.path.load_factors
    final = float(factors[-1]) if factors.size else 0.0
    if abs(final - 1.0) > FULL_LOAD_TOLERANCE:
        raise ValueError(f"the global result is at load factor {final:g}, not 1: the local "
                         "model's pin carries the full load, so its boundary must come from "
                         "the fully loaded global state (solve_global to target 1; scale T1, "
                         "T2 for a lower load)")


@dataclass(frozen=True)
class LocalModel:
    """The local shell model of a region, its boundary data and its System."""

    options: LocalOptions
    boundary: LocalBoundary
    parts: ShellParts
    system: System
    gamma_displacement: np.ndarray      # (2, n) u, v prescribed on Gamma (chain order)

    @property
    def shell(self) -> ShellModel:
        return self.parts.shell


def local_region(global_result, options: LocalOptions = LocalOptions()) -> LocalRegion:
    """The region of a local model when none is given: the problem's own default when
    ``options.region`` is None and the problem has one (the paper's square: the corner
    patch, :meth:`~skwrinkle.problems.corner.CornerMembrane.local_region`), else the
    wrinkled region ``options.region`` (default 0, the largest) of
    :func:`~skwrinkle.globallocal.region.wrinkled_regions`."""
    problem = global_result.problem
    if options.region is None and hasattr(problem, "local_region"):
        return problem.local_region(global_result, options)
    index = options.regions or (0,)
    if len(index) != 1 or options.region == "all":
        raise ValueError(f"region = {options.region!r} names several regions and a local model "
                         "is of one: give one index, or use global_local_regions")
    return chosen_regions(global_result, options.margin, index)[0][1]


def local_model(global_result, options: LocalOptions = LocalOptions(),
                boundary: LocalBoundary | None = None,
                region: LocalRegion | None = None) -> LocalModel:
    r"""Build the local model of a region from a global result of any membrane.

    Parameters
    ----------
    global_result : GlobalResult
        The global analysis (:func:`skwrinkle.problems.description_model.solve_description`
        of a description, or :func:`skwrinkle.problems.corner.solve_global` of the
        paper's square): its problem gives the material, pins, cables, supports and
        loads, its membrane the element states and the displacements transferred to
        :math:`\Gamma`.
    options : LocalOptions
        Density, LBC, transfer, imperfection, region and section of the local analysis.
    boundary : LocalBoundary, optional
        The local mesh and its split :math:`\Gamma` (default: ``region`` refined
        ``options.density`` times by :func:`~skwrinkle.globallocal.boundary.local_boundary`).
    region : LocalRegion, optional
        The region (default: :func:`local_region`, the corner patch of
        ``options.corner`` on the paper's square).

    Returns
    -------
    LocalModel
        The shell with the pins and cables whose edges lie in the region, the boundary
        data and the System: u, v on :math:`\Gamma` transferred and w by the LBC, the
        description's supports and prescribed displacements on the edges it holds
        (w = 0 there), w = 0 at the cable tips; its edge and point loads.
    """
    check_global_result(global_result, "local_model")
    if not isinstance(options, LocalOptions):
        raise TypeError(f"options must be a LocalOptions (density, lbc, imperfection, ...), "
                        f"got {type(options).__name__}")
    if boundary is not None and not isinstance(boundary, LocalBoundary):
        raise TypeError(f"boundary must be a LocalBoundary (from local_boundary) or None, "
                        f"got {type(boundary).__name__}")
    if region is not None and not isinstance(region, LocalRegion):
        raise TypeError(f"region must be a LocalRegion (wrinkled_regions, region_from_polygon) "
                        f"or None, got {type(region).__name__}")
    problem = global_result.problem
    membrane = global_result.membrane
    if boundary is None:
        region = local_region(global_result, options) if region is None else region
        boundary = local_boundary(region, membrane.element_class, options.density,
                                  MESH_ELEMENT[options.shell], pieces=True)
    mesh, base = boundary.mesh, boundary.region.base
    whole = {name: len(facets) * boundary.density for name, facets in (base.boundaries or {}).items()}
    numbers = tuple(n for n, _ in pins_on(mesh, problem, whole))
    check = getattr(problem, "check_local_pins", None)
    if check is not None:
        check(boundary.region, numbers)
    if options.section is not None or not boundary.region.has_section:
        section = (Line(*options.section) if options.section is not None
                   else wrinkle_section(membrane, boundary.region.elements))
        if not boundary.region.contains(np.array([section.start, section.end]).T).all():
            raise ValueError(f"section = {options.section!r} leaves the local region: give "
                             "a line AA' whose ends lie in it (mm)")
        boundary = replace(boundary, region=replace(boundary.region, section=section))
    parts = imperfect_shell(problem, mesh, numbers, options.imperfection, options.seed,
                            options.distribution, options.shell)
    d = parts.shell.dofs
    if getattr(problem, "loads", ()):
        external = parts.external.copy()
        external[:parts.shell.ndofs] += edge_and_point_loads(parts.shell, mesh, problem)
        parts = replace(parts, external=external)
    uv = boundary_displacements(boundary, membrane.displacement, options.transfer)
    gamma = boundary.chain
    w_zero = np.concatenate([d.w[w_supports(boundary, options.lbc)], parts.tip_dofs()[2::3]])
    fixed = np.concatenate([d.u[gamma], d.v[gamma], w_zero])
    values = np.concatenate([uv[0], uv[1], np.zeros(w_zero.size)])
    held, held_values = held_edges(d, mesh, problem)
    if held.size:
        extra = ~np.isin(held, fixed)
        fixed = np.concatenate([fixed, held[extra]])
        values = np.concatenate([values, held_values[extra]])
    system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed, values,
                    mass=parts.mass(), energy=parts.coupled.strain_energy,
                    gradient=parts.gradient(), symmetric=True)
    return LocalModel(options, boundary, parts, system, uv)


def with_gamma_displacements(model: LocalModel, uv: np.ndarray) -> LocalModel:
    """The local model with other u, v on Γ: ``uv`` (2, n) at the Γ chain's nodes, in
    chain order (e.g. another model's solution there), in place of the transfer from
    the global membrane; everything else is the same."""
    uv = np.asarray(uv, dtype=float)
    gamma = model.boundary.chain
    if uv.shape != (2, gamma.size):
        raise ValueError(f"uv must have shape (2, {gamma.size}) (u, v at the Gamma chain's "
                         f"nodes), got {uv.shape}")
    if not np.all(np.isfinite(uv)):
        raise ValueError(f"uv holds {np.count_nonzero(~np.isfinite(uv))} NaN or inf value(s): "
                         "the displacements on Gamma must be finite (mm)")
    d, system = model.shell.dofs, model.system
    prescribed = system.prescribed.copy()
    for values, dofs in zip(uv, (d.u[gamma], d.v[gamma])):
        prescribed[np.searchsorted(system.fixed, dofs)] = values
    return replace(model, system=replace(system, prescribed=prescribed), gamma_displacement=uv)


@dataclass(frozen=True)
class ShellResult:
    """A converged shell analysis (local or conventional) and its wrinkles along a line."""

    parts: ShellParts
    x: np.ndarray
    path: LoadPath
    line: Line
    w_line: np.ndarray                  # total deflection w0 + w along the line [mm]
    seconds: float

    @property
    def shell(self) -> ShellModel:
        return self.parts.shell

    @property
    def w(self) -> np.ndarray:
        """Total deflection w0 + w at the vertices [mm]."""
        return self.shell.total_deflection(self.x[:self.shell.ndofs])[0]

    def metrics(self, threshold: float = 0.1):
        return wrinkle_metrics(self.line.s, self.w_line, threshold)

    @property
    def edge_facets(self) -> np.ndarray:
        """Boundary facets of the shell mesh that are edges of the membrane (free or
        pinned), i.e. all but the interface Γ with the global model."""
        mesh = self.shell.mesh
        interface = (mesh.boundaries or {}).get("interface", np.zeros(0, dtype=np.int64))
        return np.setdiff1d(mesh.boundary_facets(), interface)

    def summary(self, edge_band: float = EDGE_BAND) -> dict:
        """Counts, wrinkle heights [um] (over the model, along the line, and away from
        the membrane's edges by more than ``edge_band`` mm), Newton and energy data."""
        m = self.metrics()
        region_max = float(np.abs(self.w).max())
        interior, near_edges = interior_height(self.shell.mesh, self.w, self.edge_facets, edge_band)
        ratio = self.path.energy_ratio
        return {"counts": self.parts.counts(),
                "max_wrinkle_height_um": region_max * 1e3,
                "max_wrinkle_height_AA_um": m.max_height * 1e3,
                "max_wrinkle_height_interior_um": interior * 1e3,
                "max_height_near_edges_um": near_edges * 1e3,
                "edge_band_mm": edge_band,
                "wrinkle_count_AA": m.count,
                "wavelength_AA_mm": m.wavelength,
                "w_range_um": [float(self.w.min() * 1e3), float(self.w.max() * 1e3)],
                "newton": {"increments": len(self.path.table),
                           "iterations": self.path.newton_iterations,
                           "final_residual": self.path.residual},
                "stabilisation_energy_ratio_max": float(np.nanmax(ratio)) if ratio.size else None,
                "stable": self.path.stable,
                "wall_time_s": self.seconds}


def solve_shell(parts: ShellParts, system: System, line: Line, *, x0=None, stabilisation=None,
                progress=None, increment: float = 0.025, solver=None, checkpoint=None,
                resume=None, max_iter: int = 25, metadata=None, solve=None) -> ShellResult:
    """Stabilised load stepping of a shell model from ``x0`` (default: the unloaded
    state with taut cables); the deflection along ``line``. ``solver`` is the linear
    solver (a ``LinearSolver``, a name or None); the other options go to
    :func:`skwrinkle.solvers.load_stepping`. The final stability verdict is by the
    inertia of the tangent (its lowest eigenvalues are not computed)."""
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="solve_shell")
    t0 = time.perf_counter()
    stabilisation = Stabilisation() if stabilisation is None else stabilisation
    if resume is None and x0 is None:
        x0 = parts.initial_state()
    elif resume is not None:
        x0 = None
    path = load_stepping(system, x0, increment=increment, max_iter=max_iter,
                         stabilisation=stabilisation, progress=progress, solver=solver,
                         checkpoint=checkpoint, resume=resume, metadata=metadata,
                         stability_eigenvalues=False)
    x = path.x
    w_line = parts.shell.deflection_at(x[:parts.shell.ndofs], line.points)
    return ShellResult(parts, x, path, line, w_line, time.perf_counter() - t0)


def solve_local(model: LocalModel, *, solver=None, solve=None, **options) -> ShellResult:
    """Solve the local model: stabilised load stepping, then w along its AA' line.

    Parameters
    ----------
    model : LocalModel
        From :func:`local_model`.
    solver : LinearSolver, str or None
        The linear solver ("auto", "pardiso", "scipy" or a ``LinearSolver``; None: the
        default of :func:`skwrinkle.solvers.load_stepping`). ``solve=`` is its old name.
    **options
        ``x0``, ``stabilisation``, ``progress``, ``increment``, ``checkpoint``,
        ``resume``, ``max_iter``, ``metadata`` of :func:`solve_shell`; the metadata a
        checkpoint records (and a resume must repeat) is the local options by default.

    Returns
    -------
    ShellResult
        The converged state, its load path and the deflection along AA'.
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="solve_local")
    if options.get("metadata") is None:             # a checkpoint records the model it is of
        options["metadata"] = {"local": asdict(model.options)}
    return solve_shell(model.parts, model.system, model.boundary.region.aa_line(), solver=solver,
                       **options)


@dataclass(frozen=True)
class GlobalLocalResult:
    """The whole pipeline: the global result, the local model and its solution."""

    global_result: object
    local: LocalModel
    result: ShellResult
    two_way: object = None              # MixedResult or CouplingResult (coupling != one-way)

    def summary(self) -> dict:
        g = self.global_result.summary()
        local = self.result.summary()
        region = self.local.boundary.region
        return {"parameters": g["parameters"],
                "local_options": asdict(self.local.options),
                "global": {k: g[k] for k in ("counts", "reactions_N", "newton", "wall_time_s")},
                "wrinkled_area_mm2": g["wrinkled_area_mm2"],
                "local_region": {"corner": region.corner, "size_mm": region.size,
                                 "global_elements": int(len(region.elements)),
                                 "gamma_segments": [list(s) for s in self.local.boundary.segments],
                                 **({} if region.corner is not None or region.section is None
                                    else {"section_mm": [list(region.section.start),
                                                         list(region.section.end)]})},
                "local": local,
                "max_wrinkle_height_um": local["max_wrinkle_height_um"],
                "max_wrinkle_height_interior_um": local["max_wrinkle_height_interior_um"],
                "wrinkle_count_AA": local["wrinkle_count_AA"],
                **({} if self.two_way is None else {"coupling": self.two_way.summary()})}


def global_local(global_result, options: LocalOptions = LocalOptions(), *, solver=None,
                 solve=None, **stepping) -> GlobalLocalResult:
    """Steps 2-4 of the procedure on a global result: the region, its boundary, the local
    model and its solution.

    Parameters
    ----------
    global_result : GlobalResult
        The global analysis (:func:`skwrinkle.problems.corner.solve_global`).
    options : LocalOptions
        Density, LBC, transfer, imperfection and region of the local analysis; its
        ``coupling`` picks the one-way analysis, the mixed model or the iteration
        (:func:`skwrinkle.globallocal.coupling.two_way`).
    solver : LinearSolver, str or None
        The linear solver (see :func:`solve_local`); ``solve=`` is its old name.
    **stepping
        The other options of :func:`solve_local`.

    Returns
    -------
    GlobalLocalResult
        The global result, the local model and its solution; ``summary()`` gives the
        numbers of the run.
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="global_local")
    if isinstance(options, LocalOptions) and options.coupling != "one-way":
        from .coupling import two_way
        return two_way(global_result, options, solver=solver, **stepping)
    model = local_model(global_result, options)
    return GlobalLocalResult(global_result, model, solve_local(model, solver=solver, **stepping))


def __getattr__(name):
    """``shell_with_lines``, the paper's square's pinned shell, by its old path
    (:func:`skwrinkle.problems.corner.shell_with_lines`)."""
    if name == "shell_with_lines":
        from ..problems.corner import shell_with_lines
        return shell_with_lines
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
