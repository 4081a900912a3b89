"""Two-way coupling with the MITC4 local shell (quads) on the small corner membrane of
tests/test_coupling.py: the iteration converges to the mixed model, through
LocalOptions(shell="mitc4", coupling=...) and global_local, as with the DKT."""
import numpy as np
import pytest

from skwrinkle.globallocal import (LocalOptions, boundary_displacements, global_local,
                                   local_boundary, local_model, region_from_wrinkles,
                                   solve_local)
from skwrinkle.globallocal.boundary import transfer_matrix
from skwrinkle.globallocal.coupling import (CouplingError, CouplingOptions, ShellLocal,
                                            iterative_coupling)
from skwrinkle.globallocal.mixed import mixed_model, solve_mixed
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.shell import MESH_ELEMENT

SMALL = CornerMembrane.small_wrinkling()
PATCH = 50.0


@pytest.fixture(scope="module")
def global_small():
    return solve_global(SMALL, max_iter=30)


@pytest.mark.parametrize("density", [1, 3])
def test_the_transfer_matrix_is_the_transfer_on_quads(global_small, density):
    """T @ u_G equals boundary_displacements on the MITC4's quad local mesh too."""
    region = region_from_wrinkles(global_small, 3, size=PATCH)
    boundary = local_boundary(region, global_small.membrane.element_class, density,
                              MESH_ELEMENT["mitc4"])
    u = global_small.membrane.displacement
    for method in ("spline", "fe"):
        reference = boundary_displacements(boundary, u, method)
        T = transfer_matrix(boundary, method)
        assert np.abs(T @ u.T - reference.T).max() <= 1e-14 * np.abs(reference).max()


@pytest.fixture(scope="module")
def coupled(global_small):
    """LM2 with MITC4, seed 1: the mixed model and the iteration through global_local.
    (With seed 0 the iteration, from the one-way state, ends in the mirror image
    w -> -w of the mixed model's state, another equilibrium of it that the imperfection
    of 1e-4 t barely tells apart: Gamma 1.1e-7, height 2.9e-6 relative.)"""
    return {c: global_local(global_small, LocalOptions(density=2, size=PATCH, seed=1,
                                                       shell="mitc4", coupling=c),
                            coupling=CouplingOptions(tolerance=1e-10) if c == "iterative"
                            else None, **({"rtol": 1e-11} if c == "mixed" else {}))
            for c in ("mixed", "iterative")}


def test_the_mitc4_iteration_converges_to_the_mixed_model(coupled, global_small):
    """Gamma displacements, wrinkle height and w along AA' to 1e-6 relative; the
    iterate is an equilibrium of the mixed model; both are wrinkled, and Gamma moved
    from the one-way transfer."""
    mixed, iterative = coupled["mixed"].two_way, coupled["iterative"].two_way
    uv = mixed.gamma_displacement
    gap = np.abs(iterative.gamma_displacement - uv).max() / np.abs(uv).max()
    height, reference = np.abs(iterative.local.w).max(), np.abs(mixed.local.w).max()
    print(f"MITC4 LM2: {iterative.iterations} iterations, Gamma {gap:.2e}, height "
          f"{abs(height - reference) / reference:.2e} relative, {reference * 1e3:.2f} um")
    assert gap < 1e-6 and abs(height - reference) < 1e-6 * reference
    assert np.abs(iterative.local.w_line - mixed.local.w_line).max() < 1e-6 * reference
    assert reference > 2 * SMALL.thickness and mixed.local.path.stable
    model = mixed.model
    y = model.state_of(global_small.model, iterative.global_x, iterative.local_x)
    assert model.system.residual_norm(y) < 1e-8 * np.linalg.norm(model.system.external)
    one_way = np.abs(model.local.gamma_displacement - uv).max()
    assert one_way > 1e3 * np.abs(iterative.gamma_displacement - uv).max()
    summary = coupled["iterative"].summary()
    assert summary["coupling"]["kind"] == "iterative"
    assert summary["coupling"]["iterations"] == iterative.iterations


def test_the_coarse_mitc4_two_way_state_is_flat_and_the_iteration_reaches_it(global_small):
    """LM1 with MITC4: the one-way shell wrinkles, but the mixed model's state is flat
    (the feedback moves Gamma and leaves the coarse quads below their buckling load;
    stable). The iteration, from the wrinkled one-way state, reaches the same flat
    state with the stabilised re-solves; with Newton's it stops, as a fall of the
    wrinkles counts there as a jump to the flat branch (why two-way MITC4 was refused
    before)."""
    options = LocalOptions(density=1, size=PATCH, shell="mitc4")
    model = local_model(global_small, options)
    one_way = solve_local(model)
    mixed = solve_mixed(mixed_model(global_small, options, model), rtol=1e-11)
    assert np.abs(one_way.w).max() > SMALL.thickness
    assert np.abs(mixed.local.w).max() < 1e-3 * np.abs(one_way.w).max() and mixed.local.path.stable
    result = iterative_coupling(global_small, ShellLocal(model, solved=one_way),
                                CouplingOptions(tolerance=1e-10))
    uv = mixed.gamma_displacement
    assert np.abs(result.gamma_displacement - uv).max() < 1e-6 * np.abs(uv).max()
    assert np.abs(result.local.w).max() == pytest.approx(np.abs(mixed.local.w).max(), rel=1e-6)
    with pytest.raises(CouplingError, match="a jump towards the flat branch"):
        iterative_coupling(global_small, ShellLocal(model, solved=one_way, continuation="newton"),
                           CouplingOptions(tolerance=1e-10))
