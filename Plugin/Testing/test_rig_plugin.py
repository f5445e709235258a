"""pvpython: the "Camera Rig" output (port 1) of the plugin's "DIC Camera Images".

Usage: pvpython --force-offscreen-rendering test_rig_plugin.py <path to DICRaster.so>

Checks: the proxy's second output port is named "Camera Rig"; what Apply in the GUI does per port (vtkSMParaViewPipelineControllerWithRendering::
ShowInPreferredView, as pqApplyBehavior) shows it in the 3-D view as a surface of lines; port 1
fetched in pvpython is a vtkPolyData with one set of lines per camera of a distorted stereo rig:
camera_id, the apex at -R^T t (to 1e-9, from the cameras the filter built), the corner rays
through the sensor corners back-projected with OpenCV's model written out in NumPy
(Python/Testing/opencv_reference.py, independent of Core), the optical axis; port 0 still one
image per camera. Exits 0 on success, 1 with the failure otherwise.
"""
import os
import sys
import traceback

import numpy as np
from paraview import servermanager
import paraview.simple as pvs
from vtkmodules.util.numpy_support import vtk_to_numpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Examples", "ParaView"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python", "Testing"))
import make_plate  # noqa: E402
from opencv_reference import project, sensor_corners, undistort  # noqa: E402

PLUGIN = sys.argv[1]
W, H = 240, 192
DISTORTION = [-0.2, 0.05, 5e-4, -3e-4, 0.01]


def make_images():
    if not hasattr(pvs, "DICCameraImages"):
        pvs.LoadPlugin(PLUGIN, remote=False, ns=vars(pvs))
    import dicraster.DICRasterFilters  # noqa: F401 (Python classes of the server-side objects)
    producer = pvs.TrivialProducer()
    producer.GetClientSideObject().SetOutput(make_plate.quad8_plate())
    images = pvs.DICCameraImages(Input=producer)
    images.ImageSize = [W, H]
    images.CameraRig = "Stereo"
    images.StereoAngle = 25.0
    images.Distortion = DISTORTION
    return producer, images


def check_port_declaration(images):
    proxy = images.SMProxy
    assert proxy.GetNumberOfOutputPorts() == 2, proxy.GetNumberOfOutputPorts()
    assert proxy.GetOutputPortName(1) == "Camera Rig", proxy.GetOutputPortName(1)
    assert proxy.GetOutputPortName(0) == "Camera Images", proxy.GetOutputPortName(0)


def check_shown_on_apply(images):
    """What the GUI's Apply does for each output port (pqApplyBehavior::showData)."""
    from paraview.modules.vtkRemotingViews import vtkSMParaViewPipelineControllerWithRendering

    view = pvs.CreateRenderView()
    controller = vtkSMParaViewPipelineControllerWithRendering()
    for port in range(images.SMProxy.GetNumberOfOutputPorts()):
        controller.ShowInPreferredView(images.SMProxy, port, view.SMProxy)
    rig = servermanager.GetRepresentation(pvs.OutputPort(images, 1), view)  # (makes none)
    assert rig is not None and rig.Visibility == 1, "the rig is not shown on Apply"
    assert rig.Representation == "Surface", rig.Representation
    pvs.Render(view)
    pvs.Delete(view)


def check_rig_geometry(images):
    pvs.UpdatePipeline(proxy=images)
    output = servermanager.Fetch(images)
    assert output.GetNumberOfBlocks() == 2, output.GetNumberOfBlocks()
    rig = servermanager.Fetch(images, idx=1)
    assert rig.IsA("vtkPolyData"), rig.GetClassName()
    cd = rig.GetCellData()
    ids = vtk_to_numpy(cd.GetArray("camera_id"))
    parts = vtk_to_numpy(cd.GetArray("rig_part"))
    corner_of = vtk_to_numpy(cd.GetArray("sensor_corner"))
    points = vtk_to_numpy(rig.GetPoints().GetData())
    assert sorted(set(ids.tolist())) == [0, 1], ids
    server = images.GetClientSideObject()  # builtin session: the vtkDICCameraImages itself
    corners = sensor_corners(W, H)
    bounds = make_plate.quad8_plate().GetBounds()
    target = np.array([0.5 * (bounds[2 * i] + bounds[2 * i + 1]) for i in range(3)])
    for c in range(2):
        camera = server.GetCamera(c)
        R = np.array(camera.GetRotation()).reshape(3, 3)
        t = np.array(camera.GetTranslation())
        K = camera.GetIntrinsics()
        k = list(camera.GetDistortionCoefficients())
        assert np.allclose(k[:5], DISTORTION), k
        apex = -R.T @ t
        depth = (R @ target + t)[2]
        expected = undistort(K, k, corners)
        mine = np.nonzero(ids == c)[0]
        assert sorted(parts[mine].tolist()) == [0, 0, 0, 0, 1, 2], parts[mine]
        for cell in mine:
            pid = rig.GetCell(int(cell)).GetPointIds()
            pts = points[[pid.GetId(j) for j in range(pid.GetNumberOfIds())]]
            x_cam = (R @ pts.T).T + t
            assert np.abs(x_cam[:, 2][-1] - depth) < 1e-9 * depth
            if parts[cell] == 1:
                continue
            assert np.abs(pts[0] - apex).max() < 1e-9, (c, pts[0], apex)
            if parts[cell] == 2:
                assert np.abs(x_cam[-1, :2]).max() < 1e-9 * depth
                continue
            q = corner_of[cell]
            assert np.abs(x_cam[-1, :2] / x_cam[-1, 2] - expected[q]).max() < 1e-9, (c, q)
            assert np.abs(project(K, k, x_cam[-1:])[0] - corners[q]).max() < 1e-6, (c, q)
        print("camera", c, "apex", apex, "depth %.3f" % depth)


def main():
    producer, images = make_images()
    check_port_declaration(images)
    check_rig_geometry(images)
    check_shown_on_apply(images)
    pvs.Delete(images)
    pvs.Delete(producer)
    print("PASS")


if __name__ == "__main__":
    try:
        main()
    except Exception:  # noqa: BLE001
        traceback.print_exc()
        sys.exit(1)
    sys.exit(0)
