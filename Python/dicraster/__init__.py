"""DICRaster: synthetic digital-image-correlation camera images of finite-element surface meshes.

The VTK classes of the DICRaster::Filters module, wrapped for Python:

    vtkDICCamera         a calibrated camera (OpenCV conventions, see README.md)
    vtkDICRasterFilter   surface mesh -> one image per camera (vtkMultiBlockDataSet)
    vtkDICSpeckleSource  a procedural speckle texture
    vtkDICCameraImages   the filter with GUI-style rig properties (ParaView's "DIC Camera Images")

and the Python helpers built on them:

    image_to_numpy(img)               a filter output image as a NumPy array, row 0 = top of sensor
    stereo_rig(standoff, angle, ...)  two vtkDICCameras looking at a target
    render_sequence(source, cameras, out_dir, ...)
                                      every time step x camera to TIFF/PNG/BMP files plus one
                                      OpenCV calibration YAML per camera; sensor=SensorModel(...)
                                      (or a dict) adds the camera's noise, blur and ADC
    read_mesh(path)                   a reader for .e/.exo/.ex2, .vtu, .vtp, .vtk, .pvd set up
                                      the way the filter needs it (reference points + displacement)

and the command line `dicraster render ...` (dicraster.cli; `dicraster render --help`). Under MPI
(mpirun -np N pvbatch --symmetric script.py, or python3), render_sequence(..., distribute=True)
and `dicraster render --mpi` share the frame x camera jobs over the ranks (dicraster.distribute);
`dicraster sweep SWEEP.json` renders a parameter study (dicraster.sweep).

Works in Debian's /usr/bin/python3 and in ParaView's pvpython/pvbatch (source build/env.sh to use
a build tree, or after `make install`).
"""

# The extension module imports the VTK modules it depends on (vtkmodules.vtkCommonCore, ...).
from .DICRasterFilters import vtkDICCamera, vtkDICCameraImages, vtkDICRasterFilter, vtkDICSpeckleSource

from .images import image_to_numpy, to_grey_levels
from .readers import read_mesh, planar_texture_coordinates
from .rig import stereo_rig
from .render import render_sequence
from .sensor import SensorModel

__all__ = [
    "vtkDICCamera",
    "vtkDICCameraImages",
    "vtkDICRasterFilter",
    "vtkDICSpeckleSource",
    "image_to_numpy",
    "to_grey_levels",
    "stereo_rig",
    "render_sequence",
    "SensorModel",
    "read_mesh",
    "planar_texture_coordinates",
]
