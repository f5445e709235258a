// vtkDICCamera's OpenCV calibration files (cv::FileStorage YAML), split from vtkDICCamera.cxx.
#include "vtkDICCamera.h"
#include "vtkDICCameraInternal.h"
#include "vtkDICCameraRotation.h"

#include "vtkCamera.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"

#include <dicraster/camera.hpp>
#include <dicraster/distortion.hpp>

#include <opencv2/core.hpp>

#include <unistd.h> // getpid

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iterator>
#include <optional>
#include <system_error>

using dicraster_vtk::Quoted;
using dicraster_vtk::RotationFromVector;
using dicraster_vtk::VectorFromRotation;

bool vtkDICCamera::ReadOpenCVFile(const char* path)
{
  const std::string where = "ReadOpenCVFile: " + Quoted(path) + ": ";
  if (!path || !*path)
  {
    return this->Fail(where + "no file name");
  }
  try
  {
    cv::FileStorage fs;
    if (!fs.open(path, cv::FileStorage::READ))
    {
      return this->Fail(where + "cannot open the file");
    }
    if (!fs.root().isMap())
    {
      return this->Fail(where + "the file holds no keys (empty or truncated?)");
    }
    const auto present = [&](const char* key)
    {
      const cv::FileNode node = fs[key];
      return !node.empty() && !node.isNone();
    };
    // Whether an !!opencv-matrix node may be handed to OpenCV: cv::FileStorage allocates the
    // rows x cols of the header before it reads the data, so a crafted header (or a damaged
    // "rows" key) asked for tens of GB (a fuzz_file_readers finding). Every matrix of a camera
    // file is at most 14 x 3; the header must be that small and the data hold rows x cols values.
    auto bounded = [&](const char* key)
    {
      const cv::FileNode node = fs[key];
      if (!node.isMap())
        return true; // not a matrix node: OpenCV reads at most what the file holds
      const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
      if (!rows.isInt() || !cols.isInt() || !data.isSeq())
        return false;
      const int r = static_cast<int>(rows), c = static_cast<int>(cols);
      return r >= 0 && r <= 16 && c >= 0 && c <= 16 &&
        data.size() == static_cast<std::size_t>(r) * static_cast<std::size_t>(c);
    };
    // A rows x cols matrix, or with `vector` a 1 x rows or rows x 1 one (rows < 0: any length);
    // empty, with the reason in `error`, when absent or malformed.
    auto matrix = [&](const char* key, int rows, int cols, bool vector, std::string& error)
    {
      cv::Mat m, d;
      if (!present(key))
      {
        error = "missing key '" + std::string(key) + "'";
        return d;
      }
      try
      {
        if (bounded(key))
          fs[key] >> m;
      }
      catch (const cv::Exception&)
      {
        m.release(); // a scalar, string or sequence where a matrix belongs: reported below
      }
      const auto is = [](int n, int expected) { return expected < 0 || n == expected; };
      const bool shapeOK = vector
        ? (m.cols == 1 && is(m.rows, rows)) || (m.rows == 1 && is(m.cols, rows))
        : m.rows == rows && m.cols == cols;
      if (m.empty() || !shapeOK || m.channels() != 1 ||
        (m.depth() != CV_64F && m.depth() != CV_32F))
      {
        const std::string shape = !vector ? std::to_string(rows) + "x" + std::to_string(cols)
          : rows < 0                      ? std::string("1xN or Nx1")
                                          : std::to_string(rows) + "x1";
        error = "key '" + std::string(key) + "' is not a " + shape +
          " single-channel floating-point !!opencv-matrix";
        return d;
      }
      m.convertTo(d, CV_64F);
      return d;
    };
    auto integer = [&](const char* key, int& value, std::string& error)
    {
      if (!present(key))
      {
        error = "missing key '" + std::string(key) + "'";
        return false;
      }
      const cv::FileNode node = fs[key];
      if (!node.isInt())
      {
        error = "key '" + std::string(key) + "' is not an integer";
        return false;
      }
      value = static_cast<int>(node);
      return true;
    };

    std::string error;
    int width = 0, height = 0;
    if (!integer("image_width", width, error) || !integer("image_height", height, error))
    {
      return this->Fail(where + error);
    }
    const cv::Mat K = matrix("camera_matrix", 3, 3, false, error);
    if (K.empty())
    {
      return this->Fail(where + error);
    }
    if (K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 || K.at<double>(2, 1) != 0.0 ||
      K.at<double>(2, 2) != 1.0)
    {
      return this->Fail(where + "key 'camera_matrix' is not of the form [fx s cx; 0 fy cy; 0 0 1]");
    }
    std::vector<double> distortion;
    cv::Mat rawDistortion;
    if (present("distortion_coefficients"))
    {
      try
      {
        if (bounded("distortion_coefficients"))
          fs["distortion_coefficients"] >> rawDistortion;
        else
          rawDistortion = cv::Mat(1, 1, CV_8U); // malformed: let matrix() say so
      }
      catch (const cv::Exception&)
      {
        rawDistortion = cv::Mat(1, 1, CV_8U); // malformed: let matrix() say so
      }
    }
    if (!rawDistortion.empty()) // an empty matrix, like an absent key, means no distortion
    {
      const cv::Mat D = matrix("distortion_coefficients", -1, 1, true, error);
      if (D.empty())
      {
        return this->Fail(where + error);
      }
      distortion.assign(D.begin<double>(), D.end<double>());
    }
    double R[9];
    const bool hasR = present("R");
    if (!hasR && !present("rvec"))
    {
      return this->Fail(where + "missing key 'R' (or 'rvec')");
    }
    const cv::Mat Rm = hasR ? matrix("R", 3, 3, false, error) : matrix("rvec", 3, 1, true, error);
    if (Rm.empty())
    {
      return this->Fail(where + error);
    }
    if (hasR)
    {
      std::copy(Rm.begin<double>(), Rm.end<double>(), R);
    }
    else
    {
      const double r[3] = { Rm.at<double>(0), Rm.at<double>(1), Rm.at<double>(2) };
      RotationFromVector(r, R);
    }
    const cv::Mat T = matrix("T", 3, 1, true, error);
    if (T.empty())
    {
      return this->Fail(where + error);
    }
    std::string name;
    const cv::FileNode nameNode = fs["camera_name"];
    if (nameNode.isString())
    {
      name = static_cast<std::string>(nameNode);
    }

    // Validate before touching this camera, so a refused file leaves it as it was.
    dicraster::Intrinsics k;
    k.fx = K.at<double>(0, 0);
    k.fy = K.at<double>(1, 1);
    k.cx = K.at<double>(0, 2);
    k.cy = K.at<double>(1, 2);
    k.skew = K.at<double>(0, 1);
    dicraster::Pose pose;
    for (int i = 0; i < 9; ++i)
    {
      pose.R(i / 3, i % 3) = R[i];
    }
    pose.t = dicraster::Vec3(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    const dicraster::Camera core(width, height, k, pose, dicraster::Distortion(distortion));
    dicraster_vtk::SetFromCoreCamera(this, core);
    if (!name.empty())
    {
      this->SetName(name.c_str());
    }
    this->LastError.clear();
    return true;
  }
  catch (const cv::Exception& e)
  {
    // e.err is the parser's own words with the file and line ("cam.yml(11): Missing , between
    // the elements"); e.msg adds OpenCV's source location, which would only confuse.
    return this->Fail(where + "not a valid cv::FileStorage file: " + e.err);
  }
  catch (const std::exception& e)
  {
    return this->Fail(where + e.what());
  }
}

bool vtkDICCamera::WriteOpenCVFile(const char* path)
{
  const std::string where = "WriteOpenCVFile: " + Quoted(path) + ": ";
  if (!path || !*path)
  {
    return this->Fail(where + "no file name");
  }
  std::string error;
  if (!dicraster_vtk::ToCoreCamera(this, &error))
  {
    return this->Fail(where + "invalid camera: " + error);
  }
  // A hidden name beside the target: rename() is atomic only within one file system, and the
  // leading dot keeps the partial file out of globs such as *.yaml.
  static std::atomic<unsigned> counter{ 0 };
  const std::filesystem::path target(path);
  const std::filesystem::path temporary = target.parent_path() /
    ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
      std::to_string(counter++));
  const auto discard = [&]
  {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
  };
  try
  {
    cv::FileStorage fs;
    if (!fs.open(temporary.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML))
    {
      discard();
      return this->Fail(where + "cannot create " + temporary.string());
    }
    const double* k = this->Intrinsics;
    const cv::Mat K = (cv::Mat_<double>(3, 3) << k[0], k[4], k[2], 0.0, k[1], k[3], 0.0, 0.0, 1.0);
    std::vector<double> d = this->DistortionCoefficients;
    if (d.empty())
    {
      d.assign(5, 0.0); // what OpenCV readers expect for "no distortion"
    }
    fs << "image_width" << this->ImageSize[0] << "image_height" << this->ImageSize[1];
    if (this->Name && *this->Name)
    {
      fs << "camera_name" << std::string(this->Name);
    }
    fs << "camera_matrix" << K;
    fs << "distortion_coefficients" << cv::Mat(static_cast<int>(d.size()), 1, CV_64F, d.data());
    fs << "R" << cv::Mat(3, 3, CV_64F, this->Rotation);
    fs << "T" << cv::Mat(3, 1, CV_64F, this->Translation);
    fs.release();

    // FileStorage does not report write errors (a full disk); reading the file back does.
    cv::FileStorage check(temporary.string(), cv::FileStorage::READ);
    cv::Mat T;
    check["T"] >> T;
    if (!check.isOpened() || T.rows != 3)
    {
      discard();
      return this->Fail(where + "the written file does not read back (disk full?)");
    }
  }
  catch (const cv::Exception& e)
  {
    discard();
    return this->Fail(where + "cannot write: " + e.err);
  }
  std::error_code renamed;
  std::filesystem::rename(temporary, target, renamed);
  if (renamed)
  {
    discard();
    return this->Fail(where + "cannot rename " + temporary.string() + ": " + renamed.message());
  }
  this->LastError.clear();
  return true;
}
