"""vtkDICRasterFilter's output port 1, "Camera Rig", from Python (/usr/bin/python3 and
pvbatch): one set of lines per camera with its camera_id, the apex at the optical centre -R^T t
(to 1e-9), the corner rays through the sensor's outer corners back-projected here, independently
of Core, with OpenCV's model written out in NumPy (opencv_reference.py: the forward model and its
inverse by Newton's method), distorted cameras included; the outline on the sensor border; the
depth of the bounds' centre; the rig kept when the render fails, and port 0 as it was.
"""
import numpy as np
import pytest

from dicraster import vtkDICCamera, vtkDICRasterFilter
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkPolyData
from vtkmodules.vtkFiltersSources import vtkPlaneSource

from filter_reference import Messages
from opencv_reference import project, sensor_corners, undistort

W, H = 160, 120
CORNERS = sensor_corners(W, H)
RAY, OUTLINE, AXIS = 0, 1, 2

# name, eye, intrinsics (fx, fy, cx, cy, skew), OpenCV distortion coefficients
CAMERAS = [
    ("left", (-120.0, 10.0, 420.0), (170.0, 172.0, 79.5, 59.5, 0.0), ()),
    ("right", (130.0, -15.0, 400.0), (180.0, 178.0, 81.2, 58.1, 0.0),
     (-0.25, 0.08, 1e-3, -8e-4, -0.01)),
    ("wide", (10.0, 160.0, 380.0), (150.0, 150.0, 78.9, 60.7, 2.5),
     (-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01)),
]


def make_camera(name, eye, K, k):
    c = vtkDICCamera()
    c.SetName(name)
    c.SetImageSize(W, H)
    c.SetIntrinsics(*K)
    if k:
        c.SetDistortionCoefficients(k, len(k))
    assert c.LookAt(eye, (5.0, -3.0, 0.0), (0.0, 1.0, 0.0))
    return c


def plate(z=0.0):
    p = vtkPlaneSource()
    p.SetOrigin(-50.0, -40.0, z)
    p.SetPoint1(50.0, -40.0, z)
    p.SetPoint2(-50.0, 40.0, z)
    p.SetResolution(4, 3)
    p.Update()
    return p.GetOutput()


def rig_filter(mesh=None, cameras=CAMERAS, **settings):
    f = vtkDICRasterFilter()
    f.SetInputData(mesh if mesh is not None else plate())
    for spec in cameras:
        f.AddCamera(make_camera(*spec))
    for key, value in settings.items():
        getattr(f, "Set" + key)(value)
    return f


def cells(rig):
    """(camera_id, rig_part, sensor_corner, point coordinates) per cell, in cell order."""
    data = rig.GetCellData()
    ids, parts, corners = (vtk_to_numpy(data.GetArray(n))
                           for n in ("camera_id", "rig_part", "sensor_corner"))
    points = vtk_to_numpy(rig.GetPoints().GetData())
    out = []
    for i in range(rig.GetNumberOfCells()):
        cell_ids = rig.GetCell(i).GetPointIds()
        pts = points[[cell_ids.GetId(j) for j in range(cell_ids.GetNumberOfIds())]]
        out.append((int(ids[i]), int(parts[i]), int(corners[i]), pts))
    return out


def pose(camera):
    R = np.array(camera.GetRotation()).reshape(3, 3)
    t = np.array(camera.GetTranslation())
    return R, t


def test_rig_port_is_polydata_and_images_unchanged():
    f = rig_filter()
    assert f.GetNumberOfOutputPorts() == 2
    f.Update()
    images = f.GetOutput()
    assert images.GetNumberOfBlocks() == len(CAMERAS)
    for i, (name, *_rest) in enumerate(CAMERAS):
        assert images.GetMetaData(i).Get(images.NAME()) == name
        assert images.GetBlock(i).GetDimensions() == (W, H, 1)
    rig = f.GetOutputDataObject(1)
    assert isinstance(rig, vtkPolyData) and rig is f.GetCameraRigOutput()
    assert rig.GetNumberOfLines() == rig.GetNumberOfCells() == 6 * len(CAMERAS)
    names = rig.GetFieldData().GetAbstractArray("camera_name")
    assert [names.GetValue(i) for i in range(names.GetNumberOfValues())] == \
        [c[0] for c in CAMERAS]
    assert "CameraRigOutput (port 1)" in str(f)


def test_apex_corner_rays_axis_and_outline():
    f = rig_filter()
    f.Update()
    rig = f.GetCameraRigOutput()
    centre = np.array([0.0, 0.0, 0.0])  # the plate's bounds' centre
    by_camera = {}
    for cid, part, corner, pts in cells(rig):
        by_camera.setdefault(cid, []).append((part, corner, pts))
    assert sorted(by_camera) == list(range(len(CAMERAS)))
    for cid, (name, eye, K, k) in enumerate(CAMERAS):
        R, t = pose(f.GetCamera(cid))
        apex = -R.T @ t
        assert np.abs(apex - np.array(eye)).max() < 1e-9  # LookAt put it there
        lines = by_camera[cid]
        assert sorted((p, c) for p, c, _ in lines) == \
            [(RAY, 0), (RAY, 1), (RAY, 2), (RAY, 3), (OUTLINE, -1), (AXIS, -1)]
        depth = (R @ centre + t)[2]
        expected = undistort(K, k, CORNERS)
        for part, corner, pts in lines:
            if part == OUTLINE:
                assert np.abs(pts[0] - pts[-1]).max() == 0.0  # closed
                x_cam = (R @ pts.T).T + t
                assert np.abs(x_cam[:, 2] - depth).max() < 1e-9 * depth
                uv = project(K, k, x_cam)
                border = np.minimum(np.abs(uv - [-0.5, -0.5]).min(axis=1),
                                    np.abs(uv - [W - 0.5, H - 0.5]).min(axis=1))
                assert border.max() < 1e-6, (name, border.max())
                assert len(pts) == (5 if not k else 4 * 16 + 1)
                continue
            assert len(pts) == 2
            assert np.abs(pts[0] - apex).max() < 1e-9, (name, part, pts[0], apex)
            x_cam = R @ pts[1] + t
            assert abs(x_cam[2] - depth) < 1e-9 * depth
            if part == AXIS:
                assert np.abs(x_cam[:2]).max() < 1e-9 * depth
                continue
            # The ray through the independently back-projected corner ...
            assert np.abs(x_cam[:2] / x_cam[2] - expected[corner]).max() < 1e-9, \
                (name, corner, x_cam[:2] / x_cam[2], expected[corner])
            # ... which the forward model takes back to the corner pixel.
            uv = project(K, k, x_cam[None, :])[0]
            assert np.abs(uv - CORNERS[corner]).max() < 1e-6, (name, corner, uv)
            if k:  # not where a pinhole of the same intrinsics would put it
                pinhole = project(K, (), x_cam[None, :])[0]
                assert np.abs(pinhole - CORNERS[corner]).max() > 2.0


def test_depth_follows_the_mesh():
    f = rig_filter(cameras=CAMERAS[:1])
    f.Update()
    R, t = pose(f.GetCamera(0))
    axis = [pts for _c, part, _k, pts in cells(f.GetCameraRigOutput()) if part == AXIS][0]
    assert abs((R @ axis[1] + t)[2] - t[2]) < 1e-9  # the plate's centre is the world origin
    f.SetInputData(plate(z=-60.0))
    f.Update()
    axis2 = [pts for _c, part, _k, pts in cells(f.GetCameraRigOutput()) if part == AXIS][0]
    depth = (R @ np.array([0.0, 0.0, -60.0]) + t)[2]
    assert abs((R @ axis2[1] + t)[2] - depth) < 1e-9
    assert abs(depth - t[2]) > 10.0


def test_every_camera_whatever_active_camera():
    f = rig_filter(ActiveCamera=1)
    f.Update()
    assert f.GetOutput().GetBlock(0) is None and f.GetOutput().GetBlock(1) is not None
    ids = vtk_to_numpy(f.GetCameraRigOutput().GetCellData().GetArray("camera_id"))
    assert sorted(set(ids.tolist())) == [0, 1, 2]


def test_rig_kept_when_the_render_fails_and_empty_for_a_bad_camera():
    f = rig_filter(Shading=vtkDICRasterFilter.SHADING_TEXTURE)  # no texture on port 1
    messages = Messages(f)
    f.Update()
    assert any("texture" in e for e in messages.errors), messages.errors
    assert f.GetOutput().GetNumberOfBlocks() == 0
    assert f.GetCameraRigOutput().GetNumberOfLines() == 6 * len(CAMERAS)

    g = rig_filter()
    bad = vtkDICCamera()  # 0 x 0 pixels: invalid
    g.AddCamera(bad)
    messages = Messages(g)
    g.Update()
    assert messages.errors
    assert g.GetCameraRigOutput().GetNumberOfCells() == 0


@pytest.mark.parametrize("update_twice", [False, True])
def test_rig_is_not_rebuilt_without_a_change(update_twice):
    f = rig_filter(cameras=CAMERAS[:1])
    f.Update()
    first = f.GetCameraRigOutput().GetMTime()
    if update_twice:
        f.Update()
        assert f.GetCameraRigOutput().GetMTime() == first  # no re-execution
    f.GetCamera(0).SetTranslation(1.0, 2.0, 400.0)
    f.Update()
    R, t = pose(f.GetCamera(0))
    first_ray = [pts for _c, part, _k, pts in cells(f.GetCameraRigOutput()) if part == RAY][0]
    assert np.abs(first_ray[0] - (-R.T @ t)).max() < 1e-9
