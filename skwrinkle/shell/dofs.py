"""Where every unknown of the shell sits: the global dof layout (:class:`ShellDofs`) and
the order of the composite element's local basis functions (:func:`composite_parts`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem.assembly import Dofs

PRESCRIBABLE = ("u", "v", "w", "w_x", "w_y")


@dataclass(frozen=True, eq=False)
class ShellDofs:
    """Where every unknown of the shell sits in the global dof vector.

    Per vertex k (``mesh.p[:, k]``): ``u[k], v[k], w[k], w_x[k], w_y[k]`` are global dof
    indices (scikit-fem numbering: vertex k owns ``5k .. 5k + 4`` in this order).
    With P2 in-plane elements, ``u_mid[f], v_mid[f]`` are the in-plane dofs at the
    midpoint of facet f (``mesh.facets[:, f]``), numbered after all vertex dofs; for
    P1 they are empty. ``ndofs`` is the length of the shell's dof vector; unknowns of
    other parts (pins, cables) may be appended after it."""

    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    w_x: np.ndarray
    w_y: np.ndarray
    u_mid: np.ndarray
    v_mid: np.ndarray
    ndofs: int

    @property
    def membrane(self) -> np.ndarray:
        """All in-plane dofs (vertices and midpoints), sorted."""
        return np.sort(np.concatenate([self.u, self.v, self.u_mid, self.v_mid]))

    @property
    def bending(self) -> np.ndarray:
        """All DKT dofs (w, w_x, w_y of every vertex), sorted."""
        return np.sort(np.concatenate([self.w, self.w_x, self.w_y]))

    @property
    def vertex_dofs(self) -> np.ndarray:
        """(5, nvertices): rows u, v, w, w_x, w_y."""
        return np.array([self.u, self.v, self.w, self.w_x, self.w_y])

    def of(self, name: str) -> np.ndarray:
        """The dofs named 'u', 'v', 'w', 'w_x', 'w_y' at the vertices."""
        if name not in PRESCRIBABLE:
            raise ValueError(f"dof name {name!r} is not known: choose one of {PRESCRIBABLE}")
        return getattr(self, name)

    def bending_values(self, x: np.ndarray) -> np.ndarray:
        """Per-vertex (w, w_x, w_y) of the dof vector x, shape (3, nvertices)."""
        return self.check_vector(x)[np.array([self.w, self.w_x, self.w_y])]

    def in_plane_values(self, x: np.ndarray) -> np.ndarray:
        """Vertex displacements (u, v) of x, shape (2, nvertices)."""
        return self.check_vector(x)[np.array([self.u, self.v])]

    def check_vector(self, x, name: str = "x") -> np.ndarray:
        """``x`` as an array if it is a dof vector of the shell (of length ``ndofs``, or
        longer with the unknowns of other parts appended); else one clear error."""
        x = np.asarray(x)
        if x.ndim != 1 or x.shape[0] < self.ndofs:
            raise ValueError(f"{name} must be a dof vector of the shell, shape ({self.ndofs},) "
                             f"(or longer with other parts' unknowns), got shape {x.shape}")
        return x


def shell_layout(mesh, element) -> tuple[ShellDofs, Dofs]:
    """The layout of the composite shell element on ``mesh`` and scikit-fem's ``Dofs``."""
    dofs = Dofs(mesh, element)
    nodal = dofs.nodal_dofs
    if element.elems[0].facet_dofs:
        u_mid, v_mid = dofs.facet_dofs
    else:
        u_mid = v_mid = np.zeros(0, dtype=nodal.dtype)
    return ShellDofs(*nodal, u_mid, v_mid, int(dofs.N)), dofs


def composite_parts(element) -> np.ndarray:
    """For each local basis function of an ``ElementComposite``, the index of the element
    it belongs to (0 for the in-plane part of the shell, 1 for the DKT part).

    scikit-fem orders them entity by entity (every vertex, then every edge, facet and
    the interior), and within one entity the parts' own dofs one part after the other;
    within a part they keep the part's own local order."""
    refdom = element.refdom
    parts = []
    for kind, entities in (("nodal_dofs", refdom.nnodes), ("edge_dofs", refdom.nedges),
                           ("facet_dofs", refdom.nfacets), ("interior_dofs", 1)):
        for _ in range(entities):
            for j, part in enumerate(element.elems):
                parts += [j] * getattr(part, kind)
    return np.array(parts)
