"""Checkpoints of a load-stepping run: the :class:`RunState` a run needs to go on, and
its file format.

A checkpoint is a ``.npz`` file written atomically: the arrays (state, internal forces,
kept states, the histories of the path, the final eigenvalues) and one JSON string
``meta`` with the scalars of the state, the table, the settings, the solver statistics,
the caller's metadata, the skwrinkle version and :data:`CHECKPOINT_FORMAT`. A run
resumed from it with the same settings gives bit for bit the numbers of an
uninterrupted one.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

import numpy as np

from .. import __version__
from .loadpath import Increment
from .stability import Stability

CHECKPOINT_FORMAT = 1
#: the per-accepted-row histories of a run (the arrays of its LoadPath)
HISTORY = ("load_factors", "strain_energy", "external_work", "stabilisation_energy", "damping")
#: the scalar fields of RunState a checkpoint stores in its metadata
SCALARS = ("lam", "dlam", "step", "damping", "damping_chosen", "strain_energy", "external_work",
           "stabilisation_energy", "last_dtau", "accepted", "stage", "seconds",
           "settle_dtau", "trust_region")


@dataclass
class RunState:
    """Everything a run needs to go on: what a checkpoint stores."""

    x: np.ndarray
    f: np.ndarray                       # f_int(x)
    lam: float
    dlam: float                         # next increment
    step: int = 0
    damping: float = 0.0                # current c
    settle_dtau: float = 0.0            # the next settle step's pseudo time (0: not settling)
    trust_region: bool = False          # loading goes on by trust_region_newton (static)
    damping_chosen: bool = False        # c set (given, or from the first increment)
    strain_energy: float = 0.0
    external_work: float = 0.0
    stabilisation_energy: float = 0.0
    last_dtau: float = 0.0
    accepted: int = 0                   # accepted loading increments
    stage: str = "loading"              # loading -> done
    seconds: float = 0.0
    rows: list = field(default_factory=list)
    history: dict = field(default_factory=lambda: {k: [] for k in HISTORY})
    states: list = field(default_factory=list)
    stability: Stability | None = None


def save_checkpoint(path, state: RunState, system, settings, metadata, solver) -> None:
    """Write ``state`` of a run on ``system`` to ``path`` (atomically), with the run's
    ``settings``, the caller's ``metadata`` and the statistics of ``solver``."""
    from ..io import atomic_write, provenance

    meta = {name: getattr(state, name) for name in SCALARS}
    meta.update(format=CHECKPOINT_FORMAT, skwrinkle=__version__, provenance=provenance(),
                ndofs=system.ndofs, settings=settings, metadata=metadata,
                table=[dataclasses.asdict(row) for row in state.rows],
                solver_stats=(dataclasses.asdict(solver.stats) if hasattr(solver, "stats")
                              else None),
                stability=None if state.stability is None else {
                    k: v for k, v in dataclasses.asdict(state.stability).items()
                    if k != "eigenvalues"})
    arrays = {"x": state.x, "f": state.f,
              "states": np.array(state.states).reshape(len(state.states), system.ndofs)}
    arrays.update({f"history_{k}": np.array(v, dtype=float) for k, v in state.history.items()})
    if state.stability is not None:
        arrays["stability_eigenvalues"] = state.stability.eigenvalues
    with atomic_write(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)


def read_checkpoint(path) -> tuple[dict, dict]:
    """The metadata (dict) and arrays (dict) of a checkpoint written by
    :func:`~skwrinkle.solvers.stepping.load_stepping`."""
    with np.load(path, allow_pickle=False) as data:
        meta = json.loads(str(data["meta"]))
        arrays = {k: data[k] for k in data.files if k != "meta"}
    if meta.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path} is not a skwrinkle checkpoint of format {CHECKPOINT_FORMAT}")
    return meta, arrays


def load_checkpoint(path, system) -> RunState:
    """The :class:`RunState` of the checkpoint ``path`` of a run on ``system``."""
    meta, arrays = read_checkpoint(path)
    if meta["ndofs"] != system.ndofs:
        raise ValueError(f"checkpoint {path} has {meta['ndofs']} dofs, the system "
                         f"{system.ndofs}")
    state = RunState(arrays["x"], arrays["f"], 0.0, 0.0)
    for name in SCALARS:                  # checkpoints older than a field: its default
        setattr(state, name, meta.get(name, 0.0))
    state.rows = [Increment(**row) for row in meta["table"]]
    state.history = {k: list(arrays[f"history_{k}"]) for k in HISTORY}
    state.states = list(arrays["states"])
    if meta["stability"] is not None:
        state.stability = Stability(arrays["stability_eigenvalues"], **meta["stability"])
    return state
