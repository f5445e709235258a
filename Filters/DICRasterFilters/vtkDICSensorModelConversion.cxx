#include "vtkDICSensorModelConversion.h"
#include "vtkDICRasterFilter.h"

#include "vtkDataObject.h"
#include "vtkInformation.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <dicraster/render.hpp>

#include <cmath>
#include <utility>

namespace
{
// Core's parameter names and the filter's properties they come from: Core's messages name the
// former, a VTK user sets the latter.
const std::pair<const char*, const char*> PropertyNames[] = {
  { "psf_sigma_px", "SensorPSFSigma" },
  { "electrons_per_unit", "SensorElectronsPerUnit" },
  { "input_full_scale", "SensorInputFullScale" },
  { "full_well_electrons", "SensorFullWellElectrons" },
  { "read_noise_electrons", "SensorReadNoiseElectrons" },
  { "dn_per_unit", "SensorDNPerUnit" },
  { "black_level", "SensorBlackLevel" },
  { "bit_depth", "SensorBitDepth" },
};

// "read_noise_electrons must ..." -> "SensorReadNoiseElectrons (read_noise_electrons) must ...",
// in one pass so that an inserted name is not matched again.
std::string WithPropertyNames(const std::string& message)
{
  std::string out;
  std::size_t at = 0;
  while (at < message.size())
  {
    std::size_t best = std::string::npos;
    const std::pair<const char*, const char*>* found = nullptr;
    for (const auto& names : PropertyNames)
    {
      const std::size_t p = message.find(names.first, at);
      if (p < best)
      {
        best = p;
        found = &names;
      }
    }
    if (!found)
    {
      out += message.substr(at);
      break;
    }
    out += message.substr(at, best - at);
    out += std::string(found->second) + " (" + found->first + ")";
    at = best + std::string(found->first).size();
  }
  return out;
}
}

namespace dicraster_vtk
{
bool SensorModelEnabled(vtkDICRasterFilter* f)
{
  // `!= 0` rather than `> 0` so that a negative or NaN value counts as on and reaches Core's
  // checks instead of being ignored.
  return f->GetSensorPSFSigma() != 0.0 || f->GetSensorElectronsPerUnit() != 0.0 ||
    f->GetSensorInputFullScale() != 0.0 || f->GetSensorFullWellElectrons() != 0.0 ||
    f->GetSensorShotNoise() || f->GetSensorReadNoiseElectrons() != 0.0 ||
    f->GetSensorDNPerUnit() != 1.0 || f->GetSensorBlackLevel() != 0.0 ||
    f->GetSensorBitDepth() != 0;
}

bool ToCoreSensorModel(
  vtkDICRasterFilter* f, std::optional<dicraster::SensorModel>& model, std::string& error)
{
  model.reset();
  if (!SensorModelEnabled(f))
  {
    return true;
  }
  if (f->GetSensorSeed() < 0)
  {
    error = "sensor model: SensorSeed must be >= 0 (got " + std::to_string(f->GetSensorSeed()) + ")";
    return false;
  }
  dicraster::SensorModel m;
  m.psf_sigma_px = f->GetSensorPSFSigma();
  m.electrons_per_unit = f->GetSensorElectronsPerUnit();
  m.input_full_scale = f->GetSensorInputFullScale();
  m.full_well_electrons = f->GetSensorFullWellElectrons();
  m.shot_noise = f->GetSensorShotNoise();
  m.read_noise_electrons = f->GetSensorReadNoiseElectrons();
  m.dn_per_unit = f->GetSensorDNPerUnit();
  m.black_level = f->GetSensorBlackLevel();
  m.bit_depth = f->GetSensorBitDepth();
  m.seed = static_cast<std::uint64_t>(f->GetSensorSeed());
  // Core checks the parameters when it applies them; a one-pixel image lets it do so before
  // anything is rendered, so that a bad value costs no render and leaves no output.
  dicraster::Image probe;
  probe.width = probe.height = 1;
  probe.values = { 0.0 };
  try
  {
    dicraster::applySensorModel(probe, m);
  }
  catch (const std::exception& e)
  {
    error = WithPropertyNames(e.what());
    return false;
  }
  model = m;
  return true;
}

int SensorFrame(vtkInformation* inputInfo, vtkDataObject* input)
{
  const auto steps = vtkStreamingDemandDrivenPipeline::TIME_STEPS();
  if (!inputInfo || !input || !inputInfo->Has(steps) || inputInfo->Length(steps) == 0)
  {
    return 0;
  }
  // The data's time, else the one requested of the input (an algorithm that does not stamp its
  // output); the nearest step, since a reader snaps the requested time to its steps.
  double t = 0.0;
  if (input->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP()))
  {
    t = input->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP());
  }
  else if (inputInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP()))
  {
    t = inputInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP());
  }
  else
  {
    return 0;
  }
  const double* values = inputInfo->Get(steps);
  const int n = inputInfo->Length(steps);
  int best = 0;
  for (int i = 1; i < n; ++i)
  {
    if (std::abs(values[i] - t) < std::abs(values[best] - t))
    {
      best = i;
    }
  }
  return best;
}

void ApplySensorModel(
  const dicraster::SensorModel& model, int frame, int camera, dicraster::Image& image)
{
  dicraster::SensorModel m = model;
  m.seed = dicraster::sensorSeed(model.seed, frame, camera);
  image = dicraster::applySensorModel(image, m);
}

void PrintSensorModel(vtkDICRasterFilter* f, ostream& os, vtkIndent indent)
{
  os << indent << "SensorPSFSigma: " << f->GetSensorPSFSigma() << "\n";
  os << indent << "SensorElectronsPerUnit: " << f->GetSensorElectronsPerUnit() << "\n";
  os << indent << "SensorInputFullScale: " << f->GetSensorInputFullScale() << "\n";
  os << indent << "SensorFullWellElectrons: " << f->GetSensorFullWellElectrons() << "\n";
  os << indent << "SensorShotNoise: " << (f->GetSensorShotNoise() ? "On" : "Off") << "\n";
  os << indent << "SensorReadNoiseElectrons: " << f->GetSensorReadNoiseElectrons() << "\n";
  os << indent << "SensorDNPerUnit: " << f->GetSensorDNPerUnit() << "\n";
  os << indent << "SensorBlackLevel: " << f->GetSensorBlackLevel() << "\n";
  os << indent << "SensorBitDepth: " << f->GetSensorBitDepth() << "\n";
  os << indent << "SensorSeed: " << f->GetSensorSeed() << "\n";
}
}
