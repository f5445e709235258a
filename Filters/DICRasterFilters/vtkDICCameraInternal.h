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
// The Core camera `camera` describes (image size, intrinsics, every distortion coefficient, pose);
// empty, with Core's reason in `error` (e.g. "distortion coefficient k4 (index 5) = 0.1 is not
// implemented"), when Core refuses it or `camera` is null. Builds a fresh Core camera on each
// call: call it once per render, not per point.
std::optional<dicraster::Camera> ToCoreCamera(vtkDICCamera* camera, std::string* error = nullptr);

// Copies a Core camera's image size, intrinsics (the principal point then counts as set),
// distortion coefficients and pose into `camera`; the name is left as it is.
void SetFromCoreCamera(vtkDICCamera* camera, const dicraster::Camera& core);
}

#endif
