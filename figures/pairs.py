"""What the scripts of Figs. 4-5 and their follow-ups share: the cache of the LMd / CMd
pairs that ``fig04_05_global_local_vs_conventional.py`` solves (the cases themselves,
their keys and their comparison are :mod:`skwrinkle.studies.pairs`).

The scripts run as ``python figures/<script>.py``, so this folder is on ``sys.path``
and they ``import pairs``.
"""
from __future__ import annotations

from pathlib import Path

from skwrinkle.solvers import Stabilisation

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


def add_follow_up_options(parser):
    """The options every follow-up of Figs. 4-5 shares: the linear solver, the
    stabilisation settings its cases were solved with, their cache and the JSON folder."""
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--stabilisation", nargs="*", default=[], metavar="NAME=VALUE",
                        help="as the cached cases were solved with (part of their cache key)")
    parser.add_argument("--cache", type=Path, default=None,
                        help="the cache of fig04_05_global_local_vs_conventional.py "
                             f"(default: <out>/{CACHE_NAME}, where that script puts it)")
    parser.add_argument("--out", type=Path, default=HERE, help="folder for the JSON")


def cache_of(args) -> Path:
    """The pairs' cache folder of a follow-up: ``--cache``, else beside its ``--out``."""
    return args.out / CACHE_NAME if args.cache is None else args.cache


def stabilisation_of(args) -> tuple[Stabilisation | None, str]:
    """The ``--stabilisation`` settings (None: the defaults) and the file-name suffix
    that tells their outputs apart."""
    options = Stabilisation.from_strings(args.stabilisation) if args.stabilisation else None
    return options, "" if options is None else f"-stabilisation-{options.key()}"
