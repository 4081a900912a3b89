"""MITC4 through the whole pipeline, on the small corner-loaded membrane: the local model
in quadrilaterals with its pin and cable coupled through the rotations, checkpoint and
resume, the conventional model, the VTU output, and the command's ``--shell`` switch."""
import json

import meshio
import numpy as np
import pytest
from skfem import MeshQuad1

import skwrinkle.cli as cli
from skwrinkle.cli import main
from skwrinkle.globallocal import (LocalOptions, conventional_model, local_model, solve_local)
from skwrinkle.io import write_shell_vtu
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.shell import MITC4Model
from skwrinkle.solvers import read_checkpoint

SMALL = CornerMembrane.small_wrinkling()
PATCH = 50.0


class Interrupt(Exception):
    pass


@pytest.fixture(scope="module")
def global_small():
    return solve_global(SMALL, max_iter=30)


@pytest.fixture(scope="module")
def lm1(global_small):
    dkt = local_model(global_small, LocalOptions(density=1, size=PATCH))
    mitc4 = local_model(global_small, LocalOptions(density=1, size=PATCH, shell="mitc4"))
    return dkt, mitc4, solve_local(mitc4, solver="scipy")


def test_the_local_model_is_the_quad_mesh_with_the_same_nodes_and_pins(lm1):
    dkt, mitc4, _ = lm1
    assert isinstance(mitc4.shell, MITC4Model) and isinstance(mitc4.shell.mesh, MeshQuad1)
    cd, cm = dkt.parts.counts(), mitc4.parts.counts()
    assert cm["shell_elements"] * 2 == cd["shell_elements"]          # a quad: two triangles
    assert cm["nodes"] == cd["nodes"] and cm["dofs"] == cd["dofs"]
    assert cm["beam_elements"] == cd["beam_elements"] and cm["rod_elements"] == cd["rod_elements"]
    np.testing.assert_array_equal(mitc4.shell.mesh.p, dkt.shell.mesh.p)
    np.testing.assert_array_equal(mitc4.system.fixed, dkt.system.fixed)
    np.testing.assert_allclose(mitc4.system.prescribed, dkt.system.prescribed)


def test_the_pin_twists_with_the_shell_rotations(lm1):
    """The pin's torsion and out-of-plane bending act on the MITC4 rotations (the slots
    of the DKT slopes): rotating the pin's last node about the pin's axis by phi loads
    it with the torsional moment GJ phi / L of the last element, on the rotation dofs
    of that shell node."""
    _, mitc4, _ = lm1
    parts, d = mitc4.parts, mitc4.shell.dofs
    pin = parts.lines[0].pin
    assert np.all(np.isin(pin.w_x, d.w_x)) and np.all(np.isin(pin.w_y, d.w_y))
    chord = pin.points[:, -1] - pin.points[:, -2]
    L = np.linalg.norm(chord)
    normal = np.array([-chord[1], chord[0]]) / L
    phi = 1e-4
    x = np.zeros(parts.ndofs)
    x[pin.w_x[-1]], x[pin.w_y[-1]] = phi * normal
    f_pin, _ = pin.internal(x)
    moment = f_pin[[pin.w_x[-1], pin.w_y[-1]]] @ normal
    assert moment == pytest.approx(pin.section.GJ * phi / L, rel=1e-9)
    f_all, _ = parts.coupled.internal(x)
    f_shell, _ = mitc4.shell.internal(x[:mitc4.shell.ndofs])
    rotations = np.concatenate([pin.w_x, pin.w_y])
    np.testing.assert_allclose(f_all[rotations], f_pin[rotations] + f_shell[rotations],
                               rtol=1e-12, atol=1e-14 * np.abs(f_pin).max())


def test_the_local_mitc4_shell_wrinkles_and_resumes_bit_identically(global_small, lm1, tmp_path):
    _, model, full = lm1
    summary = full.summary(edge_band=5.0)
    assert full.path.stable and summary["max_wrinkle_height_um"] > SMALL.thickness * 1e3   # 37 um, t = 20 um
    accepted = []

    def stop(row):
        accepted.append(bool(row.accepted))
        if sum(accepted) > 12:
            raise Interrupt
    target = tmp_path / "local.npz"
    with pytest.raises(Interrupt):
        solve_local(model, solver="scipy", checkpoint=target, progress=stop)
    assert read_checkpoint(target)[0]["metadata"]["local"]["shell"] == "mitc4"
    resumed = solve_local(model, solver="scipy", checkpoint=target, resume=target)
    assert np.array_equal(resumed.x, full.x)
    dkt = local_model(global_small, LocalOptions(density=1, size=PATCH))
    with pytest.raises(ValueError, match="shell = 'mitc4'; this run has local.shell = 'dkt'"):
        solve_local(dkt, solver="scipy", resume=target)


def test_vtu_of_a_mitc4_state_has_quads_and_shear_forces(lm1, tmp_path):
    _, model, result = lm1
    path = write_shell_vtu(tmp_path / "shell.vtu", result.shell, result.x)
    vtu = meshio.read(path)
    assert vtu.cells[0].type == "quad" and len(vtu.cells[0].data) == model.shell.mesh.nelements
    for name in ("w", "w0", "N_xx", "M_xy", "Q_x", "Q_y"):
        assert vtu.point_data[name].shape == (len(vtu.points),)
    np.testing.assert_array_equal(vtu.point_data["w"], result.w)


def test_the_conventional_model_in_quadrilaterals():
    dkt, mitc4 = conventional_model(SMALL, 1), conventional_model(SMALL, 1, shell="mitc4")
    assert isinstance(mitc4.parts.shell, MITC4Model) and mitc4.shell == "mitc4"
    assert 2 * mitc4.parts.counts()["shell_elements"] == dkt.parts.counts()["shell_elements"]
    assert mitc4.parts.ndofs == dkt.parts.ndofs
    np.testing.assert_array_equal(mitc4.system.fixed, dkt.system.fixed)


def test_the_command_selects_the_shell(tmp_path, monkeypatch):
    monkeypatch.setattr(cli, "_problem",
                        lambda args, density=1: CornerMembrane.small_wrinkling(density=density))
    out = tmp_path / "local"
    assert main(["local", "--out", str(out), "--density", "1", "--size", "50", "--quiet",
                 "--solver", "scipy", "--shell", "mitc4"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["local_options"]["shell"] == "mitc4"
    assert meshio.read(out / "local_shell.vtu").cells[0].type == "quad"
    with pytest.raises(SystemExit):
        main(["local", "--out", str(tmp_path / "x"), "--shell", "mitc9"])
    with pytest.raises(SystemExit) as error:
        main(["local", "--out", str(tmp_path / "y"), "--shell", "mitc4", "--element", "tri"])
    assert error.value.code == 2 and not (tmp_path / "y").exists()


def test_a_study_case_of_the_mitc4_shell_has_its_own_key():
    from skwrinkle.studies import Case, mesh_convergence
    default = Case()
    assert Case(options=LocalOptions(shell="dkt")).key() == default.key()
    mitc4 = Case(options=LocalOptions(shell="mitc4"))
    assert mitc4.key() != default.key()
    cases = mesh_convergence(SMALL, [1, 2], LocalOptions(shell="mitc4"))
    assert [c.options.shell for c in cases] == ["mitc4", "mitc4"]
    assert len({c.key() for c in cases}) == 2


def test_a_quad_mesh_is_drawn_over_all_of_each_quad():
    from skfem import Basis, ElementQuad1, Functional

    from skwrinkle.plotting import triangles_of

    regular = MeshQuad1.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 2, 3))
    mesh = MeshQuad1(regular.p + 0.05 * np.sin(3 * regular.p[::-1]), regular.t)
    t = triangles_of(mesh.t)
    a, b, c = (mesh.p[:, t[k]] for k in range(3))
    area = 0.5 * np.abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
    assert t.shape == (3, 2 * mesh.nelements)
    quad_area = Functional(lambda w: 1.0 + 0.0 * w.x[0]).assemble(Basis(mesh, ElementQuad1()))
    assert area.sum() == pytest.approx(quad_area, rel=1e-12)


def test_case_keys_of_dkt_options_are_those_written_before_the_shell_switch():
    """Case keys of the DKT default leave `shell` out, so the cache entries written before
    the switch still match; a MITC4 record names it."""
    assert "shell" not in LocalOptions(density=3).as_record()
    assert LocalOptions(density=3, shell="mitc4").as_record()["shell"] == "mitc4"
