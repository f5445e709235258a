"""Writes dic_stereo.pvsm, the ParaView state of the bundled stereo example.

    . build/env.sh
    xvfb-run -a pvpython Examples/ParaView/make_state.py      # (needs a display for the views)

The state: data/plate_quad8.vtu -> "DIC Camera Images" (Camera Rig Stereo, 20 degrees, the default
2464 x 2056, 3.45 um, 50 mm cameras framing the plate, its 'displacement' applied) textured with
"DIC Speckle Pattern" (about 4 camera pixels per speckle), and the two camera images side by side in
two 2D render views, grey levels 0-255 black to white. The data file is stored as the relative path
data/plate_quad8.vtu; open the state with File > Load State, "Search files under specified
directory" = Examples/ParaView/data (or LoadState(..., data_directory=...) in Python), with the
DICRaster plugin loaded.
"""
import os
import re
import sys

import paraview.simple as pvs

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "data", "plate_quad8.vtu")
STATE = os.path.join(HERE, "dic_stereo.pvsm")


def build():
    if not hasattr(pvs, "DICCameraImages"):
        plugin = sys.argv[1] if len(sys.argv) > 1 else None
        if not plugin:
            raise SystemExit("usage: make_state.py <DICRaster.so> (or source build/env.sh)")
        pvs.LoadPlugin(plugin, remote=False, ns=vars(pvs))
    mesh = pvs.XMLUnstructuredGridReader(registrationName="plate_quad8.vtu", FileName=[DATA])
    # 2464 px sensor, plate ~ 90 % of its width: ~ 2200 texture pixels across the plate's 100 mm.
    speckle = pvs.DICSpecklePattern(registrationName="Speckle", Dimensions=[2200, 1760],
                                    SpeckleDiameter=4.0, Seed=1)
    images = pvs.DICCameraImages(registrationName="DIC Camera Images", Input=mesh,
                                 Texture=speckle)
    images.CameraRig = "Stereo"
    images.Shading = "Texture"
    images.DisplacementArray = "displacement"

    lut = pvs.GetColorTransferFunction("intensity")
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [0.0, 0.0, 0.0, 0.0, 255.0, 1.0, 1.0, 1.0]
    lut.AutomaticRescaleRangeMode = "Never"

    layout = pvs.CreateLayout("DIC stereo")
    views = [pvs.CreateView("RenderView"), None]
    pvs.AssignViewToLayout(view=views[0], layout=layout, hint=0)
    layout.SplitHorizontal(0, 0.5)
    views[1] = pvs.CreateView("RenderView")
    pvs.AssignViewToLayout(view=views[1], layout=layout, hint=2)
    for i, name in enumerate(["camera0", "camera1"]):
        block = pvs.ExtractBlock(registrationName=name, Input=images, Selectors=["/Root/" + name])
        view = views[i]
        display = pvs.Show(block, view)
        display.SetRepresentationType("Surface")
        pvs.ColorBy(display, ("POINTS", "intensity"))
        display.SetScalarBarVisibility(view, False)
        display.Ambient = 1.0
        display.Diffuse = 0.0
        view.InteractionMode = "2D"
        view.OrientationAxesVisibility = 0
        pvs.Render(view)  # (the first render of a view resets its camera)
        # Fit the sensor: the image's points span 0..w-1, 0..h-1 (spacing 1).
        w, h = images.ImageSize
        view.CameraFocalPoint = [0.5 * (w - 1), 0.5 * (h - 1), 0.0]
        view.CameraPosition = [0.5 * (w - 1), 0.5 * (h - 1), 10.0 * w]
        view.CameraViewUp = [0.0, 1.0, 0.0]
        view.CameraParallelScale = 0.5 * (h - 1) * 1.02
        view.CameraParallelProjection = 1
    pvs.SetActiveSource(images)
    return images


def save():
    pvs.SaveState(STATE)
    with open(STATE) as f:
        text = f.read()
    # Keep the state relocatable: the data file as a path relative to this directory.
    text = text.replace(DATA, "data/plate_quad8.vtu")
    text = re.sub(r'value="[^"]*plate_quad8\.vtu"', 'value="data/plate_quad8.vtu"', text)
    with open(STATE, "w") as f:
        f.write(text)
    print("wrote", STATE, "(%d bytes)" % len(text))


if __name__ == "__main__":
    build()
    save()
