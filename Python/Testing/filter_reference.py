"""Shared by test_filter*.py: an independent pinhole reference and small mesh builders.

The camera is a plain pinhole set with SetPose: at (0, 0, D) looking down -z, image x = world x,
image y (down) = world -y, so that x_cam = (x, -y, D - z) and

    u = F x / (D - z) + CX,   v = -F y / (D - z) + CY.

Every expected image in the tests comes from that formula (and, for curved elements, from the
element's own geometry), never from DICRaster's output.
"""
import numpy as np

from dicraster import vtkDICCamera, vtkDICRasterFilter
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand, vtkPoints, vtkUnsignedCharArray
import vtkmodules.vtkCommonDataModel as dm

W, H = 80, 64
F = 90.0
CX, CY = (W - 1) / 2.0, (H - 1) / 2.0
D = 10.0


def camera(name=None, w=W, h=H):
    c = vtkDICCamera()
    c.SetImageSize(w, h)
    c.SetIntrinsics(F, F, (w - 1) / 2.0, (h - 1) / 2.0, 0.0)
    c.SetPose([1, 0, 0, 0, -1, 0, 0, 0, -1], [0, 0, D])
    if name is not None:
        c.SetName(name)
    return c


def project(X):
    X = np.asarray(X, dtype=float)
    z = D - X[..., 2]
    return np.stack([F * X[..., 0] / z + CX, -F * X[..., 1] / z + CY], axis=-1)


def ray_point(u, v, z_of_xy):
    """World point seen at pixel (u, v) on the surface z = z_of_xy(x, y), a plane (a, b, c):
    z = a + b x + c y."""
    a, b, c = z_of_xy
    dx, dy = (u - CX) / F, -(v - CY) / F  # ray from (0, 0, D) along (dx, dy, -1)
    lam = (D - a) / (1.0 + b * dx + c * dy)
    return np.array([lam * dx, lam * dy, D - lam])


def sample_grid(S, w=W, h=H):
    k = (2 * np.arange(S) + 1) / (2.0 * S) - 0.5
    us = (np.arange(w)[:, None] + k[None, :]).ravel()
    vs = (np.arange(h)[:, None] + k[None, :]).ravel()
    return np.meshgrid(us, vs)


def inside_polygon(U, V, poly):
    """Even-odd rule; poly (N, 2) in pixel coordinates, closed implicitly."""
    inside = np.zeros(U.shape, dtype=bool)
    n = len(poly)
    for i in range(n):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % n]
        crosses = (y0 > V) != (y1 > V)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = x0 + (V - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (U < x)
    return inside


def coverage(polys, S, w=W, h=H):
    """Fraction of each pixel's S x S sub-samples inside the union of the polygons, sensor rows."""
    U, V = sample_grid(S, w, h)
    hit = np.zeros(U.shape, dtype=bool)
    for poly in polys:
        hit |= inside_polygon(U, V, np.asarray(poly))
    return hit.reshape(h, S, w, S).mean(axis=(1, 3))


def convex_hull(points):
    pts = sorted(map(tuple, np.asarray(points)))
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def ugrid(points, cells, arrays=()):
    g = dm.vtkUnstructuredGrid()
    p = vtkPoints()
    p.SetDataTypeToDouble()
    for x in points:
        p.InsertNextPoint(*x)
    g.SetPoints(p)
    g.AllocateEstimate(len(cells), 27)
    for t, ids in cells:
        g.InsertNextCell(t, len(ids), list(ids))
    for name, values in arrays:
        a = numpy_to_vtk(np.ascontiguousarray(values, dtype=float), deep=1)
        a.SetName(name)
        g.GetPointData().AddArray(a)
    return g


class Messages:
    """Collects the errors and warnings VTK objects report (and keeps them off stderr)."""

    def __init__(self, *objects):
        self.errors, self.warnings = [], []

        @calldata_type(VTK_STRING)
        def on_error(obj, event, message):
            self.errors.append(message)

        @calldata_type(VTK_STRING)
        def on_warning(obj, event, message):
            self.warnings.append(message)

        self._callbacks = (on_error, on_warning)
        for o in objects:
            o.AddObserver(vtkCommand.ErrorEvent, on_error)
            o.AddObserver(vtkCommand.WarningEvent, on_warning)
            if hasattr(o, "GetExecutive"):
                o.GetExecutive().AddObserver(vtkCommand.ErrorEvent, on_error)


def make_filter(data=None, cameras=None, **settings):
    f = vtkDICRasterFilter()
    if data is not None:
        f.SetInputData(data)
    for c in cameras if cameras is not None else [camera()]:
        f.AddCamera(c)
    for key, value in settings.items():
        getattr(f, "Set" + key)(*(value if isinstance(value, tuple) else (value,)))
    return f


def image(f, block=0):
    return f.GetOutput().GetBlock(block)


def array(img, name="intensity"):
    """Point array as (rows, columns[, components]) in VTK order: row j = sensor row h - 1 - j."""
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetArray(name))
    return a.reshape((h, w) + a.shape[1:])


def sensor(img, name="intensity"):
    return array(img, name)[::-1]


def assert_coverage(rendered, expected, S, allowed=2):
    """Equal but for at most `allowed` pixels off by one sub-sample (samples on an edge)."""
    diff = np.abs(rendered - expected)
    assert diff.max() <= 1.0 / S**2 + 1e-9, diff.max()
    assert np.count_nonzero(diff > 1e-9) <= allowed, np.argwhere(diff > 1e-9)[:10]


def reference_nodes(cell_type, n=None):
    if cell_type == dm.VTK_LAGRANGE_QUADRILATERAL:
        c = dm.vtkLagrangeQuadrilateral()
        c.SetUniformOrderFromNumPoints(n)
    elif cell_type == dm.VTK_LAGRANGE_TRIANGLE:
        c = dm.vtkLagrangeTriangle()
    else:
        c = dm.vtkGenericCell()
        c.SetCellType(cell_type)
        n = c.GetNumberOfPoints()
    c.GetPointIds().SetNumberOfIds(n)
    c.GetPoints().SetNumberOfPoints(n)
    for i in range(n):
        c.GetPointIds().SetId(i, i)
        c.GetPoints().SetPoint(i, 0.0, 0.0, 0.0)
    if cell_type == dm.VTK_LAGRANGE_TRIANGLE:
        c.Initialize()
    return np.array(c.GetParametricCoords()[: 3 * n]).reshape(n, 3)

PLANE = (0.4, 0.12, -0.08)  # z = a + b x + c y


def plane_point(x, y):
    return (x, y, PLANE[0] + PLANE[1] * x + PLANE[2] * y)

def textured_quad(x0, x1, y0, y1):
    pts = [(x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)]
    g = ugrid(pts, [(dm.VTK_QUAD, [0, 1, 2, 3])])
    tc = numpy_to_vtk(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float), deep=1)
    tc.SetName("uv")
    g.GetPointData().SetTCoords(tc)
    return g


def texture_image(texels, vtk_array_type=vtkUnsignedCharArray):
    """texels[j, i(, c)]: texel (i, j) = VTK point (i, j)."""
    h, w = texels.shape[:2]
    img = dm.vtkImageData()
    img.SetDimensions(w, h, 1)
    a = vtk_array_type()
    a.SetNumberOfComponents(1 if texels.ndim == 2 else texels.shape[2])
    for value in texels.reshape(h * w, -1):
        a.InsertNextTuple(list(map(float, value)))
    a.SetName("texels")
    img.GetPointData().SetScalars(a)
    return img

def polydata_triangle(pts, value):
    p = dm.vtkPolyData()
    points = vtkPoints()
    for x in pts:
        points.InsertNextPoint(*x)
    p.SetPoints(points)
    polys = dm.vtkCellArray()
    polys.InsertNextCell(3, [0, 1, 2])
    p.SetPolys(polys)
    a = numpy_to_vtk(np.full(3, float(value)), deep=1)
    a.SetName("val")
    p.GetPointData().AddArray(a)
    return p

def unit_quad():
    return ugrid([(-2, -1.5, 0), (2, -1.5, 0), (2, 1.5, 0), (-2, 1.5, 0)],
                 [(dm.VTK_QUAD, [0, 1, 2, 3])])

def run_expecting_error(f, *fragments):
    m = Messages(f)
    f.Update()
    assert f.GetOutput().GetNumberOfBlocks() == 0
    text = " | ".join(m.errors)
    for fragment in fragments:
        assert fragment in text, text
    return m
