// vtkDICRasterFilter's Sensor* settings -> Core's dicraster::SensorModel, and its application to
// each rendered image; used inside DICRaster::Filters only (Core types never appear in a wrapped
// header).
#ifndef vtkDICSensorModelConversion_h
#define vtkDICSensorModelConversion_h

#include "vtkIndent.h" // also ostream

#include <dicraster/sensor_model.hpp>

#include <optional>
#include <string>

class vtkDataObject;
class vtkDICRasterFilter;
class vtkInformation;

namespace dicraster_vtk
{
// Whether any stage is on (the seed aside).
bool SensorModelEnabled(vtkDICRasterFilter* filter);

// The filter's model, checked by Core, or nullopt when every stage is off (the images are then
// left untouched, not even copied). Returns false with `error` (Core's message, naming the
// filter's property) for a value Core refuses.
bool ToCoreSensorModel(
  vtkDICRasterFilter* filter, std::optional<dicraster::SensorModel>& model, std::string& error);

// The frame number of the rendered data: the index of its time (DATA_TIME_STEP) in the input's
// TIME_STEPS (`inputInfo`), 0 without time steps.
int SensorFrame(vtkInformation* inputInfo, vtkDataObject* input);

// Applies `model` to `image` with the seed of (frame, camera): sensorSeed(model.seed, ...).
void ApplySensorModel(
  const dicraster::SensorModel& model, int frame, int camera, dicraster::Image& image);

void PrintSensorModel(vtkDICRasterFilter* filter, ostream& os, vtkIndent indent);
}

#endif
