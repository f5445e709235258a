"""The validation scenes, rendered with DICRaster's own Python API (run under /usr/bin/python3 with
build/env.sh sourced: it needs ParaView's vtkmodules and the built dicraster package).

Two scenes:

- A flat square plate (quad4 mesh, z = 0) seen face-on by one pinhole camera whose sensor is
  parallel to it, so an in-plane rigid translation is a uniform image translation and a uniform
  in-plane strain is a uniform image strain about the principal point. Each time step of the
  plate's history is one case (t = 0 is the reference).
- The bundled plate with a hole (dicraster.platehole, Kirsch's field, quad8) written as Exodus II
  and read back with read_mesh, seen by camera 0 of the demo's 20 deg stereo rig.

Ground truth at DIC subset centres comes from dicraster.groundtruth.sample_subsets (the mesh's own
interpolation of the nodal displacement, Lagrangian: the material point at the reference subset
centre), never from the rendered images.
"""
import math
import os

import numpy as np
from vtkmodules.util import numpy_support as ns
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP

import dicraster
from dicraster import groundtruth, platehole
from dicraster.readers import time_steps_of

VTK_QUAD = 9
DISP = "DISP"
# The flat-plate camera: the demo's 50 mm lens and 3.45 um pixels at 500 mm (0.0345 mm per pixel
# on the plate), a modest 512 x 512 sensor.
FOCAL_MM, PIXEL_MM, STANDOFF_MM = 50.0, 0.00345, 500.0


def frontal_camera(size=512):
    cam = dicraster.vtkDICCamera()
    cam.SetImageSize(size, size)
    f = FOCAL_MM / PIXEL_MM
    cam.SetIntrinsics(f, f, (size - 1) / 2.0, (size - 1) / 2.0, 0.0)
    if not cam.LookAt([0.0, 0.0, STANDOFF_MM], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]):
        raise RuntimeError(cam.GetLastError())
    cam.SetName("cam")
    return cam


def mm_per_px():
    """Plate millimetres per image pixel for frontal_camera (plane z = 0)."""
    return STANDOFF_MM * PIXEL_MM / FOCAL_MM


def square_plate(side_mm, n=4):
    """n x n quad4 elements over [-side/2, side/2]^2 in z = 0, counter-clockwise seen from +z
    (the camera's side). Linear elements interpolate a uniform strain exactly."""
    s = np.linspace(-side_mm / 2, side_mm / 2, n + 1)
    xx, yy = np.meshgrid(s, s)
    points = np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])
    m = n + 1
    cells = [[j * m + i, j * m + i + 1, (j + 1) * m + i + 1, (j + 1) * m + i]
             for j in range(n) for i in range(n)]
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(ns.numpy_to_vtk(points, deep=1))
    grid.SetPoints(pts)
    cells = np.array(cells, dtype=np.int64)
    ca = vtkCellArray()
    ca.SetData(ns.numpy_to_vtkIdTypeArray(np.arange(0, cells.size + 1, 4, dtype=np.int64), deep=1),
               ns.numpy_to_vtkIdTypeArray(cells.ravel().copy(), deep=1))
    grid.SetCells(VTK_QUAD, ca)
    return grid, points


class History(VTKPythonAlgorithmBase):
    """A mesh whose time step k (time = k) carries the displacement fields[k](points) as DISP."""

    def __init__(self, grid, points, fields):
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType="vtkUnstructuredGrid")
        self.grid, self.points, self.fields = grid, points, fields

    def times(self):
        return [float(k) for k in range(len(self.fields))]

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        t = self.times()
        info.Set(SDDP.TIME_STEPS(), t, len(t))
        info.Set(SDDP.TIME_RANGE(), [t[0], t[-1]], 2)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        t = info.Get(SDDP.UPDATE_TIME_STEP()) if info.Has(SDDP.UPDATE_TIME_STEP()) else 0.0
        k = min(max(int(round(t)), 0), len(self.fields) - 1)
        out = vtkUnstructuredGrid.GetData(outInfo)
        out.ShallowCopy(self.grid)
        arr = ns.numpy_to_vtk(np.asarray(self.fields[k](self.points), dtype=float), deep=1)
        arr.SetName(DISP)
        out.GetPointData().AddArray(arr)
        out.GetInformation().Set(out.DATA_TIME_STEP(), float(k))
        return 1


def translation(dx_px, dy_px=0.0):
    s = mm_per_px()
    # The camera's v axis runs along world -y (image "up" is world +y).
    return lambda p: np.tile([dx_px * s, -dy_px * s, 0.0], (len(p), 1))


def uniaxial_strain(eps):
    """u_x = eps x about the plate centre (on the optical axis): a uniform image strain eps along u
    about the principal point, nothing along v."""
    return lambda p: np.column_stack([eps * p[:, 0], np.zeros(len(p)), np.zeros(len(p))])


# Background and speckle grey levels (fractions of full scale). Not the source's defaults 0.9 and
# 0.1: with a float texture those are exactly half a grey level at 8 and at 16 bits
# (0.9 x 255 = 229.5, 0.9 x 65535 = 58981.5), so to_grey_levels' rounding flips every flat
# background or speckle pixel by one level on 1e-13 px of floating-point noise in the render.
LEVELS = (0.88, 0.12)


def speckle(texels, speckle_texels, seed=20240531):
    """vtkDICSpeckleSource of texels^2 double-valued texels (full scale 1.0, so that a 16-bit
    output is not limited to an 8-bit texture's 256 levels)."""
    src = dicraster.vtkDICSpeckleSource()
    src.SetDimensions(texels, texels)
    src.SetSpeckleDiameter(speckle_texels)
    src.SetSeed(seed)
    src.SetBackgroundLevel(LEVELS[0])
    src.SetSpeckleLevel(LEVELS[1])
    src.SetOutputScalarTypeToDouble()
    src.Update()
    return src


def render(source, texture, camera, times, subsampling, interpolation, threads=0):
    """(intensities per time (list of h x w, full scale 1.0), material mask of the first time):
    the sensor's row 0 is row 0 of each array."""
    tex = dicraster.planar_texture_coordinates(source)
    filt = dicraster.vtkDICRasterFilter()
    filt.SetInputConnection(0, tex.GetOutputPort())
    filt.SetInputConnection(1, texture.GetOutputPort())
    filt.SetShadingToTexture()
    filt.SetTextureInterpolation(getattr(filt, interpolation))
    filt.SetSubSampling(int(subsampling))
    filt.SetDisplacementArrayName(DISP)
    filt.SetOutputTruthArrays(True)
    filt.SetNumberOfThreads(threads)
    filt.AddCamera(camera)
    images, mask = [], None
    for t in times:
        if not filt.UpdateTimeStep(t):
            raise RuntimeError(f"render failed at time {t}")
        block = filt.GetOutputDataObject(0).GetBlock(0)
        images.append(dicraster.image_to_numpy(block, "intensity"))
        if mask is None:
            mask = dicraster.image_to_numpy(block, "element_id") >= 0
    return images, mask


def grey(image, bits):
    return dicraster.to_grey_levels(image, bits, None, 1.0)


def plate_with_hole(workdir, scale=0.5, frames=3, element="quad8"):
    """(source, camera, times, plate): the bundled example as Exodus (frames load steps) read
    back with read_mesh, and camera 0 of the demo's stereo rig with `scale` times its pixels per
    axis (pixel size / scale, same field of view)."""
    plate = platehole.PlateWithHole(frames=frames)
    path = platehole.write_exodus(os.path.join(workdir, f"plate_with_hole_{element}.e"), plate,
                                  element)
    w, h = (int(round(s * scale)) for s in (2464, 2056))
    cam0, _ = dicraster.stereo_rig(STANDOFF_MM, 20.0, image_size=(w, h), focal_length_mm=FOCAL_MM,
                                   pixel_size_mm=PIXEL_MM / scale)
    source = dicraster.read_mesh(path)
    return source, cam0, time_steps_of(source), plate


def plate_speckle(plate, camera, speckle_px, texels_per_px):
    """The demo's recipe: a square texture over the plate's width, `texels_per_px` texels per
    pixel footprint at the standoff."""
    footprint = STANDOFF_MM / camera.GetIntrinsics()[0]
    n = int(math.ceil(max(plate.width, plate.height) / (footprint / texels_per_px)))
    texel_mm = max(plate.width, plate.height) / n
    return speckle(n, speckle_px * footprint / texel_mm)


def truth(source, camera, pixels, times):
    """sample_subsets' image displacement (T x n x 2) at reference-image pixels (n x 2, (u, v))."""
    gt = groundtruth.sample_subsets(source, camera, np.asarray(pixels, dtype=float), DISP, times)
    return gt["d_px"]
