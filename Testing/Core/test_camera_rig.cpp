// The camera rig's display geometry (dicraster/camera_rig.hpp) checked against OpenCV: the apex
// is the optical centre -R^T t (R from cv::Rodrigues), every corner ray end and outline point
// projects through cv::projectPoints (the forward model, independent of Core's inverse) onto the
// sensor corner or border pixel it was back-projected from, at the requested depth; lenses that
// fold before a corner leave that corner out.
#include <dicraster/camera.hpp>
#include <dicraster/camera_rig.hpp>
#include <dicraster/distortion.hpp>

#include <gtest/gtest.h>

// OpenCV's headers mix enum types, which C++20 deprecates; that is theirs to fix, not ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-enum-enum-conversion"
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace dicraster {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr double kFx = 900.0, kFy = 905.0, kCx = 318.7, kCy = 243.1;
const cv::Vec3d kRvec(0.3, -0.5, 0.2);
const cv::Vec3d kTvec(12.0, -7.0, 480.0);

struct Lens {
    std::string name;
    std::vector<double> coefficients;  // OpenCV order
    double skew = 0.0;
};

std::vector<Lens> lenses() {
    return {
        {"none", {}, 0.0},
        {"none_skew", {}, 4.0},
        {"barrel", {-0.3, 0.1, 1e-3, -5e-4, -0.02}, 0.0},
        {"pincushion_skew", {0.2, 0.05, -1e-3, 5e-4, 0.01}, 3.5},
        {"rational", {-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01}, 0.0},
        {"tilted",
         {-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01, 1e-3, -5e-4, 8e-4, 3e-4, 0.05, -0.04},
         0.0},
    };
}

cv::Matx33d opencvRotation() {
    cv::Matx33d r;
    cv::Rodrigues(kRvec, r);
    return r;
}

Camera makeCamera(const Lens& lens) {
    const cv::Matx33d r = opencvRotation();
    Pose pose;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) pose.R(i, j) = r(i, j);
        pose.t(i) = kTvec[i];
    }
    return Camera(kWidth, kHeight, Intrinsics{kFx, kFy, kCx, kCy, lens.skew}, pose,
                  Distortion(lens.coefficients));
}

cv::Mat cvDistortion(const Lens& lens) {
    if (lens.coefficients.empty()) return cv::Mat();
    return cv::Mat(lens.coefficients, true).reshape(1, 1);
}

// cv::projectPoints ignores camera_matrix(0, 1): project with a unit matrix (x_d) and apply the
// full 3x3 camera matrix here.
cv::Point2d opencvProject(const Vec3& world, const Lens& lens) {
    std::vector<cv::Point3d> in{{world.x(), world.y(), world.z()}};
    std::vector<cv::Point2d> out;
    cv::projectPoints(in, kRvec, kTvec, cv::Matx33d::eye(), cvDistortion(lens), out);
    const cv::Vec3d h = cv::Matx33d(kFx, lens.skew, kCx, 0, kFy, kCy, 0, 0, 1) *
                        cv::Vec3d(out[0].x, out[0].y, 1.0);
    return {h[0] / h[2], h[1] / h[2]};
}

double opencvDepth(const Vec3& world) {
    const cv::Vec3d x = opencvRotation() * cv::Vec3d(world.x(), world.y(), world.z()) + kTvec;
    return x[2];
}

Vec3 opencvCentre() {
    const cv::Vec3d c = -(opencvRotation().t() * kTvec);
    return {c[0], c[1], c[2]};
}

// Distance in pixels from p to the sensor's outer border (the rectangle through the corners).
double distanceToBorder(const cv::Point2d& p) {
    const double l = -0.5, r = kWidth - 0.5, t = -0.5, b = kHeight - 0.5;
    const double dx = std::max({l - p.x, 0.0, p.x - r});
    const double dy = std::max({t - p.y, 0.0, p.y - b});
    if (dx > 0.0 || dy > 0.0) return std::hypot(dx, dy);  // outside
    return std::min({p.x - l, r - p.x, p.y - t, b - p.y});  // inside
}

TEST(CameraRig, ApexAxisCornersAndOutlineAgreeWithOpenCV) {
    const double distance = 350.0;
    const cv::Point2d expected[4] = {
        {-0.5, -0.5}, {kWidth - 0.5, -0.5}, {kWidth - 0.5, kHeight - 0.5}, {-0.5, kHeight - 0.5}};
    for (const Lens& lens : lenses()) {
        SCOPED_TRACE(lens.name);
        const Camera camera = makeCamera(lens);
        const CameraRigGeometry rig = cameraRigGeometry(camera, distance, 8);
        EXPECT_LT((rig.centre - opencvCentre()).norm(), 1e-9);
        EXPECT_EQ(rig.distance, distance);

        // The optical axis: depth `distance`, on the camera's z axis (x_cam = y_cam = 0).
        const cv::Vec3d axis = opencvRotation() *
                                   cv::Vec3d(rig.axisEnd.x(), rig.axisEnd.y(), rig.axisEnd.z()) +
                               kTvec;
        EXPECT_NEAR(axis[0], 0.0, 1e-9);
        EXPECT_NEAR(axis[1], 0.0, 1e-9);
        EXPECT_NEAR(axis[2], distance, 1e-9);

        const std::array<Vec2, 4> pixels = sensorCornerPixels(camera);
        for (int k = 0; k < 4; ++k) {
            SCOPED_TRACE("corner " + std::to_string(k));
            EXPECT_EQ(pixels[k].x(), expected[k].x);
            EXPECT_EQ(pixels[k].y(), expected[k].y);
            ASSERT_TRUE(rig.corners[k].has_value());
            const Vec3& end = *rig.corners[k];
            EXPECT_NEAR(opencvDepth(end), distance, 1e-9);
            const cv::Point2d p = opencvProject(end, lens);
            EXPECT_NEAR(p.x, expected[k].x, 1e-6);
            EXPECT_NEAR(p.y, expected[k].y, 1e-6);
        }

        const std::size_t points = camera.isDistorted() ? 4 * 8 : 4;
        ASSERT_EQ(rig.outline.size(), points);
        for (int k = 0; k < 4; ++k) {
            EXPECT_EQ(rig.outline[k * points / 4], *rig.corners[k]);
        }
        for (const Vec3& q : rig.outline) {
            EXPECT_NEAR(opencvDepth(q), distance, 1e-9);
            EXPECT_LT(distanceToBorder(opencvProject(q, lens)), 1e-6);
        }
    }
}

TEST(CameraRig, DistortedCornersAreNotThePinholeCorners) {
    // The rays of a distorted camera run through its distorted corners: not where the pinhole
    // model of the same intrinsics would put them (by many pixels for this barrel lens).
    const Lens barrel = lenses()[2];
    const Camera distorted = makeCamera(barrel);
    const Camera pinhole = makeCamera({"none", {}, 0.0});
    const CameraRigGeometry a = cameraRigGeometry(distorted, 300.0);
    const CameraRigGeometry b = cameraRigGeometry(pinhole, 300.0);
    for (int k = 0; k < 4; ++k) {
        const cv::Point2d p = opencvProject(*a.corners[k], {"none", {}, 0.0});
        const cv::Point2d q = opencvProject(*b.corners[k], {"none", {}, 0.0});
        EXPECT_GT(std::hypot(p.x - q.x, p.y - q.y), 20.0) << "corner " << k;
    }
}

TEST(CameraRig, FoldingLensLeavesUnreachableCornersOut) {
    // k1 = -0.5 alone folds at r = 0.816, where r_d peaks at 0.544: on a 640 x 480 sensor at
    // f = 600 px the corners (r_d = 0.67) lie beyond it, the edges' middles (0.53, 0.40) inside.
    Pose pose;
    pose.t = Vec3(0, 0, 10);
    const Camera camera(kWidth, kHeight, Intrinsics{600.0, 600.0, 319.5, 239.5, 0.0}, pose,
                        Distortion({-0.5, 0.0, 0.0, 0.0, 0.0}));
    const CameraRigGeometry rig = cameraRigGeometry(camera, 5.0, 16);
    for (int k = 0; k < 4; ++k) {
        EXPECT_FALSE(rig.corners[k].has_value()) << "corner " << k;
    }
    // Only the border points inside the fold remain, each on the border.
    EXPECT_FALSE(rig.outline.empty());
    EXPECT_LT(rig.outline.size(), 4u * 16u);
    for (const Vec3& q : rig.outline) {
        const auto p = camera.project(q);
        ASSERT_TRUE(p.has_value());
        EXPECT_NEAR(camera.toCamera(q).z(), 5.0, 1e-12);
        EXPECT_LT(std::min({std::abs(p->x() + 0.5), std::abs(p->x() - (kWidth - 0.5)),
                            std::abs(p->y() + 0.5), std::abs(p->y() - (kHeight - 0.5))}),
                  1e-6);
    }
}

TEST(CameraRig, DistanceFromTheTarget) {
    const Camera camera = makeCamera(lenses()[0]);
    const Vec3 c = opencvCentre();
    const cv::Matx33d r = opencvRotation();
    const Vec3 axis(r(2, 0), r(2, 1), r(2, 2));  // R^T (0, 0, 1)
    const Vec3 side(r(0, 0), r(0, 1), r(0, 2));  // R^T (1, 0, 0)
    // In front: the target's depth along the optical axis, not its range.
    EXPECT_NEAR(rigDistance(camera, Vec3(c + 200.0 * axis + 50.0 * side)), 200.0, 1e-9);
    // Behind: its range from the centre.
    EXPECT_NEAR(rigDistance(camera, Vec3(c - 30.0 * axis + 40.0 * side)), 50.0, 1e-9);
    EXPECT_EQ(rigDistance(camera, std::nullopt), 1.0);
    EXPECT_EQ(rigDistance(camera, c), 1.0);
    EXPECT_EQ(rigDistance(camera, Vec3(c + 1e-14 * axis)), 1.0);
    // Nearly in the image plane: the range (a depth of 1e-4 would draw a degenerate rig).
    EXPECT_NEAR(rigDistance(camera, Vec3(c + 1e-4 * axis + 10.0 * side)), std::hypot(10.0, 1e-4),
                1e-9);
    EXPECT_EQ(rigDistance(camera, Vec3(NAN, 0, 0)), 1.0);
}

TEST(CameraRig, RefusesBadDistanceAndSampling) {
    const Camera camera = makeCamera(lenses()[0]);
    EXPECT_THROW(cameraRigGeometry(camera, 0.0), InputError);
    EXPECT_THROW(cameraRigGeometry(camera, -1.0), InputError);
    EXPECT_THROW(cameraRigGeometry(camera, INFINITY), InputError);
    EXPECT_THROW(cameraRigGeometry(camera, NAN), InputError);
    EXPECT_THROW(cameraRigGeometry(camera, 1.0, 0), InputError);
}

}  // namespace
}  // namespace dicraster
