"""bench_filter.py: the product path's benchmark, beside dicraster-bench's Core one.

The scenes of dicraster-bench's Benchmarks 1, 3 and 4 (Testing/Bench/README.md) rendered through
vtkDICRasterFilter, as a user of the VTK module or ParaView gets them: a vtkUnstructuredGrid (and
a vtkImageData texture) in, a vtkMultiBlockDataSet of vtkImageData out. Each run re-executes the
filter (Modified() on the input mesh, then Update()); the time is split into input conversion
(VTK -> Core), render (Core) and output (Core image -> vtkImageData) with the filter's own
GetLastConversionSeconds() / GetLastRenderSeconds() / GetLastOutputSeconds(), and riley-raster
(the reference renderer, PyPI riley-raster in a venv) renders the same scene right after each of
our cases, in the same run. Every time is median +- MAD over the runs.

    . build/env.sh && /usr/bin/python3 Testing/Bench/bench_filter.py --interpreter both \\
        --riley-venv build/riley-venv --scenes build/bench-out/riley --json build/bench-filter.json

Three roles, one file:
  driver  (default) runs one child per interpreter (/usr/bin/python3, pvbatch), in turn, and
          merges their JSON;
  child   (--child python3|pvbatch) imports ParaView's VTK and dicraster, times, prints the tables;
  worker  (--riley-worker, run by the riley venv's python) renders cases with riley.raster(),
          using riley/riley_bench.py's convention alignment; it talks to the child over a pipe.

Scenes: with --scenes DIR (the directory `dicraster-bench --compare-riley --out D` writes as
D/riley, one sub-directory per case: scene.json and .npy arrays) Benchmarks 1 and 3 load exactly
the scenes Core's benchmark rendered, and our image is also compared with Core's (ours.npy there).
Cases not found there, Benchmark 4 (never exported) and any run with --size are generated here by
Python ports of bench_common.hpp / bench_raster.cpp / bench_dic.cpp's generators; when both
exist, the generated scene is checked against the exported one.
"""

from __future__ import annotations

import argparse
import datetime
import fnmatch
import json
import math
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

try:
    import numpy as np
except ImportError:  # a riley venv without NumPy: the worker says so in one line
    np = None

SCRIPT = Path(os.path.abspath(globals().get("__file__", sys.argv[0])))
HERE = SCRIPT.parent
REPO = HERE.parent.parent
RILEY_DIR = HERE / "riley"
PROTOCOL = "@@bench_filter "  # prefix of the worker's answers on its stdout

# ----------------------------------------------------------------------------------------------
# Statistics (the C++ side's definitions: upper median of an even count, MAD the same way)


def median_mad(values):
    s = sorted(values)
    med = s[len(s) // 2]
    d = sorted(abs(x - med) for x in s)
    return med, d[len(d) // 2]


def ratio_error(num, num_mad, den, den_mad):
    """num / den and its error from the two MADs (relative errors added in quadrature)."""
    r = num / den
    return r, r * math.hypot(num_mad / num if num else 0.0, den_mad / den if den else 0.0)


# ----------------------------------------------------------------------------------------------
# Scene generators: Python ports of bench_common.hpp, bench_raster.cpp, bench_ablation.cpp and
# bench_dic.cpp, operation for operation (the same rounding), so that the generated scenes are
# those dicraster-bench renders. Checked against its export when --scenes has the case.

SENSOR_W, SENSOR_H = 1600, 1000
FOCAL_PX = 50e-3 / 5.3e-6
VTK_CELL = {"tri3": 5, "quad4": 9, "tri6": 22, "quad8": 23, "quad9": 28}
NODES = {"tri3": 3, "quad4": 4, "tri6": 6, "quad8": 8, "quad9": 9}
RILEY_TYPE = {"tri3": "tri3opt", "tri6": "tri6", "quad4": "quad4", "quad8": "quad8", "quad9": "quad9"}
QUADRATIC = ("tri6", "quad8", "quad9")
SHADER_NAME = {"nodal": "nodal interp.", "crdirect": "Catmull-Rom direct", "crlutlerp": "Catmull-Rom LUT-lerp"}

_speckles: dict = {}


def speckle(n, seed):
    """bench::speckle(n, seed): random smooth dots on 40, texels rounded, as an (n, n) array whose
    row j is the texture's row j (t = (j + 1/2) / n). std::mt19937(seed) is NumPy's legacy MT19937
    seeding; std::uniform_real_distribution<double>(0, n) is libstdc++'s generate_canonical: two
    32-bit draws g1 + g2 2^32, over 2^64, times n."""
    key = (n, seed)
    if key in _speckles:
        return _speckles[key]
    dots = n * n // 40
    raw = np.random.RandomState(seed).randint(0, 2**32, size=4 * dots, dtype=np.uint32).astype(np.float64)
    canon = (raw[0::2] + raw[1::2] * 4294967296.0) / 18446744073709551616.0
    canon = np.where(canon >= 1.0, np.nextafter(1.0, 0.0), canon)
    pos = canon * n
    cx, cy = pos[0::2], pos[1::2]
    r = 2.5
    t = np.full(n * n, 40.0)
    i0 = np.maximum(0, np.trunc(cx - 2 * r).astype(np.int64))
    j0 = np.maximum(0, np.trunc(cy - 2 * r).astype(np.int64))
    i1 = np.minimum(n, np.trunc(cx + 2 * r).astype(np.int64) + 1)
    j1 = np.minimum(n, np.trunc(cy + 2 * r).astype(np.int64) + 1)
    # Dots are painted in layers in which no two share a window origin, so that within a layer and
    # a window offset every texel index occurs once and t[idx] = max(t[idx], w) is exact; max is
    # commutative, so the order of the dots does not matter.
    origin = j0 * n + i0
    order = np.argsort(origin, kind="stable")
    sorted_key = origin[order]
    first = np.r_[True, sorted_key[1:] != sorted_key[:-1]]
    group_start = np.maximum.accumulate(np.where(first, np.arange(dots), 0))
    layer = np.empty(dots, dtype=np.int64)
    layer[order] = np.arange(dots) - group_start
    for lay in range(int(layer.max()) + 1):
        sel = layer == lay
        lcx, lcy, li0, lj0, li1, lj1 = cx[sel], cy[sel], i0[sel], j0[sel], i1[sel], j1[sel]
        for dj in range(int(4 * r) + 2):
            for di in range(int(4 * r) + 2):
                i, j = li0 + di, lj0 + dj
                ok = (i < li1) & (j < lj1)
                if not ok.any():
                    continue
                i, j = i[ok], j[ok]
                d = np.hypot(i + 0.5 - lcx[ok], j + 0.5 - lcy[ok])
                w = 0.5 * (1.0 - np.tanh((d - r) / 0.7))
                idx = j * n + i
                t[idx] = np.maximum(t[idx], 40.0 + 180.0 * w)
    t = np.floor(t + 0.5)  # std::round for these positive values
    tex = t.reshape(n, n).astype(np.uint8)
    _speckles[key] = tex
    return tex


def _normalized(v):
    # Eigen's normalized() of a Vec3: v / sqrt((x^2 + y^2) + z^2), the order that reproduces
    # dicraster-bench's exported cube-spheres bit for bit
    return v / math.sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def structured_patch(etype, nx, ny, place):
    """bench::structuredPatch: points (list of 3-tuples), connectivity (flat), uv (s, t) per node."""
    step = 2 if etype in QUADRATIC else 1
    lx, ly = step * nx + 1, step * ny + 1
    ids = {}
    points, uv = [], []
    for j in range(ly):
        for i in range(lx):
            if etype == "quad8" and i % 2 == 1 and j % 2 == 1:
                continue  # quad8 has no centre node
            s, t = i / (lx - 1), j / (ly - 1)
            ids[(i, j)] = len(points)
            points.append(tuple(place(s, t)))
            uv.append((s, t))
    k = []
    for cj in range(ny):
        for ci in range(nx):
            i, j, e = step * ci, step * cj, step
            a, b, c, d = ids[(i, j)], ids[(i + e, j)], ids[(i + e, j + e)], ids[(i, j + e)]
            if etype == "tri3":
                k += [a, b, c, a, c, d]
            elif etype == "quad4":
                k += [a, b, c, d]
            elif etype == "tri6":
                ab, bc, ac = ids[(i + 1, j)], ids[(i + 2, j + 1)], ids[(i + 1, j + 1)]
                cd, da = ids[(i + 1, j + 2)], ids[(i, j + 1)]
                k += [a, b, c, ab, bc, ac, a, c, d, ac, cd, da]
            else:
                k += [a, b, c, d, ids[(i + 1, j)], ids[(i + 2, j + 1)], ids[(i + 1, j + 2)], ids[(i, j + 1)]]
                if etype == "quad9":
                    k.append(ids[(i + 1, j + 1)])
    return points, k, uv


def paper_camera(width=SENSOR_W, height=SENSOR_H, R=(1, 0, 0, 0, 1, 0, 0, 0, 1), t=(0, 0, 0)):
    return {"width": width, "height": height, "fx": FOCAL_PX, "fy": FOCAL_PX,
            "cx": (width - 1) / 2.0, "cy": (height - 1) / 2.0, "R": [float(x) for x in R],
            "t": [float(x) for x in t]}


def look_at(eye, target, up):
    """Core's Camera::lookAt through vtkDICCamera.LookAt (the filter's own), as (R, t)."""
    from dicraster import vtkDICCamera

    cam = vtkDICCamera()
    if not cam.LookAt(list(eye), list(target), list(up)):
        raise RuntimeError("vtkDICCamera.LookAt failed")
    return list(cam.GetRotation()), list(cam.GetTranslation())


def full_sensor_scene(etype, shader, midside, width=SENSOR_W, height=SENSOR_H):
    """bench_raster.cpp's fullSensorMesh: the fewest elements filling the sensor, in z = D = 1."""
    cam = paper_camera(width, height)
    D = 1.0
    fx, fy, cx, cy = cam["fx"], cam["fy"], cam["cx"], cam["cy"]

    def world(u, v):
        return ((u - cx) / fx * D, (v - cy) / fy * D, D)

    u0, u1, v0, v1 = -1.0, float(width), -1.0, float(height)
    c = [world(u0, v1), world(u1, v1), world(u1, v0), world(u0, v0)]

    def mid(a, b):
        return tuple((1 - midside) * a[q] + midside * b[q] for q in range(3))

    if etype == "tri3":
        pts, conn = [c[0], c[1], c[2], c[3]], [0, 1, 2, 0, 2, 3]
    elif etype == "tri6":
        pts = [c[0], c[1], c[2], c[3], mid(c[0], c[1]), mid(c[1], c[2]), mid(c[0], c[2]), mid(c[2], c[3]),
               mid(c[3], c[0])]
        conn = [0, 1, 2, 4, 5, 6, 0, 2, 3, 6, 7, 8]
    elif etype == "quad4":
        pts, conn = [c[0], c[1], c[2], c[3]], [0, 1, 2, 3]
    else:
        pts = [c[0], c[1], c[2], c[3], mid(c[0], c[1]), mid(c[1], c[2]), mid(c[2], c[3]), mid(c[3], c[0])]
        conn = list(range(8))
        if etype == "quad9":
            pts.append(tuple(0.5 * (c[0][q] + c[2][q]) for q in range(3)))
            conn.append(8)
    scene = {"points": np.array(pts, dtype=np.float64),
             "connectivity": np.array(conn, dtype=np.int64).reshape(-1, NODES[etype]),
             "element": etype, "camera": cam, "subsampling": 1}
    x0, x1, y0, y1 = c[0][0], c[1][0], c[2][1], c[0][1]
    if shader == "nodal":
        scene["values"] = np.array([100.0 + 3.0 * p[0] + 2.0 * p[1] for p in pts])
    else:
        scene["uv"] = np.array([(0.4 + 0.2 * (p[0] - x0) / (x1 - x0), 0.4 + 0.2 * (p[1] - y0) / (y1 - y0))
                                for p in pts])
        scene["texture"] = speckle(1024, 1)
    scene["evaluation"] = "lut_lerp" if shader == "crlutlerp" else "direct"
    scene["analytic_plane"] = D
    return scene


def cube_sphere_scene(etype, width=SENSOR_W, height=SENSOR_H):
    """bench_ablation.cpp's Benchmark 3 scene: bench::cubeSphere(type, 13 (tri6) or 18, 1.0, ...),
    the camera at (0.3, -0.2, -distance) looking at the centre, image up = -y."""
    n = 13 if etype == "tri6" else 18
    radius = 1.0
    points, conn, uvs = [], [], []
    for nrm in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
        nrm = tuple(float(x) for x in nrm)
        a = (0.0, 1.0, 0.0) if abs(nrm[0]) > 0.5 else (1.0, 0.0, 0.0)
        u = _normalized(np.array(_cross(a, nrm)))
        v = np.array(_cross(nrm, u))

        def place(s, t, nrm=nrm, u=u, v=v):
            p = np.array([nrm[q] + (2 * s - 1) * u[q] + (2 * t - 1) * v[q] for q in range(3)])
            return radius * _normalized(p)

        p, k, uv = structured_patch(etype, n, n, place)
        offset = len(points)
        points += p
        conn += [x + offset for x in k]
        uvs += [(0.3 + 0.4 * s, 0.3 + 0.4 * t) for s, t in uv]
    f = FOCAL_PX
    half_angle = math.atan((height / 2.0 - 10.0) / f)
    distance = radius / math.sin(half_angle)
    R, t = look_at((0.3, -0.2, -distance), (0.0, 0.0, 0.0), (0.0, -1.0, 0.0))
    return {"points": np.array(points, dtype=np.float64),
            "connectivity": np.array(conn, dtype=np.int64).reshape(-1, NODES[etype]),
            "element": etype, "camera": paper_camera(width, height, R, t), "subsampling": 1,
            "uv": np.array(uvs), "texture": speckle(1024, 3), "evaluation": "lut_lerp"}


# Benchmark 4 (bench_dic.cpp)
B4_W, B4_H = 2464, 2056
PLATE_W, PLATE_H, HOLE_R = 70.0, 42.0, 6.0
STANDOFF, STEREO_DEG = 500.0, 20.0
MAX_STRAIN, POISSON = 5e-3, 0.3


def hole_plate(etype, w, h, r, along_w, along_h, radial):
    """bench::holePlate: four transfinite patches from the outer edges to the hole's arcs."""
    corner = [(-w / 2, -h / 2, 0.0), (w / 2, -h / 2, 0.0), (w / 2, h / 2, 0.0), (-w / 2, h / 2, 0.0),
              (-w / 2, -h / 2, 0.0)]
    angle = [math.atan2(corner[k][1], corner[k][0]) for k in range(4)]
    angle.append(angle[0] + 2 * math.pi)
    along = [along_w, along_h, along_w, along_h]
    points, conn = [], []
    for k in range(4):
        def place(s, t, k=k):
            a = (1 - s) * angle[k] + s * angle[k + 1]
            hole = (r * math.cos(a), r * math.sin(a), 0.0)
            return tuple((1 - t) * ((1 - s) * corner[k][q] + s * corner[k + 1][q]) + t * hole[q] for q in range(3))

        p, c, _ = structured_patch(etype, along[k], radial, place)
        offset = len(points)
        points += p
        conn += [x + offset for x in c]
    return np.array(points, dtype=np.float64), np.array(conn, dtype=np.int64).reshape(-1, NODES[etype])


def dic_scene(frames, width=B4_W, height=B4_H):
    """bench_dic.cpp's Benchmark 4: the stereo pair (0 and 20 deg, 500 mm, 50 mm lens, 3.45 um
    pixels; --size scales the focal length with the width) and the speckled quad8 plate with a
    hole under uniaxial tension rising linearly to 0.5 % over the frames, bottom edge held."""
    points, conn = hole_plate("quad8", PLATE_W, PLATE_H, HOLE_R, 56, 34, 18)
    x, y = points[:, 0], points[:, 1]
    uv = np.stack([(x + PLATE_W / 2) / PLATE_W, (y + PLATE_H / 2) / PLATE_W], axis=1)
    disp = np.zeros((frames, len(points), 3))
    for k in range(frames):
        eps = MAX_STRAIN * k / (frames - 1) if frames > 1 else 0.0
        disp[k, :, 0] = -POISSON * eps * x
        disp[k, :, 1] = eps * (y + PLATE_H / 2)
    f = 50.0 / 3.45e-3 * width / B4_W
    cams = []
    for deg in (0.0, STEREO_DEG):
        a = deg * math.pi / 180.0
        R, t = look_at((STANDOFF * math.sin(a), 0.0, STANDOFF * math.cos(a)), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
        cams.append({"width": width, "height": height, "fx": f, "fy": f, "cx": (width - 1) / 2.0,
                     "cy": (height - 1) / 2.0, "R": R, "t": t})
    return {"points": points, "connectivity": conn, "element": "quad8", "cameras": cams, "camera": cams[0],
            "subsampling": 2, "uv": uv, "texture": speckle(2048, 4), "evaluation": "direct", "disp": disp}


# ----------------------------------------------------------------------------------------------
# Case directories: the format dicraster-bench writes for riley_bench.py (bench_riley.cpp)


def load_exported(case_dir):
    d = Path(case_dir)
    meta = json.loads((d / "scene.json").read_text())
    scene = {"points": np.load(d / "points.npy"), "connectivity": np.load(d / "connectivity.npy"),
             "element": meta["element"], "subsampling": meta["subsampling"], "meta": meta,
             "camera": {k: meta[k] for k in ("width", "height", "fx", "fy", "cx", "cy", "R", "t")},
             "evaluation": meta["evaluation"], "core_image": d / "ours.npy", "dir": d}
    if meta["shader"] == "nodal":
        scene["values"] = np.load(d / "values.npy")
    else:
        scene["uv"] = np.load(d / "uv.npy")
        scene["texture"] = np.load(d / "texture.npy")
    return scene


def write_case(case_dir, name, benchmark, scene):
    """A case directory riley_bench.py's functions read (scene.json + .npy)."""
    d = Path(case_dir)
    d.mkdir(parents=True, exist_ok=True)
    np.save(d / "points.npy", np.ascontiguousarray(scene["points"], dtype=np.float64))
    np.save(d / "connectivity.npy", np.ascontiguousarray(scene["connectivity"], dtype=np.int64))
    shader = "nodal" if "values" in scene else "texture"
    if shader == "nodal":
        np.save(d / "values.npy", np.ascontiguousarray(scene["values"], dtype=np.float64))
    else:
        np.save(d / "uv.npy", np.ascontiguousarray(scene["uv"], dtype=np.float64))
        np.save(d / "texture.npy", np.ascontiguousarray(scene["texture"], dtype=np.uint8))
    if "disp" in scene:
        np.save(d / "disp.npy", np.ascontiguousarray(scene["disp"], dtype=np.float64))
    cam = scene["camera"]
    meta = {"case": name, "benchmark": benchmark, "element": scene["element"],
            "riley_mesh_type": RILEY_TYPE[scene["element"]], **cam, "subsampling": scene["subsampling"],
            "background": 0.0, "shader": shader, "kernel": "catmull_rom", "evaluation": scene["evaluation"]}
    (d / "scene.json").write_text(json.dumps(meta) + "\n")
    return d


def compare_scenes(a, b):
    """Largest differences between a generated scene and the exported one."""
    def maxdiff(x, y):
        return float(np.abs(x - y).max()) if x is not None and y is not None and x.shape == y.shape else math.inf

    out = {"points": maxdiff(a["points"], b["points"]),
           "connectivity_equal": bool(np.array_equal(a["connectivity"], b["connectivity"]))}
    for key in ("values", "uv"):
        if key in a or key in b:
            out[key] = maxdiff(a.get(key), b.get(key))
    if "texture" in a or "texture" in b:
        out["texture_equal"] = bool("texture" in a and "texture" in b and np.array_equal(a["texture"], b["texture"]))
    ca, cb = a["camera"], b["camera"]
    out["camera"] = max(abs(float(ca[k]) - float(cb[k])) for k in ("fx", "fy", "cx", "cy"))
    out["camera"] = max(out["camera"], float(np.abs(np.array(ca["R"]) - np.array(cb["R"])).max()),
                        float(np.abs(np.array(ca["t"]) - np.array(cb["t"])).max()))
    return out


# ----------------------------------------------------------------------------------------------
# riley worker (runs in the riley venv's python)


def riley_worker():
    sys.dont_write_bytecode = True  # nothing written into the source tree
    if np is None:
        print("  note: no NumPy in this venv (pip install riley-raster brings it)", file=sys.stderr)
        return 3
    sys.path.insert(0, str(RILEY_DIR))
    import riley_bench as rb  # exits 3 with a note when riley is not installed
    import riley

    def answer(obj):
        sys.stdout.write(PROTOCOL + json.dumps(obj) + "\n")
        sys.stdout.flush()

    answer({"ready": True, "version": rb.RILEY_VERSION, "numpy": np.__version__})
    for line in sys.stdin:
        if not line.strip():
            continue
        req = json.loads(line)
        try:
            case = Path(req["case_dir"])
            scene = json.loads((case / "scene.json").read_text())
            if req.get("evaluation"):
                scene["evaluation"] = req["evaluation"]
            points = np.load(case / "points.npy")
            mesh = rb.riley_mesh(case, scene)
            if req.get("disp"):
                mesh = riley.Mesh(mesh.mesh_type, mesh.coords, mesh.connect,
                                  np.ascontiguousarray(np.load(req["disp"]), dtype=np.float64), mesh.shader)
            cams = req.get("cameras") or [scene]
            cameras = [rb.riley_camera({**c, "subsampling": scene["subsampling"]}, points.mean(axis=0)) for c in cams]
            cfg = rb.config()
            cfg.parallel = int(req.get("threads", 1))
            times, image = [], None
            for _ in range(int(req["runs"])):
                image = None
                t0 = time.perf_counter()
                image = riley.raster([mesh], cameras, cfg)
                times.append(time.perf_counter() - t0)
            image = np.asarray(image)  # (cameras, frames, fields, H, W)
            compared = []
            for cmp in req.get("compare", []):
                ours = np.load(cmp["ours"])
                theirs = image[cmp["camera"], cmp["frame"], 0]
                mx, rms, mismatch, inner = rb.differences(ours, theirs)
                compared.append({**cmp, "max_abs_diff": mx, "rms_diff": rms, "coverage_mismatch": mismatch,
                                 "inner_max_abs_diff": inner})
            med, mad = rb.median_mad(times)
            answer({"ok": True, "median_s": med, "mad_s": mad, "runs": len(times), "compare": compared,
                    "image_shape": list(image.shape)})
        except Exception as exc:  # noqa: BLE001 - reported to the child, which goes on without riley
            answer({"ok": False, "error": f"{type(exc).__name__}: {exc}"})
    return 0


class RileyClient:
    """The child's end of the worker: one persistent process (riley imported once), asked to
    render each case right after our timing of it."""

    def __init__(self, venv):
        self.proc, self.version, self.note = None, None, None
        python = Path(venv) / "bin" / "python"
        if not python.exists():
            self.note = (f"no virtual environment with riley-raster at {venv}: riley skipped (create it with "
                         f"/usr/bin/python3 -m venv {venv} && {venv}/bin/pip install riley-raster)")
            return
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        # The worker's numpy and riley are the venv's: ParaView's PYTHONPATH must not shadow them.
        self.proc = subprocess.Popen([str(python), str(SCRIPT), "--riley-worker"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, env=env, text=True, bufsize=1)
        hello = self._read()
        if not hello or not hello.get("ready"):
            self.note = f"riley worker did not start ({venv}/bin/python: riley-raster missing?): riley skipped"
            self.close()
            return
        self.version = hello["version"]

    def _read(self):
        for line in self.proc.stdout:
            if line.startswith(PROTOCOL):
                return json.loads(line[len(PROTOCOL):])
            sys.stdout.write("  [riley] " + line)
        return None

    def render(self, **request):
        if not self.proc:
            return None
        self.proc.stdin.write(json.dumps(request) + "\n")
        self.proc.stdin.flush()
        got = self._read()
        if got is None:
            self.note = "riley worker exited"
            self.close()
        return got

    def close(self):
        if self.proc:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=30)
            except Exception:  # noqa: BLE001
                self.proc.kill()
            self.proc = None


# ----------------------------------------------------------------------------------------------
# The child: vtkDICRasterFilter timings


def machine_info(build):
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "load_average": list(os.getloadavg()),
            "highway": highway_targets(build)}


def highway_targets(build):
    """The Highway target the filter's Core runs on. The dicraster module does not expose it (an
    attribute is looked for first); Core's simdTargets() is what dicraster-bench prints, the same
    Core sources on the same machine, best (the one in use) first."""
    try:
        import dicraster

        for name in ("simd_targets", "SimdTargets", "highway_targets"):
            if hasattr(dicraster, name):
                targets = list(getattr(dicraster, name)())
                return {"in_use": targets[0], "targets": targets, "source": f"dicraster.{name}()"}
    except Exception:  # noqa: BLE001
        pass
    bench = Path(build) / "bin" / "dicraster-bench"
    if bench.exists():
        try:
            out = subprocess.run([str(bench), "--benchmark", "1", "--element", "tri3", "--shader", "nodal",
                                  "--runs", "1"], capture_output=True, text=True, timeout=120).stdout
            m = re.search(r"SIMD targets \(best first\):([^;\n]*)", out)
            if m:
                targets = m.group(1).split()
                # "kernels: SIMD AVX3" (Core's activeSimdTarget()): dicraster-bench inherits our
                # DICRASTER_SIMD_TARGET (--target), so it names the target the filter runs
                k = re.search(r"kernels: SIMD (\S+)", out)
                return {"in_use": k.group(1) if k else targets[0], "targets": targets,
                        "source": "dicraster-bench (same Core build; the dicraster module does not expose it)"}
        except Exception:  # noqa: BLE001
            pass
    return {"in_use": "unknown", "targets": [], "source": "not exposed by the dicraster module, no dicraster-bench"}


class Product:
    """VTK input, the filter and its timings for one scene."""

    def __init__(self, scene, threads, fresh_filter, lut_setter):
        from vtkmodules.util import numpy_support as ns
        from vtkmodules.vtkCommonCore import VTK_UNSIGNED_CHAR, vtkPoints
        from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkImageData, vtkUnstructuredGrid

        self.scene, self.threads, self.fresh, self.lut_setter = scene, threads, fresh_filter, lut_setter
        t0 = time.perf_counter()
        ug = vtkUnstructuredGrid()
        pts = vtkPoints()
        pts.SetData(ns.numpy_to_vtk(np.ascontiguousarray(scene["points"], dtype=np.float64), deep=1))
        ug.SetPoints(pts)
        conn = np.ascontiguousarray(scene["connectivity"], dtype=np.int64)
        cells = vtkCellArray()
        offsets = np.arange(0, conn.size + 1, conn.shape[1], dtype=np.int64)
        cells.SetData(ns.numpy_to_vtkIdTypeArray(offsets, deep=1), ns.numpy_to_vtkIdTypeArray(conn.ravel(), deep=1))
        ug.SetCells(VTK_CELL[scene["element"]], cells)
        pd = ug.GetPointData()
        if "values" in scene:
            a = ns.numpy_to_vtk(np.ascontiguousarray(scene["values"], dtype=np.float64), deep=1)
            a.SetName("values")
            pd.AddArray(a)
        else:
            a = ns.numpy_to_vtk(np.ascontiguousarray(scene["uv"], dtype=np.float64), deep=1)
            a.SetName("uv")
            pd.AddArray(a)
            tex = np.ascontiguousarray(scene["texture"], dtype=np.uint8)
            img = vtkImageData()
            img.SetDimensions(tex.shape[1], tex.shape[0], 1)  # VTK row j = the texture's row j
            s = ns.numpy_to_vtk(tex.ravel(), deep=1, array_type=VTK_UNSIGNED_CHAR)
            s.SetName("speckle")
            img.GetPointData().SetScalars(s)
            self.texture = img
        if "disp" in scene:
            self.disp = np.zeros((len(scene["points"]), 3))
            d = ns.numpy_to_vtk(self.disp, deep=0)  # shares self.disp: frames are copied into it
            d.SetName("disp")
            pd.AddArray(d)
            self.disp_array = d
        self.grid = ug
        self.build_seconds = time.perf_counter() - t0
        self.filter = self.make_filter()

    def make_filter(self):
        import dicraster

        f = dicraster.vtkDICRasterFilter()
        self.cameras = []
        for k, c in enumerate(self.scene.get("cameras") or [self.scene["camera"]]):
            cam = dicraster.vtkDICCamera()
            cam.SetName(f"cam{k}")
            cam.SetImageSize(int(c["width"]), int(c["height"]))
            cam.SetIntrinsics(float(c["fx"]), float(c["fy"]), float(c["cx"]), float(c["cy"]), 0.0)
            cam.SetPose([float(x) for x in c["R"]], [float(x) for x in c["t"]])
            f.AddCamera(cam)
            self.cameras.append(cam)
        f.SetInputData(0, self.grid)
        if "values" in self.scene:
            f.SetShadingToNodal()
            f.SetNodalArrayName("values")
        else:
            f.SetShadingToTexture()
            f.SetTextureCoordinatesArrayName("uv")
            f.SetTextureInterpolation(f.CATMULL_ROM)
            f.SetInputData(1, self.texture)
            if self.scene["evaluation"] == "lut_lerp" and self.lut_setter:
                getattr(f, self.lut_setter[0])(self.lut_setter[1])
        if "disp" in self.scene:
            f.SetDisplacementArrayName("disp")
        f.SetSubSampling(int(self.scene["subsampling"]))
        f.SetNumberOfThreads(self.threads)
        f.SetBackgroundValue(0.0)
        f.CullBackFacesOn()  # Core's RenderOptions default, which dicraster-bench renders with
        return f

    def set_frame(self, k):
        self.disp[:] = self.scene["disp"][k]
        self.disp_array.Modified()

    def update(self, split):
        """One re-execution: (wall seconds, conversion, render, output or None)."""
        if self.fresh:
            self.filter = self.make_filter()
        self.grid.Modified()
        t0 = time.perf_counter()
        self.filter.Update()
        wall = time.perf_counter() - t0
        out = self.filter.GetOutput()
        if out is None or out.GetNumberOfBlocks() != len(self.cameras) or out.GetBlock(0) is None:
            raise RuntimeError("vtkDICRasterFilter produced no image (see the VTK error above)")
        if split:
            f = self.filter
            return wall, f.GetLastConversionSeconds(), f.GetLastRenderSeconds(), f.GetLastOutputSeconds()
        return wall, None, None, None

    def image(self, camera=0):
        import dicraster

        return dicraster.image_to_numpy(self.filter.GetOutput().GetBlock(camera))


def capabilities():
    import dicraster

    f = dicraster.vtkDICRasterFilter()
    split = all(hasattr(f, n) for n in ("GetLastConversionSeconds", "GetLastRenderSeconds", "GetLastOutputSeconds"))
    lut = None
    for name in ("SetTextureKernelEvaluation", "SetTextureEvaluation", "SetKernelEvaluation"):
        if hasattr(f, name):
            consts = [c for c in dir(f) if "LERP" in c.upper() and isinstance(getattr(f, c), int)]
            if consts:
                lut = (name, getattr(f, consts[0]), consts[0])
                break
    return split, lut


def stats_of(samples):
    if not samples or samples[0] is None:
        return None
    return median_mad(samples)


def fmt(st, scale=1e3, width=7, prec=2):
    if st is None:
        return f"{'n/a':>{width + 4 + max(4, width - 2)}}"
    return f"{st[0] * scale:{width}.{prec}f} +- {st[1] * scale:{max(4, width - 2)}.{prec}f}"


def fmt_e(x):
    return f"{'-':>9}" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:9.2e}"


class Child:
    def __init__(self, args):
        self.args = args
        self.interp = args.child
        self.rows = []
        self.failures = []
        self.out = Path(args.out) / self.interp
        self.out.mkdir(parents=True, exist_ok=True)
        self.split, self.lut = capabilities()
        self.riley = RileyClient(args.riley_venv) if not args.no_riley else None
        self.size = args.size
        self.notes = []

    # -- scenes -------------------------------------------------------------------------------
    def scene_for(self, name, generate):
        """(scene, source, check): the exported case when --scenes has it (and no --size), else
        generated; check = generated vs exported where both exist."""
        d = Path(self.args.scenes) / name if self.args.scenes else None
        if d and not self.size and (d / "scene.json").exists():
            exported = load_exported(d)
            check = compare_scenes(generate(), exported) if not self.args.no_generator_check else None
            return exported, "dicraster-bench export", check
        return generate(), "generated", None

    def wanted(self, name):
        return not self.args.case or any(fnmatch.fnmatch(name, p) for p in self.args.case)

    # -- one case --------------------------------------------------------------------------------
    def run_case(self, benchmark, name, shader_label, scene, source, check, threads, runs,
                 evaluation_rendered, frames=None):
        product = Product(scene, threads, self.args.fresh_filter, self.lut)
        walls, conv, rend, outp = [], [], [], []
        kept = {}
        n_frames = 1 if frames is None else frames
        last = n_frames - 1
        for r in range(runs + 1):  # run 0: untimed warm-up
            seq = [0.0, 0.0, 0.0, 0.0]
            for k in range(n_frames):
                if frames is not None:
                    product.set_frame(k)
                w, c, rr, o = product.update(self.split)
                seq[0] += w
                if self.split:
                    seq[1] += c
                    seq[2] += rr
                    seq[3] += o
                if r == runs and k in (0, last):  # images of the last run: first and last frame
                    for cam in range(len(product.cameras)):
                        kept[(cam, k)] = product.image(cam)
            if r == 0:
                continue
            walls.append(seq[0])
            if self.split:
                conv.append(seq[1])
                rend.append(seq[2])
                outp.append(seq[3])
        total = median_mad(walls)
        row = {"benchmark": benchmark, "case": name, "element": scene["element"], "shader": shader_label,
               "interpreter": self.interp, "scene_source": source, "threads": threads, "runs": runs,
               "subsampling": scene["subsampling"], "width": scene["camera"]["width"],
               "height": scene["camera"]["height"], "cameras": len(product.cameras), "frames": n_frames,
               "evaluation": evaluation_rendered, "fresh_filter": self.args.fresh_filter,
               "ours_total_median_s": total[0], "ours_total_mad_s": total[1],
               "vtk_input_build_s": product.build_seconds}
        for key, samples in (("conversion", conv), ("render", rend), ("output", outp)):
            st = stats_of(samples)
            row[f"{key}_median_s"], row[f"{key}_mad_s"] = (st if st else (None, None))
        if check:
            row["generator_check"] = check
        # Independent checks of our image
        img0 = kept[(0, 0)]
        if benchmark == "1":
            if "values" in scene:
                cam = scene["camera"]
                D = float(np.mean(scene["points"][:, 2]))
                v, u = np.mgrid[0:img0.shape[0], 0:img0.shape[1]]
                x = (u - cam["cx"]) / cam["fx"] * D
                y = (v - cam["cy"]) / cam["fy"] * D
                row["analytic_max_abs_err"] = float(np.abs(img0 - (100.0 + 3.0 * x + 2.0 * y)).max())
                if row["analytic_max_abs_err"] > 1e-9:
                    self.failures.append(f"{name}: max |I - analytic| = {row['analytic_max_abs_err']:.3g}")
            else:
                row["uncovered_pixels"] = int(np.count_nonzero(img0 == 0.0))
                if row["uncovered_pixels"]:
                    self.failures.append(f"{name}: {row['uncovered_pixels']} uncovered pixels")
        core = scene.get("core_image")
        if core is not None and Path(core).exists() and evaluation_rendered == scene["evaluation"]:
            row["vs_core_max_abs_diff"] = float(np.abs(img0 - np.load(core)).max())
        # riley, right after ours (same load)
        if self.riley and self.riley.proc:
            case_dir = scene.get("dir") or write_case(self.out / "cases" / name, name, benchmark, scene)
            compare = []
            for (cam, k), im in sorted(kept.items()):
                p = self.out / "images" / f"{name}_cam{cam}_frame{k}.npy"
                p.parent.mkdir(parents=True, exist_ok=True)
                np.save(p, im)
                compare.append({"camera": cam, "frame": k, "ours": str(p)})
            req = {"case_dir": str(case_dir), "runs": runs, "threads": threads, "evaluation": evaluation_rendered,
                   "compare": compare}
            if frames is not None:
                req["disp"] = str(Path(case_dir) / "disp.npy")  # (frames, nodes, 3), write_case's
                req["cameras"] = scene["cameras"]
            got = self.riley.render(**req)
            if not self.args.keep_images:
                for c in compare:
                    Path(c["ours"]).unlink(missing_ok=True)
            if got and got.get("ok"):
                row["riley_version"] = self.riley.version
                row["riley_median_s"], row["riley_mad_s"] = got["median_s"], got["mad_s"]
                r, e = ratio_error(got["median_s"], got["mad_s"], total[0], total[1])
                row["ratio_riley_over_ours"], row["ratio_err"] = r, e
                cmps = got["compare"]
                row["riley_compare"] = cmps
                finite = [c for c in cmps if not math.isnan(c["max_abs_diff"])]
                row["max_abs_diff_vs_riley"] = max((c["max_abs_diff"] for c in finite), default=float("nan"))
                inner = [c["inner_max_abs_diff"] for c in cmps if not math.isnan(c["inner_max_abs_diff"])]
                row["inner_max_abs_diff_vs_riley"] = max(inner, default=float("nan"))
                row["coverage_mismatch_vs_riley"] = max(c["coverage_mismatch"] for c in cmps)
            elif got:
                row["riley_error"] = got.get("error")
                print(f"  [riley] {name}: {got.get('error')}", flush=True)
        self.rows.append(row)
        return row

    # -- tables ----------------------------------------------------------------------------------
    def header_line(self, benchmark):
        unit = "s" if benchmark == "4" else "ms"
        cols = f"{'case':<22} {'shader':<21} {'ours total [' + unit + ']':>16} {'conversion':>16} {'render':>16} " \
               f"{'output':>16} {'riley [' + unit + ']':>16} {'riley/ours':>15} {'inner|d|':>9} {'max|d|':>9} " \
               f"{'cov.diff':>8} {'vs Core':>9}"
        if benchmark == "1":
            cols += f" {'analytic':>9}"
        print(cols, flush=True)

    def print_row(self, row):
        scale = 1.0 if row["benchmark"] == "4" else 1e3
        prec = 3 if row["benchmark"] == "4" else 2

        def st(key):
            m = row.get(f"{key}_median_s")
            return None if m is None else (m, row[f"{key}_mad_s"])

        riley = st("riley")
        ratio = f"{row['ratio_riley_over_ours']:6.2f} +- {row['ratio_err']:5.2f}" if "ratio_riley_over_ours" in row \
            else f"{'-':>15}"
        cov = row.get("coverage_mismatch_vs_riley")
        cov = f"{cov:8d}" if cov is not None else f"{'-':>8}"
        line = (f"{row['case']:<22} {row['shader']:<21} {fmt(st('ours_total'), scale, 7, prec)} "
                f"{fmt(st('conversion'), scale, 7, prec)} {fmt(st('render'), scale, 7, prec)} "
                f"{fmt(st('output'), scale, 7, prec)} {fmt(riley, scale, 7, prec)} {ratio} "
                f"{fmt_e(row.get('inner_max_abs_diff_vs_riley'))} {fmt_e(row.get('max_abs_diff_vs_riley'))} "
                f"{cov} {fmt_e(row.get('vs_core_max_abs_diff'))}")
        if row["benchmark"] == "1":
            line += f" {fmt_e(row.get('analytic_max_abs_err'))}"
        print(line, flush=True)

    def generator_summary(self, rows):
        checks = [r["generator_check"] for r in rows if "generator_check" in r]
        if not checks:
            return
        pts = max(c["points"] for c in checks)
        attr = max(max(c.get("values", 0.0), c.get("uv", 0.0)) for c in checks)
        cam = max(c["camera"] for c in checks)
        conn = all(c["connectivity_equal"] for c in checks)
        tex = all(c.get("texture_equal", True) for c in checks)
        print(f"  generators checked against dicraster-bench's export ({len(checks)} cases): points max |d| "
              f"{pts:.3g}, nodal values/uv {attr:.3g}, camera {cam:.3g}, connectivity "
              f"{'identical' if conn else 'DIFFERENT'}, texture {'identical' if tex else 'DIFFERENT'}", flush=True)

    # -- the benchmarks --------------------------------------------------------------------------
    def benchmark1(self):
        W, H = self.size or (SENSOR_W, SENSOR_H)
        runs = self.args.runs
        cases = [(f"B1_{etype}{'p45' if midside != 0.5 else ''}_{shader}", etype, midside, shader)
                 for etype in ("tri3", "tri6", "quad4", "quad8", "quad9") for midside in (0.5, 0.45)
                 if midside == 0.5 or etype in QUADRATIC for shader in ("nodal", "crdirect", "crlutlerp")]
        cases = [c for c in cases if self.wanted(c[0])]
        if not cases:
            return []
        print(f"\nBenchmark 1 through vtkDICRasterFilter: full-sensor elements, {W}x{H}, 5.3 um, 50 mm, SS=1, "
              f"1 thread, {runs} runs (median +- MAD), {self.interp}", flush=True)
        self.header_line("1")
        rows = []
        for name, etype, midside, shader in cases:
            if shader == "crlutlerp" and not self.lut:
                print(f"{name:<22} skipped: vtkDICRasterFilter exposes no LUT-lerp kernel evaluation "
                      f"(Core's KernelEvaluation::LookupLerp; the filter always renders Direct)", flush=True)
                continue
            scene, source, check = self.scene_for(name, lambda: full_sensor_scene(etype, shader, midside, W, H))
            row = self.run_case("1", name, SHADER_NAME[shader], scene, source, check, 1, runs, scene["evaluation"])
            self.print_row(row)
            rows.append(row)
        self.generator_summary(rows)
        return rows

    def benchmark3(self):
        W, H = self.size or (SENSOR_W, SENSOR_H)
        runs = self.args.runs
        ev = "lut_lerp" if self.lut else "direct"
        label = SHADER_NAME["crlutlerp" if self.lut else "crdirect"]
        key = "crlutlerp" if self.lut else "crdirect"
        cases = [e for e in ("tri6", "quad4", "quad8", "quad9")
                 if self.wanted(f"B3_{e}_{key}") or self.wanted(f"B3_{e}_crlutlerp")]
        if not cases:
            return []
        print(f"\nBenchmark 3 through vtkDICRasterFilter: ~2000-element cube-spheres filling {W}x{H}, {label}, "
              f"SS=1, 1 thread, {runs} runs, {self.interp}", flush=True)
        if not self.lut:
            print("  (Core's Benchmark 3 uses LUT-lerp; vtkDICRasterFilter exposes no kernel evaluation, so these "
                  "scenes render Catmull-Rom direct here and riley is run in its direct mode too)", flush=True)
        self.header_line("3")
        rows = []
        for etype in cases:
            exported = f"B3_{etype}_crlutlerp"
            name = f"B3_{etype}_{key}"
            scene, source, check = self.scene_for(exported, lambda: cube_sphere_scene(etype, W, H))
            row = self.run_case("3", name, label, scene, source, check, 1, runs, ev)
            row["elements"] = int(len(scene["connectivity"]))
            self.print_row(row)
            rows.append(row)
        self.generator_summary(rows)
        return rows

    def benchmark4(self):
        W, H = self.size or (B4_W, B4_H)
        frames, runs, threads = self.args.frames, self.args.dic_runs, self.args.dic_threads
        name = "B4_quad8_stereo"
        if not self.wanted(name):
            return []
        scene = dic_scene(frames, W, H)
        mpx = frames * 2 * W * H / 1e6
        print(f"\nBenchmark 4 through vtkDICRasterFilter: stereo {W}x{H} (0 and 20 deg, 500 mm), SS=2, quad8 plate "
              f"with a hole, {len(scene['connectivity'])} elements, Catmull-Rom direct, {frames} frames x 2 cameras "
              f"= {mpx:.3g} MPx, {threads} threads, {runs} run(s) of the whole sequence, {self.interp}", flush=True)
        print("  ours: one Update() per frame (both cameras), displacement array changed in place; riley: one "
              f"raster() call of every frame and both cameras, parallel={threads}; times are whole sequences",
              flush=True)
        self.header_line("4")
        row = self.run_case("4", name, SHADER_NAME["crdirect"], scene, "generated", None, threads, runs, "direct",
                            frames=frames)
        row["mpx"] = mpx
        row["ours_mpx_per_s"] = mpx / row["ours_total_median_s"]
        self.print_row(row)
        return [row]

    def run(self):
        import dicraster  # noqa: F401 - fails early with the import error
        from vtkmodules.vtkCommonCore import vtkVersion

        info = machine_info(self.args.build)
        version = {"python": platform.python_version(), "vtk": vtkVersion.GetVTKVersion(), "numpy": np.__version__}
        if self.interp == "pvbatch":
            try:
                from paraview import servermanager

                pv = str(servermanager.vtkSMProxyManager.GetParaViewSourceVersion())
                version["paraview"] = pv.replace("paraview version ", "")
            except Exception:  # noqa: BLE001
                version["paraview"] = "unknown"
        date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
        hw = info["highway"]
        print(f"bench_filter.py [{self.interp}] on {info['cpu']} ({info['cores']} logical cores, load average "
              f"{info['load_average'][0]:.2f}), {date}", flush=True)
        print(f"  Highway target in use: {hw['in_use']} (targets, best first: {' '.join(hw['targets']) or '?'}; "
              f"from {hw['source']})", flush=True)
        print("  interpreter: " + ", ".join(f"{k} {v}" for k, v in version.items())
              + f" ({sys.executable if self.interp == 'python3' else 'pvbatch'})", flush=True)
        if not self.split:
            note = ("vtkDICRasterFilter has no GetLastConversionSeconds/GetLastRenderSeconds/GetLastOutputSeconds "
                    "in this build: only the total wall time of Update() is reported (conversion, render and output "
                    "columns n/a)")
            print("  note: " + note, flush=True)
            self.notes.append(note)
        if self.lut:
            print(f"  LUT-lerp through the filter: {self.lut[0]}({self.lut[2]})", flush=True)
        if self.args.fresh_filter:
            print("  --fresh-filter: a new vtkDICRasterFilter per run (no geometry kept between updates)", flush=True)
        else:
            print("  one filter per case, re-executed each run (Modified() on the mesh); the scenes are static, so "
                  "from the third update on the filter's GeometryCache reuses the prepared geometry "
                  "(--fresh-filter to prepare it every run)", flush=True)
        if self.riley is not None:
            if self.riley.proc:
                print(f"  riley-raster {self.riley.version} (venv {self.args.riley_venv}), rendered right after "
                      "each of our cases: whole raster() calls, memory output, report off; conventions aligned as "
                      "riley/riley_bench.py does", flush=True)
            else:
                print("  note: " + self.riley.note, flush=True)
                self.notes.append(self.riley.note)
        rows = []
        try:
            for b in self.args.benchmark:
                rows += {"1": self.benchmark1, "3": self.benchmark3, "4": self.benchmark4}[b]()
        finally:
            if self.riley:
                self.riley.close()
        print("\nours total: wall time of Update() after Modified() on the mesh (for Benchmark 4 summed over the "
              "frames); conversion / render / output: the filter's own split of it (VTK -> Core scene, Core render, "
              "Core image -> vtkImageData). riley/ours: riley's time over ours (> 1: ours faster), error from both "
              "MADs. inner|d|: max |ours - riley| at least 2 px inside both coverages; max|d| over pixels both "
              "cover; cov.diff: pixels one covers and the other does not; vs Core: max |ours - dicraster-bench's "
              "image of the same exported scene|; analytic: max |I - (100 + 3x + 2y)| at each pixel's ray-plane "
              "intersection (nodal).", flush=True)
        if not rows:
            self.failures.append("no case matched --case / --benchmark")
        if self.failures:
            print("CHECK FAILED: " + "; ".join(self.failures), flush=True)
        result = {"interpreter": self.interp, "date": date, "machine": info, "versions": version,
                  "time_split": self.split, "lut_lerp": bool(self.lut), "notes": self.notes,
                  "riley_version": self.riley.version if self.riley else None, "rows": rows,
                  "check_failures": self.failures}
        Path(self.args.child_json).write_text(json.dumps(result, indent=1, default=float) + "\n")
        return 1 if (self.failures and self.args.check) else 0


# ----------------------------------------------------------------------------------------------
# The driver


def parse_size(text):
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m:
        raise argparse.ArgumentTypeError(f"--size wants WxH, got {text!r}")
    return int(m.group(1)), int(m.group(2))


def interpreter_command(name, build):
    if name == "python3":
        return ["/usr/bin/python3"]
    pvbatch = shutil.which("pvbatch") or "/usr/bin/pvbatch"
    return [pvbatch, "--force-offscreen-rendering"]


def driver(args, argv):
    interps = ["python3", "pvbatch"] if args.interpreter == "both" else [args.interpreter]
    env_sh = Path(args.build) / "env.sh"
    Path(args.out).mkdir(parents=True, exist_ok=True)
    script = str(SCRIPT)
    results, rc = [], 0
    t0 = time.perf_counter()
    for name in interps:
        child_json = Path(args.out) / f"bench-filter-{name}.json"
        child_json.unlink(missing_ok=True)
        cmd = interpreter_command(name, args.build) + [script, "--child", name, "--child-json", str(child_json)] + argv
        env = dict(os.environ)
        if args.target:  # read by Core before the first render (restrictSimdTarget)
            env["DICRASTER_SIMD_TARGET"] = args.target
        # pvbatch initialises MPI; Open MPI refuses to run as root without these.
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        if env_sh.exists():  # the build tree's dicraster, as `. build/env.sh` gives it
            cmd = ["/bin/sh", "-c", f'. {shlex.quote(str(env_sh))} && exec "$@"', "sh"] + cmd
        print(f"\n=== {name}: {' '.join(shlex.quote(c) for c in interpreter_command(name, args.build))} "
              f"{Path(script).name} {' '.join(shlex.quote(a) for a in argv)}", flush=True)
        status = subprocess.call(cmd, env=env)
        if status != 0:
            print(f"bench_filter.py: the {name} run exited with status {status}", flush=True)
            rc = rc or status
        if child_json.exists():
            results.append(json.loads(child_json.read_text()))
    print(f"\nbench_filter.py: {', '.join(interps)} in {time.perf_counter() - t0:.0f} s", flush=True)
    if args.json:
        doc = {"tool": "bench_filter.py", "command": " ".join([sys.argv[0]] + argv),
               "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
               "runs": results}
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
        print(f"wrote {args.json} ({sum(len(r['rows']) for r in results)} rows)", flush=True)
    return rc


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="bench_filter.py", description=__doc__.splitlines()[0])
    ap.add_argument("--interpreter", choices=["python3", "pvbatch", "both"], default="both")
    ap.add_argument("--target", choices=["avx3", "avx2", "sse4"],
                    help="restrict Core's SIMD dispatch in the filter to this target (DICRASTER_SIMD_TARGET), "
                         "so that an AVX-512 machine measures what an AVX2 or SSE4 one runs")
    ap.add_argument("--benchmark", action="append", choices=["1", "3", "4"],
                    help="run only these (repeatable); default 1, 3 and 4")
    ap.add_argument("--runs", type=int, default=11, help="timed runs per case, Benchmarks 1 and 3 (default 11)")
    ap.add_argument("--frames", type=int, default=4, help="Benchmark 4: frames of the load history (default 4)")
    ap.add_argument("--dic-runs", type=int, default=3, help="Benchmark 4: timed whole sequences (default 3)")
    ap.add_argument("--dic-threads", type=int, default=2, help="Benchmark 4: threads (default 2)")
    ap.add_argument("--quick", action="store_true", help="--runs 3 --frames 2 --dic-runs 1 (about a third of the time)")
    ap.add_argument("--case", action="append", help="only cases matching this glob (repeatable), e.g. 'B1_tri3_*'")
    ap.add_argument("--size", type=parse_size, help="sensor WxH instead of the benchmark's (scenes are then generated)")
    ap.add_argument("--scenes", help="dicraster-bench's exported cases (<out>/riley of --compare-riley); default "
                    "BUILD/bench-out/riley when it exists")
    ap.add_argument("--build", default=str(REPO / "build"), help="the build tree (env.sh, bin/dicraster-bench)")
    ap.add_argument("--riley-venv", help="venv with riley-raster (default BUILD/riley-venv)")
    ap.add_argument("--no-riley", action="store_true", help="skip riley-raster")
    ap.add_argument("--fresh-filter", action="store_true", help="a new filter per run: no GeometryCache reuse")
    ap.add_argument("--no-generator-check", action="store_true")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 when an image fails its independent check (analytic field, coverage)")
    ap.add_argument("--keep-images", action="store_true", help="keep our images (.npy) under --out")
    ap.add_argument("--out", help="scratch: cases and images for riley (default BUILD/bench-filter-out)")
    ap.add_argument("--json", help="every row of every interpreter as JSON")
    ap.add_argument("--child", choices=["python3", "pvbatch"], help=argparse.SUPPRESS)
    ap.add_argument("--child-json", help=argparse.SUPPRESS)
    ap.add_argument("--riley-worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.riley_worker:
        return riley_worker()
    if args.quick:
        args.runs, args.frames, args.dic_runs = min(args.runs, 3), min(args.frames, 2), min(args.dic_runs, 1)
    args.benchmark = sorted(set(args.benchmark or ["1", "3", "4"]))
    args.runs, args.frames, args.dic_runs = max(1, args.runs), max(1, args.frames), max(1, args.dic_runs)
    args.riley_venv = args.riley_venv or str(Path(args.build) / "riley-venv")
    args.out = args.out or str(Path(args.build) / "bench-filter-out")
    if args.scenes is None and (Path(args.build) / "bench-out" / "riley").is_dir():
        args.scenes = str(Path(args.build) / "bench-out" / "riley")
    if args.child:
        return Child(args).run()
    return driver(args, argv)


if __name__ == "__main__":
    sys.exit(main())
