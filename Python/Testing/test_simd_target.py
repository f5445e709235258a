"""DICRASTER_SIMD_TARGET restricts Core's SIMD dispatch for programs that cannot call
restrictSimdTarget (the product path measured on AVX2 on an AVX-512 machine). Read once
per process, so each case runs in a child interpreter: an unknown target is a clear filter error,
and the restricted render is the same image as the unrestricted one (the AVX2 and AVX-512 kernels
give the same bits; the SSE4 ones, without fused multiply-adds, agree to rounding).
"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

CHILD = r"""
import json, sys
import numpy as np
import vtkmodules.vtkCommonDataModel as dm
sys.path.insert(0, sys.argv[1])
from filter_reference import Messages, array, make_filter, ugrid
# A flat quad8 with midside nodes at 45 % of its edges (Newton runs) and a linear nodal field.
c = [(-2, -1.5, 0), (2, -1.5, 0), (2, 1.5, 0), (-2, 1.5, 0)]
mid = [tuple(0.55 * a + 0.45 * b for a, b in zip(c[i], c[(i + 1) % 4])) for i in range(4)]
pts = c + mid
g = ugrid(pts, [(dm.VTK_QUADRATIC_QUAD, list(range(8)))],
          [("field", [100 + 3 * x + 2 * y for x, y, _ in pts])])
f = make_filter(g, NodalArrayName="field", CullBackFaces=False, NumberOfThreads=1)
m = Messages(f)
f.Update()
out = f.GetOutput()
if out.GetNumberOfBlocks() == 0:
    print(json.dumps({"errors": m.errors}))
else:
    print(json.dumps({"image": array(out.GetBlock(0)).tolist(), "errors": m.errors}))
"""


def render(target):
    env = dict(os.environ)
    env.pop("DICRASTER_SIMD_TARGET", None)
    if target is not None:
        env["DICRASTER_SIMD_TARGET"] = target
    here = os.path.dirname(os.path.abspath(__file__))
    # Under pvbatch sys.executable names a vtkpython that Debian does not install: the child is a
    # plain interpreter that sees ParaView's vtkmodules.
    python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    r = subprocess.run([python, "-c", CHILD, here], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_unknown_target_is_a_clear_error():
    result = render("avx9")
    assert "image" not in result
    text = " | ".join(result["errors"])
    assert "unknown SIMD target 'avx9'" in text and "avx2" in text, text


def cpu_flags():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


@pytest.mark.parametrize("target", ["avx2", "sse4"])
def test_restricted_target_renders_the_same_image(target):
    if {"avx2": "avx2", "sse4": "sse4_2"}[target] not in cpu_flags():
        pytest.skip(f"this CPU has no {target}")
    full = render(None)
    restricted = render(target)
    assert not full["errors"] and not restricted["errors"], (full["errors"], restricted["errors"])
    a, b = np.array(full["image"]), np.array(restricted["image"])
    covered = a != 0.0
    assert covered.sum() > 500
    if target == "avx2":
        assert np.array_equal(a, b)  # AVX-512 and AVX2: the same bits (or both AVX2 here)
    else:
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=0)  # SSE4 has no fused multiply-add
