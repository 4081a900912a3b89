"""Local regions, the taut/wrinkled split of Gamma, the LBCs and the u, v transfer."""
import numpy as np
import pytest

from skwrinkle import meshes
from skwrinkle.globallocal.boundary import boundary_displacements, local_boundary, w_supports
from skwrinkle.globallocal.region import LocalRegion, region_from_polygon
from skwrinkle.membrane import ELEMENT_PARTLY_WRINKLED, ELEMENT_TAUT, ELEMENT_WRINKLED

BASE = meshes.global_mesh(1, "quad")
SIZE = 100.0


@pytest.fixture(scope="module")
def region():
    return LocalRegion(BASE, meshes.corner_region_elements(BASE, 3, SIZE), 3, SIZE)


def constructed_classes(split_x):
    """Global element classes: wrinkled for element centres with x > split_x, taut else."""
    centre = BASE.p[:, BASE.t].mean(axis=1)
    cls = np.full(BASE.nelements, ELEMENT_TAUT)
    cls[centre[0] > split_x] = ELEMENT_WRINKLED
    return cls


@pytest.mark.parametrize("density", [1, 3])
def test_split_follows_a_constructed_state_map(region, density):
    """Gamma is the L from (400, 500) down to (400, 400) and across to (500, 400); with
    everything right of x = 450 wrinkled, Gamma_W is the part of the lower leg with x > 450."""
    lo = 500 - 14 * 500 / 72                        # the patch edge on global mesh lines
    b = local_boundary(region, constructed_classes(450.0), density)
    assert b.length == pytest.approx(2 * (500 - lo))
    mid = 0.5 * (b.mesh.p[:, b.mesh.facets[0]] + b.mesh.p[:, b.mesh.facets[1]])
    wrinkled = mid[:, b.mesh.boundaries["wrinkled"]]
    taut = mid[:, b.mesh.boundaries["taut"]]
    h = 500 / 72
    assert np.all(wrinkled[0] > 450 - h / 2) and np.allclose(wrinkled[1], lo)
    assert np.all((taut[0] < 450 + h / 2) | np.isclose(taut[0], lo))
    global_wrinkled = np.sum((np.arange(72) + 0.5) * h > 450)   # cells right of x = 450
    assert wrinkled.shape[1] == density * global_wrinkled
    assert [s[1] for s in b.segments] == ["taut", "wrinkled"]
    assert b.segments[0][3] == pytest.approx(b.segments[1][2])
    assert set(b.mesh.boundaries) >= {"interface", "taut", "wrinkled", "taut_1", "wrinkled_1",
                                      "gamma1", "top", "right", "cut3"}


def test_partly_wrinkled_and_slack_elements_give_the_wrinkled_boundary(region):
    cls = np.full(BASE.nelements, ELEMENT_PARTLY_WRINKLED)
    b = local_boundary(region, cls, 1)
    assert len(b.mesh.boundaries["taut"]) == 0 and b.segments[0][1] == "wrinkled"


def test_each_lbc_constrains_what_it_says(region):
    b = local_boundary(region, constructed_classes(450.0), 2)
    gamma = set(b.chain.tolist())
    taut_nodes = set(b.nodes("taut").tolist())
    lbc1, lbc2, lbc3 = (set(w_supports(b, k).tolist()) for k in ("LBC1", "LBC2", "LBC3"))
    assert lbc3 == gamma
    assert lbc1 == taut_nodes and lbc1 < gamma
    assert lbc2 < gamma and len(lbc2) < 0.2 * len(gamma)
    s_of = dict(zip(b.chain.tolist(), b.s))
    assert all(abs(s_of[n] - 0.5 * b.length) <= 0.06 * b.length for n in lbc2)
    with pytest.raises(ValueError, match="lbc = 'LBC4'"):
        w_supports(b, "LBC4")


def test_spline_transfer_reproduces_a_field_cubic_along_gamma(region):
    """A global field that is cubic in the arc length on each straight leg of Gamma is
    reproduced exactly by the spline at the new local nodes (not by the FE trace)."""
    b = local_boundary(region, constructed_classes(450.0), 4)
    x, y = BASE.p
    field = np.array([1e-3 * (x - 400)**3 + 2e-2 * (500 - y)**2, -3e-4 * (y - 400)**3 + x])
    got = boundary_displacements(b, field, "spline")
    xl, yl = b.mesh.p[:, b.chain]
    expected = np.array([1e-3 * (xl - 400)**3 + 2e-2 * (500 - yl)**2, -3e-4 * (yl - 400)**3 + xl])
    assert np.abs(got - expected).max() < 1e-9 * np.abs(expected).max()
    fe = boundary_displacements(b, field, "fe")
    assert np.abs(fe - expected).max() > 1e-3 * np.abs(expected).max()
    linear = np.array([x + 2 * y, 3 * x - y])
    lin_exact = np.array([xl + 2 * yl, 3 * xl - yl])
    assert np.abs(boundary_displacements(b, linear, "fe") - lin_exact).max() < 1e-9


def test_polygon_region_and_bad_input():
    r = region_from_polygon(BASE, [[300, 300], [500, 300], [500, 500], [300, 500]])
    assert len(r.elements) > 0 and r.corner is None
    with pytest.raises(ValueError, match="outside the membrane"):
        region_from_polygon(BASE, [[600, 600], [700, 600], [700, 700]])
    with pytest.raises(ValueError, match="polygon must be"):
        region_from_polygon(BASE, [[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="AA'"):
        r.aa_line()
    with pytest.raises(ValueError, match="element_class"):
        local_boundary(LocalRegion(BASE, np.arange(10), 3, SIZE), np.zeros(3), 1)
