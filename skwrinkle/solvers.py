r"""Nonlinear static solution: Newton's method with load stepping, and the one place
that picks the sparse linear solver.

A discretised problem is a :class:`System`: find x with

.. math::  r(x, \lambda) = f_{int}(x) - \lambda f_{ext} = 0 \ \text{on the free dofs},
           \qquad x_D = \lambda\, \bar x_D \ \text{on the fixed dofs},

for load factors :math:`\lambda` stepped from 0 to 1. Increments grow after easy steps
and are cut back after failed ones; a run that cannot go on raises
:class:`NonConvergenceError` carrying the last converged state.
"""
from __future__ import annotations

import importlib.util
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


# ---------------------------------------------------------------------------- linear solver

def available_linear_solvers() -> list[str]:
    """Names of the sparse direct solvers usable here, fastest first."""
    names = ["scipy"]
    if importlib.util.find_spec("pypardiso") is not None:
        names.insert(0, "pardiso")
    return names


def linear_solver(name: str = "auto") -> Callable[[sp.spmatrix, np.ndarray], np.ndarray]:
    """A function ``solve(A, b)`` for sparse A: 'pardiso' (Intel MKL, the ``fast``
    extra), 'scipy' (SuperLU) or 'auto' (the fastest installed)."""
    names = available_linear_solvers()
    if name == "auto":
        name = names[0]
    if name not in ("pardiso", "scipy"):
        raise ValueError(f"linear solver {name!r} is not known: choose 'auto', 'pardiso' or 'scipy'")
    if name not in names:
        raise ValueError(f"linear solver {name!r} is not installed here "
                         f"(pip install 'skwrinkle[fast]'); available: {names}")
    if name == "pardiso":
        import pypardiso

        def solve(A, b):
            return pypardiso.spsolve(sp.csr_matrix(A), np.asarray(b, dtype=float))
    else:
        def solve(A, b):
            return spla.spsolve(sp.csc_matrix(A), b)
    solve.name = name
    return solve


# ---------------------------------------------------------------------------- problems

@dataclass
class System:
    """A nonlinear static problem f_int(x) = lam * external with x[fixed] = lam * prescribed.

    ``internal(x)`` returns (f_int, K_T). ``prescribed`` holds the values of the fixed
    dofs at lam = 1 (zeros if omitted)."""

    ndofs: int
    internal: Callable[[np.ndarray], tuple[np.ndarray, sp.spmatrix]]
    external: np.ndarray
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    prescribed: np.ndarray | None = None

    def __post_init__(self):
        self.external = np.asarray(self.external, dtype=float)
        self.fixed = np.unique(np.asarray(self.fixed, dtype=np.int64))
        if self.external.shape != (self.ndofs,):
            raise ValueError(f"external must have shape ({self.ndofs},), got {self.external.shape}")
        if self.prescribed is None:
            self.prescribed = np.zeros(self.fixed.size)
        self.prescribed = np.asarray(self.prescribed, dtype=float)
        if self.prescribed.shape != self.fixed.shape:
            raise ValueError("prescribed must give one value per fixed dof "
                             f"({self.fixed.size}), got shape {self.prescribed.shape}")
        if self.fixed.size and (self.fixed[0] < 0 or self.fixed[-1] >= self.ndofs):
            raise ValueError(f"fixed dofs must lie in [0, {self.ndofs})")
        self.free = np.setdiff1d(np.arange(self.ndofs), self.fixed)

    def reactions(self, x: np.ndarray, lam: float = 1.0) -> np.ndarray:
        """Support reactions f_int - lam f_ext at the fixed dofs."""
        f, _ = self.internal(x)
        return (f - lam * self.external)[self.fixed]


class NonConvergenceError(RuntimeError):
    """Newton or the load stepping could not go on. ``x`` and ``load_factor`` hold the
    last converged state, ``table`` the increments done so far."""

    def __init__(self, message, x, load_factor, table):
        super().__init__(message)
        self.x, self.load_factor, self.table = x, load_factor, table


@dataclass(frozen=True)
class NewtonResult:
    x: np.ndarray
    converged: bool
    residuals: list       # residual norm (free dofs) before each update
    reason: str = ""

    @property
    def iterations(self) -> int:
        return len(self.residuals) - 1 if self.converged else len(self.residuals)


def newton(system: System, x: np.ndarray, lam: float = 1.0, *, rtol: float = 1e-8,
           atol: float = 1e-12, max_iter: int = 25, solve=None) -> NewtonResult:
    r"""Newton's method at a fixed load factor: :math:`K_T \Delta x = -r` on the free dofs,
    converged when :math:`\|r\| \le` ``rtol`` times the force scale (applied loads and
    reactions) or below ``atol``. Does not raise: the result says whether it converged."""
    solve = solve or linear_solver()
    x = np.array(x, dtype=float)
    x[system.fixed] = lam * system.prescribed
    free = system.free
    residuals = []
    for _ in range(max_iter + 1):
        try:
            f, K = system.internal(x)
        except FloatingPointError as err:
            return NewtonResult(x, False, residuals, str(err))
        r = f - lam * system.external
        norm = float(np.linalg.norm(r[free]))
        scale = max(abs(lam) * np.linalg.norm(system.external), np.linalg.norm(r[system.fixed]),
                    np.linalg.norm(f[free]) if norm == 0 else 0.0)
        residuals.append(norm)
        if not np.isfinite(norm):
            return NewtonResult(x, False, residuals, "residual is not finite")
        if norm <= max(rtol * scale, atol):
            return NewtonResult(x, True, residuals)
        if len(residuals) > max_iter:
            break
        if len(residuals) > 3 and norm > 1e3 * residuals[0]:
            return NewtonResult(x, False, residuals, "diverging")
        K = sp.csr_matrix(K)
        dx = solve(K[free][:, free], -r[free])
        if not np.all(np.isfinite(dx)):
            return NewtonResult(x, False, residuals, "singular tangent")
        x[free] += dx
    return NewtonResult(x, False, residuals, f"no convergence in {max_iter} iterations")


@dataclass(frozen=True)
class Increment:
    """One row of the load-stepping table."""

    step: int
    load_factor: float
    increment: float
    iterations: int
    residual: float
    converged: bool
    seconds: float

    def __str__(self):
        flag = "" if self.converged else "  cut back"
        return (f"{self.step:5d} {self.load_factor:11.5f} {self.increment:10.5f} "
                f"{self.iterations:5d} {self.residual:11.3e} {self.seconds:8.2f}{flag}")


TABLE_HEADER = " step load factor  increment iters    residual     time"


@dataclass(frozen=True)
class Path:
    """The converged states of a load-stepping run."""

    x: np.ndarray                       # final state
    load_factors: np.ndarray            # converged load factors
    table: list                         # every attempted increment (Increment)
    states: list                        # converged dof vectors (if kept)

    @property
    def newton_iterations(self) -> int:
        return int(sum(row.iterations for row in self.table))

    def format_table(self) -> str:
        return "\n".join([TABLE_HEADER] + [str(row) for row in self.table])


def load_stepping(system: System, x0: np.ndarray | None = None, *, increment: float = 0.25,
                  min_increment: float = 1e-4, max_increment: float = 1.0,
                  target: float = 1.0, rtol: float = 1e-8, max_iter: int = 20,
                  easy_iterations: int = 5, solve=None, keep_states: bool = False,
                  progress: Callable[[Increment], None] | None = None) -> Path:
    """Step the load factor from 0 to ``target`` with Newton at each step.

    The increment grows by 1.5 after a step that needed at most ``easy_iterations``
    iterations and is quartered after a failure; below ``min_increment`` the run stops
    with :class:`NonConvergenceError` carrying the last converged state."""
    for name, value in (("increment", increment), ("min_increment", min_increment),
                        ("max_increment", max_increment)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value}")
    solve = solve or linear_solver()
    x = np.zeros(system.ndofs) if x0 is None else np.array(x0, dtype=float)
    lam, dlam, step = 0.0, min(increment, max_increment), 0
    table, lams, states = [], [], []
    while lam < target * (1 - 1e-12):
        dlam = min(dlam, target - lam)
        t0 = time.perf_counter()
        res = newton(system, x, lam + dlam, rtol=rtol, max_iter=max_iter, solve=solve)
        step += 1
        row = Increment(step, lam + dlam, dlam, len(res.residuals) - 1,
                        res.residuals[-1] if res.residuals else np.nan, res.converged,
                        time.perf_counter() - t0)
        table.append(row)
        if progress:
            progress(row)
        if res.converged:
            lam += dlam
            x = res.x
            lams.append(lam)
            if keep_states:
                states.append(x.copy())
            if res.iterations <= easy_iterations:
                dlam = min(1.5 * dlam, max_increment)
        else:
            dlam *= 0.25
            if dlam < min_increment:
                raise NonConvergenceError(
                    f"load stepping stopped at load factor {lam:.6g}: Newton failed "
                    f"({res.reason}) even with an increment below min_increment = "
                    f"{min_increment:g}", x, lam, table)
    return Path(x, np.array(lams), table, states)


def print_progress(row: Increment) -> None:
    """A progress callback that prints the table as it grows."""
    if row.step == 1:
        print(TABLE_HEADER)
    print(row, flush=True)
