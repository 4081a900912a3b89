"""Bad input to the thin twisted hub's spiral estimates: one clear error each, naming the
parameter and what is allowed. The rows regenerate the README's table of refusals."""
import pytest
from refusals import Refusal

from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.twisted_hub import spiral_estimate, thin_hub, transverse_excess

CATEGORY = "Twisted-hub spiral estimates"
HUB = thin_hub(radial_divisions=4)


def _excess(band):
    return lambda: transverse_excess(solve_description(HUB.description()), HUB, 6.0, band)


REFUSALS = [
    Refusal(CATEGORY, "the spiral estimate of a taut hub",
            lambda: spiral_estimate(thin_hub(torque=0.5 * HUB.onset_torque)), ValueError,
            r"torque = .* N mm does not wrinkle this hub \(onset"),
    Refusal(CATEGORY, "the spiral estimate outside the wrinkled ring",
            lambda: spiral_estimate(HUB, r=20.0), ValueError,
            r"r = 20.0 is not allowed: inside the wrinkled ring \[5, 7.6"),
    Refusal(CATEGORY, "wrinkles reaching beyond the rim",
            lambda: spiral_estimate(HUB, outer=30.0), ValueError,
            r"outer = 30.0 is not allowed: in \(5, 25\] mm"),
    Refusal(CATEGORY, "a strain band with no quadrature point",
            _excess(1e-6), ValueError, r"band = 1e-06 mm holds no quadrature point"),
    Refusal(CATEGORY, "a thin hub's description with a negative thickness",
            lambda: thin_hub(thickness=-0.025).description(), ValueError,
            r"t = -0.025 is not allowed: t must lie in \(0.0, inf\) \(thickness in mm\)"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category == CATEGORY
    with pytest.raises(row.error, match=row.match):
        row.call()


def test_the_wrinkles_take_up_hoop_strain_only_in_the_ring():
    """-(eps2 + nu eps1) = -(1 - nu^2) sigma2/E: positive where the membrane wrinkles
    (sigma2 of the elastic trial < 0), negative in the taut biaxial zone."""
    hub = thin_hub(radial_divisions=8)
    result = solve_description(hub.description())
    assert transverse_excess(result, hub, 6.3, 2.5) > 0 > transverse_excess(result, hub, 20.0, 2.5)
