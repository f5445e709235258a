"""Runs Examples/ParaView/render_stereo.py under pvbatch as a user would and checks its files.

Usage: /usr/bin/python3 test_render_stereo.py <pvbatch> <render_stereo.py>
(in build/env.sh's environment, so that pvbatch finds the plugin and Python finds dicraster)

The PNGs are decoded with VTK's PNG reader (not the writer's in-memory image) and must have the
requested size, speckle contrast on the plate and background at the corners; the calibration files
must describe the requested rig (read back with vtkDICCamera, checked with plain NumPy geometry).
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

from dicraster import vtkDICCamera

PVBATCH, SCRIPT = sys.argv[1:3]
W, H = 320, 256
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def render(out, *extra):
    command = [PVBATCH, "--force-offscreen-rendering", SCRIPT, "--out", out,
               "--image-size", str(W), str(H), "--sub-sampling", "2", "--stereo-angle", "16",
               *extra]
    run = subprocess.run(command, env=ENV, capture_output=True, text=True, timeout=240)
    print(run.stdout, run.stderr, sep="\n")
    assert run.returncode == 0, run.returncode


def read_png(path):
    assert os.path.isfile(path), path
    reader = vtkPNGReader()
    assert reader.CanReadFile(path), path
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    scalars = image.GetPointData().GetScalars()
    assert image.GetDimensions() == (W, H, 1), image.GetDimensions()
    assert scalars.GetNumberOfComponents() == 1 and scalars.GetDataTypeAsString() == \
        "unsigned char", (scalars.GetNumberOfComponents(), scalars.GetDataTypeAsString())
    return vtk_to_numpy(scalars).reshape(H, W)[::-1].astype(float)


def read_camera(path):
    camera = vtkDICCamera()
    assert camera.ReadOpenCVFile(path), camera.GetLastError()
    assert tuple(camera.GetImageSize()) == (W, H)
    R = np.array(camera.GetRotation()).reshape(3, 3)
    t = np.array(camera.GetTranslation())
    fx, fy, cx, cy, _ = camera.GetIntrinsics()
    return R, t, np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])


def project(camera, point):
    R, t, K = camera
    p = K @ (R @ np.asarray(point, float) + t)
    return p[:2] / p[2]


def check_outputs(out, framed=True):
    pictures = [read_png(os.path.join(out, "camera%d.png" % i)) for i in range(2)]
    for picture in pictures:
        centre = picture[H // 2 - 60:H // 2 + 60, W // 2 - 80:W // 2 + 80]
        assert centre.std() > 40.0, centre.std()
        assert 60.0 < centre.mean() < 200.0, centre.mean()
        if framed:  # the whole plate in view: background at the corners
            assert picture[0, 0] == 0 and picture[-1, -1] == 0, (picture[0, 0], picture[-1, -1])
    cameras = [read_camera(os.path.join(out, "camera%d.yaml" % i)) for i in range(2)]
    # Each picture's plate edges are where its calibration file projects the plate's edges.
    for picture, camera in zip(pictures, cameras) if framed else ():
        row = H // 2
        covered = np.nonzero(picture[row] > 0)[0]
        for edge, seen in (([[0, 0, 0], [0, 80, 0]], covered.min()),
                           ([[100, 0, 0], [100, 80, 0]], covered.max())):
            a, b = project(camera, edge[0]), project(camera, edge[1])
            u = a[0] + (row - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
            assert abs(seen - u) < 1.5, (seen, u)
    axes = [c[0][2] for c in cameras]
    angle = math.degrees(math.acos(np.clip(axes[0] @ axes[1], -1.0, 1.0)))
    assert abs(angle - 16.0) < 1e-6, angle
    return cameras


with tempfile.TemporaryDirectory() as tmp:
    # 1. Default: the bundled plate, cameras framing its bounds.
    render(os.path.join(tmp, "framed"))
    cameras = check_outputs(os.path.join(tmp, "framed"))
    for camera in cameras:  # both look at the plate's centre
        assert np.allclose(project(camera, [50, 40, 0]), [(W - 1) / 2, (H - 1) / 2], atol=1e-6)

    # 2. Camera 0's pose from a render view camera (JSON as view_camera_json() writes it).
    view = {"position": [60.0, -200.0, 700.0], "focal_point": [45.0, 35.0, 0.0],
            "view_up": [0.0, 1.0, 0.0], "view_angle": 30.0}
    with open(os.path.join(tmp, "view.json"), "w") as f:
        json.dump(view, f)
    render(os.path.join(tmp, "view"), "--from-view", os.path.join(tmp, "view.json"))
    cameras = check_outputs(os.path.join(tmp, "view"), framed=False)  # 15 mm field of view
    direction = np.subtract(view["focal_point"], view["position"])
    direction /= np.linalg.norm(direction)
    bisector = cameras[0][0][2] + cameras[1][0][2]
    assert np.allclose(bisector / np.linalg.norm(bisector), direction, atol=1e-9)
    for camera in cameras:
        assert np.allclose(project(camera, view["focal_point"]), [(W - 1) / 2, (H - 1) / 2],
                           atol=1e-6)
print("render_stereo.py wrote decodable images and calibration files")
