/**
 * @class   vtkDICRasterFilter
 * @brief   Renders synthetic DIC camera images of a finite-element surface mesh.
 *
 * Input: a vtkUnstructuredGrid or vtkPolyData surface mesh (tri3/tri6/quad4/quad8/quad9 cells).
 * Output: a vtkMultiBlockDataSet with one image per camera.
 *
 * SKELETON: the cameras and render options are stored and validated, but RequestData does not
 * render yet (it produces an empty vtkMultiBlockDataSet); the conversion of the mesh to
 * dicraster::Scene and the call to dicraster::Renderer come in the next issue.
 */
#ifndef vtkDICRasterFilter_h
#define vtkDICRasterFilter_h

#include "DICRasterFiltersModule.h" // for export macro
#include "vtkMultiBlockDataSetAlgorithm.h"

#include <memory> // for std::unique_ptr

class vtkDICCamera;

class DICRASTERFILTERS_EXPORT vtkDICRasterFilter : public vtkMultiBlockDataSetAlgorithm
{
public:
  static vtkDICRasterFilter* New();
  vtkTypeMacro(vtkDICRasterFilter, vtkMultiBlockDataSetAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The cameras rendered, one output image each. A camera is referenced, not copied.
   */
  void AddCamera(vtkDICCamera* camera);
  void RemoveAllCameras();
  int GetNumberOfCameras() const;
  vtkDICCamera* GetCamera(int index) const;
  ///@}

  ///@{
  /**
   * Sub-samples per pixel axis (S^2 per pixel), 1-16. Default 2.
   */
  vtkSetClampMacro(SubSampling, int, 1, 16);
  vtkGetMacro(SubSampling, int);
  ///@}

  ///@{
  /**
   * Value of pixels no element covers. Default 0.
   */
  vtkSetMacro(BackgroundValue, double);
  vtkGetMacro(BackgroundValue, double);
  ///@}

  /**
   * Accounts for the cameras' modification times.
   */
  vtkMTimeType GetMTime() override;

protected:
  vtkDICRasterFilter();
  ~vtkDICRasterFilter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int SubSampling = 2;
  double BackgroundValue = 0.0;

private:
  vtkDICRasterFilter(const vtkDICRasterFilter&) = delete;
  void operator=(const vtkDICRasterFilter&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
