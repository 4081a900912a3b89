r"""Dead loads on the shell as load vectors: a pressure over the surface, a force per
length along a named boundary, point forces.

The deflection that a load works through is the DKT's reconstructed cubic one
(:func:`~skwrinkle.elements.deflection_basis`), so out-of-plane loads may also load the
slopes; the in-plane ones work through the Lagrange shape functions. On the MITC4 shell
(``model.family == 'mitc4'``) w is bilinear and independent of the rotations: every
load works through the bilinear shape functions, out-of-plane loads on w alone.
"""
from __future__ import annotations

from numbers import Integral

import numpy as np

from ..elements import bilinear_shape_functions, deflection_basis, find_elements, find_quads
from .boundary_conditions import boundary_facets
from .forms import IN_PLANE, as_columns, as_field


def pressure(model, q, kind: str = "lumped") -> np.ndarray:
    r"""Load vector of a dead pressure q [MPa] along +z (a number or a callable
    ``q(x)`` of the global coordinates x (2, nelems, nqp)): :math:`\int q\,\delta w\,dA`.
    ``kind='lumped'`` puts :math:`\int q\,\lambda_a\,dA` on the w dof of each vertex
    (the usual DKT load); ``'consistent'`` integrates q against the reduced cubic
    Hermite deflection (:func:`~skwrinkle.elements.deflection_basis`), which also loads
    the slopes. On the MITC4 shell both kinds are :math:`\int q\,N_a\,dA` on the w dofs
    (w is bilinear, so the consistent load loads no rotation)."""
    if kind not in ("lumped", "consistent"):
        raise ValueError(f"kind = {kind!r} is not allowed: choose 'lumped' or 'consistent'")
    xq = model.quadrature_points()
    qv = as_field(q, xq, model.dx.shape, "pressure q",
                  "nelems, nqp: one value per quadrature point")
    X = model.kernel.scalar_basis.X
    if model.family == "mitc4":
        fa = np.einsum("aq,eq,eq->ae", bilinear_shape_functions(X)[0], qv, model.dx)
        f = np.zeros(model.ndofs)
        np.add.at(f, model.dofs.w[model.mesh.t], fa)
        return f
    edofs = model.kernel.element_dofs[-9:]
    if kind == "lumped":
        lam = np.array([1.0 - X[0] - X[1], X[0], X[1]])
        fa = np.einsum("aq,eq,eq->ae", lam, qv, model.dx)
        f = np.zeros(model.ndofs)
        np.add.at(f, edofs[0::3], fa)
        return f
    psi = deflection_basis(model.mesh, X)
    fe = np.einsum("ieq,eq,eq->ie", psi, qv, model.dx)
    return np.bincount(edofs.ravel(), weights=fe.ravel(), minlength=model.ndofs)


def edge_load(model, boundary: str, force, intorder: int = 4) -> np.ndarray:
    r"""Load vector of a force per length ``force = (f_x, f_y, f_z)`` [N/mm] on the
    named boundary (each component a number or a callable of the coordinates
    (2, nfacets, npoints)): :math:`\int_\Gamma f\cdot\delta(u, v, w)\,ds`. The
    deflection along an edge is the cubic Hermite interpolant of the end values and
    tangential slopes (the trace of the reconstructed w), so f_z also loads the
    slopes."""
    mesh = model.mesh
    facets = boundary_facets(mesh, boundary)
    if isinstance(force, (str, bytes)) or not hasattr(force, "__len__"):
        raise TypeError(f"force must be the three components (f_x, f_y, f_z) [N/mm], got "
                        f"{type(force).__name__} {force!r}")
    if len(force) != 3:
        raise ValueError(f"force must have three components (f_x, f_y, f_z), got {len(force)}")
    if isinstance(intorder, (bool, np.bool_)) or not isinstance(intorder, Integral) or intorder < 1:
        raise ValueError(f"intorder must be a positive integer, got {intorder!r}")
    s, wts = np.polynomial.legendre.leggauss(int(np.ceil((intorder + 1) / 2)))
    s, wts = 0.5 * (s + 1.0), 0.5 * wts
    a, b = mesh.p[:, mesh.facets[0, facets]], mesh.p[:, mesh.facets[1, facets]]
    xq = a[:, :, None] + (b - a)[:, :, None] * s
    length = np.linalg.norm(b - a, axis=0)
    values = [as_field(fc, xq, xq.shape[1:], f"force component {name}",
                       "nfacets, npoints: one value per quadrature point of the edges")
              for name, fc in zip(("f_x", "f_y", "f_z"), force)]
    f = np.zeros(model.ndofs)
    ends = mesh.facets[:, facets]
    d = model.dofs
    # in-plane: Lagrange shape functions along the edge
    if model.in_plane in ("P1", "Q1"):
        shapes = [(1.0 - s, ends[0]), (s, ends[1])]
        mid = None
    else:
        shapes = [((1.0 - s) * (1.0 - 2.0 * s), ends[0]), (s * (2.0 * s - 1.0), ends[1])]
        mid = 4.0 * s * (1.0 - s)
    for comp, (vdofs, mdofs) in enumerate(((d.u, d.u_mid), (d.v, d.v_mid))):
        for phi, nodes in shapes:
            np.add.at(f, vdofs[nodes], (values[comp] * phi * wts).sum(axis=1) * length)
        if mid is not None:
            np.add.at(f, mdofs[facets], (values[comp] * mid * wts).sum(axis=1) * length)
    if model.family == "mitc4":                    # out of plane: w linear along the edge
        for phi, nodes in shapes:
            np.add.at(f, d.w[nodes], (values[2] * phi * wts).sum(axis=1) * length)
        return f
    # out of plane: cubic Hermite along the edge, slopes along the unit tangent
    tangent = (b - a) / length
    h_w = [(1 - 3 * s**2 + 2 * s**3, ends[0]), (3 * s**2 - 2 * s**3, ends[1])]
    h_s = [(s - 2 * s**2 + s**3, ends[0]), (-s**2 + s**3, ends[1])]
    for h, nodes in h_w:
        np.add.at(f, d.w[nodes], (values[2] * h * wts).sum(axis=1) * length)
    for h, nodes in h_s:
        m = (values[2] * h * wts).sum(axis=1) * length**2
        np.add.at(f, d.w_x[nodes], m * tangent[0])
        np.add.at(f, d.w_y[nodes], m * tangent[1])
    return f


def point_load(model, points, forces) -> np.ndarray:
    """Load vector of point forces ``forces`` (3, npoints) = (F_x, F_y, F_z) [N] at
    ``points`` (2, npoints) (a single point and force may be given as 2- and
    3-vectors). F_z acts through the reconstructed deflection, so a force at a
    vertex loads only its w dof (on the MITC4 shell, through the bilinear w)."""
    points = as_columns(points, 2, "points", "(x, y)")
    forces = as_columns(forces, 3, "forces", "(F_x, F_y, F_z)")
    if forces.shape[1] != points.shape[1]:
        raise ValueError(f"forces must have shape (3, {points.shape[1]}) for "
                         f"{points.shape[1]} points, got {forces.shape}")
    if model.family == "mitc4":
        cells, X = find_quads(model.mesh, points)
        phi, _ = bilinear_shape_functions(X)
        f = np.zeros(model.ndofs)
        t = model.mesh.t[:, cells]
        for comp, dofs in enumerate((model.dofs.u, model.dofs.v, model.dofs.w)):
            np.add.at(f, dofs[t], forces[comp] * phi)
        return f
    cells, X = find_elements(model.mesh, points)
    edofs = model.kernel.element_dofs[:, cells]
    ns = model.kernel.nscalar
    element = IN_PLANE[model.in_plane]()
    f = np.zeros(model.ndofs)
    for s_ in range(ns):
        phi, _ = element.lbasis(X, s_)
        np.add.at(f, edofs[2 * s_], forces[0] * phi)
        np.add.at(f, edofs[2 * s_ + 1], forces[1] * phi)
    psi = deflection_basis(model.mesh, X[:, :, None], elements=cells)[:, :, 0]
    np.add.at(f, edofs[2 * ns:], forces[2] * psi)
    return f
