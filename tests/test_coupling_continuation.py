"""The local re-solve of the two-way iteration (skwrinkle.globallocal.continuation): the
Gamma change taken by the stabilised load stepping from the last converged state, on
the small corner membrane of tests/test_coupling.py (LM2, 50 mm patch)."""
import warnings

import numpy as np
import pytest

from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.globallocal.continuation import continue_to, gamma_ramp
from skwrinkle.globallocal.coupling import CouplingOptions, ShellLocal, iterative_coupling
from skwrinkle.globallocal.local import with_gamma_displacements
from skwrinkle.globallocal.mixed import mixed_model, solve_mixed
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.solvers import Stabilisation, linear_solver, newton, stability

SMALL = CornerMembrane.small_wrinkling()
OPTIONS = LocalOptions(density=2, size=50.0)
#: the stabilisation of the paper-size runs (figures/two_way_coupling.py)
PAPER_STABILISATION = Stabilisation(max_damping_increases=0, energy_extrapolation="linear",
                                    gradient_length=2.0, negative_curvature_modes=16,
                                    newton_rate_check=8)


@pytest.fixture(scope="module")
def setting():
    g = solve_global(SMALL, max_iter=30)
    model = local_model(g, OPTIONS)
    one_way = solve_local(model)
    mixed = solve_mixed(mixed_model(g, OPTIONS, model), rtol=1e-11)
    return g, model, one_way, mixed.gamma_displacement


def _gamma_step(model, mixed_uv, factor):
    """u, v on Gamma ``factor`` times the two-way correction away from the one-way ones."""
    return model.gamma_displacement + factor * (mixed_uv - model.gamma_displacement)


def test_the_ramp_is_the_local_model_shifted(setting):
    """At load factor 1 the ramp's residual at z is the target model's at x0 + z (the
    full load held as a dead load), its Gamma values are the change, its other supports
    stay, and its energy is the potential less a constant."""
    _, model, one_way, mixed_uv = setting
    uv = _gamma_step(model, mixed_uv, 2.0)
    target, ramp = with_gamma_displacements(model, uv).system, gamma_ramp(model, one_way.x, uv)
    z = np.random.default_rng(0).standard_normal(ramp.ndofs) * 1e-4
    f_ramp, K_ramp = ramp.internal(z)
    f, K = target.internal(one_way.x + z)
    assert np.array_equal(f_ramp, f - target.external) and abs(K_ramp - K).max() == 0
    assert np.allclose(one_way.x[ramp.fixed] + ramp.prescribed, target.prescribed, rtol=0,
                       atol=1e-15)
    d, gamma = model.shell.dofs, model.boundary.chain
    on_gamma = np.isin(ramp.fixed, np.concatenate([d.u[gamma], d.v[gamma]]))
    assert np.all(ramp.prescribed[~on_gamma] == 0) and np.abs(ramp.prescribed[on_gamma]).max() > 0
    potential = target.energy(one_way.x + z) - target.external @ (one_way.x + z)
    assert ramp.energy(z) == pytest.approx(potential + target.external @ one_way.x, rel=1e-12)


def test_a_step_both_take_ends_at_the_same_state(setting):
    """A Gamma change that Newton takes at once (twice the two-way correction): the
    stabilised continuation ends where Newton does, to 1e-6 relative."""
    _, model, one_way, mixed_uv = setting
    uv = _gamma_step(model, mixed_uv, 2.0)
    plain = newton(with_gamma_displacements(model, uv).system, one_way.x, 1.0, rtol=1e-11,
                   max_iter=30)
    robust, path = continue_to(model, one_way.x, uv, rtol=1e-11, max_iter=30)
    assert plain.converged and robust.converged and path.load_factors[-1] == 1.0
    assert np.abs(robust.x - plain.x).max() < 1e-6 * np.abs(plain.x).max()


def test_a_step_newton_cannot_take_is_taken_to_a_stable_state(setting):
    """Gamma pushed back by eight times the two-way correction (about 100 um): Newton on
    the whole step does not converge, and Newton with the step halved converges onto an
    unstable equilibrium; the stabilised continuation ramps it, cut back where the
    damped tangent turns indefinite, and settles to a stable static one (the residual
    of the target model at its tolerance)."""
    _, model, one_way, mixed_uv = setting
    uv = _gamma_step(model, mixed_uv, -8.0)
    target = with_gamma_displacements(model, uv).system
    solver = linear_solver("auto")
    plain = newton(target, one_way.x, 1.0, rtol=1e-11, max_iter=30, solver=solver)
    assert not plain.converged
    halved, _ = ShellLocal(model, solver, solved=one_way, continuation="newton").resolve(
        uv, one_way.x, 1e-11)
    assert halved.converged and not stability(target, halved.x, solver=solver).stable
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # no UnstableEquilibriumWarning
        robust, path = continue_to(model, one_way.x, uv, rtol=1e-11, max_iter=30,
                                   stabilisation=PAPER_STABILISATION, solver=solver)
    assert robust.converged, robust.reason
    assert any(not row.accepted for row in path.table)                 # it was cut back
    assert target.residual_norm(robust.x) < 1e-9 * np.linalg.norm(target.external)
    assert stability(target, robust.x, solver=solver).stable
    d = model.shell.dofs
    assert np.abs(robust.x[d.w]).max() > np.abs(one_way.x[d.w]).max()  # more wrinkled


def test_the_iteration_ends_at_the_same_iterate_either_way(setting):
    """The whole iteration with the stabilised re-solves and with Newton's: the same
    converged Gamma displacements, wrinkle height and w along AA' to 1e-6 relative."""
    g, model, one_way, _ = setting
    results = {c: iterative_coupling(g, ShellLocal(model, solved=one_way, continuation=c),
                                     CouplingOptions(tolerance=1e-10))
               for c in ("stabilised", "newton")}
    a, b = results["stabilised"], results["newton"]
    scale = np.abs(b.gamma_displacement).max()
    assert np.abs(a.gamma_displacement - b.gamma_displacement).max() < 1e-6 * scale
    height = np.abs(b.local.w).max()
    assert abs(np.abs(a.local.w).max() - height) < 1e-6 * height
    assert np.abs(a.local.w_line - b.local.w_line).max() < 1e-6 * height
    print(f"iterations: stabilised {a.iterations}, newton {b.iterations}")
