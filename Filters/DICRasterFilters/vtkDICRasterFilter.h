/**
 * @class   vtkDICRasterFilter
 * @brief   Renders the images calibrated DIC cameras would record of a deforming FE surface.
 *
 * Input port 0: a vtkUnstructuredGrid, a vtkPolyData, or a composite dataset
 * (vtkMultiBlockDataSet, vtkPartitionedDataSetCollection, ...) whose leaves are such meshes; all
 * leaves form one scene, so they hide each other. Cells rendered: VTK_TRIANGLE, VTK_QUAD,
 * VTK_QUADRATIC_TRIANGLE, VTK_QUADRATIC_QUAD, VTK_BIQUADRATIC_QUAD and the Lagrange triangle and
 * quadrilateral of order <= 2. Volume cells (linear and quadratic tetrahedra, hexahedra, wedges,
 * pyramids) contribute their boundary faces with the higher-order nodes kept (a hex20 gives quad8
 * faces): DIC sees surfaces. Any other cell (polygons, strips, lines, vertices, ...) is an error
 * naming the cell, unless SkipUnsupportedCells is on; then it is left out with a warning.
 *
 * Optional input port 1: a vtkImageData texture (SHADING_TEXTURE), 1 (grey) or 3 (RGB)
 * components of any scalar type, rendered in the image's own units (0-255 for 8-bit). Texture
 * coordinates follow VTK/OpenGL: (0, 0) is the texture's first point (its lower-left corner when
 * displayed), s along x, t along y, texel (i, j) centred at ((i + 1/2) / w, (j + 1/2) / h).
 * The filter converts the texture once and keeps it while the image (the same object) is not
 * modified: texels changed in place must be followed by Modified() on their array or the image,
 * as VTK's pipeline requires anyway.
 *
 * Deformation: the points are the reference configuration and the point-data array
 * DisplacementArrayName (3 components) the displacement of the current time step; without a name
 * the mesh is rendered as it is. The filter passes the input's TIME_STEPS through and renders the
 * time requested downstream (UpdateTimeStep), one frame per update.
 *
 * vtkExodusIIReader pitfall: by default (ApplyDisplacements on) the reader adds its displacement
 * variable to the points. Rendering that output without DisplacementArrayName gives the right
 * image but a zero displacement_px truth (the reference configuration is lost); naming the
 * displacement array as well applies it twice. Feed it with ApplyDisplacements off and
 * SetDisplacementArrayName("DISP") (the reader's name for the DISP_X/Y/Z variables).
 *
 * Output port 0: a vtkMultiBlockDataSet, block i the vtkImageData of camera i, named after the
 * camera (vtkCompositeDataSet::NAME(); "camera<i>" for an unnamed one; cameras sharing a name
 * get their index appended, so two default-named cameras give "camera0", "camera1"), dimensions
 * (w, h, 1), spacing 1, origin 0, point data "intensity" (double, one component per shader channel). VTK's
 * image convention: point (i, j) is pixel column i of sensor row h - 1 - j, so ParaView shows the
 * image upright and vtkPNGWriter/vtkTIFFWriter write files that open upright elsewhere. With
 * OutputTruthArrays on, per pixel, from its sub-sample floor(S/2) on each axis: the pixel centre
 * for odd S, half a sub-sample pitch right of and below it for even S (1/4 px at S = 2):
 * - "depth": camera z of the visible point (world units), NaN on background (NaN rather than
 *   +inf, so that ParaView's colour range stays finite);
 * - "element_id" (vtkIdType): the id of the input cell seen, -1 on background (for a volume cell,
 *   the volume cell whose face is seen);
 * - "mesh_id" (int): the leaf of the input seen (the index in a composite's leaf order, empty
 *   leaves skipped; 0 for a single dataset), -1 on background;
 * - "displacement_px" (2 components): project(x at the current frame) - project(x at the
 *   reference) of the material point seen, in pixels, through the full camera model (distortion
 *   included): what a perfect DIC measures. NaN on background.
 *
 * Output port 1, "Camera Rig": a vtkPolyData of lines showing where the cameras stand and what
 * they see, in world coordinates. Per camera c, its points (the optical centre -R^T t first) and
 * lines: the optical axis; the four rays from the centre through the sensor's outer corners,
 * pixel positions (-1/2, -1/2), (w - 1/2, -1/2), (w - 1/2, h - 1/2), (-1/2, h - 1/2) (pixel
 * centres are integers), back-projected through the camera's inverse model (for a distorted
 * camera, through its distorted corners: the inverse distortion); and the sensor's outline, one
 * closed polyline (curved edges, sampled, for a distorted camera). Rays, axis and outline end at
 * the same camera depth: that of the centre of the input's bounds (its reference points), or its
 * range where it is not in front of the camera, 1 without points (Core's rigDistance). A corner
 * the inverse model cannot reach (a lens folding before it) has no ray. Cell data "camera_id"
 * (int, c), "rig_part" (int: 0 a corner ray, 1 the sensor outline, 2 the optical axis),
 * "sensor_corner" (int, the ray's corner 0-3 in the order above, -1 for the other lines); field
 * data "camera_name" (the block names of port 0, index c). The rig depends on the cameras and
 * the input's bounds only, is the same at every time step, shows every camera whatever
 * ActiveCamera is, and is made whenever the filter executes and the cameras are valid, also when
 * the render then fails (a missing texture, a bad mesh), so that cameras can be placed before the
 * scene renders.
 *
 * Errors (bad input, cameras or arrays, anything Core refuses) are reported with vtkErrorMacro
 * and leave port 0 empty (port 1 too when a camera is invalid); a cancelled render (AbortExecute)
 * leaves port 0 empty with a warning.
 */
#ifndef vtkDICRasterFilter_h
#define vtkDICRasterFilter_h

#include "DICRasterFiltersModule.h" // for export macro
#include "vtkMultiBlockDataSetAlgorithm.h"

#include <memory> // for std::unique_ptr

class vtkDICCamera;
class vtkPolyData;

class DICRASTERFILTERS_EXPORT vtkDICRasterFilter : public vtkMultiBlockDataSetAlgorithm
{
public:
  static vtkDICRasterFilter* New();
  vtkTypeMacro(vtkDICRasterFilter, vtkMultiBlockDataSetAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum ShadingModes
  {
    SHADING_NODAL = 0,    // a point-data array interpolated by the shape functions
    SHADING_TEXTURE = 1,  // the texture on port 1 at the interpolated texture coordinate
    SHADING_ANALYTIC = 2  // an analytic function of the parent or texture coordinate
  };

  enum TextureInterpolations
  {
    NEAREST = 0,
    LINEAR = 1,
    CATMULL_ROM = 2,
    MITCHELL_NETRAVALI = 3, // B = C = 1/3; smooths slightly
    CUBIC_BSPLINE = 4,      // interpolating (the texture is prefiltered)
    LANCZOS3 = 5,
    QUINTIC_BSPLINE = 6 // interpolating (the texture is prefiltered)
  };

  // Analytic functions of (a, b), parameters p0..p5 (Core's shader.hpp):
  enum AnalyticFunctions
  {
    ANALYTIC_CONSTANT = 0,     // p0
    ANALYTIC_LINEAR = 1,       // p0 + p1 a + p2 b
    ANALYTIC_QUADRATIC = 2,    // p0 + p1 a + p2 b + p3 a^2 + p4 a b + p5 b^2
    ANALYTIC_SINUSOIDAL = 3,   // p0 + p1 sin(2 pi (p2 a + p3 b) + p4)
    ANALYTIC_CHECKERBOARD = 4, // p0 + p1 tanh(sin(pi a / p2) sin(pi b / p2) p3)
    ANALYTIC_LAMBERTIAN = 5    // p0 + p1 max(0, n . l), light along (p2, p3, p4) in camera axes
  };

  enum AnalyticDomains
  {
    DOMAIN_PARENT = 0,  // (a, b) = the element's parent coordinate (xi, eta)
    DOMAIN_TEXTURE = 1  // (a, b) = the interpolated texture coordinate (s, t)
  };

  ///@{
  /**
   * The cameras rendered, one output image each. A camera is referenced, not copied; changing
   * it re-executes the filter.
   */
  void AddCamera(vtkDICCamera* camera);
  void RemoveAllCameras();
  int GetNumberOfCameras() const;
  vtkDICCamera* GetCamera(int index) const;
  ///@}

  ///@{
  /**
   * Point-data array (3 components) holding the displacement of the current time step from the
   * points' reference position. Not set (default): the mesh is rendered undeformed. Named but
   * missing or not 3-component: an error.
   */
  vtkSetStringMacro(DisplacementArrayName);
  vtkGetStringMacro(DisplacementArrayName);
  ///@}

  ///@{
  /**
   * What intensity a visible surface point gets. Default SHADING_ANALYTIC (a constant 1, needs
   * no array or texture).
   */
  vtkSetClampMacro(Shading, int, SHADING_NODAL, SHADING_ANALYTIC);
  vtkGetMacro(Shading, int);
  void SetShadingToNodal() { this->SetShading(SHADING_NODAL); }
  void SetShadingToTexture() { this->SetShading(SHADING_TEXTURE); }
  void SetShadingToAnalytic() { this->SetShading(SHADING_ANALYTIC); }
  ///@}

  ///@{
  /**
   * Point-data array of SHADING_NODAL, 1 to 8 components (the image's channels).
   */
  vtkSetStringMacro(NodalArrayName);
  vtkGetStringMacro(NodalArrayName);
  ///@}

  ///@{
  /**
   * Point-data array of texture coordinates (2 components; a 3rd is ignored) for SHADING_TEXTURE
   * and DOMAIN_TEXTURE. Not set (default): the point data's active TCoords.
   */
  vtkSetStringMacro(TextureCoordinatesArrayName);
  vtkGetStringMacro(TextureCoordinatesArrayName);
  ///@}

  ///@{
  /**
   * Texture reconstruction kernel. Default CATMULL_ROM.
   */
  vtkSetClampMacro(TextureInterpolation, int, NEAREST, QUINTIC_BSPLINE);
  vtkGetMacro(TextureInterpolation, int);
  ///@}

  ///@{
  /**
   * SHADING_ANALYTIC: the function (default ANALYTIC_CONSTANT), its six parameters (default
   * 1, 0, 0, 0, 0, 0) and the coordinates it is evaluated in (default DOMAIN_PARENT).
   */
  vtkSetClampMacro(AnalyticFunction, int, ANALYTIC_CONSTANT, ANALYTIC_LAMBERTIAN);
  vtkGetMacro(AnalyticFunction, int);
  vtkSetVectorMacro(AnalyticParameters, double, 6);
  void SetAnalyticParameters(double p0, double p1, double p2, double p3, double p4, double p5)
  {
    const double p[6] = { p0, p1, p2, p3, p4, p5 };
    this->SetAnalyticParameters(p);
  }
  vtkGetVectorMacro(AnalyticParameters, double, 6);
  vtkSetClampMacro(AnalyticDomain, int, DOMAIN_PARENT, DOMAIN_TEXTURE);
  vtkGetMacro(AnalyticDomain, int);
  ///@}

  ///@{
  /**
   * Sub-samples per pixel axis (S^2 per pixel, averaged), 1-16. Default 2.
   */
  vtkSetClampMacro(SubSampling, int, 1, 16);
  vtkGetMacro(SubSampling, int);
  ///@}

  ///@{
  /**
   * Largest geometric error allowed, in pixels; 0 (default) = exact. Each element then takes the
   * cheapest pathway whose proven error bound (position, texture coordinates and attributes alike)
   * is below it: linear subdivision into triangles, the bilinear quad of its corners, or the exact
   * Newton inverse map (Core's RenderOptions::max_geometric_error_px).
   */
  vtkSetClampMacro(MaximumGeometricError, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaximumGeometricError, double);
  ///@}

  ///@{
  /**
   * Value of pixels (every channel) no element covers. Default 0.
   */
  vtkSetMacro(BackgroundValue, double);
  vtkGetMacro(BackgroundValue, double);
  ///@}

  ///@{
  /**
   * Worker threads; 0 (default) = all cores. The image does not depend on it.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, VTK_INT_MAX);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /**
   * -1 (default): render every camera. k >= 0: render camera k only; the output still has one
   * block per camera, the others empty (nullptr). For distributing a frame's cameras over
   * processes (dicraster.distribute): camera k's image, its truth and its noise seed
   * sensorSeed(SensorSeed, f, k) are those of a render of every camera. k beyond the last
   * camera is an error.
   */
  vtkSetClampMacro(ActiveCamera, int, -1, VTK_INT_MAX);
  vtkGetMacro(ActiveCamera, int);
  ///@}

  ///@{
  /**
   * Adds the depth, element_id, mesh_id and displacement_px arrays. Default off.
   */
  vtkSetMacro(OutputTruthArrays, bool);
  vtkGetMacro(OutputTruthArrays, bool);
  vtkBooleanMacro(OutputTruthArrays, bool);
  ///@}

  ///@{
  /**
   * Skips elements whose normal faces away from the camera everywhere. Default off, because a
   * simulation's surface is often open (a plate, a shell, one side of a specimen) and seen from
   * behind it must still render; culling only speeds up closed surfaces. The front side is the
   * one from which the element's nodes run counter-clockwise (VTK's outward normal).
   */
  vtkSetMacro(CullBackFaces, bool);
  vtkGetMacro(CullBackFaces, bool);
  vtkBooleanMacro(CullBackFaces, bool);
  ///@}

  ///@{
  /**
   * Leave out cells DICRaster cannot render (with one warning giving their number) instead of
   * failing. Default off.
   */
  vtkSetMacro(SkipUnsupportedCells, bool);
  vtkGetMacro(SkipUnsupportedCells, bool);
  vtkBooleanMacro(SkipUnsupportedCells, bool);
  ///@}

  ///@{
  /**
   * Refuse to render (an error, empty output) when EstimateMemory() exceeds this many bytes;
   * 0 (default) = no limit.
   */
  vtkSetClampMacro(MemoryBudget, vtkTypeInt64, 0, VTK_TYPE_INT64_MAX);
  vtkGetMacro(MemoryBudget, vtkTypeInt64);
  ///@}

  ///@{
  /**
   * Camera sensor model (Core's dicraster/sensor_model.hpp), applied to every camera's image
   * after the resolve, per time step, in this order: a Gaussian point spread of
   * SensorPSFSigma pixels (mirror edges); conversion to photo-electrons with the gain
   * SensorElectronsPerUnit (electrons per rendered unit), or SensorFullWellElectrons /
   * SensorInputFullScale (the rendered value that fills the well); Poisson shot noise
   * (SensorShotNoise); saturation at SensorFullWellElectrons (0 = no limit); Gaussian read noise
   * of SensorReadNoiseElectrons (standard deviation, electrons); back to rendered units, times
   * SensorDNPerUnit plus SensorBlackLevel (grey levels); and with SensorBitDepth 8-16 rounding
   * and clamping to [0, 2^bits - 1] (0 = no quantisation). Shot noise, read noise and a full well
   * need a gain. Every stage is off by default (0, off, DN per unit 1), and with all of them off
   * the filter does not touch the image: it stays the ideal one bit for bit. The truth arrays are
   * never changed.
   *
   * Noise is seeded: camera c of frame f draws from Core's sensorSeed(SensorSeed, f, c), where f
   * is the index of the rendered time in the input's TIME_STEPS (0 without time steps), so a
   * sequence is reproducible image by image and rendering frames in another order, or only some
   * of them, gives the same bits. A bad value (negative, non-finite, a bit depth of 1-7 or above
   * 16, a missing or doubled gain) is an error naming the property, and no output.
   */
  vtkSetMacro(SensorPSFSigma, double);
  vtkGetMacro(SensorPSFSigma, double);
  vtkSetMacro(SensorElectronsPerUnit, double);
  vtkGetMacro(SensorElectronsPerUnit, double);
  vtkSetMacro(SensorInputFullScale, double);
  vtkGetMacro(SensorInputFullScale, double);
  vtkSetMacro(SensorFullWellElectrons, double);
  vtkGetMacro(SensorFullWellElectrons, double);
  vtkSetMacro(SensorShotNoise, bool);
  vtkGetMacro(SensorShotNoise, bool);
  vtkBooleanMacro(SensorShotNoise, bool);
  vtkSetMacro(SensorReadNoiseElectrons, double);
  vtkGetMacro(SensorReadNoiseElectrons, double);
  vtkSetMacro(SensorDNPerUnit, double);
  vtkGetMacro(SensorDNPerUnit, double);
  vtkSetMacro(SensorBlackLevel, double);
  vtkGetMacro(SensorBlackLevel, double);
  vtkSetMacro(SensorBitDepth, int);
  vtkGetMacro(SensorBitDepth, int);
  vtkSetMacro(SensorSeed, vtkTypeInt64);
  vtkGetMacro(SensorSeed, vtkTypeInt64);
  ///@}

  /**
   * Whether any sensor stage is on (any Sensor* setting other than its default, SensorSeed
   * aside): with none, the images are the ideal ones.
   */
  bool GetSensorModelEnabled();

  /**
   * Eq. 37's estimate (Core's dicraster::estimateMemory), in bytes, of the memory one update
   * needs: the scene's arrays and one job's prepared geometry, every camera's image of the frame
   * plus the one being converted (the largest; with the truth arrays when OutputTruthArrays is
   * on), NumberOfThreads workers' tile buffers in each camera's renderer, and what the filter
   * keeps between updates: those renderers with their buffers, the converted texture (counted
   * with the scene) and the prepared geometry of meshes that stayed the same (per camera;
   * counted as it is now, so it grows once a static mesh has been seen twice). One update
   * renders one frame, so a time sequence rendered update by update (as
   * dicraster.render_sequence does) needs the same at any length. Brings the inputs up to date
   * (without rendering) to see the mesh and texture; returns -1 with an error when they cannot be
   * converted (the error RequestData would report). The parts are kept for the getters below.
   */
  vtkTypeInt64 EstimateMemory();
  ///@{
  /**
   * The parts of the last EstimateMemory(): geometry (scene arrays + prepared elements and
   * bins, the kept static meshes included), frames (the images held), per-thread buffers (one
   * worker's in every camera's renderer), and the worker count they multiply.
   */
  vtkGetMacro(EstimatedGeometryMemory, vtkTypeInt64);
  vtkGetMacro(EstimatedFramesMemory, vtkTypeInt64);
  vtkGetMacro(EstimatedPerThreadMemory, vtkTypeInt64);
  vtkGetMacro(EstimatedThreads, int);
  ///@}

  /**
   * The memory this machine can still give a render, in bytes (Core's dicraster::availableMemory:
   * /proc/meminfo's MemAvailable, lowered to the room under this process's cgroup memory limits),
   * or -1 where it cannot be read. RequestData refuses (an error naming the numbers, the camera
   * and what to lower; no output) an update whose estimate exceeds it.
   */
  static vtkTypeInt64 GetAvailableMemory();

  ///@{
  /**
   * Where the last RequestData spent its time (seconds of steady_clock wall time): converting
   * the cameras, settings, mesh and texture into Core's types; rendering in Core (each rendered
   * camera's Renderer, built when needed, and its render, summed over the cameras); and making
   * the output images (the sensor model, and Core's buffers turned upside down in place and
   * handed to the vtkImageData arrays, the truth arrays computed).
   * The rest of an Update() is the pipeline's own. All 0 before the first update; a failed
   * update keeps what it measured before it stopped.
   */
  vtkGetMacro(LastConversionSeconds, double);
  vtkGetMacro(LastRenderSeconds, double);
  vtkGetMacro(LastOutputSeconds, double);
  ///@}

  /**
   * The "Camera Rig" output (port 1), GetOutputDataObject(1) as a vtkPolyData.
   */
  vtkPolyData* GetCameraRigOutput();

  /**
   * Accounts for the cameras' modification times.
   */
  vtkMTimeType GetMTime() override;

protected:
  vtkDICRasterFilter();
  ~vtkDICRasterFilter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  char* DisplacementArrayName = nullptr;
  int Shading = SHADING_ANALYTIC;
  char* NodalArrayName = nullptr;
  char* TextureCoordinatesArrayName = nullptr;
  int TextureInterpolation = CATMULL_ROM;
  int AnalyticFunction = ANALYTIC_CONSTANT;
  double AnalyticParameters[6] = { 1.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
  int AnalyticDomain = DOMAIN_PARENT;
  int SubSampling = 2;
  double MaximumGeometricError = 0.0;
  double BackgroundValue = 0.0;
  int NumberOfThreads = 0;
  int ActiveCamera = -1;
  bool OutputTruthArrays = false;
  bool CullBackFaces = false;
  bool SkipUnsupportedCells = false;
  vtkTypeInt64 MemoryBudget = 0;
  double SensorPSFSigma = 0.0;
  double SensorElectronsPerUnit = 0.0;
  double SensorInputFullScale = 0.0;
  double SensorFullWellElectrons = 0.0;
  bool SensorShotNoise = false;
  double SensorReadNoiseElectrons = 0.0;
  double SensorDNPerUnit = 1.0;
  double SensorBlackLevel = 0.0;
  int SensorBitDepth = 0;
  vtkTypeInt64 SensorSeed = 0;
  vtkTypeInt64 EstimatedGeometryMemory = 0;
  vtkTypeInt64 EstimatedFramesMemory = 0;
  vtkTypeInt64 EstimatedPerThreadMemory = 0;
  int EstimatedThreads = 0;
  double LastConversionSeconds = 0.0;
  double LastRenderSeconds = 0.0;
  double LastOutputSeconds = 0.0;

private:
  vtkDICRasterFilter(const vtkDICRasterFilter&) = delete;
  void operator=(const vtkDICRasterFilter&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
