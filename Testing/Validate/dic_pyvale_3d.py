"""The venv side of the stereo cases of `make validate` (stereo.py has the scenes): renders each
scene with riley-raster (pyvale depends on it, so it is in the same venv), then measures the three
image sets (DICRaster, riley-raster, DICRaster with another speckle seed) with the same pyvale
stereo engine and its strain module:

    python dic_pyvale_3d.py SCENE.npz [SCENE.npz ...]

writes SCENE.dic3d.npz beside each. Per variant V (ours, riley, ours_seed2): V_ss_x, V_ss_y (n,
subset centres in camera 0's reference image), V_converged (T x n: temporal and stereo both
converged; frame 0 is the reference pair's reconstruction), V_x, V_y, V_z (T x n, the point in
camera 0's frame, mm), V_u, V_v, V_w (T x n, its displacement there), V_win_x, V_win_y (m, strain
window centres), V_exx, V_eyy, V_exy (T x m, Green strain in pyvale's surface basis),
V_eps_valid (T x m), V_seconds (ours_repeat: pyvale rerun on ours' images, its
repeatability); riley_render_seconds; riley_diff (JSON: riley - ours per camera at seed 1, grey
levels in the ROI, and of the reference intensities before quantisation, full scale 1);
pyvale_version, riley_version.

The pyvale calibration comes from the file dicraster.calibration wrote, read with
pyvale.calib.loadtxt (the scene's `calibration`).
"""
import json
import os
import sys
import tempfile
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Bench", "riley"))


def grey(values, bits):
    """dicraster.to_grey_levels(values, bits, None, 1.0): floor(clamp(v, 0, 1) M + 1/2)."""
    top = float(2**bits - 1)
    g = np.floor(np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0) * top + 0.5)
    return g.astype(np.uint8 if bits == 8 else np.uint16)


def render_riley(case):
    import riley
    import riley_bench as rb
    cams = json.loads(str(case["cameras"]))
    points = case["riley_points"]
    tex = np.ascontiguousarray(case["riley_texture"], dtype=np.float64)
    uv = rb.riley_uv(case["riley_uv"], tex.shape[1], tex.shape[0])
    conn = np.ascontiguousarray(case["riley_connectivity"]).astype(np.uintp)
    mesh_type = getattr(riley.MeshType, str(case["riley_riley_type"]))
    cfg = rb.config()
    cfg.parallel = 2
    disp = case["riley_disp"]
    out, floats = [], []
    for cam in cams:
        camera = rb.riley_camera(cam, points.mean(axis=0))
        frames = []
        for k in range(len(disp)):
            shader = riley.TextureShader(uvs=np.ascontiguousarray(uv), texture=tex[None, :, :],
                                         sample=riley.TextureSample.cubic_catmull_rom,
                                         sample_mode=riley.TextureSampleMode.direct,
                                         scaling_type=riley.ScaleStrategy.none)
            mesh = riley.Mesh(mesh_type, np.ascontiguousarray(points + disp[k]), conn, None,
                              shader)
            image = np.asarray(riley.raster([mesh], [camera], cfg))
            image = image.reshape(-1, cam["height"], cam["width"])[0]
            if k == 0:
                floats.append(image.astype(np.float64))
            frames.append(grey(image, int(case["bits"])))
        out.append(np.stack(frames))
    return np.stack(out), np.stack(floats)


def frame_order(files):
    """pyvale's result files in frame order: the reference pair's (<prefix>ref_img) first, then
    the deformed frames (<prefix>def_img_0000, ...); a plain sort would put "def" before "ref"."""
    ref = [f for f in files if "ref_img" in f.name]
    rest = sorted(f for f in files if "ref_img" not in f.name)
    if len(ref) != 1:
        raise RuntimeError(f"expected one reference result file, got {[f.name for f in files]}")
    return ref + rest


def run_stereo(images, case, calib, workdir):
    """calculate_3d on images (2 x T x h x w) and strain.calculate_3d on its results."""
    from pyvale import dic, strain
    settings = json.loads(str(case["settings"]))
    out = Path(workdir)
    t0 = time.perf_counter()
    dic.calculate_3d(reference=[images[0, 0], images[1, 0]],
                     deformed=[images[0, 1:], images[1, 1:]], roi_mask=case["roi"],
                     calibration=calib, seed=[int(v) for v in case["seed"]],
                     output_basepath=str(out), output_prefix="dic3d_", output_delimiter=",",
                     output_below_threshold=True, print_level=0, **settings)
    seconds = time.perf_counter() - t0
    files = frame_order(list(out.glob("dic3d_*.csv")))
    T = images.shape[1]
    if len(files) != T:
        raise RuntimeError(f"pyvale wrote {len(files)} stereo result files for {T} frames "
                           "(reference + deformed)")
    res = dic.import_3d(data=files, delimiter=",", binary=False, layout="column",
                        print_level=0)
    st = res.stereo
    conv = np.asarray(st.converged).reshape(T, -1).astype(bool)
    conv[1:] &= np.asarray(res.converged).reshape(T, -1)[1:].astype(bool)
    r = dict(ss_x=np.asarray(res.ss_x).ravel().astype(float),
             ss_y=np.asarray(res.ss_y).ravel().astype(float), converged=conv, seconds=seconds)
    for name, arr in (("x", st.x_mm), ("y", st.y_mm), ("z", st.z_mm), ("u", st.u_mm),
                      ("v", st.v_mm), ("w", st.w_mm)):
        r[name] = np.asarray(arr, dtype=float).reshape(T, -1)
    sdir = out / "strain"
    sdir.mkdir()
    strain_settings = json.loads(str(case["strain"]))
    # In the files' sorted order: pyvale 2026.10.2's strain.calculate_3d names its output files
    # after the sorted input names but computes them in the order given, so any other order
    # would write the deformed frame's strain under the reference frame's name.
    strain.calculate_3d(data=sorted(str(f) for f in files), input_delimiter=",",
                        output_basepath=str(sdir), output_prefix="strain_", output_delimiter=",",
                        num_threads=1, print_level=0, **strain_settings)
    sfiles = frame_order(list(sdir.glob("strain_*.csv")))
    if len(sfiles) != T:
        raise RuntimeError(f"pyvale wrote {len(sfiles)} strain files for {T} frames")
    s = strain.import_3d(data=sfiles, layout="column", delimiter=",")
    wx, wy = np.asarray(s.window_x), np.asarray(s.window_y)
    r["win_x"] = (wx[0] if wx.ndim > 1 else wx).ravel().astype(float)
    r["win_y"] = (wy[0] if wy.ndim > 1 else wy).ravel().astype(float)
    for name, arr in (("exx", s.eps_xx), ("eyy", s.eps_yy), ("exy", s.eps_xy)):
        r[name] = np.asarray(arr, dtype=float).reshape(T, -1)
    r["eps_valid"] = np.isfinite(r["exx"]) & np.isfinite(r["eyy"]) & np.isfinite(r["exy"])
    return r


def main(case_path):
    import pyvale
    from pyvale import calib as pcalib
    case = np.load(case_path)
    calib = pcalib.loadtxt(str(case["calibration"]))
    t0 = time.perf_counter()
    riley_images, riley_float = render_riley(case)
    images = {"ours": case["images_ours"], "riley": riley_images,
              "ours_seed2": case["images_ours_seed2"]}
    t_riley = time.perf_counter() - t0
    roi = case["roi"]
    diff = {}
    for c in range(2):
        d = images["riley"][c, 0].astype(float) - images["ours"][c, 0].astype(float)
        f = riley_float[c] - case["float_ref_ours"][c]
        diff[f"cam{c}"] = dict(max=float(np.abs(d[roi]).max()), max_image=float(np.abs(d).max()),
                               changed_image=int(np.count_nonzero(d)),
                               rms=float(np.sqrt(np.mean(d[roi] ** 2))),
                               float_max=float(np.abs(f[roi]).max()),
                               float_rms=float(np.sqrt(np.mean(f[roi] ** 2))))
    out = dict(pyvale_version=pyvale.__version__, riley_version=version("riley-raster"),
               riley_diff=json.dumps(diff), riley_render_seconds=t_riley)
    # "ours_repeat": pyvale once more on DICRaster's seed-1 images, the engine's run-to-run
    # repeatability (its reliability-guided order is threaded), which bounds how closely two
    # renderers' figures can agree.
    images["ours_repeat"] = images["ours"]
    for variant, ims in images.items():
        with tempfile.TemporaryDirectory(prefix="dicraster-pyvale3d-") as work:
            r = run_stereo(ims, case, calib, work)
        for k, v in r.items():
            out[f"{variant}_{k}"] = v
        print(f"{os.path.basename(case_path)} {variant}: {r['converged'][-1].mean():.3f} "
              f"converged, {r['seconds']:.1f} s", flush=True)
    np.savez(case_path[:-len(".npz")] + ".dic3d.npz", **out)
    return 0


if __name__ == "__main__":
    if len(sys.argv) < 2 or not all(a.endswith(".npz") for a in sys.argv[1:]):
        sys.exit("usage: dic_pyvale_3d.py SCENE.npz [SCENE.npz ...]")
    for path in sys.argv[1:]:
        main(path)
    sys.exit(0)
