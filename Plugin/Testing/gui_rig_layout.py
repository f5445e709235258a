"""Run inside the ParaView GUI: paraview --dr --script=gui_rig_layout.py (under Xvfb), for the
README's picture of the ready layout; capture_gui_window.py with
DICRASTER_GUI_SCRIPT=gui_rig_layout.py photographs the whole window afterwards.

What a user does in the client: the DICRaster plugin, then the pipeline of the bundled stereo
example (Examples/ParaView/make_state.py: the quad8 plate, "DIC Speckle Pattern" as the texture of
"DIC Camera Images", Camera Rig "Stereo") laid out by the macro Examples/ParaView/dic_rig_layout.py:
the mesh and the "Camera Rig" output in a 3-D view beside one 2-D view per camera image. Checks
that the layout has the three views with the rig, the mesh and both images shown, writes PASS or
FAIL to $DICRASTER_GUI_OUT/gui_result.txt and exits the client (unless DICRASTER_GUI_STAY).

Environment: DICRASTER_GUI_PLUGIN (DICRaster.so), DICRASTER_GUI_DATA (Examples/ParaView/data, whose
parent holds make_state.py), DICRASTER_GUI_OUT, DICRASTER_GUI_STAY.
"""
import os
import sys
import traceback

OUT = os.environ.get("DICRASTER_GUI_OUT", os.getcwd())
RESULT = os.path.join(OUT, "gui_result.txt")


def log(*words):
    with open(RESULT, "a") as f:
        f.write(" ".join(str(w) for w in words) + "\n")
    sys.__stdout__.write(" ".join(str(w) for w in words) + "\n")
    sys.__stdout__.flush()


def run():
    from paraview import servermanager
    import paraview.simple as pvs

    if not hasattr(pvs, "DICCameraImages"):  # not auto-loaded from PV_PLUGIN_PATH
        pvs.LoadPlugin(os.environ["DICRASTER_GUI_PLUGIN"], remote=False, ns=vars(pvs))
    # (a --script has no __file__: the examples are found from the data directory)
    sys.path.insert(0, os.path.dirname(os.path.abspath(os.environ["DICRASTER_GUI_DATA"])))
    import make_state

    first = set(pvs.GetViews())  # the client's own first view, left in its "Layout #1" tab
    images = make_state.build()
    views = [v for v in pvs.GetViews() if v.GetXMLName() == "RenderView" and v not in first]
    assert len(views) == 3, views
    def shown(proxy, view):  # (simple.GetRepresentation would make and show one)
        rep = servermanager.GetRepresentation(proxy, view)
        return rep is not None and rep.Visibility == 1

    rig = [v for v in views if shown(pvs.OutputPort(images, 1), v)]
    assert len(rig) == 1, "the rig is in %d views" % len(rig)
    mesh = pvs.FindSource("plate_quad8.vtu")
    assert shown(mesh, rig[0]), "the scene view lacks the mesh"
    for name in ("camera0", "camera1"):
        block = pvs.FindSource(name)
        assert block is not None and any(shown(block, v) for v in views), name
    for view in views:
        pvs.Render(view)
    log("layout: 3-D view with the mesh and the rig, 2 image views")


status = 1
try:
    if os.path.exists(RESULT):
        os.remove(RESULT)
    run()
    status = 0
    log("PASS")
except BaseException:  # noqa: BLE001 (whatever fails, the client must still exit)
    log(traceback.format_exc())
    log("FAIL")
finally:
    if not os.environ.get("DICRASTER_GUI_STAY"):
        sys.exit(status)
