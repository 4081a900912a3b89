"""The sheared rectangle's middle as a local model (issue 19, item 4; the figure script
figures/sheared_rectangle_local.py at its smallest): Gamma is the two lines across the
panel, the clamped edges keep their prescribed shear and pre-stretch by name, and the
local and the conventional shell both buckle along the middle section. (At 12 x 4 cells
the wrinkles, 12 mm long waves, are not resolved: the two shells agree on nothing finer;
figures/README.md has the numbers at larger sizes.)"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "figures"))
from sheared_rectangle_local import middle_region, middle_section, run  # noqa: E402

from skwrinkle.globallocal import LocalOptions, local_model  # noqa: E402
from skwrinkle.problems.description_model import solve_description  # noqa: E402
from skwrinkle.problems.sheared_rectangle import ShearedRectangle  # noqa: E402

PANEL = ShearedRectangle(cells_x=12, cells_y=4)


def test_the_middle_region_holds_the_clamps_by_name():
    result = solve_description(PANEL.description())
    model = local_model(result, LocalOptions(density=1, section=middle_section(PANEL)),
                        region=middle_region(result, PANEL))
    boundary, mesh = model.boundary, model.shell.mesh
    assert [closed for *_, closed in boundary.parts] == [False, False]  # two lines across
    x = mesh.p[0, boundary.chain]
    assert set(np.round(x, 9)) == {0.25 * PANEL.length, 0.75 * PANEL.length}
    d, system = model.shell.dofs, model.system
    value = dict(zip(system.fixed.tolist(), system.prescribed.tolist()))
    top = np.unique(mesh.facets[:, mesh.boundaries["top"]])
    bottom = np.unique(mesh.facets[:, mesh.boundaries["bottom"]])
    inner = top[~np.isin(top, boundary.chain)]                   # not Gamma's end nodes
    assert inner.size and all(value[k] == PANEL.shear for k in d.u[inner])
    assert all(value[k] == PANEL.prestretch for k in d.v[inner])
    assert all(value[k] == 0.0 for k in np.concatenate([d.u[bottom], d.v[bottom], d.w[top]]))
    assert model.parts.lines == ()


def test_the_local_and_the_conventional_middle_both_wrinkle():
    numbers = run(PANEL, 1, "scipy")
    numbers.pop("_profiles")
    t_um = PANEL.thickness * 1e3
    for name in ("local", "conventional"):
        row = numbers[name]
        assert row["stable"] and row["max_height_section_um"] > 10 * t_um    # w >> t: buckled
        assert row["count_section"] >= 2
    assert numbers["gamma_pieces"] == 2 and numbers["local"]["dofs"] < numbers["conventional"]["dofs"]
