"""Tables 1-2 of Woo & Jenkins (2006): element counts of the conventional/global
meshes GM1..5 (CMk) and the local meshes LM1..9, beside skwrinkle's meshes.

Writes ``table01_02_mesh_counts.md`` and ``table01_02_mesh_counts.json`` next to
this script (or into ``--out``) and prints the table.

    python figures/table01_02_mesh_counts.py [--quick] [--out DIR]
"""
import argparse
import time
from pathlib import Path

from skwrinkle import meshes

HERE = Path(__file__).resolve().parent


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="(same size: meshes are quick)")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    rows = meshes.mesh_table()
    seconds = time.perf_counter() - start
    text = ("# Mesh counts: Woo & Jenkins (2006) Tables 1-2 vs skwrinkle\n\n"
            "GMk/CMk: whole membrane, element size ~7/k mm; LMi: the 175 mm patch of "
            "GM1 at corner 3 subdivided by the density of Table 2. `rel. diff` compares "
            "the quadrilateral count with the paper's S4R5/S3R count; `pin facets` "
            "(facets on the 14 mm cut edges) with its B31 beam count.\n\n"
            + meshes.mesh_table_markdown(rows))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table01_02_mesh_counts.md").write_text(text)
    (args.out / "table01_02_mesh_counts.json").write_text(meshes.mesh_table_json(rows) + "\n")
    print(text)
    print(f"Built all {2 * len(rows)} meshes in {seconds:.1f} s.")


if __name__ == "__main__":
    main()
