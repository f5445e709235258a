"""vtkDICCamera against independent references: VTK's own world-to-display transform, OpenCV's
cv::FileStorage YAML layout, a Rodrigues formula other than ours, and the pinhole + Brown-Conrady
equations written out by hand.

Pixel relation to VTK (derived in vtkDICCamera.h): VTK display pixel i covers [i, i + 1] from the
lower-left corner of a w x h window; our pixel u covers [u - 1/2, u + 1/2] from the top-left, so a
point at display (x, y) is at u = x - 1/2, v = h - y - 1/2.
"""
import math
import os
import random

import numpy as np
import pytest
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkRenderingCore import vtkCamera, vtkCoordinate, vtkRenderer, vtkRenderWindow
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the render window and renderer factories)

from dicraster.DICRasterFilters import vtkDICCamera

try:
    from scipy.spatial.transform import Rotation as ScipyRotation
except ImportError:  # pragma: no cover - scipy is optional
    ScipyRotation = None


class Errors:
    """Collects an object's vtkErrorMacro messages (and keeps them off stderr)."""

    def __init__(self, obj):
        self.messages = []
        obj.AddObserver("ErrorEvent", self.record)

    @calldata_type(VTK_STRING)
    def record(self, _obj, _event, message):
        self.messages.append(message)

    def text(self):
        return "\n".join(self.messages)


def quiet_camera():
    camera = vtkDICCamera()
    return camera, Errors(camera)


# --- VTK render view -------------------------------------------------------------------------


def make_renderer(w, h):
    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(w, h)
    renderer = vtkRenderer()
    window.AddRenderer(renderer)
    return window, renderer


def vtk_pixel(renderer, h, world):
    """(u, v) of a world point as VTK's renderer maps it, in our pixel convention."""
    renderer.SetWorldPoint(world[0], world[1], world[2], 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return x - 0.5, h - y - 0.5


def coordinate_pixel(renderer, h, world):
    """The same through vtkCoordinate, VTK's other world-to-display path."""
    coordinate = vtkCoordinate()
    coordinate.SetCoordinateSystemToWorld()
    coordinate.SetValue(*world)
    x, y = coordinate.GetComputedDoubleDisplayValue(renderer)
    return x - 0.5, h - y - 0.5


def points_in_view(vtk_cam, rng, count=20):
    """World points spread over the view of a vtkCamera, at several depths."""
    position = np.array(vtk_cam.GetPosition())
    forward = np.array(vtk_cam.GetDirectionOfProjection())
    up = np.array(vtk_cam.GetViewUp())
    up = up - up.dot(forward) * forward
    up /= np.linalg.norm(up)
    right = np.cross(forward, up)
    half = math.tan(math.radians(vtk_cam.GetViewAngle()) / 2.0)
    points = []
    for _ in range(count):
        depth = rng.uniform(0.5, 3.0) * vtk_cam.GetDistance()
        a, b = rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9)
        points.append(position + depth * (forward + a * half * right + b * half * up))
    return points


VTK_CAMERAS = [
    # (w, h, position, focal point, view up, view angle, window centre, horizontal angle)
    (640, 480, (0, 0, 10), (0, 0, 0), (0, 1, 0), 30.0, (0.0, 0.0), False),
    (2464, 2056, (120, -80, 450), (5, 3, -2), (0.1, 1, 0.2), 9.5, (0.13, -0.07), False),
    (301, 517, (-3, 4, -7), (1, 0.5, 2), (0, 0, 1), 42.0, (-0.31, 0.22), False),
    (800, 600, (1, 2, 3), (-2, 0, 1), (0, 1, 0), 55.0, (0.05, 0.4), True),
]


@pytest.mark.parametrize("setup", VTK_CAMERAS)
def test_set_from_vtk_camera_matches_vtk_world_to_display(setup):
    w, h, position, focal, view_up, angle, centre, horizontal = setup
    window, renderer = make_renderer(w, h)
    vtk_cam = renderer.GetActiveCamera()
    vtk_cam.SetPosition(position)
    vtk_cam.SetFocalPoint(focal)
    vtk_cam.SetViewUp(view_up)
    vtk_cam.SetViewAngle(angle)
    vtk_cam.SetWindowCenter(*centre)
    vtk_cam.SetUseHorizontalViewAngle(horizontal)

    camera, errors = quiet_camera()
    assert camera.SetFromVTKCamera(vtk_cam, w, h), camera.GetLastError()
    assert camera.IsValid(), camera.GetLastError()
    assert tuple(camera.GetImageSize()) == (w, h)
    rng = random.Random(7)
    for world in points_in_view(vtk_cam, rng):
        pixel = [0.0, 0.0]
        assert camera.Project(list(world), pixel), camera.GetLastError()
        for reference in (vtk_pixel(renderer, h, world), coordinate_pixel(renderer, h, world)):
            assert abs(pixel[0] - reference[0]) < 1e-6, (pixel, reference)
            assert abs(pixel[1] - reference[1]) < 1e-6, (pixel, reference)
    assert not errors.messages


def test_principal_point_from_window_centre():
    # The focal point projects to the principal point; VTK's window centre (wx, wy) moves it to
    # display ((1 - wx) w / 2, (1 + wy) h / 2).
    w, h = 400, 300
    window, renderer = make_renderer(w, h)
    vtk_cam = renderer.GetActiveCamera()
    vtk_cam.SetWindowCenter(0.25, -0.5)
    camera = vtkDICCamera()
    assert camera.SetFromVTKCamera(vtk_cam, w, h)
    fx, fy, cx, cy, skew = camera.GetIntrinsics()
    assert cx == pytest.approx(0.75 * w / 2 - 0.5, abs=1e-12)
    assert cy == pytest.approx(h - 1.5 * h / 2 - 0.5, abs=1e-12)
    assert fx == pytest.approx(fy) and skew == 0.0
    assert fy == pytest.approx(h / (2 * math.tan(math.radians(vtk_cam.GetViewAngle()) / 2)))


def our_cameras():
    cameras = []
    a = vtkDICCamera()
    a.SetImageSize(2464, 2056)
    a.SetIntrinsics(14492.75, 14492.75, 1180.25, 1101.5, 0.0)  # off-centre principal point
    a.SetRotationVector(0.1, -0.25, 0.05)
    a.SetTranslation(12.0, -7.0, 480.0)
    cameras.append(a)
    b = vtkDICCamera()
    b.SetImageSize(640, 480)
    b.SetIntrinsics(800.0, 760.0, 300.0, 250.0, 0.0)  # fx != fy: VTK's explicit aspect ratio
    assert b.LookAt([300.0, -200.0, 150.0], [0.0, 10.0, -5.0], [0.0, 0.0, 1.0])
    cameras.append(b)
    return cameras


@pytest.mark.parametrize("index", [0, 1])
def test_apply_to_vtk_camera_matches_vtk_world_to_display(index):
    camera = our_cameras()[index]
    w, h = camera.GetImageSize()
    window, renderer = make_renderer(w, h)
    vtk_cam = renderer.GetActiveCamera()
    assert camera.ApplyToVTKCamera(vtk_cam), camera.GetLastError()
    rng = random.Random(index)
    checked = 0
    for world in points_in_view(vtk_cam, rng):
        pixel = [0.0, 0.0]
        assert camera.Project(list(world), pixel)
        reference = vtk_pixel(renderer, h, world)
        assert abs(pixel[0] - reference[0]) < 1e-6, (pixel, reference)
        assert abs(pixel[1] - reference[1]) < 1e-6, (pixel, reference)
        checked += 1
    assert checked == 20


@pytest.mark.parametrize("index", [0, 1])
def test_vtk_camera_round_trip(index):
    camera = our_cameras()[index]
    vtk_cam = vtkCamera()
    assert camera.ApplyToVTKCamera(vtk_cam)
    back = vtkDICCamera()
    assert back.SetFromVTKCamera(vtk_cam, *camera.GetImageSize()), back.GetLastError()
    assert tuple(back.GetImageSize()) == tuple(camera.GetImageSize())
    assert np.allclose(back.GetIntrinsics(), camera.GetIntrinsics(), rtol=1e-12, atol=1e-9)
    assert np.allclose(back.GetRotation(), camera.GetRotation(), rtol=0, atol=1e-12)
    assert np.allclose(back.GetTranslation(), camera.GetTranslation(), rtol=1e-12, atol=1e-9)


def test_apply_puts_focal_point_at_origin_depth():
    camera = our_cameras()[0]
    vtk_cam = vtkCamera()
    camera.ApplyToVTKCamera(vtk_cam)
    assert vtk_cam.GetDistance() == pytest.approx(camera.GetTranslation()[2])


def test_vtk_cameras_a_pinhole_cannot_be():
    vtk_cam = vtkCamera()
    vtk_cam.SetParallelProjection(1)
    camera, errors = quiet_camera()
    before = camera.GetMTime()
    assert not camera.SetFromVTKCamera(vtk_cam, 100, 100)
    assert "parallel" in camera.GetLastError() and errors.messages
    assert camera.GetMTime() == before  # unchanged
    vtk_cam.SetParallelProjection(0)
    assert not camera.SetFromVTKCamera(vtk_cam, 0, 100)
    assert "0 x 100" in camera.GetLastError()
    assert not camera.SetFromVTKCamera(None, 100, 100)
    # An invalid camera does not touch the vtkCamera.
    assert not camera.ApplyToVTKCamera(vtk_cam)
    assert "width" in camera.GetLastError()
    assert vtk_cam.GetPosition() == (0.0, 0.0, 1.0)


# --- Rodrigues and the forward model ---------------------------------------------------------


def rodrigues_reference(r):
    """Rotation matrix of a rotation vector: scipy if present, else the exponential series."""
    if ScipyRotation is not None:
        return ScipyRotation.from_rotvec(r).as_matrix()
    k = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]], dtype=float)
    result, term = np.eye(3), np.eye(3)
    for n in range(1, 60):
        term = term @ k / n
        result = result + term
    return result


ROTATION_VECTORS = [
    (0.0, 0.0, 0.0),
    (1e-9, -2e-9, 5e-10),
    (0.1, 0.2, 0.3),
    (-1.2, 0.4, 2.0),
    (math.pi - 1e-7, 0.0, 0.0),  # near the half turn, where the axis is hard to recover
    (0.0, (math.pi - 1e-9) / math.sqrt(2), (math.pi - 1e-9) / math.sqrt(2)),
    (2.0, -1.5, 0.7),
]


@pytest.mark.parametrize("rvec", ROTATION_VECTORS)
def test_rodrigues_against_reference(rvec):
    camera = vtkDICCamera()
    camera.SetRotationVector(*rvec)
    R = np.array(camera.GetRotation()).reshape(3, 3)
    assert np.allclose(R, rodrigues_reference(np.array(rvec)), rtol=0, atol=1e-14)
    back = [0.0, 0.0, 0.0]
    camera.GetRotationVector(back)
    assert np.allclose(back, rvec, rtol=0, atol=1e-6 if max(map(abs, rvec)) > 3 else 1e-14)
    if ScipyRotation is not None:
        assert np.allclose(back, ScipyRotation.from_matrix(R).as_rotvec(), rtol=0, atol=1e-6)


def test_rotation_vector_of_random_rotations():
    rng = np.random.default_rng(3)
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, math.pi)
        R = rodrigues_reference(axis * angle)
        camera = vtkDICCamera()
        camera.SetPose(list(R.ravel()), [0.0, 0.0, 0.0])
        r = [0.0, 0.0, 0.0]
        camera.GetRotationVector(r)
        assert np.allclose(r, axis * angle, rtol=0, atol=1e-9), (r, axis * angle)


def test_project_with_distortion_by_hand():
    fx, fy, cx, cy, s = 2400.0, 2380.0, 1010.5, 770.25, 1.5
    k1, k2, p1, p2, k3 = -0.21, 0.09, 0.0012, -0.0008, -0.015
    camera = vtkDICCamera()
    camera.SetImageSize(2048, 1536)
    camera.SetIntrinsics(fx, fy, cx, cy, s)
    camera.SetDistortion(k1, k2, p1, p2, k3)
    camera.SetRotationVector(0.05, -0.1, 0.02)
    camera.SetTranslation(-4.0, 2.5, 300.0)
    world = np.array([40.0, -25.0, 10.0])

    R = rodrigues_reference(np.array([0.05, -0.1, 0.02]))
    X = R @ world + np.array([-4.0, 2.5, 300.0])
    x, y = X[0] / X[2], X[1] / X[2]
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)  # eq. 9
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y  # eq. 10
    u, v = fx * xd + s * yd + cx, fy * yd + cy  # eq. 11

    pixel = [0.0, 0.0]
    assert camera.Project(list(world), pixel), camera.GetLastError()
    assert pixel[0] == pytest.approx(u, abs=1e-9) and pixel[1] == pytest.approx(v, abs=1e-9)
    assert abs(pixel[0] - (fx * x + s * y + cx)) > 1.0  # the distortion matters here


# OpenCV's longer models, written out by hand after cv::projectPoints: rational (k4..k6), thin
# prism (s1..s4) and the tilted sensor of cv::computeTiltProjectionMatrix(tau_x, tau_y).
LONG_MODELS = {
    8: [-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01],
    12: [-0.2, 0.06, 3e-4, -2e-4, -0.005, 0.02, 0.01, 0.0, 1.5e-3, -2e-4, -1e-3, 3e-4],
    14: [-0.25, 0.08, 1e-3, -5e-4, -0.01, 0.05, 0.01, 0.0, 0.01, -0.005, 0.008, 0.002, 0.09, -0.07],
}


def opencv_distort(x, y, k):
    k = list(k) + [0.0] * (14 - len(k))
    r2 = x * x + y * y
    radial = (1 + k[0] * r2 + k[1] * r2 ** 2 + k[4] * r2 ** 3) / (1 + k[5] * r2 + k[6] * r2 ** 2 + k[7] * r2 ** 3)
    xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x) + k[8] * r2 + k[9] * r2 ** 2
    yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y + k[10] * r2 + k[11] * r2 ** 2
    tx, ty = k[12], k[13]
    rot_x = np.array([[1, 0, 0], [0, math.cos(tx), math.sin(tx)], [0, -math.sin(tx), math.cos(tx)]])
    rot_y = np.array([[math.cos(ty), 0, -math.sin(ty)], [0, 1, 0], [math.sin(ty), 0, math.cos(ty)]])
    rot = rot_y @ rot_x
    proj_z = np.array([[rot[2, 2], 0, -rot[0, 2]], [0, rot[2, 2], -rot[1, 2]], [0, 0, 1]])
    v = proj_z @ rot @ np.array([xd, yd, 1.0])
    return v[0] / v[2], v[1] / v[2]


@pytest.mark.parametrize("n", [8, 12, 14])
def test_long_models_project_as_opencv(n):
    fx, fy, cx, cy, s = 2400.0, 2380.0, 1010.5, 770.25, 1.5
    camera, _ = quiet_camera()
    camera.SetImageSize(2048, 1536)
    camera.SetIntrinsics(fx, fy, cx, cy, s)
    camera.SetDistortionCoefficients(LONG_MODELS[n], n)
    camera.SetRotationVector(0.05, -0.1, 0.02)
    camera.SetTranslation(-4.0, 2.5, 300.0)
    assert camera.IsValid(), camera.GetLastError()
    R = rodrigues_reference(np.array([0.05, -0.1, 0.02]))
    for world in ([40.0, -25.0, 10.0], [-60.0, 45.0, -5.0], [0.0, 0.0, 0.0]):
        X = R @ np.array(world) + np.array([-4.0, 2.5, 300.0])
        xd, yd = opencv_distort(X[0] / X[2], X[1] / X[2], LONG_MODELS[n])
        pixel = [0.0, 0.0]
        assert camera.Project(world, pixel), camera.GetLastError()
        assert pixel[0] == pytest.approx(fx * xd + s * yd + cx, abs=1e-9)
        assert pixel[1] == pytest.approx(fy * yd + cy, abs=1e-9)


def test_bad_coefficients_are_refused():
    camera, errors = quiet_camera()
    camera.SetImageSize(100, 100)
    camera.SetIntrinsics(100.0, 100.0, 49.5, 49.5)
    camera.SetDistortionCoefficients([0.1, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, 0.0], 8)
    assert camera.IsValid(), camera.GetLastError()  # k4 is modelled
    coefficients = [0.0] * 14
    coefficients[12] = 1.6  # tau_x beyond 90 degrees
    camera.SetDistortionCoefficients(coefficients, 14)
    assert camera.GetNumberOfDistortionCoefficients() == 14
    assert camera.GetDistortionCoefficients()[12] == 1.6  # stored as given
    assert not camera.IsValid()
    assert "tau_x" in camera.GetLastError()
    pixel = [0.0, 0.0]
    assert not camera.Project([0.0, 0.0, 10.0], pixel)
    assert "tau_x" in errors.text()
    camera.SetDistortionCoefficients([0.1] * 6, 6)
    assert not camera.IsValid() and "6 entries" in camera.GetLastError()
    camera.SetDistortion(0.1, 0.0, 0.0, 0.0)
    assert camera.IsValid() and camera.GetNumberOfDistortionCoefficients() == 5


def test_focal_length_millimetres():
    camera = vtkDICCamera()
    camera.SetImageSize(2464, 2056)
    camera.SetFocalLengthMillimetres(50.0, 0.00345)
    fx, fy, cx, cy, skew = camera.GetIntrinsics()
    assert fx == fy == 50.0 / 0.00345
    assert (cx, cy) == (1231.5, 1027.5)
    camera.SetImageSize(1000, 800)  # the principal point follows until it is set explicitly
    assert camera.GetIntrinsics()[2:4] == (499.5, 399.5)
    camera.SetIntrinsics(fx, fy, 480.0, 390.0, 0.0)
    camera.SetFocalLengthMillimetres(35.0, 0.005)
    assert camera.GetIntrinsics() == (7000.0, 7000.0, 480.0, 390.0, 0.0)
    camera.SetFocalLengthMillimetres(35.0, 0.0)
    assert not camera.IsValid() and "fx" in camera.GetLastError()


def test_name_and_print():
    camera = vtkDICCamera()
    assert camera.GetName() == "camera"
    camera.SetName("left")
    assert camera.GetName() == "left"
    text = str(camera)
    for word in ("Name: left", "ImageSize", "Intrinsics", "DistortionCoefficients", "Rotation",
                 "RotationVector", "Translation"):
        assert word in text


# --- OpenCV files ----------------------------------------------------------------------------


def full_camera():
    camera = vtkDICCamera()
    camera.SetName("cam0")
    camera.SetImageSize(2464, 2056)
    camera.SetIntrinsics(14492.753623188406, 14490.1, 1229.3, 1031.7, 0.25)
    camera.SetDistortion(-0.123456789012345, 0.0987654321, 1.1e-4, -2.3e-4, 0.0123)
    camera.SetRotationVector(0.3, -0.2, 0.1)
    camera.SetTranslation(-101.5, 3.25, 512.125)
    return camera


def same_parameters(a, b):
    assert tuple(a.GetImageSize()) == tuple(b.GetImageSize())
    assert tuple(a.GetIntrinsics()) == tuple(b.GetIntrinsics())
    assert tuple(a.GetDistortionCoefficients()) == tuple(b.GetDistortionCoefficients())
    assert tuple(a.GetRotation()) == tuple(b.GetRotation())
    assert tuple(a.GetTranslation()) == tuple(b.GetTranslation())
    assert a.GetName() == b.GetName()


def test_opencv_round_trip(tmp_path):
    camera = full_camera()
    path = str(tmp_path / "cam0.yaml")
    assert camera.WriteOpenCVFile(path), camera.GetLastError()
    text = open(path).read()
    assert text.startswith("%YAML:1.0")
    for key in ("camera_matrix", "distortion_coefficients", "R:", "T:", "image_width",
                "image_height", "!!opencv-matrix"):
        assert key in text
    back = vtkDICCamera()
    assert back.ReadOpenCVFile(path), back.GetLastError()
    same_parameters(camera, back)  # bit for bit: cv::FileStorage writes 17 significant digits
    assert sorted(os.listdir(tmp_path)) == ["cam0.yaml"]  # no temporary left behind


@pytest.mark.parametrize("n", [8, 12, 14])
def test_opencv_round_trip_long_model(tmp_path, n):
    camera = full_camera()
    camera.SetDistortionCoefficients(LONG_MODELS[n], n)
    path = str(tmp_path / "long.yml")
    assert camera.WriteOpenCVFile(path), camera.GetLastError()
    back = vtkDICCamera()
    assert back.ReadOpenCVFile(path), back.GetLastError()
    assert back.GetNumberOfDistortionCoefficients() == n
    same_parameters(camera, back)


# Exactly what cv::FileStorage writes (OpenCV 4, YAML): header, "---", !!opencv-matrix nodes with
# rows/cols/dt/data, doubles as %.16e with trailing zeros trimmed ("0." and "1."). A real
# calibration writes its distortion as 1x5 and may give the rotation as rvec; dt "f" is float.
OPENCV_YAML = """%YAML:1.0
---
image_width: 1920
image_height: 1200
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 4.8523515489120972e+03, 0., 9.6311225305671237e+02, 0.,
       4.8511239125618003e+03, 5.9517741395390127e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -1.1752329453128041e-01, 3.5271087451237895e-01,
       -4.2127381237112347e-04, 7.1219334720123412e-04,
       -2.1123787123751234e+00 ]
rvec: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 1.00000001e-01, -2.00000003e-01, 3.00000012e-01 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -1.0250000000000000e+02, 3.5000000000000000e+00,
       6.0012500000000000e+02 ]
"""


def test_read_file_in_opencv_format(tmp_path):
    path = tmp_path / "opencv.yml"
    path.write_text(OPENCV_YAML)
    camera = vtkDICCamera()
    assert camera.ReadOpenCVFile(str(path)), camera.GetLastError()
    assert tuple(camera.GetImageSize()) == (1920, 1200)
    assert camera.GetIntrinsics() == (4.8523515489120972e+03, 4.8511239125618003e+03,
                                      9.6311225305671237e+02, 5.9517741395390127e+02, 0.0)
    assert camera.GetDistortionCoefficients() == (
        -1.1752329453128041e-01, 3.5271087451237895e-01, -4.2127381237112347e-04,
        7.1219334720123412e-04, -2.1123787123751234e+00)
    rvec = np.array([0.1, -0.2, 0.3], dtype=np.float32).astype(float)
    R = np.array(camera.GetRotation()).reshape(3, 3)
    assert np.allclose(R, rodrigues_reference(rvec), rtol=0, atol=1e-14)
    assert camera.GetTranslation() == (-102.5, 3.5, 600.125)
    assert camera.GetName() == "camera"  # no camera_name key: unchanged


def write_variant(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def drop_node(text, key):
    """The YAML without the top-level node `key` (its line and its indented continuation)."""
    out, skipping = [], False
    for line in text.splitlines(keepends=True):
        if line.startswith(key + ":"):
            skipping = True
            continue
        if skipping and line.startswith(" "):
            continue
        skipping = False
        out.append(line)
    return "".join(out)


@pytest.mark.parametrize("key", ["image_width", "image_height", "camera_matrix", "T"])
def test_missing_key(tmp_path, key):
    path = write_variant(tmp_path, "missing.yml", drop_node(OPENCV_YAML, key))
    camera, errors = quiet_camera()
    camera.SetName("unchanged")
    before = camera.GetMTime()
    assert not camera.ReadOpenCVFile(path)
    assert key in camera.GetLastError() and path in camera.GetLastError()
    assert key in errors.text()
    assert camera.GetMTime() == before


def test_missing_rotation(tmp_path):
    path = write_variant(tmp_path, "norot.yml", drop_node(OPENCV_YAML, "rvec"))
    camera, _ = quiet_camera()
    assert not camera.ReadOpenCVFile(path)
    assert "'R'" in camera.GetLastError() and "rvec" in camera.GetLastError()


def test_no_distortion_key_means_none(tmp_path):
    path = write_variant(tmp_path, "nodist.yml", drop_node(OPENCV_YAML, "distortion_coefficients"))
    camera = vtkDICCamera()
    assert camera.ReadOpenCVFile(path), camera.GetLastError()
    assert camera.GetNumberOfDistortionCoefficients() == 0


@pytest.mark.parametrize("old,new,key", [
    ("   rows: 3\n   cols: 3\n   dt: d\n   data: [ 4.85",
     "   rows: 1\n   cols: 9\n   dt: d\n   data: [ 4.85", "camera_matrix"),
    ("image_width: 1920", "image_width: wide", "image_width"),
    ("T: !!opencv-matrix\n   rows: 3", "T: !!opencv-matrix\n   rows: 2", "T"),
    ("0., 0., 1. ]", "0., 0., 2. ]", "camera_matrix"),
    ("rvec: !!opencv-matrix", "rvec: 0.3\nunused: !!opencv-matrix", "rvec"),  # a scalar
    ("   rows: 1\n   cols: 5", "   rows: 2\n   cols: 5", "distortion_coefficients"),
])
def test_malformed_key(tmp_path, old, new, key):
    assert old in OPENCV_YAML
    path = write_variant(tmp_path, "bad.yml", OPENCV_YAML.replace(old, new, 1))
    camera, _ = quiet_camera()
    assert not camera.ReadOpenCVFile(path)
    assert key in camera.GetLastError() and path in camera.GetLastError()


def test_read_long_model_in_opencv_format(tmp_path):
    # A 14-coefficient vector as cv::FileStorage writes it (cv::calibrateCamera with
    # CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL | CALIB_TILTED_MODEL gives 1x14).
    text = OPENCV_YAML.replace("   rows: 1\n   cols: 5", "   rows: 1\n   cols: 14").replace(
        "-2.1123787123751234e+00 ]",
        "-2.1123787123751234e+00, 1.25e-01, -3.5e-02, 4.0000000000000001e-03,\n"
        "       1.0000000000000000e-03, -5.0000000000000001e-04, 2.0e-04, 1.0e-04,\n"
        "       1.2e-02, -8.0000000000000002e-03 ]")
    path = write_variant(tmp_path, "long.yml", text)
    camera = vtkDICCamera()
    assert camera.ReadOpenCVFile(path), camera.GetLastError()
    assert camera.GetDistortionCoefficients() == (
        -1.1752329453128041e-01, 3.5271087451237895e-01, -4.2127381237112347e-04,
        7.1219334720123412e-04, -2.1123787123751234e+00, 0.125, -0.035, 0.004, 0.001, -0.0005,
        0.0002, 0.0001, 0.012, -0.008)
    assert camera.IsValid(), camera.GetLastError()


def test_refused_camera_in_file(tmp_path):
    text = OPENCV_YAML.replace("   rows: 1\n   cols: 5", "   rows: 1\n   cols: 14").replace(
        "-2.1123787123751234e+00 ]", "-2.1123787123751234e+00, 0., 0., 0., 0., 0., 0., 0., 2., 0. ]")
    path = write_variant(tmp_path, "tilt.yml", text)
    camera, _ = quiet_camera()
    assert not camera.ReadOpenCVFile(path)
    assert "tau_x" in camera.GetLastError() and path in camera.GetLastError()


def test_unreadable_files(tmp_path):
    camera, errors = quiet_camera()
    missing = str(tmp_path / "nowhere.yml")
    assert not camera.ReadOpenCVFile(missing)
    assert missing in camera.GetLastError()
    garbage = tmp_path / "garbage.yml"
    garbage.write_bytes(b"\x00\xff\x13 not yaml {{{ [[[")
    assert not camera.ReadOpenCVFile(str(garbage))
    assert str(garbage) in camera.GetLastError()
    assert not camera.ReadOpenCVFile(str(tmp_path))  # a directory
    assert len(errors.messages) == 3


def test_truncated_files(tmp_path):
    source = tmp_path / "full.yaml"
    assert full_camera().WriteOpenCVFile(str(source))
    text = source.read_text()
    tail = text.rindex("T:")  # everything up to the last node's data is required
    for cut in [5, 12, len(text) // 4, len(text) // 2, (3 * len(text)) // 4, tail + 5,
                len(text) - 20, len(text) - 3]:
        path = write_variant(tmp_path, "cut.yaml", text[:cut])
        camera, _ = quiet_camera()
        assert not camera.ReadOpenCVFile(path), (cut, text[:cut])
        assert path in camera.GetLastError(), cut


def test_write_is_atomic(tmp_path):
    camera, errors = quiet_camera()
    camera.SetImageSize(10, 10)
    camera.SetIntrinsics(10.0, 10.0, 4.5, 4.5)
    # A directory that does not exist, and a "directory" that is a file: nothing is written.
    assert not camera.WriteOpenCVFile(str(tmp_path / "no" / "such" / "dir" / "cam.yml"))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert not camera.WriteOpenCVFile(str(blocker / "cam.yml"))
    assert "cam.yml" in camera.GetLastError()
    assert sorted(os.listdir(tmp_path)) == ["file"]

    # Replacing a file: an invalid camera leaves the old file whole; a valid one replaces it.
    target = tmp_path / "cam.yml"
    target.write_text("old contents\n")
    camera.SetIntrinsics(-1.0, 10.0, 4.5, 4.5)
    assert not camera.WriteOpenCVFile(str(target))
    assert target.read_text() == "old contents\n"
    camera.SetIntrinsics(10.0, 10.0, 4.5, 4.5)
    assert camera.WriteOpenCVFile(str(target)), camera.GetLastError()
    back = vtkDICCamera()
    assert back.ReadOpenCVFile(str(target))
    # No distortion is written as five zeros, which every OpenCV reader understands.
    assert back.GetDistortionCoefficients() == (0.0,) * 5
    camera.SetDistortion(0.0, 0.0, 0.0, 0.0, 0.0)
    same_parameters(camera, back)
    assert sorted(os.listdir(tmp_path)) == ["cam.yml", "file"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_write_to_read_only_directory(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        camera, _ = quiet_camera()
        camera.SetImageSize(10, 10)
        camera.SetIntrinsics(10.0, 10.0, 4.5, 4.5)
        assert not camera.WriteOpenCVFile(str(locked / "cam.yml"))
        assert os.listdir(locked) == []
    finally:
        locked.chmod(0o755)
