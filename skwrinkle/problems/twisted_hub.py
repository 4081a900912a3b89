r"""The annulus on a twisted hub: Stein & Hedgepeth's tension-field problem, as a description.

An annular membrane :math:`a < r < b` is bonded to a rigid hub at :math:`r = a` (held:
u = v = 0) and pulled at its rim :math:`r = b` by a dead radial tension :math:`N_0` [N/mm]
and a dead tangential one :math:`m/b^2` that twists it by the torque
:math:`M = 2\pi m` [N mm] against the hub. Equilibrium of every ring gives the shear flow

.. math::  N_{r\theta} = m / r^2 .

Near the hub the shear wins and the membrane wrinkles along spirals. **Tension-field
solution** (Stein & Hedgepeth 1961, NASA TN D-813, for the theory; the closed form for
these boundary conditions is derived here and is what :class:`TensionField` computes).
In the wrinkled zone :math:`a < r < L` the stress is uniaxial, :math:`N_r N_\theta =
N_{r\theta}^2`, and radial equilibrium :math:`(rN_r)' = N_\theta` gives

.. math::  r N_r = \sqrt{K - m^2/r^2}, \qquad
           \tan\psi = \frac{N_{r\theta}}{N_r} = \frac{m}{\sqrt{K r^2 - m^2}},

:math:`\psi` the angle of the tension (and wrinkle) direction from the radius. With
:math:`s = m^2/K`, coaxial strain and stress, :math:`\varepsilon_1 = (N_r + N_\theta)/(Et)`
along the tension and the hub's :math:`u_r(a) = 0`, the radial displacement integrates in
closed form:

.. math::  u_r(r) = \frac{\sqrt K}{2Et}\sqrt{1 - \frac{s}{r^2}}
           \left[\ln\frac{r^2 - s}{a^2 - s} + \frac{s}{r^2 - s} - \frac{s}{a^2 - s}\right].

Outside, :math:`L < r < b`, the taut Lamé field :math:`N_r = A + B/r^2`,
:math:`N_\theta = A - B/r^2` with :math:`A + B/b^2 = N_0`. At :math:`r = L` the minor
principal stress vanishes, :math:`A^2L^4 = B^2 + m^2`, :math:`N_r` is continuous (which
fixes K) and so is :math:`u_r = r(N_\theta - \nu N_r)/(Et)`: one equation for L, solved
by bisection. L depends on :math:`m/(N_0 a^2)`, b/a and ν, not on E t. The wrinkles
start at the hub at the torque :math:`m_{cr} = a^2\sqrt{N_r(a) N_\theta(a)}` of the taut
field; above :math:`m_{max}` no tension field with :math:`N_r(a) > 0` exists and the
problem is refused.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from skfem import MeshQuad1

from ..materials import WRINKLED, check_number, plane_stress, principal
from .description import EdgeTraction, MembraneProblem, Support
from .sheared_rectangle import strip_half_wavelength

__all__ = ["TwistedHub", "TensionField", "SpiralEstimate", "thin_hub", "spiral_estimate",
           "transverse_excess",
           "wrinkled_radius", "wrinkled_area_radius", "taut_field_radius", "tension_angle"]


@dataclass(frozen=True)
class TensionField:
    """The tension-field solution: wrinkled radius ``L`` [mm], the taut Lamé constants
    ``A``, ``B`` [N/mm, N] and the wrinkled zone's ``K`` [N^2]; ``m`` = M/(2 pi)."""

    a: float
    b: float
    m: float
    L: float
    A: float
    B: float
    K: float

    def stress(self, r):
        """(N_r, N_theta, N_rtheta) [N/mm] at radii ``r``."""
        r = np.asarray(r, dtype=float)
        wrinkled = r < self.L
        f = np.sqrt(np.maximum(self.K - self.m**2 / r**2, 0.0))
        N_r = np.where(wrinkled, f / r, self.A + self.B / r**2)
        N_t = np.where(wrinkled, self.m**2 / (r**3 * np.maximum(f, 1e-300)),
                       self.A - self.B / r**2)
        return N_r, N_t, self.m / r**2

    def angle(self, r):
        """Angle psi [rad] of the tension direction from the radius, in (0, pi/2)."""
        N_r, N_t, N_rt = self.stress(r)
        return 0.5 * np.arctan2(2 * N_rt, N_r - N_t)


def _lame(R, b, N0, m):
    """A, B of the taut field with A + B/b^2 = N0 and a zero minor stress at R."""
    c2, c1, c0 = R**4 / b**4 - 1.0, -2.0 * N0 * R**4 / b**2, N0**2 * R**4 - m**2
    disc = c1**2 - 4.0 * c2 * c0
    if disc < 0:
        return None
    B = (-c1 - np.sqrt(disc)) / (2.0 * c2)
    A = N0 - B / b**2
    return (A, B) if (A - B / R**2) > 0 and (A + B / R**2) > 0 else None


def _mismatch(R, a, b, N0, m, Et, nu):
    """u_r of the wrinkled zone minus that of the taut zone at R (nan if no field)."""
    lame = _lame(R, b, N0, m)
    if lame is None:
        return np.nan
    A, B = lame
    K = (R * (A + B / R**2))**2 + m**2 / R**2
    s = m**2 / K
    if a**2 <= s:
        return np.nan
    wrinkled = (np.sqrt(K) / (2 * Et) * np.sqrt(1 - s / R**2)
                * (np.log((R**2 - s) / (a**2 - s)) + s / (R**2 - s) - s / (a**2 - s)))
    return wrinkled - R * ((1 - nu) * A - (1 + nu) * B / R**2) / Et


@dataclass(frozen=True)
class TwistedHub:
    """The twisted-hub annulus (mm, N, MPa): hub radius ``R_in``, rim ``R_out``, rim
    tension ``N_out`` [N/mm], ``torque`` M [N mm]; a polar grid of quadrilaterals with
    ``radial_divisions`` rings (boundaries ``hub`` and ``rim``)."""

    R_in: float = 1.0
    R_out: float = 5.0
    N_out: float = 0.01
    torque: float = 2 * np.pi * 0.02
    E: float = 1000.0
    nu: float = 0.3
    thickness: float = 1.0
    penalty: float = 1e-3
    radial_divisions: int = 16

    def __post_init__(self):
        for name in ("R_in", "R_out", "N_out", "torque", "E", "nu", "thickness", "penalty"):
            check_number(name, getattr(self, name))
        if not 0 < self.R_in < self.R_out:
            raise ValueError(f"R_in = {self.R_in!r}, R_out = {self.R_out!r} are not allowed: "
                             "0 < R_in < R_out (mm)")
        if not (self.N_out > 0 and self.torque > 0):
            raise ValueError(f"N_out = {self.N_out!r}, torque = {self.torque!r} are not "
                             "allowed: both > 0 (N/mm, N mm)")
        if isinstance(self.radial_divisions, bool) or not isinstance(self.radial_divisions, int) \
                or self.radial_divisions < 2:
            raise ValueError(f"radial_divisions = {self.radial_divisions!r} is not allowed: "
                             "an integer >= 2")

    @property
    def m(self) -> float:
        return self.torque / (2 * np.pi)

    @property
    def onset_torque(self) -> float:
        """M at which the taut field first wrinkles at the hub, 2 pi a^2 sqrt(N_r N_theta)."""
        a, b, nu = self.R_in, self.R_out, self.nu
        A = self.N_out / (1 + a**2 * (1 - nu) / ((1 + nu) * b**2))
        N_r = 2 * A / (1 + nu)
        return 2 * np.pi * a**2 * np.sqrt(N_r * nu * N_r)

    def tension_field(self) -> TensionField:
        """The closed-form tension-field solution (module docstring)."""
        a, b, m, N0 = self.R_in, self.R_out, self.m, self.N_out
        if self.torque <= self.onset_torque:           # taut: Lame with u_r(a) = 0
            ratio = a**2 * (1 - self.nu) / (1 + self.nu)
            A = N0 / (1 + ratio / b**2)
            return TensionField(a, b, m, a, A, A * ratio, 0.0)
        Et = self.E * self.thickness
        R = np.linspace(a, b, 2001)[1:-1]
        g = np.array([_mismatch(r, a, b, N0, m, Et, self.nu) for r in R])
        change = np.flatnonzero(np.isfinite(g[:-1]) & np.isfinite(g[1:]) & (g[:-1] * g[1:] <= 0))
        if change.size == 0:
            raise ValueError(f"torque = {self.torque:g} N mm is not allowed: above the largest "
                             f"torque whose tension field keeps N_r(R_in) > 0 for N_out = "
                             f"{self.N_out:g} N/mm (reduce the torque or raise N_out)")
        L = brentq(_mismatch, R[change[0]], R[change[0] + 1], args=(a, b, N0, m, Et, self.nu),
                   xtol=1e-14 * b)
        A, B = _lame(L, b, N0, m)
        return TensionField(a, b, m, L, A, B, (L * (A + B / L**2))**2 + m**2 / L**2)

    def mesh(self):
        """Polar grid: ``radial_divisions`` rings, square-ish cells at r = 2 R_in."""
        n_r = self.radial_divisions
        h = (self.R_out - self.R_in) / n_r
        n_t = max(8, int(np.ceil(2 * np.pi * min(2 * self.R_in, self.R_out) / h)))
        r = np.linspace(self.R_in, self.R_out, n_r + 1)
        theta = 2 * np.pi * np.arange(n_t) / n_t
        R, T = np.meshgrid(r, theta, indexing="ij")
        points = np.array([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel()])
        index = np.arange((n_r + 1) * n_t).reshape(n_r + 1, n_t)
        i, j = np.meshgrid(np.arange(n_r), np.arange(n_t), indexing="ij")
        jn = (j + 1) % n_t
        quads = np.array([index[i, j], index[i + 1, j], index[i + 1, jn], index[i, jn]])
        mesh = MeshQuad1(points, quads.reshape(4, -1))
        radius = lambda x: np.hypot(x[0], x[1])  # noqa: E731
        return mesh.with_boundaries({"hub": lambda x: radius(x) < self.R_in + 0.25 * h,
                                     "rim": lambda x: radius(x) > self.R_out - 0.25 * h})

    def description(self) -> MembraneProblem:
        return MembraneProblem(
            self.mesh(), E=self.E, nu=self.nu, thickness=self.thickness, penalty=self.penalty,
            loads=(EdgeTraction("rim", normal=self.N_out, tangential=self.m / self.R_out**2),),
            supports=(Support("hub"),), name="twisted-hub annulus")


def wrinkled_area_radius(result, R_in: float) -> float:
    r"""The wrinkled radius of a global result from its state map: the wrinkled area
    :math:`A_w` of the annulus gives :math:`L = \sqrt{R_{in}^2 + A_w/\pi}` (a staircase
    in the mesh size: whole rows of quadrature points change state together)."""
    m = result.membrane
    return float(np.sqrt(R_in**2 + m.basis.dx[m.state == WRINKLED].sum() / np.pi))


def wrinkled_radius(result, E: float, nu: float) -> float:
    r"""The wrinkled radius of a global result where the minor principal *trial* stress
    :math:`\sigma_2(D : E)` (negative where the membrane wrinkles) changes sign, its ring
    means (quadrature points grouped by radius) interpolated linearly: a measure that
    converges smoothly with the mesh, where the state map moves in whole rows."""
    m = result.membrane
    x = np.asarray(m.basis.global_coordinates())
    radius = np.hypot(x[0], x[1]).ravel()
    trial = np.einsum("ij,j...->i...", plane_stress(E, nu), m.strain)
    minor = principal(*trial)[1].ravel()
    step = 1e-3 * (radius.max() - radius.min()) / np.sqrt(m.mesh.nelements)
    rings, which = np.unique(np.round(radius / step).astype(np.int64), return_inverse=True)
    count = np.bincount(which)
    r = np.bincount(which, radius) / count
    s = np.bincount(which, minor) / count
    cross = np.flatnonzero((s[:-1] <= 0) & (s[1:] > 0))
    if cross.size == 0:
        return float(r[0]) if s[0] > 0 else float(r[-1])
    i = cross[0]
    return float(r[i] - s[i] * (r[i + 1] - r[i]) / (s[i + 1] - s[i]))


def taut_field_radius(result, hub: "TwistedHub") -> tuple[float, float, float]:
    r"""The wrinkled radius implied by the taut zone of a global result: the Lamé
    constants A, B fitted (least squares) to the nodal radial displacements
    :math:`u_r = r[(1-\nu)A - (1+\nu)B/r^2]/(Et)` outside the wrinkles (beyond a quarter
    of the way from :func:`wrinkled_radius` to the rim), then
    :math:`L = ((B^2 + m^2)/A^2)^{1/4}`, where the minor stress of that field vanishes.
    Returns (L, A, B)."""
    m = result.membrane
    p, u = m.mesh.p, m.displacement
    r = np.hypot(p[0], p[1])
    u_r = (u[0] * p[0] + u[1] * p[1]) / r
    start = wrinkled_radius(result, hub.E, hub.nu)
    outside = r > start + 0.25 * (hub.R_out - start)
    Et = hub.E * hub.thickness
    M = np.array([r[outside] * (1 - hub.nu) / Et, -(1 + hub.nu) / (r[outside] * Et)]).T
    A, B = np.linalg.lstsq(M, u_r[outside], rcond=None)[0]
    return float(((B**2 + hub.m**2) / A**2)**0.25), float(A), float(B)


def tension_angle(result) -> tuple[np.ndarray, np.ndarray]:
    """Radius and angle [rad] of the tension direction from the radius at every
    quadrature point (sign: positive counter-clockwise from the outward radius, folded
    into (-pi/2, pi/2])."""
    m = result.membrane
    x = np.asarray(m.basis.global_coordinates())
    radial = np.arctan2(x[1], x[0])
    tension = np.arctan2(m.direction[1], m.direction[0])
    angle = (tension - radial + 0.5 * np.pi) % np.pi - 0.5 * np.pi
    return np.hypot(x[0], x[1]), angle


def thin_hub(radial_divisions: int = 32, torque_ratio: float = 2.0, **changes) -> TwistedHub:
    r"""A thin Kapton-like hub that wrinkles visibly (mm, N, MPa): a 50 mm annulus on a
    10 mm hub (R_in = 5, R_out = 25), t = 25 µm, E = 3530 MPa, ν = 0.3, rim tension
    N_out = 0.1 N/mm (4 MPa), torque :math:`M = 2\pi m` with
    :math:`m = ` ``torque_ratio`` :math:`\cdot N_{out} R_{in}^2` (2: the built-in hub's
    ratio, so the same L/R_in). ``changes`` override any other field of :class:`TwistedHub`."""
    fields = dict(R_in=5.0, R_out=25.0, N_out=0.1, E=3530.0, nu=0.3, thickness=0.025,
                  penalty=1e-3, radial_divisions=radial_divisions)
    fields.update(changes)
    fields.setdefault("torque", 2 * np.pi * torque_ratio * fields["N_out"] * fields["R_in"]**2)
    return TwistedHub(**fields)


@dataclass(frozen=True)
class SpiralEstimate:
    """Our estimate of the spiral wrinkles at radius ``r`` [mm]: half-wavelength
    ``half_wavelength`` [mm] across them, ``count`` (whole waves round the circle r),
    ``amplitude`` [mm], the wrinkle length ``ell`` [mm] from the hub to L along the
    tension direction and the tension angle ``angle`` [rad] from the radius at r."""

    r: float
    half_wavelength: float
    count: float
    amplitude: float
    ell: float
    angle: float


def spiral_estimate(hub: TwistedHub, r: float | None = None, excess: float | None = None,
                    outer: float | None = None) -> SpiralEstimate:
    r"""The spiral wrinkles of the tension field at radius ``r`` (default: the middle of
    the wrinkled ring, :math:`(R_{in} + L)/2`) by the strip model of
    :func:`skwrinkle.problems.sheared_rectangle.wrinkle_estimates` (ours, not a
    published formula). A wrinkle runs along the tension direction from the hub to L
    (or to ``outer`` [mm], the radius a shell's wrinkles reach),
    :math:`\ell = \int_a^L dr/\cos\psi`; out-of-plane equilibrium with the buckling
    stress of a strip :math:`\lambda` wide gives the half-wavelength across it

    .. math::  \lambda = \left[\frac{\pi^2 E t^2 \ell^2}{12(1-\nu^2)\sigma_1}\right]^{1/4},

    :math:`\sigma_1 = (N_r + N_\theta)/t` at r. The circle r crosses the crests at
    :math:`\psi` from their normal, so it holds :math:`n = 2\pi r\cos\psi/(2\lambda)`
    waves (2n sign changes of w). With ``excess`` :math:`= -(\varepsilon_2 +
    \nu\varepsilon_1)`, the transverse strain the wrinkles take up (from a global
    result), the amplitude is :math:`A = (2\lambda/\pi)\sqrt{excess}` (nan without it)."""
    field = hub.tension_field()
    if field.L <= hub.R_in:
        raise ValueError(f"torque = {hub.torque:g} N mm does not wrinkle this hub "
                         f"(onset {hub.onset_torque:g} N mm): no spiral wrinkles to estimate")
    r = 0.5 * (hub.R_in + field.L) if r is None else float(r)
    if not hub.R_in <= r <= field.L:
        raise ValueError(f"r = {r!r} is not allowed: inside the wrinkled ring "
                         f"[{hub.R_in:g}, {field.L:g}] mm")
    outer = field.L if outer is None else float(outer)
    if not hub.R_in < outer <= hub.R_out:
        raise ValueError(f"outer = {outer!r} is not allowed: in ({hub.R_in:g}, {hub.R_out:g}] mm")
    radii = np.linspace(hub.R_in, outer, 401)
    secant = 1.0 / np.cos(field.angle(radii))
    ell = float(np.sum(0.5 * (secant[1:] + secant[:-1]) * np.diff(radii)))   # numpy < 2
    N_r, N_t, _ = field.stress(r)
    sigma1 = float(N_r + N_t) / hub.thickness
    psi = float(field.angle(r))
    lam = strip_half_wavelength(hub.E, hub.nu, hub.thickness, ell, sigma1)
    count = 2 * np.pi * r * np.cos(psi) / (2 * lam)
    amplitude = np.nan if excess is None else 2 * lam / np.pi * np.sqrt(max(excess, 0.0))
    return SpiralEstimate(float(r), float(lam), float(count), float(amplitude), ell, psi)


def transverse_excess(result, hub: TwistedHub, r: float, band: float) -> float:
    r"""Ring mean of :math:`-(\varepsilon_2 + \nu\varepsilon_1)` (principal strains of
    the global membrane) over quadrature points within ``band``/2 of radius ``r``."""
    m = result.membrane
    x = np.asarray(m.basis.global_coordinates())
    near = np.abs(np.hypot(x[0], x[1]) - r) < 0.5 * band
    e1, e2, _ = principal(m.strain[0], m.strain[1], 0.5 * m.strain[2])
    if not near.any():
        raise ValueError(f"band = {band!r} mm holds no quadrature point round r = {r:g} mm")
    return float(np.mean(-(e2 + hub.nu * e1)[near]))
