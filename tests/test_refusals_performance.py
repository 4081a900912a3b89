"""Bad input to the fast paths (the inertia-only stability verdict, the compiled
kernels' switch, tangents declared symmetric): one clear error each, naming the
parameter and what is allowed."""
import numpy as np
import pytest
import scipy.sparse as sp
from refusals import Refusal

from skwrinkle import fused
from skwrinkle.solvers import System, load_stepping, stability

CATEGORY = "Fast paths"
K = sp.identity(3, format="csr")
SYSTEM = System(3, lambda x: (K @ x, K), np.ones(3))
LOPSIDED = sp.csr_matrix(np.array([[2.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]))


def _with_switch(value):
    def call():
        with pytest.MonkeyPatch.context() as patch:
            patch.setenv("SKWRINKLE_FUSED", value)
            fused.available()
    return call


REFUSALS = [
    Refusal(CATEGORY, "stability(eigenvalues=) not True or False",
            lambda: stability(SYSTEM, np.zeros(3), eigenvalues="no"), ValueError,
            r"eigenvalues must be True or False, got 'no'"),
    Refusal(CATEGORY, "load_stepping(stability_eigenvalues=) not True or False",
            lambda: load_stepping(SYSTEM, stability_eigenvalues=None), ValueError,
            r"stability_eigenvalues must be True or False, got None"),
    Refusal(CATEGORY, "SKWRINKLE_FUSED other than 0 or 1",
            _with_switch("yes"), ValueError,
            r"SKWRINKLE_FUSED must be 0 \(the numpy kernels\) or 1"),
    Refusal(CATEGORY, "System(symmetric=) not True or False",
            lambda: System(3, lambda x: (K @ x, K), np.ones(3), symmetric="yes"), ValueError,
            r"symmetric must be True or False, got 'yes'"),
    Refusal(CATEGORY, "a System declared symmetric whose tangent is not",
            lambda: load_stepping(System(3, lambda x: (LOPSIDED @ x, LOPSIDED), np.ones(3),
                                         symmetric=True), solver="scipy"), ValueError,
            r"a matrix declared symmetric \(System.symmetric\) is not: max\|A - A\^T\| > "
            r"1e-10 max\|A\|; give System\(symmetric=False\)"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category == CATEGORY
    with pytest.raises(row.error, match=row.match):
        row.call()
