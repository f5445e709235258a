/**
 * @class   vtkDICCameraImages
 * @brief   vtkDICRasterFilter with its cameras described by plain properties (ParaView's filter).
 *
 * ParaView's server-manager XML can only call methods of the proxied class with numbers and
 * strings, so it cannot build vtkDICCamera objects and hand them to AddCamera(). This subclass
 * holds the camera rig as properties and, in RequestData, turns them into one or two vtkDICCamera
 * objects (RemoveAllCameras() + AddCamera()) before rendering with vtkDICRasterFilter.
 *
 * Camera rig (SetCameraRig):
 * - RIG_SINGLE: one camera, "camera0".
 * - RIG_STEREO: "camera0" and "camera1", the same lens; camera 1 sits to the right of camera 0
 *   (along camera 0's image x axis), both looking at the same target, the optical axes StereoAngle
 *   degrees apart (or separated by Baseline, SetStereoSpecification). With StereoSymmetric (the
 *   default) the two cameras straddle the pose below at -/+ angle/2, so that its target stays
 *   centred in both; otherwise camera 0 is at the pose and camera 1 rotated by the full angle.
 * - RIG_CALIBRATION_FILES: the cameras of CalibrationFile0 (and CalibrationFile1 if set), OpenCV
 *   YAML files read with vtkDICCamera::ReadOpenCVFile(); the intrinsics, distortion and pose
 *   properties are not used.
 *
 * Lens (RIG_SINGLE, RIG_STEREO): ImageSize in pixels, FocalLengthMillimetres and
 * PixelSizeMillimetres give fx = fy = f / pixel size; the principal point is the sensor centre
 * ((w - 1) / 2, (h - 1) / 2) unless UsePrincipalPoint is on; Skew; Distortion (k1, k2, p1, p2, k3).
 *
 * Pose of camera 0 (SetPoseMode):
 * - POSE_FRAME_BOUNDS (default): looks at the centre of the input's point bounds along the axis in
 *   which the bounds are thinnest (from its positive side; image up is +z, or +y when looking along
 *   z), from the distance at which the bounding box fits into the sensor leaving FramingMargin of
 *   each half-width free. The points are the reference configuration (the displacement is an
 *   array), so the camera does not move between time steps.
 * - POSE_LOOK_AT: Position, FocalPoint (the target) and ViewUp.
 * - POSE_VIEW_CAMERA: CameraPosition, CameraFocalPoint and CameraViewUp, the properties of a
 *   ParaView render view's camera (copy them from GetActiveCamera() in pvpython, or from the
 *   view's "Adjust Camera" dialog). With UseViewAngle the focal length also comes from the view:
 *   fy = h / (2 tan(CameraViewAngle / 2)), the image then shows what a h-pixel-high view shows.
 * A Standoff > 0 moves camera 0 along its optical axis to that distance from the target.
 *
 * The output is vtkDICRasterFilter's: one vtkImageData per camera, spacing 1, so a render view
 * shows each image with the sensor's aspect ratio.
 */
#ifndef vtkDICCameraImages_h
#define vtkDICCameraImages_h

#include "DICRasterFiltersModule.h" // for export macro
#include "vtkDICRasterFilter.h"
#include "vtkNew.h" // for the cameras

#include <string> // for the calibration file names

class vtkDICCamera;

class DICRASTERFILTERS_EXPORT vtkDICCameraImages : public vtkDICRasterFilter
{
public:
  static vtkDICCameraImages* New();
  vtkTypeMacro(vtkDICCameraImages, vtkDICRasterFilter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum CameraRigType
  {
    RIG_SINGLE = 0,
    RIG_STEREO = 1,
    RIG_CALIBRATION_FILES = 2
  };
  enum PoseModeType
  {
    POSE_FRAME_BOUNDS = 0,
    POSE_LOOK_AT = 1,
    POSE_VIEW_CAMERA = 2
  };
  enum StereoSpecificationType
  {
    STEREO_ANGLE = 0,
    STEREO_BASELINE = 1
  };

  ///@{
  /** Which cameras are rendered. Default RIG_SINGLE. */
  vtkSetClampMacro(CameraRig, int, RIG_SINGLE, RIG_CALIBRATION_FILES);
  vtkGetMacro(CameraRig, int);
  ///@}

  ///@{
  /** Lens and sensor. Defaults: 2464 x 2056 pixels of 0.00345 mm, a 50 mm lens, no skew. */
  vtkSetVector2Macro(ImageSize, int);
  vtkGetVector2Macro(ImageSize, int);
  vtkSetMacro(PixelSizeMillimetres, double);
  vtkGetMacro(PixelSizeMillimetres, double);
  vtkSetMacro(FocalLengthMillimetres, double);
  vtkGetMacro(FocalLengthMillimetres, double);
  vtkSetMacro(UsePrincipalPoint, bool);
  vtkGetMacro(UsePrincipalPoint, bool);
  vtkBooleanMacro(UsePrincipalPoint, bool);
  vtkSetVector2Macro(PrincipalPoint, double);
  vtkGetVector2Macro(PrincipalPoint, double);
  vtkSetMacro(Skew, double);
  vtkGetMacro(Skew, double);
  ///@}

  ///@{
  /** OpenCV distCoeffs (k1, k2, p1, p2, k3). Default none. */
  void SetDistortion(double k1, double k2, double p1, double p2, double k3);
  void SetDistortion(const double d[5]) { this->SetDistortion(d[0], d[1], d[2], d[3], d[4]); }
  vtkGetVectorMacro(Distortion, double, 5);
  ///@}

  ///@{
  /** Pose of camera 0 (see the class description). Default POSE_FRAME_BOUNDS. */
  vtkSetClampMacro(PoseMode, int, POSE_FRAME_BOUNDS, POSE_VIEW_CAMERA);
  vtkGetMacro(PoseMode, int);
  vtkSetClampMacro(FramingMargin, double, 0.0, 0.95);
  vtkGetMacro(FramingMargin, double);
  vtkSetVector3Macro(Position, double);
  vtkGetVector3Macro(Position, double);
  vtkSetVector3Macro(FocalPoint, double);
  vtkGetVector3Macro(FocalPoint, double);
  vtkSetVector3Macro(ViewUp, double);
  vtkGetVector3Macro(ViewUp, double);
  vtkSetVector3Macro(CameraPosition, double);
  vtkGetVector3Macro(CameraPosition, double);
  vtkSetVector3Macro(CameraFocalPoint, double);
  vtkGetVector3Macro(CameraFocalPoint, double);
  vtkSetVector3Macro(CameraViewUp, double);
  vtkGetVector3Macro(CameraViewUp, double);
  vtkSetClampMacro(CameraViewAngle, double, 0.0, 179.0);
  vtkGetMacro(CameraViewAngle, double);
  vtkSetMacro(UseViewAngle, bool);
  vtkGetMacro(UseViewAngle, bool);
  vtkBooleanMacro(UseViewAngle, bool);
  vtkSetMacro(Standoff, double);
  vtkGetMacro(Standoff, double);
  ///@}

  ///@{
  /** Stereo rig. Defaults: STEREO_ANGLE, 20 degrees, baseline 100 (world units), symmetric. */
  vtkSetClampMacro(StereoSpecification, int, STEREO_ANGLE, STEREO_BASELINE);
  vtkGetMacro(StereoSpecification, int);
  vtkSetMacro(StereoAngle, double);
  vtkGetMacro(StereoAngle, double);
  vtkSetMacro(Baseline, double);
  vtkGetMacro(Baseline, double);
  vtkSetMacro(StereoSymmetric, bool);
  vtkGetMacro(StereoSymmetric, bool);
  vtkBooleanMacro(StereoSymmetric, bool);
  ///@}

  ///@{
  /** OpenCV YAML calibration files of RIG_CALIBRATION_FILES; the second may be empty. */
  void SetCalibrationFile0(const char* path);
  const char* GetCalibrationFile0() const { return this->CalibrationFile[0].c_str(); }
  void SetCalibrationFile1(const char* path);
  const char* GetCalibrationFile1() const { return this->CalibrationFile[1].c_str(); }
  ///@}

  ///@{
  /**
   * The superclass's array names as ParaView's array lists set them: "" or "None" (the lists'
   * none entry) unsets the name (undeformed; active TCoords), anything else sets it.
   */
  void SetDisplacementArraySelection(const char* name);
  void SetNodalArraySelection(const char* name);
  void SetTextureCoordinatesArraySelection(const char* name);
  ///@}

  /**
   * Builds the cameras from the properties for an input with the given point bounds, as
   * RequestData does (exposed so that a script can inspect or export the rig, e.g. with
   * vtkDICCamera::WriteOpenCVFile). Returns the number of cameras (GetRigCamera(i)), 0 on error.
   */
  int BuildCameras(const double bounds[6]);
  vtkDICCamera* GetRigCamera(int index);

protected:
  vtkDICCameraImages();
  ~vtkDICCameraImages() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int CameraRig = RIG_SINGLE;
  int ImageSize[2] = { 2464, 2056 };
  double PixelSizeMillimetres = 0.00345;
  double FocalLengthMillimetres = 50.0;
  bool UsePrincipalPoint = false;
  double PrincipalPoint[2] = { 1231.5, 1027.5 };
  double Skew = 0.0;
  double Distortion[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
  int PoseMode = POSE_FRAME_BOUNDS;
  double FramingMargin = 0.1;
  double Position[3] = { 0.0, 0.0, 500.0 };
  double FocalPoint[3] = { 0.0, 0.0, 0.0 };
  double ViewUp[3] = { 0.0, 1.0, 0.0 };
  double CameraPosition[3] = { 0.0, 0.0, 1.0 };
  double CameraFocalPoint[3] = { 0.0, 0.0, 0.0 };
  double CameraViewUp[3] = { 0.0, 1.0, 0.0 };
  double CameraViewAngle = 30.0;
  bool UseViewAngle = false;
  double Standoff = 0.0;
  int StereoSpecification = STEREO_ANGLE;
  double StereoAngle = 20.0;
  double Baseline = 100.0;
  bool StereoSymmetric = true;
  std::string CalibrationFile[2];

private:
  vtkDICCameraImages(const vtkDICCameraImages&) = delete;
  void operator=(const vtkDICCameraImages&) = delete;

  // Eye, target and up of camera 0; false (with an error) when the pose cannot be made.
  bool CameraZeroPose(const double bounds[6], double fy, double eye[3], double target[3],
    double up[3]);
  bool SetLens(vtkDICCamera* camera, double fy);

  vtkNew<vtkDICCamera> Cameras[2];
  int NumberOfRigCameras = 0;
};

#endif
