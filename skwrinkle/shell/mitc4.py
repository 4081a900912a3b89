r"""The MITC4 shell model: :class:`MITC4Model`, a :class:`~skwrinkle.shell.ShellModel` on
bilinear quadrilaterals, built by :func:`mitc4_model` (or ``shell_model(...,
shell="mitc4")``).

Everything a DKT shell model offers works on it, with the same dof layout (per node u,
v, w, w_x, w_y, the last two the rotation :math:`\theta\approx\nabla w`): loads,
supports by boundary name, buckling, imperfections, pins and cables through the
rotations, the solvers. What differs is below: the shear energy, and the deflection
inside an element, which is the bilinear w (no reconstruction from the slopes).
"""
from __future__ import annotations

from dataclasses import dataclass
from numbers import Real
from typing import ClassVar

import numpy as np
from skfem import MeshTri1

from ..elements import bilinear_shape_functions, find_quads
from ..materials import Elastic
from ..meshes import check_element_geometry
from .dofs import shell_layout
from .forms import as_columns
from .mitc4_forms import MITC4_INTORDER, check_quad_mesh, check_shear, mitc4_element
from .mitc4_kernel import constitutive, mitc4_kernel, node_values
from .model import ShellModel, _as_vertex_values

__all__ = ["MITC4Model", "mitc4_model"]


@dataclass(frozen=True, eq=False)
class MITC4Model(ShellModel):
    """The MITC4 shell on a ``MeshQuad1``; ``in_plane`` is 'Q1', ``shear`` 'mitc' (the
    assumed strain) or 'full' (fully integrated, locks: for comparison only)."""

    shear: str = "mitc"
    family: ClassVar[str] = "mitc4"

    def with_imperfection(self, w0) -> "MITC4Model":
        """The same model with another stress-free initial shape ``w0``: per-node
        (w, theta_x, theta_y) (3, nvertices) or a full dof vector."""
        model = MITC4Model(self.mesh, self.material, self.in_plane, self.intorder,
                           _as_vertex_values(self, w0), self.dofs, self.element, self.kernel,
                           self.shear)
        if "bending_stiffness" in self.__dict__:
            model.__dict__["bending_stiffness"] = self.bending_stiffness
        return model

    def energies(self, x: np.ndarray) -> dict:
        r"""Membrane :math:`\tfrac12\int N : E_m`, bending :math:`\tfrac12\int M : \kappa`,
        transverse shear :math:`\tfrac12\int Q\cdot\hat\gamma` and their sum (strain)."""
        q = self.fields(x)
        m = float(0.5 * np.sum(np.einsum("veq,veq->eq", q.N, q.strain) * self.dx))
        b = float(0.5 * np.sum(np.einsum("veq,veq->eq", q.M, q.kappa) * self.dx))
        s = float(0.5 * np.sum(np.einsum("veq,veq->eq", q.Q, q.gamma) * self.dx))
        return {"membrane": m, "bending": b, "shear": s, "strain": m + b + s}

    def shear_energy(self, x: np.ndarray) -> float:
        return self.energies(x)["shear"]

    def deflection_at(self, x: np.ndarray, points, total: bool = True) -> np.ndarray:
        """The bilinear deflection (total w0 + w by default) at points (2, npts)."""
        dofs = self.total_deflection(x) if total else self.dofs.bending_values(x)
        cells, X = find_quads(self.mesh, as_columns(points, 2, "points", "(x, y)"))
        phi, _ = bilinear_shape_functions(X)
        return np.einsum("ap,ap->p", phi, dofs[0][self.mesh.t[:, cells]])

    def deflection_refined(self, x: np.ndarray, nrefs: int = 2, total: bool = True):
        """Each quad split into 2 x 4**nrefs triangles with the bilinear deflection at
        their nodes, for plots: (MeshTri1, w at its nodes)."""
        if isinstance(nrefs, bool) or not isinstance(nrefs, Real) or int(nrefs) != nrefs or nrefs < 0:
            raise ValueError(f"nrefs must be a non-negative integer, got {nrefs!r}")
        dofs = self.total_deflection(x) if total else self.dofs.bending_values(x)
        n = 2 ** int(nrefs)
        s = np.linspace(0.0, 1.0, n + 1)
        X = np.array(np.meshgrid(s, s, indexing="xy")).reshape(2, -1)       # (2, (n+1)^2)
        phi, _ = bilinear_shape_functions(X)
        t = self.mesh.t
        w = np.einsum("aq,ae->eq", phi, dofs[0][t])
        p = np.einsum("cae,aq->ceq", self.mesh.p[:, t], phi).reshape(2, -1)
        k = np.arange(n)
        i0 = (k[None, :] + (n + 1) * k[:, None]).ravel()
        local = np.concatenate([np.array([i0, i0 + 1, i0 + n + 2]),
                                np.array([i0, i0 + n + 2, i0 + n + 1])], axis=1)
        tri = local[:, None, :] + X.shape[1] * np.arange(self.mesh.nelements)[None, :, None]
        return MeshTri1(p, tri.reshape(3, -1)), w.ravel()

    def nodal_moments(self, x: np.ndarray) -> np.ndarray:
        """Bending moments (M_xx, M_yy, M_xy) at the nodes, (3, nvertices), averaged over
        the elements around each node."""
        return self._node_average(x, "M")

    def nodal_membrane_forces(self, x: np.ndarray) -> np.ndarray:
        """Membrane forces (N_xx, N_yy, N_xy) at the nodes, averaged like the moments."""
        return self._node_average(x, "N")

    def nodal_shear_forces(self, x: np.ndarray) -> np.ndarray:
        """Transverse shear forces (Q_x, Q_y) at the nodes, averaged like the moments."""
        return self._node_average(x, "Q")

    def _node_average(self, x, which: str) -> np.ndarray:
        mesh = self.mesh
        X = np.array([[0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]])        # the four nodes
        mapping = self.kernel.scalar_basis.mapping
        values, grads = self.element.elems[1].basis_all(mapping, X)
        invDF = mapping.invDF(X)
        _, dphi = bilinear_shape_functions(X)
        gphi = np.einsum("rjeq,arq->ajeq", invDF, dphi)
        xe = np.asarray(self.dofs.check_vector(x), dtype=float)[self.kernel.element_dofs]
        grad_u = np.einsum("sce,sjeq->cjeq", xe[:8].reshape(4, 2, -1), gphi)
        theta0 = np.einsum("ie,iceq->ceq", node_values(mesh, self.w0), values[:, :2])
        xb = xe[8:]
        theta = theta0 + np.einsum("ie,iceq->ceq", xb, values[:, :2])
        kappa = np.einsum("ie,iveq->veq", xb, np.stack(
            [grads[:, 0, 0], grads[:, 1, 1], grads[:, 0, 1] + grads[:, 1, 0]], axis=1))
        gamma = np.einsum("ie,iceq->ceq", xb, values[:, 2:])
        val = getattr(constitutive(self.material, grad_u, theta, theta0, kappa, gamma), which)
        out = np.zeros((val.shape[0], mesh.nvertices))
        count = np.bincount(mesh.t.ravel(), minlength=mesh.nvertices)
        for a in range(4):
            for c in range(val.shape[0]):
                out[c] += np.bincount(mesh.t[a], weights=val[c, :, a], minlength=mesh.nvertices)
        return out / count


def mitc4_model(mesh, material: Elastic, intorder: int = MITC4_INTORDER, w0=None,
                shear: str = "mitc") -> MITC4Model:
    """The von Kármán MITC4 shell of ``material`` on a quadrilateral mesh.

    Parameters
    ----------
    mesh : skfem.MeshQuad1
        Bilinear quadrilaterals; boundaries named with ``mesh.with_boundaries`` can be
        used in :meth:`~skwrinkle.shell.ShellModel.constraints` and ``edge_load``.
    material : Elastic
        Young's modulus E [MPa], Poisson's ratio nu and the thickness t [mm].
    intorder : int
        The quadrature order (the default, 2 x 2 Gauss points, is exact for the
        bending and shear stiffness of parallelograms).
    w0 : ndarray, optional
        The stress-free initial shape: per-node (w, theta_x, theta_y) (3, nvertices) or
        a full dof vector; default flat.
    shear : {'mitc', 'full'}
        MITC4's assumed transverse shear strain, or the bilinear one fully integrated
        (which locks as the plate gets thin; for comparison).

    Returns
    -------
    MITC4Model
    """
    check_quad_mesh(mesh)
    check_element_geometry(mesh)
    check_shear(shear)
    if not isinstance(material, Elastic):
        raise TypeError(f"material must be a skwrinkle.materials.Elastic, got {type(material).__name__}")
    if (isinstance(intorder, bool) or not isinstance(intorder, Real) or int(intorder) != intorder
            or intorder < 1):
        raise ValueError(f"intorder must be a positive integer, got {intorder!r}")
    element = mitc4_element(shear)
    layout, dofs = shell_layout(mesh, element)
    kernel = mitc4_kernel(mesh, shear, int(intorder), element, dofs)
    model = MITC4Model(mesh, material, "Q1", int(intorder), np.zeros((3, mesh.nvertices)),
                       layout, element, kernel, shear)
    return model if w0 is None else model.with_imperfection(w0)
