"""What a membrane description puts on a shell mesh, by boundary name: the pins whose edge
the mesh holds, the edges its supports and prescribed displacements hold, and its edge and
point loads (the local and the conventional shell of :mod:`skwrinkle.globallocal`).

A refined mesh carries the base mesh's named boundaries (:func:`skwrinkle.meshes.subdivided`,
:func:`skwrinkle.meshes.local_mesh`), so every name of the description still means the
same edge on it, or the part of that edge inside a local region.

* :func:`pins_on`: the description's pins (numbered 1, 2, ... in its order) whose edge the
  mesh holds whole; a region that cuts a pin is refused.
* :func:`held_edges`: the dofs that :class:`~skwrinkle.problems.description.Support`
  (on an edge or at a point) and
  :class:`~skwrinkle.problems.description.EdgeDisplacement` hold, and their values at
  the full load; w = 0 on every such edge (a clamp holds the sheet out of plane too).
  :class:`~skwrinkle.problems.description.SkewSupport` and
  :class:`~skwrinkle.problems.description.FreeFloating` only remove rigid motions, which
  the prescribed :math:`\\Gamma` of a local model already does: they are left to the
  conventional model (:mod:`~skwrinkle.globallocal.conventional`).
* :func:`edge_and_point_loads`: the :class:`~skwrinkle.problems.description.EdgeTraction`
  and :class:`~skwrinkle.problems.description.PointLoad` items on the mesh as one load
  vector.
"""
from __future__ import annotations

import numpy as np

from ..meshes import nearest_vertex
from ..problems.description import POINT_TOLERANCE, prescribed_values

__all__ = ["pins_on", "held_edges", "edge_and_point_loads", "point_vertex", "outward_normals"]


def pins_on(mesh, problem, expected: dict | None = None) -> tuple:
    """(number, Pin) of every pin of ``problem`` whose edge is a named boundary of
    ``mesh``. ``expected`` maps a boundary name to the number of facets the whole edge has
    on ``mesh``'s refinement; a pin with fewer facets on ``mesh`` is cut by the region:
    a ValueError naming it."""
    boundaries = mesh.boundaries or {}
    out = []
    for number, pin in enumerate(getattr(problem, "pins", ()), start=1):
        facets = boundaries.get(pin.boundary)
        if facets is None or len(facets) == 0:
            continue
        whole = (expected or {}).get(pin.boundary, len(facets))
        if len(facets) != whole:
            raise ValueError(f"the local region cuts the pin on {pin.boundary!r}: it holds "
                             f"{len(facets)} of the pin's {whole} edge facets; grow the region "
                             "(margin=, size=) so that it holds the whole pin, or keep it clear")
        out.append((number, pin))
    return tuple(out)


def point_vertex(mesh, xy) -> int | None:
    """The vertex of ``mesh`` at the point ``xy``, or None if no vertex is there."""
    i = nearest_vertex(mesh, xy)
    scale = float(np.linalg.norm(np.ptp(mesh.p, axis=1)))
    near = np.linalg.norm(mesh.p[:, i] - np.asarray(xy, dtype=float)) <= POINT_TOLERANCE * scale
    return i if near else None


def _vertices(mesh, name: str) -> np.ndarray:
    return np.unique(mesh.facets[:, np.asarray(mesh.boundaries[name])])


def held_edges(dofs, mesh, problem) -> tuple[np.ndarray, np.ndarray]:
    """(dofs, values at the full load) that the supports and prescribed displacements of
    ``problem`` hold on the shell ``dofs`` of ``mesh`` (edges by name, points by their
    vertex; only the parts on ``mesh``), w = 0 along them; each dof once (the first
    item that holds it gives its value)."""
    boundaries = mesh.boundaries or {}
    points = getattr(problem, "points", {})
    held: dict = {}

    def hold(vertices, component, values):
        for dof, value in zip(getattr(dofs, component)[vertices].tolist(), values.tolist()):
            held.setdefault(dof, value)

    for item in tuple(getattr(problem, "supports", ())) + tuple(getattr(problem, "loads", ())):
        kind = type(item).__name__
        if kind == "Support":
            at = point_vertex(mesh, points[item.where]) if item.where in points else None
            if item.where in boundaries and len(boundaries[item.where]):
                vertices = _vertices(mesh, item.where)
            elif at is not None:
                vertices = np.array([at])
            else:
                continue
            for c in item.components:
                hold(vertices, c, np.zeros(vertices.size))
            hold(vertices, "w", np.zeros(vertices.size))
        elif kind == "EdgeDisplacement":
            if item.boundary not in boundaries or not len(boundaries[item.boundary]):
                continue
            vertices = _vertices(mesh, item.boundary)
            for c in ("u", "v"):
                value = getattr(item, c)
                if value is not None:
                    hold(vertices, c, prescribed_values(
                        f"EdgeDisplacement.{c} on {item.boundary!r}", value, mesh.p[:, vertices]))
            hold(vertices, "w", np.zeros(vertices.size))
    order = sorted(held)
    return np.array(order, dtype=np.int64), np.array([held[d] for d in order], dtype=float)


def outward_normals(mesh, facets) -> np.ndarray:
    """Unit outward normals (2, nfacets) of boundary ``facets`` of a 2-D mesh."""
    facets = np.asarray(facets)
    a, b = mesh.p[:, mesh.facets[0, facets]], mesh.p[:, mesh.facets[1, facets]]
    tangent = (b - a) / np.linalg.norm(b - a, axis=0)
    normal = np.array([tangent[1], -tangent[0]])
    inside = mesh.p[:, mesh.t[:, mesh.f2t[0, facets]]].mean(axis=1)
    flip = np.sum(normal * (0.5 * (a + b) - inside), axis=0) < 0
    normal[:, flip] *= -1
    return normal


def edge_and_point_loads(shell, mesh, problem) -> np.ndarray:
    r"""The load vector (shell dofs) of the edge tractions and point loads of
    ``problem`` on ``mesh`` (the parts on it): an
    :class:`~skwrinkle.problems.description.EdgeTraction`
    :math:`t + t_n n + t_t \tau` (n outward, :math:`\tau = z \times n`) through
    ``shell.edge_load``, a point force through ``shell.point_load``."""
    boundaries = mesh.boundaries or {}
    points = getattr(problem, "points", {})
    f = np.zeros(shell.ndofs)
    for load in getattr(problem, "loads", ()):
        kind = type(load).__name__
        if kind == "EdgeTraction" and len(boundaries.get(load.boundary, ())):
            n = outward_normals(mesh, boundaries[load.boundary])
            fx = (load.normal * n[0] - load.tangential * n[1])[:, None]
            fy = (load.normal * n[1] + load.tangential * n[0])[:, None]
            given = load.traction

            def component(k, base):
                def value(x):
                    extra = (np.asarray(given(x))[k] if callable(given) else
                             0.0 if given is None else given[k])
                    return base + extra + 0.0 * x[0]
                return value

            f += shell.edge_load(load.boundary, (component(0, fx), component(1, fy), 0.0))
        elif kind == "PointLoad" and load.point in points:
            i = point_vertex(mesh, points[load.point])
            if i is not None:
                f += shell.point_load(mesh.p[:, i], (*load.force, 0.0))
    return f
