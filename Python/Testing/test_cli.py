"""The `dicraster` command line, run as a user runs it (the build tree's bin/dicraster, on PATH
through build/env.sh), on an Exodus II file with a hex20 volume mesh and time steps written here
with vtkExodusIIWriter."""
import os
import shutil
import subprocess

import numpy as np
import pytest
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_QUADRATIC_HEXAHEDRON, vtkUnstructuredGrid

from dicraster.timeseries import TimeSeriesSource

TIMES = [0.0, 0.5, 1.0]
STEP = np.array([2.0, 0.0, 0.0])  # mm of rigid translation per unit time
STRAIN = 0.02                     # plus a uniform x stretch per unit time
SIZE = (20.0, 16.0, 4.0)          # block [0, 20] x [0, 16] x [-4, 0] mm, top face at z = 0


def dicraster_command():
    exe = shutil.which("dicraster")
    if exe is None and os.environ.get("DICRASTER_BUILD_DIR"):
        exe = os.path.join(os.environ["DICRASTER_BUILD_DIR"], "bin", "dicraster")
    if exe is None or not os.path.isfile(exe):
        pytest.fail("the dicraster command is not on PATH: source build/env.sh")
    return exe


def outputs(directory):
    """The files of a render, less the record and manifest (tested in test_sequence_output.py)."""
    return sorted(set(os.listdir(directory)) - {"dicraster-record.jsonl", "manifest.json"})


def run(*args, cwd=None):
    return subprocess.run([dicraster_command(), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


# VTK's hex20 numbers the top-face mid-edge nodes 12-15 and the vertical ones 16-19; Exodus II
# the other way round. vtkExodusIIReader converts, but VTK 9.2's vtkExodusIIWriter writes the
# connectivity as it is, so a hex20 grid round-trips scrambled. To write a correct Exodus file
# the grid handed to the writer is in Exodus order (checked by reading it back).
VTK_TO_EXODUS_HEX20 = list(range(12)) + [16, 17, 18, 19, 12, 13, 14, 15]


def hex20_block(n=(2, 2, 1), exodus_order=False):
    """n[0] x n[1] x n[2] hex20 elements filling SIZE, shared nodes, VTK node order (or Exodus
    order, see VTK_TO_EXODUS_HEX20)."""
    ids, pts, cells = {}, [], []

    def node(i, j, k):  # (i, j, k) on the half-element lattice
        if (i, j, k) not in ids:
            ids[i, j, k] = len(pts)
            pts.append((SIZE[0] * i / (2 * n[0]), SIZE[1] * j / (2 * n[1]),
                        -SIZE[2] + SIZE[2] * k / (2 * n[2])))
        return ids[i, j, k]

    for ek in range(n[2]):
        for ej in range(n[1]):
            for ei in range(n[0]):
                i, j, k = 2 * ei, 2 * ej, 2 * ek
                c = [(i, j, k), (i + 2, j, k), (i + 2, j + 2, k), (i, j + 2, k),
                     (i, j, k + 2), (i + 2, j, k + 2), (i + 2, j + 2, k + 2), (i, j + 2, k + 2)]
                edges = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
                         (0, 4), (1, 5), (2, 6), (3, 7)]
                mids = [tuple((np.array(c[a]) + np.array(c[b])) // 2) for a, b in edges]
                cells.append([node(*p) for p in c + mids])
    ug = vtkUnstructuredGrid()
    points = vtkPoints()
    points.SetData(numpy_support.numpy_to_vtk(np.array(pts), deep=1))
    ug.SetPoints(points)
    ug.Allocate(len(cells))
    for cell in cells:
        if exodus_order:
            cell = [cell[k] for k in VTK_TO_EXODUS_HEX20]
        ug.InsertNextCell(VTK_QUADRATIC_HEXAHEDRON, 20, cell)
    return ug


class DeformingHex20Block(TimeSeriesSource):
    """The hex20 block at reference points with "disp" = t (STEP + STRAIN x e_x) at time t."""

    def __init__(self, exodus_order=False):
        super().__init__(TIMES, mesh=hex20_block(exodus_order=exodus_order))

    def point_arrays(self, t):
        x = numpy_support.vtk_to_numpy(self.mesh.GetPoints().GetData())
        return {"disp": t * (STEP + np.outer(x[:, 0] * STRAIN, [1.0, 0.0, 0.0]))}


@pytest.fixture(scope="module")
def exodus_file(tmp_path_factory):
    from vtkmodules.vtkIOExodus import vtkExodusIIWriter

    path = tmp_path_factory.mktemp("exodus") / "block.e"
    source = DeformingHex20Block(exodus_order=True)
    writer = vtkExodusIIWriter()
    writer.SetFileName(str(path))
    writer.SetInputConnection(source.GetOutputPort())
    writer.WriteAllTimeStepsOn()
    writer.Write()
    assert path.is_file()
    # The file really holds a volume mesh of hex20 with three time steps.
    from vtkmodules.vtkIOExodus import vtkExodusIIReader
    reader = vtkExodusIIReader()
    reader.SetFileName(str(path))
    reader.UpdateInformation()
    assert reader.GetNumberOfTimeSteps() == len(TIMES)
    reader.Update()
    block = reader.GetOutput().GetBlock(0).GetBlock(0)
    assert block.GetCellType(0) == VTK_QUADRATIC_HEXAHEDRON
    reference = hex20_block()
    for c in range(reference.GetNumberOfCells()):
        for k in range(20):
            assert block.GetPoint(block.GetCell(c).GetPointId(k)) == \
                reference.GetPoint(reference.GetCell(c).GetPointId(k)), (c, k)
    return path


def decode(path):
    Image = pytest.importorskip("PIL.Image")
    with Image.open(path) as im:
        return np.array(im)


def calibration(path):
    """K, R, T from an OpenCV YAML through vtkDICCamera (its reader is tested elsewhere)."""
    import dicraster
    cam = dicraster.vtkDICCamera()
    assert cam.ReadOpenCVFile(str(path)), cam.GetLastError()
    fx, fy, cx, cy, skew = cam.GetIntrinsics()
    K = np.array([[fx, skew, cx], [0, fy, cy], [0, 0, 1]])
    return K, np.array(cam.GetRotation()).reshape(3, 3), np.array(cam.GetTranslation())


def convex_hull(p):
    """Andrew's monotone chain, counter-clockwise."""
    p = sorted(map(tuple, p))

    def half(points):
        h = []
        for q in points:
            while len(h) >= 2 and np.cross(np.subtract(h[-1], h[-2]), np.subtract(q, h[-2])) <= 0:
                h.pop()
            h.append(q)
        return h[:-1]
    return np.array(half(p) + half(p[::-1]))


def polygon_area(p):
    x, y = p[:, 0], p[:, 1]
    return abs((x * np.roll(y, -1) - np.roll(x, -1) * y).sum()) / 2


def polygon_centroid(p):
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (3 * cross.sum())


EVERY_OPTION = ["--input", "--displacement", "--texture", "--speckle", "--camera",
                "--sub-sampling", "--out", "--stereo-angle", "--standoff", "--baseline",
                "--format", "--bit-depth", "--frames", "--threads", "--background", "--scale",
                "--image-size", "--focal-length", "--pixel-size", "--view-direction", "--up",
                "--tcoords", "--interpolation", "--name-pattern", "--quiet"]


def test_help_lists_every_option():
    top = run("--help")
    assert top.returncode == 0 and "render" in top.stdout
    r = run("render", "--help")
    assert r.returncode == 0, r.stderr
    for option in EVERY_OPTION:
        assert option in r.stdout, option
    # ... and explains each: every option the parser has comes with a help text.
    from dicraster.cli import build_parser
    parser = build_parser()
    render = parser._subparsers._group_actions[0].choices["render"]
    for action in render._actions:
        assert action.help and len(action.help) > 10, action.option_strings
        for s in action.option_strings:
            assert s in r.stdout


def test_render_exodus_volume_mesh_stereo(exodus_file, tmp_path):
    """The issue's acceptance run: an Exodus hex20 volume mesh with time steps, every frame for
    two cameras."""
    out = tmp_path / "out"
    r = run("render", "--input", exodus_file, "--displacement", "disp", "--speckle", "4px",
            "--stereo-angle", "20", "--image-size", "240x200", "--sub-sampling", "2",
            "--threads", "2", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "rendering" in r.stderr  # the progress bar
    names = outputs(out)
    assert names == sorted([f"cam{c}_{k:04d}.tiff" for c in (0, 1) for k in range(3)]
                           + ["cam0.yaml", "cam1.yaml"])
    frames = {}
    for name in names:
        if name.endswith(".tiff"):
            a = decode(out / name)
            assert a.shape == (200, 240) and a.dtype == np.uint8, name
            frames[name] = a.astype(float)
            # The block is framed: speckled (contrast) and clear of the image border.
            seen = a > 0
            assert seen.mean() > 0.2 and a[seen].std() > 20, name
            rows, cols = np.nonzero(seen)
            assert rows.min() > 0 and cols.min() > 0 and rows.max() < 199 and cols.max() < 239
    # Silhouettes against the analytic projection of the deformed block's corners (a box's
    # silhouette is the convex hull of its projected corners), through the written calibration.
    corners = np.array([[x, y, z] for x in (0, SIZE[0]) for y in (0, SIZE[1])
                        for z in (-SIZE[2], 0)], float)
    for c in (0, 1):
        K, R, T = calibration(out / f"cam{c}.yaml")
        for k, t in enumerate(TIMES):
            X = corners + t * (STEP + np.outer(corners[:, 0] * STRAIN, [1.0, 0.0, 0.0]))
            x = (R @ X.T).T + T
            uv = (K @ (x / x[:, 2:]).T).T[:, :2]
            hull = convex_hull(uv)
            area = polygon_area(hull)
            perimeter = np.linalg.norm(hull - np.roll(hull, 1, axis=0), axis=1).sum()
            mask = frames[f"cam{c}_{k:04d}.tiff"] > 0
            # Edge pixels count whole or not at all (and a texel may undershoot to 0).
            assert abs(mask.sum() - area) <= 0.5 * perimeter, (c, k, mask.sum(), area)
            v, u = np.nonzero(mask)  # pixel (u, v) centred at (u, v), row 0 = top
            centroid = polygon_centroid(hull)
            assert np.abs([u.mean() - centroid[0], v.mean() - centroid[1]]).max() < 0.5, \
                (c, k, u.mean(), v.mean(), centroid)
    # It moves: +x translation and stretch move the speckles right in both cameras.
    for c in (0, 1):
        first, last = frames[f"cam{c}_0000.tiff"], frames[f"cam{c}_0002.tiff"]
        cols = np.arange(240)
        assert (last.sum(0) @ cols) / last.sum() > (first.sum(0) @ cols) / first.sum() + 1.0
    assert not np.array_equal(frames["cam0_0000.tiff"], frames["cam1_0000.tiff"])


def test_render_camera_files_texture_and_frames(exodus_file, tmp_path):
    # Camera files from a first run; a speckle image written with PIL as the texture.
    Image = pytest.importorskip("PIL.Image")
    first = tmp_path / "first"
    r = run("render", "-i", exodus_file, "-d", "disp", "--speckle", "5", "--stereo-angle", "15",
            "--image-size", "160x120", "--frames", "0", "-q", "-o", first)
    assert r.returncode == 0, r.stderr
    rng = np.random.default_rng(7)
    texture = tmp_path / "speckle.png"
    Image.fromarray((rng.random((64, 64)) * 255).astype(np.uint8)).save(texture)
    out = tmp_path / "out"
    r = run("render", "--input", exodus_file, "--displacement", "disp", "--texture", texture,
            "--camera", first / "cam0.yaml", "--camera", first / "cam1.yaml",
            "--frames", "0,2", "--format", "png", "--bit-depth", "16", "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    assert outputs(out) == ["cam0.yaml", "cam0_0000.png", "cam0_0002.png",
                            "cam1.yaml", "cam1_0000.png", "cam1_0002.png"]
    a = decode(out / "cam1_0002.png")
    assert a.shape == (120, 160) and a.max() > 255  # 16-bit levels of an 8-bit texture (x 257)
    assert r.stderr == ""  # --quiet


def bad(tmp_path, exodus_file):
    """Bad inputs and a word the one-line message must contain."""
    garbage = tmp_path / "garbage.e"
    garbage.write_bytes(b"\x00not exodus" * 10)
    truncated = tmp_path / "truncated.e"
    truncated.write_bytes(exodus_file.read_bytes()[:100])
    bad_vtu = tmp_path / "broken.vtu"
    bad_vtu.write_text("<VTKFile type='UnstructuredGrid'><oops")
    bad_yaml = tmp_path / "badcam.yaml"
    bad_yaml.write_text("%YAML:1.0\n---\nimage_width: 100\n")
    common = ["--speckle", "4px", "--out", tmp_path / "o"]
    stereo = ["--stereo-angle", "20", "--image-size", "64x48"]
    return [
        (["--input", tmp_path / "nope.e", "-d", "disp", *stereo, *common], "nope.e"),
        (["--input", garbage, "-d", "disp", *stereo, *common], "garbage.e"),
        (["--input", truncated, "-d", "disp", *stereo, *common], "truncated.e"),
        (["--input", bad_vtu, *stereo, *common], "broken.vtu"),
        (["--input", exodus_file, "-d", "displacement", *stereo, *common], "displacement"),
        (["--input", exodus_file, "-d", "disp", "--camera", bad_yaml, *common], "badcam.yaml"),
        (["--input", exodus_file, "-d", "disp", "--camera", tmp_path / "none.yaml", *common],
         "none.yaml"),
        (["--input", exodus_file, "-d", "disp", *common], "camera"),
        (["--input", exodus_file, "-d", "disp", "--frames", "7", *stereo, *common], "frame 7"),
        (["--input", exodus_file, "-d", "disp", "--texture", tmp_path / "none.tiff", *stereo,
          "--out", tmp_path / "o"], "none.tiff"),
        (["--input", exodus_file, "-d", "disp", "--format", "bmp", "--bit-depth", "16", *stereo,
          *common], "BMP"),
        (["--input", exodus_file, "-d", "disp", "--stereo-angle", "200", "--image-size", "64x48",
          *common], "angle"),
    ]


def test_bad_input_fails_with_a_message(tmp_path, exodus_file):
    for args, word in bad(tmp_path, exodus_file):
        r = run("render", *args)
        assert r.returncode != 0, (args, r.stderr)
        assert "Traceback" not in r.stderr, r.stderr
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("dicraster: error:"), r.stderr
        assert word in lines[-1], (word, r.stderr)
    assert not (tmp_path / "o").exists() or not any(
        f.endswith(".tiff") for f in os.listdir(tmp_path / "o"))


def test_usage_errors():
    r = run("render", "--input", "x.e")  # no --out, no texture
    assert r.returncode == 2 and "--out" in r.stderr
    r = run("render", "--input", "x.e", "--out", "o", "--speckle", "4px", "--texture", "t.tiff")
    assert r.returncode == 2 and "not allowed" in r.stderr
    r = run("render", "--input", "x.e", "--out", "o", "--speckle", "big")
    assert r.returncode == 2 and "4px" in r.stderr


def test_render_vtu_without_time_steps(tmp_path):
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    mesh = tmp_path / "block.vtu"
    writer = vtkXMLUnstructuredGridWriter()
    writer.SetFileName(str(mesh))
    writer.SetInputData(hex20_block())
    writer.Write()
    r = run("render", "--input", mesh, "--speckle", "3px", "--stereo-angle", "30",
            "--image-size", "100x80", "--format", "bmp", "-q", "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    assert outputs(tmp_path / "out") == ["cam0.yaml", "cam0_0000.bmp", "cam1.yaml",
                                         "cam1_0000.bmp"]
    assert decode(tmp_path / "out" / "cam1_0000.bmp").shape[:2] == (80, 100)
