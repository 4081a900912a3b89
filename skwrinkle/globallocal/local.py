r"""The global/local procedure of Woo & Jenkins (paper §II, §IV; DESIGN.md §1, §4.5-4.6).

1. Global analysis: the wrinkling membrane finds the wrinkled regions
   (:func:`skwrinkle.problems.corner.solve_global`).
2. A local region around a wrinkled corner (:mod:`skwrinkle.boundaries`).
3. Local boundary conditions from the global solution: u, v on :math:`\Gamma` by a cubic
   spline of the global nodal displacements, w by LBC1/2/3, the pin, cable and tip load
   of the corner.
4. The local shell (:mod:`skwrinkle.shell`), seeded with a random imperfection
   (:mod:`skwrinkle.imperfections`), solved with the stabilised solver
   (:func:`skwrinkle.solvers.load_stepping`); the wrinkles along AA' and over the region.

:func:`conventional_model` is the reference: the whole membrane as a shell (CMk), with
the same solver and imperfection statistics.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace

import numpy as np
import scipy.sparse as sp

from .. import lines, meshes
from ..assembly import Coupled
from ..boundaries import (LBCS, TRANSFERS, LocalBoundary, boundary_displacements,
                         local_boundary, region_from_wrinkles, w_supports)
from ..imperfections import DISTRIBUTIONS, random_imperfection
from ..materials import Elastic
from ..postprocess import Line, interior_height, wrinkle_metrics
from ..shell import ShellModel, shell_model
from ..solvers import Path, Stabilisation, System, load_stepping
from ..supports import in_rotated_frame, rotation_matrix

#: band [mm] along the membrane's edges left out of the interior wrinkle height: thin
#: free edges lift in a long wave that shrinks with mesh refinement (figures/README.md)
EDGE_BAND = 20.0


@dataclass(frozen=True)
class LocalOptions:
    """How the local analysis is set up: the local mesh density (subdivisions of the
    global mesh), the boundary conditions, the imperfection and the region."""

    density: int = 2
    lbc: str = "LBC1"
    transfer: str = "spline"
    imperfection: float = 1e-4          # amplitude as a fraction of t (paper: 0.01 %)
    distribution: str = "uniform"
    seed: int = 0
    corner: int = 3
    margin: float | None = None         # mm around the corner's wrinkled elements (side/10)
    size: float | None = None           # patch side [mm], overrides the margin

    def __post_init__(self):
        if isinstance(self.density, bool) or not isinstance(self.density, (int, np.integer)) \
                or self.density < 1:
            raise ValueError(f"density = {self.density!r} is not allowed: a positive integer")
        if self.lbc not in LBCS:
            raise ValueError(f"lbc = {self.lbc!r} is not known: choose one of {LBCS}")
        if self.transfer not in TRANSFERS:
            raise ValueError(f"transfer = {self.transfer!r} is not known: choose one of {TRANSFERS}")
        if self.distribution not in DISTRIBUTIONS:
            raise ValueError(f"distribution = {self.distribution!r} is not known: "
                             f"choose one of {DISTRIBUTIONS}")
        if not (np.isfinite(self.imperfection) and self.imperfection >= 0):
            raise ValueError(f"imperfection = {self.imperfection!r} is not allowed: a fraction "
                             "of the thickness, >= 0")
        meshes._check_corner(self.corner)
        if self.margin is not None and not (np.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"margin = {self.margin!r} is not allowed: a length in mm, >= 0")


@dataclass(frozen=True)
class ShellParts:
    """A shell with its pins and cables on one dof vector: the pieces of a local or a
    conventional model."""

    shell: ShellModel
    corners: tuple            # (corner, Beam3D, Rod, tip dofs (3,), direction)
    coupled: Coupled
    external: np.ndarray

    @property
    def ndofs(self) -> int:
        return self.coupled.ndofs

    def tip_dofs(self) -> np.ndarray:
        return np.concatenate([c[3] for c in self.corners])

    def counts(self) -> dict:
        return {"shell_elements": int(self.shell.mesh.nelements),
                "nodes": int(self.shell.mesh.nvertices),
                "beam_elements": int(sum(c[1].points.shape[1] - 1 for c in self.corners)),
                "rod_elements": len(self.corners), "dofs": int(self.ndofs)}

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

    def initial_state(self) -> np.ndarray:
        """Zero, but with the cables slightly taut (a cable at zero tension has no
        transverse stiffness)."""
        x = np.zeros(self.ndofs)
        for corner, pin, rod, tip, direction in self.corners:
            x[tip[:2]] = 1e-3 * direction
        return x


def _outward_normal(points: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Unit normal of a straight chain of points pointing away from the point ``inside``."""
    chord = points[:, -1] - points[:, 0]
    normal = np.array([chord[1], -chord[0]]) / np.linalg.norm(chord)
    return normal if normal @ (points.mean(axis=1) - inside) > 0 else -normal


def shell_with_lines(mesh, material: Elastic, corners, loads, pin: lines.CircularSection,
                     cable: lines.CircularSection, cable_length: float,
                     w0: np.ndarray | None = None) -> ShellParts:
    """The shell on ``mesh`` with a 3-D pin along ``cut<c>`` and a 3-D cable from its
    midpoint for every corner c in ``corners``, loaded at the tips by ``loads[c]`` N."""
    shell = shell_model(mesh, material, "P1", w0=w0)
    d = shell.dofs
    chains = [lines.boundary_chain(mesh, f"cut{c}") for c in corners]
    n = shell.ndofs
    ndofs = n + sum(ch.vertices.size for ch in chains) + 3 * len(chains)
    parts, offset, f = [], n, np.zeros(ndofs)
    for c, chain in zip(corners, chains):
        nodes = chain.vertices
        theta = lines.extra_dofs(offset, nodes.size)
        tip = lines.extra_dofs(offset + nodes.size, 3)
        offset += nodes.size + 3
        beam = lines.Beam3D(ndofs, chain.points, d.u[nodes], d.v[nodes], d.w[nodes],
                            d.w_x[nodes], d.w_y[nodes], theta, pin)
        mid = nodes[lines.midpoint_node(chain.points)]
        direction = _outward_normal(chain.points, mesh.p.mean(axis=1))
        rod = lines.Rod(ndofs, lines.cable_points(mesh.p[:, mid], direction, cable_length),
                        [[d.u[mid], tip[0]], [d.v[mid], tip[1]], [d.w[mid], tip[2]]], cable)
        f += lines.tip_load(ndofs, tip[:2], loads[c] * direction)
        parts.append((c, beam, rod, tip, direction))
    coupled = Coupled(ndofs, (shell, *[p[1] for p in parts], *[p[2] for p in parts]))
    return ShellParts(shell, tuple(parts), coupled, f)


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
    """Build the local model of ``options.corner`` from a global result."""
    problem = global_result.problem
    if boundary is None:
        region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
        boundary = local_boundary(region, global_result.membrane.element_class, options.density)
    mesh = boundary.mesh
    material = Elastic(problem.E, problem.nu, problem.thickness)
    rng = np.random.default_rng(options.seed)
    w0 = random_imperfection(mesh, options.imperfection * problem.thickness, rng,
                             options.distribution)
    corner = boundary.region.corner
    if corner is None or f"cut{corner}" not in mesh.boundaries:
        raise ValueError("the local region must contain the pin of its corner (cut edge)")
    parts = shell_with_lines(mesh, material, (corner,), {corner: problem.load(corner)},
                             problem.pin, problem.cable, problem.cable_length, w0)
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
    path: Path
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
                progress=None, increment: float = 0.025, solve=None, checkpoint=None,
                resume=None, max_iter: int = 25, metadata=None) -> ShellResult:
    """Stabilised load stepping of a shell model from ``x0`` (default: the unloaded
    state with taut cables); the deflection along ``line``."""
    t0 = time.perf_counter()
    stabilisation = Stabilisation() if stabilisation is None else stabilisation
    if resume is None and x0 is None:
        x0 = parts.initial_state()
    elif resume is not None:
        x0 = None
    path = load_stepping(system, x0, increment=increment, max_iter=max_iter,
                         stabilisation=stabilisation, progress=progress, solve=solve,
                         checkpoint=checkpoint, resume=resume, metadata=metadata)
    x = path.x
    w_line = parts.shell.deflection_at(x[:parts.shell.ndofs], line.points)
    return ShellResult(parts, x, path, line, w_line, time.perf_counter() - t0)


def solve_local(model: LocalModel, **solver) -> ShellResult:
    """Solve the local model (see :func:`solve_shell` for the solver options)."""
    return solve_shell(model.parts, model.system, model.boundary.region.aa_line(), **solver)


@dataclass(frozen=True)
class ConventionalModel:
    """CMk: the whole membrane as a shell. ``system`` is in the rotated frame of the
    skew support (x = T y)."""

    problem: object
    density: int
    parts: ShellParts
    system: System
    T: object


def conventional_model(problem, density: int, imperfection: float = 1e-4, seed: int = 0,
                       distribution: str = "uniform") -> ConventionalModel:
    """CMk: the whole membrane as a shell with its four pins, cables and tip loads, the
    in-plane supports of the global model and w = 0 at the four cable tips; the same
    imperfection statistics as the local model."""
    mesh = meshes.global_mesh(density, "tri", side=problem.side, cut_edge=problem.cut_edge,
                              cells_per_side=problem.cells_per_side)
    material = Elastic(problem.E, problem.nu, problem.thickness)
    w0 = random_imperfection(mesh, imperfection * problem.thickness,
                             np.random.default_rng(seed), distribution)
    loads = {c: problem.load(c) for c in meshes.CORNERS}
    parts = shell_with_lines(mesh, material, meshes.CORNERS, loads, problem.pin, problem.cable,
                             problem.cable_length, w0)
    d = parts.shell.dofs
    near = lambda q: int(np.argmin(np.sum((mesh.p - np.asarray(q, float)[:, None])**2, axis=0)))  # noqa: E731
    centre, diagonal = near((0.5 * problem.side,) * 2), near((0.75 * problem.side,) * 2)
    T = rotation_matrix(parts.ndofs, [d.u[diagonal]], [d.v[diagonal]], np.pi / 4)
    fixed = np.concatenate([[d.u[centre], d.v[centre], d.v[diagonal]], parts.tip_dofs()[2::3]])
    system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed, mass=parts.mass(),
                    energy=parts.coupled.strain_energy, gradient=parts.gradient())
    return ConventionalModel(problem, density, parts, in_rotated_frame(system, T), T)


def solve_conventional(model: ConventionalModel, line: Line, **solver) -> ShellResult:
    """Solve CMk (see :func:`solve_shell`); the result is in x-y axes."""
    x0 = None if solver.get("resume") else model.T.T @ model.parts.initial_state()
    result = solve_shell(model.parts, model.system, line, x0=x0, **solver)
    x = model.T @ result.x
    w_line = model.parts.shell.deflection_at(x[:model.parts.shell.ndofs], line.points)
    return ShellResult(model.parts, x, result.path, line, w_line, result.seconds)


@dataclass(frozen=True)
class GlobalLocalResult:
    """The whole pipeline: the global result, the local model and its solution."""

    global_result: object
    local: LocalModel
    result: ShellResult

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
                "wrinkle_count_AA": local["wrinkle_count_AA"]}


def global_local(global_result, options: LocalOptions = LocalOptions(), **solver) -> GlobalLocalResult:
    """Steps 2-4 of the procedure on a global result."""
    model = local_model(global_result, options)
    return GlobalLocalResult(global_result, model, solve_local(model, **solver))
