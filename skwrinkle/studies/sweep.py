"""Sweeps of a case file: ``skwrinkle sweep CASE.toml --vary KEY=V1,V2 [--vary ...]``.

Every combination of the variations (:func:`skwrinkle.casefile.sweep_cases`) is one
:class:`SweepCase`, run as ``skwrinkle run`` runs its case file
(:func:`skwrinkle.casefile.run_case`), over the executors of :func:`run_study`
(one at a time in this process, local processes, or a Dask client's executor) and
through the studies' :class:`~skwrinkle.studies.cache.Cache`: a case's result, its
summary and the files of its run (figures, VTU, its log), is stored under a hash of its
case (the output folder and the linear solver left out, the mesh file's bytes in) and of
the code, so that a case already solved is read back, not solved again. A case lost to
a dead worker process is solved again once, alone, as :func:`run_study` does.

:func:`run_sweep` writes each case's files into ``cases/<label>/`` and the table of the
varied keys against the key results of the stage (:func:`key_results`) as
``sweep.json`` and ``sweep.md``.
"""
from __future__ import annotations

import concurrent.futures as cf
import contextlib
import hashlib
import io
import json
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .cache import Cache, cache_folder, with_code
from .cases import DEFAULT_CACHE
from .run import InlineExecutor, StudyResults, solve_all

__all__ = ["SWEEP_FILES", "DASK_TIMEOUT", "SweepCase", "SweepResult", "sweep_of", "cached_result", "solve_sweep_case",
           "sweep_cache_name", "key_results", "sweep_table", "markdown_table", "run_sweep", "sweep_executor",
           "plan_sweep"]

#: the files of a sweep in its output folder (beside cases/)
SWEEP_FILES = ("sweep.json", "sweep.md")
#: the tables of a case file that do not change its results: not part of its key
NOT_RESULTS = ("output", "solver")
#: seconds a sweep waits for the Dask scheduler of ``--dask`` before it gives up
DASK_TIMEOUT = 10


@dataclass(frozen=True, eq=False)
class SweepCase:
    """One case of a sweep: the ``changes`` (key -> value) made to the case file read
    from ``path`` (its ``text`` as written), giving the parsed TOML ``raw``; ``label``
    names its folder. Plain data, so that it travels to a worker process."""

    changes: dict
    raw: dict
    path: str | None
    text: str | None
    label: str
    stage: str
    mesh_sha256: str | None = field(default=None)

    def case(self):
        """The :class:`~skwrinkle.casefile.CaseFile` (checked again)."""
        from ..casefile import case_from_dict
        return case_from_dict(self.raw, None if self.path is None else Path(self.path),
                              self.text)

    def key(self) -> str:
        """A hash of what the result depends on: the case file's tables but
        :data:`NOT_RESULTS` (except whether figures and VTU are written), the mesh file's
        bytes and the version of skwrinkle."""
        from .. import __version__
        raw = {k: v for k, v in self.raw.items() if k not in NOT_RESULTS}
        output = self.raw.get("output", {})
        data = {"case": raw, "mesh_sha256": self.mesh_sha256, "version": __version__,
                "files": [output.get("figures", True), output.get("vtu", True)]}
        return hashlib.sha1(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A case's summary (as ``summary.json``) and the files of its run, name -> bytes."""

    case: SweepCase
    summary: dict
    files: dict
    cached: bool = False


def _label(index: int, changes: dict) -> str:
    text = "_".join(f"{k}={v}" for k, v in changes.items())
    return f"{index:02d}_" + re.sub(r"[^A-Za-z0-9.=_+-]", "-", text)


def sweep_of(case, variations: dict) -> list:
    """The :class:`SweepCase` of every combination of ``variations`` (key -> values) of
    the :class:`~skwrinkle.casefile.CaseFile` ``case``, each checked now (a bad value
    is refused before anything runs)."""
    from ..casefile import CaseFileError, sweep_cases
    if "checkpoint" in case.solver:
        raise CaseFileError(f"{case.path}: [solver] checkpoint: a sweep writes no checkpoints "
                            "(its cases would share one file): remove the key")
    mesh = case.raw["problem"].get("mesh")
    digest = None
    if mesh is not None:
        folder = Path(case.path).parent if case.path is not None else Path(".")
        digest = hashlib.sha256((folder / mesh).read_bytes()).hexdigest()
    return [SweepCase(changes, varied.raw, None if case.path is None else str(case.path),
                      case.text, _label(i, changes), varied.stage, digest)
            for i, (changes, varied) in enumerate(sweep_cases(case, variations), start=1)]


def sweep_cache_name(case: SweepCase) -> str:
    """``case-<key>-code-<code hash>``: the studies' name of a case's result (so that
    ``skwrinkle cache list`` and ``clear`` know it)."""
    return with_code(f"case-{case.key()}")


def cached_result(case: SweepCase, cache=DEFAULT_CACHE) -> SweepResult | None:
    """The result of ``case`` read back from ``cache``, or None if it is not there."""
    found = Cache(cache_folder(cache)).read(sweep_cache_name(case))
    if found is None:
        return None
    summary, arrays = found
    return SweepResult(case, summary, {n: a.tobytes() for n, a in arrays.items()}, True)


def solve_sweep_case(case: SweepCase, cache=DEFAULT_CACHE) -> SweepResult:
    """The result of ``case`` from ``cache``, else its run
    (:func:`~skwrinkle.casefile.run_case` into a temporary folder, its printed lines and
    load-stepping table kept as ``log.txt``), stored in ``cache`` before it is returned."""
    from .. import io as skio
    from ..casefile import run_case
    from ..solvers import print_progress

    found = cached_result(case, cache)
    if found is not None:
        return found
    log = io.StringIO()
    with tempfile.TemporaryDirectory(prefix="skwrinkle-sweep-") as tmp:
        with contextlib.redirect_stdout(log):
            run_case(case.case(), Path(tmp), print_progress)
        files = {p.name: p.read_bytes() for p in sorted(Path(tmp).iterdir()) if p.is_file()}
        files["log.txt"] = log.getvalue().replace(tmp, f"cases/{case.label}").encode()
    summary = dict(json.loads(files["summary.json"]), sweep_changes=case.changes)
    files["summary.json"] = skio.json_text(summary).encode()
    store = Cache(cache_folder(cache, writing=True))
    store.save(sweep_cache_name(case), summary,
               {n: np.frombuffer(data, dtype=np.uint8) for n, data in files.items()})
    return SweepResult(case, summary, files)


def _total(value):
    return float(sum(value.values())) if isinstance(value, dict) else value


def key_results(summary: dict, stage: str) -> dict:
    """The numbers of a case's summary that a sweep's table shows: for the global stage
    the wrinkled area (summed over the regions the summary gives), the largest principal
    stress, the largest reaction and the Newton iterations; for the local and
    conventional stages the largest wrinkle height away from the membrane's edges and
    over the model, the wrinkles along AA' and their wavelength (over several regions: the
    largest heights, the wrinkles of every section, the number of regions)."""
    if stage == "global":
        return {"wrinkled area [mm^2]": _total(summary["wrinkled_area_mm2"]),
                "max principal stress [MPa]": summary.get("max_principal_stress_MPa"),
                "max |reaction| [N]": summary["max_abs_reaction_N"],
                "Newton iterations": summary["newton"]["iterations"]}
    if "regions" in summary:                        # several regions: the largest of each
        regions = summary["regions"]
        row = {"max height, interior [um]": float(np.nanmax(
                   [r["max_wrinkle_height_interior_um"] for r in regions])),
               "max height [um]": summary["max_wrinkle_height_um"],
               "wrinkles along AA'": sum(r["wrinkle_count_AA"] for r in regions),
               "wavelength along AA' [mm]": None, "regions": len(regions)}
        row["global wrinkled area [mm^2]"] = _total(summary["wrinkled_area_mm2"])
        return row
    row = {"max height, interior [um]": summary["max_wrinkle_height_interior_um"],
           "max height [um]": summary["max_wrinkle_height_um"],
           "wrinkles along AA'": summary["wrinkle_count_AA"],
           "wavelength along AA' [mm]": summary.get("wavelength_AA_mm",
                                                    summary.get("local", {}).get("wavelength_AA_mm"))}
    if "wrinkled_area_mm2" in summary:
        row["global wrinkled area [mm^2]"] = _total(summary["wrinkled_area_mm2"])
    return row


def sweep_table(results, failures: dict) -> list:
    """One row per case: its label, the varied keys and values, whether it was read from
    the cache, and :func:`key_results` (or the reason it failed)."""
    rows = []
    for i, result in enumerate(results):
        if result is None:
            failure = failures[i]
            rows.append({"case": failure.case.label, **failure.case.changes, "cached": False,
                         "failed": failure.message})
        else:
            rows.append({"case": result.case.label, **result.case.changes,
                         "cached": result.cached,
                         **key_results(result.summary, result.case.stage)})
    return rows


def _cell(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return "" if value is None else str(value).replace("|", "\\|")


def markdown_table(rows: list) -> str:
    """``rows`` (dicts) as a Markdown table, the columns in the order they first appear."""
    columns = list(dict.fromkeys(k for row in rows for k in row))
    lines = ["| " + " | ".join(_cell(c) for c in columns) + " |",
             "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(row.get(c)) for c in columns) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _write_case(folder: Path, result: SweepResult) -> None:
    """The files of a case's run in ``folder``, summary.json last (one run's files:
    :func:`skwrinkle.io.one_run`)."""
    from .. import io as skio
    from ..cli import RESULT_FILES
    names = sorted(result.files, key=lambda n: n == "summary.json")
    with skio.one_run(folder, (*RESULT_FILES, "log.txt"), f"skwrinkle sweep {result.case.label}"):
        for name in names:
            with skio.atomic_write(folder / name, suffix=Path(name).suffix) as tmp:
                Path(tmp).write_bytes(result.files[name])


def run_sweep(cases, out, cache=DEFAULT_CACHE, executor: cf.Executor | None = None,
              progress=print) -> StudyResults:
    """Run every :class:`SweepCase` (cached ones read back) on ``executor`` and write
    ``out``: ``cases/<label>/`` with each case's files, then ``sweep.json`` and
    ``sweep.md``, the table of :func:`sweep_table` (failed cases as rows saying why).

    Parameters
    ----------
    cases : list of SweepCase
        The cases (:func:`sweep_of`).
    out : path
        The sweep's folder.
    cache : path
        Folder of the cached results (shared with the studies).
    executor : concurrent.futures.Executor, optional
        Where the cases are solved (default: :class:`InlineExecutor`, one at a time in
        this process); a case lost to a dead worker process is solved again alone in a
        fresh one (:func:`~skwrinkle.studies.run.fresh_process_pool`) and reported lost if it dies again.
    progress : callable or None
        Called with a line of text as each case is read back, solved, fails or is lost.

    Returns
    -------
    StudyResults
        A :class:`SweepResult` per case, None for a failed one (in ``failures``).
    """
    from .. import io as skio
    out = Path(out)
    cases = list(cases)
    folder = cache_folder(cache)
    results = StudyResults([None] * len(cases))

    def note(i, text):
        if progress:
            progress(f"[{i + 1}/{len(cases)}] {cases[i].label}: {text}")

    def submit(pool, i):
        return pool.submit(solve_sweep_case, cases[i], folder)

    def solved(i):
        _write_case(out / "cases" / cases[i].label, results[i])
        row = key_results(results[i].summary, cases[i].stage)
        note(i, ("cached; " if results[i].cached else "solved; ") +
             ", ".join(f"{k} {_cell(v)}" for k, v in row.items()))

    todo = []
    for i, case in enumerate(cases):
        found = cached_result(case, folder)
        if found is None:
            todo.append(i)
        else:
            results[i] = found
            solved(i)
    solve_all(executor or InlineExecutor(), cases, todo, submit, results, note, solved)
    rows = sweep_table(results, results.failures)
    skio.save_json(out / "sweep.json", {"cases": rows,
                                        "provenance": skio.provenance(),
                                        "library": skio.library_commit()})
    with skio.atomic_write(out / "sweep.md", suffix=".md") as tmp:
        Path(tmp).write_text(markdown_table(rows))
    return results


def sweep_executor(jobs: int | None, dask: str | None):
    """The executor of ``--jobs`` / ``--dask`` and a function that closes it: None
    (:class:`InlineExecutor`) for one job, a pool of ``jobs`` local processes, or the
    executor of a Dask client connected to the scheduler at ``dask``."""
    if jobs is not None and dask is not None:
        raise ValueError("--jobs and --dask exclude each other: give one (--dask solves on "
                         "the Dask cluster's workers)")
    if dask is not None:
        try:
            import distributed
        except ImportError:
            raise ValueError(f"--dask {dask}: needs the distributed package "
                             "(pip install distributed)") from None
        try:
            client = distributed.Client(dask, timeout=DASK_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as err:
            raise ValueError(f"--dask {dask}: cannot reach the Dask scheduler ({err})") from None
        return client.get_executor(), client.close
    if jobs is None or jobs == 1:
        return None, lambda: None
    pool = cf.ProcessPoolExecutor(max_workers=jobs)
    return pool, pool.shutdown


def plan_sweep(path, vary, out, jobs=None, dask=None, cache=None, stepping_progress=None):
    """``skwrinkle sweep``: the case file, the variations, every case of the product,
    the output and cache folders and the executor checked before anything runs; returns
    a function of no arguments that runs the sweep (raising SystemExit(1) naming the
    cases that failed, after the table is written).

    ``stepping_progress`` (the CLI's progress table, None with ``--quiet``) only says
    whether the lines of the cases are printed: each case's table is in its log.txt."""
    from .. import io as skio
    from ..casefile import CaseFileError, parse_variations, read_case
    from ..preflight import checked_out

    if not vary:
        raise ValueError("--vary KEY=V1,V2 is needed: the keys to vary and their values "
                         "(e.g. --vary thickness=0.01,0.005)")
    try:
        case = read_case(path)
    except FileNotFoundError as error:
        raise CaseFileError(f"CASE.toml {error}") from None
    cases = sweep_of(case, parse_variations(vary))
    out = checked_out(out)
    folder = cache_folder(DEFAULT_CACHE if cache is None else cache)
    try:
        skio.check_output_folder(folder)            # writable, or can be made: nothing made
    except ValueError as error:
        raise ValueError(f"--cache {error}") from None
    executor, close = sweep_executor(jobs, dask)
    progress = print if stepping_progress is not None else None

    def run():
        try:
            with skio.one_run(out, SWEEP_FILES, f"skwrinkle sweep {path}"):
                results = run_sweep(cases, out, folder, executor, progress)
        finally:
            close()
        print(f"wrote {len(cases)} cases into {out / 'cases'}, the table {out / 'sweep.md'}")
        if results.failures:
            reasons = "; ".join(f"{f.case.label}: {f.message}" for f in results.failures.values())
            raise SystemExit(f"skwrinkle sweep: error: {len(results.failures)} of {len(cases)} "
                             f"cases failed: {reasons}")
    return run
