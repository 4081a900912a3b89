"""A 2-D field with its pins and cables on one dof vector: the shape of every model of the
procedure (the global membrane, the local and the conventional shell).

For each :class:`PinAndCable` (where the pin runs, where its cable points, the tip load)
:func:`pins_and_cables` appends the pin's rotations and the cable tip's displacements to
the field's unknowns, builds the pin on the field's nodes (:class:`~skwrinkle.lines.Beam2D`
on a membrane, :class:`~skwrinkle.lines.Beam3D` on a shell) and the cable from the pin's
midpoint (:class:`~skwrinkle.lines.Rod`), and returns them as one :class:`PinnedLine` each in a
:class:`PinnedField`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..assembly import Coupled
from ..lines import (CABLE_LENGTH, Beam2D, Beam3D, CircularSection, LineNodes, Rod, cable_points,
                     extra_dofs, midpoint_node, tip_load)


@dataclass(frozen=True)
class PinAndCable:
    """What to hang on a 2-D field: a pin along ``nodes``, a cable from the pin's midpoint
    node along ``direction`` (outward unit vector) and a dead load ``load`` [N] at the
    cable's tip, along the cable. ``number`` is the pin's in its problem (1, 2, ... in the
    order of ``problem.pins``)."""

    number: int
    nodes: LineNodes
    direction: np.ndarray
    load: float


@dataclass(frozen=True)
class PinnedLine:
    """The pin, cable and tip unknowns of the problem's pin ``number`` in the dof vector."""

    number: int
    pin: Beam2D | Beam3D
    cable: Rod
    tip: np.ndarray           # (2,) or (3,) dofs of the cable tip: u, v (, w)
    direction: np.ndarray     # outward unit vector of the cable


@dataclass(frozen=True)
class PinnedField:
    """A 2-D field (membrane or shell) with pins and cables on one dof vector: the
    field's dofs first, then for each pin its rotations and its cable tip."""

    field: object
    lines: tuple              # (PinnedLine, ...)
    coupled: Coupled
    external: np.ndarray      # the tip loads

    @property
    def ndofs(self) -> int:
        return self.coupled.ndofs

    def tip_dofs(self) -> np.ndarray:
        return np.concatenate([c.tip for c in self.lines] or [np.zeros(0, dtype=np.int64)])

    def initial_state(self) -> np.ndarray:
        """Zero, but with the cables slightly taut (:func:`slightly_taut`)."""
        return slightly_taut(self.ndofs, self.lines)


def pins_and_cables(field, pins, pin: CircularSection, cable: CircularSection,
                    cable_length: float = CABLE_LENGTH) -> PinnedField:
    """``field`` (a membrane or shell model: ``ndofs``, ``internal``) with a pin of section
    ``pin`` and a cable of section ``cable`` and length ``cable_length`` [mm] for every
    :class:`PinAndCable` of ``pins``: a 3-D pin and cable where the nodes carry w (a
    shell), in-plane ones otherwise."""
    pins = tuple(pins)
    spatial = bool(pins) and pins[0].nodes.w is not None
    k = 3 if spatial else 2
    n = field.ndofs
    ndofs = n + sum(p.nodes.u.size for p in pins) + k * len(pins)
    hung, offset, f = [], n, np.zeros(ndofs)
    for p in pins:
        nodes = p.nodes
        theta = extra_dofs(offset, nodes.u.size)
        tip = extra_dofs(offset + nodes.u.size, k)
        offset += nodes.u.size + k
        if spatial:
            beam = Beam3D(ndofs, nodes.points, nodes.u, nodes.v, nodes.w, nodes.w_x, nodes.w_y,
                          theta, pin)
        else:
            beam = Beam2D(ndofs, nodes.points, nodes.u, nodes.v, theta, pin)
        mid = midpoint_node(nodes.points)
        ends = [[nodes.u[mid], tip[0]], [nodes.v[mid], tip[1]]]
        if spatial:
            ends.append([nodes.w[mid], tip[2]])
        rod = Rod(ndofs, cable_points(nodes.points[:, mid], p.direction, cable_length), ends,
                  cable)
        f += tip_load(ndofs, tip[:2], p.load * p.direction)
        hung.append(PinnedLine(p.number, beam, rod, tip, p.direction))
    coupled = Coupled(ndofs, (field, *[c.pin for c in hung], *[c.cable for c in hung]))
    return PinnedField(field, tuple(hung), coupled, f)


def slightly_taut(ndofs: int, lines, stretch: float = 1e-3) -> np.ndarray:
    """A state (ndofs,) that is zero but for every cable tip moved ``stretch`` mm outward:
    a cable at zero tension has no stiffness across it."""
    x = np.zeros(ndofs)
    for c in lines:
        x[c.tip[:2]] = stretch * c.direction
    return x


def line_counts(lines) -> dict:
    """Beam and rod elements of the pins and cables of ``lines`` (:class:`PinnedLine`)."""
    return {"beam_elements": int(sum(c.pin.points.shape[1] - 1 for c in lines)),
            "rod_elements": len(lines)}


def outward_normal(points: np.ndarray, inside) -> np.ndarray:
    """Unit normal of a straight chain of points (2, n) pointing away from the point
    ``inside``."""
    chord = points[:, -1] - points[:, 0]
    normal = np.array([chord[1], -chord[0]]) / np.linalg.norm(chord)
    return normal if normal @ (points.mean(axis=1) - inside) > 0 else -normal
