"""Mesh readers set up the way vtkDICRasterFilter needs them, and planar texture coordinates.

The filter wants the REFERENCE (undeformed) points plus a displacement array, so that it can
place the material point seen at each pixel in both configurations. vtkExodusIIReader adds the
displacement to the points by default (ApplyDisplacements on): fed to the filter together with
the displacement array, the deformation would be applied twice. read_mesh() switches that off.
Series of .vtu/.vtp files (.pvd, .series) must likewise hold reference points and a displacement
array, as MOOSE's and most solvers' outputs do.

Precision: every path delivers the coordinates (and the nodal arrays) in the precision the file
stores them in, float64 when it has doubles, and warns (UserWarning) where the file itself stores
them as float32 (rounded to about 6e-8 relative before the double-precision engine sees them).
VTK's XML and legacy readers keep the stored type; vtkExodusIIReader does not (it rounds the
coordinates to float, keeping the nodal variables double), see ExodusCoordinates.
"""
import contextlib
import json
import os
import sys
import tempfile
import warnings
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import (vtkCompositeDataSet, vtkDataObjectTreeIterator,
                                           vtkDataSet, vtkUnstructuredGrid)
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP

from .timeseries import TimeSeriesSource
from .vtkerrors import ErrorCollector

EXODUS_EXTENSIONS = (".e", ".exo", ".ex2", ".exii", ".g", ".gen")


class MeshError(ValueError):
    """A mesh file that cannot be used, with the reason."""


@contextlib.contextmanager
def captured_stderr(sink):
    """Collects what C libraries write to file descriptor 2 (the Exodus library prints its
    errors there, several lines each) into the list `sink`, one string per line."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield sink
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.extend(line.strip() for line in tmp.read().decode("utf-8", "replace")
                        .splitlines() if line.strip())


# An Exodus II file is a netCDF file: classic/64-bit offset/CDF-5 or netCDF-4 (HDF5) magic.
EXODUS_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


class ExodusCoordinates:
    """The node coordinates of an Exodus II file in the type the file stores them in, read through
    VTK's netCDF reader (an Exodus II file is a netCDF file: coordx, coordy, coordz over
    num_nodes), to replace vtkExodusIIReader's float32 points.

    Why not ParaView 5.11's vtkIOSSReader, which keeps doubles? It differs from vtkExodusIIReader
    in what the rest of the package relies on: it applies the displacements by default, names its
    id arrays differently, and on a truncated file advertises only the time steps it can read
    (vtkExodusIIReader reads the missing ones as 0, which check_time_steps reports as truncation).
    So vtkExodusIIReader keeps giving the blocks, cells (its node orders), variables and time
    steps, and only its points are replaced: each leaf's point k is the file's node
    ImplicitNodeId[k] - 1 (vtkExodusIIReader's 1-based file index of the node), checked against
    the reader's float points (they must be these doubles rounded to float)."""

    def __init__(self, path):
        self.path = path
        self.xyz = None       # n x 3 float64, or None where the coordinates could not be read
        self.stored = None    # the file's coordinate type: "float64", "float32" or None
        self.problem = None   # why they could not be read (the points then stay float32)
        self._warned = False
        self._read()

    def _read(self):
        from vtkmodules.vtkIONetCDF import vtkNetCDFReader

        reader = vtkNetCDFReader()
        reader.SetFileName(self.path)
        lines = []
        errors = ErrorCollector(reader)
        try:
            with captured_stderr(lines):
                reader.UpdateMetaData()
                names = [reader.GetVariableArrayName(i)
                         for i in range(reader.GetNumberOfVariableArrays())]
                axes = [n for n in ("coordx", "coordy", "coordz") if n in names]
                if "coordx" not in axes or "coordy" not in axes:
                    self.problem = "no coordx/coordy variables (an old single 'coord' layout?)"
                    return
                for n in names:
                    reader.SetVariableArrayStatus(n, 1 if n in axes else 0)
                reader.SetDimensions("(num_nodes)")
                reader.Update()
        finally:
            errors.close()
        out = reader.GetOutputDataObject(0)
        arrays = [out.GetPointData().GetArray(n) if out is not None else None for n in axes]
        if errors.messages or any(a is None for a in arrays):
            self.problem = (errors.messages or lines or ["the netCDF reader read nothing"])[0]
            return
        columns = [numpy_support.vtk_to_numpy(a) for a in arrays]
        self.stored = "float32" if any(c.dtype == np.float32 for c in columns) else \
            str(np.result_type(*columns))
        if len(columns) == 2:  # a 2-D mesh: z = 0
            columns.append(np.zeros_like(columns[0]))
        self.xyz = np.column_stack([c.astype(np.float64) for c in columns])

    def apply(self, leaf):
        """A shallow copy of the Exodus reader's leaf with the file's coordinates as its points
        (float64 when the file stores doubles) and without the ImplicitNodeId array."""
        copy = leaf.NewInstance()
        copy.ShallowCopy(leaf)
        pd = copy.GetPointData()
        ids = pd.GetArray(IMPLICIT_NODE_ID)
        pd.RemoveArray(IMPLICIT_NODE_ID)
        if self.xyz is None or ids is None or leaf.GetPoints() is None:
            if self.xyz is None and not self._warned:  # once, when it matters (a mesh is read)
                self._warned = True
                warnings.warn(f"{self.path}: the coordinates could not be read in double "
                              f"precision ({self.problem}); they are vtkExodusIIReader's "
                              "float32 ones", UserWarning, stacklevel=2)
            return copy
        index = numpy_support.vtk_to_numpy(ids).astype(np.int64) - 1
        if index.size and (index.min() < 0 or index.max() >= len(self.xyz)):
            raise MeshError(f"{self.path}: node ids outside the file's {len(self.xyz)} nodes")
        xyz = self.xyz[index]
        rounded = numpy_support.vtk_to_numpy(leaf.GetPoints().GetData())
        if rounded.shape != xyz.shape or not np.array_equal(xyz.astype(rounded.dtype), rounded):
            raise MeshError(f"{self.path}: the coordinates read in double precision are not the "
                            "Exodus reader's (a file the two readers see differently)")
        points = vtkPoints()
        points.SetData(numpy_support.numpy_to_vtk(np.ascontiguousarray(xyz), deep=1))
        copy.SetPoints(points)
        return copy


IMPLICIT_NODE_ID = "ImplicitNodeId"  # vtkExodusIIReader's 1-based file index of each node


def _warn_single_precision(path, what):
    warnings.warn(f"{path}: the file stores {what} as float32, so they are rounded to about "
                  "6e-8 relative (1e-4 px at a few thousand px across a mesh) before the "
                  "double-precision renderer sees them; write the file in double precision "
                  "(Float64) for exact reference geometry", UserWarning, stacklevel=3)


def _leaves(data):
    """A data object's leaves: a composite's non-empty leaves in tree order, else the object
    itself (nothing for None)."""
    if isinstance(data, vtkCompositeDataSet):
        it = vtkDataObjectTreeIterator()
        it.SetDataSet(data)
        it.VisitOnlyLeavesOn()
        it.SkipEmptyNodesOn()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            yield it.GetCurrentDataObject()
            it.GoToNextItem()
    elif data is not None:
        yield data


def single_precision_arrays(data):
    """What of a mesh data object (a dataset or a composite's leaves) is float32: "coordinates"
    and the names of float32 point arrays, in order, without repeats."""
    from vtkmodules.vtkCommonCore import VTK_FLOAT

    found = []
    for leaf in _leaves(data):
        points = leaf.GetPoints() if hasattr(leaf, "GetPoints") else None
        if points is not None and points.GetDataType() == VTK_FLOAT \
                and "coordinates" not in found:
            found.append("coordinates")
        pd = leaf.GetPointData() if hasattr(leaf, "GetPointData") else None
        for k in range(pd.GetNumberOfArrays() if pd is not None else 0):
            a = pd.GetArray(k)
            if a is not None and a.GetDataType() == VTK_FLOAT and a.GetName() not in found:
                found.append(a.GetName())
    return found


def _describe_single(found):
    arrays = [n for n in found if n != "coordinates"]
    parts = (["its point coordinates"] if "coordinates" in found else []) + \
        ([f"the point array{'s' if len(arrays) > 1 else ''} {', '.join(arrays)}"] if arrays else [])
    return " and ".join(parts)


def _warn_after_reading(reader, path):
    """Warns once, after `reader` (a VTK XML or legacy reader) has read `path`, when what it read
    is float32 in the file (these readers keep the stored type)."""
    state = {"done": False}

    def check(obj, event):
        if state["done"]:
            return
        found = single_precision_arrays(obj.GetOutputDataObject(0))
        state["done"] = True
        if found:
            _warn_single_precision(path, _describe_single(found))

    reader.AddObserver("EndEvent", check)


def _exodus_reader(path):
    from vtkmodules.vtkIOExodus import vtkExodusIIReader

    with open(path, "rb") as f:
        head = f.read(8)
    if not head.startswith(EXODUS_MAGIC):
        raise MeshError(f"{path}: not an Exodus II file (no netCDF/HDF5 header)")
    reader = vtkExodusIIReader()
    lines = []
    with captured_stderr(lines):
        readable = reader.CanReadFile(path)
    if not readable:
        detail = next((line for line in lines if "ERROR" in line), "")
        raise MeshError(f"{path}: not a readable Exodus II file {detail}".strip())
    reader.SetFileName(path)
    errors = ErrorCollector(reader)
    with captured_stderr(lines):
        reader.UpdateInformation()
    if lines and not errors.messages:
        errors.messages.append(lines[-1])
    errors.raise_if_any(f"cannot read {path}")
    # Reference points + displacement array; see the module docstring.
    reader.ApplyDisplacementsOff()
    reader.SetAllArrayStatus(vtkExodusIIReader.NODAL, 1)
    errors.close()
    # Doubles from file to pixel: vtkExodusIIReader's points are float; ExodusCoordinates puts
    # the file's own coordinates in their place, leaf by leaf, through its ImplicitNodeId array.
    reader.GenerateImplicitNodeIdArrayOn()
    coordinates = ExodusCoordinates(path)
    if coordinates.stored == "float32":
        _warn_single_precision(path, "its coordinates (and nodal variables)")
    merge = MergeBlocks()
    merge.SetInputConnection(reader.GetOutputPort())
    merge.reader = reader  # keeps the reader reachable from what read_mesh returns
    merge.coordinates = coordinates
    return merge


def _xml_or_legacy_reader(path, ext):
    from vtkmodules.vtkIOLegacy import vtkDataSetReader
    from vtkmodules.vtkIOXML import (vtkXMLMultiBlockDataReader, vtkXMLPolyDataReader,
                                     vtkXMLUnstructuredGridReader)

    cls = {".vtu": vtkXMLUnstructuredGridReader, ".vtp": vtkXMLPolyDataReader,
           ".vtm": vtkXMLMultiBlockDataReader, ".vtk": vtkDataSetReader}[ext]
    reader = cls()
    reader.SetFileName(path)
    if ext == ".vtk":
        reader.ReadAllScalarsOn()
        reader.ReadAllVectorsOn()
        reader.ReadAllTCoordsOn()
        reader.ReadAllFieldsOn()
    _warn_after_reading(reader, path)
    return reader


def read_mesh(path):
    """A VTK algorithm producing the mesh in `path`, time steps included.

    .e/.exo/.ex2 (Exodus II): vtkExodusIIReader with ApplyDisplacements OFF and every nodal
    (point) result array on, its element blocks merged into one vtkUnstructuredGrid (points are
    not merged across blocks, so blocks that merely touch keep their own nodes).
    .vtu/.vtp/.vtk (legacy)/.vtm: VTK's readers (a .vtm's blocks are merged likewise).
    .pvd and ParaView's .series files (a JSON list of files and times): one file per time step,
    TIME_STEPS taken from the collection.

    Returns the algorithm (use GetOutputPort(); UpdateTimeStep(t) reads time t). Raises
    FileNotFoundError for a missing file and MeshError for an unknown extension or a file whose
    header cannot be read.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"mesh file not found: {path}")
    lower = path.lower()
    ext = os.path.splitext(lower)[1]
    if ext in EXODUS_EXTENSIONS or ".e-s" in os.path.basename(lower):
        algorithm = _exodus_reader(path)
    elif lower.endswith(".series"):
        algorithm = SeriesReader(_series_entries_json(path), path)
    elif ext == ".pvd":
        algorithm = SeriesReader(_series_entries_pvd(path), path)
    elif ext in (".vtu", ".vtp", ".vtk", ".vtm"):
        algorithm = _xml_or_legacy_reader(path, ext)
        if ext == ".vtm":
            merge = MergeBlocks()
            merge.SetInputConnection(algorithm.GetOutputPort())
            merge.reader = algorithm
            algorithm = merge
    else:
        raise MeshError(f"{path}: unknown mesh format {ext!r} "
                        "(.e/.exo/.ex2, .vtu, .vtp, .vtk, .vtm, .pvd, .series)")
    errors = ErrorCollector(algorithm, getattr(algorithm, "reader", None))
    algorithm.UpdateInformation()
    errors.raise_if_any(f"cannot read {path}")
    errors.close()
    return algorithm


def time_steps_of(algorithm, port=0):
    """The TIME_STEPS `algorithm` advertises on `port` (after UpdateInformation), [] if none."""
    algorithm.UpdateInformation()
    info = algorithm.GetOutputInformation(port)
    if info.Has(SDDP.TIME_STEPS()):
        return list(info.Get(SDDP.TIME_STEPS()))
    return []


class MergeBlocks(VTKPythonAlgorithmBase):
    """The leaves of a composite dataset appended into one vtkUnstructuredGrid (no point merging;
    point arrays present in every leaf are kept). VTK 9.2 has no vtkMergeBlocks and
    vtkAppendFilter takes datasets only."""

    def __init__(self):
        super().__init__(nInputPorts=1, inputType="vtkDataObject", nOutputPorts=1,
                         outputType="vtkUnstructuredGrid")
        self.coordinates = None  # ExodusCoordinates for vtkExodusIIReader's leaves

    def RequestData(self, request, inInfo, outInfo):
        from vtkmodules.vtkFiltersCore import vtkAppendFilter

        inp = inInfo[0].GetInformationObject(0).Get(vtkCompositeDataSet.DATA_OBJECT())
        out = vtkUnstructuredGrid.GetData(outInfo)
        if isinstance(inp, vtkDataSet):
            leaves = [inp]
        elif isinstance(inp, vtkCompositeDataSet):
            leaves = [leaf for leaf in _leaves(inp)
                      if isinstance(leaf, vtkDataSet) and leaf.GetNumberOfCells() > 0]
        else:
            return 0
        if not leaves:
            return 1
        if self.coordinates is not None:
            try:
                leaves = [self.coordinates.apply(leaf) for leaf in leaves]
            except MeshError as e:  # reported like a VTK error (ErrorCollector), no output
                from vtkmodules.vtkCommonCore import vtkCommand
                self.InvokeEvent(vtkCommand.ErrorEvent, str(e))
                return 0
        append = vtkAppendFilter()
        append.MergePointsOff()
        for leaf in leaves:
            append.AddInputData(leaf)
        append.Update()
        out.ShallowCopy(append.GetOutput())
        return 1


class SeriesReader(TimeSeriesSource):
    """One mesh file per time step (a .pvd collection or a .series file): advertises the times
    and reads the file of the requested one (the last step at or before it)."""

    def __init__(self, entries, origin):
        if not entries:
            raise MeshError(f"{origin}: the collection lists no files")
        self.entries = sorted(entries)
        self.origin = origin
        for _, path in self.entries:
            if not os.path.isfile(path):
                raise FileNotFoundError(f"{origin} lists a missing file: {path}")
        self._readers = {}
        first = self._reader(self.entries[0][1])
        first.UpdateDataObject()
        kind = first.GetOutputDataObject(0).GetClassName()
        super().__init__([t for t, _ in self.entries], output_type=kind)

    def _reader(self, path):
        if path not in self._readers:
            ext = os.path.splitext(path.lower())[1]
            if ext not in (".vtu", ".vtp", ".vtk"):
                raise MeshError(f"{self.origin}: cannot read series member {path} "
                                "(.vtu, .vtp or .vtk)")
            self._readers[path] = _xml_or_legacy_reader(path, ext)
        return self._readers[path]

    def frame(self, t):
        """The data of the last step at or before `t` (the first step's before them all; without
        a requested time, the first step's), None if its file cannot be read."""
        path = self.entries[0][1]
        for time, p in self.entries:
            if time <= t + 1e-12 * max(1.0, abs(t)):
                path = p
        reader = self._reader(path)
        errors = ErrorCollector(reader)
        reader.Update()
        errors.close()
        if errors.messages:
            self.last_error = f"cannot read {path}: {errors.messages[0]}"
            return None
        return reader.GetOutputDataObject(0)


def _series_entries_pvd(path):
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise MeshError(f"{path}: not a readable .pvd file ({e})") from None
    base = os.path.dirname(path)
    entries = []
    for ds in root.iter("DataSet"):
        if ds.get("part", "0") not in ("0", ""):
            raise MeshError(f"{path}: multi-part .pvd collections are not supported")
        entries.append((float(ds.get("timestep", len(entries))),
                        os.path.join(base, ds.get("file", ""))))
    return entries


def _series_entries_json(path):
    try:
        with open(path) as f:
            files = json.load(f)["files"]
        base = os.path.dirname(path)
        return [(float(e["time"]), os.path.join(base, e["name"])) for e in files]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise MeshError(f"{path}: not a readable .series file ({e})") from None


def planar_basis(points):
    """Centre c and orthonormal axes (e1, e2, n) of the least-squares plane of `points` (n x 3):
    e1, e2 the two largest principal directions, n the normal; each axis' largest-magnitude
    component is made positive (e2 = n x e1 keeps the frame right-handed) so that the result
    does not depend on the SVD's sign choices."""
    points = np.asarray(points, dtype=float)
    c = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - c, full_matrices=False)
    if len(s) < 2 or s[1] <= 1e-12 * max(s[0], 1e-300):
        raise MeshError("the mesh is degenerate (its points lie on a line): no plane to "
                        "project a texture onto")
    e1, n = vt[0], np.cross(vt[0], vt[1])
    e1 = e1 * np.sign(e1[np.argmax(np.abs(e1))])
    n = n * np.sign(n[np.argmax(np.abs(n))])
    n /= np.linalg.norm(n)
    return c, e1, np.cross(n, e1), n


def planar_coordinates(points):
    """Texture coordinates by projection onto the best-fit plane (planar_basis): a = (p - c) . e1,
    b = (p - c) . e2, s = (a - min a) / L, t = (b - min b) / L with L = max(extent of a, extent
    of b), so the texture's unit square covers the mesh with square texels (the shorter side
    spans less than [0, 1]). Surfaces steep to the plane (the sides of a block) get the texture
    smeared along the normal."""
    c, e1, e2, _ = planar_basis(points)
    d = np.asarray(points, dtype=float) - c
    a, b = d @ e1, d @ e2
    length = max(a.max() - a.min(), b.max() - b.min())
    return np.column_stack([(a - a.min()) / length, (b - b.min()) / length])


class PlanarTextureCoordinates(VTKPythonAlgorithmBase):
    """Adds planar_coordinates() of the input's points as the active TCoords (array name
    `name`), unless the input already has TCoords and `force` is off. The coordinates are those of
    the first points seen (the reference configuration) and kept for the later time steps, so
    the texture stays attached to the material."""

    def __init__(self, name="TCoords", force=False):
        super().__init__(nInputPorts=1, inputType="vtkDataSet", nOutputPorts=1,
                         outputType="vtkDataSet")
        self.name, self.force = name, force
        self._tcoords = None

    def RequestDataObject(self, request, inInfo, outInfo):
        inp = inInfo[0].GetInformationObject(0).Get(vtkDataSet.DATA_OBJECT())
        out = outInfo.GetInformationObject(0).Get(vtkDataSet.DATA_OBJECT())
        if inp is not None and (out is None or not out.IsA(inp.GetClassName())):
            out = inp.NewInstance()
            outInfo.GetInformationObject(0).Set(vtkDataSet.DATA_OBJECT(), out)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        inp = vtkDataSet.GetData(inInfo[0])
        out = vtkDataSet.GetData(outInfo)
        out.ShallowCopy(inp)
        if inp.GetPointData().GetTCoords() is not None and not self.force:
            return 1
        n = inp.GetNumberOfPoints()
        if self._tcoords is None or self._tcoords.shape[0] != n:
            if n < 3:
                return 0
            pts = numpy_support.vtk_to_numpy(inp.GetPoints().GetData())
            self._tcoords = planar_coordinates(pts)
        arr = numpy_support.numpy_to_vtk(self._tcoords, deep=1)
        arr.SetName(self.name)
        out.GetPointData().SetTCoords(arr)
        return 1


def planar_texture_coordinates(algorithm, name="TCoords", force=False):
    """`algorithm`'s output with planar TCoords added (PlanarTextureCoordinates); returns the new
    algorithm."""
    tc = PlanarTextureCoordinates(name, force)
    tc.SetInputConnection(algorithm.GetOutputPort())
    tc.upstream = algorithm
    return tc
