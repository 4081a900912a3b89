"""Files: atomic writes, JSON summaries, VTU export for ParaView, results with metadata,
output folders that hold one run's results.

Every file skwrinkle writes goes through :func:`atomic_write`: the content is written to
a temporary file in the target folder and renamed over the target, so an interrupted
run never leaves a half-written result behind. JSON is always valid JSON (NaN and
infinities become null, see :func:`json_text`). :func:`one_run` makes an output folder
hold the files of one run, or say that they are incomplete.
"""
from __future__ import annotations

import contextlib
import functools
import importlib.util
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import meshio
import numpy as np

from . import __version__

__all__ = ["atomic_write", "json_text", "provenance", "library_commit", "save_json", "load_script",
           "element_means", "membrane_cell_data", "write_vtu", "shell_point_data",
           "write_shell_vtu", "write_membrane_vtu", "INCOMPLETE", "PREVIOUS",
           "check_output_folder", "one_run"]


@contextlib.contextmanager
def atomic_write(path, suffix: str | None = None):
    """Yield a temporary path next to ``path``; on success rename it over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.",
                               suffix=suffix if suffix is not None else path.suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~umask)        # mkstemp makes files private; keep the usual mode
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def json_text(data, indent: int | None = 2) -> str:
    """``data`` (numpy arrays and scalars, paths allowed) as strict JSON text: NaN and
    infinities, which JSON has no words for (Python would write the invalid ``NaN``,
    ``Infinity``), become ``null``."""
    return json.dumps(_jsonable(data), indent=indent, allow_nan=False)


def provenance() -> dict:
    """Version and platform facts recorded with every result."""
    import scipy
    import skfem
    return {"skwrinkle": __version__, "scikit-fem": skfem.__version__,
            "numpy": np.__version__, "scipy": scipy.__version__,
            "python": platform.python_version(), "machine": platform.machine()}


@functools.lru_cache(maxsize=None)
def library_commit() -> dict:
    """The git commit of the checkout whose skwrinkle this process imported, taken at the
    first call (a cache key holds only the version number, so each solved result records
    the code it came from); ``commit`` is None outside a git checkout."""
    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--",
                                "skwrinkle"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return {"version": __version__, "commit": None}
    return {"version": __version__, "commit": head or None,
            "skwrinkle_modified": bool(dirty.strip())}


def save_json(path, data: dict) -> Path:
    """Write ``data`` (numpy values allowed) as indented JSON, atomically. The file is
    valid JSON: NaN and infinities are written as ``null`` (:func:`json_text`)."""
    with atomic_write(path) as tmp:
        tmp.write_text(json_text(data) + "\n")
    return Path(path)


def load_script(path, name: str):
    """A Python file outside any package as the module ``name``, registered in
    ``sys.modules`` so that worker processes find its functions.

    Deprecated: what scripts share lives in the package (figure scripts share
    ``figures/common.py`` and ``figures/pairs.py`` by a plain import)."""
    warnings.warn("skwrinkle.io.load_script is deprecated: import what a script shares from "
                  "skwrinkle (or from figures/common.py, figures/pairs.py in a figure script)",
                  DeprecationWarning, stacklevel=2)
    spec = importlib.util.spec_from_file_location(name, Path(path))
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _cell_type(mesh):
    nverts = mesh.t.shape[0]
    if nverts in (3, 6):
        return "triangle", mesh.t[:3]
    if nverts in (4, 9):
        return "quad", mesh.t[:4]
    raise ValueError(f"cannot export cells with {nverts} nodes to VTU")


def element_means(basis, field: np.ndarray) -> np.ndarray:
    """Area-weighted mean over each element of a quadrature-point field (..., nelems, nqp)."""
    dx = basis.dx
    return (field * dx).sum(axis=-1) / dx.sum(axis=-1)


def membrane_cell_data(result) -> dict:
    """Per-element data of a membrane result: class, state fractions, stresses."""
    from .materials import SLACK, WRINKLED
    b = result.basis
    s1, s2 = result.principal_stress
    d = result.direction
    return {
        "element_class": result.element_class.astype(np.int32),
        "wrinkled_fraction": element_means(b, (result.state == WRINKLED).astype(float)),
        "slack_fraction": element_means(b, (result.state == SLACK).astype(float)),
        "S_xx": element_means(b, result.stress[0]),
        "S_yy": element_means(b, result.stress[1]),
        "S_xy": element_means(b, result.stress[2]),
        "sigma_1": element_means(b, s1),
        "sigma_2": element_means(b, s2),
        "tension_direction": np.column_stack([d[0, :, 0], d[1, :, 0], np.zeros(d.shape[1])]),
    }


def write_vtu(path, mesh, point_data: dict | None = None, cell_data: dict | None = None) -> Path:
    """Write ``mesh`` with nodal (npoints, ...) and per-element (nelems, ...) arrays to VTU."""
    kind, cells = _cell_type(mesh)
    points = np.column_stack([mesh.p.T, np.zeros(mesh.p.shape[1])])
    out = meshio.Mesh(points, [(kind, cells.T)],
                      point_data={k: np.asarray(v) for k, v in (point_data or {}).items()},
                      cell_data={k: [np.asarray(v)] for k, v in (cell_data or {}).items()})
    with atomic_write(path, suffix=".vtu") as tmp:
        meshio.write(tmp, out, file_format="vtu")
    return Path(path)


def shell_point_data(shell, x) -> dict:
    """Nodal data of a shell state ``x`` (its first ``shell.ndofs`` entries, x-y axes):
    ``displacement`` (u, v, w) with w the total deflection w0 + w from the flat plane
    the VTU points lie in (ParaView's Warp By Vector draws the deformed shell), ``w``
    (the same total deflection), ``w0`` (the stress-free imperfection), ``u`` (u, v),
    the membrane forces ``N_xx``, ``N_yy``, ``N_xy`` [N/mm] and the moments ``M_xx``,
    ``M_yy``, ``M_xy`` [N mm/mm] averaged at the vertices; on the MITC4 shell also the
    transverse shear forces ``Q_x``, ``Q_y`` [N/mm]."""
    state = np.asarray(x, dtype=float)[:shell.ndofs]
    uv = shell.dofs.in_plane_values(state)
    w = shell.total_deflection(state)[0]
    data = {"displacement": np.column_stack([uv[0], uv[1], w]), "w": w, "w0": shell.w0[0],
            "u": uv.T}
    for name, values in (("N", shell.nodal_membrane_forces(state)),
                         ("M", shell.nodal_moments(state))):
        data.update({f"{name}_{c}": values[i] for i, c in enumerate(("xx", "yy", "xy"))})
    if getattr(shell, "family", "dkt") == "mitc4":
        data.update(zip(("Q_x", "Q_y"), shell.nodal_shear_forces(state)))
    return data


def write_shell_vtu(path, shell, x) -> Path:
    """A shell state as VTU: the vertex data of :func:`shell_point_data`."""
    return write_vtu(path, shell.mesh, shell_point_data(shell, x))


def write_membrane_vtu(path, result) -> Path:
    """A membrane result as VTU: displacement at the vertices, states and stresses per cell."""
    u = result.displacement
    disp = np.column_stack([u[0], u[1], np.zeros(u.shape[1])])
    return write_vtu(path, result.mesh, {"displacement": disp}, membrane_cell_data(result))


# ------------------------------------------------------------------ output folders

#: the file that marks a folder whose run has not ended well (going on, interrupted, failed)
INCOMPLETE = "INCOMPLETE"
#: the sub-folder that keeps the files of the run before
PREVIOUS = "previous"


def check_output_folder(path) -> Path:
    """``path`` if it is, or can be made, a folder this process writes into; else
    ValueError saying why not (nothing is created)."""
    path = Path(path)
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"{path} is a file, not a folder" if existing == path else
                         f"{path} cannot be a folder: {existing} is a file")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"{path} is not writable" if existing == path else
                         f"{path} cannot be made: {existing} is not writable")
    return path


def _set_aside(folder: Path, names) -> list:
    """Move the files ``names`` present in ``folder`` into its previous/ (whose files of
    these names, an older run's, are removed first); the names moved."""
    present = [name for name in names if (folder / name).exists()]
    if present:
        previous = folder / PREVIOUS
        previous.mkdir(exist_ok=True)
        for name in names:
            (previous / name).unlink(missing_ok=True)
        for name in present:
            os.replace(folder / name, previous / name)
    return present


def _mark(marker: Path, text: str) -> None:
    with atomic_write(marker, suffix="") as tmp:
        tmp.write_text(text)


@contextlib.contextmanager
def one_run(folder, results, description: str):
    """Make ``folder`` hold the files of one run, or say that they are incomplete.

    The files ``results`` (names) that an earlier run left in the folder move into
    ``previous/`` (so no old file stands beside a new one), and the file
    :data:`INCOMPLETE` says, from the start until the run ends well, that the folder's
    results are not a finished run; if the run fails or is interrupted it says how.
    The caller writes its summary last, inside the ``with`` block; the marker goes on
    success. Yields the folder (made if need be)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    moved = _set_aside(folder, (*results, INCOMPLETE))
    marker = folder / INCOMPLETE
    text = (f"{description}, started {time.strftime('%Y-%m-%d %H:%M:%S')}: the results in "
            "this folder are incomplete until this file is gone and summary.json holds "
            '"complete": true.\n'
            + (f"The files of the run before are in {PREVIOUS}/.\n" if moved else ""))
    _mark(marker, text)
    try:
        yield folder
    except BaseException as err:
        why = ("interrupted" if isinstance(err, KeyboardInterrupt)
               else f"failed: {type(err).__name__}: {err}")
        _mark(marker, text + f"The run {why}\n")
        raise
    marker.unlink()
