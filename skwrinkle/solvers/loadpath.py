"""What a load-stepping run returns: one :class:`Increment` per Newton attempt (the
progress table) and the :class:`LoadPath` of the converged states."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .linear import SolverStats
from .stability import Stability


@dataclass(frozen=True)
class Increment:
    """One row of the load-stepping table: one Newton attempt. ``accepted`` rows are
    the converged states of the path; energies are the totals after the row."""

    step: int
    load_factor: float
    increment: float
    iterations: int
    residual: float
    converged: bool
    seconds: float
    damping: float = 0.0
    strain_energy: float = float("nan")
    external_work: float = float("nan")
    stabilisation_energy: float = float("nan")
    negative_pivots: int | None = None
    accepted: bool | None = None
    note: str = ""

    @property
    def energy_ratio(self) -> float:
        """Stabilisation energy over strain energy."""
        if not self.strain_energy > 0:
            return float("nan")
        return self.stabilisation_energy / self.strain_energy

    def __str__(self):
        neg = "" if self.negative_pivots is None else str(self.negative_pivots)
        note = self.note or ("" if self.converged else "cut back")
        return (f"{self.step:5d} {self.load_factor:11.5f} {self.increment:10.3e} "
                f"{self.iterations:5d} {self.residual:11.3e} {self.damping:10.3e} "
                f"{self.strain_energy:11.4e} {self.stabilisation_energy:11.4e} "
                f"{self.energy_ratio:9.2e} {neg:>4} {self.seconds:8.2f}  {note}").rstrip()


TABLE_HEADER = (" step load factor  increment iters    residual    damping c"
                "    E_strain      E_stab     ratio  neg     time  note")


def _empty():
    return np.zeros(0)


@dataclass(frozen=True)
class LoadPath:
    """The converged states of a load-stepping run.

    ``load_factors``, ``strain_energy``, ``external_work``, ``stabilisation_energy``
    and ``damping`` have one entry per accepted row of ``table`` (settle and release
    steps included, at the final load factor). ``stability`` is the check of the final
    state (None if not asked for); ``solver_stats`` those of the linear solver."""

    x: np.ndarray                       # final state
    load_factors: np.ndarray            # converged load factors
    table: list                         # every attempted increment (Increment)
    states: list                        # converged dof vectors (if kept)
    strain_energy: np.ndarray = field(default_factory=_empty)
    external_work: np.ndarray = field(default_factory=_empty)
    stabilisation_energy: np.ndarray = field(default_factory=_empty)
    damping: np.ndarray = field(default_factory=_empty)
    stability: Stability | None = None
    solver_stats: SolverStats | None = None
    seconds: float = 0.0
    metadata: dict = field(default_factory=dict)
    internal_force: np.ndarray | None = None    # f_int(x) of the final state

    @property
    def newton_iterations(self) -> int:
        return int(sum(row.iterations for row in self.table))

    @property
    def energy_ratio(self) -> np.ndarray:
        """Stabilisation over strain energy after each accepted row."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.strain_energy > 0, self.stabilisation_energy / self.strain_energy,
                            np.nan)

    @property
    def stable(self) -> bool | None:
        return None if self.stability is None else self.stability.stable

    @property
    def residual(self) -> float:
        """Residual norm of the final state (last accepted row)."""
        return [row for row in self.table if row.accepted is not False][-1].residual

    def format_table(self) -> str:
        lines = [TABLE_HEADER] + [str(row) for row in self.table]
        if self.stability is not None:
            lines.append(f"final state: {self.stability}")
        return "\n".join(lines)


#: the old name (it shadowed :class:`pathlib.Path` where both were imported)
Path = LoadPath


def print_progress(row: Increment) -> None:
    """A progress callback that prints the table as it grows."""
    if row.step == 1:
        print(TABLE_HEADER)
    print(row, flush=True)
