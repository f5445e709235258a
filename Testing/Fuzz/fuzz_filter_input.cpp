// libFuzzer harness (c): vtkDICRasterFilter on hostile VTK datasets built in memory.
//
// The bytes decode into a vtkUnstructuredGrid, a vtkPolyData or a vtkMultiBlockDataSet of up to
// four leaves (grids, polydata, a vtkImageData, a vtkTable that is no mesh, empty blocks, one
// level of nesting), each with
//   - points: a jittered plate in front of the camera or random ones, float or double, sometimes
//     reshaped to 2 components, sometimes with NaN/Inf/huge coordinates;
//   - cells of any VTK type (supported surface and volume cells, unsupported ones, unknown type
//     bytes) with the usual or a wrong size, 32- or 64-bit cell arrays, ids that are mostly valid
//     and sometimes negative, one past the end, 2^31, 2^40, INT64_MAX or INT64_MIN, and offsets
//     that are sometimes decreasing, beyond the connectivity, not starting at 0, or missing; a
//     grid's cell types array sometimes shorter or longer than its cells;
//   - point arrays (displacement, nodal values, texture coordinates, as TCoords or by name) of
//     any numeric type, 0-9 components and one tuple per point or a few more or fewer;
// plus a texture vtkImageData (1-4 components, matching tuples or not, z = 1 or 2), time steps,
// 1-2 cameras of at most 64 x 48 pixels and the filter's settings; then one or two updates (the
// second after an in-place change, which exercises what the filter keeps between updates).
//
// Findings (abort): a sanitizer report, an exception escaping the filter, a hang, or a broken
// contract (fuzz_vtk.hpp): images after an error, images of the wrong size or with non-finite
// pixels, or a malformed input (as the harness's own reference check below decides: ids, offsets,
// cell types count, cell sizes of fixed-size types, point array lengths) rendered without error.
#include "fuzz_vtk.hpp"

#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkCharArray.h"
#include "vtkCompositeDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkIntArray.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkTable.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <limits>

namespace {

using dicraster::fuzz::decodeFilterSettings;
using dicraster::fuzz::decodeVTKCamera;
using dicraster::fuzz::finding;
using dicraster::fuzz::FuzzInput;
using dicraster::fuzz::FuzzSource;

// Cell types with their usual node counts; the first ones are what DICRaster renders.
struct TypeSize {
    int type;
    int points;
};
constexpr TypeSize kTypes[] = {
    {VTK_TRIANGLE, 3}, {VTK_QUAD, 4}, {VTK_QUADRATIC_TRIANGLE, 6}, {VTK_QUADRATIC_QUAD, 8},
    {VTK_BIQUADRATIC_QUAD, 9}, {VTK_LAGRANGE_TRIANGLE, 6}, {VTK_LAGRANGE_QUADRILATERAL, 9},
    {VTK_TETRA, 4}, {VTK_HEXAHEDRON, 8}, {VTK_WEDGE, 6}, {VTK_PYRAMID, 5},
    {VTK_QUADRATIC_TETRA, 10}, {VTK_QUADRATIC_HEXAHEDRON, 20}, {VTK_TRIQUADRATIC_HEXAHEDRON, 27},
    {VTK_QUADRATIC_WEDGE, 15}, {VTK_QUADRATIC_PYRAMID, 13}, {VTK_BIQUADRATIC_QUADRATIC_WEDGE, 18},
    {VTK_BIQUADRATIC_QUADRATIC_HEXAHEDRON, 24}, {VTK_POLYGON, 5}, {VTK_LINE, 2}, {VTK_VERTEX, 1},
    {VTK_PIXEL, 4}, {VTK_VOXEL, 8}, {VTK_TRIANGLE_STRIP, 5}, {VTK_QUADRATIC_EDGE, 3},
    {VTK_BIQUADRATIC_TRIANGLE, 7}, {VTK_PENTAGONAL_PRISM, 10},
    {VTK_EMPTY_CELL, 0}};
constexpr int kSupported = 7;  // the first kSupported are surface cells the filter renders
constexpr int kTypeCount = sizeof(kTypes) / sizeof(kTypes[0]);

// The fixed node count of a type for the harness's reference check (0: variable or unknown).
int fixedSize(int type) {
    switch (type) {
        case VTK_LAGRANGE_TRIANGLE: case VTK_LAGRANGE_QUADRILATERAL: case VTK_POLYGON:
        case VTK_TRIANGLE_STRIP: case VTK_EMPTY_CELL:
            return 0;
        default:
            for (const TypeSize& t : kTypes)
                if (t.type == type) return t.points;
            return 0;
    }
}

// Ids a converter bug or a crafted file can hold.
vtkIdType badId(FuzzInput& in, vtkIdType points) {
    static constexpr vtkIdType kBad[] = {-1, -2, std::numeric_limits<std::int32_t>::min(),
                                         std::numeric_limits<std::int32_t>::max(),
                                         vtkIdType{1} << 40,
                                         std::numeric_limits<vtkIdType>::max(),
                                         std::numeric_limits<vtkIdType>::min()};
    const int k = in.intIn(0, 8);
    if (k == 7) return points;
    if (k == 8) return points + in.intIn(1, 100);
    return kBad[k];
}

// A leaf's cells as raw arrays, before VTK sees them, and whether they are well formed.
struct RawCells {
    std::vector<vtkIdType> offsets{0};
    std::vector<vtkIdType> ids;
    std::vector<int> types;
    bool malformed = false;
};

RawCells decodeCells(FuzzInput& in, vtkIdType points, bool polydata, int columns) {
    RawCells c;
    const int cells = in.intIn(0, 12);
    for (int k = 0; k < cells; ++k) {
        const TypeSize& t = in.chance(70) ? kTypes[in.intIn(0, kSupported - 1)]
                                          : kTypes[in.intIn(0, kTypeCount - 1)];
        int type = in.chance(3) ? in.intIn(0, 255) : t.type;
        // Not VTK_POLYHEDRON: vtkUnstructuredGrid::SetCells itself walks such cells (their face
        // streams) with the offsets given, before the filter could check them.
        if (type == VTK_POLYHEDRON) type = VTK_POLYGON;
        int n = in.chance(8) ? in.intIn(0, 30) : t.points;
        if (polydata) n = std::max(n, 1);
        const int base = in.intIn(0, std::max(0, static_cast<int>(points) - 1));
        for (int i = 0; i < n; ++i) {
            // Mostly a patch of the plate (neighbouring ids), sometimes any id, rarely a bad one.
            vtkIdType id = points > 0 ? (base + (i % 3) + (i / 3) * columns) % points : 0;
            if (in.chance(15)) id = points > 0 ? in.intIn(0, static_cast<int>(points) - 1) : 0;
            if (in.chance(3) || points == 0) id = badId(in, points);
            c.ids.push_back(id);
        }
        c.offsets.push_back(static_cast<vtkIdType>(c.ids.size()));
        c.types.push_back(type);
    }
    // Offsets damage.
    if (in.chance(6) && c.offsets.size() > 1) {
        const std::size_t k = in.intIn(0, static_cast<int>(c.offsets.size()) - 1);
        switch (in.intIn(0, 4)) {
            case 0: c.offsets[k] += in.intIn(1, 40); break;
            case 1: c.offsets[k] -= in.intIn(1, 40); break;
            case 2: c.offsets.back() += 1; break;
            case 3: c.offsets.erase(c.offsets.begin()); break;
            default: c.offsets.clear(); break;
        }
    }
    if (in.chance(4) && !c.ids.empty()) c.ids.pop_back();
    // The harness's own reference check of what must be refused (types apart: see below).
    const std::size_t m = c.offsets.size();
    if (m == 0 || c.offsets[0] != 0) c.malformed = true;
    for (std::size_t k = 0; !c.malformed && k + 1 < m; ++k) {
        const vtkIdType b = c.offsets[k], e = c.offsets[k + 1];
        if (e < b || e > static_cast<vtkIdType>(c.ids.size())) {
            c.malformed = true;
            break;
        }
        for (vtkIdType i = b; i < e; ++i)
            if (c.ids[i] < 0 || c.ids[i] >= points) c.malformed = true;
        const int size = polydata ? 0 : fixedSize(c.types[k]);
        if (size != 0 && e - b != size) c.malformed = true;
    }
    return c;
}

vtkSmartPointer<vtkCellArray> makeCellArray(FuzzInput& in, const RawCells& c) {
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    if (in.flag()) {
        vtkNew<vtkTypeInt64Array> offsets, ids;
        for (vtkIdType v : c.offsets) offsets->InsertNextValue(v);
        for (vtkIdType v : c.ids) ids->InsertNextValue(v);
        cells->SetData(offsets, ids);
    } else {  // 32-bit storage: the values wrap as a file's 32-bit arrays would hold them
        vtkNew<vtkTypeInt32Array> offsets, ids;
        for (vtkIdType v : c.offsets) offsets->InsertNextValue(static_cast<std::int32_t>(v));
        for (vtkIdType v : c.ids) ids->InsertNextValue(static_cast<std::int32_t>(v));
        cells->SetData(offsets, ids);
    }
    return cells;
}

// 32-bit storage changes the values; the reference check is redone on what VTK holds (read in
// its own integer type: through doubles, INT64_MAX would not convert back).
bool storedMalformed(vtkCellArray* cells, vtkIdType points, const std::vector<int>* types) {
    const auto value = [cells](bool offsets, vtkIdType i) -> vtkIdType {
        if (cells->IsStorage64Bit())
            return offsets ? cells->GetOffsetsArray64()->GetValue(i)
                           : cells->GetConnectivityArray64()->GetValue(i);
        return offsets ? cells->GetOffsetsArray32()->GetValue(i)
                       : cells->GetConnectivityArray32()->GetValue(i);
    };
    const vtkIdType m = cells->GetNumberOfOffsets();
    if (m < 1 || value(true, 0) != 0) return true;
    const vtkIdType ids = cells->GetNumberOfConnectivityIds();
    for (vtkIdType k = 0; k + 1 < m; ++k) {
        const vtkIdType b = value(true, k), e = value(true, k + 1);
        if (e < b || e > ids) return true;
        for (vtkIdType i = b; i < e; ++i) {
            const vtkIdType id = value(false, i);
            if (id < 0 || id >= points) return true;
        }
        if (types && k < static_cast<vtkIdType>(types->size())) {
            const int size = fixedSize((*types)[k]);
            if (size != 0 && e - b != size) return true;
        }
    }
    return false;
}

vtkSmartPointer<vtkDataArray> newArray(FuzzInput& in) {
    switch (in.intIn(0, 5)) {
        case 0: return vtkSmartPointer<vtkFloatArray>::New();
        case 1: return vtkSmartPointer<vtkIntArray>::New();
        case 2: return vtkSmartPointer<vtkUnsignedCharArray>::New();
        case 3: return vtkSmartPointer<vtkCharArray>::New();
        default: return vtkSmartPointer<vtkDoubleArray>::New();
    }
}

struct Leaf {
    vtkSmartPointer<vtkDataObject> data;
    bool malformed = false;  // must be refused whatever the settings (ids, offsets, types)
    bool reshaped = false;   // points of 2 or 4 components: refused too
};

vtkSmartPointer<vtkPoints> decodePoints(FuzzInput& in, vtkIdType& count, int& columns,
                                        bool& reshaped) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    if (in.flag()) points->SetDataTypeToDouble();
    columns = in.intIn(1, 6);
    const int rows = in.intIn(0, 6);
    const bool plate = in.chance(80);
    count = plate ? static_cast<vtkIdType>(columns) * rows : in.intIn(0, 40);
    for (vtkIdType k = 0; k < count; ++k) {
        double x[3];
        if (plate) {
            const double u = columns > 1 ? double(k % columns) / (columns - 1) : 0.5;
            const double v = rows > 1 ? double(k / columns) / (rows - 1) : 0.5;
            x[0] = -3.0 + 6.0 * u + in.value(-0.1, 0.1);
            x[1] = -2.0 + 4.0 * v + in.value(-0.1, 0.1);
            x[2] = in.value(-0.3, 0.3);
        } else {
            for (double& c : x) c = in.value(-3.0, 3.0);
        }
        points->InsertNextPoint(x);
    }
    if (in.chance(3)) {  // reshaped after the fact (vtkPoints::SetData would refuse it)
        // Not to 4 or more components: VTK's own vtkPoints::ComputeBounds (any GetBounds, before
        // the filter sees the input) then writes past its 6 bounds into the vtkPoints object
        // (README.md, VTK finding V2).
        (void)in.flag();
        points->GetData()->SetNumberOfComponents(2);
        count = points->GetNumberOfPoints();
        reshaped = true;
    }
    return points;
}

// Point arrays (sometimes of another length than the points); returns their names.
std::vector<std::string> decodeArrays(FuzzInput& in, vtkDataSet* leaf, vtkIdType points) {
    static const char* kNames[] = {"u", "val", "uv", "disp", "T"};
    std::vector<std::string> names;
    const int arrays = in.intIn(0, 4);
    for (int a = 0; a < arrays; ++a) {
        auto array = newArray(in);
        const char* name = kNames[in.intIn(0, 4)];
        array->SetName(name);
        const int components = in.chance(70) ? in.intIn(1, 3) : in.intIn(0, 9);
        array->SetNumberOfComponents(std::max(components, 1));  // VTK clamps to >= 1
        vtkIdType tuples = points;
        if (in.chance(10)) tuples = std::max<vtkIdType>(0, points + in.intIn(-3, 3));
        array->SetNumberOfTuples(tuples);
        for (vtkIdType k = 0; k < array->GetNumberOfValues(); ++k)
            array->SetComponent(k / array->GetNumberOfComponents(),
                                static_cast<int>(k % array->GetNumberOfComponents()),
                                in.value(-0.2, 1.0));
        if (in.chance(25))
            leaf->GetPointData()->SetTCoords(array);
        else
            leaf->GetPointData()->AddArray(array);
        names.push_back(name);
    }
    return names;
}

Leaf decodeMeshLeaf(FuzzInput& in, bool polydata, std::vector<std::string>& names) {
    Leaf leaf;
    vtkIdType count = 0;
    int columns = 1;
    auto points = decodePoints(in, count, columns, leaf.reshaped);
    RawCells raw = decodeCells(in, count, polydata, columns);
    if (polydata) {
        auto poly = vtkSmartPointer<vtkPolyData>::New();
        poly->SetPoints(points);
        // The cells go to polys, or are split over verts/lines/polys/strips.
        auto cells = makeCellArray(in, raw);
        leaf.malformed = storedMalformed(cells, count, nullptr);
        const int slot = std::min(in.intIn(0, 5), 3);  // lines, strips, verts, polys
        switch (slot) {
            case 0: poly->SetLines(cells); break;
            case 1: poly->SetStrips(cells); break;
            case 2: poly->SetVerts(cells); break;
            default: poly->SetPolys(cells); break;
        }
        if (in.chance(20)) {  // a second array of good triangles over the same points
            RawCells more = decodeCells(in, count, true, columns);
            auto extra = makeCellArray(in, more);
            const bool extra_bad = storedMalformed(extra, count, nullptr);
            const int extra_slot = in.flag() ? 3 : 0;
            if (extra_slot == 3) poly->SetPolys(extra);
            else poly->SetLines(extra);
            // In the first array's slot the second replaces it: only what the leaf holds counts.
            leaf.malformed = (extra_slot != slot && leaf.malformed) || extra_bad;
        }
        leaf.data = poly;
    } else {
        auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
        grid->SetPoints(points);
        auto cells = makeCellArray(in, raw);
        vtkNew<vtkUnsignedCharArray> types;
        std::vector<int> typeValues = raw.types;
        if (in.chance(5)) {
            if (in.flag() && !typeValues.empty()) typeValues.pop_back();
            else typeValues.push_back(VTK_QUAD);
        }
        for (int t : typeValues) types->InsertNextValue(static_cast<unsigned char>(t));
        std::vector<int> stored(typeValues.begin(), typeValues.end());
        for (int& t : stored) t = static_cast<unsigned char>(t);
        leaf.malformed = storedMalformed(cells, count, &stored);
        const vtkIdType cellCount = cells->GetNumberOfCells();
        if (cellCount > 0 || !typeValues.empty())
            if (static_cast<vtkIdType>(typeValues.size()) != cellCount) leaf.malformed = true;
        if (cellCount < 0) leaf.malformed = true;  // no offsets at all
        grid->SetCells(types, cells);
        leaf.data = grid;
    }
    auto* dataset = vtkDataSet::SafeDownCast(leaf.data);
    for (const std::string& n : decodeArrays(in, dataset, dataset->GetNumberOfPoints()))
        names.push_back(n);
    return leaf;
}

Leaf decodeLeaf(FuzzInput& in, std::vector<std::string>& names) {
    switch (in.intIn(0, 9)) {
        case 0: {  // a dataset that computes its cells (pixels: unsupported, or skipped)
            Leaf leaf;
            auto image = vtkSmartPointer<vtkImageData>::New();
            image->SetDimensions(in.intIn(0, 5), in.intIn(0, 5), in.intIn(1, 2));
            image->SetOrigin(-2, -2, 0);
            leaf.data = image;
            decodeArrays(in, image, image->GetNumberOfPoints());
            return leaf;
        }
        case 1: return {vtkSmartPointer<vtkTable>::New(), false, false};  // no mesh: an error
        case 2: case 3: case 4: return decodeMeshLeaf(in, true, names);
        default: return decodeMeshLeaf(in, false, names);
    }
}

vtkSmartPointer<vtkImageData> decodeTexture(FuzzInput& in) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    const int w = in.intIn(1, 16), h = in.intIn(1, 16);
    image->SetDimensions(w, h, in.chance(5) ? 2 : 1);
    if (in.chance(5)) return image;  // no scalars
    auto scalars = newArray(in);
    scalars->SetName("texels");
    scalars->SetNumberOfComponents(in.chance(80) ? 1 : in.intIn(1, 4));
    vtkIdType tuples = image->GetNumberOfPoints();
    if (in.chance(5)) tuples = std::max<vtkIdType>(0, tuples + in.intIn(-5, 5));
    scalars->SetNumberOfTuples(tuples);
    for (vtkIdType k = 0; k < scalars->GetNumberOfValues(); ++k)
        scalars->SetComponent(k / scalars->GetNumberOfComponents(),
                              static_cast<int>(k % scalars->GetNumberOfComponents()),
                              in.value(0.0, 100.0));
    image->GetPointData()->SetScalars(scalars);
    return image;
}

// Whether, given the settings, `leaf` must be refused: malformed cells or points always; a
// displacement or nodal array the settings read, of an accepted component count, with another
// number of tuples than the leaf has points.
bool mustRefuse(const Leaf& leaf, vtkDICRasterFilter* filter) {
    if (leaf.malformed || leaf.reshaped) return true;
    auto* ds = vtkDataSet::SafeDownCast(leaf.data);
    if (!ds) return false;
    const auto wrongLength = [&](const char* name, int lo, int hi) {
        vtkDataArray* a = name ? ds->GetPointData()->GetArray(name) : nullptr;
        return a && a->GetNumberOfComponents() >= lo && a->GetNumberOfComponents() <= hi &&
               a->GetNumberOfTuples() != ds->GetNumberOfPoints();
    };
    return wrongLength(filter->GetDisplacementArrayName(), 3, 3) ||
           (filter->GetShading() == vtkDICRasterFilter::SHADING_NODAL &&
            wrongLength(filter->GetNodalArrayName(), 1, 8));
}

// DICRASTER_FUZZ_DUMP=1: the decoded input, to turn a finding into a precise report.
void dump(const std::vector<Leaf>& leaves, vtkDICRasterFilter* filter, bool mustFail, bool timed,
          double time, const std::vector<double>& times) {
    if (!dicraster::fuzz::dumping()) return;
    for (const Leaf& leaf : leaves) {
        std::fprintf(stderr, "leaf %s malformed %d reshaped %d", leaf.data->GetClassName(),
                     leaf.malformed, leaf.reshaped);
        if (auto* ds = vtkDataSet::SafeDownCast(leaf.data)) {
            std::fprintf(stderr, " points %lld cells %lld arrays", (long long)ds->GetNumberOfPoints(),
                         (long long)ds->GetNumberOfCells());
            for (int a = 0; a < ds->GetPointData()->GetNumberOfArrays(); ++a) {
                vtkDataArray* array = ds->GetPointData()->GetArray(a);
                if (array)
                    std::fprintf(stderr, " %s(%s %d x %lld)", array->GetName(), array->GetClassName(),
                                 array->GetNumberOfComponents(), (long long)array->GetNumberOfTuples());
            }
        }
        std::fprintf(stderr, "\n");
    }
    std::fprintf(stderr, "shading %d displacement '%s' nodal '%s' mustFail %d timed %d time %.17g steps",
                 filter->GetShading(), filter->GetDisplacementArrayName() ? filter->GetDisplacementArrayName() : "",
                 filter->GetNodalArrayName() ? filter->GetNodalArrayName() : "", mustFail, timed, time);
    for (double t : times) std::fprintf(stderr, " %.17g", t);
    std::fprintf(stderr, "\n");
}

void run(FuzzInput& in) {
    dicraster::fuzz::quietVTK();
    std::vector<std::string> names;
    std::vector<Leaf> leaves;
    vtkSmartPointer<vtkDataObject> input;
    const int kind = in.intIn(0, 3);
    if (kind < 2) {
        leaves.push_back(decodeMeshLeaf(in, kind == 1, names));
        input = leaves.back().data;
    } else {
        auto blocks = vtkSmartPointer<vtkMultiBlockDataSet>::New();
        const int n = in.intIn(0, 4);
        for (int b = 0; b < n; ++b) {
            if (in.chance(10)) {  // an empty block, skipped by the traversal
                blocks->SetBlock(b, nullptr);
                continue;
            }
            Leaf leaf = decodeLeaf(in, names);
            if (in.chance(15)) {  // nested one level
                vtkNew<vtkMultiBlockDataSet> inner;
                inner->SetBlock(0, leaf.data);
                blocks->SetBlock(b, inner);
            } else {
                blocks->SetBlock(b, leaf.data);
            }
            if (in.flag()) blocks->GetMetaData(b)->Set(vtkCompositeDataSet::NAME(), "leaf");
            leaves.push_back(std::move(leaf));
        }
        input = blocks;
    }

    vtkNew<vtkDICRasterFilter> filter;
    const int cameras = in.chance(20) ? 2 : 1;
    for (int c = 0; c < cameras; ++c) filter->AddCamera(decodeVTKCamera(in));
    decodeFilterSettings(in, filter, names);
    if (in.chance(60)) filter->SetInputData(1, decodeTexture(in));

    vtkNew<FuzzSource> source;
    source->Data = input;
    const bool timed = in.chance(20);
    if (timed)
        for (int k = in.intIn(0, 4); k > 0; --k) source->Times.push_back(in.value(-1.0, 5.0));
    const double time = timed ? in.value(-1.0, 5.0) : 0.0;

    bool mustFail = false;
    for (const Leaf& leaf : leaves) mustFail = mustFail || mustRefuse(leaf, filter);
    dump(leaves, filter, mustFail, timed, time, source->Times);
    dicraster::fuzz::runFilter(filter, source, mustFail, time, timed);

    // A second update after an in-place change: points moved, or the first grid's first id
    // replaced (which VTK's Modified() is the only sign of).
    if (in.chance(25)) {
        for (Leaf& leaf : leaves) {
            auto* grid = vtkUnstructuredGrid::SafeDownCast(leaf.data);
            if (!grid || !grid->GetCells() || grid->GetCells()->GetNumberOfConnectivityIds() == 0)
                continue;
            vtkCellArray* cells = grid->GetCells();
            const vtkIdType points = grid->GetNumberOfPoints();
            const vtkIdType id = in.flag() ? badId(in, points) : in.intIn(0, std::max<int>(0, points - 1));
            if (cells->IsStorage64Bit())
                cells->GetConnectivityArray64()->SetValue(0, id);
            else
                cells->GetConnectivityArray32()->SetValue(0, static_cast<std::int32_t>(id));
            std::vector<int> types;
            for (vtkIdType k = 0; k < grid->GetCellTypesArray()->GetNumberOfValues(); ++k)
                types.push_back(grid->GetCellTypesArray()->GetValue(k));
            leaf.malformed = storedMalformed(grid->GetCells(), points, &types) ||
                             static_cast<vtkIdType>(types.size()) != grid->GetCells()->GetNumberOfCells();
            grid->Modified();
            break;
        }
        input->Modified();
        source->Modified();
        mustFail = false;
        for (const Leaf& leaf : leaves) mustFail = mustFail || mustRefuse(leaf, filter);
        dicraster::fuzz::runFilter(filter, source, mustFail, time, timed);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FuzzInput in(data, size);
    try {
        run(in);
    } catch (const std::exception& e) {
        finding(e.what());  // the filter reports its refusals through vtkErrorMacro, never throws
    }
    return 0;
}
