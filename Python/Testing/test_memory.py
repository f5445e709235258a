"""Memory: vtkDICRasterFilter.EstimateMemory (eq. 37), the estimate of a whole
sequence render (dicraster.render.estimate_memory), the peak RSS of a real render against it,
`dicraster render --dry-run` and --memory-budget."""
import json
import os
import subprocess
import sys

import pytest

import dicraster
from dicraster.render import MemoryBudgetError, estimate_memory
from sequence_fixtures import DeformingBlock, hex8_block, run, subprocess_tests, write_exodus

MiB = 1 << 20
# Slack of the peak-RSS test: what a render touches beyond the estimate's arrays, measured at
# 8-10 MiB with images of 400 x 300 to 2000 x 1500 px: TBB's worker threads, libraries first
# used while rendering or writing (libtiff's buffers), the pipeline's per-frame objects and the
# allocator's rounding.
RSS_SLACK = 16 * MiB


def cameras(w, h):
    # The 20 x 16 mm block filling about half of a w-pixel-wide image at 300 mm.
    return dicraster.stereo_rig(300.0, 20.0, image_size=(w, h), focal_length_mm=50.0,
                                pixel_size_mm=0.05 * 200 / w, target=(10.0, 8.0, 0.0))


def test_filter_estimate_has_eq_37_parts():
    """The frames part is exactly the images: one double per pixel and channel for each camera
    and the one being converted (36 bytes a pixel more with the truth arrays); the total is
    geometry + frames + threads x per thread; the geometry at least holds the mesh's arrays."""
    mesh = hex8_block()
    for truth in (False, True):
        filt = dicraster.vtkDICRasterFilter()
        filt.SetInputData(mesh)
        for cam in cameras(640, 480):
            filt.AddCamera(cam)
        filt.SetNumberOfThreads(3)
        filt.SetOutputTruthArrays(truth)
        total = filt.EstimateMemory()
        assert filt.GetEstimatedThreads() == 3
        assert filt.GetEstimatedFramesMemory() == 3 * 640 * 480 * (8 + (36 if truth else 0))
        assert total == (filt.GetEstimatedGeometryMemory() + filt.GetEstimatedFramesMemory()
                         + 3 * filt.GetEstimatedPerThreadMemory())
        points, cells = mesh.GetNumberOfPoints(), mesh.GetNumberOfCells()
        assert filt.GetEstimatedGeometryMemory() > points * 3 * 8 + cells * 4 * 8
    # Each worker adds its buffers; the images do not depend on the workers or the sub-sampling.
    t1, t4 = (estimate_memory(mesh, cameras(640, 480), subsampling=s, threads=t)
              for s, t in ((1, 1), (4, 4)))
    assert t4["frames"] == t1["frames"] and t4["threads"] == 4
    assert t4["total"] - t1["total"] == 4 * t4["per_thread"] - t1["per_thread"]


def test_filter_estimate_counts_the_kept_static_geometry():
    """A mesh that stays the same from one update to the next is kept prepared, per camera
    (Core's GeometryCache), from its second update on; EstimateMemory counts what is kept: a
    prepared record of about a kilobyte per drawn surface element and camera."""
    mesh = hex8_block((20, 16, 1))
    filt = dicraster.vtkDICRasterFilter()
    filt.SetInputData(mesh)
    for cam in cameras(320, 240):
        filt.AddCamera(cam)
    before = filt.EstimateMemory()
    geometry_before = filt.GetEstimatedGeometryMemory()
    for _ in range(2):
        filt.Modified()
        filt.Update()
    kept = filt.EstimateMemory() - before
    assert filt.GetEstimatedGeometryMemory() - geometry_before == kept
    faces = 2 * 20 * 16 + 2 * (20 + 16)  # the block's surface quads, about half of them drawn
    assert 2 * (faces // 4) * 500 < kept < 2 * faces * 8000


def test_filter_estimate_errors():
    filt = dicraster.vtkDICRasterFilter()
    from dicraster.vtkerrors import ErrorCollector
    errors = ErrorCollector(filt)
    assert filt.EstimateMemory() == -1
    assert "no input" in errors.messages[0]
    errors.clear()
    filt.SetInputData(hex8_block())
    assert filt.EstimateMemory() == -1  # no cameras
    assert "camera" in errors.messages[0].lower()
    errors.close()


def test_estimate_does_not_grow_with_the_frame_count():
    a = estimate_memory(DeformingBlock(2), cameras(320, 240), displacement="disp")
    b = estimate_memory(DeformingBlock(50), cameras(320, 240), displacement="disp")
    assert a == b


RSS_SCRIPT = r"""
import json, resource, sys
import dicraster
from dicraster import readers
from dicraster.render import estimate_memory
from vtkmodules.vtkIOImage import vtkTIFFWriter  # loaded before the baseline
from sequence_fixtures import DeformingBlock
w, h, frames, truth, out = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), \
    sys.argv[4] == "1", sys.argv[5]
cams = dicraster.stereo_rig(300.0, 20.0, image_size=(w, h), focal_length_mm=50.0,
                            pixel_size_mm=0.05 * 200 / w, target=(10.0, 8.0, 0.0))
tex = dicraster.vtkDICSpeckleSource()
tex.SetDimensions(512, 512)
tex.SetSpeckleDiameter(4)
source = readers.planar_texture_coordinates(DeformingBlock(frames))
options = dict(displacement="disp", texture=tex, subsampling=2, truth=truth, threads=2)
estimate = estimate_memory(source, cams, **options)
# The peak so far includes whatever came and went before (imports, the estimate's conversion):
# Linux resets it to the current RSS on "5" in clear_refs, so that the peak below is the
# render's own.
try:
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    reset = True
except OSError:
    reset = False
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
dicraster.render_sequence(source, cams, out, progress=False, **options)
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
import os
rss = int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
print(json.dumps({"growth": after - before, "before": before, "rss_end": rss, "reset": reset,
                  **estimate}))
"""


# Under AddressSanitizer (`make sanitize` preloads libasan) every allocation carries shadow memory
# and redzones, so the resident size measures the sanitizer, not the renderer.
under_asan = pytest.mark.skipif("libasan" in os.environ.get("LD_PRELOAD", ""),
                                reason="peak RSS is not meaningful under AddressSanitizer")


@subprocess_tests
@under_asan
@pytest.mark.parametrize("w, h, frames, truth", [(2000, 1500, 6, False), (1000, 800, 3, True)])
def test_peak_rss_stays_within_the_estimate(tmp_path, w, h, frames, truth):
    """A sequence render in a fresh process: the growth of its peak RSS over the render stays
    within the estimate plus RSS_SLACK. Six 2000 x 1500 frames of two cameras held at once would
    be 12 x 23 MiB, over twice the estimate: the frames are streamed to disk."""
    python = os.environ.get("DICRASTER_PYTHON", "/usr/bin/python3")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.dirname(__file__), os.environ.get("PYTHONPATH", "")]))
    # Through sh, which forks the interpreter: exec records the replaced memory's peak in the
    # process's ru_maxrss, so an interpreter started straight from this (large) test process
    # would start with this process's peak.
    r = subprocess.run(["/bin/sh", "-c", '"$0" "$@"; exit $?', python, "-c", RSS_SCRIPT,
                        str(w), str(h), str(frames), "1" if truth else "0",
                        str(tmp_path / "out")],
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout.strip().splitlines()[-1])
    print(f"{w}x{h} x2 cameras, {frames} frames, truth={truth}: peak RSS growth "
          f"{m['growth'] / MiB:.1f} MiB, estimate {m['total'] / MiB:.1f} MiB (geometry "
          f"{m['geometry'] / MiB:.1f}, frames {m['frames'] / MiB:.1f}, {m['threads']} x "
          f"{m['per_thread'] / MiB:.2f} per thread, writing {m['writing'] / MiB:.1f}); "
          f"before {m['before'] / MiB:.1f} MiB, end {m['rss_end'] / MiB:.1f} MiB")
    assert len([f for f in os.listdir(tmp_path / "out") if f.endswith(".tiff")]) == \
        2 * frames * (3 if truth else 1)
    assert m["growth"] <= m["total"] + RSS_SLACK
    # ... and the estimate is not a gross over-estimate either: the images dominate here.
    if m["reset"]:  # else the peak may predate the render
        assert m["growth"] >= 0.6 * m["total"]


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    return write_exodus(tmp_path_factory.mktemp("mesh") / "block.e", 5)


ARGS = ["--displacement", "disp", "--speckle", "4px", "--stereo-angle", "20",
        "--image-size", "1200x900", "--sub-sampling", "3", "--threads", "2"]


@subprocess_tests
def test_dry_run_prints_the_estimate_and_writes_nothing(mesh, tmp_path):
    out = tmp_path / "out"
    r = run("render", "--input", mesh, *ARGS, "--frames", "1-4", "--dry-run", "--out", out)
    assert r.returncode == 0, r.stderr
    assert not out.exists()
    assert "jobs: 8 (4 frames x 2 cameras" in r.stdout, r.stdout
    # The figures are the API's estimate of the same render, in exact bytes.
    from dicraster import readers
    from dicraster.cli import build_parser, make_speckle, stereo_cameras, \
        auto_speckle_resolution
    from vtkmodules.util import numpy_support
    args = build_parser().parse_args(["render", "--input", str(mesh), *ARGS, "--out", "x"])
    reader = readers.read_mesh(str(mesh))
    reader.Update()
    points = numpy_support.vtk_to_numpy(
        reader.GetOutputDataObject(0).GetPoints().GetData()).astype(float)
    cams = stereo_cameras(args, points)
    texture = make_speckle(4.0, auto_speckle_resolution(points, cams[0]), 0.5, 1, 8)
    expected = estimate_memory(readers.planar_texture_coordinates(reader), cams,
                               displacement="disp", texture=texture, subsampling=3, threads=2)
    for part in ("geometry", "frames", "per_thread", "writing", "total"):
        line = next(l for l in r.stdout.splitlines() if l.strip().startswith(
            {"frames": "frames", "per_thread": "per thread"}.get(part, part)))
        assert f"({expected[part]} bytes)" in line, (part, line)
        assert "iB" in line  # and human-readable
    assert "per thread (x 2)" in r.stdout


@subprocess_tests
def test_memory_budget_refuses_before_writing(mesh, tmp_path):
    out = tmp_path / "out"
    r = run("render", "--input", mesh, *ARGS, "--memory-budget", "8M", "--out", out)
    assert r.returncode == 1
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dicraster: error: the render needs about")
    assert "over the memory budget of 8 MiB (8388608 bytes)" in lines[0], lines[0]
    assert not out.exists()
    r = run("render", "--input", mesh, *ARGS, "--memory-budget", "8M", "--dry-run", "--out", out)
    assert r.returncode == 1 and "over the memory budget" in r.stderr and not out.exists()
    r = run("render", "--input", mesh, *ARGS, "--memory-budget", "4G", "--frames", "0", "-q",
            "--out", out)
    assert r.returncode == 0, r.stderr
    r = run("render", "--input", mesh, *ARGS, "--memory-budget", "lots", "--out", out)
    assert r.returncode == 2 and "4G" in r.stderr


def test_memory_budget_api(tmp_path):
    with pytest.raises(MemoryBudgetError, match="over the memory budget"):
        dicraster.render_sequence(DeformingBlock(3), cameras(640, 480), tmp_path / "out",
                                  displacement="disp", progress=False, memory_budget="1M")
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match="memory_budget"):
        dicraster.render_sequence(DeformingBlock(3), cameras(640, 480), tmp_path / "out",
                                  progress=False, memory_budget=-5)
