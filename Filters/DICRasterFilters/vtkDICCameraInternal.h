// Conversion between vtkDICCamera and dicraster::Camera; used inside DICRaster::Filters only
// (Core types never appear in a wrapped header).
#ifndef vtkDICCameraInternal_h
#define vtkDICCameraInternal_h

#include <dicraster/camera.hpp>

#include <optional>
#include <string>

class vtkDICCamera;

namespace dicraster_vtk
{
// The Core camera `camera` describes; empty, with the reason in `error`, when Core refuses it.
std::optional<dicraster::Camera> ToCoreCamera(vtkDICCamera* camera, std::string* error = nullptr);
}

#endif
