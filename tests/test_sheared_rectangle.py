"""The sheared rectangular membrane: the homogeneous tension field far from the free
edges against its closed form, the fans by the free edges, and the self-consistency of
the wrinkle estimates."""
import numpy as np
import pytest

from skwrinkle.materials import WRINKLED
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.sheared_rectangle import (ShearedRectangle, tension_direction_degrees,
                                                  wrinkle_estimates)


def middle(result, panel, half_width):
    x = np.asarray(result.membrane.basis.global_coordinates())
    return np.abs(x[0] - 0.5 * panel.length) < half_width


def test_long_panel_is_the_homogeneous_tension_field():
    """Six heights long: in the middle the strain is that of the clamps, F = [[1, d/H],
    [0, 1 + v/H]], and the stress the wrinkling law's at it (the tension field at
    45.8 degrees, sigma_1 = E eps_1 to within P), to 1e-3 of sigma_1 (measured: 5e-4 at six
    heights, 1e-8 at twelve: the free edges' effect decays exponentially)."""
    panel = ShearedRectangle(length=6 * 128.0, cells_x=48, cells_y=8)
    state = panel.middle_state()
    result = solve_description(panel.description())
    inside = middle(result, panel, panel.height / 4)
    m = result.membrane
    assert np.all(m.state[inside] == WRINKLED)
    assert np.allclose(m.strain[:, inside], state.strain[:, None], atol=1e-3 * state.eps1)
    assert np.abs(m.stress[:, inside] - state.stress[:, None]).max() < 1e-3 * state.sigma1
    s1 = 0.5 * (state.stress[0] + state.stress[1]) + np.hypot(
        0.5 * (state.stress[0] - state.stress[1]), state.stress[2])
    assert s1 == pytest.approx(state.sigma1, rel=3 * panel.penalty)        # TFT as P -> 0
    assert tension_direction_degrees(result)[inside].mean() == pytest.approx(state.angle, abs=0.05)


@pytest.fixture(scope="module")
def paper_panel():
    panel = ShearedRectangle(cells_x=30, cells_y=10)
    return panel, solve_description(panel.description())


def test_paper_panel_wrinkles_at_45_degrees_with_fans_at_the_ends(paper_panel):
    """380 x 128 mm: wrinkled all through the middle at 46 degrees (its length, three
    heights, leaves the free edges' effect at 8 % of sigma_1 there); by the free edges
    the tension fans out (its direction spreads over tens of degrees)."""
    panel, result = paper_panel
    angle = tension_direction_degrees(result)
    inside = middle(result, panel, panel.height / 4)
    assert np.all(result.membrane.state[inside] == WRINKLED)
    assert abs(angle[inside].mean() - 45.0) < 2.0 and angle[inside].std() < 1.0
    x = np.asarray(result.membrane.basis.global_coordinates())
    ends = np.minimum(x[0], panel.length - x[0]) < panel.height / 2
    assert angle[ends].std() > 15.0
    r = result.reactions
    assert r["top_u"] == pytest.approx(-r["bottom_u"], rel=1e-8)          # the shear force


def test_wrinkle_estimate_satisfies_its_equations():
    """sigma_1 kappa_1 + sigma_cr kappa_2 = 0 and the wrinkles' shortening equals the
    excess transverse strain; lambda goes with sqrt(t)."""
    panel = ShearedRectangle()
    est, state = wrinkle_estimates(panel), panel.middle_state()
    lam, A, ell = est.half_wavelength, est.amplitude, est.wrinkle_length
    sigma_cr = -np.pi**2 * panel.E * panel.thickness**2 / (12 * (1 - panel.nu**2) * lam**2)
    assert state.sigma1 / ell**2 + sigma_cr / lam**2 == pytest.approx(0.0, abs=1e-12 * state.sigma1 / ell**2)
    assert np.pi**2 * A**2 / (4 * lam**2) == pytest.approx(-(state.eps2 + panel.nu * state.eps1))
    thin = wrinkle_estimates(ShearedRectangle(thickness=panel.thickness / 4))
    assert thin.half_wavelength == pytest.approx(lam / 2, rel=1e-12)
    assert est.count == pytest.approx(panel.length * np.sin(np.radians(state.angle)) / (2 * lam))
