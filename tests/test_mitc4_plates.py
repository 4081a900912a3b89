"""The MITC4 shell in its linear limit (VERIFICATION.md §2): the simply supported and the
clamped square under uniform pressure with fitted convergence rates, no shear locking
from a/h = 1e2 to 1e5 on regular and distorted quads (where the fully integrated
bilinear element locks), and the thick plate a/h = 10 against the Reissner-Mindlin
value, so that the shear is really there."""
import numpy as np
import pytest
import scipy.sparse.linalg as spla
from skfem import MeshQuad

from skwrinkle.materials import Elastic
from skwrinkle.shell.mitc4 import mitc4_model

NU = 0.3
SIDES = ("left", "right", "top", "bottom")
SS_W = 0.00406235              # q a^4 / D, Kirchhoff (§2.1)
CLAMPED_W = 0.00126532         # §2.2


def rm_simply_supported(a_over_h):
    """§2.4: Kirchhoff plus the Marcus moment over kappa G h, exact for the hard simply
    supported polygonal plate: 0.00406235 + 0.073671 (h/a)^2 / (5 (1 - nu)) [q a^4 / D]."""
    return SS_W + 0.073671 / a_over_h**2 / (5.0 * (1.0 - NU))


def square(n, distortion=0.0, seed=0):
    """The unit square in n x n quads; interior nodes moved by up to ``distortion`` h."""
    x = np.linspace(0.0, 1.0, n + 1)
    m = MeshQuad.init_tensor(x, x)
    if distortion:
        p = m.p.copy()
        inner = m.interior_nodes()
        p[:, inner] += distortion / n * np.random.default_rng(seed).uniform(-1, 1, (2, inner.size))
        m = MeshQuad(p, m.t)
    return m.with_defaults()


def centre_deflection(mesh, a_over_h, support, shear="mitc"):
    """Centre w of the unit square under q = 1, in units of q a^4 / D."""
    material = Elastic(1.0e4, NU, 1.0 / a_over_h)
    model = mitc4_model(mesh, material, shear=shear)
    fixed, _ = model.constraints({name: support for name in SIDES})
    free = np.setdiff1d(np.arange(model.ndofs), fixed)
    K = model.material_stiffness()
    x = np.zeros(model.ndofs)
    x[free] = spla.spsolve(K[free][:, free].tocsc(), model.pressure(1.0)[free])
    return model.deflection_at(x, [[0.5], [0.5]])[0] * material.bending_stiffness



@pytest.mark.parametrize("support, reference", [("simply_supported", SS_W),
                                                ("clamped", CLAMPED_W)])
def test_thin_square_under_pressure_converges_at_second_order(support, reference):
    ns = (4, 8, 16, 32)
    a_over_h = 1e3
    if support == "simply_supported":
        reference = rm_simply_supported(a_over_h)
    w = np.array([centre_deflection(square(n), a_over_h, support) for n in ns])
    errors = w / reference - 1
    rate = np.polyfit(np.log(ns), np.log(np.abs(errors)), 1)[0]
    print(f"{support}: w D/(q a^4) = {w} (ref {reference:.8f}); errors {errors}; rate {-rate:.3f}")
    assert abs(errors[-1]) < 2e-3
    assert 1.9 < -rate < 2.1


def test_no_shear_locking_from_a_over_h_1e2_to_1e5():
    """Fixed 8 x 8 meshes, regular and distorted: MITC4's normalised deflection does not
    depend on a/h (beyond the shear deflection itself, ~ (h/a)^2); the fully integrated
    element's falls like (a/h)^-2."""
    table = {}
    for distortion in (0.0, 0.3):
        mesh = square(8, distortion)
        for a_over_h in (1e2, 1e3, 1e4, 1e5):
            table[distortion, a_over_h] = [centre_deflection(mesh, a_over_h, "simply_supported", s)
                                           / rm_simply_supported(a_over_h) for s in ("mitc", "full")]
    for key, (mitc, full) in table.items():
        print(f"distortion {key[0]}, a/h = {key[1]:.0e}: w/w_RM MITC4 {mitc:.5f}, full {full:.3e}")
    for distortion in (0.0, 0.3):
        mitc = np.array([table[distortion, r][0] for r in (1e2, 1e3, 1e4, 1e5)])
        full = np.array([table[distortion, r][1] for r in (1e2, 1e3, 1e4, 1e5)])
        assert np.ptp(mitc) < 1e-3                       # no locking
        # and the 8 x 8 value is right (measured: -0.5 % regular, -3.5 % distorted)
        assert abs(mitc[-1] - 1) < (0.01 if distortion == 0 else 0.05)
        assert full[1] < 0.1 and full[-1] < 1e-4         # the full integration locks
        assert 80 < full[2] / full[3] < 120              # like (h/a)^2


def test_thick_plate_has_the_reissner_mindlin_deflection():
    """a/h = 10: w = 0.0042728 q a^4 / D (Kirchhoff 0.00406235: the shear adds 5.2 %),
    approached at second order."""
    ns = (4, 8, 16, 32)
    reference = rm_simply_supported(10.0)
    w = np.array([centre_deflection(square(n), 10.0, "simply_supported") for n in ns])
    errors = w / reference - 1
    rate = np.polyfit(np.log(ns), np.log(np.abs(errors)), 1)[0]
    print(f"a/h = 10: w = {w} (RM {reference:.7f}, Kirchhoff {SS_W}); errors {errors}; rate {-rate:.3f}")
    assert abs(errors[-1]) < 5e-4 and abs(w[-1] / SS_W - 1) > 0.04
    assert 1.8 < -rate < 2.2
