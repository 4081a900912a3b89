"""Bad input to the two-way coupling (the mixed model, the iteration, the extra Gamma
load of the global solve): one clear error each, naming the parameter and what is
allowed."""
import numpy as np
import pytest
from refusals import Refusal

from skwrinkle.globallocal import (CouplingOptions, LocalOptions, ShellLocal, iterative_coupling,
                                   local_model, mixed_model, transfer_matrix)
from skwrinkle.problems.corner import CornerMembrane, solve_global

CATEGORY = "Two-way coupling"
SMALL = CornerMembrane.small_wrinkling()
_cache = {}


def _global():
    if "global" not in _cache:
        _cache["global"] = solve_global(SMALL, max_iter=30)
    return _cache["global"]


def _local():
    if "local" not in _cache:
        _cache["local"] = local_model(_global(), LocalOptions(density=1, size=50.0))
    return _cache["local"]


REFUSALS = [
    Refusal(CATEGORY, "ShellLocal(continuation='damped')",
            lambda: ShellLocal(_local(), continuation="damped"), ValueError,
            r"continuation = 'damped' is not known: choose one of \('stabilised', 'newton'\)"),
    Refusal(CATEGORY, "CouplingOptions(tolerance=0)", lambda: CouplingOptions(tolerance=0),
            ValueError, r"tolerance = 0 is not allowed: a number > 0"),
    Refusal(CATEGORY, "CouplingOptions(tolerance=nan)",
            lambda: CouplingOptions(tolerance=float("nan")), ValueError, r"tolerance = nan"),
    Refusal(CATEGORY, "CouplingOptions(relaxation=-0.5)",
            lambda: CouplingOptions(relaxation=-0.5), ValueError, r"relaxation = -0.5"),
    Refusal(CATEGORY, "CouplingOptions(max_iterations=0)",
            lambda: CouplingOptions(max_iterations=0), ValueError,
            r"max_iterations = 0 is not allowed: an integer >= 1"),
    Refusal(CATEGORY, "CouplingOptions(max_iterations=2.5)",
            lambda: CouplingOptions(max_iterations=2.5), ValueError, r"max_iterations = 2.5"),
    Refusal(CATEGORY, "CouplingOptions(aitken='yes')", lambda: CouplingOptions(aitken="yes"),
            ValueError, r"aitken = 'yes' is not allowed: True or False"),
    Refusal(CATEGORY, "LocalOptions(coupling='two-way')",
            lambda: LocalOptions(coupling="two-way"), ValueError,
            r"coupling = 'two-way' is not known: choose one of \('one-way', 'mixed', 'iterative'\)"),
    Refusal(CATEGORY, "transfer_matrix with method='cubic'",
            lambda: transfer_matrix(_local().boundary, "cubic"), ValueError,
            r"method = 'cubic' is not known"),
    Refusal(CATEGORY, "iterative_coupling with the problem instead of its global result",
            lambda: iterative_coupling(SMALL, _local()), TypeError, r"needs a GlobalResult"),
    Refusal(CATEGORY, "iterative_coupling with options={'tolerance': 1e-6}",
            lambda: iterative_coupling(_global(), _local(), {"tolerance": 1e-6}), TypeError,
            r"options must be a CouplingOptions"),
    Refusal(CATEGORY, "mixed_model with the problem instead of its global result",
            lambda: mixed_model(SMALL), TypeError, r"mixed_model needs a GlobalResult"),
    Refusal(CATEGORY, "solve_global with a gamma_load of the wrong length",
            lambda: solve_global(SMALL, gamma_load=np.zeros(5)), ValueError,
            r"gamma_load must be \d+ finite nodal forces in N"),
    Refusal(CATEGORY, "solve_global with a NaN in gamma_load",
            lambda: solve_global(SMALL, gamma_load=np.full(_global().model.ndofs, np.nan)),
            ValueError, r"gamma_load must be \d+ finite nodal forces"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category == CATEGORY
    with pytest.raises(row.error, match=row.match):
        row.call()
