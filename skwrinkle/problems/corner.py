r"""The paper's corner-loaded square membrane (Woo & Jenkins 2006, §III; DESIGN.md §4.3-4.4).

A 500 x 500 mm membrane (E = 3.5 GPa, nu = 0.3, t = 10 um) with its corners cut by 14 mm
edges carries a steel pin along each cut edge and a Kevlar cable from each pin's middle
outward along the diagonal. Dead loads at the cable tips, T2 at corners 1 and 3 and T1 at
corners 2 and 4, are self-equilibrated. Three supports remove the rigid-body motion: the
centre node is held (u = v = 0), and a node on the diagonal 1-3, which by symmetry stays
on it, is held across the diagonal. Their reactions are reported and vanish to solver
accuracy.

:func:`solve_global` runs the global analysis: the wrinkling membrane with the pins as
corotational beams and the cables as Green-strain rods, Newton with load stepping.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace

import numpy as np

from .. import lines, meshes
from .._compat import renamed_keyword
from ..globallocal.pinned import PinAndCable, PinnedLine, pins_and_cables
from ..materials import SMALL_STRAIN_LIMIT, WRINKLED, Wrinkling, check_number
from ..membrane import MEMBRANE_ELEMENT, MembraneResult, membrane_model
from ..meshes import quadrant_of
from ..solvers import System
from ..supports import in_rotated_frame, rotation_matrix
from .global_model import GlobalModel, GlobalResult, membrane_load_path
from .global_model import warn_large_strain as _warn_large_strain

__all__ = ["T2_CORNERS", "MEMBRANE_ELEMENT", "CornerMembrane", "GlobalModel", "global_model",
           "GlobalResult", "CornerResult", "quadrant_of", "wrinkled_area_by_corner",
           "solve_global", "membrane_load_path", "pin_edge", "shell_with_lines"]

#: corners loaded by T2 (the others carry T1)
T2_CORNERS = (1, 3)
#: the pinned line of one corner, by its old name (now :class:`PinnedLine`)
Corner = PinnedLine
#: the parameters of :class:`CornerMembrane` that must be numbers (checked by name first)
NUMBER_FIELDS = ("thickness", "T1", "T2", "E", "nu", "penalty", "side", "cut_edge", "pin_radius",
                 "pin_E", "pin_nu", "cable_radius", "cable_E", "cable_length")


@dataclass(frozen=True)
class CornerMembrane:
    """Every parameter of the corner-loaded square, with the paper's defaults (mm, N, MPa).

    ``CornerMembrane.thin()`` is the paper's 2 um variant with T1 = 4.5 N, T2 = 6 N."""

    thickness: float = 0.01
    T1: float = 22.5
    T2: float = 30.0
    E: float = 3500.0
    nu: float = 0.3
    penalty: float = 1e-3
    side: float = meshes.SIDE
    cut_edge: float = meshes.CUT_EDGE
    pin_radius: float = 0.75
    pin_E: float = 200e3
    pin_nu: float = 0.3
    cable_radius: float = 0.5
    cable_E: float = 70.3e3
    cable_length: float = lines.CABLE_LENGTH
    density: int = 1
    element: str = "quad"
    cells_per_side: int = meshes.CELLS_PER_SIDE

    def __post_init__(self):
        for name in NUMBER_FIELDS:
            check_number(name, getattr(self, name))
        if self.T1 == 0 and self.T2 == 0:
            raise ValueError("T1 = T2 = 0 is not allowed: both corner loads are zero, there is "
                             "nothing to solve (the wrinkle map would be rounding noise)")
        for name in ("T1", "T2"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value!r} is not allowed: a corner load in N, >= 0")
        for name in ("side", "cut_edge", "cable_length"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r} is not allowed: a length in mm, > 0")
        if self.element not in MEMBRANE_ELEMENT:
            raise ValueError(f"element = {self.element!r} is not allowed: choose 'quad' or 'tri'")
        if isinstance(self.density, bool) or not isinstance(self.density, (int, np.integer)) \
                or self.density < 1:
            raise ValueError(f"density = {self.density!r} is not allowed: a positive integer "
                             "(element size about 7/density mm)")
        self.material  # validates E, nu, thickness, penalty
        lines.CircularSection(self.pin_radius, self.pin_E, self.pin_nu)
        lines.CircularSection(self.cable_radius, self.cable_E)

    @classmethod
    def thin(cls, **changes) -> "CornerMembrane":
        """The 2 um membrane with the loads scaled to T1 = 4.5 N, T2 = 6 N."""
        return cls(**{"thickness": 0.002, "T1": 4.5, "T2": 6.0, **changes})

    @classmethod
    def small(cls, **changes) -> "CornerMembrane":
        """A classroom-size membrane that a laptop solves in seconds: 100 mm square,
        0.5 mm thick, 36 cells a side, with the paper's corner-load ratio and stress level
        (T/(side t) as in the paper: T1 = 225 N, T2 = 300 N). Its wrinkles are long
        enough to be resolved by coarse meshes (a test bed for global/local against
        conventional)."""
        return cls(**{"side": 100.0, "cut_edge": 5.0, "thickness": 0.5, "T1": 225.0,
                      "T2": 300.0, "cells_per_side": 36, "cable_length": 10.0, **changes})

    @classmethod
    def small_wrinkling(cls, **changes) -> "CornerMembrane":
        """A 100 mm membrane that wrinkles at its corners and that a conventional shell
        model resolves on a laptop (the global/local tests): 16 cells a side
        (6.25 mm elements), t = 20 um, thinner pins and cables than :meth:`small` (whose
        stiff 0.75 mm pins spread the load so that no element is fully wrinkled), the
        paper's load ratio T1/T2 = 0.75 at T2/(side t) = 18 MPa (three times the paper's)."""
        return cls(**{"side": 100.0, "cells_per_side": 16, "cut_edge": 7.5,
                      "cable_length": 10.0, "pin_radius": 0.15, "cable_radius": 0.1,
                      "thickness": 0.02, "T1": 27.0, "T2": 36.0, **changes})

    @property
    def material(self) -> Wrinkling:
        return Wrinkling(self.E, self.nu, self.thickness, self.penalty)

    @property
    def pin(self) -> lines.CircularSection:
        return lines.CircularSection(self.pin_radius, self.pin_E, self.pin_nu)

    @property
    def cable(self) -> lines.CircularSection:
        return lines.CircularSection(self.cable_radius, self.cable_E)

    def load(self, corner: int) -> float:
        """Tip load [N] of a corner: T2 at corners 1 and 3, T1 at 2 and 4."""
        return self.T2 if corner in T2_CORNERS else self.T1

    @property
    def pins(self) -> tuple:
        """The four pins by name, as a description has them
        (:class:`~skwrinkle.problems.description.Pin`): pin c along ``cut<c>`` with the
        load of corner c, its cable along the edge's outward normal (the diagonal)."""
        from .description import Pin
        return tuple(Pin(pin_edge(c), self.load(c)) for c in meshes.CORNERS)

    @property
    def loads(self) -> tuple:
        """The membrane's own edge and point loads, as a description has them: none, the
        square is loaded through its pins only."""
        return ()

    def local_region(self, global_result, options):
        """The default local region of the paper's procedure: the square patch at
        ``options.corner`` holding its wrinkled elements plus ``options.margin``, or of
        side ``options.size`` (:func:`~skwrinkle.globallocal.region.region_from_wrinkles`)."""
        from .corner_region import region_from_wrinkles
        return region_from_wrinkles(global_result, options.corner, options.margin, options.size)

    def conventional_model(self, density: int, imperfection: float = 1e-4, seed: int = 0,
                           distribution: str = "uniform", shell: str = "dkt"):
        """CMk: the whole square as a shell on GMk (the cut square at density k,
        triangulated for the DKT shell) with its four pins, cables and tip loads, the
        supports of :meth:`support_vertices` in the rotated frame of the skew one and
        w = 0 at the cable tips
        (:func:`skwrinkle.globallocal.conventional.conventional_model`)."""
        from ..globallocal.conventional import ConventionalModel
        from ..globallocal.local import imperfect_shell
        from ..shell import MESH_ELEMENT, check_shell
        check_shell(shell)
        mesh = meshes.global_mesh(density, MESH_ELEMENT[shell], side=self.side,
                                  cut_edge=self.cut_edge, cells_per_side=self.cells_per_side)
        parts = imperfect_shell(self, mesh, meshes.CORNERS, imperfection, seed, distribution,
                                shell)
        d = parts.shell.dofs
        centre, diagonal = self.support_vertices(mesh)
        T = rotation_matrix(parts.ndofs, [d.u[diagonal]], [d.v[diagonal]], np.pi / 4)
        fixed = np.concatenate([[d.u[centre], d.v[centre], d.v[diagonal]],
                                parts.tip_dofs()[2::3]])
        system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed,
                        mass=parts.mass(), energy=parts.coupled.strain_energy,
                        gradient=parts.gradient(), symmetric=True)
        return ConventionalModel(self, density, parts, in_rotated_frame(system, T), T,
                                 imperfection, seed, distribution, shell)

    def check_local_pins(self, region, pins) -> None:
        """A local region of the square must hold the pin of its corner (any pin for a
        region that is not a corner patch): its loads all come through the pins."""
        if (region.corner is None and not pins) or \
                (region.corner is not None and region.corner not in pins):
            raise ValueError("the local region must contain the pin of its corner (cut edge)")

    def mesh(self):
        """GMk: the cut-corner square at this density."""
        return meshes.global_mesh(self.density, self.element, side=self.side,
                                  cut_edge=self.cut_edge, cells_per_side=self.cells_per_side)

    def support_vertices(self, mesh) -> tuple[int, int]:
        """The vertices of ``mesh`` held against rigid-body motion: the centre (u = v = 0)
        and the one on the diagonal x = y nearest (3L/4, 3L/4), held across the diagonal
        (by symmetry it stays on it)."""
        centre = meshes.nearest_vertex(mesh, (0.5 * self.side, 0.5 * self.side))
        on_diagonal = meshes.nearest_vertex(mesh, (0.75 * self.side, 0.75 * self.side))
        if abs(mesh.p[0, on_diagonal] - mesh.p[1, on_diagonal]) > 1e-9 * self.side:
            raise ValueError("the mesh has no node on the diagonal x = y near (3L/4, 3L/4) "
                             "for the skew support")
        return centre, on_diagonal

    def as_dict(self) -> dict:
        return asdict(self)


def global_model(problem: CornerMembrane, mesh=None) -> GlobalModel:
    """Assemble the global model of ``problem`` (on ``mesh``, default GMk): the membrane
    with a pin along each cut edge and a cable from its midpoint along the diagonal."""
    mesh = problem.mesh() if mesh is None else mesh
    membrane = membrane_model(mesh, problem.material, MEMBRANE_ELEMENT[problem.element])
    basis = membrane.basis
    pins = [PinAndCable(c, lines.membrane_line_nodes(basis, meshes.boundary_chain(mesh, f"cut{c}")),
                        meshes.cut_edge_geometry(c, problem.side, problem.cut_edge).outward_normal,
                        problem.load(c))
            for c in meshes.CORNERS]
    pinned = pins_and_cables(membrane, pins, problem.pin, problem.cable, problem.cable_length)
    ndofs = pinned.ndofs
    centre, on_diagonal = problem.support_vertices(mesh)
    u, v = basis.nodal_dofs
    T = rotation_matrix(ndofs, [u[on_diagonal]], [v[on_diagonal]], np.pi / 4)
    supports = {"centre_u": int(u[centre]), "centre_v": int(v[centre]),
                "diagonal_across": int(v[on_diagonal])}
    system = in_rotated_frame(System(ndofs, pinned.coupled.internal, pinned.external,
                                     list(supports.values()), energy=pinned.coupled.strain_energy,
                                     symmetric=True), T)
    return GlobalModel(problem, membrane, pinned.lines, pinned.coupled, system, T, supports)


@dataclass(frozen=True)
class CornerResult(GlobalResult):
    """The converged global analysis of the square: a
    :class:`~skwrinkle.problems.global_model.GlobalResult` whose summary reports the
    wrinkled area and the cable tension by corner."""

    def wrinkled_area_by_corner(self) -> dict:
        """Area [mm^2] of wrinkled quadrature points in each corner's quadrant."""
        return wrinkled_area_by_corner(self.membrane, self.problem.side)

    def cable_tensions(self) -> dict:
        return {f"corner{c.number}": float(c.cable.tension(self.x)[0]) for c in self.model.lines}

    def summary(self) -> dict:
        """Numbers of the run for ``summary.json``: the wrinkled area by corner, in the
        place of the whole and the subdomains'."""
        summary = super().summary()
        summary["wrinkled_area_mm2"] = self.wrinkled_area_by_corner()
        del summary["wrinkled_area_by_subdomain_mm2"]
        return summary


def shell_with_lines(mesh, material, corners, loads, pin, cable, cable_length: float,
                     w0=None, shell: str = "dkt"):
    """The shell (family ``shell``) on ``mesh`` of the square with a 3-D pin and cable at
    every corner c in ``corners`` (along its cut edge), loaded at the tips by ``loads[c]``
    N: :func:`skwrinkle.globallocal.local.shell_with_pins` with the square's pins."""
    from ..globallocal.local import shell_with_pins
    from .description import Pin
    return shell_with_pins(mesh, material, [(c, Pin(pin_edge(c), loads[c])) for c in corners],
                           pin, cable, cable_length, w0, shell)


def pin_edge(corner: int) -> str:
    """The name of the boundary the pin of ``corner`` runs along: its cut edge."""
    return f"cut{meshes.check_corner(corner)}"


def wrinkled_area_by_corner(result: MembraneResult, side: float) -> dict:
    """Wrinkled area [mm^2] per corner quadrant, keyed ``corner1`` .. ``corner4``."""
    quadrant = quadrant_of(np.asarray(result.basis.global_coordinates()), side)
    dx = result.basis.dx
    wrinkled = result.state == WRINKLED
    return {f"corner{c}": float(dx[wrinkled & (quadrant == c)].sum()) for c in meshes.CORNERS}


def solve_global(problem: CornerMembrane, mesh=None, progress=None, *, solver=None, solve=None,
                 gamma_load=None, **stepping) -> CornerResult:
    """Global analysis: build the model, step the loads with Newton, collect the result.

    Parameters
    ----------
    problem : CornerMembrane
        The membrane, its pins, cables and loads.
    mesh : skfem.Mesh, optional
        The global mesh (default: ``problem.mesh()``, GMk).
    progress : callable, optional
        Called with every load increment (e.g. :func:`skwrinkle.solvers.print_progress`).
    solver : LinearSolver, str or None
        The linear solver ("auto", "pardiso", "scipy" or a ``LinearSolver``; None: the
        default of :func:`skwrinkle.solvers.load_stepping`). ``solve=`` is its old name.
    gamma_load : ndarray, optional
        An extra dead nodal load (ndofs,) [N] in x-y axes on the model's dofs, scaled
        with the tip loads: the correction load of the two-way coupling
        (:mod:`skwrinkle.globallocal.coupling`).
    **stepping
        Options of :func:`skwrinkle.solvers.load_stepping` (``increment`` defaults to
        1, the full load at once: the wrinkling law keeps no history, so the equilibrium
        does not depend on the path, and the increment is cut back only when Newton
        fails; ``rtol`` to 1e-8, ``max_iter`` to :data:`~skwrinkle.problems.global_model.MAX_ITER` = 30).

    Returns
    -------
    CornerResult
        The displacements in x-y axes, the membrane's stresses, strains and states, the
        load path, the support reactions and the wall times.

    Raises
    ------
    NonConvergenceError
        If the load stepping stops: its message names the parameters likely at fault,
        ``x`` holds the last converged state in x-y axes (``load_factor``, ``table``).

    Warns
    -----
    LargeStrainWarning
        If the solution strains over 1 % of the membrane beyond 10 % (the material is
        small-strain).
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="solve_global")
    if not isinstance(problem, CornerMembrane):
        raise TypeError(f"problem must be a CornerMembrane, got {type(problem).__name__}")
    t0 = time.perf_counter()
    model = with_extra_load(global_model(problem, mesh), gamma_load)
    t1 = time.perf_counter()
    path, x = membrane_load_path(model, lambda: likely_causes(problem), progress, solver,
                                 **stepping)
    t2 = time.perf_counter()
    reactions = model.system.reactions(path.x, internal_force=path.internal_force)
    names = sorted(model.supports, key=model.supports.get)
    result = CornerResult(model, x, model.membrane.result(x[:model.membrane.ndofs]), path,
                          dict(zip(names, map(float, reactions))), {})
    t3 = time.perf_counter()
    object.__setattr__(result, "seconds", {"build": t1 - t0, "solve": t2 - t1, "postprocess": t3 - t2})
    warn_large_strain(result)
    return result


def with_extra_load(model: GlobalModel, load) -> GlobalModel:
    """``model`` with the dead nodal load ``load`` (ndofs,) [N, x-y axes] added to its
    tip loads (None: ``model`` itself)."""
    if load is None:
        return model
    load = np.asarray(load, dtype=float)
    if load.shape != (model.ndofs,) or not np.all(np.isfinite(load)):
        raise ValueError(f"gamma_load must be {model.ndofs} finite nodal forces in N (one per "
                         f"dof of the global model), got shape {load.shape}")
    system = replace(model.system, external=model.system.external + model.T.T @ load)
    return replace(model, system=system)


def nominal_strain(problem: CornerMembrane) -> float:
    """The strain scale of the loads, max(T1, T2) / (side t E): about 2e-3 for the paper's
    membrane."""
    return max(problem.T1, problem.T2) / (problem.side * problem.thickness * problem.E)


def likely_causes(problem: CornerMembrane) -> str:
    """One clause naming the parameters of ``problem`` most likely to blame when its
    global analysis does not converge: a zero corner load (its cables are a mechanism),
    loads too large for the membrane, or else all of them."""
    causes = [f"{name} = 0: corners {corners} are unloaded, and an unloaded cable has no "
              "stiffness across it (its tip is a mechanism, the tangent singular)"
              for name, corners in (("T1", "2 and 4"), ("T2", "1 and 3"))
              if getattr(problem, name) == 0]
    strain = nominal_strain(problem)
    loads = (f"thickness = {problem.thickness:g} mm, E = {problem.E:g} MPa, "
             f"T1 = {problem.T1:g} N, T2 = {problem.T2:g} N")
    if strain > SMALL_STRAIN_LIMIT:
        causes.append(f"the loads are too large for the membrane: {loads} give a nominal "
                      f"strain max(T1, T2)/(side t E) = {strain:.3g}, where a small-strain "
                      f"membrane needs well under {SMALL_STRAIN_LIMIT:g}")
    if not causes:
        causes.append(f"check {loads} (nominal strain max(T1, T2)/(side t E) = {strain:.3g}), "
                      "or give a larger max_iter or a smaller increment")
    return "likely at fault: " + "; ".join(causes)


def warn_large_strain(result: GlobalResult) -> None:
    """:func:`skwrinkle.problems.global_model.warn_large_strain` naming the square's loads
    (the peaks at the ends of the pins alone exceed the limit on fine meshes of the
    paper's membrane: 0.11 on GM3, over 1e-5 of the area)."""
    p = result.problem
    _warn_large_strain(result, f"T1 = {p.T1:g} N, T2 = {p.T2:g} N on t = {p.thickness:g} mm",
                       stacklevel=4)
