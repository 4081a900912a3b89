"""The paper's meshes: the cut-corner square, its families GMk/CMk and LMi (Woo & Jenkins
2006, Tables 1-2) and the numbered corners.

The square spans [0, 500]^2 mm; its four corners are cut at 45 degrees by 14 mm
edges that carry the steel pins. Corners are numbered counter-clockwise from
(0, 0). Every mesh carries named boundaries: ``bottom``, ``right``, ``top``,
``left`` (the straight edges), ``cut1``..``cut4`` (the cut edge at each corner)
and, on local meshes, ``interface`` (the interior boundary Gamma).

All families derive from one density-1 base mesh (element size about 7 mm, each
cut edge two facets with the pin midpoint as the node between them) by integer
subdivision (:func:`skwrinkle.meshes.operations.subdivided`): density k splits every
quadrilateral into k x k and every triangle into k^2. The families are therefore
nested, CMk is GM1 subdivided k times per edge, and a local mesh is a set of GM1
elements subdivided, so its interior boundary runs along GM1 mesh lines and contains
the GM1 nodes there.
"""
from __future__ import annotations

import json
from typing import NamedTuple, Optional

import numpy as np
from skfem import MeshQuad1

from .operations import (BoundaryTests, check_element, check_mesh_type, check_positive_int,
                         local_mesh, subdivided, triangulated)

SIDE = 500.0
CUT_EDGE = 14.0
CELLS_PER_SIDE = 72
DEFAULT_PATCH_SIZE = 175.0
#: the corners of the square, numbered counter-clockwise from (0, 0)
CORNERS = (1, 2, 3, 4)
OUTER_BOUNDARIES = ("bottom", "right", "top", "left", "cut1", "cut2", "cut3", "cut4")
GLOBAL_DENSITIES = (1, 2, 3, 4, 5)
LOCAL_DENSITIES = (1, 2, 3, 4, 5, 6, 8, 10, 12)
PAPER_GLOBAL_ELEMENTS = {1: 5092, 2: 20176, 3: 45252, 4: 80320, 5: 125380}
PAPER_GLOBAL_BEAMS = {1: 8, 2: 16, 3: 24, 4: 32, 5: 40}
PAPER_LOCAL_ELEMENTS = {1: 628, 2: 2462, 3: 5502, 4: 9748, 5: 15200,
                        6: 21858, 7: 38792, 8: 60550, 9: 87132}
PAPER_LOCAL_BEAMS = {1: 2, 2: 4, 3: 6, 4: 8, 5: 10, 6: 12, 7: 16, 8: 20, 9: 24}


# ---------------------------------------------------------------- numbered corners

def check_corner(corner) -> int:
    """``corner`` as an int if it is one of :data:`CORNERS` (1..4, counter-clockwise from
    (0, 0)), else a ValueError."""
    if isinstance(corner, (bool, np.bool_)) or corner not in CORNERS:
        raise ValueError(f"corner must be one of {CORNERS} (counter-clockwise from (0, 0)), "
                         f"got {corner!r}")
    return int(corner)


def corner_point(mesh, corner: int) -> tuple:
    """The corner ``corner`` (1..4, counter-clockwise from the lower left) of the bounding
    box of ``mesh``, (x, y) [mm]: where a corner patch and its AA' line are measured from."""
    lo, hi = mesh.p.min(axis=1), mesh.p.max(axis=1)
    return {1: (lo[0], lo[1]), 2: (hi[0], lo[1]), 3: (hi[0], hi[1]), 4: (lo[0], hi[1])}[corner]


def quadrant_of(points, side: float) -> np.ndarray:
    """Corner number 1..4 of the quadrant of the square [0, side]^2 containing each
    point (2, ...)."""
    right, upper = points[0] > 0.5 * side, points[1] > 0.5 * side
    return np.select([~right & ~upper, right & ~upper, right & upper], [1, 2, 3], 4)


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
    corner = check_corner(corner)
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
    n = check_positive_int(cells_per_side, "cells_per_side")
    check_element(element)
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


# ---------------------------------------------------------------- families

def global_mesh(k: int, element: str = "quad", boundaries: Optional[BoundaryTests] = None,
                *, cells_per_side: int = CELLS_PER_SIDE, side: float = SIDE,
                cut_edge: float = CUT_EDGE):
    """GMk / CMk: the whole membrane at density ``k`` (element size ~ 7/k mm).

    ``boundaries`` adds named facet sets, as in skfem's ``with_boundaries``: a
    dict of name -> predicate on facet midpoints (2, nfacets), outer boundary
    facets only.
    """
    k = check_positive_int(k, "k")
    check_element(element)
    mesh = subdivided(cut_square_mesh(cells_per_side, side, cut_edge, element), k)
    return mesh.with_boundaries(boundaries) if boundaries else mesh


def local_density(i: int) -> int:
    """Density of the paper's local mesh LMi, i = 1..9."""
    i = check_positive_int(i, "i")
    if i > len(LOCAL_DENSITIES):
        raise ValueError(f"i must be between 1 and {len(LOCAL_DENSITIES)} "
                         f"(LM1..LM{len(LOCAL_DENSITIES)}), got {i}")
    return LOCAL_DENSITIES[i - 1]


def corner_region_elements(mesh, corner: int = 3, size: float = DEFAULT_PATCH_SIZE):
    """Elements of ``mesh`` lying inside the square patch of side ``size`` mm at
    ``corner`` (all their vertices in it).

    Whole elements only, so the patch boundary runs along mesh lines and a
    triangulated mesh gives the same patch as its quadrilaterals. The default
    175 mm patch of GM1 has 624 quadrilaterals (25 x 25 cells less the corner),
    the paper's LM1 628.
    """
    check_mesh_type(mesh)
    corner = check_corner(corner)
    width = float(np.min(mesh.p.max(axis=1) - mesh.p.min(axis=1)))
    if isinstance(size, bool) or not isinstance(size, (int, float, np.number)) \
            or not (np.isfinite(size) and 0 < size <= width):
        raise ValueError(f"size must be a patch side in (0, {width:g}] mm "
                         f"(the membrane side), got {size!r}")
    cx, cy = corner_point(mesh, corner)
    tol = 1e-9 * width
    x = mesh.p[:, mesh.t]
    inside = np.all((np.abs(x[0] - cx) <= size + tol) & (np.abs(x[1] - cy) <= size + tol),
                    axis=0)
    elements = np.nonzero(inside)[0]
    if len(elements) == 0:
        raise ValueError(f"size={size!r} mm selects no element at corner {corner}; "
                         f"use a patch larger than the elements at the corner")
    return elements


def paper_local_mesh(i: int, element: str = "quad", corner: int = 3,
                     size: float = DEFAULT_PATCH_SIZE):
    """LMi: the corner patch of GM1 at the density of Table 2 (i = 1..9)."""
    density = local_density(i)
    base = global_mesh(1, element)
    return local_mesh(corner_region_elements(base, corner, size), density, element, base)


# ---------------------------------------------------------------- pins

def cut_edge_nodes(mesh, corner: int) -> np.ndarray:
    """Nodes on the cut edge ``cut<corner>``, ordered from its start to its end
    (counter-clockwise along the membrane boundary)."""
    corner = check_corner(corner)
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
