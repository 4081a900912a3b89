"""skwrinkle: global/local analysis of partly wrinkled thin membranes on scikit-fem.

Data flows one way: a global wrinkling-membrane model (:mod:`skwrinkle.membrane`) finds the
taut, wrinkled and slack regions; local shell models (:mod:`skwrinkle.shell`) of the
wrinkled regions, driven by the global boundary displacements, resolve the wrinkles.
Units: mm, N, MPa throughout.
"""
__version__ = "0.2.0"

#: the main entry points, importable from ``skwrinkle`` itself: name -> its module. They
#: are imported at first use (the module's ``__getattr__``), so ``import skwrinkle`` stays cheap.
ENTRY_POINTS = {
    "CornerMembrane": "skwrinkle.problems.corner",
    "global_model": "skwrinkle.problems.corner",
    "solve_global": "skwrinkle.problems.corner",
    "LocalOptions": "skwrinkle.globallocal",
    "local_model": "skwrinkle.globallocal",
    "solve_local": "skwrinkle.globallocal",
    "conventional_model": "skwrinkle.globallocal",
    "solve_conventional": "skwrinkle.globallocal",
    "global_local": "skwrinkle.globallocal",
    "membrane_model": "skwrinkle.membrane",
    "shell_model": "skwrinkle.shell",
    "linear_buckling": "skwrinkle.shell",
    "load_stepping": "skwrinkle.solvers",
    "newton": "skwrinkle.solvers",
    "Stabilisation": "skwrinkle.solvers",
    "Case": "skwrinkle.studies",
    "run_study": "skwrinkle.studies",
}

__all__ = ["__version__", *ENTRY_POINTS]


def __getattr__(name):
    """Import an entry point of :data:`ENTRY_POINTS` from its module at first use."""
    if name in ENTRY_POINTS:
        import importlib

        value = getattr(importlib.import_module(ENTRY_POINTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'skwrinkle' has no attribute {name!r}")


def __dir__():
    return sorted({*globals(), *ENTRY_POINTS})
