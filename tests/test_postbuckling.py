r"""Post-buckling of the simply supported square plate under end shortening
(:mod:`skwrinkle.problems.plate`, VERIFICATION.md §3), solved with the stabilised load
stepping (DESIGN.md §4.6, issue 5 item 3), against Koiter's initial post-buckling (the
one-term Marguerre solution). Checked two ways:

1. its *slopes* at the bifurcation, on the buckled branch traced back by Newton from
   the stabilised state to :math:`1.02\text{–}1.10\,\varepsilon_{cr}`: within 2 %
   (:math:`d\bar\sigma/d\varepsilon`) and 3 % (:math:`dW^2/d\varepsilon`); measured
   on this 16 x 16 mesh 1.0 % and 1.8 %, on 32 x 32 0.05 % and 0.8 %;
2. the final state at :math:`\varepsilon = 2.5\,\varepsilon_{cr}` against the one-term
   values within 2 % (stress) and 4 % (deflection): there the higher modes matter,
   and converged meshes (8, 16, 32, 64 per side, extrapolated) put the exact von
   Kármán solution at :math:`\bar\sigma/\sigma_{cr}` = 1.728 (one term: 1.75, -1.3 %)
   and W/t = 1.447 (one term: 1.482, -2.4 %).

The other checks: a perfect plate past buckling is reported unstable; the same seed
gives the same numbers bit for bit; the stabilisation energy stays under its
tolerance; halving the imperfection, or seeding the first buckling mode instead of
random heights, leaves the buckled state unchanged up to the side it buckles to
(max |w_a - w_b| / max |w|: measured 4.5e-6 for half the imperfection and 5.3e-5 for
the eigenmode; tolerance 1e-3, as the imperfection perturbs the stable branch by
O(w0/W) ~ 1e-4).
"""
import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp

from skwrinkle.imperfections import eigenmode_imperfection
from skwrinkle.materials import Elastic
from skwrinkle.problems.plate import (EPS_CR, FINAL_STRAIN_OVER_CRITICAL, IMPERFECTION,
                                      MATERIAL, MESH_REFINEMENTS, NU, SEED, SIDE, SIGMA_CR,
                                      STEPPING, THICKNESS, YOUNG, marguerre_deflection_squared,
                                      marguerre_stress, plate_mesh, random_plate, square_plate,
                                      stabilised_path)
from skwrinkle.shell import linear_buckling, shell_model, uniform_stress
from skwrinkle.solvers import (LinearSolver, Stabilisation, UnstableEquilibriumWarning,
                               least_stable_damping, load_stepping, newton, trust_region_newton)


def relative_difference(plate, y_a, y_b) -> float:
    """max |w_a - s w_b| / max |w_a| over the vertices, with s = ±1 the sign that
    aligns the two (a buckle up and a buckle down are the same state)."""
    w_a = plate.full(y_a)[plate.model.dofs.w]
    w_b = plate.full(y_b)[plate.model.dofs.w]
    s = 1.0 if w_a @ w_b >= 0 else -1.0
    return float(np.abs(w_a - s * w_b).max() / np.abs(w_a).max())


@pytest.fixture(scope="module")
def imperfect():
    plate = random_plate()
    return plate, stabilised_path(plate, keep_states=True)


@pytest.fixture(scope="module")
def halved():
    plate = random_plate(0.5 * IMPERFECTION)
    return plate, stabilised_path(plate)


@pytest.fixture(scope="module")
def eigenmode():
    flat = square_plate()
    modes = linear_buckling(flat.model, uniform_stress(flat.model, Nxx=-1.0), flat.fixed, k=2,
                            part="bending")
    plate = square_plate(eigenmode_imperfection(modes, IMPERFECTION * THICKNESS))
    return plate, stabilised_path(plate), modes


# ---------------------------------------------------------------------------- the buckled state

def test_stabilised_solver_leaves_the_flat_branch_for_a_stable_buckled_state(imperfect):
    plate, path = imperfect
    W = np.array([abs(plate.centre_deflection(y)) for y in path.states])
    strain_ratio = path.load_factors * FINAL_STRAIN_OVER_CRITICAL
    print(path.format_table())
    # flat (the imperfection amplified by 1/(1 - eps/eps_cr)) well before buckling ...
    assert np.all(W[strain_ratio < 0.9] < 1e-2 * THICKNESS)
    # ... buckled at the end, in a true static equilibrium that is stable
    assert path.table[-1].note == "static" and path.damping[-1] == 0.0
    assert plate.system.residual_norm(path.x) <= 1e-6 * SIGMA_CR * SIDE * THICKNESS
    assert path.stable
    assert path.stability.negative_eigenvalues == 0 and path.stability.eigenvalues[0] > 0
    assert W[-1] > THICKNESS


def test_final_state_against_the_one_term_solution(imperfect):
    plate, path = imperfect
    W = abs(plate.centre_deflection(path.x)) / THICKNESS
    stress = plate.mean_stress(path.x) / SIGMA_CR
    W_ref = np.sqrt(marguerre_deflection_squared(FINAL_STRAIN_OVER_CRITICAL))
    stress_ref = marguerre_stress(FINAL_STRAIN_OVER_CRITICAL)
    print(f"eps = {FINAL_STRAIN_OVER_CRITICAL} eps_cr: sigma/sigma_cr = {stress:.4f} (one term "
          f"{stress_ref:.4f}, {100 * (stress / stress_ref - 1):+.2f} %), W/t = {W:.4f} (one term "
          f"{W_ref:.4f}, {100 * (W / W_ref - 1):+.2f} %)")
    assert abs(stress / stress_ref - 1) < 0.02
    assert abs(W / W_ref - 1) < 0.04


def test_initial_post_buckling_slopes_are_koiters(imperfect):
    """Trace the buckled branch back towards the bifurcation with plain Newton (true
    equilibria) and compare the secant slopes with the exact asymptotic ones."""
    plate, path = imperfect
    ratios = (2.0, 1.5, 1.25, 1.1, 1.05, 1.02)
    y, stress, W2 = path.x, {}, {}
    solver = LinearSolver("scipy")
    for ratio in ratios:
        result = newton(plate.system, y, ratio / FINAL_STRAIN_OVER_CRITICAL, solver=solver)
        assert result.converged, ratio
        y = result.x
        stress[ratio] = plate.mean_stress(y) / SIGMA_CR
        W2[ratio] = (plate.centre_deflection(y) / THICKNESS) ** 2
    assert W2[1.02] > 0.5 * marguerre_deflection_squared(1.02)          # still buckled
    stress_slope = (stress[1.1] - stress[1.02]) / (1.1 - 1.02)
    W2_slope = (W2[1.1] - W2[1.02]) / (1.1 - 1.02)
    W2_ref = 4.0 / (3.0 * (1.0 - NU**2))             # d(W/t)^2 / d(eps/eps_cr), Koiter
    print(f"d(sigma/sigma_cr)/d(eps/eps_cr) = {stress_slope:.4f} (Koiter 0.5), "
          f"d(W/t)^2/d(eps/eps_cr) = {W2_slope:.4f} (Koiter {W2_ref:.4f})")
    assert abs(stress_slope / 0.5 - 1) < 0.02
    assert abs(W2_slope / W2_ref - 1) < 0.03


def test_stabilisation_energy_stays_under_its_tolerance(imperfect):
    _, path = imperfect
    tolerance = Stabilisation().energy_tolerance
    accepted = [row for row in path.table if row.accepted and row.strain_energy > 0]
    ratios = np.array([row.energy_ratio for row in accepted])
    print(f"stabilisation / strain energy: max {ratios.max():.4f}, final {ratios[-1]:.4f} "
          f"(tolerance {tolerance})")
    assert path.stabilisation_energy[-1] > 0                  # the damping did work ...
    assert ratios.max() <= tolerance                          # ... but little
    assert not any("ratio over tolerance" in row.note for row in path.table)


def test_accepting_indefinite_increments_reaches_the_same_buckled_state(imperfect):
    """ABAQUS's way (no cut back for an indefinite damped tangent): the long increments
    carry the plate past buckling on its flat, unstable branch; the settle stage lets the
    mode grow at the final load and the plate ends in the state the cut-back run
    follows to (1e-5 of the deflection), with fewer loading increments."""
    plate, strict = imperfect
    path = load_stepping(plate.system, stabilisation=Stabilisation(accept_indefinite_below=np.inf),
                         solver=LinearSolver("scipy"), **STEPPING)
    notes = [row.note for row in path.table]
    assert any("damped tangent indefinite, accepted" in n for n in notes)
    assert not any(n == "cut back: damped tangent indefinite" for n in notes)
    assert any(n.startswith("cut back: damped tangent indefinite") for n in
               [row.note for row in strict.table])
    loading = [r for r in path.table if r.increment > 0]
    assert len(loading) < len([r for r in strict.table if r.increment > 0])
    assert path.stable and path.table[-1].note == "static"
    assert relative_difference(plate, strict.x, path.x) < 1e-5


def test_gradient_damping_bounds_the_growth_rate_of_a_compressed_thin_plate():
    """A flat 10 um plate under biaxial compression N (far past buckling): the damped
    step (c/dtau) D + K is stable for c/dtau above the fastest growth rate. With the
    lumped M* alone it is never stable when N > ~D/h^2 (waves of the slopes, which carry
    no mass, grow undamped); with M* + l^2 G the rate is N/(t l^2) (the bound of the
    continuum, (N k^2 - D k^4)/(t (1 + l^2 k^2)) < N/(t l^2)) on both meshes."""
    thin, N, solver = Elastic(3500.0, 0.3, 0.01), 0.1, LinearSolver("scipy")
    rates = {}
    for refinements in (2, 3):
        model = shell_model(plate_mesh(refinements), thin)
        K = (model.material_stiffness()
             + model.geometric_stiffness(uniform_stress(model, -N, -N))).tocsr()
        free = np.setdiff1d(model.dofs.bending, model.dofs.w[model.mesh.boundary_nodes()])
        M, G = sp.diags(model.lumped_mass()).tocsr(), model.deflection_gradient()
        for length in (0.0, 5.0, 20.0):
            rates[refinements, length] = least_stable_damping(K, M + length**2 * G, free,
                                                                solver=solver)
    print({k: f"{v:.4g}" for k, v in rates.items()})
    assert rates[2, 0.0] == rates[3, 0.0] == np.inf
    for length in (5.0, 20.0):
        bound = N / (thin.t * length**2)
        for refinements in (2, 3):
            assert rates[refinements, length] == pytest.approx(bound, rel=0.03)


def test_gradient_damping_reaches_the_same_buckled_plate(imperfect):
    """Damping with M* + l^2 G instead of M* ends on the same buckled plate, up to the
    side it buckles to: on the same side the same equilibrium (deflections within 1e-5
    of the largest), on the other the mirror image, which the random imperfection of
    height w0 breaks by O(w0/W) (within w0/W; measured 1.8e-5 against 6.9e-5)."""
    plate, strict = imperfect
    T = plate.tied.T
    system = dataclasses.replace(plate.system,
                                 gradient=T.T @ plate.model.deflection_gradient() @ T)
    path = load_stepping(system, stabilisation=Stabilisation(gradient_length=10.0),
                         solver=LinearSolver("scipy"), **STEPPING)
    assert path.stable and path.table[-1].note == "static"
    w_strict, w = (plate.full(y)[plate.model.dofs.w] for y in (strict.x, path.x))
    same_side = w_strict @ w > 0
    bound = 1e-5 if same_side else IMPERFECTION * THICKNESS / np.abs(w_strict).max()
    difference = relative_difference(plate, strict.x, path.x)
    print(f"{'same' if same_side else 'other'} side, {difference:.3g} apart (bound {bound:.3g})")
    assert difference < bound
    with pytest.raises(ValueError, match="gradient_length > 0 needs system.gradient"):
        load_stepping(plate.system, stabilisation=Stabilisation(gradient_length=10.0))


def test_trust_region_newton_at_the_full_shortening_finds_the_same_buckled_plate(imperfect):
    """No load path at all: from the flat, imperfect plate at 2.5 times the critical
    shortening (the tangent indefinite there), the trust region reaches the state the
    stabilised load stepping ends in, or the plate's equilibrium on the other side: the
    one plain Newton finds from the mirror image (w and slopes negated) of the stepped
    state; the imperfection puts the two sides about 2e-5 of the height apart. (It
    first converges on the nearly flat equilibrium of the imperfect plate, a saddle,
    and leaves it along its most unstable mode.)"""
    plate, stepped = imperfect
    system = plate.system
    flat = np.zeros(system.ndofs)
    flat[system.fixed] = system.prescribed
    K = sp.csr_matrix(system.internal(flat)[1])[system.free][:, system.free]
    negative = LinearSolver("scipy").factorize(K).negative_pivots
    assert negative > 0
    res = trust_region_newton(system, flat, damping=system.mass, solver=LinearSolver("scipy"))
    print(f"flat start: {negative} negative pivots; {len(res.residuals) - 1} updates, "
          f"{res.factorisations} factorisations")
    assert res.converged and res.negative_pivots == 0
    assert relative_difference(plate, stepped.x, res.x) < 1e-4      # either side: 2e-5 apart
    assert abs(plate.mean_stress(res.x) / plate.mean_stress(stepped.x) - 1) < 1e-6
    same_side = plate.centre_deflection(res.x) * plate.centre_deflection(stepped.x) > 0
    if same_side:
        reference = stepped.x
    else:
        flip = np.ones(plate.model.ndofs)
        flip[plate.model.dofs.bending] = -1.0
        mirrored = np.sign(plate.tied.T.T @ flip) * stepped.x
        other = newton(system, mirrored, rtol=1e-10, solver=LinearSolver("scipy"))
        assert other.converged
        reference = other.x
    assert relative_difference(plate, reference, res.x) < 1e-7      # measured 2.9e-9


# ---------------------------------------------------------------------------- the flat trap

def test_perfect_plate_past_buckling_is_reported_unstable():
    # on the 8 x 8 mesh: the check is about detection, and the stabilised run of a
    # perfect plate is long (its damped tangent keeps the increments small while
    # nothing can grow)
    plate = square_plate(refinements=MESH_REFINEMENTS - 1)
    with pytest.warns(UnstableEquilibriumWarning, match="not a stable equilibrium"):
        plain = load_stepping(plate.system, increment=0.25, check_stability=True,
                              solver=LinearSolver("scipy"))
    with pytest.warns(UnstableEquilibriumWarning, match="not a stable equilibrium"):
        damped = stabilised_path(plate)
    # eps = 2.5 eps_cr is past the first (eps_cr) and second (1.5625 eps_cr) critical
    # strains of the square: the flat state has two negative tangent eigenvalues
    for path in (plain, damped):
        assert np.all(plate.full(path.x)[plate.model.dofs.w] == 0.0)     # nothing to grow
        # uniaxial: S_xx = E E_xx with the Green strain E_xx = -eps + eps^2/2, and the
        # edge force is the first Piola stress S_xx (1 - eps)
        eps = FINAL_STRAIN_OVER_CRITICAL * EPS_CR
        uniaxial = YOUNG * eps * (1 - eps / 2) * (1 - eps)
        assert plate.mean_stress(path.x) == pytest.approx(uniaxial, rel=1e-9)
        assert not path.stable and path.stability.eigenvalues[0] < 0
        assert path.stability.negative_eigenvalues == 2
    print(f"perfect plate: plain Newton {plain.stability}; stabilised {damped.stability}")


# ---------------------------------------------------------------------------- imperfections

def test_same_seed_gives_bit_identical_results(imperfect):
    plate, path = imperfect
    again = stabilised_path(random_plate(), keep_states=True)
    assert np.array_equal(plate.model.w0, random_plate().model.w0)
    assert np.array_equal(again.x, path.x)
    assert len(again.table) == len(path.table)
    for a, b in zip(again.table, path.table):
        assert (a.load_factor, a.iterations, a.residual, a.damping, a.strain_energy,
                a.stabilisation_energy) == (b.load_factor, b.iterations, b.residual, b.damping,
                                            b.strain_energy, b.stabilisation_energy)
    assert np.array_equal(again.stability.eigenvalues, path.stability.eigenvalues)
    other = random_plate(seed=SEED + 1)
    assert not np.array_equal(other.model.w0, plate.model.w0)


def test_halving_the_imperfection_leaves_the_buckled_state(imperfect, halved):
    plate, path = imperfect
    half_plate, half = halved
    assert half.stable
    difference = relative_difference(plate, path.x, half.x)
    W, W_half = plate.centre_deflection(path.x), half_plate.centre_deflection(half.x)
    stress, stress_half = plate.mean_stress(path.x), half_plate.mean_stress(half.x)
    print(f"imperfection 1e-4 t vs 0.5e-4 t: max |dw| / max |w| = {difference:.2e}, "
          f"W {W:.6f} vs {W_half:.6f}, sigma {stress:.6f} vs {stress_half:.6f}")
    # the same state up to the side it buckles to (which the lag of the stabilised path
    # may decide when the seed's first-mode content is small)
    assert difference < 1e-3
    assert abs(abs(W_half / W) - 1) < 1e-3 and abs(stress_half / stress - 1) < 1e-3


def test_eigenmode_imperfection_gives_the_same_buckled_state(imperfect, eigenmode):
    plate, path = imperfect
    mode_plate, mode_path, modes = eigenmode
    # the seeded field is the first mode, scaled to max |w0| = 1e-4 t
    assert np.abs(mode_plate.model.w0[0]).max() == pytest.approx(IMPERFECTION * THICKNESS)
    k = modes.load_factors[0] / (np.pi**2 * MATERIAL.bending_stiffness / SIDE**2)
    assert abs(k / 4.0 - 1) < 0.01
    assert mode_path.stable
    difference = relative_difference(plate, path.x, mode_path.x)
    stress, stress_mode = plate.mean_stress(path.x), mode_plate.mean_stress(mode_path.x)
    print(f"random vs eigenmode imperfection: max |dw| / max |w| = {difference:.2e}, "
          f"sigma {stress:.6f} vs {stress_mode:.6f}")
    assert difference < 1e-3 and abs(stress_mode / stress - 1) < 1e-3
