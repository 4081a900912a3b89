"""Wrinkle metrics: profiles along a line, wrinkle height, count and wavelength, and
wrinkled areas of a membrane result.

A wrinkle profile w(s) is split into *lobes*: maximal runs of one sign whose peak
exceeds a threshold (a fraction of the largest |w|), so that the imperfection noise
between wrinkles is not counted. A wrinkle here is one lobe (a half-wave crest or
trough); the wavelength is twice the mean distance between neighbouring lobe peaks.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .materials import SLACK, WRINKLED, principal

__all__ = ["Line", "WrinkleMetrics", "lobes", "wrinkle_metrics", "wrinkled_area", "excess_strain",
           "distance_to_facets", "EDGE_BAND", "interior_height"]


@dataclass(frozen=True)
class Line:
    """A straight line from ``start`` to ``end`` sampled at ``n`` points; ``s`` is the
    arc length from ``start`` [mm]."""

    start: tuple
    end: tuple
    n: int = 401

    def __post_init__(self):
        if self.n < 2:
            raise ValueError(f"n must be >= 2 points, got {self.n}")
        if np.allclose(self.start, self.end):
            raise ValueError("start and end of a line must differ")

    @property
    def length(self) -> float:
        return float(np.hypot(*(np.subtract(self.end, self.start))))

    @property
    def s(self) -> np.ndarray:
        return np.linspace(0.0, self.length, self.n)

    @property
    def points(self) -> np.ndarray:
        """Sample points, shape (2, n)."""
        a, b = np.asarray(self.start, float), np.asarray(self.end, float)
        return a[:, None] + np.outer(b - a, np.linspace(0.0, 1.0, self.n))


@dataclass(frozen=True)
class WrinkleMetrics:
    """Height, count and wavelength of a wrinkle profile w(s)."""

    max_height: float        # max |w|
    max_up: float            # max w
    max_down: float          # min w
    count: int               # lobes above the threshold
    wavelength: float        # 2 x mean distance between neighbouring lobe peaks (nan if < 2)
    peaks: np.ndarray        # s of each lobe peak


def lobes(s: np.ndarray, w: np.ndarray, threshold: float = 0.1):
    """Peak positions and values of the sign lobes of w(s) whose |w| exceeds
    ``threshold`` times max |w|."""
    s, w = np.asarray(s, float), np.asarray(w, float)
    if s.shape != w.shape or s.ndim != 1:
        raise ValueError("s and w must be 1-D arrays of the same length")
    if not 0 <= threshold < 1:
        raise ValueError(f"threshold = {threshold} is not allowed: it must lie in [0, 1)")
    top = np.abs(w).max() if w.size else 0.0
    if top == 0:
        return np.zeros(0), np.zeros(0)
    keep = np.abs(w) > threshold * top
    sign = np.sign(w) * keep
    # a new lobe starts where the sign changes or a sub-threshold gap interrupts
    idx = np.flatnonzero(sign)
    breaks = np.flatnonzero((np.diff(sign[idx]) != 0) | (np.diff(idx) > 1)) + 1
    peaks_s, peaks_w = [], []
    for run in np.split(idx, breaks):
        k = run[np.argmax(np.abs(w[run]))]
        peaks_s.append(s[k])
        peaks_w.append(w[k])
    return np.array(peaks_s), np.array(peaks_w)


def wrinkle_metrics(s, w, threshold: float = 0.1) -> WrinkleMetrics:
    """Metrics of a profile: see the module docstring for the definitions."""
    peaks, _ = lobes(s, w, threshold)
    w = np.asarray(w, float)
    wavelength = 2.0 * float(np.mean(np.diff(peaks))) if peaks.size >= 2 else float("nan")
    return WrinkleMetrics(float(np.abs(w).max()), float(w.max()), float(w.min()),
                          int(peaks.size), wavelength, peaks)


def wrinkled_area(result, weights=None) -> float:
    """Area [mm^2] of the wrinkled quadrature points of a membrane result (each point
    stands for its quadrature weight), optionally restricted by ``weights`` (nelems,
    nqp) of 0/1."""
    dx = result.basis.dx
    mask = result.state == WRINKLED
    if weights is not None:
        mask = mask & (np.asarray(weights) > 0)
    return float(dx[mask].sum())


def excess_strain(result, nu: float) -> np.ndarray:
    r"""The shortening the wrinkles take up at each quadrature point of a membrane
    result, shape (nelems, nqp): at wrinkled points the minor principal strain beyond
    the Poisson contraction of the uniaxial tension (:math:`\sigma_2 = 0`),
    :math:`\varepsilon_w = -(\varepsilon_2 + \nu\varepsilon_1)`; at slack points the
    larger shortening :math:`-\varepsilon_2`; 0 at taut points. Waves
    :math:`w = A\sin(2\pi s/\lambda)` across the tension take it up when
    :math:`\pi^2A^2/\lambda^2 = \varepsilon_w`, i.e. :math:`A = (\lambda/\pi)\sqrt{\varepsilon_w}`."""
    e1, e2, _ = principal(result.strain[0], result.strain[1], 0.5 * result.strain[2])
    state = np.asarray(result.state)
    excess = np.zeros(state.shape)
    excess[state == WRINKLED] = -(e2 + nu * e1)[state == WRINKLED]
    excess[state == SLACK] = -e2[state == SLACK]
    return np.maximum(excess, 0.0)


def distance_to_facets(mesh, facets, points=None) -> np.ndarray:
    r"""Distance [mm] of ``points`` (2, n; default the mesh vertices) from the union of
    the straight boundary ``facets`` of a 2-D mesh:
    :math:`d(x) = \min_f \min_{t \in [0,1]} |x - (a_f + t (b_f - a_f))|`."""
    points = mesh.p if points is None else np.asarray(points, float)
    facets = np.asarray(facets, dtype=np.int64)
    if facets.size == 0:
        raise ValueError("facets is empty: there is no boundary to measure the distance to")
    a = mesh.p[:, mesh.facets[0, facets]].T          # (m, 2)
    ab = mesh.p[:, mesh.facets[1, facets]].T - a
    best = np.full(points.shape[1], np.inf)
    for start in range(0, points.shape[1], 1024):    # (chunk, m) at a time
        x = points[:, start:start + 1024].T[:, None, :]
        t = np.clip(np.sum((x - a) * ab, axis=2) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        d = np.linalg.norm(x - (a + t[..., None] * ab), axis=2).min(axis=1)
        best[start:start + 1024] = d
    return best


#: band [mm] along a membrane's free and pinned edges left out of the interior wrinkle
#: height (:func:`interior_height`): a thin free edge lifts in a long wave that is no wrinkle
EDGE_BAND = 20.0


def interior_height(mesh, w, facets, band: float) -> tuple[float, float]:
    """(max |w| farther than ``band`` from ``facets``, max |w| within it) over the mesh
    vertices: wrinkle heights apart from what happens along those edges (a free edge of
    a thin sheet can lift in a long wave larger than the wrinkles). NaN for an empty
    part."""
    if not band >= 0:
        raise ValueError(f"band must be >= 0 mm, got {band}")
    near = distance_to_facets(mesh, facets) <= band
    w = np.abs(np.asarray(w, float))
    return (float(w[~near].max()) if (~near).any() else float("nan"),
            float(w[near].max()) if near.any() else float("nan"))
