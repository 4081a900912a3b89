r"""A membrane problem by description (DESIGN.md §4.5c): a mesh with named boundaries and
points, the material, and the loads and supports by name.

:class:`MembraneProblem` holds everything the global analysis needs and nothing of a
particular geometry: the paper's square is one description
(:mod:`~skwrinkle.problems.corner_description`), a user's Gmsh mesh another
(:mod:`skwrinkle.meshes.gmsh`). Loads and supports name what they act on:

* :class:`EdgeTraction`: a dead force per length [N/mm] on a named boundary, in x-y
  components and/or along the boundary's outward normal and its tangent;
* :class:`EdgeDisplacement`: u and/or v prescribed on a named boundary (ramped with the
  load factor, so a rigid rotation is reached at the full load);
* :class:`PointLoad`: a dead force [N] at a named point;
* :class:`Pin`: a steel pin along a named edge with a cable from its midpoint and a dead
  tip load along the cable (:func:`skwrinkle.globallocal.pinned.pins_and_cables`);
* :class:`Support`: u and/or v held at zero on a named boundary or point;
* :class:`SkewSupport`: a named point held across a line, free along it;
* :class:`FreeFloating`: the statically determinate set of a membrane under
  self-equilibrated loads: one point held, a second held across the line joining them.

Every field is checked when the description is made: an unknown boundary or point, a
NaN, a membrane left free to move rigidly, each gives one error naming the field and
what is allowed. :func:`skwrinkle.problems.description_model.solve_description` solves it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Union

import numpy as np
from skfem import MeshQuad1, MeshTri1

from .. import lines
from ..materials import Wrinkling, check_number, is_real_number
from ..meshes import boundary_chain

__all__ = ["EdgeTraction", "EdgeDisplacement", "PointLoad", "Pin", "Support", "SkewSupport",
           "FreeFloating", "MembraneProblem", "rigid_rotation", "prescribed_values", "POINT_TOLERANCE",
           "MESH_ELEMENTS"]

#: the membrane elements each mesh type allows, the first the default
MESH_ELEMENTS = {MeshTri1: ("P1", "P2"), MeshQuad1: ("Q1",)}
#: a named point must lie within this fraction of the mesh diameter of a mesh vertex
POINT_TOLERANCE = 1e-9

Value = Union[float, Callable[[np.ndarray], np.ndarray]]


def _finite_number(where: str, value, hint: str = "") -> float:
    check_number(where, value, hint)
    if not np.isfinite(value):
        raise ValueError(f"{where} = {value!r} is not allowed: a finite number{hint}")
    return float(value)


def _vector(where: str, value, hint: str) -> np.ndarray:
    array = np.asarray(value, dtype=object)
    if array.shape != (2,) or not all(is_real_number(c) for c in array):
        raise ValueError(f"{where} = {value!r} is not allowed: two numbers {hint}")
    array = array.astype(float)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{where} = {value!r} is not allowed: the components must be finite")
    return array


def _value(where: str, value, hint: str):
    """A number or a callable of the reference coordinates (2, n) -> (n,)."""
    if value is None or callable(value):
        return value
    return _finite_number(where, value, hint)


def _name(where: str, value) -> str:
    if not isinstance(value, str) or not value:
        raise TypeError(f"{where} = {value!r} is not allowed: the name of a boundary or "
                        "point (a non-empty string)")
    return value


@dataclass(frozen=True)
class EdgeTraction:
    """A dead edge load [N/mm] on the named ``boundary``: ``traction`` in x-y components
    (two numbers or a callable ``traction(x) -> (2, ...)`` of the reference
    coordinates), plus ``normal`` along the outward normal n and ``tangential`` along
    t = z x n (counter-clockwise round the membrane)."""

    boundary: str
    traction: object = None
    normal: float = 0.0
    tangential: float = 0.0

    def __post_init__(self):
        _name("EdgeTraction.boundary", self.boundary)
        if self.traction is not None and not callable(self.traction):
            object.__setattr__(self, "traction", tuple(_vector(
                "EdgeTraction.traction", self.traction, "(t_x, t_y) in N/mm, or a callable")))
        for name in ("normal", "tangential"):
            _finite_number(f"EdgeTraction.{name}", getattr(self, name), " (N/mm)")
        if self.traction is None and self.normal == 0 and self.tangential == 0:
            raise ValueError(f"EdgeTraction on {self.boundary!r} is zero: give traction, "
                             "normal or tangential (N/mm)")


@dataclass(frozen=True)
class EdgeDisplacement:
    """u and/or v [mm] prescribed on the named ``boundary`` at the full load (each a
    number or a callable of the reference coordinates (2, n) -> (n,)); the load
    stepping ramps them with the load factor. None leaves a component free."""

    boundary: str
    u: Value | None = None
    v: Value | None = None

    def __post_init__(self):
        _name("EdgeDisplacement.boundary", self.boundary)
        for name in ("u", "v"):
            _value(f"EdgeDisplacement.{name}", getattr(self, name), " (mm), or a callable")
        if self.u is None and self.v is None:
            raise ValueError(f"EdgeDisplacement on {self.boundary!r} prescribes nothing: "
                             "give u, v or both (mm)")


def prescribed_values(where: str, value, points: np.ndarray) -> np.ndarray:
    """A prescribed displacement component (a number, or a callable of the reference
    coordinates) at ``points`` (2, n): (n,) finite values; ``where`` names it in the
    error."""
    if callable(value):
        values = np.asarray(value(points), dtype=float)
        if values.shape != (points.shape[1],):
            raise ValueError(f"{where} returned shape {values.shape}: one value per node "
                             f"({points.shape[1]},) of the reference coordinates (2, n)")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{where} returned NaN or inf")
        return values
    return np.full(points.shape[1], float(value))


def rigid_rotation(angle: float, centre=(0.0, 0.0)) -> tuple:
    """The displacements (u(x), v(x)) of a rigid rotation by ``angle`` [rad] about
    ``centre``: u = R x - x, exact at any angle (e.g. a twisted hub)."""
    angle = _finite_number("angle", angle, " (radians)")
    c0 = _vector("centre", centre, "(x, y) in mm")
    cos, sin = np.cos(angle), np.sin(angle)

    def u(x):
        return (cos - 1.0) * (x[0] - c0[0]) - sin * (x[1] - c0[1])

    def v(x):
        return sin * (x[0] - c0[0]) + (cos - 1.0) * (x[1] - c0[1])

    return u, v


@dataclass(frozen=True)
class PointLoad:
    """A dead force ``force`` = (F_x, F_y) [N] at the named ``point``."""

    point: str
    force: tuple

    def __post_init__(self):
        _name("PointLoad.point", self.point)
        object.__setattr__(self, "force", tuple(_vector("PointLoad.force", self.force,
                                                        "(F_x, F_y) in N")))


@dataclass(frozen=True)
class Pin:
    """A pin along the named edge ``boundary`` (a straight open chain with a node at its
    middle), a cable from that node along ``direction`` (None: the edge's outward
    normal) and a dead ``load`` [N] >= 0 at the cable's tip, along the cable."""

    boundary: str
    load: float
    direction: tuple | None = None

    def __post_init__(self):
        _name("Pin.boundary", self.boundary)
        load = _finite_number("Pin.load", self.load, " (N)")
        if load < 0:
            raise ValueError(f"Pin.load = {self.load!r} on {self.boundary!r} is not allowed: "
                             "the tip load pulls along the cable, >= 0 N")
        if self.direction is not None:
            d = _vector("Pin.direction", self.direction, "(d_x, d_y), the cable direction")
            if not np.linalg.norm(d) > 0:
                raise ValueError(f"Pin.direction on {self.boundary!r} is zero: give the "
                                 "cable's direction or None (the outward normal)")
            object.__setattr__(self, "direction", tuple(d / np.linalg.norm(d)))


@dataclass(frozen=True)
class Support:
    """The displacement ``components`` ('u', 'v') held at zero on a named boundary or
    at a named point (``where``)."""

    where: str
    components: tuple = ("u", "v")

    def __post_init__(self):
        _name("Support.where", self.where)
        components = tuple(self.components) if not isinstance(self.components, str) \
            else (self.components,)
        if not components or any(c not in ("u", "v") for c in components) \
                or len(set(components)) != len(components):
            raise ValueError(f"Support.components = {self.components!r} on {self.where!r} is "
                             "not allowed: choose 'u', 'v' or both, each once")
        object.__setattr__(self, "components", components)


@dataclass(frozen=True)
class SkewSupport:
    """The named ``point`` held across the line of ``direction`` through it, free along
    it (a node that symmetry keeps on a line)."""

    point: str
    direction: tuple

    def __post_init__(self):
        _name("SkewSupport.point", self.point)
        d = _vector("SkewSupport.direction", self.direction, "(d_x, d_y), the free direction")
        if not np.linalg.norm(d) > 0:
            raise ValueError(f"SkewSupport.direction at {self.point!r} is zero: give the "
                             "line along which the point may move")
        object.__setattr__(self, "direction", tuple(d))


@dataclass(frozen=True)
class FreeFloating:
    """The statically determinate supports of a membrane whose loads balance: ``held``
    fixed (u = v = 0) and ``across`` held across the line from ``held`` to it. Their
    reactions vanish when the loads are self-equilibrated (and are reported)."""

    held: str
    across: str

    def __post_init__(self):
        _name("FreeFloating.held", self.held)
        _name("FreeFloating.across", self.across)
        if self.held == self.across:
            raise ValueError(f"FreeFloating needs two different points, got {self.held!r} twice")

    def expand(self, points: dict) -> tuple:
        """The :class:`Support` and :class:`SkewSupport` it stands for."""
        line = np.subtract(points[self.across], points[self.held])
        return (Support(self.held), SkewSupport(self.across, tuple(line)))


LOADS = (EdgeTraction, EdgeDisplacement, PointLoad)
SUPPORTS = (Support, SkewSupport, FreeFloating)


@dataclass(frozen=True, eq=False)
class MembraneProblem:
    """A membrane problem by description (mm, N, MPa).

    Parameters
    ----------
    mesh : skfem.MeshTri1 or skfem.MeshQuad1
        The reference membrane with named boundaries (``mesh.boundaries``).
    E, nu, thickness, penalty : float
        Young's modulus [MPa], Poisson's ratio, thickness [mm] and the wrinkling penalty P.
    loads : tuple
        :class:`EdgeTraction`, :class:`EdgeDisplacement` and :class:`PointLoad` items.
    supports : tuple
        :class:`Support`, :class:`SkewSupport` and :class:`FreeFloating` items.
    pins : tuple
        :class:`Pin` items (pins with cables and tip loads), numbered 1, 2, ... in order.
    points : dict
        Named points, name -> (x, y) [mm], each at a mesh vertex.
    element : str, optional
        'P1' or 'P2' on triangles, 'Q1' on quadrilaterals (default: P1 or Q1).
    pin_section, cable_section : CircularSection
        The sections of every pin and cable (default: the paper's steel pin and Kevlar cable).
    cable_length : float
        The length of every cable [mm].
    name : str
        What the problem is called in summaries.
    """

    mesh: object
    E: float = 3500.0
    nu: float = 0.3
    thickness: float = 0.01
    penalty: float = 1e-3
    loads: tuple = ()
    supports: tuple = ()
    pins: tuple = ()
    points: dict = field(default_factory=dict)
    element: str | None = None
    pin_section: lines.CircularSection = lines.STEEL_PIN
    cable_section: lines.CircularSection = lines.KEVLAR_CABLE
    cable_length: float = lines.CABLE_LENGTH
    name: str = "membrane"

    def __post_init__(self):
        mesh = self.mesh
        if type(mesh) not in MESH_ELEMENTS:
            raise TypeError(f"mesh must be a skfem MeshTri1 or MeshQuad1 with named "
                            f"boundaries, got {type(mesh).__name__}")
        allowed = MESH_ELEMENTS[type(mesh)]
        element = allowed[0] if self.element is None else self.element
        if element not in allowed:
            raise ValueError(f"element = {self.element!r} is not allowed on a "
                             f"{type(mesh).__name__}: choose one of {allowed}")
        object.__setattr__(self, "element", element)
        self.material  # validates E, nu, thickness, penalty
        if not isinstance(self.pin_section, lines.CircularSection) or \
                not isinstance(self.cable_section, lines.CircularSection):
            raise TypeError("pin_section and cable_section must be skwrinkle.lines."
                            "CircularSection (radius, E, nu)")
        if self.pins:
            self.pin_section.G  # the local shell's pin needs nu for torsion
        _finite_number("cable_length", self.cable_length, " (mm)")
        if self.cable_length <= 0:
            raise ValueError(f"cable_length = {self.cable_length!r} is not allowed: a length "
                             "in mm, > 0")
        object.__setattr__(self, "points", self._checked_points())
        for name, kinds in (("loads", LOADS), ("supports", SUPPORTS), ("pins", (Pin,))):
            items = getattr(self, name)
            if isinstance(items, (str, bytes)) or not hasattr(items, "__iter__"):
                raise TypeError(f"{name} must be a tuple of {', '.join(k.__name__ for k in kinds)}")
            items = tuple(items)
            for item in items:
                if not isinstance(item, kinds):
                    raise TypeError(f"{name} holds a {type(item).__name__}: allowed are "
                                    f"{', '.join(k.__name__ for k in kinds)}")
            object.__setattr__(self, name, items)
        self._check_names()
        if not (self.loads or self.pins):
            raise ValueError("loads and pins are both empty: the membrane carries nothing "
                             "(give an EdgeTraction, EdgeDisplacement, PointLoad or Pin)")
        for pin in self.pins:
            chain = boundary_chain(mesh, pin.boundary)
            lines.midpoint_node(chain.points)

    # -------------------------------------------------------------- checks
    def _checked_points(self) -> dict:
        if not isinstance(self.points, dict):
            raise TypeError(f"points must be a dict name -> (x, y), got "
                            f"{type(self.points).__name__}")
        diameter = float(np.linalg.norm(np.ptp(self.mesh.p, axis=1)))
        checked = {}
        for name, xy in self.points.items():
            _name("points key", name)
            xy = _vector(f"points[{name!r}]", xy, "(x, y) in mm")
            distance = np.min(np.linalg.norm(self.mesh.p - xy[:, None], axis=0))
            if distance > POINT_TOLERANCE * diameter:
                raise ValueError(f"points[{name!r}] = ({xy[0]:g}, {xy[1]:g}) is not a node of "
                                 f"the mesh (the nearest is {distance:.3g} mm away): a named "
                                 "point must be a mesh vertex")
            checked[name] = tuple(xy)
        return checked

    def _boundary(self, where: str, name: str) -> None:
        boundaries = self.mesh.boundaries or {}
        if name not in boundaries:
            raise ValueError(f"{where} = {name!r} is not a named boundary of the mesh: it has "
                             f"{sorted(boundaries)}")
        if len(boundaries[name]) == 0:
            raise ValueError(f"{where} = {name!r}: the boundary has no facets")

    def _point(self, where: str, name: str) -> None:
        if name not in self.points:
            raise ValueError(f"{where} = {name!r} is not a named point: points has "
                             f"{sorted(self.points)}")

    def _check_names(self) -> None:
        for load in self.loads:
            if isinstance(load, PointLoad):
                self._point("PointLoad.point", load.point)
            else:
                self._boundary(f"{type(load).__name__}.boundary", load.boundary)
        for pin in self.pins:
            self._boundary("Pin.boundary", pin.boundary)
        for support in self.supports:
            if isinstance(support, Support):
                if support.where not in self.points:
                    self._boundary("Support.where", support.where)
            elif isinstance(support, SkewSupport):
                self._point("SkewSupport.point", support.point)
            else:
                self._point("FreeFloating.held", support.held)
                self._point("FreeFloating.across", support.across)
        shared = set(self.points) & set(self.mesh.boundaries or {})
        if shared:
            raise ValueError(f"names {sorted(shared)} are both boundaries and points: "
                             "rename one so that a support's 'where' is unambiguous")

    # -------------------------------------------------------------- what the procedure reads
    @property
    def material(self) -> Wrinkling:
        return Wrinkling(self.E, self.nu, self.thickness, self.penalty)

    @property
    def pin(self) -> lines.CircularSection:
        return self.pin_section

    @property
    def cable(self) -> lines.CircularSection:
        return self.cable_section

    def load(self, pin: int) -> float:
        """Tip load [N] of pin number ``pin`` (1, 2, ... in the order of ``pins``)."""
        if not (isinstance(pin, (int, np.integer)) and 1 <= pin <= len(self.pins)):
            raise ValueError(f"pin = {pin!r} is not allowed: the pins are numbered 1 to "
                             f"{len(self.pins)}")
        return self.pins[pin - 1].load

    def expanded_supports(self) -> tuple:
        """The supports with every :class:`FreeFloating` written as its two parts."""
        out = []
        for s in self.supports:
            out.extend(s.expand(self.points) if isinstance(s, FreeFloating) else (s,))
        return tuple(out)

    def as_dict(self) -> dict:
        """A JSON-able account of the description (callables by name)."""
        def describe(item):
            out = {"kind": type(item).__name__}
            for key, value in vars(item).items():
                out[key] = getattr(value, "__name__", "callable") if callable(value) else value
            return out

        return {"name": self.name, "mesh": type(self.mesh).__name__,
                "elements": int(self.mesh.nelements), "nodes": int(self.mesh.nvertices),
                "boundaries": sorted(self.mesh.boundaries or {}), "points": self.points,
                "element": self.element, "E": self.E, "nu": self.nu,
                "thickness": self.thickness, "penalty": self.penalty,
                "loads": [describe(x) for x in self.loads],
                "supports": [describe(x) for x in self.supports],
                "pins": [describe(x) for x in self.pins],
                "pin_section": vars(self.pin_section), "cable_section": vars(self.cable_section),
                "cable_length": self.cable_length}
