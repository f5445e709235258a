// Core's camera rig geometry (dicraster/camera_rig.hpp) -> the vtkPolyData of vtkDICRasterFilter's
// output port 1, "Camera Rig"; used inside DICRaster::Filters only (Core types never appear in a
// wrapped header).
#ifndef vtkDICCameraRigConversion_h
#define vtkDICCameraRigConversion_h

#include <dicraster/camera.hpp>

#include <optional>
#include <string>
#include <vector>

class vtkPolyData;

namespace dicraster_vtk
{
// Replaces `rig`'s contents with the rig of every camera, each drawn to its
// dicraster::rigDistance from `target` (the scene's centre; empty: none). Per camera c, in this
// order: its points (the optical centre first, shared by its lines) and its lines: the optical
// axis, the rays through the sensor corners 0-3 that the inverse model reaches, and the sensor
// outline (one closed polyline through the border points it reaches). Cell data:
// "camera_id" (int, c), "rig_part" (int: RIG_RAY, RIG_OUTLINE, RIG_AXIS) and "sensor_corner"
// (int, 0-3 for a ray: top left, top right, bottom right, bottom left; -1 otherwise); field data
// "camera_name" (strings, index c).
void ToVTKCameraRig(const std::vector<dicraster::Camera>& cameras,
  const std::vector<std::string>& names, const std::optional<dicraster::Vec3>& target,
  vtkPolyData* rig);

enum RigPart
{
  RIG_RAY = 0,
  RIG_OUTLINE = 1,
  RIG_AXIS = 2
};
}

#endif
