/**
 * @class   vtkDICCamera
 * @brief   A calibrated DIC camera: the VTK face of dicraster::Camera.
 *
 * Conventions are OpenCV's (README.md, "Camera conventions"):
 *   x_cam = R x_world + t, camera x right, y down, z forward;
 *   u = fx x_d + skew y_d + cx, v = fy y_d + cy, in pixels;
 *   distortion = OpenCV distCoeffs (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1..s4[, tau_x, tau_y]]]]);
 *   pixel (u, v) has its centre at x = u, y = v; row 0 is the top of the sensor.
 *
 * The parameters are stored as given and validated by DICRaster's Core when the camera is used
 * (Project(), IsValid(), vtkDICRasterFilter), so they can be set in any order: an invalid camera
 * reports why through vtkErrorMacro and GetLastError(). Core implements every OpenCV model:
 * 4/5 coefficients (Brown-Conrady), 8 (+ rational k4, k5, k6), 12 (+ thin prism s1..s4) and 14
 * (+ tilted sensor tau_x, tau_y, in radians, |tau| < pi/2); the vector is stored, read and
 * written with the length given.
 *
 * Relation to a VTK render view (SetFromVTKCamera / ApplyToVTKCamera). A vtkRenderer of size
 * w x h maps the camera's projection to display coordinates (x, y) in pixels from the lower-left
 * corner of the window, display pixel i covering [i, i + 1]. Our pixel u covers [u - 1/2, u + 1/2]
 * and rows count from the top, so the same point is at
 *   x = u + 1/2,   y = h - v - 1/2.
 * With VTK's (vertical) view angle theta, window centre (wx, wy) and aspect ratio a (w / h, the
 * render window's, unless the vtkCamera has UseExplicitAspectRatio) the pinhole is
 *   fy = h / (2 tan(theta / 2)),   fx = fy (w / h) / a,
 *   cx = (w / 2)(1 - wx) - 1/2,    cy = (h / 2)(1 + wy) - 1/2,
 * and with UseHorizontalViewAngle fx = w / (2 tan(theta / 2)), fy = fx a / (w / h). VTK's camera
 * has a single view angle and takes the aspect ratio from the render window, so it represents
 * fx != fy only through an explicit aspect ratio: ApplyToVTKCamera() sets one,
 * a = (w / h)(fy / fx), when fx != fy and clears it otherwise, so that square-pixel cameras keep
 * following the window.
 * Either way the render window must be w x h pixels for the views to agree (with an explicit
 * aspect ratio another window size stretches the image rather than showing more of the scene).
 * Skew and lens distortion have no vtkCamera equivalent and are not represented.
 */
#ifndef vtkDICCamera_h
#define vtkDICCamera_h

#include "DICRasterFiltersModule.h" // for export macro
#include "vtkObject.h"

#include <memory> // for std::unique_ptr
#include <string> // for LastError
#include <vector> // for DistortionCoefficients

class vtkCamera;

class DICRASTERFILTERS_EXPORT vtkDICCamera : public vtkObject
{
public:
  static vtkDICCamera* New();
  vtkTypeMacro(vtkDICCamera, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Sensor size in pixels (width, height). Default 0 x 0 (invalid until set). While the principal
   * point has not been set explicitly (SetIntrinsics, SetFromVTKCamera, ReadOpenCVFile), it follows
   * the sensor centre ((w - 1) / 2, (h - 1) / 2).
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

  /**
   * Square pixels from the lens and the sensor: fx = fy = f / pixelSize (both in millimetres).
   * If the principal point has not been set explicitly, it is put at the sensor centre
   * ((w - 1) / 2, (h - 1) / 2) and keeps following SetImageSize(); an explicit principal point and
   * the skew are left as they are.
   */
  void SetFocalLengthMillimetres(double focalLength, double pixelSize);

  ///@{
  /**
   * Lens distortion as OpenCV's distCoeffs vector, n = 0, 4, 5, 8, 12 or 14 entries (any other n
   * makes the camera invalid). All n are stored and written to OpenCV files; see the class
   * description for what Core implements.
   */
  void SetDistortionCoefficients(const double* coefficients, int n) VTK_SIZEHINT(coefficients, n);
  int GetNumberOfDistortionCoefficients() const
  {
    return static_cast<int>(this->DistortionCoefficients.size());
  }
  const double* GetDistortionCoefficients() const
    VTK_SIZEHINT(GetNumberOfDistortionCoefficients())
  {
    // Never null, so that Python gets () rather than None for no coefficients.
    return this->DistortionCoefficients.empty() ? this->Distortion
                                                : this->DistortionCoefficients.data();
  }
  ///@}

  ///@{
  /**
   * Shorthand for the 5-coefficient Brown-Conrady model; GetDistortion() returns the first five
   * coefficients (k1, k2, p1, p2, k3), zero-padded.
   */
  void SetDistortion(double k1, double k2, double p1, double p2, double k3 = 0.0);
  double* GetDistortion() VTK_SIZEHINT(5);
  ///@}

  ///@{
  /**
   * Extrinsics, world -> camera: x_cam = R x_world + t, R row-major (R[3 * row + column]).
   * Default: R = I, t = 0.
   */
  void SetPose(const double R[9], const double t[3]);
  vtkGetVectorMacro(Rotation, double, 9);
  vtkSetVector3Macro(Translation, double);
  vtkGetVector3Macro(Translation, double);
  ///@}

  ///@{
  /**
   * The rotation as a Rodrigues vector (axis * angle in radians, as cv::Rodrigues). Get returns
   * the vector of the current R with angle in [0, pi].
   */
  void SetRotationVector(double rx, double ry, double rz);
  void SetRotationVector(const double rvec[3])
  {
    this->SetRotationVector(rvec[0], rvec[1], rvec[2]);
  }
  void GetRotationVector(double rvec[3]);
  ///@}

  /**
   * Sets the pose so that the optical axis runs from `eye` to `target`, with image "up" (-y) as
   * close to `up` as possible. Returns false (pose unchanged) when eye == target or `up` is
   * parallel to the view direction.
   */
  bool LookAt(const double eye[3], const double target[3], const double up[3]);

  ///@{
  /**
   * A name for the camera; vtkDICRasterFilter names camera i's output block after it.
   * Default "camera".
   */
  vtkSetStringMacro(Name);
  vtkGetStringMacro(Name);
  ///@}

  /**
   * Sets the image size, intrinsics and pose so that this camera sees what `camera` shows in a
   * w x h render window (see the class description for the mapping). The distortion is left as
   * it is. Returns false, changing nothing, for what a pinhole cannot be: a parallel projection,
   * an off-axis, explicit or user-transformed projection, a view shear or a model transform.
   */
  bool SetFromVTKCamera(vtkCamera* camera, int width, int height);

  /**
   * Sets `camera`'s position, focal point, view up, view angle (vertical), window centre and, for
   * fx != fy, explicit aspect ratio so that a w x h render window shows this camera's view (skew
   * and distortion aside: see the class description), and turns off parallel, off-axis and
   * explicit projections and the view shear; the clipping range is the renderer's business
   * (vtkRenderer::ResetCameraClippingRange). The focal point is put on the optical axis at the
   * depth of the world origin when that is in front of the camera (the usual set-up, a camera
   * looking at a specimen near the origin), otherwise at `camera`'s current distance; it matters
   * only for interaction. Model and user transforms are left alone (they must be unset for the
   * views to agree). Returns false, changing nothing, when this camera is invalid.
   */
  bool ApplyToVTKCamera(vtkCamera* camera);

  /**
   * Projects a world point through the full camera chain (distortion included) to the pixel
   * coordinate (u, v). Returns false when the camera is invalid or the point is not in front of
   * it; the point may still fall outside the sensor.
   */
  bool Project(const double world[3], double pixel[2]);

  ///@{
  /**
   * A camera in cv::FileStorage's YAML layout: camera_matrix (3x3), distortion_coefficients (1xN
   * or Nx1), R (3x3) or rvec (3x1), T (3x1), image_width, image_height (camera_name, optional, is
   * the Name).
   *
   * Read requires every key except distortion_coefficients (absent or empty: no distortion),
   * takes R when both R and rvec are given, and accepts any format cv::FileStorage reads. It
   * changes nothing and returns false, naming the file and the key, when the file cannot be
   * parsed, a key is missing or malformed, or Core refuses the camera.
   *
   * Write refuses an invalid camera, writes R (not rvec), no distortion as five zeros (what OpenCV
   * readers expect) and doubles with 17 significant digits (so a read gives back the same bits).
   * It goes through a temporary file in the same directory renamed over `path`, so `path` is
   * either the old file or the complete new one.
   */
  bool ReadOpenCVFile(const char* path);
  bool WriteOpenCVFile(const char* path);
  ///@}

  /**
   * Whether Core accepts the current parameters; if not, GetLastError() says why.
   */
  bool IsValid();

  /**
   * The reason the last Project()/IsValid()/LookAt()/Read/Write/VTK-camera call failed, empty
   * when it succeeded.
   */
  const char* GetLastError() const { return this->LastError.c_str(); }

protected:
  vtkDICCamera();
  ~vtkDICCamera() override;

  int ImageSize[2] = { 0, 0 };
  double Intrinsics[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
  bool PrincipalPointSet = false;
  std::vector<double> DistortionCoefficients;
  double Distortion[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 }; // GetDistortion()'s view
  double Rotation[9] = { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 };
  double Translation[3] = { 0.0, 0.0, 0.0 };
  char* Name = nullptr;
  std::string LastError;

private:
  vtkDICCamera(const vtkDICCamera&) = delete;
  void operator=(const vtkDICCamera&) = delete;

  void CentrePrincipalPoint();
  // Records `message` as LastError and reports it through vtkErrorMacro; returns false.
  bool Fail(const std::string& message);

  struct Internals; // the Core camera of the current parameters, rebuilt when they change
  std::unique_ptr<Internals> Internal;
};

#endif
