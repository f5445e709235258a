/**
 * @class   vtkDICCamera
 * @brief   A calibrated DIC camera: the VTK face of dicraster::Camera.
 *
 * Conventions are OpenCV's (README.md, "Camera conventions"):
 *   x_cam = R x_world + t, camera x right, y down, z forward;
 *   u = fx x_d + skew y_d + cx, v = fy y_d + cy, in pixels;
 *   distortion = OpenCV distCoeffs (k1, k2, p1, p2, k3);
 *   pixel (u, v) has its centre at x = u, y = v; row 0 is the top of the sensor.
 *
 * The parameters are stored as given and validated by DICRaster's Core when the camera is used
 * (Project(), IsValid(), vtkDICRasterFilter): an invalid camera reports why through
 * vtkErrorMacro and GetLastError().
 */
#ifndef vtkDICCamera_h
#define vtkDICCamera_h

#include "DICRasterFiltersModule.h" // for export macro
#include "vtkObject.h"

#include <string> // for LastError

class DICRASTERFILTERS_EXPORT vtkDICCamera : public vtkObject
{
public:
  static vtkDICCamera* New();
  vtkTypeMacro(vtkDICCamera, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Sensor size in pixels (width, height). Default 0 x 0 (invalid until set).
   */
  void SetImageSize(int width, int height);
  void SetImageSize(const int size[2]) { this->SetImageSize(size[0], size[1]); }
  vtkGetVector2Macro(ImageSize, int);
  ///@}

  ///@{
  /**
   * Pinhole intrinsics in pixels: focal lengths fx, fy, principal point cx, cy and skew
   * (OpenCV's camera_matrix(0, 1)). Get returns (fx, fy, cx, cy, skew).
   */
  void SetIntrinsics(double fx, double fy, double cx, double cy, double skew = 0.0);
  vtkGetVectorMacro(Intrinsics, double, 5);
  ///@}

  ///@{
  /**
   * Brown-Conrady lens distortion as OpenCV's distCoeffs (k1, k2, p1, p2, k3). Default: none.
   */
  void SetDistortion(double k1, double k2, double p1, double p2, double k3 = 0.0);
  vtkGetVectorMacro(Distortion, double, 5);
  ///@}

  ///@{
  /**
   * Extrinsics, world -> camera: x_cam = R x_world + t, R row-major (R[3 * row + column]).
   * Default: R = I, t = 0.
   */
  void SetPose(const double R[9], const double t[3]);
  vtkGetVectorMacro(Rotation, double, 9);
  vtkGetVector3Macro(Translation, double);
  ///@}

  /**
   * Sets the pose so that the optical axis runs from `eye` to `target`, with image "up" (-y) as
   * close to `up` as possible. Returns false (pose unchanged) when eye == target or `up` is
   * parallel to the view direction.
   */
  bool LookAt(const double eye[3], const double target[3], const double up[3]);

  /**
   * Projects a world point through the full camera chain (distortion included) to the pixel
   * coordinate (u, v). Returns false when the camera is invalid or the point is not in front of
   * it; the point may still fall outside the sensor.
   */
  bool Project(const double world[3], double pixel[2]);

  /**
   * Whether Core accepts the current parameters; if not, GetLastError() says why.
   */
  bool IsValid();

  /**
   * The reason the last Project()/IsValid()/LookAt() failed, empty when it succeeded.
   */
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkDICCamera();
  ~vtkDICCamera() override;

  int ImageSize[2] = { 0, 0 };
  double Intrinsics[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
  double Distortion[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
  double Rotation[9] = { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 };
  double Translation[3] = { 0.0, 0.0, 0.0 };
  std::string LastError;

private:
  vtkDICCamera(const vtkDICCamera&) = delete;
  void operator=(const vtkDICCamera&) = delete;
};

#endif
