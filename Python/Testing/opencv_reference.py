"""OpenCV's camera model written out in NumPy, independent of DICRaster's Core, for the camera-rig
tests (Python/Testing/test_camera_rig.py, Plugin/Testing/test_rig_plugin.py): the forward model of
cv::projectPoints (rational radial and tangential distortion, the camera matrix with skew) and its
inverse by Newton's method on that forward model.
"""
import numpy as np


def distort(xy, k):
    """Ideal normalised (n x 2) -> distorted normalised, OpenCV's coefficients k (0-8 used)."""
    k = list(k) + [0.0] * (8 - len(k))
    k1, k2, p1, p2, k3, k4, k5, k6 = k[:8]
    x, y = xy[:, 0], xy[:, 1]
    r2 = x * x + y * y
    radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))
    return np.stack([x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                     y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y], axis=1)


def project(K, k, x_cam):
    """Camera coordinates (n x 3) -> pixels (n x 2); K = (fx, fy, cx, cy, skew)."""
    fx, fy, cx, cy, skew = K
    d = distort(x_cam[:, :2] / x_cam[:, 2:3], k)
    return np.stack([fx * d[:, 0] + skew * d[:, 1] + cx, fy * d[:, 1] + cy], axis=1)


def undistort(K, k, pixels):
    """Pixels (n x 2) -> ideal normalised coordinates: the distorted x_d from the camera matrix,
    then Newton's method on distort(x) = x_d (central-difference Jacobian), started at x_d."""
    fx, fy, cx, cy, skew = K
    pixels = np.asarray(pixels, dtype=float)
    yd = (pixels[:, 1] - cy) / fy
    target = np.stack([(pixels[:, 0] - cx - skew * yd) / fx, yd], axis=1)
    x = target.copy()
    h = 1e-7
    for _ in range(50):
        f = distort(x, k) - target
        jx = (distort(x + [h, 0], k) - distort(x - [h, 0], k)) / (2 * h)
        jy = (distort(x + [0, h], k) - distort(x - [0, h], k)) / (2 * h)
        for i in range(len(x)):
            x[i] -= np.linalg.solve(np.stack([jx[i], jy[i]], axis=1), f[i])
    assert np.abs(distort(x, k) - target).max() < 1e-14, "Newton did not converge"
    return x


def sensor_corners(w, h):
    """The outer corners of a w x h sensor (pixel centres are integers): top left, top right,
    bottom right, bottom left."""
    return np.array([[-0.5, -0.5], [w - 0.5, -0.5], [w - 0.5, h - 0.5], [-0.5, h - 0.5]])
