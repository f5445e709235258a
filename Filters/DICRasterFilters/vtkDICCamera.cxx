#include "vtkDICCamera.h"
#include "vtkDICCameraInternal.h"

#include "vtkObjectFactory.h"

#include <dicraster/camera.hpp>
#include <dicraster/distortion.hpp>

#include <algorithm>
#include <exception>
#include <iterator>

vtkStandardNewMacro(vtkDICCamera);

vtkDICCamera::vtkDICCamera() = default;
vtkDICCamera::~vtkDICCamera() = default;

void vtkDICCamera::SetImageSize(int width, int height)
{
  if (this->ImageSize[0] != width || this->ImageSize[1] != height)
  {
    this->ImageSize[0] = width;
    this->ImageSize[1] = height;
    this->Modified();
  }
}

void vtkDICCamera::SetIntrinsics(double fx, double fy, double cx, double cy, double skew)
{
  const double v[5] = { fx, fy, cx, cy, skew };
  if (!std::equal(std::begin(v), std::end(v), this->Intrinsics))
  {
    std::copy(std::begin(v), std::end(v), this->Intrinsics);
    this->Modified();
  }
}

void vtkDICCamera::SetDistortion(double k1, double k2, double p1, double p2, double k3)
{
  const double v[5] = { k1, k2, p1, p2, k3 };
  if (!std::equal(std::begin(v), std::end(v), this->Distortion))
  {
    std::copy(std::begin(v), std::end(v), this->Distortion);
    this->Modified();
  }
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
    this->LastError = e.what();
    vtkErrorMacro("LookAt: " << e.what());
    return false;
  }
}

bool vtkDICCamera::IsValid()
{
  return dicraster_vtk::ToCoreCamera(this, &this->LastError).has_value();
}

bool vtkDICCamera::Project(const double world[3], double pixel[2])
{
  const auto camera = dicraster_vtk::ToCoreCamera(this, &this->LastError);
  if (!camera)
  {
    vtkErrorMacro("Invalid camera: " << this->LastError);
    return false;
  }
  const auto p = camera->project(dicraster::Vec3(world[0], world[1], world[2]));
  if (!p)
  {
    this->LastError = "point is not in front of the camera";
    return false;
  }
  pixel[0] = p->x();
  pixel[1] = p->y();
  return true;
}

void vtkDICCamera::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ImageSize: " << this->ImageSize[0] << " x " << this->ImageSize[1] << "\n";
  os << indent << "Intrinsics (fx, fy, cx, cy, skew): " << this->Intrinsics[0] << ", "
     << this->Intrinsics[1] << ", " << this->Intrinsics[2] << ", " << this->Intrinsics[3] << ", "
     << this->Intrinsics[4] << "\n";
  os << indent << "Distortion (k1, k2, p1, p2, k3): " << this->Distortion[0] << ", "
     << this->Distortion[1] << ", " << this->Distortion[2] << ", " << this->Distortion[3] << ", "
     << this->Distortion[4] << "\n";
  os << indent << "Rotation (row-major):";
  for (double r : this->Rotation)
  {
    os << " " << r;
  }
  os << "\n";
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
    const int* size = camera->GetImageSize();
    const double* k = camera->GetIntrinsics();
    const double* d = camera->GetDistortion();
    const double* R = camera->GetRotation();
    const double* t = camera->GetTranslation();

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

    const bool distorted = std::any_of(d, d + 5, [](double v) { return v != 0.0; });
    const dicraster::Distortion distortion =
      distorted ? dicraster::Distortion::brownConrady(d[0], d[1], d[2], d[3], d[4])
                : dicraster::Distortion();

    dicraster::Camera result(size[0], size[1], intrinsics, pose, distortion);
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
}
