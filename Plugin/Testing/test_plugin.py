"""pvpython: the DICRaster plugin's proxies, their properties, and the images they render.

Usage: pvpython --force-offscreen-rendering test_plugin.py <path to DICRaster.so>

The expected values are independent of the code under test: the defaults and names the issue
specifies, the C++ enums of the wrapped classes, pinhole projections done here with NumPy from
the cameras' parameters, the analytic shading of the test plate, and VTK's own render-view
transform (vtkRenderer::WorldToDisplay) for the view-camera pose.
"""
import math
import os
import sys
import tempfile
import traceback

import numpy as np
from paraview import servermanager
from paraview.simple import (CreateRenderView, Delete, LoadPlugin, Render, TrivialProducer,
                             UpdatePipeline)
from vtkmodules.util.numpy_support import vtk_to_numpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Examples", "ParaView"))
import make_plate  # noqa: E402
import render_stereo  # noqa: E402

PLUGIN = sys.argv[1]
assert os.path.isfile(PLUGIN), PLUGIN
LoadPlugin(PLUGIN, remote=False, ns=globals())
import dicraster.DICRasterFilters as dicvtk  # noqa: E402 (Python classes of the VTK objects)

W, H = 320, 256  # small sensor for speed; aspect 1.25 like the 100 x 80 plate


def plate_source():
    producer = TrivialProducer()
    producer.GetClientSideObject().SetOutput(make_plate.quad8_plate())
    return producer


def images_of(proxy):
    UpdatePipeline(proxy=proxy)
    return servermanager.Fetch(proxy)


def as_sensor(image, array="intensity"):
    """An output image as an (h, w) array with row 0 at the top of the sensor (VTK row h-1-j)."""
    w, h, _ = image.GetDimensions()
    values = vtk_to_numpy(image.GetPointData().GetArray(array))
    return values.reshape(h, w)[::-1, :]


def camera_matrices(camera):
    fx, fy, cx, cy, skew = camera.GetIntrinsics()
    K = np.array([[fx, skew, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
    R = np.array(camera.GetRotation()).reshape(3, 3)
    t = np.array(camera.GetTranslation())
    return K, R, t


def project(camera, points):
    """Undistorted pinhole projection, x_cam = R X + t (OpenCV)."""
    K, R, t = camera_matrices(camera)
    cam = np.asarray(points, float) @ R.T + t
    uvw = cam @ K.T
    return uvw[:, :2] / uvw[:, 2:3]


def centre(camera):
    _, R, t = camera_matrices(camera)
    return -R.T @ t


def axis(camera):
    return camera_matrices(camera)[1][2]


PLATE_CORNERS = np.array([[0, 0, 0], [100, 0, 0], [100, 80, 0], [0, 80, 0]], float)


def plate_mask(camera, grow):
    """Pixels whose centre is inside (grow < 0: at least -grow px inside) the projected plate."""
    uv = project(camera, PLATE_CORNERS)
    w, h = camera.GetImageSize()
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    inside = np.ones((h, w), bool)
    for k in range(4):  # convex quad: signed distance to each edge
        a, b = uv[k], uv[(k + 1) % 4]
        edge = b - a
        normal = np.array([edge[1], -edge[0]]) / np.hypot(*edge)
        orientation = np.sign(np.dot(normal, uv.mean(axis=0) - a))
        inside &= orientation * ((u - a[0]) * normal[0] + (v - a[1]) * normal[1]) >= -grow
    return inside


def catch_errors(obj):
    """Collects the vtkErrorMacro messages of a VTK object (an ErrorEvent observer)."""
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.vtkCommonCore import VTK_STRING

    messages = []

    @calldata_type(VTK_STRING)
    def on_error(o, e, data):
        messages.append(data)

    obj.AddObserver("ErrorEvent", on_error)
    return messages


# --------------------------------------------------------------------------------------------
def test_proxies_menu_labels():
    pxm = servermanager.ProxyManager()
    filt = pxm.GetPrototypeProxy("filters", "DICCameraImages")
    source = pxm.GetPrototypeProxy("sources", "DICSpeckleSource")
    assert filt is not None and source is not None
    assert filt.GetXMLLabel() == "DIC Camera Images", filt.GetXMLLabel()
    assert source.GetXMLLabel() == "DIC Speckle Pattern", source.GetXMLLabel()
    for proxy in (filt, source):
        menu = proxy.GetHints().FindNestedElementByName("ShowInMenu")
        assert menu is not None and menu.GetAttribute("category") == "DIC", proxy.GetXMLName()
    assert "DICCameraImages" in globals() and "DICSpecklePattern" in globals()
    f = DICCameraImages(Input=plate_source())  # noqa: F821
    assert f.GetClientSideObject().GetClassName() == "vtkDICCameraImages"
    assert f.GetClientSideObject().IsA("vtkDICRasterFilter")


CAMERA_DEFAULTS = {
    "CameraRig": "Single", "CalibrationFile0": "", "CalibrationFile1": "",
    "ImageSize": [2464, 2056], "PixelSizeMillimetres": 0.00345, "FocalLengthMillimetres": 50.0,
    "UsePrincipalPoint": 0, "PrincipalPoint": [1231.5, 1027.5], "Skew": 0.0,
    "Distortion": [0.0] * 5,
    "PoseMode": "Frame Bounds", "FramingMargin": 0.1, "Position": [0.0, 0.0, 500.0],
    "FocalPoint": [0.0, 0.0, 0.0], "ViewUp": [0.0, 1.0, 0.0], "CameraPosition": [0.0, 0.0, 1.0],
    "CameraFocalPoint": [0.0, 0.0, 0.0], "CameraViewUp": [0.0, 1.0, 0.0],
    "CameraViewAngle": 30.0, "UseViewAngle": 0, "Standoff": 0.0,
    "StereoSpecification": "Stereo Angle", "StereoAngle": 20.0, "Baseline": 100.0,
    "StereoSymmetric": 1,
    "DisplacementArray": "None", "Shading": "Analytic", "NodalArray": "None",
    "AnalyticFunction": "Constant", "AnalyticParameters": [1.0, 0, 0, 0, 0, 0],
    "AnalyticDomain": "Parent Coordinates",
    "TextureCoordinatesArray": "None", "TextureInterpolation": "Catmull-Rom",
    "SubSampling": 2, "MaximumGeometricError": 0.0, "NumberOfThreads": 0,
    "BackgroundValue": 0.0, "OutputTruthArrays": 0, "CullBackFaces": 0,
    "SkipUnsupportedCells": 0,
    # Every sensor stage off (Core's SensorModel defaults): the images stay ideal.
    "SensorPSFSigma": 0.0, "SensorElectronsPerUnit": 0.0, "SensorInputFullScale": 0.0,
    "SensorFullWellElectrons": 0.0, "SensorShotNoise": 0, "SensorReadNoiseElectrons": 0.0,
    "SensorDNPerUnit": 1.0, "SensorBlackLevel": 0.0, "SensorBitDepth": "None", "SensorSeed": 0,
}
SPECKLE_DEFAULTS = {
    "Dimensions": [512, 512], "SpeckleDiameter": 5.0, "SpeckleDiameterVariation": 0.25,
    "FillFraction": 0.5, "Seed": 0, "BackgroundLevel": 0.9, "SpeckleLevel": 0.1,
    "OutputScalarType": "8-bit (0-255)",
}


def check_defaults(proxy, expected, extra_allowed=("Input", "Texture")):
    names = set(proxy.ListProperties())
    missing = set(expected) - names
    unexpected = names - set(expected) - set(extra_allowed)
    assert not missing and not unexpected, (sorted(missing), sorted(unexpected))
    for name, value in expected.items():
        actual = getattr(proxy, name)
        if isinstance(value, list):
            assert np.allclose(list(actual), value, rtol=0, atol=1e-12), (name, list(actual), value)
        elif isinstance(value, float):
            assert abs(float(actual) - value) < 1e-12, (name, actual, value)
        else:
            assert actual == value, (name, actual, value)


def test_defaults():
    f = DICCameraImages(Input=plate_source())  # noqa: F821
    check_defaults(f, CAMERA_DEFAULTS)
    check_defaults(DICSpecklePattern(), SPECKLE_DEFAULTS, extra_allowed=())  # noqa: F821
    # The VTK object got the XML defaults pushed (the XML agrees with the class).
    f.UpdatePipeline()
    obj = f.GetClientSideObject()
    assert obj.GetImageSize() == (2464, 2056) and obj.GetSubSampling() == 2
    assert obj.GetTextureInterpolation() == dicvtk.vtkDICRasterFilter.CATMULL_ROM
    assert obj.GetDisplacementArrayName() is None and obj.GetNodalArrayName() is None


def test_groups():
    expected = {
        "Camera rig": ["CameraRig", "CalibrationFile0", "CalibrationFile1"],
        "Camera intrinsics": ["ImageSize", "PixelSizeMillimetres", "FocalLengthMillimetres",
                              "UsePrincipalPoint", "PrincipalPoint", "Skew"],
        "Distortion": ["Distortion"],
        "Pose": ["PoseMode", "FramingMargin", "Position", "FocalPoint", "ViewUp",
                 "CameraPosition", "CameraFocalPoint", "CameraViewUp", "CameraViewAngle",
                 "UseViewAngle", "Standoff"],
        "Stereo rig": ["StereoSpecification", "StereoAngle", "Baseline", "StereoSymmetric"],
        "Deformation": ["DisplacementArray"],
        "Shading": ["Shading", "NodalArray", "AnalyticFunction", "AnalyticParameters",
                    "AnalyticDomain"],
        "Texture": ["TextureCoordinatesArray", "TextureInterpolation"],
        "Sampling": ["SubSampling", "MaximumGeometricError", "NumberOfThreads"],
        "Output": ["BackgroundValue", "OutputTruthArrays", "CullBackFaces",
                   "SkipUnsupportedCells"],
        "Sensor": ["SensorPSFSigma", "SensorElectronsPerUnit", "SensorInputFullScale",
                   "SensorFullWellElectrons", "SensorShotNoise", "SensorReadNoiseElectrons",
                   "SensorDNPerUnit", "SensorBlackLevel", "SensorBitDepth", "SensorSeed"],
    }
    proxy = servermanager.ProxyManager().GetPrototypeProxy("filters", "DICCameraImages")
    groups = {}
    for i in range(proxy.GetNumberOfPropertyGroups()):
        g = proxy.GetPropertyGroup(i)
        groups[g.GetXMLLabel()] = [g.GetPropertyName(k)
                                   for k in range(g.GetNumberOfProperties())]
    assert groups == expected, groups


def enumeration(proxy, name):
    domain = proxy.GetProperty(name).SMProperty.FindDomain("vtkSMEnumerationDomain")
    return {domain.GetEntryText(i): domain.GetEntryValue(i)
            for i in range(domain.GetNumberOfEntries())}


def test_enumerations():
    from vtkmodules.vtkCommonCore import VTK_DOUBLE, VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT

    R, C = dicvtk.vtkDICRasterFilter, dicvtk.vtkDICCameraImages
    f = DICCameraImages(Input=plate_source())  # noqa: F821
    expected = {
        "CameraRig": {"Single": C.RIG_SINGLE, "Stereo": C.RIG_STEREO,
                      "Calibration Files": C.RIG_CALIBRATION_FILES},
        "PoseMode": {"Frame Bounds": C.POSE_FRAME_BOUNDS, "Look At": C.POSE_LOOK_AT,
                     "View Camera": C.POSE_VIEW_CAMERA},
        "StereoSpecification": {"Stereo Angle": C.STEREO_ANGLE, "Baseline": C.STEREO_BASELINE},
        "Shading": {"Nodal": R.SHADING_NODAL, "Texture": R.SHADING_TEXTURE,
                    "Analytic": R.SHADING_ANALYTIC},
        "TextureInterpolation": {
            "Nearest": R.NEAREST, "Linear": R.LINEAR, "Catmull-Rom": R.CATMULL_ROM,
            "Mitchell-Netravali": R.MITCHELL_NETRAVALI, "Cubic B-Spline": R.CUBIC_BSPLINE,
            "Lanczos3": R.LANCZOS3, "Quintic B-Spline": R.QUINTIC_BSPLINE},
        "AnalyticFunction": {
            "Constant": R.ANALYTIC_CONSTANT, "Linear": R.ANALYTIC_LINEAR,
            "Quadratic": R.ANALYTIC_QUADRATIC, "Sinusoidal": R.ANALYTIC_SINUSOIDAL,
            "Checkerboard": R.ANALYTIC_CHECKERBOARD, "Lambertian": R.ANALYTIC_LAMBERTIAN},
        "AnalyticDomain": {"Parent Coordinates": R.DOMAIN_PARENT,
                           "Texture Coordinates": R.DOMAIN_TEXTURE},
        "SensorBitDepth": {"None": 0, "8-bit": 8, "10-bit": 10, "12-bit": 12, "14-bit": 14,
                           "16-bit": 16},
    }
    for name, entries in expected.items():
        assert enumeration(f, name) == entries, (name, enumeration(f, name))
    s = DICSpecklePattern()  # noqa: F821
    assert enumeration(s, "OutputScalarType") == {
        "8-bit (0-255)": VTK_UNSIGNED_CHAR, "16-bit (0-65535)": VTK_UNSIGNED_SHORT,
        "Float (0-1)": VTK_DOUBLE}


def test_array_lists():
    f = DICCameraImages(Input=plate_source())  # noqa: F821
    # Only 3-component point arrays are displacements; every point array can shade.
    assert list(f.GetProperty("DisplacementArray").Available) == ["None", "displacement"]
    assert set(f.GetProperty("NodalArray").Available) == {
        "None", "TCoords", "displacement", "temperature"}
    f.DisplacementArray = "displacement"
    f.NodalArray = "temperature"
    f.ImageSize = [W, H]
    f.UpdatePipeline()
    obj = f.GetClientSideObject()
    assert obj.GetDisplacementArrayName() == "displacement"
    assert obj.GetNodalArrayName() == "temperature"
    f.DisplacementArray = "None"
    f.UpdatePipeline()
    assert obj.GetDisplacementArrayName() is None


def test_single_frames_bounds_and_shades_nodal():
    """Frame Bounds looks down -z at the plate's centre and fits it tightly with the margin;
    the nodal shading x + y comes out at the right pixels (and upright in VTK's convention)."""
    f = DICCameraImages(Input=plate_source(), ImageSize=[W, H], Shading="Nodal",  # noqa: F821
                        NodalArray="temperature", SubSampling=1, BackgroundValue=-1.0)
    out = images_of(f)
    assert out.GetNumberOfBlocks() == 1
    assert out.GetMetaData(0).Get(out.NAME()) == "camera0"
    image = out.GetBlock(0)
    assert image.GetDimensions() == (W, H, 1) and image.GetSpacing() == (1.0, 1.0, 1.0)
    camera = f.GetClientSideObject().GetCamera(0)
    assert np.allclose(axis(camera), [0, 0, -1], atol=1e-12), axis(camera)
    c = centre(camera)
    assert np.allclose(c[:2], [50, 40], atol=1e-9) and c[2] > 0, c
    uv = project(camera, PLATE_CORNERS)
    fx, fy, cx, cy, _ = camera.GetIntrinsics()
    assert abs(fx - 50 / 0.00345) < 1e-6 and abs(cx - (W - 1) / 2) < 1e-12
    # Aspect 100:80 = 320:256, so both directions are limiting: 90 % of the half-sizes.
    assert abs(np.abs(uv[:, 0] - cx).max() - 0.9 * W / 2) < 1e-6, uv
    assert abs(np.abs(uv[:, 1] - cy).max() - 0.9 * H / 2) < 1e-6, uv
    # World +y is up in the image: corner (0, 80) is at the top-left of the sensor.
    assert uv[3, 0] < cx and uv[3, 1] < cy, uv

    sensor = as_sensor(image)
    # Back-project pixel centres onto z = 0 with the camera's own pinhole and compare x + y.
    K, R, t = camera_matrices(camera)
    checked = 0
    for v in range(20, H - 20, 23):
        for u in range(20, W - 20, 29):
            ray = R.T @ np.linalg.solve(K, [u, v, 1.0])
            point = c + (-c[2] / ray[2]) * ray
            if 0.5 < point[0] < 99.5 and 0.5 < point[1] < 79.5:
                assert abs(sensor[v, u] - (point[0] + point[1])) < 1e-6, (u, v, sensor[v, u])
                checked += 1
    assert checked > 50, checked
    assert sensor[0, 0] == -1.0 and sensor[H - 1, W - 1] == -1.0  # background corners


def test_stereo_rig_geometry():
    f = DICCameraImages(Input=plate_source(), ImageSize=[W, H], CameraRig="Stereo")  # noqa: F821
    out = images_of(f)
    assert out.GetNumberOfBlocks() == 2
    assert [out.GetMetaData(i).Get(out.NAME()) for i in range(2)] == ["camera0", "camera1"]
    for i in range(2):
        assert out.GetBlock(i).GetDimensions() == (W, H, 1)
    obj = f.GetClientSideObject()
    cam0, cam1 = obj.GetCamera(0), obj.GetCamera(1)
    target = np.array([50.0, 40.0, 0.0])
    a0, a1 = axis(cam0), axis(cam1)
    assert abs(math.degrees(math.acos(np.clip(a0 @ a1, -1, 1))) - 20.0) < 1e-9
    for cam in (cam0, cam1):  # both optical axes pass through the target
        assert np.allclose(project(cam, [target])[0], cam.GetIntrinsics()[2:4], atol=1e-6)
    c0, c1 = centre(cam0), centre(cam1)
    assert abs(np.linalg.norm(c0 - target) - np.linalg.norm(c1 - target)) < 1e-9
    # Symmetric: the axes straddle -z; camera 1 is to the right of camera 0.
    assert np.allclose((a0 + a1) / np.linalg.norm(a0 + a1), [0, 0, -1], atol=1e-12)
    right0 = camera_matrices(cam0)[1][0]
    assert (c1 - c0) @ right0 > 0.9 * np.linalg.norm(c1 - c0)
    # The plate still fits into both images.
    for cam in (cam0, cam1):
        uv = project(cam, PLATE_CORNERS)
        assert (uv[:, 0] > 0).all() and (uv[:, 0] < W - 1).all(), uv
        assert (uv[:, 1] > 0).all() and (uv[:, 1] < H - 1).all(), uv

    # Baseline instead of angle, camera 0 kept at the pose.
    f.StereoSpecification = "Baseline"
    f.Baseline = 300.0
    f.StereoSymmetric = 0
    images_of(f)
    cam0, cam1 = obj.GetCamera(0), obj.GetCamera(1)
    assert abs(np.linalg.norm(centre(cam1) - centre(cam0)) - 300.0) < 1e-9
    assert np.allclose(axis(cam0), [0, 0, -1], atol=1e-12)

    # Look At pose with an explicit standoff.
    f.PoseMode = "Look At"
    f.Position = [50, -300, 400]
    f.FocalPoint = [50, 40, 0]
    f.ViewUp = [0, 0, 1]
    f.Standoff = 650.0
    images_of(f)
    cam0 = obj.GetCamera(0)
    assert abs(np.linalg.norm(centre(cam0) - target) - 650.0) < 1e-9
    expected_axis = target - np.array([50, -300, 400.0])
    assert np.allclose(axis(cam0), expected_axis / np.linalg.norm(expected_axis), atol=1e-12)


def test_speckle_texture_render():
    """The speckle source as texture: contrast on the plate, the background value off it."""
    speckle = DICSpecklePattern(Dimensions=[300, 240], SpeckleDiameter=5.0, Seed=3)  # noqa: F821
    f = DICCameraImages(Input=plate_source(), Texture=speckle, ImageSize=[W, H],  # noqa: F821
                        Shading="Texture", BackgroundValue=7.0)
    texture = images_of(speckle)
    assert texture.GetDimensions() == (300, 240, 1)
    scalars = texture.GetPointData().GetScalars()
    assert scalars.GetName() == "speckle" and scalars.GetDataTypeAsString() == "unsigned char"
    texels = vtk_to_numpy(scalars).astype(float)
    image = as_sensor(images_of(f).GetBlock(0))
    camera = f.GetClientSideObject().GetCamera(0)
    inside = image[plate_mask(camera, grow=-2)]
    outside = image[~plate_mask(camera, grow=2)]
    assert inside.std() > 40.0, inside.std()
    assert abs(inside.mean() - texels.mean()) < 8.0, (inside.mean(), texels.mean())
    assert inside.min() >= 0.0 and inside.max() <= 255.0
    assert outside.size > 1000 and (outside == 7.0).all(), np.unique(outside)[:10]


def test_calibration_files():
    """A stereo rig written to OpenCV files and read back renders the same images."""
    speckle = DICSpecklePattern(Dimensions=[200, 160], Seed=5)  # noqa: F821
    f = DICCameraImages(Input=plate_source(), Texture=speckle, ImageSize=[W, H],  # noqa: F821
                        Shading="Texture", CameraRig="Stereo", StereoAngle=24.0)
    stereo = images_of(f)
    reference = [as_sensor(stereo.GetBlock(i)).copy() for i in range(2)]
    obj = f.GetClientSideObject()
    with tempfile.TemporaryDirectory() as tmp:
        paths = [os.path.join(tmp, "cam%d.yaml" % i) for i in range(2)]
        for i, path in enumerate(paths):
            assert obj.GetCamera(i).WriteOpenCVFile(path), obj.GetCamera(i).GetLastError()
        f.CameraRig = "Calibration Files"
        f.CalibrationFile0 = paths[0]
        f.CalibrationFile1 = paths[1]
        files = images_of(f)
        assert files.GetNumberOfBlocks() == 2
        for i in range(2):
            assert np.abs(as_sensor(files.GetBlock(i)) - reference[i]).max() < 1e-9
        f.CalibrationFile1 = ""
        assert images_of(f).GetNumberOfBlocks() == 1

        errors = catch_errors(obj)
        f.CalibrationFile0 = os.path.join(tmp, "missing.yaml")
        assert images_of(f).GetNumberOfBlocks() == 0
        assert any("CalibrationFile0" in m and "missing.yaml" in m for m in errors), errors


def test_bad_properties_fail_with_a_message():
    f = DICCameraImages(Input=plate_source(), ImageSize=[W, H])  # noqa: F821
    errors = catch_errors(f.GetClientSideObject())
    f.FocalLengthMillimetres = -5.0
    assert images_of(f).GetNumberOfBlocks() == 0
    assert any("FocalLengthMillimetres" in m for m in errors), errors
    f.FocalLengthMillimetres = 50.0
    f.CameraRig = "Stereo"
    f.StereoSpecification = "Baseline"
    f.Baseline = 1e9
    assert images_of(f).GetNumberOfBlocks() == 0
    assert any("Baseline" in m for m in errors), errors
    f.CameraRig = "Calibration Files"
    assert images_of(f).GetNumberOfBlocks() == 0
    assert any("CalibrationFile0 is not set" in m for m in errors), errors


def test_sensor_properties():
    """The Sensor group reaches the VTK object and the images: a flat field (constant analytic
    shading 50) with shot noise at 4 e- per unit and 12-bit output has the Poisson variance
    mean / gain in rendered units, i.e. (dn per unit)^2 * 50 / 4 in grey levels, integer levels
    in [0, 4095], the same bits for the same seed; a bad value is an error naming it."""
    f = DICCameraImages(Input=plate_source(), ImageSize=[W, H], SubSampling=1,  # noqa: F821
                        AnalyticParameters=[50.0, 0, 0, 0, 0, 0])
    ideal = as_sensor(images_of(f).GetBlock(0)).copy()
    f.SensorShotNoise = 1
    f.SensorElectronsPerUnit = 4.0
    f.SensorDNPerUnit = 16.0
    f.SensorBlackLevel = 100.0
    f.SensorBitDepth = "12-bit"
    f.SensorSeed = 11
    image = as_sensor(images_of(f).GetBlock(0)).copy()
    obj = f.GetClientSideObject()
    assert (obj.GetSensorShotNoise(), obj.GetSensorElectronsPerUnit(), obj.GetSensorDNPerUnit(),
            obj.GetSensorBlackLevel(), obj.GetSensorBitDepth(), obj.GetSensorSeed()) == \
        (True, 4.0, 16.0, 100.0, 12, 11)
    camera = obj.GetCamera(0)
    inside = plate_mask(camera, grow=-2)
    assert (image == np.round(image)).all() and image.min() >= 0 and image.max() <= 4095
    assert (ideal[inside] == 50.0).all()
    plate = image[inside]
    # Poisson: mean 16 * 50 + 100 = 900 DN, variance 16^2 * 50 / 4 = 3200 DN^2; N > 40000
    # pixels: the sample variance is within 3 % (> 4 standard errors).
    assert abs(plate.mean() - 900.0) < 1.0, plate.mean()
    assert abs(plate.var() / 3200.0 - 1.0) < 0.03, plate.var()
    assert (image[~plate_mask(camera, grow=2)] == 100.0).all()  # background 0 -> black level
    again = as_sensor(images_of(f).GetBlock(0))
    f.SensorSeed = 12
    other = as_sensor(images_of(f).GetBlock(0))
    assert np.array_equal(again, image) and not np.array_equal(other, image)

    errors = catch_errors(obj)
    f.SensorReadNoiseElectrons = -1.0
    assert images_of(f).GetNumberOfBlocks() == 0
    assert any("SensorReadNoiseElectrons" in m for m in errors), errors
    f.SensorReadNoiseElectrons = 0.0
    f.SensorBitDepth = 7
    assert images_of(f).GetNumberOfBlocks() == 0
    assert any("SensorBitDepth" in m for m in errors), errors


def test_view_camera_matches_render_view():
    """Pose Mode "View Camera" with Use View Angle projects like the render view it came from:
    vtkRenderer::WorldToDisplay on a W x H view, display (x, y) = (u + 1/2, H - v - 1/2).
    Needs an X display (ParaView's render windows are X windows): run under xvfb-run."""
    if not os.environ.get("DISPLAY"):
        print("SKIP test_view_camera_matches_render_view: no DISPLAY")
        return
    view = CreateRenderView()
    view.ViewSize = [W, H]
    view.OrientationAxesVisibility = 0
    camera = view.GetActiveCamera()
    camera.SetPosition(160.0, -120.0, 260.0)
    camera.SetFocalPoint(45.0, 35.0, 2.0)
    camera.SetViewUp(0.1, 0.3, 1.0)
    camera.SetViewAngle(24.0)
    Render(view)
    f = DICCameraImages(Input=plate_source(), ImageSize=[W, H])  # noqa: F821
    render_stereo.copy_view_camera(f, camera, use_view_angle=True)
    images_of(f)
    dic = f.GetClientSideObject().GetCamera(0)
    renderer = view.GetRenderer()
    points = np.array([[0, 0, 0], [100, 0, 0], [100, 80, 0], [0, 80, 0], [45, 35, 2],
                       [20, 60, 10], [80, 10, -5]], float)
    uv = project(dic, points)
    for point, (u, v) in zip(points, uv):
        renderer.SetWorldPoint(*point, 1.0)
        renderer.WorldToDisplay()
        x, y, _ = renderer.GetDisplayPoint()
        assert abs(x - (u + 0.5)) < 1e-6 and abs(y - (H - v - 0.5)) < 1e-6, (point, x, y, u, v)
    Delete(view)


def main():
    tests = [(name, fn) for name, fn in globals().items()
             if name.startswith("test_") and callable(fn)]
    failed = []
    for name, fn in tests:
        try:
            fn()
            print("PASS", name)
        except Exception:  # noqa: BLE001 (report every failing test, then fail)
            traceback.print_exc()
            print("FAIL", name)
            failed.append(name)
    print("%d/%d passed" % (len(tests) - len(failed), len(tests)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
