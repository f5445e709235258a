"""Robust sequence output: a killed run resumes without redoing or corrupting frames,
Ctrl-C stops promptly leaving only finished files, and the manifest lists every file.

The references are independent of the code under test: an uninterrupted run's files (the
renderer is bit-identical run to run), sha256 computed here with hashlib, and the filesystem's
inode numbers and mtimes to tell a kept file from a re-rendered one."""
import json
import os
import signal
import time

import pytest

from sequence_fixtures import run, sha256, start, subprocess_tests, temporaries, write_exodus

RECORD, MANIFEST = "dicraster-record.jsonl", "manifest.json"
STEPS = 12
ARGS = ["--displacement", "disp", "--speckle", "4px", "--stereo-angle", "20",
        "--image-size", "800x600", "--sub-sampling", "2", "--threads", "1"]
IMAGES = sorted(f"cam{c}_{k:04d}.tiff" for c in (0, 1) for k in range(STEPS))


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    return write_exodus(tmp_path_factory.mktemp("mesh") / "block.e", STEPS)


@pytest.fixture(scope="module")
def reference(mesh, tmp_path_factory):
    """An uninterrupted run."""
    out = tmp_path_factory.mktemp("reference") / "out"
    r = run("render", "--input", mesh, *ARGS, "--quiet", "--out", out)
    assert r.returncode == 0, r.stderr
    return out


def recorded(out):
    """The record's file entries (its torn last line, if any, skipped)."""
    rows = []
    if os.path.isfile(out / RECORD):
        for line in open(out / RECORD).read().splitlines()[1:]:
            try:
                rows.append(json.loads(line))
            except ValueError:
                pass
    return rows


def wait_for_images(process, out, count):
    """Polls until the running render has recorded `count` images; False if it ended first."""
    while process.poll() is None:
        if sum(e.get("kind") == "image" for e in recorded(out)) >= count:
            return True
        time.sleep(0.005)
    return False


def outputs(out):
    return sorted(set(os.listdir(out)) - {RECORD, MANIFEST})


@subprocess_tests
def test_killed_run_resumes_to_the_uninterrupted_files(mesh, reference, tmp_path):
    out = tmp_path / "out"
    p = start("render", "--input", mesh, *ARGS, "--quiet", "--out", out)
    caught = wait_for_images(p, out, 3)
    p.kill()  # SIGKILL: no clean-up of any kind
    p.wait()
    if not caught:
        pytest.fail("the render finished before it could be killed: make it slower")
    assert p.returncode == -signal.SIGKILL
    finished = {e["file"]: e for e in recorded(out) if e["kind"] == "image"}
    assert 3 <= len(finished) < len(IMAGES)
    for name, entry in finished.items():  # what the record lists is complete and correct
        assert sha256(out / name) == sha256(reference / name) == entry["sha256"], name
    # A killed run's debris, planted so that each case surely occurs: a temporary of an image
    # being written, an image file the record does not list, and a listed image damaged since.
    (out / f".{IMAGES[-1]}.4242.tmp").write_bytes(b"half an image")
    unlisted = next(n for n in reversed(IMAGES) if n not in finished)
    (out / unlisted).write_bytes(b"not the image")
    damaged = sorted(finished)[0]
    with open(out / damaged, "r+b") as f:
        f.seek(200)
        f.write(b"\x00\x01\x02")
    kept = {n: os.stat(out / n) for n in finished if n != damaged}

    r = run("render", "--input", mesh, *ARGS, "--resume", "--out", out)
    assert r.returncode == 0, r.stderr
    assert f"{len(kept)} already finished, kept" in r.stderr, r.stderr
    assert outputs(out) == outputs(reference) == sorted(IMAGES + ["cam0.yaml", "cam1.yaml"])
    for name in outputs(reference):
        assert sha256(out / name) == sha256(reference / name), name
    assert temporaries(out) == []
    for name, st in kept.items():  # not rendered or written again
        now = os.stat(out / name)
        assert (now.st_ino, now.st_mtime_ns) == (st.st_ino, st.st_mtime_ns), name
    # The manifest lists every file with its size and hash.
    manifest = json.load(open(out / MANIFEST))
    listed = {e["file"]: e for e in manifest["images"] + manifest["calibration"]}
    assert sorted(listed) == outputs(out)
    for name, e in listed.items():
        assert (e["size"], e["sha256"]) == (os.path.getsize(out / name), sha256(out / name))


@subprocess_tests
def test_resume_refuses_other_settings(mesh, tmp_path):
    out = tmp_path / "out"
    r = run("render", "--input", mesh, *ARGS, "--frames", "0", "-q", "--out", out)
    assert r.returncode == 0, r.stderr
    before = {n: sha256(out / n) for n in outputs(out)}
    other = [a if a != "--sub-sampling" else a for a in ARGS]
    other[other.index("--sub-sampling") + 1] = "3"
    r = run("render", "--input", mesh, *other, "--frames", "0-1", "--resume", "-q", "--out", out)
    assert r.returncode == 1
    assert "cannot resume" in r.stderr and "filter" in r.stderr, r.stderr
    assert {n: sha256(out / n) for n in outputs(out)} == before


@subprocess_tests
def test_manifest_describes_the_run(mesh, reference):
    import dicraster

    manifest = json.load(open(reference / MANIFEST))
    software = manifest["software"]
    from vtkmodules.vtkCommonCore import vtkVersion
    assert software["vtk"] == vtkVersion.GetVTKVersionFull()
    assert software["dicraster"] not in (None, "", "unknown")
    scene = manifest["scene"]
    assert scene["run"]["mesh"] == str(mesh)
    assert scene["source"]["files"][0]["path"] == str(mesh)
    assert scene["source"]["files"][0]["size"] == os.path.getsize(mesh)
    assert scene["frames"] == list(range(STEPS)) and scene["displacement"] == "disp"
    assert scene["options"]["subsampling"] == 2 and scene["options"]["bit_depth"] == 8
    # The cameras as their calibration files (read back with vtkDICCamera) describe them.
    for entry in scene["cameras"]:
        cam = dicraster.vtkDICCamera()
        assert cam.ReadOpenCVFile(str(reference / entry["calibration"]))
        assert entry["image_size"] == [800, 600]
        assert entry["intrinsics_fx_fy_cx_cy_skew"] == pytest.approx(list(cam.GetIntrinsics()))
        assert entry["rotation"] == pytest.approx(list(cam.GetRotation()), abs=1e-12)
    images = manifest["images"]
    assert [e["file"] for e in images] == [f"cam{c}_{k:04d}.tiff" for k in range(STEPS)
                                          for c in (0, 1)]  # frame-major
    assert all(e["frame"] == int(e["file"][5:9]) for e in images)
    assert temporaries(reference) == []


@subprocess_tests
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_stops_promptly_keeping_only_finished_files(mesh, reference, tmp_path,
                                                              signum):
    out = tmp_path / "out"
    p = start("render", "--input", mesh, *ARGS, "--out", out)
    caught = wait_for_images(p, out, 2)
    sent = time.monotonic()
    p.send_signal(signum)
    try:
        _, stderr = p.communicate(timeout=60)  # a hang guard, not a timing assertion
    except Exception:
        p.kill()
        raise
    latency = time.monotonic() - sent
    if not caught:
        pytest.fail("the render finished before it could be interrupted: make it slower")
    assert p.returncode == 128 + signum, stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith(f"dicraster: interrupted by {signal.Signals(signum).name}"), stderr
    assert "images finished" in last and "resume" in last
    assert "Traceback" not in stderr and "warning" not in stderr, stderr
    assert temporaries(out) == [] and not (out / MANIFEST).exists()
    # Every image present is finished, recorded and equal to the uninterrupted run's.
    images = [n for n in os.listdir(out) if n.endswith(".tiff")]
    assert sorted(images) == sorted(e["file"] for e in recorded(out) if e["kind"] == "image")
    assert 2 <= len(images) < len(IMAGES), latency
    for name in images:
        assert sha256(out / name) == sha256(reference / name), name
    print(f"{signal.Signals(signum).name}: stopped {latency:.2f} s after the signal, "
          f"{len(images)} of {len(IMAGES)} images finished")


def test_interrupt_guard_aborts_the_render_between_tiles():
    """In process: a SIGINT arriving during a render makes the filter stop at its next tile
    (Core's progress callback), not at the end of the frame."""
    import warnings
    import dicraster
    from dicraster.progress import InterruptGuard, Interrupted
    from sequence_fixtures import hex8_block

    cam = dicraster.stereo_rig(60.0, 10.0, image_size=(1024, 1024), focal_length_mm=20.0,
                               pixel_size_mm=0.02, target=(10.0, 8.0, 0.0))[0]
    filt = dicraster.vtkDICRasterFilter()
    filt.SetInputData(hex8_block())
    filt.AddCamera(cam)
    filt.SetSubSampling(2)
    filt.SetNumberOfThreads(1)
    events = []

    def progress(obj, event):
        events.append(obj.GetProgress())
        if len(events) == 10:  # the executive's 0, then tiles: Ctrl-C during the 9th tile
            os.kill(os.getpid(), signal.SIGINT)

    from vtkmodules.vtkCommonCore import vtkObject

    saved = signal.signal(signal.SIGINT, signal.default_int_handler)
    display = vtkObject.GetGlobalWarningDisplay()
    vtkObject.GlobalWarningDisplayOff()  # the filter's cancel warning, the executive's error
    try:
        with InterruptGuard() as guard:
            guard.watch(filt)
            filt.AddObserver("ProgressEvent", progress)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                filt.Update()
            assert guard.requested == signal.SIGINT
            with pytest.raises(Interrupted, match="SIGINT"):
                guard.check()
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:  # pvbatch's own (C) handler cannot be put back from Python: the default then
        vtkObject.SetGlobalWarningDisplay(display)
        signal.signal(signal.SIGINT, saved if saved is not None else signal.SIG_DFL)
    # 1024 x 1024 px at S = 2 is 1024 tiles of 32 x 32 px, one progress event each (then the
    # executive's final 1.0); the render stopped within a tile or two of the signal.
    tiles = [p for p in events[1:] if p < 1.0]
    assert 9 <= len(tiles) <= 12 and max(tiles) < 12 / 1024, events
    assert filt.GetOutputDataObject(0).GetNumberOfBlocks() == 0  # no image, not a partial one


def test_truth_images_match_the_analytic_displacement(tmp_path):
    """render_sequence(truth=True): per camera and frame <image>_u.tiff and _v.tiff hold
    project(x) - project(X) of the material point seen (pixels), against rays cast here onto
    the block's top face z = 0, which deforms in its plane: X + U(X) with U = t (0.5 + 0.01 X,
    0.2, 0), inverted in closed form. Sampled where the renderer takes the truth: sub-sample
    floor(S/2) of each axis, (u + 1/4, v + 1/4) at S = 2."""
    import numpy as np
    import dicraster
    from sequence_fixtures import DeformingBlock
    Image = pytest.importorskip("PIL.Image")

    cams = dicraster.stereo_rig(300.0, 20.0, image_size=(160, 120), focal_length_mm=50.0,
                                pixel_size_mm=0.03, target=(10.0, 8.0, 0.0))  # 5.6 px/mm
    files = dicraster.render_sequence(DeformingBlock(3), cams, tmp_path, displacement="disp",
                                      truth=True, progress=False, subsampling=2)
    names = [os.path.basename(f) for f in files]
    assert names == ["cam0.yaml", "cam1.yaml"] + [
        f"cam{c}_{k:04d}{part}" for k in range(3) for c in (0, 1)
        for part in (".tiff", "_u.tiff", "_v.tiff")]
    v, u = np.mgrid[0:120, 0:160].astype(float)
    for c, cam in enumerate(cams):
        fx, fy, cx, cy, skew = cam.GetIntrinsics()
        K = np.array([[fx, skew, cx], [0, fy, cy], [0, 0, 1]])
        R = np.array(cam.GetRotation()).reshape(3, 3)
        T = np.array(cam.GetTranslation())
        centre = -R.T @ T
        rays = np.stack([u + 0.25, v + 0.25, np.ones_like(u)], axis=-1) @ np.linalg.inv(K).T
        rays = rays @ R  # world directions: R^T d
        x = centre + (-centre[2] / rays[..., 2])[..., None] * rays  # on z = 0

        def project(p):
            q = p @ R.T + T
            return (q @ K.T)[..., :2] / q[..., 2:]

        for k in range(3):
            X = np.stack([(x[..., 0] - 0.5 * k) / (1 + 0.01 * k), x[..., 1] - 0.2 * k,
                          x[..., 2]], axis=-1)
            expected = project(x) - project(X)
            truth = [np.array(Image.open(tmp_path / f"cam{c}_{k:04d}_{a}.tiff"))
                     for a in "uv"]
            assert all(t.dtype == np.float32 and t.shape == (120, 160) for t in truth)
            inside = (X[..., 0] > 1) & (X[..., 0] < 19) & (X[..., 1] > 1) & (X[..., 1] < 15)
            assert inside.sum() > 1000
            for axis in (0, 1):
                err = np.abs(truth[axis][inside] - expected[..., axis][inside])
                assert err.max() < 1e-5, (c, k, axis, err.max())  # float32 rounding: 2e-7
            # Off the block by more than its side faces can cover (4 mm at 10 degrees).
            far = (X[..., 0] < -3) | (X[..., 0] > 23) | (X[..., 1] < -3) | (X[..., 1] > 19)
            assert far.any() and np.isnan(truth[0][far]).all() and np.isnan(truth[1][far]).all()
        assert np.abs(expected).max() > 5  # it does move
    manifest = json.load(open(tmp_path / MANIFEST))
    assert sorted(e["file"] for e in manifest["truth"]) == sorted(
        n for n in names if n.endswith(("_u.tiff", "_v.tiff")))
    assert all(e["sha256"] == sha256(tmp_path / e["file"]) for e in manifest["truth"])


def test_resume_api_rewrites_only_what_is_missing(tmp_path):
    """resume=True in Python, with truth files: a deleted truth plane is rendered again, the
    rest is kept (the RenderedFiles' kept list and unchanged inodes say so)."""
    import dicraster
    from sequence_fixtures import DeformingBlock

    cams = dicraster.stereo_rig(300.0, 20.0, image_size=(96, 72), focal_length_mm=50.0,
                                pixel_size_mm=0.15, target=(10.0, 8.0, 0.0))
    args = dict(displacement="disp", truth=True, progress=False)
    first = dicraster.render_sequence(DeformingBlock(2), cams, tmp_path, **args)
    digests = {os.path.basename(f): sha256(f) for f in first}
    os.remove(tmp_path / "cam1_0001_v.tiff")
    inodes = {n: os.stat(tmp_path / n).st_ino for n in digests if n != "cam1_0001_v.tiff"}
    again = dicraster.render_sequence(DeformingBlock(2), cams, tmp_path, resume=True, **args)
    assert again == first and again.rendered == 1
    assert sorted(again.kept) == sorted(inodes)
    assert {os.path.basename(f): sha256(f) for f in again} == digests
    assert all(os.stat(tmp_path / n).st_ino == i for n, i in inodes.items())
