"""Fig. 6 drawn with both shell families: the interior max height of GM1 x LMi against
the local mesh density (and below it the wrinkles' wavelength along AA'), DKT (``fig06_07.json``) beside MITC4 (the
``element_cross_check*.json`` files), the DKT on P2 in-plane elements where solved
(``element_cross_check_P2.json``), and the conventional models CM3 (both families) and
CM5 (DKT) as horizontal references; one panel per thickness. Solves nothing.

    python figures/element_fig06.py [--out DIR]

Writes ``element_fig06_mesh_convergence.png`` and ``element_fig06.json`` (the plotted
numbers and the file each came from). The local cases are measured away from the
EDGE_BAND (20 mm) along the free edges; the conventional ones as Figs. 4-5 report
them (EDGE_WAVE_BAND, 27.8 mm), the measure the committed CM5 number has.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from skwrinkle import io, plotting  # noqa: E402
from skwrinkle.meshes import LOCAL_DENSITIES  # noqa: E402

HERE = Path(__file__).parent
PAPER_10UM = 24.1
#: the conventional DKT cases committed by the scripts of Figs. 4-5: (file, density)
CONVENTIONAL_DKT = (("fig04_05.json", 3), ("fig04_05-stabilisation-4b3993fe.json", 5))


def _read(path: Path) -> dict:
    return json.loads(path.read_text()) if path.exists() else {}


def local_curves(folder: Path, key: str = "interior_max_height_um") -> dict:
    """{thickness: {family: {density: (the metric ``key``, source file)}}}."""
    curves: dict = {}
    for t, rows in _read(folder / "fig06_07.json").get("results", {}).items():
        for m in rows:
            curves.setdefault(t, {}).setdefault("DKT", {})[m["density"]] = (m[key], "fig06_07.json")
    for path in sorted(folder.glob("element_cross_check*.json")):
        for t, rows in _read(path).get("results", {}).items():
            for row in rows:
                for entry, family in (("mitc4", "MITC4"), ("dkt_p2", "DKT, P2 in-plane")):
                    m = row.get(entry) if isinstance(row, dict) else None
                    if m and "density" in m and not str(m.get("label", "")).startswith("CM"):
                        curves.setdefault(t, {}).setdefault(family, {})[m["density"]] = (
                            m[key], path.name)
    return curves


def conventional_references(folder: Path) -> dict:
    """{thickness: [(label, interior max [um] by the Figs. 4-5 measure, source)]}."""
    refs: dict = {}
    for name, density in CONVENTIONAL_DKT:
        for pair in _read(folder / name).get("pairs", []):
            if pair["density"] == density:
                value = pair["comparison"]["heights_um"]["conventional"]["interior"]
                refs.setdefault("10um", []).append((f"CM{density} DKT", value, name))
    for path in sorted(folder.glob("element_cross_check*_CM*.json")):
        for t, rows in _read(path).get("results", {}).items():
            for m in rows:
                if m.get("shell") != "dkt":     # the committed DKT CMd are read above
                    refs.setdefault(t, []).append((m["label"], m["fig04_05_heights_um"]["interior"],
                                                   path.name))
    return refs


STYLES = {"DKT": ("o-", "C0"), "MITC4": ("s--", "C1"), "DKT, P2 in-plane": ("^:", "C2")}


def draw(curves: dict, refs: dict, wavelengths: dict, out: Path) -> str:
    thicknesses = [t for t in ("10um", "2um") if t in curves]
    fig, axes = plt.subplots(2, len(thicknesses), figsize=(6.5 * len(thicknesses), 9),
                             constrained_layout=True, squeeze=False)
    styles = STYLES
    for ax, t in zip(axes[1], thicknesses):
        for family, points in wavelengths[t].items():
            d = sorted(points)
            style, colour = styles[family]
            ax.plot(d, [points[i][0] for i in d], style, color=colour, label=f"GM1 × LMi, {family}")
        ax.set_xticks(LOCAL_DENSITIES)
        ax.set_xlabel("local mesh density (LMi: element size 6.94/density mm)")
        ax.set_ylabel("wavelength along AA', interior part [mm]")
        ax.set_ylim(0, 35)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax, t in zip(axes[0], thicknesses):
        for family, points in curves[t].items():
            d = sorted(points)
            style, colour = styles[family]
            ax.plot(d, [points[i][0] for i in d], style, color=colour, label=f"GM1 × LMi, {family}")
        for k, (label, value, _) in enumerate(refs.get(t, [])):
            colour = "C1" if "MITC4" in label else "C0"
            ax.axhline(value, color=colour, lw=1, ls=(0, (1 + 2 * k, 2)), alpha=0.8,
                       label=f"{label} (conventional): {value:.1f} µm")
        if t == "10um":
            ax.axhline(PAPER_10UM, color="k", lw=0.8, ls=":", label=f"paper (S4R5): {PAPER_10UM} µm")
        ax.set_xticks(LOCAL_DENSITIES)
        ax.set_xlabel("local mesh density (LMi: element size 6.94/density mm)")
        ax.set_ylabel("interior max |w| [µm]")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title(f"Fig. 6, t = {t[:-2]} µm: DKT and MITC4", fontsize=9)
    return plotting.save_figure(fig, out / "element_fig06_mesh_convergence.png")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE, help="folder of the JSON read and "
                        "of the PNG and JSON written")
    args = parser.parse_args(argv)
    curves, refs = local_curves(args.out), conventional_references(args.out)
    wavelengths = local_curves(args.out, "AA_interior_wavelength_mm")
    for t, families in curves.items():
        for family, points in families.items():
            print(f"{t} {family:>18}: " + ", ".join(f"d{d} {v:.1f}" for d, (v, _) in sorted(points.items())))
        for label, value, source in refs.get(t, []):
            print(f"{t} {label:>18}: {value:.2f} µm ({source})")
    print("wrote", draw(curves, refs, wavelengths, args.out))
    document = {"interior_max_height_um": {t: {f: {str(d): {"value": v, "source": s}
                                                     for d, (v, s) in sorted(p.items())}
                                                 for f, p in fam.items()} for t, fam in curves.items()},
                "AA_interior_wavelength_mm": {t: {f: {str(d): {"value": v, "source": s}
                                                      for d, (v, s) in sorted(p.items())}
                                                  for f, p in fam.items()}
                                              for t, fam in wavelengths.items()},
                "conventional_interior_um": {t: [{"label": lab, "value": v, "source": s}
                                                 for lab, v, s in r] for t, r in refs.items()}}
    print("wrote", io.save_json(args.out / "element_fig06.json", document))


if __name__ == "__main__":
    main()
