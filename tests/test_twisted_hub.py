"""The twisted-hub annulus against its tension-field solution: the closed form itself
(equilibrium, continuity, the radial displacement's ODE), then the global analysis's
wrinkled radius on a mesh sequence and the spiral direction of the tension."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.twisted_hub import (TwistedHub, taut_field_radius, tension_angle,
                                            wrinkled_radius)
from skwrinkle.materials import WRINKLED

HUB = TwistedHub()


def test_tension_field_is_in_equilibrium_and_continuous():
    tf = HUB.tension_field()
    assert HUB.R_in < tf.L < HUB.R_out
    r = np.linspace(HUB.R_in * 1.001, HUB.R_out, 4001)
    N_r, N_t, N_rt = tf.stress(r)
    assert N_r[-1] == pytest.approx(HUB.N_out, rel=1e-12)             # the rim's tension
    dr = np.gradient(r * N_r, r)                                      # (r N_r)' = N_theta
    assert np.allclose(dr[5:-5], N_t[5:-5], rtol=2e-3, atol=1e-6)
    wrinkled = r < tf.L
    assert np.allclose(N_r[wrinkled] * N_t[wrinkled], N_rt[wrinkled]**2, rtol=1e-10)
    assert np.all(N_r[~wrinkled] * N_t[~wrinkled] > N_rt[~wrinkled]**2)   # taut outside
    left, right = tf.stress(tf.L * (1 - 1e-9)), tf.stress(tf.L * (1 + 1e-9))
    assert np.allclose(left, right, rtol=1e-6)


def test_closed_form_radial_displacement_solves_its_ode():
    """u_r' cos^2 psi - (u_r/r) sin^2 psi = eps_1 cos 2psi with u_r(a) = 0, integrated
    numerically, meets the taut zone's u_r at L: the condition that fixes L."""
    tf = HUB.tension_field()
    Et, nu, a, m, K = HUB.E * HUB.thickness, HUB.nu, HUB.R_in, HUB.m, tf.K

    def ode(r, u):
        cos2 = 1 - m**2 / (K * r**2)
        eps1 = K / (Et * r * np.sqrt(K - m**2 / r**2))
        return [(eps1 * (2 * cos2 - 1) + u[0] / r * (1 - cos2)) / cos2]

    u = solve_ivp(ode, (a, tf.L), [0.0], rtol=1e-12, atol=1e-16).y[0, -1]
    N_r, N_t, _ = tf.stress(tf.L * (1 + 1e-12))
    assert u == pytest.approx(tf.L * (N_t - nu * N_r) / Et, rel=1e-8)


def test_no_wrinkles_below_the_onset_torque():
    calm = TwistedHub(torque=0.9 * HUB.onset_torque)
    assert calm.tension_field().L == calm.R_in
    result = solve_description(TwistedHub(torque=0.9 * HUB.onset_torque,
                                          radial_divisions=8).description())
    assert not np.any(result.membrane.state == WRINKLED)


@pytest.fixture(scope="module")
def sequence():
    return {n: solve_description(TwistedHub(radial_divisions=n).description()) for n in (8, 16, 32)}


def test_wrinkled_radius_converges_to_the_tension_field(sequence):
    """|L_h - L| falls with h (fitted rate > 1) to 0.25 % of L on 32 rings."""
    L = HUB.tension_field().L
    h = np.array([(HUB.R_out - HUB.R_in) / n for n in sequence])
    error = np.array([abs(wrinkled_radius(r, HUB.E, HUB.nu) - L) for r in sequence.values()])
    rate = np.polyfit(np.log(h), np.log(error), 1)[0]
    assert rate > 1.0
    assert error[-1] < 2.5e-3 * L


def test_taut_field_converges_to_the_tension_field(sequence):
    """The Lamé field fitted to the taut zone's displacements puts its zero minor stress
    ever nearer L: errors -2.0e-2, -7.9e-3, -2.9e-3 mm measured on 8, 16, 32 rings."""
    L = HUB.tension_field().L
    h = np.array([(HUB.R_out - HUB.R_in) / n for n in sequence])
    error = np.array([abs(taut_field_radius(r, HUB)[0] - L) for r in sequence.values()])
    assert np.all(np.diff(error) < 0)
    assert np.polyfit(np.log(h), np.log(error), 1)[0] > 1.2
    assert error[-1] < 2.5e-3 * L


def test_tension_spirals_at_the_tension_field_angle(sequence):
    """In the wrinkled zone the tension (wrinkle) direction leans from the radius by
    psi(r) = atan(m / sqrt(K r^2 - m^2)) (53 degrees at the hub, 32 at r = 1.5): the mean
    angle error halves with h (5.7, 2.7, 1.4 degrees measured on 8, 16, 32 rings)."""
    tf = HUB.tension_field()
    errors = []
    for result in sequence.values():
        radius, angle = tension_angle(result)
        wrinkled = result.membrane.state == WRINKLED
        expected = tf.angle(radius[wrinkled])
        assert np.all(expected > np.radians(20))                   # a spiral, not radial
        errors.append(np.degrees(np.abs(angle[wrinkled] - expected)).mean())
    h = [(HUB.R_out - HUB.R_in) / n for n in sequence]
    assert np.polyfit(np.log(h), np.log(errors), 1)[0] > 0.8
    assert errors[-1] < 1.6
