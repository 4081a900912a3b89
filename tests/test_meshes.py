"""Meshes of the cut-corner square: counts against Woo & Jenkins Tables 1-2,
geometry, tags, element quality, subdivision, local meshes and file I/O."""
import numpy as np
import pytest
from skfem import (Basis, ElementQuad1, ElementTriP1, FacetBasis, Functional, Mesh,
                   MeshQuad1, MeshTet1, MeshTri1)

from skwrinkle import meshes

SIDE, LEG = 500.0, 14.0 / np.sqrt(2.0)
AREA = SIDE**2 - 4 * 49.0
H = SIDE / 72
OUTER = ("bottom", "right", "top", "left", "cut1", "cut2", "cut3", "cut4")
PAPER_TABLE_1 = {1: 5092, 2: 20176, 3: 45252, 4: 80320, 5: 125380}
PAPER_TABLE_2 = {1: 628, 2: 2462, 3: 5502, 4: 9748, 5: 15200, 6: 21858,
                 7: 38792, 8: 60550, 9: 87132}
ELEMENT = {"quad": ElementQuad1, "tri": ElementTriP1}


@pytest.fixture(scope="module")
def base():
    return {el: meshes.global_mesh(1, el) for el in ("quad", "tri")}


def area(mesh):
    element = ELEMENT["quad" if isinstance(mesh, MeshQuad1) else "tri"]
    return Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(Basis(mesh, element(), intorder=2))


def midpoints(mesh, facets):
    return mesh.p[:, mesh.facets[:, facets]].mean(axis=1)


def on_outer_edge(name, x, tol=1e-9):
    return {"bottom": np.abs(x[1]) < tol, "right": np.abs(x[0] - SIDE) < tol,
            "top": np.abs(x[1] - SIDE) < tol, "left": np.abs(x[0]) < tol,
            "cut1": np.abs(x[0] + x[1] - LEG) < tol,
            "cut2": np.abs(SIDE - x[0] + x[1] - LEG) < tol,
            "cut3": np.abs(2 * SIDE - x[0] - x[1] - LEG) < tol,
            "cut4": np.abs(x[0] + SIDE - x[1] - LEG) < tol}[name]


def node_set(points, decimals=7):
    return set(map(tuple, np.round(points.T, decimals)))


# ------------------------------------------------------------------ counts

def test_quad_counts_match_tables_1_and_2_within_ten_percent():
    rows = {r["mesh"]: r for r in meshes.mesh_table(("quad",))}
    for k, paper in PAPER_TABLE_1.items():
        n = rows[f"GM{k}"]["quad_elements"]
        assert abs(n - paper) / paper < 0.10, (k, n, paper)
        assert rows[f"GM{k}"]["pin_facets"] == 8 * k        # Table 1 beams: 8, 16, ..., 40
    for i, paper in PAPER_TABLE_2.items():
        n = rows[f"LM{i}"]["quad_elements"]
        assert abs(n - paper) / paper < 0.10, (i, n, paper)
        assert rows[f"LM{i}"]["pin_facets"] == 2 * meshes.LOCAL_DENSITIES[i - 1]
    # 72 x 72 cells, each 2 x 2 corner block replaced by 3 quads; 25 x 25 cells less one
    assert rows["GM1"]["quad_elements"] == 72**2 - 4
    assert rows["LM1"]["quad_elements"] == 25**2 - 1
    assert rows["GM5"]["quad_elements"] == 25 * (72**2 - 4)
    md = meshes.mesh_table_markdown(list(rows.values()))
    assert "| GM5 | 5 | 125,380 | 129,500 |" in md


def test_built_meshes_have_the_tabulated_counts(base):
    assert base["quad"].nelements == 5180 and base["tri"].nelements == 2 * 5180
    lm2 = meshes.paper_local_mesh(2)
    assert lm2.nelements == 4 * 624
    assert meshes.local_density(9) == 12
    assert meshes.LOCAL_DENSITIES == (1, 2, 3, 4, 5, 6, 8, 10, 12)


def test_default_patch_reproduces_lm1(base):
    n = len(meshes.corner_region_elements(base["quad"], 3))
    assert abs(n - 628) / 628 < 0.10
    assert len(meshes.corner_region_elements(base["tri"], 3)) == 2 * n
    for corner in (1, 2, 4):
        assert len(meshes.corner_region_elements(base["quad"], corner)) == n


# ------------------------------------------------------------------ geometry and tags

@pytest.mark.parametrize("element", ["quad", "tri"])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_area_and_every_boundary_facet_tagged_once(element, k):
    mesh = meshes.global_mesh(k, element)
    assert abs(area(mesh) - AREA) / AREA < 1e-9
    count = np.zeros(mesh.nfacets, dtype=int)
    for name in OUTER:
        facets = mesh.boundaries[name]
        count[facets] += 1
        assert np.all(on_outer_edge(name, midpoints(mesh, facets))), name
    boundary = np.zeros(mesh.nfacets, dtype=bool)
    boundary[mesh.boundary_facets()] = True
    assert np.all(count[boundary] == 1)
    assert np.all(count[~boundary] == 0)
    assert len(mesh.boundaries["bottom"]) == 70 * k


@pytest.mark.parametrize("element", ["quad", "tri"])
@pytest.mark.parametrize("k", [1, 2, 4])
def test_cut_edges_are_straight_45_degree_14mm_with_2k_facets(element, k):
    mesh = meshes.global_mesh(k, element)
    corners = {1: (0, 0), 2: (SIDE, 0), 3: (SIDE, SIDE), 4: (0, SIDE)}
    for corner, (cx, cy) in corners.items():
        facets = mesh.boundaries[f"cut{corner}"]
        assert len(facets) == 2 * k
        ends = mesh.p[:, mesh.facets[:, facets]]          # (2, 2, nf)
        vectors = ends[:, 1] - ends[:, 0]
        lengths = np.linalg.norm(vectors, axis=0)
        assert abs(lengths.sum() - 14.0) < 1e-10
        assert np.allclose(lengths, 7.0 / k, rtol=1e-10)
        assert np.allclose(np.abs(vectors[0]), np.abs(vectors[1]), atol=1e-10)   # 45 degrees
        nodes = meshes.cut_edge_nodes(mesh, corner)
        x = mesh.p[:, nodes]
        assert np.all(np.abs(np.abs(x[0] - cx) + np.abs(x[1] - cy) - LEG) < 1e-10)
        assert np.allclose(np.linalg.norm(np.diff(x, axis=1), axis=0), 7.0 / k)  # ordered
        assert np.allclose(x[:, 0], meshes.cut_edge_geometry(corner).start)
        mid = meshes.cut_edge_geometry(corner).midpoint
        node = meshes.pin_midpoint_node(mesh, corner)
        assert np.linalg.norm(mesh.p[:, node] - mid) < 1e-10
        assert np.allclose(mid, (abs(cx - LEG / 2), abs(cy - LEG / 2)))


def test_cut_edge_geometry_points_outward():
    for corner in meshes.CORNERS:
        g = meshes.cut_edge_geometry(corner)
        assert np.isclose(np.linalg.norm(g.start - g.end), 14.0)
        assert np.allclose(g.midpoint, (g.start + g.end) / 2)
        centre = np.array([SIDE / 2, SIDE / 2])
        assert np.dot(g.outward_normal, g.midpoint - centre) > 0
        assert np.isclose(np.dot(g.outward_normal, g.end - g.start), 0)
        along, inward = g.end - g.start, centre - g.start
        assert along[0] * inward[1] - along[1] * inward[0] > 0     # membrane on the left
        assert np.allclose(g.start, {1: (0, LEG), 2: (SIDE - LEG, 0), 3: (SIDE, SIDE - LEG),
                                     4: (LEG, SIDE)}[corner])


def test_mesh_is_symmetric_under_quarter_turn(base):
    p = base["quad"].p
    rotated = np.array([SIDE - p[1], p[0]])
    assert node_set(rotated) == node_set(p)
    q = base["tri"]
    tri_mid = q.p[:, q.facets].mean(axis=1)
    assert node_set(np.array([SIDE - tri_mid[1], tri_mid[0]])) == node_set(tri_mid)


# ------------------------------------------------------------------ quality

@pytest.mark.parametrize("mesh_factory", [
    lambda: meshes.global_mesh(1), lambda: meshes.global_mesh(3),
    lambda: meshes.paper_local_mesh(4)])
def test_quads_have_positive_jacobians_and_good_shape(mesh_factory):
    mesh = mesh_factory()
    basis = Basis(mesh, ElementQuad1(), intorder=4)
    det = basis.mapping.detDF(basis.X)
    assert det.min() > 0
    assert det.min() / det.max() > 0.05
    angles = meshes.element_angles(mesh)
    assert angles.max() <= 135.0 + 1e-9 and angles.min() > 45.0
    assert np.allclose(angles.sum(axis=0), 360.0)
    assert meshes.edge_aspect_ratios(mesh).max() < 3.0


def test_triangles_are_not_degenerate(base):
    angles = meshes.element_angles(base["tri"])
    assert angles.min() > 25.0 and angles.max() <= 90.0 + 1e-9
    assert np.allclose(angles.sum(axis=0), 180.0)


def test_triangle_diagonals_run_parallel_to_the_nearest_cut(base):
    tri = base["tri"]
    x = midpoints(tri, np.arange(tri.nfacets))
    d = np.diff(tri.p[:, tri.facets], axis=1)[:, 0]
    away_from_corners = np.minimum(x, SIDE - x).max(axis=0) > 3 * H
    diagonal = (np.abs(d[0]) > 1e-9) & (np.abs(d[1]) > 1e-9) & away_from_corners
    west, south = x[0] < SIDE / 2, x[1] < SIDE / 2
    slope = d[1, diagonal] / d[0, diagonal]
    assert np.allclose(slope, np.where(west == south, -1.0, 1.0)[diagonal])
    assert diagonal.sum() == 72**2 - 4 * 4 - 4 * 5     # all squares but 5 per corner


def test_element_angles_detect_a_non_convex_quad():
    dart = MeshQuad1(np.array([[0.0, 2.0, 0.5, 0.0], [0.0, 0.0, 0.5, 2.0]]),
                     np.array([[0], [1], [2], [3]]))
    assert meshes.element_angles(dart).max() > 180.0


# ------------------------------------------------------------------ subdivision

@pytest.mark.parametrize("element", ["quad", "tri"])
@pytest.mark.parametrize("m", [2, 3])
def test_subdivision_is_conforming_and_nested(base, element, m):
    coarse = base[element]
    fine, parents = meshes.subdivided(coarse, m, return_parents=True)
    assert fine.is_valid()
    assert len(np.unique(np.round(fine.p, 8), axis=1).T) == fine.nvertices   # no duplicates
    assert fine.nelements == m * m * coarse.nelements
    assert len(fine.boundary_facets()) == m * len(coarse.boundary_facets())
    # conforming, one simply connected piece: V - E + F = 1
    assert fine.nvertices - fine.nfacets + fine.nelements == 1
    assert np.array_equal(fine.p[:, :coarse.nvertices], coarse.p)
    assert np.array_equal(parents, np.repeat(np.arange(coarse.nelements), m * m))
    centres = fine.p[:, fine.t].mean(axis=1)
    parent_centres = coarse.p[:, coarse.t[:, parents]].mean(axis=1)
    assert np.max(np.linalg.norm(centres - parent_centres, axis=0)) < 1.5 * H
    for name in OUTER:
        assert len(fine.boundaries[name]) == m * len(coarse.boundaries[name])
    assert node_set(meshes.global_mesh(m, element).p) == node_set(fine.p)


@pytest.mark.parametrize("mesh_type", [MeshTri1, MeshQuad1])
def test_subdivision_by_two_equals_skfem_uniform_refinement(mesh_type):
    coarse = mesh_type.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 2, 3)).with_defaults()
    coarse = coarse.with_subdomains({"low": lambda x: x[1] < 1})
    ours, theirs = meshes.subdivided(coarse, 2), coarse.refined(1)
    assert node_set(ours.p) == node_set(theirs.p)
    assert ours.nelements == theirs.nelements
    element_centres = node_set(ours.p[:, ours.t].mean(axis=1))
    assert element_centres == node_set(theirs.p[:, theirs.t].mean(axis=1))
    for name in ("left", "right", "bottom", "top"):
        assert node_set(midpoints(ours, ours.boundaries[name])) == \
            node_set(midpoints(theirs, theirs.boundaries[name]))
    low = ours.p[:, ours.t[:, ours.subdomains["low"]]].mean(axis=1)
    assert len(low[0]) == ours.nelements // 2 and np.all(low[1] < 1)


@pytest.mark.parametrize("element", ["quad", "tri"])
def test_oriented_boundaries_keep_their_inside(base, element):
    coarse = base[element]
    patch = meshes.corner_region_elements(coarse, 1)
    coarse = coarse.with_boundaries({"around": coarse.facets_around(patch)})
    fine, parents = meshes.subdivided(coarse, 3, return_parents=True)
    around = fine.boundaries["around"]
    assert len(around) == 3 * len(coarse.boundaries["around"])
    inside = fine.f2t[around.ori, around]
    assert np.all(np.isin(parents[inside], patch))
    outside = fine.f2t[1 - around.ori, around]
    assert np.all(~np.isin(parents[outside[outside >= 0]], patch))


def test_triangulated_keeps_nodes_and_tags(base):
    tri = meshes.triangulated(base["quad"])
    assert np.array_equal(tri.p, base["quad"].p)
    assert tri.nelements == 2 * base["quad"].nelements
    for name in OUTER:
        assert node_set(midpoints(tri, tri.boundaries[name])) == \
            node_set(midpoints(base["quad"], base["quad"].boundaries[name]))


# ------------------------------------------------------------------ local meshes

@pytest.mark.parametrize("element", ["quad", "tri"])
def test_local_mesh_interface_runs_along_global_mesh_lines(base, element):
    gm1 = base[element]
    region = meshes.corner_region_elements(gm1, 3)
    local, base_nodes = meshes.local_mesh(region, 3, element, return_base_nodes=True)
    assert set(local.boundaries) == {"top", "right", "cut3", "interface"}
    assert len(local.boundaries["cut3"]) == 6
    assert np.allclose(local.p[:, :len(base_nodes)], gm1.p[:, base_nodes])
    x0 = SIDE - 25 * H
    assert abs(area(local) - ((SIDE - x0) ** 2 - 49.0)) < 1e-8
    # Gamma: the lines x = x0 and y = x0 inside the membrane
    count = np.zeros(local.nfacets, dtype=int)
    for facets in local.boundaries.values():
        count[facets] += 1
    assert np.all(count[local.boundary_facets()] == 1)
    gamma = midpoints(local, local.boundaries["interface"])
    assert np.all(np.isclose(gamma[0], x0) | np.isclose(gamma[1], x0))
    assert len(local.boundaries["interface"]) == 2 * 25 * 3
    on_gamma = gm1.nodes_satisfying(lambda x: (np.isclose(x[0], x0) & (x[1] >= x0 - 1e-9))
                                    | (np.isclose(x[1], x0) & (x[0] >= x0 - 1e-9)))
    assert len(on_gamma) == 51
    interface_nodes = np.unique(local.facets[:, local.boundaries["interface"]])
    assert node_set(gm1.p[:, on_gamma]) <= node_set(local.p[:, interface_nodes])
    # the local mesh at density 3 is a piece of GM3 / CM3
    assert node_set(local.p) <= node_set(meshes.global_mesh(3, element).p)


def test_local_mesh_from_polygon_equals_corner_patch(base):
    x0 = SIDE - 25 * H
    polygon = np.array([[x0 - 1, x0 - 1], [SIDE + 1, x0 - 1], [SIDE + 1, SIDE + 1],
                        [x0 - 1, SIDE + 1]])
    from_polygon = meshes.local_mesh(polygon, 2)
    from_patch = meshes.local_mesh(meshes.corner_region_elements(base["quad"], 3), 2)
    assert from_polygon.nelements == from_patch.nelements == 4 * 624
    assert node_set(from_polygon.p) == node_set(from_patch.p)
    triangle = np.array([[250.0, 0.0], [500.0, 0.0], [500.0, 250.0]])
    corner2 = meshes.local_mesh(triangle, 1, boundaries={"corner": lambda x: x[0] > 490})
    assert {"bottom", "right", "cut2", "interface", "corner"} <= set(corner2.boundaries)
    assert "top" not in corner2.boundaries
    assert np.all(midpoints(corner2, corner2.boundaries["corner"])[0] > 490)


def test_extra_named_segments_on_global_mesh():
    mesh = meshes.global_mesh(2, boundaries={"bottom_middle": lambda x: (x[1] < 1e-9)
                                             & (np.abs(x[0] - 250) < 50)})
    facets = mesh.boundaries["bottom_middle"]
    lengths = np.linalg.norm(np.diff(mesh.p[:, mesh.facets[:, facets]], axis=1), axis=0)
    assert abs(lengths.sum() - 100.0) < H / 2
    assert set(facets) <= set(mesh.boundaries["bottom"])


def test_facets_usable_in_skfem_facet_basis(base):
    fb = FacetBasis(base["quad"], ElementQuad1(), facets="cut3")
    length = Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(fb)
    assert abs(length - 14.0) < 1e-10


# ------------------------------------------------------------------ I/O

@pytest.mark.parametrize("element", ["quad", "tri"])
@pytest.mark.parametrize("suffix", [".vtk", ".vtu", ".msh"])
def test_round_trip_keeps_named_boundaries(tmp_path, element, suffix):
    mesh = meshes.paper_local_mesh(2, element)
    mesh = mesh.with_boundaries({"segment": lambda x: (x[1] > SIDE - 1e-9) & (x[0] > 400)})
    mesh = mesh.with_subdomains({"near_pin": lambda x: x[0] + x[1] > 950})
    path = meshes.save_mesh(mesh, tmp_path / f"lm2{suffix}")
    loaded = meshes.load_mesh(path)
    assert type(loaded) is type(mesh)
    assert np.allclose(loaded.p, mesh.p) and np.array_equal(loaded.t, mesh.t)
    assert set(loaded.boundaries) == set(mesh.boundaries)
    for name in mesh.boundaries:
        assert set(loaded.boundaries[name]) == set(mesh.boundaries[name]), name
    assert set(loaded.subdomains["near_pin"]) == set(mesh.subdomains["near_pin"])
    assert set(Mesh.load(path).boundaries) == set(mesh.boundaries)     # skfem reads them too


GMSH_22 = """$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
4
1 1 "clamped"
1 2 "loaded"
1 3 "free"
2 1 "membrane"
$EndPhysicalNames
$Nodes
9
1 0 0 0
2 1 0 0
3 2 0 0
4 0 1 0
5 1 1 0
6 2 1 0
7 0 2 0
8 1 2 0
9 2 2 0
$EndNodes
$Elements
12
1 1 2 1 1 1 2
2 1 2 1 1 2 3
3 1 2 2 2 7 8
4 1 2 2 2 8 9
5 1 2 3 3 3 6
6 1 2 3 3 6 9
7 1 2 3 4 1 4
8 1 2 3 4 4 7
9 3 2 1 1 1 2 5 4
10 3 2 1 1 2 3 6 5
11 3 2 1 1 4 5 8 7
12 3 2 1 1 5 6 9 8
$EndElements
"""


def test_gmsh_physical_groups_become_named_boundaries(tmp_path):
    path = tmp_path / "plate.msh"
    path.write_text(GMSH_22)
    mesh = meshes.load_mesh(path)
    assert isinstance(mesh, MeshQuad1) and mesh.nelements == 4
    assert set(mesh.boundaries) == {"clamped", "loaded", "free"}
    assert np.allclose(midpoints(mesh, mesh.boundaries["clamped"])[1], 0.0)
    assert np.allclose(midpoints(mesh, mesh.boundaries["loaded"])[1], 2.0)
    free = midpoints(mesh, mesh.boundaries["free"])
    assert len(free[0]) == 4 and np.all(np.isclose(free[0], 0) | np.isclose(free[0], 2))
    # tag 1 is both a line group and the surface group: the names must not mix
    assert set(mesh.subdomains) == {"membrane"}
    assert len(mesh.subdomains["membrane"]) == 4
    fb = FacetBasis(mesh, ElementQuad1(), facets="free")
    assert abs(Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(fb) - 4.0) < 1e-12


def test_gmsh_triangles_with_physical_lines_and_an_unused_node(tmp_path):
    path = tmp_path / "tri.msh"
    path.write_text("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
                    "$PhysicalNames\n1\n1 7 \"pin\"\n$EndPhysicalNames\n"
                    "$Nodes\n5\n1 0 0 0\n2 1 0 0\n3 9 9 0\n4 1 1 0\n5 0 1 0\n$EndNodes\n"
                    "$Elements\n4\n1 1 2 7 1 1 4\n2 1 2 8 2 4 5\n"
                    "3 2 2 0 1 1 2 4\n4 2 2 0 1 1 4 5\n$EndElements\n")
    mesh = meshes.load_mesh(path)
    assert isinstance(mesh, MeshTri1) and mesh.nelements == 2 and mesh.p.shape == (2, 4)
    assert mesh.is_valid()
    assert set(mesh.boundaries) == {"pin", "physical8"}     # interior facet, unnamed group
    assert np.allclose(midpoints(mesh, mesh.boundaries["pin"]), [[0.5], [0.5]])
    assert np.allclose(midpoints(mesh, mesh.boundaries["physical8"]), [[0.5], [1.0]])


def test_gmsh_line_group_off_the_mesh_is_an_error(tmp_path):
    path = tmp_path / "bad.msh"
    path.write_text(GMSH_22.replace("1 1 2 1 1 1 2\n", "1 1 2 1 1 1 3\n"))
    with pytest.raises(ValueError, match="physical line group 'clamped'"):
        meshes.load_mesh(path)


# ------------------------------------------------------------------ bad input

@pytest.mark.parametrize("call, message", [
    (lambda: meshes.global_mesh(0), "k must be a positive integer"),
    (lambda: meshes.global_mesh(1.5), "k must be a positive integer"),
    (lambda: meshes.global_mesh(True), "k must be a positive integer"),
    (lambda: meshes.global_mesh(1, "hex"), "element must be one of"),
    (lambda: meshes.local_mesh(np.arange(5), 0), "density must be a positive integer"),
    (lambda: meshes.local_mesh(np.arange(5), 2.0), "density must be a positive integer"),
    (lambda: meshes.local_mesh(np.array([], dtype=int), 2), "region contains no element"),
    (lambda: meshes.local_mesh(np.array([[600.0, 600], [700, 600], [700, 700]]), 1),
     "region contains no element"),
    (lambda: meshes.local_mesh(np.array([0, 10**7]), 1), "region element indices"),
    (lambda: meshes.local_mesh("top", 1), "region must be"),
    (lambda: meshes.local_mesh(np.arange(5), 1, "tri", base=meshes.global_mesh(1)),
     "base mesh is a MeshQuad1"),
    (lambda: meshes.corner_region_elements(meshes.global_mesh(1), 5), "corner must be one of"),
    (lambda: meshes.corner_region_elements(meshes.global_mesh(1), 3, 600.0),
     r"size must be a patch side in \(0, 500\]"),
    (lambda: meshes.corner_region_elements(meshes.global_mesh(1), 3, -1.0), "size must be"),
    (lambda: meshes.corner_region_elements(meshes.global_mesh(1), 3, 1.0), "selects no element"),
    (lambda: meshes.local_density(10), "i must be between 1 and 9"),
    (lambda: meshes.subdivided(meshes.global_mesh(1), 0), "m must be a positive integer"),
    (lambda: meshes.cut_square_mesh(cut_edge=50.0), "cut_edge must be between"),
    (lambda: meshes.cut_square_mesh(cells_per_side=3), "cells_per_side must be at least 4"),
    (lambda: meshes.cut_edge_nodes(MeshQuad1(), 1), "no boundary named 'cut1'"),
])
def test_bad_input_names_the_parameter(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_bad_mesh_types_and_missing_files(tmp_path):
    with pytest.raises(TypeError, match="MeshQuad1 or MeshTri1"):
        meshes.subdivided(MeshTet1(), 2)
    with pytest.raises(TypeError, match="must be a MeshQuad1"):
        meshes.triangulated(MeshTri1())
    with pytest.raises(FileNotFoundError, match="does not exist"):
        meshes.load_mesh(tmp_path / "missing.msh")


def test_other_membrane_sizes():
    small = meshes.global_mesh(2, side=100.0, cut_edge=4.0, cells_per_side=36)
    assert abs(area(small) - (100.0**2 - 4 * 4.0)) < 1e-9
    assert len(small.boundaries["cut2"]) == 4
    assert meshes.element_angles(small).max() < 180.0
