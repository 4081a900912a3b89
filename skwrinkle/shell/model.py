r"""Moderate-rotation (von Kármán type) shell on a flat reference, with DKT bending.

**Unknowns** (one global vector ``x``, layout in :class:`ShellDofs`): the in-plane
displacement :math:`u = (u, v)` (P1 or P2 Lagrange) and the out-of-plane displacement
:math:`w` with its slopes :math:`(w_x, w_y)` at the vertices (:class:`ElementTriDKT`).
``x`` holds displacements *from the stress-free initial shape*: the total deflection is
:math:`w_0 + w`, with the imperfection :math:`w_0` given as DKT vertex values. ``x = 0``
is the unloaded, stress-free state.

**Kinematics.** With :math:`\beta` the DKT rotation field of the total deflection
(:math:`\beta \approx \nabla(w_0 + w)`) used for the slope in the membrane strain, and
:math:`\beta_0` that of :math:`w_0`,

.. math::
    E_m = \operatorname{sym}\nabla u + \tfrac12 \nabla u^T\nabla u
          + \tfrac12(\beta\otimes\beta - \beta_0\otimes\beta_0), \qquad
    \kappa = \operatorname{sym}\nabla\beta - \operatorname{sym}\nabla\beta_0,

.. math::
    N = t\,\mathbb C : E_m, \qquad M = D_b\big((1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\, I\big),
    \qquad D_b = \frac{E t^3}{12(1-\nu^2)},

.. math::  \Pi = \tfrac12\int_\Omega N : E_m\,dA + \tfrac12\int_\Omega M : \kappa\,dA - W_{ext}.

Using :math:`\beta` instead of the gradient of a reconstructed deflection keeps the
membrane strain inside the element's own field (no second interpolation of w); it
is exact for quadratic deflections and converges with the DKT field
(``tests/test_shell.py`` checks both, and Levy's large-deflection plate).

Two implementations of the same residual and tangent: the readable scikit-fem forms
:data:`shell_residual`, :data:`shell_tangent` (on :func:`shell_basis`), and the
vectorised kernel of :class:`ShellModel` used in the Newton loop; the tests check
that they agree to round-off. Quadrature-point fields are computed once per iteration
(:meth:`ShellModel.fields`).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import (Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector,
                   Functional, LinearForm, MeshTri1)
from skfem.assembly import Dofs
from skfem.helpers import ddot, dot, eye, grad, mul, prod, sym_grad, trace, transpose

from .assembly import Scatter
from .elements import (ElementTriDKT, deflection_at, deflection_basis, deflection_refined,
                       find_elements, vertex_dofs)
from .materials import Elastic

IN_PLANE = {"P1": ElementTriP1, "P2": ElementTriP2}
#: default quadrature order: exact for the bending stiffness and the geometric
#: stiffness of a constant stress (quartic in beta); set explicitly, because a
#: composite element would otherwise get 2 * (sum of degrees)
DEFAULT_INTORDER = 4
SUPPORTS = ("clamped", "simply_supported", "free")
PRESCRIBABLE = ("u", "v", "w", "w_x", "w_y")
#: elements per chunk of the vectorised kernel: its temporaries stay in the cache (on
#: this 2-core machine 512 ran 1.4-1.8x faster than 16384; benchmarks/shell.py --chunks)
CHUNK = 512


def _check_in_plane(in_plane):
    if in_plane not in IN_PLANE:
        raise ValueError(f"in_plane = {in_plane!r} is not allowed: choose one of {sorted(IN_PLANE)}")


def shell_element(in_plane: str = "P1"):
    """The composite element (u, v) x DKT: ``ElementVector(P1 or P2) * ElementTriDKT()``."""
    _check_in_plane(in_plane)
    return ElementVector(IN_PLANE[in_plane]()) * ElementTriDKT()


def shell_basis(mesh, in_plane: str = "P1", intorder: int = DEFAULT_INTORDER) -> Basis:
    """scikit-fem basis of the shell (for the readable forms, probes, plots)."""
    _check_mesh(mesh)
    return Basis(mesh, shell_element(in_plane), intorder=intorder)


def _check_mesh(mesh):
    if not isinstance(mesh, MeshTri1):
        raise TypeError(f"mesh must be a skfem MeshTri1 (straight triangles), got {type(mesh).__name__}")


# ------------------------------------------------------------------ material in tensor form

def isotropic(strain, stiffness: float, nu: float):
    r""":math:`k\,((1-\nu)\,\varepsilon + \nu\,\mathrm{tr}\,\varepsilon\, I)` for a tensor
    strain (2, 2, ...): N with :math:`k = Et/(1-\nu^2)`, M with :math:`k = D_b`."""
    return stiffness * ((1.0 - nu) * strain + nu * eye(trace(strain), 2))


def sym(A):
    r""":math:`\tfrac12(A + A^T)`."""
    return 0.5 * (A + transpose(A))


def voigt(A) -> np.ndarray:
    """Symmetric tensor (2, 2, ...) to Voigt (xx, yy, 2 xy) (engineering shear)."""
    return np.array([A[0, 0], A[1, 1], A[0, 1] + A[1, 0]])


def voigt_stress_to_tensor(s) -> np.ndarray:
    """Voigt stress (xx, yy, xy) (3, ...) to a tensor (2, 2, ...)."""
    return np.array([[s[0], s[2]], [s[2], s[1]]])


# ------------------------------------------------------------------ readable forms
# Arguments: (u, v) in-plane, beta the DKT field; w carries the quadrature-point
# fields of ShellModel.fields (F, beta, N, M as tensors) and the constants Et, Db, nu.

@LinearForm
def shell_residual(v, z, w):
    r"""Internal virtual work :math:`\int N : \delta E_m + M : \delta\kappa \, dA`."""
    # \delta E_m = \mathrm{sym}(F^T \nabla\delta u) + \mathrm{sym}(\beta \otimes \delta\beta)
    dE = sym(mul(transpose(w.F), grad(v))) + sym(prod(w.beta, z))
    # \delta\kappa = \mathrm{sym}\nabla\delta\beta
    dk = sym_grad(z)
    return ddot(w.N, dE) + ddot(w.M, dk)


@BilinearForm
def shell_tangent(du, dbeta, v, z, w):
    r"""Material, bending and geometric (initial-stress) parts of the tangent."""
    dE_trial = sym(mul(transpose(w.F), grad(du))) + sym(prod(w.beta, dbeta))
    dE_test = sym(mul(transpose(w.F), grad(v))) + sym(prod(w.beta, z))
    # \int \delta E_m : t\mathbb{C} : \Delta E_m
    membrane = ddot(isotropic(dE_trial, w.Et, w.nu), dE_test)
    # \int \delta\kappa : D_b \mathbb{C}_b : \Delta\kappa
    bending = ddot(isotropic(sym_grad(dbeta), w.Db, w.nu), sym_grad(z))
    # \int N : (\nabla\delta u^T \nabla\Delta u + \delta\beta \otimes \Delta\beta)
    geometric = ddot(w.N, mul(transpose(grad(v)), grad(du))) + dot(z, mul(w.N, dbeta))
    return membrane + bending + geometric


@BilinearForm
def geometric_stiffness_form(du, dbeta, v, z, w):
    r"""Geometric stiffness of a membrane stress N (tensor):
    :math:`\int N : (\nabla\delta u^T \nabla\Delta u + \delta\beta \otimes \Delta\beta)\,dA`."""
    return ddot(w.N, mul(transpose(grad(v)), grad(du))) + dot(z, mul(w.N, dbeta))


@Functional
def membrane_energy_form(w):
    r""":math:`\tfrac12\int N : E_m\,dA`."""
    return 0.5 * ddot(w.N, w.E_m)


@Functional
def bending_energy_form(w):
    r""":math:`\tfrac12\int M : \kappa\,dA`."""
    return 0.5 * ddot(w.M, w.kappa)


# ------------------------------------------------------------------ dof layout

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
        return np.asarray(x)[np.array([self.w, self.w_x, self.w_y])]

    def in_plane_values(self, x: np.ndarray) -> np.ndarray:
        """Vertex displacements (u, v) of x, shape (2, nvertices)."""
        return np.asarray(x)[np.array([self.u, self.v])]


def _layout(mesh, element) -> tuple[ShellDofs, Dofs]:
    dofs = Dofs(mesh, element)
    nodal = dofs.nodal_dofs
    if element.elems[0].facet_dofs:
        u_mid, v_mid = dofs.facet_dofs
    else:
        u_mid = v_mid = np.zeros(0, dtype=nodal.dtype)
    return ShellDofs(*nodal, u_mid, v_mid, int(dofs.N)), dofs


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
        return {"F": self.F, "beta": self.beta, "N": voigt_stress_to_tensor(self.N),
                "M": voigt_stress_to_tensor(self.M),
                "E_m": voigt_stress_to_tensor(self.strain * np.array([1, 1, 0.5])[:, None, None]),
                "kappa": voigt_stress_to_tensor(self.kappa * np.array([1, 1, 0.5])[:, None, None]),
                "Et": material.E * t / (1.0 - nu**2), "Db": material.bending_stiffness, "nu": nu}


# ------------------------------------------------------------------ model

@dataclass(frozen=True, eq=False)
class _Geometry:
    """Everything of the discretisation that does not change between iterations."""

    scalar_basis: Basis          # P1/P2 scalar basis: quadrature, dx, mapping
    grad_phi: np.ndarray         # (ns, 2, nel, nqp) in-plane scalar shape gradients
    beta_basis: np.ndarray       # (9, 2, nel, nqp) DKT rotation of each local dof
    kappa_basis: np.ndarray      # (9, 3, nel, nqp) its Voigt curvature
    element_dofs: np.ndarray     # (nloc, nel): membrane (s, c) as 2 s + c, then DKT
    scatter: Scatter


def _geometry(mesh, in_plane, intorder, element, dofs) -> _Geometry:
    scalar = Basis(mesh, IN_PLANE[in_plane](), intorder=intorder)
    grad_phi = np.array([scalar.basis[s][0].grad for s in range(scalar.Nbfun)])
    values, grads = ElementTriDKT().basis_all(scalar.mapping, scalar.X)
    kappa = np.stack([grads[:, 0, 0], grads[:, 1, 1], grads[:, 0, 1] + grads[:, 1, 0]], axis=1)
    membrane, bending = [], []
    for i in range(dofs.element_dofs.shape[0]):
        part, local = element._deduce_bfun(i)
        (membrane if part == 0 else bending).append((local, i))
    order = [i for _, i in sorted(membrane)] + [i for _, i in sorted(bending)]
    edofs = dofs.element_dofs[order]
    return _Geometry(scalar, grad_phi, values, kappa, edofs, Scatter(edofs, int(dofs.N)))


@dataclass(frozen=True, eq=False)
class ShellModel:
    """The shell on a triangle mesh: ``internal(x) -> (f_int, K)`` by the vectorised
    kernel, loads, boundary conditions by boundary name, energies, and evaluation.

    Build with :func:`shell_model`. ``w0`` is the stress-free initial deflection as
    per-vertex values (3, nvertices) (rows w, w_x, w_y); see :meth:`with_imperfection`."""

    mesh: MeshTri1
    material: Elastic
    in_plane: str
    intorder: int
    w0: np.ndarray
    dofs: ShellDofs
    _skfem_dofs: Dofs = field(repr=False, compare=False)
    _geometry: _Geometry = field(repr=False, compare=False)
    _beta0: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        wd0 = vertex_dofs(self.mesh, self.w0)
        object.__setattr__(self, "_beta0",
                           np.einsum("ie,iceq->ceq", wd0, self._geometry.beta_basis))

    # -------------------------------------------------------------- basics

    @property
    def ndofs(self) -> int:
        return self.dofs.ndofs

    @property
    def nelements(self) -> int:
        return self.mesh.nelements

    @property
    def element(self):
        return self._skfem_dofs.element

    @functools.cached_property
    def basis(self) -> Basis:
        """scikit-fem basis of the composite element with the model's quadrature (built
        on first use: it stores every basis function at every point)."""
        return Basis(self.mesh, self.element, intorder=self.intorder)

    @property
    def dx(self) -> np.ndarray:
        """Quadrature weights times the Jacobian, (nelems, nqp)."""
        return self._geometry.scalar_basis.dx

    def quadrature_points(self) -> np.ndarray:
        """Global coordinates of the quadrature points, (2, nelems, nqp)."""
        return np.asarray(self._geometry.scalar_basis.global_coordinates())

    def zeros(self) -> np.ndarray:
        return np.zeros(self.ndofs)

    def with_imperfection(self, w0) -> "ShellModel":
        """The same model with another stress-free initial deflection ``w0``: per-vertex
        values (3, nvertices) or a full shell dof vector (its w, w_x, w_y are taken).
        It shares the geometry and, once assembled, the bending stiffness (neither
        depends on w0)."""
        model = ShellModel(self.mesh, self.material, self.in_plane, self.intorder,
                           _as_vertex_values(self, w0), self.dofs, self._skfem_dofs,
                           self._geometry)
        if "bending_stiffness" in self.__dict__:
            model.__dict__["bending_stiffness"] = self.bending_stiffness
        return model

    # -------------------------------------------------------------- fields and kernel

    def _interpolate(self, x, sl=slice(None), curvature: bool = True):
        g = self._geometry
        x = np.asarray(x, dtype=float)
        if x.shape != (self.ndofs,):
            raise ValueError(f"x must have shape ({self.ndofs},), got {x.shape}")
        xe = x[g.element_dofs[:, sl]]
        ns = g.grad_phi.shape[0]
        um = xe[:2 * ns].reshape(ns, 2, -1)
        grad_u = np.einsum("sce,sjeq->cjeq", um, g.grad_phi[..., sl, :])
        beta = self._beta0[:, sl] + np.einsum("ie,iceq->ceq", xe[2 * ns:], g.beta_basis[..., sl, :])
        kappa = (np.einsum("ie,iceq->ceq", xe[2 * ns:], g.kappa_basis[..., sl, :])
                 if curvature else None)
        return grad_u, beta, kappa

    def _constitutive(self, grad_u, beta, beta0, kappa) -> ShellFields:
        H = np.einsum("ki...,kj...->ij...", grad_u, grad_u)
        # E_m = \mathrm{sym}\nabla u + \tfrac12\nabla u^T\nabla u
        #       + \tfrac12(\beta\otimes\beta - \beta_0\otimes\beta_0)
        # (summed without forming F^T F - I, which would lose the small strains to round-off)
        strain = np.array([grad_u[0, 0] + 0.5 * (H[0, 0] + beta[0]**2 - beta0[0]**2),
                           grad_u[1, 1] + 0.5 * (H[1, 1] + beta[1]**2 - beta0[1]**2),
                           grad_u[0, 1] + grad_u[1, 0] + H[0, 1]
                           + beta[0] * beta[1] - beta0[0] * beta0[1]])
        D, t = self.material.D, self.material.t
        # N = t\,\mathbb{C} : E_m
        N = t * np.einsum("ij,j...->i...", D, strain)
        # M = D_b((1-\nu)\kappa + \nu\,\mathrm{tr}\,\kappa\,I) = \tfrac{t^3}{12}\mathbb{C} : \kappa
        M = None if kappa is None else t**3 / 12.0 * np.einsum("ij,j...->i...", D, kappa)
        return ShellFields(grad_u, beta, strain, kappa, N, M)

    def fields(self, x: np.ndarray) -> ShellFields:
        """Strain, curvature, N and M at the quadrature points of the state x."""
        grad_u, beta, kappa = self._interpolate(x)
        return self._constitutive(grad_u, beta, self._beta0, kappa)

    def membrane_stress(self, x: np.ndarray) -> np.ndarray:
        """Membrane force N (Voigt xx, yy, xy) at the quadrature points, (3, nelems, nqp)."""
        return self.fields(x).N

    def internal(self, x: np.ndarray):
        """Internal force vector and tangent stiffness at x (vectorised kernel; the
        bending part, linear in x, from :attr:`bending_stiffness`)."""
        f, Ke = self._kernel(x, force=True, material=True, stress=None)
        K_b = self.bending_stiffness
        return f + K_b @ x, self._geometry.scatter.matrix(Ke, plus=K_b)

    def material_stiffness(self, x: np.ndarray | None = None) -> sp.csr_matrix:
        """Tangent without the initial-stress part (the linear stiffness at x = 0)."""
        x = self.zeros() if x is None else x
        _, Ke = self._kernel(x, force=False, material=True, stress=False)
        return self._geometry.scatter.matrix(Ke, plus=self.bending_stiffness)

    @functools.cached_property
    def bending_stiffness(self) -> sp.csr_matrix:
        r""":math:`K_b = \int_\Omega B_\kappa^T \tfrac{t^3}{12}\mathbb{C}\,B_\kappa\,dA`:
        the curvature is linear in the DKT dofs, so the bending force is
        :math:`K_b x` and :math:`K_b` is assembled once (in the scatter pattern of the
        whole element, so that adding it to a tangent is one sum of data arrays)."""
        g = self._geometry
        nel, nm = self.nelements, 2 * g.grad_phi.shape[0]
        Ke = np.zeros((nel, nm + 9, nm + 9))
        Db = self.material.t**3 / 12.0 * self.material.D
        for start in range(0, nel, CHUNK):
            sl = slice(start, min(start + CHUNK, nel))
            bk = g.kappa_basis[..., sl, :]
            Lb = _rows(bk)
            Rb = _rows(np.einsum("vw,iweq,eq->iveq", Db, bk, self.dx[sl]))
            Ke[sl, nm:, nm:] = Lb @ Rb.transpose(0, 2, 1)
        return g.scatter.matrix(Ke)

    def geometric_stiffness(self, N: np.ndarray) -> sp.csr_matrix:
        r"""Initial-stress stiffness of a membrane force N at the quadrature points:
        Voigt (3, nelems, nqp) or tensor (2, 2, nelems, nqp);
        :math:`\int N : (\nabla\delta u^T\nabla\Delta u + \delta\beta\otimes\Delta\beta)`."""
        N = _as_voigt_stress(self, N)
        _, Ke = self._kernel(self.zeros(), force=False, material=False, stress=N)
        return self._geometry.scatter.matrix(Ke)

    def _kernel(self, x, force, material, stress):
        """Membrane element force vectors and matrices, chunk by chunk (the bending part
        is :attr:`bending_stiffness`). ``stress=None`` uses the stress of x in the
        geometric part, ``False`` drops it, an array replaces it."""
        g = self._geometry
        nel, ns = self.nelements, g.grad_phi.shape[0]
        nm, nloc = 2 * ns, 2 * ns + 9
        fe = np.zeros((nel, nloc)) if force else None
        Ke = np.zeros((nel, nloc, nloc))
        D, t = self.material.D, self.material.t
        for start in range(0, nel, CHUNK):
            sl = slice(start, min(start + CHUNK, nel))
            grad_u, beta, _ = self._interpolate(x, sl, curvature=False)   # bending: K_b
            q = self._constitutive(grad_u, beta, self._beta0[:, sl], None)
            F, dx = q.F, self.dx[sl]
            gp, bv = g.grad_phi[..., sl, :], g.beta_basis[..., sl, :]
            e, nq = dx.shape
            # membrane B of each local function: sym(F^T grad du) and sym(beta (x) dbeta)
            Bm = np.empty((nloc, 3, e, nq))
            Bmm = Bm[:nm].reshape(ns, 2, 3, e, nq)
            for c in range(2):
                Bmm[:, c, 0] = F[c, 0] * gp[:, 0]
                Bmm[:, c, 1] = F[c, 1] * gp[:, 1]
                Bmm[:, c, 2] = F[c, 0] * gp[:, 1] + F[c, 1] * gp[:, 0]
            Bm[nm:, 0] = beta[0] * bv[:, 0]
            Bm[nm:, 1] = beta[1] * bv[:, 1]
            Bm[nm:, 2] = beta[0] * bv[:, 1] + beta[1] * bv[:, 0]
            if force:
                fe[sl] = np.einsum("iveq,veq,eq->ei", Bm, q.N, dx)
            k = Ke[sl]
            if material:
                L = _rows(Bm)                                             # (e, nloc, 3 nq)
                R = _rows(np.einsum("vw,iweq,eq->iveq", t * D, Bm, dx))
                k += L @ R.transpose(0, 2, 1)
            if stress is not False:
                S = voigt_stress_to_tensor(q.N if stress is None else stress[:, sl])
                Lg = _rows(gp)                                            # (e, ns, 2 nq)
                Rg = _rows(np.einsum("jkeq,skeq,eq->sjeq", S, gp, dx))
                kg = Lg @ Rg.transpose(0, 2, 1)
                k[:, 0:nm:2, 0:nm:2] += kg
                k[:, 1:nm:2, 1:nm:2] += kg
                Lw = _rows(bv)
                Rw = _rows(np.einsum("jkeq,ikeq,eq->ijeq", S, bv, dx))
                k[:, nm:, nm:] += Lw @ Rw.transpose(0, 2, 1)
        f = g.scatter.vector(fe) if force else None
        return f, Ke

    # -------------------------------------------------------------- energies

    def energies(self, x: np.ndarray) -> dict:
        r"""Membrane :math:`\tfrac12\int_\Omega N : E_m\,dA`, bending
        :math:`\tfrac12\int_\Omega M : \kappa\,dA` and their sum (strain)."""
        q = self.fields(x)
        m = float(0.5 * np.sum(np.einsum("veq,veq->eq", q.N, q.strain) * self.dx))
        b = float(0.5 * np.sum(np.einsum("veq,veq->eq", q.M, q.kappa) * self.dx))
        return {"membrane": m, "bending": b, "strain": m + b}

    def membrane_energy(self, x: np.ndarray) -> float:
        return self.energies(x)["membrane"]

    def bending_energy(self, x: np.ndarray) -> float:
        return self.energies(x)["bending"]

    def strain_energy(self, x: np.ndarray) -> float:
        """Membrane plus bending energy (for ``System.energy``)."""
        return self.energies(x)["strain"]

    def lumped_mass(self, thickness: float | None = None) -> np.ndarray:
        r"""Lumped unit-density mass per dof (``System.mass``): :math:`t\,|e|/3` of each
        triangle on the u, v, w dofs of its vertices (P1), for P2 in-plane the HRZ
        diagonal (vertex share 3/57, midpoint share 16/57 of :math:`t|e|`, from
        :math:`\int\phi_i^2`); zero on the slopes w_x, w_y."""
        t = self.material.t if thickness is None else float(thickness)
        area = np.abs(self._geometry.scalar_basis.dx.sum(axis=1)) * t
        g, ns = self._geometry, self._geometry.grad_phi.shape[0]
        mass = np.zeros(self.ndofs)
        shares = [1.0 / 3.0] * 3 if ns == 3 else [3.0 / 57.0] * 3 + [16.0 / 57.0] * 3
        for s_, share in enumerate(shares):
            for c in range(2):
                np.add.at(mass, g.element_dofs[2 * s_ + c], share * area)
        np.add.at(mass, g.element_dofs[2 * ns], area / 3.0)
        np.add.at(mass, g.element_dofs[2 * ns + 3], area / 3.0)
        np.add.at(mass, g.element_dofs[2 * ns + 6], area / 3.0)
        return mass

    def deflection_gradient(self, thickness: float | None = None) -> sp.csr_matrix:
        r"""The gradient form :math:`G = t\int\nabla w\cdot\nabla\hat w\,dA` of the
        deflection (the DKT field, so slopes count as well as vertex heights: a wave
        with w = 0 at the vertices is still damped) on the bending dofs, zero on the
        in-plane ones: with ``lumped_mass`` the damping :math:`M^* + \ell^2 G` of
        ``Stabilisation.gradient_length``. It is t times the geometric stiffness of the
        unit isotropic membrane force, restricted to the bending dofs."""
        t = self.material.t if thickness is None else float(thickness)
        G = (t * self.geometric_stiffness(uniform_stress(self, 1.0, 1.0))).tocoo()
        bending = np.zeros(self.ndofs, dtype=bool)
        bending[self.dofs.bending] = True
        keep = bending[G.row] & bending[G.col]
        return sp.csr_matrix((G.data[keep], (G.row[keep], G.col[keep])), shape=(self.ndofs,) * 2)

    # -------------------------------------------------------------- loads

    def pressure(self, q, kind: str = "lumped") -> np.ndarray:
        r"""Load vector of a dead pressure q [MPa] along +z (a number or a callable
        ``q(x)`` of the global coordinates x (2, nelems, nqp)): :math:`\int q\,\delta w\,dA`.
        ``kind='lumped'`` puts :math:`\int q\,\lambda_a\,dA` on the w dof of each vertex
        (the usual DKT load); ``'consistent'`` integrates q against the reduced cubic
        Hermite deflection (:func:`~skwrinkle.elements.deflection_basis`), which also loads
        the slopes."""
        if kind not in ("lumped", "consistent"):
            raise ValueError(f"kind = {kind!r} is not allowed: choose 'lumped' or 'consistent'")
        xq = self.quadrature_points()
        qv = np.broadcast_to(q(xq) if callable(q) else np.asarray(q, dtype=float), self.dx.shape)
        X = self._geometry.scalar_basis.X
        edofs = self._geometry.element_dofs[-9:]
        if kind == "lumped":
            lam = np.array([1.0 - X[0] - X[1], X[0], X[1]])
            fa = np.einsum("aq,eq,eq->ae", lam, qv, self.dx)
            f = np.zeros(self.ndofs)
            np.add.at(f, edofs[0::3], fa)
            return f
        psi = deflection_basis(self.mesh, X)
        fe = np.einsum("ieq,eq,eq->ie", psi, qv, self.dx)
        return np.bincount(edofs.ravel(), weights=fe.ravel(), minlength=self.ndofs)

    def edge_load(self, boundary: str, force, intorder: int = 4) -> np.ndarray:
        r"""Load vector of a force per length ``force = (f_x, f_y, f_z)`` [N/mm] on the
        named boundary (each component a number or a callable of the coordinates
        (2, nfacets, npoints)): :math:`\int_\Gamma f\cdot\delta(u, v, w)\,ds`. The
        deflection along an edge is the cubic Hermite interpolant of the end values and
        tangential slopes (the trace of the reconstructed w), so f_z also loads the
        slopes."""
        facets = _boundary_facets(self.mesh, boundary)
        if len(force) != 3:
            raise ValueError(f"force must have three components (f_x, f_y, f_z), got {len(force)}")
        s, wts = np.polynomial.legendre.leggauss(int(np.ceil((intorder + 1) / 2)))
        s, wts = 0.5 * (s + 1.0), 0.5 * wts
        a, b = self.mesh.p[:, self.mesh.facets[0, facets]], self.mesh.p[:, self.mesh.facets[1, facets]]
        xq = a[:, :, None] + (b - a)[:, :, None] * s
        length = np.linalg.norm(b - a, axis=0)
        values = [np.broadcast_to(fc(xq) if callable(fc) else np.asarray(fc, dtype=float),
                                  xq.shape[1:]) for fc in force]
        f = np.zeros(self.ndofs)
        ends = self.mesh.facets[:, facets]
        d = self.dofs
        # in-plane: Lagrange shape functions along the edge
        if self.in_plane == "P1":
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

    def point_load(self, points, forces) -> np.ndarray:
        """Load vector of point forces ``forces`` (3, npoints) = (F_x, F_y, F_z) [N] at
        ``points`` (2, npoints) (a single point and force may be given as 2- and
        3-vectors). F_z acts through the reconstructed deflection, so a force at a
        vertex loads only its w dof."""
        points = np.asarray(points, dtype=float).reshape(2, -1)
        forces = np.asarray(forces, dtype=float).reshape(3, -1)
        if forces.shape[1] != points.shape[1]:
            raise ValueError(f"forces must have shape (3, {points.shape[1]}) for "
                             f"{points.shape[1]} points, got {forces.shape}")
        cells, X = find_elements(self.mesh, points)
        edofs = self._geometry.element_dofs[:, cells]
        ns = self._geometry.grad_phi.shape[0]
        element = IN_PLANE[self.in_plane]()
        f = np.zeros(self.ndofs)
        for s_ in range(ns):
            phi, _ = element.lbasis(X, s_)
            np.add.at(f, edofs[2 * s_], forces[0] * phi)
            np.add.at(f, edofs[2 * s_ + 1], forces[1] * phi)
        psi = deflection_basis(self.mesh, X[:, :, None], elements=cells)[:, :, 0]
        np.add.at(f, edofs[2 * ns:], forces[2] * psi)
        return f

    # -------------------------------------------------------------- boundary conditions

    def constraints(self, conditions: dict) -> tuple[np.ndarray, np.ndarray]:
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
            facets, nodes = _condition_location(self.mesh, name)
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
                prescribed += [(self.dofs.w[nodes], 0.0), (self.dofs.w_x[nodes], 0.0),
                               (self.dofs.w_y[nodes], 0.0)]
            elif kind == "simply_supported":
                prescribed += [(self.dofs.w[nodes], 0.0)]
                prescribed += [(dofs, 0.0) for dofs in _tangential_slopes(self, name, facets)]
            for key in PRESCRIBABLE:
                if key in spec:
                    prescribed += _prescribed(self, key, spec[key], nodes, facets)
            for dofs, vals in prescribed:
                for dof, val in zip(dofs, np.broadcast_to(vals, dofs.shape)):
                    old = values.setdefault(int(dof), float(val))
                    if not np.isclose(old, val, rtol=1e-12, atol=1e-14):
                        raise ValueError(f"boundary {name!r} prescribes {val:g} at dof {dof} "
                                         f"which another condition set to {old:g}")
        fixed = np.array(sorted(values), dtype=np.int64)
        return fixed, np.array([values[d] for d in fixed])

    # -------------------------------------------------------------- evaluation

    def total_deflection(self, x: np.ndarray) -> np.ndarray:
        """Per-vertex (w, w_x, w_y) of the total deflection w0 + w, (3, nvertices)."""
        return self.w0 + self.dofs.bending_values(x)

    def deflection_at(self, x: np.ndarray, points, total: bool = True) -> np.ndarray:
        """Reconstructed deflection (total w0 + w by default) at points (2, npts)."""
        dofs = self.total_deflection(x) if total else self.dofs.bending_values(x)
        return deflection_at(self.mesh, dofs, np.asarray(points, dtype=float).reshape(2, -1))

    def deflection_refined(self, x: np.ndarray, nrefs: int = 2, total: bool = True):
        """Refined mesh and reconstructed deflection on it, for plots."""
        dofs = self.total_deflection(x) if total else self.dofs.bending_values(x)
        return deflection_refined(self.mesh, dofs, nrefs)

    def nodal_moments(self, x: np.ndarray) -> np.ndarray:
        """Bending moments (M_xx, M_yy, M_xy) at the vertices, (3, nvertices): the
        element values at each vertex averaged over the elements around it."""
        return self._vertex_average(x, "M")

    def nodal_membrane_forces(self, x: np.ndarray) -> np.ndarray:
        """Membrane forces (N_xx, N_yy, N_xy) at the vertices, averaged like the moments."""
        return self._vertex_average(x, "N")

    def _vertex_average(self, x, which):
        g = self._geometry
        X = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])          # the three vertices
        mapping = g.scalar_basis.mapping
        values, grads = ElementTriDKT().basis_all(mapping, X)
        element = IN_PLANE[self.in_plane]()
        xv = np.asarray(x, dtype=float)
        xe = xv[g.element_dofs]
        ns = g.grad_phi.shape[0]
        invDF = mapping.invDF(X)
        gphi = np.array([np.einsum("rjeq,rq->jeq", invDF, element.lbasis(X, s_)[1])
                         for s_ in range(ns)])
        grad_u = np.einsum("sce,sjeq->cjeq", xe[:2 * ns].reshape(ns, 2, -1), gphi)
        beta0 = np.einsum("ie,iceq->ceq", vertex_dofs(self.mesh, self.w0), values)
        beta = beta0 + np.einsum("ie,iceq->ceq", xe[2 * ns:], values)
        kappa = np.stack([grads[:, 0, 0], grads[:, 1, 1], grads[:, 0, 1] + grads[:, 1, 0]], 1)
        kappa = np.einsum("ie,iveq->veq", xe[2 * ns:], kappa)
        q = self._constitutive(grad_u, beta, beta0, kappa)
        val = getattr(q, which)                                    # (3, nel, 3 vertices)
        out = np.zeros((3, self.mesh.nvertices))
        count = np.bincount(self.mesh.t.ravel(), minlength=self.mesh.nvertices)
        for a in range(3):
            for c in range(3):
                out[c] += np.bincount(self.mesh.t[a], weights=val[c, :, a], minlength=self.mesh.nvertices)
        return out / count


def shell_model(mesh, material: Elastic, in_plane: str = "P1",
                intorder: int = DEFAULT_INTORDER, w0=None) -> ShellModel:
    """The shell model of ``material`` (E, nu, thickness t) on a triangle mesh, with P1 or
    P2 in-plane elements and the stress-free initial deflection ``w0`` (per-vertex
    (3, nvertices) values w, w_x, w_y, or a full dof vector; default flat)."""
    _check_mesh(mesh)
    _check_in_plane(in_plane)
    if not isinstance(material, Elastic):
        raise TypeError(f"material must be a skwrinkle.materials.Elastic, got {type(material).__name__}")
    if int(intorder) != intorder or intorder < 1:
        raise ValueError(f"intorder must be a positive integer, got {intorder!r}")
    element = shell_element(in_plane)
    layout, dofs = _layout(mesh, element)
    geometry = _geometry(mesh, in_plane, int(intorder), element, dofs)
    model = ShellModel(mesh, material, in_plane, int(intorder),
                       np.zeros((3, mesh.nvertices)), layout, dofs, geometry)
    return model if w0 is None else model.with_imperfection(w0)


def _rows(A):
    """(nfun, ncomp, nel, nqp) -> (nel, nfun, ncomp * nqp), for batched matmul."""
    n, c, e, q = A.shape
    return A.transpose(2, 0, 1, 3).reshape(e, n, c * q)


def _as_vertex_values(model, w0):
    w0 = np.asarray(w0, dtype=float)
    if w0.shape == (model.ndofs,):
        return model.dofs.bending_values(w0)
    if w0.shape == (3, model.mesh.nvertices):
        return w0.copy()
    raise ValueError(f"w0 must be per-vertex values (3, {model.mesh.nvertices}) (w, w_x, w_y) "
                     f"or a shell dof vector ({model.ndofs},), got shape {w0.shape}")


def _as_voigt_stress(model, N):
    N = np.asarray(N, dtype=float)
    shape = model.dx.shape
    if N.shape == (2, 2) + shape:
        N = np.array([N[0, 0], N[1, 1], 0.5 * (N[0, 1] + N[1, 0])])
    if N.shape != (3,) + shape:
        raise ValueError(f"stress must have shape (3, {shape[0]}, {shape[1]}) (Voigt xx, yy, xy "
                         f"at the quadrature points) or (2, 2, {shape[0]}, {shape[1]}), got {N.shape}")
    return N


def uniform_stress(model: ShellModel, Nxx: float = 0.0, Nyy: float = 0.0,
                   Nxy: float = 0.0) -> np.ndarray:
    """A uniform membrane force state (Voigt, at the quadrature points) [N/mm]."""
    return np.array([Nxx, Nyy, Nxy])[:, None, None] * np.ones((3,) + model.dx.shape)


def _boundary_facets(mesh, name):
    boundaries = mesh.boundaries or {}
    if not isinstance(name, str):
        raise TypeError(f"boundary must be given by name (a str) or, in conditions, as a "
                        f"vertex position (x, y); got {name!r}")
    if name not in boundaries:
        raise ValueError(f"boundary {name!r} is not known: the mesh has "
                         f"{sorted(boundaries) if boundaries else 'no named boundaries'}"
                         " (tag them with mesh.with_boundaries)")
    return np.asarray(boundaries[name])


def _condition_location(mesh, name):
    """(facets, vertices) addressed by a boundary name or an (x, y) vertex position."""
    if isinstance(name, tuple) and len(name) == 2 and all(np.isscalar(c) for c in name):
        distance = np.hypot(mesh.p[0] - name[0], mesh.p[1] - name[1])
        vertex = int(np.argmin(distance))
        if distance[vertex] > 1e-10 * np.ptp(mesh.p, axis=1).max():
            raise ValueError(f"no mesh vertex at the point {name}: the nearest is "
                             f"{mesh.p[:, vertex].tolist()}")
        return np.zeros(0, dtype=np.int64), np.array([vertex])
    facets = _boundary_facets(mesh, name)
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


def rigid_body_modes(model: ShellModel) -> tuple[np.ndarray, np.ndarray]:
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


def check_supports(model: ShellModel, fixed, part: str = "all") -> None:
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


# ------------------------------------------------------------------ linear buckling

@dataclass(frozen=True, eq=False)
class BucklingModes:
    """Lowest buckling load factors lambda (the stress times lambda is critical) and the
    mode shapes as full dof vectors (zeros on fixed dofs), normalised to max |w| = 1."""

    load_factors: np.ndarray      # (k,)
    modes: np.ndarray             # (ndofs, k)
    model: ShellModel

    def deflection(self, j: int) -> np.ndarray:
        """Per-vertex (w, w_x, w_y) of mode j, (3, nvertices)."""
        return self.model.dofs.bending_values(self.modes[:, j])


def linear_buckling(model: ShellModel, stress, fixed, k: int = 4, state=None,
                    part: str = "all") -> BucklingModes:
    r"""Lowest k buckling modes of :math:`(K + \lambda K_\sigma(N))\,\phi = 0`.

    ``stress`` is the membrane force N at the quadrature points (Voigt (3, nel, nqp),
    e.g. :func:`uniform_stress` or ``model.membrane_stress(x)``); K is the material
    stiffness at ``state`` (default the flat, unloaded shell). ``fixed`` are the
    supported dofs (zero in the modes); ``part='bending'`` keeps only the w, w_x, w_y
    dofs (exact for a flat state, where in- and out-of-plane decouple). Solved by
    ARPACK (``eigsh``) on :math:`-K_\sigma\phi = \mu K\phi` with K factorised once, i.e.
    shift-invert about :math:`\lambda = 0`: the largest :math:`\mu = 1/\lambda` are the
    lowest positive load factors."""
    if int(k) != k or k < 1:
        raise ValueError(f"k must be a positive integer, got {k!r}")
    check_supports(model, fixed, part=part)
    x = model.zeros() if state is None else np.asarray(state, dtype=float)
    K = model.material_stiffness(x)
    G = -model.geometric_stiffness(stress)
    keep = {"all": np.arange(model.ndofs), "bending": model.dofs.bending,
            "membrane": model.dofs.membrane}[part]
    active = np.setdiff1d(keep, np.asarray(fixed, dtype=np.int64))
    if k >= active.size:
        raise ValueError(f"k = {k} must be smaller than the number of free dofs ({active.size})")
    Ka = K[active][:, active].tocsc()
    Ga = G[active][:, active].tocsc()
    try:
        lu = spla.splu(Ka)
    except RuntimeError as err:
        raise SupportError(f"the stiffness on the free dofs is singular ({err}) although the "
                           "supports hold every rigid-body motion: a mechanism (e.g. an "
                           "unsupported slope dof or a zero-stiffness material)") from err
    Kinv = spla.LinearOperator(Ka.shape, matvec=lu.solve, dtype=float)
    mu, phi = spla.eigsh(Ga, k=int(k), M=Ka, Minv=Kinv, which="LA")
    order = np.argsort(-mu)
    mu, phi = mu[order], phi[:, order]
    if not np.any(mu > 0):
        raise ValueError("the stress state does not buckle the shell (no positive load "
                         "factor): is there any compression in it?")
    positive = mu > 1e-12 * np.abs(mu).max()
    modes = np.zeros((model.ndofs, int(positive.sum())))
    modes[active] = phi[:, positive]
    wmax = np.abs(modes[model.dofs.w]).max(axis=0)
    modes /= np.where(wmax > 0, wmax, 1.0)
    return BucklingModes(1.0 / mu[positive], modes, model)


# ------------------------------------------------------------------ tied dofs

@dataclass(frozen=True, eq=False)
class Tied:
    """A model whose dofs in each group move together, x = T y (e.g. an edge held
    straight: all its normal displacements equal one master dof, the first of the
    group). ``internal(y)`` returns the reduced :math:`T^T f` and :math:`T^T K T`."""

    parent: object
    T: sp.csr_matrix

    @property
    def ndofs(self) -> int:
        return self.T.shape[1]

    def internal(self, y):
        f, K = self.parent.internal(self.T @ y)
        return self.T.T @ f, (self.T.T @ K @ self.T).tocsr()

    def full(self, y) -> np.ndarray:
        """The parent's dof vector x = T y."""
        return self.T @ y

    def reduce(self, f) -> np.ndarray:
        """Reduced load vector T^T f."""
        return self.T.T @ f

    def index(self, dofs) -> np.ndarray:
        """Reduced indices of parent dofs (e.g. fixed dofs); a tied dof must be the
        master of its group (prescribing it prescribes the whole group)."""
        dofs = np.asarray(dofs, dtype=np.int64)
        T = self.T.tocsr()
        columns = T.indices[T.indptr[dofs]]
        first = np.full(self.ndofs, -1)
        first[T.indices[::-1]] = np.arange(T.shape[0])[::-1]        # master = first dof
        slaves = dofs[first[columns] != dofs]
        if slaves.size:
            raise ValueError(f"dofs {slaves[:5].tolist()} are tied to others: prescribe their "
                             "group's first dof or leave them free")
        return columns


def tie(parent, groups) -> Tied:
    """Tie each group (array of parent dofs) to its first dof."""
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
    return Tied(parent, T)
