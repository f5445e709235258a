"""A stereo rig of two vtkDICCameras in pyvale's calibration format (pyvale.calib.savetxt's
two-column file), so that pyvale's stereo DIC (pyvale.calib.loadtxt, pyvale.dic.calculate_3d)
reads the same cameras as the OpenCV files (cam<i>.yaml, stereo.yaml) describe.

pyvale's convention (pyvale 2026.10.2: calib/calibdataclass.py, dic/cpp/stereoutil.cpp):

- per camera fx, fy, fs (skew, K[0, 1]), cx, cy in pixels and OpenCV's five Brown-Conrady
  coefficients k1, k2, p1, p2, k3 (pixel centres at integers, as ours and OpenCV's);
- camera 1 relative to camera 0: x_cam1 = R x_cam0 + t (the projection matrices are K0 [I | 0]
  and K1 [R | t]), so from our world-to-camera poses R = R1 R0^T, t = t1 - R t0 (OpenCV's
  stereoCalibrate R, T; groundtruth.stereo_extrinsics), t in the mesh's units (mm for pyvale);
- R as Euler angles in degrees (theta, phi, psi) with R = Rz(psi) Ry(phi) Rx(theta), SciPy's
  Rotation.from_euler("xyz", [theta, phi, psi], degrees=True);
- pyvale's results (x, y, z, u, v, w) are in camera 0's frame: X_world = R0^T (x - t0),
  d_world = R0^T d.

    python3 -m dicraster.calibration --camera cam0.yaml --camera cam1.yaml --out stereo_pyvale.csv

converts two OpenCV calibration files. The Python package does not need pyvale; the format is
written by hand (csv, name then value) and read back with pyvale's own loadtxt by
Python/Testing/test_pyvale_calibration.py when pyvale is installed.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

DISTORTION_NAMES = ("k1", "k2", "p1", "p2", "k3")


def rotation_xyz_degrees(angles):
    """R = Rz(psi) Ry(phi) Rx(theta) for angles (theta, phi, psi) in degrees (pyvale's
    rotation_from_euler; SciPy's from_euler("xyz", angles, degrees=True))."""
    th, ph, ps = (math.radians(float(a)) for a in angles)
    rx = np.array([[1, 0, 0], [0, math.cos(th), -math.sin(th)], [0, math.sin(th), math.cos(th)]])
    ry = np.array([[math.cos(ph), 0, math.sin(ph)], [0, 1, 0], [-math.sin(ph), 0, math.cos(ph)]])
    rz = np.array([[math.cos(ps), -math.sin(ps), 0], [math.sin(ps), math.cos(ps), 0], [0, 0, 1]])
    return rz @ ry @ rx


def euler_xyz_degrees(R):
    """(theta, phi, psi) in degrees with R = Rz(psi) Ry(phi) Rx(theta), phi in [-90, 90] (the
    inverse pyvale's own calibration writes, calibstereo.cpp's matrix_to_euler_xyz_degrees)."""
    R = np.asarray(R, dtype=float).reshape(3, 3)
    if abs(R[2, 0]) < 1.0 - 1e-12:
        phi = math.asin(-R[2, 0])
        theta = math.atan2(R[2, 1], R[2, 2])
        psi = math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: theta and psi are not separable; put it all into psi
        phi = math.pi / 2 if R[2, 0] <= -1.0 else -math.pi / 2
        theta = 0.0
        psi = math.atan2(-R[0, 1], R[1, 1])
    return tuple(math.degrees(a) for a in (theta, phi, psi))


def _pose(cam):
    return (np.array(cam.GetRotation(), dtype=float).reshape(3, 3),
            np.array(cam.GetTranslation(), dtype=float))


def stereo_pose(cam0, cam1):
    """(R, t): x_cam1 = R x_cam0 + t, R = R1 R0^T, t = t1 - R t0."""
    R0, t0 = _pose(cam0)
    R1, t1 = _pose(cam1)
    R = R1 @ R0.T
    return R, t1 - R @ t0


def _distortion(cam, which):
    d = [float(v) for v in cam.GetDistortionCoefficients()]
    if any(v != 0.0 for v in d[5:]):
        raise ValueError(f"camera {which}: pyvale has OpenCV's 5-coefficient model (k1, k2, p1, "
                         f"p2, k3) only; this camera has {len(d)} coefficients, {d[5:]} beyond "
                         "the fifth")
    return (d + [0.0] * 5)[:5]


def pyvale_rows(cam0, cam1):
    """The (name, value) rows of pyvale.calib.savetxt, in its order, for cameras cam0, cam1."""
    if tuple(cam0.GetImageSize()) != tuple(cam1.GetImageSize()):
        raise ValueError("pyvale's stereo DIC needs two cameras of the same image size; got "
                         f"{tuple(cam0.GetImageSize())} and {tuple(cam1.GetImageSize())}")
    rows = []
    for i, cam in enumerate((cam0, cam1)):
        fx, fy, cx, cy, skew = (float(v) for v in cam.GetIntrinsics())
        rows += [(f"cam{i}_fx_px", fx), (f"cam{i}_fy_px", fy), (f"cam{i}_fs_px", skew),
                 (f"cam{i}_cx_px", cx), (f"cam{i}_cy_px", cy)]
        rows += [(f"cam{i}_{n}", v) for n, v in zip(DISTORTION_NAMES, _distortion(cam, i))]
    R, t = stereo_pose(cam0, cam1)
    theta, phi, psi = euler_xyz_degrees(R)
    # The angles must give R back (they do unless at gimbal lock, phi = +-90 deg).
    if np.abs(rotation_xyz_degrees((theta, phi, psi)) - R).max() > 1e-9:
        raise ValueError("the stereo rotation cannot be written as pyvale's Euler angles")
    rows += [("tx_mm", float(t[0])), ("ty_mm", float(t[1])), ("tz_mm", float(t[2])),
             ("theta_deg", theta), ("phi_deg", phi), ("psi_deg", psi)]
    return rows


def write_pyvale_calibration(path, cam0, cam1, delimiter=","):
    """Writes the rig (camera 1 relative to camera 0) as pyvale.calib.savetxt does: one
    `name<delimiter>value` line per parameter, values with Python's round-trip repr. Written to a
    temporary name and renamed. Returns `path`."""
    rows = pyvale_rows(cam0, cam1)
    tmp = f"{path}.{os.getpid()}.tmp"
    try:
        with open(tmp, "w", newline="") as f:
            csv.writer(f, delimiter=delimiter).writerows((n, repr(v)) for n, v in rows)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def read_pyvale_calibration(path, delimiter=","):
    """The file's parameters as {name: float} (what pyvale.calib.loadtxt reads, without pyvale)."""
    with open(path, newline="") as f:
        return {row[0]: float(row[1]) for row in csv.reader(f, delimiter=delimiter) if row}


def main(argv=None):
    p = argparse.ArgumentParser(description="Two OpenCV calibration files (cv::FileStorage YAML) "
                                "to pyvale's stereo calibration file (camera 1 relative to 0).")
    p.add_argument("--camera", action="append", required=True, metavar="YAML",
                   help="camera 0's file, then camera 1's")
    p.add_argument("--out", required=True, help="the pyvale calibration file (.csv)")
    args = p.parse_args(argv)
    if len(args.camera) != 2:
        p.error("give exactly two --camera files (camera 0, then camera 1)")
    from .DICRasterFilters import vtkDICCamera
    cams = []
    for path in args.camera:
        cam = vtkDICCamera()
        if not cam.ReadOpenCVFile(path):
            print(f"error: {path}: {cam.GetLastError()}", file=sys.stderr)
            return 2
        cams.append(cam)
    try:
        write_pyvale_calibration(args.out, *cams)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
