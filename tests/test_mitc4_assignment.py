"""Assignment 7 (shear locking): the model solution passes, wrong answers fail, and the
checker does not give the constraint counts away."""
import copy
import importlib
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1] / "tutorials"
sys.path[:0] = [str(ROOT / "assignments"), str(ROOT / "solutions")]
check = importlib.import_module("check")


@pytest.fixture(scope="module")
def answer_7():
    return importlib.import_module("s7_shear_locking").answer(small=True)


def failures(report):
    assert not report.passed
    return " ".join(report.problems)


def test_7_model_solution_passes(answer_7):
    report = check.check(7, answer_7)
    assert report.passed, str(report)


def test_7_swapped_elements_and_a_claimed_exponent_fail(answer_7):
    swapped = dict(answer_7, w_full=answer_7["w_mitc4"], w_mitc4=answer_7["w_full"])
    text = failures(check.check_7(swapped))
    assert "does not lock" in text and "not what that element gives" in text
    text = failures(check.check_7(dict(answer_7, locking_exponent=-1.0)))
    assert "slope of log w_full" in text


def test_7_a_soft_simple_support_fails(answer_7):
    soft = copy.deepcopy(answer_7)
    soft["w_mitc4"] = [1.02 * w for w in soft["w_mitc4"]]
    assert "hard simple support" in failures(check.check_7(soft))


def test_7_wrong_counts_get_a_hint_not_the_number(answer_7):
    wrong = dict(answer_7, constraints_per_element_full=4, constraints_per_element_mitc4=4)
    report = check.check_7(wrong)
    text = failures(report)
    assert "Gauss point" in text and "tying points" in text
    assert not any(c.isdigit() for c in text.lower().replace("2 x 2", "").replace("mitc4", ""))


def test_7_bad_meshes_and_thicknesses_are_refused(answer_7):
    assert "even number" in failures(check.check_7(dict(answer_7, cells=7)))
    short = dict(answer_7, a_over_t=answer_7["a_over_t"][:3] + [500.0])
    assert "reach at least 1e4" in failures(check.check_7(short))
