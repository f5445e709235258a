"""pvpython: load the DICRaster plugin from the build tree and create its filter proxy.

Usage: pvpython --force-offscreen-rendering test_plugin.py <path to DICRaster.so>
"""
import os
import sys

from paraview.simple import LoadPlugin, Sphere, UpdatePipeline, servermanager

plugin = sys.argv[1]
assert os.path.isfile(plugin), plugin
LoadPlugin(plugin, remote=False, ns=globals())

# The proxy's label "DIC Camera Images" becomes paraview.simple's DICCameraImages.
assert "DICCameraImages" in globals(), "DICCameraImages not defined by LoadPlugin"
source = Sphere()
f = DICCameraImages(Input=source)  # noqa: F821 (defined by LoadPlugin)
assert f.GetProperty("SubSampling").GetData() == 2, f.GetProperty("SubSampling").GetData()
assert f.GetProperty("BackgroundValue").GetData() == 0.0
f.SubSampling = 4
f.BackgroundValue = 10.0
UpdatePipeline(proxy=f)

import dicraster  # noqa: E402,F401 (lets Python see the server-side object as vtkDICRasterFilter)

vtk_object = f.GetClientSideObject()
assert vtk_object.GetClassName() == "vtkDICRasterFilter", vtk_object.GetClassName()
assert vtk_object.GetSubSampling() == 4
assert vtk_object.GetBackgroundValue() == 10.0

data = servermanager.Fetch(f)
assert data.IsA("vtkMultiBlockDataSet"), data.GetClassName()

# The filter is listed in the "DIC" category of the filters menu.
menu = f.SMProxy.GetHints().FindNestedElementByName("ShowInMenu")
assert menu is not None and menu.GetAttribute("category") == "DIC"
assert f.SMProxy.GetXMLLabel() == "DIC Camera Images", f.SMProxy.GetXMLLabel()
print("plugin loaded, DICCameraImages proxy created and updated:", plugin)
