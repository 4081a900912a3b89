"""The corner-loaded square (GM1): supports, equilibrium, symmetry, wrinkled corners."""
import numpy as np
import pytest

from skwrinkle.problems.corner import CornerMembrane, solve_global, wrinkled_area_by_corner


@pytest.fixture(scope="module")
def paper_load():
    return solve_global(CornerMembrane(), max_iter=30)


def test_supports_are_statically_determinate_and_unloaded(paper_load):
    """Three supports, reactions zero to solver accuracy (the loads balance)."""
    r = paper_load
    assert sorted(r.reactions) == ["centre_u", "centre_v", "diagonal_across"]
    assert max(abs(v) for v in r.reactions.values()) < 1e-6 * r.problem.T2


def test_cables_carry_their_tip_loads(paper_load):
    tensions = paper_load.cable_tensions()
    for c, T in tensions.items():
        expected = paper_load.problem.load(int(c[-1]))
        assert T == pytest.approx(expected, rel=1e-6)


def test_wrinkled_corners_follow_the_loads(paper_load):
    """All four corners wrinkle; the T2 corners (1 and 3) more than the T1 corners,
    and the diagonal symmetry of the problem shows in the areas."""
    a = paper_load.wrinkled_area_by_corner()
    assert all(v > 0 for v in a.values())
    assert a["corner1"] > 1.5 * a["corner2"] and a["corner3"] > 1.5 * a["corner4"]
    assert a["corner1"] == pytest.approx(a["corner3"], rel=1e-6)
    assert a["corner2"] == pytest.approx(a["corner4"], rel=1e-6)
    cls = paper_load.membrane.element_class
    assert np.any(cls == 2)                                   # fully wrinkled elements exist


def test_reduced_load_changes_the_map(paper_load):
    """T2 = 3 N: the T1 = 22.5 N corners now pull a tension field along the 2-4
    diagonal, whose sides wrinkle; the T2 corners are no longer the most wrinkled."""
    reduced = solve_global(CornerMembrane(T2=3.0), max_iter=30)
    a = reduced.wrinkled_area_by_corner()
    assert a["corner2"] > a["corner1"]
    assert sum(a.values()) > 2 * sum(paper_load.wrinkled_area_by_corner().values())
    assert max(abs(v) for v in reduced.reactions.values()) < 1e-6 * 22.5


def test_summary_has_the_documented_keys(paper_load):
    s = paper_load.summary()
    assert set(s["wrinkled_area_mm2"]) == {"corner1", "corner2", "corner3", "corner4"}
    assert s["counts"]["beam_elements"] == 8 and s["counts"]["rod_elements"] == 4
    assert s["counts"]["membrane_elements"] == paper_load.membrane.mesh.nelements


@pytest.mark.parametrize("kwargs, name", [
    (dict(T1=-1.0), "T1"), (dict(element="hex"), "element"), (dict(density=0), "density"),
    (dict(density=1.5), "density"), (dict(thickness=0.0), "t"), (dict(penalty=2.0), "P"),
    (dict(pin_radius=-1.0), "radius"),
])
def test_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        CornerMembrane(**kwargs)


def test_thin_variant_scales_the_loads():
    thin = CornerMembrane.thin()
    assert (thin.thickness, thin.T1, thin.T2) == (0.002, 4.5, 6.0)
