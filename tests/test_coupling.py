"""Two-way global/local coupling on the small corner membrane of tests/test_globallocal.py:
the transfer as a linear map u_L = T u_G, the mixed model, the iterative coupling."""
import numpy as np
import pytest

from skwrinkle.globallocal import (LocalOptions, boundary_displacements, global_local,
                                   local_boundary,
                                   local_model, region_from_wrinkles)
from skwrinkle.globallocal.boundary import transfer_matrix
from skwrinkle.globallocal.coupling import (CouplingError, CouplingOptions, MembraneLocal,
                                            iterative_coupling)
from skwrinkle.globallocal.mixed import mixed_model, solve_mixed
from skwrinkle.solvers import CheckpointError
from skwrinkle.problems.corner import CornerMembrane, solve_global

SMALL = CornerMembrane.small_wrinkling()
PATCH = 50.0


@pytest.fixture(scope="module")
def global_small():
    return solve_global(SMALL, max_iter=30)


# -------------------------------------------------- (1) the transfer as a matrix

@pytest.mark.parametrize("method", ["spline", "fe"])
@pytest.mark.parametrize("density", [1, 3])
def test_the_transfer_matrix_is_the_transfer(global_small, method, density):
    """T @ u_G equals boundary_displacements to round-off, for the global solution and
    for random nodal data (the map is linear); T reproduces constant and linear fields
    (so T^T keeps the resultant and the moment of Gamma forces)."""
    region = region_from_wrinkles(global_small, 3, size=PATCH)
    boundary = local_boundary(region, global_small.membrane.element_class, density)
    T = transfer_matrix(boundary, method)
    assert T.shape == (boundary.chain.size, region.base.nvertices)
    rng = np.random.default_rng(1)
    for u in (global_small.membrane.displacement, rng.standard_normal((2, T.shape[1]))):
        reference = boundary_displacements(boundary, u, method)
        assert np.abs(T @ u.T - reference.T).max() <= 1e-14 * np.abs(reference).max()
    p = region.base.p
    chain_points = boundary.mesh.p[:, boundary.chain]
    for field, expected in ((np.ones(p.shape[1]), np.ones(boundary.chain.size)),
                            (p[0], chain_points[0]), (p[1], chain_points[1])):
        assert np.allclose(T @ field, expected, rtol=0, atol=1e-12 * p.max())
    with pytest.raises(ValueError, match="method = 'cubic' is not known"):
        transfer_matrix(boundary, "cubic")


# -------------------------------------------------- (2) the mixed model, (3) the iteration

OPTIONS = LocalOptions(density=2, size=PATCH)


@pytest.fixture(scope="module")
def local_small(global_small):
    return local_model(global_small, OPTIONS)


@pytest.fixture(scope="module")
def mixed(global_small, local_small):
    model = mixed_model(global_small, OPTIONS, local_small)
    return solve_mixed(model, rtol=1e-11)


@pytest.fixture(scope="module")
def coupled(global_small, local_small):
    steps = []
    result = iterative_coupling(global_small, local_small, CouplingOptions(tolerance=1e-10),
                                progress=steps.append)
    return result, steps


def test_the_mixed_model_is_work_consistent_and_balanced(mixed):
    """Its internal force is the gradient of its energy through X = P y (a central
    difference along a random direction), its supports carry nothing, the shell's u, v
    on Gamma are T times the membrane's, and the state is stable."""
    model, y = mixed.model, mixed.y
    f, K = model.system.internal(y)
    h = np.random.default_rng(2).standard_normal(y.size) * 1e-6
    energy = model.system.energy
    fd = (energy(y + h) - energy(y - h)) / 2
    assert abs(fd - f @ h) < 1e-6 * abs(f @ h)
    fd_K = (model.system.internal(y + h)[0] - model.system.internal(y - h)[0]) / 2
    assert np.linalg.norm(fd_K - K @ h) < 1e-5 * np.linalg.norm(K @ h)
    scale = max(SMALL.T1, SMALL.T2)
    assert max(abs(r) for r in mixed.reactions.values()) < 1e-7 * scale
    x_global, x_local = model.split(y)
    d, gamma = model.local.shell.dofs, model.local.boundary.chain
    uv = np.array([x_local[d.u[gamma]], x_local[d.v[gamma]]])
    assert np.allclose(uv, mixed.gamma_displacement, rtol=0, atol=1e-15)
    assert mixed.local.path.stable
    assert np.abs(mixed.local.w).max() > 2 * SMALL.thickness          # it wrinkles


def test_the_iteration_converges_to_the_mixed_model(coupled, mixed, local_small):
    """Gamma displacements and the wrinkle height to 1e-6 relative; one-way is the first
    iterate, and the two-way Gamma differs from it (the feedback does something)."""
    result, steps = coupled
    uv = mixed.gamma_displacement
    gap = np.abs(result.gamma_displacement - uv).max() / np.abs(uv).max()
    height, reference = np.abs(result.local.w).max(), np.abs(mixed.local.w).max()
    print(f"iterations {result.iterations}, Gamma {gap:.2e}, height "
          f"{abs(height - reference) / reference:.2e} relative to the mixed model")
    assert gap < 1e-6
    assert abs(height - reference) < 1e-6 * reference
    assert np.allclose(result.local.w_line, mixed.local.w_line, rtol=0, atol=1e-6 * reference)
    one_way = np.abs(local_small.gamma_displacement - uv).max()
    assert one_way > 1e3 * np.abs(result.gamma_displacement - uv).max()
    assert steps[0].gamma_shift_um == 0 and steps[-1].gamma_shift_um == pytest.approx(
        one_way * 1e3, rel=1e-4)
    assert result.summary()["iterations"] == result.iterations == len(steps) < 20


def test_the_converged_iterate_is_an_equilibrium_of_the_mixed_model(coupled, mixed,
                                                                     global_small):
    """MixedModel.state_of puts the iterate into the mixed unknowns: its out-of-balance
    is at the iteration's tolerance, and the mixed solution's own state maps back."""
    result, _ = coupled
    model = mixed.model
    y = model.state_of(global_small.model, result.global_x, result.local_x)
    load = np.linalg.norm(model.system.external)
    assert model.system.residual_norm(y) < 1e-8 * load
    assert model.system.residual_norm(y * 0) > 1e-3 * load             # not trivially
    assert np.allclose(model.gamma_displacement(y), result.gamma_displacement, rtol=0,
                       atol=1e-15)


def test_the_mismatch_falls_geometrically(coupled):
    """log(mismatch) against the iteration is a straight line of slope log q, q < 1:
    a fitted ratio and every step within a factor of its fit."""
    result, _ = coupled
    mismatch = np.array([s.mismatch for s in result.history])
    k = np.arange(mismatch.size)
    slope, intercept = np.polyfit(k, np.log(mismatch), 1)
    ratio = np.exp(slope)
    print(f"mismatch ratio per iteration {ratio:.3f}, from {mismatch[0]:.2e} to {mismatch[-1]:.2e}")
    assert ratio < 0.4
    assert np.all(np.abs(np.log(mismatch) - (intercept + slope * k)) < np.log(10.0))
    assert mismatch[-1] < 1e-10 < mismatch[0]


def test_the_global_elements_as_local_model_converge_in_one_iteration(global_small):
    """With the global membrane's own region elements as local model the mismatch
    vanishes at once: one iteration, the plain global solution."""
    region = region_from_wrinkles(global_small, 3, size=PATCH)
    boundary = local_boundary(region, global_small.membrane.element_class, 1)
    result = iterative_coupling(global_small, MembraneLocal(global_small, boundary),
                                CouplingOptions(tolerance=1e-9))
    assert result.iterations == 1 and result.history[0].mismatch < 1e-9
    assert np.array_equal(result.global_x, global_small.x)
    assert np.all(result.load == 0)


def test_an_extra_gamma_load_moves_the_global_solution(global_small):
    """solve_global(gamma_load=) adds a dead load: zero changes nothing, a
    self-equilibrated pair of Gamma forces stretches the membrane between them."""
    model = global_small.model
    zero = solve_global(SMALL, max_iter=30, gamma_load=np.zeros(model.ndofs))
    assert np.array_equal(zero.x, global_small.x)
    u, v = model.membrane.basis.nodal_dofs
    mesh = model.membrane.basis.mesh
    a = int(np.argmin(np.hypot(mesh.p[0] - 50, mesh.p[1] - 75)))
    b = int(np.argmin(np.hypot(mesh.p[0] - 75, mesh.p[1] - 50)))
    load = np.zeros(model.ndofs)
    load[u[a]], load[v[a]], load[u[b]], load[v[b]] = -1.0, 1.0, 1.0, -1.0
    pulled = solve_global(SMALL, max_iter=30, gamma_load=load)
    stretch = np.diff(pulled.x[[u[a], u[b]]]) - np.diff(global_small.x[[u[a], u[b]]])
    assert stretch > 0
    assert max(abs(r) for r in pulled.reactions.values()) < 1e-7


class Interrupt(Exception):
    pass


def test_resume_from_an_iteration_checkpoint_and_refusal(global_small, tmp_path):
    """Stopped after iteration 3 and resumed, the iteration ends where an uninterrupted
    one does, bit for bit; too few iterations raise CouplingError with the last iterate."""
    options = LocalOptions(density=1, size=PATCH)
    model = local_model(global_small, options)
    settings = CouplingOptions(tolerance=1e-9)
    full = iterative_coupling(global_small, model, settings)
    target = tmp_path / "coupling.npz"

    def stop(step):
        if step.iteration == 3:
            raise Interrupt
    with pytest.raises(Interrupt):
        iterative_coupling(global_small, model, settings, checkpoint=target, progress=stop)
    resumed = iterative_coupling(global_small, model, settings, checkpoint=target, resume=target)
    assert np.array_equal(resumed.local_x, full.local_x)
    assert np.array_equal(resumed.global_x, full.global_x)
    assert [s.mismatch for s in resumed.history] == [s.mismatch for s in full.history]
    with pytest.raises(CheckpointError, match="cannot resume"):
        iterative_coupling(global_small, model, CouplingOptions(tolerance=1e-6), resume=target)
    with pytest.raises(CouplingError, match="did not converge in 2 iterations") as error:
        iterative_coupling(global_small, model, CouplingOptions(max_iterations=2))
    assert len(error.value.state.history) == 2 and error.value.table == list(error.value.state.history)


def test_global_local_runs_each_coupling(global_small):
    """LocalOptions(coupling=...) through global_local: the one-way summary has no
    coupling entry, the two-way ones say what they did, and they agree: Gamma to 1e-4;
    the heights to 1 % only, as this coarse LM1 has two stable post-buckled states
    that close (lowest tangent eigenvalue 0.011), and the iteration, from the one-way
    state, and the mixed model, from the flat one, end in different ones (measured:
    74.98 against 75.11 um, 0.19 %; LM2 above agrees to 1e-10)."""
    results = {c: global_local(global_small, LocalOptions(density=1, size=PATCH, coupling=c))
               for c in ("one-way", "mixed", "iterative")}
    summaries = {c: r.summary() for c, r in results.items()}
    assert "coupling" not in summaries["one-way"] and results["one-way"].two_way is None
    mixed, iterative = summaries["mixed"]["coupling"], summaries["iterative"]["coupling"]
    assert mixed["kind"] == "mixed" and iterative["kind"] == "iterative"
    assert 1 < iterative["iterations"] == len(iterative["mismatch_history"])
    assert iterative["mismatch"] <= CouplingOptions().tolerance
    assert iterative["gamma_shift_um"] == pytest.approx(mixed["gamma_shift_um"], rel=1e-4)
    heights = {c: s["max_wrinkle_height_um"] for c, s in summaries.items()}
    assert heights["iterative"] == pytest.approx(heights["mixed"], rel=1e-2)
    assert heights["one-way"] != pytest.approx(heights["mixed"], rel=3e-2)
