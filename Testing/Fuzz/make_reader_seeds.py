"""Writes the seed corpus of fuzz_file_readers.cpp (Testing/Fuzz/corpus/file_readers): small valid
files of each format the CLI reads, made with VTK's own writers from the test fixtures' meshes,
each prefixed with the harness's two bytes (format, filter settings). Run once under build/env.sh:
    cmake/with-env.sh build/env.sh /usr/bin/python3 Testing/Fuzz/make_reader_seeds.py
"""
import os
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "Python", "Testing"))

from vtkmodules.util.numpy_support import numpy_to_vtk  # noqa: E402
from vtkmodules.vtkCommonCore import vtkPoints  # noqa: E402
import vtkmodules.vtkCommonDataModel as dm  # noqa: E402
from vtkmodules.vtkIOLegacy import vtkDataSetWriter  # noqa: E402
from vtkmodules.vtkIOXML import (vtkXMLPolyDataWriter,  # noqa: E402
                                 vtkXMLUnstructuredGridWriter)

from sequence_fixtures import hex8_block, write_exodus  # noqa: E402

FORMATS = {".vtu": 0, ".vtp": 1, ".vtk": 2, ".e": 3, ".yaml": 4}


def quad8_plate():
    """Two quad8 cells, a tri6 and a quad4 at z = 0 with displacement, a nodal value and uv."""
    pts = [(-3, -2, 0), (0, -2, 0), (0, 2, 0), (-3, 2, 0), (-1.5, -2, 0), (0, 0, 0.2),
           (-1.5, 2, 0), (-3, 0, 0), (3, -2, 0), (3, 2, 0), (1.5, -2, 0), (3, 0, 0.1),
           (1.5, 2, 0)]
    g = dm.vtkUnstructuredGrid()
    p = vtkPoints()
    p.SetDataTypeToDouble()
    for x in pts:
        p.InsertNextPoint(*x)
    g.SetPoints(p)
    g.InsertNextCell(dm.VTK_QUADRATIC_QUAD, 8, [0, 1, 2, 3, 4, 5, 6, 7])
    g.InsertNextCell(dm.VTK_QUADRATIC_QUAD, 8, [1, 8, 9, 2, 10, 11, 12, 5])
    g.InsertNextCell(dm.VTK_QUADRATIC_TRIANGLE, 6, [0, 1, 3, 4, 5, 7])
    g.InsertNextCell(dm.VTK_QUAD, 4, [1, 8, 9, 2])
    n = len(pts)
    for name, values in (("disp", np.random.RandomState(1).normal(0, 0.01, (n, 3))),
                         ("val", np.linspace(0, 1, n))):
        a = numpy_to_vtk(values, deep=1)
        a.SetName(name)
        g.GetPointData().AddArray(a)
    uv = numpy_to_vtk(np.array([(x[0] / 6 + 0.5, x[1] / 4 + 0.5) for x in pts]), deep=1)
    uv.SetName("uv")
    g.GetPointData().SetTCoords(uv)
    return g


def triangles():
    p = dm.vtkPolyData()
    pts = vtkPoints()
    for x in [(-3, -2, 0), (3, -2, 0), (3, 2, 0.3), (-3, 2, 0), (0, 0, 0.1)]:
        pts.InsertNextPoint(*x)
    p.SetPoints(pts)
    polys = dm.vtkCellArray()
    for tri in ([0, 1, 4], [1, 2, 4], [2, 3, 4]):
        polys.InsertNextCell(3, tri)
    quads = dm.vtkCellArray()
    p.SetPolys(polys)
    lines = dm.vtkCellArray()
    lines.InsertNextCell(2, [0, 2])
    p.SetLines(lines)
    a = numpy_to_vtk(np.arange(5.0), deep=1)
    a.SetName("val")
    p.GetPointData().AddArray(a)
    del quads
    return p


def write(writer, data, path, ascii=True):
    writer.SetFileName(path)
    writer.SetInputData(data)
    if ascii:
        writer.SetDataModeToAscii() if hasattr(writer, "SetDataModeToAscii") else \
            writer.SetFileTypeToASCII()
    else:
        writer.SetDataModeToBinary() if hasattr(writer, "SetDataModeToBinary") else \
            writer.SetFileTypeToBinary()
    assert writer.Write() == 1


def camera_file(path):
    from dicraster import vtkDICCamera

    c = vtkDICCamera()
    c.SetImageSize(64, 48)
    c.SetIntrinsics(40.0, 40.0, 31.5, 23.5, 0.0)
    c.SetDistortion(-0.05, 0.01, 0.001, -0.001, 0.0)
    c.SetPose([1, 0, 0, 0, -1, 0, 0, 0, -1], [0, 0, 10])
    assert c.WriteOpenCVFile(path), c.GetLastError()


def main():
    out = os.path.join(HERE, "corpus", "file_readers")
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        made = []
        for k, (name, data) in enumerate((("hex8", hex8_block((2, 2, 1))), ("quad8", quad8_plate()))):
            for ascii in (True, False):
                mode = "ascii" if ascii else "binary"
                made.append((f"{name}-{mode}.vtu", 0x18 + k))
                write(vtkXMLUnstructuredGridWriter(), data, os.path.join(tmp, made[-1][0]), ascii)
                made.append((f"{name}-{mode}.vtk", 0x09 + k))
                write(vtkDataSetWriter(), data, os.path.join(tmp, made[-1][0]), ascii)
        for ascii in (True, False):
            mode = "ascii" if ascii else "binary"
            made.append((f"tri-{mode}.vtp", 0x11))
            write(vtkXMLPolyDataWriter(), triangles(), os.path.join(tmp, made[-1][0]), ascii)
        made.append(("block.e", 0x08))
        write_exodus(os.path.join(tmp, made[-1][0]), 2)
        made.append(("camera.yaml", 0x00))
        camera_file(os.path.join(tmp, made[-1][0]))
        for name, settings in made:
            ext = os.path.splitext(name)[1]
            data = open(os.path.join(tmp, name), "rb").read()
            target = os.path.join(out, "seed-" + name)
            with open(target, "wb") as f:
                f.write(bytes([FORMATS[ext], settings]) + data)
            print(f"{target}: {len(data) + 2} bytes")


if __name__ == "__main__":
    main()
