paraview_add_plugin(DICRaster
  VERSION            "${PROJECT_VERSION}"
  MODULES            DICRaster::Filters
  SERVER_MANAGER_XML DICRaster.xml)
