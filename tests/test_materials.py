"""The wrinkling material at single points: VERIFICATION.md §1.1-1.2, tangents, errors."""
import numpy as np
import pytest

from skwrinkle.materials import (SLACK, TAUT, WRINKLED, Elastic, Wrinkling, elastic_response,
                                 plane_stress, principal, strain_rotation, wrinkle_state)

E, NU, T = 3500.0, 0.3, 0.01


def point(strain):
    return np.asarray(strain, float).reshape(3, 1)


@pytest.mark.parametrize("P", [1e-2, 1e-3, 1e-6])
def test_uniaxial_tension_field_limit(P):
    """A strip stretched along x with more lateral contraction than Poisson's: sigma_xx
    is E eps_xx (not E/(1-nu^2) eps_xx) and sigma_yy vanishes as P -> 0, with the exact
    penalty values of D* = (S*)^-1 to machine precision."""
    m = Wrinkling(E, NU, T, P)
    e, lateral = 1e-3, -0.5e-3
    r = wrinkle_state(m, point([e, lateral, 0.0]))
    assert r.state[0] == WRINKLED
    exact_xx = E / (1 - P * NU**2) * (e + P * NU * lateral)
    exact_yy = P * E / (1 - P * NU**2) * (NU * e + lateral)
    assert r.stress[0, 0] == pytest.approx(exact_xx, rel=1e-14)
    assert r.stress[1, 0] == pytest.approx(exact_yy, rel=1e-12, abs=1e-15)
    assert abs(r.stress[0, 0] / (E * e) - 1) < 2 * P
    assert abs(r.stress[0, 0] / (E * e / (1 - NU**2)) - 1) > 0.08  # the 1/(1-nu^2) trap
    assert abs(r.stress[1, 0]) < P * E * e


def test_pure_shear_gives_quarter_of_E_t_g():
    """Pure shear g: wrinkled at 45 degrees with N_xy = E t g / 4 in the limit P -> 0,
    approached linearly in P (a taut membrane would give E t g / (2(1 + nu)))."""
    g = 2e-3
    errors = []
    for P in (1e-2, 1e-3, 1e-4):
        r = wrinkle_state(Wrinkling(E, NU, T, P), point([0.0, 0.0, g]))
        assert r.state[0] == WRINKLED
        assert np.degrees(np.arctan2(r.direction[1, 0], r.direction[0, 0])) == pytest.approx(45.0)
        errors.append(abs(T * r.stress[2, 0] / (E * T * g / 4) - 1))
    assert errors[-1] < 1e-3
    rate = np.polyfit(np.log([1e-2, 1e-3, 1e-4]), np.log(errors), 1)[0]
    assert rate == pytest.approx(1.0, abs=0.05)
    taut = elastic_response(Elastic(E, NU, T), point([0.0, 0.0, g]))
    assert taut.stress[2, 0] == pytest.approx(E * g / (2 * (1 + NU)))


@pytest.mark.parametrize("e, g", [(1e-3, 2e-3), (-5e-4, 1e-3), (2e-3, 4e-3)])
def test_simple_shear_wrinkled_closed_form(e, g):
    """eps = (0, e, g) beyond the threshold: sigma = E eps1 n (x) n with n at
    theta = atan2(g, -e)/2 and N_xy = E t eps1 g / (4R)."""
    P = 1e-7
    r = wrinkle_state(Wrinkling(E, NU, T, P), point([0.0, e, g]))
    R = 0.5 * np.hypot(e, g)
    eps1 = 0.5 * e + R
    theta = 0.5 * np.arctan2(g, -e)
    assert r.state[0] == WRINKLED
    n = np.array([np.cos(theta), np.sin(theta)])
    assert abs(r.direction[:, 0] @ n) == pytest.approx(1.0, abs=1e-12)
    expected = E * eps1 * np.array([n[0]**2, n[1]**2, n[0] * n[1]])
    assert np.allclose(r.stress[:, 0], expected, rtol=1e-5, atol=1e-5 * E * eps1)
    assert T * r.stress[2, 0] == pytest.approx(E * T * eps1 * g / (4 * R), rel=1e-5)


def test_prestretch_threshold():
    """With pre-stretch e > 0 the point stays taut while g^2 < 4 e^2 nu / (1 - nu)^2."""
    m = Wrinkling(E, NU, T, 1e-3)
    e = 1e-3
    g_crit = 2 * e * np.sqrt(NU) / (1 - NU)
    gs = g_crit * np.array([0.5, 0.99, 1.01, 2.0])
    r = wrinkle_state(m, np.array([np.zeros(4), np.full(4, e), gs]))
    assert list(r.state) == [TAUT, TAUT, WRINKLED, WRINKLED]


def test_slack_under_biaxial_compression():
    m = Wrinkling(E, NU, T, 1e-3)
    strain = point([-1e-3, -2e-3, 1e-4])
    r = wrinkle_state(m, strain)
    assert r.state[0] == SLACK
    P_slack = 1e-3 * (1 - NU**2) / (1 - 1e-3 * NU**2)
    assert np.allclose(r.stress[:, 0], P_slack * plane_stress(E, NU) @ strain[:, 0], rtol=1e-12)


def random_strains(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(scale=1e-3, size=(3, n))


@pytest.mark.parametrize("P", [1e-1, 1e-3])
def test_consistent_tangent_matches_finite_differences(P):
    """Central differences of the stress in every state, away from state switches."""
    m = Wrinkling(E, NU, T, P)
    strain = random_strains(400)
    r = wrinkle_state(m, strain)
    assert set(np.unique(r.state)) == {TAUT, WRINKLED, SLACK}
    h = 1e-9
    for j in range(3):
        d = np.zeros((3, 1))
        d[j] = h
        plus, minus = wrinkle_state(m, strain + d), wrinkle_state(m, strain - d)
        same = (plus.state == r.state) & (minus.state == r.state)
        fd = (plus.stress - minus.stress) / (2 * h)
        err = np.abs(fd - r.tangent[:, j])[:, same].max() / np.abs(r.tangent).max()
        assert err < 1e-6


def test_frozen_tangent_is_the_rotated_modified_stiffness():
    m = Wrinkling(E, NU, T, 1e-3, tangent="frozen")
    strain = point([0.0, 1e-4, 2e-3])
    r = wrinkle_state(m, strain)
    theta = np.arctan2(r.direction[1, 0], r.direction[0, 0])
    Tr = strain_rotation(theta)
    assert np.allclose(r.tangent[:, :, 0], Tr.T @ m.D_wrinkled @ Tr, rtol=1e-12, atol=1e-9)
    assert np.allclose(r.stress[:, 0], r.tangent[:, :, 0] @ strain[:, 0], rtol=1e-10)


def test_residual_compression_is_proportional_to_P():
    """The minor principal stress at wrinkled points is of order P E |eps|."""
    strain = random_strains(2000, seed=1)
    ratios = []
    for P in (1e-2, 1e-3, 1e-4):
        r = wrinkle_state(Wrinkling(E, NU, T, P), strain)
        s1, s2, _ = principal(*r.stress)
        w = r.state == WRINKLED
        scale = E * np.abs(strain[:, w]).max(axis=0)
        assert np.all(np.abs(s2[w]) <= 2 * P * scale)
        ratios.append(np.abs(s2[w]).max() / P)
    assert ratios[0] / ratios[-1] == pytest.approx(1.0, rel=0.05)


def test_objectivity_of_the_material_frame():
    """Rotating the strain rotates stress and tangent, leaves the state unchanged."""
    m = Wrinkling(E, NU, T, 1e-3)
    strain = random_strains(50, seed=2)
    r = wrinkle_state(m, strain)
    Q = strain_rotation(0.7)
    rr = wrinkle_state(m, Q @ strain)
    assert np.array_equal(rr.state, r.state)
    Qs = np.linalg.inv(Q).T                   # stresses transform with Q^-T
    assert np.allclose(rr.stress, Qs @ r.stress, rtol=1e-9, atol=1e-9)


def test_elastic_state_continuity_at_the_taut_wrinkled_boundary():
    """At sigma_2 = 0 the wrinkled and taut stresses coincide."""
    m = Wrinkling(E, NU, T, 1e-3)
    e = 1e-3
    near = wrinkle_state(m, np.array([[e, e], [-NU * e * (1 - 1e-9), -NU * e * (1 + 1e-9)],
                                      [0.0, 0.0]]))
    assert list(near.state) == [TAUT, WRINKLED]
    assert np.allclose(near.stress[:, 0], near.stress[:, 1], rtol=1e-6, atol=1e-6)


def test_stress_continuity_at_the_wrinkled_slack_boundary():
    """At eps_1 = 0 the wrinkled and slack stresses coincide (no jump for Newton to
    chatter on)."""
    m = Wrinkling(E, NU, T, 1e-2)
    e2 = -1e-3
    near = wrinkle_state(m, np.array([[1e-12, -1e-12], [e2, e2], [0.0, 0.0]]))
    assert list(near.state) == [WRINKLED, SLACK]
    assert np.allclose(near.stress[:, 0], near.stress[:, 1], rtol=1e-6, atol=1e-9 * E * abs(e2))
    assert abs(near.stress[1, 0]) > 1e-3 * E * abs(e2)     # a real (penalty) stress


@pytest.mark.parametrize("kwargs, name", [
    (dict(E=-1.0, nu=0.3, t=0.01), "E"),
    (dict(E=1.0, nu=0.5, t=0.01), "nu"),
    (dict(E=1.0, nu=-1.0, t=0.01), "nu"),
    (dict(E=1.0, nu=0.3, t=0.0), "t"),
    (dict(E=1.0, nu=0.3, t=0.01, P=0.0), "P"),
    (dict(E=1.0, nu=0.3, t=0.01, P=1.0), "P"),
    (dict(E=np.nan, nu=0.3, t=0.01), "E"),
])
def test_bad_parameters_are_named(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} = "):
        Wrinkling(**kwargs)


def test_bad_strain_input():
    m = Wrinkling(E, NU, T)
    with pytest.raises(ValueError, match="shape"):
        wrinkle_state(m, np.zeros((2, 4)))
    with pytest.raises(FloatingPointError, match="NaN"):
        wrinkle_state(m, np.full((3, 1), np.nan))
    with pytest.raises(ValueError, match="tangent"):
        Wrinkling(E, NU, T, tangent="secant")
