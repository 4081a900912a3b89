r"""The element kernels as compiled loops over elements (numba, the ``fast`` extra): the
same element force vectors and matrices as the numpy kernels, without their temporaries.

:func:`shell_membrane_arrays`: the membrane part of the shell,
:meth:`skwrinkle.shell.kernel.ShellKernel.element_arrays`. Per element and quadrature point: :math:`\nabla u`, :math:`\beta = \beta_0 + \sum_i w_i
\beta_i`, the membrane strain and :math:`N = t\mathbb{C}E_m`, the B rows of every local
function, then :math:`f_e \mathrel{+}= B^TN\,dx`,
:math:`K_e \mathrel{+}= B^T t\mathbb{C} B\,dx` and the geometric part
:math:`\nabla\phi^T S\nabla\phi\,dx` (in-plane, both components) and
:math:`\beta_i^T S \beta_j\,dx` (DKT), each on the upper triangle of the element matrix, which is then mirrored:
exactly symmetric. Used when numba is installed (``available()``);
``SKWRINKLE_FUSED=0`` turns it off. ``tests/test_performance_paths.py`` checks it
against the numpy kernel.

:func:`membrane_arrays`: the wrinkling membrane of the global model,
:meth:`skwrinkle.membrane.MembraneModel.kernel`, from its quadrature-point fields
(:math:`F`, :math:`S`, the tangent :math:`\mathbb{D}`): :math:`f_e = \int t\,FS :
\nabla\phi_i`, :math:`K_e = \int t\,(\delta E_i : \mathbb{D} : \delta E_j
+ \nabla\phi_i S : \nabla\phi_j)`.
"""
from __future__ import annotations

import importlib.util
import os

import numpy as np

__all__ = ["available", "shell_membrane_arrays", "membrane_arrays"]


def available() -> bool:
    """Whether the compiled kernels run here: numba installed and the environment
    variable ``SKWRINKLE_FUSED`` unset, empty or "1" ("0": the numpy kernels)."""
    switch = os.environ.get("SKWRINKLE_FUSED", "1")
    if switch not in ("", "0", "1"):
        raise ValueError(f"SKWRINKLE_FUSED must be 0 (the numpy kernels) or 1 (the compiled "
                         f"ones when numba is installed), got {switch!r}")
    return switch != "0" and importlib.util.find_spec("numba") is not None


_compiled = {}
#: elements per task of the parallel loops (each task has its own temporaries)
ELEMENTS_PER_TASK = 256
#: the loops' parallel range: numba's prange once they are compiled
prange = range


def _kernel(loop):
    """``loop`` compiled, its tasks of :data:`ELEMENTS_PER_TASK` elements spread over
    numba's threads (each element's arrays computed as by a serial loop: the same
    numbers whatever the number of threads)."""
    if loop.__name__ not in _compiled:
        import numba
        globals()["prange"] = numba.prange
        _compiled[loop.__name__] = numba.njit(cache=True, parallel=True)(loop)
    return _compiled[loop.__name__]


def membrane_arrays(G, F, S, D, dx):
    """(fe (nel, nloc), Ke (nel, nloc, nloc)) of the membrane: G the vector basis'
    gradients (nloc, 2, 2, nel, nqp), F and S (2, 2, nel, nqp), D (3, 3, nel, nqp), dx
    the weights times t (nel, nqp)."""
    nloc, nel = G.shape[0], G.shape[3]
    fe, Ke = np.zeros((nel, nloc)), np.zeros((nel, nloc, nloc))
    _kernel(_plane_loop)(*(np.asarray(a, dtype=float) for a in (G, F, S, D, dx)), fe, Ke)
    return fe, Ke


def _plane_loop(G, F, S, D, dx, fe, Ke):
    nloc, nel, nq = G.shape[0], G.shape[3], G.shape[4]
    for task in prange((nel + ELEMENTS_PER_TASK - 1) // ELEMENTS_PER_TASK):
        B = np.empty((nloc, 3))
        DB = np.empty((nloc, 3))
        P = np.empty((nloc, 2, 2))                          # grad(phi_i) S
        for e in range(task * ELEMENTS_PER_TASK, min(nel, (task + 1) * ELEMENTS_PER_TASK)):
            for q in range(nq):
                w = dx[e, q]
                f00, f01, f10, f11 = F[0, 0, e, q], F[0, 1, e, q], F[1, 0, e, q], F[1, 1, e, q]
                s00, s01, s10, s11 = S[0, 0, e, q], S[0, 1, e, q], S[1, 0, e, q], S[1, 1, e, q]
                fs00, fs01 = f00 * s00 + f01 * s10, f00 * s01 + f01 * s11
                fs10, fs11 = f10 * s00 + f11 * s10, f10 * s01 + f11 * s11
                for i in range(nloc):
                    g00, g01, g10, g11 = G[i, 0, 0, e, q], G[i, 0, 1, e, q], G[i, 1, 0, e, q], G[i, 1, 1, e, q]
                    fe[e, i] += w * (g00 * fs00 + g01 * fs01 + g10 * fs10 + g11 * fs11)
                    a00, a01 = f00 * g00 + f10 * g10, f00 * g01 + f10 * g11     # F^T grad(phi_i)
                    a10, a11 = f01 * g00 + f11 * g10, f01 * g01 + f11 * g11
                    B[i, 0], B[i, 1], B[i, 2] = a00, a11, a01 + a10
                    P[i, 0, 0], P[i, 0, 1] = g00 * s00 + g01 * s10, g00 * s01 + g01 * s11
                    P[i, 1, 0], P[i, 1, 1] = g10 * s00 + g11 * s10, g10 * s01 + g11 * s11
                for j in range(nloc):
                    for a in range(3):
                        DB[j, a] = w * (D[a, 0, e, q] * B[j, 0] + D[a, 1, e, q] * B[j, 1]
                                        + D[a, 2, e, q] * B[j, 2])
                for i in range(nloc):
                    for j in range(nloc):
                        Ke[e, i, j] += (B[i, 0] * DB[j, 0] + B[i, 1] * DB[j, 1] + B[i, 2] * DB[j, 2]
                                        + w * (P[i, 0, 0] * G[j, 0, 0, e, q] + P[i, 0, 1] * G[j, 0, 1, e, q]
                                               + P[i, 1, 0] * G[j, 1, 0, e, q]
                                               + P[i, 1, 1] * G[j, 1, 1, e, q]))


def shell_membrane_arrays(x, element_dofs, grad_phi, beta_basis, beta0, dx, tD, force: bool,
                    stiffness: bool, stress):
    """(fe (nel, nloc) or None, Ke (nel, nloc, nloc)) of the state x; ``stress`` as in
    ``element_arrays``: None (that of x), False (no geometric part) or Voigt
    (3, nel, nqp)."""
    ns, nel = grad_phi.shape[0], element_dofs.shape[1]
    nloc = 2 * ns + 9
    fe = np.zeros((nel, nloc))
    Ke = np.zeros((nel, nloc, nloc))
    given = stress is not None and stress is not False
    S = np.ascontiguousarray(stress, dtype=float) if given else np.zeros((3, 1, 1))
    _kernel(_membrane_loop)(np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(element_dofs),
              grad_phi, beta_basis, beta0, dx, np.ascontiguousarray(tD, dtype=float),
              bool(stiffness), stress is not False, given, S, fe, Ke)
    return (fe if force else None), Ke


def _membrane_loop(x, edofs, gp, bv, beta0, dx, tD, stiffness, geometric, given, S_given,
                   fe, Ke):
    ns, nel, nq = gp.shape[0], gp.shape[2], gp.shape[3]
    nm = 2 * ns
    nloc = nm + 9
    for task in prange((nel + ELEMENTS_PER_TASK - 1) // ELEMENTS_PER_TASK):
        B = np.empty((nloc, 3))
        DB = np.empty((nloc, 3))
        um = np.empty((ns, 2))
        wb = np.empty(9)
        for e in range(task * ELEMENTS_PER_TASK, min(nel, (task + 1) * ELEMENTS_PER_TASK)):
            for s in range(ns):
                um[s, 0] = x[edofs[2 * s, e]]
                um[s, 1] = x[edofs[2 * s + 1, e]]
            for i in range(9):
                wb[i] = x[edofs[nm + i, e]]
            for q in range(nq):
                g00 = g01 = g10 = g11 = 0.0                    # g_cj = d u_c / d x_j
                for s in range(ns):
                    g00 += um[s, 0] * gp[s, 0, e, q]
                    g01 += um[s, 0] * gp[s, 1, e, q]
                    g10 += um[s, 1] * gp[s, 0, e, q]
                    g11 += um[s, 1] * gp[s, 1, e, q]
                b00, b01 = beta0[0, e, q], beta0[1, e, q]
                b0, b1 = b00, b01
                for i in range(9):
                    b0 += wb[i] * bv[i, 0, e, q]
                    b1 += wb[i] * bv[i, 1, e, q]
                h00 = g00 * g00 + g10 * g10
                h11 = g01 * g01 + g11 * g11
                h01 = g00 * g01 + g10 * g11
                e0 = g00 + 0.5 * (h00 + b0 * b0 - b00 * b00)
                e1 = g11 + 0.5 * (h11 + b1 * b1 - b01 * b01)
                e2 = g01 + g10 + h01 + b0 * b1 - b00 * b01
                n0 = tD[0, 0] * e0 + tD[0, 1] * e1 + tD[0, 2] * e2
                n1 = tD[1, 0] * e0 + tD[1, 1] * e1 + tD[1, 2] * e2
                n2 = tD[2, 0] * e0 + tD[2, 1] * e1 + tD[2, 2] * e2
                F00, F01, F10, F11 = 1.0 + g00, g01, g10, 1.0 + g11
                for s in range(ns):
                    p0, p1 = gp[s, 0, e, q], gp[s, 1, e, q]
                    B[2 * s, 0] = F00 * p0
                    B[2 * s, 1] = F01 * p1
                    B[2 * s, 2] = F00 * p1 + F01 * p0
                    B[2 * s + 1, 0] = F10 * p0
                    B[2 * s + 1, 1] = F11 * p1
                    B[2 * s + 1, 2] = F10 * p1 + F11 * p0
                for i in range(9):
                    p0, p1 = bv[i, 0, e, q], bv[i, 1, e, q]
                    B[nm + i, 0] = b0 * p0
                    B[nm + i, 1] = b1 * p1
                    B[nm + i, 2] = b0 * p1 + b1 * p0
                w = dx[e, q]
                for i in range(nloc):
                    fe[e, i] += w * (B[i, 0] * n0 + B[i, 1] * n1 + B[i, 2] * n2)
                if stiffness:
                    for j in range(nloc):
                        for v in range(3):
                            DB[j, v] = w * (tD[v, 0] * B[j, 0] + tD[v, 1] * B[j, 1]
                                            + tD[v, 2] * B[j, 2])
                    for i in range(nloc):
                        for j in range(i, nloc):                   # the upper triangle
                            Ke[e, i, j] += B[i, 0] * DB[j, 0] + B[i, 1] * DB[j, 1] + B[i, 2] * DB[j, 2]
                if geometric:
                    if given:
                        sxx, syy, sxy = S_given[0, e, q], S_given[1, e, q], S_given[2, e, q]
                    else:
                        sxx, syy, sxy = n0, n1, n2
                    sxx, syy, sxy = w * sxx, w * syy, w * sxy
                    for s in range(ns):
                        p0, p1 = gp[s, 0, e, q], gp[s, 1, e, q]
                        r0, r1 = sxx * p0 + sxy * p1, sxy * p0 + syy * p1
                        for r in range(s, ns):
                            k = r0 * gp[r, 0, e, q] + r1 * gp[r, 1, e, q]
                            Ke[e, 2 * s, 2 * r] += k                # 2s <= 2r: upper
                            Ke[e, 2 * s + 1, 2 * r + 1] += k
                    for i in range(9):
                        p0, p1 = bv[i, 0, e, q], bv[i, 1, e, q]
                        r0, r1 = sxx * p0 + sxy * p1, sxy * p0 + syy * p1
                        for j in range(i, 9):
                            Ke[e, nm + i, nm + j] += r0 * bv[j, 0, e, q] + r1 * bv[j, 1, e, q]
            for i in range(nloc):                                  # the lower triangle
                for j in range(i):
                    Ke[e, i, j] = Ke[e, j, i]
