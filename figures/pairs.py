"""What the scripts of Figs. 4-5 and their follow-ups share: the cache of the LMd / CMd
pairs that ``fig04_05_global_local_vs_conventional.py`` solves (the cases themselves,
their keys and their comparison are :mod:`skwrinkle.studies.pairs`).

The scripts run as ``python figures/<script>.py``, so this folder is on ``sys.path``
and they ``import pairs``.
"""
from __future__ import annotations

from pathlib import Path

from skwrinkle.studies.pairs import case_name, case_settings, pair_cache, paper_problem

HERE = Path(__file__).parent
CACHE_NAME = "cache_fig04_05"
CACHE = HERE / CACHE_NAME


def solved(kind: str, density: int, stabilisation=None, cache: Path = CACHE,
           hint: str = "") -> tuple[Path, tuple[dict, dict]]:
    """(file, (numbers, arrays)) of a cached case of the paper's problem; exits with a
    message naming the script that solves it when it is not cached."""
    settings = case_settings(kind, density, paper_problem(), stabilisation=stabilisation)
    store, name = pair_cache(cache), case_name(settings)
    if name not in store:
        raise SystemExit(f"{kind} d = {density} is not cached ({store.path(name)}): run "
                         f"fig04_05_global_local_vs_conventional.py{hint} first")
    return store.path(name), store.load(name)
