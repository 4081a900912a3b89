r"""Step 2 of the procedure: where the local model goes (paper §II, Fig. 1b; DESIGN.md §4.5).

:func:`region_from_wrinkles` picks a square patch at a corner that holds the corner's
wrinkled elements plus a margin; :func:`corner_patch` lays a patch of a given side;
:func:`region_from_polygon` takes any polygon. A region is a set of elements of the global
mesh, so its interior boundary :math:`\Gamma` runs along global mesh lines and the global
nodes sit on it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import meshes
from ..membrane import ELEMENT_WRINKLED
from ..postprocess import Line


@dataclass(frozen=True)
class LocalRegion:
    """Elements of the global mesh ``base`` that make up the local region; for a
    corner patch also the corner and the patch side [mm] (as laid along mesh lines)."""

    base: object
    elements: np.ndarray
    corner: int | None = None
    size: float | None = None

    def __post_init__(self):
        if len(self.elements) == 0:
            raise ValueError("a local region needs at least one element of the global mesh")

    def aa_line(self, n: int = 401) -> Line:
        """AA': across the middle of a corner patch, perpendicular to the corner's
        diagonal, from the patch edge along x (A) to the one along y (A')."""
        if self.corner is None or self.size is None:
            raise ValueError("AA' is defined for corner patches; give a Line for a polygon region")
        cx, cy = meshes.corner_point(self.base, self.corner)
        sx = 1.0 if cx < self.base.p[0].mean() else -1.0
        sy = 1.0 if cy < self.base.p[1].mean() else -1.0
        return Line((cx + sx * self.size, cy), (cx, cy + sy * self.size), n)


def _corner_extent(base, corner, element_mask):
    """Largest distance along x or y from the corner of the vertices of masked elements."""
    cx, cy = meshes.corner_point(base, corner)
    x = base.p[:, base.t[:, element_mask]]
    return float(np.max(np.maximum(np.abs(x[0] - cx), np.abs(x[1] - cy)))) if x.size else 0.0


def region_from_wrinkles(global_result, corner: int = 3, margin: float | None = None,
                         size: float | None = None) -> LocalRegion:
    """The square patch at ``corner`` holding every wrinkled element of its quadrant,
    grown by ``margin`` mm (default: a tenth of the membrane side, 50 mm for the
    paper's), or of side ``size`` if given, along global mesh lines."""
    membrane = global_result.membrane
    base = membrane.mesh
    corner = meshes.check_corner(corner)
    side = float(np.min(np.ptp(base.p, axis=1)))
    margin = 0.1 * side if margin is None else margin
    if not (np.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin = {margin!r} is not allowed: a length in mm, >= 0")
    centre = base.p[:, base.t].mean(axis=1)
    in_quadrant = meshes.quadrant_of(centre, side) == corner
    wrinkled = (membrane.element_class == ELEMENT_WRINKLED) & in_quadrant
    if size is None:
        if not wrinkled.any():
            raise ValueError(f"no wrinkled element near corner {corner}: the global analysis "
                             "predicts no wrinkles there (choose another corner or give size=)")
        size = _corner_extent(base, corner, wrinkled) + margin
    if not 0 < size <= 0.5 * side:
        raise ValueError(f"the patch side {size:g} mm is outside the membrane's quadrant "
                         f"(0, {0.5 * side:g}] mm: reduce margin or size")
    return corner_patch(base, corner, size)


def corner_patch(base, corner: int = 3, size: float = meshes.DEFAULT_PATCH_SIZE) -> LocalRegion:
    """The square patch of side at most ``size`` mm at ``corner``, laid along the mesh
    lines of ``base`` (its recorded size is the side it actually has)."""
    elements = meshes.corner_region_elements(base, corner, size)
    selected = np.zeros(base.nelements, bool)
    selected[elements] = True
    return LocalRegion(base, elements, corner, _corner_extent(base, corner, selected))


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
