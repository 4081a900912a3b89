"""Generic operations on 2-D scikit-fem meshes (quadrilaterals ``MeshQuad1`` and triangles
``MeshTri1``): nothing here knows the paper's membrane.

* :func:`triangulated` splits quadrilaterals into triangles, :func:`subdivided` refines
  every element m x m; both carry the named boundaries and subdomains over.
* :func:`facets_of_node_pairs` finds facets by their end nodes; :func:`boundary_chain`
  sorts the facets of a named boundary into a path.
* :func:`nearest_vertex`, :func:`points_in_polygon` and :func:`local_mesh` find points and
  select and refine a region of a base mesh, its interior boundary tagged ``interface``.
* :func:`element_angles`, :func:`element_areas`, :func:`edge_aspect_ratios` measure
  element quality; :func:`check_element_geometry` refuses collapsed and tangled elements.

Node and element numbering of ``subdivided(mesh, m)``: the first ``mesh.nvertices``
nodes are the parent's nodes (same order); sub-element ``j`` of parent element
``e`` has index ``e * m**d + j`` (d = 2). ``triangulated`` maps quad ``e`` to
triangles ``2e`` and ``2e + 1``.
"""
from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral
from typing import Callable, Dict, Optional

import numpy as np
from skfem import MeshQuad1, MeshTri1
from skfem.generic_utils import OrientedBoundary

ELEMENT_TYPES = {"quad": MeshQuad1, "tri": MeshTri1}
#: relative tolerance of the geometric checks along a chain of vertices (to its length)
GEOMETRY_TOLERANCE = 1e-8
#: an element whose area is below this fraction of the mean element area is collapsed
ZERO_AREA = 1e-12
#: elements a geometry error lists by number and position before it says "..."
LISTED_ELEMENTS = 5

BoundaryTests = Dict[str, Callable[[np.ndarray], np.ndarray]]


# ---------------------------------------------------------------- validation

def check_positive_int(value, name: str) -> int:
    """``value`` as an int if it is a positive integer, else a ValueError naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, Integral) or value < 1:
        raise ValueError(f"{name} must be a positive integer (1, 2, 3, ...), got {value!r}")
    return int(value)


def check_element(element: str):
    """The mesh class of an element name (``"quad"`` or ``"tri"``), else a ValueError."""
    if element not in ELEMENT_TYPES:
        raise ValueError(f"element must be one of {sorted(ELEMENT_TYPES)}, got {element!r}")
    return ELEMENT_TYPES[element]


def check_mesh_type(mesh):
    """A TypeError unless ``mesh`` is a ``MeshQuad1`` or a ``MeshTri1``."""
    if type(mesh) not in (MeshQuad1, MeshTri1):
        raise TypeError(f"mesh must be a MeshQuad1 or MeshTri1, got {type(mesh).__name__}")


# ---------------------------------------------------------------- triangulation

def triangulated(mesh: MeshQuad1) -> MeshTri1:
    """Split every quadrilateral into two triangles, keeping nodes and tags.

    The diagonal giving the larger smallest angle is used; on ties (squares) the
    one across the diagonal through the nearest corner of the bounding box (parallel
    to a cut edge there), which keeps the triangulation symmetric. Quad ``e``
    becomes triangles ``2e`` and ``2e + 1``.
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
    check_mesh_type(mesh)
    m = check_positive_int(m, "m")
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


# ---------------------------------------------------------------- chains and regions

@dataclass(frozen=True)
class BoundaryChain:
    """Mesh vertices along a named boundary in their order along it, and the facets
    between them: ``facets[i]`` joins ``vertices[i]`` and ``vertices[i + 1]``."""

    vertices: np.ndarray   # (n,)
    facets: np.ndarray     # (n - 1,), or (n,) for a closed loop
    points: np.ndarray     # (2, n) reference coordinates of the vertices
    closed: bool = False   # a loop: facets[-1] joins vertices[-1] and vertices[0]


def boundary_chain(mesh, name: str, start=None) -> BoundaryChain:
    """The vertices of the boundary ``name`` of a 2-D skfem mesh, sorted along it.

    The facets of ``mesh.boundaries[name]`` must form one open path. The chain starts at
    the end nearest to the point ``start`` if given, else at the end with the smaller x
    (the smaller y if the ends share x)."""
    boundaries = mesh.boundaries or {}
    if name not in boundaries:
        raise ValueError(f"name = {name!r} is not a named boundary of the mesh; "
                         f"known: {sorted(boundaries)}")
    if mesh.p.shape[0] != 2:
        raise ValueError(f"mesh must be 2-D, got a {mesh.p.shape[0]}-D mesh")
    facets = np.asarray(boundaries[name], dtype=np.int64)
    if facets.size == 0:
        raise ValueError(f"boundary {name!r} has no facets")
    ends = mesh.facets[:, facets]
    vertices, counts = np.unique(ends, return_counts=True)
    if np.any(counts > 2):
        raise ValueError(f"boundary {name!r} branches at vertices "
                         f"{vertices[counts > 2].tolist()}: a chain must be one open path")
    tips = vertices[counts == 1]
    if tips.size != 2:
        raise ValueError(f"boundary {name!r} is closed or in several pieces "
                         f"({tips.size} loose ends): a chain must be one open path")
    a, b = mesh.p[:, tips[0]], mesh.p[:, tips[1]]
    if start is not None:
        start = np.asarray(start, dtype=float)
        first = tips[0] if np.linalg.norm(a - start) <= np.linalg.norm(b - start) else tips[1]
    else:
        same_x = abs(a[0] - b[0]) <= GEOMETRY_TOLERANCE * np.linalg.norm(a - b)
        key = 1 if same_x else 0
        first = tips[0] if a[key] <= b[key] else tips[1]

    incident = {}
    for k, (i, j) in enumerate(ends.T):
        incident.setdefault(i, []).append(k)
        incident.setdefault(j, []).append(k)
    order, facet_order, used = [first], [], np.zeros(facets.size, bool)
    current = first
    while True:
        nxt = [k for k in incident[current] if not used[k]]
        if not nxt:
            break
        k = nxt[0]
        used[k] = True
        facet_order.append(k)
        current = ends[1, k] if ends[0, k] == current else ends[0, k]
        order.append(current)
    if not used.all():
        raise ValueError(f"boundary {name!r} is in several pieces: a chain must be one open path")
    order = np.array(order)
    return BoundaryChain(order, facets[np.array(facet_order)], mesh.p[:, order])


def boundary_pieces(mesh, name: str, start=None) -> tuple:
    """The facets of the boundary ``name`` as connected pieces, each a
    :class:`BoundaryChain`: an open path (from the end nearest ``start``, else from the
    end with the smaller x, then y) or a closed loop (from its vertex nearest ``start``,
    else its vertex of smallest x, then y, running counter-clockwise). The pieces are
    sorted by their first vertex (nearest to ``start`` first if given). A vertex where
    the boundary branches (a region touching itself at a corner) is refused."""
    facets = np.asarray((mesh.boundaries or {}).get(name, []), dtype=np.int64)
    ends = mesh.facets[:, facets]
    vertices, counts = np.unique(ends, return_counts=True)
    if np.any(counts > 2):
        raise ValueError(f"boundary {name!r} branches at vertices "
                         f"{vertices[counts > 2].tolist()}: the region touches itself at a "
                         "vertex (add the elements round it)")
    if np.count_nonzero(counts == 1) <= 2:
        try:                                            # one open path: boundary_chain's
            return (boundary_chain(mesh, name, start),)
        except ValueError as error:
            if "several pieces" not in str(error):
                raise
    incident = {}
    for k, (i, j) in enumerate(ends.T):
        incident.setdefault(int(i), []).append(k)
        incident.setdefault(int(j), []).append(k)
    used = np.zeros(facets.size, bool)
    tips = set(vertices[counts == 1].tolist())
    point = None if start is None else np.asarray(start, dtype=float)

    def walk(first):
        order, facet_order, current = [first], [], first
        while True:
            nxt = [k for k in incident[current] if not used[k]]
            if not nxt:
                return order, facet_order
            k = nxt[0]
            used[k] = True
            facet_order.append(k)
            current = int(ends[1, k] if ends[0, k] == current else ends[0, k])
            if current == first:
                return order, facet_order
            order.append(current)

    def first_of(candidates):
        candidates = np.asarray(sorted(candidates))
        xy = mesh.p[:, candidates]
        if point is not None:
            return int(candidates[np.argmin(np.linalg.norm(xy - point[:, None], axis=0))])
        return int(candidates[np.lexsort((xy[1], xy[0]))[0]])

    pieces = []
    while not used.all():
        open_tips = [v for v in tips if any(not used[k] for k in incident[v])]
        if open_tips:
            order, facet_order = walk(first_of(open_tips))
            pieces.append(BoundaryChain(np.array(order), facets[np.array(facet_order)],
                                        mesh.p[:, order]))
            continue
        loose = np.unique(ends[:, ~used])
        first = first_of(loose.tolist())
        order, facet_order = walk(first)
        xy = mesh.p[:, order]
        area = 0.5 * np.sum(xy[0] * np.roll(xy[1], -1) - np.roll(xy[0], -1) * xy[1])
        order, facet_order = np.array(order), facets[np.array(facet_order)]
        if area < 0:                                    # counter-clockwise
            order = np.concatenate([order[:1], order[:0:-1]])
            facet_order = facet_order[::-1]
        pieces.append(BoundaryChain(order, facet_order, mesh.p[:, order], closed=True))
    key = (lambda c: np.linalg.norm(c.points[:, 0] - point)) if point is not None else \
        (lambda c: (c.points[0, 0], c.points[1, 0]))
    return tuple(sorted(pieces, key=key))


def nearest_vertex(mesh, point) -> int:
    """Index of the vertex of ``mesh`` nearest to ``point`` (x, y)."""
    return int(np.argmin(np.sum((mesh.p - np.asarray(point, float)[:, None])**2, axis=0)))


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
    """A local mesh: the base elements of ``region`` subdivided ``density`` times.

    ``region`` is element indices or a mask of ``base`` (default GM1, the paper's
    ``global_mesh(1, element)``), or a polygon (n, 2) in mm containing the
    element centroids. Facets on the membrane's outer boundary keep their names
    (``top``, ``cut3``, ...; names with no facet inside are dropped); the other
    boundary facets are tagged ``interface`` (Gamma). ``boundaries`` adds named
    facet sets by predicates on facet midpoints.

    The base nodes of the region come first, in base order: with
    ``return_base_nodes`` also return ``base_nodes`` such that local node ``i``
    is base node ``base_nodes[i]`` for ``i < len(base_nodes)``.
    """
    density = check_positive_int(density, "density")
    check_element(element)
    if base is None:
        from .cut_square import global_mesh
        base = global_mesh(1, element)
    check_mesh_type(base)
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


# ---------------------------------------------------------------- element quality

def signed_areas(mesh) -> np.ndarray:
    """Areas of the (straight-sided) elements, positive where the nodes run
    anticlockwise (the shoelace formula)."""
    x = mesh.p[:2, mesh.t]
    return 0.5 * np.sum(x[0] * np.roll(x[1], -1, axis=0) - np.roll(x[0], -1, axis=0) * x[1],
                        axis=0)


def corner_cross_products(mesh) -> np.ndarray:
    """(next - corner) x (previous - corner) at every corner of every element, shape
    (nverts, nelements): twice the signed area of a triangle at each of its corners, and
    for a bilinear quadrilateral a positive multiple of its Jacobian determinant there
    (which is linear along each edge, so positive at the four corners means positive
    everywhere: the map is one to one)."""
    x = mesh.p[:2, mesh.t]                             # (2, nv, nel)
    nxt, prv = np.roll(x, -1, axis=1) - x, np.roll(x, 1, axis=1) - x
    return nxt[0] * prv[1] - nxt[1] * prv[0]


def element_angles(mesh) -> np.ndarray:
    """Interior angles in degrees, shape (nverts, nelements); above 180 means a
    non-convex element (orientation taken from each element's signed area)."""
    check_mesh_type(mesh)
    x = mesh.p[:, mesh.t]                              # (2, nv, nel)
    nxt, prv = np.roll(x, -1, axis=1) - x, np.roll(x, 1, axis=1) - x
    cross = np.sign(signed_areas(mesh)) * corner_cross_products(mesh)
    dot = np.sum(nxt * prv, axis=0)
    return np.degrees(np.arctan2(cross, dot)) % 360.0


def element_areas(mesh) -> np.ndarray:
    """Signed-free areas of the (straight-sided) elements."""
    check_mesh_type(mesh)
    return np.abs(signed_areas(mesh))


def edge_aspect_ratios(mesh) -> np.ndarray:
    """Longest over shortest edge, per element."""
    check_mesh_type(mesh)
    x = mesh.p[:, mesh.t]
    lengths = np.linalg.norm(np.roll(x, -1, axis=1) - x, axis=0)
    return lengths.max(axis=0) / lengths.min(axis=0)


def _listed(mesh, elements: np.ndarray) -> str:
    """'elements 3 at (1, 2), 7 at (4, 5), ...': the first few by number and centroid."""
    centres = mesh.p[:2, mesh.t[:, elements[:LISTED_ELEMENTS]]].mean(axis=1)
    shown = ", ".join(f"{e} at ({cx:.4g}, {cy:.4g})"
                      for e, cx, cy in zip(elements, centres[0], centres[1]))
    return f"elements {shown}{', ...' if elements.size > LISTED_ELEMENTS else ''}"


def folded_elements(mesh) -> np.ndarray:
    """Elements that are inverted or folded, sorted: a quadrilateral whose Jacobian
    determinant changes sign at its corners (its nodes cross, or it is not convex, so its
    map is not one to one), and both elements of an interior facet whose centroids lie on
    the same side of it (one lies over the other). Node order does not count: scikit-fem
    sorts the nodes of triangles, so their orientation is arbitrary."""
    cross = corner_cross_products(mesh)
    scale = np.abs(cross).max(axis=0)
    mixed = (np.any(cross < -GEOMETRY_TOLERANCE * scale, axis=0)
             & np.any(cross > GEOMETRY_TOLERANCE * scale, axis=0))
    interior = np.flatnonzero(mesh.f2t[1] >= 0)
    a, b = (mesh.p[:2, mesh.facets[k, interior]] for k in range(2))
    along = b - a
    sides = []
    for k in range(2):
        centre = mesh.p[:2, mesh.t[:, mesh.f2t[k, interior]]].mean(axis=1) - a
        sides.append(along[0] * centre[1] - along[1] * centre[0])
    same_side = interior[sides[0] * sides[1] > 0]
    overlapping = np.concatenate([mesh.f2t[0, same_side], mesh.f2t[1, same_side]])
    return np.union1d(np.flatnonzero(mixed), overlapping)


def check_element_geometry(mesh) -> None:
    """A ValueError naming how many elements are collapsed (zero area) or inverted or
    folded (:func:`folded_elements`), and where; nothing for a sound mesh. Either kind
    makes the integrals wrong without any solver noticing: a tangled mesh converges to a
    wrong, asymmetric answer, a collapsed element gives a singular tangent."""
    area = np.abs(signed_areas(mesh))
    collapsed = np.flatnonzero(area <= ZERO_AREA * area.mean())
    if collapsed.size:
        raise ValueError(f"the mesh has {collapsed.size} element(s) of zero area "
                         f"({_listed(mesh, collapsed)}): remove the collapsed elements "
                         "(coincident or collinear nodes)")
    folded = folded_elements(mesh)
    if folded.size:
        raise ValueError(f"the mesh has {folded.size} inverted or folded element(s) (their "
                         f"nodes cross, the Jacobian determinant changes sign; "
                         f"{_listed(mesh, folded)}): untangle the mesh")
