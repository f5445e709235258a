"""A stereo pair of vtkDICCameras from standoff, stereo angle and baseline."""
import math

import numpy as np

from .DICRasterFilters import vtkDICCamera


def _unit(v, what):
    v = np.asarray(v, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{what} must be 3 finite numbers, got {v.tolist()}")
    n = np.linalg.norm(v)
    if n == 0.0:
        raise ValueError(f"{what} must not be the zero vector")
    return v / n


def stereo_angle_from_baseline(standoff, baseline):
    """The stereo angle (degrees) of two cameras `baseline` apart, both `standoff` from the target:
    baseline = 2 standoff sin(angle / 2)."""
    if not 0.0 < baseline < 2.0 * standoff:
        raise ValueError(f"baseline {baseline} must be in (0, 2 x standoff = {2.0 * standoff})")
    return math.degrees(2.0 * math.asin(baseline / (2.0 * standoff)))


def stereo_rig(standoff, stereo_angle_deg, baseline=None, target=(0.0, 0.0, 0.0),
               image_size=(2464, 2056), focal_length_mm=50.0, pixel_size_mm=0.00345,
               up=(0.0, 1.0, 0.0), view_direction=(0.0, 0.0, -1.0), symmetric=True,
               distortion=None):
    """Two cameras, "cam0" (left) and "cam1" (right), looking at `target`.

    Geometry. Both camera centres are `standoff` (world units, e.g. mm) from `target` and both
    optical axes pass through it, so the target projects to each camera's principal point. The
    optical axes make the stereo angle with each other; they are rotated about `up` (made
    orthogonal to `view_direction`), so the cameras sit side by side along the rig's "right" axis
    right = view_direction x up:

    - symmetric=True: the axes are at -angle/2 and +angle/2 from `view_direction`, camera 0 on the
      left (centre target - standoff * d0 with d0 = cos(a/2) view + sin(a/2) right), camera 1 on the
      right, mirror images of each other;
    - symmetric=False: camera 0 looks along `view_direction` (centre target - standoff * view),
      camera 1 is rotated by the whole angle to its right.

    Either way the baseline (distance between the centres) is 2 standoff sin(angle / 2). Give the
    angle, or stereo_angle_deg=None and the baseline; if both are given they must agree.

    Intrinsics: square pixels, fx = fy = focal_length_mm / pixel_size_mm, principal point at the
    sensor centre ((w - 1) / 2, (h - 1) / 2), no skew; `distortion` is OpenCV's distCoeffs
    (k1, k2, p1, p2[, k3 ...]) for both cameras, None for none. Image "up" (-y) is as close to `up`
    as possible.
    """
    standoff = float(standoff)
    if not (math.isfinite(standoff) and standoff > 0.0):
        raise ValueError(f"standoff must be positive, got {standoff}")
    if stereo_angle_deg is None:
        if baseline is None:
            raise ValueError("give the stereo angle or the baseline")
        angle = stereo_angle_from_baseline(standoff, float(baseline))
    else:
        angle = float(stereo_angle_deg)
        if not 0.0 < angle < 180.0:
            raise ValueError(f"stereo angle must be in (0, 180) degrees, got {angle}")
        if baseline is not None:
            implied = 2.0 * standoff * math.sin(math.radians(angle) / 2.0)
            if not math.isclose(float(baseline), implied, rel_tol=1e-6):
                raise ValueError(f"baseline {baseline} disagrees with standoff {standoff} and "
                                 f"stereo angle {angle} deg (which give {implied})")
    w, h = (int(v) for v in image_size)
    if w <= 0 or h <= 0:
        raise ValueError(f"image size must be positive, got {w} x {h}")
    if not (focal_length_mm > 0.0 and pixel_size_mm > 0.0):
        raise ValueError("focal length and pixel size must be positive")
    view = _unit(view_direction, "view_direction")
    up_vec = _unit(up, "up")
    up_o = up_vec - np.dot(up_vec, view) * view
    if np.linalg.norm(up_o) < 1e-9:
        raise ValueError("up must not be parallel to view_direction")
    up_o /= np.linalg.norm(up_o)
    right = np.cross(view, up_o)
    target = np.asarray(target, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ValueError(f"target must be 3 finite numbers, got {target.tolist()}")

    a = math.radians(angle)
    if symmetric:
        axes = [math.cos(a / 2) * view + math.sin(a / 2) * right,
                math.cos(a / 2) * view - math.sin(a / 2) * right]
    else:
        axes = [view, math.cos(a) * view - math.sin(a) * right]

    f = focal_length_mm / pixel_size_mm
    cameras = []
    for i, axis in enumerate(axes):
        cam = vtkDICCamera()
        cam.SetImageSize(w, h)
        cam.SetIntrinsics(f, f, (w - 1) / 2.0, (h - 1) / 2.0, 0.0)
        if distortion is not None:
            coefficients = [float(k) for k in distortion]
            if hasattr(cam, "SetDistortionCoefficients"):
                cam.SetDistortionCoefficients(coefficients, len(coefficients))
            elif len(coefficients) in (4, 5):
                cam.SetDistortion(*coefficients)
            else:
                raise ValueError(f"distortion needs 4 or 5 coefficients, got {len(coefficients)}")
        eye = target - standoff * axis
        if not cam.LookAt(eye.tolist(), target.tolist(), up_o.tolist()):
            raise ValueError(f"camera {i}: {cam.GetLastError()}")
        if hasattr(cam, "SetName"):
            cam.SetName(f"cam{i}")
        if not cam.IsValid():
            raise ValueError(f"camera {i}: {cam.GetLastError()}")
        cameras.append(cam)
    return cameras[0], cameras[1]
