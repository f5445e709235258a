"""Speed against error: the Markdown table and plots of `make accuracy-report`.

Reads the CSV that `dicraster-bench --benchmark accuracy --out DIR` writes (DIR/accuracy.csv, one
row per scene, element type and pathway; bench_accuracy.cpp) and, when given, the --json file of
the same run (for the machine and command), and writes DIR/accuracy.md plus one PNG per scene:
throughput (MPx/s, log) against grey-level RMS error (top row) and against the silhouette's
coverage error (bottom row, sum |coverage - reference| in px), one panel per element type, one
line per pathway. Run with Debian's python3 (python3-matplotlib, python3-numpy):

    /usr/bin/python3 Testing/Bench/accuracy_report.py --csv build/accuracy-report/accuracy.csv \
        [--json build/accuracy-report/accuracy.json] [--out build/accuracy-report]
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402

ELEMENTS = ["tri3", "tri6", "quad4", "quad8", "quad9"]
# Below this an error is drawn at the floor (log axes cannot show 0; tri3 tessellations are exact).
FLOOR = 1e-4
# Speed at equal accuracy: the fastest row of each pathway whose grey RMS is at most this.
RMS_TARGET = 0.5


def load(path: Path) -> list[dict]:
    rows = []
    with path.open(newline="", encoding="utf-8") as f:
        for r in csv.DictReader(f):
            for key in ("ss", "k", "elements", "triangles", "pixels_compared", "mask_px", "reference_ss"):
                r[key] = int(float(r[key]))
            for key in ("tolerance_px", "median_s", "mad_s", "mpx_per_s", "mpx_per_s_mad", "rms_grey", "max_grey",
                        "centroid_px", "coverage_area_px", "prep_s", "mpx_per_s_best"):
                r[key] = float(r[key])
            rows.append(r)
    return rows


def family(r: dict) -> str:
    """A line on the plots: the exact pathway over SS, a tessellation over k at one SS, riley over SS."""
    return r["pathway"]


def label(r: dict) -> str:
    return f"k={r['k']}" if r["kind"] == "tessellated" else f"SS={r['ss']}"


STYLE = {"exact": ("C0", "o", "-"), "riley-raster": ("C3", "s", "--")}


def style(name: str) -> tuple[str, str, str]:
    if name in STYLE:
        return STYLE[name]
    if name.startswith("tessellated SS=1"):
        return ("C1", "^", "-.")
    if name.startswith("tessellated"):
        return ("C2", "v", ":")
    return ("C4", "D", "-")  # tolerance rows, when Core has the option


def plot_scene(scene: str, rows: list[dict], out: Path) -> Path:
    fig, axes = plt.subplots(2, len(ELEMENTS), figsize=(4.2 * len(ELEMENTS), 8), squeeze=False)
    for col, elem in enumerate(ELEMENTS):
        mine = [r for r in rows if r["element"] == elem and r["kind"] != "check"]
        for row, (key, xlabel) in enumerate([("rms_grey", "RMS grey-level error"),
                                             ("coverage_area_px", "silhouette error: sum |coverage - ref| [px]")]):
            ax = axes[row][col]
            names = list(dict.fromkeys(family(r) for r in mine))
            for name in names:
                pts = [r for r in mine if family(r) == name]
                colour, marker, line = style(name)
                xs = [max(r[key], FLOOR) for r in pts]
                ys = [r["mpx_per_s"] for r in pts]
                ax.plot(xs, ys, line, color=colour, marker=marker, label=name, ms=5)
                for r, x, y in zip(pts, xs, ys):
                    ax.annotate(label(r), (x, y), textcoords="offset points", xytext=(3, 3), fontsize=6, color=colour)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_xlabel(xlabel, fontsize=8)
            if col == 0:
                ax.set_ylabel("throughput [MPx/s], 1 thread", fontsize=8)
            if row == 0:
                n = mine[0]["elements"] if mine else 0
                ax.set_title(f"{scene}: {elem} ({n} elements)", fontsize=9)
            if row == 0 and col == 0:
                ax.legend(fontsize=7, loc="lower left")
    ref = rows[0]["reference_ss"] if rows else 0
    fig.suptitle(f"{scene}: speed against error (reference: exact pathway at SS={ref}; up and left is better)",
                 fontsize=11)
    fig.tight_layout()
    path = out / f"accuracy-{scene}.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def fmt(x: float) -> str:
    return "0" if x == 0 else f"{x:.3g}"


def markdown(rows: list[dict], meta: dict, plots: dict[str, Path]) -> str:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    ref = rows[0]["reference_ss"]
    lines = ["# Speed against error", ""]
    if meta:
        m = meta.get("machine", {})
        lines += [f"`{meta.get('command', '')}` on {meta.get('date', '')}, {m.get('cpu', '')} "
                  f"({m.get('cores', '')} logical cores).", ""]
    lines += [
        "Each scene is meshed with every element type (quadratic elements curved: their midside and centre "
        "nodes lie on the true surface) and textured with a Catmull-Rom (direct) speckle; 640 x 400 sensor "
        "with the paper's field of view (its 1600 x 1000 camera with 2.5x larger pixels), one thread. "
        f"Errors are against our exact pathway at SS={ref} on the same mesh (the FE geometry is what must be "
        "reproduced, so the analytic surface is not the reference). Grey levels (texture 0-255): RMS and max "
        "over the pixels every sub-sample of which is covered in both images. Silhouette, from an untimed "
        "render of the coverage fraction: the distance between the coverage centroids (px), the coverage "
        "error sum |c - c_ref| (px) and the pixels whose c is off by more than 1/2 (mask px). Throughput: output pixels / median "
        "end-to-end render time (median +- MAD of at least 3 renders and 0.3 s); riley-raster: its whole raster() call; tessellated: the render "
        "of the prepared triangles (the tessellation itself, prep, is listed). Timings come from a shared "
        "machine: compare rows of one run.",
        "",
        f"## Speed at equal accuracy (RMS grey error <= {RMS_TARGET})",
        "",
        "The fastest row of each pathway that reaches the target; '-' where none does.",
        "",
    ]
    families = list(dict.fromkeys(family(r) for r in rows if r["kind"] != "check"))
    lines += ["| scene | element | " + " | ".join(families) + " |", "|---|---|" + "---|" * len(families)]
    for scene in scenes:
        for elem in ELEMENTS:
            mine = [r for r in rows if r["scene"] == scene and r["element"] == elem]
            if not mine:
                continue
            cells = []
            for fam in families:
                ok = [r for r in mine if family(r) == fam and r["rms_grey"] <= RMS_TARGET]
                if not ok:
                    cells.append("-")
                    continue
                best = max(ok, key=lambda r: r["mpx_per_s"])
                cells.append(f"{best['mpx_per_s']:.2f} MPx/s ({label(best)}, RMS {fmt(best['rms_grey'])})")
            lines.append(f"| {scene} | {elem} | " + " | ".join(cells) + " |")
    lines += ["", "## Reference check", "",
              f"A tessellation at k = 32 rendered at SS={ref} through the tri3 kernel (edge functions, no Newton) "
              "against the exact reference: an independent check that the reference is converged. Its own "
              "geometric error falls as 1/k^2 (0.04 grey levels RMS at k = 32 on the shell), so a much larger "
              "value is an error of the exact pathway's reference, not of the tessellation.", "",
              "| scene | element | RMS grey | max grey | centroid [px] | coverage error [px] | mask px |",
              "|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["kind"] == "check":
            lines.append(f"| {r['scene']} | {r['element']} | {fmt(r['rms_grey'])} | {fmt(r['max_grey'])} | "
                         f"{fmt(r['centroid_px'])} | {fmt(r['coverage_area_px'])} | {r['mask_px']} |")
    for scene in scenes:
        lines += ["", f"## {scene}", ""]
        if scene in plots:
            lines += [f"![{scene}]({plots[scene].name})", ""]
        lines += ["| element | pathway | SS | k | triangles | MPx/s | RMS grey | max grey | centroid [px] | "
                  "coverage error [px] | mask px | prep [ms] |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if r["scene"] != scene or r["kind"] == "check":
                continue
            lines.append(
                f"| {r['element']} | {r['pathway']} | {r['ss']} | {r['k'] or '-'} | {r['triangles'] or '-'} | "
                f"{r['mpx_per_s']:.2f} +- {r['mpx_per_s_mad']:.2f} | {fmt(r['rms_grey'])} | {fmt(r['max_grey'])} | "
                f"{fmt(r['centroid_px'])} | {fmt(r['coverage_area_px'])} | {r['mask_px']} | "
                f"{r['prep_s'] * 1e3:.1f} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", required=True, type=Path)
    ap.add_argument("--json", type=Path, help="dicraster-bench's --json of the same run (machine, command)")
    ap.add_argument("--out", type=Path, help="output directory (default: the CSV's)")
    args = ap.parse_args()
    if not args.csv.exists():
        print(f"accuracy_report.py: {args.csv} does not exist (run dicraster-bench --benchmark accuracy first)",
              file=sys.stderr)
        return 1
    rows = load(args.csv)
    if not rows:
        print(f"accuracy_report.py: {args.csv} has no rows", file=sys.stderr)
        return 1
    out = args.out or args.csv.parent
    out.mkdir(parents=True, exist_ok=True)
    meta = json.loads(args.json.read_text()) if args.json and args.json.exists() else {}
    plots = {}
    for scene in dict.fromkeys(r["scene"] for r in rows):
        plots[scene] = plot_scene(scene, [r for r in rows if r["scene"] == scene], out)
    md = out / "accuracy.md"
    md.write_text(markdown(rows, meta, plots), encoding="utf-8")
    print(f"wrote {md} and {', '.join(str(p) for p in plots.values())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
