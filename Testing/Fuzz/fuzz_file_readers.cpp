// libFuzzer harness (d): the file readers the command line uses (Python/dicraster/readers.py,
// vtkDICCamera), on hostile files, each result fed through vtkDICRasterFilter.
//
// Byte 0 picks the format, byte 1 the filter settings; the rest is the file, written to a
// temporary file and read as the CLI reads it:
//   0 .vtu    vtkXMLUnstructuredGridReader
//   1 .vtp    vtkXMLPolyDataReader
//   2 .vtk    vtkDataSetReader (legacy; all scalars, vectors, tcoords and fields read)
//   3 .e      vtkExodusIIReader, ApplyDisplacements off, every nodal array on (the CLI then
//             merges the blocks in Python; here the multiblock goes to the filter as it is, whose
//             leaves are what the merge appends)
//   4 .yaml   vtkDICCamera::ReadOpenCVFile, the camera then rendering a fixed plate (sensor
//             clamped to 64 x 48 so that a file's 200000 x 200000 cannot make an execution slow)
// .pvd and .series are parsed in Python (xml.etree, json) and name .vtu/.vtp/.vtk files, which
// are these readers; .vtm names other files and is not fuzzed.
//
// Findings (abort): a sanitizer report, an exception out of a reader or the filter, a hang, or
// the filter's contract broken on what a reader produced (fuzz_vtk.hpp: images after an error,
// wrong sizes, non-finite pixels).
#include "fuzz_vtk.hpp"

#include "vtkAlgorithm.h"
#include "vtkCellArray.h"
#include "vtkCellType.h"
#include "vtkDataSetReader.h"
#include "vtkDoubleArray.h"
#include "vtkExodusIIReader.h"
#include "vtkPoints.h"
#include "vtkUnstructuredGrid.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLUnstructuredGridReader.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

using dicraster::fuzz::finding;
using dicraster::fuzz::FuzzInput;
using dicraster::fuzz::FuzzSource;

constexpr const char* kExtensions[] = {".vtu", ".vtp", ".vtk", ".e", ".yaml"};
constexpr int kFormats = sizeof(kExtensions) / sizeof(kExtensions[0]);

// One temporary file per process and format (libFuzzer's workers are processes).
std::string writeTemporary(const std::uint8_t* data, std::size_t size, int format) {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() /
                 ("dicraster-fuzz-readers-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    const std::string path = (dir / (std::string("input") + kExtensions[format])).string();
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path;
}

// The first point array of 3 components becomes the displacement (as `-d NAME` would name it),
// the first of 1 the nodal array; the settings byte picks the shading.
void configure(vtkDICRasterFilter* filter, vtkDataObject* data, std::uint8_t settings) {
    vtkDataSet* leaf = vtkDataSet::SafeDownCast(data);
    if (auto* blocks = vtkMultiBlockDataSet::SafeDownCast(data)) {
        for (unsigned b = 0; b < blocks->GetNumberOfBlocks() && !leaf; ++b) {
            vtkDataObject* child = blocks->GetBlock(b);
            auto* inner = vtkMultiBlockDataSet::SafeDownCast(child);
            leaf = vtkDataSet::SafeDownCast(
                inner && inner->GetNumberOfBlocks() > 0 ? inner->GetBlock(0) : child);
        }
    }
    filter->SetShading(vtkDICRasterFilter::SHADING_ANALYTIC);
    filter->SetSkipUnsupportedCells(settings & 1u);
    filter->SetSubSampling(1 + ((settings >> 1) & 1u));
    filter->SetOutputTruthArrays(settings & 4u);
    filter->SetNumberOfThreads(1);
    if (!leaf) return;
    vtkPointData* pd = leaf->GetPointData();
    for (int a = 0; a < pd->GetNumberOfArrays(); ++a) {
        vtkDataArray* array = pd->GetArray(a);
        if (!array || !array->GetName()) continue;
        if (array->GetNumberOfComponents() == 3 && (settings & 8u) &&
            !filter->GetDisplacementArrayName())
            filter->SetDisplacementArrayName(array->GetName());
        if (array->GetNumberOfComponents() == 1 && (settings & 16u)) {
            filter->SetShading(vtkDICRasterFilter::SHADING_NODAL);
            filter->SetNodalArrayName(array->GetName());
        }
    }
    if ((settings & 32u) && pd->GetTCoords()) {
        filter->SetShading(vtkDICRasterFilter::SHADING_ANALYTIC);
        filter->SetAnalyticDomain(vtkDICRasterFilter::DOMAIN_TEXTURE);
        filter->SetAnalyticFunction(vtkDICRasterFilter::ANALYTIC_LINEAR);
    }
}

vtkSmartPointer<vtkDICCamera> smallCamera() {
    auto camera = vtkSmartPointer<vtkDICCamera>::New();
    camera->SetImageSize(32, 24);
    camera->SetIntrinsics(20.0, 20.0, 15.5, 11.5, 0.0);
    const double R[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1};
    const double t[3] = {0.0, 0.0, 10.0};
    camera->SetPose(R, t);
    return camera;
}

// A 2 x 2 quad plate at z = 0, what the camera files are tried on.
vtkSmartPointer<vtkUnstructuredGrid> plate() {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    vtkNew<vtkPoints> points;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) points->InsertNextPoint(-3.0 + 3.0 * i, -2.0 + 2.0 * j, 0.0);
    grid->SetPoints(points);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const vtkIdType ids[4] = {3 * j + i, 3 * j + i + 1, 3 * j + i + 4, 3 * j + i + 3};
            grid->InsertNextCell(VTK_QUAD, 4, ids);
        }
    return grid;
}

// Reads `path` as the CLI reads format `format`; null when the reader reports an error.
vtkSmartPointer<vtkDataObject> readMesh(const std::string& path, int format,
                                        std::vector<double>& times) {
    vtkSmartPointer<vtkAlgorithm> reader;
    switch (format) {
        case 0: {
            auto r = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
            r->SetFileName(path.c_str());
            reader = r;
            break;
        }
        case 1: {
            auto r = vtkSmartPointer<vtkXMLPolyDataReader>::New();
            r->SetFileName(path.c_str());
            reader = r;
            break;
        }
        case 2: {
            auto r = vtkSmartPointer<vtkDataSetReader>::New();
            r->SetFileName(path.c_str());
            r->ReadAllScalarsOn();
            r->ReadAllVectorsOn();
            r->ReadAllTCoordsOn();
            r->ReadAllFieldsOn();
            reader = r;
            break;
        }
        default: {
            auto r = vtkSmartPointer<vtkExodusIIReader>::New();
            if (!r->CanReadFile(path.c_str())) return nullptr;
            r->SetFileName(path.c_str());
            r->UpdateInformation();
            r->ApplyDisplacementsOff();
            r->SetAllArrayStatus(vtkExodusIIReader::NODAL, 1);
            reader = r;
            break;
        }
    }
    vtkNew<dicraster::fuzz::ErrorCounter> errors;
    reader->AddObserver(vtkCommand::ErrorEvent, errors);
    reader->UpdateInformation();
    vtkInformation* info = reader->GetOutputInformation(0);
    if (info && info->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS())) {
        const double* t = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
        times.assign(t, t + info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
    }
    reader->Update();
    if (errors->errors > 0) return nullptr;
    return reader->GetOutputDataObject(0);
}

// Open findings V5 and V7 (README.md; inputs in regressions/open/file_readers/): VTK's readers
// themselves crash on crafted files, vtkExodusIIReader reading far outside its coordinate array
// (vtkExodusIIReaderPrivate::AssembleOutputPoints, V5) and vtkUnstructuredGridReader
// dereferencing null (ReadMeshSimple, legacy .vtk, V7). With DICRASTER_FUZZ_SKIP_OPEN (make
// fuzz, the replay test) Exodus and legacy files are not read, so that a run goes on to other
// findings. Delete once the CLI guards these readers.
// Open finding V8: vtkXMLDataParser::ReadCompressionHeader sizes a vector by the block count of a
// compressed XML file's header (4 GB for a crafted one); with DICRASTER_FUZZ_SKIP_OPEN, XML files
// that name a compressor are not read either.
bool skipOpen(int format, const std::uint8_t* data, std::size_t size) {
    static const bool skip = std::getenv("DICRASTER_FUZZ_SKIP_OPEN") != nullptr;
    if (!skip) return false;
    if (format == 3 || format == 2) return true;
    static const std::string compressor = "compressor";
    return (format == 0 || format == 1) &&
           std::search(data, data + size, compressor.begin(), compressor.end()) != data + size;
}

void run(const std::uint8_t* data, std::size_t size) {
    dicraster::fuzz::quietVTK();
    FuzzInput head(data, size < 2 ? size : 2);
    const int format = head.intIn(0, kFormats - 1);
    if (skipOpen(format, data, size)) return;
    const std::uint8_t settings = head.byte();
    const std::size_t skip = size < 2 ? size : 2;
    const std::string path = writeTemporary(data + skip, size - skip, format);

    vtkNew<vtkDICRasterFilter> filter;
    vtkNew<FuzzSource> source;
    std::vector<double> times;
    if (format == 4) {
        auto camera = vtkSmartPointer<vtkDICCamera>::New();
        if (!camera->ReadOpenCVFile(path.c_str())) return;  // refused, with GetLastError()
        int wh[2];
        camera->GetImageSize(wh);
        camera->SetImageSize(std::min(wh[0], 64), std::min(wh[1], 48));
        filter->AddCamera(camera);
        source->Data = plate();
        configure(filter, source->Data, settings);
    } else {
        source->Data = readMesh(path, format, times);
        if (!source->Data) return;
        filter->AddCamera(smallCamera());
        configure(filter, source->Data, settings);
    }
    source->Times = times;
    const bool timed = !times.empty();
    const double time = timed ? times[(settings >> 6) % times.size()] : 0.0;
    dicraster::fuzz::runFilter(filter, source, false, time, timed);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        run(data, size);
    } catch (const std::exception& e) {
        finding(e.what());  // a reader or the filter let an exception out
    }
    return 0;
}
