"""Checks before any solve: what a run will need (elements, unknowns, memory) and whether
its output folder and checkpoint can be used, so that bad input fails in one line before
a long computation rather than after it. The messages name the command-line options."""
from __future__ import annotations

import math
import os
from pathlib import Path

__all__ = ["BYTES_PER_UNKNOWN", "UNKNOWNS_PER_VERTEX", "physical_memory", "size_estimate",
           "check_size", "local_area_fraction", "checked_out", "checkpoint_plan"]

#: memory of a direct sparse solve per unknown, roughly (DESIGN.md §5: PARDISO on a
#: shell, 1.6 GB at 450k unknowns; scipy needs about three times as much)
BYTES_PER_UNKNOWN = 4e3
UNKNOWNS_PER_VERTEX = {"global": 2, "local": 5, "conventional": 5}


def physical_memory() -> float | None:
    """This machine's memory [bytes], None if unknown."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return None


def base_mesh(problem):
    """The problem's density-1 quad mesh (GM1), which the estimates and the corner
    patches are reckoned on."""
    from dataclasses import replace
    return replace(problem, density=1, element="quad").mesh()


def size_estimate(problem, kind: str, density: int, area_fraction: float = 1.0) -> dict:
    """Elements, unknowns and the memory of a direct solve of the ``kind`` model
    ('global', 'local', 'conventional') at ``density``: the counts of the problem's
    density-1 mesh (quads, two triangles each for shells) scaled by density**2 and
    the fraction of the membrane's area it covers."""
    base = base_mesh(problem)
    scale = density**2 * area_fraction
    triangles = kind != "global" or problem.element == "tri"
    unknowns = UNKNOWNS_PER_VERTEX[kind] * base.nvertices * scale
    return {"elements": base.nelements * scale * (2 if triangles else 1),
            "element": "triangles" if triangles else "quads", "unknowns": unknowns,
            "bytes": BYTES_PER_UNKNOWN * unknowns,
            "bytes_per_density2": BYTES_PER_UNKNOWN * unknowns / density**2}


def check_size(problem, kind: str, density: int, area_fraction: float = 1.0,
               force: bool = False) -> dict:
    """Refuse a model whose direct solve would need more memory than this machine has
    (unless ``force``), with the estimate of :func:`size_estimate` and the largest
    density that fits."""
    estimate = size_estimate(problem, kind, density, area_fraction)
    memory = physical_memory() or 64 * 2**30
    if estimate["bytes"] > memory and not force:
        largest = max(1, int(math.sqrt(memory / estimate["bytes_per_density2"])))
        bound = "at most " if kind == "local" else ""
        raise ValueError(
            f"--density {density}: the {kind} model would have {bound}about "
            f"{estimate['elements']:.2g} {estimate['element']} and {estimate['unknowns']:.2g} "
            f"unknowns, and its direct solve roughly {estimate['bytes'] / 2**30:.3g} GiB of "
            f"memory, more than this machine's {memory / 2**30:.3g} GiB: choose --density "
            f"{largest} or less (or --force to try anyway)")
    return estimate


def local_area_fraction(problem, options) -> float:
    """The most of the membrane's area a local region can cover: the patch of side
    ``size``, or a quadrant and the margin."""
    side = problem.side
    reach = options.size if options.size is not None else (
        0.5 * side + (0.1 * side if options.margin is None else options.margin))
    return min(1.0, (reach / side) ** 2)


def checked_out(path) -> Path:
    """The --out folder, refused if it is a file or cannot be written."""
    from . import io
    try:
        return io.check_output_folder(path)
    except ValueError as err:
        raise ValueError(f"--out {err}") from None


def checkpoint_plan(checkpoint, resume: bool, metadata: dict):
    """The checkpoint to write and the one to resume from (None if not), checked before
    any solve: --resume needs --checkpoint, whose file must be a checkpoint written with
    the same ``metadata``; without --resume the file must not exist (it would be lost)."""
    from . import io
    from .solvers.checkpoint import check_resumable, read_checkpoint
    if checkpoint is None:
        if resume:
            raise ValueError("--resume needs --checkpoint FILE: the checkpoint to go on from")
        return None, None
    if resume:
        meta, _ = read_checkpoint(checkpoint)
        check_resumable(checkpoint, meta, metadata=metadata)
    elif checkpoint.is_dir():
        raise ValueError(f"--checkpoint {checkpoint} is a folder, not a file")
    elif checkpoint.exists():
        raise ValueError(f"--checkpoint {checkpoint} exists: add --resume to go on from it, or "
                         "give another file")
    try:
        io.check_output_folder(checkpoint.parent)
    except ValueError as err:
        raise ValueError(f"--checkpoint {checkpoint}: {err}") from None
    return checkpoint, checkpoint if resume else None
