// The "Camera Rig" polydata of vtkDICRasterFilter (port 1) from Core's cameraRigGeometry.
#include "vtkDICCameraRigConversion.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

#include <dicraster/camera_rig.hpp>

namespace dicraster_vtk
{
namespace
{
vtkIdType AddPoint(vtkPoints* points, const dicraster::Vec3& p)
{
  return points->InsertNextPoint(p.x(), p.y(), p.z());
}

struct RigArrays
{
  vtkNew<vtkIntArray> CameraId;
  vtkNew<vtkIntArray> Part;
  vtkNew<vtkIntArray> Corner;

  RigArrays()
  {
    this->CameraId->SetName("camera_id");
    this->Part->SetName("rig_part");
    this->Corner->SetName("sensor_corner");
  }
  void Add(int camera, RigPart part, int corner)
  {
    this->CameraId->InsertNextValue(camera);
    this->Part->InsertNextValue(part);
    this->Corner->InsertNextValue(corner);
  }
};

// One camera's points and lines, its cells' arrays appended to `arrays`.
void AppendCamera(const dicraster::CameraRigGeometry& geometry, int camera, vtkPoints* points,
  vtkCellArray* lines, RigArrays& arrays)
{
  const vtkIdType centre = AddPoint(points, geometry.centre);
  const vtkIdType axis[2] = { centre, AddPoint(points, geometry.axisEnd) };
  lines->InsertNextCell(2, axis);
  arrays.Add(camera, RIG_AXIS, -1);
  for (int k = 0; k < 4; ++k)
  {
    if (const auto& corner = geometry.corners[static_cast<std::size_t>(k)])
    {
      const vtkIdType ray[2] = { centre, AddPoint(points, *corner) };
      lines->InsertNextCell(2, ray);
      arrays.Add(camera, RIG_RAY, k);
    }
  }
  if (geometry.outline.size() >= 2)
  {
    const vtkIdType first = points->GetNumberOfPoints();
    for (const dicraster::Vec3& p : geometry.outline)
    {
      AddPoint(points, p);
    }
    const auto n = static_cast<vtkIdType>(geometry.outline.size());
    lines->InsertNextCell(n + 1);
    for (vtkIdType i = 0; i <= n; ++i)
    {
      lines->InsertCellPoint(first + i % n);
    }
    arrays.Add(camera, RIG_OUTLINE, -1);
  }
}
}

void ToVTKCameraRig(const std::vector<dicraster::Camera>& cameras,
  const std::vector<std::string>& names, const std::optional<dicraster::Vec3>& target,
  vtkPolyData* rig)
{
  rig->Initialize();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  RigArrays arrays;
  vtkNew<vtkStringArray> cameraNames;
  cameraNames->SetName("camera_name");
  for (std::size_t c = 0; c < cameras.size(); ++c)
  {
    const dicraster::Camera& camera = cameras[c];
    AppendCamera(dicraster::cameraRigGeometry(camera, dicraster::rigDistance(camera, target)),
      static_cast<int>(c), points, lines, arrays);
    cameraNames->InsertNextValue(c < names.size() ? names[c] : "camera" + std::to_string(c));
  }
  rig->SetPoints(points);
  rig->SetLines(lines);
  rig->GetCellData()->AddArray(arrays.CameraId);
  rig->GetCellData()->AddArray(arrays.Part);
  rig->GetCellData()->AddArray(arrays.Corner);
  rig->GetCellData()->SetActiveScalars("camera_id");
  rig->GetFieldData()->AddArray(cameraNames);
}
}
