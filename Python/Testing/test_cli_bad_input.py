"""Bad input at the command line, one class per test: each must fail with exit
status 1, one line naming the problem, and no output file. (test_cli.py covers a missing mesh, a
garbage or header-only Exodus file, a malformed VTU, a camera file without its keys, a missing
array and a frame past the end.)"""
import os

import pytest

from sequence_fixtures import run, subprocess_tests, write_exodus, write_vtu

pytestmark = subprocess_tests

STEREO = ["--stereo-angle", "20", "--image-size", "64x48"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    mesh = write_exodus(d / "block.e", 12)
    vtu = write_vtu(d / "block.vtu")
    good = d / "good"
    r = run("render", "--input", mesh, "-d", "disp", "--speckle", "4px", *STEREO, "--frames",
            "0", "-q", "--out", good)
    assert r.returncode == 0, r.stderr
    return {"mesh": mesh, "vtu": vtu, "yaml": (good / "cam0.yaml").read_text(), "dir": d}


def fails(tmp_path, args, *words):
    out = tmp_path / "out"
    r = run("render", *args, "--speckle", "4px", "--out", out)
    assert r.returncode == 1, (args, r.returncode, r.stderr)
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("dicraster: error:"), r.stderr
    assert "Traceback" not in r.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert not out.exists() or os.listdir(out) == [], os.listdir(out)
    return lines[0]


def cut(path, fraction, dest):
    data = path.read_bytes()
    dest.write_bytes(data[:int(len(data) * fraction)])
    return dest


@pytest.mark.parametrize("fraction", [0.5, 0.9])
def test_truncated_exodus(files, tmp_path, fraction):
    # The header survives, so the reader opens it; the missing records' times read as 0.
    mesh = cut(files["mesh"], fraction, tmp_path / "cut.e")
    fails(tmp_path, ["--input", mesh, "-d", "disp", *STEREO], "cut.e", "truncated")


@pytest.mark.parametrize("fraction", [0.3, 0.6, 0.95])
def test_truncated_vtu(files, tmp_path, fraction):
    mesh = cut(files["vtu"], fraction, tmp_path / "cut.vtu")
    fails(tmp_path, ["--input", mesh, *STEREO], "cut.vtu")


def test_unreadable_mesh(files, tmp_path):
    # A directory where the mesh file should be: exists, but is no file to read.
    d = tmp_path / "dir.vtu"
    d.mkdir()
    fails(tmp_path, ["--input", d, *STEREO], "dir.vtu")
    empty = tmp_path / "empty.e"
    empty.write_bytes(b"")
    fails(tmp_path, ["--input", empty, "-d", "disp", *STEREO], "empty.e")


def camera_file(files, tmp_path, name, edit):
    path = tmp_path / name
    path.write_text(edit(files["yaml"]))
    return path


FX = "1.4492753623188406e+04, 0."  # the camera matrix's first entry, fx, in the good file


@pytest.mark.parametrize("name, edit, words", [
    ("half.yaml", lambda y: y[:len(y) // 2], ["half.yaml"]),
    ("noT.yaml", lambda y: y[:y.index("T: !!")], ["noT.yaml", "'T'"]),
    ("syntax.yaml", lambda y: y.replace("rows: 3", "rows: [3", 1), ["syntax.yaml"]),
    ("empty.yaml", lambda y: "", ["empty.yaml"]),
])
def test_truncated_or_invalid_camera_file(files, tmp_path, name, edit, words):
    cam = camera_file(files, tmp_path, name, edit)
    fails(tmp_path, ["--input", files["mesh"], "-d", "disp", "--camera", cam], *words)


@pytest.mark.parametrize("name, edit, words", [
    ("nan_fx.yaml", lambda y: y.replace(FX, ".nan, 0.", 1), ["fx", "nan"]),
    ("nan_R.yaml", lambda y: y.replace("9.8480775301220813e-01", ".nan", 1), ["rotation"]),
    ("inf_T.yaml", lambda y: y.replace("8.5907848278821602e+03", ".inf", 1), ["translation"]),
    ("nan_k1.yaml", lambda y: y.replace("data: [ 0., 0., 0., 0., 0. ]",
                                        "data: [ .nan, 0., 0., 0., 0. ]", 1), ["k1"]),
])
def test_nan_in_camera_parameters(files, tmp_path, name, edit, words):
    cam = camera_file(files, tmp_path, name, edit)
    assert cam.read_text() != files["yaml"]
    fails(tmp_path, ["--input", files["mesh"], "-d", "disp", "--camera", cam], name, *words)


@pytest.mark.parametrize("value", ["0.", "-1.4492753623188406e+04"])
def test_zero_or_negative_focal_length(files, tmp_path, value):
    cam = camera_file(files, tmp_path, "f.yaml", lambda y: y.replace(FX, f"{value}, 0.", 1))
    fails(tmp_path, ["--input", files["mesh"], "-d", "disp", "--camera", cam], "f.yaml", "fx",
          "positive")
    for option in ("--focal-length", "--pixel-size"):
        fails(tmp_path, ["--input", files["mesh"], "-d", "disp", *STEREO, f"{option}={value}"],
              "positive")


@pytest.mark.parametrize("frames, word", [("12", "frame 12"), ("3-40", "frame 12"),
                                          ("0,x", "'x'")])
def test_frame_index_out_of_range(files, tmp_path, frames, word):
    fails(tmp_path, ["--input", files["mesh"], "-d", "disp", *STEREO, "--frames", frames], word)


def test_memory_budget_exceeded(files, tmp_path):
    line = fails(tmp_path, ["--input", files["mesh"], "-d", "disp", "--stereo-angle", "20",
                            "--image-size", "4000x3000", "--memory-budget", "64M"],
                 "over the memory budget of 64 MiB (67108864 bytes)", "needs about")
    assert "bytes" in line.split("over")[0]  # the estimate, exactly


def malformed_vtu(path, offsets, connectivity, types, points=8):
    """A .vtu holding exactly these cells (VTK's writer and reader check neither ids nor
    offsets): the file a converter bug or a crafted mesh gives the CLI."""
    import numpy as np
    from vtkmodules.util.numpy_support import numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints, vtkUnsignedCharArray
    import vtkmodules.vtkCommonDataModel as dm
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

    g = dm.vtkUnstructuredGrid()
    p = vtkPoints()
    p.SetDataTypeToDouble()
    for k in range(points):
        p.InsertNextPoint(0.01 * (k % 4), 0.01 * (k // 4), 0.0)
    g.SetPoints(p)
    cells = dm.vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.array(offsets, dtype=np.int64), deep=1),
                  numpy_to_vtkIdTypeArray(np.array(connectivity, dtype=np.int64), deep=1))
    t = vtkUnsignedCharArray()
    for v in types:
        t.InsertNextValue(v)
    g.SetCells(t, cells)
    w = vtkXMLUnstructuredGridWriter()
    w.SetFileName(str(path))
    w.SetInputData(g)
    w.SetDataModeToAscii()
    assert w.Write() == 1
    return path


QUAD8 = 23  # VTK_QUADRATIC_QUAD


@pytest.mark.parametrize("bad", [100000, -1, 8])
def test_vtu_cell_names_a_node_the_mesh_lacks(tmp_path, bad):
    # The case of a crafted file: the second quad8 names node 100000 of an 8-node mesh. The conversion
    # indexed its arrays with it (a different garbage number in the message on every run).
    conn = [0, 1, 2, 3, 4, 5, 6, 7] + [0, 1, 2, 3, 4, 5, 6, bad]
    mesh = malformed_vtu(tmp_path / "bad.vtu", [0, 8, 16], conn, [QUAD8, QUAD8])
    expected = f"cell 1 of the input uses point id {bad}, but the input has 8 points"
    line = fails(tmp_path, ["--input", mesh, *STEREO, "--standoff", "0.5", "-q"], expected)
    assert line.endswith(expected), line  # the id itself, not what lies beyond an array


def test_vtu_with_offsets_past_its_connectivity(tmp_path):
    # vtkXMLUnstructuredGridReader checks this one itself; the CLI reports its message.
    mesh = malformed_vtu(tmp_path / "offsets.vtu", [0, 8, 40], list(range(8)) * 2, [QUAD8] * 2)
    fails(tmp_path, ["--input", mesh, *STEREO, "--standoff", "0.5", "-q"], "offsets.vtu",
          "connectivity", "not long enough")
