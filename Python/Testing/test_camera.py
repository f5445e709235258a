"""vtkDICCamera from Python: the README's worked example, numerically.

Run by ctest with /usr/bin/python3, pvpython and pvbatch (in build/env.sh's environment); also a
pytest module.
"""
import math
import sys

import dicraster

W, H = 2464, 2056
F = 50.0 / 0.00345  # 50 mm lens, 3.45 um pixels -> 14492.753... px
CX, CY = (W - 1) / 2.0, (H - 1) / 2.0


def close(a, b, tol=1e-9):
    return math.isclose(a, b, rel_tol=0.0, abs_tol=tol)


def make_camera():
    c = dicraster.vtkDICCamera()
    c.SetImageSize(W, H)
    c.SetIntrinsics(F, F, CX, CY, 0.0)
    return c


def test_import():
    from dicraster import vtkDICCamera, vtkDICRasterFilter  # noqa: F401
    assert dicraster.vtkDICCamera is vtkDICCamera


def test_project_identity_pose():
    c = make_camera()
    assert c.IsValid(), c.GetLastError()
    assert tuple(c.GetImageSize()) == (W, H)
    pixel = [0.0, 0.0]
    assert c.Project([10.0, 5.0, 500.0], pixel), c.GetLastError()
    # x_n = 0.02, y_n = 0.01
    assert close(pixel[0], F * 0.02 + CX, 1e-9), pixel
    assert close(pixel[1], F * 0.01 + CY, 1e-9), pixel
    assert close(pixel[0], 1521.355072463768, 1e-6), pixel
    assert close(pixel[1], 1172.4275362318842, 1e-6), pixel
    assert (round(pixel[0]), round(pixel[1])) == (1521, 1172)


def test_project_translation_and_skew():
    c = make_camera()
    c.SetIntrinsics(F, F, CX, CY, 2.0)
    R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    c.SetPose(R, [1.0, -2.0, 400.0])  # x_cam = x_world + t
    pixel = [0.0, 0.0]
    assert c.Project([9.0, 7.0, 100.0], pixel), c.GetLastError()
    xn, yn = 10.0 / 500.0, 5.0 / 500.0
    assert close(pixel[0], F * xn + 2.0 * yn + CX, 1e-9), pixel
    assert close(pixel[1], F * yn + CY, 1e-9), pixel


def test_behind_camera():
    c = make_camera()
    pixel = [0.0, 0.0]
    assert not c.Project([0.0, 0.0, -10.0], pixel)


def test_look_at():
    # Eye on the world z axis 500 mm above the origin, looking at it: the origin projects to the
    # principal point.
    c = make_camera()
    assert c.LookAt([0.0, 0.0, 500.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]), c.GetLastError()
    pixel = [0.0, 0.0]
    assert c.Project([0.0, 0.0, 0.0], pixel), c.GetLastError()
    assert close(pixel[0], CX, 1e-6) and close(pixel[1], CY, 1e-6), pixel
    t = c.GetTranslation()
    assert close(abs(t[2]), 500.0, 1e-9), t


def test_filter_skeleton():
    f = dicraster.vtkDICRasterFilter()
    assert f.GetNumberOfCameras() == 0
    f.AddCamera(make_camera())
    assert f.GetNumberOfCameras() == 1
    f.SetSubSampling(100)
    assert f.GetSubSampling() == 16  # clamped to [1, 16]
    f.SetSubSampling(0)
    assert f.GetSubSampling() == 1
    f.SetBackgroundValue(12.5)
    assert f.GetBackgroundValue() == 12.5


if __name__ == "__main__":
    tests = [(name, fn) for name, fn in sorted(globals().items()) if name.startswith("test_")]
    for name, fn in tests:
        fn()
        print(f"{name}: ok")
    print(f"{len(tests)} tests passed ({sys.executable}, dicraster from {dicraster.__file__})")
