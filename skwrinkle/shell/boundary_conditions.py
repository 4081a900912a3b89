"""Boundary conditions of the shell by boundary name, and the check that they hold it.

:func:`constraints` turns conditions such as ``{'left': 'clamped', 'top': {'v': 0.1}}``
into the fixed dofs and prescribed values of a :class:`~skwrinkle.solvers.System`;
:func:`supports` does the same on any polygonal boundary, with the slopes of slanted
and curved simply supported edges in a rotated frame (:class:`Supports`).
:func:`check_supports` raises :class:`SupportError` naming the rigid-body motions
(:func:`rigid_body_modes`) that the fixed dofs leave free, before a singular stiffness
would say so less clearly.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from numbers import Real

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..solvers.system import System
from ..supports import Reduced, in_rotated_frame, rotation_matrix
from .dofs import PRESCRIBABLE, ShellDofs
from .forms import as_field
from .simple_support import SMOOTH_TURN, along_axes, slanted_slopes, vertex_tangents

SUPPORTS = ("clamped", "simply_supported", "free")
CONDITION_KEYS = PRESCRIBABLE + ("support",)


def constraints(model, conditions: dict) -> tuple[np.ndarray, np.ndarray]:
    """Fixed dofs and their prescribed values (at load factor 1) for
    :class:`~skwrinkle.solvers.System`, from conditions by boundary name.

    Each value is a support kind, ``'clamped'`` (w = w_x = w_y = 0),
    ``'simply_supported'`` (w = 0 and the slope along the edge = 0; as fixed dofs
    this needs edges parallel to x or y wherever the slope along the edge is the only
    slope held: slanted and curved edges need :func:`supports`) or ``'free'``; or a
    dict of prescribed dofs ``{'u': value, 'v': ..., 'w': ..., 'w_x': ..., 'w_y': ...}``
    with numbers or callables ``f(x) -> values`` of the coordinates x (2, npoints),
    optionally with ``'support': kind``. A key ``(x, y)`` instead of a name addresses
    the mesh vertex at that point (e.g. to hold a rigid-body motion). Conflicting
    values at a shared vertex raise."""
    held = supports(model, conditions)
    if held.rotated.size:
        name, where = held.first_rotated()
        raise ValueError(f"simply_supported on boundary {name!r} needs edges parallel to x or "
                         f"y for fixed dofs (the slope along the edge is then a dof); at {where} "
                         "the edge is slanted: use model.supports(conditions), which holds the "
                         "tangential slope in a rotated frame, or {'w': 0.0} (w only) or "
                         "'clamped' there")
    return held.fixed, held.values


def supports(model, conditions: dict, smooth_turn: float = SMOOTH_TURN) -> "Supports":
    """The conditions of :func:`constraints` on any polygonal boundary: simple support
    on slanted, curved (polygonal) or straight edges (the tangential slope held, the
    normal one free; :mod:`~skwrinkle.shell.simple_support`, corners beyond
    ``smooth_turn`` degrees hold both slopes).

    Where every condition is a fixed dof (edges parallel to x or y) the result holds
    exactly the dofs and values of :func:`constraints` and no rotation; elsewhere the
    slopes of the slanted vertices are unknowns in the boundary's (normal, tangential)
    frame: solve with :meth:`Supports.system` or :meth:`Supports.solve` and get the
    dof vector back with :meth:`Supports.full`."""
    if not isinstance(conditions, dict):
        raise TypeError("conditions must be a dict {boundary name: support kind or dict of dofs}")
    if (isinstance(smooth_turn, bool) or not isinstance(smooth_turn, Real)
            or not 0 < smooth_turn < 90):
        raise ValueError(f"smooth_turn must be an angle in degrees in (0, 90), got {smooth_turn!r}")
    values: dict[int, float] = {}
    simple = []
    for name, spec in conditions.items():
        facets, nodes = condition_location(model.mesh, name)
        spec = _condition_spec(name, spec)
        kind = spec.get("support", "free")
        prescribed = []
        if kind == "clamped":
            prescribed += [(model.dofs.w[nodes], 0.0), (model.dofs.w_x[nodes], 0.0),
                           (model.dofs.w_y[nodes], 0.0)]
        elif kind == "simply_supported":
            if facets.size == 0:
                raise ValueError(f"simply_supported needs an edge, not the point {name!r}: "
                                 "prescribe {'w': 0.0} there")
            prescribed += [(model.dofs.w[nodes], 0.0)]
            simple.append((name, facets))
        for key in PRESCRIBABLE:
            if key in spec:
                prescribed += _prescribed(model, name, key, spec[key], nodes, facets)
        _record(values, name, prescribed)
    rotated, angles, names = _tangential_slopes(model, simple, values, smooth_turn)
    fixed = np.array(sorted(values), dtype=np.int64)
    return Supports(fixed, np.array([values[d] for d in fixed]), model.dofs, model.mesh,
                    rotated, angles, names)


def _condition_spec(name, spec) -> dict:
    """One boundary's condition as a dict of known keys with a known support kind."""
    if isinstance(spec, str):
        spec = {"support": spec}
    if not isinstance(spec, dict):
        raise TypeError(f"condition for boundary {name!r} must be one of {SUPPORTS} "
                        f"or a dict with keys from {CONDITION_KEYS}, got {spec!r}")
    for key in spec:
        if key not in CONDITION_KEYS:
            raise ValueError(f"condition key {key!r} on boundary {name!r} is not known: "
                             f"choose from {CONDITION_KEYS}")
    kind = spec.get("support", "free")
    if not isinstance(kind, str) or kind not in SUPPORTS:
        raise ValueError(f"support {kind!r} on boundary {name!r} is not known: "
                         f"choose one of {SUPPORTS}")
    return spec


def _record(values: dict, name, prescribed) -> None:
    """Add (dofs, values) pairs to ``values`` (dof -> value); a dof that another
    condition set to another value raises."""
    for dofs, vals in prescribed:
        for dof, val in zip(dofs, np.broadcast_to(vals, dofs.shape)):
            old = values.setdefault(int(dof), float(val))
            if not np.isclose(old, val, rtol=1e-12, atol=1e-14):
                raise ValueError(f"boundary {name!r} prescribes {val:g} at dof {dof} "
                                 f"which another condition set to {old:g}")


def _tangential_slopes(model, simple, values, smooth_turn):
    """Hold the tangential slope of every simply supported vertex: add the fixed slope
    dofs to ``values`` and return the vertices to rotate, the angles of their normals
    and the name of a simply supported boundary through each (for messages)."""
    if not simple:
        return np.zeros(0, dtype=np.int64), np.zeros(0), ()
    mesh, d = model.mesh, model.dofs
    owner = {}
    for name, facets in simple:
        for vertex in np.unique(mesh.facets[:, facets]):
            owner.setdefault(int(vertex), name)
    shape = vertex_tangents(mesh, np.concatenate([f for _, f in simple]), smooth_turn)
    along_x, along_y = along_axes(shape.tangents)
    for corner in shape.corners:
        _record(values, owner[int(corner)], [(d.w_x[[corner]], 0.0), (d.w_y[[corner]], 0.0)])
    for vertex, dof in zip(shape.vertices[along_x], d.w_x[shape.vertices[along_x]]):
        _record(values, owner[int(vertex)], [(np.array([dof]), 0.0)])
    for vertex, dof in zip(shape.vertices[along_y], d.w_y[shape.vertices[along_y]]):
        _record(values, owner[int(vertex)], [(np.array([dof]), 0.0)])
    slanted = ~(along_x | along_y)
    result = slanted_slopes(d, shape.vertices[slanted], shape.tangents[:, slanted], values,
                            smooth_turn)
    for dof, value in result.fixed.items():
        values[dof] = value
    for vertex in result.rotated:
        values[int(d.w_y[vertex])] = 0.0                 # the tangential slope's slot
    return result.rotated, result.angles, tuple(owner[int(k)] for k in result.rotated)


@dataclass(frozen=True, eq=False)
class Supports:
    r"""Fixed dofs and prescribed values, with the slopes of some vertices in a rotated
    frame: :math:`x = T y` with T orthogonal, the identity except at the ``rotated``
    vertices, whose (w_x, w_y) slots hold (normal slope, tangential slope) of the
    boundary at the angles ``angles`` of the normals (the tangential slot is among the
    fixed dofs). ``fixed`` and ``values`` are in the numbering of y (the same as that of
    x, the rotated pairs apart). Without rotated vertices T is the identity and these
    are the fixed dofs and values of :func:`constraints`."""

    fixed: np.ndarray
    values: np.ndarray
    dofs: ShellDofs = field(repr=False)
    mesh: object = field(repr=False)
    rotated: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    angles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    names: tuple = ()

    def frame(self, ndofs: int | None = None) -> sp.csr_matrix:
        """T (x = T y) for a dof vector of length ``ndofs`` (default the shell's; the
        unknowns of other parts appended after the shell's are not rotated)."""
        n = self.dofs.ndofs if ndofs is None else int(ndofs)
        if n < self.dofs.ndofs:
            raise ValueError(f"ndofs must be at least the shell's {self.dofs.ndofs}, got {n}")
        return rotation_matrix(n, self.dofs.w_x[self.rotated], self.dofs.w_y[self.rotated],
                               self.angles)

    def full(self, y) -> np.ndarray:
        """The dof vector x = T y of unknowns y in the frame (unchanged without rotation)."""
        y = np.asarray(y, dtype=float)
        return y.copy() if not self.rotated.size else self.frame(y.shape[0]) @ y

    def in_frame(self, x) -> np.ndarray:
        """The unknowns y = T^T x of a dof vector x (e.g. an initial guess)."""
        x = np.asarray(x, dtype=float)
        return x.copy() if not self.rotated.size else self.frame(x.shape[0]).T @ x

    def system(self, internal, external, **options):
        """The :class:`~skwrinkle.solvers.System` of ``internal`` and ``external`` (and
        its ``options``: mass, energy, gradient, symmetric, by default True as the shell
        models' tangents are) with these supports, in the frame
        (:func:`~skwrinkle.supports.in_rotated_frame`): its solutions are y, the dof
        vector is :meth:`full`. Without rotation it is the plain System."""
        external = np.asarray(external, dtype=float)
        ndofs = external.shape[0]
        system = System(ndofs, internal, external, self.fixed, self.values,
                        **{"symmetric": True, **options})
        return in_rotated_frame(system, self.frame(ndofs)) if self.rotated.size else system

    def solve(self, K, f) -> np.ndarray:
        """The dof vector x of the linear problem K x = f with these supports (K the
        shell's stiffness, f its load vector; in x's own frame)."""
        f = np.asarray(f, dtype=float)
        if f.shape != (K.shape[0],) or K.shape[0] != K.shape[1]:
            raise ValueError(f"K must be square and f match it, got {K.shape} and {f.shape}")
        frame = Reduced(None, self.frame(f.shape[0]))
        Ky, fy = frame.matrix(K).tocsr(), frame.reduce(f)
        free = np.setdiff1d(np.arange(f.shape[0]), self.fixed)
        y = np.zeros(f.shape[0])
        y[self.fixed] = self.values
        rhs = fy[free] - Ky[free][:, self.fixed] @ self.values
        y[free] = spla.spsolve(Ky[free][:, free].tocsc(), rhs)
        return frame.full(y)

    def first_rotated(self) -> tuple:
        """(boundary name, position) of the first rotated vertex (for messages)."""
        return self.names[0], self.mesh.p[:, self.rotated[0]].tolist()


def boundary_facets(mesh, name) -> np.ndarray:
    """The facets of the named boundary of ``mesh`` (with a message naming the known
    boundaries if there is none of that name)."""
    boundaries = mesh.boundaries or {}
    if not isinstance(name, str):
        raise TypeError(f"boundary must be given by name (a str) or, in conditions, as a "
                        f"vertex position (x, y); got {name!r}")
    if name not in boundaries:
        raise ValueError(f"boundary {name!r} is not known: the mesh has "
                         f"{sorted(boundaries) if boundaries else 'no named boundaries'}"
                         " (tag them with mesh.with_boundaries)")
    facets = np.asarray(boundaries[name])
    if facets.size == 0:
        raise ValueError(f"boundary {name!r} of the mesh has no facets: the test given to "
                         "mesh.with_boundaries selected none (it is evaluated at the facet "
                         "midpoints, which lie inside a curved boundary: test with a tolerance)")
    return facets


def condition_location(mesh, name) -> tuple[np.ndarray, np.ndarray]:
    """(facets, vertices) addressed by a boundary name or an (x, y) vertex position."""
    if isinstance(name, tuple) and len(name) == 2 and all(np.isscalar(c) for c in name):
        distance = np.hypot(mesh.p[0] - name[0], mesh.p[1] - name[1])
        vertex = int(np.argmin(distance))
        if distance[vertex] > 1e-10 * np.ptp(mesh.p, axis=1).max():
            raise ValueError(f"no mesh vertex at the point {name}: the nearest is "
                             f"{mesh.p[:, vertex].tolist()}")
        return np.zeros(0, dtype=np.int64), np.array([vertex])
    facets = boundary_facets(mesh, name)
    return facets, np.unique(mesh.facets[:, facets])


def _prescribed(model, name, key, value, nodes, facets):
    """(dofs, values) of a prescribed u, v, w, w_x or w_y on a boundary."""
    d, mesh = model.dofs, model.mesh
    groups = [(d.of(key)[nodes], mesh.p[:, nodes], "one per vertex")]
    if key in ("u", "v") and d.u_mid.size:
        mids = d.u_mid if key == "u" else d.v_mid
        groups.append((mids[facets], mesh.p[:, mesh.facets[:, facets]].mean(axis=1),
                       "one per edge midpoint"))
    out = []
    for dofs, coords, where in groups:
        vals = as_field(value, coords, dofs.shape, f"prescribed {key} on boundary {name!r}", where)
        out.append((dofs, vals))
    return out


# ------------------------------------------------------------------ supports

_IN_PLANE_MODES = ("u = const (translation in x)", "v = const (translation in y)",
                   "(u, v) = (-y, x) (in-plane rotation)")
_BENDING_MODES = ("w = const (translation in z)", "w = x (tilt about y)", "w = y (tilt about x)")


def rigid_body_modes(model) -> tuple[np.ndarray, np.ndarray]:
    """The six infinitesimal rigid-body motions of the flat shell as dof vectors:
    in-plane (ndofs, 3) and out-of-plane (ndofs, 3), in the order of the mode names."""
    d, mesh = model.dofs, model.mesh
    centre = mesh.p.mean(axis=1)
    size = np.ptp(mesh.p, axis=1).max()
    xv = (mesh.p - centre[:, None]) / size
    xm = (mesh.p[:, mesh.facets].mean(axis=1) - centre[:, None]) / size
    R = np.zeros((model.ndofs, 3))
    Rb = np.zeros((model.ndofs, 3))
    for dofs_u, dofs_v, xy in ((d.u, d.v, xv), (d.u_mid, d.v_mid, xm)):
        if dofs_u.size:
            R[dofs_u, 0] = 1.0
            R[dofs_v, 1] = 1.0
            R[dofs_u, 2], R[dofs_v, 2] = -xy[1], xy[0]
    Rb[d.w, 0] = 1.0
    Rb[d.w, 1], Rb[d.w_x, 1] = xv[0], 1.0 / size
    Rb[d.w, 2], Rb[d.w_y, 2] = xv[1], 1.0 / size
    return R, Rb


def _in_frame_of(model, fixed):
    """The fixed dofs (an index array or :class:`Supports`) and the rigid-body modes
    seen in their frame (y = T^T x)."""
    R, Rb = rigid_body_modes(model)
    if isinstance(fixed, Supports):
        T = fixed.frame(model.ndofs)
        return fixed.fixed, T.T @ R, T.T @ Rb
    return _fixed_dofs(fixed, model.ndofs), R, Rb


def _fixed_dofs(fixed, ndofs: int) -> np.ndarray:
    """``fixed`` as an array of dof indices in [0, ndofs), or one clear error."""
    array = np.asarray(fixed)
    if array.size and (array.ndim != 1 or not np.issubdtype(array.dtype, np.integer)):
        raise TypeError(f"fixed must be a 1-D array of dof indices (integers) or the Supports of "
                        f"model.supports(...), got {array.dtype} of shape {array.shape}")
    array = array.astype(np.int64).ravel()
    if array.size and (array.min() < 0 or array.max() >= ndofs):
        raise ValueError(f"fixed dofs must lie in [0, {ndofs}), got {array.min()} .. {array.max()}")
    return array


class SupportError(ValueError):
    """The boundary conditions leave rigid-body motions free (singular stiffness)."""


def check_supports(model, fixed, part: str = "all") -> None:
    """Raise :class:`SupportError` naming the rigid-body motions that the fixed dofs leave
    free. ``part='all'`` checks in-plane and out-of-plane motions, ``'bending'`` or
    ``'membrane'`` only one group."""
    if part not in ("all", "bending", "membrane"):
        raise ValueError(f"part = {part!r} is not allowed: choose 'all', 'bending' or 'membrane'")
    fixed, R, Rb = _in_frame_of(model, fixed)
    groups = []
    if part in ("all", "membrane"):
        groups.append((R, _IN_PLANE_MODES, "in-plane"))
    if part in ("all", "bending"):
        groups.append((Rb, _BENDING_MODES, "out-of-plane"))
    problems = []
    for modes, names, label in groups:
        A = modes[fixed]
        if A.size == 0:
            free = np.eye(3)
        else:
            _, sv, vt = np.linalg.svd(A, full_matrices=True)
            rank = int(np.sum(sv > 1e-8 * max(sv.max(), 1e-300))) if sv.size else 0
            free = vt[rank:]
        for v in free:
            v = v / np.abs(v).max()
            terms = [f"{c:+.2g} [{n}]" if abs(c - 1) > 1e-9 else f"[{n}]"
                     for c, n in zip(v, names) if abs(c) > 1e-9]
            problems.append(f"{label}: " + " ".join(terms))
    if problems:
        hint = (" For a linear buckling or bending analysis of a flat plate the in-plane "
                "part can be left out with part='bending'." if part == "all" else "")
        raise SupportError(f"the supports leave {len(problems)} rigid-body motion(s) free, "
                           "so the stiffness is singular: " + "; ".join(problems)
                           + ". Prescribe more dofs (e.g. u, v or w at a vertex)." + hint)
