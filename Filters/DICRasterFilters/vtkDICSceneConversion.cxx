// VTK -> Core conversion for vtkDICRasterFilter (vtkDICSceneConversion.h): the surface cells of
// every leaf into dicraster::Mesh objects, each of the leaf's arrays and cell arrays validated
// before any value in it is used as an index; and the texture image into a dicraster::Texture.
#include "vtkDICSceneConversion.h"

#include "vtkArrayDispatch.h"
#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkDataArrayRange.h"
#include "vtkDataSet.h"
#include "vtkGenericCell.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPolyData.h"
#include "vtkPoints.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <dicraster/element.hpp>
#include <dicraster/math.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace dicraster_vtk
{
namespace
{
using dicraster::ElementType;

// The cell type's enumerator name (vtkCellType.h). Not vtkCellTypes::GetClassNameFromTypeId:
// VTK 9.2's table swaps the Lagrange (and Bezier) triangle and quadrilateral.
std::string CellTypeName(int type)
{
#define NAME(t)                                                                                    \
  case t:                                                                                          \
    return #t
  switch (type)
  {
    NAME(VTK_EMPTY_CELL);
    NAME(VTK_VERTEX);
    NAME(VTK_POLY_VERTEX);
    NAME(VTK_LINE);
    NAME(VTK_POLY_LINE);
    NAME(VTK_TRIANGLE);
    NAME(VTK_TRIANGLE_STRIP);
    NAME(VTK_POLYGON);
    NAME(VTK_PIXEL);
    NAME(VTK_QUAD);
    NAME(VTK_TETRA);
    NAME(VTK_VOXEL);
    NAME(VTK_HEXAHEDRON);
    NAME(VTK_WEDGE);
    NAME(VTK_PYRAMID);
    NAME(VTK_PENTAGONAL_PRISM);
    NAME(VTK_HEXAGONAL_PRISM);
    NAME(VTK_QUADRATIC_EDGE);
    NAME(VTK_QUADRATIC_TRIANGLE);
    NAME(VTK_QUADRATIC_QUAD);
    NAME(VTK_QUADRATIC_POLYGON);
    NAME(VTK_QUADRATIC_TETRA);
    NAME(VTK_QUADRATIC_HEXAHEDRON);
    NAME(VTK_QUADRATIC_WEDGE);
    NAME(VTK_QUADRATIC_PYRAMID);
    NAME(VTK_BIQUADRATIC_QUAD);
    NAME(VTK_TRIQUADRATIC_HEXAHEDRON);
    NAME(VTK_TRIQUADRATIC_PYRAMID);
    NAME(VTK_QUADRATIC_LINEAR_QUAD);
    NAME(VTK_QUADRATIC_LINEAR_WEDGE);
    NAME(VTK_BIQUADRATIC_QUADRATIC_WEDGE);
    NAME(VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON);
    NAME(VTK_BIQUADRATIC_TRIANGLE);
    NAME(VTK_CUBIC_LINE);
    NAME(VTK_CONVEX_POINT_SET);
    NAME(VTK_POLYHEDRON);
    NAME(VTK_LAGRANGE_CURVE);
    NAME(VTK_LAGRANGE_TRIANGLE);
    NAME(VTK_LAGRANGE_QUADRILATERAL);
    NAME(VTK_LAGRANGE_TETRAHEDRON);
    NAME(VTK_LAGRANGE_HEXAHEDRON);
    NAME(VTK_LAGRANGE_WEDGE);
    NAME(VTK_LAGRANGE_PYRAMID);
    NAME(VTK_BEZIER_CURVE);
    NAME(VTK_BEZIER_TRIANGLE);
    NAME(VTK_BEZIER_QUADRILATERAL);
    NAME(VTK_BEZIER_TETRAHEDRON);
    NAME(VTK_BEZIER_HEXAHEDRON);
    NAME(VTK_BEZIER_WEDGE);
    NAME(VTK_BEZIER_PYRAMID);
#undef NAME
    default:
      return "cell type " + std::to_string(type);
  }
}

// The Core element a 2D VTK cell is, if any. No permutation is needed: Core uses VTK's node order,
// and VTK's Lagrange triangle/quadrilateral of order <= 2 number their nodes like the
// quadratic/biquadratic cells (corners, one node per edge in edge order, centre), as
// vtkLagrangeQuadrilateral/vtkLagrangeTriangle::GetParametricCoords confirm (test_filter.py
// checks it through the renderer).
std::optional<ElementType> SurfaceElement(int type, vtkIdType npts)
{
  switch (type)
  {
    case VTK_TRIANGLE:
      return npts == 3 ? std::optional(ElementType::Tri3) : std::nullopt;
    case VTK_QUAD:
      return npts == 4 ? std::optional(ElementType::Quad4) : std::nullopt;
    case VTK_QUADRATIC_TRIANGLE:
      return npts == 6 ? std::optional(ElementType::Tri6) : std::nullopt;
    case VTK_QUADRATIC_QUAD:
      return npts == 8 ? std::optional(ElementType::Quad8) : std::nullopt;
    case VTK_BIQUADRATIC_QUAD:
      return npts == 9 ? std::optional(ElementType::Quad9) : std::nullopt;
    case VTK_LAGRANGE_TRIANGLE:
      if (npts == 3)
        return ElementType::Tri3;
      if (npts == 6)
        return ElementType::Tri6;
      return std::nullopt; // order > 2, or the 7-node variant with a centre node
    case VTK_LAGRANGE_QUADRILATERAL:
      if (npts == 4)
        return ElementType::Quad4;
      if (npts == 9)
        return ElementType::Quad9;
      return std::nullopt; // order > 2 or direction-dependent orders
    default:
      return std::nullopt;
  }
}

// Volume cells whose faces VTK describes with fixed local node lists (vtkCell::GetFace).
bool IsSupportedVolume(int type)
{
  switch (type)
  {
    case VTK_TETRA:
    case VTK_QUADRATIC_TETRA:
    case VTK_HEXAHEDRON:
    case VTK_QUADRATIC_HEXAHEDRON:
    case VTK_TRIQUADRATIC_HEXAHEDRON:
    case VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON:
    case VTK_WEDGE:
    case VTK_QUADRATIC_WEDGE:
    case VTK_BIQUADRATIC_QUADRATIC_WEDGE:
    case VTK_PYRAMID:
    case VTK_QUADRATIC_PYRAMID:
      return true;
    default:
      return false;
  }
}

struct FaceTemplate
{
  ElementType Type;
  std::vector<int> Local; // node indices into the volume cell, Core order
};

struct VolumeTemplate
{
  vtkIdType Points = 0;
  std::vector<FaceTemplate> Faces;
};

// Face lists per volume cell type, read once from VTK's own cell classes so that the node
// numbering of the higher-order faces is VTK's (outward normals, quadratic nodes kept); then
// applied to every cell through its point ids alone, without a virtual GetCell per cell.
class VolumeFaces
{
public:
  // Null when a face of this cell type is not a Core element (its type in `faceType`).
  const VolumeTemplate* Get(int type, int& faceType)
  {
    auto it = this->Cache.find(type);
    if (it == this->Cache.end())
    {
      it = this->Cache.emplace(type, this->Build(type)).first;
    }
    faceType = it->second.second;
    return it->second.first ? &*it->second.first : nullptr;
  }

private:
  std::pair<std::optional<VolumeTemplate>, int> Build(int type)
  {
    vtkNew<vtkGenericCell> cell;
    cell->SetCellType(type);
    const vtkIdType n = cell->GetNumberOfPoints();
    for (vtkIdType i = 0; i < n; ++i)
    {
      cell->GetPointIds()->SetId(i, i);
      cell->GetPoints()->SetPoint(i, 0.0, 0.0, 0.0);
    }
    VolumeTemplate result;
    result.Points = n;
    for (int f = 0; f < cell->GetNumberOfFaces(); ++f)
    {
      vtkCell* face = cell->GetFace(f);
      const vtkIdType m = face->GetNumberOfPoints();
      const auto element = SurfaceElement(face->GetCellType(), m);
      if (!element)
      {
        return { std::nullopt, face->GetCellType() };
      }
      FaceTemplate t{ *element, {} };
      for (vtkIdType i = 0; i < m; ++i)
      {
        t.Local.push_back(static_cast<int>(face->GetPointId(i)));
      }
      result.Faces.push_back(std::move(t));
    }
    return { std::move(result), VTK_EMPTY_CELL };
  }

  std::map<int, std::pair<std::optional<VolumeTemplate>, int>> Cache;
};

// Faces are identified by their sorted corner ids: a face two volume cells share is interior.
using FaceKey = std::array<vtkIdType, 4>;
struct FaceKeyHash
{
  std::size_t operator()(const FaceKey& k) const
  {
    std::size_t h = 1469598103934665603ull;
    for (vtkIdType v : k)
    {
      h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
    }
    return h;
  }
};

struct PendingFace
{
  ElementType Type;
  vtkIdType Cell;
  std::size_t Offset; // into the flat node list
  FaceKey Key;
};

struct Group
{
  std::vector<vtkIdType> Nodes; // leaf point ids, Core order, element-major
  std::vector<vtkIdType> Cells; // original cell id per element
};

std::string ListPointArrays(vtkPointData* pd)
{
  std::ostringstream os;
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
  {
    const char* name = pd->GetArrayName(i);
    os << (i ? ", " : "") << "'" << (name ? name : "(unnamed)") << "'";
  }
  const std::string s = os.str();
  return s.empty() ? "none" : s;
}

// A named point-data array with an allowed component count, or null with the reason in `error`.
vtkDataArray* RequireArray(vtkPointData* pd, const std::string& name, const char* role,
  int minComponents, int maxComponents, const std::string& leafName, std::string& error)
{
  vtkDataArray* array = pd->GetArray(name.c_str());
  if (!array)
  {
    error = std::string(role) + " array '" + name + "' is not in the point data of " + leafName +
      " (point arrays: " + ListPointArrays(pd) + ")";
    return nullptr;
  }
  const int c = array->GetNumberOfComponents();
  if (c < minComponents || c > maxComponents)
  {
    std::ostringstream os;
    os << role << " array '" << name << "' of " << leafName << " has " << c << " components; ";
    if (minComponents == maxComponents)
      os << minComponents << " expected";
    else
      os << minComponents << " to " << maxComponents << " expected";
    error = os.str();
    return nullptr;
  }
  return array;
}

bool Finite(const double* v, int n)
{
  return std::all_of(v, v + n, [](double x) { return std::isfinite(x); });
}

// Every value of an array as doubles, in memory order. Dispatched to the array's own value type
// so that a 1024^2 texture is a typed loop, not a million virtual GetTuple calls.
struct CopyValues
{
  template <class Array>
  void operator()(Array* array, double* out) const
  {
    const auto values = vtk::DataArrayValueRange(array);
    std::copy(values.begin(), values.end(), out);
  }
};

// The first n components of the tuples `ids` of an array, as doubles, tuple after tuple (what
// GetTuple gives), through the array's own value type.
struct GatherTuples
{
  template <class Array>
  void operator()(Array* array, const std::vector<vtkIdType>& ids, int n, double* out) const
  {
    const auto tuples = vtk::DataArrayTupleRange(array);
    for (const vtkIdType id : ids)
    {
      const auto tuple = tuples[id];
      for (int c = 0; c < n; ++c)
      {
        *out++ = static_cast<double>(tuple[c]);
      }
    }
  }
};

std::vector<double> Gather(vtkDataArray* array, const std::vector<vtkIdType>& ids, int n)
{
  std::vector<double> out(ids.size() * static_cast<std::size_t>(n));
  if (!vtkArrayDispatch::Dispatch::Execute(array, GatherTuples{}, ids, n, out.data()))
    GatherTuples{}(array, ids, n, out.data()); // an array type outside the dispatch list
  return out;
}

// The coordinates of the points `ids` of `leaf`, three per point.
// The coordinates of the points `ids` of `leaf`, three per point. CheckPointStorage has made
// sure that a point set's coordinate array holds three components per point.
std::vector<double> GatherPoints(vtkDataSet* leaf, const std::vector<vtkIdType>& ids)
{
  auto* pointSet = vtkPointSet::SafeDownCast(leaf);
  if (pointSet && pointSet->GetPoints() && pointSet->GetPoints()->GetData())
    return Gather(pointSet->GetPoints()->GetData(), ids, 3);
  std::vector<double> out(ids.size() * 3);
  for (std::size_t k = 0; k < ids.size(); ++k)
    leaf->GetPoint(ids[k], out.data() + 3 * k);
  return out;
}

// ---- Validation: everything below reads VTK's arrays with ids and offsets taken from the input,
// so each array is checked first (VTK itself accepts any values in them: SetCells, SetData and
// the readers check neither ids nor offsets).

// The point arrays a leaf's meshes read; all checked against the leaf's point count.
struct LeafArrays
{
  vtkDataArray* Displacement = nullptr;
  vtkDataArray* Nodal = nullptr;
  vtkDataArray* UV = nullptr;
};

// A point array must hold one tuple per point: the meshes gather tuples by point id.
bool CheckTuples(vtkDataArray* array, const std::string& role, vtkIdType points,
  const std::string& leafName, std::string& error)
{
  if (!array || array->GetNumberOfTuples() == points)
    return true;
  std::ostringstream os;
  os << role << " array '" << (array->GetName() ? array->GetName() : "(unnamed)") << "' of "
     << leafName << " has " << array->GetNumberOfTuples() << " tuples, but " << leafName
     << " has " << points << " points";
  error = os.str();
  return false;
}

// A point set's coordinates: three components per point (vtkPoints::SetData refuses others, but
// its array can be reshaped afterwards).
bool CheckPointStorage(vtkDataSet* leaf, const std::string& leafName, std::string& error)
{
  auto* pointSet = vtkPointSet::SafeDownCast(leaf);
  vtkDataArray* data =
    pointSet && pointSet->GetPoints() ? pointSet->GetPoints()->GetData() : nullptr;
  if (!data || data->GetNumberOfComponents() == 3)
    return true;
  error = "the points of " + leafName + " have " + std::to_string(data->GetNumberOfComponents()) +
    " components; 3 expected";
  return false;
}

// The displacement, nodal and texture-coordinate arrays the options ask for, each with an
// allowed component count and one tuple per point.
bool FindArrays(vtkDataSet* leaf, const ConversionOptions& options, const std::string& leafName,
  LeafArrays& arrays, std::string& error)
{
  vtkPointData* pd = leaf->GetPointData();
  if (!options.DisplacementArray.empty() &&
    !(arrays.Displacement = RequireArray(
        pd, options.DisplacementArray, "displacement", 3, 3, leafName, error)))
  {
    return false;
  }
  if (options.Shading == ShadingKind::Nodal)
  {
    if (options.NodalArray.empty())
    {
      error = "nodal shading needs a nodal array: SetNodalArrayName()";
      return false;
    }
    if (!(arrays.Nodal = RequireArray(pd, options.NodalArray, "nodal", 1, 8, leafName, error)))
      return false;
  }
  const bool needUV = options.Shading == ShadingKind::Texture ||
    (options.Shading == ShadingKind::Analytic &&
      options.Domain == dicraster::AnalyticDomain::Texture);
  if (needUV)
  {
    if (!options.TextureCoordinatesArray.empty())
    {
      arrays.UV = RequireArray(
        pd, options.TextureCoordinatesArray, "texture coordinate", 2, 3, leafName, error);
      if (!arrays.UV)
        return false;
    }
    else if (!(arrays.UV = pd->GetTCoords()))
    {
      error = leafName + " has no active texture coordinates; name an array with "
                         "SetTextureCoordinatesArrayName() (point arrays: " +
        ListPointArrays(pd) + ")";
      return false;
    }
    else if (arrays.UV->GetNumberOfComponents() < 2)
    {
      error = "the texture coordinates of " + leafName + " have " +
        std::to_string(arrays.UV->GetNumberOfComponents()) + " component(s); 2 expected";
      return false;
    }
  }
  const vtkIdType points = leaf->GetNumberOfPoints();
  return CheckPointStorage(leaf, leafName, error) &&
    CheckTuples(arrays.Displacement, "displacement", points, leafName, error) &&
    CheckTuples(arrays.Nodal, "nodal", points, leafName, error) &&
    CheckTuples(arrays.UV, "texture coordinate", points, leafName, error);
}

std::string PointIdError(
  vtkIdType cell, vtkIdType id, vtkIdType points, const std::string& leafName)
{
  std::ostringstream os;
  os << "cell " << cell << " of " << leafName << " uses point id " << id << ", but " << leafName
     << " has " << points << " points";
  return os.str();
}

// One cell array's offsets (one component, starting at 0, never decreasing, within the
// connectivity array) and point ids (0 <= id < points). `firstCell` is the dataset's id of the
// array's first cell (vtkPolyData numbers its verts, lines, polys and strips in one sequence).
struct CheckCellArray
{
  template <class State>
  bool operator()(State& state, vtkIdType points, vtkIdType firstCell, const std::string& what,
    const std::string& leafName, std::string& error) const
  {
    using Value = typename State::ValueType;
    auto* offsetArray = state.GetOffsets();
    auto* connectivityArray = state.GetConnectivity();
    std::ostringstream os;
    os << "the " << what << " of " << leafName << " are malformed: ";
    if (offsetArray->GetNumberOfComponents() != 1 ||
      connectivityArray->GetNumberOfComponents() != 1)
    {
      os << "the offsets and connectivity arrays have " << offsetArray->GetNumberOfComponents()
         << " and " << connectivityArray->GetNumberOfComponents() << " components; 1 expected";
      error = os.str();
      return false;
    }
    const vtkIdType offsets = offsetArray->GetNumberOfValues();
    const vtkIdType ids = connectivityArray->GetNumberOfValues();
    if (offsets < 1)
    {
      os << "the offsets array is empty (it holds one entry more than there are cells)";
      error = os.str();
      return false;
    }
    const Value* offset = offsetArray->GetPointer(0);
    const Value* connectivity = ids > 0 ? connectivityArray->GetPointer(0) : nullptr;
    if (offset[0] != 0)
    {
      os << "the first offset is " << static_cast<vtkIdType>(offset[0]) << ", not 0";
      error = os.str();
      return false;
    }
    for (vtkIdType c = 0; c + 1 < offsets; ++c)
    {
      const auto begin = static_cast<vtkIdType>(offset[c]);
      const auto end = static_cast<vtkIdType>(offset[c + 1]);
      if (end < begin || end > ids)
      {
        os << "cell " << firstCell + c << " ends at offset " << end;
        if (end < begin)
          os << ", before it begins (" << begin << ")";
        else
          os << ", beyond the " << ids << " ids of the connectivity array";
        error = os.str();
        return false;
      }
      for (vtkIdType k = begin; k < end; ++k)
      {
        const auto id = static_cast<vtkIdType>(connectivity[k]);
        if (id < 0 || id >= points)
        {
          error = PointIdError(firstCell + c, id, points, leafName);
          return false;
        }
      }
    }
    return true;
  }
};

bool ValidCellArray(vtkCellArray* cells, vtkIdType firstCell, const char* what, vtkIdType points,
  const std::string& leafName, std::string& error)
{
  return !cells || cells->Visit(CheckCellArray{}, points, firstCell, what, leafName, error);
}

// The cell arrays that the walk below reads directly (a vtkUnstructuredGrid's cells and types,
// a vtkPolyData's four arrays), checked before any of their values is used as an index.
bool ValidateTopology(vtkDataSet* leaf, const std::string& leafName, std::string& error)
{
  const vtkIdType points = leaf->GetNumberOfPoints();
  if (auto* grid = vtkUnstructuredGrid::SafeDownCast(leaf))
  {
    vtkCellArray* cells = grid->GetCells();
    if (!cells)
      return true; // no cells
    if (!ValidCellArray(cells, 0, "cells", points, leafName, error))
      return false;
    vtkUnsignedCharArray* types = grid->GetCellTypesArray();
    const vtkIdType typeCount = types ? types->GetNumberOfValues() : 0;
    if (typeCount != cells->GetNumberOfCells() ||
      (types && types->GetNumberOfComponents() != 1))
    {
      std::ostringstream os;
      os << "the cells of " << leafName << " are malformed: " << cells->GetNumberOfCells()
         << " cells but " << typeCount << " cell types";
      error = os.str();
      return false;
    }
    return true;
  }
  if (auto* poly = vtkPolyData::SafeDownCast(leaf))
  {
    vtkIdType first = 0;
    const std::pair<vtkCellArray*, const char*> arrays[] = { { poly->GetVerts(), "verts" },
      { poly->GetLines(), "lines" }, { poly->GetPolys(), "polys" },
      { poly->GetStrips(), "strips" } };
    for (const auto& [cells, what] : arrays)
    {
      if (!ValidCellArray(cells, first, what, points, leafName, error))
        return false;
      first += cells ? cells->GetNumberOfCells() : 0;
    }
  }
  return true;
}

// Calls visit(cell, type, npts, pts) for the cells of `leaf` in order, until it returns false.
// A vtkUnstructuredGrid is read straight from its cell types and its cell array's offsets and
// connectivity: through vtkDataSet's virtual GetCellType and GetCellPoints (vtkCellArray's
// per-call dispatch) a cell cost about 200 ns, which made most of an 86k-element conversion. A
// vtkPolyData likewise from its four cell arrays (its own GetCellPoints goes through a cell map
// that can be stale after the arrays were edited in place). Both were validated first.
struct WalkCellArray
{
  // `type(npts)`: the cell's VTK type (a vtkUnstructuredGrid's types array, or vtkPolyData's
  // rule by the cell's size).
  template <class State, class Type, class Visit>
  bool operator()(State& state, vtkIdType firstCell, const Type& type, Visit& visit) const
  {
    using Value = typename State::ValueType;
    const Value* offsets = state.GetOffsets()->GetPointer(0);
    const Value* connectivity = state.GetConnectivity()->GetPointer(0);
    const vtkIdType cells = state.GetNumberOfCells();
    std::vector<vtkIdType> ids; // 32-bit storage: the ids widened
    for (vtkIdType c = 0; c < cells; ++c)
    {
      const Value* first = connectivity + offsets[c];
      const auto npts = static_cast<vtkIdType>(offsets[c + 1] - offsets[c]);
      const vtkIdType* pts;
      if constexpr (State::ValueTypeIsSameAsIdType)
      {
        pts = reinterpret_cast<const vtkIdType*>(first); // what vtkCellArray itself hands out
      }
      else
      {
        ids.assign(first, first + npts);
        pts = ids.data();
      }
      if (!visit(firstCell + c, type(c, npts), npts, pts))
        return false;
    }
    return true;
  }
};

// vtkPolyData's cell types (vtkPolyData::BuildCells): by the array and the cell's size.
int PolyDataCellType(int array, vtkIdType npts)
{
  switch (array)
  {
    case 0:
      return npts == 1 ? VTK_VERTEX : npts > 1 ? VTK_POLY_VERTEX : VTK_EMPTY_CELL;
    case 1:
      return npts == 2 ? VTK_LINE : npts > 2 ? VTK_POLY_LINE : VTK_EMPTY_CELL;
    case 2:
      return npts == 3 ? VTK_TRIANGLE : npts == 4 ? VTK_QUAD : npts > 4 ? VTK_POLYGON
                                                                          : VTK_EMPTY_CELL;
    default:
      return npts >= 3 ? VTK_TRIANGLE_STRIP : VTK_EMPTY_CELL;
  }
}

template <class Visit>
bool ForEachCell(vtkDataSet* leaf, Visit&& visit)
{
  if (auto* grid = vtkUnstructuredGrid::SafeDownCast(leaf))
  {
    vtkCellArray* cellArray = grid->GetCells();
    if (!cellArray || cellArray->GetNumberOfCells() == 0)
      return true;
    const unsigned char* types = grid->GetCellTypesArray()->GetPointer(0);
    const auto type = [types](vtkIdType c, vtkIdType) { return static_cast<int>(types[c]); };
    return cellArray->Visit(WalkCellArray{}, vtkIdType{ 0 }, type, visit);
  }
  if (auto* poly = vtkPolyData::SafeDownCast(leaf))
  {
    vtkCellArray* arrays[] = { poly->GetVerts(), poly->GetLines(), poly->GetPolys(),
      poly->GetStrips() };
    vtkIdType first = 0;
    for (int a = 0; a < 4; ++a)
    {
      if (!arrays[a] || arrays[a]->GetNumberOfCells() == 0)
        continue;
      const auto type = [a](vtkIdType, vtkIdType npts) { return PolyDataCellType(a, npts); };
      if (!arrays[a]->Visit(WalkCellArray{}, first, type, visit))
        return false;
      first += arrays[a]->GetNumberOfCells();
    }
    return true;
  }
  // Other datasets (structured grids, images, ... in a composite input) compute their cells;
  // the visitor still checks every id against the points.
  vtkNew<vtkIdList> scratch;
  const vtkIdType cells = leaf->GetNumberOfCells();
  for (vtkIdType c = 0; c < cells; ++c)
  {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    leaf->GetCellPoints(c, npts, pts, scratch);
    if (!visit(c, leaf->GetCellType(c), npts, pts))
      return false;
  }
  return true;
}

// The node count of a VTK cell type whose size is fixed (0: variable, or not a cell type).
vtkIdType FixedNodeCount(int type)
{
  switch (type)
  {
    case VTK_VERTEX:
      return 1;
    case VTK_LINE:
      return 2;
    case VTK_TRIANGLE:
    case VTK_QUADRATIC_EDGE:
      return 3;
    case VTK_PIXEL:
    case VTK_QUAD:
    case VTK_TETRA:
    case VTK_CUBIC_LINE:
      return 4;
    case VTK_PYRAMID:
      return 5;
    case VTK_WEDGE:
    case VTK_QUADRATIC_TRIANGLE:
    case VTK_QUADRATIC_LINEAR_QUAD:
      return 6;
    case VTK_BIQUADRATIC_TRIANGLE:
      return 7;
    case VTK_VOXEL:
    case VTK_HEXAHEDRON:
    case VTK_QUADRATIC_QUAD:
      return 8;
    case VTK_BIQUADRATIC_QUAD:
      return 9;
    case VTK_PENTAGONAL_PRISM:
    case VTK_QUADRATIC_TETRA:
      return 10;
    case VTK_HEXAGONAL_PRISM:
    case VTK_QUADRATIC_LINEAR_WEDGE:
      return 12;
    case VTK_QUADRATIC_PYRAMID:
      return 13;
    case VTK_QUADRATIC_WEDGE:
      return 15;
    case VTK_BIQUADRATIC_QUADRATIC_WEDGE:
      return 18;
    case VTK_TRIQUADRATIC_PYRAMID:
      return 19;
    case VTK_QUADRATIC_HEXAHEDRON:
      return 20;
    case VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON:
      return 24;
    case VTK_TRIQUADRATIC_HEXAHEDRON:
      return 27;
    default:
      return 0;
  }
}

// ---- Surface cells: the leaf's cells sorted into one group per Core element type.

struct SurfaceCells
{
  std::array<Group, 5> Groups; // by ElementType
  vtkIdType MaxPointId = -1;   // the largest point id any group uses
};

// Sorts the supported cells of a validated leaf into groups, adds the boundary faces of volume
// cells, and refuses (or counts as skipped) the others. A cell whose size is not its type's is
// malformed, not unsupported, and refused even when skipping.
class SurfaceCollector
{
public:
  SurfaceCollector(const std::string& leafName, const ConversionOptions& options,
    ConvertedScene& out, std::string& error)
    : LeafName(leafName)
    , Options(options)
    , Out(out)
    , Error(error)
  {
  }

  bool Collect(vtkDataSet* leaf, SurfaceCells& result)
  {
    this->Points = leaf->GetNumberOfPoints();
    this->Result = &result;
    const bool walked = ForEachCell(
      leaf, [this](vtkIdType c, int type, vtkIdType npts, const vtkIdType* pts) {
        return this->Cell(c, type, npts, pts);
      });
    if (!walked)
      return false;
    this->AddBoundaryFaces();
    return true;
  }

private:
  bool Cell(vtkIdType c, int type, vtkIdType npts, const vtkIdType* pts)
  {
    // Every id indexes the leaf's points and point arrays: one outside them is an error, whether
    // or not the cell would be rendered (already checked for grids and polydata).
    for (vtkIdType i = 0; i < npts; ++i)
    {
      if (pts[i] < 0 || pts[i] >= this->Points)
      {
        this->Error = PointIdError(c, pts[i], this->Points, this->LeafName);
        return false;
      }
    }
    const vtkIdType expected = FixedNodeCount(type);
    if (expected != 0 && npts != expected)
    {
      std::ostringstream os;
      os << "cell " << c << " of " << this->LeafName << " is a " << CellTypeName(type)
         << " with " << npts << " points; a " << CellTypeName(type) << " has " << expected;
      this->Error = os.str();
      return false;
    }
    if (const auto element = SurfaceElement(type, npts))
    {
      this->Add(*element, c, pts, pts + npts);
      return true;
    }
    if (!IsSupportedVolume(type))
      return this->Unsupported(c, this->Described(type, npts));
    int faceType = VTK_EMPTY_CELL;
    const VolumeTemplate* t = this->Volumes.Get(type, faceType);
    if (!t || t->Points != npts)
    {
      std::string what = this->Described(type, npts);
      what += !t ? " whose faces include " + CellTypeName(faceType) + " cells"
                 : " (" + std::to_string(t->Points) + " expected)";
      return this->Unsupported(c, what);
    }
    for (const FaceTemplate& f : t->Faces)
    {
      PendingFace p{ f.Type, c, this->FaceNodes.size(), { -1, -1, -1, -1 } };
      const int corners = f.Type == ElementType::Tri3 || f.Type == ElementType::Tri6 ? 3 : 4;
      for (std::size_t i = 0; i < f.Local.size(); ++i)
      {
        this->FaceNodes.push_back(pts[f.Local[i]]);
        if (static_cast<int>(i) < corners)
          p.Key[i] = pts[f.Local[i]];
      }
      std::sort(p.Key.begin(), p.Key.begin() + corners);
      ++this->FaceCount[p.Key];
      this->Faces.push_back(p);
    }
    return true;
  }

  // The faces no other volume cell of the leaf shares.
  void AddBoundaryFaces()
  {
    for (const PendingFace& f : this->Faces)
    {
      if (this->FaceCount[f.Key] != 1)
        continue;
      const auto first = this->FaceNodes.begin() + static_cast<std::ptrdiff_t>(f.Offset);
      this->Add(f.Type, f.Cell, first, first + dicraster::nodeCount(f.Type));
    }
  }

  template <class It>
  void Add(ElementType type, vtkIdType cell, It first, It last)
  {
    Group& g = this->Result->Groups[static_cast<int>(type)];
    g.Nodes.insert(g.Nodes.end(), first, last);
    g.Cells.push_back(cell);
    for (It i = first; i != last; ++i)
      this->Result->MaxPointId = std::max(this->Result->MaxPointId, static_cast<vtkIdType>(*i));
  }

  static std::string Described(int type, vtkIdType npts)
  {
    std::ostringstream os;
    os << "a " << CellTypeName(type) << " (type " << type << ") cell with " << npts << " points";
    return os.str();
  }

  bool Unsupported(vtkIdType cell, const std::string& what)
  {
    std::ostringstream os;
    os << "cell " << cell << " of " << this->LeafName << " is " << what;
    if (this->Options.SkipUnsupportedCells)
    {
      if (this->Out.SkippedCells++ == 0)
        this->Out.FirstSkipped = os.str();
      return true;
    }
    os << "; DICRaster renders triangles and quadrilaterals (linear, quadratic, biquadratic, "
          "Lagrange of order <= 2) and the boundary of tetrahedra, hexahedra, wedges and "
          "pyramids (linear and quadratic). SetSkipUnsupportedCells(true) skips the others.";
    this->Error = os.str();
    return false;
  }

  const std::string& LeafName;
  const ConversionOptions& Options;
  ConvertedScene& Out;
  std::string& Error;
  vtkIdType Points = 0;
  SurfaceCells* Result = nullptr;
  VolumeFaces Volumes;
  std::vector<PendingFace> Faces;
  std::vector<vtkIdType> FaceNodes;
  std::unordered_map<FaceKey, int, FaceKeyHash> FaceCount;
};

// ---- Core meshes: one per element type, holding only the points its elements use.

// The points, displacement and shader values of the points `used` (leaf ids), each checked.
bool FillMeshData(vtkDataSet* leaf, const std::vector<vtkIdType>& used, const LeafArrays& arrays,
  const ConversionOptions& options, const std::string& leafName, dicraster::Mesh& mesh,
  std::string& error)
{
  // Gathered array by array, each through its own value type (a virtual GetPoint/GetTuple per
  // point and array cost several times the copy), then checked point by point in the order the
  // messages always had.
  mesh.points = GatherPoints(leaf, used);
  std::vector<double> disp, values, uv;
  if (arrays.Displacement)
    disp = Gather(arrays.Displacement, used, 3);
  for (std::size_t k = 0; k < used.size(); ++k)
  {
    const double* x = mesh.points.data() + 3 * k;
    if (!Finite(x, 3))
    {
      std::ostringstream os;
      os << "point " << used[k] << " of " << leafName << " has a non-finite coordinate (" << x[0]
         << ", " << x[1] << ", " << x[2] << ")";
      error = os.str();
      return false;
    }
    const double* u = arrays.Displacement ? disp.data() + 3 * k : nullptr;
    if (u && !Finite(u, 3))
    {
      std::ostringstream os;
      os << "displacement '" << options.DisplacementArray << "' of point " << used[k] << " of "
         << leafName << " is not finite (" << u[0] << ", " << u[1] << ", " << u[2] << ")";
      error = os.str();
      return false;
    }
  }
  const int channels = arrays.Nodal ? arrays.Nodal->GetNumberOfComponents() : 0;
  if (arrays.Nodal)
    values = Gather(arrays.Nodal, used, channels);
  if (arrays.UV)
    uv = Gather(arrays.UV, used, 2);
  if (arrays.Displacement)
    mesh.displacements.push_back(std::move(disp));
  switch (options.Shading)
  {
    case ShadingKind::Nodal:
      mesh.shader = dicraster::NodalShader{ channels, std::move(values) };
      break;
    case ShadingKind::Texture:
      mesh.shader = dicraster::TextureShader{ std::move(uv), options.Texture, options.Kernel,
        dicraster::KernelEvaluation::Direct };
      break;
    case ShadingKind::Analytic:
      mesh.shader = dicraster::AnalyticShader{ options.Function, options.Domain,
        options.Parameters, std::move(uv) };
      break;
  }
  return true;
}

bool AppendMeshes(vtkDataSet* leaf, int leafIndex, const std::string& leafName,
  const ConversionOptions& options, const LeafArrays& arrays, SurfaceCells& cells,
  ConvertedScene& out, std::string& error)
{
  if (cells.MaxPointId < 0)
    return true; // nothing to render (a vtkImageData's implicit points are not allocated for)
  std::vector<vtkIdType> local(static_cast<std::size_t>(cells.MaxPointId) + 1, -1);
  for (int k = 0; k < 5; ++k)
  {
    Group& g = cells.Groups[k];
    if (g.Cells.empty())
      continue;
    const auto type = static_cast<ElementType>(k);
    dicraster::Mesh mesh;
    mesh.name = leafName + " " + std::string(dicraster::elementName(type));
    mesh.type = type;
    std::vector<vtkIdType> used;
    mesh.connectivity.reserve(g.Nodes.size());
    for (vtkIdType id : g.Nodes)
    {
      if (local[id] < 0)
      {
        local[id] = static_cast<vtkIdType>(used.size());
        used.push_back(id);
      }
      mesh.connectivity.push_back(local[id]);
    }
    for (vtkIdType id : used)
      local[id] = -1;
    if (!FillMeshData(leaf, used, arrays, options, leafName, mesh, error))
      return false;
    out.Scene.meshes.push_back(std::move(mesh));
    out.Origins.push_back(MeshOrigin{ leafIndex, std::move(g.Cells) });
  }
  return true;
}
}

bool AppendLeaf(vtkDataSet* leaf, int leafIndex, const std::string& leafName,
  const ConversionOptions& options, ConvertedScene& out, std::string& error)
{
  if (!leaf)
  {
    error = leafName + " is not a vtkDataSet";
    return false;
  }
  LeafArrays arrays;
  if (!FindArrays(leaf, options, leafName, arrays, error) ||
    !ValidateTopology(leaf, leafName, error))
    return false;
  SurfaceCells cells;
  SurfaceCollector collector(leafName, options, out, error);
  return collector.Collect(leaf, cells) &&
    AppendMeshes(leaf, leafIndex, leafName, options, arrays, cells, out, error);
}

std::shared_ptr<const dicraster::Texture> ToCoreTexture(
  vtkImageData* image, dicraster::TextureKernel kernel)
{
  int dims[3];
  image->GetDimensions(dims);
  if (dims[2] != 1 || dims[0] < 1 || dims[1] < 1)
  {
    std::ostringstream os;
    os << "the texture image is " << dims[0] << " x " << dims[1] << " x " << dims[2]
       << " points; a texture is a 2D image (z dimension 1)";
    throw dicraster::InputError(os.str());
  }
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  if (!scalars && image->GetPointData()->GetNumberOfArrays() > 0)
    scalars = image->GetPointData()->GetArray(0);
  if (!scalars)
    throw dicraster::InputError("the texture image has no point scalars");
  const int channels = scalars->GetNumberOfComponents();
  if (channels != 1 && channels != 3)
  {
    throw dicraster::InputError("the texture image's scalars '" +
      std::string(scalars->GetName() ? scalars->GetName() : "") + "' have " +
      std::to_string(channels) + " components; 1 (grey) or 3 (RGB) expected");
  }
  const vtkIdType n = scalars->GetNumberOfTuples();
  if (n != static_cast<vtkIdType>(dims[0]) * dims[1])
  {
    std::ostringstream os;
    os << "the texture image's scalars '" << (scalars->GetName() ? scalars->GetName() : "")
       << "' have " << n << " tuples, but the image has " << dims[0] << " x " << dims[1]
       << " points";
    throw dicraster::InputError(os.str());
  }
  std::vector<double> texels(static_cast<std::size_t>(n) * channels);
  if (!vtkArrayDispatch::Dispatch::Execute(scalars, CopyValues{}, texels.data()))
    CopyValues{}(scalars, texels.data()); // an array type outside the dispatch list
  dicraster::Texture texture(dims[0], dims[1], channels, std::move(texels));
  // B-splines approximate their control points; prefiltering makes them interpolate the texels,
  // so that every kernel shows the texture's own values at texel centres.
  if (kernel == dicraster::TextureKernel::CubicBSpline ||
    kernel == dicraster::TextureKernel::QuinticBSpline)
    return std::make_shared<const dicraster::Texture>(texture.prefiltered(kernel));
  return std::make_shared<const dicraster::Texture>(std::move(texture));
}
}
