"""One time-series source for the package and its tests: a VTK algorithm with no input and one
output that advertises a list of time values (TIME_STEPS, TIME_RANGE) and produces, for the
UPDATE_TIME_STEP the pipeline requests, the data of that time, stamped with DATA_TIME_STEP.

The data of time t comes from one of two callables, given to TimeSeriesSource or written as
the methods of the same names in a subclass (a subclass's methods keep the algorithm free of the
reference cycle a bound method of its own would make):

- frame(t) -> vtkDataObject, shallow-copied into the output (None: the request fails, the
  algorithm returns 0, as a reader does for a file it cannot read); or
- a mesh plus point_arrays(t) -> {name: array}: the mesh (typically at its reference points)
  with those point arrays added, each a NumPy array (n or n x k) or a vtkDataArray, e.g. the
  displacement of time t.

The time passed on is the one requested, as it is (no snapping to the listed steps); without a
request it is the first time value. The users (platehole.time_series and write_exodus,
readers.SeriesReader, the tests' sources) subclass it where their class name matters: the output
record's source fingerprint (manifest.source_description) names the algorithm's class.

This module imports only vtkmodules and NumPy, nothing else from dicraster, so that any module
of the package can use it without an import cycle.
"""
import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonCore import vtkDataArray
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as SDDP


class TimeSeriesSource(VTKPythonAlgorithmBase):
    """TimeSeriesSource(times, frame) or TimeSeriesSource(times, mesh=..., point_arrays=...).

    times: the time values, ascending (TIME_RANGE is [times[0], times[-1]]).
    frame: t -> vtkDataObject (or None for a failed request).
    mesh, point_arrays: the data object of every time, and t -> {name: NumPy array or
        vtkDataArray} added to its point data (arrays of the mesh with the same name replaced);
        point_arrays may be omitted for a mesh that does not change.
    output_type: the output's VTK class name; by default the mesh's, else vtkUnstructuredGrid.
    A subclass may override frame(t) or point_arrays(t) instead of passing them.
    """

    def __init__(self, times, frame=None, *, mesh=None, point_arrays=None, output_type=None):
        own_frame = type(self).frame is not TimeSeriesSource.frame
        if frame is not None and mesh is not None:
            raise ValueError("TimeSeriesSource takes frame(t) or a mesh, not both")
        if frame is None and mesh is None and not own_frame:
            raise ValueError("TimeSeriesSource needs either frame(t) or a mesh")
        if point_arrays is not None and mesh is None:
            raise ValueError("point_arrays(t) goes with a mesh")
        self.times = [float(t) for t in times]
        if not self.times:
            raise ValueError("TimeSeriesSource needs at least one time value")
        if output_type is None:
            output_type = mesh.GetClassName() if mesh is not None else "vtkUnstructuredGrid"
        super().__init__(nInputPorts=0, nOutputPorts=1, outputType=output_type)
        self.mesh = mesh
        self._frame = frame
        self._point_arrays = point_arrays

    def frame(self, t):
        """The data object of time `t` (None: the request fails): the constructor's frame(t),
        else the mesh."""
        return self._frame(t) if self._frame is not None else self.mesh

    def point_arrays(self, t):
        """{name: array} added to the output's point data at time `t`: the constructor's
        point_arrays(t), else none."""
        return self._point_arrays(t) if self._point_arrays is not None else {}

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        info.Set(SDDP.TIME_STEPS(), self.times, len(self.times))
        info.Set(SDDP.TIME_RANGE(), [self.times[0], self.times[-1]], 2)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        t = info.Get(SDDP.UPDATE_TIME_STEP()) if info.Has(SDDP.UPDATE_TIME_STEP()) \
            else self.times[0]
        data = self.frame(t)
        if data is None:
            return 0
        out = vtkDataObject.GetData(outInfo)
        out.ShallowCopy(data)
        for name, values in self.point_arrays(t).items():
            out.GetPointData().AddArray(_named_array(name, values))
        out.GetInformation().Set(vtkDataObject.DATA_TIME_STEP(), t)
        return 1


def _named_array(name, values):
    """`values` (a vtkDataArray, or anything NumPy makes an n or n x k array of) as a
    vtkDataArray called `name`."""
    if isinstance(values, vtkDataArray):
        arr = values
    else:
        arr = numpy_support.numpy_to_vtk(np.ascontiguousarray(values), deep=1)
    arr.SetName(name)
    return arr
