"""Pictures: the wrinkle-state map (paper Fig. 1a), principal stresses, tension rays.

Each function draws on a matplotlib Axes (a new one if none is given) and returns it;
:func:`save_figure` writes a figure atomically.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.colors import ListedColormap
from matplotlib.legend import Legend
from matplotlib.patches import Patch

from .io import atomic_write, element_means
from .membrane import ELEMENT_CLASS_NAMES, ELEMENT_SLACK

#: colours of taut, partly wrinkled, wrinkled and slack elements
CLASS_COLOURS = ("#e0e0e0", "#fdae61", "#d7191c", "#2c7bb6")


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6), constrained_layout=True)
    ax.set_aspect("equal")
    return ax


def element_polygons(mesh) -> np.ndarray:
    """Vertex coordinates of each element, shape (nelems, nverts, 2)."""
    nverts = 3 if mesh.t.shape[0] in (3, 6) else 4
    return mesh.p[:, mesh.t[:nverts]].transpose(2, 1, 0)


def element_field(mesh, values, ax=None, cmap="viridis", label=None, **kwargs):
    """Colour each element by a value (nelems,)."""
    ax = _axes(ax)
    coll = PolyCollection(element_polygons(mesh), array=np.asarray(values), cmap=cmap,
                          edgecolors="none", **kwargs)
    ax.add_collection(coll)
    ax.autoscale_view()
    if label is not None:
        ax.figure.colorbar(coll, ax=ax, label=label, shrink=0.8)
    return ax


def wrinkle_map(result, ax=None, legend=True, edges=False):
    """Elements coloured taut / partly wrinkled / wrinkled / slack (paper Fig. 1a)."""
    ax = _axes(ax)
    coll = PolyCollection(element_polygons(result.mesh), array=result.element_class,
                          cmap=ListedColormap(CLASS_COLOURS), clim=(-0.5, 3.5),
                          edgecolors="k" if edges else "face", linewidths=0.1 if edges else 0.2)
    ax.add_collection(coll)
    ax.autoscale_view()
    if legend:
        # an artist of its own, not the axes' legend: a later ax.legend() (the caller's
        # lines) would replace that one; not clipped, as it sits above the axes
        handles = [Patch(color=c, label=n) for c, n in zip(CLASS_COLOURS, ELEMENT_CLASS_NAMES)]
        classes = Legend(ax, handles, ELEMENT_CLASS_NAMES, loc="lower center",
                         bbox_to_anchor=(0.5, 1.0), ncol=4, frameon=False)
        classes.set_clip_on(False)
        ax.add_artist(classes)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return ax


def principal_stress_map(result, ax=None, which="major"):
    """Element means of the major (or minor) principal stress [MPa]."""
    if which not in ("major", "minor"):
        raise ValueError(f"which = {which!r} is not allowed: choose 'major' or 'minor'")
    s1, s2 = result.principal_stress
    values = element_means(result.basis, s1 if which == "major" else s2)
    ax = element_field(result.mesh, values, ax=ax, cmap="magma",
                       label=f"{which} principal stress [MPa]")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return ax


def tension_rays(result, ax=None, length=None, every=1, color="k"):
    """Short segments along the tension direction at element centres of taut and
    wrinkled elements (slack ones carry no tension)."""
    ax = _axes(ax)
    poly = element_polygons(result.mesh)
    centre = poly.mean(axis=1)
    if length is None:
        length = 0.8 * np.sqrt(np.abs(result.basis.dx.sum(axis=1))).mean()
    d = result.direction[:, :, 0].T
    keep = np.flatnonzero(result.element_class != ELEMENT_SLACK)[::every]
    seg = np.stack([centre[keep] - 0.5 * length * d[keep], centre[keep] + 0.5 * length * d[keep]], axis=1)
    ax.add_collection(LineCollection(seg, colors=color, linewidths=0.5))
    ax.autoscale_view()
    return ax


def _inline_backend() -> bool:
    """True in a Jupyter notebook that draws figures inline (matplotlib-inline)."""
    return "inline" in matplotlib.get_backend()


def triangles_of(cells) -> np.ndarray:
    """Triangles (3, m) for drawing a field over ``cells``: triangles as they are (the
    first three rows), each quadrilateral (0, 1, 2, 3) as (0, 1, 2) and (0, 2, 3)."""
    cells = np.asarray(cells)
    if cells.shape[0] == 4:
        return np.hstack([cells[[0, 1, 2]], cells[[0, 2, 3]]])
    return cells[:3]


def save_figure(fig, path, dpi=150, close=None) -> str:
    """Save ``fig`` to ``path`` atomically and close it.

    ``close=None`` (the default) closes the figure unless figures are drawn inline, as in
    a notebook, where it stays open so that the cell that made it shows it.
    """
    path = Path(path)
    with atomic_write(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    if close is None:
        close = not _inline_backend()
    if close:
        plt.close(fig)
    return str(path)


def local_boundaries(membrane_result, boundary, ax=None, line=None):
    """Fig. 1b: the global wrinkle map near the local region, Gamma_T (blue) and
    Gamma_W (red) drawn along the region's interior boundary, and the line AA'."""
    ax = wrinkle_map(membrane_result, ax)
    mesh = boundary.mesh
    colours = {"taut": "#1f4e9e", "wrinkled": "#b2182b"}
    for kind, colour in colours.items():
        facets = mesh.boundaries[kind]
        seg = mesh.p[:, mesh.facets[:, facets]].transpose(2, 1, 0)
        ax.add_collection(LineCollection(seg, colors=colour, linewidths=3,
                                         label=f"$\\Gamma_{kind[0].upper()}$ ({kind})"))
    if line is not None:
        ax.plot(*np.array([line.start, line.end]).T, "k--", lw=1.2, label="AA'")
        ax.annotate("A", line.start, textcoords="offset points", xytext=(-10, 4))
        ax.annotate("A'", line.end, textcoords="offset points", xytext=(4, -10))
    lo, hi = mesh.p.min(axis=1), mesh.p.max(axis=1)
    pad = 0.15 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.legend(loc="lower left", fontsize=8)
    return ax


def deflection_contour(mesh, w, ax=None, unit=1e-3, label="w [µm]", symmetric=True):
    """Filled contour of nodal deflections w [mm] on a triangle mesh (in µm by default)."""
    ax = _axes(ax)
    values = np.asarray(w) / unit
    top = np.abs(values).max() if symmetric else None
    tri = ax.tripcolor(mesh.p[0], mesh.p[1], triangles_of(mesh.t).T, values, shading="gouraud",
                       cmap="RdBu_r", vmin=-top if top else None, vmax=top)
    ax.figure.colorbar(tri, ax=ax, label=label, shrink=0.8)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    return ax


def profile(s, w, ax=None, unit=1e-3, label=None, **kwargs):
    """w(s) along a line (AA'), in µm by default."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    ax.plot(s, np.asarray(w) / unit, label=label, **kwargs)
    ax.set_xlabel("s along AA' [mm]")
    ax.set_ylabel("w [µm]")
    ax.grid(alpha=0.3)
    if label is not None:
        ax.legend()
    return ax
