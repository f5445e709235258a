// Core's rendered image -> the vtkImageData block vtkDICRasterFilter outputs (intensity, and the
// truth arrays); used inside DICRaster::Filters only (Core types never appear in a wrapped header).
#ifndef vtkDICImageConversion_h
#define vtkDICImageConversion_h

#include "vtkDICSceneConversion.h"
#include "vtkSmartPointer.h"

#include <dicraster/render.hpp>

class vtkImageData;

namespace dicraster_vtk
{
// Core's Image (row 0 = top of the sensor) as a VTK image (row j = sensor row h - 1 - j); with
// `truth`, also depth, element_id (the input's cell ids), mesh_id (its leaf) and displacement_px.
vtkSmartPointer<vtkImageData> ToVTKImage(const dicraster::RenderResult& result,
  const ConvertedScene& converted, const dicraster::Camera& camera, bool truth);
}

#endif
