"""Run inside the ParaView GUI: paraview --dr --script=gui_screenshot.py (under Xvfb).

The script is what a user does in the client: the DICRaster plugin (Plugin Manager), the bundled
quad8 plate, "DIC Speckle Pattern" as the texture of "DIC Camera Images", the output image shown
in the render view (Slice, 2D, reset camera), File > Save Screenshot. Then it checks the PIXELS
of that screenshot against the filter's image: the region showing the image has the image's
aspect ratio, the speckle contrast, the grey levels the colour map gives the image's values
(a linear black-to-white map of 0-255, flat lighting) and a high correlation with the image
itself. It exits the client with status 0 (pass) or 1 (fail); the client has no Python quit
call, but SystemExit raised by a --script ends it with that status.

Environment: DICRASTER_GUI_PLUGIN (DICRaster.so), DICRASTER_GUI_DATA (the directory holding
plate_quad8.vtu), DICRASTER_GUI_OUT (a directory for the screenshot and gui_result.txt),
DICRASTER_GUI_COPY (optional: where to copy the screenshot too), DICRASTER_GUI_STAY (see the end).
"""
import os
import shutil
import sys
import traceback

OUT = os.environ.get("DICRASTER_GUI_OUT", os.getcwd())
RESULT = os.path.join(OUT, "gui_result.txt")
W, H = 320, 256                # camera image
SHOT = (1000, 800)             # screenshot
BACKGROUND = (0.2, 0.3, 0.6)   # not grey, so that the image region can be told from it


def log(*words):
    with open(RESULT, "a") as f:
        f.write(" ".join(str(w) for w in words) + "\n")
    sys.__stdout__.write(" ".join(str(w) for w in words) + "\n")
    sys.__stdout__.flush()


def plugin_listed_and_loaded():
    """The Plugin Manager's list (vtkSMPluginManager's local plugins information)."""
    from paraview import servermanager

    info = servermanager.vtkSMProxyManager.GetProxyManager().GetPluginManager() \
        .GetLocalInformation()
    for i in range(info.GetNumberOfPlugins()):
        if info.GetPluginName(i) == "DICRaster":
            return bool(info.GetPluginLoaded(i))
    return False


def run():
    import numpy as np
    from paraview import servermanager
    import paraview.simple as pvs
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader

    plugin = os.environ["DICRASTER_GUI_PLUGIN"]
    if not hasattr(pvs, "DICCameraImages"):  # not auto-loaded from PV_PLUGIN_PATH
        pvs.LoadPlugin(plugin, remote=False, ns=vars(pvs))
    assert plugin_listed_and_loaded(), "DICRaster is not a loaded plugin in the Plugin Manager"
    log("plugin DICRaster loaded")

    mesh = pvs.XMLUnstructuredGridReader(
        registrationName="plate_quad8.vtu",
        FileName=[os.path.join(os.environ["DICRASTER_GUI_DATA"], "plate_quad8.vtu")])
    speckle = pvs.DICSpecklePattern(Dimensions=[290, 232], SpeckleDiameter=4.0, Seed=2)
    images = pvs.DICCameraImages(Input=mesh, Texture=speckle)
    images.ImageSize = [W, H]
    images.Shading = "Texture"
    images.DisplacementArray = "displacement"

    view = pvs.GetActiveViewOrCreate("RenderView")
    display = pvs.Show(images, view)
    # The proxy's RepresentationType hint: images show as images, not as their outline.
    assert display.Representation == "Surface", display.Representation
    pvs.ColorBy(display, ("POINTS", "intensity"))
    lut = pvs.GetColorTransferFunction("intensity")
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [0.0, 0.0, 0.0, 0.0, 255.0, 1.0, 1.0, 1.0]
    lut.AutomaticRescaleRangeMode = "Never"
    display.SetScalarBarVisibility(view, False)
    display.Ambient = 1.0   # flat: the screen colour is the colour map's colour
    display.Diffuse = 0.0
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = list(BACKGROUND)
    view.InteractionMode = "2D"
    pvs.Render(view)  # the first render of a view resets its camera
    view.ResetCamera(False)
    view.CameraParallelScale = 0.5 * (H - 1) * 1.05  # fit the image's height, 5 % margin
    pvs.Render(view)
    pvs.SetActiveSource(images)

    shot = os.path.join(OUT, "gui_screenshot.png")
    pvs.SaveScreenshot(shot, view, ImageResolution=list(SHOT))
    log("screenshot", shot)

    # The filter's image, row 0 = top of the sensor.
    output = servermanager.Fetch(images)
    assert output.GetNumberOfBlocks() == 1, output.GetNumberOfBlocks()
    block = output.GetBlock(0)
    assert block.GetDimensions() == (W, H, 1), block.GetDimensions()
    image = vtk_to_numpy(block.GetPointData().GetArray("intensity")).reshape(H, W)[::-1]

    reader = vtkPNGReader()
    reader.SetFileName(shot)
    reader.Update()
    png = reader.GetOutput()
    sw, sh, _ = png.GetDimensions()
    assert (sw, sh) == SHOT, (sw, sh)
    rgb = vtk_to_numpy(png.GetPointData().GetScalars()).reshape(sh, sw, -1)[::-1, :, :3]
    rgb = rgb.astype(float)
    grey = (np.abs(rgb[..., 0] - rgb[..., 1]) <= 2) & (np.abs(rgb[..., 1] - rgb[..., 2]) <= 2)
    rows, cols = np.nonzero(grey)
    assert rows.size > 0.2 * sw * sh, "the image covers %d screenshot pixels" % rows.size
    top, bottom, left, right = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    region = rgb[top:bottom, left:right, 0]
    log("image region", (left, top, right, bottom), "of", (sw, sh))
    aspect = (right - left) / (bottom - top)
    assert abs(aspect / (W / H) - 1.0) < 0.02, "aspect %.4f, image %.4f" % (aspect, W / H)
    assert grey[top:bottom, left:right].mean() > 0.999, "non-grey pixels inside the image"

    # The screenshot at each region pixel samples the image pixel under it.
    ys = ((np.arange(bottom - top) + 0.5) * H / (bottom - top)).astype(int).clip(0, H - 1)
    xs = ((np.arange(right - left) + 0.5) * W / (right - left)).astype(int).clip(0, W - 1)
    expected = np.clip(image[np.ix_(ys, xs)], 0.0, 255.0)
    correlation = np.corrcoef(region.ravel(), expected.ravel())[0, 1]
    log("screen mean %.2f std %.2f; image-mapped mean %.2f std %.2f; correlation %.4f" % (
        region.mean(), region.std(), expected.mean(), expected.std(), correlation))
    assert region.std() > 40.0, "no speckle contrast on screen (std %.2f)" % region.std()
    assert abs(region.mean() - expected.mean()) < 4.0, "screen grey level off the colour map"
    assert correlation > 0.85, "the screenshot does not show the filter's image"

    copy = os.environ.get("DICRASTER_GUI_COPY")
    if copy:
        os.makedirs(os.path.dirname(os.path.abspath(copy)), exist_ok=True)
        shutil.copyfile(shot, copy)
        log("copied to", copy)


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
    # DICRASTER_GUI_STAY=1 leaves the client running (to photograph its whole window from
    # outside, after it has repainted); the test never sets it.
    if not os.environ.get("DICRASTER_GUI_STAY"):
        sys.exit(status)
