#include "vtkDICCamera.h"
#include "vtkDICCameraInternal.h"
#include "vtkDICCameraRotation.h"

#include "vtkCamera.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"

#include <dicraster/camera.hpp>
#include <dicraster/distortion.hpp>

#include <opencv2/core.hpp>

#include <unistd.h> // getpid

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iterator>
#include <optional>
#include <system_error>

vtkStandardNewMacro(vtkDICCamera);

using dicraster_vtk::RotationFromVector;
using dicraster_vtk::VectorFromRotation;

struct vtkDICCamera::Internals
{
  // Project() is called point by point from Python; building a Core camera each time would redo
  // its validation and the distortion's fold-radius scan.
  std::optional<dicraster::Camera> Core;
  vtkMTimeType CoreTime = 0;
};

namespace
{
// What a vtkCamera does beyond a pinhole; empty when it is a plain perspective camera.
std::string UnrepresentableVTKCamera(vtkCamera* camera)
{
  if (camera->GetParallelProjection())
  {
    return "it uses a parallel projection";
  }
  if (camera->GetUseOffAxisProjection())
  {
    return "it uses an off-axis projection";
  }
  if (camera->GetUseExplicitProjectionTransformMatrix())
  {
    return "it uses an explicit projection matrix";
  }
  if (camera->GetUserTransform() || camera->GetUserViewTransform())
  {
    return "it has a user transform";
  }
  const double* shear = camera->GetViewShear();
  if (shear[0] != 0.0 || shear[1] != 0.0)
  {
    return "it has a view shear";
  }
  vtkMatrix4x4* model = camera->GetModelTransformMatrix();
  if (model && !model->IsIdentity())
  {
    return "it has a model transform";
  }
  return {};
}
}

vtkDICCamera::vtkDICCamera()
  : Internal(new Internals)
{
  this->SetName("camera");
}

vtkDICCamera::~vtkDICCamera()
{
  this->SetName(nullptr);
}

bool vtkDICCamera::Fail(const std::string& message)
{
  this->LastError = message;
  vtkErrorMacro(<< message);
  return false;
}

void vtkDICCamera::CentrePrincipalPoint()
{
  this->Intrinsics[2] = 0.5 * (this->ImageSize[0] - 1);
  this->Intrinsics[3] = 0.5 * (this->ImageSize[1] - 1);
}

void vtkDICCamera::SetImageSize(int width, int height)
{
  if (this->ImageSize[0] != width || this->ImageSize[1] != height)
  {
    this->ImageSize[0] = width;
    this->ImageSize[1] = height;
    if (!this->PrincipalPointSet)
    {
      this->CentrePrincipalPoint();
    }
    this->Modified();
  }
}

void vtkDICCamera::SetIntrinsics(double fx, double fy, double cx, double cy, double skew)
{
  const double v[5] = { fx, fy, cx, cy, skew };
  this->PrincipalPointSet = true;
  if (!std::equal(std::begin(v), std::end(v), this->Intrinsics))
  {
    std::copy(std::begin(v), std::end(v), this->Intrinsics);
    this->Modified();
  }
}

void vtkDICCamera::SetFocalLengthMillimetres(double focalLength, double pixelSize)
{
  // A zero or negative pixel size gives a non-finite or negative fx, which Core names.
  this->Intrinsics[0] = this->Intrinsics[1] = focalLength / pixelSize;
  if (!this->PrincipalPointSet)
  {
    this->CentrePrincipalPoint();
  }
  this->Modified();
}

void vtkDICCamera::SetDistortionCoefficients(const double* coefficients, int n)
{
  if (n < 0 || (n > 0 && !coefficients))
  {
    this->Fail("SetDistortionCoefficients: " + std::to_string(n) + " coefficients" +
      (n > 0 ? " from a null pointer" : ""));
    return;
  }
  std::vector<double> v(coefficients, coefficients + n);
  if (v == this->DistortionCoefficients)
  {
    return;
  }
  this->DistortionCoefficients = std::move(v);
  this->Modified();
}

void vtkDICCamera::SetDistortion(double k1, double k2, double p1, double p2, double k3)
{
  const double v[5] = { k1, k2, p1, p2, k3 };
  this->SetDistortionCoefficients(v, 5);
}

double* vtkDICCamera::GetDistortion()
{
  const std::size_t n = this->DistortionCoefficients.size();
  for (std::size_t i = 0; i < 5; ++i)
  {
    this->Distortion[i] = i < n ? this->DistortionCoefficients[i] : 0.0;
  }
  return this->Distortion;
}

void vtkDICCamera::SetPose(const double R[9], const double t[3])
{
  if (!std::equal(R, R + 9, this->Rotation) || !std::equal(t, t + 3, this->Translation))
  {
    std::copy(R, R + 9, this->Rotation);
    std::copy(t, t + 3, this->Translation);
    this->Modified();
  }
}

void vtkDICCamera::SetRotationVector(double rx, double ry, double rz)
{
  const double r[3] = { rx, ry, rz };
  double R[9];
  RotationFromVector(r, R);
  this->SetPose(R, this->Translation);
}

void vtkDICCamera::GetRotationVector(double rvec[3])
{
  VectorFromRotation(this->Rotation, rvec);
}

bool vtkDICCamera::LookAt(const double eye[3], const double target[3], const double up[3])
{
  try
  {
    const dicraster::Pose pose = dicraster::Camera::lookAt(dicraster::Vec3(eye[0], eye[1], eye[2]),
      dicraster::Vec3(target[0], target[1], target[2]), dicraster::Vec3(up[0], up[1], up[2]));
    double R[9];
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        R[3 * r + c] = pose.R(r, c);
      }
    }
    const double t[3] = { pose.t.x(), pose.t.y(), pose.t.z() };
    this->SetPose(R, t);
    this->LastError.clear();
    return true;
  }
  catch (const std::exception& e)
  {
    return this->Fail(std::string("LookAt: ") + e.what());
  }
}

bool vtkDICCamera::IsValid()
{
  return dicraster_vtk::ToCoreCamera(this, &this->LastError).has_value();
}

bool vtkDICCamera::Project(const double world[3], double pixel[2])
{
  Internals& cache = *this->Internal;
  if (!cache.Core || cache.CoreTime != this->GetMTime())
  {
    cache.Core = dicraster_vtk::ToCoreCamera(this, &this->LastError);
    cache.CoreTime = this->GetMTime();
  }
  if (!cache.Core)
  {
    const std::string reason = this->LastError;
    return this->Fail("Invalid camera: " + reason);
  }
  const auto p = cache.Core->project(dicraster::Vec3(world[0], world[1], world[2]));
  if (!p)
  {
    this->LastError = "point is not in front of the camera";
    return false;
  }
  this->LastError.clear();
  pixel[0] = p->x();
  pixel[1] = p->y();
  return true;
}

bool vtkDICCamera::SetFromVTKCamera(vtkCamera* camera, int width, int height)
{
  if (!camera)
  {
    return this->Fail("SetFromVTKCamera: null vtkCamera");
  }
  if (width < 1 || height < 1)
  {
    return this->Fail("SetFromVTKCamera: render window size " + std::to_string(width) + " x " +
      std::to_string(height) + " must be at least 1 x 1");
  }
  const std::string unrepresentable = UnrepresentableVTKCamera(camera);
  if (!unrepresentable.empty())
  {
    return this->Fail(
      "SetFromVTKCamera: the vtkCamera is not a pinhole camera: " + unrepresentable);
  }

  // VTK's eye coordinates have y up and look down -z; ours have y down and look down +z.
  vtkMatrix4x4* view = camera->GetModelViewTransformMatrix();
  double R[9], t[3];
  for (int c = 0; c < 3; ++c)
  {
    R[c] = view->GetElement(0, c);
    R[3 + c] = -view->GetElement(1, c);
    R[6 + c] = -view->GetElement(2, c);
  }
  t[0] = view->GetElement(0, 3);
  t[1] = -view->GetElement(1, 3);
  t[2] = -view->GetElement(2, 3);

  // vtkCamera::ComputeProjectionTransform: the near-plane half-height is n tan(theta / 2) and the
  // half-width that times the aspect (or the reverse with a horizontal view angle); NDC maps to
  // display x = (ndc_x + 1) w / 2, and the window centre shifts NDC by -WindowCenter.
  const double tanHalf = std::tan(vtkMath::RadiansFromDegrees(camera->GetViewAngle()) / 2.0);
  const double aspect = camera->GetUseExplicitAspectRatio()
    ? camera->GetExplicitAspectRatio()
    : static_cast<double>(width) / height;
  double fx, fy;
  if (camera->GetUseHorizontalViewAngle())
  {
    fx = width / (2.0 * tanHalf);
    fy = height * aspect / (2.0 * tanHalf);
  }
  else
  {
    fy = height / (2.0 * tanHalf);
    fx = width / (2.0 * tanHalf * aspect);
  }
  const double* centre = camera->GetWindowCenter();
  const double cx = 0.5 * width * (1.0 - centre[0]) - 0.5;
  const double cy = 0.5 * height * (1.0 + centre[1]) - 0.5;

  this->SetImageSize(width, height);
  this->SetIntrinsics(fx, fy, cx, cy, 0.0);
  this->SetPose(R, t);
  this->LastError.clear();
  return true;
}

bool vtkDICCamera::ApplyToVTKCamera(vtkCamera* camera)
{
  if (!camera)
  {
    return this->Fail("ApplyToVTKCamera: null vtkCamera");
  }
  std::string error;
  if (!dicraster_vtk::ToCoreCamera(this, &error))
  {
    return this->Fail("ApplyToVTKCamera: invalid camera: " + error);
  }
  const double* R = this->Rotation;
  const double* t = this->Translation;
  const double w = this->ImageSize[0], h = this->ImageSize[1];
  const double fx = this->Intrinsics[0], fy = this->Intrinsics[1];
  const double cx = this->Intrinsics[2], cy = this->Intrinsics[3];

  double position[3], focal[3], up[3];
  const double distance = t[2] > 0.0 ? t[2] : camera->GetDistance();
  for (int i = 0; i < 3; ++i)
  {
    position[i] = -(R[i] * t[0] + R[3 + i] * t[1] + R[6 + i] * t[2]); // -R^T t
    focal[i] = position[i] + distance * R[6 + i];                   // along camera +z
    up[i] = -R[3 + i];                                               // camera -y
  }
  // The projection is ours: drop what a pinhole does not have.
  camera->SetParallelProjection(false);
  camera->SetUseOffAxisProjection(false);
  camera->SetUseExplicitProjectionTransformMatrix(false);
  camera->SetViewShear(0.0, 0.0, 1.0);

  camera->SetPosition(position);
  camera->SetFocalPoint(focal);
  camera->SetViewUp(up);
  camera->SetUseHorizontalViewAngle(false);
  camera->SetViewAngle(vtkMath::DegreesFromRadians(2.0 * std::atan(h / (2.0 * fy))));
  camera->SetWindowCenter(1.0 - 2.0 * (cx + 0.5) / w, 2.0 * (cy + 0.5) / h - 1.0);
  // VTK scales x by the aspect ratio; an explicit one represents fx != fy exactly, while square
  // pixels keep following the render window.
  camera->SetUseExplicitAspectRatio(fx != fy);
  camera->SetExplicitAspectRatio((w / h) * (fy / fx));
  this->LastError.clear();
  return true;
}

void vtkDICCamera::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Name: " << (this->Name ? this->Name : "(none)") << "\n";
  os << indent << "ImageSize: " << this->ImageSize[0] << " x " << this->ImageSize[1] << "\n";
  os << indent << "Intrinsics (fx, fy, cx, cy, skew): " << this->Intrinsics[0] << ", "
     << this->Intrinsics[1] << ", " << this->Intrinsics[2] << ", " << this->Intrinsics[3] << ", "
     << this->Intrinsics[4] << (this->PrincipalPointSet ? "" : " (principal point centred)")
     << "\n";
  os << indent << "DistortionCoefficients (" << this->DistortionCoefficients.size() << "):";
  for (double d : this->DistortionCoefficients)
  {
    os << " " << d;
  }
  os << "\n";
  os << indent << "Rotation (row-major):";
  for (double r : this->Rotation)
  {
    os << " " << r;
  }
  os << "\n";
  double rvec[3];
  VectorFromRotation(this->Rotation, rvec);
  os << indent << "RotationVector: " << rvec[0] << ", " << rvec[1] << ", " << rvec[2] << "\n";
  os << indent << "Translation: " << this->Translation[0] << ", " << this->Translation[1] << ", "
     << this->Translation[2] << "\n";
  os << indent << "LastError: " << (this->LastError.empty() ? "(none)" : this->LastError) << "\n";
}

namespace dicraster_vtk
{
std::optional<dicraster::Camera> ToCoreCamera(vtkDICCamera* camera, std::string* error)
{
  try
  {
    if (!camera)
    {
      throw dicraster::InputError("null vtkDICCamera");
    }
    const int* size = camera->GetImageSize();
    const double* k = camera->GetIntrinsics();
    const double* R = camera->GetRotation();
    const double* t = camera->GetTranslation();
    const double* d = camera->GetDistortionCoefficients();

    dicraster::Intrinsics intrinsics;
    intrinsics.fx = k[0];
    intrinsics.fy = k[1];
    intrinsics.cx = k[2];
    intrinsics.cy = k[3];
    intrinsics.skew = k[4];

    dicraster::Pose pose;
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        pose.R(r, c) = R[3 * r + c];
      }
    }
    pose.t = dicraster::Vec3(t[0], t[1], t[2]);

    // Core refuses lengths OpenCV does not have and bad values, naming the coefficient
    // ("tau_x (index 12) = 1.6 is a sensor tilt of 90 degrees or more ...").
    dicraster::Distortion distortion(
      std::vector<double>(d, d + camera->GetNumberOfDistortionCoefficients()));

    dicraster::Camera result(size[0], size[1], intrinsics, pose, std::move(distortion));
    if (error)
    {
      error->clear();
    }
    return result;
  }
  catch (const std::exception& e)
  {
    if (error)
    {
      *error = e.what();
    }
    return std::nullopt;
  }
}

void SetFromCoreCamera(vtkDICCamera* camera, const dicraster::Camera& core)
{
  const dicraster::Intrinsics& k = core.intrinsics();
  double R[9];
  for (int i = 0; i < 9; ++i)
  {
    R[i] = core.pose().R(i / 3, i % 3);
  }
  const double t[3] = { core.pose().t.x(), core.pose().t.y(), core.pose().t.z() };
  const std::vector<double>& d = core.distortion().coefficients();
  camera->SetImageSize(core.width(), core.height());
  camera->SetIntrinsics(k.fx, k.fy, k.cx, k.cy, k.skew);
  camera->SetDistortionCoefficients(d.data(), static_cast<int>(d.size()));
  camera->SetPose(R, t);
}
}
