"""pvpython (with a display, e.g. under xvfb-run): Examples/ParaView/dic_stereo.pvsm loads on the
bundled example data and produces the stereo images, in its pipeline and on screen, in the ready
layout: a 3-D view showing the plate and the "Camera Rig" output (both cameras' lines
on screen), beside one view per camera image in a linear grey map over the texture's range.

Usage: pvpython test_state.py <DICRaster.so> <dic_stereo.pvsm> <data directory> <out directory>
"""
import os
import sys

import numpy as np
import paraview.simple as pvs
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

plugin, state, data_dir, out_dir = sys.argv[1:5]
os.makedirs(out_dir, exist_ok=True)
pvs.LoadPlugin(plugin, remote=False, ns=vars(pvs))
# restrict_to_data_directory: fail rather than silently use a file found elsewhere.
pvs.LoadState(state, data_directory=data_dir, restrict_to_data_directory=True)

reader = pvs.FindSource("plate_quad8.vtu")
images = pvs.FindSource("DIC Camera Images")
assert reader is not None and images is not None, pvs.GetSources()
assert os.path.samefile(reader.FileName[0], os.path.join(data_dir, "plate_quad8.vtu")), \
    reader.FileName
assert images.CameraRig == "Stereo" and images.Shading == "Texture", (images.CameraRig,
                                                                       images.Shading)

pvs.UpdatePipeline(proxy=images)
output = servermanager.Fetch(images)
assert output.GetNumberOfBlocks() == 2, output.GetNumberOfBlocks()
pictures = []
for i in range(2):
    block = output.GetBlock(i)
    assert output.GetMetaData(i).Get(output.NAME()) == "camera%d" % i
    assert block.GetDimensions() == (2464, 2056, 1), block.GetDimensions()
    pixels = vtk_to_numpy(block.GetPointData().GetArray("intensity")).reshape(2056, 2464)
    centre = pixels[828:1228, 1032:1432]  # the middle of the sensor sees the plate
    assert centre.std() > 40.0, centre.std()
    assert pixels[0, 0] == 0.0 and pixels[-1, -1] == 0.0  # corners: background
    pictures.append(pixels)
assert np.abs(pictures[0] - pictures[1]).mean() > 10.0, "the two cameras see the same image"

# The colour map: linear grey over the texture's range.
speckle = pvs.FindSource("Speckle")
pvs.UpdatePipeline(proxy=speckle)
lo, hi = speckle.PointData[speckle.PointData.keys()[0]].GetRange(0)
lut = pvs.GetColorTransferFunction("intensity")
assert list(lut.RGBPoints) == [lo, 0.0, 0.0, 0.0, hi, 1.0, 1.0, 1.0], (list(lut.RGBPoints), lo, hi)
assert lut.ColorSpace == "RGB" and lut.AutomaticRescaleRangeMode == "Never"

# One layout: the scene view (mesh and rig) and one view per camera image.
layouts = list(pvs.GetLayouts().values())
assert len(layouts) == 1, layouts
views = [v for v in pvs.GetViews() if v.GetXMLName() == "RenderView"]
assert len(views) == 3, views


def shown(proxy, view):
    """Whether view shows proxy (simple.GetRepresentation would make and show a representation)."""
    rep = servermanager.GetRepresentation(proxy, view)
    return rep is not None and rep.Visibility == 1


scenes = [v for v in views if shown(pvs.OutputPort(images, 1), v)]
assert len(scenes) == 1, "%d views show the Camera Rig" % len(scenes)
scene = scenes[0]
assert shown(reader, scene), "the scene view lacks the mesh"
scene.OrientationAxesVisibility = 0  # (coloured too: only the rig's colours may count)
path = os.path.join(out_dir, "state_scene.png")
pvs.SaveScreenshot(path, scene, ImageResolution=[600, 500])
png = vtkPNGReader()
png.SetFileName(path)
png.Update()
rgb = vtk_to_numpy(png.GetOutput().GetPointData().GetScalars()).reshape(500, 600, -1)[..., :3]
rgb = rgb.astype(int)
coloured = (rgb.max(axis=2) - rgb.min(axis=2)) > 60  # the rig's lines (rainbow by camera_id)
assert coloured.sum() > 300, "the rig's lines are not on screen (%d pixels)" % coloured.sum()
hues = {tuple(c) for c in (rgb[coloured] // 64).tolist()}
assert len(hues) >= 2, "one colour for both cameras' rigs: %s" % hues
print("scene view", path, "rig pixels", int(coloured.sum()), "colours", len(hues))

# The image views show their camera's image: speckle contrast in the screenshots.
views = [v for v in views if v is not scene]
for k, view in enumerate(views):
    path = os.path.join(out_dir, "state_view%d.png" % k)
    pvs.SaveScreenshot(path, view, ImageResolution=[600, 500])
    png = vtkPNGReader()
    png.SetFileName(path)
    png.Update()
    rgb = vtk_to_numpy(png.GetOutput().GetPointData().GetScalars()).reshape(500, 600, -1)
    rgb = rgb[..., :3].astype(float)
    grey = (np.abs(rgb[..., 0] - rgb[..., 1]) <= 2) & (np.abs(rgb[..., 1] - rgb[..., 2]) <= 2)
    middle = rgb[200:300, 250:350, 0]
    assert grey[200:300, 250:350].all() and middle.std() > 30.0, (k, middle.std())
    print("view", k, "screenshot", path, "centre std %.1f" % middle.std())
print("state loaded and rendered:", state)
