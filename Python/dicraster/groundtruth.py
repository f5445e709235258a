"""Ground truth beyond the images: what a perfect DIC measurement at a subset centre would give,
and the rig as an OpenCV stereo calibration.

sample_subsets(source, camera, pixels) ray-casts each subset-centre pixel (u, v) of the REFERENCE
image (frame 0, where DIC places its subsets) onto the reference mesh: it finds the element and
parent coordinate (xi, eta) whose reference point projects to exactly (u, v) (eq. 27's inverse map,
solved by Newton over every element whose projected bounding box holds the pixel, the nearest
hit winning), the material point X there, and then, per time step, the world displacement
U = sum_i N_i(xi, eta) U_i of that material point (the mesh's own interpolation, which is what
the renderer draws) and its image displacement project(X + U) - project(X) (what a perfect 2-D
DIC reports for that subset).

Lagrangian, not Eulerian. vtkDICRasterFilter's displacement_px truth at pixel p of frame k is the
image displacement of the material point seen at p IN FRAME k (the deformed image), and it is
taken at sub-sample S/2 of each axis: u + 1/4 for S = 2 (u + 1/(2S) for even S), not at the
pixel centre. A subset-based DIC measures the material point at the subset centre of the
REFERENCE image. The two differ by about grad(d) . (d + that offset): up to 0.006 px (rms
0.003 px along u) for the demo's plate at the final load, so compare DIC results with these
samples, not with the truth image read at the subset centre.

    python3 -m dicraster.groundtruth --input plate.e --displacement DISP --camera cam0.yaml \
        --step 20 --output cam0_subsets.npz      # or .csv

The camera model here (OpenCV pinhole + 5-coefficient Brown-Conrady distortion) is NumPy's own,
built from the vtkDICCamera's parameters, so the points can be found in bulk.
"""
import argparse
import os
import sys

import numpy as np

VTK_TRIANGLE, VTK_QUAD = 5, 9
VTK_QUADRATIC_TRIANGLE, VTK_QUADRATIC_QUAD, VTK_BIQUADRATIC_QUAD = 22, 23, 28
TRIANGLES = (VTK_TRIANGLE, VTK_QUADRATIC_TRIANGLE)


def shape_functions(cell_type, xi, eta):
    """N (n x k) of the VTK-ordered element at parent points (xi, eta) (arrays of n): triangles
    on r, s >= 0, r + s <= 1; quadrilaterals on [-1, 1]^2."""
    xi, eta = np.asarray(xi, dtype=float), np.asarray(eta, dtype=float)
    if cell_type in TRIANGLES:
        l0, l1, l2 = 1.0 - xi - eta, xi, eta
        if cell_type == VTK_TRIANGLE:
            return np.stack([l0, l1, l2], axis=-1)
        return np.stack([l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1),
                         4 * l0 * l1, 4 * l1 * l2, 4 * l2 * l0], axis=-1)
    sx, sy = np.array([-1, 1, 1, -1]), np.array([-1, -1, 1, 1])
    corners = [0.25 * (1 + sx[k] * xi) * (1 + sy[k] * eta) for k in range(4)]
    if cell_type == VTK_QUAD:
        return np.stack(corners, axis=-1)
    if cell_type == VTK_QUADRATIC_QUAD:
        c = [0.25 * (1 + sx[k] * xi) * (1 + sy[k] * eta) * (sx[k] * xi + sy[k] * eta - 1)
             for k in range(4)]
        m = [0.5 * (1 - xi * xi) * (1 - eta), 0.5 * (1 + xi) * (1 - eta * eta),
             0.5 * (1 - xi * xi) * (1 + eta), 0.5 * (1 - xi) * (1 - eta * eta)]
        return np.stack(c + m, axis=-1)
    if cell_type == VTK_BIQUADRATIC_QUAD:
        l = [lambda t: 0.5 * t * (t - 1), lambda t: 1 - t * t, lambda t: 0.5 * t * (t + 1)]
        order = [(0, 0), (2, 0), (2, 2), (0, 2), (1, 0), (2, 1), (1, 2), (0, 1), (1, 1)]
        return np.stack([l[i](xi) * l[j](eta) for i, j in order], axis=-1)
    raise ValueError(f"VTK cell type {cell_type}: not a tri3/tri6/quad4/quad8/quad9")


def inside_parent(cell_type, xi, eta, tol=1e-9):
    if cell_type in TRIANGLES:
        return (xi >= -tol) & (eta >= -tol) & (xi + eta <= 1 + tol)
    return (np.abs(xi) <= 1 + tol) & (np.abs(eta) <= 1 + tol)


class Projector:
    """A vtkDICCamera's model in NumPy: x_cam = R X + t, OpenCV's (k1, k2, p1, p2, k3)."""

    def __init__(self, camera):
        self.R = np.array(camera.GetRotation(), dtype=float).reshape(3, 3)
        self.t = np.array(camera.GetTranslation(), dtype=float)
        self.fx, self.fy, self.cx, self.cy, self.skew = camera.GetIntrinsics()
        d = list(camera.GetDistortionCoefficients())
        if len(d) > 5 and any(d[5:]):
            raise ValueError("groundtruth's camera model has OpenCV's 5 distortion coefficients; "
                             f"this camera has {len(d)}")
        self.k1, self.k2, self.p1, self.p2, self.k3 = (d + [0.0] * 5)[:5]
        self.size = tuple(camera.GetImageSize())

    def depth(self, X):
        return X @ self.R[2] + self.t[2]

    def __call__(self, X):
        """Pixel (u, v) of world points X (n x 3)."""
        c = X @ self.R.T + self.t
        x, y = c[:, 0] / c[:, 2], c[:, 1] / c[:, 2]
        r2 = x * x + y * y
        radial = 1 + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3))
        xd = x * radial + 2 * self.p1 * x * y + self.p2 * (r2 + 2 * x * x)
        yd = y * radial + self.p1 * (r2 + 2 * y * y) + 2 * self.p2 * x * y
        return np.column_stack([self.fx * xd + self.skew * yd + self.cx, self.fy * yd + self.cy])


def mesh_of(data):
    """(points, [(cell_type, cell ids, connectivity)]) of a vtkUnstructuredGrid's cells, grouped
    by type (only the types shape_functions knows)."""
    from vtkmodules.util import numpy_support as ns

    points = ns.vtk_to_numpy(data.GetPoints().GetData()).astype(float)
    cells = data.GetCells()
    offsets = ns.vtk_to_numpy(cells.GetOffsetsArray())
    flat = ns.vtk_to_numpy(cells.GetConnectivityArray())
    types = ns.vtk_to_numpy(data.GetCellTypesArray())
    groups = []
    for ct in np.unique(types):
        shape_functions(int(ct), 0.0, 0.0)  # refuses unsupported types
        ids = np.nonzero(types == ct)[0]
        k = int(offsets[ids[0] + 1] - offsets[ids[0]])
        conn = flat[offsets[ids][:, None] + np.arange(k)]
        groups.append((int(ct), ids, conn))
    return points, groups


def locate_pixels(points, groups, project, pixels, chunk=4096):
    """For each pixel (n x 2): the cell id seen (-1: none), its parent coordinate, the reference
    material point X and its camera depth (inf: none)."""
    pixels = np.asarray(pixels, dtype=float).reshape(-1, 2)
    n = len(pixels)
    best = np.full(n, np.inf)
    cell = np.full(n, -1, dtype=np.int64)
    parent = np.full((n, 2), np.nan)
    X = np.full((n, 3), np.nan)
    node_px = project(points)
    for ct, ids, conn in groups:
        lo = node_px[conn].min(axis=1)
        hi = node_px[conn].max(axis=1)
        # Curved edges can bulge past their nodes' box; a generous pad only costs candidates.
        pad = 1.0 + 0.5 * (hi - lo).max(axis=1, keepdims=True)
        lo, hi = lo - pad, hi + pad
        start = (1 / 3, 1 / 3) if ct in TRIANGLES else (0.0, 0.0)
        for c0 in range(0, n, chunk):
            q = pixels[c0:c0 + chunk]
            hit = np.all((q[:, None, :] >= lo[None]) & (q[:, None, :] <= hi[None]), axis=2)
            qi, ei = np.nonzero(hit)
            if len(qi) == 0:
                continue
            nodes = points[conn[ei]]  # m x k x 3
            target = q[qi]
            p = np.tile(np.array(start, dtype=float), (len(qi), 1))
            h = 1e-6

            def image_of(pp):
                return project(np.einsum("mk,mkd->md", shape_functions(ct, pp[:, 0], pp[:, 1]),
                                         nodes))
            for _ in range(30):
                f = image_of(p) - target
                jx = (image_of(p + [h, 0]) - image_of(p - [h, 0])) / (2 * h)
                jy = (image_of(p + [0, h]) - image_of(p - [0, h])) / (2 * h)
                det = jx[:, 0] * jy[:, 1] - jy[:, 0] * jx[:, 1]
                det = np.where(np.abs(det) < 1e-300, 1e-300, det)
                step = np.column_stack([(jy[:, 1] * f[:, 0] - jy[:, 0] * f[:, 1]) / det,
                                        (-jx[:, 1] * f[:, 0] + jx[:, 0] * f[:, 1]) / det])
                p = np.clip(p - step, -3.0, 3.0)  # keeps runaway iterates finite
            residual = np.linalg.norm(image_of(p) - target, axis=1)
            ok = (residual < 1e-8) & inside_parent(ct, p[:, 0], p[:, 1])
            Xs = np.einsum("mk,mkd->md", shape_functions(ct, p[:, 0], p[:, 1]), nodes)
            z = project.depth(Xs)
            for m in np.nonzero(ok & (z > 0))[0]:
                k = c0 + qi[m]
                if z[m] < best[k]:
                    best[k], cell[k], parent[k], X[k] = z[m], ids[ei[m]], p[m], Xs[m]
    return cell, parent, X, best


def subset_centres(camera, step, margin=None):
    """A regular grid of subset-centre pixels, `step` px apart, `margin` (default step) from the
    sensor edges: (n x 2) of (u, v)."""
    w, h = camera.GetImageSize()
    margin = step if margin is None else margin
    us = np.arange(margin, w - margin, step, dtype=float)
    vs = np.arange(margin, h - margin, step, dtype=float)
    uu, vv = np.meshgrid(us, vs)
    return np.column_stack([uu.ravel(), vv.ravel()])


def sample_subsets(source, camera, pixels, displacement, time_steps=None):
    """The ground truth at subset centres `pixels` (n x 2, reference image) of `camera` for a
    mesh `source` (a read_mesh algorithm with TIME_STEPS). Returns a dict of arrays:
        pixel (n x 2), cell (n; -1 where no material is seen), parent (n x 2), X (n x 3, the
        reference material point), times (T), U (T x n x 3, world displacement),
        d_px (T x n x 2, project(X + U) - project(X)).
    Rows that see no material hold NaN (and cell -1)."""
    from vtkmodules.util import numpy_support as ns
    from vtkmodules.vtkCommonDataModel import vtkDataSet

    from .readers import time_steps_of

    times = list(time_steps_of(source)) if time_steps is None else [float(t) for t in time_steps]
    if not times:
        times = [None]

    def data_at(t):
        if t is None:
            source.Update()
        else:
            source.UpdateTimeStep(t)
        data = source.GetOutputDataObject(0)
        if not isinstance(data, vtkDataSet):
            raise ValueError("sample_subsets needs a source producing one vtkDataSet "
                             "(read_mesh merges blocks)")
        return data

    project = Projector(camera)
    points, groups = mesh_of(data_at(times[0]))
    pixels = np.asarray(pixels, dtype=float).reshape(-1, 2)
    cell, parent, X, _ = locate_pixels(points, groups, project, pixels)
    seen = cell >= 0
    # Per cell type: the rows that see it, their shape functions and node ids (fixed in time).
    row_of = {int(i): (ct, r) for ct, ids, _ in groups for r, i in enumerate(ids)}
    interp = []
    for ct, _, conn in groups:
        rows = np.array([i for i in np.nonzero(seen)[0] if row_of[int(cell[i])][0] == ct],
                        dtype=np.int64)
        if len(rows):
            nodes = conn[[row_of[int(cell[i])][1] for i in rows]]
            interp.append((rows, shape_functions(ct, parent[rows, 0], parent[rows, 1]), nodes))
    U = np.full((len(times), len(pixels), 3), np.nan)
    for k, t in enumerate(times):
        arr = data_at(t).GetPointData().GetArray(displacement)
        if arr is None or arr.GetNumberOfComponents() != 3:
            raise ValueError(f"no 3-component point array {displacement!r} at time {t}")
        nodal = ns.vtk_to_numpy(arr).astype(float)
        for rows, N, nodes in interp:
            U[k, rows] = np.einsum("mk,mkd->md", N, nodal[nodes])
    ref = project(np.nan_to_num(X))
    d_px = np.stack([project(np.nan_to_num(X) + np.nan_to_num(U[k])) - ref
                     for k in range(len(times))])
    d_px[:, ~seen] = np.nan
    return {"pixel": pixels, "cell": cell, "parent": parent, "X": X,
            "times": np.array([np.nan if t is None else t for t in times]), "U": U, "d_px": d_px}


def write_subsets(path, truth):
    """`truth` (sample_subsets) as .npz (the arrays as returned) or .csv (one row per time step and
    subset: frame, time, u, v, cell, xi, eta, X, Y, Z, Ux, Uy, Uz, du_px, dv_px)."""
    path = os.fspath(path)
    if path.lower().endswith(".npz"):
        np.savez(path, **truth)
        return path
    if not path.lower().endswith(".csv"):
        raise ValueError(f"{path}: write .npz or .csv")
    rows = []
    n = len(truth["pixel"])
    for k, t in enumerate(truth["times"]):
        rows.append(np.column_stack([np.full(n, k), np.full(n, t), truth["pixel"], truth["cell"],
                                     truth["parent"], truth["X"], truth["U"][k],
                                     truth["d_px"][k]]))
    header = "frame,time,u,v,cell,xi,eta,X,Y,Z,Ux,Uy,Uz,du_px,dv_px"
    np.savetxt(path, np.vstack(rows), delimiter=",", header=header, comments="",
               fmt=["%d", "%.17g", "%.17g", "%.17g", "%d"] + ["%.17g"] * 10)
    return path


def stereo_extrinsics(cam0, cam1):
    """OpenCV's stereo (R, T): x_cam1 = R x_cam0 + T, i.e. R = R1 R0^T, T = t1 - R t0."""
    R0 = np.array(cam0.GetRotation(), dtype=float).reshape(3, 3)
    R1 = np.array(cam1.GetRotation(), dtype=float).reshape(3, 3)
    R = R1 @ R0.T
    return R, np.array(cam1.GetTranslation()) - R @ np.array(cam0.GetTranslation())


def _matrix(name, m):
    m = np.atleast_2d(np.asarray(m, dtype=float))
    data = ", ".join("0." if v == 0 else repr(float(v)) for v in m.ravel())
    return (f"{name}: !!opencv-matrix\n   rows: {m.shape[0]}\n   cols: {m.shape[1]}\n"
            f"   dt: d\n   data: [ {data} ]\n")


def write_stereo_calibration(path, cam0, cam1):
    """The rig as cv::FileStorage YAML, the keys cv::stereoCalibrate fills: image_width,
    image_height, image_size, K1, D1, K2, D2, R, T (x_cam1 = R x_cam0 + T), E = [T]x R and
    F = K2^-T E K1^-1. Written to a temporary name and renamed."""
    def K(cam):
        fx, fy, cx, cy, skew = cam.GetIntrinsics()
        return np.array([[fx, skew, cx], [0, fy, cy], [0, 0, 1]])

    def D(cam):
        d = list(cam.GetDistortionCoefficients())
        return np.array([d + [0.0] * (5 - len(d))]) if len(d) < 5 else np.array([d])

    if tuple(cam0.GetImageSize()) != tuple(cam1.GetImageSize()):
        raise ValueError("the two cameras have different image sizes")
    R, T = stereo_extrinsics(cam0, cam1)
    tx = np.array([[0, -T[2], T[1]], [T[2], 0, -T[0]], [-T[1], T[0], 0]])
    E = tx @ R
    F = np.linalg.inv(K(cam1)).T @ E @ np.linalg.inv(K(cam0))
    w, h = cam0.GetImageSize()
    text = (f"%YAML:1.0\n---\nimage_width: {w}\nimage_height: {h}\nimage_size: [ {w}, {h} ]\n"
            + _matrix("K1", K(cam0)) + _matrix("D1", D(cam0)) + _matrix("K2", K(cam1))
            + _matrix("D2", D(cam1)) + _matrix("R", R) + _matrix("T", T.reshape(3, 1))
            + _matrix("E", E) + _matrix("F", F))
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return path


def main(argv=None):
    from .DICRasterFilters import vtkDICCamera
    from .readers import read_mesh

    p = argparse.ArgumentParser(prog="python3 -m dicraster.groundtruth",
                                description="Ground truth at DIC subset centres: for each subset "
                                "centre of the reference image, the material point seen and its "
                                "world and image displacement at every time step.")
    p.add_argument("--input", required=True, help="mesh file (read_mesh: .e, .vtu, .pvd, ...)")
    p.add_argument("--displacement", required=True, help="3-component point array")
    p.add_argument("--camera", required=True, help="OpenCV calibration YAML of the camera")
    p.add_argument("--step", type=int, default=20, help="subset spacing in pixels (default 20)")
    p.add_argument("--output", required=True, help=".npz or .csv")
    args = p.parse_args(argv)
    cam = vtkDICCamera()
    if not cam.ReadOpenCVFile(args.camera):
        print(f"error: {cam.GetLastError()}", file=sys.stderr)
        return 2
    try:
        truth = sample_subsets(read_mesh(args.input), cam, subset_centres(cam, args.step),
                               args.displacement)
        write_subsets(args.output, truth)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{args.output}: {int((truth['cell'] >= 0).sum())} of {len(truth['cell'])} subset "
          f"centres on the mesh, {len(truth['times'])} time steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
