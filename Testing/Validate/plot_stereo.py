"""The stereo figure of `make validate` (runs in the validation venv, which has matplotlib):

    python plot_stereo.py STEREO_MAPS.npz OUT_DIR

stereo_error_maps.png: per stereo case and renderer (rows), pyvale calculate_3d minus the FE truth
of the world displacement components x, y, z (mm) at each subset centre of camera 0's reference
image, and the strain error e_xx (microstrain) at the strain windows; the panels of one column
share a symmetric colour scale, so the renderers compare at a glance.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from plot_errors import grid_of  # noqa: E402  (the 2-D maps' subset grid; run from this folder)


def main(path, out):
    m = np.load(path)
    n = int(m["n"])
    fig, axes = plt.subplots(n, 4, figsize=(18, 2.6 * n), squeeze=False)
    # One colour scale per column and case group (rows of the same case share it).
    labels = [str(m[f"{i}_label"]) for i in range(n)]
    cases = [lab.split(":")[0] for lab in labels]
    for col in range(4):
        for case in dict.fromkeys(cases):
            rows = [i for i in range(n) if cases[i] == case]
            vals = []
            for i in rows:
                e = m[f"{i}_err"][:, col] if col < 3 else (
                    1e6 * m[f"{i}_strain_exx"] if f"{i}_strain_exx" in m else np.array([np.nan]))
                vals.append(e)
            lim = max(max((np.nanmax(np.abs(v)) if np.isfinite(v).any() else 0.0) for v in vals),
                      1e-4 if col < 3 else 1.0)
            for i, e in zip(rows, vals):
                ax = axes[i, col]
                if col < 3:
                    xs, ys, g = grid_of(m[f"{i}_ss_x"], m[f"{i}_ss_y"], e)
                elif f"{i}_win_x" in m:
                    xs, ys, g = grid_of(m[f"{i}_win_x"], m[f"{i}_win_y"], e)
                else:
                    ax.set_visible(False)
                    continue
                im = ax.imshow(g, extent=(xs[0], xs[-1], ys[-1], ys[0]), cmap="RdBu_r",
                               vmin=-lim, vmax=lim, interpolation="nearest")
                ax.set_title(f"{labels[i]}\n" + ("error x (mm)", "error y (mm)", "error z (mm)",
                                                  "strain error xx (microstrain)")[col],
                             fontsize=7)
                ax.tick_params(labelsize=6)
                fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02).ax.tick_params(labelsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stereo_error_maps.png"), dpi=56)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
