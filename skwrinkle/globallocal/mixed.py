r"""The mixed global/local model, the exact reference of the two-way coupling
(DESIGN.md §4.5b).

One nonlinear system: the local shell (:func:`~skwrinkle.globallocal.local.local_model`:
its pin, cable, imperfection and LBC) inside the region, the wrinkling membrane of the
global mesh with the global model's other pins and cables outside it (those whose edge the
region does not hold; any description, :mod:`~skwrinkle.globallocal.named`), loaded by the
description's edge and point loads on its part. The parent unknowns are
the two models' dof vectors one after the other, :math:`X = [x_G; x_L]`; the shell's
in-plane dofs on :math:`\Gamma` are not unknowns but follow the membrane's nodes on
:math:`\Gamma` by the one-way transfer (:func:`~skwrinkle.globallocal.boundary.transfer_matrix`),

.. math::  u_L|_\Gamma = T\, u_G|_\Gamma, \qquad v_L|_\Gamma = T\, v_G|_\Gamma ,

so with :math:`X = P y` (:class:`~skwrinkle.supports.Reduced`) the shell's forces on
:math:`\Gamma` reach the membrane as :math:`T^T r_L`: the coupling does no spurious
work. Global nodes inside the region carry no element and are dropped; the supports and
prescribed displacements of the global model act on whichever model holds their node (a
skew one turns a shell node's u, v when it lies inside the region). Solved with the
stabilised load stepping of the local model (damping on the shell's dofs only).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace

import numpy as np
import scipy.sparse as sp
from skfem import Basis

from .. import lines, meshes
from ..membrane import MembraneModel
from ..solvers import Stabilisation, System, load_stepping
from ..supports import Reduced
from .boundary import transfer_matrix
from .local import LocalModel, LocalOptions, ShellResult, check_global_result, local_model
from .pinned import PinAndCable, PinnedField, pins_and_cables, slightly_taut

__all__ = ["MixedModel", "MixedResult", "mixed_model", "solve_mixed", "region_membrane",
           "outside_loads", "region_loads"]


def check_vertex_dofs(global_result) -> None:
    """A ValueError unless the global membrane's dofs are its vertices' u, v (P1, Q1):
    the two-way models tie Gamma to them. (Anything but a global result is left to
    :func:`~skwrinkle.globallocal.local.check_global_result`.)"""
    from ..problems.global_model import GlobalResult
    if not isinstance(global_result, GlobalResult):
        return
    membrane, mesh = global_result.model.membrane, global_result.membrane.mesh
    if membrane.ndofs != 2 * mesh.nvertices:
        raise ValueError(f"element = {global_result.problem.element!r} is not allowed for the "
                         "two-way models: they tie Gamma to the membrane's vertex dofs; use "
                         "'P1' or 'Q1', or coupling = 'one-way'")


def global_pins(global_result, basis, numbers) -> list:
    """The global model's pins ``numbers`` as :class:`PinAndCable` lines on the membrane
    ``basis`` (a part of the global mesh): each along its edge, with the global model's
    cable direction and the pin's tip load."""
    problem, base = global_result.problem, global_result.membrane.mesh
    return [PinAndCable(c.number, lines.membrane_line_nodes(
        basis, meshes.boundary_chain(base, problem.pins[c.number - 1].boundary)), c.direction,
        problem.pins[c.number - 1].load) for c in global_result.model.lines
        if c.number in numbers]


def region_membrane(membrane: MembraneModel, elements) -> MembraneModel:
    """``membrane`` (element, quadrature, material) on its mesh's ``elements`` only, on the
    whole mesh's dof numbering (the other nodes carry no stiffness)."""
    basis = membrane.basis
    return MembraneModel(Basis(basis.mesh, basis.elem, quadrature=(basis.X, basis.W),
                               elements=np.asarray(elements)), membrane.material)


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
        dof layout: all its pins) outside the region and a local state ``x_local``
        inside it (e.g. an iterate of the two-way coupling)."""
        n = self.outside.field.ndofs
        blocks, end = {}, n
        for c in global_model.lines:
            blocks[c.number] = np.arange(end, c.tip[-1] + 1)
            end = c.tip[-1] + 1
        X = np.concatenate([x_global[:n], *[x_global[blocks[c.number]]
                                            for c in self.outside.lines], x_local])
        return self.frame.T @ X[self.reduction.slots]

    def gamma_displacement(self, y) -> np.ndarray:
        """u, v at the Gamma chain's nodes (2, n), from the membrane's nodes by T."""
        x_global, _ = self.split(y)
        u, v = self.outside.field.basis.nodal_dofs
        return np.array([self.transfer @ x_global[u], self.transfer @ x_global[v]])


def mixed_model(global_result, options: LocalOptions = LocalOptions(),
                local: LocalModel | None = None) -> MixedModel:
    r"""The mixed model of a local region on a global result of any membrane.

    Parameters
    ----------
    global_result : GlobalResult
        The global analysis (of a description,
        :func:`~skwrinkle.problems.description_model.solve_description`, or of the paper's
        square): its mesh, problem and wrinkle map (which places the region and splits
        :math:`\Gamma` as for the one-way analysis), its pins and supports.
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
    held = {c.number for c in local.parts.lines}
    check_vertex_dofs(global_result)
    elements = np.setdiff1d(np.arange(base.nelements), region.elements)
    membrane = region_membrane(global_result.model.membrane, elements)
    basis = membrane.basis
    touched = np.unique(base.t[:, elements])
    others = {c.number for c in global_result.model.lines} - held
    outside = pins_and_cables(membrane, global_pins(global_result, basis, others), problem.pin, problem.cable, problem.cable_length)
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
    R, supports, fixed, prescribed = _global_supports(global_result, local, touched, column, nG)
    reduction = Reduced(_Joined(outside, parts), (P @ R).tocsr(), slots)
    outside = replace(outside, external=outside.external + np.concatenate([
        outside_loads(global_result, local), np.zeros(nG - membrane.ndofs)]))

    w_zero = nG + np.concatenate([d.w[_w_supports(local)], parts.tip_dofs()[2::3]])
    w_fixed = reduction.index(w_zero)
    prescribed = np.concatenate([prescribed, np.zeros(w_fixed.size)])
    fixed = np.concatenate([fixed, w_fixed])
    external = reduction.reduce(np.concatenate([outside.external, parts.external]))
    mass = np.concatenate([np.zeros(nG), parts.mass()])[slots]
    gradient = reduction.matrix(sp.block_diag((sp.csr_matrix((nG, nG)), parts.gradient())))
    joined = reduction.parent

    system = System(slots.size, reduction.internal, external, fixed, prescribed, mass=mass,
                    energy=lambda y: joined.strain_energy(reduction.full(y)), gradient=gradient,
                    symmetric=True)
    return MixedModel(local, outside, T, reduction, system, supports, R)


def _parent_dofs(global_result, local, touched, nG: int):
    """The mixed model's parent dof (2, nvertices) of u, v at each global vertex: the
    outside membrane's where an element outside the region holds the vertex, else the
    local shell node at it (-1 where neither)."""
    nvertices = global_result.membrane.mesh.nvertices
    uG, vG = global_result.model.membrane.basis.nodal_dofs
    d, base_nodes = local.shell.dofs, local.boundary.base_nodes
    parent = np.full((2, nvertices), -1, dtype=np.int64)
    parent[0, base_nodes], parent[1, base_nodes] = nG + d.u[:base_nodes.size], \
        nG + d.v[:base_nodes.size]
    parent[0, touched], parent[1, touched] = uG[touched], vG[touched]
    return parent


def _global_supports(global_result, local, touched, column, nG: int):
    """The supports of the global model on the mixed unknowns: its rotation
    (skew supports) and its held and prescribed dofs, each on the model that holds the
    vertex, and the local shell's held u, v off Gamma (edges refined between vertices).
    Returns (rotation, supports by name, fixed, prescribed values at full load)."""
    gm = global_result.model
    parent = _parent_dofs(global_result, local, touched, nG)
    uG, vG = gm.membrane.basis.nodal_dofs
    of_dof = np.full(gm.ndofs, -1, dtype=np.int64)
    of_dof[uG], of_dof[vG] = column[parent[0]], column[parent[1]]
    size = int(column.max()) + 1
    T = gm.T.tocoo()
    turned = np.unique(T.row[T.row != T.col])
    keep = ~np.isin(T.row, turned)
    plain = np.setdiff1d(np.arange(size), of_dof[turned])
    rows = np.concatenate([plain, of_dof[T.row[~keep]]])
    cols = np.concatenate([plain, of_dof[T.col[~keep]]])
    vals = np.concatenate([np.ones(plain.size), T.data[~keep]])
    R = sp.csr_matrix((vals, (rows, cols)), shape=(size, size))
    values = gm.system.prescribed
    fixed = of_dof[gm.system.fixed]
    d, gamma, system = local.shell.dofs, local.boundary.chain, local.system
    shell_values = system.prescribed
    in_plane = np.isin(system.fixed, np.concatenate([d.u, d.v])) & ~np.isin(
        system.fixed, np.concatenate([d.u[gamma], d.v[gamma]]))
    fixed = np.concatenate([fixed, column[nG + system.fixed[in_plane]]])
    values = np.concatenate([values, shell_values[in_plane]])
    if np.any(fixed < 0):
        raise ValueError("a support of the global model holds a node that neither the "
                         "membrane outside the region nor the local shell carries")
    fixed, first = np.unique(fixed, return_index=True)
    supports = {name: int(of_dof[dof]) for name, dof in gm.supports.items()}
    return R, supports, fixed, values[first]


def outside_loads(global_result, local) -> np.ndarray:
    """The global membrane's edge and point loads of a description on the part outside
    the region of ``local`` (membrane dofs): the edge tractions on the facets of the
    elements outside it, the
    point loads at vertices that the local shell does not carry (the shell carries the
    others, :func:`~skwrinkle.globallocal.named.edge_and_point_loads`)."""
    from ..problems.description import EdgeTraction, PointLoad
    from ..problems.description_model import edge_traction_load
    from .named import point_vertex
    problem, basis = global_result.problem, global_result.model.membrane.basis
    base = basis.mesh
    outside = np.ones(base.nelements, dtype=bool)
    outside[np.asarray(local.boundary.region.elements)] = False
    f = np.zeros(global_result.model.membrane.ndofs)
    uG, vG = basis.nodal_dofs
    for load in problem.loads:
        if isinstance(load, EdgeTraction):
            facets = np.asarray(base.boundaries[load.boundary])
            facets = facets[outside[base.f2t[0, facets]]]
            if facets.size:
                f += edge_traction_load(basis, load, facets)
        elif isinstance(load, PointLoad):
            xy = problem.points[load.point]
            if point_vertex(local.boundary.mesh, xy) is None:
                i = meshes.nearest_vertex(base, xy)
                f[[uG[i], vG[i]]] += load.force
    return f


def region_loads(global_result, local) -> np.ndarray:
    """The part of the global membrane's load (membrane dofs, x-y axes) that the local
    model carries: the whole less :func:`outside_loads`."""
    gm = global_result.model
    n = gm.membrane.ndofs
    return (gm.T @ gm.system.external)[:n] - outside_loads(global_result, local)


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
    x0 = np.concatenate([slightly_taut(model.offset, model.outside.lines),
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
