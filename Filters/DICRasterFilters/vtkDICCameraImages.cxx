#include "vtkDICCameraImages.h"

#include "vtkBoundingBox.h"
#include "vtkCompositeDataSet.h"
#include "vtkDICCamera.h"
#include "vtkDataSet.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"

#include <algorithm>
#include <cmath>

vtkStandardNewMacro(vtkDICCameraImages);

namespace
{
const char* RigName(int rig)
{
  switch (rig)
  {
    case vtkDICCameraImages::RIG_SINGLE:
      return "SINGLE";
    case vtkDICCameraImages::RIG_STEREO:
      return "STEREO";
    default:
      return "CALIBRATION_FILES";
  }
}

const char* PoseName(int pose)
{
  switch (pose)
  {
    case vtkDICCameraImages::POSE_FRAME_BOUNDS:
      return "FRAME_BOUNDS";
    case vtkDICCameraImages::POSE_LOOK_AT:
      return "LOOK_AT";
    default:
      return "VIEW_CAMERA";
  }
}
}

vtkDICCameraImages::vtkDICCameraImages()
{
  this->Cameras[0]->SetName("camera0");
  this->Cameras[1]->SetName("camera1");
}

vtkDICCameraImages::~vtkDICCameraImages() = default;

void vtkDICCameraImages::SetDistortion(double k1, double k2, double p1, double p2, double k3)
{
  const double d[5] = { k1, k2, p1, p2, k3 };
  if (!std::equal(d, d + 5, this->Distortion))
  {
    std::copy(d, d + 5, this->Distortion);
    this->Modified();
  }
}

void vtkDICCameraImages::SetCalibrationFile0(const char* path)
{
  const std::string value = path ? path : "";
  if (value != this->CalibrationFile[0])
  {
    this->CalibrationFile[0] = value;
    this->Modified();
  }
}

void vtkDICCameraImages::SetCalibrationFile1(const char* path)
{
  const std::string value = path ? path : "";
  if (value != this->CalibrationFile[1])
  {
    this->CalibrationFile[1] = value;
    this->Modified();
  }
}

namespace
{
const char* SelectedArray(const char* name)
{
  return (!name || !*name || std::string(name) == "None") ? nullptr : name;
}
}

void vtkDICCameraImages::SetDisplacementArraySelection(const char* name)
{
  this->SetDisplacementArrayName(SelectedArray(name));
}

void vtkDICCameraImages::SetNodalArraySelection(const char* name)
{
  this->SetNodalArrayName(SelectedArray(name));
}

void vtkDICCameraImages::SetTextureCoordinatesArraySelection(const char* name)
{
  this->SetTextureCoordinatesArrayName(SelectedArray(name));
}

vtkDICCamera* vtkDICCameraImages::GetRigCamera(int index)
{
  return (index >= 0 && index < this->NumberOfRigCameras) ? this->Cameras[index].Get() : nullptr;
}

bool vtkDICCameraImages::SetLens(vtkDICCamera* camera, double fy)
{
  const int w = this->ImageSize[0];
  const int h = this->ImageSize[1];
  const double cx = this->UsePrincipalPoint ? this->PrincipalPoint[0] : 0.5 * (w - 1);
  const double cy = this->UsePrincipalPoint ? this->PrincipalPoint[1] : 0.5 * (h - 1);
  camera->SetImageSize(w, h);
  camera->SetIntrinsics(fy, fy, cx, cy, this->Skew);
  camera->SetDistortion(this->Distortion[0], this->Distortion[1], this->Distortion[2],
    this->Distortion[3], this->Distortion[4]);
  return true;
}

bool vtkDICCameraImages::CameraZeroPose(
  const double bounds[6], double fy, double eye[3], double target[3], double up[3])
{
  if (this->PoseMode == POSE_LOOK_AT || this->PoseMode == POSE_VIEW_CAMERA)
  {
    const bool look = this->PoseMode == POSE_LOOK_AT;
    std::copy_n(look ? this->Position : this->CameraPosition, 3, eye);
    std::copy_n(look ? this->FocalPoint : this->CameraFocalPoint, 3, target);
    std::copy_n(look ? this->ViewUp : this->CameraViewUp, 3, up);
  }
  else
  {
    if (!vtkMath::AreBoundsInitialized(bounds))
    {
      vtkErrorMacro("Cannot frame the input: it has no points (use PoseMode LOOK_AT).");
      return false;
    }
    double extent[3];
    for (int i = 0; i < 3; ++i)
    {
      target[i] = 0.5 * (bounds[2 * i] + bounds[2 * i + 1]);
      extent[i] = bounds[2 * i + 1] - bounds[2 * i];
    }
    // Looking along the thinnest axis shows a plate face on; ties go to z, the usual normal.
    const int axis = (extent[2] <= extent[0] && extent[2] <= extent[1]) ? 2
      : (extent[1] <= extent[0])                                        ? 1
                                                                        : 0;
    double normal[3] = { 0.0, 0.0, 0.0 };
    normal[axis] = 1.0;
    up[0] = 0.0;
    up[1] = axis == 2 ? 1.0 : 0.0;
    up[2] = axis == 2 ? 0.0 : 1.0;
    double right[3];
    vtkMath::Cross(up, normal, right); // image x for a camera looking along -normal

    // Half-sizes of the sensor about the principal point, whichever side is shorter.
    const int w = this->ImageSize[0];
    const int h = this->ImageSize[1];
    const double cx = this->UsePrincipalPoint ? this->PrincipalPoint[0] : 0.5 * (w - 1);
    const double cy = this->UsePrincipalPoint ? this->PrincipalPoint[1] : 0.5 * (h - 1);
    const double fill = 1.0 - this->FramingMargin;
    const double halfW = fill * std::min(cx + 0.5, w - 0.5 - cx);
    const double halfH = fill * std::min(cy + 0.5, h - 0.5 - cy);
    if (halfW <= 0.0 || halfH <= 0.0)
    {
      vtkErrorMacro("Cannot frame the input: the principal point is outside the sensor.");
      return false;
    }
    // A corner q (relative to the target) at depth D - q.n projects inside the sensor when
    // fy |q.right| / (D - q.n) <= halfW and likewise for up: the smallest D satisfying all eight.
    double distance = 0.0;
    bool lateral = false;
    for (int corner = 0; corner < 8; ++corner)
    {
      double q[3];
      for (int i = 0; i < 3; ++i)
      {
        q[i] = bounds[2 * i + ((corner >> i) & 1)] - target[i];
      }
      const double x = std::abs(vtkMath::Dot(q, right));
      const double y = std::abs(vtkMath::Dot(q, up));
      lateral = lateral || x > 0.0 || y > 0.0;
      const double depth = vtkMath::Dot(q, normal);
      distance = std::max({ distance, depth + fy * x / halfW, depth + fy * y / halfH });
    }
    if (!lateral)
    {
      vtkErrorMacro("Cannot frame the input: its bounds have no extent across the view.");
      return false;
    }
    for (int i = 0; i < 3; ++i)
    {
      eye[i] = target[i] + distance * normal[i];
    }
  }

  if (this->Standoff > 0.0)
  {
    double back[3];
    vtkMath::Subtract(eye, target, back);
    if (vtkMath::Normalize(back) == 0.0)
    {
      vtkErrorMacro("Camera 0's position equals its target.");
      return false;
    }
    for (int i = 0; i < 3; ++i)
    {
      eye[i] = target[i] + this->Standoff * back[i];
    }
  }
  return true;
}

int vtkDICCameraImages::BuildCameras(const double bounds[6])
{
  this->NumberOfRigCameras = 0;
  if (this->CameraRig == RIG_CALIBRATION_FILES)
  {
    if (this->CalibrationFile[0].empty())
    {
      vtkErrorMacro("CameraRig is CALIBRATION_FILES but CalibrationFile0 is not set.");
      return 0;
    }
    const int n = this->CalibrationFile[1].empty() ? 1 : 2;
    for (int i = 0; i < n; ++i)
    {
      if (!this->Cameras[i]->ReadOpenCVFile(this->CalibrationFile[i].c_str()))
      {
        vtkErrorMacro("Cannot use CalibrationFile" << i << " '" << this->CalibrationFile[i]
                                                   << "': " << this->Cameras[i]->GetLastError());
        return 0;
      }
      this->Cameras[i]->SetName(i == 0 ? "camera0" : "camera1");
    }
    this->NumberOfRigCameras = n;
    return n;
  }

  if (this->ImageSize[0] < 1 || this->ImageSize[1] < 1)
  {
    vtkErrorMacro("ImageSize must be positive, not " << this->ImageSize[0] << " x "
                                                      << this->ImageSize[1] << ".");
    return 0;
  }
  double fy = 0.0;
  if (this->PoseMode == POSE_VIEW_CAMERA && this->UseViewAngle)
  {
    if (this->CameraViewAngle <= 0.0)
    {
      vtkErrorMacro("CameraViewAngle must be positive with UseViewAngle.");
      return 0;
    }
    fy = 0.5 * this->ImageSize[1] / std::tan(vtkMath::RadiansFromDegrees(0.5 * this->CameraViewAngle));
  }
  else
  {
    if (!(this->FocalLengthMillimetres > 0.0) || !(this->PixelSizeMillimetres > 0.0))
    {
      vtkErrorMacro("FocalLengthMillimetres (" << this->FocalLengthMillimetres
                                               << ") and PixelSizeMillimetres ("
                                               << this->PixelSizeMillimetres
                                               << ") must be positive.");
      return 0;
    }
    fy = this->FocalLengthMillimetres / this->PixelSizeMillimetres;
  }

  double eye[3], target[3], up[3];
  if (!this->CameraZeroPose(bounds, fy, eye, target, up))
  {
    return 0;
  }

  double eyes[2][3];
  std::copy_n(eye, 3, eyes[0]);
  int n = 1;
  if (this->CameraRig == RIG_STEREO)
  {
    double back[3];
    vtkMath::Subtract(eye, target, back);
    const double range = vtkMath::Normalize(back);
    double forward[3] = { -back[0], -back[1], -back[2] };
    double right[3];
    vtkMath::Cross(forward, up, right); // camera x = forward x up (x = y x z with y = -up)
    if (range == 0.0 || vtkMath::Normalize(right) == 0.0)
    {
      vtkErrorMacro("Camera 0's position equals its target or its view up is along the view.");
      return 0;
    }
    double angle = 0.0;
    if (this->StereoSpecification == STEREO_BASELINE)
    {
      if (!(this->Baseline > 0.0) || this->Baseline >= 2.0 * range)
      {
        vtkErrorMacro("Baseline " << this->Baseline << " must be in (0, " << 2.0 * range
                                  << "), twice the distance to the target.");
        return 0;
      }
      angle = 2.0 * std::asin(0.5 * this->Baseline / range);
    }
    else
    {
      if (!(this->StereoAngle > 0.0 && this->StereoAngle < 180.0))
      {
        vtkErrorMacro("StereoAngle must be in (0, 180) degrees, not " << this->StereoAngle << ".");
        return 0;
      }
      angle = vtkMath::RadiansFromDegrees(this->StereoAngle);
    }
    // Rotating the eye about the target in the plane of the view direction and image x keeps
    // the image vertical axis common to both cameras, as in a horizontal stereo rig.
    const double phi[2] = { this->StereoSymmetric ? -0.5 * angle : 0.0,
      this->StereoSymmetric ? 0.5 * angle : angle };
    for (int c = 0; c < 2; ++c)
    {
      for (int i = 0; i < 3; ++i)
      {
        eyes[c][i] =
          target[i] + range * (std::cos(phi[c]) * back[i] + std::sin(phi[c]) * right[i]);
      }
    }
    n = 2;
  }

  for (int c = 0; c < n; ++c)
  {
    vtkDICCamera* camera = this->Cameras[c];
    this->SetLens(camera, fy);
    if (!camera->LookAt(eyes[c], target, up))
    {
      vtkErrorMacro("Cannot pose camera" << c << ": " << camera->GetLastError());
      return 0;
    }
  }
  this->NumberOfRigCameras = n;
  return n;
}

int vtkDICCameraImages::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  double bounds[6];
  vtkMath::UninitializeBounds(bounds);
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0], 0);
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

  const int n = this->BuildCameras(bounds);
  if (n == 0)
  {
    return 0;
  }
  this->RemoveAllCameras();
  for (int c = 0; c < n; ++c)
  {
    this->AddCamera(this->Cameras[c]);
  }
  return this->Superclass::RequestData(request, inputVector, outputVector);
}

void vtkDICCameraImages::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "CameraRig: " << RigName(this->CameraRig) << "\n";
  os << indent << "ImageSize: " << this->ImageSize[0] << " x " << this->ImageSize[1] << "\n";
  os << indent << "PixelSizeMillimetres: " << this->PixelSizeMillimetres << "\n";
  os << indent << "FocalLengthMillimetres: " << this->FocalLengthMillimetres << "\n";
  os << indent << "UsePrincipalPoint: " << this->UsePrincipalPoint << "\n";
  os << indent << "PrincipalPoint: " << this->PrincipalPoint[0] << ", " << this->PrincipalPoint[1]
     << "\n";
  os << indent << "Skew: " << this->Skew << "\n";
  os << indent << "Distortion:";
  for (double d : this->Distortion)
  {
    os << " " << d;
  }
  os << "\n";
  os << indent << "PoseMode: " << PoseName(this->PoseMode) << "\n";
  os << indent << "FramingMargin: " << this->FramingMargin << "\n";
  os << indent << "Position: " << this->Position[0] << ", " << this->Position[1] << ", "
     << this->Position[2] << "\n";
  os << indent << "FocalPoint: " << this->FocalPoint[0] << ", " << this->FocalPoint[1] << ", "
     << this->FocalPoint[2] << "\n";
  os << indent << "ViewUp: " << this->ViewUp[0] << ", " << this->ViewUp[1] << ", "
     << this->ViewUp[2] << "\n";
  os << indent << "CameraPosition: " << this->CameraPosition[0] << ", " << this->CameraPosition[1]
     << ", " << this->CameraPosition[2] << "\n";
  os << indent << "CameraFocalPoint: " << this->CameraFocalPoint[0] << ", "
     << this->CameraFocalPoint[1] << ", " << this->CameraFocalPoint[2] << "\n";
  os << indent << "CameraViewUp: " << this->CameraViewUp[0] << ", " << this->CameraViewUp[1]
     << ", " << this->CameraViewUp[2] << "\n";
  os << indent << "CameraViewAngle: " << this->CameraViewAngle << "\n";
  os << indent << "UseViewAngle: " << this->UseViewAngle << "\n";
  os << indent << "Standoff: " << this->Standoff << "\n";
  os << indent << "StereoSpecification: "
     << (this->StereoSpecification == STEREO_ANGLE ? "ANGLE" : "BASELINE") << "\n";
  os << indent << "StereoAngle: " << this->StereoAngle << "\n";
  os << indent << "Baseline: " << this->Baseline << "\n";
  os << indent << "StereoSymmetric: " << this->StereoSymmetric << "\n";
  os << indent << "CalibrationFile0: " << this->CalibrationFile[0] << "\n";
  os << indent << "CalibrationFile1: " << this->CalibrationFile[1] << "\n";
}
