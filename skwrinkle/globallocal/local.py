r"""Step 4 of the procedure: the local shell and its solution (paper §II, §IV; DESIGN.md §4.5-4.6).

:func:`local_model` builds the shell of a region (:mod:`skwrinkle.shell`) with the pin,
cable and tip load of its corner, seeded with a random imperfection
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
from .pinned import PinAndCable, PinnedField, line_counts, outward_normal, pins_and_cables
from .region import region_from_wrinkles


#: how the local model talks to the global one: the paper's one-way transfer, the mixed
#: model (:mod:`~skwrinkle.globallocal.mixed`) or the two-way iteration
#: (:mod:`~skwrinkle.globallocal.coupling`)
COUPLINGS = ("one-way", "mixed", "iterative")
#: how far from 1 the final load factor of a global result may be for a local model
FULL_LOAD_TOLERANCE = 1e-9


#: LocalOptions fields added after 0.2.0 and the values at which case keys leave them out,
#: so that the cases that do not use them keep the keys they had before the fields existed
LATER_OPTION_DEFAULTS = {"shell": "dkt", "coupling": "one-way"}
_NO_DEFAULT = object()


@dataclass(frozen=True)
class LocalOptions:
    """How the local analysis is set up: the local mesh density (subdivisions of the
    global mesh), the boundary conditions, the imperfection, the region and the
    coupling with the global model (:data:`COUPLINGS`)."""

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
                **line_counts(self.corners), "dofs": int(self.ndofs)}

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


def shell_with_lines(mesh, material: Elastic, corners, loads, pin, cable, cable_length: float,
                     w0: np.ndarray | None = None, shell: str = "dkt") -> ShellParts:
    """The shell (family ``shell``) on ``mesh`` with a 3-D pin along ``cut<c>`` and a 3-D
    cable from its midpoint for every corner c in ``corners``, loaded at the tips by
    ``loads[c]`` N (:func:`~skwrinkle.globallocal.pinned.pins_and_cables`)."""
    shell = shell_model(mesh, material, w0=w0, shell=shell)
    inside = mesh.p.mean(axis=1)
    pins = []
    for c in corners:
        chain = meshes.boundary_chain(mesh, f"cut{c}")
        pins.append(PinAndCable(c, shell_line_nodes(shell.dofs, chain),
                                outward_normal(chain.points, inside), loads[c]))
    pinned = pins_and_cables(shell, pins, pin, cable, cable_length)
    return ShellParts(pinned.field, pinned.corners, pinned.coupled, pinned.external)


def imperfect_shell(problem, mesh, corners, imperfection: float = 1e-4, seed: int = 0,
                    distribution: str = "uniform", shell: str = "dkt") -> ShellParts:
    """The shell of ``problem`` (its E, nu, t, pins, cables and corner loads) on ``mesh``
    with the pin, cable and tip load of each of ``corners``, seeded with a random
    imperfection of amplitude ``imperfection`` t (:func:`random_imperfection`)."""
    check_imperfection(imperfection)
    check_seed(seed)
    material = Elastic(problem.E, problem.nu, problem.thickness)
    w0 = random_imperfection(mesh, imperfection * problem.thickness,
                             np.random.default_rng(seed), distribution)
    return shell_with_lines(mesh, material, corners, {c: problem.load(c) for c in corners},
                            problem.pin, problem.cable, problem.cable_length, w0, shell)


def check_global_result(global_result, where: str) -> None:
    """A TypeError unless ``global_result`` is a GlobalResult (not, say, the problem it
    solves), a ValueError unless it is at the full load: the local model carries the
    problem's full tip load on its pin, so its boundary must come from the global state
    under that load, not from one part way (``target=`` of the load stepping)."""
    from ..problems.corner import GlobalResult
    if not isinstance(global_result, GlobalResult):
        hint = (": solve it first, solve_global(problem)"
                if hasattr(global_result, "material") and hasattr(global_result, "load") else "")
        raise TypeError(f"{where} needs a GlobalResult (from skwrinkle.problems.corner."
                        f"solve_global), got {type(global_result).__name__}{hint}")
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


def local_model(global_result, options: LocalOptions = LocalOptions(),
                boundary: LocalBoundary | None = None) -> LocalModel:
    r"""Build the local model of ``options.corner`` from a global result.

    Parameters
    ----------
    global_result : GlobalResult
        The global analysis (:func:`skwrinkle.problems.corner.solve_global`): its problem
        gives the material, pins, cables and loads, its membrane the element states and
        the displacements transferred to :math:`\Gamma`.
    options : LocalOptions
        Density, LBC, transfer, imperfection and region of the local analysis.
    boundary : LocalBoundary, optional
        The local mesh and its split :math:`\Gamma` (default: the corner patch of
        :func:`~skwrinkle.globallocal.region.region_from_wrinkles` refined
        ``options.density`` times by :func:`~skwrinkle.globallocal.boundary.local_boundary`).
        Its region must hold the pin of its corner.

    Returns
    -------
    LocalModel
        The shell with its pin and cable, the boundary data and the System (u, v on
        :math:`\Gamma` and w by the LBC prescribed, w = 0 at the cable tip).
    """
    check_global_result(global_result, "local_model")
    if not isinstance(options, LocalOptions):
        raise TypeError(f"options must be a LocalOptions (density, lbc, imperfection, ...), "
                        f"got {type(options).__name__}")
    if boundary is not None and not isinstance(boundary, LocalBoundary):
        raise TypeError(f"boundary must be a LocalBoundary (from local_boundary) or None, "
                        f"got {type(boundary).__name__}")
    problem = global_result.problem
    if boundary is None:
        region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
        boundary = local_boundary(region, global_result.membrane.element_class, options.density,
                                  MESH_ELEMENT[options.shell])
    mesh = boundary.mesh
    corner = boundary.region.corner
    if corner is None or f"cut{corner}" not in mesh.boundaries:
        raise ValueError("the local region must contain the pin of its corner (cut edge)")
    parts = imperfect_shell(problem, mesh, (corner,), options.imperfection, options.seed,
                            options.distribution, options.shell)
    uv = boundary_displacements(boundary, global_result.membrane.displacement, options.transfer)
    d = parts.shell.dofs
    gamma = boundary.chain
    w_zero = np.concatenate([d.w[w_supports(boundary, options.lbc)], parts.tip_dofs()[2::3]])
    fixed = np.concatenate([d.u[gamma], d.v[gamma], w_zero])
    values = np.concatenate([uv[0], uv[1], np.zeros(w_zero.size)])
    system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed, values,
                    mass=parts.mass(), energy=parts.coupled.strain_energy,
                    gradient=parts.gradient())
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
                                 "gamma_segments": [list(s) for s in self.local.boundary.segments]},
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
