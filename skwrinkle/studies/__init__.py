"""Parameter studies of the global/local analysis, run over a ``concurrent.futures``
executor and cached on disk. Read the modules in this order:

- :mod:`~skwrinkle.studies.cache`: solved results on disk, one ``.npz`` each (a JSON
  document beside arrays), named by a hash of what they depend on, the code that
  computes them included (:func:`code_hash`); :func:`cache_entries` lists a cache
  folder and :func:`clear_cache` removes what this code would not read back;
- :mod:`~skwrinkle.studies.cases`: a global/local :class:`Case`, its cached result,
  and the paper's studies: mesh convergence, thickness, boundary conditions, load level;
- :mod:`~skwrinkle.studies.run`: :func:`run_case` (with its fallbacks) and
  :func:`run_study` over any ``concurrent.futures`` executor (every case run, failures
  collected, a case lost to a dead worker process solved again);
- :mod:`~skwrinkle.studies.pairs`: global/local against conventional at equal mesh
  density (paper §IV.A), the pair LMd / CMd solved, cached and compared;
- :mod:`~skwrinkle.studies.sweep`: ``skwrinkle sweep``, the cases of a case file's
  variations run over the same executors and cache, and their table.
"""
from .cache import Cache, CacheEntry, cache_entries, clear_cache, code_hash
from .cases import (DEFAULT_CACHE, Case, CaseResult, boundary_condition_study, cache_file,
                    cache_name, coupling_study, load_cached, load_level_study, mesh_convergence, plot_convergence,
                    plot_profiles, thickness_study)
from .run import (FALLBACK_DAMPING, CaseFailure, InlineExecutor, StudyError, StudyResults,
                  run_case, run_study, stabilisation_for)
from .sweep import SweepCase, SweepResult, run_sweep, sweep_of

__all__ = ["Cache", "CacheEntry", "CaseFailure", "DEFAULT_CACHE", "FALLBACK_DAMPING", "Case",
           "CaseResult", "InlineExecutor", "StudyError", "StudyResults",
           "boundary_condition_study", "cache_entries", "cache_file", "cache_name",
           "clear_cache", "code_hash", "coupling_study", "load_cached", "load_level_study", "mesh_convergence",
           "plot_convergence", "plot_profiles", "run_case", "run_study", "stabilisation_for",
           "thickness_study", "SweepCase", "SweepResult", "run_sweep", "sweep_of"]
