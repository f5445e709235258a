/**
 * @class   vtkDICSpeckleSource
 * @brief   A procedural DIC speckle texture: random anti-aliased disks on a uniform background.
 *
 * The output is a w x h x 1 vtkImageData (origin 0, spacing 1) with one-component point scalars
 * named "speckle". Disks are placed uniformly at random (a Boolean model), with diameters drawn
 * uniformly from SpeckleDiameter * [1 - v, 1 + v], v = SpeckleDiameterVariation, so the mean
 * diameter is SpeckleDiameter. Overlapping disks merge, so the number of disks n is chosen from
 * the coverage of a Boolean model, FillFraction = 1 - exp(-n E[a] / A), with E[a] the mean area a
 * disk covers and A the image area (extended by a disk radius on every side so that the borders are
 * as dense as the middle).
 *
 * Edges are anti-aliased: a pixel at distance rho from a disk centre of radius r is covered by
 * clamp(r + 1/2 - rho, 0, 1) (a 1-pixel linear ramp, the area coverage of a straight edge), and
 * disks combine as 1 - prod(1 - c_i), which makes the mean coverage the model's exactly. The grey
 * level is BackgroundLevel + (SpeckleLevel - BackgroundLevel) * coverage, in fractions of full
 * scale, scaled to 0-255 (VTK_UNSIGNED_CHAR), 0-65535 (VTK_UNSIGNED_SHORT) or 0-1 (VTK_DOUBLE).
 *
 * The pattern depends only on the parameters and Seed (std::mt19937_64 with a portable conversion
 * to doubles), so it is the same on every platform and run.
 */
#ifndef vtkDICSpeckleSource_h
#define vtkDICSpeckleSource_h

#include "DICRasterFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"

class DICRASTERFILTERS_EXPORT vtkDICSpeckleSource : public vtkImageAlgorithm
{
public:
  static vtkDICSpeckleSource* New();
  vtkTypeMacro(vtkDICSpeckleSource, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Image size in pixels (width, height), both >= 1. Default 512 x 512.
   */
  vtkSetVector2Macro(Dimensions, int);
  vtkGetVector2Macro(Dimensions, int);
  ///@}

  ///@{
  /**
   * Mean speckle diameter in pixels, > 0. Default 5. DIC practice is 3-5 pixels per speckle in
   * the camera image.
   */
  vtkSetMacro(SpeckleDiameter, double);
  vtkGetMacro(SpeckleDiameter, double);
  ///@}

  ///@{
  /**
   * Relative half-range of the diameters, in [0, 1): diameters are uniform in
   * SpeckleDiameter * [1 - v, 1 + v]. Default 0.25.
   */
  vtkSetMacro(SpeckleDiameterVariation, double);
  vtkGetMacro(SpeckleDiameterVariation, double);
  ///@}

  ///@{
  /**
   * Fraction of the image covered by speckles, in (0, 1). Default 0.5.
   */
  vtkSetMacro(FillFraction, double);
  vtkGetMacro(FillFraction, double);
  ///@}

  ///@{
  /**
   * Random seed; the same seed gives the same pattern. Default 0.
   */
  vtkSetMacro(Seed, int);
  vtkGetMacro(Seed, int);
  ///@}

  ///@{
  /**
   * Grey levels of the background and of the speckles as fractions of full scale, in [0, 1].
   * Defaults 0.9 and 0.1: dark speckles on a light background, short of saturation. Swap them for
   * light speckles on a dark background.
   */
  vtkSetMacro(BackgroundLevel, double);
  vtkGetMacro(BackgroundLevel, double);
  vtkSetMacro(SpeckleLevel, double);
  vtkGetMacro(SpeckleLevel, double);
  ///@}

  ///@{
  /**
   * Scalar type of the output: VTK_UNSIGNED_CHAR (default), VTK_UNSIGNED_SHORT or VTK_DOUBLE.
   */
  vtkSetMacro(OutputScalarType, int);
  vtkGetMacro(OutputScalarType, int);
  void SetOutputScalarTypeToUnsignedChar() { this->SetOutputScalarType(VTK_UNSIGNED_CHAR); }
  void SetOutputScalarTypeToUnsignedShort() { this->SetOutputScalarType(VTK_UNSIGNED_SHORT); }
  void SetOutputScalarTypeToDouble() { this->SetOutputScalarType(VTK_DOUBLE); }
  ///@}

protected:
  vtkDICSpeckleSource();
  ~vtkDICSpeckleSource() override = default;

  int RequestInformation(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int Dimensions[2] = { 512, 512 };
  double SpeckleDiameter = 5.0;
  double SpeckleDiameterVariation = 0.25;
  double FillFraction = 0.5;
  int Seed = 0;
  double BackgroundLevel = 0.9;
  double SpeckleLevel = 0.1;
  int OutputScalarType = VTK_UNSIGNED_CHAR;

private:
  vtkDICSpeckleSource(const vtkDICSpeckleSource&) = delete;
  void operator=(const vtkDICSpeckleSource&) = delete;

  // vtkErrorMacro naming the first bad parameter; false if there is one.
  bool CheckParameters();
};

#endif
