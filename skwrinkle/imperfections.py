r"""Geometric imperfections that let an almost flat membrane leave its flat equilibrium.

The stress-free initial shape :math:`w_0` of a :class:`~skwrinkle.shell.ShellModel` is
given by DKT vertex values (w, w_x, w_y), shape (3, nvertices) (for the MITC4 shell
the same rows, w and the rotation theta ~ grad w at the nodes):

* :func:`random_imperfection`: random nodal heights on the interior vertices (the
  paper's seeding after Tessler et al.), uniform in :math:`[-a, a]` or Gaussian with
  standard deviation a, from a seeded ``numpy.random.Generator``. The slopes are those of
  the faceted surface through the heights (the area-weighted mean gradient of the P1
  interpolant over the triangles around each vertex), as a perturbation of nodal
  coordinates gives a faceted shell.
* :func:`eigenmode_imperfection`: a combination of linear buckling modes (Wong et al.,
  Su et al.), scaled so that :math:`\max|w_0| = a`.
"""
from __future__ import annotations

from numbers import Integral

import numpy as np

from .materials import check_number
from .meshes import triangulated

__all__ = ["DISTRIBUTIONS", "MAX_IMPERFECTION", "check_imperfection", "check_seed",
           "faceted_slopes", "interior_vertices", "random_imperfection", "eigenmode_imperfection",
           "plot_imperfection"]

DISTRIBUTIONS = ("uniform", "gaussian")
#: the largest imperfection a model accepts, as a fraction of the thickness: a seed of
#: the wrinkles must stay small against them (a few thicknesses high), not shape them
MAX_IMPERFECTION = 1.0


def check_imperfection(fraction, name: str = "imperfection") -> float:
    """``fraction`` (the amplitude of an imperfection as a fraction of the thickness) if
    it lies in (0, :data:`MAX_IMPERFECTION`], else an error naming ``name`` and why: a
    perfect flat membrane has no path into the wrinkled branch (the load stepping crawls
    for ever), and one far from flat is no longer an imperfection."""
    check_number(name, fraction, " (a fraction of the thickness)")
    typical = "typical: 1e-4, the paper's 0.01 % of t"
    if not np.isfinite(fraction) or fraction < 0:
        raise ValueError(f"{name} = {fraction!r} is not allowed: a fraction of the thickness "
                         f"in (0, {MAX_IMPERFECTION:g}], {typical}")
    if fraction == 0:
        raise ValueError(f"{name} = 0 is not allowed: a perfect flat membrane has no path into "
                         f"the wrinkled branch, the amplitude must be > 0 ({typical})")
    if fraction > MAX_IMPERFECTION:
        raise ValueError(f"{name} = {fraction!r} is not allowed: an amplitude over "
                         f"{MAX_IMPERFECTION:g} times the thickness is an initial shape, not an "
                         f"imperfection that seeds the wrinkles; give at most "
                         f"{MAX_IMPERFECTION:g} ({typical})")
    return float(fraction)


def check_seed(seed, name: str = "seed") -> int:
    """``seed`` as an int if it is a non-negative integer (what
    ``numpy.random.default_rng`` takes), else an error naming ``name``."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, Integral):
        raise TypeError(f"{name} = {seed!r} is not allowed: a seed is an integer >= 0, "
                        f"not a {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"{name} = {seed!r} is not allowed: a seed is an integer >= 0")
    return int(seed)


def faceted_slopes(mesh, w: np.ndarray) -> np.ndarray:
    """Vertex slopes (w_x, w_y) of the faceted surface through nodal heights w:
    the area-weighted mean of the P1 gradients of the triangles around each vertex (of
    a quadrilateral mesh: of its two triangles per quad, the MITC4 rotations)."""
    if mesh.t.shape[0] == 4:
        mesh = triangulated(mesh)
    p, t = mesh.p, mesh.t[:3]
    a, b, c = (p[:, t[k]] for k in range(3))
    ab, ac = b - a, c - a
    det = ab[0] * ac[1] - ab[1] * ac[0]
    dw_b, dw_c = w[t[1]] - w[t[0]], w[t[2]] - w[t[0]]
    gx = (dw_b * ac[1] - dw_c * ab[1]) / det
    gy = (dw_c * ab[0] - dw_b * ac[0]) / det
    area = 0.5 * np.abs(det)
    n = mesh.nvertices
    weight = np.zeros(n)
    slopes = np.zeros((2, n))
    for k in range(3):
        np.add.at(weight, t[k], area)
        np.add.at(slopes[0], t[k], area * gx)
        np.add.at(slopes[1], t[k], area * gy)
    return slopes / weight


def interior_vertices(mesh) -> np.ndarray:
    """Vertices not on the mesh boundary (where the paper seeds its imperfection)."""
    return np.setdiff1d(np.arange(mesh.nvertices), mesh.boundary_nodes())


def random_imperfection(mesh, amplitude: float, rng: np.random.Generator,
                        distribution: str = "uniform", nodes=None) -> np.ndarray:
    """Random heights of size ``amplitude`` [mm] on ``nodes`` (default: the interior
    vertices), zero elsewhere, with faceted slopes; returns (3, nvertices)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator, e.g. np.random.default_rng(seed)")
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"distribution = {distribution!r} is not known: choose one of {DISTRIBUTIONS}")
    if not (np.isfinite(amplitude) and amplitude >= 0):
        raise ValueError(f"amplitude = {amplitude!r} is not allowed: a height in mm, >= 0")
    nodes = interior_vertices(mesh) if nodes is None else np.asarray(nodes, dtype=np.int64)
    w = np.zeros(mesh.nvertices)
    if distribution == "uniform":
        w[nodes] = rng.uniform(-amplitude, amplitude, nodes.size)
    else:
        w[nodes] = rng.normal(0.0, amplitude, nodes.size)
    return np.vstack([w, faceted_slopes(mesh, w)])


def eigenmode_imperfection(modes, amplitude: float, weights=None) -> np.ndarray:
    """A combination of buckling modes (a :class:`~skwrinkle.shell.BucklingModes`),
    ``weights`` per mode (default: the first mode only), scaled to max |w0| = amplitude."""
    count = modes.modes.shape[1]
    weights = np.eye(count)[0] if weights is None else np.asarray(weights, dtype=float)
    if weights.shape != (count,):
        raise ValueError(f"weights must give one number per mode ({count}), got shape {weights.shape}")
    if not np.any(weights):
        raise ValueError("weights must not all be zero")
    shape = sum(wt * modes.deflection(j) for j, wt in enumerate(weights) if wt)
    return amplitude * shape / np.abs(shape[0]).max()


def plot_imperfection(mesh, w0: np.ndarray, ax=None, unit: float = 1e-3, label="w0 [µm]"):
    """Contour of the seeded heights (nodal values, in µm by default)."""
    import matplotlib.pyplot as plt
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5), constrained_layout=True)
    triangles = triangulated(mesh).t if mesh.t.shape[0] == 4 else mesh.t[:3]
    tri = ax.tripcolor(mesh.p[0], mesh.p[1], triangles.T, w0[0] / unit, shading="gouraud",
                       cmap="RdBu_r")
    ax.figure.colorbar(tri, ax=ax, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return ax
