r"""Steel pins (Euler-Bernoulli beams) and Kevlar cables (rods) on the unknowns of a 2-D field.

A line part knows nothing of the element that carries the membrane or shell: it gets
the reference coordinates of a chain of nodes and the **global dof indices** of the
unknowns at those nodes, plus the indices of its own extra unknowns, which the caller
appends after the field's dofs (:func:`extra_dofs`). It offers ``ndofs`` (the full
global size) and ``internal(x) -> (f_int, K)``, so it goes straight into
:class:`skwrinkle.assembly.Coupled` next to a membrane or shell model.

* :class:`Beam2D`: the pin in the global (in-plane) model, a corotational
  Euler-Bernoulli beam in the plane; the in-plane rotation :math:`\theta_z` at each
  node is an extra unknown.
* :class:`Beam3D`: the pin in the local shell model, :class:`Beam2D` plus out-of-plane
  bending and torsion on the shell's DKT vertex unknowns :math:`(w, w_x, w_y)`.
* :class:`Rod`: the cable, total-Lagrangian two-node rods with the Green strain,
  optionally tension-only; in 3-D its tension stiffens it transversally.

Corotational rather than linear, because the membrane around a pin may rotate rigidly
by finite angles (a corner under load swings), while the pin itself, about 1000 times
stiffer than the membrane, hardly deforms: the corotational frame removes the rigid
motion exactly and leaves the small-strain beam in the frame, so a rigid rotation costs
no energy at any angle (a linear beam would resist it with a force growing like the
angle).

:func:`skwrinkle.globallocal.pinned.pins_and_cables` hangs pins and cables on a membrane
(nodes from :func:`membrane_line_nodes`, a :class:`Beam2D`) or a shell
(:func:`shell_line_nodes`, a :class:`Beam3D`). At zero tension the cable tip has no
stiffness across the cable, so the tangent of the unloaded state is singular there:
start Newton from slightly taut cables, hold the tip's transverse dof, or use the
stabilised solver.

Units: mm, N, MPa.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .assembly import Scatter
from .materials import check_range
from .meshes.operations import GEOMETRY_TOLERANCE, BoundaryChain, boundary_chain

__all__ = ["CircularSection", "STEEL_PIN", "KEVLAR_CABLE", "CABLE_LENGTH", "extra_dofs",
           "LineNodes", "membrane_line_nodes", "shell_line_nodes", "midpoint_node", "cable_points",
           "tip_load", "Beam2D", "Beam3D", "Rod", "GEOMETRY_TOLERANCE", "BoundaryChain",
           "boundary_chain"]


# ---------------------------------------------------------------------------- sections

@dataclass(frozen=True)
class CircularSection:
    r"""Solid circular cross-section of radius ``radius`` [mm] of a material with Young's
    modulus ``E`` [MPa] and Poisson's ratio ``nu`` (needed for torsion only):

    .. math::  A = \pi r^2, \qquad I = \frac{\pi r^4}{4}, \qquad J = \frac{\pi r^4}{2},
               \qquad G = \frac{E}{2(1+\nu)} .
    """

    radius: float
    E: float
    nu: float | None = None

    def __post_init__(self):
        check_range("radius", self.radius, 0.0, np.inf, hint=" (section radius in mm)")
        check_range("E", self.E, 0.0, np.inf, hint=" (Young's modulus in MPa)")
        if self.nu is not None:
            check_range("nu", self.nu, -1.0, 0.5, high_open=False, hint=" (Poisson's ratio)")

    @property
    def A(self) -> float:
        return np.pi * self.radius**2

    @property
    def I(self) -> float:  # noqa: E743 (the textbook name)
        return np.pi * self.radius**4 / 4.0

    @property
    def J(self) -> float:
        return np.pi * self.radius**4 / 2.0

    @property
    def G(self) -> float:
        if self.nu is None:
            raise ValueError("nu is None: the section needs Poisson's ratio nu for the "
                             "shear modulus G (torsion of the 3-D beam)")
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def EA(self) -> float:
        return self.E * self.A

    @property
    def EI(self) -> float:
        return self.E * self.I

    @property
    def GJ(self) -> float:
        return self.G * self.J


#: the paper's steel pin (1.5 mm diameter) and Kevlar cable (1 mm diameter, 49.5 mm long)
STEEL_PIN = CircularSection(radius=0.75, E=200e3, nu=0.3)
KEVLAR_CABLE = CircularSection(radius=0.5, E=70.3e3)
CABLE_LENGTH = 49.5


# ---------------------------------------------------------------------------- dofs and chains

def extra_dofs(start: int, count: int) -> np.ndarray:
    """Indices ``start, ..., start + count - 1`` of unknowns appended to the global vector
    (e.g. ``start = basis.N`` for the first ones after the membrane's dofs)."""
    if int(start) != start or start < 0:
        raise ValueError(f"start = {start!r} is not allowed: start must be an integer >= 0")
    if int(count) != count or count < 1:
        raise ValueError(f"count = {count!r} is not allowed: count must be an integer >= 1")
    return np.arange(int(start), int(start) + int(count))


@dataclass(frozen=True)
class LineNodes:
    """The nodes of a line on a 2-D field: reference coordinates and the global dof
    indices of the in-plane displacements u, v at each node, in order along the line;
    on a shell also those of the deflection and its slopes (None on a membrane)."""

    points: np.ndarray   # (2, m)
    u: np.ndarray        # (m,)
    v: np.ndarray        # (m,)
    w: np.ndarray | None = None
    w_x: np.ndarray | None = None
    w_y: np.ndarray | None = None


def membrane_line_nodes(basis, chain: BoundaryChain) -> LineNodes:
    """The u, v dofs of a vector P1, Q1 or P2 membrane basis along ``chain``.

    For P1 and Q1 the nodes are the chain's vertices; for P2 the facet midpoints are
    interleaved, so a beam on them has two elements per mesh edge (its cubic is then
    nonconforming with the quadratic edge trace of the membrane, which is harmless for a
    pin far stiffer than the membrane)."""
    inner = getattr(basis.elem, "elem", None)
    ok = (inner is not None and getattr(basis.elem, "dim", None) == 2
          and inner.nodal_dofs == 1 and inner.facet_dofs in (0, 1))
    if not ok:
        raise ValueError("basis must be a 2-D vector Lagrange basis with one dof per vertex "
                         "and at most one per facet (P1, Q1 or P2), got element "
                         f"{type(basis.elem).__name__}")
    vertices, facets = chain.vertices, chain.facets
    if inner.facet_dofs == 0:
        return LineNodes(basis.mesh.p[:, vertices], basis.nodal_dofs[0, vertices],
                         basis.nodal_dofs[1, vertices])
    n = vertices.size
    u = np.empty(2 * n - 1, dtype=np.int64)
    v = np.empty_like(u)
    u[0::2], v[0::2] = basis.nodal_dofs[0, vertices], basis.nodal_dofs[1, vertices]
    u[1::2], v[1::2] = basis.facet_dofs[0, facets], basis.facet_dofs[1, facets]
    return LineNodes(basis.doflocs[:, u], u, v)


def shell_line_nodes(dofs, chain: BoundaryChain) -> LineNodes:
    """The u, v, w, w_x, w_y dofs of a shell at the vertices of ``chain``; ``dofs`` has
    them per vertex (:class:`skwrinkle.shell.ShellDofs`)."""
    vertices = chain.vertices
    return LineNodes(chain.points, dofs.u[vertices], dofs.v[vertices], dofs.w[vertices],
                     dofs.w_x[vertices], dofs.w_y[vertices])


def midpoint_node(points) -> int:
    """Index of the node of a chain at half its arc length (where the cable attaches);
    raises if no node lies there (use an even number of segments)."""
    points = _chain_points("points", points, require_straight=False)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=1), axis=0))])
    i = int(np.argmin(np.abs(s - 0.5 * s[-1])))
    if abs(s[i] - 0.5 * s[-1]) > GEOMETRY_TOLERANCE * s[-1]:
        raise ValueError(f"no node of the chain lies at its midpoint (nearest is {s[i]:.6g} "
                         f"of {s[-1]:.6g} along it): use an even number of segments")
    return i


def cable_points(start, direction, length: float = CABLE_LENGTH) -> np.ndarray:
    """Reference coordinates (2, 2) of a straight cable from ``start`` along
    ``direction`` (need not be unit) of ``length`` [mm]."""
    check_range("length", length, 0.0, np.inf, hint=" (cable length in mm)")
    start = np.asarray(start, dtype=float)
    direction = np.asarray(direction, dtype=float)
    if start.shape != (2,) or direction.shape != (2,):
        raise ValueError(f"start and direction must be 2-vectors, got shapes {start.shape} "
                         f"and {direction.shape}")
    norm = np.linalg.norm(direction)
    if not norm > 0:
        raise ValueError("direction must be a non-zero 2-vector")
    return np.stack([start, start + length * direction / norm], axis=1)


def tip_load(ndofs: int, tip_dofs, force) -> np.ndarray:
    """External load vector (ndofs,) of a dead force at a node whose dofs (u, v[, w])
    are ``tip_dofs``, e.g. the cable tip: ``force`` has one component per dof."""
    tip_dofs = _dof_indices("tip_dofs", tip_dofs, ndofs)
    force = np.asarray(force, dtype=float)
    if force.shape != tip_dofs.shape:
        raise ValueError(f"force must have one component per tip dof ({tip_dofs.size}), "
                         f"got shape {force.shape}")
    f = np.zeros(ndofs)
    np.add.at(f, tip_dofs, force)
    return f


def _check_ndofs(ndofs):
    if int(ndofs) != ndofs or ndofs < 1:
        raise ValueError(f"ndofs = {ndofs!r} is not allowed: ndofs must be a positive integer "
                         "(the size of the global vector, extra dofs included)")


def _dof_indices(name, dofs, ndofs, length=None):
    dofs = np.asarray(dofs)
    if dofs.ndim != 1 or not np.issubdtype(dofs.dtype, np.integer):
        raise ValueError(f"{name} must be a 1-D array of integer dof indices, got "
                         f"shape {dofs.shape} of {dofs.dtype}")
    if length is not None and dofs.size != length:
        raise ValueError(f"{name} has {dofs.size} entries but the chain has {length} "
                         "nodes: give one dof index per node")
    if dofs.size and (dofs.min() < 0 or dofs.max() >= ndofs):
        raise ValueError(f"{name} must lie in [0, ndofs = {ndofs}), got "
                         f"[{dofs.min()}, {dofs.max()}]")
    return dofs.astype(np.int64)


def _element_values(x, ndofs, element_dofs) -> np.ndarray:
    """The values of ``x`` (ndofs,) at the dofs of every element, shape (nel, nloc)."""
    x = np.asarray(x, dtype=float)
    if x.shape != (ndofs,):
        raise ValueError(f"x must have shape ({ndofs},), got {x.shape}")
    return x[element_dofs.T]


def _chain_points(name, points, require_straight):
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[0] != 2:
        raise ValueError(f"{name} must have shape (2, n), got {points.shape}")
    if points.shape[1] < 2:
        raise ValueError(f"{name} has {points.shape[1]} node(s): a chain needs at least 2")
    if not np.all(np.isfinite(points)):
        raise ValueError(f"{name} contains NaN or inf")
    lengths = np.linalg.norm(np.diff(points, axis=1), axis=0)
    total = lengths.sum()
    if np.any(lengths <= GEOMETRY_TOLERANCE * total) or total <= 0:
        bad = np.flatnonzero(lengths <= GEOMETRY_TOLERANCE * total)
        raise ValueError(f"{name}: segments {bad.tolist()} have zero length (repeated nodes)")
    if require_straight:
        chord = points[:, -1] - points[:, 0]
        s = chord / np.linalg.norm(chord)
        rel = points - points[:, :1]
        off = np.abs(s[0] * rel[1] - s[1] * rel[0]).max()
        along = s @ rel
        if off > GEOMETRY_TOLERANCE * total or np.any(np.diff(along) <= 0):
            raise ValueError(f"{name} is not a straight chain sorted along its line "
                             f"(largest offset {off:.3g} mm over length {total:.6g} mm); "
                             "pass require_straight=False for a polyline")
    return points


# ---------------------------------------------------------------------------- beams

def _corotational_strains(D, delta, theta, L0):
    r"""Generalised strains of the corotational beam and their first and second
    derivatives with respect to :math:`q = (d, \theta_1, \theta_2)`, where
    :math:`d = D + \Delta` (nel, k) is the current chord (k = 2, or 3 with w), D the
    reference chord of length L0 and theta (nel, 2) the nodal in-plane rotations.
    Returns e (nel, 3), g (nel, 3, k+2), H (nel, 3, k+2, k+2).

    The stretch is evaluated as :math:`l - L_0 = (2D\cdot\Delta + \Delta\cdot\Delta)/(l + L_0)`,
    free of the cancellation of :math:`l - L_0` at small strain."""
    nel, k = D.shape
    nq = k + 2
    d = D + delta
    S0 = D[:, :2] / L0[:, None]
    l = np.linalg.norm(d, axis=1)
    lp = np.linalg.norm(d[:, :2], axis=1)
    s = d[:, :2] / lp[:, None]
    m = np.stack([-s[:, 1], s[:, 0]], axis=1)
    alpha = np.arctan2(S0[:, 0] * s[:, 1] - S0[:, 1] * s[:, 0],
                       S0[:, 0] * s[:, 0] + S0[:, 1] * s[:, 1])
    local = np.angle(np.exp(1j * (theta - alpha[:, None])))

    stretch = (2.0 * np.einsum("ei,ei->e", D, delta)
               + np.einsum("ei,ei->e", delta, delta)) / (l + L0)
    e = np.stack([stretch, local[:, 0], local[:, 1]], axis=1)
    g = np.zeros((nel, 3, nq))
    H = np.zeros((nel, 3, nq, nq))
    g[:, 0, :k] = d / l[:, None]
    dd = np.einsum("ei,ej->eij", d, d)
    H[:, 0, :k, :k] = (np.eye(k) - dd / (l**2)[:, None, None]) / l[:, None, None]
    grad_alpha = m / lp[:, None]
    sm = np.einsum("ei,ej->eij", s, m)
    hess_alpha = -(sm + np.swapaxes(sm, 1, 2)) / (lp**2)[:, None, None]
    for a in (1, 2):
        g[:, a, :2] = -grad_alpha
        g[:, a, k + a - 1] = 1.0
        H[:, a, :2, :2] = -hess_alpha
    return e, g, H


def _hermite_bending(EI, L):
    r"""Cubic Hermite bending stiffness on :math:`(w_1, w_1', w_2, w_2')`, shape (nel, 4, 4)."""
    L = L[:, None, None]
    c = np.array([[12.0, 6.0, -12.0, 6.0], [6.0, 4.0, -6.0, 2.0],
                  [-12.0, -6.0, 12.0, -6.0], [6.0, 2.0, -6.0, 4.0]])
    powers = np.array([[0, 1, 0, 1], [1, 2, 1, 2], [0, 1, 0, 1], [1, 2, 1, 2]])
    return EI * c * L**powers / L**3


class _CorotationalBeam:
    """What :class:`Beam2D` and :class:`Beam3D` share: input checks, element geometry,
    the corotational in-plane part and the scatter to global arrays. A subclass names
    its per-node dofs (``dof_names``, theta last), how many of them are translations of
    the chord, and may add a constant element matrix ``K_linear``."""

    dof_names: tuple = ()
    translations: int = 2

    def _setup(self):
        if not isinstance(self.section, CircularSection):
            raise TypeError(f"section must be a CircularSection, got {type(self.section).__name__}")
        _check_ndofs(self.ndofs)
        points = _chain_points("points", self.points, self.require_straight)
        n, k, per_node = points.shape[1], self.translations, len(self.dof_names)
        dofs = np.stack([_dof_indices(name, getattr(self, name), self.ndofs, n)
                         for name in self.dof_names])
        element_dofs = np.concatenate([dofs[:, :-1], dofs[:, 1:]], axis=0)      # node-major
        D = np.zeros((n - 1, k))
        D[:, :2] = np.diff(points, axis=1).T
        L0 = np.linalg.norm(D, axis=1)
        T = np.zeros((k + 2, 2 * per_node))        # q = (d - D, theta1, theta2) from element dofs
        for c in range(k):
            T[c, c], T[c, per_node + c] = -1.0, 1.0
        T[k, per_node - 1] = T[k + 1, 2 * per_node - 1] = 1.0
        EA, EI = self.section.EA, self.section.EI
        C = np.array([[EA, 0.0, 0.0], [0.0, 4 * EI, 2 * EI], [0.0, 2 * EI, 4 * EI]])
        object.__setattr__(self, "_geometry", {
            "D": D, "L0": L0, "S0": D[:, :2] / L0[:, None], "T": T, "C": C / L0[:, None, None],
            "element_dofs": element_dofs, "scatter": Scatter(element_dofs, int(self.ndofs))})

    @property
    def nelems(self) -> int:
        return self._geometry["L0"].size

    def _state(self, x):
        """Element dof values, generalised strains, their derivatives and the forces."""
        g = self._geometry
        xe = _element_values(x, self.ndofs, g["element_dofs"])
        q = xe @ g["T"].T
        k = self.translations
        e, grad, H = _corotational_strains(g["D"], q[:, :k], q[:, k:], g["L0"])
        sigma = np.einsum("eij,ej->ei", g["C"], e)
        return xe, e, grad, H, sigma

    def internal(self, x: np.ndarray):
        """Internal force f_int(x) and tangent K(x) of the beam, global size ``ndofs``."""
        g = self._geometry
        xe, _, grad, H, sigma = self._state(x)
        T = g["T"]
        fq = np.einsum("ek,eki->ei", sigma, grad)
        Kq = (np.einsum("eki,ekl,elj->eij", grad, g["C"], grad)
              + np.einsum("ek,ekij->eij", sigma, H))
        fe, Ke = fq @ T, np.einsum("ia,eij,jb->eab", T, Kq, T)
        if "K_linear" in g:
            fe = fe + np.einsum("eij,ej->ei", g["K_linear"], xe)
            Ke = Ke + g["K_linear"]
        return g["scatter"].vector(fe), g["scatter"].matrix(Ke)

    def strain_energy(self, x: np.ndarray) -> float:
        r"""Strain energy :math:`\sum_e \tfrac12 \varepsilon^T C \varepsilon` (plus the
        linear out-of-plane part of :class:`Beam3D`)."""
        g = self._geometry
        xe, e, _, _, sigma = self._state(x)
        total = 0.5 * np.einsum("ei,ei->", sigma, e)
        if "K_linear" in g:
            total += 0.5 * np.einsum("ei,eij,ej->", xe, g["K_linear"], xe)
        return float(total)

    def axial_force(self, x: np.ndarray) -> np.ndarray:
        """Axial force N = EA (l - L0)/L0 of each element (tension positive)."""
        return self._state(x)[4][:, 0]

    def end_moments(self, x: np.ndarray) -> np.ndarray:
        """In-plane bending moments (M1, M2) of each element, shape (nel, 2)."""
        return self._state(x)[4][:, 1:]


@dataclass(frozen=True)
class Beam2D(_CorotationalBeam):
    r"""In-plane corotational Euler-Bernoulli beam through a chain of nodes (the pin in
    the global model). Unknowns per node: the field's u, v and the beam's own rotation
    :math:`\theta_z` (an extra dof).

    Element between nodes 1, 2 with reference chord :math:`D = X_2 - X_1`, length
    :math:`L_0`, unit tangent :math:`S_0`. The current chord :math:`d = D + u_2 - u_1`,
    of length :math:`l` and direction :math:`s`, has turned rigidly by
    :math:`\alpha = \angle(S_0, s)`; what is left are the local, small deformations

    .. math::  e = l - L_0, \qquad \bar\theta_a = \theta_a - \alpha \quad (a = 1, 2),

    resisted by the small-strain beam in the rotating frame,

    .. math::  \Pi_e = \frac{EA}{2L_0} e^2 + \frac{EI}{2L_0}
               \begin{bmatrix}\bar\theta_1\\ \bar\theta_2\end{bmatrix}^T
               \begin{bmatrix}4 & 2\\ 2 & 4\end{bmatrix}
               \begin{bmatrix}\bar\theta_1\\ \bar\theta_2\end{bmatrix} .

    With the generalised strains :math:`\varepsilon = (e, \bar\theta_1, \bar\theta_2)`, their
    stiffness C and forces :math:`\sigma = C\varepsilon = (N, M_1, M_2)`,

    .. math::  f = \sum_k \sigma_k \nabla\varepsilon_k, \qquad
               K = \nabla\varepsilon^T C \nabla\varepsilon + \sum_k \sigma_k \nabla^2\varepsilon_k,

    with :math:`\nabla l = s`, :math:`\nabla^2 l = (I - s s^T)/l`,
    :math:`\nabla\alpha = m/l`, :math:`\nabla^2\alpha = -(s m^T + m s^T)/l^2`
    (derivatives with respect to d; m = z × s the in-plane normal). This is the
    element of Crisfield, *Non-linear Finite Element Analysis of Solids and
    Structures*, vol. 1, §7.3, with the same tangent.

    ``points`` (2, n) are the reference coordinates; ``u``, ``v``, ``theta`` (n,) the
    global dof indices at the nodes; ``ndofs`` the full global size."""

    ndofs: int
    points: np.ndarray
    u: np.ndarray
    v: np.ndarray
    theta: np.ndarray
    section: CircularSection
    require_straight: bool = True
    _geometry: dict = field(init=False, repr=False, compare=False)

    dof_names = ("u", "v", "theta")
    translations = 2

    def __post_init__(self):
        self._setup()


@dataclass(frozen=True)
class Beam3D(_CorotationalBeam):
    r"""The pin in the local shell model: :class:`Beam2D` (axial and in-plane bending,
    corotational, with :math:`\theta_z` an extra dof) plus out-of-plane bending and
    torsion on the shell's DKT vertex unknowns :math:`(w, w_x, w_y)`.

    With the reference unit tangent :math:`S` of an element and its in-plane normal
    :math:`N = \hat z \times S`, the slope along the beam and the twist angle at a node
    are

    .. math::  w' = S\cdot\nabla w, \qquad \varphi = N\cdot\nabla w

    (:math:`\varphi` is the rotation about S of the shell's normal). Out-of-plane bending
    is the cubic Hermite beam on :math:`(w_1, w'_1, w_2, w'_2)` and torsion is linear:

    .. math::  \Pi_b = \frac{EI}{2L_0^3} a^T
               \begin{bmatrix} 12 & 6L_0 & -12 & 6L_0\\ 6L_0 & 4L_0^2 & -6L_0 & 2L_0^2\\
               -12 & -6L_0 & 12 & -6L_0\\ 6L_0 & 2L_0^2 & -6L_0 & 4L_0^2\end{bmatrix} a,
               \quad a = (w_1, w'_1, w_2, w'_2), \qquad
               \Pi_t = \frac{GJ}{2L_0}(\varphi_2 - \varphi_1)^2 ,

    both in the reference configuration, as the shell's slopes are reference gradients
    (total Lagrangian). The chord of the axial term includes w,
    :math:`d = (D + u_2 - u_1,\ w_2 - w_1)`, so that a tilted pin is not compressed
    and its tension stiffens it out of plane (consistent with the von Kármán membrane
    strain of the shell); the in-plane rotation :math:`\alpha` is that of the chord's
    in-plane projection. A finite rigid rotation about any in-plane axis (with
    :math:`\theta_z` following the projected chord) then costs no energy."""

    ndofs: int
    points: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    w_x: np.ndarray
    w_y: np.ndarray
    theta: np.ndarray
    section: CircularSection
    require_straight: bool = True
    _geometry: dict = field(init=False, repr=False, compare=False)

    dof_names = ("u", "v", "w", "w_x", "w_y", "theta")
    translations = 3

    def __post_init__(self):
        self._setup()
        self.section.G  # torsion needs nu: fail here rather than in the Newton loop
        g = self._geometry
        L0, S = g["L0"], g["S0"]
        N = np.stack([-S[:, 1], S[:, 0]], axis=1)
        a = np.zeros((L0.size, 4, 12))                 # (w1, w1', w2, w2') from the element dofs
        b = np.zeros((L0.size, 2, 12))                 # (phi1, phi2)
        for node in (0, 1):
            o = 6 * node
            a[:, 2 * node, o + 2] = 1.0
            a[:, 2 * node + 1, o + 3:o + 5] = S
            b[:, node, o + 3:o + 5] = N
        Kb = _hermite_bending(self.section.EI, L0)
        Kt = (self.section.GJ / L0)[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]])
        g["twist"] = b
        g["K_linear"] = (np.einsum("eai,eab,ebj->eij", a, Kb, a)
                         + np.einsum("eai,eab,ebj->eij", b, Kt, b))

    def torque(self, x: np.ndarray) -> np.ndarray:
        """Torque GJ (phi2 - phi1)/L0 of each element."""
        g = self._geometry
        phi = np.einsum("eai,ei->ea", g["twist"], self._state(x)[0])
        return self.section.GJ * (phi[:, 1] - phi[:, 0]) / g["L0"]


# ---------------------------------------------------------------------------- rods

@dataclass(frozen=True)
class Rod:
    r"""Geometrically nonlinear two-node rods along a chain of nodes (the cable), total
    Lagrangian with the Green strain. For an element of reference chord D (length
    :math:`L_0`) and current chord :math:`d = D + u_2 - u_1`,

    .. math::  E_G = \frac{d\cdot d - L_0^2}{2L_0^2}, \qquad S = EA\,E_G, \qquad
               \Pi_e = \tfrac12 EA\,L_0\,E_G^2,

    .. math::  f_2 = -f_1 = \frac{S}{L_0}\,d, \qquad
               K_{22} = \frac{EA}{L_0^3}\, d\,d^T + \frac{S}{L_0} I
               \quad (K_{11} = K_{22} = -K_{12}),

    S being the 2nd Piola-Kirchhoff axial force; the true tension is :math:`S\,l/L_0`.
    The term :math:`(S/L_0) I` is the transverse stiffness of a tensioned rod: N/L.
    ``dofs`` (k, n) holds the global dofs of (u, v) or (u, v, w) at the nodes, so the
    3-D rod includes w. ``tension_only`` makes a compressed rod (:math:`E_G < 0`) slack:
    its EA is multiplied by ``slack_stiffness`` (a tiny residual that keeps the
    tangent regular).

    :func:`skwrinkle.globallocal.pinned.pins_and_cables` hangs one from a pin's midpoint
    node to a free tip."""

    ndofs: int
    points: np.ndarray
    dofs: np.ndarray
    section: CircularSection
    tension_only: bool = False
    slack_stiffness: float = 1e-6
    _geometry: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.section, CircularSection):
            raise TypeError(f"section must be a CircularSection, got {type(self.section).__name__}")
        _check_ndofs(self.ndofs)
        check_range("slack_stiffness", self.slack_stiffness, 0.0, 1.0, high_open=False,
                     hint=" (fraction of EA left to a slack rod)")
        points = _chain_points("points", self.points, require_straight=False)
        dofs = np.asarray(self.dofs)
        if dofs.ndim != 2 or dofs.shape[0] not in (2, 3):
            raise ValueError(f"dofs must have shape (2, n) for (u, v) or (3, n) for (u, v, w), "
                             f"got {dofs.shape}")
        n = points.shape[1]
        dofs = np.stack([_dof_indices(f"dofs[{c}]", dofs[c], self.ndofs, n)
                         for c in range(dofs.shape[0])])
        k = dofs.shape[0]
        D = np.zeros((n - 1, k))
        D[:, :2] = np.diff(points, axis=1).T
        element_dofs = np.concatenate([dofs[:, :-1], dofs[:, 1:]], axis=0)
        object.__setattr__(self, "_geometry", {
            "D": D, "L0": np.linalg.norm(D, axis=1), "element_dofs": element_dofs,
            "scatter": Scatter(element_dofs, int(self.ndofs))})

    @property
    def nelems(self) -> int:
        return self._geometry["L0"].size

    def _state(self, x):
        g = self._geometry
        xe = _element_values(x, self.ndofs, g["element_dofs"])
        k = g["D"].shape[1]
        delta = xe[:, k:] - xe[:, :k]
        d, L0 = g["D"] + delta, g["L0"]
        strain = (np.einsum("ei,ei->e", g["D"], delta)
                  + 0.5 * np.einsum("ei,ei->e", delta, delta)) / L0**2
        EA = np.full(L0.shape, self.section.EA)
        if self.tension_only:
            EA[strain < 0.0] *= self.slack_stiffness
        return d, L0, strain, EA

    def green_strain(self, x: np.ndarray) -> np.ndarray:
        """Green strain of each element."""
        return self._state(x)[2]

    def strain_energy(self, x: np.ndarray) -> float:
        r"""Strain energy :math:`\sum_e \tfrac12 EA\, L_0 E_G^2`."""
        _, L0, strain, EA = self._state(x)
        return float(0.5 * np.sum(EA * L0 * strain**2))

    def tension(self, x: np.ndarray) -> np.ndarray:
        """True (Cauchy) axial force S l/L0 of each element, tension positive."""
        d, L0, strain, EA = self._state(x)
        return EA * strain * np.linalg.norm(d, axis=1) / L0

    def internal(self, x: np.ndarray):
        """Internal force f_int(x) and tangent K(x) of the rods, global size ``ndofs``."""
        d, L0, strain, EA = self._state(x)
        k = d.shape[1]
        S = EA * strain
        f2 = (S / L0)[:, None] * d
        K22 = ((EA / L0**3)[:, None, None] * np.einsum("ei,ej->eij", d, d)
               + (S / L0)[:, None, None] * np.eye(k))
        fe = np.concatenate([-f2, f2], axis=1)
        Ke = np.concatenate([np.concatenate([K22, -K22], axis=2),
                             np.concatenate([-K22, K22], axis=2)], axis=1)
        scatter = self._geometry["scatter"]
        return scatter.vector(fe), scatter.matrix(Ke)
