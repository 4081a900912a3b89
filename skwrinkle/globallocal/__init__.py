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
import importlib

#: where each name lives; a module is imported when one of its names is first used, so
#: that the global analysis (which needs only :mod:`~skwrinkle.globallocal.pinned`) does
#: not import the local, coupled and conventional models
_MODULES = {
    "boundary": ("LBCS", "TRANSFERS", "LocalBoundary", "boundary_displacements",
                 "local_boundary", "transfer_matrix", "w_supports"),
    "coupling": ("CouplingError", "CouplingOptions", "CouplingResult", "CouplingStep",
                 "MembraneLocal", "ShellLocal", "iterative_coupling", "print_coupling_progress"),
    "conventional": ("ConventionalModel", "conventional_model", "solve_conventional"),
    "local": ("GlobalLocalResult", "LocalModel", "LocalOptions", "ShellParts", "ShellResult",
              "global_local", "imperfect_shell", "local_model", "local_region",
              "shell_with_pins", "solve_local", "solve_shell", "with_gamma_displacements"),
    "mixed": ("MixedModel", "MixedResult", "mixed_model", "solve_mixed"),
    "pinned": ("PinAndCable", "PinnedField", "PinnedLine", "line_counts", "outward_normal",
               "pins_and_cables", "slightly_taut"),
    "named": ("edge_and_point_loads", "held_edges", "pins_on"),
    "region": ("LocalRegion", "region_from_polygon", "wrinkle_section", "wrinkled_regions"),
}
_HOME = {name: module for module, names in _MODULES.items() for name in names}
#: names from elsewhere: the paper's square's patches and pinned shell (their old
#: paths), PinnedLine by its old name Corner, and the edge band of the post-processing
_MOVED = {"region_from_wrinkles": ("..problems.corner_region", "region_from_wrinkles"),
          "corner_patch": ("..problems.corner_region", "corner_patch"),
          "shell_with_lines": ("..problems.corner", "shell_with_lines"),
          "Corner": (".pinned", "PinnedLine"),
          "EDGE_BAND": ("..postprocess", "EDGE_BAND")}

__all__ = [*_HOME, "EDGE_BAND", "shell_with_lines", "corner_patch", "region_from_wrinkles"]


def __getattr__(name):
    """A name of the procedure's modules, imported on first use, or an old name."""
    if name in _HOME:
        value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    elif name in _MOVED:
        module, attribute = _MOVED[name]
        value = getattr(importlib.import_module(module, __name__), attribute)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *__all__})
