// What the two VTK-side harnesses (fuzz_filter_input.cpp, fuzz_file_readers.cpp) share: VTK's
// messages kept off stderr and counted per object, a source that hands any data object (and
// time steps) to a pipeline, a small camera in front of the plates the harnesses build, and
// vtkDICRasterFilter run on it with its contract checked:
//   - an update that reports an error produces no output (no images, not garbage);
//   - an update without an error produces one vtkImageData per camera, of the camera's size,
//     with an intensity array of one tuple per pixel and finite values (the background is finite
//     and no sensor model is on);
//   - an input the harness knows to be malformed (mustFail) is refused.
#pragma once

#include "fuzz_input.hpp"

#include "vtkCommand.h"
#include "vtkDICCamera.h"
#include "vtkDICRasterFilter.h"
#include "vtkDataArray.h"
#include "vtkDataObjectAlgorithm.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkLogger.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace dicraster::fuzz {

inline bool dumping() {
    static const bool dump = std::getenv("DICRASTER_FUZZ_DUMP") != nullptr;
    return dump;
}

// VTK's error and warning text: swallowed (printing it costs more than most executions), shown
// with DICRASTER_FUZZ_DUMP.
class QuietOutputWindow : public vtkOutputWindow {
public:
    static QuietOutputWindow* New();
    vtkTypeMacro(QuietOutputWindow, vtkOutputWindow);
    void DisplayText(const char* text) override {
        if (dumping() && text) std::fprintf(stderr, "vtk: %s\n", text);
    }
};
inline vtkStandardNewMacro(QuietOutputWindow);

inline void quietVTK() {
    static const bool once = [] {
        vtkNew<QuietOutputWindow> window;
        vtkOutputWindow::SetInstance(window);
        // Warnings without an observer also go to vtkLogger's stderr sink.
        if (!dumping()) vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
        return true;
    }();
    (void)once;
}

// Counts ErrorEvents of the objects it observes and keeps the last message.
class ErrorCounter : public vtkCommand {
public:
    static ErrorCounter* New() { return new ErrorCounter; }
    void Execute(vtkObject*, unsigned long, void* data) override {
        ++errors;
        last = data ? static_cast<const char*>(data) : "";
        if (dumping()) std::fprintf(stderr, "error event: %s\n", last.c_str());
    }
    int errors = 0;
    std::string last;
};

// Hands a prepared data object to a pipeline, advertising TIME_STEPS when given some (any
// values: unsorted, repeated, non-finite, as a hand-edited .pvd can hold).
class FuzzSource : public vtkDataObjectAlgorithm {
public:
    static FuzzSource* New();
    vtkTypeMacro(FuzzSource, vtkDataObjectAlgorithm);
    vtkSmartPointer<vtkDataObject> Data;
    std::vector<double> Times;

protected:
    FuzzSource() { this->SetNumberOfInputPorts(0); }
    int RequestDataObject(vtkInformation*, vtkInformationVector**,
                          vtkInformationVector* out) override {
        if (!this->Data) return 0;
        vtkInformation* info = out->GetInformationObject(0);
        vtkDataObject* current = info->Get(vtkDataObject::DATA_OBJECT());
        if (!current || !current->IsA(this->Data->GetClassName())) {
            vtkSmartPointer<vtkDataObject> made = vtk::TakeSmartPointer(this->Data->NewInstance());
            info->Set(vtkDataObject::DATA_OBJECT(), made);
        }
        return 1;
    }
    int RequestInformation(vtkInformation*, vtkInformationVector**,
                           vtkInformationVector* out) override {
        vtkInformation* info = out->GetInformationObject(0);
        if (!this->Times.empty()) {
            info->Set(vtkStreamingDemandDrivenPipeline::TIME_STEPS(), this->Times.data(),
                      static_cast<int>(this->Times.size()));
            double range[2] = {this->Times.front(), this->Times.back()};
            info->Set(vtkStreamingDemandDrivenPipeline::TIME_RANGE(), range, 2);
        }
        return 1;
    }
    int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* out) override {
        vtkDataObject* output = vtkDataObject::GetData(out);
        if (!output || !this->Data) return 0;
        output->ShallowCopy(this->Data);
        return 1;
    }
};
inline vtkStandardNewMacro(FuzzSource);

// The harness camera: looking down -z at the plane z = 0 from z = 10 (filter_reference.py's), a
// sensor of at most 64 x 48 so that an execution stays fast, optionally distorted or moved.
inline vtkSmartPointer<vtkDICCamera> decodeVTKCamera(FuzzInput& in) {
    auto camera = vtkSmartPointer<vtkDICCamera>::New();
    const int w = in.intIn(1, 64), h = in.intIn(1, 48);
    camera->SetImageSize(w, h);
    const double f = in.chance(90) ? in.uniform(10.0, 60.0) : in.value(-100.0, 100.0);
    camera->SetIntrinsics(f, in.chance(90) ? f : in.value(1.0, 100.0), (w - 1) / 2.0,
                          (h - 1) / 2.0, in.chance(90) ? 0.0 : in.value(-1.0, 1.0));
    const double R[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1};
    double t[3] = {0.0, 0.0, 10.0};
    if (in.chance(20))
        for (double& v : t) v += in.value(-2.0, 2.0);
    camera->SetPose(R, t);
    if (in.chance(15)) {
        double k[5];
        for (double& v : k) v = in.value(-0.1, 0.1);
        camera->SetDistortionCoefficients(k, 5);
    }
    return camera;
}

// Filter settings from the bytes; array names from `names` (those the input may hold) or absent.
inline void decodeFilterSettings(FuzzInput& in, vtkDICRasterFilter* filter,
                                 const std::vector<std::string>& names) {
    const auto name = [&]() -> std::string {
        if (names.empty() || in.chance(10)) return "absent";
        return names[in.intIn(0, static_cast<int>(names.size()) - 1)];
    };
    filter->SetShading(in.intIn(0, 2));
    if (in.flag()) filter->SetDisplacementArrayName(name().c_str());
    filter->SetNodalArrayName(name().c_str());
    if (in.chance(30)) filter->SetTextureCoordinatesArrayName(name().c_str());
    filter->SetTextureInterpolation(in.intIn(0, 7));
    filter->SetAnalyticFunction(in.intIn(0, 7));
    filter->SetAnalyticDomain(in.intIn(0, 1));
    if (in.chance(20))
        filter->SetAnalyticParameters(in.value(-2, 2), in.value(-2, 2), in.value(-2, 2),
                                      in.value(-2, 2), in.value(-2, 2), in.value(-2, 2));
    filter->SetSubSampling(in.intIn(1, 3));
    filter->SetNumberOfThreads(in.intIn(1, 2));
    filter->SetBackgroundValue(in.uniform(-1.0, 1.0));
    filter->SetOutputTruthArrays(in.flag());
    filter->SetCullBackFaces(in.flag());
    filter->SetSkipUnsupportedCells(in.flag());
    if (in.chance(10)) filter->SetMaximumGeometricError(in.value(0.0, 1.0));
}

// Runs the filter on `data` (through a FuzzSource, at time `time` when the source has time
// steps) and checks the contract above. Returns whether the update succeeded.
inline bool runFilter(vtkDICRasterFilter* filter, FuzzSource* source, bool mustFail,
                      double time, bool timed) {
    vtkNew<ErrorCounter> errors;
    const unsigned long tag = filter->AddObserver(vtkCommand::ErrorEvent, errors);
    filter->SetInputConnection(source->GetOutputPort());
    if (timed)
        filter->UpdateTimeStep(time);
    else
        filter->Update();
    filter->RemoveObserver(tag);
    vtkMultiBlockDataSet* output = filter->GetOutput();
    const int blocks = output ? static_cast<int>(output->GetNumberOfBlocks()) : 0;
    if (errors->errors > 0) {
        if (blocks != 0) finding("the filter reported an error and still produced images", blocks);
        return false;
    }
    if (mustFail) finding("malformed input accepted without an error");
    if (blocks != filter->GetNumberOfCameras() && filter->GetActiveCamera() < 0)
        finding("output blocks differ from the cameras", blocks, filter->GetNumberOfCameras());
    for (int b = 0; b < blocks; ++b) {
        auto* image = vtkImageData::SafeDownCast(output->GetBlock(b));
        if (!image) finding("an output block is not a vtkImageData", b);
        int dims[3];
        image->GetDimensions(dims);
        int size[2] = {0, 0};
        filter->GetCamera(filter->GetActiveCamera() >= 0 ? filter->GetActiveCamera() : b)
            ->GetImageSize(size);
        if (dims[0] != size[0] || dims[1] != size[1] || dims[2] != 1)
            finding("image size differs from the camera's", dims[0] * 1e5 + dims[1],
                    size[0] * 1e5 + size[1]);
        vtkDataArray* intensity = image->GetPointData()->GetArray("intensity");
        if (!intensity) finding("no intensity array");
        if (intensity->GetNumberOfTuples() != static_cast<vtkIdType>(dims[0]) * dims[1])
            finding("intensity tuples differ from the pixels", intensity->GetNumberOfTuples());
        const vtkIdType n = intensity->GetNumberOfValues();
        for (vtkIdType k = 0; k < n; ++k)
            if (!std::isfinite(intensity->GetVariantValue(k).ToDouble()))
                finding("non-finite pixel", static_cast<double>(k));
    }
    return true;
}

}  // namespace dicraster::fuzz
