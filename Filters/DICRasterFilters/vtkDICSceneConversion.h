// VTK -> dicraster::Scene conversion for vtkDICRasterFilter; used inside DICRaster::Filters only
// (Core types never appear in a wrapped header).
//
// One Core Mesh per (leaf, element type): Core meshes hold a single element type, VTK leaves may
// mix them. Volume cells contribute the faces that no other volume cell of the same leaf shares,
// with their higher-order nodes kept (hex20 -> quad8), which is what vtkUnstructuredGridGeometryFilter
// produces, without making the module depend on VTK::FiltersGeometry.
#ifndef vtkDICSceneConversion_h
#define vtkDICSceneConversion_h

#include "vtkType.h"

#include <dicraster/mesh.hpp>
#include <dicraster/shader.hpp>
#include <dicraster/texture.hpp>

#include <array>
#include <memory>
#include <string>
#include <vector>

class vtkDataSet;
class vtkImageData;

namespace dicraster_vtk
{
enum class ShadingKind
{
  Nodal,
  Texture,
  Analytic
};

struct ConversionOptions
{
  std::string DisplacementArray; // empty: undeformed
  ShadingKind Shading = ShadingKind::Analytic;
  std::string NodalArray;
  std::string TextureCoordinatesArray; // empty: the point data's active TCoords
  dicraster::TextureKernel Kernel = dicraster::TextureKernel::CatmullRom;
  std::shared_ptr<const dicraster::Texture> Texture; // SHADING_TEXTURE only
  dicraster::AnalyticFunction Function = dicraster::AnalyticFunction::Constant;
  dicraster::AnalyticDomain Domain = dicraster::AnalyticDomain::Parent;
  std::array<double, 6> Parameters{ 1.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
  bool SkipUnsupportedCells = false;
};

// Where the elements of Core mesh k came from: element e is cell CellIds[e] of leaf Leaf.
struct MeshOrigin
{
  int Leaf = 0;
  std::vector<vtkIdType> CellIds;
};

struct ConvertedScene
{
  dicraster::Scene Scene;
  std::vector<MeshOrigin> Origins; // parallel to Scene.meshes
  vtkIdType SkippedCells = 0;      // unsupported cells left out (SkipUnsupportedCells)
  std::string FirstSkipped;        // description of the first of them, for the warning
};

// Appends the surface elements of `leaf` (leaf number `leafIndex`, called `leafName` in messages)
// to `out`. Returns false with the reason in `error` for an unsupported cell (unless skipping), a
// missing or malformed array or a non-finite coordinate.
bool AppendLeaf(vtkDataSet* leaf, int leafIndex, const std::string& leafName,
  const ConversionOptions& options, ConvertedScene& out, std::string& error);

// The texture of `image` (1 or 3 components of any scalar type, values in the image's units);
// VTK's point (i, j) is texel (i, j), so no flip. Throws dicraster::InputError when unusable.
std::shared_ptr<const dicraster::Texture> ToCoreTexture(
  vtkImageData* image, dicraster::TextureKernel kernel);
}

#endif
