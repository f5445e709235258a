"""The bundled example: a plate with a central hole in uniaxial tension (paper sec. 5.5, Table 8).

Geometry. A W x H plate (default 70 x 42 mm) in the world plane z = 0, centred on the origin,
with a central hole of radius a (default 6 mm); the load is a remote stress S along x.

Displacement: Kirsch's closed-form solution for an INFINITE plate with a circular hole under a
remote uniaxial stress S, in plane stress (Barber, Elasticity, 3rd ed., sec. 8.4.1; Timoshenko &
Goodier sec. 35). With polar coordinates (r, theta) about the hole centre, theta from the load
axis x, shear modulus mu = E / (2 (1 + nu)) and kappa = (3 - nu) / (1 + nu) (plane stress):

    u_r     =  S / (4 mu) [ r (kappa - 1) / 2 + a^2 / r
                            + (r + (kappa + 1) a^2 / r - a^4 / r^3) cos 2 theta ]
    u_theta = -S / (4 mu) [ r + (kappa - 1) a^2 / r + a^4 / r^3 ] sin 2 theta

whose stresses are Kirsch's
    sigma_rr = S/2 (1 - a^2/r^2) + S/2 (1 - 4 a^2/r^2 + 3 a^4/r^4) cos 2 theta
    sigma_tt = S/2 (1 + a^2/r^2) - S/2 (1 + 3 a^4/r^4) cos 2 theta
    sigma_rt = -S/2 (1 + 2 a^2/r^2 - 3 a^4/r^4) sin 2 theta
(traction-free hole edge, sigma_tt = 3 S at theta = 90 deg, sigma -> (S, 0, 0) far away). The rigid
motion is fixed by symmetry: the hole centre does not move and nothing rotates.

Assumptions: linear isotropic elasticity, small strains, plane stress (the plate is thin; its
thickness change is not modelled: the surface stays in z = 0, u_z = 0), an infinite plate. The
finite plate's edges are therefore not traction free in this field (sigma_yy != 0 on y = +-H/2, the
x-edges carry a non-uniform traction), so it only approximates the finite plate's boundary-value
problem (well for a / H small). That does not matter for DIC ground truth: the displacement
field is known exactly at every material point, and it is smooth, with a strain concentration of
3 at the hole like the real specimen's.

Load history: frame k of n has the load fraction (and Exodus time) t_k = k / (n - 1), so frame 0
is the reference and the displacement is t_k times the final one (linear elasticity).

Mesh: an O-grid. The ring between the hole and the rectangle is cut into four sectors by the rays
from the hole centre to the plate's corners; in each sector a point is the linear blend
    x(xi, rho) = (1 - rho) a (cos theta(xi), sin theta(xi)) + rho B(xi)
of the hole arc (theta linear in xi) and the facing side B(xi) (linear along the side), with
geometric radial grading rho(s) = (q^s - 1) / (q^n - 1), s = 0..n (small elements at the hole
where the strain gradient is). Quadratic nodes sit at half-integer parameters, so the mid-side
nodes of the hole edge lie on the true circle. quad8 cells, or tri6 (each quad split along its
0-2 diagonal through the quad9 centre point). Corner nodes run counter-clockwise seen from +z.
"""
import math
from dataclasses import dataclass, replace

import numpy as np

VTK_QUADRATIC_TRIANGLE = 22
VTK_QUADRATIC_QUAD = 23
DISPLACEMENT = "DISP"  # the Exodus nodal variables DISPX/Y/Z; vtkExodusIIReader calls them DISP


@dataclass(frozen=True)
class PlateWithHole:
    """Geometry (mm), material (MPa) and load of the example. Defaults: an aluminium alloy
    (7075-T6: E = 71.7 GPa, nu = 0.33) at S = 150 MPa, so the peak stress 3 S = 450 MPa stays
    below its ~500 MPa yield, and the plate ends move by about 0.075 mm (about 2 px for the
    demo's cameras, 29 px/mm)."""
    width: float = 70.0
    height: float = 42.0
    radius: float = 6.0
    youngs_modulus: float = 71700.0
    poisson_ratio: float = 0.33
    stress: float = 150.0
    frames: int = 64
    # O-grid resolution: elements along the short (x = +-W/2) and long (y = +-H/2) sides per
    # sector, radial elements, and the radial growth ratio of consecutive elements.
    side_elements: int = 10
    long_elements: int = 16
    radial_elements: int = 12
    grading: float = 1.2

    def times(self):
        """The load fraction (Exodus time) of each frame: k / (frames - 1)."""
        n = int(self.frames)
        if n < 1:
            raise ValueError(f"frames must be >= 1, got {n}")
        return [0.0] if n == 1 else [k / (n - 1) for k in range(n)]

    def with_(self, **changes):
        return replace(self, **changes)


def kirsch_displacement(x, y, plate=PlateWithHole(), load=1.0):
    """Kirsch's plane-stress displacement (ux, uy) at reference points (x, y) (mm), for the load
    fraction `load` (module docstring). Arrays broadcast; r must be > 0."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    a, nu = plate.radius, plate.poisson_ratio
    mu = plate.youngs_modulus / (2.0 * (1.0 + nu))
    kappa = (3.0 - nu) / (1.0 + nu)
    r = np.hypot(x, y)
    th = np.arctan2(y, x)
    c = load * plate.stress / (4.0 * mu)
    a2r, a4r3 = a * a / r, a ** 4 / r ** 3
    ur = c * (r * (kappa - 1.0) / 2.0 + a2r
              + (r + (kappa + 1.0) * a2r - a4r3) * np.cos(2.0 * th))
    ut = -c * (r + (kappa - 1.0) * a2r + a4r3) * np.sin(2.0 * th)
    return ur * np.cos(th) - ut * np.sin(th), ur * np.sin(th) + ut * np.cos(th)


def _sectors(plate):
    """(theta0, theta1, B0, B1, elements) of the four O-grid sectors, counter-clockwise from
    the x = +W/2 side."""
    hw, hh = plate.width / 2.0, plate.height / 2.0
    if not (0.0 < plate.radius < min(hw, hh)):
        raise ValueError(f"hole radius {plate.radius} must be in (0, {min(hw, hh)})")
    c = math.atan2(hh, hw)
    corners = [(hw, -hh), (hw, hh), (-hw, hh), (-hw, -hh)]
    angles = [-c, c, math.pi - c, math.pi + c]
    counts = [plate.side_elements, plate.long_elements] * 2
    return [(angles[k], angles[k] + (2 * c if k % 2 == 0 else math.pi - 2 * c),
             np.array(corners[k]), np.array(corners[(k + 1) % 4]), counts[k]) for k in range(4)]


def _radial(plate, s):
    """rho(s) = (q^s - 1) / (q^n - 1) for s in [0, n] (s = J / 2 for grid row J)."""
    n, q = plate.radial_elements, plate.grading
    return s / n if abs(q - 1.0) < 1e-12 else (q ** s - 1.0) / (q ** n - 1.0)


def _grid(plate):
    """The O-grid of corner, mid-side and centre positions: (2 Nc) x (2 n + 1) x 2, row I around
    the hole (periodic, counter-clockwise), column J outwards."""
    columns = []
    for t0, t1, b0, b1, m in _sectors(plate):
        for k in range(2 * m):  # the sector's last position is the next sector's first
            xi = k / (2 * m)
            th = t0 + (t1 - t0) * xi
            inner = plate.radius * np.array([math.cos(th), math.sin(th)])
            outer = b0 + (b1 - b0) * xi
            rho = np.array([_radial(plate, J / 2.0) for J in range(2 * plate.radial_elements + 1)])
            columns.append((1.0 - rho)[:, None] * inner + rho[:, None] * outer)
    return np.array(columns)


def plate_mesh(plate=PlateWithHole(), element="quad8"):
    """(points (N x 3), cells (M x 8 or M x 6), VTK cell type) of the O-grid mesh; element is
    "quad8" or "tri6". Points are the reference configuration, z = 0."""
    if element not in ("quad8", "tri6"):
        raise ValueError(f"element must be 'quad8' or 'tri6', got {element!r}")
    g = _grid(plate)
    ni, nj = g.shape[0], g.shape[1]
    keep = np.ones((ni, nj), dtype=bool)
    if element == "quad8":
        keep[1::2, 1::2] = False  # quad9 centres are not quad8 nodes
    index = -np.ones((ni, nj), dtype=np.int64)
    index[keep] = np.arange(int(keep.sum()))
    points = np.zeros((int(keep.sum()), 3))
    points[:, :2] = g[keep]

    def node(i, j):
        return index[i % ni, j]

    cells = []
    for i in range(0, ni, 2):
        for j in range(0, nj - 1, 2):
            c0, c1, c2, c3 = node(i, j), node(i, j + 2), node(i + 2, j + 2), node(i + 2, j)
            m01, m12, m23, m30 = node(i, j + 1), node(i + 1, j + 2), node(i + 2, j + 1), \
                node(i + 1, j)
            if element == "quad8":
                cells.append([c0, c1, c2, c3, m01, m12, m23, m30])
            else:
                centre = node(i + 1, j + 1)
                cells.append([c0, c1, c2, m01, m12, centre])
                cells.append([c0, c2, c3, centre, m23, m30])
    cells = np.array(cells, dtype=np.int64)
    cell_type = VTK_QUADRATIC_QUAD if element == "quad8" else VTK_QUADRATIC_TRIANGLE
    return points, cells, cell_type


def plate_grid(plate=PlateWithHole(), element="quad8", load=None):
    """The mesh as a vtkUnstructuredGrid (reference points), with the Kirsch displacement at load
    fraction `load` as the point array DISP when `load` is given, and what vtkExodusIIWriter
    wants: element block ids (cell array ObjectId = 1) and global node and element ids (from 1)."""
    from vtkmodules.util import numpy_support as ns
    from vtkmodules.vtkCommonCore import vtkIdTypeArray, vtkIntArray, vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkUnstructuredGrid

    points, cells, cell_type = plate_mesh(plate, element)
    grid = vtkUnstructuredGrid()
    pts = vtkPoints()
    pts.SetData(ns.numpy_to_vtk(points, deep=1))
    grid.SetPoints(pts)
    offsets = np.arange(0, cells.size + 1, cells.shape[1], dtype=np.int64)
    ca = vtkCellArray()
    ca.SetData(ns.numpy_to_vtkIdTypeArray(offsets, deep=1),
               ns.numpy_to_vtkIdTypeArray(cells.ravel().copy(), deep=1))
    grid.SetCells(cell_type, ca)

    block = vtkIntArray()
    block.SetName("ObjectId")
    block.SetNumberOfTuples(len(cells))
    block.Fill(1)
    grid.GetCellData().AddArray(block)
    id_type = vtkIdTypeArray().GetDataType()
    elem_ids = ns.numpy_to_vtk(np.arange(1, len(cells) + 1), deep=1, array_type=id_type)
    elem_ids.SetName("GlobalElementId")
    grid.GetCellData().SetGlobalIds(elem_ids)
    node_ids = ns.numpy_to_vtk(np.arange(1, len(points) + 1), deep=1, array_type=id_type)
    node_ids.SetName("GlobalNodeId")
    grid.GetPointData().SetGlobalIds(node_ids)
    if load is not None:
        grid.GetPointData().AddArray(displacement_array(points, plate, load))
    return grid


def displacement_array(points, plate, load):
    """Kirsch's displacement at `points` for load fraction `load` as a 3-component vtkDoubleArray
    named DISP (u_z = 0)."""
    from vtkmodules.util import numpy_support as ns

    ux, uy = kirsch_displacement(points[:, 0], points[:, 1], plate, load)
    u = np.column_stack([ux, uy, np.zeros_like(ux)])
    arr = ns.numpy_to_vtk(u, deep=1)
    arr.SetName(DISPLACEMENT)
    return arr


def _time_source(plate, element):
    """A VTK source advertising TIME_STEPS = plate.times() and producing the grid with the
    displacement of the requested time: vtkExodusIIWriter (WriteAllTimeSteps) pulls each step
    through the pipeline and writes it as one Exodus time step."""
    from .timeseries import TimeSeriesSource

    reference = plate_grid(plate, element)
    points = np.array([reference.GetPoint(i) for i in range(reference.GetNumberOfPoints())])

    class KirschHistory(TimeSeriesSource):
        """The reference grid with Kirsch's DISPLACEMENT for load fraction t."""

    return KirschHistory(plate.times(), mesh=reference, point_arrays=lambda t: {
        DISPLACEMENT: displacement_array(points, plate, t)})


def time_series(plate=PlateWithHole(), element="quad8"):
    """The example as an in-memory source: TIME_STEPS t_k = k / (frames - 1), the reference grid
    with the DISPLACEMENT point array of each step (what write_exodus writes). Under MPI every
    rank can build its own, where vtkExodusIIWriter would write collectively."""
    return _time_source(plate, element)


def write_exodus(path, plate=PlateWithHole(), element="quad8"):
    """Writes the example as an Exodus II file: one element block (id 1) of QUAD8 or TRI6
    elements, the reference coordinates (doubles), and the nodal variable DISP (DISPX, DISPY,
    DISPZ, vtkExodusIIWriter's names for its components) at every time step t_k = k / (frames -
    1). Returns `path`."""
    import os

    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    from .vtkerrors import ErrorCollector

    path = os.fspath(path)
    source = _time_source(plate, element)
    writer = vtkExodusIIWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(source.GetOutputPort())
    writer.WriteAllTimeStepsOn()
    writer.SetStoreDoubles(1)  # the default stores the input's type; say so explicitly
    errors = ErrorCollector(writer)
    writer.Write()
    errors.raise_if_any(f"cannot write {path}")
    errors.close()
    return path
