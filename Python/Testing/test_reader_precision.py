"""Doubles from file to pixel: every reader path of dicraster.read_mesh (Exodus II,
VTU, VTP, .pvd and .series collections) and the source the command line renders from
(planar_texture_coordinates over it) deliver the file's float64 coordinates and displacements
exactly, for coordinates that float32 cannot represent (0.1 + k 1e-12), and warn where the file
itself stores float32."""
import json
import os
import warnings

import numpy as np
import pytest
from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkCommonCore import VTK_DOUBLE, vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_QUAD, VTK_QUADRATIC_QUAD, vtkUnstructuredGrid

import dicraster
from dicraster import readers
from dicraster.timeseries import TimeSeriesSource
from sequence_fixtures import run, subprocess_tests

TIMES = [0.0, 0.5, 1.0]


def fine_points(n=4):
    """(n+1)^2 points of a plate near 0.1 mm whose every coordinate is off float32's grid:
    0.1 + i * 0.05 + j * 1e-12 ... (float32 spacing near 0.1 is 7.5e-9)."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    k = (i * (n + 1) + j).ravel()
    x = 0.1 + 0.05 * i.ravel() + 1e-12 * (k + 1)
    y = 0.1 + 0.05 * j.ravel() + 3e-12 * (k + 1)
    z = 1e-3 + 1e-13 * (k + 1)
    p = np.column_stack([x, y, np.broadcast_to(z, x.shape)])
    assert not np.any(p.astype(np.float32).astype(np.float64) == p)  # none representable
    return p


def displacement(points, t):
    """A displacement whose values float32 cannot hold either."""
    return t * np.column_stack([1e-3 + 1e-13 * points[:, 0] * 1e9, 2e-3 + points[:, 1] * 1e-11,
                                np.full(len(points), 1e-12)])


def plate(n=4, dtype=np.float64, t=None):
    """n x n quad4 cells over fine_points, as a vtkUnstructuredGrid with points of `dtype` and,
    for a time t, the point array DISP of the same type."""
    pts = fine_points(n)
    grid = vtkUnstructuredGrid()
    vp = vtkPoints()
    vp.SetData(ns.numpy_to_vtk(pts.astype(dtype), deep=1))
    grid.SetPoints(vp)
    for a in range(n):
        for b in range(n):
            c = a * (n + 1) + b
            grid.InsertNextCell(VTK_QUAD, 4, [c, c + n + 1, c + n + 2, c + 1])
    if t is not None:
        arr = ns.numpy_to_vtk(displacement(pts, t).astype(dtype), deep=1)
        arr.SetName("DISP")
        grid.GetPointData().AddArray(arr)
    return grid


class History(TimeSeriesSource):
    """The plate with DISP at TIMES, for vtkExodusIIWriter's WriteAllTimeSteps."""

    def __init__(self, dtype):
        super().__init__(TIMES)
        self.dtype = dtype

    def frame(self, t):
        return plate(dtype=self.dtype, t=t)


def write_exodus(path, dtype=np.float64):
    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    writer = vtkExodusIIWriter()
    writer.SetFileName(str(path))
    source = History(dtype)  # kept alive while the writer pulls from it
    writer.SetInputConnection(source.GetOutputPort())
    writer.WriteAllTimeStepsOn()
    writer.SetStoreDoubles(1 if dtype == np.float64 else 0)
    writer.Write()
    assert os.path.isfile(path)
    return str(path)


def write_xml(path, data):
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter, vtkXMLUnstructuredGridWriter

    writer = vtkXMLPolyDataWriter() if str(path).endswith(".vtp") else \
        vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(data)
    assert writer.Write() == 1
    return str(path)


def as_polydata(grid):
    from vtkmodules.vtkFiltersGeometry import vtkGeometryFilter

    f = vtkGeometryFilter()
    f.SetInputData(grid)
    f.Update()
    return f.GetOutput()


def output(algorithm, t=None):
    algorithm.UpdateTimeStep(t) if t is not None else algorithm.Update()
    return algorithm.GetOutputDataObject(0)


def points_of(data):
    return ns.vtk_to_numpy(data.GetPoints().GetData())


def assert_exact(data, t=None):
    """The data's points are fine_points exactly (in float64), in some order, with DISP the
    exact displacement at t for each point."""
    assert data.GetPoints().GetDataType() == VTK_DOUBLE, data.GetPoints().GetData().GetClassName()
    got = points_of(data)
    expected = fine_points()
    # Each read point is one of the written ones, bit for bit (== in float64), and all are there.
    order = np.lexsort(got.T[::-1])
    ref = np.lexsort(expected.T[::-1])
    assert got.shape == expected.shape
    assert np.array_equal(got[order], expected[ref]), np.abs(got[order] - expected[ref]).max()
    if t is not None:
        disp = data.GetPointData().GetArray("DISP")
        assert disp is not None and disp.GetDataType() == VTK_DOUBLE, disp
        assert np.array_equal(ns.vtk_to_numpy(disp)[order], displacement(expected, t)[ref])


def no_precision_warning(caught):
    return not [w for w in caught if "float32" in str(w.message)]


def test_exodus_coordinates_and_displacements_arrive_as_written(tmp_path):
    path = write_exodus(tmp_path / "fine.e")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = dicraster.read_mesh(path)
        assert readers.time_steps_of(mesh) == TIMES
        for t in TIMES:
            data = output(mesh, t)
            assert_exact(data, t)
            # The Exodus reader's own array, used to map its points to the file's, is not passed on.
            assert data.GetPointData().GetArray(readers.IMPLICIT_NODE_ID) is None
    assert no_precision_warning(caught), [str(w.message) for w in caught]
    # Without the conversion the points would be float32: vtkExodusIIReader on its own.
    from vtkmodules.vtkIOExodus import vtkExodusIIReader
    raw = vtkExodusIIReader()
    raw.SetFileName(path)
    raw.Update()
    leaf = raw.GetOutput().GetBlock(0).GetBlock(0)
    assert not np.array_equal(points_of(leaf).astype(np.float64), fine_points())


def test_the_cli_source_keeps_the_doubles(tmp_path):
    """The CLI renders planar_texture_coordinates(read_mesh(path)) (cli.run_render)."""
    for path in (write_exodus(tmp_path / "fine.e"), write_xml(tmp_path / "fine.vtu", plate(t=1.0))):
        source = readers.planar_texture_coordinates(dicraster.read_mesh(path))
        data = output(source, 1.0 if path.endswith(".e") else None)
        assert_exact(data, 1.0)
        assert data.GetPointData().GetTCoords() is not None


def test_exodus_demo_file_keeps_its_structure(tmp_path):
    """The demo's own file (platehole.write_exodus: one quad8 block, DISPX/DISPY/DISPZ, 3 steps)
    through read_mesh: the same cells, time steps and DISP vector as before, points in double
    and equal to the mesh that was written."""
    from dicraster import platehole

    p = platehole.PlateWithHole(frames=3, side_elements=2, long_elements=3, radial_elements=2)
    path = platehole.write_exodus(tmp_path / "plate.e", p)
    points, cells, _ = platehole.plate_mesh(p)
    mesh = dicraster.read_mesh(path)
    assert readers.time_steps_of(mesh) == p.times()
    data = output(mesh, 1.0)
    assert data.GetNumberOfCells() == len(cells)
    assert {data.GetCellType(c) for c in range(data.GetNumberOfCells())} == {VTK_QUADRATIC_QUAD}
    assert data.GetPoints().GetDataType() == VTK_DOUBLE
    got = points_of(data)
    # Each cell's nodes are the written cell's nodes, exactly.
    conn = ns.vtk_to_numpy(data.GetCells().GetConnectivityArray()).reshape(len(cells), 8)
    assert np.array_equal(got[conn], points[cells])
    disp = data.GetPointData().GetArray(platehole.DISPLACEMENT)
    assert disp is not None and disp.GetNumberOfComponents() == 3
    assert disp.GetDataType() == VTK_DOUBLE
    ux, uy = platehole.kirsch_displacement(got[:, 0], got[:, 1], p, 1.0)
    assert np.array_equal(ns.vtk_to_numpy(disp)[:, 0], ux)
    assert np.array_equal(ns.vtk_to_numpy(disp)[:, 1], uy)


@pytest.mark.parametrize("ext", [".vtu", ".vtp"])
def test_xml_files_keep_their_doubles(tmp_path, ext):
    grid = plate(t=0.5)
    path = write_xml(tmp_path / f"fine{ext}", grid if ext == ".vtu" else as_polydata(grid))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert_exact(output(dicraster.read_mesh(path)), 0.5)
    assert no_precision_warning(caught)


@pytest.mark.parametrize("kind", ["pvd", "series"])
def test_collections_keep_their_doubles(tmp_path, kind):
    files = [write_xml(tmp_path / f"step{k}.vtu", plate(t=t)) for k, t in enumerate(TIMES)]
    if kind == "pvd":
        path = tmp_path / "run.pvd"
        path.write_text('<VTKFile type="Collection"><Collection>' + "".join(
            f'<DataSet timestep="{t}" file="{os.path.basename(f)}"/>'
            for t, f in zip(TIMES, files)) + "</Collection></VTKFile>")
    else:
        path = tmp_path / "run.vtu.series"
        path.write_text(json.dumps({"file-series-version": "1.0", "files": [
            {"name": os.path.basename(f), "time": t} for t, f in zip(TIMES, files)]}))
    mesh = dicraster.read_mesh(path)
    for t in TIMES:
        assert_exact(output(mesh, t), t)


def single_warnings(caught):
    return [str(w.message) for w in caught if "float32" in str(w.message)]


def test_float32_exodus_file_warns(tmp_path):
    path = write_exodus(tmp_path / "single.e", np.float32)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = dicraster.read_mesh(path)
        data = output(mesh, 1.0)
    found = single_warnings(caught)
    assert len(found) == 1 and "single.e" in found[0] and "coordinates" in found[0], found
    # What it reads is the file's floats, widened.
    got = points_of(data)
    assert np.array_equal(np.sort(got, axis=0),
                          np.sort(fine_points().astype(np.float32).astype(np.float64), axis=0))


@pytest.mark.parametrize("ext", [".vtu", ".vtp"])
def test_float32_xml_file_warns_once(tmp_path, ext):
    grid = plate(dtype=np.float32, t=1.0)
    path = write_xml(tmp_path / f"single{ext}", grid if ext == ".vtu" else as_polydata(grid))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = dicraster.read_mesh(path)
        output(mesh)
        mesh.Modified()
        output(mesh)
    found = single_warnings(caught)
    assert len(found) == 1, found
    assert f"single{ext}" in found[0] and "point coordinates" in found[0] and "DISP" in found[0]


@subprocess_tests
def test_command_line_warns_for_a_float32_file(tmp_path):
    path = write_xml(tmp_path / "single.vtu", plate(dtype=np.float32, t=1.0))
    r = run("render", "--input", path, "-d", "DISP", "--speckle", "4px", "--stereo-angle", "20",
            "--image-size", "64x48", "-q", "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    lines = [line for line in r.stderr.splitlines() if "float32" in line]
    assert len(lines) == 1 and lines[0].startswith("dicraster: warning:"), r.stderr
