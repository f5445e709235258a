"""The dicraster package's Python helpers: image_to_numpy, stereo_rig, render_sequence, read_mesh.

References are independent of the code under test: hand-built VTK images, rig geometry from R and
t with NumPy, pinhole projections computed here, image files decoded with PIL.
"""
import math
import os

import numpy as np
import pytest
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_QUADRATIC_QUAD, vtkImageData, vtkUnstructuredGrid
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP

import dicraster
from dicraster.images import to_grey_levels
from dicraster.timeseries import TimeSeriesSource

# ---------------------------------------------------------------------------------------------
# image_to_numpy


def vtk_image(w, h, values_of_ij, name="intensity", components=1):
    """A w x h vtkImageData whose point (i, j) holds values_of_ij(i, j) (VTK point order)."""
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    flat = np.array([values_of_ij(i, j) for j in range(h) for i in range(w)], dtype=float)
    arr = numpy_support.numpy_to_vtk(flat.reshape(w * h, components) if components > 1 else flat,
                                     deep=1)
    arr.SetName(name)
    img.GetPointData().AddArray(arr)
    return img


def test_image_to_numpy_orientation():
    w, h = 5, 3
    img = vtk_image(w, h, lambda i, j: 10 * j + i)
    a = dicraster.image_to_numpy(img)
    assert a.shape == (h, w)
    # VTK point (i, j) is sensor column i of row h - 1 - j: row 0 (top) is VTK's j = h - 1.
    for r in range(h):
        for c in range(w):
            assert a[r, c] == 10 * (h - 1 - r) + c
    assert a[0, 0] == 20 and a[h - 1, 0] == 0


def test_image_to_numpy_components_and_copy():
    w, h = 4, 2
    img = vtk_image(w, h, lambda i, j: (i, j, 100 + i + 10 * j), name="rgb", components=3)
    a = dicraster.image_to_numpy(img, "rgb")
    assert a.shape == (h, w, 3)
    assert a[0, 3].tolist() == [3, 1, 113]  # top row = VTK j = 1
    assert a[1, 2].tolist() == [2, 0, 102]
    a[...] = -1  # a copy: the image is unchanged
    assert img.GetPointData().GetArray("rgb").GetTuple3(0) == (0.0, 0.0, 100.0)


def test_image_to_numpy_errors():
    img = vtk_image(3, 2, lambda i, j: 0.0, name="depth")
    with pytest.raises(ValueError, match="intensity"):
        dicraster.image_to_numpy(img)
    with pytest.raises(TypeError):
        dicraster.image_to_numpy(vtkUnstructuredGrid())
    vol = vtkImageData()
    vol.SetDimensions(2, 2, 2)
    with pytest.raises(TypeError, match="2-D"):
        dicraster.image_to_numpy(vol, "depth")


def test_grey_levels_rule():
    # g = floor(clamp((I - lo) / (hi - lo), 0, 1) * M + 1/2)
    g = to_grey_levels([-1.0, 0.0, 0.5 / 255, 1.5 / 255, 0.25, 1.0, 7.0], 8)
    assert g.dtype == np.uint8
    assert g.tolist() == [0, 0, 1, 2, 64, 255, 255]  # 0.25 * 255 = 63.75 -> 64; halves up
    g = to_grey_levels([0.25, 128.0], 16, full_scale=255.0)
    assert g.dtype == np.uint16
    assert g.tolist() == [64, 128 * 257]  # 0.25 / 255 * 65535 = 64.25 -> 64
    assert to_grey_levels([1.0, 3.0], 8, scale=(1.0, 5.0)).tolist() == [0, 128]  # 127.5 -> 128
    with pytest.raises(ValueError, match="non-finite"):
        to_grey_levels([np.nan], 8)


# ---------------------------------------------------------------------------------------------
# stereo_rig


def centre_and_axis(cam):
    R = np.array(cam.GetRotation()).reshape(3, 3)
    t = np.array(cam.GetTranslation())
    return -R.T @ t, R[2], R  # camera centre, optical axis (camera z in world), R


def pinhole(cam, X):
    """u, v of world point X from the camera's R, t and intrinsics (no distortion)."""
    _, _, R = centre_and_axis(cam)
    fx, fy, cx, cy, skew = cam.GetIntrinsics()
    x = R @ np.asarray(X, float) + np.array(cam.GetTranslation())
    return np.array([fx * x[0] / x[2] + skew * x[1] / x[2] + cx, fy * x[1] / x[2] + cy])


@pytest.mark.parametrize("symmetric", [True, False])
@pytest.mark.parametrize("setup", [
    dict(standoff=500.0, angle=25.0, target=(0, 0, 0), up=(0, 1, 0), view=(0, 0, -1)),
    dict(standoff=320.0, angle=60.0, target=(10, -5, 3), up=(0, 0, 1), view=(1, 1, 0)),
])
def test_stereo_rig_geometry(symmetric, setup):
    cam0, cam1 = dicraster.stereo_rig(setup["standoff"], setup["angle"], target=setup["target"],
                                      image_size=(640, 480), focal_length_mm=25,
                                      pixel_size_mm=0.005, up=setup["up"],
                                      view_direction=setup["view"], symmetric=symmetric)
    target = np.array(setup["target"], float)
    view = np.array(setup["view"], float) / np.linalg.norm(setup["view"])
    up = np.array(setup["up"], float)
    right = np.cross(view, up)
    right /= np.linalg.norm(right)
    (c0, a0, R0), (c1, a1, R1) = centre_and_axis(cam0), centre_and_axis(cam1)
    # Angle between the optical axes = stereo angle.
    assert math.degrees(math.acos(np.clip(a0 @ a1, -1, 1))) == pytest.approx(setup["angle"],
                                                                             abs=1e-9)
    for cam, c, a in ((cam0, c0, a0), (cam1, c1, a1)):
        assert np.linalg.norm(c - target) == pytest.approx(setup["standoff"], rel=1e-12)
        # Looks at the target: the axis points from the centre to it, and it projects to (cx, cy).
        assert np.allclose(a, (target - c) / np.linalg.norm(target - c), atol=1e-12)
        fx, fy, cx, cy, skew = cam.GetIntrinsics()
        assert (fx, fy, skew) == pytest.approx((5000.0, 5000.0, 0.0))
        assert (cx, cy) == pytest.approx((319.5, 239.5))
        assert np.allclose(pinhole(cam, target), (cx, cy), atol=1e-9)
        pixel = [0.0, 0.0]
        assert cam.Project(target.tolist(), pixel)
        assert pixel == pytest.approx([cx, cy], abs=1e-6)
        # Image up (-y) leans towards `up`, and the rig rotates about it: no vertical offset.
        assert -(R0 if cam is cam0 else R1)[1] @ up > 0.0  # camera y points down
        assert (c - target) @ up == pytest.approx(0.0, abs=1e-9)
    # Baseline relation.
    assert np.linalg.norm(c1 - c0) == pytest.approx(
        2 * setup["standoff"] * math.sin(math.radians(setup["angle"]) / 2), rel=1e-12)
    # Camera 0 on the left, camera 1 on the right.
    assert (c1 - c0) @ right > 0
    if symmetric:
        assert (c0 - target) @ right < 0 < (c1 - target) @ right
        assert a0 @ view == pytest.approx(math.cos(math.radians(setup["angle"] / 2)), abs=1e-12)
        assert a1 @ view == pytest.approx(a0 @ view, abs=1e-12)
    else:
        assert np.allclose(a0, view, atol=1e-12)
    if hasattr(cam0, "GetName"):
        assert (cam0.GetName(), cam1.GetName()) == ("cam0", "cam1")


def test_stereo_rig_baseline():
    D, b = 400.0, 150.0
    cam0, cam1 = dicraster.stereo_rig(D, None, baseline=b)
    (c0, a0, _), (c1, a1, _) = centre_and_axis(cam0), centre_and_axis(cam1)
    assert np.linalg.norm(c1 - c0) == pytest.approx(b, rel=1e-12)
    assert math.acos(a0 @ a1) == pytest.approx(2 * math.asin(b / (2 * D)), abs=1e-12)
    # Both given and consistent: accepted.
    dicraster.stereo_rig(D, math.degrees(2 * math.asin(b / (2 * D))), baseline=b)


@pytest.mark.parametrize("kwargs, match", [
    (dict(standoff=0.0, stereo_angle_deg=20), "standoff"),
    (dict(standoff=-5.0, stereo_angle_deg=20), "standoff"),
    (dict(standoff=100.0, stereo_angle_deg=0.0), "angle"),
    (dict(standoff=100.0, stereo_angle_deg=180.0), "angle"),
    (dict(standoff=100.0, stereo_angle_deg=None), "baseline"),
    (dict(standoff=100.0, stereo_angle_deg=None, baseline=250.0), "baseline"),
    (dict(standoff=100.0, stereo_angle_deg=20.0, baseline=50.0), "disagrees"),
    (dict(standoff=100.0, stereo_angle_deg=20.0, up=(0, 0, 1)), "parallel"),
    (dict(standoff=100.0, stereo_angle_deg=20.0, image_size=(0, 10)), "image size"),
    (dict(standoff=100.0, stereo_angle_deg=20.0, focal_length_mm=0), "focal"),
])
def test_stereo_rig_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        dicraster.stereo_rig(**kwargs)


# ---------------------------------------------------------------------------------------------
# render_sequence on a quad8 plate translating rigidly

PLATE = 20.0                               # mm, centred on the origin, z = 0
STEP = np.array([1.5, 1.0, 0.0])           # rigid translation per time step (mm)
TIMES = [0.0, 1.0, 2.0]


def quad8_plate(n=2, size=PLATE):
    """n x n quad8 elements on [-size/2, size/2]^2, with TCoords (s, t) = (x, y) / size + 1/2."""
    h = size / (2 * n)
    ids, pts = {}, []
    for j in range(2 * n + 1):
        for i in range(2 * n + 1):
            if i % 2 and j % 2:
                continue
            ids[i, j] = len(pts)
            pts.append((-size / 2 + i * h, -size / 2 + j * h, 0.0))
    ug = vtkUnstructuredGrid()
    points = vtkPoints()
    points.SetData(numpy_support.numpy_to_vtk(np.array(pts), deep=1))
    ug.SetPoints(points)
    ug.Allocate(n * n)
    for ej in range(n):
        for ei in range(n):
            i, j = 2 * ei, 2 * ej
            nodes = [(i, j), (i + 2, j), (i + 2, j + 2), (i, j + 2),
                     (i + 1, j), (i + 2, j + 1), (i + 1, j + 2), (i, j + 1)]
            ug.InsertNextCell(VTK_QUADRATIC_QUAD, 8, [ids[k] for k in nodes])
    tc = numpy_support.numpy_to_vtk(np.array(pts)[:, :2] / size + 0.5, deep=1)
    tc.SetName("TCoords")
    ug.GetPointData().SetTCoords(tc)
    return ug


class TranslatingPlate(TimeSeriesSource):
    """The quad8 plate at reference points, with point array "disp" = t * STEP at time t."""

    def __init__(self):
        super().__init__(TIMES, mesh=quad8_plate())

    def point_arrays(self, t):
        return {"disp": np.tile(t * STEP, (self.mesh.GetNumberOfPoints(), 1))}


W, H = 200, 150


def rig():
    # f = 1000 px: the 20 mm plate at 300 mm spans about 67 px.
    return dicraster.stereo_rig(300.0, 20.0, image_size=(W, H), focal_length_mm=50.0,
                                pixel_size_mm=0.05)


def decode(path):
    Image = pytest.importorskip("PIL.Image")
    with Image.open(path) as im:
        return np.array(im)


def polygon_centroid(p):
    """Area centroid of the polygon with vertices p (n x 2), shoelace formula."""
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6 * area)


def no_temporaries(directory):
    return [f for f in os.listdir(directory) if f.endswith(".tmp") or f.startswith(".")]


def test_render_sequence_files_and_16_bit_scaling(tmp_path):
    cams = rig()
    written = dicraster.render_sequence(
        TranslatingPlate(), cams, tmp_path, displacement="disp", format="png", bit_depth=16,
        progress=False, shading="analytic", analytic_function="constant",
        analytic_parameters=(0.25, 0, 0, 0, 0, 0), subsampling=2)
    images = sorted(f for f in os.listdir(tmp_path) if f.endswith(".png"))
    assert images == [f"cam{c}_{k:04d}.png" for c in (0, 1) for k in range(3)]
    assert sorted(os.path.basename(f) for f in written) == sorted(images + ["cam0.yaml",
                                                                          "cam1.yaml"])
    assert (tmp_path / "cam0.yaml").is_file() and (tmp_path / "cam1.yaml").is_file()
    assert no_temporaries(tmp_path) == []
    expected = math.floor(0.25 * 65535 + 0.5)  # 16384: the documented rule, full scale 1.0
    for name in images:
        a = decode(tmp_path / name)
        assert a.shape == (H, W), name
        assert a.dtype == np.uint16 or a.max() > 255, (name, a.dtype)
        assert int(a.max()) == expected, name
        values, counts = np.unique(a[a > 0], return_counts=True)
        assert values[np.argmax(counts)] == expected  # the plate's interior
        assert a[0, 0] == 0  # background
    # The calibration files describe the cameras rendered.
    back = dicraster.vtkDICCamera()
    assert back.ReadOpenCVFile(str(tmp_path / "cam1.yaml")), back.GetLastError()
    assert np.allclose(back.GetIntrinsics(), cams[1].GetIntrinsics())
    assert np.allclose(back.GetRotation(), cams[1].GetRotation(), atol=1e-12)


def test_render_sequence_texture_full_scale(tmp_path):
    # An 8-bit texture of constant 128: full scale 255, so 128 in an 8-bit file and
    # 128 / 255 * 65535 = 128 * 257 in a 16-bit one; (lo, hi) = (0, 512) halves it.
    tex = vtkImageData()
    tex.SetDimensions(8, 8, 1)
    arr = numpy_support.numpy_to_vtk(np.full(64, 128, dtype=np.uint8), deep=1)
    tex.GetPointData().SetScalars(arr)
    plate = quad8_plate()
    cam = rig()[0]
    for bits, scale, expected in ((8, None, 128), (16, None, 128 * 257), (8, (0, 512), 64)):
        out = tmp_path / f"{bits}-{scale}"
        dicraster.render_sequence(plate, [cam], out, texture=tex, format="tiff", bit_depth=bits,
                                  scale=scale, progress=False)
        a = decode(out / "cam0_0000.tiff")
        assert a.shape == (H, W)
        assert int(a.max()) == expected, (bits, scale)


def test_render_sequence_motion_matches_projection(tmp_path):
    """The plate's silhouette centroid in each frame and camera against the analytic projection of
    its translated corners (a flat quadrilateral projects to a quadrilateral)."""
    cams = rig()
    dicraster.render_sequence(TranslatingPlate(), cams, tmp_path, displacement="disp",
                              format="tiff", bit_depth=16, progress=False, subsampling=16)
    corners = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * PLATE / 2
    v, u = np.mgrid[0:H, 0:W]  # pixel (u, v) has its centre at (u, v); row 0 = top
    for c, cam in enumerate(cams):
        measured, analytic = [], []
        for k, t in enumerate(TIMES):
            a = decode(tmp_path / f"cam{c}_{k:04d}.tiff").astype(float)
            assert a.shape == (H, W)
            measured.append(np.array([(a * u).sum(), (a * v).sum()]) / a.sum())
            analytic.append(polygon_centroid(np.array([pinhole(cam, X + t * STEP)
                                                       for X in corners])))
        measured, analytic = np.array(measured), np.array(analytic)
        # Point sub-samples quantise an edge's coverage by up to 1/(2S) px, coherently along it:
        # S = 16 keeps the centroid within about 0.02 px.
        assert np.abs(measured - analytic).max() < 0.03, (measured, analytic)
        motion = measured[1:] - measured[0]
        assert np.linalg.norm(motion[-1]) > 5.0  # it does move (about 10 px over two steps)
        assert np.abs(motion - (analytic[1:] - analytic[0])).max() < 0.02
        # +y in the world is up in the image: v decreases.
        assert motion[-1][1] < 0


def test_render_sequence_subset_and_pattern(tmp_path):
    files = dicraster.render_sequence(TranslatingPlate(), rig()[0], tmp_path, time_steps=[2.0],
                                      displacement="disp", format="bmp", progress=False,
                                      name_pattern="{camera}-f{frame}-t{time:.1f}.{ext}")
    assert sorted(os.path.basename(f) for f in files) == ["cam0-f2-t2.0.bmp", "cam0.yaml"]
    assert decode(tmp_path / "cam0-f2-t2.0.bmp").shape[:2] == (H, W)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(format="jpeg"), ValueError, "format"),
    (dict(format="bmp", bit_depth=16), ValueError, "8-bit"),
    (dict(bit_depth=7), ValueError, "bit depth"),
    (dict(scale=(1.0, 1.0)), ValueError, "scale"),
    (dict(name_pattern="{camera}.{ext}"), ValueError, "twice"),
    (dict(name_pattern="{nope}"), ValueError, "name_pattern"),
    (dict(no_such_option=3), TypeError, "no_such_option"),
    (dict(displacement="nope"), RuntimeError, "nope"),
])
def test_render_sequence_errors(tmp_path, kwargs, error, match):
    args = dict(displacement="disp", progress=False)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        dicraster.render_sequence(TranslatingPlate(), rig(), tmp_path, **args)
    assert [f for f in os.listdir(tmp_path) if not f.endswith(".yaml")] == []


# ---------------------------------------------------------------------------------------------
# read_mesh


def test_read_mesh_exodus_keeps_reference_points(tmp_path):
    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    path = str(tmp_path / "plate.e")
    writer = vtkExodusIIWriter()
    writer.SetFileName(path)
    source = TranslatingPlate()  # referenced: the pipeline alone does not keep it alive
    writer.SetInputConnection(source.GetOutputPort())
    writer.WriteAllTimeStepsOn()
    writer.Write()
    mesh = dicraster.read_mesh(path)
    mesh.UpdateInformation()
    assert list(mesh.GetOutputInformation(0).Get(SDDP.TIME_STEPS())) == TIMES
    mesh.UpdateTimeStep(2.0)
    out = mesh.GetOutputDataObject(0)
    assert out.GetClassName() == "vtkUnstructuredGrid"
    assert out.GetNumberOfCells() == 4
    disp = numpy_support.vtk_to_numpy(out.GetPointData().GetArray("disp"))
    assert np.allclose(disp, 2.0 * STEP)
    # ApplyDisplacements off: the points are the reference plate, not the translated one.
    pts = numpy_support.vtk_to_numpy(out.GetPoints().GetData())
    assert np.allclose(pts.min(axis=0), [-PLATE / 2, -PLATE / 2, 0])


def test_read_mesh_series(tmp_path):
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    src = TranslatingPlate()
    entries = []
    for k, t in enumerate(TIMES):
        src.UpdateTimeStep(t)
        w = vtkXMLUnstructuredGridWriter()
        w.SetFileName(str(tmp_path / f"plate_{k}.vtu"))
        w.SetInputData(src.GetOutputDataObject(0))
        w.Write()
        entries.append(f'<DataSet timestep="{t}" part="0" file="plate_{k}.vtu"/>')
    (tmp_path / "plate.pvd").write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n'
        + "\n".join(entries) + "\n</Collection>\n</VTKFile>\n")
    mesh = dicraster.read_mesh(tmp_path / "plate.pvd")
    mesh.UpdateTimeStep(1.0)
    disp = mesh.GetOutputDataObject(0).GetPointData().GetArray("disp")
    assert disp.GetTuple3(0) == pytest.approx(tuple(STEP))
    one = dicraster.read_mesh(tmp_path / "plate_2.vtu")
    one.Update()
    assert one.GetOutputDataObject(0).GetNumberOfCells() == 4


def test_read_mesh_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.e"):
        dicraster.read_mesh(tmp_path / "missing.e")
    (tmp_path / "bad.e").write_bytes(b"not an exodus file")
    with pytest.raises(ValueError, match="bad.e"):
        dicraster.read_mesh(tmp_path / "bad.e")
    (tmp_path / "mesh.stl2").write_text("x")
    with pytest.raises(ValueError, match="unknown mesh format"):
        dicraster.read_mesh(tmp_path / "mesh.stl2")


def test_planar_texture_coordinates():
    pts = np.array([[0, 0, 0], [4, 0, 0], [4, 2, 0], [0, 2, 0]], float)
    # Tilted out of the xy plane: the projection uses the best-fit plane, not a world axis.
    c, s = math.cos(0.3), math.sin(0.3)
    rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    from dicraster.readers import planar_coordinates
    st = planar_coordinates(pts @ rot.T + [5, 6, 7])
    assert st.min() == pytest.approx(0.0, abs=1e-12)
    extent = st.max(axis=0) - st.min(axis=0)
    assert sorted(extent) == pytest.approx([0.5, 1.0])  # aspect kept: 4 x 2 -> 1 x 0.5
