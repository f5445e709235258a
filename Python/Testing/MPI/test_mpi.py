"""Distributed rendering: a render over MPI ranks writes the files of a run in one
process bit for bit (sha256 computed here), with the same manifest; a run with a rank killed
(SIGKILL; mpirun then ends the job) resumes, on another number of ranks or in one process, to
the same files and no debris; the sweep driver's manifest maps each file to its parameters.

The reference is always a run in one process of the same script without mpirun (the code path
that existed before distribution), never the distributed run's own output. Registered as ctest
tests of their own (Python/CMakeLists.txt, dicraster-mpi-*), not in the whole-directory pytest
runs: each starts several interpreters under mpirun."""
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from dicraster import distribute  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("mpirun") is None,
                                reason="mpirun (Open MPI) is not installed")
SCRIPT = os.path.join(HERE, "mpi_render.py")
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
RECORDS = ("dicraster-record.jsonl", "manifest.json")


def render(out, ranks=None, *args, interpreter=(PYTHON,), timeout=120):
    command = [*interpreter, SCRIPT, str(out), *map(str, args)]
    env = dict(os.environ)
    if ranks is not None:
        command, env = distribute.local_mpirun(ranks, command)
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)


def hashes(out):
    """sha256 of every file but the record and manifest, by name."""
    return {f: hashlib.sha256(open(os.path.join(out, f), "rb").read()).hexdigest()
            for f in sorted(os.listdir(out)) if f not in RECORDS}


def manifest_content(out):
    m = json.load(open(os.path.join(out, "manifest.json")))
    del m["created"]
    return m


def debris(out):
    return sorted(f for f in os.listdir(out) if f.startswith(".") or f.endswith(".tmp")
                  or ".rank" in f)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "out"
    r = render(out, None, "--frames", 4)
    assert r.returncode == 0, r.stderr
    files = hashes(out)
    assert len(files) == 2 + 4 * 2 * 3  # calibrations; image, u, v per frame and camera
    return out


@pytest.mark.parametrize("ranks", [2, 3])
def test_distributed_render_is_bit_identical(reference, tmp_path, ranks):
    out = tmp_path / "out"
    r = render(out, ranks, "--frames", 4, "--stats", tmp_path / "stats.json")
    assert r.returncode == 0, r.stderr
    assert hashes(out) == hashes(reference)
    assert manifest_content(out) == manifest_content(reference)
    assert debris(out) == []
    stats = json.load(open(tmp_path / "stats.json"))
    assert stats["ranks"] == ranks
    assert sum(s["jobs"] for s in stats["per_rank"]) == 4 * 2


def test_pvbatch_symmetric_is_bit_identical(reference, tmp_path):
    pvbatch = shutil.which("pvbatch")
    if pvbatch is None:
        pytest.skip("pvbatch is not installed")
    out = tmp_path / "out"
    r = render(out, 2, "--frames", 4, interpreter=(pvbatch, "--symmetric"))
    assert r.returncode == 0, r.stderr
    assert hashes(out) == hashes(reference)


def test_pvbatch_without_symmetric_is_refused(tmp_path):
    """Without --symmetric only rank 0 would run the script: a clear error, not a hang."""
    pvbatch = shutil.which("pvbatch")
    if pvbatch is None:
        pytest.skip("pvbatch is not installed")
    r = render(tmp_path / "out", 2, interpreter=(pvbatch,), timeout=60)
    assert r.returncode != 0
    assert "--symmetric" in r.stderr


def _children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(p) for p in f.read().split()]
    except OSError:
        return []


def _rank_pid(mpirun_pid, rank):
    """The pid of MPI rank `rank` among mpirun's children (OMPI_COMM_WORLD_RANK)."""
    for child in _children(mpirun_pid):
        try:
            env = open(f"/proc/{child}/environ", "rb").read().split(b"\0")
        except OSError:
            continue
        if f"OMPI_COMM_WORLD_RANK={rank}".encode() in env:
            return child
    return None


def _recorded(out):
    count = 0
    for name in os.listdir(out) if os.path.isdir(out) else []:
        if name.startswith("dicraster-record"):
            count += max(0, len(open(os.path.join(out, name)).read().splitlines()) - 1)
    return count


FRAMES = 12


@pytest.fixture(scope="module")
def long_reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial-long") / "out"
    r = render(out, None, "--frames", FRAMES, "--size", "160x120")
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.parametrize("ranks, resumed_on", [(3, 2), (2, None)])
def test_killed_rank_resumes_to_the_same_files(long_reference, tmp_path, ranks, resumed_on):
    """SIGKILL of rank 1 once some files are recorded; mpirun ends the job; a resume on
    `resumed_on` ranks (None: one process, no mpirun) finishes it."""
    out = tmp_path / "out"
    command, env = distribute.local_mpirun(ranks, [PYTHON, SCRIPT, str(out), "--frames",
                                                   str(FRAMES), "--size", "160x120"])
    p = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while p.poll() is None and _recorded(out) < 3 * ranks and time.monotonic() < deadline:
            time.sleep(0.01)
        victim = _rank_pid(p.pid, 1)
        if p.poll() is not None or victim is None:
            pytest.fail("the run ended before a rank could be killed: make it longer")
        os.kill(victim, signal.SIGKILL)
        p.wait(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode != 0
    assert not os.path.exists(out / "manifest.json")
    finished = set(os.listdir(out))
    assert len(finished & set(hashes(long_reference))) < len(hashes(long_reference)), \
        "the killed run wrote every file"

    r = render(out, resumed_on, "--frames", FRAMES, "--size", "160x120", "--resume")
    assert r.returncode == 0, r.stderr
    assert hashes(out) == hashes(long_reference)
    assert manifest_content(out) == manifest_content(long_reference)
    assert debris(out) == []
    # The killed run's finished files were kept, not rendered again.
    rendered = sum(int(line.split()[2]) for line in r.stdout.splitlines()
                   if line.startswith("rank "))
    assert rendered < FRAMES * 2
