"""Every wrinkled region of a global map (issue 19, item 2): the paper's square's four
corners are four regions, each the connected-set version of its corner patch (inside it,
holding every wrinkled element of its quadrant and its pin); with no margin they are the
connected wrinkled sets themselves; a twisted hub's wrinkled ring is one region with a
closed Gamma; each is solved, one after the other, from a case file's region = "all"; a
run of several regions stopped part way goes on from its folder of checkpoints to the
numbers of an uninterrupted run."""
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components

from skwrinkle.casefile import case_from_dict, run_case
from skwrinkle.globallocal import LocalOptions, local_boundary, local_model, wrinkled_regions
from skwrinkle.cli import main
from skwrinkle.globallocal.every_region import global_local_regions, region_checkpoint
from skwrinkle.globallocal.region import element_graph, region_from_wrinkles
from skwrinkle.membrane import ELEMENT_WRINKLED
from skwrinkle.problems.corner import CornerMembrane, quadrant_of, solve_global
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.twisted_hub import TwistedHub
from skwrinkle.studies.sweep import key_results

SMALL = CornerMembrane.small_wrinkling()


@pytest.fixture(scope="module")
def square():
    return solve_global(SMALL, max_iter=30)


def quadrants(result):
    mesh = result.membrane.mesh
    return quadrant_of(mesh.p[:, mesh.t].mean(axis=1), SMALL.side)


def test_the_four_corners_are_four_regions_inside_their_patches(square):
    regions = wrinkled_regions(square)
    quadrant = quadrants(square)
    wrinkled = square.membrane.element_class == ELEMENT_WRINKLED
    assert len(regions) == 4
    corners = []
    for region in regions:
        corner, = np.unique(quadrant[region.elements])              # one quadrant each
        corners.append(int(corner))
        patch = region_from_wrinkles(square, corner)
        assert set(region.elements) <= set(patch.elements)
        assert 0 < len(patch.elements) - len(region.elements) <= 2  # its far corner left out
        assert set(np.flatnonzero(wrinkled & (quadrant == corner))) <= set(region.elements)
        boundary = local_boundary(region, square.membrane.element_class, 1, pieces=True)
        assert f"cut{corner}" in boundary.mesh.boundaries and len(boundary.parts) == 1
        assert region.contains(np.array([region.section.start, region.section.end]).T).all()
    assert sorted(corners) == [1, 2, 3, 4] and set(corners[:2]) == {1, 3}   # T2 corners first


def test_with_no_margin_the_regions_are_the_connected_wrinkled_sets(square):
    wrinkled = square.membrane.element_class == ELEMENT_WRINKLED
    index = np.flatnonzero(wrinkled)
    graph = element_graph(square.membrane.mesh)[index][:, index]
    count, label = connected_components(graph, directed=False)
    regions = wrinkled_regions(square, margin=0.0)
    assert len(regions) == count == 6
    components = {frozenset(index[label == k]) for k in range(count)}
    mine = {frozenset(r.elements[wrinkled[r.elements]]) for r in regions}
    assert mine == components                    # one connected wrinkled set each
    for region in regions:                       # closed up: its pin taken whole, no more
        extra = region.elements[~wrinkled[region.elements]]
        assert extra.size <= 1


def test_a_twisted_hub_wrinkles_in_one_ring_with_a_closed_gamma():
    hub = TwistedHub(radial_divisions=8)
    result = solve_description(hub.description())
    region, = wrinkled_regions(result)
    mesh = result.membrane.mesh
    radius = np.hypot(*mesh.p[:, mesh.t].mean(axis=1))
    inner = radius[region.elements]
    assert inner.max() < radius[result.membrane.element_class != ELEMENT_WRINKLED].max()
    assert set(np.flatnonzero(radius < inner.min())) == set()        # from the hub outwards
    boundary = local_boundary(region, result.membrane.element_class, 1, pieces=True)
    assert boundary.parts == ((0, boundary.chain.size, True),)      # one closed loop
    r = np.hypot(*boundary.mesh.p[:, boundary.chain])
    assert np.ptp(r) < 1e-9 * r.max() and r[0] > hub.tension_field().L
    model = local_model(result, LocalOptions(density=1))
    assert model.parts.lines == () and "hub" in model.shell.mesh.boundaries
    hub_nodes = np.unique(model.shell.mesh.facets[:, model.shell.mesh.boundaries["hub"]])
    held = set(model.system.fixed.tolist())
    d = model.shell.dofs
    assert set(np.concatenate([d.u[hub_nodes], d.v[hub_nodes], d.w[hub_nodes]])) <= held


def test_two_regions_are_each_solved_with_their_own_pin(square):
    both = global_local_regions(square, LocalOptions(density=1, region=(0, 1)))
    assert both.indices == (0, 1)
    summary = both.summary()
    pins = [pair.local.parts.lines[0].number for pair in both.results]
    assert sorted(pins) == [1, 3]
    for row, pair in zip(summary["regions"], both.results):
        assert row["max_wrinkle_height_um"] == pair.result.summary()["max_wrinkle_height_um"]
        assert row["max_wrinkle_height_um"] > 2 * SMALL.thickness * 1e3
    assert summary["max_wrinkle_height_um"] == max(r["max_wrinkle_height_um"]
                                                   for r in summary["regions"])
    row = key_results(summary, "local")                       # a sweep's row of them
    assert row["regions"] == 2 and row["max height [um]"] == summary["max_wrinkle_height_um"]
    assert row["wrinkles along AA'"] == sum(r["wrinkle_count_AA"] for r in summary["regions"])
    with pytest.raises(ValueError, match="region = 7 is not allowed: the global map has 4"):
        global_local_regions(square, LocalOptions(density=1, region=(0, 7)))


def steps(table):
    """What a path's rows did (not their seconds)."""
    return [(r.load_factor, r.increment, r.iterations, r.residual, r.accepted, r.note)
            for r in table]


def test_a_stopped_run_of_several_regions_goes_on_from_its_checkpoints(square, tmp_path):
    options = LocalOptions(density=1, region=(0, 1))
    whole = global_local_regions(square, options)
    folder = tmp_path / "checkpoints"
    first = global_local_regions(square, LocalOptions(density=1, region=(0,)),
                                 checkpoints=folder)          # stopped after region 0
    assert sorted(p.name for p in folder.iterdir()) == ["region0.npz"]
    written = region_checkpoint(folder, 0).stat().st_mtime_ns
    resumed = global_local_regions(square, options, checkpoints=folder, resume=True)
    assert region_checkpoint(folder, 0).stat().st_mtime_ns == written     # read, not redone
    assert region_checkpoint(folder, 1).is_file()
    assert np.array_equal(first.results[0].result.x, whole.results[0].result.x)
    for a, b in zip(whole.results, resumed.results):
        assert np.array_equal(a.result.x, b.result.x)
        assert steps(a.result.path.table) == steps(b.result.path.table)
    assert resumed.summary()["regions"] == whole.summary()["regions"]


def test_a_case_of_every_region_resumes_from_its_checkpoint_folder(tmp_path):
    def case(resume, out):
        path = tmp_path / f"{out}.toml"
        path.write_text('[problem]\nbuiltin = "corner"\nvariant = "small_wrinkling"\n'
                        '[analysis]\nstage = "local"\n[local]\ndensity = 1\n'
                        f'region = [0, 1]\n[solver]\ncheckpoint = "ck"\nresume = {resume}\n'
                        f'[output]\nfolder = "{tmp_path / out}"\n')
        return str(path)

    assert main(["run", case("false", "a"), "--quiet"]) == 0
    assert sorted(p.name for p in (tmp_path / "ck").iterdir()) == ["region0.npz", "region1.npz"]
    with pytest.raises(SystemExit):                       # a second new run would overwrite
        main(["run", case("false", "c"), "--quiet"])
    assert main(["run", case("true", "b"), "--quiet"]) == 0
    a, b = (json.loads(Path(tmp_path, run, "summary.json").read_text()) for run in "ab")
    assert a["regions"] == b["regions"] and len(a["regions"]) == 2


def test_a_case_with_every_region_writes_a_summary_for_each(tmp_path):
    raw = {"problem": {"builtin": "corner", "variant": "small_wrinkling"},
           "analysis": {"stage": "local"},
           "local": {"density": 1, "region": "all"},
           "output": {"folder": str(tmp_path)}}
    case = case_from_dict(raw)
    summary = run_case(case, tmp_path)
    assert [row["region"] for row in summary["regions"]] == [0, 1, 2, 3]
    for i in range(4):
        written = json.loads(Path(tmp_path, f"region{i}_summary.json").read_text())
        assert written["region"] == i and written["complete"]
        assert written["max_wrinkle_height_um"] == summary["regions"][i]["max_wrinkle_height_um"]
        assert Path(tmp_path, f"region{i}_local_shell.vtu").is_file()
    combined = json.loads(Path(tmp_path, "summary.json").read_text())
    assert combined["complete"] and len(combined["regions"]) == 4
