<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <!-- SKELETON: cameras, shading and frame selection come with the full filter. -->
    <SourceProxy name="DICCameraImages"
                 class="vtkDICRasterFilter"
                 label="DIC Camera Images">
      <Documentation
          short_help="Synthetic DIC camera images of a surface mesh."
          long_help="Renders synthetic digital-image-correlation camera images of a finite-element surface mesh.">
        Renders one synthetic camera image per calibrated camera of the input surface mesh
        (tri3, tri6, quad4, quad8 or quad9 cells) with DICRaster's rasteriser. The output is a
        multiblock dataset with one image per camera.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid"/>
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Documentation>The surface mesh to render.</Documentation>
      </InputProperty>

      <IntVectorProperty name="SubSampling"
                         command="SetSubSampling"
                         number_of_elements="1"
                         default_values="2">
        <IntRangeDomain name="range" min="1" max="16"/>
        <Documentation>Sub-samples per pixel axis (S x S per pixel).</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="BackgroundValue"
                            command="SetBackgroundValue"
                            number_of_elements="1"
                            default_values="0.0">
        <Documentation>Value of pixels that no element covers.</Documentation>
      </DoubleVectorProperty>

      <Hints>
        <ShowInMenu category="DIC"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
