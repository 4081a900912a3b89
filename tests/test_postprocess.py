"""Wrinkle metrics on profiles with known answers."""
import numpy as np
import pytest

from skwrinkle.postprocess import Line, lobes, wrinkle_metrics


def test_metrics_of_a_windowed_sine():
    """n half-waves of wavelength lam in a window, plus noise far below the
    threshold: count, wavelength and height are recovered."""
    lam, n = 8.0, 12
    s = np.linspace(0, 200, 4001)
    centre = 100.0
    inside = np.abs(s - centre) < n * lam / 4
    w = np.where(inside, 0.024 * np.sin(2 * np.pi * (s - centre + n * lam / 4) / lam), 0.0)
    w = w + 1e-6 * np.random.default_rng(0).standard_normal(s.size)
    m = wrinkle_metrics(s, w)
    assert m.count == n
    assert m.wavelength == pytest.approx(lam, rel=0.02)
    assert m.max_height == pytest.approx(0.024, rel=1e-3)
    assert m.max_up > 0 > m.max_down


def test_flat_profile_has_no_wrinkles():
    s = np.linspace(0, 1, 11)
    m = wrinkle_metrics(s, np.zeros(11))
    assert m.count == 0 and np.isnan(m.wavelength) and m.max_height == 0


def test_lobes_ignore_sub_threshold_noise_between_lobes():
    s = np.arange(9.0)
    w = np.array([0, 1.0, 0.01, -0.01, 0.02, 1.0, 0, -1.0, 0])
    peaks, values = lobes(s, w, threshold=0.1)
    assert list(peaks) == [1.0, 5.0, 7.0]   # two + lobes separated by noise stay separate


def test_line_geometry_and_bad_input():
    line = Line((0.0, 0.0), (3.0, 4.0), n=6)
    assert line.length == 5.0
    assert np.allclose(line.points[:, -1], [3.0, 4.0]) and line.s[-1] == 5.0
    with pytest.raises(ValueError, match="n must be"):
        Line((0, 0), (1, 1), n=1)
    with pytest.raises(ValueError, match="threshold"):
        lobes(np.arange(3.0), np.ones(3), threshold=1.5)
