"""Writes dic_stereo.pvsm, the ParaView state of the bundled stereo example.

    . build/env.sh
    xvfb-run -a pvpython Examples/ParaView/make_state.py      # (needs a display for the views)

The state: data/plate_quad8.vtu -> "DIC Camera Images" (Camera Rig Stereo, 20 degrees, the default
2464 x 2056, 3.45 um, 50 mm cameras framing the plate, its 'displacement' applied) textured with
"DIC Speckle Pattern" (about 4 camera pixels per speckle), in the ready layout of the macro
dic_rig_layout.py: a 3-D view of the plate and the filter's "Camera Rig" output beside the two
camera images in 2D views, a linear grey map over the texture's range. The data file is stored as
the relative path data/plate_quad8.vtu; open the state with File > Load State, "Search files under specified
directory" = Examples/ParaView/data (or LoadState(..., data_directory=...) in Python), with the
DICRaster plugin loaded.
"""
import os
import re
import sys

import paraview.simple as pvs

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from dic_rig_layout import ready_layout  # noqa: E402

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

    ready_layout(images, name="DIC stereo")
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
