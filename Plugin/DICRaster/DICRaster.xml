<ServerManagerConfiguration>
  <!-- "DIC Camera Images" (vtkDICCameraImages, a vtkDICRasterFilter whose cameras are built from
       the properties below) and "DIC Speckle Pattern" (vtkDICSpeckleSource), both in the "DIC"
       menu category. Enumeration values are the C++ enums of the classes. -->
  <ProxyGroup name="filters">
    <SourceProxy name="DICCameraImages"
                 class="vtkDICCameraImages"
                 label="DIC Camera Images">
      <Documentation
          short_help="Synthetic DIC camera images of a finite-element surface mesh."
          long_help="Renders the images calibrated digital-image-correlation cameras would record of a deforming finite-element mesh.">
        Renders one synthetic camera image per camera of the input mesh (tri3, tri6, quad4, quad8,
        quad9 surface cells; volume cells contribute their boundary faces) with DICRaster's
        rasteriser, following OpenCV's camera model. The output is a multiblock dataset with one
        image per camera (blocks camera0, camera1), spacing 1, point array "intensity". By default
        a single 2464 x 2056 camera with 3.45 um pixels and a 50 mm lens frames the input's
        bounds. For a stereo pair choose Camera Rig "Stereo" (pose of camera 0 plus stereo angle
        or baseline) or "Calibration Files" (two OpenCV YAML files). To start from the render
        view's camera, set Pose Mode to "View Camera" and copy the view's camera into the Camera
        Position / Focal Point / View Up properties (Examples/ParaView/dic_camera_from_view.py is
        a macro that does it). For a speckle texture connect "DIC Speckle Pattern" or an image
        file opened in ParaView (PNG, TIFF) to the Texture input (Change Input) and set Shading to
        Texture; the mesh needs texture coordinates (e.g. from Texture Map To Plane). The second
        output, "Camera Rig", shows the cameras in the 3-D view: per camera its optical centre,
        optical axis, the rays through the four sensor corners (through the distorted corners for
        a lens with distortion) and the sensor outline, drawn to the depth of the mesh's centre,
        with a camera_id cell array. Examples/ParaView/dic_rig_layout.py is a macro that arranges
        the mesh and the rig in a 3-D view beside one view per camera image.
      </Documentation>
      <OutputPort name="Camera Images" index="0" id="port0"/>
      <OutputPort name="Camera Rig" index="1" id="port1"/>

      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkUnstructuredGrid"/>
          <DataType value="vtkPolyData"/>
          <!-- the common leaf type of a composite mixing unstructured grids and polydata -->
          <DataType value="vtkPointSet"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_vectors" attribute_type="point" number_of_components="3"/>
        <InputArrayDomain name="input_point_arrays" attribute_type="point"/>
        <Documentation>The mesh to render: an unstructured grid, polydata or a composite dataset
          of them (all leaves form one scene).</Documentation>
      </InputProperty>

      <InputProperty name="Texture" command="SetInputConnection" port_index="1"
                     null_on_empty="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <Hints>
          <Optional/>
        </Hints>
        <Documentation>Optional texture image (1 or 3 components, any scalar type) for Shading
          "Texture": the DIC Speckle Pattern source or an image file opened in ParaView. Texture
          coordinate (0, 0) is the image's first point (its lower-left corner when
          displayed).</Documentation>
      </InputProperty>

      <!-- Camera rig -->
      <IntVectorProperty name="CameraRig" command="SetCameraRig" number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Single"/>
          <Entry value="1" text="Stereo"/>
          <Entry value="2" text="Calibration Files"/>
        </EnumerationDomain>
        <Documentation>Single: one camera (camera0). Stereo: camera0 and camera1 with the same
          lens, camera1 to the right of camera0, both looking at the pose's target. Calibration
          Files: the cameras of two OpenCV YAML calibration files (intrinsics, distortion and pose
          properties unused).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="CalibrationFile0" command="SetCalibrationFile0"
                            number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Hints>
          <FileChooser extensions="yaml yml xml json" file_description="OpenCV calibration files"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="CameraRig" value="2"/>
        </Hints>
        <Documentation>OpenCV cv::FileStorage file of camera0 (camera_matrix,
          distortion_coefficients, R or rvec, T, image_width, image_height).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="CalibrationFile1" command="SetCalibrationFile1"
                            number_of_elements="1" default_values="">
        <FileListDomain name="files"/>
        <Hints>
          <FileChooser extensions="yaml yml xml json" file_description="OpenCV calibration files"/>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="CameraRig" value="2"/>
        </Hints>
        <Documentation>OpenCV calibration file of camera1; empty for a single
          camera.</Documentation>
      </StringVectorProperty>

      <!-- Camera intrinsics -->
      <IntVectorProperty name="ImageSize" command="SetImageSize" number_of_elements="2"
                         default_values="2464 2056">
        <IntRangeDomain name="range" min="1 1"/>
        <Documentation>Sensor size in pixels (width, height).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="PixelSizeMillimetres"
                            command="SetPixelSizeMillimetres" number_of_elements="1"
                            default_values="0.00345">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Pixel pitch in millimetres (3.45 um is a common machine-vision
          sensor).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FocalLengthMillimetres"
                            command="SetFocalLengthMillimetres" number_of_elements="1"
                            default_values="50">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Lens focal length in millimetres; fx = fy = focal length / pixel
          size.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="UsePrincipalPoint" command="SetUsePrincipalPoint"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Off: the principal point is the sensor centre ((w - 1) / 2, (h - 1) / 2).
          On: Principal Point.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="PrincipalPoint" command="SetPrincipalPoint"
                            number_of_elements="2" default_values="1231.5 1027.5">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="UsePrincipalPoint" value="1"/>
        </Hints>
        <Documentation>Principal point (cx, cy) in pixels, OpenCV convention (pixel centres at
          integers, row 0 at the top).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Skew" command="SetSkew" number_of_elements="1"
                            default_values="0" panel_visibility="advanced">
        <Documentation>Skew in pixels (OpenCV's camera_matrix(0, 1)).</Documentation>
      </DoubleVectorProperty>

      <!-- Distortion -->
      <DoubleVectorProperty name="Distortion"
                            command="SetDistortion" number_of_elements="5"
                            default_values="0 0 0 0 0">
        <Documentation>Brown-Conrady lens distortion as OpenCV's distCoeffs (k1, k2, p1, p2,
          k3).</Documentation>
      </DoubleVectorProperty>

      <!-- Pose -->
      <IntVectorProperty name="PoseMode" command="SetPoseMode" number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Frame Bounds"/>
          <Entry value="1" text="Look At"/>
          <Entry value="2" text="View Camera"/>
        </EnumerationDomain>
        <Documentation>Frame Bounds: camera0 looks at the centre of the input's bounds along
          their thinnest axis, from the distance at which they fit into the sensor. Look At:
          Position, Focal Point, View Up. View Camera: the Camera Position / Focal Point / View Up
          (/ View Angle) copied from a render view's camera.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="FramingMargin" command="SetFramingMargin"
                            number_of_elements="1" default_values="0.1">
        <DoubleRangeDomain name="range" min="0" max="0.95"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="0"/>
        </Hints>
        <Documentation>Fraction of each half-width of the sensor left free around the framed
          bounds.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Position" command="SetPosition" number_of_elements="3"
                            default_values="0 0 500">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="1"/>
        </Hints>
        <Documentation>Camera0's centre (world units).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FocalPoint" command="SetFocalPoint" number_of_elements="3"
                            default_values="0 0 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="1"/>
        </Hints>
        <Documentation>The point camera0 looks at (the stereo rig's common
          target).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ViewUp" command="SetViewUp" number_of_elements="3"
                            default_values="0 1 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="1"/>
        </Hints>
        <Documentation>Direction that appears upwards in the image.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CameraPosition" command="SetCameraPosition"
                            number_of_elements="3" default_values="0 0 1">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="2"/>
        </Hints>
        <Documentation>A render view camera's position (GetActiveCamera().GetPosition() in the
          Python shell).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CameraFocalPoint" command="SetCameraFocalPoint"
                            number_of_elements="3" default_values="0 0 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="2"/>
        </Hints>
        <Documentation>A render view camera's focal point.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CameraViewUp" command="SetCameraViewUp"
                            number_of_elements="3" default_values="0 1 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="2"/>
        </Hints>
        <Documentation>A render view camera's view up.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="CameraViewAngle" command="SetCameraViewAngle"
                            number_of_elements="1" default_values="30">
        <DoubleRangeDomain name="range" min="0" max="179"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="2"/>
        </Hints>
        <Documentation>A render view camera's (vertical) view angle in degrees, used with Use
          View Angle.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="UseViewAngle" command="SetUseViewAngle" number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="PoseMode" value="2"/>
        </Hints>
        <Documentation>Take the focal length from Camera View Angle (fy = h / (2 tan(angle /
          2))) instead of the lens, so that the image frames what the view
          shows.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Standoff" command="SetStandoff" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>If positive, camera0 is moved along its optical axis to this distance from
          its target (world units).</Documentation>
      </DoubleVectorProperty>

      <!-- Stereo rig -->
      <IntVectorProperty name="StereoSpecification" command="SetStereoSpecification"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Stereo Angle"/>
          <Entry value="1" text="Baseline"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="CameraRig" value="1"/>
        </Hints>
        <Documentation>Whether Stereo Angle or Baseline separates the two
          cameras.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="StereoAngle"
                            command="SetStereoAngle" number_of_elements="1"
                            default_values="20">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="CameraRig" value="1"/>
        </Hints>
        <Documentation>Angle between the two optical axes in degrees.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Baseline" command="SetBaseline" number_of_elements="1"
                            default_values="100">
        <DoubleRangeDomain name="range" min="0"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="CameraRig" value="1"/>
        </Hints>
        <Documentation>Distance between the two camera centres (world units), with Stereo
          Specification "Baseline".</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="StereoSymmetric" command="SetStereoSymmetric"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="CameraRig" value="1"/>
        </Hints>
        <Documentation>On: the cameras straddle the pose at -/+ half the angle (the target stays
          centred in both). Off: camera0 is at the pose, camera1 rotated by the full
          angle.</Documentation>
      </IntVectorProperty>

      <!-- Deformation -->
      <StringVectorProperty name="DisplacementArray" command="SetDisplacementArraySelection"
                            number_of_elements="1" default_values="None">
        <ArrayListDomain name="array_list" attribute_type="Vectors"
                         input_domain_name="input_vectors" none_string="None">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Point array (3 components) of displacements from the points' reference
          position; None renders the mesh as it is.</Documentation>
      </StringVectorProperty>

      <!-- Shading -->
      <IntVectorProperty name="Shading" command="SetShading" number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Nodal"/>
          <Entry value="1" text="Texture"/>
          <Entry value="2" text="Analytic"/>
        </EnumerationDomain>
        <Documentation>Nodal: a point array interpolated by the shape functions. Texture: the
          Texture input at the interpolated texture coordinate. Analytic: a function of the
          parent or texture coordinate (default a constant 1).</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="NodalArray" command="SetNodalArraySelection"
                            number_of_elements="1" default_values="None">
        <ArrayListDomain name="array_list" input_domain_name="input_point_arrays"
                         none_string="None">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Shading" value="0"/>
        </Hints>
        <Documentation>Point array (1-8 components) for Shading "Nodal".</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="AnalyticFunction" command="SetAnalyticFunction"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Constant"/>
          <Entry value="1" text="Linear"/>
          <Entry value="2" text="Quadratic"/>
          <Entry value="3" text="Sinusoidal"/>
          <Entry value="4" text="Checkerboard"/>
          <Entry value="5" text="Lambertian"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Shading" value="2"/>
        </Hints>
        <Documentation>Constant p0; Linear p0 + p1 a + p2 b; Quadratic p0 + p1 a + p2 b + p3 a^2 +
          p4 a b + p5 b^2; Sinusoidal p0 + p1 sin(2 pi (p2 a + p3 b) + p4); Checkerboard p0 + p1
          tanh(sin(pi a / p2) sin(pi b / p2) p3); Lambertian p0 + p1 max(0, n . l), light along
          (p2, p3, p4) in camera axes.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="AnalyticParameters" command="SetAnalyticParameters"
                            number_of_elements="6" argument_is_array="1"
                            default_values="1 0 0 0 0 0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Shading" value="2"/>
        </Hints>
        <Documentation>The analytic function's parameters p0 ... p5.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="AnalyticDomain" command="SetAnalyticDomain"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Parent Coordinates"/>
          <Entry value="1" text="Texture Coordinates"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Shading" value="2"/>
        </Hints>
        <Documentation>(a, b) of the analytic function: the element's parent coordinate (xi, eta)
          or the interpolated texture coordinate (s, t).</Documentation>
      </IntVectorProperty>

      <!-- Texture -->
      <StringVectorProperty name="TextureCoordinatesArray"
                            command="SetTextureCoordinatesArraySelection"
                            number_of_elements="1" default_values="None">
        <ArrayListDomain name="array_list" input_domain_name="input_point_arrays"
                         none_string="None">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Point array of texture coordinates (s, t); None uses the point data's
          active TCoords.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="TextureInterpolation" command="SetTextureInterpolation"
                         number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Nearest"/>
          <Entry value="1" text="Linear"/>
          <Entry value="2" text="Catmull-Rom"/>
          <Entry value="3" text="Mitchell-Netravali"/>
          <Entry value="4" text="Cubic B-Spline"/>
          <Entry value="5" text="Lanczos3"/>
          <Entry value="6" text="Quintic B-Spline"/>
        </EnumerationDomain>
        <Documentation>Texture reconstruction kernel. The B-splines interpolate (the texture is
          prefiltered); Mitchell-Netravali smooths slightly.</Documentation>
      </IntVectorProperty>

      <!-- Sampling -->
      <IntVectorProperty name="SubSampling" command="SetSubSampling" number_of_elements="1"
                         default_values="2">
        <IntRangeDomain name="range" min="1" max="16"/>
        <Documentation>Sub-samples per pixel axis (S x S per pixel, averaged).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MaximumGeometricError" command="SetMaximumGeometricError"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Largest geometric error allowed, in pixels; 0 = exact. Each element takes
          the cheapest pathway whose proven error bound (position and texture coordinates alike)
          is below it: linear triangles, the bilinear quad of its corners, or the exact inverse
          map.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0"/>
        <Documentation>Worker threads, 0 = all cores. The image does not depend on
          it.</Documentation>
      </IntVectorProperty>

      <!-- Output -->
      <DoubleVectorProperty name="BackgroundValue" command="SetBackgroundValue"
                            number_of_elements="1" default_values="0">
        <Documentation>Value of pixels no element covers.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OutputTruthArrays" command="SetOutputTruthArrays"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Adds depth, element_id, mesh_id and displacement_px (the image-plane
          displacement a perfect DIC measures) to each image.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="CullBackFaces" command="SetCullBackFaces"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Skip elements facing away from the camera (closed surfaces
          only).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SkipUnsupportedCells" command="SetSkipUnsupportedCells"
                         number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Leave out cells DICRaster cannot render (with a warning) instead of
          failing.</Documentation>
      </IntVectorProperty>

      <!-- Sensor (vtkDICRasterFilter's Sensor* properties, Core's sensor_model.hpp): applied to
           each image after the resolve, in the order listed; every stage off by default, so the
           images stay the ideal ones. -->
      <DoubleVectorProperty name="SensorPSFSigma" command="SetSensorPSFSigma"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="100"/>
        <Documentation>Gaussian point spread (defocus, diffraction): standard deviation in
          pixels, 0 = off. Mirror-reflected at the image edges.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SensorElectronsPerUnit" command="SetSensorElectronsPerUnit"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Gain: photo-electrons per unit of the rendered intensity (per grey level
          of an 8-bit texture). Shot noise, read noise and a full well need a gain: this, or
          Full Well with Input Full Scale. 0 = not set.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SensorInputFullScale" command="SetSensorInputFullScale"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Instead of the gain: the rendered intensity that fills the well (255 for
          an 8-bit texture's white); the gain is then Full Well / Input Full Scale. 0 = not
          set.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SensorFullWellElectrons" command="SetSensorFullWellElectrons"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Full-well capacity in electrons: brighter pixels saturate. 0 = no
          limit.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SensorShotNoise" command="SetSensorShotNoise"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Poisson photon shot noise on the electron count (needs a
          gain).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SensorReadNoiseElectrons"
                            command="SetSensorReadNoiseElectrons" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Gaussian read noise, standard deviation in electrons (needs a gain).
          0 = off.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SensorDNPerUnit" command="SetSensorDNPerUnit"
                            number_of_elements="1" default_values="1">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Output grey levels (DN) per unit of rendered intensity, e.g. 4095 / 255
          to put an 8-bit texture's range into 12 bits. Must be positive.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SensorBlackLevel" command="SetSensorBlackLevel"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Offset added to the output, in grey levels.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SensorBitDepth" command="SetSensorBitDepth"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="None"/>
          <Entry value="8" text="8-bit"/>
          <Entry value="10" text="10-bit"/>
          <Entry value="12" text="12-bit"/>
          <Entry value="14" text="14-bit"/>
          <Entry value="16" text="16-bit"/>
        </EnumerationDomain>
        <Documentation>ADC quantisation: grey levels rounded to integers and clamped to
          [0, 2^bits - 1]. None keeps the values continuous (any of 8-16 bits can be set from
          Python).</Documentation>
      </IntVectorProperty>
      <IdTypeVectorProperty name="SensorSeed" command="SetSensorSeed" number_of_elements="1"
                            default_values="0">
        <Documentation>Seed of the sensor noise (>= 0; ParaView 5.11 has no range domain for
          64-bit integers, the filter refuses a negative seed). Camera c at time step f draws with Core's
          sensorSeed(seed, f, c), so every image of a sequence is reproducible.</Documentation>
      </IdTypeVectorProperty>

      <PropertyGroup label="Camera rig">
        <Property name="CameraRig"/>
        <Property name="CalibrationFile0"/>
        <Property name="CalibrationFile1"/>
      </PropertyGroup>
      <PropertyGroup label="Camera intrinsics">
        <Property name="ImageSize"/>
        <Property name="PixelSizeMillimetres"/>
        <Property name="FocalLengthMillimetres"/>
        <Property name="UsePrincipalPoint"/>
        <Property name="PrincipalPoint"/>
        <Property name="Skew"/>
      </PropertyGroup>
      <PropertyGroup label="Distortion">
        <Property name="Distortion"/>
      </PropertyGroup>
      <PropertyGroup label="Pose">
        <Property name="PoseMode"/>
        <Property name="FramingMargin"/>
        <Property name="Position"/>
        <Property name="FocalPoint"/>
        <Property name="ViewUp"/>
        <Property name="CameraPosition"/>
        <Property name="CameraFocalPoint"/>
        <Property name="CameraViewUp"/>
        <Property name="CameraViewAngle"/>
        <Property name="UseViewAngle"/>
        <Property name="Standoff"/>
      </PropertyGroup>
      <PropertyGroup label="Stereo rig">
        <Property name="StereoSpecification"/>
        <Property name="StereoAngle"/>
        <Property name="Baseline"/>
        <Property name="StereoSymmetric"/>
      </PropertyGroup>
      <PropertyGroup label="Deformation">
        <Property name="DisplacementArray"/>
      </PropertyGroup>
      <PropertyGroup label="Shading">
        <Property name="Shading"/>
        <Property name="NodalArray"/>
        <Property name="AnalyticFunction"/>
        <Property name="AnalyticParameters"/>
        <Property name="AnalyticDomain"/>
      </PropertyGroup>
      <PropertyGroup label="Texture">
        <Property name="TextureCoordinatesArray"/>
        <Property name="TextureInterpolation"/>
      </PropertyGroup>
      <PropertyGroup label="Sampling">
        <Property name="SubSampling"/>
        <Property name="MaximumGeometricError"/>
        <Property name="NumberOfThreads"/>
      </PropertyGroup>
      <PropertyGroup label="Output">
        <Property name="BackgroundValue"/>
        <Property name="OutputTruthArrays"/>
        <Property name="CullBackFaces"/>
        <Property name="SkipUnsupportedCells"/>
      </PropertyGroup>
      <PropertyGroup label="Sensor">
        <Property name="SensorPSFSigma"/>
        <Property name="SensorElectronsPerUnit"/>
        <Property name="SensorInputFullScale"/>
        <Property name="SensorFullWellElectrons"/>
        <Property name="SensorShotNoise"/>
        <Property name="SensorReadNoiseElectrons"/>
        <Property name="SensorDNPerUnit"/>
        <Property name="SensorBlackLevel"/>
        <Property name="SensorBitDepth"/>
        <Property name="SensorSeed"/>
      </PropertyGroup>

      <Hints>
        <ShowInMenu category="DIC"/>
        <!-- images as images (the default for a multiblock of them would be Outline); the rig's
             lines as lines. Apply shows every port in the active render view, the rig too (a
             <View type="RenderView" port="1"/> hint adds nothing to that, and makes the pipeline
             browser warn that it has no icon for "RenderView"). -->
        <RepresentationType view="RenderView" type="Surface"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <ProxyGroup name="sources">
    <SourceProxy name="DICSpeckleSource"
                 class="vtkDICSpeckleSource"
                 label="DIC Speckle Pattern">
      <Documentation
          short_help="A procedural DIC speckle texture."
          long_help="Random anti-aliased disks on a uniform background, a texture for DIC Camera Images.">
        A grey speckle image (point array "speckle") of random disks with a given mean diameter
        and fill fraction; the same seed gives the same pattern everywhere. Connect it to the
        Texture input of DIC Camera Images. DIC practice is 3-5 camera pixels per speckle.
      </Documentation>
      <IntVectorProperty name="Dimensions" command="SetDimensions" number_of_elements="2"
                         default_values="512 512">
        <IntRangeDomain name="range" min="1 1"/>
        <Documentation>Image size in pixels (width, height).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SpeckleDiameter"
                            command="SetSpeckleDiameter" number_of_elements="1"
                            default_values="5">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Mean speckle diameter in texture pixels.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SpeckleDiameterVariation"
                            command="SetSpeckleDiameterVariation" number_of_elements="1"
                            default_values="0.25">
        <DoubleRangeDomain name="range" min="0" max="0.99"/>
        <Documentation>Diameters are uniform in SpeckleDiameter * [1 - v, 1 + v].</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="FillFraction" command="SetFillFraction"
                            number_of_elements="1" default_values="0.5">
        <DoubleRangeDomain name="range" min="0.01" max="0.99"/>
        <Documentation>Fraction of the image covered by speckles.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Seed" command="SetSeed" number_of_elements="1"
                         default_values="0">
        <Documentation>Random seed; the same seed gives the same pattern.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="BackgroundLevel" command="SetBackgroundLevel"
                            number_of_elements="1" default_values="0.9">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Grey level between the speckles, as a fraction of full
          scale.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SpeckleLevel" command="SetSpeckleLevel"
                            number_of_elements="1" default_values="0.1">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Grey level of the speckles, as a fraction of full scale.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OutputScalarType" command="SetOutputScalarType"
                         number_of_elements="1" default_values="3">
        <EnumerationDomain name="enum">
          <Entry value="3" text="8-bit (0-255)"/>
          <Entry value="5" text="16-bit (0-65535)"/>
          <Entry value="11" text="Float (0-1)"/>
        </EnumerationDomain>
        <Documentation>Scalar type of the image.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="DIC"/>
        <RepresentationType view="RenderView" type="Slice"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
