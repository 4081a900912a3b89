"""Bad input to the MITC4 shell and to the choice of shell family: one clear error each,
naming the parameter and what is allowed. The rows regenerate the README's table."""
import numpy as np
import pytest
from refusals import Refusal
from skfem import MeshQuad, MeshTri

from skwrinkle.elements import find_quads
from skwrinkle.globallocal import LocalOptions, conventional_model
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.materials import Elastic
from skwrinkle.shell import mitc4_basis, mitc4_element, mitc4_model, shell_model

CATEGORY = "MITC4 shell"
MATERIAL = Elastic(1.0e4, 0.3, 0.01)
QUAD = MeshQuad().refined(1).with_defaults()
TRI = MeshTri.init_sqsymmetric().refined(1).with_defaults()
MODEL = shell_model(QUAD, MATERIAL, shell="mitc4")


def _folded_quads():
    p = QUAD.p.copy()
    p[:, 4] += 0.8                       # the centre node past its neighbours
    return MeshQuad(p, QUAD.t)


REFUSALS = [
    Refusal(CATEGORY, "an unknown shell family", lambda: shell_model(QUAD, MATERIAL, shell="mitc9"),
            ValueError, r"shell = 'mitc9' is not known: choose one of \['dkt', 'mitc4'\]"),
    Refusal(CATEGORY, "a shell family that is not a string", lambda: shell_model(QUAD, MATERIAL, shell=4),
            ValueError, r"shell = 4 is not known"),
    Refusal(CATEGORY, "a triangle mesh for MITC4", lambda: shell_model(TRI, MATERIAL, shell="mitc4"),
            TypeError, r"mesh must be a skfem MeshQuad1 \(bilinear quadrilaterals\) for the MITC4 "
                       r"shell, got MeshTri1 \(a triangle mesh takes shell='dkt'\)"),
    Refusal(CATEGORY, "a triangle mesh for the MITC4 basis", lambda: mitc4_basis(TRI), TypeError,
            r"mesh must be a skfem MeshQuad1"),
    Refusal(CATEGORY, "in_plane 'P2' for MITC4",
            lambda: shell_model(QUAD, MATERIAL, "P2", shell="mitc4"), ValueError,
            r"in_plane = 'P2' is not allowed for shell='mitc4': .* 'Q1'"),
    Refusal(CATEGORY, "an unknown shear interpolation", lambda: mitc4_element("reduced"),
            ValueError, r"shear = 'reduced' is not allowed: choose one of \['full', 'mitc'\]"),
    Refusal(CATEGORY, "intorder 0 for MITC4", lambda: mitc4_model(QUAD, MATERIAL, intorder=0),
            ValueError, r"intorder must be a positive integer, got 0"),
    Refusal(CATEGORY, "a material that is not Elastic", lambda: mitc4_model(QUAD, "steel"),
            TypeError, r"material must be a skwrinkle.materials.Elastic, got str"),
    Refusal(CATEGORY, "a folded quad mesh", lambda: mitc4_model(_folded_quads(), MATERIAL),
            ValueError, r"inverted or folded element"),
    Refusal(CATEGORY, "w0 of the wrong shape", lambda: MODEL.with_imperfection(np.zeros((2, 9))),
            ValueError, r"w0 must be per-vertex values \(3, 9\)"),
    Refusal(CATEGORY, "a point outside the quad mesh",
            lambda: MODEL.deflection_at(MODEL.zeros(), [[1.5], [0.5]]), ValueError,
            r"1 of 1 points lie outside the mesh"),
    Refusal(CATEGORY, "points of three coordinates (find_quads)",
            lambda: find_quads(QUAD, np.zeros((3, 2))), ValueError,
            r"points must have shape \(2, npoints\)"),
    Refusal(CATEGORY, "a negative nrefs for the refined deflection",
            lambda: MODEL.deflection_refined(MODEL.zeros(), -1), ValueError,
            r"nrefs must be a non-negative integer, got -1"),
    Refusal(CATEGORY, "a wrong-length state for the nodal moments",
            lambda: MODEL.nodal_moments(np.zeros(7)), ValueError,
            r"x must be a dof vector of the shell, shape \(45,\)"),
    Refusal(CATEGORY, "an unknown shell in LocalOptions", lambda: LocalOptions(shell="MITC4"),
            ValueError, r"shell = 'MITC4' is not known: choose one of \['dkt', 'mitc4'\]"),
    Refusal(CATEGORY, "an unknown shell for the conventional model",
            lambda: conventional_model(CornerMembrane.small_wrinkling(), 1, shell="s4r5"),
            ValueError, r"shell = 's4r5' is not known"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category == CATEGORY
    with pytest.raises(row.error, match=row.match):
        row.call()
