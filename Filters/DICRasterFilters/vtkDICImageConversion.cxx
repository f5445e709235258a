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
#include <memory>
#include <mutex>
#include <type_traits>
#include <unordered_map>
#include <utility>

namespace dicraster_vtk
{
namespace
{
// Core's image buffers lent to VTK arrays. vtkBuffer frees its memory through a plain function of
// the data pointer, without a context, so the vector that owns the memory is kept here, found by
// that pointer and destroyed when VTK frees it (on whichever thread drops the last reference).
// The table itself is never destroyed: an array can be freed during static destruction (an image
// Python still holds at exit).
class LentBuffers
{
public:
  // `values` as the memory of `array`, with `components` per tuple. When VTK frees it, the
  // vector goes to `returned` (which may keep its memory) and is then destroyed.
  template <class Array, class V, class Returned = void (*)(V&&)>
  static void Lend(Array* array, int components, V&& values, Returned returned = [](V&&) {})
  {
    static_assert(!std::is_lvalue_reference_v<V>, "the vector is consumed");
    static_assert(std::is_same_v<typename Array::ValueType, typename V::value_type>,
      "the VTK array must hold the vector's own value type");
    array->SetNumberOfComponents(components);
    if (values.empty())
    {
      return;
    }
    // A move keeps the data pointer.
    std::shared_ptr<V> owner(new V(std::move(values)), [returned](V* v) {
      returned(std::move(*v));
      delete v;
    });
    typename V::value_type* data = owner->data();
    const auto size = static_cast<vtkIdType>(owner->size());
    {
      LentBuffers& lent = Get();
      const std::lock_guard<std::mutex> lock(lent.Mutex);
      lent.Owners.emplace(data, std::move(owner));
    }
    array->SetArray(data, size, 0, vtkAbstractArray::VTK_DATA_ARRAY_USER_DEFINED);
    array->SetArrayFreeFunction(&LentBuffers::Free);
  }

private:
  static LentBuffers& Get()
  {
    static LentBuffers* const lent = new LentBuffers;
    return *lent;
  }

  static void Free(void* data)
  {
    std::shared_ptr<void> owner; // released after the lock
    LentBuffers& lent = Get();
    const std::lock_guard<std::mutex> lock(lent.Mutex);
    const auto it = lent.Owners.find(data);
    if (it != lent.Owners.end())
    {
      owner = std::move(it->second);
      lent.Owners.erase(it);
    }
  }

  std::mutex Mutex;
  std::unordered_map<const void*, std::shared_ptr<void>> Owners;
};

// Sensor rows (row 0 at the top) to VTK's (row 0 at the bottom), in place.
template <class T>
void FlipRows(T* data, int w, int h, int components)
{
  const std::size_t row = static_cast<std::size_t>(w) * components;
  for (int j = 0; j < h / 2; ++j)
  {
    T* top = data + row * j;
    std::swap_ranges(top, top + row, data + row * (h - 1 - j));
  }
}
}

vtkSmartPointer<vtkImageData> ToVTKImage(dicraster::RenderResult&& result,
  const ConvertedScene& converted, const dicraster::Camera& camera, bool truth,
  const std::weak_ptr<const dicraster::Renderer>& recycler)
{
  dicraster::Image& image = result.image;
  const int w = image.width, h = image.height, channels = image.channels;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  auto output = vtkSmartPointer<vtkImageData>::New();
  output->SetDimensions(w, h, 1);
  output->SetSpacing(1.0, 1.0, 1.0);
  output->SetOrigin(0.0, 0.0, 0.0);

  vtkNew<vtkDoubleArray> intensity;
  intensity->SetName("intensity");
  FlipRows(image.values.data(), w, h, channels);
  LentBuffers::Lend(intensity.Get(), channels, std::move(image.values),
    [recycler, w, h, channels](dicraster::PixelValues&& values) {
      const auto renderer = recycler.lock();
      if (!renderer)
      {
        return;
      }
      dicraster::Image spare;
      spare.width = w;
      spare.height = h;
      spare.channels = channels;
      spare.values = std::move(values);
      try
      {
        renderer->recycle(std::move(spare));
      }
      catch (...)
      {
        // Called from VTK's free function: memory that cannot be kept is freed.
      }
    });
  output->GetPointData()->SetScalars(intensity);
  if (!truth)
  {
    return output;
  }

  // Core's truth buffers become VTK's values in place, in sensor order, then are turned upside
  // down; the parent coordinates (two per pixel) become displacement_px. element_id is copied:
  // Core's std::int64_t is not vtkIdType's type (long vs long long), even where both are 64-bit.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double>& depth = image.depth;
  std::vector<std::int32_t>& meshId = image.mesh_id;
  std::vector<double>& parent = image.parent;
  const std::vector<std::int64_t>& element = image.element_id;
  vtkNew<vtkIdTypeArray> elementId;
  elementId->SetName("element_id");
  elementId->SetNumberOfTuples(static_cast<vtkIdType>(pixels));
  vtkIdType* ids = elementId->GetPointer(0);
  for (int row = 0; row < h; ++row)
  {
    const std::size_t first = static_cast<std::size_t>(row) * w;
    vtkIdType* idRow = ids + static_cast<std::size_t>(h - 1 - row) * w;
    for (int i = 0; i < w; ++i)
    {
      const std::size_t s = first + i;
      const int m = meshId[s];
      if (m < 0)
      {
        // NaN rather than Core's +inf, so that ParaView's colour range stays finite.
        depth[s] = nan;
        idRow[i] = -1;
        meshId[s] = -1;
        parent[2 * s] = parent[2 * s + 1] = nan;
        continue;
      }
      const auto& origin = converted.Origins[static_cast<std::size_t>(m)];
      const std::int64_t e = element[s];
      idRow[i] = origin.CellIds[static_cast<std::size_t>(e)];
      meshId[s] = origin.Leaf;
      // One frame per update: frame 0 is the current configuration, frame -1 the reference. A
      // mesh without displacement is the same point in both: one projection, p - p as before.
      const dicraster::Mesh& mesh = converted.Scene.meshes[static_cast<std::size_t>(m)];
      const double xi = parent[2 * s], eta = parent[2 * s + 1];
      const auto now = camera.project(dicraster::surfacePoint(mesh, e, xi, eta, 0));
      const auto ref = mesh.displacements.empty()
        ? now
        : camera.project(dicraster::surfacePoint(mesh, e, xi, eta, -1));
      for (int c = 0; c < 2; ++c)
      {
        parent[2 * s + c] = now && ref ? (*now)[c] - (*ref)[c] : nan;
      }
    }
  }
  FlipRows(depth.data(), w, h, 1);
  FlipRows(meshId.data(), w, h, 1);
  FlipRows(parent.data(), w, h, 2);

  vtkNew<vtkDoubleArray> depthArray;
  depthArray->SetName("depth");
  LentBuffers::Lend(depthArray.Get(), 1, std::move(depth));
  vtkNew<vtkIntArray> meshArray;
  meshArray->SetName("mesh_id");
  static_assert(std::is_same_v<int, std::int32_t>, "vtkIntArray holds Core's mesh ids as they are");
  LentBuffers::Lend(meshArray.Get(), 1, std::move(meshId));
  vtkNew<vtkDoubleArray> displacement;
  displacement->SetName("displacement_px");
  LentBuffers::Lend(displacement.Get(), 2, std::move(parent));
  output->GetPointData()->AddArray(depthArray);
  output->GetPointData()->AddArray(elementId);
  output->GetPointData()->AddArray(meshArray);
  output->GetPointData()->AddArray(displacement);
  return output;
}
}
