r"""The settings of viscous stabilisation, in the manner of ABAQUS ``*STATIC, STABILIZE``.

The load factor doubles as a pseudo time :math:`\tau = \lambda`, and viscous forces with
a lumped unit-density mass :math:`M^*` (``System.mass``, see
:func:`skwrinkle.assembly.lumped_mass`) are added,

.. math::  r(x) = f_{int}(x) - \lambda_{n+1} f_{ext} + \frac{c}{\Delta\tau} M^*(x - x_n),
           \qquad K = K_T + \frac{c}{\Delta\tau} M^* ,

so an unstable state creeps (instead of jumping) towards a stable one. For a mode of
eigenvalue :math:`-\mu` of :math:`K_T` the implicit step amplifies it by
:math:`1/(1 - \Delta\tau\mu/c)`: it grows at the rate :math:`\mu/c` while the damped
tangent stays positive definite. The stabilisation energy

.. math::  E_s = \sum \frac{c}{\Delta\tau}\,\Delta x^T M^* \Delta x

is kept small against the strain energy E. At the final load the state settles in
pseudo time, then :math:`c \to 0` is released to a true static equilibrium whose
stability is checked by the lowest eigenvalues of the tangent
(:func:`~skwrinkle.solvers.stability.stability`). The stages run in
:mod:`~skwrinkle.solvers.stepping` and :mod:`~skwrinkle.solvers.settle`; this module
holds only their settings, :class:`Stabilisation`.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

import numpy as np

#: energy_extrapolation -> the power p of the first increment's pseudo time in c
EXTRAPOLATION_POWERS = {"none": 0, "linear": 1, "quadratic": 2}
#: Stabilisation.trust_region: where trust_region_newton takes over
TRUST_REGION_USES = ("off", "fallback", "always")


@dataclass(frozen=True)
class Stabilisation:
    r"""Viscous stabilisation in the manner of ABAQUS ``*STATIC, STABILIZE``.

    Parameters
    ----------
    dissipated_energy_fraction : float
        :math:`\eta`: without ``damping_factor``, c is chosen after a first undamped
        increment so that, with that increment's motion, the dissipated energy is
        :math:`\eta` of its strain energy:
        :math:`c = \eta\,\Delta E_1\,\Delta\tau_1 / (\Delta x_1^T M^* \Delta x_1)`.
        For a linear first response that c is proportional to :math:`\Delta\tau_1` (a
        cut-back first increment gives a smaller c).
    energy_tolerance : float
        The bound on :math:`E_s / E` (ABAQUS ALLSDTOL) of the adaptive c.
    damping_factor : float or None
        c, applied from the first increment; None: chosen as above.
    adaptive : bool
        When :math:`E_s / E` exceeds ``energy_tolerance`` because of the last
        increment, the increment is redone with a smaller c (at most
        ``max_damping_reductions`` times; then it is accepted and flagged). When Newton
        fails, c is first raised tenfold (at most ``max_damping_increases`` times),
        then the increment is cut back. A raised c stays for the rest of the run and
        holds back every later instability (the modes grow at :math:`\mu/c`);
        ``max_damping_increases=0`` cuts back at once instead. A snap-through
        dissipates the energy it releases whatever c is: there the ratio can exceed the
        tolerance, and the table says so.
    max_damping_reductions, max_damping_increases : int
        See ``adaptive``.
    max_settle_steps : int
        Settle: at the final load, stabilised steps in pseudo time (at most this many)
        while the undamped tangent has negative pivots and the state still moves, so a
        state that lags behind an instability reaches the stable branch; also while the
        undamped residual (the viscous force) exceeds ``settle_tolerance`` of the force
        scale, so that the release starts near the equilibrium it releases to. Also the
        bound on the steps of a gradual release.
    release_steps, release_factor : int, float
        Release: then ``release_steps`` steps with :math:`c \cdot`
        ``release_factor``:math:`^k`, and plain Newton to a true static equilibrium; if
        that fails, a gradual release (c halved, :math:`\Delta\tau` doubled per step,
        Newton tried after each). ``release_factor`` lies in (0, 1).
    accept_indefinite_below : float
        An increment whose damped tangent :math:`K + (c/\Delta\tau)M^*` has negative
        pivots is cut back (it would converge onto the unstable branch), unless it is no
        longer than this; then it is accepted and flagged (0, the default: always cut
        back, down to ``min_increment``; ``math.inf``: never, as ABAQUS does). Where
        instabilities follow one another without end (a thin sheet wrinkling ever
        finer) the strict rule holds the increments at the growth time :math:`c/\mu` of
        the fastest mode; accepted lags are left to the settle stage and the stability
        check of the final state.
    saddle_kick, saddle_kick_seed : float, int
        An unstable equilibrium (a perfect structure, or a state that accepted
        increments carried onto an unstable branch) does not move in the settle: it is
        left to the stability check, or, with ``saddle_kick`` :math:`\kappa` in (0, 1),
        pushed off by a seeded random :math:`\delta x` with
        :math:`\|\delta x\|_{M^*} = \kappa\|x\|_{M^*}` and settled again.
    settle_tolerance : float
        See ``max_settle_steps``.
    energy_extrapolation : {'none', 'linear', 'quadratic'}
        "linear" or "quadratic" compares the first increment's dissipation instead
        with the strain energy extrapolated over the whole step,
        :math:`\Delta E_1/\Delta\tau_1^p` with p = 1 or 2 (ABAQUS extrapolates; its
        manual does not say how), which multiplies c by :math:`1/\Delta\tau_1^p`;
        "linear" makes c independent of :math:`\Delta\tau_1`.
    gradient_length : float
        :math:`\ell > 0` damps with :math:`M^* + \ell^2 G` instead of :math:`M^*`
        (``System.gradient`` G, a gradient form of the deflections). A compressed
        sheet's unstable modes grow at :math:`(Nk^2 - Dk^4)/(ct)` under :math:`M^*`,
        fastest at the shortest wave the mesh holds when the sheet is thin (and waves
        of the DKT slopes, which carry no mass, are not damped at all), so the stable
        pseudo-time step shrinks with the mesh size; with the gradient term the rate is
        :math:`(Nk^2 - Dk^4)/(ct(1 + \ell^2k^2)) < N/(ct\ell^2)` whatever the mesh (see
        :func:`~skwrinkle.solvers.stability.least_stable_damping`).
    line_search : bool
        Newton with Crisfield's line search (see
        :func:`~skwrinkle.solvers.newton.newton`) in every step of the run.
    negative_curvature_modes : int
        k > 0: before each settle step whose undamped tangent is indefinite, the state
        is pushed along up to k of its most unstable modes, :math:`K\phi = \mu D\phi`,
        :math:`\mu < 0` (D the damping matrix), each by the step that lowers the
        potential energy most
        (:func:`~skwrinkle.solvers.settle.push_along_unstable_modes`). A damped step
        grows a mode only by :math:`(c/\Delta\tau)/(c/\Delta\tau + \mu)` and Newton
        limits :math:`c/\Delta\tau` from below, so slow modes otherwise take many
        steps. Needs ``System.energy``.
    newton_rate_check : int
        k > 0: every Newton solve of the run gives up from its k-th iteration on when
        its rate of convergence cannot reach the tolerance within ``max_iter``
        (:func:`~skwrinkle.solvers.newton.newton`'s ``rate_check``; 0: off, ABAQUS uses
        8).
    trust_region : {'fallback', 'always', 'off'}
        "fallback" (the default): where the damped path fails for good, go on to
        stable static equilibria by
        :func:`~skwrinkle.solvers.trust_region.trust_region_newton` (each update a
        damped step whose pseudo time is chosen by the drop of the potential energy):
        when a loading increment fails below ``min_increment``, the rest of the loading
        is static increments solved that way; when plain Newton cannot release the
        damping, before the gradual release. Runs that do not fail are unchanged.
        "always": every increment that way from the start, no viscous forces at all
        (the damping settings are not used); "off": neither. A nearly slack sheet can
        fold at loads far below those the damped increments can follow.
    """

    dissipated_energy_fraction: float = 2e-4
    energy_tolerance: float = 0.05
    damping_factor: float | None = None
    adaptive: bool = True
    max_damping_reductions: int = 5
    max_damping_increases: int = 2
    max_settle_steps: int = 100
    release_steps: int = 3
    release_factor: float = 0.1
    accept_indefinite_below: float = 0.0
    saddle_kick: float = 0.0
    saddle_kick_seed: int = 0
    settle_tolerance: float = 1e-3
    energy_extrapolation: str = "none"
    gradient_length: float = 0.0
    line_search: bool = False
    negative_curvature_modes: int = 0
    newton_rate_check: int = 0
    trust_region: str = "fallback"

    def __post_init__(self):
        for name in ("dissipated_energy_fraction", "energy_tolerance", "settle_tolerance"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a number > 0, got {value}")
        if not self.accept_indefinite_below >= 0:       # also refuses nan
            raise ValueError(f"accept_indefinite_below must be a load increment >= 0 "
                             f"(math.inf accepts all), got {self.accept_indefinite_below}")
        if self.energy_extrapolation not in EXTRAPOLATION_POWERS:
            raise ValueError(f"energy_extrapolation must be one of "
                             f"{list(EXTRAPOLATION_POWERS)}, got {self.energy_extrapolation!r}")
        if not (np.isfinite(self.gradient_length) and self.gradient_length >= 0):
            raise ValueError(f"gradient_length must be a length >= 0 (mm), got "
                             f"{self.gradient_length}")
        if not (np.isfinite(self.saddle_kick) and 0 <= self.saddle_kick < 1):
            raise ValueError(f"saddle_kick must lie in [0, 1) (0: no kick), got {self.saddle_kick}")
        if self.damping_factor is not None and not (np.isfinite(self.damping_factor)
                                                    and self.damping_factor > 0):
            raise ValueError(f"damping_factor must be None (automatic) or > 0, "
                             f"got {self.damping_factor}")
        for name in ("max_damping_reductions", "max_damping_increases", "max_settle_steps",
                     "release_steps", "negative_curvature_modes", "newton_rate_check"):
            value = getattr(self, name)
            if not (isinstance(value, (int, np.integer)) and value >= 0):
                raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        if self.trust_region not in TRUST_REGION_USES:
            raise ValueError(f"trust_region must be one of {TRUST_REGION_USES}, got "
                             f"{self.trust_region!r}")
        for name in ("adaptive", "line_search"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not 0 < self.release_factor < 1:
            raise ValueError(f"release_factor must lie in (0, 1), got {self.release_factor}")

    def changed(self) -> dict:
        """The settings that differ from the defaults (``Stabilisation(**changed())``
        rebuilds this one)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if getattr(self, f.name) != f.default}

    def key(self) -> str:
        """A short hash of :meth:`changed`, for the names of cached results (a setting
        added later, at its default, leaves the keys alone)."""
        return hashlib.sha1(json.dumps(self.changed(), sort_keys=True).encode()).hexdigest()[:8]

    @classmethod
    def from_strings(cls, items) -> "Stabilisation":
        """From NAME=VALUE strings (command lines): numbers (inf allowed), integers,
        true/false, names; e.g. ``["gradient_length=2", "energy_extrapolation=linear"]``."""
        kinds = {f.name: str(f.type) for f in dataclasses.fields(cls)}
        options = {}
        for item in items:
            name, sep, text = str(item).partition("=")
            if not sep or name not in kinds:
                raise ValueError(f"stabilisation option {item!r}: give NAME=VALUE with NAME "
                                 f"one of {sorted(kinds)}")
            kind = kinds[name]
            if kind == "str":
                options[name] = text
            elif kind == "bool":
                if text.lower() not in ("true", "false"):
                    raise ValueError(f"{name} must be true or false, got {text!r}")
                options[name] = text.lower() == "true"
            elif kind == "int":
                options[name] = int(text)
            else:
                options[name] = None if text.lower() == "none" else float(text)
        return cls(**options)
