"""The local regions of the paper's corner-loaded square (Woo & Jenkins 2006, Fig. 1b):
:func:`region_from_wrinkles`, the square patch at a corner that holds the corner's wrinkled
elements plus a margin, :func:`corner_patch`, a patch of a given side, and
:func:`corner_aa_line`, the paper's AA' across it, perpendicular to the corner's diagonal.
Each is a :class:`~skwrinkle.globallocal.region.LocalRegion` with its section, so the
procedure takes it as any other region.
"""
from __future__ import annotations

import numpy as np

from .. import meshes
from ..globallocal.region import LocalRegion
from ..membrane import ELEMENT_WRINKLED
from ..postprocess import Line

__all__ = ["region_from_wrinkles", "corner_patch", "corner_aa_line"]


def corner_aa_line(base, corner: int, size: float, n: int = 401) -> Line:
    """AA': across the middle of the patch of side ``size`` at ``corner`` of ``base``,
    perpendicular to the corner's diagonal, from the patch edge along x (A) to the one
    along y (A')."""
    cx, cy = meshes.corner_point(base, corner)
    sx = 1.0 if cx < base.p[0].mean() else -1.0
    sy = 1.0 if cy < base.p[1].mean() else -1.0
    return Line((cx + sx * size, cy), (cx, cy + sy * size), n)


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
    size = _corner_extent(base, corner, selected)
    return LocalRegion(base, elements, corner, size, section=corner_aa_line(base, corner, size))
