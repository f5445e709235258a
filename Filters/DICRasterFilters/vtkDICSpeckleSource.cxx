#include "vtkDICSpeckleSource.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

vtkStandardNewMacro(vtkDICSpeckleSource);

namespace
{
constexpr double kPi = 3.14159265358979323846;

// std::uniform_real_distribution differs between standard libraries; 53 random bits do not.
double Uniform(std::mt19937_64& rng)
{
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Area covered by one anti-aliased disk of radius r: the integral of clamp(r + 1/2 - rho, 0, 1).
double CoveredArea(double r)
{
  return r >= 0.5 ? kPi * r * r + kPi / 12.0 : kPi * std::pow(r + 0.5, 3) / 3.0;
}
}

vtkDICSpeckleSource::vtkDICSpeckleSource()
{
  this->SetNumberOfInputPorts(0);
}

bool vtkDICSpeckleSource::CheckParameters()
{
  if (this->Dimensions[0] < 1 || this->Dimensions[1] < 1)
  {
    vtkErrorMacro("Dimensions " << this->Dimensions[0] << " x " << this->Dimensions[1]
                                << " must be at least 1 x 1");
    return false;
  }
  if (!(std::isfinite(this->SpeckleDiameter) && this->SpeckleDiameter > 0.0))
  {
    vtkErrorMacro("SpeckleDiameter = " << this->SpeckleDiameter
                                       << " must be a positive number of pixels");
    return false;
  }
  if (!(this->SpeckleDiameterVariation >= 0.0 && this->SpeckleDiameterVariation < 1.0))
  {
    vtkErrorMacro(
      "SpeckleDiameterVariation = " << this->SpeckleDiameterVariation << " must be in [0, 1)");
    return false;
  }
  if (!(this->FillFraction > 0.0 && this->FillFraction < 1.0))
  {
    vtkErrorMacro("FillFraction = " << this->FillFraction << " must be in (0, 1)");
    return false;
  }
  if (!(this->BackgroundLevel >= 0.0 && this->BackgroundLevel <= 1.0) ||
    !(this->SpeckleLevel >= 0.0 && this->SpeckleLevel <= 1.0))
  {
    vtkErrorMacro("BackgroundLevel = " << this->BackgroundLevel << " and SpeckleLevel = "
                                       << this->SpeckleLevel << " must be in [0, 1]");
    return false;
  }
  if (this->OutputScalarType != VTK_UNSIGNED_CHAR &&
    this->OutputScalarType != VTK_UNSIGNED_SHORT && this->OutputScalarType != VTK_DOUBLE)
  {
    vtkErrorMacro("OutputScalarType = " << this->OutputScalarType
                                        << " must be VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT or "
                                           "VTK_DOUBLE");
    return false;
  }
  return true;
}

int vtkDICSpeckleSource::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->CheckParameters())
  {
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int extent[6] = { 0, this->Dimensions[0] - 1, 0, this->Dimensions[1] - 1, 0, 0 };
  const double origin[3] = { 0.0, 0.0, 0.0 };
  const double spacing[3] = { 1.0, 1.0, 1.0 };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, this->OutputScalarType, 1);
  return 1;
}

int vtkDICSpeckleSource::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->CheckParameters())
  {
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkImageData* output = vtkImageData::GetData(outInfo);
  const int w = this->Dimensions[0], h = this->Dimensions[1];

  // Radii uniform in r0 [1 - v, 1 + v]; E[covered area] by the midpoint rule on that interval.
  const double r0 = 0.5 * this->SpeckleDiameter, v = this->SpeckleDiameterVariation;
  constexpr int kQuadrature = 256;
  double meanArea = 0.0;
  for (int i = 0; i < kQuadrature; ++i)
  {
    meanArea += CoveredArea(r0 * (1.0 + v * (2.0 * (i + 0.5) / kQuadrature - 1.0)));
  }
  meanArea /= kQuadrature;

  // Disks centred up to `reach` outside the pixel centres still cover some pixel, so they are
  // placed over the extended domain to keep the density uniform up to the borders.
  const double reach = r0 * (1.0 + v) + 0.5;
  const double spanX = (w - 1) + 2.0 * reach, spanY = (h - 1) + 2.0 * reach;
  const double density = -std::log1p(-this->FillFraction) / meanArea;
  const auto disks = static_cast<std::uint64_t>(std::llround(density * spanX * spanY));

  // uncovered[p] = prod_i (1 - c_i(p)): the chance that p is in no disk.
  std::vector<double> uncovered(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 1.0);
  std::mt19937_64 rng(static_cast<std::uint64_t>(static_cast<std::uint32_t>(this->Seed)));
  const std::uint64_t progressStep = std::max<std::uint64_t>(disks / 50, 1);
  for (std::uint64_t k = 0; k < disks; ++k)
  {
    if (k % progressStep == 0)
    {
      this->UpdateProgress(0.95 * static_cast<double>(k) / static_cast<double>(disks));
      if (this->GetAbortExecute())
      {
        return 0;
      }
    }
    const double x0 = -reach + spanX * Uniform(rng);
    const double y0 = -reach + spanY * Uniform(rng);
    const double r = r0 * (1.0 + v * (2.0 * Uniform(rng) - 1.0));
    const double outer = r + 0.5;
    const int i0 = std::max(0, static_cast<int>(std::ceil(x0 - outer)));
    const int i1 = std::min(w - 1, static_cast<int>(std::floor(x0 + outer)));
    const int j0 = std::max(0, static_cast<int>(std::ceil(y0 - outer)));
    const int j1 = std::min(h - 1, static_cast<int>(std::floor(y0 + outer)));
    for (int j = j0; j <= j1; ++j)
    {
      const double dy = j - y0;
      double* row = uncovered.data() + static_cast<std::size_t>(j) * w;
      for (int i = i0; i <= i1; ++i)
      {
        const double dx = i - x0;
        const double coverage = std::clamp(outer - std::sqrt(dx * dx + dy * dy), 0.0, 1.0);
        row[i] *= 1.0 - coverage;
      }
    }
  }

  int extent[6] = { 0, w - 1, 0, h - 1, 0, 0 };
  output->SetExtent(extent);
  output->SetOrigin(0.0, 0.0, 0.0);
  output->SetSpacing(1.0, 1.0, 1.0);
  output->AllocateScalars(this->OutputScalarType, 1);
  vtkDataArray* scalars = output->GetPointData()->GetScalars();
  scalars->SetName("speckle");

  const double background = this->BackgroundLevel, contrast = this->SpeckleLevel - background;
  const std::size_t count = uncovered.size();
  const auto level = [&](std::size_t p) { return background + contrast * (1.0 - uncovered[p]); };
  switch (this->OutputScalarType)
  {
    case VTK_UNSIGNED_CHAR:
    {
      auto* out = static_cast<unsigned char*>(scalars->GetVoidPointer(0));
      for (std::size_t p = 0; p < count; ++p)
      {
        out[p] = static_cast<unsigned char>(std::lround(255.0 * std::clamp(level(p), 0.0, 1.0)));
      }
      break;
    }
    case VTK_UNSIGNED_SHORT:
    {
      auto* out = static_cast<unsigned short*>(scalars->GetVoidPointer(0));
      for (std::size_t p = 0; p < count; ++p)
      {
        out[p] =
          static_cast<unsigned short>(std::lround(65535.0 * std::clamp(level(p), 0.0, 1.0)));
      }
      break;
    }
    default:
    {
      auto* out = static_cast<double*>(scalars->GetVoidPointer(0));
      for (std::size_t p = 0; p < count; ++p)
      {
        out[p] = level(p);
      }
    }
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkDICSpeckleSource::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Dimensions: " << this->Dimensions[0] << " x " << this->Dimensions[1] << "\n";
  os << indent << "SpeckleDiameter: " << this->SpeckleDiameter << "\n";
  os << indent << "SpeckleDiameterVariation: " << this->SpeckleDiameterVariation << "\n";
  os << indent << "FillFraction: " << this->FillFraction << "\n";
  os << indent << "Seed: " << this->Seed << "\n";
  os << indent << "BackgroundLevel: " << this->BackgroundLevel << "\n";
  os << indent << "SpeckleLevel: " << this->SpeckleLevel << "\n";
  os << indent << "OutputScalarType: " << this->OutputScalarType << "\n";
}
