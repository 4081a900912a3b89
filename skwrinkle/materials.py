r"""Plane-stress elasticity and the penalty-parameter wrinkling model.

Everything here is plain numpy, vectorised over any trailing shape (typically
``(nelems, nqp)`` quadrature points). Strains and stresses are Voigt vectors
``(xx, yy, xy)`` with *engineering* shear strain, shape ``(3, ...)``; tangents are
``(3, 3, ...)``.

The wrinkling model (Liu, Jenkins & Schur 2001; Miyazaki & Nakamura; DESIGN.md §4.1)
classifies each point with the mixed criterion on the trial (taut) stress
:math:`\sigma_1 \ge \sigma_2` and the principal strains :math:`\varepsilon_1 \ge \varepsilon_2`

=========  =====================================  ==========================
state      condition                              stiffness
=========  =====================================  ==========================
taut       :math:`\sigma_2 > 0`                   :math:`D`
wrinkled   :math:`\sigma_2\le 0<\varepsilon_1`    compliance of the compressed
                                                  direction divided by P
slack      :math:`\varepsilon_1 \le 0`            :math:`P_s D`
=========  =====================================  ==========================

In the wrinkled state, in the principal frame (1 = tension direction),

.. math::  S^*_{11} = 1/E,\ S^*_{12} = -\nu/E,\ S^*_{22} = 1/(PE),\ S^*_{66} = 1/(PG),
           \quad D^* = (S^*)^{-1},

so that :math:`\sigma_1 \to E\varepsilon_1,\ \sigma_2 \to 0` as :math:`P \to 0`
(tension-field theory with free lateral contraction). Slack points take
:math:`P_s D` with :math:`P_s = P(1-\nu^2)/(1-P\nu^2)` (about 0.91 P), the one factor that
makes the stress continuous where wrinkled meets slack (:math:`\varepsilon_1 = 0`); it is
continuous where taut meets wrinkled (:math:`\sigma_2 = 0`) by construction. A jump
there would leave Newton flipping points between the two states without converging.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["STATE_NAMES", "SMALL_STRAIN_LIMIT", "LargeStrainWarning", "is_real_number",
           "check_number", "check_range", "Elastic", "Wrinkling", "plane_stress",
           "voigt_to_tensor", "principal", "strain_rotation", "MaterialResponse", "checked_strain",
           "elastic_response", "wrinkle_state", "TAUT", "WRINKLED", "SLACK"]

TAUT, WRINKLED, SLACK = 0, 1, 2
STATE_NAMES = ("taut", "wrinkled", "slack")
#: the principal strain beyond which a solution is out of the range of these laws,
#: linear in the (Green) strain: a small-strain material
SMALL_STRAIN_LIMIT = 0.1


class LargeStrainWarning(UserWarning):
    """A solution strains the material beyond :data:`SMALL_STRAIN_LIMIT`: its numbers
    are those of a small-strain law far outside its range (loads too large?)."""


def is_real_number(value) -> bool:
    """Whether ``value`` is one real number (a Python or numpy int or float, or a 0-d
    array of one): not a bool, a string, None or a sequence."""
    return np.ndim(value) == 0 and np.asarray(value).dtype.kind in "iuf"


def check_number(name, value, hint=""):
    """Raise a TypeError naming ``name`` unless ``value`` is one real number (a string
    such as ``"3500"`` would otherwise fail later in a comparison, naming nothing)."""
    if not is_real_number(value):
        raise TypeError(f"{name} = {value!r} is not allowed: {name} must be a number{hint}, "
                        f"not a {type(value).__name__}")


def check_range(name, value, low, high, low_open=True, high_open=True, hint=""):
    """Raise a ValueError naming ``name`` unless low < value < high (ends open or closed),
    a TypeError unless it is a number."""
    check_number(name, value, hint)
    ok_low = value > low if low_open else value >= low
    ok_high = value < high if high_open else value <= high
    if not (np.isfinite(value) and ok_low and ok_high):
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ValueError(f"{name} = {value!r} is not allowed: {name} must lie in "
                         f"{lb}{low}, {high}{hb}{hint}")


@dataclass(frozen=True)
class Elastic:
    """Isotropic linear elastic membrane: Young's modulus E [MPa], Poisson's ratio nu,
    thickness t [mm]."""

    E: float
    nu: float
    t: float

    def __post_init__(self):
        check_range("E", self.E, 0.0, np.inf, hint=" (Young's modulus in MPa)")
        check_range("nu", self.nu, -1.0, 0.5, hint=" (Poisson's ratio)")
        check_range("t", self.t, 0.0, np.inf, hint=" (thickness in mm)")

    @property
    def G(self) -> float:
        """Shear modulus E / (2(1 + nu))."""
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def D(self) -> np.ndarray:
        r"""Plane-stress stiffness :math:`\frac{E}{1-\nu^2}\begin{bmatrix}1&\nu&0\\ \nu&1&0\\0&0&\frac{1-\nu}{2}\end{bmatrix}`."""
        return plane_stress(self.E, self.nu)

    @property
    def bending_stiffness(self) -> float:
        r"""Plate bending stiffness :math:`D_b = E t^3 / (12(1-\nu^2))`."""
        return self.E * self.t**3 / (12.0 * (1.0 - self.nu**2))


@dataclass(frozen=True)
class Wrinkling(Elastic):
    """The penalty-parameter wrinkling membrane: :class:`Elastic` plus the penalty P,
    0 < P < 1, that softens the compressed direction of wrinkled and all directions of
    slack points.

    ``tangent='consistent'`` (default) returns the exact derivative of the stress,
    which makes Newton converge quadratically; ``'frozen'`` returns the secant
    :math:`T^T D^* T` of the paper's user subroutine (state and direction frozen)."""

    P: float = 1e-3
    tangent: str = "consistent"

    def __post_init__(self):
        super().__post_init__()
        check_range("P", self.P, 0.0, 1.0, hint=" (penalty parameter, typically 1e-3)")
        if self.tangent not in ("consistent", "frozen"):
            raise ValueError(f"tangent = {self.tangent!r} is not allowed: "
                             "choose 'consistent' or 'frozen'")

    @property
    def P_slack(self) -> float:
        """Slack stiffness factor P (1 - nu^2) / (1 - P nu^2): continuous stress at eps_1 = 0."""
        return self.P * (1.0 - self.nu**2) / (1.0 - self.P * self.nu**2)

    @property
    def D_wrinkled(self) -> np.ndarray:
        """Modified stiffness D* = (S*)^-1 in the principal frame (1 = tension)."""
        E, nu, P, G = self.E, self.nu, self.P, self.G
        S = np.array([[1.0 / E, -nu / E, 0.0],
                      [-nu / E, 1.0 / (P * E), 0.0],
                      [0.0, 0.0, 1.0 / (P * G)]])
        return np.linalg.inv(S)


def plane_stress(E: float, nu: float) -> np.ndarray:
    """Isotropic plane-stress stiffness in Voigt form (engineering shear)."""
    return E / (1.0 - nu**2) * np.array([[1.0, nu, 0.0],
                                         [nu, 1.0, 0.0],
                                         [0.0, 0.0, 0.5 * (1.0 - nu)]])


def voigt_to_tensor(s) -> np.ndarray:
    """Voigt stress (xx, yy, xy) (3, ...) to a symmetric tensor (2, 2, ...)."""
    return np.array([[s[0], s[2]], [s[2], s[1]]])


def principal(a, b, c):
    """Principal values and the angle of the major one of the symmetric tensor
    [[a, c], [c, b]]: returns (p1 >= p2, theta) with theta from x to axis 1."""
    m = 0.5 * (a + b)
    r = np.hypot(0.5 * (a - b), c)
    return m + r, m - r, 0.5 * np.arctan2(2.0 * c, a - b)


def strain_rotation(theta) -> np.ndarray:
    """T with eps' = T eps for Voigt strains (engineering shear) in axes rotated by
    theta; stresses rotate back with sigma = T^T sigma' and D = T^T D' T."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c * c, s * s, c * s],
                     [s * s, c * c, -c * s],
                     [-2 * c * s, 2 * c * s, c * c - s * s]])


@dataclass(frozen=True)
class MaterialResponse:
    """What the material law returns at a set of points."""

    stress: np.ndarray     # (3, ...) Voigt stress (2nd Piola-Kirchhoff for the membrane)
    tangent: np.ndarray    # (3, 3, ...) d stress / d strain
    state: np.ndarray      # (...) int8: TAUT, WRINKLED, SLACK
    direction: np.ndarray  # (2, ...) unit tension direction (major principal stress)


def checked_strain(strain) -> np.ndarray:
    """``strain`` as a float array of shape (3, ...), or an error: a ValueError for another
    shape, a FloatingPointError for NaN or inf (a diverged solution must not come back
    as a stress marked taut)."""
    strain = np.asarray(strain, dtype=float)
    if strain.shape[:1] != (3,):
        raise ValueError(f"strain must have shape (3, ...), got {strain.shape}")
    if not np.all(np.isfinite(strain)):
        raise FloatingPointError("strain contains NaN or inf: the solution diverged")
    return strain


def elastic_response(material: Elastic, strain) -> MaterialResponse:
    """Linear isotropic plane stress at every point (no wrinkling): everything taut."""
    strain = checked_strain(strain)
    D = material.D
    stress = np.einsum("ij,j...->i...", D, strain)
    _, _, theta = principal(stress[0], stress[1], stress[2])
    tangent = np.broadcast_to(D.reshape(3, 3, *([1] * (strain.ndim - 1))),
                              (3, 3) + strain.shape[1:]).copy()
    return MaterialResponse(stress, tangent, np.zeros(strain.shape[1:], np.int8),
                            np.array([np.cos(theta), np.sin(theta)]))


def wrinkle_state(material: Wrinkling, strain) -> MaterialResponse:
    r"""Stress, tangent, state and tension direction of the wrinkling membrane.

    ``strain`` is a Voigt strain ``(3, ...)`` with engineering shear. The trial stress
    :math:`\sigma^{tr} = D\varepsilon` and the strain share principal axes (isotropy), so
    the whole update happens in that frame: :math:`\sigma' = D^*\varepsilon'`,
    :math:`\sigma = T^T\sigma'`. The consistent tangent adds, in the principal frame,
    the shear term :math:`(\sigma_1-\sigma_2)/(2(\varepsilon_1-\varepsilon_2))` that
    accounts for the rotation of the tension direction with the strain.
    """
    strain = checked_strain(strain)
    D = material.D
    trial = np.einsum("ij,j...->i...", D, strain)
    _, sig2, theta = principal(trial[0], trial[1], trial[2])
    eps1, eps2, _ = principal(strain[0], strain[1], 0.5 * strain[2])

    state = np.full(strain.shape[1:], WRINKLED, dtype=np.int8)
    virgin = (eps1 == 0.0) & (eps2 == 0.0)           # unstrained: taut stiffness
    state[(sig2 > 0.0) | virgin] = TAUT
    state[(eps1 <= 0.0) & ~virgin] = SLACK

    # stiffness in the principal frame, per state
    Dp = np.zeros((3, 3) + state.shape)
    for s, Ds in ((TAUT, D), (WRINKLED, material.D_wrinkled), (SLACK, material.P_slack * D)):
        Dp[..., state == s] = Ds[:, :, None]
    eps_p = np.array([eps1, eps2, np.zeros_like(eps1)])
    sig_p = np.einsum("ij...,j...->i...", Dp, eps_p)

    T = strain_rotation(theta)
    stress = np.einsum("ki...,k...->i...", T, sig_p)
    if material.tangent == "consistent":
        w = state == WRINKLED
        Dp[2, 2, w] = 0.5 * (sig_p[0, w] - sig_p[1, w]) / (eps1[w] - eps2[w])
    tangent = np.einsum("ki...,kl...,lj...->ij...", T, Dp, T)
    return MaterialResponse(stress, tangent, state,
                            np.array([np.cos(theta), np.sin(theta)]))
