"""`dicraster sweep`: a sweep description expands into the Cartesian product of its
values, each variant's files are those `dicraster render` writes with that variant's options
(the reference: a render run here with the options spelled out, not through the sweep), the
sweep manifest maps every file to its parameters with the file's own sha256 (hashlib here), and
a sweep over 2 MPI ranks gives the same files and manifest."""
import hashlib
import itertools
import json
import os
import shutil
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from dicraster import distribute  # noqa: E402
from sequence_fixtures import dicraster_command, run, write_exodus  # noqa: E402

SWEEP = {"stereo-angle": [15, 25], "distortion": ["0,0,0,0", "-0.2,0.05,0,0"],
         "noise-seed": [1, 2]}
RENDER = {"displacement": "disp", "speckle": "4px", "image-size": "96x72", "frames": "0-1",
          "threads": 1, "truth": True, "shot-noise": True, "noise-gain": 2}


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    return write_exodus(tmp_path_factory.mktemp("mesh") / "block.e", 2)


def describe(tmp_path, mesh):
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps({"render": {"input": str(mesh), **RENDER}, "sweep": SWEEP}))
    return path


def sha(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


@pytest.fixture(scope="module")
def serial(mesh, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    r = run("sweep", describe(tmp, mesh), "--out", tmp / "out", "-q")
    assert r.returncode == 0, r.stderr
    return tmp / "out"


def test_sweep_manifest_maps_every_file_to_its_parameters(serial):
    m = json.load(open(serial / "sweep-manifest.json"))
    expected = [dict(zip(SWEEP, values)) for values in itertools.product(*SWEEP.values())]
    assert [v["parameters"] for v in m["variants"]] == expected
    assert len(m["files"]) == len(expected) * (2 + 2 * 2 * 3)  # calibrations; image, u, v
    by_dir = {v["directory"]: v["parameters"] for v in m["variants"]}
    for entry in m["files"]:
        assert entry["parameters"] == by_dir[entry["file"].split("/")[0]]
        assert sha(serial / entry["file"]) == entry["sha256"]
    listed = {e["file"] for e in m["files"]}
    on_disk = {f"{d}/{f}" for d in by_dir for f in os.listdir(serial / d)
               if f not in ("manifest.json", "dicraster-record.jsonl")}
    assert listed == on_disk


def test_sweep_variant_equals_the_render_with_its_options(serial, mesh, tmp_path):
    m = json.load(open(serial / "sweep-manifest.json"))
    variant = m["variants"][6]  # angle 25, the distorted lens, noise seed 1
    assert variant["parameters"] == {"stereo-angle": 25, "distortion": "-0.2,0.05,0,0",
                                     "noise-seed": 1}
    out = tmp_path / "direct"
    r = run("render", "--input", mesh, "--displacement", "disp", "--speckle", "4px",
            "--image-size", "96x72", "--frames", "0-1", "--threads", "1", "--truth",
            "--shot-noise", "--noise-gain", "2", "--stereo-angle", "25",
            "--distortion=-0.2,0.05,0,0", "--noise-seed", "1", "-q", "--out", out)
    assert r.returncode == 0, r.stderr
    for f in os.listdir(out):
        if f.endswith(".tiff"):
            assert sha(out / f) == sha(serial / variant["directory"] / f), f
    # The variants differ where their parameters do (the lens, the noise seed).
    assert sha(serial / "variant_0006" / "cam0_0001.tiff") != \
        sha(serial / "variant_0004" / "cam0_0001.tiff")
    assert sha(serial / "variant_0006" / "cam0_0001.tiff") != \
        sha(serial / "variant_0007" / "cam0_0001.tiff")


@pytest.mark.skipif(shutil.which("mpirun") is None, reason="mpirun (Open MPI) is not installed")
def test_sweep_over_mpi_ranks_gives_the_same_files(serial, mesh, tmp_path):
    command, env = distribute.local_mpirun(2, [dicraster_command(), "sweep",
                                               str(describe(tmp_path, mesh)), "--mpi", "-q",
                                               "--out", str(tmp_path / "out")])
    r = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    ours = json.load(open(tmp_path / "out" / "sweep-manifest.json"))["files"]
    theirs = json.load(open(serial / "sweep-manifest.json"))["files"]
    assert [(e["file"], e["sha256"], e["parameters"]) for e in ours] == \
        [(e["file"], e["sha256"], e["parameters"]) for e in theirs]


def test_bad_sweep_description_is_refused(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"render": {}, "sweep": {"stereo-angle": 20}}))
    r = run("sweep", path, "--out", tmp_path / "out")
    assert r.returncode == 1
    assert "stereo-angle" in r.stderr and "list" in r.stderr
