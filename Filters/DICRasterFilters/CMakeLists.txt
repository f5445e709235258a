# The DICRaster::Filters VTK module (built by vtk_module_build in ../CMakeLists.txt).
set(classes
  vtkDICCamera
  vtkDICRasterFilter)

vtk_module_add_module(DICRaster::Filters
  CLASSES         ${classes}
  PRIVATE_HEADERS vtkDICCameraInternal.h)

# The C++ engine; not part of the module's interface (no Core type appears in a wrapped header).
vtk_module_link(DICRaster::Filters PRIVATE DICRaster::Core)
vtk_module_compile_features(DICRaster::Filters PRIVATE cxx_std_20)
