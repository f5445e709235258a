"""ParaView macro: the ready DIC layout, the camera rig over the mesh beside each camera's image.

Install once with Macros > Import new macro... (this file); it then is a toolbar button. Select
the "DIC Camera Images" filter (or have only one in the pipeline) and press it: a new layout tab
"DIC rig" opens with, on the left, a 3-D render view showing the filter's input mesh and its
"Camera Rig" output (optical centres, axes, corner rays and sensor outlines, coloured by
camera_id) and, on the right, one 2-D view per camera showing that camera's image in a linear grey
colour map over the texture's range (over the images' range without a texture). make_state.py
builds Examples/ParaView/dic_stereo.pvsm with the same layout.

The same in the Python shell or a pvpython script:

    from dic_rig_layout import ready_layout
    ready_layout(FindSource("DICCameraImages1"))
"""
from paraview import servermanager
import paraview.simple as pvs

GREY_LUT = "intensity"   # the images' colour map (shared by the image views)
RIG_LUT = "camera_id"


def dic_camera_images():
    """The active source if it is a DIC Camera Images filter, else the only one there is."""
    active = pvs.GetActiveSource()
    if active is not None and active.GetXMLName() == "DICCameraImages":
        return active
    found = [p for p in pvs.GetSources().values() if p.GetXMLName() == "DICCameraImages"]
    if len(found) != 1:
        raise RuntimeError("select the DIC Camera Images filter to lay out (found %d)" % len(found))
    return found[0]


def camera_names(images):
    """The image blocks' names (the rig's camera_name field data, one per camera)."""
    pvs.UpdatePipeline(proxy=images)
    rig = servermanager.Fetch(images, idx=1)
    names = rig.GetFieldData().GetAbstractArray("camera_name") if rig else None
    if names is None or names.GetNumberOfValues() == 0:
        raise RuntimeError("DIC Camera Images has no valid cameras (see the Output Messages)")
    return [names.GetValue(i) for i in range(names.GetNumberOfValues())]


def grey_range(images):
    """The texture's scalar range when the filter shades with a texture, else the images'."""
    texture = images.Texture
    if images.Shading == "Texture" and texture is not None:
        pvs.UpdatePipeline(proxy=texture)
        arrays = texture.PointData
        if len(arrays):
            return arrays[arrays.keys()[0]].GetRange(0)
    info = images.GetPointDataInformation()
    if "intensity" in info.keys():
        return info["intensity"].GetRange(0)
    return (0.0, 1.0)


def grey_map(value_range):
    """A linear black-to-white map over value_range, not rescaled by ParaView."""
    lo, hi = value_range
    hi = hi if hi > lo else lo + 1.0
    lut = pvs.GetColorTransferFunction(GREY_LUT)
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [lo, 0.0, 0.0, 0.0, hi, 1.0, 1.0, 1.0]
    lut.AutomaticRescaleRangeMode = "Never"
    return lut


def show_scene(images, view):
    """The mesh and the rig in a 3-D view, looking at both from above the rig's side."""
    mesh = pvs.Show(images.Input, view)
    mesh.SetRepresentationType("Surface")
    mesh.ColorArrayName = ["POINTS", ""]  # solid colour
    mesh.AmbientColor = mesh.DiffuseColor = [0.85, 0.85, 0.8]
    rig = pvs.Show(pvs.OutputPort(images, 1), view)
    rig.SetRepresentationType("Surface")
    pvs.ColorBy(rig, ("CELLS", "camera_id"))
    rig.LineWidth = 2.0
    rig.SetScalarBarVisibility(view, False)
    lut = pvs.GetColorTransferFunction(RIG_LUT)
    lut.ApplyPreset("Rainbow Uniform", True)
    view.OrientationAxesVisibility = 1
    view.CameraParallelProjection = 0
    pvs.Render(view)  # (the first render of a view resets its camera)
    # Oblique, from the cameras' side and above them: the rig's apexes, the mesh in front.
    bounds = servermanager.Fetch(images, idx=1).GetBounds()
    centre = [0.5 * (bounds[2 * i] + bounds[2 * i + 1]) for i in range(3)]
    view.CameraFocalPoint = centre
    size = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
    view.CameraPosition = [centre[0] + 1.1 * size, centre[1] - 1.3 * size, centre[2] + 0.9 * size]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera(False)
    return mesh, rig


def show_image(images, name, view, lut):
    """Camera `name`'s image in a 2-D view, flat, in the grey map, fitted to the view."""
    block = pvs.ExtractBlock(registrationName=name, Input=images, Selectors=["/Root/" + name])
    display = pvs.Show(block, view)
    display.SetRepresentationType("Surface")
    pvs.ColorBy(display, ("POINTS", "intensity"))
    display.LookupTable = lut
    display.SetScalarBarVisibility(view, False)
    display.Ambient = 1.0  # flat: the screen colour is the colour map's colour
    display.Diffuse = 0.0
    view.InteractionMode = "2D"
    view.OrientationAxesVisibility = 0
    pvs.Render(view)
    # Fit the sensor: the image's points span 0..w-1, 0..h-1 (spacing 1).
    x0, x1, y0, y1 = block.GetDataInformation().GetBounds()[:4]
    view.CameraFocalPoint = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0]
    view.CameraPosition = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 10.0 * (x1 - x0 + 1.0)]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = 0.5 * (y1 - y0) * 1.02
    view.CameraParallelProjection = 1
    return block, display


def ready_layout(images=None, name="DIC rig"):
    """Opens the layout for a DIC Camera Images proxy (default: the selected one). Returns
    (layout, scene view, image views)."""
    images = images or dic_camera_images()
    names = camera_names(images)
    lut = pvs.GetColorTransferFunction(GREY_LUT)
    layout = pvs.CreateLayout(name)
    scene = pvs.CreateView("RenderView")
    pvs.AssignViewToLayout(view=scene, layout=layout, hint=0)
    # Left half: the scene; right half: the images, stacked in equal rows (cell k's children are
    # 2k + 1 and 2k + 2; a split returns the first).
    cell = layout.SplitHorizontal(0, 0.5) + 1
    image_views = []
    for i in range(len(names)):
        target = cell
        if i + 1 < len(names):
            target = layout.SplitVertical(cell, 1.0 / (len(names) - i))
            cell = target + 1
        view = pvs.CreateView("RenderView")
        pvs.AssignViewToLayout(view=view, layout=layout, hint=target)
        image_views.append(view)
    show_scene(images, scene)
    for camera, view in zip(names, image_views):
        show_image(images, camera, view, lut)
    grey_map(grey_range(images))  # after ColorBy, which rescales a map to the data it colours
    for view in image_views:
        pvs.Render(view)
    pvs.SetActiveView(scene)
    pvs.SetActiveSource(images)
    return layout, scene, image_views


# Run as a macro (or a script), not when imported (make_state.py, the tests).
if __name__ != "dic_rig_layout" and servermanager.ActiveConnection is not None:
    ready_layout()
    pvs.Render()
