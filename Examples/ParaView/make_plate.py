"""A quad8 plate for the ParaView examples and tests: data/plate_quad8.vtu.

    pvpython Examples/ParaView/make_plate.py [output.vtu]

The plate is 100 x 80 (mm) in the z = 0 plane, 10 x 8 quadratic quadrilaterals (VTK_QUADRATIC_QUAD,
VTK node order: four corners counter-clockwise seen from +z, then the mid-edge nodes of edges 0-1,
1-2, 2-3, 3-0), with point data
    TCoords       (s, t) = (x / 100, y / 80), the active texture coordinates, so that a texture
                  covers the plate once, its first pixel at the corner (0, 0);
    displacement  a 1 % uniform stretch along x about the plate's centre, (0.01 (x - 50), 0, 0);
    temperature   x + y, a scalar for nodal shading.
Works in pvpython, pvbatch and /usr/bin/python3 (only vtkmodules are used).
"""
import sys

from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_QUADRATIC_QUAD, vtkUnstructuredGrid

LENGTH = 100.0
WIDTH = 80.0
STRETCH = 0.01


def quad8_plate(nx=10, ny=8, length=LENGTH, width=WIDTH, stretch=STRETCH):
    """The plate as a vtkUnstructuredGrid of nx x ny quad8 cells."""
    # Nodes on the (2 nx + 1) x (2 ny + 1) grid of corners and mid-edges, centres left out.
    index = {}
    points = vtkPoints()
    points.SetDataTypeToDouble()
    tcoords = vtkDoubleArray()
    tcoords.SetName("TCoords")
    tcoords.SetNumberOfComponents(2)
    displacement = vtkDoubleArray()
    displacement.SetName("displacement")
    displacement.SetNumberOfComponents(3)
    temperature = vtkDoubleArray()
    temperature.SetName("temperature")
    for j in range(2 * ny + 1):
        for i in range(2 * nx + 1):
            if i % 2 == 1 and j % 2 == 1:
                continue
            x = length * i / (2 * nx)
            y = width * j / (2 * ny)
            index[(i, j)] = points.InsertNextPoint(x, y, 0.0)
            tcoords.InsertNextTuple2(x / length, y / width)
            displacement.InsertNextTuple3(stretch * (x - 0.5 * length), 0.0, 0.0)
            temperature.InsertNextValue(x + y)

    grid = vtkUnstructuredGrid()
    grid.SetPoints(points)
    grid.Allocate(nx * ny)
    for ey in range(ny):
        for ex in range(nx):
            i, j = 2 * ex, 2 * ey
            nodes = [(i, j), (i + 2, j), (i + 2, j + 2), (i, j + 2),
                     (i + 1, j), (i + 2, j + 1), (i + 1, j + 2), (i, j + 1)]
            grid.InsertNextCell(VTK_QUADRATIC_QUAD, 8, [index[n] for n in nodes])
    grid.GetPointData().SetTCoords(tcoords)
    grid.GetPointData().AddArray(displacement)
    grid.GetPointData().AddArray(temperature)
    return grid


def write_plate(path, **kwargs):
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(path)
    writer.SetInputData(quad8_plate(**kwargs))
    writer.SetDataModeToAscii()  # small, and readable in a diff
    if not writer.Write():
        raise RuntimeError("cannot write " + path)
    return path


if __name__ == "__main__":
    write_plate(sys.argv[1] if len(sys.argv) > 1 else "plate_quad8.vtu")
