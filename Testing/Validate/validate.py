"""`make validate`: DICRaster's images measured by an independent DIC engine (pyvale's 2-D DIC).

    . build/env.sh && /usr/bin/python3 Testing/Validate/validate.py \
        --venv build/validate-venv --out build/validate

1. Renders, with DICRaster's Python API (scenes.py), ideal images (no sensor noise) of
   - a flat plate seen face-on (512 x 512 px): rigid translations of 0.1, 0.25, 0.5, 1.0 and
     2.5 px along u, uniform strains of 0.1 % and 1 % along u;
   - the bundled plate with a hole (Kirsch, quad8, Exodus) through camera 0 of the demo's 20 deg
     stereo rig at half its resolution (1232 x 1028 px), at half and full load;
   with the demo's render settings (SS = 2, Catmull-Rom, 4.5 px speckles, 2 texels per pixel),
   quantised to 8 and to 16 bits.
2. Runs pyvale.dic.calculate_2d (dic_pyvale.py, in the venv: a separate interpreter) on each.
3. Compares pyvale's displacement at each subset centre with dicraster.groundtruth.sample_subsets
   there (never with the images) and writes validation.md (the tables), results.json and, through
   plot_errors.py (venv: matplotlib), error_maps.png and bias_vs_shift.png.
4. The attribution study: the DIC bias against the sub-pixel shift (0.05 ... 0.5 px) for the
   baseline and with one setting changed at a time (sub-sampling, texture kernel, texels per
   pixel, speckle size, bit depth, pyvale's prefilter, subset size and shape function), split
   into the part that repeats every pixel and the part that repeats every half pixel.

Results and their explanation: Testing/Validate/README.md.

Exit status 0 when everything ran (the numbers are a report, not a pass/fail test); --check
makes it fail when a 16-bit flat-plate case's |bias| reaches --bias-limit px.
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scenes  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BASE_RENDER = dict(subsampling=2, interpolation="CATMULL_ROM", speckle_px=4.5, texels_per_px=2.0)
BASE_DIC = dict(subset_size=31, subset_step=10, shape_function="AFFINE",
                correlation_criteria="ZNSSD", interpolation_routine="BSPLINE",
                max_displacement=8, num_threads=2)
PLATE_DIC = dict(BASE_DIC, subset_size=21, subset_step=8)
FLAT_PX = 512
FLAT_MARGIN = 10
TRANSLATIONS = [0.1, 0.25, 0.5, 1.0, 2.5]
STRAINS = [0.001, 0.01]
SWEEP = [round(0.05 * k, 2) for k in range(1, 11)]
# The attribution study, one change from the baseline per row: (group, label, render, dic, bits).
# Groups: "render" (DICRaster's settings), "pattern" (speckle, quantisation), "dic" (pyvale's).
HQ = dict(subsampling=8, interpolation="QUINTIC_BSPLINE")
VARIANTS = [
    ("all", "baseline (SS 2, Catmull-Rom, 4.5 px, 2 texels/px, 16 bit)", {}, {}, 16),
    ("render", "SS = 1", dict(subsampling=1), {}, 16),
    ("render", "SS = 4", dict(subsampling=4), {}, 16),
    ("render", "SS = 8", dict(subsampling=8), {}, 16),
    ("render", "texture linear", dict(interpolation="LINEAR"), {}, 16),
    ("render", "texture quintic B-spline", dict(interpolation="QUINTIC_BSPLINE"), {}, 16),
    ("render", "SS = 8 and quintic B-spline", HQ, {}, 16),
    ("pattern", "1 texel per pixel", dict(texels_per_px=1.0), {}, 16),
    ("pattern", "4 texels per pixel", dict(texels_per_px=4.0), {}, 16),
    ("pattern", "speckle 3 px", dict(speckle_px=3.0), {}, 16),
    ("pattern", "speckle 8 px", dict(speckle_px=8.0), {}, 16),
    ("pattern", "8 bit", {}, {}, 8),
    ("dic", "pyvale prefilter off", {}, dict(image_filter_kernel=1), 16),
    ("dic", "pyvale prefilter off, SS = 8 and quintic B-spline", HQ,
     dict(image_filter_kernel=1), 16),
    ("dic", "pyvale prefilter off, speckle 8 px", dict(speckle_px=8.0),
     dict(image_filter_kernel=1), 16),
    ("dic", "pyvale subset 21", {}, dict(subset_size=21), 16),
    ("dic", "pyvale rigid shape function", {}, dict(shape_function="RIGID"), 16),
]


def harmonics(shifts, bias, orders=(1, 2, 3, 4)):
    """Least-squares amplitudes a_k of bias(d) = sum_k a_k sin(2 pi k d): a bias that repeats with
    the pixel (k = 1: the DIC interpolant's classic S-curve) and one that repeats every 1/k px
    (k = 2 at 2 texels per pixel: the texture kernel's error, which depends on where the
    sub-samples fall between texel centres)."""
    d = np.asarray(shifts, dtype=float)
    A = np.column_stack([np.sin(2 * np.pi * k * d) for k in orders])
    coef, *_ = np.linalg.lstsq(A, np.asarray(bias, dtype=float), rcond=None)
    return dict(zip(orders, coef))


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--venv", required=True, help="virtual environment with pyvale installed")
    p.add_argument("--out", default="build/validate", help="output directory")
    p.add_argument("--no-study", action="store_true", help="skip the attribution study")
    p.add_argument("--no-stereo", action="store_true",
                   help="skip the stereo cases (stereo.py, dic_pyvale_3d.py)")
    p.add_argument("--stereo-only", action="store_true",
                   help="the stereo cases only (no 2-D cases, no study)")
    p.add_argument("--check", action="store_true",
                   help="exit 1 when a 16-bit flat-plate |bias| reaches --bias-limit")
    p.add_argument("--bias-limit", type=float, default=0.01)
    p.add_argument("--threads", type=int, default=0, help="render threads (0: all cores)")
    return p.parse_args(argv)


class Case:
    """One reference image and its deformed images, the truth source and what the report needs."""

    def __init__(self, name, group, source, camera, times, images, roi, bits, dic, labels):
        self.name, self.group, self.source, self.camera = name, group, source, camera
        self.times, self.bits, self.dic, self.labels = times, bits, dic, labels
        self.ref = scenes.grey(images[0], bits)
        self.deformed = np.stack([scenes.grey(im, bits) for im in images[1:]])
        self.roi = roi


def erode(mask, r):
    """Binary erosion by a (2r + 1)^2 square, separably (NumPy only: the system Python may lack
    SciPy)."""
    out = mask.copy()
    for axis in (0, 1):
        for _ in range(r):
            m = out.copy()
            if axis == 0:
                m[1:] &= out[:-1]
                m[:-1] &= out[1:]
                m[0] = m[-1] = False
            else:
                m[:, 1:] &= out[:, :-1]
                m[:, :-1] &= out[:, 1:]
                m[:, 0] = m[:, -1] = False
            out = m
    return out


def flat_scene(render_opts, fields, threads):
    side_px = FLAT_PX + 88  # margin for 2.5 px translations and 1 % strain at the sensor edge
    texels = int(round(side_px * render_opts["texels_per_px"]))
    grid, points = scenes.square_plate(texels / render_opts["texels_per_px"] * scenes.mm_per_px())
    source = scenes.History(grid, points, [lambda p: np.zeros((len(p), 3))] + fields)
    texture = scenes.speckle(texels, render_opts["speckle_px"] * render_opts["texels_per_px"])
    camera = scenes.frontal_camera(FLAT_PX)
    images, mask = scenes.render(source, texture, camera, source.times(),
                                 render_opts["subsampling"], render_opts["interpolation"], threads)
    if not mask.all():
        raise RuntimeError("the flat plate does not fill the sensor")
    return source, camera, images, mask


def flat_cases(render_opts, dic, bits_list, fields, labels, name, group, threads):
    source, camera, images, mask = flat_scene(render_opts, fields, threads)
    # Subsets that touch the sensor's edge are off by up to 0.08 px (0.12 px at 1 % strain)
    # whatever the images: pyvale's Gaussian prefilter and B-spline run out of pixels there. A
    # specimen never fills a real sensor either: the ROI stops FLAT_MARGIN px short of the edges.
    roi = np.zeros_like(mask)
    roi[FLAT_MARGIN:-FLAT_MARGIN, FLAT_MARGIN:-FLAT_MARGIN] = True
    return [Case(f"{name}_{bits}bit", group, source, camera, source.times(), images, roi & mask,
                 bits, dic, labels) for bits in bits_list]


def plate_cases(workdir, threads, bits_list):
    source, camera, times, plate = scenes.plate_with_hole(workdir, scale=0.5, frames=3)
    texture = scenes.plate_speckle(plate, camera, BASE_RENDER["speckle_px"],
                                   BASE_RENDER["texels_per_px"])
    images, mask = scenes.render(source, texture, camera, times, BASE_RENDER["subsampling"],
                                 BASE_RENDER["interpolation"], threads)
    # Pixels at the outline mix specimen and background, and the outline moves: keep subsets
    # 2 px inside it.
    roi = erode(mask, 2)
    labels = [f"plate with hole, load {t:g}" for t in times[1:]]
    return [Case(f"platehole_{bits}bit", "plate", source, camera, times, images, roi, bits,
                 PLATE_DIC, labels) for bits in bits_list]


def seed_of(roi, subset_size):
    """pyvale's reliability-guided seed (x, y): a pixel whose whole subset is in the ROI, nearest
    to the point half-way between the ROI's centroid and its right edge (clear of the plate's
    hole, which is at the centroid)."""
    inner = erode(roi, subset_size // 2 + 1)
    ys, xs = np.nonzero(inner)
    if len(xs) == 0:
        raise RuntimeError("the ROI holds no whole subset")
    cx, cy = xs.mean(), ys.mean()
    tx = 0.5 * (cx + xs.max())
    k = np.argmin((xs - tx) ** 2 + (ys - cy) ** 2)
    return np.array([xs[k], ys[k]])


def write_case(case, workdir):
    path = os.path.join(workdir, f"{case.name}.npz")
    np.savez(path, ref=case.ref, deformed=case.deformed, roi=case.roi,
             seed=seed_of(case.roi, case.dic["subset_size"]), settings=json.dumps(case.dic))
    return path


def venv_env():
    """The environment for the venv's interpreter: without build/env.sh's PYTHONPATH, which would
    put ParaView's and DICRaster's modules in front of the venv's NumPy 2 and vtk."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}


def run_venv(venv, script, args, log):
    python = os.path.join(venv, "bin", "python")
    if not os.access(python, os.X_OK):
        raise SystemExit(f"error: no Python in the venv {venv} (make validate creates it)")
    with open(log, "w") as f:
        done = subprocess.run([python, os.path.join(HERE, script)] + args, env=venv_env(),
                              stdout=f, stderr=subprocess.STDOUT)
    if done.returncode != 0:
        with open(log) as f:
            tail = f.read()[-3000:]
        raise SystemExit(f"error: {script} failed (exit {done.returncode}); end of {log}:\n{tail}")


def evaluate(case, dic):
    """Per deformed frame: DIC - truth at pyvale's subset centres."""
    pixels = np.column_stack([dic["ss_x"], dic["ss_y"]])
    truth = scenes.truth(case.source, case.camera, pixels, case.times)[1:]  # T-1 x n x 2
    rows = []
    for k, label in enumerate(case.labels):
        good = dic["converged"][k] & np.isfinite(dic["u"][k]) & np.isfinite(truth[k, :, 0])
        eu = dic["u"][k] - truth[k, :, 0]
        ev = dic["v"][k] - truth[k, :, 1]
        e = np.column_stack([eu[good], ev[good]])
        rows.append(dict(case=label, bits=case.bits, group=case.group, n=int(good.sum()),
                         n_total=len(good), bias_u=float(e[:, 0].mean()),
                         bias_v=float(e[:, 1].mean()), std_u=float(e[:, 0].std()),
                         std_v=float(e[:, 1].std()),
                         max_abs=float(np.abs(e).max()),
                         truth_max=float(np.nanmax(np.abs(truth[k]))),
                         eu=np.where(good, eu, np.nan), ev=np.where(good, ev, np.nan),
                         ss_x=dic["ss_x"], ss_y=dic["ss_y"]))
        if case.group == "flat" and label.startswith("uniform strain"):
            x = dic["ss_x"][good]
            rows[-1]["eps"] = float(np.polyfit(x, truth[k, good, 0], 1)[0])
            rows[-1]["eps_dic"] = float(np.polyfit(x, dic["u"][k][good], 1)[0])
    return rows


def fmt(x):
    return f"{x:+.4f}" if abs(x) >= 5e-5 else f"{x:+.1e}"


def table(rows):
    lines = ["| Case | Bits | Subsets | Max truth (px) | Bias u (px) | Std u (px) | Bias v (px) "
             "| Std v (px) | Max abs error (px) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['bits']} | {r['n']}/{r['n_total']} | "
                     f"{r['truth_max']:.3f} | {fmt(r['bias_u'])} | {r['std_u']:.4f} | "
                     f"{fmt(r['bias_v'])} | {r['std_v']:.4f} | {r['max_abs']:.4f} |")
    return "\n".join(lines)


def study_table(study):
    head = ("| Variant | " + " | ".join(f"{s:g}" for s in SWEEP)
            + " | max abs bias | period 1 px: a1 | period 1/2 px: a2 | mean std |")
    lines = [head, "|---|" + "---|" * (len(SWEEP) + 4)]
    for label, rows in study:
        b = [r["bias_u"] for r in rows]
        a = harmonics(SWEEP, b)
        lines.append(f"| {label} | " + " | ".join(f"{v:+.4f}" for v in b)
                     + f" | {max(abs(v) for v in b):.4f} | {a[1]:+.4f} | {a[2]:+.4f} | "
                     f"{np.mean([r['std_u'] for r in rows]):.4f} |")
    return "\n".join(lines)


def strain_table(rows):
    """The strain pyvale's u gives (least-squares slope of u against the subset column) against
    the imposed one."""
    lines = ["| Case | Bits | Imposed strain | From pyvale's u | Error (microstrain) |",
             "|---|---|---|---|---|"]
    for r in rows:
        if "eps" not in r:
            continue
        lines.append(f"| {r['case']} | {r['bits']} | {r['eps']:.6f} | {r['eps_dic']:.6f} | "
                     f"{1e6 * (r['eps_dic'] - r['eps']):+.1f} |")
    return "\n".join(lines)


def stereo_cases(args, out, work):
    """The stereo cases: DICRaster renders (two speckle seeds), riley-raster
    renders and pyvale's stereo DIC in the venv, the comparison; writes stereo.md,
    stereo_results.json, stereo_maps.npz and stereo_error_maps.png. Returns (markdown, target
    met against riley-raster, target met against the noise floor)."""
    import stereo
    t0 = time.perf_counter()
    prepared, cal = stereo.prepare(work, args.threads, seed_of, erode)
    t_render = time.perf_counter() - t0
    print(f"stereo: rendered {len(prepared)} scenes x 2 cameras x 2 speckle seeds in "
          f"{t_render:.1f} s; riley-raster and pyvale calculate_3d (log: {out}/dic3d.log) ...",
          flush=True)
    run_venv(args.venv, "dic_pyvale_3d.py", [p for _, p, _, _ in prepared],
             os.path.join(out, "dic3d.log"))
    t_dic = time.perf_counter() - t0 - t_render
    rows, diffs, seconds = [], {}, {}
    for si, (scene, path, cams, _) in enumerate(prepared):
        with np.load(stereo.result_path(path)) as d:
            res = {k: d[k] for k in d.files}
        for vi, variant in enumerate(stereo.VARIANTS + ("ours_repeat",)):
            for fi, r in enumerate(stereo.evaluate(scene, cams, res, variant)):
                r["order"] = (si, fi, vi)
                rows.append(r)
            seconds[f"{scene.name} {variant}"] = float(res[f"{variant}_seconds"])
        for cam, dd in json.loads(str(res["riley_diff"])).items():
            diffs[f"{scene.name} {cam}"] = dd
        seconds[f"{scene.name} riley render"] = float(res["riley_render_seconds"])
        versions = (str(res["pyvale_version"]), str(res["riley_version"]))
    rows.sort(key=lambda r: r["order"])
    repeat = [r for r in rows if r["variant"] == "ours_repeat"]
    rows = [r for r in rows if r["variant"] != "ours_repeat"]
    verdicts = stereo.target(rows, repeat)
    text, met_riley, met_floor = stereo.tables(rows, verdicts, diffs)
    text = text.replace("## Stereo DIC: pyvale calculate_3d",
                        f"## Stereo DIC: pyvale {versions[0]} calculate_3d", 1)
    text += (f"\nriley-raster {versions[1]}. Calibration: {os.path.basename(cal)} "
             "(dicraster.calibration), read with pyvale.calib.loadtxt. Times: DICRaster "
             f"renders {t_render:.1f} s, venv (riley renders + pyvale) {t_dic:.1f} s; "
             + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()) + ".\n")
    with open(os.path.join(out, "stereo.md"), "w") as f:
        f.write(text)
    with open(os.path.join(out, "stereo_results.json"), "w") as f:
        json.dump(dict(pyvale=versions[0], riley=versions[1],
                       rows=[{k: v for k, v in stereo.plain(r).items() if k != "order"}
                             for r in rows],
                       target=[{k: (bool(v) if isinstance(v, (bool, np.bool_)) else v)
                                for k, v in t.items()} for t in verdicts],
                       target_met_riley=bool(met_riley), target_met_noise_floor=bool(met_floor),
                       image_difference=diffs), f, indent=1)
    np.savez(os.path.join(out, "stereo_maps.npz"), **stereo.maps(rows))
    run_venv(args.venv, "plot_stereo.py", [os.path.join(out, "stereo_maps.npz"), out],
             os.path.join(out, "plot_stereo.log"))
    return text, met_riley, met_floor


def main(argv=None):
    args = parse(argv)
    out = os.path.abspath(args.out)
    work = os.path.join(out, "cases")
    os.makedirs(work, exist_ok=True)
    t0 = time.perf_counter()
    if args.stereo_only:
        text, _, _ = stereo_cases(args, out, work)
        print(text)
        print(f"files: {out}/stereo.md stereo_results.json stereo_error_maps.png")
        print(f"time: {time.perf_counter() - t0:.1f} s")
        return 0

    cases = []
    fields = [scenes.translation(d) for d in TRANSLATIONS] + \
        [scenes.uniaxial_strain(e) for e in STRAINS]
    labels = [f"translation {d:g} px" for d in TRANSLATIONS] + \
        [f"uniform strain {100 * e:g} %" for e in STRAINS]
    cases += flat_cases(BASE_RENDER, BASE_DIC, (8, 16), fields, labels, "flat", "flat",
                        args.threads)
    cases += plate_cases(work, args.threads, (8, 16))
    study_cases = []
    if not args.no_study:
        sweep_fields = [scenes.translation(d) for d in SWEEP]
        sweep_labels = [f"shift {d:g}" for d in SWEEP]
        for i, (_, label, r, d, bits) in enumerate(VARIANTS):
            study_cases += [(label, c) for c in flat_cases(
                dict(BASE_RENDER, **r), dict(BASE_DIC, **d), (bits,), sweep_fields,
                sweep_labels, f"study{i:02d}", "study", args.threads)]
    t_render = time.perf_counter() - t0
    print(f"rendered {len(cases) + len(study_cases)} cases in {t_render:.1f} s", flush=True)

    all_cases = cases + [c for _, c in study_cases]
    paths = [write_case(c, work) for c in all_cases]
    t1 = time.perf_counter()
    print(f"pyvale 2-D DIC on {len(paths)} cases (log: {out}/dic.log) ...", flush=True)
    run_venv(args.venv, "dic_pyvale.py", paths, os.path.join(out, "dic.log"))
    t_dic = time.perf_counter() - t1

    rows, dic_seconds, version = [], 0.0, "?"
    results = {}
    for c, p in zip(all_cases, paths):
        with np.load(p[:-len(".npz")] + ".dic.npz") as d:
            dic = {k: d[k] for k in d.files}
        dic_seconds += float(dic["seconds"])
        version = str(dic["pyvale_version"])
        results[c.name] = evaluate(c, dic)
    for c in cases:
        rows += results[c.name]
    rows.sort(key=lambda r: (r["group"] != "flat", r["bits"] != 16))
    study = [(label, results[c.name]) for label, c in study_cases]
    t_eval = time.perf_counter() - t1 - t_dic

    flat = [c for c in cases if c.group == "flat"][0]
    plate = [c for c in cases if c.group == "plate"][0]
    md = [f"# DICRaster images measured by pyvale {version} 2-D DIC",
          "",
          f"Ideal images (no noise). Flat plate: {FLAT_PX} x {FLAT_PX} px, face-on camera; "
          f"plate with hole: {plate.ref.shape[1]} x {plate.ref.shape[0]} px, demo rig camera 0. "
          "Render: SS = 2, Catmull-Rom texture, 4.5 px speckles, 2 texels per pixel. "
          f"pyvale: {json.dumps(BASE_DIC)} (plate: subset {PLATE_DIC['subset_size']}, step "
          f"{PLATE_DIC['subset_step']}), ROI = the specimen (plate: eroded 2 px). Error = pyvale "
          "- dicraster.groundtruth.sample_subsets at the subset centre, over converged subsets; "
          "u along image columns, v along rows.",
          "",
          "Bias = mean error, std = its standard deviation over the subsets (the scatter), "
          "max abs = the largest |error| of either component. The 1 px translation is an exact "
          "1-pixel shift of the reference image (2 texels), so pyvale's error there is zero.",
          "",
          table(rows), "",
          "Strain from a straight-line fit of pyvale's u against the subset column:", "",
          strain_table(rows), ""]
    if study:
        md += ["## Bias u (px) against the sub-pixel shift u (px), one change at a time", "",
               "Flat plate, 16 bit unless said, pyvale settings as above unless said. a1, a2: "
               "least-squares amplitudes of bias(d) = a1 sin(2 pi d) + a2 sin(4 pi d) + "
               "a3 sin(6 pi d) + a4 sin(8 pi d): a1 repeats with the pixel (the DIC "
               "interpolant's classic S-curve), a2 every half pixel (at 2 texels per pixel: the "
               "texture kernel's error, which depends on where the sub-samples fall between "
               "texel centres). Mean std: the scatter averaged over the shifts.", "",
               study_table(study), ""]
    md += [f"Times: render {t_render:.1f} s, DIC {t_dic:.1f} s (pyvale's own {dic_seconds:.1f} s), "
           f"evaluation {t_eval:.1f} s.", ""]
    if not args.no_stereo:
        md += [stereo_cases(args, out, work)[0]]
    with open(os.path.join(out, "validation.md"), "w") as f:
        f.write("\n".join(md))

    def plain(r):
        return {k: v for k, v in r.items() if not isinstance(v, np.ndarray)}
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(dict(pyvale=version, cases=[plain(r) for r in rows],
                       study=[dict(variant=label, sweep=SWEEP, rows=[plain(r) for r in rs])
                              for label, rs in study]), f, indent=1)
    maps = {}
    for i, r in enumerate(rows):
        for key in ("eu", "ev", "ss_x", "ss_y"):
            maps[f"{i}_{key}"] = r[key]
        maps[f"{i}_label"] = f"{r['case']}, {r['bits']} bit"
        maps[f"{i}_bits"] = r["bits"]
    maps["n"] = len(rows)
    maps["sweep"] = np.array(SWEEP)
    maps["study_labels"] = np.array([label for label, _ in study])
    maps["study_groups"] = np.array([v[0] for v in VARIANTS][:len(study)])
    maps["study_bias"] = np.array([[r["bias_u"] for r in rs] for _, rs in study]) \
        if study else np.zeros((0, len(SWEEP)))
    maps["study_std"] = np.array([[r["std_u"] for r in rs] for _, rs in study]) \
        if study else np.zeros((0, len(SWEEP)))
    np.savez(os.path.join(out, "maps.npz"), **maps)
    run_venv(args.venv, "plot_errors.py", [os.path.join(out, "maps.npz"), out],
             os.path.join(out, "plot.log"))

    print("\n".join(md))
    print(f"files: {out}/validation.md results.json error_maps.png error_maps_8bit.png"
          + (" bias_vs_shift.png" if study else "")
          + ("" if args.no_stereo else " stereo.md stereo_results.json stereo_error_maps.png"))
    print(f"time: {time.perf_counter() - t0:.1f} s")
    if args.check:
        bad = [r for r in rows if r["group"] == "flat" and r["bits"] == 16
               and max(abs(r["bias_u"]), abs(r["bias_v"])) >= args.bias_limit]
        if bad:
            print(f"--check: |bias| >= {args.bias_limit} px in: "
                  + ", ".join(r["case"] for r in bad), file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
