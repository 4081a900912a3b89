"""Case files: one analysis described in a TOML file (Python's ``tomllib``; ``tomli`` on 3.10).

A case names the problem, either a built-in one with its parameters::

    [problem]
    builtin = "corner"                 # corner, twisted_hub, sheared_rectangle
    variant = "small_wrinkling"        # optional: a classmethod of the builder
    [problem.parameters]
    thickness = 0.01

or a user's mesh with its loads and supports by name (paths relative to the case file)::

    [problem]
    mesh = "quadrant.msh"
    E = 3500.0
    thickness = 0.01
    [[problem.loads]]
    type = "traction"                  # traction, displacement, point
    boundary = "luff"
    normal = 0.4
    [[problem.supports]]
    type = "fixed"                     # fixed, skew, free_floating
    where = "foot"

and then how it is analysed: ``[analysis] stage`` (global, local, conventional), the load
stepping in ``[global]``, the local model in ``[local]`` (the fields of
:class:`~skwrinkle.globallocal.LocalOptions`), ``[conventional]``, the linear solver and
checkpoints in ``[solver]``, and ``[output]``. Every key is checked: an unknown one, or a
value of the wrong kind, is an error naming the key (``[problem.loads] #2: boundary``) and
what is allowed. :func:`read_case` returns a :class:`CaseFile`; :func:`varied` and
:func:`sweep_cases` change parameters for a study (``skwrinkle sweep --vary``).
"""
from __future__ import annotations

import copy
import importlib
import itertools
from dataclasses import dataclass, field
from pathlib import Path

from .materials import is_real_number

__all__ = ["BUILTINS", "STAGES", "CaseFile", "read_case", "case_from_dict", "varied",
           "sweep_cases", "parse_variations", "run_case", "plan_run", "check_case_size",
           "case_metadata", "conventional_settings", "local_keys", "CaseFileError",
           "section_of"]

#: built-in problems: name -> (module, builder class)
BUILTINS = {"corner": ("skwrinkle.problems.corner", "CornerMembrane"),
            "twisted_hub": ("skwrinkle.problems.twisted_hub", "TwistedHub"),
            "sheared_rectangle": ("skwrinkle.problems.sheared_rectangle", "ShearedRectangle")}
STAGES = ("global", "local", "conventional")
TABLES = ("problem", "analysis", "global", "local", "conventional", "solver", "output")
STEPPING = {"increment": "a number > 0", "min_increment": "a number > 0",
            "max_increment": "a number > 0", "rtol": "a number > 0",
            "max_iter": "an integer >= 1", "easy_iterations": "an integer >= 1"}
CONVENTIONAL = {"density": "an integer >= 1", "imperfection": "a number in (0, 1]",
                "seed": "an integer >= 0", "distribution": "'uniform' or 'gaussian'"}
SOLVER = {"linear": "'auto', 'pardiso' or 'scipy'",
          "checkpoint": "a file name (.npz); with several [local] regions, a folder",
          "resume": "true or false"}
OUTPUT = {"folder": "a folder name", "vtu": "true or false", "figures": "true or false"}
DESCRIPTION = ("mesh", "name", "element", "E", "nu", "thickness", "penalty", "cable_length",
               "loads", "supports", "pins", "points", "pin", "cable")
LOAD_KEYS = {"traction": ("boundary", "traction", "normal", "tangential"),
             "displacement": ("boundary", "u", "v"), "point": ("point", "force")}
SUPPORT_KEYS = {"fixed": ("where", "components"), "skew": ("point", "direction"),
                "free_floating": ("held", "across")}
PIN_KEYS = ("boundary", "load", "direction")
SECTION_KEYS = ("radius", "E", "nu")
#: the load stepping of the corner's global membrane in the CLI (solve_global's defaults)
CORNER_STEPPING = {"increment": 0.25, "rtol": 1e-8, "max_iter": 30}


class CaseFileError(ValueError):
    """A case file that cannot be run: the message names the file, the key and what is
    allowed."""


@dataclass(frozen=True, eq=False)
class CaseFile:
    """One analysis read from a case file.

    ``problem`` is the built-in builder (e.g. a
    :class:`~skwrinkle.problems.corner.CornerMembrane`) or a
    :class:`~skwrinkle.problems.description.MembraneProblem`; :meth:`description` gives
    the description either way. ``stepping`` holds the options of
    :func:`skwrinkle.solvers.load_stepping`, ``local`` a
    :class:`~skwrinkle.globallocal.LocalOptions` (for the local stage), ``raw`` the
    parsed TOML (for :func:`varied`), ``text`` the file as written (None for a case
    made in Python or varied)."""

    path: Path | None
    problem: object
    stage: str
    stepping: dict
    local: object
    conventional: dict
    solver: dict
    output: dict
    raw: dict = field(repr=False)
    text: str | None = field(default=None, repr=False)

    def description(self):
        """The problem as a :class:`~skwrinkle.problems.description.MembraneProblem`."""
        from .problems.corner import CornerMembrane
        from .problems.corner_description import corner_description
        from .problems.description import MembraneProblem
        if isinstance(self.problem, MembraneProblem):
            return self.problem
        if isinstance(self.problem, CornerMembrane):
            return corner_description(self.problem)
        return self.problem.description()


def local_keys() -> tuple:
    """The keys of ``[local]``: the fields of :class:`~skwrinkle.globallocal.LocalOptions`,
    read from the dataclass, so that a field added to it is a key of the case files."""
    from dataclasses import fields

    from .globallocal import LocalOptions
    return tuple(f.name for f in fields(LocalOptions))


def _fail(where: str, message: str):
    raise CaseFileError(f"{where}: {message}")


def _keys(where: str, table, allowed) -> dict:
    if not isinstance(table, dict):
        _fail(where, f"must be a table, got {type(table).__name__}")
    unknown = [k for k in table if k not in allowed]
    if unknown:
        _fail(where, f"key {unknown[0]!r} is not known: allowed are {sorted(set(allowed))}")
    return table


def _number(where, value, positive=False):
    if not is_real_number(value):
        _fail(where, f"{value!r} is not allowed: a number")
    if positive and not value > 0:
        _fail(where, f"{value!r} is not allowed: a number > 0")
    return value


def _integer(where, value, low):
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        _fail(where, f"{value!r} is not allowed: an integer >= {low}")
    return value


def _boolean(where, value):
    if not isinstance(value, bool):
        _fail(where, f"{value!r} is not allowed: true or false")
    return value


def _string(where, value, choices=None):
    if not isinstance(value, str) or (choices is not None and value not in choices):
        allowed = f"one of {list(choices)}" if choices is not None else "a string"
        _fail(where, f"{value!r} is not allowed: {allowed}")
    return value


def _built(at, make, *args, **kwargs):
    """``make(*args, **kwargs)``, its ValueError or TypeError prefixed with ``at``."""
    try:
        return make(*args, **kwargs)
    except (ValueError, TypeError) as error:
        raise CaseFileError(f"{at}: {error}") from None


def _builtin(where: str, table: dict):
    _keys(where, table, ("builtin", "variant", "parameters"))
    name = _string(f"{where} builtin", table["builtin"], BUILTINS)
    module, cls = BUILTINS[name]
    builder = getattr(importlib.import_module(module), cls)
    parameters = _keys(f"{where}.parameters", table.get("parameters", {}),
                       builder.__dataclass_fields__)
    make = builder
    if "variant" in table:
        variants = [n for n, v in vars(builder).items() if isinstance(v, classmethod)]
        variant = _string(f"{where} variant", table["variant"], variants)
        make = getattr(builder, variant)
    return _built(f"{where}.parameters", make, **parameters)


def _section(where, table, default):
    from .lines import CircularSection
    if table is None:
        return default
    _keys(where, table, SECTION_KEYS)
    return _built(where, CircularSection, **{"nu": None, **table})


def _typed_items(name: str, table: str, items, keys: dict, makers: dict) -> list:
    """The ``[[problem.<table>]]`` items, each made by ``makers[item["type"]]`` from its
    other keys (those of ``keys[type]``)."""
    if not isinstance(items, list):
        _fail(f"{name}: problem.{table}", "must be an array of tables ([[problem."
              f"{table}]])")
    made = []
    for i, item in enumerate(items, start=1):
        at = f"{name}: [[problem.{table}]] #{i}"
        every = ("type",) + tuple(k for allowed in keys.values() for k in allowed)
        kind = _string(f"{at} type", _keys(at, item, every).get("type"), keys)
        _keys(at, item, ("type",) + keys[kind])
        made.append(_built(at, makers[kind], **{k: v for k, v in item.items() if k != "type"}))
    return made


def _description(name: str, table: dict, folder: Path):
    from .meshes.gmsh import read_gmsh
    from .problems import description as d
    where = f"{name}: [problem]"
    _keys(where, table, DESCRIPTION)
    if "mesh" not in table:
        _fail(where, "give builtin = one of " f"{sorted(BUILTINS)}, or mesh = a Gmsh .msh file")
    mesh_path = folder / _string(f"{where} mesh", table["mesh"])
    if not mesh_path.exists():
        _fail(f"{where} mesh", f"the file {str(mesh_path)!r} does not exist")
    gmsh = _built(f"{where} mesh", read_gmsh, mesh_path)
    loads = _typed_items(name, "loads", table.get("loads", []), LOAD_KEYS,
                         {"traction": d.EdgeTraction, "displacement": d.EdgeDisplacement,
                          "point": d.PointLoad})
    supports = _typed_items(name, "supports", table.get("supports", []), SUPPORT_KEYS,
                            {"fixed": d.Support, "skew": d.SkewSupport,
                             "free_floating": d.FreeFloating})
    pins = []
    for i, item in enumerate(table.get("pins", []), start=1):
        at = f"{name}: [[problem.pins]] #{i}"
        pins.append(_built(at, d.Pin, **_keys(at, item, PIN_KEYS)))
    points = {**gmsh.points, **_keys(f"{where}.points", table.get("points", {}),
                                     table.get("points", {}))}
    from .lines import CABLE_LENGTH, KEVLAR_CABLE, STEEL_PIN
    scalars = {k: table[k] for k in ("name", "element", "E", "nu", "thickness", "penalty")
               if k in table}
    return _built(where, d.MembraneProblem, gmsh.mesh, loads=tuple(loads),
                  supports=tuple(supports), pins=tuple(pins), points=points,
                  pin_section=_section(f"{where}.pin", table.get("pin"), STEEL_PIN),
                  cable_section=_section(f"{where}.cable", table.get("cable"), KEVLAR_CABLE),
                  cable_length=table.get("cable_length", CABLE_LENGTH), **scalars)


def case_from_dict(raw: dict, path: Path | None = None, text: str | None = None) -> CaseFile:
    """A :class:`CaseFile` from the parsed TOML ``raw`` (``path``: where it was read,
    for relative file names and messages; ``text``: the file as written)."""
    name = str(path) if path is not None else "case"
    folder = path.parent if path is not None else Path(".")
    _keys(name, raw, TABLES)
    if "problem" not in raw:
        _fail(name, "no [problem] table: give builtin = ... or mesh = ...")
    table = raw["problem"]
    where = f"{name}: [problem]"
    problem = (_builtin(where, table) if isinstance(table, dict) and "builtin" in table
               else _description(name, table, folder))
    analysis = _keys(f"{name}: [analysis]", raw.get("analysis", {}), ("stage",))
    stage = _string(f"{name}: [analysis] stage", analysis.get("stage", "global"), STAGES)
    stepping = _keys(f"{name}: [global]", raw.get("global", {}), STEPPING)
    for key, value in stepping.items():
        at = f"{name}: [global] {key}"
        if STEPPING[key].startswith("an integer"):
            _integer(at, value, 1)
        else:
            _number(at, value, positive=True)
    from .globallocal import LocalOptions
    local_table = _keys(f"{name}: [local]", raw.get("local", {}), local_keys())
    local = _built(f"{name}: [local]", LocalOptions, **local_table)
    conventional = _keys(f"{name}: [conventional]", raw.get("conventional", {}), CONVENTIONAL)
    if "density" in conventional:
        _integer(f"{name}: [conventional] density", conventional["density"], 1)
    if "seed" in conventional:
        _integer(f"{name}: [conventional] seed", conventional["seed"], 0)
    if "imperfection" in conventional:
        _number(f"{name}: [conventional] imperfection", conventional["imperfection"], True)
    if "distribution" in conventional:
        _string(f"{name}: [conventional] distribution", conventional["distribution"],
                ("uniform", "gaussian"))
    solver = {"linear": "auto", "resume": False,
              **_keys(f"{name}: [solver]", raw.get("solver", {}), SOLVER)}
    _string(f"{name}: [solver] linear", solver["linear"], ("auto", "pardiso", "scipy"))
    _boolean(f"{name}: [solver] resume", solver["resume"])
    if "checkpoint" in solver:
        _string(f"{name}: [solver] checkpoint", solver["checkpoint"])
    output = {"folder": "skwrinkle-out", "vtu": True, "figures": True,
              **_keys(f"{name}: [output]", raw.get("output", {}), OUTPUT)}
    _string(f"{name}: [output] folder", output["folder"])
    _boolean(f"{name}: [output] vtu", output["vtu"])
    _boolean(f"{name}: [output] figures", output["figures"])
    if stage == "local" and table.get("element") == "P2" and local.coupling != "one-way":
        _fail(f"{name}: [local] coupling", f"{local.coupling!r} is not allowed with element "
              "'P2': the two-way models tie Gamma to the membrane's vertex dofs; use element "
              "'P1' or coupling 'one-way'")
    if table.get("builtin") == "corner":
        for key, value in stepping.items():
            if value != CORNER_STEPPING.get(key):
                _fail(f"{name}: [global] {key}", f"{value!r} is not allowed with stage = "
                      f"{stage!r}: the corner square runs as `skwrinkle {stage}` runs it, its "
                      f"global membrane stepped with solve_global's defaults {CORNER_STEPPING}")
    if "checkpoint" in solver and stage == "global" or solver["resume"] and "checkpoint" not in solver:
        _fail(f"{name}: [solver] " + ("checkpoint" if "checkpoint" in solver else "resume"),
              "a checkpoint (and resume = true from it) is for the shell solves of the local "
              "and conventional stages; resume = true needs checkpoint = FILE")
    return CaseFile(path, problem, stage, dict(stepping), local, dict(conventional), solver,
                    output, raw, text)


def _toml():
    """Python's ``tomllib`` (3.11+), else the ``tomli`` package it came from."""
    try:
        import tomllib
    except ModuleNotFoundError:             # Python 3.10
        try:
            import tomli as tomllib
        except ModuleNotFoundError:
            raise ImportError("case files need Python >= 3.11 (tomllib) or, on 3.10, the "
                              "tomli package (pip install tomli)") from None
    return tomllib


def read_case(path) -> CaseFile:
    """Read and check the case file ``path`` (TOML)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"case file {str(path)!r} does not exist")
    tomllib = _toml()
    text = path.read_text()
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise CaseFileError(f"{path}: not valid TOML: {error}") from None
    return case_from_dict(raw, path, text)


def varied(case: CaseFile, key: str, value) -> CaseFile:
    """``case`` with one parameter changed: a problem parameter by its name
    (``thickness``, ``T2``: of the builtin's ``[problem.parameters]`` or of the
    description), or any key as ``table.key`` (``local.density``, ``global.rtol``)."""
    raw = copy.deepcopy(case.raw)
    if "." in key:
        table, name = key.split(".", 1)
        if table not in TABLES or table == "problem":
            _fail(f"--vary {key}", f"table {table!r} is not allowed: one of "
                  f"{[t for t in TABLES if t != 'problem']}, or a problem parameter without a table")
        raw.setdefault(table, {})[name] = value
    elif "builtin" in raw["problem"]:
        raw["problem"].setdefault("parameters", {})[key] = value
    else:
        if key not in ("E", "nu", "thickness", "penalty", "element", "cable_length"):
            _fail(f"--vary {key}", "a described problem varies E, nu, thickness, penalty, "
                  "element or cable_length (or table.key)")
        raw["problem"][key] = value
    return case_from_dict(raw, case.path)


def parse_variations(texts) -> dict:
    """``--vary`` options as key -> values: ``["thickness=0.01,0.005", "local.lbc=LBC1,LBC3"]``
    gives ``{"thickness": [0.01, 0.005], "local.lbc": ["LBC1", "LBC3"]}`` (each value a TOML
    number, boolean or string, bare words taken as strings)."""
    tomllib = _toml()
    variations = {}
    for text in texts:
        key, sep, values = str(text).partition("=")
        key = key.strip()
        if not sep or not key or not values.strip():
            _fail(f"--vary {text}", "is not allowed: give KEY=V1,V2,... (e.g. thickness=0.01,0.005)")
        if key in variations:
            _fail(f"--vary {text}", f"{key!r} is varied twice: give its values once")
        parsed = []
        for value in values.split(","):
            value = value.strip()
            try:
                parsed.append(tomllib.loads(f"v = {value}")["v"])
            except tomllib.TOMLDecodeError:
                parsed.append(value)
        variations[key] = parsed
    return variations


def sweep_cases(case: CaseFile, variations: dict) -> list:
    """Every combination of ``variations`` (key -> list of values, see :func:`varied`),
    as a list of (changes, CaseFile), in the order of the keys (last varies fastest)."""
    keys = list(variations)
    out = []
    for values in itertools.product(*(variations[k] for k in keys)):
        changed = case
        for key, value in zip(keys, values):
            try:
                changed = varied(changed, key, value)
            except CaseFileError as error:
                if str(error).startswith("--vary"):
                    raise
                raise CaseFileError(f"--vary {key}={value}: {error}") from None
        out.append((dict(zip(keys, values)), changed))
    return out


def run_case(case: CaseFile, out: Path, progress=None) -> dict:
    """Run ``case`` into the folder ``out`` (which the caller has prepared, as the CLI's
    ``plan`` does) and return its summary. The corner square runs through the CLI's own
    :func:`~skwrinkle.cli.run_global`, :func:`~skwrinkle.cli.run_local` and
    :func:`~skwrinkle.cli.run_conventional` with the same arguments as ``skwrinkle demo``,
    ``local`` and ``conventional``; every other problem as its description
    (:func:`~skwrinkle.cli.run_description_global`, then the same
    :func:`~skwrinkle.cli.run_local` or :func:`~skwrinkle.cli.run_local_regions` for the
    local stage, and :func:`~skwrinkle.cli.run_conventional` along :func:`section_of`),
    writing ``wrinkle_map.png``, ``global.vtu``, the shells' files and ``summary.json``."""
    import time

    from . import cli
    from .problems.corner import CornerMembrane

    out = Path(out)
    t0 = time.perf_counter()
    solver = case.solver["linear"]
    checkpoint = _checkpoint(case)
    problem = case.problem
    if case.stage == "local":
        corner = isinstance(problem, CornerMembrane)
        described = problem if corner else case.description()
        stepping = None if corner else case.stepping
        if cli.several_regions(case.local):
            summary = cli.run_local_regions(described, case.local, out, progress, solver,
                                            stepping, checkpoints=checkpoint,
                                            resume=case.solver["resume"])
        else:
            summary = cli.run_local(described, case.local, out, progress, solver, checkpoint,
                                    case.solver["resume"], stepping)
        return _recorded(out, summary, case)
    if case.stage == "conventional":
        c = conventional_settings(case)
        corner = isinstance(problem, CornerMembrane)
        described = problem if corner else case.description()
        summary = cli.run_conventional(described, c["density"], out, progress, solver,
                                       c["imperfection"], c["seed"], c["distribution"],
                                       checkpoint=checkpoint, resume=case.solver["resume"],
                                       line=None if corner else section_of(case, described))
        return _recorded(out, summary, case)
    if isinstance(problem, CornerMembrane):
        result, written = cli.run_global(problem, out, progress)
    else:
        result, written = cli.run_description_global(case.description(), out, progress, solver,
                                                     case.stepping, case.output["figures"],
                                                     case.output["vtu"])
    summary = dict(result.summary(), case_file=case_metadata(case),
                   max_principal_stress_MPa=float(result.membrane.principal_stress[0].max()))
    cli._finish(out, summary, written, t0)
    return summary


def section_of(case: CaseFile, problem):
    """The line a described conventional model measures along: ``[local] section``, else
    the section of the wrinkled region ``[local] region`` (default the largest) of the
    description's global analysis (:func:`~skwrinkle.globallocal.region.wrinkled_regions`)."""
    from .globallocal import local_region
    from .postprocess import Line
    from .problems.description_model import solve_description
    if case.local.section is not None:
        return Line(*case.local.section)
    result = solve_description(problem, **case.stepping)
    return local_region(result, case.local).aa_line()


def conventional_settings(case: CaseFile) -> dict:
    """The ``[conventional]`` table with the defaults of ``skwrinkle conventional``."""
    return {"density": 1, "imperfection": 1e-4, "seed": 0, "distribution": "uniform",
            **case.conventional}


def case_metadata(case: CaseFile) -> dict:
    """What a summary records of the case it ran: the file (absolute path), its text as
    written, the stage and the version of skwrinkle that read it."""
    from . import __version__
    return {"path": None if case.path is None else str(Path(case.path).resolve()),
            "text": case.text, "stage": case.stage, "skwrinkle": __version__}


def _recorded(out: Path, summary: dict, case: CaseFile) -> dict:
    """summary.json of a run of the CLI's own functions written again (atomically) with
    :func:`case_metadata` under ``case_file``."""
    import json

    from . import io
    written = json.loads((out / "summary.json").read_text())
    io.save_json(out / "summary.json", dict(written, case_file=case_metadata(case)))
    return dict(summary, case_file=case_metadata(case))


def check_case_size(case: CaseFile, force: bool = False) -> None:
    """Refuse a case whose direct solve would need more memory than this machine has
    (unless ``force``), as the commands refuse their ``--density``
    (:func:`skwrinkle.preflight.check_size`), naming the case file's key."""
    from .preflight import (BYTES_PER_UNKNOWN, UNKNOWNS_PER_VERTEX, check_size,
                            local_area_fraction, physical_memory)
    from .problems.corner import CornerMembrane

    name = str(case.path) if case.path is not None else "case"
    problem = case.problem
    if not isinstance(problem, CornerMembrane):
        mesh = case.description().mesh
        density = {"global": 1, "local": case.local.density,
                   "conventional": conventional_settings(case)["density"]}[case.stage]
        unknowns = UNKNOWNS_PER_VERTEX[case.stage] * mesh.nvertices * density**2
        needed = BYTES_PER_UNKNOWN * unknowns
        memory = physical_memory() or 64 * 2**30
        if needed > memory and not force:
            _fail(f"{name}: [problem]", f"the {case.stage} model would have up to {unknowns} "
                  f"unknowns ({mesh.nelements} elements of the mesh, density {density}), and "
                  f"its direct solve roughly {needed / 2**30:.3g} GiB of memory, more than this "
                  f"machine's {memory / 2**30:.3g} GiB: give a coarser mesh or density (or "
                  "--force to try anyway)")
        return
    kind, key, density, fraction = {
        "global": ("global", "[problem.parameters] density", problem.density, 1.0),
        "local": ("local", "[local] density", case.local.density,
                  local_area_fraction(problem, case.local)),
        "conventional": ("conventional", "[conventional] density",
                         conventional_settings(case)["density"], 1.0)}[case.stage]
    try:
        check_size(problem, kind, density, fraction, force)
    except ValueError as error:
        text = str(error).replace(f"--density {density}: ", "").replace("--density", key)
        _fail(f"{name}: {key} = {density}", text.replace("(or --force", "(or skwrinkle run "
                                                           "--force"))


def _checkpoint(case: CaseFile):
    """The case's checkpoint file (relative to the case file) or None."""
    if "checkpoint" not in case.solver:
        return None
    folder = case.path.parent if case.path is not None else Path(".")
    return folder / case.solver["checkpoint"]


def plan_run(path, out=None, progress=None, force: bool = False, stage: str | None = None):
    """``skwrinkle run CASE.toml``: the case read and every key checked, its size, its
    output folder (``out``, else ``[output] folder``, relative to the current folder) and
    its checkpoint checked, before any solve or any folder is touched. ``stage`` runs
    that stage in place of ``[analysis] stage`` (``skwrinkle run --stage``).

    Returns
    -------
    (Path, callable)
        The output folder and a function of no arguments that runs the case into it
        (the caller makes the folder hold one run: :func:`skwrinkle.io.one_run`).
    """
    from . import cli
    from .preflight import checked_out, checkpoint_plan
    from .problems.corner import CornerMembrane

    try:
        case = read_case(path)
    except FileNotFoundError as error:
        raise CaseFileError(f"CASE.toml {error}") from None
    if stage is not None and stage != case.stage:
        text = case.text
        case = varied(case, "analysis.stage", stage)
        case = CaseFile(**{**vars(case), "text": text})
    check_case_size(case, force)
    if out is None:
        try:
            out = checked_out(Path(case.output["folder"]))
        except ValueError as error:
            raise CaseFileError(f"{path}: [output] folder: {str(error)[len('--out '):]}") from None
    out = checked_out(out)
    checkpoint = _checkpoint(case)
    if checkpoint is not None and case.stage == "local" and cli.several_regions(case.local):
        from .globallocal.every_region import check_region_checkpoints
        try:
            check_region_checkpoints(checkpoint, case.solver["resume"])
        except ValueError as error:
            raise CaseFileError(f"{path}: [solver] checkpoint: {error}") from None
    elif checkpoint is not None:
        problem = case.problem if isinstance(case.problem, CornerMembrane) \
            else case.description()
        if case.stage == "local":
            metadata = cli.local_metadata(problem, case.local)
        else:
            c = conventional_settings(case)
            metadata = cli.conventional_metadata(problem, c["density"], c["imperfection"],
                                                 c["seed"], c["distribution"])
        try:
            checkpoint_plan(checkpoint, case.solver["resume"], metadata)
        except ValueError as error:
            text = str(error).replace("--checkpoint ", "").replace("--resume", "resume = true")
            raise CaseFileError(f"{path}: [solver] checkpoint: {text}") from None
    return out, lambda: run_case(case, out, progress)
