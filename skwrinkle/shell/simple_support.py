r"""The slope condition of simple support on any polygonal boundary.

A simply supported edge has :math:`w = 0` along it, so the slope *along* it vanishes
too, :math:`t\cdot\nabla w = 0`, while the slope across it (the normal slope) is free.
The DKT unknowns are :math:`(w, w_x, w_y)` at the vertices, so at each vertex of the
boundary the condition is one linear equation on :math:`(w_x, w_y)`; which one depends
on the boundary's shape at the vertex (:func:`vertex_tangents`):

* **A straight stretch or one end of the boundary**: the slope along the edge.
* **A smooth curve approximated by a polygon** (a circle meshed by short chords): the
  tangent of the curve, estimated by the parabola through the vertex and its two
  neighbours on the boundary (second-order accurate; the bisector of the two edges
  when they have equal lengths). Fixing the slope along each *chord* instead would
  hold both slopes at every vertex, i.e. clamp the plate (the deflection of a simply
  supported circular plate came out 75 % too small that way).
* **A corner of the polygon** (where the boundary turns by more than
  :data:`SMOOTH_TURN`, or three or more supported edges meet): w = 0 along two
  directions, so both slopes are fixed.

The threshold follows the shell convention of the most used commercial code, which
averages the normals at a node when they lie within 20° of each other and keeps a fold
line otherwise: a polygon with fewer than 18 sides (a hexagon, an octagon) is taken for
a polygon, one with more for a curve. Mesh curves more finely than that.

Where the tangent is parallel to x or y the condition is an ordinary fixed dof
(``w_x`` or ``w_y``); elsewhere the two slopes of the vertex are rotated into the
boundary's (normal, tangential) frame (:func:`~skwrinkle.supports.rotation_matrix`),
the normal slope taking the ``w_x`` slot and the tangential one the ``w_y`` slot,
which is then fixed.

Explicit slope conditions (``'clamped'``, ``{'w_x': ...}``) at the same vertex are
exact and take precedence: the tangential condition is dropped where they already fix
both slopes, or one slope in a direction within :data:`SMOOTH_TURN` of the tangent
(a symmetry line meeting a curved edge); otherwise the two conditions together fix
both slopes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the largest turn of a simply supported boundary at a vertex [degrees] that still
#: counts as a smooth curve (beyond it the vertex is a corner and both slopes are fixed)
SMOOTH_TURN = 20.0
#: a tangent with |t_y| below this times |t_x| is parallel to x (and the other way round)
_AXIS_TOLERANCE = 1e-10


@dataclass(frozen=True)
class VertexTangents:
    """The simply supported vertices and their slope conditions: ``corners`` hold both
    slopes; the others have the unit tangent ``tangents[:, i]`` of ``vertices[i]``."""

    corners: np.ndarray        # vertex indices
    vertices: np.ndarray       # vertex indices with one tangential condition
    tangents: np.ndarray       # (2, nvertices) unit tangents


def vertex_tangents(mesh, facets, smooth_turn: float = SMOOTH_TURN) -> VertexTangents:
    """The tangent, or corner, at every vertex of the boundary made of ``facets``
    (every simply supported edge at once, so that named pieces of one curve join
    smoothly)."""
    facets = np.unique(np.asarray(facets, dtype=np.int64))
    ends = mesh.facets[:, facets]
    # every (vertex, edge vector from it to the edge's other end)
    vertex = np.concatenate([ends[0], ends[1]])
    edge = np.concatenate([mesh.p[:, ends[1]] - mesh.p[:, ends[0]],
                           mesh.p[:, ends[0]] - mesh.p[:, ends[1]]], axis=1)
    order = np.argsort(vertex, kind="stable")
    vertex, edge = vertex[order], edge[:, order]
    nodes, first, count = np.unique(vertex, return_index=True, return_counts=True)
    tangent = np.zeros((2, nodes.size))
    single = count == 1
    tangent[:, single] = edge[:, first[single]]
    pair = count == 2
    a, b = edge[:, first[pair]], edge[:, first[pair] + 1]
    la, lb = np.linalg.norm(a, axis=0), np.linalg.norm(b, axis=0)
    # the boundary runs in along -a and out along b; the parabola through the three
    # vertices has the tangent la/lb b - lb/la a
    turn_cosine = -np.einsum("ie,ie->e", a, b) / (la * lb)
    tangent[:, pair] = la / lb * b - lb / la * a
    smooth = np.zeros(nodes.size, dtype=bool)
    smooth[single] = True
    smooth[pair] = turn_cosine >= np.cos(np.radians(smooth_turn))
    tangent = tangent[:, smooth] / np.linalg.norm(tangent[:, smooth], axis=0)
    return VertexTangents(nodes[~smooth], nodes[smooth], tangent)


def along_axes(tangents) -> tuple[np.ndarray, np.ndarray]:
    """Masks of the tangents parallel to x and to y."""
    tx, ty = np.abs(tangents)
    return ty < _AXIS_TOLERANCE * tx, tx < _AXIS_TOLERANCE * ty


@dataclass(frozen=True)
class SlantedSlopes:
    """What the tangential conditions of slanted vertices become next to the explicit
    slope conditions: further fixed slope dofs, and the vertices to rotate into their
    (normal, tangential) frame at the angles of their normals."""

    fixed: dict                # slope dof -> value
    rotated: np.ndarray        # vertex indices
    angles: np.ndarray         # of each normal n = (cos a, sin a) = (t_y, -t_x)


def slanted_slopes(dofs, vertices, tangents, values: dict,
                   smooth_turn: float = SMOOTH_TURN) -> SlantedSlopes:
    """Combine the tangential conditions ``t . grad w = 0`` at the slanted ``vertices``
    with the explicit slope conditions already in ``values`` (dof -> value); see the
    module docstring for the rules."""
    fixed, rotated = {}, []
    parallel = np.cos(np.radians(smooth_turn))
    for k, t in zip(vertices, tangents.T):
        dx, dy = int(dofs.w_x[k]), int(dofs.w_y[k])
        held = [(dof, axis) for dof, axis in ((dx, 0), (dy, 1)) if dof in values]
        if len(held) == 2:
            continue
        if not held:
            rotated.append(k)
            continue
        dof, axis = held[0]
        if abs(t[axis]) >= parallel:       # the explicit condition says the same exactly
            continue
        other, other_dof = 1 - axis, (dy if axis == 0 else dx)
        fixed[other_dof] = -t[axis] * values[dof] / t[other]
    rotated = np.array(rotated, dtype=np.int64)
    keep = np.isin(vertices, rotated)
    t = tangents[:, keep]
    return SlantedSlopes(fixed, rotated, np.arctan2(-t[0], t[1]))
