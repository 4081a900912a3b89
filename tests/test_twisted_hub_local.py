"""The thin twisted hub's ring through the local stage (issue 19, item 4), at 16 rings: a
taut ring's local shell reproduces the global membrane and stays flat; the wrinkled ring's
shell has spiral wrinkles, as many round the middle of the ring as the strip model allows
and along the tension-field direction."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from skwrinkle.casefile import read_case
from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.globallocal.region import LocalRegion, wrinkled_regions
from skwrinkle.postprocess import Line
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.twisted_hub import spiral_estimate, thin_hub

SPEC = importlib.util.spec_from_file_location(
    "twisted_hub_local", Path(__file__).resolve().parents[1] / "figures" / "twisted_hub_local.py")
FIGURE = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(FIGURE)


def test_the_example_is_the_thin_hub():
    example = Path(__file__).resolve().parents[1] / "examples" / "twisted_hub_thin.toml"
    assert read_case(example).problem == thin_hub()


def test_a_taut_ring_reproduces_the_global_membrane():
    hub = thin_hub(radial_divisions=8)
    hub = thin_hub(radial_divisions=8, torque=0.5 * hub.onset_torque)
    assert hub.tension_field().L == hub.R_in                        # taut: no wrinkles
    result = solve_description(hub.description())
    mesh = result.membrane.mesh
    radius = np.hypot(*mesh.p[:, mesh.t].mean(axis=1))
    ring = np.flatnonzero(radius < hub.R_in + 0.3 * (hub.R_out - hub.R_in))
    line = Line((hub.R_in, 0.0), (hub.R_in + 5.0, 0.0), 51)
    region = LocalRegion(mesh, ring, section=line)
    local = solve_local(local_model(result, LocalOptions(density=1), region=region),
                        solver="scipy")
    shell = local.shell
    at = np.array([np.argmin(np.hypot(*(mesh.p - q[:, None]))) for q in shell.mesh.p.T])
    same = np.hypot(*(mesh.p[:, at] - shell.mesh.p)) < 1e-9         # the global nodes
    u_global = result.membrane.displacement[:, at[same]]
    u_local = np.array([local.x[shell.dofs.u], local.x[shell.dofs.v]])[:, same]
    error = np.abs(u_local - u_global).max() / np.abs(u_global).max()
    assert error < 0.02
    assert np.abs(local.w).max() <= 2e-4 * hub.thickness            # the seed, not grown
    assert local.path.stable


def test_the_wrinkled_ring_has_spiral_wrinkles():
    hub = thin_hub(radial_divisions=16)
    result = solve_description(hub.description())
    region = wrinkled_regions(result)[0]
    local = solve_local(local_model(result, LocalOptions(density=1), region=region),
                        solver="scipy")
    estimate = spiral_estimate(hub)
    _, w = FIGURE.w_on_circle(local, estimate.r)
    # at least half the strip model's waves (its energy is flat within a factor 2 of the
    # wavelength): 2 sign changes a wave
    assert FIGURE.sign_changes(w) >= estimate.count
    assert np.abs(w).max() > 100 * 1e-4 * hub.thickness             # grown from the seed
    crest = FIGURE.spiral_angle(local, estimate.r, 0.25)
    assert crest == pytest.approx(estimate.angle, abs=np.radians(5))
    assert local.path.stable
