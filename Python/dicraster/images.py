"""Filter images <-> NumPy, grey-level scaling and image files.

Orientation. vtkDICRasterFilter's images follow VTK's convention: point (i, j) of the
vtkImageData is pixel column i of sensor row h - 1 - j, so that ParaView and VTK's image writers
show them upright. NumPy arrays here follow the sensor (and OpenCV, PIL, imageio): row 0 is the
top of the sensor, so image_to_numpy flips the rows and write_image flips them back.
"""
import os

import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkImageData

FORMATS = {"tiff": "tiff", "tif": "tiff", "png": "png", "bmp": "bmp"}
EXTENSIONS = {"tiff": "tiff", "png": "png", "bmp": "bmp"}


def image_to_numpy(img, array="intensity"):
    """The point-data array `array` of a 2-D vtkImageData as a NumPy array.

    Returns a new (h, w) array for a 1-component array, (h, w, C) otherwise, with row 0 at the
    top of the sensor (VTK's row j = h - 1 - r). Raises TypeError for something other than a 2-D
    vtkImageData and ValueError when the array is missing (naming the arrays present).
    """
    if not isinstance(img, vtkImageData):
        raise TypeError(f"image_to_numpy needs a vtkImageData, got {type(img).__name__}")
    w, h, d = img.GetDimensions()
    if d != 1:
        raise TypeError(f"image_to_numpy needs a 2-D image, got dimensions {w} x {h} x {d}")
    pd = img.GetPointData()
    data = pd.GetArray(array) if array else pd.GetScalars()
    if data is None:
        present = [pd.GetArrayName(k) for k in range(pd.GetNumberOfArrays())]
        raise ValueError(f"image has no point-data array {array!r} (arrays: {present})")
    values = numpy_support.vtk_to_numpy(data)
    if values.shape[0] != w * h:
        raise ValueError(f"array {array!r} has {values.shape[0]} tuples for a {w} x {h} image")
    c = data.GetNumberOfComponents()
    shape = (h, w) if c == 1 else (h, w, c)
    return np.ascontiguousarray(values.reshape(shape)[::-1])


def full_scale_of(scalar_type):
    """The intensity that maps to the brightest grey level by default for a texture of VTK scalar
    type `scalar_type`: the type's maximum for integer types (255 for unsigned char, 65535 for
    unsigned short, ...), 1.0 for float and double (and for None: nodal or analytic shading).
    """
    if scalar_type is None:
        return 1.0
    dtype = np.dtype(numpy_support.get_numpy_array_type(scalar_type))
    if np.issubdtype(dtype, np.integer):
        return float(np.iinfo(dtype).max)
    return 1.0


def grey_range(scale, full_scale):
    """(lo, hi): the intensities mapped to grey level 0 and to the brightest level."""
    if scale is None:
        lo, hi = 0.0, float(full_scale)
    elif np.isscalar(scale):
        lo, hi = 0.0, float(scale)
    else:
        try:
            lo, hi = (float(v) for v in scale)
        except (TypeError, ValueError):
            raise ValueError(f"scale must be None, a number or (lo, hi), got {scale!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        raise ValueError(f"scale maps [{lo}, {hi}] to grey levels: needs finite lo < hi")
    return lo, hi


def to_grey_levels(values, bit_depth=8, scale=None, full_scale=1.0):
    """Intensities -> unsigned integer grey levels.

    With (lo, hi) = grey_range(scale, full_scale) and M = 2**bit_depth - 1:

        g = floor(clamp((I - lo) / (hi - lo), 0, 1) * M + 1/2)

    i.e. lo -> 0, hi -> M, linear in between, clamped outside, rounded to the nearest level (halves
    up). Returns uint8 for bit_depth 8, uint16 for 9 ... 16 (a 12-bit image holds 0 ... 4095 in
    16-bit words, unshifted, as machine-vision cameras deliver it). Raises ValueError for a
    non-finite intensity (which no grey level represents).
    """
    check_bit_depth(bit_depth)
    lo, hi = grey_range(scale, full_scale)
    values = np.asarray(values, dtype=np.float64)
    if not np.all(np.isfinite(values)):
        raise ValueError("image has non-finite intensities; no grey level represents them")
    top = float(2**bit_depth - 1)
    # The formula step by step in one scratch array (the same roundings as the expression), so
    # that a large image costs one temporary copy rather than several.
    g = np.subtract(values, lo)
    np.divide(g, hi - lo, out=g)
    np.clip(g, 0.0, 1.0, out=g)
    np.multiply(g, top, out=g)
    np.add(g, 0.5, out=g)
    np.floor(g, out=g)
    return g.astype(np.uint8 if bit_depth == 8 else np.uint16)


def check_bit_depth(bit_depth):
    if isinstance(bit_depth, bool) or not isinstance(bit_depth, (int, np.integer)) \
            or not 8 <= bit_depth <= 16:
        raise ValueError(f"bit depth must be an integer 8 ... 16, got {bit_depth!r}")


def dn_to_grey(values, bit_depth):
    """The sensor model's output (grey levels already rounded and clamped to [0, 2^bit_depth -
    1] by Core's ADC stage) as uint8 (8 bits) or uint16 (9 ... 16); raises ValueError for a
    value that is not such a level."""
    check_bit_depth(bit_depth)
    values = np.asarray(values, dtype=np.float64)
    top = 2**bit_depth - 1
    if values.size and not (np.all(values == np.floor(values)) and values.min() >= 0
                            and values.max() <= top):
        raise ValueError(f"the sensor model's output is not {bit_depth}-bit grey levels")
    return values.astype(np.uint8 if bit_depth == 8 else np.uint16)


def _writer(fmt, dtype, channels):
    from vtkmodules.vtkIOImage import vtkBMPWriter, vtkPNGWriter, vtkTIFFWriter

    if channels not in (1, 3, 4):
        raise ValueError(f"{fmt.upper()} files hold 1 (grey), 3 (RGB) or 4 (RGBA) channels, "
                         f"the image has {channels}")
    if fmt == "tiff":
        return vtkTIFFWriter()
    if fmt == "png":
        return vtkPNGWriter()
    if fmt == "bmp":
        if dtype != np.uint8 or channels == 4:
            raise ValueError("BMP files are 8-bit grey or RGB: use --format tiff/png for 16 bits")
        return vtkBMPWriter()
    raise ValueError(f"unknown image format {fmt!r} (tiff, png or bmp)")


def numpy_to_image(grey):
    """A (h, w[, C]) array, row 0 = top of sensor, as a vtkImageData in VTK's convention."""
    grey = np.asarray(grey)
    h, w = grey.shape[:2]
    c = 1 if grey.ndim == 2 else grey.shape[2]
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    flat = np.ascontiguousarray(grey[::-1]).reshape(w * h, c) if c > 1 else \
        np.ascontiguousarray(grey[::-1]).reshape(w * h)
    scalars = numpy_support.numpy_to_vtk(flat, deep=1)
    scalars.SetName("intensity")
    img.GetPointData().SetScalars(scalars)
    return img


def temporary_name(path):
    """A name in `path`'s directory that no reader mistakes for the finished file."""
    head, tail = os.path.split(path)
    return os.path.join(head, f".{tail}.{os.getpid()}.tmp")


def write_image(path, grey, fmt):
    """Writes grey levels (uint8 or uint16, (h, w[, C]), row 0 = top) to `path` with VTK's
    TIFF/PNG/BMP writer. The file is written under a temporary name in the same directory and
    renamed when complete, so `path` never holds a partial image."""
    if FORMATS.get(str(fmt).lower()) is None:
        raise ValueError(f"unknown image format {fmt!r} (tiff, png or bmp)")
    fmt = FORMATS[str(fmt).lower()]
    grey = np.asarray(grey)
    if grey.dtype not in (np.uint8, np.uint16):
        raise TypeError(f"write_image needs uint8 or uint16 grey levels, got {grey.dtype}")
    writer = _writer(fmt, grey.dtype, 1 if grey.ndim == 2 else grey.shape[2])
    tmp = temporary_name(path)
    writer.SetFileName(tmp)
    writer.SetInputData(numpy_to_image(grey))
    try:
        writer.Write()
        if writer.GetErrorCode() != 0 or not os.path.isfile(tmp):
            raise OSError(f"cannot write {path} (VTK error code {writer.GetErrorCode()})")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def write_float_tiff(path, values):
    """Writes a (h, w) array (row 0 = top) as a 32-bit float, Deflate-compressed single-channel
    TIFF (what DIC codes, OpenCV's IMREAD_UNCHANGED, MATLAB and ImageJ read), through a
    temporary name like write_image."""
    from vtkmodules.vtkIOImage import vtkTIFFWriter
    from .readers import captured_stderr

    values = np.asarray(values)
    if values.ndim != 2:
        raise ValueError(f"write_float_tiff needs a (h, w) array, got shape {values.shape}")
    writer = vtkTIFFWriter()
    writer.SetCompressionToDeflate()
    tmp = temporary_name(path)
    writer.SetFileName(tmp)
    writer.SetInputData(numpy_to_image(values.astype(np.float32)))
    lines = []
    try:
        with captured_stderr(lines):  # libtiff warns that VTK's Deflate tag is the legacy one
            writer.Write()
        if writer.GetErrorCode() != 0 or not os.path.isfile(tmp):
            raise OSError(f"cannot write {path}: {' '.join(lines) or 'VTK error'}")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
