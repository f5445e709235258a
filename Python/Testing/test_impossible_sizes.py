"""Impossible sizes: a render whose eq.-37 estimate exceeds the memory this machine has
(Core's availableMemory: MemAvailable, lowered to the cgroup's limit) is refused before anything
is allocated, with the numbers (needed, available), the camera and what to lower; std::bad_alloc
never is the message. Through vtkDICRasterFilter (an error, no output; the filter renders again
afterwards), dicraster.render_sequence (InsufficientMemoryError before anything is written) and
`dicraster render` (exit 1, one line, no output directory); and a run that fails after writing
its calibration files but before its first image leaves none of them behind."""
import os
import re

import pytest

import dicraster
from dicraster import memory
from dicraster.render import InsufficientMemoryError, MemoryBudgetError, estimate_memory
from dicraster.vtkerrors import ErrorCollector
from sequence_fixtures import DeformingBlock, hex8_block, run, subprocess_tests, write_exodus

GiB = 1 << 30


def impossible_side():
    """200000 px (320 GB of intensities alone), or more on a machine that has that much: a
    square camera whose image alone is over twice the available memory."""
    available = dicraster.vtkDICRasterFilter.GetAvailableMemory()
    assert available > 0, "Core could not read the available memory (/proc/meminfo)"
    side = 200000
    while side * side * 8 < 2 * available:
        side *= 2
    return side, available


def rig(w, h):
    return dicraster.stereo_rig(300.0, 20.0, image_size=(w, h), focal_length_mm=50.0,
                                pixel_size_mm=0.05 * 200 / min(w, 2000),
                                target=(10.0, 8.0, 0.0))


def numbers(message):
    """The (bytes) figures of a refusal: needed, available."""
    m = re.search(r"needs about [0-9.]+ [KMGTPE]?i?B of memory \((\d+) bytes\) but only "
                  r"[0-9.]+ [KMGTPE]?i?B \((\d+) bytes\) is available", message)
    assert m, message
    return int(m.group(1)), int(m.group(2))


def test_available_memory_is_this_machines():
    """Core's figure is positive and at most MemAvailable (read here independently; a cgroup limit
    can only lower it)."""
    with open("/proc/meminfo") as f:
        meminfo = dict(line.split(":", 1) for line in f)
    mem_available = int(meminfo["MemAvailable"].split()[0]) * 1024
    got = memory.available()
    assert got is not None and 0 < got
    assert got <= mem_available * 1.05 + (64 << 20)  # it moves a little between the reads


def test_filter_refuses_an_impossible_camera_and_renders_afterwards():
    side, available = impossible_side()
    filt = dicraster.vtkDICRasterFilter()
    filt.SetInputData(hex8_block())
    for cam in rig(side, side):
        filt.AddCamera(cam)
    filt.SetNumberOfThreads(2)
    errors = ErrorCollector(filt)
    filt.Update()
    assert errors.messages, "not refused"
    message = errors.messages[0]
    assert "bad_alloc" not in message
    assert message.startswith(f"Rendering camera 'cam0' ({side} x {side} px, the largest of 2) "
                              "needs about"), message
    needed, free = numbers(message)
    # Needed: at least the images the update holds (2 cameras + 1, 8 bytes a pixel), which is
    # what the filter's own estimate says; available: about what Core reports.
    assert needed >= 3 * side * side * 8
    assert needed == filt.EstimateMemory()
    assert 0.5 * available < free < 2 * available
    assert "the images take" in message and "a smaller image size" in message
    assert message.index("the images take") < message.index("the workers' tile buffers")
    out = filt.GetOutputDataObject(0)
    assert out is None or out.GetNumberOfBlocks() == 0
    # A possible size afterwards renders.
    errors.clear()
    filt.RemoveAllCameras()
    for cam in rig(64, 48):
        filt.AddCamera(cam)
    filt.Update()
    assert not errors.messages, errors.messages
    assert filt.GetOutputDataObject(0).GetNumberOfBlocks() == 2
    errors.close()


def test_truth_arrays_are_named_when_they_count():
    """With truth arrays the advice names them; the figures are the filter's estimate."""
    side, _ = impossible_side()
    filt = dicraster.vtkDICRasterFilter()
    filt.SetInputData(hex8_block())
    filt.SetOutputTruthArrays(True)
    filt.AddCamera(rig(side, side)[0])
    errors = ErrorCollector(filt)
    filt.Update()
    assert errors.messages and "no truth arrays" in errors.messages[0], errors.messages
    errors.close()


def test_render_sequence_refuses_before_writing(tmp_path):
    side, _ = impossible_side()
    out = tmp_path / "out"
    with pytest.raises(InsufficientMemoryError) as e:
        dicraster.render_sequence(DeformingBlock(3), rig(side, side), out, displacement="disp",
                                  progress=False, threads=2)
    message = str(e.value)
    assert message.startswith(f"camera 'cam0' ({side} x {side} px, the largest of 2): the render "
                              "needs about"), message
    needed, _ = numbers(message)
    expected = estimate_memory(DeformingBlock(3), rig(side, side), displacement="disp",
                                         threads=2)
    assert needed == expected["total"]
    assert "a smaller --image-size" in message
    assert not out.exists()
    assert isinstance(e.value, MemoryBudgetError)  # what callers of the budget already catch


def test_render_sequence_refuses_on_a_small_machine(tmp_path, monkeypatch):
    """An ordinary size on a machine with 1 MiB left: the exact numbers, nothing written."""
    monkeypatch.setattr(memory, "available", lambda: 1 << 20)
    out = tmp_path / "out"
    cams = rig(640, 480)
    with pytest.raises(InsufficientMemoryError) as e:
        dicraster.render_sequence(DeformingBlock(3), cams, out, displacement="disp",
                                  progress=False, threads=3, subsampling=3)
    expected = estimate_memory(DeformingBlock(3), cams, displacement="disp", threads=3,
                                         subsampling=3)
    message = str(e.value)
    assert numbers(message) == (expected["total"], 1 << 20), message
    assert "but only 1 MiB (1048576 bytes) is available" in message
    assert f"3 threads x {memory.format_bytes(expected['per_thread'])}" in message
    assert "--sub-sampling (now 3)" in message
    assert not out.exists()
    # With the memory it has, the same render runs.
    monkeypatch.setattr(memory, "available", lambda: 64 * GiB)
    files = dicraster.render_sequence(DeformingBlock(3), cams, out, displacement="disp",
                                      progress=False, threads=3, subsampling=3)
    assert len(files) == 2 + 6


class FailsOnFrame(DeformingBlock):
    """DeformingBlock whose update for time `bad` gives a 2-component displacement (the filter
    refuses it) but whose other updates are good (so the estimate before the run succeeds)."""

    def __init__(self, steps, bad):
        super().__init__(steps)
        self.bad = bad

    def point_arrays(self, t):
        arrays = super().point_arrays(t)
        if t == self.bad:
            arrays["disp"] = arrays["disp"][:, :2].copy()
        return arrays


def test_a_run_failing_before_its_first_image_leaves_no_calibration(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(Exception) as e:
        dicraster.render_sequence(FailsOnFrame(3, bad=0.0), rig(64, 48), out,
                                  displacement="disp", progress=False)
    assert "component" in str(e.value), e.value
    assert not out.exists(), os.listdir(out)
    # Into an existing directory: it stays, empty.
    out.mkdir()
    with pytest.raises(Exception):
        dicraster.render_sequence(FailsOnFrame(3, bad=0.0), rig(64, 48), out,
                                  displacement="disp", progress=False)
    assert os.listdir(out) == []


def test_a_run_failing_later_is_incomplete_and_resumes(tmp_path):
    """After its first images a failed run keeps them with their calibration files, listed in
    the record, and no manifest (incomplete); --resume finishes it."""
    out = tmp_path / "out"
    with pytest.raises(Exception):
        dicraster.render_sequence(FailsOnFrame(3, bad=1.0), rig(64, 48), out,
                                  displacement="disp", progress=False)
    left = sorted(os.listdir(out))
    assert left == ["cam0.yaml", "cam0_0000.tiff", "cam1.yaml", "cam1_0000.tiff",
                    "dicraster-record.jsonl"], left
    # The same source (the record's fingerprint names its class), now good at every frame.
    files = dicraster.render_sequence(FailsOnFrame(3, bad=None), rig(64, 48), out,
                                      displacement="disp", progress=False, resume=True)
    assert files.rendered == 4 and sorted(files.kept) == ["cam0.yaml", "cam0_0000.tiff",
                                                         "cam1.yaml", "cam1_0000.tiff"]
    assert os.path.isfile(files.manifest)


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    return write_exodus(tmp_path_factory.mktemp("mesh") / "block.e", 3)


@subprocess_tests
def test_command_line_refuses_200000_square(mesh, tmp_path):
    side, _ = impossible_side()
    out = tmp_path / "out"
    r = run("render", "--input", mesh, "-d", "disp", "--speckle", "4px", "--stereo-angle", "20",
            "--standoff", "300", "--image-size", f"{side}x{side}", "--threads", "2", "--out", out)
    assert r.returncode == 1, (r.returncode, r.stderr)
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, r.stderr
    line = lines[0]
    print(line)
    assert line.startswith(f"dicraster: error: camera 'cam0' ({side} x {side} px, the largest of "
                           "2): the render needs about"), line
    needed, free = numbers(line)
    assert needed > 2 * side * side * 8 > free
    assert "bad_alloc" not in r.stderr and "Traceback" not in r.stderr
    assert "a smaller --image-size" in line
    assert not out.exists()
    # --dry-run says the same, with the figures, and exits 1.
    r = run("render", "--input", mesh, "-d", "disp", "--speckle", "4px", "--stereo-angle", "20",
            "--standoff", "300", "--image-size", f"{side}x{side}", "--threads", "2", "--dry-run",
            "--out", out)
    assert r.returncode == 1 and "available on this machine:" in r.stdout, (r.stdout, r.stderr)
    assert "the render needs about" in r.stderr and not out.exists()
