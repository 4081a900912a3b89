"""What the local model of any membrane refuses (issue 19): regions by index, sections,
a region that cuts a pin, several regions where one model is built, checkpoints of several
regions that a new run would overwrite, and the two-way coupling on P2 membrane elements;
each one clear error before any solve."""
import argparse
import functools
import tempfile
from pathlib import Path

import numpy as np
import pytest
from refusals import Refusal
from skfem import MeshQuad, MeshTri
from test_refusals_cli import CLIError, cli

from skwrinkle.casefile import CaseFileError, plan_run
from skwrinkle.cli import REGION
from skwrinkle.globallocal import LocalOptions, global_local, local_model, region_from_polygon
from skwrinkle.globallocal.every_region import global_local_regions
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.problems.description import EdgeTraction, MembraneProblem, Pin, Support
from skwrinkle.problems.description_model import solve_description

CATEGORY = "Local models of any membrane"


@functools.lru_cache(maxsize=None)
def square():
    return solve_global(CornerMembrane.small_wrinkling(), max_iter=30)


@functools.lru_cache(maxsize=None)
def pinned_panel():
    """A taut 100 x 50 mm panel pulled by a pin along its right edge (four facets)."""
    mesh = MeshQuad.init_tensor(np.linspace(0, 100, 11), np.linspace(0, 50, 5)).with_defaults()
    problem = MembraneProblem(mesh, thickness=0.05, pins=(Pin("right", 10.0),),
                              loads=(EdgeTraction("top", normal=0.1),),
                              supports=(Support("left", ("u",)), Support("bottom", ("v",))))
    return solve_description(problem)


def _held_checkpoints() -> Path:
    """A new folder ``ck`` that already holds a region's checkpoint file."""
    folder = Path(tempfile.mkdtemp()) / "ck"
    folder.mkdir()
    (folder / "region0.npz").write_bytes(b"")
    return folder


def _case_with_held_checkpoints() -> Path:
    """A case file of every region of the small square whose checkpoint folder holds one."""
    folder = _held_checkpoints()
    case = folder.parent / "case.toml"
    case.write_text('[problem]\nbuiltin = "corner"\nvariant = "small_wrinkling"\n'
                    '[analysis]\nstage = "local"\n[local]\ndensity = 1\nregion = "all"\n'
                    f'[solver]\ncheckpoint = "ck"\n[output]\nfolder = "{folder.parent / "out"}"\n')
    return case


@functools.lru_cache(maxsize=None)
def p2_panel():
    """A taut 100 x 50 mm panel of P2 triangles, pulled on its right edge."""
    mesh = MeshTri.init_tensor(np.linspace(0, 100, 5), np.linspace(0, 50, 3)).with_defaults()
    return solve_description(MembraneProblem(
        mesh, thickness=0.05, element="P2", loads=(EdgeTraction("right", normal=0.1),),
        supports=(Support("left", ("u",)), Support("bottom", ("v",)))))


def _options(**fields):
    return lambda: LocalOptions(**fields)


def _cut_pin():
    result = pinned_panel()
    region = region_from_polygon(result.membrane.mesh, [[70, -1], [101, -1], [101, 30], [70, 30]])
    return local_model(result, LocalOptions(density=1, section=((75, 5), (95, 5))), region=region)


REFUSALS = [
    Refusal(CATEGORY, "a negative region index", _options(region=-1), ValueError,
            r"region = -1 is not allowed: an integer >= 0 \(a wrinkled region, largest first\), "
            r"'all', a list"),
    Refusal(CATEGORY, "a region given by a word other than all", _options(region="largest"),
            ValueError, r"region = 'largest' is not allowed"),
    Refusal(CATEGORY, "a region listed twice", _options(region=[0, 0]), ValueError,
            r"region = \[0, 0\] is not allowed: each region once"),
    Refusal(CATEGORY, "a section of one point", _options(section=((1, 2), (1, 2))), ValueError,
            r"section = \(\(1, 2\), \(1, 2\)\) is not allowed: two different points"),
    Refusal(CATEGORY, "a section that is not two points", _options(section="AA"), ValueError,
            r"section = 'AA' is not allowed: two different points"),
    Refusal(CATEGORY, "several regions for one local model",
            lambda: local_model(square(), LocalOptions(density=1, region="all")), ValueError,
            r"region = 'all' names several regions and a local model is of one"),
    Refusal(CATEGORY, "a region the global map does not have",
            lambda: local_model(square(), LocalOptions(density=1, region=9)), ValueError,
            r"region = 9 is not allowed: the global map has 4 wrinkled region\(s\), "
            r"numbered 0 to 3"),
    Refusal(CATEGORY, "a section that leaves the region",
            lambda: local_model(square(), LocalOptions(density=1, region=0,
                                                       section=((0, 0), (100, 100)))),
            ValueError, r"section = \(\(0.0, 0.0\), \(100.0, 100.0\)\) leaves the local region"),
    Refusal(CATEGORY, "a region that cuts a pin", _cut_pin, ValueError,
            r"the local region cuts the pin on 'right': it holds 2 of the pin's 4 edge facets"),
    Refusal(CATEGORY, "two-way coupling on P2 membrane elements",
            lambda: global_local(p2_panel(), LocalOptions(density=1, coupling="mixed")),
            ValueError, r"element = 'P2' is not allowed for the two-way models: they tie "
            r"Gamma to the membrane's vertex dofs; use 'P1' or 'Q1'"),
    Refusal(CATEGORY, "a checkpoint for several regions",
            lambda: global_local_regions(square(), LocalOptions(density=1), checkpoint="c.npz"),
            ValueError, r"checkpoint is not available for several regions"),
    Refusal(CATEGORY, "checkpoints of several regions that a new run would overwrite",
            lambda: global_local_regions(square(), LocalOptions(density=1),
                                         checkpoints=_held_checkpoints()),
            ValueError, r"checkpoints = '.*ck' already holds region0.npz: resume to go on from "
            r"them, or give another folder"),
    Refusal(CATEGORY, "checkpoints of several regions in a file",
            lambda: global_local_regions(square(), LocalOptions(density=1),
                                         checkpoints=_held_checkpoints() / "region0.npz"),
            ValueError, r"region0.npz' is a file: the checkpoints of several regions go in a "
            r"folder, one file per region"),
    Refusal(CATEGORY, "resume of several regions without checkpoints",
            lambda: global_local_regions(square(), LocalOptions(density=1), resume=True),
            ValueError, r"resume needs checkpoints=FOLDER: the checkpoints to go on from"),
    Refusal(CATEGORY, "a case's checkpoints of several regions that it would overwrite",
            lambda: plan_run(_case_with_held_checkpoints()), CaseFileError,
            r"case.toml: \[solver\] checkpoint: checkpoints = '.*ck' already holds region0.npz"),
    Refusal(CATEGORY, "skwrinkle local --region with a word", lambda: REGION("most"),
            argparse.ArgumentTypeError, r"'most' is not allowed: all, or region indices >= 0"),
    Refusal(CATEGORY, "skwrinkle local --region all --resume without --checkpoint",
            cli("local", "--region", "all", "--resume"), CLIError,
            r"exit 2: skwrinkle local: error: --resume needs --checkpoint FOLDER"),
    Refusal(CATEGORY, "skwrinkle local --region all --checkpoint a folder that holds one",
            lambda: cli("local", "--region", "all", "--checkpoint",
                        str(_held_checkpoints()))(), CLIError,
            r"exit 2: skwrinkle local: error: checkpoints = '.*ck' already holds region0.npz"),
]


@pytest.mark.parametrize("row", REFUSALS, ids=[row.what for row in REFUSALS])
def test_refusal(row):
    assert row.category == CATEGORY
    with pytest.raises(row.error, match=row.match):
        row.call()
