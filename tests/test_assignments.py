"""The course assignments: every model solution, run at a small size, passes its checker,
and every checker fails deliberately wrong answers (tutorials/assignments/README.md)."""
import copy
import importlib.util
import json
import re
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1] / "tutorials"
ASSIGNMENTS, SOLUTIONS = ROOT / "assignments", ROOT / "solutions"


def _load(path: Path, name: str):
    if str(ASSIGNMENTS) not in sys.path:          # the solutions import the checker as `check`
        sys.path.insert(0, str(ASSIGNMENTS))
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


check = _load(ASSIGNMENTS / "check.py", "check")


def solution(number: int):
    path = next(SOLUTIONS.glob(f"s{number}_*.py"))
    return _load(path, f"skwrinkle_solution_{number}")


def assert_fails(report, *fragments):
    assert not report.passed, f"a wrong answer passed:\n{report}"
    text = "\n".join(report.problems)
    for fragment in fragments:
        assert fragment in text, f"expected {fragment!r} in:\n{report}"


@pytest.fixture(scope="module")
def classroom_global():
    from skwrinkle.problems.corner import solve_global
    return solve_global(check.classroom_problem())


# ------------------------------------------------------------------ 1. wrinkling law

@pytest.fixture(scope="module")
def answer_1():
    return solution(1).answer(small=True)


def test_1_model_solution_passes(answer_1):
    report = check.check(1, answer_1)
    assert report.passed, str(report)


def test_1_plane_stress_modulus_in_the_wrinkled_state_fails(answer_1):
    wrong = dict(answer_1, uniaxial_sigma1_ratio=[1 / (1 - 0.3**2)] * len(answer_1["P"]),
                 uniaxial_limit=1 / (1 - 0.3**2))
    assert_fails(check.check(1, wrong), "E/(1 - nu^2)", "uniaxial_limit")


def test_1_taut_shear_and_wrong_slope_fail(answer_1):
    wrong = dict(answer_1, shear_ratio=[2 / 1.3] * len(answer_1["P"]), shear_slope=0.4)
    assert_fails(check.check(1, wrong), "taut value", "shear_slope")


def test_1_incomplete_answer_says_what_is_missing(answer_1):
    wrong = {k: v for k, v in answer_1.items() if k != "shear_ratio"}
    assert_fails(check.check(1, wrong), "'shear_ratio'")


# ------------------------------------------------------------------ 2. Lamé annulus

@pytest.fixture(scope="module")
def answer_2():
    return solution(2).answer(small=True)


def test_2_model_solution_passes(answer_2):
    report = check.check(2, answer_2)
    assert report.passed, str(report)


def test_2_no_wrinkled_zone_fails(answer_2):
    wrong = dict(answer_2, L_measured=[answer_2["R_in"]] * len(answer_2["mesh_size"]))
    assert_fails(check.check(2, wrong), "that is R_in")


def test_2_wrong_closed_form_and_onset_fail(answer_2):
    wrong = dict(answer_2, L_exact=answer_2["L_exact"] ** 2, onset_ratio=2.0)
    assert_fails(check.check(2, wrong), "L_exact", "onset_ratio")


# ------------------------------------------------------------------ 3. DKT plate

@pytest.fixture(scope="module")
def answer_3():
    return solution(3).answer(small=True)


def test_3_model_solution_passes(answer_3):
    report = check.check(3, answer_3)
    assert report.passed, str(report)


def test_3_clamped_deflection_for_a_simply_supported_plate_fails(answer_3):
    wrong = dict(answer_3, w_centre_normalised=[v * 0.00126532 / 0.00406235
                                                for v in answer_3["w_centre_normalised"]])
    assert_fails(check.check(3, wrong), "clamped plate's deflection")


def test_3_claimed_rate_must_match_the_numbers(answer_3):
    assert_fails(check.check(3, dict(answer_3, rate=1.0)), "slope of log|error|")


def _plate_answer(rate: float) -> dict:
    """An answer whose errors fall exactly as C h^rate, 0.5 % on the finest mesh."""
    h = [0.25, 0.125, 0.0625]
    reference = check.DKT_REFERENCE["simply supported"]
    w = [reference * (1 + 0.005 * (size / h[-1]) ** rate) for size in h]
    return {"support": "simply supported", "mesh_size": h, "w_centre_normalised": w,
            "rate": rate}


@pytest.mark.parametrize("rate, passes", [(1.62, True), (2.0, True), (2.38, True), (1.58, False),
                                          (2.42, False), (1.0, False), (3.0, False),
                                          (4.0, False)])
def test_3_rate_band_keeps_its_verdicts(rate, passes):
    """The band of rates the element allows (stored hashed, not as numbers) passes and
    fails what the written-out band 1.6 <= rate <= 2.4 did."""
    report = check.check(3, _plate_answer(rate))
    assert report.passed is passes, str(report)
    if not passes:
        assert_fails(report, "not the rate the DKT element converges at")


def test_3_rate_band_edges_are_those_of_the_written_out_band():
    import math
    for edge in (1.6, 2.4):
        assert check._element_rate(edge)
    assert not check._element_rate(math.nextafter(1.6, 0))
    assert not check._element_rate(math.nextafter(2.4, 3))


def test_3_checker_does_not_spell_out_the_rate():
    source = (ASSIGNMENTS / "check.py").read_text(encoding="utf-8")
    part = source[source.index("# " + "-" * 66 + " assignment 3"):
                  source.index("# " + "-" * 66 + " assignment 4")]
    for fragment in ("1.6", "2.4", "rate 2", "O(h^2)", "order 2", "<= 2", "== 2"):
        assert fragment not in part, fragment


# Assignments 4-6 solve shell models: one test each, so that under pytest-xdist every
# model solution runs once (a module fixture would run again in every worker using it).

# ------------------------------------------------------------------ 4. local region

def test_4_model_solution_passes_and_wrong_regions_fail(classroom_global):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        answer = solution(4).answer(small=True, global_result=classroom_global)
    report = check.check_4(answer, global_result=classroom_global)
    assert report.passed, str(report)

    assert_fails(check.check_4(dict(answer, corner=2), global_result=classroom_global),
                 "corner 2 has")
    for corner in (1, 3):                         # symmetric load: both are right answers
        report = check.check_4(dict(answer, corner=corner), global_result=classroom_global)
        assert report.passed, str(report)
    h = 100.0 / 36
    no_margin = dict(answer, size_mm=7 * h, lbc="LBC3", w_fixed_on="all")
    assert_fails(check.check_4(no_margin, global_result=classroom_global), "margin", "LBC1")
    assert_fails(check.check_4(dict(answer, size_mm=26.0), global_result=classroom_global),
                 "laid along the global mesh lines")


# ------------------------------------------------------------------ 5. imperfections

def test_5_model_solution_passes_and_imperfection_driven_heights_fail(classroom_global):
    answer = solution(5).answer(small=True, global_result=classroom_global)
    report = check.check(5, answer)
    assert report.passed, str(report)
    assert answer["height_depends_on_amplitude"] is False

    wrong = copy.deepcopy(answer)
    for run in wrong["runs"]:                       # w0 reported instead of w
        h = run["amplitude"] * wrong["thickness"] * 1e3
        run.update(max_abs_w_um=h, w_min_um=-h, w_max_um=h)
    wrong["height_depends_on_amplitude"] = True
    assert_fails(check.check(5, wrong), "not a wrinkle", "set by the load")
    one_seed = dict(answer, runs=[r for r in answer["runs"] if r["seed"] == 0] * 2)
    assert_fails(check.check(5, one_seed), "3 seeds")


# ------------------------------------------------------------------ 6. conventional

def test_6_model_solution_passes_and_wrong_comparisons_fail():
    answer = solution(6).answer(small=True)
    report = check.check(6, answer)                  # builds the models to count unknowns
    assert report.passed, str(report)
    entry = answer["comparisons"][0]
    assert entry["conventional"]["dofs"] > 5 * entry["local"]["dofs"]
    counts = {c["density"]: (c["local"]["dofs"], c["conventional"]["dofs"])
              for c in answer["comparisons"]}

    relative_to_local = copy.deepcopy(answer)
    e = relative_to_local["comparisons"][0]
    h_l, h_c = e["local"]["max_abs_w_AA_um"], e["conventional"]["max_abs_w_AA_um"]
    e["height_difference_percent"] = 100 * abs(h_l - h_c) / h_l
    assert_fails(check.check_6(relative_to_local, counts=counts), "divided by the local height")

    swapped = copy.deepcopy(answer)
    e = swapped["comparisons"][0]
    e["local"], e["conventional"] = e["conventional"], e["local"]
    e["dof_ratio"] = 1 / e["dof_ratio"]
    h_l, h_c = e["local"]["max_abs_w_AA_um"], e["conventional"]["max_abs_w_AA_um"]
    e["height_difference_percent"] = 100 * abs(h_l - h_c) / h_c
    assert_fails(check.check_6(swapped, counts=counts), "unknowns", "reference run")


# ------------------------------------------------------------------ the command line

def test_command_line_says_pass_and_fail(answer_1, tmp_path):
    good, bad = tmp_path / "good.json", tmp_path / "bad.json"
    good.write_text(json.dumps(answer_1))
    bad.write_text(json.dumps(dict(answer_1, taut_shear_ratio=1.0)))
    script = str(ASSIGNMENTS / "check.py")
    passed = subprocess.run([sys.executable, script, "1", str(good)], capture_output=True, text=True)
    failed = subprocess.run([sys.executable, script, "1", str(bad)], capture_output=True, text=True)
    usage = subprocess.run([sys.executable, script, "99", str(good)], capture_output=True, text=True)
    assert passed.returncode == 0 and "Assignment 1: PASS" in passed.stdout
    assert failed.returncode == 1 and "FAIL" in failed.stdout and "taut_shear_ratio" in failed.stdout
    assert usage.returncode == 2 and "not known" in usage.stderr


def test_every_assignment_has_a_task_a_solution_and_a_checker():
    tasks = sorted(ASSIGNMENTS.glob("a[0-9]_*.py"))
    assert [p.name[1] for p in tasks] == [str(n) for n in sorted(check.CHECKS)]
    readme = (ASSIGNMENTS / "README.md").read_text()
    for task in tasks:
        text = task.read_text()
        assert "format_name: percent" in text and "## Task" in text and "## Hints" in text
        assert f"check.py {task.name[1]}" in text and "NotImplementedError" in text
        assert task.name in readme
        assert list(SOLUTIONS.glob(f"s{task.name[1]}_*.py")), f"no model solution for {task.name}"


# ------------------------------------------------------------------ the student folder

#: text that only the instructor's copy may hold
FORBIDDEN = ("solutions", "s1_wrinkling_law", "def answer(", "<!-- instructor", "Model solutions",
             # the closed forms assignments 1 and 2 ask students to derive
             "(1 − Pν)/(1 − Pν²)", "(1 + P(1 − 2ν))", "1 - P * nu", "(1 - nu) ** 2",
             "(1 - nu)^2", "2 / (1 + nu)", "2/(1 + nu)", "2 * R_out**2", "2 R_out^2",
             "sqrt(T_out")


def test_export_writes_a_student_folder_without_solutions(tmp_path):
    from skwrinkle.assignments import export_assignments
    folder = tmp_path / "students"
    written = export_assignments(folder)
    names = sorted(p.name for p in folder.iterdir())
    tasks = sorted(p.name for p in ASSIGNMENTS.glob("a[0-9]_*.py"))
    assert names == sorted([*tasks, "check.py", "README.md"])
    assert sorted(p.name for p in written) == names
    assert not list(folder.rglob("s[0-9]_*")), "a model solution is in the student folder"
    for path in folder.iterdir():
        text = path.read_text(encoding="utf-8")
        for fragment in FORBIDDEN:
            assert fragment not in text, f"{fragment!r} in the exported {path.name}"
    readme = (folder / "README.md").read_text(encoding="utf-8")
    assert "## What the checkers check" in readme and "a4_local_region.py" in readme
    # the exported checker runs on its own and still judges an answer
    answer = solution(1).answer(small=True)
    (tmp_path / "a.json").write_text(json.dumps(answer))
    run = subprocess.run([sys.executable, str(folder / "check.py"), "1", str(tmp_path / "a.json")],
                         capture_output=True, text=True)
    assert run.returncode == 0 and "Assignment 1: PASS" in run.stdout, run.stderr


def test_exported_files_name_the_command_that_works_in_the_folder(tmp_path):
    """Every exported file that tells how to run the checker says ``python check.py N ...``,
    and that command, run in the folder as written, judges an answer."""
    from skwrinkle.assignments import export_assignments
    folder = tmp_path / "students"
    export_assignments(folder)
    commands = {}
    for path in folder.iterdir():
        text = path.read_text(encoding="utf-8")
        assert "tutorials/assignments" not in text, path.name
        commands[path.name] = re.findall(r"python (\S+) (\w+) (answer\S*\.json)", text)
    tasks = sorted(p.name for p in folder.glob("a[0-9]_*.py"))
    for name in [*tasks, "README.md"]:
        assert commands[name], f"{name} no longer says how to run the checker"
    assert {script for found in commands.values() for script, _, _ in found} == {"check.py"}
    number, answer_file = commands["a1_wrinkling_law.py"][0][1:]
    (folder / answer_file).write_text(json.dumps(solution(1).answer(small=True)))
    run = subprocess.run([sys.executable, "check.py", number, answer_file], cwd=folder,
                         capture_output=True, text=True)
    assert run.returncode == 0 and "Assignment 1: PASS" in run.stdout, run.stderr
    usage = subprocess.run([sys.executable, "check.py"], cwd=folder, capture_output=True,
                           text=True)
    assert usage.returncode == 2 and "usage: python check.py NUMBER" in usage.stderr


def test_export_refuses_a_folder_that_is_not_empty(tmp_path):
    from skwrinkle.assignments import export_assignments
    from skwrinkle.cli import main
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not empty"):
        export_assignments(tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]
    with pytest.raises(SystemExit) as stop:
        main(["assignments", "export", str(tmp_path)])
    assert stop.value.code == 2
    assert main(["assignments", "export", str(tmp_path / "new")]) == 0
    assert (tmp_path / "new" / "check.py").is_file()


def test_4_task_gives_the_element_size_and_both_right_corners():
    text = next(ASSIGNMENTS.glob("a4_*.py")).read_text(encoding="utf-8")
    problem = check.classroom_problem()
    assert problem.cells_per_side == 36 and problem.side == 100.0
    assert "36 elements a side" in text and "100/36 \\approx 2.778$ mm" in text
    assert "either corner 1 or corner 3 is a right answer" in text
