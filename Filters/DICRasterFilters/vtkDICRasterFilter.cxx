#include "vtkDICRasterFilter.h"
#include "vtkDICCamera.h"
#include "vtkDICCameraInternal.h"
#include "vtkDICCameraRigConversion.h"
#include "vtkDICImageConversion.h"
#include "vtkDICSceneConversion.h"
#include "vtkDICSensorModelConversion.h"

#include "vtkAlgorithm.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataObject.h"
#include "vtkDataSet.h"
#include "vtkExecutive.h"
#include "vtkMath.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkWeakPointer.h"

#include <dicraster/memory.hpp>
#include <dicraster/render.hpp>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkDICRasterFilter);

namespace
{
// What RequestData and EstimateMemory both need from the inputs and settings.
struct Prepared
{
  std::vector<dicraster::Camera> Cameras;
  std::vector<std::string> Names;
  dicraster_vtk::ConvertedScene Scene;
  dicraster::RenderOptions Options;
};
}

struct vtkDICRasterFilter::Internals
{
  std::vector<vtkSmartPointer<vtkDICCamera>> Cameras;
  // Per camera: the geometry of meshes that stay the same from one time step to the next (a
  // fixture beside the deforming specimen) is prepared once and reused (Core's GeometryCache
  // recognises them by content; the scene is converted anew every RequestData).
  std::vector<dicraster::GeometryCache> Geometry;
  // Per camera: its Renderer, kept while the camera and the options are the same values. A
  // distorted camera's Renderer inverts the distortion at every sub-sample to bound each tile in
  // ideal raster space, which for 1600 x 1000 px took 0.45 s at S = 1 and 1.7 s at S = 2 on one
  // thread, and was done anew every update; an undistorted one costs well under a microsecond.
  // A Renderer also keeps its tile buffers, and takes back the memory of the images it rendered
  // when VTK frees them (ToVTKImage), so that the next render does not fault in a fresh image.
  // Shared, because an image handed out may be freed after its Renderer was replaced.
  std::vector<std::shared_ptr<const dicraster::Renderer>> Renderers;

  // Camera c's kept Renderer, built anew when its camera or the options changed. Throws Core's
  // InputError for bad options (and keeps nothing for c).
  const std::shared_ptr<const dicraster::Renderer>& RendererFor(
    std::size_t c, const dicraster::Camera& camera, const dicraster::RenderOptions& options);

  // The texture as Core has it, kept while the image on port 1 is the same object, unmodified
  // (GetMTime), and its texels are those of the same kernel: converting a 1024^2 texture (and
  // checking every texel) took 20 ms of every update, and a kept texture is the same shared_ptr
  // in every scene, which GeometryCache compares by address before comparing texels. The weak
  // pointer cannot mistake a new image at a freed one's address for it.
  vtkWeakPointer<vtkImageData> TextureSource;
  vtkMTimeType TextureSourceTime = 0;
  std::optional<dicraster::TextureKernel> TexturePrefilter;
  std::shared_ptr<const dicraster::Texture> Texture;

  // The kept texture of `image` for `kernel`, converted anew when either changed. Throws Core's
  // InputError (and keeps nothing) when the image is not a usable texture.
  std::shared_ptr<const dicraster::Texture> KeptTexture(
    vtkImageData* image, dicraster::TextureKernel kernel);
  void ReleaseTexture()
  {
    this->Texture.reset();
    this->TextureSource = nullptr;
  }

  // Converts the cameras, settings, mesh and texture. Returns false after reporting the error
  // with vtkErrorMacro; Core's InputError (from the texture) propagates to the caller.
  static bool Prepare(
    vtkDICRasterFilter* self, vtkDataObject* input, vtkImageData* texture, Prepared& out);
  // Core's estimate plus what the geometry caches and the kept renderers hold, for an update
  // that renders camera `activeCamera` (-1: all).
  dicraster::MemoryEstimate Estimate(const Prepared& prepared, int activeCamera) const;
};

namespace
{
// The camera's own name where vtkDICCamera has one (SetName), else "camera<i>". A template so
// that this compiles against a vtkDICCamera with or without GetName().
template <class Camera>
std::string CameraName(Camera* camera, int index)
{
  if constexpr (requires { camera->GetName(); })
  {
    const char* name = camera->GetName();
    if (name && *name)
    {
      return name;
    }
  }
  return "camera" + std::to_string(index);
}

// Block names must tell the images apart: cameras sharing a name (vtkDICCamera's default is
// "camera") get their index appended.
void TellApart(std::vector<std::string>& names)
{
  const std::vector<std::string> given = names;
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    if (std::count(given.begin(), given.end(), given[i]) > 1)
    {
      names[i] = given[i] + std::to_string(i);
    }
  }
}

std::string LeafName(vtkCompositeDataIterator* it)
{
  if (it->HasCurrentMetaData())
  {
    const char* name = it->GetCurrentMetaData()->Get(vtkCompositeDataSet::NAME());
    if (name && *name)
    {
      return "block '" + std::string(name) + "'";
    }
  }
  return "block " + std::to_string(it->GetCurrentFlatIndex());
}

// Adds the steady_clock time since construction to `total` when it goes out of scope, so that a
// section that throws or returns early is still counted.
class ScopedSeconds
{
public:
  explicit ScopedSeconds(double& total)
    : Total(total)
    , Start(std::chrono::steady_clock::now())
  {
  }
  ~ScopedSeconds()
  {
    this->Total +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - this->Start).count();
  }
  ScopedSeconds(const ScopedSeconds&) = delete;
  ScopedSeconds& operator=(const ScopedSeconds&) = delete;

private:
  double& Total;
  std::chrono::steady_clock::time_point Start;
};
}

namespace
{
// The centre of the input's point bounds (the reference configuration); empty without points.
std::optional<dicraster::Vec3> BoundsCentre(vtkDataObject* input)
{
  double bounds[6];
  vtkMath::UninitializeBounds(bounds);
  if (auto* dataSet = vtkDataSet::SafeDownCast(input))
  {
    if (dataSet->GetNumberOfPoints() > 0)
    {
      dataSet->GetBounds(bounds);
    }
  }
  else if (auto* composite = vtkCompositeDataSet::SafeDownCast(input))
  {
    composite->GetBounds(bounds);
  }
  if (!vtkMath::AreBoundsInitialized(bounds))
  {
    return std::nullopt;
  }
  return dicraster::Vec3(0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]),
    0.5 * (bounds[4] + bounds[5]));
}

// Port 1: every camera's rig at the depth of the input's centre, or nothing while a camera is
// invalid (RequestData reports it).
void FillCameraRig(vtkDICRasterFilter* self, vtkDataObject* input, vtkPolyData* rig)
{
  if (!rig)
  {
    return;
  }
  rig->Initialize();
  std::vector<dicraster::Camera> cameras;
  std::vector<std::string> names;
  for (int i = 0; i < self->GetNumberOfCameras(); ++i)
  {
    auto camera = dicraster_vtk::ToCoreCamera(self->GetCamera(i));
    if (!camera)
    {
      return;
    }
    cameras.push_back(std::move(*camera));
    names.push_back(CameraName(self->GetCamera(i), i));
  }
  TellApart(names);
  dicraster_vtk::ToVTKCameraRig(cameras, names, BoundsCentre(input), rig);
}

// DATA_TIME_STEP of output `port`'s data: the input's, else the time requested on that port (so
// that the pipeline does not execute again for the same request).
void StampTime(vtkDataObject* input, vtkInformationVector* outputVector, int port)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(port);
  vtkDataObject* output = outInfo ? outInfo->Get(vtkDataObject::DATA_OBJECT()) : nullptr;
  if (!output)
  {
    return;
  }
  vtkInformation* inData = input->GetInformation();
  const auto time = vtkDataObject::DATA_TIME_STEP();
  if (inData->Has(time))
  {
    output->GetInformation()->Set(time, inData->Get(time));
  }
  else if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    output->GetInformation()->Set(
      time, outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()));
  }
}
}

vtkDICRasterFilter::vtkDICRasterFilter()
  : Internal(new Internals)
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(2); // 0: the images, 1: the camera rig
}

vtkDICRasterFilter::~vtkDICRasterFilter()
{
  this->SetDisplacementArrayName(nullptr);
  this->SetNodalArrayName(nullptr);
  this->SetTextureCoordinatesArrayName(nullptr);
}

void vtkDICRasterFilter::AddCamera(vtkDICCamera* camera)
{
  if (!camera)
  {
    vtkErrorMacro("AddCamera: null camera");
    return;
  }
  this->Internal->Cameras.emplace_back(camera);
  this->Modified();
}

void vtkDICRasterFilter::RemoveAllCameras()
{
  if (!this->Internal->Cameras.empty())
  {
    this->Internal->Cameras.clear();
    this->Modified();
  }
}

int vtkDICRasterFilter::GetNumberOfCameras() const
{
  return static_cast<int>(this->Internal->Cameras.size());
}

vtkDICCamera* vtkDICRasterFilter::GetCamera(int index) const
{
  if (index < 0 || index >= this->GetNumberOfCameras())
  {
    return nullptr;
  }
  return this->Internal->Cameras[static_cast<std::size_t>(index)];
}

vtkMTimeType vtkDICRasterFilter::GetMTime()
{
  vtkMTimeType mtime = this->Superclass::GetMTime();
  for (const auto& camera : this->Internal->Cameras)
  {
    mtime = std::max(mtime, camera->GetMTime());
  }
  return mtime;
}

int vtkDICRasterFilter::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Remove(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE());
  if (port == 0)
  {
    info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkUnstructuredGrid");
    info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
    info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkCompositeDataSet");
    return 1;
  }
  if (port == 1)
  {
    info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
    return 1;
  }
  return 0;
}

int vtkDICRasterFilter::FillOutputPortInformation(int port, vtkInformation* info)
{
  if (port == 1)
  {
    info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkPolyData");
    return 1;
  }
  return this->Superclass::FillOutputPortInformation(port, info);
}

vtkPolyData* vtkDICRasterFilter::GetCameraRigOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(1));
}

int vtkDICRasterFilter::RequestInformation(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The images are of the mesh's time steps; the texture's (port 1) do not matter.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  for (auto* key : { vtkStreamingDemandDrivenPipeline::TIME_STEPS(),
         vtkStreamingDemandDrivenPipeline::TIME_RANGE() })
  {
    if (inInfo && inInfo->Has(key))
    {
      outInfo->CopyEntry(inInfo, key);
    }
    else
    {
      outInfo->Remove(key);
    }
  }
  return 1;
}

int vtkDICRasterFilter::RequestUpdateExtent(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The time asked of the port the request came from (the images or the rig).
  int port = 0;
  if (request && request->Has(vtkExecutive::FROM_OUTPUT_PORT()))
  {
    port = std::clamp(request->Get(vtkExecutive::FROM_OUTPUT_PORT()), 0, 1);
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(port);
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  const auto key = vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP();
  if (outInfo->Has(key))
  {
    inInfo->Set(key, outInfo->Get(key));
  }
  else
  {
    inInfo->Remove(key);
  }
  return 1;
}

bool vtkDICRasterFilter::Internals::Prepare(
  vtkDICRasterFilter* self, vtkDataObject* input, vtkImageData* textureImage, Prepared& out)
{
  const int cameraCount = self->GetNumberOfCameras();
  if (cameraCount == 0)
  {
    vtkErrorWithObjectMacro(self, "No cameras: AddCamera() at least one vtkDICCamera.");
    return false;
  }
  std::vector<dicraster::Camera>& cameras = out.Cameras;
  std::vector<std::string>& names = out.Names;
  for (int i = 0; i < cameraCount; ++i)
  {
    names.push_back(CameraName(self->GetCamera(i), i));
    std::string error;
    auto camera = dicraster_vtk::ToCoreCamera(self->GetCamera(i), &error);
    if (!camera)
    {
      vtkErrorWithObjectMacro(
        self, "Camera " << i << " ('" << names.back() << "') is invalid: " << error);
      return false;
    }
    cameras.push_back(std::move(*camera));
  }
  TellApart(names);

  dicraster_vtk::ConversionOptions conversion;
  conversion.DisplacementArray = self->DisplacementArrayName ? self->DisplacementArrayName : "";
  conversion.Shading = self->Shading == SHADING_NODAL ? dicraster_vtk::ShadingKind::Nodal
    : self->Shading == SHADING_TEXTURE                ? dicraster_vtk::ShadingKind::Texture
                                                      : dicraster_vtk::ShadingKind::Analytic;
  conversion.NodalArray = self->NodalArrayName ? self->NodalArrayName : "";
  conversion.TextureCoordinatesArray =
    self->TextureCoordinatesArrayName ? self->TextureCoordinatesArrayName : "";
  // The properties' enums mirror Core's, value for value: cast, checked here at compile time.
  using dicraster::AnalyticFunction;
  using dicraster::TextureKernel;
  static_assert(static_cast<int>(TextureKernel::Nearest) == NEAREST &&
    static_cast<int>(TextureKernel::Linear) == LINEAR &&
    static_cast<int>(TextureKernel::CatmullRom) == CATMULL_ROM &&
    static_cast<int>(TextureKernel::MitchellNetravali) == MITCHELL_NETRAVALI &&
    static_cast<int>(TextureKernel::CubicBSpline) == CUBIC_BSPLINE &&
    static_cast<int>(TextureKernel::Lanczos3) == LANCZOS3 &&
    static_cast<int>(TextureKernel::QuinticBSpline) == QUINTIC_BSPLINE);
  static_assert(static_cast<int>(AnalyticFunction::Constant) == ANALYTIC_CONSTANT &&
    static_cast<int>(AnalyticFunction::Linear) == ANALYTIC_LINEAR &&
    static_cast<int>(AnalyticFunction::Quadratic) == ANALYTIC_QUADRATIC &&
    static_cast<int>(AnalyticFunction::Sinusoidal) == ANALYTIC_SINUSOIDAL &&
    static_cast<int>(AnalyticFunction::Checkerboard) == ANALYTIC_CHECKERBOARD &&
    static_cast<int>(AnalyticFunction::Lambertian) == ANALYTIC_LAMBERTIAN);
  conversion.Kernel = static_cast<TextureKernel>(self->TextureInterpolation);
  conversion.Function = static_cast<AnalyticFunction>(self->AnalyticFunction);
  conversion.Domain = self->AnalyticDomain == DOMAIN_TEXTURE ? dicraster::AnalyticDomain::Texture
                                                             : dicraster::AnalyticDomain::Parent;
  std::copy_n(self->AnalyticParameters, 6, conversion.Parameters.begin());
  conversion.SkipUnsupportedCells = self->SkipUnsupportedCells;

  dicraster::RenderOptions& options = out.Options;
  options.subsampling = self->SubSampling;
  options.max_geometric_error_px = self->MaximumGeometricError;
  options.background = self->BackgroundValue;
  options.threads = self->NumberOfThreads;
  options.cull_back_faces = self->CullBackFaces;
  options.truth = self->OutputTruthArrays;

  if (self->Shading == SHADING_TEXTURE)
  {
    if (!textureImage)
    {
      vtkErrorWithObjectMacro(self,
        "SHADING_TEXTURE needs a texture vtkImageData on input port 1 "
        "(SetInputConnection(1, ...) or SetInputData(1, image)).");
      return false;
    }
    conversion.Texture = self->Internal->KeptTexture(textureImage, conversion.Kernel);
  }
  else
  {
    self->Internal->ReleaseTexture(); // no scene uses it: its memory is not counted or needed
  }

  dicraster_vtk::ConvertedScene& scene = out.Scene;
  std::string error;
  if (auto* composite = vtkCompositeDataSet::SafeDownCast(input))
  {
    vtkSmartPointer<vtkCompositeDataIterator> it;
    it.TakeReference(composite->NewIterator());
    it->SkipEmptyNodesOn();
    int leaf = 0;
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
    {
      const std::string name = LeafName(it);
      auto* ds = vtkDataSet::SafeDownCast(it->GetCurrentDataObject());
      if (!ds)
      {
        vtkErrorWithObjectMacro(self, "The input's " << name << " is a "
                                                     << it->GetCurrentDataObject()->GetClassName()
                                                     << ", not a mesh.");
        return false;
      }
      if (!dicraster_vtk::AppendLeaf(ds, leaf++, name, conversion, scene, error))
      {
        vtkErrorWithObjectMacro(self, << error);
        return false;
      }
    }
  }
  else if (!dicraster_vtk::AppendLeaf(
             vtkDataSet::SafeDownCast(input), 0, "the input", conversion, scene, error))
  {
    vtkErrorWithObjectMacro(self, << error);
    return false;
  }
  return true;
}

namespace
{
// Doubles compared by their bits: a renderer built for -0.0 is not reused for +0.0 (a background
// of -0.0 shows as -0.0), and a NaN never is.
bool SameBits(const double* a, const double* b, std::size_t n)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i]))
    {
      return false;
    }
  }
  return true;
}

bool SameBits(double a, double b)
{
  return SameBits(&a, &b, 1);
}

// Everything a dicraster::Camera is made of (its distortion's derived terms follow from the
// coefficients). Core has no Camera::operator==.
bool SameCamera(const dicraster::Camera& a, const dicraster::Camera& b)
{
  const dicraster::Intrinsics &p = a.intrinsics(), &q = b.intrinsics();
  const std::vector<double>&d = a.distortion().coefficients(), &e = b.distortion().coefficients();
  return a.width() == b.width() && a.height() == b.height() && SameBits(p.fx, q.fx) &&
    SameBits(p.fy, q.fy) && SameBits(p.cx, q.cx) && SameBits(p.cy, q.cy) &&
    SameBits(p.skew, q.skew) && SameBits(a.pose().R.data(), b.pose().R.data(), 9) &&
    SameBits(a.pose().t.data(), b.pose().t.data(), 3) &&
    a.distortion().model() == b.distortion().model() && d.size() == e.size() &&
    SameBits(d.data(), e.data(), d.size());
}

bool SameOptions(const dicraster::RenderOptions& a, const dicraster::RenderOptions& b)
{
  return a == b && SameBits(a.background, b.background) &&
    SameBits(a.max_geometric_error_px, b.max_geometric_error_px) &&
    SameBits(a.step_tolerance, b.step_tolerance) &&
    SameBits(a.residual_tolerance_px, b.residual_tolerance_px) &&
    SameBits(a.det_tolerance, b.det_tolerance) &&
    SameBits(a.domain_tolerance, b.domain_tolerance);
}
}

const std::shared_ptr<const dicraster::Renderer>& vtkDICRasterFilter::Internals::RendererFor(
  std::size_t c, const dicraster::Camera& camera, const dicraster::RenderOptions& options)
{
  std::shared_ptr<const dicraster::Renderer>& kept = this->Renderers[c];
  if (!kept || !SameCamera(kept->camera(), camera) || !SameOptions(kept->options(), options))
  {
    kept.reset(); // the old one's tile bounds and buffers need not coexist with the new
    kept = std::make_shared<const dicraster::Renderer>(camera, options);
  }
  return kept;
}

std::shared_ptr<const dicraster::Texture> vtkDICRasterFilter::Internals::KeptTexture(
  vtkImageData* image, dicraster::TextureKernel kernel)
{
  // Only the B-splines change the texels (into their prefiltered coefficients); the other kernels
  // sample the same conversion.
  const bool bspline = kernel == dicraster::TextureKernel::CubicBSpline ||
    kernel == dicraster::TextureKernel::QuinticBSpline;
  const std::optional<dicraster::TextureKernel> prefilter =
    bspline ? std::optional(kernel) : std::nullopt;
  const vtkMTimeType time = image->GetMTime();
  if (this->Texture && this->TextureSource.GetPointer() == image &&
    this->TextureSourceTime == time && this->TexturePrefilter == prefilter)
  {
    return this->Texture;
  }
  this->ReleaseTexture(); // before converting: the old texels need not coexist with the new
  this->Texture = dicraster_vtk::ToCoreTexture(image, kernel);
  this->TextureSource = image;
  this->TextureSourceTime = time;
  this->TexturePrefilter = prefilter;
  return this->Texture;
}

dicraster::MemoryEstimate vtkDICRasterFilter::Internals::Estimate(
  const Prepared& prepared, int activeCamera) const
{
  // One update renders the frame for each camera in turn, one job at a time, and keeps every
  // camera's image as a VTK image while the next is rendered and converted: the in-memory
  // estimate of a one-frame scene with one job in flight, and one image more.
  std::vector<dicraster::Camera> held = prepared.Cameras;
  held.push_back(*std::max_element(held.begin(), held.end(), [](const auto& a, const auto& b) {
    return static_cast<double>(a.width()) * a.height() < static_cast<double>(b.width()) * b.height();
  }));
  dicraster::MemoryEstimate m =
    dicraster::estimateMemory(prepared.Scene.Scene, held, prepared.Options, true, 1);
  // The caches keep their meshes through the next update (it reuses or replaces them).
  for (const dicraster::GeometryCache& cache : this->Geometry)
  {
    m.geometry += cache.bytes();
    m.total += cache.bytes();
  }
  // Each camera's kept Renderer keeps its workers' tile buffers from one render to the next, so
  // while one camera renders, the others' buffers are held too: a worker's share is its buffers
  // in every renderer this update renders with or keeps.
  std::size_t renderers = 0;
  for (std::size_t c = 0; c < prepared.Cameras.size(); ++c)
  {
    const bool rendered = activeCamera < 0 || c == static_cast<std::size_t>(activeCamera);
    renderers += rendered || (c < this->Renderers.size() && this->Renderers[c]) ? 1 : 0;
  }
  if (renderers > 1)
  {
    m.total += (renderers - 1) * m.threads * m.per_thread;
    m.per_thread *= renderers;
  }
  return m;
}

vtkTypeInt64 vtkDICRasterFilter::GetAvailableMemory()
{
  const dicraster::AvailableMemory available = dicraster::availableMemory();
  return available.known ? static_cast<vtkTypeInt64>(available.bytes) : -1;
}

bool vtkDICRasterFilter::GetSensorModelEnabled()
{
  return dicraster_vtk::SensorModelEnabled(this);
}

vtkTypeInt64 vtkDICRasterFilter::EstimateMemory()
{
  this->EstimatedGeometryMemory = this->EstimatedFramesMemory = 0;
  this->EstimatedPerThreadMemory = 0;
  this->EstimatedThreads = 0;
  if (this->GetNumberOfInputConnections(0) == 0)
  {
    vtkErrorMacro("EstimateMemory: no input on port 0.");
    return -1;
  }
  // The mesh and texture as RequestData would see them; nothing is rendered.
  for (int port = 0; port < 2; ++port)
  {
    if (this->GetNumberOfInputConnections(port) > 0)
    {
      int algorithmPort = 0;
      this->GetInputAlgorithm(port, 0, algorithmPort)->Update(algorithmPort);
    }
  }
  vtkDataObject* input = this->GetInputDataObject(0, 0);
  if (!input)
  {
    vtkErrorMacro("EstimateMemory: the input has no data.");
    return -1;
  }
  Prepared prepared;
  try
  {
    if (!Internals::Prepare(
          this, input, vtkImageData::SafeDownCast(this->GetInputDataObject(1, 0)), prepared))
    {
      return -1;
    }
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< e.what());
    return -1;
  }
  const dicraster::MemoryEstimate m = this->Internal->Estimate(prepared, this->ActiveCamera);
  this->EstimatedGeometryMemory = static_cast<vtkTypeInt64>(m.geometry);
  this->EstimatedFramesMemory = static_cast<vtkTypeInt64>(m.frames);
  this->EstimatedPerThreadMemory = static_cast<vtkTypeInt64>(m.per_thread);
  this->EstimatedThreads = static_cast<int>(m.threads);
  return static_cast<vtkTypeInt64>(m.total);
}

int vtkDICRasterFilter::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkMultiBlockDataSet* output = vtkMultiBlockDataSet::GetData(outputVector, 0);
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0], 0);
  vtkImageData* textureImage = vtkImageData::GetData(inputVector[1], 0);
  if (!output || !input)
  {
    vtkErrorMacro("Missing input or output.");
    return 0;
  }
  output->Initialize();
  FillCameraRig(this, input, vtkPolyData::GetData(outputVector, 1));
  StampTime(input, outputVector, 1);
  this->LastConversionSeconds = this->LastRenderSeconds = this->LastOutputSeconds = 0.0;

  std::vector<vtkSmartPointer<vtkImageData>> images;
  Prepared prepared;
  try
  {
    {
      const ScopedSeconds timer(this->LastConversionSeconds);
      if (!Internals::Prepare(this, input, textureImage, prepared))
      {
        return 0;
      }
    }
    std::optional<dicraster::SensorModel> sensor;
    std::string sensorError;
    if (!dicraster_vtk::ToCoreSensorModel(this, sensor, sensorError))
    {
      vtkErrorMacro(<< sensorError);
      return 0;
    }
    const int frame = dicraster_vtk::SensorFrame(inputVector[0]->GetInformationObject(0), input);
    const dicraster_vtk::ConvertedScene& scene = prepared.Scene;
    if (scene.SkippedCells > 0)
    {
      vtkWarningMacro("Skipped " << scene.SkippedCells << " unsupported cell(s); the first: "
                                 << scene.FirstSkipped << ".");
    }
    if (scene.Scene.meshes.empty())
    {
      vtkWarningMacro("The input has no cells to render; the images are background only.");
    }
    if (this->MemoryBudget > 0)
    {
      const dicraster::MemoryEstimate m = this->Internal->Estimate(prepared, this->ActiveCamera);
      if (m.total > static_cast<std::size_t>(this->MemoryBudget))
      {
        vtkErrorMacro("Rendering needs about "
          << (m.total >> 20) << " MiB (" << m.total << " bytes: geometry " << m.geometry
          << ", images " << m.frames << ", " << m.threads << " threads x " << m.per_thread
          << "), over the MemoryBudget of " << (this->MemoryBudget >> 20) << " MiB ("
          << this->MemoryBudget << " bytes).");
        return 0;
      }
    }
    // Impossible sizes: refused, with the numbers, before anything is allocated. The
    // images the kept Renderers hold for reuse count as available.
    {
      const dicraster::MemoryEstimate needed =
        this->Internal->Estimate(prepared, this->ActiveCamera);
      dicraster::AvailableMemory available = dicraster::availableMemoryFor(needed.total);
      for (const auto& renderer : this->Internal->Renderers)
      {
        available.bytes += renderer ? renderer->keptBytes() : 0;
      }
      std::size_t largest = 0;
      for (std::size_t c = 1; c < prepared.Cameras.size(); ++c)
      {
        const auto& a = prepared.Cameras[c];
        const auto& b = prepared.Cameras[largest];
        largest = static_cast<double>(a.width()) * a.height() >
            static_cast<double>(b.width()) * b.height() ? c : largest;
      }
      if (!prepared.Cameras.empty())
      {
        const auto& camera = prepared.Cameras[largest];
        dicraster::requireMemory(needed,
          "Rendering camera '" + prepared.Names[largest] + "' (" + std::to_string(camera.width()) +
            " x " + std::to_string(camera.height()) + " px, the largest of " +
            std::to_string(prepared.Cameras.size()) + ")",
          prepared.Options, available);
      }
    }

    const int cameraCount = static_cast<int>(prepared.Cameras.size());
    const std::vector<std::string>& names = prepared.Names;
    if (this->ActiveCamera >= cameraCount)
    {
      vtkErrorMacro("ActiveCamera " << this->ActiveCamera << " is not a camera: the filter has "
                                    << cameraCount << " (0 ... " << cameraCount - 1 << ").");
      return 0;
    }
    this->Internal->Geometry.resize(static_cast<std::size_t>(cameraCount));
    this->Internal->Renderers.resize(static_cast<std::size_t>(cameraCount));
    for (int c = 0; c < cameraCount; ++c)
    {
      if (this->ActiveCamera >= 0 && c != this->ActiveCamera)
      {
        images.emplace_back();
        continue;
      }
      if (this->CheckAbort())
      {
        throw dicraster::Cancelled();
      }
      // Core calls back on this thread only; the cameras share the progress range equally.
      const dicraster::ProgressCallback progress = [this, c, cameraCount](double fraction) {
        this->UpdateProgress((c + fraction) / cameraCount);
        return !this->CheckAbort();
      };
      const auto& camera = prepared.Cameras[static_cast<std::size_t>(c)];
      dicraster::RenderResult result;
      std::shared_ptr<const dicraster::Renderer> renderer;
      {
        const ScopedSeconds timer(this->LastRenderSeconds);
        renderer =
          this->Internal->RendererFor(static_cast<std::size_t>(c), camera, prepared.Options);
        result = renderer->render(
          scene.Scene, 0, progress, this->Internal->Geometry[static_cast<std::size_t>(c)]);
      }
      const ScopedSeconds timer(this->LastOutputSeconds);
      if (sensor)
      {
        dicraster_vtk::ApplySensorModel(*sensor, frame, c, result.image);
      }
      const auto& report = result.report;
      if (report.elements > 0 && report.rasterised == 0)
      {
        vtkWarningMacro("Camera '" << names[static_cast<std::size_t>(c)] << "' sees none of the "
                                   << report.elements << " elements (behind the camera: "
                                   << report.behind_camera << ", back-facing: "
                                   << report.back_facing << ", off the sensor: "
                                   << report.off_sensor << ", degenerate: " << report.degenerate
                                   << ").");
      }
      images.push_back(dicraster_vtk::ToVTKImage(
        std::move(result), scene, camera, this->OutputTruthArrays, renderer));
    }
  }
  catch (const dicraster::Cancelled&)
  {
    vtkWarningMacro("Rendering cancelled; the output is empty.");
    output->Initialize();
    return 0;
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro(<< e.what());
    output->Initialize();
    return 0;
  }

  {
    const ScopedSeconds timer(this->LastOutputSeconds);
    const int cameraCount = static_cast<int>(prepared.Cameras.size());
    const std::vector<std::string>& names = prepared.Names;
    // Filled only now, so that a failure above never leaves a half-filled output.
    output->SetNumberOfBlocks(static_cast<unsigned int>(cameraCount));
    for (int c = 0; c < cameraCount; ++c)
    {
      const auto block = static_cast<unsigned int>(c);
      output->SetBlock(block, images[block]);
      output->GetMetaData(block)->Set(vtkCompositeDataSet::NAME(), names[block].c_str());
    }
  }
  StampTime(input, outputVector, 0);
  this->UpdateProgress(1.0);
  return 1;
}

void vtkDICRasterFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  static const char* const shadings[] = { "SHADING_NODAL", "SHADING_TEXTURE", "SHADING_ANALYTIC" };
  static const char* const kernels[] = { "NEAREST", "LINEAR", "CATMULL_ROM", "MITCHELL_NETRAVALI",
    "CUBIC_BSPLINE", "LANCZOS3", "QUINTIC_BSPLINE" };
  static const char* const functions[] = { "ANALYTIC_CONSTANT", "ANALYTIC_LINEAR",
    "ANALYTIC_QUADRATIC", "ANALYTIC_SINUSOIDAL", "ANALYTIC_CHECKERBOARD", "ANALYTIC_LAMBERTIAN" };
  auto str = [](const char* s) { return s ? s : "(none)"; };

  this->Superclass::PrintSelf(os, indent);
  os << indent << "DisplacementArrayName: " << str(this->DisplacementArrayName) << "\n";
  os << indent << "Shading: " << shadings[this->Shading] << "\n";
  os << indent << "NodalArrayName: " << str(this->NodalArrayName) << "\n";
  os << indent << "TextureCoordinatesArrayName: "
     << (this->TextureCoordinatesArrayName ? this->TextureCoordinatesArrayName
                                           : "(the active TCoords)")
     << "\n";
  os << indent << "TextureInterpolation: " << kernels[this->TextureInterpolation] << "\n";
  os << indent << "AnalyticFunction: " << functions[this->AnalyticFunction] << "\n";
  os << indent << "AnalyticParameters:";
  for (double p : this->AnalyticParameters)
  {
    os << " " << p;
  }
  os << "\n";
  os << indent << "AnalyticDomain: "
     << (this->AnalyticDomain == DOMAIN_TEXTURE ? "DOMAIN_TEXTURE" : "DOMAIN_PARENT") << "\n";
  os << indent << "SubSampling: " << this->SubSampling << "\n";
  os << indent << "MaximumGeometricError: " << this->MaximumGeometricError << "\n";
  os << indent << "BackgroundValue: " << this->BackgroundValue << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "ActiveCamera: " << this->ActiveCamera << "\n";
  os << indent << "OutputTruthArrays: " << (this->OutputTruthArrays ? "On" : "Off") << "\n";
  os << indent << "CullBackFaces: " << (this->CullBackFaces ? "On" : "Off") << "\n";
  os << indent << "SkipUnsupportedCells: " << (this->SkipUnsupportedCells ? "On" : "Off") << "\n";
  os << indent << "MemoryBudget: " << this->MemoryBudget << "\n";
  os << indent << "LastConversionSeconds: " << this->LastConversionSeconds << "\n";
  os << indent << "LastRenderSeconds: " << this->LastRenderSeconds << "\n";
  os << indent << "LastOutputSeconds: " << this->LastOutputSeconds << "\n";
  dicraster_vtk::PrintSensorModel(this, os, indent);
  if (vtkPolyData* rig = this->GetCameraRigOutput())
  {
    os << indent << "CameraRigOutput (port 1): " << rig->GetNumberOfPoints() << " points, "
       << rig->GetNumberOfLines() << " lines\n";
  }
  os << indent << "NumberOfCameras: " << this->GetNumberOfCameras() << "\n";
  for (int i = 0; i < this->GetNumberOfCameras(); ++i)
  {
    os << indent << "Camera " << i << " ('" << CameraName(this->GetCamera(i), i) << "'):\n";
    this->GetCamera(i)->PrintSelf(os, indent.GetNextIndent());
  }
}
