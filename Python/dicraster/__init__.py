"""DICRaster: synthetic digital-image-correlation camera images of finite-element surface meshes.

The VTK classes of the DICRaster::Filters module, wrapped for Python:

    vtkDICCamera        a calibrated camera (OpenCV conventions, see README.md)
    vtkDICRasterFilter  surface mesh -> one image per camera (vtkMultiBlockDataSet)

Works in Debian's /usr/bin/python3 and in ParaView's pvpython/pvbatch (source build/env.sh to use
a build tree).
"""

# The extension module imports the VTK modules it depends on (vtkmodules.vtkCommonCore, ...).
from .DICRasterFilters import vtkDICCamera, vtkDICRasterFilter

__all__ = ["vtkDICCamera", "vtkDICRasterFilter"]
