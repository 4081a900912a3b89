"""Assignment 8 (two-way coupling): the model solution passes its checker, wrong answers
fail with a reason, and no message gives the reference numbers away."""
import copy

import pytest
from test_assignments import SOLUTIONS, _load, check


@pytest.fixture(scope="module")
def answer_8():
    return _load(SOLUTIONS / "s8_two_way_coupling.py", "skwrinkle_solution_8").answer(small=True)


def failures(answer) -> str:
    report = check.check(8, answer)
    assert not report.passed, f"a wrong answer passed:\n{report}"
    return "\n".join(report.problems)


def test_the_model_solution_passes(answer_8):
    report = check.check(8, answer_8)
    assert report.passed, str(report)
    assert answer_8["iterations"] > 2 and answer_8["mixed_residual"] < 1e-6


@pytest.mark.parametrize("change, fragment", [
    (lambda a: a.update(iterations=a["iterations"] + 1), "number of entries"),
    (lambda a: a.update(tolerance=1e-3), "at most 1e-6"),
    (lambda a: a["mismatch_history"].__setitem__(-1, 1e-2), "did not converge"),
    (lambda a: a["mismatch_history"].__setitem__(0, 1e-12), "already below the tolerance"),
    (lambda a: a.update(ratio_per_iteration=0.5 * a["ratio_per_iteration"]), "fitted"),
    (lambda a: a.update(gamma_shift_um=a["gamma_shift_um"] * 1e-3), "reference run"),
    (lambda a: a.update(gamma_shift_um=0.0), "must be > 0"),
    (lambda a: a.update(mixed_residual=0.3), "mixed_residual"),
    (lambda a: a.pop("two_way_max_abs_w_AA_um"), "has no 'two_way_max_abs_w_AA_um'"),
])
def test_wrong_answers_fail_without_giving_the_answer_away(answer_8, change, fragment):
    wrong = copy.deepcopy(answer_8)
    change(wrong)
    text = failures(wrong)
    assert fragment in text, text
    reference = check.REFERENCE_TWO_WAY["gamma_shift_um"]
    for value in (reference, answer_8["gamma_shift_um"], answer_8["ratio_per_iteration"]):
        for digits in (2, 3, 4):
            assert f"{value:.{digits}g}" not in text, text
