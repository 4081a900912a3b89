r"""The MITC4 shell's vectorised kernel: the forms of :mod:`skwrinkle.shell.mitc4_forms`
for all elements at once, in numpy, for the Newton loop.

It mirrors :class:`skwrinkle.shell.ShellKernel` (the DKT kernel) with the DKT rotation
:math:`\beta` replaced by the bilinear rotation :math:`\theta` and the twelve local
(w, theta) functions of :class:`~skwrinkle.elements.ElementQuadMITC4` in place of the
nine DKT ones; :class:`MITC4Kernel` has the same methods, so
:class:`~skwrinkle.shell.ShellModel` drives either. Bending and transverse shear are
linear in the dofs and assembled once (:meth:`MITC4Kernel.bending_stiffness` holds
both); per state only the membrane part is computed, chunk by chunk.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementQuad1

from ..assembly import Scatter
from ..materials import Elastic
from .dofs import composite_parts
from .kernel import ShellFields, _rows, membrane_chunk
from .mitc4_forms import SHEAR, SHEAR_CORRECTION

__all__ = ["MITC4_CHUNK", "MITC4Fields", "MITC4Kernel", "mitc4_kernel", "constitutive",
           "shear_stiffness", "node_values"]

#: elements per chunk of the vectorised kernel
MITC4_CHUNK = 512
#: local functions of the (w, theta) part of one element
NBEND = 12


def shear_stiffness(material: Elastic) -> float:
    r""":math:`\kappa_s G t = \tfrac56\,\frac{E}{2(1+\nu)}\,t` [N/mm]."""
    return SHEAR_CORRECTION * material.E / (2.0 * (1.0 + material.nu)) * material.t


@dataclass(frozen=True, eq=False)
class MITC4Fields(ShellFields):
    """:class:`~skwrinkle.shell.ShellFields` (``beta`` is here the rotation theta of the
    total deflection) plus the transverse shear strain gamma (2, ...) and the shear
    force Q (2, ...) [N/mm]; ``None`` where not computed."""

    gamma: np.ndarray = None
    Q: np.ndarray = None

    def form_arguments(self, material: Elastic) -> dict:
        """Keyword arguments for the readable MITC4 forms."""
        kw = super().form_arguments(material)
        kw["theta"] = kw.pop("beta")
        kw.update(gamma=self.gamma, Q=self.Q, kGt=shear_stiffness(material))
        return kw


def constitutive(material: Elastic, grad_u, theta, theta0, kappa, gamma) -> MITC4Fields:
    """Strains and stress resultants from the interpolated fields (``kappa=None``: no
    curvature, moments or shear)."""
    H = np.einsum("ki...,kj...->ij...", grad_u, grad_u)
    # E_m = \mathrm{sym}\nabla u + \tfrac12\nabla u^T\nabla u
    #       + \tfrac12(\theta\otimes\theta - \theta_0\otimes\theta_0)
    strain = np.array([grad_u[0, 0] + 0.5 * (H[0, 0] + theta[0]**2 - theta0[0]**2),
                       grad_u[1, 1] + 0.5 * (H[1, 1] + theta[1]**2 - theta0[1]**2),
                       grad_u[0, 1] + grad_u[1, 0] + H[0, 1]
                       + theta[0] * theta[1] - theta0[0] * theta0[1]])
    D, t = material.D, material.t
    # N = t\,\mathbb{C} : E_m
    N = t * np.einsum("ij,j...->i...", D, strain)
    # M = \tfrac{t^3}{12}\mathbb{C} : \kappa
    M = None if kappa is None else t**3 / 12.0 * np.einsum("ij,j...->i...", D, kappa)
    # Q = \kappa_s G t\,\hat\gamma
    Q = None if gamma is None else shear_stiffness(material) * gamma
    return MITC4Fields(grad_u, theta, strain, kappa, N, M, gamma, Q)


@dataclass(frozen=True, eq=False)
class MITC4Kernel:
    """Everything of the MITC4 discretisation that does not change between iterations."""

    scalar_basis: Basis          # Q1 scalar basis: quadrature, dx, mapping
    grad_phi: np.ndarray         # (4, 2, nel, nqp) bilinear shape gradients
    beta_basis: np.ndarray       # (12, 2, nel, nqp) rotation theta of each local (w, theta) dof
    kappa_basis: np.ndarray      # (12, 3, nel, nqp) its Voigt curvature
    gamma_basis: np.ndarray      # (12, 2, nel, nqp) its transverse shear strain
    element_dofs: np.ndarray     # (20, nel): membrane (s, c) as 2 s + c, then (w, theta)
    scatter: Scatter

    @property
    def nscalar(self) -> int:
        """Scalar shape functions per element of the in-plane part (4)."""
        return self.grad_phi.shape[0]

    @property
    def dx(self) -> np.ndarray:
        """Quadrature weights times the Jacobian, (nelems, nqp)."""
        return self.scalar_basis.dx

    def rotation(self, w_vertex: np.ndarray) -> np.ndarray:
        """The rotation field theta (2, nelems, nqp) of per-node (w, theta_x, theta_y)."""
        return np.einsum("ie,iceq->ceq", node_values(self.scalar_basis.mesh, w_vertex),
                         self.beta_basis)

    def interpolate(self, x, theta0, sl=slice(None), curvature: bool = True):
        """grad u, theta (of the total deflection), the curvature change and the shear
        strain of the state x at the quadrature points of the elements ``sl``."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.scatter.ndofs,):
            raise ValueError(f"x must have shape ({self.scatter.ndofs},), got {x.shape}")
        xe = x[self.element_dofs[:, sl]]
        ns = self.nscalar
        grad_u = np.einsum("sce,sjeq->cjeq", xe[:2 * ns].reshape(ns, 2, -1),
                           self.grad_phi[..., sl, :])
        xb = xe[2 * ns:]
        theta = theta0[:, sl] + np.einsum("ie,iceq->ceq", xb, self.beta_basis[..., sl, :])
        if not curvature:
            return grad_u, theta, None, None
        kappa = np.einsum("ie,iceq->ceq", xb, self.kappa_basis[..., sl, :])
        gamma = np.einsum("ie,iceq->ceq", xb, self.gamma_basis[..., sl, :])
        return grad_u, theta, kappa, gamma

    def fields(self, material: Elastic, theta0, x) -> MITC4Fields:
        """Strain, curvature, shear strain, N, M and Q at the quadrature points of x."""
        grad_u, theta, kappa, gamma = self.interpolate(x, theta0)
        return constitutive(material, grad_u, theta, theta0, kappa, gamma)

    def element_arrays(self, material: Elastic, theta0, x, force, stiffness, stress):
        """Membrane element force vectors and matrices, chunk by chunk (bending and
        shear are :meth:`bending_stiffness`); arguments as
        :meth:`skwrinkle.shell.ShellKernel.element_arrays`."""
        nel, ns = self.element_dofs.shape[1], self.nscalar
        nloc = 2 * ns + NBEND
        fe = np.zeros((nel, nloc)) if force else None
        Ke = np.zeros((nel, nloc, nloc))
        for start in range(0, nel, MITC4_CHUNK):
            sl = slice(start, min(start + MITC4_CHUNK, nel))
            grad_u, theta, _, _ = self.interpolate(x, theta0, sl, curvature=False)
            q = constitutive(material, grad_u, theta, theta0[:, sl], None, None)
            dx = self.dx[sl]
            gp, bv = self.grad_phi[..., sl, :], self.beta_basis[..., sl, :]
            chunk_stress = stress if stress is None or stress is False else stress[:, sl]
            f_chunk, Ke[sl] = membrane_chunk(material, q.F, q.N, theta, gp, bv, dx, force,
                                             stiffness, chunk_stress)
            if force:
                fe[sl] = f_chunk
        f = self.scatter.vector(fe) if force else None
        return f, Ke

    def bending_stiffness(self, material: Elastic) -> sp.csr_matrix:
        r""":math:`K_b = \int_\Omega B_\kappa^T \tfrac{t^3}{12}\mathbb{C}\,B_\kappa
        + \kappa_s G t\, B_\gamma^T B_\gamma\,dA` (bending and transverse shear, both
        linear in the dofs), in the scatter pattern of the whole element."""
        nel, nm = self.element_dofs.shape[1], 2 * self.nscalar
        Ke = np.zeros((nel, nm + NBEND, nm + NBEND))
        Db, kGt = material.t**3 / 12.0 * material.D, shear_stiffness(material)
        for start in range(0, nel, MITC4_CHUNK):
            sl = slice(start, min(start + MITC4_CHUNK, nel))
            bk, bg, dx = self.kappa_basis[..., sl, :], self.gamma_basis[..., sl, :], self.dx[sl]
            Rb = _rows(np.einsum("vw,iweq,eq->iveq", Db, bk, dx))
            Rs = _rows(kGt * bg * dx)
            Ke[sl, nm:, nm:] = (_rows(bk) @ Rb.transpose(0, 2, 1)
                                + _rows(bg) @ Rs.transpose(0, 2, 1))
        return self.scatter.matrix(Ke)


def mitc4_kernel(mesh, shear_strain: str, intorder: int, element, dofs) -> MITC4Kernel:
    """The kernel of the composite MITC4 ``element`` with scikit-fem ``dofs`` on ``mesh``."""
    scalar = Basis(mesh, ElementQuad1(), intorder=intorder)
    grad_phi = np.array([scalar.basis[s][0].grad for s in range(scalar.Nbfun)])
    values, grads = SHEAR[shear_strain]().basis_all(scalar.mapping, scalar.X)
    kappa = np.stack([grads[:, 0, 0], grads[:, 1, 1], grads[:, 0, 1] + grads[:, 1, 0]], axis=1)
    edofs = dofs.element_dofs[np.argsort(composite_parts(element), kind="stable")]
    return MITC4Kernel(scalar, grad_phi, np.ascontiguousarray(values[:, :2]), kappa,
                       np.ascontiguousarray(values[:, 2:]), edofs, Scatter(edofs, int(dofs.N)))


def node_values(mesh, dofs: np.ndarray) -> np.ndarray:
    """Element-wise (w, theta) values (12, nelems) from per-node values ``dofs``
    (3, nvertices) (rows w, theta_x, theta_y)."""
    dofs = np.asarray(dofs, dtype=float)
    if dofs.shape != (3, mesh.nvertices):
        raise ValueError(f"dofs must have shape (3, nvertices) = (3, {mesh.nvertices}) "
                         f"(rows w, theta_x, theta_y), got {dofs.shape}")
    return dofs[:, mesh.t].transpose(1, 0, 2).reshape(12, -1)
