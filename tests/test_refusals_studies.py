"""Bad input of the studies API (cases, studies, caches): one clear error naming the
parameter, raised before anything is solved. The rows are the README's table."""
import tempfile
from pathlib import Path

import pytest

from refusals import Refusal
from skwrinkle.globallocal import LocalOptions
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.studies import (Case, InlineExecutor, cache_entries, clear_cache, load_cached,
                               load_level_study, mesh_convergence, pairs, run_case, run_study,
                               stabilisation_for)

_FOLDER = tempfile.TemporaryDirectory(prefix="skwrinkle-refusals-")   # removed at exit
SMALL = Case(CornerMembrane.small(thickness=0.05), LocalOptions(density=1, size=30.0))


def a_file() -> Path:
    """A file where a folder is expected."""
    path = Path(_FOLDER.name) / "a_file"
    path.write_text("not a folder")
    return path


def a_folder() -> Path:
    return Path(_FOLDER.name)


STUDIES = "Studies and cache"
REFUSALS = [
    Refusal(STUDIES, "Case(problem=...) not a CornerMembrane", lambda: Case("membrane"),
            TypeError, r"Case problem = 'membrane' is not allowed: a CornerMembrane"),
    Refusal(STUDIES, "Case(options=...) not a LocalOptions", lambda: Case(options={"density": 5}),
            TypeError, r"Case options = .* is not allowed: a LocalOptions"),
    Refusal(STUDIES, "Case(stabilisation=...) not a Stabilisation",
            lambda: Case(stabilisation="line_search=true"), TypeError,
            r"Case stabilisation = .* is not allowed: a Stabilisation or None"),
    Refusal(STUDIES, "Case(solver=...) an unknown linear solver", lambda: Case(solver="mumps"),
            ValueError, r"Case solver = 'mumps' is not known: a LinearSolver or one of"),
    Refusal(STUDIES, "run_study given one Case instead of a list",
            lambda: run_study(SMALL, a_folder(), progress=None), TypeError,
            r"cases = .* is not allowed: an iterable of Case \(one case: \[case\]\)"),
    Refusal(STUDIES, "run_study cases holding something else than a Case",
            lambda: run_study([SMALL, 3], a_folder(), progress=None), TypeError,
            r"cases\[1\] = 3 is not allowed: a Case"),
    Refusal(STUDIES, "run_study executor not a concurrent.futures.Executor",
            lambda: run_study([SMALL], a_folder(), executor="processes"), TypeError,
            r"executor = 'processes' is not allowed: a concurrent.futures.Executor instance"),
    Refusal(STUDIES, "run_study executor the class InlineExecutor, not an instance",
            lambda: run_study([SMALL], a_folder(), executor=InlineExecutor), TypeError,
            r"executor = .* is not allowed: a concurrent.futures.Executor instance"),
    Refusal(STUDIES, "run_study progress not a function",
            lambda: run_study([SMALL], a_folder(), progress="yes"), TypeError,
            r"progress = 'yes' is not allowed: a function or None"),
    Refusal(STUDIES, "run_study cache folder that is a file",
            lambda: run_study([SMALL], a_file(), InlineExecutor(), progress=None), ValueError,
            r"cache = '.*a_file' is a file, not a folder"),
    Refusal(STUDIES, "run_case cache folder that cannot be created (inside a file)",
            lambda: run_case(SMALL, a_file() / "cache"), ValueError,
            r"cache = '.*a_file/cache': cannot create the folder"),
    Refusal(STUDIES, "run_case given something else than a Case",
            lambda: run_case("LM5", a_folder()), TypeError, r"case = 'LM5' is not allowed: a Case"),
    Refusal(STUDIES, "load_cached cache not a path", lambda: load_cached(SMALL, 3), TypeError,
            r"cache = 3 is not allowed: the path of a folder"),
    Refusal(STUDIES, "mesh_convergence mesh LM0 (outside LM1 to LM9)",
            lambda: mesh_convergence(meshes=[0, 1]), ValueError,
            r"meshes = \[0, 1\] is not allowed: local meshes LM1 to LM9"),
    Refusal(STUDIES, "mesh_convergence mesh LM10", lambda: mesh_convergence(meshes=[10]),
            ValueError, r"meshes = \[10\] is not allowed"),
    Refusal(STUDIES, "load_level_study loads that are not (T1, T2) pairs",
            lambda: load_level_study([(22.5,)]), ValueError,
            r"loads = .* is not allowed: \(T1, T2\) pairs in N"),
    Refusal(STUDIES, "stabilisation_for items one string instead of a list",
            lambda: stabilisation_for("line_search=true", 10.0), TypeError,
            r"items = 'line_search=true' is not allowed: a list of NAME=VALUE strings"),
    Refusal(STUDIES, "pairs.case_settings density 2.5 (was cut to 2)",
            lambda: pairs.case_settings("local", 2.5, pairs.paper_problem()), ValueError,
            r"density = 2.5 is not allowed: a positive integer"),
    Refusal(STUDIES, "pairs.case_settings problem not a CornerMembrane",
            lambda: pairs.case_settings("local", 2, "GM1"), TypeError,
            r"problem = 'GM1' is not allowed: a CornerMembrane"),
    Refusal(STUDIES, "pairs.case_settings stabilisation not a Stabilisation",
            lambda: pairs.case_settings("local", 2, pairs.paper_problem(), stabilisation="x"),
            TypeError, r"stabilisation = 'x' is not allowed: a Stabilisation or None"),
    Refusal(STUDIES, "pairs.case_settings unknown LBC (was found after the global solve)",
            lambda: pairs.case_settings("local", 2, pairs.paper_problem(), lbc="LBC9"),
            ValueError, r"lbc = 'LBC9' is not known"),
    Refusal(STUDIES, "pairs.case_settings region_size <= 0",
            lambda: pairs.case_settings("local", 2, pairs.paper_problem(), region_size=-1.0),
            ValueError, r"region_size = -1.0 is not allowed: a length in mm, > 0"),
    Refusal(STUDIES, "pairs.cached_case cache folder that is a file",
            lambda: pairs.cached_case(pairs.case_settings("local", 1, pairs.paper_problem()),
                                      a_file()), ValueError, r"cache = '.*a_file' is a file"),
    Refusal(STUDIES, "cache_entries of a file", lambda: cache_entries(a_file()), ValueError,
            r"cache = '.*a_file' is a file, not a folder"),
    Refusal(STUDIES, "cache_entries of a folder that does not exist",
            lambda: cache_entries(a_folder() / "missing"), ValueError,
            r"cache = '.*missing': the folder does not exist"),
    Refusal(STUDIES, "clear_cache stale_only not True or False",
            lambda: clear_cache(a_folder(), stale_only="no"), TypeError,
            r"stale_only = 'no' is not allowed: True or False"),
]


@pytest.mark.parametrize("refusal", REFUSALS, ids=[r.what for r in REFUSALS])
def test_bad_input_is_refused_in_one_line(refusal):
    with pytest.raises(refusal.error, match=refusal.match) as caught:
        refusal.call()
    assert "\n" not in str(caught.value)
