r"""The discrete Kirchhoff triangle (DKT) as a scikit-fem element, and the deflection
reconstructed inside its triangles.

**Unknowns.** Three per vertex, named ``'w'``, ``'w_x'``, ``'w_y'`` (the deflection and
its two slopes). In a :class:`~skfem.assembly.Basis` of :class:`ElementTriDKT` alone,
vertex ``n`` owns the dofs ``3n, 3n + 1, 3n + 2`` in that order.

**Field.** The element does not interpolate w itself but the *rotation field*
:math:`\beta \approx \nabla w`, quadratic on the 6-node triangle,

.. math::  \beta(\xi) = \sum_{a=1}^{6} N_a(\xi)\, c_a ,

with the nodal vectors :math:`c_a = \nabla w_a` at the vertices and, at the midpoint
of the edge :math:`i \to j` (unit tangent :math:`s`, unit normal :math:`n`, length
:math:`l`), the discrete Kirchhoff constraints: the tangential slope of the cubic
Hermite edge interpolant and the mean normal slope,

.. math::  s\cdot c_k = \frac{3}{2l}(w_j - w_i) - \tfrac14\, s\cdot(\nabla w_i + \nabla w_j),
           \qquad n\cdot c_k = \tfrac12\, n\cdot(\nabla w_i + \nabla w_j).

In forms the DKT argument is :math:`\beta` (``u`` itself) and its gradient
:math:`\nabla\beta` (``grad(u)``, ``[i, j] = d beta_i / d x_j``); the curvature is
:math:`\kappa = \operatorname{sym}\nabla\beta`. The field reproduces
:math:`\beta = \nabla w` exactly for quadratic w (patch test).

**Deflection inside a triangle** (plots, probes, consistent loads): the reduced cubic
Hermite ("Zienkiewicz") interpolant of the same nine vertex values, the cubic whose
centroid value is fixed by :math:`w_c = \tfrac13\sum_i w_i + \tfrac16\sum_i
\nabla w_i\cdot(x_c - x_i)`. It contains all quadratics and is continuous across edges
(on an edge it is the cubic Hermite interpolant of the end values and tangential slopes).
"""
from __future__ import annotations

from numbers import Real

import numpy as np
from scipy.spatial import cKDTree
from skfem import ElementQuad1, MeshTri1
from skfem.element import DiscreteField, Element
from skfem.mapping import MappingAffine, MappingIsoparametric
from skfem.refdom import RefQuad, RefTri

from .meshes import triangulated

__all__ = ["EDGES", "DOFNAMES", "quadratic_shape_functions", "dkt_nodal_map", "ElementTriDKT",
           "bernstein_coefficients", "bernstein_polynomials", "check_triangles",
           "deflection_basis", "vertex_dofs", "find_elements", "deflection_at",
           "deflection_refined", "MINDLIN_DOFNAMES", "TYING_POINTS", "bilinear_shape_functions",
           "ElementQuadMindlin", "ElementQuadMITC4", "find_quads"]

#: the three edges (vertex pairs) of the reference triangle, in scikit-fem's facet order
EDGES = ((0, 1), (1, 2), (0, 2))
#: the dofs of each vertex, in order
DOFNAMES = ("w", "w_x", "w_y")


def quadratic_shape_functions(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""6-node quadratic shape functions on the reference triangle at local points X
    ``(2, ...)``: vertices :math:`\lambda_a(2\lambda_a - 1)`, then the midpoints of
    :data:`EDGES`, :math:`4\lambda_i\lambda_j`. Returns values (6, ...) and
    reference gradients (6, 2, ...)."""
    xi, eta = X[0], X[1]
    lam = np.array([1.0 - xi - eta, xi, eta])
    dlam = np.array([[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]])  # d lambda_a / d xi_r
    values, grads = [], []
    for a in range(3):
        values.append(lam[a] * (2.0 * lam[a] - 1.0))
        grads.append([dlam[a, r] * (4.0 * lam[a] - 1.0) for r in range(2)])
    for i, j in EDGES:
        values.append(4.0 * lam[i] * lam[j])
        grads.append([4.0 * (dlam[i, r] * lam[j] + lam[i] * dlam[j, r]) for r in range(2)])
    return np.array(values), np.array(grads)


def dkt_nodal_map(vertices: np.ndarray) -> np.ndarray:
    r"""Nodal rotation vectors of the DKT field from the vertex dofs, per element:
    ``c[e, a, :] = T[e, a, :, :] @ d[e, :]`` with the 9 dofs ``d = (w, w_x, w_y)`` of the
    three vertices and the 6 nodes a (vertices, then edge midpoints). ``vertices`` has
    shape (2, nelems, 3); returns T of shape (nelems, 6, 2, 9)."""
    nel = vertices.shape[1]
    T = np.zeros((nel, 6, 2, 9))
    for a in range(3):
        T[:, a, 0, 3 * a + 1] = 1.0
        T[:, a, 1, 3 * a + 2] = 1.0
    for k, (i, j) in enumerate(EDGES):
        edge = vertices[:, :, j] - vertices[:, :, i]                 # (2, nel)
        length = np.sqrt(np.sum(edge**2, axis=0))
        s = edge / length
        # c_k = s 3/(2l) (w_j - w_i) + A (grad w_i + grad w_j),  A = 1/2 I - 3/4 s s^T
        A = 0.5 * np.eye(2)[:, :, None] - 0.75 * s[:, None, :] * s[None, :, :]
        T[:, 3 + k, :, 3 * j] = (1.5 / length * s).T
        T[:, 3 + k, :, 3 * i] = -(1.5 / length * s).T
        for vertex in (i, j):
            T[:, 3 + k, :, 3 * vertex + 1:3 * vertex + 3] = A.transpose(2, 0, 1)
    return T


def _vertices(mapping, tind) -> np.ndarray:
    """Vertex coordinates (2, nelems, 3) of the elements ``tind`` (all if None)."""
    if not isinstance(mapping, MappingAffine):
        raise NotImplementedError("ElementTriDKT needs straight-sided triangles (MeshTri1, "
                                  f"affine mapping), got {type(mapping).__name__}")
    return mapping.F(RefTri.p, tind)


class ElementTriDKT(Element):
    r"""Discrete Kirchhoff triangle: vertex dofs (w, w_x, w_y), value
    :math:`\beta \approx \nabla w` (2 components, quadratic), grad :math:`\nabla\beta`.

    Works with :class:`~skfem.Basis`, :class:`~skfem.FacetBasis`,
    :class:`~skfem.element.ElementComposite` (e.g. ``ElementVector(ElementTriP1()) *
    ElementTriDKT()``) and ``basis.probes`` (which return :math:`\beta` at the points).
    The element keeps no per-mesh cache, so one instance serves any number of meshes."""

    nodal_dofs = 3
    maxdeg = 2
    dofnames = list(DOFNAMES)
    doflocs = np.repeat(RefTri.p.T, 3, axis=0)
    refdom = RefTri

    def gbasis(self, mapping, X, i, tind=None):
        if not 0 <= i < 9:
            self._index_error()
        T = dkt_nodal_map(_vertices(mapping, tind))[:, :, :, i]          # (nel, 6, 2)
        phi, dphi = quadratic_shape_functions(X)
        invDF = mapping.invDF(X, tind)                                      # (2, 2, nel, nqp)
        value, grad = _combine(T, phi, dphi, invDF)
        return (DiscreteField(value=value, grad=grad),)

    def basis_all(self, mapping, X, tind=None) -> tuple[np.ndarray, np.ndarray]:
        r"""All nine basis functions at once (the fast path of the shell kernel):
        values :math:`\beta_i` of shape (9, 2, nelems, nqp) and gradients
        :math:`\nabla\beta_i` of shape (9, 2, 2, nelems, nqp)."""
        T = dkt_nodal_map(_vertices(mapping, tind))                         # (nel, 6, 2, 9)
        phi, dphi = quadratic_shape_functions(X)
        invDF = mapping.invDF(X, tind)
        values, grads = [], []
        for i in range(9):
            value, grad = _combine(T[:, :, :, i], phi, dphi, invDF)
            values.append(value)
            grads.append(grad)
        return np.array(values), np.array(grads)


def _combine(T, phi, dphi, invDF):
    """beta = sum_a N_a c_a and grad beta = sum_a c_a (x) grad N_a for one basis function."""
    if phi.ndim == 2:                       # points shared by all elements: (6, nqp)
        Tt = T.transpose(0, 2, 1)                                   # (nel, 2, 6)
        value = (Tt @ phi).transpose(1, 0, 2)
        nq = phi.shape[1]
        H = (Tt @ dphi.reshape(6, 2 * nq)).reshape(-1, 2, 2, nq)    # (nel, c, r, q)
        grad = np.einsum("rjeq,ecrq->cjeq", invDF, H)
        return value, grad
    value = np.einsum("eac,aeq->ceq", T, phi)     # points per element: (6, nel, nqp)
    dphi_x = np.einsum("rjeq,areq->ajeq", invDF, dphi)
    grad = np.einsum("eac,ajeq->cjeq", T, dphi_x)
    return value, grad


# ------------------------------------------------------------------ deflection inside

#: multi-indices of the cubic Bernstein polynomials: 3 vertices, 6 edge points, centre
_BERNSTEIN = ((3, 0, 0), (0, 3, 0), (0, 0, 3),
              (2, 1, 0), (1, 2, 0), (0, 2, 1), (0, 1, 2), (2, 0, 1), (1, 0, 2),
              (1, 1, 1))
#: for each edge Bernstein coefficient: (vertex it sits next to, the other vertex)
_EDGE_POINTS = ((0, 1), (1, 0), (1, 2), (2, 1), (0, 2), (2, 0))


def bernstein_coefficients(vertices: np.ndarray) -> np.ndarray:
    r"""Map from the 9 vertex dofs to the 10 cubic Bernstein coefficients of the reduced
    Hermite interpolant, per element: shape (nelems, 10, 9). Vertex coefficients are
    :math:`w_i`, the edge ones :math:`w_i + \tfrac13\nabla w_i\cdot(x_j - x_i)`, and the
    centre one follows from the centroid value :math:`w_c`,
    :math:`b_{111} = (27 w_c - \sum b_{vertex} - 3\sum b_{edge})/6`."""
    nel = vertices.shape[1]
    B = np.zeros((nel, 10, 9))
    for a in range(3):
        B[:, a, 3 * a] = 1.0
    for m, (i, j) in enumerate(_EDGE_POINTS):
        B[:, 3 + m, 3 * i] = 1.0
        B[:, 3 + m, 3 * i + 1:3 * i + 3] = ((vertices[:, :, j] - vertices[:, :, i]) / 3.0).T
    centroid = vertices.mean(axis=2)
    wc = np.zeros((nel, 9))
    for i in range(3):
        wc[:, 3 * i] = 1.0 / 3.0
        wc[:, 3 * i + 1:3 * i + 3] = ((centroid - vertices[:, :, i]) / 6.0).T
    B[:, 9] = (27.0 * wc - B[:, :3].sum(axis=1) - 3.0 * B[:, 3:9].sum(axis=1)) / 6.0
    return B


def bernstein_polynomials(X: np.ndarray) -> np.ndarray:
    r"""The cubic Bernstein polynomials :math:`\frac{3!}{\alpha!}\lambda^\alpha` at local
    points X (2, ...): shape (10, ...)."""
    lam = np.array([1.0 - X[0] - X[1], X[0], X[1]])
    factorial = (1, 1, 2, 6)
    out = []
    for alpha in _BERNSTEIN:
        c = 6.0 / np.prod([factorial[k] for k in alpha])
        out.append(c * lam[0]**alpha[0] * lam[1]**alpha[1] * lam[2]**alpha[2])
    return np.array(out)


def check_triangles(mesh) -> None:
    """Raise a TypeError unless ``mesh`` is a ``MeshTri1``: the DKT and its reconstructed
    deflection live on straight triangles only."""
    if not isinstance(mesh, MeshTri1):
        raise TypeError(f"mesh must be a skfem MeshTri1 (straight triangles) for the DKT "
                        f"deflection, got {type(mesh).__name__} (triangulate a quad mesh with "
                        "skwrinkle.meshes.triangulated)")


def deflection_basis(mesh: MeshTri1, X: np.ndarray, elements=None) -> np.ndarray:
    """Reduced Hermite basis functions psi_i, i = 0..8 (dof order of
    :class:`ElementTriDKT`): w = sum_i psi_i d_i. ``X`` are local points (2, nqp) shared
    by all ``elements`` (default all) or (2, nel, nqp) one set per element. Returns
    (9, nel, nqp)."""
    check_triangles(mesh)
    tind = np.arange(mesh.nelements) if elements is None else np.asarray(elements)
    vertices = mesh.p[:, mesh.t[:, tind]].transpose(0, 2, 1)               # (2, nel, 3)
    B = bernstein_coefficients(vertices)
    P = bernstein_polynomials(X)
    if P.ndim == 2:
        return np.einsum("ebi,bq->ieq", B, P)
    return np.einsum("ebi,beq->ieq", B, P)


def vertex_dofs(mesh: MeshTri1, dofs: np.ndarray) -> np.ndarray:
    """Element-wise dof values (9, nelems) from per-vertex values ``dofs`` (3, nvertices)
    (rows w, w_x, w_y)."""
    check_triangles(mesh)
    dofs = np.asarray(dofs, dtype=float)
    if dofs.shape != (3, mesh.nvertices):
        raise ValueError(f"dofs must have shape (3, nvertices) = (3, {mesh.nvertices}) "
                         f"(rows w, w_x, w_y), got {dofs.shape}")
    return dofs[:, mesh.t].transpose(1, 0, 2).reshape(9, -1)


def find_elements(mesh: MeshTri1, points: np.ndarray, tol: float = 1e-10):
    """Element and local coordinates (2, npts) of each point (2, npts), tolerant to
    round-off on the boundary (a point counts as inside when its smallest barycentric
    coordinate is above -tol). Raises ValueError for points outside the mesh."""
    check_triangles(mesh)
    points = np.atleast_2d(np.asarray(points, dtype=float))
    if points.shape[0] != 2:
        raise ValueError(f"points must have shape (2, npoints), got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ValueError("points contain NaN or inf")
    npts = points.shape[1]
    cells, lam_min = nearest_triangles(mesh.p, mesh.t, points)
    lost = np.nonzero(lam_min < -tol)[0]
    for p in lost:                                      # rare: search every element
        c, m = _best_candidate(mesh.p, mesh.t, points[:, [p]], np.arange(mesh.nelements)[None, :])
        cells[p], lam_min[p] = c[0], m[0]
    outside = np.nonzero(lam_min < -tol)[0]
    if outside.size:
        low, high = mesh.p.min(axis=1), mesh.p.max(axis=1)
        raise ValueError(f"{outside.size} of {npts} points lie outside the mesh, "
                         f"e.g. {points[:, outside[0]].tolist()} (the mesh spans x in "
                         f"[{low[0]:g}, {high[0]:g}], y in [{low[1]:g}, {high[1]:g}])")
    x0 = mesh.p[:, mesh.t[0, cells]]
    J = np.stack([mesh.p[:, mesh.t[1, cells]] - x0, mesh.p[:, mesh.t[2, cells]] - x0], axis=1)
    X = np.linalg.solve(J.transpose(2, 0, 1), (points - x0).T[:, :, None])[:, :, 0].T
    return cells, X


def nearest_triangles(p: np.ndarray, t: np.ndarray, points: np.ndarray, k: int = 8):
    """For each of ``points`` (2, n), the triangle of ``t`` (3, nt) on the vertices ``p``
    that holds it best among the ``k`` whose centroids are nearest, and its smallest
    barycentric coordinate there (>= 0 inside it, < 0 outside)."""
    k = min(k, t.shape[1])
    _, cand = cKDTree(p[:, t].mean(axis=1).T).query(points.T, k=k)
    return _best_candidate(p, t, points, cand.reshape(points.shape[1], k))


def _best_candidate(p, t, points, cand):
    """Among candidate elements (npts, k), the one maximising the smallest barycentric
    coordinate of each point."""
    v = p[:, t[:, cand]]                                  # (2, 3, npts, k)
    d1, d2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    r = points[:, :, None] - v[:, 0]
    det = d1[0] * d2[1] - d1[1] * d2[0]
    l1 = (r[0] * d2[1] - r[1] * d2[0]) / det
    l2 = (d1[0] * r[1] - d1[1] * r[0]) / det
    lam_min = np.minimum(np.minimum(l1, l2), 1.0 - l1 - l2)
    best = np.argmax(lam_min, axis=1)
    rows = np.arange(cand.shape[0])
    return cand[rows, best].copy(), lam_min[rows, best].copy()


def deflection_at(mesh: MeshTri1, dofs: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The reconstructed deflection w at points (2, npts), from per-vertex values ``dofs``
    (3, nvertices) = (w, w_x, w_y)."""
    cells, X = find_elements(mesh, points)
    psi = deflection_basis(mesh, X[:, :, None], elements=cells)[:, :, 0]   # (9, npts)
    return np.einsum("ip,ip->p", psi, vertex_dofs(mesh, dofs)[:, cells])


def deflection_refined(mesh: MeshTri1, dofs: np.ndarray, nrefs: int = 2):
    """The reconstructed deflection on each triangle subdivided ``nrefs`` times, for
    plots: returns (MeshTri1 with per-element copies of the nodes, w at its nodes)."""
    check_triangles(mesh)
    if isinstance(nrefs, bool) or not isinstance(nrefs, Real) or int(nrefs) != nrefs or nrefs < 0:
        raise ValueError(f"nrefs must be a non-negative integer, got {nrefs!r}")
    sub = MeshTri1.init_refdom().refined(int(nrefs))
    psi = deflection_basis(mesh, sub.p)                                   # (9, nel, nsub)
    w = np.einsum("ieq,ie->eq", psi, vertex_dofs(mesh, dofs))
    x = mesh.p[:, mesh.t]                                                 # (2, 3, nel)
    lam = np.array([1.0 - sub.p[0] - sub.p[1], sub.p[0], sub.p[1]])       # (3, nsub)
    p = np.einsum("cae,aq->ceq", x, lam).reshape(2, -1)
    t = (sub.t[:, None, :] + sub.p.shape[1] * np.arange(mesh.nelements)[None, :, None])
    return MeshTri1(p, t.reshape(3, -1)), w.ravel()


# ------------------------------------------------------------------ Reissner-Mindlin quads

#: the dofs of each node of the Reissner-Mindlin quadrilaterals: the deflection and the
#: rotation vector theta, named like the DKT slopes because theta ~ grad w in the thin limit
MINDLIN_DOFNAMES = ("w", "w_x", "w_y")
#: the tying points of MITC4 on scikit-fem's reference square [0, 1]^2: the midpoints of
#: the edges eta = 0 and eta = 1 (for gamma_xi), xi = 0 and xi = 1 (for gamma_eta)
TYING_POINTS = {"A": (0.5, 0.0), "C": (0.5, 1.0), "D": (0.0, 0.5), "B": (1.0, 0.5)}


def bilinear_shape_functions(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four bilinear shape functions of scikit-fem's ``ElementQuad1`` (nodes (0, 0),
    (1, 0), (1, 1), (0, 1)) at local points X (2, ...): values (4, ...), reference
    gradients (4, 2, ...)."""
    xi, eta = X[0], X[1]
    values = np.array([(1 - xi) * (1 - eta), xi * (1 - eta), xi * eta, (1 - xi) * eta])
    grads = np.array([[eta - 1, xi - 1], [1 - eta, -xi], [eta, xi], [-eta, 1 - xi]])
    return values, grads


class ElementQuadMindlin(Element):
    r"""Bilinear Reissner-Mindlin plate quadrilateral with *fully integrated* shear: the
    element that locks (kept to show it, ``tutorials/07_shear_locking.py``).

    Nodal dofs (w, w_x, w_y) = (w, :math:`\theta_x`, :math:`\theta_y`), all bilinear;
    :math:`\theta` is the rotation vector with :math:`\theta\approx\nabla w` in the thin
    limit (so supports and pins treat it like the DKT slopes). The value of a basis
    function stacks the rotation and the transverse shear strain, four rows
    :math:`(\theta_x, \theta_y, \gamma_x, \gamma_y)`; ``grad`` is :math:`\nabla\theta`
    (2, 2). Here :math:`\gamma = \nabla w - \theta` pointwise; :class:`ElementQuadMITC4`
    replaces it by the assumed strain. Works with :class:`~skfem.Basis` and
    :class:`~skfem.element.ElementComposite` on ``MeshQuad1``."""

    nodal_dofs = 3
    maxdeg = 2
    dofnames = list(MINDLIN_DOFNAMES)
    doflocs = np.repeat(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), 3, axis=0)
    refdom = RefQuad

    def gbasis(self, mapping, X, i, tind=None):
        if not 0 <= i < 12:
            self._index_error()
        values, grads = self.basis_all(mapping, X, tind)
        return (DiscreteField(value=values[i], grad=grads[i]),)

    def basis_all(self, mapping, X, tind=None) -> tuple[np.ndarray, np.ndarray]:
        r"""All twelve basis functions at once: values :math:`(\theta, \gamma)` of shape
        (12, 4, nelems, nqp) and :math:`\nabla\theta` of shape (12, 2, 2, nelems, nqp)."""
        phi, dphi = bilinear_shape_functions(X)
        invDF = mapping.invDF(X, tind)                                  # (2, 2, nel, nqp)
        if phi.ndim == 2:
            phi = np.broadcast_to(phi[:, None, :], (4,) + invDF.shape[2:])
            dphi = np.broadcast_to(dphi[:, :, None, :], (4, 2) + invDF.shape[2:])
        dphi_x = np.einsum("rjeq,areq->ajeq", invDF, dphi)             # grad N_a
        shape = (12,) + invDF.shape[2:]
        values = np.zeros((12, 4) + shape[1:])
        grads = np.zeros((12, 2, 2) + shape[1:])
        for a in range(4):
            for c in range(2):
                values[3 * a + 1 + c, c] = phi[a]
                grads[3 * a + 1 + c, c] = dphi_x[a]
        values[:, 2:] = self.shear_strains(mapping, X, tind, phi, dphi_x)
        return values, grads

    def shear_strains(self, mapping, X, tind, phi, dphi_x) -> np.ndarray:
        r""":math:`\gamma = \nabla w - \theta` of each basis function, (12, 2, nel, nqp)."""
        gamma = np.zeros((12, 2) + phi.shape[1:])
        for a in range(4):
            gamma[3 * a] = dphi_x[a]
            gamma[3 * a + 1, 0] = -phi[a]
            gamma[3 * a + 2, 1] = -phi[a]
        return gamma


class ElementQuadMITC4(ElementQuadMindlin):
    r"""MITC4 (Bathe & Dvorkin 1985): :class:`ElementQuadMindlin` with the transverse
    shear strain interpolated from its tangential values at the edge midpoints.

    With covariant components :math:`\gamma_r = g_r\cdot(\nabla w - \theta)`,
    :math:`g_r = \partial x/\partial\xi_r`, sampled at the midpoints A, C of the edges
    :math:`\eta = 0, 1` and D, B of :math:`\xi = 0, 1` (:data:`TYING_POINTS`),

    .. math::  \hat\gamma_\xi = (1-\eta)\,\gamma_\xi^A + \eta\,\gamma_\xi^C, \qquad
               \hat\gamma_\eta = (1-\xi)\,\gamma_\eta^D + \xi\,\gamma_\eta^B, \qquad
               \hat\gamma = J^{-T}(\hat\gamma_\xi, \hat\gamma_\eta).

    On an edge, :math:`g\cdot\nabla w` is the constant difference quotient of the
    linear trace of w and :math:`\theta` is linear, so the tying value is the edge mean
    of the tangential shear: a pure bending state (:math:`\theta = \nabla w` in the edge
    means) has no shear energy, which is why the element does not lock."""

    def shear_strains(self, mapping, X, tind, phi, dphi_x) -> np.ndarray:
        xi, eta = X[0], X[1]
        nodes = mapping.F(np.array([[0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]]), tind)
        covariant = {}
        for name, point in TYING_POINTS.items():
            r = 0 if name in "AC" else 1
            tphi, tdphi = bilinear_shape_functions(np.array(point))
            g = np.einsum("cea,a->ce", nodes, tdphi[:, r])              # (2, nel)
            gamma = np.zeros((12,) + g.shape[1:])
            for a in range(4):
                gamma[3 * a] = tdphi[a, r]
                gamma[3 * a + 1] = -tphi[a] * g[0]
                gamma[3 * a + 2] = -tphi[a] * g[1]
            covariant[name] = gamma[..., None]                          # (12, nel, 1)
        if xi.ndim == 1:
            xi, eta = xi[None, :], eta[None, :]
        g_xi = (1 - eta) * covariant["A"] + eta * covariant["C"]        # (12, nel, nqp)
        g_eta = (1 - xi) * covariant["D"] + xi * covariant["B"]
        invDF = mapping.invDF(X, tind)
        return np.einsum("rjeq,ireq->ijeq", invDF, np.stack([g_xi, g_eta], axis=1))


def find_quads(mesh, points: np.ndarray):
    """Element and local coordinates (2, npts) on scikit-fem's reference square of each
    point (2, npts) of a ``MeshQuad1``; a ValueError for points outside the mesh."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    cells, _ = find_elements(triangulated(mesh), points)      # quad e -> triangles 2e, 2e + 1
    cells = cells // 2
    mapping = MappingIsoparametric(mesh, ElementQuad1())
    X = mapping.invF(points[:, :, None], tind=cells)[:, :, 0]
    return cells, X
