"""vtkDICRasterFilter: cell types, image orientation, shading, composite input and bad input,
each checked against the independent pinhole reference of filter_reference.py. Run with
    cmake/with-env.sh build/env.sh /usr/bin/python3 -m pytest -q Python/Testing/test_filter.py
"""
import math

import numpy as np
import pytest

from dicraster import vtkDICCamera, vtkDICRasterFilter
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
import vtkmodules.vtkCommonDataModel as dm

from filter_reference import (CX, CY, D, F, H, PLANE, W, Messages, array, assert_coverage,
                              convex_hull, coverage, image, make_filter, plane_point,
                              polydata_triangle, project, ray_point, reference_nodes,
                              run_expecting_error, sensor, texture_image, textured_quad, ugrid,
                              unit_quad)


# ---------------------------------------------------------------------------------------------
# Every accepted cell type: an affine image of VTK's reference cell (node positions from VTK's own
# parametric coordinates), cell id 1 after an off-sensor triangle. A convex cell's silhouette is the
# convex hull of its projected nodes.

AFFINE_O = np.array([-1.7, -1.1, 0.3])
AFFINE_A = np.array([[3.1, 0.3, 0.25], [0.5, 2.3, -0.15], [0.0, 0.0, 1.2]])  # rows: r, s, t

CELL_TYPES = [
    ("tri3", dm.VTK_TRIANGLE, None), ("quad4", dm.VTK_QUAD, None),
    ("tri6", dm.VTK_QUADRATIC_TRIANGLE, None), ("quad8", dm.VTK_QUADRATIC_QUAD, None),
    ("quad9", dm.VTK_BIQUADRATIC_QUAD, None),
    ("lagrange-tri3", dm.VTK_LAGRANGE_TRIANGLE, 3), ("lagrange-tri6", dm.VTK_LAGRANGE_TRIANGLE, 6),
    ("lagrange-quad4", dm.VTK_LAGRANGE_QUADRILATERAL, 4),
    ("lagrange-quad9", dm.VTK_LAGRANGE_QUADRILATERAL, 9),
    ("tet4", dm.VTK_TETRA, None), ("tet10", dm.VTK_QUADRATIC_TETRA, None),
    ("hex8", dm.VTK_HEXAHEDRON, None), ("hex20", dm.VTK_QUADRATIC_HEXAHEDRON, None),
    ("hex27", dm.VTK_TRIQUADRATIC_HEXAHEDRON, None), ("wedge6", dm.VTK_WEDGE, None),
    ("wedge15", dm.VTK_QUADRATIC_WEDGE, None),
    ("wedge18", dm.VTK_BIQUADRATIC_QUADRATIC_WEDGE, None),
    ("pyramid5", dm.VTK_PYRAMID, None), ("pyramid13", dm.VTK_QUADRATIC_PYRAMID, None),
]


@pytest.mark.parametrize("name,cell_type,n", CELL_TYPES, ids=[c[0] for c in CELL_TYPES])
@pytest.mark.parametrize("S", [1, 3])
def test_cell_type_silhouette(name, cell_type, n, S):
    nodes = AFFINE_O + reference_nodes(cell_type, n) @ AFFINE_A
    if cell_type == dm.VTK_QUADRATIC_PYRAMID:
        # VTK's pyramid parametric space is collapsed at the apex: nodes 9-12 sit at the
        # midpoints of the edges from the base corners to the apex (node 4).
        nodes[9:13] = 0.5 * (nodes[0:4] + nodes[4])
    off = [(100.0, 0.0, 0.0), (101.0, 0.0, 0.0), (100.0, 1.0, 0.0)]
    points = off + [tuple(x) for x in nodes]
    g = ugrid(points, [(dm.VTK_TRIANGLE, [0, 1, 2]), (cell_type, range(3, 3 + len(nodes)))])
    f = make_filter(g, SubSampling=S, OutputTruthArrays=True)
    f.Update()
    img = image(f)
    assert img.GetDimensions() == (W, H, 1)
    expected = coverage([convex_hull(project(nodes))], S)
    assert expected.sum() > 300  # the cell fills a good part of the image
    assert_coverage(sensor(img), expected, S)
    # Truth arrays come from the sub-sample at the pixel centre; the original cell id, not the
    # index of a face or of the element in its element-type group.
    centre = coverage([convex_hull(project(nodes))], 1) > 0
    ids = sensor(img, "element_id")
    assert np.count_nonzero(ids != np.where(centre, 1, -1)) <= 2


@pytest.mark.parametrize("kind", ["vtkUnstructuredGrid", "vtkPolyData"])
def test_image_is_upright(kind, tmp_path):
    # A right triangle in the world's upper-left, right angle at its top-left corner.
    tri = [(-3.0, 2.5, 0.0), (-0.7, 2.5, 0.0), (-3.0, 0.4, 0.0)]
    if kind == "vtkPolyData":
        data = dm.vtkPolyData()
        p = vtkPoints()
        for x in tri:
            p.InsertNextPoint(*x)
        data.SetPoints(p)
        polys = dm.vtkCellArray()
        polys.InsertNextCell(3, [0, 1, 2])
        data.SetPolys(polys)
    else:
        data = ugrid(tri, [(dm.VTK_TRIANGLE, [0, 1, 2])])
    f = make_filter(data, SubSampling=1)
    f.Update()
    img = image(f)
    a = array(img)  # VTK rows: j grows upwards when displayed
    j, i = np.nonzero(a)
    assert len(j) > 50
    assert i.max() < CX and j.min() > CY  # upper-left of the displayed image
    rows = np.bincount(j)
    assert np.argmax(rows) == j.max()  # widest row at the top, like the triangle
    assert_coverage(sensor(img), coverage([project(tri)], 1), 1)

    # vtkPNGWriter writes the file upright: its first row is the top of the sensor.
    PIL = pytest.importorskip("PIL.Image")
    from vtkmodules.vtkIOImage import vtkPNGWriter
    grey = dm.vtkImageData()
    grey.SetDimensions(W, H, 1)
    levels = numpy_to_vtk((a.ravel() * 255).astype(np.uint8), deep=1)
    grey.GetPointData().SetScalars(levels)
    w = vtkPNGWriter()
    w.SetInputData(grey)
    w.SetFileName(str(tmp_path / "tri.png"))
    w.Write()
    png = np.asarray(PIL.open(str(tmp_path / "tri.png")))
    assert png.shape == (H, W)
    assert np.array_equal(png, (sensor(img) * 255).astype(np.uint8))


# ---------------------------------------------------------------------------------------------
# Curved elements: node positions from a quadratic map phi of VTK's parametric coordinates, which

# the quadratic elements represent exactly; the expected outline samples phi along the boundary.

def phi(rs):
    r, s = rs[..., 0], rs[..., 1]
    return np.stack([-2.0 + 3.6 * r + 0.9 * s * (1 - s), -1.5 + 3.0 * s + 0.6 * r * (1 - r),
                     np.zeros_like(r)], axis=-1)


@pytest.mark.parametrize("cell_type,n", [(dm.VTK_LAGRANGE_QUADRILATERAL, 9),
                                         (dm.VTK_BIQUADRATIC_QUAD, None),
                                         (dm.VTK_LAGRANGE_TRIANGLE, 6),
                                         (dm.VTK_QUADRATIC_TRIANGLE, None)])
def test_curved_quadratic_and_lagrange(cell_type, n):
    nodes = phi(reference_nodes(cell_type, n)[:, :2])
    g = ugrid(nodes, [(cell_type, range(len(nodes)))])
    S = 3
    f = make_filter(g, SubSampling=S)
    f.Update()
    t = np.linspace(0.0, 1.0, 400, endpoint=False)[:, None]
    if cell_type in (dm.VTK_LAGRANGE_TRIANGLE, dm.VTK_QUADRATIC_TRIANGLE):
        corners = [(0, 0), (1, 0), (0, 1)]
    else:
        corners = [(0, 0), (1, 0), (1, 1), (0, 1)]
    boundary = np.concatenate([np.array(a) + t * (np.array(b) - np.array(a))
                               for a, b in zip(corners, corners[1:] + corners[:1])])
    outline = project(phi(boundary))
    assert_coverage(sensor(image(f)), coverage([outline], S), S, allowed=6)


def test_hex20_boundary_keeps_quadratic_faces():
    """A hex20 whose top edges bulge outwards: the silhouette is curved only if its faces stay
    quad8 (a linearised boundary would give the straight outline)."""
    hx = dm.vtkQuadraticHexahedron()
    for i in range(20):
        hx.GetPointIds().SetId(i, i)  # so that GetFace() gives local node numbers
    pc = np.array(hx.GetParametricCoords()[:60]).reshape(20, 3)
    nodes = np.column_stack([-2.0 + 4.0 * pc[:, 0], -1.5 + 3.0 * pc[:, 1], 0.8 * pc[:, 2]])
    bulge = 0.45
    for k in (12, 13, 14, 15):  # midside nodes of the top face's edges (z = 1 in VTK's hex20)
        r, s = pc[k, 0] - 0.5, pc[k, 1] - 0.5
        nodes[k, 0] += bulge * 2 * r
        nodes[k, 1] += bulge * 2 * s
    g = ugrid(nodes, [(dm.VTK_QUADRATIC_HEXAHEDRON, range(20))])
    S = 3
    f = make_filter(g, SubSampling=S, OutputTruthArrays=True)
    f.Update()
    img = image(f)
    t = np.linspace(0.0, 1.0, 200, endpoint=False)[:, None]
    outlines = []
    for k in range(6):  # every face's outline, from VTK's face node lists (quadratic edges)
        ids = [hx.GetFace(k).GetPointId(i) for i in range(8)]
        curve = []
        for e in range(4):
            a, b, m = nodes[ids[e]], nodes[ids[(e + 1) % 4]], nodes[ids[4 + e]]
            curve.append(a * (1 - t) * (1 - 2 * t) + 4 * m * t * (1 - t) + b * t * (2 * t - 1))
        outlines.append(project(np.concatenate(curve)))
    expected = coverage(outlines, S)
    straight = coverage([convex_hull(project(nodes[:8]))], S)
    assert (expected - straight).sum() > 20  # the bulge is visible at this size
    assert_coverage(sensor(img), expected, S, allowed=8)
    # The centre pixel sees the top face (z = 0.8).
    assert sensor(img, "depth")[int(CY), int(CX)] == pytest.approx(D - 0.8, abs=1e-9)
    assert set(np.unique(sensor(img, "element_id"))) == {-1, 0}


# ---------------------------------------------------------------------------------------------
# Shading

def field(X):
    return 2.0 + 0.5 * X[0] - 0.3 * X[1] + 0.7 * X[2]


def test_nodal_linear_field_matches_ray_plane_intersection():
    # A parallelogram quad4 and a triangle on a tilted plane; the field is linear in space, which
    # both elements interpolate exactly.
    pts = [plane_point(*p) for p in [(-2.5, -1.8), (0.5, -1.6), (1.0, 1.4), (-2.0, 1.2),
                                     (2.6, -1.5)]]
    g = ugrid(pts, [(dm.VTK_QUAD, [0, 1, 2, 3]), (dm.VTK_TRIANGLE, [1, 4, 2])],
              [("g", [[field(p), -2.0 * field(p), 1.0] for p in pts])])
    f = make_filter(g, SubSampling=1, Shading=vtkDICRasterFilter.SHADING_NODAL,
                    NodalArrayName="g", BackgroundValue=-7.0)
    f.Update()
    img = sensor(image(f))
    assert img.shape == (H, W, 3)
    inside = coverage([project(pts[:4]), project([pts[1], pts[4], pts[2]])], 1) > 0
    assert np.count_nonzero(inside) > 500
    assert np.all(img[~inside] == -7.0)
    worst = 0.0
    for v, u in np.argwhere(inside):
        expected = field(ray_point(u, v, PLANE))
        worst = max(worst, abs(img[v, u, 0] - expected), abs(img[v, u, 1] + 2.0 * expected))
        assert img[v, u, 2] == pytest.approx(1.0, abs=1e-12)
    assert worst < 1e-9
def test_texture_nearest_sees_the_right_texel():
    tw, th = 8, 6
    jj, ii = np.mgrid[0:th, 0:tw]
    texels = (20 + 30 * ((ii + 2 * jj) % 7)).astype(np.uint8)  # no symmetry to hide a flip
    x0, x1, y0, y1 = -2.6, 2.2, -1.9, 1.7
    f = make_filter(textured_quad(x0, x1, y0, y1), SubSampling=1,
                    Shading=vtkDICRasterFilter.SHADING_TEXTURE,
                    TextureInterpolation=vtkDICRasterFilter.NEAREST)
    f.SetInputData(1, texture_image(texels))
    f.Update()
    img = sensor(image(f))
    checked = 0
    for v in range(H):
        for u in range(W):
            X = ray_point(u, v, (0.0, 0.0, 0.0))
            s, t = (X[0] - x0) / (x1 - x0) * tw, (X[1] - y0) / (y1 - y0) * th
            if 0 < s < tw and 0 < t < th and min(s % 1, 1 - s % 1, t % 1, 1 - t % 1) > 0.02:
                assert img[v, u] == texels[int(t), int(s)], (u, v, s, t)
                checked += 1
    assert checked > 1000


def test_texture_linear_and_rgb():
    tw, th = 5, 4
    rng = np.random.default_rng(3)
    texels = rng.uniform(0.0, 1000.0, size=(th, tw, 3))
    x0, x1, y0, y1 = -2.0, 2.4, -1.6, 1.8
    f = make_filter(textured_quad(x0, x1, y0, y1), SubSampling=1,
                    Shading=vtkDICRasterFilter.SHADING_TEXTURE,
                    TextureInterpolation=vtkDICRasterFilter.LINEAR)
    f.SetInputData(1, texture_image(texels, vtkDoubleArray))
    f.Update()
    img = sensor(image(f))
    assert img.shape == (H, W, 3)
    checked = 0
    for v, u in np.ndindex(H, W):
        X = ray_point(u, v, (0.0, 0.0, 0.0))
        x = (X[0] - x0) / (x1 - x0) * tw - 0.5
        y = (X[1] - y0) / (y1 - y0) * th - 0.5
        if not (0 <= x <= tw - 1 and 0 <= y <= th - 1):
            continue  # the clamped border is not what this test is about
        checked += 1
        i, j = min(int(x), tw - 2), min(int(y), th - 2)
        fx, fy = x - i, y - j
        expected = ((1 - fx) * (1 - fy) * texels[j, i] + fx * (1 - fy) * texels[j, i + 1] +
                    (1 - fx) * fy * texels[j + 1, i] + fx * fy * texels[j + 1, i + 1])
        assert np.allclose(img[v, u], expected, atol=1e-8), (u, v)
    assert checked > 500


@pytest.mark.parametrize("kernel", ["NEAREST", "LINEAR", "CATMULL_ROM", "CUBIC_BSPLINE",
                                    "LANCZOS3", "QUINTIC_BSPLINE"])
def test_interpolating_kernels_reproduce_texels_at_texel_centres(kernel):
    # 16 x 12 texels over exactly 16 x 12 pixels, so that pixel centres are texel centres.
    tw, th, u0, v0 = 16, 12, 30, 20
    scale = D / F  # world units per pixel on z = 0
    x0, x1 = (u0 - 0.5 - CX) * scale, (u0 + tw - 0.5 - CX) * scale
    y1, y0 = -(v0 - 0.5 - CY) * scale, -(v0 + th - 0.5 - CY) * scale
    texels = np.random.default_rng(7).integers(0, 65535, size=(th, tw)).astype(float)
    f = make_filter(textured_quad(x0, x1, y0, y1), SubSampling=1,
                    Shading=vtkDICRasterFilter.SHADING_TEXTURE,
                    TextureInterpolation=getattr(vtkDICRasterFilter, kernel))
    f.SetInputData(1, texture_image(texels, vtkDoubleArray))
    f.Update()
    img = sensor(image(f))
    # Sensor row v0 + k is texture row th - 1 - k (t grows upwards, rows downwards).
    assert np.allclose(img[v0:v0 + th, u0:u0 + tw], texels[::-1], rtol=0, atol=1e-6)


def test_analytic_linear_in_parent_coordinates():
    # quad4 over [-2, 2] x [-1.5, 1.5]: xi = x / 2, eta = y / 1.5; p0 + p1 xi + p2 eta.
    pts = [(-2, -1.5, 0), (2, -1.5, 0), (2, 1.5, 0), (-2, 1.5, 0)]
    f = make_filter(ugrid(pts, [(dm.VTK_QUAD, [0, 1, 2, 3])]), SubSampling=1,
                    AnalyticFunction=vtkDICRasterFilter.ANALYTIC_LINEAR,
                    AnalyticParameters=(5.0, 2.0, -1.0, 0, 0, 0))
    f.Update()
    img = sensor(image(f))
    for v, u in [(20, 30), (32, 40), (40, 45)]:
        X = ray_point(u, v, (0.0, 0.0, 0.0))
        assert img[v, u] == pytest.approx(5.0 + 2.0 * X[0] / 2 - X[1] / 1.5, abs=1e-9)


# ---------------------------------------------------------------------------------------------
# Composite input

@pytest.mark.parametrize("container", ["vtkMultiBlockDataSet", "vtkPartitionedDataSetCollection"])
@pytest.mark.parametrize("z_tri", [1.0, -1.0])
def test_composite_two_blocks_depth_order(container, z_tri):
    quad_pts = [(-3.02, -2.47, 0), (2.97, -2.47, 0), (2.97, 2.53, 0), (-3.02, 2.53, 0)]
    quad = ugrid(quad_pts, [(dm.VTK_QUAD, [0, 1, 2, 3])], [("val", [1.0] * 4)])
    tri_pts = [(-1.03, -0.98, z_tri), (1.52, -0.47, z_tri), (0.04, 1.31, z_tri)]
    tri = polydata_triangle(tri_pts, 2.0)
    if container == "vtkMultiBlockDataSet":
        data = dm.vtkMultiBlockDataSet()
        data.SetBlock(0, quad)
        data.SetBlock(1, tri)
    else:
        data = dm.vtkPartitionedDataSetCollection()
        data.SetPartition(0, 0, quad)
        data.SetPartition(1, 0, tri)
    f = make_filter(data, SubSampling=1, Shading=vtkDICRasterFilter.SHADING_NODAL,
                    NodalArrayName="val", OutputTruthArrays=True)
    f.Update()
    img = image(f)
    value, mesh, depth = sensor(img), sensor(img, "mesh_id"), sensor(img, "depth")
    in_quad = coverage([project(quad_pts)], 1) > 0
    in_tri = coverage([project(tri_pts)], 1) > 0
    front = in_tri if z_tri > 0 else np.zeros_like(in_tri)
    assert np.count_nonzero(in_tri) > 100
    assert np.allclose(value[front], 2.0, atol=1e-12) and np.all(mesh[front] == 1)
    assert np.allclose(depth[front], D - z_tri)
    rest = in_quad & ~front
    assert np.allclose(value[rest], 1.0, atol=1e-12) and np.all(mesh[rest] == 0)
    assert np.allclose(depth[rest], D)
    assert np.all(mesh[~in_quad & ~front] == -1)
    assert np.all(np.isnan(depth[~in_quad & ~front]))


# ---------------------------------------------------------------------------------------------
# Errors: reported through vtkErrorMacro, no images.

def test_unsupported_cells_are_named_or_skipped():
    pts = [(-2, -1.5, 0), (2, -1.5, 0), (2, 1.5, 0), (-2, 1.5, 0), (0, 2.5, 0), (3, 3, 0)]
    cells = [(dm.VTK_QUAD, [0, 1, 2, 3]), (dm.VTK_POLYGON, [3, 2, 5, 4, 0]),
             (dm.VTK_LINE, [0, 5])]
    f = make_filter(ugrid(pts, cells))
    run_expecting_error(f, "cell 1 ", "VTK_POLYGON", "SkipUnsupportedCells")
    f.SetSkipUnsupportedCells(True)
    m = Messages(f)
    f.Update()
    assert f.GetOutput().GetNumberOfBlocks() == 1
    assert any("2 unsupported" in w for w in m.warnings), m.warnings
    assert_coverage(sensor(image(f)), coverage([project(pts[:4])], 2), 2)


def test_lagrange_order_three_is_refused():
    nodes = reference_nodes(dm.VTK_LAGRANGE_QUADRILATERAL, 16)
    run_expecting_error(make_filter(ugrid(nodes, [(dm.VTK_LAGRANGE_QUADRILATERAL, range(16))])),
                        "cell 0 ", "VTK_LAGRANGE_QUADRILATERAL")


def test_displacement_array_errors():
    g = unit_quad()
    run_expecting_error(make_filter(g, DisplacementArrayName="nope"), "'nope'", "displacement")
    a = vtkDoubleArray()
    a.SetName("u2")
    a.SetNumberOfComponents(2)
    a.SetNumberOfTuples(4)
    a.Fill(0.0)
    g.GetPointData().AddArray(a)
    run_expecting_error(make_filter(g, DisplacementArrayName="u2"), "'u2'", "2 components")


def test_non_finite_coordinate_is_an_error():
    g = ugrid([(-2, -1.5, 0), (2, -1.5, 0), (2, 1.5, math.nan), (-2, 1.5, 0)],
              [(dm.VTK_QUAD, [0, 1, 2, 3])])
    run_expecting_error(make_filter(g), "point 2", "non-finite")


def test_no_cameras_and_bad_camera_are_errors():
    run_expecting_error(make_filter(unit_quad(), cameras=[]), "No cameras")
    bad = vtkDICCamera()  # no image size
    run_expecting_error(make_filter(unit_quad(), cameras=[bad]), "Camera 0")


def test_shading_inputs_missing():
    run_expecting_error(make_filter(unit_quad(), Shading=vtkDICRasterFilter.SHADING_TEXTURE),
                        "port 1")
    run_expecting_error(make_filter(unit_quad(), Shading=vtkDICRasterFilter.SHADING_NODAL,
                                    NodalArrayName="g"), "'g'")
    f = make_filter(unit_quad(), Shading=vtkDICRasterFilter.SHADING_TEXTURE)
    f.SetInputData(1, texture_image(np.zeros((2, 2), dtype=np.uint8)))
    run_expecting_error(f, "texture coordinates")


# ---------------------------------------------------------------------------------------------
# MaximumGeometricError: each element may take a cheaper pathway whose proven error is below the
# tolerance (Core's RenderOptions::max_geometric_error_px). The nodal field here is the world x
# of the nodes, which the element interpolates exactly, so a pixel showing parent point xi shows
# x(xi); on the plane z = 0 the exact value at pixel u is (u - CX) D / F, and a position error of
# at most tol pixels moves it by at most tol D / F.

@pytest.mark.parametrize("tol", [0.0, 0.05, 0.5])
def test_maximum_geometric_error_bounds_the_position_error(tol):
    nodes = phi(reference_nodes(dm.VTK_QUADRATIC_QUAD)[:, :2])
    g = ugrid(nodes, [(dm.VTK_QUADRATIC_QUAD, range(len(nodes)))], [("x", [[p[0]] for p in nodes])])
    f = make_filter(g, SubSampling=1, Shading=vtkDICRasterFilter.SHADING_NODAL, NodalArrayName="x",
                    BackgroundValue=-100.0, MaximumGeometricError=tol)
    assert f.GetMaximumGeometricError() == tol
    f.Update()
    img = sensor(image(f))[..., 0] if sensor(image(f)).ndim == 3 else sensor(image(f))
    covered = img > -100.0
    interior = covered.copy()  # one pixel in from the silhouette, where both pathways cover
    interior[1:, :] &= covered[:-1, :]
    interior[:-1, :] &= covered[1:, :]
    interior[:, 1:] &= covered[:, :-1]
    interior[:, :-1] &= covered[:, 1:]
    assert np.count_nonzero(interior) > 500
    u = np.broadcast_to(np.arange(W, dtype=float), img.shape)
    worst = np.max(np.abs(img - (u - CX) * D / F)[interior])
    assert worst <= tol * D / F + 1e-9
    if tol >= 0.5:
        assert worst > 1e-6  # the tolerance reached Core: a linear pathway ran


def test_maximum_geometric_error_is_clamped_and_printed():
    f = vtkDICRasterFilter()
    assert f.GetMaximumGeometricError() == 0.0
    f.SetMaximumGeometricError(-1.0)
    assert f.GetMaximumGeometricError() == 0.0
    f.SetMaximumGeometricError(0.01)
    assert "MaximumGeometricError: 0.01" in str(f)
