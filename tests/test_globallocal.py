"""The global/local procedure end to end on a small corner-loaded membrane: against the
conventional shell model at the same density, checkpoint/resume, bad input, and what
each LBC fixes in the assembled local System."""
import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree

from skwrinkle.globallocal import (LBCS, LocalOptions, boundary_displacements, conventional_model,
                                   local_boundary, local_model, region_from_polygon,
                                   region_from_wrinkles, solve_conventional, solve_local,
                                   w_supports, with_gamma_displacements)
from skwrinkle.materials import TAUT, WRINKLED
from skwrinkle.membrane import ELEMENT_TAUT
from skwrinkle.postprocess import wrinkle_metrics
from skwrinkle.problems.corner import CornerMembrane, quadrant_of, solve_global
from skwrinkle.solvers import read_checkpoint

#: A 100 mm membrane that wrinkles at its corners and that a conventional shell model
#: resolves in about a minute (CM2: 2016 triangles); see CornerMembrane.small_wrinkling
SMALL = CornerMembrane.small_wrinkling()
DENSITY = 2
#: the whole quadrant: the automatic 31 mm patch (10 mm margin, under two global
#: elements) ends inside the wrinkled band, 40 % of its Gamma is wrinkled, and the
#: local shell there buckles twice as high as the conventional one
PATCH = 50.0


class Interrupt(Exception):
    pass


@pytest.fixture(scope="module")
def global_small():
    return solve_global(SMALL, max_iter=30)


@pytest.fixture(scope="module")
def pair(global_small):
    """LM2 of corner 3 (the quadrant patch) and CM2, both solved."""
    model = local_model(global_small, LocalOptions(density=DENSITY, size=PATCH))
    local = solve_local(model)
    conventional = solve_conventional(conventional_model(SMALL, DENSITY),
                                      model.boundary.region.aa_line())
    return model, local, conventional


def at_local_vertices(conventional, local_mesh):
    """The conventional deflection at the local vertices (the local mesh is the part of
    CMd inside the region, node for node)."""
    distance, index = cKDTree(conventional.shell.mesh.p.T).query(local_mesh.p.T)
    assert distance.max() < 1e-9
    return conventional.w[index]


def table_without_times(path):
    """The rows of a load-stepping table as text (NaN-safe), wall times left out."""
    return [repr(dataclasses.replace(row, seconds=0.0)) for row in path.table]


def relative(a, b):
    return abs(a - b) / abs(b)


# -------------------------------------------------- (a) against conventional

def test_the_small_membrane_wrinkles_at_corner_3(global_small, pair):
    _, local, conventional = pair
    assert global_small.wrinkled_area_by_corner()["corner3"] > 500.0        # mm^2 (690)
    t = SMALL.thickness
    for result in (local, conventional):
        assert np.abs(result.w).max() > 2 * t             # imperfection: 1e-4 t
        assert result.path.stable
    assert len(local.path.table) > 10 and len(conventional.path.table) > 10
    for result in (local, conventional):
        summary = result.summary(edge_band=5.0)
        interior, near = summary["max_wrinkle_height_interior_um"], summary["max_height_near_edges_um"]
        assert max(interior, near) == summary["max_wrinkle_height_um"] and interior > 0


def test_global_local_matches_conventional_at_equal_density(pair):
    """LM2 against CM2. The imperfection only picks the sign of the buckles (the two
    solutions are mirror images, w -> -w), so w is compared after aligning the sign.

    Measured (scipy, at de98a0f): max |w| over the region 55.0 vs 51.8 um (+6.2 %),
    away from the free edges (> 5 mm) 47.2 vs 45.4 um (+4.0 %), along AA' 53.7 vs
    49.7 um (+8.1 %, at A and A', where Gamma meets the free edges), rms of the w(s)
    difference 4.6 % of max |w|, nodal rms 3.0 %. The paper found 3.34 % at LM5/CM5
    with the wrinkles resolved; here the wrinkles at the pin have one or two elements
    per half wave, the global membrane (no bending) gives u, v on Gamma, and Gamma cuts
    the waves along the free edges (w free on the wrinkled ends of Gamma). The
    tolerances are about 1.5x the measured gaps; a patch that is too small (37.5 mm)
    misses them by 100 %."""
    model, local, conventional = pair
    mesh = local.shell.mesh
    w_local, w_conv = local.w, at_local_vertices(conventional, mesh)
    sign = np.sign(w_local @ w_conv)
    correlation = abs(w_local @ w_conv) / np.linalg.norm(w_local) / np.linalg.norm(w_conv)
    assert correlation > 0.95
    assert relative(np.abs(w_local).max(), np.abs(w_conv).max()) < 0.09
    away = np.min(SMALL.side - mesh.p, axis=0) > 5.0
    assert relative(np.abs(w_local[away]).max(), np.abs(w_conv[away]).max()) < 0.06
    assert np.sqrt(np.mean((w_local - sign * w_conv)**2)) < 0.045 * np.abs(w_conv).max()

    line = model.boundary.region.aa_line()
    assert np.array_equal(local.line.points, line.points)
    along_local, along_conv = local.metrics(), wrinkle_metrics(line.s, conventional.w_line)
    assert relative(along_local.max_height, along_conv.max_height) < 0.12
    difference = local.w_line - sign * conventional.w_line
    assert np.sqrt(np.mean(difference**2)) < 0.07 * along_conv.max_height


def test_with_the_conventional_u_v_on_gamma_the_local_model_matches_it_closer(pair):
    """The gap above is mostly the global membrane's u, v on Gamma: LM2 driven by CM2's
    u, v there (Gamma's nodes are CM2 nodes) has CM2's pattern (correlation over 0.99)
    and comes closer to CM2's height more than 5 mm from the membrane's edges (as LM5
    does to CM5 at the paper's scale: +0.8 % against +12.8 %, figures/README.md). The
    swapped model's largest |w| lies on Gamma, where LBC1 leaves w free off Gamma_T and
    CM2's shell goes on past it: that one is not compared."""
    model, local, conventional = pair
    gamma = model.boundary.chain
    distance, index = cKDTree(conventional.shell.mesh.p.T).query(model.shell.mesh.p[:, gamma].T)
    assert distance.max() < 1e-9
    uv = conventional.shell.dofs.in_plane_values(conventional.x)[:, index]
    swapped_model = with_gamma_displacements(model, uv)
    d, system = swapped_model.shell.dofs, swapped_model.system
    at = np.searchsorted(system.fixed, d.u[gamma])
    assert np.array_equal(system.prescribed[at], uv[0])
    untouched = ~np.isin(system.fixed, np.concatenate([d.u[gamma], d.v[gamma]]))
    assert np.array_equal(system.prescribed[untouched], model.system.prescribed[untouched])
    swapped = solve_local(swapped_model)
    mesh = model.shell.mesh
    w_conv = at_local_vertices(conventional, mesh)
    away = np.min(SMALL.side - mesh.p, axis=0) > 5.0
    before = relative(np.abs(local.w[away]).max(), np.abs(w_conv[away]).max())
    after = relative(np.abs(swapped.w[away]).max(), np.abs(w_conv[away]).max())
    correlation = abs(swapped.w @ w_conv) / np.linalg.norm(swapped.w) / np.linalg.norm(w_conv)
    print(f"LM2 against CM2 more than 5 mm from the edges, max |w| off by {before:.1%} with "
          f"the global u, v on Gamma, {after:.1%} with CM2's (correlation {correlation:.4f})")
    assert correlation > 0.99
    assert abs(after) < 0.5 * abs(before)
    with pytest.raises(ValueError, match=r"uv must have shape \(2, "):
        with_gamma_displacements(model, uv[:, :-1])


# -------------------------------------------------- (b) checkpoint and resume

def test_resume_from_a_checkpoint_gives_the_uninterrupted_local_result(global_small, tmp_path):
    model = local_model(global_small, LocalOptions(density=1, size=PATCH))
    full = solve_local(model, solver="scipy")
    accepted = []

    def stop_after_twelve(row):
        accepted.append(bool(row.accepted))
        if sum(accepted) > 12:
            raise Interrupt
    target = tmp_path / "local.npz"
    with pytest.raises(Interrupt):
        solve_local(model, solver="scipy", checkpoint=target, progress=stop_after_twelve)
    meta, _ = read_checkpoint(target)
    assert meta["stage"] == "loading" and meta["accepted"] == 10 and 0 < meta["lam"] < 1
    resumed = solve_local(model, solver="scipy", checkpoint=target, resume=target)
    assert np.array_equal(resumed.x, full.x) and np.array_equal(resumed.w_line, full.w_line)
    assert table_without_times(resumed.path) == table_without_times(full.path)
    assert resumed.path.stable == full.path.stable
    assert read_checkpoint(target)[0]["stage"] == "done"

    other = local_model(global_small, LocalOptions(density=2, size=PATCH))
    with pytest.raises(ValueError, match="dofs"):
        solve_local(other, solver="scipy", resume=target)
    reseeded = local_model(global_small, LocalOptions(density=1, size=PATCH, seed=5))
    with pytest.raises(ValueError, match="local.seed = 0; this run has local.seed = 5"):
        solve_local(reseeded, solver="scipy", resume=target)


def test_a_conventional_checkpoint_records_its_imperfection_settings(global_small, tmp_path):
    """Through the API too, a resume with another seed or amplitude is refused."""
    model = conventional_model(SMALL, 1)
    line = local_model(global_small, LocalOptions(density=1, size=PATCH)).boundary.region.aa_line()
    target = tmp_path / "conventional.npz"

    accepted = []

    def stop_after_twelve(row):
        accepted.append(bool(row.accepted))
        if sum(accepted) > 12:
            raise Interrupt
    with pytest.raises(Interrupt):
        solve_conventional(model, line, solver="scipy", checkpoint=target,
                           progress=stop_after_twelve)
    assert read_checkpoint(target)[0]["metadata"]["conventional"]["seed"] == 0
    with pytest.raises(ValueError, match="conventional.seed = 0; this run has conventional.seed = 5"):
        solve_conventional(conventional_model(SMALL, 1, seed=5), line, solver="scipy",
                           resume=target)
    with pytest.raises(ValueError, match="conventional.imperfection"):
        solve_conventional(conventional_model(SMALL, 1, imperfection=2e-4), line,
                           solver="scipy", resume=target)


# -------------------------------------------------- (c) bad input

def test_a_polygon_outside_the_membrane_is_refused(global_small):
    base = global_small.membrane.mesh
    with pytest.raises(ValueError, match="outside the membrane"):
        region_from_polygon(base, [[600, 600], [700, 600], [700, 700]])
    with pytest.raises(ValueError, match="no element centroid"):
        region_from_polygon(base, [[0.1, 50], [0.2, 50], [0.2, 50.1]])
    with pytest.raises(ValueError, match=r"\(n >= 3, 2\)"):
        region_from_polygon(base, [[10, 10], [20, 20]])


def test_a_region_without_the_corner_pin_is_refused(global_small):
    base, classes = global_small.membrane.mesh, global_small.membrane.element_class
    mid_edge = region_from_polygon(base, [[30, 70], [70, 70], [70, 101], [30, 101]])
    boundary = local_boundary(mid_edge, classes, 1)
    with pytest.raises(ValueError, match="pin of its corner"):
        local_model(global_small, LocalOptions(density=1), boundary)
    inland = region_from_polygon(base, [[30, 30], [70, 30], [70, 70], [30, 70]])
    with pytest.raises(ValueError, match="closed"):         # Gamma would be a closed loop
        local_boundary(inland, classes, 1)


def with_states(global_result, state):
    membrane = dataclasses.replace(global_result.membrane, state=state)
    return dataclasses.replace(global_result, membrane=membrane)


def test_no_wrinkled_element_near_the_corner_is_a_clear_error(global_small):
    base = global_small.membrane.mesh
    taut = with_states(global_small, np.full_like(global_small.membrane.state, TAUT))
    with pytest.raises(ValueError, match="no wrinkled element near corner 3"):
        local_model(taut, LocalOptions(density=1))
    only_corner1 = np.full_like(global_small.membrane.state, TAUT)
    centre = base.p[:, base.t].mean(axis=1)
    only_corner1[(quadrant_of(centre, SMALL.side) == 1) & (centre.sum(axis=0) < 40)] = WRINKLED
    crafted = with_states(global_small, only_corner1)
    assert region_from_wrinkles(crafted, 1).corner == 1
    with pytest.raises(ValueError, match="no wrinkled element near corner 3"):
        region_from_wrinkles(crafted, 3)
    assert region_from_wrinkles(taut, 3, size=PATCH).size == pytest.approx(PATCH)   # size= helps


@pytest.mark.parametrize("options, message", [
    (dict(lbc="LBC4"), "lbc = 'LBC4' is not known"),
    (dict(lbc="lbc1"), "lbc = 'lbc1' is not known"),
    (dict(density=0), "density = 0"),
    (dict(density=1.5), "density = 1.5"),
    (dict(density=True), "density = True"),
    (dict(transfer="cubic"), "transfer = 'cubic' is not known"),
    (dict(distribution="normal"), "distribution = 'normal' is not known"),
    (dict(imperfection=-1e-4), "imperfection = -0.0001"),
    (dict(imperfection=float("nan")), "imperfection = nan"),
    (dict(corner=5), "corner"),
    (dict(margin=-1.0), "margin = -1.0"),
    (dict(margin=float("inf")), "margin = inf"),
])
def test_bad_local_options_name_the_parameter(options, message):
    with pytest.raises(ValueError, match=message):
        LocalOptions(**options)


@pytest.mark.parametrize("options, message", [
    (dict(size=80.0), "patch side 80 mm is outside"),
    (dict(size=-5.0), "patch side -5 mm is outside"),
    (dict(margin=90.0), "reduce margin or size"),
])
def test_a_patch_beyond_the_quadrant_is_refused(global_small, options, message):
    with pytest.raises(ValueError, match=message):
        local_model(global_small, LocalOptions(density=1, **options))


def test_unknown_lbc_and_bad_state_map_are_refused(global_small):
    region = region_from_wrinkles(global_small, 3, size=PATCH)
    boundary = local_boundary(region, global_small.membrane.element_class, 1)
    with pytest.raises(ValueError, match="lbc = 'LBC0' is not known"):
        w_supports(boundary, "LBC0")
    with pytest.raises(ValueError, match="one entry per global element"):
        local_boundary(region, global_small.membrane.element_class[:-1], 1)


# -------------------------------------------------- (d) what each LBC fixes

@pytest.mark.parametrize("lbc", LBCS)
def test_each_lbc_fixes_exactly_what_it_says_in_the_local_system(global_small, lbc):
    """u, v on all of Gamma (the transferred values), w on Gamma_T (LBC1), Gamma_1
    (LBC2) or Gamma (LBC3), w at the cable tip; rotations, pin and tip u, v free."""
    model = local_model(global_small, LocalOptions(density=2, lbc=lbc, size=PATCH))
    boundary, system, d = model.boundary, model.system, model.shell.dofs
    mesh, gamma = boundary.mesh, boundary.chain
    assert len(gamma) == len(set(gamma.tolist())) > 10

    # Gamma_T from the global classes of the elements along Gamma, independently
    facets = mesh.boundaries["interface"]
    owner_class = global_small.membrane.element_class[boundary.parents[mesh.f2t[0, facets]]]
    taut_facets = facets[owner_class == ELEMENT_TAUT]
    taut_nodes = np.unique(mesh.facets[:, taut_facets])
    assert 0 < len(taut_nodes) < len(gamma)                          # both kinds on Gamma
    s_of = dict(zip(gamma.tolist(), boundary.s))
    if lbc == "LBC1":
        w_nodes = taut_nodes
    elif lbc == "LBC2":
        w_nodes = np.array(sorted(w_supports(boundary, "LBC2")))
        h = boundary.length / (len(gamma) - 1)
        assert 0 < len(w_nodes) < 0.2 * len(gamma)
        assert all(abs(s_of[n] - 0.5 * boundary.length) <= 0.05 * boundary.length + h
                   for n in w_nodes)
    else:
        w_nodes = gamma
    tip = model.parts.tip_dofs()
    expected = np.concatenate([d.u[gamma], d.v[gamma], d.w[w_nodes], tip[2::3]])
    assert np.array_equal(system.fixed, np.unique(expected))
    assert system.fixed.size == 2 * len(gamma) + len(w_nodes) + 1   # nothing else, no repeats

    value = dict(zip(system.fixed.tolist(), system.prescribed))
    uv = boundary_displacements(boundary, global_small.membrane.displacement, "spline")
    assert np.array_equal([value[k] for k in d.u[gamma]], uv[0])
    assert np.array_equal([value[k] for k in d.v[gamma]], uv[1])
    on_global = gamma < len(boundary.base_nodes)                    # global nodes on Gamma
    nodal = global_small.membrane.displacement[:, boundary.base_nodes[gamma[on_global]]]
    assert np.allclose(uv[:, on_global], nodal, rtol=1e-12, atol=1e-15)
    assert np.abs(nodal).max() > 1e-3                               # mm: a real transfer
    assert all(value[k] == 0.0 for k in np.concatenate([d.w[w_nodes], tip[2::3]]))
    free = set(np.concatenate([d.w_x, d.w_y, tip[0::3], tip[1::3]]).tolist())
    assert not free & set(system.fixed.tolist())
