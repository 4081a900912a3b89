r"""The object a user holds: :class:`ShellModel`, built by :func:`shell_model`.

Its methods are an index of the shell: the fields and forces of a state (by the
vectorised kernel, :mod:`skwrinkle.shell.kernel`), the energies, the mass and damping
terms (:mod:`~skwrinkle.shell.mass`), loads (:mod:`~skwrinkle.shell.loads`),
boundary conditions (:mod:`~skwrinkle.shell.boundary_conditions`) and the evaluation of
a solution (deflections, nodal moments and forces).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from numbers import Real
from typing import ClassVar

import numpy as np
import scipy.sparse as sp
from skfem import Basis, MeshTri1

from ..elements import deflection_at, deflection_refined
from ..materials import Elastic
from ..meshes import check_element_geometry
from . import boundary_conditions, loads, mass
from .dofs import ShellDofs, shell_layout
from .forms import DEFAULT_INTORDER, as_columns, check_in_plane, check_mesh, shell_element
from .kernel import ShellFields, ShellKernel, as_voigt_stress, shell_kernel, vertex_average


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
    element: object = field(repr=False, compare=False)      # the composite skfem element
    kernel: ShellKernel = field(repr=False, compare=False)
    #: the shell family ('dkt'; 'mitc4' for :class:`~skwrinkle.shell.mitc4.MITC4Model`)
    family: ClassVar[str] = "dkt"
    _beta0: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_beta0", self.kernel.rotation(self.w0))

    # -------------------------------------------------------------- basics

    @property
    def ndofs(self) -> int:
        return self.dofs.ndofs

    @property
    def nelements(self) -> int:
        return self.mesh.nelements

    @functools.cached_property
    def basis(self) -> Basis:
        """scikit-fem basis of the composite element with the model's quadrature (built
        on first use: it stores every basis function at every point)."""
        return Basis(self.mesh, self.element, intorder=self.intorder)

    @property
    def dx(self) -> np.ndarray:
        """Quadrature weights times the Jacobian, (nelems, nqp)."""
        return self.kernel.dx

    def quadrature_points(self) -> np.ndarray:
        """Global coordinates of the quadrature points, (2, nelems, nqp)."""
        return np.asarray(self.kernel.scalar_basis.global_coordinates())

    def zeros(self) -> np.ndarray:
        return np.zeros(self.ndofs)

    def with_imperfection(self, w0) -> "ShellModel":
        """The same model with another stress-free initial deflection ``w0``: per-vertex
        values (3, nvertices) or a full shell dof vector (its w, w_x, w_y are taken).
        It shares the geometry and, once assembled, the bending stiffness (neither
        depends on w0)."""
        model = ShellModel(self.mesh, self.material, self.in_plane, self.intorder,
                           _as_vertex_values(self, w0), self.dofs, self.element, self.kernel)
        if "bending_stiffness" in self.__dict__:
            model.__dict__["bending_stiffness"] = self.bending_stiffness
        return model

    # -------------------------------------------------------------- fields and forces

    def fields(self, x: np.ndarray) -> ShellFields:
        """Strain, curvature, N and M at the quadrature points of the state x."""
        return self.kernel.fields(self.material, self._beta0, x)

    def membrane_stress(self, x: np.ndarray) -> np.ndarray:
        """Membrane force N (Voigt xx, yy, xy) at the quadrature points, (3, nelems, nqp)."""
        return self.fields(x).N

    def internal(self, x: np.ndarray):
        """Internal force vector and tangent stiffness at x (vectorised kernel; the
        bending part, linear in x, from :attr:`bending_stiffness`)."""
        f, Ke = self.kernel.element_arrays(self.material, self._beta0, x, force=True,
                                           stiffness=True, stress=None)
        K_b = self.bending_stiffness
        return f + K_b @ x, self.kernel.scatter.matrix(Ke, plus=K_b)

    def material_stiffness(self, x: np.ndarray | None = None) -> sp.csr_matrix:
        """Tangent without the initial-stress part (the linear stiffness at x = 0)."""
        x = self.zeros() if x is None else x
        _, Ke = self.kernel.element_arrays(self.material, self._beta0, x, force=False,
                                           stiffness=True, stress=False)
        return self.kernel.scatter.matrix(Ke, plus=self.bending_stiffness)

    @functools.cached_property
    def bending_stiffness(self) -> sp.csr_matrix:
        r""":math:`K_b = \int_\Omega B_\kappa^T \tfrac{t^3}{12}\mathbb{C}\,B_\kappa\,dA`:
        the curvature is linear in the DKT dofs, so the bending force is
        :math:`K_b x` and :math:`K_b` is assembled once."""
        return self.kernel.bending_stiffness(self.material)

    def geometric_stiffness(self, N: np.ndarray) -> sp.csr_matrix:
        r"""Initial-stress stiffness of a membrane force N at the quadrature points:
        Voigt (3, nelems, nqp) or tensor (2, 2, nelems, nqp);
        :math:`\int N : (\nabla\delta u^T\nabla\Delta u + \delta\beta\otimes\Delta\beta)`."""
        N = as_voigt_stress(N, self.dx.shape)
        _, Ke = self.kernel.element_arrays(self.material, self._beta0, self.zeros(),
                                           force=False, stiffness=False, stress=N)
        return self.kernel.scatter.matrix(Ke)

    # -------------------------------------------------------------- energies, mass, damping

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
        """Lumped unit-density mass per dof (``System.mass``): :func:`.mass.lumped_mass`."""
        return mass.lumped_mass(self, thickness)

    def deflection_gradient(self, thickness: float | None = None) -> sp.csr_matrix:
        r"""The gradient form :math:`G = t\int\nabla w\cdot\nabla\hat w\,dA` on the bending
        dofs: :func:`.mass.deflection_gradient`; with :meth:`lumped_mass` the damping
        :math:`M^* + \ell^2 G` of ``Stabilisation.gradient_length``."""
        return mass.deflection_gradient(self, thickness)

    # -------------------------------------------------------------- loads

    def pressure(self, q, kind: str = "lumped") -> np.ndarray:
        """Load vector of a dead pressure q [MPa] along +z: :func:`.loads.pressure`."""
        return loads.pressure(self, q, kind)

    def edge_load(self, boundary: str, force, intorder: int = 4) -> np.ndarray:
        """Load vector of a force per length (f_x, f_y, f_z) [N/mm] on the named
        boundary: :func:`.loads.edge_load`."""
        return loads.edge_load(self, boundary, force, intorder)

    def point_load(self, points, forces) -> np.ndarray:
        """Load vector of point forces (3, npoints) [N] at ``points`` (2, npoints):
        :func:`.loads.point_load`."""
        return loads.point_load(self, points, forces)

    # -------------------------------------------------------------- boundary conditions

    def constraints(self, conditions: dict) -> tuple[np.ndarray, np.ndarray]:
        """Fixed dofs and their prescribed values (at load factor 1) from conditions by
        boundary name, e.g. ``{'left': 'clamped', 'top': {'v': 0.1}}``:
        :func:`.boundary_conditions.constraints`."""
        return boundary_conditions.constraints(self, conditions)

    def supports(self, conditions: dict, smooth_turn: float = boundary_conditions.SMOOTH_TURN):
        """The same conditions on any polygonal boundary (simple support on slanted or
        curved edges holds the tangential slope in a rotated frame):
        :func:`.boundary_conditions.supports`, a :class:`.boundary_conditions.Supports`."""
        return boundary_conditions.supports(self, conditions, smooth_turn)

    # -------------------------------------------------------------- evaluation

    def total_deflection(self, x: np.ndarray) -> np.ndarray:
        """Per-vertex (w, w_x, w_y) of the total deflection w0 + w, (3, nvertices)."""
        return self.w0 + self.dofs.bending_values(x)

    def deflection_at(self, x: np.ndarray, points, total: bool = True) -> np.ndarray:
        """Reconstructed deflection (total w0 + w by default) at points (2, npts)."""
        dofs = self.total_deflection(x) if total else self.dofs.bending_values(x)
        return deflection_at(self.mesh, dofs, as_columns(points, 2, "points", "(x, y)"))

    def deflection_refined(self, x: np.ndarray, nrefs: int = 2, total: bool = True):
        """Refined mesh and reconstructed deflection on it, for plots."""
        dofs = self.total_deflection(x) if total else self.dofs.bending_values(x)
        return deflection_refined(self.mesh, dofs, nrefs)

    def nodal_moments(self, x: np.ndarray) -> np.ndarray:
        """Bending moments (M_xx, M_yy, M_xy) at the vertices, (3, nvertices): the
        element values at each vertex averaged over the elements around it."""
        return vertex_average(self, x, "M")

    def nodal_membrane_forces(self, x: np.ndarray) -> np.ndarray:
        """Membrane forces (N_xx, N_yy, N_xy) at the vertices, averaged like the moments."""
        return vertex_average(self, x, "N")


#: the shell families :func:`shell_model` builds
SHELLS = ("dkt", "mitc4")
#: the mesh element of each family, as ``skwrinkle.meshes`` names it
MESH_ELEMENT = {"dkt": "tri", "mitc4": "quad"}
#: ``shell_model``'s default quadrature: the family's own (4 for the DKT, 2 x 2 Gauss for MITC4)
FAMILY_DEFAULT = "the family's default"


def check_shell(shell) -> None:
    """Raise a ValueError unless ``shell`` names a shell family of :data:`SHELLS`."""
    if not isinstance(shell, str) or shell not in SHELLS:
        raise ValueError(f"shell = {shell!r} is not known: choose one of {list(SHELLS)} "
                         "('dkt' on triangles, 'mitc4' on quadrilaterals)")


def shell_model(mesh, material: Elastic, in_plane: str | None = None,
                intorder: int = FAMILY_DEFAULT, w0=None, shell: str = "dkt") -> ShellModel:
    """The von Kármán shell of ``material``: DKT on a triangle mesh (the default), or
    MITC4 on a quadrilateral mesh (``shell='mitc4'``,
    :func:`skwrinkle.shell.mitc4.mitc4_model`).

    Parameters
    ----------
    mesh : skfem.MeshTri1 or skfem.MeshQuad1
        Straight triangles (DKT) or bilinear quadrilaterals (MITC4); boundaries named
        with ``mesh.with_boundaries`` can be used in :meth:`ShellModel.constraints` and
        :meth:`ShellModel.edge_load`.
    material : Elastic
        Young's modulus E [MPa], Poisson's ratio nu and the thickness t [mm].
    in_plane : {'P1', 'P2'} or 'Q1', optional
        The Lagrange element of the in-plane displacement (u, v): 'P1' (default) or
        'P2' for the DKT, 'Q1' (the only one, default) for MITC4.
    intorder : int, optional
        The quadrature order; the family's default is exact for the bending stiffness and the
        geometric stiffness of a constant stress (4 for the DKT, 2 x 2 Gauss points
        for MITC4).
    w0 : ndarray, optional
        The stress-free initial deflection: per-vertex values (3, nvertices) (rows w,
        w_x, w_y; for MITC4 w and the rotation theta ~ grad w) or a full shell dof
        vector; default flat.
    shell : {'dkt', 'mitc4'}
        The shell family.

    Returns
    -------
    ShellModel
        The model (a :class:`~skwrinkle.shell.mitc4.MITC4Model` for MITC4), with the
        unknowns laid out as in ``model.dofs`` (the same for both families).
    """
    check_shell(shell)
    if shell == "mitc4":
        from .mitc4 import mitc4_model
        if in_plane not in (None, "Q1"):
            raise ValueError(f"in_plane = {in_plane!r} is not allowed for shell='mitc4': its "
                             "in-plane displacement is bilinear, 'Q1'")
        return mitc4_model(mesh, material, **({} if intorder is FAMILY_DEFAULT else {"intorder": intorder}),
                           w0=w0)
    in_plane = "P1" if in_plane is None else in_plane
    intorder = DEFAULT_INTORDER if intorder is FAMILY_DEFAULT else intorder
    check_mesh(mesh)
    check_element_geometry(mesh)
    check_in_plane(in_plane)
    if not isinstance(material, Elastic):
        raise TypeError(f"material must be a skwrinkle.materials.Elastic, got {type(material).__name__}")
    if (isinstance(intorder, bool) or not isinstance(intorder, Real) or int(intorder) != intorder
            or intorder < 1):
        raise ValueError(f"intorder must be a positive integer, got {intorder!r}")
    element = shell_element(in_plane)
    layout, dofs = shell_layout(mesh, element)
    kernel = shell_kernel(mesh, in_plane, int(intorder), element, dofs)
    model = ShellModel(mesh, material, in_plane, int(intorder),
                       np.zeros((3, mesh.nvertices)), layout, element, kernel)
    return model if w0 is None else model.with_imperfection(w0)


def _as_vertex_values(model, w0):
    w0 = np.asarray(w0, dtype=float)
    if w0.shape == (model.ndofs,):
        w0 = model.dofs.bending_values(w0)
    elif w0.shape == (3, model.mesh.nvertices):
        w0 = w0.copy()
    else:
        raise ValueError(f"w0 must be per-vertex values (3, {model.mesh.nvertices}) (w, w_x, "
                         f"w_y) or a shell dof vector ({model.ndofs},), got shape {w0.shape}")
    if not np.all(np.isfinite(w0)):
        raise ValueError("w0 (the initial deflection) contains NaN or inf")
    return w0
