"""Mesh files: a mesh with its named boundaries and subdomains, written and read through
meshio (VTK, VTU, Gmsh 2.2); Gmsh physical groups become named boundaries and subdomains."""
from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from .operations import check_mesh_type, facets_of_node_pairs


def save_mesh(mesh, path) -> Path:
    """Write ``mesh`` with its named boundaries and subdomains through meshio.

    Tags are stored in skfem's cell-data encoding, read back by
    :func:`load_mesh` (and skfem's ``Mesh.load``), in any meshio format with
    cell data: ``.vtk``, ``.vtu``, ``.msh`` (binary Gmsh 2.2: meshio 5.3 writes
    unreadable ASCII cell data under NumPy 2, and cannot read back extra cell
    data next to physical line groups, so names are not written as groups).
    """
    import meshio
    from skfem.io.meshio import to_meshio

    check_mesh_type(mesh)
    path = Path(path)
    mio = to_meshio(mesh)
    points = np.hstack((mesh.p.T, np.zeros((mesh.nvertices, 1))))
    cell_data = dict(mio.cell_data)
    if path.suffix == ".msh":
        zeros = [np.zeros(mesh.nelements, dtype=np.int32)]
        cell_data.update({"gmsh:physical": zeros, "gmsh:geometrical": zeros})
        meshio.write(path, meshio.Mesh(points, mio.cells, cell_data=cell_data),
                     file_format="gmsh22", binary=True)
    else:
        meshio.write(path, meshio.Mesh(points, mio.cells, cell_data=cell_data))
    return path


def _read_meshio(path: Path):
    """``meshio.read(path)``, or one ValueError naming the file: meshio reports an empty,
    truncated or foreign file with whatever its reader raised (a numpy error, an
    IndexError, ...), or prints and exits the interpreter (``sys.exit``)."""
    import meshio

    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a mesh file")
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: the file is empty, not a mesh")
    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            return meshio.read(path)
    except (Exception, SystemExit) as error:
        reason = str(error) if not isinstance(error, SystemExit) else said.getvalue()
        reason = " ".join(reason.replace("Error:", "").split()) or type(error).__name__
        raise ValueError(f"{path}: not a mesh meshio can read (truncated, corrupted or another "
                         f"format?): {reason}") from None


def load_mesh(path):
    """Read a quadrilateral or triangle mesh through meshio, with its named boundaries.

    Tags written by :func:`save_mesh` are decoded. Gmsh physical groups become
    named boundaries (dimension 1, matched to facets by their nodes; a group
    without a name is called ``physical<tag>``) and subdomains (dimension 2).
    Nodes used by no element are dropped."""
    import meshio
    from skfem.io.meshio import from_meshio

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"path {str(path)!r} does not exist")
    mio = _read_meshio(path)
    cell_types = {block.type for block in mio.cells}
    if {"quad", "triangle"} <= cell_types:
        raise ValueError(f"{path}: mixed quadrilateral/triangle meshes are not supported")
    if not cell_types & {"quad", "triangle"}:
        raise ValueError(f"{path}: no quad or triangle cells (found {sorted(cell_types)})")
    cell_type = "quad" if "quad" in cell_types else "triangle"
    cells = mio.cells_dict[cell_type]
    used = np.unique(cells)
    renumber = -np.ones(len(mio.points), dtype=np.int64)
    renumber[used] = np.arange(len(used))
    skfem_data = {key: [np.concatenate([np.asarray(data) for data, block in zip(value, mio.cells)
                                        if block.type == cell_type])]
                  for key, value in mio.cell_data.items() if key.startswith("skfem:")}
    mesh = from_meshio(meshio.Mesh(mio.points[used], [(cell_type, renumber[cells])],
                                   cell_data=skfem_data))

    physical = mio.cell_data_dict.get("gmsh:physical", {})
    names = {(int(v[0]), int(v[1])): name for name, v in mio.field_data.items() if len(v) >= 2}
    boundaries = dict(mesh.boundaries or {})
    subdomains = dict(mesh.subdomains or {})
    if "line" in physical:
        lines = renumber[mio.cells_dict["line"]]
        for tag in np.unique(physical["line"][physical["line"] > 0]):
            name = names.get((int(tag), 1), f"physical{int(tag)}")
            chosen = lines[physical["line"] == tag]
            if np.any(chosen < 0):
                raise ValueError(f"{path}: physical line group {name!r} uses nodes "
                                 f"of no {cell_type} element")
            try:
                facets = facets_of_node_pairs(mesh, chosen[:, 0], chosen[:, 1])
            except ValueError as error:
                raise ValueError(f"{path}: physical line group {name!r}: {error}") from None
            boundaries[name] = np.unique(facets).astype(np.int32)
    if cell_type in physical:
        for tag in np.unique(physical[cell_type][physical[cell_type] > 0]):
            name = names.get((int(tag), 2), f"physical{int(tag)}")
            subdomains[name] = np.nonzero(physical[cell_type] == tag)[0].astype(np.int32)
    return type(mesh)(mesh.p, mesh.t, _boundaries=boundaries or None,
                      _subdomains=subdomains or None)
