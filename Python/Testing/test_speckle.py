"""vtkDICSpeckleSource: determinism, coverage against the requested fill fraction, speckle size
measured by counting connected speckles, scalar types, anti-aliasing and parameter errors."""
import math

import numpy as np
import pytest
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.util.vtkConstants import (VTK_DOUBLE, VTK_STRING, VTK_UNSIGNED_CHAR,
                                          VTK_UNSIGNED_SHORT)

from dicraster.DICRasterFilters import vtkDICSpeckleSource

try:
    from scipy import ndimage
except ImportError:  # pragma: no cover - scipy is optional
    ndimage = None


def speckle(w=256, h=192, diameter=5.0, fill=0.5, seed=0, scalar_type=VTK_DOUBLE,
            background=1.0, level=0.0, variation=None):
    source = vtkDICSpeckleSource()
    source.SetDimensions(w, h)
    source.SetSpeckleDiameter(diameter)
    source.SetFillFraction(fill)
    source.SetSeed(seed)
    source.SetOutputScalarType(scalar_type)
    source.SetBackgroundLevel(background)
    source.SetSpeckleLevel(level)
    if variation is not None:
        source.SetSpeckleDiameterVariation(variation)
    source.Update()
    return source.GetOutput()


def pixels(image):
    """(h, w) array; VTK point (i, j) is column i of row j."""
    w, h, _ = image.GetDimensions()
    return vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w)


def coverage(image):
    """Fraction of each pixel covered, from grey levels with background 1 and speckles 0."""
    return 1.0 - pixels(image).astype(float)


def test_output_layout():
    image = speckle(w=64, h=48, scalar_type=VTK_UNSIGNED_CHAR)
    assert image.GetDimensions() == (64, 48, 1)
    assert image.GetOrigin() == (0.0, 0.0, 0.0) and image.GetSpacing() == (1.0, 1.0, 1.0)
    scalars = image.GetPointData().GetScalars()
    assert scalars.GetName() == "speckle" and scalars.GetNumberOfComponents() == 1


def test_same_seed_same_pattern_other_seed_other_pattern():
    a, b = pixels(speckle(seed=11)), pixels(speckle(seed=11))
    assert np.array_equal(a, b)
    c = pixels(speckle(seed=12))
    assert np.mean(a != c) > 0.3
    # A fresh source, not a cached output, gives the same image.
    source = vtkDICSpeckleSource()
    source.SetDimensions(256, 192)
    source.SetSpeckleDiameter(5.0)
    source.SetSeed(11)
    source.SetOutputScalarTypeToDouble()
    source.SetBackgroundLevel(1.0)
    source.SetSpeckleLevel(0.0)
    source.Update()
    assert np.array_equal(pixels(source.GetOutput()), a)


@pytest.mark.parametrize("fill", [0.1, 0.3, 0.5, 0.7, 0.9])
@pytest.mark.parametrize("diameter", [3.0, 8.0])
def test_fill_fraction(fill, diameter):
    achieved = coverage(speckle(w=512, h=512, diameter=diameter, fill=fill, seed=5)).mean()
    assert abs(achieved - fill) < 0.02, (fill, diameter, achieved)


def test_fill_fraction_counts_overlap():
    # Without the overlap correction 0.7 would give 1 - exp(-0.7) = 0.50.
    achieved = coverage(speckle(w=512, h=512, fill=0.7)).mean()
    assert achieved > 0.68


def test_borders_as_dense_as_the_middle():
    c = coverage(speckle(w=400, h=400, diameter=6.0, fill=0.5, seed=2))
    border = np.concatenate([c[:4].ravel(), c[-4:].ravel(), c[:, :4].ravel(), c[:, -4:].ravel()])
    assert abs(border.mean() - 0.5) < 0.05, border.mean()


def label(mask):
    """Connected components (4-neighbour): scipy if present, else a flood fill."""
    if ndimage is not None:
        labels, count = ndimage.label(mask)
        return labels, count
    labels = np.zeros(mask.shape, dtype=int)
    count = 0
    for start in zip(*np.nonzero(mask)):
        if labels[start]:
            continue
        count += 1
        stack = [start]
        labels[start] = count
        while stack:
            y, x = stack.pop()
            for ny, nx in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
                if 0 <= ny < mask.shape[0] and 0 <= nx < mask.shape[1] and mask[ny, nx] \
                        and not labels[ny, nx]:
                    labels[ny, nx] = count
                    stack.append((ny, nx))
    return labels, count


@pytest.mark.parametrize("diameter", [4.0, 7.0, 12.0])
def test_mean_diameter_by_counting(diameter):
    # Sparse speckles hardly overlap: each connected blob is one disk. Its area at the 50 %
    # coverage contour is pi r^2, so sqrt(4 area / pi) is its diameter; with the diameters uniform
    # in d [0.75, 1.25] the mean of that is d within a percent.
    c = coverage(speckle(w=600, h=600, diameter=diameter, fill=0.04, seed=9))
    labels, count = label(c >= 0.5)
    assert count > 50
    sizes = np.bincount(labels.ravel())[1:]
    # Drop blobs cut by the border and the few merged pairs.
    border = set(np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])))
    keep = [i for i in range(count) if (i + 1) not in border]
    sizes = sizes[keep]
    sizes = sizes[sizes < 2.2 * math.pi * diameter ** 2 / 4]
    measured = np.mean(np.sqrt(4 * sizes / math.pi))
    assert abs(measured - diameter) < 0.07 * diameter, (measured, diameter)


def test_variation_zero_gives_equal_disks():
    c = coverage(speckle(w=400, h=400, diameter=9.0, fill=0.03, seed=4, variation=0.0))
    labels, count = label(c >= 0.5)
    sizes = np.bincount(labels.ravel())[1:]
    typical = np.median(sizes)
    assert abs(typical - math.pi * 4.5 ** 2) < 0.1 * math.pi * 4.5 ** 2


@pytest.mark.parametrize("scalar_type,dtype,full", [
    (VTK_UNSIGNED_CHAR, np.uint8, 255),
    (VTK_UNSIGNED_SHORT, np.uint16, 65535),
    (VTK_DOUBLE, np.float64, 1.0),
])
def test_scalar_types_and_ranges(scalar_type, dtype, full):
    image = speckle(scalar_type=scalar_type, background=1.0, level=0.0)
    p = pixels(image)
    assert image.GetScalarType() == scalar_type and p.dtype == dtype
    assert p.max() == full and p.min() == 0  # fully covered and bare pixels both occur
    # Light speckles on a dark background at other levels: the extremes move to those levels.
    image = speckle(scalar_type=scalar_type, background=0.2, level=0.8)
    p = pixels(image).astype(float) / full
    assert p.min() == pytest.approx(0.2, abs=1.0 / full)
    assert p.max() == pytest.approx(0.8, abs=1.0 / full)
    assert p.mean() == pytest.approx(0.2 + 0.6 * 0.5, abs=0.02)  # fill fraction 0.5


def test_edges_are_anti_aliased():
    c = coverage(speckle(diameter=6.0, fill=0.4, seed=3))
    partial = (c > 0.02) & (c < 0.98)
    # Intermediate levels occur, and only beside an edge: every partial pixel has a neighbour
    # more covered and one less covered.
    assert partial.mean() > 0.1
    padded = np.pad(c, 1, mode="edge")
    neighbours = np.stack([padded[:-2, 1:-1], padded[2:, 1:-1],
                           padded[1:-1, :-2], padded[1:-1, 2:]])
    has_more = (neighbours > c + 1e-9).any(axis=0)
    has_less = (neighbours < c - 1e-9).any(axis=0)
    assert np.mean((has_more | has_less)[partial]) > 0.99


def test_edges_of_large_disks_are_one_pixel_wide():
    # Around a large disk the partial pixels form a ring about one pixel wide: their number is
    # close to the perimeter, and they take many distinct levels (not a two-level image).
    c = coverage(speckle(w=300, h=300, diameter=40.0, fill=0.08, seed=1, variation=0.0))
    labels, count = label(c > 0)
    assert count >= 1
    for i in range(1, count + 1):
        blob = labels == i
        ys, xs = np.nonzero(blob)
        if ys.min() == 0 or xs.min() == 0 or ys.max() == 299 or xs.max() == 299:
            continue
        area = c[blob].sum()
        if abs(area - math.pi * 20 ** 2) > 0.05 * math.pi * 20 ** 2:
            continue  # merged disks
        partial = blob & (c < 1.0)
        perimeter = 2 * math.pi * 20
        assert 0.9 * perimeter < partial.sum() < 1.6 * perimeter, (partial.sum(), perimeter)
        assert len(np.unique(np.round(c[partial], 6))) > 20
        return
    pytest.fail("no isolated disk in the image")


class Errors:
    def __init__(self, obj):
        self.messages = []
        obj.AddObserver("ErrorEvent", self.record)
        obj.GetExecutive().AddObserver("ErrorEvent", self.record)

    @calldata_type(VTK_STRING)
    def record(self, _obj, _event, message):
        self.messages.append(message)


@pytest.mark.parametrize("setter,value,name", [
    ("SetSpeckleDiameter", 0.0, "SpeckleDiameter"),
    ("SetSpeckleDiameter", -3.0, "SpeckleDiameter"),
    ("SetSpeckleDiameter", float("nan"), "SpeckleDiameter"),
    ("SetFillFraction", 0.0, "FillFraction"),
    ("SetFillFraction", 1.0, "FillFraction"),
    ("SetFillFraction", 1.5, "FillFraction"),
    ("SetFillFraction", -0.1, "FillFraction"),
    ("SetDimensions", (0, 10), "Dimensions"),
    ("SetDimensions", (10, 0), "Dimensions"),
    ("SetSpeckleDiameterVariation", 1.0, "SpeckleDiameterVariation"),
    ("SetBackgroundLevel", 1.5, "BackgroundLevel"),
    ("SetOutputScalarType", 6, "OutputScalarType"),  # VTK_INT
])
def test_bad_parameters_are_errors(setter, value, name):
    source = vtkDICSpeckleSource()
    source.SetDimensions(32, 32)
    errors = Errors(source)
    args = value if isinstance(value, tuple) else (value,)
    getattr(source, setter)(*args)
    assert source.GetExecutive().Update() == 0
    assert any(name in m for m in errors.messages), errors.messages
    assert source.GetOutput().GetNumberOfPoints() == 0
