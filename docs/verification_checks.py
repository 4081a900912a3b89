"""The fast verification checks the documentation runs when it is built.

Each row is a known answer the test suite asserts: its reference value (and the helper
that builds the model) is imported from the test module that asserts it, the value is
computed now with this checkout of skwrinkle, and the error is their difference. Nothing
computed is written down here.
"""
from __future__ import annotations

import importlib
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

TESTS = Path(__file__).resolve().parents[1] / "tests"


def _tests(name: str):
    """The test module ``tests/<name>.py``, imported for its references and helpers."""
    if str(TESTS) not in sys.path:
        sys.path.insert(0, str(TESTS))
    return importlib.import_module(name)


@dataclass(frozen=True)
class Row:
    """One known answer: what, its reference and source, the computed value, the test."""

    quantity: str
    reference: float
    source: str
    computed: float
    test: str
    relative: bool = True          # error relative to the reference, else absolute
    unit: str = ""

    @property
    def error(self) -> float:
        difference = abs(self.computed - self.reference)
        return difference / abs(self.reference) if self.relative else difference


def wrinkling_law() -> list[Row]:
    """VERIFICATION §1.1-1.2 at a point: the uniaxial tension-field limit and pure shear."""
    from skwrinkle.materials import Wrinkling, wrinkle_state
    m = _tests("test_materials")
    P, eps, g = 1e-6, 1e-3, 2e-3
    law = Wrinkling(m.E, m.NU, m.T, P)
    uniaxial = wrinkle_state(law, np.array([[eps], [-0.5 * eps], [0.0]])).stress[0, 0]
    shear = wrinkle_state(law, np.array([[0.0], [0.0], [g]])).stress[2, 0]
    where = f"P = {P:g}"
    return [Row(f"uniaxial wrinkled σ_xx/(E ε_xx), {where}", 1.0,
                "tension-field limit (not 1/(1-ν²))", uniaxial / (m.E * eps),
                "test_materials.py::test_uniaxial_tension_field_limit"),
            Row(f"pure shear N_xy/(E t γ/4), {where}", 1.0, "tension field at 45°",
                m.T * shear / (m.E * m.T * g / 4),
                "test_materials.py::test_pure_shear_gives_quarter_of_E_t_g")]


def lame_annulus() -> list[Row]:
    """VERIFICATION §1.3: the wrinkled radius of the Lamé annulus from the state map."""
    from skwrinkle.problems.annulus import LameAnnulus, wrinkled_radius
    rows = []
    for T_in in (3.0, 4.0, 4.5):
        problem = LameAnnulus(T_in=T_in, T_out=1.0, element="P1", radial_divisions=40)
        result, _ = problem.solve(increment=1.0)
        rows.append(Row(f"Lamé annulus wrinkled radius L, T_in/T_out = {T_in:g} (mesh size "
                        f"{problem.mesh_size:.3g})", problem.wrinkled_radius_exact,
                        "tension-field closed form", wrinkled_radius(result, problem.R_in),
                        "test_membrane.py::test_lame_annulus_wrinkled_radius",
                        relative=False, unit="mm"))
    return rows


def dkt_plates() -> list[Row]:
    """VERIFICATION §2.1-2.3: Kirchhoff plates with the DKT element, and the fitted rate."""
    d = _tests("test_dkt")
    rows = []
    for support, load, reference, what, test in (
            ("simply_supported", "pressure", d.SS_W, "w D/(q a⁴), simply supported, pressure",
             "test_simply_supported_square_under_pressure"),
            ("simply_supported", "point", d.SS_POINT, "w D/(P a²), simply supported, point load",
             "test_simply_supported_square_under_central_point_load"),
            ("clamped", "pressure", d.CL_W, "w D/(q a⁴), clamped, pressure",
             "test_clamped_square_under_pressure")):
        model, x, D = d.plate_solution(4, support, load=load)
        rows.append(Row(f"square plate centre {what} (quarter model, {model.mesh.nelements} "
                        "triangles)", reference, "series solution",
                        model.deflection_at(x, [[0.5], [0.5]])[0] * D, f"test_dkt.py::{test}"))
    hs, errors = [], []
    for refine in (1, 2, 3, 4):
        model, x, D = d.plate_solution(refine, "simply_supported")
        errors.append(abs(model.deflection_at(x, [[0.5], [0.5]])[0] * D / d.SS_W - 1))
        hs.append(model.mesh.param())
    rate = float(np.polyfit(np.log(hs), np.log(errors), 1)[0])
    rows.append(Row("fitted convergence rate of the centre deflection, simply supported",
                    2.0, "O(h²) of the DKT element", rate,
                    "test_dkt.py::test_deflection_converges_at_second_order", relative=False))
    return rows


def plate_buckling() -> list[Row]:
    """VERIFICATION §3: the simply supported square under uniaxial compression."""
    s = _tests("test_shell")
    k, _ = s.buckling_coefficients(4)
    test = "test_shell.py::test_square_plate_buckling_converges_from_above"
    return [Row("buckling coefficient k = N_cr b²/(π² D), SS square", 4.0,
                "Bryan's k = 4", float(k[0]), test),
            Row("second to first load factor λ₂/λ₁, SS square", 1.5625,
                "m = 2 mode: (2 + 1/2)²/4", float(k[1] / k[0]), test)]


def cantilever() -> list[Row]:
    """VERIFICATION §5: a corotational pin as a cantilever with a tip force."""
    t = _tests("test_lines")
    n, P, L = 5, 1e-2, t.PIN_LENGTH
    dofs = t.slots(n, ("u", "v", "theta"))
    beam = t.Beam2D(3 * n, t.line(n), dofs["u"], dofs["v"], dofs["theta"], t.STEEL_PIN)
    tip = np.array([dofs["u"][-1], dofs["v"][-1]])
    x, _ = t.solve(beam.ndofs, beam.internal, t.tip_load(beam.ndofs, tip, P * np.array([0, 1.0])),
                   [dofs["u"][0], dofs["v"][0], dofs["theta"][0]])
    return [Row("steel pin, cantilever tip deflection under P = 0.01 N", P * L**3 / (3 * t.EI),
                "PL³/(3EI)", float(x[tip[1]]), "test_lines.py::test_cantilever_tip_load",
                unit="mm")]


CHECKS = (wrinkling_law, lame_annulus, dkt_plates, plate_buckling, cantilever)


def rows() -> tuple[list[Row], float]:
    """Every row of every check, and the seconds they took."""
    start = time.perf_counter()
    found = [row for check in CHECKS for row in check()]
    return found, time.perf_counter() - start


def markdown(found: list[Row]) -> str:
    """The rows as a Markdown table."""
    lines = ["| quantity | reference | source | computed | error | asserted by |",
             "|---|---|---|---|---|---|"]
    for row in found:
        unit = f" {row.unit}" if row.unit else ""
        kind = "relative" if row.relative else "absolute"
        lines.append(f"| {row.quantity} | {row.reference:.8g}{unit} | {row.source} | "
                     f"{row.computed:.8g}{unit} | {row.error:.2e} ({kind}) | `{row.test}` |")
    return "\n".join(lines)
