"""Meshes: generic operations on 2-D scikit-fem meshes apart from the paper's cut square.

Read in this order:

* :mod:`~skwrinkle.meshes.operations`: triangulation, subdivision with the named
  boundaries carried over, facets of node pairs, chains of boundary facets, points in a
  polygon, the refined mesh of a region, element quality.
* :mod:`~skwrinkle.meshes.io`: save and load a mesh with its tags (meshio, Gmsh).
* :mod:`~skwrinkle.meshes.gmsh`: a user's Gmsh mesh with its named curves and points.
* :mod:`~skwrinkle.meshes.cut_square`: the corner-loaded square of Woo & Jenkins (2006),
  its numbered corners, the families GMk/CMk and LMi and Tables 1-2.

Every name is importable as ``skwrinkle.meshes.X``.
"""
from .cut_square import (CELLS_PER_SIDE, CORNERS, CUT_EDGE, DEFAULT_PATCH_SIZE, GLOBAL_DENSITIES,
                         LOCAL_DENSITIES, OUTER_BOUNDARIES, PAPER_GLOBAL_BEAMS,
                         PAPER_GLOBAL_ELEMENTS, PAPER_LOCAL_BEAMS, PAPER_LOCAL_ELEMENTS, SIDE,
                         CutEdge, check_corner, corner_point, corner_region_elements,
                         cut_edge_geometry, cut_edge_nodes, cut_square_mesh, global_mesh,
                         local_density, mesh_table, mesh_table_json, mesh_table_markdown,
                         outer_boundary_tests, paper_local_mesh, pin_midpoint_node, quadrant_of)
from .gmsh import GmshMesh, read_gmsh, write_gmsh
from .io import load_mesh, save_mesh
from .operations import (ELEMENT_TYPES, GEOMETRY_TOLERANCE, BoundaryChain, BoundaryTests,
                         boundary_chain, boundary_pieces, check_element, check_element_geometry, check_mesh_type,
                         check_positive_int, corner_cross_products, edge_aspect_ratios,
                         element_angles, element_areas, facets_of_node_pairs, folded_elements,
                         local_mesh, nearest_vertex, points_in_polygon, signed_areas,
                         subdivided, triangulated)

__all__ = ["CELLS_PER_SIDE", "CORNERS", "CUT_EDGE", "DEFAULT_PATCH_SIZE", "GLOBAL_DENSITIES",
           "LOCAL_DENSITIES", "OUTER_BOUNDARIES", "PAPER_GLOBAL_BEAMS", "PAPER_GLOBAL_ELEMENTS",
           "PAPER_LOCAL_BEAMS", "PAPER_LOCAL_ELEMENTS", "SIDE", "CutEdge", "check_corner",
           "corner_point", "corner_region_elements", "cut_edge_geometry", "cut_edge_nodes",
           "cut_square_mesh", "global_mesh", "local_density", "mesh_table", "mesh_table_json",
           "mesh_table_markdown", "outer_boundary_tests", "paper_local_mesh", "pin_midpoint_node",
           "quadrant_of", "load_mesh", "save_mesh", "ELEMENT_TYPES", "GEOMETRY_TOLERANCE",
           "BoundaryChain", "BoundaryTests", "boundary_chain", "boundary_pieces", "check_element",
           "check_element_geometry", "check_mesh_type", "check_positive_int",
           "corner_cross_products", "edge_aspect_ratios", "element_angles", "element_areas",
           "facets_of_node_pairs", "folded_elements", "local_mesh", "nearest_vertex",
           "points_in_polygon", "signed_areas", "subdivided", "triangulated",
           "GmshMesh", "read_gmsh", "write_gmsh"]

#: the names these helpers had before they were public
_check_corner = check_corner
_corner_point = corner_point
