// The camera rig's display geometry (camera_rig.hpp): optical centre, corner rays, sensor outline
// and optical axis of one camera, back-projected through its inverse chain.
#include <dicraster/camera_rig.hpp>

#include <cmath>
#include <string>

namespace dicraster {

namespace {

// The world point at camera depth `distance` on the ray through `pixel`; empty without a root.
std::optional<Vec3> backProject(const Camera& camera, const Vec2& pixel, double distance) {
    const InverseResult inverse = camera.normalisedFromPixel(pixel);
    if (!inverse.valid) {
        return std::nullopt;
    }
    const Vec3 x_cam(distance * inverse.normalised.x(), distance * inverse.normalised.y(),
                     distance);
    return Vec3(camera.pose().R.transpose() * (x_cam - camera.pose().t));
}

}  // namespace

std::array<Vec2, 4> sensorCornerPixels(const Camera& camera) {
    const double right = camera.width() - 0.5, bottom = camera.height() - 0.5;
    return {Vec2(-0.5, -0.5), Vec2(right, -0.5), Vec2(right, bottom), Vec2(-0.5, bottom)};
}

double rigDistance(const Camera& camera, const std::optional<Vec3>& target) {
    if (!target || !target->allFinite()) {
        return 1.0;
    }
    const Vec3 centre = camera.centre();
    const double range = (*target - centre).norm();
    // At the centre up to rounding (relative to the coordinates' size): no scale to draw at.
    if (!(range > 1e-12 * (centre.norm() + target->norm()))) {
        return 1.0;
    }
    // In front: its depth; beside or behind (within 0.06 degrees of the image plane or beyond),
    // a depth would be tiny or negative, so its range.
    const double depth = camera.toCamera(*target).z();
    return depth >= 1e-3 * range ? depth : range;
}

CameraRigGeometry cameraRigGeometry(const Camera& camera, double distance, int segmentsPerEdge) {
    if (!std::isfinite(distance) || distance <= 0.0) {
        throw InputError("camera rig: the distance must be finite and positive, not " +
                         std::to_string(distance));
    }
    if (segmentsPerEdge < 1) {
        throw InputError("camera rig: segmentsPerEdge must be at least 1, not " +
                         std::to_string(segmentsPerEdge));
    }
    CameraRigGeometry rig;
    rig.centre = camera.centre();
    rig.distance = distance;
    rig.axisEnd = rig.centre + distance * camera.pose().R.transpose().col(2);
    const std::array<Vec2, 4> corners = sensorCornerPixels(camera);
    for (std::size_t k = 0; k < 4; ++k) {
        rig.corners[k] = backProject(camera, corners[k], distance);
    }
    const int segments = camera.isDistorted() ? segmentsPerEdge : 1;
    rig.outline.reserve(static_cast<std::size_t>(4 * segments));
    for (std::size_t k = 0; k < 4; ++k) {
        const Vec2& from = corners[k];
        const Vec2& to = corners[(k + 1) % 4];
        for (int s = 0; s < segments; ++s) {
            const Vec2 pixel = s == 0 ? from : Vec2(from + (to - from) * (double(s) / segments));
            const std::optional<Vec3> point =
                s == 0 ? rig.corners[k] : backProject(camera, pixel, distance);
            if (point) {
                rig.outline.push_back(*point);
            }
        }
    }
    return rig;
}

}  // namespace dicraster
