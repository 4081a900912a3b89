"""Checkers for the skwrinkle course assignments.

Run on an answer file::

    python tutorials/assignments/check.py 2 answer.json

or from Python::

    import check                      # with tutorials/assignments on sys.path
    report = check.check(2, {"R_in": 1.0, ...})
    print(report)                     # "Assignment 2: PASS" or what is wrong
    report.passed

Every checker takes the answer as a dict (the JSON object the assignment asks for) and
returns a :class:`Report`: PASS, or a list of what is wrong and why. The references of
assignments 1 and 2 are evaluated at check time with skwrinkle's own material law and
annulus problem, that of assignment 3 is the series solution below; where an answer comes from a longer computation
(assignments 5 and 6) the checker tests its internal consistency, the physics it must
show and, for the problems defined below, a band around the instructor's reference run.
Assignment 4 recomputes the global analysis of the classroom membrane (a second);
assignment 7 recomputes the plate deflections of the student's mesh with skwrinkle's
MITC4 and fully integrated quadrilaterals.
"""
from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

# ------------------------------------------------------------------ the course problems

#: The classroom membrane of Tutorials 4-6: ``CornerMembrane.small(**CLASSROOM)``, a 100 mm
#: square, t = 5 µm, at the paper's stress level T2/(L t) = 6 MPa and load ratio 4/3.
CLASSROOM = {"thickness": 0.005, "T1": 2.25, "T2": 3.0, "cut_edge": 3.2, "cable_length": 9.9}

#: Assignment 6 compares with a conventional shell of the whole membrane, so it uses a
#: coarser global mesh of the same membrane (24 cells a side; 5 mm cut edges, which that
#: mesh needs) and a 25 mm local region.
COMPARISON = {**CLASSROOM, "cut_edge": 5.0, "cells_per_side": 24}
COMPARISON_SIZE = 25.0

#: Instructor's reference runs (skwrinkle 0.1, seed 0, LBC1, imperfection 1e-4 t):
#: max |w| [µm] of the classroom local model by density (assignment 5) ...
REFERENCE_CLASSROOM_HEIGHT_UM = {1: 28.06, 2: 26.11, 3: 21.80}
#: ... and max |w| along AA' [µm] of the comparison problem by density (assignment 6).
REFERENCE_COMPARISON_AA_UM = {1: {"local": 15.63, "conventional": 25.41}}
#: Assignment 8 (two-way coupling) runs the comparison problem's local model at this
#: density (LM1's shell leaves its post-buckled branch during the iteration) ...
TWO_WAY_DENSITY = 2
#: ... and its reference run (skwrinkle 0.2, seed 0, LBC1): how far Gamma moves [µm]
REFERENCE_TWO_WAY = {"gamma_shift_um": 2.39}
#: relative band around a reference run that a correct answer stays in
REFERENCE_BAND = 0.25

DKT_REFERENCE = {"simply supported": 0.00406235, "clamped": 0.00126532}  # w D/(q a^4)


def classroom_problem(**changes):
    """The classroom membrane (``CornerMembrane.small(**CLASSROOM)``)."""
    from skwrinkle.problems.corner import CornerMembrane
    return CornerMembrane.small(**{**CLASSROOM, **changes})


def comparison_problem(**changes):
    """The membrane of assignment 6."""
    from skwrinkle.problems.corner import CornerMembrane
    return CornerMembrane.small(**{**COMPARISON, **changes})


# ------------------------------------------------------------------ reports

@dataclass
class Report:
    """What a checker found: ``problems`` (each one fails the answer) and ``notes``."""

    number: int
    problems: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return not self.problems

    def fail(self, message: str):
        self.problems.append(message)

    def note(self, message: str):
        self.notes.append(message)

    def __str__(self):
        lines = [f"Assignment {self.number}: {'PASS' if self.passed else 'FAIL'}"]
        lines += [f"  - {p}" for p in self.problems]
        lines += [f"  (note) {n}" for n in self.notes]
        return "\n".join(lines)


class _Invalid(Exception):
    """The answer lacks something the remaining checks need."""


def _get(answer: dict, key: str, report: Report, kind=float, length: int | None = None,
         minimum_length: int | None = None):
    """answer[key] converted to ``kind`` (or a list of it), or a failure that stops."""
    if not isinstance(answer, dict):
        report.fail("the answer must be a JSON object (a dict)")
        raise _Invalid
    if key not in answer:
        report.fail(f"the answer has no {key!r}")
        raise _Invalid
    value = answer[key]
    try:
        if length is not None or minimum_length is not None:
            if not isinstance(value, (list, tuple)):
                raise TypeError
            value = [kind(v) for v in value]
            if length is not None and len(value) != length:
                report.fail(f"{key!r} must have {length} entries, it has {len(value)}")
                raise _Invalid
            if minimum_length is not None and len(value) < minimum_length:
                report.fail(f"{key!r} needs at least {minimum_length} entries, it has {len(value)}")
                raise _Invalid
            if kind is float and not all(math.isfinite(v) for v in value):
                report.fail(f"{key!r} contains NaN or infinity")
                raise _Invalid
        else:
            value = kind(value)
            if kind is float and not math.isfinite(value):
                report.fail(f"{key!r} is NaN or infinite")
                raise _Invalid
    except (TypeError, ValueError):
        what = f"a list of {kind.__name__}" if (length or minimum_length) else kind.__name__
        report.fail(f"{key!r} must be {what}, got {answer[key]!r}")
        raise _Invalid
    return value


def _close(a: float, b: float, rtol: float, atol: float = 0.0) -> bool:
    return abs(a - b) <= atol + rtol * abs(b)


def _polyfit_slope(x, y) -> float:
    """Least-squares slope of y against x (no numpy needed for a line)."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    return sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx


# ------------------------------------------------------------------ assignment 1

def _wrinkling(P: float, nu: float, strain):
    """skwrinkle's own wrinkling law (E = t = 1) at the Voigt strains ``strain``, (3, n)."""
    import numpy as np

    from skwrinkle.materials import Wrinkling, wrinkle_state
    return wrinkle_state(Wrinkling(1.0, nu, 1.0, P), np.asarray(strain, dtype=float)).stress


def wrinkled_uniaxial(P: float, nu: float) -> tuple[float, float]:
    """sigma_1/(E eps) and sigma_2/(E eps) at the strain (eps, -eps, 0), evaluated with
    skwrinkle's wrinkling law at check time."""
    eps = 1e-3
    stress = _wrinkling(P, nu, [[eps], [-eps], [0.0]])
    return float(stress[0, 0] / eps), float(stress[1, 0] / eps)


def wrinkled_shear(P: float, nu: float) -> float:
    """N_xy/(E t g/4) in pure shear g, evaluated with skwrinkle's wrinkling law at check
    time."""
    g = 2e-3
    return float(_wrinkling(P, nu, [[0.0], [0.0], [g]])[2, 0] / (g / 4))


def taut_shear(nu: float) -> float:
    """G g/(E g/4) of the elastic (taut) law, evaluated with skwrinkle at check time."""
    import numpy as np

    from skwrinkle.materials import Elastic, elastic_response
    g = 2e-3
    return float(elastic_response(Elastic(1.0, nu, 1.0), np.array([[0.0], [0.0], [g]])).stress[2, 0]
                 / (g / 4))


#: the small penalty parameter at which the checker takes the limit P -> 0 and the slope
SMALL_P = 1e-7


def check_1(answer: dict) -> Report:
    """The wrinkling law at a point (see a1_wrinkling_law.py)."""
    report = Report(1)
    try:
        nu = _get(answer, "nu", report)
        P = _get(answer, "P", report, minimum_length=3)
        n = len(P)
        sigma1 = _get(answer, "uniaxial_sigma1_ratio", report, length=n)
        sigma2 = _get(answer, "uniaxial_sigma2_ratio", report, length=n)
        shear = _get(answer, "shear_ratio", report, length=n)
        states = _get(answer, "uniaxial_state", report, kind=str, length=n)
        slope = _get(answer, "shear_slope", report)
        limit = _get(answer, "uniaxial_limit", report)
        taut_shear_ratio = _get(answer, "taut_shear_ratio", report)
    except _Invalid:
        return report
    if not 0 < nu < 0.5:
        report.fail(f"nu = {nu} is not a Poisson's ratio of an isotropic membrane in (0, 0.5)")
        return report
    if not all(0 < p < 1 for p in P):
        report.fail("every penalty parameter P must lie in (0, 1)")
        return report
    if min(P) > 1e-3:
        report.fail("include at least one P <= 1e-3 to see the tension-field limit")
    if any(s != "wrinkled" for s in states):
        report.fail(f"at the strain (eps, -eps, 0) every point is wrinkled (sigma_2 of the "
                    f"trial stress < 0 < eps_1), you report {states}")
    for p, s1, s2, g in zip(P, sigma1, sigma2, shear):
        e1, e2 = wrinkled_uniaxial(p, nu)
        if not _close(s1, e1, 1e-6):
            hint = ""
            if _close(s1, 1 / (1 - nu**2), 1e-3):
                hint = (": that is E/(1 - nu^2), the plane-stress modulus - in the wrinkled "
                        "state the lateral direction is no longer held by the plane-stress law")
            report.fail(f"P = {p:g}: sigma_1/(E eps) = {s1:.8g}, expected {e1:.8g}{hint}")
        if not _close(s2, e2, 1e-6, atol=1e-12):
            report.fail(f"P = {p:g}: sigma_2/(E eps) = {s2:.8g}, expected {e2:.8g} "
                        "(small and negative: the penalised compressive stiffness)")
        expected = wrinkled_shear(p, nu)
        if not _close(g, expected, 1e-6):
            hint = ""
            if _close(g, taut_shear(nu), 1e-3):
                hint = ": that is the taut value G g / (E g/4) - is the point really wrinkled?"
            report.fail(f"P = {p:g}: N_xy/(E t g/4) = {g:.8g}, expected {expected:.8g}{hint}")
    limit_expected = wrinkled_uniaxial(SMALL_P, nu)[0]
    if not _close(limit, limit_expected, 1e-3):
        report.fail(f"uniaxial_limit = {limit}: the wrinkled law's sigma_1/(E eps) tends to "
                    f"{limit_expected:.4g} as P -> 0 (in the wrinkled state the lateral "
                    "direction carries almost no stress)")
    exact_slope = (wrinkled_shear(2 * SMALL_P, nu) - wrinkled_shear(SMALL_P, nu)) / SMALL_P
    if not _close(slope, exact_slope, 0.03):
        report.fail(f"shear_slope = {slope:.4g}: the wrinkled shear ratio changes linearly "
                    f"in P for small P with slope {exact_slope:.4g} "
                    "(fit (ratio - its limit) against P for small P)")
    taut_expected = taut_shear(nu)
    if not _close(taut_shear_ratio, taut_expected, 1e-6):
        report.fail(f"taut_shear_ratio = {taut_shear_ratio:.6g}: a taut membrane carries G g, "
                    f"a ratio of {taut_expected:.6g}")
    return report


# ------------------------------------------------------------------ assignment 2

def _annulus(R_in, R_out, T_in=1.0, T_out=1.0):
    from skwrinkle.problems.annulus import LameAnnulus
    return LameAnnulus(R_in=R_in, R_out=R_out, T_in=T_in, T_out=T_out)


def lame_wrinkled_radius(R_in, R_out, T_in, T_out) -> float:
    """Tension-field radius of the wrinkled zone of the Lamé annulus (R_in when taut),
    from skwrinkle's annulus problem at check time."""
    return float(_annulus(R_in, R_out, T_in, T_out).wrinkled_radius_exact)


def lame_onset_ratio(R_in, R_out) -> float:
    """T_in/T_out at which the annulus starts to wrinkle, from skwrinkle at check time."""
    return float(_annulus(R_in, R_out).onset_ratio)


def check_2(answer: dict) -> Report:
    """The Lamé annulus (see a2_lame_annulus.py)."""
    report = Report(2)
    try:
        R_in, R_out = _get(answer, "R_in", report), _get(answer, "R_out", report)
        T_in, T_out = _get(answer, "T_in", report), _get(answer, "T_out", report)
        onset = _get(answer, "onset_ratio", report)
        L_exact = _get(answer, "L_exact", report)
        h = _get(answer, "mesh_size", report, minimum_length=3)
        L = _get(answer, "L_measured", report, length=len(h))
    except _Invalid:
        return report
    if not (0 < R_in < R_out and T_in > 0 and T_out > 0):
        report.fail("need 0 < R_in < R_out and positive edge tensions")
        return report
    if T_in * R_in > T_out * R_out:
        report.fail("T_in R_in > T_out R_out: the wrinkled zone would reach the outer edge")
        return report
    if not _close(onset, lame_onset_ratio(R_in, R_out), 1e-6):
        report.fail(f"onset_ratio = {onset:.6g}: wrinkling starts at the hole when the elastic hoop "
                    f"stress there vanishes, at T_in/T_out = {lame_onset_ratio(R_in, R_out):.6g}")
    exact = lame_wrinkled_radius(R_in, R_out, T_in, T_out)
    if T_in / T_out <= 1.05 * lame_onset_ratio(R_in, R_out):
        report.fail(f"T_in/T_out = {T_in / T_out:.3g} is (almost) at or below the onset ratio: "
                    "choose a load ratio with a wrinkled zone to measure")
    if not _close(L_exact, exact, 1e-6):
        report.fail(f"L_exact = {L_exact:.6g}, the tension-field radius is {exact:.6g}")
    if any(b >= a for a, b in zip(h, h[1:])):
        report.fail("mesh_size must decrease from the coarsest to the finest mesh")
    if h[0] / h[-1] < 3.5:
        report.fail("refine by at least a factor 4 in mesh size over the sequence")
    errors = [abs(m - exact) for m in L]
    for size, m, e in zip(h, L, errors):
        if e > size:
            hint = " (that is R_in: no wrinkled point found?)" if _close(m, R_in, 1e-9) else ""
            report.fail(f"h = {size:.4g}: L = {m:.5g} misses the closed form {exact:.5g} by "
                        f"{e:.3g}, more than the mesh size{hint}")
    if errors[-1] > 0.5 * h[0]:
        report.fail(f"the finest mesh is off by {errors[-1]:.3g}: it should be well within the "
                    f"coarsest mesh size {h[0]:.3g}")
    report.note("errors per mesh: " + ", ".join(f"{e:.2g}" for e in errors)
                + " (expect each below its h; how fast they fall depends on where the wrinkled/"
                  "taut boundary cuts the elements)")
    return report


# ------------------------------------------------------------------ assignment 3

#: the integer order the DKT element's centre deflection converges at, hashed so that the
#: checker does not give away what assignment 3 asks: sha256 of "skwrinkle assignment 3 rate N"
DKT_RATE_SHA256 = "104519a8f304f1f1f398bd832353a60f62b13f991c79a5791ec4f76eb6ca347c"
#: how far a fitted rate may lie from that order
DKT_RATE_TOLERANCE = 0.4


def _is_stored_answer(label: str, value: float, digest: str) -> bool:
    """Whether the integer ``value`` is the answer stored as the sha256 ``digest`` of
    "skwrinkle <label> <value>" (so that the checker does not print what a task asks)."""
    import hashlib
    if not float(value).is_integer():
        return False
    return hashlib.sha256(f"skwrinkle {label} {int(value)}".encode()).hexdigest() == digest


def _element_rate(fitted: float) -> bool:
    """Whether ``fitted`` lies within DKT_RATE_TOLERANCE of the element's order (the nearest
    integer is the only candidate, as the tolerance is below 1/2)."""
    order = round(fitted)
    return (abs(fitted - order) <= DKT_RATE_TOLERANCE
            and _is_stored_answer("assignment 3 rate", order, DKT_RATE_SHA256))


def check_3(answer: dict) -> Report:
    """DKT plate convergence (see a3_dkt_plate.py)."""
    report = Report(3)
    try:
        support = _get(answer, "support", report, kind=str)
        h = _get(answer, "mesh_size", report, minimum_length=3)
        w = _get(answer, "w_centre_normalised", report, length=len(h))
        rate = _get(answer, "rate", report)
    except _Invalid:
        return report
    if support not in DKT_REFERENCE:
        report.fail(f"support must be one of {sorted(DKT_REFERENCE)}, got {support!r}")
        return report
    if any(b >= a for a, b in zip(h, h[1:])) or h[-1] <= 0:
        report.fail("mesh_size must be positive and decrease from the coarsest to the finest mesh")
        return report
    reference = DKT_REFERENCE[support]
    errors = [abs(v / reference - 1) for v in w]
    other = [s for s in DKT_REFERENCE if s != support][0]
    if errors[-1] > 0.01:
        hint = ""
        if abs(w[-1] / DKT_REFERENCE[other] - 1) < 0.05:
            hint = f": that is the {other} plate's deflection - check the boundary conditions"
        elif abs(w[-1] * 1e3 / reference - 1) < 0.05 or abs(w[-1] / 1e3 / reference - 1) < 0.05:
            hint = ": off by a factor 1000 - normalise as w D_b/(q a^4)"
        report.fail(f"finest mesh: w D/(q a^4) = {w[-1]:.6g}, the series solution is {reference} "
                    f"(error {100 * errors[-1]:.2f} %, should be below 1 %){hint}")
    if min(errors) == 0:
        report.fail("an error of exactly zero: the deflections cannot be the reference itself")
        return report
    fitted = _polyfit_slope([math.log(a) for a in h], [math.log(e) for e in errors])
    if not _close(rate, fitted, 0.0, atol=0.1):
        report.fail(f"rate = {rate:.3g}, but the least-squares slope of log|error| against log h "
                    f"of your own numbers is {fitted:.3g}")
    if not _element_rate(fitted):
        report.fail(f"the fitted rate {fitted:.3g} is not the rate the DKT element converges at: "
                    "are the errors relative to the right reference, and is h the element size?")
    report.note(f"relative errors: {', '.join(f'{e:.2e}' for e in errors)}; fitted rate {fitted:.2f}")
    return report


# ------------------------------------------------------------------ assignment 4

def _classroom_global():
    from skwrinkle.problems.corner import solve_global
    return solve_global(classroom_problem())


def check_4(answer: dict, global_result=None) -> Report:
    """Choosing a local region and its boundary conditions (see a4_local_region.py).
    ``global_result``: the classroom global analysis, if already at hand."""
    from skwrinkle.boundaries import corner_patch, local_boundary
    from skwrinkle.membrane import ELEMENT_WRINKLED
    from skwrinkle.problems.corner import quadrant_of

    report = Report(4)
    try:
        corner = _get(answer, "corner", report, kind=int)
        extent = _get(answer, "wrinkled_extent_mm", report)
        size = _get(answer, "size_mm", report)
        taut = _get(answer, "gamma_taut_mm", report)
        wrinkled = _get(answer, "gamma_wrinkled_mm", report)
        lbc = _get(answer, "lbc", report, kind=str)
        w_on = _get(answer, "w_fixed_on", report, kind=str)
        justification = _get(answer, "justification", report, kind=str)
        gamma_ratio = (_get(answer, "max_w_on_gamma_ratio", report)
                       if "max_w_on_gamma_ratio" in answer else None)
    except _Invalid:
        return report
    g = global_result if global_result is not None else _classroom_global()
    problem = g.problem
    areas = g.wrinkled_area_by_corner()
    largest = max(areas.values())
    best = [int(k[-1]) for k, v in areas.items() if v >= 0.999 * largest]
    if corner not in (1, 2, 3, 4):
        report.fail(f"corner = {corner}: corners are numbered 1..4 counter-clockwise from (0, 0)")
        return report
    if corner not in best:
        report.fail(f"corner {corner} has {areas[f'corner{corner}']:.0f} mm^2 of wrinkled "
                    f"points; corners {best} have the most ({largest:.0f} mm^2)")
    mesh = g.membrane.mesh
    centres = mesh.p[:, mesh.t].mean(axis=1)
    mask = (g.membrane.element_class == ELEMENT_WRINKLED) & (quadrant_of(centres, problem.side) == corner)
    cx = mesh.p[0].max() if corner in (2, 3) else mesh.p[0].min()
    cy = mesh.p[1].max() if corner in (3, 4) else mesh.p[1].min()
    vertices = mesh.p[:, mesh.t[:, mask]].reshape(2, -1)
    true_extent = float(max(abs(vertices[0] - cx).max(), abs(vertices[1] - cy).max())) \
        if vertices.size else 0.0
    if true_extent == 0.0:
        report.fail(f"corner {corner} has no fully wrinkled element in the global map")
    elif not _close(extent, true_extent, 1e-3, atol=1e-6):
        report.fail(f"wrinkled_extent_mm = {extent:.4g}: the wrinkled elements of corner {corner} "
                    f"reach {true_extent:.4g} mm from the corner (largest |x - x_c| or |y - y_c| "
                    "of their vertices)")
    h = problem.side / problem.cells_per_side
    if not 0 < size <= 0.5 * problem.side:
        report.fail(f"size_mm = {size:g} must lie in (0, {0.5 * problem.side:g}] (one quadrant)")
        return report
    patch = corner_patch(mesh, corner, size)
    if not _close(patch.size, size, 1e-6, atol=1e-9):
        report.fail(f"a {size:g} mm patch laid along the global mesh lines is {patch.size:.4g} mm: "
                    f"give the side it really has (a multiple of the element size {h:.4g} mm)")
    if patch.size < true_extent + 2 * h - 1e-9:
        report.fail(f"the patch ({patch.size:.4g} mm) must hold the wrinkled elements "
                    f"({true_extent:.4g} mm) plus a margin of at least two global elements "
                    f"({2 * h:.4g} mm), so that Gamma lies away from the wrinkles")
    boundary = local_boundary(patch, g.membrane.element_class, 1)
    lengths = {"taut": 0.0, "wrinkled": 0.0}
    for _, kind, s0, s1 in boundary.segments:
        lengths[kind] += s1 - s0
    for name, given, kind in (("gamma_taut_mm", taut, "taut"), ("gamma_wrinkled_mm", wrinkled, "wrinkled")):
        if not _close(given, lengths[kind], 1e-3, atol=1e-6):
            report.fail(f"{name} = {given:.4g}: for this patch Gamma_{kind[0].upper()} is "
                        f"{lengths[kind]:.4g} mm long")
    if lbc != "LBC1" or w_on != "taut":
        report.fail(f"lbc = {lbc!r}, w_fixed_on = {w_on!r}: the paper's LBC1 fixes w = 0 on the "
                    "taut part of Gamma ('taut') and leaves it free on the wrinkled part")
    if gamma_ratio is not None and not 0 <= gamma_ratio <= 1:
        report.fail(f"max_w_on_gamma_ratio = {gamma_ratio}: a ratio max|w| on Gamma_W / max|w| "
                    "lies in [0, 1]")
    elif gamma_ratio is not None and gamma_ratio > 0.5:
        report.note(f"max|w| on Gamma_W is {100 * gamma_ratio:.0f} % of the largest |w|: the "
                    "wrinkles reach Gamma, so the choice of LBC will matter (Tutorial 6)")
    if len(justification.split()) < 15:
        report.fail("justification: explain your choice in a few sentences (at least 15 words)")
    else:
        report.note("your instructor reads the justification; the numbers above are checked")
    return report


# ------------------------------------------------------------------ assignment 5

def check_5(answer: dict) -> Report:
    """Imperfection sensitivity of the local wrinkles (see a5_imperfections.py)."""
    report = Report(5)
    try:
        thickness = _get(answer, "thickness", report)
        density = _get(answer, "density", report, kind=int)
        runs = answer.get("runs")
        if not isinstance(runs, list) or len(runs) < 5:
            report.fail("'runs' must list at least 5 runs (3 amplitudes, 3 seeds)")
            raise _Invalid
        rows = []
        for k, run in enumerate(runs):
            sub = Report(5)
            try:
                rows.append({key: _get(run, key, sub, kind=kind) for key, kind in
                             (("amplitude", float), ("seed", int), ("max_abs_w_um", float),
                              ("w_min_um", float), ("w_max_um", float))})
            except _Invalid:
                report.fail(f"run {k}: {sub.problems[0]}")
                raise _Invalid
        depends = answer.get("height_depends_on_amplitude")
    except _Invalid:
        return report
    if not isinstance(depends, bool):
        report.fail("'height_depends_on_amplitude' must be true or false")
    amplitudes = sorted({r["amplitude"] for r in rows})
    if any(not 0 < a <= 1e-2 for a in amplitudes):
        report.fail("amplitudes (fractions of t) must lie in (0, 1e-2]: a real imperfection is "
                    "tiny next to the thickness")
        return report
    if len(amplitudes) < 3 or amplitudes[-1] / amplitudes[0] < 99:
        report.fail("use at least 3 amplitudes spanning at least two decades, e.g. 1e-4, 1e-3, 1e-2")
    seeds_at = {a: sorted({r["seed"] for r in rows if r["amplitude"] == a}) for a in amplitudes}
    seeded = max(amplitudes, key=lambda a: (len(seeds_at[a]), -a))    # most seeds, then smallest
    seeds = seeds_at[seeded]
    if len(seeds) < 3:
        report.fail(f"use at least 3 seeds at one amplitude; you have at most {len(seeds)} "
                    f"({seeds} at {seeded:g})")
    same_amplitude = [r for r in rows if r["amplitude"] == seeded]
    for r in rows:
        if not _close(r["max_abs_w_um"], max(abs(r["w_min_um"]), abs(r["w_max_um"])), 1e-6, 1e-12):
            report.fail(f"amplitude {r['amplitude']:g}, seed {r['seed']}: max_abs_w_um must be "
                        "max(|w_min_um|, |w_max_um|)")
        imperfection_um = r["amplitude"] * thickness * 1e3
        if r["max_abs_w_um"] < 100 * imperfection_um:
            report.fail(f"amplitude {r['amplitude']:g}, seed {r['seed']}: max |w| = "
                        f"{r['max_abs_w_um']:.3g} µm is less than 100 times the imperfection "
                        f"({imperfection_um:.3g} µm): that is not a wrinkle (report w, not w0; "
                        "is the full load applied?)")
    first_seed = min(r["seed"] for r in rows)
    by_amplitude = [r["max_abs_w_um"] for r in rows if r["seed"] == first_seed]
    by_seed = [r["max_abs_w_um"] for r in same_amplitude]
    for label, values in (("amplitudes", by_amplitude), ("seeds", by_seed)):
        if len(values) >= 2 and max(values) > 1.1 * min(values):
            report.fail(f"the heights over the {label} range from {min(values):.3g} to "
                        f"{max(values):.3g} µm: past the bifurcation the wrinkle height is set "
                        "by the load, not by the imperfection - are all runs on the same mesh "
                        "and load, and converged?")
    if depends is True:
        report.fail("height_depends_on_amplitude: your own numbers say the height hardly changes "
                    "over two decades of imperfection")
    reference = REFERENCE_CLASSROOM_HEIGHT_UM.get(density)
    if reference is not None and abs(thickness - CLASSROOM["thickness"]) < 1e-12:
        if any(abs(r["max_abs_w_um"] / reference - 1) > REFERENCE_BAND for r in rows):
            report.fail(f"the heights differ by more than {100 * REFERENCE_BAND:.0f} % from the "
                        f"reference run of the classroom membrane at density {density} "
                        f"({reference} µm): is it the classroom problem with LBC1?")
    else:
        report.note("no reference run for this problem/density: only the physics was checked")
    return report


# ------------------------------------------------------------------ assignment 6

def _comparison_counts(density: int):
    """Unknowns of the local and the conventional models of assignment 6 (built, not solved)."""
    from skwrinkle.globallocal import LocalOptions, conventional_model, local_model
    from skwrinkle.problems.corner import solve_global
    problem = comparison_problem()
    local = local_model(solve_global(problem), LocalOptions(density=density, size=COMPARISON_SIZE))
    conventional = conventional_model(problem, density)
    return local.parts.ndofs, conventional.parts.ndofs


def check_6(answer: dict, counts=None) -> Report:
    """Global/local against conventional (see a6_global_local_vs_conventional.py).
    ``counts``: {density: (local dofs, conventional dofs)} if already known."""
    report = Report(6)
    comparisons = answer.get("comparisons") if isinstance(answer, dict) else None
    if not isinstance(comparisons, list) or not comparisons:
        report.fail("the answer needs 'comparisons': a list with one entry per density")
        return report
    for k, entry in enumerate(comparisons):
        try:
            density = _get(entry, "density", report, kind=int)
            diff = _get(entry, "height_difference_percent", report)
            ratio = _get(entry, "dof_ratio", report)
            models = {}
            for name in ("local", "conventional"):
                part = entry.get(name)
                if not isinstance(part, dict):
                    report.fail(f"comparison {k}: {name!r} must be an object")
                    raise _Invalid
                models[name] = {key: _get(part, key, report, kind=kind) for key, kind in
                                (("dofs", int), ("max_abs_w_AA_um", float), ("seconds", float))}
        except _Invalid:
            return report
        local, conventional = models["local"], models["conventional"]
        if counts is not None and density in counts:
            local_dofs, conventional_dofs = counts[density]
        else:
            local_dofs, conventional_dofs = _comparison_counts(density)
        for name, given, true in (("local", local["dofs"], local_dofs),
                                  ("conventional", conventional["dofs"], conventional_dofs)):
            if given != true:
                report.fail(f"density {density}: the {name} model of this problem has {true} "
                            f"unknowns, you report {given}")
        if not _close(ratio, conventional["dofs"] / max(local["dofs"], 1), 1e-3):
            report.fail(f"density {density}: dof_ratio = {ratio:.4g}, but conventional/local "
                        f"unknowns = {conventional['dofs'] / max(local['dofs'], 1):.4g}")
        h_local, h_conv = local["max_abs_w_AA_um"], conventional["max_abs_w_AA_um"]
        expected = 100 * abs(h_local - h_conv) / h_conv if h_conv > 0 else float("nan")
        if not _close(diff, expected, 1e-3, atol=1e-3):
            hint = ""
            if h_local > 0 and _close(diff, 100 * abs(h_local - h_conv) / h_local, 1e-3):
                hint = " (you divided by the local height: the conventional model is the reference)"
            report.fail(f"density {density}: height_difference_percent = {diff:.4g}, but "
                        f"100 |h_local - h_conv| / h_conv = {expected:.4g}{hint}")
        reference = REFERENCE_COMPARISON_AA_UM.get(density)
        if reference is not None:
            for name, value in (("local", h_local), ("conventional", h_conv)):
                if abs(value / reference[name] - 1) > REFERENCE_BAND:
                    report.fail(f"density {density}: the {name} max |w| along AA' = {value:.3g} µm "
                                f"is more than {100 * REFERENCE_BAND:.0f} % from the reference run "
                                f"({reference[name]} µm): same problem, region, LBC1, seed 0?")
        else:
            report.note(f"density {density}: no reference run, only consistency was checked")
        if min(local["seconds"], conventional["seconds"]) <= 0:
            report.fail(f"density {density}: wall times must be positive seconds")
    return report


# ------------------------------------------------------------------ assignment 7

#: the plate of assignment 7: the hard simply supported unit square, E = 1e4 MPa, nu = 0.3
LOCKING_PLATE = {"E": 1.0e4, "nu": 0.3}
#: the shear constraints per element of the two elements, stored as the sha256 of
#: "skwrinkle assignment 7 constraints <full|mitc4> N" (assignment 7 asks for them)
CONSTRAINTS_SHA256 = {"full": "16317858fbdad991e7588ffd8c5f347589450c0b4ee5e491cb15e004dc9322fc",
                      "mitc4": "9bf94620b79765b5c48f147c1da3fa40450ae1f4b2c8472f5091ce6595d8498b"}


def _locking_reference(a_over_t: float) -> float:
    """Reissner-Mindlin centre deflection w D/(q a^4) (VERIFICATION.md §2.4)."""
    nu = LOCKING_PLATE["nu"]
    return DKT_REFERENCE["simply supported"] + 0.073671 / a_over_t**2 / (5 * (1 - nu))


def _quad_plate_deflections(cells: int, a_over_t) -> dict:
    """skwrinkle's centre deflections of the assignment's plate, {shear: [w D/(q a^4)]}."""
    import numpy as np
    import scipy.sparse.linalg as spla
    from skfem import MeshQuad

    from skwrinkle.materials import Elastic
    from skwrinkle.shell.mitc4 import mitc4_model
    x = np.linspace(0.0, 1.0, cells + 1)
    mesh = MeshQuad.init_tensor(x, x).with_defaults()
    out = {}
    for shear in ("full", "mitc"):
        out[shear] = []
        for r in a_over_t:
            material = Elastic(LOCKING_PLATE["E"], LOCKING_PLATE["nu"], 1.0 / r)
            model = mitc4_model(mesh, material, shear=shear)
            fixed, _ = model.constraints({s: "simply_supported"
                                          for s in ("left", "right", "top", "bottom")})
            free = np.setdiff1d(np.arange(model.ndofs), fixed)
            K = model.material_stiffness()
            w = np.zeros(model.ndofs)
            w[free] = spla.spsolve(K[free][:, free].tocsc(), model.pressure(1.0)[free])
            out[shear].append(float(model.deflection_at(w, [[0.5], [0.5]])[0]
                                    * material.bending_stiffness))
    return out


def check_7(answer: dict) -> Report:
    """Shear locking (see a7_shear_locking.py)."""
    report = Report(7)
    try:
        cells = _get(answer, "cells", report, kind=int)
        ratios = _get(answer, "a_over_t", report, minimum_length=4)
        full = _get(answer, "w_full", report, length=len(ratios))
        mitc = _get(answer, "w_mitc4", report, length=len(ratios))
        exponent = _get(answer, "locking_exponent", report)
        n_full = _get(answer, "constraints_per_element_full", report)
        n_mitc = _get(answer, "constraints_per_element_mitc4", report)
    except _Invalid:
        return report
    if cells < 4 or cells % 2 or cells > 64:
        report.fail(f"cells = {cells}: use an even number of cells a side, 4 to 64 (a node at "
                    "the centre, a mesh that solves in seconds)")
        return report
    if any(b <= a for a, b in zip(ratios, ratios[1:])) or ratios[0] < 5 or ratios[-1] < 1e4:
        report.fail("a_over_t must increase, start at 5 or more and reach at least 1e4")
        return report
    thin = [k for k, r in enumerate(ratios) if r >= 1e3]
    if len(thin) < 2:
        report.fail("give at least two plates with a/t >= 1000 to see the thin limit")
        return report
    ours = _quad_plate_deflections(cells, ratios)
    for name, given, key in (("fully integrated", full, "full"), ("MITC4", mitc, "mitc")):
        bad = [r for r, g, o in zip(ratios, given, ours[key]) if not _close(g, o, 5e-3)]
        if bad:
            report.fail(f"the {name} deflection at a/t = {bad[0]:g} is not what that element "
                        f"gives on a {cells} x {cells} mesh: hard simple support (w and the "
                        "rotation along the edge held), 2 x 2 Gauss points, q = 1, "
                        "normalised as w D/(q a^4)?")
    spread = max(mitc[k] for k in range(1, len(mitc))) / min(mitc[k] for k in range(1, len(mitc)))
    if spread - 1 > 1e-3:
        report.fail("your MITC4 deflections change with a/t beyond a/t = 10^2: MITC4 does not lock")
    if any(f >= m for f, m in zip(full, mitc)):
        report.fail("a fully integrated deflection is not below the MITC4 one: locking stiffens")
    if any(full[k] / _locking_reference(ratios[k]) > 0.1 for k in thin):
        report.fail("the fully integrated element does not lock in your numbers for a/t >= 1000")
    if min(full[k] for k in thin) <= 0:
        report.fail("w_full must be positive")
        return report
    fitted = _polyfit_slope([math.log(ratios[k]) for k in thin], [math.log(full[k]) for k in thin])
    if not _close(exponent, fitted, 0.0, atol=0.05):
        report.fail(f"locking_exponent = {exponent:.3g}, but the least-squares slope of log w_full "
                    f"against log(a/t) of your own numbers for a/t >= 1000 is {fitted:.3g}")
    if not _is_stored_answer("assignment 7 constraints full", n_full, CONSTRAINTS_SHA256["full"]):
        report.fail("constraints_per_element_full: count the shear strain components at each "
                    "Gauss point of the 2 x 2 rule")
    if not _is_stored_answer("assignment 7 constraints mitc4", n_mitc, CONSTRAINTS_SHA256["mitc4"]):
        report.fail("constraints_per_element_mitc4: MITC4 constrains the shear at its tying points "
                    "only, and each is shared with a neighbour")
    report.note(f"fitted locking exponent {fitted:.2f} for a/t >= 1000")
    return report


# ------------------------------------------------------------------ assignment 8

def check_8(answer: dict) -> Report:
    """Two-way global/local coupling (see a8_two_way_coupling.py): the iteration's record
    is consistent (count, tolerance, fitted ratio), it did something (the one-way state
    was not converged, Gamma moved) and converged to the mixed model; Gamma's move in a
    band around the reference run. The messages never give the expected numbers."""
    report = Report(8)
    try:
        density = _get(answer, "density", report, kind=int)
        tolerance = _get(answer, "tolerance", report)
        iterations = _get(answer, "iterations", report, kind=int)
        history = _get(answer, "mismatch_history", report, minimum_length=2)
        ratio = _get(answer, "ratio_per_iteration", report)
        shift = _get(answer, "gamma_shift_um", report)
        residual = _get(answer, "mixed_residual", report)
        heights = [_get(answer, key, report) for key in ("one_way_max_abs_w_AA_um",
                                                         "two_way_max_abs_w_AA_um")]
    except _Invalid:
        return report
    if iterations != len(history):
        report.fail("'iterations' must be the number of entries of 'mismatch_history' (one "
                    "per global and local solve, the one-way one first)")
    if not 0 < tolerance <= 1e-6:
        report.fail("'tolerance' must be at most 1e-6 of the force on Gamma: a looser one "
                    "leaves the iteration short of the mixed model")
    if min(history) <= 0:
        report.fail("a mismatch is a norm: every entry of 'mismatch_history' must be > 0")
        return report
    if history[-1] > tolerance:
        report.fail("the last mismatch is above your tolerance: the iteration did not converge")
    if history[0] <= tolerance:
        report.fail("the first mismatch (the one-way state) is already below the tolerance: "
                    "did you start from the one-way solution, with no correction load?")
    k = list(range(len(history)))
    fitted = math.exp(_polyfit_slope(k, [math.log(m) for m in history]))
    if not _close(ratio, fitted, 1e-3):
        report.fail("'ratio_per_iteration' is not the ratio fitted to your own "
                    "'mismatch_history' (exp of the slope of log(mismatch) against the iteration)")
    if not ratio < 1:
        report.fail("a converging iteration has a ratio per iteration below 1")
    if not 0 <= residual < 1e-4:
        report.fail("'mixed_residual': at the converged iterate the mixed model's out-of-balance "
                    "force over its load should be small; is the state put together right "
                    "(MixedModel.state_of)?")
    if min(heights) <= 0:
        report.fail("the wrinkle heights must be positive µm")
    if shift <= 0:
        report.fail("'gamma_shift_um' must be > 0: the two-way Gamma differs from the one-way one")
    elif density == TWO_WAY_DENSITY:
        reference = REFERENCE_TWO_WAY["gamma_shift_um"]
        if abs(shift / reference - 1) > REFERENCE_BAND:
            report.fail(f"'gamma_shift_um' is more than {100 * REFERENCE_BAND:.0f} % from the "
                        "instructor's reference run: same problem, patch, density, LBC1, seed 0, "
                        "and in µm?")
    else:
        report.note(f"density {density}: no reference run, only consistency was checked")
    return report


CHECKS = {1: check_1, 2: check_2, 3: check_3, 4: check_4, 5: check_5, 6: check_6, 7: check_7,
          8: check_8}


def check(number: int, answer) -> Report:
    """Check ``answer`` (a dict, or the path of a JSON file) of assignment ``number``."""
    if number not in CHECKS:
        raise ValueError(f"assignment {number!r} is not known: choose one of {sorted(CHECKS)}")
    if isinstance(answer, (str, Path)):
        answer = json.loads(Path(answer).read_text())
    return CHECKS[number](answer)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or not argv[0].isdigit():
        print("usage: python tutorials/assignments/check.py NUMBER answer.json", file=sys.stderr)
        return 2
    try:
        report = check(int(argv[0]), argv[1])
    except (ValueError, OSError) as err:          # json.JSONDecodeError is a ValueError
        print(f"cannot check: {err}", file=sys.stderr)
        return 2
    print(report)
    return 0 if report.passed else 1


if __name__ == "__main__":
    sys.exit(main())
