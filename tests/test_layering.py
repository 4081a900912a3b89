"""Layering (issue 19, item 6): the procedure's modules build nothing of the paper's square.
Their code (names, attributes and strings, docstrings aside) holds none of the square's
notions: cut edges, numbered corners, quadrants, GMk, its supports. The square's own code
is in skwrinkle.problems.corner, corner_region, corner_description and meshes.cut_square,
and the old import paths still reach it."""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "skwrinkle"
PROCEDURE = ["problems/description.py", "problems/description_model.py",
             "problems/global_model.py", "globallocal/region.py", "globallocal/boundary.py",
             "globallocal/named.py", "globallocal/every_region.py", "globallocal/pinned.py",
             "globallocal/conventional.py", "globallocal/local.py", "globallocal/mixed.py",
             "globallocal/coupling.py", "postprocess.py"]
#: notions of the paper's square
SQUARE = ("cut1", "cut2", "cut3", "cut4", "cut{", "cut_edge", "CORNERS", "corner_point",
          "quadrant_of", "global_mesh", "support_vertices", "corner_region_elements",
          "corner_patch", "region_from_wrinkles", "Corner", "T2_CORNERS", "problems.corner")
#: what is kept on purpose: the LocalOptions.corner field's check; the old import paths
#: of the square's patches and pinned shell (reached lazily), and the AA' of a corner
#: patch made by hand
KEPT = {"globallocal/local.py": {"check_corner", "problems.corner.shell_with_lines"},
        "globallocal/region.py": {"corner_patch", "region_from_wrinkles",
                                  "problems.corner_region", "problems.corner_region.corner_aa_line"}}


def code_words(path: Path) -> set:
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef))
                  and node.body and isinstance(node.body[0], ast.Expr)
                  and isinstance(node.body[0].value, ast.Constant)}
    words = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            words.add(node.id)
        elif isinstance(node, ast.Attribute):
            words.add(node.attr)
        elif isinstance(node, ast.alias):
            words.add(node.name)
        elif isinstance(node, ast.ImportFrom):
            words.update(f"{node.module}.{alias.name}" for alias in node.names)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and id(node) not in docstrings:
            words.add(node.value)
    return words


@pytest.mark.parametrize("module", PROCEDURE)
def test_a_procedure_module_builds_nothing_of_the_square(module):
    words = code_words(PACKAGE / module) - KEPT.get(module, set())
    found = sorted(w for w in words for notion in SQUARE if notion in w)
    assert not found, f"{module} refers to the paper's square: {found}"


def test_the_old_paths_reach_the_squares_code():
    from skwrinkle import boundaries, globallocal
    from skwrinkle.globallocal import local, region
    from skwrinkle.problems import corner, corner_region
    assert region.region_from_wrinkles is corner_region.region_from_wrinkles
    assert globallocal.corner_patch is boundaries.corner_patch is corner_region.corner_patch
    assert local.shell_with_lines is globallocal.shell_with_lines is corner.shell_with_lines
