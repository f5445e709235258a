# The DICRaster::Filters module (built by vtk_module_build in ../CMakeLists.txt).
# One list per area so that each can grow without touching the others.
set(camera_classes         # cameras, calibration files, speckle textures
  vtkDICCamera
  vtkDICSpeckleSource)
set(filter_classes         # the rasteriser filter and its VTK -> Core conversion
  vtkDICRasterFilter)
set(paraview_classes       # ParaView-facing convenience classes (stereo set-up from the GUI)
  vtkDICCameraImages)
set(private_sources        # non-wrapped .cxx files
  vtkDICCameraOpenCV.cxx
  vtkDICCameraRigConversion.cxx
  vtkDICImageConversion.cxx
  vtkDICSceneConversion.cxx
  vtkDICSensorModelConversion.cxx)
set(private_headers
  vtkDICCameraInternal.h
  vtkDICCameraRigConversion.h
  vtkDICCameraRotation.h
  vtkDICImageConversion.h
  vtkDICSceneConversion.h
  vtkDICSensorModelConversion.h)

vtk_module_add_module(DICRaster::Filters
  CLASSES         ${camera_classes} ${filter_classes} ${paraview_classes}
  SOURCES         ${private_sources}
  PRIVATE_HEADERS ${private_headers})

# The C++ engine; not part of the module's interface (no Core type appears in a wrapped header).
vtk_module_link(DICRaster::Filters PRIVATE DICRaster::Core)
# cv::FileStorage reads and writes the OpenCV calibration files (vtkDICCamera); private, like Core.
find_package(OpenCV REQUIRED COMPONENTS core)
vtk_module_link(DICRaster::Filters PRIVATE opencv_core)
vtk_module_compile_features(DICRaster::Filters PRIVATE cxx_std_20)
