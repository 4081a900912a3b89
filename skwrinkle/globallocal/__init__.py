r"""The global/local procedure of Woo & Jenkins (paper §II, §IV; DESIGN.md §1, §4.5-4.6),
one module per step, in the order they run:

1. Global analysis: the wrinkling membrane with its pins and cables finds the wrinkled
   regions (:func:`skwrinkle.problems.description_model.solve_description` for any
   membrane, :func:`skwrinkle.problems.corner.solve_global` for the paper's square). Every model of the
   procedure is a 2-D field with pins and cables on one dof vector
   (:mod:`~skwrinkle.globallocal.pinned`).
2. :mod:`~skwrinkle.globallocal.region`: where the local model goes, every wrinkled
   region of the global map grown along the global mesh lines, with a section across its
   wrinkles (or any polygon; on the paper's square, a patch round a wrinkled corner).
3. :mod:`~skwrinkle.globallocal.boundary`: the refined local mesh, its interior boundary
   :math:`\Gamma` split into taut :math:`\Gamma_T` and wrinkled :math:`\Gamma_W`, u, v on
   :math:`\Gamma` by a cubic spline of the global nodal displacements, w by LBC1/2/3.
4. :mod:`~skwrinkle.globallocal.local`: the local shell with the pins, cables, supports
   and loads of the description on the edges it holds (:mod:`~skwrinkle.globallocal.named`),
   seeded with a random imperfection and solved with the stabilised solver; the wrinkles
   along AA' and over the region.
5. Two-way (beyond the paper): :mod:`~skwrinkle.globallocal.mixed`, the shell inside the
   region and the membrane outside on one system, the exact reference, and
   :mod:`~skwrinkle.globallocal.coupling`, the non-intrusive iteration that converges to
   it, the local model's Gamma forces fed back to the global membrane.
6. Post-processing (:mod:`skwrinkle.postprocess`) and the reference,
   :mod:`~skwrinkle.globallocal.conventional`: CMk, the whole membrane as a shell, with
   the same solver and imperfection statistics.
"""
from ..postprocess import EDGE_BAND
from .boundary import (LBCS, TRANSFERS, LocalBoundary, boundary_displacements, local_boundary,
                       transfer_matrix, w_supports)
from .coupling import (CouplingError, CouplingOptions, CouplingResult, CouplingStep,
                       MembraneLocal, ShellLocal, iterative_coupling, print_coupling_progress)
from .conventional import ConventionalModel, conventional_model, solve_conventional
from .local import (GlobalLocalResult, LocalModel, LocalOptions, ShellParts, ShellResult,
                    global_local, imperfect_shell, local_model, local_region, shell_with_pins, solve_local, solve_shell, with_gamma_displacements)
from .mixed import MixedModel, MixedResult, mixed_model, solve_mixed
from .pinned import (PinAndCable, PinnedField, PinnedLine, line_counts, outward_normal,
                     pins_and_cables, slightly_taut)
from .named import edge_and_point_loads, held_edges, pins_on
from .region import LocalRegion, region_from_polygon, wrinkle_section, wrinkled_regions

__all__ = ["EDGE_BAND", "LBCS", "TRANSFERS", "LocalBoundary", "boundary_displacements",
           "local_boundary", "transfer_matrix", "w_supports", "ConventionalModel", "conventional_model",
           "solve_conventional", "GlobalLocalResult", "LocalModel", "LocalOptions", "ShellParts",
           "ShellResult", "global_local", "imperfect_shell", "local_model", "shell_with_lines",
           "solve_local", "solve_shell", "with_gamma_displacements", "PinnedLine", "PinAndCable",
           "PinnedField", "line_counts", "outward_normal", "pins_and_cables", "slightly_taut",
           "LocalRegion", "corner_patch", "region_from_polygon", "region_from_wrinkles",
           "CouplingError", "CouplingOptions", "CouplingResult", "CouplingStep", "MembraneLocal",
           "ShellLocal", "iterative_coupling", "print_coupling_progress", "MixedModel",
           "MixedResult", "mixed_model", "solve_mixed", "local_region", "shell_with_pins",
           "edge_and_point_loads", "held_edges", "pins_on", "wrinkle_section", "wrinkled_regions"]


def __getattr__(name):
    """The paper's square's patches (:mod:`skwrinkle.problems.corner_region`) and pinned
    shell (:func:`skwrinkle.problems.corner.shell_with_lines`), and
    :class:`~skwrinkle.globallocal.pinned.PinnedLine` by their old names."""
    if name == "Corner":
        return PinnedLine
    if name in ("region_from_wrinkles", "corner_patch"):
        from ..problems import corner_region
        return getattr(corner_region, name)
    if name == "shell_with_lines":
        from ..problems.corner import shell_with_lines
        return shell_with_lines
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
