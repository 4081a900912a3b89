"""Bad input to the shell (supports, loads, evaluation, buckling): one clear error each,
naming the parameter and what is allowed, before any solve. The rows regenerate the
README's table of refusals."""
import numpy as np
import pytest
from refusals import Refusal
from skfem import MeshQuad, MeshTri

from skwrinkle.elements import deflection_at, deflection_refined
from skwrinkle.materials import Elastic
from skwrinkle.shell import check_supports, linear_buckling, shell_model, uniform_stress

CATEGORY = "Shell supports and loads"
MATERIAL = Elastic(1.0e4, 0.3, 0.01)
MESH = MeshTri.init_sqsymmetric().refined(1).with_defaults()
MODEL = shell_model(MESH, MATERIAL)
SIDES = {name: "simply_supported" for name in ("left", "right", "top", "bottom")}
FIXED = MODEL.constraints(SIDES)[0]
QUAD = MeshQuad().refined(1).with_defaults()
CIRCLE = MeshTri.init_circle(3)


def _buckle(stress=None, fixed=FIXED, **options):
    stress = uniform_stress(MODEL, Nxx=-1.0) if stress is None else stress
    return lambda: linear_buckling(MODEL, stress, fixed, part="bending", **options)


def _folded_mesh():
    """MESH with one interior vertex moved across its neighbours."""
    p = MESH.p.copy()
    inner = np.flatnonzero((np.abs(p - 0.5) < 0.3).all(axis=0))[0]
    p[:, inner] += 0.6
    return MeshTri(p, MESH.t)


REFUSALS = [
    Refusal(CATEGORY, "a tangled triangle mesh given to shell_model",
            lambda: shell_model(_folded_mesh(), MATERIAL), ValueError,
            r"inverted or folded element\(s\)"),
    # supports
    Refusal(CATEGORY, "an unknown support kind ('pinned')",
            lambda: MODEL.constraints({"left": "pinned"}), ValueError,
            r"support 'pinned' on boundary 'left' is not known: choose one of \('clamped'"),
    Refusal(CATEGORY, "a boundary name the mesh does not have",
            lambda: MODEL.constraints({"west": "clamped"}), ValueError,
            r"boundary 'west' is not known: the mesh has \['bottom', 'left', 'right', 'top'\]"),
    Refusal(CATEGORY, "a condition dict with an unknown key",
            lambda: MODEL.constraints({"left": {"theta": 0.0}}), ValueError,
            r"condition key 'theta' on boundary 'left' is not known: choose from \('u', 'v'"),
    Refusal(CATEGORY, "a boundary name whose tag selects no facets (a curve tested exactly)",
            lambda: shell_model(CIRCLE.with_boundaries(
                {"rim": lambda x: np.hypot(x[0], x[1]) >= 1.0}), MATERIAL).constraints(
                {"rim": "simply_supported"}), ValueError,
            r"boundary 'rim' of the mesh has no facets: the test given to mesh.with_boundaries"),
    Refusal(CATEGORY, "simple support on a curved boundary as plain fixed dofs",
            lambda: shell_model(CIRCLE.with_boundaries(
                {"rim": lambda x: np.hypot(x[0], x[1]) > 0.9}), MATERIAL).constraints(
                {"rim": "simply_supported"}), ValueError,
            r"simply_supported on boundary 'rim' needs edges parallel to x or y.*"
            r"model\.supports\(conditions\)"),
    Refusal(CATEGORY, "simple support at a point",
            lambda: MODEL.constraints({(0.0, 0.0): "simply_supported"}), ValueError,
            r"simply_supported needs an edge, not the point \(0.0, 0.0\)"),
    Refusal(CATEGORY, "a prescribed value that is not a number",
            lambda: MODEL.constraints({"left": {"u": "zero"}}), TypeError,
            r"prescribed u on boundary 'left' must be a number, an array or a callable"),
    Refusal(CATEGORY, "prescribed values of the wrong shape",
            lambda: MODEL.constraints({"left": {"u": lambda x: np.zeros(7)}}), ValueError,
            r"prescribed u on boundary 'left' has shape \(7,\), which does not fit \(5,\) "
            r"\(one per vertex\)"),
    Refusal(CATEGORY, "smooth_turn outside (0, 90) degrees",
            lambda: MODEL.supports(SIDES, smooth_turn=120.0), ValueError,
            r"smooth_turn must be an angle in degrees in \(0, 90\)"),
    # loads
    Refusal(CATEGORY, "a pressure of the wrong shape (one value per vertex)",
            lambda: MODEL.pressure(np.ones(MESH.nvertices)), ValueError,
            r"pressure q has shape \(25,\), which does not fit \(32, 6\) \(nelems, nqp"),
    Refusal(CATEGORY, "a NaN pressure",
            lambda: MODEL.pressure(np.nan), ValueError, r"pressure q contains NaN or inf"),
    Refusal(CATEGORY, "an edge load given as one number",
            lambda: MODEL.edge_load("left", 1.0), TypeError,
            r"force must be the three components \(f_x, f_y, f_z\)"),
    Refusal(CATEGORY, "an edge load component of the wrong shape",
            lambda: MODEL.edge_load("left", (np.ones(7), 0.0, 0.0)), ValueError,
            r"force component f_x has shape \(7,\), which does not fit"),
    Refusal(CATEGORY, "a NaN edge load",
            lambda: MODEL.edge_load("left", (0.0, 0.0, np.nan)), ValueError,
            r"force component f_z contains NaN or inf"),
    Refusal(CATEGORY, "an edge load with intorder 0",
            lambda: MODEL.edge_load("left", (1.0, 0.0, 0.0), intorder=0), ValueError,
            r"intorder must be a positive integer, got 0"),
    Refusal(CATEGORY, "a point load outside the mesh",
            lambda: MODEL.point_load([2.0, 2.0], [0.0, 0.0, 1.0]), ValueError,
            r"1 of 1 points lie outside the mesh, e\.g\. \[2\.0, 2\.0\] \(the mesh spans "
            r"x in \[0, 1\], y in \[0, 1\]\)"),
    Refusal(CATEGORY, "a point load at a point of three coordinates",
            lambda: MODEL.point_load([0.5, 0.5, 0.5], [0.0, 0.0, 1.0]), ValueError,
            r"points must have shape \(2,\) or \(2, n\): \(x, y\) in the rows"),
    Refusal(CATEGORY, "a point force of two components",
            lambda: MODEL.point_load([0.5, 0.5], [0.0, 1.0]), ValueError,
            r"forces must have shape \(3,\) or \(3, n\): \(F_x, F_y, F_z\)"),
    Refusal(CATEGORY, "a NaN point force",
            lambda: MODEL.point_load([0.5, 0.5], [0.0, 0.0, np.nan]), ValueError,
            r"forces contain NaN or inf"),
    Refusal(CATEGORY, "a NaN point position",
            lambda: MODEL.point_load([np.nan, 0.5], [0.0, 0.0, 1.0]), ValueError,
            r"points contain NaN or inf"),
    # the model and its evaluation
    Refusal(CATEGORY, "a quad mesh for the shell",
            lambda: shell_model(QUAD, MATERIAL), TypeError,
            r"mesh must be a skfem MeshTri1 \(straight triangles\), got MeshQuad1"),
    Refusal(CATEGORY, "a quad mesh for the DKT deflection (deflection_at)",
            lambda: deflection_at(QUAD, np.zeros((3, QUAD.nvertices)), np.array([[0.5], [0.5]])),
            TypeError, r"mesh must be a skfem MeshTri1 \(straight triangles\) for the DKT "
                       r"deflection, got MeshQuad1 \(triangulate"),
    Refusal(CATEGORY, "a quad mesh for the DKT deflection (deflection_refined)",
            lambda: deflection_refined(QUAD, np.zeros((3, QUAD.nvertices))), TypeError,
            r"mesh must be a skfem MeshTri1 .* got MeshQuad1"),
    Refusal(CATEGORY, "evaluation points of three coordinates",
            lambda: MODEL.deflection_at(MODEL.zeros(), [0.5, 0.5, 0.5]), ValueError,
            r"points must have shape \(2,\) or \(2, n\)"),
    Refusal(CATEGORY, "a dof vector shorter than the shell's (deflection, moments)",
            lambda: MODEL.nodal_moments(np.zeros(5)), ValueError,
            r"x must be a dof vector of the shell, shape \(125,\)"),
    Refusal(CATEGORY, "a NaN initial deflection w0",
            lambda: shell_model(MESH, MATERIAL, w0=np.full((3, MESH.nvertices), np.nan)),
            ValueError, r"w0 \(the initial deflection\) contains NaN or inf"),
    Refusal(CATEGORY, "intorder None",
            lambda: shell_model(MESH, MATERIAL, intorder=None), ValueError,
            r"intorder must be a positive integer, got None"),
    Refusal(CATEGORY, "a thickness that is not a number (damping terms)",
            lambda: MODEL.deflection_gradient("thin"), TypeError,
            r"thickness must be a number \[mm\]"),
    # linear buckling
    Refusal(CATEGORY, "fixed dofs beyond the shell's",
            lambda: check_supports(MODEL, [10**6]), ValueError,
            r"fixed dofs must lie in \[0, 125\), got 1000000"),
    Refusal(CATEGORY, "fixed dofs given as floats",
            _buckle(fixed=FIXED + 0.5), TypeError,
            r"fixed must be a 1-D array of dof indices \(integers\) or the Supports"),
    Refusal(CATEGORY, "k None",
            _buckle(k=None), ValueError, r"k must be a positive integer, got None"),
    Refusal(CATEGORY, "an unknown sign of the load factors",
            _buckle(sign="negativ"), ValueError,
            r"sign = 'negativ' is not allowed: choose one of \('positive', 'negative', 'both'\)"),
    Refusal(CATEGORY, "a uniform stress that is not a number",
            lambda: uniform_stress(MODEL, Nxx="1"), ValueError,
            r"Nxx must be a finite number \[N/mm\], got '1'"),
    Refusal(CATEGORY, "a NaN stress state",
            _buckle(np.full((3,) + MODEL.dx.shape, np.nan)), ValueError,
            r"stress contains NaN or inf"),
    Refusal(CATEGORY, "a stress that only pulls (no positive load factor)",
            _buckle(uniform_stress(MODEL, Nxx=1.0)), ValueError,
            r"does not buckle the shell \(no positive load factor"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category == CATEGORY
    with pytest.raises(row.error, match=row.match):
        row.call()
