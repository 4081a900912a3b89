r"""Step 3 of the procedure: the local boundary conditions (paper §II, Fig. 1b; DESIGN.md §4.5).

1. :func:`local_boundary` builds the refined local mesh of a region and splits its interior
   boundary :math:`\Gamma` into taut :math:`\Gamma_T` and wrinkled :math:`\Gamma_W` runs
   from the global element states next to it, exposed as named facet sets (``taut``,
   ``wrinkled``, ``taut_1``, ``wrinkled_1``, ..., and ``gamma1``, the short middle portion
   used by LBC2).
2. :func:`boundary_displacements` transfers u, v to the local boundary nodes: a cubic
   spline over arc length through the global nodal values, segment by segment between
   the corners of :math:`\Gamma` (the paper's choice), or the FE trace of the global
   field (piecewise linear for P1/Q1). Both are linear in the nodal data:
   :func:`transfer_matrix` is the map as a sparse matrix, :math:`u_L = T u_G` on
   :math:`\Gamma`, whose transpose brings forces back (the two-way coupling,
   :mod:`~skwrinkle.globallocal.mixed`, :mod:`~skwrinkle.globallocal.coupling`).
3. :func:`w_supports` says where w = 0 for LBC1 (on :math:`\Gamma_T`), LBC2 (on
   :math:`\Gamma_1` only) and LBC3 (on all of :math:`\Gamma`); rotations are free in all.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.interpolate import CubicSpline
from skfem import MeshQuad1, MeshTri1

from .. import meshes
from ..membrane import ELEMENT_TAUT
from .region import LocalRegion

LBCS = ("LBC1", "LBC2", "LBC3")
TRANSFERS = ("spline", "fe")


@dataclass(frozen=True)
class LocalBoundary:
    """The local mesh with Gamma split into taut and wrinkled runs.

    ``mesh`` carries the named facet sets; ``chain`` lists the vertices of Gamma in
    order with their arc length ``s``; ``kind`` is 'taut' or 'wrinkled' for each
    facet of the chain; ``base_nodes[i]`` is the global node of local node i for the
    first ``len(base_nodes)`` local nodes."""

    region: LocalRegion
    density: int
    mesh: object
    base_nodes: np.ndarray
    parents: np.ndarray              # global element of every local element
    chain: np.ndarray                # (n,) local vertices along Gamma
    s: np.ndarray                    # (n,) arc length along Gamma [mm]
    kind: np.ndarray                 # (n - 1,) 'taut' / 'wrinkled' per chain facet
    segments: tuple                  # ((name, kind, s_start, s_end), ...)
    pieces: tuple = ()               # ((start, stop, closed), ...) of chain; () for one open Gamma

    @property
    def parts(self) -> tuple:
        """The pieces of Gamma as (start, stop, closed) ranges of ``chain``: one open
        piece for the paper's Gamma, more (and closed loops) for an inland region or a
        band across the membrane."""
        return self.pieces or ((0, int(self.chain.size), False),)

    @property
    def length(self) -> float:
        """The length of Gamma [mm] (all its pieces)."""
        a, b, closed = self.parts[-1]
        if not closed:
            return float(self.s[-1])
        return float(self.s[-1] + np.linalg.norm(self.mesh.p[:, self.chain[-1]]
                                                 - self.mesh.p[:, self.chain[a]]))

    def nodes(self, name: str) -> np.ndarray:
        """Vertices of the named facet set."""
        facets = (self.mesh.boundaries or {}).get(name)
        if facets is None:
            raise ValueError(f"boundary {name!r} is not known: {sorted(self.mesh.boundaries)}")
        return np.unique(self.mesh.facets[:, facets])


def _local_parents(region: LocalRegion, density: int, element: str):
    """Local mesh, base nodes and the global element of each local element."""
    base = region.base
    elements = np.asarray(region.elements)
    if element == "tri" and isinstance(base, MeshQuad1):
        base = meshes.triangulated(base)
        elements = np.sort(np.concatenate([2 * elements, 2 * elements + 1]))
        to_global = elements // 2
    elif element == "quad" and isinstance(base, MeshTri1):
        raise ValueError("a quadrilateral local mesh needs a quadrilateral global mesh")
    else:
        to_global = elements
    mesh, base_nodes = meshes.local_mesh(elements, density, element, base, return_base_nodes=True)
    parents = to_global[np.arange(mesh.nelements) // density**2]
    return mesh, base_nodes, parents


def local_boundary(region: LocalRegion, element_class: np.ndarray, density: int,
                   element: str = "tri", gamma1_fraction: float = 0.1,
                   pieces: bool = False) -> LocalBoundary:
    """Refine the region ``density`` times and split Gamma by the global element classes
    (taut elements give Gamma_T; partly wrinkled, wrinkled and slack give Gamma_W).

    Gamma is one open chain across the membrane (the paper's), unless ``pieces``: then it
    may be in several pieces and closed loops (an inland region, a band across the
    membrane, a ring round a hub), each run in its own order
    (:func:`skwrinkle.meshes.boundary_pieces`), their arc lengths end to end; Gamma_1 of
    LBC2 lies at the middle of the whole length."""
    if not 0 < gamma1_fraction < 1:
        raise ValueError(f"gamma1_fraction = {gamma1_fraction} is not allowed: it must lie in (0, 1)")
    element_class = np.asarray(element_class)
    if element_class.shape != (region.base.nelements,):
        raise ValueError(f"element_class must have one entry per global element "
                         f"({region.base.nelements}), got shape {element_class.shape}")
    mesh, base_nodes, parents = _local_parents(region, density, element)
    if "interface" not in (mesh.boundaries or {}) or len(mesh.boundaries["interface"]) == 0:
        raise ValueError("the region has no interior boundary: it covers the whole membrane")
    start = region.aa_line().start if region.has_section else None
    if pieces:
        chains = [_from_global_node(c, len(base_nodes))
                  for c in meshes.boundary_pieces(mesh, "interface", start)]
    else:
        chains = [meshes.boundary_chain(mesh, "interface", start=start)]
    vertices, s, facets, kinds, ranges, runs, mids = [], [], [], [], [], [], []
    offset = 0.0
    for chain in chains:
        points = chain.points[:, np.r_[0:chain.vertices.size, 0]] if chain.closed else chain.points
        arc = offset + np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=1),
                                                                       axis=0))])
        owner = mesh.f2t[0, chain.facets]
        kind = np.where(element_class[parents[owner]] == ELEMENT_TAUT, "taut", "wrinkled")
        first = sum(v.size for v in vertices)
        ranges.append((first, first + chain.vertices.size, bool(chain.closed)))
        start_facet = sum(f.size for f in facets)
        for run in np.split(np.arange(kind.size), np.flatnonzero(kind[1:] != kind[:-1]) + 1):
            runs.append((str(kind[run[0]]), start_facet + run, arc[run[0]], arc[run[-1] + 1]))
        vertices.append(chain.vertices)
        s.append(arc[:chain.vertices.size])
        facets.append(chain.facets)
        kinds.append(kind)
        mids.append(0.5 * (arc[:-1] + arc[1:]))
        offset = arc[-1]
    chain_vertices, s = np.concatenate(vertices), np.concatenate(s)
    gamma_facets, kind = np.concatenate(facets), np.concatenate(kinds)
    length = offset

    tags = dict(mesh.boundaries)
    segments, count = [], {"taut": 0, "wrinkled": 0}
    for k, run, s0, s1 in runs:
        count[k] += 1
        name = f"{k}_{count[k]}"
        tags[name] = gamma_facets[run].astype(np.int32)
        segments.append((name, k, float(s0), float(s1)))
    for k in ("taut", "wrinkled"):
        tags[k] = gamma_facets[kind == k].astype(np.int32)
    facet_s = np.concatenate(mids)
    near_middle = np.abs(facet_s - 0.5 * length) <= 0.5 * gamma1_fraction * length
    if not near_middle.any():
        near_middle[np.argmin(np.abs(facet_s - 0.5 * length))] = True
    tags["gamma1"] = gamma_facets[near_middle].astype(np.int32)
    mesh = type(mesh)(mesh.p, mesh.t, _boundaries=tags, _subdomains=mesh.subdomains)
    return LocalBoundary(region, density, mesh, np.asarray(base_nodes), parents, chain_vertices,
                         s, kind, tuple(segments), tuple(ranges) if pieces else ())


def _from_global_node(chain, nbase: int):
    """A closed chain turned to start at its first vertex that is a global node (the
    transfer's splines run between global nodes); an open one as it is."""
    if not chain.closed:
        return chain
    first = int(np.flatnonzero(chain.vertices < nbase)[0]) if (chain.vertices < nbase).any() else 0
    order = np.roll(np.arange(chain.vertices.size), -first)
    return meshes.BoundaryChain(chain.vertices[order], np.roll(chain.facets, -first),
                                chain.points[:, order], closed=True)


def w_supports(boundary: LocalBoundary, lbc: str) -> np.ndarray:
    """Local vertices where w = 0: on Gamma_T (LBC1), on Gamma_1 (LBC2), on Gamma (LBC3)."""
    if lbc not in LBCS:
        raise ValueError(f"lbc = {lbc!r} is not known: choose one of {LBCS}")
    if lbc == "LBC3":
        return np.asarray(boundary.chain)
    name = "taut" if lbc == "LBC1" else "gamma1"
    facets = boundary.mesh.boundaries[name]
    return np.unique(boundary.mesh.facets[:, facets]) if len(facets) else np.zeros(0, int)


def _corners_of_chain(points: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Indices where a polyline turns (plus its two ends)."""
    d = np.diff(points, axis=1)
    d = d / np.linalg.norm(d, axis=0)
    turn = np.abs(d[0, :-1] * d[1, 1:] - d[1, :-1] * d[0, 1:]) > tol
    return np.concatenate([[0], np.flatnonzero(turn) + 1, [points.shape[1] - 1]])


def _pieces(boundary: LocalBoundary):
    """(rows, chain, s) of each piece of Gamma: the rows of the chain it covers, its
    vertices and arc lengths, a closed loop's first vertex repeated at its end."""
    mesh = boundary.mesh
    for a, b, closed in boundary.parts:
        chain, s = boundary.chain[a:b], boundary.s[a:b]
        if closed:
            gap = float(np.linalg.norm(mesh.p[:, chain[-1]] - mesh.p[:, chain[0]]))
            chain, s = np.append(chain, chain[0]), np.append(s, s[-1] + gap)
        yield np.arange(a, b), chain, s


def gamma_global_nodes(boundary: LocalBoundary) -> tuple[np.ndarray, np.ndarray]:
    """The global nodes on Gamma in chain order and their arc length s [mm]."""
    chain = boundary.chain
    is_global = chain < len(boundary.base_nodes)
    if is_global.sum() < 2:
        raise ValueError("fewer than two global nodes lie on Gamma")
    return boundary.base_nodes[chain[is_global]], boundary.s[is_global]


def _transfer_rows(boundary: LocalBoundary, chain, s, method: str) -> tuple:
    """The transfer on one open piece (chain, s): the dense map (piece nodes, global
    nodes on it) and those global nodes."""
    is_global = chain < len(boundary.base_nodes)
    if is_global.sum() < 2:
        raise ValueError("fewer than two global nodes lie on Gamma")
    g_nodes, g_s = boundary.base_nodes[chain[is_global]], s[is_global]
    eye = np.eye(g_nodes.size)
    if method == "fe":
        return np.array([np.interp(s, g_s, column) for column in eye]).T, g_nodes
    points = boundary.mesh.p[:, chain[is_global]]
    corners = _corners_of_chain(points)
    dense = np.zeros((s.size, g_nodes.size))
    for a, b in zip(corners[:-1], corners[1:]):
        inside = (s >= g_s[a] - 1e-9) & (s <= g_s[b] + 1e-9)
        spline = CubicSpline(g_s[a:b + 1], eye[a:b + 1, a:b + 1], axis=0)
        dense[inside] = 0.0
        dense[np.ix_(inside, np.arange(a, b + 1))] = spline(s[inside])
    return dense, g_nodes


def transfer_matrix(boundary: LocalBoundary, method: str = "spline",
                    nglobal: int | None = None) -> sp.csr_matrix:
    r"""The transfer of :func:`boundary_displacements` as a sparse matrix T, shape
    (Gamma chain nodes, ``nglobal`` global vertices; default the region's base mesh):
    :math:`u_L = T u_G` for each component, so that ``T @ displacement.T`` equals
    ``boundary_displacements(boundary, displacement, method).T``. The cubic spline
    (not-a-knot, over arc length, one per straight segment of Gamma) is linear in its
    nodal data: T's columns are the splines through the unit vectors. Forces on the
    local Gamma nodes go back to the global nodes as :math:`T^T r` (the same work)."""
    if method not in TRANSFERS:
        raise ValueError(f"method = {method!r} is not known: choose one of {TRANSFERS}")
    nglobal = boundary.region.base.nvertices if nglobal is None else int(nglobal)
    rows, cols, values = [], [], []
    for piece, chain, s in _pieces(boundary):
        dense, g_nodes = _transfer_rows(boundary, chain, s, method)
        dense = dense[:piece.size]
        r, c = np.nonzero(dense)
        rows.append(piece[r])
        cols.append(g_nodes[c])
        values.append(dense[r, c])
    return sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(boundary.chain.size, nglobal))


def boundary_displacements(boundary: LocalBoundary, displacement: np.ndarray,
                           method: str = "spline") -> np.ndarray:
    """(u, v) at the local vertices of Gamma (in chain order), shape (2, n), from the
    global nodal ``displacement`` (2, n_global_nodes).

    'spline': a cubic spline over arc length through the global nodes on Gamma, one per
    straight segment between corners of Gamma (and per piece of Gamma); 'fe': the FE
    trace of the global field, piecewise linear along the global edges (P1 and Q1)."""
    if method not in TRANSFERS:
        raise ValueError(f"method = {method!r} is not known: choose one of {TRANSFERS}")
    out = np.zeros((2, boundary.chain.size))
    for piece, chain, s in _pieces(boundary):
        out[:, piece] = _piece_displacements(boundary, chain, s, displacement, method)[:, :piece.size]
    return out


def _piece_displacements(boundary, chain, s, displacement, method):
    is_global = chain < len(boundary.base_nodes)
    if is_global.sum() < 2:
        raise ValueError("fewer than two global nodes lie on Gamma")
    g_nodes = boundary.base_nodes[chain[is_global]]
    g_s, g_u = s[is_global], np.asarray(displacement, dtype=float)[:, g_nodes]
    if not np.all(np.isfinite(g_u)):
        raise ValueError(f"the global displacement is NaN or inf at "
                         f"{np.count_nonzero(~np.all(np.isfinite(g_u), axis=0))} of the "
                         f"{g_nodes.size} global nodes on Gamma: a diverged global state "
                         "cannot drive a local model")
    if method == "fe":
        return np.array([np.interp(s, g_s, g_u[c]) for c in range(2)])
    points = boundary.mesh.p[:, chain[is_global]]
    corners = _corners_of_chain(points)
    out = np.zeros((2, chain.size))
    for a, b in zip(corners[:-1], corners[1:]):
        lo, hi = g_s[a], g_s[b]
        inside = (s >= lo - 1e-9) & (s <= hi + 1e-9)
        spline = CubicSpline(g_s[a:b + 1], g_u[:, a:b + 1], axis=1)
        out[:, inside] = spline(s[inside])
    return out
