// Camera model of sec. 2.2 checked against OpenCV, an independent implementation of the same
// conventions (x_cam = R x_world + t, Brown–Conrady eq. 9–10 and OpenCV's rational, thin-prism
// and tilted-sensor models, pixel eq. 11). test_distortion_models.cpp has the longer models' own
// fold, reach and rendering checks.
#include "test_distortion.hpp"

#include <dicraster/camera.hpp>
#include <dicraster/distortion.hpp>

#include <Eigen/Dense>
#include <gtest/gtest.h>

// OpenCV's headers mix enum types, which C++20 deprecates; that is theirs to fix, not ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-enum-enum-conversion"
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace dicraster {
namespace {

constexpr int kWidth = 2464;
constexpr int kHeight = 2056;
constexpr double kF = 2000.0;   // fx
constexpr double kFy = 2012.5;  // unequal, so that fx/fy mix-ups show
constexpr double kCx = 1232.3;
constexpr double kCy = 1027.9;
const cv::Vec3d kRvec(0.12, -0.25, 0.07);
const cv::Vec3d kTvec(0.05, -0.03, 2.0);

struct Lens {
    std::string name;
    std::vector<double> coefficients;  // OpenCV order
    double skew = 0.0;
};

// All lenses are invertible over the whole 2464x2056 sensor at f = 2000 px (corner r_d ~ 0.8).
std::vector<Lens> lenses() {
    std::vector<double> fourteen(14, 0.0);
    fourteen[0] = -0.15;
    fourteen[1] = 0.03;
    fourteen[2] = -2e-4;
    fourteen[3] = 3e-4;
    fourteen[4] = 0.004;
    return {
        {"none", {}, 0.0},
        {"moderate", {-0.3, 0.1, 1e-3, -5e-4, -0.02}, 0.0},
        {"barrel", {-0.5, 0.25, 2e-3, 1e-3, -0.05}, 0.0},
        {"pincushion_skew", {0.2, 0.05, -1e-3, 5e-4, 0.01}, 3.5},
        {"four_coefficients", {-0.1, 0.02, 5e-4, -2e-4}, 0.0},
        {"fourteen_zero_extras", fourteen, 0.0},
        // OpenCV's longer models (k4, k5, k6; s1..s4; tau_x, tau_y), realistic and strong. The
        // strong rational set has the large, nearly cancelling numerator and denominator
        // coefficients that CALIB_RATIONAL_MODEL fits often produce.
        {"rational", {-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01}, 0.0},
        {"rational_strong", {2.1, -8.5, 1e-3, -1e-3, 12.0, 2.4, -7.9, 11.5}, 0.0},
        {"thin_prism", {-0.2, 0.06, 3e-4, -2e-4, -0.005, 0, 0, 0, 1.5e-3, -2e-4, -1e-3, 3e-4}, 0.0},
        {"thin_prism_strong",
         {-0.28, 0.09, 1e-3, -1e-3, -0.01, 0.05, 0.01, 0.002, 0.02, -0.01, 0.015, 0.005}, 0.0},
        {"tilted",
         {-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01, 1e-3, -5e-4, 8e-4, 3e-4, 0.005, -0.008},
         0.0},
        {"tilted_strong_skew",  // about 5 and 4 degrees of Scheimpflug tilt
         {-0.25, 0.08, 1e-3, -5e-4, -0.01, 0.05, 0.01, 0, 0.01, -0.005, 0.008, 0.002, 0.09, -0.07},
         2.5},
    };
}

Pose opencvPose() {
    cv::Matx33d r;
    cv::Rodrigues(kRvec, r);
    Pose pose;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) pose.R(i, j) = r(i, j);
        pose.t(i) = kTvec[i];
    }
    return pose;
}

Camera makeCamera(const Lens& lens, double fx = kF, double fy = kFy) {
    Intrinsics k;
    k.fx = fx;
    k.fy = fy;
    k.cx = kCx;
    k.cy = kCy;
    k.skew = lens.skew;
    return Camera(kWidth, kHeight, k, opencvPose(), Distortion(lens.coefficients));
}

cv::Mat cvDistortion(const Lens& lens) {
    if (lens.coefficients.empty()) return cv::Mat();
    return cv::Mat(lens.coefficients, true).reshape(1, 1);  // CV_64F row vector
}

// OpenCV's projectPoints ignores camera_matrix(0, 1), so for a skewed camera project with a unit
// camera matrix (giving x_d) and apply eq. 11 with the full 3x3 matrix here.
std::vector<cv::Point2d> opencvProject(const std::vector<cv::Point3d>& world, const Lens& lens) {
    std::vector<cv::Point2d> pixels;
    if (lens.skew == 0.0) {
        const cv::Matx33d K(kF, 0, kCx, 0, kFy, kCy, 0, 0, 1);
        cv::projectPoints(world, kRvec, kTvec, K, cvDistortion(lens), pixels);
        return pixels;
    }
    cv::projectPoints(world, kRvec, kTvec, cv::Matx33d::eye(), cvDistortion(lens), pixels);
    const cv::Matx33d K(kF, lens.skew, kCx, 0, kFy, kCy, 0, 0, 1);
    for (auto& p : pixels) {
        const cv::Vec3d h = K * cv::Vec3d(p.x, p.y, 1.0);
        p = {h[0] / h[2], h[1] / h[2]};
    }
    return pixels;
}

// Sensor points on a 7 px grid from edge to edge, plus the outermost pixel centres and corners.
std::vector<Vec2> sensorGrid() {
    std::vector<double> us, vs;
    for (double u = -0.5; u < kWidth - 0.5; u += 7.0) us.push_back(u);
    for (double v = -0.5; v < kHeight - 0.5; v += 7.0) vs.push_back(v);
    for (double u : {0.0, kWidth - 1.0, kWidth - 0.5}) us.push_back(u);
    for (double v : {0.0, kHeight - 1.0, kHeight - 0.5}) vs.push_back(v);
    std::vector<Vec2> points;
    for (double v : vs)
        for (double u : us) points.emplace_back(u, v);
    return points;
}

using testing::detJacobian;

// ------------------------------------------------------------------------------------------------
// 1. Forward chain against cv::projectPoints.

TEST(CameraForward, MatchesOpenCVProjectPointsOverWholeSensor) {
    const Pose pose = opencvPose();
    for (const Lens& lens : lenses()) {
        SCOPED_TRACE(lens.name);
        const Camera camera = makeCamera(lens);

        // World points built from a dense normalised grid and random depths, so the sampling does
        // not depend on the inverse under test; keep those landing on (or just off) the sensor.
        std::mt19937 rng(12345);
        std::uniform_real_distribution<double> depth(0.8, 4.0);
        std::vector<cv::Point3d> world;
        for (int i = 0; i <= 150; ++i) {
            for (int j = 0; j <= 130; ++j) {
                const Vec2 n(-1.5 + 3.0 * i / 150.0, -1.3 + 2.6 * j / 130.0);
                const Vec2 p = camera.pixelFromNormalised(n);
                if (p.x() < -50 || p.x() > kWidth + 50 || p.y() < -50 || p.y() > kHeight + 50)
                    continue;
                const double z = depth(rng);
                const Vec3 w = pose.R.transpose() * (Vec3(z * n.x(), z * n.y(), z) - pose.t);
                world.emplace_back(w.x(), w.y(), w.z());
            }
        }
        ASSERT_GT(world.size(), 1000u);
        const std::vector<cv::Point2d> expected = opencvProject(world, lens);

        double maxError = 0.0;
        double cornerDistance[4] = {1e300, 1e300, 1e300, 1e300};
        const Vec2 corners[4] = {{-0.5, -0.5}, {kWidth - 0.5, -0.5}, {-0.5, kHeight - 0.5},
                                 {kWidth - 0.5, kHeight - 0.5}};
        for (std::size_t i = 0; i < world.size(); ++i) {
            const auto p = camera.project(Vec3(world[i].x, world[i].y, world[i].z));
            ASSERT_TRUE(p.has_value());
            maxError = std::max(maxError, (*p - Vec2(expected[i].x, expected[i].y)).norm());
            for (int c = 0; c < 4; ++c)
                cornerDistance[c] = std::min(cornerDistance[c], (*p - corners[c]).norm());
        }
        for (double d : cornerDistance) EXPECT_LT(d, 60.0) << "sampling misses a sensor corner";
        EXPECT_LT(maxError, 1e-9);
        std::printf("[forward] %-22s %zu points, max |project - cv::projectPoints| = %.3g px\n",
                    lens.name.c_str(), world.size(), maxError);
    }
}

TEST(CameraForward, BehindOrOnCameraPlaneIsEmpty) {
    const Camera camera(kWidth, kHeight, {kF, kFy, kCx, kCy, 0.0}, Pose{},
                        Distortion::brownConrady(-0.3, 0.1, 1e-3, -5e-4, -0.02));
    EXPECT_TRUE(camera.project(Vec3(0.1, 0.1, 1.0)).has_value());
    EXPECT_FALSE(camera.project(Vec3(0.1, 0.1, 0.0)).has_value());
    EXPECT_FALSE(camera.project(Vec3(0.1, 0.1, -1.0)).has_value());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(camera.project(Vec3(nan, 0.0, 1.0)).has_value());
}

// ------------------------------------------------------------------------------------------------
// 2. Inverse chain: round trip, and agreement with cv::undistortPointsIter.

TEST(CameraInverse, RoundTripIsExactOverWholeSensor) {
    const std::vector<Vec2> grid = sensorGrid();
    for (const Lens& lens : lenses()) {
        SCOPED_TRACE(lens.name);
        const Camera camera = makeCamera(lens);
        double maxError = 0.0;
        std::size_t invalid = 0;
        for (const Vec2& p : grid) {
            const InverseResult r = camera.normalisedFromPixel(p);
            if (!r.valid) {
                ++invalid;
                continue;
            }
            maxError = std::max(maxError, (camera.pixelFromNormalised(r.normalised) - p).norm());
        }
        EXPECT_EQ(invalid, 0u) << "every sensor point is invertible for this lens";
        EXPECT_LT(maxError, 1e-10);
        std::printf("[round trip] %-22s %zu points, max error = %.3g px\n", lens.name.c_str(),
                    grid.size(), maxError);
    }
}

TEST(CameraInverse, IdentityDistortionSkipsTheSolve) {
    const Camera camera = makeCamera({"skew_only", {0.0, 0.0, 0.0, 0.0, 0.0}, 7.25});
    EXPECT_TRUE(camera.distortion().isIdentity());
    EXPECT_FALSE(camera.isDistorted());
    const Vec2 p(17.25, 2000.5);
    const InverseResult r = camera.normalisedFromPixel(p);
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.normalised, camera.normalisedFromIdealPixel(p));
    EXPECT_LT((camera.idealPixel(r.normalised) - p).norm(), 1e-12);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(camera.normalisedFromPixel(Vec2(nan, 3.0)).valid);
}

TEST(CameraInverse, AgreesWithOpenCVUndistortPointsIter) {
    const std::vector<Vec2> grid = sensorGrid();
    const cv::Matx33d K(kF, 0, kCx, 0, kFy, kCy, 0, 0, 1);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-15);
    for (const Lens& lens : lenses()) {
        SCOPED_TRACE(lens.name);
        const Camera camera = makeCamera(lens);
        // OpenCV ignores camera_matrix(0, 1); removing the skew term of eq. 15 from u first gives
        // it the same x_d.
        std::vector<cv::Point2d> in;
        for (const Vec2& p : grid) {
            const double yd = (p.y() - kCy) / kFy;
            in.emplace_back(p.x() - lens.skew * yd, p.y());
        }
        std::vector<cv::Point2d> out;
        // cv::undistortPoints' TermCriteria overload (exported to Python as undistortPointsIter).
        cv::undistortPoints(in, out, K, cvDistortion(lens), cv::noArray(), cv::noArray(),
                                criteria);

        // OpenCV's fixed-point iteration stops short of the root by an amount its own forward
        // residual e reveals: |q_cv - q*| ~ |J^-1 e|. That is the tolerance, point by point; e comes
        // from cv::projectPoints so that it does not depend on the code under test.
        std::vector<cv::Point3d> rays;
        for (const auto& q : out) rays.emplace_back(q.x, q.y, 1.0);
        std::vector<cv::Point2d> reprojected;
        cv::projectPoints(rays, cv::Vec3d::zeros(), cv::Vec3d::zeros(), K, cvDistortion(lens),
                          reprojected);
        double maxDifference = 0.0, maxResidualCv = 0.0, worstRatio = 0.0;
        std::size_t beyondTolerance = 0;
        for (std::size_t i = 0; i < grid.size(); ++i) {
            const InverseResult r = camera.normalisedFromPixel(grid[i]);
            ASSERT_TRUE(r.valid);
            const Vec2 qcv(out[i].x, out[i].y);
            const Vec2 residual(reprojected[i].x - in[i].x, reprojected[i].y - in[i].y);
            double J[4];
            camera.distortion().distort(r.normalised, J);
            Eigen::Matrix2d Jpix;
            Jpix << kF * J[0], kF * J[1], kFy * J[2], kFy * J[3];  // the skew was taken out of u
            const Vec2 predicted = Jpix.inverse() * residual;  // normalised error of q_cv
            const double difference = kF * (qcv - r.normalised).norm();  // in ideal pixels
            const double tolerance = 1e-9 + 1.1 * kF * predicted.norm();
            if (difference > tolerance) ++beyondTolerance;
            maxDifference = std::max(maxDifference, difference);
            maxResidualCv = std::max(maxResidualCv, residual.norm());
            worstRatio = std::max(worstRatio, difference / tolerance);
        }
        EXPECT_EQ(beyondTolerance, 0u) << "worst difference/tolerance " << worstRatio;
        std::printf(
            "[vs undistortPointsIter] %-22s max |q - q_cv| = %.3g ideal px, OpenCV's own "
            "round-trip residual up to %.3g px, worst difference/tolerance = %.3g\n",
            lens.name.c_str(), maxDifference, maxResidualCv, worstRatio);
    }
}

// ------------------------------------------------------------------------------------------------
// 3. Fold-over: strongly negative k1 over a wide field of view.

TEST(CameraInverse, FoldOverIsReportedInvalid) {
    // x_d = x_n (1 - r^2 / 2): r_d = d(r) peaks at r* = sqrt(2/3), d_max = r* * 2/3, and the model
    // folds beyond r*. Sensor points with r_d > d_max have no preimage at all; those below have
    // exactly one on the unfolded branch r < r*.
    const Lens lens{"fold", {-0.5, 0.0, 0.0, 0.0, 0.0}, 0.0};
    const double f = 1000.0;  // sensor corner at r_d ~ 1.6
    const Camera camera = makeCamera(lens, f, f);
    const double rStar = std::sqrt(2.0 / 3.0);
    const double dMax = rStar * 2.0 / 3.0;

    std::size_t valid = 0, invalid = 0, misclassified = 0;
    double maxError = 0.0;
    for (const Vec2& p : sensorGrid()) {
        const InverseResult r = camera.normalisedFromPixel(p);
        const double rd = camera.normalisedFromIdealPixel(p).norm();
        if (r.valid) {
            ++valid;
            maxError = std::max(maxError, (camera.pixelFromNormalised(r.normalised) - p).norm());
            EXPECT_LT(r.normalised.norm(), rStar);
            EXPECT_GT(detJacobian(camera.distortion(), r.normalised), 0.0);
        } else {
            ++invalid;
        }
        // A band of 1e-4 (0.1 px) around the fold itself is left to the solver's judgement.
        if (std::abs(rd - dMax) > 1e-4 && r.valid != (rd < dMax)) ++misclassified;
    }
    EXPECT_EQ(misclassified, 0u);
    EXPECT_GT(valid, 10000u);
    EXPECT_GT(invalid, 10000u);
    EXPECT_LT(maxError, 1e-9);
    EXPECT_TRUE(camera.normalisedFromPixel(Vec2(kCx, kCy)).valid);
    EXPECT_TRUE(camera.normalisedFromPixel(Vec2(kCx + 300, kCy - 200)).valid);
    EXPECT_FALSE(camera.normalisedFromPixel(Vec2(0.0, 0.0)).valid);
    EXPECT_FALSE(camera.normalisedFromPixel(Vec2(kWidth - 1.0, kHeight - 1.0)).valid);
    std::printf("[fold] %zu valid, %zu invalid, max round-trip error of valid points = %.3g px\n",
                valid, invalid, maxError);

    // A ray beyond the fold (r = 1.04 > r*) still lands on the sensor; the inverse must return
    // the unfolded preimage of that pixel, never the folded ray.
    const Vec2 folded(1.0, 0.3);
    EXPECT_LT(detJacobian(camera.distortion(), folded), 0.0);
    const Vec2 ghost = camera.pixelFromNormalised(folded);
    const InverseResult r = camera.normalisedFromPixel(ghost);
    ASSERT_TRUE(r.valid);
    EXPECT_GT((r.normalised - folded).norm(), 0.1);
    EXPECT_LT(r.normalised.norm(), rStar);
    EXPECT_LT((camera.pixelFromNormalised(r.normalised) - ghost).norm(), 1e-9);
}

TEST(DistortionInverse, OnlyTheUnfoldedBranchIsReturned) {
    // d(r) = r + r^3/2 - 0.3 r^5 folds at r*^2 = (1.5 + sqrt(8.25)) / 3 with d(r*) ~ 1.318 > r*.
    // For r* < r_d < d(r*) the start q0 = x_d lies on the folded branch, from where plain Newton
    // heads outward to a root with det J < 0; the unfolded root inside r* must be found instead.
    const Distortion d({0.5, -0.3, 0.0, 0.0});
    const double rStar = std::sqrt((1.5 + std::sqrt(8.25)) / 3.0);
    EXPECT_NEAR(d.foldRadius(), rStar, 1e-14);
    const double dMax = rStar * (1.0 + 0.5 * rStar * rStar - 0.3 * std::pow(rStar, 4));
    int accepted = 0;
    for (double rd = 0.01; rd < 1.5; rd += 0.01) {
        for (double angle : {0.0, 0.7, 2.0}) {
            const Vec2 xd(rd * std::cos(angle), rd * std::sin(angle));
            Vec2 q;
            const bool ok = d.undistort(xd, q);
            if (std::abs(rd - dMax) > 1e-6) {
                EXPECT_EQ(ok, rd < dMax) << "r_d = " << rd;
            }
            if (!ok) continue;
            ++accepted;
            EXPECT_LT(q.norm(), rStar);
            EXPECT_GT(detJacobian(d, q), 0.0) << "r_d = " << rd;
            EXPECT_LT((d.distort(q) - xd).norm(), 1e-14);
        }
    }
    EXPECT_GT(accepted, 300);
    Vec2 q;
    ASSERT_TRUE(d.undistort(Vec2(1.25, 0.0), q));  // plain Newton from x_d would land beyond r*
    EXPECT_LT(q.norm(), rStar);
    EXPECT_FALSE(d.undistort(Vec2(1.4, 0.0), q));  // beyond d(r*): no unfolded preimage
    EXPECT_FALSE(d.undistort(Vec2(std::numeric_limits<double>::infinity(), 0.0), q));
    EXPECT_FALSE(d.undistort(Vec2(std::nan(""), 0.0), q));
}

TEST(DistortionInverse, FoldRadius) {
    EXPECT_EQ(Distortion().foldRadius(), std::numeric_limits<double>::infinity());
    EXPECT_EQ(Distortion::brownConrady(0.2, 0.05, 1e-3, 0.0, 0.01).foldRadius(),
              std::numeric_limits<double>::infinity());
    EXPECT_NEAR(Distortion::brownConrady(-0.5, 0.0, 0.0, 0.0).foldRadius(), std::sqrt(2.0 / 3.0),
                1e-15);
    // k3 alone: 1 + 7 k3 r^6 = 0 at r = 1 for k3 = -1/7.
    EXPECT_NEAR(Distortion::brownConrady(0.0, 0.0, 0.0, 0.0, -1.0 / 7.0).foldRadius(), 1.0, 1e-15);
    // k1 < 0 alone would fold, but a large k2 keeps the slope positive everywhere.
    EXPECT_EQ(Distortion::brownConrady(-0.3, 0.2, 0.0, 0.0).foldRadius(),
              std::numeric_limits<double>::infinity());
}

TEST(DistortionForward, AnalyticJacobianMatchesFiniteDifferences) {
    testing::expectJacobianMatchesFiniteDifferences(Distortion::brownConrady(-0.3, 0.1, 1e-3, -5e-4, -0.02));
}

// ------------------------------------------------------------------------------------------------
// 4. Refusals.

void expectInputError(const auto& make, const std::string& mention) {
    try {
        make();
        ADD_FAILURE() << "no InputError; expected one mentioning '" << mention << "'";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(mention), std::string::npos)
            << "message: " << e.what() << "\nexpected to mention: " << mention;
    }
}

TEST(DistortionCoefficients, SensorTiltOfNinetyDegreesIsRefused) {
    std::vector<double> fourteen(14, 0.0);
    fourteen[12] = 1.6;
    expectInputError([&] { Distortion d(fourteen); }, "tau_x (index 12) = 1.6 is a sensor tilt");
    fourteen[12] = 0.0;
    fourteen[13] = -2.0;
    expectInputError([&] { Distortion d(fourteen); }, "tau_y (index 13)");
}

TEST(DistortionCoefficients, ZeroExtraCoefficientsAreAccepted) {
    for (std::size_t n : {0u, 4u, 5u, 8u, 12u, 14u}) {
        std::vector<double> c(n, 0.0);
        EXPECT_TRUE(Distortion(c).isIdentity()) << n;
        if (n >= 5) {
            c[0] = -0.25;
            c[4] = 0.01;
            const Distortion d(c);
            EXPECT_FALSE(d.isIdentity());
            EXPECT_EQ(d.model(), Distortion::Model::BrownConrady) << "zeros beyond k3: the 5-term path";
            EXPECT_EQ(d.k1(), -0.25);
            EXPECT_EQ(d.k3(), 0.01);
            EXPECT_EQ(d.coefficients().size(), n);
        }
    }
    EXPECT_TRUE(Distortion().isIdentity());
    const Distortion bc = Distortion::brownConrady(-0.1, 0.02, 1e-3, 2e-3);
    EXPECT_EQ(bc.p1(), 1e-3);
    EXPECT_EQ(bc.p2(), 2e-3);
    EXPECT_EQ(bc.k3(), 0.0);
}

TEST(DistortionCoefficients, BadLengthsAndValuesAreRefused) {
    for (std::size_t n : {1u, 2u, 3u, 6u, 7u, 9u, 13u, 15u}) {
        expectInputError([&] { Distortion d(std::vector<double>(n, 0.0)); },
                         std::to_string(n) + " entries");
    }
    expectInputError([] { Distortion d({std::nan(""), 0.0, 0.0, 0.0}); }, "k1 (index 0)");
    expectInputError(
        [] { Distortion d({0.0, 0.0, 0.0, 0.0, std::numeric_limits<double>::infinity()}); },
        "k3 (index 4)");
}

TEST(CameraValidation, BadParametersAreRefused) {
    const Intrinsics good{kF, kFy, kCx, kCy, 0.0};
    const Pose pose = opencvPose();
    const auto with = [&](auto change) {
        Intrinsics k = good;
        change(k);
        return k;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_NO_THROW(Camera(kWidth, kHeight, good, pose));
    expectInputError([&] { Camera(kWidth, kHeight, with([](Intrinsics& k) { k.fx = 0; }), pose); },
                     "fx");
    expectInputError([&] { Camera(kWidth, kHeight, with([](Intrinsics& k) { k.fx = -5; }), pose); },
                     "fx");
    expectInputError([&] { Camera(kWidth, kHeight, with([&](Intrinsics& k) { k.fy = nan; }), pose); },
                     "fy");
    expectInputError([&] { Camera(kWidth, kHeight, with([&](Intrinsics& k) { k.cx = nan; }), pose); },
                     "cx");
    expectInputError(
        [&] { Camera(kWidth, kHeight, with([&](Intrinsics& k) { k.skew = nan; }), pose); }, "skew");
    expectInputError([&] { Camera(0, kHeight, good, pose); }, "width");
    expectInputError([&] { Camera(kWidth, -1, good, pose); }, "height");

    Pose scaled = pose;
    scaled.R *= 1.001;
    expectInputError([&] { Camera(kWidth, kHeight, good, scaled); }, "orthonormal");
    Pose sheared = pose;
    sheared.R(0, 1) += 1e-6;
    expectInputError([&] { Camera(kWidth, kHeight, good, sheared); }, "R ");
    Pose mirrored = pose;
    mirrored.R.row(2) *= -1.0;  // orthonormal, det -1
    expectInputError([&] { Camera(kWidth, kHeight, good, mirrored); }, "det");
    Pose badT = pose;
    badT.t.x() = nan;
    expectInputError([&] { Camera(kWidth, kHeight, good, badT); }, "translation t");
}

// ------------------------------------------------------------------------------------------------
// 5. lookAt.

void expectRotation(const Mat3& R) {
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
}

TEST(CameraLookAt, AlongWorldZWithYUp) {
    // Facing +z with +y up in a right-handed frame, +x is on the viewer's left.
    const Pose pose = Camera::lookAt(Vec3(0, 0, -1), Vec3::Zero(), Vec3(0, 1, 0));
    expectRotation(pose.R);
    Mat3 expected;
    expected << -1, 0, 0, 0, -1, 0, 0, 0, 1;
    EXPECT_LT((pose.R - expected).cwiseAbs().maxCoeff(), 1e-15);
    const Camera camera(kWidth, kHeight, {kF, kF, kCx, kCy, 0.0}, pose);
    const Vec2 centre = *camera.project(Vec3::Zero());
    EXPECT_LT((centre - Vec2(kCx, kCy)).norm(), 1e-12);
    EXPECT_LT(camera.project(Vec3(0, 0.1, 0))->y(), kCy);  // world up is image up
    EXPECT_LT(camera.project(Vec3(0.1, 0, 0))->x(), kCx);  // world +x is image left
    EXPECT_LT((camera.centre() - Vec3(0, 0, -1)).norm(), 1e-15);
}

TEST(CameraLookAt, GeneralPose) {
    const Vec3 eye(0.4, -1.3, 2.2), target(-0.1, 0.2, 0.05);
    const Vec3 up = Vec3(0.3, 1.0, 0.6).normalized();  // not orthogonal to the view direction
    const Pose pose = Camera::lookAt(eye, target, up);
    expectRotation(pose.R);
    const Camera camera(kWidth, kHeight, {kF, kF * 1.01, kCx, kCy, 2.0}, pose,
                        Distortion::brownConrady(-0.2, 0.05, 1e-3, -1e-3, 0.0));
    EXPECT_LT((camera.centre() - eye).norm(), 1e-14);
    EXPECT_LT((*camera.project(target) - Vec2(kCx, kCy)).norm(), 1e-9);

    const Vec3 view = (target - eye).normalized();
    const Vec2 above = *camera.project(target + 0.05 * up);
    EXPECT_LT(above.y(), kCy - 1.0);
    // The displacement along `up` maps straight up the image: "up" is as close as it can be.
    const Vec3 upInPlane = (up - up.dot(view) * view).normalized();
    const Vec2 straightUp = *camera.project(target + 0.05 * upInPlane);
    EXPECT_NEAR(straightUp.x(), kCx, 1.0);  // skew and distortion only shift it slightly
    const Vec2 right = *camera.project(target + 0.05 * view.cross(up).normalized());
    EXPECT_GT(right.x(), kCx + 1.0);
    EXPECT_NEAR(right.y(), kCy, 1.0);
    // Camera z is the view direction.
    EXPECT_LT((pose.R.row(2).transpose() - view).norm(), 1e-15);
}

TEST(CameraLookAt, DegenerateInputIsRefused) {
    const Vec3 eye(1, 2, 3);
    expectInputError([&] { Camera::lookAt(eye, eye, Vec3(0, 1, 0)); }, "eye == target");
    expectInputError([&] { Camera::lookAt(eye, eye + Vec3(0, 2, 0), Vec3(0, 1, 0)); }, "parallel");
    expectInputError([&] { Camera::lookAt(eye, eye + Vec3(0, 2, 0), Vec3(0, -3, 0)); }, "parallel");
    expectInputError([&] { Camera::lookAt(eye, Vec3::Zero(), Vec3::Zero()); }, "up");
    expectInputError([&] { Camera::lookAt(eye, Vec3(std::nan(""), 0, 0), Vec3(0, 1, 0)); },
                     "finite");
}

}  // namespace
}  // namespace dicraster
