"""Bad descriptions of a membrane problem: one clear error each, naming the field and
what is allowed, before any solve. The rows regenerate the README's table of refusals."""
import tempfile
import textwrap
from pathlib import Path

import numpy as np
import pytest
from refusals import Refusal
from skfem import MeshTri

from skwrinkle.casefile import CaseFileError, parse_variations, read_case, varied
from skwrinkle.meshes.gmsh import read_gmsh, write_gmsh
from skwrinkle.problems.description import (EdgeDisplacement, EdgeTraction, FreeFloating,
                                            MembraneProblem, Pin, PointLoad, SkewSupport,
                                            Support, rigid_rotation)
from skwrinkle.problems.description_model import described_model
from skwrinkle.problems.sheared_rectangle import ShearedRectangle, wrinkle_estimates
from skwrinkle.problems.twisted_hub import TwistedHub

CATEGORY = "Membrane problems by description"
CASES = "Case files and Gmsh meshes"
MESH = MeshTri.init_tensor(np.linspace(0, 2, 9), np.linspace(0, 1, 5)).with_defaults()
PULL = (EdgeTraction("right", normal=0.1),)
HELD = (Support("left"),)


def problem(**changes):
    return lambda: MembraneProblem(**{"mesh": MESH, "loads": PULL, "supports": HELD, **changes})


def case(text: str):
    """read_case of ``text`` written with a Gmsh mesh strip.msh beside it."""
    def call():
        with tempfile.TemporaryDirectory(prefix="skwrinkle-case-") as name:
            folder = Path(name)
            write_gmsh(MESH, folder / "strip.msh", points={"origin": (0.0, 0.0)})
            (folder / "case.toml").write_text(textwrap.dedent(text))
            return read_case(folder / "case.toml")
    return call


CORNER = '[problem]\nbuiltin = "corner"\n'
STRIP = '[problem]\nmesh = "strip.msh"\n[[problem.loads]]\ntype = "traction"\n' \
        'boundary = "right"\nnormal = 0.1\n[[problem.supports]]\ntype = "fixed"\nwhere = "left"\n'


def gmsh_file(mesh, boundaries=(), points=()):
    """read_gmsh of ``mesh`` written without named points, requiring the names given."""
    def call():
        with tempfile.TemporaryDirectory(prefix="skwrinkle-msh-") as name:
            write_gmsh(mesh, Path(name) / "m.msh")
            return read_gmsh(Path(name) / "m.msh", boundaries, points)
    return call


def model(**changes):
    return lambda: described_model(problem(**changes)())


REFUSALS = [
    Refusal(CATEGORY, "a mesh that is not a scikit-fem triangle or quad mesh",
            problem(mesh=np.zeros((2, 3))), TypeError,
            r"mesh must be a skfem MeshTri1 or MeshQuad1 with named boundaries, got ndarray"),
    Refusal(CATEGORY, "element Q1 on a triangle mesh", problem(element="Q1"), ValueError,
            r"element = 'Q1' is not allowed on a MeshTri1: choose one of \('P1', 'P2'\)"),
    Refusal(CATEGORY, "a negative Young's modulus", problem(E=-1.0), ValueError,
            r"E = -1.0 is not allowed: E must lie in \(0.0, inf\)"),
    Refusal(CATEGORY, "a penalty outside (0, 1)", problem(penalty=2.0), ValueError,
            r"P = 2.0 is not allowed"),
    Refusal(CATEGORY, "a thickness given as a string", problem(thickness="0.01"), TypeError,
            r"t = '0.01' is not allowed: t must be a number"),
    Refusal(CATEGORY, "a cable length of zero", problem(cable_length=0.0), ValueError,
            r"cable_length = 0.0 is not allowed: a length in mm, > 0"),
    Refusal(CATEGORY, "nothing loads the membrane", problem(loads=()), ValueError,
            r"loads and pins are both empty: the membrane carries nothing"),
    Refusal(CATEGORY, "a support in the loads", problem(loads=(Support("left"),)), TypeError,
            r"loads holds a Support: allowed are EdgeTraction, EdgeDisplacement, PointLoad"),
    Refusal(CATEGORY, "loads given as one load, not a tuple", problem(loads=PULL[0]), TypeError,
            r"loads must be a tuple of EdgeTraction, EdgeDisplacement, PointLoad"),
    # names
    Refusal(CATEGORY, "an edge load on a boundary the mesh does not have",
            problem(loads=(EdgeTraction("east", normal=1.0),)), ValueError,
            r"EdgeTraction.boundary = 'east' is not a named boundary of the mesh: it has "
            r"\['bottom', 'left', 'right', 'top'\]"),
    Refusal(CATEGORY, "a boundary whose tag selects no facets",
            problem(mesh=MESH.with_boundaries({"rim": lambda x: x[0] > 5.0}),
                    loads=(EdgeTraction("rim", normal=1.0),)), ValueError,
            r"EdgeTraction.boundary = 'rim': the boundary has no facets"),
    Refusal(CATEGORY, "a point load at a point that is not named",
            problem(loads=(PointLoad("tip", (1.0, 0.0)),)), ValueError,
            r"PointLoad.point = 'tip' is not a named point: points has \[\]"),
    Refusal(CATEGORY, "a named point that is not a mesh vertex",
            problem(points={"tip": (0.1, 0.1)}), ValueError,
            r"points\['tip'\] = \(0.1, 0.1\) is not a node of the mesh \(the nearest is "
            r"0.141 mm away\): a named point must be a mesh vertex"),
    Refusal(CATEGORY, "a name that is both a boundary and a point",
            problem(points={"left": (0.0, 0.0)}), ValueError,
            r"names \['left'\] are both boundaries and points"),
    Refusal(CATEGORY, "a support on an unknown boundary or point",
            problem(supports=(Support("west"),)), ValueError,
            r"Support.where = 'west' is not a named boundary of the mesh"),
    # loads
    Refusal(CATEGORY, "an edge traction that is zero",
            lambda: EdgeTraction("right"), ValueError,
            r"EdgeTraction on 'right' is zero: give traction, normal or tangential \(N/mm\)"),
    Refusal(CATEGORY, "an edge traction of three components",
            lambda: EdgeTraction("right", traction=(1.0, 0.0, 0.0)), ValueError,
            r"EdgeTraction.traction = \(1.0, 0.0, 0.0\) is not allowed: two numbers"),
    Refusal(CATEGORY, "a NaN normal traction",
            lambda: EdgeTraction("right", normal=np.nan), ValueError,
            r"EdgeTraction.normal = nan is not allowed: a finite number \(N/mm\)"),
    Refusal(CATEGORY, "a prescribed displacement that prescribes nothing",
            lambda: EdgeDisplacement("right"), ValueError,
            r"EdgeDisplacement on 'right' prescribes nothing: give u, v or both"),
    Refusal(CATEGORY, "a prescribed displacement given as a string",
            lambda: EdgeDisplacement("right", u="0.1"), TypeError,
            r"EdgeDisplacement.u = '0.1' is not allowed: EdgeDisplacement.u must be a number"),
    Refusal(CATEGORY, "a prescribed displacement function of the wrong shape",
            model(loads=(EdgeDisplacement("right", u=lambda x: np.zeros(3)),)), ValueError,
            r"EdgeDisplacement.u on 'right' returned shape \(3,\): one value per node \(5,\)"),
    Refusal(CATEGORY, "a point force of three components",
            lambda: PointLoad("tip", (1.0, 0.0, 0.0)), ValueError,
            r"PointLoad.force = \(1.0, 0.0, 0.0\) is not allowed: two numbers \(F_x, F_y\) in N"),
    Refusal(CATEGORY, "a negative pin load", lambda: Pin("right", -1.0), ValueError,
            r"Pin.load = -1.0 on 'right' is not allowed: the tip load pulls along the cable, >= 0 N"),
    Refusal(CATEGORY, "a pin with a zero cable direction",
            lambda: Pin("right", 1.0, (0.0, 0.0)), ValueError,
            r"Pin.direction on 'right' is zero"),
    Refusal(CATEGORY, "a pin on an edge with no node at its middle",
            problem(mesh=MeshTri.init_tensor(np.linspace(0, 2, 9),
                                             np.linspace(0, 1, 4)).with_defaults(),
                    pins=(Pin("right", 1.0),)), ValueError,
            r"no node of the chain lies at its midpoint .* use an even number of segments"),
    Refusal(CATEGORY, "pin number 3 of a problem with one pin",
            lambda: problem(pins=(Pin("right", 1.0),))().load(3), ValueError,
            r"pin = 3 is not allowed: the pins are numbered 1 to 1"),
    Refusal(CATEGORY, "a rigid rotation by a NaN angle", lambda: rigid_rotation(np.nan),
            ValueError, r"angle = nan is not allowed: a finite number \(radians\)"),
    # supports
    Refusal(CATEGORY, "a support of the deflection w",
            lambda: Support("left", ("u", "w")), ValueError,
            r"Support.components = \('u', 'w'\) on 'left' is not allowed: choose 'u', 'v' or both"),
    Refusal(CATEGORY, "a skew support free along a zero direction",
            lambda: SkewSupport("c", (0.0, 0.0)), ValueError,
            r"SkewSupport.direction at 'c' is zero"),
    Refusal(CATEGORY, "the free-floating supports at one point twice",
            lambda: FreeFloating("c", "c"), ValueError,
            r"FreeFloating needs two different points, got 'c' twice"),
    Refusal(CATEGORY, "no support at all", model(supports=()), ValueError,
            r"supports: nothing holds the membrane .* it can move rigidly"),
    Refusal(CATEGORY, "supports that leave a rigid rotation free (one point held)",
            model(supports=(Support("o"),), points={"o": (0.0, 0.0)}), ValueError,
            r"supports: the membrane can still move rigidly \(a rotation about \(0, 0\) is not held; "
            r"the supports and prescribed displacements hold 2 of the 3 rigid-body motions\)"),
    Refusal(CATEGORY, "supports that leave a translation free (an edge held in u only)",
            model(supports=(Support("left", "u"),)), ValueError,
            r"supports: the membrane can still move rigidly \(a translation along \(0, 1\) is "
            r"not held"),
    Refusal(CATEGORY, "an edge both held and prescribed",
            model(loads=(EdgeDisplacement("left", u=0.01),)), ValueError,
            r"left_u: this component is held or prescribed twice"),
    Refusal(CATEGORY, "two edges prescribing different values where they meet",
            model(loads=(EdgeDisplacement("bottom", u=0.01),)), ValueError,
            r"bottom_u and left_u prescribe different values \(0.01 and 0 mm\) at the node"),
    Refusal(CATEGORY, "a skew support on an edge whose displacement is prescribed",
            model(supports=(SkewSupport("o", (1.0, 1.0)), Support("right")),
                  loads=(EdgeDisplacement("left", u=0.01),), points={"o": (0.0, 0.0)}),
            ValueError, r"left_u: a skew-supported point lies on it"),
]


REFUSALS += [
    Refusal(CATEGORY, "a twisted hub whose hub is larger than its rim",
            lambda: TwistedHub(R_in=6.0), ValueError,
            r"R_in = 6.0, R_out = 5.0 are not allowed: 0 < R_in < R_out \(mm\)"),
    Refusal(CATEGORY, "a twisted hub without torque", lambda: TwistedHub(torque=0.0), ValueError,
            r"N_out = 0.01, torque = 0.0 are not allowed: both > 0"),
    Refusal(CATEGORY, "a twisted hub with one ring", lambda: TwistedHub(radial_divisions=1),
            ValueError, r"radial_divisions = 1 is not allowed: an integer >= 2"),
    Refusal(CATEGORY, "a torque beyond any tension field of the rim's tension",
            lambda: TwistedHub(torque=2 * np.pi * 0.06).tension_field(), ValueError,
            r"torque = 0.376991 N mm is not allowed: above the largest torque whose tension "
            r"field keeps N_r\(R_in\) > 0"),
    Refusal(CATEGORY, "a sheared panel with a negative pre-stretch",
            lambda: ShearedRectangle(prestretch=-0.1), ValueError,
            r"prestretch = -0.1 is not allowed: >= 0 mm"),
    Refusal(CATEGORY, "a sheared panel with a string for its shear",
            lambda: ShearedRectangle(shear="3"), TypeError,
            r"shear = '3' is not allowed: shear must be a number"),
    Refusal(CATEGORY, "wrinkle estimates of a panel that does not wrinkle",
            lambda: wrinkle_estimates(ShearedRectangle(shear=0.01, prestretch=5.0)), ValueError,
            r"the middle of the panel does not wrinkle"),
]

REFUSALS += [
    Refusal(CASES, "a case file that does not exist", lambda: read_case("no/such.toml"),
            FileNotFoundError, r"case file 'no/such.toml' does not exist"),
    Refusal(CASES, "a case file that is not TOML", case("[problem\n"), CaseFileError,
            r"case.toml: not valid TOML"),
    Refusal(CASES, "a misspelt table ([globl])", case(CORNER + "[globl]\nrtol = 1e-8\n"),
            CaseFileError, r"case.toml: key 'globl' is not known: allowed are \['analysis', "
            r"'conventional', 'global', 'local', 'output', 'problem', 'solver'\]"),
    Refusal(CASES, "no [problem] table", case("[analysis]\nstage = 'global'\n"), CaseFileError,
            r"case.toml: no \[problem\] table: give builtin = ... or mesh = ..."),
    Refusal(CASES, "an unknown built-in problem", case('[problem]\nbuiltin = "square"\n'),
            CaseFileError, r"\[problem\] builtin: 'square' is not allowed: one of \['corner', "
            r"'twisted_hub', 'sheared_rectangle'\]"),
    Refusal(CASES, "a misspelt problem parameter",
            case(CORNER + "[problem.parameters]\nthicknes = 0.01\n"), CaseFileError,
            r"\[problem\].parameters: key 'thicknes' is not known: allowed are \['E', 'T1'"),
    Refusal(CASES, "a problem parameter out of range",
            case(CORNER + "[problem.parameters]\nthickness = -0.01\n"), CaseFileError,
            r"\[problem\].parameters: t = -0.01 is not allowed: t must lie in \(0.0, inf\)"),
    Refusal(CASES, "an unknown variant of a built-in problem",
            case(CORNER + 'variant = "huge"\n'), CaseFileError,
            r"\[problem\] variant: 'huge' is not allowed: one of \['thin', 'small', "
            r"'small_wrinkling'\]"),
    Refusal(CASES, "an unknown stage", case(CORNER + '[analysis]\nstage = "both"\n'),
            CaseFileError, r"\[analysis\] stage: 'both' is not allowed: one of \['global', "
            r"'local', 'conventional'\]"),
    Refusal(CASES, "max_iter that is not an integer", case(CORNER + "[global]\nmax_iter = 2.5\n"),
            CaseFileError, r"\[global\] max_iter: 2.5 is not allowed: an integer >= 1"),
    Refusal(CASES, "a zero load increment", case(CORNER + "[global]\nincrement = 0\n"),
            CaseFileError, r"\[global\] increment: 0 is not allowed: a number > 0"),
    Refusal(CASES, "a misspelt local option", case(CORNER + "[local]\ndesnity = 2\n"),
            CaseFileError, r"\[local\]: key 'desnity' is not known: allowed are \['corner', "
            r"'coupling', 'density'"),
    Refusal(CASES, "an unknown LBC", case(CORNER + '[local]\nlbc = "LBC4"\n'), CaseFileError,
            r"\[local\]: lbc = 'LBC4' is not known: choose one of \('LBC1', 'LBC2', 'LBC3'\)"),
    Refusal(CASES, "an unknown linear solver", case(CORNER + '[solver]\nlinear = "mumps"\n'),
            CaseFileError, r"\[solver\] linear: 'mumps' is not allowed: one of \['auto', "
            r"'pardiso', 'scipy'\]"),
    Refusal(CASES, "an output switch given as a string", case(CORNER + '[output]\nvtu = "yes"\n'),
            CaseFileError, r"\[output\] vtu: 'yes' is not allowed: true or false"),
    Refusal(CASES, "the corner's local stage with other load stepping",
            case(CORNER + '[analysis]\nstage = "local"\n[global]\nmax_iter = 20\n'),
            CaseFileError, r"\[global\] max_iter: 20 is not allowed with stage = 'local'"),
    Refusal(CASES, "a mesh file that does not exist", case('[problem]\nmesh = "sail.msh"\n'),
            CaseFileError, r"\[problem\] mesh: the file '.*sail.msh' does not exist"),
    Refusal(CASES, "an unknown load type",
            case(STRIP + '[[problem.loads]]\ntype = "pressure"\nboundary = "top"\n'),
            CaseFileError, r"case.toml: \[\[problem.loads\]\] #2 type: 'pressure' is not allowed: "
            r"one of \['traction', 'displacement', 'point'\]"),
    Refusal(CASES, "a misspelt key of a load",
            case(STRIP + '[[problem.loads]]\ntype = "traction"\nboundry = "top"\n'),
            CaseFileError, r"#2: key 'boundry' is not known"),
    Refusal(CASES, "a load on a boundary the mesh does not have",
            case(STRIP.replace('"right"', '"east"')), CaseFileError,
            r"\[problem\]: EdgeTraction.boundary = 'east' is not a named boundary of the mesh"),
    Refusal(CASES, "two-way coupling on P2 membrane elements",
            case(STRIP.replace('[problem]\n', '[problem]\nelement = "P2"\n')
                 + '[analysis]\nstage = "local"\n[local]\ncoupling = "mixed"\n'),
            CaseFileError, r"\[local\] coupling: 'mixed' is not allowed with element 'P2': "
            r"the two-way models tie Gamma to the membrane's vertex dofs"),
    Refusal(CASES, "--vary of an unknown table",
            lambda: varied(case(CORNER)(), "mesh.density", 2), CaseFileError,
            r"--vary mesh.density: table 'mesh' is not allowed"),
    Refusal(CASES, "--vary without values", lambda: parse_variations(["thickness"]),
            CaseFileError, r"--vary thickness: is not allowed: give KEY=V1,V2,..."),
    Refusal(CASES, "--vary of one key twice", lambda: parse_variations(["T2=3", "T2=30"]),
            CaseFileError, r"--vary T2=30: 'T2' is varied twice"),
    Refusal(CASES, "--vary of a parameter the problem lacks",
            lambda: varied(case(CORNER)(), "thicknes", 0.01), CaseFileError,
            r"\[problem\].parameters: key 'thicknes' is not known"),
    Refusal(CASES, "a Gmsh file without the physical curve a case needs",
            gmsh_file(MESH, boundaries=("luff",)), ValueError,
            r"m.msh: no physical curve named 'luff': the file has \['bottom', 'left', 'right', "
            r"'top'\] \(name the edges in Gmsh"),
    Refusal(CASES, "a Gmsh file without the physical point a case needs",
            gmsh_file(MESH, points=("tip",)), ValueError,
            r"m.msh: no physical point named 'tip': the file has none"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category in (CATEGORY, CASES)
    with pytest.raises(row.error, match=row.match):
        row.call()
