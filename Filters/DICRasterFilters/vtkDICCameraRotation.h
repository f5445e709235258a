// Rotation-vector conversions and message helpers shared by vtkDICCamera.cxx and
// vtkDICCameraOpenCV.cxx (private to the module).
#ifndef vtkDICCameraRotation_h
#define vtkDICCameraRotation_h

#include <cmath>
#include <string>

namespace dicraster_vtk
{
// cv::Rodrigues' vector -> matrix, row-major. 1 - cos(theta) as 2 sin^2(theta / 2) keeps its
// relative precision for small angles.
inline void RotationFromVector(const double r[3], double R[9])
{
  const double theta = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  if (!(theta > 0.0))
  {
    const double identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    std::copy(std::begin(identity), std::end(identity), R);
    if (!std::isfinite(theta))
    {
      std::fill(R, R + 9, theta); // non-finite in, non-finite out: Core names it
    }
    return;
  }
  const double k[3] = { r[0] / theta, r[1] / theta, r[2] / theta };
  const double c = std::cos(theta), s = std::sin(theta);
  const double half = std::sin(0.5 * theta), c1 = 2.0 * half * half;
  const double cross[9] = { 0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0 };
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      R[3 * i + j] = (i == j ? c : 0.0) + c1 * k[i] * k[j] + s * cross[3 * i + j];
    }
  }
}

// Matrix -> vector through the unit quaternion (Shepperd's choice of the largest pivot), which
// stays accurate near theta = pi where the trace/antisymmetric-part formula loses the axis.
inline void VectorFromRotation(const double R[9], double r[3])
{
  const auto m = [R](int i, int j) { return R[3 * i + j]; };
  const double trace = m(0, 0) + m(1, 1) + m(2, 2);
  double q[4]; // w, x, y, z
  if (trace > m(0, 0) && trace > m(1, 1) && trace > m(2, 2))
  {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    q[0] = 0.25 * s;
    q[1] = (m(2, 1) - m(1, 2)) / s;
    q[2] = (m(0, 2) - m(2, 0)) / s;
    q[3] = (m(1, 0) - m(0, 1)) / s;
  }
  else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2))
  {
    const double s = 2.0 * std::sqrt(1.0 + m(0, 0) - m(1, 1) - m(2, 2));
    q[0] = (m(2, 1) - m(1, 2)) / s;
    q[1] = 0.25 * s;
    q[2] = (m(0, 1) + m(1, 0)) / s;
    q[3] = (m(0, 2) + m(2, 0)) / s;
  }
  else if (m(1, 1) >= m(2, 2))
  {
    const double s = 2.0 * std::sqrt(1.0 + m(1, 1) - m(0, 0) - m(2, 2));
    q[0] = (m(0, 2) - m(2, 0)) / s;
    q[1] = (m(0, 1) + m(1, 0)) / s;
    q[2] = 0.25 * s;
    q[3] = (m(1, 2) + m(2, 1)) / s;
  }
  else
  {
    const double s = 2.0 * std::sqrt(1.0 + m(2, 2) - m(0, 0) - m(1, 1));
    q[0] = (m(1, 0) - m(0, 1)) / s;
    q[1] = (m(0, 2) + m(2, 0)) / s;
    q[2] = (m(1, 2) + m(2, 1)) / s;
    q[3] = 0.25 * s;
  }
  if (q[0] < 0.0) // the same rotation; w >= 0 gives theta in [0, pi]
  {
    for (double& v : q)
    {
      v = -v;
    }
  }
  const double n = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double scale = n > 0.0 ? 2.0 * std::atan2(n, q[0]) / n : 2.0 / q[0];
  for (int i = 0; i < 3; ++i)
  {
    r[i] = q[i + 1] * scale;
  }
}

inline std::string Quoted(const char* path)
{
  return std::string("'") + (path ? path : "(null)") + "'";
}

}

#endif
