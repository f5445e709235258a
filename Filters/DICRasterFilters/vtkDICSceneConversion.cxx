#include "vtkDICSceneConversion.h"

#include "vtkArrayDispatch.h"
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

// Calls visit(cell, type, npts, pts) for the cells of `leaf` in order, until it returns false.
// A vtkUnstructuredGrid is read straight from its cell types and its cell array's offsets and
// connectivity: through vtkDataSet's virtual GetCellType and GetCellPoints (vtkCellArray's
// per-call dispatch) a cell cost about 200 ns, which made most of an 86k-element conversion.
struct WalkCellArray
{
  template <class State, class Visit>
  bool operator()(State& state, const unsigned char* types, Visit& visit) const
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
      if (!visit(c, static_cast<int>(types[c]), npts, pts))
        return false;
    }
    return true;
  }
};

template <class Visit>
bool ForEachCell(vtkDataSet* leaf, Visit&& visit)
{
  auto* grid = vtkUnstructuredGrid::SafeDownCast(leaf);
  vtkCellArray* cellArray = grid ? grid->GetCells() : nullptr;
  vtkUnsignedCharArray* types = grid ? grid->GetCellTypesArray() : nullptr;
  if (cellArray && types && types->GetNumberOfValues() == cellArray->GetNumberOfCells() &&
    cellArray->GetNumberOfCells() == leaf->GetNumberOfCells())
  {
    return cellArray->Visit(WalkCellArray{}, types->GetPointer(0), visit);
  }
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
}

bool AppendLeaf(vtkDataSet* leaf, int leafIndex, const std::string& leafName,
  const ConversionOptions& options, ConvertedScene& out, std::string& error)
{
  vtkPointData* pd = leaf->GetPointData();
  vtkDataArray* displacement = nullptr;
  if (!options.DisplacementArray.empty() &&
    !(displacement = RequireArray(
        pd, options.DisplacementArray, "displacement", 3, 3, leafName, error)))
  {
    return false;
  }
  vtkDataArray* nodal = nullptr;
  if (options.Shading == ShadingKind::Nodal)
  {
    if (options.NodalArray.empty())
    {
      error = "nodal shading needs a nodal array: SetNodalArrayName()";
      return false;
    }
    if (!(nodal = RequireArray(pd, options.NodalArray, "nodal", 1, 8, leafName, error)))
    {
      return false;
    }
  }
  vtkDataArray* tcoords = nullptr;
  const bool needUV = options.Shading == ShadingKind::Texture ||
    (options.Shading == ShadingKind::Analytic &&
      options.Domain == dicraster::AnalyticDomain::Texture);
  if (needUV)
  {
    if (!options.TextureCoordinatesArray.empty())
    {
      tcoords = RequireArray(
        pd, options.TextureCoordinatesArray, "texture coordinate", 2, 3, leafName, error);
      if (!tcoords)
        return false;
    }
    else if (!(tcoords = pd->GetTCoords()))
    {
      error = leafName + " has no active texture coordinates; name an array with "
                         "SetTextureCoordinatesArrayName() (point arrays: " +
        ListPointArrays(pd) + ")";
      return false;
    }
    else if (tcoords->GetNumberOfComponents() < 2)
    {
      error = "the texture coordinates of " + leafName + " have " +
        std::to_string(tcoords->GetNumberOfComponents()) + " component(s); 2 expected";
      return false;
    }
  }

  std::array<Group, 5> groups;
  VolumeFaces volumeFaces;
  std::vector<PendingFace> faces;
  std::vector<vtkIdType> faceNodes;
  std::unordered_map<FaceKey, int, FaceKeyHash> faceCount;

  auto unsupported = [&](vtkIdType cell, const std::string& what) {
    std::ostringstream os;
    os << "cell " << cell << " of " << leafName << " is " << what;
    if (options.SkipUnsupportedCells)
    {
      if (out.SkippedCells++ == 0)
        out.FirstSkipped = os.str();
      return true;
    }
    os << "; DICRaster renders triangles and quadrilaterals (linear, quadratic, biquadratic, "
          "Lagrange of order <= 2) and the boundary of tetrahedra, hexahedra, wedges and "
          "pyramids (linear and quadratic). SetSkipUnsupportedCells(true) skips the others.";
    error = os.str();
    return false;
  };

  const vtkIdType points = leaf->GetNumberOfPoints();
  const bool walked = ForEachCell(leaf, [&](vtkIdType c, int type, vtkIdType npts,
                                          const vtkIdType* pts) {
    // VTK takes any ids into a cell array (vtkUnstructuredGrid::SetCells checks none), and every
    // id below indexes the leaf's points and point arrays: one outside them is an error, whether
    // or not the cell would be rendered.
    for (vtkIdType i = 0; i < npts; ++i)
    {
      if (pts[i] < 0 || pts[i] >= points)
      {
        std::ostringstream os;
        os << "cell " << c << " of " << leafName << " uses point id " << pts[i] << ", but "
           << leafName << " has " << points << " points";
        error = os.str();
        return false;
      }
    }
    if (const auto element = SurfaceElement(type, npts))
    {
      Group& g = groups[static_cast<int>(*element)];
      g.Nodes.insert(g.Nodes.end(), pts, pts + npts);
      g.Cells.push_back(c);
      return true;
    }
    if (!IsSupportedVolume(type))
    {
      std::ostringstream os;
      os << "a " << CellTypeName(type) << " (type " << type << ") cell with " << npts
         << " points";
      return unsupported(c, os.str());
    }
    int faceType = VTK_EMPTY_CELL;
    const VolumeTemplate* t = volumeFaces.Get(type, faceType);
    if (!t || t->Points != npts)
    {
      std::ostringstream os;
      os << "a " << CellTypeName(type) << " (type " << type << ") cell with " << npts
         << " points";
      if (!t)
        os << " whose faces include " << CellTypeName(faceType) << " cells";
      else
        os << " (" << t->Points << " expected)";
      return unsupported(c, os.str());
    }
    for (const FaceTemplate& f : t->Faces)
    {
      PendingFace p{ f.Type, c, faceNodes.size(), { -1, -1, -1, -1 } };
      const int corners =
        f.Type == ElementType::Tri3 || f.Type == ElementType::Tri6 ? 3 : 4;
      for (std::size_t i = 0; i < f.Local.size(); ++i)
      {
        faceNodes.push_back(pts[f.Local[i]]);
        if (static_cast<int>(i) < corners)
          p.Key[i] = pts[f.Local[i]];
      }
      std::sort(p.Key.begin(), p.Key.begin() + corners);
      ++faceCount[p.Key];
      faces.push_back(p);
    }
    return true;
  });
  if (!walked)
    return false;
  for (const PendingFace& f : faces)
  {
    if (faceCount[f.Key] != 1)
      continue;
    Group& g = groups[static_cast<int>(f.Type)];
    const auto n = static_cast<std::size_t>(dicraster::nodeCount(f.Type));
    g.Nodes.insert(g.Nodes.end(), faceNodes.begin() + f.Offset, faceNodes.begin() + f.Offset + n);
    g.Cells.push_back(f.Cell);
  }

  // One Core mesh per element type, holding only the points its elements use.
  std::vector<vtkIdType> local(static_cast<std::size_t>(points), -1);
  for (int k = 0; k < 5; ++k)
  {
    Group& g = groups[k];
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
    // Gathered array by array, each through its own value type (a virtual GetPoint/GetTuple per
    // point and array cost several times the copy), then checked point by point in the order
    // the messages always had.
    mesh.points = GatherPoints(leaf, used);
    std::vector<double> disp, values, uv;
    if (displacement)
      disp = Gather(displacement, used, 3);
    for (std::size_t k = 0; k < used.size(); ++k)
    {
      const double* x = mesh.points.data() + 3 * k;
      if (!Finite(x, 3))
      {
        std::ostringstream os;
        os << "point " << used[k] << " of " << leafName << " has a non-finite coordinate ("
           << x[0] << ", " << x[1] << ", " << x[2] << ")";
        error = os.str();
        return false;
      }
      const double* u = displacement ? disp.data() + 3 * k : nullptr;
      if (u && !Finite(u, 3))
      {
        std::ostringstream os;
        os << "displacement '" << options.DisplacementArray << "' of point " << used[k]
           << " of " << leafName << " is not finite (" << u[0] << ", " << u[1] << ", " << u[2]
           << ")";
        error = os.str();
        return false;
      }
    }
    const int channels = nodal ? nodal->GetNumberOfComponents() : 0;
    if (nodal)
      values = Gather(nodal, used, channels);
    if (tcoords)
      uv = Gather(tcoords, used, 2);
    if (displacement)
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
        mesh.shader =
          dicraster::AnalyticShader{ options.Function, options.Domain, options.Parameters,
            std::move(uv) };
        break;
    }
    out.Scene.meshes.push_back(std::move(mesh));
    out.Origins.push_back(MeshOrigin{ leafIndex, std::move(g.Cells) });
  }
  return true;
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
