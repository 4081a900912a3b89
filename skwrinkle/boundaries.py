"""The local region and its boundary conditions: now steps 2 and 3 of
:mod:`skwrinkle.globallocal` (:mod:`~skwrinkle.globallocal.region`,
:mod:`~skwrinkle.globallocal.boundary`); this module keeps the old import path."""
from .globallocal.boundary import (LBCS, TRANSFERS, LocalBoundary, boundary_displacements,
                                   local_boundary, w_supports)
from .globallocal.region import LocalRegion, corner_patch, region_from_polygon, region_from_wrinkles

__all__ = ["LBCS", "TRANSFERS", "LocalRegion", "region_from_wrinkles", "corner_patch",
           "region_from_polygon", "LocalBoundary", "local_boundary", "w_supports",
           "boundary_displacements"]
