// dicraster-pipeline: a C++ VTK pipeline, reader -> vtkDICRasterFilter -> image writer.
//
//   dicraster-pipeline [options] INPUT OUTPUT_DIR
//   dicraster-pipeline --make-example FILE.vtu
//
// INPUT is a VTU file (vtkXMLUnstructuredGridReader) or an Exodus file (.e, .exo, .g:
// vtkExodusIIReader). The Exodus reader is set up the way vtkDICRasterFilter needs it: every
// nodal variable read, ApplyDisplacements OFF, and the displacement passed as an array
// (--displacement DISP), so that the points stay the reference configuration and the filter knows
// the true displacement; with the reader's default the displacement would be applied to the points
// and, named again, applied twice.
//
// Two cameras (320 x 256 px, a stereo pair 15 degrees apart) look at the centre of the input's
// bounds along their thinnest axis, from the distance at which the bounds fill about 80 % of the
// sensor. The surface is shaded with an analytic checkerboard in each element's parent
// coordinates (2 x 2 squares per element), so the images show the mesh deforming. One 8-bit PNG
// (or 16-bit TIFF with --tiff) per camera and time step: OUTPUT_DIR/<camera>_t<step>.png. Exits
// non-zero with a message when the input cannot be rendered or a camera sees none of it.
//
// --make-example writes a small volume mesh to try it on: a 40 x 24 x 4 plate of 8 x 5 x 1 hex20
// elements (a hex20 boundary gives quad8 faces), with the point array "disp": a 1 % stretch along
// x and a bending deflection along z.

#include "vtkDICCamera.h"
#include "vtkDICRasterFilter.h"

#include <vtkCellType.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkExodusIIReader.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkImageShiftScale.h>
#include <vtkImageWriter.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkTIFFWriter.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
constexpr double kPi = 3.14159265358979323846;

int MakeExample(const std::string& path)
{
  const int nx = 8, ny = 5, nz = 1;
  const double lx = 40.0, ly = 24.0, lz = 4.0;
  const int px = 2 * nx + 1, py = 2 * ny + 1, pz = 2 * nz + 1; // quadratic node grid
  auto id = [&](int i, int j, int k) { return static_cast<vtkIdType>((k * py + j) * px + i); };

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkDoubleArray> disp;
  disp->SetName("disp");
  disp->SetNumberOfComponents(3);
  for (int k = 0; k < pz; ++k)
    for (int j = 0; j < py; ++j)
      for (int i = 0; i < px; ++i)
      {
        const double x = lx * (i / (px - 1.0) - 0.5), y = ly * (j / (py - 1.0) - 0.5);
        const double z = lz * (k / (pz - 1.0) - 1.0); // top face at z = 0
        points->InsertNextPoint(x, y, z);
        const double w = 0.8 * std::cos(kPi * x / lx) * std::cos(kPi * y / ly);
        disp->InsertNextTuple3(0.01 * x, 0.0, w);
      }

  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(disp);
  grid->AllocateExact(nx * ny * nz, 20);
  for (int ez = 0; ez < nz; ++ez)
    for (int ey = 0; ey < ny; ++ey)
      for (int ex = 0; ex < nx; ++ex)
      {
        const int i = 2 * ex, j = 2 * ey, k = 2 * ez;
        // VTK_QUADRATIC_HEXAHEDRON: corners (bottom, top), bottom / top edge midpoints, then the
        // vertical edges' midpoints.
        const std::array<vtkIdType, 20> c = { id(i, j, k), id(i + 2, j, k), id(i + 2, j + 2, k),
          id(i, j + 2, k), id(i, j, k + 2), id(i + 2, j, k + 2), id(i + 2, j + 2, k + 2),
          id(i, j + 2, k + 2), id(i + 1, j, k), id(i + 2, j + 1, k), id(i + 1, j + 2, k),
          id(i, j + 1, k), id(i + 1, j, k + 2), id(i + 2, j + 1, k + 2), id(i + 1, j + 2, k + 2),
          id(i, j + 1, k + 2), id(i, j, k + 1), id(i + 2, j, k + 1), id(i + 2, j + 2, k + 1),
          id(i, j + 2, k + 1) };
        grid->InsertNextCell(VTK_QUADRATIC_HEXAHEDRON, 20, c.data());
      }

  std::filesystem::create_directories(std::filesystem::absolute(path).parent_path());
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(path.c_str());
  if (writer->Write() != 1)
  {
    std::cerr << "dicraster-pipeline: cannot write " << path << "\n";
    return 1;
  }
  std::cout << "wrote " << path << ": " << grid->GetNumberOfCells() << " hex20 cells, "
            << grid->GetNumberOfPoints() << " points, displacement array 'disp'\n";
  return 0;
}

// Camera i of a stereo pair looking at the bounds' centre along their thinnest axis.
vtkSmartPointer<vtkDICCamera> StereoCamera(const double bounds[6], int index)
{
  const int w = 320, h = 256;
  double centre[3], size[3];
  for (int a = 0; a < 3; ++a)
  {
    centre[a] = 0.5 * (bounds[2 * a] + bounds[2 * a + 1]);
    size[a] = bounds[2 * a + 1] - bounds[2 * a];
  }
  const int normal = static_cast<int>(std::min_element(size, size + 3) - size);
  const int right = (normal + 1) % 3, up = (normal + 2) % 3;
  const double extent = std::max(size[right] / w, size[up] / h); // world units per pixel at f = 1
  const double distance = 3.0 * std::max(size[right], size[up]);
  const double f = 0.8 * distance / std::max(extent, 1e-300);
  const double angle = (index == 0 ? -7.5 : 7.5) * kPi / 180.0;

  double eye[3], upv[3] = { 0.0, 0.0, 0.0 };
  for (int a = 0; a < 3; ++a)
    eye[a] = centre[a];
  eye[normal] += distance * std::cos(angle);
  eye[right] += distance * std::sin(angle);
  upv[up] = 1.0;

  auto camera = vtkSmartPointer<vtkDICCamera>::New();
  camera->SetName(index == 0 ? "left" : "right");
  camera->SetImageSize(w, h);
  camera->SetIntrinsics(f, f, (w - 1) / 2.0, (h - 1) / 2.0, 0.0);
  if (!camera->LookAt(eye, centre, upv))
    throw std::runtime_error(std::string("cannot place the camera: ") + camera->GetLastError());
  return camera;
}

struct Options
{
  std::string Input, Output, Displacement;
  bool Tiff = false;
  int SubSampling = 2;
};

void Usage()
{
  std::cerr << "usage: dicraster-pipeline [--displacement NAME] [--sub-sampling S] [--tiff] "
               "INPUT.vtu|INPUT.e OUTPUT_DIR\n"
               "       dicraster-pipeline --make-example FILE.vtu\n";
}

bool EndsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int Run(const Options& opt)
{
  vtkSmartPointer<vtkAlgorithm> reader;
  if (EndsWith(opt.Input, ".vtu"))
  {
    auto xml = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    xml->SetFileName(opt.Input.c_str());
    reader = xml;
  }
  else if (EndsWith(opt.Input, ".e") || EndsWith(opt.Input, ".exo") || EndsWith(opt.Input, ".g"))
  {
    auto exodus = vtkSmartPointer<vtkExodusIIReader>::New();
    exodus->SetFileName(opt.Input.c_str());
    exodus->UpdateInformation();
    exodus->SetAllArrayStatus(vtkExodusIIReader::NODAL, 1);
    exodus->ApplyDisplacementsOff(); // the points stay the reference; the filter applies "DISP"
    reader = exodus;
  }
  else
  {
    std::cerr << "dicraster-pipeline: " << opt.Input << ": expected a .vtu or Exodus file\n";
    return 2;
  }
  if (!std::filesystem::exists(opt.Input))
  {
    std::cerr << "dicraster-pipeline: " << opt.Input << " does not exist\n";
    return 2;
  }

  // Bounds of the reference configuration, for the cameras.
  reader->Update();
  double bounds[6];
  auto* data = reader->GetOutputDataObject(0);
  if (auto* ds = vtkDataSet::SafeDownCast(data))
    ds->GetBounds(bounds);
  else if (auto* mb = vtkCompositeDataSet::SafeDownCast(data))
    mb->GetBounds(bounds);
  else
  {
    std::cerr << "dicraster-pipeline: the reader produced no mesh\n";
    return 1;
  }

  vtkNew<vtkDICRasterFilter> filter;
  filter->SetInputConnection(reader->GetOutputPort());
  filter->AddCamera(StereoCamera(bounds, 0));
  filter->AddCamera(StereoCamera(bounds, 1));
  filter->SetSubSampling(opt.SubSampling);
  filter->SetShading(vtkDICRasterFilter::SHADING_ANALYTIC);
  filter->SetAnalyticFunction(vtkDICRasterFilter::ANALYTIC_CHECKERBOARD);
  filter->SetAnalyticParameters(128.0, 100.0, 1.0, 6.0, 0.0, 0.0);
  filter->SetOutputTruthArrays(true); // element_id tells whether a camera sees the mesh
  if (!opt.Displacement.empty())
    filter->SetDisplacementArrayName(opt.Displacement.c_str());

  filter->UpdateInformation();
  std::vector<double> times;
  vtkInformation* info = filter->GetOutputInformation(0);
  if (info->Has(vtkStreamingDemandDrivenPipeline::TIME_STEPS()))
  {
    const double* t = info->Get(vtkStreamingDemandDrivenPipeline::TIME_STEPS());
    times.assign(t, t + info->Length(vtkStreamingDemandDrivenPipeline::TIME_STEPS()));
  }
  if (times.empty())
    times.push_back(0.0);

  std::filesystem::create_directories(opt.Output);
  for (std::size_t step = 0; step < times.size(); ++step)
  {
    if (!filter->UpdateTimeStep(times[step]))
    {
      std::cerr << "dicraster-pipeline: rendering time " << times[step] << " failed\n";
      return 1;
    }
    vtkMultiBlockDataSet* images = filter->GetOutput();
    for (unsigned int c = 0; c < images->GetNumberOfBlocks(); ++c)
    {
      auto* image = vtkImageData::SafeDownCast(images->GetBlock(c));
      const char* name = images->GetMetaData(c)->Get(vtkCompositeDataSet::NAME());
      auto* ids = vtkIdTypeArray::SafeDownCast(image->GetPointData()->GetArray("element_id"));
      vtkIdType seen = 0;
      for (vtkIdType p = 0; p < ids->GetNumberOfTuples(); ++p)
        seen += ids->GetValue(p) >= 0 ? 1 : 0;
      if (seen == 0)
      {
        std::cerr << "dicraster-pipeline: camera " << name << " sees none of the mesh\n";
        return 1;
      }

      // Intensities are 0-255 here: 8-bit as they are, 16-bit scaled by 257 (255 -> 65535).
      vtkNew<vtkImageData> grey;
      grey->ShallowCopy(image);
      grey->GetPointData()->SetActiveScalars("intensity");
      vtkNew<vtkImageShiftScale> cast;
      cast->SetInputData(grey);
      cast->ClampOverflowOn();
      cast->SetScale(opt.Tiff ? 257.0 : 1.0);
      cast->SetOutputScalarType(opt.Tiff ? VTK_UNSIGNED_SHORT : VTK_UNSIGNED_CHAR);
      vtkSmartPointer<vtkImageWriter> writer;
      if (opt.Tiff)
        writer = vtkSmartPointer<vtkTIFFWriter>::New();
      else
        writer = vtkSmartPointer<vtkPNGWriter>::New();
      char file[64];
      std::snprintf(file, sizeof file, "%s_t%04zu.%s", name, step, opt.Tiff ? "tif" : "png");
      const std::string path = (std::filesystem::path(opt.Output) / file).string();
      writer->SetInputConnection(cast->GetOutputPort());
      writer->SetFileName(path.c_str());
      writer->Write();
      std::cout << path << ": time " << times[step] << ", " << seen << " of "
                << ids->GetNumberOfTuples() << " pixels show the mesh\n";
    }
  }
  return 0;
}
}

int main(int argc, char* argv[])
{
  try
  {
    Options opt;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc)
          throw std::invalid_argument(arg + " needs a value");
        return argv[++i];
      };
      if (arg == "--make-example")
        return MakeExample(value());
      else if (arg == "--displacement")
        opt.Displacement = value();
      else if (arg == "--sub-sampling")
        opt.SubSampling = std::stoi(value());
      else if (arg == "--tiff")
        opt.Tiff = true;
      else if (arg == "--help" || arg == "-h")
      {
        Usage();
        return 0;
      }
      else if (!arg.empty() && arg[0] == '-')
        throw std::invalid_argument("unknown option " + arg);
      else
        positional.push_back(arg);
    }
    if (positional.size() != 2)
    {
      Usage();
      return 2;
    }
    opt.Input = positional[0];
    opt.Output = positional[1];
    return Run(opt);
  }
  catch (const std::exception& e)
  {
    std::cerr << "dicraster-pipeline: " << e.what() << "\n";
    return 2;
  }
}
