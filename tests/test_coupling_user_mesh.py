"""Two-way coupling on a user's Gmsh mesh: the coarse trapezoid of
tests/test_case_user_mesh.py (a pin in its largest wrinkled region, a clamped foot, a
point force at the peak), its largest region coupled by the iteration through
global_local. A membrane wrinkled this coarsely has several post-buckled equilibria, and
the mixed model's load stepping need not reach the one the iteration's path does: what
must hold on every branch is that the converged iterate is an equilibrium of the mixed
model."""
import numpy as np

from skwrinkle.casefile import read_case
from skwrinkle.globallocal import LocalOptions, global_local
from skwrinkle.globallocal.mixed import mixed_model
from skwrinkle.problems.description_model import solve_description

from test_case_user_mesh import coarse_trapezoid


def test_the_iterate_is_an_equilibrium_of_the_mixed_model_on_a_user_mesh(tmp_path):
    case = read_case(coarse_trapezoid(tmp_path))
    result = solve_description(case.problem, increment=0.25, max_iter=30)
    options = LocalOptions(density=1, region=0, coupling="iterative")
    run = global_local(result, options)
    coupled = run.two_way
    assert [c.number for c in run.local.parts.lines] == [1]        # the pin is local
    assert coupled.history[-1].mismatch < 1e-8 and coupled.iterations < 40
    model = mixed_model(result, options, run.local)
    y = model.state_of(result.model, coupled.global_x, coupled.local_x)
    load = np.linalg.norm(model.system.external)
    residual = model.system.residual_norm(y)
    one_way = model.system.residual_norm(model.state_of(result.model, result.x, coupled.local_x))
    print(f"iterations {coupled.iterations}, mixed residual {residual / load:.2e} of the load")
    assert residual < 1e-6 * load
    assert one_way > 1e3 * residual                # the global membrane moved
    assert np.abs(coupled.local.w).max() > 10 * case.problem.thickness   # it wrinkles
