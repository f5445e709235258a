"""vtkDICRasterFilter keeps what it converted between updates: the texture, each
camera's renderer, the mesh's connectivity. Whatever changes must still show: every image here
is compared bit for bit with the one a fresh filter renders from the same inputs. Also the
timing split of the last update. Run with
    cmake/with-env.sh build/env.sh /usr/bin/python3 -m pytest -q Python/Testing/test_filter_reuse.py
"""
import time

import numpy as np
import pytest

from dicraster import vtkDICRasterFilter
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
import vtkmodules.vtkCommonDataModel as dm

from filter_reference import (H, W, array, camera, image, make_filter, run_expecting_error,
                              textured_quad, ugrid)


def speckle(seed, shape=(24, 32)):
    return np.random.RandomState(seed).randint(0, 256, size=shape).astype(np.uint8)


def texture(texels):
    """A vtkImageData whose scalars are a copy of texels[j, i] (VTK point (i, j))."""
    h, w = texels.shape[:2]
    img = dm.vtkImageData()
    img.SetDimensions(w, h, 1)
    a = numpy_to_vtk(np.ascontiguousarray(texels).reshape(h * w, -1).squeeze(), deep=1)
    a.SetName("texels")
    img.GetPointData().SetScalars(a)
    return img


def textured_filter(mesh, tex, **settings):
    settings.setdefault("SubSampling", 2)
    f = make_filter(mesh, Shading=vtkDICRasterFilter.SHADING_TEXTURE, **settings)
    f.SetInputData(1, tex)
    return f


def render(f):
    f.Update()
    img = image(f)
    assert img is not None and img.GetDimensions() == (W, H, 1)
    return {name: array(img, name).copy()
            for name in ("intensity", "depth", "element_id", "mesh_id", "displacement_px")
            if img.GetPointData().GetArray(name) is not None}


def fresh(f, mesh, tex=None, cameras=None):
    """The images of a new filter with f's settings on the same (current) inputs."""
    g = vtkDICRasterFilter()
    for setter in ("Shading", "TextureInterpolation", "SubSampling", "NumberOfThreads",
                   "NodalArrayName", "DisplacementArrayName", "OutputTruthArrays",
                   "CullBackFaces", "MaximumGeometricError", "BackgroundValue"):
        getattr(g, "Set" + setter)(getattr(f, "Get" + setter)())
    g.SetInputData(mesh)
    if tex is not None:
        g.SetInputData(1, tex)
    for i in range(f.GetNumberOfCameras()) if cameras is None else []:
        g.AddCamera(f.GetCamera(i))
    for c in cameras or []:
        g.AddCamera(c)
    return render(g)


def assert_same(a, b):
    assert a.keys() == b.keys()
    for name in a:
        # NaN (background) compares equal to NaN; every other value bit for bit.
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def assert_differs(a, b):
    assert not np.array_equal(a["intensity"], b["intensity"])


QUAD = (-3.5, 3.5, -2.8, 2.8)  # fills most of filter_reference's 80 x 64 image


# ---------------------------------------------------------------------------------------------
# The timing split

def test_timing_split_is_non_negative_and_within_the_update():
    f = textured_filter(textured_quad(*QUAD), texture(speckle(1)))
    assert (f.GetLastConversionSeconds(), f.GetLastRenderSeconds(),
            f.GetLastOutputSeconds()) == (0.0, 0.0, 0.0)
    for _ in range(3):
        f.Modified()
        t0 = time.perf_counter()
        f.Update()
        wall = time.perf_counter() - t0
        parts = (f.GetLastConversionSeconds(), f.GetLastRenderSeconds(), f.GetLastOutputSeconds())
        assert all(p >= 0.0 for p in parts), parts
        assert parts[1] > 0.0  # a camera was rendered
        assert sum(parts) <= wall, (parts, wall)
    printed = str(f)
    for name in ("LastConversionSeconds", "LastRenderSeconds", "LastOutputSeconds"):
        assert name in printed


def test_timing_split_of_a_failed_update_excludes_the_render():
    f = textured_filter(textured_quad(*QUAD), texture(speckle(1)))
    f.Update()
    assert f.GetLastRenderSeconds() > 0.0
    f.SetInputData(1, None)
    run_expecting_error(f, "SHADING_TEXTURE needs a texture")
    assert f.GetLastRenderSeconds() == 0.0 and f.GetLastOutputSeconds() == 0.0


# ---------------------------------------------------------------------------------------------
# The kept texture

def test_texels_changed_in_place_and_modified_show():
    mesh, tex = textured_quad(*QUAD), texture(speckle(1))
    f = textured_filter(mesh, tex)
    before = render(f)
    texels = vtk_to_numpy(tex.GetPointData().GetScalars())  # a view of the VTK array
    texels[:] = 255 - texels
    tex.GetPointData().GetScalars().Modified()
    after = render(f)
    assert_differs(before, after)
    assert_same(after, fresh(f, mesh, tex))


def test_another_texture_object_shows():
    mesh = textured_quad(*QUAD)
    f = textured_filter(mesh, texture(speckle(1)))
    before = render(f)
    other = texture(speckle(2))
    f.SetInputData(1, other)
    after = render(f)
    assert_differs(before, after)
    assert_same(after, fresh(f, mesh, other))


def test_texture_kept_across_kernel_changes():
    """B-splines sample prefiltered coefficients, the other kernels the texels: switching between
    them must convert again (and switching back must not reuse the coefficients)."""
    mesh, tex = textured_quad(*QUAD), texture(speckle(3))
    f = textured_filter(mesh, tex)
    images = {}
    for kernel in (vtkDICRasterFilter.CATMULL_ROM, vtkDICRasterFilter.CUBIC_BSPLINE,
                   vtkDICRasterFilter.QUINTIC_BSPLINE, vtkDICRasterFilter.LINEAR,
                   vtkDICRasterFilter.CUBIC_BSPLINE, vtkDICRasterFilter.CATMULL_ROM):
        f.SetTextureInterpolation(kernel)
        images.setdefault(kernel, []).append(render(f))
        assert_same(images[kernel][-1], fresh(f, mesh, tex))
    assert_differs(images[vtkDICRasterFilter.CATMULL_ROM][0],
                   images[vtkDICRasterFilter.CUBIC_BSPLINE][0])


def test_texture_dropped_when_shading_changes_and_back():
    mesh, tex = textured_quad(*QUAD), texture(speckle(4))
    mesh.GetPointData().AddArray(numpy_to_vtk(np.array([0.0, 1.0, 2.0, 3.0]), deep=1))
    mesh.GetPointData().GetArray(1).SetName("val")
    f = textured_filter(mesh, tex, NodalArrayName="val")
    first = render(f)
    f.SetShadingToNodal()
    render(f)
    texels = vtk_to_numpy(tex.GetPointData().GetScalars())
    texels[:] = texels // 2
    tex.Modified()
    f.SetShadingToTexture()
    again = render(f)
    assert_differs(first, again)
    assert_same(again, fresh(f, mesh, tex))


# ---------------------------------------------------------------------------------------------
# Points changing from one update to the next, the rest kept

def test_points_changed_in_place_equal_a_fresh_filter():
    mesh, tex = textured_quad(*QUAD), texture(speckle(5))
    f = textured_filter(mesh, tex, OutputTruthArrays=True)
    before = render(f)
    pts = vtk_to_numpy(mesh.GetPoints().GetData())  # a view
    for step in range(3):
        pts[:, 0] += 0.21
        pts[2, 1] -= 0.13
        pts[:, 2] += 0.05 * step
        mesh.GetPoints().Modified()
        after = render(f)
        assert_differs(before, after)
        assert_same(after, fresh(f, mesh, tex))
        before = after


def test_displacement_changed_equals_a_fresh_filter():
    mesh, tex = textured_quad(*QUAD), texture(speckle(6))
    u = np.zeros((4, 3))
    disp = numpy_to_vtk(u, deep=1)
    disp.SetName("u")
    mesh.GetPointData().AddArray(disp)
    f = textured_filter(mesh, tex, DisplacementArrayName="u", OutputTruthArrays=True)
    before = render(f)
    view = vtk_to_numpy(disp)
    view[:, 0] = [0.3, 0.1, -0.2, 0.0]
    view[:, 1] = 0.15
    disp.Modified()
    after = render(f)
    assert_differs(before, after)
    assert_same(after, fresh(f, mesh, tex))


def test_connectivity_and_uv_changed_equal_a_fresh_filter():
    """Two triangles; the diagonal flipped, then the texture coordinates changed, then a cell
    added: each update sees the mesh as it is now."""
    pts = [(-3.5, -2.8, 0.0), (3.5, -2.8, 0.0), (3.5, 2.8, 0.4), (-3.5, 2.8, 0.0), (0.0, 0.0, 0.3)]
    mesh = ugrid(pts, [(dm.VTK_TRIANGLE, [0, 1, 2]), (dm.VTK_TRIANGLE, [0, 2, 3])])
    uv = numpy_to_vtk(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], dtype=float), deep=1)
    uv.SetName("uv")
    mesh.GetPointData().SetTCoords(uv)
    tex = texture(speckle(7))
    f = textured_filter(mesh, tex, OutputTruthArrays=True)
    images = [render(f)]

    cells = dm.vtkCellArray()
    for ids in ([0, 1, 3], [1, 2, 3]):
        cells.InsertNextCell(3, ids)
    mesh.SetCells(dm.VTK_TRIANGLE, cells)
    mesh.Modified()  # VTK 9.2's vtkUnstructuredGrid::SetCells does not
    images.append(render(f))
    assert_same(images[-1], fresh(f, mesh, tex))

    vtk_to_numpy(uv)[:, :] = vtk_to_numpy(uv)[:, ::-1] * 0.8
    uv.Modified()
    images.append(render(f))
    assert_same(images[-1], fresh(f, mesh, tex))

    mesh.InsertNextCell(dm.VTK_QUAD, 4, [0, 1, 2, 4])
    mesh.Modified()
    images.append(render(f))
    assert_same(images[-1], fresh(f, mesh, tex))
    for a, b in zip(images, images[1:]):
        assert_differs(a, b)


@pytest.mark.parametrize("bad", [4, 7, -1, 2**40])
def test_bad_connectivity_after_a_good_update_is_still_an_error(bad):
    """VTK accepts any id in a cell array; the filter must refuse one that is not a point (it
    indexed past its arrays: a garbage message for 7, a crash for 2^40)."""
    mesh = textured_quad(*QUAD)
    f = textured_filter(mesh, texture(speckle(8)))
    good = render(f)
    cells = dm.vtkCellArray()
    cells.InsertNextCell(4, [0, 1, 2, bad])
    mesh.SetCells(dm.VTK_QUAD, cells)
    mesh.Modified()
    run_expecting_error(f, f"cell 0 of the input uses point id {bad}, but the input has 4 points")
    cells = dm.vtkCellArray()
    cells.InsertNextCell(4, [0, 1, 2, 3])
    mesh.SetCells(dm.VTK_QUAD, cells)
    mesh.Modified()
    assert_same(render(f), good)


# ---------------------------------------------------------------------------------------------
# The kept renderers

CAMERA_CHANGES = [
    ("intrinsics", lambda c: c.SetIntrinsics(95.0, 91.0, 40.5, 30.5, 0.2)),
    ("pose", lambda c: c.SetPose([1, 0, 0, 0, -1, 0, 0, 0, -1], [0.3, -0.2, 10.5])),
    ("image size", lambda c: c.SetImageSize(W, H - 3)),
    ("distortion", lambda c: c.SetDistortion(-0.2, 0.05, 0.001, -0.002, 0.0)),
]


@pytest.mark.parametrize("change", [c[1] for c in CAMERA_CHANGES],
                         ids=[c[0] for c in CAMERA_CHANGES])
def test_a_changed_camera_is_rendered_as_it_is_now(change):
    mesh, tex = textured_quad(*QUAD), texture(speckle(9))
    cams = [camera("left"), camera("right")]
    f = textured_filter(mesh, tex, cameras=cams, OutputTruthArrays=True)
    f.Update()
    before = [array(image(f, b)).copy() for b in range(2)]
    change(cams[1])
    f.Update()
    w, h, _ = image(f, 1).GetDimensions()
    after = [array(image(f, b)).copy() for b in range(2)]
    reference = vtkDICRasterFilter()
    reference.SetShading(vtkDICRasterFilter.SHADING_TEXTURE)
    reference.SetSubSampling(2)
    reference.SetOutputTruthArrays(True)
    reference.SetInputData(mesh)
    reference.SetInputData(1, tex)
    reference.AddCamera(cams[1])
    reference.Update()
    np.testing.assert_array_equal(after[0], before[0])  # the unchanged camera
    assert after[1].shape != before[1].shape or not np.array_equal(after[1], before[1])
    for name in ("intensity", "depth", "element_id", "displacement_px"):
        np.testing.assert_array_equal(array(image(f, 1), name), array(image(reference), name),
                                      err_msg=name)


def test_a_distorted_camera_twice_then_changed_back():
    """A distorted camera's renderer holds its tile bounds: rendering it again, changing a
    coefficient and changing it back each give the fresh filter's image."""
    mesh, tex = textured_quad(*QUAD), texture(speckle(10))
    c = camera()
    c.SetDistortion(-0.25, 0.08, 0.0, 0.0, 0.0)
    f = textured_filter(mesh, tex, cameras=[c])
    first = render(f)
    mesh.GetPoints().Modified()
    assert_same(render(f), first)
    c.SetDistortion(-0.1, 0.08, 0.0, 0.0, 0.0)
    changed = render(f)
    assert_differs(first, changed)
    assert_same(changed, fresh(f, mesh, tex))
    c.SetDistortion(-0.25, 0.08, 0.0, 0.0, 0.0)
    assert_same(render(f), first)


@pytest.mark.parametrize("setting,value", [("SubSampling", 3), ("BackgroundValue", 7.0),
                                           ("CullBackFaces", True), ("OutputTruthArrays", True),
                                           ("MaximumGeometricError", 0.5)])
def test_changed_render_options_equal_a_fresh_filter(setting, value):
    # A curved quad9 seen from behind after the first render, so that culling and the geometric
    # tolerance both change the image.
    pts = [(-3, -2.5, 0), (3, -2.5, 0), (3, 2.5, 0), (-3, 2.5, 0), (0, -2.5, 0.8), (3, 0, 0.8),
           (0, 2.5, 0.8), (-3, 0, 0.8), (0, 0, 1.6)]
    mesh = ugrid(pts, [(dm.VTK_BIQUADRATIC_QUAD, range(9))],
                 [("val", np.linspace(0.0, 8.0, 9))])
    f = make_filter(mesh, Shading=vtkDICRasterFilter.SHADING_NODAL, NodalArrayName="val")
    f.GetCamera(0).SetPose([1, 0, 0, 0, 1, 0, 0, 0, 1], [0, 0, 10.0])  # looking along +z
    first = render(f)
    getattr(f, "Set" + setting)(value)
    after = render(f)
    assert_same(after, fresh(f, mesh))
    if setting != "OutputTruthArrays":
        assert_differs(first, after)


# ---------------------------------------------------------------------------------------------
# The output images own Core's buffers (no copy); the filter's renderers take them back only
# once VTK has dropped them

def test_an_image_held_across_updates_keeps_its_values():
    mesh, tex = textured_quad(*QUAD), texture(speckle(11))
    f = textured_filter(mesh, tex, OutputTruthArrays=True)
    f.Update()
    held = image(f)  # a reference of our own: the next update must not write into its memory
    saved = {name: array(held, name).copy() for name in ("intensity", "depth", "displacement_px")}
    views = {name: array(held, name) for name in saved}
    for step in range(3):
        vtk_to_numpy(mesh.GetPoints().GetData())[:, 0] += 0.3
        mesh.GetPoints().Modified()
        f.Update()
        assert image(f) is not held
        assert_differs({"intensity": saved["intensity"]}, {"intensity": array(image(f))})
    for name in saved:
        np.testing.assert_array_equal(array(held, name), saved[name], err_msg=name)
        np.testing.assert_array_equal(views[name], saved[name], err_msg=name)


def test_output_arrays_outlive_the_filter_and_can_grow():
    mesh, tex = textured_quad(*QUAD), texture(speckle(12))
    f = textured_filter(mesh, tex, OutputTruthArrays=True)
    f.Update()
    img = dm.vtkImageData()
    img.ShallowCopy(image(f))
    saved = array(img).copy()
    reference = fresh(f, mesh, tex)
    del f
    import gc
    gc.collect()
    np.testing.assert_array_equal(array(img), saved)
    assert_same(reference, {name: array(img, name) for name in reference})
    pd = img.GetPointData()
    assert pd.GetArray("intensity").IsA("vtkDoubleArray")
    assert pd.GetArray("depth").IsA("vtkDoubleArray")
    assert pd.GetArray("element_id").IsA("vtkIdTypeArray")
    assert pd.GetArray("mesh_id").IsA("vtkIntArray")
    assert pd.GetArray("displacement_px").GetNumberOfComponents() == 2
    # Growing an array moves it into VTK's own allocation, the values kept.
    intensity = pd.GetArray("intensity")
    n = intensity.GetNumberOfTuples()
    for k in range(5000):
        intensity.InsertNextValue(float(k))
    grown = vtk_to_numpy(intensity)
    np.testing.assert_array_equal(grown[:n], saved.ravel())
    assert grown[n + 4999] == 4999.0


def test_rgb_image_rows_and_channels():
    rgb = np.stack([speckle(13), speckle(14), speckle(15)], axis=-1)
    mesh = textured_quad(*QUAD)
    f = textured_filter(mesh, texture(rgb), SubSampling=1)
    color = render(f)["intensity"]
    assert color.shape == (H, W, 3)
    for c in range(3):
        g = textured_filter(mesh, texture(rgb[..., c]), SubSampling=1)
        # Grey Catmull-Rom takes a SIMD path that agrees with the RGB one to rounding.
        np.testing.assert_allclose(render(g)["intensity"], color[..., c], rtol=0, atol=1e-9)


def test_estimate_counts_every_kept_renderers_tile_buffers():
    """Each camera's renderer keeps its workers' tile buffers between updates: the per-thread
    part is one worker's buffers in every camera's renderer, still multiplied by the workers."""
    mesh, tex = textured_quad(*QUAD), texture(speckle(16))
    one = textured_filter(mesh, tex, NumberOfThreads=3)
    two = textured_filter(mesh, tex, NumberOfThreads=3, cameras=[camera("a"), camera("b")])
    per_thread = []
    for f in (one, two):
        total = f.EstimateMemory()
        assert total == (f.GetEstimatedGeometryMemory() + f.GetEstimatedFramesMemory()
                         + 3 * f.GetEstimatedPerThreadMemory())
        per_thread.append(f.GetEstimatedPerThreadMemory())
    assert per_thread[1] == 2 * per_thread[0] > 0
    # Rendering camera 1 only builds no renderer for camera 0; once both were built, both count.
    two.SetActiveCamera(1)
    two.EstimateMemory()
    assert two.GetEstimatedPerThreadMemory() == per_thread[0]
    two.SetActiveCamera(-1)
    two.Update()
    two.SetActiveCamera(1)
    two.EstimateMemory()
    assert two.GetEstimatedPerThreadMemory() == per_thread[1]


def test_cells_edited_in_place_equal_a_fresh_filter():
    """VTK 9.2 bumps no modification time when a cell array's cells or a grid's cell types are
    edited in place (ReplaceCellAtId, SetValue): only the grid's own Modified() tells the
    pipeline. Whatever the filter keeps of the mesh must still see such edits."""
    pts = [(-3.5, -2.8, 0.0), (3.5, -2.8, 0.0), (3.5, 2.8, 0.4), (-3.5, 2.8, 0.0), (0.0, 0.0, 0.3)]
    mesh = ugrid(pts, [(dm.VTK_TRIANGLE, [0, 1, 4]), (dm.VTK_TRIANGLE, [1, 2, 4]),
                       (dm.VTK_TRIANGLE, [2, 3, 4])])
    mesh.GetPointData().AddArray(numpy_to_vtk(np.array([0.0, 10.0, 20.0, 30.0, 40.0]), deep=1))
    mesh.GetPointData().GetArray(0).SetName("val")
    f = make_filter(mesh, Shading=vtkDICRasterFilter.SHADING_NODAL, NodalArrayName="val",
                    OutputTruthArrays=True, SkipUnsupportedCells=True)
    images = [render(f)]
    mesh.GetCells().ReplaceCellAtId(1, 3, [1, 2, 3])
    mesh.Modified()
    images.append(render(f))
    assert_same(images[-1], fresh(f, mesh))
    # Only cell 2's type changes: a three-point polygon, which is skipped.
    mesh.GetCellTypesArray().SetValue(2, dm.VTK_POLYGON)
    mesh.Modified()
    images.append(render(f))
    g = make_filter(mesh, Shading=vtkDICRasterFilter.SHADING_NODAL, NodalArrayName="val",
                    OutputTruthArrays=True, SkipUnsupportedCells=True)
    assert_same(images[-1], render(g))
    for a, b in zip(images, images[1:]):
        assert_differs(a, b)


def test_conversion_reads_every_storage_the_same():
    """The conversion reads a vtkUnstructuredGrid's cell array directly (64- or 32-bit ids) and
    the point arrays through their own value types: 32-bit ids, float points, integer nodal
    values, 3-component texture coordinates and a vtkPolyData give the same image bit for bit
    (coordinates and values exactly representable in every type)."""
    xy = np.array([(-3.5, -2.75), (0.25, -2.875), (3.5, -2.5), (-3.25, 0.125), (0.5, 0.375),
                   (3.375, -0.25), (-3.5, 2.75), (-0.125, 2.625), (3.5, 2.875)])
    pts = np.c_[xy, 0.125 * np.arange(9)]
    tris = [(0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4), (3, 4, 7), (3, 7, 6), (4, 5, 8),
            (4, 8, 7)]
    val = np.arange(9) * 7 % 9 * 16
    uv = np.c_[(xy + 4.0) / 8.0, np.full(9, 0.5)]
    tex = texture(speckle(17))

    def grid(ids64=True, points=np.float64, values=np.float64, polydata=False):
        data = dm.vtkPolyData() if polydata else dm.vtkUnstructuredGrid()
        p = vtkPoints()
        p.SetData(numpy_to_vtk(pts.astype(points), deep=1))
        data.SetPoints(p)
        cells = dm.vtkCellArray()
        if not ids64:
            cells.Use32BitStorage()
        for t in tris:
            cells.InsertNextCell(3, t)
        if polydata:
            data.SetPolys(cells)
        else:
            data.SetCells(dm.VTK_TRIANGLE, cells)
        a = numpy_to_vtk(val.astype(values), deep=1)
        a.SetName("val")
        data.GetPointData().AddArray(a)
        t = numpy_to_vtk(uv.astype(points), deep=1)
        t.SetName("uv")
        data.GetPointData().SetTCoords(t)
        return data

    variants = [grid(), grid(ids64=False), grid(points=np.float32), grid(values=np.int16),
                grid(polydata=True)]
    for shading in ("nodal", "texture"):
        results = []
        for mesh in variants:
            if shading == "nodal":
                f = make_filter(mesh, Shading=vtkDICRasterFilter.SHADING_NODAL,
                                NodalArrayName="val", OutputTruthArrays=True)
            else:
                f = textured_filter(mesh, tex, OutputTruthArrays=True)
            results.append(render(f))
        for r in results[1:]:
            assert_same(r, results[0])
        assert np.count_nonzero(results[0]["element_id"] >= 0) > 0.5 * W * H
