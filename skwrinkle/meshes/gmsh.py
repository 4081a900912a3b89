"""A user's Gmsh mesh with its names: physical curves become named boundaries, physical
points named points, physical surfaces subdomains (through meshio; no Gmsh needed).

:func:`read_gmsh` reads a ``.msh`` file (Gmsh 2.2 or 4.1, ASCII or binary) into a
:class:`GmshMesh`, the scikit-fem mesh with ``boundaries`` and ``subdomains`` by name and
the named points, and checks that the names a problem needs are there.
:func:`write_gmsh` writes a scikit-fem mesh the other way, as an ASCII Gmsh 2.2 file with
one physical group per name, which Gmsh itself opens (to make the ``.msh`` of a geometry
without Gmsh installed, or to hand a built-in mesh to Gmsh).

In a ``.geo`` file the names are given as, e.g.::

    Physical Curve("clamped") = {1};
    Physical Point("tip") = {3};
    Physical Surface("membrane") = {1};
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .io import _read_meshio, load_mesh
from .operations import check_mesh_type

__all__ = ["GmshMesh", "read_gmsh", "write_gmsh", "FLATNESS"]

#: the largest z (absolute) of a node, relative to the mesh's size, of a flat membrane
FLATNESS = 1e-9


@dataclass(frozen=True, eq=False)
class GmshMesh:
    """A mesh read from Gmsh: the scikit-fem mesh (named ``boundaries`` and
    ``subdomains``), the named points (name -> (x, y) [mm]) and the file it came from."""

    mesh: object
    points: dict = field(default_factory=dict)
    path: Path | None = None

    @property
    def boundaries(self) -> list:
        return sorted(self.mesh.boundaries or {})


def _named(mio, dim: int) -> dict:
    return {int(v[0]): name for name, v in mio.field_data.items() if len(v) >= 2 and int(v[1]) == dim}


def read_gmsh(path, boundaries=(), points=()) -> GmshMesh:
    """Read a Gmsh ``.msh`` file with its physical groups.

    Parameters
    ----------
    path : str or Path
        The file: triangles or quadrilaterals in the x-y plane (z = 0).
    boundaries, points : sequence of str
        Names of physical curves and physical points the file must have (e.g. those a
        case file refers to); a missing one is an error that lists the names present.

    Returns
    -------
    GmshMesh
        The mesh with its named boundaries and subdomains, and the named points.
    """
    path = Path(path)
    mesh = load_mesh(path)
    mio = _read_meshio(path)
    size = float(np.ptp(mio.points[:, :2], axis=0).max())
    if mio.points.shape[1] > 2 and np.abs(mio.points[:, 2]).max() > FLATNESS * size:
        raise ValueError(f"{path}: the mesh is not flat (z up to "
                         f"{np.abs(mio.points[:, 2]).max():.3g}): a membrane's reference "
                         "configuration lies in the x-y plane")
    named_points = {}
    physical = mio.cell_data_dict.get("gmsh:physical", {})
    if "vertex" in physical:
        names = _named(mio, 0)
        nodes = mio.cells_dict["vertex"][:, 0]
        for tag in np.unique(physical["vertex"]):
            name = names.get(int(tag), f"physical{int(tag)}")
            chosen = nodes[physical["vertex"] == tag]
            if chosen.size != 1:
                raise ValueError(f"{path}: physical point group {name!r} holds {chosen.size} "
                                 "points: a named point must be one point")
            named_points[name] = tuple(float(c) for c in mio.points[chosen[0], :2])
    have = sorted(mesh.boundaries or {})
    missing = [b for b in boundaries if b not in have]
    if missing:
        raise ValueError(f"{path}: no physical curve named {missing[0]!r}: the file has "
                         f"{have or 'none'} (name the edges in Gmsh with "
                         'Physical Curve("name") = {...};)')
    missing = [p for p in points if p not in named_points]
    if missing:
        raise ValueError(f"{path}: no physical point named {missing[0]!r}: the file has "
                         f"{sorted(named_points) or 'none'} (Physical Point(\"name\") = {{...}};)")
    return GmshMesh(mesh, named_points, path)


def write_gmsh(mesh, path, points: dict | None = None, surface: str = "membrane") -> Path:
    """Write ``mesh`` as an ASCII Gmsh 2.2 file with a physical curve per named boundary,
    a physical point per entry of ``points`` (name -> (x, y), each at a mesh vertex) and
    a physical surface per subdomain (or one, ``surface``, for the whole mesh)."""
    import meshio

    check_mesh_type(mesh)
    path = Path(path)
    kind = "triangle" if mesh.t.shape[0] == 3 else "quad"
    subdomains = dict(mesh.subdomains or {}) or {surface: np.arange(mesh.nelements)}
    cells, tags, field_data, tag = [], [], {}, 0
    for name, elements in subdomains.items():
        tag += 1
        cells.append((kind, mesh.t[:, np.asarray(elements)].T))
        tags.append(np.full(len(elements), tag))
        field_data[name] = np.array([tag, 2])
    for name, facets in sorted((mesh.boundaries or {}).items()):
        tag += 1
        cells.append(("line", mesh.facets[:, np.asarray(facets)].T))
        tags.append(np.full(len(facets), tag))
        field_data[name] = np.array([tag, 1])
    for name, xy in (points or {}).items():
        tag += 1
        distance = np.linalg.norm(mesh.p - np.asarray(xy, float)[:, None], axis=0)
        if distance.min() > FLATNESS * np.ptp(mesh.p, axis=1).max():
            raise ValueError(f"points[{name!r}] = {tuple(xy)} is not a node of the mesh")
        cells.append(("vertex", np.array([[int(np.argmin(distance))]])))
        tags.append(np.array([tag]))
        field_data[name] = np.array([tag, 0])
    xyz = np.hstack((mesh.p.T, np.zeros((mesh.nvertices, 1))))
    data = [np.asarray(t, dtype=np.int32) for t in tags]
    meshio.write(path, meshio.Mesh(xyz, cells, cell_data={"gmsh:physical": data,
                                                          "gmsh:geometrical": data},
                                   field_data=field_data), file_format="gmsh22", binary=False)
    return path
