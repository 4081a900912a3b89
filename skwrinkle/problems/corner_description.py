"""The paper's corner-loaded square (:class:`~skwrinkle.problems.corner.CornerMembrane`) as a
:class:`~skwrinkle.problems.description.MembraneProblem`: the same mesh GMk, a pin and cable
on each cut edge ``cut1`` .. ``cut4`` with T2 at corners 1 and 3 and T1 at 2 and 4, and the
statically determinate supports of :meth:`CornerMembrane.support_vertices` as
``FreeFloating("centre", "diagonal")``. Its global analysis
(:func:`~skwrinkle.problems.description_model.solve_description`) is that of
:func:`~skwrinkle.problems.corner.solve_global` to round-off (tests/test_description.py).
"""
from __future__ import annotations

from .. import meshes
from .corner import MEMBRANE_ELEMENT, CornerMembrane
from .corner import wrinkled_area_by_corner as _by_corner
from .description import FreeFloating, MembraneProblem, Pin

__all__ = ["corner_description", "wrinkled_area_by_corner"]


def corner_description(problem: CornerMembrane = CornerMembrane(), mesh=None) -> MembraneProblem:
    """The description of ``problem`` (on ``mesh``, default ``problem.mesh()``, GMk)."""
    if not isinstance(problem, CornerMembrane):
        raise TypeError(f"problem must be a CornerMembrane, got {type(problem).__name__}")
    mesh = problem.mesh() if mesh is None else mesh
    centre, diagonal = problem.support_vertices(mesh)
    pins = tuple(Pin(f"cut{c}", problem.load(c),
                     tuple(meshes.cut_edge_geometry(c, problem.side, problem.cut_edge)
                           .outward_normal)) for c in meshes.CORNERS)
    return MembraneProblem(
        mesh, E=problem.E, nu=problem.nu, thickness=problem.thickness, penalty=problem.penalty,
        pins=pins, supports=(FreeFloating("centre", "diagonal"),),
        points={"centre": tuple(mesh.p[:, centre]), "diagonal": tuple(mesh.p[:, diagonal])},
        element=MEMBRANE_ELEMENT[problem.element], pin_section=problem.pin,
        cable_section=problem.cable, cable_length=problem.cable_length,
        name="corner-loaded square (Woo & Jenkins 2006)")


def wrinkled_area_by_corner(result, side: float) -> dict:
    """Wrinkled area [mm^2] per corner quadrant of the square [0, side]^2 of a result of
    :func:`corner_description`, keyed ``corner1`` .. ``corner4``."""
    return _by_corner(result.membrane, side)
