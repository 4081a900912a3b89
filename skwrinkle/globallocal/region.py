r"""Step 2 of the procedure: where the local model goes (paper §II, Fig. 1b; DESIGN.md §4.5).

:func:`wrinkled_regions` returns every connected wrinkled set of a global result (of any
membrane) grown by a margin, each with a section across its wrinkles
(:func:`wrinkle_section`); :func:`region_from_polygon` takes any polygon. A region is a
set of elements of the global mesh, so its interior boundary :math:`\Gamma` runs along
global mesh lines and the global nodes sit on it. (The paper's square's patches,
``region_from_wrinkles`` and ``corner_patch``, live in
:mod:`skwrinkle.problems.corner_region`; their names here are kept for old imports.)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from skfem import MeshQuad1

from .. import meshes
from ..elements import nearest_triangles
from ..membrane import ELEMENT_WRINKLED
from ..postprocess import Line


@dataclass(frozen=True)
class LocalRegion:
    """Elements of the global mesh ``base`` that make up the local region and
    ``section``, the line across it along which the wrinkles are measured (AA'); for a
    patch of the paper's square (:mod:`skwrinkle.problems.corner_region`) also its
    corner and side [mm] (as laid along mesh lines)."""

    base: object
    elements: np.ndarray
    corner: int | None = None
    size: float | None = None
    section: Line | None = None

    def __post_init__(self):
        if len(self.elements) == 0:
            raise ValueError("a local region needs at least one element of the global mesh")
        if self.section is not None and not isinstance(self.section, Line):
            raise TypeError(f"section must be a skwrinkle.postprocess.Line or None, got "
                            f"{type(self.section).__name__}")

    def contains(self, points) -> np.ndarray:
        """Whether each of ``points`` (2, n) [mm] lies in the region's elements."""
        return _in_elements(self.base, self.elements, np.asarray(points, dtype=float))

    def aa_line(self, n: int = 401) -> Line:
        """AA': the region's ``section`` if it has one; else, across the middle of a
        corner patch, perpendicular to the corner's diagonal, from the patch edge along
        x (A) to the one along y (A')."""
        if self.section is not None:
            return Line(self.section.start, self.section.end, n)
        if self.corner is None or self.size is None:
            raise ValueError("AA' is defined for corner patches; give a Line for a polygon "
                             "region (section=, or wrinkle_section(global_result, region))")
        from ..problems.corner_region import corner_aa_line   # a patch made by hand
        return corner_aa_line(self.base, self.corner, self.size, n)

    @property
    def has_section(self) -> bool:
        """Whether :meth:`aa_line` is defined: a section, or a corner patch's AA'."""
        return self.section is not None or (self.corner is not None and self.size is not None)


def region_from_polygon(base, polygon) -> LocalRegion:
    """The elements of ``base`` whose centroids lie inside ``polygon`` (n, 2) [mm]."""
    polygon = np.asarray(polygon, dtype=float)
    if polygon.ndim != 2 or polygon.shape[1] != 2 or polygon.shape[0] < 3:
        raise ValueError(f"polygon must be (n >= 3, 2) vertices in mm, got shape {polygon.shape}")
    lo, hi = base.p.min(axis=1), base.p.max(axis=1)
    if np.any(polygon.min(axis=0) > hi) or np.any(polygon.max(axis=0) < lo):
        raise ValueError("the polygon lies outside the membrane")
    inside = meshes.points_in_polygon(base.p[:, base.t].mean(axis=1), polygon)
    if not inside.any():
        raise ValueError("the polygon contains no element centroid of the global mesh")
    return LocalRegion(base, np.flatnonzero(inside))


# ---------------------------------------------------------------- every wrinkled region

def element_graph(mesh) -> sp.csr_matrix:
    """Adjacency of the elements of ``mesh`` that share a facet."""
    a, b = mesh.f2t[:, mesh.f2t[1] >= 0]
    n = mesh.nelements
    return sp.csr_matrix((np.ones(2 * a.size), (np.r_[a, b], np.r_[b, a])), shape=(n, n))


def _components(graph, mask) -> list:
    """The connected sets (element indices) of the masked elements."""
    index = np.flatnonzero(mask)
    if index.size == 0:
        return []
    _, label = connected_components(graph[index][:, index], directed=False)
    return [index[label == k] for k in range(label.max() + 1)]


def _grown(mesh, elements, margin: float) -> np.ndarray:
    """Mask of the elements every vertex of which lies within ``margin`` of a vertex of
    ``elements`` (so the set grows along mesh lines), with ``elements`` themselves."""
    tree = cKDTree(mesh.p[:, np.unique(mesh.t[:, elements])].T)
    distance, _ = tree.query(mesh.p.T)
    mask = np.all(distance[mesh.t] <= margin * (1 + 1e-12), axis=0)
    mask[elements] = True
    return mask


def _closed_up(mesh, graph, mask, keep_whole=()) -> np.ndarray:
    """``mask`` with its holes filled (sets of outside elements that touch no edge of
    the membrane), every facet set of ``keep_whole`` it touches taken whole (the
    elements along a pin), and its pinches removed (a vertex where it touches itself:
    the elements round that vertex added)."""
    mask = mask.copy()
    outer = mesh.boundary_facets()
    on_edge = np.zeros(mesh.nelements, bool)
    on_edge[mesh.f2t[0, outer]] = True
    for _ in range(20):
        before = mask.copy()
        for hole in _components(graph, ~mask):
            if not on_edge[hole].any():
                mask[hole] = True
        for facets in keep_whole:
            owners = mesh.f2t[0, np.asarray(facets)]
            if mask[owners].any():
                mask[owners] = True
        inner = mesh.f2t[1] >= 0
        a, b = mesh.f2t[0, inner], mesh.f2t[1, inner]
        cut = np.flatnonzero(inner)[mask[a] != mask[b]]
        vertices, counts = np.unique(mesh.facets[:, cut], return_counts=True)
        pinched = vertices[counts > 2]
        if pinched.size:
            mask[np.any(np.isin(mesh.t, pinched), axis=0)] = True
        if np.array_equal(mask, before):
            return mask
    return mask


def _in_elements(mesh, elements, points) -> np.ndarray:
    """Whether each of ``points`` (2, n) lies in one of ``elements`` of ``mesh``."""
    t = mesh.t[:, elements]
    if isinstance(mesh, MeshQuad1):
        t = np.hstack([t[[0, 1, 2]], t[[0, 2, 3]]])
    return nearest_triangles(mesh.p, t, points)[1] >= -1e-9


def wrinkle_section(membrane, elements, wrinkled=None, n: int = 401) -> Line:
    r"""A line across the wrinkles of a region (the generic AA'): through the centroid of
    its wrinkled elements (if that lies outside the region, as in a ring, through the
    wrinkled element nearest it), perpendicular to the mean tension (wrinkle) direction
    round that point, between the region's edges.

    The mean direction of the axial field :math:`\mathbf d = (\cos\theta, \sin\theta)`
    is that of the doubled angle, :math:`\bar\theta = \tfrac12\arg\sum_q w_q e^{2i\theta_q}`,
    weighted by area over the wrinkled points within half the wrinkled set's extent of
    the anchor."""
    mesh = membrane.mesh
    elements = np.asarray(elements)
    wrinkled = elements[membrane.element_class[elements] == ELEMENT_WRINKLED] \
        if wrinkled is None else np.asarray(wrinkled)
    if wrinkled.size == 0:
        raise ValueError("the region holds no wrinkled element: there is no wrinkle to "
                         "put a section across (give section=)")
    dx = membrane.basis.dx
    centres = mesh.p[:, mesh.t[:, wrinkled]].mean(axis=1)
    area = dx[wrinkled].sum(axis=1)
    centroid = (centres * area).sum(axis=1) / area.sum()
    anchor = centroid if _in_elements(mesh, elements, centroid[:, None])[0] else \
        centres[:, np.argmin(np.linalg.norm(centres - centroid[:, None], axis=0))]
    reach = np.linalg.norm(centres - anchor[:, None], axis=0)
    near = reach <= max(0.5 * reach.max(), np.sort(reach)[min(2, reach.size - 1)])
    d = membrane.direction[:, wrinkled[near]]
    weight = dx[wrinkled[near]]
    angle = np.arctan2(d[1], d[0])
    mean = 0.5 * np.arctan2((weight * np.sin(2 * angle)).sum(), (weight * np.cos(2 * angle)).sum())
    across = np.array([-np.sin(mean), np.cos(mean)])
    reach = float(np.linalg.norm(np.ptp(mesh.p[:, mesh.t[:, elements]].reshape(2, -1), axis=1)))
    t = np.linspace(-reach, reach, 4001)
    inside = _in_elements(mesh, elements, anchor[:, None] + across[:, None] * t)
    centre = np.argmin(np.abs(t))
    lo = centre - np.argmin(inside[centre::-1]) + 1 if not inside[centre::-1].all() else 0
    hi = centre + np.argmin(inside[centre:]) - 1 if not inside[centre:].all() else t.size - 1
    ends = [anchor + across * t[lo], anchor + across * t[hi]]
    ends.sort(key=lambda e: (round(e[0], 9), round(e[1], 9)))
    return Line(tuple(map(float, ends[0])), tuple(map(float, ends[1])), n)


def wrinkled_regions(global_result, margin: float | None = None, keep_whole=None) -> tuple:
    """Every wrinkled region of a global result, as :class:`LocalRegion` with its section.

    Each connected set of wrinkled elements (sharing facets) is grown by ``margin`` mm
    along mesh lines (default: a tenth of the smaller side of the membrane's bounding
    box); sets that then overlap make one region; a region's holes are filled, a pin it
    touches is taken whole (``keep_whole``: the facet sets of the pins, default those of
    the problem's pins) and a vertex where it would touch itself is filled round. The
    regions come largest wrinkled area first (then by the lower, then the left, centroid);
    each carries the section of :func:`wrinkle_section`.

    Parameters
    ----------
    global_result : GlobalResult
        A global analysis of any membrane (its membrane's element classes and mesh).
    margin : float, optional
        How far [mm] a region reaches past its wrinkled elements, >= 0.
    keep_whole : sequence of facet arrays, optional
        Facet sets a region takes whole if it touches them (default: the pins').

    Returns
    -------
    tuple of LocalRegion
        Empty if nothing wrinkles.
    """
    membrane = global_result.membrane
    mesh = membrane.mesh
    margin = 0.1 * float(np.min(np.ptp(mesh.p, axis=1))) if margin is None else margin
    if not (np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin = {margin!r} is not allowed: a length in mm, >= 0")
    if keep_whole is None:
        names = [pin.boundary for pin in getattr(global_result.problem, "pins", ())]
        keep_whole = [mesh.boundaries[name] for name in names if name in (mesh.boundaries or {})]
    graph = element_graph(mesh)
    wrinkled = membrane.element_class == ELEMENT_WRINKLED
    grown = np.zeros(mesh.nelements, bool)
    for component in _components(graph, wrinkled):
        grown |= _grown(mesh, component, margin)
    for _ in range(10):                             # closing up may join two regions
        closed = np.zeros(mesh.nelements, bool)
        for elements in _components(graph, grown):
            mask = np.zeros(mesh.nelements, bool)
            mask[elements] = True
            closed |= _closed_up(mesh, graph, mask, keep_whole)
        if np.array_equal(closed, grown):
            break
        grown = closed
    regions = []
    for elements in _components(graph, grown):
        inside = elements[wrinkled[elements]]
        area = float(membrane.basis.dx[inside].sum())
        centre = mesh.p[:, mesh.t[:, inside]].mean(axis=(1, 2))
        regions.append((-round(area, 9), round(centre[1], 9), round(centre[0], 9), elements,
                        inside))
    regions.sort(key=lambda r: r[:3])
    out = [LocalRegion(mesh, elements, section=wrinkle_section(membrane, elements, inside))
           for *_, elements, inside in regions]
    return tuple(out)


def chosen_regions(global_result, margin: float | None = None, wanted=None) -> tuple:
    """(index, region) of the wrinkled regions ``wanted`` (indices into
    :func:`wrinkled_regions`; None: every one), each checked to exist; a ValueError when
    nothing wrinkles."""
    regions = wrinkled_regions(global_result, margin)
    if not regions:
        raise ValueError("no wrinkled element in the global result: there is no wrinkled "
                         "region to put a local model on (give a region, e.g. "
                         "region_from_polygon)")
    wanted = range(len(regions)) if wanted is None else wanted
    missing = [i for i in wanted if i >= len(regions)]
    if missing:
        raise ValueError(f"region = {missing[0]} is not allowed: the global map has "
                         f"{len(regions)} wrinkled region(s), numbered 0 to {len(regions) - 1}")
    return tuple((i, regions[i]) for i in wanted)


#: names of the paper's square's patches, kept importable from here
_MOVED = ("region_from_wrinkles", "corner_patch")


def __getattr__(name):
    if name in _MOVED:
        from ..problems import corner_region
        return getattr(corner_region, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
