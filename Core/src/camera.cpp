#include <dicraster/camera.hpp>

#include <Eigen/Geometry>  // cross, determinant

#include <array>
#include <charconv>
#include <cmath>
#include <string>
#include <utility>

namespace dicraster {
namespace {

constexpr double kRotationTolerance = 1e-9;

// Shortest round-tripping text (also "nan", "inf"), so a message shows the value as given.
std::string text(double value) {
    std::array<char, 64> buffer{};
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    return std::string(buffer.data(), result.ptr);
}

void requireFinite(double value, const char* name) {
    if (!std::isfinite(value)) {
        throw InputError(std::string("camera ") + name + " = " + text(value) + " is not finite");
    }
}

void requirePositive(double value, const char* name) {
    if (!(std::isfinite(value) && value > 0.0)) {
        throw InputError(std::string("camera ") + name + " = " + text(value) +
                         " must be positive and finite");
    }
}

}  // namespace

Camera::Camera(int width, int height, const Intrinsics& intrinsics, const Pose& pose,
               Distortion distortion)
    : width_(width),
      height_(height),
      intrinsics_(intrinsics),
      pose_(pose),
      distortion_(std::move(distortion)) {
    if (width < 1) throw InputError("camera width = " + std::to_string(width) + " must be >= 1");
    if (height < 1) throw InputError("camera height = " + std::to_string(height) + " must be >= 1");
    requirePositive(intrinsics.fx, "fx");
    requirePositive(intrinsics.fy, "fy");
    requireFinite(intrinsics.cx, "cx");
    requireFinite(intrinsics.cy, "cy");
    requireFinite(intrinsics.skew, "skew");
    if (!pose.R.allFinite()) throw InputError("camera rotation R is not finite");
    const double orthoError = (pose.R.transpose() * pose.R - Mat3::Identity()).cwiseAbs().maxCoeff();
    if (orthoError > kRotationTolerance) {
        throw InputError("camera rotation R is not orthonormal (max |R^T R - I| = " +
                         text(orthoError) + ")");
    }
    // An orthonormal R with det -1 is a reflection: it would mirror the image.
    const double det = pose.R.determinant();
    if (std::abs(det - 1.0) > kRotationTolerance) {
        throw InputError("camera rotation R has det = " + text(det) +
                         "; a rotation needs det = +1");
    }
    if (!pose.t.allFinite()) throw InputError("camera translation t is not finite");
}

Pose Camera::lookAt(const Vec3& eye, const Vec3& target, const Vec3& up) {
    if (!eye.allFinite() || !target.allFinite() || !up.allFinite()) {
        throw InputError("Camera::lookAt: eye, target and up must be finite");
    }
    const Vec3 view = target - eye;
    const double viewLength = view.norm();
    if (!(viewLength > 0.0)) throw InputError("Camera::lookAt: eye == target");
    const Vec3 z = view / viewLength;
    // Image "up" is camera -y, so y is minus the part of `up` orthogonal to the optical axis.
    const Vec3 upOrthogonal = up - up.dot(z) * z;
    const double upLength = upOrthogonal.norm();
    if (!(upLength > 1e-12 * up.norm())) {
        throw InputError("Camera::lookAt: up is zero or parallel to the view direction");
    }
    const Vec3 y = -upOrthogonal / upLength;
    const Vec3 x = y.cross(z);  // right-handed: x × y = z
    Pose pose;
    pose.R.row(0) = x.transpose();
    pose.R.row(1) = y.transpose();
    pose.R.row(2) = z.transpose();
    pose.t = -(pose.R * eye);
    return pose;
}

Vec2 Camera::idealPixel(const Vec2& normalised) const {
    const Intrinsics& k = intrinsics_;
    return {k.fx * normalised.x() + k.skew * normalised.y() + k.cx,  // eq. 7
            k.fy * normalised.y() + k.cy};
}

Vec2 Camera::normalisedFromIdealPixel(const Vec2& ideal) const {
    const Intrinsics& k = intrinsics_;
    const double y = (ideal.y() - k.cy) / k.fy;  // eq. 15
    return {(ideal.x() - k.cx - k.skew * y) / k.fx, y};
}

Vec2 Camera::pixelFromNormalised(const Vec2& normalised) const {
    // eq. 11 has the same form as eq. 7, applied to the distorted coordinate.
    return idealPixel(distortion_.isIdentity() ? normalised : distortion_.distort(normalised));
}

std::optional<Vec2> Camera::project(const Vec3& world) const {
    const Vec3 c = toCamera(world);
    if (!c.allFinite() || !(c.z() > 0.0)) return std::nullopt;
    return pixelFromNormalised(Vec2(c.x() / c.z(), c.y() / c.z()));  // eq. 6
}

InverseResult Camera::normalisedFromPixel(const Vec2& pixel) const {
    InverseResult result;
    const Vec2 distorted = normalisedFromIdealPixel(pixel);  // eq. 15
    if (!distorted.allFinite()) return result;
    if (distortion_.isIdentity()) {
        result.normalised = distorted;
        result.valid = true;
        return result;
    }
    result.valid = distortion_.undistort(distorted, result.normalised);  // eq. 16-17
    if (!result.valid) result.normalised = Vec2::Zero();
    return result;
}

}  // namespace dicraster
