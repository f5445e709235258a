#include "vtkDICRasterFilter.h"
#include "vtkDICCamera.h"
#include "vtkDICCameraInternal.h"

#include "vtkAlgorithm.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkObjectFactory.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkDICRasterFilter);

struct vtkDICRasterFilter::Internals
{
  std::vector<vtkSmartPointer<vtkDICCamera>> Cameras;
};

vtkDICRasterFilter::vtkDICRasterFilter()
  : Internal(new Internals)
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(1);
}

vtkDICRasterFilter::~vtkDICRasterFilter() = default;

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
  if (port != 0)
  {
    return 0;
  }
  info->Remove(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE());
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkUnstructuredGrid");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

int vtkDICRasterFilter::RequestData(
  vtkInformation*, vtkInformationVector** /*inputVector*/, vtkInformationVector* outputVector)
{
  vtkMultiBlockDataSet* output = vtkMultiBlockDataSet::GetData(outputVector, 0);
  if (!output)
  {
    vtkErrorMacro("No output vtkMultiBlockDataSet.");
    return 0;
  }

  // Validate the cameras now so that a bad calibration is reported even by the skeleton.
  for (int i = 0; i < this->GetNumberOfCameras(); ++i)
  {
    std::string error;
    if (!dicraster_vtk::ToCoreCamera(this->GetCamera(i), &error))
    {
      vtkErrorMacro("Camera " << i << " is invalid: " << error);
      return 0;
    }
  }

  // TODO(next issue): convert the input mesh (cells, point coordinates, displacement and texture
  // coordinate arrays, time steps) to a dicraster::Scene, render it with one dicraster::Renderer
  // per camera (RenderOptions: SubSampling, BackgroundValue) and put one vtkImageData per camera
  // into the output. For now the output is an empty multiblock.
  output->Initialize();
  return 1;
}

void vtkDICRasterFilter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SubSampling: " << this->SubSampling << "\n";
  os << indent << "BackgroundValue: " << this->BackgroundValue << "\n";
  os << indent << "NumberOfCameras: " << this->GetNumberOfCameras() << "\n";
  for (int i = 0; i < this->GetNumberOfCameras(); ++i)
  {
    os << indent << "Camera " << i << ":\n";
    this->GetCamera(i)->PrintSelf(os, indent.GetNextIndent());
  }
}
