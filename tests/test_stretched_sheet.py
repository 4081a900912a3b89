r"""Wrinkling with bending: the stretched clamped sheet (VERIFICATION.md §6.1,
:mod:`skwrinkle.problems.stretched_sheet`), solved with the stabilised load stepping
from a random imperfection.

The test asks for wrinkles in the middle, with a wavelength at mid-length within ±20 %
of the Cerda-Mahadevan scaling (VERIFICATION.md §6.1: a trend check, not an exact
number); measured: 7 lobes, 23.6 mm against 24.0 mm. At W/t = 1000 the final stretch
is about 4 times the onset and the run ends close to the scaling; far above the onset
(thinner sheets) it lags behind it. ``benchmarks/stretched_sheet.py`` sweeps the
thickness with this run and with seeded candidates, of which it keeps the least-energy
stable state (the one the scaling's energy argument describes).
"""
import numpy as np
import pytest

from skwrinkle.problems.stretched_sheet import (SLENDERNESS, STRAIN, stabilised_path,
                                               stretched_sheet)
from skwrinkle.solvers import Stabilisation


@pytest.fixture(scope="module")
def wrinkled():
    sheet = stretched_sheet()
    return sheet, stabilised_path(sheet, keep_states=True)


def test_the_stretched_sheet_wrinkles_in_the_middle(wrinkled):
    sheet, path = wrinkled
    t = sheet.thickness
    print(path.format_table())
    assert path.table[-1].note == "static" and path.stable
    assert max(path.energy_ratio[path.strain_energy > 0]) <= Stabilisation().energy_tolerance
    w = sheet.model.dofs.w
    # flat at the first increment (gamma = 0.008, below the onset), wrinkled at the end
    first = np.abs(path.states[0][w]).max()
    final = np.abs(path.x[w])
    print(f"max |w| / t: first increment {first / t:.2e}, final {final.max() / t:.3f}")
    assert first < 1e-2 * t and final.max() > t
    # in the middle: the largest deflection lies in the middle half of the length
    x_peak = sheet.model.mesh.p[0, np.argmax(final)]
    assert x_peak > sheet.length / 4
    assert np.abs(path.x[w][sheet.model.mesh.p[0] < sheet.length / 20]).max() < 0.1 * final.max()


def test_wrinkle_wavelength_follows_cerda_mahadevan(wrinkled):
    sheet, path = wrinkled
    m = sheet.metrics(path.x)
    reference = sheet.wavelength_reference
    print(f"W/t = {SLENDERNESS:g}, gamma = {STRAIN}: {m.count} lobes across the width, "
          f"wavelength {m.wavelength:.2f} mm, Cerda-Mahadevan {reference:.2f} mm "
          f"(ratio {m.wavelength / reference:.3f}), max height {m.max_height / sheet.thickness:.2f} t")
    assert m.count >= 4
    assert abs(m.wavelength / reference - 1) <= 0.20
