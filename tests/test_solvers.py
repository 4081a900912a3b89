"""Solvers: the linear solver choice, Newton with viscosity, stabilised load
stepping on small systems with closed forms (snap-through truss, buckling column),
stability check, reproducibility, checkpoints, errors."""
import dataclasses
import json
import os

import numpy as np
import pytest
import scipy.sparse as sp

from skwrinkle.solvers import (LinearSolver, NonConvergenceError, Stabilisation, System,
                               UnstableEquilibriumWarning, available_linear_solvers,
                               least_stable_damping, linear_solver, load_stepping, newton,
                               read_checkpoint, stability, trust_region_newton)


# ---------------------------------------------------------------------------- models

class VonMisesTruss:
    """Two bars EA from (-a, 0) and (a, 0) to the apex (0, h); unknowns: the apex
    displacement (u, v). Bar force N = EA (l - L0) / L0, strain energy sum N^2 L0 / 2EA."""

    def __init__(self, a=100.0, h=20.0, EA=1000.0):
        self.a, self.h, self.EA, self.L0 = a, h, EA, np.hypot(a, h)

    def _bars(self, x):
        apex = np.array([0.0, self.h]) + x
        for support in (-self.a, self.a):
            d = apex - np.array([support, 0.0])
            yield d, np.linalg.norm(d)

    def internal(self, x):
        k = self.EA / self.L0
        f, K = np.zeros(2), np.zeros((2, 2))
        for d, length in self._bars(x):
            e = d / length
            f += k * (length - self.L0) * e
            K += k * (np.outer(e, e) + (length - self.L0) / length * (np.eye(2) - np.outer(e, e)))
        return f, sp.csr_matrix(K)

    def energy(self, x):
        return sum(0.5 * self.EA / self.L0 * (length - self.L0) ** 2 for _, length in self._bars(x))

    def load_at(self, y):
        """Downward apex load in equilibrium with the symmetric state of apex height y."""
        length = np.hypot(self.a, y)
        return -2 * self.EA / self.L0 * (length - self.L0) * y / length

    def tangent_eigenvalues_at(self, y):
        """Closed-form eigenvalues of the tangent at the symmetric state (u = 0)."""
        k, length = self.EA / self.L0, np.hypot(self.a, y)
        ex2, ey2, s = (self.a / length) ** 2, (y / length) ** 2, (length - self.L0) / length
        return np.sort(2 * k * np.array([ex2 + s * ey2, ey2 + s * ex2]))


class Column:
    """Rigid-bar column: a bar (axial stiffness EA/L) hinged at the origin with a
    rotational spring k, stress free at the angle phi0 from the vertical; unknowns:
    the tip displacement (u, v). U = EA/2L (l - L)^2 + k/2 (phi - phi0)^2."""

    def __init__(self, L=100.0, EA=1e5, k=1e3, phi0=0.0):
        self.L, self.EA, self.k, self.phi0 = L, EA, k, phi0
        self.X0 = L * np.array([np.sin(phi0), np.cos(phi0)])

    def angle_and_length(self, x):
        X = self.X0 + x
        return np.arctan2(X[0], X[1]), np.linalg.norm(X)

    def energy(self, x):
        phi, length = self.angle_and_length(x)
        return 0.5 * self.EA / self.L * (length - self.L) ** 2 + 0.5 * self.k * (phi - self.phi0) ** 2

    def internal(self, x):
        X = self.X0 + x
        phi, length = self.angle_and_length(x)
        e, t = X / length, np.array([X[1], -X[0]]) / length**2          # grad l, grad phi
        hess_l = (np.eye(2) - np.outer(e, e)) / length
        p, q = X
        hess_phi = np.array([[-2 * p * q, p * p - q * q], [p * p - q * q, 2 * p * q]]) / length**4
        ka = self.EA / self.L
        f = ka * (length - self.L) * e + self.k * (phi - self.phi0) * t
        K = (ka * (np.outer(e, e) + (length - self.L) * hess_l)
             + self.k * (np.outer(t, t) + (phi - self.phi0) * hess_phi))
        return f, sp.csr_matrix(K)

    def load_at(self, phi):
        """Axial load P of the equilibrium at the angle phi: moment k (phi - phi0) =
        P l sin(phi) with l = L - P L cos(phi) / EA, the smaller root."""
        a = self.L * np.cos(phi) * np.sin(phi) / self.EA
        b, c = -self.L * np.sin(phi), self.k * (phi - self.phi0)
        return (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)

    def length_at(self, phi, P):
        return self.L - P * self.L * np.cos(phi) / self.EA

    @property
    def critical_load(self):
        """Perfect column: k = P l on the trivial branch, l = L - P L / EA."""
        return (self.L - np.sqrt(self.L**2 - 4 * self.L * self.k / self.EA)) / (2 * self.L / self.EA)


def truss_system(energy=True):
    truss = VonMisesTruss()
    P = truss.load_at(-1.5 * truss.h)            # far, inverted state: apex at y = -1.5 h
    system = System(2, truss.internal, np.array([0.0, -P]), mass=np.ones(2),
                    energy=truss.energy if energy else None)
    return truss, P, system


def column_system(phi0=1e-4, phi=0.5, energy=True, load=None):
    column = Column(phi0=phi0)
    P = column.load_at(phi) if load is None else load
    system = System(2, column.internal, np.array([0.0, -P]), mass=np.ones(2),
                    energy=column.energy if energy else None)
    return column, P, system


def numbers(table):
    """The table without its wall-clock times."""
    return [dataclasses.replace(row, seconds=0.0) for row in table]


STEPPING = dict(increment=0.1, min_increment=1e-6, rtol=1e-10)


# ---------------------------------------------------------------------------- linear solver

def sparse_symmetric_indefinite(n=300, seed=1):
    """Diagonally dominant symmetric matrix with diagonal entries of both signs."""
    rng = np.random.default_rng(seed)
    diagonal = rng.uniform(2.0, 5.0, n) * np.where(rng.random(n) < 0.3, -1.0, 1.0)
    B = sp.random(n, n, density=0.01, random_state=seed, format="csr") * 0.1
    return (sp.diags(diagonal) + B + B.T).tocsr()


def test_unknown_linear_solver_is_refused_with_the_allowed_names():
    with pytest.raises(ValueError, match="'auto', 'pardiso', 'scipy'"):
        LinearSolver("umfpack")
    with pytest.raises(ValueError, match="symmetric"):
        LinearSolver("scipy", symmetric="sometimes")


def test_symmetry_is_detected_to_the_tolerance_and_the_upper_triangle_is_triu():
    from skwrinkle.solvers.linear import _max_abs, _upper_triangle
    A = sparse_symmetric_indefinite()
    solver = LinearSolver("scipy")
    assert solver.is_symmetric(A)
    scale = abs(A).max()
    i, j = A.nonzero()
    k = np.flatnonzero(i != j)[0]
    for size, symmetric in ((1e-11 * scale, True), (1e-9 * scale, False)):   # tolerance 1e-10
        B = A.tolil()
        B[i[k], j[k]] += size                       # same pattern, values off by ``size``
        assert solver.is_symmetric(B.tocsr()) is symmetric
    C = A.tolil()
    C[0, A.shape[0] - 1] = 1e-3                     # one entry without its mirror
    assert not solver.is_symmetric(C.tocsr())
    assert LinearSolver("scipy", symmetric=True).is_symmetric(C.tocsr())
    upper = _upper_triangle(A)
    assert (upper != sp.triu(A, format="csr")).nnz == 0 and upper.has_sorted_indices
    a, b = np.random.default_rng(0).standard_normal((2, 200_001))
    assert _max_abs(a, b, block=1000) == np.abs(a - b).max() and _max_abs(a) == np.abs(a).max()


def test_scipy_symmetric_mode_solves_and_counts_negative_pivots():
    A = sparse_symmetric_indefinite()
    b = np.arange(A.shape[0], dtype=float)
    solver = LinearSolver("scipy")
    factorisation = solver.factorise(A)
    assert factorisation.symmetric
    x = factorisation.solve(b)
    assert np.linalg.norm(A @ x - b) < 1e-10 * np.linalg.norm(b)
    expected = int(np.count_nonzero(np.linalg.eigvalsh(A.toarray()) < 0))
    assert expected > 0 and solver.inertia == expected
    stats = solver.stats
    assert (stats.factorisations, stats.symmetric_factorisations, stats.solves) == (1, 1, 1)


def test_unsymmetric_matrix_uses_lu_and_reports_no_inertia():
    A = sparse_symmetric_indefinite() + sp.eye(300, k=1) * 0.5
    b = np.ones(300)
    solver = linear_solver("scipy")                 # old entry point: callable solve(A, b)
    x = solver(A, b)
    assert np.linalg.norm(A @ x - b) < 1e-10 * np.linalg.norm(b)
    assert solver.name == "scipy" and solver.inertia is None
    assert solver.stats.symmetric_factorisations == 0


def test_pardiso_symmetric_modes_reuse_the_analysis_and_report_inertia():
    """With the fast extra installed: PARDISO's symmetric modes, analysis reuse and
    inertia. Without it: 'auto' falls back to scipy and asking for 'pardiso' says how
    to install it (so the check never silently vanishes)."""
    if "pardiso" not in available_linear_solvers():
        assert LinearSolver().name == "scipy"
        with pytest.raises(ValueError, match=r"not installed here \(pip install 'skwrinkle\[fast\]'\)"):
            LinearSolver("pardiso")
        return
    assert LinearSolver().name == "pardiso"          # 'auto' picks it when installed
    A = sparse_symmetric_indefinite()
    spd = (A + sp.diags(np.full(300, 12.0))).tocsr()     # same pattern, positive definite
    b = np.arange(300, dtype=float)
    solver = LinearSolver("pardiso")
    for M in (spd, A):
        x = solver.solve(M, b)
        assert np.allclose(x, LinearSolver("scipy").solve(M, b), rtol=1e-10, atol=1e-12)
        assert solver.inertia == int(np.count_nonzero(np.linalg.eigvalsh(M.toarray()) < 0))
    assert solver.inertia > 0
    assert (solver.stats.analyses, solver.stats.factorisations,
            solver.stats.symmetric_factorisations) == (1, 2, 2)
    solver.solve(A + sp.eye(300, k=7) + sp.eye(300, k=-7), b)     # a new pattern: analysed again
    assert solver.stats.analyses == 2
    unsymmetric = A + sp.eye(300, k=1) * 0.5
    assert np.allclose(solver.solve(unsymmetric, b), LinearSolver("scipy").solve(unsymmetric, b))
    assert solver.inertia is None
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        LinearSolver("pardiso", positive_definite=True).solve(A, b)
    stale = solver.factorise(spd)
    solver.factorise(A)
    with pytest.raises(RuntimeError, match="replaced"):
        stale.solve(b)


def test_old_spellings_still_work():
    """The names before the package layout: American factorization, solve=, Path."""
    import skwrinkle.solvers as solvers
    A = sparse_symmetric_indefinite()
    solver = LinearSolver("scipy")
    assert solvers.Factorization is solvers.Factorisation
    assert isinstance(solver.factorize(A), solvers.Factorisation)
    assert solver.stats.factorizations == solver.stats.factorisations == 1
    assert solver.stats.symmetric_factorizations == 1
    assert solvers.Path is solvers.LoadPath
    assert solvers.as_linear_solver(solver) is solver
    _, _, system = column_system()
    with pytest.warns(DeprecationWarning, match="'solve' is now called 'solver'"):
        old = newton(system, np.zeros(2), 0.5, solve=LinearSolver("scipy"))
    assert np.array_equal(old.x, newton(system, np.zeros(2), 0.5, solver="scipy").x)
    with pytest.raises(TypeError, match="got both 'solver' and its old name 'solve'"):
        load_stepping(system, solver="scipy", solve="scipy")


# ---------------------------------------------------------------------------- inputs

def test_bad_inputs_get_errors_naming_the_parameter():
    _, _, system = column_system()
    with pytest.raises(ValueError, match="mass must be the lumped diagonal, shape \\(2,\\)"):
        System(2, system.internal, system.external, mass=np.ones(3))
    with pytest.raises(ValueError, match="mass must be finite and >= 0"):
        System(2, system.internal, system.external, mass=np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="energy_tolerance must be a number > 0, got -0.05"):
        Stabilisation(energy_tolerance=-0.05)
    with pytest.raises(ValueError, match="dissipated_energy_fraction"):
        Stabilisation(dissipated_energy_fraction=0.0)
    with pytest.raises(ValueError, match="release_factor must lie in \\(0, 1\\)"):
        Stabilisation(release_factor=1.5)
    with pytest.raises(ValueError, match="accept_indefinite_below must be a load increment >= 0"):
        Stabilisation(accept_indefinite_below=float("nan"))
    with pytest.raises(ValueError, match="saddle_kick must lie in \\[0, 1\\)"):
        Stabilisation(saddle_kick=-1e-3)
    with pytest.raises(ValueError, match="settle_tolerance must be a number > 0"):
        Stabilisation(settle_tolerance=0.0)
    given = Stabilisation.from_strings(["gradient_length=2", "energy_extrapolation=linear",
                                        "accept_indefinite_below=inf", "adaptive=false",
                                        "release_steps=4", "damping_factor=none"])
    assert given == Stabilisation(gradient_length=2.0, energy_extrapolation="linear",
                                  accept_indefinite_below=np.inf, adaptive=False, release_steps=4)
    assert given.key() == Stabilisation.from_strings(["gradient_length=2.0", "release_steps=4",
        "energy_extrapolation=linear", "accept_indefinite_below=inf", "adaptive=false"]).key()
    assert given.key() != Stabilisation().key()
    assert Stabilisation(release_steps=3).key() == Stabilisation().key()    # 3 is the default
    assert given.changed() == {"gradient_length": 2.0, "energy_extrapolation": "linear",
                               "accept_indefinite_below": np.inf, "adaptive": False,
                               "release_steps": 4}
    assert Stabilisation(**given.changed()) == given
    with pytest.raises(ValueError, match="give NAME=VALUE with NAME one of"):
        Stabilisation.from_strings(["gradient=2"])
    with pytest.raises(ValueError, match="adaptive must be true or false"):
        Stabilisation.from_strings(["adaptive=maybe"])
    with pytest.raises(ValueError, match="gradient_length must be a length >= 0"):
        Stabilisation(gradient_length=-1.0)
    with pytest.raises(ValueError, match="gradient must be a \\(2, 2\\) matrix"):
        System(2, system.internal, system.external, gradient=sp.identity(3))
    with pytest.raises(ValueError, match="gradient must be symmetric"):
        System(2, system.internal, system.external, gradient=sp.csr_matrix([[1.0, 1.0], [0, 1]]))
    with pytest.raises(ValueError, match="rtol must be a number > 0"):
        load_stepping(system, rtol=-1e-8)
    with pytest.raises(ValueError, match="linear solver 'mumps' is not known"):
        load_stepping(system, solver="mumps")
    with pytest.raises(ValueError, match="stabilisation needs system.mass"):
        load_stepping(System(2, system.internal, system.external), stabilisation=Stabilisation())
    with pytest.raises(TypeError, match="metadata must be JSON-serialisable"):
        load_stepping(system, metadata={"mesh": object()})


# ---------------------------------------------------------------------------- Newton

def test_newton_with_viscosity_solves_the_damped_equations():
    K = sp.csr_matrix(np.array([[4.0, -1.0], [-1.0, 3.0]]))
    f = np.array([1.0, 2.0])
    system = System(2, lambda x: (K @ x, K), f)
    viscosity, reference = np.array([0.5, 2.0]), np.array([0.3, -0.1])
    res = newton(system, np.zeros(2), 1.0, rtol=1e-14, viscosity=viscosity, reference=reference)
    expected = np.linalg.solve(K.toarray() + np.diag(viscosity), f + viscosity * reference)
    assert res.converged and np.allclose(res.x, expected, rtol=1e-13)
    assert res.negative_pivots == 0 and np.allclose(res.internal_force, K @ res.x)
    as_matrix = newton(system, np.zeros(2), 1.0, rtol=1e-14, reference=reference,
                       viscosity=sp.csr_matrix(np.array([[0.5, 0.2], [0.2, 2.0]])))
    coupled = np.linalg.solve(K.toarray() + [[0.5, 0.2], [0.2, 2.0]],
                              f + np.array([[0.5, 0.2], [0.2, 2.0]]) @ reference)
    assert as_matrix.converged and np.allclose(as_matrix.x, coupled, rtol=1e-13)


def test_least_stable_damping_is_the_fastest_growth_rate():
    """K = diag(-1, -4, 2), D = diag(1, 2, 1): K + sD is definite for s > max(1/1, 4/2)."""
    K, D = sp.diags([-1.0, -4.0, 2.0]), sp.diags([1.0, 2.0, 1.0])
    assert least_stable_damping(K, D) == pytest.approx(2.0, rel=0.011) and \
        least_stable_damping(K, D) >= 2.0
    assert least_stable_damping(K, D, free=np.array([0, 2])) == pytest.approx(1.0, rel=0.011)
    assert least_stable_damping(K, sp.diags([1.0, 0.0, 1.0])) == np.inf     # an undamped mode
    assert least_stable_damping(-K + 5 * sp.identity(3), D) == 0.0


def noisy_spring(noise):
    """f(x) = x + x^3 with a 'round-off' of size noise in f that alternates in sign from
    one evaluation to the next (so no Newton step can remove it); the tangent is exact."""
    calls = []

    def internal(x):
        calls.append(None)
        return x + x**3 + noise * (-1) ** len(calls), sp.csr_matrix(np.diag(1 + 3 * x**2))
    return System(1, internal, np.array([2.0]))         # solution x = 1


def test_newton_accepts_a_residual_stagnating_at_its_floor_and_says_so():
    """A floor of 2e-9 of the load (each step undoes the last evaluation's noise and
    meets the next one: 2 x 2e-9): rtol = 1e-10 cannot be met; Newton stops once the
    residual has stopped halving, below floor_rtol, with the state at the solution."""
    system = noisy_spring(2e-9)
    res = newton(system, np.zeros(1), 1.0, rtol=1e-10, atol=0.0)
    assert res.converged and "residual stopped falling" in res.reason
    assert res.residuals[-1] == pytest.approx(4e-9, rel=0.01) and res.iterations < 12
    assert res.x[0] == pytest.approx(1.0, abs=1e-8) and res.stalled == 3
    strict = newton(system, np.zeros(1), 1.0, rtol=1e-10, atol=0.0, floor_rtol=1e-12)
    assert not strict.converged and "no convergence" in strict.reason
    with pytest.raises(ValueError, match="floor_rtol"):
        newton(system, np.zeros(1), 1.0, floor_rtol=-1.0)


def test_newton_without_a_floor_converges_quadratically_with_no_note():
    res = newton(noisy_spring(0.0), np.zeros(1), 1.0, rtol=1e-12, atol=0.0)
    assert res.converged and res.reason == "" and res.x[0] == pytest.approx(1.0, rel=1e-12)
    assert res.stalled == 0
    r = np.array(res.residuals)
    assert np.all(r[-2:] <= 10 * r[-3:-1] ** 2)      # quadratic: r_{k+1} <= C r_k^2


# ---------------------------------------------------------------------------- stabilised paths

def test_truss_snaps_through_to_the_far_equilibrium_which_is_stable():
    truss, P, system = truss_system()
    path = load_stepping(system, stabilisation=Stabilisation(), **STEPPING)
    assert path.x == pytest.approx([0.0, -2.5 * truss.h], abs=1e-8)
    assert path.stable and path.stability.negative_eigenvalues == 0
    assert np.allclose(path.stability.eigenvalues, truss.tangent_eigenvalues_at(-1.5 * truss.h),
                       rtol=1e-8)
    assert system.residual_norm(path.x) <= 1e-10 * P
    limit_load = max(truss.load_at(y) for y in np.linspace(0, truss.h, 2001))
    loading = [r for r in path.table if r.accepted and r.increment > 0]
    before = [r for r in loading if r.load_factor * P < limit_load]
    assert before and loading[-1].load_factor == 1.0 and 1.0 * P > 4 * limit_load
    # the snap dissipates the energy it releases whatever c is: the table says so, on
    # every increment that pushed the ratio over the tolerance
    tol = Stabilisation().energy_tolerance
    for previous, row in zip(loading, loading[1:]):
        d_stab = row.stabilisation_energy - previous.stabilisation_energy
        d_strain = row.strain_energy - previous.strain_energy
        if row.energy_ratio > tol and d_stab > max(tol * d_strain, 0):
            assert "ratio over tolerance" in row.note
    assert any("ratio over tolerance" in r.note for r in loading)


def test_imperfect_column_leaves_the_trivial_branch_for_the_buckled_state():
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    assert P > column.critical_load
    path = load_stepping(system, stabilisation=Stabilisation(), **STEPPING)
    phi, length = column.angle_and_length(path.x)
    assert phi == pytest.approx(0.5, abs=1e-8)
    assert length == pytest.approx(column.length_at(0.5, P), rel=1e-12)
    assert path.stable and path.stability.eigenvalues[0] > 0
    assert path.energy_ratio[-1] <= Stabilisation().energy_tolerance
    assert path.table[-1].note == "static" and path.damping[-1] == 0.0
    assert system.residual_norm(path.x) <= 1e-10 * P
    assert any(r.note.startswith("settle") for r in path.table)
    lines = path.format_table().splitlines()
    assert "E_stab" in lines[0] and lines[-1].startswith("final state: stable")


def test_plain_newton_stays_on_the_unstable_branch_and_is_reported():
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    with pytest.warns(UnstableEquilibriumWarning, match="not a stable equilibrium"):
        path = load_stepping(system, check_stability=True, **STEPPING)
    phi, _ = column.angle_and_length(path.x)
    assert abs(phi) < 0.01 and not path.stable and path.stability.negative_eigenvalues == 1


def test_perfect_column_past_bifurcation_is_reported_unstable():
    column, P, system = column_system(phi0=0.0, phi=0.5)
    with pytest.warns(UnstableEquilibriumWarning):
        path = load_stepping(system, stabilisation=Stabilisation(), **STEPPING)
    assert path.x[0] == 0.0                                   # symmetry: nothing to grow
    length = column.L - P * column.L / column.EA
    assert path.x[1] == pytest.approx(length - column.L, rel=1e-10)
    lowest = column.k / length**2 - P / length                # K_uu on the trivial branch
    assert lowest < 0 and not path.stable
    assert path.stability.eigenvalues[0] == pytest.approx(lowest, rel=1e-8)
    assert path.stability.negative_eigenvalues == 1


def test_adaptive_damping_keeps_the_energy_ratio_under_the_tolerance():
    column, P, system = column_system(phi0=0.05, load=0.5 * Column().critical_load)
    heavy = dict(damping_factor=1.0, energy_tolerance=0.05)    # ~1e6 times the automatic c
    path = load_stepping(system, stabilisation=Stabilisation(**heavy), **STEPPING)
    ratios = [r.energy_ratio for r in path.table if r.accepted and r.strain_energy > 0]
    assert max(ratios) <= 0.05
    assert any(r.note == "c reduced" for r in path.table)
    fixed = load_stepping(system, stabilisation=Stabilisation(adaptive=False, **heavy), **STEPPING)
    assert max(fixed.energy_ratio) > 0.05                      # without adaptation it is not
    for run in (path, fixed):                                  # both released to equilibrium
        assert system.residual_norm(run.x) <= 1e-10 * P
    assert np.allclose(path.x, fixed.x, rtol=0, atol=1e-7)    # 1e-10 P over the soft stiffness
    phi, _ = column.angle_and_length(path.x)
    assert column.load_at(phi) == pytest.approx(P, rel=1e-9)


def test_no_stable_first_increment_takes_c_from_the_one_past_the_instability(monkeypatch):
    """The first, undamped increment converges past the buckling load (a negative pivot)
    and every shorter undamped attempt fails, as at t = 2 um where the free edges buckle
    at any load: c is chosen from the converged increment (its state is not kept), the
    increment is redone damped, and the column still ends in its buckled state."""
    from skwrinkle.solvers.run import Run

    column, P, system = column_system(phi0=1e-4, phi=0.4)
    attempt = Run.attempt

    def undamped_short_attempts_fail(self, lam, c, dtau, **options):
        res, energies, seconds = attempt(self, lam, c, dtau, **options)
        if not self.state.damping_chosen and dtau < 1.0:
            res, energies = dataclasses.replace(res, converged=False), (np.nan,) * 3
        return res, energies, seconds

    monkeypatch.setattr(Run, "attempt", undamped_short_attempts_fail)
    path = load_stepping(system, stabilisation=Stabilisation(), **dict(STEPPING, increment=1.0))
    notes = [r.note for r in path.table]
    assert notes[0] == "cut back: first increment past an instability"
    chosen = next(r for r in path.table if "past the instability, redone damped" in r.note)
    c = float(chosen.note.split("c chosen: ")[1].split()[0])
    accepted = [r for r in path.table if r.accepted]
    assert c > 0 and accepted[0].damping == pytest.approx(c, rel=1e-3)   # redone damped
    phi, _ = column.angle_and_length(path.x)
    assert phi == pytest.approx(0.4, abs=1e-8) and path.stable


def test_accepted_indefinite_increments_skip_the_path_but_end_in_a_stable_state():
    """With c small (1e-4) the damped tangent turns indefinite as the column passes its
    buckling load. Cut back (the default), the run follows the imperfection onto the
    buckled branch it favours (phi > 0); accepted (ABAQUS's way), the long increments
    jump past the bifurcation on the unstable near-straight branch and the settle
    stage leaves it for the mirror state, a stable equilibrium just as exact."""
    runs = {}
    for accept in (0.0, 0.05, np.inf):
        column, P, system = column_system(phi0=1e-4, phi=0.5)
        stab = Stabilisation(damping_factor=1e-4, accept_indefinite_below=accept)
        runs[accept] = path = load_stepping(system, stabilisation=stab, **STEPPING)
        phi, length = column.angle_and_length(path.x)
        assert path.stable and system.residual_norm(path.x) <= 1e-10 * P
        moment = column.k * (phi - column.phi0)                          # an equilibrium
        assert moment == pytest.approx(P * length * np.sin(phi), rel=1e-9)
        assert length == pytest.approx(column.length_at(phi, P), rel=1e-12)
        notes = [r.note for r in path.table]
        cut = [r.increment for r in path.table if r.note == "cut back: damped tangent indefinite"]
        taken = [r.increment for r in path.table if "damped tangent indefinite, accepted" in r.note]
        assert all(dlam > accept for dlam in cut) and all(dlam <= accept for dlam in taken)
        if accept == 0.0:
            assert phi == pytest.approx(0.5, abs=1e-8) and cut and not taken
        if accept == np.inf:
            assert phi < -0.4 and taken and not cut
            assert any(n.startswith("settle") for n in notes)


def test_settling_to_near_the_static_state_lets_the_damping_be_released():
    """c = 1e-3: the damped tangent stays positive definite, the column lags behind
    its buckled state. Settling only until the undamped tangent is positive definite
    (settle_tolerance huge, the former rule) leaves it half way (phi ~ 0.3 of 0.5) and
    plain Newton from there diverges; settling until the viscous force is 1e-3 of the
    load releases to the buckled state. (Without the trust-region fallback: it is the
    fallback's own test below.)"""
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    with pytest.raises(NonConvergenceError, match="could not release the damping") as err:
        load_stepping(system, stabilisation=Stabilisation(damping_factor=1e-3, trust_region="off",
                                                          settle_tolerance=1e9), **STEPPING)
    assert 0.2 < column.angle_and_length(err.value.x)[0] < 0.45
    path = load_stepping(system, stabilisation=Stabilisation(damping_factor=1e-3), **STEPPING)
    assert column.angle_and_length(path.x)[0] == pytest.approx(0.5, abs=1e-8) and path.stable
    assert path.table[-1].note == "static"


def test_trust_region_releases_the_lagging_column_that_plain_newton_cannot():
    """The run above that plain Newton cannot release (phi ~ 0.3 of 0.5, viscous force
    left): with the trust-region fallback on (the default) it ends in the buckled state."""
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    path = load_stepping(system, stabilisation=Stabilisation(damping_factor=1e-3,
                                                             settle_tolerance=1e9), **STEPPING)
    phi, length = column.angle_and_length(path.x)
    assert phi == pytest.approx(0.5, abs=1e-8)
    assert length == pytest.approx(column.length_at(0.5, P), rel=1e-12)
    assert path.stable and path.damping[-1] == 0.0
    assert path.table[-1].note.startswith("static; trust region")
    assert [r.note for r in path.table].count("static") == 1       # plain Newton failed first
    assert not path.table[-2].converged
    assert system.residual_norm(path.x) <= 1e-10 * P


def potential(system, x, lam=1.0):
    return system.energy(x) - lam * system.external @ x


def test_trust_region_newton_finds_the_buckled_column_from_the_unstable_straight_state():
    """From the straight, unbuckled start (P past the critical load, the tangent
    indefinite) plain Newton stays near the straight branch; the trust region goes down
    the potential to the buckled equilibrium at phi = 0.5, which is stable."""
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    straight = np.array([0.0, column.length_at(0.0, P) - column.L])     # axially compressed
    assert np.linalg.eigvalsh(system.internal(straight)[1].toarray())[0] < 0
    plain = newton(system, straight, rtol=1e-10)
    assert plain.converged and abs(column.angle_and_length(plain.x)[0]) < 0.01
    seen = []
    res = trust_region_newton(system, straight, damping=system.mass, rtol=1e-10,
                              progress=lambda *update: seen.append(update))
    phi, length = column.angle_and_length(res.x)
    assert res.converged and res.negative_pivots == 0
    assert phi == pytest.approx(0.5, abs=1e-8)
    assert length == pytest.approx(column.length_at(0.5, P), rel=1e-12)
    assert potential(system, res.x) < potential(system, plain.x)
    assert [u[0] for u in seen] == list(range(1, len(res.residuals)))     # every update
    assert seen[-1][2] <= 1e-10 and seen[-1][3] == pytest.approx(potential(system, res.x))
    assert res.factorisations > len(res.residuals)          # shifts were needed


def test_trust_region_newton_is_plain_newton_near_a_stable_minimum():
    """Started close to the buckled state (its softer tangent eigenvalue is 8.5e-3, so
    within 1e-4 mm) the shift is never used: one factorisation per update and one for
    the final check, the iterates those of plain Newton, the residual falling
    quadratically."""
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    buckled = trust_region_newton(system, np.zeros(2), damping=system.mass, rtol=1e-12).x
    start = buckled + np.array([1e-4, -1e-4])
    res = trust_region_newton(system, start, damping=system.mass, rtol=1e-12)
    plain = newton(system, start, rtol=1e-12)
    assert res.converged and res.factorisations == len(res.residuals)
    np.testing.assert_array_equal(res.residuals, plain.residuals)
    r = np.array(res.residuals)
    assert np.all(r[2:-1] / r[1:-2] ** 2 < 10 * r[2] / r[1] ** 2)   # quadratic
    assert len(r) <= 6


def test_trust_region_newton_leaves_a_saddle_along_its_unstable_mode():
    """The perfect column, exactly on its straight equilibrium past buckling: the
    residual is zero but the tangent is indefinite. That is not taken for the answer:
    the state moves along the unstable mode and ends buckled (either side, by symmetry)."""
    column, P, system = column_system(phi0=0.0, phi=0.5)
    straight = np.array([0.0, column.length_at(0.0, P) - column.L])
    assert system.residual_norm(straight) < 1e-12 * P
    res = trust_region_newton(system, straight, damping=system.mass, rtol=1e-10)
    phi, length = column.angle_and_length(res.x)
    assert res.converged and res.negative_pivots == 0
    assert abs(phi) == pytest.approx(0.5, abs=1e-8)
    assert length == pytest.approx(column.length_at(0.5, P), rel=1e-12)


def test_trust_region_newton_refuses_what_it_cannot_use():
    column, P, system = column_system(energy=False)
    with pytest.raises(ValueError, match="needs system.energy"):
        trust_region_newton(system, np.zeros(2), damping=system.mass)
    column, P, system = column_system()
    with pytest.raises(ValueError, match="shift must be"):
        trust_region_newton(system, np.zeros(2), damping=system.mass, shift=-1.0)
    with pytest.raises(ValueError, match="damping must be"):
        trust_region_newton(system, np.zeros(2), damping=np.ones(3))
    with pytest.raises(ValueError, match="not a function"):
        trust_region_newton(system, np.zeros(2), damping=system.mass,
                            solver=lambda A, b: np.linalg.solve(A.toarray(), b))


def test_failed_damped_loading_goes_on_by_trust_region_increments():
    """Newton allowed one iteration cannot converge on the nonlinear column, so every
    damped increment fails down to min_increment; with the fallback the loading goes on
    by static trust-region increments to the stable buckled state, without it the run
    stops with the last converged state."""
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    settings = dict(increment=0.1, min_increment=0.01, max_iter=1, rtol=1e-10)
    with pytest.raises(NonConvergenceError, match="below min_increment"):
        load_stepping(system, stabilisation=Stabilisation(damping_factor=1e-3,
                                                          trust_region="off"), **settings)
    path = load_stepping(system, stabilisation=Stabilisation(damping_factor=1e-3), **settings)
    assert column.angle_and_length(path.x)[0] == pytest.approx(0.5, abs=1e-8)
    assert path.stable and path.load_factors[-1] == 1.0 and path.damping[-1] == 0.0
    accepted = [row for row in path.table if row.accepted]
    assert accepted and all("trust region" in row.note for row in accepted)
    assert not any(row.note.startswith(("settle", "release")) for row in path.table)


def test_trust_region_always_loads_by_static_increments_from_the_start():
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    path = load_stepping(system, stabilisation=Stabilisation(trust_region="always"), **STEPPING)
    assert column.angle_and_length(path.x)[0] == pytest.approx(0.5, abs=1e-8)
    assert path.stable and np.all(path.damping == 0.0) and np.all(path.stabilisation_energy == 0)
    assert all("trust region" in row.note for row in path.table if row.accepted)
    assert system.residual_norm(path.x) <= 1e-10 * P
    with pytest.raises(ValueError, match="trust_region must be one of"):
        Stabilisation(trust_region="sometimes")
    with pytest.raises(ValueError, match='"always" needs system.energy'):
        load_stepping(column_system(energy=False)[2],
                      stabilisation=Stabilisation(trust_region="always"), **STEPPING)


def test_saddle_kick_takes_a_perfect_column_off_its_unstable_equilibrium():
    column, P, system = column_system(phi0=0.0, phi=0.5)
    kicked = [load_stepping(system, stabilisation=Stabilisation(saddle_kick=1e-6,
                                                                saddle_kick_seed=seed),
                            **STEPPING) for seed in (0, 0, 1)]
    for path in kicked:
        phi, _ = column.angle_and_length(path.x)
        assert abs(phi) == pytest.approx(0.5, abs=1e-8) and path.stable
        assert any("kicked off an unstable equilibrium" in r.note for r in path.table)
    assert np.array_equal(kicked[0].x, kicked[1].x)                  # seeded
    assert numbers(kicked[0].table) == numbers(kicked[1].table)


def test_extrapolated_energy_makes_c_independent_of_the_first_increment():
    """c = eta dE_1 dtau_1 / |dx_1|^2 shrinks with the first increment; compared with
    the energy extrapolated over the step (dE_1 / dtau_1^p) it is dtau_1^-p times
    larger, and for a linear first response (dE_1 ~ dtau_1^2, dx_1 ~ dtau_1) the
    linear rule gives the same c whatever dtau_1."""
    def chosen(extrapolation, first):
        _, _, system = column_system(phi0=0.05, load=0.5 * Column().critical_load)
        path = load_stepping(system, stabilisation=Stabilisation(
            energy_extrapolation=extrapolation), **dict(STEPPING, increment=first))
        rows = path.table
        first_row = next(i for i, r in enumerate(rows) if r.note.startswith("c chosen"))
        return rows[first_row + 1].damping                  # the next attempt's c
    for first in (0.1, 0.01):
        c = {e: chosen(e, first) for e in ("none", "linear", "quadratic")}
        assert c["linear"] == pytest.approx(c["none"] / first, rel=1e-12)
        assert c["quadratic"] == pytest.approx(c["none"] / first**2, rel=1e-12)
    assert chosen("linear", 0.01) == pytest.approx(chosen("linear", 0.1), rel=0.05)
    assert chosen("none", 0.01) == pytest.approx(0.1 * chosen("none", 0.1), rel=0.05)
    with pytest.raises(ValueError, match="energy_extrapolation must be one of"):
        Stabilisation(energy_extrapolation="cubic")


def test_energy_bookkeeping_balances_on_a_smooth_path():
    column, P, system = column_system(phi0=0.05, load=0.5 * Column().critical_load)
    steps = dict(increment=0.02, max_increment=0.02, rtol=1e-10)   # trapezoidal work: O(dlam^2)
    exact = load_stepping(system, stabilisation=Stabilisation(), **steps)
    assert exact.strain_energy[-1] == pytest.approx(column.energy(exact.x), rel=1e-12)
    balance = exact.strain_energy + exact.stabilisation_energy
    assert np.allclose(exact.external_work, balance, rtol=0, atol=1e-3 * balance[-1])
    _, _, no_energy = column_system(phi0=0.05, load=0.5 * Column().critical_load, energy=False)
    trapezoid = load_stepping(no_energy, stabilisation=Stabilisation(), **steps)
    assert trapezoid.strain_energy[-1] == pytest.approx(column.energy(trapezoid.x), rel=1e-3)


def test_same_inputs_give_bit_identical_results():
    runs = []
    for _ in range(2):
        _, _, system = column_system(phi0=1e-4, phi=0.5)
        runs.append(load_stepping(system, stabilisation=Stabilisation(), **STEPPING))
    a, b = runs
    assert np.array_equal(a.x, b.x) and numbers(a.table) == numbers(b.table)
    for name in ("load_factors", "strain_energy", "external_work", "stabilisation_energy",
                 "damping"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert np.array_equal(a.stability.eigenvalues, b.stability.eigenvalues)


class Interrupt(Exception):
    pass


def test_checkpoint_and_resume_reach_the_uninterrupted_state_bit_for_bit(tmp_path):
    settings = dict(stabilisation=Stabilisation(), checkpoint_every=2, **STEPPING)
    _, _, system = column_system(phi0=1e-4, phi=0.5)
    full = load_stepping(system, checkpoint=tmp_path / "full.npz", **settings)

    def stop_after_four(row):
        if row.step > 4:
            raise Interrupt
    target = tmp_path / "run.npz"
    with pytest.raises(Interrupt):
        load_stepping(system, checkpoint=target, progress=stop_after_four,
                      metadata={"case": "column"}, **settings)
    meta, arrays = read_checkpoint(target)
    assert meta["stage"] == "loading" and meta["accepted"] == 4 and meta["skwrinkle"]
    assert meta["metadata"] == {"case": "column"} and len(meta["table"]) == 4
    assert meta["lam"] == full.load_factors[3] and meta["damping"] > 0 and meta["seconds"] > 0
    resumed = load_stepping(system, resume=target, checkpoint=target,
                            metadata={"case": "column"}, **settings)
    assert np.array_equal(resumed.x, full.x) and numbers(resumed.table) == numbers(full.table)
    assert np.array_equal(resumed.stabilisation_energy, full.stabilisation_energy)
    assert read_checkpoint(target)[0]["stage"] == "done"
    again = load_stepping(system, resume=target, **settings)          # a finished run
    assert np.array_equal(again.x, full.x) and again.stable == full.stable
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full.npz", "run.npz"]   # no temp files


def test_a_checkpoint_from_before_the_predictor_resumes_with_the_old_start(tmp_path):
    """A checkpoint whose settings do not record ``predictor`` was written with the old
    start: resumed, the run goes on with it, bit for bit as an uninterrupted run with
    predictor=False (and not as one with the predictor, whose path differs)."""
    settings = dict(stabilisation=Stabilisation(), checkpoint_every=2, **STEPPING)
    _, _, system = column_system(phi0=1e-4, phi=0.5)
    old = load_stepping(system, predictor=False, **settings)
    new = load_stepping(system, **settings)
    assert numbers(old.table) != numbers(new.table)

    def stop_after_four(row):
        if row.step > 4:
            raise Interrupt
    target = tmp_path / "run.npz"
    with pytest.raises(Interrupt):
        load_stepping(system, predictor=False, checkpoint=target, progress=stop_after_four,
                      **settings)
    meta, arrays = read_checkpoint(target)
    del meta["settings"]["predictor"]
    with open(target, "wb") as fh:
        np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)
    resumed = load_stepping(system, resume=target, **settings)
    assert np.array_equal(resumed.x, old.x) and numbers(resumed.table) == numbers(old.table)


def softening_spring():
    """f_int = tanh(x): carries at most 1, loaded with 2."""
    def internal(x):
        q = np.exp(-2 * abs(x[0]))
        return np.tanh(x), sp.csr_matrix([[4 * q / (1 + q) ** 2]])      # 1 / cosh^2
    return System(1, internal, np.array([2.0]), mass=np.ones(1))


def test_nonconvergence_raises_with_the_last_converged_state(tmp_path):
    system = softening_spring()
    with pytest.raises(NonConvergenceError, match="min_increment") as info:
        load_stepping(system, increment=0.1, checkpoint=tmp_path / "stop.npz")
    err = info.value
    assert 0.45 < err.load_factor < 0.5
    assert np.tanh(err.x[0]) == pytest.approx(2 * err.load_factor, rel=1e-8)
    assert err.table and not err.table[-1].converged
    assert err.table[-1].note.startswith("cut back: Newton ")          # and why Newton failed
    assert err.table[-1].note != "cut back: Newton "
    assert read_checkpoint(tmp_path / "stop.npz")[0]["lam"] == err.load_factor
    with pytest.raises(NonConvergenceError, match="could not release the damping") as info:
        load_stepping(system, increment=0.1, stabilisation=Stabilisation(damping_factor=1.0))
    assert info.value.load_factor == 1.0


def test_stability_of_a_large_system_by_shift_invert():
    n, shift = 800, 0.01                                      # 1-D chain, 2 - 2 cos(k pi/(n+1)) - shift
    K = sp.diags([-np.ones(n - 1), np.full(n, 2.0 - shift), -np.ones(n - 1)], [-1, 0, 1],
                 format="csr")
    system = System(n, lambda x: (K @ x, K), np.zeros(n))
    result = stability(system, np.zeros(n), count=4)
    exact = 2 - 2 * np.cos(np.arange(1, n + 1) * np.pi / (n + 1)) - shift
    assert result.method.startswith("shift-invert")
    nearest_zero = np.sort(exact[np.argsort(abs(exact))[:4]])
    assert np.allclose(result.eigenvalues, nearest_zero, rtol=1e-8, atol=1e-12)
    assert result.negative_eigenvalues == np.count_nonzero(exact < 0) > 0 and not result.stable


def test_system_sorts_fixed_dofs_with_their_values():
    """Unsorted fixed dofs keep their own prescribed values; conflicting repeats raise."""
    def internal(x):
        return x.copy(), sp.identity(4, format="csr")
    s = System(4, internal, np.zeros(4), [3, 0, 2], [30.0, 0.5, 20.0])
    assert list(s.fixed) == [0, 2, 3] and list(s.prescribed) == [0.5, 20.0, 30.0]
    assert list(System(4, internal, np.zeros(4), [1, 1], [2.0, 2.0]).prescribed) == [2.0]
    with pytest.raises(ValueError, match="twice"):
        System(4, internal, np.zeros(4), [1, 1], [2.0, 3.0])


# ---------------------------------------------------------------------------- line search

def arctan_spring(limit=np.inf):
    """f_int = arctan(x), no load: the root is x = 0; full Newton steps diverge from
    |x0| > 1.3917 (x1 = x0 - (1 + x0^2) arctan x0). Beyond ``limit`` the internal
    forces cannot be evaluated (FloatingPointError, as an element turned inside out)."""
    def internal(x):
        if abs(x[0]) > limit:
            raise FloatingPointError(f"x = {x[0]:.3g} is out of range")
        return np.arctan(x), sp.csr_matrix([[1.0 / (1.0 + x[0] ** 2)]])
    return System(1, internal, np.zeros(1))


def test_line_search_takes_newton_to_the_root_where_full_steps_diverge():
    system = arctan_spring()
    with np.errstate(over="ignore"):                 # the plain iterates run off to 1e300
        plain = newton(system, np.array([3.0]), rtol=1e-12, atol=1e-14)
    assert not plain.converged and plain.line_searches == 0
    searched = newton(system, np.array([3.0]), rtol=1e-12, atol=1e-14, line_search=True)
    assert searched.converged and abs(searched.x[0]) < 1e-14 and searched.line_searches >= 1
    near = [newton(system, np.array([0.5]), rtol=1e-12, atol=1e-14, line_search=ls)
            for ls in (False, True)]                 # full steps near the root: same iterates
    assert near[1].line_searches == 0 and near[0].residuals == near[1].residuals
    assert near[1].residuals[-1] < 1e-3 * near[1].residuals[-2] ** 2     # still quadratic
    bounded = arctan_spring(limit=20.0)              # the full step leaves the domain
    assert "out of range" in newton(bounded, np.array([3.0])).reason
    assert newton(bounded, np.array([3.0]), line_search=True).converged


def test_line_search_stops_where_the_energy_is_least_along_the_update():
    """Along dx from x0 = 3 the energy of arctan is least at the root of
    s(a) = dx arctan(x0 + a dx); the step found has |s| <= 0.8 |s(0)|."""
    from skwrinkle.solvers.newton import _line_search
    x0 = np.array([3.0])
    dx = -np.arctan(x0) * (1 + x0**2)

    def evaluate(x):
        return None, None, None, np.arctan(x)
    full = evaluate(x0 + dx)
    s0 = float(dx @ np.arctan(x0))
    alpha, evaluation = _line_search(evaluate, x0, np.array([0]), dx, s0, full)
    s = float(dx @ evaluation[3])
    assert 0 < alpha < 1 and abs(s) <= 0.8 * abs(s0)
    assert np.arctan(x0 + alpha * dx) == pytest.approx(evaluation[3])
    assert _line_search(evaluate, x0, np.array([0]), dx, -s0, full)[0] == 1.0   # no descent


@pytest.mark.parametrize("option, keyword, value, default, bad, message", [
    ("line_search", "line_search", True, False, 1, "line_search must be True or False"),
    ("newton_rate_check", "rate_check", 8, 0, 2.5, "newton_rate_check must be an integer >= 0"),
])
def test_stabilised_runs_pass_their_newton_options_to_every_solve(monkeypatch, option, keyword,
                                                                   value, default, bad, message):
    import skwrinkle.solvers.run as run
    asked = []

    def recording_newton(*args, **kwargs):
        asked.append(kwargs[keyword])
        return newton(*args, **kwargs)
    monkeypatch.setattr(run, "newton", recording_newton)
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    path = load_stepping(system, stabilisation=Stabilisation(**{option: value}), **STEPPING)
    phi, _ = column.angle_and_length(path.x)
    assert phi == pytest.approx(0.5, abs=1e-8) and path.stable
    assert asked and set(asked) == {value}              # every solve of the run asked
    asked.clear()
    load_stepping(system, stabilisation=Stabilisation(), **STEPPING)
    assert asked and set(asked) == {default}
    with pytest.raises(ValueError, match=message):
        Stabilisation(**{option: bad})


def scalar_system(f, df, load=0.0):
    """One unknown, f_int(x) = f(x), stiffness df(x), external load ``load``."""
    def internal(x):
        return np.array([f(x[0])]), sp.csr_matrix([[df(x[0])]])
    return System(1, internal, np.array([load]))


def test_rate_check_stops_a_wandering_newton_early():
    """x^3 - 2x + 2 = 0 from 0: Newton cycles 0, 1, 0, 1, ... for ever."""
    cycling = scalar_system(lambda x: x**3 - 2 * x, lambda x: 3 * x**2 - 2, load=-2.0)
    plain = newton(cycling, np.array([0.0]))
    assert not plain.converged and len(plain.residuals) == 26
    checked = newton(cycling, np.array([0.0]), rate_check=8)
    assert not checked.converged and len(checked.residuals) == 9
    assert checked.residuals[-4:] == [1.0, 2.0, 1.0, 2.0]
    assert "slow convergence: rate 1.26" in checked.reason          # (2 / 1)^(1/3)
    with pytest.raises(ValueError, match="rate_check must be an integer >= 0"):
        newton(cycling, np.array([0.0]), rate_check=-1)


def test_rate_check_keeps_a_slow_newton_that_will_converge_in_time():
    """x^2 = 0 (a double root): Newton halves x, the residual falls by 4 per iteration
    and meets atol = 1e-12 after 20 iterations: kept with max_iter 25, stopped at the
    check with max_iter 15; quadratic convergence is untouched."""
    double = scalar_system(lambda x: x**2, lambda x: 2 * x)
    plain = newton(double, np.array([1.0]), atol=1e-12)
    kept = newton(double, np.array([1.0]), atol=1e-12, rate_check=8)
    assert kept.converged and kept.residuals == plain.residuals and len(kept.residuals) == 21
    stopped = newton(double, np.array([1.0]), atol=1e-12, max_iter=15, rate_check=8)
    assert not stopped.converged and len(stopped.residuals) == 9
    assert "rate 0.25" in stopped.reason
    near = [newton(arctan_spring(), np.array([0.5]), rtol=1e-12, atol=1e-14, rate_check=k)
            for k in (0, 1)]
    assert near[0].converged and near[0].residuals == near[1].residuals


def test_a_run_interrupted_while_settling_resumes_there(tmp_path):
    settings = dict(stabilisation=Stabilisation(), **STEPPING)
    column, P, system = column_system(phi0=1e-4, phi=0.5)
    full = load_stepping(system, **settings)
    settles = [r for r in full.table if r.note.startswith("settle") and r.accepted]
    assert len(settles) >= 2

    def stop_in_the_settle(row):
        if row.note.startswith("settle") and row.accepted and row.step > settles[0].step:
            raise Interrupt
    target = tmp_path / "run.npz"
    with pytest.raises(Interrupt):
        load_stepping(system, checkpoint=target, progress=stop_in_the_settle, **settings)
    meta, _ = read_checkpoint(target)
    assert meta["stage"] == "loading" and meta["lam"] == 1.0 and meta["settle_dtau"] > 0
    assert meta["table"][-1]["note"].startswith("settle")
    resumed = load_stepping(system, resume=target, checkpoint=target, **settings)
    assert np.array_equal(resumed.x, full.x) and numbers(resumed.table) == numbers(full.table)
    assert column.angle_and_length(resumed.x)[0] == pytest.approx(0.5, abs=1e-8)
    assert resumed.stable and resumed.table[-1].note == "static"


def test_push_along_the_unstable_mode_takes_a_perfect_column_to_its_buckled_state():
    """The perfect column past bifurcation rests on its unstable trivial branch; the
    push along its one unstable mode (the tip's sideways motion) lowers the potential
    energy and the settle ends in the buckled state |phi| = 0.5, without a random kick."""
    column, P, system = column_system(phi0=0.0, phi=0.5)
    path = load_stepping(system, stabilisation=Stabilisation(negative_curvature_modes=2),
                         keep_states=True, **STEPPING)
    phi, _ = column.angle_and_length(path.x)
    assert abs(phi) == pytest.approx(0.5, abs=1e-8) and path.stable
    accepted = [r for r in path.table if r.accepted]
    first = next(i for i, r in enumerate(accepted) if "pushed along 1 unstable modes" in r.note)
    before, pushed = path.states[first - 1], path.states[first]

    def potential(x):
        return column.energy(x) - system.external @ x
    assert before[0] == 0.0 and abs(column.angle_and_length(pushed)[0]) > 1e-3     # off the branch
    assert potential(pushed) < potential(before)
    _, _, no_energy = column_system(phi0=0.0, phi=0.5, energy=False)
    with pytest.raises(ValueError, match="negative_curvature_modes > 0 needs system.energy"):
        load_stepping(no_energy, stabilisation=Stabilisation(negative_curvature_modes=2))


def test_a_push_that_cannot_be_made_is_said_in_the_table():
    """No damping on the unstable dof (the tip's sideways motion has no mass): no s makes
    K + sD definite, no push is made, and a row (not a state of the path) says so."""
    column, P, system = column_system(phi0=0.0, phi=0.5)
    singular = System(2, system.internal, system.external, mass=np.array([0.0, 1.0]),
                      energy=system.energy)
    with pytest.warns(UnstableEquilibriumWarning):
        path = load_stepping(singular, stabilisation=Stabilisation(negative_curvature_modes=1,
                                                                   max_settle_steps=2),
                             **STEPPING)
    said = [r for r in path.table if "K + sD stayed indefinite" in r.note]
    assert said and all(r.accepted is False for r in said)


# ---------------------------------------------------------------------------- checkpoints (issue 21)

def test_a_checkpoint_holds_strict_json_and_gives_its_nan_back(tmp_path):
    import json

    from skwrinkle.solvers.checkpoint import load_checkpoint

    def refuse(token):
        raise ValueError(f"{token} is not JSON")
    system = softening_spring()
    with pytest.raises(NonConvergenceError) as info:
        load_stepping(system, increment=0.1, checkpoint=tmp_path / "stop.npz")
    with np.load(tmp_path / "stop.npz") as data:
        meta = json.loads(str(data["meta"]), parse_constant=refuse)
    failed = [row for row in meta["table"] if not row["converged"]]
    assert failed and all(row["strain_energy"] is None for row in failed)
    rows = load_checkpoint(tmp_path / "stop.npz", system).rows
    assert all(np.isnan(row.strain_energy) for row in rows if not row.converged)
    assert numbers(rows) == numbers(info.value.table)


def test_a_resume_with_another_linear_solver_only_warns(tmp_path):
    settings = dict(stabilisation=Stabilisation(), **STEPPING)
    _, _, system = column_system(phi0=1e-4, phi=0.5)
    full = load_stepping(system, checkpoint=tmp_path / "run.npz", solver="scipy", **settings)
    with pytest.warns(UserWarning, match="written with the linear solver 'scipy', this run "
                                         "uses 'custom': .* to rounding, not bit for bit"):
        again = load_stepping(system, resume=tmp_path / "run.npz",
                              solver=lambda A, b: sp.linalg.spsolve(A.tocsc(), b), **settings)
    assert np.array_equal(again.x, full.x)


def test_pypardiso_is_told_where_mkl_rt_is(monkeypatch, tmp_path):
    """The mkl_rt that the installed mkl distribution lists goes to PYPARDISO_MKL_RT
    (pypardiso would search the whole environment for it); a value already set stays."""
    import importlib.metadata

    from skwrinkle.solvers import linear

    library = tmp_path / "lib" / "libmkl_rt.so.3"
    library.parent.mkdir()
    library.write_bytes(b"")

    class Listed(str):
        @property
        def name(self):
            return self.rsplit("/", 1)[-1]

        def locate(self):
            return tmp_path / "site-packages" / ".." / self.replace("../../", "")

    monkeypatch.setattr(importlib.metadata, "files",
                        lambda name: [Listed("README"), Listed("../../lib/libmkl_rt.so.3")]
                        if name == "mkl" else None)
    monkeypatch.delenv("PYPARDISO_MKL_RT", raising=False)
    linear._tell_pypardiso_where_mkl_is()
    assert os.environ["PYPARDISO_MKL_RT"] == str(library.resolve())
    monkeypatch.setenv("PYPARDISO_MKL_RT", "/elsewhere/libmkl_rt.so")
    linear._tell_pypardiso_where_mkl_is()
    assert os.environ["PYPARDISO_MKL_RT"] == "/elsewhere/libmkl_rt.so"


def hardening_chain(n=9, hardening=4.0):
    """Springs k_i (delta + h delta^3) between n nodes on a line, k_i from 1 to 3 N/mm,
    node 0 held and node n - 1 pulled to 1 mm at load factor 1 (a prescribed value)."""
    k = np.linspace(1.0, 3.0, n - 1)

    def internal(x):
        d = np.diff(x)
        tension, stiffness = k * (d + hardening * d**3), k * (1 + 3 * hardening * d**2)
        f = np.zeros(n)
        f[:-1] -= tension
        f[1:] += tension
        diagonal = np.r_[stiffness, 0.0] + np.r_[0.0, stiffness]
        K = sp.diags([-stiffness, diagonal, -stiffness], [-1, 0, 1], format="csr")
        return f, K
    system = System(n, internal, np.zeros(n), [0, n - 1], [0.0, 1.0], symmetric=True)
    return system, k, hardening


def test_the_tangent_predictor_saves_factorisations_not_accuracy():
    """The hardening chain pulled at its end in ten increments: started from the
    tangent predictor, the increments need fewer factorisations than started from the
    state with only the end moved, and reach the same states to the tolerance (the
    springs' equilibrium does not depend on the path): one tension T through the chain,
    with the spring lengths summing to the end's motion."""
    system, k, h = hardening_chain()
    settings = dict(increment=0.1, max_increment=0.1, rtol=1e-12, keep_states=True)
    plain = load_stepping(system, predictor=False, solver="scipy", **settings)
    predicted = load_stepping(system, solver="scipy", **settings)
    assert all(row.accepted for row in plain.table + predicted.table)
    assert predicted.solver_stats.factorisations < plain.solver_stats.factorisations
    assert predicted.newton_iterations < plain.newton_iterations
    for x_plain, x_predicted, lam in zip(plain.states, predicted.states, predicted.load_factors):
        assert np.abs(x_predicted - x_plain).max() < 1e-11
        d = np.diff(x_predicted)
        tension = k * (d + h * d**3)
        assert np.ptp(tension) < 1e-10 and d.sum() == pytest.approx(lam, abs=1e-14)
    with pytest.raises(ValueError, match="predictor must be True or False"):
        load_stepping(system, predictor="yes")


def test_each_increment_starts_from_the_last_evaluation_not_a_new_one():
    """Under loads alone (no prescribed values) and without the predictor, an
    increment's Newton starts where the last converged one ended: its internal force
    and tangent are not evaluated again, and the path is the same as with every start
    evaluated; the final internal force gives the reactions without another evaluation.
    A predicted start is not that state: it is evaluated, one evaluation more per
    predicted increment (for a factorisation less)."""
    column, P, system = column_system()
    calls = []

    def counted(x):
        calls.append(1)
        return column.internal(x)
    counting = dataclasses.replace(system, internal=counted)
    path = load_stepping(counting, increment=0.1, max_increment=0.1, predictor=False)
    accepted = sum(1 for r in path.table if r.accepted)
    assert len(calls) == 1 + path.newton_iterations + len(path.table) - accepted
    calls.clear()
    predicted = load_stepping(counting, increment=0.1, max_increment=0.1)
    assert all(row.accepted for row in predicted.table)     # each but the first predicted
    assert len(calls) == 1 + predicted.newton_iterations + len(predicted.table) - 1
    res = newton(system, path.x, 1.0)
    assert np.array_equal(res.x, path.x) and np.array_equal(path.internal_force,
                                                            system.internal(path.x)[0])
    fresh = newton(system, np.zeros(2), 0.1)
    reused = newton(counting, fresh.x, 0.2, known=(fresh.x, fresh.internal_force, fresh.tangent))
    calls.clear()
    again = newton(counting, fresh.x, 0.2)
    assert np.array_equal(reused.x, again.x) and len(calls) == len(again.residuals)
    assert np.array_equal(system.reactions(path.x, internal_force=path.internal_force),
                          system.reactions(path.x))
