#include "vtkDICImageConversion.h"

#include "vtkDoubleArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <algorithm>
#include <cstdint>
#include <limits>

namespace dicraster_vtk
{
vtkSmartPointer<vtkImageData> ToVTKImage(const dicraster::RenderResult& result,
  const ConvertedScene& converted, const dicraster::Camera& camera, bool truth)
{
  const dicraster::Image& image = result.image;
  const int w = image.width, h = image.height, channels = image.channels;
  const vtkIdType pixels = static_cast<vtkIdType>(w) * h;
  auto output = vtkSmartPointer<vtkImageData>::New();
  output->SetDimensions(w, h, 1);
  output->SetSpacing(1.0, 1.0, 1.0);
  output->SetOrigin(0.0, 0.0, 0.0);

  auto sensorIndex = [&](vtkIdType p) {
    const vtkIdType i = p % w, j = p / w;
    return static_cast<std::size_t>((h - 1 - j) * static_cast<vtkIdType>(w) + i);
  };

  vtkNew<vtkDoubleArray> intensity;
  intensity->SetName("intensity");
  intensity->SetNumberOfComponents(channels);
  intensity->SetNumberOfTuples(pixels);
  double* values = intensity->GetPointer(0);
  for (vtkIdType p = 0; p < pixels; ++p)
  {
    std::copy_n(image.values.data() + sensorIndex(p) * channels, channels, values + p * channels);
  }
  output->GetPointData()->SetScalars(intensity);
  if (!truth)
  {
    return output;
  }

  const double nan = std::numeric_limits<double>::quiet_NaN();
  vtkNew<vtkDoubleArray> depth;
  depth->SetName("depth");
  depth->SetNumberOfTuples(pixels);
  vtkNew<vtkIdTypeArray> elementId;
  elementId->SetName("element_id");
  elementId->SetNumberOfTuples(pixels);
  vtkNew<vtkIntArray> meshId;
  meshId->SetName("mesh_id");
  meshId->SetNumberOfTuples(pixels);
  vtkNew<vtkDoubleArray> displacement;
  displacement->SetName("displacement_px");
  displacement->SetNumberOfComponents(2);
  displacement->SetNumberOfTuples(pixels);
  for (vtkIdType p = 0; p < pixels; ++p)
  {
    const std::size_t s = sensorIndex(p);
    const int m = image.mesh_id[s];
    if (m < 0)
    {
      depth->SetValue(p, nan);
      elementId->SetValue(p, -1);
      meshId->SetValue(p, -1);
      displacement->SetTypedComponent(p, 0, nan);
      displacement->SetTypedComponent(p, 1, nan);
      continue;
    }
    const auto& origin = converted.Origins[static_cast<std::size_t>(m)];
    const std::int64_t e = image.element_id[s];
    depth->SetValue(p, image.depth[s]);
    elementId->SetValue(p, origin.CellIds[static_cast<std::size_t>(e)]);
    meshId->SetValue(p, origin.Leaf);
    // One frame per update: frame 0 is the current configuration, frame -1 the reference.
    const dicraster::Mesh& mesh = converted.Scene.meshes[static_cast<std::size_t>(m)];
    const double xi = image.parent[2 * s], eta = image.parent[2 * s + 1];
    const auto now = camera.project(dicraster::surfacePoint(mesh, e, xi, eta, 0));
    const auto ref = camera.project(dicraster::surfacePoint(mesh, e, xi, eta, -1));
    for (int c = 0; c < 2; ++c)
    {
      displacement->SetTypedComponent(p, c, now && ref ? (*now)[c] - (*ref)[c] : nan);
    }
  }
  output->GetPointData()->AddArray(depth);
  output->GetPointData()->AddArray(elementId);
  output->GetPointData()->AddArray(meshId);
  output->GetPointData()->AddArray(displacement);
  return output;
}
}
