"""What the models refuse, in one table (README, Reliability): problem parameters, the
material law, meshes, the local model and the global analysis; then the warnings and the
defaults of issue 21 that are not refusals."""
import dataclasses
import functools
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest

from refusals import Refusal
from skwrinkle import lines, meshes
from skwrinkle.globallocal import (LocalOptions, boundary_displacements, conventional_model,
                                   local_model, with_gamma_displacements)
from skwrinkle.materials import Elastic, LargeStrainWarning, Wrinkling, elastic_response
from skwrinkle.membrane import membrane_model
from skwrinkle.problems import corner
from skwrinkle.problems import global_model as global_model_module
from skwrinkle.problems.corner import CornerMembrane, global_model, solve_global
from skwrinkle.solvers import NonConvergenceError

#: the quick wrinkling membrane of the global/local tests (16 cells a side, 6.25 mm)
SMALL = CornerMembrane.small_wrinkling()
MATERIAL = SMALL.material
PATCH = 50.0


@functools.lru_cache(maxsize=None)
def small_global(**changes):
    """The global result of SMALL (with ``changes`` to the load stepping), solved once."""
    return solve_global(SMALL, **changes)


@functools.lru_cache(maxsize=None)
def small_local():
    return local_model(small_global(), LocalOptions(density=1, size=PATCH))


def moved_vertex(element: str, shift: float, point=(25.0, 25.0)):
    """SMALL's mesh (quadrilaterals or triangles) with the vertex nearest ``point`` moved
    by ``shift`` mm along x: by more than an element (6.25 mm) it crosses its neighbours."""
    mesh = small_mesh(element)
    vertex = meshes.nearest_vertex(mesh, point)
    p = mesh.p.copy()
    p[0, vertex] += shift
    return type(mesh)(p, mesh.t)


def small_mesh(element: str):
    return CornerMembrane.small_wrinkling(element=element).mesh()


def collapsed_triangle():
    """SMALL's triangle mesh with one vertex moved onto the opposite edge of one of its
    triangles: that triangle has zero area."""
    mesh = small_mesh("tri")
    vertex = meshes.nearest_vertex(mesh, (25.0, 25.0))
    triangle = np.flatnonzero(np.any(mesh.t == vertex, axis=0))[0]
    a, b = (v for v in mesh.t[:, triangle] if v != vertex)
    p = mesh.p.copy()
    p[:, vertex] = 0.5 * (p[:, a] + p[:, b])
    return type(mesh)(p, mesh.t)


def written(name: str, content: bytes) -> Path:
    """A file ``name`` holding ``content`` in a new temporary folder."""
    path = Path(tempfile.mkdtemp(prefix="skwrinkle-refusal-")) / name
    path.write_bytes(content)
    return path


def truncated_msh() -> Path:
    folder = Path(tempfile.mkdtemp(prefix="skwrinkle-refusal-"))
    good = meshes.save_mesh(SMALL.mesh(), folder / "good.msh")
    data = good.read_bytes()
    return written("truncated.msh", data[:len(data) // 2])


def nan_displacement():
    displacement = small_global().membrane.displacement.copy()
    displacement[:, :] = np.nan
    return displacement


REFUSALS = [
    # ------------------------------------------------------------ problem parameters
    Refusal("Problem parameters", "both corner loads zero, CornerMembrane(T1=0, T2=0)",
            lambda: CornerMembrane(T1=0.0, T2=0.0), ValueError,
            r"T1 = T2 = 0 .*both corner loads are zero, there is nothing to solve"),
    Refusal("Problem parameters", "a string thickness, CornerMembrane(thickness='0.01')",
            lambda: CornerMembrane(thickness="0.01"), TypeError,
            r"thickness = '0.01' is not allowed: thickness must be a number, not a str"),
    Refusal("Problem parameters", "a string load, CornerMembrane(T2='30')",
            lambda: CornerMembrane(T2="30"), TypeError, r"T2 = '30' .*must be a number"),
    Refusal("Problem parameters", "a string pin radius, CornerMembrane(pin_radius='0.75')",
            lambda: CornerMembrane(pin_radius="0.75"), TypeError,
            r"pin_radius = '0.75' .*must be a number"),
    Refusal("Problem parameters", "solve_global given something else than a CornerMembrane",
            lambda: solve_global({"thickness": 0.01}), TypeError,
            r"problem must be a CornerMembrane, got dict"),
    # ------------------------------------------------------------ material law
    Refusal("Material law", "a string modulus, Wrinkling('3500', 0.3, 0.01)",
            lambda: Wrinkling("3500", 0.3, 0.01), TypeError,
            r"E = '3500' is not allowed: E must be a number \(Young's modulus in MPa\)"),
    Refusal("Material law", "a bool thickness, Elastic(3500, 0.3, True)",
            lambda: Elastic(3500.0, 0.3, True), TypeError, r"t = True .*must be a number"),
    Refusal("Material law", "a string section radius, CircularSection('0.5', 70.3e3)",
            lambda: lines.CircularSection("0.5", 70.3e3), TypeError,
            r"radius = '0.5' .*must be a number"),
    Refusal("Material law", "a NaN strain in elastic_response",
            lambda: elastic_response(Elastic(3500.0, 0.3, 0.01), [[np.nan], [0.0], [0.0]]),
            FloatingPointError, r"strain contains NaN or inf"),
    Refusal("Material law", "an infinite strain in elastic_response",
            lambda: elastic_response(Elastic(3500.0, 0.3, 0.01), [[0.0], [np.inf], [0.0]]),
            FloatingPointError, r"strain contains NaN or inf"),
    # ------------------------------------------------------------ meshes
    Refusal("Meshes", "an empty .msh file (load_mesh)",
            lambda: meshes.load_mesh(written("empty.msh", b"")), ValueError,
            r"empty\.msh: the file is empty, not a mesh"),
    Refusal("Meshes", "a .msh file that is not a mesh (load_mesh)",
            lambda: meshes.load_mesh(written("words.msh", b"hello\nnot a mesh\n")), ValueError,
            r"words\.msh: not a mesh meshio can read"),
    Refusal("Meshes", "a truncated .msh file (load_mesh)",
            lambda: meshes.load_mesh(truncated_msh()), ValueError,
            r"truncated\.msh: not a mesh meshio can read \(truncated, corrupted"),
    Refusal("Meshes", "a folder in place of a mesh file (load_mesh)",
            lambda: meshes.load_mesh(tempfile.mkdtemp(suffix=".msh")), ValueError,
            r"is a directory, not a mesh file"),
    Refusal("Meshes", "a tangled quadrilateral mesh (a vertex moved across its neighbours)",
            lambda: membrane_model(moved_vertex("quad", 9.375), MATERIAL, "Q1"), ValueError,
            r"the mesh has 2 inverted or folded element\(s\) .*elements 59 at \(30.47, 21.88\)"),
    Refusal("Meshes", "a tangled mesh in the global model (global_model, solve_global)",
            lambda: global_model(SMALL, moved_vertex("quad", 9.375)), ValueError,
            r"the mesh has 2 inverted or folded element\(s\)"),
    Refusal("Meshes", "a tangled triangle mesh",
            lambda: membrane_model(moved_vertex("tri", 9.375), MATERIAL, "P1"), ValueError,
            r"the mesh has 6 inverted or folded element\(s\) .*: untangle the mesh"),
    Refusal("Meshes", "a triangle of zero area",
            lambda: membrane_model(collapsed_triangle(), MATERIAL, "P1"), ValueError,
            r"the mesh has 1 element\(s\) of zero area \(elements 87 at \(21.88, 21.88\)\)"),
    # ------------------------------------------------------------ local model
    Refusal("Local model", "no imperfection, LocalOptions(imperfection=0)",
            lambda: LocalOptions(imperfection=0.0), ValueError,
            r"imperfection = 0 is not allowed: a perfect flat membrane has no path into the "
            r"wrinkled branch, the amplitude must be > 0 \(typical: 1e-4, the paper's 0.01 % "),
    Refusal("Local model", "a huge imperfection, LocalOptions(imperfection=10)",
            lambda: LocalOptions(imperfection=10.0), ValueError,
            r"imperfection = 10.0 is not allowed: an amplitude over 1 times the thickness "
            r"is an initial shape"),
    Refusal("Local model", "a string imperfection, LocalOptions(imperfection='1e-4')",
            lambda: LocalOptions(imperfection="1e-4"), TypeError,
            r"imperfection = '1e-4' .*must be a number"),
    Refusal("Local model", "a float seed, LocalOptions(seed=1.5)",
            lambda: LocalOptions(seed=1.5), TypeError,
            r"seed = 1.5 is not allowed: a seed is an integer >= 0, not a float"),
    Refusal("Local model", "a negative seed, LocalOptions(seed=-1)",
            lambda: LocalOptions(seed=-1), ValueError, r"seed = -1 is not allowed"),
    Refusal("Local model", "a negative patch side, LocalOptions(size=-5)",
            lambda: LocalOptions(size=-5.0), ValueError,
            r"size = -5.0 is not allowed: the patch side -5 mm is outside"),
    Refusal("Local model", "a string margin, LocalOptions(margin='10')",
            lambda: LocalOptions(margin="10"), TypeError, r"margin = '10' .*must be a number"),
    Refusal("Local model", "no imperfection in the conventional model",
            lambda: conventional_model(SMALL, 1, imperfection=0.0), ValueError,
            r"imperfection = 0 is not allowed"),
    Refusal("Local model", "a float seed in the conventional model",
            lambda: conventional_model(SMALL, 1, seed=2.0), TypeError,
            r"seed = 2.0 is not allowed"),
    Refusal("Local model", "local_model given the problem, not its global result",
            lambda: local_model(SMALL, LocalOptions()), TypeError,
            r"local_model needs a GlobalResult .*got CornerMembrane: solve it first"),
    Refusal("Local model", "local_model given a string for the options",
            lambda: local_model(small_global(), "LBC1"), TypeError,
            r"options must be a LocalOptions .*got str"),
    Refusal("Local model", "a half-loaded global result, solve_global(..., target=0.5)",
            lambda: local_model(small_global(target=0.5), LocalOptions(density=1, size=PATCH)),
            ValueError, r"the global result is at load factor 0.5, not 1: the local model's "
            r"pin carries the full load"),
    Refusal("Local model", "NaN displacements on Gamma, with_gamma_displacements",
            lambda: with_gamma_displacements(
                small_local(), np.full(small_local().gamma_displacement.shape, np.nan)),
            ValueError, r"uv holds \d+ NaN or inf value\(s\)"),
    Refusal("Local model", "a NaN global displacement transferred to Gamma",
            lambda: boundary_displacements(small_local().boundary, nan_displacement()),
            ValueError, r"the global displacement is NaN or inf at \d+ of the \d+ global nodes"),
    # ------------------------------------------------------------ global analysis
    Refusal("Global analysis", "a global solve that cannot converge (t = 1e-12 mm)",
            lambda: solve_global(CornerMembrane.small_wrinkling(thickness=1e-12)),
            NonConvergenceError, r"^load stepping stopped .*; likely at fault: the loads are "
            r"too large for the membrane: thickness = 1e-12 mm, E = 3500 MPa, T1 = 27 N, "
            r"T2 = 36 N give a nominal strain"),
    Refusal("Global analysis", "a global solve with one corner load zero (T1 = 0, GM1)",
            lambda: solve_global(CornerMembrane(T1=0.0)),
            NonConvergenceError, r"^load stepping stopped .*singular.*; likely at fault: T1 = 0: "
            r"corners 2 and 4 are unloaded, and an unloaded cable has no stiffness across it"),
    Refusal("Global analysis", "a global solve with t = 1e-12 mm and T1 = 0 (GM1)",
            lambda: solve_global(CornerMembrane(thickness=1e-12, T1=0.0)),
            NonConvergenceError, r"likely at fault: T1 = 0: corners 2 and 4 are unloaded, .*; "
            r"the loads are too large for the membrane: thickness = 1e-12 mm"),
]


@pytest.mark.parametrize("refusal", REFUSALS, ids=[r.what for r in REFUSALS])
def test_refused(refusal):
    with pytest.raises(refusal.error, match=refusal.match) as info:
        refusal.call()
    assert "\n" not in str(info.value)                   # one line


# -------------------------------------------------------------------- not refusals

def test_sound_meshes_pass_the_geometry_check():
    """The project's meshes, triangulated and refined, have no collapsed or folded
    element (the triangles' node order is arbitrary: scikit-fem sorts it)."""
    for problem in (SMALL, CornerMembrane(), CornerMembrane(element="tri"),
                    CornerMembrane.small()):
        mesh = problem.mesh()
        for variant in (mesh, meshes.subdivided(mesh, 2)):
            meshes.check_element_geometry(variant)
            assert meshes.folded_elements(variant).size == 0
    meshes.check_element_geometry(meshes.triangulated(SMALL.mesh()))


def test_a_small_shift_of_a_vertex_is_no_tangle():
    """Half an element: distorted, not folded."""
    meshes.check_element_geometry(moved_vertex("quad", 3.0))
    meshes.check_element_geometry(moved_vertex("tri", 3.0))


def test_absurd_loads_warn_naming_the_largest_strain():
    """Both global analyses warn alike, at the line that called them; the square's
    message names its loads."""
    from skwrinkle.problems.corner_description import corner_description
    from skwrinkle.problems.description_model import solve_description
    absurd = CornerMembrane.small_wrinkling(T1=2.7e4, T2=3.6e4)
    with pytest.warns(LargeStrainWarning, match=r"strains [0-9.]+ % of the membrane beyond "
                      r"0.1, by up to [0-9.]+ \(at x = .* mm\): the material law is small-strain"
                      r".*\(T1 = 27000 N, T2 = 36000 N on t = 0.02 mm: loads too large\?\)") as seen:
        result = solve_global(absurd)
    strain, _ = result.membrane.largest_strain()
    assert strain > 0.1 and result.membrane.area_strained_beyond(0.1) > 0.01
    with pytest.warns(LargeStrainWarning, match=r"the material law is small-strain, these "
                      r"numbers are outside its range \(loads too large\?\)") as described:
        solve_description(corner_description(absurd))
    assert [w.filename for w in seen] == [w.filename for w in described] == [__file__]


def test_ordinary_loads_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error", LargeStrainWarning)
        result = small_global()
    assert result.membrane.largest_strain()[0] < 0.1


def with_strain(result, strain):
    membrane = dataclasses.replace(result.membrane, strain=strain)
    return dataclasses.replace(result, membrane=membrane)


def test_a_local_strain_peak_does_not_warn_a_strained_percent_does():
    """Peaks at the pins' ends exceed 10 % on fine meshes of the paper's membrane (0.11
    on GM3, over 1e-5 of the area): only more than 1 % of the area strained so warns."""
    result = small_global()
    strain = result.membrane.strain.copy()
    strain[0, 0, :] = 0.5                                   # one element of 252
    with warnings.catch_warnings():
        warnings.simplefilter("error", LargeStrainWarning)
        corner.warn_large_strain(with_strain(result, strain))
    strain[0, :8, :] = 0.5                                  # 8 elements: over 1 %
    with pytest.warns(LargeStrainWarning, match=r"strains [0-9.]+ % of the membrane beyond 0.1, "
                      r"by up to 0.5"):
        corner.warn_large_strain(with_strain(result, strain))


def test_the_non_convergence_error_keeps_the_last_converged_state():
    with pytest.raises(NonConvergenceError) as info:
        solve_global(CornerMembrane.small_wrinkling(thickness=1e-12))
    error = info.value
    assert error.load_factor == 0.0 and error.table
    assert error.x.shape == (global_model(SMALL).ndofs,) and np.all(np.isfinite(error.x))


def test_solve_global_defaults_to_the_clis_30_newton_iterations(monkeypatch):
    """20 failed where 30 converges (t = 100 mm on GM1): one default, the CLI's."""
    seen = {}

    class Seen(Exception):
        pass

    def spy(system, x0, **options):
        seen.update(options)
        raise Seen

    monkeypatch.setattr(global_model_module, "load_stepping", spy)
    with pytest.raises(Seen):
        solve_global(SMALL)
    assert seen["max_iter"] == 30
    with pytest.raises(Seen):
        solve_global(SMALL, max_iter=12)
    assert seen["max_iter"] == 12


def test_a_local_model_from_the_fully_loaded_global_result_is_built():
    model = small_local()
    assert model.gamma_displacement.shape[0] == 2 and np.all(np.isfinite(model.gamma_displacement))
