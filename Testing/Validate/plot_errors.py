"""The figures of `make validate` (runs in the validation venv, which has matplotlib):

    python plot_errors.py MAPS.npz OUT_DIR

error_maps.png (16-bit images), error_maps_8bit.png: pyvale - truth (u and v, px) at each
subset centre, per case.
bias_vs_shift.png: the attribution study's bias u and scatter against the sub-pixel shift.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def grid_of(x, y, e):
    xs, ys = np.unique(x), np.unique(y)
    g = np.full((len(ys), len(xs)), np.nan)
    g[np.searchsorted(ys, y), np.searchsorted(xs, x)] = e
    return xs, ys, g


def error_maps(m, path, bits):
    """Two cases per row, u and v error of each; one figure per bit depth."""
    cases = [i for i in range(int(m["n"])) if int(m[f"{i}_bits"]) == bits]
    rows = (len(cases) + 1) // 2
    fig, axes = plt.subplots(rows, 4, figsize=(17, 3.3 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.set_visible(False)
    for n, i in enumerate(cases):
        for j, comp in enumerate(("eu", "ev")):
            ax = axes[n // 2, 2 * (n % 2) + j]
            ax.set_visible(True)
            xs, ys, g = grid_of(m[f"{i}_ss_x"], m[f"{i}_ss_y"], m[f"{i}_{comp}"])
            # Each panel on its own symmetric scale, but none finer than 0.001 px, so that an
            # exact case (the 1 px shift) shows as blank rather than as amplified round-off.
            lim = max(np.nanmax(np.abs(g)) if np.isfinite(g).any() else 0.0, 1e-3)
            im = ax.imshow(g, cmap="RdBu_r", vmin=-lim, vmax=lim, origin="upper",
                           extent=(xs[0], xs[-1], ys[-1], ys[0]), interpolation="nearest")
            ax.set_title(f"{m[f'{i}_label']}: {comp[1]} error", fontsize=9)
            ax.tick_params(labelsize=7)
            cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02)
            cb.ax.tick_params(labelsize=7)
            cb.set_label("px", fontsize=8)
    fig.suptitle(f"pyvale 2-D DIC minus DICRaster ground truth (px) per subset, {bits}-bit images "
                 "(image pixels on the axes; colour scale per panel, at least +-0.001 px)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.975))
    fig.savefig(path, dpi=80)
    plt.close(fig)


GROUPS = (("render", "DICRaster render settings"), ("pattern", "speckle and quantisation"),
          ("dic", "pyvale settings"))


def bias_vs_shift(m, path):
    labels, groups = m["study_labels"], m["study_groups"]
    bias, std, sweep = m["study_bias"], m["study_std"], m["sweep"]
    fig, axes = plt.subplots(2, 3, figsize=(17, 9), sharex=True)
    colours = plt.get_cmap("tab10").colors
    for col, (group, title) in enumerate(GROUPS):
        members = [k for k in range(len(labels)) if groups[k] in ("all", group)]
        for n, k in enumerate(members):
            kw = dict(marker="o", ms=3, color="k" if k == 0 else colours[n % 10],
                      lw=2.5 if k == 0 else 1.2, label=str(labels[k]))
            axes[0, col].plot(sweep, bias[k], **kw)
            axes[1, col].plot(sweep, std[k], **kw)
        axes[0, col].set_title(title)
        axes[0, col].axhline(0, color="k", lw=0.5)
        axes[0, col].legend(fontsize=7, loc="best")
        axes[0, col].set_ylabel("bias u (px)")
        axes[1, col].set_ylabel("scatter (std) u (px)")
        axes[1, col].set_xlabel("imposed translation u (px)")
        for ax in axes[:, col]:
            ax.grid(True, alpha=0.3)
    fig.suptitle("Flat plate, 512 x 512 px, 16-bit unless noted, pyvale AFFINE subset 31: "
                 "one change from the baseline at a time")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(maps_path, out):
    with np.load(maps_path) as f:
        m = {k: f[k] for k in f.files}
    error_maps(m, os.path.join(out, "error_maps.png"), 16)
    error_maps(m, os.path.join(out, "error_maps_8bit.png"), 8)
    if len(m["study_labels"]):
        bias_vs_shift(m, os.path.join(out, "bias_vs_shift.png"))
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_errors.py MAPS.npz OUT_DIR")
    sys.exit(main(sys.argv[1], sys.argv[2]))
