// The calibrated camera of sec. 2.2: OpenCV extrinsics, pinhole intrinsics with skew, and
// OpenCV's lens distortion: Brown–Conrady, rational, thin prism, tilted sensor (distortion.hpp).
//
// Conventions (identical to OpenCV, so a real calibration is usable unchanged):
//   x_cam = R * x_world + t, camera x right, y down, z forward (along the view ray);
//   x_n = X_cam / Z_cam, y_n = Y_cam / Z_cam (eq. 6: clip space is camera space, W_c = Z_cam);
//   pixel u = fx * x_d + skew * y_d + cx, v = fy * y_d + cy (eq. 11);
//   the centre of pixel column u is at x = u (row v at y = v): cv::projectPoints' (u, v) lands in
//   the pixel whose centre is nearest; sub-sample k of S per axis sits at u - 1/2 + (2k+1)/(2S).
#pragma once

#include <dicraster/distortion.hpp>
#include <dicraster/math.hpp>

#include <optional>

namespace dicraster {

struct Intrinsics {
    double fx = 0.0, fy = 0.0;  // focal lengths in pixels
    double cx = 0.0, cy = 0.0;  // principal point in pixels
    double skew = 0.0;          // pixels, OpenCV's camera_matrix(0, 1)
};

struct Pose {
    Mat3 R = Mat3::Identity();  // world -> camera rotation
    Vec3 t = Vec3::Zero();      // world -> camera translation
};

// Result of the inverse camera chain (eq. 15–18) for one sensor point.
struct InverseResult {
    Vec2 normalised = Vec2::Zero();  // ideal pinhole coordinate x_n
    bool valid = false;              // false: Newton did not converge or the model folds here
};

class Camera {
public:
    // Throws InputError for a zero-size sensor, non-positive or non-finite focal lengths, a
    // non-orthonormal R or non-finite parameters (the Distortion has validated its coefficients).
    Camera(int width, int height, const Intrinsics& intrinsics, const Pose& pose,
           Distortion distortion = {});

    // A pose whose optical axis runs from eye to target, with image "up" (−y) as close to `up` as
    // possible. Throws InputError when eye == target or up is parallel to the view direction.
    static Pose lookAt(const Vec3& eye, const Vec3& target, const Vec3& up);

    int width() const { return width_; }
    int height() const { return height_; }
    const Intrinsics& intrinsics() const { return intrinsics_; }
    const Pose& pose() const { return pose_; }
    const Distortion& distortion() const { return distortion_; }
    bool isDistorted() const { return !distortion_.isIdentity(); }

    Vec3 toCamera(const Vec3& world) const { return pose_.R * world + pose_.t; }
    Vec3 centre() const { return -(pose_.R.transpose() * pose_.t); }  // optical centre, world

    // Ideal (undistorted) raster coordinate of a normalised point: eq. 7.
    Vec2 idealPixel(const Vec2& normalised) const;
    // Inverse of eq. 7.
    Vec2 normalisedFromIdealPixel(const Vec2& ideal) const;
    // Full forward chain (eq. 12) from a normalised point to the distorted raster coordinate.
    Vec2 pixelFromNormalised(const Vec2& normalised) const;
    // World point to distorted pixel; empty when the point is not in front of the camera.
    std::optional<Vec2> project(const Vec3& world) const;

    // Inverse chain (eq. 15–18). For an undistorted camera this is exact and skips the solve;
    // otherwise Distortion::undistort decides validity (unfolded branch only).
    InverseResult normalisedFromPixel(const Vec2& pixel) const;

private:
    int width_ = 0, height_ = 0;
    Intrinsics intrinsics_;
    Pose pose_;
    Distortion distortion_;
};

}  // namespace dicraster
