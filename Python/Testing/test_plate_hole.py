"""The bundled plate-with-a-hole example (dicraster.platehole), its ground truth
(dicraster.groundtruth) and the `make demo` driver (Examples/PlateWithHole/demo.py).

References are independent of the code under test: Kirsch's closed-form stresses against stresses
differentiated numerically from platehole's displacement with Hooke's law written here; the
mesh's Jacobians from shape-function derivatives written here; the rendered truth against
ray-plane intersections (the plate stays in z = 0) and the analytic Kirsch field projected with
vtkDICCamera.Project (Core's camera, checked against OpenCV elsewhere).
"""
import importlib.util
import os

import numpy as np
import pytest

import dicraster
from dicraster import groundtruth, platehole
from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkIOExodus import vtkExodusIIReader

PLATE = platehole.PlateWithHole()
A, S = PLATE.radius, PLATE.stress
DEMO = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir,
                    "Examples", "PlateWithHole", "demo.py")


def fd_stress(x, y, h=1e-4):
    """Plane-stress Hooke's law on central differences of the displacement (polar components)."""
    def u(dx, dy):
        return platehole.kirsch_displacement(x + dx, y + dy, PLATE)
    (uxp, uyp), (uxm, uym) = u(h, 0), u(-h, 0)
    (vxp, vyp), (vxm, vym) = u(0, h), u(0, -h)
    exx, eyy = (uxp - uxm) / (2 * h), (vyp - vym) / (2 * h)
    gxy = (vxp - vxm) / (2 * h) + (uyp - uym) / (2 * h)
    E, nu = PLATE.youngs_modulus, PLATE.poisson_ratio
    sxx, syy = E / (1 - nu**2) * (exx + nu * eyy), E / (1 - nu**2) * (eyy + nu * exx)
    sxy = E / (2 * (1 + nu)) * gxy
    th = np.arctan2(y, x)
    c, s = np.cos(th), np.sin(th)
    return (sxx * c * c + syy * s * s + 2 * sxy * s * c,
            sxx * s * s + syy * c * c - 2 * sxy * s * c,
            (syy - sxx) * s * c + sxy * (c * c - s * s))


def test_kirsch_hole_edge_is_traction_free_and_far_field_is_remote_stress():
    th = np.linspace(0.0, 2 * np.pi, 73)
    srr, stt, srt = fd_stress(A * np.cos(th), A * np.sin(th))
    assert np.abs(srr).max() < 1e-5 * S and np.abs(srt).max() < 1e-5 * S
    # Hoop stress on the hole edge: S (1 - 2 cos 2 theta), 3 S at the top, -S on the load axis.
    assert np.allclose(stt, S * (1 - 2 * np.cos(2 * th)), atol=1e-5 * S)
    r = 2.3 * A  # Kirsch's hoop stress in the body too
    srr, stt, srt = fd_stress(r * np.cos(th), r * np.sin(th))
    q = (A / r) ** 2
    assert np.allclose(stt, S / 2 * (1 + q) - S / 2 * (1 + 3 * q * q) * np.cos(2 * th),
                       atol=1e-5 * S)
    far = 2000 * A
    srr, stt, srt = fd_stress(far * np.cos(th), far * np.sin(th))
    # Cartesian far field (S, 0, 0) in polar components.
    assert np.allclose(srr, S * np.cos(th) ** 2, atol=2e-3 * S)
    assert np.allclose(stt, S * np.sin(th) ** 2, atol=2e-3 * S)
    # Symmetry fixes the rigid motion: the hole centre's neighbourhood does not translate.
    ux, uy = platehole.kirsch_displacement([A, -A, 0, 0], [0, 0, A, -A], PLATE)
    assert ux[0] == pytest.approx(-ux[1]) and uy[2] == pytest.approx(-uy[3])
    assert PLATE.times()[0] == 0.0 and PLATE.times()[-1] == 1.0 and len(PLATE.times()) == 64


def parent_derivatives(cell_type, xi, eta):
    """dN/dxi, dN/deta (VTK node order), written out independently of groundtruth."""
    if cell_type == platehole.VTK_QUADRATIC_TRIANGLE:
        l0 = 1 - xi - eta
        dxi = [-(4 * l0 - 1), 4 * xi - 1, 0 * xi, 4 * (l0 - xi), 4 * eta, -4 * eta]
        deta = [-(4 * l0 - 1), 0 * xi, 4 * eta - 1, -4 * xi, 4 * xi, 4 * (l0 - eta)]
        return np.array(dxi), np.array(deta)
    sx, sy = [-1, 1, 1, -1], [-1, -1, 1, 1]
    dxi = [0.25 * sx[k] * (1 + sy[k] * eta) * (2 * sx[k] * xi + sy[k] * eta) for k in range(4)]
    deta = [0.25 * sy[k] * (1 + sx[k] * xi) * (sx[k] * xi + 2 * sy[k] * eta) for k in range(4)]
    dxi += [-xi * (1 - eta), 0.5 * (1 - eta**2), -xi * (1 + eta), -0.5 * (1 - eta**2)]
    deta += [-0.5 * (1 - xi**2), -eta * (1 + xi), 0.5 * (1 - xi**2), -eta * (1 - xi)]
    return np.array(dxi), np.array(deta)


@pytest.mark.parametrize("element", ["quad8", "tri6"])
def test_mesh_is_valid(element):
    points, cells, cell_type = platehole.plate_mesh(PLATE, element)
    assert np.all(points[:, 2] == 0.0)
    assert sorted(np.unique(cells)) == list(range(len(points)))  # every node used
    key = np.round(points[:, :2] / 1e-7).astype(np.int64)
    assert len(np.unique(key, axis=0)) == len(points)  # no duplicate nodes
    if cell_type == platehole.VTK_QUADRATIC_QUAD:
        g = np.polynomial.legendre.leggauss(3)
        gp = [(a, b, wa * wb) for a, wa in zip(*g) for b, wb in zip(*g)]
        corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    else:
        gp = [(1 / 6, 1 / 6, 1 / 6), (2 / 3, 1 / 6, 1 / 6), (1 / 6, 2 / 3, 1 / 6)]  # exact, p = 2
        corners = [(0, 0), (1, 0), (0, 1)]
    area, min_det = 0.0, np.inf
    xy = points[cells][:, :, :2]  # cells x nodes x 2
    for xi, eta, wgt in gp + [(a, b, 0.0) for a, b in corners]:
        dxi, deta = parent_derivatives(cell_type, xi, eta)
        jx, jy = np.einsum("k,ckd->cd", dxi, xy), np.einsum("k,ckd->cd", deta, xy)
        det = jx[:, 0] * jy[:, 1] - jx[:, 1] * jy[:, 0]
        min_det = min(min_det, det.min())
        area += wgt * det.sum()
    assert min_det > 0.0  # counter-clockwise seen from +z, no element folded
    # The hole's quadratic arcs make the area exact up to ~(h / a)^4.
    exact = PLATE.width * PLATE.height - np.pi * A**2
    assert area == pytest.approx(exact, rel=1e-6)
    # Edges: interior ones shared by two cells, boundary ones (used once) on the rectangle or
    # on the hole, their mid-side nodes on the true circle.
    corners_per = 4 if cell_type == platehole.VTK_QUADRATIC_QUAD else 3
    edges = {}
    for c in cells:
        for k in range(corners_per):
            a, b, m = c[k], c[(k + 1) % corners_per], c[corners_per + k]
            edges.setdefault((min(a, b), max(a, b)), []).append(m)
    assert all(len(v) in (1, 2) for v in edges.values())
    assert all(v[0] == v[1] for v in edges.values() if len(v) == 2)
    hole = 0
    for (a, b), (m, *rest) in edges.items():
        if rest:
            continue
        tri = points[[a, b, m], :2]
        on_hole = np.abs(np.hypot(tri[:, 0], tri[:, 1]) - A) < 1e-12
        on_edge = (np.isclose(np.abs(tri[:, 0]), PLATE.width / 2, atol=1e-12).all()
                   or np.isclose(np.abs(tri[:, 1]), PLATE.height / 2, atol=1e-12).all())
        assert on_hole.all() or on_edge, tri
        hole += on_hole.all()
    assert hole == 2 * (PLATE.side_elements + PLATE.long_elements)


@pytest.mark.parametrize("element", ["quad8", "tri6"])
def test_exodus_round_trip(tmp_path, element):
    plate = PLATE.with_(frames=5)
    path = platehole.write_exodus(str(tmp_path / f"plate_{element}.e"), plate, element)
    points, cells, cell_type = platehole.plate_mesh(plate, element)
    r = vtkExodusIIReader()
    r.SetFileName(path)
    r.UpdateInformation()
    r.ApplyDisplacementsOff()
    r.SetAllArrayStatus(r.NODAL, 1)
    r.GenerateGlobalNodeIdArrayOn()
    times = r.GetOutputInformation(0).Get(r.GetExecutive().TIME_STEPS())
    assert np.allclose(times, [0, 0.25, 0.5, 0.75, 1.0], rtol=1e-7, atol=0)
    for t in times:
        r.UpdateTimeStep(t)
        block = r.GetOutput().GetBlock(0).GetBlock(0)
        pd = block.GetPointData()
        gid = ns.vtk_to_numpy(pd.GetArray("GlobalNodeId")) - 1
        assert sorted(gid) == list(range(len(points)))
        conn = ns.vtk_to_numpy(block.GetCells().GetConnectivityArray()).reshape(cells.shape)
        assert np.array_equal(gid[conn], cells)
        assert {block.GetCellType(i) for i in range(block.GetNumberOfCells())} == {cell_type}
        # The file holds doubles; VTK 9.2's reader hands the coordinates out as float32.
        pts = ns.vtk_to_numpy(block.GetPoints().GetData())
        assert np.array_equal(pts, points[gid].astype(pts.dtype))
        ux, uy = platehole.kirsch_displacement(points[gid, 0], points[gid, 1], plate,
                                               load=plate.times()[list(times).index(t)])
        disp = ns.vtk_to_numpy(pd.GetArray("DISP"))
        assert disp.dtype == np.float64
        assert np.array_equal(disp, np.column_stack([ux, uy, 0 * ux]))
    # The product surface reads it the same way (reference points + DISP, time steps).
    mesh = dicraster.read_mesh(path)
    assert len(dicraster.readers.time_steps_of(mesh)) == 5
    mesh.UpdateTimeStep(times[-1])
    out = mesh.GetOutputDataObject(0)
    assert out.GetNumberOfCells() == len(cells) and out.GetPointData().GetArray("DISP")


def small_rig():
    """The demo's rig with a 200 x 160 sensor of 4x larger pixels, aimed at the hole (about
    7.2 px/mm, so the final load moves points by up to ~0.5 px)."""
    return dicraster.stereo_rig(500.0, 20.0, image_size=(200, 160), pixel_size_mm=0.0138,
                                target=(4.0, 1.0, 0.0))


def ray_plane(cam, u, v):
    """World point in z = 0 seen at pixel (u, v) of an undistorted camera."""
    R = np.array(cam.GetRotation()).reshape(3, 3)
    t = np.array(cam.GetTranslation())
    fx, fy, cx, cy, skew = cam.GetIntrinsics()
    yn = (v - cy) / fy
    d = R.T @ np.array([(u - cx - skew * yn) / fx, yn, 1.0])
    c = -R.T @ t
    return c - c[2] / d[2] * d


def project(cam, X):
    p = [0.0, 0.0]
    assert cam.Project(list(map(float, X)), p)
    return np.array(p)


def on_plate(X, margin=0.05):
    return (np.hypot(X[0], X[1]) > A + margin and abs(X[0]) < PLATE.width / 2 - margin
            and abs(X[1]) < PLATE.height / 2 - margin)


def kirsch3(X, load):
    ux, uy = platehole.kirsch_displacement(X[0], X[1], PLATE, load)
    return np.array([float(ux), float(uy), 0.0])


@pytest.fixture(scope="module")
def plate_file(tmp_path_factory):
    return platehole.write_exodus(str(tmp_path_factory.mktemp("plate") / "plate.e"), PLATE)


def test_render_truth_matches_projected_kirsch(plate_file):
    """Frames 0 and 63 at SS = 1 (the truth sample is the pixel centre): displacement_px of the
    material point seen at pixel p in the CURRENT frame is p - project(X), with x = X + u(X) the
    ray-plane point of p (solved for X by fixed-point iteration, |grad u| ~ 1e-3)."""
    cams = small_rig()
    mesh = dicraster.read_mesh(plate_file)  # a port does not keep its algorithm alive
    f = dicraster.vtkDICRasterFilter()
    f.SetInputConnection(0, mesh.GetOutputPort())
    f.SetDisplacementArrayName(platehole.DISPLACEMENT)
    f.SetSubSampling(1)
    f.OutputTruthArraysOn()
    for c in cams:
        f.AddCamera(c)
    rng = np.random.default_rng(7)
    for frame in (0, 63):
        f.UpdateTimeStep(PLATE.times()[frame])
        out = f.GetOutputDataObject(0)
        worst, largest, checked = 0.0, 0.0, 0
        for i, cam in enumerate(cams):
            img = out.GetBlock(i)
            d = dicraster.image_to_numpy(img, "displacement_px")
            ids = dicraster.image_to_numpy(img, "element_id")
            for u, v in zip(rng.integers(0, 200, 300), rng.integers(0, 160, 300)):
                x = ray_plane(cam, u, v)
                X = x.copy()
                for _ in range(8):
                    X = x - kirsch3(X, PLATE.times()[frame])
                if not on_plate(X):
                    continue
                assert ids[v, u] >= 0
                expected = np.array([u, v], float) - project(cam, X)
                if frame == 0:
                    assert np.array_equal(d[v, u], [0.0, 0.0])
                worst = max(worst, np.abs(d[v, u] - expected).max())
                largest = max(largest, np.abs(expected).max())
                checked += 1
        assert checked > 300
        # What is left is the quadratic elements' interpolation of the Kirsch field (3e-5 px).
        assert worst < 2e-4, worst
    assert largest > 0.3


def test_subset_truth_is_lagrangian_kirsch(plate_file, tmp_path):
    """sample_subsets: subset centres of the REFERENCE image; X = ray-plane point, the image
    displacement project(X + u(X)) - project(X) at every frame."""
    cam = small_rig()[1]
    reader = dicraster.read_mesh(plate_file)
    pixels = groundtruth.subset_centres(cam, 12)
    steps = [PLATE.times()[k] for k in (0, 31, 63)]
    truth = groundtruth.sample_subsets(reader, cam, pixels, platehole.DISPLACEMENT, steps)
    assert truth["d_px"].shape == (3, len(pixels), 2)
    hits = 0
    for n, (u, v) in enumerate(pixels):
        X = ray_plane(cam, u, v)
        if np.hypot(X[0], X[1]) < A - 0.01:
            assert truth["cell"][n] == -1 and np.isnan(truth["d_px"][:, n]).all()
        if not on_plate(X):
            continue
        hits += 1
        assert truth["cell"][n] >= 0
        assert np.abs(truth["X"][n] - X).max() < 1e-5  # float32 node coordinates
        for k, t in enumerate(steps):
            U = kirsch3(X, t)
            assert np.abs(truth["U"][k, n] - U).max() < 2e-5  # FE interpolation, 5e-6
            expected = project(cam, X + U) - project(cam, X)
            assert np.abs(truth["d_px"][k, n] - expected).max() < 2e-4
    assert hits > 100
    npz = groundtruth.write_subsets(str(tmp_path / "s.npz"), truth)
    assert np.array_equal(np.load(npz)["d_px"], truth["d_px"], equal_nan=True)
    csv = np.loadtxt(groundtruth.write_subsets(str(tmp_path / "s.csv"), truth), delimiter=",",
                     skiprows=1)
    assert csv.shape == (3 * len(pixels), 15)
    assert np.array_equal(csv[len(pixels):2 * len(pixels), 13:15], truth["d_px"][1],
                          equal_nan=True)
    # The command line gives the same samples for the camera's calibration file.
    assert cam.WriteOpenCVFile(str(tmp_path / "cam.yaml"))
    assert groundtruth.main(["--input", plate_file, "--displacement", "DISP", "--camera",
                             str(tmp_path / "cam.yaml"), "--step", "12", "--output",
                             str(tmp_path / "cli.npz")]) == 0
    cli = np.load(tmp_path / "cli.npz")
    assert np.array_equal(cli["d_px"][[0, 31, 63]], truth["d_px"], equal_nan=True)


def parse_opencv_yaml(path):
    """The !!opencv-matrix entries and integers of a cv::FileStorage YAML file (a tiny parser,
    so that the test needs neither OpenCV's Python module nor PyYAML)."""
    import re
    text = open(path).read()
    assert text.startswith("%YAML:1.0\n---\n")
    out = {k: int(v) for k, v in re.findall(r"^(\w+): (-?\d+)$", text, re.M)}
    for name, rows, cols, data in re.findall(
            r"^(\w+): !!opencv-matrix\s+rows: (\d+)\s+cols: (\d+)\s+dt: d\s+data: \[([^\]]*)\]",
            text, re.M):
        out[name] = np.array([float(x) for x in data.split(",")]).reshape(int(rows), int(cols))
    return out


def test_stereo_calibration_file(tmp_path):
    cam0, cam1 = dicraster.stereo_rig(500.0, 20.0)
    y = parse_opencv_yaml(groundtruth.write_stereo_calibration(str(tmp_path / "s.yaml"), cam0,
                                                               cam1))
    assert (y["image_width"], y["image_height"]) == (2464, 2056)
    for K, D, cam in (("K1", "D1", cam0), ("K2", "D2", cam1)):
        fx, fy, cx, cy, skew = cam.GetIntrinsics()
        assert np.array_equal(y[K], [[fx, skew, cx], [0, fy, cy], [0, 0, 1]])
        assert y[D].shape == (1, 5) and not y[D].any()
    assert y["T"].shape == (3, 1)
    # The baseline of a 20 deg rig at 500 mm: 2 * 500 * sin(10 deg).
    assert np.linalg.norm(y["T"]) == pytest.approx(1000 * np.sin(np.radians(10)), rel=1e-12)
    rng = np.random.default_rng(3)
    for X in rng.uniform(-30, 30, (5, 3)):
        c0 = np.array(cam0.GetRotation()).reshape(3, 3) @ X + cam0.GetTranslation()
        c1 = np.array(cam1.GetRotation()).reshape(3, 3) @ X + cam1.GetTranslation()
        assert np.allclose(y["R"] @ c0 + y["T"][:, 0], c1, atol=1e-9)
        p0, p1 = np.append(project(cam0, X), 1.0), np.append(project(cam1, X), 1.0)
        assert abs(p1 @ y["F"] @ p0) < 1e-9 * np.linalg.norm(y["F"]) * 2464**2
        assert abs((c1 / c1[2]) @ y["E"] @ (c0 / c0[2])) < 1e-12 * np.linalg.norm(y["E"])


def test_demo_driver_writes_the_sequence(tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("plate_hole_demo", DEMO)
    demo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(demo)
    assert demo.main(["--output", str(tmp_path), "--scale", "0.05", "--frames", "3",
                      "--subsets", "10"]) == 0
    printed = capsys.readouterr().out
    assert "MPx/s" in printed and str(tmp_path) in printed
    names = set(os.listdir(tmp_path))
    expected = {"plate_with_hole_quad8.e", "cam0.yaml", "cam1.yaml", "stereo.yaml",
                "stereo_pyvale.csv", "cam0_subsets.npz", "cam1_subsets.npz"}
    expected |= {f"cam{i}_{k:04d}{s}.tiff" for i in (0, 1) for k in range(3)
                 for s in ("", "_u", "_v")}
    assert names == expected
    from PIL import Image  # an independent TIFF decoder
    grey = np.array(Image.open(tmp_path / "cam0_0002.tiff"))
    assert grey.dtype == np.uint8 and grey.shape == (103, 123) and grey.max() > 150
    u0 = np.array(Image.open(tmp_path / "cam0_0000_u.tiff"))
    u2 = np.array(Image.open(tmp_path / "cam0_0002_u.tiff"))
    assert u0.dtype == np.float32 and u0.shape == grey.shape
    assert 0.2 < np.isnan(u0).mean() < 0.9  # NaN off the specimen
    assert np.nanmax(np.abs(u0)) == 0.0 and 0.05 < np.nanmax(np.abs(u2)) < 0.2
    cam = dicraster.vtkDICCamera()
    assert cam.ReadOpenCVFile(str(tmp_path / "cam1.yaml"))
    assert tuple(cam.GetImageSize()) == (123, 103)
