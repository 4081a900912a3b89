r"""Geometrically nonlinear in-plane membrane with the wrinkling material (total Lagrangian).

With the displacement :math:`u`, the deformation gradient and Green strain are

.. math::  F = I + \nabla u, \qquad E = \tfrac12 (F^T F - I),

the 2nd Piola-Kirchhoff stress :math:`S = S(E)` comes from :mod:`skwrinkle.materials`,
and the virtual work and its linearisation are

.. math::  \delta W = \int_\Omega t\, S : \delta E \, dA, \qquad
           \Delta\delta W = \int_\Omega t\, \delta E : \mathbb{D} : \Delta E \, dA
           + \int_\Omega t\, S : (\nabla\delta u^T \nabla\Delta u) \, dA .

The material is evaluated once per Newton iteration at the quadrature points
(:func:`membrane_fields`) and handed to the forms. Two implementations of the same
forms exist: the readable scikit-fem forms ``membrane_residual`` and
``membrane_tangent``, and the vectorised kernel used by :class:`MembraneModel`,
which assembles several times faster; the tests check that they agree.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from skfem import (Basis, BilinearForm, ElementQuad1, ElementTriP1, ElementTriP2,
                   ElementVector, LinearForm, MeshQuad1)
from skfem.helpers import ddot, grad, mul, transpose

from . import fused, materials
from .assembly import Scatter, basis_gradients
from .materials import (SLACK, TAUT, WRINKLED, Elastic, MaterialResponse, Wrinkling,
                        voigt_to_tensor)
from .meshes import check_element_geometry

__all__ = ["ELEMENTS", "INTORDER", "MEMBRANE_ELEMENT", "ELEMENT_CLASS_NAMES", "membrane_basis", "green_strain",
           "respond", "membrane_fields", "membrane_residual", "membrane_tangent", "MembraneResult",
           "element_classes", "MembraneModel", "membrane_model", "COMPONENTS", "boundary_dofs",
           "edge_load", "ELEMENT_TAUT", "ELEMENT_PARTLY_WRINKLED", "ELEMENT_WRINKLED",
           "ELEMENT_SLACK", "voigt_to_tensor"]

ELEMENTS = {"P1": ElementTriP1, "P2": ElementTriP2, "Q1": ElementQuad1}
#: default quadrature orders: exact for the (linear part of the) stiffness
INTORDER = {"P1": 2, "P2": 4, "Q1": 2}
#: the element of each kind of mesh cell (the paper's square names its meshes so)
MEMBRANE_ELEMENT = {"quad": "Q1", "tri": "P1"}

# element classes of the wrinkle map (paper Fig. 1a)
ELEMENT_TAUT, ELEMENT_PARTLY_WRINKLED, ELEMENT_WRINKLED, ELEMENT_SLACK = 0, 1, 2, 3
ELEMENT_CLASS_NAMES = ("taut", "partly wrinkled", "wrinkled", "slack")


def membrane_basis(mesh, element: str = "P1", intorder: int | None = None) -> Basis:
    """Vector basis (u, v) for the membrane on ``mesh``: element 'P1', 'P2' or 'Q1'; a
    mesh with collapsed or folded elements is refused
    (:func:`skwrinkle.meshes.check_element_geometry`)."""
    if element not in ELEMENTS:
        raise ValueError(f"element = {element!r} is not allowed: choose one of {sorted(ELEMENTS)}")
    wants_quad = element == "Q1"
    if wants_quad != isinstance(mesh, MeshQuad1):
        kind = "a quadrilateral" if wants_quad else "a triangular"
        raise ValueError(f"element = {element!r} needs {kind} mesh, got {type(mesh).__name__}")
    check_element_geometry(mesh)
    return Basis(mesh, ElementVector(ELEMENTS[element]()),
                 intorder=INTORDER[element] if intorder is None else intorder)


def green_strain(grad_u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""F = I + grad u (2, 2, ...) and the Green strain in Voigt form (3, ...), summed as
    :math:`\mathrm{sym}\nabla u + \tfrac12\nabla u^T\nabla u` (not :math:`\tfrac12(F^TF - I)`,
    which loses small strains to round-off)."""
    H = np.asarray(grad_u)
    F = H + np.eye(2).reshape(2, 2, *([1] * (H.ndim - 2)))
    Q = np.einsum("ki...,kj...->ij...", H, H)
    return F, np.array([H[0, 0] + 0.5 * Q[0, 0], H[1, 1] + 0.5 * Q[1, 1],
                        H[0, 1] + H[1, 0] + Q[0, 1]])


def respond(material: Elastic, strain: np.ndarray) -> MaterialResponse:
    """The material law at quadrature points: the wrinkling model for a
    :class:`~skwrinkle.materials.Wrinkling` material, plain elasticity otherwise."""
    if isinstance(material, Wrinkling):
        return materials.wrinkle_state(material, strain)
    return materials.elastic_response(material, strain)


def membrane_fields(basis: Basis, material: Elastic, x: np.ndarray) -> dict:
    """Everything the forms need at the quadrature points, computed once:
    F, the Green strain, the stress tensor S, the Voigt tangent D and the response."""
    grad_u = basis.interpolate(x).grad
    F, strain = green_strain(np.asarray(grad_u))
    response = respond(material, strain)
    return {"F": F, "strain": strain, "S": voigt_to_tensor(response.stress),
            "D": response.tangent, "t": material.t, "response": response}


def _delta_green(F, dF):
    """Voigt variation of the Green strain, sym(F^T dF)."""
    A = mul(transpose(F), dF)
    return np.array([A[0, 0], A[1, 1], A[0, 1] + A[1, 0]])


@LinearForm
def membrane_residual(v, w):
    r"""Internal virtual work :math:`t\, S : \delta E = t\,(FS) : \nabla\delta u`."""
    return w.t * ddot(mul(w.F, w.S), grad(v))


@BilinearForm
def membrane_tangent(du, v, w):
    r"""Material part :math:`t\,\delta E : \mathbb{D} : \Delta E` plus geometric part
    :math:`t\, S : (\nabla\delta u^T \nabla \Delta u)`."""
    dE_u, dE_v = _delta_green(w.F, grad(du)), _delta_green(w.F, grad(v))
    material = np.einsum("ij...,i...,j...->...", w.D, dE_v, dE_u)
    geometric = ddot(mul(grad(du), w.S), grad(v))
    return w.t * (material + geometric)


@dataclass(frozen=True)
class MembraneResult:
    """Converged membrane state at the quadrature points of ``basis``."""

    basis: Basis
    x: np.ndarray                 # dof vector of the displacement (u, v)
    strain: np.ndarray            # (3, nelems, nqp) Green strain, engineering shear
    stress: np.ndarray            # (3, nelems, nqp) 2nd Piola-Kirchhoff stress
    state: np.ndarray             # (nelems, nqp) TAUT / WRINKLED / SLACK
    direction: np.ndarray         # (2, nelems, nqp) tension direction (reference axes)

    @property
    def mesh(self):
        return self.basis.mesh

    @property
    def displacement(self) -> np.ndarray:
        """Nodal displacements at the mesh vertices, shape (2, nvertices)."""
        return self.x[self.basis.nodal_dofs]

    def displacement_at(self, points) -> np.ndarray:
        """(u, v) of the FE field at ``points`` (2, n) anywhere in the mesh, shape (2, n)
        (e.g. a finer global model's displacement on another model's boundary)."""
        points = np.asarray(points, dtype=float)
        return np.vstack([scalar.probes(points) @ self.x[dofs] for scalar, dofs
                          in zip(self.basis.split_bases(), self.basis.split_indices())])

    @property
    def principal_stress(self) -> tuple[np.ndarray, np.ndarray]:
        """Major and minor principal stresses (nelems, nqp)."""
        s1, s2, _ = materials.principal(*self.stress)
        return s1, s2

    @property
    def strain_magnitude(self) -> np.ndarray:
        """The larger principal Green strain in magnitude, max(|e1|, |e2|) (nelems, nqp):
        the material law is linear in the strain, sound for small strains only."""
        e1, e2, _ = materials.principal(self.strain[0], self.strain[1], 0.5 * self.strain[2])
        return np.maximum(np.abs(e1), np.abs(e2))

    def largest_strain(self) -> tuple[float, np.ndarray]:
        """The largest :attr:`strain_magnitude` and where it is, (x, y) [mm]."""
        magnitude = self.strain_magnitude
        at = np.unravel_index(np.argmax(magnitude), magnitude.shape)
        points = np.asarray(self.basis.global_coordinates())
        return float(magnitude[at]), points[(slice(None), *at)]

    def area_strained_beyond(self, limit: float) -> float:
        """The fraction of the membrane's area whose :attr:`strain_magnitude` exceeds
        ``limit``."""
        dx = self.basis.dx
        return float(dx[self.strain_magnitude > limit].sum() / dx.sum())

    @property
    def element_class(self) -> np.ndarray:
        """Per element: taut, partly wrinkled, wrinkled or slack (Fig. 1a colours)."""
        return element_classes(self.state)

    def area_by_class(self) -> dict:
        """Area [mm^2] of the elements of each class."""
        area = self.basis.dx.sum(axis=1)
        cls = self.element_class
        return {name: float(area[cls == k].sum()) for k, name in enumerate(ELEMENT_CLASS_NAMES)}


def element_classes(state: np.ndarray) -> np.ndarray:
    """Classify elements from the states of their quadrature points (nelems, nqp)."""
    cls = np.full(state.shape[0], ELEMENT_PARTLY_WRINKLED, dtype=np.int8)
    cls[np.all(state == TAUT, axis=1)] = ELEMENT_TAUT
    cls[np.all(state == WRINKLED, axis=1)] = ELEMENT_WRINKLED
    cls[np.all(state == SLACK, axis=1)] = ELEMENT_SLACK
    return cls


@dataclass(frozen=True)
class MembraneModel:
    """The in-plane wrinkling membrane on a basis: internal forces and tangent by the
    vectorised kernel, and the result object after a solve.

    Build with :func:`membrane_model`. ``internal(x)`` returns the internal force vector
    and the tangent matrix, as the solvers expect."""

    basis: Basis
    material: Elastic
    _G: np.ndarray = field(init=False, repr=False, compare=False)
    _scatter: Scatter = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_G", basis_gradients(self.basis))
        object.__setattr__(self, "_scatter", Scatter(self.basis.element_dofs, self.basis.N))

    @property
    def ndofs(self) -> int:
        return self.basis.N

    def internal(self, x: np.ndarray):
        """Internal force f_int(x) and tangent K(x), with the material evaluated once."""
        q = membrane_fields(self.basis, self.material, x)
        return self.kernel(q)

    def kernel(self, q: dict):
        """Assemble f_int and K from the quadrature-point fields ``q`` (vectorised; with
        numba installed, the compiled loop of :func:`skwrinkle.fused.membrane_arrays`)."""
        G, F, S, D = self._G, q["F"], q["S"], q["D"]
        dx = self.basis.dx * q["t"]
        if fused.available():
            fe, Ke = fused.membrane_arrays(G, F, S, D, dx)
            return self._scatter.vector(fe), self._scatter.matrix(Ke)
        A = np.einsum("kjeq,ikleq->ijleq", F, G)                    # F^T G_i
        B = np.stack([A[:, 0, 0], A[:, 1, 1], A[:, 0, 1] + A[:, 1, 0]], axis=1)
        FS = np.einsum("ikeq,kjeq->ijeq", F, S)
        fe = np.einsum("icjeq,cjeq,eq->ei", G, FS, dx)
        DB = np.einsum("abeq,jbeq->jaeq", D, B)
        GS = np.einsum("jckeq,kleq->jcleq", G, S)
        Ke = (np.einsum("iaeq,jaeq,eq->eij", B, DB, dx)
              + np.einsum("icleq,jcleq,eq->eij", G, GS, dx))
        return self._scatter.vector(fe), self._scatter.matrix(Ke)

    def strain_energy(self, x: np.ndarray) -> float:
        r"""Strain energy :math:`\int \tfrac12\, t\, S : E \, dA` (exact for the secant
        law of every state, whose stress derives from this potential)."""
        q = membrane_fields(self.basis, self.material, x)
        density = 0.5 * np.sum(q["response"].stress * q["strain"], axis=0)
        return float(np.sum(density * self.basis.dx) * self.material.t)

    def result(self, x: np.ndarray) -> MembraneResult:
        """Strain, stress, state and tension direction of the displacement x."""
        q = membrane_fields(self.basis, self.material, x)
        r = q["response"]
        return MembraneResult(self.basis, x.copy(), q["strain"], r.stress, r.state, r.direction)


def membrane_model(mesh, material: Elastic, element: str = "P1",
                   intorder: int | None = None) -> MembraneModel:
    """The total-Lagrangian membrane of ``material`` on ``mesh`` (the global model's field).

    Parameters
    ----------
    mesh : skfem.MeshTri1 or skfem.MeshQuad1
        Triangles for 'P1' and 'P2', quadrilaterals for 'Q1'; named boundaries
        (``mesh.with_boundaries``) serve :func:`boundary_dofs` and :func:`edge_load`.
    material : Elastic or Wrinkling
        The plane-stress material with the thickness t [mm]; a
        :class:`~skwrinkle.materials.Wrinkling` material adds the wrinkling law.
    element : {'P1', 'P2', 'Q1'}
        The Lagrange element of the displacement (u, v).
    intorder : int, optional
        The quadrature order (default :data:`INTORDER` of the element, exact for the
        linear part of the stiffness).

    Returns
    -------
    MembraneModel
        The model: ``internal(x) -> (f_int, K)`` for the solvers, ``result(x)`` for the
        strain, stress and wrinkle state of a solution.

    Raises
    ------
    ValueError
        For a mesh with collapsed (zero-area) or inverted and folded elements
        (:func:`skwrinkle.meshes.check_element_geometry`): it would solve silently to a
        wrong answer.
    """
    if not isinstance(material, Elastic):
        raise TypeError(f"material must be a skwrinkle.materials.Elastic or Wrinkling, "
                        f"got {type(material).__name__}")
    return MembraneModel(membrane_basis(mesh, element, intorder), material)


COMPONENTS = {"u": "u^1", "v": "u^2"}


def boundary_dofs(basis: Basis, boundary: str, components=("u", "v")) -> np.ndarray:
    """Dof indices of the displacement ``components`` ('u', 'v') on a named boundary."""
    if boundary not in (basis.mesh.boundaries or {}):
        known = sorted(basis.mesh.boundaries or {})
        raise ValueError(f"boundary {boundary!r} is not a named boundary of the mesh; "
                         f"known: {known}")
    unknown = [c for c in components if c not in COMPONENTS]
    if unknown:
        raise ValueError(f"components {unknown} are not allowed: choose from 'u', 'v'")
    return basis.get_dofs(boundary).all([COMPONENTS[c] for c in components])


def edge_load(basis: Basis, boundary: str, traction) -> np.ndarray:
    r"""Load vector of a dead edge load on a named boundary, :math:`\int_\Gamma T\cdot\delta u\,ds`.

    ``traction`` is a force per unit length [N/mm]: a constant 2-vector or a callable
    ``traction(x) -> (2, ...)`` of the reference coordinates."""
    boundary_dofs(basis, boundary, ())
    fb = basis.boundary(boundary)

    @LinearForm
    def load(v, w):
        T = traction(w.x) if callable(traction) else np.asarray(traction, float)[:, None, None]
        return T[0] * v[0] + T[1] * v[1]

    return load.assemble(fb)
