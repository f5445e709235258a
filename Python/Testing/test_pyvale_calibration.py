"""dicraster.calibration: the stereo rig in pyvale's calibration format (pyvale.calib.savetxt's
two-column file), checked against the cameras themselves, and read back with pyvale's own
loader (pyvale.calib.loadtxt) and re-saved with its own savetxt.

pyvale is not a dependency of the package or of this suite (it needs NumPy 2 and PyPI's vtk,
which must not meet ParaView's vtkmodules): `make validate` installs it into
build/validate-venv. The pyvale tests run its interpreter in a subprocess when that venv exists
(DICRASTER_VALIDATE_VENV overrides where), and are skipped with the reason otherwise.
"""
import json
import math
import os
import subprocess

import numpy as np
import pytest

import dicraster
from dicraster import calibration, groundtruth

DISTORTION = [-0.08, 0.03, 4e-4, -2e-4, 0.01]


def rig(distortion=DISTORTION, skew=0.0):
    cam0, cam1 = dicraster.stereo_rig(500.0, 20.0, image_size=(1232, 1028),
                                      pixel_size_mm=0.0069, distortion=distortion)
    if skew:
        for cam in (cam0, cam1):
            fx, fy, cx, cy, _ = cam.GetIntrinsics()
            cam.SetIntrinsics(fx, fy, cx, cy, skew)
    return cam0, cam1


def pose(cam):
    return np.array(cam.GetRotation()).reshape(3, 3), np.array(cam.GetTranslation())


def check_values(values, cam0, cam1, rotation):
    """`values` ({name: value}, a parsed file) and `rotation` (the 3 x 3 matrix the file's
    angles give) describe cam0 and cam1."""
    for i, cam in enumerate((cam0, cam1)):
        fx, fy, cx, cy, skew = cam.GetIntrinsics()
        assert values[f"cam{i}_fx_px"] == fx and values[f"cam{i}_fy_px"] == fy
        assert values[f"cam{i}_cx_px"] == cx and values[f"cam{i}_cy_px"] == cy
        assert values[f"cam{i}_fs_px"] == skew
        d = list(cam.GetDistortionCoefficients()) + [0.0] * 5
        assert [values[f"cam{i}_{n}"] for n in ("k1", "k2", "p1", "p2", "k3")] == d[:5]
    R0, t0 = pose(cam0)
    R1, t1 = pose(cam1)
    t = np.array([values["tx_mm"], values["ty_mm"], values["tz_mm"]])
    assert np.abs(rotation - R1 @ R0.T).max() < 1e-12
    # x_cam1 = R x_cam0 + t for world points, and OpenCV's stereo (R, T) is the same.
    for X in np.random.default_rng(7).uniform(-40.0, 40.0, (6, 3)):
        assert np.allclose(rotation @ (R0 @ X + t0) + t, R1 @ X + t1, atol=1e-9)
    R_cv, T_cv = groundtruth.stereo_extrinsics(cam0, cam1)
    assert np.abs(R_cv - rotation).max() < 1e-12 and np.abs(T_cv - t).max() < 1e-9
    # The baseline and the stereo angle of the rig: |t| = 2 standoff sin(angle / 2).
    assert np.linalg.norm(t) == pytest.approx(1000.0 * math.sin(math.radians(10.0)), rel=1e-12)
    angle = math.degrees(math.acos((np.trace(rotation) - 1.0) / 2.0))
    assert angle == pytest.approx(20.0, abs=1e-9)


def test_file_describes_the_cameras(tmp_path):
    cam0, cam1 = rig(skew=0.5)
    path = calibration.write_pyvale_calibration(str(tmp_path / "stereo_pyvale.csv"), cam0, cam1)
    values = calibration.read_pyvale_calibration(path)
    assert len(values) == 26
    angles = (values["theta_deg"], values["phi_deg"], values["psi_deg"])
    check_values(values, cam0, cam1, calibration.rotation_xyz_degrees(angles))
    # The demo's rig turns about the image's up axis only: theta = psi = 0, phi = the angle.
    assert angles == pytest.approx((0.0, 20.0, 0.0), abs=1e-12)
    assert not [n for n in os.listdir(tmp_path) if n.endswith(".tmp")]


def test_euler_angles_round_trip():
    rng = np.random.default_rng(11)
    for angles in rng.uniform([-179, -89, -179], [179, 89, 179], (50, 3)):
        R = calibration.rotation_xyz_degrees(angles)
        assert np.abs(R @ R.T - np.eye(3)).max() < 1e-14 and np.linalg.det(R) > 0
        assert calibration.euler_xyz_degrees(R) == pytest.approx(tuple(angles), abs=1e-9)


def test_unsupported_cameras_are_refused():
    cam0, cam1 = rig(distortion=None)
    cam1.SetDistortionCoefficients([0.1, 0.0, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0], 8)
    with pytest.raises(ValueError, match="5-coefficient"):
        calibration.pyvale_rows(cam0, cam1)
    # A rational model whose extra coefficients are zero is the 5-coefficient model.
    cam1.SetDistortionCoefficients([0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 8)
    assert dict(calibration.pyvale_rows(cam0, cam1))["cam1_k1"] == 0.1
    _, small = dicraster.stereo_rig(500.0, 20.0, image_size=(616, 514), pixel_size_mm=0.0138)
    with pytest.raises(ValueError, match="same image size"):
        calibration.pyvale_rows(cam0, small)


def test_command_line_converts_opencv_files(tmp_path):
    cam0, cam1 = rig()
    paths = []
    for i, cam in enumerate((cam0, cam1)):
        paths.append(str(tmp_path / f"cam{i}.yaml"))
        assert cam.WriteOpenCVFile(paths[-1]), cam.GetLastError()
    out = tmp_path / "from_yaml.csv"
    assert calibration.main(["--camera", paths[0], "--camera", paths[1], "--out", str(out)]) == 0
    direct = calibration.read_pyvale_calibration(
        calibration.write_pyvale_calibration(str(tmp_path / "direct.csv"), cam0, cam1))
    read = calibration.read_pyvale_calibration(str(out))
    assert read.keys() == direct.keys()
    for k in read:
        assert read[k] == pytest.approx(direct[k], rel=1e-12, abs=1e-12), k
    with pytest.raises(SystemExit):  # one camera only: argparse's usage error
        calibration.main(["--camera", paths[0], "--out", str(out)])
    assert calibration.main(["--camera", paths[0], "--camera", str(tmp_path / "none.yaml"),
                             "--out", str(out)]) == 2


def validate_venv_python():
    venv = os.environ.get("DICRASTER_VALIDATE_VENV") or os.path.join(
        os.environ.get("DICRASTER_BUILD_DIR", ""), "validate-venv")
    python = os.path.join(venv, "bin", "python")
    if not os.access(python, os.X_OK):
        pytest.skip(f"pyvale is not installed: no {python} (`make validate` creates the venv "
                    "with pyvale; set DICRASTER_VALIDATE_VENV for another one)")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    return python, env


# Runs in the venv, once for every (file, resaved file) pair of its arguments (importing pyvale
# takes seconds): pyvale's own loader, its own savetxt of what it loaded, SciPy's Euler
# convention for the angles (pyvale's documented one).
PYVALE_READER = r"""
import json, sys
try:
    import pyvale
    from pyvale import calib
except ImportError as e:
    print("NO-PYVALE", e)
    sys.exit(3)
import numpy as np
from scipy.spatial.transform import Rotation
for path, resaved in zip(sys.argv[1::2], sys.argv[2::2]):
    c = calib.loadtxt(path)
    calib.savetxt(c, resaved)
    out = {"version": pyvale.__version__,
           "translation": np.asarray(c.translation, dtype=float).tolist(),
           "rotation_deg": np.asarray(c.rotation, dtype=float).tolist(),
           "R_scipy": Rotation.from_euler("xyz", c.rotation, degrees=True).as_matrix().tolist()}
    for name in ("cam0", "cam1"):
        cam = getattr(c, name)
        out[name] = {"K": cam.camera_matrix.tolist(),
                     "distortion": np.asarray(cam.distortion, dtype=float).tolist()}
    print(json.dumps(out))
"""


def test_pyvale_reads_the_file(tmp_path):
    python, env = validate_venv_python()
    cases = []
    for k, distortion in enumerate((None, DISTORTION)):
        cam0, cam1 = rig(distortion=distortion, skew=0.25)
        ours = str(tmp_path / f"stereo_pyvale_{k}.csv")
        calibration.write_pyvale_calibration(ours, cam0, cam1)
        cases.append((cam0, cam1, ours, str(tmp_path / f"resaved_{k}.csv")))
    done = subprocess.run([python, "-c", PYVALE_READER] + [p for c in cases for p in c[2:]],
                          env=env, capture_output=True, text=True)
    if done.returncode == 3 and done.stdout.startswith("NO-PYVALE"):
        pytest.skip(f"{python} has no pyvale: {done.stdout.strip()}")
    assert done.returncode == 0, done.stderr[-2000:]
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("{")]
    assert len(lines) == len(cases)
    for (cam0, cam1, ours, resaved), line in zip(cases, lines):
        got = json.loads(line)
        for i, cam in enumerate((cam0, cam1)):
            fx, fy, cx, cy, skew = cam.GetIntrinsics()
            assert got[f"cam{i}"]["K"] == [[fx, skew, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]]
            d = (list(cam.GetDistortionCoefficients()) + [0.0] * 5)[:5]
            assert got[f"cam{i}"]["distortion"] == d
        values = calibration.read_pyvale_calibration(ours)
        assert got["translation"] == [values["tx_mm"], values["ty_mm"], values["tz_mm"]]
        # SciPy's "xyz" Euler matrix of pyvale's angles is our R1 R0^T.
        check_values(values, cam0, cam1, np.array(got["R_scipy"]))
        # pyvale's own savetxt of what its loader read is our file, byte for byte.
        with open(ours, "rb") as a, open(resaved, "rb") as b:
            assert a.read() == b.read()
