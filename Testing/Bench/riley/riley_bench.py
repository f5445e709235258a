"""The riley-raster side of `dicraster-bench --compare-riley`.

Renders each case directory written by dicraster-bench (scene.json + .npy arrays) with
riley.raster() on one thread, times whole calls (median +- MAD over --runs, like the C++ side) and
appends one tab-separated line per case to --results:

    case  median_s  mad_s  max_abs_diff  rms_diff  coverage_mismatch  interior_max_abs_diff  riley_version

The image difference is against ours.npy after aligning conventions (see bench_riley.cpp and
README.md): same rays per pixel (our cx = (W-1)/2 is riley's W/2), pose converted to riley's
OpenGL-style camera, texture coordinates converted from texel-centre (ours, VTK/OpenGL) to
corner-aligned (riley). Run with the venv's python:
    build/riley-venv/bin/python riley_bench.py --runs 11 --results out.tsv [--alignment F] [--save-images] CASE_DIR...
dicraster-bench calls it once per case, right after timing its own render of the case, so that
both are timed under the same load on a shared machine.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

try:
    import riley
except ImportError as exc:  # the C++ side prints the note and skips
    print(f"  note: cannot import riley ({exc}); install it with: pip install riley-raster", file=sys.stderr)
    sys.exit(3)

try:
    from importlib.metadata import version

    RILEY_VERSION = version("riley-raster")
except Exception:  # noqa: BLE001 - the version is informative only
    RILEY_VERSION = "unknown"


def riley_euler(m: np.ndarray) -> tuple[float, float, float]:
    """(alpha_z, beta_y, gamma_x) with m = Rz(alpha) Ry(beta) Rx(gamma) (riley's rotation.zig)."""
    beta = -math.asin(max(-1.0, min(1.0, m[2, 0])))
    if abs(math.cos(beta)) > 1e-12:
        gamma = math.atan2(m[2, 1], m[2, 2])
        alpha = math.atan2(m[1, 0], m[0, 0])
    else:  # gimbal lock: put everything into gamma
        alpha = 0.0
        gamma = math.atan2(-m[1, 2], m[1, 1])
    return alpha, beta, gamma


def euler_matrix(a: float, b: float, g: float) -> np.ndarray:
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rx = np.array([[1, 0, 0], [0, math.cos(g), -math.sin(g)], [0, math.sin(g), math.cos(g)]])
    return rz @ ry @ rx


def riley_camera(scene: dict, centre: np.ndarray) -> riley.Camera:
    w, h = scene["width"], scene["height"]
    if abs(scene["cx"] - (w - 1) / 2) > 1e-12 or abs(scene["cy"] - (h - 1) / 2) > 1e-12:
        raise ValueError("riley's principal point is the sensor centre: need cx = (W-1)/2, cy = (H-1)/2")
    r = np.array(scene["R"], dtype=np.float64).reshape(3, 3)
    t = np.array(scene["t"], dtype=np.float64)
    # OpenCV (x right, y down, z forward) -> riley's OpenGL camera (y up, looking down -z).
    m = r.T @ np.diag([1.0, -1.0, -1.0])
    angles = riley_euler(m)
    if np.abs(euler_matrix(*angles) - m).max() > 1e-12:
        raise ValueError("pose conversion to riley's Euler angles failed")
    position = -r.T @ t
    # riley's pixel size and focal length only enter as f / pixel size (fx, fy in pixels).
    px = 1e-5
    return riley.Camera(
        pixels_num=(w, h),
        pixels_size=(px, px * scene["fx"] / scene["fy"]),
        pos_world=tuple(float(x) for x in position),
        rot_world=angles,
        # only |position - roi| enters riley's projection, and cancels; it must not be zero
        roi_cent_world=tuple(float(x) for x in centre),
        focal_length=scene["fx"] * px,
        sub_sample=scene["subsampling"],
    )


def riley_uv(uv: np.ndarray, tex_w: int, tex_h: int) -> np.ndarray:
    """Our texel-centre uv (texel i at (i + 1/2) / w) to riley's corner-aligned uv (i / (w - 1))."""
    out = np.empty_like(uv)
    out[:, 0] = (uv[:, 0] * tex_w - 0.5) / (tex_w - 1)
    out[:, 1] = (uv[:, 1] * tex_h - 0.5) / (tex_h - 1)
    return out


def riley_mesh(case: Path, scene: dict, naive_uv: bool = False) -> riley.Mesh:
    points = np.load(case / "points.npy")
    connect = np.load(case / "connectivity.npy").astype(np.uintp)
    mesh_type = getattr(riley.MeshType, scene["riley_mesh_type"])
    if scene["shader"] == "nodal":
        values = np.load(case / "values.npy")
        shader = riley.NodalShader(field=np.ascontiguousarray(values[None, :, None]), scaling_type=riley.ScaleStrategy.none)
    else:
        texture = np.load(case / "texture.npy")
        uv = np.load(case / "uv.npy")
        if not naive_uv:
            uv = riley_uv(uv, texture.shape[1], texture.shape[0])
        mode = {"direct": riley.TextureSampleMode.direct, "lut_lerp": riley.TextureSampleMode.lut_lerp,
                "lut": riley.TextureSampleMode.lut}[scene["evaluation"]]
        shader = riley.TextureShader(uvs=np.ascontiguousarray(uv), texture=texture[None, :, :],
                                     sample=riley.TextureSample.cubic_catmull_rom, sample_mode=mode,
                                     scaling_type=riley.ScaleStrategy.none)
    return riley.Mesh(mesh_type, np.ascontiguousarray(points), connect, None, shader)


def config() -> riley.RasterConfig:
    cfg = riley.RasterConfig(parallel=1, save_strategy=riley.SaveStrategy.memory)
    cfg.save_scaling = riley.ScaleStrategy.none
    cfg.report = riley.ReportMode.off
    cfg.background_value = 0.0
    return cfg


def median_mad(v: list[float]) -> tuple[float, float]:
    # the C++ side's definition: the upper median of an even count, MAD the same way
    s = sorted(v)
    med = s[len(s) // 2]
    d = sorted(abs(x - med) for x in s)
    return med, d[len(d) // 2]


def erode(mask: np.ndarray, steps: int) -> np.ndarray:
    out = mask.copy()
    for _ in range(steps):
        m = out.copy()
        m[1:, :] &= out[:-1, :]
        m[:-1, :] &= out[1:, :]
        m[:, 1:] &= out[:, :-1]
        m[:, :-1] &= out[:, 1:]
        out = m
    return out


def differences(ours: np.ndarray, theirs: np.ndarray) -> tuple[float, float, int, float]:
    """max |d| and RMS d where both cover, pixels covered by one only, and max |d| at least 2 px
    inside both coverages (away from silhouettes, where the two decide coverage differently)."""
    covered_ours, covered_theirs = ours != 0.0, theirs != 0.0
    both = covered_ours & covered_theirs
    d = (ours - theirs)[both]
    mismatch = int(np.count_nonzero(covered_ours != covered_theirs))
    if d.size == 0:
        return float("nan"), float("nan"), mismatch, float("nan")
    interior = erode(both, 2)
    inner = float(np.abs(ours - theirs)[interior].max()) if interior.any() else float("nan")
    return float(np.abs(d).max()), float(np.sqrt(np.mean(d * d))), mismatch, inner


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=11)
    ap.add_argument("--results", required=True)
    ap.add_argument("--alignment", help="also write the unaligned-convention check of the first texture case here")
    ap.add_argument("--save-images", action="store_true",
                    help="also write riley's image as riley.npy (float64) into each case directory")
    ap.add_argument("cases", nargs="+")
    args = ap.parse_args()
    checked_alignment = args.alignment is None
    with open(args.results, "a", encoding="utf-8") as out:
        for case_dir in args.cases:
            case = Path(case_dir)
            scene = json.loads((case / "scene.json").read_text())
            points = np.load(case / "points.npy")
            camera = riley_camera(scene, points.mean(axis=0))
            mesh = riley_mesh(case, scene)
            cfg = config()
            times = []
            image = None
            for _ in range(args.runs):
                t0 = time.perf_counter()
                image = riley.raster([mesh], [camera], cfg)
                times.append(time.perf_counter() - t0)
            theirs = np.asarray(image).reshape(-1, scene["height"], scene["width"])[0]
            if args.save_images:
                np.save(case / "riley.npy", np.ascontiguousarray(theirs, dtype=np.float64))
            ours = np.load(case / "ours.npy")
            maxd, rms, mismatch, inner = differences(ours, theirs)
            med, mad = median_mad(times)
            out.write(f"{scene['case']}\t{med:.9g}\t{mad:.9g}\t{maxd:.6g}\t{rms:.6g}\t{mismatch}\t{inner:.6g}\t{RILEY_VERSION}\n")
            out.flush()
            # What the differences look like with a convention left unaligned: the evidence that
            # the alignment is needed and right.
            if not checked_alignment and scene["shader"] == "texture":
                checked_alignment = True
                naive = np.asarray(riley.raster([riley_mesh(case, scene, naive_uv=True)], [camera], cfg))
                nmax, nrms, _, _ = differences(ours, naive.reshape(-1, scene["height"], scene["width"])[0])
                shifted = np.zeros_like(theirs)
                shifted[:, 1:] = theirs[:, :-1]
                smax, srms, _, _ = differences(ours[:, 1:], shifted[:, 1:])
                Path(args.alignment).write_text(
                    f"alignment check on {scene['case']} (riley-raster {RILEY_VERSION}): aligned max |d| {maxd:.3g} "
                    f"(RMS {rms:.3g}); uv left in the texel-centre convention: max |d| {nmax:.3g} (RMS {nrms:.3g}); "
                    f"riley's image shifted one pixel: max |d| {smax:.3g} (RMS {srms:.3g})\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
