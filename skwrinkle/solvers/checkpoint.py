"""Checkpoints of a load-stepping run: the :class:`RunState` a run needs to go on, and
its file format.

A checkpoint is a ``.npz`` file written atomically: the arrays (state, internal forces,
kept states, the histories of the path, the final eigenvalues) and one JSON string
``meta`` with the scalars of the state, the table, the settings, the solver statistics,
the caller's metadata, a fingerprint of the system, the skwrinkle version and
:data:`CHECKPOINT_FORMAT`. The string is strict JSON: the NaN of the table (energies of
failed attempts) are stored as null and read back as NaN. A run resumed from it with
the same settings gives bit for bit the numbers of an uninterrupted one; a run whose
settings, metadata or system differ from the checkpoint's is refused
(:func:`check_resumable`), naming what differs.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import warnings
import zipfile
from dataclasses import dataclass, field

import numpy as np

from .. import __version__
from .loadpath import Increment
from .stability import Stability

#: the layout of the checkpoint files this code writes and reads
CHECKPOINT_FORMAT = 1
#: the per-accepted-row histories of a run (the arrays of its LoadPath)
HISTORY = ("load_factors", "strain_energy", "external_work", "stabilisation_energy", "damping")
#: the scalar fields of RunState a checkpoint stores in its metadata
SCALARS = ("lam", "dlam", "step", "damping", "damping_chosen", "strain_energy", "external_work",
           "stabilisation_energy", "last_dtau", "accepted", "stage", "seconds",
           "settle_dtau", "trust_region")
#: the float fields of a table row (null in the JSON: NaN)
ROW_FLOATS = tuple(f.name for f in dataclasses.fields(Increment) if f.type == "float")
#: a setting that may differ on resume: the linear solver changes only the rounding
SOLVER_SETTING = "solver"


class CheckpointError(ValueError):
    """A file that cannot be read as a skwrinkle checkpoint, or a checkpoint that does
    not belong to the run that would resume from it."""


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
    from ..io import atomic_write, json_text, provenance

    meta = {name: getattr(state, name) for name in SCALARS}
    meta.update(format=CHECKPOINT_FORMAT, skwrinkle=__version__, provenance=provenance(),
                ndofs=system.ndofs, system=system_fingerprint(system), settings=settings,
                metadata=metadata,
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
        np.savez(fh, meta=np.array(json_text(meta, indent=None)), **arrays)


def system_fingerprint(system) -> dict:
    """What a checkpoint records of its system to recognise it: a hash of the fixed dofs
    (the supports) and the norms of the loads and the prescribed values."""
    fixed = np.ascontiguousarray(system.fixed, dtype=np.int64)
    return {"fixed": hashlib.sha256(fixed.tobytes()).hexdigest()[:16],
            "external_norm": float(np.linalg.norm(system.external)),
            "prescribed_norm": float(np.linalg.norm(system.prescribed))}


def _not_a_checkpoint(path, why: str) -> CheckpointError:
    return CheckpointError(f"checkpoint {path} {why}: give a checkpoint that skwrinkle "
                           "wrote (checkpoint=, --checkpoint)")


def _unreadable(err: Exception, what: str) -> str:
    """Why a file is not a checkpoint: pickled objects are never loaded (numpy's
    message would invite allow_pickle); else ``what`` and numpy's reason."""
    if "pickle" in str(err):
        return "holds pickled Python objects, which a checkpoint never does"
    return f"{what} ({err})"


def read_checkpoint(path) -> tuple[dict, dict]:
    """The metadata (dict) and arrays (dict) of a checkpoint written by
    :func:`~skwrinkle.solvers.stepping.load_stepping`; :class:`CheckpointError` (a
    ValueError) for a file that is missing, a folder, empty, truncated, corrupted or not
    a skwrinkle checkpoint."""
    try:
        data = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise CheckpointError(f"checkpoint {path} does not exist") from None
    except IsADirectoryError:
        raise _not_a_checkpoint(path, "is a folder, not a file") from None
    except EOFError:
        raise _not_a_checkpoint(path, "is empty") from None
    except (OSError, ValueError, zipfile.BadZipFile) as err:
        raise _not_a_checkpoint(path, _unreadable(err, "cannot be read as .npz")) from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise _not_a_checkpoint(path, "is a single array (.npy), not an .npz archive")
    try:
        with data:
            if "meta" not in data.files:
                raise _not_a_checkpoint(path, "is an .npz archive without the checkpoint's "
                                        "'meta' record")
            meta = json.loads(str(data["meta"]))
            arrays = {k: data[k] for k in data.files if k != "meta"}
    except CheckpointError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise _not_a_checkpoint(path, _unreadable(err, "is truncated or corrupted")) from None
    if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
        raise _not_a_checkpoint(path, f"is not a skwrinkle checkpoint of format "
                                f"{CHECKPOINT_FORMAT}")
    missing = [k for k in ("x", "f", "states", *(f"history_{h}" for h in HISTORY))
               if k not in arrays]
    if missing:
        raise _not_a_checkpoint(path, f"lacks the arrays {missing}")
    return meta, arrays


def _compared(recorded, given: dict, prefix: str, found: list) -> list:
    """Append to ``found`` (name, recorded, given) for each entry of ``given`` that
    ``recorded`` holds otherwise; a part it lacks is one entry (recorded ``KeyError``)."""
    for key, value in given.items():
        name = f"{prefix}{key}"
        if not isinstance(recorded, dict) or key not in recorded:
            found.append((name, KeyError, value))
        elif isinstance(value, dict) and value and isinstance(recorded[key], dict):
            _compared(recorded[key], value, name + ".", found)
        elif recorded[key] != value:
            found.append((name, recorded[key], value))
    return found


def differences(recorded: dict, given: dict) -> list[tuple[str, object, object]]:
    """(dotted name, recorded value, given value) of the entries of ``given`` (a nested
    dict) that ``recorded`` holds otherwise or not at all (recorded value ``KeyError``);
    both compared as their JSON."""
    from ..io import json_text
    return _compared(json.loads(json_text(recorded, indent=None)),
                     json.loads(json_text(given, indent=None)), "", [])


def _listed(found, side: int) -> str:
    """'name = value, ...' of one side (1: recorded, 2: given) of ``differences``."""
    def entry(name, value):
        if value is KeyError:
            return f"no {name}"
        return f"{name} = {{...}}" if isinstance(value, dict) and value else f"{name} = {value!r}"
    return ", ".join(entry(item[0], item[side]) for item in found)


def check_resumable(path, meta: dict, settings: dict | None = None,
                    metadata: dict | None = None) -> None:
    """Refuse (:class:`CheckpointError`) to resume the run described by ``settings``
    (of the load stepping) and ``metadata`` (the caller's) from the checkpoint ``path``
    whose metadata is ``meta`` when any of them differs from what the checkpoint was
    written with, naming each difference. The linear solver may differ (a warning: the
    numbers then agree to rounding, not bit for bit); keys the checkpoint records and
    this run does not give are not compared."""
    settings = dict(settings or {})
    solver = settings.pop(SOLVER_SETTING, None)
    if metadata and not meta.get("metadata"):
        raise CheckpointError(f"cannot resume from checkpoint {path}: it records no metadata "
                              "of the model it was written for, so it cannot be checked "
                              f"against this run's ({', '.join(metadata)}); start anew")
    found = (differences(meta.get("settings", {}), settings)
             + differences(meta.get("metadata", {}), metadata or {}))
    if found:
        raise CheckpointError(f"cannot resume from checkpoint {path}: it was written with "
                              f"{_listed(found, 1)}; this run has {_listed(found, 2)}")
    written = meta.get("settings", {}).get(SOLVER_SETTING)
    if solver is not None and written is not None and solver != written:
        warnings.warn(f"checkpoint {path} was written with the linear solver {written!r}, "
                      f"this run uses {solver!r}: the resumed numbers agree with an "
                      "uninterrupted run to rounding, not bit for bit", stacklevel=2)


def check_system(path, meta: dict, system) -> None:
    """Refuse (:class:`CheckpointError`) a checkpoint written for another system: other
    unknowns, supports, loads or prescribed values."""
    if meta["ndofs"] != system.ndofs:
        raise CheckpointError(f"checkpoint {path} has {meta['ndofs']} dofs, the system "
                              f"{system.ndofs}")
    written, now = meta.get("system"), system_fingerprint(system)
    if written is None:                     # checkpoints from before the fingerprint
        return
    if written["fixed"] != now["fixed"]:
        raise CheckpointError(f"checkpoint {path} was written for a system with other fixed "
                              "dofs (supports or boundary conditions)")
    for name, what in (("external_norm", "loads"), ("prescribed_norm", "prescribed values")):
        if not np.isclose(written[name], now[name], rtol=1e-6, atol=0.0):
            raise CheckpointError(f"checkpoint {path} was written for a system with other "
                                  f"{what} (norm {written[name]:.6g}, this system's "
                                  f"{now[name]:.6g})")


def _nan_for_null(value):
    return np.nan if value is None else value


def load_checkpoint(path, system, settings: dict | None = None,
                    metadata: dict | None = None) -> RunState:
    """The :class:`RunState` of the checkpoint ``path`` of a run on ``system`` with the
    load-stepping ``settings`` and the caller's ``metadata``; refused when they, or the
    system, are not those it was written with (:func:`check_resumable`,
    :func:`check_system`)."""
    meta, arrays = read_checkpoint(path)
    check_system(path, meta, system)
    check_resumable(path, meta, settings, metadata)
    state = RunState(arrays["x"], arrays["f"], 0.0, 0.0)
    for name in SCALARS:                  # checkpoints older than a field: its default
        default = getattr(state, name)
        value = meta.get(name, default)
        setattr(state, name, np.nan if value is None and isinstance(default, float) else value)
    state.rows = [Increment(**{k: _nan_for_null(v) if k in ROW_FLOATS else v
                               for k, v in row.items()}) for row in meta["table"]]
    state.history = {k: list(arrays[f"history_{k}"]) for k in HISTORY}
    state.states = list(arrays["states"])
    if meta["stability"] is not None:
        state.stability = Stability(arrays["stability_eigenvalues"], **meta["stability"])
    return state
