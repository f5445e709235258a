"""Runs pyvale's 2-D DIC on one rendered case. Runs in the validation venv (pyvale pulls in
NumPy 2 and PyPI's vtk, which must not meet ParaView's vtkmodules in one interpreter), so it
talks to validate.py through .npz files only:

    python dic_pyvale.py CASE.npz [CASE.npz ...]

writes CASE.dic.npz beside each (one interpreter for all cases: importing pyvale takes seconds).
CASE.npz holds ref (h x w, uint8/uint16), deformed (N x h x w), roi (h x w bool), seed (x, y)
and settings (a JSON string: calculate_2d keyword arguments). CASE.dic.npz gets ss_x, ss_y (n,
pixel column and row of each subset centre in the reference image) and u, v, cost, converged
(N x n; NaN where pyvale returned no point), plus seconds (DIC wall time) and pyvale_version.
"""
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def main(case_path, result_path):
    import pyvale
    from pyvale import dic

    case = np.load(case_path)
    settings = json.loads(str(case["settings"]))
    deformed = case["deformed"]
    with tempfile.TemporaryDirectory(prefix="dicraster-pyvale-") as out:
        t0 = time.perf_counter()
        dic.calculate_2d(reference=case["ref"], deformed=deformed, roi_mask=case["roi"],
                         seed=[int(v) for v in case["seed"]], output_basepath=out,
                         output_prefix="dic_", output_delimiter=",", print_level=0,
                         **settings)
        seconds = time.perf_counter() - t0
        files = sorted(Path(out).glob("dic_*.csv"))
        if len(files) != len(deformed):
            raise RuntimeError(f"pyvale wrote {len(files)} result files for {len(deformed)} "
                               "deformed images")
        res = dic.import_2d(data=files, delimiter=",", binary=False, layout="column",
                            print_level=0)
    ss_x = np.asarray(res.ss_x).ravel().astype(float)
    ss_y = np.asarray(res.ss_y).ravel().astype(float)
    shape = (len(deformed), len(ss_x))
    np.savez(result_path, ss_x=ss_x, ss_y=ss_y,
             u=np.asarray(res.u_px, dtype=float).reshape(shape),
             v=np.asarray(res.v_px, dtype=float).reshape(shape),
             cost=np.asarray(res.cost, dtype=float).reshape(shape),
             converged=np.asarray(res.converged).reshape(shape).astype(bool),
             seconds=seconds, pyvale_version=pyvale.__version__)
    return 0


def result_path(case_path):
    return str(case_path)[:-len(".npz")] + ".dic.npz"


if __name__ == "__main__":
    if len(sys.argv) < 2 or not all(a.endswith(".npz") for a in sys.argv[1:]):
        sys.exit("usage: dic_pyvale.py CASE.npz [CASE.npz ...]")
    for path in sys.argv[1:]:
        main(path, result_path(path))
    sys.exit(0)
