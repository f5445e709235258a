"""Malformed VTK input built in memory: vtkDICRasterFilter must refuse it with one
error naming the leaf, the cell and the offending value, produce no output, and render the
repaired input exactly as a fresh filter does. VTK accepts all of these: vtkCellArray::SetData,
vtkUnstructuredGrid::SetCells and vtkPolyData::SetPolys check no ids or offsets, and a point
array may hold any number of tuples. Before the validation in vtkDICSceneConversion.cxx the
conversion used such values as indices (reads and writes outside its vectors). Also run against
the ASan build of the module (Testing/Fuzz/README.md), where any out-of-bounds access fails.
    cmake/with-env.sh build/env.sh /usr/bin/python3 -m pytest -q Python/Testing/test_filter_bad_input.py
"""
import math

import numpy as np
import pytest

from dicraster import vtkDICRasterFilter
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
from vtkmodules.vtkCommonCore import (vtkDoubleArray, vtkPoints, vtkTypeInt32Array,
                                      vtkUnsignedCharArray)
import vtkmodules.vtkCommonDataModel as dm

from filter_reference import array, image, make_filter, run_expecting_error, texture_image

# Two quad4 cells side by side, 6 points, in view of filter_reference's camera.
PTS = [(-2, -1.5, 0), (0, -1.5, 0), (2, -1.5, 0), (2, 1.5, 0), (0, 1.5, 0), (-2, 1.5, 0)]
CONN = [0, 1, 4, 5, 1, 2, 3, 4]
OFFSETS = [0, 4, 8]


def points(pts=PTS):
    p = vtkPoints()
    p.SetDataTypeToDouble()
    for x in pts:
        p.InsertNextPoint(*x)
    return p


def cell_array(offsets, connectivity, bits=64):
    """A vtkCellArray holding exactly these offsets and ids (nothing checked, as in VTK)."""
    ca = dm.vtkCellArray()
    if bits == 64:
        ok = ca.SetData(numpy_to_vtkIdTypeArray(np.array(offsets, dtype=np.int64), deep=1),
                        numpy_to_vtkIdTypeArray(np.array(connectivity, dtype=np.int64), deep=1))
    else:
        o, c = vtkTypeInt32Array(), vtkTypeInt32Array()
        for v in offsets:
            o.InsertNextValue(v)
        for v in connectivity:
            c.InsertNextValue(v)
        ok = ca.SetData(o, c)
    assert ok
    return ca


def grid(offsets=OFFSETS, connectivity=CONN, types=None, bits=64, pts=PTS):
    g = dm.vtkUnstructuredGrid()
    g.SetPoints(points(pts))
    t = vtkUnsignedCharArray()
    for v in types if types is not None else [dm.VTK_QUAD] * (len(offsets) - 1):
        t.InsertNextValue(v)
    g.SetCells(t, cell_array(offsets, connectivity, bits))
    return g


def poly(polys=(OFFSETS, CONN), lines=None, pts=PTS):
    p = dm.vtkPolyData()
    p.SetPoints(points(pts))
    p.SetPolys(cell_array(*polys))
    if lines is not None:
        p.SetLines(cell_array(*lines))
    return p


def point_array(name, n, components=1, value=0.0):
    a = vtkDoubleArray()
    a.SetName(name)
    a.SetNumberOfComponents(components)
    a.SetNumberOfTuples(n)
    a.Fill(value)
    return a


def render(f):
    f.Update()
    assert f.GetOutput().GetNumberOfBlocks() == 1
    return array(image(f)).copy()


@pytest.fixture(scope="module")
def good_image():
    return render(make_filter(grid()))


def refuses_then_recovers(data, good, repaired, *fragments, **settings):
    """The bad input is refused with the fragments in one message and no output; the same
    filter then renders the repaired input bit for bit like a fresh filter."""
    f = make_filter(data, **settings)
    m = run_expecting_error(f, *fragments)
    assert len(m.errors) >= 1
    f.SetInputData(repaired)
    np.testing.assert_array_equal(render(f), good)
    return m


# ---------------------------------------------------------------------------------------------
# Connectivity ids

@pytest.mark.parametrize("bits", [64, 32])
@pytest.mark.parametrize("bad", [6, 100000, -1, -(2**31)])
def test_point_id_out_of_range(good_image, bits, bad):
    conn = CONN[:6] + [bad] + CONN[7:]
    refuses_then_recovers(grid(connectivity=conn, bits=bits), good_image, grid(),
                          f"cell 1 of the input uses point id {bad}, but the input has 6 points")


@pytest.mark.parametrize("bad", [2**40, -(2**62), 2**63 - 1])
def test_point_id_beyond_32_bits(good_image, bad):
    conn = [bad] + CONN[1:]
    refuses_then_recovers(grid(connectivity=conn), good_image, grid(),
                          f"cell 0 of the input uses point id {bad}, but the input has 6 points")


def test_bad_id_in_a_skipped_cell_is_still_an_error(good_image):
    # A VTK_LINE is skipped with SkipUnsupportedCells; its id still indexes nothing.
    g = grid(offsets=[0, 4, 8, 10], connectivity=CONN + [0, 9],
             types=[dm.VTK_QUAD, dm.VTK_QUAD, dm.VTK_LINE])
    refuses_then_recovers(g, good_image, grid(),
                          "cell 2 of the input uses point id 9, but the input has 6 points",
                          SkipUnsupportedCells=True)


# ---------------------------------------------------------------------------------------------
# Offsets and the cell types array

@pytest.mark.parametrize("bits", [64, 32])
@pytest.mark.parametrize("offsets, words", [
    ([0, 4, 2], "cell 1 ends at offset 2, before it begins (4)"),
    ([0, 4, 12], "cell 1 ends at offset 12, beyond the 8 ids of the connectivity array"),
    ([0, 9], "cell 0 ends at offset 9, beyond the 8 ids"),
    ([0, -4, 8], "cell 0 ends at offset -4, before it begins (0)"),
    ([2, 6], "the first offset is 2, not 0"),
    ([], "the offsets array is empty"),
])
def test_malformed_offsets(good_image, bits, offsets, words):
    g = grid(offsets=offsets, types=[dm.VTK_QUAD] * max(len(offsets) - 1, 0), bits=bits)
    refuses_then_recovers(g, good_image, grid(), "the cells of the input are malformed", words)


def test_fewer_cell_types_than_cells(good_image):
    g = grid(types=[dm.VTK_QUAD])
    refuses_then_recovers(g, good_image, grid(), "the cells of the input are malformed",
                          "2 cells but 1 cell types")


@pytest.mark.parametrize("cell_type, name, n, expected", [
    (dm.VTK_QUAD, "VTK_QUAD", 3, 4),
    (dm.VTK_QUAD, "VTK_QUAD", 5, 4),
    (dm.VTK_TRIANGLE, "VTK_TRIANGLE", 4, 3),
    (dm.VTK_QUADRATIC_TRIANGLE, "VTK_QUADRATIC_TRIANGLE", 5, 6),
    (dm.VTK_QUADRATIC_QUAD, "VTK_QUADRATIC_QUAD", 6, 8),
    (dm.VTK_BIQUADRATIC_QUAD, "VTK_BIQUADRATIC_QUAD", 8, 9),
    (dm.VTK_HEXAHEDRON, "VTK_HEXAHEDRON", 6, 8),
    (dm.VTK_LINE, "VTK_LINE", 3, 2),
])
@pytest.mark.parametrize("skip", [False, True])
def test_cell_size_is_not_its_types(good_image, cell_type, name, n, expected, skip):
    # Malformed, not unsupported: refused also when skipping unsupported cells.
    ids = [k % len(PTS) for k in range(n)]
    g = grid(offsets=[0, 4, 4 + n], connectivity=CONN[:4] + ids,
             types=[dm.VTK_QUAD, cell_type])
    refuses_then_recovers(g, good_image, grid(),
                          f"cell 1 of the input is a {name} with {n} points; a {name} has "
                          f"{expected}", SkipUnsupportedCells=skip)


# ---------------------------------------------------------------------------------------------
# Points and point arrays

def test_points_with_two_components(good_image):
    g = grid()
    g.GetPoints().GetData().SetNumberOfComponents(2)  # 18 values: 9 two-component "points"
    refuses_then_recovers(g, good_image, grid(), "the points of the input have 2 components")


@pytest.mark.parametrize("n", [5, 7, 0])
@pytest.mark.parametrize("role", ["displacement", "nodal", "texture coordinate"])
def test_point_array_of_the_wrong_length(role, n):
    g = grid()
    if role == "displacement":
        g.GetPointData().AddArray(point_array("u", n, 3))
        settings = {"DisplacementArrayName": "u"}
    elif role == "nodal":
        g.GetPointData().AddArray(point_array("val", n, 1, 0.5))
        settings = {"Shading": vtkDICRasterFilter.SHADING_NODAL, "NodalArrayName": "val"}
    else:
        g.GetPointData().SetTCoords(point_array("uv", n, 2, 0.5))
        settings = {"Shading": vtkDICRasterFilter.SHADING_TEXTURE}
    name = {"displacement": "u", "nodal": "val", "texture coordinate": "uv"}[role]
    f = make_filter(g, **settings)
    if role == "texture coordinate":
        f.SetInputData(1, texture_image(np.full((4, 4), 128, dtype=np.uint8)))
    run_expecting_error(f, f"{role} array '{name}' of the input has {n} tuples, but the input "
                        "has 6 points")


@pytest.mark.parametrize("where", [(2, 2), (5, 0), (4, 1)])
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_coordinates(good_image, where, value):
    pts = [list(x) for x in PTS]
    pts[where[0]][where[1]] = value
    refuses_then_recovers(grid(pts=pts), good_image, grid(),
                          f"point {where[0]} of the input has a non-finite coordinate")


# ---------------------------------------------------------------------------------------------
# vtkPolyData

def test_polydata_is_checked_like_a_grid(good_image):
    # polydata cells are numbered verts, lines, polys, strips: the bad line is cell 0, the
    # bad poly cell 2 after two good lines.
    refuses_then_recovers(poly(lines=([0, 2], [0, 17])), good_image, grid(),
                          "cell 0 of the input uses point id 17, but the input has 6 points")
    refuses_then_recovers(poly(polys=(OFFSETS, CONN[:7] + [-3]), lines=([0, 2, 4], [0, 1, 2, 3])),
                          good_image, grid(),
                          "cell 3 of the input uses point id -3, but the input has 6 points")
    refuses_then_recovers(poly(polys=([0, 4, 20], CONN)), good_image, grid(),
                          "the polys of the input are malformed",
                          "cell 1 ends at offset 20, beyond the 8 ids")


def test_polydata_renders_like_the_grid(good_image):
    f = make_filter(poly())
    np.testing.assert_array_equal(render(f), good_image)


def test_polydata_polys_edited_in_place_after_an_update(good_image):
    """vtkPolyData's own GetCellPoints goes through a cell map built once (BuildCells); after its
    polys are replaced in place the map is stale (2 cells, the array now 1). The conversion
    reads the arrays themselves: it sees one quad, as a fresh polydata with that quad does."""
    p = poly()
    f = make_filter(p)
    np.testing.assert_array_equal(render(f), good_image)
    p.GetPolys().SetData(numpy_to_vtkIdTypeArray(np.array([0, 4], dtype=np.int64), deep=1),
                         numpy_to_vtkIdTypeArray(np.array(CONN[:4], dtype=np.int64), deep=1))
    p.Modified()
    one = render(f)
    fresh = render(make_filter(poly(polys=([0, 4], CONN[:4]))))
    np.testing.assert_array_equal(one, fresh)
    assert not np.array_equal(one, good_image)


# ---------------------------------------------------------------------------------------------
# Composite inputs: the message names the leaf

def multiblock(*blocks):
    mb = dm.vtkMultiBlockDataSet()
    for i, (name, data) in enumerate(blocks):
        mb.SetBlock(i, data)
        if name:
            mb.GetMetaData(i).Set(dm.vtkCompositeDataSet.NAME(), name)
    return mb


def test_multiblock_names_the_bad_leaf(good_image):
    bad = grid(connectivity=CONN[:5] + [99] + CONN[6:])
    refuses_then_recovers(multiblock(("plate", grid()), ("broken", bad)), good_image, grid(),
                          "cell 1 of block 'broken' uses point id 99, but block 'broken' has 6 "
                          "points")
    # Unnamed: the block's flat index (the root is 0).
    refuses_then_recovers(multiblock(("", grid()), ("", grid(offsets=[0, 4, 3]))), good_image,
                          grid(), "the cells of block 2 are malformed",
                          "cell 1 ends at offset 3, before it begins (4)")
    pts = [list(x) for x in PTS]
    pts[3][0] = math.nan
    refuses_then_recovers(multiblock(("a", grid()), ("b", poly(pts=pts))), good_image, grid(),
                          "point 3 of block 'b' has a non-finite coordinate")


def test_nested_multiblock_array_length():
    inner = grid()
    inner.GetPointData().AddArray(point_array("u", 4, 3))
    top = grid()
    top.GetPointData().AddArray(point_array("u", 6, 3))
    outer = multiblock(("top", top), ("", multiblock(("deep", inner))))
    f = make_filter(outer, DisplacementArrayName="u")
    run_expecting_error(f, "displacement array 'u' of block 'deep' has 4 tuples, but block "
                        "'deep' has 6 points")


# ---------------------------------------------------------------------------------------------
# Texture image

def test_texture_scalars_fewer_than_its_points():
    g = grid()
    g.GetPointData().SetTCoords(point_array("uv", 6, 2, 0.5))
    tex = texture_image(np.full((4, 4), 128, dtype=np.uint8))
    tex.SetDimensions(5, 4, 1)  # 20 points, 16 texels
    f = make_filter(g, Shading=vtkDICRasterFilter.SHADING_TEXTURE)
    f.SetInputData(1, tex)
    run_expecting_error(f, "'texels' have 16 tuples, but the image has 5 x 4 points")
