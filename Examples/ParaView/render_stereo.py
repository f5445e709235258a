"""Render a stereo pair of DIC images of a mesh with the DICRaster ParaView plugin.

    . build/env.sh
    pvbatch Examples/ParaView/render_stereo.py --out stereo/          # or pvpython
    pvbatch Examples/ParaView/render_stereo.py --mesh results.vtu --displacement disp \\
        --image-size 2464 2056 --stereo-angle 25 --out stereo/

Pipeline: the mesh (any file ParaView reads; default the bundled quad8 plate) -> "DIC Camera
Images" with the "DIC Speckle Pattern" source as its texture, Camera Rig "Stereo" framing the
mesh's bounds -> one 8-bit PNG per camera (camera0.png, camera1.png) plus the camera's OpenCV
calibration file (camera0.yaml, camera1.yaml) in --out. The mesh needs texture coordinates
spanning [0, 1] over it (the bundled plate has them; Texture Map To Plane makes them).

The speckle texture is sized so that one texture pixel is about one camera pixel on the mesh and
--speckle-px is the speckle size in camera pixels (DIC practice: 3-5).

--from-view CAMERA.json takes camera 0's pose from a render view's camera instead of framing
the bounds: a JSON object {"position": [...], "focal_point": [...], "view_up": [...],
"view_angle": deg} (what `view_camera_json()` below writes for GetActiveCamera()). In the GUI's
Python shell the same is one call, copy_view_camera(GetActiveSource(), GetActiveCamera()), or the
macro dic_camera_from_view.py (Macros > Import new macro).
"""
import argparse
import json
import math
import os
import sys

from paraview import servermanager
from paraview.simple import (Delete, GetActiveCamera, LoadPlugin, OpenDataFile, UpdatePipeline)
import paraview.simple as simple

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from dic_camera_from_view import copy_view_camera  # noqa: E402,F401 (re-exported for scripts)


def load_dicraster_plugin(path=None):
    """Loads the DICRaster plugin unless it is loaded already (PV_PLUGIN_PATH auto-loads it)."""
    import dicraster.DICRasterFilters  # noqa: F401 (Python classes of the server-side objects)

    if hasattr(simple, "DICCameraImages"):
        return
    candidates = [path] if path else []
    for directory in os.environ.get("PV_PLUGIN_PATH", "").split(os.pathsep):
        if directory:
            candidates.append(os.path.join(directory, "DICRaster.so"))
            candidates.append(os.path.join(directory, "DICRaster", "DICRaster.so"))
    for candidate in candidates:
        if candidate and os.path.isfile(candidate):
            LoadPlugin(candidate, remote=False, ns=vars(simple))
            return
    raise SystemExit("error: cannot find the DICRaster plugin (DICRaster.so); source build/env.sh "
                     "or pass --plugin")


def view_camera_json(camera=None):
    """A render view camera (default the active one) as the JSON --from-view reads."""
    camera = camera or GetActiveCamera()
    return json.dumps({"position": list(camera.GetPosition()),
                       "focal_point": list(camera.GetFocalPoint()),
                       "view_up": list(camera.GetViewUp()),
                       "view_angle": camera.GetViewAngle()})


def to_uint8(image):
    """The 'intensity' of a filter image as an 8-bit vtkImageData (clamped to 0-255)."""
    from vtkmodules.vtkImagingCore import vtkImageShiftScale

    work = image.NewInstance()
    work.ShallowCopy(image)
    work.GetPointData().SetActiveScalars("intensity")
    cast = vtkImageShiftScale()
    cast.SetInputData(work)
    cast.SetOutputScalarTypeToUnsignedChar()
    cast.ClampOverflowOn()
    cast.Update()
    return cast.GetOutput()


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mesh", default=os.path.join(HERE, "data", "plate_quad8.vtu"),
                        help="mesh file ParaView can open (default: the bundled quad8 plate)")
    parser.add_argument("--displacement", default="displacement",
                        help="3-component point array of displacements ('' for none)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--image-size", type=int, nargs=2, default=[2464, 2056],
                        metavar=("W", "H"), help="sensor size in pixels")
    parser.add_argument("--focal-length", type=float, default=50.0, help="lens, mm")
    parser.add_argument("--pixel-size", type=float, default=0.00345, help="pixel pitch, mm")
    parser.add_argument("--stereo-angle", type=float, default=20.0, help="degrees")
    parser.add_argument("--sub-sampling", type=int, default=2, help="sub-samples per pixel axis")
    parser.add_argument("--speckle-px", type=float, default=4.0,
                        help="speckle diameter in camera pixels")
    parser.add_argument("--seed", type=int, default=1, help="speckle pattern seed")
    parser.add_argument("--from-view", metavar="CAMERA.json",
                        help="camera 0's pose from a render view camera (see above)")
    parser.add_argument("--plugin", help="path to DICRaster.so (default: from PV_PLUGIN_PATH)")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    load_dicraster_plugin(args.plugin)
    if not os.path.isfile(args.mesh):
        raise SystemExit("error: no mesh file " + args.mesh)
    os.makedirs(args.out, exist_ok=True)

    mesh = OpenDataFile(args.mesh)
    if mesh is None:
        raise SystemExit("error: ParaView cannot read " + args.mesh)
    speckle = simple.DICSpecklePattern(Seed=args.seed)
    images = simple.DICCameraImages(Input=mesh, Texture=speckle)
    images.CameraRig = "Stereo"
    images.StereoAngle = args.stereo_angle
    images.ImageSize = args.image_size
    images.FocalLengthMillimetres = args.focal_length
    images.PixelSizeMillimetres = args.pixel_size
    images.SubSampling = args.sub_sampling
    images.Shading = "Texture"
    images.DisplacementArray = args.displacement or "None"
    if args.from_view:
        with open(args.from_view) as f:
            view = json.load(f)
        images.PoseMode = "View Camera"
        images.CameraPosition = view["position"]
        images.CameraFocalPoint = view["focal_point"]
        images.CameraViewUp = view["view_up"]
        images.CameraViewAngle = view.get("view_angle", 30.0)

    # Size the texture from the rig: the mesh's extent in camera 0's image, one texel per pixel.
    UpdatePipeline(proxy=mesh)
    bounds = mesh.GetDataInformation().GetBounds()
    rig = images.GetClientSideObject()
    if rig.BuildCameras(bounds) == 0:
        raise SystemExit("error: cannot build the cameras for the mesh's bounds %s" % (bounds,))
    camera0 = rig.GetRigCamera(0)
    corners = [(x, y, z) for x in bounds[0:2] for y in bounds[2:4] for z in bounds[4:6]]
    pixels = []
    for corner in corners:
        uv = [0.0, 0.0]
        if camera0.Project(corner, uv):
            pixels.append(uv)
    if not pixels:
        raise SystemExit("error: the mesh is not in front of camera 0")
    width = max(p[0] for p in pixels) - min(p[0] for p in pixels)
    height = max(p[1] for p in pixels) - min(p[1] for p in pixels)
    speckle.Dimensions = [max(16, int(math.ceil(width))), max(16, int(math.ceil(height)))]
    speckle.SpeckleDiameter = args.speckle_px

    UpdatePipeline(proxy=images)
    output = servermanager.Fetch(images)
    if output is None or output.GetNumberOfBlocks() == 0:
        raise SystemExit("error: DIC Camera Images produced no image (see the errors above)")

    from vtkmodules.vtkIOImage import vtkPNGWriter

    written = []
    for i in range(output.GetNumberOfBlocks()):
        name = output.GetMetaData(i).Get(output.NAME()) or "camera%d" % i
        png = os.path.join(args.out, name + ".png")
        writer = vtkPNGWriter()
        writer.SetFileName(png)
        writer.SetInputData(to_uint8(output.GetBlock(i)))
        writer.Write()
        yaml = os.path.join(args.out, name + ".yaml")
        if not rig.GetCamera(i).WriteOpenCVFile(yaml):
            raise SystemExit("error: cannot write " + yaml)
        written += [png, yaml]
        print("%s: %d x %d -> %s" % (name, *output.GetBlock(i).GetDimensions()[:2], png))
    for proxy in (images, speckle, mesh):
        Delete(proxy)
    return written


if __name__ == "__main__":
    main()
