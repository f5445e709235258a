"""The stereo cases of `make validate`, the /usr/bin/python3 side: scenes rendered by
DICRaster through the demo's stereo rig, the scene handed to riley-raster, the finite-element
truth at the material points pyvale's subsets see, and the comparison.

Scenes (the demo's 20 deg rig, 500 mm standoff, 50 mm lenses, at half the demo's resolution:
1232 x 1028 px of 6.9 um, 0.069 mm per pixel at the standoff):

- plate with a hole (dicraster.platehole, Kirsch, quad8, Exodus read back with read_mesh):
  reference and full load;
- flat plate, 70 x 42 mm quad4 in z = 0: reference, a rigid out-of-plane translation (w = +0.5 mm
  towards the cameras) and a rigid out-of-plane rotation (2 deg about the world y axis, image up,
  through the plate centre: the plate ends move 1.2 mm in depth).

Each scene is rendered by DICRaster twice (speckle seeds 1 and 2: the engine's noise floor) and,
in the venv by dic_pyvale_3d.py, by riley-raster with seed 1's texture (the same mesh, texture
coordinates, Catmull-Rom kernel, SS = 2 and cameras). The same pyvale stereo engine
(pyvale.dic.calculate_3d, calibration read with pyvale.calib.loadtxt from the file
dicraster.calibration writes) measures all three; pyvale.strain.calculate_3d gives the strains.

Comparison, per subset that converged (temporal and stereo), in the world frame:
d_world = R0^T d_cam0 against the FE displacement at the material point under the subset centre
in camera 0's reference image (groundtruth.sample_subsets); the reconstructed reference point
X_world = R0^T (x_cam0 - t0) against that material point (the plate is flat: Z = 0); strains in
pyvale's surface basis (camera 0's x axis projected onto the surface, then normal x tangent)
against Green's strain of the exact displacement gradient (Kirsch's, or 0 for a rigid motion).
"""
import json
import math
import os

import numpy as np
from vtkmodules.util import numpy_support as ns

import dicraster
from dicraster import calibration, groundtruth, platehole

import scenes

SCALE = 0.5
STANDOFF_MM, STEREO_DEG = 500.0, 20.0
SEEDS = (20240531, 7919)
SPECKLE_PX, TEXELS_PER_PX = 4.5, 2.0
SUBSAMPLING, INTERPOLATION = 2, "CATMULL_ROM"
# One pyvale thread: with two its reliability-guided order varies from run to run, which moves
# the statistics by up to ~1e-3 um (measured with an "ours_repeat" rerun) and would decide the
# comparison of two renderers whose images agree to the grey level.
BITS = 16
DIC = dict(subset_size=21, subset_step=12, shape_function="AFFINE", correlation_criteria="ZNSSD",
           interpolation_routine="BSPLINE", max_displacement=16, num_threads=1)
STRAIN = dict(window_size=5, window_element=9, strain_formulation="GREEN")
RIGID_W_MM = 0.5
RIGID_ROT_DEG = 2.0
RILEY_TYPE = {9: "quad4", 23: "quad8", 28: "quad9", 5: "tri3opt", 22: "tri6"}
VARIANTS = ("ours", "riley", "ours_seed2")
VARIANT_LABEL = {"ours": "DICRaster", "riley": "riley-raster",
                 "ours_seed2": "DICRaster, speckle seed 2",
                 "ours_repeat": "DICRaster, pyvale rerun"}


def rig():
    w, h = (int(round(s * SCALE)) for s in (2464, 2056))
    return dicraster.stereo_rig(STANDOFF_MM, STEREO_DEG, image_size=(w, h),
                                focal_length_mm=scenes.FOCAL_MM,
                                pixel_size_mm=scenes.PIXEL_MM / SCALE)


def mm_per_px(cam):
    """The pixel footprint at the standoff: what a pixel equivalent of a displacement means."""
    return STANDOFF_MM / cam.GetIntrinsics()[0]


def rect_plate(width, height, nx, ny):
    """nx x ny quad4 elements over the width x height rectangle in z = 0, counter-clockwise seen
    from +z (the rig's side)."""
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid
    xs = np.linspace(-width / 2, width / 2, nx + 1)
    ys = np.linspace(-height / 2, height / 2, ny + 1)
    xx, yy = np.meshgrid(xs, ys)
    points = np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])
    m = nx + 1
    cells = np.array([[j * m + i, j * m + i + 1, (j + 1) * m + i + 1, (j + 1) * m + i]
                      for j in range(ny) for i in range(nx)], dtype=np.int64)
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(ns.numpy_to_vtk(points, deep=1))
    grid.SetPoints(pts)
    ca = vtkCellArray()
    ca.SetData(ns.numpy_to_vtkIdTypeArray(np.arange(0, cells.size + 1, 4, dtype=np.int64), deep=1),
               ns.numpy_to_vtkIdTypeArray(cells.ravel().copy(), deep=1))
    grid.SetCells(scenes.VTK_QUAD, ca)
    return grid, points


def rotation_y(deg):
    a = math.radians(deg)
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


class Scene:
    """A mesh source with time steps, its displacement array name, labels of the deformed
    frames, the exact in-plane displacement gradient (for the strain truth) and its outline."""

    def __init__(self, name, label, source, times, labels, grad, width, height):
        self.name, self.label, self.source, self.times = name, label, source, times
        self.labels, self.grad, self.width, self.height = labels, grad, width, height


def plate_hole_scene(workdir):
    plate = platehole.PlateWithHole(frames=2)
    path = platehole.write_exodus(os.path.join(workdir, "stereo_plate_with_hole_quad8.e"), plate,
                                  "quad8")
    source = dicraster.read_mesh(path)

    def grad(X, load):
        """Kirsch's in-plane displacement gradient (2 x 2 per point), central differences."""
        h = 1e-4
        g = np.zeros((len(X), 2, 2))
        for j in range(2):
            dX = np.zeros(2)
            dX[j] = h
            up = np.column_stack(platehole.kirsch_displacement(X[:, 0] + dX[0], X[:, 1] + dX[1],
                                                               plate, load))
            um = np.column_stack(platehole.kirsch_displacement(X[:, 0] - dX[0], X[:, 1] - dX[1],
                                                               plate, load))
            g[:, :, j] = (up - um) / (2 * h)
        return g
    times = list(dicraster.readers.time_steps_of(source))
    return Scene("platehole", "plate with hole", source, times,
                 [f"plate with hole, load {t:g}" for t in times[1:]], grad, plate.width,
                 plate.height)


def rigid_scene():
    width, height = 70.0, 42.0
    grid, points = rect_plate(width, height, 14, 8)
    Rr = rotation_y(RIGID_ROT_DEG)
    fields = [lambda p: np.zeros((len(p), 3)),
              lambda p: np.tile([0.0, 0.0, RIGID_W_MM], (len(p), 1)),
              lambda p: p @ Rr.T - p]
    source = scenes.History(grid, points, fields)
    return Scene("rigid", "flat plate, rigid motion", source, source.times(),
                 [f"rigid translation w = {RIGID_W_MM:g} mm",
                  f"rigid rotation {RIGID_ROT_DEG:g} deg about y"],
                 lambda X, load: np.zeros((len(X), 2, 2)), width, height)


def speckle_for(scene, cam, seed):
    """The demo's recipe (scenes.plate_speckle) with a chosen seed."""
    footprint = mm_per_px(cam)
    n = int(math.ceil(max(scene.width, scene.height) / (footprint / TEXELS_PER_PX)))
    texel_mm = max(scene.width, scene.height) / n
    return scenes.speckle(n, SPECKLE_PX * footprint / texel_mm, seed=seed)


def riley_arrays(scene, texture):
    """What riley needs, in the venv: reference points, connectivity (VTK order), the texture
    coordinates the DICRaster filter used (planar_texture_coordinates), the texture and the nodal
    displacement at every time."""
    tc = dicraster.planar_texture_coordinates(scene.source)
    disp = []
    for t in scene.times:
        tc.UpdateTimeStep(t)
        data = tc.GetOutputDataObject(0)
        disp.append(ns.vtk_to_numpy(data.GetPointData().GetArray(scenes.DISP)).astype(float))
    points, groups = groundtruth.mesh_of(data)
    if len(groups) != 1:
        raise RuntimeError("one element type per stereo scene expected")
    ct, _, conn = groups[0]
    uv = ns.vtk_to_numpy(data.GetPointData().GetArray("TCoords")).astype(float)[:, :2]
    img = texture.GetOutput()
    nx, ny, _ = img.GetDimensions()
    tex = ns.vtk_to_numpy(img.GetPointData().GetScalars()).astype(float).reshape(ny, nx)
    return dict(points=points, connectivity=np.asarray(conn, dtype=np.int64),
                riley_type=RILEY_TYPE[ct], uv=uv, texture=tex, disp=np.stack(disp))


def camera_dict(cam):
    fx, fy, cx, cy, skew = cam.GetIntrinsics()
    w, h = cam.GetImageSize()
    return dict(width=w, height=h, fx=fx, fy=fy, cx=cx, cy=cy, skew=skew,
                R=list(cam.GetRotation()), t=list(cam.GetTranslation()),
                subsampling=SUBSAMPLING)


def prepare(workdir, threads, seed_of, erode):
    """Renders every stereo scene with DICRaster (both seeds) and writes one .npz per scene for
    dic_pyvale_3d.py. Returns [(scene, npz path, cameras, roi)]."""
    cams = rig()
    cal = calibration.write_pyvale_calibration(os.path.join(workdir, "stereo_pyvale.csv"), *cams)
    out = []
    for scene in (plate_hole_scene(workdir), rigid_scene()):
        arrays, roi, float_ref = {}, None, []
        for key, seed in (("ours", SEEDS[0]), ("ours_seed2", SEEDS[1])):
            texture = speckle_for(scene, cams[0], seed)
            per_cam = []
            for ci, cam in enumerate(cams):
                images, mask = scenes.render(scene.source, texture, cam, scene.times,
                                             SUBSAMPLING, INTERPOLATION, threads)
                per_cam.append(np.stack([scenes.grey(im, BITS) for im in images]))
                if key == "ours":
                    float_ref.append(images[0])
                if ci == 0 and roi is None:
                    # Keep subsets 2 px inside the outline (pixels there mix specimen and
                    # background, and the outline moves), as in the 2-D cases.
                    roi = erode(mask, 2)
            arrays[f"images_{key}"] = np.stack(per_cam)  # 2 x T x h x w
            if key == "ours":
                riley = riley_arrays(scene, texture)
        path = os.path.join(workdir, f"stereo_{scene.name}.npz")
        np.savez(path, roi=roi, seed=seed_of(roi, DIC["subset_size"]),
                 settings=json.dumps(DIC), strain=json.dumps(STRAIN), calibration=cal,
                 cameras=json.dumps([camera_dict(c) for c in cams]), bits=BITS,
                 float_ref_ours=np.stack(float_ref),
                 **arrays, **{f"riley_{k}": v for k, v in riley.items()})
        out.append((scene, path, cams, roi))
    return out, cal


def result_path(path):
    return path[:-len(".npz")] + ".dic3d.npz"


def stats(e):
    e = e[np.isfinite(e)]
    if e.size == 0:
        return dict(bias=math.nan, std=math.nan, max=math.nan)
    return dict(bias=float(e.mean()), std=float(e.std()), max=float(np.abs(e).max()))


def surface_basis(cam0, normal_world):
    """pyvale's strain basis (strain.cpp compute_tangent_fit_coordinates) for a surface of
    normal `normal_world`: in camera 0's frame n (flipped to n_z > 0), t_x = e_x projected onto
    the surface, t_y = n x t_x; returned as world vectors (3 x 2: t_x, t_y)."""
    R0 = np.array(cam0.GetRotation()).reshape(3, 3)
    n = R0 @ np.asarray(normal_world, dtype=float)
    n /= np.linalg.norm(n)
    if n[2] < 0:
        n = -n
    tx = np.array([1.0, 0.0, 0.0]) - n * n[0]
    tx /= np.linalg.norm(tx)
    ty = np.cross(n, tx)
    return R0.T @ np.column_stack([tx, ty])


def evaluate(scene, cams, res, variant):
    """Rows (one per deformed frame) of the comparison of one variant's pyvale results."""
    cam0 = cams[0]
    R0 = np.array(cam0.GetRotation()).reshape(3, 3)
    t0 = np.array(cam0.GetTranslation())
    px = mm_per_px(cam0)
    ss = np.column_stack([res[f"{variant}_ss_x"], res[f"{variant}_ss_y"]]).astype(float)
    gt = groundtruth.sample_subsets(scene.source, cam0, ss, scenes.DISP, scene.times)
    X, U = gt["X"], gt["U"]  # n x 3, T x n x 3 (world)
    conv = res[f"{variant}_converged"].astype(bool)  # T x n (temporal and stereo)
    xyz = np.stack([res[f"{variant}_{c}"] for c in ("x", "y", "z")], axis=-1)  # T x n x 3
    uvw = np.stack([res[f"{variant}_{c}"] for c in ("u", "v", "w")], axis=-1)
    depth_cam0 = xyz[0, :, 2]
    rec = (xyz[0] - t0) @ R0  # R0^T (x - t0), row vectors
    ok0 = conv[0] & np.isfinite(X[:, 0]) & np.all(np.isfinite(rec), axis=1)
    rec_err = np.where(ok0[:, None], rec - X, np.nan)
    # Flatness: residual of a least-squares plane through the reconstructed points.
    A = np.column_stack([rec[ok0, 0], rec[ok0, 1], np.ones(ok0.sum())])
    coef, *_ = np.linalg.lstsq(A, rec[ok0, 2], rcond=None)
    plane_res = rec[ok0, 2] - A @ coef
    rows = []
    for k, label in enumerate(scene.labels, start=1):
        good = conv[k] & conv[0] & np.isfinite(U[k, :, 0]) & np.all(np.isfinite(uvw[k]), axis=1)
        d_world = uvw[k] @ R0  # R0^T d
        err = np.where(good[:, None], d_world - U[k], np.nan)
        row = dict(scene=scene.name, case=label, variant=variant, n=int(good.sum()),
                   n_total=int(len(good)), share=float(good.mean()),
                   depth_min=float(np.nanmin(depth_cam0[ok0])),
                   truth_max_mm=float(np.nanmax(np.abs(U[k]))),
                   rec_z=stats(rec_err[:, 2]), rec_xy=stats(np.hypot(rec_err[:, 0],
                                                                      rec_err[:, 1])),
                   flat_std=float(plane_res.std()), mm_per_px=px,
                   ss_x=ss[:, 0], ss_y=ss[:, 1], err=err, rec_err_z=rec_err[:, 2])
        for c, axis in enumerate("xyz"):
            row[f"d{axis}"] = stats(err[:, c])
        rows.append(row)
    # Strains: pyvale's window centres (reference pixels of camera 0) -> material points.
    wx, wy = res[f"{variant}_win_x"], res[f"{variant}_win_y"]
    if len(wx):
        gw = groundtruth.sample_subsets(scene.source, cam0, np.column_stack([wx, wy]),
                                        scenes.DISP, scene.times[:1])
        Xw = gw["X"]
        B = surface_basis(cam0, [0.0, 0.0, 1.0])[:2]  # in-plane world components, 2 x 2
        for k, row in enumerate(rows, start=1):
            load = scene.times[k] if scene.name == "platehole" else 0.0
            G = scene.grad(np.nan_to_num(Xw[:, :2]), load)
            F = np.eye(2) + G
            E = 0.5 * (np.einsum("nji,njk->nik", F, F) - np.eye(2))
            El = np.einsum("ia,nij,jb->nab", B, E, B)
            ok = np.isfinite(Xw[:, 0]) & res[f"{variant}_eps_valid"][k]
            for name, (a, b) in (("exx", (0, 0)), ("eyy", (1, 1)), ("exy", (0, 1))):
                got = res[f"{variant}_{name}"][k]
                e = np.where(ok & np.isfinite(got), got - El[:, a, b], np.nan)
                row[f"strain_{name}"] = stats(e)
                row[f"strain_{name}_truth_max"] = float(np.nanmax(np.abs(El[ok, a, b]))) \
                    if ok.any() else math.nan
                if name == "exx":
                    row["strain_err_exx"] = e
            row["win_x"], row["win_y"] = wx, wy
    return rows


def noise_floor(a, b):
    """Seed-to-seed change of each statistic (same renderer, same scene, another speckle)."""
    out = {}
    for key in ("dx", "dy", "dz", "rec_z", "strain_exx", "strain_eyy", "strain_exy"):
        if key in a and key in b:
            out[key] = dict(bias=abs(a[key]["bias"] - b[key]["bias"]),
                            std=abs(a[key]["std"] - b[key]["std"]))
    return out


def target(rows, repeat=()):
    """Per frame: ours against riley (|bias| and std no larger in any displacement component)
    and against the noise floor (the difference to riley within the seed-to-seed change); with
    `repeat` (pyvale rerun on our images), pyvale's own run-to-run change beside them."""
    by = {(r["case"], r["variant"]): r for r in list(rows) + list(repeat)}
    verdicts = []
    for case in dict.fromkeys(r["case"] for r in rows):
        o, ri, s2 = by[(case, "ours")], by[(case, "riley")], by[(case, "ours_seed2")]
        nf = noise_floor(o, s2)
        for key in ("dx", "dy", "dz"):
            le_bias = abs(o[key]["bias"]) <= abs(ri[key]["bias"])
            le_std = o[key]["std"] <= ri[key]["std"]
            in_bias = abs(o[key]["bias"] - ri[key]["bias"]) <= nf[key]["bias"]
            in_std = abs(o[key]["std"] - ri[key]["std"]) <= nf[key]["std"]
            rep = by.get((case, "ours_repeat"))
            rerun = None if rep is None else dict(bias=abs(o[key]["bias"] - rep[key]["bias"]),
                                                  std=abs(o[key]["std"] - rep[key]["std"]))
            verdicts.append(dict(case=case, comp=key, le_bias=le_bias, le_std=le_std,
                                 in_bias=in_bias, in_std=in_std, nf=nf[key],
                                 ours=o[key], riley=ri[key], rerun=rerun))
    return verdicts


def um(x):
    """mm -> um, signed, 3 decimals."""
    return f"{1e3 * x:+.3f}"


def tables(rows, verdicts, image_diff):
    px = rows[0]["mm_per_px"]
    out = ["## Stereo DIC: pyvale calculate_3d on both renderers' images", "",
           f"Demo rig at half resolution ({SCALE:g} x 2464 x 2056 px, {px:.4f} mm per pixel at "
           f"the {STANDOFF_MM:g} mm standoff), SS = {SUBSAMPLING}, Catmull-Rom, "
           f"{SPECKLE_PX:g} px speckles, {BITS}-bit, no noise. pyvale: {json.dumps(DIC)}; "
           f"strain {json.dumps(STRAIN)}. Errors in the world frame (d = R0^T d_cam0; x along "
           "the plate's length, y its width, z out of plane towards the cameras) against the FE "
           "displacement at the material point under each converged subset, in micrometres and, "
           f"in brackets, pixel equivalents (um / {1e3 * px:.1f} um, the pixel footprint at the "
           "standoff). Subsets: converged (temporal and stereo) / all in the ROI.", "",
           "| Case | Renderer | Subsets | Bias x | Std x | Bias y | Std y | Bias z | Std z "
           "| Max abs (um) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mx = max(r[k]["max"] for k in ("dx", "dy", "dz"))
        cells = " | ".join(f"{um(r[k]['bias'])} ({r[k]['bias'] / px:+.5f}) | "
                           f"{1e3 * r[k]['std']:.3f} ({r[k]['std'] / px:.4f})"
                           for k in ("dx", "dy", "dz"))
        out.append(f"| {r['case']} | {VARIANT_LABEL[r['variant']]} | {r['n']}/{r['n_total']} "
                   f"({100 * r['share']:.1f} %) | {cells} | {1e3 * mx:.2f} |")
    out += ["", "Reference shape (reconstructed from the reference pair; the plate is flat, "
            "Z = 0), um: Z of the reconstructed points (world), the mean in-plane distance from "
            "the material point the subset sees, the residual of a plane fitted through them; "
            "the smallest depth in camera 0's frame, mm (positive: pyvale's calibration sign is "
            "right).", "",
            "| Scene | Renderer | Bias Z | Std Z | Max abs Z | In-plane mean "
            "| Plane-fit residual std | Min depth (mm) |", "|---|---|---|---|---|---|---|---|"]
    seen = set()
    for r in rows:
        if (r["scene"], r["variant"]) in seen:
            continue
        seen.add((r["scene"], r["variant"]))
        out.append(f"| {r['scene']} | {VARIANT_LABEL[r['variant']]} | {um(r['rec_z']['bias'])} | "
                   f"{1e3 * r['rec_z']['std']:.2f} | {1e3 * r['rec_z']['max']:.2f} | "
                   f"{1e3 * r['rec_xy']['bias']:.2f} | {1e3 * r['flat_std']:.2f} | "
                   f"{r['depth_min']:.1f} |")
    out += ["", "Strain (pyvale.strain.calculate_3d, Green, in its surface basis) minus the "
            "exact Green strain at the window centre's material point, microstrain:", "",
            "| Case | Renderer | Max truth | Bias xx | Std xx | Bias yy | Std yy | Bias xy | "
            "Std xy |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "strain_exx" not in r:
            continue
        tm = max(r[f"strain_{n}_truth_max"] for n in ("exx", "eyy", "exy"))
        cells = " | ".join(f"{1e6 * r[f'strain_{n}']['bias']:+.1f} | "
                           f"{1e6 * r[f'strain_{n}']['std']:.1f}" for n in ("exx", "eyy", "exy"))
        out.append(f"| {r['case']} | {VARIANT_LABEL[r['variant']]} | {1e6 * tm:.0f} | {cells} |")
    out += ["", "Target, per displacement component, um. Noise floor: the change of "
            "the same statistic when DICRaster renders the same scene with another speckle seed "
            "(|seed 1 - seed 2|). \"<= riley\": DICRaster's |bias| and std no larger than "
            "riley-raster's, literally; \"within floor\": |DICRaster - riley| no larger than "
            "the noise floor, for both. pyvale rerun: the change of the statistic when pyvale "
            "measures DICRaster's same images once more (its threaded reliability-guided order).",
            "", "| Case | Comp | Bias ours / riley | Std ours / riley | Noise floor bias / std "
            "| Δ ours - riley bias / std | pyvale rerun Δ bias / std | <= riley | within floor |",
            "|---|---|---|---|---|---|---|---|---|"]
    for v in verdicts:
        o, ri, nf = v["ours"], v["riley"], v["nf"]
        out.append(f"| {v['case']} | {v['comp'][1]} | {um(o['bias'])} / {um(ri['bias'])} | "
                   f"{1e3 * o['std']:.3f} / {1e3 * ri['std']:.3f} | {1e3 * nf['bias']:.3f} / "
                   f"{1e3 * nf['std']:.3f} | {1e3 * (abs(o['bias']) - abs(ri['bias'])):+.4f} / "
                   f"{1e3 * (o['std'] - ri['std']):+.4f} | "
                   + (f"{1e3 * v['rerun']['bias']:.4f} / {1e3 * v['rerun']['std']:.4f} | "
                      if v["rerun"] else "- | ")
                   + f"{'yes' if v['le_bias'] and v['le_std'] else 'NO'} | "
                   f"{'yes' if v['in_bias'] and v['in_std'] else 'NO'} |")
    met_riley = all(v["le_bias"] and v["le_std"] for v in verdicts)
    met_floor = all(v["in_bias"] and v["in_std"] for v in verdicts)
    n_le = sum(int(v["le_bias"]) + int(v["le_std"]) for v in verdicts)
    worst = max(max(abs(v["ours"]["bias"]) - abs(v["riley"]["bias"]),
                    v["ours"]["std"] - v["riley"]["std"]) for v in verdicts)
    floor_min = min(min(v["nf"]["bias"], v["nf"]["std"]) for v in verdicts)
    out += ["", f"Target met: no larger than riley-raster in every component: "
            f"{'yes' if met_riley else 'NO'} (DICRaster's is the smaller or equal in {n_le} of "
            f"{2 * len(verdicts)} statistics; "
            + (f"where larger, by at most {1e3 * worst:.4f} um" if worst > 0 else "never larger")
            + f", against a smallest noise floor of {1e3 * floor_min:.4f} um); within the noise "
            f"floor: {'yes' if met_floor else 'NO'}.", ""]
    if image_diff:
        out += ["Image difference riley-raster - DICRaster, reference frame, same seed: inside "
                "the ROI, intensities (full scale 1) and 16-bit levels; in the whole image, "
                "16-bit levels (the outline, where the two decide coverage differently): "
                + "; ".join(f"{k}: max {v['float_max']:.1e} (RMS {v['float_rms']:.1e}), levels "
                            f"max {v['max']:.0f}; whole image max {v.get('max_image', 0):.0f} "
                            f"levels at {v.get('changed_image', 0)} pixels"
                            for k, v in image_diff.items()), ""]
    return "\n".join(out), met_riley, met_floor


def plain(r):
    return {k: v for k, v in r.items() if not isinstance(v, np.ndarray)}


def maps(rows):
    """Arrays for plot_stereo.py."""
    m = {"n": len(rows)}
    for i, r in enumerate(rows):
        m[f"{i}_label"] = f"{r['case']}: {VARIANT_LABEL[r['variant']]}"
        m[f"{i}_ss_x"], m[f"{i}_ss_y"] = r["ss_x"], r["ss_y"]
        m[f"{i}_err"] = r["err"]
        m[f"{i}_rec_z"] = r["rec_err_z"]
        if "win_x" in r:
            m[f"{i}_win_x"], m[f"{i}_win_y"] = r["win_x"], r["win_y"]
            m[f"{i}_strain_exx"] = r["strain_err_exx"]
    return m
