"""Data-parallel input: each MPI rank holds a consecutive run of the surface's cells,
as ParaView's readers split a mesh; dicraster.distribute.gathered_series assembles the whole
surface on every rank, and the distributed render's files equal (sha256 here) those of one
process rendering the whole surface, never split."""
import os
import shutil
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from test_mpi import hashes, render  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which("mpirun") is None,
                                reason="mpirun (Open MPI) is not installed")


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "out"
    r = render(out, None, "--frames", 3, "--surface")
    assert r.returncode == 0, r.stderr
    return out


@pytest.mark.parametrize("ranks", [2, 3])
def test_gathered_pieces_render_as_the_whole_surface(whole, tmp_path, ranks):
    out = tmp_path / "out"
    r = render(out, ranks, "--frames", 3, "--surface", "--pieces")
    assert r.returncode == 0, r.stderr
    assert hashes(out) == hashes(whole)
