"""Inputs for the sequence-output tests (test_sequence_output.py, test_cli_bad_input.py,
test_memory.py): an Exodus II file of a deforming hex8 block with many time steps, and the
`dicraster` command."""
import hashlib
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON, vtkUnstructuredGrid

from dicraster.timeseries import TimeSeriesSource

SIZE = (20.0, 16.0, 4.0)  # block [0, 20] x [0, 16] x [-4, 0] mm, top face at z = 0


# The command line and the subprocess renders run /usr/bin/python3 whichever interpreter runs
# pytest: once (in the python3 run) is enough, which keeps the pvbatch run short.
subprocess_tests = pytest.mark.skipif(
    not os.path.basename(sys.executable).startswith("python"),
    reason="runs /usr/bin/python3 in a subprocess: covered by the python3 run")


def dicraster_command():
    exe = shutil.which("dicraster")
    if exe is None and os.environ.get("DICRASTER_BUILD_DIR"):
        exe = os.path.join(os.environ["DICRASTER_BUILD_DIR"], "bin", "dicraster")
    if exe is None or not os.path.isfile(exe):
        pytest.fail("the dicraster command is not on PATH: source build/env.sh")
    return exe


def run(*args, timeout=600):
    return subprocess.run([dicraster_command(), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def start(*args):
    """The command started in the background, stderr to a pipe (stdout discarded)."""
    return subprocess.Popen([dicraster_command(), *map(str, args)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def hex8_block(n=(4, 4, 1)):
    ug = vtkUnstructuredGrid()
    nx, ny, nz = n
    grid = np.stack(np.meshgrid(np.linspace(0, SIZE[0], nx + 1), np.linspace(0, SIZE[1], ny + 1),
                                np.linspace(-SIZE[2], 0, nz + 1), indexing="ij"), axis=-1)
    points = vtkPoints()
    points.SetData(numpy_support.numpy_to_vtk(grid.reshape(-1, 3).copy(), deep=1))
    ug.SetPoints(points)

    def node(i, j, k):
        return (i * (ny + 1) + j) * (nz + 1) + k

    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                ug.InsertNextCell(VTK_HEXAHEDRON, 8, [
                    node(i, j, k), node(i + 1, j, k), node(i + 1, j + 1, k), node(i, j + 1, k),
                    node(i, j, k + 1), node(i + 1, j, k + 1), node(i + 1, j + 1, k + 1),
                    node(i, j + 1, k + 1)])
    return ug


class DeformingBlock(TimeSeriesSource):
    """The block at reference points, "disp" = t * (0.5, 0.2, 0) mm + a 1 % x stretch per unit
    time, at times 0, 1, ..., steps - 1."""

    def __init__(self, steps):
        super().__init__([float(k) for k in range(steps)], mesh=hex8_block())

    def point_arrays(self, t):
        x = numpy_support.vtk_to_numpy(self.mesh.GetPoints().GetData())
        return {"disp": t * (np.array([0.5, 0.2, 0.0])
                             + np.outer(0.01 * x[:, 0], [1.0, 0.0, 0.0]))}


def write_exodus(path, steps):
    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    writer = vtkExodusIIWriter()
    writer.SetFileName(str(path))
    source = DeformingBlock(steps)
    writer.SetInputConnection(source.GetOutputPort())
    writer.WriteAllTimeStepsOn()
    writer.Write()
    assert os.path.isfile(path)
    return path


def write_vtu(path):
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(hex8_block())
    writer.SetDataModeToAscii()  # a readable text file, so that a cut one is detectably short
    writer.Write()
    return path


def sha256(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def temporaries(directory):
    return sorted(f for f in os.listdir(directory) if f.endswith(".tmp") or f.startswith("."))
