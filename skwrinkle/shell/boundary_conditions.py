"""Boundary conditions of the shell by boundary name, and the check that they hold it.

:func:`constraints` turns conditions such as ``{'left': 'clamped', 'top': {'v': 0.1}}``
into the fixed dofs and prescribed values of a :class:`~skwrinkle.solvers.System`.
:func:`check_supports` raises :class:`SupportError` naming the rigid-body motions
(:func:`rigid_body_modes`) that the fixed dofs leave free, before a singular stiffness
would say so less clearly.
"""
from __future__ import annotations

import numpy as np

from .dofs import PRESCRIBABLE

SUPPORTS = ("clamped", "simply_supported", "free")


def constraints(model, conditions: dict) -> tuple[np.ndarray, np.ndarray]:
    """Fixed dofs and their prescribed values (at load factor 1) for
    :class:`~skwrinkle.solvers.System`, from conditions by boundary name.

    Each value is a support kind, ``'clamped'`` (w = w_x = w_y = 0),
    ``'simply_supported'`` (w = 0 and the slope along the edge = 0; the edge must be
    parallel to x or y where it is the only edge at a vertex) or ``'free'``; or a
    dict of prescribed dofs ``{'u': value, 'v': ..., 'w': ..., 'w_x': ..., 'w_y': ...}``
    with numbers or callables ``f(x) -> values`` of the coordinates x (2, npoints),
    optionally with ``'support': kind``. A key ``(x, y)`` instead of a name addresses
    the mesh vertex at that point (e.g. to hold a rigid-body motion). Conflicting
    values at a shared vertex raise."""
    if not isinstance(conditions, dict):
        raise TypeError("conditions must be a dict {boundary name: support kind or dict of dofs}")
    values: dict[int, float] = {}
    for name, spec in conditions.items():
        facets, nodes = condition_location(model.mesh, name)
        if isinstance(spec, str):
            spec = {"support": spec}
        if not isinstance(spec, dict):
            raise TypeError(f"condition for boundary {name!r} must be one of {SUPPORTS} "
                            f"or a dict with keys from {PRESCRIBABLE + ('support',)}, got {spec!r}")
        for key in spec:
            if key not in PRESCRIBABLE + ("support",):
                raise ValueError(f"condition key {key!r} on boundary {name!r} is not known: "
                                 f"choose from {PRESCRIBABLE + ('support',)}")
        kind = spec.get("support", "free")
        if kind not in SUPPORTS:
            raise ValueError(f"support {kind!r} on boundary {name!r} is not known: "
                             f"choose one of {SUPPORTS}")
        if kind == "simply_supported" and facets.size == 0:
            raise ValueError(f"simply_supported needs an edge, not the point {name!r}: "
                             "prescribe {'w': 0.0} there")
        prescribed = []
        if kind == "clamped":
            prescribed += [(model.dofs.w[nodes], 0.0), (model.dofs.w_x[nodes], 0.0),
                           (model.dofs.w_y[nodes], 0.0)]
        elif kind == "simply_supported":
            prescribed += [(model.dofs.w[nodes], 0.0)]
            prescribed += [(dofs, 0.0) for dofs in _tangential_slopes(model, name, facets)]
        for key in PRESCRIBABLE:
            if key in spec:
                prescribed += _prescribed(model, key, spec[key], nodes, facets)
        for dofs, vals in prescribed:
            for dof, val in zip(dofs, np.broadcast_to(vals, dofs.shape)):
                old = values.setdefault(int(dof), float(val))
                if not np.isclose(old, val, rtol=1e-12, atol=1e-14):
                    raise ValueError(f"boundary {name!r} prescribes {val:g} at dof {dof} "
                                     f"which another condition set to {old:g}")
    fixed = np.array(sorted(values), dtype=np.int64)
    return fixed, np.array([values[d] for d in fixed])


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
    return np.asarray(boundaries[name])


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


def _tangential_slopes(model, name, facets):
    """The slope dofs along the edges of a boundary, for the simply supported edge: at a
    vertex with one edge direction the slope along it (which must be x or y), at a
    vertex where two non-parallel edges of the boundary meet both slopes."""
    mesh, d = model.mesh, model.dofs
    ends = mesh.facets[:, facets]
    s = mesh.p[:, ends[1]] - mesh.p[:, ends[0]]
    s = s / np.linalg.norm(s, axis=0)
    # \sum s s^T over the boundary's edges at each vertex: rank 2 where two directions meet
    S = np.zeros((mesh.nvertices, 2, 2))
    for end in ends:
        np.add.at(S, end, np.einsum("ie,je->eij", s, s))
    nodes = np.unique(ends)
    S = S[nodes]
    both = np.linalg.det(S) > 1e-8 * np.einsum("eii->e", S)**2
    along_x = ~both & (np.abs(S[:, 0, 1]) < 1e-10 * S[:, 0, 0]) & (S[:, 1, 1] < 1e-10 * S[:, 0, 0])
    along_y = ~both & (np.abs(S[:, 0, 1]) < 1e-10 * S[:, 1, 1]) & (S[:, 0, 0] < 1e-10 * S[:, 1, 1])
    slanted = ~(both | along_x | along_y)
    if slanted.any():
        where = mesh.p[:, nodes[np.argmax(slanted)]].tolist()
        raise ValueError(f"simply_supported on boundary {name!r} needs edges parallel to x or "
                         f"y (the slope along the edge is then a dof); at {where} the edge is "
                         "slanted: use {'w': 0.0} (w only) or 'clamped' there")
    return [d.w_x[nodes[both | along_x]], d.w_y[nodes[both | along_y]]]


def _prescribed(model, key, value, nodes, facets):
    """(dofs, values) of a prescribed u, v, w, w_x or w_y on a boundary."""
    d, mesh = model.dofs, model.mesh
    groups = [(d.of(key)[nodes], mesh.p[:, nodes])]
    if key in ("u", "v") and d.u_mid.size:
        mids = d.u_mid if key == "u" else d.v_mid
        groups.append((mids[facets], mesh.p[:, mesh.facets[:, facets]].mean(axis=1)))
    out = []
    for dofs, coords in groups:
        vals = value(coords) if callable(value) else value
        vals = np.broadcast_to(np.asarray(vals, dtype=float), dofs.shape)
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"prescribed {key} contains NaN or inf")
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


class SupportError(ValueError):
    """The boundary conditions leave rigid-body motions free (singular stiffness)."""


def check_supports(model, fixed, part: str = "all") -> None:
    """Raise :class:`SupportError` naming the rigid-body motions that the fixed dofs leave
    free. ``part='all'`` checks in-plane and out-of-plane motions, ``'bending'`` or
    ``'membrane'`` only one group."""
    if part not in ("all", "bending", "membrane"):
        raise ValueError(f"part = {part!r} is not allowed: choose 'all', 'bending' or 'membrane'")
    fixed = np.asarray(fixed, dtype=np.int64)
    R, Rb = rigid_body_modes(model)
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
