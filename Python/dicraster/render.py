"""render_sequence: every time step x camera of a mesh to image files plus calibration files."""
import math
import os

from vtkmodules.vtkCommonDataModel import vtkDataObject, vtkImageData, vtkMultiBlockDataSet
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm

from .DICRasterFilters import vtkDICCamera, vtkDICRasterFilter
from .images import EXTENSIONS, FORMATS, full_scale_of, grey_range, image_to_numpy, \
    to_grey_levels, write_image
from .progress import progress_bar
from .readers import time_steps_of
from .vtkerrors import ErrorCollector, VTKError

# filter_options keywords that are not simply the snake_case of a vtkDICRasterFilter setter.
ALIASES = {
    "threads": "NumberOfThreads",
    "background": "BackgroundValue",
    "truth_arrays": "OutputTruthArrays",
    "interpolation": "TextureInterpolation",
    "texture_coordinates": "TextureCoordinatesArrayName",
    "tcoords": "TextureCoordinatesArrayName",
    "nodal_array": "NodalArrayName",
}


def _camel(key):
    return ALIASES.get(key) or "".join(part[:1].upper() + part[1:] for part in key.split("_"))


def apply_filter_option(filt, key, value):
    """filt.Set<Key>(value) for a snake_case `key` (ALIASES for the short forms). A string value
    names an enumerator when the filter has one (shading="texture" -> SHADING_TEXTURE,
    texture_interpolation="linear" -> LINEAR, or a Set<Key>To<Value>() method); a tuple goes to a
    vector setter as is, else as separate arguments. Raises TypeError for an option the filter
    does not have or a value it does not take."""
    name = _camel(key)
    setter = getattr(filt, "Set" + name, None)
    if setter is None:
        raise TypeError(f"vtkDICRasterFilter has no option {key!r} (no Set{name})")
    if isinstance(value, str):
        word = value.strip().replace("-", "_").replace(" ", "_")
        to = getattr(filt, f"Set{name}To{_camel(word.lower())}", None)
        if to is not None:
            to()
            return
        parts = "".join("_" + c if c.isupper() else c for c in name).strip("_").upper().split("_")
        # SHADING_TEXTURE for Shading, ANALYTIC_CONSTANT for AnalyticFunction, DOMAIN_PARENT for
        # AnalyticDomain, LINEAR for TextureInterpolation: any run of the setter's words.
        prefixes = ["_".join(parts[i:j]) + "_" for i in range(len(parts))
                    for j in range(len(parts), i, -1)] + [""]
        for constant in (prefix + word.upper() for prefix in prefixes):
            if isinstance(getattr(filt, constant, None), int):
                setter(getattr(filt, constant))
                return
    try:
        setter(value)  # also vtkSetVectorMacro setters, which take the tuple
    except TypeError as e:
        if not isinstance(value, (tuple, list)):
            raise TypeError(f"option {key}={value!r}: {e}") from None
        try:
            setter(*value)
        except TypeError as e:
            raise TypeError(f"option {key}={value!r}: {e}") from None


def _as_algorithm(obj, what):
    if isinstance(obj, vtkAlgorithm):
        return obj, None
    if isinstance(obj, vtkDataObject):
        return None, obj
    raise TypeError(f"{what} must be a VTK algorithm or data object, got {type(obj).__name__}")


def read_texture(path):
    """A texture image file (TIFF, PNG, BMP, JPEG, ...) as a vtkImageData, VTK's convention."""
    from vtkmodules.vtkIOImage import vtkImageReader2Factory

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"texture file not found: {path}")
    reader = vtkImageReader2Factory.CreateImageReader2(path)
    if reader is None:
        raise ValueError(f"{path}: not an image format VTK reads (TIFF, PNG, BMP, JPEG, ...)")
    reader.SetFileName(path)
    errors = ErrorCollector(reader)
    reader.Update()
    errors.raise_if_any(f"cannot read texture {path}")
    img = reader.GetOutput()
    if img is None or img.GetNumberOfPoints() == 0 or img.GetPointData().GetScalars() is None:
        raise ValueError(f"{path}: the texture image is empty")
    return img


def camera_names(cameras):
    """Each camera's Name, or cam0, cam1, ... when a name is missing, left at vtkDICCamera's
    default "camera", or repeated (the files would overwrite each other)."""
    names = [(c.GetName() if hasattr(c, "GetName") else None) or "" for c in cameras]
    names = ["" if n == "camera" else n for n in names]
    if any(not n for n in names) or len(set(names)) != len(names):
        names = [f"cam{i}" for i in range(len(cameras))]
    for n in names:
        if os.sep in n or n in (".", ".."):
            raise ValueError(f"camera name {n!r} cannot be used in a file name")
    return names


def frame_numbers(all_steps, steps):
    """Frame number of each requested time: its index in the source's TIME_STEPS (so a subset
    keeps the numbers of the full sequence), else its index in `steps`."""
    numbers = []
    for k, t in enumerate(steps):
        match = [i for i, s in enumerate(all_steps)
                 if t is not None and math.isclose(s, t, rel_tol=1e-12, abs_tol=1e-12)]
        numbers.append(match[0] if match else k)
    return numbers


def render_sequence(source, cameras, out_dir, time_steps=None, displacement=None, texture=None,
                    subsampling=2, format="tiff", bit_depth=8, scale=None,
                    name_pattern="{camera}_{frame:04d}.{ext}", progress=True, **filter_options):
    """Renders every time step x camera of `source` with vtkDICRasterFilter into image files.

    source       a VTK algorithm (a reader: its TIME_STEPS are rendered) or a mesh data object.
    cameras      vtkDICCamera or a sequence of them.
    out_dir      created if missing.
    time_steps   times to render; None = all of the source's TIME_STEPS (one image per camera
                 when it has none).
    displacement name of the 3-component point array of displacements (None = undeformed).
    texture      None, a vtkImageData, an algorithm producing one (vtkDICSpeckleSource) or an
                 image file path; given, the shading is SHADING_TEXTURE unless filter_options
                 says otherwise.
    format       "tiff", "png" or "bmp" (BMP is 8-bit only), written with VTK's writers.
    bit_depth    8 or 16.
    scale        how intensities become grey levels: with M = 2**bit_depth - 1,
                     g = floor(clamp((I - lo) / (hi - lo), 0, 1) * M + 1/2)
                 where (lo, hi) = (0, full scale) for scale=None, (0, scale) for a number, or the
                 pair given. The full scale is the maximum of the texture's scalar type for an
                 integer texture (255 for 8-bit, 65535 for 16-bit) and 1.0 for a float texture or
                 nodal/analytic shading. So an 8-bit texture keeps its grey levels in an 8-bit
                 file and is multiplied by 65535/255 = 257 in a 16-bit one.
    name_pattern file name per image; fields camera (name), index (camera index), frame (frame
                 number, see frame_numbers), time, ext ("tiff", "png", "bmp").
    progress     a progress bar on stderr (tqdm when installed).
    filter_options  further vtkDICRasterFilter settings, e.g. threads=4, background=0.0,
                 shading="analytic", texture_interpolation="linear" (see apply_filter_option).

    Each camera's calibration is written beside the images as <camera>.yaml
    (vtkDICCamera.WriteOpenCVFile, cv::FileStorage layout). Every file is written under a
    temporary name and renamed when complete. Returns the paths written: the calibration files,
    then the images in frame-major order. Raises ValueError/TypeError for bad arguments and
    VTKError when VTK reports an error while reading or rendering.
    """
    if isinstance(cameras, vtkDICCamera):
        cameras = [cameras]
    cameras = list(cameras)
    if not cameras or not all(isinstance(c, vtkDICCamera) for c in cameras):
        raise TypeError("cameras must be one or more vtkDICCamera")
    fmt = FORMATS.get(str(format).lower())
    if fmt is None:
        raise ValueError(f"unknown image format {format!r} (tiff, png or bmp)")
    if bit_depth not in (8, 16):
        raise ValueError(f"bit depth must be 8 or 16, got {bit_depth!r}")
    if fmt == "bmp" and bit_depth != 8:
        raise ValueError("BMP files are 8-bit: use tiff or png for 16 bits")
    names = camera_names(cameras)

    filt = vtkDICRasterFilter()
    errors = ErrorCollector(filt)
    algorithm, data = _as_algorithm(source, "source")
    if algorithm is not None:
        filt.SetInputConnection(0, algorithm.GetOutputPort())
        errors.watch(algorithm)
        errors.watch(getattr(algorithm, "reader", None))
    else:
        filt.SetInputData(0, data)
    full_scale = 1.0
    if texture is not None:
        if isinstance(texture, (str, os.PathLike)):
            texture = read_texture(texture)
        tex_alg, tex_img = _as_algorithm(texture, "texture")
        if tex_alg is not None:
            errors.watch(tex_alg)
            tex_alg.Update()
            errors.raise_if_any("texture")
            tex_img = tex_alg.GetOutputDataObject(0)
            filt.SetInputConnection(1, tex_alg.GetOutputPort())
        else:
            filt.SetInputData(1, tex_img)
        if not isinstance(tex_img, vtkImageData) or tex_img.GetPointData().GetScalars() is None:
            raise ValueError("the texture must be a vtkImageData with point scalars")
        full_scale = full_scale_of(tex_img.GetScalarType())
        if "shading" not in filter_options:
            filt.SetShading(filt.SHADING_TEXTURE)
    grey_range(scale, full_scale)  # validates `scale` before any rendering
    filt.SetSubSampling(int(subsampling))
    if displacement:
        filt.SetDisplacementArrayName(displacement)
    for key, value in filter_options.items():
        apply_filter_option(filt, key, value)
    for cam in cameras:
        filt.AddCamera(cam)

    all_steps = time_steps_of(filt) if algorithm is not None else []
    errors.raise_if_any("reading the input")
    steps = list(all_steps) if time_steps is None else [float(t) for t in time_steps]
    if not steps:
        steps = [None]
    frames = frame_numbers(all_steps, steps)
    ext = EXTENSIONS[fmt]
    files = {}
    for frame, t in zip(frames, steps):
        for index, name in enumerate(names):
            try:
                file = name_pattern.format(camera=name, index=index, frame=frame,
                                           time=0.0 if t is None else t, ext=ext)
            except (KeyError, IndexError, ValueError) as e:
                raise ValueError(f"bad name_pattern {name_pattern!r}: {e}") from None
            if file in files.values():
                raise ValueError(f"name_pattern {name_pattern!r} gives {file} twice")
            files[(frame, t, index)] = file

    os.makedirs(out_dir, exist_ok=True)
    written = []
    for cam, name in zip(cameras, names):
        path = os.path.join(out_dir, f"{name}.yaml")
        if not cam.WriteOpenCVFile(path):
            raise ValueError(f"camera {name}: {cam.GetLastError()}")
        written.append(path)

    with progress_bar(len(steps) * len(cameras), "rendering", enabled=progress) as bar:
        for frame, t in zip(frames, steps):
            errors.clear()
            ok = filt.UpdateTimeStep(t) if t is not None else filt.Update()
            errors.raise_if_any(f"frame {frame}" + ("" if t is None else f" (time {t:g})"))
            output = filt.GetOutputDataObject(0)
            if (ok == 0 and t is not None) or not isinstance(output, vtkMultiBlockDataSet) \
                    or output.GetNumberOfBlocks() != len(cameras):
                raise VTKError(f"frame {frame}: vtkDICRasterFilter produced no images")
            for index, name in enumerate(names):
                img = output.GetBlock(index)
                if not isinstance(img, vtkImageData):
                    raise VTKError(f"frame {frame}: no image for camera {name}")
                grey = to_grey_levels(image_to_numpy(img, "intensity"), bit_depth, scale,
                                      full_scale)
                path = os.path.join(out_dir, files[(frame, t, index)])
                written.append(write_image(path, grey, fmt))
                bar.update(1)
    errors.close()
    return written
