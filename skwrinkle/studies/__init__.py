"""Parameter studies of the global/local analysis, run over a ``concurrent.futures``
executor and cached on disk. Read the modules in this order:

- :mod:`~skwrinkle.studies.cache`: solved results on disk, one ``.npz`` each (a JSON
  document beside arrays), named by a hash of what they depend on;
- :mod:`~skwrinkle.studies.cases`: a global/local :class:`Case`, its cached result,
  and the paper's studies: mesh convergence, thickness, boundary conditions, load level;
- :mod:`~skwrinkle.studies.run`: :func:`run_case` (with its fallbacks) and
  :func:`run_study` over any ``concurrent.futures`` executor;
- :mod:`~skwrinkle.studies.pairs`: global/local against conventional at equal mesh
  density (paper §IV.A), the pair LMd / CMd solved, cached and compared.
"""
from .cache import Cache
from .cases import (DEFAULT_CACHE, Case, CaseResult, boundary_condition_study, cache_file,
                    cache_name, load_cached, load_level_study, mesh_convergence, plot_convergence,
                    plot_profiles, thickness_study)
from .run import FALLBACK_DAMPING, InlineExecutor, run_case, run_study, stabilisation_for

__all__ = ["Cache", "DEFAULT_CACHE", "FALLBACK_DAMPING", "Case", "CaseResult", "InlineExecutor",
           "boundary_condition_study", "cache_file", "cache_name", "load_cached", "load_level_study",
           "mesh_convergence", "plot_convergence", "plot_profiles", "run_case", "run_study",
           "stabilisation_for", "thickness_study"]
