r"""The mixed global/local model, the exact reference of the two-way coupling
(DESIGN.md §4.5b).

One nonlinear system: the local shell (:func:`~skwrinkle.globallocal.local.local_model`:
its pin, cable, imperfection and LBC) inside the region, the wrinkling membrane of the
global mesh with the other corners' pins and cables outside it. The parent unknowns are
the two models' dof vectors one after the other, :math:`X = [x_G; x_L]`; the shell's
in-plane dofs on :math:`\Gamma` are not unknowns but follow the membrane's nodes on
:math:`\Gamma` by the one-way transfer (:func:`~skwrinkle.globallocal.boundary.transfer_matrix`),

.. math::  u_L|_\Gamma = T\, u_G|_\Gamma, \qquad v_L|_\Gamma = T\, v_G|_\Gamma ,

so with :math:`X = P y` (:class:`~skwrinkle.supports.Reduced`) the shell's forces on
:math:`\Gamma` reach the membrane as :math:`T^T r_L`: the coupling does no spurious
work. Global nodes inside the region carry no element and are dropped; the rigid-body
supports of the global model act on whichever model holds their node (the skew one is a
shell node when it lies inside the region). Solved with the stabilised load stepping of
the local model (damping on the shell's dofs only).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
import scipy.sparse as sp
from skfem import Basis, ElementVector

from .. import lines, meshes
from ..membrane import ELEMENTS, INTORDER, MembraneModel
from ..solvers import Stabilisation, System, load_stepping
from ..supports import Reduced, rotation_matrix
from .boundary import transfer_matrix
from .local import LocalModel, LocalOptions, ShellResult, check_global_result, local_model
from .pinned import PinAndCable, PinnedField, pins_and_cables, slightly_taut

__all__ = ["MixedModel", "MixedResult", "mixed_model", "solve_mixed", "region_membrane"]


def region_membrane(base, material, element: str, elements) -> MembraneModel:
    """The membrane of ``material`` on the ``elements`` of the mesh ``base`` only, on the
    whole mesh's dof numbering (the other nodes carry no stiffness)."""
    from ..problems.corner import MEMBRANE_ELEMENT
    name = MEMBRANE_ELEMENT[element]
    basis = Basis(base, ElementVector(ELEMENTS[name]()), intorder=INTORDER[name],
                  elements=np.asarray(elements))
    return MembraneModel(basis, material)


@dataclass(frozen=True)
class _Joined:
    """Two models on consecutive parts of one dof vector, [x_G; x_L]."""

    first: PinnedField
    second: PinnedField

    @property
    def ndofs(self) -> int:
        return self.first.ndofs + self.second.ndofs

    def internal(self, x):
        n = self.first.ndofs
        f1, K1 = self.first.coupled.internal(x[:n])
        f2, K2 = self.second.coupled.internal(x[n:])
        return np.concatenate([f1, f2]), sp.block_diag((K1, K2), format="csr")

    def strain_energy(self, x) -> float:
        n = self.first.ndofs
        return (self.first.coupled.strain_energy(x[:n])
                + self.second.coupled.strain_energy(x[n:]))


@dataclass(frozen=True)
class MixedModel:
    """The mixed model: the local model, the membrane outside the region with its pins
    and cables (``outside``), the transfer T and the reduction X = P y of the parent
    unknowns [x_G; x_L]; ``system`` is in y."""

    local: LocalModel
    outside: PinnedField
    transfer: sp.csr_matrix          # (Gamma chain nodes, global vertices)
    reduction: Reduced
    system: System
    supports: dict                   # name -> reduced dof
    frame: sp.csr_matrix             # the skew support's rotation of the reduced unknowns

    @property
    def offset(self) -> int:
        """Where the local model's dofs start in the parent vector."""
        return self.outside.ndofs

    def split(self, y) -> tuple[np.ndarray, np.ndarray]:
        """The parent vector's two parts: the global one (outside membrane, pins and
        cables; zero at the nodes inside the region) and the local shell's."""
        x = self.reduction.full(y)
        return x[:self.offset], x[self.offset:]

    def state_of(self, global_model, x_global, x_local) -> np.ndarray:
        """The reduced state y of a global model's state ``x_global`` (x-y axes, its own
        dof layout: all four corners) outside the region and a local state ``x_local``
        inside it (e.g. an iterate of the two-way coupling)."""
        n = self.outside.field.ndofs
        blocks, end = {}, n
        for c in global_model.corners:
            blocks[c.corner] = np.arange(end, c.tip[-1] + 1)
            end = c.tip[-1] + 1
        X = np.concatenate([x_global[:n], *[x_global[blocks[c.corner]]
                                            for c in self.outside.corners], x_local])
        return self.frame.T @ X[self.reduction.slots]

    def gamma_displacement(self, y) -> np.ndarray:
        """u, v at the Gamma chain's nodes (2, n), from the membrane's nodes by T."""
        x_global, _ = self.split(y)
        u, v = self.outside.field.basis.nodal_dofs
        return np.array([self.transfer @ x_global[u], self.transfer @ x_global[v]])


def mixed_model(global_result, options: LocalOptions = LocalOptions(),
                local: LocalModel | None = None) -> MixedModel:
    r"""The mixed model of ``options.corner`` on a global result.

    Parameters
    ----------
    global_result : GlobalResult
        The global analysis: its mesh, problem and wrinkle map (which places the region
        and splits :math:`\Gamma` as for the one-way analysis).
    options : LocalOptions
        Density, LBC, transfer, imperfection and region of the local shell.
    local : LocalModel, optional
        The local model to embed (default ``local_model(global_result, options)``).

    Returns
    -------
    MixedModel
        The shell inside the region and the membrane outside on one reduced dof vector
        y, the shell's u, v on :math:`\Gamma` tied to the membrane's by T.
    """
    check_global_result(global_result, "mixed_model")
    local = local_model(global_result, options) if local is None else local
    problem, boundary = global_result.problem, local.boundary
    region, base = boundary.region, global_result.membrane.mesh
    corner = region.corner
    others = [c for c in meshes.CORNERS if c != corner]
    elements = np.setdiff1d(np.arange(base.nelements), region.elements)
    membrane = region_membrane(base, problem.material, problem.element, elements)
    basis = membrane.basis
    touched = np.unique(base.t[:, elements])
    if any(f"cut{c}" in (boundary.mesh.boundaries or {}) for c in others):
        raise ValueError("the local region holds the pin of another corner: the mixed model "
                         "has one local corner")
    pins = [PinAndCable(c, lines.membrane_line_nodes(basis, meshes.boundary_chain(base, f"cut{c}")),
                        meshes.cut_edge_geometry(c, problem.side, problem.cut_edge).outward_normal,
                        problem.load(c)) for c in others]
    outside = pins_and_cables(membrane, pins, problem.pin, problem.cable, problem.cable_length)
    nG, parts = outside.ndofs, local.parts
    n = nG + parts.ndofs
    T = transfer_matrix(boundary, options.transfer if local is None else local.options.transfer,
                        base.nvertices)
    uG, vG = basis.nodal_dofs
    d, gamma = parts.shell.dofs, boundary.chain

    # X = P z: drop the membrane nodes inside the region, tie the shell's Gamma u, v
    dropped = np.concatenate([uG[np.setdiff1d(np.arange(base.nvertices), touched)],
                              vG[np.setdiff1d(np.arange(base.nvertices), touched)]])
    tied = np.concatenate([nG + d.u[gamma], nG + d.v[gamma]])
    slots = np.setdiff1d(np.arange(n), np.concatenate([dropped, tied]))
    column = np.full(n, -1)
    column[slots] = np.arange(slots.size)
    Tc = T.tocoo()
    rows = np.concatenate([slots, nG + d.u[gamma][Tc.row], nG + d.v[gamma][Tc.row]])
    cols = np.concatenate([np.arange(slots.size), column[uG[Tc.col]], column[vG[Tc.col]]])
    vals = np.concatenate([np.ones(slots.size), Tc.data, Tc.data])
    if np.any(cols < 0):
        raise ValueError("the transfer reaches a global node that no element outside the "
                         "region holds")
    P = sp.csr_matrix((vals, (rows, cols)), shape=(n, slots.size))

    # supports of the global model, on the model that holds each node
    centre, on_diagonal = problem.support_vertices(base)

    def dofs_of(vertex):
        if vertex in touched:
            return int(uG[vertex]), int(vG[vertex])
        local_node = np.flatnonzero(boundary.base_nodes == vertex)
        return int(nG + d.u[local_node[0]]), int(nG + d.v[local_node[0]])
    cu, cv = dofs_of(centre)
    du, dv = dofs_of(on_diagonal)
    R = rotation_matrix(slots.size, [column[du]], [column[dv]], np.pi / 4)
    reduction = Reduced(_Joined(outside, parts), (P @ R).tocsr(), slots)
    supports = {"centre_u": int(column[cu]), "centre_v": int(column[cv]),
                "diagonal_across": int(column[dv])}

    w_zero = nG + np.concatenate([d.w[_w_supports(local)], parts.tip_dofs()[2::3]])
    fixed = np.concatenate([list(supports.values()), reduction.index(w_zero)])
    external = reduction.reduce(np.concatenate([outside.external, parts.external]))
    mass = np.concatenate([np.zeros(nG), parts.mass()])[slots]
    gradient = reduction.matrix(sp.block_diag((sp.csr_matrix((nG, nG)), parts.gradient())))
    joined = reduction.parent

    system = System(slots.size, reduction.internal, external, fixed, mass=mass,
                    energy=lambda y: joined.strain_energy(reduction.full(y)), gradient=gradient)
    return MixedModel(local, outside, T, reduction, system, supports, R)


def _w_supports(local: LocalModel) -> np.ndarray:
    """The local vertices whose w the local model holds at zero (its LBC)."""
    d, system = local.shell.dofs, local.system
    return np.flatnonzero(np.isin(d.w, system.fixed))


@dataclass(frozen=True)
class MixedResult:
    """The solved mixed model: the reduced state, the local shell's part as a
    :class:`ShellResult` (w along AA', the summary), the membrane's part."""

    model: MixedModel
    y: np.ndarray
    local: ShellResult
    x_global: np.ndarray             # the global part (outside membrane, pins, cables)
    seconds: float

    @property
    def gamma_displacement(self) -> np.ndarray:
        return self.model.gamma_displacement(self.y)

    @property
    def reactions(self) -> dict:
        """The rigid-body supports' reactions [N] (vanish for self-equilibrated loads)."""
        r = self.model.system.reactions(self.y)
        at = dict(zip(self.model.system.fixed.tolist(), r))
        return {name: float(at[dof]) for name, dof in self.model.supports.items()}

    def summary(self) -> dict:
        """What the mixed model adds to the local shell's summary: its unknowns, the
        supports' reactions, how far Gamma moved from the one-way transfer [um]."""
        shift = np.abs(self.gamma_displacement - self.model.local.gamma_displacement).max()
        return {"kind": "mixed", "dofs": int(self.model.system.ndofs),
                "reactions_N": self.reactions, "gamma_shift_um": float(shift * 1e3),
                "wall_time_s": self.seconds}


def solve_mixed(model: MixedModel, *, stabilisation=None, increment: float = 0.025,
                solver=None, progress=None, checkpoint=None, resume=None, max_iter: int = 25,
                metadata=None, **stepping) -> MixedResult:
    """Stabilised load stepping of the mixed model from the unloaded state with taut
    cables (the local model's settings: increment 0.025, ``Stabilisation()``); the
    checkpoint records the local options and ``coupling = "mixed"``."""
    t0 = time.perf_counter()
    stabilisation = Stabilisation() if stabilisation is None else stabilisation
    x0 = np.concatenate([slightly_taut(model.offset, model.outside.corners),
                         model.local.parts.initial_state()])
    slots = model.reduction.slots
    y0 = x0[slots]
    if metadata is None:
        metadata = {"local": asdict(model.local.options), "coupling": "mixed"}
    path = load_stepping(model.system, None if resume else y0, increment=increment,
                         max_iter=max_iter, stabilisation=stabilisation, progress=progress,
                         solver=solver, checkpoint=checkpoint, resume=resume,
                         metadata=metadata, **stepping)
    x_global, x_local = model.split(path.x)
    parts, line = model.local.parts, model.local.boundary.region.aa_line()
    w_line = parts.shell.deflection_at(x_local[:parts.shell.ndofs], line.points)
    seconds = time.perf_counter() - t0
    local = ShellResult(parts, x_local, path, line, w_line, seconds)
    return MixedResult(model, path.x, local, x_global, seconds)
