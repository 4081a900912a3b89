"""Meshes of the corner-loaded square membrane: the cut-corner square, the mesh
families GMk/CMk and LMi of Woo & Jenkins (2006, Tables 1-2), and mesh file I/O.

The square spans [0, 500]^2 mm; its four corners are cut at 45 degrees by 14 mm
edges that carry the steel pins. Corners are numbered counter-clockwise from
(0, 0). Every mesh carries named boundaries: ``bottom``, ``right``, ``top``,
``left`` (the straight edges), ``cut1``..``cut4`` (the cut edge at each corner)
and, on local meshes, ``interface`` (the interior boundary Gamma).

All families derive from one density-1 base mesh (element size about 7 mm, each
cut edge two facets with the pin midpoint as the node between them) by integer
subdivision: density k splits every quadrilateral into k x k and every triangle
into k^2. The families are therefore nested, CMk is GM1 subdivided k times per
edge, and a local mesh is a set of GM1 elements subdivided, so its interior
boundary runs along GM1 mesh lines and contains the GM1 nodes there.

Node and element numbering of ``subdivided(mesh, m)``: the first ``mesh.nvertices``
nodes are the parent's nodes (same order); sub-element ``j`` of parent element
``e`` has index ``e * m**d + j`` (d = 2). ``triangulated`` maps quad ``e`` to
triangles ``2e`` and ``2e + 1``.
"""
from __future__ import annotations

import json
from numbers import Integral
from pathlib import Path
from typing import Callable, Dict, NamedTuple, Optional

import numpy as np
from skfem import MeshQuad1, MeshTri1
from skfem.generic_utils import OrientedBoundary

SIDE = 500.0
CUT_EDGE = 14.0
CELLS_PER_SIDE = 72
DEFAULT_PATCH_SIZE = 175.0
CORNERS = (1, 2, 3, 4)
ELEMENT_TYPES = {"quad": MeshQuad1, "tri": MeshTri1}
OUTER_BOUNDARIES = ("bottom", "right", "top", "left", "cut1", "cut2", "cut3", "cut4")
GLOBAL_DENSITIES = (1, 2, 3, 4, 5)
LOCAL_DENSITIES = (1, 2, 3, 4, 5, 6, 8, 10, 12)
PAPER_GLOBAL_ELEMENTS = {1: 5092, 2: 20176, 3: 45252, 4: 80320, 5: 125380}
PAPER_GLOBAL_BEAMS = {1: 8, 2: 16, 3: 24, 4: 32, 5: 40}
PAPER_LOCAL_ELEMENTS = {1: 628, 2: 2462, 3: 5502, 4: 9748, 5: 15200,
                        6: 21858, 7: 38792, 8: 60550, 9: 87132}
PAPER_LOCAL_BEAMS = {1: 2, 2: 4, 3: 6, 4: 8, 5: 10, 6: 12, 7: 16, 8: 20, 9: 24}

BoundaryTests = Dict[str, Callable[[np.ndarray], np.ndarray]]


# ---------------------------------------------------------------- validation

def _check_positive_int(value, name: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, Integral) or value < 1:
        raise ValueError(f"{name} must be a positive integer (1, 2, 3, ...), got {value!r}")
    return int(value)


def _check_element(element: str):
    if element not in ELEMENT_TYPES:
        raise ValueError(f"element must be one of {sorted(ELEMENT_TYPES)}, got {element!r}")
    return ELEMENT_TYPES[element]


def _check_corner(corner) -> int:
    if isinstance(corner, (bool, np.bool_)) or corner not in CORNERS:
        raise ValueError(f"corner must be one of {CORNERS} (counter-clockwise from (0, 0)), "
                         f"got {corner!r}")
    return int(corner)


def _check_mesh_type(mesh):
    if type(mesh) not in (MeshQuad1, MeshTri1):
        raise TypeError(f"mesh must be a MeshQuad1 or MeshTri1, got {type(mesh).__name__}")


# ---------------------------------------------------------------- geometry

class CutEdge(NamedTuple):
    """A cut corner: its end points (counter-clockwise along the membrane boundary),
    the pin midpoint and the outward unit normal (the cable direction)."""

    start: np.ndarray
    end: np.ndarray
    midpoint: np.ndarray
    outward_normal: np.ndarray


def _corner_map(corner: int, side: float):
    """Map from corner-1 coordinates to corner ``corner``: rotation by
    90 degrees * (corner - 1) about the centre, written exactly (no cos/sin)."""
    maps = {
        1: lambda x, y: (x, y),
        2: lambda x, y: (side - y, x),
        3: lambda x, y: (side - x, side - y),
        4: lambda x, y: (y, side - x),
    }
    return maps[corner]


def cut_edge_geometry(corner: int, side: float = SIDE, cut_edge: float = CUT_EDGE) -> CutEdge:
    """Geometry of the cut edge (pin) at ``corner``."""
    corner = _check_corner(corner)
    leg = cut_edge / np.sqrt(2.0)
    f = _corner_map(corner, side)
    start = np.array(f(0.0, leg))
    end = np.array(f(leg, 0.0))
    mid = np.array(f(leg / 2, leg / 2))
    normal = np.array(f(-1.0, -1.0)) - np.array(f(0.0, 0.0))
    return CutEdge(start, end, mid, normal / np.linalg.norm(normal))


def outer_boundary_tests(side: float = SIDE, cut_edge: float = CUT_EDGE) -> BoundaryTests:
    """Predicates on facet midpoints for the eight outer boundary names."""
    leg = cut_edge / np.sqrt(2.0)
    tol = 1e-9 * side
    return {
        "bottom": lambda x: np.abs(x[1]) < tol,
        "right": lambda x: np.abs(x[0] - side) < tol,
        "top": lambda x: np.abs(x[1] - side) < tol,
        "left": lambda x: np.abs(x[0]) < tol,
        "cut1": lambda x: np.abs(x[0] + x[1] - leg) < tol,
        "cut2": lambda x: np.abs((side - x[0]) + x[1] - leg) < tol,
        "cut3": lambda x: np.abs((side - x[0]) + (side - x[1]) - leg) < tol,
        "cut4": lambda x: np.abs(x[0] + (side - x[1]) - leg) < tol,
    }


# ---------------------------------------------------------------- base mesh

def cut_square_mesh(cells_per_side: int = CELLS_PER_SIDE, side: float = SIDE,
                    cut_edge: float = CUT_EDGE, element: str = "quad"):
    """The density-1 cut-corner square, tagged.

    A uniform grid of ``cells_per_side``^2 squares (h = side / cells_per_side; the
    default 72 gives h = 6.94 mm, a node at the centre and a mesh symmetric about
    both mid-lines) whose 2 x 2 corner blocks are replaced by three quadrilaterals
    fanning out from the pin midpoint. Each cut edge is two facets, the pin
    midpoint is the node between them and no element has two facets on it.
    ``element="tri"`` splits each quadrilateral into two triangles.
    """
    n = _check_positive_int(cells_per_side, "cells_per_side")
    _check_element(element)
    if n < 4:
        raise ValueError(f"cells_per_side must be at least 4 so the corner blocks "
                         f"do not overlap, got {n}")
    if not (isinstance(side, (int, float, np.number)) and np.isfinite(side) and side > 0):
        raise ValueError(f"side must be a positive length in mm, got {side!r}")
    h = side / n
    leg = cut_edge / np.sqrt(2.0)
    if not (0.8 * h <= leg <= 1.6 * h):
        raise ValueError(
            f"cut_edge must be between {0.8 * h * np.sqrt(2):.4g} and "
            f"{1.6 * h * np.sqrt(2):.4g} mm for {n} cells per side (the corner "
            f"template needs cut_edge/sqrt(2) within 0.8-1.6 element sizes), "
            f"got {cut_edge!r}")

    idx = np.arange(n + 1)
    near = np.minimum(idx, n - idx) <= 1
    removed = near[:, None] & near[None, :]          # [i, j], grid nodes of corner blocks
    grid_id = -np.ones((n + 1, n + 1), dtype=np.int64)
    kept = np.argwhere(~removed)
    grid_id[kept[:, 0], kept[:, 1]] = np.arange(len(kept))
    points = [side * kept.T / n]

    cells = np.arange(n)
    cell_near = np.minimum(cells, n - 1 - cells) <= 1
    i, j = np.nonzero(~(cell_near[:, None] & cell_near[None, :]))
    quads = [np.array([grid_id[i, j], grid_id[i + 1, j],
                       grid_id[i + 1, j + 1], grid_id[i, j + 1]])]

    index_maps = {1: lambda a, b: (a, b), 2: lambda a, b: (n - b, a),
                  3: lambda a, b: (n - a, n - b), 4: lambda a, b: (b, n - a)}
    next_id = len(kept)
    for corner in CORNERS:
        f = _corner_map(corner, side)
        g = index_maps[corner]
        cut = np.array([f(leg, 0.0), f(leg / 2, leg / 2), f(0.0, leg)]).T
        points.append(cut)
        c0, c1, c2 = next_id, next_id + 1, next_id + 2
        next_id += 3
        g20, g21, g22, g12, g02 = (grid_id[g(*ij)] for ij in
                                   ((2, 0), (2, 1), (2, 2), (1, 2), (0, 2)))
        quads.append(np.array([[c1, c0, g20, g21],
                               [c1, g21, g22, g12],
                               [c1, g12, g02, c2]]).T)

    mesh = MeshQuad1(np.hstack(points), np.hstack(quads))
    mesh = mesh.with_boundaries(outer_boundary_tests(side, cut_edge))
    if element == "tri":
        mesh = triangulated(mesh)
    return mesh


def triangulated(mesh: MeshQuad1) -> MeshTri1:
    """Split every quadrilateral into two triangles, keeping nodes and tags.

    The diagonal giving the larger smallest angle is used; on ties (squares) the
    one parallel to the cut edge of the nearest corner, which keeps the
    triangulation symmetric. Quad ``e`` becomes triangles ``2e`` and ``2e + 1``.
    """
    if type(mesh) is not MeshQuad1:
        raise TypeError(f"mesh must be a MeshQuad1, got {type(mesh).__name__}")
    p, t = mesh.p, mesh.t
    option_a = np.array([[0, 1, 2], [0, 2, 3]])      # diagonal 0-2
    option_b = np.array([[0, 1, 3], [1, 2, 3]])      # diagonal 1-3

    def smallest_angle(option):
        tris = t[option.ravel()].reshape(2, 3, -1)
        return np.minimum(*[_triangle_angles(p, tris[k]).min(axis=0) for k in range(2)])

    angle_a, angle_b = smallest_angle(option_a), smallest_angle(option_b)
    centre = p[:, t].mean(axis=1)
    mid = 0.5 * (p.min(axis=1) + p.max(axis=1))
    west, south = centre[0] < mid[0], centre[1] < mid[1]
    cut_direction = np.where(west == south, 1.0, -1.0)  # corners 1, 3: (1, -1); 2, 4: (1, 1)
    diag_a = p[:, t[2]] - p[:, t[0]]
    diag_b = p[:, t[3]] - p[:, t[1]]

    # cosine of the angle between each diagonal and the cut direction (1, -c)
    cos_a = np.abs(diag_a[0] - cut_direction * diag_a[1]) / np.linalg.norm(diag_a, axis=0)
    cos_b = np.abs(diag_b[0] - cut_direction * diag_b[1]) / np.linalg.norm(diag_b, axis=0)
    tie = np.abs(angle_a - angle_b) < 1e-9
    use_a = np.where(tie, cos_a >= cos_b, angle_a > angle_b)
    tri = np.where(use_a[None, None, :],
                   t[option_a.ravel()].reshape(2, 3, -1),
                   t[option_b.ravel()].reshape(2, 3, -1))
    tri = tri.transpose(1, 2, 0).reshape(3, -1)      # quad e -> 2e, 2e + 1
    out = MeshTri1(p, tri)
    parents = np.repeat(np.arange(mesh.nelements), 2)
    return _with_carried_tags(out, mesh, parents, 2,
                              lambda f: (mesh.facets[0, f][:, None], mesh.facets[1, f][:, None]))


def _triangle_angles(p, tri):
    """Interior angles (radians) of triangles ``tri`` (3, ntri)."""
    out = []
    for k in range(3):
        a, b, c = p[:, tri[k]], p[:, tri[(k + 1) % 3]], p[:, tri[(k + 2) % 3]]
        u, v = b - a, c - a
        out.append(np.arccos(np.clip(np.sum(u * v, 0) / (np.linalg.norm(u, axis=0)
                                                      * np.linalg.norm(v, axis=0)), -1, 1)))
    return np.array(out)


# ---------------------------------------------------------------- subdivision

def facets_of_node_pairs(mesh, a, b) -> np.ndarray:
    """Indices of the facets of ``mesh`` joining nodes ``a[i]`` and ``b[i]``.

    Raises ``ValueError`` if a pair is not a facet of the mesh."""
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    n = np.int64(mesh.nvertices)
    keys = mesh.facets[0].astype(np.int64) * n + mesh.facets[1]
    order = np.argsort(keys)
    wanted = np.minimum(a, b) * n + np.maximum(a, b)
    pos = np.clip(np.searchsorted(keys[order], wanted), 0, len(keys) - 1)
    found = keys[order][pos] == wanted
    if not np.all(found):
        raise ValueError(f"{np.count_nonzero(~found)} node pairs are not facets of the mesh")
    return order[pos]


def _with_carried_tags(new_mesh, parent, parents, nsub, sub_facet_pairs):
    """Copy the parent's named boundaries and subdomains to a derived mesh.

    ``parents[e]`` is the parent element of new element ``e``; sub-element ``j``
    of parent ``e`` is ``e * nsub + j``. ``sub_facet_pairs(f)`` gives the node
    pairs (a, b), each shaped (len(f), nparts), of the new facets making up the
    parent facets ``f``."""
    boundaries = {}
    for name, facets in (parent.boundaries or {}).items():
        ori = getattr(facets, "ori", None)
        facets = np.asarray(facets, dtype=np.int64)
        a, b = sub_facet_pairs(facets)
        new = facets_of_node_pairs(new_mesh, a.ravel(), b.ravel())
        if ori is not None:
            inside = parent.f2t[np.asarray(ori), facets]
            inside = np.repeat(inside, a.shape[1])
            new_ori = np.where(parents[new_mesh.f2t[0, new]] == inside, 0, 1)
            boundaries[name] = OrientedBoundary(new.astype(np.int32), new_ori)
        else:
            boundaries[name] = new.astype(np.int32)
    subdomains = {
        name: (np.asarray(elements, dtype=np.int64)[:, None] * nsub
               + np.arange(nsub)).ravel().astype(np.int32)
        for name, elements in (parent.subdomains or {}).items()
    }
    return type(new_mesh)(new_mesh.p, new_mesh.t,
                          _boundaries=boundaries or None,
                          _subdomains=subdomains or None)


def _reference_pattern(mesh_type, m):
    """Local points (reference coordinates) and sub-elements of the m-subdivided
    reference element."""
    if mesh_type is MeshQuad1:
        i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="xy")
        i, j = i.ravel(), j.ravel()
        local = {(a, b): k for k, (a, b) in enumerate(zip(i, j))}
        sub = np.array([[local[a, b], local[a + 1, b], local[a + 1, b + 1], local[a, b + 1]]
                        for b in range(m) for a in range(m)]).T
        xi, eta = i / m, j / m
        shape = np.array([(1 - xi) * (1 - eta), xi * (1 - eta), xi * eta, (1 - xi) * eta])
    else:
        ij = [(a, b) for b in range(m + 1) for a in range(m + 1 - b)]
        local = {p: k for k, p in enumerate(ij)}
        up = [[local[a, b], local[a + 1, b], local[a, b + 1]]
              for b in range(m) for a in range(m - b)]
        down = [[local[a + 1, b], local[a + 1, b + 1], local[a, b + 1]]
                for b in range(m - 1) for a in range(m - 1 - b)]
        sub = np.array(up + down).T
        i, j = np.array(ij).T
        xi, eta = i / m, j / m
        shape = np.array([1 - xi - eta, xi, eta])
    return shape, sub


def subdivided(mesh, m: int, return_parents: bool = False):
    """Split every element into m x m quadrilaterals (bilinear map) or m^2
    triangles (barycentric), sharing nodes between neighbours.

    Named boundaries and subdomains carry over to the sub-facets and sub-elements.
    Parent nodes keep their indices; sub-element ``j`` of parent ``e`` is
    ``e * m**2 + j``. With ``return_parents`` also return the parent element of
    each new element. Oriented boundaries keep their orientation; ``m = 1``
    returns ``mesh`` itself.
    """
    _check_mesh_type(mesh)
    m = _check_positive_int(m, "m")
    mesh_type = type(mesh)
    nel = mesh.nelements
    if m == 1:
        return (mesh, np.arange(nel)) if return_parents else mesh
    shape, sub = _reference_pattern(mesh_type, m)
    p, t, t2f, facets = mesh.p, mesh.t, mesh.t2f, mesh.facets
    nv, nf = mesh.nvertices, mesh.nfacets
    ref_facets = mesh.elem.refdom.facets
    nloc = shape.shape[1]

    is_vertex = np.isclose(shape, 1.0)
    on_facet = np.array([np.isclose(shape[list(f)].sum(axis=0), 1.0) for f in ref_facets])
    vertex_of = np.where(is_vertex.any(axis=0), is_vertex.argmax(axis=0), -1)
    edge_of = np.where((vertex_of < 0) & on_facet.any(axis=0), on_facet.argmax(axis=0), -1)
    interior = (vertex_of < 0) & (edge_of < 0)
    nint = int(interior.sum())

    local_to_global = np.empty((nloc, nel), dtype=np.int64)
    for k in np.nonzero(vertex_of >= 0)[0]:
        local_to_global[k] = t[vertex_of[k]]
    for k in np.nonzero(edge_of >= 0)[0]:
        e = edge_of[k]
        a, b = ref_facets[e]
        s = int(np.rint(m * shape[b, k]))              # position from local a to b
        f = t2f[e]
        forward = t[a] == facets[0, f]
        position = np.where(forward, s, m - s)
        local_to_global[k] = nv + f.astype(np.int64) * (m - 1) + position - 1
    first_interior = nv + nf * (m - 1)
    local_to_global[interior] = (first_interior + np.arange(nel)[None, :] * nint
                                 + np.arange(nint)[:, None])

    s = np.arange(1, m) / m
    edge_points = (p[:, facets[0]][:, :, None] * (1 - s)
                   + p[:, facets[1]][:, :, None] * s).reshape(2, -1)
    interior_points = np.einsum("kr,dke->der", shape[:, interior], p[:, t]).reshape(2, -1)
    points = np.hstack((p, edge_points, interior_points))

    new_t = local_to_global[sub]                       # (nverts, nsub, nel)
    new_t = new_t.transpose(0, 2, 1).reshape(sub.shape[0], -1)
    nsub = sub.shape[1]
    parents = np.repeat(np.arange(nel), nsub)
    new_mesh = mesh_type(points, new_t)

    def sub_facet_pairs(f):
        inner = nv + f[:, None] * (m - 1) + np.arange(m - 1)[None, :]
        chain = np.hstack((facets[0, f][:, None], inner, facets[1, f][:, None]))
        return chain[:, :-1], chain[:, 1:]

    out = _with_carried_tags(new_mesh, mesh, parents, nsub, sub_facet_pairs)
    return (out, parents) if return_parents else out


# ---------------------------------------------------------------- families

def global_mesh(k: int, element: str = "quad", boundaries: Optional[BoundaryTests] = None,
                *, cells_per_side: int = CELLS_PER_SIDE, side: float = SIDE,
                cut_edge: float = CUT_EDGE):
    """GMk / CMk: the whole membrane at density ``k`` (element size ~ 7/k mm).

    ``boundaries`` adds named facet sets, as in skfem's ``with_boundaries``: a
    dict of name -> predicate on facet midpoints (2, nfacets), outer boundary
    facets only.
    """
    k = _check_positive_int(k, "k")
    _check_element(element)
    mesh = subdivided(cut_square_mesh(cells_per_side, side, cut_edge, element), k)
    return mesh.with_boundaries(boundaries) if boundaries else mesh


def local_density(i: int) -> int:
    """Density of the paper's local mesh LMi, i = 1..9."""
    i = _check_positive_int(i, "i")
    if i > len(LOCAL_DENSITIES):
        raise ValueError(f"i must be between 1 and {len(LOCAL_DENSITIES)} "
                         f"(LM1..LM{len(LOCAL_DENSITIES)}), got {i}")
    return LOCAL_DENSITIES[i - 1]


def _corner_point(mesh, corner):
    lo, hi = mesh.p.min(axis=1), mesh.p.max(axis=1)
    return {1: (lo[0], lo[1]), 2: (hi[0], lo[1]), 3: (hi[0], hi[1]), 4: (lo[0], hi[1])}[corner]


def corner_region_elements(mesh, corner: int = 3, size: float = DEFAULT_PATCH_SIZE):
    """Elements of ``mesh`` lying inside the square patch of side ``size`` mm at
    ``corner`` (all their vertices in it).

    Whole elements only, so the patch boundary runs along mesh lines and a
    triangulated mesh gives the same patch as its quadrilaterals. The default
    175 mm patch of GM1 has 624 quadrilaterals (25 x 25 cells less the corner),
    the paper's LM1 628.
    """
    _check_mesh_type(mesh)
    corner = _check_corner(corner)
    width = float(np.min(mesh.p.max(axis=1) - mesh.p.min(axis=1)))
    if isinstance(size, bool) or not isinstance(size, (int, float, np.number)) \
            or not (np.isfinite(size) and 0 < size <= width):
        raise ValueError(f"size must be a patch side in (0, {width:g}] mm "
                         f"(the membrane side), got {size!r}")
    cx, cy = _corner_point(mesh, corner)
    tol = 1e-9 * width
    x = mesh.p[:, mesh.t]
    inside = np.all((np.abs(x[0] - cx) <= size + tol) & (np.abs(x[1] - cy) <= size + tol),
                    axis=0)
    elements = np.nonzero(inside)[0]
    if len(elements) == 0:
        raise ValueError(f"size={size!r} mm selects no element at corner {corner}; "
                         f"use a patch larger than the elements at the corner")
    return elements


def points_in_polygon(points, polygon) -> np.ndarray:
    """Even-odd test of ``points`` (2, n) against ``polygon`` vertices (nv, 2)."""
    x, y = np.asarray(points, dtype=float)
    poly = np.asarray(polygon, dtype=float)
    inside = np.zeros(x.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(poly, np.roll(poly, -1, axis=0)):
        crosses = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < x_cross)
    return inside


def _region_to_elements(region, base):
    arr = np.asarray(region)
    if arr.ndim == 2 and arr.shape[1] == 2 and arr.shape[0] >= 3 and arr.dtype.kind in "fi":
        centre = base.p[:, base.t].mean(axis=1)
        elements = np.nonzero(points_in_polygon(centre, arr))[0]
    elif arr.ndim == 1 and arr.dtype == bool:
        if arr.shape[0] != base.nelements:
            raise ValueError(f"region mask must have one entry per base element "
                             f"({base.nelements}), got {arr.shape[0]}")
        elements = np.nonzero(arr)[0]
    elif arr.ndim == 1 and arr.dtype.kind in "iu":
        elements = np.unique(arr)
        if len(elements) and (elements[0] < 0 or elements[-1] >= base.nelements):
            raise ValueError(f"region element indices must lie in [0, {base.nelements}), "
                             f"got {elements[0]}..{elements[-1]}")
    else:
        raise ValueError("region must be element indices (1-D int), an element mask "
                         "(1-D bool) or a polygon ((n >= 3, 2) vertices in mm), got "
                         f"an array of shape {arr.shape} and dtype {arr.dtype}")
    if len(elements) == 0:
        raise ValueError("region contains no element of the base mesh "
                         "(polygon: no element centroid inside it)")
    return elements


def local_mesh(region, density: int, element: str = "quad", base=None,
               boundaries: Optional[BoundaryTests] = None, return_base_nodes: bool = False):
    """A local mesh: the base (GM1) elements of ``region`` subdivided ``density`` times.

    ``region`` is element indices or a mask of ``base`` (default
    ``global_mesh(1, element)``), or a polygon (n, 2) in mm containing the
    element centroids. Facets on the membrane's outer boundary keep their names
    (``top``, ``cut3``, ...; names with no facet inside are dropped); the other
    boundary facets are tagged ``interface`` (Gamma). ``boundaries`` adds named
    facet sets by predicates on facet midpoints.

    The base nodes of the region come first, in base order: with
    ``return_base_nodes`` also return ``base_nodes`` such that local node ``i``
    is base node ``base_nodes[i]`` for ``i < len(base_nodes)``.
    """
    density = _check_positive_int(density, "density")
    _check_element(element)
    base = global_mesh(1, element) if base is None else base
    _check_mesh_type(base)
    if type(base) is not ELEMENT_TYPES[element]:
        raise ValueError(f"base mesh is a {type(base).__name__} but element={element!r}")
    elements = _region_to_elements(region, base)
    patch, base_nodes = base.restrict(elements, return_mapping=True)
    patch_boundary = patch.boundary_facets()
    base_facets = facets_of_node_pairs(base, base_nodes[patch.facets[0, patch_boundary]],
                                       base_nodes[patch.facets[1, patch_boundary]])
    is_outer = base.f2t[1, base_facets] == -1
    tags = {name: f for name, f in (patch.boundaries or {}).items() if len(f)}
    tags["interface"] = patch_boundary[~is_outer].astype(np.int32)
    patch = type(patch)(patch.p, patch.t, _boundaries=tags, _subdomains=patch.subdomains)
    mesh = subdivided(patch, density)
    if boundaries:
        mesh = mesh.with_boundaries(boundaries)
    return (mesh, base_nodes) if return_base_nodes else mesh


def paper_local_mesh(i: int, element: str = "quad", corner: int = 3,
                     size: float = DEFAULT_PATCH_SIZE):
    """LMi: the corner patch of GM1 at the density of Table 2 (i = 1..9)."""
    density = local_density(i)
    base = global_mesh(1, element)
    return local_mesh(corner_region_elements(base, corner, size), density, element, base)


# ---------------------------------------------------------------- queries

def cut_edge_nodes(mesh, corner: int) -> np.ndarray:
    """Nodes on the cut edge ``cut<corner>``, ordered from its start to its end
    (counter-clockwise along the membrane boundary)."""
    corner = _check_corner(corner)
    name = f"cut{corner}"
    if mesh.boundaries is None or name not in mesh.boundaries:
        raise ValueError(f"mesh has no boundary named {name!r}; "
                         f"it has {sorted(mesh.boundaries or {})}")
    nodes = np.unique(mesh.facets[:, mesh.boundaries[name]])
    geometry = cut_edge_geometry(corner)
    return nodes[np.argsort((geometry.end - geometry.start) @ mesh.p[:, nodes])]


def pin_midpoint_node(mesh, corner: int) -> int:
    """The node at the middle of the cut edge of ``corner`` (where the cable attaches)."""
    nodes = cut_edge_nodes(mesh, corner)
    if len(nodes) % 2 == 0:
        raise ValueError(f"cut{corner} has an odd number of facets; no midpoint node")
    return int(nodes[len(nodes) // 2])


def element_angles(mesh) -> np.ndarray:
    """Interior angles in degrees, shape (nverts, nelements); above 180 means a
    non-convex element (orientation taken from each element's signed area)."""
    _check_mesh_type(mesh)
    x = mesh.p[:, mesh.t]                              # (2, nv, nel)
    nxt, prv = np.roll(x, -1, axis=1) - x, np.roll(x, 1, axis=1) - x
    area = 0.5 * np.sum(x[0] * np.roll(x[1], -1, axis=0) - np.roll(x[0], -1, axis=0) * x[1],
                        axis=0)
    cross = np.sign(area) * (nxt[0] * prv[1] - nxt[1] * prv[0])
    dot = np.sum(nxt * prv, axis=0)
    return np.degrees(np.arctan2(cross, dot)) % 360.0


def element_areas(mesh) -> np.ndarray:
    """Signed-free areas of the (straight-sided) elements."""
    _check_mesh_type(mesh)
    x = mesh.p[:, mesh.t]
    return 0.5 * np.abs(np.sum(x[0] * np.roll(x[1], -1, axis=0)
                               - np.roll(x[0], -1, axis=0) * x[1], axis=0))


def edge_aspect_ratios(mesh) -> np.ndarray:
    """Longest over shortest edge, per element."""
    _check_mesh_type(mesh)
    x = mesh.p[:, mesh.t]
    lengths = np.linalg.norm(np.roll(x, -1, axis=1) - x, axis=0)
    return lengths.max(axis=0) / lengths.min(axis=0)


# ---------------------------------------------------------------- I/O

def save_mesh(mesh, path) -> Path:
    """Write ``mesh`` with its named boundaries and subdomains through meshio.

    Tags are stored in skfem's cell-data encoding, read back by
    :func:`load_mesh` (and skfem's ``Mesh.load``), in any meshio format with
    cell data: ``.vtk``, ``.vtu``, ``.msh`` (binary Gmsh 2.2: meshio 5.3 writes
    unreadable ASCII cell data under NumPy 2, and cannot read back extra cell
    data next to physical line groups, so names are not written as groups).
    """
    import meshio
    from skfem.io.meshio import to_meshio

    _check_mesh_type(mesh)
    path = Path(path)
    mio = to_meshio(mesh)
    points = np.hstack((mesh.p.T, np.zeros((mesh.nvertices, 1))))
    cell_data = dict(mio.cell_data)
    if path.suffix == ".msh":
        zeros = [np.zeros(mesh.nelements, dtype=np.int32)]
        cell_data.update({"gmsh:physical": zeros, "gmsh:geometrical": zeros})
        meshio.write(path, meshio.Mesh(points, mio.cells, cell_data=cell_data),
                     file_format="gmsh22", binary=True)
    else:
        meshio.write(path, meshio.Mesh(points, mio.cells, cell_data=cell_data))
    return path


def load_mesh(path):
    """Read a quadrilateral or triangle mesh through meshio, with its named boundaries.

    Tags written by :func:`save_mesh` are decoded. Gmsh physical groups become
    named boundaries (dimension 1, matched to facets by their nodes; a group
    without a name is called ``physical<tag>``) and subdomains (dimension 2).
    Nodes used by no element are dropped."""
    import meshio
    from skfem.io.meshio import from_meshio

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"path {str(path)!r} does not exist")
    mio = meshio.read(path)
    cell_types = {block.type for block in mio.cells}
    if {"quad", "triangle"} <= cell_types:
        raise ValueError(f"{path}: mixed quadrilateral/triangle meshes are not supported")
    if not cell_types & {"quad", "triangle"}:
        raise ValueError(f"{path}: no quad or triangle cells (found {sorted(cell_types)})")
    cell_type = "quad" if "quad" in cell_types else "triangle"
    cells = mio.cells_dict[cell_type]
    used = np.unique(cells)
    renumber = -np.ones(len(mio.points), dtype=np.int64)
    renumber[used] = np.arange(len(used))
    skfem_data = {key: [np.concatenate([np.asarray(data) for data, block in zip(value, mio.cells)
                                        if block.type == cell_type])]
                  for key, value in mio.cell_data.items() if key.startswith("skfem:")}
    mesh = from_meshio(meshio.Mesh(mio.points[used], [(cell_type, renumber[cells])],
                                   cell_data=skfem_data))

    physical = mio.cell_data_dict.get("gmsh:physical", {})
    names = {(int(v[0]), int(v[1])): name for name, v in mio.field_data.items() if len(v) >= 2}
    boundaries = dict(mesh.boundaries or {})
    subdomains = dict(mesh.subdomains or {})
    if "line" in physical:
        lines = renumber[mio.cells_dict["line"]]
        for tag in np.unique(physical["line"][physical["line"] > 0]):
            name = names.get((int(tag), 1), f"physical{int(tag)}")
            chosen = lines[physical["line"] == tag]
            if np.any(chosen < 0):
                raise ValueError(f"{path}: physical line group {name!r} uses nodes "
                                 f"of no {cell_type} element")
            try:
                facets = facets_of_node_pairs(mesh, chosen[:, 0], chosen[:, 1])
            except ValueError as error:
                raise ValueError(f"{path}: physical line group {name!r}: {error}") from None
            boundaries[name] = np.unique(facets).astype(np.int32)
    if cell_type in physical:
        for tag in np.unique(physical[cell_type][physical[cell_type] > 0]):
            name = names.get((int(tag), 2), f"physical{int(tag)}")
            subdomains[name] = np.nonzero(physical[cell_type] == tag)[0].astype(np.int32)
    return type(mesh)(mesh.p, mesh.t, _boundaries=boundaries or None,
                      _subdomains=subdomains or None)


# ---------------------------------------------------------------- Tables 1-2

def mesh_table(element_types=("quad", "tri")) -> list:
    """Element and node counts of GM1..5 and LM1..9 beside the paper's Tables 1-2.

    Each row: ``mesh``, ``density``, ``paper_elements``, ``paper_beams`` and per
    element type ``<type>_elements``, ``<type>_nodes``; for quads also
    ``quad_rel_diff`` (relative to the paper) and ``pin_facets`` (facets on the
    pins, the paper's beam elements).
    """
    rows = []
    for k in GLOBAL_DENSITIES:
        rows.append({"mesh": f"GM{k}", "density": k,
                     "paper_elements": PAPER_GLOBAL_ELEMENTS[k],
                     "paper_beams": PAPER_GLOBAL_BEAMS[k],
                     "_build": lambda el, k=k: global_mesh(k, el)})
    for i, d in enumerate(LOCAL_DENSITIES, start=1):
        rows.append({"mesh": f"LM{i}", "density": d,
                     "paper_elements": PAPER_LOCAL_ELEMENTS[i],
                     "paper_beams": PAPER_LOCAL_BEAMS[i],
                     "_build": lambda el, i=i: paper_local_mesh(i, el)})
    for row in rows:
        build = row.pop("_build")
        for el in element_types:
            mesh = build(el)
            row[f"{el}_elements"] = int(mesh.nelements)
            row[f"{el}_nodes"] = int(mesh.nvertices)
            if el == "quad":
                paper = row["paper_elements"]
                row["quad_rel_diff"] = (mesh.nelements - paper) / paper
                row["pin_facets"] = int(sum(len(mesh.boundaries[n]) for n in mesh.boundaries
                                            if n.startswith("cut")))
    return rows


def mesh_table_markdown(rows) -> str:
    """The rows of :func:`mesh_table` as a markdown table."""
    has_tri = "tri_elements" in rows[0]
    head = ["mesh", "density", "paper elements", "quad elements", "rel. diff",
            "quad nodes"] + (["tri elements", "tri nodes"] if has_tri else []) + \
        ["paper beams", "pin facets"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["mesh"], str(r["density"]), f"{r['paper_elements']:,}",
                 f"{r['quad_elements']:,}", f"{100 * r['quad_rel_diff']:+.1f} %",
                 f"{r['quad_nodes']:,}"]
        if has_tri:
            cells += [f"{r['tri_elements']:,}", f"{r['tri_nodes']:,}"]
        cells += [str(r["paper_beams"]), str(r["pin_facets"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def mesh_table_json(rows) -> str:
    """The rows of :func:`mesh_table` as JSON text."""
    return json.dumps(rows, indent=2)
