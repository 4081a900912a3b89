"""Wrinkle metrics on profiles with known answers."""
import numpy as np
import pytest

import skfem

from skwrinkle.postprocess import Line, distance_to_facets, interior_height, lobes, wrinkle_metrics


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


def test_distance_to_facets_is_the_distance_to_the_chosen_edges():
    """Right and top edges of the unit square: d = min(1 - x, 1 - y) at every vertex;
    past the end of the edges the nearest point is the corner (1, 1); above the top edge,
    the foot of the perpendicular."""
    mesh = skfem.MeshTri.init_sqsymmetric().refined(3)
    right_top = mesh.facets_satisfying(lambda x: np.maximum(x[0], x[1]) > 1 - 1e-12,
                                       boundaries_only=True)
    d = distance_to_facets(mesh, right_top)
    np.testing.assert_allclose(d, np.minimum(1 - mesh.p[0], 1 - mesh.p[1]), atol=1e-14)
    far = distance_to_facets(mesh, right_top, np.array([[2.0, 0.5], [2.0, 3.0]]))
    np.testing.assert_allclose(far, [np.sqrt(2.0), 2.0], rtol=1e-14)
    with pytest.raises(ValueError, match="facets is empty"):
        distance_to_facets(mesh, [])


def test_interior_height_splits_at_the_band():
    """w = 1 - distance: the largest |w| farther than 0.25 from the edges is at the first
    vertex beyond the band (grid spacing 1/16: distance 0.3125), within it on the edge."""
    mesh = skfem.MeshTri.init_sqsymmetric().refined(3)
    edges = mesh.boundary_facets()
    w = 1.0 - distance_to_facets(mesh, edges)
    interior, near = interior_height(mesh, w, edges, band=0.25)
    assert interior == pytest.approx(1 - 0.3125) and near == pytest.approx(1.0)
    assert np.isnan(interior_height(mesh, w, edges, band=1.0)[0])
    with pytest.raises(ValueError, match="band must be >= 0"):
        interior_height(mesh, w, edges, band=-1.0)


def test_excess_strain_is_the_shortening_beyond_poisson_and_frame_free():
    """Three points through the wrinkling law itself: wrinkled (strains 1e-3, -1e-3 in
    axes turned by 30 degrees: eps_w = 1e-3 - 0.3e-3), taut (0) and slack (-eps2)."""
    from types import SimpleNamespace

    from skwrinkle.materials import SLACK, TAUT, WRINKLED, Wrinkling, wrinkle_state
    from skwrinkle.postprocess import excess_strain

    material = Wrinkling(3500.0, 0.3, 0.01)
    c, s = np.cos(np.deg2rad(30.0)), np.sin(np.deg2rad(30.0))
    R = np.array([[c, -s], [s, c]])
    tensors = [R @ np.diag(e) @ R.T for e in ([1e-3, -1e-3], [2e-3, 1e-3], [-1e-4, -2e-4])]
    strain = np.array([[E[0, 0], E[1, 1], 2 * E[0, 1]] for E in tensors]).T[:, None, :]
    state = wrinkle_state(material, strain).state
    assert state.tolist() == [[WRINKLED, TAUT, SLACK]]
    excess = excess_strain(SimpleNamespace(strain=strain, state=state), material.nu)
    np.testing.assert_allclose(excess, [[7e-4, 0.0, 2e-4]], rtol=1e-12, atol=1e-18)
