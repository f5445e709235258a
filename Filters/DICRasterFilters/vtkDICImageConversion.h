// Core's rendered image -> the vtkImageData block vtkDICRasterFilter outputs (intensity, and the
// truth arrays); used inside DICRaster::Filters only (Core types never appear in a wrapped header).
#ifndef vtkDICImageConversion_h
#define vtkDICImageConversion_h

#include "vtkDICSceneConversion.h"
#include "vtkSmartPointer.h"

#include <dicraster/render.hpp>

#include <memory>

class vtkImageData;

namespace dicraster_vtk
{
// Core's Image (row 0 = top of the sensor) as a VTK image (row j = sensor row h - 1 - j); with
// `truth`, also depth, element_id (the input's cell ids), mesh_id (its leaf) and displacement_px.
// Consumes `result`: its pixel, depth, mesh id and parent-coordinate buffers are turned upside
// down (and the truth ones into their VTK values) in place and become the VTK arrays' memory, so
// that no image is copied or freshly allocated (first-touch page faults of a new 12.8 MB array
// cost more than the copy). When VTK drops the intensity array, its memory goes back to
// `recycler` (Renderer::recycle) if that renderer still exists, for its next render to write
// into; the rest is freed.
vtkSmartPointer<vtkImageData> ToVTKImage(dicraster::RenderResult&& result,
  const ConvertedScene& converted, const dicraster::Camera& camera, bool truth,
  const std::weak_ptr<const dicraster::Renderer>& recycler = {});
}

#endif
