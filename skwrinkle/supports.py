r"""Every change of unknowns :math:`x = T y`: supports in rotated (skew) frames, tied dofs.

A model seen through :math:`x = T y` (:class:`Reduced`) has the internal forces
:math:`T^T f(Ty)`, the tangent :math:`T^T K T`, the loads :math:`T^T f_{ext}`, and the
mass and damping forms :math:`T^T M T`. Each unknown :math:`y_j` takes the place (the
number) of one parent dof, its *slot*; T differs from that selection S only on the
rows of the dofs that change (rotated pairs, tied dofs), so with :math:`E = T - S`

.. math::  T^T K T = S^T K S + E^T K S + S^T K E + E^T K E

touches only those rows and columns. Two uses:

**Skew supports.** A free-floating membrane under self-equilibrated loads needs exactly
three in-plane supports to remove its rigid-body motion. Where symmetry says how a node
moves (a node on a diagonal of the corner-loaded square stays on it), the support is
skew: the displacement component *across* the line is held. :func:`in_rotated_frame`
expresses chosen nodal displacement pairs in rotated axes (:func:`rotation_matrix`),

.. math::  \begin{bmatrix} u \\ v \end{bmatrix} =
           \begin{bmatrix} \cos\alpha & -\sin\alpha \\ \sin\alpha & \cos\alpha \end{bmatrix}
           \begin{bmatrix} a \\ b \end{bmatrix},

so the new system in y has the same dof numbering (a in the u slot, b in the v slot)
and a skew support is an ordinary fixed dof (the b slot).

**Tied dofs.** :func:`tie` makes the dofs of each group move together (e.g. an edge
held straight: all its normal displacements equal one master dof, the first of the
group, whose slot the group's unknown takes).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

__all__ = ["Reduced", "Tied", "tie", "rotation_matrix", "in_rotated_frame"]


@dataclasses.dataclass(frozen=True, eq=False)
class Reduced:
    r"""A model (``ndofs``, ``internal(x) -> (f, K)``) seen through x = T y:
    ``internal(y)`` returns :math:`T^T f(Ty)` and :math:`T^T K T`.

    ``slots[j]`` is the parent dof whose place the unknown :math:`y_j` takes (the rows
    of T that are the unit row :math:`e_j`, T's other rows being the dofs that change);
    ``None`` for a square T that keeps the numbering (a rotation)."""

    parent: object
    T: sp.csr_matrix
    slots: np.ndarray | None = None
    _change: tuple = dataclasses.field(init=False, repr=False, compare=False)

    def __post_init__(self):
        T = sp.csr_matrix(self.T)
        n, m = T.shape
        if self.slots is None:
            if n != m:
                raise ValueError(f"T of shape {T.shape} is not square: give the slots of "
                                 "the reduced unknowns")
            S = sp.identity(n, format="csr")
        else:
            slots = np.asarray(self.slots, dtype=np.int64)
            if slots.shape != (m,):
                raise ValueError(f"slots must give one parent dof per column of T ({m}), "
                                 f"got shape {slots.shape}")
            S = sp.csr_matrix((np.ones(m), (slots, np.arange(m))), shape=(n, m))
            object.__setattr__(self, "slots", slots)
        E = (T - S).tocsr()                       # nonzero only on the rows that change
        E.eliminate_zeros()
        object.__setattr__(self, "T", T)
        object.__setattr__(self, "_change", (T.T.tocsr(), E, E.T.tocsr()))

    @property
    def ndofs(self) -> int:
        return self.T.shape[1]

    def full(self, y) -> np.ndarray:
        """The parent's dof vector x = T y."""
        return self.T @ y

    def reduce(self, f) -> np.ndarray:
        """A parent's force vector seen by y: T^T f."""
        return self._change[0] @ f

    def matrix(self, K) -> sp.csr_matrix:
        """A parent's matrix (tangent, damping form) seen by y: T^T K T."""
        _, E, Et = self._change
        K = sp.csr_matrix(K)
        KS = K if self.slots is None else K[:, self.slots]
        KE = K @ E
        if self.slots is None:
            return (KS + Et @ KS + KE + Et @ KE).tocsr()
        return (KS[self.slots] + Et @ KS + KE[self.slots] + Et @ KE).tocsr()

    def lumped(self, mass) -> np.ndarray:
        """A lumped (diagonal) mass seen by y: the diagonal of T^T M T, which must itself
        be diagonal (a rotated pair of dofs needs equal masses)."""
        mass = np.asarray(mass, dtype=float)
        M = (self._change[0] @ sp.diags(mass) @ self.T).tocsr()
        if abs(M - sp.diags(M.diagonal())).max() > 1e-12 * max(mass.max(), 1e-300):
            raise ValueError("lumped masses differ within a rotated pair of dofs")
        return M.diagonal()

    def internal(self, y):
        r""":math:`T^T f(Ty)` and :math:`T^T K(Ty)\,T`."""
        f, K = self.parent.internal(self.T @ y)
        return self.reduce(f), self.matrix(K)

    def index(self, dofs) -> np.ndarray:
        """Reduced indices of parent dofs (e.g. fixed dofs): the unknowns in their slots.
        A dof without a slot (tied to another) raises: prescribe its group's first dof
        (which prescribes the whole group) or leave it free."""
        dofs = np.asarray(dofs, dtype=np.int64)
        if self.slots is None:
            return dofs
        column = np.full(self.T.shape[0], -1)
        column[self.slots] = np.arange(self.ndofs)
        slaves = dofs[column[dofs] < 0]
        if slaves.size:
            raise ValueError(f"dofs {slaves[:5].tolist()} are tied to others: prescribe their "
                             "group's first dof or leave them free")
        return column[dofs]


#: the reduction of :func:`tie` (the name it had in :mod:`skwrinkle.shell`)
Tied = Reduced


def tie(parent, groups) -> Reduced:
    """The model ``parent`` with the dofs of each group (array of parent dofs) tied to the
    group's first dof: x = T y with one unknown per group, in the first dof's slot."""
    n = parent.ndofs
    master = np.arange(n)
    for group in groups:
        group = np.asarray(group, dtype=np.int64)
        if group.size:
            master[group] = group[0]
    keep = np.unique(master)
    column = np.full(n, -1)
    column[keep] = np.arange(keep.size)
    T = sp.csr_matrix((np.ones(n), (np.arange(n), column[master])), shape=(n, keep.size))
    return Reduced(parent, T, keep)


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
    :func:`rotation_matrix`), with the same dof numbering: internal forces, loads, mass,
    damping gradient form and energy seen through x = T y (:class:`Reduced`). Lumped
    masses must be equal within each rotated pair."""
    frame = Reduced(system, T)
    changes = {"internal": frame.internal, "external": frame.reduce(system.external)}
    if getattr(system, "mass", None) is not None:
        changes["mass"] = frame.lumped(system.mass)
    if getattr(system, "gradient", None) is not None:
        changes["gradient"] = frame.matrix(system.gradient)
    if getattr(system, "energy", None) is not None:
        energy = system.energy
        changes["energy"] = lambda y: energy(frame.full(y))
    return dataclasses.replace(system, **changes)
