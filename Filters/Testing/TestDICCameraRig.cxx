// vtkDICRasterFilter's output port 1, "Camera Rig", from C++: one set of lines per
// camera with its camera_id; the apex at the optical centre -R^T t (to 1e-9); the corner rays end
// where OpenCV's forward model, written out here (not Core's), takes them back to the sensor's
// outer corners (-1/2, -1/2) ... (w - 1/2, h - 1/2), at the depth of the bounds' centre, for an
// undistorted and two distorted cameras; the rig also when the render fails; port 0 unchanged.
// Exits 0 when every check passes, 1 with the failures listed otherwise.
#include "vtkDICCamera.h"
#include "vtkDICRasterFilter.h"

#include <vtkCellData.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPlaneSource.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace
{
constexpr int W = 200, H = 150;
int failures = 0;

void Check(bool ok, const std::string& what)
{
  if (!ok)
  {
    ++failures;
    std::printf("FAIL: %s\n", what.c_str());
  }
}

struct Spec
{
  const char* Name;
  std::array<double, 3> Eye;
  std::array<double, 5> K; // fx, fy, cx, cy, skew
  std::vector<double> Distortion;
};

// OpenCV's model (cv::projectPoints): rational radial, tangential; then the camera matrix.
std::array<double, 2> Project(const Spec& s, const std::array<double, 3>& xc)
{
  std::vector<double> k = s.Distortion;
  k.resize(8, 0.0);
  const double x = xc[0] / xc[2], y = xc[1] / xc[2], r2 = x * x + y * y;
  const double radial = (1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]))) /
    (1 + r2 * (k[5] + r2 * (k[6] + r2 * k[7])));
  const double xd = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
  const double yd = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y;
  return { s.K[0] * xd + s.K[4] * yd + s.K[2], s.K[1] * yd + s.K[3] };
}

std::array<double, 3> ToCamera(vtkDICCamera* camera, const double* p)
{
  const double* R = camera->GetRotation();
  const double* t = camera->GetTranslation();
  std::array<double, 3> x{};
  for (int i = 0; i < 3; ++i)
  {
    x[i] = R[3 * i] * p[0] + R[3 * i + 1] * p[1] + R[3 * i + 2] * p[2] + t[i];
  }
  return x;
}

std::array<double, 3> Centre(vtkDICCamera* camera) // -R^T t
{
  const double* R = camera->GetRotation();
  const double* t = camera->GetTranslation();
  std::array<double, 3> c{};
  for (int j = 0; j < 3; ++j)
  {
    c[j] = -(R[j] * t[0] + R[3 + j] * t[1] + R[6 + j] * t[2]);
  }
  return c;
}

std::string Where(const char* name, int cell)
{
  std::ostringstream os;
  os << "camera " << name << ", cell " << cell;
  return os.str();
}
}

int main()
{
  const std::vector<Spec> specs = {
    { "left", { -150.0, 20.0, 450.0 }, { 210.0, 212.0, 99.5, 74.5, 0.0 }, {} },
    { "right", { 160.0, -10.0, 440.0 }, { 220.0, 218.0, 101.3, 73.2, 0.0 },
      { -0.3, 0.1, 1e-3, -5e-4, -0.02 } },
    { "skewed", { 0.0, 180.0, 400.0 }, { 190.0, 190.0, 98.7, 76.1, 3.0 },
      { -0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01 } },
  };
  const double corners[4][2] = { { -0.5, -0.5 }, { W - 0.5, -0.5 }, { W - 0.5, H - 0.5 },
    { -0.5, H - 0.5 } };

  vtkNew<vtkPlaneSource> plate; // 100 x 80 around (10, -5, 0)
  plate->SetOrigin(-40.0, -45.0, 0.0);
  plate->SetPoint1(60.0, -45.0, 0.0);
  plate->SetPoint2(-40.0, 35.0, 0.0);
  plate->SetResolution(5, 4);
  const double target[3] = { 10.0, -5.0, 0.0 };

  vtkNew<vtkDICRasterFilter> filter;
  filter->SetInputConnection(plate->GetOutputPort());
  std::vector<vtkNew<vtkDICCamera>> cameras(specs.size());
  for (std::size_t c = 0; c < specs.size(); ++c)
  {
    const Spec& s = specs[c];
    cameras[c]->SetName(s.Name);
    cameras[c]->SetImageSize(W, H);
    cameras[c]->SetIntrinsics(s.K[0], s.K[1], s.K[2], s.K[3], s.K[4]);
    if (!s.Distortion.empty())
    {
      cameras[c]->SetDistortionCoefficients(
        s.Distortion.data(), static_cast<int>(s.Distortion.size()));
    }
    const double up[3] = { 0.0, 1.0, 0.0 };
    Check(cameras[c]->LookAt(s.Eye.data(), target, up), "LookAt");
    filter->AddCamera(cameras[c]);
  }
  Check(filter->GetNumberOfOutputPorts() == 2, "two output ports");
  filter->Update();

  auto* images = vtkMultiBlockDataSet::SafeDownCast(filter->GetOutputDataObject(0));
  Check(images && images->GetNumberOfBlocks() == specs.size(), "port 0: one block per camera");
  vtkPolyData* rig = filter->GetCameraRigOutput();
  Check(rig && rig == filter->GetOutputDataObject(1), "port 1 is the rig's vtkPolyData");
  if (!rig)
  {
    return 1;
  }
  auto* ids = vtkIntArray::SafeDownCast(rig->GetCellData()->GetArray("camera_id"));
  auto* parts = vtkIntArray::SafeDownCast(rig->GetCellData()->GetArray("rig_part"));
  auto* corner = vtkIntArray::SafeDownCast(rig->GetCellData()->GetArray("sensor_corner"));
  auto* names =
    vtkStringArray::SafeDownCast(rig->GetFieldData()->GetAbstractArray("camera_name"));
  Check(ids && parts && corner && names, "camera_id, rig_part, sensor_corner, camera_name");
  if (!ids || !parts || !corner || !names)
  {
    return 1;
  }
  Check(rig->GetNumberOfCells() == static_cast<vtkIdType>(6 * specs.size()),
    "6 lines per camera, got " + std::to_string(rig->GetNumberOfCells()));

  std::vector<int> rays(specs.size(), 0), axes(specs.size(), 0), outlines(specs.size(), 0);
  vtkNew<vtkIdList> pts;
  for (vtkIdType i = 0; i < rig->GetNumberOfCells(); ++i)
  {
    const int c = ids->GetValue(i);
    if (c < 0 || c >= static_cast<int>(specs.size()))
    {
      Check(false, "camera_id out of range");
      continue;
    }
    const Spec& s = specs[static_cast<std::size_t>(c)];
    vtkDICCamera* camera = cameras[static_cast<std::size_t>(c)];
    const std::string where = Where(s.Name, static_cast<int>(i));
    const double depth = ToCamera(camera, target)[2];
    rig->GetCellPoints(i, pts);
    const int part = parts->GetValue(i);
    if (part == 1) // outline: every point on the sensor border at the depth
    {
      ++outlines[static_cast<std::size_t>(c)];
      for (vtkIdType j = 0; j < pts->GetNumberOfIds(); ++j)
      {
        const auto xc = ToCamera(camera, rig->GetPoint(pts->GetId(j)));
        const auto uv = Project(s, xc);
        const double border = std::min({ std::abs(uv[0] + 0.5), std::abs(uv[0] - (W - 0.5)),
          std::abs(uv[1] + 0.5), std::abs(uv[1] - (H - 0.5)) });
        Check(std::abs(xc[2] - depth) < 1e-9 * depth && border < 1e-6, where + ": outline");
      }
      continue;
    }
    Check(pts->GetNumberOfIds() == 2, where + ": a ray is 2 points");
    const double* apex = rig->GetPoint(pts->GetId(0));
    const auto centre = Centre(camera);
    double apexError = 0.0, eyeError = 0.0;
    for (int j = 0; j < 3; ++j)
    {
      apexError = std::max(apexError, std::abs(apex[j] - centre[j]));
      eyeError = std::max(eyeError, std::abs(apex[j] - s.Eye[static_cast<std::size_t>(j)]));
    }
    Check(apexError < 1e-9 && eyeError < 1e-9, where + ": apex at -R^T t");
    const auto end = ToCamera(camera, rig->GetPoint(pts->GetId(1)));
    Check(std::abs(end[2] - depth) < 1e-9 * depth, where + ": drawn to the scene's depth");
    if (part == 2)
    {
      ++axes[static_cast<std::size_t>(c)];
      Check(std::abs(end[0]) < 1e-9 * depth && std::abs(end[1]) < 1e-9 * depth,
        where + ": the optical axis");
      continue;
    }
    ++rays[static_cast<std::size_t>(c)];
    const int k = corner->GetValue(i);
    Check(part == 0 && k >= 0 && k < 4, where + ": a corner ray");
    if (k < 0 || k >= 4)
    {
      continue;
    }
    const auto uv = Project(s, end);
    Check(std::abs(uv[0] - corners[k][0]) < 1e-6 && std::abs(uv[1] - corners[k][1]) < 1e-6,
      where + ": the ray projects onto corner " + std::to_string(k) + " (at " +
        std::to_string(uv[0]) + ", " + std::to_string(uv[1]) + ")");
    if (!s.Distortion.empty())
    {
      const Spec pinhole{ s.Name, s.Eye, s.K, {} };
      const auto ideal = Project(pinhole, end);
      Check(std::hypot(ideal[0] - corners[k][0], ideal[1] - corners[k][1]) > 2.0,
        where + ": a distorted camera's ray is not the pinhole's");
    }
  }
  for (std::size_t c = 0; c < specs.size(); ++c)
  {
    Check(rays[c] == 4 && axes[c] == 1 && outlines[c] == 1,
      std::string("camera ") + specs[c].Name + ": 4 rays, 1 axis, 1 outline");
    Check(names->GetValue(static_cast<vtkIdType>(c)) == specs[c].Name, "camera_name");
  }

  // A render that fails (texture shading without a texture) still gives the rig.
  filter->SetShading(vtkDICRasterFilter::SHADING_TEXTURE);
  vtkObject::GlobalWarningDisplayOff(); // the error it reports is expected
  filter->Update();
  Check(images->GetNumberOfBlocks() == 0, "failed render: port 0 empty");
  Check(filter->GetCameraRigOutput()->GetNumberOfCells() ==
      static_cast<vtkIdType>(6 * specs.size()),
    "failed render: the rig is still there");

  std::ostringstream printed;
  filter->Print(printed);
  Check(printed.str().find("CameraRigOutput (port 1)") != std::string::npos, "PrintSelf");

  std::printf("%s: %d failure(s)\n", failures ? "FAIL" : "PASS", failures);
  return failures ? 1 : 0;
}
