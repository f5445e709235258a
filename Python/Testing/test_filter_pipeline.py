"""vtkDICRasterFilter in pipelines: truth arrays, time steps, vtkExodusIIReader, camera names,
progress, cancellation, threads and back faces, against filter_reference.py's pinhole. Run with
    cmake/with-env.sh build/env.sh /usr/bin/python3 -m pytest -q \
        Python/Testing/test_filter_pipeline.py
"""
import numpy as np
import pytest

from dicraster import vtkDICRasterFilter
from dicraster.timeseries import TimeSeriesSource
from vtkmodules.vtkCommonCore import vtkCommand, vtkIntArray
import vtkmodules.vtkCommonDataModel as dm
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP

from filter_reference import (D, F, H, PLANE, W, Messages, assert_coverage, camera, coverage,
                              image, make_filter, plane_point, project, ray_point, sensor, ugrid,
                              unit_quad)


def test_truth_arrays_rigid_translation():
    """2 x 2 quad8 patch on a tilted plane, translated by u: displacement_px is
    project(x) - project(x - u) of the point x seen, element_id the cell containing x - u."""
    u = np.array([0.13, -0.07, 0.2])
    xs, ys = [-2.4, -0.3, 2.1], [-1.8, 0.2, 1.6]
    index = {}
    pts = []

    def node(x, y):
        if (x, y) not in index:
            index[(x, y)] = len(pts)
            pts.append(plane_point(x, y))
        return index[(x, y)]

    cells = []
    for b in range(2):
        for a in range(2):
            xa, xb, ya, yb = xs[a], xs[a + 1], ys[b], ys[b + 1]
            xm, ym = 0.5 * (xa + xb), 0.5 * (ya + yb)
            cells.append((dm.VTK_QUADRATIC_QUAD, [node(xa, ya), node(xb, ya), node(xb, yb),
                                                  node(xa, yb), node(xm, ya), node(xb, ym),
                                                  node(xm, yb), node(xa, ym)]))
    g = ugrid(pts, cells, [("u", np.tile(u, (len(pts), 1)))])
    f = make_filter(g, SubSampling=3, DisplacementArrayName="u", OutputTruthArrays=True)
    f.Update()
    img = image(f)
    dpx, ids = sensor(img, "displacement_px"), sensor(img, "element_id")
    depth = sensor(img, "depth")
    moved = (PLANE[0] + u[2] - PLANE[1] * u[0] - PLANE[2] * u[1], PLANE[1], PLANE[2])
    checked = 0
    for v in range(H):
        for uu in range(W):
            X = ray_point(uu, v, moved)
            ref = X - u
            a, b = np.searchsorted(xs, ref[0]) - 1, np.searchsorted(ys, ref[1]) - 1
            margin = min(np.abs(ref[0] - np.array(xs)).min(), np.abs(ref[1] - np.array(ys)).min())
            if margin < 1e-3:
                continue
            if 0 <= a < 2 and 0 <= b < 2:
                assert ids[v, uu] == 2 * b + a, (uu, v)
                assert depth[v, uu] == pytest.approx(D - X[2], abs=1e-9)
                assert np.allclose(dpx[v, uu], project(X) - project(ref), atol=1e-7), (uu, v)
                checked += 1
            else:
                assert ids[v, uu] == -1 and np.all(np.isnan(dpx[v, uu]))
    assert checked > 1000


class TimeSource(TimeSeriesSource):
    """A quad4 with point data "disp" = t * STEP at time t, TIME_STEPS 0, 1, 2."""

    STEP = np.array([0.23, -0.17, 0.0])
    PTS = [(-2.03, -1.52, 0.0), (1.07, -1.52, 0.0), (1.07, 1.04, 0.0), (-2.03, 1.04, 0.0)]

    def __init__(self):
        super().__init__([0.0, 1.0, 2.0])
        self.requested = []

    def frame(self, t):
        self.requested.append(t)
        return ugrid(self.PTS, [(dm.VTK_QUAD, [0, 1, 2, 3])],
                     [("disp", np.tile(t * self.STEP, (4, 1)))])


def test_time_steps_render_the_requested_time():
    src = TimeSource()
    f = vtkDICRasterFilter()
    f.SetInputConnection(src.GetOutputPort())
    f.AddCamera(camera())
    f.SetSubSampling(1)
    f.SetDisplacementArrayName("disp")
    f.SetOutputTruthArrays(True)
    f.UpdateInformation()
    assert f.GetOutputInformation(0).Get(SDDP.TIME_STEPS()) == (0.0, 1.0, 2.0)
    assert f.GetOutputInformation(0).Get(SDDP.TIME_RANGE()) == (0.0, 2.0)
    for t in (2.0, 1.0):
        f.UpdateTimeStep(t)
        assert src.requested[-1] == t
        out = f.GetOutput()
        assert out.GetInformation().Get(dm.vtkDataObject.DATA_TIME_STEP()) == t
        img = out.GetBlock(0)
        moved = [tuple(np.array(p) + t * TimeSource.STEP) for p in TimeSource.PTS]
        assert_coverage(sensor(img), coverage([project(moved)], 1), 1)
        dpx = sensor(img, "displacement_px")[sensor(img) > 0]
        assert np.allclose(dpx, [F * t * 0.23 / D, F * t * 0.17 / D], atol=1e-9)


# ---------------------------------------------------------------------------------------------
# vtkExodusIIReader: ApplyDisplacements off + DisplacementArrayName is the right way.

def test_exodus_reader_apply_displacements_pitfall(tmp_path):
    exodus = pytest.importorskip("vtkmodules.vtkIOExodus")

    class HexSource(TimeSource):
        def frame(self, t):
            pts = [(x, y, z) for z in (0.0, 0.5) for x, y, _ in self.PTS]
            g = ugrid(pts, [(dm.VTK_HEXAHEDRON, range(8))],
                      [("DISP", np.tile(t * self.STEP, (8, 1)))])
            block = vtkIntArray()
            block.SetName("ElementBlockIds")
            block.InsertNextValue(1)
            g.GetCellData().AddArray(block)
            return g

    path = str(tmp_path / "plate.e")
    source = HexSource()
    writer = exodus.vtkExodusIIWriter()
    writer.SetInputConnection(source.GetOutputPort())
    writer.SetFileName(path)
    writer.WriteAllTimeStepsOn()
    writer.Write()

    top = [(x, y, 0.5) for x, y, _ in TimeSource.PTS]

    def render(apply_displacements, array_name):
        reader = exodus.vtkExodusIIReader()
        reader.SetFileName(path)
        reader.UpdateInformation()
        reader.SetAllArrayStatus(exodus.vtkExodusIIReader.NODAL, 1)
        reader.SetApplyDisplacements(apply_displacements)
        f = vtkDICRasterFilter()
        f.SetInputConnection(reader.GetOutputPort())
        f.AddCamera(camera())
        f.SetSubSampling(1)
        f.SetOutputTruthArrays(True)
        if array_name:
            f.SetDisplacementArrayName(array_name)
        f.UpdateInformation()
        assert f.GetOutputInformation(0).Get(SDDP.TIME_STEPS()) == (0.0, 1.0, 2.0)
        f.UpdateTimeStep(2.0)
        return image(f)

    def expected(shift):
        return coverage([project([tuple(np.array(p) + shift * TimeSource.STEP) for p in top])], 1)

    right = render(False, "DISP")  # reference points + displacement array
    assert_coverage(sensor(right), expected(2.0), 1, allowed=4)
    dpx = sensor(right, "displacement_px")[sensor(right) > 0]
    assert np.allclose(dpx, [F * 0.46 / (D - 0.5), F * 0.34 / (D - 0.5)], atol=1e-5)

    # Default reader: the image is right, but the points are already deformed, so the truth
    # displacement is lost ...
    lost = render(True, None)
    assert_coverage(sensor(lost), expected(2.0), 1, allowed=4)
    assert np.allclose(sensor(lost, "displacement_px")[sensor(lost) > 0], 0.0)
    # ... and naming the array as well applies the displacement twice.
    twice = render(True, "DISP")
    assert_coverage(sensor(twice), expected(4.0), 1, allowed=4)


# ---------------------------------------------------------------------------------------------
# Cameras, names, progress, cancellation, modification time

def test_block_names_progress_and_camera_mtime():
    left, right = camera("left"), camera("right", w=40, h=30)
    f = make_filter(unit_quad(), cameras=[left, right])
    progress = []
    f.AddObserver(vtkCommand.ProgressEvent, lambda o, e: progress.append(o.GetProgress()))
    f.Update()
    out = f.GetOutput()
    assert out.GetNumberOfBlocks() == 2
    names = [out.GetMetaData(i).Get(dm.vtkCompositeDataSet.NAME()) for i in range(2)]
    assert names == ["left", "right"]
    assert out.GetBlock(1).GetDimensions() == (40, 30, 1)
    assert progress and progress == sorted(progress) and progress[-1] == 1.0
    assert any(0.0 < p < 1.0 for p in progress)
    # Two default-named cameras still give two distinct block names.
    f2 = make_filter(unit_quad(), cameras=[camera(), camera()])
    f2.Update()
    o2 = f2.GetOutput()
    assert len({o2.GetMetaData(i).Get(dm.vtkCompositeDataSet.NAME()) for i in range(2)}) == 2
    # Moving a camera re-executes the filter.
    before = sensor(out.GetBlock(0)).copy()
    left.SetPose([1, 0, 0, 0, -1, 0, 0, 0, -1], [0.5, 0, D])
    f.Update()
    assert not np.array_equal(before, sensor(f.GetOutput().GetBlock(0)))
    text = str(f)
    for prop in ("DisplacementArrayName", "Shading", "NodalArrayName", "TextureInterpolation",
                 "AnalyticFunction", "AnalyticParameters", "AnalyticDomain", "SubSampling",
                 "BackgroundValue", "NumberOfThreads", "OutputTruthArrays", "CullBackFaces",
                 "SkipUnsupportedCells", "TextureCoordinatesArrayName", "NumberOfCameras"):
        assert prop in text


def test_threads_do_not_change_the_image():
    images = []
    for threads in (1, 0):
        f = make_filter(unit_quad(), NumberOfThreads=threads, SubSampling=4)
        f.Update()
        images.append(sensor(image(f)).copy())
    assert np.array_equal(images[0], images[1])


def test_back_faces_render_by_default_and_cull_on_request():
    # Nodes clockwise seen from the camera: the camera looks at the back of the quad.
    back = ugrid([(-2, -1.5, 0), (-2, 1.5, 0), (2, 1.5, 0), (2, -1.5, 0)],
                 [(dm.VTK_QUAD, [0, 1, 2, 3])])
    f = make_filter(back, SubSampling=1)
    f.Update()
    assert sensor(image(f)).sum() > 100
    f.SetCullBackFaces(True)
    m = Messages(f)
    f.Update()
    assert sensor(image(f)).sum() == 0
    assert any("back-facing: 1" in w for w in m.warnings), m.warnings


def test_abort_leaves_the_output_empty_and_the_filter_usable():
    f = make_filter(unit_quad(), cameras=[camera(), camera()])
    m = Messages(f)
    f.AddObserver(vtkCommand.ProgressEvent, lambda o, e: o.SetAbortExecute(1))
    f.Update()
    assert f.GetOutput().GetNumberOfBlocks() == 0
    assert any("cancel" in w.lower() for w in m.warnings), m.warnings
    f.RemoveAllObservers()
    Messages(f)
    f.SetAbortExecute(0)
    f.Modified()
    f.Update()
    assert f.GetOutput().GetNumberOfBlocks() == 2
