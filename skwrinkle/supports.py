r"""Supports in rotated (skew) frames.

A free-floating membrane under self-equilibrated loads needs exactly three in-plane
supports to remove its rigid-body motion. Where symmetry says how a node moves (a node
on a diagonal of the corner-loaded square stays on it), the support is skew: the
displacement component *across* the line is held. :func:`in_rotated_frame` expresses
chosen nodal displacement pairs in rotated axes,

.. math::  \begin{bmatrix} u \\ v \end{bmatrix} =
           \begin{bmatrix} \cos\alpha & -\sin\alpha \\ \sin\alpha & \cos\alpha \end{bmatrix}
           \begin{bmatrix} a \\ b \end{bmatrix}, \qquad x = T y,

so the new system in y has the same dof numbering (a in the u slot, b in the v slot),
internal forces :math:`T^T f(Ty)`, tangent :math:`T^T K T` and loads :math:`T^T f_{ext}`,
and a skew support is an ordinary fixed dof (the b slot).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp


def rotation_matrix(ndofs: int, u_dofs, v_dofs, angles) -> sp.csr_matrix:
    """Orthogonal T (x = T y) rotating the pairs (u_dofs[i], v_dofs[i]) by angles[i]."""
    u, v = np.atleast_1d(u_dofs).astype(int), np.atleast_1d(v_dofs).astype(int)
    a = np.broadcast_to(np.atleast_1d(np.asarray(angles, float)), u.shape)
    if u.shape != v.shape or u.ndim != 1:
        raise ValueError("u_dofs and v_dofs must be 1-D index arrays of the same length")
    if np.intersect1d(u, v).size or np.unique(np.r_[u, v]).size != 2 * u.size:
        raise ValueError("each rotated dof must appear once (u_dofs and v_dofs disjoint)")
    c, s = np.cos(a), np.sin(a)
    rest = np.setdiff1d(np.arange(ndofs), np.r_[u, v])
    rows = np.r_[rest, u, u, v, v]
    cols = np.r_[rest, u, v, u, v]
    vals = np.r_[np.ones(rest.size), c, -s, s, c]
    return sp.csr_matrix((vals, (rows, cols)), shape=(ndofs, ndofs))


def in_rotated_frame(system, T: sp.spmatrix):
    """The same problem in the unknowns y = T^T x (T orthogonal from
    :func:`rotation_matrix`). Lumped masses must be equal within each rotated pair."""
    T = sp.csr_matrix(T)
    Tt = T.T.tocsr()
    E = (T - sp.identity(T.shape[0], format="csr")).tocsr()   # nonzero only on rotated pairs
    E.eliminate_zeros()
    Et = E.T.tocsr()
    internal = system.internal

    def rotated_internal(y):
        # T^T K T = K + E^T K + K E + E^T K E, touching only the rotated rows and columns
        f, K = internal(T @ y)
        K = sp.csr_matrix(K)
        KE = K @ E
        return Tt @ f, (K + Et @ K + KE + Et @ KE).tocsr()

    changes = {"internal": rotated_internal, "external": Tt @ system.external}
    if getattr(system, "mass", None) is not None:
        M = (Tt @ sp.diags(system.mass) @ T).tocsr()
        if abs(M - sp.diags(M.diagonal())).max() > 1e-12 * max(system.mass.max(), 1e-300):
            raise ValueError("lumped masses differ within a rotated pair of dofs")
        changes["mass"] = M.diagonal()
    if getattr(system, "gradient", None) is not None:
        changes["gradient"] = (Tt @ system.gradient @ T).tocsr()
    if getattr(system, "energy", None) is not None:
        energy = system.energy
        changes["energy"] = lambda y: energy(T @ y)
    return dataclasses.replace(system, **changes)
