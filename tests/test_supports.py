"""Skew supports by a rotated frame give the same solution as the unrotated problem."""
import numpy as np
import pytest
import scipy.sparse as sp
from skfem import MeshTri

from skwrinkle.materials import Elastic
from skwrinkle.membrane import boundary_dofs, edge_load, membrane_model
from skwrinkle.solvers import System, newton
from skwrinkle.supports import Reduced, in_rotated_frame, rotation_matrix, tie


def test_rotated_frame_reproduces_the_solution_and_skew_reaction():
    """A square pulled at its right edge, held along its left edge (u) and at a corner
    node (v): writing the corner support in a frame rotated by 90 degrees (a = v) gives
    the same solution and the same reaction."""
    m = MeshTri().refined(3).scaled((10.0, 10.0)).with_defaults()
    model = membrane_model(m, Elastic(100.0, 0.3, 1.0), "P1")
    b = model.basis
    f = edge_load(b, "right", [1.0, 0.3])
    node = int(np.argmin(np.sum((m.p - np.array([[10.0], [0.0]]))**2, axis=0)))
    u, v = b.nodal_dofs[:, node]
    left = boundary_dofs(b, "left", ("u",))
    reference = System(model.ndofs, model.internal, f, np.r_[left, v])
    x_ref = newton(reference, np.zeros(model.ndofs), 1.0, rtol=1e-12).x
    # the same support v = 0 written in a frame rotated by 90 degrees: a = v, b = -u
    T = rotation_matrix(model.ndofs, [u], [v], np.pi / 2)
    rotated = in_rotated_frame(System(model.ndofs, model.internal, f, np.r_[left, u]), T)
    y = newton(rotated, np.zeros(model.ndofs), 1.0, rtol=1e-12).x
    assert np.abs(T @ y - x_ref).max() < 1e-10 * np.abs(x_ref).max()
    skew = rotated.reactions(y)[np.searchsorted(rotated.fixed, u)]
    assert skew == pytest.approx(reference.reactions(x_ref)[np.searchsorted(reference.fixed, v)], abs=1e-12)
    assert skew == pytest.approx(-0.3 * 10.0)           # balances the y load


def test_rotation_matrix_is_orthogonal_and_checks_input():
    T = rotation_matrix(6, [0, 2], [1, 3], [0.3, -1.1])
    assert np.allclose((T.T @ T).toarray(), np.eye(6))
    with pytest.raises(ValueError, match="once"):
        rotation_matrix(4, [0], [0], 0.1)


def test_rotated_frame_carries_the_damping_gradient_form():
    """A damping gradient form G becomes T^T G T: the same quadratic form of the motion."""
    T = rotation_matrix(4, [0], [1], 0.7)
    G = sp.csr_matrix(np.array([[2.0, -1, 0, 0], [-1, 2, -1, 0], [0, -1, 2, -1], [0, 0, -1, 1]]))
    system = System(4, lambda x: (x, sp.identity(4, format="csr")), np.ones(4), mass=np.ones(4),
                    gradient=G)
    rotated = in_rotated_frame(system, T)
    y = np.array([0.3, -1.2, 0.5, 2.0])
    x = T @ y
    assert float(y @ (rotated.gradient @ y)) == pytest.approx(float(x @ (G @ x)), rel=1e-14)


def test_tied_and_rotated_frames_are_one_change_of_unknowns():
    """tie and in_rotated_frame go through one x = T y: T^T f, T^T K T, and the reduced
    index of a dof is the unknown in its slot (a tied dof's group's first dof)."""
    rng = np.random.default_rng(0)
    A = sp.random(8, 8, density=0.5, random_state=1) + sp.identity(8)
    K = sp.csr_matrix(A + A.T)
    parent = System(8, lambda x: (K @ x, K), np.zeros(8))
    tied = tie(parent, [[5, 2, 7]])
    T = tied.T.toarray()
    assert tied.ndofs == 6 and T[[2, 5, 7]].argmax(axis=1).tolist() == [tied.index([5])[0]] * 3
    with pytest.raises(ValueError, match="tied to others"):
        tied.index([2])
    R = rotation_matrix(8, [1, 4], [3, 6], [0.4, -1.3])
    for frame, Tm in ((tied, T), (Reduced(parent, R), R.toarray())):
        y = rng.standard_normal(frame.ndofs)
        f, Kr = frame.internal(y)
        assert np.allclose(f, Tm.T @ (K @ (Tm @ y)), rtol=1e-14, atol=1e-14)
        assert np.abs(Kr.toarray() - Tm.T @ K.toarray() @ Tm).max() < 1e-14 * abs(K).max()
    rotated = in_rotated_frame(parent, R)
    y = rng.standard_normal(8)
    assert np.array_equal(rotated.internal(y)[1].toarray(), Reduced(parent, R).internal(y)[1].toarray())
