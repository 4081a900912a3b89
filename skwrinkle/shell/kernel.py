r"""The vectorised kernel: the forms of :mod:`skwrinkle.shell.forms` computed for all
elements at once, in numpy, for the Newton loop.

:class:`ShellKernel` holds everything of the discretisation that does not change between
iterations (quadrature, shape gradients, the DKT rotation and curvature of every local
dof); per state it interpolates the fields at the quadrature points
(:meth:`~ShellKernel.interpolate`, then :func:`constitutive` for :class:`ShellFields`)
and builds the element force vectors and matrices chunk by chunk
(:meth:`~ShellKernel.element_arrays`). The bending part is linear in the dofs: its
stiffness :math:`K_b` is assembled once (:meth:`~ShellKernel.bending_stiffness`).
Element arrays go into global ones through one precomputed
:class:`~skwrinkle.assembly.Scatter`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import Basis

from ..assembly import Scatter
from ..elements import ElementTriDKT, vertex_dofs
from ..materials import Elastic, voigt_to_tensor
from .. import fused
from .dofs import composite_parts
from .forms import IN_PLANE

#: elements per chunk of the vectorised kernel: its temporaries stay in the cache
CHUNK = 512


# ------------------------------------------------------------------ fields

@dataclass(frozen=True, eq=False)
class ShellFields:
    """The shell state at the quadrature points (last axes (nelems, nqp)); Voigt
    vectors (xx, yy, 2xy) for strains and curvatures, (xx, yy, xy) for N and M."""

    grad_u: np.ndarray    # (2, 2, ...) in-plane displacement gradient
    beta: np.ndarray      # (2, ...) DKT rotation of the total deflection w0 + w
    strain: np.ndarray    # (3, ...) membrane strain E_m
    kappa: np.ndarray     # (3, ...) curvature change
    N: np.ndarray         # (3, ...) membrane force per length [N/mm]
    M: np.ndarray         # (3, ...) bending moment per length [N mm/mm]

    @property
    def F(self) -> np.ndarray:
        return self.grad_u + np.eye(2).reshape(2, 2, 1, 1)

    def form_arguments(self, material: Elastic) -> dict:
        """Keyword arguments for the readable forms."""
        t, nu = material.t, material.nu
        return {"F": self.F, "beta": self.beta, "N": voigt_to_tensor(self.N),
                "M": voigt_to_tensor(self.M),
                "E_m": voigt_to_tensor(self.strain * np.array([1, 1, 0.5])[:, None, None]),
                "kappa": voigt_to_tensor(self.kappa * np.array([1, 1, 0.5])[:, None, None]),
                "Et": material.E * t / (1.0 - nu**2), "Db": material.bending_stiffness, "nu": nu}


def constitutive(material: Elastic, grad_u, beta, beta0, kappa) -> ShellFields:
    """Strains and stress resultants from the interpolated fields (``kappa=None``: no
    curvature, no moments)."""
    H = np.einsum("ki...,kj...->ij...", grad_u, grad_u)
    # E_m = \mathrm{sym}\nabla u + \tfrac12\nabla u^T\nabla u
    #       + \tfrac12(\beta\otimes\beta - \beta_0\otimes\beta_0)
    # (summed without forming F^T F - I, which would lose the small strains to round-off)
    strain = np.array([grad_u[0, 0] + 0.5 * (H[0, 0] + beta[0]**2 - beta0[0]**2),
                       grad_u[1, 1] + 0.5 * (H[1, 1] + beta[1]**2 - beta0[1]**2),
                       grad_u[0, 1] + grad_u[1, 0] + H[0, 1]
                       + beta[0] * beta[1] - beta0[0] * beta0[1]])
    D, t = material.D, material.t
    # N = t\,\mathbb{C} : E_m
    N = t * np.einsum("ij,j...->i...", D, strain)
    # M = D_b((1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\,I) = \tfrac{t^3}{12}\mathbb{C} : \kappa
    M = None if kappa is None else t**3 / 12.0 * np.einsum("ij,j...->i...", D, kappa)
    return ShellFields(grad_u, beta, strain, kappa, N, M)


# ------------------------------------------------------------------ kernel

@dataclass(frozen=True, eq=False)
class ShellKernel:
    """Everything of the discretisation that does not change between iterations."""

    scalar_basis: Basis          # P1/P2 scalar basis: quadrature, dx, mapping
    grad_phi: np.ndarray         # (ns, 2, nel, nqp) in-plane scalar shape gradients
    beta_basis: np.ndarray       # (9, 2, nel, nqp) DKT rotation of each local dof
    kappa_basis: np.ndarray      # (9, 3, nel, nqp) its Voigt curvature
    element_dofs: np.ndarray     # (nloc, nel): membrane (s, c) as 2 s + c, then DKT
    scatter: Scatter

    @property
    def nscalar(self) -> int:
        """Scalar shape functions per element of the in-plane part (3 for P1, 6 for P2)."""
        return self.grad_phi.shape[0]

    @property
    def dx(self) -> np.ndarray:
        """Quadrature weights times the Jacobian, (nelems, nqp)."""
        return self.scalar_basis.dx

    def rotation(self, w_vertex: np.ndarray) -> np.ndarray:
        """The DKT rotation field beta (2, nelems, nqp) of per-vertex (w, w_x, w_y)."""
        wd = vertex_dofs(self.scalar_basis.mesh, w_vertex)
        return np.einsum("ie,iceq->ceq", wd, self.beta_basis)

    def interpolate(self, x, beta0, sl=slice(None), curvature: bool = True):
        """grad u, beta (of the total deflection) and the curvature change of the state
        x at the quadrature points of the elements ``sl``."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.scatter.ndofs,):
            raise ValueError(f"x must have shape ({self.scatter.ndofs},), got {x.shape}")
        xe = x[self.element_dofs[:, sl]]
        ns = self.nscalar
        um = xe[:2 * ns].reshape(ns, 2, -1)
        grad_u = np.einsum("sce,sjeq->cjeq", um, self.grad_phi[..., sl, :])
        beta = beta0[:, sl] + np.einsum("ie,iceq->ceq", xe[2 * ns:], self.beta_basis[..., sl, :])
        kappa = (np.einsum("ie,iceq->ceq", xe[2 * ns:], self.kappa_basis[..., sl, :])
                 if curvature else None)
        return grad_u, beta, kappa

    def fields(self, material: Elastic, beta0, x) -> ShellFields:
        """Strain, curvature, N and M at the quadrature points of the state x."""
        grad_u, beta, kappa = self.interpolate(x, beta0)
        return constitutive(material, grad_u, beta, beta0, kappa)

    def element_arrays(self, material: Elastic, beta0, x, force, stiffness, stress):
        """Membrane element force vectors and matrices, chunk by chunk (the bending part
        is :meth:`bending_stiffness`): returns the global force (if ``force``) and the
        element matrices (nelems, nloc, nloc). ``stiffness`` adds the material part;
        ``stress=None`` uses the stress of x in the geometric part, ``False`` drops it,
        a Voigt array (3, nelems, nqp) replaces it. With numba installed the compiled
        loop of :mod:`skwrinkle.fused` computes the same arrays."""
        if fused.available():
            x = np.asarray(x, dtype=float)
            if x.shape != (self.scatter.ndofs,):
                raise ValueError(f"x must have shape ({self.scatter.ndofs},), got {x.shape}")
            fe, Ke = fused.shell_membrane_arrays(x, self.element_dofs, self.grad_phi,
                                           self.beta_basis, beta0, self.dx,
                                           material.t * material.D, force, stiffness, stress)
            return (self.scatter.vector(fe) if force else None), Ke
        nel, ns = self.element_dofs.shape[1], self.nscalar
        nloc = 2 * ns + 9
        fe = np.zeros((nel, nloc)) if force else None
        Ke = np.zeros((nel, nloc, nloc))
        for start in range(0, nel, CHUNK):
            sl = slice(start, min(start + CHUNK, nel))
            grad_u, beta, _ = self.interpolate(x, beta0, sl, curvature=False)   # bending: K_b
            q = constitutive(material, grad_u, beta, beta0[:, sl], None)
            dx = self.dx[sl]
            gp, bv = self.grad_phi[..., sl, :], self.beta_basis[..., sl, :]
            chunk_stress = stress if stress is None or stress is False else stress[:, sl]
            f_chunk, Ke[sl] = membrane_chunk(material, q.F, q.N, beta, gp, bv, dx, force,
                                             stiffness, chunk_stress)
            if force:
                fe[sl] = f_chunk
        f = self.scatter.vector(fe) if force else None
        return f, Ke

    def bending_stiffness(self, material: Elastic) -> sp.csr_matrix:
        r""":math:`K_b = \int_\Omega B_\kappa^T \tfrac{t^3}{12}\mathbb{C}\,B_\kappa\,dA`, in
        the scatter pattern of the whole element (adding it to a tangent is one sum of
        data arrays)."""
        nel, nm = self.element_dofs.shape[1], 2 * self.nscalar
        Ke = np.zeros((nel, nm + 9, nm + 9))
        Db = material.t**3 / 12.0 * material.D
        for start in range(0, nel, CHUNK):
            sl = slice(start, min(start + CHUNK, nel))
            bk = self.kappa_basis[..., sl, :]
            Lb = _rows(bk)
            Rb = _rows(np.einsum("vw,iweq,eq->iveq", Db, bk, self.dx[sl]))
            Ke[sl, nm:, nm:] = Lb @ Rb.transpose(0, 2, 1)
        return self.scatter.matrix(Ke)


def membrane_chunk(material: Elastic, F, N, slope, grad_phi, slope_basis, dx, force: bool,
                   stiffness: bool, stress):
    r"""The membrane element arrays of a chunk of e elements of a shell whose membrane
    strain is :math:`\operatorname{sym}(F^T\nabla\delta u) + \operatorname{sym}(s\otimes
    \delta s)`, s the slope field (the DKT's :math:`\beta`, MITC4's :math:`\theta`):
    the force vectors (e, nloc) (if ``force``, else None) and the matrices (e, nloc,
    nloc), nloc = 2 ns + the slope functions. ``stiffness`` adds the material part;
    ``stress`` None uses N in the geometric part, False drops it, a Voigt array (3, e, nq)
    replaces it."""
    ns, nslope = grad_phi.shape[0], slope_basis.shape[0]
    nm, nloc = 2 * ns, 2 * ns + nslope
    e, nq = dx.shape
    # membrane B of each local function: sym(F^T grad du) and sym(s (x) ds)
    Bm = np.empty((nloc, 3, e, nq))
    Bmm = Bm[:nm].reshape(ns, 2, 3, e, nq)
    for c in range(2):
        Bmm[:, c, 0] = F[c, 0] * grad_phi[:, 0]
        Bmm[:, c, 1] = F[c, 1] * grad_phi[:, 1]
        Bmm[:, c, 2] = F[c, 0] * grad_phi[:, 1] + F[c, 1] * grad_phi[:, 0]
    Bm[nm:, 0] = slope[0] * slope_basis[:, 0]
    Bm[nm:, 1] = slope[1] * slope_basis[:, 1]
    Bm[nm:, 2] = slope[0] * slope_basis[:, 1] + slope[1] * slope_basis[:, 0]
    fe = np.einsum("iveq,veq,eq->ei", Bm, N, dx) if force else None
    k = np.zeros((e, nloc, nloc))
    if stiffness:
        L = _rows(Bm)                                                     # (e, nloc, 3 nq)
        R = _rows(np.einsum("vw,iweq,eq->iveq", material.t * material.D, Bm, dx))
        k += L @ R.transpose(0, 2, 1)
    if stress is not False:
        S = voigt_to_tensor(N if stress is None else stress)
        Rg = _rows(np.einsum("jkeq,skeq,eq->sjeq", S, grad_phi, dx))
        kg = _rows(grad_phi) @ Rg.transpose(0, 2, 1)                      # (e, ns, ns)
        k[:, 0:nm:2, 0:nm:2] += kg
        k[:, 1:nm:2, 1:nm:2] += kg
        Rw = _rows(np.einsum("jkeq,ikeq,eq->ijeq", S, slope_basis, dx))
        k[:, nm:, nm:] += _rows(slope_basis) @ Rw.transpose(0, 2, 1)
    return fe, k


def shell_kernel(mesh, in_plane: str, intorder: int, element, dofs) -> ShellKernel:
    """The kernel of the composite ``element`` with scikit-fem ``dofs`` on ``mesh``."""
    scalar = Basis(mesh, IN_PLANE[in_plane](), intorder=intorder)
    grad_phi = np.array([scalar.basis[s][0].grad for s in range(scalar.Nbfun)])
    values, grads = ElementTriDKT().basis_all(scalar.mapping, scalar.X)
    kappa = _curvatures(grads)
    # the membrane's local functions first, then the DKT ones, each in its own order
    edofs = dofs.element_dofs[np.argsort(composite_parts(element), kind="stable")]
    return ShellKernel(scalar, grad_phi, values, kappa, edofs, Scatter(edofs, int(dofs.N)))


def _curvatures(grads):
    """The Voigt curvature (nfun, 3, ...) of the DKT gradients (nfun, 2, 2, ...)."""
    return np.stack([grads[:, 0, 0], grads[:, 1, 1], grads[:, 0, 1] + grads[:, 1, 0]], axis=1)


def _rows(A):
    """(nfun, ncomp, nel, nqp) -> (nel, nfun, ncomp * nqp), for batched matmul."""
    n, c, e, q = A.shape
    return A.transpose(2, 0, 1, 3).reshape(e, n, c * q)


def as_voigt_stress(N, shape) -> np.ndarray:
    """A membrane force at quadrature points of ``shape`` (nelems, nqp) as Voigt
    (3, nelems, nqp), from Voigt or from a tensor (2, 2, nelems, nqp)."""
    N = np.asarray(N, dtype=float)
    if N.shape == (2, 2) + shape:
        N = np.array([N[0, 0], N[1, 1], 0.5 * (N[0, 1] + N[1, 0])])
    if N.shape != (3,) + shape:
        raise ValueError(f"stress must have shape (3, {shape[0]}, {shape[1]}) (Voigt xx, yy, xy "
                         f"at the quadrature points) or (2, 2, {shape[0]}, {shape[1]}), got {N.shape}")
    return N


def vertex_average(model, x, which: str) -> np.ndarray:
    """The field ``which`` ('N' or 'M') of the state x at the three vertices of every
    element, averaged at each vertex over the elements around it, (3, nvertices)."""
    g, mesh = model.kernel, model.mesh
    X = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])          # the three vertices
    mapping = g.scalar_basis.mapping
    values, grads = ElementTriDKT().basis_all(mapping, X)
    element = IN_PLANE[model.in_plane]()
    xv = np.asarray(model.dofs.check_vector(x), dtype=float)
    xe = xv[g.element_dofs]
    ns = g.nscalar
    invDF = mapping.invDF(X)
    gphi = np.array([np.einsum("rjeq,rq->jeq", invDF, element.lbasis(X, s_)[1])
                     for s_ in range(ns)])
    grad_u = np.einsum("sce,sjeq->cjeq", xe[:2 * ns].reshape(ns, 2, -1), gphi)
    beta0 = np.einsum("ie,iceq->ceq", vertex_dofs(mesh, model.w0), values)
    beta = beta0 + np.einsum("ie,iceq->ceq", xe[2 * ns:], values)
    kappa = _curvatures(grads)
    kappa = np.einsum("ie,iveq->veq", xe[2 * ns:], kappa)
    q = constitutive(model.material, grad_u, beta, beta0, kappa)
    val = getattr(q, which)                                    # (3, nel, 3 vertices)
    out = np.zeros((3, mesh.nvertices))
    count = np.bincount(mesh.t.ravel(), minlength=mesh.nvertices)
    for a in range(3):
        for c in range(3):
            out[c] += np.bincount(mesh.t[a], weights=val[c, :, a], minlength=mesh.nvertices)
    return out / count
